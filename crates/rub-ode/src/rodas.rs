//! RODAS4: the L-stable, stiffly accurate linearly implicit Rosenbrock method of order 4
//! with an embedded order-3 solution and a continuous extension of order 3 (Hairer &
//! Wanner, *Solving ODEs II*, §VI.4; coefficients of `RODCOE` method 1 in their
//! `rodas.f`, the same in OrdinaryDiffEq's `Rodas4`). Six stages, five RHS evaluations and
//! six solves with one LU of `E = I/(hγ) − J`, `γ = 1/4`, per attempt; one Jacobian
//! (analytic when the system provides one, forward differences otherwise) and one `∂f/∂t`
//! by a forward difference per step, both reused when a step is rejected. The last stage
//! is the error estimate (`y₁ = ŷ₁ + k₆`). Plain slices, all preallocated; the LU is the
//! workspace's one ([`rub_model::lu`]), on the `n × n` Schur complement for mechanical states
//! ([`crate::iteration`]).

use crate::error::Result;
use crate::iteration::IterationMatrix;
use crate::{error_norm, OdeSystem, SolverKind, Start, Stepper, Trial};

const GAMMA: f64 = 0.25;
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.036_200_000_000_000_23;
const A21: f64 = 1.544;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 3.314_825_187_068_521;
const A42: f64 = 2.896_124_015_972_201;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 1.221_224_509_226_641;
const A52: f64 = 6.019_134_481_288_629;
const A53: f64 = 12.537_083_329_320_87;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430_093_356_833_875;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -9.594_562_251_023_355;
const C43: f64 = -20.470_286_148_096_16;
const C51: f64 = 7.496_443_313_967_647;
const C52: f64 = -10.246_804_314_643_52;
const C53: f64 = -33.999_903_528_199_05;
const C54: f64 = 11.708_908_932_061_6;
const C61: f64 = 8.083_246_795_921_522;
const C62: f64 = -7.981_132_988_064_893;
const C63: f64 = -31.521_594_328_743_71;
const C64: f64 = 16.319_305_431_231_36;
const C65: f64 = -6.058_818_238_834_054;
// Dense output (rodas.f `D21 … D35`).
const H21: f64 = 10.126_235_083_445_86;
const H22: f64 = -7.487_995_877_610_167;
const H23: f64 = -34.800_918_615_557_47;
const H24: f64 = -7.992_771_707_568_823;
const H25: f64 = 1.025_137_723_295_662;
const H31: f64 = -0.676_280_339_280_125_3;
const H32: f64 = 6.087_714_651_680_015;
const H33: f64 = 16.430_843_208_924_78;
const H34: f64 = 24.767_225_114_183_86;
const H35: f64 = -6.594_389_125_716_872;

/// The RODAS4 stepper.
pub(crate) struct Rodas4 {
    dimension: usize,
    jacobian: Vec<f64>,
    /// `I − hγJ = hγ E`.
    matrix: IterationMatrix,
    /// `hγ` of the factorised matrix.
    scale: f64,
    rate_start: Vec<f64>,
    rate_time: Vec<f64>,
    rate: Vec<f64>,
    stages: [Vec<f64>; 6],
    stage_state: Vec<f64>,
    error: Vec<f64>,
    start_state: Vec<f64>,
    end_state: Vec<f64>,
    dense1: Vec<f64>,
    dense2: Vec<f64>,
}

impl Rodas4 {
    /// For `dimension` states, with the iteration matrix the system asks for
    /// ([`IterationMatrix::for_system`]).
    pub(crate) fn new(dimension: usize, matrix: IterationMatrix) -> Self {
        let zeros = || vec![0.0; dimension];
        Self {
            dimension,
            // A banded matrix takes its Jacobian straight into the band.
            jacobian: vec![
                0.0;
                if matrix.is_banded() {
                    0
                } else {
                    dimension * dimension
                }
            ],
            matrix,
            scale: 0.0,
            rate_start: zeros(),
            rate_time: zeros(),
            rate: zeros(),
            stages: std::array::from_fn(|_| zeros()),
            stage_state: zeros(),
            error: zeros(),
            start_state: zeros(),
            end_state: zeros(),
            dense1: zeros(),
            dense2: zeros(),
        }
    }
}

/// `E⁻¹ b` with `E = (I − hγJ)/(hγ)` factorised as `matrix`.
fn solve_scaled(matrix: &mut IterationMatrix, scale: f64, rhs: &mut [f64]) {
    for value in rhs.iter_mut() {
        *value *= scale;
    }
    matrix.solve(rhs);
}

impl Stepper for Rodas4 {
    fn kind(&self) -> SolverKind {
        SolverKind::Rodas
    }

    fn error_exponent(&self) -> f64 {
        0.25
    }

    fn begin<S: OdeSystem>(&mut self, system: &mut S, start: Start<'_>) -> Result<()> {
        let (time, state, stats) = (start.time, start.state, start.stats);
        // The last stage is evaluated at ŷ₁, not y₁: f(t, y) is never cached.
        system.rhs(time, state, &mut self.rate_start);
        stats.rhs_calls += 1;
        if self.matrix.is_banded() {
            crate::iteration::rate_time(
                system,
                time,
                state,
                &self.rate_start,
                &mut self.rate_time,
                stats,
            );
            self.matrix.load_banded(system, time, state, stats);
            return Ok(());
        }
        crate::iteration::linearise(
            system,
            time,
            state,
            &self.rate_start,
            crate::iteration::Linearisation {
                rate_time: &mut self.rate_time,
                jacobian: &mut self.jacobian,
                scratch_state: &mut self.stage_state,
                scratch_rate: &mut self.rate,
            },
            stats,
        );
        Ok(())
    }

    fn attempt<S: OdeSystem>(&mut self, system: &mut S, trial: Trial<'_>) -> Result<f64> {
        let (time, state, step) = (trial.time, trial.state, trial.step);
        let (new_state, tolerances, stats) = (trial.new_state, trial.tolerances, trial.stats);
        let n = self.dimension;
        // E = I/(hγ) − J, factorised as I − hγJ = hγ E (on the n × n Schur complement
        // for mechanical states): E⁻¹ b = (I − hγJ)⁻¹ (hγ b).
        self.scale = step * GAMMA;
        let context = (SolverKind::Rodas, time, step);
        self.matrix
            .factor_for_step(&self.jacobian, self.scale, context, stats)?;
        let inv = 1.0 / step;
        let [k1, k2, k3, k4, k5, k6] = &mut self.stages;
        // k₁ = E⁻¹ (f₀ + h d₁ f_t).
        for i in 0..n {
            k1[i] = self.rate_start[i] + step * D1 * self.rate_time[i];
        }
        solve_scaled(&mut self.matrix, self.scale, k1);
        // k₂.
        for i in 0..n {
            self.stage_state[i] = state[i] + A21 * k1[i];
        }
        system.rhs(time + C2 * step, &self.stage_state, &mut self.rate);
        for i in 0..n {
            k2[i] = self.rate[i] + inv * C21 * k1[i] + step * D2 * self.rate_time[i];
        }
        solve_scaled(&mut self.matrix, self.scale, k2);
        // k₃.
        for i in 0..n {
            self.stage_state[i] = state[i] + A31 * k1[i] + A32 * k2[i];
        }
        system.rhs(time + C3 * step, &self.stage_state, &mut self.rate);
        for i in 0..n {
            k3[i] =
                self.rate[i] + inv * (C31 * k1[i] + C32 * k2[i]) + step * D3 * self.rate_time[i];
        }
        solve_scaled(&mut self.matrix, self.scale, k3);
        // k₄.
        for i in 0..n {
            self.stage_state[i] = state[i] + A41 * k1[i] + A42 * k2[i] + A43 * k3[i];
        }
        system.rhs(time + C4 * step, &self.stage_state, &mut self.rate);
        for i in 0..n {
            k4[i] = self.rate[i]
                + inv * (C41 * k1[i] + C42 * k2[i] + C43 * k3[i])
                + step * D4 * self.rate_time[i];
        }
        solve_scaled(&mut self.matrix, self.scale, k4);
        // k₅ (c₅ = 1, d₅ = 0).
        for i in 0..n {
            self.stage_state[i] = state[i] + A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i];
        }
        system.rhs(time + step, &self.stage_state, &mut self.rate);
        for i in 0..n {
            k5[i] = self.rate[i] + inv * (C51 * k1[i] + C52 * k2[i] + C53 * k3[i] + C54 * k4[i]);
        }
        solve_scaled(&mut self.matrix, self.scale, k5);
        // Embedded ŷ₁ = stage-5 state + k₅; k₆ from f(t + h, ŷ₁); y₁ = ŷ₁ + k₆.
        for i in 0..n {
            self.stage_state[i] += k5[i];
        }
        system.rhs(time + step, &self.stage_state, &mut self.rate);
        stats.rhs_calls += 5;
        for i in 0..n {
            k6[i] = self.rate[i]
                + inv * (C61 * k1[i] + C62 * k2[i] + C63 * k3[i] + C64 * k4[i] + C65 * k5[i]);
        }
        solve_scaled(&mut self.matrix, self.scale, k6);
        for i in 0..n {
            new_state[i] = self.stage_state[i] + k6[i];
            self.error[i] = k6[i];
            self.dense1[i] = H21 * k1[i] + H22 * k2[i] + H23 * k3[i] + H24 * k4[i] + H25 * k5[i];
            self.dense2[i] = H31 * k1[i] + H32 * k2[i] + H33 * k3[i] + H34 * k4[i] + H35 * k5[i];
        }
        self.start_state.copy_from_slice(state);
        self.end_state.copy_from_slice(new_state);
        Ok(error_norm(&self.error, state, new_state, tolerances))
    }

    fn dense(&self, fraction: f64, out: &mut [f64]) {
        // y(t + θh) = (1 − θ) y₀ + θ [y₁ + (1 − θ)(q₁ + θ q₂)] (rodas.f `CONTRO`).
        let theta = fraction;
        let rest = 1.0 - theta;
        for i in 0..out.len() {
            out[i] = rest * self.start_state[i]
                + theta * (self.end_state[i] + rest * (self.dense1[i] + theta * self.dense2[i]));
        }
    }

    fn accept(&mut self) {}
}
