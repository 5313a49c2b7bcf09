//! Stability of a steady solution: the eigenvalues of the rotating-frame linearisation
//! `A = ∂f/∂y − ωJ` ([`crate::SteadyModel::rotating_jacobian`]), the least-damped one and
//! its mode shape at the contacts.
//!
//! Rotating the orbit gives another orbit, so `A (J y₀) = 0` exactly: one eigenvalue is
//! the symmetry's zero. It is removed (the eigenvalue of least modulus; its modulus is
//! reported so a caller can see it is rounding-small). The solution is stable when every
//! other eigenvalue has a negative real part. Eigenvalues in the rotating frame are
//! growth rates (1/s) of perturbations of the circular orbit; an imaginary part `ν` is a
//! modulation at `ν` (rad/s) seen from the rotating frame.
//!
//! Eigenvalues by nalgebra's real Schur form; the eigenvector of the least-damped
//! eigenvalue by two steps of inverse iteration (complex LU) from a fixed start.

use nalgebra::{DMatrix, DVector, Schur};
use num_complex::Complex64;

use crate::error::{Result, SteadyError};
use crate::model::SteadyModel;

/// Mode shape of one contact: the perturbation of `d_j` resolved along the steady contact
/// normal `u_j` (radial, positive = penetrating) and tangent `i u_j`, complex amplitudes
/// (m per unit modal amplitude, normalised so the largest over all contacts is 1; all zero
/// when the mode does not move the contacts, below 1e-9 of its coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModeShape {
    /// Radial amplitude.
    pub radial: Complex64,
    /// Tangential amplitude.
    pub tangential: Complex64,
}

/// The stability of one steady solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// Eigenvalues (1/s) of the rotating-frame linearisation without the symmetry's zero,
    /// sorted by decreasing real part.
    pub eigenvalues: Vec<Complex64>,
    /// `|λ|` (1/s) of the removed symmetry eigenvalue, the largest of them if several (the
    /// rigid rolling contacts' phase family; rounding-small on a converged solution).
    pub symmetry_eigenvalue: f64,
    /// Number of eigenvalues with a positive real part.
    pub unstable_count: usize,
    /// The least-damped eigenvalue (largest real part).
    pub least_damped: Complex64,
    /// Its mode shape at each contact.
    pub mode_shape: Vec<ContactModeShape>,
}

impl Stability {
    /// Every eigenvalue (the symmetry's zero removed) has a negative real part.
    pub fn is_stable(&self) -> bool {
        self.unstable_count == 0
    }
}

/// Eigenvalues of a real square matrix; `None` if the Schur iteration does not converge.
///
/// The matrix is balanced first ([`balance`]): a similarity by powers of two, so the
/// eigenvalues are unchanged exactly, while the rounding of the Schur iteration, which
/// scales with the matrix norm, falls with it. A regularised contact's linearisation
/// mixes entries of order `μN/(m v_ε)` and `k_c/m` (1e9 1/s²) with the rotor's (1e2):
/// unbalanced, its least-damped eigenvalue carries errors of order 1e3 1/s
/// (docs/analytic.md, "Unequally pressed contacts").
pub fn eigenvalues(matrix: &DMatrix<f64>) -> Option<Vec<Complex64>> {
    let matrix = balance(matrix);
    let schur = Schur::try_new(matrix.clone(), 1e-15 * matrix.amax().max(1.0), 10_000)?;
    Some(
        schur
            .complex_eigenvalues()
            .iter()
            .map(|v| Complex64::new(v.re, v.im))
            .collect(),
    )
}

/// `D⁻¹AD` with `D` diagonal, powers of two, chosen so that each row and column have
/// off-diagonal 1-norms within a factor of two (Parlett and Reinsch's balancing, as
/// LAPACK's `dgebal` without the permutation). Powers of two make the similarity exact
/// in floating point.
pub fn balance(matrix: &DMatrix<f64>) -> DMatrix<f64> {
    let scale = balancing_scale(matrix);
    DMatrix::from_fn(matrix.nrows(), matrix.ncols(), |row, col| {
        matrix[(row, col)] * scale[col] / scale[row]
    })
}

/// The diagonal `D` (powers of two) of [`balance`]: `balance(A) = D⁻¹AD`.
pub fn balancing_scale(matrix: &DMatrix<f64>) -> DVector<f64> {
    let n = matrix.nrows();
    let mut out = matrix.clone();
    let mut scale = DVector::from_element(n, 1.0);
    // Each sweep that changes a scale reduces the sum of the norms by at least 5 %;
    // the bound only guards against a non-finite matrix.
    for _ in 0..200 {
        let mut changed = false;
        for i in 0..n {
            let column: f64 = (0..n).filter(|&k| k != i).map(|k| out[(k, i)].abs()).sum();
            let row: f64 = (0..n).filter(|&k| k != i).map(|k| out[(i, k)].abs()).sum();
            if !(column > 0.0 && row > 0.0 && column.is_finite() && row.is_finite()) {
                continue;
            }
            let (mut c, mut r, mut factor) = (column, row, 1.0);
            while c < 0.5 * r {
                c *= 2.0;
                r *= 0.5;
                factor *= 2.0;
            }
            while c >= 2.0 * r {
                c *= 0.5;
                r *= 2.0;
                factor *= 0.5;
            }
            if c + r < 0.95 * (column + row) {
                changed = true;
                scale[i] *= factor;
                for k in 0..n {
                    out[(i, k)] /= factor;
                    out[(k, i)] *= factor;
                }
            }
        }
        if !changed {
            break;
        }
    }
    scale
}

/// The stability of the steady solution `(y₀, ω)` at spin `Ω`.
pub fn stability(
    model: &mut SteadyModel,
    state: &[f64],
    precession: f64,
    spin: f64,
) -> Result<Stability> {
    let matrix = model.rotating_jacobian(state, precession, spin)?;
    let n = model.n_coordinates();
    let (relative_x, relative_y) = model.relative_maps();
    stability_of_matrix(&matrix, spin, 1, |vector| {
        contact_mode_shape(relative_x, relative_y, &state[..n], vector)
    })
}

/// The stability read from a linearisation `matrix` whose `neutral` structural zero
/// eigenvalues (the rotation's, and for rigid rolling contacts the relative contact
/// phases') are removed, those of least modulus; `mode_at` resolves the least-damped
/// eigenvector at the contacts. Shared by the compliant ([`stability`], one zero) and the
/// rigid-contact ([`crate::rigid`]) linearisations.
pub(crate) fn stability_of_matrix<F>(
    matrix: &DMatrix<f64>,
    spin: f64,
    neutral: usize,
    mode_at: F,
) -> Result<Stability>
where
    F: FnOnce(&DVector<Complex64>) -> Vec<ContactModeShape>,
{
    let dimension = matrix.nrows();
    let mut values = eigenvalues(matrix).ok_or(SteadyError::Eigenvalues { spin, dimension })?;
    if values.len() <= neutral {
        return Err(SteadyError::Eigenvalues { spin, dimension });
    }
    values.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    let symmetry = values
        .drain(..neutral)
        .fold(0.0_f64, |acc, v| acc.max(v.norm()));
    values.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    let least_damped = *values
        .first()
        .ok_or(SteadyError::Eigenvalues { spin, dimension })?;
    let unstable_count = values.iter().filter(|v| v.re > 0.0).count();
    let vector = eigenvector(matrix, least_damped).ok_or(SteadyError::Singular {
        what: "inverse iteration".into(),
        spin,
    })?;
    let mode_shape = mode_at(&vector);
    Ok(Stability {
        eigenvalues: values,
        symmetry_eigenvalue: symmetry,
        unstable_count,
        least_damped,
        mode_shape,
    })
}

/// Right eigenvector of `matrix` for the eigenvalue `value`, by inverse iteration with a
/// shift `1e-9` (relative) off the eigenvalue.
pub fn eigenvector(matrix: &DMatrix<f64>, value: Complex64) -> Option<DVector<Complex64>> {
    let n = matrix.nrows();
    let scale = matrix.amax().max(value.norm()).max(1e-300);
    let shift = value + Complex64::new(1e-9 * scale, 1e-9 * scale);
    let shifted = DMatrix::from_fn(n, n, |row, col| {
        let diagonal = if row == col {
            shift
        } else {
            Complex64::new(0.0, 0.0)
        };
        Complex64::new(matrix[(row, col)], 0.0) - diagonal
    });
    let lu = shifted.lu();
    let mut vector = DVector::from_fn(n, |idx, _| Complex64::new(1.0 + 0.1 * idx as f64, 0.3));
    for _ in 0..3 {
        vector = lu.solve(&vector)?;
        let norm = vector.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        vector /= Complex64::new(norm, 0.0);
    }
    Some(vector)
}

/// The perturbation `δd_j` of the eigenvector at each contact, radial and tangential:
/// `relative_x`, `relative_y` are the `n_c × n` maps of the relative contact displacement,
/// `coordinates` the steady `q` (its `d_j` gives the normal), `vector` the eigenvector
/// (its first `n` entries are `δq`).
pub(crate) fn contact_mode_shape(
    relative_x: &DMatrix<f64>,
    relative_y: &DMatrix<f64>,
    coordinates: &[f64],
    vector: &DVector<Complex64>,
) -> Vec<ContactModeShape> {
    let n = coordinates.len();
    let mut shapes: Vec<ContactModeShape> = (0..relative_x.nrows())
        .map(|contact| {
            let dx: f64 = (0..n)
                .map(|col| relative_x[(contact, col)] * coordinates[col])
                .sum();
            let dy: f64 = (0..n)
                .map(|col| relative_y[(contact, col)] * coordinates[col])
                .sum();
            let distance = (dx * dx + dy * dy).sqrt().max(f64::MIN_POSITIVE);
            let normal = [dx / distance, dy / distance];
            let mut delta = [Complex64::new(0.0, 0.0); 2];
            for col in 0..n {
                delta[0] += vector[col] * relative_x[(contact, col)];
                delta[1] += vector[col] * relative_y[(contact, col)];
            }
            ContactModeShape {
                radial: delta[0] * normal[0] + delta[1] * normal[1],
                tangential: -delta[0] * normal[1] + delta[1] * normal[0],
            }
        })
        .collect();
    let largest = shapes
        .iter()
        .flat_map(|shape| [shape.radial, shape.tangential])
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(Complex64::new(1.0, 0.0));
    // A mode that does not move the contacts (a rigid rolling contact's, δd = 0) has
    // contact amplitudes at rounding level against its coordinates: reported as zero
    // rather than as noise normalised to 1.
    let coordinates_norm = (0..n).map(|i| vector[i].norm_sqr()).sum::<f64>().sqrt();
    let row_norm = relative_x
        .row_iter()
        .chain(relative_y.row_iter())
        .map(|row| row.norm())
        .fold(0.0_f64, f64::max);
    if largest.norm() <= 1e-9 * coordinates_norm * row_norm {
        for shape in &mut shapes {
            shape.radial = Complex64::new(0.0, 0.0);
            shape.tangential = Complex64::new(0.0, 0.0);
        }
    } else if largest.norm() > 0.0 {
        let unit = largest.conj() / (largest.norm() * largest.norm());
        for shape in &mut shapes {
            shape.radial *= unit;
            shape.tangential *= unit;
        }
    }
    shapes
}
