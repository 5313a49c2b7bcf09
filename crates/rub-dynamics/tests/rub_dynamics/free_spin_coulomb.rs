//! The free spin (physics.md §6) with set-valued Coulomb friction (physics.md §3): the
//! event-driven stick–slip integrator with `Ω` a state (docs/dynamics.md).
//!
//! * a driven black-case-a rolling whirl sticks at every sample; the recorded constraint
//!   torque integrates to the recorded change of `Ω`, the friction does no net work (the
//!   slip is zero) and the energy balance closes: drive work = kinetic and potential
//!   energy change + damper and normal-contact dissipation;
//! * a coast-down with tanh friction at `v_ε` = 1e-3, 1e-4 and 1e-5 of `ΩR` converges to the
//!   Coulomb run, to first order in `v_ε`.

use crate::common;

use common::{black_case_a, black_rolling_state, compliant_rolling, CLEARANCE, RADIUS};
use rub_dynamics::{
    DriveTorque, FreeSpin, FrictionLaw, Method, Observer, Sample, SimulationSettings,
};

/// Per sample: time, `Ω`, the summed spin torque of the contact states, the Coulomb mode
/// (`bristle`: 0 stick) and the relative error of the rolling precession `−ΩR/|d|`.
#[derive(Default)]
struct SpinLog {
    times: Vec<f64>,
    spins: Vec<f64>,
    torques: Vec<f64>,
    modes: Vec<f64>,
    rolling_errors: Vec<f64>,
}

impl Observer for SpinLog {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        self.times.push(sample.time);
        self.spins.push(sample.spin);
        self.torques
            .push(sample.contacts.iter().map(|c| c.spin_torque).sum::<f64>());
        let contact = sample.contacts[0];
        self.modes.push(contact.bristle);
        let precession = (contact.velocity / contact.displacement).im;
        let rolling = -sample.spin * RADIUS / contact.displacement.norm();
        self.rolling_errors
            .push(((precession - rolling) / rolling).abs());
    }
}

/// A run over `[0, end_time]` with `method` at rtol 1e-10, atol 1e-12.
fn settings(end_time: f64, method: Method, sample_interval: f64) -> SimulationSettings {
    common::run_to(
        end_time,
        common::sampled(method, 1e-10, 1e-12, sample_interval),
    )
}

/// The rolling orbit at `Ω`, pressed to the compliant `|d|`, after `SETTLE` units at the
/// prescribed spin with Coulomb friction (the start's normal transient has died out).
fn settled_rolling_state(spin: f64) -> Vec<f64> {
    let mut prescribed = black_case_a(spin, FrictionLaw::Coulomb);
    let (distance, _, _) = compliant_rolling(spin);
    let start: Vec<f64> = black_rolling_state(&prescribed, RADIUS * spin)
        .iter()
        .map(|value| value * distance / CLEARANCE)
        .collect();
    rub_dynamics::simulate(
        &mut prescribed,
        &start,
        &settings(SETTLE, Method::Automatic, SETTLE),
        &mut rub_dynamics::NullObserver,
    )
    .unwrap()
    .final_state
}

/// Settling time of the prescribed-spin start (units).
const SETTLE: f64 = 20.0;

/// Spin inside the compliant whirl window (physics.md §2.1).
const SPIN: f64 = 0.025;

fn free_spin(friction: FrictionLaw, inertia: f64, drive: DriveTorque) -> FreeSpin {
    common::free_black_case_a(black_case_a(SPIN, friction), inertia, drive)
}

#[test]
fn a_driven_coulomb_free_spin_rolls_and_its_energy_balance_closes() {
    // Drive = twice the braking torque of the compliant rolling whirl, |R F_t|: Ω rises
    // (by 0.9 % over the run at I_p = 2e5) and the orbit follows it, sticking.
    let (_, _, friction) = compliant_rolling(SPIN);
    let braking = RADIUS * friction;
    assert!(braking < 0.0, "the rolling contact brakes");
    let inertia = 2e5;
    let mut free = free_spin(
        FrictionLaw::Coulomb,
        inertia,
        DriveTorque::Constant {
            torque: -2.0 * braking,
        },
    );
    let lateral_state = settled_rolling_state(SPIN);
    let state = free.initial_state(&lateral_state, SPIN).unwrap();
    let mut log = SpinLog::default();
    let report = free
        .simulate(&state, &settings(20.0, Method::Automatic, 0.01), &mut log)
        .unwrap();
    let reason = report.simulation.method_reason.as_deref().unwrap();
    assert!(
        reason.starts_with("event-driven stick–slip integrator"),
        "{reason}"
    );
    assert!(report.final_spin > 1.002 * SPIN, "the drive wins: Ω rises");
    // (a) The contact sticks at every sample, and the precession is −ΩR/|d| to the
    // constraint drift: Baumgarte at κ = ΩR/C with DP5's local error at rtol 1e-10 keeps
    // |s|/(ΩR) ≲ 1e-11 (measured 2.1e-13; the prescribed-spin runs measure 1.8e-12 at
    // rtol 1e-8); 1e-8.
    assert!(log.modes.iter().all(|m| *m == 0.0), "every sample sticks");
    let worst = log.rolling_errors.iter().cloned().fold(0.0, f64::max);
    assert!(worst < 1e-8, "rolling error {worst}");
    // (b) Independently of the right-hand side: the recorded Ω(t) is the integral of the
    // recorded constraint torque plus the drive, Ω(t_k) − Ω(0) = ∫(T + ΣRF_t) dt/I_p, by
    // Simpson's rule on sample pairs (h = 0.01: error h⁴/180·|T''''|·t/I_p ≈ 1e-16 with
    // |T''''| ≲ |T|ω⁴), to 1e-6 of the run's speed change (the integrator's error in Ω,
    // rtol·Ω per step over ≈ 1e4 steps, ≲ 3e-8 of it).
    let torque = |k: usize| -2.0 * braking + log.torques[k];
    common::assert_spin_integrates_torque((&log.times, &log.spins), torque, inertia);
    // (c) Rolling friction does no net work: its power on the spin (R F_t Ω) and on the
    // lateral motion (F_t t·ḋ) sum to F_t s, s the slip, zero on the constraint. The sum
    // is the drift |s|/(ΩR) ≲ 1e-11 of each part (measured 2.6e-14): 1e-8.
    let energy = report.energy;
    assert!(energy.friction_spin_work < 0.0, "{energy:?}");
    assert!(
        energy.friction_work().abs() <= 1e-8 * energy.friction_spin_work.abs(),
        "friction work {} of spin work {}",
        energy.friction_work(),
        energy.friction_spin_work
    );
    // (d) The balance closes: drive work = ΔE + damper and normal dissipation. Each term
    // carries the integrator's local error, ≲ rtol per step; 1e-7 of the scale = 1000 rtol
    // (measured 5.3e-12; the tanh free-spin balance measures 1.6e-10 at rtol 1e-9).
    assert!(energy.drive_work > 0.0 && energy.damper_dissipation > 0.0);
    common::assert_balance_closes(&energy, 1e-7, "driven Coulomb free spin");
}

#[test]
fn a_tanh_coast_down_converges_to_the_coulomb_one_as_v_eps_falls() {
    // Coast-down from the settled rolling whirl, no drive, I_p = 2e4 (Ω falls ≈ 1 % in
    // 3 units). The tanh contact creeps, s ≈ v_ε atanh(F_t/μN) (physics.md §4), which moves
    // the orbit's precession, forces and so its braking torque by O(v_ε/ΩR): the final
    // spins approach the Coulomb one linearly in v_ε.
    let inertia = 2e4;
    let end = 3.0;
    let lateral_state = settled_rolling_state(SPIN);
    let run = |friction: FrictionLaw, method: Method| {
        let mut free = free_spin(friction, inertia, DriveTorque::None);
        let state = free.initial_state(&lateral_state, SPIN).unwrap();
        free.simulate(
            &state,
            &settings(end, method, end),
            &mut rub_dynamics::NullObserver,
        )
        .unwrap()
        .final_spin
    };
    let exact = run(FrictionLaw::Coulomb, Method::Automatic);
    assert!(exact < 0.995 * SPIN, "friction brakes: {exact}");
    let errors: Vec<f64> = [1e-3, 1e-4, 1e-5]
        .iter()
        .map(|relative| {
            let spin = run(
                FrictionLaw::Tanh {
                    slip_scale: relative * SPIN * RADIUS,
                },
                Method::Bdf,
            );
            (spin - exact).abs()
        })
        .collect();
    // First order: each decade of v_ε divides the difference by 10 (measured 9.93 and
    // 9.99, the differences 2.2e-6, 2.2e-7, 2.2e-8 rad/s); the ratio is asked within
    // 8–12, and the last difference within 2e-4 of the run's speed change (measured 8e-5).
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((8.0..12.0).contains(&ratio), "not first order: {errors:?}");
    }
    assert!(
        errors[2] < 2e-4 * (SPIN - exact),
        "{errors:?} against the change {}",
        SPIN - exact
    );
}
