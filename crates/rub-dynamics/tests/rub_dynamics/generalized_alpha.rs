//! The generalised-α integrator on beam models in the banded mass
//! form (a Timoshenko shaft with a disk on bearings in a Timoshenko casing, 56
//! coordinates, two seals):
//!
//! * **order 2** on the linear, undamped beam against its exact modal solution
//!   `q(t) = Σ_k c_k φ_k cos ω_k t` (nalgebra's symmetric eigensolver on `L⁻¹KL⁻ᵀ`, `M = LLᵀ`),
//!   at ρ∞ = 0, 0.8 and 1, on fixed steps;
//! * **energy** on the undamped, frictionless beam impacting its seals (elastic penalty
//!   contact, the energy `½vᵀMv + ½qᵀKq + Σ ½kδ₊²` conserved by the equations): drift
//!   within a stated bound at ρ∞ = 1 (the trapezoidal rule: exact on linear phases), and
//!   no gain and a bounded loss at ρ∞ = 0.8;
//! * **rubbing**: the pressed, whirling, rubbing case of `banded_beam.rs` matches DP5 at a
//!   tight tolerance to 1e-6 of the peak in the contact forces;
//! * the work (steps, rejections, Newton iterations, LU, RHS) pinned beside each check.

use nalgebra::{DMatrix, DVector};
use rub_dynamics::{
    integrate, ContactLaw, EquationsOfMotion, IntegratorOptions, Method, NormalDamping, Reduction,
    SolverKind, StepSink, StepStats,
};
use rub_model::System;

use crate::common;
use common::beam::{elastic_law, pressed_forces, system};

/// The beam `system` at constant `spin`, both seals with `law`, full coordinates.
fn model(system: &System, law: ContactLaw, spin: f64) -> EquationsOfMotion {
    common::beam::model(system, law, spin, Reduction::Full)
}

/// Keeps every sample's state.
#[derive(Default)]
struct States(Vec<(f64, Vec<f64>)>);

impl StepSink for States {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        self.0.push((time, state.to_vec()));
    }
}

/// The undamped modes `(ω_k, φ_k)` of `(K, M)`, ascending, `φ_kᵀ M φ_k = 1`.
fn modes(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Vec<(f64, DVector<f64>)> {
    let lower = mass.clone().cholesky().unwrap().l();
    let inverse = lower.clone().try_inverse().unwrap();
    let symmetric = &inverse * stiffness * inverse.transpose();
    let symmetric = 0.5 * (&symmetric + symmetric.transpose());
    let eigen = symmetric.symmetric_eigen();
    let mut pairs: Vec<(f64, DVector<f64>)> = (0..mass.nrows())
        .map(|k| {
            let shape = inverse.transpose() * eigen.eigenvectors.column(k);
            (eigen.eigenvalues[k].sqrt(), shape)
        })
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    pairs
}

/// Fixed steps `h`: the tolerances so loose that every step passes and the largest step
/// is `h`.
fn fixed_step_options(step: f64, spectral_radius: f64, sample_interval: f64) -> IntegratorOptions {
    IntegratorOptions {
        method: Method::GeneralizedAlpha,
        relative_tolerance: 1e-1,
        absolute_tolerance: 1.0,
        initial_step: Some(step),
        max_step: step,
        sample_interval,
        spectral_radius,
        ..IntegratorOptions::default()
    }
}

#[test]
fn second_order_on_the_linear_beam_against_its_modal_solution() {
    // Clearance 9 mm against motions of 10 µm: the seals never touch.
    let system = system(false, 9e-3, 0.2);
    let form = system.coupled().real_form();
    let pairs = modes(&form.mass, &form.stiffness);
    // The lowest three modes, amplitudes 10, 6, 3 µm at their largest coordinate.
    let mut displacement = DVector::zeros(form.n_dofs());
    let mut components = Vec::new();
    for (k, amplitude) in [1e-5, 6e-6, 3e-6].into_iter().enumerate() {
        let (omega, shape) = &pairs[k];
        let coefficient = amplitude / shape.amax();
        displacement += coefficient * shape;
        components.push((*omega, coefficient, shape.clone()));
    }
    // Span of 8 ms ≈ 0.5–1.5 periods of the three modes (ω₁..₃ checked below).
    let span = 8e-3;
    let exact = DVector::from_iterator(
        form.n_dofs(),
        (0..form.n_dofs()).map(|i| {
            components
                .iter()
                .map(|(omega, c, shape)| c * shape[i] * (omega * span).cos())
                .sum::<f64>()
        }),
    );
    let omegas: Vec<f64> = components.iter().map(|c| c.0).collect();
    assert!(
        omegas[0] > 200.0 && omegas[2] < 3000.0,
        "lowest modes {omegas:?} rad/s"
    );
    let law = elastic_law(1e8, NormalDamping::Undamped, 1e-3);
    for spectral_radius in [0.0, 0.8, 1.0] {
        let mut errors = Vec::new();
        for steps in [100, 200, 400, 800] {
            let mut beam = model(&system, law, 0.0);
            let start = beam
                .state_from_physical(displacement.as_slice(), &vec![0.0; form.n_dofs()])
                .unwrap();
            let options = fixed_step_options(span / steps as f64, spectral_radius, span);
            let mut sink = States::default();
            let result = integrate(&mut beam, 0.0, &start, span, &options, &mut sink).unwrap();
            assert_eq!(result.solver, SolverKind::GeneralizedAlpha);
            let mut end = vec![0.0; form.n_dofs()];
            beam.physical_displacement(&result.state, &mut end);
            let error = DVector::from_vec(end) - &exact;
            errors.push(error.amax() / displacement.amax());
            // Fixed steps: exactly `steps` accepted, none rejected. With atol = 1 m the
            // first Newton increment is already below the Newton tolerance, and on a linear
            // problem it is the exact one: one iteration and one RHS a step, plus one RHS
            // for a₀. Two LU: one for h, one for the last step (h shortened by the
            // rounding of the accumulated time), each with its Jacobian.
            let stats = result.stats;
            assert_eq!(
                (
                    stats.steps,
                    stats.rejections,
                    stats.newton_iterations,
                    stats.rhs_calls,
                    stats.factorisations,
                    stats.jacobian_calls
                ),
                (steps, 0, steps, steps + 1, 2, 2),
                "ρ∞ {spectral_radius}, {steps} steps: {stats:?}"
            );
        }
        // Second order: halving h divides the error by 4. The algorithmic damping
        // (ξ ∝ (ωh)³ at small ωh, largest at ρ∞ = 0) adds an O(h³) part to the error that
        // decays one order faster, so the ratio falls towards 4 from above (at ρ∞ = 0:
        // 5.4, 4.85, 4.47 here; at 0.8 and 1: 4.06, 4.02, 4.007 and 4.04, 4.01, 4.003), so
        // the ratios must fall and the finest pair (ω₃h ≤ 0.03) lie in [3.9, 4.1], up to
        // 4.6 at ρ∞ = 0.
        let ratios: Vec<f64> = errors.windows(2).map(|pair| pair[0] / pair[1]).collect();
        assert!(
            ratios.windows(2).all(|pair| pair[1] <= pair[0] + 0.05),
            "ρ∞ {spectral_radius}: errors {errors:?}, ratios {ratios:?}"
        );
        let finest = ratios[ratios.len() - 1];
        let high = if spectral_radius == 0.0 { 4.6 } else { 4.1 };
        assert!(
            (3.9..=high).contains(&finest),
            "ρ∞ {spectral_radius}: errors {errors:?}, ratios {ratios:?}"
        );
        assert!(errors[3] < 1e-4, "ρ∞ {spectral_radius}: errors {errors:?}");
    }
}

/// The conserved energy of the undamped, frictionless beam with elastic seals.
fn energy(
    system: &System,
    model: &mut EquationsOfMotion,
    stiffness: f64,
    (time, state): (f64, &[f64]),
) -> f64 {
    let form = system.coupled().real_form();
    let n = form.n_dofs();
    let q = DVector::from_column_slice(&state[..n]);
    let v = DVector::from_column_slice(&state[n..2 * n]);
    let mut contacts = [Default::default(); 2];
    model.contact_states(time, state, &mut contacts);
    let contact: f64 = contacts
        .iter()
        .map(|c: &rub_dynamics::ContactState| 0.5 * stiffness * c.penetration.max(0.0).powi(2))
        .sum();
    0.5 * v.dot(&(&form.mass * &v)) + 0.5 * q.dot(&(&form.stiffness * &q)) + contact
}

#[test]
fn energy_on_the_undamped_frictionless_impacting_beam() {
    let system = system(false, 1e-4, 0.0);
    let form = system.coupled().real_form();
    let n = form.n_dofs();
    let stiffness = 1e8;
    let law = elastic_law(stiffness, NormalDamping::Undamped, 1e-3);
    // Rotor at rest on the centre line moving at 0.1 m/s along x (every rotor node; the
    // casing at rest): it reaches the seals after ~1 ms and bounces between them.
    let mut velocity = vec![0.0; n];
    for (idx, pair) in form.pairs.iter().enumerate() {
        if idx < system.rotor().n_dofs() && pair.y_sign > 0.0 {
            velocity[pair.x_plane] = 0.1;
        }
    }
    // 20 ms in 100 legs of 0.2 ms: each leg ends on a step of the method, so the energy
    // is read on its own steps, not on the dense output (whose velocity, the derivative of
    // the cubic Hermite interpolant, is one order less accurate than the steps). The legs
    // restart the algorithmic acceleration from the equations, which the trapezoidal
    // rule's energy balance does not depend on.
    let (legs, leg) = (100, 2e-4);
    let run = |spectral_radius: f64| {
        let rtol = 1e-6;
        let mut beam = model(&system, law, 0.0);
        let mut state = beam.state_from_physical(&vec![0.0; n], &velocity).unwrap();
        let options = IntegratorOptions {
            method: Method::GeneralizedAlpha,
            relative_tolerance: rtol,
            absolute_tolerance: 1e-5 * rtol,
            sample_interval: leg,
            spectral_radius,
            ..IntegratorOptions::default()
        };
        let mut energies = vec![energy(&system, &mut beam, stiffness, (0.0, &state))];
        let mut total = StepStats::default();
        for k in 0..legs {
            let (from, to) = (k as f64 * leg, (k + 1) as f64 * leg);
            let mut sink = States::default();
            let result = integrate(&mut beam, from, &state, to, &options, &mut sink).unwrap();
            state = result.state;
            energies.push(energy(&system, &mut beam, stiffness, (to, &state)));
            total += result.stats;
        }
        (energies, total)
    };
    let check = |stats: StepStats, pinned: (usize, usize, usize, usize, usize)| {
        assert_eq!(
            (
                stats.steps,
                stats.rejections,
                stats.newton_iterations,
                stats.factorisations,
                stats.events
            ),
            pinned,
            "{stats:?}"
        );
    };
    // ρ∞ = 1 is the trapezoidal (midpoint) rule, which conserves ½vᵀMv + ½qᵀKq exactly
    // on a linear system for any step sequence; every step between contact events is
    // linear (δ = |x| − C is linear in a planar motion), and the events end steps 1e-7 h
    // past the kink, so only rounding is left: bound 1e-12 (about 1e5 steps × ε × a
    // condition factor of ~50).
    let (energies, stats) = run(1.0);
    let initial = energies[0];
    let drift = energies
        .iter()
        .map(|e| (e - initial).abs() / initial)
        .fold(0.0, f64::max);
    assert!(drift <= 1e-12, "ρ∞ = 1: energy drift {drift:e}");
    // 40 contact events (onset and loss at both seals) located.
    check(stats, (109347, 5454, 229670, 37590, 40));
    // ρ∞ = 0.8 damps: no gain beyond rounding, and a loss set by the algorithmic damping
    // of the resolved modes, ξ = O((ωh)³), so by the tolerance: measured 3.9e-5 at rtol
    // 1e-6 (1.8e-6 at 1e-8); bound 1e-4.
    let (energies, stats) = run(0.8);
    let initial = energies[0];
    let gain = energies
        .iter()
        .map(|e| (e - initial) / initial)
        .fold(f64::MIN, f64::max);
    let loss = (initial - energies.last().unwrap()) / initial;
    assert!(gain <= 1e-12, "ρ∞ = 0.8: energy gain {gain:e}");
    assert!(
        (1e-6..=1e-4).contains(&loss),
        "ρ∞ = 0.8: energy loss {loss:e}"
    );
    check(stats, (153857, 54288, 416354, 117465, 40));
}

#[test]
fn rubbing_flexible_case_matches_dormand_prince_in_contact_force() {
    let system = system(true, 1e-4, 0.2);
    // The pressed case: the rotor displaced by 1.2 C along x with a forward whirl
    // velocity, stator at rest, both seals pressed and rubbing from the start.
    let run = |method: Method, relative_tolerance: f64, absolute_tolerance: f64| {
        pressed_forces(&system, method, relative_tolerance, absolute_tolerance)
    };
    let (reference, _) = run(Method::DormandPrince, 1e-12, 1e-16);
    let peak = reference
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(peak > 1.0, "the seals carry load: peak N {peak}");
    let (normal, stats) = run(Method::GeneralizedAlpha, 1e-9, 1e-15);
    let worst = normal
        .iter()
        .flatten()
        .zip(reference.iter().flatten())
        .map(|(a, b)| (a - b).abs() / peak)
        .fold(0.0, f64::max);
    // 1e-6 of the peak force (2000 N, the initial 2e-5 m penetration at k_c = 1e8 N/m) is
    // a penetration error of 2e-11 m: rtol 1e-9 / atol 1e-15 m hold the local error of the
    // second-order steps to ~1e-13 m of the 1.2e-4 m displacements, and the 0.2 ms span is
    // a few contact periods. Measured: 2.1e-7 of the peak (DP5 at rtol 1e-12 as the
    // reference).
    assert!(
        worst <= 1e-6,
        "contact force error {worst:e} of the peak {peak} N"
    );
    // Exact Newton (Woodbury on the contact blocks): quadratic convergence, two
    // iterations an attempt (the second one shows convergence), no failed iteration.
    // The error estimate covers the velocities, whose `h³q⁗` estimate differences the
    // accelerations' jumps: on this rubbing beam nearly every step the controller grows
    // is rejected once (7834 rejections in 7967 steps), each rejection with an LU.
    assert_eq!(
        (
            stats.steps,
            stats.rejections,
            stats.newton_iterations,
            stats.factorisations,
            stats.rhs_calls
        ),
        (7967, 7834, 31602, 15669, 31604),
        "{stats:?}"
    );
}
