//! Variable-order (1–5) BDF in the quasi-constant step-size form with the NDF accuracy
//! enhancement (Shampine & Reichelt, *The MATLAB ODE Suite*, 1997): the formulas, constants
//! and step control of scipy's `solve_ivp(method="BDF")`, with the Newton iteration and the
//! reuse of Jacobian and LU of diffsol and CVODE.
//!
//! The history is the backward-difference array `D` of the interpolating polynomial on an
//! equally spaced grid of spacing `h`; a step-size change re-expresses the same polynomial
//! on the new grid (`change_D`). Each step solves the implicit formula by a simplified
//! Newton iteration with the LU of `I − (h/α_k) J`; the Jacobian (the system's analytic one,
//! or forward differences) is refreshed when the Newton iteration fails to converge and,
//! before the next step, when a converged iteration contracted slower than
//! `REFRESH_RATE` (a Jacobian gone stale as the contact rotates); the LU is redone after a
//! new Jacobian and when `h/α_k` has moved more than `COEFFICIENT_CHANGE` from the value it
//! was factored at, not on every change of `h` or of the order. The local error estimate is
//! `C_k ‖∇^{k+1} y‖`, which depends on the solution's own derivatives rather than on the
//! elementary differentials of the right-hand side: on a rolling orbit held round by a stiff
//! contact (black-case-a whirl) that lets BDF take 10× longer steps than Dormand–Prince at the
//! same tolerance. The order and the next step are chosen after `k + 1` equal steps from the
//! estimates at orders `k − 1`, `k`, `k + 1`.
//!
//! Dense output is the step's interpolating polynomial. A changed state after an event
//! restarts the method at order 1. Plain slices, all preallocated; the LU is
//! [`rub_model::lu`], on the `n × n` Schur complement for mechanical states
//! ([`crate::iteration`]).

use crate::error::Result;
use crate::iteration::{IterationMatrix, StartRate};
use crate::{weighted_rms, OdeSystem, SolverKind, Start, StepStats, Stepper, Trial};

const MAX_ORDER: usize = 5;
const ROWS: usize = MAX_ORDER + 3;
/// At most this many Newton iterations (diffsol's `max_iter`; scipy takes 4): with an LU
/// kept across steps the iteration contracts more slowly, and a failed one costs a new
/// Jacobian and LU.
const NEWTON_MAX_ITERATIONS: usize = 10;
/// Newton tolerance in the error norm, `max(10ε/rtol, 0.03)` (diffsol's; scipy's
/// `min(0.03, √rtol)` is 1e-4 at rtol 1e-8 and took 4 iterations and a new Jacobian on most
/// steps of black-case-a whirl, with no gain in the error against a tight reference).
const NEWTON_TOLERANCE: f64 = 0.03;
/// A converged Newton iteration whose contraction rate `‖Δ_{k+1}‖/‖Δ_k‖` exceeded this
/// refreshes the Jacobian before the next step (RADAU5's `THET` criterion, Hairer &
/// Wanner II §IV.8): a contact Jacobian that follows the orbit rotates each step, and a
/// stale one shows as slow contraction. 0.9 is diffsol's divergence limit: with 10
/// iterations a slower rate rarely converges, and at 0.1–0.6 the refreshes (on 19–26 % of
/// black-case-a whirl steps at 0.5) outnumbered the failures they saved.
const REFRESH_RATE: f64 = 0.9;
/// The LU of `I − c J` is kept while the coefficient `c = h/α_k` of the step stays within
/// this relative distance of the one it was factored at (CVODE's `dgmax`, Hindmarsh et
/// al., *SUNDIALS*, 2005): a step-size or order change alone does not refactor, and the
/// Newton increments of a kept LU are scaled by `2/(1 + c/c_LU)` (CVODE's `gamrat`
/// correction), which is exact for both the slow (`|cλ| ≪ 1`) and the stiff (`|cλ| ≫ 1`)
/// modes on average.
const COEFFICIENT_CHANGE: f64 = 0.3;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// NDF coefficients κ_k (Shampine & Reichelt's Table 1; 0 at order 5 = plain BDF5).
const KAPPA: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// The BDF/NDF stepper.
pub(crate) struct Bdf {
    dimension: usize,
    /// `γ_k = Σ_{j ≤ k} 1/j`.
    gamma: [f64; MAX_ORDER + 1],
    /// `α_k = (1 − κ_k) γ_k`.
    alpha: [f64; MAX_ORDER + 1],
    /// `C_k = κ_k γ_k + 1/(k + 1)`.
    error_constant: [f64; MAX_ORDER + 2],
    /// `U_k = R_k(1)` of [`transform`] for each order `k`.
    unit_transforms: [[[f64; MAX_ORDER + 1]; MAX_ORDER + 1]; MAX_ORDER + 1],
    newton_tolerance: f64,
    order: usize,
    /// The spacing `D` is expressed on.
    spacing: f64,
    equal_steps: usize,
    /// Backward differences, `ROWS × n` row-major.
    differences: Vec<f64>,
    /// The differences after the last attempt (what acceptance commits; dense output).
    trial: Vec<f64>,
    jacobian: Vec<f64>,
    jacobian_current: bool,
    /// The last accepted step's Newton iteration contracted slower than [`REFRESH_RATE`].
    refresh_due: bool,
    /// Contraction rate of the last Newton iteration (0 if it took one iteration).
    newton_rate: f64,
    /// `newton_rate` of the last attempt exceeded [`REFRESH_RATE`].
    trial_slow: bool,
    matrix: IterationMatrix,
    factorised: bool,
    /// The coefficient `c` the LU was factored at.
    factored_coefficient: f64,
    predicted: Vec<f64>,
    psi: Vec<f64>,
    /// `1/(atol + rtol |y|)` of the error norm.
    weight: Vec<f64>,
    correction: Vec<f64>,
    iterate: Vec<f64>,
    rate: Vec<f64>,
    increment: Vec<f64>,
    /// Last attempt: order, converged, error norm, the safety factor from its iterations.
    trial_order: usize,
    converged: bool,
    trial_error: f64,
    safety: f64,
    /// The step chosen after the last acceptance.
    next_step: f64,
}

impl Bdf {
    /// For `dimension` states, with the iteration matrix the system asks for
    /// ([`IterationMatrix::for_system`]).
    pub(crate) fn new(dimension: usize, matrix: IterationMatrix, relative_tolerance: f64) -> Self {
        let mut gamma = [0.0; MAX_ORDER + 1];
        for k in 1..=MAX_ORDER {
            gamma[k] = gamma[k - 1] + 1.0 / k as f64;
        }
        let alpha = std::array::from_fn(|k| (1.0 - KAPPA[k]) * gamma[k]);
        let mut error_constant = [0.0; MAX_ORDER + 2];
        for (k, constant) in error_constant.iter_mut().enumerate() {
            let (kappa, gamma) = if k <= MAX_ORDER {
                (KAPPA[k], gamma[k])
            } else {
                (0.0, 0.0)
            };
            *constant = kappa * gamma + 1.0 / (k + 1) as f64;
        }
        let zeros = || vec![0.0; dimension];
        Self {
            dimension,
            gamma,
            alpha,
            error_constant,
            unit_transforms: std::array::from_fn(|order| transform(order, 1.0)),
            newton_tolerance: (10.0 * f64::EPSILON / relative_tolerance).max(NEWTON_TOLERANCE),
            order: 1,
            spacing: 1.0,
            equal_steps: 0,
            differences: vec![0.0; ROWS * dimension],
            trial: vec![0.0; ROWS * dimension],
            // A banded matrix takes its Jacobian straight into the band.
            jacobian: vec![
                0.0;
                if matrix.is_banded() {
                    0
                } else {
                    dimension * dimension
                }
            ],
            jacobian_current: false,
            refresh_due: false,
            newton_rate: 0.0,
            trial_slow: false,
            matrix,
            factorised: false,
            factored_coefficient: 0.0,
            predicted: zeros(),
            psi: zeros(),
            weight: zeros(),
            correction: zeros(),
            iterate: zeros(),
            rate: zeros(),
            increment: zeros(),
            trial_order: 1,
            converged: true,
            trial_error: 0.0,
            safety: 0.9,
            next_step: 0.0,
        }
    }

    /// `J` at `(t, y)`: into the band, analytic, or by forward differences about an
    /// `f(t, y)` evaluated for them.
    fn refresh_jacobian<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        stats: &mut StepStats,
    ) {
        self.matrix.load_jacobian(
            system,
            (time, state),
            &mut self.jacobian,
            StartRate::Evaluate(&mut self.rate),
            (&mut self.iterate, &mut self.increment),
            stats,
        );
        self.jacobian_current = true;
        self.factorised = false;
    }

    /// Re-expresses the differences up to the current order on a grid `factor` times wider
    /// (scipy's `change_D`: `D ← (R(factor) U)ᵀ D` with `U = R(1)`).
    fn rescale(&mut self, spacing: f64) {
        let factor = spacing / self.spacing;
        let order = self.order;
        let size = order + 1;
        let r = transform(order, factor);
        let u = &self.unit_transforms[order];
        let mut ru = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
        for i in 0..size {
            for j in 0..size {
                let mut sum = 0.0;
                for k in 0..size {
                    sum += r[i][k] * u[k][j];
                }
                ru[i][j] = sum;
            }
        }
        let n = self.dimension;
        let old = &mut self.trial[..size * n];
        old.copy_from_slice(&self.differences[..size * n]);
        for (row, new) in self.differences[..size * n].chunks_exact_mut(n).enumerate() {
            new.fill(0.0);
            for (k, old_row) in old.chunks_exact(n).enumerate() {
                let weight = ru[k][row];
                for (value, previous) in new.iter_mut().zip(old_row) {
                    *value += weight * previous;
                }
            }
        }
        // Exactly the step asked for (a product would drift by an ulp now and then).
        self.spacing = spacing;
        self.equal_steps = 0;
    }

    /// The simplified Newton iteration for `y_new`; writes the iterate and the accumulated
    /// correction `d = y_new − y_pred`. Returns (converged, iterations).
    fn newton<S: OdeSystem>(
        &mut self,
        system: &mut S,
        new_time: f64,
        coefficient: f64,
        stats: &mut StepStats,
    ) -> (bool, usize) {
        let n = self.dimension;
        self.iterate.copy_from_slice(&self.predicted);
        self.correction.fill(0.0);
        let mut previous_norm: Option<f64> = None;
        let mut iterations = 0;
        // CVODE's correction of an LU factored at another coefficient (see
        // [`COEFFICIENT_CHANGE`]); exactly 1 on a fresh LU.
        let ratio = coefficient / self.factored_coefficient;
        let scale = if ratio == 1.0 {
            1.0
        } else {
            2.0 / (1.0 + ratio)
        };
        self.newton_rate = 0.0;
        for k in 0..NEWTON_MAX_ITERATIONS {
            iterations = k + 1;
            system.rhs(new_time, &self.iterate, &mut self.rate);
            stats.rhs_calls += 1;
            if self.rate.iter().any(|v| !v.is_finite()) {
                return (false, iterations);
            }
            let terms = self.rate[..n]
                .iter()
                .zip(&self.psi[..n])
                .zip(&self.correction[..n]);
            for (increment, ((rate, psi), correction)) in self.increment[..n].iter_mut().zip(terms)
            {
                *increment = coefficient * rate - psi - correction;
            }
            self.matrix.solve(&mut self.increment);
            if scale != 1.0 {
                for increment in &mut self.increment[..n] {
                    *increment *= scale;
                }
            }
            let norm = weighted_rms(&self.increment, &self.weight);
            let rate = previous_norm.map(|previous| norm / previous);
            if let Some(rate) = rate {
                self.newton_rate = self.newton_rate.max(rate);
                let remaining = (NEWTON_MAX_ITERATIONS - k) as i32;
                if rate >= 1.0 || rate.powi(remaining) / (1.0 - rate) * norm > self.newton_tolerance
                {
                    return (false, iterations);
                }
            }
            let updates = self.iterate[..n]
                .iter_mut()
                .zip(&mut self.correction[..n])
                .zip(&self.increment[..n]);
            for ((iterate, correction), increment) in updates {
                *iterate += increment;
                *correction += increment;
            }
            if norm == 0.0
                || rate.is_some_and(|rate| rate / (1.0 - rate) * norm < self.newton_tolerance)
            {
                return (true, iterations);
            }
            previous_norm = Some(norm);
        }
        (false, iterations)
    }
}

/// scipy's `compute_R(order, factor)`: the cumulative products down the columns of
/// `M[0][·] = 1`, `M[i][j] = (i − 1 − factor·j)/i` (`i, j ≥ 1`), `M[i][0] = 0`.
fn transform(order: usize, factor: f64) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    let mut r = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    r[0][..=order].fill(1.0);
    for i in 1..=order {
        for j in 0..=order {
            let entry = if j == 0 {
                0.0
            } else {
                (i as f64 - 1.0 - factor * j as f64) / i as f64
            };
            r[i][j] = r[i - 1][j] * entry;
        }
    }
    r
}

impl Stepper for Bdf {
    fn kind(&self) -> SolverKind {
        SolverKind::Bdf
    }

    fn error_exponent(&self) -> f64 {
        1.0 / (self.order + 1) as f64
    }

    fn begin<S: OdeSystem>(&mut self, system: &mut S, start: Start<'_>) -> Result<()> {
        let (time, state, fresh, stats) = (start.time, start.state, start.fresh, start.stats);
        if !fresh {
            return Ok(());
        }
        // (Re)start at order 1 from (t, y): D₀ = y, D₁ = h f with h = 1 until the first
        // attempt rescales it to the step tried.
        let n = self.dimension;
        self.differences.fill(0.0);
        self.differences[..n].copy_from_slice(state);
        system.rhs(time, state, &mut self.differences[n..2 * n]);
        stats.rhs_calls += 1;
        self.spacing = 1.0;
        self.order = 1;
        self.equal_steps = 0;
        self.refresh_jacobian(system, time, state, stats);
        Ok(())
    }

    fn attempt<S: OdeSystem>(&mut self, system: &mut S, trial: Trial<'_>) -> Result<f64> {
        let (time, state, step) = (trial.time, trial.state, trial.step);
        let (new_state, tolerances, stats) = (trial.new_state, trial.tolerances, trial.stats);
        let n = self.dimension;
        if step != self.spacing {
            self.rescale(step);
        }
        let order = self.order;
        let new_time = time + step;
        // y_pred = Σ_{j ≤ k} ∇^j y, ψ = Σ_{j ≤ k} γ_j ∇^j y / α_k (row by row; γ₀ = 0).
        let (predicted, psi) = (&mut self.predicted[..n], &mut self.psi[..n]);
        predicted.fill(0.0);
        psi.fill(0.0);
        for (row, values) in self.differences[..(order + 1) * n]
            .chunks_exact(n)
            .enumerate()
        {
            let gamma = self.gamma[row];
            for ((predicted, psi), value) in predicted.iter_mut().zip(psi.iter_mut()).zip(values) {
                *predicted += value;
                *psi += gamma * value;
            }
        }
        let alpha = self.alpha[order];
        let weight = &mut self.weight[..n];
        for (i, ((psi, weight), predicted)) in
            psi.iter_mut().zip(weight).zip(predicted.iter()).enumerate()
        {
            *psi /= alpha;
            *weight = 1.0 / tolerances.scale(i, predicted.abs());
        }
        let coefficient = step / self.alpha[order];
        if self.refresh_due && !self.jacobian_current {
            self.refresh_jacobian(system, time, state, stats);
        }
        self.refresh_due = false;
        let (converged, iterations) = loop {
            let drift = (coefficient / self.factored_coefficient - 1.0).abs();
            if !self.factorised || drift.is_nan() || drift > COEFFICIENT_CHANGE {
                let context = (SolverKind::Bdf, time, step);
                self.matrix
                    .factor_for_step(&self.jacobian, coefficient, context, stats)?;
                self.factorised = true;
                self.factored_coefficient = coefficient;
            }
            let outcome = self.newton(system, new_time, coefficient, stats);
            stats.newton_iterations += outcome.1;
            if outcome.0 || self.jacobian_current {
                break outcome;
            }
            let predicted = std::mem::take(&mut self.predicted);
            self.refresh_jacobian(system, new_time, &predicted, stats);
            self.predicted = predicted;
        };
        self.trial_order = order;
        self.converged = converged;
        self.trial_slow = converged && self.newton_rate > REFRESH_RATE;
        if !converged {
            // The driver halves the step (`propose_step`); the halved coefficient is
            // beyond [`COEFFICIENT_CHANGE`], so the LU is then redone.
            new_state.copy_from_slice(&self.predicted);
            self.trial_error = f64::INFINITY;
            return Ok(f64::INFINITY);
        }
        self.safety = 0.9 * (2 * NEWTON_MAX_ITERATIONS + 1) as f64
            / (2 * NEWTON_MAX_ITERATIONS + iterations) as f64;
        let constant = self.error_constant[order];
        for i in 0..n {
            self.weight[i] = 1.0 / tolerances.scale(i, self.iterate[i].abs());
            self.increment[i] = constant * self.correction[i];
        }
        let error = weighted_rms(&self.increment, &self.weight);
        // The differences if accepted: ∇^{k+2} = d − ∇^{k+1}, ∇^{k+1} = d, then the
        // running sums down to row 0 (= y_new).
        self.trial.copy_from_slice(&self.differences);
        let old_next = &self.differences[(order + 1) * n..(order + 2) * n];
        let (next, after) = self.trial[(order + 1) * n..(order + 3) * n].split_at_mut(n);
        for (((next, after), d), old) in next
            .iter_mut()
            .zip(after.iter_mut())
            .zip(&self.correction[..n])
            .zip(old_next)
        {
            *after = d - old;
            *next = *d;
        }
        for row in (0..=order).rev() {
            let (lower, upper) = self.trial.split_at_mut((row + 1) * n);
            for (value, above) in lower[row * n..].iter_mut().zip(&upper[..n]) {
                *value += above;
            }
        }
        new_state.copy_from_slice(&self.trial[..n]);
        self.trial_error = error;
        Ok(error)
    }

    fn dense(&self, fraction: f64, out: &mut [f64]) {
        // y(t₀ + θh) = D₀ + Σ_j D_{j+1} Π_{m ≤ j} (θ − 1 + m)/(m + 1), on the new step's
        // differences (grid t₁ − m h).
        let n = self.dimension;
        let out = &mut out[..n];
        out.copy_from_slice(&self.trial[..n]);
        let mut product = 1.0;
        let rows = self.trial[n..(self.trial_order + 1) * n].chunks_exact(n);
        for (j, row) in rows.enumerate() {
            product *= (fraction - 1.0 + j as f64) / (j + 1) as f64;
            for (value, difference) in out.iter_mut().zip(row) {
                *value += difference * product;
            }
        }
    }

    fn accept(&mut self) {
        let n = self.dimension;
        // `trial` keeps serving dense output of the accepted step.
        self.differences.copy_from_slice(&self.trial);
        // The next step refreshes the Jacobian first if this one's Newton iteration was
        // slow, and may refresh it once if its own iteration fails.
        self.jacobian_current = false;
        self.refresh_due = self.trial_slow;
        self.equal_steps += 1;
        let order = self.order;
        if self.equal_steps < order + 1 {
            self.next_step = self.spacing;
            return;
        }
        let error_lower = if order > 1 {
            let constant = self.error_constant[order - 1];
            for i in 0..n {
                self.increment[i] = constant * self.differences[order * n + i];
            }
            weighted_rms(&self.increment, &self.weight)
        } else {
            f64::INFINITY
        };
        let error_higher = if order < MAX_ORDER {
            let constant = self.error_constant[order + 1];
            for i in 0..n {
                self.increment[i] = constant * self.differences[(order + 2) * n + i];
            }
            weighted_rms(&self.increment, &self.weight)
        } else {
            f64::INFINITY
        };
        let factors = [
            error_lower.powf(-1.0 / order as f64),
            self.trial_error.powf(-1.0 / (order + 1) as f64),
            error_higher.powf(-1.0 / (order + 2) as f64),
        ];
        // The first maximum, as numpy's argmax.
        let mut best = 0;
        for idx in 1..3 {
            if factors[idx] > factors[best] {
                best = idx;
            }
        }
        self.order = order + best - 1;
        self.equal_steps = 0;
        let factor = (self.safety * factors[best]).min(MAX_FACTOR);
        self.next_step = self.spacing * factor;
    }

    fn error_ratios(&self, out: &mut [f64]) -> bool {
        for ((out, increment), weight) in out.iter_mut().zip(&self.increment).zip(&self.weight) {
            *out = increment * weight;
        }
        true
    }

    fn propose_step(&self, step: f64, accepted: bool) -> Option<f64> {
        Some(if accepted {
            self.next_step
        } else if !self.converged {
            0.5 * step
        } else {
            let factor = self.safety * self.trial_error.powf(-1.0 / (self.order + 1) as f64);
            step * factor.max(MIN_FACTOR)
        })
    }
}
