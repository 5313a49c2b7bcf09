//! Sweep summaries and the friction regularisation: a stepped sweep of black-case-a with
//! set-valued Coulomb friction runs the stick–slip integrator at every speed and predicts
//! with the exact-limit branches; a regularised sweep's summary carries the steady
//! verdicts at the configured `v_ε`, at `v_ε/10` and in the exact limit, each flagged as
//! `rub_steady::three_level_branches` flags it when run here on the same model.

use std::path::{Path, PathBuf};

use crate::common;
use common::rubsim;

fn scratch(name: &str) -> PathBuf {
    common::scratch("sweep-convergence", name)
}

/// black-case-a at μ = 0.3 only, three speeds 0.022, 0.027, 0.032 rad/s (up from a rolling
/// start in the whirl window 0.0207–0.0306, across its upper edge), short settles: seconds in debug.
fn short_case(coulomb: bool) -> String {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(repo.join("configs/black-case-a.toml")).unwrap();
    let grid = text.find("[sweep.grid]").unwrap();
    let mut text = text[..grid]
        .replace("spin_min_rad_per_s = 0.018", "spin_min_rad_per_s = 0.022")
        .replace("spin_max_rad_per_s = 0.036", "spin_max_rad_per_s = 0.032")
        .replace("spin_steps = 46", "spin_steps = 3")
        .replace("up_start_rad_per_s = 0.0216\n", "")
        .replace("settle_min_s = 80.0", "settle_min_s = 20.0")
        .replace("settle_max_s = 400.0", "settle_max_s = 40.0")
        .replace("record_window_s = 50.0", "record_window_s = 20.0");
    if coulomb {
        text = text
            .replace("friction_law = \"tanh\"", "friction_law = \"coulomb\"")
            .replace("slip_scale_m_per_s = 9.0e-4\n", "")
            .replace("method = \"bdf\"", "method = \"automatic\"");
        assert!(!text.contains("slip_scale"));
    }
    assert!(text.contains("spin_steps = 3") && !text.contains("up_start"));
    text
}

fn run_sweep(dir: &Path, config: &str) -> serde_json::Value {
    std::fs::write(dir.join("case.toml"), config).unwrap();
    let out = rubsim(
        &["sweep", "case.toml", "-o", "s.h5", "--json", "--no-figure"],
        dir,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    common::json(&out)
}

#[test]
fn coulomb_sweep_runs_and_predicts_with_the_exact_limit() {
    let dir = scratch("coulomb");
    let summary = run_sweep(&dir, &short_case(true));
    let grid = &summary["grid"][0];
    assert_eq!(grid["steady_prediction"], "predicted", "{grid:#}");
    let levels = grid["predicted_convergence"]["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 1);
    assert_eq!(levels[0]["level"], "exact");
    // Settled whirl sticks: on a stick segment the slip velocity is held at zero by the
    // no-slip constraint, whose drift is stabilised to the integrator's tolerance, so the
    // mean slip ratio is zero to rounding (1e-12 measured). 1e-9 is far below any
    // regularised creep: tanh at v_eps = 9e-4 m/s slips by ~v_eps/(ΩR) ~ 1e-3.
    let map = rub_io::sweep::read_map(&dir.join("s.h5")).unwrap();
    let mut whirls = 0;
    for record in &map.records {
        assert_eq!(record.spin.len(), 3, "every speed completed");
        // System regime code 2: whirl (rub_io::sweep::REGIME_CODES).
        for (idx, regime) in record.regime.iter().enumerate() {
            if *regime == 2.0 {
                whirls += 1;
                let slip = record.contacts[0].slip_ratio[idx];
                assert!(
                    slip.abs() <= 1e-9,
                    "{} rad/s: slip {slip}",
                    record.spin[idx]
                );
                // Whirl in the exact limit: the contact stuck on at least
                // COULOMB_ROLLING_STICK_FRACTION of its samples in contact (the record
                // slips on a sample or two at its switching events).
                let rolling = record.contacts[0].rolling_fraction[idx];
                assert!(
                    (rub_dynamics::COULOMB_ROLLING_STICK_FRACTION..=1.0).contains(&rolling),
                    "{} rad/s: rolling fraction {rolling}",
                    record.spin[idx]
                );
            }
        }
    }
    // 0.022 and 0.027 rad/s lie in the whirl window 0.0207–0.0306: both whirl going up.
    assert!(whirls >= 2, "{whirls} whirl speeds");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn regularised_sweep_summary_carries_three_levels_flagged() {
    let dir = scratch("tanh");
    let config = short_case(false);
    let summary = run_sweep(&dir, &config);
    let convergence = &summary["grid"][0]["predicted_convergence"];
    assert_eq!(convergence["message"], "", "{convergence:#}");

    // The same model and request, traced here independently of the sweep.
    let case = rub_config::sweep::case_at(&config, &[], &[]).unwrap();
    let sweep = case.sweep.clone().unwrap();
    let sweep_case = rub_config::sweep::sweep_case(&case, sweep.slip_reference_spin).unwrap();
    let analytic = &sweep.settings.analytic;
    let mut request = rub_steady::BranchRequest::for_system(
        &sweep_case.system,
        (0.022, 0.032),
        None,
        analytic.whip_precession_points,
        analytic.whip_phase_points,
    )
    .unwrap();
    if let Some(lo) = analytic.min_backward_precession {
        request.precession_range.0 = lo;
    }
    if let Some(hi) = analytic.max_backward_precession {
        request.precession_range.1 = hi;
    }
    // Verdicts match within one speed step, (0.032 − 0.022)/2.
    let step = 0.005;
    let expected = rub_steady::three_level_branches(
        &sweep_case.system,
        &sweep_case.contact_laws,
        &request,
        step,
        None,
    )
    .unwrap();
    let tolerance = convergence["spin_tolerance_rad_per_s"].as_f64().unwrap();
    assert!((tolerance - step).abs() <= 1e-12, "{tolerance}");
    let levels = convergence["levels"].as_array().unwrap();
    let names: Vec<&str> = levels
        .iter()
        .map(|l| l["level"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["configured", "v_eps/10", "exact"]);
    assert_eq!(expected.levels.len(), 3);
    let mut changed = 0;
    for ((level, report), verdicts) in levels.iter().zip(&expected.levels).zip(&expected.verdicts) {
        assert_eq!(level["level"], report.level.name());
        let listed = level["verdicts"].as_array().unwrap();
        assert_eq!(listed.len(), verdicts.len(), "{}", report.level.name());
        for (json, verdict) in listed.iter().zip(verdicts) {
            assert_eq!(json["text"], verdict.describe());
            assert_eq!(json["what"], verdict.what());
            assert_eq!(json["spin_min_rad_per_s"].as_f64(), Some(verdict.spins().0));
            let missing: Vec<String> = expected
                .changes
                .iter()
                .filter(|c| c.level == report.level && &c.verdict == verdict)
                .flat_map(|c| c.missing_at.iter().map(|l| l.name().to_string()))
                .collect();
            assert_eq!(json["changed"], !missing.is_empty());
            let listed_missing: Vec<String> = json["missing_at"]
                .as_array()
                .unwrap()
                .iter()
                .map(|m| m.as_str().unwrap().to_string())
                .collect();
            assert_eq!(listed_missing, missing);
            changed += usize::from(!missing.is_empty());
        }
    }
    assert_eq!(changed, expected.changes.len());
    // Each level has at least the jump-up out of the whirl window.
    for level in levels {
        assert!(level["verdicts"]
            .as_array()
            .unwrap()
            .iter()
            .any(|v| v["what"] == "jump-up"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
