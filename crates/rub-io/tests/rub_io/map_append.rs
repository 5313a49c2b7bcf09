//! The append-only sweep map: appending each finished sweep gives
//! the file `write_map` writes for the same records, every generation under the final
//! name is complete, a failed append leaves the previous file byte for byte and no
//! spare, and the bytes written per append do not grow with the map (the old writer
//! rewrote every sweep after each one: O(n²)).
//! The I/O count is in `map_append_io.rs`, alone in its binary.

use std::path::{Path, PathBuf};

use rub_io::sweep::{read_map, write_map, MapAppender, MapContent, SweepRecord, REGIME_CODES};

use crate::common;
use common::{empty_map, record, scratch};

fn temporaries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|name| name.contains(".partial-"))
        .collect();
    names.sort();
    names
}

fn same_records(a: &[SweepRecord], b: &[SweepRecord]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same_numbers(y))
}

/// Reads a 1-D dataset of the map (the appended `job_done` and `jumps` columns).
fn column(path: &Path, name: &str) -> Vec<f64> {
    let file = hdf5::File::open(path).unwrap();
    file.dataset(name).unwrap().read_raw().unwrap()
}

/// A fresh scratch folder `name` holding `map.h5`, an empty map of `n_jobs` jobs written
/// by `write_map`, and the appender of that file.
fn started(name: &str, n_jobs: usize) -> (PathBuf, PathBuf, MapContent, MapAppender) {
    let dir = scratch(name);
    let target = dir.join("map.h5");
    let content = empty_map(n_jobs);
    write_map(&target, &content).unwrap();
    let appender = MapAppender::new(&target).unwrap();
    (dir, target, content, appender)
}

#[test]
fn appending_each_sweep_gives_the_map_write_map_writes_and_every_generation_reads() {
    let (dir, target, mut content, mut appender) = started("equal", 8);
    // Out of job order, as parallel workers finish; job 6 fails and is retried (the
    // retry replaces its group in place).
    for job_id in [1usize, 0, 3, 6, 2, 6, 7, 5, 4] {
        let mut finished = record(job_id);
        if job_id == 6 && content.records.iter().any(|r| r.job_id == 6) {
            finished.failure = None;
        }
        content.records.retain(|r| r.job_id != job_id);
        content.records.push(finished);
        content.records.sort_by_key(|r| r.job_id);
        appender.append(&content, job_id).unwrap();
        let read = read_map(&target).unwrap();
        assert!(
            same_records(&read.records, &content.records),
            "after job {job_id}"
        );
        assert_eq!(read.header, content.header);
        assert_eq!(read.provenance, content.provenance);
        // The spare generation lives beside the file between appends.
        assert_eq!(temporaries(&dir).len(), 1, "{:?}", temporaries(&dir));
    }
    let retried = read_map(&target).unwrap();
    assert!(
        retried.records[6].failure.is_none(),
        "the retry replaced the failure"
    );
    drop(appender);
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    // The whole-file writer on the same records: the same datasets, value for value.
    let whole = dir.join("whole.h5");
    write_map(&whole, &content).unwrap();
    assert!(same_records(
        &read_map(&whole).unwrap().records,
        &read_map(&target).unwrap().records
    ));
    for name in [
        "sweep/job_done",
        "sweep/jumps/grid_idx",
        "sweep/jumps/jump_up",
        "sweep/jumps/jump_down",
        "sweep/jumps/hysteresis",
        "sweep/jumps/lower_exit",
        "sweep/jumps/up_entry",
        "sweep/jumps/whip_precession",
    ] {
        let appended = column(&target, name);
        let written = column(&whole, name);
        assert_eq!(appended.len(), written.len(), "{name}");
        for (a, w) in appended.iter().zip(&written) {
            assert_eq!(
                a.to_bits(),
                w.to_bits(),
                "{name}: {appended:?} vs {written:?}"
            );
        }
    }
    assert_eq!(column(&target, "sweep/job_done"), vec![1.0; 8]);
    // Rising whirl → whip between speeds 1 and 2 of every up sweep: the jump-up midpoint.
    let jump_up = column(&target, "sweep/jumps/jump_up");
    assert!(
        jump_up.iter().all(|j| (j - 0.0215).abs() < 1e-12),
        "{jump_up:?}"
    );
    let file = hdf5::File::open(&target).unwrap();
    let codes: hdf5::types::VarLenUnicode = file
        .group("sweep")
        .unwrap()
        .attr("regime_codes")
        .unwrap()
        .read_scalar()
        .unwrap();
    assert_eq!(codes.as_str(), REGIME_CODES);
}

#[test]
fn a_partly_appended_map_lists_its_missing_jobs_as_not_done() {
    let dir = scratch("partial");
    let target = dir.join("map.h5");
    let mut content = empty_map(6);
    write_map(&target, &content).unwrap();
    assert_eq!(column(&target, "sweep/job_done"), vec![0.0; 6]);
    let jump_up = column(&target, "sweep/jumps/jump_up");
    assert!(jump_up.len() == 3 && jump_up.iter().all(|j| j.is_nan()));
    let mut appender = MapAppender::new(&target).unwrap();
    for job_id in [4usize, 1] {
        content.records.push(record(job_id));
        content.records.sort_by_key(|r| r.job_id);
        appender.append(&content, job_id).unwrap();
    }
    assert_eq!(
        column(&target, "sweep/job_done"),
        vec![0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
    );
    // Grid point 2 has its up sweep (job 4): a jump-up, no jump-down; grid point 0 has
    // only its down sweep; grid point 1 none.
    let up = column(&target, "sweep/jumps/jump_up");
    let down = column(&target, "sweep/jumps/jump_down");
    assert!(
        up[0].is_nan() && up[1].is_nan() && up[2].is_finite(),
        "{up:?}"
    );
    assert!(down.iter().all(|d| d.is_nan()), "{down:?}");
    let read = read_map(&target).unwrap();
    assert_eq!(
        rub_io::sweep::missing_jobs(&read.header, &read.records),
        vec![0, 2, 3, 5]
    );
}

#[test]
fn a_failed_append_leaves_the_previous_file_byte_for_byte_and_no_spare() {
    let (dir, target, mut content, mut appender) = started("failed", 4);
    for job_id in [0usize, 1] {
        content.records.push(record(job_id));
        appender.append(&content, job_id).unwrap();
    }
    let before = std::fs::read(&target).unwrap();
    // A job that is not among the records: the append fails inside the spare.
    let error = appender.append(&content, 3).unwrap_err().to_string();
    assert!(
        error.contains("job 3 is not among the map's records"),
        "{error}"
    );
    assert_eq!(std::fs::read(&target).unwrap(), before);
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    // The next append starts from a copy of the final file and still writes a full map.
    content.records.push(record(2));
    appender.append(&content, 2).unwrap();
    assert!(same_records(
        &read_map(&target).unwrap().records,
        &content.records
    ));
}

#[test]
fn a_reader_holding_the_file_open_keeps_its_generation_and_appends_go_on() {
    let (_, target, mut content, mut appender) = started("reader", 8);
    content.records.push(record(0));
    appender.append(&content, 0).unwrap();
    // A reader (as h5py or a notebook would) keeps the one-sweep generation open while
    // three more sweeps are appended: that file becomes the spare after the next append,
    // and HDF5's file lock refuses to write into it while the reader holds it.
    let reader = hdf5::File::open(&target).unwrap();
    for job_id in 1..4 {
        content.records.push(record(job_id));
        appender.append(&content, job_id).unwrap();
    }
    let jobs = reader.group("sweep/jobs").unwrap().member_names().unwrap();
    assert_eq!(
        jobs,
        vec!["job_00000".to_string()],
        "the reader's generation"
    );
    drop(reader);
    assert!(same_records(
        &read_map(&target).unwrap().records,
        &content.records
    ));
}
