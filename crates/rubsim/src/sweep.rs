//! `rubsim sweep` and `rubsim merge`: speed-up/speed-down maps over a parameter grid,
//! run in parallel, each finished sweep appended to the map (a `kill -9` leaves a valid
//! file), resumable, shardable for a cluster job array, with progress bars, figures and
//! a jump-up/jump-down summary.

use std::collections::BTreeSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rub_config::sweep::{map_plan, ConfigCaseBuilder};
use rub_io::sweep::{
    jump_rows, read_map, write_map, MapAppender, MapContent, MapHeader, SweepRecord,
};
use rub_sweep::{SweepResult, SweepSink};
use serde::Serialize;

use crate::{command_line, load_case, InputError};

/// Arguments of `rubsim sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    common: crate::CommonArgs,
    /// Continue an interrupted map in the output file: run only the missing sweeps
    /// (failed sweeps are kept as failed unless `--retry-failed`).
    #[arg(long, conflicts_with = "force")]
    resume: bool,
    /// With `--resume`: run the sweeps recorded as failed again (their new results
    /// replace the failures).
    #[arg(long, requires = "resume")]
    retry_failed: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Run the deterministic subset `i/N` of the jobs (job_id mod N = i), for job arrays.
    #[arg(long)]
    shard: Option<String>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

/// Arguments of `rubsim merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard files written by `rubsim sweep --shard i/N` of one config.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The merged map.
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
    /// Print a JSON summary on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Do not write the PNG figures.
    #[arg(long)]
    no_figure: bool,
    /// Write the merge even when jobs of the map are missing from the inputs (they are
    /// marked 0 in the file's `sweep/job_done` and listed in the table).
    #[arg(long)]
    allow_partial: bool,
}

fn parse_shard(text: &str) -> Result<(usize, usize), InputError> {
    let bad = || {
        InputError(format!(
            "--shard {text}: must be i/N with 0 <= i < N, e.g. 0/4"
        ))
    };
    let (index, count) = text.split_once('/').ok_or_else(bad)?;
    let index: usize = index.trim().parse().map_err(|_| bad())?;
    let count: usize = count.trim().parse().map_err(|_| bad())?;
    if count == 0 || index >= count {
        return Err(bad());
    }
    Ok((index, count))
}

/// Persists every finished sweep at once (appended to the map file) and drives the
/// progress bars.
struct FileSink<'a> {
    appender: MapAppender,
    /// Set when a write fails (or by a signal): no new sweep starts.
    stop: &'a std::sync::atomic::AtomicBool,
    content: MapContent,
    n_contacts: usize,
    error: Option<anyhow::Error>,
    /// Sweeps in the file under the real name after the last successful write.
    persisted: usize,
    bars: MultiProgress,
    overall: ProgressBar,
    running: std::collections::BTreeMap<usize, ProgressBar>,
    speeds_per_job: usize,
    labels: std::collections::BTreeMap<usize, String>,
}

impl SweepSink for FileSink<'_> {
    fn on_speed_done(&mut self, job_id: usize, speed_idx: usize, spin: f64) {
        let speeds = self.speeds_per_job as u64;
        let label = self.labels.get(&job_id).cloned().unwrap_or_default();
        let bars = &self.bars;
        let bar = self.running.entry(job_id).or_insert_with(|| {
            let bar = bars.add(ProgressBar::new(speeds));
            bar.set_style(
                ProgressStyle::with_template("  {prefix:<36} {bar:24} {pos}/{len} {msg}")
                    .expect("valid template"),
            );
            bar.set_prefix(label);
            bar
        });
        bar.set_position(speed_idx as u64 + 1);
        bar.set_message(format!("Ω = {spin:.6} rad/s"));
        self.overall.inc(1);
    }

    fn on_sweep_done(&mut self, result: &SweepResult) {
        if let Some(bar) = self.running.remove(&result.job_id) {
            bar.finish_and_clear();
        }
        let record = SweepRecord::from_result(result, self.n_contacts);
        let missing = self.speeds_per_job.saturating_sub(record.spin.len());
        self.overall.inc(missing as u64);
        let job_id = record.job_id;
        self.content.records.retain(|r| r.job_id != job_id);
        self.content.records.push(record);
        self.content.records.sort_by_key(|r| r.job_id);
        if self.error.is_some() {
            // A write already failed: the file keeps the last complete map.
            return;
        }
        match self.appender.append(&self.content, job_id) {
            Ok(()) => self.persisted = self.content.records.len(),
            Err(error) => {
                self.error = Some(error.into());
                self.stop.store(true, std::sync::atomic::Ordering::SeqCst);
            }
        }
    }
}

#[derive(Debug, Serialize)]
struct GridSummary {
    grid_idx: usize,
    axis_values: Vec<f64>,
    jump_up_rad_per_s: Option<f64>,
    jump_down_rad_per_s: Option<f64>,
    hysteresis_rad_per_s: Option<f64>,
    lower_exit_rad_per_s: Option<f64>,
    simulated_whip_precession_rad_per_s: Option<f64>,
    analytic_whirl_windows_rad_per_s: Vec<(String, [f64; 2])>,
    /// The same for the simulation's linear contact spring (physics.md §2.2).
    analytic_contact_stiffness_n_per_m: Option<f64>,
    analytic_compliant_whirl_windows_rad_per_s: Vec<(String, [f64; 2])>,
    analytic_whip_precession_rad_per_s: Option<f64>,
    /// Per sweep direction and speed: state, `δ/C`, total spin torque.
    speeds: Vec<SpeedSummary>,
}

#[derive(Debug, Serialize)]
struct SpeedSummary {
    direction: String,
    spin_rad_per_s: f64,
    regime: String,
    /// State of each contact (open, intermittent, rolling, slipping forward/backward).
    contact_states: Vec<String>,
    /// Mean precession of each contact (rad/s): two contacts may whip at two frequencies.
    precession_rad_per_s: Vec<f64>,
    /// Mean `δ/C` at each contact.
    penetration_to_clearance: Vec<f64>,
    /// Total signed spin torque (N m), positive drives the spin.
    spin_torque_n_m: f64,
    /// Whether the contacts that touch share one precession (two or more touching).
    precession_locked: Option<bool>,
}

#[derive(Debug, Serialize)]
struct Summary {
    case: String,
    output: String,
    figures: Vec<String>,
    axes: Vec<String>,
    jobs_in_map: usize,
    sweeps_in_file: usize,
    failed_sweeps: Vec<(usize, String)>,
    /// Jobs the file should hold but does not (interrupted sweep, partial merge).
    missing_jobs: Vec<MissingJob>,
    grid: Vec<GridSummary>,
}

#[derive(Debug, Serialize)]
struct MissingJob {
    job_id: usize,
    grid_idx: usize,
}

fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

/// Each analytic window with the label of its whirl case (in phase, out of phase, …):
/// `windows[i]` belongs to case `case_idx[i]`; `spins` picks its spin edges.
fn labelled_windows<W>(
    record: &rub_io::sweep::SweepRecord,
    windows: &[W],
    case_idx: &[f64],
    spins: impl Fn(&W) -> [f64; 2],
) -> Vec<(String, [f64; 2])> {
    windows
        .iter()
        .zip(case_idx)
        .map(|(window, case)| {
            let label = record
                .analytic_cases
                .get(*case as usize)
                .cloned()
                .unwrap_or_default();
            (label, spins(window))
        })
        .collect()
}

fn summarise(content: &MapContent, output: &Path, figures: Vec<String>) -> Summary {
    let rows = jump_rows(&content.records);
    Summary {
        case: content.provenance.case_name.clone(),
        output: output.display().to_string(),
        figures,
        axes: content.header.axis_names.clone(),
        jobs_in_map: content.header.n_jobs,
        sweeps_in_file: content.records.len(),
        failed_sweeps: content
            .records
            .iter()
            .filter_map(|r| r.failure.as_ref().map(|f| (r.job_id, f.1.clone())))
            .collect(),
        missing_jobs: rub_io::sweep::missing_jobs(&content.header, &content.records)
            .into_iter()
            .map(|job_id| MissingJob {
                job_id,
                grid_idx: job_id
                    / (content.header.n_jobs / content.header.n_grid_points.max(1)).max(1),
            })
            .collect(),
        grid: rows
            .iter()
            .map(|row| {
                let record = content
                    .records
                    .iter()
                    .find(|r| r.grid_idx == row.grid_idx)
                    .expect("row from records");
                GridSummary {
                    grid_idx: row.grid_idx,
                    axis_values: record.axis_values.clone(),
                    jump_up_rad_per_s: finite(row.jump_up),
                    jump_down_rad_per_s: finite(row.jump_down),
                    hysteresis_rad_per_s: finite(row.hysteresis),
                    lower_exit_rad_per_s: finite(row.lower_exit),
                    simulated_whip_precession_rad_per_s: finite(row.whip_precession),
                    analytic_whirl_windows_rad_per_s: labelled_windows(
                        record,
                        &record.analytic_windows,
                        &record.analytic_window_case,
                        |w| *w,
                    ),
                    analytic_contact_stiffness_n_per_m: finite(record.analytic_contact_stiffness),
                    analytic_compliant_whirl_windows_rad_per_s: labelled_windows(
                        record,
                        &record.analytic_compliant_windows,
                        &record.analytic_compliant_window_case,
                        |w| [w[0], w[1]],
                    ),
                    analytic_whip_precession_rad_per_s: finite(record.analytic_whip),
                    speeds: content
                        .records
                        .iter()
                        .filter(|r| r.grid_idx == row.grid_idx)
                        .flat_map(|r| {
                            (0..r.spin.len()).map(move |idx| SpeedSummary {
                                direction: r.direction.clone(),
                                spin_rad_per_s: r.spin[idx],
                                regime: rub_io::sweep::regime_from_code(r.regime[idx])
                                    .name()
                                    .to_string(),
                                contact_states: r
                                    .contacts
                                    .iter()
                                    .map(|c| {
                                        rub_io::sweep::contact_regime_from_code(c.regime[idx])
                                            .name()
                                            .to_string()
                                    })
                                    .collect(),
                                precession_rad_per_s: r
                                    .contacts
                                    .iter()
                                    .map(|c| c.precession[idx])
                                    .collect(),
                                penetration_to_clearance: r
                                    .contacts
                                    .iter()
                                    .map(|c| c.penetration_ratio[idx])
                                    .collect(),
                                spin_torque_n_m: r.spin_torque[idx],
                                precession_locked: r.precession_locked[idx]
                                    .is_finite()
                                    .then_some(r.precession_locked[idx] == 1.0),
                            })
                        })
                        .collect(),
                }
            })
            .collect(),
    }
}

fn print_summary(summary: &Summary, json: bool) -> anyhow::Result<()> {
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
        "  {:>4} {:<24} {:>11} {:>11} {:>11} {:>11} {:>22} {:>22} {:>8} {:>10} {:>10}",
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
        "W₁ theory"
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
        println!(
            "  {:>4} {:<24} {:>11} {:>11} {:>11} {:>11} {:>22} {:>22} {:>8.4} {:>10} {:>10}",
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
            show(row.analytic_whip_precession_rad_per_s)
        );
    }
    println!(
        "  (spins in rad/s; jump-up: rising, leaves whirl; jump-down: falling, re-enters whirl;"
    );
    println!("   rigid window: analytic whirl with |d| = C; compliant window: the same with the");
    println!(
        "   simulation's linear contact stiffness, |d| = C + N/k_c, the one to compare jumps with;"
    );
    println!("   δ/C max: largest mean penetration over the speeds, per contact in --json)");
    for row in &summary.grid {
        let (Some(jump), Some((_, window))) = (
            row.jump_up_rad_per_s,
            row.analytic_compliant_whirl_windows_rad_per_s.first(),
        ) else {
            continue;
        };
        println!(
            "  grid {}: jump-up {:.6} is {:+.2} % from the compliant upper edge {:.6}{}",
            row.grid_idx,
            jump,
            100.0 * (jump / window[1] - 1.0),
            window[1],
            row.jump_down_rad_per_s
                .map(|down| format!(
                    "; jump-down {:.6} is {:+.2} % from it",
                    down,
                    100.0 * (down / window[1] - 1.0)
                ))
                .unwrap_or_default()
        );
    }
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

/// Draws every figure of a map beside the file.
fn draw_figures(
    output: &Path,
    content: &MapContent,
    clearance: f64,
) -> anyhow::Result<Vec<String>> {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let rows = jump_rows(&content.records);
    let mut figures = Vec::new();
    let case = &content.provenance.case_name;
    for row in rows.iter().take(12) {
        let records: Vec<&SweepRecord> = content
            .records
            .iter()
            .filter(|r| r.grid_idx == row.grid_idx)
            .collect();
        let values: Vec<String> = records[0]
            .axis_values
            .iter()
            .zip(&content.header.axis_names)
            .map(|(v, n)| format!("{n} = {v}"))
            .collect();
        let suffix = if values.is_empty() {
            String::new()
        } else {
            format!(" ({})", values.join(", "))
        };
        let precession = output.with_file_name(format!("{stem}-precession-g{}.png", row.grid_idx));
        rub_io::sweep_figures::precession_png(
            &precession,
            &format!("Precession against speed: {case}{suffix}"),
            &records,
            Some(row),
        )?;
        figures.push(precession.display().to_string());
        let amplitude = output.with_file_name(format!("{stem}-amplitude-g{}.png", row.grid_idx));
        rub_io::sweep_figures::amplitude_torque_png(
            &amplitude,
            &format!("Amplitude and drag torque: {case}{suffix}"),
            &records,
            Some(row),
            clearance,
        )?;
        figures.push(amplitude.display().to_string());
    }
    if let Some(first) = rows.first() {
        for record in content
            .records
            .iter()
            .filter(|r| r.grid_idx == first.grid_idx)
        {
            let cascade = output.with_file_name(format!(
                "{stem}-cascade-g{}-{}.png",
                record.grid_idx, record.direction
            ));
            rub_io::sweep_figures::cascade_png(
                &cascade,
                &format!("Full-spectrum cascade, contact 1: {case}"),
                record,
                &content.header.spectrum_frequency,
            )?;
            figures.push(cascade.display().to_string());
        }
    }
    if !content.header.axis_names.is_empty() {
        let regimes = output.with_file_name(format!("{stem}-regimes.png"));
        rub_io::sweep_figures::regime_map_png(
            &regimes,
            &format!(
                "Regime over {} × speed: {case}",
                content.header.axis_names[0]
            ),
            &content.header,
            &content.records,
        )?;
        figures.push(regimes.display().to_string());
    }
    Ok(figures)
}

/// Runs `rubsim sweep`.
pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let case = load_case(args.common.config.as_ref())?;
    let config = case.sweep.clone().ok_or_else(|| {
        InputError(format!(
            "{}: no [sweep] section (see docs/config.md)",
            case.name
        ))
    })?;
    let plan = map_plan(&config).map_err(|e| InputError(format!("sweep: {e}")))?;
    let builder = ConfigCaseBuilder::new(&case.source, config.slip_reference_spin);
    // Grid-point errors cite the user's file and the grid axis (issue 10).
    let origin = args
        .common
        .config
        .as_ref()
        .map(|path| path.display().to_string())
        .unwrap_or_else(|| "embedded default case".to_string());
    let mut jobs = plan
        .jobs(&builder)
        .map_err(|e| InputError(format!("{origin}: sweep: {e}")))?;
    let shard_label = match &args.shard {
        Some(text) => {
            let (index, count) = parse_shard(text)?;
            jobs = rub_sweep::shard(jobs, index, count)
                .map_err(|e| InputError(format!("sweep: {e}")))?;
            format!("{index}/{count}")
        }
        None => String::new(),
    };
    let threads = match args.threads {
        Some(0) => return Err(InputError("--threads 0: must be >= 1".into()).into()),
        Some(n) => n,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let output = args.common.output_path(&case.name, "sweep", true)?;
    for stale in rub_io::remove_stale_temporaries(&output)? {
        eprintln!(
            "rubsim: removed {} (temporary file of a process no longer running)",
            stale.display()
        );
    }
    let provenance = rub_io::Provenance {
        version: env!("CARGO_PKG_VERSION").to_string(),
        command_line: command_line(),
        command: "sweep".into(),
        case_name: case.name.clone(),
        resolved_config: rub_config::resolved_toml(&case),
        source_config: case.source.clone(),
    };
    let bins = config.settings.spectrum.bins;
    let max_frequency = config.settings.spectrum.max_frequency;
    let header = MapHeader {
        axis_names: plan.axes().iter().map(|a| a.name.clone()).collect(),
        axis_values: plan.axes().iter().map(|a| a.values.clone()).collect(),
        contact_names: case
            .system
            .contacts()
            .iter()
            .map(|c| c.name.clone())
            .collect(),
        n_jobs: plan.n_jobs(),
        n_grid_points: plan.n_grid_points(),
        spectrum_frequency: (0..bins)
            .map(|k| {
                if bins > 1 {
                    -max_frequency + 2.0 * max_frequency * k as f64 / (bins - 1) as f64
                } else {
                    0.0
                }
            })
            .collect(),
        shard: shard_label,
    };
    let mut records = Vec::new();
    if output.exists() {
        if args.resume {
            let previous = read_map(&output)
                .with_context(|| format!("--resume: reading {}", output.display()))?;
            if previous.provenance.source_config != case.source {
                return Err(InputError(format!(
                    "--resume: {} was made from a different config; use --force to start again",
                    output.display()
                ))
                .into());
            }
            if previous.header != header {
                return Err(InputError(format!(
                    "--resume: {} holds a different plan (grid, contacts, spectrum or shard)",
                    output.display()
                ))
                .into());
            }
            records = previous.records;
            let failed: Vec<String> = records
                .iter()
                .filter(|r| r.failure.is_some())
                .map(|r| r.job_id.to_string())
                .collect();
            if !failed.is_empty() {
                if args.retry_failed {
                    eprintln!(
                        "rubsim: --retry-failed: running the {} failed sweeps again (jobs {})",
                        failed.len(),
                        failed.join(", ")
                    );
                } else {
                    eprintln!(
                        "rubsim: keeping the {} failed sweeps as failed (jobs {}); pass \
                         --retry-failed to run them again",
                        failed.len(),
                        failed.join(", ")
                    );
                }
            }
        } else if !args.common.force {
            return Err(InputError(format!(
                "{} exists; pass --force to overwrite it or --resume to continue it",
                output.display()
            ))
            .into());
        }
    }
    let completed: BTreeSet<usize> = records
        .iter()
        .filter(|r| !(args.retry_failed && r.failure.is_some()))
        .map(|r| r.job_id)
        .collect();
    let content = MapContent {
        provenance,
        header,
        records,
    };
    write_map(&output, &content)?;

    let pending = jobs
        .iter()
        .filter(|j| !completed.contains(&j.job_id))
        .count();
    let speeds_per_job = config
        .settings
        .up_speeds
        .len()
        .max(config.settings.down_speeds.len());
    let target = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bars = MultiProgress::with_draw_target(target);
    let overall = bars.add(ProgressBar::new((pending * speeds_per_job) as u64));
    overall.set_style(
        ProgressStyle::with_template(
            "{prefix:<38} {bar:24} {pos}/{len} speeds, {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template"),
    );
    overall.set_prefix(format!("{pending} sweeps on {threads} threads"));
    let labels = jobs
        .iter()
        .map(|job| {
            let values: Vec<String> = job.point.values.iter().map(|v| format!("{v}")).collect();
            (
                job.job_id,
                format!(
                    "job {} {} [{}]",
                    job.job_id,
                    job.direction.name(),
                    values.join(", ")
                ),
            )
        })
        .collect();
    let config_arg = args
        .common
        .config
        .as_ref()
        .map(|p| format!(" {}", p.display()))
        .unwrap_or_default();
    let shard_arg = args
        .shard
        .as_ref()
        .map(|s| format!(" --shard {s}"))
        .unwrap_or_default();
    crate::signals::set_resume_hint(format!(
        "every finished sweep is in {out}; continue with: rubsim sweep{config_arg} -o {out} \
         --resume{shard_arg}",
        out = output.display()
    ));
    let mut sink = FileSink {
        appender: MapAppender::new(&output)?,
        stop: &crate::signals::STOP,
        persisted: content.records.len(),
        content,
        n_contacts: case.system.contacts().len(),
        error: None,
        bars: bars.clone(),
        overall: overall.clone(),
        running: Default::default(),
        speeds_per_job,
        labels,
    };
    crate::signals::set_graceful(true);
    let ran =
        rub_sweep::run_map_until(&jobs, threads, &completed, &mut sink, &crate::signals::STOP);
    crate::signals::set_graceful(false);
    ran.map_err(|e| InputError(format!("sweep: {e}")))?;
    overall.finish_and_clear();
    if let Some(error) = sink.error.take() {
        return Err(error.context(format!(
            "persisting {} (no further sweep was started; the file keeps the last complete \
             map, {} sweeps)",
            output.display(),
            sink.persisted
        )));
    }
    if let Some((signal, name)) = crate::signals::received() {
        return Err(crate::signals::Interrupted {
            code: (128 + signal) as u8,
            message: format!(
                "{name} received: stopped after the running sweeps finished; {} of {} sweeps \
                 are in {}; continue with: rubsim sweep{config_arg} -o {} --resume{shard_arg}",
                sink.persisted,
                jobs.len(),
                output.display(),
                output.display()
            ),
        }
        .into());
    }
    let content = sink.content;
    let clearance = case.system.contacts()[0].clearance;
    let figures = if args.common.no_figure {
        Vec::new()
    } else {
        draw_figures(&output, &content, clearance)?
    };
    let summary = summarise(&content, &output, figures);
    print_summary(&summary, args.common.json)?;
    if !args.common.json {
        println!("wall time {:.1} s", started.elapsed().as_secs_f64());
    }
    if !summary.failed_sweeps.is_empty() {
        anyhow::bail!(
            "{} of {} sweeps failed; each is recorded with its error in {}",
            summary.failed_sweeps.len(),
            summary.sweeps_in_file,
            output.display()
        );
    }
    Ok(())
}

/// Runs `rubsim merge`.
pub fn merge(args: MergeArgs) -> anyhow::Result<()> {
    crate::check_output_file(&args.output)?;
    if args.output.exists() && !args.force {
        return Err(InputError(format!(
            "{} exists; pass --force to overwrite it",
            args.output.display()
        ))
        .into());
    }
    let mut merged: Option<MapContent> = None;
    // Input that brought each job, and the inputs whose jobs were all already there.
    let mut origin: std::collections::BTreeMap<usize, usize> = Default::default();
    let mut duplicated: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
    for (input_idx, input) in args.inputs.iter().enumerate() {
        let content = read_map(input).map_err(|e| InputError(format!("merge: {e}")))?;
        match merged.as_mut() {
            None => {
                for record in &content.records {
                    origin.insert(record.job_id, input_idx);
                }
                merged = Some(content);
            }
            Some(target) => {
                if content.provenance.source_config != target.provenance.source_config {
                    return Err(InputError(format!(
                        "merge: {} was made from a different config than {}",
                        input.display(),
                        args.inputs[0].display()
                    ))
                    .into());
                }
                let mut theirs = content.header.clone();
                theirs.shard = target.header.shard.clone();
                if theirs != target.header {
                    return Err(InputError(format!(
                        "merge: {} holds a different plan than {}",
                        input.display(),
                        args.inputs[0].display()
                    ))
                    .into());
                }
                for record in content.records {
                    match target.records.iter().find(|r| r.job_id == record.job_id) {
                        Some(existing) if !existing.same_numbers(&record) => {
                            return Err(InputError(format!(
                                "merge: job {} differs between {} and {}",
                                record.job_id,
                                args.inputs[origin[&record.job_id]].display(),
                                input.display()
                            ))
                            .into())
                        }
                        Some(_) => duplicated
                            .entry((origin[&record.job_id], input_idx))
                            .or_default()
                            .push(record.job_id),
                        None => {
                            origin.insert(record.job_id, input_idx);
                            target.records.push(record)
                        }
                    }
                }
            }
        }
    }
    for ((first, second), jobs) in &duplicated {
        let ids: Vec<String> = jobs.iter().map(|j| j.to_string()).collect();
        eprintln!(
            "rubsim: merge: warning: {} and {} both hold job{} {} (identical numbers; kept \
             once)",
            args.inputs[*first].display(),
            args.inputs[*second].display(),
            if jobs.len() == 1 { "" } else { "s" },
            ids.join(", ")
        );
    }
    let mut content = merged.expect("clap requires one input");
    content.records.sort_by_key(|r| r.job_id);
    content.header.shard = String::new();
    let missing = rub_io::sweep::missing_jobs(&content.header, &content.records);
    if !missing.is_empty() {
        let ids: Vec<String> = missing.iter().map(|j| j.to_string()).collect();
        if !args.allow_partial {
            return Err(InputError(format!(
                "merge: {} of {} jobs of the map are in none of the inputs (jobs {}): a shard \
                 is missing or unfinished; pass --allow-partial to write a partial map",
                missing.len(),
                content.header.n_jobs,
                ids.join(", ")
            ))
            .into());
        }
        eprintln!(
            "rubsim: merge: warning: --allow-partial: {} of {} jobs missing (jobs {}); they \
             are 0 in sweep/job_done and marked missing in the table",
            missing.len(),
            content.header.n_jobs,
            ids.join(", ")
        );
        content.header.shard = "partial merge".into();
    }
    content.provenance.command_line = command_line();
    write_map(&args.output, &content)?;
    let figures = if args.no_figure {
        Vec::new()
    } else {
        let case = rub_config::parse_case(&content.provenance.source_config)
            .map_err(|e| InputError(format!("merge: embedded config: {e}")))?;
        draw_figures(&args.output, &content, case.system.contacts()[0].clearance)?
    };
    print_summary(&summarise(&content, &args.output, figures), args.json)
}
