//! The free spin (physics.md §6): the spin speed as a state driven by torques.
//!
//! * the analytic Jacobian, with the `Ω` column and row and the work quadratures, against
//!   central differences of the right-hand side (tanh and elastic-plastic friction, a
//!   tilting rigid rotor with gyroscopic coupling, every drive model);
//! * constant drive torque and no contact: `Ω(t) = Ω₀ + T t/I_p` exactly;
//! * coast-down of black-case-a in rolling whirl under friction alone: `Ω̇ = ΣRF_t/I_p` at
//!   every sample;
//! * a driven run started in rolling whirl stays rolling, `ω = −Ω(t)R/|d|` at every sample;
//! * the energy balance of a run with drive, bearing drag, damping, gravity and rub;
//! * the anemometer torque model's free-running speed and the motor curve.

use crate::common;

use common::{
    black_case_a, black_rolling_state, dynamic_stiffness, tanh_friction, CLEARANCE,
    CONTACT_STIFFNESS, RADIUS, ROTOR_DAMPING, ROTOR_MASS, ROTOR_STIFFNESS, STATOR_DAMPING,
    STATOR_MASS, STATOR_STIFFNESS,
};
use rub_dynamics::{
    ContactLaw, CupAnemometer, DriveTorque, EquationsOfMotion, FreeSpin, FreeSpinOptions,
    FrictionLaw, Method, ModelOptions, NormalDamping, Observer, OdeSystem, Recorder, Reduction,
    Sample, SimulationSettings, SpinProfile,
};
use rub_model::{Body, ContactStation, RigidBody, Support, System};

/// A small cup anemometer (representative numbers, see docs/study.md §5).
fn anemometer(wind_speed: f64) -> CupAnemometer {
    CupAnemometer {
        wind_speed,
        air_density: 1.2,
        cup_area: 2e-3,
        arm_radius: 0.07,
        cups: 3.0,
        drag_concave: 1.42,
        drag_convex: 0.38,
    }
}

/// A rigid rotor (tilt and polar inertia) in a sprung rigid housing, two bushings.
fn tilting_system() -> System {
    let rotor = Body::rigid(
        "rotor",
        RigidBody {
            mass: 1.0,
            transverse_inertia: 0.1,
            polar_inertia: 0.05,
            cg_station: 0.1,
        },
    )
    .unwrap();
    let mut housing = Body::rigid(
        "housing",
        RigidBody {
            mass: 2.0,
            transverse_inertia: 0.3,
            polar_inertia: 0.0,
            cg_station: 0.0,
        },
    )
    .unwrap();
    for station in [-0.5, 0.5] {
        housing
            .add_support(station, Support::isotropic(1.0, 0.05))
            .unwrap();
    }
    let bushing = |name: &str, station: f64, radius: f64| ContactStation {
        name: name.into(),
        rotor_station: station,
        stator_station: station,
        radius,
        clearance: 1.0,
        friction_coefficient: 0.3,
    };
    System::new(
        rotor,
        housing,
        vec![],
        vec![bushing("left", -0.5, 50.0), bushing("right", 0.5, 40.0)],
    )
    .unwrap()
}

fn law(friction: FrictionLaw) -> ContactLaw {
    common::penalty_law(
        400.0,
        1.5,
        NormalDamping::FixedAlpha { alpha: 1.0 },
        friction,
    )
}

fn tilting_free_spin(friction: FrictionLaw, drive: DriveTorque) -> (System, FreeSpin) {
    let system = tilting_system();
    let lateral = EquationsOfMotion::new(
        &system,
        &ModelOptions {
            contact_laws: vec![law(friction); 2],
            unbalances: vec![],
            gravity: [0.0, -0.3],
            spin: SpinProfile::Constant { spin: 0.0 },
            reduction: Reduction::Full,
        },
    )
    .unwrap();
    let free = FreeSpin::new(
        &system,
        lateral,
        FreeSpinOptions {
            polar_inertia: system.rotor().spin_inertia(),
            drive,
            drive_end_time: None,
            bearing_damping: 0.02,
        },
    )
    .unwrap();
    (system, free)
}

#[test]
fn the_jacobian_with_the_spin_state_matches_central_differences() {
    // Both contacts pressed in (|d| > C) with sliding and approach velocities, bristles
    // inside the cone; the state is generic so every entry is exercised.
    let drives = [
        DriveTorque::Constant { torque: 0.7 },
        DriveTorque::Motor {
            stall_torque: 2.0,
            no_load_speed: 3.0,
        },
        DriveTorque::Anemometer(anemometer(8.0)),
        DriveTorque::None,
    ];
    let frictions = [
        FrictionLaw::Tanh { slip_scale: 0.5 },
        FrictionLaw::ElasticPlastic {
            breakaway_displacement: 0.05,
        },
    ];
    for (friction, drive) in frictions
        .iter()
        .flat_map(|f| drives.iter().map(move |d| (*f, *d)))
    {
        let (_, mut free) = tilting_free_spin(friction, drive);
        let dim = free.dimension();
        let lateral_dim = free.spin_index();
        // q = [x_r, y_r, βx_r, βy_r, x_s, ...] in some order: fill generically, then scale
        // so both contacts penetrate.
        let mut state: Vec<f64> = (0..dim)
            .map(|k| 0.37 * ((k as f64) * 1.7 + 0.3).sin())
            .collect();
        let n = free.lateral().n_coordinates();
        for value in &mut state[..n] {
            *value *= 4.0;
        }
        state[lateral_dim] = 1.3;
        for k in 2 * n..lateral_dim {
            state[k] = 0.4;
        }
        let mut analytic = vec![0.0; dim * dim];
        assert!(free.jacobian(0.5, &state, &mut analytic));
        let mut f_plus = vec![0.0; dim];
        let mut f_minus = vec![0.0; dim];
        let mut worst: f64 = 0.0;
        for col in 0..dim {
            let step = 1e-6 * state[col].abs().max(1.0);
            let mut plus = state.clone();
            plus[col] += step;
            let mut minus = state.clone();
            minus[col] -= step;
            free.rhs(0.5, &plus, &mut f_plus);
            free.rhs(0.5, &minus, &mut f_minus);
            for row in 0..dim {
                let difference = (f_plus[row] - f_minus[row]) / (2.0 * step);
                let exact = analytic[row * dim + col];
                // Central differences: error O(step²·f''') ≈ 1e-12 relative, plus
                // cancellation ε·|f|/step ≈ 1e-10·|f|; 1e-6 of the entry's scale is far
                // above both and far below any wrong term.
                let scale = exact.abs().max(difference.abs()).max(1.0);
                let error = (difference - exact).abs() / scale;
                assert!(
                    error < 1e-6,
                    "{friction:?} {drive:?}: J[{row}][{col}] = {exact}, differences {difference}"
                );
                worst = worst.max(error);
            }
        }
        // The state must really be in contact on both bushings (otherwise the contact
        // rows would be zero on both sides and test nothing).
        assert!(
            (0..dim).any(|row| analytic[row * dim + lateral_dim] != 0.0),
            "no Ω coupling"
        );
        assert!(worst < 1e-6);
    }
}

/// Keeps `Ω` and the contact torque `Σ spin_torque` at every sample.
#[derive(Default)]
struct SpinLog {
    times: Vec<f64>,
    spins: Vec<f64>,
    torques: Vec<f64>,
    rolling_errors: Vec<f64>,
    states: Vec<Vec<f64>>,
}

impl Observer for SpinLog {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        self.times.push(sample.time);
        self.spins.push(sample.spin);
        self.states.push(sample.state.to_vec());
        self.torques
            .push(sample.contacts.iter().map(|c| c.spin_torque).sum::<f64>());
        let contact = sample.contacts[0];
        let precession = (contact.velocity / contact.displacement).im;
        let rolling = -sample.spin * RADIUS / contact.displacement.norm();
        self.rolling_errors
            .push(((precession - rolling) / rolling).abs());
    }
}

/// The rigid rolling orbit at spin `Ω` pressed into the linear contact by
/// `δ = N/k_c` (physics.md §2.1: `N = −C Re G`, `G = D_rD_s/(D_r + D_s)`), so it starts
/// on the compliant orbit (to first order) rather than at first touch.
fn pressed_rolling_state(model: &EquationsOfMotion, spin: f64) -> Vec<f64> {
    let precession = -RADIUS / CLEARANCE * spin;
    let rotor = dynamic_stiffness(ROTOR_STIFFNESS, ROTOR_MASS, ROTOR_DAMPING, precession);
    let stator = dynamic_stiffness(STATOR_STIFFNESS, STATOR_MASS, STATOR_DAMPING, precession);
    let normal = -CLEARANCE * (rotor * stator / (rotor + stator)).re;
    assert!(normal > 0.0);
    let press = 1.0 + normal / (CONTACT_STIFFNESS * CLEARANCE);
    black_rolling_state(model, RADIUS * spin)
        .iter()
        .map(|value| value * press)
        .collect()
}

/// The pressed rolling orbit after `SETTLE` units at the prescribed spin: the contact's
/// fast normal (28 rad/unit) and slip (−326/unit) transients of the start have died out.
fn settled_rolling_state(model: &EquationsOfMotion, spin: f64) -> Vec<f64> {
    let mut prescribed = model.clone();
    let start = pressed_rolling_state(model, spin);
    let report = rub_dynamics::simulate(
        &mut prescribed,
        &start,
        &settings(SETTLE, Method::Bdf, SETTLE),
        &mut rub_dynamics::NullObserver,
    )
    .unwrap();
    report.final_state
}

/// Settling time of the prescribed-spin start (units).
const SETTLE: f64 = 20.0;

fn black_free_spin(spin: f64, inertia: f64, drive: DriveTorque) -> (FreeSpin, Vec<f64>) {
    let lateral = black_case_a(spin, tanh_friction(1e-3, spin));
    let lateral_state = settled_rolling_state(&lateral, spin);
    let free = common::free_black_case_a(lateral, inertia, drive);
    let state = free.initial_state(&lateral_state, spin).unwrap();
    (free, state)
}

/// A run over `[0, end_time]` with `method` at rtol 1e-9, atol 1e-11.
fn settings(end_time: f64, method: Method, sample_interval: f64) -> SimulationSettings {
    common::run_to(
        end_time,
        common::sampled(method, 1e-9, 1e-11, sample_interval),
    )
}

#[test]
fn a_constant_drive_without_contact_is_an_exact_linear_ramp() {
    // black-case-a at rest (no contact, no forcing): Ω̇ = T/I_p exactly. Every method
    // integrates a linear-in-time solution exactly, so the only error is round-off in the
    // sum of ~100 steps (≈ 1e-14 relative).
    let (inertia, torque, start) = (2.0, 0.3, 0.01);
    for method in [Method::DormandPrince, Method::Rodas, Method::Bdf] {
        let lateral = black_case_a(start, FrictionLaw::Tanh { slip_scale: 1e-3 });
        let lateral_state = vec![0.0; lateral.dimension()];
        let drive = DriveTorque::Constant { torque };
        let mut free = common::free_black_case_a(lateral, inertia, drive);
        let state = free.initial_state(&lateral_state, start).unwrap();
        let mut log = SpinLog::default();
        let report = free
            .simulate(&state, &settings(10.0, method, 0.5), &mut log)
            .unwrap();
        for (time, spin) in log.times.iter().zip(&log.spins) {
            let exact = start + torque / inertia * time;
            assert!(
                (spin - exact).abs() <= 1e-13 * exact,
                "{method:?} t = {time}: Ω = {spin}, exact {exact}"
            );
        }
        // Drive work T·ΔΘ = T(Ω₀t + Tt²/(2I_p)) = ΔE_spin: a quadratic in t, exact for
        // DP5 and RODAS4, within the local tolerance for BDF's order-1 start (10·rtol).
        let energy = report.energy;
        let work = torque * (start * 10.0 + 0.5 * torque / inertia * 100.0);
        assert!(
            (energy.drive_work - work).abs() < 1e-8 * work,
            "{method:?}: {energy:?}"
        );
        assert!((energy.spin_kinetic_change - energy.drive_work).abs() < 1e-8 * work);
    }
}

#[test]
fn coast_down_in_rolling_whirl_decelerates_by_the_friction_torque() {
    // black-case-a 2 % inside the compliant whirl window (Ω = 0.025), settled on the
    // rolling orbit at the prescribed spin, then released with no drive: the rolling
    // contact's friction brakes the spin. I_p = 2e4 makes Ω fall by ≈ 1.5 % over the
    // 4-unit run (the orbit stays rolling; its braking torque falls from 2.4 to 0.6 as
    // the precession moves through the window).
    let spin = 0.025;
    let inertia = 2e4;
    let (mut free, state) = black_free_spin(spin, inertia, DriveTorque::None);
    let mut log = SpinLog::default();
    let mut run = settings(4.0, Method::DormandPrince, 2e-3);
    run.integrator.relative_tolerance = 1e-11;
    run.integrator.absolute_tolerance = 1e-13;
    let report = free.simulate(&state, &run, &mut log).unwrap();
    assert!(
        report.final_spin < 0.99 * spin,
        "friction in whirl brakes the spin"
    );
    // (a) At every sample the integrated deceleration f_Ω(t, y) equals the signed spin
    // torque Σ sgn(Ω)R_jF_t,j of the sample's contact states (the analysis path of
    // physics.md §1, not the torque balance's own sum) over I_p. Both are the same
    // products in another order: 1e-12 relative is round-off.
    let mut rate = vec![0.0; free.dimension()];
    for (k, sample_state) in log.states.iter().enumerate() {
        free.rhs(log.times[k], sample_state, &mut rate);
        let deceleration = rate[free.spin_index()];
        let expected = log.torques[k] / inertia;
        assert!(
            expected < 0.0,
            "t = {}: the rolling contact brakes",
            log.times[k]
        );
        assert!(
            (deceleration - expected).abs() <= 1e-12 * expected.abs(),
            "t = {}: Ω̇ = {deceleration}, ΣT/I_p = {expected}",
            log.times[k]
        );
    }
    // (b) Independently of the right-hand side: the recorded Ω(t) is the integral of the
    // recorded torque, Ω(t_k) − Ω(0) = ∫₀^{t_k} ΣT dt/I_p at every other sample, to 1e-6
    // of the run's speed change. Simpson's rule on sample pairs h = 2e-3 apart: error
    // h⁴/180·|T''''|·t/I_p with |T''''| ≲ |T|ω⁴ ≈ 6 (ω = 1.25): ≈ 1e-15, far below the
    // integrator's error in Ω (rtol·Ω = 2.5e-13 per step, accumulated over ≈ 2000 steps:
    // ≲ 5e-10 = 1e-6 of the change 4e-4).
    let samples = (&log.times[..], &log.spins[..]);
    common::assert_spin_integrates_torque(samples, |k| log.torques[k], inertia);
    assert!(
        log.rolling_errors.iter().all(|e| *e < 1e-3),
        "the orbit rolls"
    );
}

#[test]
fn a_driven_free_spin_stays_in_rolling_whirl() {
    // Drive = twice the braking torque of the rolling orbit: Ω rises over the run and the
    // orbit follows it, rolling: ω = −Ω(t)R/|d| at every sample. A regularised contact
    // creeps by (v_ε/ΩR)·atanh(u) (physics.md §4); with v_ε = 1e-4·ΩR that is ≈ 1.5e-4,
    // inside the 1e-3 of the issue.
    let spin = 0.025;
    let inertia = 2e5;
    let lateral = black_case_a(spin, tanh_friction(1e-4, spin));
    let lateral_state = settled_rolling_state(&lateral, spin);
    // Braking torque of the orbit at t = 0.
    let mut probe = common::free_black_case_a(lateral.clone(), inertia, DriveTorque::None);
    let probe_state = probe.initial_state(&lateral_state, spin).unwrap();
    let mut rate = vec![0.0; probe.dimension()];
    probe.rhs(0.0, &probe_state, &mut rate);
    let braking = rate[probe.spin_index()] * inertia;
    assert!(braking < 0.0);
    let drive = DriveTorque::Constant {
        torque: -2.0 * braking,
    };
    let mut free = common::free_black_case_a(lateral, inertia, drive);
    let state = free.initial_state(&lateral_state, spin).unwrap();
    let mut log = SpinLog::default();
    let report = free
        .simulate(&state, &settings(20.0, Method::Bdf, 0.05), &mut log)
        .unwrap();
    assert!(report.final_spin > spin * 1.001, "the drive wins: Ω rises");
    let worst = log.rolling_errors.iter().cloned().fold(0.0, f64::max);
    // Measured 2.9e-5 (Ω rises 0.8 % over the run).
    assert!(worst < 1e-3, "rolling error {worst}");
}

#[test]
fn the_energy_balance_closes_to_the_integrator_tolerance() {
    // The tilting rotor with gravity, a motor drive, bearing drag, damped supports and two
    // rubbing bushings, from an impact start: every term of the balance is non-zero.
    let (_, mut free) = tilting_free_spin(
        FrictionLaw::Tanh { slip_scale: 0.5 },
        DriveTorque::Motor {
            stall_torque: 0.5,
            no_load_speed: 2.0,
        },
    );
    let n = free.lateral().n_coordinates();
    let mut lateral_state = vec![0.0; free.spin_index()];
    // Rotor pushed towards the bushings and moving outward.
    lateral_state[0] = 0.9;
    lateral_state[n] = 0.6;
    lateral_state[n + 1] = 0.4;
    let state = free.initial_state(&lateral_state, 1.0).unwrap();
    for method in [Method::DormandPrince, Method::Bdf] {
        let report = free
            .simulate(
                &state,
                &settings(8.0, method, 0.1),
                &mut Recorder::new(1, vec![]),
            )
            .unwrap();
        let energy = report.energy;
        for (name, value) in [
            ("drive", energy.drive_work),
            ("bearing", energy.bearing_work),
            ("friction spin", energy.friction_spin_work),
            ("friction lateral", energy.friction_lateral_work),
            ("damper", energy.damper_dissipation),
        ] {
            assert!(
                value.abs() > 1e-3 * energy.scale,
                "{name} work {value} is not exercised"
            );
        }
        assert!(energy.friction_work() < 0.0, "friction dissipates");
        assert!(energy.normal_dissipation > -1e-9, "hysteresis dissipates");
        // Each work integral and energy carries the integrator's local error, ≲ rtol of
        // its size per step; accumulated over the run the residual is measured at
        // 1.6e-10 (DP5) and 6.3e-9 (BDF) of the scale at rtol 1e-9: 1e-7 = 100 rtol.
        common::assert_balance_closes(&energy, 1e-7, &format!("{method:?}"));
    }
}

#[test]
fn drive_models_have_their_documented_equilibria() {
    // Anemometer: T(Ω₀) = 0 at Ω₀ = (V/r)(1 − k)/(1 + k), k = √(C_v/C_c); a positive
    // torque below it and a negative one above it; linear in V.
    let cup = anemometer(6.0);
    let free_running = cup.free_running_spin();
    let k = (0.38_f64 / 1.42).sqrt();
    assert!((free_running - 6.0 / 0.07 * (1.0 - k) / (1.0 + k)).abs() < 1e-12);
    assert!(cup.torque(free_running).0.abs() < 1e-15);
    assert!(cup.torque(0.9 * free_running).0 > 0.0);
    assert!(cup.torque(1.1 * free_running).0 < 0.0);
    assert!((anemometer(12.0).free_running_spin() - 2.0 * free_running).abs() < 1e-12);
    // Slope by central differences.
    let (_, slope) = cup.torque(free_running);
    let step = 1e-4;
    let difference =
        (cup.torque(free_running + step).0 - cup.torque(free_running - step).0) / (2.0 * step);
    assert!((slope - difference).abs() < 1e-9 * slope.abs());
    // Motor: T(0) = T_s, T(Ω_nl) = 0.
    let motor = DriveTorque::Motor {
        stall_torque: 2.0,
        no_load_speed: 5.0,
    };
    assert_eq!(motor.torque(0.0).0, 2.0);
    assert_eq!(motor.torque(5.0).0, 0.0);
    // A motor-driven rotor without contact settles at Ω = Ω_nl/(1 + c_bΩ_nl/T_s).
    let lateral = black_case_a(0.0, FrictionLaw::Tanh { slip_scale: 1e-3 });
    let lateral_state = vec![0.0; lateral.dimension()];
    let mut free = FreeSpin::new(
        &common::black_case_a_system(),
        lateral,
        FreeSpinOptions {
            polar_inertia: 0.5,
            drive: motor,
            drive_end_time: None,
            bearing_damping: 0.1,
        },
    )
    .unwrap();
    let state = free.initial_state(&lateral_state, 0.0).unwrap();
    let report = free
        .simulate(
            &state,
            &settings(60.0, Method::DormandPrince, 1.0),
            &mut Recorder::new(1, vec![]),
        )
        .unwrap();
    // Time constant I_p/(T_s/Ω_nl + c_b) = 1 s: after 60 s the transient is e⁻⁶⁰.
    let equilibrium = 5.0 / (1.0 + 0.1 * 5.0 / 2.0);
    assert!((report.final_spin - equilibrium).abs() < 1e-8);
}

#[test]
fn bad_free_spin_options_are_refused_with_their_numbers() {
    let lateral = black_case_a(0.0, FrictionLaw::Tanh { slip_scale: 1e-3 });
    let build = |options: FreeSpinOptions| {
        FreeSpin::new(&common::black_case_a_system(), lateral.clone(), options)
            .unwrap_err()
            .to_string()
    };
    let base = FreeSpinOptions {
        polar_inertia: 1.0,
        drive: DriveTorque::None,
        drive_end_time: None,
        bearing_damping: 0.0,
    };
    assert!(build(FreeSpinOptions {
        polar_inertia: 0.0,
        ..base
    })
    .contains("polar_inertia = 0"));
    let mut cup = anemometer(5.0);
    cup.drag_concave = 0.3;
    assert!(build(FreeSpinOptions {
        drive: DriveTorque::Anemometer(cup),
        ..base
    })
    .contains("drag_concave = 0.3"));
}

#[test]
fn transient_jumps_are_read_where_the_track_leaves_and_reenters_whirl() {
    use rub_dynamics::{transient_jumps, Regime, TrackWindow};
    let window = |k: usize, spin: f64, regime: Regime| TrackWindow {
        start: k as f64,
        end: k as f64 + 1.0,
        mean_spin: spin,
        regime,
    };
    // Run-up: whirl at 4, 5, 6, whip from 7: jump-up at the boundary (6 + 7)/2.
    let up = [
        window(0, 4.0, Regime::Whirl),
        window(1, 5.0, Regime::Whirl),
        window(2, 6.0, Regime::Whirl),
        window(3, 7.0, Regime::Whip),
        window(4, 8.0, Regime::Whip),
    ];
    assert_eq!(transient_jumps(&up), (Some(6.5), None));
    // Coast-down: whip at 9, 8, whirl from 7: jump-down at 7.5; no rising crossing.
    let down = [
        window(0, 9.0, Regime::Whip),
        window(1, 8.0, Regime::Mixed),
        window(2, 7.0, Regime::Whirl),
        window(3, 6.0, Regime::Whirl),
    ];
    assert_eq!(transient_jumps(&down), (None, Some(7.5)));
    // A whirl window that is left while the spin falls is no jump-up.
    let falling_out = [
        window(0, 6.0, Regime::Whirl),
        window(1, 5.0, Regime::NoContact),
    ];
    assert_eq!(transient_jumps(&falling_out), (None, None));
}

/// A constructed single-contact record: `Ω(t)` linear in time, sampled at `2⁻⁷ s` (exact
/// in binary, so every 1 s window holds 129 samples, both ends included), the contact
/// rolling (`v = 0`, `|F_t| = 0.1 μN`, `ω = −ΩR/|d|`) or slipping (`v = ΩR`, `|F_t| = μN`)
/// as `rolling(t)` says.
fn constructed_record(
    spin: impl Fn(f64) -> f64,
    rolling: impl Fn(f64) -> bool,
    duration: f64,
) -> (Recorder, rub_dynamics::ContactGeometry, ContactLaw) {
    use num_complex::Complex64;
    use rub_dynamics::{ContactGeometry, ContactState};
    let geometry = ContactGeometry {
        radius: 0.01,
        clearance: 1e-4,
        friction_coefficient: 0.2,
    };
    let friction = FrictionLaw::Tanh { slip_scale: 1e-3 };
    let law = common::penalty_law(1e7, 1.0, NormalDamping::Undamped, friction);
    let mut recorder = Recorder::new(1, vec![]);
    let samples = (duration * 128.0) as usize;
    let mut angle = 0.0;
    let mut states = Vec::new();
    for idx in 0..=samples {
        let time = idx as f64 / 128.0;
        let omega_spin = spin(time);
        let amplitude = 1.001 * geometry.clearance;
        let normal = 1.0;
        let (precession, slip, friction) = if rolling(time) {
            (
                -omega_spin * geometry.radius / amplitude,
                0.0,
                0.1 * 0.2 * normal,
            )
        } else {
            (300.0, omega_spin * geometry.radius, -0.2 * normal)
        };
        angle += precession / 128.0;
        let displacement = Complex64::from_polar(amplitude, angle);
        recorder.times.push(time);
        recorder.spins.push(omega_spin);
        states.push(ContactState {
            displacement,
            velocity: Complex64::new(0.0, precession) * displacement,
            penetration: amplitude - geometry.clearance,
            normal_force: normal,
            friction_force: friction,
            slip_velocity: slip,
            ..ContactState::default()
        });
    }
    recorder.contacts = vec![states];
    (recorder, geometry, law)
}

#[test]
fn track_transitions_of_a_constructed_transient_are_at_the_known_spins() {
    use rub_dynamics::{track_regimes, track_transitions, Regime, TransitionKind};
    // Run-up Ω = 4 + 0.5 t, rolling up to t = 5 (the sample at 5 included): the window
    // [4, 5] is whirl, [5, 6] whip (1 of its 129 samples rolls: utilisation 0.99 > 0.98
    // and mean slip 128/129 ΩR ≫ v_ε). The change is at the boundary t = 5, where
    // Ω = 6.5: the mean of the two window means (6.25 and 6.75, a linear spin's mean over
    // symmetric samples is its value at the centre) is exactly that, and the uncertainty
    // is window × Ω̇ = 0.5 rad/s. Tolerance 1e-12: sums of 129 samples in double precision.
    let (recorder, geometry, law) = constructed_record(|t| 4.0 + 0.5 * t, |t| t <= 5.0, 12.0);
    let track = track_regimes(&recorder, &[geometry], &[law], 1.0).unwrap();
    assert_eq!(track.len(), 12);
    let transitions = track_transitions(&track);
    assert_eq!(transitions.len(), 1, "{transitions:?}");
    let jump = transitions[0];
    assert_eq!(jump.kind, TransitionKind::JumpUp);
    assert_eq!((jump.from, jump.to), (Regime::Whirl, Regime::Whip));
    assert_eq!(jump.window_idx, 5);
    assert!(jump.rising);
    assert!((jump.time - 5.0).abs() < 1e-12);
    assert!((jump.spin - 6.5).abs() < 1e-12, "{}", jump.spin);
    assert!((jump.spin_uncertainty - 0.5).abs() < 1e-12);
    assert_eq!(
        rub_dynamics::transient_jumps(&track),
        (Some(jump.spin), None)
    );

    // Coast-down Ω = 10 − 0.5 t: whip up to t = 6, whirl on (6, 9], whip after: the
    // jump-down at Ω(6) = 7 (the window [6, 7] holds one slipping sample: mean slip
    // ΩR/129 = 5e-4 m/s < atanh(0.98) v_ε = 2.3e-3 m/s, utilisation 0.11, so it rolls),
    // then whirl is left falling at Ω(9) = 5.5.
    let (recorder, geometry, law) =
        constructed_record(|t| 10.0 - 0.5 * t, |t| t > 6.0 && t <= 9.0, 12.0);
    let track = track_regimes(&recorder, &[geometry], &[law], 1.0).unwrap();
    let transitions = track_transitions(&track);
    let kinds: Vec<TransitionKind> = transitions.iter().map(|t| t.kind).collect();
    assert_eq!(
        kinds,
        [TransitionKind::JumpDown, TransitionKind::LeavesWhirlFalling]
    );
    for (transition, (time, spin)) in transitions.iter().zip([(6.0, 7.0), (9.0, 5.5)]) {
        assert!(!transition.rising);
        assert!((transition.time - time).abs() < 1e-12);
        assert!(
            (transition.spin - spin).abs() < 1e-12,
            "{}",
            transition.spin
        );
        assert!((transition.spin_uncertainty - 0.5).abs() < 1e-12);
    }
    assert_eq!(
        rub_dynamics::transient_jumps(&track),
        (None, Some(transitions[0].spin))
    );
}
