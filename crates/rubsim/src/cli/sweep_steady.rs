//! The steady part of a sweep map's printed summary: the steady branches' predicted
//! jumps beside the sweep's, and their convergence in `v_ε`.

use rubsim::sweep::GridSummary;

/// The steady branches' predicted jumps of one grid point beside the simulated ones, each
/// with its distance from the simulated jump in speed steps (the sweep's spacing near it).
pub(super) fn print_steady_prediction(row: &GridSummary) {
    if row.steady_prediction != "predicted" {
        println!(
            "  grid {}: steady branches: no prediction ({})",
            row.grid_idx, row.steady_prediction
        );
        return;
    }
    let step = |spin: f64, direction: &str| {
        let mut spins: Vec<f64> = row
            .speeds
            .iter()
            .filter(|s| s.direction == direction)
            .map(|s| s.spin_rad_per_s)
            .collect();
        spins.sort_by(f64::total_cmp);
        spins
            .windows(2)
            .min_by(|a, b| {
                let centre = |w: &[f64]| (0.5 * (w[0] + w[1]) - spin).abs();
                centre(a).total_cmp(&centre(b))
            })
            .map(|w| w[1] - w[0])
    };
    let periodic = row.steady_method == rub_sweep::periodic::METHOD;
    println!(
        "  grid {}: steady prediction by {}",
        row.grid_idx,
        if row.steady_method.is_empty() {
            rub_sweep::steady::METHOD
        } else {
            &row.steady_method
        }
    );
    // Periodic orbits predict where the forced response jumps: compared with the largest
    // step of the settled amplitude, not with the whirl boundary.
    let amplitude_step = |direction: &str| {
        row.largest_amplitude_step
            .iter()
            .find(|s| s.direction == direction)
    };
    // The simulated jump of `direction` a prediction is compared with: its label-change
    // jump `label_change`, or for periodic orbits the largest amplitude step.
    let simulated = |direction: &str, label_change: Option<f64>| {
        if periodic {
            amplitude_step(direction).map(|s| s.midpoint_rad_per_s)
        } else {
            label_change
        }
    };
    for (name, jumps, simulated, direction) in [
        (
            "jump-up",
            &row.predicted_jump_up,
            simulated("up", row.jump_up_rad_per_s),
            "up",
        ),
        (
            "jump-down",
            &row.predicted_jump_down,
            simulated("down", row.jump_down_rad_per_s),
            "down",
        ),
    ] {
        if periodic {
            if let Some(s) = amplitude_step(direction) {
                println!(
                    "  grid {}: {direction} sweep: largest step of the settled |d| {:.6} -> {:.6} ({:+.1} %)",
                    row.grid_idx,
                    s.from_spin_rad_per_s,
                    s.to_spin_rad_per_s,
                    100.0 * s.relative_change
                );
            }
        }
        if jumps.is_empty() && periodic {
            println!(
                "  grid {}: periodic orbits predict no {name} (no stable segment of the synchronous orbits ends {} in range)",
                row.grid_idx,
                if name == "jump-up" { "rising" } else { "falling" }
            );
            continue;
        }
        if jumps.is_empty() {
            println!(
                "  grid {}: steady branches predict no {name} (no stable steady {} in range)",
                row.grid_idx,
                if name == "jump-up" { "whirl" } else { "whip" }
            );
            continue;
        }
        let listed: Vec<String> = jumps
            .iter()
            .map(|j| {
                let mut text = format!("{:.6} ({}", j.spin_rad_per_s, j.kind);
                if j.kind == "continuous" {
                    text += &format!(", stable until {:.6}", j.stable_until_rad_per_s);
                }
                text + ")"
            })
            .collect();
        let comparison = simulated
            .and_then(|sim| {
                let nearest = jumps.iter().min_by(|a, b| {
                    (a.spin_rad_per_s - sim)
                        .abs()
                        .total_cmp(&(b.spin_rad_per_s - sim).abs())
                })?;
                let h = step(sim, direction)?;
                Some(format!(
                    "; simulated {sim:.6}{}, nearest prediction {:+.2} steps from it",
                    if periodic { " (largest |d| step)" } else { "" },
                    (nearest.spin_rad_per_s - sim) / h
                ))
            })
            .unwrap_or_default();
        println!(
            "  grid {}: steady branches predict {name} {}{comparison}",
            row.grid_idx,
            listed.join(", ")
        );
    }
    for c in &row.predicted_coexistence_rad_per_s {
        println!(
            "  grid {}: stable steady solutions coexist (hysteresis possible) {:.6}–{:.6}",
            row.grid_idx, c[0], c[1]
        );
    }
    print_convergence(row);
    if !row.steady_start_fallback_rad_per_s.is_empty() {
        let listed: Vec<String> = row
            .steady_start_fallback_rad_per_s
            .iter()
            .map(|(d, s)| format!("{d} {s:.6}"))
            .collect();
        println!(
            "  grid {}: start = \"steady\": no stable steady solution, rolling start at {}",
            row.grid_idx,
            listed.join(", ")
        );
    }
}

/// The steady prediction's verdicts per friction level, every changing one flagged.
pub(super) fn print_convergence(row: &GridSummary) {
    let c = &row.predicted_convergence;
    if !c.message.is_empty() {
        println!(
            "  grid {}: steady verdicts per friction level: none ({})",
            row.grid_idx, c.message
        );
        return;
    }
    let levels: Vec<&str> = c.levels.iter().map(|l| l.level.as_str()).collect();
    if levels == ["exact"] {
        println!(
            "  grid {}: steady verdicts: exact friction limit by construction (friction_law = \"coulomb\", no v_eps)",
            row.grid_idx
        );
        return;
    }
    let changed = c
        .levels
        .iter()
        .flat_map(|l| &l.verdicts)
        .filter(|v| v.changed)
        .count();
    println!(
        "  grid {}: steady verdicts at {} (match within {:.6} rad/s): {}",
        row.grid_idx,
        levels.join(", "),
        c.spin_tolerance_rad_per_s.unwrap_or(f64::NAN),
        if changed == 0 {
            "the same at every level".to_string()
        } else {
            format!("{changed} verdict(s) change between levels")
        }
    );
    for level in &c.levels {
        let listed: Vec<String> = level
            .verdicts
            .iter()
            .map(|v| {
                if v.changed {
                    format!("{} CHANGES: none at {}", v.text, v.missing_at.join(", "))
                } else {
                    v.text.clone()
                }
            })
            .collect();
        println!(
            "  grid {}:   {}: {}",
            row.grid_idx,
            level.level,
            if listed.is_empty() {
                "no stable steady solution in range".to_string()
            } else {
                listed.join("; ")
            }
        );
    }
}
