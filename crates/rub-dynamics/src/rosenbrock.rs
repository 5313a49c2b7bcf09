//! Linearly implicit Rosenbrock 2(3) of Shampine & Reichelt (1997, "The MATLAB ODE
//! Suite", the method of `ode23s`): L-stable second order with a third-order error
//! estimate and a free continuous extension. One Jacobian (analytic when the system
//! provides one, forward differences otherwise), one `∂f/∂t` by differencing and one LU
//! of `W = I − h d J` per attempt, `d = 1/(2 + √2)`. Second order: the automatic mode now
//! hands over to RODAS4 (`rodas.rs`) instead. Plain slices, all preallocated; the LU
//! (shared with RODAS4) is our own with partial pivoting, in place.

use crate::error::Result;
use crate::iteration::IterationMatrix;
use crate::ode::{error_norm, OdeSystem, SolverKind, StepStats, Stepper};

/// `d = 1/(2 + √2)`.
const GAMMA: f64 = 0.292_893_218_813_452_5;
/// `e₃₂ = 6 + √2`.
const E32: f64 = 7.414_213_562_373_095;

/// The Rosenbrock 2(3) stepper.
pub(crate) struct Rosenbrock23 {
    dimension: usize,
    jacobian: Vec<f64>,
    /// `W = I − hγJ`.
    matrix: IterationMatrix,
    rate_start: Vec<f64>,
    rate_time: Vec<f64>,
    rate_mid: Vec<f64>,
    rate_end: Vec<f64>,
    stage1: Vec<f64>,
    stage2: Vec<f64>,
    stage3: Vec<f64>,
    work: Vec<f64>,
    error: Vec<f64>,
    start_state: Vec<f64>,
    last_step: f64,
    cached_rate: bool,
}

impl Rosenbrock23 {
    /// For `dimension` states; `second_order` from [`crate::ode::OdeSystem::second_order`].
    pub(crate) fn new(dimension: usize, second_order: Option<usize>) -> Self {
        let zeros = || vec![0.0; dimension];
        Self {
            dimension,
            jacobian: vec![0.0; dimension * dimension],
            matrix: IterationMatrix::new(dimension, second_order),
            rate_start: zeros(),
            rate_time: zeros(),
            rate_mid: zeros(),
            rate_end: zeros(),
            stage1: zeros(),
            stage2: zeros(),
            stage3: zeros(),
            work: zeros(),
            error: zeros(),
            start_state: zeros(),
            last_step: 0.0,
            cached_rate: false,
        }
    }
}

/// In-place LU with partial pivoting of the row-major `n × n` matrix; `false` if singular.
pub(crate) fn factorise(matrix: &mut [f64], pivots: &mut [usize], n: usize) -> bool {
    // Small sizes get their own copy with the size a constant: LLVM then unrolls the
    // loops and drops the bounds checks (a 4 × 4 solve went from ≈ 460 to ≈ 100
    // instructions). The operations and their order are the same for every size.
    match n {
        1 => factorise_sized(matrix, pivots, 1),
        2 => factorise_sized(matrix, pivots, 2),
        3 => factorise_sized(matrix, pivots, 3),
        4 => factorise_sized(matrix, pivots, 4),
        5 => factorise_sized(matrix, pivots, 5),
        6 => factorise_sized(matrix, pivots, 6),
        7 => factorise_sized(matrix, pivots, 7),
        8 => factorise_sized(matrix, pivots, 8),
        _ => factorise_sized(matrix, pivots, n),
    }
}

#[inline(always)]
fn factorise_sized(matrix: &mut [f64], pivots: &mut [usize], n: usize) -> bool {
    let matrix = &mut matrix[..n * n];
    let pivots = &mut pivots[..n];
    for col in 0..n {
        let mut best = col;
        let mut best_value = matrix[col * n + col].abs();
        for row in col + 1..n {
            let value = matrix[row * n + col].abs();
            if value > best_value {
                best = row;
                best_value = value;
            }
        }
        if best_value == 0.0 || !best_value.is_finite() {
            return false;
        }
        pivots[col] = best;
        if best != col {
            for k in 0..n {
                matrix.swap(col * n + k, best * n + k);
            }
        }
        let pivot = matrix[col * n + col];
        for row in col + 1..n {
            let factor = matrix[row * n + col] / pivot;
            matrix[row * n + col] = factor;
            if factor != 0.0 {
                for k in col + 1..n {
                    matrix[row * n + k] -= factor * matrix[col * n + k];
                }
            }
        }
    }
    true
}

/// Solves with the factors of [`factorise`], overwriting `rhs`.
pub(crate) fn solve(matrix: &[f64], pivots: &[usize], n: usize, rhs: &mut [f64]) {
    match n {
        1 => solve_sized(matrix, pivots, 1, rhs),
        2 => solve_sized(matrix, pivots, 2, rhs),
        3 => solve_sized(matrix, pivots, 3, rhs),
        4 => solve_sized(matrix, pivots, 4, rhs),
        5 => solve_sized(matrix, pivots, 5, rhs),
        6 => solve_sized(matrix, pivots, 6, rhs),
        7 => solve_sized(matrix, pivots, 7, rhs),
        8 => solve_sized(matrix, pivots, 8, rhs),
        _ => solve_sized(matrix, pivots, n, rhs),
    }
}

#[inline(always)]
fn solve_sized(matrix: &[f64], pivots: &[usize], n: usize, rhs: &mut [f64]) {
    let matrix = &matrix[..n * n];
    let pivots = &pivots[..n];
    let rhs = &mut rhs[..n];
    for col in 0..n {
        rhs.swap(col, pivots[col]);
    }
    for row in 0..n {
        let mut sum = rhs[row];
        for k in 0..row {
            sum -= matrix[row * n + k] * rhs[k];
        }
        rhs[row] = sum;
    }
    for row in (0..n).rev() {
        let mut sum = rhs[row];
        for k in row + 1..n {
            sum -= matrix[row * n + k] * rhs[k];
        }
        rhs[row] = sum / matrix[row * n + row];
    }
}

impl Stepper for Rosenbrock23 {
    fn kind(&self) -> SolverKind {
        SolverKind::Rosenbrock
    }

    fn error_exponent(&self) -> f64 {
        1.0 / 3.0
    }

    fn begin<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        fresh: bool,
        stats: &mut StepStats,
    ) -> Result<()> {
        if fresh || !self.cached_rate {
            system.rhs(time, state, &mut self.rate_start);
            stats.rhs_calls += 1;
        }
        self.cached_rate = true;
        linearise(
            system,
            time,
            state,
            &self.rate_start,
            Linearisation {
                rate_time: &mut self.rate_time,
                jacobian: &mut self.jacobian,
                scratch_state: &mut self.work,
                scratch_rate: &mut self.stage3,
            },
            stats,
        );
        Ok(())
    }

    fn attempt<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        step: f64,
        new_state: &mut [f64],
        tolerances: (f64, f64),
        stats: &mut StepStats,
    ) -> Result<f64> {
        let n = self.dimension;
        // W = I − h d J.
        let context = (SolverKind::Rosenbrock, time, step);
        self.matrix
            .factor_for_step(&self.jacobian, step * GAMMA, context, stats)?;
        // k₁ = W⁻¹ (F₀ + h d T).
        for i in 0..n {
            self.stage1[i] = self.rate_start[i] + step * GAMMA * self.rate_time[i];
        }
        self.matrix.solve(&mut self.stage1);
        // F₁ = f(t + h/2, y + h k₁/2).
        for i in 0..n {
            self.work[i] = state[i] + 0.5 * step * self.stage1[i];
        }
        system.rhs(time + 0.5 * step, &self.work, &mut self.rate_mid);
        // k₂ = W⁻¹ (F₁ − k₁) + k₁.
        for i in 0..n {
            self.stage2[i] = self.rate_mid[i] - self.stage1[i];
        }
        self.matrix.solve(&mut self.stage2);
        for i in 0..n {
            self.stage2[i] += self.stage1[i];
            new_state[i] = state[i] + step * self.stage2[i];
        }
        // F₂ = f(t + h, y_new); k₃ = W⁻¹ (F₂ − e₃₂ (k₂ − F₁) − 2 (k₁ − F₀) + h d T).
        system.rhs(time + step, new_state, &mut self.rate_end);
        stats.rhs_calls += 2;
        for i in 0..n {
            self.stage3[i] = self.rate_end[i]
                - E32 * (self.stage2[i] - self.rate_mid[i])
                - 2.0 * (self.stage1[i] - self.rate_start[i])
                + step * GAMMA * self.rate_time[i];
        }
        self.matrix.solve(&mut self.stage3);
        // Error estimate (h/6)(k₁ − 2k₂ + k₃).
        for i in 0..n {
            self.error[i] = step / 6.0 * (self.stage1[i] - 2.0 * self.stage2[i] + self.stage3[i]);
        }
        self.start_state.copy_from_slice(state);
        self.last_step = step;
        Ok(error_norm(&self.error, state, new_state, tolerances))
    }

    fn dense(&self, fraction: f64, out: &mut [f64]) {
        // y(t + θh) = y + h [θ(1 − θ) k₁ + θ(θ − 2d) k₂] / (1 − 2d).
        let denominator = 1.0 - 2.0 * GAMMA;
        let weight1 = fraction * (1.0 - fraction) / denominator;
        let weight2 = fraction * (fraction - 2.0 * GAMMA) / denominator;
        for i in 0..out.len() {
            out[i] = self.start_state[i]
                + self.last_step * (weight1 * self.stage1[i] + weight2 * self.stage2[i]);
        }
    }

    fn accept(&mut self) {
        std::mem::swap(&mut self.rate_start, &mut self.rate_end);
        self.cached_rate = true;
    }
}

/// Where [`linearise`] writes: `∂f/∂t`, `J` (row-major), and two scratch vectors.
pub(crate) struct Linearisation<'a> {
    /// `∂f/∂t` (out).
    pub rate_time: &'a mut [f64],
    /// `J = ∂f/∂y`, row-major `n × n` (out).
    pub jacobian: &'a mut [f64],
    /// Scratch state, length `n`.
    pub scratch_state: &'a mut [f64],
    /// Scratch rate, length `n`.
    pub scratch_rate: &'a mut [f64],
}

/// The linearisation every Rosenbrock stepper needs at `(t, y)` with `f(t, y)` given in
/// `rate_start`: `∂f/∂t` by a forward difference (one RHS call), and `J` from the system's
/// analytic Jacobian, or by forward differences (one RHS call per column) if it has none.
pub(crate) fn linearise<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    rate_start: &[f64],
    out: Linearisation<'_>,
    stats: &mut StepStats,
) {
    let n = state.len();
    let time_step = f64::EPSILON.sqrt() * time.abs().max(1.0);
    system.rhs(time + time_step, state, out.rate_time);
    stats.rhs_calls += 1;
    for i in 0..n {
        out.rate_time[i] = (out.rate_time[i] - rate_start[i]) / time_step;
    }
    jacobian(
        system,
        time,
        state,
        rate_start,
        out.jacobian,
        (out.scratch_state, out.scratch_rate),
        stats,
    );
}

/// `J = ∂f/∂y` at `(t, y)` (row-major), from the system's analytic Jacobian, or by forward
/// differences about `f(t, y)` (`rate`, used only then) with one RHS call per column.
pub(crate) fn jacobian<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    rate: &[f64],
    jacobian: &mut [f64],
    (scratch_state, scratch_rate): (&mut [f64], &mut [f64]),
    stats: &mut StepStats,
) {
    let n = state.len();
    stats.jacobian_calls += 1;
    if !system.jacobian(time, state, jacobian) {
        scratch_state.copy_from_slice(state);
        for col in 0..n {
            let increment = f64::EPSILON.sqrt() * state[col].abs().max(1e-5);
            scratch_state[col] = state[col] + increment;
            system.rhs(time, scratch_state, scratch_rate);
            stats.rhs_calls += 1;
            for row in 0..n {
                jacobian[row * n + col] = (scratch_rate[row] - rate[row]) / increment;
            }
            scratch_state[col] = state[col];
        }
    }
}
