//! Structure snapshots of the HDF5 files `rub-io` writes from column content: a sweep map
//! ([`rub_io::sweep::write_map`]), circular branches ([`rub_io::branches::write_branches`])
//! and periodic branches ([`rub_io::periodic_branches::write_periodic_branches`]), each
//! written from synthetic columns and read back whole ([`rub_io::tree::read_tree`]). A
//! snapshot lists every group, attribute and dataset with its shape, `units` and a hash of
//! its values' bits, so a change of any name, unit, attribute, shape or value shows as a
//! reviewed snapshot change (`cargo insta review`), not only the columns a reader checks.

use std::fmt::Write;
use std::path::Path;

use rub_io::branches::{BranchColumns, BranchesContent, JumpColumns, RigidColumns};
use rub_io::periodic_branches::{PeriodicColumns, PeriodicContent};
use rub_io::tree::{read_tree, TreeData, TreeGroup};
use rub_io::{AtomicFile, Provenance};

use crate::common::{empty_map, record, scratch};

/// FNV-1a over the bytes, so a snapshot pins every value without listing it.
fn fnv(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// One line per group, attribute and dataset below `tree`, in name order.
fn render(tree: &TreeGroup, path: &str, out: &mut String) {
    writeln!(out, "{path}/").unwrap();
    for (name, value) in &tree.attrs {
        // Long values (configs) by length and hash, so the snapshot stays readable.
        let shown = if value.len() > 60 {
            format!("{} chars, hash {:016x}", value.len(), fnv(value.bytes()))
        } else {
            format!("{value:?}")
        };
        writeln!(out, "  @{name} = {shown}").unwrap();
    }
    for d in &tree.datasets {
        let attrs: String = d
            .attrs
            .iter()
            .map(|(k, v)| format!(" @{k}={v:?}"))
            .collect();
        let (shape, hash) = match &d.data {
            TreeData::Floats { shape, values } => (
                format!("f64 {shape:?}"),
                fnv(values.iter().flat_map(|v| v.to_bits().to_le_bytes())),
            ),
            TreeData::Strings(values) => (
                format!("str [{}]", values.len()),
                fnv(values.iter().flat_map(|v| v.bytes().chain([0]))),
            ),
        };
        let units = &d.units;
        let line = format!(
            "  {} {shape} units={units:?}{attrs} hash {hash:016x}",
            d.name
        );
        writeln!(out, "{line}").unwrap();
    }
    for (name, group) in &tree.groups {
        render(group, &format!("{path}/{name}"), out);
    }
}

fn snapshot_of(path: &Path) -> String {
    let mut out = String::new();
    render(&read_tree(path).unwrap(), "", &mut out);
    out
}

/// `n` values `scale · (k + 1)`, a column that differs from every other one.
fn seq(n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|k| scale * (k as f64 + 1.0)).collect()
}

fn provenance() -> Provenance {
    empty_map(2).provenance
}

/// Writes a file through `write` (provenance first, as the commands do) and returns its
/// snapshot.
fn written(dir: &Path, name: &str, write: impl FnOnce(&AtomicFile)) -> String {
    let path = dir.join(name);
    let file = AtomicFile::create(&path, true).unwrap();
    file.write_provenance(&provenance()).unwrap();
    write(&file);
    file.finish().unwrap();
    snapshot_of(&path)
}

#[test]
fn a_sweep_map_keeps_its_structure() {
    let dir = scratch("h5-structure-map");
    let path = dir.join("map.h5");
    let mut content = empty_map(4);
    content.records = (0..4).map(record).collect();
    rub_io::sweep::write_map(&path, &content).unwrap();
    insta::assert_snapshot!("sweep_map", snapshot_of(&path));
}

fn branches_content() -> BranchesContent {
    let (n, n_c, m) = (3, 2, 4);
    let branch = BranchColumns {
        seed: "whirl, phases 0°, 180°".into(),
        stops: "fold; range".into(),
        spin: seq(n, 0.01),
        precession: seq(n, -0.5),
        displacement_ratio: seq(n * n_c, 1.0),
        contact_phase: seq(n * n_c, 0.1),
        normal_force: seq(n * n_c, 10.0),
        friction_force: seq(n * n_c, 3.0),
        slip_velocity: seq(n * n_c, 1e-3),
        utilisation: seq(n * n_c, 0.2),
        regime: vec!["whirl".into(), "whirl".into(), "whip".into()],
        stable: vec![1.0, 1.0, 0.0],
        unstable_count: vec![0.0, 0.0, 2.0],
        least_damped_real: seq(n, -0.01),
        least_damped_imag: seq(n, 0.3),
        symmetry_eigenvalue: seq(n, 1e-9),
        eigenvalues_real: seq(n * m, -0.02),
        eigenvalues_imag: seq(n * m, 0.4),
        n_eigenvalues: m,
        mode_radial_magnitude: seq(n * n_c, 0.5),
        mode_radial_phase: seq(n * n_c, 0.2),
        mode_tangential_magnitude: seq(n * n_c, 0.6),
        mode_tangential_phase: seq(n * n_c, 0.3),
        fold_spin: vec![0.031],
        fold_precession: vec![-1.5],
        fold_displacement_ratio: vec![1.2],
        hopf_spin: vec![0.025],
        hopf_precession: vec![-1.2],
        hopf_frequency: vec![0.05],
        hopf_criticality: vec!["supercritical".into()],
        hopf_criticality_note: vec!["relative periodic orbits above it, stable".into()],
        real_crossing_spin: Vec::new(),
        parent: None,
    };
    let jumps = JumpColumns {
        spin: vec![0.031],
        stable_until: vec![0.0305],
        branch: vec![0.0],
        kind: vec!["fold".into()],
    };
    BranchesContent {
        contact_names: vec!["left".into(), "right".into()],
        branches: vec![
            branch.clone(),
            BranchColumns {
                parent: Some(0),
                ..branch
            },
        ],
        stable_segments: vec![0.01, 0.02],
        stable_segment_branch: vec![0.0],
        jump_up: jumps.clone(),
        jump_down: jumps,
        coexistence: vec![0.015, 0.02],
        search_ends: vec!["in phase: range edge at W = 1.5 rad/s".into()],
        slip_scale: vec![9e-4, 9e-4],
        slip_rule: "v_eps = 0.0009 m/s".into(),
        rigid: RigidColumns {
            kinematics: vec!["rolling".into()],
            spin: vec![0.02],
            precession: vec![-1.0],
            phases: seq(n_c, 0.5),
            normal_force: seq(n_c, 5.0),
            friction_force: seq(n_c, 1.5),
            stable: vec![1.0],
            unstable_count: vec![0.0],
            least_damped_real: vec![-0.01],
            least_damped_imag: vec![0.2],
            neutral: vec![2.0],
            neutral_eigenvalue: vec![1e-10],
            mode_tangential_magnitude: seq(n_c, 0.7),
            mode_tangential_phase: seq(n_c, 0.1),
        },
        convergence: Default::default(),
    }
}

#[test]
fn a_branches_file_keeps_its_structure() {
    let dir = scratch("h5-structure-branches");
    let content = branches_content();
    let snapshot = written(&dir, "branches.h5", |file| {
        rub_io::branches::write_branches(file, &content).unwrap()
    });
    insta::assert_snapshot!("branches", snapshot);
}

#[test]
fn a_periodic_branches_file_keeps_its_structure() {
    let dir = scratch("h5-structure-periodic");
    let (n, m, n_state) = (2, 3, 4);
    let branch = PeriodicColumns {
        seed: "unbalance response".into(),
        stop: "range".into(),
        spin: seq(n, 0.3),
        period: seq(n, 20.0),
        closure: seq(n, 1e-12),
        stable: vec![1.0, 0.0],
        unstable_count: vec![0.0, 1.0],
        least_stable_modulus: seq(n, 0.9),
        least_stable_angle: seq(n, 0.1),
        least_stable_kind: vec!["complex".into(), "real".into()],
        n_multipliers: m,
        multipliers_real: seq(n * m, 0.3),
        multipliers_imag: seq(n * m, 0.1),
        n_state,
        state: seq(n * n_state, 0.01),
        crossing_kind: vec!["fold".into()],
        crossing_spin: vec![0.45],
        crossing_period: vec![14.0],
        crossing_angle: vec![0.0],
        crossing_located: vec![1.0],
        segment_spin: vec![0.3, 0.45],
        segment_ends: vec!["start; fold".into()],
    };
    let content = PeriodicContent {
        method: "periodic orbits by shooting".into(),
        reasons: vec!["unbalance".into()],
        forcing: "synchronous".into(),
        slip_rule: "v_eps = 0.0009 m/s".into(),
        steps_per_period: 256.0,
        branches: vec![branch],
    };
    let snapshot = written(&dir, "periodic.h5", |file| {
        rub_io::periodic_branches::write_periodic_branches(file, &content).unwrap()
    });
    insta::assert_snapshot!("periodic_branches", snapshot);
}
