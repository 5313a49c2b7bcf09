//! The bytes an append writes do not grow with the map (the old
//! writer rewrote every sweep after each one: O(n²) I/O). It reads this process's
//! `/proc/self/io`, so it is the only test in this binary: nothing else writes meanwhile.

use rub_io::sweep::{write_map, MapAppender};

use crate::common;
use common::{empty_map, record, scratch};

/// Bytes this process has passed to `write` so far (`wchar` of `/proc/self/io`).
fn bytes_written() -> u64 {
    let io = std::fs::read_to_string("/proc/self/io").expect("Linux /proc/self/io");
    io.lines()
        .find_map(|line| line.strip_prefix("wchar: "))
        .and_then(|n| n.trim().parse().ok())
        .expect("wchar in /proc/self/io")
}

#[test]
fn the_bytes_written_per_append_do_not_grow_with_the_map() {
    let dir = scratch("io");
    let target = dir.join("map.h5");
    let n_jobs = 24;
    let mut content = empty_map(n_jobs);
    write_map(&target, &content).unwrap();
    let mut appender = MapAppender::new(&target).unwrap();
    let mut per_append = Vec::new();
    for job_id in 0..n_jobs {
        content.records.push(record(job_id));
        let before = bytes_written();
        appender.append(&content, job_id).unwrap();
        per_append.push(bytes_written() - before);
    }
    let size = std::fs::metadata(&target).unwrap().len();
    // Appends 2–7 (the first copies the file) against the last six: writing each sweep
    // twice (once per generation) is constant work; the old writer rewrote every sweep, so
    // its last six wrote (18..24)/(2..8) ≈ 4.2× its early six. A factor 1.5 leaves room
    // for the HDF5 group index (link-name heap, B-tree) growing with the map.
    let early: u64 = per_append[1..7].iter().sum();
    let late: u64 = per_append[n_jobs - 6..].iter().sum();
    assert!(
        2 * late < 3 * early,
        "early {early} B, late {late} B for 6 appends each: {per_append:?}"
    );
    // And an append writes a small part of the file (two sweeps of 24, plus the index),
    // where the old writer wrote all of it.
    assert!(
        late / 6 < size / 4,
        "{} B per append, file {size} B",
        late / 6
    );
}
