//! Newton's method and pseudo-arclength continuation (Keller 1977) for any square
//! system `F(u, p) = 0`, `u ∈ ℝⁿ`, one parameter `p`, with fold (saddle-node) location.
//!
//! Everything runs in scaled coordinates `x = [u/s_u, p/s_p]` so that the arclength
//! weighs every unknown by its natural size. A step from `(x_k, t_k)`:
//!
//! * predictor `x̂ = x_k + h t_k`;
//! * corrector: Newton on `[F(x); t_kᵀ(x − x̂)] = 0` with Jacobian `[F_u F_p; t_kᵀ]`;
//! * tangent `t_{k+1}` from `[F_u F_p; t_kᵀ] t = [0; 1]`, normalised, so the orientation
//!   carries through folds;
//! * a step is refused (and halved) if Newton needs more than its budget, or the tangent
//!   turns by more than `max_turn` (keeps the path on one branch at sharp corners).
//!
//! A **fold** in `p` is a sign change of the tangent's `p`-component `dp/ds` between two
//! points; it is refined by bisection on the step length from the earlier point to `1e-10`
//! of the step (each trial a corrected point), which locates `dp/ds = 0` on the branch.
//!
//! A **branch point** (two branches crossing, e.g. a symmetry-breaking pitchfork) is a
//! sign change of `det [F_u S_u, F_p s_p; tᵀ]` with the point's own unit tangent `t`: the
//! orientation carried by the tangent keeps that sign through folds, and a simple branch
//! point flips it. It is bisected the same way, and [`switch_branch`] starts the other
//! branch from it along the second null vector of `[F_u S_u, F_p s_p]`.
//!
//! When the problem reports a stability signature ([`Problem::signature`]), a step across
//! which it changes in a way one eigenvalue crossing (or one complex pair) cannot explain
//! is refused and halved, down to [`EVENT_STEP_FLOOR`], so that two crossings are not
//! merged into one interval.
//!
//! A parameter outside the model's valid range ([`Problem::check_parameter`]) is never
//! evaluated: a corrector whose iterate reaches one is refused and the step halved, so
//! the run closes in on the edge of the valid range and ends there with
//! [`StopReason::RangeEdge`] once the step is below `min_step`. Any other failed
//! evaluation (a singular system) ends the run there with [`StopReason::Failed`] and the
//! message; neither fails the caller's whole computation.
//!
//! The linear algebra is nalgebra's dense LU (partial pivoting). No IO.

use nalgebra::{DMatrix, DVector};

/// A square system `F(u, p) = 0` and its Jacobians.
pub trait Problem {
    /// The error type of evaluations.
    type Error: From<crate::error::SteadyError> + std::fmt::Display;
    /// Number of unknowns `n` (= number of equations).
    fn size(&self) -> usize;
    /// `F(u, p)` into `out` (length `n`).
    fn residual(
        &mut self,
        unknowns: &[f64],
        parameter: f64,
        out: &mut [f64],
    ) -> Result<(), Self::Error>;
    /// `∂F/∂u` and `∂F/∂p` into `out` (sized for `n`).
    fn jacobian(
        &mut self,
        unknowns: &[f64],
        parameter: f64,
        out: &mut Jacobians,
    ) -> Result<(), Self::Error>;
    /// Whether a converged point is still a solution of the kind being traced (e.g. every
    /// contact still pressed); continuation stops at the first point that is not.
    fn admissible(&mut self, _unknowns: &[f64], _parameter: f64) -> bool {
        true
    }
    /// The stability signature of a converged point, if the problem has one; the
    /// continuation refines a step across which it changes by more than one event.
    fn signature(&mut self, _unknowns: &[f64], _parameter: f64) -> Option<Signature> {
        None
    }
    /// `Ok` when the model exists at `parameter`; the error (the rule broken) when the
    /// parameter is outside the model's valid range. Called before every evaluation of
    /// the continuation's corrector.
    fn check_parameter(&mut self, _parameter: f64) -> Result<(), Self::Error> {
        Ok(())
    }
    /// Whether a Jacobian costs several residuals (a shooting problem's monodromy
    /// carries `n` more columns through the integration of a period): the corrector and
    /// [`newton`] then hold one factored Jacobian over their iterations (chord Newton,
    /// [`CHORD_RATE`]). `false` (the default): a Jacobian at every iterate.
    fn costly_jacobian(&self) -> bool {
        false
    }
}

/// The two Jacobians of `F(u, p)` at one point, which [`Problem::jacobian`] fills.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobians {
    /// `∂F/∂u` (`n × n`).
    pub by_unknowns: DMatrix<f64>,
    /// `∂F/∂p` (length `n`).
    pub by_parameter: DVector<f64>,
}

impl Jacobians {
    /// Both zero, for `n` unknowns.
    pub fn zeros(n: usize) -> Self {
        Self {
            by_unknowns: DMatrix::zeros(n, n),
            by_parameter: DVector::zeros(n),
        }
    }
}

/// Chord Newton (for a [`Problem::costly_jacobian`]): the corrector starts from the
/// Jacobian at the step's start point when that is the last one evaluated (the start's
/// tangent), else at the prediction, and iterates on residuals alone while each scaled
/// step is at most this fraction of the one before; a slower contraction, a damped step
/// or a step across which Newton's rounding floor would be tested evaluates the Jacobian
/// at the current iterate instead. A step below the tolerance with a contraction of at
/// most this rate leaves an error below the tolerance too.
pub const CHORD_RATE: f64 = 0.25;

/// Residuals of one chord corrector, per Newton iteration of its budget
/// ([`ContinuationSettings::max_iterations`] Jacobians at most).
const CHORD_RESIDUALS_PER_ITERATION: usize = 3;

/// Counts of eigenvalues in the open right half-plane of a point's linearisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signature {
    /// All of them (a complex pair counts two).
    pub unstable: usize,
    /// The real ones.
    pub unstable_real: usize,
}

impl Signature {
    /// Whether going from `self` to `other` needs more than one event: one real eigenvalue
    /// crossing (`unstable` changes by one, the real count with it) or one complex pair
    /// (`unstable` changes by two, the real count not).
    pub fn needs_refinement(&self, other: &Signature) -> bool {
        let total = self.unstable.abs_diff(other.unstable);
        let real = self.unstable_real.abs_diff(other.unstable_real);
        match total {
            0 | 1 => false,
            2 => real != 0,
            _ => true,
        }
    }
}

/// Newton steps of a corrector while bisecting a branch point: there the corrector's
/// matrix `[F_u F_p; tᵀ]` becomes singular and Newton converges only linearly (ratio 1/2),
/// so the `1e-11` tolerance needs about 40 steps.
const LOCATOR_ITERATIONS: usize = 200;

/// Smallest step (scaled arclength) to which a step whose [`Signature`] changes by more
/// than one event is refined: events closer than this along the branch are reported in
/// one interval.
pub const EVENT_STEP_FLOOR: f64 = 1e-6;

/// Settings of Newton's method and of the continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationSettings {
    /// Scale of each unknown (same units as the unknown), > 0.
    pub unknown_scales: Vec<f64>,
    /// Scale of the parameter, > 0.
    pub parameter_scale: f64,
    /// Parameter range `[p_min, p_max]`: continuation stops at the first point outside.
    pub parameter_range: (f64, f64),
    /// First step (scaled arclength).
    pub initial_step: f64,
    /// Smallest step before giving up (scaled arclength).
    pub min_step: f64,
    /// Largest step (scaled arclength).
    pub max_step: f64,
    /// Largest number of points of one run.
    pub max_points: usize,
    /// Newton convergence: scaled step `‖Δx‖∞` below this (dimensionless).
    pub tolerance: f64,
    /// Newton iterations of one corrector before the step is refused.
    pub max_iterations: usize,
    /// Largest turn of the tangent in one step (rad).
    pub max_turn: f64,
}

/// One converged point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationPoint {
    /// `u` (unscaled).
    pub unknowns: Vec<f64>,
    /// `p` (unscaled).
    pub parameter: f64,
    /// Unit tangent in scaled coordinates `[u/s_u, p/s_p]`, oriented along the run.
    pub tangent: Vec<f64>,
}

/// A located branch point (a sign change of the oriented bordered determinant).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPointLocation {
    /// Index of the last point before it in the run's points.
    pub after_point: usize,
    /// `u` there.
    pub unknowns: Vec<f64>,
    /// `p` there.
    pub parameter: f64,
    /// Unit tangent of the traced branch there (scaled coordinates).
    pub tangent: Vec<f64>,
    /// `[p_lo, p_hi]` that brackets the sign change: `1e-10` of a step wide when the
    /// bisection converged, wider where the corrector failed near the branch point.
    pub parameter_bracket: (f64, f64),
}

/// A located fold (saddle-node) in `p`.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldPoint {
    /// Index of the last point before the fold in the run's points.
    pub after_point: usize,
    /// `u` at the fold.
    pub unknowns: Vec<f64>,
    /// `p` at the fold.
    pub parameter: f64,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The parameter left its range.
    ParameterRange,
    /// An evaluation of the problem failed (the message is in
    /// [`ContinuationRun::failure`]): a singular system.
    Failed,
    /// The run reached the edge of the parameter's valid range
    /// ([`Problem::check_parameter`]): the last step tried, halved down to `min_step`,
    /// still reached a parameter outside it (the rule is in
    /// [`ContinuationRun::failure`]).
    RangeEdge,
    /// `max_points` reached.
    MaxPoints,
    /// The step fell below `min_step` (Newton or the turn test kept refusing).
    StepTooSmall,
    /// A converged point was not admissible ([`Problem::admissible`]).
    Inadmissible,
}

/// Work counts of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ContinuationWork {
    /// Residual evaluations.
    pub residuals: u64,
    /// Jacobian evaluations.
    pub jacobians: u64,
    /// Refused steps.
    pub refused_steps: u64,
}

/// The points of one run of [`continue_branch`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationRun {
    /// Converged points, the start first.
    pub points: Vec<ContinuationPoint>,
    /// Folds located between points.
    pub folds: Vec<FoldPoint>,
    /// Branch points located between points.
    pub branch_points: Vec<BranchPointLocation>,
    /// Why it ended.
    pub stop: StopReason,
    /// The failed evaluation's message when `stop` is [`StopReason::Failed`], the rule
    /// of the valid range when it is [`StopReason::RangeEdge`].
    pub failure: Option<String>,
    /// Work.
    pub work: ContinuationWork,
}

/// The points of the two runs `down` and `up` from one start as `(unknowns, parameter)`
/// along the branch: `down` reversed, then `up` without its start (the start once).
pub(crate) fn joined_points(down: &ContinuationRun, up: &ContinuationRun) -> Vec<(Vec<f64>, f64)> {
    let mut raw: Vec<(Vec<f64>, f64)> = down
        .points
        .iter()
        .rev()
        .map(|p| (p.unknowns.clone(), p.parameter))
        .collect();
    raw.extend(
        up.points
            .iter()
            .skip(1)
            .map(|p| (p.unknowns.clone(), p.parameter)),
    );
    raw
}

/// Newton's method on `F(u, p) = 0` at fixed `p` from `start`: the converged `u`, or the
/// last scaled step and residual norms.
pub fn newton<P: Problem>(
    problem: &mut P,
    start: &[f64],
    parameter: f64,
    settings: &ContinuationSettings,
) -> Result<Vec<f64>, P::Error> {
    let iterations = 4 * settings.max_iterations.max(10);
    newton_within(problem, start, parameter, settings, iterations)
}

/// [`newton`] with at most `iterations` iterations: for a caller whose start is accurate
/// enough that Newton converges in a few, and for whom a failure must stay cheap.
pub fn newton_within<P: Problem>(
    problem: &mut P,
    start: &[f64],
    parameter: f64,
    settings: &ContinuationSettings,
    iterations: usize,
) -> Result<Vec<f64>, P::Error> {
    let n = problem.size();
    let mut unknowns = start.to_vec();
    let mut jacobians = Jacobians::zeros(n);
    let mut residual = vec![0.0; n];
    let mut last_step = f64::INFINITY;
    let mut previous_step = f64::INFINITY;
    if problem.costly_jacobian() {
        return newton_chord(problem, unknowns, parameter, settings, iterations);
    }
    for _ in 0..iterations {
        problem.residual(&unknowns, parameter, &mut residual)?;
        problem.jacobian(&unknowns, parameter, &mut jacobians)?;
        let rhs = DVector::from_column_slice(&residual);
        let step = jacobians
            .by_unknowns
            .clone()
            .lu()
            .solve(&rhs)
            .ok_or_else(|| crate::error::SteadyError::Singular {
                what: "Newton matrix".into(),
                spin: parameter,
            })?;
        last_step = damped_update(&mut unknowns, step.as_slice(), &settings.unknown_scales);
        if converged(last_step, previous_step, settings.tolerance) {
            return Ok(unknowns);
        }
        previous_step = last_step;
    }
    newton_failed(problem, &unknowns, parameter, iterations, last_step)
}

/// The error of a Newton solve that did not converge in `iterations`: its last scaled step
/// and the largest residual at the last iterate `unknowns`.
fn newton_failed<P: Problem>(
    problem: &mut P,
    unknowns: &[f64],
    parameter: f64,
    iterations: usize,
    last_step: f64,
) -> Result<Vec<f64>, P::Error> {
    let mut residual = vec![0.0; problem.size()];
    problem.residual(unknowns, parameter, &mut residual)?;
    let scaled_residual = residual.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    Err(crate::error::SteadyError::NewtonFailed {
        spin: parameter,
        iterations,
        last_step,
        residual: scaled_residual,
    }
    .into())
}

/// Subtracts the Newton `step` from `unknowns`, damped so that its largest component
/// scaled by `scales` is at most 0.5 (a damped start from a rigid-contact guess); returns
/// that scaled size of the undamped step.
fn damped_update(unknowns: &mut [f64], step: &[f64], scales: &[f64]) -> f64 {
    let size = step
        .iter()
        .zip(scales)
        .map(|(s, scale)| (s / scale).abs())
        .fold(0.0, f64::max);
    let damping = if size > 0.5 { 0.5 / size } else { 1.0 };
    for (u, s) in unknowns.iter_mut().zip(step) {
        *u -= damping * s;
    }
    size
}

/// [`newton`] for a [`Problem::costly_jacobian`]: chord iterations on one factored
/// Jacobian, evaluated afresh at the iterate after a damped step or a contraction slower
/// than [`CHORD_RATE`] ([`converged`]'s rounding floor is only tested on a step from a
/// Jacobian at its own iterate); at most `iterations` residuals.
fn newton_chord<P: Problem>(
    problem: &mut P,
    mut unknowns: Vec<f64>,
    parameter: f64,
    settings: &ContinuationSettings,
    iterations: usize,
) -> Result<Vec<f64>, P::Error> {
    let n = problem.size();
    let mut jacobians = Jacobians::zeros(n);
    let mut residual = vec![0.0; n];
    let mut last_step = f64::INFINITY;
    let mut previous_step = f64::INFINITY;
    let mut previous_fresh = f64::INFINITY;
    let mut factors = None;
    let singular = || crate::error::SteadyError::Singular {
        what: "Newton matrix".into(),
        spin: parameter,
    };
    for _ in 0..iterations {
        let fresh = factors.is_none();
        if fresh {
            problem.jacobian(&unknowns, parameter, &mut jacobians)?;
            factors = Some(jacobians.by_unknowns.clone().lu());
        }
        problem.residual(&unknowns, parameter, &mut residual)?;
        let rhs = DVector::from_column_slice(&residual);
        let step = factors
            .as_ref()
            .and_then(|lu| lu.solve(&rhs))
            .ok_or_else(singular)?;
        last_step = damped_update(&mut unknowns, step.as_slice(), &settings.unknown_scales);
        let done = if fresh {
            converged(last_step, previous_fresh, settings.tolerance)
        } else {
            last_step <= settings.tolerance && last_step <= CHORD_RATE * previous_step
        };
        if done {
            return Ok(unknowns);
        }
        if last_step > 0.5 || (!fresh && last_step > CHORD_RATE * previous_step) {
            factors = None;
        }
        if fresh {
            previous_fresh = last_step;
        }
        previous_step = last_step;
    }
    newton_failed(problem, &unknowns, parameter, iterations, last_step)
}

/// Newton has converged when the scaled step is below `tolerance`, or when it is below
/// `ROUNDING_FLOOR` and no longer halves: quadratic convergence has reached the rounding
/// of the residual (an unknown that is zero on the solution, such as the tilt of a
/// cylindrical orbit, is only resolved to the rounding of the larger terms).
fn converged(step: f64, previous_step: f64, tolerance: f64) -> bool {
    step <= tolerance || (step <= ROUNDING_FLOOR && step > 0.5 * previous_step)
}

/// Scaled steps below this count as converged once they stagnate (see [`converged`]):
/// three decades above the `1e-11` tolerance, still far below any test's tolerance.
const ROUNDING_FLOOR: f64 = 1e-8;

/// Scratch and state of one continuation run.
struct Stepper<'a, P: Problem> {
    problem: &'a mut P,
    settings: &'a ContinuationSettings,
    n: usize,
    jacobians: Jacobians,
    residual: Vec<f64>,
    work: ContinuationWork,
    /// The rule broken when the corrector of the step being tried was refused for
    /// leaving the parameter's valid range; cleared before each step is tried.
    outside: Option<String>,
    /// The scaled point at which `by_unknowns` and `by_parameter` were evaluated.
    held: Option<DVector<f64>>,
}

impl<'a, P: Problem> Stepper<'a, P> {
    /// A stepper on `problem` with no work done yet.
    fn new(problem: &'a mut P, settings: &'a ContinuationSettings) -> Self {
        let n = problem.size();
        Stepper {
            n,
            jacobians: Jacobians::zeros(n),
            residual: vec![0.0; n],
            work: ContinuationWork::default(),
            outside: None,
            held: None,
            problem,
            settings,
        }
    }
}

impl<P: Problem> Stepper<'_, P> {
    fn unscale(&self, scaled: &DVector<f64>) -> (Vec<f64>, f64) {
        let n = self.n;
        (
            (0..n)
                .map(|idx| scaled[idx] * self.settings.unknown_scales[idx])
                .collect(),
            scaled[n] * self.settings.parameter_scale,
        )
    }

    fn scale(&self, unknowns: &[f64], parameter: f64) -> DVector<f64> {
        let n = self.n;
        DVector::from_fn(n + 1, |idx, _| {
            if idx < n {
                unknowns[idx] / self.settings.unknown_scales[idx]
            } else {
                parameter / self.settings.parameter_scale
            }
        })
    }

    /// `[F_u S_u, F_p s_p; tᵀ]` at scaled `x`.
    fn bordered(
        &mut self,
        x: &DVector<f64>,
        tangent: &DVector<f64>,
    ) -> Result<DMatrix<f64>, P::Error> {
        let (unknowns, parameter) = self.unscale(x);
        self.problem
            .jacobian(&unknowns, parameter, &mut self.jacobians)?;
        self.work.jacobians += 1;
        self.held = Some(x.clone());
        Ok(self.held_bordered(tangent))
    }

    /// `[F_u S_u, F_p s_p; tᵀ]` from the Jacobian last evaluated (at [`Self::held`]).
    fn held_bordered(&self, tangent: &DVector<f64>) -> DMatrix<f64> {
        let n = self.n;
        let mut matrix = DMatrix::zeros(n + 1, n + 1);
        for row in 0..n {
            for col in 0..n {
                matrix[(row, col)] =
                    self.jacobians.by_unknowns[(row, col)] * self.settings.unknown_scales[col];
            }
            matrix[(row, n)] = self.jacobians.by_parameter[row] * self.settings.parameter_scale;
        }
        for col in 0..=n {
            matrix[(n, col)] = tangent[col];
        }
        matrix
    }

    /// Sign (±1, or 0 when exactly singular) of `det [F_u S_u, F_p s_p; tᵀ]` at `x` with
    /// the unit tangent `t` there.
    fn orientation(&mut self, x: &DVector<f64>, tangent: &DVector<f64>) -> Result<f64, P::Error> {
        let matrix = self.bordered(x, tangent)?;
        // The sign from the factors (the determinant itself over- or underflows for large
        // systems): the permutation's parity times the signs of U's diagonal.
        let lu = matrix.lu();
        let mut sign: f64 = lu.p().determinant();
        for value in lu.u().diagonal().iter() {
            if *value == 0.0 {
                return Ok(0.0);
            }
            sign *= value.signum();
        }
        Ok(sign)
    }

    /// The unit tangent at `x` oriented like `previous`.
    fn tangent(
        &mut self,
        x: &DVector<f64>,
        previous: &DVector<f64>,
    ) -> Result<Option<DVector<f64>>, P::Error> {
        let n = self.n;
        let matrix = self.bordered(x, previous)?;
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        Ok(matrix.lu().solve(&rhs).map(|t| {
            let norm = t.norm();
            t / norm
        }))
    }

    /// Corrects the prediction `x_k + h t_k` on the hyperplane `t_kᵀ(x − x̂) = 0`.
    fn correct(
        &mut self,
        start: &DVector<f64>,
        tangent: &DVector<f64>,
        step: f64,
    ) -> Result<Option<DVector<f64>>, P::Error> {
        self.correct_with(start, tangent, step, self.settings.max_iterations)
    }

    /// The bordered corrector's right-hand side at the scaled point `x` (unscaled
    /// `(unknowns, parameter)`): `F(u, p)` and the arclength row `t·(x − x̂)` of the
    /// prediction `x̂`.
    fn corrector_rhs(
        &mut self,
        unknowns: &[f64],
        parameter: f64,
        x: &DVector<f64>,
        tangent: &DVector<f64>,
        predicted: &DVector<f64>,
    ) -> Result<DVector<f64>, P::Error> {
        self.problem
            .residual(unknowns, parameter, &mut self.residual)?;
        self.work.residuals += 1;
        let n = self.n;
        let mut rhs = DVector::zeros(n + 1);
        for row in 0..n {
            rhs[row] = self.residual[row];
        }
        rhs[n] = tangent.dot(&(x - predicted));
        Ok(rhs)
    }

    /// [`Self::correct`] with at most `iterations` Newton steps.
    fn correct_with(
        &mut self,
        start: &DVector<f64>,
        tangent: &DVector<f64>,
        step: f64,
        iterations: usize,
    ) -> Result<Option<DVector<f64>>, P::Error> {
        if self.problem.costly_jacobian() {
            return self.correct_chord(start, tangent, step, iterations);
        }
        let predicted = start + tangent * step;
        let mut x = predicted.clone();
        let mut previous_step = f64::INFINITY;
        for _ in 0..iterations {
            let (unknowns, parameter) = self.unscale(&x);
            if let Err(rule) = self.problem.check_parameter(parameter) {
                self.outside = Some(rule.to_string());
                return Ok(None);
            }
            let rhs = self.corrector_rhs(&unknowns, parameter, &x, tangent, &predicted)?;
            let matrix = self.bordered(&x, tangent)?;
            let Some(delta) = matrix.lu().solve(&rhs) else {
                return Ok(None);
            };
            if !delta.iter().all(|v| v.is_finite()) {
                return Ok(None);
            }
            x -= &delta;
            let step = delta.amax();
            if converged(step, previous_step, self.settings.tolerance) {
                return Ok(Some(x));
            }
            previous_step = step;
        }
        Ok(None)
    }

    /// [`Self::correct_with`] for a [`Problem::costly_jacobian`]: chord iterations
    /// ([`CHORD_RATE`]) from the Jacobian at `start` when it is the one held, else at the
    /// prediction; at most `iterations` Jacobians and [`CHORD_RESIDUALS_PER_ITERATION`]
    /// times as many residuals.
    fn correct_chord(
        &mut self,
        start: &DVector<f64>,
        tangent: &DVector<f64>,
        step: f64,
        iterations: usize,
    ) -> Result<Option<DVector<f64>>, P::Error> {
        let predicted = start + tangent * step;
        let mut x = predicted.clone();
        let mut factors =
            (self.held.as_ref() == Some(start)).then(|| self.held_bordered(tangent).lu());
        let mut previous_step = f64::INFINITY;
        // The last step from a Jacobian at its own iterate: `converged`'s rounding floor
        // compares Newton steps only.
        let mut previous_fresh = f64::INFINITY;
        let mut jacobians = 0;
        for _ in 0..iterations * CHORD_RESIDUALS_PER_ITERATION {
            let (unknowns, parameter) = self.unscale(&x);
            if let Err(rule) = self.problem.check_parameter(parameter) {
                self.outside = Some(rule.to_string());
                return Ok(None);
            }
            let fresh = factors.is_none();
            if fresh {
                if jacobians == iterations {
                    return Ok(None);
                }
                jacobians += 1;
                factors = Some(self.bordered(&x, tangent)?.lu());
            }
            let rhs = self.corrector_rhs(&unknowns, parameter, &x, tangent, &predicted)?;
            let Some(delta) = factors.as_ref().and_then(|lu| lu.solve(&rhs)) else {
                return Ok(None);
            };
            if !delta.iter().all(|v| v.is_finite()) {
                return Ok(None);
            }
            x -= &delta;
            let size = delta.amax();
            let slow = size > CHORD_RATE * previous_step;
            // A chord step is accepted only after a measured contraction (a step before it).
            let done = if fresh {
                converged(size, previous_fresh, self.settings.tolerance)
            } else {
                size <= self.settings.tolerance && !slow && previous_step.is_finite()
            };
            if done {
                return Ok(Some(x));
            }
            if fresh && size > previous_step {
                // Newton from a Jacobian at its own iterate moves further than the step
                // before: the iterates are leaving the solution; refuse the step.
                return Ok(None);
            }
            if !fresh && slow {
                factors = None;
            }
            if fresh {
                previous_fresh = size;
            }
            previous_step = size;
        }
        Ok(None)
    }
}

/// Continues the branch through the converged solution `(start, p₀)` in the direction of
/// increasing `p` (`direction > 0`) or decreasing `p`.
pub fn continue_branch<P: Problem>(
    problem: &mut P,
    start: &[f64],
    parameter: f64,
    direction: f64,
    settings: &ContinuationSettings,
) -> Result<ContinuationRun, P::Error> {
    let n = problem.size();
    let mut seed = vec![0.0; n + 1];
    seed[n] = direction.signum();
    continue_from(problem, start, parameter, &seed, settings)
}

/// Continues the branch through the converged solution `(start, p₀)` with the first
/// tangent oriented like `seed` (scaled coordinates `[u/s_u, p/s_p]`, length `n + 1`):
/// the tangent is solved from `[F_u F_p; seedᵀ] t = [0; 1]`. A failed evaluation ends the
/// run ([`StopReason::Failed`]); the result is always `Ok` with at least the start point.
pub fn continue_from<P: Problem>(
    problem: &mut P,
    start: &[f64],
    parameter: f64,
    seed: &[f64],
    settings: &ContinuationSettings,
) -> Result<ContinuationRun, P::Error> {
    let mut stepper = Stepper::new(problem, settings);
    let mut run = ContinuationRun {
        points: vec![ContinuationPoint {
            unknowns: start.to_vec(),
            parameter,
            tangent: seed.to_vec(),
        }],
        folds: Vec::new(),
        branch_points: Vec::new(),
        stop: StopReason::MaxPoints,
        failure: None,
        work: ContinuationWork::default(),
    };
    match trace(&mut stepper, &mut run, start, parameter, seed) {
        Ok(StopReason::RangeEdge) => {
            run.stop = StopReason::RangeEdge;
            run.failure = stepper.outside.take();
        }
        Ok(stop) => run.stop = stop,
        Err(error) => {
            run.stop = StopReason::Failed;
            run.failure = Some(error.to_string());
        }
    }
    run.work = stepper.work;
    Ok(run)
}

/// The stepping loop of [`continue_from`]: appends to `run`, returns why it ended.
fn trace<P: Problem>(
    stepper: &mut Stepper<'_, P>,
    run: &mut ContinuationRun,
    start: &[f64],
    parameter: f64,
    seed: &[f64],
) -> Result<StopReason, P::Error> {
    let n = stepper.n;
    let settings = stepper.settings;
    let mut x = stepper.scale(start, parameter);
    let seed = DVector::from_column_slice(seed);
    let mut tangent =
        stepper
            .tangent(&x, &seed)?
            .ok_or_else(|| crate::error::SteadyError::Singular {
                what: "tangent system at the start".into(),
                spin: parameter,
            })?;
    run.points[0].tangent = tangent.iter().copied().collect();
    let mut orientation = stepper.orientation(&x, &tangent)?;
    let mut signature = stepper.problem.signature(start, parameter);
    let mut step = settings.initial_step;
    let cos_turn = settings.max_turn.cos();
    loop {
        if run.points.len() >= settings.max_points {
            return Ok(StopReason::MaxPoints);
        }
        if step < settings.min_step {
            return Ok(if stepper.outside.is_some() {
                StopReason::RangeEdge
            } else {
                StopReason::StepTooSmall
            });
        }
        stepper.outside = None;
        let Some(next) = stepper.correct(&x, &tangent, step)? else {
            stepper.work.refused_steps += 1;
            step *= 0.5;
            continue;
        };
        let Some(next_tangent) = stepper.tangent(&next, &tangent)? else {
            stepper.work.refused_steps += 1;
            step *= 0.5;
            continue;
        };
        if next_tangent.dot(&tangent) < cos_turn {
            stepper.work.refused_steps += 1;
            step *= 0.5;
            continue;
        }
        let (unknowns, p) = stepper.unscale(&next);
        if !stepper.problem.admissible(&unknowns, p) {
            return Ok(StopReason::Inadmissible);
        }
        let next_signature = stepper.problem.signature(&unknowns, p);
        if let (Some(a), Some(b)) = (signature, next_signature) {
            if a.needs_refinement(&b) && step > EVENT_STEP_FLOOR {
                stepper.work.refused_steps += 1;
                step = (0.5 * step).max(EVENT_STEP_FLOOR);
                continue;
            }
        }
        let after_point = run.points.len() - 1;
        if next_tangent[n].signum() != tangent[n].signum() && tangent[n] != 0.0 {
            if let Some(fold) = locate_fold(stepper, &x, &tangent, step)? {
                run.folds.push(FoldPoint {
                    after_point,
                    unknowns: fold.0,
                    parameter: fold.1,
                });
            }
        }
        let next_orientation = stepper.orientation(&next, &next_tangent)?;
        if next_orientation * orientation < 0.0 {
            run.branch_points.push(locate_branch_point(
                stepper,
                &x,
                &tangent,
                &next,
                &next_tangent,
                step,
                orientation,
                after_point,
            )?);
        }
        x = next;
        tangent = next_tangent;
        orientation = next_orientation;
        signature = next_signature;
        run.points.push(ContinuationPoint {
            unknowns,
            parameter: p,
            tangent: tangent.iter().copied().collect(),
        });
        if p < settings.parameter_range.0 || p > settings.parameter_range.1 {
            return Ok(StopReason::ParameterRange);
        }
        step = (step * 1.5).min(settings.max_step);
    }
}

/// Bisection on the step length from `(x, t)` for the zero of the tangent's
/// `p`-component, known to change sign within `step`.
fn locate_fold<P: Problem>(
    stepper: &mut Stepper<'_, P>,
    x: &DVector<f64>,
    tangent: &DVector<f64>,
    step: f64,
) -> Result<Option<(Vec<f64>, f64)>, P::Error> {
    let n = stepper.n;
    let sign_start = tangent[n].signum();
    let (mut low, mut high) = (0.0, step);
    let mut best = None;
    while high - low > 1e-10 * step {
        let middle = 0.5 * (low + high);
        let Some(point) = stepper.correct(x, tangent, middle)? else {
            return Ok(best);
        };
        let Some(t) = stepper.tangent(&point, tangent)? else {
            return Ok(best);
        };
        if t[n].signum() == sign_start {
            low = middle;
        } else {
            high = middle;
        }
        best = Some(stepper.unscale(&point));
    }
    Ok(best)
}

/// Bisection on the step length from `(x, t)` for the sign change of the oriented
/// bordered determinant (sign `orientation` at `x`), known to happen within `step` (the
/// corrected point there is `next`, with tangent `next_tangent`). Near a branch point the
/// corrector's hyperplane meets both branches and Newton may fail; the bisection then
/// stops and reports the bracket it reached ([`BranchPointLocation::parameter_bracket`]),
/// the location being its end nearer the sign change's last evaluation.
#[allow(clippy::too_many_arguments)]
fn locate_branch_point<P: Problem>(
    stepper: &mut Stepper<'_, P>,
    x: &DVector<f64>,
    tangent: &DVector<f64>,
    next: &DVector<f64>,
    next_tangent: &DVector<f64>,
    step: f64,
    orientation: f64,
    after_point: usize,
) -> Result<BranchPointLocation, P::Error> {
    let (mut low, mut high) = (0.0, step);
    let mut low_point = (x.clone(), tangent.clone());
    let mut high_point = (next.clone(), next_tangent.clone());
    while high - low > 1e-10 * step {
        let middle = 0.5 * (low + high);
        let Some(point) = stepper.correct_with(x, tangent, middle, LOCATOR_ITERATIONS)? else {
            break;
        };
        let Some(t) = stepper.tangent(&point, tangent)? else {
            break;
        };
        if stepper.orientation(&point, &t)? * orientation > 0.0 {
            low = middle;
            low_point = (point, t);
        } else {
            high = middle;
            high_point = (point, t);
        }
    }
    let (_, p_low) = stepper.unscale(&low_point.0);
    let (unknowns, parameter) = stepper.unscale(&high_point.0);
    Ok(BranchPointLocation {
        after_point,
        unknowns,
        parameter,
        tangent: high_point.1.iter().copied().collect(),
        parameter_bracket: (p_low.min(parameter), p_low.max(parameter)),
    })
}

/// The start of the other branch through the branch point `at`: the null vector `v` of
/// `[F_u S_u, F_p s_p; tᵀ]` there (the direction of the crossing branch, orthogonal to
/// the traced tangent `t`), the prediction `x* + offset·v` corrected on the hyperplane
/// `vᵀ(x − x*) = offset` (scaled arclength `offset`, e.g. `1e-2`). `(u, p, v)` with `v` in
/// scaled coordinates (a seed for [`continue_from`]), or `None` when the corrector does not
/// converge or the corrected point falls back onto the traced branch (`|tᵀ(x − x*)|` larger
/// than half the offset).
pub fn switch_branch<P: Problem>(
    problem: &mut P,
    at: &BranchPointLocation,
    offset: f64,
    settings: &ContinuationSettings,
) -> Result<Option<SwitchedStart>, P::Error> {
    let mut stepper = Stepper::new(problem, settings);
    let n = stepper.n;
    let x = stepper.scale(&at.unknowns, at.parameter);
    let tangent = DVector::from_column_slice(&at.tangent);
    let matrix = stepper.bordered(&x, &tangent)?;
    let svd = matrix.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return Ok(None);
    };
    let smallest = (0..svd.singular_values.len())
        .min_by(|a, b| svd.singular_values[*a].total_cmp(&svd.singular_values[*b]))
        .unwrap_or(0);
    let mut direction = DVector::from_fn(n + 1, |idx, _| v_t[(smallest, idx)]);
    direction -= &tangent * tangent.dot(&direction);
    let norm = direction.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Ok(None);
    }
    direction /= norm;
    let Some(point) = stepper.correct(&x, &direction, offset)? else {
        return Ok(None);
    };
    if tangent.dot(&(&point - &x)).abs() > 0.5 * offset {
        return Ok(None);
    }
    let (unknowns, parameter) = stepper.unscale(&point);
    Ok(Some(SwitchedStart {
        unknowns,
        parameter,
        direction: direction.iter().copied().collect(),
    }))
}

/// The first point of a switched branch ([`switch_branch`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchedStart {
    /// `u` (unscaled).
    pub unknowns: Vec<f64>,
    /// `p` (unscaled).
    pub parameter: f64,
    /// The crossing branch's direction at the branch point, scaled coordinates: a seed for
    /// [`continue_from`].
    pub direction: Vec<f64>,
}
