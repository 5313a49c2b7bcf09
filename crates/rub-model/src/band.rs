//! Banded matrices for beam models: a bandwidth-reducing ordering (reverse Cuthill–McKee)
//! and the banded LU with partial pivoting that goes with it, the banded counterpart of
//! the dense [`crate::lu`] (same pivot rule: first row of largest `|x|` in the column).
//!
//! A beam element couples only neighbouring nodes, so `M`, `C`, `K`, `G` of a beam model,
//! and the contact and coupling terms between a rotor node and the stator node beside it,
//! fill a band of half-width ≈ 8–16 once the coordinates are ordered along the axis of the
//! machine instead of body by body. [`band_ordering`] finds such an order from the
//! pattern alone; [`BandMatrix`] stores an `n × n` matrix with `lower` sub- and `upper`
//! super-diagonals (plus `lower` more for the fill of row interchanges, as LAPACK's
//! `dgbtrf`), factors it in place in `O(n·lower·(lower + upper))` and solves in
//! `O(n·(2·lower + upper))`: for the 80-coordinate flexible rotor/casing about 20 times
//! fewer operations than the dense LU.
//!
//! Storage is column-major with a fixed offset: entry `(i, j)` at `j·h + (i − j + lower +
//! upper)`, `h = 2·lower + upper + 1`, for `j − lower − upper ≤ i ≤ j + lower`. Nothing
//! allocates after [`BandMatrix::new`]. Each column also keeps the rows it has ever been
//! written at (its envelope inside the band, never shrunk by [`BandMatrix::clear`]), so
//! [`BandMatrix::multiply`] runs over the entries that can be non-zero and not the whole
//! band: a mass matrix that is block diagonal by body and plane, put in the wider order of
//! an iteration matrix, fills a fraction of that band. Tested against the dense LU on random banded
//! matrices (`tests/rub_model/band.rs`). No IO.
//!
//! The entries are real by default; `BandMatrix<Complex64>` is the complex band of the same
//! shape, formed from real bands by [`BandMatrix::set_complex_combination`] and factored and
//! solved by the same code (the pivot rule of [`crate::lu::LuScalar`]: `|re| + |im|`), for
//! the complex-shifted systems `M − c D − c² K` (complex `c`) of an implicit Runge–Kutta
//! method.

use num_complex::Complex64;

use crate::lu::{LuScalar, ZeroPivot};

/// An `n × n` band matrix and, after [`BandMatrix::factor`], its LU factors.
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix<T = f64> {
    n: usize,
    lower: usize,
    upper: usize,
    /// `h = 2·lower + upper + 1` entries per column.
    height: usize,
    data: Vec<T>,
    pivots: Vec<usize>,
    /// Per column, `[first, last]` of the rows written so far (`first > last`: none). Every
    /// entry outside it is zero.
    envelope: Vec<[usize; 2]>,
}

impl BandMatrix {
    /// The zero real `n × n` matrix with `lower` sub-diagonals and `upper` super-diagonals.
    pub fn new(n: usize, lower: usize, upper: usize) -> Self {
        Self::zeros(n, lower, upper)
    }
}

impl BandMatrix<Complex64> {
    /// `self = a·x + b·y + c·z` entry by entry, with complex coefficients on real matrices
    /// of this shape.
    pub fn set_complex_combination(
        &mut self,
        (a, x): (Complex64, &BandMatrix),
        (b, y): (Complex64, &BandMatrix),
        (c, z): (Complex64, &BandMatrix),
    ) {
        self.combine((a, x), (b, y), (c, z));
    }
}

impl<T> BandMatrix<T> {
    /// `self = a·x + b·y + c·z` entry by entry, the coefficients real or complex, the
    /// matrices real bands of this shape.
    fn combine<S>(
        &mut self,
        (a, x): (S, &BandMatrix),
        (b, y): (S, &BandMatrix),
        (c, z): (S, &BandMatrix),
    ) where
        S: Copy + std::ops::Mul<f64, Output = T>,
        T: std::ops::Add<Output = T>,
    {
        assert!(
            [x, y, z]
                .iter()
                .all(|m| (m.n, m.lower, m.upper) == (self.n, self.lower, self.upper)),
            "band shapes differ"
        );
        for (((out, x), y), z) in self.data.iter_mut().zip(&x.data).zip(&y.data).zip(&z.data) {
            *out = a * *x + b * *y + c * *z;
        }
        self.envelope_of_combination(x, y, z);
    }

    /// Widens column `col`'s envelope to hold `row`.
    #[inline(always)]
    fn touch(&mut self, row: usize, col: usize) {
        let [first, last] = &mut self.envelope[col];
        if row < *first {
            *first = row;
        }
        if row > *last {
            *last = row;
        }
    }

    /// Every column's envelope the whole band (after a factorisation, whose fill can reach
    /// any entry of it).
    fn envelope_full(&mut self) {
        let n = self.n;
        for (col, envelope) in self.envelope.iter_mut().enumerate() {
            *envelope = [
                col.saturating_sub(self.upper + self.lower),
                (col + self.lower).min(n.saturating_sub(1)),
            ];
        }
    }

    /// The envelope of `a·x + b·y + c·z`: the union of the three.
    fn envelope_of_combination<U>(
        &mut self,
        x: &BandMatrix<U>,
        y: &BandMatrix<U>,
        z: &BandMatrix<U>,
    ) {
        for (col, envelope) in self.envelope.iter_mut().enumerate() {
            let parts = [x.envelope[col], y.envelope[col], z.envelope[col]];
            *envelope = [
                parts.iter().map(|part| part[0]).min().unwrap_or(usize::MAX),
                parts.iter().map(|part| part[1]).max().unwrap_or(0),
            ];
        }
    }
}

impl<T: LuScalar> BandMatrix<T> {
    /// The zero `n × n` matrix with `lower` sub-diagonals and `upper` super-diagonals.
    pub fn zeros(n: usize, lower: usize, upper: usize) -> Self {
        let height = 2 * lower + upper + 1;
        Self {
            n,
            lower,
            upper,
            height,
            data: vec![T::ZERO; n * height],
            pivots: vec![0; n],
            envelope: vec![[usize::MAX, 0]; n],
        }
    }

    /// Order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Sub-diagonals of the matrix (before factoring).
    pub fn lower(&self) -> usize {
        self.lower
    }

    /// Super-diagonals of the matrix (before factoring).
    pub fn upper(&self) -> usize {
        self.upper
    }

    /// Whether `(row, col)` lies inside the band.
    #[inline]
    pub fn in_band(&self, row: usize, col: usize) -> bool {
        row <= col + self.lower && col <= row + self.upper
    }

    #[inline(always)]
    fn index(&self, row: usize, col: usize) -> usize {
        col * self.height + (row + self.lower + self.upper - col)
    }

    /// Factorises in place, `P A = L U` (row interchanges applied step by step, as LINPACK's
    /// `dgbfa`): unit `L` below the diagonal, `U` with up to `lower + upper` super-diagonals.
    pub fn factor(&mut self) -> Result<(), ZeroPivot> {
        self.envelope_full();
        let n = self.n;
        let lower = self.lower;
        let reach = self.lower + self.upper;
        // Fill rows of the extra super-diagonals start at zero.
        for col in 0..n {
            for row in col.saturating_sub(reach)..col.saturating_sub(self.upper) {
                let idx = self.index(row, col);
                self.data[idx] = T::ZERO;
            }
        }
        for k in 0..n {
            let last_row = (k + lower).min(n - 1);
            let base = self.index(k, k);
            let mut best_row = k;
            let mut best = self.data[base].magnitude();
            for row in k + 1..=last_row {
                let candidate = self.data[base + (row - k)].magnitude();
                if candidate > best {
                    best = candidate;
                    best_row = row;
                }
            }
            self.pivots[k] = best_row;
            if best == 0.0 || !best.is_finite() {
                return Err(ZeroPivot { column: k });
            }
            let last_col = (k + reach).min(n - 1);
            if best_row != k {
                for col in k..=last_col {
                    let (a, b) = (self.index(k, col), self.index(best_row, col));
                    self.data.swap(a, b);
                }
            }
            let pivot = self.data[base].pivot();
            for row in k + 1..=last_row {
                let entry = base + (row - k);
                self.data[entry] = self.data[entry].over(pivot);
            }
            let count = last_row - k;
            if count == 0 {
                continue;
            }
            for col in k + 1..=last_col {
                let top = self.index(k, col);
                let upper_value = self.data[top];
                if upper_value == T::ZERO {
                    continue;
                }
                // Rows k+1..=last_row of column `col` follow `top` contiguously, as do the
                // multipliers below `base`.
                let (head, tail) = self.data.split_at_mut(top + 1);
                let multipliers = &head[base + 1..base + 1 + count];
                for (entry, multiplier) in tail[..count].iter_mut().zip(multipliers) {
                    *entry -= *multiplier * upper_value;
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place in `b` with the factors of [`BandMatrix::factor`].
    pub fn solve(&self, b: &mut [T]) {
        let n = self.n;
        let lower = self.lower;
        let reach = self.lower + self.upper;
        let b = &mut b[..n];
        for k in 0..n {
            b.swap(k, self.pivots[k]);
            let value = b[k];
            if value != T::ZERO {
                let last_row = (k + lower).min(n - 1);
                let base = self.index(k, k);
                let multipliers = &self.data[base + 1..base + 1 + (last_row - k)];
                for (entry, multiplier) in b[k + 1..=last_row].iter_mut().zip(multipliers) {
                    *entry -= *multiplier * value;
                }
            }
        }
        // Back substitution by columns: x_k = b_k / u_kk, then b_i −= u_ik x_k above.
        for k in (0..n).rev() {
            let base = self.index(k, k);
            let value = b[k] / self.data[base];
            b[k] = value;
            if value != T::ZERO {
                let first = k.saturating_sub(reach);
                let column = &self.data[base - (k - first)..base];
                for (entry, u) in b[first..k].iter_mut().zip(column) {
                    *entry -= *u * value;
                }
            }
        }
    }
}

impl BandMatrix {
    /// Entry `(row, col)` (0 outside the band). Before factoring.
    pub fn get(&self, row: usize, col: usize) -> f64 {
        if self.in_band(row, col) {
            self.data[self.index(row, col)]
        } else {
            0.0
        }
    }

    /// Adds `value` at `(row, col)`, which must be inside the band (panics otherwise: a
    /// pattern the caller promised and broke).
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, value: f64) {
        assert!(
            self.in_band(row, col),
            "({row}, {col}) outside the band ({}, {})",
            self.lower,
            self.upper
        );
        let idx = self.index(row, col);
        self.data[idx] += value;
        self.touch(row, col);
    }

    /// Sets every entry to 0 (the envelopes stay: the next assembly writes the same
    /// pattern).
    pub fn clear(&mut self) {
        self.data.fill(0.0);
    }

    /// `self = a·x + b·y + c·z` entry by entry, for matrices of this shape.
    pub fn set_combination(
        &mut self,
        (a, x): (f64, &BandMatrix),
        (b, y): (f64, &BandMatrix),
        (c, z): (f64, &BandMatrix),
    ) {
        self.combine((a, x), (b, y), (c, z));
    }

    /// Adds `value` to every diagonal entry.
    pub fn add_diagonal(&mut self, value: f64) {
        for i in 0..self.n {
            let idx = self.index(i, i);
            self.data[idx] += value;
            self.touch(i, i);
        }
    }

    /// `out = self · x` (before factoring), each column over its envelope: the entries
    /// left out are exact zeros, so the sums are those of the whole band.
    pub fn multiply(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n;
        out[..n].fill(0.0);
        for (col, &[first, last]) in self.envelope.iter().enumerate() {
            let value = x[col];
            if value == 0.0 || first > last {
                continue;
            }
            let base = self.index(first, col);
            let column = &self.data[base..base + (last - first + 1)];
            for (out, entry) in out[first..=last].iter_mut().zip(column) {
                *out += entry * value;
            }
        }
    }
}

/// A bandwidth-reducing order of the `n` unknowns whose coupling pattern is `neighbours`
/// (`neighbours[i]` lists the `j` with a non-zero at `(i, j)` or `(j, i)`; it must be
/// symmetric): reverse Cuthill–McKee, each connected component started from a
/// pseudo-peripheral node of least degree, neighbours taken in increasing degree (ties by
/// index, so the order is deterministic). Returns `order` with `order[new] = old`.
pub fn band_ordering(neighbours: &[Vec<usize>]) -> Vec<usize> {
    let n = neighbours.len();
    let degree = |i: usize| neighbours[i].len();
    let mut placed = vec![false; n];
    let mut order = Vec::with_capacity(n);
    // Breadth-first levels from `start` over the unplaced nodes: (last level, depth).
    let levels = |start: usize, placed: &[bool]| -> (Vec<usize>, usize) {
        let mut seen = placed.to_vec();
        seen[start] = true;
        let mut level = vec![start];
        let mut depth = 0;
        loop {
            let mut next = Vec::new();
            for &node in &level {
                for &other in &neighbours[node] {
                    if !seen[other] {
                        seen[other] = true;
                        next.push(other);
                    }
                }
            }
            if next.is_empty() {
                return (level, depth);
            }
            level = next;
            depth += 1;
        }
    };
    while order.len() < n {
        let mut start = (0..n)
            .filter(|&i| !placed[i])
            .min_by_key(|&i| (degree(i), i))
            .expect("an unplaced node");
        // Pseudo-peripheral start (George–Liu): move to the least-degree node of the
        // last level while the depth grows.
        let (mut last, mut depth) = levels(start, &placed);
        loop {
            let candidate = *last
                .iter()
                .min_by_key(|&&i| (degree(i), i))
                .expect("a non-empty level");
            let (candidate_last, candidate_depth) = levels(candidate, &placed);
            if candidate_depth > depth {
                start = candidate;
                last = candidate_last;
                depth = candidate_depth;
            } else {
                break;
            }
        }
        let first = order.len();
        order.push(start);
        placed[start] = true;
        let mut head = first;
        while head < order.len() {
            let node = order[head];
            head += 1;
            let mut next: Vec<usize> = neighbours[node]
                .iter()
                .copied()
                .filter(|&other| !placed[other])
                .collect();
            next.sort_by_key(|&i| (degree(i), i));
            next.dedup();
            for other in next {
                if !placed[other] {
                    placed[other] = true;
                    order.push(other);
                }
            }
        }
    }
    order.reverse();
    order
}

/// The half-bandwidth `max |new(i) − new(j)|` over the pattern in the order `order`
/// (`order[new] = old`).
pub fn bandwidth(neighbours: &[Vec<usize>], order: &[usize]) -> usize {
    let mut position = vec![0; order.len()];
    for (new, &old) in order.iter().enumerate() {
        position[old] = new;
    }
    let mut width = 0;
    for (i, list) in neighbours.iter().enumerate() {
        for &j in list {
            width = width.max(position[i].abs_diff(position[j]));
        }
    }
    width
}
