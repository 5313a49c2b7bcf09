//! The real-coordinate equations of one isotropic rotor–stator model as the
//! constrained-contact solvers read them: `M⁻¹`, `C`, `G`, `K` of `rub_model::RealForm`, the
//! relative contact maps `P_j` (`d_j = P_j q`), the rotation's coordinate pairs and each
//! contact's radius, clearance and friction coefficient. [`crate::rigid`] and
//! [`crate::coulomb`] build their equations on it.

use nalgebra::DMatrix;
use rub_model::system::CoordinatePair;
use rub_model::System;

use crate::error::{Result, SteadyError};

/// The real form and contact geometry of one isotropic system.
#[derive(Debug, Clone)]
pub(crate) struct ContactRows {
    pub(crate) mass_inverse: DMatrix<f64>,
    pub(crate) damping: DMatrix<f64>,
    pub(crate) gyroscopic: DMatrix<f64>,
    pub(crate) stiffness: DMatrix<f64>,
    /// `x` rows of `P_j`, one row per contact (`n` columns).
    pub(crate) relative_x: DMatrix<f64>,
    /// `y` rows of `P_j`, one row per contact (`n` columns).
    pub(crate) relative_y: DMatrix<f64>,
    pub(crate) pairs: Vec<CoordinatePair>,
    pub(crate) radii: Vec<f64>,
    pub(crate) clearances: Vec<f64>,
    pub(crate) friction_coefficients: Vec<f64>,
    /// Number of real coordinates `n`.
    pub(crate) n: usize,
}

impl ContactRows {
    /// The rows of `system`, which must be isotropic (its complex form must exist).
    pub(crate) fn new(system: &System) -> Result<Self> {
        let coupled = system.coupled();
        coupled
            .complex_form()
            .map_err(|error| SteadyError::Anisotropic(error.to_string()))?;
        let real = coupled.real_form();
        let mass_inverse = real
            .mass
            .clone()
            .try_inverse()
            .ok_or(SteadyError::Singular {
                what: "mass matrix".into(),
                spin: 0.0,
            })?;
        let contacts = system.contacts();
        Ok(Self {
            mass_inverse,
            damping: real.damping.clone(),
            gyroscopic: real.gyroscopic.clone(),
            stiffness: real.stiffness.clone(),
            relative_x: &real.rotor_contact_x - &real.stator_contact_x,
            relative_y: &real.rotor_contact_y - &real.stator_contact_y,
            pairs: real.pairs.clone(),
            radii: contacts.iter().map(|c| c.radius).collect(),
            clearances: contacts.iter().map(|c| c.clearance).collect(),
            friction_coefficients: contacts.iter().map(|c| c.friction_coefficient).collect(),
            n: real.n_dofs(),
        })
    }

    /// Number of contacts.
    pub(crate) fn n_contacts(&self) -> usize {
        self.radii.len()
    }

    /// `P_j v` of contact `contact` for an `n`-vector `vector` (a displacement or a rate).
    pub(crate) fn displacement(&self, contact: usize, vector: &[f64]) -> [f64; 2] {
        relative_displacement(&self.relative_x, &self.relative_y, contact, vector)
    }

    /// Adds `factor × J` (the rotation's generator, physics.md §1) on the block whose rows
    /// start at `row` and columns at `col`.
    pub(crate) fn add_generator(
        &self,
        matrix: &mut DMatrix<f64>,
        row: usize,
        col: usize,
        factor: f64,
    ) {
        for pair in &self.pairs {
            let (x, y) = (pair.x_plane, pair.y_plane);
            matrix[(row + x, col + y)] -= factor * pair.y_sign;
            matrix[(row + y, col + x)] += factor * pair.y_sign;
        }
    }
}

/// `P_j v = (x, y)` of contact `contact` from the relative contact maps (`x` and `y` rows,
/// one row per contact, one column per coordinate) and a vector `vector` of those
/// coordinates (a displacement or a rate).
pub(crate) fn relative_displacement(
    relative_x: &DMatrix<f64>,
    relative_y: &DMatrix<f64>,
    contact: usize,
    vector: &[f64],
) -> [f64; 2] {
    let row = |map: &DMatrix<f64>| {
        (0..map.ncols())
            .map(|col| map[(contact, col)] * vector[col])
            .sum::<f64>()
    };
    [row(relative_x), row(relative_y)]
}
