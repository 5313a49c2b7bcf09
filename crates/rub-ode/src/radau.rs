//! Radau IIA of order 5 (three stages), as in Hairer & Wanner's RADAU5 (*Solving Ordinary
//! Differential Equations II*, §IV.8), with the constants of scipy's `Radau`: L-stable, so a
//! lightly damped mode far above `1/h` is damped, not amplified, at any step; BDF of order 5
//! is unstable for such a mode when `h·ω ∈ [0.71, 9.4]`.
//!
//! The collocation system for the stage increments `Z_i = Y_i − y₀` is solved by the
//! simplified Newton iteration on the transformed increments `W = T⁻¹ Z`, which splits the
//! `3n` system into one real system `(γ/h − J) ΔW₀ = …` and one complex system
//! `((α + iβ)/h − J) (ΔW₁ + iΔW₂) = …` (`γ`, `α ± iβ` the eigenvalues of the inverse of the
//! Butcher matrix). Both are [`IterationMatrix`] solves of `I − cJ`, at `c = h/γ` and at the
//! complex `c = h/(α + iβ)` (the banded mass form then factors the complex band
//! `M − c ∂F/∂q̇ − c² ∂F/∂q`, see `iteration.rs`). The iteration stops by Hairer's rule
//! `η‖ΔW‖ ≤ κ`, `η = θ/(1 − θ)` from the contraction rate `θ`, carried to the next step as
//! `η ← max(η, ε)^0.8`, so a step whose first increment is already small takes one iteration.
//!
//! The error estimate is the embedded order-3 difference filtered by `(γ/h − J)⁻¹`
//! (Hairer–Wanner's (8.20)), which keeps it bounded on stiff components; on the first step
//! and after a rejection with an estimate above 1 it is refined once more through `f`
//! ((8.21)). The step size follows Gustafsson's predictive controller with Hairer's
//! safety factor that falls with the Newton iterations. The Jacobian is kept across steps
//! while the Newton iteration contracts faster than [`JACOBIAN_RATE`], and the LUs while the
//! step stays the same: a new step within `[1, 1.2]` of the old one is not taken (Hairer's
//! `quot1`, `quot2`), so the factors are reused.
//!
//! Dense output is the collocation polynomial of the step (cubic); its extrapolation gives
//! the Newton iteration's starting stages on the next step. All buffers are preallocated.

use num_complex::Complex64;

use crate::error::Result;
use crate::iteration::{IterationMatrix, StartRate};
use crate::{weighted_rms, OdeSystem, SolverKind, Start, StepStats, Stepper, Trial};

const SQRT6: f64 = 2.449_489_742_783_178;
/// Collocation nodes `c_i`.
const NODES: [f64; 3] = [(4.0 - SQRT6) / 10.0, (4.0 + SQRT6) / 10.0, 1.0];
/// Weights of the embedded error estimate `Σ e_i Z_i / h`.
const ERROR_WEIGHTS: [f64; 3] = [
    (-13.0 - 7.0 * SQRT6) / 3.0,
    (-13.0 + 7.0 * SQRT6) / 3.0,
    -1.0 / 3.0,
];
/// `T` of `A⁻¹ = T Λ T⁻¹` (rows: `Z = T W`), to the digits scipy gives (more than an
/// `f64` holds; the literal rounds to the nearest).
#[allow(clippy::excessive_precision)]
const T: [[f64; 3]; 3] = [
    [
        0.094_438_762_488_975_24,
        -0.141_255_295_020_954_21,
        0.030_029_194_105_147_42,
    ],
    [
        0.250_213_122_965_333_32,
        0.204_129_352_293_799_94,
        -0.382_942_112_757_261_92,
    ],
    [1.0, 1.0, 0.0],
];
/// `T⁻¹` (scipy's digits, as `T`).
#[allow(clippy::excessive_precision)]
const T_INVERSE: [[f64; 3]; 3] = [
    [
        4.178_718_591_551_904_28,
        0.327_682_820_761_062_37,
        0.523_376_445_499_449_51,
    ],
    [
        -4.178_718_591_551_904_28,
        -0.327_682_820_761_062_37,
        0.476_623_554_500_550_44,
    ],
    [
        0.502_872_634_945_786_82,
        -2.571_926_949_855_605_22,
        0.596_039_204_828_224_92,
    ],
];
/// Coefficients of the dense output `y₀ + Σ_j Q_j θ^{j+1}`, `Q = Zᵀ P`.
const DENSE: [[f64; 3]; 3] = [
    [
        13.0 / 3.0 + 7.0 * SQRT6 / 3.0,
        -23.0 / 3.0 - 22.0 * SQRT6 / 3.0,
        10.0 / 3.0 + 5.0 * SQRT6,
    ],
    [
        13.0 / 3.0 - 7.0 * SQRT6 / 3.0,
        -23.0 / 3.0 + 22.0 * SQRT6 / 3.0,
        10.0 / 3.0 - 5.0 * SQRT6,
    ],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0],
];
/// At most this many Newton iterations (Hairer's default `NIT`).
const NEWTON_MAX_ITERATIONS: usize = 7;
/// The Jacobian is refreshed after an accepted step whose Newton iteration contracted
/// slower than this (Hairer's `THET`; 0.001 by default, 0.1 "when Jacobian evaluations are
/// costly": here each refresh also costs a real and a complex LU).
const JACOBIAN_RATE: f64 = 0.1;
/// A proposed step within `[KEEP_LOW, KEEP_HIGH]` times the last one keeps it and its LUs
/// (Hairer's `quot1`, `quot2`).
const KEEP_LOW: f64 = 1.0;
const KEEP_HIGH: f64 = 1.2;
/// Step-size factor limits per step (Hairer's `facr`, `facl`): at most 8× longer, 5×
/// shorter.
const MAX_FACTOR: f64 = 8.0;
const MIN_FACTOR: f64 = 0.2;
const SAFETY: f64 = 0.9;

/// Hairer's `fnewt = max(10ε/tolst, min(0.03, √tolst))` on his internal tolerance
/// `tolst = 0.1 rtol^{2/3}` (RADAU5 rescales the user's rtol so; its error estimate is of
/// order 3 in a method of order 5).
fn newton_tolerance(relative_tolerance: f64) -> f64 {
    let internal = 0.1 * relative_tolerance.powf(2.0 / 3.0);
    (10.0 * f64::EPSILON / internal).max(0.03f64.min(internal.sqrt()))
}

/// The eigenvalues of the inverse Butcher matrix: `γ` (real) and `α + iβ` (one of the pair).
fn eigenvalues() -> (f64, Complex64) {
    let cube_root = 3f64.cbrt();
    let real = 3.0 + cube_root * cube_root - cube_root;
    let complex = Complex64::new(
        3.0 + 0.5 * (cube_root - cube_root * cube_root),
        -0.5 * (3f64.powf(5.0 / 6.0) + 3f64.powf(7.0 / 6.0)),
    );
    (real, complex)
}

/// The RADAU5 stepper.
pub(crate) struct Radau {
    dimension: usize,
    real_eigenvalue: f64,
    complex_eigenvalue: Complex64,
    matrix: IterationMatrix,
    /// Dense `J` (empty when the Jacobian goes straight into the band).
    jacobian: Vec<f64>,
    jacobian_current: bool,
    refresh_due: bool,
    /// The step the LUs were factored at (0: none).
    factored_step: f64,
    newton_tolerance: f64,
    /// Hairer's `faccon` = `θ/(1 − θ)` of the last iteration, carried across steps.
    convergence: f64,
    /// Contraction rate of the last attempt's Newton iteration.
    theta: f64,
    /// `f(t₀, y₀)`.
    rate_start: Vec<f64>,
    /// Stage increments `Z`, transformed `W`, Newton increments, stage rates: `3 × n`.
    stages: Vec<f64>,
    transformed: Vec<f64>,
    increments: Vec<f64>,
    rates: Vec<f64>,
    /// `1/(atol + rtol |y₀|)`, then of the error norm.
    weight: Vec<f64>,
    scratch: Vec<f64>,
    error: Vec<f64>,
    /// Dense output of the last attempt: `y₀` and `Q` (`3 × n`).
    dense_start: Vec<f64>,
    dense_coefficients: Vec<f64>,
    /// The last accepted step's dense output and size, for the starting stages.
    accepted_start: Vec<f64>,
    accepted_coefficients: Vec<f64>,
    accepted_step: f64,
    /// The last attempt's step, error, convergence, iterations.
    trial_step: f64,
    trial_error: f64,
    converged: bool,
    iterations: usize,
    /// Gustafsson's memory: the last accepted step and its error (0: none yet).
    previous_step: f64,
    previous_error: f64,
    /// No step accepted since the (re)start; an attempt after a rejection.
    first: bool,
    rejected: bool,
    next_step: f64,
}

impl Radau {
    /// For `dimension` states, with the iteration matrix the system asks for
    /// ([`IterationMatrix::for_system`]).
    pub(crate) fn new(
        dimension: usize,
        mut matrix: IterationMatrix,
        relative_tolerance: f64,
    ) -> Self {
        matrix.enable_complex();
        let (real_eigenvalue, complex_eigenvalue) = eigenvalues();
        let zeros = |count: usize| vec![0.0; count * dimension];
        let dense_jacobian = if matrix.is_banded() {
            0
        } else {
            dimension * dimension
        };
        Self {
            dimension,
            real_eigenvalue,
            complex_eigenvalue,
            matrix,
            jacobian: vec![0.0; dense_jacobian],
            jacobian_current: false,
            refresh_due: false,
            factored_step: 0.0,
            newton_tolerance: newton_tolerance(relative_tolerance),
            convergence: 1.0,
            theta: 0.0,
            rate_start: zeros(1),
            stages: zeros(3),
            transformed: zeros(3),
            increments: zeros(3),
            rates: zeros(3),
            weight: zeros(1),
            scratch: zeros(1),
            error: zeros(1),
            dense_start: zeros(1),
            dense_coefficients: zeros(3),
            accepted_start: zeros(1),
            accepted_coefficients: zeros(3),
            accepted_step: 0.0,
            trial_step: 0.0,
            trial_error: 0.0,
            converged: true,
            iterations: 0,
            previous_step: 0.0,
            previous_error: 0.0,
            first: true,
            rejected: false,
            next_step: 0.0,
        }
    }

    /// `J` at `(t, y)`: into the band, analytic, or by forward differences about the
    /// `f(t₀, y₀)` of [`Stepper::begin`].
    fn refresh_jacobian<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        stats: &mut StepStats,
    ) {
        let n = self.dimension;
        let (probe, rate) = self.increments.split_at_mut(n);
        self.matrix.load_jacobian(
            system,
            (time, state),
            &mut self.jacobian,
            StartRate::Held(&self.rate_start),
            (probe, &mut rate[..n]),
            stats,
        );
        self.jacobian_current = true;
        self.factored_step = 0.0;
    }

    /// The real and the complex LU at `step`.
    fn factor(&mut self, time: f64, step: f64, stats: &mut StepStats) -> Result<()> {
        let context = (SolverKind::Radau, time, step);
        let real = step / self.real_eigenvalue;
        let complex = Complex64::new(step, 0.0) / self.complex_eigenvalue;
        self.matrix
            .factor_for_step(&self.jacobian, real, context, stats)?;
        self.matrix
            .factor_complex_for_step(&self.jacobian, complex, context, stats)?;
        self.factored_step = step;
        Ok(())
    }

    /// Starting stages: the last accepted step's collocation polynomial extrapolated to
    /// `t₀ + c_i h`, minus `y₀`; zero after a (re)start.
    fn starting_stages(&mut self, state: &[f64], step: f64) {
        let n = self.dimension;
        if self.accepted_step <= 0.0 {
            self.stages.fill(0.0);
            return;
        }
        let ratio = step / self.accepted_step;
        for (i, stage) in self.stages.chunks_exact_mut(n).enumerate() {
            let x = 1.0 + ratio * NODES[i];
            let powers = [x, x * x, x * x * x];
            for (k, value) in stage.iter_mut().enumerate() {
                let mut sum = self.accepted_start[k] - state[k];
                for (j, power) in powers.iter().enumerate() {
                    sum += self.accepted_coefficients[j * n + k] * power;
                }
                *value = sum;
            }
        }
    }

    /// The simplified Newton iteration on `W` from the starting stages; returns whether it
    /// converged, with the stages `Z = T W` in `stages`.
    fn newton<S: OdeSystem>(
        &mut self,
        system: &mut S,
        (time, state, step): (f64, &[f64], f64),
        stats: &mut StepStats,
    ) -> bool {
        let n = self.dimension;
        transform(&T_INVERSE, &self.stages, &mut self.transformed, n);
        let real = step / self.real_eigenvalue;
        let complex = Complex64::new(step, 0.0) / self.complex_eigenvalue;
        let mut previous_norm = 0.0;
        let mut previous_ratio = 0.0;
        self.theta = JACOBIAN_RATE;
        self.iterations = 0;
        for k in 0..NEWTON_MAX_ITERATIONS {
            self.iterations = k + 1;
            stats.newton_iterations += 1;
            for i in 0..3 {
                for ((probe, y), z) in self
                    .scratch
                    .iter_mut()
                    .zip(state)
                    .zip(&self.stages[i * n..])
                {
                    *probe = y + z;
                }
                let rates = &mut self.rates[i * n..(i + 1) * n];
                system.rhs(time + NODES[i] * step, &self.scratch, rates);
                stats.rhs_calls += 1;
            }
            if self.rates.iter().any(|v| !v.is_finite()) {
                return false;
            }
            self.newton_right_hand_sides(real, complex);
            let (first, rest) = self.increments.split_at_mut(n);
            let (re, im) = rest.split_at_mut(n);
            self.matrix.solve(first);
            self.matrix.solve_complex(re, im);
            let norm = self.increment_norm();
            if k > 0 {
                let ratio = norm / previous_norm;
                self.theta = if k == 1 {
                    ratio
                } else {
                    (ratio * previous_ratio).sqrt()
                };
                previous_ratio = ratio;
                if self.theta >= 0.99 {
                    return false;
                }
                self.convergence = self.theta / (1.0 - self.theta);
                let remaining = (NEWTON_MAX_ITERATIONS - 1 - k) as i32;
                let projected =
                    self.convergence * norm * self.theta.powi(remaining) / self.newton_tolerance;
                if projected >= 1.0 {
                    return false;
                }
            }
            previous_norm = norm;
            for (w, dw) in self.transformed.iter_mut().zip(&self.increments) {
                *w += dw;
            }
            transform(&T, &self.transformed, &mut self.stages, n);
            if self.convergence * norm <= self.newton_tolerance || norm == 0.0 {
                return true;
            }
        }
        false
    }

    /// The right-hand sides of the transformed systems in `increments`:
    /// `c_γ (T⁻¹F)₀ − W₀` and `c_α (T⁻¹F)₁₊ᵢ₂ − (W₁ + iW₂)`.
    fn newton_right_hand_sides(&mut self, real: f64, complex: Complex64) {
        let n = self.dimension;
        let (f0, rest) = self.rates.split_at(n);
        let (f1, f2) = rest.split_at(n);
        let (w0, rest) = self.transformed.split_at(n);
        let (w1, w2) = rest.split_at(n);
        let (first, rest) = self.increments.split_at_mut(n);
        let (re, im) = rest.split_at_mut(n);
        let ti = &T_INVERSE;
        for k in 0..n {
            let (a, b, c) = (f0[k], f1[k], f2[k]);
            let g0 = ti[0][0] * a + ti[0][1] * b + ti[0][2] * c;
            let g = Complex64::new(
                ti[1][0] * a + ti[1][1] * b + ti[1][2] * c,
                ti[2][0] * a + ti[2][1] * b + ti[2][2] * c,
            );
            first[k] = real * g0 - w0[k];
            let value = complex * g - Complex64::new(w1[k], w2[k]);
            re[k] = value.re;
            im[k] = value.im;
        }
    }

    /// RMS of the `3n` Newton increments, each scaled by its component's weight.
    fn increment_norm(&self) -> f64 {
        let n = self.dimension;
        let mut sum = 0.0;
        for block in self.increments.chunks_exact(n) {
            for (value, weight) in block.iter().zip(&self.weight) {
                sum += (value * weight).powi(2);
            }
        }
        (sum / (3 * n).max(1) as f64).sqrt()
    }

    /// The filtered error estimate `(γ/h − J)⁻¹ (f₀ + Σ e_i Z_i/h)` into `error`, and its
    /// norm; `refine` passes it once more through `f` (Hairer–Wanner (8.21)).
    fn error_estimate<S: OdeSystem>(
        &mut self,
        system: &mut S,
        (time, state, step): (f64, &[f64], f64),
        refine: bool,
        stats: &mut StepStats,
    ) -> f64 {
        let n = self.dimension;
        let real = step / self.real_eigenvalue;
        // scratch = Σ e_i Z_i / h (kept for the refinement).
        for k in 0..n {
            let mut sum = 0.0;
            for (i, weight) in ERROR_WEIGHTS.iter().enumerate() {
                sum += weight * self.stages[i * n + k];
            }
            self.scratch[k] = sum / step;
        }
        for k in 0..n {
            self.error[k] = real * (self.rate_start[k] + self.scratch[k]);
        }
        self.matrix.solve(&mut self.error);
        let mut norm = weighted_rms(&self.error, &self.weight);
        if refine && norm > 1.0 {
            let (probe, rate) = self.increments.split_at_mut(n);
            for ((probe, y), e) in probe.iter_mut().zip(state).zip(&self.error) {
                *probe = y + e;
            }
            system.rhs(time, probe, &mut rate[..n]);
            stats.rhs_calls += 1;
            for k in 0..n {
                self.error[k] = real * (rate[k] + self.scratch[k]);
            }
            self.matrix.solve(&mut self.error);
            norm = weighted_rms(&self.error, &self.weight);
        }
        norm
    }

    /// Hairer's step-size factor for the last attempt, with Gustafsson's prediction on an
    /// accepted step after the first.
    fn step_factor(&self, accepted: bool) -> f64 {
        let safety = SAFETY * (2 * NEWTON_MAX_ITERATIONS + 1) as f64
            / (2 * NEWTON_MAX_ITERATIONS + self.iterations) as f64;
        let error = self.trial_error.max(1e-10);
        let mut factor = safety * error.powf(-0.25);
        if accepted && self.previous_step > 0.0 {
            let predicted = self.trial_step / self.previous_step
                * (self.previous_error / (error * error)).powf(0.25)
                * SAFETY;
            factor = factor.min(predicted);
        }
        factor.clamp(MIN_FACTOR, MAX_FACTOR)
    }
}

/// `out_i = Σ_j matrix[i][j] in_j` on the three blocks of `n`.
fn transform(matrix: &[[f64; 3]; 3], input: &[f64], out: &mut [f64], n: usize) {
    let (a, rest) = input.split_at(n);
    let (b, c) = rest.split_at(n);
    for (i, block) in out.chunks_exact_mut(n).enumerate() {
        let row = matrix[i];
        for (k, value) in block.iter_mut().enumerate() {
            *value = row[0] * a[k] + row[1] * b[k] + row[2] * c[k];
        }
    }
}

impl Stepper for Radau {
    fn kind(&self) -> SolverKind {
        SolverKind::Radau
    }

    fn error_exponent(&self) -> f64 {
        0.25
    }

    fn begin<S: OdeSystem>(&mut self, system: &mut S, start: Start<'_>) -> Result<()> {
        let (time, state, fresh, stats) = (start.time, start.state, start.fresh, start.stats);
        system.rhs(time, state, &mut self.rate_start);
        stats.rhs_calls += 1;
        if fresh {
            // (Re)start: no extrapolation, a fresh Jacobian, no controller memory.
            self.accepted_step = 0.0;
            self.previous_step = 0.0;
            self.convergence = 1.0;
            self.first = true;
            self.refresh_jacobian(system, time, state, stats);
        } else if self.refresh_due {
            self.refresh_jacobian(system, time, state, stats);
        }
        self.refresh_due = false;
        self.rejected = false;
        self.convergence = self.convergence.max(f64::EPSILON).powf(0.8);
        Ok(())
    }

    fn attempt<S: OdeSystem>(&mut self, system: &mut S, trial: Trial<'_>) -> Result<f64> {
        let (time, state, step) = (trial.time, trial.state, trial.step);
        let (new_state, tolerances, stats) = (trial.new_state, trial.tolerances, trial.stats);
        let n = self.dimension;
        for (i, (weight, y)) in self.weight.iter_mut().zip(state).enumerate() {
            *weight = 1.0 / tolerances.scale(i, y.abs());
        }
        self.trial_step = step;
        let converged = loop {
            if self.factored_step != step {
                self.factor(time, step, stats)?;
            }
            self.starting_stages(state, step);
            let converged = self.newton(system, (time, state, step), stats);
            if converged || self.jacobian_current {
                break converged;
            }
            self.refresh_jacobian(system, time, state, stats);
        };
        self.converged = converged;
        for ((out, y), z) in new_state.iter_mut().zip(state).zip(&self.stages[2 * n..]) {
            *out = y + z;
        }
        if !converged {
            self.trial_error = f64::INFINITY;
            self.rejected = true;
            return Ok(f64::INFINITY);
        }
        for (i, ((weight, y), new)) in self
            .weight
            .iter_mut()
            .zip(state)
            .zip(new_state.iter())
            .enumerate()
        {
            *weight = 1.0 / tolerances.scale(i, y.abs().max(new.abs()));
        }
        let refine = self.first || self.rejected;
        let error = self.error_estimate(system, (time, state, step), refine, stats);
        // Dense output: Q = Zᵀ P.
        self.dense_start.copy_from_slice(state);
        for j in 0..3 {
            for k in 0..n {
                let mut sum = 0.0;
                for (i, row) in DENSE.iter().enumerate() {
                    sum += self.stages[i * n + k] * row[j];
                }
                self.dense_coefficients[j * n + k] = sum;
            }
        }
        self.trial_error = error;
        if error > 1.0 {
            self.rejected = true;
        }
        Ok(error)
    }

    fn dense(&self, fraction: f64, out: &mut [f64]) {
        let n = self.dimension;
        let powers = [
            fraction,
            fraction * fraction,
            fraction * fraction * fraction,
        ];
        for (k, value) in out[..n].iter_mut().enumerate() {
            let mut sum = self.dense_start[k];
            for (j, power) in powers.iter().enumerate() {
                sum += self.dense_coefficients[j * n + k] * power;
            }
            *value = sum;
        }
    }

    fn accept(&mut self) {
        self.accepted_start.copy_from_slice(&self.dense_start);
        self.accepted_coefficients
            .copy_from_slice(&self.dense_coefficients);
        self.accepted_step = self.trial_step;
        let factor = self.step_factor(true);
        let keep_jacobian = self.theta <= JACOBIAN_RATE;
        self.refresh_due = !keep_jacobian;
        self.jacobian_current = false;
        // After a rejection the step does not grow (Hairer's `HNEW = MIN(|HNEW|, |H|)`).
        let factor = if self.rejected {
            factor.min(1.0)
        } else {
            factor
        };
        self.next_step = if keep_jacobian && (KEEP_LOW..=KEEP_HIGH).contains(&factor) {
            self.trial_step
        } else {
            self.trial_step * factor
        };
        self.previous_step = self.trial_step;
        self.previous_error = self.trial_error.max(1e-2);
        self.first = false;
    }

    fn error_ratios(&self, out: &mut [f64]) -> bool {
        for ((out, error), weight) in out.iter_mut().zip(&self.error).zip(&self.weight) {
            *out = error * weight;
        }
        true
    }

    fn propose_step(&self, step: f64, accepted: bool) -> Option<f64> {
        Some(if accepted {
            self.next_step
        } else if !self.converged {
            0.5 * step
        } else if self.first {
            0.1 * step
        } else {
            step * self.step_factor(false)
        })
    }
}
