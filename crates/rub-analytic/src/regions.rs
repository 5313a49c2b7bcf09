//! One call for the region summary the CLI prints (`rubsim regions`): pinned
//! frequencies, whirl bands in phase and out of phase (and over the relative phase),
//! whip solutions at onset, and mixed solutions. Plain data; no printing here.

use std::f64::consts::PI;

use crate::error::{require_precession_grid, Result};
use crate::maps::WhipGrid;
use crate::model::RubModel;
use crate::whip::{
    mixed_solutions, whip_solutions, MixedReport, MixedRequest, WhipReport, WhipRequest, WhipSpin,
};
use crate::whirl::{
    whirl_phase_scan, whirl_scan, PhaseScan, PhaseScanRequest, WhirlOutcome, WhirlRequest,
};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRequest {
    /// Lowest backward precession `W` (rad/s), > 0.
    pub min_backward_precession: f64,
    /// Highest backward precession `W` (rad/s).
    pub max_backward_precession: f64,
    /// Whirl grid points, ≥ 2.
    pub whirl_points: usize,
    /// Relative-phase grid points of the phase scan (two or more contacts); 0 skips it.
    pub phase_scan_points: usize,
    /// Grid of the whip and mixed searches, over the same `W` range.
    pub whip_precession_points: usize,
    /// Phase points of the whip and mixed searches over `[0, 2π)`, ≥ 4.
    pub whip_phase_points: usize,
}

/// Whirl at one set of phases.
#[derive(Debug, Clone, PartialEq)]
pub struct WhirlCase {
    /// "in phase", "out of phase" or "single contact".
    pub label: String,
    /// Phases `φ_j` (rad).
    pub phases: Vec<f64>,
    /// The scan, or why there is none.
    pub outcome: WhirlOutcome,
}

/// The region summary.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionReport {
    /// Precessions of the pinned system at zero spin (rad/s, signed): whip sits just
    /// below the pinned ("bounce") frequencies (physics.md §2.1).
    pub pinned_precessions_at_rest: Vec<f64>,
    /// Whirl cases: one for a single contact; in phase (`φ_j = 0`) and out of phase
    /// (`φ_j = π` for `j ≥ 2`) otherwise.
    pub whirl: Vec<WhirlCase>,
    /// Whirl over the phase of contact 2 (two or more contacts, if requested).
    pub phase_scan: Option<PhaseScan>,
    /// Whip solutions at onset, with the least spin of each.
    pub whip: WhipReport,
    /// Mixed solutions, one report per rolling contact; computed only with unequal `R/C`
    /// (with equal `R/C` the slipping contacts would slip backwards).
    pub mixed: Vec<MixedReport>,
}

/// The whirl phase cases of a model with `n_contacts` contacts, labelled: the single
/// contact at phase 0, or every contact in phase and contact 1 against the others at `π`.
pub fn whirl_phase_cases(n_contacts: usize) -> Vec<(String, Vec<f64>)> {
    if n_contacts == 1 {
        return vec![("single contact".to_string(), vec![0.0])];
    }
    let mut out_of_phase = vec![PI; n_contacts];
    out_of_phase[0] = 0.0;
    vec![
        ("in phase".to_string(), vec![0.0; n_contacts]),
        ("out of phase".to_string(), out_of_phase),
    ]
}

/// Computes the region summary.
pub fn analyse_regions(model: &RubModel, request: &RegionRequest) -> Result<RegionReport> {
    require_precession_grid(
        request.min_backward_precession,
        request.max_backward_precession,
        request.whirl_points,
    )?;
    let n_c = model.n_contacts();
    let cases = whirl_phase_cases(n_c);
    let mut whirl = Vec::new();
    for (label, phases) in cases {
        let outcome = whirl_scan(
            model,
            &WhirlRequest {
                min_backward_precession: request.min_backward_precession,
                max_backward_precession: request.max_backward_precession,
                points: request.whirl_points,
                phases: phases.clone(),
            },
        )?;
        whirl.push(WhirlCase {
            label,
            phases,
            outcome,
        });
    }
    let phase_scan = if n_c >= 2 && request.phase_scan_points > 0 {
        whirl_phase_scan(
            model,
            &PhaseScanRequest {
                whirl: WhirlRequest {
                    min_backward_precession: request.min_backward_precession,
                    max_backward_precession: request.max_backward_precession,
                    points: request.whirl_points,
                    phases: vec![0.0; n_c],
                },
                scanned_contact: 1,
                phase_points: request.phase_scan_points,
            },
        )?
    } else {
        None
    };
    let grid = WhipGrid {
        min_backward_precession: request.min_backward_precession,
        max_backward_precession: request.max_backward_precession,
        precession_points: request.whip_precession_points,
        phase_points: request.whip_phase_points,
    };
    let whip = whip_solutions(
        model,
        &WhipRequest {
            min_backward_precession: grid.min_backward_precession,
            max_backward_precession: grid.max_backward_precession,
            precession_points: grid.precession_points,
            phase_points: grid.phase_points,
            spin: WhipSpin::Onset,
        },
    )?;
    let mut mixed = Vec::new();
    if n_c >= 2 && model.common_radius_to_clearance().is_none() {
        for rolling_contact in 0..n_c {
            mixed.push(mixed_solutions(
                model,
                &MixedRequest {
                    rolling_contact,
                    min_backward_precession: grid.min_backward_precession,
                    max_backward_precession: grid.max_backward_precession,
                    precession_points: grid.precession_points,
                    phase_points: grid.phase_points,
                },
            )?);
        }
    }
    Ok(RegionReport {
        pinned_precessions_at_rest: model.pinned_precessions(0.0)?,
        whirl,
        phase_scan,
        whip,
        mixed,
    })
}
