//! The flow map `Φ_T(y₀)` of the equations of motion over one period and its exact
//! derivatives, for shooting ([`crate::periodic`]).
//!
//! The integration is a fixed number `N` of steps `h = T/N` of the L-stable,
//! stiffly accurate, five-stage singly diagonally implicit Runge–Kutta method of order 4
//! (Hairer & Wanner, *Solving ODEs II*, §IV.6, Table 6.5, `γ = 1/4`). Each stage
//! `k_i = f(t_n + c_i h, y_n + h Σ_{j<i} a_ij k_j + hγ k_i)` is solved by Newton with
//! the analytic Jacobian `J = ∂f/∂y` of the right-hand side.
//!
//! * **Why L-stable and implicit.** The regularised friction and the contact spring make
//!   the linearisation stiff (rates `μN/(m v_ε)` of 1e3–1e9 1/s against rotor rates of
//!   1–1e3). An explicit method would need `h` below the stiffest time constant; an
//!   A-stable but not L-stable one (Gauss, trapezoidal) maps a stiff decaying mode to a
//!   multiplier of modulus near 1 and so misreports its stability. L-stability sends it to
//!   `R(−∞) = 0`, as `e^{λT}` does.
//! * **Why a fixed step.** With `h = T/N` the discrete map is a smooth function of
//!   `(y₀, T)`, so its derivatives are exact and Newton on the shooting equations
//!   converges quadratically. An adaptive step would make the map piecewise smooth (the
//!   step sequence changes with `y₀`).
//! * **Derivatives (internal differentiation).** The derivatives are those of the
//!   discrete map itself: differentiating the stage equation gives
//!   `(I − hγ J_i) δk_i = J_i (δy_n + h Σ_{j<i} a_ij δk_j)` with `J_i` at the converged
//!   stage, one LU per stage, solved for the `dim` columns of `∂y_n/∂y₀` (the monodromy
//!   matrix at `n = N`, the variational equations `Ẏ = J Y` integrated by the same
//!   method) and, for a free period, the column `∂y_n/∂T`
//!   (`(I − hγ J_i) δk_i = J_i (s_n + Σ_{j≤i} a_ij k_j/N + h Σ_{j<i} a_ij δk_j)`
//!   with `s_n = ∂y_n/∂T`, since `∂h/∂T = 1/N`; a free period is only used for
//!   autonomous systems, where `f` does not depend on `t`).
//!
//! Accuracy: global error `O(h⁴)`; the default `N` and the errors measured with it are in
//! docs/analytic.md ("Periodic orbits by shooting"). No IO.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use rub_dynamics::OdeSystem;
use rub_model::lu;

use crate::error::{Result, SteadyError};

/// `γ` of the SDIRK method.
const GAMMA: f64 = 0.25;

/// Stage abscissae `c_i`.
const C: [f64; 5] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];

/// Strictly lower coefficients `a_ij` (`j < i`); the diagonal is `γ`, and the weights
/// `b_j` are the last row (stiffly accurate: `y_{n+1}` is the last stage value).
const A: [[f64; 4]; 5] = [
    [0.0, 0.0, 0.0, 0.0],
    [0.5, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0],
];

/// Simplified Newton iterations of one stage before full Newton takes over.
const SIMPLIFIED_ITERATIONS: usize = 12;

/// Nested halvings of a step whose stage Newton fails.
const MAX_SPLITS: usize = 5;

/// Newton iterations of one stage before the step fails.
const STAGE_ITERATIONS: usize = 25;

/// Stage convergence: the update of the stage value below this fraction of
/// `|Y_j| + scale_j` in every component. Twice below the shooting Newton's own
/// tolerance, so the map is smooth to the accuracy its Newton sees.
const STAGE_TOLERANCE: f64 = 1e-13;

/// Which derivatives of the flow to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Derivatives {
    /// The end state only.
    None,
    /// And the monodromy `∂Φ_T/∂y₀`.
    State,
    /// And `∂Φ_T/∂T` (autonomous systems only).
    StateAndPeriod,
}

impl Derivatives {
    /// Number of derivative columns carried: none, the `dim` of the monodromy, or those
    /// and `∂Φ_T/∂T` as column `dim`.
    fn columns(self, dim: usize) -> usize {
        match self {
            Derivatives::None => 0,
            Derivatives::State => dim,
            Derivatives::StateAndPeriod => dim + 1,
        }
    }
}

/// The end state of one period and the derivatives asked for.
#[derive(Debug, Clone)]
pub(crate) struct Flow {
    /// `Φ_T(y₀)`.
    pub end: Vec<f64>,
    /// `∂Φ_T/∂y₀` (`dim × dim`), when asked for.
    pub monodromy: Option<DMatrix<f64>>,
    /// `∂Φ_T/∂T`, when asked for.
    pub by_period: Option<DVector<f64>>,
}

/// A period whose integration fails (a stage Newton that does not converge even on halved
/// steps, or a singular stage matrix, far from the orbit) as `None`: the shooting problems
/// then give NaN residuals and Jacobians, so that a continuation's corrector refuses the
/// step and halves it instead of ending the branch. Any other error is passed on.
pub(crate) fn recoverable(flow: Result<Flow>) -> Result<Option<Flow>> {
    match flow {
        Ok(result) => Ok(Some(result)),
        Err(SteadyError::NewtonFailed { .. } | SteadyError::Singular { .. }) => Ok(None),
        Err(other) => Err(other),
    }
}

/// Integrates `system` from `start` at `t = 0` over `period` in `steps` SDIRK steps.
/// `scales` (length `dim`, > 0) are the components' natural sizes for the stage
/// Newton's convergence test.
pub(crate) fn flow<S: OdeSystem>(
    system: &mut S,
    start: &[f64],
    period: f64,
    steps: usize,
    scales: &[f64],
    derivatives: Derivatives,
) -> Result<Flow> {
    let dim = start.len();
    let columns = derivatives.columns(dim);
    let (end, block) = integrate(
        system,
        start,
        period,
        steps,
        scales,
        derivatives,
        0..columns,
    )?;
    Ok(assemble(dim, end, &block, 0..columns, derivatives))
}

/// The [`Flow`] from the end state and the carried columns `columns` (row-major, `dim`
/// rows of `columns.len()` entries).
fn assemble(
    dim: usize,
    end: Vec<f64>,
    block: &[f64],
    columns: Range<usize>,
    derivatives: Derivatives,
) -> Flow {
    let width = columns.len();
    let column = |col: usize| (0..dim).map(move |row| block[row * width + col - columns.start]);
    Flow {
        end,
        monodromy: (derivatives != Derivatives::None).then(|| {
            DMatrix::from_fn(dim, dim, |row, col| {
                block[row * width + col - columns.start]
            })
        }),
        by_period: (derivatives == Derivatives::StateAndPeriod)
            .then(|| DVector::from_iterator(dim, column(dim))),
    }
}

/// One period from `start` carrying the derivative columns `columns` of
/// [`Derivatives::columns`] (a column's arithmetic depends only on the state's path and
/// its own entries, so any split of the columns gives the same bits): the end state and
/// the columns at the end, row-major (`dim` rows of `columns.len()` entries).
fn integrate<S: OdeSystem>(
    system: &mut S,
    start: &[f64],
    period: f64,
    steps: usize,
    scales: &[f64],
    derivatives: Derivatives,
    columns: Range<usize>,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let dim = start.len();
    let h = period / steps as f64;
    let mut work = Work::new(system, dim, derivatives, columns);
    let mut state = start.to_vec();
    for step in 0..steps {
        let time = step as f64 * h;
        work.advance(system, time, h, steps, &mut state, scales, 0)?;
    }
    Ok((state, work.by_start))
}

/// The factors of a stage matrix `I − c J` and what solving with them needs.
///
/// For a second-order system (`J = [[0, I], [A, B]]`, [`OdeSystem::second_order`]) the
/// `2n` equations `δ_q − c δ_v = r_q`, `δ_v − c(A δ_q + B δ_v) = r_v` reduce to the `n × n`
/// `(I − cB − c²A) δ_v = r_v + cA r_q`, then `δ_q = r_q + c δ_v`: one `n × n` LU instead
/// of a `2n × 2n` one (as the integrators' iteration matrices, `rub-ode`'s
/// `iteration.rs`). Any other system factors `I − cJ` whole.
struct StageMatrix {
    /// `Some(n)` for the second-order reduction.
    order: Option<usize>,
    /// LU factors (row-major, `rub_model::lu`) of `I − cB − c²A` or of `I − cJ`.
    factors: Vec<f64>,
    pivots: Vec<usize>,
    /// `A` (row-major `n × n`), second order only.
    coupling: Vec<f64>,
    /// `c = hγ`.
    c: f64,
}

impl StageMatrix {
    fn new(dim: usize, order: Option<usize>) -> Self {
        let size = order.unwrap_or(dim);
        Self {
            order,
            factors: vec![0.0; size * size],
            pivots: vec![0; size],
            coupling: vec![0.0; order.map_or(0, |n| n * n)],
            c: 0.0,
        }
    }

    /// Factors `I − c J` of the row-major `dim × dim` Jacobian `jacobian`; `false` when
    /// it is singular to working precision.
    fn factor(&mut self, jacobian: &[f64], dim: usize, c: f64) -> bool {
        self.c = c;
        match self.order {
            Some(n) => {
                for row in 0..n {
                    for col in 0..n {
                        let a = jacobian[(n + row) * dim + col];
                        let b = jacobian[(n + row) * dim + n + col];
                        self.coupling[row * n + col] = a;
                        let identity = if row == col { 1.0 } else { 0.0 };
                        self.factors[row * n + col] = identity - c * b - c * c * a;
                    }
                }
                lu::factor(&mut self.factors, n, &mut self.pivots).is_ok()
            }
            None => {
                for row in 0..dim {
                    for col in 0..dim {
                        let identity = if row == col { 1.0 } else { 0.0 };
                        self.factors[row * dim + col] = identity - c * jacobian[row * dim + col];
                    }
                }
                lu::factor(&mut self.factors, dim, &mut self.pivots).is_ok()
            }
        }
    }

    /// Solves `(I − cJ) δ = r` in place in `r` (length `dim`).
    fn solve(&self, r: &mut [f64]) {
        match self.order {
            Some(n) => {
                let (rq, rv) = r.split_at_mut(n);
                for row in 0..n {
                    let coupled: f64 = (0..n)
                        .map(|col| self.coupling[row * n + col] * rq[col])
                        .sum();
                    rv[row] += self.c * coupled;
                }
                lu::solve(&self.factors, n, &self.pivots, rv);
                for row in 0..n {
                    rq[row] += self.c * rv[row];
                }
            }
            None => lu::solve(&self.factors, r.len(), &self.pivots, r),
        }
    }
}

/// Solves `a X = B` in place for the row-major block `block` (`n` rows of `width`
/// entries) with the factors and pivots of `rub_model::lu::factor`: the operations of
/// `rub_model::lu::solve` in the same order, for every column at once.
fn solve_block(a: &[f64], n: usize, pivots: &[usize], block: &mut [f64], width: usize) {
    for col in 0..n {
        let other = pivots[col];
        if other != col {
            for k in 0..width {
                block.swap(col * width + k, other * width + k);
            }
        }
    }
    for row in 0..n {
        let (done, rest) = block.split_at_mut(row * width);
        let target = &mut rest[..width];
        for k in 0..row {
            let factor = a[row * n + k];
            let source = &done[k * width..(k + 1) * width];
            for (t, s) in target.iter_mut().zip(source) {
                *t -= factor * s;
            }
        }
    }
    for row in (0..n).rev() {
        let (head, tail) = block.split_at_mut((row + 1) * width);
        let target = &mut head[row * width..];
        for k in row + 1..n {
            let factor = a[row * n + k];
            let source = &tail[(k - row - 1) * width..(k - row) * width];
            for (t, s) in target.iter_mut().zip(source) {
                *t -= factor * s;
            }
        }
        let pivot = a[row * n + row];
        for t in target.iter_mut() {
            *t /= pivot;
        }
    }
}

/// `out = M X` for the row-major `rows × inner` matrix `matrix` (row stride `stride`,
/// columns from `offset`) and the row-major block `x` (`inner` rows of `width`), in the
/// row order of `x` for every column.
fn multiply_block(
    matrix: &[f64],
    stride: usize,
    offset: usize,
    rows: usize,
    inner: usize,
    x: &[f64],
    width: usize,
    out: &mut [f64],
) {
    for row in 0..rows {
        let target = &mut out[row * width..(row + 1) * width];
        target.fill(0.0);
        for k in 0..inner {
            let factor = matrix[row * stride + offset + k];
            if factor == 0.0 {
                continue;
            }
            let source = &x[k * width..(k + 1) * width];
            for (t, s) in target.iter_mut().zip(source) {
                *t += factor * s;
            }
        }
    }
}

/// Scratch of one integration and the derivatives carried along it.
struct Work {
    dim: usize,
    /// `Some(n)` when `J = [[0, I], [A, B]]`.
    order: Option<usize>,
    /// The derivative columns carried (of [`Derivatives::columns`]).
    columns: Range<usize>,
    /// Whether column `dim` (`∂/∂T`) is among them.
    period_column: Option<usize>,
    /// Stage slopes `k_i`.
    slopes: [Vec<f64>; 5],
    /// `∂k_i/∂(y₀, T)`, row-major `dim × columns.len()`.
    slope_derivatives: [Vec<f64>; 5],
    /// `∂y_n/∂(y₀, T)`, row-major `dim × columns.len()`.
    by_start: Vec<f64>,
    /// The stage's carried derivative `∂(y_n + h Σ a_ij k_j)/∂(y₀, T)` and a product.
    carried: Vec<f64>,
    product: Vec<f64>,
    /// `[A, B + cA]` (row-major `n × 2n`), second order only.
    coupled: Vec<f64>,
    base: Vec<f64>,
    guess: Vec<f64>,
    value: Vec<f64>,
    rates: Vec<f64>,
    delta: Vec<f64>,
    jacobian: Vec<f64>,
    start_matrix: StageMatrix,
    stage_matrix: StageMatrix,
}

impl Work {
    fn new<S: OdeSystem>(
        system: &S,
        dim: usize,
        derivatives: Derivatives,
        columns: Range<usize>,
    ) -> Self {
        let order = system.second_order().filter(|n| 2 * n == dim);
        let width = columns.len();
        let period_column = (derivatives == Derivatives::StateAndPeriod && columns.contains(&dim))
            .then(|| dim - columns.start);
        let mut by_start = vec![0.0; dim * width];
        for col in columns.clone().filter(|col| *col < dim) {
            by_start[col * width + col - columns.start] = 1.0;
        }
        let block = || vec![0.0; dim * width];
        Self {
            dim,
            order,
            period_column,
            slopes: std::array::from_fn(|_| vec![0.0; dim]),
            slope_derivatives: std::array::from_fn(|_| block()),
            by_start,
            carried: block(),
            product: block(),
            coupled: vec![0.0; order.map_or(0, |n| 2 * n * n)],
            base: vec![0.0; dim],
            guess: vec![0.0; dim],
            value: vec![0.0; dim],
            rates: vec![0.0; dim],
            delta: vec![0.0; dim],
            jacobian: vec![0.0; dim * dim],
            start_matrix: StageMatrix::new(dim, order),
            stage_matrix: StageMatrix::new(dim, order),
            columns,
        }
    }

    /// `J = ∂f/∂y` at `(t, y)` into `self.jacobian`, or an error if the system has no
    /// analytic Jacobian.
    fn load_jacobian<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
    ) -> Result<()> {
        if !system.jacobian(time, state, &mut self.jacobian) {
            return Err(SteadyError::OutOfRange {
                name: "shooting Jacobian".into(),
                value: f64::NAN,
                requirement: "needs the analytic Jacobian of the right-hand side".into(),
            });
        }
        Ok(())
    }

    /// One step from `(t, y)` of size `h` (`steps` of them per period), in place; a step
    /// whose stage Newton fails is taken as two half steps instead (at most
    /// [`MAX_SPLITS`] times nested). The derivatives are those of the steps taken.
    #[allow(clippy::too_many_arguments)]
    fn advance<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        h: f64,
        steps: usize,
        state: &mut [f64],
        scales: &[f64],
        depth: usize,
    ) -> Result<()> {
        match self.step(system, time, h, steps, state, scales) {
            Err(_) if depth < MAX_SPLITS => {
                let half = 0.5 * h;
                self.advance(system, time, half, 2 * steps, state, scales, depth + 1)?;
                self.advance(
                    system,
                    time + half,
                    half,
                    2 * steps,
                    state,
                    scales,
                    depth + 1,
                )
            }
            other => other,
        }
    }

    /// One step from `(t, y)` of size `h` (`steps` of them per period), in place (the
    /// state and the carried derivatives change only when every stage converged).
    fn step<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        h: f64,
        steps: usize,
        state: &mut [f64],
        scales: &[f64],
    ) -> Result<()> {
        let dim = self.dim;
        let c = h * GAMMA;
        // Simplified Newton for the stages: one Jacobian and one LU at the step's start
        // serve all five (the diagonal γ is the same), full Newton only as a fallback.
        self.load_jacobian(system, time, state)?;
        let start_factored = self.start_matrix.factor(&self.jacobian, dim, c);
        for stage in 0..5 {
            self.base.copy_from_slice(state);
            for (j, a) in A[stage].iter().enumerate().take(stage) {
                for (b, k) in self.base.iter_mut().zip(&self.slopes[j]) {
                    *b += h * a * k;
                }
            }
            let stage_time = time + C[stage] * h;
            // The guess: f(y_n) for the first stage, the previous slope for the others.
            let mut slope = std::mem::take(&mut self.slopes[stage]);
            if stage == 0 {
                system.rhs(stage_time, state, &mut slope);
            } else {
                slope.copy_from_slice(&self.slopes[stage - 1]);
            }
            self.guess.copy_from_slice(&slope);
            let converged =
                start_factored && self.simplified_stage(system, stage_time, c, &mut slope, scales);
            if !converged {
                slope.copy_from_slice(&self.guess);
                if let Err(error) = self.solve_stage(system, stage_time, c, &mut slope, scales) {
                    self.slopes[stage] = slope;
                    return Err(error);
                }
            }
            self.slopes[stage] = slope;
            if !self.columns.is_empty() {
                self.stage_derivatives(system, stage, stage_time, h, steps)?;
            }
        }
        // Stiffly accurate: y_{n+1} = y_n + h Σ b_j k_j with b = the last row.
        let b = last_row();
        for (j, weight) in b.iter().enumerate() {
            for (y, k) in state.iter_mut().zip(&self.slopes[j]) {
                *y += h * weight * k;
            }
        }
        if !self.columns.is_empty() {
            let width = self.columns.len();
            for (j, weight) in b.iter().enumerate() {
                for (y, k) in self.by_start.iter_mut().zip(&self.slope_derivatives[j]) {
                    *y += h * weight * k;
                }
                if let Some(col) = self.period_column {
                    for row in 0..dim {
                        self.by_start[row * width + col] +=
                            weight * self.slopes[j][row] / steps as f64;
                    }
                }
            }
        }
        Ok(())
    }

    /// The stage value `base + c k` into `self.value`.
    fn stage_value(&mut self, c: f64, slope: &[f64]) {
        for ((v, b), k) in self.value.iter_mut().zip(&self.base).zip(slope) {
            *v = b + c * k;
        }
    }

    /// The largest update `|c δ_i| / (|Y_i| + scale_i)` of the stage value.
    fn change(&self, c: f64, scales: &[f64]) -> f64 {
        (0..self.dim)
            .map(|i| (c * self.delta[i]).abs() / (self.value[i].abs() + scales[i]))
            .fold(0.0_f64, f64::max)
    }

    /// The stage equation's residual `k − f(t, base + c k)` at the slope `k` into
    /// `self.delta`.
    fn stage_residual<S: OdeSystem>(&mut self, system: &mut S, time: f64, c: f64, slope: &[f64]) {
        self.stage_value(c, slope);
        system.rhs(time, &self.value, &mut self.rates);
        for ((d, k), r) in self.delta.iter_mut().zip(slope).zip(&self.rates) {
            *d = k - r;
        }
    }

    /// Simplified Newton iterations of the stage equation `k − f(t, base + c k) = 0` with
    /// the step's LU of `I − c J(y_n)`, in place from the guess in `slope`; `false` when
    /// they do not converge within [`SIMPLIFIED_ITERATIONS`] (the caller then runs full
    /// Newton).
    fn simplified_stage<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        c: f64,
        slope: &mut [f64],
        scales: &[f64],
    ) -> bool {
        for _ in 0..SIMPLIFIED_ITERATIONS {
            self.stage_residual(system, time, c, slope);
            self.start_matrix.solve(&mut self.delta);
            for (k, d) in slope.iter_mut().zip(&self.delta) {
                *k -= d;
            }
            let change = self.change(c, scales);
            if !change.is_finite() {
                return false;
            }
            if change <= STAGE_TOLERANCE {
                return true;
            }
        }
        false
    }

    /// Newton on `k − f(t, base + c k) = 0`, in place from the guess in `slope`.
    fn solve_stage<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        c: f64,
        slope: &mut [f64],
        scales: &[f64],
    ) -> Result<()> {
        let mut previous = f64::INFINITY;
        for _ in 0..STAGE_ITERATIONS {
            self.stage_residual(system, time, c, slope);
            self.factor_stage(system, time, c)?;
            self.stage_matrix.solve(&mut self.delta);
            for (k, d) in slope.iter_mut().zip(&self.delta) {
                *k -= d;
            }
            let change = self.change(c, scales);
            if !change.is_finite() {
                break;
            }
            // Converged, or stagnating at rounding (the update no longer halves).
            if change <= STAGE_TOLERANCE || (change <= 1e-10 && change > 0.5 * previous) {
                return Ok(());
            }
            previous = change;
        }
        Err(SteadyError::NewtonFailed {
            spin: f64::NAN,
            iterations: STAGE_ITERATIONS,
            last_step: previous,
            residual: f64::NAN,
        })
    }

    /// Loads `J` at the stage value `self.value` and factors the stage matrix
    /// `I − c J` (in its `(q, q̇)` form when the state has one).
    fn factor_stage<S: OdeSystem>(&mut self, system: &mut S, time: f64, c: f64) -> Result<()> {
        let value = std::mem::take(&mut self.value);
        let loaded = self.load_jacobian(system, time, &value);
        self.value = value;
        loaded?;
        if !self.stage_matrix.factor(&self.jacobian, self.dim, c) {
            return Err(SteadyError::Singular {
                what: format!("shooting stage matrix at t = {time} s"),
                spin: f64::NAN,
            });
        }
        Ok(())
    }

    /// `∂k_i/∂(y₀, T)` of stage `stage`, from the converged slope: with `J_i` at the
    /// stage value and the carried `X = ∂y_n + h Σ_{j<i} a_ij ∂k_j` (the period column
    /// also `+ Σ_{j≤i} a_ij k_j/N`), `∂k_i = (I − hγ J_i)⁻¹ J_i X`.
    fn stage_derivatives<S: OdeSystem>(
        &mut self,
        system: &mut S,
        stage: usize,
        time: f64,
        h: f64,
        steps: usize,
    ) -> Result<()> {
        let dim = self.dim;
        let width = self.columns.len();
        let c = h * GAMMA;
        let slope = std::mem::take(&mut self.slopes[stage]);
        self.stage_value(c, &slope);
        self.slopes[stage] = slope;
        self.factor_stage(system, time, c)?;
        self.carried.copy_from_slice(&self.by_start);
        for (j, a) in A[stage].iter().enumerate().take(stage) {
            for (x, k) in self.carried.iter_mut().zip(&self.slope_derivatives[j]) {
                *x += h * a * k;
            }
        }
        if let Some(col) = self.period_column {
            let n = steps as f64;
            for row in 0..dim {
                let mut inhomogeneous = GAMMA * self.slopes[stage][row];
                for (j, a) in A[stage].iter().enumerate().take(stage) {
                    inhomogeneous += a * self.slopes[j][row];
                }
                self.carried[row * width + col] += inhomogeneous / n;
            }
        }
        let out = &mut self.slope_derivatives[stage];
        match self.order {
            Some(n) => {
                // ∂k_v = (I − cB − c²A)⁻¹ (A X_q + (B + cA) X_v), ∂k_q = X_v + c ∂k_v.
                for row in 0..n {
                    for col in 0..n {
                        let a = self.jacobian[(n + row) * dim + col];
                        let b = self.jacobian[(n + row) * dim + n + col];
                        self.coupled[row * 2 * n + col] = a;
                        self.coupled[row * 2 * n + n + col] = b + c * a;
                    }
                }
                let (_, velocity_rows) = out.split_at_mut(n * width);
                multiply_block(
                    &self.coupled,
                    2 * n,
                    0,
                    n,
                    2 * n,
                    &self.carried,
                    width,
                    velocity_rows,
                );
                let factors = &self.stage_matrix;
                solve_block(&factors.factors, n, &factors.pivots, velocity_rows, width);
                let (position_rows, velocity_rows) = out.split_at_mut(n * width);
                let carried_velocity = &self.carried[n * width..];
                for ((p, x), v) in position_rows
                    .iter_mut()
                    .zip(carried_velocity)
                    .zip(velocity_rows.iter())
                {
                    *p = x + c * v;
                }
            }
            None => {
                multiply_block(
                    &self.jacobian,
                    dim,
                    0,
                    dim,
                    dim,
                    &self.carried,
                    width,
                    &mut self.product,
                );
                out.copy_from_slice(&self.product);
                let factors = &self.stage_matrix;
                solve_block(&factors.factors, dim, &factors.pivots, out, width);
            }
        }
        Ok(())
    }
}

/// The weights `b_j` (the last row of `A` with `γ` on its diagonal).
fn last_row() -> [f64; 5] {
    [A[4][0], A[4][1], A[4][2], A[4][3], GAMMA]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ẏ = A y` with `A = [[a, −b], [b, a]]` (eigenvalues `a ± ib`), and optionally a
    /// stiff decoupled third component `ẏ₃ = −s y₃`.
    struct Linear {
        a: f64,
        b: f64,
        stiff: f64,
    }

    impl OdeSystem for Linear {
        fn dimension(&self) -> usize {
            3
        }
        fn rhs(&mut self, _time: f64, y: &[f64], out: &mut [f64]) {
            out[0] = self.a * y[0] - self.b * y[1];
            out[1] = self.b * y[0] + self.a * y[1];
            out[2] = -self.stiff * y[2];
        }
        fn jacobian(&mut self, _time: f64, _y: &[f64], out: &mut [f64]) -> bool {
            out.copy_from_slice(&[
                self.a,
                -self.b,
                0.0,
                self.b,
                self.a,
                0.0,
                0.0,
                0.0,
                -self.stiff,
            ]);
            true
        }
    }

    fn error(steps: usize) -> f64 {
        let mut system = Linear {
            a: -0.3,
            b: 2.0,
            stiff: 1e9,
        };
        let period = 3.0;
        let flow = flow(
            &mut system,
            &[1.0, 0.0, 1.0],
            period,
            steps,
            &[1.0; 3],
            Derivatives::State,
        )
        .unwrap();
        let exact = [
            (-0.3 * period).exp() * (2.0 * period).cos(),
            (-0.3 * period).exp() * (2.0 * period).sin(),
        ];
        // The stiff component: L-stability sends it to (R(−1e9 h))^N, at rounding level.
        assert!(flow.end[2].abs() < 1e-12, "stiff component {}", flow.end[2]);
        // Linear system: the monodromy's first column is the end state itself.
        let monodromy = flow.monodromy.unwrap();
        assert!((monodromy[(0, 0)] - flow.end[0]).abs() < 1e-14);
        assert!((monodromy[(1, 0)] - flow.end[1]).abs() < 1e-14);
        (flow.end[0] - exact[0]).hypot(flow.end[1] - exact[1])
    }

    #[test]
    fn sdirk_is_fourth_order_and_l_stable() {
        // Order 4: halving h divides the global error by 2⁴ = 16; ratios within 14–18
        // (the asymptotic regime at λh ≤ 0.03, higher-order terms a few per cent).
        let coarse = error(200);
        let fine = error(400);
        let ratio = coarse / fine;
        assert!(
            (14.0..18.0).contains(&ratio),
            "ratio {ratio} ({coarse:e}, {fine:e})"
        );
    }

    #[test]
    fn period_derivative_matches_differences_of_the_discrete_map() {
        let mut system = Linear {
            a: -0.3,
            b: 2.0,
            stiff: 50.0,
        };
        let start = [0.7, -0.2, 0.4];
        let run = |system: &mut Linear, period: f64, d| {
            flow(system, &start, period, 300, &[1.0; 3], d).unwrap()
        };
        let exact = run(&mut system, 3.0, Derivatives::StateAndPeriod);
        let by_period = exact.by_period.unwrap();
        let step = 1e-5;
        let plus = run(&mut system, 3.0 + step, Derivatives::None).end;
        let minus = run(&mut system, 3.0 - step, Derivatives::None).end;
        for i in 0..3 {
            let difference = (plus[i] - minus[i]) / (2.0 * step);
            // Central difference of the discrete map: truncation step² Φ‴/6 ≈ 1e-10 ×
            // 2³e^{−0.9}/6 ≈ 5e-11 on the rotating pair (the stiff component has decayed to
            // e^{−150}), rounding 1e-16/1e-5 = 1e-11; 1e-8 bounds both with margin.
            let tolerance = 1e-8;
            assert!(
                (difference - by_period[i]).abs() <= tolerance,
                "{i}: {difference} vs {}",
                by_period[i]
            );
        }
    }
}
