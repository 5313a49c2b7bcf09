//! The steady branches' predicted jumps against simulated sweeps: black-case-a
//! against the main job's sweep (the golden summary `tests/data/golden/black-case-a-sweep.json`,
//! 3 μ, 4e-4 rad/s steps; pedigree in tests/data/README.md), and the centred two-bushing
//! study rotor (`configs/study/tb-centred.toml`) against its own stepped sweep, run here on
//! the lower half of its speed range (4–9 rad/s, the study's 0.25 rad/s steps, settling and
//! default start imperfection), which holds its jumps. "Within one speed step": a
//! simulated jump is known to lie between its last and first speed of the new regime, so
//! a prediction within one step of the midpoint is as close as the sweep can tell. The
//! predictions are traced here, not read from the golden file.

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
fn centred_two_bushing_predicted_jumps_fall_within_one_step_of_its_stepped_sweep() {
    // configs/study/tb-centred.toml cut to 4–9 rad/s with its 0.25 rad/s step (21 speeds up,
    // then down from 9): the sweep leaves whirl rising and re-enters it falling in that
    // range, with the default start imperfection (1e-6 rad, physics.md §4.1) that lets the
    // unstable cylindrical whirl of the configured v_ε go (docs/jumps.md).
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/study/tb-centred.toml"),
    )
    .unwrap();
    let cut: String = source
        .lines()
        .map(|line| match line.split(" = ").next() {
            Some("spin_max_rad_per_s") => "spin_max_rad_per_s = 9.0".to_string(),
            Some("spin_steps") => "spin_steps = 21".to_string(),
            _ => line.to_string(),
        })
        .map(|line| line + "\n")
        .collect();
    assert!(cut.contains("spin_min_rad_per_s = 4.0\n") && cut.contains("spin_steps = 21\n"));
    assert!(
        !cut.contains("start_imperfection"),
        "the default imperfection"
    );
    let step = (9.0 - 4.0) / 20.0;
    let dir = crate::common::scratch("steady-prediction", "tb-centred");
    std::fs::write(dir.join("case.toml"), &cut).unwrap();
    let summary = crate::common::json(&crate::common::rubsim(
        &[
            "sweep",
            "case.toml",
            "-o",
            "s.h5",
            "--json",
            "--quiet",
            "--no-figure",
        ],
        &dir,
    ));
    let row = &summary["grid"][0];
    let up = row["jump_up_rad_per_s"].as_f64().unwrap_or(f64::NAN);
    let down = row["jump_down_rad_per_s"].as_f64().unwrap_or(f64::NAN);
    assert!(up.is_finite() && down.is_finite(), "{row}");
    let (jump_up, jump_down) = predicted(&cut, &[]);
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
