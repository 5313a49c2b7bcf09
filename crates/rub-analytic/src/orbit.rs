//! The steady rolling orbit as full model coordinates: the start state of a time
//! integration "in backward rolling contact" on any linear model.
//!
//! With contact forces `f` from `A f = c` (physics.md §2.2) at precession `ω = −W`,
//! spin `Ω = W C_1/R_1` (rolling at contact 1), the complex coordinates are
//! `q = Z(ω, Ω)⁻¹ Bᵀ f`, and the motion is `q e^{iωt}`. Admissibility is not
//! required: an inadmissible orbit is still a valid initial condition.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{AnalyticError, Result};
use crate::model::{RubModel, SpinRule};

/// The rolling orbit at backward precession `W` (rad/s) with contact phases `φ_j` (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct RollingOrbit {
    /// Precession `ω = −W` (rad/s).
    pub precession: f64,
    /// Spin `Ω` (rad/s) of rolling at contact 1.
    pub spin: f64,
    /// Complex planar coordinates `q` of the coupled model (m, rad) at `t = 0`.
    pub coordinates: Vec<Complex64>,
    /// Normal forces `N_j` (N) of the orbit.
    pub normal_force: Vec<f64>,
}

/// Computes the rolling orbit of `model` (see the module doc).
pub fn rolling_orbit(
    model: &RubModel,
    backward_precession: f64,
    phases: &[f64],
) -> Result<RollingOrbit> {
    let mut workspace = model.workspace();
    let forces = model
        .solve_forces(
            backward_precession,
            SpinRule::RollingAt(0),
            phases,
            &mut workspace,
        )?
        .clone();
    let form = model.form();
    let precession = -backward_precession;
    let dynamic = form.dynamic_stiffness(precession, forces.spin);
    let map = form.relative_contact_map();
    let n = form.n_dofs();
    let generalised = DMatrix::from_fn(n, 1, |row, _| {
        (0..map.nrows())
            .map(|contact| {
                let force = Complex64::new(
                    -forces.normal_force[contact],
                    forces.friction_force[contact],
                ) * Complex64::from_polar(1.0, forces.phases[contact]);
                force * map[(contact, row)]
            })
            .sum::<Complex64>()
    });
    let solved =
        dynamic
            .lu()
            .solve(&generalised)
            .ok_or(AnalyticError::SingularDynamicStiffness {
                precession,
                spin: forces.spin,
                pivot: 0,
            })?;
    Ok(RollingOrbit {
        precession,
        spin: forces.spin,
        coordinates: solved.iter().copied().collect(),
        normal_force: forces.normal_force.clone(),
    })
}
