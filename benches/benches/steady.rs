//! Cost of steady branches of the compliant model (rub-steady): one black-case-a branch
//! over the sweep's whole spin range (target < 50 ms), every branch of black-case-a
//! (seeding included), and every branch of the centred two-bushing study rotor
//! `configs/study/tb-centred.toml` over 4–14 rad/s (target < 1 s), and the same in the
//! exact friction limit (`rub_steady::trace_exact_branches`, target < 1 s). Each point
//! includes its Newton corrector, tangent, eigenvalues and least-damped mode shape.
//! Run with `cargo bench -p rubsim-benches --bench steady`.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rub_analytic::{ContactLaw as AnalyticLaw, RubModel};
use rub_dynamics::ContactLaw;
use rub_steady::{
    orbit_state, rolling_forces, solve_steady, trace_branch, trace_branches, trace_exact_branches,
    BranchRequest, Seed, SlipScaling, SteadyModel,
};

/// The case's system and contact laws as `rubsim branches` builds them (v_ε at Ω_min).
fn case(name: &str, spin_min: f64) -> (rub_model::System, Vec<ContactLaw>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs")
        .join(name);
    let case = rub_config::load_case(&path).expect("reference config");
    let scales = rub_config::dynamics::model_scales(&case).expect("scales");
    let stiffness = case
        .contact_law
        .stiffness
        .unwrap_or(scales.contact_stiffness());
    let laws = case
        .system
        .contacts()
        .iter()
        .map(|c| {
            case.contact_law
                .build(spin_min, c.radius, stiffness, scales.alpha())
                .expect("law")
        })
        .collect();
    (case.system, laws)
}

fn steady(criterion: &mut Criterion) {
    let mut group = criterion.benchmark_group("steady");
    group
        .measurement_time(Duration::from_secs(5))
        .sample_size(10);
    let (system, laws) = case("black-case-a.toml", 0.018);
    let mut model = SteadyModel::new(&system, laws.clone(), SlipScaling::Fixed).unwrap();
    let stiffness = rub_analytic::reference::BLACK_CASE_A_CONTACT_STIFFNESS;
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness }).unwrap();
    let forces = rolling_forces(&analytic, 0.025, &[0.0]).unwrap();
    let start = orbit_state(&analytic, &model, &forces, 0.025).unwrap();
    let seed = solve_steady(&mut model, &start, -forces.backward_precession, 0.025).unwrap();
    group.bench_function("black-case-a whirl branch 0.018-0.036", |b| {
        b.iter(|| {
            let branch = trace_branch(
                &mut model,
                Seed::Whirl { phases: vec![0.0] },
                black_box(&seed),
                (0.018, 0.036),
                5000,
            )
            .unwrap();
            black_box(branch.points.len())
        })
    });
    let request = BranchRequest {
        spin_range: (0.018, 0.036),
        precession_range: (0.2, 4.0),
        precession_points: 400,
        phase_points: 8,
        whirl_phases: vec![vec![0.0]],
        max_points: 5000,
    };
    group.bench_function("black-case-a all branches with seeding", |b| {
        b.iter(|| {
            let report =
                trace_branches(&system, &laws, SlipScaling::Fixed, black_box(&request)).unwrap();
            black_box(report.branches.len())
        })
    });
    let (system, laws) = case("study/tb-centred.toml", 4.0);
    let request = BranchRequest {
        spin_range: (4.0, 14.0),
        precession_range: (50.0, 1500.0),
        precession_points: 600,
        phase_points: 16,
        whirl_phases: vec![vec![0.0, 0.0], vec![0.0, std::f64::consts::PI]],
        max_points: 5000,
    };
    group.bench_function("two-bushing study centred all branches 4-14", |b| {
        b.iter(|| {
            let report =
                trace_branches(&system, &laws, SlipScaling::Fixed, black_box(&request)).unwrap();
            black_box(report.branches.len())
        })
    });
    group.bench_function("two-bushing study centred exact-limit branches 4-14", |b| {
        b.iter(|| {
            let exact = trace_exact_branches(&system, &laws, black_box(&request)).unwrap();
            black_box(exact.report.branches.len())
        })
    });
    group.finish();
}

criterion_group!(benches, steady);
criterion_main!(benches);
