//! Region maps as plain data for the IO crate: the friction × precession map
//! (whirl zones, whip roots as curves) and the spin map (whirl windows, the whip
//! frequency beyond). Every field is a `Vec<f64>` (or flags) with its unit documented;
//! nothing here writes files or draws.
//!
//! Whirl forces do not depend on `μ` (rigid or compliant contact alike), so the whirl
//! zone of the `μ × W` map is exactly `{μ ≥ μ_req(W)}` with
//! `μ_req(W) = max_j |F_j|/N_j` (`+∞` where some `N_j ≤ 0`): one kernel solve per `W` and
//! phase case gives the whole column, and the zone boundary is the whirl-locked whip curve.

use crate::error::{require_precession_grid, require_range, Result};
use crate::model::RubModel;
use crate::whip::{whip_solutions, WhipReport, WhipRequest, WhipSolution, WhipSpin};
use crate::whirl::{scan_forces, whirl_scan, WhirlBand, WhirlOutcome, WhirlRequest};

/// Grid of a whip search (see [`WhipRequest`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhipGrid {
    /// Lowest backward precession `W` (rad/s).
    pub min_backward_precession: f64,
    /// Highest backward precession `W` (rad/s).
    pub max_backward_precession: f64,
    /// `W` grid points.
    pub precession_points: usize,
    /// Points per relative phase over `[0, 2π)`.
    pub phase_points: usize,
}

impl WhipGrid {
    fn request(&self, spin: WhipSpin) -> WhipRequest {
        WhipRequest {
            min_backward_precession: self.min_backward_precession,
            max_backward_precession: self.max_backward_precession,
            precession_points: self.precession_points,
            phase_points: self.phase_points,
            spin,
        }
    }
}

/// A `μ × W` map request.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionPrecessionMapRequest {
    /// Friction coefficients of the rows (dimensionless), applied to every contact.
    pub friction_coefficients: Vec<f64>,
    /// Lowest backward precession `W` (rad/s), > 0.
    pub min_backward_precession: f64,
    /// Highest backward precession `W` (rad/s).
    pub max_backward_precession: f64,
    /// `W` grid points, equally spaced, ≥ 2.
    pub points: usize,
    /// Whirl phase cases, e.g. `[[0, 0], [0, π]]` (rad).
    pub phase_cases: Vec<Vec<f64>>,
    /// Whip roots at onset for every row `μ`, if wanted.
    pub whip: Option<WhipGrid>,
}

/// The whirl layer of one phase case.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseCaseMap {
    /// Phases `φ_j` (rad).
    pub phases: Vec<f64>,
    /// `μ_req(W) = max_j |F_j|/N_j` per `W` (dimensionless, `+∞` where some `N_j ≤ 0`).
    pub required_friction: Vec<f64>,
}

/// The `μ × W` map.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionPrecessionMap {
    /// Row values `μ` (dimensionless).
    pub friction_coefficients: Vec<f64>,
    /// Column values: backward precession `W` (rad/s).
    pub backward_precession: Vec<f64>,
    /// Rolling spin `Ω` of each column with rigid contact, `W·C_1/R_1` (rad/s).
    pub spin: Vec<f64>,
    /// One whirl layer per phase case; empty with unequal `R/C` (no whirl).
    pub cases: Vec<PhaseCaseMap>,
    /// `R_j/C_j` per contact when unequal (why `cases` is empty).
    pub unequal_radius_to_clearance: Option<Vec<f64>>,
    /// Whip roots at onset: `μ` of each point (dimensionless).
    pub whip_friction_coefficient: Vec<f64>,
    /// Whip roots at onset: `W` (rad/s).
    pub whip_backward_precession: Vec<f64>,
    /// Whip roots at onset: phase of contact 2 relative to contact 1 (rad; 0 with one contact).
    pub whip_relative_phase: Vec<f64>,
    /// Whip roots at onset: the least spin with forward slip everywhere (rad/s).
    pub whip_minimum_spin: Vec<f64>,
}

impl FrictionPrecessionMap {
    /// Whirl admissible at row `mu_idx`, column `w_idx` of phase case `case_idx`.
    pub fn admissible(&self, case_idx: usize, mu_idx: usize, w_idx: usize) -> bool {
        self.cases[case_idx].required_friction[w_idx] <= self.friction_coefficients[mu_idx]
    }

    /// Admissibility of a phase case as a row-major `[μ][W]` grid of 0/1 (for files).
    pub fn admissible_grid(&self, case_idx: usize) -> Vec<u8> {
        let mut out =
            Vec::with_capacity(self.friction_coefficients.len() * self.backward_precession.len());
        for mu in &self.friction_coefficients {
            out.extend(
                self.cases[case_idx]
                    .required_friction
                    .iter()
                    .map(|req| u8::from(req <= mu)),
            );
        }
        out
    }
}

/// The `μ × W` map (module doc). Cost: `points × phase cases` kernel solves, plus one whip
/// search per row if requested.
pub fn friction_precession_map(
    model: &RubModel,
    request: &FrictionPrecessionMapRequest,
) -> Result<FrictionPrecessionMap> {
    require_precession_grid(
        request.min_backward_precession,
        request.max_backward_precession,
        request.points,
    )?;
    for mu in &request.friction_coefficients {
        crate::error::require_non_negative("friction coefficient", *mu)?;
    }
    for phases in &request.phase_cases {
        model.check_phases(phases)?;
    }
    let span = request.max_backward_precession - request.min_backward_precession;
    let backward_precession: Vec<f64> = (0..request.points)
        .map(|idx| {
            request.min_backward_precession + span * idx as f64 / (request.points - 1) as f64
        })
        .collect();
    let rolling_ratio = model.contacts()[0].clearance / model.contacts()[0].radius;
    let mut map = FrictionPrecessionMap {
        friction_coefficients: request.friction_coefficients.clone(),
        spin: backward_precession
            .iter()
            .map(|w| w * rolling_ratio)
            .collect(),
        backward_precession,
        cases: Vec::new(),
        unequal_radius_to_clearance: None,
        whip_friction_coefficient: Vec::new(),
        whip_backward_precession: Vec::new(),
        whip_relative_phase: Vec::new(),
        whip_minimum_spin: Vec::new(),
    };
    if model.common_radius_to_clearance().is_none() {
        map.unequal_radius_to_clearance = Some(model.radius_to_clearance_ratios());
    } else {
        let mut workspace = model.workspace();
        for phases in &request.phase_cases {
            map.cases.push(PhaseCaseMap {
                phases: phases.clone(),
                required_friction: Vec::with_capacity(request.points),
            });
        }
        // W outer, phase cases inner: the cases share A(ω, Ω) at each W (one evaluation).
        for &w in &map.backward_precession {
            for case in &mut map.cases {
                let forces = scan_forces(model, w, &case.phases, &mut workspace)?;
                let mut required = 0.0_f64;
                for (normal, friction) in forces.normal_force.iter().zip(&forces.friction_force) {
                    required = if *normal > 0.0 {
                        required.max(friction.abs() / normal)
                    } else {
                        f64::INFINITY
                    };
                }
                case.required_friction.push(required);
            }
        }
    }
    if let Some(grid) = request.whip {
        for &mu in &request.friction_coefficients {
            let row_model = model.with_friction_coefficient(mu)?;
            let report = whip_solutions(&row_model, &grid.request(WhipSpin::Onset))?;
            for solution in report.solutions {
                map.whip_friction_coefficient.push(mu);
                map.whip_backward_precession
                    .push(solution.forces.backward_precession);
                map.whip_relative_phase
                    .push(solution.forces.phases.get(1).copied().unwrap_or(0.0));
                map.whip_minimum_spin.push(solution.minimum_spin);
            }
        }
    }
    Ok(map)
}

/// A spin map request.
#[derive(Debug, Clone, PartialEq)]
pub struct SpinMapRequest {
    /// Lowest spin `Ω` (rad/s), > 0.
    pub min_spin: f64,
    /// Highest spin `Ω` (rad/s).
    pub max_spin: f64,
    /// Spin grid points, ≥ 2.
    pub points: usize,
    /// Whirl phases `φ_j` (rad).
    pub phases: Vec<f64>,
    /// Grid of the whip searches.
    pub whip: WhipGrid,
}

/// A spin interval of admissible whirl.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinWindow {
    /// Lowest spin (rad/s).
    pub min_spin: f64,
    /// Highest spin (rad/s).
    pub max_spin: f64,
    /// Backward precession at the lowest spin (rad/s).
    pub min_backward_precession: f64,
    /// Backward precession at the highest spin (rad/s).
    pub max_backward_precession: f64,
}

impl From<&WhirlBand> for SpinWindow {
    /// The window between a band's lower and upper edge.
    fn from(band: &WhirlBand) -> Self {
        SpinWindow {
            min_spin: band.lower.spin,
            max_spin: band.upper.spin,
            min_backward_precession: band.lower.backward_precession,
            max_backward_precession: band.upper.backward_precession,
        }
    }
}

/// The spin map: what steady motions exist at each spin.
#[derive(Debug, Clone, PartialEq)]
pub struct SpinMap {
    /// Whirl grid: spin `Ω` (rad/s) (equally spaced with rigid contact).
    pub whirl_spin: Vec<f64>,
    /// Whirl grid: rolling backward precession `W` (rad/s).
    pub whirl_backward_precession: Vec<f64>,
    /// Whirl admissible at each grid spin.
    pub whirl_admissible: Vec<bool>,
    /// `max_j |F_j|/N_j` at each grid spin (dimensionless).
    pub whirl_required_friction: Vec<f64>,
    /// Refined whirl windows.
    pub whirl_windows: Vec<SpinWindow>,
    /// `R_j/C_j` per contact when unequal (no whirl).
    pub unequal_radius_to_clearance: Option<Vec<f64>>,
    /// Whip points: spin (rad/s), one entry per solution per grid spin.
    pub whip_spin: Vec<f64>,
    /// Whip points: backward precession `W` (rad/s).
    pub whip_backward_precession: Vec<f64>,
    /// Whip points: least slip ratio over the contacts (dimensionless, > 0).
    pub whip_min_slip_ratio: Vec<f64>,
    /// Whip solutions at onset (where each whip branch starts, `minimum_spin`).
    pub whip_onset: WhipReport,
}

/// The spin map. Without polar inertia the whip frequencies do not depend on `Ω`: one
/// search at onset serves every spin. With polar inertia, one search per grid spin.
pub fn spin_map(model: &RubModel, request: &SpinMapRequest) -> Result<SpinMap> {
    require_range(
        "spin",
        request.min_spin,
        request.max_spin,
        request.points,
        2,
    )?;
    model.check_phases(&request.phases)?;
    let whip_onset = whip_solutions(model, &request.whip.request(WhipSpin::Onset))?;
    let mut map = SpinMap {
        whirl_spin: Vec::new(),
        whirl_backward_precession: Vec::new(),
        whirl_admissible: Vec::new(),
        whirl_required_friction: Vec::new(),
        whirl_windows: Vec::new(),
        unequal_radius_to_clearance: None,
        whip_spin: Vec::new(),
        whip_backward_precession: Vec::new(),
        whip_min_slip_ratio: Vec::new(),
        whip_onset,
    };
    match model.common_radius_to_clearance() {
        None => map.unequal_radius_to_clearance = Some(model.radius_to_clearance_ratios()),
        Some(ratio) => {
            let outcome = whirl_scan(
                model,
                &WhirlRequest {
                    min_backward_precession: request.min_spin * ratio,
                    max_backward_precession: request.max_spin * ratio,
                    points: request.points,
                    phases: request.phases.clone(),
                },
            )?;
            if let WhirlOutcome::Solved(scan) = outcome {
                map.whirl_spin = scan.spin;
                map.whirl_backward_precession = scan.backward_precession;
                map.whirl_admissible = scan.admissible;
                map.whirl_required_friction = scan.required_friction;
                map.whirl_windows = scan.bands.iter().map(SpinWindow::from).collect();
            }
        }
    }
    let span = request.max_spin - request.min_spin;
    for spin_idx in 0..request.points {
        let spin = request.min_spin + span * spin_idx as f64 / (request.points - 1) as f64;
        let solutions: Vec<WhipSolution> = if model.receptance().has_polar_inertia() {
            whip_solutions(model, &request.whip.request(WhipSpin::Fixed(spin)))?.solutions
        } else {
            map.whip_onset
                .solutions
                .iter()
                .filter(|solution| solution.minimum_spin < spin)
                .cloned()
                .map(|mut solution| {
                    solution.forces.spin = spin;
                    solution.slip_ratio = model
                        .contacts()
                        .iter()
                        .zip(&solution.forces.displacement_magnitude)
                        .map(|(contact, d)| {
                            1.0 - solution.forces.backward_precession * d / (spin * contact.radius)
                        })
                        .collect();
                    solution
                })
                .collect()
        };
        for solution in solutions {
            map.whip_spin.push(spin);
            map.whip_backward_precession
                .push(solution.forces.backward_precession);
            map.whip_min_slip_ratio.push(
                solution
                    .slip_ratio
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min),
            );
        }
    }
    Ok(map)
}
