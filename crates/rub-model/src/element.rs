//! Element matrices in the *planar* form: one lateral displacement `w` and one
//! rotation `θ = dw/ds` per node, for bending in a single plane.
//!
//! Every element is isotropic, so the same planar matrices act in the x–z plane
//! on `(x, β_y)` and in the y–z plane on `(y, −β_x)`; the complex form of
//! physics.md §1 uses them unchanged on `(z, ψ)`. This module knows nothing of
//! stations, bodies or assembly.
//!
//! Sign: `w(s) ≈ w_1 + θ_1 (s − s_1)` near node 1, so a positive `θ` tilts the
//! axis towards positive `w` as `s` grows.

use nalgebra::{Matrix2, Matrix4};

/// Beam theory used for a shaft element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamTheory {
    /// Timoshenko: shear deformation and rotary inertia (Friedman & Kosmatka 1993 shape functions).
    Timoshenko,
    /// Rayleigh: rotary inertia, no shear deformation.
    Rayleigh,
    /// Euler–Bernoulli: neither shear deformation nor rotary inertia (gyroscopic terms kept).
    EulerBernoulli,
}

/// Isotropic linear-elastic material, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Shear modulus `G` (Pa).
    pub shear_modulus: f64,
    /// Density `ρ` (kg/m³).
    pub density: f64,
}

/// A uniform hollow circular shaft element between two nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamElement {
    /// Element length `L` (m).
    pub length: f64,
    /// Outer diameter (m).
    pub outer_diameter: f64,
    /// Inner diameter (m), 0 for a solid shaft.
    pub inner_diameter: f64,
    /// Material.
    pub material: Material,
    /// Which beam theory.
    pub theory: BeamTheory,
}

/// The four planar matrices of one element, on `[w_1, θ_1, w_2, θ_2]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarElementMatrices {
    /// Mass matrix: translational plus rotary inertia (kg, kg·m, kg·m²).
    pub mass: Matrix4<f64>,
    /// Stiffness matrix (N/m, N, N·m).
    pub stiffness: Matrix4<f64>,
    /// Polar-inertia matrix `M_p`: the gyroscopic term of the complex form is `−iΩ M_p q̇`,
    /// adding `+ωΩ M_p` to the dynamic stiffness (kg·m² on the rotations).
    pub polar: Matrix4<f64>,
}

impl BeamElement {
    /// Cross-section area `A = π(D_o² − D_i²)/4` (m²).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2)) / 4.0
    }

    /// Diametral second moment of area `I = π(D_o⁴ − D_i⁴)/64` (m⁴); the polar one is `2I`.
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4)) / 64.0
    }

    /// Shear coefficient of a hollow circle, Cowper (1966), Table 1:
    /// `κ = 6(1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν)m²)`, `m = D_i/D_o`, `ν = E/(2G) − 1`.
    pub fn shear_coefficient(&self) -> f64 {
        let nu = self.material.youngs_modulus / (2.0 * self.material.shear_modulus) - 1.0;
        let m = self.inner_diameter / self.outer_diameter;
        let m2 = m * m;
        let a = (1.0 + m2).powi(2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
    }

    /// Shear parameter `Φ = 12EI/(κGAL²)`; zero unless the theory is Timoshenko.
    pub fn shear_parameter(&self) -> f64 {
        match self.theory {
            BeamTheory::Timoshenko => {
                12.0 * self.material.youngs_modulus * self.second_moment()
                    / (self.shear_coefficient()
                        * self.material.shear_modulus
                        * self.area()
                        * self.length.powi(2))
            }
            BeamTheory::Rayleigh | BeamTheory::EulerBernoulli => 0.0,
        }
    }

    /// Element matrices. Stiffness and translational mass are the Timoshenko element of
    /// Friedman & Kosmatka (1993); the rotary and polar matrices are Nelson's (1980),
    /// written with the same `Φ`, and `M_p = 2 × rotary` for a circular section (`I_p = 2I`).
    pub fn matrices(&self) -> PlanarElementMatrices {
        let l = self.length;
        let phi = self.shear_parameter();
        let e_i = self.material.youngs_modulus * self.second_moment();
        let rho_a = self.material.density * self.area();
        let rho_i = self.material.density * self.second_moment();
        let p1 = 1.0 + phi;

        let k = e_i / (l.powi(3) * p1);
        let stiffness = Matrix4::new(
            12.0 * k,
            6.0 * l * k,
            -12.0 * k,
            6.0 * l * k,
            6.0 * l * k,
            (4.0 + phi) * l * l * k,
            -6.0 * l * k,
            (2.0 - phi) * l * l * k,
            -12.0 * k,
            -6.0 * l * k,
            12.0 * k,
            -6.0 * l * k,
            6.0 * l * k,
            (2.0 - phi) * l * l * k,
            -6.0 * l * k,
            (4.0 + phi) * l * l * k,
        );

        let mt = rho_a * l / (p1 * p1);
        let phi2 = phi * phi;
        let t11 = 13.0 / 35.0 + 7.0 * phi / 10.0 + phi2 / 3.0;
        let t12 = (11.0 / 210.0 + 11.0 * phi / 120.0 + phi2 / 24.0) * l;
        let t13 = 9.0 / 70.0 + 3.0 * phi / 10.0 + phi2 / 6.0;
        let t14 = -(13.0 / 420.0 + 3.0 * phi / 40.0 + phi2 / 24.0) * l;
        let t22 = (1.0 / 105.0 + phi / 60.0 + phi2 / 120.0) * l * l;
        let t24 = -(1.0 / 140.0 + phi / 60.0 + phi2 / 120.0) * l * l;
        let translational = Matrix4::new(
            t11, t12, t13, t14, //
            t12, t22, -t14, t24, //
            t13, -t14, t11, -t12, //
            t14, t24, -t12, t22,
        ) * mt;

        let rotary_pattern = {
            let r11 = 6.0 / 5.0;
            let r12 = (1.0 / 10.0 - phi / 2.0) * l;
            let r22 = (2.0 / 15.0 + phi / 6.0 + phi2 / 3.0) * l * l;
            let r24 = -(1.0 / 30.0 + phi / 6.0 - phi2 / 6.0) * l * l;
            Matrix4::new(
                r11, r12, -r11, r12, //
                r12, r22, -r12, r24, //
                -r11, -r12, r11, -r12, //
                r12, r24, -r12, r22,
            ) / (l * p1 * p1)
        };
        let rotary = match self.theory {
            BeamTheory::EulerBernoulli => Matrix4::zeros(),
            BeamTheory::Timoshenko | BeamTheory::Rayleigh => rotary_pattern * rho_i,
        };
        let polar = rotary_pattern * (2.0 * rho_i);
        PlanarElementMatrices {
            mass: translational + rotary,
            stiffness,
            polar,
        }
    }
}

/// A rigid body with lateral and tilt freedom, planar coordinates `[w, θ]` taken at the
/// body's reference station `s = 0` (physics.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Transverse (diametral) moment of inertia about the centre of mass `I_t` (kg·m²).
    pub transverse_inertia: f64,
    /// Polar moment of inertia `I_p` (kg·m²); only a spinning body feels it.
    pub polar_inertia: f64,
    /// Axial station of the centre of mass `s_g` (m).
    pub cg_station: f64,
}

impl RigidBody {
    /// `M = [[m, m s_g], [m s_g, I_t + m s_g²]]` (physics.md §2.2).
    pub fn mass_matrix(&self) -> Matrix2<f64> {
        let m = self.mass;
        let s = self.cg_station;
        Matrix2::new(m, m * s, m * s, self.transverse_inertia + m * s * s)
    }

    /// `M_p = diag(0, I_p)`.
    pub fn polar_matrix(&self) -> Matrix2<f64> {
        Matrix2::new(0.0, 0.0, 0.0, self.polar_inertia)
    }
}

/// A rigid disk attached at a node of a shaft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// Mass (kg).
    pub mass: f64,
    /// Diametral moment of inertia about its centre `I_d` (kg·m²).
    pub diametral_inertia: f64,
    /// Polar moment of inertia `I_p` (kg·m²).
    pub polar_inertia: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steel_element(theory: BeamTheory) -> BeamElement {
        BeamElement {
            length: 0.25,
            outer_diameter: 0.05,
            inner_diameter: 0.01,
            material: Material {
                youngs_modulus: 211e9,
                shear_modulus: 81.2e9,
                density: 7810.0,
            },
            theory,
        }
    }

    #[test]
    fn element_matrices_are_symmetric_and_conserve_mass() {
        for theory in [
            BeamTheory::Timoshenko,
            BeamTheory::Rayleigh,
            BeamTheory::EulerBernoulli,
        ] {
            let element = steel_element(theory);
            let mats = element.matrices();
            for m in [mats.mass, mats.stiffness, mats.polar] {
                assert!((m - m.transpose()).abs().max() <= 1e-12 * m.abs().max());
            }
            // A rigid translation w = 1 at both nodes carries the whole element mass:
            // u^T M u = ρ A L, for any Φ (the rotary part has no translation).
            let u = nalgebra::Vector4::new(1.0, 0.0, 1.0, 0.0);
            let total = (u.transpose() * mats.mass * u)[0];
            let expected = element.material.density * element.area() * element.length;
            assert!((total - expected).abs() < 1e-12 * expected, "{theory:?}");
            // Rigid motions carry no strain energy.
            let rotation = nalgebra::Vector4::new(0.0, 1.0, element.length, 1.0);
            assert!((mats.stiffness * u).norm() < 1e-6);
            assert!((mats.stiffness * rotation).norm() < 1e-3 * mats.stiffness.norm() * 1e-9);
        }
    }

    #[test]
    fn cowper_coefficient_of_a_solid_circle() {
        // Cowper (1966): solid circle κ = 6(1+ν)/(7+6ν).
        let mut element = steel_element(BeamTheory::Timoshenko);
        element.inner_diameter = 0.0;
        let nu = 211e9 / (2.0 * 81.2e9) - 1.0;
        assert!((element.shear_coefficient() - 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)).abs() < 1e-14);
    }
}
