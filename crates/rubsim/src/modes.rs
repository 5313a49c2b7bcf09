//! `rubsim modes`: Campbell data of the rotor alone, the stator alone and the
//! pinned system, an optional modal-reduction check, HDF5 and PNG output, and the
//! summary the binary prints as a table or JSON (`src/cli/modes.rs`).

use anyhow::Context;
use rub_model::{campbell, campbell_real, reduce_with, Campbell, ReductionOptions, WhirlDirection};
use serde::Serialize;

/// One mode at a spin: its whirl direction, damped frequency and damping ratio.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ModeSummary {
    pub direction: &'static str,
    pub frequency_rad_per_s: f64,
    pub damping_ratio: f64,
}

/// The lowest modes of one model (rotor, stator, pinned) at one spin.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ModelSummary {
    pub model: String,
    pub spin_rad_per_s: f64,
    pub modes: Vec<ModeSummary>,
}

#[derive(Debug, Serialize)]
/// What `rubsim modes` prints (`--json`): the lowest modes at the first and last spin.
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct Summary {
    pub case: String,
    pub output: String,
    pub figure: Option<String>,
    pub form: String,
    pub spin_min_rad_per_s: f64,
    pub spin_max_rad_per_s: f64,
    pub spin_points: usize,
    pub models: Vec<ModelSummary>,
    pub reduction_max_relative_error: Option<f64>,
    pub reduction_max_relative_error_half_band: Option<f64>,
    pub reduction_reduced_loaded_frequency_rad_per_s: Option<f64>,
    pub reduction_kept_modes: Option<usize>,
    pub reduction_basis: Option<&'static str>,
    pub reduction_static_vectors: Option<usize>,
    pub reduction_loaded_frequency_rad_per_s: Option<f64>,
    pub reduction_max_relative_error_to_loaded: Option<f64>,
    /// Spins whose eigenvalue iteration failed in every attempt (plain, balanced,
    /// shifted): written as NaN, the rest of the diagram kept.
    pub warnings: Vec<String>,
}

fn summarise(name: &str, campbell: &Campbell, spin_idx: usize, count: usize) -> ModelSummary {
    let mut modes: Vec<ModeSummary> = Vec::new();
    for direction in [WhirlDirection::Forward, WhirlDirection::Backward] {
        for mode in campbell.lowest(direction, count)[spin_idx].iter() {
            modes.push(ModeSummary {
                direction: direction.label(),
                frequency_rad_per_s: mode.damped_frequency(),
                damping_ratio: mode.damping_ratio,
            });
        }
    }
    modes.sort_by(|a, b| a.frequency_rad_per_s.total_cmp(&b.frequency_rad_per_s));
    ModelSummary {
        model: name.to_string(),
        spin_rad_per_s: campbell.spins[spin_idx],
        modes,
    }
}

/// Computes the Campbell diagrams (and the modal-reduction check) of `case`, writes
/// them to `output` (and the Campbell PNG beside it), and returns the summary
/// `rubsim modes` prints.
pub fn execute(
    case: &rub_config::Case,
    output: &std::path::Path,
    options: &crate::RunOptions,
) -> anyhow::Result<Summary> {
    let settings = &case.modes;
    let coupled = case.system.coupled();
    let isotropic = coupled.complex_form().is_ok();
    let form_label = if isotropic { "complex" } else { "real" };
    // Models: rotor alone, stator alone, pinned system.
    let rotor = case.system.rotor_alone();
    let stator = case.system.stator_alone();
    let compute = |spins: &[f64]| -> anyhow::Result<Vec<(String, Campbell)>> {
        let models = if isotropic {
            vec![
                (
                    "rotor".to_string(),
                    campbell(&rotor.complex_form()?, spins)?,
                ),
                (
                    "stator".to_string(),
                    campbell(&stator.complex_form()?, spins)?.into_stationary(),
                ),
                (
                    "pinned".to_string(),
                    campbell(&coupled.complex_form()?.pinned(), spins)?,
                ),
            ]
        } else {
            vec![
                (
                    "rotor".to_string(),
                    campbell_real(&rotor.real_form(), spins)?,
                ),
                (
                    "stator".to_string(),
                    campbell_real(&stator.real_form(), spins)?.into_stationary(),
                ),
                (
                    "pinned".to_string(),
                    campbell_real(&coupled.real_form().pinned(), spins)?,
                ),
            ]
        };
        Ok(models)
    };
    let spin_max = match settings.spin_max {
        Some(value) => value,
        None => {
            // Default: 1.5 × the highest of the reported pinned modes at the lowest spin.
            let at_rest = compute(&[settings.spin_min])?;
            let highest = at_rest[2]
                .1
                .lowest(WhirlDirection::Forward, settings.modes_per_direction)[0]
                .iter()
                .map(|m| m.damped_frequency())
                .fold(0.0_f64, f64::max);
            if highest > settings.spin_min {
                1.5 * highest
            } else {
                settings.spin_min + 1.0
            }
        }
    };
    let spins: Vec<f64> = (0..settings.spin_points)
        .map(|idx| {
            settings.spin_min
                + (spin_max - settings.spin_min) * idx as f64 / (settings.spin_points - 1) as f64
        })
        .collect();
    let models = compute(&spins).context("modal analysis")?;
    let warnings: Vec<String> = models
        .iter()
        .flat_map(|(name, campbell)| {
            campbell.missing.iter().map(move |m| {
                format!(
                    "{name}: spin {} rad/s written as missing (NaN): {}",
                    m.spin, m.reason
                )
            })
        })
        .collect();
    let reduction = match settings.reduction_cutoff {
        Some(cutoff) => {
            // The check also runs up to the contact-loaded frequency of a linear law's
            // stiffness (given, or the model default).
            let contact_stiffness = (case.contact_law.exponent == 1.0)
                .then(|| {
                    case.contact_law.stiffness.or_else(|| {
                        rub_config::dynamics::model_scales(case)
                            .ok()
                            .map(|s| s.contact_stiffness())
                    })
                })
                .flatten();
            let options = ReductionOptions {
                cutoff,
                basis: settings.reduction_basis,
                extra_loads: Vec::new(),
                contact_stiffness,
            };
            Some((
                cutoff,
                reduce_with(&coupled.real_form(), &options).map_err(|e| match e {
                    rub_model::ModelError::EmptyReduction { cutoff, lowest } => {
                        anyhow::Error::new(crate::InputError(format!(
                            "{}",
                            rub_config::reduction_cutoff_error("modes", cutoff, lowest)
                        )))
                    }
                    other => anyhow::Error::new(other).context("modal reduction"),
                })?,
            ))
        }
        None => None,
    };

    let file = options.create_output("modes", case, output)?;
    rub_io::modes::write_modes(
        &file,
        &rub_io::modes::ModesOutput {
            contact_names: case.contact_names(),
            campbells: models.clone(),
            modes_per_direction: settings.modes_per_direction,
            form: form_label.into(),
            reduction: reduction.clone(),
        },
    )?;
    let written = file.finish()?;
    let figure = if !options.figures {
        None
    } else {
        let png = crate::figure_beside(&written, "-campbell.png");
        rub_io::figures::campbell_png(
            &png,
            &format!("Campbell diagram: {}", case.name),
            &models,
            settings.modes_per_direction,
            rub_io::figures::Units::from_nondimensional(case.nondimensional),
        )?;
        Some(png)
    };

    let count = settings.modes_per_direction;
    let mut summaries = Vec::new();
    for (name, campbell) in &models {
        summaries.push(summarise(name, campbell, 0, count));
        summaries.push(summarise(name, campbell, spins.len() - 1, count));
    }
    let summary = Summary {
        case: case.name.clone(),
        output: written.display().to_string(),
        figure: figure.as_ref().map(|p| p.display().to_string()),
        form: form_label.into(),
        spin_min_rad_per_s: settings.spin_min,
        spin_max_rad_per_s: spin_max,
        spin_points: spins.len(),
        models: summaries,
        reduction_max_relative_error: reduction.as_ref().map(|(_, r)| r.check.max_relative_error),
        reduction_max_relative_error_half_band: reduction
            .as_ref()
            .map(|(_, r)| r.check.max_relative_error_half_band),
        reduction_reduced_loaded_frequency_rad_per_s: reduction
            .as_ref()
            .and_then(|(_, r)| r.check.reduced_loaded_frequency),
        reduction_kept_modes: reduction.as_ref().map(|(_, r)| r.frequencies.len()),
        reduction_basis: reduction.as_ref().map(|(_, r)| r.kind.name()),
        reduction_static_vectors: reduction.as_ref().map(|(_, r)| r.static_frequencies.len()),
        reduction_loaded_frequency_rad_per_s: reduction
            .as_ref()
            .and_then(|(_, r)| r.check.loaded_frequency),
        reduction_max_relative_error_to_loaded: reduction
            .as_ref()
            .and_then(|(_, r)| r.check.max_relative_error_to_loaded),
        warnings,
    };
    Ok(summary)
}
