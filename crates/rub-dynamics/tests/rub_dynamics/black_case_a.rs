//! Black's reference case A (physics.md §2.1) integrated with a compliant contact
//! (`k_c = 400 = 100·max(k_r, k_s)`) from a backward rolling contact at each spin's own
//! rolling precession `W = RCl·Ω` (rigid-contact orbit, §2.1): Ω = 0.015 loses contact
//! (rolling there would need the contact to pull), 0.025 settles in whirl, 0.035 in whip.
//! The work done (steps, rejections, RHS calls, LU factorisations) is a reviewed snapshot
//! next to each accuracy check.

use crate::common;

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use common::*;
use rub_dynamics::{
    simulate, ContactAnalysis, ContactRegime, IntegratorOptions, Method, Recorder,
    SimulationReport, SimulationSettings, SolverKind,
};

/// The analysis of the contact and the report of one run.
type Run = (ContactAnalysis, SimulationReport);

/// Runs black-case-a at `spin` with `tanh` friction of `v_ε = slip_fraction·ΩR`; analyses
/// `[0.6 T, T]` (the slowest mode decays as `e^{−ζω t}` with `ζω ≈ 0.01–0.04`, so 0.6 T ≥ 360
/// time units leaves the start-up transient below 1e-3 of itself for T = 600).
///
/// Once per distinct argument set in this binary: tests that check different properties of
/// the same integration (the whip at `v_ε = 1e-3·ΩR`, checked at the band edge and for the
/// slip-scale independence) share it. The runs are deterministic, so a shared run is the same
/// run bit for bit; a test asking for a run another test is computing waits for it.
fn run(
    spin: f64,
    slip_fraction: f64,
    method: Method,
    relative_tolerance: f64,
    end_time: f64,
) -> Run {
    type Key = (u64, u64, String, u64, u64);
    static RUNS: OnceLock<Mutex<HashMap<Key, Arc<OnceLock<Run>>>>> = OnceLock::new();
    let key = (
        spin.to_bits(),
        slip_fraction.to_bits(),
        format!("{method:?}"),
        relative_tolerance.to_bits(),
        end_time.to_bits(),
    );
    let cell = RUNS
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .entry(key)
        .or_default()
        .clone();
    cell.get_or_init(|| {
        let mut model = black_case_a(spin, tanh_friction(slip_fraction, spin));
        let state = black_rolling_state(&model, RADIUS / CLEARANCE * spin);
        let integrator = sampled(
            method,
            relative_tolerance,
            1e-2 * relative_tolerance * CLEARANCE,
            0.05,
        );
        let window = (0.6 * end_time, end_time);
        let (analysis, report) = simulate_window(&mut model, &state, integrator, vec![], window);
        (analysis.contacts[0], report)
    })
    .clone()
}

#[test]
fn below_the_whirl_band_spin_0_015_loses_contact() {
    for method in INTEGRATORS {
        let (contact, report) = run(0.015, 1e-3, method, 1e-8, 400.0);
        assert_eq!(contact.regime, ContactRegime::Open, "{method:?}");
        assert_eq!(contact.contact_fraction, 0.0);
        assert!(
            contact.displacement.max < 0.1 * CLEARANCE,
            "{method:?}: free vibration decays: {:?}",
            contact.displacement
        );
        assert_eq!(report.solver, solver_of(method));
        assert_work!(
            format!("below_the_band_{method:?}"),
            "the work of a free vibration that decays without contact: step control alone",
            report.stats
        );
    }
}

#[test]
fn inside_the_whirl_band_spin_0_025_rolls_at_minus_omega_r_over_d() {
    // v_ε = 1e-4·ΩR: steep friction, clearly stiff once the contact loads; the automatic
    // mode hands over to BDF.
    let (contact, report) = run(0.025, 1e-4, Method::Automatic, 1e-6, 600.0);
    let spin = 0.025;
    let rolling = -spin * RADIUS / contact.displacement.mean;
    assert_eq!(contact.regime, ContactRegime::Rolling);
    assert!(
        ((contact.mean_precession - rolling) / rolling).abs() < 1e-4,
        "ω {} vs −ΩR/|d| {rolling}",
        contact.mean_precession
    );
    assert!(
        contact.slip_ratio.abs() < 1e-4,
        "slip ratio {}",
        contact.slip_ratio
    );
    // The compliant contact makes |d| > C: N/k_c = 0.72/400 = 1.8e-3.
    assert!(
        (contact.displacement.mean - (CLEARANCE + contact.normal_force.mean / CONTACT_STIFFNESS))
            .abs()
            < 1e-6
    );
    // Full spectrum: one backward line at ω, interpolated far below the bin spacing.
    assert!(
        (contact.spectrum_peak.frequency - contact.mean_precession).abs()
            < 0.05 * contact.spectrum_peak.resolution
    );
    assert!((contact.rolling_ratio - 1.0).abs() < 1e-4);
    let reason = report
        .method_reason
        .clone()
        .expect("automatic gives its reason");
    // The rigid-contact orbit starts at |d| = C exactly, without contact force: ρ(J) is the
    // linear part's (1.99) against ω_ref = 1.25, ratio 1.59 < 10, so DP5 starts; as the
    // contact loads, its stiffness test fires within 0.07 units and hands over to BDF.
    assert_eq!(report.solver, SolverKind::Bdf);
    assert!(
        report.switched_at.unwrap() < 0.1,
        "switched at {:?}",
        report.switched_at
    );
    assert!(reason.starts_with("dopri5: stiffness ratio"), "{reason}");
    assert!(reason.contains("stiffness test fired"), "{reason}");
    assert!(reason.ends_with("bdf for the rest"), "{reason}");
    assert_work!(
        "inside_the_band_automatic",
        "the automatic run's work (the estimate's Jacobian, DP5 to the switch, BDF after): \
         the switch point and BDF's Jacobian and LU reuse on a stiff rolling contact",
        report.stats
    );
}

/// The automatic choice on a clearly non-stiff run: black-case-a at
/// Ω = 0.015 released at rest with the rotor at 0.5 C, which never touches (the free
/// vibration decays from 0.5 C). Without contact the Jacobian's spectral radius is the
/// linear part's, `≈ 2` (stator `√(k_s/m_s)` = 2 rad/unit), against `ω_ref = ΩR/C = 0.75`:
/// ratio ≈ 2.7 < 10, so DP5, whose run it then is step for step (its stiffness test never
/// fires), plus the one Jacobian of the estimate; DP5 needs fewer RHS calls than BDF's
/// RHS calls alone, and no LU.
#[test]
fn a_free_vibration_without_contact_runs_dp5_under_the_automatic_mode() {
    let spin = 0.015;
    let mut model = black_case_a(spin, tanh_friction(1e-3, spin));
    let state = model
        .state_from_physical(&[0.5 * CLEARANCE, 0.0, 0.0, 0.0], &[0.0; 4])
        .unwrap();
    let run_with = |model: &mut rub_dynamics::EquationsOfMotion, method| {
        let settings = run_to(100.0, sampled(method, 1e-8, 1e-10 * CLEARANCE, 0.05));
        let mut recorder = Recorder::new(1, vec![]);
        let report = simulate(model, &state, &settings, &mut recorder).unwrap();
        let max_d = recorder.contacts[0]
            .iter()
            .map(|c| c.displacement.norm())
            .fold(0.0, f64::max);
        (report, max_d)
    };
    let (automatic, max_d) = run_with(&mut model, Method::Automatic);
    assert!(max_d < CLEARANCE, "never touches: max |d| = {max_d}");
    assert_eq!(automatic.stats.events, 0);
    let reason = automatic
        .method_reason
        .clone()
        .expect("automatic gives its reason");
    assert!(reason.starts_with("dopri5: stiffness ratio"), "{reason}");
    let ratio: f64 = reason
        .split(" = ")
        .last()
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .expect("the ratio is in the reason");
    assert!((1.0..10.0).contains(&ratio), "{reason}");
    assert_eq!(automatic.solver, SolverKind::DormandPrince);
    assert_eq!(automatic.switched_at, None);
    let (dopri, _) = run_with(&mut model, Method::DormandPrince);
    assert_eq!(dopri.method_reason, None);
    assert_eq!(automatic.final_state, dopri.final_state);
    assert_eq!(automatic.stats.steps, dopri.stats.steps);
    assert_eq!(automatic.stats.rhs_calls, dopri.stats.rhs_calls);
    assert_eq!(automatic.stats.jacobian_calls, 1);
    assert_eq!(dopri.stats.jacobian_calls, 0);
    let (bdf, _) = run_with(&mut model, Method::Bdf);
    // DP5 takes fewer steps than BDF (a BDF step costs ≈ 1.6 DP5 steps, rub-ode's
    // `AUTOMATIC_BDF_STEP_WEIGHT`; scripts/method_choice.py measures this run at 1.6× the
    // instructions with BDF, whose error is 103 rtol against DP5's 2).
    assert!(
        dopri.stats.steps < bdf.stats.steps,
        "dopri5 {:?} vs bdf {:?}",
        dopri.stats,
        bdf.stats
    );
    assert_work!(
        "free_vibration_dopri5_and_bdf",
        "DP5's and BDF's work on a non-stiff run, the comparison the automatic choice weighs",
        [dopri.stats, bdf.stats]
    );
}

#[test]
fn whirl_converges_linearly_as_the_slip_scale_shrinks() {
    // With tanh friction the rolling contact creeps at v = v_ε atanh(F_t/(μN)), so the
    // rolling error ω + ΩR/|d| is proportional to v_ε.
    let spin = 0.025;
    for method in INTEGRATORS {
        let mut errors = Vec::new();
        let mut work = Vec::new();
        for slip_fraction in [1e-2, 1e-3, 1e-4] {
            let (contact, report) = run(spin, slip_fraction, method, 1e-8, 600.0);
            errors.push(contact.rolling_error);
            work.push(report.stats);
            // physics.md §4: rolling is decided by the friction cone, so the label holds
            // for every v_ε, also at 1e-2·ΩR where the creep (2.4e-3) is above the old
            // slip-ratio threshold of 1e-3 that called this orbit whip.
            assert_eq!(
                contact.regime,
                ContactRegime::Rolling,
                "{method:?}: v_ε = {slip_fraction}·ΩR"
            );
        }
        for (idx, bound) in [1e-2, 1e-3, 1e-4].iter().enumerate() {
            assert!(errors[idx] < 0.5 * bound, "{method:?}: errors {errors:?}");
        }
        for pair in errors.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!(
                (9.0..11.0).contains(&ratio),
                "{method:?}: error ratio {ratio} ({errors:?})"
            );
        }
        // Cost of the explicit method grows with the friction slope μN/v_ε (×4.5 from 1e-3
        // to 1e-4: stability-limited); RODAS4's only ×2.3 (accuracy-limited, L-stable), so
        // at 1e-4 it takes half DP5's steps, at 1e-2 and 1e-3 more (order 4 against 5).
        assert_work!(
            format!("whirl_slip_scales_{method:?}"),
            "the work at v_ε = 1e-2, 1e-3, 1e-4·ΩR: how each method's cost grows with the \
             friction slope",
            work
        );
    }
}

#[test]
fn above_the_whirl_band_spin_0_035_whips_at_the_band_edge() {
    let spin = 0.035;
    for method in INTEGRATORS {
        let (contact, report) = run(spin, 1e-3, method, 1e-8, 600.0);
        let backward = -contact.mean_precession;
        assert_eq!(contact.regime, ContactRegime::SlippingForward, "{method:?}");
        assert!(
            ((backward - WHIP_ROOT) / WHIP_ROOT).abs() < 1e-2,
            "{method:?}: |ω| {backward} vs {WHIP_ROOT}"
        );
        // s = 1 − W|d|/(ΩR) exactly by definition of v on a near-circular orbit …
        let compliant = 1.0 - backward * contact.displacement.mean / (spin * RADIUS);
        assert!(
            (contact.slip_ratio - compliant).abs() < 1e-3,
            "{method:?}: s {} vs {compliant}",
            contact.slip_ratio
        );
        // … and near the rigid-contact 1 − W/(RCl·Ω) = 0.136; the compliance (|d| = 1.011 C)
        // lowers it by about W(|d| − C)/(ΩR) = 0.01.
        let rigid = 1.0 - WHIP_ROOT / (RADIUS / CLEARANCE * spin);
        assert!(
            (contact.slip_ratio - rigid).abs() < 0.012,
            "{method:?}: s {} vs rigid {rigid}",
            contact.slip_ratio
        );
        assert!(contact.rolling_ratio < 0.9);
        assert!((contact.spectrum_peak.frequency + backward).abs() < 0.01 * backward);
        assert_eq!(report.solver, solver_of(method));
        assert_eq!(report.stats.events, 6, "{method:?}: contact events");
        assert_work!(
            format!("above_the_band_{method:?}"),
            "the work of a whip orbit with contact events: step control and event location",
            report.stats
        );
    }
}

#[test]
fn whip_frequency_is_independent_of_the_slip_scale() {
    // In whip the slip (≈ 0.24 ΩR) is far above v_ε, so tanh is saturated and ω converges
    // as v_ε → 0 much faster than in whirl.
    let spin = 0.035;
    for method in INTEGRATORS {
        let (coarse, _) = run(spin, 1e-2, method, 1e-8, 600.0);
        let (fine, _) = run(spin, 1e-3, method, 1e-8, 600.0);
        assert_eq!(coarse.regime, ContactRegime::SlippingForward, "{method:?}");
        let change = ((coarse.mean_precession - fine.mean_precession) / fine.mean_precession).abs();
        assert!(
            change < 1e-3,
            "{method:?}: ω {} → {} ({change:e})",
            coarse.mean_precession,
            fine.mean_precession
        );
    }
}

#[test]
fn the_analytic_whip_root_is_the_root_of_p() {
    // Guards the constants above: the band edge 1.51169 solves P(W) = 0 (physics.md §2.1).
    let root = bisect(1.4, 1.58, black_polynomial);
    assert!((root - WHIP_ROOT).abs() < 1e-5, "{root}");
    let lower = bisect(0.9, 1.2, black_polynomial);
    assert!((lower - LOWER_ROOT).abs() < 1e-5, "{lower}");
}

/// RADAU5 at rtol 1e-6 against Dormand–Prince at rtol 1e-8 (the run the other tests of this
/// file share) in whirl (Ω = 0.025) and whip (Ω = 0.035), `v_ε = 1e-3·ΩR`: the same regime,
/// and mean normal force, mean precession and mean orbit radius within 1e-4 relative. Both
/// settle on the same attracting orbit, on which errors do not accumulate: each mean is
/// off by a few local errors, a few `rtol` of RADAU5 (1e-6) and 100× less of DP5; 1e-4 is
/// 100 rtol.
#[test]
fn radau5_matches_a_tight_dp5_in_whirl_and_whip() {
    for spin in [0.025, 0.035] {
        let (reference, _) = run(spin, 1e-3, Method::DormandPrince, 1e-8, 600.0);
        let (radau, report) = run(spin, 1e-3, Method::Radau, 1e-6, 600.0);
        assert_eq!(report.solver, SolverKind::Radau);
        assert_eq!(radau.regime, reference.regime, "Ω = {spin}");
        let pairs = [
            ("N", radau.normal_force.mean, reference.normal_force.mean),
            ("ω", radau.mean_precession, reference.mean_precession),
            ("|d|", radau.displacement.mean, reference.displacement.mean),
        ];
        for (what, value, exact) in pairs {
            let relative = ((value - exact) / exact).abs();
            eprintln!(
                "Ω = {spin}: {what} {value} vs {exact}: {relative:.2e}; {:?}",
                report.stats
            );
            assert!(relative < 1e-4, "Ω = {spin}: {what} {value} vs {exact}");
        }
    }
}

/// The automatic choice on a loaded whirl start (the rigid-contact orbit of Ω = 0.025
/// scaled by 1.002, so the contact carries k_c·0.002 C = 0.8, about its settled force):
/// the contact makes the start stiff (ρ(J)/ω_ref = 22.7 ≥ 10), and the light-damping test
/// finds no oscillatory mode at or above 50 ω_ref = 62.5 rad/s (the contact mode is at
/// ≈ 28 rad/s), so RADAU5 is not taken and the BDF/DP5 trial decides
/// alone: the solver that ran is the winner the trial's sentence names.
#[test]
fn a_loaded_whirl_start_keeps_the_trial_s_choice() {
    let spin = 0.025;
    let mut model = black_case_a(spin, tanh_friction(1e-3, spin));
    let state: Vec<f64> = black_rolling_state(&model, RADIUS / CLEARANCE * spin)
        .iter()
        .map(|value| 1.002 * value)
        .collect();
    let settings = SimulationSettings {
        start_time: 0.0,
        end_time: 20.0,
        integrator: IntegratorOptions {
            method: Method::Automatic,
            relative_tolerance: 1e-8,
            absolute_tolerance: 1e-10,
            ..IntegratorOptions::default()
        },
    };
    let mut recorder = Recorder::new(1, vec![]);
    let report = simulate(&mut model, &state, &settings, &mut recorder).unwrap();
    let reason = report.method_reason.expect("automatic gives its reason");
    assert!(
        reason.contains("no oscillatory mode at or above 50 ω_ref; trial to t ="),
        "{reason}"
    );
    // The reason's numbers: `ρ(J)/ω_ref = a/b rad/s = r >= 10` and the trial's
    // `bdf N steps × 2 >= dopri5 M steps` (DP5 kept) or `< dopri5` (BDF kept).
    let number_after = |marker: &str| -> f64 {
        let rest = reason
            .split(marker)
            .nth(1)
            .unwrap_or_else(|| panic!("{marker}: {reason}"));
        let word = rest.split_whitespace().next().unwrap_or("");
        word.parse()
            .unwrap_or_else(|_| panic!("{marker} {word}: {reason}"))
    };
    let ratio = number_after("rad/s = ");
    assert!((10.0..50.0).contains(&ratio), "ratio {ratio}: {reason}");
    let bdf = number_after("trial to t = 1.0000e0 s: bdf ");
    let dopri = number_after("dopri5 ");
    // The trial's rule: DP5 unless it takes at least twice BDF's steps.
    let (winner, name) = if 2.0 * bdf >= dopri {
        (SolverKind::DormandPrince, "dopri5")
    } else {
        (SolverKind::Bdf, "bdf")
    };
    assert_eq!(report.solver, winner, "{reason}");
    assert!(
        reason.starts_with(&format!("{name}: stiffness ratio")),
        "{reason}"
    );
}
