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
    whip_solutions, whirl_scan, ContactForces, EdgeCause, RubModel, WhipRequest, WhipSolution,
    WhipSpin, WhirlBand, WhirlOutcome, WhirlRequest,
};
use rub_dynamics::ContactLaw;
use rub_model::System;

use std::collections::HashMap;

use crate::continuation::{
    continue_from, joined_points, switch_branch, BranchPointLocation, ContinuationSettings,
    ContinuationWork, Jacobians, Problem, Signature, StopReason, SwitchedStart,
};
use crate::criticality::hopf_criticality;
use crate::error::Result;
use crate::model::{SlipScaling, SteadyModel};
use crate::solution::{
    describe, matched_analytic_model, orbit_state, rolling_forces, scaled_settings, slip_margin,
    solve_steady, SolutionRegime, SteadySolution,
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
    /// Switched at a branch point of another branch: the branch with intermediate relative
    /// contact phase that crosses it there.
    BranchPoint {
        /// Index of the branch it was switched from.
        branch: usize,
        /// Spin (rad/s) of the branch point.
        spin: f64,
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

/// A fold (saddle-node) of a branch: `dΩ/ds = 0` along the arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Fold {
    /// Spin (rad/s).
    pub spin: f64,
    /// Precession `ω` (rad/s).
    pub precession: f64,
    /// `|d_1|/C_1`.
    pub displacement_ratio: f64,
    /// Index (along the branch's points) of the point before the fold.
    pub after_point: usize,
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
    /// Index of the point before it.
    pub after_point: usize,
    /// Sub- or supercritical, decided by the relative periodic orbits born there for a
    /// Hopf point that ends a stable segment of a regularised branch
    /// ([`crate::criticality`]); nonsmooth at a stick–slip boundary of the exact limit;
    /// else undecided.
    pub criticality: Criticality,
    /// How the criticality was decided (the bisected `Ω_H`, the orbits' offsets and
    /// stability), or why it is undecided.
    pub criticality_note: String,
}

/// A real eigenvalue crossing zero away from a fold: a branch point (for the symmetric
/// rotors rub-steady traces, a symmetry-breaking pitchfork).
#[derive(Debug, Clone, PartialEq)]
pub struct RealCrossing {
    /// Spin (rad/s): bisected on the oriented bordered determinant when the continuation
    /// located it (`located`), else interpolated on the crossing eigenvalue.
    pub spin: f64,
    /// Precession `ω` (rad/s).
    pub precession: f64,
    /// Index of the point before it.
    pub after_point: usize,
    /// Whether the continuation located it as a branch point (and so could switch).
    pub located: bool,
    /// `[min, max]` spin (rad/s) known to bracket it: the bisection's bracket when
    /// located, else the two points' spins.
    pub spin_bracket: (f64, f64),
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
    /// Indices `k` where a contact's exact-limit label (rolling, slipping) differs between
    /// points `k` and `k + 1`: a stick–slip boundary lies between them (exact-friction
    /// branches; empty for regularised ones, whose equations are smooth).
    pub label_changes: Vec<usize>,
    /// Real crossings away from folds (branch points).
    pub real_crossings: Vec<RealCrossing>,
    /// Branch points located by the continuation (used to switch branches).
    pub branch_points: Vec<BranchPointLocation>,
    /// Why each end stopped: `[start end, finish end]` along `points`.
    pub stops: [StopReason; 2],
    /// At an end where a contact lifted off (`StopReason::Inadmissible` with a contact
    /// force `N ≤ 0`, rather than the precession turning forward).
    pub lift_off: [bool; 2],
    /// The failed evaluation's message at an end that stopped with `StopReason::Failed`.
    pub failures: [Option<String>; 2],
    /// Continuation work (both directions).
    pub work: ContinuationWork,
}

/// Whether a transition is sub- or supercritical.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criticality {
    /// The bifurcating solutions are unstable and lie where the traced one is stable: the
    /// motion must jump.
    Subcritical,
    /// A stable bifurcating solution continues where the traced one loses stability: no
    /// jump (at a Hopf point, the circular orbit turns continuously into a stable
    /// modulated one).
    Supercritical,
    /// Not decided: at a branch point, no branch switched there; at a Hopf point, one
    /// that ends no stable segment, one of the exact friction limit, or one whose
    /// relative periodic orbits did not converge or disagreed ([`Hopf::criticality_note`]
    /// says which).
    Undecided,
    /// Not decidable from the steady analysis: a Hopf point at a stick–slip boundary of
    /// the exact friction limit, where a rolling contact reaches `|F| = μN` and turns
    /// slipping. The linearisation changes there from the rolling (constrained) one to the
    /// slipping one: the eigenvalues jump across the imaginary axis instead of crossing
    /// it, the equations are not differentiable at the orbit, and no first Lyapunov
    /// coefficient exists. Whether the motion jumps is read from simulations.
    Nonsmooth,
}

impl Criticality {
    /// Lower-case name for output.
    pub fn name(&self) -> &'static str {
        match self {
            Criticality::Subcritical => "subcritical",
            Criticality::Supercritical => "supercritical",
            Criticality::Undecided => "undecided",
            Criticality::Nonsmooth => "nonsmooth",
        }
    }
}

/// How a stable segment ends, seen from inside it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentEnd {
    /// The branch folds back in spin (`dΩ/ds` changes sign).
    Fold,
    /// A complex pair crosses into the right half-plane.
    Hopf(Criticality),
    /// A real eigenvalue crosses away from a fold: a branch point; supercritical when a
    /// stable switched branch leaves it.
    BranchPoint(Criticality),
    /// A contact lifts off.
    LossOfContact,
    /// A real Floquet multiplier of a periodic orbit crosses −1: period doubling.
    Flip,
    /// A complex pair of Floquet multipliers of a periodic orbit leaves the unit circle:
    /// a torus (a modulated orbit) or a jump.
    NeimarkSacker,
    /// The branch stops being traced (spin range, point budget, step limit, failed
    /// evaluation, the precession turning forward): not a prediction.
    None(StopReason),
}

impl SegmentEnd {
    /// Lower-case name for output: the jump kind's name for the ends a jump kind shares.
    pub fn name(&self) -> String {
        let kind = match *self {
            SegmentEnd::Fold => JumpKind::Fold,
            SegmentEnd::Hopf(c) => JumpKind::Hopf(c),
            SegmentEnd::BranchPoint(c) => JumpKind::BranchPoint(c),
            SegmentEnd::LossOfContact => JumpKind::LossOfContact,
            SegmentEnd::Flip => JumpKind::Flip,
            SegmentEnd::NeimarkSacker => JumpKind::NeimarkSacker,
            SegmentEnd::None(stop) => return format!("none ({})", stop_name(stop)),
        };
        kind.name()
    }
}

/// Contact phases (rad) as labels give them: whole degrees, comma-separated (`0°, 180°`).
pub fn phase_degrees(phases: &[f64]) -> String {
    phases
        .iter()
        .map(|p| format!("{:.0}°", p.to_degrees()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Lower-case name of a stop reason.
pub fn stop_name(stop: StopReason) -> &'static str {
    match stop {
        StopReason::ParameterRange => "range end",
        StopReason::Failed => "failed evaluation",
        StopReason::RangeEdge => "range edge",
        StopReason::MaxPoints => "point budget",
        StopReason::StepTooSmall => "step limit",
        StopReason::Inadmissible => "branch end",
    }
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

/// The kind of a transition (physics.md §4): what a sweep should see there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JumpKind {
    /// Saddle-node: the stable solution ends at a fold, the motion must jump.
    Fold,
    /// A complex pair crosses: the steady orbit becomes modulated (supercritical, named
    /// `hopf (supercritical, continuous)`: a soft onset, no jump) or the motion jumps
    /// (subcritical).
    Hopf(Criticality),
    /// A real eigenvalue crosses away from a fold (a symmetry-breaking branch point) and
    /// no stable branch leaves it in the direction of travel: the motion must jump.
    BranchPoint(Criticality),
    /// A contact lifts off.
    LossOfContact,
    /// A periodic orbit's real multiplier crosses −1 (period doubling).
    Flip,
    /// A periodic orbit's complex pair of multipliers leaves the unit circle (a torus,
    /// or a jump).
    NeimarkSacker,
    /// The regime label changes on one stable branch with no jump: zero hysteresis, the
    /// jump-up and jump-down at the same spin.
    Continuous,
}

impl JumpKind {
    /// Lower-case name for output.
    pub fn name(&self) -> String {
        match self {
            JumpKind::Fold => "fold".into(),
            JumpKind::Hopf(Criticality::Supercritical) => "hopf (supercritical, continuous)".into(),
            JumpKind::Hopf(c) => format!("hopf ({})", c.name()),
            JumpKind::BranchPoint(c) => format!("branch-point ({})", c.name()),
            JumpKind::LossOfContact => "loss-of-contact".into(),
            JumpKind::Flip => "flip".into(),
            JumpKind::NeimarkSacker => "neimark-sacker".into(),
            JumpKind::Continuous => "continuous".into(),
        }
    }
}

/// A predicted jump. Segment ends that are not predictions (range end, branch end, step
/// limit: [`SegmentEnd::None`]) are not listed as jumps; they stay on the stable segments.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictedJump {
    /// Spin (rad/s) of the transition: for `Continuous` the bisected label change, for a
    /// fold the located fold, else the last stable point of the regime.
    pub spin: f64,
    /// Branch index.
    pub branch: usize,
    /// The transition's kind.
    pub kind: JumpKind,
    /// Spin (rad/s) where the stable segment itself ends on that side (equal to `spin`
    /// unless `kind` is `Continuous`, up to the fold's location between two points).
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
    /// Seeds whose Newton solve or tracing failed, with the message.
    pub failed_seeds: Vec<(Seed, String)>,
    /// Where the seed search stopped short of its backward-precession range, with the
    /// reason: one line per shortened whirl scan (see [`scan_whirl`]).
    pub search_ends: Vec<String>,
}

/// The equations plus a lift-off stop and the stability signature, as the continued
/// problem; every point's stability is kept for the branch.
struct Traced<'a> {
    model: &'a mut SteadyModel,
    stabilities: HashMap<Vec<u64>, Stability>,
    lift_off: bool,
}

fn point_key(u: &[f64], p: f64) -> Vec<u64> {
    u.iter()
        .chain(std::iter::once(&p))
        .map(|v| v.to_bits())
        .collect()
}

/// Whether an eigenvalue is complex (not a real one with rounding in its imaginary part).
fn is_complex(value: Complex64) -> bool {
    value.im.abs() > 1e-6 * value.norm().max(1e-300) && value.im.abs() > 1e-9
}

impl Traced<'_> {
    fn stability_at(&mut self, u: &[f64], p: f64) -> Result<Stability> {
        let key = point_key(u, p);
        if let Some(found) = self.stabilities.get(&key) {
            return Ok(found.clone());
        }
        let dim = self.model.state_dimension();
        let found = stability(self.model, &u[..dim], u[dim], p)?;
        self.stabilities.insert(key, found.clone());
        Ok(found)
    }
}

impl Problem for Traced<'_> {
    type Error = crate::error::SteadyError;
    fn size(&self) -> usize {
        self.model.size()
    }
    fn residual(&mut self, u: &[f64], p: f64, out: &mut [f64]) -> Result<()> {
        self.model.residual(u, p, out)
    }
    fn jacobian(&mut self, u: &[f64], p: f64, out: &mut Jacobians) -> Result<()> {
        self.model.jacobian(u, p, out)
    }
    /// Every contact pressed, and the precession backward.
    fn admissible(&mut self, u: &[f64], p: f64) -> bool {
        let dim = self.model.state_dimension();
        self.lift_off = false;
        if u[dim] >= 0.0 || p <= 0.0 {
            return false;
        }
        match self.model.contact_states(&u[..dim], p) {
            Ok(states) => {
                self.lift_off = states.iter().any(|c| c.normal_force <= 0.0);
                !self.lift_off
            }
            Err(_) => false,
        }
    }
    fn signature(&mut self, u: &[f64], p: f64) -> Option<Signature> {
        let found = self.stability_at(u, p).ok()?;
        Some(Signature {
            unstable: found.unstable_count,
            unstable_real: found
                .eigenvalues
                .iter()
                .filter(|v| v.re > 0.0 && !is_complex(**v))
                .count(),
        })
    }
}

/// The point of `points` whose spin is nearest `spin` (rad/s) (the first of equals), `None`
/// when there is none.
pub fn nearest_in_spin<'a, I>(points: I, spin: f64) -> Option<&'a BranchPoint>
where
    I: IntoIterator<Item = &'a BranchPoint>,
{
    points.into_iter().min_by(|a, b| {
        (a.solution.spin - spin)
            .abs()
            .total_cmp(&(b.solution.spin - spin).abs())
    })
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
    let n = unknowns.len();
    let mut up = vec![0.0; n + 1];
    up[n] = 1.0;
    let down: Vec<f64> = up.iter().map(|v| -v).collect();
    trace_from(
        model,
        seed,
        &unknowns,
        solution.spin,
        [&down, &up],
        &settings,
    )
}

/// Traces from the converged `(unknowns, spin)` along the scaled tangent seeds
/// `[backward, forward]` (the points of the backward run come first, reversed).
fn trace_from(
    model: &mut SteadyModel,
    seed: Seed,
    unknowns: &[f64],
    spin: f64,
    directions: [&[f64]; 2],
    settings: &ContinuationSettings,
) -> Result<Branch> {
    let mut traced = Traced {
        model,
        stabilities: HashMap::new(),
        lift_off: false,
    };
    let down = continue_from(&mut traced, unknowns, spin, directions[0], settings)?;
    let down_lift_off = down.stop == StopReason::Inadmissible && traced.lift_off;
    let up = continue_from(&mut traced, unknowns, spin, directions[1], settings)?;
    let up_lift_off = up.stop == StopReason::Inadmissible && traced.lift_off;
    let n_down = down.points.len();
    let raw = joined_points(&down, &up);
    // Index along the branch of the point before an event found after point `k` of a run.
    let down_index = |k: usize| n_down - 2 - k;
    let up_index = |k: usize| n_down - 1 + k;
    let mut points = Vec::with_capacity(raw.len());
    let dim = traced.model.state_dimension();
    for (u, spin) in &raw {
        let stability = traced.stability_at(u, *spin)?;
        let solution = describe(traced.model, &u[..dim], u[dim], *spin)?;
        points.push(BranchPoint {
            solution,
            stability,
        });
    }
    let model = traced.model;
    let mut folds = Vec::new();
    let located_folds = down
        .folds
        .iter()
        .map(|f| (down_index(f.after_point), f))
        .chain(up.folds.iter().map(|f| (up_index(f.after_point), f)));
    for (after_point, fold) in located_folds {
        let contact = model.contact_displacement(0, &fold.unknowns[..model.n_coordinates()]);
        folds.push(Fold {
            spin: fold.parameter,
            precession: fold.unknowns[dim],
            displacement_ratio: contact[0].hypot(contact[1]) / model.clearances()[0],
            after_point,
        });
    }
    folds.sort_by_key(|f| f.after_point);
    let mut branch_points: Vec<(usize, BranchPointLocation)> = down
        .branch_points
        .iter()
        .map(|b| (down_index(b.after_point), b.clone()))
        .chain(
            up.branch_points
                .iter()
                .map(|b| (up_index(b.after_point), b.clone())),
        )
        .collect();
    branch_points.sort_by_key(|b| b.0);
    let (hopf, real_crossings) = crossings(&points, &folds, &branch_points);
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
        label_changes: Vec::new(),
        real_crossings,
        branch_points: branch_points
            .into_iter()
            .map(|(after_point, mut b)| {
                b.after_point = after_point;
                b
            })
            .collect(),
        stops: [down.stop, up.stop],
        lift_off: [down_lift_off, up_lift_off],
        failures: [down.failure, up.failure],
        work,
    })
}

/// Changes of the unstable count between consecutive points `k, k + 1`: a complex pair is
/// a Hopf point; a real eigenvalue is the fold itself when a fold lies between the two
/// points, else a real crossing (at the located branch point when the continuation found
/// one there).
pub(crate) fn crossings(
    points: &[BranchPoint],
    folds: &[Fold],
    branch_points: &[(usize, BranchPointLocation)],
) -> (Vec<Hopf>, Vec<RealCrossing>) {
    let mut hopf = Vec::new();
    let mut real = Vec::new();
    for (k, pair) in points.windows(2).enumerate() {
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
        if is_complex(crossing) {
            hopf.push(Hopf {
                spin,
                precession,
                frequency: crossing.im.abs(),
                after_point: k,
                criticality: Criticality::Undecided,
                criticality_note: String::new(),
            });
        } else if !folds.iter().any(|fold| fold.after_point == k) {
            match branch_points.iter().find(|(after, _)| *after == k) {
                Some((_, located)) => {
                    let dim = located.unknowns.len() - 1;
                    real.push(RealCrossing {
                        spin: located.parameter,
                        precession: located.unknowns[dim],
                        after_point: k,
                        located: true,
                        spin_bracket: located.parameter_bracket,
                    });
                }
                None => real.push(RealCrossing {
                    spin,
                    precession,
                    after_point: k,
                    located: false,
                    spin_bracket: (
                        a.solution.spin.min(b.solution.spin),
                        a.solution.spin.max(b.solution.spin),
                    ),
                }),
            }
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

/// Attempts of [`scan_whirl`]: each failed scan is repeated once below the failure.
const SCAN_ATTEMPTS: usize = 8;

/// The whirl scan of `request`, shortened where the compliant rolling spin has no
/// converged fixed point: the spin ↔ normal-force iteration `Ω ← W|d(Ω)|/R` of the
/// analytic kernel diverges where `W |∂|d|/∂Ω| / R > 1` (high `W`, a stiff contact whose
/// normal force grows fast with the gyroscopic spin) or crawls where that factor is near 1
/// (next to a fold of the compliant whirl). The scan is then repeated over the grid points
/// below the failing `W` (same spacing), and the shortened range's end is returned with
/// the reason: the search ends there as at a range edge, the rest of the run goes on.
fn scan_whirl(
    analytic: &RubModel,
    request: &WhirlRequest,
) -> Result<(WhirlOutcome, Option<String>)> {
    let spacing = (request.max_backward_precession - request.min_backward_precession)
        / request.points.saturating_sub(1).max(1) as f64;
    let mut attempt = request.clone();
    let mut end = None;
    for _ in 0..SCAN_ATTEMPTS {
        let failure = match whirl_scan(analytic, &attempt) {
            Ok(outcome) => return Ok((outcome, end)),
            Err(error @ rub_analytic::AnalyticError::SpinFixedPoint { .. }) => error,
            Err(error) => return Err(error.into()),
        };
        let rub_analytic::AnalyticError::SpinFixedPoint {
            backward_precession,
            ..
        } = &failure
        else {
            return Err(failure.into());
        };
        // The grid points strictly below the failing `W` (one more step down when the
        // failure is at a grid point itself).
        let below = ((*backward_precession - attempt.min_backward_precession) / spacing).ceil();
        let points = below as usize;
        if !(below.is_finite() && points >= 2 && points < attempt.points) {
            return Err(failure.into());
        }
        attempt.points = points;
        attempt.max_backward_precession =
            attempt.min_backward_precession + spacing * (points - 1) as f64;
        end = Some(format!(
            "whirl search at phases {:?} rad ends at W = {} rad/s (range edge, the scan asked \
             for {} rad/s): {failure}",
            request.phases, attempt.max_backward_precession, request.max_backward_precession
        ));
    }
    Err(crate::error::SteadyError::OutOfRange {
        name: "whirl search range".into(),
        value: attempt.max_backward_precession,
        requirement: format!(
            "the compliant rolling spin fixed point failed {SCAN_ATTEMPTS} times below it"
        ),
    })
}

/// Seeds of branches: `(seed, forces of the analytic start, spin)`.
pub(crate) type Seeds = Vec<(Seed, ContactForces, f64)>;

/// Seeds from the analytic solver, and where the whirl search stopped short of the
/// request's range, with the reason ([`scan_whirl`]).
pub(crate) fn seeds(analytic: &RubModel, request: &BranchRequest) -> Result<(Seeds, Vec<String>)> {
    let mut out = Vec::new();
    let mut ends = Vec::new();
    for phases in &request.whirl_phases {
        let (outcome, end) = scan_whirl(analytic, &whirl_request(request, phases))?;
        ends.extend(end);
        let WhirlOutcome::Solved(scan) = outcome else {
            continue;
        };
        for band in &scan.bands {
            let Some((lo, hi)) = band_in_range(band, request.spin_range) else {
                continue;
            };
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
    let report = whip_solutions(analytic, &whip_request(request, WhipSpin::Onset))?;
    for solution in &report.solutions {
        let Some(spin) = whip_seed_spin(solution, request.spin_range) else {
            continue;
        };
        out.push((
            Seed::Whip {
                backward_precession: solution.forces.backward_precession,
                phases: solution.forces.phases.clone(),
            },
            solution.forces.clone(),
            spin,
        ));
    }
    Ok((out, ends))
}

/// The whirl scan over `request`'s backward-precession grid at the contact `phases`.
pub(crate) fn whirl_request(request: &BranchRequest, phases: &[f64]) -> WhirlRequest {
    WhirlRequest {
        min_backward_precession: request.precession_range.0,
        max_backward_precession: request.precession_range.1,
        points: request.precession_points,
        phases: phases.to_vec(),
    }
}

/// The whip search over `request`'s backward-precession and phase grids at `spin`.
pub(crate) fn whip_request(request: &BranchRequest, spin: WhipSpin) -> WhipRequest {
    WhipRequest {
        min_backward_precession: request.precession_range.0,
        max_backward_precession: request.precession_range.1,
        precession_points: request.precession_points,
        phase_points: request.phase_points,
        spin,
    }
}

/// The spin interval `(lo, hi)` of a whirl band inside `(spin_lo, spin_hi)` (a band cut
/// by the scan's limit runs on upwards), or `None` where they do not overlap.
pub(crate) fn band_in_range(
    band: &WhirlBand,
    (spin_lo, spin_hi): (f64, f64),
) -> Option<(f64, f64)> {
    let upper = if band.upper.cause == EdgeCause::ScanLimit {
        f64::INFINITY
    } else {
        band.upper.spin
    };
    let (lo, hi) = (band.lower.spin.max(spin_lo), upper.min(spin_hi));
    if lo >= hi {
        None
    } else {
        Some((lo, hi))
    }
}

/// The spin a whip root is seeded at: 5 % above its onset spin, at least `spin_lo`; `None`
/// when that is not below `spin_hi`.
pub(crate) fn whip_seed_spin(root: &WhipSolution, (spin_lo, spin_hi): (f64, f64)) -> Option<f64> {
    let spin = (1.05 * root.minimum_spin).max(spin_lo);
    if spin >= spin_hi {
        None
    } else {
        Some(spin)
    }
}

/// Offset (scaled arclength) of the first point of a switched branch from its branch
/// point: far enough that the corrector does not fall back onto the traced branch, near
/// enough to stay in the branch point's neighbourhood (the scaled unknowns are O(1)).
const SWITCH_OFFSET: f64 = 2e-2;

/// Point budget per direction of a switched branch. Next to a branch point its critical
/// eigenvalue is at rounding level and its sign flickers, which the event refinement
/// answers with steps down to [`crate::continuation::EVENT_STEP_FLOOR`]; the budget keeps
/// that cost bounded (the stop is reported as the point budget).
const SWITCHED_MAX_POINTS: usize = 1500;

/// The request's spin range `(min, max)` (rad/s), refused unless `0 < min < max`.
pub(crate) fn checked_spin_range(request: &BranchRequest) -> Result<(f64, f64)> {
    let (spin_lo, spin_hi) = request.spin_range;
    if !(spin_lo.is_finite() && spin_hi.is_finite() && spin_lo > 0.0 && spin_hi > spin_lo) {
        return Err(crate::error::SteadyError::OutOfRange {
            name: "spin range".into(),
            value: spin_lo,
            requirement: format!("must satisfy 0 < min < max (max = {spin_hi})"),
        });
    }
    Ok((spin_lo, spin_hi))
}

/// The analytic model the seeds of a branch trace start from: the law of contact 1 matched
/// at the all-rolling forces at the middle of `spin_range` ([`matched_analytic_model`]).
pub(crate) fn seed_analytic_model(
    system: &System,
    laws: &[ContactLaw],
    (spin_lo, spin_hi): (f64, f64),
) -> Result<RubModel> {
    matched_analytic_model(system, &laws[0], |model| {
        Ok(Some(rolling_forces(
            model,
            0.5 * (spin_lo + spin_hi),
            &vec![0.0; laws.len()],
        )?))
    })
}

/// Traces every branch of `system` with the integrator's contact `laws` over the request,
/// and from every branch point located on them the branch that crosses there (one level:
/// branch points of switched branches are reported, not followed).
///
/// Every Hopf point that ends a stable segment gets its criticality from the relative
/// periodic orbits born there ([`hopf_criticality`]).
pub fn trace_branches(
    system: &System,
    laws: &[ContactLaw],
    slip: SlipScaling,
    request: &BranchRequest,
) -> Result<BranchReport> {
    trace_branches_deciding(system, laws, slip, request, true)
}

/// [`trace_branches`], deciding the criticality of Hopf points only when `decide_hopf`
/// (else they stay undecided, saying so).
pub(crate) fn trace_branches_deciding(
    system: &System,
    laws: &[ContactLaw],
    slip: SlipScaling,
    request: &BranchRequest,
    decide_hopf: bool,
) -> Result<BranchReport> {
    let (spin_lo, spin_hi) = checked_spin_range(request)?;
    let mut model = SteadyModel::new(system, laws.to_vec(), slip)?;
    let analytic = seed_analytic_model(system, laws, (spin_lo, spin_hi))?;
    let mut branches: Vec<Branch> = Vec::new();
    let mut failed_seeds = Vec::new();
    let (seeds, search_ends) = seeds(&analytic, request)?;
    for (seed, forces, spin) in seeds {
        let solve = |model: &mut SteadyModel,
                     forces: &ContactForces,
                     spin: f64|
         -> std::result::Result<SteadySolution, String> {
            let start = orbit_state(&analytic, model, forces, spin).map_err(|e| e.to_string())?;
            let solution = solve_steady(model, &start, -forces.backward_precession, spin)
                .map_err(|e| e.to_string())?;
            if solution.contacts.iter().any(|c| c.normal_force <= 0.0) {
                return Err("the compliant solution lifts off".into());
            }
            Ok(solution)
        };
        let solution = match solve(&mut model, &forces, spin) {
            Ok(solution) => solution,
            // Contacts pressed unequally at the phase case (an off-centre rotor): the
            // regularised whirl lies near the exact limit's relative phase, not at 0 or π
            // (docs/analytic.md, "Unequally pressed contacts"); start again from there.
            Err(error) => {
                // The regularised phase lies between the exact limit's and the phase
                // case's (creep carries part of the unequal loading): starts at quarters
                // of the way from the first to the second, at the seed spin and at 0.9
                // and 0.8 of it (lower in the band, where the creep is smaller).
                let mut retry = None;
                for spin in [spin, 0.9 * spin, 0.8 * spin] {
                    if !matches!(seed, Seed::Whirl { .. }) || retry.is_some() {
                        break;
                    }
                    let Ok(forces) = rolling_forces(&analytic, spin, &forces.phases) else {
                        continue;
                    };
                    let Some((state, precession, exact)) =
                        crate::coulomb::exact_whirl(system, laws, &analytic, &model, &forces, spin)
                    else {
                        continue;
                    };
                    // First from the exact-limit orbit itself (its state, precession and
                    // phases: the regularised whirl is a creep correction of it), then
                    // from analytic starts at phases between it and the phase case.
                    retry = solve_steady(&mut model, &state, precession, spin)
                        .ok()
                        .filter(|s| s.contacts.iter().all(|c| c.normal_force > 0.0));
                    if retry.is_some() {
                        break;
                    }
                    retry = Some(exact).and_then(|exact| {
                        [0.0, 0.25, 0.5, 0.75].iter().find_map(|&fraction| {
                            let phases: Vec<f64> = exact
                                .iter()
                                .zip(&forces.phases)
                                .map(|(&e, &case)| {
                                    let turn = (case - e + std::f64::consts::PI)
                                        .rem_euclid(2.0 * std::f64::consts::PI)
                                        - std::f64::consts::PI;
                                    e + fraction * turn
                                })
                                .collect();
                            let moved = rolling_forces(&analytic, spin, &phases).ok()?;
                            solve(&mut model, &moved, spin).ok()
                        })
                    });
                }
                match retry {
                    Some(solution) => solution,
                    None => {
                        failed_seeds.push((seed, error));
                        continue;
                    }
                }
            }
        };
        if branches.iter().any(|branch| on_branch(branch, &solution)) {
            continue;
        }
        match trace_branch(
            &mut model,
            seed.clone(),
            &solution,
            request.spin_range,
            request.max_points,
        ) {
            Ok(branch) => branches.push(branch),
            Err(error) => failed_seeds.push((seed, error.to_string())),
        }
    }
    let primary = branches.len();
    for parent in 0..primary {
        for location in branches[parent].branch_points.clone() {
            if !(location.parameter > spin_lo && location.parameter < spin_hi) {
                continue;
            }
            let seed = Seed::BranchPoint {
                branch: parent,
                spin: location.parameter,
            };
            match switched_branch(&mut model, &branches, parent, &location, request) {
                Ok(Some(branch)) => branches.push(branch),
                Ok(None) => {}
                Err(error) => failed_seeds.push((seed, error.to_string())),
            }
        }
    }
    Ok(assemble_report(
        Some(&mut model),
        branches,
        failed_seeds,
        search_ends,
        decide_hopf,
    ))
}

/// The branch crossing `branches[parent]` at `location`, traced both ways from an offset
/// start ([`switch_branch`]); `None` when the switch does not converge, the start lifts
/// off, or a branch switched earlier already passes through this branch point (it located
/// a branch point at the same spin, to 1e-6 relative). The start lies within the offset of
/// the parent, closer than [`on_branch`]'s tolerance can tell apart (the symmetry-breaking
/// coordinates are small there), so that test is not used here.
fn switched_branch(
    model: &mut SteadyModel,
    branches: &[Branch],
    parent: usize,
    location: &BranchPointLocation,
    request: &BranchRequest,
) -> Result<Option<Branch>> {
    let nearest =
        nearest_in_spin(&branches[parent].points, location.parameter).map(|p| p.solution.clone());
    let Some(reference) = nearest else {
        return Ok(None);
    };
    let already = branches.iter().any(|b| {
        matches!(b.seed, Seed::BranchPoint { .. })
            && b.branch_points
                .iter()
                .any(|p| (p.parameter - location.parameter).abs() <= 1e-6 * location.parameter)
    });
    if already {
        return Ok(None);
    }
    let dim = model.state_dimension();
    let mut settings = scaled_settings(
        model,
        &location.unknowns[..dim],
        location.unknowns[dim],
        reference.spin,
    );
    settings.parameter_range = request.spin_range;
    settings.max_points = request.max_points.min(SWITCHED_MAX_POINTS);
    // Every coordinate pair scaled by the largest: the symmetry-breaking coordinates
    // (e.g. the tilt of a cylindrical whirl) vanish at the branch point, and the 1e-2
    // floor of `scaled_settings` would make the switched branch long in scaled arclength.
    let n_q = model.n_coordinates();
    let widest = model
        .pairs()
        .iter()
        .map(|pair| settings.unknown_scales[pair.x_plane])
        .fold(0.0_f64, f64::max);
    let rate = settings.unknown_scales[dim];
    for pair in model.pairs() {
        for idx in [pair.x_plane, pair.y_plane] {
            settings.unknown_scales[idx] = widest;
            settings.unknown_scales[n_q + idx] = widest * rate;
        }
    }
    let mut traced = Traced {
        model,
        stabilities: HashMap::new(),
        lift_off: false,
    };
    // The location's tangent is in the parent's scaling; rescale it into these settings.
    let parent_settings = {
        let first = &branches[parent].points[0].solution;
        scaled_settings(traced.model, &first.state, first.precession, first.spin)
    };
    let n = dim + 1;
    let mut tangent: Vec<f64> = (0..=n)
        .map(|idx| {
            let (from, to) = if idx < n {
                (
                    parent_settings.unknown_scales[idx],
                    settings.unknown_scales[idx],
                )
            } else {
                (parent_settings.parameter_scale, settings.parameter_scale)
            };
            location.tangent[idx] * from / to
        })
        .collect();
    let norm = tangent.iter().map(|v| v * v).sum::<f64>().sqrt();
    tangent.iter_mut().for_each(|v| *v /= norm);
    let rescaled = BranchPointLocation {
        tangent,
        ..location.clone()
    };
    let Some(SwitchedStart {
        unknowns,
        parameter: spin,
        direction,
    }) = switch_branch(&mut traced, &rescaled, SWITCH_OFFSET, &settings)?
    else {
        return Ok(None);
    };
    let model = traced.model;
    if traced.lift_off {
        return Ok(None);
    }
    let start = describe(model, &unknowns[..dim], unknowns[dim], spin)?;
    if start.contacts.iter().any(|c| c.normal_force <= 0.0) {
        return Ok(None);
    }
    let backward: Vec<f64> = direction.iter().map(|v| -v).collect();
    let seed = Seed::BranchPoint {
        branch: parent,
        spin: location.parameter,
    };
    Ok(Some(trace_from(
        model,
        seed,
        &unknowns,
        spin,
        [&backward, &direction],
        &settings,
    )?))
}

/// How the stable run ending at point `last` (with `next` the first point outside, if
/// any) ends; `end` is the branch end (0 start, 1 finish) reached when there is no `next`.
fn segment_end(
    branches: &[Branch],
    branch_idx: usize,
    last: usize,
    next: Option<usize>,
    end: usize,
) -> SegmentEnd {
    let branch = &branches[branch_idx];
    let Some(next) = next else {
        if branch.lift_off[end] {
            return SegmentEnd::LossOfContact;
        }
        return SegmentEnd::None(branch.stops[end]);
    };
    let pair = last.min(next);
    if branch.folds.iter().any(|f| f.after_point == pair) {
        return SegmentEnd::Fold;
    }
    if let Some(hopf) = branch.hopf.iter().find(|h| h.after_point == pair) {
        return SegmentEnd::Hopf(hopf.criticality);
    }
    if let Some(crossing) = branch.real_crossings.iter().find(|r| r.after_point == pair) {
        return SegmentEnd::BranchPoint(branch_point_criticality(
            branches,
            branch_idx,
            crossing,
            branch.points[last].solution.spin,
        ));
    }
    // The count changed without a crossing this pair could attribute (two events within
    // the refinement floor): the first eigenvalue to cross decides, unknown here.
    SegmentEnd::BranchPoint(Criticality::Undecided)
}

/// Supercritical when a branch switched at this crossing is stable next to it on the side
/// away from the stable run (whose last point is at `inside_spin`), subcritical when the
/// switched branch is unstable there, undecided when none was switched.
fn branch_point_criticality(
    branches: &[Branch],
    parent: usize,
    crossing: &RealCrossing,
    inside_spin: f64,
) -> Criticality {
    let outward = (crossing.spin - inside_spin).signum();
    let mut decided = Criticality::Undecided;
    let close = |spin: f64| (spin - crossing.spin).abs() <= 1e-6 * crossing.spin.abs();
    for branch in branches {
        // Switched here, or switched elsewhere and passing through this branch point.
        let through = match branch.seed {
            Seed::BranchPoint { branch: from, spin } => {
                (from == parent && close(spin))
                    || branch.branch_points.iter().any(|b| close(b.parameter))
            }
            _ => false,
        };
        if !through {
            continue;
        }
        // Points of the switched branch on the outward side, nearest the branch point.
        let beside = nearest_in_spin(
            branch
                .points
                .iter()
                .filter(|p| (p.solution.spin - crossing.spin) * outward > 0.0),
            crossing.spin,
        );
        match beside {
            Some(point) if point.stability.is_stable() => return Criticality::Supercritical,
            Some(_) => decided = Criticality::Subcritical,
            // The switched branch lies wholly on the stable run's side: subcritical.
            None if !branch.points.is_empty() => decided = Criticality::Subcritical,
            None => {}
        }
    }
    decided
}

/// Relative spin width at or below which a run of stable points is not a stable segment.
pub const NARROWEST_SEGMENT: f64 = 1e-6;

/// Maximal runs of stable points per branch, with how each end ends; runs no wider than
/// [`NARROWEST_SEGMENT`] of their spin are dropped.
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
            let start_end = segment_end(branches, branch_idx, first, first.checked_sub(1), 0);
            let finish_end = segment_end(
                branches,
                branch_idx,
                last,
                (last + 1 < n).then_some(last + 1),
                1,
            );
            let spins = branch.points[first..=last].iter().map(|p| p.solution.spin);
            let (lo, hi) = spins.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s), hi.max(s))
            });
            // Which end of the segment is the low-spin end.
            // A run narrower than this in spin is the sign noise of an eigenvalue at rounding
            // level (next to a branch point, where the critical eigenvalue vanishes), not
            // a stable interval any sweep could hold: dropped.
            if hi - lo <= NARROWEST_SEGMENT * hi {
                idx += 1;
                continue;
            }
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

/// The jump kind of a segment end, `None` when the end is no prediction (a branch or
/// range end) or no jump (a supercritical branch point: the motion follows the stable
/// switched branch).
fn end_kind(end: SegmentEnd) -> Option<JumpKind> {
    match end {
        SegmentEnd::Fold => Some(JumpKind::Fold),
        SegmentEnd::Hopf(c) => Some(JumpKind::Hopf(c)),
        SegmentEnd::BranchPoint(Criticality::Supercritical) => None,
        SegmentEnd::BranchPoint(c) => Some(JumpKind::BranchPoint(c)),
        SegmentEnd::LossOfContact => Some(JumpKind::LossOfContact),
        SegmentEnd::Flip => Some(JumpKind::Flip),
        SegmentEnd::NeimarkSacker => Some(JumpKind::NeimarkSacker),
        SegmentEnd::None(_) => None,
    }
}

/// The largest [`slip_margin`] over the contacts of `solution`: `≤ 0` iff it is whirl.
fn whirl_margin(model: &SteadyModel, solution: &SteadySolution) -> Result<f64> {
    let scales = model.slip_scales(solution.spin)?;
    Ok(solution
        .contacts
        .iter()
        .zip(&scales)
        .map(|(c, scale)| slip_margin(c.utilisation, c.slip_velocity, *scale))
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Spin (rad/s) of the label change whirl ↔ not whirl between the consecutive branch
/// points `a` and `b` (one whirl, one not): regula falsi on the whirl margin of solutions
/// solved at spins between them (from the linear interpolation of the two points), until
/// the bracket is `1e-12` of the spin wide or after 100 iterations; the last solved spin
/// when a solve fails.
/// The spin of a label change between consecutive points `a`, `b`: bisected on the
/// regularised model when there is one; for the exact-friction branches, whose
/// continuation locates every label change and puts the boundary solution on both sides
/// of it, the midpoint of the two points.
fn change_spin(
    model: &mut Option<&mut SteadyModel>,
    a: &SteadySolution,
    b: &SteadySolution,
) -> f64 {
    match model {
        Some(model) => label_change(model, a, b),
        None => 0.5 * (a.spin + b.spin),
    }
}

/// The state and precession a fraction `t` of the way from `a` to `b` (linear in each): the
/// start of a Newton solve between two branch points.
fn interpolate(a: &SteadySolution, b: &SteadySolution, t: f64) -> (Vec<f64>, f64) {
    let state: Vec<f64> = a
        .state
        .iter()
        .zip(&b.state)
        .map(|(x, y)| x + t * (y - x))
        .collect();
    let precession = a.precession + t * (b.precession - a.precession);
    (state, precession)
}

fn label_change(model: &mut SteadyModel, a: &SteadySolution, b: &SteadySolution) -> f64 {
    let margin = |model: &mut SteadyModel, t: f64| -> Option<(f64, f64)> {
        let spin = a.spin + t * (b.spin - a.spin);
        let (state, precession) = interpolate(a, b, t);
        let solution = solve_steady(model, &state, precession, spin).ok()?;
        Some((spin, whirl_margin(model, &solution).ok()?))
    };
    let (Ok(mut f_lo), Ok(mut f_hi)) = (whirl_margin(model, a), whirl_margin(model, b)) else {
        return 0.5 * (a.spin + b.spin);
    };
    let (mut t_lo, mut t_hi) = (0.0, 1.0);
    let mut spin = a.spin + f_lo / (f_lo - f_hi) * (b.spin - a.spin);
    let mut side = 0;
    for _ in 0..100 {
        // Illinois regula falsi: halve the retained end's value after two same-side steps.
        let t = (t_lo * f_hi - t_hi * f_lo) / (f_hi - f_lo);
        let Some((at, f)) = margin(model, t) else {
            break;
        };
        spin = at;
        if f == 0.0 {
            break;
        }
        if (f > 0.0) == (f_hi > 0.0) {
            t_hi = t;
            f_hi = f;
            if side == -1 {
                f_lo *= 0.5;
            }
            side = -1;
        } else {
            t_lo = t;
            f_lo = f;
            if side == 1 {
                f_hi *= 0.5;
            }
            side = 1;
        }
        if (t_hi - t_lo) * (b.spin - a.spin).abs() <= 1e-12 * spin.abs() {
            break;
        }
    }
    spin
}

/// Jump-up where rising on a stable segment the whirl ends; jump-down where falling on a
/// stable segment the whip ends. Continuous when the label changes inside the segment
/// (bisected: one spin for both directions, zero hysteresis), else the segment end's kind;
/// ends that are no prediction give no jump.
fn jumps(
    mut model: Option<&mut SteadyModel>,
    branches: &[Branch],
    segments: &[StableSegment],
) -> (Vec<PredictedJump>, Vec<PredictedJump>) {
    let mut up = Vec::new();
    let mut down = Vec::new();
    for segment in segments {
        let (first, last) = segment.points;
        let branch = &branches[segment.branch];
        let points = &branch.points[first..=last];
        let (lo, hi) = segment.spin_interval;
        // Along the segment by increasing spin (a stable segment has no fold inside).
        let ascending = points[0].solution.spin <= points[points.len() - 1].solution.spin;
        let rising: Vec<&BranchPoint> = if ascending {
            points.iter().collect()
        } else {
            points.iter().rev().collect()
        };
        let (low_idx, high_idx) = if ascending {
            (first, last)
        } else {
            (last, first)
        };
        let fold_spin = |end_point: usize| {
            branch
                .folds
                .iter()
                .find(|f| f.after_point == end_point || f.after_point + 1 == end_point)
                .map(|f| f.spin)
        };
        let whirl = |p: &BranchPoint| p.solution.regime() == SolutionRegime::Whirl;
        let whip = |p: &BranchPoint| p.solution.regime() == SolutionRegime::Whip;
        // A jump at a label change inside the segment is continuous; else the segment end
        // at `end` (point `idx`, spin `bound`) gives its kind, and the solution is stable
        // until the fold past it when that is where the segment turns.
        let mut jump = |change: Option<usize>,
                        end: SegmentEnd,
                        idx: usize,
                        bound: f64,
                        beyond: fn(f64, f64) -> f64| {
            match change {
                Some(k) => Some(PredictedJump {
                    spin: change_spin(&mut model, &rising[k].solution, &rising[k + 1].solution),
                    branch: segment.branch,
                    kind: JumpKind::Continuous,
                    stable_until: bound,
                    segment_end: end,
                }),
                None => end_kind(end).map(|kind| {
                    let spin = match kind {
                        JumpKind::Fold => fold_spin(idx).unwrap_or(bound),
                        _ => bound,
                    };
                    PredictedJump {
                        spin,
                        branch: segment.branch,
                        kind,
                        stable_until: beyond(spin, bound),
                        segment_end: end,
                    }
                }),
            }
        };
        // Jump-up: the first whirl → non-whirl change rising, or the upper end.
        if rising.iter().any(|p| whirl(p)) {
            let change = rising
                .windows(2)
                .position(|pair| whirl(pair[0]) && !whirl(pair[1]));
            up.extend(jump(change, segment.ends.1, high_idx, hi, f64::max));
        }
        // Jump-down: the first whip → non-whip change falling, or the lower end.
        if rising.iter().any(|p| whip(p)) {
            let change = rising
                .windows(2)
                .rposition(|pair| whip(pair[1]) && !whip(pair[0]));
            down.extend(jump(change, segment.ends.0, low_idx, lo, f64::min));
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
        let (state, precession) = interpolate(a, b, t);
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
            let (state, precession) = interpolate(a, b, t);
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

/// The criticality of every Hopf point of `branch`: nonsmooth at a stick–slip boundary
/// (a label change of the exact limit between its two points); decided by
/// [`hopf_criticality`] on the regularised `model` when one of its two points is stable
/// (the Hopf point ends a stable segment, where the prediction rests on it) and
/// `decide`; else undecided, with the reason.
fn hopf_criticalities(model: Option<&SteadyModel>, decide: bool, branch: &mut Branch) {
    for hopf in &mut branch.hopf {
        let pair = hopf.after_point;
        let (a, b) = (&branch.points[pair], &branch.points[pair + 1]);
        let (criticality, note) = if branch.label_changes.contains(&pair) {
            (
                Criticality::Nonsmooth,
                "at a stick–slip boundary of the exact friction limit: the linearisation \
                 jumps, no first Lyapunov coefficient"
                    .to_string(),
            )
        } else if !(a.stability.is_stable() || b.stability.is_stable()) {
            (
                Criticality::Undecided,
                "not decided: the circular orbit is unstable on both sides (no stable segment \
                 ends here)"
                    .to_string(),
            )
        } else if model.is_some() && !decide {
            (
                Criticality::Undecided,
                "not decided at this friction level (decided at the configured v_eps)".to_string(),
            )
        } else if let Some(model) = model {
            let (stable, beyond) = if a.stability.is_stable() {
                (a, b)
            } else {
                (b, a)
            };
            let verdict = hopf_criticality(model, &stable.solution, &beyond.solution);
            (verdict.criticality, verdict.note)
        } else {
            (
                Criticality::Undecided,
                "not decided: the exact friction limit's flow is set-valued; the relative \
                 periodic orbits are shot on the regularised flow only"
                    .to_string(),
            )
        };
        hopf.criticality = criticality;
        hopf.criticality_note = note;
    }
}

/// The report of traced `branches`: their stable segments, predicted jumps and
/// coexistence intervals, as [`trace_branches`] assembles them (shared with the
/// exact-friction branches of [`crate::coulomb`]). `model`, where given, locates the label
/// changes of continuous jumps (else the midpoint of the two points) and, with
/// `decide_hopf`, decides the Hopf points' criticality.
pub(crate) fn assemble_report(
    model: Option<&mut SteadyModel>,
    mut branches: Vec<Branch>,
    failed_seeds: Vec<(Seed, String)>,
    search_ends: Vec<String>,
    decide_hopf: bool,
) -> BranchReport {
    for branch in &mut branches {
        hopf_criticalities(model.as_deref(), decide_hopf, branch);
    }
    let stable_segments = stable_segments(&branches);
    let (jump_up, jump_down) = jumps(model, &branches, &stable_segments);
    let coexistence = coexistence(&stable_segments);
    BranchReport {
        branches,
        stable_segments,
        jump_up,
        jump_down,
        coexistence,
        failed_seeds,
        search_ends,
    }
}
