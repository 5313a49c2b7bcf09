//! Branches of steady solutions in spin: seeds from the analytic solver's whirl bands and
//! whip roots, Newton at the seed spin, pseudo-arclength continuation up and down in `Ω`
//! ([`crate::continuation`]), the stability of every point ([`crate::stability`]), folds,
//! Hopf points, and the jumps and hysteresis they predict.
//!
//! Seeds: one per whirl band (per phase case) whose rolling spin window meets the spin
//! range, at the middle of the overlap; one per whip root at onset (`WhipSpin::Onset`),
//! at `max(1.05 Ω_min, Ω_lo)`. A seed whose solution already lies on a traced branch is
//! skipped. With regularised friction a whirl band and the whip roots at its edges are one
//! smooth branch (rolling turns into slipping where `|F_t| → μN`), so fewer branches than
//! seeds is the rule.
//!
//! Predictions (physics.md §4's definitions): **jump-up** is where, rising in `Ω` on a
//! stable whirl segment, the solution stops being stable whirl; **jump-down** where,
//! falling on a stable whip segment, it stops being stable whip. Each says whether it is a
//! continuous change of regime on a stable branch, a fold, or a loss of stability.
//! **Hysteresis intervals** are spin intervals where two or more stable segments coexist.

use num_complex::Complex64;
use rub_analytic::{
    whip_solutions, whirl_scan, ContactForces, EdgeCause, RubModel, WhipRequest, WhipSpin,
    WhirlOutcome, WhirlRequest,
};
use rub_dynamics::ContactLaw;
use rub_model::System;

use crate::continuation::{continue_branch, ContinuationWork, Problem, StopReason};
use crate::error::Result;
use crate::model::{SlipScaling, SteadyModel};
use crate::solution::{
    describe, matched_analytic_model, orbit_state, rolling_forces, scaled_settings, solve_steady,
    SolutionRegime, SteadySolution,
};
use crate::stability::{stability, Stability};

/// What to trace.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchRequest {
    /// Spin range `[Ω_lo, Ω_hi]` (rad/s), `0 < Ω_lo < Ω_hi`.
    pub spin_range: (f64, f64),
    /// Backward-precession range `[W_lo, W_hi]` (rad/s) of the analytic whirl and whip search.
    pub precession_range: (f64, f64),
    /// Grid points of that search in `W`, ≥ 2.
    pub precession_points: usize,
    /// Grid points per relative phase of the whip search (two or more contacts), ≥ 4.
    pub phase_points: usize,
    /// Whirl phase cases `φ_j` (rad), e.g. `[[0, 0], [0, π]]`.
    pub whirl_phases: Vec<Vec<f64>>,
    /// Largest number of points of one direction of one branch.
    pub max_points: usize,
}

impl BranchRequest {
    /// The request `rubsim branches` and a sweep's prediction use for `system` over
    /// `spin_range` (rad/s): the whip and whirl search over `precession_range`
    /// (backward, rad/s) or, when `None`, over `[1e-3 p, max(3 p, 1.2 Ω_hi max R/C)]` with
    /// `p` the highest pinned precession at rest; `precession_points` clamped to
    /// `[50, 2000]`; whirl in phase (and, with two or more contacts, contact 1 against
    /// the rest out of phase); 5000 points per direction.
    pub fn for_system(
        system: &System,
        spin_range: (f64, f64),
        precession_range: Option<(f64, f64)>,
        precession_points: usize,
        phase_points: usize,
    ) -> Result<Self> {
        let precession_range = match precession_range {
            Some(range) => range,
            None => {
                let analytic = RubModel::new(system, rub_analytic::ContactLaw::Rigid)?;
                let highest = analytic
                    .pinned_precessions(0.0)?
                    .iter()
                    .fold(0.0_f64, |acc, p| acc.max(p.abs()));
                let rolling = spin_range.1
                    * analytic
                        .radius_to_clearance_ratios()
                        .iter()
                        .fold(0.0_f64, |a, b| a.max(*b));
                (1e-3 * highest, (3.0 * highest).max(1.2 * rolling))
            }
        };
        let n_c = system.contacts().len();
        let whirl_phases = if n_c == 1 {
            vec![vec![0.0]]
        } else {
            let mut out_of_phase = vec![std::f64::consts::PI; n_c];
            out_of_phase[0] = 0.0;
            vec![vec![0.0; n_c], out_of_phase]
        };
        Ok(Self {
            spin_range,
            precession_range,
            precession_points: precession_points.clamp(50, 2000),
            phase_points,
            whirl_phases,
            max_points: 5000,
        })
    }
}

/// Where a branch came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Seed {
    /// A whirl band of the analytic solver, with its phases (rad).
    Whirl {
        /// `φ_j`.
        phases: Vec<f64>,
    },
    /// A whip root at onset: its backward precession (rad/s) and phases (rad).
    Whip {
        /// `W` of the root.
        backward_precession: f64,
        /// `φ_j`.
        phases: Vec<f64>,
    },
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The steady solution.
    pub solution: SteadySolution,
    /// Its stability.
    pub stability: Stability,
}

/// A fold (saddle-node) of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Fold {
    /// Spin (rad/s).
    pub spin: f64,
    /// Precession `ω` (rad/s).
    pub precession: f64,
    /// `|d_1|/C_1`.
    pub displacement_ratio: f64,
}

/// Where a complex pair of eigenvalues crosses the imaginary axis (a modulated orbit is
/// born): located by linear interpolation of the pair's real part between two points.
#[derive(Debug, Clone, PartialEq)]
pub struct Hopf {
    /// Spin (rad/s).
    pub spin: f64,
    /// Precession `ω` (rad/s) of the steady orbit there.
    pub precession: f64,
    /// Modulation frequency `|Im λ|` (rad/s) in the rotating frame.
    pub frequency: f64,
}

/// A real eigenvalue crossing zero away from a fold (a branch point or a pitchfork).
#[derive(Debug, Clone, PartialEq)]
pub struct RealCrossing {
    /// Spin (rad/s), interpolated.
    pub spin: f64,
    /// Precession `ω` (rad/s).
    pub precession: f64,
}

/// One traced branch, its points ordered along the branch (not necessarily by spin).
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The seed it was found from.
    pub seed: Seed,
    /// Points along the branch.
    pub points: Vec<BranchPoint>,
    /// Folds in spin.
    pub folds: Vec<Fold>,
    /// Hopf points.
    pub hopf: Vec<Hopf>,
    /// Real crossings away from folds.
    pub real_crossings: Vec<RealCrossing>,
    /// Why each end stopped: `[start end, finish end]` along `points`.
    pub stops: [StopReason; 2],
    /// Continuation work (both directions).
    pub work: ContinuationWork,
}

/// How a stable segment ends, seen from inside it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentEnd {
    /// The branch folds back in spin.
    Fold,
    /// An eigenvalue crosses into the right half-plane.
    LossOfStability,
    /// The branch stops being traced (spin range, lift-off or the step limit).
    BranchEnd,
}

/// A maximal run of stable points of one branch.
#[derive(Debug, Clone, PartialEq)]
pub struct StableSegment {
    /// Index of the branch.
    pub branch: usize,
    /// First and last point index (inclusive) along the branch.
    pub points: (usize, usize),
    /// Spin interval `[min, max]` covered (rad/s).
    pub spin_interval: (f64, f64),
    /// How it ends at its lower-spin and upper-spin end.
    pub ends: (SegmentEnd, SegmentEnd),
}

/// How a predicted jump happens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JumpKind {
    /// The regime changes continuously on a stable branch (no jump in the orbit).
    Continuous,
    /// The stable solution ends at a fold: the motion must jump.
    Fold,
    /// The stable solution loses stability: the motion must leave it.
    LossOfStability,
    /// The stable part ends where the branch was no longer traced.
    BranchEnd,
}

impl JumpKind {
    /// Lower-case name for output.
    pub fn name(&self) -> &'static str {
        match self {
            JumpKind::Continuous => "continuous",
            JumpKind::Fold => "fold",
            JumpKind::LossOfStability => "loss-of-stability",
            JumpKind::BranchEnd => "branch-end",
        }
    }
}

/// A predicted jump.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictedJump {
    /// Spin (rad/s) where the regime ends on the stable segment (last stable whirl point
    /// rising, last stable whip point falling): where the sweep should see the change.
    pub spin: f64,
    /// Branch index.
    pub branch: usize,
    /// Continuous if the regime changes on the stable segment, else how the segment ends.
    pub kind: JumpKind,
    /// Spin (rad/s) where the stable segment itself ends on that side (equal to `spin`
    /// unless `kind` is `Continuous`).
    pub stable_until: f64,
    /// How the stable segment ends on that side.
    pub segment_end: SegmentEnd,
}

/// Everything traced, and what it predicts.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchReport {
    /// Branches.
    pub branches: Vec<Branch>,
    /// Stable segments of every branch.
    pub stable_segments: Vec<StableSegment>,
    /// Rising: where stable whirl ends.
    pub jump_up: Vec<PredictedJump>,
    /// Falling: where stable whip ends.
    pub jump_down: Vec<PredictedJump>,
    /// Spin intervals (rad/s) where two or more stable segments coexist.
    pub coexistence: Vec<(f64, f64)>,
    /// Seeds whose Newton solve failed, with the message.
    pub failed_seeds: Vec<(Seed, String)>,
}

/// The equations plus a lift-off stop, as the continued problem.
struct Traced<'a> {
    model: &'a mut SteadyModel,
}

impl Problem for Traced<'_> {
    type Error = crate::error::SteadyError;
    fn size(&self) -> usize {
        self.model.size()
    }
    fn residual(&mut self, u: &[f64], p: f64, out: &mut [f64]) -> Result<()> {
        self.model.residual(u, p, out)
    }
    fn jacobian(
        &mut self,
        u: &[f64],
        p: f64,
        by_unknowns: &mut nalgebra::DMatrix<f64>,
        by_parameter: &mut nalgebra::DVector<f64>,
    ) -> Result<()> {
        self.model.jacobian(u, p, by_unknowns, by_parameter)
    }
    /// Every contact pressed, and the precession backward.
    fn admissible(&mut self, u: &[f64], p: f64) -> bool {
        let dim = self.model.state_dimension();
        if u[dim] >= 0.0 || p <= 0.0 {
            return false;
        }
        match self.model.contact_states(&u[..dim], p) {
            Ok(states) => states.iter().all(|c| c.normal_force > 0.0),
            Err(_) => false,
        }
    }
}

/// Traces the branch through a converged solution both ways in spin.
pub fn trace_branch(
    model: &mut SteadyModel,
    seed: Seed,
    solution: &SteadySolution,
    spin_range: (f64, f64),
    max_points: usize,
) -> Result<Branch> {
    let mut settings = scaled_settings(model, &solution.state, solution.precession, solution.spin);
    settings.parameter_range = spin_range;
    settings.max_points = max_points;
    let mut unknowns = solution.state.clone();
    unknowns.push(solution.precession);
    let mut traced = Traced { model };
    let down = continue_branch(&mut traced, &unknowns, solution.spin, -1.0, &settings)?;
    let up = continue_branch(&mut traced, &unknowns, solution.spin, 1.0, &settings)?;
    let model = traced.model;
    let dim = model.state_dimension();
    let mut raw: Vec<(Vec<f64>, f64)> = down
        .points
        .iter()
        .rev()
        .map(|p| (p.unknowns.clone(), p.parameter))
        .collect();
    raw.extend(
        up.points
            .iter()
            .skip(1)
            .map(|p| (p.unknowns.clone(), p.parameter)),
    );
    let mut points = Vec::with_capacity(raw.len());
    for (u, spin) in &raw {
        let solution = describe(model, &u[..dim], u[dim], *spin)?;
        let stability = stability(model, &u[..dim], u[dim], *spin)?;
        points.push(BranchPoint {
            solution,
            stability,
        });
    }
    let mut folds = Vec::new();
    for fold in down.folds.iter().chain(&up.folds) {
        let contact = model.contact_displacement(0, &fold.unknowns[..model.n_coordinates()]);
        folds.push(Fold {
            spin: fold.parameter,
            precession: fold.unknowns[dim],
            displacement_ratio: contact[0].hypot(contact[1]) / model.clearances()[0],
        });
    }
    folds.sort_by(|a, b| a.spin.total_cmp(&b.spin));
    let (hopf, real_crossings) = crossings(&points, &folds);
    let work = ContinuationWork {
        residuals: down.work.residuals + up.work.residuals,
        jacobians: down.work.jacobians + up.work.jacobians,
        refused_steps: down.work.refused_steps + up.work.refused_steps,
    };
    Ok(Branch {
        seed,
        points,
        folds,
        hopf,
        real_crossings,
        stops: [down.stop, up.stop],
        work,
    })
}

/// Changes of the unstable count between consecutive points: a complex pair is a Hopf
/// point; a real eigenvalue is a fold if one lies between the points, else a real crossing.
pub(crate) fn crossings(points: &[BranchPoint], folds: &[Fold]) -> (Vec<Hopf>, Vec<RealCrossing>) {
    let mut hopf = Vec::new();
    let mut real = Vec::new();
    for pair in points.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        if a.stability.unstable_count == b.stability.unstable_count {
            continue;
        }
        // The eigenvalue that crossed: one of the point with more unstable eigenvalues,
        // in the right half-plane, whose nearest eigenvalue at the other point is in the
        // left half-plane (the closest such pair).
        let (more, less) = if a.stability.unstable_count > b.stability.unstable_count {
            (a, b)
        } else {
            (b, a)
        };
        let nearest = |value: Complex64| {
            less.stability
                .eigenvalues
                .iter()
                .min_by(|x, y| (**x - value).norm().total_cmp(&(**y - value).norm()))
                .copied()
                .unwrap_or(value)
        };
        let Some((crossing, partner)) = more
            .stability
            .eigenvalues
            .iter()
            .filter(|v| v.re > 0.0)
            .map(|v| (*v, nearest(*v)))
            .filter(|(_, w)| w.re <= 0.0)
            .min_by(|x, y| (x.0 - x.1).norm().total_cmp(&(y.0 - y.1).norm()))
        else {
            continue;
        };
        let fraction = if (crossing.re - partner.re).abs() > 0.0 {
            partner.re / (partner.re - crossing.re)
        } else {
            0.5
        };
        let (from, to) = (less, more);
        let spin = from.solution.spin + fraction * (to.solution.spin - from.solution.spin);
        let precession = from.solution.precession
            + fraction * (to.solution.precession - from.solution.precession);
        let (lo, hi) = (
            a.solution.spin.min(b.solution.spin),
            a.solution.spin.max(b.solution.spin),
        );
        let fold_between = folds
            .iter()
            .any(|fold| fold.spin >= lo - 1e-12 * hi && fold.spin <= hi + 1e-12 * hi);
        let is_complex =
            crossing.im.abs() > 1e-6 * crossing.norm().max(1e-300) && crossing.im.abs() > 1e-9;
        if is_complex {
            hopf.push(Hopf {
                spin,
                precession,
                frequency: crossing.im.abs(),
            });
        } else if !fold_between {
            real.push(RealCrossing { spin, precession });
        }
    }
    (hopf, real)
}

/// Whether `solution` lies on `branch` (same spin, `ω` and `|d_j|` within 1e-4 relative
/// on a segment of the branch that brackets the spin).
pub(crate) fn on_branch(branch: &Branch, solution: &SteadySolution) -> bool {
    branch.points.windows(2).any(|pair| {
        let (a, b) = (&pair[0].solution, &pair[1].solution);
        let (lo, hi) = (a.spin.min(b.spin), a.spin.max(b.spin));
        if solution.spin < lo || solution.spin > hi || hi == lo {
            return false;
        }
        let t = (solution.spin - a.spin) / (b.spin - a.spin);
        let precession = a.precession + t * (b.precession - a.precession);
        let close_precession =
            (precession - solution.precession).abs() <= 1e-4 * solution.precession.abs();
        let close_contacts = solution.contacts.iter().enumerate().all(|(idx, c)| {
            let ratio = a.contacts[idx].displacement_ratio
                + t * (b.contacts[idx].displacement_ratio - a.contacts[idx].displacement_ratio);
            (ratio - c.displacement_ratio).abs() <= 1e-4 * c.displacement_ratio
        });
        close_precession && close_contacts
    })
}

/// Seeds from the analytic solver: `(seed, forces, spin)`.
pub(crate) fn seeds(
    analytic: &RubModel,
    request: &BranchRequest,
) -> Result<Vec<(Seed, ContactForces, f64)>> {
    let (spin_lo, spin_hi) = request.spin_range;
    let mut out = Vec::new();
    for phases in &request.whirl_phases {
        let outcome = whirl_scan(
            analytic,
            &WhirlRequest {
                min_backward_precession: request.precession_range.0,
                max_backward_precession: request.precession_range.1,
                points: request.precession_points,
                phases: phases.clone(),
            },
        )?;
        let WhirlOutcome::Solved(scan) = outcome else {
            continue;
        };
        for band in &scan.bands {
            let upper = if band.upper.cause == EdgeCause::ScanLimit {
                f64::INFINITY
            } else {
                band.upper.spin
            };
            let (lo, hi) = (band.lower.spin.max(spin_lo), upper.min(spin_hi));
            if lo >= hi {
                continue;
            }
            let spin = 0.5 * (lo + hi);
            let forces = rolling_forces(analytic, spin, phases)?;
            out.push((
                Seed::Whirl {
                    phases: phases.clone(),
                },
                forces,
                spin,
            ));
        }
    }
    let report = whip_solutions(
        analytic,
        &WhipRequest {
            min_backward_precession: request.precession_range.0,
            max_backward_precession: request.precession_range.1,
            precession_points: request.precession_points,
            phase_points: request.phase_points,
            spin: WhipSpin::Onset,
        },
    )?;
    for solution in &report.solutions {
        let spin = (1.05 * solution.minimum_spin).max(spin_lo);
        if spin >= spin_hi {
            continue;
        }
        out.push((
            Seed::Whip {
                backward_precession: solution.forces.backward_precession,
                phases: solution.forces.phases.clone(),
            },
            solution.forces.clone(),
            spin,
        ));
    }
    Ok(out)
}

/// Traces every branch of `system` with the integrator's contact `laws` over the request.
pub fn trace_branches(
    system: &System,
    laws: &[ContactLaw],
    slip: SlipScaling,
    request: &BranchRequest,
) -> Result<BranchReport> {
    let (spin_lo, spin_hi) = request.spin_range;
    if !(spin_lo.is_finite() && spin_hi.is_finite() && spin_lo > 0.0 && spin_hi > spin_lo) {
        return Err(crate::error::SteadyError::OutOfRange {
            name: "spin range".into(),
            value: spin_lo,
            requirement: format!("must satisfy 0 < min < max (max = {spin_hi})"),
        });
    }
    let mut model = SteadyModel::new(system, laws.to_vec(), slip)?;
    let analytic = matched_analytic_model(system, &laws[0], |model| {
        Ok(Some(rolling_forces(
            model,
            0.5 * (spin_lo + spin_hi),
            &vec![0.0; laws.len()],
        )?))
    })?;
    let mut branches: Vec<Branch> = Vec::new();
    let mut failed_seeds = Vec::new();
    for (seed, forces, spin) in seeds(&analytic, request)? {
        let start = orbit_state(&analytic, &model, &forces, spin)?;
        let solution = match solve_steady(&mut model, &start, -forces.backward_precession, spin) {
            Ok(solution) => solution,
            Err(error) => {
                failed_seeds.push((seed, error.to_string()));
                continue;
            }
        };
        if solution.contacts.iter().any(|c| c.normal_force <= 0.0) {
            failed_seeds.push((seed, "the compliant solution lifts off".into()));
            continue;
        }
        if branches.iter().any(|branch| on_branch(branch, &solution)) {
            continue;
        }
        branches.push(trace_branch(
            &mut model,
            seed,
            &solution,
            request.spin_range,
            request.max_points,
        )?);
    }
    let stable_segments = stable_segments(&branches);
    let (jump_up, jump_down) = jumps(&branches, &stable_segments);
    let coexistence = coexistence(&stable_segments);
    Ok(BranchReport {
        branches,
        stable_segments,
        jump_up,
        jump_down,
        coexistence,
        failed_seeds,
    })
}

/// Maximal runs of stable points per branch, with how each end ends.
pub fn stable_segments(branches: &[Branch]) -> Vec<StableSegment> {
    let mut out = Vec::new();
    for (branch_idx, branch) in branches.iter().enumerate() {
        let n = branch.points.len();
        let mut idx = 0;
        while idx < n {
            if !branch.points[idx].stability.is_stable() {
                idx += 1;
                continue;
            }
            let first = idx;
            while idx + 1 < n && branch.points[idx + 1].stability.is_stable() {
                idx += 1;
            }
            let last = idx;
            let end_at = |point: usize, outward: Option<usize>| -> SegmentEnd {
                match outward {
                    None => SegmentEnd::BranchEnd,
                    Some(next) => {
                        let (a, b) = (
                            branch.points[point].solution.spin,
                            branch.points[next].solution.spin,
                        );
                        let (lo, hi) = (a.min(b), a.max(b));
                        if branch.folds.iter().any(|f| f.spin >= lo && f.spin <= hi) {
                            SegmentEnd::Fold
                        } else {
                            SegmentEnd::LossOfStability
                        }
                    }
                }
            };
            let start_end = end_at(first, first.checked_sub(1));
            let finish_end = end_at(last, (last + 1 < n).then_some(last + 1));
            let spins = branch.points[first..=last].iter().map(|p| p.solution.spin);
            let (lo, hi) = spins.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s), hi.max(s))
            });
            // Which end of the segment is the low-spin end.
            let first_is_low =
                branch.points[first].solution.spin <= branch.points[last].solution.spin;
            let ends = if first_is_low {
                (start_end, finish_end)
            } else {
                (finish_end, start_end)
            };
            out.push(StableSegment {
                branch: branch_idx,
                points: (first, last),
                spin_interval: (lo, hi),
                ends,
            });
            idx += 1;
        }
    }
    out
}

fn segment_end_kind(end: SegmentEnd) -> JumpKind {
    match end {
        SegmentEnd::Fold => JumpKind::Fold,
        SegmentEnd::LossOfStability => JumpKind::LossOfStability,
        SegmentEnd::BranchEnd => JumpKind::BranchEnd,
    }
}

/// Jump-up at the highest-spin stable whirl point of each segment that has whirl; jump-down
/// at the lowest-spin stable whip point of each segment that has whip.
fn jumps(
    branches: &[Branch],
    segments: &[StableSegment],
) -> (Vec<PredictedJump>, Vec<PredictedJump>) {
    let mut up = Vec::new();
    let mut down = Vec::new();
    for segment in segments {
        let points = &branches[segment.branch].points[segment.points.0..=segment.points.1];
        let extreme = |regime: SolutionRegime, highest: bool| {
            points
                .iter()
                .filter(|p| p.solution.regime() == regime)
                .map(|p| p.solution.spin)
                .reduce(|a, b| if highest == (b > a) { b } else { a })
        };
        let (lo, hi) = segment.spin_interval;
        if let Some(spin) = extreme(SolutionRegime::Whirl, true) {
            let kind = if spin < hi {
                JumpKind::Continuous
            } else {
                segment_end_kind(segment.ends.1)
            };
            up.push(PredictedJump {
                spin,
                branch: segment.branch,
                kind,
                stable_until: hi,
                segment_end: segment.ends.1,
            });
        }
        if let Some(spin) = extreme(SolutionRegime::Whip, false) {
            let kind = if spin > lo {
                JumpKind::Continuous
            } else {
                segment_end_kind(segment.ends.0)
            };
            down.push(PredictedJump {
                spin,
                branch: segment.branch,
                kind,
                stable_until: lo,
                segment_end: segment.ends.0,
            });
        }
    }
    up.sort_by(|a, b| a.spin.total_cmp(&b.spin));
    down.sort_by(|a, b| a.spin.total_cmp(&b.spin));
    (up, down)
}

/// Spin intervals covered by at least two stable segments.
fn coexistence(segments: &[StableSegment]) -> Vec<(f64, f64)> {
    let mut events: Vec<(f64, i32)> = segments
        .iter()
        .flat_map(|s| [(s.spin_interval.0, 1), (s.spin_interval.1, -1)])
        .collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut depth = 0;
    let mut start = 0.0;
    for (spin, delta) in events {
        let before = depth;
        depth += delta;
        if before < 2 && depth >= 2 {
            start = spin;
        } else if before >= 2 && depth < 2 && spin > start {
            out.push((start, spin));
        }
    }
    out
}

/// The stable steady solutions of `report` at spin `Ω` (rad/s), solved exactly there:
/// for every stable segment whose spin interval holds `Ω`, Newton from the linear
/// interpolation between the two segment points that bracket `Ω`, kept when it converges
/// to a stable solution within 1e-3 (relative) of the interpolated precession (so it is
/// the segment's own solution, not a neighbour's). Ordered by the position of their regime
/// in `preference` (regimes not listed last), then by branch index: `(branch, solution,
/// stability)`. `model` must be the model the report was traced on.
pub fn stable_solutions_at(
    model: &mut SteadyModel,
    report: &BranchReport,
    spin: f64,
    preference: &[SolutionRegime],
) -> Vec<(usize, SteadySolution, Stability)> {
    let mut out = Vec::new();
    for segment in &report.stable_segments {
        let (lo, hi) = segment.spin_interval;
        if !(spin >= lo && spin <= hi) {
            continue;
        }
        let points = &report.branches[segment.branch].points[segment.points.0..=segment.points.1];
        let bracket = points.windows(2).find(|pair| {
            let (a, b) = (pair[0].solution.spin, pair[1].solution.spin);
            spin >= a.min(b) && spin <= a.max(b)
        });
        let (a, b) = match bracket {
            Some(pair) => (&pair[0].solution, &pair[1].solution),
            None => (&points[0].solution, &points[0].solution),
        };
        let t = if b.spin != a.spin {
            (spin - a.spin) / (b.spin - a.spin)
        } else {
            0.0
        };
        let state: Vec<f64> = a
            .state
            .iter()
            .zip(&b.state)
            .map(|(x, y)| x + t * (y - x))
            .collect();
        let precession = a.precession + t * (b.precession - a.precession);
        let Ok(solution) = solve_steady(model, &state, precession, spin) else {
            continue;
        };
        if (solution.precession - precession).abs() > 1e-3 * precession.abs()
            || solution.contacts.iter().any(|c| c.normal_force <= 0.0)
        {
            continue;
        }
        let Ok(stability) = stability(model, &solution.state, solution.precession, spin) else {
            continue;
        };
        if stability.is_stable() {
            out.push((segment.branch, solution, stability));
        }
    }
    let rank = |regime: SolutionRegime| {
        preference
            .iter()
            .position(|r| *r == regime)
            .unwrap_or(preference.len())
    };
    out.sort_by_key(|(branch, solution, _)| (rank(solution.regime()), *branch));
    out
}

/// Every steady solution of `report` at spin `Ω` (rad/s), stable or not: for every pair of
/// consecutive points of every branch that brackets `Ω`, Newton at `Ω` from their linear
/// interpolation; duplicates (same branch, precession within 1e-6 relative) dropped.
/// `(branch, solution)`; `model` must be the model the report was traced on.
pub fn solutions_at(
    model: &mut SteadyModel,
    report: &BranchReport,
    spin: f64,
) -> Vec<(usize, SteadySolution)> {
    let mut out: Vec<(usize, SteadySolution)> = Vec::new();
    for (idx, branch) in report.branches.iter().enumerate() {
        for pair in branch.points.windows(2) {
            let (a, b) = (&pair[0].solution, &pair[1].solution);
            if !(spin >= a.spin.min(b.spin) && spin <= a.spin.max(b.spin)) || a.spin == b.spin {
                continue;
            }
            let t = (spin - a.spin) / (b.spin - a.spin);
            let state: Vec<f64> = a
                .state
                .iter()
                .zip(&b.state)
                .map(|(x, y)| x + t * (y - x))
                .collect();
            let precession = a.precession + t * (b.precession - a.precession);
            let Ok(solution) = solve_steady(model, &state, precession, spin) else {
                continue;
            };
            if solution.contacts.iter().any(|c| c.normal_force <= 0.0)
                || out.iter().any(|(branch, other)| {
                    *branch == idx
                        && (other.precession - solution.precession).abs()
                            <= 1e-6 * solution.precession.abs()
                })
            {
                continue;
            }
            out.push((idx, solution));
        }
    }
    out
}

/// The report of traced `branches`: their stable segments, predicted jumps and
/// coexistence intervals, as [`trace_branches`] assembles them (shared with the
/// exact-friction branches of [`crate::coulomb`]).
pub(crate) fn assemble_report(
    branches: Vec<Branch>,
    failed_seeds: Vec<(Seed, String)>,
) -> BranchReport {
    let stable_segments = stable_segments(&branches);
    let (jump_up, jump_down) = jumps(&branches, &stable_segments);
    let coexistence = coexistence(&stable_segments);
    BranchReport {
        branches,
        stable_segments,
        jump_up,
        jump_down,
        coexistence,
        failed_seeds,
    }
}
