//! Contact-point receptance `A(ω, Ω) = B Z(ω, Ω)⁻¹ Bᵀ` of a complex isotropic
//! model (physics.md §2.2), evaluated without allocation.
//!
//! `Z(ω, Ω) = K − ω²M + iωC + ωΩM_p` is assembled into a preallocated buffer, LU
//! factorised in place, solved for the `n_c` columns of `Bᵀ` and projected with `B`.
//! `B` is the relative map (rotor minus stator), so with no couplings `A` equals
//! `B_r Z_r⁻¹ B_rᵀ + B_s Z_s⁻¹ B_sᵀ`, and with a stator contact map of zeros it is the
//! rotor term alone (a rigid stator). Cost per evaluation: `n²` to assemble,
//! `n³/3` to factorise, `n_c n²` to solve, `n_c² n` to project (complex operations).
//! This module knows nothing of contact forces, friction or admissibility.

use nalgebra::DMatrix;
use num_complex::Complex64;
use rub_model::{lu, ComplexForm};

use crate::error::{AnalyticError, Result};

/// The matrices of `Z(ω, Ω)` and the relative contact map, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactReceptance {
    n_dofs: usize,
    n_contacts: usize,
    stiffness: Vec<f64>,
    mass: Vec<f64>,
    damping: Vec<f64>,
    polar: Vec<f64>,
    /// `B` (`n_c × n`, row-major): `d = B q`, rotor minus stator.
    contact_map: Vec<f64>,
    has_polar_inertia: bool,
}

/// Preallocated scratch for [`ContactReceptance::evaluate`].
#[derive(Debug, Clone)]
pub struct ReceptanceWorkspace {
    dynamic_stiffness: Vec<Complex64>,
    pivots: Vec<usize>,
    column: Vec<Complex64>,
    evaluations: u64,
}

impl ReceptanceWorkspace {
    /// Number of receptance evaluations done with this workspace.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

fn row_major(matrix: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(matrix.nrows() * matrix.ncols());
    for row in 0..matrix.nrows() {
        for col in 0..matrix.ncols() {
            out.push(matrix[(row, col)]);
        }
    }
    out
}

impl ContactReceptance {
    /// Copies the matrices of `form`; `B = rotor_contact_map − stator_contact_map`.
    pub fn from_form(form: &ComplexForm) -> Result<Self> {
        let contact_map = form.relative_contact_map();
        if contact_map.nrows() == 0 {
            return Err(AnalyticError::NoContacts);
        }
        let has_polar_inertia = form.polar.iter().any(|value| *value != 0.0);
        Ok(Self {
            n_dofs: form.n_dofs(),
            n_contacts: contact_map.nrows(),
            stiffness: row_major(&form.stiffness),
            mass: row_major(&form.mass),
            damping: row_major(&form.damping),
            polar: row_major(&form.polar),
            contact_map: row_major(&contact_map),
            has_polar_inertia,
        })
    }

    /// Number of complex coordinates `n`.
    pub fn n_dofs(&self) -> usize {
        self.n_dofs
    }

    /// Number of contacts `n_c`.
    pub fn n_contacts(&self) -> usize {
        self.n_contacts
    }

    /// Whether `M_p ≠ 0`, i.e. whether `A` depends on the spin.
    pub fn has_polar_inertia(&self) -> bool {
        self.has_polar_inertia
    }

    /// Scratch sized for this model.
    pub fn workspace(&self) -> ReceptanceWorkspace {
        ReceptanceWorkspace {
            dynamic_stiffness: vec![Complex64::new(0.0, 0.0); self.n_dofs * self.n_dofs],
            pivots: vec![0; self.n_dofs],
            column: vec![Complex64::new(0.0, 0.0); self.n_dofs],
            evaluations: 0,
        }
    }

    /// Writes `A(ω, Ω)` (m/N, `n_c × n_c` row-major) into `receptance` for the signed
    /// precession `ω` (rad/s) and spin `Ω` (rad/s). No allocation.
    pub fn evaluate(
        &self,
        precession: f64,
        spin: f64,
        workspace: &mut ReceptanceWorkspace,
        receptance: &mut [Complex64],
    ) -> Result<()> {
        let n = self.n_dofs;
        let n_c = self.n_contacts;
        workspace.evaluations += 1;
        // Z = K − ω²M + iωC + ωΩM_p (physics.md §2.2).
        let omega_squared = precession * precession;
        let gyroscopic = precession * spin;
        for idx in 0..n * n {
            let mut real = self.stiffness[idx] - omega_squared * self.mass[idx];
            if self.has_polar_inertia {
                real += gyroscopic * self.polar[idx];
            }
            workspace.dynamic_stiffness[idx] = Complex64::new(real, precession * self.damping[idx]);
        }
        if let Err(lu::ZeroPivot { column: pivot }) =
            lu::factor(&mut workspace.dynamic_stiffness, n, &mut workspace.pivots)
        {
            return Err(AnalyticError::SingularDynamicStiffness {
                precession,
                spin,
                pivot,
            });
        }
        // Column k of A: B Z⁻¹ b_k, with b_k = row k of B.
        for col_contact in 0..n_c {
            for dof in 0..n {
                workspace.column[dof] =
                    Complex64::new(self.contact_map[col_contact * n + dof], 0.0);
            }
            lu::solve(
                &workspace.dynamic_stiffness,
                n,
                &workspace.pivots,
                &mut workspace.column,
            );
            for row_contact in 0..n_c {
                let mut sum = Complex64::new(0.0, 0.0);
                for dof in 0..n {
                    sum += workspace.column[dof] * self.contact_map[row_contact * n + dof];
                }
                receptance[row_contact * n_c + col_contact] = sum;
            }
        }
        Ok(())
    }

    /// Allocating convenience: `A(ω, Ω)` as a matrix (m/N).
    pub fn evaluate_matrix(&self, precession: f64, spin: f64) -> Result<DMatrix<Complex64>> {
        let mut workspace = self.workspace();
        let mut buffer = vec![Complex64::new(0.0, 0.0); self.n_contacts * self.n_contacts];
        self.evaluate(precession, spin, &mut workspace, &mut buffer)?;
        Ok(DMatrix::from_row_slice(
            self.n_contacts,
            self.n_contacts,
            &buffer,
        ))
    }
}
