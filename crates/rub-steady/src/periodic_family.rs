//! Periodic orbits continued in a model parameter at a fixed spin: the homotopy that
//! carries the free-period whirl and whip of an isotropic model onto an anisotropic or
//! gravity-loaded one, and the continuation in any numeric config key
//! (docs/analytic.md, "Periodic orbits by shooting").
//!
//! [`PeriodicFamily`] is the shooting problem of [`crate::periodic`] with the spin held
//! and a parameter `p` that selects the model: the caller builds the [`PeriodicModel`] at
//! each `p` (a blend of the model and its isotropic average, or the config with one key
//! set). `∂F/∂p` is a forward difference of the residual of the models at `p` and
//! `p + h`, `h = 10⁻⁷ max(|p|, p_scale)`: like the spin difference of the shooting
//! Jacobian it enters only the predictor and the bordered corrector, whose converged
//! points do not depend on it.
//!
//! **Homotopy seed** ([`homotopy_to_model`]). An autonomous orbit needs a start close to
//! it. The isotropic average of the model (x and y supports averaged, cross-plane terms
//! dropped, no gravity) has circular whirl and whip, the rotating-frame equilibria of the
//! circular branches, whose state `y₀` and period `T = 2π/|ω|` start Newton on the
//! shooting equations. The blend `s` multiplies the anisotropy (every support matrix
//! `K̄ + s(K − K̄)`, [`rub_model::System::with_anisotropy_scaled`]) and the gravity
//! (`s g`); the orbit is continued by pseudo-arclength from `s = 0` to `s = 1`, where it
//! is the orbit of the model itself. A fold in `s` before `s = 1` means the circular
//! orbit has no counterpart on the model there: the seed is reported as lost.

use rub_model::System;

use crate::continuation::{
    continue_branch, newton, ContinuationSettings, Jacobians, Problem, Signature,
};
use crate::error::{Result, SteadyError};
use crate::periodic::{Forcing, PeriodicModel, PeriodicOptions, PeriodicOrbit};
use crate::periodic_branch::OrbitFamily;

/// Relative forward-difference step of `∂F/∂p` (as the spin difference of the shooting
/// Jacobian: truncation and rounding balance near `ε^{1/2}`; a little larger because the
/// model is rebuilt at `p + h`, whose matrices carry their own rounding).
const PARAMETER_DIFFERENCE_STEP: f64 = 1e-7;

/// Models kept built: the corrector evaluates at `p` and `p + h` in turn.
const CACHED_MODELS: usize = 4;

/// The shooting problem at a fixed spin in a parameter `p` that selects the model.
pub struct PeriodicFamily<B>
where
    B: FnMut(f64) -> Result<PeriodicModel>,
{
    build: B,
    spin: f64,
    forcing: Forcing,
    dim: usize,
    parameter_scale: f64,
    reference: Option<Vec<f64>>,
    models: Vec<(u64, PeriodicModel)>,
}

impl<B> PeriodicFamily<B>
where
    B: FnMut(f64) -> Result<PeriodicModel>,
{
    /// The family `build(p)` at spin `spin` (rad/s); `parameter_scale` (> 0, the unit of
    /// `p`'s natural size) weighs `p` in the arclength and sets the difference step near
    /// `p = 0`. The model at `at` fixes the forcing and the state dimension.
    pub fn new(mut build: B, spin: f64, at: f64, parameter_scale: f64) -> Result<Self> {
        let model = build(at)?;
        Ok(Self {
            forcing: model.forcing(),
            dim: model.state_dimension(),
            spin,
            parameter_scale: parameter_scale.abs().max(f64::MIN_POSITIVE),
            reference: None,
            models: vec![(at.to_bits(), model)],
            build,
        })
    }

    /// The fixed spin (rad/s).
    pub fn spin(&self) -> f64 {
        self.spin
    }

    /// The model at `p`, built once and kept among the last few.
    pub fn model_at(&mut self, parameter: f64) -> Result<&mut PeriodicModel> {
        let key = parameter.to_bits();
        let idx = match self.models.iter().position(|(k, _)| *k == key) {
            Some(idx) => idx,
            None => {
                let mut model = (self.build)(parameter)?;
                if let Some(reference) = &self.reference {
                    model.set_reference(reference, self.spin)?;
                }
                if self.models.len() >= CACHED_MODELS {
                    self.models.remove(0);
                }
                self.models.push((key, model));
                self.models.len() - 1
            }
        };
        Ok(&mut self.models[idx].1)
    }

    fn step(&self, parameter: f64) -> f64 {
        PARAMETER_DIFFERENCE_STEP * parameter.abs().max(self.parameter_scale)
    }
}

impl<B> Problem for PeriodicFamily<B>
where
    B: FnMut(f64) -> Result<PeriodicModel>,
{
    type Error = SteadyError;

    fn size(&self) -> usize {
        match self.forcing {
            Forcing::Autonomous => self.dim + 1,
            Forcing::Synchronous => self.dim,
        }
    }

    /// A corrector iterate with a period ≤ 0 (Newton far from the orbit) gives a residual
    /// of NaN: the continuation refuses the step and halves it.
    fn residual(&mut self, unknowns: &[f64], parameter: f64, out: &mut [f64]) -> Result<()> {
        let spin = self.spin;
        if self.forcing == Forcing::Autonomous
            && !(unknowns[self.dim].is_finite() && unknowns[self.dim] > 0.0)
        {
            out.fill(f64::NAN);
            return Ok(());
        }
        self.model_at(parameter)?.residual(unknowns, spin, out)
    }

    fn jacobian(&mut self, unknowns: &[f64], parameter: f64, out: &mut Jacobians) -> Result<()> {
        let spin = self.spin;
        let size = self.size();
        if self.forcing == Forcing::Autonomous
            && !(unknowns[self.dim].is_finite() && unknowns[self.dim] > 0.0)
        {
            out.by_unknowns.fill(f64::NAN);
            out.by_parameter.fill(f64::NAN);
            return Ok(());
        }
        // The model's own `∂F/∂p` is its spin derivative, replaced by the differences.
        let model = self.model_at(parameter)?;
        model.jacobian(unknowns, spin, out)?;
        let mut here = vec![0.0; size];
        model.residual(unknowns, spin, &mut here)?;
        let step = self.step(parameter);
        let mut plus = vec![0.0; size];
        self.model_at(parameter + step)?
            .residual(unknowns, spin, &mut plus)?;
        for idx in 0..size {
            out.by_parameter[idx] = (plus[idx] - here[idx]) / step;
        }
        Ok(())
    }

    /// The phase condition's section moves to every converged point (autonomous orbits),
    /// in every model kept.
    fn admissible(&mut self, unknowns: &[f64], parameter: f64) -> bool {
        if self.forcing == Forcing::Autonomous {
            self.reference = Some(unknowns[..self.dim].to_vec());
            return self.set_reference(&unknowns[..self.dim], parameter).is_ok();
        }
        true
    }

    fn signature(&mut self, unknowns: &[f64], parameter: f64) -> Option<Signature> {
        let spin = self.spin;
        self.model_at(parameter)
            .ok()?
            .stability(unknowns, spin)
            .ok()
            .map(|s| s.signature())
    }

    /// A parameter whose model cannot be built (the config's rule refuses the value) is
    /// outside the valid range.
    fn check_parameter(&mut self, parameter: f64) -> Result<()> {
        self.model_at(parameter).map(|_| ())
    }
}

impl<B> OrbitFamily for PeriodicFamily<B>
where
    B: FnMut(f64) -> Result<PeriodicModel>,
{
    fn forcing(&self) -> Forcing {
        self.forcing
    }

    fn state_dimension(&self) -> usize {
        self.dim
    }

    fn period_of(&self, unknowns: &[f64], _parameter: f64) -> f64 {
        match self.forcing {
            Forcing::Autonomous => unknowns[self.dim],
            Forcing::Synchronous => 2.0 * std::f64::consts::PI / self.spin.abs(),
        }
    }

    fn set_reference(&mut self, state: &[f64], _parameter: f64) -> Result<()> {
        self.reference = Some(state.to_vec());
        let spin = self.spin;
        for (_, model) in &mut self.models {
            model.set_reference(state, spin)?;
        }
        Ok(())
    }

    fn orbit(&mut self, unknowns: &[f64], parameter: f64) -> Result<PeriodicOrbit> {
        let spin = self.spin;
        self.model_at(parameter)?.orbit(unknowns, spin)
    }

    fn settings(&mut self, unknowns: &[f64], parameter: f64) -> Result<ContinuationSettings> {
        let spin = self.spin;
        let scale = self.parameter_scale;
        let mut settings = PeriodicModel::settings(self.model_at(parameter)?, unknowns, spin);
        settings.parameter_scale = scale;
        Ok(settings)
    }
}

/// How an isotropic orbit reached the model.
#[derive(Debug, Clone, PartialEq)]
pub struct HomotopyOutcome {
    /// The orbit of the isotropic average (`s = 0`), solved by shooting from the start.
    pub isotropic: PeriodicOrbit,
    /// The orbit of the model (`s = 1`), when the continuation reached it.
    pub orbit: Option<PeriodicOrbit>,
    /// Points of the continuation in `s` (the start included).
    pub steps: usize,
    /// The largest `s` reached.
    pub reached: f64,
    /// Why it did not reach `s = 1`.
    pub lost: Option<String>,
}

/// The blend of `system` at `s`: anisotropy and gravity scaled by `s`, unbalance kept.
fn blended(system: &System, options: &PeriodicOptions, s: f64) -> Result<PeriodicModel> {
    if s == 1.0 {
        return PeriodicModel::new(system, options);
    }
    let mut at = options.clone();
    at.gravity = [s * options.gravity[0], s * options.gravity[1]];
    PeriodicModel::new(&system.with_anisotropy_scaled(s), &at)
}

/// Carries the orbit through `state` with period guess `period` (s) at spin `spin` of the
/// isotropic average of `system` (no gravity) onto `system` with its gravity: Newton at
/// `s = 0`, pseudo-arclength continuation in `s` up to 1, Newton at `s = 1` from the
/// interpolation of the two points around it. `options.unbalances` must be empty (an
/// unbalanced model's orbits are synchronous and start from rest).
pub fn homotopy_to_model(
    system: &System,
    options: &PeriodicOptions,
    state: &[f64],
    period: f64,
    spin: f64,
) -> Result<HomotopyOutcome> {
    let mut family = PeriodicFamily::new(|s| blended(system, options, s), spin, 0.0, 1.0)?;
    if family.forcing() != Forcing::Autonomous {
        return Err(SteadyError::OutOfRange {
            name: "unbalance".into(),
            value: options
                .unbalances
                .iter()
                .map(|u| u.mass_eccentricity)
                .fold(0.0, f64::max),
            requirement: "must be absent for a free-period homotopy seed".into(),
        });
    }
    let mut start = state.to_vec();
    start.push(period);
    family.set_reference(state, 0.0)?;
    let settings = family.settings(&start, 0.0)?;
    let solved = newton(&mut family, &start, 0.0, &settings)?;
    let isotropic = family.orbit(&solved, 0.0)?;
    family.set_reference(&solved[..family.state_dimension()], 0.0)?;
    let mut settings = family.settings(&solved, 0.0)?;
    settings.parameter_range = (-0.5, 1.0);
    settings.initial_step = 0.05;
    settings.max_step = 0.25;
    let run = continue_branch(&mut family, &solved, 0.0, 1.0, &settings)?;
    let reached = run
        .points
        .iter()
        .map(|p| p.parameter)
        .fold(f64::NEG_INFINITY, f64::max);
    let steps = run.points.len();
    let beyond = run.points.iter().position(|p| p.parameter >= 1.0);
    let Some(end) = beyond.filter(|idx| *idx > 0) else {
        let why = match (&run.failure, run.folds.first()) {
            (_, Some(fold)) => format!(
                "the orbit folds back in the homotopy at s = {:.6} (no counterpart on the model)",
                fold.parameter
            ),
            (Some(message), None) => format!("{:?} at s = {reached:.6}: {message}", run.stop),
            (None, None) => format!("{:?} at s = {reached:.6}", run.stop),
        };
        return Ok(HomotopyOutcome {
            isotropic,
            orbit: None,
            steps,
            reached,
            lost: Some(why),
        });
    };
    let (a, b) = (&run.points[end - 1], &run.points[end]);
    let t = (1.0 - a.parameter) / (b.parameter - a.parameter);
    let guess: Vec<f64> = a
        .unknowns
        .iter()
        .zip(&b.unknowns)
        .map(|(x, y)| x + t * (y - x))
        .collect();
    family.set_reference(&guess[..family.state_dimension()], 1.0)?;
    let settings = family.settings(&guess, 1.0)?;
    let at_one = newton(&mut family, &guess, 1.0, &settings)?;
    let orbit = family.orbit(&at_one, 1.0)?;
    Ok(HomotopyOutcome {
        isotropic,
        orbit: Some(orbit),
        steps,
        reached: reached.min(1.0),
        lost: None,
    })
}

/// One autonomous branch of the model seeded from a circular branch of its isotropic
/// average.
#[derive(Debug, Clone, PartialEq)]
pub struct SeededPeriodicBranch {
    /// Index of the circular branch in the isotropic average's report.
    pub circular_branch: usize,
    /// That branch's own seed (whirl or whip).
    pub seed: crate::branches::Seed,
    /// Spin (rad/s) of the circular orbit carried onto the model.
    pub seed_spin: f64,
    /// The homotopy from the circular orbit to the model's orbit (`None` when Newton on
    /// the isotropic average's shooting equations failed).
    pub homotopy: Option<HomotopyOutcome>,
    /// The model's orbits continued in spin over the range (when the homotopy reached
    /// the model).
    pub branch: Option<crate::periodic_branch::PeriodicBranch>,
    /// Why there is no branch.
    pub lost: Option<String>,
}

/// The point of a circular branch that seeds it: the middle of its first stable
/// segment (a stable whirl or whip is the motion a sweep sees), else the middle point.
fn seed_point(report: &crate::branches::BranchReport, idx: usize) -> usize {
    let branch = &report.branches[idx];
    report
        .stable_segments
        .iter()
        .find(|segment| segment.branch == idx)
        .map_or(branch.points.len() / 2, |segment| {
            (segment.points.0 + segment.points.1) / 2
        })
}

/// The free-period orbits of `system` (anisotropic supports, gravity; `options` without
/// unbalance) seeded from every circular branch of `report`, the circular branches of
/// its isotropic average with the same contact laws: each branch's seed point
/// (`seed_point`) carried onto the model by [`homotopy_to_model`], then continued in
/// spin down to the range's lower end and from there up through the range
/// (`max_points` points a run).
pub fn trace_autonomous(
    system: &System,
    options: &PeriodicOptions,
    report: &crate::branches::BranchReport,
    spin_range: (f64, f64),
    max_points: usize,
) -> Result<Vec<SeededPeriodicBranch>> {
    let mut model = PeriodicModel::new(system, options)?;
    let mut out = Vec::new();
    for (idx, circular) in report.branches.iter().enumerate() {
        let Some(point) = circular.points.get(seed_point(report, idx)) else {
            continue;
        };
        let solution = &point.solution;
        let period = 2.0 * std::f64::consts::PI / solution.precession.abs();
        let homotopy = homotopy_to_model(system, options, &solution.state, period, solution.spin);
        let (homotopy, branch, lost) = match homotopy {
            Err(error) => (
                None,
                None,
                Some(format!("shooting on the circular orbit: {error}")),
            ),
            Ok(outcome) => match &outcome.orbit {
                None => {
                    let lost = outcome.lost.clone();
                    (Some(outcome), None, lost)
                }
                Some(orbit) => match spin_branch(&mut model, orbit, spin_range, max_points) {
                    Ok(branch) => (Some(outcome), Some(branch), None),
                    Err(error) => (
                        Some(outcome),
                        None,
                        Some(format!("continuation in spin: {error}")),
                    ),
                },
            },
        };
        out.push(SeededPeriodicBranch {
            circular_branch: idx,
            seed: circular.seed.clone(),
            seed_spin: solution.spin,
            homotopy,
            branch,
            lost,
        });
    }
    Ok(out)
}

/// The branch through `orbit` over `spin_range`: [`trace_periodic_over`] in spin.
fn spin_branch(
    model: &mut PeriodicModel,
    orbit: &PeriodicOrbit,
    spin_range: (f64, f64),
    max_points: usize,
) -> Result<crate::periodic_branch::PeriodicBranch> {
    trace_periodic_over(model, orbit, orbit.spin, spin_range, max_points).map(|(branch, _)| branch)
}

/// The branch of `family` through `orbit` (at parameter `from`) over the whole `range`:
/// continued down from it and up from it, the two runs joined at `orbit` (points in
/// increasing order where the branch does not fold; crossings and stable segments of the
/// joined branch). The stop is the upper run's; a lower run that ended otherwise than at
/// the range is named in `failure`. Returns the branch and the parameter of every point.
pub fn trace_periodic_over<M: OrbitFamily>(
    family: &mut M,
    orbit: &PeriodicOrbit,
    from: f64,
    range: (f64, f64),
    max_points: usize,
) -> Result<(crate::periodic_branch::PeriodicBranch, Vec<f64>)> {
    use crate::periodic_branch::{segments, trace_periodic_in, PeriodicBranch};
    let (down, down_values) = trace_periodic_in(family, orbit, from, range, -1.0, max_points)?;
    let (up, up_values) = trace_periodic_in(family, orbit, from, range, 1.0, max_points)?;
    let n_down = down.points.len();
    let mut points: Vec<PeriodicOrbit> = down.points.into_iter().rev().collect();
    let mut values: Vec<f64> = down_values.into_iter().rev().collect();
    points.extend(up.points.into_iter().skip(1));
    values.extend(up_values.into_iter().skip(1));
    // A crossing after point k of the lower run lies between its points k and k + 1,
    // which are n_down − 1 − k and n_down − 2 − k of the joined branch.
    let mut bifurcations: Vec<_> = down
        .bifurcations
        .into_iter()
        .rev()
        .map(|mut b| {
            b.after_point = n_down - 2 - b.after_point;
            b
        })
        .collect();
    bifurcations.extend(up.bifurcations.into_iter().map(|mut b| {
        b.after_point += n_down - 1;
        b
    }));
    let segments = segments(&points, &values, &bifurcations);
    let lower = match (down.stop, down.failure) {
        (crate::continuation::StopReason::ParameterRange, _) => None,
        (stop, Some(message)) => Some(format!("lower end: {stop:?}: {message}")),
        (stop, None) => Some(format!("lower end: {stop:?}")),
    };
    let failure = match (lower, up.failure) {
        (None, upper) => upper,
        (Some(lower), None) => Some(lower),
        (Some(lower), Some(upper)) => Some(format!("{upper}; {lower}")),
    };
    Ok((
        PeriodicBranch {
            points,
            bifurcations,
            segments,
            stop: up.stop,
            failure,
        },
        values,
    ))
}
