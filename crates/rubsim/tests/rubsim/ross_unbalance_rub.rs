//! The unbalance-driven partial rub of an imported ROSS rotor
//! (`configs/ross-unbalance-rub.toml`: ROSS's `rotor_example_with_damping()`, anisotropic
//! bearings, a rubbing seal and an unbalance), swept up and down: the jumps the
//! synchronous periodic orbits predict (`rubsim sweep`'s steady prediction, method
//! "periodic orbits by shooting") lie within one speed step of the simulated ones, each
//! direction's largest step of the settled mean `|d|` (docs/analytic.md, "Unbalance-driven
//! partial rub of a ROSS rotor"). Slow: behind `#[ignore]` (`scripts/test-slow.sh`).

use std::path::Path;

use crate::common;

use common::{json, rubsim, scratch};

/// A step of the settled amplitude counts as a jump when the mean `|d|` changes by more
/// than this share of the larger of the two: away from a jump, neighbouring speeds
/// 5 rad/s apart change it by less (the response grows smoothly into the rub, and the
/// contact caps it near the clearance), while a fold throws the orbit between the
/// rubbing branch (`|d| ≳ C`) and the free response (`|d| ≈ 0.3 C` at the jump).
const JUMP_SHARE: f64 = 0.3;

#[test]
#[ignore = "slow: a 17-speed up-down sweep of a flexible ROSS rotor with its periodic orbits"]
fn predicted_jumps_of_the_ross_partial_rub_lie_within_one_speed_step_of_the_simulated() {
    let dir = scratch("ross-unbalance-rub", "sweep");
    let config =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/ross-unbalance-rub.toml");
    let out = rubsim(
        &[
            "sweep",
            config.to_str().unwrap(),
            "-o",
            "s.h5",
            "--json",
            "--no-figure",
        ],
        &dir,
    );
    let summary = json(&out);
    let grid = &summary["grid"][0];
    assert_eq!(
        grid["steady_method"], "periodic orbits by shooting",
        "{grid}"
    );
    // The config's speed step: 160–240 rad/s in 17 speeds.
    let step = 5.0;
    for (direction, predicted) in [("up", "predicted_jump_up"), ("down", "predicted_jump_down")] {
        let simulated = grid["largest_amplitude_step"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["direction"] == direction)
            .unwrap_or_else(|| panic!("no {direction} sweep: {grid}"));
        let change = simulated["relative_change"].as_f64().unwrap();
        assert!(
            change.abs() > JUMP_SHARE,
            "{direction}: no jump in the sweep: {simulated}"
        );
        let midpoint = simulated["midpoint_rad_per_s"].as_f64().unwrap();
        let nearest = grid[predicted]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["spin_rad_per_s"].as_f64().unwrap())
            .min_by(|a, b| (a - midpoint).abs().total_cmp(&(b - midpoint).abs()))
            .unwrap_or_else(|| panic!("{direction}: no predicted jump: {grid}"));
        // The midpoint is within half a step of the simulated jump; one step is the bound
        // the issue asks for.
        assert!(
            (nearest - midpoint).abs() <= step,
            "{direction}: predicted {nearest} against simulated {midpoint} rad/s"
        );
    }
}
