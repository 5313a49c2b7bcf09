//! `rubsim regions`: the analytic whirl/whip regions of a case (physics.md §2):
//! whirl bands and their spin windows, whip and mixed solutions, the μ × W map and
//! the spin map; HDF5, two PNG figures, and the summary the binary prints as a table or
//! JSON (`src/cli/regions.rs`).

use std::f64::consts::PI;

use anyhow::Context;
use rub_analytic::{
    analyse_regions, friction_precession_map, spin_map, ContactLaw, FrictionPrecessionMapRequest,
    RegionRequest, RubModel, SpinMapRequest, WhipGrid, WhirlOutcome,
};
use serde::Serialize;

use crate::InputError;

/// One whirl (or mixed) band: its backward-precession range and spin window.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct BandSummary {
    pub case: String,
    pub backward_precession_min_rad_per_s: f64,
    pub backward_precession_max_rad_per_s: f64,
    pub spin_min_rad_per_s: f64,
    pub spin_max_rad_per_s: f64,
}

/// One whip solution: its precession, phases, normal forces and lowest spin.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct WhipSummary {
    pub backward_precession_rad_per_s: f64,
    pub relative_phases_deg: Vec<f64>,
    pub normal_force_n: Vec<f64>,
    pub minimum_spin_rad_per_s: f64,
    pub residual: f64,
}

/// What `rubsim regions` prints (`--json`): bands, whip and mixed solutions.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct Summary {
    /// The case, the file and its figures.
    #[serde(flatten)]
    pub written: crate::Written,
    pub contact_law: String,
    pub radius_to_clearance: Vec<f64>,
    pub pinned_precession_at_rest_rad_per_s: Vec<f64>,
    pub whirl_note: Option<String>,
    pub whirl_bands: Vec<BandSummary>,
    pub whip: Vec<WhipSummary>,
    pub mixed_bands: Vec<BandSummary>,
}

/// Computes the analytic regions of `case` (whirl bands, whip and mixed solutions, the
/// μ × W and spin maps), writes them to `output` (and the two PNGs beside it), and
/// returns the summary `rubsim regions` prints.
pub fn execute(
    case: &rub_config::Case,
    output: &std::path::Path,
    options: &crate::RunOptions,
) -> anyhow::Result<Summary> {
    let settings = &case.regions;
    if let Err(error) = case.system.coupled().complex_form() {
        return Err(InputError(format!(
            "regions: {error}. The analytic regions are built on the isotropic complex form, \
             which an anisotropic model does not have; what works on it: `rubsim modes` \
             (real form, tracked Campbell lines), `rubsim branches` (periodic orbits by \
             shooting) and `rubsim simulate` / `rubsim sweep` \
             started from rest (`[simulate] initial_state = \"rest\"`, \
             `[sweep] start = \"rest\"`) or from the rolling orbit of its isotropic \
             average (`\"rolling\"`, the mismatch reported)"
        ))
        .into());
    }
    let (law, law_label) = match settings.contact_stiffness {
        Some(stiffness) => (
            ContactLaw::Linear { stiffness },
            format!("linear, k = {stiffness} N/m"),
        ),
        None => (ContactLaw::Rigid, "rigid".to_string()),
    };
    let model = RubModel::new(&case.system, law).map_err(|e| {
        InputError(format!(
            "regions: {e} (the analytic solver needs an isotropic model)"
        ))
    })?;
    let pinned = model
        .pinned_precessions(0.0)
        .context("pinned frequencies")?;
    let (w_min, w_max) = match settings.precession_range {
        Some(range) => range,
        None => {
            let highest = pinned.iter().fold(0.0_f64, |acc, p| acc.max(p.abs()));
            if highest <= 0.0 {
                return Err(InputError("regions: the pinned system has no oscillatory mode; give [regions] precession_min_rad_per_s and precession_max_rad_per_s".into()).into());
            }
            (1e-3 * highest, 3.0 * highest)
        }
    };
    let report = analyse_regions(
        &model,
        &RegionRequest {
            min_backward_precession: w_min,
            max_backward_precession: w_max,
            whirl_points: settings.whirl_points,
            phase_scan_points: settings.phase_points,
            whip_precession_points: settings.whip_precession_points,
            whip_phase_points: settings.whip_phase_points,
        },
    )
    .context("region analysis")?;
    let n_c = model.n_contacts();
    let phase_cases = if n_c == 1 {
        vec![vec![0.0]]
    } else {
        let mut out_of_phase = vec![PI; n_c];
        out_of_phase[0] = 0.0;
        vec![vec![0.0; n_c], out_of_phase]
    };
    let whip_grid = WhipGrid {
        min_backward_precession: w_min,
        max_backward_precession: w_max,
        precession_points: settings.whip_precession_points.min(200),
        phase_points: settings.whip_phase_points,
    };
    let friction_map = friction_precession_map(
        &model,
        &FrictionPrecessionMapRequest {
            friction_coefficients: settings.map_friction_coefficients.clone(),
            min_backward_precession: w_min,
            max_backward_precession: w_max,
            points: settings.whirl_points.min(1001),
            phase_cases: phase_cases.clone(),
            whip: Some(whip_grid),
        },
    )
    .context("μ × W map")?;
    let ratios = model.radius_to_clearance_ratios();
    let largest_ratio = ratios.iter().cloned().fold(0.0_f64, f64::max);
    let spin_map = spin_map(
        &model,
        &SpinMapRequest {
            min_spin: w_min / largest_ratio,
            max_spin: w_max / largest_ratio,
            points: 201,
            phases: vec![0.0; n_c],
            whip: whip_grid,
        },
    )
    .context("spin map")?;

    let out = rub_io::regions::RegionsOutput {
        contact_law: law_label.clone(),
        contact_names: case.contact_names(),
        report,
        friction_map,
        spin_map,
    };
    let file = options.create_output("regions", case, output)?;
    rub_io::regions::write_regions(&file, &out)?;
    let written = file.finish()?;
    let mut files = crate::Written::new(&case.name, &written);
    if options.figures {
        let units = rub_io::figures::Units::from_nondimensional(case.nondimensional);
        let mu_png = crate::figure_beside(&written, "-mu-map.png");
        let layout = rub_io::regions::friction_map_png(
            &mu_png,
            &format!("Whirl zones and whip roots: {}", case.name),
            &out,
            units,
        )?;
        files.add_figure(&mu_png, layout);
        let spin_png = crate::figure_beside(&written, "-spin-map.png");
        let layout = rub_io::regions::spin_map_png(
            &spin_png,
            &format!("Spin map: {}", case.name),
            &out,
            largest_ratio,
            units,
        )?;
        files.add_figure(&spin_png, layout);
    }

    let mut whirl_note = None;
    let mut whirl_bands = Vec::new();
    for whirl_case in &out.report.whirl {
        match &whirl_case.outcome {
            WhirlOutcome::Solved(scan) => {
                whirl_bands.extend(scan.bands.iter().map(|band| BandSummary {
                    case: whirl_case.label.clone(),
                    backward_precession_min_rad_per_s: band.lower.backward_precession,
                    backward_precession_max_rad_per_s: band.upper.backward_precession,
                    spin_min_rad_per_s: band.lower.spin,
                    spin_max_rad_per_s: band.upper.spin,
                }))
            }
            WhirlOutcome::UnequalRadiusToClearance { ratios } => {
                whirl_note = Some(format!(
                    "no whirl: rolling at every contact needs equal R/C, and R/C = {ratios:?}; whip and mixed solutions are given"
                ));
            }
        }
    }
    let summary = Summary {
        written: files,
        contact_law: law_label,
        radius_to_clearance: ratios,
        pinned_precession_at_rest_rad_per_s: out.report.pinned_precessions_at_rest.clone(),
        whirl_note,
        whirl_bands,
        whip: out
            .report
            .whip
            .solutions
            .iter()
            .map(|s| WhipSummary {
                backward_precession_rad_per_s: s.forces.backward_precession,
                relative_phases_deg: s.forces.phases.iter().map(|p| p.to_degrees()).collect(),
                normal_force_n: s.forces.normal_force.clone(),
                minimum_spin_rad_per_s: s.minimum_spin,
                residual: s.residual,
            })
            .collect(),
        mixed_bands: out
            .report
            .mixed
            .iter()
            .flat_map(|report| {
                report.bands.iter().map(move |band| BandSummary {
                    case: format!("contact {} rolling", report.rolling_contact),
                    backward_precession_min_rad_per_s: band.min_backward_precession,
                    backward_precession_max_rad_per_s: band.max_backward_precession,
                    spin_min_rad_per_s: band.min_spin,
                    spin_max_rad_per_s: band.max_spin,
                })
            })
            .collect(),
    };
    Ok(summary)
}
