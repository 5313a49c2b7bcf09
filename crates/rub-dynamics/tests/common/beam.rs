//! The beam rotor/casing of `banded_beam.rs` and `generalized_alpha.rs`: a Timoshenko
//! shaft (8 elements) with a 2 kg disk on bearings in a Timoshenko casing (4 elements), 56
//! coordinates, two seals at 0.15 m and 0.45 m (R = 10 mm).

use rub_dynamics::{EquationsOfMotion, StepSink};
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
