//! `rubsim sweep` and `rubsim merge`: their arguments, the progress bars, the resume
//! hint and stop on a signal, the calls of [`rubsim::sweep::execute`],
//! [`rubsim::sweep::merge_execute`] and [`rubsim::transient::execute`], and the exit
//! on failed sweeps. The printed tables are in `sweep_table.rs` and `sweep_steady.rs`.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rubsim::sweep::{
    execute, merge_execute, MapStart, MergeOptions, SweepEnd, SweepObserver, SweepOptions,
};
use rubsim::{command_line, load_case, InputError};

use super::sweep_table::print_summary;

/// Arguments of `rubsim sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    common: super::CommonArgs,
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
    /// `[sweep] mode = "transient"`: a stepped-sweep map (HDF5 from `rubsim sweep`)
    /// whose jumps are shown beside the transient's.
    #[arg(long)]
    stepped: Option<PathBuf>,
    /// With `--stepped`: its grid point (needed when the map has more than one).
    #[arg(long, requires = "stepped")]
    stepped_grid: Option<usize>,
    /// With `--stepped`: read a map of another model (or one that records no model
    /// digest) with a warning instead of refusing it.
    #[arg(long, requires = "stepped")]
    allow_foreign_map: bool,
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

/// The progress bars of `rubsim sweep` (hidden with `--quiet` or off a terminal).
struct Bars {
    quiet: bool,
    bars: MultiProgress,
    overall: ProgressBar,
    running: std::collections::BTreeMap<usize, ProgressBar>,
    speeds_per_job: usize,
    labels: std::collections::BTreeMap<usize, String>,
}

impl SweepObserver for Bars {
    fn note(&mut self, message: String) {
        eprintln!("rubsim: {message}");
    }

    fn start(&mut self, map: MapStart) {
        let MapStart {
            pending,
            speeds_per_job,
            threads,
            labels,
        } = map;
        let target = if self.quiet || !std::io::stderr().is_terminal() {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        self.bars = MultiProgress::with_draw_target(target);
        self.overall = self
            .bars
            .add(ProgressBar::new((pending * speeds_per_job) as u64));
        self.overall.set_style(
            ProgressStyle::with_template(
                "{prefix:<38} {bar:24} {pos}/{len} speeds, {elapsed} elapsed, ETA {eta}",
            )
            .expect("valid template"),
        );
        self.overall
            .set_prefix(format!("{pending} sweeps on {threads} threads"));
        self.speeds_per_job = speeds_per_job;
        self.labels = labels;
    }

    fn speed_done(&mut self, job_id: usize, speed_idx: usize, spin: f64) {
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

    fn sweep_done(&mut self, job_id: usize, speeds: usize) {
        if let Some(bar) = self.running.remove(&job_id) {
            bar.finish_and_clear();
        }
        let missing = self.speeds_per_job.saturating_sub(speeds);
        self.overall.inc(missing as u64);
    }
}

/// Runs `rubsim sweep`.
pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let case = load_case(args.common.config.as_ref())?;
    if case.transient.is_some() {
        return run_transient(args, &case, started);
    }
    if args.stepped.is_some() {
        return Err(InputError(format!(
            "--stepped: only a transient sweep ([sweep] mode = \"transient\") shows a stepped sweep's jumps beside its own; {} is a {} sweep",
            case.name,
            match case.sweep.as_ref().map(|s| &s.settings.mode) {
                Some(rub_sweep::SweepMode::Ramp { .. }) => "ramped",
                _ => "stepped",
            }
        ))
        .into());
    }
    // Grid-point errors cite the user's file and the grid axis.
    let origin = args
        .common
        .config
        .as_ref()
        .map(|path| path.display().to_string())
        .unwrap_or_else(|| "embedded default case".to_string());
    let output = args.common.output_path(&case.name, "sweep", true)?;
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
    rubsim::signals::set_resume_hint(format!(
        "every finished sweep is in {out}; continue with: rubsim sweep{config_arg} -o {out} \
         --resume{shard_arg}",
        out = output.display()
    ));
    let options = SweepOptions {
        run: super::run_options(&args.common),
        resume: args.resume,
        retry_failed: args.retry_failed,
        threads: args.threads,
        shard: args.shard.clone(),
        origin,
    };
    let mut bars = Bars {
        quiet: args.quiet,
        bars: MultiProgress::with_draw_target(ProgressDrawTarget::hidden()),
        overall: ProgressBar::hidden(),
        running: Default::default(),
        speeds_per_job: 0,
        labels: Default::default(),
    };
    rubsim::signals::set_graceful(true);
    let ended = execute(&case, &output, &options, &mut bars, &rubsim::signals::STOP);
    rubsim::signals::set_graceful(false);
    bars.overall.finish_and_clear();
    let summary = match ended? {
        SweepEnd::Finished(summary) => summary,
        SweepEnd::Stopped { persisted, jobs } => {
            let (signal, name) = rubsim::signals::received().unwrap_or((2, "SIGINT"));
            return Err(rubsim::signals::Interrupted {
                code: (128 + signal) as u8,
                message: format!(
                    "{name} received: stopped after the running sweeps finished; {persisted} of \
                     {jobs} sweeps are in {}; continue with: rubsim sweep{config_arg} -o {} \
                     --resume{shard_arg}",
                    output.display(),
                    output.display()
                ),
            }
            .into());
        }
    };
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
    let options = MergeOptions {
        run: rubsim::RunOptions {
            force: args.force,
            figures: !args.no_figure,
            command_line: command_line(),
        },
        allow_partial: args.allow_partial,
    };
    let (summary, warnings) = merge_execute(&args.inputs, &args.output, &options)?;
    for warning in &warnings {
        eprintln!("rubsim: merge: warning: {warning}");
    }
    print_summary(&summary, args.json)
}

/// `rubsim sweep` on a transient sweep: the run-up and coast-down with progress bars.
fn run_transient(args: SweepArgs, case: &rub_config::Case, started: Instant) -> anyhow::Result<()> {
    for (flag, given) in [
        ("--resume", args.resume),
        ("--retry-failed", args.retry_failed),
        ("--shard", args.shard.is_some()),
    ] {
        if given {
            return Err(InputError(format!(
                "{flag}: a transient sweep ([sweep] mode = \"transient\") is one run-up and one coast-down written whole at the end; it has no resumable map or shards"
            ))
            .into());
        }
    }
    let output = args.common.output_path(&case.name, "sweep", false)?;
    let config = case.transient.expect("checked by the caller");
    let target = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bars = MultiProgress::with_draw_target(target);
    let bar = |name: &str, transient: Option<rub_config::transient::Transient>| {
        let duration = transient.map_or(0.0, |t| t.duration);
        let bar = bars.add(ProgressBar::new((duration * 1000.0).round() as u64));
        bar.set_style(
            ProgressStyle::with_template(
                "  {prefix:<12} {bar:24} {pos}/{len} ms simulated, {elapsed} elapsed, ETA {eta} {msg}",
            )
            .expect("valid template"),
        );
        bar.set_prefix(name.to_string());
        bar
    };
    let up = bar("run-up", config.run_up);
    let down = bar("coast-down", config.coast_down);
    let progress = |direction: rub_sweep::Direction, time: f64, spin: f64| {
        let bar = match direction {
            rub_sweep::Direction::Up => &up,
            rub_sweep::Direction::Down => &down,
        };
        bar.set_position((time * 1000.0) as u64);
        bar.set_message(format!("Ω = {spin:.4} rad/s"));
    };
    let summary = rubsim::transient::execute(
        case,
        &output,
        &rubsim::transient::TransientOptions {
            run: super::run_options(&args.common),
            threads: args.threads,
            stepped: args.stepped.clone(),
            stepped_grid: args.stepped_grid,
            allow_foreign_map: args.allow_foreign_map,
        },
        &progress,
    );
    up.finish_and_clear();
    down.finish_and_clear();
    let summary = summary?;
    super::transient::print_summary(&summary, args.common.json)?;
    if !args.common.json {
        println!("wall time {:.1} s", started.elapsed().as_secs_f64());
    }
    Ok(())
}
