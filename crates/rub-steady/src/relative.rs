//! Relative periodic orbits of an isotropic rub model: orbits that close up to a rotation,
//! `y(T) = R(θ) y(0)`, such as the modulated whip born at a Hopf point of a circular
//! branch (docs/analytic.md, "The modulated whip: a relative periodic orbit").
//!
//! On an isotropic model without gravity or unbalance the equations `ẏ = f(y; Ω)`
//! commute with the rotation `R(θ)` of every lateral pair ([`crate::model`]). A circular
//! orbit is a rotating-frame equilibrium; the orbit born where a complex pair `σ ± iν` of
//! its rotating-frame linearisation crosses the imaginary axis is periodic in the frame
//! rotating with it and quasi-periodic (a torus) in the fixed frame. It solves
//!
//! ```text
//! Φ_T(y₀) − R(θ) y₀ = 0,
//! ⟨g_t, y₀ − y_ref⟩ = 0,    g_t = f(y_ref) − (θ_ref/T_ref) J y_ref   (time shift),
//! ⟨g_r, y₀ − y_ref⟩ = 0,    g_r = J y_ref                          (rotation),
//! ```
//!
//! unknowns `(y₀, T, θ)`, with `Φ_T` the fixed-step L-stable flow of [`crate::shooting`]
//! and `J = dR/dθ`. The time-shift section is normal to the velocity in the frame
//! rotating at the mean rate `θ/T`: near the Hopf point `f(y) ≈ ωJy`, and the fixed-frame
//! velocity would make the two conditions nearly parallel. Both rows are normalised. The
//! reference moves to each converged point of a continuation.
//!
//! **Stability.** `P(y) = R(−θ) Φ_T(y)` has `y₀` as a fixed point and `∂P = R(−θ) M`
//! (`M` the monodromy). The symmetries give it two multipliers equal to 1 exactly, with
//! eigenvectors `f(y₀)` (time shift: `R(−θ) M f(y₀) = R(−θ) f(R(θ) y₀) = f(y₀)`) and
//! `J y₀` (rotation). They are removed by deflation: with `Q₁` an orthonormal basis of
//! their span and `W` of its complement, `span Q₁` is invariant, so the other multipliers
//! are the eigenvalues of `Wᵀ ∂P W`. The two removed ones (eigenvalues of `Q₁ᵀ ∂P Q₁`)
//! are reported by their distance from 1. With the period fixed (the isotropic-limit
//! check) only the rotation is a free symmetry and only `J y₀` is deflated.
//!
//! **Start at a Hopf point** ([`HopfPoint`], [`AmplitudeProblem`]). At the Hopf spin
//! `Ω_H` with the circular state `y_c`, precession `ω`, critical pair `iν` and its
//! rotating-frame eigenvector `v`, the orbit of amplitude `ε` is, to first order,
//! `R(ωt)(y_c + ε L Re(v e^{iνt}))` (`L` the least clearance, `max|v_k| = 1`): the start
//! `y₀ = y_c + εL Re v`, `T = 2π/ν`, `θ = ωT`. The branch is continued in `ε` with the spin
//! an unknown and the amplitude condition `⟨Re v, y₀ − y_c⟩ / (L|Re v|²) = ε`: the side of
//! `Ω_H` on which the orbit exists is the result, not a guess, and the continuation passes
//! folds in spin.
//!
//! Units SI; the sign convention is physics.md §1's.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rub_dynamics::{EquationsOfMotion, OdeSystem};

use crate::continuation::{newton, ContinuationSettings, Jacobians, Problem, Signature};
use crate::error::{Result, SteadyError};
use crate::floquet::{FloquetStability, MultiplierKind};
use crate::model::SteadyModel;
use crate::shooting::{flow, recoverable, Derivatives, Flow};
use crate::solution::{solve_steady, SteadySolution};
use crate::stability::{contact_mode_shape, eigenvalues, eigenvector, stability};

/// Relative forward-difference step of `∂F/∂Ω` (as [`crate::periodic`]'s).
const SPIN_DIFFERENCE_STEP: f64 = 1.5e-8;

/// A converged relative periodic orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeOrbit {
    /// Spin `Ω` (rad/s).
    pub spin: f64,
    /// Period `T` (s) in the co-rotating frame: the modulation period.
    pub period: f64,
    /// Rotation `θ` (rad) over one period: `y(T) = R(θ) y(0)`.
    pub rotation: f64,
    /// The state `[q, q̇, z]` at `t = 0`.
    pub state: Vec<f64>,
    /// `‖Φ_T(y₀) − R(θ)y₀‖∞` over the states' scales (dimensionless).
    pub closure: f64,
    /// Multipliers of `R(−θ)M` without the symmetries' ones.
    pub stability: FloquetStability,
    /// `|μ − 1|` of the removed multipliers (time shift when the period is free, and
    /// rotation); rounding-small on a converged orbit.
    pub trivial_distances: Vec<f64>,
}

impl RelativeOrbit {
    /// Modulation frequency `2π/T` (rad/s).
    pub fn modulation_frequency(&self) -> f64 {
        2.0 * PI / self.period
    }

    /// Mean precession `θ/T` (rad/s, signed like the precession).
    pub fn mean_precession(&self) -> f64 {
        self.rotation / self.period
    }
}

/// The shooting equations of relative periodic orbits of one isotropic model.
#[derive(Debug, Clone)]
pub struct RelativeModel {
    steady: SteadyModel,
    equations: EquationsOfMotion,
    spin: f64,
    steps: usize,
    fixed_period: Option<f64>,
    dim: usize,
    n: usize,
    scales: Vec<f64>,
    /// `(y_ref, g_t, g_r)`, the rows normalised.
    reference: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// Whether a continuation keeps the rotation section where its first solve put it
    /// ([`AmplitudeProblem`]: its amplitude is measured against a fixed orientation).
    hold_rotation: bool,
    /// `g_r·(y_ref − y_first)` of a held rotation section.
    rotation_offset: f64,
    cache: Option<(Vec<f64>, f64, Flow)>,
}

impl RelativeModel {
    /// The relative-orbit equations of `steady`'s model (its laws and slip scaling), with
    /// `steps` SDIRK steps per period (≥ 10).
    pub fn new(steady: &SteadyModel, steps: usize) -> Result<Self> {
        if steps < 10 {
            return Err(SteadyError::OutOfRange {
                name: "steps per period".into(),
                value: steps as f64,
                requirement: "must be at least 10".into(),
            });
        }
        let mut steady = steady.clone();
        let equations = steady.equations_at(0.0)?;
        let dim = steady.state_dimension();
        let length = steady.length_scale();
        Ok(Self {
            n: steady.n_coordinates(),
            steady,
            equations,
            spin: 0.0,
            steps,
            fixed_period: None,
            dim,
            scales: vec![length; dim],
            reference: None,
            hold_rotation: false,
            rotation_offset: 0.0,
            cache: None,
        })
    }

    /// Fixes the period to `period` (s): the unknowns become `(y₀, θ)` with the rotation
    /// condition only. `None` frees it again.
    pub fn fix_period(&mut self, period: Option<f64>) {
        self.fixed_period = period;
        self.cache = None;
    }

    /// Length of the state `[q, q̇, z]`.
    pub fn state_dimension(&self) -> usize {
        self.dim
    }

    /// The circular-orbit model it is built from.
    pub fn steady(&self) -> &SteadyModel {
        &self.steady
    }

    /// Unknowns `[y₀, T, θ]` (free period) or `[y₀, θ]` from their parts.
    pub fn unknowns(&self, state: &[f64], period: f64, rotation: f64) -> Vec<f64> {
        let mut out = state.to_vec();
        if self.fixed_period.is_none() {
            out.push(period);
        }
        out.push(rotation);
        out
    }

    fn period_of(&self, unknowns: &[f64]) -> f64 {
        self.fixed_period.unwrap_or(unknowns[self.dim])
    }

    fn rotation_of(&self, unknowns: &[f64]) -> f64 {
        unknowns[unknowns.len() - 1]
    }

    fn set_spin(&mut self, spin: f64) -> Result<()> {
        if spin.to_bits() != self.spin.to_bits() {
            self.equations = self.steady.equations_at(spin)?;
            self.spin = spin;
        }
        Ok(())
    }

    /// Puts the phase conditions' sections through `state` (period `T`, rotation `θ`) at
    /// spin `Ω`.
    pub fn set_reference(
        &mut self,
        state: &[f64],
        period: f64,
        rotation: f64,
        spin: f64,
    ) -> Result<()> {
        self.set_spin(spin)?;
        let mut rates = vec![0.0; self.dim];
        self.equations.rhs(0.0, state, &mut rates);
        let mut turn = vec![0.0; self.dim];
        self.steady.apply_generator(state, &mut turn);
        let rate = rotation / period;
        let mut time: Vec<f64> = rates.iter().zip(&turn).map(|(f, j)| f - rate * j).collect();
        normalise(&mut time);
        normalise(&mut turn);
        match (&self.reference, self.hold_rotation) {
            // The rotation row `g_r·(y₀ − y_ref)` with the held section rewritten about
            // the new point: `g_r·(y₀ − y_new) + g_r·(y_new − y_old)`.
            (Some((point, _, held)), true) => {
                let shift: f64 = held
                    .iter()
                    .zip(state.iter().zip(point))
                    .map(|(g, (a, b))| g * (a - b))
                    .sum();
                self.rotation_offset += shift;
                let held = held.clone();
                self.reference = Some((state.to_vec(), time, held));
            }
            _ => {
                self.rotation_offset = 0.0;
                self.reference = Some((state.to_vec(), time, turn));
            }
        }
        Ok(())
    }

    /// `R(θ)` as a matrix.
    fn rotation_matrix(&self, angle: f64) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.dim, self.dim);
        let mut unit = vec![0.0; self.dim];
        for col in 0..self.dim {
            unit[col] = 1.0;
            let turned = self.steady.rotate(&unit, angle);
            for (row, value) in turned.iter().enumerate() {
                out[(row, col)] = *value;
            }
            unit[col] = 0.0;
        }
        out
    }

    fn flow_of(&mut self, unknowns: &[f64], spin: f64, derivatives: bool) -> Result<Flow> {
        if let Some((cached, cached_spin, cached_flow)) = &self.cache {
            if cached.as_slice() == unknowns && cached_spin.to_bits() == spin.to_bits() {
                return Ok(cached_flow.clone());
            }
        }
        self.set_spin(spin)?;
        let period = self.period_of(unknowns);
        if !(period.is_finite() && period > 0.0) {
            return Err(SteadyError::OutOfRange {
                name: "period".into(),
                value: period,
                requirement: "must be finite and > 0".into(),
            });
        }
        let kind = match (derivatives, self.fixed_period) {
            (false, _) => Derivatives::None,
            (true, Some(_)) => Derivatives::State,
            (true, None) => Derivatives::StateAndPeriod,
        };
        let result = flow(
            &mut self.equations,
            &unknowns[..self.dim],
            period,
            self.steps,
            &self.scales,
            kind,
        )?;
        if derivatives {
            self.cache = Some((unknowns.to_vec(), spin, result.clone()));
        }
        Ok(result)
    }

    fn residual_from(&self, unknowns: &[f64], end: &[f64], out: &mut [f64]) {
        let dim = self.dim;
        let turned = self
            .steady
            .rotate(&unknowns[..dim], self.rotation_of(unknowns));
        for idx in 0..dim {
            out[idx] = end[idx] - turned[idx];
        }
        let offset = |row: &[f64], point: &[f64]| -> f64 {
            (0..dim)
                .map(|idx| row[idx] * (unknowns[idx] - point[idx]))
                .sum()
        };
        let (time, turn) = match &self.reference {
            Some((point, time, turn)) => (offset(time, point), offset(turn, point)),
            None => (0.0, 0.0),
        };
        if self.fixed_period.is_none() {
            out[dim] = time;
        }
        out[unknowns.len() - 1] = turn + self.rotation_offset;
    }

    /// The stability of the orbit through `unknowns` at spin `Ω`: multipliers of
    /// `R(−θ)M` with the symmetries' ones deflated (module doc).
    pub fn stability(
        &mut self,
        unknowns: &[f64],
        spin: f64,
    ) -> Result<(FloquetStability, Vec<f64>)> {
        let result = self.flow_of(unknowns, spin, true)?;
        let monodromy = result.monodromy.ok_or(SteadyError::Singular {
            what: "monodromy".into(),
            spin,
        })?;
        let dim = self.dim;
        let map = self.rotation_matrix(-self.rotation_of(unknowns)) * monodromy;
        let state = &unknowns[..dim];
        let mut symmetric = Vec::new();
        if self.fixed_period.is_none() {
            let mut rates = vec![0.0; dim];
            self.equations.rhs(0.0, state, &mut rates);
            symmetric.push(DVector::from_vec(rates));
        }
        let mut turn = vec![0.0; dim];
        self.steady.apply_generator(state, &mut turn);
        symmetric.push(DVector::from_vec(turn));
        // An orthonormal basis of the whole space whose first columns span the symmetric
        // directions (QR of [symmetric, I]).
        let k = symmetric.len();
        let mut columns = DMatrix::zeros(dim, dim + k);
        for (col, vector) in symmetric.iter().enumerate() {
            columns.set_column(col, vector);
        }
        for idx in 0..dim {
            columns[(idx, k + idx)] = 1.0;
        }
        let basis = columns.qr().q();
        let basis = basis.columns(0, dim).into_owned();
        let projected = basis.transpose() * &map * &basis;
        let trivial_block = projected.view((0, 0), (k, k)).into_owned();
        let rest = projected.view((k, k), (dim - k, dim - k)).into_owned();
        let dimension = dim;
        let trivial: Vec<f64> = eigenvalues(&trivial_block)
            .ok_or(SteadyError::Eigenvalues { spin, dimension })?
            .iter()
            .map(|m| (m - Complex64::new(1.0, 0.0)).norm())
            .collect();
        let mut values = eigenvalues(&rest).ok_or(SteadyError::Eigenvalues { spin, dimension })?;
        values.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
        let least_stable = *values
            .first()
            .ok_or(SteadyError::Eigenvalues { spin, dimension })?;
        let period = self.period_of(unknowns);
        let vector = eigenvector(&map, least_stable).ok_or(SteadyError::Singular {
            what: "inverse iteration on the relative monodromy".into(),
            spin,
        })?;
        let (relative_x, relative_y) = self.steady.relative_maps();
        let mode_shape = contact_mode_shape(relative_x, relative_y, &state[..self.n], &vector);
        Ok((
            FloquetStability {
                unstable_count: values.iter().filter(|m| m.norm() > 1.0).count(),
                least_stable,
                least_stable_kind: MultiplierKind::of(least_stable),
                least_stable_exponent: least_stable.ln() / period,
                mode_shape,
                multipliers: values,
                trivial_distance: trivial.iter().copied().reduce(f64::max),
            },
            trivial,
        ))
    }

    /// The converged orbit through `unknowns` at spin `Ω`.
    pub fn orbit(&mut self, unknowns: &[f64], spin: f64) -> Result<RelativeOrbit> {
        let result = self.flow_of(unknowns, spin, true)?;
        let mut residual = vec![0.0; self.size()];
        self.residual_from(unknowns, &result.end, &mut residual);
        let closure = (0..self.dim)
            .map(|i| residual[i].abs() / self.scales[i])
            .fold(0.0_f64, f64::max);
        let (stability, trivial_distances) = self.stability(unknowns, spin)?;
        Ok(RelativeOrbit {
            spin,
            period: self.period_of(unknowns),
            rotation: self.rotation_of(unknowns),
            state: unknowns[..self.dim].to_vec(),
            closure,
            stability,
            trivial_distances,
        })
    }

    /// The states at `samples` equally spaced times over one period of `orbit`, the
    /// start first (the shooting's discrete flow when `samples` divides the steps per
    /// period; otherwise each piece has `⌈steps/samples⌉` steps).
    pub fn states_over_period(
        &mut self,
        orbit: &RelativeOrbit,
        samples: usize,
    ) -> Result<Vec<Vec<f64>>> {
        self.set_spin(orbit.spin)?;
        let samples = samples.max(1);
        let piece = orbit.period / samples as f64;
        let steps = self.steps.div_ceil(samples);
        let mut state = orbit.state.clone();
        let mut out = Vec::with_capacity(samples);
        for _ in 0..samples {
            out.push(state.clone());
            // The system is autonomous: each piece starts at t = 0.
            state = flow(
                &mut self.equations,
                &state,
                piece,
                steps,
                &self.scales,
                Derivatives::None,
            )?
            .end;
        }
        Ok(out)
    }

    /// The distance `|d_j|` (m) of contact `contact` at `samples` equally spaced times
    /// over one period of `orbit` ([`Self::states_over_period`]).
    pub fn contact_distances(
        &mut self,
        orbit: &RelativeOrbit,
        contact: usize,
        samples: usize,
    ) -> Result<Vec<f64>> {
        Ok(self
            .states_over_period(orbit, samples)?
            .iter()
            .map(|state| {
                let [x, y] = self.steady.contact_displacement(contact, &state[..self.n]);
                x.hypot(y)
            })
            .collect())
    }

    /// Continuation settings around `unknowns`: the state's scales, the period's and the
    /// rotation's own sizes, a spin scale of `|Ω|`.
    pub fn settings(&self, unknowns: &[f64], spin: f64) -> ContinuationSettings {
        let mut scales = self.scales.clone();
        if self.fixed_period.is_none() {
            scales.push(unknowns[self.dim].abs().max(f64::MIN_POSITIVE));
        }
        scales.push(1.0);
        ContinuationSettings {
            unknown_scales: scales,
            parameter_scale: spin.abs().max(f64::MIN_POSITIVE),
            parameter_range: (f64::NEG_INFINITY, f64::INFINITY),
            initial_step: 0.02,
            min_step: 1e-6,
            max_step: 0.1,
            max_points: 200,
            tolerance: 1e-11,
            max_iterations: 8,
            max_turn: 0.3,
        }
    }
}

fn normalise(vector: &mut [f64]) {
    let norm = vector.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 {
        vector.iter_mut().for_each(|v| *v /= norm);
    }
}

impl Problem for RelativeModel {
    type Error = SteadyError;

    /// `dim + 2` unknowns `[y₀, T, θ]`, or `dim + 1` with the period fixed.
    fn size(&self) -> usize {
        self.dim + 1 + usize::from(self.fixed_period.is_none())
    }

    fn residual(&mut self, unknowns: &[f64], spin: f64, out: &mut [f64]) -> Result<()> {
        match recoverable(self.flow_of(unknowns, spin, true))? {
            Some(result) => self.residual_from(unknowns, &result.end, out),
            None => out.fill(f64::NAN),
        }
        Ok(())
    }

    fn jacobian(&mut self, unknowns: &[f64], spin: f64, out: &mut Jacobians) -> Result<()> {
        let (by_unknowns, by_parameter) = (&mut out.by_unknowns, &mut out.by_parameter);
        let dim = self.dim;
        let size = self.size();
        let Some(result) = recoverable(self.flow_of(unknowns, spin, true))? else {
            by_unknowns.fill(f64::NAN);
            by_parameter.fill(f64::NAN);
            return Ok(());
        };
        let monodromy = result.monodromy.as_ref().ok_or(SteadyError::Singular {
            what: "monodromy".into(),
            spin,
        })?;
        let rotation = self.rotation_of(unknowns);
        let turned = self.rotation_matrix(rotation);
        by_unknowns.fill(0.0);
        by_unknowns
            .view_mut((0, 0), (dim, dim))
            .copy_from(&(monodromy - &turned));
        // ∂(−R(θ)y₀)/∂θ = −J R(θ) y₀.
        let mut by_rotation = vec![0.0; dim];
        let rotated = self.steady.rotate(&unknowns[..dim], rotation);
        self.steady.apply_generator(&rotated, &mut by_rotation);
        let last = size - 1;
        for idx in 0..dim {
            by_unknowns[(idx, last)] = -by_rotation[idx];
        }
        if let Some(by_period) = &result.by_period {
            for idx in 0..dim {
                by_unknowns[(idx, dim)] = by_period[idx];
            }
        }
        if let Some((_, time, turn)) = &self.reference {
            for idx in 0..dim {
                if self.fixed_period.is_none() {
                    by_unknowns[(dim, idx)] = time[idx];
                }
                by_unknowns[(last, idx)] = turn[idx];
            }
        }
        let step = SPIN_DIFFERENCE_STEP * spin.abs().max(1e-300);
        let (mut plus, mut here) = (vec![0.0; size], vec![0.0; size]);
        self.residual_from(unknowns, &result.end, &mut here);
        let end = self.flow_of(unknowns, spin + step, false)?.end;
        self.residual_from(unknowns, &end, &mut plus);
        for idx in 0..size {
            by_parameter[idx] = (plus[idx] - here[idx]) / step;
        }
        Ok(())
    }

    /// The phase conditions' sections move to every converged point.
    fn admissible(&mut self, unknowns: &[f64], spin: f64) -> bool {
        let (period, rotation) = (self.period_of(unknowns), self.rotation_of(unknowns));
        self.set_reference(&unknowns[..self.dim], period, rotation, spin)
            .is_ok()
    }

    fn signature(&mut self, unknowns: &[f64], spin: f64) -> Option<Signature> {
        self.stability(unknowns, spin).ok().map(|s| s.0.signature())
    }
}

/// Newton on the relative-orbit equations at spin `Ω` from `(state, T, θ)` (the period
/// ignored when fixed); the sections go through the start.
pub fn solve_relative(
    model: &mut RelativeModel,
    state: &[f64],
    period: f64,
    rotation: f64,
    spin: f64,
) -> Result<RelativeOrbit> {
    let period = model.fixed_period.unwrap_or(period);
    model.set_reference(state, period, rotation, spin)?;
    let unknowns = model.unknowns(state, period, rotation);
    let settings = model.settings(&unknowns, spin);
    let solved = newton(model, &unknowns, spin, &settings)?;
    model.orbit(&solved, spin)
}

/// A Hopf point of a circular branch: where a complex pair of the rotating-frame
/// linearisation crosses the imaginary axis.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfPoint {
    /// The circular solution at the Hopf spin.
    pub circular: SteadySolution,
    /// The crossing eigenvalue `σ + iν` (1/s), `ν > 0`; `σ` rounding-small.
    pub eigenvalue: Complex64,
    /// `dσ/dΩ` (1/s per rad/s) across the bracket the bisection started from.
    pub growth_slope: f64,
    /// Its rotating-frame eigenvector, `max|v_k| = 1`.
    pub eigenvector: Vec<Complex64>,
}

/// The largest real part of the complex eigenvalues of the circular solution
/// `solution`, and that eigenvalue (imaginary part > 0).
fn complex_growth(model: &mut SteadyModel, solution: &SteadySolution) -> Result<Complex64> {
    let report = stability(model, &solution.state, solution.precession, solution.spin)?;
    report
        .eigenvalues
        .iter()
        .filter(|v| v.im > 0.0)
        .copied()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .ok_or(SteadyError::Singular {
            what: "no complex eigenvalue pair".into(),
            spin: solution.spin,
        })
}

/// The first Hopf point of the circular branch through `start` (whose complex pairs
/// are all damped) met by stepping the spin by `spin_step` (rad/s, signed) up to
/// `spin_limit`, each step a Newton solve from the last, then bisected on the crossing
/// pair's real part to `1e-12` relative in spin.
pub fn find_hopf(
    model: &mut SteadyModel,
    start: &SteadySolution,
    spin_step: f64,
    spin_limit: f64,
) -> Result<HopfPoint> {
    let mut low = start.clone();
    let low_growth = complex_growth(model, &low)?.re;
    if low_growth >= 0.0 {
        return Err(SteadyError::OutOfRange {
            name: "start's complex growth rate".into(),
            value: low_growth,
            requirement: "must be < 0 (a damped start)".into(),
        });
    }
    let mut high = None;
    let mut previous: Option<SteadySolution> = None;
    while (spin_limit - low.spin) * spin_step.signum() > 0.0 {
        let spin = low.spin + spin_step;
        // Secant predictor from the last two solutions (the precession of a rolling whirl
        // changes fast with the spin, and a start at the last solution can converge to
        // another branch).
        let (guess, precession) = match &previous {
            Some(before) => (
                low.state
                    .iter()
                    .zip(&before.state)
                    .map(|(a, b)| 2.0 * a - b)
                    .collect(),
                2.0 * low.precession - before.precession,
            ),
            None => (low.state.clone(), low.precession),
        };
        let next = solve_steady(model, &guess, precession, spin)?;
        let growth = complex_growth(model, &next)?.re;
        if growth >= 0.0 {
            high = Some((next, growth));
            break;
        }
        previous = Some(std::mem::replace(&mut low, next));
    }
    let (mut high, high_growth) = high.ok_or(SteadyError::OutOfRange {
        name: "spin limit of the Hopf search".into(),
        value: spin_limit,
        requirement: "the complex pairs stay damped up to it".into(),
    })?;
    let growth_slope = (high_growth - complex_growth(model, &low)?.re) / (high.spin - low.spin);
    while (high.spin - low.spin).abs() > 1e-12 * high.spin.abs() {
        let spin = 0.5 * (low.spin + high.spin);
        let middle = solve_steady(model, &low.state, low.precession, spin)?;
        if complex_growth(model, &middle)?.re < 0.0 {
            low = middle;
        } else {
            high = middle;
        }
    }
    let spin = 0.5 * (low.spin + high.spin);
    let circular = solve_steady(model, &low.state, low.precession, spin)?;
    let eigenvalue = complex_growth(model, &circular)?;
    // A bracket whose ends lie on two different branches (a step that converged onto
    // another solution) bisects to a jump, not to a crossing.
    if eigenvalue.re.abs() > 1e-6 * eigenvalue.im {
        return Err(SteadyError::Singular {
            what: format!(
                "no Hopf crossing: the bracket's growth rate jumps (Re λ = {} 1/s at the end)",
                eigenvalue.re
            ),
            spin,
        });
    }
    let matrix = model.rotating_jacobian(&circular.state, circular.precession, spin)?;
    let vector = eigenvector(&matrix, eigenvalue).ok_or(SteadyError::Singular {
        what: "inverse iteration at the Hopf point".into(),
        spin,
    })?;
    // Normalised so that its largest component is real and 1.
    let (largest, _) = vector
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .ok_or(SteadyError::Singular {
            what: "empty eigenvector".into(),
            spin,
        })?;
    let pivot = vector[largest];
    Ok(HopfPoint {
        circular,
        eigenvalue,
        growth_slope,
        eigenvector: vector.iter().map(|v| v / pivot).collect(),
    })
}

/// The relative orbits born at a Hopf point, continued in their amplitude `ε` with the
/// spin an unknown: unknowns `[y₀, T, θ, Ω]`, parameter `ε` (module doc).
#[derive(Debug)]
pub struct AmplitudeProblem<'a> {
    /// The relative-orbit equations (period free).
    pub model: &'a mut RelativeModel,
    centre: Vec<f64>,
    direction: Vec<f64>,
}

impl<'a> AmplitudeProblem<'a> {
    /// The amplitude problem at `hopf` on `model` (its period is freed).
    pub fn new(model: &'a mut RelativeModel, hopf: &HopfPoint) -> Self {
        model.fix_period(None);
        model.hold_rotation = true;
        model.reference = None;
        let length = model.steady.length_scale();
        let real: Vec<f64> = hopf.eigenvector.iter().map(|v| v.re).collect();
        let norm2: f64 = real.iter().map(|v| v * v).sum();
        Self {
            centre: hopf.circular.state.clone(),
            direction: real.iter().map(|v| v / (length * norm2)).collect(),
            model,
        }
    }

    /// The first-order start of amplitude `ε` at `hopf`: unknowns `[y₀, T, θ, Ω_H]`.
    pub fn start(&self, hopf: &HopfPoint, amplitude: f64) -> Vec<f64> {
        let length = self.model.steady.length_scale();
        let period = 2.0 * PI / hopf.eigenvalue.im;
        let mut out: Vec<f64> = hopf
            .circular
            .state
            .iter()
            .zip(&hopf.eigenvector)
            .map(|(y, v)| y + amplitude * length * v.re)
            .collect();
        out.push(period);
        out.push(hopf.circular.precession * period);
        out.push(hopf.circular.spin);
        out
    }

    /// Newton at amplitude `ε` from `start` (its sections through the start).
    pub fn solve(&mut self, start: &[f64], amplitude: f64) -> Result<Vec<f64>> {
        let dim = self.model.dim;
        let (period, rotation, spin) = (start[dim], start[dim + 1], start[dim + 2]);
        self.model
            .set_reference(&start[..dim], period, rotation, spin)?;
        let settings = self.settings(start);
        newton(self, start, amplitude, &settings)
    }

    /// The orbit of a point `[y₀, T, θ, Ω]`.
    pub fn orbit(&mut self, unknowns: &[f64]) -> Result<RelativeOrbit> {
        let size = unknowns.len() - 1;
        self.model.orbit(&unknowns[..size], unknowns[size])
    }

    /// Continuation settings: the model's, with the spin's own scale, parameter `ε`
    /// scaled by the start's.
    pub fn settings(&self, unknowns: &[f64]) -> ContinuationSettings {
        let size = unknowns.len() - 1;
        let spin = unknowns[size];
        let mut settings = self.model.settings(&unknowns[..size], spin);
        settings
            .unknown_scales
            .push(spin.abs().max(f64::MIN_POSITIVE));
        settings.parameter_scale = 1.0;
        settings
    }
}

impl Problem for AmplitudeProblem<'_> {
    type Error = SteadyError;

    fn size(&self) -> usize {
        self.model.size() + 1
    }

    fn residual(&mut self, unknowns: &[f64], amplitude: f64, out: &mut [f64]) -> Result<()> {
        let size = self.model.size();
        self.model
            .residual(&unknowns[..size], unknowns[size], &mut out[..size])?;
        out[size] = self
            .direction
            .iter()
            .zip(unknowns.iter().zip(&self.centre))
            .map(|(w, (y, c))| w * (y - c))
            .sum::<f64>()
            - amplitude;
        Ok(())
    }

    fn jacobian(&mut self, unknowns: &[f64], _amplitude: f64, out: &mut Jacobians) -> Result<()> {
        let (by_unknowns, by_parameter) = (&mut out.by_unknowns, &mut out.by_parameter);
        let size = self.model.size();
        let mut inner = Jacobians::zeros(size);
        self.model
            .jacobian(&unknowns[..size], unknowns[size], &mut inner)?;
        by_unknowns.fill(0.0);
        by_unknowns
            .view_mut((0, 0), (size, size))
            .copy_from(&inner.by_unknowns);
        by_unknowns
            .view_mut((0, size), (size, 1))
            .copy_from(&inner.by_parameter);
        for (idx, w) in self.direction.iter().enumerate() {
            by_unknowns[(size, idx)] = *w;
        }
        by_parameter.fill(0.0);
        by_parameter[size] = -1.0;
        Ok(())
    }

    fn admissible(&mut self, unknowns: &[f64], _amplitude: f64) -> bool {
        let size = self.model.size();
        self.model.admissible(&unknowns[..size], unknowns[size])
    }

    fn signature(&mut self, unknowns: &[f64], _amplitude: f64) -> Option<Signature> {
        let size = self.model.size();
        self.model.signature(&unknowns[..size], unknowns[size])
    }
}
