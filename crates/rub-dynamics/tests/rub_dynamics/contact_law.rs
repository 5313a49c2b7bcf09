//! The contact law against exact results and properties (physics.md §3): the
//! Hunt–Crossley-family restitution relation for a single impact, analytic Jacobians
//! against central differences, the friction cone `|F_t| ≤ μN`, invariance under a rotation
//! of the frame, and no energy gain without spin.

use crate::common;
use common::penalty_law;

use proptest::prelude::*;
use rub_dynamics::{
    contact::tanh, contact_force, evaluate_contact, integrate, ContactGeometry, ContactKinematics,
    ContactLaw, ContactResponse, FrictionLaw, IntegratorOptions, Method, NormalDamping, OdeSystem,
    StepSink,
};

/// The contact's response to a particle at `displacement` moving at `velocity` against
/// a fixed stator that does not spin (no bristle).
fn without_spin(
    law: &ContactLaw,
    geometry: &ContactGeometry,
    displacement: [f64; 2],
    velocity: [f64; 2],
) -> ContactResponse {
    let kinematics = ContactKinematics {
        displacement,
        velocity,
        spin: 0.0,
        bristle: 0.0,
    };
    evaluate_contact(law, geometry, &kinematics)
}

/// A unit particle moving along +x into a contact at `x = C` (stator fixed): the impact problem.
struct Impact {
    law: ContactLaw,
    geometry: ContactGeometry,
    mass: f64,
}

impl OdeSystem for Impact {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _time: f64, state: &[f64], derivative: &mut [f64]) {
        let response = without_spin(&self.law, &self.geometry, [state[0], 0.0], [state[1], 0.0]);
        derivative[0] = state[1];
        derivative[1] = response.force[0] / self.mass;
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, _time: f64, state: &[f64], values: &mut [f64]) {
        values[0] = state[0].abs() - self.geometry.clearance;
    }
}

#[derive(Default)]
struct EventVelocities {
    velocities: Vec<(bool, f64)>,
}

impl StepSink for EventVelocities {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {}
    fn on_event(&mut self, _event_idx: usize, rising: bool, _time: f64, state: &[f64]) {
        self.velocities.push((rising, state[1]));
    }
}

/// Exact rebound speed: `χv⁻ − ln(1 + χv⁻) = −χv⁺ − ln(1 − χv⁺)`, `0 < χv⁺ < 1`, by bisection.
fn exact_rebound_speed(hysteresis: f64, approach_speed: f64) -> f64 {
    let left = hysteresis * approach_speed - (1.0 + hysteresis * approach_speed).ln();
    common::bisect(0.0, (1.0 - 1e-15) / hysteresis, |rebound| {
        -hysteresis * rebound - (1.0 - hysteresis * rebound).ln() - left
    })
}

#[test]
fn single_impact_restitution_matches_the_exact_relation_for_every_law_stiffness_and_exponent() {
    for method in common::INTEGRATORS {
        restitution_with(method);
    }
}

fn restitution_with(method: rub_dynamics::Method) {
    let approach_speed = 1.0;
    let dampings = [
        NormalDamping::HuntCrossley {
            restitution: 0.8,
            approach_speed,
        },
        NormalDamping::LankaraniNikravesh {
            restitution: 0.6,
            approach_speed,
        },
        NormalDamping::Flores {
            restitution: 0.7,
            approach_speed,
        },
        NormalDamping::FixedAlpha { alpha: 0.2 },
    ];
    let mut total = rub_dynamics::StepStats::default();
    for damping in dampings {
        for stiffness in [1e3, 1e6] {
            for exponent in [1.0, 1.5, 2.0] {
                let law = penalty_law(
                    stiffness,
                    exponent,
                    damping,
                    FrictionLaw::Tanh { slip_scale: 1e-3 },
                );
                let mut impact = Impact {
                    law,
                    geometry: ContactGeometry {
                        radius: 0.0,
                        clearance: 1.0,
                        friction_coefficient: 0.0,
                    },
                    mass: 1.0,
                };
                let options = IntegratorOptions {
                    method,
                    relative_tolerance: 1e-11,
                    absolute_tolerance: 1e-13,
                    sample_interval: 1.0,
                    ..IntegratorOptions::default()
                };
                let mut sink = EventVelocities::default();
                let run = integrate(
                    &mut impact,
                    0.0,
                    &[0.9, approach_speed],
                    1.0,
                    &options,
                    &mut sink,
                )
                .unwrap();
                assert_eq!(
                    sink.velocities.len(),
                    2,
                    "one onset, one offset: {:?}",
                    sink.velocities
                );
                assert!(sink.velocities[0].0 && !sink.velocities[1].0);
                let measured = -sink.velocities[1].1 / sink.velocities[0].1;
                let hysteresis = damping.hysteresis_factor();
                let exact =
                    exact_rebound_speed(hysteresis, sink.velocities[0].1) / sink.velocities[0].1;
                // e is fixed by the exact relation, independent of k and n; the integration
                // error at rtol 1e-11 is ~1e-9, far inside the 1e-3 asked for.
                assert!(
                    (measured - exact).abs() < 1e-6,
                    "{method:?} {damping:?} k {stiffness} n {exponent}: e {measured} vs exact {exact}"
                );
                // The `restitution` key is the restitution the contact achieves: measured
                // against the configured `e`, same integration error bound.
                if let Some(configured) = configured_restitution(&damping) {
                    assert!(
                        (measured - configured).abs() < 1e-6,
                        "{method:?} {damping:?} k {stiffness} n {exponent}: achieved e {measured}, configured {configured}"
                    );
                }
                total += run.stats;
            }
        }
    }
    // The work of 24 impacts. The located onset keeps the kink out of the steps; the
    // rejections (about 10 an impact) are the controller cutting the free-flight step down
    // to the contact's time scale (a factor ≥ 0.2 per rejection, from ~0.1 to ~1e-4).
    // RODAS4 (order 4 at rtol 1e-11) takes about 5× DP5's steps; its ~80 rejections an
    // impact include trials whose stages overflow deep in the k = 1e6 contact.
    common::assert_work!(
        format!("impacts_{method:?}"),
        "the summed work of 24 single impacts: event location at contact onset and the \
         step control across the contact's time scale",
        total
    );
}

/// The `e` of an `e`-based rule.
fn configured_restitution(damping: &NormalDamping) -> Option<f64> {
    match *damping {
        NormalDamping::HuntCrossley { restitution, .. }
        | NormalDamping::LankaraniNikravesh { restitution, .. }
        | NormalDamping::Flores { restitution, .. } => Some(restitution),
        _ => None,
    }
}

#[test]
fn configured_restitution_is_achieved_and_the_textbook_rules_are_not() {
    for e in [0.05, 0.3, 0.6, 0.8, 0.95, 0.999, 1.0] {
        for approach_speed in [1e-3, 1.0, 40.0] {
            for damping in [
                NormalDamping::HuntCrossley {
                    restitution: e,
                    approach_speed,
                },
                NormalDamping::LankaraniNikravesh {
                    restitution: e,
                    approach_speed,
                },
                NormalDamping::Flores {
                    restitution: e,
                    approach_speed,
                },
            ] {
                let achieved =
                    rub_dynamics::achieved_restitution(damping.hysteresis_factor(), approach_speed);
                // Two bisections to the spacing of doubles; the relation's terms are O(1).
                assert!(
                    (achieved - e).abs() < 1e-10,
                    "{damping:?}: achieved {achieved}"
                );
            }
        }
    }
    // The textbook closed forms at e = 0.8 against the relation solved independently
    // (scipy brentq on the same equation): 0.83287, 0.84710, 0.78854.
    for (damping, expected) in [
        (
            NormalDamping::HuntCrossley {
                restitution: 0.8,
                approach_speed: 1.0,
            },
            0.832_869_792,
        ),
        (
            NormalDamping::LankaraniNikravesh {
                restitution: 0.8,
                approach_speed: 1.0,
            },
            0.847_102_280,
        ),
        (
            NormalDamping::Flores {
                restitution: 0.8,
                approach_speed: 1.0,
            },
            0.788_539_126,
        ),
    ] {
        let achieved =
            rub_dynamics::achieved_restitution(damping.textbook_hysteresis_factor(), 1.0);
        assert!(
            (achieved - expected).abs() < 1e-8,
            "{damping:?}: {achieved}"
        );
    }
}

/// The properties' law: `k = 500`, the continuous-rub damping of `alpha`.
fn law(friction: FrictionLaw, exponent: f64, alpha: f64) -> ContactLaw {
    penalty_law(
        500.0,
        exponent,
        NormalDamping::FixedAlpha { alpha },
        friction,
    )
}

fn friction_laws(slip_scale: f64) -> [FrictionLaw; 4] {
    [
        FrictionLaw::Tanh { slip_scale },
        FrictionLaw::LinearSaturated { slip_scale },
        FrictionLaw::Stribeck {
            slip_scale,
            stribeck_speed: 3.0 * slip_scale,
            static_to_kinetic: 1.4,
        },
        FrictionLaw::ElasticPlastic {
            breakaway_displacement: 1e-3,
        },
    ]
}

const GEOMETRY: ContactGeometry = ContactGeometry {
    radius: 0.05,
    clearance: 1e-3,
    friction_coefficient: 0.3,
};

fn kinematics(
    radius: f64,
    angle: f64,
    velocity: [f64; 2],
    spin: f64,
    bristle: f64,
) -> ContactKinematics {
    ContactKinematics {
        displacement: [radius * angle.cos(), radius * angle.sin()],
        velocity,
        spin,
        bristle,
    }
}

/// The responses on [`GEOMETRY`] at `base` nudged by `+step` and by `−step` (`nudge` adds
/// its second argument to the coordinate differenced), for a central difference.
fn nudged(
    law: &ContactLaw,
    base: ContactKinematics,
    step: f64,
    nudge: impl Fn(&mut ContactKinematics, f64),
) -> (ContactResponse, ContactResponse) {
    let (mut plus, mut minus) = (base, base);
    nudge(&mut plus, step);
    nudge(&mut minus, -step);
    let response = |kinematics: &ContactKinematics| evaluate_contact(law, &GEOMETRY, kinematics);
    (response(&plus), response(&minus))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn analytic_jacobians_match_central_differences(
        law_idx in 0usize..4,
        exponent in 1.0f64..2.0,
        penetration in 1e-6f64..5e-5,
        angle in 0.0f64..std::f64::consts::TAU,
        vx in -0.05f64..0.05,
        vy in -0.05f64..0.05,
        spin in -2.0f64..2.0,
        bristle in -0.9f64..0.9,
    ) {
        let slip_scale = 0.01;
        let contact_law = law(friction_laws(slip_scale)[law_idx], exponent, 0.5);
        let base = kinematics(GEOMETRY.clearance + penetration, angle, [vx, vy], spin, bristle);
        let response = evaluate_contact(&contact_law, &GEOMETRY, &base);
        // Keep away from the kinks of the clip (N = 0) and of the linear saturation.
        prop_assume!(1.0 + 0.75 * response.penetration_rate > 0.05);
        if law_idx == 1 {
            prop_assume!((response.slip_velocity.abs() - slip_scale).abs() > 1e-3);
        }
        if law_idx == 3 {
            prop_assume!(response.slip_velocity.abs() > 1e-4);
        }
        let displacement_step = 1e-9;
        let velocity_step = 1e-7;
        for axis in 0..2 {
            let (fp, fm) = nudged(&contact_law, base, displacement_step, |k, h| k.displacement[axis] += h);
            for row in 0..2 {
                let numeric = (fp.force[row] - fm.force[row]) / (2.0 * displacement_step);
                let analytic = response.jacobian_displacement[row][axis];
                prop_assert!((numeric - analytic).abs() <= 1e-4 * analytic.abs().max(1.0), "dF{row}/dd{axis}: {analytic} vs {numeric}");
            }
            let numeric_rate = (fp.bristle_rate - fm.bristle_rate) / (2.0 * displacement_step);
            prop_assert!((numeric_rate - response.bristle_rate_displacement[axis]).abs() <= 1e-4 * numeric_rate.abs().max(1.0));
            let (fp, fm) = nudged(&contact_law, base, velocity_step, |k, h| k.velocity[axis] += h);
            for row in 0..2 {
                let numeric = (fp.force[row] - fm.force[row]) / (2.0 * velocity_step);
                let analytic = response.jacobian_velocity[row][axis];
                prop_assert!((numeric - analytic).abs() <= 1e-4 * analytic.abs().max(1e-2), "dF{row}/dv{axis}: {analytic} vs {numeric}");
            }
            let numeric_rate = (fp.bristle_rate - fm.bristle_rate) / (2.0 * velocity_step);
            prop_assert!((numeric_rate - response.bristle_rate_velocity[axis]).abs() <= 1e-4 * numeric_rate.abs().max(1.0));
        }
        if law_idx == 3 {
            let step = 1e-6;
            let (fp, fm) = nudged(&contact_law, base, step, |k, h| k.bristle += h);
            for row in 0..2 {
                let numeric = (fp.force[row] - fm.force[row]) / (2.0 * step);
                prop_assert!((numeric - response.jacobian_bristle[row]).abs() <= 1e-6 * numeric.abs().max(1.0));
            }
            let numeric_rate = (fp.bristle_rate - fm.bristle_rate) / (2.0 * step);
            prop_assert!((numeric_rate - response.bristle_rate_bristle).abs() <= 1e-6 * numeric_rate.abs().max(1.0));
        }
    }

    /// The right-hand side's force-only path is the full law's arithmetic with the
    /// Jacobians left out: every value it returns is bit-for-bit the same.
    #[test]
    fn the_force_only_path_returns_the_full_laws_values_exactly(
        law_idx in 0usize..4,
        exponent in 1.0f64..2.0,
        penetration in -1e-4f64..1e-4,
        angle in 0.0f64..std::f64::consts::TAU,
        vx in -1.0f64..1.0,
        vy in -1.0f64..1.0,
        spin in -50.0f64..50.0,
        bristle in -1.0f64..1.0,
    ) {
        let contact_law = law(friction_laws(1e-3)[law_idx], exponent, 2.0);
        let state = kinematics(GEOMETRY.clearance + penetration, angle, [vx, vy], spin, bristle);
        let full = evaluate_contact(&contact_law, &GEOMETRY, &state);
        let fast = contact_force(&contact_law, &GEOMETRY, &state);
        let values = |r: &rub_dynamics::ContactResponse| [r.force[0], r.force[1], r.normal_force, r.friction_force, r.penetration, r.penetration_rate, r.slip_velocity, r.drag_torque, r.bristle_rate].map(f64::to_bits);
        prop_assert_eq!(values(&full), values(&fast));
    }

    #[test]
    fn friction_stays_inside_the_cone_and_the_normal_force_never_pulls(
        law_idx in 0usize..4,
        penetration in -1e-4f64..1e-4,
        angle in 0.0f64..std::f64::consts::TAU,
        vx in -1.0f64..1.0,
        vy in -1.0f64..1.0,
        spin in -50.0f64..50.0,
        bristle in -1.0f64..1.0,
    ) {
        let friction = friction_laws(1e-3)[law_idx];
        let response = evaluate_contact(&law(friction, 1.5, 2.0), &GEOMETRY, &kinematics(GEOMETRY.clearance + penetration, angle, [vx, vy], spin, bristle));
        prop_assert!(response.normal_force >= 0.0);
        let cone = friction.peak_ratio() * GEOMETRY.friction_coefficient * response.normal_force;
        prop_assert!(response.friction_force.abs() <= cone * (1.0 + 1e-12), "{} > {}", response.friction_force, cone);
        prop_assert!((response.drag_torque - GEOMETRY.radius * response.friction_force.abs()).abs() <= 1e-12 * response.drag_torque.max(1.0));
        if penetration <= 0.0 {
            prop_assert_eq!(response.force, [0.0, 0.0]);
        }
    }

    #[test]
    fn the_law_is_invariant_under_a_rotation_of_the_frame(
        law_idx in 0usize..4,
        penetration in 1e-7f64..1e-4,
        angle in 0.0f64..std::f64::consts::TAU,
        rotation in 0.0f64..std::f64::consts::TAU,
        vx in -0.1f64..0.1,
        vy in -0.1f64..0.1,
        spin in -5.0f64..5.0,
        bristle in -1.0f64..1.0,
    ) {
        let contact_law = law(friction_laws(1e-2)[law_idx], 1.0, 1.0);
        let (cos, sin) = (rotation.cos(), rotation.sin());
        let rotate = |v: [f64; 2]| [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]];
        let base = kinematics(GEOMETRY.clearance + penetration, angle, [vx, vy], spin, bristle);
        let mut turned = base;
        turned.displacement = rotate(base.displacement);
        turned.velocity = rotate(base.velocity);
        let original = evaluate_contact(&contact_law, &GEOMETRY, &base);
        let rotated = evaluate_contact(&contact_law, &GEOMETRY, &turned);
        let expected = rotate(original.force);
        let scale = original.normal_force.max(1e-12);
        for axis in 0..2 {
            prop_assert!((rotated.force[axis] - expected[axis]).abs() <= 1e-9 * scale);
        }
        prop_assert!((rotated.normal_force - original.normal_force).abs() <= 1e-9 * scale);
        prop_assert!((rotated.slip_velocity - original.slip_velocity).abs() <= 1e-12);
        prop_assert!((rotated.bristle_rate - original.bristle_rate).abs() <= 1e-9 * original.bristle_rate.abs().max(1.0));
    }

    #[test]
    fn without_spin_the_contact_only_dissipates(
        law_idx in 0usize..3,
        exponent in 1.0f64..2.0,
        penetration in 1e-7f64..1e-4,
        angle in 0.0f64..std::f64::consts::TAU,
        vx in -1.0f64..1.0,
        vy in -1.0f64..1.0,
    ) {
        // Power of the non-conservative part: F·ḋ + k δⁿ δ̇ ≤ 0 (the elastic part k δⁿ is
        // the gradient of the potential k δⁿ⁺¹/(n+1)).
        let contact_law = law(friction_laws(1e-2)[law_idx], exponent, 1.0);
        let response = evaluate_contact(&contact_law, &GEOMETRY, &kinematics(GEOMETRY.clearance + penetration, angle, [vx, vy], 0.0, 0.0));
        let power = response.force[0] * vx + response.force[1] * vy;
        let elastic = if response.normal_force > 0.0 { 500.0 * penetration.powf(exponent) * response.penetration_rate } else { 0.0 };
        prop_assert!(power + elastic <= 1e-12, "power {power} + elastic {elastic}");
    }
}

/// A particle in a round hole (stator fixed, no spin) thrown obliquely: over many rubbing
/// impacts the energy `½m|ḋ|² + k δ₊ⁿ⁺¹/(n+1)` never rises.
struct Hole {
    law: ContactLaw,
}

impl OdeSystem for Hole {
    fn dimension(&self) -> usize {
        4
    }
    fn rhs(&mut self, _time: f64, state: &[f64], derivative: &mut [f64]) {
        let response = without_spin(
            &self.law,
            &GEOMETRY,
            [state[0], state[1]],
            [state[2], state[3]],
        );
        derivative[0] = state[2];
        derivative[1] = state[3];
        derivative[2] = response.force[0];
        derivative[3] = response.force[1];
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, _time: f64, state: &[f64], values: &mut [f64]) {
        values[0] = state[0].hypot(state[1]) - GEOMETRY.clearance;
    }
}

struct EnergyWatch<'a> {
    law: &'a ContactLaw,
    energy_rise: f64,
    last_energy: Option<f64>,
    first_energy: f64,
}

impl StepSink for EnergyWatch<'_> {
    fn on_sample(&mut self, _time: f64, state: &[f64]) {
        let penetration = (state[0].hypot(state[1]) - GEOMETRY.clearance).max(0.0);
        let normal = self.law.normal();
        let energy = 0.5 * (state[2] * state[2] + state[3] * state[3])
            + normal.stiffness * penetration.powf(normal.exponent + 1.0) / (normal.exponent + 1.0);
        if let Some(last) = self.last_energy {
            self.energy_rise = self.energy_rise.max(energy - last);
        } else {
            self.first_energy = energy;
        }
        self.last_energy = Some(energy);
    }
}

#[test]
fn a_rubbing_particle_in_a_hole_never_gains_energy() {
    let contact_law = penalty_law(
        1e6,
        1.5,
        NormalDamping::FixedAlpha { alpha: 0.5 },
        FrictionLaw::Tanh { slip_scale: 1e-4 },
    );
    let mut hole = Hole { law: contact_law };
    let mut watch = EnergyWatch {
        law: &contact_law,
        energy_rise: 0.0,
        last_energy: None,
        first_energy: 0.0,
    };
    let options = IntegratorOptions {
        method: Method::Automatic,
        relative_tolerance: 1e-9,
        absolute_tolerance: 1e-12,
        sample_interval: 1e-4,
        ..IntegratorOptions::default()
    };
    let run = integrate(
        &mut hole,
        0.0,
        &[0.0, 0.0, 0.03, 0.011],
        0.5,
        &options,
        &mut watch,
    )
    .unwrap();
    assert!(run.stats.events >= 8, "events {}", run.stats.events);
    common::assert_work!(
        "energy_watch_automatic",
        "the automatic mode's work through repeated impacts in a hole: event location and \
         the method switch under a bounded energy",
        run.stats
    );
    let final_energy = watch.last_energy.unwrap();
    assert!(
        final_energy < 0.9 * watch.first_energy,
        "{final_energy} vs {}",
        watch.first_energy
    );
    // Dense-output error at rtol 1e-9 bounds the apparent rise.
    assert!(
        watch.energy_rise <= 1e-9 * watch.first_energy,
        "rise {}",
        watch.energy_rise
    );
}

/// Distance in units in the last place between two finite doubles of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
    (a.abs().to_bits() as i64 - b.abs().to_bits() as i64).unsigned_abs()
}

/// The friction laws' `tanh` against libm's on a log-spaced grid from 1e-300 to 40 and its
/// mirror image, with the branch points (1/8, 19.1) and their neighbours: at most 4 ulp
/// apart (the `exp` branch loses at most two bits in `e − 1` at `|x| = 1/8`, plus the
/// roundings of `exp`, the subtraction and the division), odd, and exactly ±1 past 19.1.
#[test]
fn fast_tanh_is_within_four_ulp_of_libm_and_odd() {
    let mut points: Vec<f64> = (0..=60_000)
        .map(|k| 10f64.powf(-300.0 + k as f64 * (301.6 / 60_000.0)))
        .collect();
    for edge in [0.125_f64, 19.1] {
        points.extend([edge, edge.next_down(), edge.next_up()]);
    }
    let mut worst = 0;
    for &x in &points {
        for value in [x, -x] {
            let fast = tanh(value);
            worst = worst.max(ulps(fast, value.tanh()));
            assert_eq!(fast.to_bits(), (-tanh(-value)).to_bits(), "odd at {value}");
        }
    }
    assert!(worst <= 4, "worst {worst} ulp");
    assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(tanh(19.1), 1.0);
    assert_eq!(tanh(-1e300), -1.0);
    assert!(tanh(f64::NAN).is_nan());
}

/// A value a rule refuses is `DynamicsError::OutOfRange` with its name, value and rule.
#[test]
fn a_refused_stiffness_is_out_of_range_with_its_name_value_and_rule() {
    let friction = FrictionLaw::Tanh { slip_scale: 1e-3 };
    let normal = rub_dynamics::NormalLaw {
        stiffness: -1.0,
        exponent: 1.0,
        damping: NormalDamping::Undamped,
    };
    let error = ContactLaw::new(normal, friction).unwrap_err();
    assert_eq!(
        error,
        rub_dynamics::DynamicsError::OutOfRange {
            name: "contact stiffness".into(),
            value: -1.0,
            requirement: "must be > 0".into(),
        }
    );
}
