//! Friction-oscillator references with exact solutions (physics.md §5): a unit oscillator
//! with viscous and dry friction, then with positional friction `a|x| sgn(ẋ)` added, loaded
//! instantly by a constant force `P` from rest. Between stops each half cycle is a linear
//! damped oscillator about a shifted equilibrium (the method of adding solutions), so the
//! stop positions, half-cycle durations and the number of half cycles follow exactly. The
//! integration uses the crate's own `tanh` friction law.

use crate::common;

use rub_dynamics::{integrate, FrictionLaw, IntegratorOptions, Method, OdeSystem, StepSink};

const MASS: f64 = 1.0;
const STIFFNESS: f64 = 1.0;
const DAMPING: f64 = 0.05;
const DRY_FRICTION: f64 = 0.05;
const LOAD: f64 = 1.0;

/// `m ẍ + c ẋ + k x + (F_d + a|x|) φ(ẋ) = P`, with `φ` the crate's regularised sign.
struct Oscillator {
    positional: f64,
    friction: FrictionLaw,
}

impl OdeSystem for Oscillator {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _time: f64, state: &[f64], derivative: &mut [f64]) {
        let (sign, _) = self.friction.multiplier(state[1]).unwrap();
        let friction = (DRY_FRICTION + self.positional * state[0].abs()) * sign;
        derivative[0] = state[1];
        derivative[1] = (LOAD - DAMPING * state[1] - STIFFNESS * state[0] - friction) / MASS;
    }
    fn n_events(&self) -> usize {
        1
    }
    /// The stops: `ẋ = 0`.
    fn events(&mut self, _time: f64, state: &[f64], values: &mut [f64]) {
        values[0] = state[1];
    }
}

#[derive(Default)]
struct Stops {
    stops: Vec<(f64, f64)>,
}

impl StepSink for Stops {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {}
    fn on_event(&mut self, _event_idx: usize, _rising: bool, time: f64, state: &[f64]) {
        self.stops.push((time, state[0]));
    }
}

/// Exact stops `(t_j, x_j)`: half cycle `j` moves in direction `s = ±1` and obeys
/// `m ẍ + c ẋ + (k + s a) x = P − s F_d` (x > 0 throughout, so |x| = x), i.e. a damped
/// oscillation about `x_e = (P − sF_d)/(k + sa)` that stops after `π/ω_d` at
/// `x_e − (x_0 − x_e) e^{−ζω_n π/ω_d}`. It sticks for good when `|P − k x| ≤ F_d + a|x|`.
fn exact_stops(positional: f64) -> Vec<(f64, f64)> {
    let (mut time, mut position) = (0.0, 0.0);
    let mut stops = Vec::new();
    loop {
        let residual = LOAD - STIFFNESS * position;
        if !stops.is_empty() && residual.abs() <= DRY_FRICTION + positional * position.abs() {
            return stops;
        }
        let direction = residual.signum();
        let stiffness = STIFFNESS + direction * positional;
        let equilibrium = (LOAD - direction * DRY_FRICTION) / stiffness;
        let natural = (stiffness / MASS).sqrt();
        let ratio = DAMPING / (2.0 * (stiffness * MASS).sqrt());
        let damped = natural * (1.0 - ratio * ratio).sqrt();
        let duration = std::f64::consts::PI / damped;
        position = equilibrium - (position - equilibrium) * (-ratio * natural * duration).exp();
        time += duration;
        assert!(position > 0.0, "the exact solution assumes x > 0");
        stops.push((time, position));
    }
}

/// `name`: the case's name in its work snapshots.
fn check(name: &str, positional: f64, expected_half_cycles: usize) {
    for method in common::INTEGRATORS {
        check_with(name, method, positional, expected_half_cycles);
    }
}

fn check_with(name: &str, method: Method, positional: f64, expected_half_cycles: usize) {
    let exact = exact_stops(positional);
    assert_eq!(exact.len(), expected_half_cycles);
    // v_ε = 1e-5 (velocities ~1): tanh departs from sgn only while |ẋ| ≲ 3v_ε, i.e. for
    // ~3v_ε/|ẍ| ≈ 1e-4 s around each stop, which shifts a stop by O(v_ε) in time and
    // O(v_ε²/ẍ) in position; after the last stop the body creeps at ≈ v_ε, so the final
    // stop is compared before the creep matters. Tolerance 1e-4 in both.
    let slip_scale = 1e-5;
    let mut oscillator = Oscillator {
        positional,
        friction: FrictionLaw::Tanh { slip_scale },
    };
    let options = IntegratorOptions {
        method,
        relative_tolerance: 1e-10,
        absolute_tolerance: 1e-12,
        sample_interval: 1.0,
        ..IntegratorOptions::default()
    };
    let end_time = exact.last().unwrap().0 + 5.0;
    let mut stops = Stops::default();
    let run = integrate(
        &mut oscillator,
        0.0,
        &[0.0, 0.0],
        end_time,
        &options,
        &mut stops,
    )
    .unwrap();
    assert_eq!(
        stops.stops.len(),
        exact.len(),
        "{method:?}: half cycles: {:?} vs {exact:?}",
        stops.stops
    );
    let mut previous_time = 0.0;
    let mut previous_exact_time = 0.0;
    for ((time, position), (exact_time, exact_position)) in stops.stops.iter().zip(&exact) {
        assert!(
            (position - exact_position).abs() < 1e-4,
            "{method:?}: stop at {position} vs {exact_position}"
        );
        let duration = time - previous_time;
        let exact_duration = exact_time - previous_exact_time;
        assert!(
            (duration - exact_duration).abs() < 1e-4,
            "{method:?}: half cycle {duration} vs {exact_duration}"
        );
        previous_time = *time;
        previous_exact_time = *exact_time;
    }
    // The dynamic factor x_max/x_static is below two (physics.md §5).
    assert!(exact[0].1 / (LOAD / STIFFNESS) < 2.0);
    // Work: the friction slope F_d/v_ε = 5e3 limits DP5 to h ≈ 3.3/5e3 near stops;
    // L-stable RODAS4 is not limited there and takes 1.4× (dry) to 7× (positional) fewer
    // steps.
    common::assert_work!(
        format!("{name}_{method:?}"),
        "the work through the stops of a dry-friction oscillator: step control at the \
         friction slope F_d/v_ε",
        run.stats
    );
}

#[test]
fn viscous_and_dry_friction_oscillator_stops_where_the_exact_solution_does() {
    check("dry", 0.0, 7);
}

#[test]
fn added_positional_friction_changes_each_half_cycle_as_the_exact_solution_says() {
    check("positional", 0.05, 4);
}
