//! Continuation in spin of periodic orbits ([`crate::periodic`]) with the shared
//! pseudo-arclength code ([`crate::continuation`]), their Floquet stability at every
//! point, the bifurcations where a multiplier leaves the unit circle, and the stable
//! segments with what ends them, in the jump language of the circular branches.
//!
//! A bifurcation is a change, between two consecutive points, of the number of
//! multipliers outside the unit circle of one kind ([`MultiplierKind`]): real positive
//! (fold), real negative (flip), complex pairs counted once (Neimark–Sacker). A fold in
//! spin is the continuation's own located fold (`dΩ/ds = 0`, bisected to 1e-10 of a
//! step). Any other crossing is refined by regula falsi (Illinois) in spin on
//! `ln|μ|` of the crossing multiplier, each trial a Newton solve at fixed spin from the
//! interpolated orbit, to `1e-10` relative in spin; an unrefined crossing (a failed
//! solve) keeps the linear interpolation of `ln|μ|` between the two points.
//!
//! Two real multipliers outside the circle that merge into a complex pair change the
//! counts without crossing; that is read as a crossing too (a rare case, not separated).

use crate::continuation::{
    continue_branch, newton, ContinuationRun, ContinuationSettings, Problem, StopReason,
};
use crate::error::{Result, SteadyError};
use crate::floquet::{FloquetStability, MultiplierKind};
use crate::periodic::{Forcing, PeriodicModel, PeriodicOrbit};

/// Relative spin tolerance of the regula falsi on a crossing.
const CROSSING_TOLERANCE: f64 = 1e-10;

/// Regula falsi iterations on one crossing.
const CROSSING_ITERATIONS: usize = 30;

/// A one-parameter family of periodic orbits that [`trace_periodic_in`] continues: the
/// shooting model in spin ([`PeriodicModel`]) or at a fixed spin in a model parameter
/// ([`crate::periodic_family::PeriodicFamily`]).
pub trait OrbitFamily: Problem<Error = SteadyError> {
    /// Forced or autonomous.
    fn forcing(&self) -> Forcing;
    /// Length of the state `[q, q̇, z]`.
    fn state_dimension(&self) -> usize;
    /// The period (s) of the unknowns at parameter `p`.
    fn period_of(&self, unknowns: &[f64], parameter: f64) -> f64;
    /// Puts the phase condition's section through `state` at `p` (autonomous orbits).
    fn set_reference(&mut self, state: &[f64], parameter: f64) -> Result<()>;
    /// The converged orbit through `unknowns` at `p`, its closure and stability.
    fn orbit(&mut self, unknowns: &[f64], parameter: f64) -> Result<PeriodicOrbit>;
    /// Continuation settings around `unknowns` at `p`.
    fn settings(&mut self, unknowns: &[f64], parameter: f64) -> Result<ContinuationSettings>;
}

impl OrbitFamily for PeriodicModel {
    fn forcing(&self) -> Forcing {
        PeriodicModel::forcing(self)
    }
    fn state_dimension(&self) -> usize {
        PeriodicModel::state_dimension(self)
    }
    fn period_of(&self, unknowns: &[f64], parameter: f64) -> f64 {
        PeriodicModel::period_of(self, unknowns, parameter)
    }
    fn set_reference(&mut self, state: &[f64], parameter: f64) -> Result<()> {
        PeriodicModel::set_reference(self, state, parameter)
    }
    fn orbit(&mut self, unknowns: &[f64], parameter: f64) -> Result<PeriodicOrbit> {
        PeriodicModel::orbit(self, unknowns, parameter)
    }
    fn settings(&mut self, unknowns: &[f64], parameter: f64) -> Result<ContinuationSettings> {
        Ok(PeriodicModel::settings(self, unknowns, parameter))
    }
}

/// Where a multiplier crosses the unit circle between two points of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicBifurcation {
    /// Fold, flip or Neimark–Sacker.
    pub kind: MultiplierKind,
    /// Spin (rad/s); on a branch in a model parameter ([`trace_periodic_in`]), the
    /// parameter's value.
    pub spin: f64,
    /// Period (s) of the orbit there.
    pub period: f64,
    /// `arg μ` (rad) of the crossing multiplier (0 for a fold, π for a flip, the torus's
    /// rotation number times 2π for Neimark–Sacker).
    pub angle: f64,
    /// Index of the point before it.
    pub after_point: usize,
    /// Whether the spin was refined (regula falsi or the continuation's fold bisection)
    /// rather than interpolated.
    pub located: bool,
}

/// What ends a stable segment of periodic orbits: what a sweep should see there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeriodicJump {
    /// A fold of periodic orbits: the motion jumps.
    Fold,
    /// Period doubling.
    Flip,
    /// A torus is born (a modulated orbit) or the motion jumps.
    NeimarkSacker,
    /// Not a prediction: the range or the branch ends.
    None,
}

impl PeriodicJump {
    /// Lower-case name for output.
    pub fn name(&self) -> &'static str {
        match self {
            PeriodicJump::Fold => "fold",
            PeriodicJump::Flip => "flip",
            PeriodicJump::NeimarkSacker => "neimark-sacker",
            PeriodicJump::None => "none",
        }
    }

    fn of(kind: MultiplierKind) -> Self {
        match kind {
            MultiplierKind::Fold => PeriodicJump::Fold,
            MultiplierKind::Flip => PeriodicJump::Flip,
            MultiplierKind::NeimarkSacker => PeriodicJump::NeimarkSacker,
        }
    }
}

/// A run of stable orbits along a branch and what ends it at each side.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicSegment {
    /// Indices of its first and last point.
    pub points: (usize, usize),
    /// Spins (rad/s) of its first and last point; on a branch in a model parameter
    /// ([`trace_periodic_in`]), the parameter's values.
    pub spins: (f64, f64),
    /// What ends it before its first point and after its last.
    pub ends: (PeriodicJump, PeriodicJump),
}

/// One traced branch of periodic orbits, in the order of the continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicBranch {
    /// The orbits and their stability.
    pub points: Vec<PeriodicOrbit>,
    /// Multiplier crossings, in order along the branch.
    pub bifurcations: Vec<PeriodicBifurcation>,
    /// Stable segments.
    pub segments: Vec<PeriodicSegment>,
    /// Why the continuation ended.
    pub stop: StopReason,
    /// The failed evaluation's message when it ended on a failure.
    pub failure: Option<String>,
}

/// Continues the orbit `start` in spin towards `direction` (sign) within `spin_range`,
/// at most `max_points` points.
pub fn trace_periodic(
    model: &mut PeriodicModel,
    start: &PeriodicOrbit,
    spin_range: (f64, f64),
    direction: f64,
    max_points: usize,
) -> Result<PeriodicBranch> {
    trace_periodic_in(model, start, start.spin, spin_range, direction, max_points)
        .map(|(branch, _)| branch)
}

/// Continues the orbit `start` of `family` at parameter `from` towards `direction`
/// (sign) within `range`, at most `max_points` points: the branch (its bifurcations and
/// segments located in the parameter) and the parameter of every point.
pub fn trace_periodic_in<M: OrbitFamily>(
    family: &mut M,
    start: &PeriodicOrbit,
    from: f64,
    range: (f64, f64),
    direction: f64,
    max_points: usize,
) -> Result<(PeriodicBranch, Vec<f64>)> {
    let mut unknowns = start.state.clone();
    if family.forcing() == Forcing::Autonomous {
        unknowns.push(start.period);
        family.set_reference(&start.state, from)?;
    }
    let mut settings = family.settings(&unknowns, from)?;
    settings.parameter_range = range;
    settings.max_points = max_points;
    let run = continue_branch(family, &unknowns, from, direction, &settings)?;
    let mut points = Vec::with_capacity(run.points.len());
    for point in &run.points {
        points.push(family.orbit(&point.unknowns, point.parameter)?);
    }
    let parameters: Vec<f64> = run.points.iter().map(|p| p.parameter).collect();
    let bifurcations = bifurcations(family, &run, &points);
    let segments = segments(&points, &parameters, &bifurcations);
    Ok((
        PeriodicBranch {
            points,
            bifurcations,
            segments,
            stop: run.stop,
            failure: run.failure,
        },
        parameters,
    ))
}

/// Multipliers outside the unit circle of each kind (complex pairs once).
fn counts(stability: &FloquetStability) -> [usize; 3] {
    let mut out = [0; 3];
    for m in stability.multipliers.iter().filter(|m| m.norm() > 1.0) {
        match MultiplierKind::of(*m) {
            MultiplierKind::Fold => out[0] += 1,
            MultiplierKind::Flip => out[1] += 1,
            MultiplierKind::NeimarkSacker if m.im > 0.0 => out[2] += 1,
            MultiplierKind::NeimarkSacker => {}
        }
    }
    out
}

const KINDS: [MultiplierKind; 3] = [
    MultiplierKind::Fold,
    MultiplierKind::Flip,
    MultiplierKind::NeimarkSacker,
];

/// The multiplier of `kind` ranked `rank` (0 = largest modulus; pairs once), if any.
fn ranked(
    stability: &FloquetStability,
    kind: MultiplierKind,
    rank: usize,
) -> Option<num_complex::Complex64> {
    stability
        .multipliers
        .iter()
        .filter(|m| MultiplierKind::of(**m) == kind && m.im >= 0.0)
        .nth(rank)
        .copied()
}

fn bifurcations<M: OrbitFamily>(
    model: &mut M,
    run: &ContinuationRun,
    points: &[PeriodicOrbit],
) -> Vec<PeriodicBifurcation> {
    let mut out = Vec::new();
    for idx in 1..points.len() {
        let (a, b) = (&points[idx - 1], &points[idx]);
        let (ca, cb) = (counts(&a.stability), counts(&b.stability));
        for (k, kind) in KINDS.iter().enumerate() {
            if ca[k] == cb[k] {
                continue;
            }
            let rank = ca[k].min(cb[k]);
            let fold = run.folds.iter().find(|f| f.after_point == idx - 1);
            if let (MultiplierKind::Fold, Some(fold)) = (kind, fold) {
                out.push(PeriodicBifurcation {
                    kind: *kind,
                    spin: fold.parameter,
                    period: model.period_of(&fold.unknowns, fold.parameter),
                    angle: 0.0,
                    after_point: idx - 1,
                    located: true,
                });
                continue;
            }
            let (pa, pb) = (&run.points[idx - 1], &run.points[idx]);
            out.push(locate_crossing(
                model,
                (a, &pa.unknowns, pa.parameter),
                (b, &pb.unknowns, pb.parameter),
                *kind,
                rank,
                idx - 1,
            ));
        }
    }
    out
}

/// `ln|μ|` of the crossing multiplier of an orbit, or `None` when it has none of that kind.
fn crossing_value(
    stability: &FloquetStability,
    kind: MultiplierKind,
    rank: usize,
) -> Option<(f64, f64)> {
    ranked(stability, kind, rank).map(|m| (m.norm().ln(), m.arg()))
}

/// Regula falsi (Illinois) in spin between `a` and `b` on `ln|μ|` of the crossing
/// multiplier; falls back on the linear interpolation between the two points.
fn locate_crossing<M: OrbitFamily>(
    model: &mut M,
    a: (&PeriodicOrbit, &[f64], f64),
    b: (&PeriodicOrbit, &[f64], f64),
    kind: MultiplierKind,
    rank: usize,
    after_point: usize,
) -> PeriodicBifurcation {
    let value = |orbit: &PeriodicOrbit| crossing_value(&orbit.stability, kind, rank);
    let (Some(va), Some(vb)) = (value(a.0), value(b.0)) else {
        // The multiplier changed kind on the way (a merger): report the midpoint.
        return PeriodicBifurcation {
            kind,
            spin: 0.5 * (a.2 + b.2),
            period: 0.5 * (a.0.period + b.0.period),
            angle: value(a.0).or(value(b.0)).map_or(0.0, |v| v.1),
            after_point,
            located: false,
        };
    };
    let fraction = va.0 / (va.0 - vb.0);
    let interpolated = PeriodicBifurcation {
        kind,
        spin: a.2 + fraction * (b.2 - a.2),
        period: a.0.period + fraction * (b.0.period - a.0.period),
        angle: va.1 + fraction * (vb.1 - va.1),
        after_point,
        located: false,
    };
    let mut low = (0.0, va.0);
    let mut high = (1.0, vb.0);
    let mut side = 0i8;
    let mut best: Option<PeriodicBifurcation> = None;
    for _ in 0..CROSSING_ITERATIONS {
        let t = low.0 - low.1 * (high.0 - low.0) / (high.1 - low.1);
        let Some((orbit, at)) = solve_between(model, a, b, t) else {
            return best.unwrap_or(interpolated);
        };
        let Some(v) = value(&orbit) else {
            return best.unwrap_or(interpolated);
        };
        best = Some(PeriodicBifurcation {
            kind,
            spin: at,
            period: orbit.period,
            angle: v.1,
            after_point,
            located: true,
        });
        let width = (high.0 - low.0) * (b.2 - a.2).abs();
        if width <= CROSSING_TOLERANCE * at.abs() || v.0 == 0.0 {
            break;
        }
        if (v.0 > 0.0) == (low.1 > 0.0) {
            low = (t, v.0);
            if side == 1 {
                high.1 *= 0.5;
            }
            side = 1;
        } else {
            high = (t, v.0);
            if side == -1 {
                low.1 *= 0.5;
            }
            side = -1;
        }
    }
    best.unwrap_or(interpolated)
}

/// The orbit at the parameter a fraction `t` from `a` to `b` (and that parameter), by
/// Newton from the linear interpolation of the two points' unknowns.
fn solve_between<M: OrbitFamily>(
    model: &mut M,
    a: (&PeriodicOrbit, &[f64], f64),
    b: (&PeriodicOrbit, &[f64], f64),
    t: f64,
) -> Option<(PeriodicOrbit, f64)> {
    let spin = a.2 + t * (b.2 - a.2);
    let guess: Vec<f64> = a.1.iter().zip(b.1).map(|(x, y)| x + t * (y - x)).collect();
    if model.forcing() == Forcing::Autonomous {
        model
            .set_reference(&guess[..model.state_dimension()], spin)
            .ok()?;
    }
    let settings = model.settings(&guess, spin).ok()?;
    let solved = newton(model, &guess, spin, &settings).ok()?;
    model.orbit(&solved, spin).ok().map(|orbit| (orbit, spin))
}

/// The stable runs of `points` and the bifurcations that end them.
pub(crate) fn segments(
    points: &[PeriodicOrbit],
    parameters: &[f64],
    bifurcations: &[PeriodicBifurcation],
) -> Vec<PeriodicSegment> {
    let mut out = Vec::new();
    let mut idx = 0;
    while idx < points.len() {
        if !points[idx].stability.is_stable() {
            idx += 1;
            continue;
        }
        let first = idx;
        while idx + 1 < points.len() && points[idx + 1].stability.is_stable() {
            idx += 1;
        }
        let end_at = |after: usize| {
            bifurcations
                .iter()
                .find(|b| b.after_point == after)
                .map_or(PeriodicJump::None, |b| PeriodicJump::of(b.kind))
        };
        let before = if first == 0 {
            PeriodicJump::None
        } else {
            end_at(first - 1)
        };
        let after = if idx + 1 == points.len() {
            PeriodicJump::None
        } else {
            end_at(idx)
        };
        out.push(PeriodicSegment {
            points: (first, idx),
            spins: (parameters[first], parameters[idx]),
            ends: (before, after),
        });
        idx += 1;
    }
    out
}
