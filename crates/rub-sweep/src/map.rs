//! Parallel maps: every job is an independent sweep, run on a rayon pool of exactly the
//! requested thread count. Workers send progress and finished sweeps over a channel; the
//! calling thread alone talks to the [`SweepSink`] (so the sink need not be `Send`), as
//! each sweep finishes (the IO layer persists it at once). The returned `Vec` is in job-id
//! order whatever the completion order, and every number in it depends only on its job:
//! results do not depend on the thread count.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use crate::error::{Result, SweepError};
use crate::plan::SweepJob;
use crate::run::{run_sweep_with_progress, SweepResult};

/// Receives a map's output on the calling thread.
pub trait SweepSink {
    /// A sweep finished (completed or failed): persist it now.
    fn on_sweep_done(&mut self, result: &SweepResult);
    /// Progress: job `job_id` finished speed `speed_idx` at `spin` (rad/s).
    fn on_speed_done(&mut self, _job_id: usize, _speed_idx: usize, _spin: f64) {}
}

/// A sink that keeps nothing (the results come back from [`run_map`] anyway).
#[derive(Debug, Clone, Copy, Default)]
pub struct NullSink;

impl SweepSink for NullSink {
    fn on_sweep_done(&mut self, _result: &SweepResult) {}
}

enum Message {
    Speed {
        job_id: usize,
        speed_idx: usize,
        spin: f64,
    },
    Done(Box<SweepResult>),
}

/// Runs every job whose id is not in `completed` on `threads` threads, delivering each
/// finished sweep to `sink` as it finishes; returns the results of the jobs run, in job-id
/// order. A failed sweep is a result with [`SweepResult::failure`] set; the map continues.
pub fn run_map(
    jobs: &[SweepJob],
    threads: usize,
    completed: &BTreeSet<usize>,
    sink: &mut dyn SweepSink,
) -> Result<Vec<SweepResult>> {
    run_map_until(jobs, threads, completed, sink, &AtomicBool::new(false))
}

/// [`run_map`] that starts no new sweep once `stop` is set (by a signal handler, or by
/// the sink when it can no longer persist): the sweeps already running finish and are
/// delivered, the jobs not started are left out of the result.
pub fn run_map_until(
    jobs: &[SweepJob],
    threads: usize,
    completed: &BTreeSet<usize>,
    sink: &mut dyn SweepSink,
    stop: &AtomicBool,
) -> Result<Vec<SweepResult>> {
    if threads == 0 {
        return Err(SweepError::Threads { threads });
    }
    let mut seen = BTreeSet::new();
    for job in jobs {
        if !seen.insert(job.job_id) {
            return Err(SweepError::DuplicateJob { job_id: job.job_id });
        }
    }
    // Longest sweeps first (most speeds; ties by job id), handed out one at a time from
    // a shared queue: the longest-processing-time rule, so no thread idles at the end
    // while another runs a long sweep. Results are keyed by job id, so the schedule never
    // shows in the output.
    let mut pending: Vec<&SweepJob> = jobs
        .iter()
        .filter(|job| !completed.contains(&job.job_id))
        .collect();
    pending.sort_by_key(|job| {
        (
            std::cmp::Reverse(job.settings.speeds(job.direction).len()),
            job.job_id,
        )
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|error| SweepError::ThreadPool {
            threads,
            message: error.to_string(),
        })?;
    let (sender, receiver) = mpsc::channel::<Message>();
    let mut results = BTreeMap::new();
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let pending = &pending;
        let next = &next;
        scope.spawn(move || {
            pool.scope(|workers| {
                for _ in 0..threads {
                    let sender = sender.clone();
                    workers.spawn(move |_| loop {
                        if stop.load(Ordering::SeqCst) {
                            break;
                        }
                        let position = next.fetch_add(1, Ordering::Relaxed);
                        let Some(job) = pending.get(position) else {
                            break;
                        };
                        let job_id = job.job_id;
                        let mut progress = |speed_idx: usize, spin: f64| {
                            let _ = sender.send(Message::Speed {
                                job_id,
                                speed_idx,
                                spin,
                            });
                        };
                        let result = run_sweep_with_progress(job, &mut progress);
                        let _ = sender.send(Message::Done(Box::new(result)));
                    });
                }
                drop(sender);
            });
        });
        for message in receiver {
            match message {
                Message::Speed {
                    job_id,
                    speed_idx,
                    spin,
                } => sink.on_speed_done(job_id, speed_idx, spin),
                Message::Done(result) => {
                    sink.on_sweep_done(&result);
                    results.insert(result.job_id, *result);
                }
            }
        }
    });
    Ok(results.into_values().collect())
}
