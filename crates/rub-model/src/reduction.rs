//! Modal reduction for the time integrator: mass-normalised undamped modes of the
//! non-spinning real form up to a cut-off, by default augmented with residual-flexibility
//! (static-correction) vectors at the contacts, and a check of the reduced model's
//! receptance at the contact stations against the full model's.
//!
//! `q = Φ η` with `Φᵀ M Φ = I`, `Φᵀ K Φ = diag(ω_k²)`; damping and gyroscopic
//! matrices are projected, not diagonalised. No IO.
//!
//! **Static correction** ([`ReductionBasis::StaticCorrected`] of order 1, the default): for every load
//! pattern `b` the contact can apply — the rows of the relative contact map
//! `B = [Bx; By]` (`2n_c` patterns: a contact force acts on the rotor and, opposite, on the
//! stator) and any extra load the caller names (unbalance, gravity) — the residual
//! flexibility `r = K⁻¹ bᵀ − Σ_k φ_k φ_kᵀ bᵀ / ω_k²`, the part of the static response the
//! kept modes miss. The residual vectors are M-orthogonalised against the modes and each
//! other and then re-orthogonalised by the small eigenproblem in their span, so the whole
//! basis still has `Φᵀ M Φ = I` and diagonal `Φᵀ K Φ`; their "frequencies" lie above the
//! cut-off. The reduced static contact receptance `B K⁻¹ Bᵀ` is then exact. Couplings
//! are linear springs inside `K`: the modes already carry their load, so they need no
//! vector of their own. This is the residual-flexibility (MacNeal–Rubin type) correction,
//! not Craig–Bampton: the contact force acts on a *relative* displacement (rotor minus
//! stator), which is one direction per axis here, whereas Craig–Bampton would keep the 4
//! physical boundary coordinates per contact and fixed-interface modes, doubling the
//! added coordinates and losing the free-interface (physical) natural frequencies.
//!
//! [`ReductionBasis::Truncated`] keeps only the modes.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::error::{ModelError, Result};
use crate::system::RealForm;

/// Which basis a modal reduction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReductionBasis {
    /// Modes up to the cut-off plus the residual-flexibility vectors of the contact loads
    /// (and the caller's extra loads), re-orthogonalised. `order` 1 is the static
    /// correction `K⁻¹bᵀ` (one vector per load pattern); order `p` adds the Krylov blocks
    /// `(K⁻¹M)^{j} K⁻¹bᵀ`, `j < p` (load-dependent Ritz vectors), each M-orthogonalised
    /// against everything before it, which also matches the next terms `ω^{2j}/ω_k^{2j+2}`
    /// of the dropped modes' receptance series.
    StaticCorrected {
        /// Number of residual blocks, 1–4 (1: static correction only).
        order: usize,
    },
    /// Modes up to the cut-off only.
    Truncated,
}

impl Default for ReductionBasis {
    /// Static-corrected, order 1.
    fn default() -> Self {
        ReductionBasis::StaticCorrected { order: 1 }
    }
}

impl ReductionBasis {
    /// The config spelling: `"static-corrected"` or `"truncated"`.
    pub fn name(&self) -> &'static str {
        match self {
            ReductionBasis::StaticCorrected { .. } => "static-corrected",
            ReductionBasis::Truncated => "truncated",
        }
    }
}

/// Largest residual order of [`ReductionBasis::StaticCorrected`].
pub const MAX_STATIC_ORDER: usize = 4;

/// What to reduce to.
#[derive(Debug, Clone, PartialEq)]
pub struct ReductionOptions {
    /// Keep every undamped mode with natural frequency `≤ cutoff` (rad/s), > 0.
    pub cutoff: f64,
    /// Truncated or static-corrected.
    pub basis: ReductionBasis,
    /// Extra load patterns (length `N` each, physical real coordinates) that get their own
    /// residual vector in a static-corrected basis (unbalance maps, gravity).
    pub extra_loads: Vec<DVector<f64>>,
    /// Linear contact stiffness (N/m), if known: the check then also runs up to the
    /// contact-loaded frequency ([`ReductionCheck::loaded_frequency`]).
    pub contact_stiffness: Option<f64>,
}

impl ReductionOptions {
    /// Static-corrected, no extra loads, no contact stiffness.
    pub fn new(cutoff: f64) -> Self {
        Self {
            cutoff,
            basis: ReductionBasis::default(),
            extra_loads: Vec::new(),
            contact_stiffness: None,
        }
    }
}

/// The error of a reduced model at the contact stations.
#[derive(Debug, Clone, PartialEq)]
pub struct ReductionCheck {
    /// Frequencies checked (rad/s), evenly over `[0, cutoff]` (both ends included), then,
    /// if the contact-loaded frequency is above the cut-off, evenly over
    /// `(cutoff, loaded_frequency]`.
    pub frequencies: Vec<f64>,
    /// Relative Frobenius error `‖H_r − H‖/‖H‖` of the `2n_c × 2n_c` contact receptance
    /// `H(ω) = B (K − ω²M + iωC)⁻¹ Bᵀ` (spin 0) at each frequency.
    pub relative_errors: Vec<f64>,
    /// The largest error over `[0, cutoff]`.
    pub max_relative_error: f64,
    /// The largest error over `[0, cutoff/2]`, the band a cut-off of twice the highest
    /// frequency of interest is meant to serve.
    pub max_relative_error_half_band: f64,
    /// The contact-loaded frequency (rad/s): the natural frequency of the full model with
    /// every contact closed by its linear stiffness `k_c` in x and y whose mode puts the
    /// largest share of its strain energy into the contact springs. `None` without a
    /// contact stiffness.
    pub loaded_frequency: Option<f64>,
    /// The largest error over `[0, max(cutoff, loaded_frequency)]`.
    pub max_relative_error_to_loaded: Option<f64>,
    /// The same contact-loaded frequency of the reduced model (rad/s): far below
    /// `loaded_frequency` when the basis cannot carry the stiff contact's own mode.
    pub reduced_loaded_frequency: Option<f64>,
}

/// A reduced real form and its basis.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalReduction {
    /// `Φ` (`N × r`), mass-normalised columns: the kept modes, then the static vectors.
    pub basis: DMatrix<f64>,
    /// Truncated or static-corrected.
    pub kind: ReductionBasis,
    /// Undamped natural frequencies of the kept modes (rad/s), ascending.
    pub frequencies: Vec<f64>,
    /// `√(ψᵀKψ)` of the re-orthogonalised static vectors (rad/s), ascending; empty when
    /// truncated.
    pub static_frequencies: Vec<f64>,
    /// The reduced form in modal coordinates.
    pub form: RealForm,
    /// Accuracy at the contacts.
    pub check: ReductionCheck,
}

/// Number of frequencies the contact receptance is checked at over `[0, cutoff]`.
const CHECK_POINTS: usize = 41;
/// Number of further frequencies over `(cutoff, loaded_frequency]`.
const LOADED_CHECK_POINTS: usize = 40;
/// A residual direction whose M-norm is below this fraction of its load's static
/// response is already spanned (by the modes or earlier vectors) and dropped.
const SPANNED: f64 = 1e-8;

/// Keeps every undamped mode with natural frequency `≤ cutoff` (rad/s), static-corrected.
pub fn reduce(form: &RealForm, cutoff: f64) -> Result<ModalReduction> {
    reduce_with(form, &ReductionOptions::new(cutoff))
}

/// Reduces `form` as `options` say.
pub fn reduce_with(form: &RealForm, options: &ReductionOptions) -> Result<ModalReduction> {
    let cutoff = options.cutoff;
    if !(cutoff.is_finite() && cutoff > 0.0) {
        return Err(ModelError::OutOfRange {
            name: "cutoff".into(),
            value: cutoff,
            requirement: "must be finite and > 0 (rad/s)".into(),
        });
    }
    if let Some(stiffness) = options.contact_stiffness {
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(ModelError::OutOfRange {
                name: "contact stiffness".into(),
                value: stiffness,
                requirement: "must be finite and > 0 (N/m)".into(),
            });
        }
    }
    let n = form.n_dofs();
    for load in &options.extra_loads {
        if load.len() != n {
            return Err(ModelError::OutOfRange {
                name: "extra load length".into(),
                value: load.len() as f64,
                requirement: format!("must equal the number of coordinates ({n})"),
            });
        }
    }
    let (vectors, squared) = undamped_modes(form, &form.stiffness)?;
    let frequency = |value: f64| value.max(0.0).sqrt();
    let kept: Vec<usize> = (0..squared.len())
        .filter(|&idx| frequency(squared[idx]) <= cutoff)
        .collect();
    if kept.is_empty() {
        return Err(ModelError::EmptyReduction {
            cutoff,
            lowest: frequency(squared[0]),
        });
    }
    let modes = DMatrix::from_fn(n, kept.len(), |row, col| vectors[(row, kept[col])]);
    let frequencies: Vec<f64> = kept.iter().map(|&idx| frequency(squared[idx])).collect();
    let (basis, static_frequencies) = match options.basis {
        ReductionBasis::Truncated => (modes, Vec::new()),
        ReductionBasis::StaticCorrected { order } => {
            if !(1..=MAX_STATIC_ORDER).contains(&order) {
                return Err(ModelError::OutOfRange {
                    name: "static-correction order".into(),
                    value: order as f64,
                    requirement: format!("must be an integer in [1, {MAX_STATIC_ORDER}]"),
                });
            }
            let contact_loads = form.relative_contact_map().transpose();
            let mut loads = DMatrix::zeros(n, contact_loads.ncols() + options.extra_loads.len());
            loads
                .columns_mut(0, contact_loads.ncols())
                .copy_from(&contact_loads);
            for (idx, load) in options.extra_loads.iter().enumerate() {
                loads.set_column(contact_loads.ncols() + idx, load);
            }
            static_corrected(form, modes, &loads, order)?
        }
    };
    let reduced = form.in_basis(&basis, &format!("{} (reduced)", form.name));
    let check = check_reduction(form, &reduced, cutoff, options.contact_stiffness);
    Ok(ModalReduction {
        basis,
        kind: options.basis,
        frequencies,
        static_frequencies,
        form: reduced,
        check,
    })
}

/// Mass-normalised undamped modes of `(stiffness, M)`, ascending: `(Φ, ω²)`.
fn undamped_modes(form: &RealForm, stiffness: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>)> {
    let singular = || ModelError::SingularMass {
        body: form.name.clone(),
    };
    let cholesky = form.mass.clone().cholesky().ok_or_else(singular)?;
    let lower_inverse = cholesky.l().try_inverse().ok_or_else(singular)?;
    // A = L⁻¹ K L⁻ᵀ is symmetric with eigenvalues ω²; Φ = L⁻ᵀ V.
    let (eigenvalues, vectors) =
        ascending_symmetric_eigen(&(&lower_inverse * stiffness * lower_inverse.transpose()));
    Ok((lower_inverse.transpose() * vectors, eigenvalues))
}

/// The eigenpairs of the symmetric part `(A + Aᵀ)/2` of the square `matrix`, eigenvalues
/// ascending: `(eigenvalues, eigenvectors as columns in that order)`.
fn ascending_symmetric_eigen(matrix: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let symmetric = (matrix + matrix.transpose()) * 0.5;
    let eigen = symmetric.symmetric_eigen();
    let mut order: Vec<usize> = (0..eigen.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let vectors = DMatrix::from_fn(matrix.nrows(), order.len(), |row, col| {
        eigen.eigenvectors[(row, order[col])]
    });
    (
        order.iter().map(|&idx| eigen.eigenvalues[idx]).collect(),
        vectors,
    )
}

/// `[Φ, Ψ]`: the modes and the re-orthogonalised residual vectors of `loads` (`N × m`),
/// with the frequencies `√(ψᵀKψ)` of `Ψ`.
fn static_corrected(
    form: &RealForm,
    modes: DMatrix<f64>,
    loads: &DMatrix<f64>,
    order: usize,
) -> Result<(DMatrix<f64>, Vec<f64>)> {
    let mass = &form.mass;
    // K⁻¹ bᵀ; a singular K (a free body) is shifted by σM, σ = 1e-6 of the highest kept
    // ω²: the residual is then that of the shifted problem, still orthogonalised below.
    let cholesky = form.stiffness.clone().cholesky();
    let shift = {
        let highest = modes
            .column_iter()
            .map(|phi| (phi.transpose() * &form.stiffness * phi)[(0, 0)])
            .fold(0.0_f64, f64::max);
        1e-6 * highest.max(1.0)
    };
    let shifted = (&form.stiffness + mass * shift).lu();
    let solve = |right: &DMatrix<f64>| -> Result<DMatrix<f64>> {
        match &cholesky {
            Some(cholesky) => Ok(cholesky.solve(right)),
            None => shifted.solve(right).ok_or_else(|| ModelError::OutOfRange {
                name: "shifted stiffness K + σM".into(),
                value: shift,
                requirement: "must be non-singular for the static correction".into(),
            }),
        }
    };
    // Gram–Schmidt in the M inner product, twice (re-orthogonalisation), against the modes
    // and the vectors kept so far; a direction already spanned is dropped. Block j + 1 is
    // K⁻¹M times the vectors block j kept.
    let mut kept: Vec<DVector<f64>> = Vec::new();
    let mut response = solve(loads)?;
    for block in 0..order {
        let block_start = kept.len();
        for column in response.column_iter() {
            let mut vector = column.clone_owned();
            let scale = (vector.transpose() * mass * &vector)[(0, 0)]
                .max(0.0)
                .sqrt();
            if scale == 0.0 || !scale.is_finite() {
                continue;
            }
            for _ in 0..2 {
                let weights = modes.transpose() * (mass * &vector);
                vector -= &modes * weights;
                for other in &kept {
                    let weight = (other.transpose() * mass * &vector)[(0, 0)];
                    vector -= other * weight;
                }
            }
            let norm = (vector.transpose() * mass * &vector)[(0, 0)]
                .max(0.0)
                .sqrt();
            if norm > SPANNED * scale {
                kept.push(vector / norm);
            }
        }
        if block + 1 == order || kept.len() == block_start {
            break;
        }
        response = solve(&(mass * DMatrix::from_columns(&kept[block_start..])))?;
    }
    if kept.is_empty() {
        return Ok((modes, Vec::new()));
    }
    let residual = DMatrix::from_columns(&kept);
    // ΨᵀMΨ = I already; diagonalise ΨᵀKΨ in the span so the basis keeps diagonal K.
    let (eigenvalues, rotation) =
        ascending_symmetric_eigen(&(residual.transpose() * &form.stiffness * &residual));
    let rotated = residual * rotation;
    let frequencies = eigenvalues
        .iter()
        .map(|value| value.max(0.0).sqrt())
        .collect();
    let mut basis = DMatrix::zeros(modes.nrows(), modes.ncols() + rotated.ncols());
    basis.columns_mut(0, modes.ncols()).copy_from(&modes);
    basis
        .columns_mut(modes.ncols(), rotated.ncols())
        .copy_from(&rotated);
    Ok((basis, frequencies))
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

/// The contact-loaded frequency of `form` with linear contact stiffness `stiffness`
/// (N/m) in x and y at every contact (see [`ReductionCheck::loaded_frequency`]).
pub fn contact_loaded_frequency(form: &RealForm, stiffness: f64) -> Option<f64> {
    let map = form.relative_contact_map();
    let loaded = &form.stiffness + map.transpose() * &map * stiffness;
    let (vectors, squared) = undamped_modes(form, &loaded).ok()?;
    let mut best: Option<(f64, f64)> = None;
    for (idx, value) in squared.iter().enumerate() {
        if *value <= 0.0 {
            continue;
        }
        let at_contacts = &map * vectors.column(idx);
        let share = stiffness * at_contacts.norm_squared() / value;
        if best.is_none_or(|(top, _)| share > top) {
            best = Some((share, value.sqrt()));
        }
    }
    best.map(|(_, frequency)| frequency)
}

fn relative_error(full: &RealForm, reduced: &RealForm, frequency: f64) -> Option<f64> {
    let (Some(exact), Some(approx)) = (
        contact_receptance(full, frequency),
        contact_receptance(reduced, frequency),
    ) else {
        return None;
    };
    let scale = exact.norm();
    (scale > 0.0 && scale.is_finite()).then(|| (&approx - &exact).norm() / scale)
}

fn check_reduction(
    full: &RealForm,
    reduced: &RealForm,
    cutoff: f64,
    contact_stiffness: Option<f64>,
) -> ReductionCheck {
    let mut frequencies = Vec::with_capacity(CHECK_POINTS + LOADED_CHECK_POINTS);
    let mut relative_errors = Vec::with_capacity(CHECK_POINTS + LOADED_CHECK_POINTS);
    let loaded_frequency = contact_stiffness.and_then(|k| contact_loaded_frequency(full, k));
    let mut grid: Vec<f64> = (0..CHECK_POINTS)
        .map(|point| cutoff * point as f64 / (CHECK_POINTS - 1) as f64)
        .collect();
    if let Some(loaded) = loaded_frequency.filter(|&w| w > cutoff) {
        grid.extend(
            (1..=LOADED_CHECK_POINTS).map(|point| {
                cutoff + (loaded - cutoff) * point as f64 / LOADED_CHECK_POINTS as f64
            }),
        );
    }
    for frequency in grid {
        if let Some(error) = relative_error(full, reduced, frequency) {
            frequencies.push(frequency);
            relative_errors.push(error);
        }
    }
    let max_up_to = |top: f64| {
        frequencies
            .iter()
            .zip(&relative_errors)
            .filter(|(w, _)| **w <= top)
            .fold(0.0_f64, |acc, (_, e)| acc.max(*e))
    };
    ReductionCheck {
        max_relative_error: max_up_to(cutoff),
        max_relative_error_half_band: max_up_to(0.5 * cutoff),
        reduced_loaded_frequency: contact_stiffness
            .and_then(|k| contact_loaded_frequency(reduced, k)),
        max_relative_error_to_loaded: loaded_frequency.map(|_| max_up_to(f64::INFINITY)),
        frequencies,
        relative_errors,
        loaded_frequency,
    }
}
