//! The iteration matrix `I − cJ` of the implicit methods, factorised once and solved many
//! times.
//!
//! For a mechanical state `y = (q, q̇)` (see [`OdeSystem::second_order`]) the Jacobian is
//! `J = [[0, I], [A, B]]`, and `(I − cJ) x = r` splits into
//! `(I − cB − c²A) x₂ = r₂ + cA r₁`, `x₁ = r₁ + c x₂`: one `n × n` LU (the Schur complement
//! of the identity block) instead of a `2n × 2n` one, 8× fewer operations, and a solve of
//! about half the cost. Other systems factor the full matrix. Plain slices, preallocated;
//! the LU is the workspace's one ([`rub_model::lu`], with its size-specialised copies).
//!
//! Also the linearisation the implicit methods share: `J` (analytic or differenced) and
//! `∂f/∂t` ([`linearise`], [`jacobian`]).
//!
//! [`OdeSystem::second_order`]: crate::ode::OdeSystem::second_order

use rub_model::lu;

use crate::error::{DynamicsError, Result};
use crate::ode::{OdeSystem, SolverKind, StepStats};

/// LU factors of `I − cJ` (full or on the second-order Schur complement).
pub(crate) struct IterationMatrix {
    dimension: usize,
    /// `n` when the state is `(q, q̇)` of `n` coordinates each.
    half: Option<usize>,
    coefficient: f64,
    /// `A = ∂q̈/∂q` (`n × n`), kept for the solve's `cA r₁`.
    lower_left: Vec<f64>,
    matrix: Vec<f64>,
    pivots: Vec<usize>,
}

impl IterationMatrix {
    /// For a system of `dimension` states; `half` from [`OdeSystem::second_order`], used
    /// only if `2·half == dimension`.
    ///
    /// [`OdeSystem::second_order`]: crate::ode::OdeSystem::second_order
    pub(crate) fn new(dimension: usize, half: Option<usize>) -> Self {
        let half = half.filter(|&n| 2 * n == dimension && n > 0);
        let size = half.unwrap_or(dimension);
        Self {
            dimension,
            half,
            coefficient: 0.0,
            lower_left: vec![0.0; if half.is_some() { size * size } else { 0 }],
            matrix: vec![0.0; size * size],
            pivots: vec![0; size],
        }
    }

    /// [`IterationMatrix::factor`] for an attempt of `solver` at `(time, step)`: counts the
    /// factorisation and turns a singular matrix into the error that names them.
    pub(crate) fn factor_for_step(
        &mut self,
        jacobian: &[f64],
        coefficient: f64,
        (solver, time, step): (SolverKind, f64, f64),
        stats: &mut StepStats,
    ) -> Result<()> {
        stats.factorisations += 1;
        if self.factor(jacobian, coefficient) {
            Ok(())
        } else {
            Err(DynamicsError::SingularIterationMatrix {
                solver: solver.name(),
                time,
                step,
            })
        }
    }

    /// Factorises `I − cJ` for the row-major `jacobian`; `false` if singular.
    pub(crate) fn factor(&mut self, jacobian: &[f64], coefficient: f64) -> bool {
        let dimension = self.dimension;
        self.coefficient = coefficient;
        match self.half {
            Some(n) => {
                // S = I − cB − c²A from the lower block row [A, B] of J.
                let square = coefficient * coefficient;
                for row in 0..n {
                    let jacobian_row = &jacobian[(n + row) * dimension..(n + row + 1) * dimension];
                    let (a, b) = jacobian_row.split_at(n);
                    let lower_left = &mut self.lower_left[row * n..(row + 1) * n];
                    lower_left.copy_from_slice(a);
                    let matrix = &mut self.matrix[row * n..(row + 1) * n];
                    for col in 0..n {
                        matrix[col] = -coefficient * b[col] - square * a[col];
                    }
                    matrix[row] += 1.0;
                }
                lu::factor(&mut self.matrix, n, &mut self.pivots).is_ok()
            }
            None => {
                for (entry, jac) in self.matrix.iter_mut().zip(jacobian) {
                    *entry = -coefficient * jac;
                }
                for i in 0..dimension {
                    self.matrix[i * dimension + i] += 1.0;
                }
                lu::factor(&mut self.matrix, dimension, &mut self.pivots).is_ok()
            }
        }
    }

    /// Overwrites `rhs` with `(I − cJ)⁻¹ rhs`.
    pub(crate) fn solve(&self, rhs: &mut [f64]) {
        match self.half {
            // Small sizes with the size a constant, as in `lu::solve`.
            Some(1) => self.solve_second_order(1, rhs),
            Some(2) => self.solve_second_order(2, rhs),
            Some(3) => self.solve_second_order(3, rhs),
            Some(4) => self.solve_second_order(4, rhs),
            Some(5) => self.solve_second_order(5, rhs),
            Some(6) => self.solve_second_order(6, rhs),
            Some(7) => self.solve_second_order(7, rhs),
            Some(8) => self.solve_second_order(8, rhs),
            Some(n) => self.solve_second_order(n, rhs),
            None => lu::solve(&self.matrix, self.dimension, &self.pivots, rhs),
        }
    }

    #[inline(always)]
    fn solve_second_order(&self, n: usize, rhs: &mut [f64]) {
        let coefficient = self.coefficient;
        let lower_left = &self.lower_left[..n * n];
        let (first, second) = rhs[..2 * n].split_at_mut(n);
        // x₂ from S x₂ = r₂ + cA r₁.
        for row in 0..n {
            let mut sum = 0.0;
            for col in 0..n {
                sum += lower_left[row * n + col] * first[col];
            }
            second[row] += coefficient * sum;
        }
        lu::solve(&self.matrix, n, &self.pivots, second);
        // x₁ = r₁ + c x₂.
        for row in 0..n {
            first[row] += coefficient * second[row];
        }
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

/// The linearisation RODAS4 needs at `(t, y)` with `f(t, y)` given in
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

#[cfg(test)]
mod tests {
    use super::IterationMatrix;

    /// `J = [[0, I], [A, B]]` with a fixed pseudo-random `A`, `B` (`n` coordinates).
    fn mechanical_jacobian(n: usize) -> Vec<f64> {
        let dimension = 2 * n;
        let mut jacobian = vec![0.0; dimension * dimension];
        let mut seed = 12345_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
        };
        for row in 0..n {
            jacobian[row * dimension + n + row] = 1.0;
            for col in 0..dimension {
                jacobian[(n + row) * dimension + col] = next();
            }
        }
        jacobian
    }

    /// The Schur-complement solve and the full LU solve agree to rounding, and both
    /// invert `I − cJ` (residual below 1e-12 relative), for sizes on both sides of the
    /// unrolled ones.
    #[test]
    fn second_order_solve_matches_the_full_solve() {
        for n in [1, 2, 4, 8, 11] {
            let dimension = 2 * n;
            let jacobian = mechanical_jacobian(n);
            let coefficient = 0.037;
            let mut reduced = IterationMatrix::new(dimension, Some(n));
            let mut full = IterationMatrix::new(dimension, None);
            assert!(reduced.factor(&jacobian, coefficient));
            assert!(full.factor(&jacobian, coefficient));
            let rhs: Vec<f64> = (0..dimension).map(|i| (i as f64 * 0.7).sin()).collect();
            let mut x_reduced = rhs.clone();
            let mut x_full = rhs.clone();
            reduced.solve(&mut x_reduced);
            full.solve(&mut x_full);
            let scale = x_full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (a, b) in x_reduced.iter().zip(&x_full) {
                assert!((a - b).abs() <= 1e-12 * scale, "n {n}: {a} vs {b}");
            }
            for row in 0..dimension {
                let mut product = x_reduced[row];
                for col in 0..dimension {
                    product -= coefficient * jacobian[row * dimension + col] * x_reduced[col];
                }
                assert!(
                    (product - rhs[row]).abs() <= 1e-12 * scale,
                    "n {n}, row {row}"
                );
            }
        }
    }

    #[test]
    fn a_state_that_is_not_q_and_q_dot_uses_the_full_matrix() {
        // Odd dimension (a bristle state added): `half` is ignored.
        let matrix = IterationMatrix::new(5, Some(2));
        assert!(matrix.half.is_none());
    }
}
