//! `rubsim modes`: its arguments, the call of [`rubsim::modes::execute`] and the table
//! (or `--json`) of the lowest modes it prints.

use clap::Args;
use rubsim::modes::{execute, Summary};

/// Arguments of `rubsim modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    common: super::CommonArgs,
}

/// Runs `rubsim modes`.
pub fn run(args: ModesArgs) -> anyhow::Result<()> {
    let summary = args.common.run_on_case("modes", execute)?;
    super::print_warnings(&summary.warnings);
    super::print_json_or_table(&summary, args.common.json, print_table)
}

fn print_table(summary: &Summary) {
    println!("rubsim modes: {} ({} form)", summary.case, summary.form);
    println!(
        "spin {} to {} rad/s in {} points",
        summary.spin_min_rad_per_s, summary.spin_max_rad_per_s, summary.spin_points
    );
    for model in &summary.models {
        println!();
        println!("{} at spin {:.6} rad/s", model.model, model.spin_rad_per_s);
        println!(
            "  {:<10} {:>16} {:>14}",
            "direction", "freq (rad/s)", "damping ratio"
        );
        for mode in &model.modes {
            println!(
                "  {:<10} {:>16.6} {:>14.6}",
                mode.direction, mode.frequency_rad_per_s, mode.damping_ratio
            );
        }
        if model.modes.is_empty() {
            println!("  (no oscillatory modes: a free body has only rigid-body modes)");
        }
    }
    if let (Some(error), Some(kept), Some(basis)) = (
        summary.reduction_max_relative_error,
        summary.reduction_kept_modes,
        summary.reduction_basis,
    ) {
        println!();
        println!(
            "modal reduction ({basis}): {kept} modes + {} static vectors; max relative contact-receptance error {:.3e} over [0, cut-off/2], {error:.3e} over [0, cut-off]",
            summary.reduction_static_vectors.unwrap_or(0),
            summary.reduction_max_relative_error_half_band.unwrap_or(f64::NAN),
        );
        if let (Some(loaded), Some(to_loaded)) = (
            summary.reduction_loaded_frequency_rad_per_s,
            summary.reduction_max_relative_error_to_loaded,
        ) {
            println!(
                "  contact-loaded frequency {loaded:.4e} rad/s (reduced model {:.4e}); max error up to it {to_loaded:.3e}",
                summary
                    .reduction_reduced_loaded_frequency_rad_per_s
                    .unwrap_or(f64::NAN)
            );
        }
    }
    println!();
    println!("wrote {}", summary.output);
    if let Some(figure) = &summary.figure {
        println!("wrote {figure}");
    }
}
