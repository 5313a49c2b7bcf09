//! The two-bushing rigid rotor of Childs & Kumar (physics.md §2.2): a free rigid rotor in a
//! rigid housing on two spring–dashpot supports, bushings at `±L/2`, CG centred. In-phase
//! (cylindrical) whip reduces exactly to one contact with `D_r = −(m_r/2)ω²`,
//! `D_s = k₁ − (m_s/2)ω² + i c₁ω`; its whip frequency is the root of `P(W)` (§2.1) below the
//! pinned frequency `√(k₁/((m_r + m_s)/2))`, solved here in the test.

use crate::common;

use common::bisect;
use num_complex::Complex64;
use rub_dynamics::{
    circular_orbit_state, ContactRegime, FrictionLaw, Method, NormalDamping, Reduction,
};
use rub_model::{Body, ContactStation, RigidBody, Support, System};

const ROTOR_MASS: f64 = 1.0;
const ROTOR_TRANSVERSE: f64 = 0.1;
const ROTOR_POLAR: f64 = 0.05;
const HOUSING_MASS: f64 = 2.0;
const HOUSING_TRANSVERSE: f64 = 0.3;
const SUPPORT_STIFFNESS: f64 = 1.0;
const SUPPORT_DAMPING: f64 = 0.05;
const HALF_SPAN: f64 = 0.5;
const CLEARANCE: f64 = 1.0;
const RADIUS: f64 = 50.0;
const FRICTION: f64 = 0.3;

fn system() -> System {
    let rotor = Body::rigid(
        "rotor",
        RigidBody {
            mass: ROTOR_MASS,
            transverse_inertia: ROTOR_TRANSVERSE,
            polar_inertia: ROTOR_POLAR,
            cg_station: 0.0,
        },
    )
    .unwrap();
    let mut housing = Body::rigid(
        "housing",
        RigidBody {
            mass: HOUSING_MASS,
            transverse_inertia: HOUSING_TRANSVERSE,
            polar_inertia: 0.0,
            cg_station: 0.0,
        },
    )
    .unwrap();
    for station in [-HALF_SPAN, HALF_SPAN] {
        housing
            .add_support(
                station,
                Support::isotropic(SUPPORT_STIFFNESS, SUPPORT_DAMPING),
            )
            .unwrap();
    }
    let bushing = |name: &str, station: f64| ContactStation {
        name: name.into(),
        rotor_station: station,
        stator_station: station,
        radius: RADIUS,
        clearance: CLEARANCE,
        friction_coefficient: FRICTION,
    };
    System::new(
        rotor,
        housing,
        vec![],
        vec![bushing("left", -HALF_SPAN), bushing("right", HALF_SPAN)],
    )
    .unwrap()
}

/// Reduced single-contact dynamic stiffnesses of the in-phase (bounce) motion.
fn reduced(precession: f64) -> (Complex64, Complex64) {
    let rotor = Complex64::new(-0.5 * ROTOR_MASS * precession * precession, 0.0);
    let housing = Complex64::new(
        SUPPORT_STIFFNESS - 0.5 * HOUSING_MASS * precession * precession,
        SUPPORT_DAMPING * precession,
    );
    (rotor, housing)
}

/// `P(W)` of physics.md §2.1 with the reduced rotor (`k_r = c_r = 0`, mass `m_r/2`) and housing.
fn polynomial(backward: f64) -> f64 {
    let a_r = -0.5 * ROTOR_MASS * backward * backward;
    let a_s = SUPPORT_STIFFNESS - 0.5 * HOUSING_MASS * backward * backward;
    let c_s = SUPPORT_DAMPING;
    a_r * a_r * (FRICTION * a_s + c_s * backward)
        + (a_s * a_s + c_s * c_s * backward * backward) * FRICTION * a_r
}

#[test]
fn cylindrical_whip_of_the_two_bushing_rotor_runs_at_the_analytic_root() {
    let pinned = (SUPPORT_STIFFNESS / (0.5 * (ROTOR_MASS + HOUSING_MASS))).sqrt();
    // P > 0 just above W = 0 is impossible here (free rotor whirls from 0): scan down from
    // the pinned frequency for the sign change that bounds the lower band.
    assert!(polynomial(0.3) < 0.0 && polynomial(pinned) > 0.0);
    let whip_root = bisect(0.3, pinned, polynomial);
    assert!(
        whip_root < pinned && whip_root > 0.9 * pinned,
        "W₁ {whip_root}, pinned {pinned}"
    );

    for method in common::INTEGRATORS {
        whip_with(method, whip_root);
    }
}

fn whip_with(method: Method, whip_root: f64) {
    let spin = 0.02; // RCl·Ω = 1.0 > W₁: slipping
    let friction = FrictionLaw::Tanh {
        slip_scale: 1e-3 * spin * RADIUS,
    };
    let law = common::penalty_law(
        400.0,
        1.0,
        NormalDamping::FixedAlpha { alpha: 1.0 },
        friction,
    );
    let mut model = common::constant_spin_model(&system(), vec![law, law], spin, Reduction::Full);
    // Start on the cylindrical rigid-contact rolling orbit at W = 0.75 (N > 0 there).
    let start = -0.75;
    let (rotor, housing) = reduced(start);
    let rotor_amplitude = CLEARANCE * housing / (rotor + housing);
    let housing_amplitude = -CLEARANCE * rotor / (rotor + housing);
    let (displacement, velocity) = circular_orbit_state(
        8,
        &[(0, 1), (4, 5)],
        &[rotor_amplitude, housing_amplitude],
        start,
    );
    let state = model.state_from_physical(&displacement, &velocity).unwrap();
    let end_time = 800.0;
    let integrator = common::sampled(method, 1e-8, 1e-10, 0.05);
    let window = (0.6 * end_time, end_time);
    let (analysis, report) =
        common::simulate_window(&mut model, &state, integrator, vec![0, 1], window);
    for contact in &analysis.contacts {
        assert_eq!(
            contact.regime,
            ContactRegime::SlippingForward,
            "{method:?}: {contact:?}"
        );
        let backward = -contact.mean_precession;
        assert!(
            ((backward - whip_root) / whip_root).abs() < 1e-2,
            "{method:?}: |ω| {backward} vs W₁ {whip_root}"
        );
    }
    let phase = analysis.phase_second_to_first.unwrap();
    assert!(phase.abs() < 1e-3, "cylindrical: phase {phase}");
    // BDF rejects more often than DP5 and RODAS4 (after k + 1 equal steps it grows the
    // step up to 10× at once).
    common::assert_work!(
        format!("whip_{method:?}"),
        "the work of a two-contact cylindrical whip: step control on a 16-state model",
        report.stats
    );
}
