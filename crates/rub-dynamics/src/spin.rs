//! The free spin (physics.md §6): the running speed `Ω(t)` as a state of its own, driven
//! by torques, wrapped around the lateral [`EquationsOfMotion`].
//!
//! State `y = [q, q̇, z | Ω | W_drive, W_bearing, W_friction,spin, W_contact,lateral,
//! W_friction,lateral, D_damper]`. At every right-hand-side and Jacobian call the spin of
//! the lateral equations (gyroscopic `ΩG`, slip `v = t·ḋ + ΩR`) is set from the state, and
//!
//! ```text
//! I_p Ω̇ = T_drive(Ω, t) + Σ_j R_j F_t,j − c_b Ω
//! ```
//!
//! with `I_p` the rotor's polar inertia about its axis (kg·m²), `R_j F_t,j` the torque of
//! contact `j`'s friction about +z (N·m; for `Ω > 0` it is the signed spin torque of
//! physics.md §1, positive drives the spin) and `c_b` a viscous bearing drag (N·m·s/rad).
//! The six work integrals (J) are quadratures of the powers, integrated with the state
//! so that the energy balance ([`EnergyBalance`]) holds to the integrator's tolerance.
//!
//! Simplifications (documented in docs/dynamics.md): the spin equation carries no
//! gyroscopic reaction torque (the linearised lateral model's `ΩG` does no work, so the
//! energy of the coupled system is still exactly accounted); unbalances are refused (they
//! would need the rotation angle as a state and the `Ω̇` coupling). Set-valued Coulomb
//! contacts run through the event-driven stick–slip integrator ([`crate::stick_slip`]) with
//! this model as its host: a sticking contact's constraint force enters the spin row as
//! `R_j F_t,j` like any friction force. The prescribed path
//! ([`crate::simulate`] on [`EquationsOfMotion`]) does not use anything here. No IO.

use nalgebra::{DMatrix, DVector};

use crate::contact::{contact_force, evaluate_contact, ContactResponse};
use crate::error::{
    require_finite, require_length, require_non_negative, require_positive, DynamicsError, Result,
};
use crate::model::EquationsOfMotion;
use crate::observer::{Observer, SimulationReport};
use crate::ode::OdeSystem;
use crate::simulate::SimulationSettings;
use crate::stick_slip::TangentialForce;

/// Number of work quadratures appended after `Ω`.
pub const WORK_STATES: usize = 6;

/// A cup anemometer's aerodynamic torque (drag-difference model, physics.md §6):
///
/// ```text
/// T(Ω) = K [C_c (V − Ωr)|V − Ωr| − C_v (V + Ωr)|V + Ωr|],   K = (n/2)·½ρA r
/// ```
///
/// `n` cups of frontal area `A` (m²) on arms of radius `r` (m, rotor axis to cup centre)
/// in wind `V` (m/s), air density `ρ` (kg/m³), drag coefficients of the concave (open)
/// face `C_c` and the convex (back) face `C_v`. Each cup is taken half the time advancing
/// against the wind (convex face, relative speed `V + Ωr`) and half retreating with it
/// (concave face, `V − Ωr`); the cross-wind positions are neglected. The free-running
/// speed (no other torque) is `Ω₀ = (V/r)(1 − k)/(1 + k)`, `k = √(C_v/C_c)`: linear in `V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CupAnemometer {
    /// Wind speed `V` (m/s), ≥ 0.
    pub wind_speed: f64,
    /// Air density `ρ` (kg/m³), > 0.
    pub air_density: f64,
    /// Frontal area of one cup `A` (m²), > 0.
    pub cup_area: f64,
    /// Arm radius `r` (m), axis to cup centre, > 0.
    pub arm_radius: f64,
    /// Number of cups `n`, ≥ 1.
    pub cups: f64,
    /// Drag coefficient of the concave face `C_c`, > `C_v`.
    pub drag_concave: f64,
    /// Drag coefficient of the convex face `C_v`, > 0.
    pub drag_convex: f64,
}

impl CupAnemometer {
    fn factor(&self) -> f64 {
        0.25 * self.cups * self.air_density * self.cup_area * self.arm_radius
    }

    /// `(T (N·m), dT/dΩ (N·m·s/rad))` at spin `Ω` (rad/s).
    pub fn torque(&self, spin: f64) -> (f64, f64) {
        let factor = self.factor();
        let retreating = self.wind_speed - spin * self.arm_radius;
        let advancing = self.wind_speed + spin * self.arm_radius;
        let torque = factor
            * (self.drag_concave * retreating * retreating.abs()
                - self.drag_convex * advancing * advancing.abs());
        let slope = -2.0
            * factor
            * self.arm_radius
            * (self.drag_concave * retreating.abs() + self.drag_convex * advancing.abs());
        (torque, slope)
    }

    /// The free-running spin `Ω₀(V) = (V/r)(1 − k)/(1 + k)`, `k = √(C_v/C_c)` (rad/s).
    pub fn free_running_spin(&self) -> f64 {
        let k = (self.drag_convex / self.drag_concave).sqrt();
        self.wind_speed / self.arm_radius * (1.0 - k) / (1.0 + k)
    }

    fn validate(&self) -> Result<()> {
        require_non_negative("anemometer wind_speed", self.wind_speed)?;
        require_positive("anemometer air_density", self.air_density)?;
        require_positive("anemometer cup_area", self.cup_area)?;
        require_positive("anemometer arm_radius", self.arm_radius)?;
        if !(self.cups.is_finite() && self.cups >= 1.0) {
            return Err(DynamicsError::OutOfRange {
                name: "anemometer cups".into(),
                value: self.cups,
                requirement: "must be >= 1".into(),
            });
        }
        require_positive("anemometer drag_convex", self.drag_convex)?;
        if !(self.drag_concave.is_finite() && self.drag_concave > self.drag_convex) {
            return Err(DynamicsError::OutOfRange {
                name: "anemometer drag_concave".into(),
                value: self.drag_concave,
                requirement: format!(
                    "must exceed drag_convex ({}), or the cups cannot turn",
                    self.drag_convex
                ),
            });
        }
        Ok(())
    }
}

/// The drive torque on the spin (N·m, about +z: positive drives a positive spin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveTorque {
    /// No drive (coast-down).
    None,
    /// `T = T₀`.
    Constant {
        /// `T₀` (N·m).
        torque: f64,
    },
    /// Linear motor curve `T = T_s (1 − Ω/Ω_nl)`.
    Motor {
        /// Stall torque `T_s` (N·m), > 0.
        stall_torque: f64,
        /// No-load speed `Ω_nl` (rad/s), > 0.
        no_load_speed: f64,
    },
    /// Cup-anemometer aerodynamic torque.
    Anemometer(CupAnemometer),
}

impl DriveTorque {
    /// `(T (N·m), dT/dΩ (N·m·s/rad))` at spin `Ω` (rad/s).
    pub fn torque(&self, spin: f64) -> (f64, f64) {
        match *self {
            DriveTorque::None => (0.0, 0.0),
            DriveTorque::Constant { torque } => (torque, 0.0),
            DriveTorque::Motor {
                stall_torque,
                no_load_speed,
            } => (
                stall_torque * (1.0 - spin / no_load_speed),
                -stall_torque / no_load_speed,
            ),
            DriveTorque::Anemometer(anemometer) => anemometer.torque(spin),
        }
    }

    fn validate(&self) -> Result<()> {
        match *self {
            DriveTorque::None => Ok(()),
            DriveTorque::Constant { torque } => require_finite("drive torque", torque),
            DriveTorque::Motor {
                stall_torque,
                no_load_speed,
            } => {
                require_positive("motor stall_torque", stall_torque)?;
                require_positive("motor no_load_speed", no_load_speed)
            }
            DriveTorque::Anemometer(anemometer) => anemometer.validate(),
        }
    }
}

/// The spin's own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSpinOptions {
    /// Polar inertia `I_p` about the spin axis (kg·m²), > 0.
    pub polar_inertia: f64,
    /// Drive torque.
    pub drive: DriveTorque,
    /// Drive removed at this time (s): `T_drive = 0` after it (a coast-down); `None`: never.
    pub drive_end_time: Option<f64>,
    /// Viscous bearing drag `c_b` (N·m·s/rad), ≥ 0: torque `−c_b Ω`.
    pub bearing_damping: f64,
}

impl FreeSpinOptions {
    /// Checks every documented range.
    pub fn validate(&self) -> Result<()> {
        require_positive("polar_inertia", self.polar_inertia)?;
        require_non_negative("bearing_damping", self.bearing_damping)?;
        if let Some(end) = self.drive_end_time {
            require_finite("drive_end_time", end)?;
        }
        self.drive.validate()
    }

    /// `(T_drive, ∂T_drive/∂Ω)` at `(t, Ω)`.
    pub fn drive_torque(&self, time: f64, spin: f64) -> (f64, f64) {
        match self.drive_end_time {
            Some(end) if time >= end => (0.0, 0.0),
            _ => self.drive.torque(spin),
        }
    }
}

/// The energy balance of a free-spin run (J), from the integrated work quadratures and
/// the energies at the start and the end.
///
/// `ΔE = W_drive + W_bearing + W_friction,spin + W_friction,lateral + W_normal − D_damper`
/// with `E = ½q̇ᵀMq̇ + ½qᵀKq − f_gᵀq + ½I_pΩ²` (the contact springs' energy is inside
/// `W_normal`, the normal force's work on the relative motion).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyBalance {
    /// Work of the drive `∫T_drive Ω dt`.
    pub drive_work: f64,
    /// Work of the bearing drag `−∫c_bΩ² dt` (≤ 0).
    pub bearing_work: f64,
    /// Work of the contact friction on the spin `∫Σ R F_t Ω dt`.
    pub friction_spin_work: f64,
    /// Work of the contact friction on the lateral motion `∫Σ F_t (t·ḋ) dt`.
    pub friction_lateral_work: f64,
    /// Work of the normal contact force `−∫Σ N δ̇ dt` (elastic storage and hysteresis).
    pub normal_work: f64,
    /// Dissipation in the linear dampers `∫q̇ᵀCq̇ dt` (≥ 0).
    pub damper_dissipation: f64,
    /// Change of the lateral kinetic energy `½q̇ᵀMq̇`.
    pub lateral_kinetic_change: f64,
    /// Change of the potential energy `½qᵀKq − f_gᵀq`.
    pub potential_change: f64,
    /// Change of the spin's kinetic energy `½I_pΩ²`.
    pub spin_kinetic_change: f64,
    /// Change of the contact springs' energy `Σ kδⁿ⁺¹/(n + 1)` (δ > 0).
    pub contact_elastic_change: f64,
    /// Normal-contact dissipation `−(W_normal + ΔE_contact)` (hysteresis; ≥ 0 up to
    /// the energy a clipped contact leaves in its spring).
    pub normal_dissipation: f64,
    /// `ΔE − (all the work)`: zero up to the integration error.
    pub residual: f64,
    /// Sum of the magnitudes of every term: the scale of `residual`.
    pub scale: f64,
}

impl EnergyBalance {
    /// Total friction work (spin and lateral; ≤ 0 for a passive law).
    pub fn friction_work(&self) -> f64 {
        self.friction_spin_work + self.friction_lateral_work
    }
}

/// A free-spin run's result.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSpinReport {
    /// The integration report (its `final_state` is the whole free-spin state).
    pub simulation: SimulationReport,
    /// `Ω` at the end (rad/s).
    pub final_spin: f64,
    /// The energy balance over the run.
    pub energy: EnergyBalance,
}

/// The lateral equations with the spin as a state (an [`OdeSystem`]).
#[derive(Debug, Clone)]
pub struct FreeSpin {
    lateral: EquationsOfMotion,
    options: FreeSpinOptions,
    /// Length of the lateral state `[q, q̇, z]`; `Ω` sits at this index.
    lateral_dimension: usize,
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    /// `C + Cᵀ`, the gradient of the damper power.
    damping_symmetric: DMatrix<f64>,
    damping: DMatrix<f64>,
    gravity_force: DVector<f64>,
    scratch_jacobian: Vec<f64>,
    scratch_gyroscopic: Vec<f64>,
    /// Three rows of the state's length: `∂(Σ R F_t)`, `∂(Σ F·ḋ)`, `∂(Σ F_t t·ḋ)`.
    scratch_rows: Vec<f64>,
}

/// Per contact: the quantities the spin rows need.
struct SpinCoupling {
    response: ContactResponse,
    /// `t = i u`.
    tangent: [f64; 2],
    /// `r = |d|`.
    distance: f64,
    /// `ḋ`.
    velocity: [f64; 2],
}

impl FreeSpin {
    /// Wraps `lateral` (built on `system` with the same options) with a free spin. The
    /// lateral model's own spin profile is ignored: `Ω` comes from the state.
    pub fn new(
        system: &rub_model::System,
        lateral: EquationsOfMotion,
        options: FreeSpinOptions,
    ) -> Result<Self> {
        options.validate()?;
        if lateral.has_unbalance() {
            return Err(DynamicsError::OutOfRange {
                name: "unbalances".into(),
                value: 1.0,
                requirement: "a free spin takes no unbalance (its angle is not a state)".into(),
            });
        }
        let full = system.coupled().real_form();
        let form = match lateral.basis_matrix() {
            None => full,
            Some(basis) => full.in_basis(basis, "reduced"),
        };
        require_length(
            "coordinates of the lateral equations",
            form.n_dofs(),
            lateral.n_coordinates(),
        )?;
        let gravity_force = &form.mass * DVector::from_column_slice(lateral.gravity_acceleration());
        let lateral_dimension = lateral.dimension();
        Ok(Self {
            damping_symmetric: &form.damping + form.damping.transpose(),
            damping: form.damping,
            mass: form.mass,
            stiffness: form.stiffness,
            gravity_force,
            scratch_jacobian: vec![0.0; lateral_dimension * lateral_dimension],
            scratch_gyroscopic: vec![0.0; lateral.n_coordinates()],
            scratch_rows: vec![0.0; 3 * (lateral_dimension + 1 + WORK_STATES)],
            lateral,
            options,
            lateral_dimension,
        })
    }

    /// The lateral equations.
    pub fn lateral(&self) -> &EquationsOfMotion {
        &self.lateral
    }

    /// The spin's parameters.
    pub fn options(&self) -> &FreeSpinOptions {
        &self.options
    }

    /// Index of `Ω` in the state.
    pub fn spin_index(&self) -> usize {
        self.lateral_dimension
    }

    /// The free-spin state from a lateral state `[q, q̇, z]` and `Ω` (rad/s); the work
    /// integrals start at 0.
    pub fn initial_state(&self, lateral_state: &[f64], spin: f64) -> Result<Vec<f64>> {
        require_length(
            "lateral state [q, q̇, z]",
            self.lateral_dimension,
            lateral_state.len(),
        )?;
        require_finite("initial spin", spin)?;
        let mut state = lateral_state.to_vec();
        state.push(spin);
        state.extend([0.0; WORK_STATES]);
        Ok(state)
    }

    /// `E = ½q̇ᵀMq̇ + ½qᵀKq − f_gᵀq + ½I_pΩ²` split as (lateral kinetic, potential, spin
    /// kinetic), and the contact springs' energy, at `state` (J).
    pub fn energies(&self, state: &[f64]) -> (f64, f64, f64, f64) {
        let n = self.lateral.n_coordinates();
        let q = DVector::from_column_slice(&state[..n]);
        let v = DVector::from_column_slice(&state[n..2 * n]);
        let kinetic = 0.5 * v.dot(&(&self.mass * &v));
        let potential = 0.5 * q.dot(&(&self.stiffness * &q)) - self.gravity_force.dot(&q);
        let spin = state[self.lateral_dimension];
        let spin_kinetic = 0.5 * self.options.polar_inertia * spin * spin;
        let mut contact = 0.0;
        for contact_idx in 0..self.lateral.n_contacts() {
            let kinematics = self.lateral.contact_kinematics(contact_idx, state, spin);
            let [dx, dy] = kinematics.displacement;
            let penetration = (dx * dx + dy * dy).sqrt()
                - self.lateral.contact_geometries()[contact_idx].clearance;
            if penetration > 0.0 {
                let normal = self.lateral.contact_laws()[contact_idx].normal();
                contact += normal.stiffness * penetration.powf(normal.exponent + 1.0)
                    / (normal.exponent + 1.0);
            }
        }
        (kinetic, potential, spin_kinetic, contact)
    }

    /// The energy balance between `initial` and `end` states.
    pub fn energy_balance(&self, initial: &[f64], end: &[f64]) -> EnergyBalance {
        let work = &end[self.lateral_dimension + 1..];
        let work0 = &initial[self.lateral_dimension + 1..];
        let w = |k: usize| work[k] - work0[k];
        let (k0, p0, s0, c0) = self.energies(initial);
        let (k1, p1, s1, c1) = self.energies(end);
        let friction_lateral_work = w(4);
        let normal_work = w(3) - friction_lateral_work;
        let mut balance = EnergyBalance {
            drive_work: w(0),
            bearing_work: w(1),
            friction_spin_work: w(2),
            friction_lateral_work,
            normal_work,
            damper_dissipation: w(5),
            lateral_kinetic_change: k1 - k0,
            potential_change: p1 - p0,
            spin_kinetic_change: s1 - s0,
            contact_elastic_change: c1 - c0,
            normal_dissipation: -(normal_work + (c1 - c0)),
            residual: 0.0,
            scale: 0.0,
        };
        let change =
            balance.lateral_kinetic_change + balance.potential_change + balance.spin_kinetic_change;
        let supplied = balance.drive_work
            + balance.bearing_work
            + balance.friction_spin_work
            + balance.friction_lateral_work
            + balance.normal_work
            - balance.damper_dissipation;
        balance.residual = change - supplied;
        balance.scale = [
            balance.drive_work,
            balance.bearing_work,
            balance.friction_spin_work,
            balance.friction_lateral_work,
            balance.normal_work,
            balance.damper_dissipation,
            balance.lateral_kinetic_change,
            balance.potential_change,
            balance.spin_kinetic_change,
        ]
        .iter()
        .map(|v| v.abs())
        .sum();
        balance
    }

    fn coupling(
        &self,
        contact_idx: usize,
        state: &[f64],
        spin: f64,
        jacobians: bool,
    ) -> SpinCoupling {
        let kinematics = self.lateral.contact_kinematics(contact_idx, state, spin);
        let law = &self.lateral.contact_laws()[contact_idx];
        let geometry = &self.lateral.contact_geometries()[contact_idx];
        let response = if jacobians {
            evaluate_contact(law, geometry, &kinematics)
        } else {
            contact_force(law, geometry, &kinematics)
        };
        let [dx, dy] = kinematics.displacement;
        let distance = (dx * dx + dy * dy).sqrt();
        let tangent = if distance > 0.0 {
            [-dy / distance, dx / distance]
        } else {
            [0.0, 0.0]
        };
        SpinCoupling {
            response,
            tangent,
            distance,
            velocity: kinematics.velocity,
        }
    }

    /// Adds `gradient_d · B` to the `q` columns and `gradient_v · B` to the `q̇` columns of
    /// row `row` (length `dim`).
    fn add_through_map(
        &self,
        contact_idx: usize,
        row: &mut [f64],
        gradient_d: [f64; 2],
        gradient_v: [f64; 2],
    ) {
        let n = self.lateral.n_coordinates();
        for &(col, bx, by) in self.lateral.contact_map(contact_idx).rows() {
            row[col] += gradient_d[0] * bx + gradient_d[1] * by;
            row[n + col] += gradient_v[0] * bx + gradient_v[1] * by;
        }
    }

    /// Runs the free-spin model from `initial_state` (see [`FreeSpin::initial_state`]),
    /// feeding `observer` (samples carry `Ω` from the state).
    pub fn simulate<O: Observer>(
        &mut self,
        initial_state: &[f64],
        settings: &SimulationSettings,
        observer: &mut O,
    ) -> Result<FreeSpinReport> {
        require_length(
            "initial free-spin state [q, q̇, z, Ω, work]",
            self.dimension(),
            initial_state.len(),
        )?;
        if crate::stick_slip::has_coulomb_contacts(&self.lateral) {
            return self.simulate_coulomb(initial_state, settings, observer);
        }
        let source = self.clone();
        let report =
            crate::simulate::observed_run(self, source, initial_state, settings, observer)?;
        let energy = self.energy_balance(initial_state, &report.final_state);
        let final_spin = report.final_state[self.lateral_dimension];
        Ok(FreeSpinReport {
            simulation: report,
            final_spin,
            energy,
        })
    }

    /// [`FreeSpin::simulate`] with set-valued Coulomb contacts: the event-driven stick–slip
    /// integrator of [`crate::stick_slip`] with `Ω` a state. On a stick segment the
    /// friction force solves the no-slip constraint, whose mobility includes the spin's
    /// `R_j R_k/I_p`, and its torque `R F_t` drives `Ω̇` (docs/dynamics.md). The energy
    /// balance starts from the start state projected onto the constraint.
    fn simulate_coulomb<O: Observer>(
        &mut self,
        initial_state: &[f64],
        settings: &SimulationSettings,
        observer: &mut O,
    ) -> Result<FreeSpinReport> {
        let method = settings.integrator.method;
        if method != crate::ode::Method::Automatic {
            return Err(DynamicsError::SetValuedFriction {
                what: format!("method {method:?}"),
                rule: "is integrated only by the event-driven stick–slip integrator, which \
                       method = \"automatic\" chooses"
                    .into(),
            });
        }
        let run = crate::stick_slip::run_coulomb(
            self.clone(),
            initial_state,
            settings,
            observer,
            crate::stick_slip::SEGMENT_METHOD,
        )?;
        let energy = self.energy_balance(&run.initial_state, &run.report.final_state);
        let final_spin = run.report.final_state[self.lateral_dimension];
        Ok(FreeSpinReport {
            simulation: run.report,
            final_spin,
            energy,
        })
    }
}

/// The free spin as the stick–slip integrator's host: `Ω` from the state, and a stick
/// force's torque `R F_t` on it (with the work rates of [`FreeSpin`]'s rows).
impl crate::stick_slip::CoulombHost for FreeSpin {
    fn equations(&self) -> &EquationsOfMotion {
        &self.lateral
    }

    fn equations_mut(&mut self) -> &mut EquationsOfMotion {
        &mut self.lateral
    }

    fn spin_at(&mut self, _time: f64, state: &[f64]) -> f64 {
        let spin = state[self.lateral_dimension];
        self.lateral.set_state_spin(spin);
        spin
    }

    fn spin_rate_at(&self, _time: f64, derivative: &[f64]) -> f64 {
        derivative[self.lateral_dimension]
    }

    fn spin_mobility(&self) -> f64 {
        1.0 / self.options.polar_inertia
    }

    fn add_spin_friction(&self, state: &[f64], friction: TangentialForce, derivative: &mut [f64]) {
        let TangentialForce {
            contact,
            force,
            tangent,
            velocity,
        } = friction;
        let spin_idx = self.lateral_dimension;
        let torque = self.lateral.contact_geometries()[contact].radius * force;
        derivative[spin_idx] += torque / self.options.polar_inertia;
        let lateral_power = force * (tangent[0] * velocity[0] + tangent[1] * velocity[1]);
        let work = &mut derivative[spin_idx + 1..];
        work[2] += torque * state[spin_idx];
        work[3] += lateral_power;
        work[4] += lateral_power;
    }

    fn add_spin_impulse(&self, contact: usize, impulse: f64, state: &mut [f64]) {
        let radius = self.lateral.contact_geometries()[contact].radius;
        state[self.lateral_dimension] += radius * impulse / self.options.polar_inertia;
    }
}

impl OdeSystem for FreeSpin {
    fn dimension(&self) -> usize {
        self.lateral_dimension + 1 + WORK_STATES
    }

    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]) {
        let n = self.lateral.n_coordinates();
        let spin_idx = self.lateral_dimension;
        let spin = state[spin_idx];
        self.lateral.set_state_spin(spin);
        self.lateral
            .rhs(time, &state[..spin_idx], &mut derivative[..spin_idx]);
        let mut friction_torque = 0.0;
        let mut contact_power = 0.0;
        let mut friction_lateral_power = 0.0;
        for contact_idx in 0..self.lateral.n_contacts() {
            let coupling = self.coupling(contact_idx, state, spin, false);
            let response = &coupling.response;
            if response.normal_force > 0.0 {
                let radius = self.lateral.contact_geometries()[contact_idx].radius;
                let [vx, vy] = coupling.velocity;
                friction_torque += radius * response.friction_force;
                contact_power += response.force[0] * vx + response.force[1] * vy;
                friction_lateral_power +=
                    response.friction_force * (coupling.tangent[0] * vx + coupling.tangent[1] * vy);
            }
        }
        let (drive, _) = self.options.drive_torque(time, spin);
        let bearing = -self.options.bearing_damping * spin;
        derivative[spin_idx] = (drive + friction_torque + bearing) / self.options.polar_inertia;
        let velocity = &state[n..2 * n];
        let mut damper_power = 0.0;
        for row in 0..n {
            let mut sum = 0.0;
            for col in 0..n {
                sum += self.damping[(row, col)] * velocity[col];
            }
            damper_power += velocity[row] * sum;
        }
        let work = &mut derivative[spin_idx + 1..];
        work[0] = drive * spin;
        work[1] = bearing * spin;
        work[2] = friction_torque * spin;
        work[3] = contact_power;
        work[4] = friction_lateral_power;
        work[5] = damper_power;
    }

    /// The lateral model's `|Ω|R/C` at the larger of the state's spin and the drive's own
    /// equilibrium (a run-up ends there).
    fn reference_frequency(&self, _time: f64, state: &[f64]) -> Option<f64> {
        let equilibrium = match self.options.drive {
            DriveTorque::Motor { no_load_speed, .. } => no_load_speed,
            DriveTorque::Anemometer(cup) => cup.free_running_spin(),
            DriveTorque::None | DriveTorque::Constant { .. } => 0.0,
        };
        let spin = state[self.lateral_dimension].abs().max(equilibrium.abs());
        Some(crate::model::reference_frequency(
            spin,
            self.lateral.contact_geometries(),
        ))
    }

    fn jacobian(&mut self, time: f64, state: &[f64], jacobian: &mut [f64]) -> bool {
        let n = self.lateral.n_coordinates();
        let lateral_dim = self.lateral_dimension;
        let spin_idx = lateral_dim;
        let dim = self.dimension();
        let spin = state[spin_idx];
        self.lateral.set_state_spin(spin);
        let mut scratch = std::mem::take(&mut self.scratch_jacobian);
        let analytic = self
            .lateral
            .jacobian(time, &state[..lateral_dim], &mut scratch);
        jacobian.fill(0.0);
        for row in 0..lateral_dim {
            jacobian[row * dim..row * dim + lateral_dim]
                .copy_from_slice(&scratch[row * lateral_dim..(row + 1) * lateral_dim]);
        }
        self.scratch_jacobian = scratch;
        if !analytic {
            return false;
        }
        // ∂q̈/∂Ω from the gyroscopic term: −M⁻¹G q̇.
        let mut gyroscopic = std::mem::take(&mut self.scratch_gyroscopic);
        self.lateral
            .gyroscopic_acceleration(&state[n..2 * n], &mut gyroscopic);
        for row in 0..n {
            jacobian[(n + row) * dim + spin_idx] -= gyroscopic[row];
        }
        self.scratch_gyroscopic = gyroscopic;
        let inertia = self.options.polar_inertia;
        let (drive, drive_slope) = self.options.drive_torque(time, spin);
        let work_row = |k: usize| (spin_idx + 1 + k) * dim;
        // Rows of Ω and the work quadratures, contact by contact.
        let mut torque = 0.0;
        let mut torque_spin = 0.0;
        let mut rows = std::mem::take(&mut self.scratch_rows);
        rows.fill(0.0);
        let (spin_row, rest) = rows.split_at_mut(dim);
        let (contact_row, friction_row) = rest.split_at_mut(dim);
        let mut contact_power_spin = 0.0;
        let mut friction_power_spin = 0.0;
        for contact_idx in 0..self.lateral.n_contacts() {
            let coupling = self.coupling(contact_idx, state, spin, true);
            let response = coupling.response;
            let radius = self.lateral.contact_geometries()[contact_idx].radius;
            let t = coupling.tangent;
            let jv = response.jacobian_velocity;
            let jd = response.jacobian_displacement;
            // ∂F/∂Ω = R J_v t (Ω enters only through v = t·ḋ + ΩR).
            let force_spin = [
                radius * (jv[0][0] * t[0] + jv[0][1] * t[1]),
                radius * (jv[1][0] * t[0] + jv[1][1] * t[1]),
            ];
            let bristle = self.lateral.bristle_state(contact_idx);
            if let Some(idx) = bristle {
                let rate = response.bristle_rate_velocity;
                jacobian[idx * dim + spin_idx] += radius * (rate[0] * t[0] + rate[1] * t[1]);
            }
            if response.normal_force <= 0.0 {
                continue;
            }
            for &(row, input_x, input_y) in self.lateral.contact_map(contact_idx).inputs() {
                jacobian[(n + row) * dim + spin_idx] +=
                    input_x * force_spin[0] + input_y * force_spin[1];
            }
            // F_t = F·t: ∂F_t/∂d = tᵀJ_d + (N/r)tᵀ, ∂F_t/∂ḋ = tᵀJ_v, ∂F_t/∂z = t·J_z.
            let normal_over_r = response.normal_force / coupling.distance;
            let ft_d = [
                t[0] * jd[0][0] + t[1] * jd[1][0] + normal_over_r * t[0],
                t[0] * jd[0][1] + t[1] * jd[1][1] + normal_over_r * t[1],
            ];
            let ft_v = [
                t[0] * jv[0][0] + t[1] * jv[1][0],
                t[0] * jv[0][1] + t[1] * jv[1][1],
            ];
            let jz = response.jacobian_bristle;
            let ft_z = t[0] * jz[0] + t[1] * jz[1];
            let ft_spin = t[0] * force_spin[0] + t[1] * force_spin[1];
            let friction = response.friction_force;
            torque += radius * friction;
            torque_spin += radius * ft_spin;
            self.add_through_map(
                contact_idx,
                spin_row,
                [radius * ft_d[0], radius * ft_d[1]],
                [radius * ft_v[0], radius * ft_v[1]],
            );
            // Contact power F·ḋ.
            let [vx, vy] = coupling.velocity;
            let f = response.force;
            self.add_through_map(
                contact_idx,
                contact_row,
                [vx * jd[0][0] + vy * jd[1][0], vx * jd[0][1] + vy * jd[1][1]],
                [
                    vx * jv[0][0] + vy * jv[1][0] + f[0],
                    vx * jv[0][1] + vy * jv[1][1] + f[1],
                ],
            );
            contact_power_spin += vx * force_spin[0] + vy * force_spin[1];
            // Friction's lateral power F_t w, w = t·ḋ: ∂w/∂d = −(u·ḋ)tᵀ/r, ∂w/∂ḋ = tᵀ.
            let w = t[0] * vx + t[1] * vy;
            let u = [t[1], -t[0]];
            let approach = (u[0] * vx + u[1] * vy) / coupling.distance;
            self.add_through_map(
                contact_idx,
                friction_row,
                [
                    w * ft_d[0] - friction * approach * t[0],
                    w * ft_d[1] - friction * approach * t[1],
                ],
                [w * ft_v[0] + friction * t[0], w * ft_v[1] + friction * t[1]],
            );
            friction_power_spin += w * ft_spin;
            if let Some(idx) = bristle {
                spin_row[idx] += radius * ft_z;
                contact_row[idx] += vx * jz[0] + vy * jz[1];
                friction_row[idx] += w * ft_z;
            }
        }
        let bearing_damping = self.options.bearing_damping;
        for col in 0..lateral_dim {
            jacobian[spin_idx * dim + col] = spin_row[col] / inertia;
            jacobian[work_row(2) + col] = spin * spin_row[col];
            jacobian[work_row(3) + col] = contact_row[col];
            jacobian[work_row(4) + col] = friction_row[col];
        }
        self.scratch_rows = rows;
        jacobian[spin_idx * dim + spin_idx] =
            (drive_slope + torque_spin - bearing_damping) / inertia;
        jacobian[work_row(0) + spin_idx] = drive_slope * spin + drive;
        jacobian[work_row(1) + spin_idx] = -2.0 * bearing_damping * spin;
        jacobian[work_row(2) + spin_idx] = torque + spin * torque_spin;
        jacobian[work_row(3) + spin_idx] = contact_power_spin;
        jacobian[work_row(4) + spin_idx] = friction_power_spin;
        // Damper power q̇ᵀCq̇: ∂/∂q̇ = q̇ᵀ(C + Cᵀ).
        let velocity = &state[n..2 * n];
        for col in 0..n {
            let mut sum = 0.0;
            for row in 0..n {
                sum += velocity[row] * self.damping_symmetric[(row, col)];
            }
            jacobian[work_row(5) + n + col] = sum;
        }
        true
    }

    fn n_events(&self) -> usize {
        self.lateral.n_events()
    }

    fn events(&mut self, time: f64, state: &[f64], values: &mut [f64]) {
        self.lateral
            .events(time, &state[..self.lateral_dimension], values);
    }

    fn apply_event(
        &mut self,
        event_idx: usize,
        rising: bool,
        time: f64,
        state: &mut [f64],
    ) -> bool {
        let lateral_dim = self.lateral_dimension;
        self.lateral
            .apply_event(event_idx, rising, time, &mut state[..lateral_dim])
    }
}

/// One window of a transient's regime track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackWindow {
    /// Window start (s).
    pub start: f64,
    /// Window end (s).
    pub end: f64,
    /// Mean spin over the window (rad/s).
    pub mean_spin: f64,
    /// The system state of the window (physics.md §4).
    pub regime: crate::analysis::Regime,
}

impl TrackWindow {
    /// The window, spin and state of one window's analysis.
    pub fn of(analysis: &crate::analysis::RunAnalysis) -> Self {
        Self {
            start: analysis.window_start,
            end: analysis.window_end,
            mean_spin: analysis.mean_spin,
            regime: analysis.regime,
        }
    }
}

/// The analysis of consecutive windows of `window` (s) over a recorded run: the state of
/// a transient whose speed moves (a free-spin run-up or coast-down). Each window
/// `[first + kT, first + (k + 1)T]` is analysed by [`crate::analyse`] with the rules of
/// physics.md §4 (a window shorter than the steady windows of a stepped sweep sees the same
/// rules on less data); a last partial window is dropped.
pub fn track_analyses(
    recorder: &crate::observer::Recorder,
    geometries: &[crate::contact::ContactGeometry],
    laws: &[crate::contact::ContactLaw],
    window: f64,
) -> Result<Vec<crate::analysis::RunAnalysis>> {
    require_positive("track window", window)?;
    let (Some(&first), Some(&last)) = (recorder.times.first(), recorder.times.last()) else {
        return Ok(Vec::new());
    };
    // A window ending within 1e-9 of the last sample still counts (the sample times are
    // sums of the interval).
    let count = ((last - first) / window + 1e-9).floor() as usize;
    (0..count)
        .map(|k| {
            let start = first + k as f64 * window;
            crate::analysis::analyse(recorder, geometries, laws, start, start + window)
        })
        .collect()
}

/// The regime of consecutive windows of `window` (s) over a recorded run
/// ([`track_analyses`], each window reduced to its spin and state).
pub fn track_regimes(
    recorder: &crate::observer::Recorder,
    geometries: &[crate::contact::ContactGeometry],
    laws: &[crate::contact::ContactLaw],
    window: f64,
) -> Result<Vec<TrackWindow>> {
    Ok(track_analyses(recorder, geometries, laws, window)?
        .iter()
        .map(TrackWindow::of)
        .collect())
}

/// What a change of state between two neighbouring windows of a track is (physics.md §4
/// names, read on a transient).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitionKind {
    /// Rising, out of whirl: the jump-up.
    JumpUp,
    /// Falling, into whirl: the jump-down.
    JumpDown,
    /// Rising, into whirl (the lower edge of the window seen from below).
    EntersWhirlRising,
    /// Falling, out of whirl (the lower edge of the window seen from above).
    LeavesWhirlFalling,
    /// Neither side is whirl (e.g. whip to intermittent rub).
    Other,
}

impl TransitionKind {
    /// The name used in tables and files.
    pub fn name(&self) -> &'static str {
        match self {
            TransitionKind::JumpUp => "jump-up",
            TransitionKind::JumpDown => "jump-down",
            TransitionKind::EntersWhirlRising => "enters whirl rising",
            TransitionKind::LeavesWhirlFalling => "leaves whirl falling",
            TransitionKind::Other => "other",
        }
    }
}

/// A change of state between window `window_idx − 1` and window `window_idx` of a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackTransition {
    /// Index of the later window.
    pub window_idx: usize,
    /// The boundary between the two windows (s).
    pub time: f64,
    /// The estimate of the spin at the change: the mean of the two windows' mean spins
    /// (rad/s); for a spin linear in time over the two windows, the spin at their boundary.
    pub spin: f64,
    /// `|Ω̄_k − Ω̄_{k−1}|` (rad/s), the window length times `|Ω̇|`: the change lies between
    /// the two windows' mean spins, so `spin` is within half of this of it when each
    /// window's state is the state over most of it.
    pub spin_uncertainty: f64,
    /// The state before.
    pub from: crate::analysis::Regime,
    /// The state after.
    pub to: crate::analysis::Regime,
    /// Whether the spin rises across the boundary.
    pub rising: bool,
    /// What the change is.
    pub kind: TransitionKind,
}

/// Every change of state along a track, in time order.
pub fn track_transitions(track: &[TrackWindow]) -> Vec<TrackTransition> {
    use crate::analysis::Regime;
    track
        .windows(2)
        .enumerate()
        .filter(|(_, pair)| pair[0].regime != pair[1].regime)
        .map(|(idx, pair)| {
            let (before, after) = (pair[0], pair[1]);
            let rising = after.mean_spin > before.mean_spin;
            let kind = match (
                before.regime == Regime::Whirl,
                after.regime == Regime::Whirl,
            ) {
                (true, false) if rising => TransitionKind::JumpUp,
                (true, false) => TransitionKind::LeavesWhirlFalling,
                (false, true) if rising => TransitionKind::EntersWhirlRising,
                (false, true) => TransitionKind::JumpDown,
                _ => TransitionKind::Other,
            };
            TrackTransition {
                window_idx: idx + 1,
                time: before.end,
                spin: 0.5 * (before.mean_spin + after.mean_spin),
                spin_uncertainty: (after.mean_spin - before.mean_spin).abs(),
                from: before.regime,
                to: after.regime,
                rising,
                kind,
            }
        })
        .collect()
}

/// Jump speeds read from a regime track (physics.md §4 definitions, on a transient):
/// `(jump_up, jump_down)` (rad/s). Jump-up: the spin at the boundary where, with the spin
/// rising, the state first leaves whirl; jump-down: where, falling, it first re-enters
/// whirl after being out of it. The boundary spin is the mean of the two windows' means
/// ([`track_transitions`]).
pub fn transient_jumps(track: &[TrackWindow]) -> (Option<f64>, Option<f64>) {
    let transitions = track_transitions(track);
    let first = |kind: TransitionKind| transitions.iter().find(|t| t.kind == kind).map(|t| t.spin);
    (
        first(TransitionKind::JumpUp),
        first(TransitionKind::JumpDown),
    )
}
