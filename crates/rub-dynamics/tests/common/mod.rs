//! Reference problems shared by the integration tests: each builder returns the model,
//! the initial state and the exact answer it must reproduce.

#![allow(dead_code)]

pub mod beam;
pub mod smooth;

use num_complex::Complex64;
use rub_analytic::reference::{self, BLACK_CASE_A};
use rub_dynamics::{
    analyse, circular_orbit_state, simulate, ContactLaw, DriveTorque, EnergyBalance,
    EquationsOfMotion, FreeSpin, FreeSpinOptions, FrictionLaw, IntegratorOptions, Method,
    ModelOptions, NormalDamping, NormalLaw, OdeSystem, Recorder, Reduction, RunAnalysis,
    SimulationReport, SimulationSettings, SolverKind, SpinProfile,
};
use rub_model::System;

/// Black's reference case A (physics.md §2.1), nondimensional: the one definition of
/// rub-analytic's reference problems, with its simulations' contact law.
pub const ROTOR_MASS: f64 = BLACK_CASE_A.rotor_mass;
pub const ROTOR_STIFFNESS: f64 = BLACK_CASE_A.rotor_stiffness;
pub const ROTOR_DAMPING: f64 = BLACK_CASE_A.rotor_damping;
pub const STATOR_MASS: f64 = BLACK_CASE_A.stator_mass;
pub const STATOR_STIFFNESS: f64 = BLACK_CASE_A.stator_stiffness;
pub const STATOR_DAMPING: f64 = BLACK_CASE_A.stator_damping;
pub const FRICTION: f64 = BLACK_CASE_A.friction_coefficient;
pub const CLEARANCE: f64 = BLACK_CASE_A.clearance;
pub const RADIUS: f64 = BLACK_CASE_A.radius;
/// `k_c = 100 · max(k_r, k_s)` (physics.md §3).
pub const CONTACT_STIFFNESS: f64 = reference::BLACK_CASE_A_CONTACT_STIFFNESS;
/// Fixed `α` (s/m) of the continuous-rub damping rule.
pub const CONTACT_ALPHA: f64 = reference::BLACK_CASE_A_CONTACT_ALPHA;
/// Whirl band edges: the positive real roots of `P(W)` (physics.md §2.1).
pub const WHIP_ROOT: f64 = reference::BLACK_CASE_A_WHIP_ROOTS[1];
pub const LOWER_ROOT: f64 = reference::BLACK_CASE_A_WHIP_ROOTS[0];

/// The black-case-a system.
pub fn black_case_a_system() -> System {
    reference::single_contact_system(&BLACK_CASE_A).unwrap()
}

/// The contact law `k δⁿ` of `stiffness` and `exponent` with `damping` and `friction`.
pub fn penalty_law(
    stiffness: f64,
    exponent: f64,
    damping: NormalDamping,
    friction: FrictionLaw,
) -> ContactLaw {
    let normal = NormalLaw {
        stiffness,
        exponent,
        damping,
    };
    ContactLaw::new(normal, friction).unwrap()
}

/// The contact law of the black-case-a runs with the given friction law.
pub fn black_contact_law(friction: FrictionLaw) -> ContactLaw {
    let damping = NormalDamping::FixedAlpha {
        alpha: CONTACT_ALPHA,
    };
    penalty_law(CONTACT_STIFFNESS, 1.0, damping, friction)
}

/// Tanh friction whose slip scale is `slip_fraction` of black-case-a's surface speed `ΩR`.
pub fn tanh_friction(slip_fraction: f64, spin: f64) -> FrictionLaw {
    FrictionLaw::Tanh {
        slip_scale: slip_fraction * spin * RADIUS,
    }
}

/// The equations of motion of `system` at constant `spin`, one law per contact station,
/// no unbalance or gravity, in the coordinates of `reduction`.
pub fn constant_spin_model(
    system: &System,
    contact_laws: Vec<ContactLaw>,
    spin: f64,
    reduction: Reduction,
) -> EquationsOfMotion {
    let options = ModelOptions {
        contact_laws,
        unbalances: vec![],
        gravity: [0.0, 0.0],
        spin: SpinProfile::Constant { spin },
        reduction,
    };
    EquationsOfMotion::new(system, &options).unwrap()
}

/// Equations of motion of black-case-a at constant spin.
pub fn black_case_a(spin: f64, friction: FrictionLaw) -> EquationsOfMotion {
    let laws = vec![black_contact_law(friction)];
    constant_spin_model(&black_case_a_system(), laws, spin, Reduction::Full)
}

/// `lateral` (equations of motion of black-case-a) with a free spin of polar inertia
/// `inertia` driven by `drive` for the whole run, with no bearing drag.
pub fn free_black_case_a(lateral: EquationsOfMotion, inertia: f64, drive: DriveTorque) -> FreeSpin {
    let options = FreeSpinOptions {
        polar_inertia: inertia,
        drive,
        drive_end_time: None,
        bearing_damping: 0.0,
    };
    FreeSpin::new(&black_case_a_system(), lateral, options).unwrap()
}

/// Asserts that the recorded spins are the integral of the recorded torque,
/// `Ω(t_k) − Ω(0) = ∫₀^{t_k} T dt/I_p` at every other sample, to 1e-6 of the run's speed
/// change, by Simpson's rule on sample pairs (`torque(k)` the total torque at sample `k`,
/// the samples equally spaced).
pub fn assert_spin_integrates_torque(
    (times, spins): (&[f64], &[f64]),
    torque: impl Fn(usize) -> f64,
    inertia: f64,
) {
    let total = (spins[spins.len() - 1] - spins[0]).abs();
    let h = times[1] - times[0];
    let mut integral = 0.0;
    let mut k = 2;
    while k < spins.len() {
        integral += h / 3.0 * (torque(k - 2) + 4.0 * torque(k - 1) + torque(k)) / inertia;
        let change = spins[k] - spins[0];
        assert!(
            (change - integral).abs() <= 1e-6 * total,
            "t = {}: ΔΩ = {change}, ∫T/I_p = {integral} (run change {total})",
            times[k]
        );
        k += 2;
    }
}

/// The analytic Jacobian of `model` at `(0, state)` (which it must have) and the central
/// differences of its right-hand side, column `col` differenced with the step `step(col)`:
/// `(J, D)`, both row-major.
pub fn jacobian_and_differences<S: OdeSystem>(
    model: &mut S,
    state: &[f64],
    step: impl Fn(usize) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let dim = model.dimension();
    let mut jacobian = vec![0.0; dim * dim];
    assert!(model.jacobian(0.0, state, &mut jacobian));
    let mut differences = vec![0.0; dim * dim];
    let (mut plus, mut minus) = (vec![0.0; dim], vec![0.0; dim]);
    for col in 0..dim {
        let step = step(col);
        let mut shifted = state.to_vec();
        shifted[col] += step;
        model.rhs(0.0, &shifted, &mut plus);
        shifted[col] -= 2.0 * step;
        model.rhs(0.0, &shifted, &mut minus);
        for row in 0..dim {
            differences[row * dim + col] = (plus[row] - minus[row]) / (2.0 * step);
        }
    }
    (jacobian, differences)
}

/// Asserts that the energy balance closes: `|residual| < bound · scale` (`what` names the
/// run in the message).
pub fn assert_balance_closes(energy: &EnergyBalance, bound: f64, what: &str) {
    assert!(
        energy.residual.abs() < bound * energy.scale,
        "{what}: residual {} of scale {}: {energy:?}",
        energy.residual,
        energy.scale
    );
}

/// Direct dynamic stiffness `D(ω) = k − mω² + icω`.
pub fn dynamic_stiffness(stiffness: f64, mass: f64, damping: f64, precession: f64) -> Complex64 {
    Complex64::new(
        stiffness - mass * precession * precession,
        damping * precession,
    )
}

/// The steady compliant rolling whirl of black-case-a (physics.md §2.2, compliant):
/// `−N + iF_t = |d| G(ω)`, `G = D_rD_s/(D_r + D_s)`, `ω = −ΩR/|d|`, `|d| = C + N/k_c`
/// (the contact's damping does nothing on a circle, `δ̇ = 0`), by fixed-point iteration:
/// `(|d|, N, F_t)`.
pub fn compliant_rolling(spin: f64) -> (f64, f64, f64) {
    let mut distance = CLEARANCE;
    let mut force = Complex64::new(0.0, 0.0);
    for _ in 0..200 {
        let precession = -spin * RADIUS / distance;
        let rotor = dynamic_stiffness(ROTOR_STIFFNESS, ROTOR_MASS, ROTOR_DAMPING, precession);
        let stator = dynamic_stiffness(STATOR_STIFFNESS, STATOR_MASS, STATOR_DAMPING, precession);
        force = distance * rotor * stator / (rotor + stator);
        distance = CLEARANCE + (-force.re) / CONTACT_STIFFNESS;
    }
    (distance, -force.re, force.im)
}

/// Rigid-contact backward rolling orbit at backward precession `W` (physics.md §2.1):
/// `z_r = C D_s/(D_r + D_s)`, `z_s = −C D_r/(D_r + D_s)`, `ż = iωz`, `ω = −W`.
pub fn black_rolling_state(model: &EquationsOfMotion, backward_precession: f64) -> Vec<f64> {
    let precession = -backward_precession;
    let rotor = dynamic_stiffness(ROTOR_STIFFNESS, ROTOR_MASS, ROTOR_DAMPING, precession);
    let stator = dynamic_stiffness(STATOR_STIFFNESS, STATOR_MASS, STATOR_DAMPING, precession);
    let rotor_amplitude = CLEARANCE * stator / (rotor + stator);
    let stator_amplitude = -CLEARANCE * rotor / (rotor + stator);
    let (displacement, velocity) = circular_orbit_state(
        4,
        &[(0, 1), (2, 3)],
        &[rotor_amplitude, stator_amplitude],
        precession,
    );
    model.state_from_physical(&displacement, &velocity).unwrap()
}

/// `P(W)` of physics.md §2.1 for black-case-a.
pub fn black_polynomial(backward_precession: f64) -> f64 {
    let w = backward_precession;
    let a_r = ROTOR_STIFFNESS - ROTOR_MASS * w * w;
    let a_s = STATOR_STIFFNESS - STATOR_MASS * w * w;
    (a_r * a_r + ROTOR_DAMPING * ROTOR_DAMPING * w * w) * (FRICTION * a_s + STATOR_DAMPING * w)
        + (a_s * a_s + STATOR_DAMPING * STATOR_DAMPING * w * w)
            * (FRICTION * a_r + ROTOR_DAMPING * w)
}

/// A root of `f` in `[low, high]` by bisection (f changes sign there), to `1e-14` abs.
pub fn bisect(mut low: f64, mut high: f64, f: impl Fn(f64) -> f64) -> f64 {
    let mut value_low = f(low);
    assert!(
        value_low * f(high) <= 0.0,
        "no sign change in [{low}, {high}]"
    );
    while high - low > 1e-14 * high.abs().max(1.0) {
        let mid = 0.5 * (low + high);
        let value = f(mid);
        if (value < 0.0) == (value_low < 0.0) {
            low = mid;
            value_low = value;
        } else {
            high = mid;
        }
    }
    0.5 * (low + high)
}

/// The integrator `method` at the given tolerances, a sample every `sample_interval`.
pub fn sampled(
    method: Method,
    relative_tolerance: f64,
    absolute_tolerance: f64,
    sample_interval: f64,
) -> IntegratorOptions {
    IntegratorOptions {
        method,
        relative_tolerance,
        absolute_tolerance,
        sample_interval,
        ..IntegratorOptions::default()
    }
}

/// A run over `[0, end_time]` with `integrator`.
pub fn run_to(end_time: f64, integrator: IntegratorOptions) -> SimulationSettings {
    SimulationSettings {
        start_time: 0.0,
        end_time,
        integrator,
    }
}

/// Simulates `model` from `state` over `[0, end_time]` with `integrator`, recording every
/// sample and the physical coordinates `coordinates`, and analyses the window
/// `[window_start, end_time]`.
pub fn simulate_window(
    model: &mut EquationsOfMotion,
    state: &[f64],
    integrator: IntegratorOptions,
    coordinates: Vec<usize>,
    (window_start, end_time): (f64, f64),
) -> (RunAnalysis, SimulationReport) {
    let mut recorder = Recorder::new(1, coordinates);
    let report = simulate(model, state, &run_to(end_time, integrator), &mut recorder).unwrap();
    let analysis = analyse(
        &recorder,
        model.contact_geometries(),
        model.contact_laws(),
        window_start,
        end_time,
    )
    .unwrap();
    (analysis, report)
}

/// The integrators every reference problem runs with: the explicit
/// Dormand–Prince 5(4), the linearly implicit RODAS4 and the variable-order BDF.
pub const INTEGRATORS: [Method; 3] = [Method::DormandPrince, Method::Rodas, Method::Bdf];

/// Asserts the exact work of a deterministic run (a `StepStats`, or a list of them)
/// against its reviewed snapshot, `snapshots/<module>__<name>.snap` beside the test file.
/// `guards` is the line saying what the count guards; it heads the snapshot file. A change
/// of method, step control, Jacobian reuse or rounding shows as a changed count: the test
/// fails with the diff (CI writes nothing); `INSTA_UPDATE=always` rewrites the file, to
/// review in the diff and commit with the change.
// Unused by the executables whose tests pin no work (tests/allocations.rs).
#[allow(unused_macros)]
macro_rules! assert_work {
    ($name:expr, $guards:expr, $work:expr $(,)?) => {
        insta::with_settings!({ description => $guards, omit_expression => true }, {
            insta::assert_debug_snapshot!($name, $work);
        })
    };
}
#[allow(unused_imports)]
pub(crate) use assert_work;

/// The solver that runs `method` when it is not the automatic mode.
pub fn solver_of(method: Method) -> SolverKind {
    match method {
        Method::DormandPrince => SolverKind::DormandPrince,
        Method::Rodas => SolverKind::Rodas,
        Method::Bdf => SolverKind::Bdf,
        Method::GeneralizedAlpha => SolverKind::GeneralizedAlpha,
        Method::Radau => SolverKind::Radau,
        Method::Automatic => panic!("the automatic mode chooses at run time"),
    }
}
