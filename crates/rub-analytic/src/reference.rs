//! Reference problems as code: each builds a [`System`] and, where
//! one is known, states its exact answer. Used by the tests, the benches and the
//! example configs. Knows nothing of how the solver finds the answer.

use rub_model::{Body, ContactStation, RigidBody, Support, System};

use crate::closed_form::SingleContact;
use crate::error::Result;

/// Reference case A of physics.md §2.1 (nondimensional units).
pub const BLACK_CASE_A: SingleContact = SingleContact {
    rotor_mass: 1.0,
    rotor_stiffness: 1.0,
    rotor_damping: 0.02,
    stator_mass: 1.0,
    stator_stiffness: 4.0,
    stator_damping: 0.08,
    friction_coefficient: 0.3,
    clearance: 1.0,
    radius: 50.0,
};

/// Positive real roots of `P` for [`BLACK_CASE_A`] as physics.md §2.1 states them
/// (rad/s, five significant figures).
pub const BLACK_CASE_A_WHIP_ROOTS: [f64; 3] = [1.03491, 1.51169, 2.11919];

/// Whirl spin window of [`BLACK_CASE_A`] as physics.md §2.1 states it (rad/s).
pub const BLACK_CASE_A_SPIN_WINDOW: (f64, f64) = (0.020698, 0.030234);

/// Linear contact stiffness `k_c` of [`BLACK_CASE_A`]'s simulations (N/m):
/// `100 · max(k_r, k_s)` (physics.md §3), as `configs/black-case-a.toml` gives it.
pub const BLACK_CASE_A_CONTACT_STIFFNESS: f64 = 400.0;

/// Fixed `α` (s/m) of the continuous-rub damping of [`BLACK_CASE_A`]'s simulations, as
/// `configs/black-case-a.toml` gives it: it damps the contact-normal vibration
/// (ζ ≈ 0.05 at N ≈ 1) and does no work on a steady circular orbit (δ̇ = 0).
pub const BLACK_CASE_A_CONTACT_ALPHA: f64 = 1.0;

/// Whirl spin window of [`BLACK_CASE_A`] with the linear contact
/// [`BLACK_CASE_A_CONTACT_STIFFNESS`] (rad/s): the rigid window's band edges in `W` at
/// `|d| = C + N/k_c` (physics.md §2.1 quotes it to five figures), here to seven, as the
/// receptance solver gives it with Brent to 1e-12 in `W`.
pub const BLACK_CASE_A_COMPLIANT_SPIN_WINDOW: (f64, f64) = (0.020702, 0.0305892);

/// A Jeffcott rotor and a particle stator, each a point mass on a support to ground,
/// with one contact at station 0 (no couplings): the model of physics.md §2.1.
pub fn single_contact_system(parameters: &SingleContact) -> Result<System> {
    parameters.validate()?;
    let mut rotor = Body::point_mass("rotor", parameters.rotor_mass)?;
    rotor.add_support(
        0.0,
        Support::isotropic(parameters.rotor_stiffness, parameters.rotor_damping),
    )?;
    let mut stator = Body::point_mass("stator", parameters.stator_mass)?;
    stator.add_support(
        0.0,
        Support::isotropic(parameters.stator_stiffness, parameters.stator_damping),
    )?;
    Ok(System::new(
        rotor,
        stator,
        Vec::new(),
        vec![ContactStation {
            name: "contact".into(),
            rotor_station: 0.0,
            stator_station: 0.0,
            radius: parameters.radius,
            clearance: parameters.clearance,
            friction_coefficient: parameters.friction_coefficient,
        }],
    )?)
}

/// A spring and dashpot from the housing to ground at an axial station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HousingSupport {
    /// Axial station `b_j` (m).
    pub station: f64,
    /// Stiffness `k_j` (N/m).
    pub stiffness: f64,
    /// Damping `c_j` (N·s/m).
    pub damping: f64,
}

/// The two-bushing rigid rotor of Childs & Kumar (physics.md §2.2): a free rigid rotor
/// inside a rigid housing on springs, touching it at two bushings.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoBushingRotor {
    /// Rotor mass `m_r` (kg).
    pub rotor_mass: f64,
    /// Rotor transverse inertia about its centre of mass `I_t` (kg·m²).
    pub rotor_transverse_inertia: f64,
    /// Rotor polar inertia `I_p` (kg·m²).
    pub rotor_polar_inertia: f64,
    /// Rotor centre-of-mass station `s_g` (m).
    pub rotor_cg_station: f64,
    /// Housing mass `m_s` (kg).
    pub housing_mass: f64,
    /// Housing transverse inertia about its centre of mass `I_s` (kg·m²).
    pub housing_transverse_inertia: f64,
    /// Housing centre-of-mass station `s_gs` (m).
    pub housing_cg_station: f64,
    /// Housing supports to ground.
    pub supports: Vec<HousingSupport>,
    /// Bushing stations `a_1, a_2` (m), the same on rotor and housing.
    pub bushing_stations: [f64; 2],
    /// Rotor radius at the bushings `R` (m).
    pub radius: f64,
    /// Radial clearance at the bushings `C` (m).
    pub clearance: f64,
    /// Coulomb coefficient `μ`.
    pub friction_coefficient: f64,
}

impl TwoBushingRotor {
    /// A symmetric example: bushings at 0 and `L = 0.1` m, both centres of mass at
    /// `L/2`, housing springs at the bushings; `R/C = 100`, `μ = 0.2`.
    pub fn centred_example() -> Self {
        let spacing = 0.1;
        Self {
            rotor_mass: 1.0,
            rotor_transverse_inertia: 2.0e-3,
            rotor_polar_inertia: 1.0e-3,
            rotor_cg_station: 0.5 * spacing,
            housing_mass: 2.0,
            housing_transverse_inertia: 5.0e-3,
            housing_cg_station: 0.5 * spacing,
            supports: vec![
                HousingSupport {
                    station: 0.0,
                    stiffness: 1.0e5,
                    damping: 20.0,
                },
                HousingSupport {
                    station: spacing,
                    stiffness: 1.0e5,
                    damping: 20.0,
                },
            ],
            bushing_stations: [0.0, spacing],
            radius: 0.01,
            clearance: 1.0e-4,
            friction_coefficient: 0.2,
        }
    }

    /// Bushing spacing `L = a_2 − a_1` (m).
    pub fn spacing(&self) -> f64 {
        self.bushing_stations[1] - self.bushing_stations[0]
    }

    /// The system: rotor `[z, ψ]` and housing `[z, ψ]` about station 0, no couplings.
    pub fn system(&self) -> Result<System> {
        let rotor = Body::rigid(
            "rotor",
            RigidBody {
                mass: self.rotor_mass,
                transverse_inertia: self.rotor_transverse_inertia,
                polar_inertia: self.rotor_polar_inertia,
                cg_station: self.rotor_cg_station,
            },
        )?;
        let mut housing = Body::rigid(
            "housing",
            RigidBody {
                mass: self.housing_mass,
                transverse_inertia: self.housing_transverse_inertia,
                polar_inertia: 0.0,
                cg_station: self.housing_cg_station,
            },
        )?;
        for support in &self.supports {
            housing.add_support(
                support.station,
                Support::isotropic(support.stiffness, support.damping),
            )?;
        }
        let contacts = self
            .bushing_stations
            .iter()
            .enumerate()
            .map(|(idx, station)| ContactStation {
                name: format!("bushing {}", idx + 1),
                rotor_station: *station,
                stator_station: *station,
                radius: self.radius,
                clearance: self.clearance,
                friction_coefficient: self.friction_coefficient,
            })
            .collect();
        Ok(System::new(rotor, housing, Vec::new(), contacts)?)
    }

    /// The exact single-contact reduction of in-phase whirl with the centres of mass centred
    /// between symmetric bushings (physics.md §2.2): `D_r = −(m_r/2)ω²`,
    /// `D_s = k_1 − (m_s/2)ω² + i c_1 ω` ("bounce").
    pub fn in_phase_reduction(&self) -> SingleContact {
        SingleContact {
            rotor_mass: 0.5 * self.rotor_mass,
            rotor_stiffness: 0.0,
            rotor_damping: 0.0,
            stator_mass: 0.5 * self.housing_mass,
            stator_stiffness: self.supports[0].stiffness,
            stator_damping: self.supports[0].damping,
            friction_coefficient: self.friction_coefficient,
            clearance: self.clearance,
            radius: self.radius,
        }
    }

    /// The exact reduction of out-of-phase whirl ("pitch"), same conditions:
    /// `D_r = −(I_t + I_p C/R)ω²/(2(L/2)²)`, `D_s = k_1 − I_s ω²/(2(L/2)²) + i c_1 ω`.
    pub fn out_of_phase_reduction(&self) -> SingleContact {
        let arm_squared = 2.0 * (0.5 * self.spacing()).powi(2);
        SingleContact {
            rotor_mass: (self.rotor_transverse_inertia
                + self.rotor_polar_inertia * self.clearance / self.radius)
                / arm_squared,
            rotor_stiffness: 0.0,
            rotor_damping: 0.0,
            stator_mass: self.housing_transverse_inertia / arm_squared,
            stator_stiffness: self.supports[0].stiffness,
            stator_damping: self.supports[0].damping,
            friction_coefficient: self.friction_coefficient,
            clearance: self.clearance,
            radius: self.radius,
        }
    }
}
