//! The two-bushing rigid rotor of Childs & Kumar (physics.md §2.2): the exact
//! single-contact reductions with the CG centred, an overhung CG, whip solutions
//! against an independent brute-force scan, unequal `R/C` and mixed solutions.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use num_complex::Complex64;
use rub_analytic::reference::TwoBushingRotor;
use rub_analytic::{
    mixed_solutions, whip_solutions, whirl_point, whirl_scan, ContactLaw, EdgeCause, MixedRequest,
    RubModel, SingleContact, WhipRequest, WhipSpin, WhirlOutcome, WhirlRequest, WhirlScan,
};

fn model_of(rotor: &TwoBushingRotor) -> RubModel {
    RubModel::new(&rotor.system().unwrap(), ContactLaw::Rigid).unwrap()
}

fn scan(model: &RubModel, phases: [f64; 2], min: f64, max: f64, points: usize) -> WhirlScan {
    match whirl_scan(
        model,
        &WhirlRequest {
            min_backward_precession: min,
            max_backward_precession: max,
            points,
            phases: phases.to_vec(),
        },
    )
    .unwrap()
    {
        WhirlOutcome::Solved(scan) => scan,
        other => panic!("expected a whirl scan, got {other:?}"),
    }
}

/// Forces and band edges of one phase case against a single-contact reduction.
fn assert_matches_reduction(scan: &WhirlScan, reduction: &SingleContact) {
    // Forces: the general 4×4 receptance and 4×4 real contact solve against Black's
    // scalar formula. Both are exact; rounding in a 4×4 complex LU of entries spanning
    // k = 1e5 to m W² ~ 1e-3..1e6 costs ~1e-13 relative: assert 1e-9 relative.
    for (point_idx, w) in scan.backward_precession.iter().enumerate() {
        let (normal, friction) = reduction.whirl_forces(*w);
        let scale = normal.abs().max(friction.abs());
        for contact_idx in 0..2 {
            assert!(
                (scan.normal_force[contact_idx][point_idx] - normal).abs() <= 1e-9 * scale,
                "W = {w}: N {} vs {normal}",
                scan.normal_force[contact_idx][point_idx]
            );
            assert!((scan.friction_force[contact_idx][point_idx] - friction).abs() <= 1e-9 * scale);
        }
    }
    // Edges: Brent on the margin (1e-13) against Newton-polished roots of P: 1e-9 relative.
    let roots = reduction.positive_roots();
    let edges: Vec<f64> = scan
        .bands
        .iter()
        .flat_map(|band| [band.lower, band.upper])
        .filter(|edge| edge.cause != EdgeCause::ScanLimit)
        .map(|edge| edge.backward_precession)
        .collect();
    assert_eq!(edges.len(), roots.len(), "edges {edges:?} roots {roots:?}");
    for (edge, root) in edges.iter().zip(&roots) {
        assert!(
            (edge - root).abs() <= 1e-9 * root,
            "edge {edge} vs root {root}"
        );
    }
}

#[test]
fn centred_cg_in_phase_and_out_of_phase_equal_the_exact_reductions() {
    let rotor = TwoBushingRotor::centred_example();
    let model = model_of(&rotor);
    let in_phase = scan(&model, [0.0, 0.0], 1.0, 1000.0, 2000);
    assert_matches_reduction(&in_phase, &rotor.in_phase_reduction());
    // Free rotor: the in-phase band starts at the scan start and ends below the pinned bounce.
    assert_eq!(in_phase.bands[0].lower.cause, EdgeCause::ScanLimit);
    let bounce =
        (2.0 * rotor.supports[0].stiffness / (rotor.rotor_mass + rotor.housing_mass)).sqrt();
    assert!(in_phase.bands[0].upper.backward_precession < bounce);

    let out_of_phase = scan(&model, [0.0, PI], 1.0, 1000.0, 2000);
    assert_matches_reduction(&out_of_phase, &rotor.out_of_phase_reduction());
    // Spin windows: Ω = W·C/R exactly.
    for band in in_phase.bands.iter().chain(&out_of_phase.bands) {
        assert!(
            (band.upper.spin - band.upper.backward_precession * rotor.clearance / rotor.radius)
                .abs()
                < 1e-12 * band.upper.spin
        );
    }
    // Work done: 2000 grid solves plus Brent refinements (≈ 10–40 per finite edge).
    // Work done: one solve per grid point plus Brent on each of the 2 finite edges
    // (measured 11 in all; Brent on a smooth margin needs ~5–10 steps per edge).
    assert!(
        in_phase.receptance_evaluations >= 2002 && in_phase.receptance_evaluations <= 2000 + 2 * 20
    );
}

#[test]
fn overhung_cg_has_no_in_phase_whirl() {
    // CG half a span beyond bushing 2 (s_g = 0.15 m, bushings at 0 and 0.1 m).
    let mut rotor = TwoBushingRotor::centred_example();
    rotor.rotor_cg_station = 0.15;
    let model = model_of(&rotor);
    // What the tool finds: no in-phase whirl anywhere in 1..1000 rad/s (the centred rotor
    // has two bands there), while out-of-phase whirl still starts from low W.
    let in_phase = scan(&model, [0.0, 0.0], 1.0, 1000.0, 2000);
    assert!(in_phase.bands.is_empty(), "{:?}", in_phase.bands);
    let out_of_phase = scan(&model, [0.0, PI], 1.0, 1000.0, 2000);
    assert_eq!(out_of_phase.bands[0].lower.cause, EdgeCause::ScanLimit);
    // Physical reason: in phase the rotor translates without tilting (d_1 = d_2, and at
    // low W the housing barely moves), so the bushing forces must carry the CG's
    // centripetal load with zero moment about the CG: f_1 (a_1 − s_g) + f_2 (a_2 − s_g) = 0.
    // With the CG outside the bushing span both arms have the same sign, so
    // N_1/N_2 = −(s_g − a_2)/(s_g − a_1) = −1/3: bushing 1 would have to pull.
    let low = whirl_point(&model, 1.0, &[0.0, 0.0]).unwrap();
    let ratio = low.forces.normal_force[0] / low.forces.normal_force[1];
    // Corrections are O((W/ω_p)²) ≈ (1/258)² ≈ 1.5e-5 from housing motion: assert 1e-4.
    assert!((ratio + 1.0 / 3.0).abs() < 1e-4, "N_1/N_2 = {ratio}");
    assert!(!low.admissible && low.required_friction.is_infinite());
}

/// Independent evaluation of the reduced whip equations: receptance from rub-model's
/// `dynamic_stiffness` and nalgebra inverses, spin at onset `Ω = W C/R`.
fn brute_force_residuals(
    model: &RubModel,
    rotor: &TwoBushingRotor,
    w: f64,
    phase: f64,
) -> Option<([f64; 2], [f64; 2])> {
    let form = model.form();
    let spin = w * rotor.clearance / rotor.radius;
    let impedance = form.dynamic_stiffness(-w, spin).try_inverse()?;
    let map = form.relative_contact_map().map(|v| Complex64::new(v, 0.0));
    let receptance = &map * impedance * map.transpose();
    let directions = [Complex64::new(1.0, 0.0), Complex64::from_polar(1.0, phase)];
    let displacement = DMatrix::from_fn(2, 1, |row, _| directions[row] * rotor.clearance);
    let forces = receptance.lu().solve(&displacement)?;
    let mut residuals = [0.0; 2];
    let mut normals = [0.0; 2];
    for contact_idx in 0..2 {
        let h = forces[contact_idx] / directions[contact_idx];
        let (normal, friction) = (-h.re, h.im);
        let mu = rotor.friction_coefficient;
        residuals[contact_idx] = (friction + mu * normal) / (h.norm() * (1.0 + mu * mu).sqrt());
        normals[contact_idx] = normal;
    }
    Some((residuals, normals))
}

#[test]
fn whip_solutions_satisfy_their_equations_and_match_a_brute_force_scan() {
    let rotor = TwoBushingRotor::centred_example();
    let model = model_of(&rotor);
    let (min_w, max_w) = (5.0, 600.0);
    let report = whip_solutions(
        &model,
        &WhipRequest {
            min_backward_precession: min_w,
            max_backward_precession: max_w,
            precession_points: 240,
            phase_points: 24,
            spin: WhipSpin::Onset,
        },
    )
    .unwrap();
    // Own equations A f = c with F_j = −μN_j, to 1e-10 of the clearance.
    assert_eq!(report.solutions.len(), 4, "{:?}", report.solutions);
    for solution in &report.solutions {
        assert!(solution.residual <= 1e-10);
        assert!(solution.forces.normal_force.iter().all(|n| *n > 0.0));
        assert!(
            solution.slip_ratio.iter().all(|s| s.abs() < 1e-12),
            "onset: zero slip"
        );
    }
    // By symmetry the whip solutions are in phase or out of phase, at the finite band
    // edges of the two reductions (the whirl-to-whip transition is continuous).
    let mut reduction_roots: Vec<(f64, f64)> = rotor
        .in_phase_reduction()
        .positive_roots()
        .into_iter()
        .map(|w| (w, 0.0))
        .chain(
            rotor
                .out_of_phase_reduction()
                .positive_roots()
                .into_iter()
                .map(|w| (w, PI)),
        )
        .collect();
    reduction_roots.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (solution, (root, phase)) in report.solutions.iter().zip(&reduction_roots) {
        // Newton to 1e-14 on g against Newton on P: 1e-9 relative.
        assert!((solution.forces.backward_precession - root).abs() <= 1e-9 * root);
        let phase_error = (solution.forces.phases[1] - phase).abs();
        assert!(
            phase_error.min(2.0 * PI - phase_error) < 1e-8,
            "{:?}",
            solution.forces.phases
        );
    }
    // Brute force: local minima of max |g_j| on a fine grid, N_j > 0, below 0.05 (a root
    // within half a cell gives |g| ≲ |∇g|·cell ≈ 0.003 here; a pole gives |g| ~ 1).
    let (n_w, n_phase) = (1200, 360);
    let mut values = vec![f64::INFINITY; n_w * n_phase];
    let mut positive = vec![false; n_w * n_phase];
    for w_idx in 0..n_w {
        let w = min_w + (max_w - min_w) * w_idx as f64 / (n_w - 1) as f64;
        for phase_idx in 0..n_phase {
            let phase = 2.0 * PI * phase_idx as f64 / n_phase as f64;
            if let Some((residuals, normals)) = brute_force_residuals(&model, &rotor, w, phase) {
                values[w_idx * n_phase + phase_idx] = residuals[0].abs().max(residuals[1].abs());
                positive[w_idx * n_phase + phase_idx] = normals[0] > 0.0 && normals[1] > 0.0;
            }
        }
    }
    let mut minima = Vec::new();
    for w_idx in 1..n_w - 1 {
        for phase_idx in 0..n_phase {
            let value = values[w_idx * n_phase + phase_idx];
            let mut is_min = positive[w_idx * n_phase + phase_idx] && value < 0.05;
            for dw in [-1i64, 0, 1] {
                for dp in [-1i64, 0, 1] {
                    let other = ((w_idx as i64 + dw) as usize) * n_phase
                        + ((phase_idx as i64 + dp).rem_euclid(n_phase as i64) as usize);
                    if (dw, dp) != (0, 0) && values[other] < value {
                        is_min = false;
                    }
                }
            }
            if is_min {
                let w = min_w + (max_w - min_w) * w_idx as f64 / (n_w - 1) as f64;
                minima.push((w, 2.0 * PI * phase_idx as f64 / n_phase as f64));
            }
        }
    }
    // Every brute-force minimum lies within two grid cells of a solution, and vice versa.
    let cell_w = (max_w - min_w) / (n_w - 1) as f64;
    let cell_phase = 2.0 * PI / n_phase as f64;
    let near = |(w, phase): (f64, f64), (w2, phase2): (f64, f64)| {
        let phase_error = (phase - phase2).abs();
        (w - w2).abs() <= 2.0 * cell_w
            && phase_error.min(2.0 * PI - phase_error) <= 2.0 * cell_phase
    };
    assert_eq!(minima.len(), report.solutions.len(), "{minima:?}");
    for solution in &report.solutions {
        let found = (
            solution.forces.backward_precession,
            solution.forces.phases[1],
        );
        assert!(
            minima.iter().any(|m| near((m.0, m.1), found)),
            "{found:?} not in {minima:?}"
        );
    }
}

#[test]
fn unequal_radius_to_clearance_answers_why_and_still_gives_whip_and_mixed() {
    let rotor = TwoBushingRotor::centred_example();
    let system = rotor.system().unwrap();
    let mut contacts = system.contacts().to_vec();
    contacts[1].clearance = 1.25e-4; // R/C = 80 at bushing 2, 100 at bushing 1
    let form = system.coupled().complex_form().unwrap();
    let model = RubModel::from_form(form, &contacts, ContactLaw::Rigid).unwrap();
    let outcome = whirl_scan(
        &model,
        &WhirlRequest {
            min_backward_precession: 1.0,
            max_backward_precession: 600.0,
            points: 100,
            phases: vec![0.0, 0.0],
        },
    )
    .unwrap();
    match outcome {
        WhirlOutcome::UnequalRadiusToClearance { ratios } => {
            assert!((ratios[0] - 100.0).abs() < 1e-9 && (ratios[1] - 80.0).abs() < 1e-9);
        }
        other => panic!("expected UnequalRadiusToClearance, got {other:?}"),
    }
    let whip = whip_solutions(
        &model,
        &WhipRequest {
            min_backward_precession: 5.0,
            max_backward_precession: 600.0,
            precession_points: 240,
            phase_points: 24,
            spin: WhipSpin::Onset,
        },
    )
    .unwrap();
    assert!(!whip.solutions.is_empty());
    for solution in &whip.solutions {
        assert!(solution.residual <= 1e-10);
        // Onset: the contact with the smaller R/C (bushing 2) sets the spin, Ω = W C_2/R.
        assert!(
            (solution.minimum_spin - solution.forces.backward_precession / 80.0).abs()
                < 1e-12 * solution.minimum_spin
        );
        assert!(solution.slip_ratio[0] > 0.0 && solution.slip_ratio[1].abs() < 1e-12);
    }
    // Mixed: only the contact with the smaller R/C can roll while the other slips forwards.
    for rolling_contact in 0..2 {
        let mixed = mixed_solutions(
            &model,
            &MixedRequest {
                rolling_contact,
                min_backward_precession: 5.0,
                max_backward_precession: 600.0,
                precession_points: 120,
                phase_points: 36,
            },
        )
        .unwrap();
        for solution in mixed.solutions.iter().filter(|s| s.admissible) {
            assert_eq!(rolling_contact, 1);
            let slipping = 1 - rolling_contact;
            assert!(solution.slip_ratio[slipping] > 0.0);
            let contact = &model.contacts()[slipping];
            let ratio =
                solution.forces.friction_force[slipping] / solution.forces.normal_force[slipping];
            assert!((ratio + contact.friction_coefficient).abs() < 1e-9);
        }
        if rolling_contact == 1 {
            assert!(
                !mixed.bands.is_empty(),
                "bushing 2 rolling should have a mixed band"
            );
        }
    }
}
