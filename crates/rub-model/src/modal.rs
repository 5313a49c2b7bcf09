//! Complex eigenvalues and mode shapes of the linear model as functions of spin:
//! natural frequencies, damping ratios, forward/backward whirl labels, and the
//! mode shape at each contact station. The Campbell diagram is a list of these.
//!
//! Eigenvalues `λ` belong to motions `∝ e^{λt}`. In the complex form the
//! precession is `ω = Im λ`, signed: `ω > 0` forward, `ω < 0` backward
//! (physics.md §1). In the real form eigenvalues come in conjugate pairs and the
//! direction is read from the mode shape. Damping ratio `ζ = −Re λ/|λ|`.
//!
//! Method: first-order state `[q; q̇/ω_s]` (`ω_s` balances the blocks), complex
//! Schur decomposition (nalgebra), eigenvectors by back-substitution on the
//! triangular factor. This module does no IO.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{ModelError, Result};
use crate::system::{ComplexForm, CoordinatePair, RealForm};
use crate::tracking::{has_frequency, track, TrackLabel, Tracks};

/// Direction of precession of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WhirlDirection {
    /// Forward (with the spin): `ω > 0`.
    Forward,
    /// Backward (against the spin): `ω < 0`.
    Backward,
    /// Not oscillatory (`Im λ ≈ 0`, or `ζ ≥ OVERDAMPED_RATIO`): rigid-body or overdamped.
    NonOscillatory,
    /// Real form only: forward and backward content equal (degenerate pair).
    Indeterminate,
}

impl WhirlDirection {
    /// Short label for tables and files.
    pub fn label(self) -> &'static str {
        match self {
            WhirlDirection::Forward => "forward",
            WhirlDirection::Backward => "backward",
            WhirlDirection::NonOscillatory => "non-oscillatory",
            WhirlDirection::Indeterminate => "indeterminate",
        }
    }
}

/// One mode at one spin.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue `λ` (1/s).
    pub eigenvalue: Complex64,
    /// Signed precession `ω` (rad/s): `Im λ` in the complex form; in the real form
    /// `+|Im λ|` for forward and `−|Im λ|` for backward modes.
    pub precession: f64,
    /// Damping ratio `ζ = −Re λ/|λ|` (0 for `λ = 0`).
    pub damping_ratio: f64,
    /// Direction label.
    pub direction: WhirlDirection,
    /// Forward fraction of the shape, `|F|²/(|F|² + |B|²)` (1 forward, 0 backward).
    pub forward_fraction: f64,
    /// Signed orbit ellipticity at the dominant station, `(|F| − |B|)/(|F| + |B|)`:
    /// the minor-to-major axis ratio, positive for a forward orbit, 0 for a linear
    /// one (±1 in the complex form, whose orbits are circles; 0 when not oscillatory).
    pub ellipticity: f64,
    /// Complex lateral displacement of each contact's rotor station, normalised so
    /// the largest rotor or stator entry has modulus 1 (m per unit modal amplitude).
    pub rotor_contact_shape: Vec<Complex64>,
    /// Same for each contact's stator station.
    pub stator_contact_shape: Vec<Complex64>,
}

impl Mode {
    /// `|Im λ|` (rad/s): the damped natural frequency.
    pub fn damped_frequency(&self) -> f64 {
        self.eigenvalue.im.abs()
    }
}

/// Relative threshold below which `|Im λ|` counts as zero.
const OSCILLATION_THRESHOLD: f64 = 1e-9;

/// Damping ratio at and above which a mode counts as non-oscillatory
/// (overdamped: `|Im λ| < 0.14 |λ|`). Stiffness-proportional damping makes the
/// highest beam modes so; gyroscopic coupling then gives them a tiny `Im λ` that
/// would otherwise clutter the Campbell diagram.
pub const OVERDAMPED_RATIO: f64 = 0.99;

/// `|λ|` below this fraction of the state scale `ω_s = √max|M⁻¹K|` is a rigid-body
/// (zero) eigenvalue: the Jordan blocks of free bodies split by `√ε ω_s ≈ 1e-8 ω_s`
/// in floating point, so 1e-6 leaves a factor 100 of margin.
const RIGID_BODY_THRESHOLD: f64 = 1e-6;

/// Whether an eigenvalue is an oscillatory (underdamped, non-zero) mode.
fn is_oscillatory(eigenvalue: Complex64, scale: f64) -> bool {
    eigenvalue.norm() > RIGID_BODY_THRESHOLD * scale
        && eigenvalue.im.abs() > OSCILLATION_THRESHOLD * eigenvalue.norm()
        && damping_ratio(eigenvalue) < OVERDAMPED_RATIO
}

/// One attempt of the Schur iteration: its label (written into a recovered spin's
/// note), whether the matrix is balanced first, the shift `σ/‖A‖`, and the iteration
/// budget per state.
struct Attempt {
    label: &'static str,
    balance: bool,
    shift: f64,
    iterations_per_state: usize,
}

/// The attempts, in order: the plain iteration; on failure the same matrix balanced
/// (a diagonal similarity by powers of 2, Parlett & Reinsch 1969, which changes no
/// eigenvalue and rescales the eigenvectors exactly); then balanced and shifted by a
/// complex `σ` (eigenvalues of `A − σI` are `λ − σ`, eigenvectors the same) with ten
/// times the iteration budget. A shift moves the deflation tests off the tiny
/// subdiagonal entries a nearly defective pair leaves.
const ATTEMPTS: [Attempt; 3] = [
    Attempt {
        label: "plain",
        balance: false,
        shift: 0.0,
        iterations_per_state: 100,
    },
    Attempt {
        label: "balanced",
        balance: true,
        shift: 0.0,
        iterations_per_state: 100,
    },
    Attempt {
        label: "balanced and shifted",
        balance: true,
        shift: 0.137,
        iterations_per_state: 1000,
    },
];

/// Diagonal balancing `B = D⁻¹ A D` (radix 2, row and column 1-norms equalised to
/// within 5 %); returns `D`'s diagonal.
fn balance(matrix: &mut DMatrix<Complex64>) -> Vec<f64> {
    let size = matrix.nrows();
    let mut scale = vec![1.0_f64; size];
    let l1 = |v: &Complex64| v.re.abs() + v.im.abs();
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..size {
            let mut column = 0.0;
            let mut row = 0.0;
            for j in 0..size {
                if j != i {
                    column += l1(&matrix[(j, i)]);
                    row += l1(&matrix[(i, j)]);
                }
            }
            if column == 0.0 || row == 0.0 {
                continue;
            }
            let total = column + row;
            let mut factor = 1.0;
            let mut c = column;
            while c < row / 2.0 {
                factor *= 2.0;
                c *= 4.0;
            }
            while c >= row * 2.0 {
                factor /= 2.0;
                c /= 4.0;
            }
            if (c + row) / factor < 0.95 * total && factor != 1.0 {
                converged = false;
                scale[i] *= factor;
                for j in 0..size {
                    matrix[(i, j)] /= factor;
                    matrix[(j, i)] *= factor;
                }
            }
        }
        if converged {
            break;
        }
    }
    scale
}

/// Eigen-decomposition of a complex square matrix: eigenvalues and right eigenvectors.
/// Tries [`ATTEMPTS`] in order; the error names the last one.
pub(crate) fn eigen_decompose(
    matrix: DMatrix<Complex64>,
    what: &str,
    spin: f64,
) -> Result<(Vec<Complex64>, DMatrix<Complex64>)> {
    let mut failure = None;
    for attempt in &ATTEMPTS {
        match eigen_attempt(matrix.clone(), what, spin, attempt) {
            Ok(result) => return Ok(result),
            Err(error) => failure = Some(error),
        }
    }
    Err(failure.expect("at least one attempt"))
}

fn eigen_attempt(
    mut matrix: DMatrix<Complex64>,
    what: &str,
    spin: f64,
    attempt: &Attempt,
) -> Result<(Vec<Complex64>, DMatrix<Complex64>)> {
    let size = matrix.nrows();
    let scaling = if attempt.balance {
        balance(&mut matrix)
    } else {
        vec![1.0; size]
    };
    let norm = matrix
        .iter()
        .fold(0.0_f64, |acc, v| acc.max(v.norm()))
        .max(f64::MIN_POSITIVE);
    let shift = Complex64::new(0.6, 0.8) * (attempt.shift * norm);
    for idx in 0..size {
        matrix[(idx, idx)] -= shift;
    }
    let schur =
        nalgebra::Schur::try_new(matrix, 1e-15, attempt.iterations_per_state * size.max(10))
            .ok_or_else(|| ModelError::EigenFailed {
                what: format!("{what} ({} Schur iteration)", attempt.label),
                spin,
                size,
            })?;
    let (unitary, triangular) = schur.unpack();
    let eigenvalues: Vec<Complex64> = (0..size)
        .map(|idx| triangular[(idx, idx)] + shift)
        .collect();
    // Last-line guard: no NaN or infinity reaches a table or a file as a frequency.
    if let Some(index) = eigenvalues
        .iter()
        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(ModelError::NonFiniteEigenvalue {
            what: what.to_string(),
            spin,
            index,
            size,
        });
    }
    // Right eigenvectors of the triangular factor by back-substitution, guarding
    // near-equal diagonal entries (repeated eigenvalues) as LAPACK's trevc does.
    let guard = norm * 1e-14;
    let mut vectors = DMatrix::<Complex64>::zeros(size, size);
    let mut y = vec![Complex64::new(0.0, 0.0); size];
    for k in 0..size {
        y.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
        y[k] = Complex64::new(1.0, 0.0);
        let lambda = triangular[(k, k)];
        for i in (0..k).rev() {
            let mut sum = Complex64::new(0.0, 0.0);
            for j in (i + 1)..=k {
                sum += triangular[(i, j)] * y[j];
            }
            let mut denominator = triangular[(i, i)] - lambda;
            if denominator.norm() < guard {
                denominator = Complex64::new(guard, 0.0);
            }
            y[i] = -sum / denominator;
        }
        // Rescale to avoid overflow, then x = Q y.
        let scale = y.iter().fold(0.0_f64, |acc, v| acc.max(v.norm()));
        for row in 0..size {
            let mut value = Complex64::new(0.0, 0.0);
            for j in 0..=k {
                value += unitary[(row, j)] * y[j];
            }
            vectors[(row, k)] = value * scaling[row] / scale;
        }
    }
    Ok((eigenvalues, vectors))
}

/// First-order state matrix of `M q̈ + D q̇ + K q = 0`, state `[q; q̇/ω_s]`.
fn state_matrix(
    mass: &DMatrix<f64>,
    velocity_term: &DMatrix<Complex64>,
    stiffness: &DMatrix<f64>,
    what: &str,
) -> Result<(DMatrix<Complex64>, f64)> {
    let n = mass.nrows();
    let cholesky = mass
        .clone()
        .cholesky()
        .ok_or_else(|| ModelError::SingularMass {
            body: what.to_string(),
        })?;
    let mass_inverse = cholesky.inverse();
    let minv_k = &mass_inverse * stiffness;
    let scale = minv_k
        .iter()
        .fold(0.0_f64, |acc, v| acc.max(v.abs()))
        .sqrt();
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let minv_c = mass_inverse.map(|v| Complex64::new(v, 0.0)) * velocity_term;
    let mut state = DMatrix::<Complex64>::zeros(2 * n, 2 * n);
    for row in 0..n {
        state[(row, n + row)] = Complex64::new(scale, 0.0);
        for col in 0..n {
            state[(n + row, col)] = Complex64::new(-minv_k[(row, col)] / scale, 0.0);
            state[(n + row, n + col)] = -minv_c[(row, col)];
        }
    }
    Ok((state, scale))
}

fn damping_ratio(eigenvalue: Complex64) -> f64 {
    let modulus = eigenvalue.norm();
    if modulus > 0.0 {
        -eigenvalue.re / modulus
    } else {
        0.0
    }
}

fn normalised_shapes(
    rotor: Vec<Complex64>,
    stator: Vec<Complex64>,
) -> (Vec<Complex64>, Vec<Complex64>) {
    let largest = rotor
        .iter()
        .chain(stator.iter())
        .fold(0.0_f64, |acc, v| acc.max(v.norm()));
    if largest > 0.0 {
        // Also rotate so the largest entry is real and positive.
        let pivot = rotor
            .iter()
            .chain(stator.iter())
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .expect("non-empty");
        let factor = pivot.conj() / (pivot.norm() * largest);
        (
            rotor.into_iter().map(|v| v * factor).collect(),
            stator.into_iter().map(|v| v * factor).collect(),
        )
    } else {
        (rotor, stator)
    }
}

fn apply_map(map: &DMatrix<f64>, vector: &[Complex64]) -> Vec<Complex64> {
    (0..map.nrows())
        .map(|row| {
            (0..map.ncols())
                .map(|col| vector[col] * map[(row, col)])
                .sum()
        })
        .collect()
}

/// Modes of the complex form at spin `Ω` (rad/s), sorted by `|Im λ|` then by
/// precession; every eigenvalue of the `2n` state is returned.
pub fn complex_modes(form: &ComplexForm, spin: f64) -> Result<Vec<Mode>> {
    complex_modes_and_shapes(form, spin).map(|(modes, _)| modes)
}

/// Modes and their shapes: a mode's shape is its displacement coordinates (the first
/// half of the state eigenvector), the same order as the modes.
pub type ModesAndShapes = (Vec<Mode>, Vec<Vec<Complex64>>);

/// [`complex_modes`] with each mode's shape.
pub fn complex_modes_and_shapes(form: &ComplexForm, spin: f64) -> Result<ModesAndShapes> {
    let n = form.n_dofs();
    let velocity = DMatrix::from_fn(n, n, |row, col| {
        Complex64::new(form.damping[(row, col)], -spin * form.polar[(row, col)])
    });
    let (state, scale) = state_matrix(&form.mass, &velocity, &form.stiffness, &form.name)?;
    let (eigenvalues, vectors) = eigen_decompose(state, &form.name, spin)?;
    let modes: Vec<(Mode, Vec<Complex64>)> = eigenvalues
        .iter()
        .enumerate()
        .map(|(idx, &eigenvalue)| {
            let shape: Vec<Complex64> = (0..n).map(|row| vectors[(row, idx)]).collect();
            let (rotor_contact_shape, stator_contact_shape) = normalised_shapes(
                apply_map(&form.rotor_contact_map, &shape),
                apply_map(&form.stator_contact_map, &shape),
            );
            let oscillatory = is_oscillatory(eigenvalue, scale);
            let direction = match (oscillatory, eigenvalue.im > 0.0) {
                (false, _) => WhirlDirection::NonOscillatory,
                (true, true) => WhirlDirection::Forward,
                (true, false) => WhirlDirection::Backward,
            };
            let mode = Mode {
                eigenvalue,
                precession: if oscillatory { eigenvalue.im } else { 0.0 },
                damping_ratio: damping_ratio(eigenvalue),
                direction,
                forward_fraction: match direction {
                    WhirlDirection::Forward => 1.0,
                    WhirlDirection::Backward => 0.0,
                    _ => 0.5,
                },
                ellipticity: match direction {
                    WhirlDirection::Forward => 1.0,
                    WhirlDirection::Backward => -1.0,
                    _ => 0.0,
                },
                rotor_contact_shape,
                stator_contact_shape,
            };
            (mode, shape)
        })
        .collect();
    Ok(sorted(modes))
}

fn sorted(mut modes: Vec<(Mode, Vec<Complex64>)>) -> ModesAndShapes {
    modes.sort_by(|(a, _), (b, _)| {
        a.damped_frequency()
            .total_cmp(&b.damped_frequency())
            .then(a.precession.total_cmp(&b.precession))
            .then(a.eigenvalue.re.total_cmp(&b.eigenvalue.re))
    });
    modes.into_iter().unzip()
}

/// Signed ellipticity `(|F| − |B|)/(|F| + |B|)` of the orbit `x + iy` with complex
/// plane amplitudes `a` (x) and `b` (y) in `Re(· e^{iωt})`, ω > 0 (see
/// [`forward_backward`]).
fn ellipticity(a: Complex64, b: Complex64) -> f64 {
    let (forward, backward) = forward_backward(&[a], &[b]);
    let (forward, backward) = (forward.sqrt(), backward.sqrt());
    if forward + backward > 0.0 {
        (forward - backward) / (forward + backward)
    } else {
        0.0
    }
}

/// Forward and backward content `(|F|², |B|²)` of a real shape: each complex coordinate
/// `u = a + i b` (amplitudes of the two planes) splits as `u(t) = F e^{iωt} + B e^{−iωt}`
/// with `F = (a + i b)/2`, `B = conj(a − i b)/2` in the real mode `Re(· e^{iωt})`.
fn forward_backward(pairs_a: &[Complex64], pairs_b: &[Complex64]) -> (f64, f64) {
    pairs_a
        .iter()
        .zip(pairs_b)
        .fold((0.0, 0.0), |(forward, backward), (a, b)| {
            let i = Complex64::new(0.0, 1.0);
            (
                forward + ((a + i * b) / 2.0).norm_sqr(),
                backward + ((a - i * b) / 2.0).norm_sqr(),
            )
        })
}

/// Modes of the real form at spin `Ω` (rad/s): one per conjugate pair (`Im λ > 0`)
/// plus the non-oscillatory ones, sorted like [`complex_modes`]. The direction comes from
/// the mode shape: over the physical coordinate pairs if the form has them, otherwise
/// over the contact stations.
pub fn real_modes(form: &RealForm, spin: f64) -> Result<Vec<Mode>> {
    real_modes_and_shapes(form, spin).map(|(modes, _)| modes)
}

/// Relative amplitude below which a mode's displacement pairs count as still: its
/// dominant station is then read over every pair (a pure tilt mode).
const STILL_DISPLACEMENT: f64 = 1e-3;

/// [`real_modes`] with each mode's shape.
pub fn real_modes_and_shapes(form: &RealForm, spin: f64) -> Result<ModesAndShapes> {
    let n = form.n_dofs();
    let velocity = DMatrix::from_fn(n, n, |row, col| {
        Complex64::new(
            form.damping[(row, col)] + spin * form.gyroscopic[(row, col)],
            0.0,
        )
    });
    let (state, scale) = state_matrix(&form.mass, &velocity, &form.stiffness, &form.name)?;
    let (eigenvalues, vectors) = eigen_decompose(state, &form.name, spin)?;
    let mut modes = Vec::new();
    for (idx, &eigenvalue) in eigenvalues.iter().enumerate() {
        let oscillatory = is_oscillatory(eigenvalue, scale);
        // One of each conjugate pair; real eigenvalues (exactly Im λ = 0 up to
        // rounding) are kept once, overdamped complex pairs once.
        let conjugate_twin = eigenvalue.norm() > RIGID_BODY_THRESHOLD * scale
            && eigenvalue.im < -OSCILLATION_THRESHOLD * eigenvalue.norm();
        if conjugate_twin {
            continue;
        }
        let shape: Vec<Complex64> = (0..n).map(|row| vectors[(row, idx)]).collect();
        let rotor_x = apply_map(&form.rotor_contact_x, &shape);
        let rotor_y = apply_map(&form.rotor_contact_y, &shape);
        let stator_x = apply_map(&form.stator_contact_x, &shape);
        let stator_y = apply_map(&form.stator_contact_y, &shape);
        let (forward, backward) = if form.pairs.is_empty() {
            let mut a = rotor_x.clone();
            a.extend_from_slice(&stator_x);
            let mut b = rotor_y.clone();
            b.extend_from_slice(&stator_y);
            forward_backward(&a, &b)
        } else {
            let a: Vec<Complex64> = form
                .pairs
                .iter()
                .map(|p: &CoordinatePair| shape[p.x_plane])
                .collect();
            let b: Vec<Complex64> = form
                .pairs
                .iter()
                .map(|p| shape[p.y_plane] * p.y_sign)
                .collect();
            forward_backward(&a, &b)
        };
        let total = forward + backward;
        let forward_fraction = if total > 0.0 { forward / total } else { 0.5 };
        // The orbit at the dominant station: the displacement pair (y_sign = +1) of
        // largest amplitude, or over every pair when the displacements are still.
        let amplitude =
            |p: &CoordinatePair| shape[p.x_plane].norm_sqr() + shape[p.y_plane].norm_sqr();
        let largest = |displacement_only: bool| {
            form.pairs
                .iter()
                .filter(|p| !displacement_only || p.y_sign > 0.0)
                .max_by(|a, b| amplitude(a).total_cmp(&amplitude(b)))
        };
        let dominant = match (largest(true), largest(false)) {
            (Some(d), Some(all)) if amplitude(d) >= STILL_DISPLACEMENT * amplitude(all) => Some(d),
            (_, all) => all,
        };
        let orbit = match dominant {
            _ if !oscillatory => 0.0,
            Some(pair) => ellipticity(shape[pair.x_plane], shape[pair.y_plane] * pair.y_sign),
            None => {
                // No coordinate pairs (a changed basis): the largest contact station.
                let stations: Vec<(Complex64, Complex64)> = rotor_x
                    .iter()
                    .zip(&rotor_y)
                    .chain(stator_x.iter().zip(&stator_y))
                    .map(|(x, y)| (*x, *y))
                    .collect();
                stations
                    .iter()
                    .max_by(|a, b| {
                        (a.0.norm_sqr() + a.1.norm_sqr())
                            .total_cmp(&(b.0.norm_sqr() + b.1.norm_sqr()))
                    })
                    .map(|(x, y)| ellipticity(*x, *y))
                    .unwrap_or(0.0)
            }
        };
        let direction = if !oscillatory {
            WhirlDirection::NonOscillatory
        } else if (forward_fraction - 0.5).abs() < 1e-6 {
            WhirlDirection::Indeterminate
        } else if forward_fraction > 0.5 {
            WhirlDirection::Forward
        } else {
            WhirlDirection::Backward
        };
        // Complex displacement of each station for the e^{+iωt} part (forward content)
        // would need a split per station; report the x-plane amplitude z = X + iY instead.
        let i = Complex64::new(0.0, 1.0);
        let rotor: Vec<Complex64> = rotor_x
            .iter()
            .zip(&rotor_y)
            .map(|(x, y)| x + i * y)
            .collect();
        let stator: Vec<Complex64> = stator_x
            .iter()
            .zip(&stator_y)
            .map(|(x, y)| x + i * y)
            .collect();
        let (rotor_contact_shape, stator_contact_shape) = normalised_shapes(rotor, stator);
        let magnitude = if oscillatory { eigenvalue.im } else { 0.0 };
        let mode = Mode {
            eigenvalue,
            precession: if direction == WhirlDirection::Backward {
                -magnitude
            } else {
                magnitude
            },
            damping_ratio: damping_ratio(eigenvalue),
            direction,
            forward_fraction,
            ellipticity: orbit,
            rotor_contact_shape,
            stator_contact_shape,
        };
        modes.push((mode, shape));
    }
    Ok(sorted(modes))
}

/// A spin of a Campbell diagram whose eigenproblem failed in every attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct MissingSpin {
    /// Index into [`Campbell::spins`].
    pub index: usize,
    /// Spin (rad/s).
    pub spin: f64,
    /// The solver's message.
    pub reason: String,
}

/// Modes over a grid of spins: one Campbell diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct Campbell {
    /// Which model ("rotor", "stator", "pinned system").
    pub name: String,
    /// Spins (rad/s).
    pub spins: Vec<f64>,
    /// `modes[spin_idx]`: every mode at that spin, sorted; empty at a missing spin.
    pub modes: Vec<Vec<Mode>>,
    /// Spins whose eigenvalue iteration failed in every attempt (balanced, shifted):
    /// their `modes` row is empty and the files write NaN there.
    pub missing: Vec<MissingSpin>,
    /// The lines of the diagram, each one mode followed by shape correlation
    /// (`crate::tracking`).
    pub tracks: Tracks,
    /// The model does not rotate (the stator alone): every line is `Stationary`.
    pub stationary: bool,
}

impl Campbell {
    /// The `count` lowest oscillatory modes of `direction` at each spin, by frequency:
    /// `[spin_idx][k]`, shorter where fewer exist.
    pub fn lowest(&self, direction: WhirlDirection, count: usize) -> Vec<Vec<&Mode>> {
        self.modes
            .iter()
            .map(|modes| {
                modes
                    .iter()
                    .filter(|mode| mode.direction == direction)
                    .take(count)
                    .collect()
            })
            .collect()
    }

    /// Marks the model as non-rotating: its lines are labelled `Stationary`.
    pub fn into_stationary(mut self) -> Self {
        self.stationary = true;
        self
    }

    /// The mode of line `line` at spin index `spin`, if it has one there.
    pub fn line_mode(&self, spin: usize, line: usize) -> Option<&Mode> {
        let index = self
            .tracks
            .mode_index
            .get(spin)?
            .get(line)
            .copied()
            .flatten()?;
        self.modes[spin].get(index)
    }

    /// The label of line `line` at spin index `spin`.
    pub fn line_label(&self, spin: usize, line: usize) -> Option<TrackLabel> {
        let mode = self.line_mode(spin, line)?;
        Some(if self.stationary && has_frequency(mode) {
            TrackLabel::Stationary
        } else {
            TrackLabel::of(mode)
        })
    }
}

/// Campbell diagram from any per-spin solver: a spin whose solve fails to converge
/// ([`ModelError::EigenFailed`]) is recorded in [`Campbell::missing`] and the diagram
/// goes on; any other error, or a failure at every spin, is returned.
pub fn campbell_with(
    name: &str,
    spins: &[f64],
    mut solve: impl FnMut(f64) -> Result<ModesAndShapes>,
) -> Result<Campbell> {
    let mut modes = Vec::with_capacity(spins.len());
    let mut shapes = Vec::with_capacity(spins.len());
    let mut missing = Vec::new();
    let mut last_failure = None;
    for (index, &spin) in spins.iter().enumerate() {
        match solve(spin) {
            Ok((row, row_shapes)) => {
                modes.push(row);
                shapes.push(row_shapes);
            }
            Err(error @ ModelError::EigenFailed { .. }) => {
                missing.push(MissingSpin {
                    index,
                    spin,
                    reason: error.to_string(),
                });
                modes.push(Vec::new());
                shapes.push(Vec::new());
                last_failure = Some(error);
            }
            Err(other) => return Err(other),
        }
    }
    if !spins.is_empty() && missing.len() == spins.len() {
        return Err(last_failure.expect("a failure at every spin"));
    }
    let tracks = track(&modes, &shapes);
    Ok(Campbell {
        name: name.to_string(),
        spins: spins.to_vec(),
        modes,
        missing,
        tracks,
        stationary: false,
    })
}

/// Campbell diagram of a complex form.
pub fn campbell(form: &ComplexForm, spins: &[f64]) -> Result<Campbell> {
    campbell_with(&form.name, spins, |spin| {
        complex_modes_and_shapes(form, spin)
    })
}

/// Campbell diagram of a real form (for anisotropic models).
pub fn campbell_real(form: &RealForm, spins: &[f64]) -> Result<Campbell> {
    campbell_with(&form.name, spins, |spin| real_modes_and_shapes(form, spin))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A badly scaled non-normal complex matrix (rows spread over 1e-6 … 1e6).
    fn matrix() -> DMatrix<Complex64> {
        DMatrix::from_fn(6, 6, |row, col| {
            let value = ((row * 7 + col * 3) % 5) as f64 - 1.5 + if row == col { 4.0 } else { 0.0 };
            let scale = 10f64.powi(row as i32 * 2 - 5) / 10f64.powi(col as i32 * 2 - 5);
            Complex64::new(value * scale, 0.3 * (row as f64 - col as f64))
        })
    }

    #[test]
    fn every_attempt_gives_the_same_eigenpairs() {
        let a = matrix();
        let norm = a.iter().fold(0.0_f64, |acc, v| acc.max(v.norm()));
        let mut reference: Option<Vec<Complex64>> = None;
        for attempt in &ATTEMPTS {
            let (values, vectors) = eigen_attempt(a.clone(), "test", 0.0, attempt).unwrap();
            for (k, value) in values.iter().enumerate() {
                let x = vectors.column(k).into_owned();
                let residual = (&a * &x - x.map(|v| v * value)).norm() / x.norm();
                // A backward-stable Schur step: ‖Ax − λx‖ ≲ n·eps·‖A‖; 1e-10 ‖A‖ has
                // margin for the non-normality of this matrix and catches a wrong
                // unscaling of the balanced eigenvectors (off by factors of 4 or more).
                assert!(
                    residual < 1e-10 * norm,
                    "{}: eigenpair {k} residual {residual:e}",
                    attempt.label
                );
            }
            let mut sorted = values.clone();
            sorted.sort_by(|p, q| p.re.total_cmp(&q.re).then(p.im.total_cmp(&q.im)));
            match &reference {
                None => reference = Some(sorted),
                Some(reference) => {
                    for (p, q) in sorted.iter().zip(reference) {
                        assert!(
                            (p - q).norm() < 1e-9 * norm,
                            "{}: {p} vs {q}",
                            attempt.label
                        );
                    }
                }
            }
        }
        // The balancing changed the matrix (else this test checks nothing).
        let mut balanced = a.clone();
        assert!(balance(&mut balanced).iter().any(|&d| d != 1.0));
    }
}
