//! The beam rotor/casing of `banded_beam.rs`, `generalized_alpha.rs`, `error_norm.rs` and
//! the allocation test: a Timoshenko shaft (8 elements) with a 2 kg disk on bearings in a
//! Timoshenko casing (4 elements), 56 coordinates, two seals at 0.15 m and 0.45 m
//! (R = 10 mm); and its pressed case, the rotor whirling into both seals from the start.

use rub_dynamics::{
    integrate, ContactLaw, EquationsOfMotion, FrictionLaw, IntegratorOptions, Method,
    NormalDamping, Reduction, StepSink, StepStats,
};
use rub_model::{
    BeamElement, BeamTheory, Body, ContactStation, Coupling, Disk, Material, ShaftSegment, Support,
    System,
};

pub const STEEL: Material = Material {
    youngs_modulus: 2.1e11,
    shear_modulus: 2.1e11 / 2.6,
    density: 7850.0,
};

pub fn shaft(name: &str, diameters: (f64, f64), elements: usize) -> Body {
    Body::shaft(
        name,
        0.0,
        &[ShaftSegment {
            element: BeamElement {
                length: 0.6,
                outer_diameter: diameters.0,
                inner_diameter: diameters.1,
                material: STEEL,
                theory: BeamTheory::Timoshenko,
            },
            elements,
        }],
    )
    .unwrap()
}

/// The beam rotor/casing; `damped`: Rayleigh β on the shaft and damped supports, else
/// no damping anywhere. Seals of clearance `clearance` and friction `friction`.
pub fn system(damped: bool, clearance: f64, friction: f64) -> System {
    let mut rotor = shaft("rotor", (0.02, 0.0), 8);
    if damped {
        rotor.add_rayleigh_damping(0.0, 1e-5).unwrap();
    }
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
    let (support_damping, coupling_damping) = if damped { (500.0, 200.0) } else { (0.0, 0.0) };
    let mut casing = shaft("stator", (0.12, 0.10), 4);
    for station in [0.0, 0.6] {
        casing
            .add_support(station, Support::isotropic(5e6, support_damping))
            .unwrap();
    }
    let couplings = [0.0, 0.6]
        .into_iter()
        .map(|station| Coupling {
            rotor_station: station,
            stator_station: station,
            support: Support::isotropic(1e7, coupling_damping),
        })
        .collect();
    let contacts = [("seal-1", 0.15), ("seal-2", 0.45)]
        .into_iter()
        .map(|(name, station)| ContactStation {
            name: name.into(),
            rotor_station: station,
            stator_station: station,
            radius: 0.01,
            clearance,
            friction_coefficient: friction,
        })
        .collect();
    System::new(rotor, casing, couplings, contacts).unwrap()
}

/// Keeps the normal force of each contact at each sample.
pub struct Forces<'a> {
    /// The model the contact states are read from.
    pub model: &'a mut EquationsOfMotion,
    /// `[N₁, N₂]` per sample (N).
    pub normal: Vec<[f64; 2]>,
}

impl StepSink for Forces<'_> {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        let mut states = [Default::default(); 2];
        self.model.contact_states(time, state, &mut states);
        self.normal
            .push([states[0].normal_force, states[1].normal_force]);
    }
}

/// A linear penalty contact law of `stiffness` (N/m) with `damping` and tanh friction of
/// slip scale `slip_scale` (m/s).
pub fn elastic_law(stiffness: f64, damping: NormalDamping, slip_scale: f64) -> ContactLaw {
    super::penalty_law(stiffness, 1.0, damping, FrictionLaw::Tanh { slip_scale })
}

/// The equations of motion of `system` at constant `spin` (rad/s), both seals with `law`,
/// no unbalance or gravity, in the coordinates of `reduction`.
pub fn model(
    system: &System,
    law: ContactLaw,
    spin: f64,
    reduction: Reduction,
) -> EquationsOfMotion {
    super::constant_spin_model(system, vec![law; 2], spin, reduction)
}

/// Spin of the pressed case (rad/s).
pub const PRESSED_SPIN: f64 = 700.0;

/// The pressed case's seals: `k_c = 1e8` N/m, `α = 10` s/m, tanh friction with a slip
/// scale of 1e-3 of the surface speed `ΩR`.
pub fn pressed_law() -> ContactLaw {
    elastic_law(
        1e8,
        NormalDamping::FixedAlpha { alpha: 10.0 },
        1e-3 * PRESSED_SPIN * 0.01,
    )
}

/// The pressed case's equations of motion (full coordinates) on `system`.
pub fn pressed_model(system: &System) -> EquationsOfMotion {
    model(system, pressed_law(), PRESSED_SPIN, Reduction::Full)
}

/// The pressed case's start: the rotor displaced by 1.2 C (C = 0.1 mm) along x with a
/// forward whirl velocity, the stator at rest, so both seals are pressed and rubbing.
pub fn pressed_state(system: &System, model: &EquationsOfMotion) -> Vec<f64> {
    let form = system.coupled().real_form();
    let n = form.n_dofs();
    let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
    for (idx, pair) in form.pairs.iter().enumerate() {
        if idx < system.rotor().n_dofs() && pair.y_sign > 0.0 {
            q[pair.x_plane] = 1.2e-4;
            v[pair.y_plane] = 1.2e-4 * 600.0;
        }
    }
    model.state_from_physical(&q, &v).unwrap()
}

/// The normal force of each seal every 20 µs over the pressed case's first 0.2 ms on
/// `system`, integrated by `method` at the given tolerances, and the work of the run.
pub fn pressed_forces(
    system: &System,
    method: Method,
    relative_tolerance: f64,
    absolute_tolerance: f64,
) -> (Vec<[f64; 2]>, StepStats) {
    let mut integrated = pressed_model(system);
    let state = pressed_state(system, &integrated);
    let mut observer_model = pressed_model(system);
    let mut sink = Forces {
        model: &mut observer_model,
        normal: Vec::new(),
    };
    let options = IntegratorOptions {
        method,
        relative_tolerance,
        absolute_tolerance,
        sample_interval: 2e-5,
        ..IntegratorOptions::default()
    };
    let result = integrate(&mut integrated, 0.0, &state, 2e-4, &options, &mut sink).unwrap();
    (sink.normal, result.stats)
}
