//! Property tests of the workspace's one LU (`rub_model::lu`) against nalgebra's LU on
//! random real and complex matrices of size 1–50 (both sides of the size-specialised
//! copies for 1–8).
//!
//! Three checks per matrix, each one that a wrong LU fails:
//! * the row permutation equals nalgebra's (same pivot rule, `|x|` or `|re| + |im|`,
//!   first maximum);
//! * the solve is backward stable as Wilkinson's bound says: componentwise
//!   `|b − A x̂| ≤ γ_k (|L̂||Û||x̂|) + γ_{n+1} (|A||x̂| + |b|)` (Higham 2002, Thm. 9.4, and
//!   the rounding of the residual itself), `γ_k = k u/(1 − k u)`;
//! * the solution agrees with nalgebra's to `4 κ₂(A) γ_k ρ` relative, `ρ = max|Û|/max|A|`
//!   the growth factor: both solutions are backward stable, so they differ by at most
//!   about twice the forward error bound `κ · backward error`.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rub_model::lu::{factor, solve, LuScalar};

const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

fn gamma(k: usize) -> f64 {
    let ku = k as f64 * UNIT_ROUNDOFF;
    ku / (1.0 - ku)
}

/// The abstraction over `f64` / `Complex64` this test needs beyond [`LuScalar`].
trait Entry: LuScalar + nalgebra::ComplexField<RealField = f64> {
    fn abs_value(self) -> f64;
    /// Rounding-error multiplier of one multiply-add relative to real arithmetic: 1 for
    /// reals; for complex, a product carries up to `√2 γ₂` and a sum `γ₁` per component
    /// (Higham §3.6), so `γ_k` becomes at most `γ_{4k}`.
    const ROUNDING: usize;
}
impl Entry for f64 {
    fn abs_value(self) -> f64 {
        self.abs()
    }
    const ROUNDING: usize = 1;
}
impl Entry for Complex64 {
    fn abs_value(self) -> f64 {
        self.norm()
    }
    const ROUNDING: usize = 4;
}

fn check<T: Entry>(n: usize, entries: Vec<T>, rhs: Vec<T>) -> Result<(), TestCaseError> {
    let matrix = DMatrix::from_row_slice(n, n, &entries);
    let reference = matrix.clone().lu();
    let singular_reference = !reference.is_invertible();
    let mut factors = entries.clone();
    let mut pivots = vec![0; n];
    let result = factor(&mut factors, n, &mut pivots);
    if singular_reference {
        // Random entries in [−1, 1]: exact singularity does not occur; if it did, ours must
        // say so too.
        prop_assert!(result.is_err(), "nalgebra finds it singular, we do not");
        return Ok(());
    }
    prop_assert!(result.is_ok(), "{result:?} on a matrix nalgebra factors");

    // 1. The same row permutation.
    let mut ours = DMatrix::<f64>::identity(n, n);
    for (col, &row) in pivots.iter().enumerate() {
        ours.swap_rows(col, row);
    }
    let mut theirs = DMatrix::<f64>::identity(n, n);
    reference.p().permute_rows(&mut theirs);
    prop_assert_eq!(ours, theirs, "pivots {:?}", pivots);

    // 2. Componentwise backward error of the solve.
    let mut x = rhs.clone();
    solve(&factors, n, &pivots, &mut x);
    let k = 3 * n * T::ROUNDING;
    let (mut max_u, mut max_a) = (0.0_f64, 0.0_f64);
    for row in 0..n {
        for col in 0..n {
            max_a = max_a.max(entries[row * n + col].abs_value());
            if col >= row {
                max_u = max_u.max(factors[row * n + col].abs_value());
            }
        }
    }
    // |L||U||x| in the pivoted row order, then un-permuted to A's rows.
    let mut u_x = vec![0.0; n];
    for row in 0..n {
        u_x[row] = (row..n)
            .map(|col| factors[row * n + col].abs_value() * x[col].abs_value())
            .sum();
    }
    let mut lu_x: Vec<f64> = (0..n)
        .map(|row| {
            (0..row)
                .map(|col| factors[row * n + col].abs_value() * u_x[col])
                .sum::<f64>()
                + u_x[row]
        })
        .collect();
    for col in (0..n).rev() {
        lu_x.swap(col, pivots[col]);
    }
    for row in 0..n {
        let mut residual = rhs[row];
        let mut scale = rhs[row].abs_value();
        for col in 0..n {
            residual -= entries[row * n + col] * x[col];
            scale += entries[row * n + col].abs_value() * x[col].abs_value();
        }
        let bound = gamma(k) * lu_x[row] + gamma((n + 1) * T::ROUNDING) * scale;
        prop_assert!(
            residual.abs_value() <= bound,
            "n {n}, row {row}: residual {} > bound {bound}",
            residual.abs_value()
        );
    }

    // 3. Agreement with nalgebra's solution, relative to its conditioning.
    let expected = reference.solve(&DVector::from_vec(rhs)).unwrap();
    let singular_values = matrix.singular_values();
    let condition = singular_values.max() / singular_values.min();
    let norm = expected.iter().fold(0.0_f64, |m, v| m.max(v.abs_value()));
    let difference = x
        .iter()
        .zip(expected.iter())
        .fold(0.0_f64, |m, (a, b)| m.max((*a - *b).abs_value()));
    let growth = (max_u / max_a).max(1.0);
    let tolerance = 4.0 * condition * gamma(k) * growth;
    prop_assert!(
        difference <= tolerance * norm,
        "n {n}: |x − x_nalgebra| = {difference}, allowed {} (κ {condition:.3e})",
        tolerance * norm
    );
    Ok(())
}

fn real_case() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>)> {
    (1usize..=50).prop_flat_map(|n| {
        (
            Just(n),
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n),
        )
    })
}

fn complex() -> impl Strategy<Value = Complex64> {
    (-1.0..1.0f64, -1.0..1.0f64).prop_map(|(re, im)| Complex64::new(re, im))
}

fn complex_case() -> impl Strategy<Value = (usize, Vec<Complex64>, Vec<Complex64>)> {
    (1usize..=50).prop_flat_map(|n| {
        (
            Just(n),
            prop::collection::vec(complex(), n * n),
            prop::collection::vec(complex(), n),
        )
    })
}

/// A fixed seed: the same 200 matrices on every run, so the suite is reproducible.
fn config() -> Config {
    Config {
        cases: 200,
        rng_seed: RngSeed::Fixed(0x5eed1_u64),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn real_lu_matches_nalgebra((n, entries, rhs) in real_case()) {
        check(n, entries, rhs)?;
    }

    #[test]
    fn complex_lu_matches_nalgebra((n, entries, rhs) in complex_case()) {
        check(n, entries, rhs)?;
    }
}

/// Rows that tie in magnitude: the first one is the pivot, as in nalgebra; and a
/// rank-deficient matrix is refused at the first column without a pivot.
#[test]
fn ties_pick_the_first_row_and_rank_deficiency_is_reported() {
    let entries = vec![1.0, 2.0, 0.0, -1.0, 5.0, 1.0, 1.0, 0.0, 3.0];
    let mut factors = entries.clone();
    let mut pivots = vec![0; 3];
    factor(&mut factors, 3, &mut pivots).unwrap();
    assert_eq!(pivots[0], 0);
    check(3, entries, vec![1.0, 2.0, 3.0]).unwrap();
    // Row 3 = row 1 − row 2, with multipliers ½, ½, −1 (exact in binary): U's last pivot
    // is exactly zero.
    let mut rank_two = vec![4.0, 1.0, 2.0, 2.0, 2.0, 1.0, 2.0, -1.0, 1.0];
    let error = factor(&mut rank_two, 3, &mut pivots).unwrap_err();
    assert_eq!(error.column, 2);
}
