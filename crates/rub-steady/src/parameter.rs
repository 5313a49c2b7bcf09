//! Continuation of steady solutions in any model parameter `p` at a fixed spin: the
//! caller supplies `build(p)`, the rotating-frame model at parameter value `p` (for the
//! CLI: the config with one numeric key set, by the sweep grid's key resolution), and
//! the continuation runs on `F(y₀, ω; p) = 0` with `∂F/∂p` by central differences of
//! models built at `p ± h`, `h = 1e-6 |p|` (one-sided within `h` of the edge of the
//! parameter's valid range; the residual is smooth in the
//! model's parameters: stiffness, mass and friction enter polynomially or through
//! `tanh`, so the `O(h²)` truncation and `ε/h` rounding stay near 1e-10 relative).
//!
//! Every point is linearised with its own model ([`crate::stability()`]); the least-damped
//! eigenvalue's crossings of the imaginary axis between points give the Hopf points
//! (complex) and the real crossings (folds and branch points; folds in `p` are located by
//! the continuation itself).

use crate::branches::BranchPoint;
use crate::continuation::{
    continue_branch, joined_points, ContinuationWork, FoldPoint, Jacobians, Problem, StopReason,
};
use crate::error::{Result, SteadyError};
use crate::model::SteadyModel;
use crate::solution::{describe, scaled_settings, SteadySolution};
use crate::stability::stability;

/// A branch traced in `p` at fixed spin.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBranch {
    /// Parameter value of each point (in the key's unit), ordered along the branch.
    pub parameter: Vec<f64>,
    /// The steady solution and its stability at each point (`solution.spin` is the fixed spin).
    pub points: Vec<BranchPoint>,
    /// Folds in `p`: `(p, ω)` (unit of the key, rad/s).
    pub folds: Vec<(f64, f64)>,
    /// Hopf points: `(p, modulation frequency |Im λ|)` (unit of the key, rad/s),
    /// interpolated on the least-damped eigenvalue's real part.
    pub hopf: Vec<(f64, f64)>,
    /// Real eigenvalue crossings away from a fold (branch points), `p`.
    pub real_crossings: Vec<f64>,
    /// Why each end stopped.
    pub stops: [StopReason; 2],
    /// The failed evaluation's message at an end that stopped with `StopReason::Failed`,
    /// the rule of the valid range at one that stopped with `StopReason::RangeEdge`.
    pub failures: [Option<String>; 2],
    /// Continuation work (both directions).
    pub work: ContinuationWork,
    /// Models built (calls of `build`, refused ones included), for the continuation and
    /// the points' stability.
    pub builds: u64,
}

/// Models kept by [`InParameter`]: a corrector iteration needs `p`, `p + h` and `p − h`,
/// and the check of its parameter and its residual come before them at `p`.
const CACHED_MODELS: usize = 4;

struct InParameter<F> {
    build: F,
    spin: f64,
    size: usize,
    /// The last [`CACHED_MODELS`] models built, keyed by the parameter's bits, the most
    /// recent last.
    cached: Vec<(u64, SteadyModel)>,
    /// Calls of `build` (each a model built, or refused).
    builds: u64,
}

impl<F: FnMut(f64) -> Result<SteadyModel>> InParameter<F> {
    fn model(&mut self, p: f64) -> Result<&mut SteadyModel> {
        let key = p.to_bits();
        let position = match self.cached.iter().position(|c| c.0 == key) {
            Some(position) => position,
            None => self.built(p)?,
        };
        Ok(&mut self.cached[position].1)
    }

    /// Builds the model at `p` into the cache (dropping the oldest), its index there.
    fn built(&mut self, p: f64) -> Result<usize> {
        self.builds += 1;
        let model = (self.build)(p)?;
        if model.size() != self.size {
            return Err(SteadyError::OutOfRange {
                name: "continuation parameter".into(),
                value: p,
                requirement: format!(
                    "changes the model's size ({} unknowns, not {}): only numeric keys \
                     that keep the model's structure can be continued",
                    model.size(),
                    self.size
                ),
            });
        }
        if self.cached.len() == CACHED_MODELS {
            self.cached.remove(0);
        }
        self.cached.push((p.to_bits(), model));
        Ok(self.cached.len() - 1)
    }
}

impl<F: FnMut(f64) -> Result<SteadyModel>> Problem for InParameter<F> {
    type Error = SteadyError;
    fn size(&self) -> usize {
        self.size
    }
    fn residual(&mut self, u: &[f64], p: f64, out: &mut [f64]) -> Result<()> {
        let spin = self.spin;
        self.model(p)?.residual(u, spin, out)
    }
    fn jacobian(&mut self, u: &[f64], p: f64, out: &mut Jacobians) -> Result<()> {
        let spin = self.spin;
        let n = self.size;
        let h = 1e-6 * p.abs().max(1e-300);
        let mut plus = vec![0.0; n];
        let mut minus = vec![0.0; n];
        // Central differences; one-sided, from `p` itself, where `p ± h` falls outside
        // the valid range (a point within `h` of its edge).
        let (mut high, mut low) = (p + h, p - h);
        if self.check_parameter(high).is_err() {
            high = p;
        } else if self.check_parameter(low).is_err() {
            low = p;
        }
        self.model(high)?.residual(u, spin, &mut plus)?;
        self.model(low)?.residual(u, spin, &mut minus)?;
        // The model's own `∂F/∂p` is its spin derivative, replaced by the differences.
        self.model(p)?.jacobian(u, spin, out)?;
        for idx in 0..n {
            out.by_parameter[idx] = (plus[idx] - minus[idx]) / (high - low);
        }
        Ok(())
    }
    /// The model builds at `p` (`build` refuses parameters outside the valid range).
    fn check_parameter(&mut self, p: f64) -> Result<()> {
        self.model(p).map(|_| ())
    }
    /// Every contact pressed, the precession backward.
    fn admissible(&mut self, u: &[f64], p: f64) -> bool {
        let spin = self.spin;
        let Ok(model) = self.model(p) else {
            return false;
        };
        let dim = model.state_dimension();
        if u[dim] >= 0.0 {
            return false;
        }
        match model.contact_states(&u[..dim], spin) {
            Ok(states) => states.iter().all(|c| c.normal_force > 0.0),
            Err(_) => false,
        }
    }
}

/// Traces the branch through `seed` (a converged solution of `build(p0)` at the seed's
/// spin) both ways in `p` over `range` (`range.0 < p0 < range.1` not required: the run
/// stops at the first point outside), at most `max_points` per direction.
pub fn trace_in_parameter<F>(
    build: F,
    seed: &SteadySolution,
    p0: f64,
    range: (f64, f64),
    max_points: usize,
) -> Result<ParameterBranch>
where
    F: FnMut(f64) -> Result<SteadyModel>,
{
    if !(range.0.is_finite() && range.1.is_finite() && range.0 < range.1) {
        return Err(SteadyError::OutOfRange {
            name: "parameter range".into(),
            value: range.0,
            requirement: format!("must satisfy min < max (max = {})", range.1),
        });
    }
    let spin = seed.spin;
    let mut problem = InParameter {
        build,
        spin,
        size: seed.state.len() + 1,
        cached: Vec::with_capacity(CACHED_MODELS),
        builds: 0,
    };
    let mut settings = {
        let model = problem.model(p0)?;
        let mut settings = scaled_settings(model, &seed.state, seed.precession, spin);
        floor_scales(&mut settings.unknown_scales, model.n_coordinates());
        settings
    };
    settings.parameter_scale = p0.abs().max(1e-3 * (range.1 - range.0).abs());
    settings.parameter_range = range;
    settings.max_points = max_points;
    let mut unknowns = seed.state.clone();
    unknowns.push(seed.precession);
    let down = continue_branch(&mut problem, &unknowns, p0, -1.0, &settings)?;
    let up = continue_branch(&mut problem, &unknowns, p0, 1.0, &settings)?;
    let raw = joined_points(&down, &up);
    let mut parameter = Vec::with_capacity(raw.len());
    let mut points = Vec::with_capacity(raw.len());
    for (u, p) in &raw {
        let model = problem.model(*p)?;
        let dim = model.state_dimension();
        let solution = describe(model, &u[..dim], u[dim], spin)?;
        let stability = stability(model, &u[..dim], u[dim], spin)?;
        parameter.push(*p);
        points.push(BranchPoint {
            solution,
            stability,
        });
    }
    let dim = seed.state.len();
    let fold_of = |f: &FoldPoint| (f.parameter, f.unknowns[dim]);
    let mut folds: Vec<(f64, f64)> = down.folds.iter().chain(&up.folds).map(fold_of).collect();
    folds.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Index along the branch of the point before each fold (the down run is reversed).
    let n_down = down.points.len();
    let fold_after: Vec<usize> = down
        .folds
        .iter()
        .map(|f| n_down - 2 - f.after_point)
        .chain(up.folds.iter().map(|f| n_down - 1 + f.after_point))
        .collect();
    let mut hopf = Vec::new();
    let mut real_crossings = Vec::new();
    for idx in 1..points.len() {
        let (a, b) = (&points[idx - 1].stability, &points[idx].stability);
        if a.unstable_count == b.unstable_count {
            continue;
        }
        let (ra, rb) = (a.least_damped.re, b.least_damped.re);
        let t = if ra != rb { ra / (ra - rb) } else { 0.5 };
        let p = parameter[idx - 1] + t.clamp(0.0, 1.0) * (parameter[idx] - parameter[idx - 1]);
        let unstable = if ra > rb { a } else { b };
        if unstable.least_damped.im.abs() > 1e-9 {
            hopf.push((p, unstable.least_damped.im.abs()));
        } else if !fold_after.contains(&(idx - 1)) {
            real_crossings.push(p);
        }
    }
    Ok(ParameterBranch {
        parameter,
        points,
        folds,
        hopf,
        real_crossings,
        stops: [down.stop, up.stop],
        failures: [down.failure.clone(), up.failure.clone()],
        work: ContinuationWork {
            residuals: down.work.residuals + up.work.residuals,
            jacobians: down.work.jacobians + up.work.jacobians,
            refused_steps: down.work.refused_steps + up.work.refused_steps,
        },
        builds: problem.builds,
    })
}

/// Floors the scale of every coordinate at [`SCALE_FLOOR`] of the largest coordinate
/// scale, and of every velocity at that of the largest velocity scale (`n` coordinates,
/// then their `n` velocities). The seed's own magnitudes set the scales, and a seed on
/// which a coordinate nearly vanishes (the stator of a whip seed) would otherwise count
/// that coordinate's growth along the branch at a hundred times its weight, so that
/// the continuation crept through the rest of the branch in steps a hundred times too
/// short.
fn floor_scales(scales: &mut [f64], n: usize) {
    for group in [0..n, n..2 * n] {
        let Some(slice) = scales.get_mut(group) else {
            continue;
        };
        let largest = slice.iter().fold(0.0_f64, |a, b| a.max(*b));
        for scale in slice.iter_mut() {
            *scale = scale.max(SCALE_FLOOR * largest);
        }
    }
}

/// Smallest scale of a coordinate (or velocity) relative to the largest one
/// ([`floor_scales`]).
const SCALE_FLOOR: f64 = 0.1;
