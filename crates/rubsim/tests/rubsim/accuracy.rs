//! `[simulate] accuracy` (docs/config.md "Tolerances"): a config that asks for an accuracy
//! of its answers resolves to the documented relative tolerance, records it with the run
//! and in the resolved config, and on black-case-a (whirl and whip, the config's settled
//! 600-unit runs) the answers at that tolerance are within the accuracy of a tight
//! reference: Dormand–Prince 5(4) at rtol 1e-10.

use std::path::{Path, PathBuf};

use crate::common;

fn black_case_a() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap()
}

/// black-case-a at `spin` with its `method` line replaced by `lines` (the `[simulate]`
/// keys under test).
fn config(spin: f64, lines: &str) -> String {
    let text = black_case_a();
    assert!(text.contains("spin_rad_per_s = 0.025\n") && text.contains("method = \"bdf\"\n"));
    text.replace(
        "spin_rad_per_s = 0.025\n",
        &format!("spin_rad_per_s = {spin}\n"),
    )
    .replace("method = \"bdf\"\n", &format!("{lines}\n"))
}

/// The documented rule (docs/config.md "Tolerances"), written out here rather than taken
/// from rub-config: `rtol = (accuracy / (3 × gain))^(1/order)` per method, at most 1e-3.
fn documented_rtol(method: &str, accuracy: f64) -> f64 {
    let (gain, order) = match method {
        "bdf" | "automatic" => (35.0, 1.0),
        "radau5" | "rodas4" => (5.0, 1.0),
        "explicit" => (20.0, 1.0),
        "generalized-alpha" => (14.0, 2.0 / 3.0),
        other => panic!("no documented rule for {other}"),
    };
    (accuracy / (3.0 * gain)).powf(1.0 / order).min(1e-3)
}

fn case_of(text: &str) -> rub_config::Case {
    rub_config::parse_case(text).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn accuracy_resolves_to_the_documented_relative_tolerance() {
    for method in [
        "bdf",
        "radau5",
        "rodas4",
        "explicit",
        "automatic",
        "generalized-alpha",
    ] {
        for accuracy in [1e-5, 5e-3, 1e-2] {
            let case = case_of(&config(
                0.025,
                &format!("method = \"{method}\"\naccuracy = {accuracy:e}"),
            ));
            let settings = case.simulate.unwrap();
            let expected = documented_rtol(method, accuracy);
            // The same expression evaluated in another order: a few ulps apart at most.
            assert!(
                (settings.relative_tolerance - expected).abs() <= 1e-14 * expected,
                "{method} at {accuracy:e}: {} against {expected:e}",
                settings.relative_tolerance
            );
            assert_eq!(settings.accuracy, Some(accuracy));
            assert!(
                settings
                    .tolerance_rule
                    .starts_with(&format!("accuracy = {accuracy:e}")),
                "{}",
                settings.tolerance_rule
            );
        }
    }
}

#[test]
fn relative_tolerance_overrides_accuracy_and_the_default_stays() {
    let both = case_of(&config(
        0.025,
        "method = \"bdf\"\naccuracy = 1e-3\nrelative_tolerance = 1e-9",
    ))
    .simulate
    .unwrap();
    assert_eq!(both.relative_tolerance, 1e-9);
    assert_eq!(
        both.tolerance_rule,
        "relative_tolerance = 1e-9 given: it overrides accuracy = 1e-3"
    );
    let neither = case_of(&config(0.025, "method = \"bdf\""))
        .simulate
        .unwrap();
    assert_eq!(neither.relative_tolerance, 1e-8);
    assert_eq!(neither.accuracy, None);
}

#[test]
fn accuracy_outside_its_range_is_refused_with_the_key() {
    for (value, shown) in [("0.05", "0.05"), ("1e-6", "1e-6"), ("nan", "NaN")] {
        let error = rub_config::parse_case(&config(0.025, &format!("accuracy = {value}")))
            .err()
            .unwrap_or_else(|| panic!("accuracy = {value} accepted"));
        let expected = if shown == "NaN" {
            "simulate.accuracy = NaN: must be finite".to_string()
        } else {
            format!("simulate.accuracy = {shown}: must be in [1e-5, 0.01]")
        };
        assert_eq!(error.to_string(), expected);
    }
}

#[test]
fn the_resolved_tolerances_are_recorded_with_the_run_and_in_the_resolved_config() {
    let accuracy = 2e-3;
    let text = config(0.025, &format!("method = \"bdf\"\naccuracy = {accuracy:e}"));
    let case = case_of(&text);
    let rtol = documented_rtol("bdf", accuracy);
    // black-case-a: C = 1, so the default absolute tolerance is 1e-2 × rtol.
    let atol = 1e-2 * rtol;
    let again = case_of(&rub_config::resolved_toml(&case)).simulate.unwrap();
    assert_eq!(
        again.relative_tolerance,
        case.simulate.unwrap().relative_tolerance
    );
    assert!((again.absolute_tolerance.unwrap() - atol).abs() <= 1e-14 * atol);
    let dir = common::scratch("accuracy", "recorded");
    let short = text
        .replace("duration_s = 600.0", "duration_s = 20.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 10.0");
    std::fs::write(dir.join("case.toml"), short).unwrap();
    let summary = common::json(&common::rubsim(
        &[
            "simulate",
            "case.toml",
            "-o",
            "run.h5",
            "--json",
            "--no-figure",
        ],
        &dir,
    ));
    let resolved = &summary["resolved"];
    let close = |value: f64, expected: f64| (value - expected).abs() <= 1e-14 * expected;
    assert!(close(
        resolved["relative_tolerance"].as_f64().unwrap(),
        rtol
    ));
    assert!(close(
        resolved["absolute_tolerance_m"].as_f64().unwrap(),
        atol
    ));
    assert_eq!(resolved["accuracy"].as_f64(), Some(accuracy));
    assert!(summary["tolerance_rule"]
        .as_str()
        .unwrap()
        .starts_with("accuracy = 2e-3: relative_tolerance = accuracy / (3 x 35)"));
}

/// Mean normal force, mean precession and mean orbit radius of the (one) contact over
/// the analysis window of `rubsim simulate` on `text`.
fn answers(dir: &Path, name: &str, text: &str) -> [f64; 3] {
    let path: PathBuf = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let summary = common::json(&common::rubsim(
        &[
            "simulate",
            path.to_str().unwrap(),
            "-o",
            &format!("{name}.h5"),
            "--json",
            "--no-figure",
        ],
        dir,
    ));
    let contact = &summary["contacts"][0];
    [
        contact["mean_normal_force_n"].as_f64().unwrap(),
        contact["mean_precession_rad_per_s"].as_f64().unwrap(),
        contact["mean_displacement_m"].as_f64().unwrap(),
    ]
}

/// For each method and accuracy, the answers at the resolved tolerance against DP5 at
/// rtol 1e-10 (whose own error, ~1e-9 relative by its convergence on this case,
/// docs/validation.md "Accuracy rule", is negligible beside the smallest accuracy tested,
/// 1e-4): each relative difference must be within the accuracy asked for — the claim
/// itself, with no further margin.
fn answers_within_accuracy(regime: &str, spin: f64, runs: &[(&str, f64)]) {
    let dir = common::scratch("accuracy", regime);
    let reference = answers(
        &dir,
        "reference",
        &config(spin, "method = \"explicit\"\nrelative_tolerance = 1e-10"),
    );
    assert!(reference[0] > 0.0, "{regime}: the reference does not touch");
    for &(method, accuracy) in runs {
        let got = answers(
            &dir,
            &format!("{method}-{accuracy:e}"),
            &config(
                spin,
                &format!("method = \"{method}\"\naccuracy = {accuracy:e}"),
            ),
        );
        for (k, quantity) in ["mean N", "mean precession", "mean orbit radius"]
            .iter()
            .enumerate()
        {
            let error = ((got[k] - reference[k]) / reference[k]).abs();
            assert!(
                error <= accuracy,
                "{regime}, {method} at accuracy {accuracy:e}: {quantity} {} against {} \
                 (error {error:.2e})",
                got[k],
                reference[k]
            );
        }
    }
}

/// The methods whose rule black-case-a's data set (docs/validation.md "Accuracy rule"),
/// across the accuracy range.
const RUNS: [(&str, f64); 9] = [
    ("bdf", 1e-2),
    ("bdf", 1e-3),
    ("bdf", 1e-4),
    ("automatic", 1e-2),
    ("automatic", 1e-4),
    ("radau5", 1e-2),
    ("radau5", 1e-4),
    ("explicit", 1e-3),
    ("generalized-alpha", 1e-2),
];

#[test]
fn answers_at_the_resolved_tolerance_are_within_the_accuracy_in_whirl() {
    answers_within_accuracy("whirl", 0.025, &RUNS);
}

#[test]
fn answers_at_the_resolved_tolerance_are_within_the_accuracy_in_whip() {
    answers_within_accuracy("whip", 0.035, &RUNS);
}
