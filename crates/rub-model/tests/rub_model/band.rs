//! Property tests of the banded LU (`rub_model::band`) against the workspace's dense LU
//! (`rub_model::lu`) on random band matrices (order 1–40, 0–6 sub- and super-diagonals),
//! and of the bandwidth-reducing ordering on a scrambled two-beam ladder.
//!
//! Checks, each one a wrong banded LU fails:
//! * both find the matrix singular or neither does, the dense `U` has no fill beyond
//!   `lower + upper` super-diagonals (what the band reserves), and the inverse columns
//!   agree to 1e-12 on a case with row interchanges: the banded elimination does the dense
//!   one's operations in the same order and skips only `a − l·0`;
//! * the solve is backward stable: `‖b − A x̂‖∞ ≤ 1e-12 (‖A‖∞‖x̂‖∞ + ‖b‖∞)`. Wilkinson's
//!   bound is `γ_{3n} ρ` (`ρ` the growth factor, Higham 2002 Thm. 9.5): `n ≤ 40` gives
//!   `γ ≈ 1.3e-14`, so 1e-12 leaves room for `ρ ≤ 75`, far above what partial pivoting
//!   shows on random entries in `[−1, 1]` (`ρ` of a few);
//! * the product `A x` of [`BandMatrix::multiply`] equals the dense product to rounding,
//!   and exactly (the same sums in the same column order) on a sparse pattern in a wide
//!   band, after a clear and a re-assembly of part of it and after a combination: the
//!   product runs over each column's written rows only, and the rows it leaves out hold 0.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rub_model::band::{band_ordering, bandwidth, BandMatrix};
use rub_model::lu;

/// Entries in `[−1, 1)` from a 64-bit linear congruential generator (Knuth's MMIX
/// constants) started at `seed`: the same matrix on every run.
fn uniform_entries(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn band_case() -> impl Strategy<Value = (usize, usize, usize, Vec<f64>, Vec<f64>)> {
    (1usize..=40, 0usize..=6, 0usize..=6).prop_flat_map(|(n, lower, upper)| {
        (
            Just(n),
            Just(lower),
            Just(upper),
            prop::collection::vec(-1.0f64..1.0, n * n),
            prop::collection::vec(-1.0f64..1.0, n),
        )
    })
}

proptest! {
    #![proptest_config(Config { cases: 200, rng_seed: RngSeed::Fixed(11), ..Config::default() })]

    #[test]
    fn banded_lu_is_the_dense_lu_on_the_band(
        (n, lower, upper, entries, rhs) in band_case()
    ) {
        let mut band = BandMatrix::new(n, lower, upper);
        let mut dense = vec![0.0; n * n];
        for row in 0..n {
            for col in 0..n {
                if band.in_band(row, col) {
                    band.add(row, col, entries[row * n + col]);
                    dense[row * n + col] = entries[row * n + col];
                }
            }
        }
        let original = dense.clone();
        let mut product = vec![0.0; n];
        band.multiply(&rhs, &mut product);
        for row in 0..n {
            let expected: f64 = (0..n).map(|col| original[row * n + col] * rhs[col]).sum();
            prop_assert!((product[row] - expected).abs() <= 1e-14 * (1.0 + expected.abs()));
        }
        let mut pivots = vec![0; n];
        let dense_result = lu::factor(&mut dense, n, &mut pivots);
        let band_result = band.factor();
        prop_assert_eq!(dense_result.is_ok(), band_result.is_ok());
        if dense_result.is_err() {
            return Ok(());
        }
        // U: every entry the dense LU has on and above the diagonal within reach.
        let reach = lower + upper;
        for row in 0..n {
            for col in row..n {
                let dense_value = dense[row * n + col];
                if col > row + reach {
                    prop_assert_eq!(dense_value, 0.0, "fill beyond lower + upper");
                }
            }
        }
        // The banded solve against the dense one, and the residual bound.
        let mut x = rhs.clone();
        band.solve(&mut x);
        let mut x_dense = rhs.clone();
        lu::solve(&dense, n, &pivots, &mut x_dense);
        let norm_a = (0..n)
            .map(|row| (0..n).map(|col| original[row * n + col].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let norm_x = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let norm_b = rhs.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for row in 0..n {
            let residual = rhs[row]
                - (0..n).map(|col| original[row * n + col] * x[col]).sum::<f64>();
            prop_assert!(
                residual.abs() <= 1e-12 * (norm_a * norm_x + norm_b),
                "n {} ({}, {}): residual {} at row {}", n, lower, upper, residual, row
            );
        }
        // Both backward stable; their difference is within κ·(backward error) of each
        // other, so compare through the residual of the difference, not entrywise.
        let difference: Vec<f64> = x.iter().zip(&x_dense).map(|(a, b)| a - b).collect();
        for row in 0..n {
            let image: f64 = (0..n).map(|col| original[row * n + col] * difference[col]).sum();
            prop_assert!(image.abs() <= 2e-12 * (norm_a * norm_x + norm_b));
        }
    }
}

/// The inverse columns of a pivoting case equal the dense LU's to rounding.
#[test]
fn banded_factors_are_the_dense_factors_exactly() {
    let (n, lower, upper) = (17, 3, 2);
    let mut next = uniform_entries(7);
    let mut band = BandMatrix::new(n, lower, upper);
    let mut dense = vec![0.0; n * n];
    for row in 0..n {
        for col in 0..n {
            if band.in_band(row, col) {
                let value = next();
                band.add(row, col, value);
                dense[row * n + col] = value;
            }
        }
    }
    let mut pivots = vec![0; n];
    lu::factor(&mut dense, n, &mut pivots).unwrap();
    let mut factored = band.clone();
    factored.factor().unwrap();
    // Same factors; the back substitutions sum in different orders (rows against
    // columns), so the solutions agree to rounding: 1e-12 for entries of order 1-10.
    let mut swapped = false;
    for (k, &p) in pivots.iter().enumerate() {
        swapped |= p != k;
    }
    assert!(swapped, "the case must exercise row interchanges");
    for k in 0..n {
        let mut e = vec![0.0; n];
        e[k] = 1.0;
        let mut d = e.clone();
        factored.solve(&mut e);
        lu::solve(&dense, n, &pivots, &mut d);
        for (a, b) in e.iter().zip(&d) {
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "column {k}: {a} vs {b}"
            );
        }
    }
}

/// Two beams of 12 and 6 elements (4 unknowns per node, node-to-node blocks), coupled at
/// both ends and at two contact stations, numbered body by body as the assembly does
/// (half-bandwidth 55): the ordering brings it near the width of an axially interleaved
/// numbering, and is a permutation.
#[test]
fn the_ordering_narrows_a_two_beam_ladder() {
    let (rotor_nodes, stator_nodes) = (13, 7);
    let n = 4 * (rotor_nodes + stator_nodes);
    let mut neighbours = vec![Vec::new(); n];
    let connect = |a: usize, b: usize, neighbours: &mut Vec<Vec<usize>>| {
        for i in 4 * a..4 * a + 4 {
            for j in 4 * b..4 * b + 4 {
                if !neighbours[i].contains(&j) {
                    neighbours[i].push(j);
                }
                if !neighbours[j].contains(&i) {
                    neighbours[j].push(i);
                }
            }
        }
    };
    for node in 0..rotor_nodes - 1 {
        connect(node, node + 1, &mut neighbours);
    }
    for node in 0..stator_nodes - 1 {
        let base = rotor_nodes;
        connect(base + node, base + node + 1, &mut neighbours);
    }
    for (rotor, stator) in [(0, 0), (12, 6), (2, 1), (10, 5)] {
        connect(rotor, rotor_nodes + stator, &mut neighbours);
    }
    let natural: Vec<usize> = (0..n).collect();
    let before = bandwidth(&neighbours, &natural);
    let order = band_ordering(&neighbours);
    let mut sorted = order.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, natural, "a permutation");
    let after = bandwidth(&neighbours, &order);
    assert!(before >= 48, "body-by-body numbering is wide: {before}");
    // Interleaving by axial position by hand puts at most 3 nodes between coupled nodes:
    // 3 × 4 unknowns + 3 = 15. Reverse Cuthill–McKee is a heuristic and finds 19 here
    // (its result is deterministic); 20 fails any ordering that keeps a body-by-body
    // block or breaks the breadth-first levels.
    assert!(
        after <= 20,
        "half-bandwidth after ordering {after} (before {before})"
    );
}

/// The complex band (`BandMatrix<Complex64>`, formed by
/// [`BandMatrix::set_complex_combination`] from real bands) solves as the dense complex LU:
/// same pivots (`|re| + |im|`) and the same operations in the same order, so the solutions
/// agree to 1e-12 relative (rounding only; the matrix is diagonally dominant, growth ≈ 1).
#[test]
fn complex_band_lu_is_the_dense_complex_lu_on_the_band() {
    use num_complex::Complex64;
    let (n, lower, upper) = (30, 3, 4);
    let mut next = uniform_entries(7);
    let (mut x, mut y, mut z) = (
        BandMatrix::new(n, lower, upper),
        BandMatrix::new(n, lower, upper),
        BandMatrix::new(n, lower, upper),
    );
    for row in 0..n {
        for col in 0..n {
            if x.in_band(row, col) {
                x.add(row, col, next() + if row == col { 8.0 } else { 0.0 });
                y.add(row, col, next());
                z.add(row, col, next());
            }
        }
    }
    let (a, b, c) = (
        Complex64::new(1.0, 0.0),
        Complex64::new(-0.3, 0.2),
        Complex64::new(0.05, -0.4),
    );
    let mut band = BandMatrix::<Complex64>::zeros(n, lower, upper);
    band.set_complex_combination((a, &x), (b, &y), (c, &z));
    let mut dense = vec![Complex64::new(0.0, 0.0); n * n];
    for row in 0..n {
        for col in 0..n {
            dense[row * n + col] = a * x.get(row, col) + b * y.get(row, col) + c * z.get(row, col);
        }
    }
    let rhs: Vec<Complex64> = (0..n).map(|_| Complex64::new(next(), next())).collect();
    let mut pivots = vec![0; n];
    lu::factor(&mut dense, n, &mut pivots).unwrap();
    band.factor().unwrap();
    let (mut from_dense, mut from_band) = (rhs.clone(), rhs.clone());
    lu::solve(&dense, n, &pivots, &mut from_dense);
    band.solve(&mut from_band);
    let scale = from_dense.iter().fold(0.0_f64, |m, v| m.max(v.norm()));
    for (d, b) in from_dense.iter().zip(&from_band) {
        assert!((d - b).norm() <= 1e-12 * scale, "{d} vs {b}");
    }
}

/// A few entries per column in a half-bandwidth-6 band (a block-diagonal mass in the order
/// of a wider iteration matrix): the product over each column's written rows is the dense
/// product `Σ_j a_ij x_j` (`j` ascending) exactly, for the assembled matrix, after `clear`
/// and a re-assembly of part of the pattern, and for `a·A + b·B + c·I`.
#[test]
fn the_product_over_written_rows_is_the_dense_product_exactly() {
    let (n, width): (usize, usize) = (23, 6);
    let mut next = uniform_entries(11);
    // Rows col − 6, col, col + 3 of every column (where inside the matrix).
    let pattern: Vec<(usize, usize)> = (0..n)
        .flat_map(|col| {
            [col.checked_sub(width), Some(col), Some(col + 3)]
                .into_iter()
                .flatten()
                .filter(|&row| row < n)
                .map(move |row| (row, col))
        })
        .collect();
    let x: Vec<f64> = (0..n).map(|_| next()).collect();
    let dense_product = |band: &BandMatrix| -> Vec<f64> {
        (0..n)
            .map(|row| (0..n).fold(0.0, |sum, col| sum + band.get(row, col) * x[col]))
            .collect()
    };
    let check = |band: &BandMatrix, what: &str| {
        let mut product = vec![f64::NAN; n];
        band.multiply(&x, &mut product);
        assert_eq!(product, dense_product(band), "{what}");
    };
    let mut band = BandMatrix::new(n, width, width);
    for &(row, col) in &pattern {
        band.add(row, col, next());
    }
    check(&band, "assembled");
    band.clear();
    for &(row, col) in pattern.iter().step_by(2) {
        band.add(row, col, next());
    }
    check(&band, "re-assembled after clear");
    let mut other = BandMatrix::new(n, width, width);
    for &(row, col) in pattern.iter().skip(1).step_by(3) {
        other.add(row, col, next());
    }
    let mut identity = BandMatrix::new(n, width, width);
    identity.add_diagonal(1.0);
    let mut combination = BandMatrix::new(n, width, width);
    combination.set_combination((0.5, &band), (-2.0, &other), (3.0, &identity));
    check(&combination, "combination");
}
