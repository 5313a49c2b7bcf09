//! Map-file I/O of a long sweep map: the total time and final size
//! of persisting `n` finished sweeps one by one, the way `rubsim sweep` does.
//!
//! * `append`: [`write_map`] of the empty map, then [`MapAppender::append`] per sweep
//!   (this revision's `rubsim sweep`);
//! * `rewrite`: [`write_map`] of the whole map after every sweep (what `rubsim sweep`
//!   did up to b28850f; `scripts/map-io-bench.sh` runs it on b28850f itself).
//!
//! The sweeps are synthetic and tiny (5 speeds, 16 spectrum bins, 2 contacts: about
//! 20 kB each in the file), so the integration costs nothing and only the file I/O is
//! timed: wall time, fsyncs included, on the folder given (default: the system temp
//! folder). Not a criterion bench: one run of a 2000-sweep rewrite takes hours, so each
//! configuration runs once and prints one table row.
//!
//! Run: `cargo bench -p rubsim-benches --bench map_io -- <append|rewrite> <n> [folder]`
//! (without arguments: `append 200` in the system temp folder).

use std::path::PathBuf;
use std::time::Instant;

use rub_io::sweep::{write_map, ContactColumns, MapContent, MapHeader, SweepRecord};
use rub_io::Provenance;

const N_SPEEDS: usize = 5;
const BINS: usize = 16;
const N_CONTACTS: usize = 2;

/// A synthetic finished sweep, numbers made from the job id.
fn record(job_id: usize) -> SweepRecord {
    let values = |scale: f64| -> Vec<f64> {
        (0..N_SPEEDS)
            .map(|k| scale * (job_id as f64 + 1.0) + k as f64)
            .collect()
    };
    let regime: Vec<f64> = (0..N_SPEEDS)
        .map(|k| if k < N_SPEEDS / 2 { 2.0 } else { 3.0 })
        .collect();
    let contact = ContactColumns {
        precession: values(-0.1),
        slip_ratio: values(0.01),
        amplitude: values(1e-4),
        contact_fraction: vec![1.0; N_SPEEDS],
        normal_force: values(10.0),
        friction_force: values(3.0),
        drag_torque: values(0.3),
        rolling_ratio: values(0.02),
        regime: regime.clone(),
        spin_torque: values(0.1),
        friction_utilisation: values(0.05),
        penetration_ratio: values(1e-3),
        rolling_fraction: vec![0.0; N_SPEEDS],
        precession_min: values(-0.11),
        precession_max: values(-0.09),
    };
    SweepRecord {
        job_id,
        grid_idx: job_id / 2,
        direction: if job_id.is_multiple_of(2) {
            "up"
        } else {
            "down"
        }
        .to_string(),
        axis_values: vec![job_id as f64],
        spin: (0..N_SPEEDS).map(|k| 0.02 + 0.001 * k as f64).collect(),
        mean_spin: values(0.001),
        settle_time: values(1.0),
        stationary: vec![1.0; N_SPEEDS],
        regime,
        phase: values(0.0),
        spin_torque: values(0.2),
        precession_locked: vec![1.0; N_SPEEDS],
        steps: values(100.0),
        rhs_calls: values(700.0),
        solver: vec!["bdf".to_string(); N_SPEEDS],
        method_reason: vec![String::new(); N_SPEEDS],
        slip_scale: 8e-6,
        relative_tolerance: 1e-7,
        absolute_tolerance: 1e-9,
        contacts: vec![contact; N_CONTACTS],
        spectrum: (0..N_SPEEDS * BINS).map(|k| k as f64 * 1e-6).collect(),
        spectrum_bins: BINS,
        failure: None,
        analytic_windows: vec![[0.018, 0.031]],
        analytic_window_case: vec![0.0],
        analytic_cases: vec!["single contact".to_string()],
        analytic_case_whip: vec![0.6],
        analytic_whip: 0.6,
        analytic_pinned: vec![-0.7, 0.7],
        analytic_radius_to_clearance: 100.0,
        analytic_contact_stiffness: 1e6,
        analytic_compliant_windows: vec![[0.018, 0.03, 0.5, 0.6]],
        analytic_compliant_window_case: vec![0.0],
        analytic_message: String::new(),
        steady: Default::default(),
    }
}

fn empty_map(n_jobs: usize) -> MapContent {
    MapContent {
        provenance: Provenance {
            version: "bench".into(),
            command_line: "map_io".into(),
            command: "sweep".into(),
            case_name: "synthetic".into(),
            resolved_config: "name = \"synthetic\"".into(),
            source_config: "name = \"synthetic\"".into(),
        },
        header: MapHeader {
            axis_names: vec!["contacts[*].friction_coefficient".into()],
            axis_values: vec![(0..n_jobs.div_ceil(2)).map(|g| g as f64).collect()],
            contact_names: vec!["left".into(), "right".into()],
            n_jobs,
            n_grid_points: n_jobs.div_ceil(2),
            spectrum_frequency: (0..BINS).map(|k| k as f64).collect(),
            shard: String::new(),
            model_digest: String::new(),
        },
        records: Vec::new(),
    }
}

/// The whole map rewritten after every sweep.
fn rewrite(path: &std::path::Path, n: usize) {
    let mut content = empty_map(n);
    write_map(path, &content).unwrap();
    for job_id in 0..n {
        content.records.push(record(job_id));
        write_map(path, &content).unwrap();
    }
}

/// Each sweep appended.
fn append(path: &std::path::Path, n: usize) {
    let mut content = empty_map(n);
    write_map(path, &content).unwrap();
    let mut appender = rub_io::sweep::MapAppender::new(path).unwrap();
    for job_id in 0..n {
        content.records.push(record(job_id));
        appender.append(&content, job_id).unwrap();
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    // Without arguments (`cargo bench -p rubsim-benches` runs every bench): a short
    // append run.
    let mode = args
        .first()
        .map(String::as_str)
        .unwrap_or("append")
        .to_string();
    let n: usize = args
        .get(1)
        .map(|n| n.parse().expect("n: a number of sweeps"))
        .unwrap_or(200);
    let folder = args
        .get(2)
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let path = folder.join(format!("map-io-{mode}-{n}-{}.h5", std::process::id()));
    let started = Instant::now();
    match mode.as_str() {
        "rewrite" => rewrite(&path, n),
        "append" => append(&path, n),
        other => panic!("mode {other}: append or rewrite"),
    }
    let seconds = started.elapsed().as_secs_f64();
    let size = std::fs::metadata(&path).unwrap().len();
    let check = rub_io::sweep::read_map(&path).unwrap();
    assert_eq!(check.records.len(), n);
    std::fs::remove_file(&path).unwrap();
    println!(
        "| {mode} | {n} | {seconds:.2} | {:.1} | {:.2} |",
        size as f64 / 1e6,
        1e3 * seconds / n as f64
    );
}
