//! `rubsim regions`: its arguments, the call of [`rubsim::regions::execute`] and the
//! table (or `--json`) of whirl bands, whip and mixed solutions it prints.

use clap::Args;
use rubsim::regions::{execute, Summary};

/// Arguments of `rubsim regions`.
#[derive(Debug, Args)]
pub struct RegionsArgs {
    #[command(flatten)]
    common: super::CommonArgs,
}

/// Runs `rubsim regions`.
pub fn run(args: RegionsArgs) -> anyhow::Result<()> {
    let summary = args.common.run_on_case("regions", execute)?;
    super::print_json_or_table(&summary, args.common.json, print_table)
}

fn print_table(summary: &Summary) {
    println!(
        "rubsim regions: {} ({} contact)",
        summary.written.case, summary.contact_law
    );
    println!("R/C per contact: {:?}", summary.radius_to_clearance);
    let pinned: Vec<String> = summary
        .pinned_precession_at_rest_rad_per_s
        .iter()
        .map(|p| format!("{p:.6}"))
        .collect();
    println!("pinned precessions at rest (rad/s): {}", pinned.join(", "));
    println!();
    println!("whirl bands (rolling at every contact):");
    if let Some(note) = &summary.whirl_note {
        println!("  {note}");
    } else if summary.whirl_bands.is_empty() {
        println!("  none in the scanned range");
    } else {
        println!(
            "  {:<16} {:>14} {:>14} {:>14} {:>14}",
            "case", "W min (rad/s)", "W max (rad/s)", "spin min", "spin max"
        );
        for band in &summary.whirl_bands {
            println!(
                "  {:<16} {:>14.6} {:>14.6} {:>14.6} {:>14.6}",
                band.case,
                band.backward_precession_min_rad_per_s,
                band.backward_precession_max_rad_per_s,
                band.spin_min_rad_per_s,
                band.spin_max_rad_per_s
            );
        }
    }
    println!();
    println!("whip solutions (every contact slipping):");
    if summary.whip.is_empty() {
        println!("  none in the scanned range");
    }
    for whip in &summary.whip {
        let phases: Vec<String> = whip
            .relative_phases_deg
            .iter()
            .map(|p| format!("{p:.1}"))
            .collect();
        let normal: Vec<String> = whip
            .normal_force_n
            .iter()
            .map(|n| format!("{n:.4e}"))
            .collect();
        println!(
            "  W = {:.6} rad/s, phases [{}] deg, N [{}] N, exists above spin {:.6} rad/s (residual {:.1e})",
            whip.backward_precession_rad_per_s,
            phases.join(", "),
            normal.join(", "),
            whip.minimum_spin_rad_per_s,
            whip.residual
        );
    }
    if !summary.mixed_bands.is_empty() {
        println!();
        println!("mixed bands (one contact rolling, the others slipping):");
        for band in &summary.mixed_bands {
            println!(
                "  {:<18} W {:.6}..{:.6} rad/s, spin {:.6}..{:.6} rad/s",
                band.case,
                band.backward_precession_min_rad_per_s,
                band.backward_precession_max_rad_per_s,
                band.spin_min_rad_per_s,
                band.spin_max_rad_per_s
            );
        }
    }
    println!();
    println!("wrote {}", summary.written.output);
    for figure in &summary.written.figures {
        println!("wrote {figure}");
    }
}
