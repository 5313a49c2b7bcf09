//! Maps whose plan sizes break their own rules, crafted by rewriting one dataset of a
//! sound map in place and sealing the result again (so only the structural checks stand
//! between the file and the reader): refused by `read_map` with the reason, before any
//! allocation the crafted size asks for.

use rub_io::sweep::{read_map, write_map, MapContent, MapHeader};
use rub_io::{IoError, Provenance};

fn sound() -> MapContent {
    MapContent {
        provenance: Provenance {
            version: "test".into(),
            command_line: "test".into(),
            command: "sweep".into(),
            case_name: "crafted".into(),
            resolved_config: String::new(),
            source_config: String::new(),
        },
        header: MapHeader {
            axis_names: vec!["contacts[*].friction_coefficient".into()],
            axis_values: vec![vec![0.2, 0.3]],
            contact_names: vec!["contact".into()],
            n_jobs: 4,
            n_grid_points: 2,
            spectrum_frequency: vec![-1.0, 0.0, 1.0],
            shard: String::new(),
            model_digest: String::new(),
        },
        records: Vec::new(),
    }
}

/// Writes the sound map, sets the f64 dataset `/sweep/<name>` to `value`, seals again.
fn crafted(dir: &std::path::Path, name: &str, value: f64) -> std::path::PathBuf {
    let path = dir.join(format!("{name}.h5"));
    write_map(&path, &sound()).unwrap();
    {
        let file = hdf5::File::open_rw(&path).unwrap();
        let dataset = file.group("sweep").unwrap().dataset(name).unwrap();
        dataset.write_raw(&[value]).unwrap();
    }
    rub_io::seal::seal(&path).unwrap();
    path
}

#[test]
fn crafted_plan_sizes_are_refused_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("rub-io-crafted-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sound.h5");
    write_map(&path, &sound()).unwrap();
    assert_eq!(read_map(&path).unwrap().header, sound().header);
    for (name, value, expected) in [
        (
            "n_jobs",
            1e9,
            "sweep/n_jobs is 1000000000, not one or two sweeps per grid point",
        ),
        ("n_jobs", 3.0, "sweep/n_jobs is 3"),
        (
            "n_grid_points",
            1e12,
            "sweep/n_grid_points is 1000000000000, but the axes' lengths [2] give 2",
        ),
    ] {
        let path = crafted(&dir, name, value);
        match read_map(&path) {
            Err(IoError::Damaged { what, .. }) => assert!(what.contains(expected), "{what}"),
            other => panic!("{name} = {value}: {other:?}"),
        }
    }
    let mut no_contacts = sound();
    no_contacts.header.contact_names.clear();
    let path = dir.join("no-contacts.h5");
    write_map(&path, &no_contacts).unwrap();
    let error = read_map(&path).unwrap_err().to_string();
    assert!(error.contains("contact_names holds 0 names"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn write_map_refuses_sizes_out_of_the_limits_before_allocating() {
    let dir = std::env::temp_dir().join(format!("rub-io-write-bounds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Each header breaks one rule the reader also applies; a `vec![0.0; n_jobs]` of
    // 1e18 jobs would abort the process, so reaching the error at all shows the check
    // comes before the allocation.
    let mut huge_jobs = sound();
    huge_jobs.header.n_jobs = 1_000_000_000_000_000_000;
    let mut huge_grid = sound();
    huge_grid.header.axis_values = vec![vec![0.0; 1000], vec![0.0; 1000]];
    huge_grid.header.axis_names = vec!["a".into(), "b".into()];
    huge_grid.header.n_grid_points = 1_000_000;
    huge_grid.header.n_jobs = 2_000_000;
    let mut wrong_product = sound();
    wrong_product.header.n_grid_points = 3;
    wrong_product.header.n_jobs = 6;
    for (name, content, expected) in [
        (
            "huge-jobs",
            huge_jobs,
            "sweep/n_jobs is 1000000000000000000, not one or two sweeps per grid point",
        ),
        (
            "huge-grid",
            huge_grid,
            "sweep/n_grid_points is 1000000, but the axes' lengths [1000, 1000] give too many \
             (at most 100000 grid points)",
        ),
        (
            "wrong-product",
            wrong_product,
            "sweep/n_grid_points is 3, but the axes' lengths [2] give 2",
        ),
    ] {
        let path = dir.join(format!("{name}.h5"));
        match write_map(&path, &content) {
            Err(IoError::Refused { what, path: named }) => {
                assert!(what.contains(expected), "{name}: {what}");
                assert_eq!(named, path.display().to_string());
            }
            other => panic!("{name}: {other:?}"),
        }
        // Refused before the temporary is created: the folder stays empty.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A sweep's steady column `steady/start_branch` replaced by one that declares one value
/// more than [`rub_io::sweep::MAX_DATASET_VALUES`] (its space is never written, so the file
/// stays small) is refused by name before the read allocates, as every other column.
#[test]
fn an_oversized_steady_column_is_refused_before_allocating() {
    let dir = std::env::temp_dir().join(format!("rub-io-crafted-steady-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("steady.h5");
    let mut content = crate::common::empty_map(2);
    content.records.push(crate::common::record(0));
    write_map(&path, &content).unwrap();
    let declared = rub_io::sweep::MAX_DATASET_VALUES + 1;
    {
        let file = hdf5::File::open_rw(&path).unwrap();
        let steady = file.group("sweep/jobs/job_00000/steady").unwrap();
        steady.unlink("start_branch").unwrap();
        steady
            .new_dataset::<f64>()
            .shape(declared)
            .create("start_branch")
            .unwrap();
    }
    rub_io::seal::seal(&path).unwrap();
    let error = read_map(&path).unwrap_err().to_string();
    let expected = format!("dataset start_branch declares {declared} values, more than the");
    assert!(error.contains(&expected), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}
