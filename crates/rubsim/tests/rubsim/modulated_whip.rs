//! Modulated whip is a regime (physics.md §4): black-case-a (μ = 0.3) at 0.035 rad/s,
//! above its whirl window, whips with a swinging precession and sticks for part of each
//! swing. `rubsim simulate` names it `modulated whip` and reports the precession range
//! and the rolling fraction (`--json`, HDF5), against the numbers an independent review
//! read from the sweep's record window there: precession −1.727 to −1.202 rad/s, 24 % of
//! the samples rolling.

use crate::common;

use common::{json_run, scratch};
use std::path::Path;

#[test]
fn black_case_a_at_0_035_is_a_modulated_whip_with_its_range_and_rolling_fraction() {
    let dir = scratch("modulated-whip", "black");
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml");
    let summary = json_run(
        "simulate",
        &config,
        "whip.h5",
        &["--spin-rad-per-s", "0.035"],
        &dir,
    );
    assert_eq!(summary["regime"], "modulated whip");
    let contact = &summary["contacts"][0];
    assert_eq!(contact["regime"], "slipping forward");
    let range = contact["precession_range_rad_per_s"].as_array().unwrap();
    let (low, high) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    // The review's window was a sweep's (continued from 0.0346 rad/s, 50 s); this one is
    // [360, 600] s from the rolling start: the same limit cycle seen over other cycles,
    // so its extremes agree to the sampling of the swing (0.05 s of a ~40 s modulation:
    // ≈ 5e-3 rad/s at its steepest).
    assert!((low + 1.727).abs() < 5e-3, "lowest precession {low}");
    assert!((high + 1.202).abs() < 5e-3, "highest precession {high}");
    let rolling = contact["rolling_fraction"].as_f64().unwrap();
    // 24 % of the review's 1000 samples; a window over other cycles holds a share within
    // a cycle's worth of samples of it.
    assert!((rolling - 0.24).abs() < 0.02, "rolling fraction {rolling}");
    let tree = rub_io::tree::read_tree(&dir.join("whip.h5")).unwrap();
    let text = format!("{tree:?}");
    assert!(text.contains("rolling_fraction") && text.contains("precession_min"));
}
