//! Criterion benches of the time integrator on black-case-a (PHYSICS.md §2.1, compliant
//! contact k_c = 400, tanh friction v_ε = 1e-3·ΩR): one right-hand-side evaluation, and one
//! simulated time unit in whirl (Ω = 0.025) and in whip (Ω = 0.035) from a settled state,
//! with DP5(4) at rtol 1e-8. Run: `cargo bench -p rubsim-benches --bench dynamics`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use num_complex::Complex64;
use rub_dynamics::{
    circular_orbit_state, simulate, ContactLaw, EquationsOfMotion, FrictionLaw, IntegratorOptions,
    Method, ModelOptions, NormalDamping, NormalLaw, NullObserver, OdeSystem, Reduction,
    SimulationSettings, SpinProfile,
};
use rub_model::{Body, ContactStation, Support, System};

const RADIUS: f64 = 50.0;

fn black_case_a(spin: f64) -> EquationsOfMotion {
    let mut rotor = Body::point_mass("rotor", 1.0).unwrap();
    rotor
        .add_support(0.0, Support::isotropic(1.0, 0.02))
        .unwrap();
    let mut stator = Body::point_mass("stator", 1.0).unwrap();
    stator
        .add_support(0.0, Support::isotropic(4.0, 0.08))
        .unwrap();
    let system = System::new(
        rotor,
        stator,
        vec![],
        vec![ContactStation {
            name: "rub".into(),
            rotor_station: 0.0,
            stator_station: 0.0,
            radius: RADIUS,
            clearance: 1.0,
            friction_coefficient: 0.3,
        }],
    )
    .unwrap();
    let law = ContactLaw::new(
        NormalLaw {
            stiffness: 400.0,
            exponent: 1.0,
            damping: NormalDamping::FixedAlpha { alpha: 1.0 },
        },
        FrictionLaw::Tanh {
            slip_scale: 1e-3 * spin * RADIUS,
        },
    )
    .unwrap();
    EquationsOfMotion::new(
        &system,
        &ModelOptions {
            contact_laws: vec![law],
            unbalances: vec![],
            gravity: [0.0, 0.0],
            spin: SpinProfile::Constant { spin },
            reduction: Reduction::Full,
        },
    )
    .unwrap()
}

/// Rigid-contact rolling orbit at backward precession `w`.
fn rolling_state(model: &EquationsOfMotion, w: f64) -> Vec<f64> {
    let precession = -w;
    let rotor = Complex64::new(1.0 - precession * precession, 0.02 * precession);
    let stator = Complex64::new(4.0 - precession * precession, 0.08 * precession);
    let (displacement, velocity) = circular_orbit_state(
        4,
        &[(0, 1), (2, 3)],
        &[
            rotor.inv() * (rotor * stator / (rotor + stator)),
            -(stator.inv()) * (rotor * stator / (rotor + stator)),
        ],
        precession,
    );
    model.state_from_physical(&displacement, &velocity).unwrap()
}

fn options() -> IntegratorOptions {
    IntegratorOptions {
        method: Method::DormandPrince,
        relative_tolerance: 1e-8,
        absolute_tolerance: 1e-10,
        sample_interval: 0.05,
        ..IntegratorOptions::default()
    }
}

/// The state after settling 400 time units from the rolling orbit at `RCl·Ω`.
fn settled(spin: f64) -> (EquationsOfMotion, Vec<f64>) {
    let mut model = black_case_a(spin);
    let start = rolling_state(&model, RADIUS * spin);
    let settings = SimulationSettings {
        start_time: 0.0,
        end_time: 400.0,
        integrator: options(),
    };
    let report = simulate(&mut model, &start, &settings, &mut NullObserver).unwrap();
    (model, report.final_state)
}

fn benches(c: &mut Criterion) {
    let (mut model, state) = settled(0.025);
    let mut derivative = vec![0.0; state.len()];
    c.bench_function("black_case_a rhs", |b| {
        b.iter(|| {
            model.rhs(black_box(1.0), black_box(&state), &mut derivative);
            black_box(derivative[0])
        })
    });
    for (name, spin) in [("whirl", 0.025), ("whip", 0.035)] {
        let (mut model, state) = settled(spin);
        let settings = SimulationSettings {
            start_time: 0.0,
            end_time: 1.0,
            integrator: options(),
        };
        c.bench_function(&format!("black_case_a one time unit {name}"), |b| {
            b.iter(|| {
                simulate(&mut model, black_box(&state), &settings, &mut NullObserver)
                    .unwrap()
                    .stats
                    .steps
            })
        });
    }
}

criterion_group! {
    name = dynamics;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    targets = benches
}
criterion_main!(dynamics);
