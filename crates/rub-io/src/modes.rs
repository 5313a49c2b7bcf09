//! The `/modes` group: Campbell data of the rotor alone, the stator alone and the
//! pinned system, and the modal-reduction check. Layout in `docs/output.md`.

use rub_model::{Campbell, ModalReduction, Mode, TrackLabel, WhirlDirection};

use crate::h5::{
    write_array3, write_matrix, write_string_attr, write_strings, write_vector, AtomicFile,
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
    let map = crate::h5::map_error(output.temporary_path());
    let root = output.file().create_group("modes").map_err(&map)?;
    write_string_attr(&root, "form", &modes.form).map_err(&map)?;
    write_strings(&root, "contact_names", &modes.contact_names).map_err(&map)?;
    let spins = &modes.campbells.first().expect("at least one model").1.spins;
    write_vector(&root, "spin", spins, "rad/s").map_err(&map)?;
    let n_spin = spins.len();
    let k = modes.modes_per_direction;
    let n_c = modes.contact_names.len();
    for (name, campbell) in &modes.campbells {
        let group = root.create_group(name).map_err(&map)?;
        write_string_attr(&group, "model", &campbell.name).map_err(&map)?;
        for (direction, label) in [
            (WhirlDirection::Forward, "forward"),
            (WhirlDirection::Backward, "backward"),
        ] {
            write_matrix(
                &group,
                &format!("{label}_frequency"),
                n_spin,
                k,
                &table(campbell, direction, k, |m| m.damped_frequency()),
                "rad/s",
            )
            .map_err(&map)?;
            write_matrix(
                &group,
                &format!("{label}_natural_frequency"),
                n_spin,
                k,
                &table(campbell, direction, k, |m| m.eigenvalue.norm()),
                "rad/s",
            )
            .map_err(&map)?;
            write_matrix(
                &group,
                &format!("{label}_damping_ratio"),
                n_spin,
                k,
                &table(campbell, direction, k, |m| m.damping_ratio),
                "1",
            )
            .map_err(&map)?;
            let mut shape_re = Vec::with_capacity(n_spin * k * n_c);
            let mut shape_im = Vec::with_capacity(n_spin * k * n_c);
            let mut stator_re = Vec::with_capacity(n_spin * k * n_c);
            let mut stator_im = Vec::with_capacity(n_spin * k * n_c);
            for rows in campbell.lowest(direction, k) {
                for idx in 0..k {
                    for contact in 0..n_c {
                        let rotor = rows.get(idx).map(|m| m.rotor_contact_shape[contact]);
                        let stator = rows.get(idx).map(|m| m.stator_contact_shape[contact]);
                        shape_re.push(rotor.map(|v| v.re).unwrap_or(f64::NAN));
                        shape_im.push(rotor.map(|v| v.im).unwrap_or(f64::NAN));
                        stator_re.push(stator.map(|v| v.re).unwrap_or(f64::NAN));
                        stator_im.push(stator.map(|v| v.im).unwrap_or(f64::NAN));
                    }
                }
            }
            let shape = (n_spin, k, n_c);
            write_array3(
                &group,
                &format!("{label}_rotor_contact_shape_real"),
                shape,
                &shape_re,
                "1",
            )
            .map_err(&map)?;
            write_array3(
                &group,
                &format!("{label}_rotor_contact_shape_imag"),
                shape,
                &shape_im,
                "1",
            )
            .map_err(&map)?;
            write_array3(
                &group,
                &format!("{label}_stator_contact_shape_real"),
                shape,
                &stator_re,
                "1",
            )
            .map_err(&map)?;
            write_array3(
                &group,
                &format!("{label}_stator_contact_shape_imag"),
                shape,
                &stator_im,
                "1",
            )
            .map_err(&map)?;
        }
        let n_all = campbell.modes.iter().map(Vec::len).max().unwrap_or(0);
        let mut re = Vec::with_capacity(n_spin * n_all);
        let mut im = Vec::with_capacity(n_spin * n_all);
        let mut code = Vec::with_capacity(n_spin * n_all);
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
        write_matrix(&group, "eigenvalue_real", n_spin, n_all, &re, "1/s").map_err(&map)?;
        write_tracks(&group, campbell, n_all).map_err(&map)?;
        write_matrix(&group, "eigenvalue_imag", n_spin, n_all, &im, "rad/s").map_err(&map)?;
        write_matrix(&group, "direction", n_spin, n_all, &code, "1").map_err(&map)?;
        let direction = group.dataset("direction").map_err(&map)?;
        write_string_attr(
            &direction,
            "codes",
            "1 forward, -1 backward, 0 non-oscillatory, 2 indeterminate",
        )
        .map_err(&map)?;
    }
    let missing: Vec<String> = modes
        .campbells
        .iter()
        .flat_map(|(name, campbell)| {
            campbell.missing.iter().map(move |m| {
                format!(
                    "{name}: spin {} rad/s (index {}) missing: {}",
                    m.spin, m.index, m.reason
                )
            })
        })
        .collect();
    write_strings(&root, "warnings", &missing).map_err(&map)?;
    if let Some((cutoff, reduction)) = &modes.reduction {
        let group = root.create_group("reduction").map_err(&map)?;
        write_vector(&group, "cutoff", &[*cutoff], "rad/s").map_err(&map)?;
        write_vector(&group, "kept_frequency", &reduction.frequencies, "rad/s").map_err(&map)?;
        write_vector(
            &group,
            "check_frequency",
            &reduction.check.frequencies,
            "rad/s",
        )
        .map_err(&map)?;
        write_vector(
            &group,
            "relative_error",
            &reduction.check.relative_errors,
            "1",
        )
        .map_err(&map)?;
        write_vector(
            &group,
            "max_relative_error",
            &[reduction.check.max_relative_error],
            "1",
        )
        .map_err(&map)?;
        write_string_attr(&group, "basis", reduction.kind.name()).map_err(&map)?;
        write_vector(
            &group,
            "max_relative_error_half_band",
            &[reduction.check.max_relative_error_half_band],
            "1",
        )
        .map_err(&map)?;
        write_vector(
            &group,
            "static_frequency",
            &reduction.static_frequencies,
            "rad/s",
        )
        .map_err(&map)?;
        if let (Some(loaded), Some(error)) = (
            reduction.check.loaded_frequency,
            reduction.check.max_relative_error_to_loaded,
        ) {
            write_vector(&group, "loaded_frequency", &[loaded], "rad/s").map_err(&map)?;
            write_vector(&group, "max_relative_error_to_loaded", &[error], "1").map_err(&map)?;
            if let Some(reduced) = reduction.check.reduced_loaded_frequency {
                write_vector(&group, "reduced_loaded_frequency", &[reduced], "rad/s")
                    .map_err(&map)?;
            }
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
