//! The printed summary of a sweep map (`rubsim sweep`, `rubsim merge`): per grid point
//! the jumps, the analytic windows and the regimes per speed, the methods, the settled
//! states on unstable branches; or the same summary as `--json`.

use rubsim::sweep::Summary;

use super::sweep_steady::print_steady_prediction;

/// `v_ε = … m/s`, or why there is none, for the printed summaries.
pub(super) fn show_slip_scale(value: Option<f64>) -> String {
    match value {
        Some(v) => format!("v_eps = {v:e} m/s"),
        None => "no v_eps (elastic-plastic friction, or a file without it)".into(),
    }
}

/// The integrators that ran the record windows, with their speed counts, and for
/// `method = "automatic"` the reasons it gave (each distinct decision once; the numbers
/// of every speed are in `--json` and the map file).
fn print_methods(summary: &Summary) {
    let speeds = summary.grid.iter().flat_map(|row| row.speeds.iter());
    let mut counts: Vec<(&str, usize)> = Vec::new();
    let mut decisions: Vec<(&str, &str)> = Vec::new();
    for speed in speeds {
        match counts.iter_mut().find(|(name, _)| *name == speed.solver) {
            Some((_, count)) => *count += 1,
            None => counts.push((&speed.solver, 1)),
        }
        // The reason's first clause (method and which side of the threshold).
        let decision = speed.method_reason.split(':').next().unwrap_or("");
        if !speed.method_reason.is_empty() && !decisions.iter().any(|(d, _)| *d == decision) {
            decisions.push((decision, &speed.method_reason));
        }
    }
    if counts.is_empty() {
        return;
    }
    let list: Vec<String> = counts
        .iter()
        .map(|(name, count)| {
            format!(
                "{} at {count} speeds",
                if name.is_empty() { "?" } else { name }
            )
        })
        .collect();
    println!("  integrator of the record windows: {}", list.join(", "));
    for (_, reason) in decisions {
        println!("  automatic method, e.g. {reason}");
    }
}

pub(super) fn print_summary(summary: &Summary, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(summary)?);
        return Ok(());
    }
    println!(
        "rubsim sweep: {} ({} of {} sweeps in the file)",
        summary.case, summary.sweeps_in_file, summary.jobs_in_map
    );
    if !summary.axes.is_empty() {
        println!("grid axes: {}", summary.axes.join(", "));
    }
    let show = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_else(|| "—".into());
    println!();
    println!(
        "  {:>4} {:<24} {:>11} {:>11} {:>11} {:>11} {:>22} {:>22} {:>8} {:>10} {:>10} {:>9}",
        "grid",
        "axis values",
        "jump-up",
        "jump-down",
        "hysteresis",
        "lower exit",
        "rigid window",
        "compliant window",
        "δ/C max",
        "whip |ω|",
        "W₁ theory",
        "unstable"
    );
    let first_window = |windows: &[(String, [f64; 2])]| {
        windows
            .first()
            .map(|(_, w)| format!("{:.6}–{:.6}", w[0], w[1]))
            .unwrap_or_else(|| "none".into())
    };
    for row in &summary.grid {
        let values: Vec<String> = row.axis_values.iter().map(|v| format!("{v}")).collect();
        let compliant = if row.analytic_contact_stiffness_n_per_m.is_some() {
            first_window(&row.analytic_compliant_whirl_windows_rad_per_s)
        } else {
            "n/a (not linear)".into()
        };
        let penetration = row
            .speeds
            .iter()
            .flat_map(|s| s.penetration_to_clearance.iter().copied())
            .filter(|x| x.is_finite())
            .fold(f64::NAN, f64::max);
        let flagged = row
            .speeds
            .iter()
            .filter(|s| s.on_unstable_branch == Some(true))
            .count();
        println!(
            "  {:>4} {:<24} {:>11} {:>11} {:>11} {:>11} {:>22} {:>22} {:>8.4} {:>10} {:>10} {:>9}",
            row.grid_idx,
            values.join(", "),
            show(row.jump_up_rad_per_s),
            show(row.jump_down_rad_per_s),
            show(row.hysteresis_rad_per_s),
            show(row.lower_exit_rad_per_s),
            first_window(&row.analytic_whirl_windows_rad_per_s),
            compliant,
            penetration,
            show(row.simulated_whip_precession_rad_per_s),
            show(row.analytic_whip_precession_rad_per_s),
            if flagged > 0 {
                format!("{flagged}*")
            } else {
                "0".into()
            }
        );
    }
    println!(
        "  (spins in rad/s; jump-up: rising, leaves whirl; jump-down: falling, re-enters whirl;"
    );
    println!("   rigid window: analytic whirl with |d| = C; compliant window: the same with the");
    println!(
        "   simulation's linear contact stiffness, |d| = C + N/k_c, the one to compare jumps with;"
    );
    println!("   δ/C max: largest mean penetration over the speeds, per contact in --json;");
    println!(
        "   unstable: settled speeds on a steady branch the linearisation calls unstable, * listed below)"
    );
    let scales: Vec<String> = summary
        .grid
        .iter()
        .map(|row| show_slip_scale(row.slip_scale_m_per_s))
        .collect();
    let mut distinct = scales.clone();
    distinct.dedup();
    if distinct.len() == 1 {
        println!("  friction: {} (physics.md §3)", distinct[0]);
    } else {
        for (row, shown) in summary.grid.iter().zip(&scales) {
            println!("  grid {} friction: {shown}", row.grid_idx);
        }
    }
    print_methods(summary);
    // Each jump against the compliant upper edge nearest to it: with two bands (the
    // flexible case, the centred rotor's upper band) the first window's edge is not the
    // one a jump in the second band leaves.
    let nearest_upper_edge = |windows: &[(String, [f64; 2])], jump: f64| {
        windows
            .iter()
            .map(|(_, window)| window[1])
            .min_by(|a, b| (a - jump).abs().total_cmp(&(b - jump).abs()))
    };
    for row in &summary.grid {
        let windows = &row.analytic_compliant_whirl_windows_rad_per_s;
        let Some(jump) = row.jump_up_rad_per_s else {
            continue;
        };
        let Some(edge) = nearest_upper_edge(windows, jump) else {
            continue;
        };
        let down = row.jump_down_rad_per_s.and_then(|down| {
            nearest_upper_edge(windows, down).map(|down_edge| {
                let which = if down_edge == edge {
                    "it".to_string()
                } else {
                    format!("the compliant upper edge {down_edge:.6}")
                };
                format!(
                    "; jump-down {:.6} is {:+.2} % from {which}",
                    down,
                    100.0 * (down / down_edge - 1.0)
                )
            })
        });
        println!(
            "  grid {}: jump-up {:.6} is {:+.2} % from the compliant upper edge {:.6}{}",
            row.grid_idx,
            jump,
            100.0 * (jump / edge - 1.0),
            edge,
            down.unwrap_or_default()
        );
    }
    for row in &summary.grid {
        let modulated: Vec<String> = row
            .speeds
            .iter()
            .filter(|s| s.regime == rub_dynamics::Regime::ModulatedWhip.name())
            .map(|s| {
                let range = s
                    .precession_range_rad_per_s
                    .first()
                    .copied()
                    .unwrap_or([f64::NAN; 2]);
                let rolling = s.rolling_fraction.iter().copied().fold(f64::NAN, f64::max);
                format!(
                    "{} {:.6} (ω {:.4} to {:.4}, rolling {:.0} %)",
                    s.direction,
                    s.spin_rad_per_s,
                    range[0],
                    range[1],
                    100.0 * rolling
                )
            })
            .collect();
        if !modulated.is_empty() {
            println!(
                "  grid {}: modulated (stick–slip) whip at {} speeds: {}",
                row.grid_idx,
                modulated.len(),
                modulated.join("; ")
            );
        }
    }
    for row in &summary.grid {
        print_steady_prediction(row);
    }
    print_unstable_states(summary);
    for (job, message) in &summary.failed_sweeps {
        println!("failed sweep {job}: {message}");
    }
    if !summary.missing_jobs.is_empty() {
        let ids: Vec<String> = summary
            .missing_jobs
            .iter()
            .map(|m| format!("{} (grid {})", m.job_id, m.grid_idx))
            .collect();
        println!(
            "MISSING {} of {} jobs (not in the file; a '—' that needs them means missing, not \
             'no jump'): {}",
            summary.missing_jobs.len(),
            summary.jobs_in_map,
            ids.join(", ")
        );
    }
    println!();
    println!("wrote {}", summary.output);
    for figure in &summary.figures {
        println!("wrote {figure}");
    }
    Ok(())
}

/// The footnote of the table's `unstable` column: every settled speed on a steady branch
/// the linearisation calls unstable, with the `--json` names of its numbers.
fn print_unstable_states(summary: &Summary) {
    let mut any = false;
    for row in &summary.grid {
        for speed in row
            .speeds
            .iter()
            .filter(|s| s.on_unstable_branch == Some(true))
        {
            let number = |v: Option<f64>, format: fn(f64) -> String| {
                v.map(format).unwrap_or_else(|| "—".into())
            };
            let leave = match (speed.time_to_leave_s, speed.branch_distance) {
                (Some(t), _) => format!("{t:.3}"),
                (None, Some(0.0)) => "∞ (exactly symmetric)".into(),
                _ => "—".into(),
            };
            println!(
                "  * grid {} {} {:.6}: on unstable steady {} (branch {}), growth_rate_per_s {}, branch_distance {}, time_to_leave_s {}",
                row.grid_idx,
                speed.direction,
                speed.spin_rad_per_s,
                speed.branch_regime,
                number(speed.on_branch.map(|b| b as f64), |b| format!("{b}")),
                number(speed.growth_rate_per_s, |g| format!("{g:+.4}")),
                number(speed.branch_distance, |d| format!("{d:.3e}")),
                leave
            );
            any = true;
        }
    }
    if any {
        println!(
            "    (time_to_leave_s = ln({} / branch_distance) / growth_rate_per_s: when the state would leave the branch; docs/sweep.md)",
            rub_sweep::DEPARTURE_DISTANCE
        );
    }
}
