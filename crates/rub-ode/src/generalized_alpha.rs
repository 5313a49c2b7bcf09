//! The generalised-α method (Chung & Hulbert, *J. Appl. Mech.* 60, 1993) for mechanical
//! systems `q̈ = a(t, q, q̇)` on a `(q, q̇)` state ([`OdeSystem::second_order`]), with
//! adaptive steps, exact Newton and the rank-two terms of the Jacobian (the contacts) by
//! the Woodbury identity.
//!
//! One step from `(q_n, v_n)` with the algorithmic acceleration `a_n` finds `a_{n+1}` with
//!
//! ```text
//! q_{n+1} = q_n + h v_n + h² ((½ − β) a_n + β a_{n+1})
//! v_{n+1} = v_n + h ((1 − γ) a_n + γ a_{n+1})
//! (1 − α_m) a_{n+1} + α_m a_n = a(t_n + (1 − α_f) h, (1 − α_f) q_{n+1} + α_f q_n,
//!                                                   (1 − α_f) v_{n+1} + α_f v_n)
//! ```
//!
//! and `α_m = (2ρ∞ − 1)/(ρ∞ + 1)`, `α_f = ρ∞/(ρ∞ + 1)`, `γ = ½ − α_m + α_f`,
//! `β = ¼ (1 − α_m + α_f)²`: second order in `q` and `v`, unconditionally stable on linear
//! problems, the spectral radius of the amplification matrix falling from 1 at `ωh → 0`
//! to ρ∞ at `ωh → ∞`, the least low-frequency damping for that ρ∞ (docs/dynamics.md).
//!
//! **Newton.** The residual's Jacobian in `a_{n+1}`, divided by `1 − α_f`, is
//! `S = m₀ I − c_q ∂a/∂q − c_v ∂a/∂q̇` with `m₀ = (1 − α_m)/(1 − α_f)`, `c_q = βh²`,
//! `c_v = γh`; a system with a mass band ([`OdeSystem::mass_band`]) gets
//! `M S = m₀ M − c_q ∂F/∂q − c_v ∂F/∂q̇` in the band. That matrix is factored once per
//! step size, at the state where the step size changed, with the rank-two terms
//! ([`OdeSystem::rank_two_terms`], the contacts) of that state in it. Every Newton iteration
//! evaluates the terms' `2 × 2` blocks at the current iterate and corrects the factored
//! matrix `S₀` exactly: `S = S₀ + U C V` with `U = [P_k]`, `V = [R_k]`,
//! `C = −diag(c_q ΔD_q,k + c_v ΔD_v,k)` (the blocks' change since the factorisation), and
//! `S⁻¹ b = y − Z (I + C V Z)⁻¹ C V y`, `y = S₀⁻¹ b`, `Z = S₀⁻¹ U` (`2m` solves per
//! factorisation, `m` terms; `I + C V Z` is `2m × 2m`). So Newton runs on the exact
//! Jacobian (exact but for a time-dependent spin's gyroscopic term, taken at the
//! factorisation) and converges quadratically, however far the contact has rotated since
//! the factorisation.
//!
//! **Error and steps.** The local error of `q_{n+1}` is `(β + (α_m − α_f)/2 − ⅙) h³ q⃛ +
//! O(h⁴)` (the Zienkiewicz–Xie estimate extended to the shifted algorithmic acceleration
//! `a_n ≈ q̈(t_n + (α_m − α_f) h)`), estimated by `h² (a_{n+1} − a_n)` times that constant;
//! that of `v_{n+1}` is `(((1 − γ) δ² + γ (1 + δ)²)/2 − ⅙) h³ q⁗`, `δ = α_m − α_f` (the
//! `h²` term vanishes since `γ + δ = ½`; `1/12` for the trapezoidal rule), with `q⁗` from
//! the divided difference of the last two accelerations' jumps. The norm is the
//! driver's, over `q` and `v`, each in its own units. The step follows
//! `h·0.9·err^{−1/3}` but is kept while that would grow it by less than
//! [`KEEP_GROWTH`], so the factorisation is reused over runs of equal steps.
//!
//! Dense output is the cubic Hermite interpolant of `(q, v)` at both ends for `q` and its
//! derivative for `v` (third and second order). An event that changes the state restarts
//! `a` from the right-hand side. Plain slices, all preallocated.

use rub_model::lu;

use crate::error::{OdeError, Result};
use crate::iteration::{dense_jacobian, Banded, StartRate};
use crate::{MassBand, OdeSystem, RankTwo, SolverKind, Start, StepStats, Stepper, Trial};

/// Newton iterations before the attempt counts as not converged (the step is halved).
const NEWTON_MAX_ITERATIONS: usize = 8;
/// An accepted step whose controller would grow it by less than this factor is kept, so
/// the factorisation is reused (a refactorisation costs about as much as 5–10 Newton
/// iterations on the flexible rotor/casing).
const KEEP_GROWTH: f64 = 1.5;
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 5.0;

/// The factored matrix `S₀`: banded in the mass form, or dense `n × n` in accelerations.
enum Base {
    Banded(Box<Banded>),
    Dense {
        /// `∂f/∂y`, `2n × 2n` row-major.
        jacobian: Vec<f64>,
        /// LU of `m₀ I − c_q A − c_v B`.
        matrix: Vec<f64>,
        pivots: Vec<usize>,
        /// Scratch for a differenced Jacobian.
        scratch: (Vec<f64>, Vec<f64>, Vec<f64>),
    },
}

impl Base {
    /// Loads the Jacobian at `(t, y)` and factors `S₀` for `(m₀, c_q, c_v)`; `false` if
    /// singular.
    fn factor<S: OdeSystem>(
        &mut self,
        system: &mut S,
        (time, state): (f64, &[f64]),
        (leading, c_q, c_v): (f64, f64, f64),
        stats: &mut StepStats,
    ) -> bool {
        stats.factorisations += 1;
        match self {
            Base::Banded(banded) => {
                banded.load(system, (time, state), stats);
                banded.factor((leading, c_v, c_q))
            }
            Base::Dense {
                jacobian: matrix_j,
                matrix,
                pivots,
                scratch,
            } => {
                let dimension = state.len();
                let n = pivots.len();
                let (rate, scratch_state, scratch_rate) = scratch;
                dense_jacobian(
                    system,
                    (time, state),
                    StartRate::Evaluate(rate),
                    matrix_j,
                    (scratch_state, scratch_rate),
                    stats,
                );
                for row in 0..n {
                    let jacobian_row = &matrix_j[(n + row) * dimension..(n + row + 1) * dimension];
                    let (a, b) = jacobian_row.split_at(n);
                    let out = &mut matrix[row * n..(row + 1) * n];
                    for col in 0..n {
                        out[col] = -c_q * a[col] - c_v * b[col];
                    }
                    out[row] += leading;
                }
                lu::factor(matrix, n, pivots).is_ok()
            }
        }
    }

    /// `values ← S₀⁻¹ values` (natural order).
    fn solve(&mut self, values: &mut [f64]) {
        match self {
            Base::Banded(banded) => {
                for (new, &old) in banded.order.iter().enumerate() {
                    banded.first[new] = values[old];
                }
                banded.factors.solve(&mut banded.first);
                for (new, &old) in banded.order.iter().enumerate() {
                    values[old] = banded.first[new];
                }
            }
            Base::Dense { matrix, pivots, .. } => lu::solve(matrix, pivots.len(), pivots, values),
        }
    }

    /// `values ← scale · (M values)` in the banded form (the Newton right-hand side in
    /// forces), `scale · values` in the dense one.
    fn scale_into_base(&mut self, scale: f64, values: &mut [f64]) {
        match self {
            Base::Banded(banded) => {
                for (new, &old) in banded.order.iter().enumerate() {
                    banded.first[new] = values[old];
                }
                banded.mass.multiply(&banded.first, &mut banded.second);
                for (new, &old) in banded.order.iter().enumerate() {
                    values[old] = scale * banded.second[new];
                }
            }
            Base::Dense { .. } => values.iter_mut().for_each(|v| *v *= scale),
        }
    }
}

/// One rank-two term's maps.
struct Term {
    rows: Vec<(usize, f64, f64)>,
    inputs: Vec<(usize, f64, f64)>,
}

/// The generalised-α stepper.
pub(crate) struct GeneralizedAlpha {
    n: usize,
    alpha_m: f64,
    alpha_f: f64,
    beta: f64,
    gamma: f64,
    /// `|β + (α_m − α_f)/2 − ⅙|` of the displacement error estimate.
    error_constant: f64,
    /// `|((1 − γ) δ² + γ (1 + δ)²)/2 − ⅙|`, `δ = α_m − α_f`, of the velocity error
    /// estimate.
    velocity_error_constant: f64,
    newton_tolerance: f64,
    base: Base,
    terms: Vec<Term>,
    /// The terms' blocks in `S₀`, and at the current iterate.
    base_blocks: Vec<RankTwo>,
    blocks: Vec<RankTwo>,
    /// `Z = S₀⁻¹ U`, column `2k + axis` at `(2k + axis)·n` (natural order).
    columns: Vec<f64>,
    /// `V Z`, `2m × 2m` row-major.
    projected: Vec<f64>,
    /// `I + C V Z` and its pivots; `C` (`2m × 2m` block diagonal, kept as `m` blocks).
    small: Vec<f64>,
    small_pivots: Vec<usize>,
    corrections: Vec<[[f64; 2]; 2]>,
    /// `C V y`, then the solution `u`.
    small_rhs: Vec<f64>,
    /// The step size `S₀` is factored for (NaN: none).
    factored_step: f64,
    /// `a_n` (accepted) and `a_{n+1}` (last attempt).
    acceleration: Vec<f64>,
    trial_acceleration: Vec<f64>,
    /// The last attempt's ends `(q, v)` and step, for dense output.
    start: Vec<f64>,
    end: Vec<f64>,
    step: f64,
    /// The α_f-point state and its rate.
    stage: Vec<f64>,
    rate: Vec<f64>,
    /// Newton right-hand side / increment.
    increment: Vec<f64>,
    weight: Vec<f64>,
    /// `a_n − a_{n−1}` of the last accepted step and that step (NaN: none since the
    /// start or the last event that changed the state).
    previous_jump: Vec<f64>,
    previous_step: f64,
    /// `e_i/sc_i` of the last attempt's estimate, `q` then `v`.
    ratios: Vec<f64>,
    converged: bool,
    trial_error: f64,
}

impl GeneralizedAlpha {
    /// For `system` (a `(q, q̇)` system, else an error) with spectral radius ρ∞ in
    /// `[0, 1]` (validated by [`crate::IntegratorOptions::validate`]).
    pub(crate) fn new<S: OdeSystem>(
        system: &S,
        spectral_radius: f64,
        relative_tolerance: f64,
    ) -> Result<Self> {
        let dimension = system.dimension();
        let n = match system.second_order() {
            Some(n) if 2 * n == dimension && n > 0 => n,
            _ => {
                return Err(OdeError::OutOfRange {
                    name: "method".into(),
                    value: f64::NAN,
                    requirement: "generalized-alpha needs a state of displacements and \
                                  velocities only (a second-order system with no other \
                                  states): use another method"
                        .into(),
                })
            }
        };
        let rho = spectral_radius;
        let alpha_m = (2.0 * rho - 1.0) / (rho + 1.0);
        let alpha_f = rho / (rho + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        let base = match system.mass_band() {
            Some(MassBand { order, mass }) if order.len() == n && mass.n() == n => {
                Base::Banded(Box::new(Banded::new(order, mass)))
            }
            _ => Base::Dense {
                jacobian: vec![0.0; dimension * dimension],
                matrix: vec![0.0; n * n],
                pivots: vec![0; n],
                scratch: (
                    vec![0.0; dimension],
                    vec![0.0; dimension],
                    vec![0.0; dimension],
                ),
            },
        };
        let terms: Vec<Term> = (0..system.rank_two_terms())
            .map(|k| {
                let (rows, inputs) = system.rank_two_maps(k);
                Term {
                    rows: rows.to_vec(),
                    inputs: inputs.to_vec(),
                }
            })
            .collect();
        let m = terms.len();
        let zeros = |len: usize| vec![0.0; len];
        Ok(Self {
            n,
            alpha_m,
            alpha_f,
            beta,
            gamma,
            error_constant: (beta + 0.5 * (alpha_m - alpha_f) - 1.0 / 6.0).abs(),
            velocity_error_constant: {
                let delta = alpha_m - alpha_f;
                (0.5 * ((1.0 - gamma) * delta * delta + gamma * (1.0 + delta).powi(2)) - 1.0 / 6.0)
                    .abs()
            },
            // BDF's (scipy's) Newton tolerance on the error norm's scale.
            newton_tolerance: (10.0 * f64::EPSILON / relative_tolerance)
                .max(0.03_f64.min(relative_tolerance.sqrt())),
            base,
            base_blocks: vec![RankTwo::default(); m],
            blocks: vec![RankTwo::default(); m],
            columns: zeros(2 * m * n),
            projected: zeros(4 * m * m),
            small: zeros(4 * m * m),
            small_pivots: vec![0; 2 * m],
            corrections: vec![[[0.0; 2]; 2]; m],
            small_rhs: zeros(2 * m),
            terms,
            factored_step: f64::NAN,
            acceleration: zeros(n),
            trial_acceleration: zeros(n),
            start: zeros(dimension),
            end: zeros(dimension),
            step: 0.0,
            stage: zeros(dimension),
            rate: zeros(dimension),
            increment: zeros(n),
            weight: zeros(n),
            previous_jump: zeros(n),
            previous_step: f64::NAN,
            ratios: zeros(dimension),
            converged: true,
            trial_error: 0.0,
        })
    }

    /// `(m₀, c_q, c_v)` of step `h`.
    fn coefficients(&self, step: f64) -> (f64, f64, f64) {
        (
            (1.0 - self.alpha_m) / (1.0 - self.alpha_f),
            self.beta * step * step,
            self.gamma * step,
        )
    }

    /// Factors `S₀` at `(t, y)` for step `h`, with the terms' blocks there, and forms
    /// `Z = S₀⁻¹ U` and `V Z`.
    fn factor<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        step: f64,
        stats: &mut StepStats,
    ) -> Result<()> {
        let coefficients = self.coefficients(step);
        if !self.base.factor(system, (time, state), coefficients, stats) {
            return Err(OdeError::SingularIterationMatrix {
                solver: SolverKind::GeneralizedAlpha.name(),
                time,
                step,
            });
        }
        self.factored_step = step;
        let (n, m) = (self.n, self.terms.len());
        if m == 0 {
            return Ok(());
        }
        system.rank_two_jacobians(time, state, &mut self.base_blocks);
        for (k, term) in self.terms.iter().enumerate() {
            for axis in 0..2 {
                let column = &mut self.columns[(2 * k + axis) * n..(2 * k + axis + 1) * n];
                column.fill(0.0);
                for &(row, px, py) in &term.inputs {
                    column[row] = if axis == 0 { px } else { py };
                }
                self.base.solve(column);
            }
        }
        for (k, term) in self.terms.iter().enumerate() {
            for axis in 0..2 {
                let out = &mut self.projected[(2 * k + axis) * 2 * m..(2 * k + axis + 1) * 2 * m];
                for (j, value) in out.iter_mut().enumerate() {
                    let column = &self.columns[j * n..(j + 1) * n];
                    *value = term
                        .rows
                        .iter()
                        .map(|&(col, rx, ry)| (if axis == 0 { rx } else { ry }) * column[col])
                        .sum();
                }
            }
        }
        Ok(())
    }

    /// The Newton increment: `increment ← S⁻¹ increment` with `S` the exact matrix at the
    /// iterate whose blocks are in `self.blocks`.
    fn solve_exact(&mut self, time: f64, step: f64) -> Result<()> {
        self.base.solve(&mut self.increment);
        let (n, m) = (self.n, self.terms.len());
        if m == 0 {
            return Ok(());
        }
        let (_, c_q, c_v) = self.coefficients(step);
        let mut any = false;
        for k in 0..m {
            let (now, then) = (&self.blocks[k], &self.base_blocks[k]);
            for a in 0..2 {
                for b in 0..2 {
                    let change = c_q * (now.displacement[a][b] - then.displacement[a][b])
                        + c_v * (now.velocity[a][b] - then.velocity[a][b]);
                    self.corrections[k][a][b] = -change;
                    any |= change != 0.0;
                }
            }
        }
        if !any {
            return Ok(());
        }
        let size = 2 * m;
        // w = V y, then C w; I + C V Z.
        for (k, term) in self.terms.iter().enumerate() {
            let mut projected = [0.0; 2];
            for &(col, rx, ry) in &term.rows {
                projected[0] += rx * self.increment[col];
                projected[1] += ry * self.increment[col];
            }
            let block = &self.corrections[k];
            for a in 0..2 {
                self.small_rhs[2 * k + a] = block[a][0] * projected[0] + block[a][1] * projected[1];
                let row = 2 * k + a;
                for j in 0..size {
                    self.small[row * size + j] = block[a][0] * self.projected[2 * k * size + j]
                        + block[a][1] * self.projected[(2 * k + 1) * size + j];
                }
                self.small[row * size + row] += 1.0;
            }
        }
        if lu::factor(&mut self.small, size, &mut self.small_pivots).is_err() {
            return Err(OdeError::SingularIterationMatrix {
                solver: SolverKind::GeneralizedAlpha.name(),
                time,
                step,
            });
        }
        lu::solve(&self.small, size, &self.small_pivots, &mut self.small_rhs);
        for (j, &u) in self.small_rhs.iter().enumerate() {
            let column = &self.columns[j * n..(j + 1) * n];
            for (value, z) in self.increment.iter_mut().zip(column) {
                *value -= z * u;
            }
        }
        Ok(())
    }

    /// `(q_{n+1}, v_{n+1})` of `a_{n+1}` into `out`.
    fn newmark(&self, state: &[f64], step: f64, out: &mut [f64]) {
        let n = self.n;
        let (q, v) = state.split_at(n);
        let (q_new, v_new) = out.split_at_mut(n);
        let h2 = step * step;
        for i in 0..n {
            let (old, new) = (self.acceleration[i], self.trial_acceleration[i]);
            q_new[i] = q[i] + step * v[i] + h2 * ((0.5 - self.beta) * old + self.beta * new);
            v_new[i] = v[i] + step * ((1.0 - self.gamma) * old + self.gamma * new);
        }
    }
}

impl Stepper for GeneralizedAlpha {
    fn kind(&self) -> SolverKind {
        SolverKind::GeneralizedAlpha
    }

    fn error_exponent(&self) -> f64 {
        1.0 / 3.0
    }

    fn begin<S: OdeSystem>(&mut self, system: &mut S, start: Start<'_>) -> Result<()> {
        let (time, state, fresh, stats) = (start.time, start.state, start.fresh, start.stats);
        if fresh {
            // a₀ = q̈(t₀): the algorithmic acceleration restarts from the equations.
            system.rhs(time, state, &mut self.rate);
            stats.rhs_calls += 1;
            self.acceleration.copy_from_slice(&self.rate[self.n..]);
            self.factored_step = f64::NAN;
            self.previous_step = f64::NAN;
        }
        Ok(())
    }

    fn attempt<S: OdeSystem>(&mut self, system: &mut S, trial: Trial<'_>) -> Result<f64> {
        let (time, state, step) = (trial.time, trial.state, trial.step);
        let (new_state, tolerances, stats) = (trial.new_state, trial.tolerances, trial.stats);
        let n = self.n;
        if step != self.factored_step {
            self.factor(system, time, state, step, stats)?;
        }
        self.start.copy_from_slice(state);
        self.step = step;
        let stage_time = time + (1.0 - self.alpha_f) * step;
        let (one_m, one_f) = (1.0 - self.alpha_m, 1.0 - self.alpha_f);
        // Predictor a_{n+1} = a_n.
        self.trial_acceleration.copy_from_slice(&self.acceleration);
        let displacement_scale = self.beta * step * step;
        let velocity_scale = self.gamma * step;
        let mut previous: Option<f64> = None;
        self.converged = false;
        for _ in 0..NEWTON_MAX_ITERATIONS {
            stats.newton_iterations += 1;
            self.newmark(state, step, new_state);
            for (stage, (new, old)) in self.stage.iter_mut().zip(new_state.iter().zip(state)) {
                *stage = one_f * new + self.alpha_f * old;
            }
            system.rhs(stage_time, &self.stage, &mut self.rate);
            stats.rhs_calls += 1;
            if self.rate.iter().any(|v| !v.is_finite()) {
                break;
            }
            // −R/(1 − α_f), R = (1 − α_m) a_{n+1} + α_m a_n − a(stage).
            for i in 0..n {
                self.increment[i] = -(one_m * self.trial_acceleration[i]
                    + self.alpha_m * self.acceleration[i]
                    - self.rate[n + i]);
            }
            self.base.scale_into_base(1.0 / one_f, &mut self.increment);
            if !self.terms.is_empty() {
                system.rank_two_jacobians(stage_time, &self.stage, &mut self.blocks);
            }
            self.solve_exact(time, step)?;
            // The iterate's change in q (βh² δa) and in v (γh δa), each in its own units:
            // the velocity error estimate differences accelerations, so their Newton
            // error must be small on the velocity scale too.
            let mut sum = 0.0;
            for i in 0..n {
                self.trial_acceleration[i] += self.increment[i];
                let scale = tolerances.scale(i, new_state[i].abs());
                sum += (displacement_scale * self.increment[i] / scale).powi(2);
                let scale = tolerances.scale(n + i, new_state[n + i].abs());
                sum += (velocity_scale * self.increment[i] / scale).powi(2);
            }
            let norm = (sum / (2 * n) as f64).sqrt();
            if !norm.is_finite() {
                break;
            }
            let contracted = previous.is_some_and(|p| {
                let rate = norm / p;
                rate < 1.0 && rate / (1.0 - rate) * norm < self.newton_tolerance
            });
            if norm <= self.newton_tolerance * 1e-2 || contracted {
                self.converged = true;
                break;
            }
            if previous.is_some_and(|p| norm >= p) {
                break;
            }
            previous = Some(norm);
        }
        self.newmark(state, step, new_state);
        self.end.copy_from_slice(new_state);
        if !self.converged {
            self.trial_error = f64::INFINITY;
            return Ok(f64::INFINITY);
        }
        // Displacements: c_q h² Δa_n ≈ c_q h³ q⃛. Velocities: c_v h³ q⁗ with q⁗ from the
        // divided difference of the last two jumps, Δa_n/h and Δa_{n−1}/h_{n−1} (≈ q⃛
        // half a step apart each); without a previous step, Δa_{n−1} = 0 (an
        // overestimate, c_v h Δa_n).
        let factor = self.error_constant * step * step;
        let (previous, spacing) = if self.previous_step.is_finite() {
            (1.0 / self.previous_step, step + self.previous_step)
        } else {
            (0.0, 2.0 * step)
        };
        let velocity_factor = self.velocity_error_constant * step * step * step * 2.0 / spacing;
        let mut sum = 0.0;
        for i in 0..n {
            let scale = tolerances.scale(i, state[i].abs().max(new_state[i].abs()));
            self.weight[i] = scale;
            let jump = self.trial_acceleration[i] - self.acceleration[i];
            let error = factor * jump;
            self.ratios[i] = error / scale;
            sum += self.ratios[i].powi(2);
            let velocity = n + i;
            let scale = tolerances.scale(
                velocity,
                state[velocity].abs().max(new_state[velocity].abs()),
            );
            let error = velocity_factor * (jump / step - previous * self.previous_jump[i]);
            self.ratios[velocity] = error / scale;
            sum += self.ratios[velocity].powi(2);
        }
        self.trial_error = (sum / (2 * n) as f64).sqrt();
        Ok(self.trial_error)
    }

    fn dense(&self, fraction: f64, out: &mut [f64]) {
        let n = self.n;
        let t = fraction;
        let (t2, t3) = (t * t, t * t * t);
        let h = self.step;
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        let (d00, d10, d01, d11) = (
            6.0 * t2 - 6.0 * t,
            3.0 * t2 - 4.0 * t + 1.0,
            -6.0 * t2 + 6.0 * t,
            3.0 * t2 - 2.0 * t,
        );
        let (q0, v0) = self.start.split_at(n);
        let (q1, v1) = self.end.split_at(n);
        let (q_out, v_out) = out[..2 * n].split_at_mut(n);
        for i in 0..n {
            q_out[i] = h00 * q0[i] + h10 * h * v0[i] + h01 * q1[i] + h11 * h * v1[i];
            v_out[i] = (d00 * q0[i] + d01 * q1[i]) / h + d10 * v0[i] + d11 * v1[i];
        }
    }

    fn accept(&mut self) {
        for ((jump, new), old) in self
            .previous_jump
            .iter_mut()
            .zip(&self.trial_acceleration)
            .zip(&self.acceleration)
        {
            *jump = new - old;
        }
        self.previous_step = self.step;
        self.acceleration.copy_from_slice(&self.trial_acceleration);
    }

    fn error_ratios(&self, out: &mut [f64]) -> bool {
        out[..self.ratios.len()].copy_from_slice(&self.ratios);
        true
    }

    fn propose_step(&self, step: f64, accepted: bool) -> Option<f64> {
        if !self.converged {
            return Some(0.5 * step);
        }
        let error = self.trial_error.max(1e-10);
        let factor = (SAFETY * error.powf(-1.0 / 3.0)).clamp(MIN_FACTOR, MAX_FACTOR);
        Some(if accepted && (1.0..KEEP_GROWTH).contains(&factor) {
            step
        } else if accepted {
            step * factor
        } else {
            step * factor.min(1.0)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::GeneralizedAlpha;
    use crate::norm::Tolerances;
    use crate::{OdeSystem, Start, StepStats, Stepper, Trial};

    /// `q̈ = −ω² q`, exact solution `q = cos ωt`.
    struct Oscillator {
        omega: f64,
    }

    impl OdeSystem for Oscillator {
        fn dimension(&self) -> usize {
            2
        }
        fn rhs(&mut self, _time: f64, state: &[f64], derivative: &mut [f64]) {
            derivative[0] = state[1];
            derivative[1] = -self.omega * self.omega * state[0];
        }
        fn second_order(&self) -> Option<usize> {
            Some(1)
        }
    }

    fn exact(omega: f64, time: f64) -> [f64; 2] {
        [(omega * time).cos(), -omega * (omega * time).sin()]
    }

    /// The velocity estimate against the true local error of a step from the exact state,
    /// after one step that sets the previous jump: `(estimate, actual)`.
    fn velocity_errors(radius: f64, step: f64) -> (f64, f64) {
        let omega = 1.0;
        let mut system = Oscillator { omega };
        let mut stepper = GeneralizedAlpha::new(&system, radius, 1e-6).unwrap();
        let mut stats = StepStats::default();
        // atol 1, rtol 0: the ratios are the raw error estimates.
        let absolute = [1.0, 1.0];
        let tolerances = Tolerances {
            relative: 0.0,
            absolute: &absolute,
        };
        let start = 0.3;
        let mut new_state = [0.0; 2];
        let first = exact(omega, start);
        let begin = Start {
            time: start,
            state: &first,
            fresh: true,
            stats: &mut stats,
        };
        stepper.begin(&mut system, begin).unwrap();
        let trial = Trial {
            time: start,
            state: &first,
            step,
            new_state: &mut new_state,
            tolerances,
            stats: &mut stats,
        };
        stepper.attempt(&mut system, trial).unwrap();
        stepper.accept();
        let middle = start + step;
        let from = exact(omega, middle);
        let begin = Start {
            time: middle,
            state: &from,
            fresh: false,
            stats: &mut stats,
        };
        stepper.begin(&mut system, begin).unwrap();
        let trial = Trial {
            time: middle,
            state: &from,
            step,
            new_state: &mut new_state,
            tolerances,
            stats: &mut stats,
        };
        stepper.attempt(&mut system, trial).unwrap();
        let mut ratios = [0.0; 2];
        assert!(stepper.error_ratios(&mut ratios));
        let actual = new_state[1] - exact(omega, middle + step)[1];
        (ratios[1].abs(), actual.abs())
    }

    #[test]
    fn velocity_error_estimate_matches_the_local_error() {
        // ρ∞ = 1 (trapezoidal rule, local velocity error h³ q⁗/12): the estimate is the
        // leading term, so estimate/actual → 1 as O(h) (measured 1 ± 0.01 at ωh = 0.01).
        for step in [0.02, 0.01] {
            let (estimate, actual) = velocity_errors(1.0, step);
            let ratio = estimate / actual;
            assert!(
                (ratio - 1.0).abs() < 5.0 * step,
                "h = {step}: ratio {ratio}"
            );
        }
        // ρ∞ = 0.8: the leading term's constant with δ = α_m − α_f ≠ 0; the algorithmic
        // acceleration lags by δh, which the leading-order estimate takes into account,
        // so the ratio again tends to 1 (first-order in h).
        let (coarse, fine) = (velocity_errors(0.8, 0.02), velocity_errors(0.8, 0.01));
        let (coarse, fine) = (coarse.0 / coarse.1, fine.0 / fine.1);
        assert!(
            (fine - 1.0).abs() < (coarse - 1.0).abs() || (fine - 1.0).abs() < 0.05,
            "ρ∞ = 0.8: ratios {coarse}, {fine}"
        );
    }
}
