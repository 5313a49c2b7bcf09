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
//!
//! The right-hand side's products have lean forms beside the general rows: a pattern that
//! is the diagonal alone (point masses on diagonal springs and dampers) is applied as one
//! multiply-add per coordinate, and a contact map's `x` and `y` rows are kept apart, so
//! `Bx q` touches only the columns where `Bx` is non-zero and an input row that feeds one
//! force axis multiplies only that axis.

use nalgebra::DMatrix;

/// `M⁻¹K` and `M⁻¹(C + ΩG)` on a joint row-compressed pattern.
#[derive(Debug, Clone)]
pub(crate) struct LinearTerms {
    /// Row `r` owns entries `row_start[r] .. row_start[r + 1]`.
    row_start: Vec<usize>,
    /// The non-zeros in row order, columns ascending: one slice per row in the product.
    entries: Vec<Entry>,
    velocity_spin: f64,
    /// `M⁻¹K[r, r]` and `M⁻¹(C + ΩG)[r, r]` (at `velocity_spin`) per row when the pattern
    /// is the diagonal alone (empty otherwise).
    diagonal_stiffness: Vec<f64>,
    diagonal_velocity: Vec<f64>,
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
            diagonal_stiffness: Vec::new(),
            diagonal_velocity: Vec::new(),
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
        let diagonal_only = (0..n).all(|row| {
            let slice = &terms.entries[terms.row_start[row]..terms.row_start[row + 1]];
            slice.len() == 1 && slice[0].col == row
        });
        if diagonal_only {
            terms.diagonal_stiffness = terms.entries.iter().map(|e| e.stiffness).collect();
            terms.diagonal_velocity = terms.entries.iter().map(|e| e.velocity).collect();
        }
        terms
    }

    /// Makes the entries' `velocity` hold `M⁻¹(C + spin·G)`.
    fn set_spin(&mut self, spin: f64) {
        if spin.to_bits() != self.velocity_spin.to_bits() {
            for entry in &mut self.entries {
                entry.velocity = entry.damping + spin * entry.gyroscopic;
            }
            for (diagonal, entry) in self.diagonal_velocity.iter_mut().zip(&self.entries) {
                *diagonal = entry.velocity;
            }
            self.velocity_spin = spin;
        }
    }

    /// `out[r] = base[r] − (M⁻¹K q + M⁻¹(C + ΩG) q̇)[r]` for every row `r`.
    #[inline]
    pub(crate) fn subtract_into(
        &mut self,
        spin: f64,
        base: &[f64],
        q: &[f64],
        velocity: &[f64],
        out: &mut [f64],
    ) {
        self.set_spin(spin);
        if !self.diagonal_stiffness.is_empty() {
            let terms = self.diagonal_stiffness.iter().zip(&self.diagonal_velocity);
            let rows = out.iter_mut().zip(base).zip(q.iter().zip(velocity));
            for (((value, &base), (&q, &velocity)), (&stiffness, &damping)) in rows.zip(terms) {
                *value = base - (stiffness * q + damping * velocity);
            }
            return;
        }
        // One slice per row (one bounds check per row), the entries in column order.
        let mut start = 0;
        for ((value, &base), &end) in out.iter_mut().zip(base).zip(&self.row_start[1..]) {
            let mut acceleration = base;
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
    /// `(col, Bx[col])` where `Bx[col] ≠ 0`.
    rows_x: Vec<(usize, f64)>,
    /// `(col, By[col])` where `By[col] ≠ 0`.
    rows_y: Vec<(usize, f64)>,
    /// The inputs split by the force axes they carry: `x` only, `y` only, both.
    inputs_x: Vec<(usize, f64)>,
    inputs_y: Vec<(usize, f64)>,
    inputs_xy: Vec<(usize, f64, f64)>,
    /// The same maps as fixed pairs, when every axis of `B` and of the inputs has at most
    /// two non-zeros and no input row carries both axes (a contact between two point
    /// masses, or between two beam nodes): `[Bx, By]` and `[M⁻¹Bxᵀ, M⁻¹Byᵀ]`.
    pairs: Option<[[Pair; 2]; 2]>,
}

/// At most two `(index, coefficient)` terms, unrolled; a missing one repeats the first
/// index with coefficient 0 (it adds `±0`).
#[derive(Debug, Clone, Copy)]
struct Pair {
    index: [usize; 2],
    value: [f64; 2],
}

impl Pair {
    fn of(entries: &[(usize, f64)]) -> Option<Self> {
        match *entries {
            [] => Some(Self {
                index: [0, 0],
                value: [0.0, 0.0],
            }),
            [(a, x)] => Some(Self {
                index: [a, a],
                value: [x, 0.0],
            }),
            [(a, x), (b, y)] => Some(Self {
                index: [a, b],
                value: [x, y],
            }),
            _ => None,
        }
    }

    /// `Σ value · vector[index]`, in index order.
    #[inline(always)]
    fn dot(&self, vector: &[f64]) -> f64 {
        self.value[0] * vector[self.index[0]] + self.value[1] * vector[self.index[1]]
    }

    /// `out[index] += value · scale`.
    #[inline(always)]
    fn add_scaled(&self, scale: f64, out: &mut [f64]) {
        out[self.index[0]] += self.value[0] * scale;
        out[self.index[1]] += self.value[1] * scale;
    }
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
        let rows: Vec<(usize, f64, f64)> = pick(relative_x.ncols(), &|col| {
            (relative_x[(contact, col)], relative_y[(contact, col)])
        });
        let inputs: Vec<(usize, f64, f64)> = pick(input_x.nrows(), &|row| {
            (input_x[(row, contact)], input_y[(row, contact)])
        });
        let axis = |entries: &[(usize, f64, f64)], keep: &dyn Fn(f64, f64) -> Option<f64>| {
            entries
                .iter()
                .filter_map(|&(idx, x, y)| keep(x, y).map(|value| (idx, value)))
                .collect::<Vec<_>>()
        };
        let nonzero = |value: f64| (value != 0.0).then_some(value);
        let mut map = Self {
            rows_x: axis(&rows, &|x, _| nonzero(x)),
            rows_y: axis(&rows, &|_, y| nonzero(y)),
            inputs_x: axis(&inputs, &|x, y| (y == 0.0).then_some(x)),
            inputs_y: axis(&inputs, &|x, y| (x == 0.0).then_some(y)),
            inputs_xy: inputs
                .iter()
                .copied()
                .filter(|&(_, x, y)| x != 0.0 && y != 0.0)
                .collect(),
            rows,
            inputs,
            pairs: None,
        };
        if map.inputs_xy.is_empty() {
            map.pairs = (|| {
                Some([
                    [Pair::of(&map.rows_x)?, Pair::of(&map.rows_y)?],
                    [Pair::of(&map.inputs_x)?, Pair::of(&map.inputs_y)?],
                ])
            })();
        }
        map
    }

    /// `[Bx v, By v]` of a coordinate vector `v` (displacements or velocities), each
    /// over its own non-zeros (the terms left out are `0 · v`).
    #[inline(always)]
    pub(crate) fn relative(&self, vector: &[f64]) -> [f64; 2] {
        if let Some([[x, y], _]) = &self.pairs {
            return [x.dot(vector), y.dot(vector)];
        }
        let dot = |entries: &[(usize, f64)]| {
            entries.iter().fold(0.0, |sum, &(col, coefficient)| {
                sum + coefficient * vector[col]
            })
        };
        [dot(&self.rows_x), dot(&self.rows_y)]
    }

    /// `out += M⁻¹Bxᵀ F_x + M⁻¹Byᵀ F_y`, each input row multiplying only the axes it
    /// carries.
    #[inline(always)]
    pub(crate) fn add_input(&self, force: [f64; 2], out: &mut [f64]) {
        if let Some([_, [x, y]]) = &self.pairs {
            x.add_scaled(force[0], out);
            y.add_scaled(force[1], out);
            return;
        }
        for &(row, input) in &self.inputs_x {
            out[row] += input * force[0];
        }
        for &(row, input) in &self.inputs_y {
            out[row] += input * force[1];
        }
        for &(row, input_x, input_y) in &self.inputs_xy {
            out[row] += input_x * force[0] + input_y * force[1];
        }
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
