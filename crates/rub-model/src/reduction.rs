//! Modal reduction for the time integrator: mass-normalised undamped modes of the
//! non-spinning real form up to a cut-off, and a check of the reduced model's
//! receptance at the contact stations against the full model's.
//!
//! `q = Φ η` with `Φᵀ M Φ = I`, `Φᵀ K Φ = diag(ω_k²)`; damping and gyroscopic
//! matrices are projected, not diagonalised. No IO.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{ModelError, Result};
use crate::system::RealForm;

/// The error of a reduced model at the contact stations.
#[derive(Debug, Clone, PartialEq)]
pub struct ReductionCheck {
    /// Frequencies checked (rad/s), spread over `(0, cutoff/2]`.
    pub frequencies: Vec<f64>,
    /// Relative Frobenius error of the `2n_c × 2n_c` contact receptance at each frequency.
    pub relative_errors: Vec<f64>,
    /// The largest of `relative_errors`.
    pub max_relative_error: f64,
}

/// A reduced real form and its basis.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalReduction {
    /// `Φ` (`N × r`), mass-normalised columns.
    pub basis: DMatrix<f64>,
    /// Undamped natural frequencies of the kept modes (rad/s), ascending.
    pub frequencies: Vec<f64>,
    /// The reduced form in modal coordinates.
    pub form: RealForm,
    /// Accuracy at the contacts.
    pub check: ReductionCheck,
}

/// Number of frequencies the contact receptance is checked at.
const CHECK_POINTS: usize = 40;

/// Keeps every undamped mode with natural frequency `≤ cutoff` (rad/s).
pub fn reduce(form: &RealForm, cutoff: f64) -> Result<ModalReduction> {
    if !(cutoff.is_finite() && cutoff > 0.0) {
        return Err(ModelError::OutOfRange {
            name: "cutoff".into(),
            value: cutoff,
            requirement: "must be finite and > 0 (rad/s)".into(),
        });
    }
    let cholesky = form
        .mass
        .clone()
        .cholesky()
        .ok_or_else(|| ModelError::SingularMass {
            body: form.name.clone(),
        })?;
    let lower = cholesky.l();
    let lower_inverse = lower
        .clone()
        .try_inverse()
        .ok_or_else(|| ModelError::SingularMass {
            body: form.name.clone(),
        })?;
    // A = L⁻¹ K L⁻ᵀ is symmetric with eigenvalues ω²; Φ = L⁻ᵀ V.
    let symmetric = &lower_inverse * &form.stiffness * lower_inverse.transpose();
    let symmetric = (&symmetric + symmetric.transpose()) * 0.5;
    let eigen = symmetric.symmetric_eigen();
    let mut order: Vec<usize> = (0..eigen.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let frequency = |idx: usize| eigen.eigenvalues[idx].max(0.0).sqrt();
    let kept: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&idx| frequency(idx) <= cutoff)
        .collect();
    if kept.is_empty() {
        return Err(ModelError::EmptyReduction {
            cutoff,
            lowest: frequency(order[0]),
        });
    }
    let vectors = DMatrix::from_fn(form.n_dofs(), kept.len(), |row, col| {
        eigen.eigenvectors[(row, kept[col])]
    });
    let basis = lower_inverse.transpose() * vectors;
    let reduced = form.in_basis(&basis, &format!("{} (reduced)", form.name));
    let frequencies: Vec<f64> = kept.iter().map(|&idx| frequency(idx)).collect();
    let check = check_reduction(form, &reduced, cutoff);
    Ok(ModalReduction {
        basis,
        frequencies,
        form: reduced,
        check,
    })
}

/// Contact receptance `H(ω) = B (K − ω²M + iωC)⁻¹ Bᵀ` at spin 0, or `None` if singular.
pub fn contact_receptance(form: &RealForm, frequency: f64) -> Option<DMatrix<Complex64>> {
    let map = form.relative_contact_map().map(|v| Complex64::new(v, 0.0));
    let n = form.n_dofs();
    let dynamic = DMatrix::from_fn(n, n, |row, col| {
        Complex64::new(
            form.stiffness[(row, col)] - frequency * frequency * form.mass[(row, col)],
            frequency * form.damping[(row, col)],
        )
    });
    let solved = dynamic.lu().solve(&map.transpose())?;
    Some(&map * solved)
}

fn check_reduction(full: &RealForm, reduced: &RealForm, cutoff: f64) -> ReductionCheck {
    let mut frequencies = Vec::with_capacity(CHECK_POINTS);
    let mut relative_errors = Vec::with_capacity(CHECK_POINTS);
    for point in 1..=CHECK_POINTS {
        let frequency = 0.5 * cutoff * point as f64 / CHECK_POINTS as f64;
        let (Some(exact), Some(approx)) = (
            contact_receptance(full, frequency),
            contact_receptance(reduced, frequency),
        ) else {
            continue;
        };
        let scale = exact.norm();
        if scale > 0.0 && scale.is_finite() {
            frequencies.push(frequency);
            relative_errors.push((&approx - &exact).norm() / scale);
        }
    }
    let max_relative_error = relative_errors.iter().fold(0.0_f64, |acc, v| acc.max(*v));
    ReductionCheck {
        frequencies,
        relative_errors,
        max_relative_error,
    }
}
