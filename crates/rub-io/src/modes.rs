//! The `/modes` group: Campbell data of the rotor alone, the stator alone and the
//! pinned system, and the modal-reduction check. Layout in `docs/output.md`.

use rub_model::{Campbell, ModalReduction, Mode, TrackLabel, WhirlDirection};

use crate::h5::{
    write_array3, write_columns, write_dataset_attr, write_matrix, write_root_group,
    write_string_attr, write_strings, write_vector, AtomicFile,
};
use crate::IoError;

/// Everything `rubsim modes` writes.
#[derive(Debug, Clone)]
pub struct ModesOutput {
    /// Contact names, in order.
    pub contact_names: Vec<String>,
    /// `(group name, Campbell)`: `rotor`, `stator`, `pinned`.
    pub campbells: Vec<(String, Campbell)>,
    /// Modes per direction kept in the frequency tables.
    pub modes_per_direction: usize,
    /// `"complex"` (isotropic) or `"real"` (anisotropic) form used.
    pub form: String,
    /// The modal reduction, if a cut-off was given.
    pub reduction: Option<(f64, ModalReduction)>,
}

/// Integer code of a direction, stored in `direction` datasets.
pub fn direction_code(direction: WhirlDirection) -> f64 {
    match direction {
        WhirlDirection::Forward => 1.0,
        WhirlDirection::Backward => -1.0,
        WhirlDirection::NonOscillatory => 0.0,
        WhirlDirection::Indeterminate => 2.0,
    }
}

/// Rows `[spin][k]` of the lowest `k` modes of one direction, NaN-padded.
pub fn table(
    campbell: &Campbell,
    direction: WhirlDirection,
    count: usize,
    value: impl Fn(&Mode) -> f64,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(campbell.spins.len() * count);
    for modes in campbell.lowest(direction, count) {
        for k in 0..count {
            out.push(modes.get(k).map(|m| value(m)).unwrap_or(f64::NAN));
        }
    }
    out
}

/// Writes `/modes` into an open output file.
pub fn write_modes(output: &AtomicFile, modes: &ModesOutput) -> Result<(), IoError> {
    write_root_group(output, "modes", |root| {
        write_string_attr(root, "form", &modes.form)?;
        write_strings(root, "contact_names", &modes.contact_names)?;
        let spins = match modes.campbells.first() {
            Some((_, campbell)) => &campbell.spins,
            None => return Err(hdf5::Error::from("no model to write")),
        };
        write_vector(root, "spin", spins, "rad/s")?;
        for (name, campbell) in &modes.campbells {
            let group = root.create_group(name)?;
            write_string_attr(&group, "model", &campbell.name)?;
            for direction in [WhirlDirection::Forward, WhirlDirection::Backward] {
                write_direction_tables(&group, modes, campbell, direction)?;
            }
            write_eigenvalues(&group, campbell)?;
        }
        let missing: Vec<String> = (modes.campbells.iter())
            .flat_map(|(name, campbell)| {
                campbell.missing.iter().map(move |m| {
                    let (spin, index, reason) = (m.spin, m.index, &m.reason);
                    format!("{name}: spin {spin} rad/s (index {index}) missing: {reason}")
                })
            })
            .collect();
        write_strings(root, "warnings", &missing)?;
        match &modes.reduction {
            Some((cutoff, reduction)) => {
                write_reduction(&root.create_group("reduction")?, *cutoff, reduction)
            }
            None => Ok(()),
        }
    })
}

/// The `<direction>_…` tables of one model: the lowest modes' frequencies, damping
/// ratios and contact shapes, `[spin][mode]` (shapes `[spin][mode][contact]`).
fn write_direction_tables(
    group: &hdf5::Group,
    modes: &ModesOutput,
    campbell: &Campbell,
    direction: WhirlDirection,
) -> hdf5::Result<()> {
    let label = match direction {
        WhirlDirection::Backward => "backward",
        _ => "forward",
    };
    let (n_spin, k, n_c) = (
        campbell.spins.len(),
        modes.modes_per_direction,
        modes.contact_names.len(),
    );
    type ModeValue = fn(&Mode) -> f64;
    let tables: [(&str, ModeValue, &str); 3] = [
        ("frequency", |m| m.damped_frequency(), "rad/s"),
        ("natural_frequency", |m| m.eigenvalue.norm(), "rad/s"),
        ("damping_ratio", |m| m.damping_ratio, "1"),
    ];
    for (name, value, units) in tables {
        let values = table(campbell, direction, k, value);
        write_matrix(group, &format!("{label}_{name}"), n_spin, k, &values, units)?;
    }
    let mut shapes: [Vec<f64>; 4] = Default::default();
    for rows in campbell.lowest(direction, k) {
        for idx in 0..k {
            for contact in 0..n_c {
                let rotor = rows.get(idx).map(|m| m.rotor_contact_shape[contact]);
                let stator = rows.get(idx).map(|m| m.stator_contact_shape[contact]);
                for (values, part) in shapes.iter_mut().zip([
                    rotor.map(|v| v.re),
                    rotor.map(|v| v.im),
                    stator.map(|v| v.re),
                    stator.map(|v| v.im),
                ]) {
                    values.push(part.unwrap_or(f64::NAN));
                }
            }
        }
    }
    let names = ["rotor_contact_shape_real", "rotor_contact_shape_imag"]
        .into_iter()
        .chain(["stator_contact_shape_real", "stator_contact_shape_imag"]);
    for (name, values) in names.zip(&shapes) {
        write_array3(
            group,
            &format!("{label}_{name}"),
            (n_spin, k, n_c),
            values,
            "1",
        )?;
    }
    Ok(())
}

/// Every eigenvalue of one model, `[spin][mode]`, with its direction code, and the
/// tracked lines.
fn write_eigenvalues(group: &hdf5::Group, campbell: &Campbell) -> hdf5::Result<()> {
    let n_spin = campbell.spins.len();
    let n_all = campbell.modes.iter().map(Vec::len).max().unwrap_or(0);
    let (mut re, mut im, mut code) = (Vec::new(), Vec::new(), Vec::new());
    for row in &campbell.modes {
        for idx in 0..n_all {
            let mode = row.get(idx);
            re.push(mode.map(|m| m.eigenvalue.re).unwrap_or(f64::NAN));
            im.push(mode.map(|m| m.eigenvalue.im).unwrap_or(f64::NAN));
            code.push(
                mode.map(|m| direction_code(m.direction))
                    .unwrap_or(f64::NAN),
            );
        }
    }
    write_matrix(group, "eigenvalue_real", n_spin, n_all, &re, "1/s")?;
    write_tracks(group, campbell, n_all)?;
    write_matrix(group, "eigenvalue_imag", n_spin, n_all, &im, "rad/s")?;
    write_matrix(group, "direction", n_spin, n_all, &code, "1")?;
    let codes = "1 forward, -1 backward, 0 non-oscillatory, 2 indeterminate";
    write_dataset_attr(group, "direction", "codes", codes)
}

/// `/modes/reduction`: the kept and checked frequencies of the modal reduction.
fn write_reduction(
    group: &hdf5::Group,
    cutoff: f64,
    reduction: &ModalReduction,
) -> hdf5::Result<()> {
    let check = &reduction.check;
    write_vector(group, "cutoff", &[cutoff], "rad/s")?;
    write_columns(
        group,
        &[
            ("kept_frequency", &reduction.frequencies, "rad/s"),
            ("check_frequency", &check.frequencies, "rad/s"),
            ("relative_error", &check.relative_errors, "1"),
        ],
    )?;
    write_vector(
        group,
        "max_relative_error",
        &[check.max_relative_error],
        "1",
    )?;
    write_string_attr(group, "basis", reduction.kind.name())?;
    let half_band = check.max_relative_error_half_band;
    write_vector(group, "max_relative_error_half_band", &[half_band], "1")?;
    let statics = &reduction.static_frequencies;
    write_vector(group, "static_frequency", statics, "rad/s")?;
    if let (Some(loaded), Some(error)) =
        (check.loaded_frequency, check.max_relative_error_to_loaded)
    {
        write_vector(group, "loaded_frequency", &[loaded], "rad/s")?;
        write_vector(group, "max_relative_error_to_loaded", &[error], "1")?;
        if let Some(reduced) = check.reduced_loaded_frequency {
            write_vector(group, "reduced_loaded_frequency", &[reduced], "rad/s")?;
        }
    }
    Ok(())
}

/// The tracked lines of one model (docs/output.md): `line_frequency`,
/// `line_damping_ratio`, `line_label` and `line_mode_index`, each `[spin][line]`, and
/// `missing_spin` (`[spin]`, 1 where every eigenvalue attempt failed).
fn write_tracks(group: &hdf5::Group, campbell: &Campbell, n_all: usize) -> hdf5::Result<()> {
    let n_spin = campbell.spins.len();
    let n_lines = campbell.tracks.n_lines;
    let mut frequency = Vec::with_capacity(n_spin * n_lines);
    let mut damping = Vec::with_capacity(n_spin * n_lines);
    let mut label = Vec::with_capacity(n_spin * n_lines);
    let mut index = Vec::with_capacity(n_spin * n_lines);
    for spin in 0..n_spin {
        for line in 0..n_lines {
            let mode = campbell.line_mode(spin, line);
            frequency.push(mode.map(|m| m.damped_frequency()).unwrap_or(f64::NAN));
            damping.push(mode.map(|m| m.damping_ratio).unwrap_or(f64::NAN));
            label.push(
                campbell
                    .line_label(spin, line)
                    .map(TrackLabel::code)
                    .unwrap_or(f64::NAN),
            );
            index.push(
                campbell.tracks.mode_index[spin][line]
                    .filter(|&i| i < n_all)
                    .map(|i| i as f64)
                    .unwrap_or(f64::NAN),
            );
        }
    }
    write_matrix(
        group,
        "line_frequency",
        n_spin,
        n_lines,
        &frequency,
        "rad/s",
    )?;
    write_matrix(group, "line_damping_ratio", n_spin, n_lines, &damping, "1")?;
    write_matrix(group, "line_label", n_spin, n_lines, &label, "1")?;
    let labels = group.dataset("line_label")?;
    write_string_attr(
        &labels,
        "codes",
        "1 forward, -1 backward, 3 mixed (near-linear orbit), 0 neutral (overdamped), 4 stationary (non-rotating model)",
    )?;
    write_matrix(group, "line_mode_index", n_spin, n_lines, &index, "1")?;
    let missing: Vec<f64> = (0..n_spin)
        .map(|spin| {
            if campbell.missing.iter().any(|m| m.index == spin) {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    write_vector(group, "missing_spin", &missing, "1")?;
    Ok(())
}
