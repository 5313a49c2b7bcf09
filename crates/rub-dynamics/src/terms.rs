//! The linear terms of the equations of motion, stored on their sparsity pattern.
//!
//! `M⁻¹K`, `M⁻¹C`, `M⁻¹G` share one row-compressed pattern (the union of their
//! non-zeros), and `M⁻¹(C + ΩG)` is kept for the last spin it was asked for, so a constant
//! spin pays for the combination once. The contact maps `Bx`, `By` and the inputs
//! `M⁻¹Bxᵀ`, `M⁻¹Byᵀ` keep only their non-zero entries too. For a point-mass model these
//! are a handful of entries; for a beam model after `M⁻¹` they are dense and the
//! pattern is the whole matrix.
//!
//! Only exact zeros are dropped and every sum runs in the column order of the dense
//! product, so the results are those of the dense products (a skipped term adds `±0`).

use nalgebra::DMatrix;

/// `M⁻¹K` and `M⁻¹(C + ΩG)` on a joint row-compressed pattern.
#[derive(Debug, Clone)]
pub(crate) struct LinearTerms {
    /// Row `r` owns entries `row_start[r] .. row_start[r + 1]`.
    row_start: Vec<usize>,
    /// The non-zeros in row order, columns ascending: one slice per row in the product.
    entries: Vec<Entry>,
    velocity_spin: f64,
}

/// One non-zero of the joint pattern.
#[derive(Debug, Clone, Copy)]
struct Entry {
    col: usize,
    /// `M⁻¹K`.
    stiffness: f64,
    /// `M⁻¹C`.
    damping: f64,
    /// `M⁻¹G`.
    gyroscopic: f64,
    /// `M⁻¹(C + ΩG)` at `velocity_spin`.
    velocity: f64,
}

impl LinearTerms {
    /// The terms of the `n × n` matrices `M⁻¹K`, `M⁻¹C` and `M⁻¹G`.
    pub(crate) fn new(
        stiffness: &DMatrix<f64>,
        damping: &DMatrix<f64>,
        gyroscopic: &DMatrix<f64>,
    ) -> Self {
        let n = stiffness.nrows();
        let mut terms = Self {
            row_start: Vec::with_capacity(n + 1),
            entries: Vec::new(),
            velocity_spin: 0.0,
        };
        terms.row_start.push(0);
        for row in 0..n {
            for col in 0..n {
                let entry = Entry {
                    col,
                    stiffness: stiffness[(row, col)],
                    damping: damping[(row, col)],
                    gyroscopic: gyroscopic[(row, col)],
                    velocity: damping[(row, col)],
                };
                if entry.stiffness != 0.0 || entry.damping != 0.0 || entry.gyroscopic != 0.0 {
                    terms.entries.push(entry);
                }
            }
            terms.row_start.push(terms.entries.len());
        }
        terms
    }

    /// Makes the entries' `velocity` hold `M⁻¹(C + spin·G)`.
    fn set_spin(&mut self, spin: f64) {
        if spin.to_bits() != self.velocity_spin.to_bits() {
            for entry in &mut self.entries {
                entry.velocity = entry.damping + spin * entry.gyroscopic;
            }
            self.velocity_spin = spin;
        }
    }

    /// `out[r] −= (M⁻¹K q + M⁻¹(C + ΩG) q̇)[r]` for every row `r`.
    pub(crate) fn subtract_from(
        &mut self,
        spin: f64,
        q: &[f64],
        velocity: &[f64],
        out: &mut [f64],
    ) {
        self.set_spin(spin);
        // One slice per row (one bounds check per row), the entries in column order.
        let mut start = 0;
        for (value, &end) in out.iter_mut().zip(&self.row_start[1..]) {
            let mut acceleration = *value;
            for entry in &self.entries[start..end] {
                acceleration -=
                    entry.stiffness * q[entry.col] + entry.velocity * velocity[entry.col];
            }
            *value = acceleration;
            start = end;
        }
    }

    /// `out = M⁻¹G v` (used by the free spin's Jacobian column `∂q̈/∂Ω`).
    pub(crate) fn gyroscopic_product(&self, velocity: &[f64], out: &mut [f64]) {
        let mut start = 0;
        for (value, &end) in out.iter_mut().zip(&self.row_start[1..]) {
            *value = self.entries[start..end]
                .iter()
                .map(|entry| entry.gyroscopic * velocity[entry.col])
                .sum();
            start = end;
        }
    }

    /// Calls `entry(row, col, −M⁻¹K[row, col], −M⁻¹(C + ΩG)[row, col])` on the pattern.
    pub(crate) fn for_each_negated(
        &mut self,
        spin: f64,
        mut entry: impl FnMut(usize, usize, f64, f64),
    ) {
        self.set_spin(spin);
        for row in 0..self.row_start.len() - 1 {
            for term in &self.entries[self.row_start[row]..self.row_start[row + 1]] {
                entry(row, term.col, -term.stiffness, -term.velocity);
            }
        }
    }
}

/// One contact's maps: the rows `Bx`, `By` (`d = Bx q + i By q`) and the inputs
/// `M⁻¹Bxᵀ`, `M⁻¹Byᵀ`, each on its non-zeros.
#[derive(Debug, Clone)]
pub(crate) struct ContactMap {
    /// `(col, Bx[col], By[col])` where either is non-zero.
    rows: Vec<(usize, f64, f64)>,
    /// `(row, (M⁻¹Bxᵀ)[row], (M⁻¹Byᵀ)[row])` where either is non-zero.
    inputs: Vec<(usize, f64, f64)>,
}

impl ContactMap {
    /// Contact `contact` of the `n_c × n` maps `relative_x`, `relative_y` and the
    /// `n × n_c` inputs `input_x`, `input_y`.
    pub(crate) fn new(
        contact: usize,
        relative_x: &DMatrix<f64>,
        relative_y: &DMatrix<f64>,
        input_x: &DMatrix<f64>,
        input_y: &DMatrix<f64>,
    ) -> Self {
        let pick = |count: usize, at: &dyn Fn(usize) -> (f64, f64)| {
            (0..count)
                .map(|idx| (idx, at(idx)))
                .filter(|(_, (x, y))| *x != 0.0 || *y != 0.0)
                .map(|(idx, (x, y))| (idx, x, y))
                .collect()
        };
        Self {
            rows: pick(relative_x.ncols(), &|col| {
                (relative_x[(contact, col)], relative_y[(contact, col)])
            }),
            inputs: pick(input_x.nrows(), &|row| {
                (input_x[(row, contact)], input_y[(row, contact)])
            }),
        }
    }

    /// `[Bx v, By v]` of a coordinate vector `v` (displacements or velocities).
    pub(crate) fn relative(&self, vector: &[f64]) -> [f64; 2] {
        let (mut x, mut y) = (0.0, 0.0);
        for &(col, bx, by) in &self.rows {
            x += bx * vector[col];
            y += by * vector[col];
        }
        [x, y]
    }

    /// The non-zeros of `Bx`, `By`.
    pub(crate) fn rows(&self) -> &[(usize, f64, f64)] {
        &self.rows
    }

    /// The non-zeros of `M⁻¹Bxᵀ`, `M⁻¹Byᵀ`.
    pub(crate) fn inputs(&self) -> &[(usize, f64, f64)] {
        &self.inputs
    }
}
