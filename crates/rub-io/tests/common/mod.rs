//! Synthetic sweep maps for the rub-io tests: tiny records whose numbers come from the
//! job id, and an empty map header of `n_jobs` jobs (two per grid point).

#![allow(dead_code)]

use std::path::PathBuf;

use rub_io::sweep::{ContactColumns, MapContent, MapHeader, SweepRecord};
use rub_io::Provenance;

pub const N_SPEEDS: usize = 5;
pub const BINS: usize = 8;
pub const N_CONTACTS: usize = 2;

pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rubsim-map-append-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A synthetic finished sweep: numbers made from the job id, a regime change from whirl
/// to whip halfway (so its grid point has a jump row), a failure on every seventh job.
pub fn record(job_id: usize) -> SweepRecord {
    let grid_idx = job_id / 2;
    let direction = if job_id % 2 == 0 { "up" } else { "down" };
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
        regime: regime.iter().map(|r| r + 0.0).collect(),
        spin_torque: values(0.1),
        friction_utilisation: values(0.05),
        penetration_ratio: values(1e-3),
        rolling_fraction: values(0.0),
        precession_min: values(-1.0),
        precession_max: values(-0.5),
    };
    SweepRecord {
        job_id,
        grid_idx,
        direction: direction.to_string(),
        axis_values: vec![0.2 + 0.01 * grid_idx as f64],
        spin: (0..N_SPEEDS).map(|k| 0.02 + 0.001 * k as f64).collect(),
        mean_spin: values(0.001),
        settle_time: values(1.0),
        stationary: vec![1.0; N_SPEEDS],
        regime,
        phase: vec![f64::NAN; N_SPEEDS],
        spin_torque: values(0.2),
        precession_locked: vec![1.0; N_SPEEDS],
        steps: values(100.0),
        rhs_calls: values(700.0),
        solver: vec!["bdf".to_string(); N_SPEEDS],
        method_reason: (0..N_SPEEDS)
            .map(|k| format!("bdf: stiffness ratio {k}"))
            .collect(),
        contacts: vec![contact; N_CONTACTS],
        spectrum: (0..N_SPEEDS * BINS).map(|k| k as f64 * 1e-6).collect(),
        spectrum_bins: BINS,
        failure: (job_id % 7 == 6).then(|| (0.023, format!("job {job_id}: step size underflow"))),
        analytic_windows: vec![[0.018, 0.031]],
        analytic_window_case: vec![0.0],
        analytic_cases: vec!["single contact".to_string()],
        analytic_case_whip: vec![0.6],
        analytic_whip: 0.6,
        analytic_pinned: vec![-0.7, 0.7],
        analytic_radius_to_clearance: 100.0,
        analytic_contact_stiffness: 1e6,
        slip_scale: 1e-6,
        relative_tolerance: 1e-8,
        absolute_tolerance: 1e-12,
        analytic_compliant_windows: vec![[0.018, 0.03, 0.5, 0.6]],
        analytic_compliant_window_case: vec![0.0],
        analytic_message: String::new(),
        steady: Default::default(),
    }
}

pub fn empty_map(n_jobs: usize) -> MapContent {
    MapContent {
        provenance: Provenance {
            version: "test".into(),
            command_line: "map_append".into(),
            command: "sweep".into(),
            case_name: "synthetic".into(),
            resolved_config: "name = \"synthetic\"".into(),
            source_config: "name = \"synthetic\"".into(),
        },
        header: MapHeader {
            axis_names: vec!["contacts[*].friction_coefficient".into()],
            axis_values: vec![(0..n_jobs / 2).map(|g| 0.2 + 0.01 * g as f64).collect()],
            contact_names: vec!["left".into(), "right".into()],
            n_jobs,
            n_grid_points: n_jobs / 2,
            spectrum_frequency: (0..BINS).map(|k| k as f64).collect(),
            shard: String::new(),
            model_digest: String::new(),
        },
        records: Vec::new(),
    }
}
