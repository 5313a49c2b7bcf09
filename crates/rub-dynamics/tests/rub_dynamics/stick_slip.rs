//! The event-driven stick–slip integrator for set-valued Coulomb friction
//! (docs/dynamics.md "Set-valued Coulomb friction: the stick–slip integrator"):
//! a mass on a moving belt with an exact piecewise solution (stick, breakaway and slip
//! known in closed form, and the number and kind of switches), and black-case-a
//! (physics.md §2.1) in rolling whirl with the slip exactly on the constraint and in whip
//! above the window.

use crate::common;

use common::*;
use rub_dynamics::{
    analyse, integrate_stick_slip, simulate_coulomb, ContactRegime, CoulombMode, CoulombSystem,
    FrictionContact, FrictionLaw, IntegratorOptions, Method, OdeSystem, Recorder, Regime, StepSink,
    SwitchKind,
};

const MASS: f64 = 1.0;
const STIFFNESS: f64 = 1.0;
const DAMPING: f64 = 0.1;
/// `μN = 0.5 × 2 = 1`.
const FRICTION: f64 = 0.5;
const NORMAL: f64 = 2.0;
const BELT: f64 = 0.5;

/// `m ẍ + c ẋ + k x = F` on a belt at speed `V`: slip `v = ẋ − V`, Coulomb force `F`.
struct Belt {
    multiplier: f64,
}

impl OdeSystem for Belt {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _time: f64, state: &[f64], derivative: &mut [f64]) {
        let friction = -FRICTION * NORMAL * self.multiplier;
        derivative[0] = state[1];
        derivative[1] = (friction - DAMPING * state[1] - STIFFNESS * state[0]) / MASS;
    }
}

impl CoulombSystem for Belt {
    fn n_friction(&self) -> usize {
        1
    }
    fn set_multipliers(&mut self, multipliers: &[f64]) {
        self.multiplier = multipliers[0];
    }
    fn friction_contact(&mut self, _time: f64, state: &[f64], _contact: usize) -> FrictionContact {
        FrictionContact {
            normal_force: NORMAL,
            friction_coefficient: FRICTION,
            slip_velocity: state[1] - BELT,
            speed_scale: state[1].abs() + BELT,
        }
    }
    fn slip_rate(
        &mut self,
        _time: f64,
        _state: &[f64],
        derivative: &[f64],
        _contact: usize,
    ) -> f64 {
        derivative[1]
    }
    fn mobility(&mut self, _time: f64, _state: &[f64], _contact: usize, _other: usize) -> f64 {
        1.0 / MASS
    }
    fn add_friction(&mut self, _: f64, _: &[f64], _: usize, force: f64, derivative: &mut [f64]) {
        derivative[1] += force / MASS;
    }
    fn add_impulse(&mut self, _time: f64, _contact: usize, impulse: f64, state: &mut [f64]) {
        state[1] += impulse / MASS;
    }
    fn constraint_rate(&self, _time: f64) -> f64 {
        1.0
    }
}

#[derive(Default)]
struct Samples(Vec<(f64, f64, f64)>);

impl StepSink for Samples {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        self.0.push((time, state[0], state[1]));
    }
}

/// The damped oscillator `ẍ + cẋ + kx = f` (unit mass) from `(x₀, ẋ₀)` after `τ`:
/// `y = x − f/k = e^{−aτ}(y₀ cos ω_dτ + (ẏ₀ + a y₀)/ω_d sin ω_dτ)`, `a = c/2`.
fn oscillator(force: f64, start: (f64, f64), elapsed: f64) -> (f64, f64) {
    let a = DAMPING / (2.0 * MASS);
    let natural_sq = STIFFNESS / MASS;
    let damped = (natural_sq - a * a).sqrt();
    let equilibrium = force / STIFFNESS;
    let (y0, v0) = (start.0 - equilibrium, start.1);
    let decay = (-a * elapsed).exp();
    let (sin, cos) = (damped * elapsed).sin_cos();
    let position = decay * (y0 * cos + (v0 + a * y0) / damped * sin);
    let velocity = decay * (v0 * cos - (natural_sq * y0 + a * v0) / damped * sin);
    (equilibrium + position, velocity)
}

fn belt_options() -> IntegratorOptions {
    IntegratorOptions {
        method: Method::DormandPrince,
        relative_tolerance: 1e-10,
        absolute_tolerance: 1e-12,
        sample_interval: 0.01,
        ..IntegratorOptions::default()
    }
}

/// From rest the belt drags the mass (`v = −V`, `F = +μN`) until `ẋ = V` at `t₁`; there it
/// needs `F = kx₁ + cV < μN`, so it sticks and rides the belt, `x = x₁ + V(t − t₁)`, until
/// `kx + cV = μN` at `t₂ = t₁ + (x_b − x₁)/V`, `x_b = (μN − cV)/k`; then it slips back
/// (`F = +μN`), its velocity starting at its maximum `V` (`ẍ = 0` there) and never
/// reaching `V` again under the damping. Exactly two switches: a re-stick and a breakaway.
#[test]
fn a_mass_on_a_belt_sticks_breaks_away_and_slips_as_the_exact_solution_says() {
    let limit = FRICTION * NORMAL;
    // t₁: ẋ = V on the first slip phase, before the velocity peak (bisection).
    let a = DAMPING / (2.0 * MASS);
    let damped = (STIFFNESS / MASS - a * a).sqrt();
    let peak = (damped / a).atan() / damped;
    let t1 = bisect(0.0, peak, |t| oscillator(limit, (0.0, 0.0), t).1 - BELT);
    let x1 = oscillator(limit, (0.0, 0.0), t1).0;
    let breakaway_position = (limit - DAMPING * BELT) / STIFFNESS;
    assert!(
        STIFFNESS * x1 + DAMPING * BELT < limit,
        "the exact solution sticks at t₁"
    );
    let t2 = t1 + (breakaway_position - x1) / BELT;
    let end = t2 + 40.0;
    let mut belt = Belt { multiplier: 0.0 };
    let mut samples = Samples::default();
    let run = integrate_stick_slip(
        &mut belt,
        0.0,
        &[0.0, 0.0],
        end,
        &belt_options(),
        &mut samples,
    )
    .unwrap();
    assert_eq!(run.initial_modes, vec![CoulombMode::SlipBackward]);
    assert_eq!(run.final_modes, vec![CoulombMode::SlipBackward]);
    let kinds: Vec<SwitchKind> = run.switches.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, vec![SwitchKind::Restick, SwitchKind::Breakaway]);
    // The roots are located on DP5's dense output (to 1e-12 of the step), so their error
    // is the solution's: at rtol 1e-10 over ~5 units the position error is ~1e-10, the
    // breakaway time error that over V = 0.5. Measured below 1e-9; bound 1e-8.
    let (restick, breakaway) = (run.switches[0].time, run.switches[1].time);
    assert!((restick - t1).abs() < 1e-8, "re-stick {restick} vs {t1}");
    assert!(
        (breakaway - t2).abs() < 1e-8,
        "breakaway {breakaway} vs {t2}"
    );
    // On the stick segment the mass moves with the belt: the constraint is solved, with
    // the drift held at the integrator's error by the stabilisation (bound 1e-9 m/s).
    let mut checked = 0;
    for &(time, position, velocity) in &samples.0 {
        let expected = if time <= t1 {
            oscillator(limit, (0.0, 0.0), time)
        } else if time <= t2 {
            (x1 + BELT * (time - t1), BELT)
        } else {
            oscillator(limit, (breakaway_position, BELT), time - t2)
        };
        // Samples within 1e-6 of a switch are left out (the switch times differ by up to
        // 1e-8, and the velocity's slope there is O(1)).
        if (time - t1).abs() < 1e-6 || (time - t2).abs() < 1e-6 {
            continue;
        }
        let bound = if time > t1 && time <= t2 { 1e-9 } else { 1e-7 };
        assert!(
            (position - expected.0).abs() < bound && (velocity - expected.1).abs() < bound,
            "t = {time}: ({position}, {velocity}) vs {expected:?}"
        );
        checked += 1;
    }
    assert!(checked > 4_000, "{checked} samples");
}

/// A mass held far behind (`x₀ = −3`) by the spring: the belt drags it forward until
/// `ẋ = V`, where sticking would need `|kx + cV| > μN`, so it does not stick but slips
/// forward (`F = −μN`): the switch is a reversal, at the closed-form time.
#[test]
fn a_slip_that_reaches_zero_outside_the_cone_reverses() {
    let limit = FRICTION * NORMAL;
    let start = (-3.0, 0.0);
    let a = DAMPING / (2.0 * MASS);
    let damped = (STIFFNESS / MASS - a * a).sqrt();
    // The first phase (F = +μN) about x = 1 from −3: ẋ rises through V before its peak.
    let peak = (damped / a).atan() / damped;
    let t1 = bisect(0.0, peak, |t| oscillator(limit, start, t).1 - BELT);
    let x1 = oscillator(limit, start, t1).0;
    assert!(
        (STIFFNESS * x1 + DAMPING * BELT).abs() > limit,
        "outside the cone at t₁"
    );
    let mut belt = Belt { multiplier: 0.0 };
    let run = integrate_stick_slip(
        &mut belt,
        0.0,
        &[start.0, start.1],
        t1 + 0.5,
        &belt_options(),
        &mut Samples::default(),
    )
    .unwrap();
    assert_eq!(run.switches.len(), 1, "{:?}", run.switches);
    assert_eq!(run.switches[0].kind, SwitchKind::Reversal);
    // Located on the dense output: the solution's error at rtol 1e-10 (bound as above).
    assert!((run.switches[0].time - t1).abs() < 1e-8);
    assert_eq!(run.final_modes, vec![CoulombMode::SlipForward]);
    // After the reversal the slip is forward: F = −μN, the oscillator about −μN/k.
    let expected = oscillator(-limit, (x1, BELT), 0.5);
    let state = &run.integration.state;
    assert!((state[0] - expected.0).abs() < 1e-8 && (state[1] - expected.1).abs() < 1e-8);
}

fn black_run(spin: f64, end: f64) -> (rub_dynamics::RunAnalysis, Recorder, usize) {
    let mut model = black_case_a(spin, FrictionLaw::Coulomb);
    let start = black_rolling_state(&model, spin * RADIUS);
    let mut recorder = Recorder::new(1, vec![]);
    let settings = run_to(end, sampled(Method::Automatic, 1e-8, 1e-10, 0.05));
    let (report, switches) =
        simulate_coulomb(&mut model, &start, &settings, &mut recorder).unwrap();
    let reason = report.method_reason.as_deref().unwrap();
    assert!(
        reason.starts_with("event-driven stick–slip integrator"),
        "{reason}"
    );
    let analysis = analyse(
        &recorder,
        model.contact_geometries(),
        model.contact_laws(),
        end - 100.0,
        end,
    )
    .unwrap();
    (analysis, recorder, switches.len())
}

/// Inside the compliant window (physics.md §2.1) black-case-a settles on the rolling
/// whirl from the rigid-contact rolling start: the contact sticks, so the slip is zero on
/// the constraint and the precession is `−ΩR/|d|`, both to the constraint drift. The drift
/// obeys `ṡ = −κs + e(t)` (Baumgarte, `κ = ΩR/C`), `e` DP5's local error at rtol 1e-8, so
/// `|s| ~ e/κ`: measured max `|s|/(ΩR)` 1.8e-12 (0.0209) and 5.7e-10 (0.0305, nearer the
/// cone, `F_t/μN = 0.94`), bound 2e-9; the mean precession's relative error is the mean of
/// `s/(ΩR)` (`ω_inst = (s − ΩR)/|d|` exactly), bound 1e-9. The settled state is checked
/// against the compliant analytic whirl (its `|d|`, `N`, `F_t`) to 1e-6 of `N`: the orbit
/// is still settling (at 0.0305, next to the window edge, `F_t` differed by 1.4e-7 N after
/// 500 units).
#[test]
fn black_case_a_inside_the_window_sticks_on_the_rolling_whirl() {
    for spin in [0.0209, 0.0305] {
        let (analysis, recorder, _) = black_run(spin, 600.0);
        let contact = &analysis.contacts[0];
        assert_eq!(analysis.regime, Regime::Whirl, "Ω = {spin}");
        assert_eq!(contact.regime, ContactRegime::Rolling, "Ω = {spin}");
        let surface = spin * RADIUS;
        let rolling = -surface / contact.displacement.mean;
        let relative = (contact.mean_precession - rolling) / rolling;
        assert!(
            relative.abs() < 1e-9,
            "Ω = {spin}: ω relative error {relative:e}"
        );
        let window = recorder.times.iter().position(|&t| t >= 500.0).unwrap();
        let max_slip = recorder.contacts[0][window..]
            .iter()
            .map(|state| state.slip_velocity.abs())
            .fold(0.0, f64::max);
        assert!(
            max_slip / surface < 2e-9,
            "Ω = {spin}: max |s|/ΩR {:e}",
            max_slip / surface
        );
        let (distance, normal, friction) = compliant_rolling(spin);
        assert!((contact.displacement.mean - distance).abs() < 1e-6 * distance);
        assert!(
            (contact.normal_force.mean - normal).abs() < 1e-6 * normal,
            "Ω = {spin}: N {} vs {normal}",
            contact.normal_force.mean
        );
        assert!(
            (contact.friction_force.mean - friction).abs() < 1e-6 * normal,
            "Ω = {spin}: F {} vs {friction}",
            contact.friction_force.mean
        );
        assert!(friction.abs() < FRICTION * normal, "inside the cone");
    }
}

/// Above the window (0.035) the rolling start breaks away and the orbit settles on whip
/// precessing near the band edge `W₁ = 1.51169` (within 1 %, as the regularised run),
/// a stick–slip whip: the contact still re-sticks for parts of each cycle, so switches
/// keep coming while the window is labelled slipping, and the system state is a
/// modulated whip (physics.md §4: it rolls on more than 1 % of its samples).
#[test]
fn black_case_a_above_the_window_whips() {
    let (analysis, _, switches) = black_run(0.035, 400.0);
    let contact = &analysis.contacts[0];
    assert_eq!(analysis.regime, Regime::ModulatedWhip);
    assert!(contact.rolling_fraction > 0.01 && contact.rolling_fraction < 0.5);
    assert_eq!(contact.regime, ContactRegime::SlippingForward);
    assert!(
        (contact.mean_precession.abs() - WHIP_ROOT).abs() < 0.01 * WHIP_ROOT,
        "ω {}",
        contact.mean_precession
    );
    assert!(switches > 10, "{switches} switches");
}
