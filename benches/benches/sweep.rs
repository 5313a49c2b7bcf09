//! Criterion benches of the sweep driver, measured side by side in one run:
//!
//! * the same map on 1 and on 2 threads (the parallel speed-up is the ratio of the two);
//! * sweeps per minute of the rigid models: black-case-a (point masses, one contact)
//!   and the two-bushing rigid rotor (two contacts), and of the flexible beam-element
//!   rotor/casing (modal reduction).
//!
//! Every map comes from a config in `configs/` with a short `[sweep]` appended, built
//! through `rub-config` exactly as `rubsim sweep` builds it.
//! Run: `cargo bench -p rubsim-benches --bench sweep`.

use std::collections::BTreeSet;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rub_config::sweep::{map_plan, ConfigCaseBuilder};
use rub_sweep::{run_map, NullSink, SweepJob};

fn jobs(config: &str, sweep: &str) -> Vec<SweepJob> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs")
        .join(config);
    let mut text = std::fs::read_to_string(&path).unwrap();
    if let Some(at) = text.find("\n[sweep]") {
        text.truncate(at + 1);
    }
    text.push_str(sweep);
    let case = rub_config::parse_case(&text).unwrap_or_else(|e| panic!("{config}: {e}"));
    let sweep = case.sweep.clone().expect("a [sweep] section");
    let plan = map_plan(&sweep).unwrap();
    plan.jobs(&ConfigCaseBuilder::new(
        &case.source,
        sweep.slip_reference_spin,
    ))
    .unwrap()
}

const BLACK_SWEEP: &str =
    "[sweep]\nspin_min_rad_per_s = 0.024\nspin_max_rad_per_s = 0.034\nspin_steps = 6\n\
settle_min_s = 40.0\nsettle_max_s = 120.0\ncheck_window_s = 20.0\nstationarity_tolerance = 1.0e-4\n\
record_window_s = 40.0\nspectrum_bins = 64\nspectrum_max_rad_per_s = 3.0\n\n[sweep.grid]\n\
\"contacts[*].friction_coefficient\" = [0.25, 0.35]\n";

/// Time of one map of `jobs` on `threads` threads.
fn bench_map(c: &mut Criterion, name: &str, jobs: &[SweepJob], threads: usize) {
    c.bench_function(name, |b| {
        b.iter(|| run_map(jobs, threads, &BTreeSet::new(), &mut NullSink).unwrap())
    });
}

fn parallel_speed_up(c: &mut Criterion) {
    let map = jobs("black-case-a.toml", BLACK_SWEEP);
    assert_eq!(map.len(), 4);
    bench_map(
        c,
        "black-case-a map, 4 sweeps x 6 speeds, 1 thread",
        &map,
        1,
    );
    bench_map(
        c,
        "black-case-a map, 4 sweeps x 6 speeds, 2 threads",
        &map,
        2,
    );
}

fn sweeps_per_minute(c: &mut Criterion) {
    // One sweep (up) of each model on one thread: sweeps/minute = 60 s / time.
    let mut black = jobs(
        "black-case-a.toml",
        &BLACK_SWEEP.replace("[0.25, 0.35]", "[0.3]"),
    );
    black.truncate(1);
    bench_map(c, "one sweep, black-case-a, 6 speeds", &black, 1);
    let rigid_sweep = "[contact_law]\nnormal_stiffness_n_per_m = 2.0e7\nalpha_s_per_m = 10.0\nslip_scale_relative = 1.0e-3\n\n\
[sweep]\nspin_min_rad_per_s = 4.0\nspin_max_rad_per_s = 9.0\nspin_steps = 6\nsettle_min_s = 0.05\nsettle_max_s = 0.2\n\
check_window_s = 0.025\nrecord_window_s = 0.05\nspectrum_bins = 0\n";
    let mut rigid = jobs("two-bushing-rigid-centred.toml", rigid_sweep);
    rigid.truncate(1);
    bench_map(c, "one sweep, two-bushing rigid rotor, 6 speeds", &rigid, 1);
    let flexible_sweep = "[contact_law]\nnormal_stiffness_n_per_m = 1.0e9\nalpha_s_per_m = 1.0\nslip_scale_relative = 1.0e-3\n\n\
[simulate]\nreduction_cutoff_rad_per_s = 20000.0\n\n\
[sweep]\nspin_min_rad_per_s = 50.0\nspin_max_rad_per_s = 100.0\nspin_steps = 3\nsettle_min_s = 0.01\nsettle_max_s = 0.02\n\
check_window_s = 0.005\nrecord_window_s = 0.01\nspectrum_bins = 0\n";
    let mut flexible = jobs("flexible-rotor-casing.toml", flexible_sweep);
    flexible.truncate(1);
    bench_map(
        c,
        "one sweep, flexible rotor/casing (modal), 3 speeds",
        &flexible,
        1,
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(20)).warm_up_time(Duration::from_secs(1));
    targets = parallel_speed_up, sweeps_per_minute
}
criterion_main!(benches);
