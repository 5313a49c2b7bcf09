//! The synchronous branch of periodic orbits of the ROSS rotor with a rubbing seal
//! (`configs/ross-unbalance-rub.toml`, or the config named by the environment variable
//! `CASE`, relative to the workspace), built as `rubsim branches` builds it (contact laws
//! and `v_ε` at the lowest spin, the model's natural scales, Newton from rest at the
//! lowest spin, continuation up the range), timed from the start's Newton to the last
//! located crossing.
//!
//! Usage:
//!   ross_branch_work SPIN_MIN SPIN_MAX MAX_POINTS [STEPS_PER_PERIOD]
//!
//! Prints the wall and CPU time of the trace, the number of orbits, every crossing (kind,
//! spin, `arg μ`, located) and the stable segments; `ROW spin |μ| state…` lines for every
//! orbit when `ROWS=1` is set (for comparisons between step counts). The cost figures of
//! docs/analytic.md ("Unbalance-driven partial rub of a ROSS rotor") are
//! `ross_branch_work 170 280 200` on the case file and, with
//! `CASE=configs/study/ross-unbalance-rub-stiff-casing.toml`, `ross_branch_work 160 240 400`,
//! in the release (bench) profile.

use std::path::PathBuf;
use std::time::Instant;

use rub_dynamics::Reduction;
use rub_steady::{
    solve_periodic, trace_periodic, PeriodicModel, PeriodicOptions, SlipScaling,
    DEFAULT_STEPS_PER_PERIOD,
};

/// CPU time of the process (user + system, s), from `/proc/self/stat` (Linux), so that
/// a run on two threads reports both.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the command name's closing parenthesis: utime is the 12th, stime the 13th.
    let Some(rest) = stat.rsplit(')').next() else {
        return f64::NAN;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |idx: usize| fields.get(idx).and_then(|v| v.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(user), Some(system)) => (user + system) / 100.0,
        _ => f64::NAN,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let number = |idx: usize, default: f64| {
        args.get(idx)
            .map(|v| v.parse::<f64>().expect("a number"))
            .unwrap_or(default)
    };
    let spin_min = number(1, 160.0);
    let spin_max = number(2, 240.0);
    let max_points = number(3, 200.0) as usize;
    let steps = number(4, DEFAULT_STEPS_PER_PERIOD as f64) as usize;
    let rows = std::env::var("ROWS").is_ok_and(|v| v == "1");

    let case_file =
        std::env::var("CASE").unwrap_or_else(|_| "configs/ross-unbalance-rub.toml".into());
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(case_file);
    let case = rub_config::load_case(&path).expect("reference config");
    let simulate = case.simulate.as_ref().expect("[simulate]");
    let options = PeriodicOptions {
        contact_laws: case.contact_laws(spin_min).expect("contact laws"),
        slip: SlipScaling::Fixed,
        unbalances: simulate.unbalances.clone(),
        gravity: simulate.gravity,
        reduction: simulate.reduction,
        steps_per_period: steps,
    };
    assert!(
        !matches!(options.reduction, Reduction::Full),
        "reduced model"
    );
    let mut model = PeriodicModel::new(&case.system, &options).expect("model");
    model.set_natural_scales(spin_min);

    let wall = Instant::now();
    let cpu = cpu_seconds();
    let rest = vec![0.0; model.state_dimension()];
    let start = solve_periodic(&mut model, &rest, 0.0, spin_min).expect("orbit from rest");
    let branch =
        trace_periodic(&mut model, &start, (spin_min, spin_max), 1.0, max_points).expect("branch");
    let wall = wall.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu;

    let last = branch.points.last().map_or(f64::NAN, |p| p.spin);
    println!(
        "ORBITS {} from {spin_min} to {last:.3} rad/s, stop {:?}, steps per period {steps}",
        branch.points.len(),
        branch.stop
    );
    println!("TIME wall {wall:.2} s, cpu {cpu:.2} s");
    for b in &branch.bifurcations {
        println!(
            "CROSSING {} at {:.6} rad/s, arg {:.4}, located {}",
            b.kind.name(),
            b.spin,
            b.angle,
            b.located
        );
    }
    for s in &branch.segments {
        println!(
            "STABLE {:.4}-{:.4} rad/s, ends {} / {}",
            s.spins.0,
            s.spins.1,
            s.ends.0.name(),
            s.ends.1.name()
        );
    }
    if rows {
        for p in &branch.points {
            let state: Vec<String> = p.state.iter().map(|v| format!("{v:e}")).collect();
            println!(
                "ROW {:.12} {:.12} {}",
                p.spin,
                p.stability.least_stable.norm(),
                state.join(",")
            );
        }
    }
}
