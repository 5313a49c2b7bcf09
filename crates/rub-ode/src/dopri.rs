//! Dormand–Prince 5(4) (Dormand & Prince 1980; coefficients and dense output as in
//! Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5 and their `dopri5.f`, `contd5`).
//! Seven stages, first-same-as-last, a 4th-order continuous extension (its coefficients
//! formed only for a step that has a sample or an event in it), and Hairer's stiffness
//! estimate `h·ρ = h‖k₇ − k₆‖/‖y₇ − y₆‖` (only when asked for, by the automatic mode).
//! Plain slices, all preallocated.

use crate::error::Result;
use crate::{error_norm, OdeSystem, SolverKind, Start, Stepper, Trial};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error weights e = b − b̂.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (dopri5.f, `d1 … d7`).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The explicit Dormand–Prince 5(4) stepper.
pub(crate) struct DormandPrince {
    stages: [Vec<f64>; 7],
    stage_state: Vec<f64>,
    stage6_state: Vec<f64>,
    error: Vec<f64>,
    /// Dense-output coefficients `r₁ … r₅` of the last attempt.
    dense: [Vec<f64>; 5],
    last_step: f64,
    /// Whether [`Stepper::prepare_dense`] has filled `dense` for the last attempt.
    dense_ready: bool,
    /// Whether the last attempt was accepted, i.e. `k₁` and `k₇` swapped places.
    swapped: bool,
    /// Compute Hairer's stiffness estimate (only the automatic mode reads it).
    detect_stiffness: bool,
    stiffness: Option<f64>,
    cached_first_stage: bool,
}

impl DormandPrince {
    pub(crate) fn new(dimension: usize, detect_stiffness: bool) -> Self {
        let zeros = || vec![0.0; dimension];
        Self {
            stages: [
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
            ],
            stage_state: zeros(),
            stage6_state: zeros(),
            error: zeros(),
            dense: [zeros(), zeros(), zeros(), zeros(), zeros()],
            last_step: 0.0,
            dense_ready: false,
            swapped: false,
            detect_stiffness,
            stiffness: None,
            cached_first_stage: false,
        }
    }
}

impl Stepper for DormandPrince {
    fn kind(&self) -> SolverKind {
        SolverKind::DormandPrince
    }

    fn error_exponent(&self) -> f64 {
        0.2
    }

    fn begin<S: OdeSystem>(&mut self, system: &mut S, start: Start<'_>) -> Result<()> {
        let (time, state, fresh, stats) = (start.time, start.state, start.fresh, start.stats);
        if fresh || !self.cached_first_stage {
            system.rhs(time, state, &mut self.stages[0]);
            stats.rhs_calls += 1;
        }
        self.cached_first_stage = true;
        Ok(())
    }

    fn attempt<S: OdeSystem>(&mut self, system: &mut S, trial: Trial<'_>) -> Result<f64> {
        let (time, state, step) = (trial.time, trial.state, trial.step);
        let (new_state, tolerances, stats) = (trial.new_state, trial.tolerances, trial.stats);
        let n = state.len();
        // Every slice cut to n up front, so the stage loops carry no bounds checks.
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.stages;
        let (k1, k2, k3, k4) = (&mut k1[..n], &mut k2[..n], &mut k3[..n], &mut k4[..n]);
        let (k5, k6, k7) = (&mut k5[..n], &mut k6[..n], &mut k7[..n]);
        let new_state = &mut new_state[..n];
        let y = &mut self.stage_state[..n];
        for i in 0..n {
            y[i] = state[i] + step * A21 * k1[i];
        }
        system.rhs(time + C2 * step, y, k2);
        for i in 0..n {
            y[i] = state[i] + step * (A31 * k1[i] + A32 * k2[i]);
        }
        system.rhs(time + C3 * step, y, k3);
        for i in 0..n {
            y[i] = state[i] + step * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        system.rhs(time + C4 * step, y, k4);
        for i in 0..n {
            y[i] = state[i] + step * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        system.rhs(time + C5 * step, y, k5);
        let y6 = &mut self.stage6_state[..n];
        for i in 0..n {
            y6[i] = state[i]
                + step * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        system.rhs(time + step, y6, k6);
        for i in 0..n {
            new_state[i] = state[i]
                + step * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        system.rhs(time + step, new_state, k7);
        stats.rhs_calls += 6;
        let error = &mut self.error[..n];
        for i in 0..n {
            error[i] = step
                * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        if self.detect_stiffness {
            // Stiffness estimate h‖k₇ − k₆‖/‖y₇ − y₆‖ (both stages at c = 1).
            let mut numerator = 0.0;
            let mut denominator = 0.0;
            for i in 0..n {
                numerator += (k7[i] - k6[i]).powi(2);
                denominator += (new_state[i] - y6[i]).powi(2);
            }
            self.stiffness = (denominator > 0.0).then(|| step * (numerator / denominator).sqrt());
        }
        self.last_step = step;
        self.dense_ready = false;
        self.swapped = false;
        Ok(error_norm(error, state, new_state, tolerances))
    }

    /// The continuous extension's coefficients (contd5), only when a sample or an event
    /// needs them.
    fn prepare_dense(&mut self, state: &[f64], new_state: &[f64]) {
        if self.dense_ready {
            return;
        }
        let step = self.last_step;
        let (first, last) = if self.swapped { (6, 0) } else { (0, 6) };
        let stages = &self.stages;
        let (k1, k7) = (&stages[first], &stages[last]);
        let [_, _, k3, k4, k5, k6, _] = stages;
        let [r1, r2, r3, r4, r5] = &mut self.dense;
        for i in 0..state.len() {
            let difference = new_state[i] - state[i];
            let bspl = step * k1[i] - difference;
            r1[i] = state[i];
            r2[i] = difference;
            r3[i] = bspl;
            r4[i] = difference - step * k7[i] - bspl;
            r5[i] = step
                * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        self.dense_ready = true;
    }

    fn dense(&self, fraction: f64, out: &mut [f64]) {
        debug_assert!(self.dense_ready, "prepare_dense before dense");
        let [r1, r2, r3, r4, r5] = &self.dense;
        let complement = 1.0 - fraction;
        for i in 0..out.len() {
            out[i] = r1[i]
                + fraction
                    * (r2[i] + complement * (r3[i] + fraction * (r4[i] + complement * r5[i])));
        }
    }

    fn accept(&mut self) {
        // First same as last: k₇ of the accepted step is k₁ of the next.
        self.stages.swap(0, 6);
        self.swapped = true;
        self.cached_first_stage = true;
    }

    fn stiffness_estimate(&self) -> Option<f64> {
        self.stiffness
    }
}
