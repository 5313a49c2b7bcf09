//! Cost of the analytic region solver on the two-bushing rigid rotor (physics.md §2.2):
//! a μ × W whirl map of 10⁵ precession points × 2 phase cases (target < 100 ms on
//! one core), one contact-receptance evaluation, and one contact-force solve reusing
//! the receptance (the per-phase-case cost of the map).
//! Run with `cargo bench -p rubsim-benches --bench regions`.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use num_complex::Complex64;
use rub_analytic::reference::TwoBushingRotor;
use rub_analytic::{
    friction_precession_map, ContactLaw, FrictionPrecessionMapRequest, RubModel, SpinRule,
};

fn two_bushing_model() -> RubModel {
    let rotor = TwoBushingRotor::centred_example();
    RubModel::new(
        &rotor.system().expect("reference system"),
        ContactLaw::Rigid,
    )
    .expect("valid model")
}

fn regions(criterion: &mut Criterion) {
    let model = two_bushing_model();
    let request = FrictionPrecessionMapRequest {
        friction_coefficients: (1..=50).map(|idx| 0.02 * idx as f64).collect(),
        min_backward_precession: 1.0,
        max_backward_precession: 1000.0,
        points: 100_000,
        phase_cases: vec![vec![0.0, 0.0], vec![0.0, PI]],
        whip: None,
    };
    let mut group = criterion.benchmark_group("regions");
    group
        .measurement_time(Duration::from_secs(3))
        .sample_size(10);
    group.bench_function("mu_w_map_1e5_points_x_2_phases", |bencher| {
        bencher
            .iter(|| friction_precession_map(black_box(&model), black_box(&request)).expect("map"))
    });
    group.finish();

    let receptance = model.receptance();
    let mut workspace = receptance.workspace();
    let mut buffer = vec![Complex64::new(0.0, 0.0); 4];
    criterion.bench_function("receptance_evaluation_two_bushing", |bencher| {
        bencher.iter(|| {
            receptance
                .evaluate(
                    black_box(-250.0),
                    black_box(2.5),
                    &mut workspace,
                    &mut buffer,
                )
                .expect("regular");
            black_box(buffer[0])
        })
    });

    let mut kernel_workspace = model.workspace();
    criterion.bench_function(
        "contact_force_solve_cached_receptance_two_bushing",
        |bencher| {
            bencher.iter(|| {
                let forces = model
                    .solve_forces(
                        black_box(250.0),
                        SpinRule::RollingAt(0),
                        &[0.0, PI],
                        &mut kernel_workspace,
                    )
                    .expect("regular");
                black_box(forces.normal_force[0])
            })
        },
    );
}

criterion_group!(benches, regions);
criterion_main!(benches);
