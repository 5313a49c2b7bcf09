//! Criterion benches of the time integrator.
//!
//! * black-case-a (physics.md §2.1, compliant contact k_c = 400, α = 1 s/m, tanh friction
//!   v_ε = 1e-3·ΩR): one right-hand-side evaluation, and one simulated time unit in whirl
//!   (Ω = 0.025) and in whip (Ω = 0.035) from a settled state at rtol 1e-8, atol 1e-10,
//!   with DP5(4) (bench `... whirl`), RODAS4 (`... whirl rodas4`) and the automatic mode
//!   (`... whirl automatic`; setup line `AUTOMATIC` says which solver finished).
//! * The flexible beam-element rotor/casing of `configs/flexible-rotor-casing.toml`, built
//!   here through the `rub_model` API with the same numbers: one RHS evaluation, one
//!   simulated millisecond rubbing at both seals (full model and modal reduction), and one
//!   simulated millisecond of the same linear model without contact, from rest.
//! * The rotor of that config alone on its two bearings to ground (the model
//!   `scripts/peers/ross_transient.py` builds in ROSS): 10 ms of unbalance response from rest,
//!   full and modally reduced.
//!
//! Setup lines starting `PEER ` (stderr) give the states and work counts the peer scripts
//! in `scripts/peers/` check against; `scripts/peers/run_dynamics_peers.sh` runs this bench
//! and the peers in one invocation and prints the ratios.
//! Run: `cargo bench -p rubsim-benches --bench dynamics`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rub_dynamics::{
    analyse, simulate, ContactLaw, EquationsOfMotion, FrictionLaw, IntegratorOptions, Method,
    ModelOptions, NormalDamping, NormalLaw, NullObserver, OdeSystem, Recorder, Reduction,
    SimulationReport, SimulationSettings, SpinProfile, Unbalance,
};
use rub_model::{
    BeamElement, BeamTheory, Body, ContactStation, Coupling, Disk, Material, ShaftSegment, Support,
    System,
};
use rubsim_benches::black_case_a::{coulomb_settled, method_options, settled, span};

// ------------------------------------------------------------------------- black-case-a

// The model, its settled state and the bench options are shared with the instruction-count
// example `benches/examples/black_case_a_work.rs` (rubsim_benches::black_case_a).

fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:.17e}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn work(report: &SimulationReport) -> String {
    format!(
        "solver={} steps={} rejections={} rhs_calls={} jacobian_calls={} factorisations={} events={}",
        report.solver.name(),
        report.stats.steps,
        report.stats.rejections,
        report.stats.rhs_calls,
        report.stats.jacobian_calls,
        report.stats.factorisations,
        report.stats.events
    )
}

/// For the scipy peer: the settled state, the states 1 and 20 time units later, and the
/// mean precession over those 20 units, with the work done in the benched unit.
fn report_black_case_a(name: &str, method: Method, model: &mut EquationsOfMotion, state: &[f64]) {
    let options = || method_options(method);
    let one = simulate(model, state, &span(0.0, 1.0, options()), &mut NullObserver).unwrap();
    let mut recorder = Recorder::new(1, vec![]);
    let long = simulate(
        model,
        state,
        &SimulationSettings {
            start_time: 0.0,
            end_time: 20.0,
            integrator: IntegratorOptions {
                sample_interval: 0.01,
                ..options()
            },
        },
        &mut recorder,
    )
    .unwrap();
    let analysis = analyse(
        &recorder,
        model.contact_geometries(),
        model.contact_laws(),
        0.0,
        20.0,
    )
    .unwrap();
    eprintln!(
        "PEER black_case_a {name} initial={} after_1={} after_20={} mean_precession_20={:.12e} {}",
        list(state),
        list(&one.final_state),
        list(&long.final_state),
        analysis.contacts[0].mean_precession,
        work(&one)
    );
}

// ------------------------------------------------------------- flexible rotor/casing

/// Steel of `flexible-rotor-casing.toml`: E = 2.1e11 Pa, ν = 0.3 (G = E/(2(1+ν))),
/// ρ = 7850 kg/m³.
const STEEL: Material = Material {
    youngs_modulus: 2.1e11,
    shear_modulus: 2.1e11 / (2.0 * 1.3),
    density: 7850.0,
};
/// Spin of the flexible benches (rad/s), ≈ 9550 rpm: above the first critical
/// (≈ 360 rad/s on rigid bearings), below the disk's tilt modes.
const FLEXIBLE_SPIN: f64 = 1000.0;
/// Disk unbalance `m e` (kg·m): 2 kg at 0.5 mm, large enough that the forced response
/// above the critical (≈ 0.4 mm at the disk) presses the shaft into both seals
/// (C = 0.1 mm at 0.1 m and 0.5 m).
const RUB_UNBALANCE: f64 = 1e-3;
/// Disk unbalance of the linear (no-contact) benches (kg·m): 2 kg at 10 µm.
const LINEAR_UNBALANCE: f64 = 2e-5;
/// The modal cut-off of the config's `[modes] reduction_cutoff_hz = 3000` (rad/s).
const MODAL_CUTOFF: f64 = 2.0 * std::f64::consts::PI * 3000.0;

/// The rotor of `flexible-rotor-casing.toml`: 0.6 m × 20 mm Timoshenko shaft in 12 elements
/// with Rayleigh β = 1e-5 s on the shaft's own K (added before the disk, as rub-config
/// does), and a 2 kg disk (I_d = 2.5e-3, I_p = 5e-3 kg·m²) at 0.3 m.
fn flexible_rotor() -> Body {
    let mut rotor = Body::shaft(
        "rotor",
        0.0,
        &[ShaftSegment {
            element: BeamElement {
                length: 0.6,
                outer_diameter: 0.02,
                inner_diameter: 0.0,
                material: STEEL,
                theory: BeamTheory::Timoshenko,
            },
            elements: 12,
        }],
    )
    .unwrap();
    rotor.add_rayleigh_damping(0.0, 1e-5).unwrap();
    rotor
        .add_disk(
            0.3,
            Disk {
                mass: 2.0,
                diametral_inertia: 2.5e-3,
                polar_inertia: 5.0e-3,
            },
        )
        .unwrap();
    rotor
}

/// Bearings of the config: 1e7 N/m, 200 N·s/m at both ends.
fn bearing() -> Support {
    Support::isotropic(1e7, 200.0)
}

/// `configs/flexible-rotor-casing.toml`: the rotor above on bearings (1e7 N/m, 200 N·s/m)
/// at 0 and 0.6 m inside a steel Timoshenko casing tube (OD 120, ID 100 mm, 6 elements) on
/// ground supports (5e6 N/m, 500 N·s/m) at 0 and 0.6 m; seals at 0.1 and 0.5 m with
/// R = 10 mm, C = 0.1 mm, μ = 0.2 (`with_contacts = false` leaves the seals out).
fn flexible_rotor_casing(with_contacts: bool) -> System {
    let mut casing = Body::shaft(
        "stator",
        0.0,
        &[ShaftSegment {
            element: BeamElement {
                length: 0.6,
                outer_diameter: 0.12,
                inner_diameter: 0.10,
                material: STEEL,
                theory: BeamTheory::Timoshenko,
            },
            elements: 6,
        }],
    )
    .unwrap();
    for station in [0.0, 0.6] {
        casing
            .add_support(station, Support::isotropic(5e6, 500.0))
            .unwrap();
    }
    let couplings = [0.0, 0.6]
        .into_iter()
        .map(|station| Coupling {
            rotor_station: station,
            stator_station: station,
            support: bearing(),
        })
        .collect();
    let contacts = if with_contacts {
        [("seal-1", 0.1), ("seal-2", 0.5)]
            .into_iter()
            .map(|(name, station)| ContactStation {
                name: name.into(),
                rotor_station: station,
                stator_station: station,
                radius: 0.01,
                clearance: 1e-4,
                friction_coefficient: 0.2,
            })
            .collect()
    } else {
        vec![]
    };
    System::new(flexible_rotor(), casing, couplings, contacts).unwrap()
}

/// The rotor alone on the two bearings to ground (the ROSS peer model); the stator is an
/// uncoupled 1 kg point mass on a 1e7 N/m spring (zero initial state, no contact, so it
/// stays at rest; it only adds four states).
fn rotor_on_bearings() -> System {
    let mut rotor = flexible_rotor();
    rotor.add_support(0.0, bearing()).unwrap();
    rotor.add_support(0.6, bearing()).unwrap();
    let mut stator = Body::point_mass("stator", 1.0).unwrap();
    stator
        .add_support(0.0, Support::isotropic(1e7, 0.0))
        .unwrap();
    System::new(rotor, stator, vec![], vec![]).unwrap()
}

/// Seal contact law: k_c = 1e9 N/m = 100 × the bearing stiffness (physics.md §3), n = 1,
/// fixed α = 10 s/m (restitution ≈ 0.9 at a 10 mm/s impact), tanh friction with
/// v_ε = 1e-3·ΩR = 1e-2 m/s.
fn seal_law() -> ContactLaw {
    ContactLaw::new(
        NormalLaw {
            stiffness: 1e9,
            exponent: 1.0,
            damping: NormalDamping::FixedAlpha { alpha: 10.0 },
        },
        FrictionLaw::Tanh {
            slip_scale: 1e-3 * FLEXIBLE_SPIN * 0.01,
        },
    )
    .unwrap()
}

fn flexible_model(
    system: &System,
    mass_eccentricity: f64,
    reduction: Reduction,
) -> EquationsOfMotion {
    EquationsOfMotion::new(
        system,
        &ModelOptions {
            contact_laws: vec![seal_law(); system.contacts().len()],
            unbalances: vec![Unbalance {
                station: 0.3,
                mass_eccentricity,
                phase: 0.0,
            }],
            gravity: [0.0, 0.0],
            spin: SpinProfile::Constant {
                spin: FLEXIBLE_SPIN,
            },
            reduction,
        },
    )
    .unwrap()
}

/// Flexible-model tolerances: rtol 1e-6, atol 1e-12 (m, rad, m/s: 1e-8 of the clearance).
fn flexible_options() -> IntegratorOptions {
    IntegratorOptions {
        method: Method::DormandPrince,
        relative_tolerance: 1e-6,
        absolute_tolerance: 1e-12,
        sample_interval: 1e-5,
        ..IntegratorOptions::default()
    }
}

/// Physical x, y of the disk node (station 0.3 m = rotor node 6: planar dof 12, real 24, 25).
fn disk_xy(model: &EquationsOfMotion, state: &[f64]) -> [f64; 2] {
    let mut physical = vec![0.0; model.n_physical()];
    model.physical_displacement(state, &mut physical);
    [physical[24], physical[25]]
}

/// Runs the rubbing model from rest for `settle` s, then reports (stderr) what one more
/// millisecond does: contact fractions, work. Returns the model and the settled state.
fn settled_rub(reduction: Reduction, name: &str) -> (EquationsOfMotion, Vec<f64>) {
    let system = flexible_rotor_casing(true);
    let mut model = flexible_model(&system, RUB_UNBALANCE, reduction);
    let rest = vec![0.0; model.dimension()];
    let settle = 0.03;
    let settled = simulate(
        &mut model,
        &rest,
        &span(0.0, settle, flexible_options()),
        &mut NullObserver,
    )
    .unwrap();
    let mut recorder = Recorder::new(1, vec![]);
    let window = simulate(
        &mut model,
        &settled.final_state,
        &span(settle, settle + 1e-3, flexible_options()),
        &mut recorder,
    )
    .unwrap();
    let analysis = analyse(
        &recorder,
        model.contact_geometries(),
        model.contact_laws(),
        settle,
        settle + 1e-3,
    )
    .unwrap();
    let fractions: Vec<String> = analysis
        .contacts
        .iter()
        .map(|c| {
            format!(
                "{:.3}(max_pen={:.2e}m,N_max={:.0}N)",
                c.contact_fraction,
                c.displacement.max - 1e-4,
                c.normal_force.max
            )
        })
        .collect();
    eprintln!(
        "PEER flexible_rub {name} coordinates={} contact_fraction={} reduction_error={:?} {}",
        model.n_coordinates(),
        fractions.join(","),
        model.reduction_error(),
        work(&window)
    );
    (model, settled.final_state)
}

fn linear_from_rest(
    system: &System,
    reduction: Reduction,
    end_time: f64,
    integrator: IntegratorOptions,
) -> (EquationsOfMotion, SimulationReport) {
    let mut model = flexible_model(system, LINEAR_UNBALANCE, reduction);
    let rest = vec![0.0; model.dimension()];
    let report = simulate(
        &mut model,
        &rest,
        &span(0.0, end_time, integrator),
        &mut NullObserver,
    )
    .unwrap();
    (model, report)
}

/// For the ROSS peer: the disk displacement of the rotor on bearings after 10 ms and 100 ms
/// from rest, at the bench tolerances (full and reduced) and at rtol 1e-10 (reference).
fn report_rotor_on_bearings() {
    let system = rotor_on_bearings();
    let tight = IntegratorOptions {
        relative_tolerance: 1e-10,
        absolute_tolerance: 1e-14,
        ..flexible_options()
    };
    let mut reference: Vec<[f64; 2]> = Vec::new();
    for (label, reduction, integrator) in [
        ("full_rtol1e-10", Reduction::Full, tight),
        ("full", Reduction::Full, flexible_options()),
        (
            "modal3000Hz",
            Reduction::Modal {
                cutoff: MODAL_CUTOFF,
                basis: rub_model::ReductionBasis::default(),
            },
            flexible_options(),
        ),
        (
            "full_rodas4",
            Reduction::Full,
            IntegratorOptions {
                method: Method::Rodas,
                ..flexible_options()
            },
        ),
        (
            "full_bdf",
            Reduction::Full,
            IntegratorOptions {
                method: Method::Bdf,
                ..flexible_options()
            },
        ),
    ] {
        let mut line = format!("PEER rotor_on_bearings {label}");
        for (span_idx, end_time) in [0.01, 0.1].into_iter().enumerate() {
            let (model, report) = linear_from_rest(&system, reduction, end_time, integrator);
            let [x, y] = disk_xy(&model, &report.final_state);
            line += &format!(
                " disk_xy_{}ms={x:.12e},{y:.12e} work_{}ms=[{}]",
                end_time * 1e3,
                end_time * 1e3,
                work(&report)
            );
            // |z − z_ref|/|z_ref| against the rtol-1e-10 run (the first label).
            if let Some([x_ref, y_ref]) = reference.get(span_idx).copied() {
                let error = (x - x_ref).hypot(y - y_ref) / x_ref.hypot(y_ref);
                line += &format!(" error_{}ms={error:.1e}", end_time * 1e3);
            } else {
                reference.push([x, y]);
            }
            if end_time == 0.01 {
                line += &format!(
                    " coordinates={} reduction_error={:?}",
                    model.n_coordinates(),
                    model.reduction_error()
                );
            }
        }
        eprintln!("{line}");
    }
}

// --------------------------------------------------------------------------- benches

fn black_case_a_benches(c: &mut Criterion) {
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
        report_black_case_a(name, Method::DormandPrince, &mut model, &state);
        // The same unit with RODAS4 (`PEER black_case_a whirl_rodas4 ...`), and the work
        // `Method::Automatic` does there (which solver finished it).
        report_black_case_a(&format!("{name}_rodas4"), Method::Rodas, &mut model, &state);
        report_black_case_a(&format!("{name}_bdf"), Method::Bdf, &mut model, &state);
        let automatic = simulate(
            &mut model,
            &state,
            &span(0.0, 1.0, method_options(Method::Automatic)),
            &mut NullObserver,
        )
        .unwrap();
        eprintln!(
            "AUTOMATIC black_case_a {name} switched_at={:?} {}",
            automatic.switched_at,
            work(&automatic)
        );
        // Bench names: DP5 keeps the plain name the peer script reads.
        for (suffix, method) in [
            ("", Method::DormandPrince),
            (" rodas4", Method::Rodas),
            (" bdf", Method::Bdf),
            (" automatic", Method::Automatic),
        ] {
            let settings = span(0.0, 1.0, method_options(method));
            c.bench_function(&format!("black_case_a one time unit {name}{suffix}"), |b| {
                b.iter(|| {
                    simulate(&mut model, black_box(&state), &settings, &mut NullObserver)
                        .unwrap()
                        .stats
                        .steps
                })
            });
        }
        // Twenty units, as the peer script's long span: BDF's start at order 1 with small
        // steps weighs on one unit but not on twenty.
        let mut group = c.benchmark_group("black_case_a twenty time units");
        group.sample_size(20);
        for (suffix, method) in [("", Method::DormandPrince), (" bdf", Method::Bdf)] {
            let settings = span(0.0, 20.0, method_options(method));
            group.bench_function(format!("{name}{suffix}"), |b| {
                b.iter(|| {
                    simulate(&mut model, black_box(&state), &settings, &mut NullObserver)
                        .unwrap()
                        .stats
                        .steps
                })
            });
        }
        group.finish();
    }
}

/// black-case-a whirl (Ω = 0.025) with set-valued Coulomb friction: twenty units of the
/// event-driven stick–slip integrator (automatic) from its settled state, beside the tanh
/// law's BDF of `black_case_a twenty time units/whirl bdf` (docs/validation.md "Stick–slip
/// integrator against BDF with tanh").
fn coulomb_benches(c: &mut Criterion) {
    let (mut model, state) = coulomb_settled(0.025);
    let settings = span(0.0, 20.0, method_options(Method::Automatic));
    let mut group = c.benchmark_group("black_case_a coulomb twenty time units");
    group.sample_size(10);
    group.bench_function("whirl stick-slip", |b| {
        b.iter(|| {
            simulate(&mut model, black_box(&state), &settings, &mut NullObserver)
                .unwrap()
                .stats
                .steps
        })
    });
    group.finish();
}

fn flexible_benches(c: &mut Criterion) {
    let (mut model, state) = settled_rub(Reduction::Full, "full");
    let mut derivative = vec![0.0; state.len()];
    c.bench_function("flexible rotor-casing rhs", |b| {
        b.iter(|| {
            model.rhs(black_box(0.03), black_box(&state), &mut derivative);
            black_box(derivative[0])
        })
    });
    let in_contact = span(0.03, 0.031, flexible_options());
    c.bench_function("flexible rotor-casing one ms rubbing full", |b| {
        b.iter(|| {
            simulate(
                &mut model,
                black_box(&state),
                &in_contact,
                &mut NullObserver,
            )
            .unwrap()
            .stats
            .steps
        })
    });
    let (mut reduced, reduced_state) = settled_rub(
        Reduction::Modal {
            cutoff: MODAL_CUTOFF,
            basis: rub_model::ReductionBasis::default(),
        },
        "modal3000Hz",
    );
    c.bench_function("flexible rotor-casing one ms rubbing modal 3000 Hz", |b| {
        b.iter(|| {
            simulate(
                &mut reduced,
                black_box(&reduced_state),
                &in_contact,
                &mut NullObserver,
            )
            .unwrap()
            .stats
            .steps
        })
    });

    let linear_system = flexible_rotor_casing(false);
    let (linear, report) =
        linear_from_rest(&linear_system, Reduction::Full, 1e-3, flexible_options());
    eprintln!(
        "PEER flexible_linear full coordinates={} {}",
        linear.n_coordinates(),
        work(&report)
    );
    let mut linear = linear;
    let rest = vec![0.0; linear.dimension()];
    let first_ms = span(0.0, 1e-3, flexible_options());
    c.bench_function("flexible rotor-casing one ms no contact full", |b| {
        b.iter(|| {
            simulate(&mut linear, black_box(&rest), &first_ms, &mut NullObserver)
                .unwrap()
                .stats
                .steps
        })
    });

    report_rotor_on_bearings();
    let bearings_system = rotor_on_bearings();
    let ten_ms = span(0.0, 0.01, flexible_options());
    let ten_ms_with = |method| {
        span(
            0.0,
            0.01,
            IntegratorOptions {
                method,
                ..flexible_options()
            },
        )
    };
    let (ten_ms_rodas, ten_ms_bdf) = (ten_ms_with(Method::Rodas), ten_ms_with(Method::Bdf));
    for (label, reduction, settings) in [
        ("full", Reduction::Full, &ten_ms),
        (
            "modal 3000 Hz",
            Reduction::Modal {
                cutoff: MODAL_CUTOFF,
                basis: rub_model::ReductionBasis::default(),
            },
            &ten_ms,
        ),
        ("full rodas4", Reduction::Full, &ten_ms_rodas),
        ("full bdf", Reduction::Full, &ten_ms_bdf),
    ] {
        let mut model = flexible_model(&bearings_system, LINEAR_UNBALANCE, reduction);
        let rest = vec![0.0; model.dimension()];
        c.bench_function(&format!("rotor on bearings 10 ms unbalance {label}"), |b| {
            b.iter(|| {
                simulate(&mut model, black_box(&rest), settings, &mut NullObserver)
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
    targets = black_case_a_benches, coulomb_benches, flexible_benches
}
criterion_main!(dynamics);
