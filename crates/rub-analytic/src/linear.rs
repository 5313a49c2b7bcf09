//! Small dense LU factorisation with partial pivoting, in place on preallocated
//! row-major buffers, real and complex. Used per frequency point, so nothing here
//! allocates. Knows nothing of rotors or contacts.

use num_complex::Complex64;

/// Factorises the row-major `n × n` matrix `a` in place (`P a = L U`, unit `L`).
/// Returns the index of the first exactly zero (or non-finite) pivot, if any.
pub(crate) fn lu_factor_complex(
    a: &mut [Complex64],
    n: usize,
    pivots: &mut [usize],
) -> Option<usize> {
    for col in 0..n {
        let mut best_row = col;
        let mut best = a[col * n + col].l1_norm();
        for row in (col + 1)..n {
            let candidate = a[row * n + col].l1_norm();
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
        let pivot_inverse = a[col * n + col].inv();
        for row in (col + 1)..n {
            let factor = a[row * n + col] * pivot_inverse;
            a[row * n + col] = factor;
            if factor != Complex64::new(0.0, 0.0) {
                for k in (col + 1)..n {
                    let upper = a[col * n + k];
                    a[row * n + k] -= factor * upper;
                }
            }
        }
    }
    None
}

/// Solves `a x = b` in place in `b` (one right-hand side) with the factors of [`lu_factor_complex`].
pub(crate) fn lu_solve_complex(a: &[Complex64], n: usize, pivots: &[usize], b: &mut [Complex64]) {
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

/// Real counterpart of [`lu_factor_complex`].
pub(crate) fn lu_factor_real(a: &mut [f64], n: usize, pivots: &mut [usize]) -> Option<usize> {
    for col in 0..n {
        let mut best_row = col;
        let mut best = a[col * n + col].abs();
        for row in (col + 1)..n {
            let candidate = a[row * n + col].abs();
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
        let pivot_inverse = 1.0 / a[col * n + col];
        for row in (col + 1)..n {
            let factor = a[row * n + col] * pivot_inverse;
            a[row * n + col] = factor;
            if factor != 0.0 {
                for k in (col + 1)..n {
                    a[row * n + k] -= factor * a[col * n + k];
                }
            }
        }
    }
    None
}

/// Real counterpart of [`lu_solve_complex`].
pub(crate) fn lu_solve_real(a: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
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
        assert_eq!(lu_factor_complex(&mut a, 2, &mut pivots), None);
        let mut b = vec![Complex64::new(-1.0, 1.0), Complex64::new(2.0, 3.0)];
        lu_solve_complex(&a, 2, &pivots, &mut b);
        // Exact arithmetic in binary: tolerance a few ulps.
        assert!((b[0] - Complex64::new(1.0, 0.0)).norm() < 1e-15);
        assert!((b[1] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn real_lu_reports_the_zero_pivot() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut pivots = [0usize; 2];
        assert_eq!(lu_factor_real(&mut a, 2, &mut pivots), Some(1));
    }
}
