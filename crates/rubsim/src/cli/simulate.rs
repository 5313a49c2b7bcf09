//! `rubsim simulate`: its arguments, the progress bar on simulated time, the call of
//! [`rubsim::simulate::execute_observed`] and the summary (or `--json`) it prints.

use clap::Args;
use rub_dynamics::SpinProfile;
use rubsim::simulate::{execute_observed, RunProgress, Summary};
use rubsim::{load_case, InputError};

/// Arguments of `rubsim simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    common: super::CommonArgs,
    /// Override the spin of `[simulate]` (rad/s).
    #[arg(long)]
    spin_rad_per_s: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `rubsim simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let case = load_case(args.common.config.as_ref())?;
    let mut settings = case.simulate.clone().ok_or_else(|| {
        InputError(format!(
            "{}: no [simulate] section (see docs/config.md)",
            case.name
        ))
    })?;
    if let Some(spin) = args.spin_rad_per_s {
        if !(spin.is_finite() && spin >= 0.0) {
            return Err(InputError(format!(
                "--spin-rad-per-s = {spin}: must be finite and >= 0"
            ))
            .into());
        }
        settings.spin = Some(SpinProfile::Constant { spin });
    }
    let output = args.common.output_path(&case.name, "simulate", false)?;
    let mut bar = Bar::new(args.quiet);
    let done = execute_observed(
        &case,
        &settings,
        &output,
        &super::run_options(&args.common),
        &mut bar,
    );
    bar.bar.finish_and_clear();
    let (summary, warnings) = done?;
    super::print_warnings(&warnings);
    print_summary(&summary, args.common.json)
}

/// The progress bar of `rubsim simulate` on simulated time, in the style of the
/// transient sweep's bars (hidden with `--quiet` or when stderr is not a terminal).
struct Bar {
    bar: indicatif::ProgressBar,
    /// Simulated time (s) of the next update: the bar moves every thousandth of the run,
    /// so a run of millions of samples redraws it at most a thousand times.
    next: f64,
    tick: f64,
    /// The spin shown, in units of its last printed digit: the message is rebuilt (and
    /// redrawn) only when the text would change.
    shown_spin: f64,
}

impl Bar {
    fn new(quiet: bool) -> Self {
        use std::io::IsTerminal;
        let target = if quiet || !std::io::stderr().is_terminal() {
            indicatif::ProgressDrawTarget::hidden()
        } else {
            indicatif::ProgressDrawTarget::stderr()
        };
        let bar = indicatif::ProgressBar::with_draw_target(Some(0), target);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "  {prefix:<12} {bar:24} {pos}/{len} ms simulated, {elapsed} elapsed, ETA {eta} {msg}",
            )
            .expect("valid template"),
        );
        bar.set_prefix("simulate");
        Self {
            bar,
            next: 0.0,
            tick: f64::INFINITY,
            shown_spin: f64::NAN,
        }
    }
}

impl RunProgress for Bar {
    fn start(&mut self, end_time: f64) {
        self.bar.set_length((end_time * 1000.0).round() as u64);
        self.tick = end_time / 1000.0;
        self.next = 0.0;
    }
    fn sample(&mut self, time: f64, spin: f64) {
        if time >= self.next {
            self.next = time + self.tick;
            self.bar.set_position((time * 1000.0) as u64);
            let shown = (spin * 1e4).round();
            if shown != self.shown_spin {
                self.shown_spin = shown;
                self.bar.set_message(format!("Ω = {spin:.4} rad/s"));
            }
        }
    }
}

fn print_summary(summary: &Summary, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        println!(
            "rubsim simulate: {} at mean spin {:.6} rad/s",
            summary.written.case, summary.mean_spin_rad_per_s
        );
        println!(
            "integrated 0..{} s with {} ({} steps, {} rejections, {} RHS calls{}); analysed from {} s",
            summary.resolved.duration,
            summary.solver,
            summary.steps,
            summary.rejections,
            summary.rhs_calls,
            summary.switched_at_s.map(|t| format!(", switched to the implicit method at t = {t:.4} s")).unwrap_or_default(),
            summary.resolved.window_start
        );
        if let Some(reason) = &summary.method_reason {
            println!("automatic method: {reason}");
        }
        println!(
            "contact stiffness {:e} N/m^n; friction {}",
            summary.resolved.contact_stiffness, summary.slip_rule
        );
        println!(
            "tolerances: relative {:e}, absolute {:e} m; {}",
            summary.resolved.relative_tolerance,
            summary.resolved.absolute_tolerance,
            summary.tolerance_rule
        );
        if let (Some(basis), Some(coordinates), Some(error)) = (
            summary.resolved.reduction_basis,
            summary.resolved.reduction_coordinates,
            summary.reduction_error,
        ) {
            println!(
                "modal reduction ({basis}, {coordinates} coordinates): contact-receptance error {:.3e} over [0, cut-off/2], {error:.3e} over [0, cut-off]{}",
                summary.resolved.reduction_error_half_band.unwrap_or(f64::NAN),
                match (
                    summary.resolved.reduction_loaded_frequency_rad_per_s,
                    summary.resolved.reduction_error_to_loaded,
                ) {
                    (Some(loaded), Some(to_loaded)) => format!(
                        ", {to_loaded:.3e} up to the contact-loaded frequency {loaded:.4e} rad/s (reduced model {:.4e})",
                        summary
                            .resolved
                            .reduction_reduced_loaded_frequency_rad_per_s
                            .unwrap_or(f64::NAN)
                    ),
                    _ => String::new(),
                }
            );
        }
        println!();
        println!("system state: {}", summary.regime);
        if summary.regime == rub_dynamics::Regime::ModulatedWhip.name() {
            for contact in &summary.contacts {
                println!(
                    "  {}: precession {:.6} to {:.6} rad/s, rolling on {:.1} % of the samples in contact (modulated whip: ≥ {} %, physics.md §4)",
                    contact.name,
                    contact.precession_range_rad_per_s[0],
                    contact.precession_range_rad_per_s[1],
                    100.0 * contact.rolling_fraction,
                    100.0 * rub_dynamics::MODULATED_WHIP_ROLLING_FRACTION
                );
            }
        }
        println!(
            "  {:<12} {:<18} {:>14} {:>14} {:>11} {:>9} {:>9} {:>12} {:>12} {:>8} {:>12}",
            "contact",
            "state",
            "ω (rad/s)",
            "−ΩR/|d|",
            "slip ratio",
            "ρ",
            "contact",
            "mean |d| (m)",
            "mean N (N)",
            "|F_t|/μN",
            "torque (N m)"
        );
        for contact in &summary.contacts {
            println!(
                "  {:<12} {:<18} {:>14.6} {:>14.6} {:>11.3e} {:>9.5} {:>9.3} {:>12.5e} {:>12.5e} {:>8.4} {:>12.5e}",
                contact.name,
                contact.regime,
                contact.mean_precession_rad_per_s,
                contact.rolling_precession_rad_per_s,
                contact.slip_ratio,
                contact.rho,
                contact.contact_fraction,
                contact.mean_displacement_m,
                contact.mean_normal_force_n,
                contact.friction_utilisation,
                contact.mean_spin_torque_n_m
            );
        }
        println!(
            "spin torque of friction: {:.5e} N m in total (positive drives the spin, negative brakes it)",
            summary.spin_torque_n_m
        );
        match summary.precession_locked {
            Some(true) => println!(
                "the contacts precess at one frequency (within {} relative)",
                rub_dynamics::FREQUENCY_LOCK_TOLERANCE
            ),
            Some(false) => println!(
                "the contacts precess at DIFFERENT frequencies (ω above): the phase of d2/d1 is not steady"
            ),
            None => {}
        }
        if let Some(phase) = summary.phase_second_to_first_deg {
            println!("phase of d2/d1: {phase:.2} deg (0 cylindrical, 180 conical)");
        }
        if let Some(spin) = &summary.free_spin {
            let e = &spin.energy;
            println!();
            println!(
                "free spin (drive {}, I_p = {:e} kg m^2): Ω {:.6} → {:.6} rad/s{}",
                spin.drive,
                spin.polar_inertia_kg_m2,
                spin.start_spin_rad_per_s,
                spin.final_spin_rad_per_s,
                spin.drive_equilibrium_rad_per_s
                    .map(|s| format!(" (drive alone settles at {s:.6} rad/s)"))
                    .unwrap_or_default()
            );
            println!(
                "energy (J): drive {:.6e}, bearing {:.6e}, friction on spin {:.6e}, friction lateral {:.6e}, normal contact {:.6e}, dampers −{:.6e}",
                e.drive_work_j, e.bearing_work_j, e.friction_spin_work_j, e.friction_lateral_work_j, e.normal_work_j, e.damper_dissipation_j
            );
            println!(
                "  change: lateral kinetic {:.6e}, potential {:.6e}, spin kinetic {:.6e}; balance residual {:.3e} ({:.2e} of the terms)",
                e.lateral_kinetic_change_j, e.potential_change_j, e.spin_kinetic_change_j, e.residual_j, e.relative_residual
            );
            if !spin.track.is_empty() {
                let show = |v: Option<f64>| {
                    v.map(|s| format!("{s:.4} rad/s"))
                        .unwrap_or_else(|| "not crossed".into())
                };
                println!(
                    "transient ({} windows): leaves whirl rising at {}, re-enters whirl falling at {}",
                    spin.track.len(),
                    show(spin.transient_jump_up_rad_per_s),
                    show(spin.transient_jump_down_rad_per_s)
                );
            }
        }
        println!();
        println!("wrote {}", summary.written.output);
        for figure in &summary.written.figures {
            println!("wrote {figure}");
        }
    }
    Ok(())
}
