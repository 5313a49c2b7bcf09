//! The event-driven stick–slip integrator for set-valued Coulomb friction
//! ([`FrictionLaw::Coulomb`], physics.md §3 "Set-valued Coulomb friction"; the method,
//! its events, drift and error control and its limits are in docs/dynamics.md
//! "Set-valued Coulomb friction: the stick–slip integrator").
//!
//! A DAE on the stick segments, index-reduced to the acceleration level. Each Coulomb
//! contact is in one mode at a time, and between mode switches the equations are smooth:
//!
//! * **slip** in direction `σ = ±1`: `F_t = −μNσ` (the base equations with the multiplier
//!   `φ = σ` imposed);
//! * **stick**: the no-slip constraint `s_j = t_j·ḋ_j + ΩR_j = 0` (physics.md §1) holds and
//!   the friction forces of the sticking contacts solve the `n_stick × n_stick` system
//!   `W F = −(ṡ⁰ + κ s)`, `W_jk = ∂ṡ_j/∂F_k` the contacts' tangential mobility, `ṡ⁰` the
//!   slip acceleration without them and `κ` the drift stabilisation (Baumgarte: the
//!   constraint drift obeys `ṡ = −κs`).
//!
//! The smooth segments are integrated by the crate's driver ([`integrate`], Dormand–Prince
//! 5(4) with its located events); the mode switches are events of the same driver:
//! `μN − |F_j|` for a sticking contact (breakaway when it falls through zero; the slip then
//! starts against the force, `σ = −sgn F_j`) and `σv_j` for a slipping one (the slip
//! reaches zero: the contact sticks if the force it then needs lies inside the cone,
//! otherwise it reverses). A re-stick projects the velocities onto the constraint
//! (`W λ = −s`, `q̇ ← q̇ + Σ_k M⁻¹B_kᵀt_k λ_k`). Contact onset and loss stay the model's
//! events; a contact that closes starts slipping in the direction of its slip.
//!
//! Generic over [`CoulombSystem`], so the same machinery runs the rotor model with a
//! prescribed spin ([`simulate_coulomb`], called by [`crate::simulate`]), with a free spin
//! ([`crate::FreeSpin::simulate`]: `Ω` a state, the stick force's torque in its row and
//! `R_jR_k/I_p` in the mobility) and the exact reference problems of the tests. No IO.

use std::cell::{Cell, RefCell};

use crate::contact::{contact_force, FrictionLaw};
use crate::error::{require_length, DynamicsError, Result};
use crate::model::{reference_frequency, ContactState, EquationsOfMotion};
use crate::observer::{Observer, ObserverSink, SampleSource, SimulationReport};
use crate::ode::{integrate, Integration, IntegratorOptions, Method, OdeSystem, StepSink};
use crate::simulate::SimulationSettings;

/// The mode of one Coulomb contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoulombMode {
    /// On the no-slip constraint, the force inside the cone.
    Stick,
    /// Slipping with `v > 0`: `F_t = −μN`.
    SlipForward,
    /// Slipping with `v < 0`: `F_t = +μN`.
    SlipBackward,
}

impl CoulombMode {
    /// The multiplier `φ` of `F_t = −μNφ` imposed on the base equations: the slip
    /// direction `σ`, or 0 in stick (whose constraint force is added apart).
    pub fn multiplier(self) -> f64 {
        match self {
            CoulombMode::Stick => 0.0,
            CoulombMode::SlipForward => 1.0,
            CoulombMode::SlipBackward => -1.0,
        }
    }

    /// Slip in the direction of `direction` (forward for 0).
    fn slip(direction: f64) -> Self {
        if direction < 0.0 {
            CoulombMode::SlipBackward
        } else {
            CoulombMode::SlipForward
        }
    }
}

/// What happened at a mode switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwitchKind {
    /// A sticking contact's needed force reached `μN`: it slips.
    Breakaway,
    /// A slipping contact's slip reached zero with the needed force inside the cone: it sticks.
    Restick,
    /// A slipping contact's slip reached zero with the needed force outside the cone: it
    /// slips the other way.
    Reversal,
}

/// One located mode switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeSwitch {
    /// The located root (s): the event function's zero on the dense output, to `1e-12` of
    /// the step in `θ`.
    pub time: f64,
    /// Which Coulomb contact (index among the system's Coulomb contacts).
    pub contact: usize,
    /// What happened.
    pub kind: SwitchKind,
}

/// One Coulomb contact at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrictionContact {
    /// `N ≥ 0` (N).
    pub normal_force: f64,
    /// `μ` (dimensionless).
    pub friction_coefficient: f64,
    /// Slip `v` (m/s).
    pub slip_velocity: f64,
    /// The speeds that make up `v` (m/s), e.g. `|ḋ| + |ΩR|`: a start with `|v|` below
    /// [`START_STICK_TOLERANCE`] of it sticks.
    pub speed_scale: f64,
}

/// A start whose slip is within this fraction of its speed scale (rounding of the sum
/// that forms `v`) starts in stick.
pub const START_STICK_TOLERANCE: f64 = 1e-12;

/// A mechanical system with set-valued Coulomb contacts, as the stick–slip integrator sees
/// it. Its [`OdeSystem::rhs`] applies the imposed multipliers
/// ([`CoulombSystem::set_multipliers`]) and no stick force; the integrator adds those.
pub trait CoulombSystem: OdeSystem {
    /// Number of Coulomb contacts.
    fn n_friction(&self) -> usize;
    /// Imposes `φ_j` (`F_t,j = −μ_jN_jφ_j`) on the following right-hand sides.
    fn set_multipliers(&mut self, multipliers: &[f64]);
    /// Contact `contact`'s normal force, coefficient and slip at `(t, y)`.
    fn friction_contact(&mut self, time: f64, state: &[f64], contact: usize) -> FrictionContact;
    /// `v̇_j` at `(t, y)` when the state's rate is `derivative`. This and
    /// [`CoulombSystem::mobility`], [`CoulombSystem::add_friction`] and
    /// [`CoulombSystem::add_impulse`] may reuse the contact frame of the last
    /// [`CoulombSystem::friction_contact`] call for that contact, which the integrator makes
    /// at the same positions first.
    fn slip_rate(&mut self, time: f64, state: &[f64], derivative: &[f64], contact: usize) -> f64;
    /// `∂v̇_contact/∂F_other` (m/(N·s²)): the slip acceleration at `contact` per unit
    /// tangential force at `other`.
    fn mobility(&mut self, time: f64, state: &[f64], contact: usize, other: usize) -> f64;
    /// Adds a tangential force `force` (N, along the contact's `t`) at `contact` to the
    /// rate `derivative`.
    fn add_friction(
        &mut self,
        time: f64,
        state: &[f64],
        contact: usize,
        force: f64,
        derivative: &mut [f64],
    );
    /// Applies a tangential impulse `impulse` (N·s) at `contact` to the velocities in `state`.
    fn add_impulse(&mut self, time: f64, contact: usize, impulse: f64, state: &mut [f64]);
    /// Baumgarte rate `κ` (1/s) of the drift stabilisation `ṡ = −κs` at `time`.
    fn constraint_rate(&self, time: f64) -> f64;
    /// The Coulomb contact whose onset (rising) and loss (falling) the base event
    /// `event` is, if any.
    fn contact_of_event(&self, _event: usize) -> Option<usize> {
        None
    }
}

/// The mode-dependent part of the right-hand side: the stick forces from the constraint.
#[derive(Debug, Clone)]
struct Evaluator {
    multipliers: Vec<f64>,
    /// `F_t` of each contact at the last evaluation (N): the constraint force in stick,
    /// `−μNσ` in slip, 0 without normal force.
    forces: Vec<f64>,
    contacts: Vec<FrictionContact>,
    sticking: Vec<usize>,
    matrix: Vec<f64>,
    solution: Vec<f64>,
}

impl Evaluator {
    fn new(n_friction: usize) -> Self {
        Self {
            multipliers: vec![0.0; n_friction],
            forces: vec![0.0; n_friction],
            contacts: vec![FrictionContact::default(); n_friction],
            sticking: Vec::with_capacity(n_friction),
            matrix: vec![0.0; n_friction * n_friction],
            solution: vec![0.0; n_friction],
        }
    }

    /// `derivative = f(t, y)` in `modes`, the stick forces solved from the constraint.
    fn evaluate<S: CoulombSystem>(
        &mut self,
        system: &mut S,
        modes: &[CoulombMode],
        time: f64,
        state: &[f64],
        derivative: &mut [f64],
    ) {
        for (multiplier, mode) in self.multipliers.iter_mut().zip(modes) {
            *multiplier = mode.multiplier();
        }
        system.set_multipliers(&self.multipliers);
        system.rhs(time, state, derivative);
        self.sticking.clear();
        for (contact, mode) in modes.iter().enumerate() {
            let at = system.friction_contact(time, state, contact);
            self.contacts[contact] = at;
            self.forces[contact] = if at.normal_force > 0.0 {
                -at.friction_coefficient * at.normal_force * mode.multiplier()
            } else {
                0.0
            };
            if *mode == CoulombMode::Stick && at.normal_force > 0.0 {
                self.sticking.push(contact);
            }
        }
        let count = self.sticking.len();
        if count == 0 {
            return;
        }
        let rate = system.constraint_rate(time);
        for row in 0..count {
            let contact = self.sticking[row];
            self.solution[row] = -system.slip_rate(time, state, derivative, contact)
                - rate * self.contacts[contact].slip_velocity;
            for col in 0..count {
                self.matrix[row * count + col] =
                    system.mobility(time, state, contact, self.sticking[col]);
            }
        }
        if !solve_dense(
            &mut self.matrix[..count * count],
            &mut self.solution[..count],
        ) {
            // Dependent constraints (no unique force): leave the sticking contacts free of
            // friction for this evaluation; their slip then grows and ends the stick.
            return;
        }
        for row in 0..count {
            let contact = self.sticking[row];
            let force = self.solution[row];
            self.forces[contact] = force;
            system.add_friction(time, state, contact, force, derivative);
        }
    }

    /// Projects the velocities of `state` onto the no-slip constraint of the sticking
    /// contacts: `W λ = −s`, impulses `λ`.
    fn project<S: CoulombSystem>(
        &mut self,
        system: &mut S,
        modes: &[CoulombMode],
        time: f64,
        state: &mut [f64],
    ) {
        self.sticking.clear();
        for (contact, mode) in modes.iter().enumerate() {
            let at = system.friction_contact(time, state, contact);
            self.contacts[contact] = at;
            if *mode == CoulombMode::Stick && at.normal_force > 0.0 {
                self.sticking.push(contact);
            }
        }
        let count = self.sticking.len();
        for row in 0..count {
            let contact = self.sticking[row];
            self.solution[row] = -self.contacts[contact].slip_velocity;
            for col in 0..count {
                self.matrix[row * count + col] =
                    system.mobility(time, state, contact, self.sticking[col]);
            }
        }
        if count == 0
            || !solve_dense(
                &mut self.matrix[..count * count],
                &mut self.solution[..count],
            )
        {
            return;
        }
        for row in 0..count {
            system.add_impulse(time, self.sticking[row], self.solution[row], state);
        }
    }
}

/// Solves `A x = b` in place (`A` row-major `m × m`, `b` becomes `x`) by Gaussian
/// elimination with partial pivoting; `false` if a pivot is zero or not finite.
fn solve_dense(matrix: &mut [f64], rhs: &mut [f64]) -> bool {
    let m = rhs.len();
    if m == 1 {
        rhs[0] /= matrix[0];
        return rhs[0].is_finite();
    }
    for col in 0..m {
        let pivot_row = (col..m)
            .max_by(|&a, &b| {
                matrix[a * m + col]
                    .abs()
                    .total_cmp(&matrix[b * m + col].abs())
            })
            .unwrap_or(col);
        let pivot = matrix[pivot_row * m + col];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        if pivot_row != col {
            for k in 0..m {
                matrix.swap(col * m + k, pivot_row * m + k);
            }
            rhs.swap(col, pivot_row);
        }
        for row in col + 1..m {
            let factor = matrix[row * m + col] / pivot;
            for k in col..m {
                matrix[row * m + k] -= factor * matrix[col * m + k];
            }
            rhs[row] -= factor * rhs[col];
        }
    }
    for col in (0..m).rev() {
        let mut value = rhs[col];
        for k in col + 1..m {
            value -= matrix[col * m + k] * rhs[k];
        }
        rhs[col] = value / matrix[col * m + col];
    }
    rhs.iter().all(|v| v.is_finite())
}

/// What the integration wrapper and the output sink share: the modes, the switches and
/// the root the driver located last (it reports it to the sink just before it applies the
/// event to the system).
#[derive(Debug)]
struct Shared {
    modes: RefCell<Vec<CoulombMode>>,
    switches: RefCell<Vec<ModeSwitch>>,
    located: Cell<f64>,
}

/// The stick–slip equations as an [`OdeSystem`] for the driver.
struct StickSlip<'a, S: CoulombSystem> {
    system: &'a mut S,
    shared: &'a Shared,
    evaluator: Evaluator,
    modes: Vec<CoulombMode>,
    derivative: Vec<f64>,
    base_events: usize,
}

impl<S: CoulombSystem> StickSlip<'_, S> {
    fn evaluate_at(&mut self, time: f64, state: &[f64]) {
        let mut derivative = std::mem::take(&mut self.derivative);
        self.evaluator
            .evaluate(self.system, &self.modes, time, state, &mut derivative);
        self.derivative = derivative;
    }

    fn record(&mut self, contact: usize, kind: SwitchKind) {
        self.shared.switches.borrow_mut().push(ModeSwitch {
            time: self.shared.located.get(),
            contact,
            kind,
        });
    }

    fn publish(&self) {
        self.shared.modes.borrow_mut().copy_from_slice(&self.modes);
    }
}

impl<S: CoulombSystem> OdeSystem for StickSlip<'_, S> {
    fn dimension(&self) -> usize {
        self.system.dimension()
    }

    fn second_order(&self) -> Option<usize> {
        self.system.second_order()
    }

    fn reference_frequency(&self, time: f64, state: &[f64]) -> Option<f64> {
        self.system.reference_frequency(time, state)
    }

    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]) {
        self.evaluator
            .evaluate(self.system, &self.modes, time, state, derivative);
    }

    /// The base Jacobian in the current modes with the sticking contacts' constraint
    /// forces folded in to first order: `J ← J − Σ_j (∂a/∂F_j) X_j`, `W X = R`, `R_j` the
    /// rows `∂ṡ⁰_j/∂y` through the accelerations. The change of the contact frames
    /// (`∂t/∂d`, `ṫ·ḋ`) and the stabilisation term are left out (of order `N/r`, `v²/r`
    /// and `κ` against the contact stiffness): a Jacobian for the simplified Newton
    /// iteration of an implicit method, not an exact one.
    fn jacobian(&mut self, time: f64, state: &[f64], jacobian: &mut [f64]) -> bool {
        self.evaluate_at(time, state);
        if !self.system.jacobian(time, state, jacobian) {
            return false;
        }
        let sticking = self.evaluator.sticking.clone();
        let count = sticking.len();
        if count == 0 {
            return true;
        }
        let dim = state.len();
        let zero = vec![0.0; dim];
        let mut column = vec![0.0; dim];
        let mut rows = vec![0.0; count * dim];
        for (row, &contact) in sticking.iter().enumerate() {
            let offset = self.system.slip_rate(time, state, &zero, contact);
            for col in 0..dim {
                for (k, value) in column.iter_mut().enumerate() {
                    *value = jacobian[k * dim + col];
                }
                rows[row * dim + col] =
                    self.system.slip_rate(time, state, &column, contact) - offset;
            }
        }
        let mut matrix = vec![0.0; count * count];
        let mut solution = vec![0.0; count];
        for col in 0..dim {
            for (row, &contact) in sticking.iter().enumerate() {
                solution[row] = rows[row * dim + col];
                for (other_idx, &other) in sticking.iter().enumerate() {
                    matrix[row * count + other_idx] =
                        self.system.mobility(time, state, contact, other);
                }
            }
            if !solve_dense(&mut matrix, &mut solution) {
                return true;
            }
            for (k, value) in column.iter_mut().enumerate() {
                *value = jacobian[k * dim + col];
            }
            for (row, &contact) in sticking.iter().enumerate() {
                self.system
                    .add_friction(time, state, contact, -solution[row], &mut column);
            }
            for (k, value) in column.iter().enumerate() {
                jacobian[k * dim + col] = *value;
            }
        }
        true
    }

    fn n_events(&self) -> usize {
        self.base_events + self.modes.len()
    }

    /// The base events, then per Coulomb contact `μN − |F|` (stick; −1 without normal
    /// force) or `σv` (slip in direction `σ`).
    fn events(&mut self, time: f64, state: &[f64], values: &mut [f64]) {
        let (base, modes) = values.split_at_mut(self.base_events);
        self.system.events(time, state, base);
        self.evaluate_at(time, state);
        for (contact, value) in modes.iter_mut().enumerate() {
            let at = self.evaluator.contacts[contact];
            *value = match self.modes[contact] {
                CoulombMode::Stick if at.normal_force > 0.0 => {
                    at.friction_coefficient * at.normal_force - self.evaluator.forces[contact].abs()
                }
                CoulombMode::Stick => -1.0,
                mode => mode.multiplier() * at.slip_velocity,
            };
        }
    }

    fn apply_event(
        &mut self,
        event_idx: usize,
        rising: bool,
        time: f64,
        state: &mut [f64],
    ) -> bool {
        if event_idx < self.base_events {
            let mut changed = self.system.apply_event(event_idx, rising, time, state);
            if let Some(contact) = self.system.contact_of_event(event_idx) {
                let at = self.system.friction_contact(time, state, contact);
                let mode = self.modes[contact];
                // A closing contact slips the way it moves; a contact that opens in stick
                // leaves it.
                let new = if rising || mode == CoulombMode::Stick {
                    CoulombMode::slip(at.slip_velocity)
                } else {
                    mode
                };
                if new != mode {
                    self.modes[contact] = new;
                    changed = true;
                }
            }
            self.publish();
            return changed;
        }
        // Only a fall through zero switches: a rise is the slip growing in its own
        // direction just after a breakaway, or the cone opening.
        if rising {
            return false;
        }
        let contact = event_idx - self.base_events;
        match self.modes[contact] {
            CoulombMode::Stick => {
                self.evaluate_at(time, state);
                let force = self.evaluator.forces[contact];
                let direction = if force != 0.0 {
                    -force
                } else {
                    self.evaluator.contacts[contact].slip_velocity
                };
                self.modes[contact] = CoulombMode::slip(direction);
                self.record(contact, SwitchKind::Breakaway);
            }
            mode => {
                let at = self.system.friction_contact(time, state, contact);
                let reversed = CoulombMode::slip(-mode.multiplier());
                if at.normal_force <= 0.0 {
                    // No normal force: the direction only follows the slip.
                    self.modes[contact] = reversed;
                } else {
                    self.modes[contact] = CoulombMode::Stick;
                    self.evaluate_at(time, state);
                    let limit = at.friction_coefficient * at.normal_force;
                    if self.evaluator.forces[contact].abs() <= limit {
                        self.evaluator
                            .project(self.system, &self.modes, time, state);
                        self.record(contact, SwitchKind::Restick);
                    } else {
                        self.modes[contact] = reversed;
                        self.record(contact, SwitchKind::Reversal);
                    }
                }
            }
        }
        self.publish();
        true
    }
}

/// Passes samples and the base events to the caller's sink and tells the wrapper where
/// each root was located.
struct SwitchSink<'a, K: StepSink> {
    inner: &'a mut K,
    shared: &'a Shared,
    base_events: usize,
}

impl<K: StepSink> StepSink for SwitchSink<'_, K> {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        self.inner.on_sample(time, state);
    }

    fn on_event(&mut self, event_idx: usize, rising: bool, time: f64, state: &[f64]) {
        self.shared.located.set(time);
        if event_idx < self.base_events {
            self.inner.on_event(event_idx, rising, time, state);
        }
    }
}

/// The result of [`integrate_stick_slip`].
#[derive(Debug, Clone, PartialEq)]
pub struct StickSlipIntegration {
    /// The driver's result (the smooth segments' method, its work, the final state).
    pub integration: Integration,
    /// The modes at the start (after the start rule) and at the end.
    pub initial_modes: Vec<CoulombMode>,
    /// The modes at the end.
    pub final_modes: Vec<CoulombMode>,
    /// Every mode switch, in time order.
    pub switches: Vec<ModeSwitch>,
    /// The start state, its velocities projected onto the constraint of the contacts
    /// that start in stick.
    pub initial_state: Vec<f64>,
}

/// The modes at a start: a contact in contact whose slip is within
/// [`START_STICK_TOLERANCE`] of its speed scale sticks if the force it needs is inside
/// the cone (else it slips against that force); every other contact slips the way it moves.
fn start_modes<S: CoulombSystem>(
    system: &mut S,
    evaluator: &mut Evaluator,
    time: f64,
    state: &[f64],
    derivative: &mut [f64],
) -> Vec<CoulombMode> {
    let mut modes: Vec<CoulombMode> = (0..system.n_friction())
        .map(|contact| {
            let at = system.friction_contact(time, state, contact);
            if at.normal_force > 0.0
                && at.slip_velocity.abs() <= START_STICK_TOLERANCE * at.speed_scale
            {
                CoulombMode::Stick
            } else {
                CoulombMode::slip(at.slip_velocity)
            }
        })
        .collect();
    evaluator.evaluate(system, &modes, time, state, derivative);
    for (contact, mode) in modes.iter_mut().enumerate() {
        let at = evaluator.contacts[contact];
        let force = evaluator.forces[contact];
        if *mode == CoulombMode::Stick && force.abs() > at.friction_coefficient * at.normal_force {
            *mode = CoulombMode::slip(-force);
        }
    }
    modes
}

/// Integrates a [`CoulombSystem`] from `(start_time, initial_state)` to `end_time` with the
/// event-driven stick–slip method; the smooth segments use `options.method`
/// (Dormand–Prince 5(4) or BDF; the automatic choice is not made per segment).
pub fn integrate_stick_slip<S: CoulombSystem, K: StepSink>(
    system: &mut S,
    start_time: f64,
    initial_state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    sink: &mut K,
) -> Result<StickSlipIntegration> {
    require_length("initial state", system.dimension(), initial_state.len())?;
    let n_friction = system.n_friction();
    let mut evaluator = Evaluator::new(n_friction);
    let mut derivative = vec![0.0; initial_state.len()];
    let modes = start_modes(
        system,
        &mut evaluator,
        start_time,
        initial_state,
        &mut derivative,
    );
    let mut state = initial_state.to_vec();
    evaluator.project(system, &modes, start_time, &mut state);
    let shared = Shared {
        modes: RefCell::new(modes.clone()),
        switches: RefCell::new(Vec::new()),
        located: Cell::new(start_time),
    };
    let base_events = system.n_events();
    let mut wrapper = StickSlip {
        system,
        shared: &shared,
        evaluator,
        modes: modes.clone(),
        derivative,
        base_events,
    };
    let mut switch_sink = SwitchSink {
        inner: sink,
        shared: &shared,
        base_events,
    };
    let integration = integrate(
        &mut wrapper,
        start_time,
        &state,
        end_time,
        options,
        &mut switch_sink,
    )?;
    let final_modes = wrapper.modes.clone();
    Ok(StickSlipIntegration {
        integration,
        initial_modes: modes,
        final_modes,
        switches: shared.switches.into_inner(),
        initial_state: state,
    })
}

/// The method of the smooth segments of [`simulate_coulomb`] (docs/dynamics.md
/// "Set-valued Coulomb friction: the stick–slip integrator", measured there).
pub const SEGMENT_METHOD: Method = Method::DormandPrince;

/// A tangential force at one model contact, as [`CoulombHost::add_spin_friction`] receives
/// it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TangentialForce {
    /// The model contact.
    pub contact: usize,
    /// `F_t` (N), along `tangent`.
    pub force: f64,
    /// The contact tangent.
    pub tangent: [f64; 2],
    /// The relative velocity at the contact (m/s).
    pub velocity: [f64; 2],
}

/// The rotor model a [`RotorCoulomb`] wraps: the lateral equations and how the spin
/// enters them. The prescribed spin ([`EquationsOfMotion`], its spin profile) and the free
/// spin ([`crate::spin::FreeSpin`], `Ω` a state driven by the contacts' friction torque)
/// share every other part of the stick–slip machinery.
pub(crate) trait CoulombHost: OdeSystem + Clone {
    /// The lateral equations.
    fn equations(&self) -> &EquationsOfMotion;
    /// The lateral equations, mutable (the imposed multipliers).
    fn equations_mut(&mut self) -> &mut EquationsOfMotion;
    /// `Ω` (rad/s) at `(t, y)`; the lateral equations are set to it.
    fn spin_at(&mut self, time: f64, state: &[f64]) -> f64;
    /// `Ω̇` (rad/s²) at `(t, y)` when the state's rate is `derivative`.
    fn spin_rate_at(&self, time: f64, derivative: &[f64]) -> f64;
    /// `∂Ω̇/∂(R F_t)` (1/(kg·m²)): `1/I_p` for a free spin, 0 for a prescribed one.
    fn spin_mobility(&self) -> f64 {
        0.0
    }
    /// Adds what the tangential force `friction` does to the rate beyond the lateral
    /// accelerations (a free spin: its torque `R F_t` and the work rates).
    fn add_spin_friction(
        &self,
        _state: &[f64],
        _friction: TangentialForce,
        _derivative: &mut [f64],
    ) {
    }
    /// Applies the spin part of a tangential impulse `impulse` (N·s) at model contact
    /// `contact` to `state`.
    fn add_spin_impulse(&self, _contact: usize, _impulse: f64, _state: &mut [f64]) {}
}

impl CoulombHost for EquationsOfMotion {
    fn equations(&self) -> &EquationsOfMotion {
        self
    }
    fn equations_mut(&mut self) -> &mut EquationsOfMotion {
        self
    }
    fn spin_at(&mut self, time: f64, _state: &[f64]) -> f64 {
        self.spin_profile().evaluate(time).0
    }
    fn spin_rate_at(&self, time: f64, _derivative: &[f64]) -> f64 {
        self.spin_profile().evaluate(time).1
    }
}

/// The rotor model's Coulomb contacts for the stick–slip integrator: the equations of
/// motion with the multipliers imposed, the dense inputs `M⁻¹B_xᵀ`, `M⁻¹B_yᵀ` of each
/// Coulomb contact and the `2 × 2` blocks `B_j M⁻¹B_kᵀ` of the mobility (plus
/// `R_j R_k/I_p` through a free spin).
#[derive(Debug, Clone)]
struct RotorCoulomb<H: CoulombHost> {
    host: H,
    /// Model contact index of each Coulomb contact.
    contacts: Vec<usize>,
    inputs: Vec<[Vec<f64>; 2]>,
    /// `blocks[j·m + k] = B_j M⁻¹ B_kᵀ`, row = axis of `d_j`, column = force axis at `k`.
    blocks: Vec<[[f64; 2]; 2]>,
    multipliers: Vec<f64>,
    /// `(u, t, r, ḋ)` of each Coulomb contact at the last [`CoulombSystem::friction_contact`].
    frames: Vec<Frame>,
    /// `Ω` at the last [`CoulombSystem::friction_contact`] (rad/s).
    last_spin: f64,
}

/// A contact's normal `u`, tangent `t`, distance `r = |d|` and `ḋ`.
type Frame = ([f64; 2], [f64; 2], f64, [f64; 2]);

impl<H: CoulombHost> RotorCoulomb<H> {
    fn new(mut host: H) -> Self {
        let model = host.equations_mut();
        let n = model.n_coordinates();
        let contacts: Vec<usize> = (0..model.n_contacts())
            .filter(|&c| model.contact_laws()[c].friction().is_set_valued())
            .collect();
        let inputs: Vec<[Vec<f64>; 2]> = contacts
            .iter()
            .map(|&c| {
                let mut columns = [vec![0.0; n], vec![0.0; n]];
                for &(row, x, y) in model.contact_map(c).inputs() {
                    columns[0][row] = x;
                    columns[1][row] = y;
                }
                for column in &mut columns {
                    model.solve_mass_form(column);
                }
                columns
            })
            .collect();
        let m = contacts.len();
        let mut blocks = vec![[[0.0; 2]; 2]; m * m];
        for (j, &c) in contacts.iter().enumerate() {
            for k in 0..m {
                for axis in 0..2 {
                    let [x, y] = model.contact_map(c).relative(&inputs[k][axis]);
                    blocks[j * m + k][0][axis] = x;
                    blocks[j * m + k][1][axis] = y;
                }
            }
        }
        let multipliers = vec![0.0; model.n_contacts()];
        let frames = vec![([1.0, 0.0], [0.0, 1.0], 1.0, [0.0, 0.0]); m];
        Self {
            host,
            contacts,
            inputs,
            blocks,
            multipliers,
            frames,
            last_spin: 0.0,
        }
    }

    fn model(&self) -> &EquationsOfMotion {
        self.host.equations()
    }

    /// The frame of Coulomb contact `j` cached by the last `friction_contact`.
    fn frame(&self, _state: &[f64], j: usize) -> Frame {
        self.frames[j]
    }

    fn radius(&self, j: usize) -> f64 {
        self.model().contact_geometries()[self.contacts[j]].radius
    }
}

impl<H: CoulombHost> OdeSystem for RotorCoulomb<H> {
    fn dimension(&self) -> usize {
        self.host.dimension()
    }
    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]) {
        self.host.rhs(time, state, derivative);
    }
    fn second_order(&self) -> Option<usize> {
        self.host.second_order()
    }
    fn reference_frequency(&self, time: f64, state: &[f64]) -> Option<f64> {
        self.host.reference_frequency(time, state)
    }
    fn jacobian(&mut self, time: f64, state: &[f64], jacobian: &mut [f64]) -> bool {
        self.host.jacobian(time, state, jacobian)
    }
    fn n_events(&self) -> usize {
        self.host.n_events()
    }
    fn events(&mut self, time: f64, state: &[f64], values: &mut [f64]) {
        self.host.events(time, state, values);
    }
    fn apply_event(
        &mut self,
        event_idx: usize,
        rising: bool,
        time: f64,
        state: &mut [f64],
    ) -> bool {
        self.host.apply_event(event_idx, rising, time, state)
    }
}

impl<H: CoulombHost> CoulombSystem for RotorCoulomb<H> {
    fn n_friction(&self) -> usize {
        self.contacts.len()
    }

    fn set_multipliers(&mut self, multipliers: &[f64]) {
        for (&c, &value) in self.contacts.iter().zip(multipliers) {
            self.multipliers[c] = value;
        }
        let multipliers = self.multipliers.clone();
        self.host
            .equations_mut()
            .set_coulomb_multipliers(&multipliers);
    }

    fn friction_contact(&mut self, time: f64, state: &[f64], contact: usize) -> FrictionContact {
        let c = self.contacts[contact];
        let spin = self.host.spin_at(time, state);
        self.last_spin = spin;
        let model = self.host.equations();
        let kinematics = model.contact_kinematics(c, state, spin);
        let geometry = model.contact_geometries()[c];
        let response = contact_force(&model.contact_laws()[c], &geometry, &kinematics);
        let [vx, vy] = kinematics.velocity;
        let [dx, dy] = kinematics.displacement;
        let distance = (dx * dx + dy * dy).sqrt();
        let normal = if distance > 0.0 {
            [dx / distance, dy / distance]
        } else {
            [1.0, 0.0]
        };
        self.frames[contact] = (normal, [-normal[1], normal[0]], distance, [vx, vy]);
        FrictionContact {
            normal_force: response.normal_force,
            friction_coefficient: geometry.friction_coefficient,
            slip_velocity: response.slip_velocity,
            speed_scale: (vx * vx + vy * vy).sqrt() + (spin * geometry.radius).abs(),
        }
    }

    /// `v̇ = t·d̈ + ṫ·ḋ + Ω̇R` with `ṫ = −(t·ḋ/r)u`.
    fn slip_rate(&mut self, time: f64, state: &[f64], derivative: &[f64], contact: usize) -> f64 {
        let model = self.model();
        let n = model.n_coordinates();
        let (normal, tangent, distance, velocity) = self.frame(state, contact);
        let acceleration = model
            .contact_map(self.contacts[contact])
            .relative(&derivative[n..2 * n]);
        let spin_rate = self.host.spin_rate_at(time, derivative);
        let tangential = tangent[0] * velocity[0] + tangent[1] * velocity[1];
        let radial = normal[0] * velocity[0] + normal[1] * velocity[1];
        let radius = self.radius(contact);
        tangent[0] * acceleration[0] + tangent[1] * acceleration[1] - tangential * radial / distance
            + spin_rate * radius
    }

    /// `t_jᵀ B_j M⁻¹ B_kᵀ t_k + R_j R_k ∂Ω̇/∂(RF)` (the second term through a free spin).
    fn mobility(&mut self, _time: f64, state: &[f64], contact: usize, other: usize) -> f64 {
        let (_, row, _, _) = self.frame(state, contact);
        let (_, col, _, _) = self.frame(state, other);
        let block = &self.blocks[contact * self.contacts.len() + other];
        let mut value = 0.0;
        for a in 0..2 {
            for b in 0..2 {
                value += row[a] * block[a][b] * col[b];
            }
        }
        value + self.radius(contact) * self.radius(other) * self.host.spin_mobility()
    }

    fn add_friction(
        &mut self,
        _time: f64,
        state: &[f64],
        contact: usize,
        force: f64,
        derivative: &mut [f64],
    ) {
        let n = self.model().n_coordinates();
        let (_, tangent, _, velocity) = self.frame(state, contact);
        let [input_x, input_y] = &self.inputs[contact];
        for row in 0..n {
            derivative[n + row] += (input_x[row] * tangent[0] + input_y[row] * tangent[1]) * force;
        }
        let friction = TangentialForce {
            contact: self.contacts[contact],
            force,
            tangent,
            velocity,
        };
        self.host.add_spin_friction(state, friction, derivative);
    }

    fn add_impulse(&mut self, _time: f64, contact: usize, impulse: f64, state: &mut [f64]) {
        let n = self.model().n_coordinates();
        let (_, tangent, _, _) = self.frame(state, contact);
        let [input_x, input_y] = &self.inputs[contact];
        for row in 0..n {
            state[n + row] += (input_x[row] * tangent[0] + input_y[row] * tangent[1]) * impulse;
        }
        self.host
            .add_spin_impulse(self.contacts[contact], impulse, state);
    }

    /// `κ = |Ω| max_j R_j/C_j` at the last evaluated spin, the rolling-whirl precession:
    /// the drift decays by `e` per radian of whirl, on the orbit's own time scale (no
    /// stiffness added).
    fn constraint_rate(&self, _time: f64) -> f64 {
        reference_frequency(self.last_spin, self.model().contact_geometries())
    }

    fn contact_of_event(&self, event: usize) -> Option<usize> {
        self.contacts.iter().position(|&c| c == event)
    }
}

/// The observer's source in [`run_coulomb`]: the contact states with the constraint
/// forces and the Coulomb mode in [`ContactState::bristle`] (0 stick, `±1` slip direction).
struct CoulombSource<'a, H: CoulombHost> {
    rotor: RotorCoulomb<H>,
    evaluator: Evaluator,
    shared: &'a Shared,
    derivative: Vec<f64>,
}

impl<H: CoulombHost> SampleSource for CoulombSource<'_, H> {
    fn equations(&self) -> &EquationsOfMotion {
        self.rotor.model()
    }

    fn contact_states(&mut self, time: f64, state: &[f64], contacts: &mut [ContactState]) -> f64 {
        let modes = self.shared.modes.borrow().clone();
        self.evaluator
            .evaluate(&mut self.rotor, &modes, time, state, &mut self.derivative);
        let spin = self.rotor.host.spin_at(time, state);
        self.rotor
            .host
            .equations_mut()
            .contact_states(time, state, contacts);
        let spin_sign = if spin < 0.0 { -1.0 } else { 1.0 };
        for (j, &c) in self.rotor.contacts.iter().enumerate() {
            let radius = self.rotor.model().contact_geometries()[c].radius;
            let force = self.evaluator.forces[j];
            let contact = &mut contacts[c];
            contact.friction_force = force;
            contact.drag_torque = radius * force.abs();
            contact.spin_torque = spin_sign * radius * force;
            contact.bristle = modes[j].multiplier();
        }
        spin
    }
}

/// A smooth run's source (no Coulomb contact): the host's spin and the lateral contact
/// states at it.
impl<H: CoulombHost> SampleSource for H {
    fn equations(&self) -> &EquationsOfMotion {
        CoulombHost::equations(self)
    }

    fn contact_states(&mut self, time: f64, state: &[f64], contacts: &mut [ContactState]) -> f64 {
        let spin = self.spin_at(time, state);
        self.equations_mut().contact_states(time, state, contacts);
        spin
    }
}

/// Whether any contact of the model has set-valued Coulomb friction.
pub fn has_coulomb_contacts(model: &EquationsOfMotion) -> bool {
    model
        .contact_laws()
        .iter()
        .any(|law| matches!(law.friction(), FrictionLaw::Coulomb))
}

/// [`crate::simulate`] for a model with Coulomb contacts: the event-driven stick–slip
/// integrator, its segments by [`SEGMENT_METHOD`]. Only [`Method::Automatic`] is
/// accepted (it chooses this integrator and says so in `method_reason`); the other
/// methods integrate a smooth right-hand side and cannot carry a set-valued law.
pub fn simulate_coulomb<O: Observer>(
    model: &mut EquationsOfMotion,
    initial_state: &[f64],
    settings: &SimulationSettings,
    observer: &mut O,
) -> Result<(SimulationReport, Vec<ModeSwitch>)> {
    simulate_coulomb_with(model, initial_state, settings, observer, SEGMENT_METHOD)
}

/// [`simulate_coulomb`] with the smooth segments integrated by `segment`
/// ([`Method::DormandPrince`] or [`Method::Bdf`], which gets the approximate Jacobian of
/// the constrained equations; docs/dynamics.md compares them).
pub fn simulate_coulomb_with<O: Observer>(
    model: &mut EquationsOfMotion,
    initial_state: &[f64],
    settings: &SimulationSettings,
    observer: &mut O,
    segment: Method,
) -> Result<(SimulationReport, Vec<ModeSwitch>)> {
    if !matches!(segment, Method::DormandPrince | Method::Bdf) {
        return Err(DynamicsError::SetValuedFriction {
            what: format!("segment method {segment:?}"),
            rule: "runs its smooth segments with dopri5 or bdf only".into(),
        });
    }
    let method = settings.integrator.method;
    if method != Method::Automatic {
        return Err(DynamicsError::SetValuedFriction {
            what: format!("method {method:?}"),
            rule: "is integrated only by the event-driven stick–slip integrator, which \
                   method = \"automatic\" chooses"
                .into(),
        });
    }
    require_length(
        "initial state [q, q̇, z]",
        model.dimension(),
        initial_state.len(),
    )?;
    let run = run_coulomb(model.clone(), initial_state, settings, observer, segment)?;
    Ok((run.report, run.switches))
}

/// The result of [`run_coulomb`].
pub(crate) struct CoulombRun {
    /// The run's report (as [`crate::simulate`] gives it).
    pub report: SimulationReport,
    /// Every mode switch, in time order.
    pub switches: Vec<ModeSwitch>,
    /// The start state, its velocities projected onto the constraint of the contacts
    /// that start in stick.
    pub initial_state: Vec<f64>,
}

/// The event-driven stick–slip run of `host` (a prescribed or a free spin) from
/// `initial_state`, feeding `observer`; `settings.integrator.method` is
/// [`Method::Automatic`], the smooth segments use `segment`.
pub(crate) fn run_coulomb<H: CoulombHost, O: Observer>(
    host: H,
    initial_state: &[f64],
    settings: &SimulationSettings,
    observer: &mut O,
    segment: Method,
) -> Result<CoulombRun> {
    let method = settings.integrator.method;
    let model = host.equations().clone();
    observer.on_start(&settings.run_info(&model));
    let mut rotor = RotorCoulomb::new(host);
    let n_friction = rotor.n_friction();
    let shared = Shared {
        modes: RefCell::new(vec![CoulombMode::SlipForward; n_friction]),
        switches: RefCell::new(Vec::new()),
        located: Cell::new(settings.start_time),
    };
    let mut evaluator = Evaluator::new(n_friction);
    let mut derivative = vec![0.0; initial_state.len()];
    let modes = start_modes(
        &mut rotor,
        &mut evaluator,
        settings.start_time,
        initial_state,
        &mut derivative,
    );
    *shared.modes.borrow_mut() = modes.clone();
    let mut state = initial_state.to_vec();
    evaluator.project(&mut rotor, &modes, settings.start_time, &mut state);
    let source = CoulombSource {
        rotor: rotor.clone(),
        evaluator: evaluator.clone(),
        shared: &shared,
        derivative: derivative.clone(),
    };
    let mut sink = ObserverSink::new(source, observer);
    let base_events = rotor.n_events();
    let mut wrapper = StickSlip {
        system: &mut rotor,
        shared: &shared,
        evaluator,
        modes,
        derivative,
        base_events,
    };
    let mut switch_sink = SwitchSink {
        inner: &mut sink,
        shared: &shared,
        base_events,
    };
    let options = IntegratorOptions {
        method: segment,
        ..settings.integrator
    };
    let integration = integrate(
        &mut wrapper,
        settings.start_time,
        &state,
        settings.end_time,
        &options,
        &mut switch_sink,
    )?;
    let start_spin = wrapper.system.host.spin_at(settings.start_time, &state);
    let rate = reference_frequency(start_spin, model.contact_geometries());
    let switches = shared.switches.borrow().clone();
    let count = |kind: SwitchKind| switches.iter().filter(|s| s.kind == kind).count();
    let reason = format!(
        "event-driven stick–slip integrator: set-valued Coulomb friction at {n_friction} \
         contact(s); smooth segments by {}, mode switches located as events ({} breakaways, \
         {} re-sticks, {} reversals); stick drift stabilised at κ = {rate:.4e} 1/s",
        integration.solver.name(),
        count(SwitchKind::Breakaway),
        count(SwitchKind::Restick),
        count(SwitchKind::Reversal),
    );
    let report = SimulationReport {
        switched_at: None,
        method_reason: Some(reason),
        ..SimulationReport::of(integration, method, &model)
    };
    sink.observer.on_finish(&report);
    Ok(CoulombRun {
        report,
        switches,
        initial_state: state,
    })
}
