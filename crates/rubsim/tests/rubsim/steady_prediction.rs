//! The steady branches' predicted jumps against simulated sweeps: black-case-a
//! against the main job's sweep (the golden summary `tests/data/golden/black-case-a-sweep.json`,
//! 3 μ, 4e-4 rad/s steps; pedigree in tests/data/README.md), and the centred two-bushing
//! study rotor (`configs/study/tb-centred.toml`) against its study sweep (docs/study.md §1,
//! made by `scripts/study.sh`: 0.25 rad/s steps, too slow for a test). "Within one speed
//! step": a simulated jump is known to lie between its last and first speed of the new
//! regime, so a prediction within one step of the midpoint is as close as the sweep can
//! tell. The predictions are traced here, not read from the golden file.

use std::path::Path;

use serde_json::Value;

/// The predicted jumps of the case's sweep (the sweep's own contact laws, as
/// `rubsim sweep` traces them): `(jump-ups, jump-downs)` in rad/s.
fn predicted(source: &str, grid: &[(&str, f64)]) -> (Vec<f64>, Vec<f64>) {
    let names: Vec<String> = grid.iter().map(|(n, _)| n.to_string()).collect();
    let values: Vec<f64> = grid.iter().map(|(_, v)| *v).collect();
    let case = rub_config::sweep::case_at(source, &names, &values).unwrap();
    let config = case.sweep.clone().unwrap();
    let sweep_case = rub_config::sweep::sweep_case(&case, config.slip_reference_spin).unwrap();
    let (report, _) = rub_sweep::steady::trace_for_sweep(&sweep_case, &config.settings)
        .unwrap_or_else(|outcome| panic!("{outcome:?}"));
    let prediction = rub_sweep::steady::prediction(&report, &config.settings);
    (
        prediction.jump_up.iter().map(|j| j.spin).collect(),
        prediction.jump_down.iter().map(|j| j.spin).collect(),
    )
}

fn nearest(predictions: &[f64], simulated: f64) -> f64 {
    predictions
        .iter()
        .copied()
        .min_by(|a, b| (a - simulated).abs().total_cmp(&(b - simulated).abs()))
        .unwrap_or(f64::NAN)
}

#[test]
fn black_case_a_predicted_jumps_fall_within_one_step_of_the_main_jobs_sweep() {
    let golden: Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../tests/data/golden/black-case-a-sweep.json"),
        )
        .unwrap(),
    )
    .unwrap();
    // configs/black-case-a.toml: 46 speeds over 0.018–0.036 rad/s.
    let step = (0.036 - 0.018) / 45.0;
    let grid = golden["grid"].as_array().unwrap();
    assert_eq!(grid.len(), 3);
    for row in grid {
        let mu = row["axis_values"][0].as_f64().unwrap();
        let up = row["jump_up_rad_per_s"].as_f64().unwrap();
        let down = row["jump_down_rad_per_s"].as_f64().unwrap();
        let (jump_up, jump_down) = predicted(
            rub_config::DEFAULT_CASE,
            &[("contacts[*].friction_coefficient", mu)],
        );
        let (p_up, p_down) = (nearest(&jump_up, up), nearest(&jump_down, down));
        assert!(
            (p_up - up).abs() <= step,
            "μ = {mu}: predicted jump-up {p_up} vs simulated {up} (step {step})"
        );
        assert!(
            (p_down - down).abs() <= step,
            "μ = {mu}: predicted jump-down {p_down} vs simulated {down} (step {step})"
        );
    }
}

#[test]
fn centred_two_bushing_predicted_jumps_fall_within_one_step_of_the_study_sweep() {
    // docs/study.md §1, tb-centred row (scripts/study.sh, 41 speeds over 4–14 rad/s):
    // jump-up 8.375 (8.25 whirl / 8.5 whip), jump-down 7.375 (7.5 whip / 7.25 whirl).
    let (step, up, down) = (0.25, 8.375, 7.375);
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/study/tb-centred.toml"),
    )
    .unwrap();
    let (jump_up, jump_down) = predicted(&source, &[]);
    let (p_up, p_down) = (nearest(&jump_up, up), nearest(&jump_down, down));
    assert!(
        (p_up - up).abs() <= step,
        "predicted jump-ups {jump_up:?} vs simulated {up}"
    );
    assert!(
        (p_down - down).abs() <= step,
        "predicted jump-downs {jump_down:?} vs simulated {down}"
    );
}
