//! The radix-2 FFT of the signal analysis (`analysis::fft_in_place`) against a direct DFT
//! `X_k = Σ_j x_j e^{−2πijk/n}` on random complex signals of length 1 to 2¹⁰ (every length to 2¹¹ on a fixed signal), and on a
//! pure tone whose transform is known exactly.

use std::f64::consts::PI;

use num_complex::Complex64;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rub_dynamics::analysis::fft_in_place;

/// The DFT by its definition; twiddles from the exact angle `2π (jk mod n)/n`.
fn direct_dft(signal: &[Complex64]) -> Vec<Complex64> {
    let n = signal.len();
    (0..n)
        .map(|k| {
            signal
                .iter()
                .enumerate()
                .map(|(j, x)| {
                    x * Complex64::from_polar(1.0, -2.0 * PI * ((j * k) % n) as f64 / n as f64)
                })
                .sum()
        })
        .collect()
}

/// Largest difference between the FFT and the direct DFT, and the allowed bound.
///
/// Bound: the direct sum errs by at most `γ_n Σ|x_j|` plus `2ε Σ|x_j|` from its twiddles.
/// The FFT's twiddles are made by repeated multiplication (`w ← w·r`), so the last one of
/// a stage of length `L` is off by at most `≈ (L/2)·2ε`; summed over the `log₂ n` stages
/// that is `≤ 2nε`, each output a combination of inputs with unit-modulus weights, so
/// `≤ 2nε Σ|x_j|` plus `log₂ n` butterfly roundings of `2ε Σ|x_j|` each. The test allows
/// `4 (n + log₂ n + 2) ε Σ|x_j|`, twice the sum of these; a wrong index, sign or twiddle
/// errs by `O(|x|)`, twelve orders of magnitude more.
fn compare(signal: &[Complex64]) -> (f64, f64) {
    let n = signal.len();
    let expected = direct_dft(signal);
    let mut actual = signal.to_vec();
    fft_in_place(&mut actual);
    let worst = actual
        .iter()
        .zip(&expected)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).norm()));
    let l1: f64 = signal.iter().map(|x| x.norm()).sum();
    let stages = n.trailing_zeros() as f64;
    (worst, 4.0 * (n as f64 + stages + 2.0) * f64::EPSILON * l1)
}

fn signal() -> impl Strategy<Value = Vec<Complex64>> {
    (0u32..=10).prop_flat_map(|power| {
        prop::collection::vec(
            (-1.0..1.0f64, -1.0..1.0f64).prop_map(|(re, im)| Complex64::new(re, im)),
            1usize << power,
        )
    })
}

proptest! {
    #![proptest_config(Config {
        cases: 48,
        rng_seed: RngSeed::Fixed(0xff7_u64),
        failure_persistence: None,
        ..Config::default()
    })]

    #[test]
    fn fft_equals_the_direct_dft(signal in signal()) {
        let (worst, bound) = compare(&signal);
        prop_assert!(worst <= bound, "n {}: |FFT − DFT| = {worst:e} > {bound:e}", signal.len());
    }
}

#[test]
fn every_power_of_two_up_to_2048_matches_the_dft() {
    // Deterministic inputs on every size (the property test samples sizes at random).
    for power in 0..=11 {
        let n = 1usize << power;
        let signal: Vec<Complex64> = (0..n)
            .map(|j| Complex64::new((0.37 * j as f64).sin(), (1.3 * j as f64 + 0.2).cos()))
            .collect();
        let (worst, bound) = compare(&signal);
        assert!(worst <= bound, "n {n}: {worst:e} > {bound:e}");
    }
}

#[test]
fn a_pure_tone_lands_on_its_bin_with_height_n() {
    // x_j = e^{2πi·5j/64} (a forward line on bin 5): X_5 = 64, every other bin 0, exactly
    // in exact arithmetic; here to the rounding bound above (≈ 64·4·70ε ≈ 4e-12).
    let n = 64;
    let signal: Vec<Complex64> = (0..n)
        .map(|j| Complex64::from_polar(1.0, 2.0 * PI * (5 * j) as f64 / n as f64))
        .collect();
    let mut spectrum = signal.clone();
    fft_in_place(&mut spectrum);
    let bound = 4.0 * (n as f64 + 8.0) * f64::EPSILON * n as f64;
    for (k, value) in spectrum.iter().enumerate() {
        let exact = if k == 5 { n as f64 } else { 0.0 };
        assert!(
            (value - Complex64::new(exact, 0.0)).norm() <= bound,
            "bin {k}: {value}"
        );
    }
    // A backward line (e^{−2πi·5j/64}) lands on bin n − 5.
    let mut backward: Vec<Complex64> = signal.iter().map(|x| x.conj()).collect();
    fft_in_place(&mut backward);
    assert!((backward[n - 5] - Complex64::new(n as f64, 0.0)).norm() <= bound);
}
