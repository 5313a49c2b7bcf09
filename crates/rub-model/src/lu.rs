//! The one dense LU of the workspace: partial pivoting, in place on preallocated
//! row-major buffers, real (`f64`) and complex (`Complex64`). Both engines use it:
//! `rub-analytic` per frequency point (receptances, Newton on the whip equations) and
//! `rub-dynamics` per step (the implicit methods' iteration matrices). Nothing here
//! allocates; it knows nothing of rotors.
//!
//! Pivot rule: the first row of largest magnitude (`|x|` for reals, `|re| + |im|` for
//! complex, as LAPACK's `izamax` and nalgebra's `icamax`). Sizes 1–8 run a copy with the
//! size a compile-time constant, so LLVM unrolls the loops and drops the bounds checks (a
//! 4 × 4 real solve went from ≈ 460 to ≈ 100 instructions); the operations and their
//! order are the same for every size, so the results are too.
//!
//! Tested against nalgebra's LU on random real and complex matrices of size 1–50
//! (`tests/rub_model/lu.rs`).

use num_complex::Complex64;

/// A scalar the LU works in: `f64` or `Complex64`.
pub trait LuScalar:
    Copy
    + PartialEq
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::SubAssign
{
    /// Zero.
    const ZERO: Self;
    /// What the multipliers `l_ij = a_ij / u_jj` are formed with (see [`LuScalar::over`]).
    type Pivot: Copy;
    /// Pivot magnitude: `|x|` for reals, `|re| + |im|` for complex.
    fn magnitude(self) -> f64;
    /// Prepares the pivot `u_jj` once per column.
    fn pivot(self) -> Self::Pivot;
    /// `self / u_jj`: an exactly rounded division for reals; for complex a multiplication by
    /// the reciprocal (one complex division per column instead of one per row).
    fn over(self, pivot: Self::Pivot) -> Self;
}

impl LuScalar for f64 {
    const ZERO: Self = 0.0;
    type Pivot = f64;
    #[inline(always)]
    fn magnitude(self) -> f64 {
        self.abs()
    }
    #[inline(always)]
    fn pivot(self) -> f64 {
        self
    }
    #[inline(always)]
    fn over(self, pivot: f64) -> Self {
        self / pivot
    }
}

impl LuScalar for Complex64 {
    const ZERO: Self = Complex64::new(0.0, 0.0);
    type Pivot = Complex64;
    #[inline(always)]
    fn magnitude(self) -> f64 {
        self.l1_norm()
    }
    #[inline(always)]
    fn pivot(self) -> Complex64 {
        self.inv()
    }
    #[inline(always)]
    fn over(self, pivot: Complex64) -> Self {
        self * pivot
    }
}

/// The matrix has an exactly zero (or non-finite) pivot in `column` (0-based): singular to
/// working precision, or not finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("zero or non-finite pivot in column {column} of the LU")]
pub struct ZeroPivot {
    /// The first column without a usable pivot.
    pub column: usize,
}

/// Factorises the row-major `n × n` matrix `a` in place: `P a = L U` with unit lower `L`
/// stored below the diagonal and `U` on and above it; `pivots[j]` is the row swapped with
/// row `j` at step `j`. `a` holds at least `n²` and `pivots` at least `n` entries.
pub fn factor<T: LuScalar>(a: &mut [T], n: usize, pivots: &mut [usize]) -> Result<(), ZeroPivot> {
    match n {
        1 => factor_sized(a, pivots, 1),
        2 => factor_sized(a, pivots, 2),
        3 => factor_sized(a, pivots, 3),
        4 => factor_sized(a, pivots, 4),
        5 => factor_sized(a, pivots, 5),
        6 => factor_sized(a, pivots, 6),
        7 => factor_sized(a, pivots, 7),
        8 => factor_sized(a, pivots, 8),
        _ => factor_sized(a, pivots, n),
    }
}

#[inline(always)]
fn factor_sized<T: LuScalar>(a: &mut [T], pivots: &mut [usize], n: usize) -> Result<(), ZeroPivot> {
    let a = &mut a[..n * n];
    let pivots = &mut pivots[..n];
    for col in 0..n {
        let mut best_row = col;
        let mut best = a[col * n + col].magnitude();
        for row in col + 1..n {
            let candidate = a[row * n + col].magnitude();
            if candidate > best {
                best = candidate;
                best_row = row;
            }
        }
        pivots[col] = best_row;
        if best == 0.0 || !best.is_finite() {
            return Err(ZeroPivot { column: col });
        }
        if best_row != col {
            for k in 0..n {
                a.swap(col * n + k, best_row * n + k);
            }
        }
        let pivot = a[col * n + col].pivot();
        for row in col + 1..n {
            let multiplier = a[row * n + col].over(pivot);
            a[row * n + col] = multiplier;
            if multiplier != T::ZERO {
                for k in col + 1..n {
                    let upper = a[col * n + k];
                    a[row * n + k] -= multiplier * upper;
                }
            }
        }
    }
    Ok(())
}

/// Solves `a x = b` in place in `b` (one right-hand side, at least `n` entries) with the
/// factors and pivots of [`factor`].
pub fn solve<T: LuScalar>(a: &[T], n: usize, pivots: &[usize], b: &mut [T]) {
    match n {
        1 => solve_sized(a, pivots, b, 1),
        2 => solve_sized(a, pivots, b, 2),
        3 => solve_sized(a, pivots, b, 3),
        4 => solve_sized(a, pivots, b, 4),
        5 => solve_sized(a, pivots, b, 5),
        6 => solve_sized(a, pivots, b, 6),
        7 => solve_sized(a, pivots, b, 7),
        8 => solve_sized(a, pivots, b, 8),
        _ => solve_sized(a, pivots, b, n),
    }
}

#[inline(always)]
fn solve_sized<T: LuScalar>(a: &[T], pivots: &[usize], b: &mut [T], n: usize) {
    let a = &a[..n * n];
    let pivots = &pivots[..n];
    let b = &mut b[..n];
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
        for k in row + 1..n {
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
        assert_eq!(factor(&mut a, 2, &mut pivots), Ok(()));
        assert_eq!(pivots, [1, 1]);
        let mut b = vec![Complex64::new(-1.0, 1.0), Complex64::new(2.0, 3.0)];
        solve(&a, 2, &pivots, &mut b);
        // Exact arithmetic in binary: tolerance a few ulps.
        assert!((b[0] - Complex64::new(1.0, 0.0)).norm() < 1e-15);
        assert!((b[1] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn a_zero_pivot_names_its_column() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut pivots = [0usize; 2];
        assert_eq!(factor(&mut a, 2, &mut pivots), Err(ZeroPivot { column: 1 }));
        // A NaN below the first pivot spreads into the second one, which is refused.
        let mut a = vec![1.0, 1.0, f64::NAN, 1.0];
        assert_eq!(factor(&mut a, 2, &mut pivots), Err(ZeroPivot { column: 1 }));
        let mut a = vec![f64::INFINITY, 1.0, 1.0, 1.0];
        assert_eq!(factor(&mut a, 2, &mut pivots), Err(ZeroPivot { column: 0 }));
    }
}
