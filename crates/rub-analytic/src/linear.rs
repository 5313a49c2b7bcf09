//! Small dense LU factorisation with partial pivoting, in place on preallocated
//! row-major buffers, real and complex. Used per frequency point, so nothing here
//! allocates. Knows nothing of rotors or contacts.

use num_complex::Complex64;

/// The field an LU works in: `f64` or `Complex64`, with the pivot magnitude used to pick
/// rows (`|x|` for reals, `|re| + |im|` for complex, as LAPACK's `izamax` does).
pub(crate) trait Field:
    Copy
    + PartialEq
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::SubAssign
{
    /// Zero.
    const ZERO: Self;
    /// Pivot magnitude.
    fn magnitude(self) -> f64;
    /// `1/x`.
    fn reciprocal(self) -> Self;
}

impl Field for f64 {
    const ZERO: Self = 0.0;
    fn magnitude(self) -> f64 {
        self.abs()
    }
    fn reciprocal(self) -> Self {
        1.0 / self
    }
}

impl Field for Complex64 {
    const ZERO: Self = Complex64::new(0.0, 0.0);
    fn magnitude(self) -> f64 {
        self.l1_norm()
    }
    fn reciprocal(self) -> Self {
        self.inv()
    }
}

/// Factorises the row-major `n × n` matrix `a` in place (`P a = L U`, unit `L`).
/// Returns the index of the first exactly zero (or non-finite) pivot, if any.
pub(crate) fn lu_factor<T: Field>(a: &mut [T], n: usize, pivots: &mut [usize]) -> Option<usize> {
    for col in 0..n {
        let mut best_row = col;
        let mut best = a[col * n + col].magnitude();
        for row in (col + 1)..n {
            let candidate = a[row * n + col].magnitude();
            if candidate > best {
                best = candidate;
                best_row = row;
            }
        }
        pivots[col] = best_row;
        if best == 0.0 || !best.is_finite() {
            return Some(col);
        }
        if best_row != col {
            for k in 0..n {
                a.swap(col * n + k, best_row * n + k);
            }
        }
        let pivot_inverse = a[col * n + col].reciprocal();
        for row in (col + 1)..n {
            let factor = a[row * n + col] * pivot_inverse;
            a[row * n + col] = factor;
            if factor != T::ZERO {
                for k in (col + 1)..n {
                    let upper = a[col * n + k];
                    a[row * n + k] -= factor * upper;
                }
            }
        }
    }
    None
}

/// Solves `a x = b` in place in `b` (one right-hand side) with the factors of [`lu_factor`].
pub(crate) fn lu_solve<T: Field>(a: &[T], n: usize, pivots: &[usize], b: &mut [T]) {
    for col in 0..n {
        b.swap(col, pivots[col]);
    }
    for row in 0..n {
        let mut sum = b[row];
        for k in 0..row {
            sum -= a[row * n + k] * b[k];
        }
        b[row] = sum;
    }
    for row in (0..n).rev() {
        let mut sum = b[row];
        for k in (row + 1)..n {
            sum -= a[row * n + k] * b[k];
        }
        b[row] = sum / a[row * n + row];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complex_lu_solves_a_pivoting_system() {
        // a = [[0, 1+i], [2, 3]]: needs a row swap; x = [1, i] gives b = [i−1, 2+3i].
        let mut a = vec![
            Complex64::new(0.0, 0.0),
            Complex64::new(1.0, 1.0),
            Complex64::new(2.0, 0.0),
            Complex64::new(3.0, 0.0),
        ];
        let mut pivots = [0usize; 2];
        assert_eq!(lu_factor(&mut a, 2, &mut pivots), None);
        let mut b = vec![Complex64::new(-1.0, 1.0), Complex64::new(2.0, 3.0)];
        lu_solve(&a, 2, &pivots, &mut b);
        // Exact arithmetic in binary: tolerance a few ulps.
        assert!((b[0] - Complex64::new(1.0, 0.0)).norm() < 1e-15);
        assert!((b[1] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn real_lu_reports_the_zero_pivot() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut pivots = [0usize; 2];
        assert_eq!(lu_factor(&mut a, 2, &mut pivots), Some(1));
    }
}
