//! The static-corrected modal reduction against the full model, on the shipped flexible
//! rotor/casing configs: the contact receptance `B (K − ω²M + iωC)⁻¹ Bᵀ` of the reduced
//! model is compared with the full model's, both solved directly (dense complex LU) on a
//! grid independent of the reduction's own check grid.

use std::path::Path;

use nalgebra::DMatrix;
use rub_model::{contact_receptance, reduce_with, RealForm, ReductionBasis, ReductionOptions};

fn load(relative: &str) -> rub_config::Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs")
        .join(relative);
    rub_config::load_case(&path).unwrap_or_else(|e| panic!("{relative}: {e}"))
}

/// Largest relative Frobenius error of the reduced contact receptance over `points`
/// frequencies evenly on `[0, top]` (both ends).
fn max_error(full: &RealForm, reduced: &RealForm, top: f64, points: usize) -> f64 {
    (0..points)
        .map(|idx| {
            let frequency = top * idx as f64 / (points - 1) as f64;
            let exact = contact_receptance(full, frequency).unwrap();
            let approx = contact_receptance(reduced, frequency).unwrap();
            (&approx - &exact).norm() / exact.norm()
        })
        .fold(0.0, f64::max)
}

fn options(cutoff: f64, basis: ReductionBasis) -> ReductionOptions {
    ReductionOptions {
        cutoff,
        basis,
        extra_loads: Vec::new(),
        contact_stiffness: None,
    }
}

#[test]
fn static_corrected_contact_receptance_is_within_half_a_percent_on_flexible_rotor_casing() {
    // Over [0, cut-off/2] at the config's own 3000 Hz cut-off (18 modes): 0.24 % measured;
    // truncation alone is 23 %. Over the whole [0, cut-off] no basis without the next
    // mode can be close: the full model has a pair at 19288 rad/s, 2.3 % above the
    // 18850 rad/s cut-off, whose resonance dominates the receptance near the cut-off
    // (55 % static-corrected, 190 % truncated; the [0, cut-off] case is tested below
    // at the study's 2e4 rad/s cut-off, whose next mode is 19 % above).
    let case = load("flexible-rotor-casing.toml");
    let cutoff = case
        .modes
        .reduction_cutoff
        .expect("the config names a cut-off");
    let full = case.system.coupled().real_form();
    let corrected = reduce_with(&full, &options(cutoff, ReductionBasis::default())).unwrap();
    let truncated = reduce_with(&full, &options(cutoff, ReductionBasis::Truncated)).unwrap();
    // 2 contacts × 2 axes: four load patterns, each with a residual the modes miss.
    assert_eq!(corrected.static_frequencies.len(), 4);
    assert_eq!(
        corrected.basis.ncols(),
        truncated.basis.ncols() + 4,
        "static vectors are added to, not replacing, the modes"
    );
    // 201 points over the band: resonances of the kept modes (≥ 354 rad/s, ζ ≥ 0.2 %)
    // are resolved to better than the 0.5 % asked.
    let band = 0.5 * cutoff;
    let corrected_error = max_error(&full, &corrected.form, band, 201);
    assert!(
        corrected_error < 5e-3,
        "static-corrected error {corrected_error:.3e} over [0, {band:.1}] rad/s"
    );
    // The reduction's own check (21 points on that band) is no larger.
    assert!(corrected.check.max_relative_error_half_band <= corrected_error * (1.0 + 1e-9));
    // The case where truncation alone is worse than 5 % (so this test can fail).
    let truncated_error = max_error(&full, &truncated.form, band, 201);
    assert!(
        truncated_error > 0.05,
        "truncated {truncated_error:.3e} (the case must show the fault)"
    );
}

#[test]
fn static_correction_gives_the_issue_figures_on_the_study_cut_off() {
    // study/flex.toml: the same model, cut-off 2e4 rad/s, 22 modes. Measured:
    // 5.9 % truncated and 0.12 % static-corrected (4 vectors K⁻¹Bᵀ) over (0, cut-off/2];
    // over the whole [0, cut-off] the static-corrected error is 0.54 % (the 23722 rad/s
    // pair is 19 % above the cut-off), just outside the issue's 0.5 %: a cut-off of
    // 2.1e4 rad/s (still 22 modes) is needed for that.
    let case = load("study/flex.toml");
    let cutoff = match case.simulate.as_ref().unwrap().reduction {
        rub_dynamics::Reduction::Modal { cutoff, basis } => {
            assert_eq!(basis, ReductionBasis::default(), "the default basis");
            cutoff
        }
        rub_dynamics::Reduction::Full => panic!("study/flex.toml reduces"),
    };
    let full = case.system.coupled().real_form();
    let truncated = reduce_with(&full, &options(cutoff, ReductionBasis::Truncated)).unwrap();
    let corrected = reduce_with(&full, &options(cutoff, ReductionBasis::default())).unwrap();
    assert_eq!(truncated.frequencies.len(), 22);
    let band = 0.5 * cutoff;
    let truncated_error = max_error(&full, &truncated.form, band, 201);
    let corrected_error = max_error(&full, &corrected.form, band, 201);
    assert!(
        (0.05..0.07).contains(&truncated_error),
        "truncation error {truncated_error:.3e} (issue: 5.9 %)"
    );
    assert!(
        corrected_error < 1.5e-3,
        "static-corrected error {corrected_error:.3e} (issue: 0.12 %)"
    );
}

#[test]
fn higher_residual_orders_meet_half_a_percent_over_the_whole_band() {
    // Over all of [0, cut-off] the dropped modes' dynamic part, not only their static
    // flexibility, matters: order 1 gives 0.54 % at 2e4 rad/s and 55 % at 3000 Hz
    // (a pair 2.3 % above it). The Krylov blocks (K⁻¹M)ʲK⁻¹Bᵀ match further terms of
    // the dropped modes' series: order 2 at 2e4 rad/s (30 coordinates) and order 3 at
    // 3000 Hz (30 coordinates) are within the issue's 0.5 % over the whole band.
    let case = load("flexible-rotor-casing.toml");
    let full = case.system.coupled().real_form();
    let shipped = case.modes.reduction_cutoff.unwrap();
    for (cutoff, order, vectors) in [(2.0e4, 2, 8), (shipped, 3, 12)] {
        let corrected = reduce_with(
            &full,
            &options(cutoff, ReductionBasis::StaticCorrected { order }),
        )
        .unwrap();
        assert_eq!(corrected.static_frequencies.len(), vectors);
        let corrected_error = max_error(&full, &corrected.form, cutoff, 201);
        assert!(
            corrected_error < 5e-3,
            "order {order}: {corrected_error:.3e} over [0, {cutoff:.1}]"
        );
        assert!(corrected.check.max_relative_error <= corrected_error * (1.0 + 1e-9));
        let first_order = reduce_with(&full, &options(cutoff, ReductionBasis::default())).unwrap();
        let first_error = max_error(&full, &first_order.form, cutoff, 201);
        assert!(
            first_error > 5e-3,
            "order 1 {first_error:.3e}: the case must need the higher order"
        );
    }
}

#[test]
fn a_bad_static_order_is_an_error_not_a_panic() {
    let case = load("flexible-rotor-casing.toml");
    let full = case.system.coupled().real_form();
    for order in [0, rub_model::MAX_STATIC_ORDER + 1] {
        let error = reduce_with(
            &full,
            &options(2.0e4, ReductionBasis::StaticCorrected { order }),
        )
        .unwrap_err();
        assert!(
            error.to_string().contains("static-correction order"),
            "{error}"
        );
    }
}

#[test]
fn the_static_corrected_basis_is_mass_orthonormal_diagonalises_k_and_is_exact_at_rest() {
    let case = load("flexible-rotor-casing.toml");
    let full = case.system.coupled().real_form();
    let cutoff = case.modes.reduction_cutoff.unwrap();
    let reduction = reduce_with(&full, &options(cutoff, ReductionBasis::default())).unwrap();
    let basis = &reduction.basis;
    let r = basis.ncols();
    let mass = basis.transpose() * &full.mass * basis;
    assert!(
        (&mass - DMatrix::<f64>::identity(r, r)).amax() < 1e-9,
        "ΦᵀMΦ = I"
    );
    let stiffness = basis.transpose() * &full.stiffness * basis;
    let diagonal = stiffness.diagonal();
    let off = DMatrix::from_fn(r, r, |i, j| {
        if i == j {
            0.0
        } else {
            stiffness[(i, j)] / (diagonal[i] * diagonal[j]).sqrt()
        }
    });
    assert!(
        off.amax() < 1e-9,
        "ΦᵀKΦ diagonal (relative {:.2e})",
        off.amax()
    );
    // Mode frequencies first, then static frequencies above the cut-off.
    let all: Vec<f64> = reduction
        .frequencies
        .iter()
        .chain(&reduction.static_frequencies)
        .copied()
        .collect();
    for (idx, frequency) in all.iter().enumerate() {
        assert!((diagonal[idx].sqrt() - frequency).abs() <= 1e-8 * frequency);
    }
    assert!(reduction.static_frequencies.iter().all(|w| *w > cutoff));
    // At ω = 0 the residual vectors make B K⁻¹ Bᵀ exact (to round-off of K⁻¹).
    let exact = contact_receptance(&full, 0.0).unwrap();
    let approx = contact_receptance(&reduction.form, 0.0).unwrap();
    let error = (&approx - &exact).norm() / exact.norm();
    assert!(error < 1e-9, "static receptance error {error:.2e}");
}

#[test]
fn the_contact_loaded_check_extends_past_the_cut_off() {
    let case = load("study/flex.toml");
    let full = case.system.coupled().real_form();
    let k_c = case.contact_law.stiffness.unwrap();
    let mut with_stiffness = options(2.0e4, ReductionBasis::default());
    with_stiffness.contact_stiffness = Some(k_c);
    let reduction = reduce_with(&full, &with_stiffness).unwrap();
    let loaded = reduction.check.loaded_frequency.unwrap();
    // Independent check: ω_L² is an eigenvalue of (K + k_c BᵀB) − ω²M, so that matrix
    // is singular there (smallest singular value ≪ its norm).
    let map = full.relative_contact_map();
    let loaded_stiffness = &full.stiffness + map.transpose() * &map * k_c;
    let pencil = &loaded_stiffness - &full.mass * (loaded * loaded);
    let singular = pencil.clone().singular_values();
    let smallest = singular.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        smallest < 1e-9 * singular.max(),
        "ω_L = {loaded} is no loaded eigenfrequency"
    );
    // The stiff contact's mode is far above the cut-off and above the reduced basis's
    // reach: the check says so rather than hiding it.
    assert!(loaded > 2.0e4);
    let reduced = reduction.check.reduced_loaded_frequency.unwrap();
    assert!(reduced < loaded);
    let to_loaded = reduction.check.max_relative_error_to_loaded.unwrap();
    assert!(to_loaded >= reduction.check.max_relative_error);
    let top = reduction.check.frequencies.last().copied().unwrap();
    assert!((top - loaded).abs() <= 1e-9 * top);
}

#[test]
fn a_rest_start_of_a_reduced_model_has_the_requested_contact_displacements() {
    // `simulate.initial_state = "rest"` and the sweep's rest start on a reduced model: the
    // minimum-norm displacement is taken inside the basis, so after the projection
    // η = ΦᵀM q the relative contact displacements are the requested ones (to round-off
    // of the 2×2 Gram solve and ΦᵀMΦ = I, 1e-9 above). The physical minimum-norm shape
    // (moving only the contact nodes) projected onto the basis keeps only part of it:
    // that was the example ross_rotor_rub.py starting at 0.76 C instead of 1.5 C.
    let case = load("flexible-rotor-casing.toml");
    let full = case.system.coupled().real_form();
    let cutoff = case.modes.reduction_cutoff.unwrap();
    let reduction = reduce_with(&full, &options(cutoff, ReductionBasis::default())).unwrap();
    let basis = &reduction.basis;
    let clearances: Vec<f64> = case.system.contacts().iter().map(|c| c.clearance).collect();
    let target: Vec<f64> = clearances.iter().map(|c| 1.5 * c).collect();
    let map = &full.rotor_contact_x - &full.stator_contact_x;
    let projected_contacts = |physical: &[f64]| {
        let q = nalgebra::DVector::from_column_slice(physical);
        let eta = basis.transpose() * &full.mass * q;
        &map * (basis * eta)
    };
    let inside = full.rest_displacement(&target, Some(basis)).unwrap();
    let reached = projected_contacts(&inside);
    for (got, want) in reached.iter().zip(&target) {
        assert!((got - want).abs() <= 1e-9 * want, "{got:e} vs {want:e}");
    }
    let outside = full.rest_displacement(&target, None).unwrap();
    let exact = nalgebra::DVector::from_column_slice(&outside);
    let direct = &map * exact;
    for (got, want) in direct.iter().zip(&target) {
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "full model: {got:e} vs {want:e}"
        );
    }
    let lost = projected_contacts(&outside);
    assert!(
        lost.iter()
            .zip(&target)
            .any(|(got, want)| (got - want).abs() > 0.05 * want),
        "the projected physical shape loses amplitude: {lost:?}"
    );
}
