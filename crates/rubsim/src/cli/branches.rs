//! `rubsim branches`: its arguments, the calls of [`rubsim::branches::execute`],
//! [`rubsim::branches::execute_parameter`] and [`rubsim::branches_periodic::execute`],
//! and the tables (or `--json`) of the traced branches, their folds, Hopf points and
//! predicted jumps.

use std::path::PathBuf;

use clap::Args;
use rubsim::branches::{
    execute_any, execute_parameter_any, spin_range, BranchesOptions, Summary, Traced,
    TracedParameter, CIRCULAR_METHOD,
};
use rubsim::branches_periodic::PeriodicSummary;
use rubsim::load_case;

/// Arguments of `rubsim branches`.
#[derive(Debug, Args)]
pub struct BranchesArgs {
    #[command(flatten)]
    common: super::CommonArgs,
    /// Lowest spin (rad/s); default the `[sweep]` range's lowest speed.
    #[arg(long)]
    spin_min_rad_per_s: Option<f64>,
    /// Highest spin (rad/s); default the `[sweep]` range's highest speed.
    #[arg(long)]
    spin_max_rad_per_s: Option<f64>,
    /// A `rubsim sweep` HDF5 file whose simulated points (grid point 0) are drawn on the
    /// bifurcation figure.
    #[arg(long)]
    sweep: Option<PathBuf>,
    /// With `--sweep`: draw a map of another model (or one that records no model
    /// digest) with a warning instead of refusing it.
    #[arg(long, requires = "sweep")]
    allow_foreign_map: bool,
    /// Continue in this numeric config key instead of spin, at the fixed spin
    /// `--spin-rad-per-s`: a key path as in `[sweep.grid]` (`contacts[*].friction_coefficient`,
    /// `stator.supports[0].stiffness_n_per_m`, …). Prints the branches in the key (table or
    /// `--json`); no HDF5 file or figure is written in this mode.
    #[arg(long, requires_all = ["param_min", "param_max", "spin_rad_per_s"], conflicts_with = "sweep")]
    param: Option<String>,
    /// Lowest value of the `--param` key (its unit).
    #[arg(long, allow_hyphen_values = true)]
    param_min: Option<f64>,
    /// Highest value of the `--param` key (its unit).
    #[arg(long, allow_hyphen_values = true)]
    param_max: Option<f64>,
    /// The fixed spin (rad/s) of a `--param` continuation.
    #[arg(long)]
    spin_rad_per_s: Option<f64>,
}

/// Runs `rubsim branches --param KEY`.
fn run_parameter(args: &BranchesArgs, case: &rub_config::Case, key: &str) -> anyhow::Result<()> {
    let (lo, hi) = (
        args.param_min.expect("clap requires it"),
        args.param_max.expect("clap requires it"),
    );
    let spin = args.spin_rad_per_s.expect("clap requires it");
    let traced = execute_parameter_any(case, key, (lo, hi), spin)?;
    if args.common.json {
        println!("{}", serde_json::to_string_pretty(&traced)?);
        return Ok(());
    }
    let summary = match traced {
        TracedParameter::Periodic(summary) => {
            print_periodic_parameter(&summary);
            return Ok(());
        }
        TracedParameter::Circular(summary) => summary,
    };
    let seed_value = summary.seeded_at;
    println!(
        "rubsim branches: {} in {} over [{lo}, {hi}] at spin {spin} rad/s (seeded at {seed_value}; {})",
        summary.case, summary.key, summary.slip_rule
    );
    if summary.branches.is_empty() {
        println!("no steady solution at the seed value");
    }
    for (idx, b) in summary.branches.iter().enumerate() {
        println!(
            "  {idx}: from spin branch {} — {} points, {} {:.6}–{:.6}; folds {:?}; Hopf {:?}; branch points {:?}; ends: {}",
            b.seed_branch, b.points, summary.key, b.parameter_min, b.parameter_max, b.folds, b.hopf,
            b.real_crossings, b.stops
        );
        for (a, z, regimes) in &b.stable_intervals {
            println!("      stable {a:.6}–{z:.6} ({})", regimes.join(" → "));
        }
    }
    Ok(())
}

/// Runs `rubsim branches`: the circular branches of an isotropic model, the periodic
/// orbits ([`rubsim::branches_periodic`]) of one with anisotropy, unbalance or gravity.
pub fn run(args: BranchesArgs) -> anyhow::Result<()> {
    let case = load_case(args.common.config.as_ref())?;
    if let Some(key) = &args.param {
        return run_parameter(&args, &case, key);
    }
    spin_range(&case, args.spin_min_rad_per_s, args.spin_max_rad_per_s)?;
    let output = args.common.output_path(&case.name, "branches", false)?;
    let options = BranchesOptions {
        run: super::run_options(&args.common),
        spin_min: args.spin_min_rad_per_s,
        spin_max: args.spin_max_rad_per_s,
        sweep: args.sweep.clone(),
        allow_foreign_map: args.allow_foreign_map,
    };
    let (summary, warnings) = match execute_any(&case, &output, &options)? {
        Traced::Periodic(summary) => {
            return super::print_json_or_table(&summary, args.common.json, print_periodic_table)
        }
        Traced::Circular(summary, warnings) => (summary, warnings),
    };
    super::print_warnings(&warnings);
    if args.common.json {
        let mut value = serde_json::to_value(&summary)?;
        if let Some(fields) = value.as_object_mut() {
            fields.insert("method".into(), CIRCULAR_METHOD.into());
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print_table(&summary);
    }
    Ok(())
}

fn print_table(summary: &Summary) {
    println!(
        "rubsim branches: {} — method: {CIRCULAR_METHOD} (spin {} to {} rad/s; {})",
        summary.written.case,
        summary.spin_range_rad_per_s[0],
        summary.spin_range_rad_per_s[1],
        summary.slip_rule
    );
    println!("branches:");
    for (idx, b) in summary.branches.iter().enumerate() {
        println!(
            "  {idx}: {} — {} points, spin {:.6}–{:.6}, precession {:.6}–{:.6} rad/s; folds {:?}; hopf {:?}; real crossings {:?}; stops: {}",
            b.seed,
            b.points,
            b.spin_min_rad_per_s,
            b.spin_max_rad_per_s,
            b.precession_min_rad_per_s,
            b.precession_max_rad_per_s,
            b.folds_rad_per_s,
            b.hopf_rad_per_s,
            b.real_crossings_rad_per_s,
            b.stops
        );
        for ((spin, criticality), note) in b
            .hopf_rad_per_s
            .iter()
            .zip(&b.hopf_criticality)
            .zip(&b.hopf_criticality_note)
        {
            println!("      hopf {spin:.6} rad/s: {criticality} ({note})");
        }
        if !b.phase_range_deg.is_empty() {
            let ranges: Vec<String> = b
                .phase_range_deg
                .iter()
                .map(|r| format!("{:.3}–{:.3}", r[0], r[1]))
                .collect();
            println!(
                "      phase range (deg, contacts 2.. against 1): {}",
                ranges.join(", ")
            );
        }
    }
    println!("stable segments:");
    for s in &summary.stable_segments {
        println!(
            "  branch {}: {:.6}–{:.6} rad/s ({}), ends: {} / {}",
            s.branch,
            s.spin_min_rad_per_s,
            s.spin_max_rad_per_s,
            s.regimes.join(" → "),
            s.ends[0],
            s.ends[1]
        );
    }
    for (name, jumps) in [
        ("jump-up", &summary.jump_up),
        ("jump-down", &summary.jump_down),
    ] {
        if jumps.is_empty() {
            println!(
                "predicted {name}: none (no stable segment of that regime ends by a transition in range)"
            );
        }
        for j in jumps {
            println!(
                "predicted {name}: {:.6} rad/s on branch {} (kind {}; stable until {:.6})",
                j.spin_rad_per_s, j.branch, j.kind, j.stable_until_rad_per_s
            );
        }
    }
    if summary.coexistence_rad_per_s.is_empty() {
        println!("coexisting stable branches: none");
    }
    for c in &summary.coexistence_rad_per_s {
        println!(
            "coexisting stable branches (hysteresis possible): {:.6}–{:.6} rad/s",
            c[0], c[1]
        );
    }
    for f in &summary.failed_seeds {
        println!("seed not converged: {f}");
    }
    for end in &summary.search_ends {
        println!("seed search shortened: {end}");
    }
    if !summary.rigid.is_empty() {
        println!("rigid contact (constrained linearisation; neutral = structural zeros removed):");
    }
    for r in &summary.rigid {
        println!(
            "  {} at {:.6} rad/s (phases {:?}°): ω = {:.6} rad/s, {} (unstable {}), least damped {:.6} {:+.6}i 1/s, neutral {}",
            r.kinematics,
            r.spin_rad_per_s,
            r.phases_deg,
            r.precession_rad_per_s,
            if r.stable { "stable" } else { "unstable" },
            r.unstable_count,
            r.least_damped[0],
            r.least_damped[1],
            r.neutral_modes
        );
    }
    let convergence = &summary.convergence;
    if !convergence.regularisation.is_empty() {
        println!(
            "convergence in the friction regularisation: {}",
            convergence.regularisation
        );
    } else {
        println!(
            "convergence in the friction regularisation (verdicts match within {}):",
            convergence.spin_tolerance_rad_per_s
        );
    }
    for level in &convergence.levels {
        println!(
            "  {} (v_eps {:?} m/s):",
            level.level, level.slip_scale_m_per_s
        );
        for verdict in &level.verdicts {
            if verdict.changed {
                println!(
                    "    {}  CHANGES: none at {}",
                    verdict.text,
                    verdict.missing_at.join(", ")
                );
            } else {
                println!("    {}", verdict.text);
            }
        }
    }
    if convergence.changed.is_empty() && convergence.regularisation.is_empty() {
        println!("  every verdict is the same at the three levels");
    }
    println!("output: {}", summary.written.output);
    for f in &summary.written.figures {
        println!("figure: {f}");
    }
}

/// The header line of one traced branch of periodic orbits: its seed, point count and end.
fn print_branch_header(idx: usize, seed: &str, points: usize, stop: &str) {
    println!("branch {idx}: {seed} ({points} points; ends: {stop})");
}

/// A periodic branch's table: the column `first` (the spin or the parameter's value), the
/// period, the least stable multiplier's modulus and kind, and whether the orbit is
/// stable.
fn print_orbit_rows<'a>(first: &str, rows: impl Iterator<Item = (f64, f64, f64, &'a str, bool)>) {
    println!(
        "  {:>14} {:>14} {:>12} {:>15} {:>7}",
        first, "period s", "|mu| least", "kind", "stable"
    );
    for (value, period, modulus, kind, stable) in rows {
        println!(
            "  {:>14.8} {:>14.8} {:>12.8} {:>15} {:>7}",
            value,
            period,
            modulus,
            kind,
            if stable { "yes" } else { "no" }
        );
    }
}

fn print_periodic_table(summary: &PeriodicSummary) {
    println!(
        "rubsim branches: {} — method: {} ({}); {}; spin {:.6}–{:.6} rad/s; {}",
        summary.case,
        summary.method,
        summary.reasons.join(", "),
        summary.forcing,
        summary.spin_range_rad_per_s[0],
        summary.spin_range_rad_per_s[1],
        summary.slip_rule
    );
    for (idx, b) in summary.branches.iter().enumerate() {
        print_branch_header(idx, &b.seed, b.table.len(), &b.stop);
        print_orbit_rows(
            "spin rad/s",
            b.table.iter().map(|p| {
                let o = &p.orbit;
                let kind = o.least_stable_kind.as_str();
                (
                    p.spin_rad_per_s,
                    o.period_s,
                    o.least_stable_modulus,
                    kind,
                    o.stable,
                )
            }),
        );
        for c in &b.crossings {
            println!(
                "  crossing {} at {:.8} rad/s (period {:.8} s, arg mu {:.6} rad{})",
                c.kind,
                c.spin_rad_per_s,
                c.period_s,
                c.angle_rad,
                if c.located { "" } else { ", interpolated" }
            );
        }
        for s in &b.stable_segments {
            println!(
                "  stable {:.8}–{:.8} rad/s (ends: {}, {})",
                s.spin_rad_per_s[0], s.spin_rad_per_s[1], s.ends[0], s.ends[1]
            );
        }
    }
    for f in &summary.failed_seeds {
        println!("seed not converged: {f}");
    }
    println!("figure: {}", summary.figure_note);
    println!("output: {}", summary.output);
}

/// Prints the table of a `--param` continuation of periodic orbits.
fn print_periodic_parameter(summary: &rubsim::branches_periodic_param::PeriodicParameterSummary) {
    println!(
        "rubsim branches: {} in {} over [{}, {}] at spin {} rad/s — method: {}; {} (seeded at {}; {})",
        summary.case,
        summary.key,
        summary.range[0],
        summary.range[1],
        summary.spin_rad_per_s,
        summary.method,
        summary.forcing,
        summary.seeded_at,
        summary.slip_rule
    );
    if summary.branches.is_empty() {
        println!("no periodic orbit at the seed value");
    }
    for (idx, b) in summary.branches.iter().enumerate() {
        print_branch_header(idx, &b.seed, b.table.len(), &b.stop);
        print_orbit_rows(
            summary.key.rsplit('.').next().unwrap_or(&summary.key),
            b.table.iter().map(|p| {
                let o = &p.orbit;
                let kind = o.least_stable_kind.as_str();
                (p.value, o.period_s, o.least_stable_modulus, kind, o.stable)
            }),
        );
        for c in &b.crossings {
            println!(
                "  crossing {} at {} = {:.8} (period {:.8} s, arg mu {:.6} rad{})",
                c.kind,
                summary.key,
                c.value,
                c.period_s,
                c.angle_rad,
                if c.located { "" } else { ", interpolated" }
            );
        }
        for (range, ends) in &b.stable_intervals {
            println!(
                "  stable {:.8}–{:.8} (ends: {}, {})",
                range[0], range[1], ends[0], ends[1]
            );
        }
    }
    for f in &summary.failed_seeds {
        println!("seed not converged: {f}");
    }
}
