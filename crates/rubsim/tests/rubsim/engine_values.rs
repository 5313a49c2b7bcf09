//! Spins no integration can follow are refused at load (exit 2, the key, the value and
//! the rule), in `[simulate]` and across a sweep's own speed range: the rolling whirl a
//! contact can reach precesses at `Ω R/C` (physics.md §1), and a span with more such
//! orbits than the step budget has steps cannot be integrated (the fuzz harness's
//! config seed 47, `spin_rad_per_s = 123456789012`, ended in exit 1 with every
//! integrator's step collapsed at t = 0).

use crate::common;

use common::{rubsim, scratch, small_config};

/// The default case: one contact of radius 50 m and clearance 1 m (R/C = 50), the
/// default budget of 2e7 steps.
fn refused(
    dir: &std::path::Path,
    config: &str,
    command: &str,
    key: &str,
    value: &str,
    limit: &str,
) {
    std::fs::write(dir.join("case.toml"), config).unwrap();
    let out = rubsim(
        &[
            command,
            "case.toml",
            "-o",
            "out.h5",
            "--no-figure",
            "--force",
        ],
        dir,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{key} = {value}: must be <= 2 pi max_steps / (max R/C x "
        )),
        "{stderr}"
    );
    assert!(stderr.contains(&format!("= {limit} rad/s")), "{stderr}");
    assert!(!dir.join("out.h5").exists());
}

#[test]
fn spins_beyond_the_step_budget_are_refused_at_load() {
    let dir = scratch("engine-values", "spin");
    let small = std::fs::read_to_string(small_config(
        &dir,
        "\"contacts[*].friction_coefficient\" = [0.3]",
    ))
    .unwrap();
    assert!(small.contains("radius_m = 50.0") && small.contains("clearance_m = 1.0"));
    // simulate: 2 pi x 2e7 / (50 x 60 s) = 41887.9... rad/s.
    let simulate = small
        .replacen("duration_s = 600.0", "duration_s = 60.0", 1)
        .replacen("analysis_window_s = 240.0", "analysis_window_s = 20.0", 1)
        .replacen("spin_rad_per_s = ", "spin_rad_per_s = 123456789012\n#", 1);
    refused(
        &dir,
        &simulate,
        "simulate",
        "simulate.spin_rad_per_s",
        "123456789012",
        "41887.902047863914",
    );
    // A sweep whose range reaches 1e300 rad/s: span 40 s + 20 s, the same limit.
    let sweep = small.replacen(
        "spin_max_rad_per_s = 0.034",
        "spin_max_rad_per_s = 1e300",
        1,
    );
    refused(
        &dir,
        &sweep,
        "sweep",
        "sweep.spin_max_rad_per_s",
        "1e300",
        "41887.902047863914",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
