//! Periodic orbits of the regularised rub model by single shooting: anisotropic supports,
//! gravity and unbalance, where steady whirl and whip are no longer circles
//! (docs/analytic.md, "Periodic orbits by shooting").
//!
//! The equations are the integrator's own `ẏ = f(t, y; Ω)`
//! ([`rub_dynamics::EquationsOfMotion`], with the unbalances and gravity of the model):
//! no second contact or friction law. A periodic orbit through `y₀` with period `T`
//! solves
//!
//! ```text
//! Φ_T(y₀) − y₀ = 0
//! ```
//!
//! with `Φ_T` the flow over one period ([`crate::shooting`]). Two cases:
//!
//! * **Forced** (any unbalance): `f` depends on `t` through the unbalance angle `Ωt`;
//!   the synchronous orbit has `T = 2π/|Ω|` fixed, the unknowns are `y₀` (`dim`), the
//!   state at `t = 0` (unbalance at its configured phase).
//! * **Autonomous** (no unbalance: anisotropy and gravity only): the period is free and
//!   any point of the orbit can start it. The unknowns are `[y₀, T]` (`dim + 1`) and the
//!   phase condition `⟨f(y_ref), y₀ − y_ref⟩ = 0` puts `y₀` on the hyperplane through a
//!   reference point `y_ref` normal to the flow there (a Poincaré section). The reference
//!   is the start of a solve, and during continuation moves to each converged point
//!   ([`Problem::admissible`]), so the section stays transversal as the orbit changes.
//!
//! The Jacobian `[M − I, ∂Φ/∂T; f(y_ref)ᵀ, 0]` is exact for the discrete map (the
//! monodromy `M` from the variational equations). `∂/∂Ω` is a forward difference of the
//! residual (one more period).
//!
//! Units SI; the sign convention is physics.md §1's.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use rub_dynamics::{
    ContactLaw, EquationsOfMotion, ModelOptions, OdeSystem, Reduction, SpinProfile, Unbalance,
};
use rub_model::System;

use crate::contact_rows::relative_displacement;
use crate::continuation::{newton, ContinuationSettings, Jacobians, Problem, Signature};
use crate::error::{Result, SteadyError};
use crate::floquet::{floquet, FloquetStability};
use crate::model::{laws_at_spin, SlipScaling};
use crate::shooting::{flow, recoverable, Derivatives, Flow};
use crate::stability::contact_mode_shape;

/// Default number of integration steps per period: on black-case-a's whirl and whip
/// (one period of the precession) the orbit lies within 2e-9 of the circular solution and
/// the multipliers within 1e-8 of `e^{λT}` (docs/analytic.md, "Periodic orbits by
/// shooting"); the global error falls as `N⁻⁴`.
pub const DEFAULT_STEPS_PER_PERIOD: usize = 2000;

/// Relative forward-difference step of `∂F/∂Ω`: one extra period per Jacobian (a
/// central difference would cost two). Truncation `h F''` and rounding `ε F/h` balance
/// near `h ~ ε^{1/2} ≈ 1.5e-8`; `∂F/∂Ω` only enters the continuation's predictor and
/// bordered corrector, whose converged points do not depend on it.
const SPIN_DIFFERENCE_STEP: f64 = 1.5e-8;

/// What a periodic model is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOptions {
    /// One contact law per contact (the friction must be regularised).
    pub contact_laws: Vec<ContactLaw>,
    /// How `v_ε` follows the spin.
    pub slip: SlipScaling,
    /// Unbalances: any makes the orbit forced, of period `2π/|Ω|`.
    pub unbalances: Vec<Unbalance>,
    /// Gravity `[g_x, g_y]` (m/s²), fixed frame.
    pub gravity: [f64; 2],
    /// Full coordinates or a modal reduction.
    pub reduction: Reduction,
    /// Integration steps per period, ≥ 10.
    pub steps_per_period: usize,
}

/// Whether the period is free or fixed by the unbalance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Forcing {
    /// No unbalance: the period is an unknown, with a phase condition.
    Autonomous,
    /// Unbalance: `T = 2π/|Ω|`, synchronous with the spin.
    Synchronous,
}

/// A converged periodic orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOrbit {
    /// Spin `Ω` (rad/s).
    pub spin: f64,
    /// Period `T` (s).
    pub period: f64,
    /// The state `[q, q̇, z]` at `t = 0`.
    pub state: Vec<f64>,
    /// `‖Φ_T(y₀) − y₀‖∞` over the states' scales (dimensionless).
    pub closure: f64,
    /// Its Floquet stability.
    pub stability: FloquetStability,
}

/// Orbits whose stability is kept for [`PeriodicModel::orbit`] (a continuation asks for
/// every converged point's stability, and the branch for its orbit after the run).
const KEPT_ORBITS: usize = 1024;

/// What the last integrations gave, keyed by the unknowns and the spin (bit for bit), so
/// that a residual, a Jacobian and a stability at one point integrate its period once.
#[derive(Debug, Clone, Default)]
struct FlowCache {
    /// The last flow with its derivatives.
    derivatives: Option<(Vec<f64>, f64, Flow)>,
    /// The last end state of a flow without them.
    plain: Option<(Vec<f64>, f64, Vec<f64>)>,
    /// `∂F/∂Ω` at the last Jacobian's point.
    by_spin: Option<(Vec<f64>, f64, Vec<f64>)>,
    /// Closure and stability of the last orbits asked for ([`KEPT_ORBITS`]).
    orbits: std::collections::VecDeque<(Vec<f64>, f64, f64, FloquetStability)>,
}

/// Whether `key` is `(unknowns, spin)` bit for bit.
fn same_point(key: (&[f64], f64), unknowns: &[f64], spin: f64) -> bool {
    key.1.to_bits() == spin.to_bits()
        && key.0.len() == unknowns.len()
        && key
            .0
            .iter()
            .zip(unknowns)
            .all(|(a, b)| a.to_bits() == b.to_bits())
}

/// The shooting equations of one rotor–stator model.
#[derive(Debug, Clone)]
pub struct PeriodicModel {
    equations: EquationsOfMotion,
    base_laws: Vec<ContactLaw>,
    radii: Vec<f64>,
    slip: SlipScaling,
    forcing: Forcing,
    steps: usize,
    n: usize,
    dim: usize,
    spin: f64,
    scales: Vec<f64>,
    clearance: f64,
    reference: Option<(Vec<f64>, Vec<f64>)>,
    cache: FlowCache,
    relative_x: DMatrix<f64>,
    relative_y: DMatrix<f64>,
}

impl PeriodicModel {
    /// The shooting equations of `system` with `options`.
    pub fn new(system: &System, options: &PeriodicOptions) -> Result<Self> {
        if options.steps_per_period < 10 {
            return Err(SteadyError::OutOfRange {
                name: "steps per period".into(),
                value: options.steps_per_period as f64,
                requirement: "must be at least 10".into(),
            });
        }
        if options
            .contact_laws
            .iter()
            .any(|law| law.friction().is_set_valued())
        {
            return Err(rub_dynamics::DynamicsError::SetValuedFriction {
                what: "the shooting model".into(),
                rule: "needs a smooth right-hand side: use a regularised friction law here".into(),
            }
            .into());
        }
        let equations = EquationsOfMotion::new(
            system,
            &ModelOptions {
                contact_laws: options.contact_laws.clone(),
                unbalances: options.unbalances.clone(),
                gravity: options.gravity,
                spin: SpinProfile::Constant { spin: 0.0 },
                reduction: options.reduction,
            },
        )?;
        let real = system.coupled().real_form();
        let forcing = if options.unbalances.iter().any(|u| u.mass_eccentricity > 0.0) {
            Forcing::Synchronous
        } else {
            Forcing::Autonomous
        };
        let contacts = system.contacts();
        let length = contacts
            .iter()
            .map(|c| c.clearance)
            .fold(f64::INFINITY, f64::min);
        let n = equations.n_coordinates();
        let dim = equations.state_dimension();
        let (relative_x, relative_y) = contact_maps(&equations, &real)?;
        let mut model = Self {
            base_laws: options.contact_laws.clone(),
            radii: contacts.iter().map(|c| c.radius).collect(),
            slip: options.slip,
            forcing,
            steps: options.steps_per_period,
            n,
            dim,
            spin: f64::NAN,
            scales: vec![length; dim],
            clearance: length,
            reference: None,
            cache: FlowCache::default(),
            relative_x,
            relative_y,
            equations,
        };
        model.set_spin(0.0)?;
        Ok(model)
    }

    /// Forced or autonomous.
    pub fn forcing(&self) -> Forcing {
        self.forcing
    }

    /// Length of the state `[q, q̇, z]`.
    pub fn state_dimension(&self) -> usize {
        self.dim
    }

    /// Number of generalised coordinates `n`.
    pub fn n_coordinates(&self) -> usize {
        self.n
    }

    /// The integrator's equations (at the last spin evaluated).
    pub fn equations(&self) -> &EquationsOfMotion {
        &self.equations
    }

    /// Relative displacement `(x, y)` (m) of contact `j` from coordinates `q`.
    pub fn contact_displacement(&self, contact: usize, coordinates: &[f64]) -> [f64; 2] {
        relative_displacement(&self.relative_x, &self.relative_y, contact, coordinates)
    }

    /// Sets the natural size of each state component (its units; > 0), used by the
    /// stage Newton's convergence test. By default every component has the least
    /// clearance as its size.
    pub fn set_scales(&mut self, scales: &[f64]) {
        self.scales = scales
            .iter()
            .map(|s| s.abs().max(f64::MIN_POSITIVE))
            .collect();
        self.cache = FlowCache::default();
    }

    /// Sets each state component's size from the model, for orbits of about one clearance
    /// at the contacts whirling at `|frequency|` (rad/s): a coordinate `q_j` gets
    /// `C_min / g_j`, `g_j` the largest contact displacement per unit `q_j` (floored at
    /// 1e-3 of the largest `g`, so a coordinate that hardly moves a contact does not get an
    /// unbounded size), its velocity `|frequency| · C_min / g_j`, any other state
    /// `C_min`. In SI units with modal coordinates the default (every component the least
    /// clearance) mismeasures velocities by `Ω` and modal amplitudes by their mass
    /// normalisation, and Newton's step limit of half a size then needs tens of damped
    /// iterations from rest.
    pub fn set_natural_scales(&mut self, frequency: f64) {
        let clearance = self.clearance;
        let gains: Vec<f64> = (0..self.n)
            .map(|col| {
                (0..self.relative_x.nrows())
                    .map(|c| self.relative_x[(c, col)].hypot(self.relative_y[(c, col)]))
                    .fold(0.0_f64, f64::max)
            })
            .collect();
        let largest = gains.iter().copied().fold(0.0_f64, f64::max);
        if !(largest > 0.0 && clearance.is_finite()) {
            return;
        }
        let mut scales = vec![clearance; self.dim];
        for (col, gain) in gains.iter().enumerate() {
            let size = clearance / gain.max(1e-3 * largest);
            scales[col] = size;
            scales[self.n + col] = frequency.abs().max(f64::MIN_POSITIVE) * size;
        }
        self.set_scales(&scales);
    }

    /// Puts the phase condition's section through `state` (autonomous orbits), at spin `Ω`.
    pub fn set_reference(&mut self, state: &[f64], spin: f64) -> Result<()> {
        self.set_spin(spin)?;
        let mut rates = vec![0.0; self.dim];
        self.equations.rhs(0.0, state, &mut rates);
        self.reference = Some((state.to_vec(), rates));
        Ok(())
    }

    /// The period of the unknowns at spin `Ω`: the last unknown, or `2π/|Ω|`.
    pub fn period_of(&self, unknowns: &[f64], spin: f64) -> f64 {
        match self.forcing {
            Forcing::Autonomous => unknowns[self.dim],
            Forcing::Synchronous => 2.0 * PI / spin.abs(),
        }
    }

    fn set_spin(&mut self, spin: f64) -> Result<()> {
        if spin.to_bits() != self.spin.to_bits() {
            let laws = laws_at_spin(&self.base_laws, &self.radii, self.slip, spin)?;
            self.equations.set_operating_point(spin, &laws)?;
            self.spin = spin;
        }
        Ok(())
    }

    /// The flow over one period from the unknowns, with the derivatives asked for (the
    /// last one with derivatives and the last one without are kept, [`FlowCache`]).
    fn flow_of(&mut self, unknowns: &[f64], spin: f64, derivatives: bool) -> Result<Flow> {
        if let Some((key, key_spin, cached)) = &self.cache.derivatives {
            if same_point((key, *key_spin), unknowns, spin) {
                return Ok(cached.clone());
            }
        }
        if let (false, Some((key, key_spin, end))) = (derivatives, &self.cache.plain) {
            if same_point((key, *key_spin), unknowns, spin) {
                return Ok(Flow {
                    end: end.clone(),
                    monodromy: None,
                    by_period: None,
                });
            }
        }
        let result = self.integrate(unknowns, spin, derivatives)?;
        if derivatives {
            self.cache.derivatives = Some((unknowns.to_vec(), spin, result.clone()));
        } else {
            self.cache.plain = Some((unknowns.to_vec(), spin, result.end.clone()));
        }
        Ok(result)
    }

    /// One period from the unknowns at spin `Ω` (no cache).
    fn integrate(&mut self, unknowns: &[f64], spin: f64, derivatives: bool) -> Result<Flow> {
        self.set_spin(spin)?;
        let period = self.period_of(unknowns, spin);
        if !(period.is_finite() && period > 0.0) {
            return Err(SteadyError::OutOfRange {
                name: "period".into(),
                value: period,
                requirement: "must be finite and > 0 (a forced orbit needs a spin ≠ 0)".into(),
            });
        }
        let kind = match (derivatives, self.forcing) {
            (false, _) => Derivatives::None,
            (true, Forcing::Synchronous) => Derivatives::State,
            (true, Forcing::Autonomous) => Derivatives::StateAndPeriod,
        };
        let state = &unknowns[..self.dim];
        flow(
            &mut self.equations,
            state,
            period,
            self.steps,
            &self.scales,
            kind,
        )
        .map_err(|error| with_spin(error, spin))
    }

    fn residual_from(&self, unknowns: &[f64], end: &[f64], out: &mut [f64]) {
        let dim = self.dim;
        for idx in 0..dim {
            out[idx] = end[idx] - unknowns[idx];
        }
        if self.forcing == Forcing::Autonomous {
            out[dim] = match &self.reference {
                Some((point, rates)) => (0..dim)
                    .map(|idx| rates[idx] * (unknowns[idx] - point[idx]))
                    .sum(),
                None => 0.0,
            };
        }
    }

    /// The Floquet stability of the orbit through `unknowns` at spin `Ω`.
    pub fn stability(&mut self, unknowns: &[f64], spin: f64) -> Result<FloquetStability> {
        self.kept_orbit(unknowns, spin)
            .map(|(_, stability)| stability)
    }

    /// Closure and stability of the orbit through `unknowns` at `Ω`, from the orbits kept
    /// ([`KEPT_ORBITS`]) or computed and kept.
    fn kept_orbit(&mut self, unknowns: &[f64], spin: f64) -> Result<(f64, FloquetStability)> {
        let kept = self
            .cache
            .orbits
            .iter()
            .find(|(key, key_spin, _, _)| same_point((key, *key_spin), unknowns, spin));
        if let Some((_, _, closure, stability)) = kept {
            return Ok((*closure, stability.clone()));
        }
        let result = self.flow_of(unknowns, spin, true)?;
        let closure = (0..self.dim)
            .map(|i| (result.end[i] - unknowns[i]).abs() / self.scales[i])
            .fold(0.0_f64, f64::max);
        let stability = self.floquet_of(&result, unknowns, spin)?;
        if self.cache.orbits.len() >= KEPT_ORBITS {
            self.cache.orbits.pop_front();
        }
        self.cache
            .orbits
            .push_back((unknowns.to_vec(), spin, closure, stability.clone()));
        Ok((closure, stability))
    }

    /// The Floquet stability from the flow `result` of the orbit through `unknowns`.
    fn floquet_of(&self, result: &Flow, unknowns: &[f64], spin: f64) -> Result<FloquetStability> {
        let monodromy = result.monodromy.as_ref().ok_or(SteadyError::Singular {
            what: "monodromy".into(),
            spin,
        })?;
        let period = self.period_of(unknowns, spin);
        let coordinates = &unknowns[..self.n];
        let (relative_x, relative_y) = (&self.relative_x, &self.relative_y);
        floquet(
            monodromy,
            period,
            self.forcing == Forcing::Autonomous,
            spin,
            |vector| contact_mode_shape(relative_x, relative_y, coordinates, vector),
        )
    }

    /// The converged orbit through `unknowns` at spin `Ω`, its closure and stability.
    pub fn orbit(&mut self, unknowns: &[f64], spin: f64) -> Result<PeriodicOrbit> {
        let (closure, stability) = self.kept_orbit(unknowns, spin)?;
        Ok(PeriodicOrbit {
            spin,
            period: self.period_of(unknowns, spin),
            state: unknowns[..self.dim].to_vec(),
            closure,
            stability,
        })
    }

    /// Continuation settings for this model around `unknowns`: the component scales, the
    /// period's own scale, a spin scale of `|Ω|`.
    pub fn settings(&self, unknowns: &[f64], spin: f64) -> ContinuationSettings {
        let mut scales = self.scales.clone();
        if self.forcing == Forcing::Autonomous {
            scales.push(unknowns[self.dim].abs().max(f64::MIN_POSITIVE));
        }
        ContinuationSettings {
            unknown_scales: scales,
            parameter_scale: spin.abs().max(f64::MIN_POSITIVE),
            parameter_range: (f64::NEG_INFINITY, f64::INFINITY),
            initial_step: 0.02,
            min_step: 1e-6,
            max_step: 0.1,
            max_points: 200,
            tolerance: 1e-11,
            max_iterations: 8,
            max_turn: 0.3,
        }
    }
}

/// The contact maps of the equations' coordinates: the real form's relative maps
/// projected on the reduction basis when there is one.
fn contact_maps(
    equations: &EquationsOfMotion,
    real: &rub_model::RealForm,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let x = &real.rotor_contact_x - &real.stator_contact_x;
    let y = &real.rotor_contact_y - &real.stator_contact_y;
    Ok(match equations.reduction_basis() {
        Some(basis) => (&x * basis, &y * basis),
        None => (x, y),
    })
}

/// Labels a stage failure with the spin it happened at.
fn with_spin(error: SteadyError, spin: f64) -> SteadyError {
    match error {
        SteadyError::Singular { what, .. } => SteadyError::Singular { what, spin },
        SteadyError::NewtonFailed {
            iterations,
            last_step,
            residual,
            ..
        } => SteadyError::NewtonFailed {
            spin,
            iterations,
            last_step,
            residual,
        },
        other => other,
    }
}

impl Problem for PeriodicModel {
    type Error = SteadyError;

    /// `dim + 1` unknowns `[y₀, T]` (autonomous) or `dim` (forced).
    fn size(&self) -> usize {
        match self.forcing {
            Forcing::Autonomous => self.dim + 1,
            Forcing::Synchronous => self.dim,
        }
    }

    /// A period whose integration fails (a stage Newton that does not converge even on
    /// halved steps, far from the orbit) gives a residual of NaN: the continuation's
    /// corrector then refuses the step and halves it instead of ending the branch.
    fn residual(&mut self, unknowns: &[f64], spin: f64, out: &mut [f64]) -> Result<()> {
        match recoverable(self.flow_of(unknowns, spin, false))? {
            Some(result) => self.residual_from(unknowns, &result.end, out),
            None => out.fill(f64::NAN),
        }
        Ok(())
    }

    fn jacobian(&mut self, unknowns: &[f64], spin: f64, out: &mut Jacobians) -> Result<()> {
        let (by_unknowns, by_parameter) = (&mut out.by_unknowns, &mut out.by_parameter);
        let dim = self.dim;
        let Some(result) = recoverable(self.flow_of(unknowns, spin, true))? else {
            by_unknowns.fill(f64::NAN);
            by_parameter.fill(f64::NAN);
            return Ok(());
        };
        let monodromy = result.monodromy.as_ref().ok_or(SteadyError::Singular {
            what: "monodromy".into(),
            spin,
        })?;
        by_unknowns.fill(0.0);
        by_unknowns
            .view_mut((0, 0), (dim, dim))
            .copy_from(monodromy);
        for idx in 0..dim {
            by_unknowns[(idx, idx)] -= 1.0;
        }
        if let (Some(by_period), Some((_, rates))) = (&result.by_period, &self.reference) {
            for idx in 0..dim {
                by_unknowns[(idx, dim)] = by_period[idx];
                by_unknowns[(dim, idx)] = rates[idx];
            }
        }
        if let Some((key, key_spin, by_spin)) = &self.cache.by_spin {
            if same_point((key, *key_spin), unknowns, spin) {
                by_parameter.copy_from_slice(by_spin);
                return Ok(());
            }
        }
        let step = SPIN_DIFFERENCE_STEP * spin.abs().max(1e-300);
        let size = self.size();
        let (mut plus, mut here) = (vec![0.0; size], vec![0.0; size]);
        self.residual_from(unknowns, &result.end, &mut here);
        let end = self.integrate(unknowns, spin + step, false)?.end;
        self.residual_from(unknowns, &end, &mut plus);
        for idx in 0..size {
            by_parameter[idx] = (plus[idx] - here[idx]) / step;
        }
        self.cache.by_spin = Some((
            unknowns.to_vec(),
            spin,
            by_parameter.iter().copied().collect(),
        ));
        Ok(())
    }

    /// A Jacobian is a monodromy: `dim` more columns through every stage of the period.
    fn costly_jacobian(&self) -> bool {
        true
    }

    /// Every converged point is admissible; the phase condition's section moves to it.
    fn admissible(&mut self, unknowns: &[f64], spin: f64) -> bool {
        if self.forcing == Forcing::Autonomous {
            return self.set_reference(&unknowns[..self.dim], spin).is_ok();
        }
        true
    }

    fn signature(&mut self, unknowns: &[f64], spin: f64) -> Option<Signature> {
        self.stability(unknowns, spin).ok().map(|s| s.signature())
    }
}

/// Newton on the shooting equations at spin `Ω` from `state` (and, autonomous, the
/// period guess `period`, s; ignored when forced): the converged orbit and its Floquet
/// stability. The phase condition's section goes through `state`.
pub fn solve_periodic(
    model: &mut PeriodicModel,
    state: &[f64],
    period: f64,
    spin: f64,
) -> Result<PeriodicOrbit> {
    let mut unknowns = state.to_vec();
    if model.forcing == Forcing::Autonomous {
        model.set_reference(state, spin)?;
        unknowns.push(period);
    }
    let settings = model.settings(&unknowns, spin);
    let solved = newton(model, &unknowns, spin, &settings)?;
    model.orbit(&solved, spin)
}
