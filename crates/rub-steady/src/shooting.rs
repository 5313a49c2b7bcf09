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

use nalgebra::{DMatrix, DVector};
use rub_dynamics::OdeSystem;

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
    let h = period / steps as f64;
    let mut work = Work::new(dim, derivatives);
    let mut state = DVector::from_column_slice(start);
    for step in 0..steps {
        let time = step as f64 * h;
        work.advance(system, time, h, steps, &mut state, scales, 0)?;
    }
    Ok(Flow {
        end: state.iter().copied().collect(),
        monodromy: (derivatives != Derivatives::None).then(|| work.by_start.clone()),
        by_period: (derivatives == Derivatives::StateAndPeriod).then(|| work.by_period.clone()),
    })
}

/// Scratch of one integration and the derivatives carried along it.
struct Work {
    dim: usize,
    derivatives: Derivatives,
    /// Stage slopes `k_i`.
    slopes: Vec<DVector<f64>>,
    /// `∂k_i/∂y₀`.
    slope_by_start: Vec<DMatrix<f64>>,
    /// `∂k_i/∂T`.
    slope_by_period: Vec<DVector<f64>>,
    /// `∂y_n/∂y₀`.
    by_start: DMatrix<f64>,
    /// `∂y_n/∂T`.
    by_period: DVector<f64>,
    rates: Vec<f64>,
    jacobian: Vec<f64>,
}

impl Work {
    fn new(dim: usize, derivatives: Derivatives) -> Self {
        Self {
            dim,
            derivatives,
            slopes: vec![DVector::zeros(dim); 5],
            slope_by_start: vec![DMatrix::zeros(dim, dim); 5],
            slope_by_period: vec![DVector::zeros(dim); 5],
            by_start: DMatrix::identity(dim, dim),
            by_period: DVector::zeros(dim),
            rates: vec![0.0; dim],
            jacobian: vec![0.0; dim * dim],
        }
    }

    /// `J = ∂f/∂y` at `(t, y)`, or an error if the system has no analytic Jacobian.
    fn jacobian_at<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &DVector<f64>,
    ) -> Result<DMatrix<f64>> {
        if !system.jacobian(time, state.as_slice(), &mut self.jacobian) {
            return Err(SteadyError::OutOfRange {
                name: "shooting Jacobian".into(),
                value: f64::NAN,
                requirement: "needs the analytic Jacobian of the right-hand side".into(),
            });
        }
        Ok(DMatrix::from_row_slice(self.dim, self.dim, &self.jacobian))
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
        state: &mut DVector<f64>,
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
        state: &mut DVector<f64>,
        scales: &[f64],
    ) -> Result<()> {
        // Simplified Newton for the stages: one Jacobian and one LU at the step's start
        // serve all five (the diagonal γ is the same), full Newton only as a fallback.
        let start_jacobian = self.jacobian_at(system, time, state)?;
        let start_lu = (DMatrix::identity(self.dim, self.dim) - start_jacobian * (h * GAMMA)).lu();
        for stage in 0..5 {
            let mut base = state.clone();
            for (j, a) in A[stage].iter().enumerate().take(stage) {
                base.axpy(h * a, &self.slopes[j], 1.0);
            }
            let stage_time = time + C[stage] * h;
            let guess = if stage == 0 {
                system.rhs(stage_time, state.as_slice(), &mut self.rates);
                DVector::from_column_slice(&self.rates)
            } else {
                self.slopes[stage - 1].clone()
            };
            let slope = match simplified_stage(
                system,
                &start_lu,
                stage_time,
                h,
                &base,
                &guess,
                scales,
                &mut self.rates,
            ) {
                Some(slope) => slope,
                None => self.solve_stage(system, stage_time, h, &base, guess, scales)?,
            };
            self.slopes[stage] = slope;
            if self.derivatives != Derivatives::None {
                self.stage_derivatives(system, stage, stage_time, h, steps, &base)?;
            }
        }
        // Stiffly accurate: y_{n+1} = y_n + h Σ b_j k_j with b = the last row.
        let b = last_row();
        for (j, weight) in b.iter().enumerate() {
            state.axpy(h * weight, &self.slopes[j], 1.0);
        }
        if self.derivatives != Derivatives::None {
            for (j, weight) in b.iter().enumerate() {
                self.by_start += &self.slope_by_start[j] * (h * weight);
            }
        }
        if self.derivatives == Derivatives::StateAndPeriod {
            for (j, weight) in b.iter().enumerate() {
                let inhomogeneous = &self.slopes[j] / steps as f64 + &self.slope_by_period[j] * h;
                self.by_period.axpy(*weight, &inhomogeneous, 1.0);
            }
        }
        Ok(())
    }

    /// Newton on `k − f(t, base + hγ k) = 0` from `guess`.
    fn solve_stage<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        h: f64,
        base: &DVector<f64>,
        mut slope: DVector<f64>,
        scales: &[f64],
    ) -> Result<DVector<f64>> {
        let dim = self.dim;
        let mut previous = f64::INFINITY;
        for _ in 0..STAGE_ITERATIONS {
            let value = base + &slope * (h * GAMMA);
            system.rhs(time, value.as_slice(), &mut self.rates);
            let residual = &slope - DVector::from_column_slice(&self.rates);
            let jacobian = self.jacobian_at(system, time, &value)?;
            let matrix = DMatrix::identity(dim, dim) - jacobian * (h * GAMMA);
            let delta = matrix
                .lu()
                .solve(&residual)
                .ok_or_else(|| SteadyError::Singular {
                    what: format!("shooting stage matrix at t = {time} s"),
                    spin: f64::NAN,
                })?;
            slope -= &delta;
            let change = (0..dim)
                .map(|i| (h * GAMMA * delta[i]).abs() / (value[i].abs() + scales[i]))
                .fold(0.0_f64, f64::max);
            if !change.is_finite() {
                break;
            }
            // Converged, or stagnating at rounding (the update no longer halves).
            if change <= STAGE_TOLERANCE || (change <= 1e-10 && change > 0.5 * previous) {
                return Ok(slope);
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

    /// `∂k_i/∂y₀` (and `∂k_i/∂T`) of stage `stage`, from the converged slope.
    fn stage_derivatives<S: OdeSystem>(
        &mut self,
        system: &mut S,
        stage: usize,
        time: f64,
        h: f64,
        steps: usize,
        base: &DVector<f64>,
    ) -> Result<()> {
        let dim = self.dim;
        let value = base + &self.slopes[stage] * (h * GAMMA);
        let jacobian = self.jacobian_at(system, time, &value)?;
        let lu = (DMatrix::identity(dim, dim) - &jacobian * (h * GAMMA)).lu();
        let mut carried = self.by_start.clone();
        for (j, a) in A[stage].iter().enumerate().take(stage) {
            carried += &self.slope_by_start[j] * (h * a);
        }
        let singular = || SteadyError::Singular {
            what: format!("shooting stage matrix at t = {time} s"),
            spin: f64::NAN,
        };
        self.slope_by_start[stage] = lu.solve(&(&jacobian * carried)).ok_or_else(singular)?;
        if self.derivatives == Derivatives::StateAndPeriod {
            let n = steps as f64;
            let mut carried = self.by_period.clone() + &self.slopes[stage] * (GAMMA / n);
            for (j, a) in A[stage].iter().enumerate().take(stage) {
                carried += (&self.slopes[j] / n + &self.slope_by_period[j] * h) * *a;
            }
            self.slope_by_period[stage] = lu.solve(&(&jacobian * carried)).ok_or_else(singular)?;
        }
        Ok(())
    }
}

/// Simplified Newton iterations of the stage equation `k − f(t, base + hγ k) = 0` with
/// the step's LU of `I − hγ J(y_n)`; `None` when they do not converge within
/// [`SIMPLIFIED_ITERATIONS`] (the caller then runs full Newton).
#[allow(clippy::too_many_arguments)]
fn simplified_stage<S: OdeSystem>(
    system: &mut S,
    lu: &nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    time: f64,
    h: f64,
    base: &DVector<f64>,
    guess: &DVector<f64>,
    scales: &[f64],
    rates: &mut [f64],
) -> Option<DVector<f64>> {
    let mut slope = guess.clone();
    for _ in 0..SIMPLIFIED_ITERATIONS {
        let value = base + &slope * (h * GAMMA);
        system.rhs(time, value.as_slice(), rates);
        let residual = &slope - DVector::from_column_slice(rates);
        let delta = lu.solve(&residual)?;
        slope -= &delta;
        let change = (0..slope.len())
            .map(|i| (h * GAMMA * delta[i]).abs() / (value[i].abs() + scales[i]))
            .fold(0.0_f64, f64::max);
        if !change.is_finite() {
            return None;
        }
        if change <= STAGE_TOLERANCE {
            return Some(slope);
        }
    }
    None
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
