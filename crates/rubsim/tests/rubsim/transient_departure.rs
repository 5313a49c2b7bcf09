//! Transient jumps by departure from the steady branch (docs/dynamics.md "Jumps by
//! departure from the branch") on the tb-centred run-up (configs/study/tb-runup.toml, cut
//! to 4 s and 4–10 rad/s, which holds its jump at about 8.3 rad/s; and its slower variant
//! tb-runup-slow.toml, cut to 4.5 s). Against independently derived expectations:
//!
//! * the slow run-up starts on the cylindrical whirl, which the configured `v_ε` makes
//!   unstable there: the measured distance from the branch grows window by window at the
//!   rate of the branch's own least-damped eigenvalue (simulation against linearisation),
//!   and the state departs when `ln(d_leave/d_last)/λ` says;
//! * the run-up follows its stable whirl branch up to where the compliant analytic whirl
//!   window (rub-analytic's receptance solution, an engine independent of the simulation
//!   and of the steady branches) ends, and leaves that branch only after it;
//! * in the exact friction limit the run-up leaves its rolling branch for a stick–slip
//!   modulated whip within one window past the compliant analytic window's edge (the
//!   exact limit's predicted jump-up), not where the modulated orbit ends;
//! * the black-case-a coast-down (configs/study/black-case-a-coastdown.toml, with the
//!   configured `v_ε` and in the exact friction limit) comes down from whip into whirl and
//!   leaves its whirl branch at the lower end of the compliant analytic whirl window: that
//!   exit is a departure from whirl, of the kind of the branch's lower end, and no
//!   jump-down.
//!
//! The table, `--json` and HDF5 report each quantity under one name.

use crate::common;

use common::{group, json, json_run, rubsim, scratch};
use std::path::{Path, PathBuf};

use rub_io::tree::TreeGroup;

/// `source` (a configs/study run-up) cut to `duration` s and 4–10 rad/s.
fn config(dir: &Path, source: &str, duration: &str) -> PathBuf {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(repo.join("configs/study").join(source)).unwrap();
    let text: String = text
        .lines()
        .map(|line| {
            if line.starts_with("run_up_duration_s = ") {
                format!("run_up_duration_s = {duration}\n")
            } else if line.starts_with("spin_max_rad_per_s = ") {
                "spin_max_rad_per_s = 10.0\n".to_string()
            } else {
                format!("{line}\n")
            }
        })
        .collect();
    assert!(text.contains(&format!("run_up_duration_s = {duration}\n")));
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn f(value: &serde_json::Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{value} is no number"))
}

fn floats(group: &TreeGroup, name: &str) -> Vec<f64> {
    common::floats(group, name).0
}

/// The upper edge of the compliant analytic in-phase whirl window that holds `spin`.
fn in_phase_edge(summary: &serde_json::Value, spin: f64) -> f64 {
    summary["analytic_compliant_whirl_windows_rad_per_s"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w[0] == "in phase")
        .map(|w| (f(&w[1][0]), f(&w[1][1])))
        .find(|(lo, hi)| *lo <= spin && spin <= *hi)
        .unwrap_or_else(|| panic!("no in-phase window holds {spin}: {summary}"))
        .1
}

/// The run-up's jump-up by departure: its last departure from a branch it whirled on.
fn up_departure(summary: &serde_json::Value) -> serde_json::Value {
    summary["runs"][0]["departures"]
        .as_array()
        .unwrap()
        .iter()
        .rev()
        .find(|d| {
            d["branch_regimes_on"]
                .as_array()
                .unwrap()
                .iter()
                .any(|r| r == "whirl")
        })
        .cloned()
        .expect("a departure from a branch the run-up whirled on")
}

/// Runs the sweep (`--json` and the table) and checks what every case shares; returns
/// the summary and the HDF5 tree.
fn run(name: &str, source: &str, duration: &str) -> (serde_json::Value, TreeGroup) {
    let dir = scratch("transient-departure", name);
    let path = config(&dir, source, duration);
    let path = path.to_str().unwrap();
    let summary = json(&rubsim(
        &[
            "sweep",
            path,
            "-o",
            "t.h5",
            "--json",
            "--quiet",
            "--no-figure",
        ],
        &dir,
    ));
    let table = rubsim(
        &["sweep", path, "-o", "table.h5", "--quiet", "--no-figure"],
        &dir,
    );
    assert!(table.status.success());
    let table = String::from_utf8(table.stdout).unwrap();
    let tree = rub_io::tree::read_tree(&dir.join("t.h5")).unwrap();
    let transient = group(&tree, "transient");

    let jump = f(&summary["departure_jump_up_rad_per_s"]);
    let uncertainty = f(&summary["departure_jump_up_uncertainty_rad_per_s"]);
    let growth = f(&summary["departure_jump_up_growth_rate_per_s"]);
    // One quantity under one name: HDF5 holds the JSON's numbers (the same f64s), the
    // table prints them under the same name at its precision.
    assert_eq!(floats(transient, "departure_jump_up"), vec![jump]);
    assert_eq!(
        floats(transient, "departure_jump_up_uncertainty"),
        vec![uncertainty]
    );
    assert_eq!(
        floats(transient, "departure_jump_up_growth_rate"),
        vec![growth]
    );
    assert_eq!(floats(transient, "departure_distance"), vec![0.1]);
    let line = table
        .lines()
        .find(|l| l.starts_with("departure_jump_up"))
        .unwrap_or_else(|| panic!("no departure_jump_up line in\n{table}"));
    assert!(
        line.contains(&format!("{jump:.6} rad/s, uncertainty {uncertainty:.2e}"))
            && line.contains(&format!("growth_rate_per_s {growth:+.4}")),
        "{line}"
    );
    assert!(table.contains("jump_up by label change"), "{table}");

    // The departure is the run-up's last one from a whirl branch, at the boundary of the
    // last window on it and the next: its spin is the mean of their mean spins and its
    // uncertainty their difference (exact: the same numbers).
    let up = &summary["runs"][0];
    assert_eq!(up["name"], "run-up");
    let departure = up_departure(&summary);
    assert_eq!(f(&departure["spin_rad_per_s"]), jump);
    assert_eq!(
        f(&departure["time_s"]),
        f(&summary["departure_jump_up_time_s"])
    );
    let track = up["track"].as_array().unwrap();
    let k = track
        .iter()
        .position(|w| f(&w["end_s"]) == f(&departure["time_s"]))
        .expect("the departure is at a window boundary");
    let (a, b) = (
        f(&track[k]["mean_spin_rad_per_s"]),
        f(&track[k + 1]["mean_spin_rad_per_s"]),
    );
    assert_eq!(jump, 0.5 * (a + b));
    assert_eq!(uncertainty, (b - a).abs());
    (summary, tree)
}

#[test]
fn the_slow_run_up_leaves_the_unstable_cylindrical_whirl_at_its_eigenvalue() {
    let (summary, tree) = run("slow", "tb-runup-slow.toml", "4.5");
    let window = f(&summary["window_s"]);
    let up = &summary["runs"][0];
    let first = &up["departures"][0];
    // The first departure: from the in-phase whirl, which the linearisation calls unstable
    // there, into no branch (the orbit flips towards the conical whirl).
    assert_eq!(first["branch_regime"], "whirl");
    let growth = f(&first["growth_rate_per_s"]);
    assert!(growth > 0.0, "{first}");
    // The departure lies between the middle of the last window on the branch and the end
    // of the next (docs/dynamics.md); `ln(d_leave/d_last)/λ` from that middle must land
    // there, so within one window of the boundary.
    let time = f(&first["time_s"]);
    let predicted = f(&first["predicted_time_s"]);
    assert!(
        (predicted - time).abs() <= window,
        "departure at {time} s, predicted {predicted} s"
    );
    // The measured distance grows at the branch's eigenvalue: per pair of windows on the
    // branch, ln(d_k/d_{k-1})/T against the mean of the two windows' growth rates. Only
    // distances from 1e-5 (above the floor of the first windows, where the settled radius
    // and precession errors, not the growing phase, are the largest component) to 0.03
    // (the linear range: the nonlinear correction is O(d), 3 % at the top). Measured
    // within 0.6 %; asked within 3 %, that O(d).
    let per_window = group(&tree, "transient/run_up/branch_check");
    let branch = floats(per_window, "branch");
    let rate = floats(per_window, "growth_rate");
    let distance = floats(per_window, "distance");
    let left = f(&first["branch"]);
    let mut compared = 0;
    for k in 1..branch.len() {
        if branch[k] != left || branch[k - 1] != left {
            continue;
        }
        let (d0, d1) = (distance[k - 1], distance[k]);
        if d0 < 1e-5 || d1 > 0.03 {
            continue;
        }
        let measured = (d1 / d0).ln() / window;
        let linear = 0.5 * (rate[k - 1] + rate[k]);
        assert!(
            (measured - linear).abs() <= 0.03 * linear.abs(),
            "window {k}: distance grows at {measured} 1/s, the branch's eigenvalue {linear}"
        );
        compared += 1;
    }
    // 1e-5 to 0.03 at about 3.2 1/s: ln(3000)/3.2 = 2.5 s, 25 windows.
    assert!(compared >= 20, "{compared} windows compared");
}

#[test]
fn the_run_up_follows_the_stable_whirl_branch_to_the_analytic_window_edge() {
    let (summary, tree) = run("tanh", "tb-runup.toml", "4.0");
    let jump = f(&summary["departure_jump_up_rad_per_s"]);
    let uncertainty = f(&summary["departure_jump_up_uncertainty_rad_per_s"]);
    // Physics: from 7.80 rad/s the cylindrical whirl is stable at the configured v_ε
    // (docs/sweep.md) up to the compliant analytic window's upper edge (the friction
    // cone's edge, 8.371 rad/s for k_c = 2e7 N/m, rub-analytic), so the state cannot
    // leave its branch before that edge: the departure interval reaches it.
    let edge = in_phase_edge(&summary, 4.5);
    assert!(
        jump + uncertainty >= edge,
        "departure {jump} ± {uncertainty} before the analytic edge {edge}"
    );
    // And the branch it leaves is the one it whirled on: every window from the one at
    // 7.9 rad/s (stable from 7.80) to the edge is on that branch, in whirl.
    let departure = up_departure(&summary);
    let per_window = group(&tree, "transient/run_up/branch_check");
    let branch = floats(per_window, "branch");
    let spins = floats(group(&tree, "transient/run_up"), "mean_spin");
    for (k, spin) in spins.iter().enumerate() {
        if (7.9..edge - uncertainty).contains(spin) {
            assert_eq!(
                branch[k],
                f(&departure["branch"]),
                "window {k} at {spin} rad/s"
            );
        }
    }
}

/// configs/study/black-case-a-coastdown.toml, as is (`exact = false`) or in the exact
/// friction limit (`friction_law = "coulomb"`, no `v_ε`, the integrator chosen for it).
fn black_coast_down(dir: &Path, exact: bool) -> PathBuf {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text =
        std::fs::read_to_string(repo.join("configs/study/black-case-a-coastdown.toml")).unwrap();
    let text: String = if exact {
        text.lines()
            .filter(|l| !l.starts_with("slip_scale") && !l.starts_with("method ="))
            .map(|l| format!("{l}\n"))
            .collect::<String>()
            .replace("friction_law = \"tanh\"", "friction_law = \"coulomb\"")
    } else {
        text
    };
    assert_eq!(text.contains("friction_law = \"coulomb\""), exact);
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_coast_downs_exit_below_the_whirl_window_is_a_departure_from_whirl_not_a_jump_down() {
    for exact in [false, true] {
        let dir = scratch("transient-departure", &format!("black-down-{exact}"));
        let path = black_coast_down(&dir, exact);
        let summary = json_run("sweep", &path, "d.h5", &["--quiet"], &dir);
        let down = &summary["runs"][0];
        assert_eq!(down["name"], "coast-down");
        // The lower end of the compliant analytic whirl window below the start speed.
        let lower = summary["analytic_compliant_whirl_windows_rad_per_s"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| (f(&w[1][0]), f(&w[1][1])))
            .filter(|(lo, _)| *lo < f(&down["start_spin_rad_per_s"]))
            .map(|(lo, _)| lo)
            .fold(f64::NAN, f64::max);
        // The last departure: from the whirl branch the state came down on.
        let exit = down["departures"]
            .as_array()
            .unwrap()
            .last()
            .filter(|d| d["branch_regime"] == "whirl")
            .unwrap_or_else(|| panic!("no departure from whirl: {down}"));
        // The departure lies within the two windows either side of the boundary, which
        // `spin ± T|Ω̇|` covers (docs/dynamics.md); the analytic end is exact, so it must
        // lie in that interval.
        let (spin, uncertainty) = (
            f(&exit["spin_rad_per_s"]),
            f(&exit["spin_uncertainty_rad_per_s"]),
        );
        assert!(
            (spin - lower).abs() <= uncertainty,
            "exact {exact}: exit at {spin} ± {uncertainty}, analytic lower end {lower}"
        );
        // Its kind is that of the whirl branch's stable end there, as the steady analysis
        // names it: with the configured v_ε the whirl branch turns back in spin (a fold)
        // at the window's lower end; the exact-limit analysis names the same end of its
        // rolling branch by its constrained linearisation (docs/jumps.md). Never `none`:
        // the state leaves the branch where its stable part ends. And it is no jump-down:
        // that leaves whip, not whirl.
        let kind = exit["kind"].as_str().unwrap();
        assert!(kind != "none", "exact {exact}: exit kind {kind}");
        if !exact {
            assert_eq!(kind, "fold");
        }
        assert!(
            summary["departure_jump_down_rad_per_s"].is_null(),
            "exact {exact}: {summary}"
        );
        // The label change at that boundary carries the departure's kind; the coast-down's
        // jump-down by label change (its re-entry into whirl) lies above the exit.
        let change = down["transitions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["time_s"] == exit["time_s"])
            .unwrap_or_else(|| panic!("no label change at the exit: {down}"));
        assert_eq!(change["kind"], "leaves whirl falling");
        assert_eq!(change["jump_kind"], exit["kind"]);
        assert!(f(&summary["jump_down_rad_per_s"]) > spin + uncertainty);
    }
}

#[test]
fn the_exact_limit_run_up_leaves_its_rolling_branch_at_the_analytic_window_edge() {
    let dir = scratch("transient-departure", "exact");
    let path = config(&dir, "tb-runup.toml", "4.0");
    let text = std::fs::read_to_string(&path).unwrap();
    let text: String = text
        .lines()
        .filter(|l| {
            !l.starts_with("slip_scale_m_per_s = ")
                && !l.starts_with("slip_scale_relative = ")
                && !l.starts_with("method = ")
        })
        .map(|l| format!("{l}\n"))
        .collect::<String>()
        .replace("friction_law = \"tanh\"", "friction_law = \"coulomb\"");
    assert!(text.contains("friction_law = \"coulomb\"") && !text.contains("slip_scale"));
    std::fs::write(&path, text).unwrap();
    let summary = json_run("sweep", &path, "x.h5", &["--quiet"], &dir);
    let jump = f(&summary["departure_jump_up_rad_per_s"]);
    let uncertainty = f(&summary["departure_jump_up_uncertainty_rad_per_s"]);
    // The rolling whirl ends at the friction cone's edge, the compliant analytic window's
    // upper edge (rub-analytic, 8.371 rad/s; the exact-limit branches end there too). The
    // windows whose spin span reaches the edge are admitted either way (the branch's
    // contacts change there), so the first window the stick record can refuse is the one
    // after: the departure interval `jump ± T|Ω̇|` starts at most one window (T|Ω̇|) past the
    // edge, and it cannot end before the edge.
    let edge = in_phase_edge(&summary, 4.5);
    assert!(
        jump + uncertainty >= edge && jump - uncertainty <= edge + uncertainty,
        "departure {jump} ± {uncertainty} against the analytic edge {edge}"
    );
    let kind = summary["departure_jump_up_kind"].as_str().unwrap();
    assert!(kind != "none" && kind != "loss-of-contact", "{kind}");
    // After it the state is the modulated whip, on no circular branch, until its contacts
    // turn intermittent.
    let up = &summary["runs"][0];
    let after: Vec<&serde_json::Value> = up["track"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| f(&w["start_s"]) >= f(&summary["departure_jump_up_time_s"]))
        .take(3)
        .collect();
    assert!(
        after.iter().all(|w| w["regime"] == "modulated whip"),
        "{after:?}"
    );
}
