//! Reference models shared by the integration tests: black-case-a and the centred
//! two-bushing rotor with the contact laws of their configs (`configs/*.toml`).
#![allow(dead_code)]

use num_complex::Complex64;
use rub_analytic::reference::{
    single_contact_system, TwoBushingRotor, BLACK_CASE_A, BLACK_CASE_A_CONTACT_ALPHA,
    BLACK_CASE_A_CONTACT_STIFFNESS,
};
use rub_analytic::{
    whip_solutions, whirl_scan, ContactLaw as AnalyticLaw, RubModel, WhipRequest, WhipSolution,
    WhipSpin, WhirlRequest,
};
use rub_dynamics::{
    ContactLaw, FrictionLaw, IntegratorOptions, Method, NormalDamping, NormalLaw, Reduction,
    SimulationSettings, Unbalance,
};
use rub_model::{ContactStation, System};
use rub_steady::{
    orbit_state, solve_steady, trace_branches, BranchReport, BranchRequest, PeriodicOptions,
    SlipScaling, SteadyModel, SteadySolution, DEFAULT_STEPS_PER_PERIOD,
};

/// `configs/black-case-a.toml`: k_c = 400 (100 max(k_r, k_s)), α = 1 s/m, tanh friction,
/// v_ε = 1e-3 ΩR.
pub fn black_case_a() -> (System, Vec<ContactLaw>, SlipScaling) {
    let system = single_contact_system(&BLACK_CASE_A).unwrap();
    (
        system,
        vec![law(
            BLACK_CASE_A_CONTACT_STIFFNESS,
            BLACK_CASE_A_CONTACT_ALPHA,
        )],
        SlipScaling::RelativeToSpin { fraction: 1e-3 },
    )
}

/// A linear contact spring with fixed α and tanh friction (its `v_ε` set by the scaling).
pub fn law(stiffness: f64, alpha: f64) -> ContactLaw {
    tanh_law(stiffness, alpha, 1.0)
}

/// A linear contact spring with fixed α and tanh friction of slip scale `v_ε` (m/s).
pub fn tanh_law(stiffness: f64, alpha: f64, slip_scale: f64) -> ContactLaw {
    ContactLaw::new(
        NormalLaw {
            stiffness,
            exponent: 1.0,
            damping: NormalDamping::FixedAlpha { alpha },
        },
        FrictionLaw::Tanh { slip_scale },
    )
    .unwrap()
}

/// The real eigenvalue of least modulus: on tb-centred's rolling whirl, the relative
/// contact phase's (cylindrical against conical); every other eigenvalue has `|λ| > 9`
/// 1/s there (rotor–housing modes, and contact modes far beyond).
pub fn phase_eigenvalue(values: &[num_complex::Complex64]) -> f64 {
    values
        .iter()
        .filter(|v| v.im.abs() <= 1e-9 * v.norm().max(1.0))
        .min_by(|a, b| a.norm().total_cmp(&b.norm()))
        .expect("a real eigenvalue")
        .re
}

/// A branch request for black-case-a over `spin_range` (rad/s; the sweep's range of
/// configs/black-case-a.toml is [0.018, 0.036]): W in [0.2, 4.0] on 400 points, 8 phases,
/// the single contact's whirl, 3000 points a branch.
pub fn black_request(spin_range: (f64, f64)) -> BranchRequest {
    BranchRequest {
        spin_range,
        precession_range: (0.2, 4.0),
        precession_points: 400,
        phase_points: 8,
        whirl_phases: vec![vec![0.0]],
        max_points: 3000,
    }
}

/// Continuation settings of the small constructed problems (the S-curve, the pitchfork,
/// the line with a range edge): unit scales of the `size` unknowns and of the parameter,
/// `parameter_range` and the largest step `max_step` given; start step 0.05, smallest step
/// 1e-9, 1000 points, Newton to 1e-12 in at most 8 iterations, turns up to 0.3.
pub fn unit_settings(
    size: usize,
    parameter_range: (f64, f64),
    max_step: f64,
) -> rub_steady::ContinuationSettings {
    rub_steady::ContinuationSettings {
        unknown_scales: vec![1.0; size],
        parameter_scale: 1.0,
        parameter_range,
        initial_step: 0.05,
        min_step: 1e-9,
        max_step,
        max_points: 1000,
        tolerance: 1e-12,
        max_iterations: 8,
        max_turn: 0.3,
    }
}

/// Integrator settings for a run from 0 to `end_time` (s) sampled every `sample_interval`
/// (s): DP5 at rtol 1e-11, atol 1e-18 (far below the 1e-11 … 1e-9 departures of a
/// perturbed orbit the tests measure), at most 5e7 steps.
pub fn tight_settings(end_time: f64, sample_interval: f64) -> rub_dynamics::SimulationSettings {
    rub_dynamics::SimulationSettings {
        start_time: 0.0,
        end_time,
        integrator: rub_dynamics::IntegratorOptions {
            method: rub_dynamics::Method::DormandPrince,
            relative_tolerance: 1e-11,
            absolute_tolerance: 1e-18,
            sample_interval,
            max_steps: 50_000_000,
            ..rub_dynamics::IntegratorOptions::default()
        },
    }
}

/// Integrator settings for a run from 0 to `end_time` (s) sampled every `sample_interval`
/// (s): DP5 at rtol 1e-11, atol 1e-13, the default step limit.
pub fn dormand_prince_settings(end_time: f64, sample_interval: f64) -> SimulationSettings {
    SimulationSettings {
        start_time: 0.0,
        end_time,
        integrator: IntegratorOptions {
            method: Method::DormandPrince,
            relative_tolerance: 1e-11,
            absolute_tolerance: 1e-13,
            sample_interval,
            ..IntegratorOptions::default()
        },
    }
}

/// Shooting options with the given contact laws, slip scaling, unbalances and gravity
/// (m/s²): the full state and the default steps a period.
pub fn periodic_options(
    laws: Vec<ContactLaw>,
    slip: SlipScaling,
    unbalances: Vec<Unbalance>,
    gravity: [f64; 2],
) -> PeriodicOptions {
    PeriodicOptions {
        contact_laws: laws,
        slip,
        unbalances,
        gravity,
        reduction: Reduction::Full,
        steps_per_period: DEFAULT_STEPS_PER_PERIOD,
    }
}

/// `max_i |state_i − reference_i| / max_i |reference_i|`.
pub fn relative_state_error(state: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    state
        .iter()
        .zip(reference)
        .fold(0.0_f64, |a, (p, c)| a.max((p - c).abs()))
        / scale
}

/// The multipliers `e^{λT}` of the eigenvalues `λ` over the period `T`.
pub fn multipliers_over(eigenvalues: &[Complex64], period: f64) -> Vec<Complex64> {
    eigenvalues
        .iter()
        .map(|lambda| (lambda * period).exp())
        .collect()
}

/// black-case-a's contact between two point masses: R = 50, C = 1, μ = 0.3, both
/// stations at 0.
pub fn black_contact() -> ContactStation {
    ContactStation {
        name: "contact".into(),
        rotor_station: 0.0,
        stator_station: 0.0,
        radius: 50.0,
        clearance: 1.0,
        friction_coefficient: 0.3,
    }
}

/// Pairs each expected multiplier with the nearest computed one not yet taken and
/// returns the largest `|μ − μ_expected| / max(1, |μ_expected|)`.
pub fn largest_mismatch(computed: &[Complex64], expected: &[Complex64]) -> f64 {
    assert_eq!(computed.len(), expected.len());
    let mut left: Vec<Complex64> = computed.to_vec();
    let mut worst = 0.0_f64;
    for value in expected {
        let (idx, distance) = left
            .iter()
            .enumerate()
            .map(|(i, m)| (i, (m - value).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        left.remove(idx);
        worst = worst.max(distance / value.norm().max(1.0));
    }
    worst
}

/// The centred two-bushing rotor with k_c = 100 × the housing spring (1e7 N/m),
/// α = 1/(C ω_p)-like 10 s/m, v_ε = 1e-3 ΩR.
pub fn two_bushing() -> (System, Vec<ContactLaw>, SlipScaling) {
    let rotor = TwoBushingRotor::centred_example();
    let system = rotor.system().unwrap();
    (
        system,
        vec![law(1.0e7, 10.0), law(1.0e7, 10.0)],
        SlipScaling::RelativeToSpin { fraction: 1e-3 },
    )
}

/// `configs/study/tb-centred.toml`: the anemometer-like two-bushing rotor of
/// docs/study.md, k_c = 2e7 N/m, α = 50 s/m, tanh friction, v_ε = 1e-3 ΩR.
pub fn study_centred() -> (System, Vec<ContactLaw>, SlipScaling) {
    let rotor = study_centred_rotor();
    (
        rotor.system().unwrap(),
        vec![law(2.0e7, 50.0), law(2.0e7, 50.0)],
        SlipScaling::RelativeToSpin { fraction: 1e-3 },
    )
}

/// The rotor of `configs/study/tb-centred.toml`.
pub fn study_centred_rotor() -> TwoBushingRotor {
    use rub_analytic::reference::HousingSupport;
    TwoBushingRotor {
        rotor_mass: 0.1,
        rotor_transverse_inertia: 1.0e-4,
        rotor_polar_inertia: 2.0e-4,
        rotor_cg_station: 0.02,
        housing_mass: 0.3,
        housing_transverse_inertia: 1.0e-4,
        housing_cg_station: 0.02,
        supports: vec![
            HousingSupport {
                station: 0.0,
                stiffness: 1.0e5,
                damping: 5.0,
            },
            HousingSupport {
                station: 0.04,
                stiffness: 1.0e5,
                damping: 5.0,
            },
        ],
        bushing_stations: [0.0, 0.04],
        radius: 2.0e-3,
        clearance: 25.0e-6,
        friction_coefficient: 0.2,
    }
}

/// The compliant whirl band of black-case-a: `(Ω_lo, Ω_hi)` of the linearly compliant
/// analytic solver (k_c = 400), i.e. `W|d(W)|/R` at the band edges.
pub fn black_compliant_window() -> (f64, f64) {
    let (system, _, _) = black_case_a();
    let model = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    let scan = whirl_scan(
        &model,
        &WhirlRequest {
            min_backward_precession: 0.5,
            max_backward_precession: 2.0,
            points: 400,
            phases: vec![0.0],
        },
    )
    .unwrap();
    let band = scan.scan().unwrap().bands[0];
    (band.lower.spin, band.upper.spin)
}

/// The whip solutions of black-case-a's rigid analytic model at their onset spins, W in
/// [0.2, 4.0] (its three roots).
pub fn black_rigid_whip() -> Vec<WhipSolution> {
    let (system, _, _) = black_case_a();
    let model = RubModel::new(&system, AnalyticLaw::Rigid).unwrap();
    whip_solutions(
        &model,
        &WhipRequest {
            min_backward_precession: 0.2,
            max_backward_precession: 4.0,
            precession_points: 400,
            phase_points: 8,
            spin: WhipSpin::Onset,
        },
    )
    .unwrap()
    .solutions
}

/// Black-case-a's steady model and its rolling whirl at `spin`, solved from the linearly
/// compliant analytic solution (k_c = 400).
pub fn black_whirl(spin: f64) -> (SteadyModel, SteadySolution) {
    let (system, laws, slip) = black_case_a();
    let mut model = SteadyModel::new(&system, laws, slip).unwrap();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    let forces = rub_steady::rolling_forces(&analytic, spin, &[0.0]).unwrap();
    let start = orbit_state(&analytic, &model, &forces, spin).unwrap();
    let whirl = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
    (model, whirl)
}

/// The branches of the centred two-bushing rotor ([`study_centred`]) over `spin_range`,
/// seeded by its in-phase whirl, W in `precession_range` on 200 points, 16 phases.
pub fn study_centred_branches(
    spin_range: (f64, f64),
    precession_range: (f64, f64),
) -> BranchReport {
    let (system, laws, slip) = study_centred();
    trace_branches(
        &system,
        &laws,
        slip,
        &BranchRequest {
            spin_range,
            precession_range,
            precession_points: 200,
            phase_points: 16,
            whirl_phases: vec![vec![0.0, 0.0]],
            max_points: 2000,
        },
    )
    .unwrap()
}

/// `whirl`'s state moved along the real part of the rotating-frame eigenvector of `pair`,
/// by `amplitude` times the state's largest component (the eigenvector scaled to a largest
/// entry of 1): the start a test integrates to watch that mode grow or decay.
pub fn perturbed_along(
    model: &mut SteadyModel,
    whirl: &SteadySolution,
    spin: f64,
    pair: num_complex::Complex64,
    amplitude: f64,
) -> Vec<f64> {
    let matrix = model
        .rotating_jacobian(&whirl.state, whirl.precession, spin)
        .unwrap();
    let vector = rub_steady::eigenvector(&matrix, pair).unwrap();
    let largest = vector.iter().fold(0.0_f64, |a, v| a.max(v.norm()));
    let size = whirl.state.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    whirl
        .state
        .iter()
        .zip(vector.iter())
        .map(|(y, v)| y + amplitude * size * v.re / largest)
        .collect()
}

/// tb-overhung's rotor (tb-centred's with the centre of mass at 0.06 m) and its
/// regularised steady solution nearest `spin` on a near-conical branch (the second
/// bushing's phase beyond 150°), traced with `laws` over `range` (rad/s).
pub fn overhung_conical_solution(
    laws: &[ContactLaw],
    range: (f64, f64),
    spin: f64,
) -> (TwoBushingRotor, System, SteadySolution) {
    let mut rotor = study_centred_rotor();
    rotor.rotor_cg_station = 0.06;
    let system = rotor.system().unwrap();
    let request = BranchRequest::for_system(&system, range, None, 400, 24).unwrap();
    let report = trace_branches(&system, laws, SlipScaling::Fixed, &request).unwrap();
    let near_conical = report
        .branches
        .iter()
        .flat_map(|b| b.points.iter())
        .filter(|p| p.solution.contacts[1].phase.abs() > 150f64.to_radians());
    let solution = rub_steady::nearest_in_spin(near_conical, spin)
        .unwrap_or_else(|| panic!("no near-conical steady solution near {spin} rad/s"))
        .solution
        .clone();
    (rotor, system, solution)
}

/// `(t, |d_j|, v_j)` per sample: the contact radii (m) and slips (m/s) of a run.
#[derive(Default)]
pub struct ContactRecord {
    pub samples: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

impl rub_dynamics::Observer for ContactRecord {
    fn on_sample(&mut self, sample: &rub_dynamics::Sample<'_>) {
        let radii = sample
            .contacts
            .iter()
            .map(|c| c.displacement.norm())
            .collect();
        let slips = sample.contacts.iter().map(|c| c.slip_velocity).collect();
        self.samples.push((sample.time, radii, slips));
    }
}

/// Largest distance from a constrained eigenvalue to the nearest compliant one, relative
/// to `max(|λ|, 1)`.
pub fn eigenvalue_error(
    rigid: &[num_complex::Complex64],
    compliant: &[num_complex::Complex64],
) -> f64 {
    rigid
        .iter()
        .map(|l| {
            compliant
                .iter()
                .map(|m| (m - l).norm())
                .fold(f64::INFINITY, f64::min)
                / l.norm().max(1.0)
        })
        .fold(0.0, f64::max)
}

/// The rotating-frame eigenvector of the real eigenvalue `growth` of `solution`, turned
/// real (its largest entry's phase removed): `(components, largest |entry|)`, so a test
/// perturbs along `component / largest`.
pub fn real_eigenvector(
    model: &mut SteadyModel,
    solution: &SteadySolution,
    spin: f64,
    growth: num_complex::Complex64,
) -> (Vec<f64>, f64) {
    let matrix = model
        .rotating_jacobian(&solution.state, solution.precession, spin)
        .unwrap();
    let vector = rub_steady::eigenvector(&matrix, growth).unwrap();
    let largest = vector.iter().fold(0.0_f64, |a, v| a.max(v.norm()));
    let pivot = vector
        .iter()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    let unit = pivot.conj() / pivot.norm();
    (vector.iter().map(|v| (v * unit).re).collect(), largest)
}
