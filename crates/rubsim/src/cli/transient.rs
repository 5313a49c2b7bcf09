//! The printed summary of a transient sweep (`rubsim sweep` with `[sweep] mode =
//! "transient"`): the run-up and coast-down jumps beside the steady and stepped ones, or
//! the same summary as `--json`.

use rubsim::transient::Summary;

/// Prints the summary (a table, or `--json`).
pub(super) fn print_summary(summary: &Summary, json: bool) -> anyhow::Result<()> {
    super::print_warnings(&summary.warnings);
    if json {
        println!("{}", serde_json::to_string_pretty(summary)?);
        return Ok(());
    }
    println!(
        "rubsim sweep (transient): {}, regimes in {} s windows",
        summary.case, summary.window_s
    );
    for run in &summary.runs {
        let e = &run.energy;
        println!();
        println!(
            "{}: Ω {:.6} → {:.6} rad/s in {} s (mean Ω̇ {:+.3e} rad/s²), {} {} steps, {} RHS calls; ends in {}",
            run.name,
            run.start_spin_rad_per_s,
            run.final_spin_rad_per_s,
            run.duration_s,
            run.mean_acceleration_rad_per_s2,
            run.solver,
            run.steps,
            run.rhs_calls,
            run.final_regime
        );
        println!(
            "  energy (J): drive {:.6e}, friction on spin {:.6e}, friction lateral {:.6e}, bearing {:.6e}, dampers −{:.6e}; residual {:.3e} ({:.2e} of the terms)",
            e.drive_work_j,
            e.friction_spin_work_j,
            e.friction_lateral_work_j,
            e.bearing_work_j,
            e.damper_dissipation_j,
            e.residual_j,
            e.relative_residual
        );
        if run.departures.is_empty() {
            println!("  departures from a steady branch: none");
        } else {
            println!(
                "  departures from a steady branch (distance {}): {:>9} {:>12} {:>10} {:>18} {:>15} {:>17}  kind",
                summary.departure_distance,
                "time_s",
                "spin",
                "uncertainty",
                "growth_rate_per_s",
                "branch_distance",
                "predicted_time_s"
            );
            for d in &run.departures {
                println!(
                    "    branch {} ({}) → {}: {:>9.4} {:>12.6} {:>10.2e} {:>+18.4} {:>15.3e} {:>17}  {}",
                    d.branch,
                    d.branch_regime,
                    d.next_branch
                        .map_or("no branch".to_string(), |b| format!("branch {b}")),
                    d.time_s,
                    d.spin_rad_per_s,
                    d.spin_uncertainty_rad_per_s,
                    d.growth_rate_per_s,
                    d.branch_distance,
                    d.predicted_time_s
                        .map_or("—".to_string(), |t| format!("{t:.4}")),
                    d.kind
                );
            }
        }
        if run.transitions.is_empty() {
            println!("  no change of label over {} windows", run.track.len());
            continue;
        }
        println!(
            "  changes of label: {:>9} {:>12} {:>10}  {:<44} {:<22} jump_kind",
            "t (s)", "Ω (rad/s)", "T|Ω̇|", "change", "kind"
        );
        for t in &run.transitions {
            println!(
                "                    {:>9.4} {:>12.6} {:>10.2e}  {:<44} {:<22} {}",
                t.time_s,
                t.spin_rad_per_s,
                t.spin_uncertainty_rad_per_s,
                format!("{} → {}", t.from, t.to),
                t.kind,
                t.jump_kind
            );
        }
    }
    println!();
    let show = |value: Option<f64>, uncertainty: Option<f64>| match (value, uncertainty) {
        (Some(v), Some(u)) => format!("{v:.6} rad/s, uncertainty {u:.2e} rad/s"),
        (Some(v), None) => format!("{v:.6} rad/s"),
        _ => "not crossed".into(),
    };
    let growth = |g: Option<f64>, t: Option<f64>| match (g, t) {
        (Some(g), Some(t)) => format!(" at time_s {t:.4}; growth_rate_per_s {g:+.4}"),
        _ => String::new(),
    };
    let kind = |k: &Option<String>| k.as_ref().map_or(String::new(), |k| format!("; kind {k}"));
    match &summary.departure_failure {
        Some(message) => println!("jumps by departure from the branch: not computed ({message})"),
        None => {
            println!(
                "departure_jump_up (run-up, leaves the branch it whirled on by {}):  {}{}{}",
                summary.departure_distance,
                show(
                    summary.departure_jump_up_rad_per_s,
                    summary.departure_jump_up_uncertainty_rad_per_s
                ),
                growth(
                    summary.departure_jump_up_growth_rate_per_s,
                    summary.departure_jump_up_time_s
                ),
                kind(&summary.departure_jump_up_kind)
            );
            println!(
                "departure_jump_down (coast-down, leaves the branch it whipped on by {}): {}{}{}",
                summary.departure_distance,
                show(
                    summary.departure_jump_down_rad_per_s,
                    summary.departure_jump_down_uncertainty_rad_per_s
                ),
                growth(
                    summary.departure_jump_down_growth_rate_per_s,
                    summary.departure_jump_down_time_s
                ),
                kind(&summary.departure_jump_down_kind)
            );
        }
    }
    println!(
        "jump_up by label change (run-up, leaves whirl rising):        {}{}",
        show(
            summary.jump_up_rad_per_s,
            summary.jump_up_uncertainty_rad_per_s
        ),
        kind(&summary.jump_up_kind)
    );
    println!(
        "jump_down by label change (coast-down, re-enters whirl falling): {}{}",
        show(
            summary.jump_down_rad_per_s,
            summary.jump_down_uncertainty_rad_per_s
        ),
        kind(&summary.jump_down_kind)
    );
    if let Some(h) = summary.hysteresis_rad_per_s {
        println!("hysteresis (label change): {h:.6} rad/s");
    }
    if let Some(stepped) = &summary.stepped {
        let s = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_else(|| "—".into());
        println!(
            "stepped sweep {} ({}, grid {}): jump-up {}, jump-down {}, hysteresis {} rad/s",
            stepped.file,
            stepped.case,
            stepped.grid_idx,
            s(stepped.jump_up_rad_per_s),
            s(stepped.jump_down_rad_per_s),
            s(stepped.hysteresis_rad_per_s)
        );
    }
    let list = |windows: &[(String, [f64; 2])]| {
        if windows.is_empty() {
            return "none".to_string();
        }
        windows
            .iter()
            .map(|(label, w)| format!("{label} {:.6}–{:.6}", w[0], w[1]))
            .collect::<Vec<_>>()
            .join("; ")
    };
    match &summary.analytic_failure {
        Some(message) => println!("analytic whirl windows: not computed ({message})"),
        None => {
            println!(
                "analytic whirl windows, rigid (|d| = C): {}",
                list(&summary.analytic_whirl_windows_rad_per_s)
            );
            match summary.analytic_contact_stiffness_n_per_m {
                Some(k) => println!(
                    "analytic whirl windows, compliant (k_c = {k:e} N/m, the simulation's): {}",
                    list(&summary.analytic_compliant_whirl_windows_rad_per_s)
                ),
                None => println!(
                    "analytic whirl windows, compliant: n/a (the contact law is not linear)"
                ),
            }
        }
    }
    println!(
        "  (uncertainty, T|Ω̇| in the table: the window's speed change, the difference of the two windows' mean spins the change lies between; --json spin_uncertainty_rad_per_s)"
    );
    println!(
        "friction: {} (physics.md §3)",
        super::sweep_table::show_slip_scale(summary.slip_scale_m_per_s)
    );
    println!();
    println!("wrote {}", summary.output);
    for figure in &summary.figures {
        println!("wrote {figure}");
    }
    Ok(())
}
