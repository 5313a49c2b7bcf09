//! Periodic orbits beside a sweep of an unbalanced model (rub-steady's shooting,
//! docs/analytic.md, "Periodic orbits by shooting"): the synchronous orbits of the sweep's
//! own model (contact laws as the sweep holds them, its unbalances, gravity, supports and
//! modal reduction), continued in spin over the sweep's range, give the predicted jumps
//! printed beside the simulated ones, and `start = "steady"` starts each speed from the
//! stable orbit at that speed.
//!
//! Scope: a model whose steady motions are not circles (unbalance, anisotropic supports,
//! gravity) and that carries an unbalance, so that its steady motion is forced at the
//! spin frequency with period `T = 2π/|Ω|`. Two seeds give the branches: the orbit at the
//! lowest speed, solved by Newton from rest and continued up the range, and the orbit at
//! the highest speed, solved from rest and continued down the range, unless it lies on
//! the first branch (pseudo-arclength, through folds). A hardening rub bends the
//! resonance towards high spin: the rubbing response continued from below and the
//! response out of contact continued from above are then two sides of one hysteresis,
//! joined only beyond the range or through an unstable segment. Every stable segment's
//! ends are bifurcations of its branch: fold, flip or Neimark–Sacker.
//!
//! Predicted jumps: rising, where a stable segment ends at its highest spin; falling,
//! where it ends at its lowest spin; each at the located crossing's spin. A segment end
//! that is the range or the branch end is no prediction. A stable segment traced on both
//! branches (a branch that ends short and is reached from the other seed) counts once.

use rub_steady::{
    solve_periodic, trace_periodic, JumpKind, PeriodicBranch, PeriodicJump, PeriodicModel,
    PeriodicOptions, PeriodicOrbit, PredictedJump, SegmentEnd, SlipScaling, StopReason,
    DEFAULT_STEPS_PER_PERIOD,
};

use crate::plan::{Direction, SweepCase, SweepSettings};
use crate::steady::{steady_scope, SteadyOutcome, SteadyPrediction};

/// The method label of this prediction (tables, `--json`, the file's `steady` group).
pub const METHOD: &str = "periodic orbits by shooting";

/// Most points of the branch traced beside one sweep.
pub const MAX_POINTS: usize = 400;

/// The traced synchronous branches and the model they were traced on.
#[derive(Debug, Clone)]
pub struct PeriodicTrace {
    /// The shooting equations of the sweep's model.
    pub model: PeriodicModel,
    /// The branches: the first from rest at the lowest speed, continued up; the second
    /// (absent when that orbit lies on the first) from rest at the highest speed,
    /// continued down.
    pub branches: Vec<PeriodicBranch>,
    /// Why the branch from rest at the highest speed is missing, when its orbit or its
    /// continuation failed (the prediction then rests on the first branch alone).
    pub top_seed: Option<String>,
}

/// Whether the sweep's steady prediction of `case` is made from periodic orbits: its
/// steady motions are not circles ([`steady_scope`] refuses it) and it carries an
/// unbalance (a forced, synchronous orbit).
pub fn applies(case: &SweepCase) -> bool {
    steady_scope(case).is_err() && case.unbalances.iter().any(|u| u.mass_eccentricity > 0.0)
}

/// The shooting model of `case` (its contact laws as the sweep holds them: a relative
/// `v_ε` fixed at the lowest speed by the config layer).
pub fn model(case: &SweepCase) -> Result<PeriodicModel, String> {
    if case
        .contact_laws
        .iter()
        .any(|law| law.friction().is_set_valued())
    {
        return Err(
            "friction_law = \"coulomb\": periodic orbits by shooting need a regularised \
             friction law (\"tanh\" or another smooth law)"
                .into(),
        );
    }
    PeriodicModel::new(
        &case.system,
        &PeriodicOptions {
            contact_laws: case.contact_laws.clone(),
            slip: SlipScaling::Fixed,
            unbalances: case.unbalances.clone(),
            gravity: case.gravity,
            reduction: case.reduction,
            steps_per_period: DEFAULT_STEPS_PER_PERIOD,
        },
    )
    .map_err(|e| e.to_string())
}

/// Two orbits at one spin are one when their states differ by less than this, in the
/// model's component scales (clearance-sized coordinates): Newton's tolerance is 1e-11 of
/// a scale, and distinct orbits of a hysteresis differ by a fraction of the clearance.
const SAME_ORBIT: f64 = 1e-6;

/// The synchronous orbits of `case`: from rest at `range.0` (rad/s) continued up to
/// `range.1`, and from rest at `range.1` continued down to `range.0` unless that orbit
/// lies on the first branch.
pub fn trace(case: &SweepCase, range: (f64, f64)) -> Result<PeriodicTrace, String> {
    let mut model = model(case)?;
    model.set_natural_scales(range.0);
    let rest = vec![0.0; model.state_dimension()];
    let from_rest = |model: &mut PeriodicModel, spin: f64| {
        solve_periodic(model, &rest, 0.0, spin)
            .map_err(|e| format!("synchronous orbit at {spin} rad/s (Newton from rest): {e}"))
    };
    let start = from_rest(&mut model, range.0)?;
    let rising = trace_periodic(&mut model, &start, range, 1.0, MAX_POINTS)
        .map_err(|e| format!("continuation of the periodic orbits in spin: {e}"))?;
    let mut branches = vec![rising];
    let mut top_seed = None;
    if range.1 > range.0 {
        // The branch from the top only adds what the first one misses: its failure keeps
        // the first branch's prediction and is reported beside it.
        let falling = from_rest(&mut model, range.1).and_then(|top| {
            if on_branch(&mut model, &branches[0], &top) {
                return Ok(None);
            }
            trace_periodic(&mut model, &top, range, -1.0, MAX_POINTS)
                .map(Some)
                .map_err(|e| {
                    format!(
                        "continuation of the periodic orbits in spin from {} rad/s: {e}",
                        range.1
                    )
                })
        });
        match falling {
            Ok(Some(branch)) => branches.push(branch),
            Ok(None) => {}
            Err(message) => top_seed = Some(message),
        }
    }
    Ok(PeriodicTrace {
        model,
        branches,
        top_seed,
    })
}

/// Whether `orbit` lies on `branch`: Newton at its spin from the branch's points
/// interpolated there (each pair of consecutive points that brackets the spin) converges
/// to it within [`SAME_ORBIT`].
fn on_branch(model: &mut PeriodicModel, branch: &PeriodicBranch, orbit: &PeriodicOrbit) -> bool {
    let scales = model.settings(&orbit.state, orbit.spin).unknown_scales;
    let spin = orbit.spin;
    branch.points.windows(2).any(|pair| {
        let (a, b) = (&pair[0], &pair[1]);
        let (lo, hi) = (a.spin.min(b.spin), a.spin.max(b.spin));
        if !(lo..=hi).contains(&spin) || hi <= lo {
            return false;
        }
        let guess = interpolated(pair, spin);
        solve_periodic(model, &guess, 0.0, spin).is_ok_and(|found| {
            found
                .state
                .iter()
                .zip(&orbit.state)
                .zip(&scales)
                .all(|((x, y), s)| (x - y).abs() <= SAME_ORBIT * s)
        })
    })
}

/// The periodic trace beside a sweep: `None` when the circular branches apply
/// ([`applies`] false); else the trace, or the outcome saying why there is none.
#[allow(clippy::result_large_err)]
pub fn trace_for_sweep(
    case: &SweepCase,
    settings: &SweepSettings,
) -> Option<Result<PeriodicTrace, SteadyOutcome>> {
    crate::steady::trace_beside_sweep(applies(case), settings, |range| trace(case, range))
}

fn jump_kind(end: PeriodicJump) -> Option<(JumpKind, SegmentEnd)> {
    match end {
        PeriodicJump::Fold => Some((JumpKind::Fold, SegmentEnd::Fold)),
        PeriodicJump::Flip => Some((JumpKind::Flip, SegmentEnd::Flip)),
        PeriodicJump::NeimarkSacker => Some((JumpKind::NeimarkSacker, SegmentEnd::NeimarkSacker)),
        PeriodicJump::None => None,
    }
}

/// One end of a stable segment: its last stable spin, what ends it, and the spin of the
/// crossing that ends it (the located bifurcation; the last stable spin when none).
#[derive(Debug, Clone, Copy)]
struct SegmentSide {
    stable_until: f64,
    end: PeriodicJump,
    crossing: f64,
}

/// One stable segment: its branch, its index there, its low-spin and high-spin sides.
#[derive(Debug, Clone, Copy)]
struct SideSegment {
    branch: usize,
    segment: usize,
    low: SegmentSide,
    high: SegmentSide,
}

/// Two segment sides are one end of one stable segment traced twice: the same kind of
/// end at the same located crossing (regula falsi to 1e-10 relative in spin, so 1e-7
/// separates distinct bifurcations and merges one located from both sides), or both the
/// range's end (whose last points differ from run to run).
fn same_side(a: &SegmentSide, b: &SegmentSide) -> bool {
    a.end == b.end
        && (a.end == PeriodicJump::None
            || (a.crossing - b.crossing).abs() <= 1e-7 * a.crossing.abs().max(1.0))
}

/// A side that is a located bifurcation (not the range's or the branch's end).
fn located(side: &SegmentSide) -> bool {
    side.end != PeriodicJump::None
}

/// Whether `a` and `b` are one stable segment: both sides the same, and at least one of
/// them a bifurcation (two runs stable over the whole range are two branches, which
/// [`on_branch`] has told apart).
fn same_segment(a: &SideSegment, b: &SideSegment) -> bool {
    same_side(&a.low, &b.low)
        && same_side(&a.high, &b.high)
        && (located(&a.low) || located(&a.high))
}

/// The stable segments of `branches`, branch by branch in the order of each
/// continuation; a segment whose two ends equal those of one listed before is dropped.
fn segment_sides(branches: &[PeriodicBranch]) -> Vec<SideSegment> {
    let mut out: Vec<SideSegment> = Vec::new();
    for (index, branch) in branches.iter().enumerate() {
        for (number, segment) in branch.segments.iter().enumerate() {
            let crossing = |after: Option<usize>, fallback: f64| {
                after
                    .and_then(|a| branch.bifurcations.iter().find(|b| b.after_point == a))
                    .map_or(fallback, |b| b.spin)
            };
            let first = SegmentSide {
                stable_until: segment.spins.0,
                end: segment.ends.0,
                crossing: crossing(segment.points.0.checked_sub(1), segment.spins.0),
            };
            let last = SegmentSide {
                stable_until: segment.spins.1,
                end: segment.ends.1,
                crossing: crossing(Some(segment.points.1), segment.spins.1),
            };
            let (low, high) = if segment.spins.0 <= segment.spins.1 {
                (first, last)
            } else {
                (last, first)
            };
            let side = SideSegment {
                branch: index,
                segment: number,
                low,
                high,
            };
            if !out.iter().any(|s| same_segment(s, &side)) {
                out.push(side);
            }
        }
    }
    out
}

fn predicted(side: SegmentSide, branch: usize) -> Option<PredictedJump> {
    jump_kind(side.end).map(|(kind, segment_end)| PredictedJump {
        spin: side.crossing,
        branch,
        kind,
        stable_until: side.stable_until,
        segment_end,
    })
}

/// Rising (where a stable segment ends at its highest spin) and falling (at its lowest)
/// predicted jumps of `branches`, each by increasing spin, and the spin intervals where
/// two or more stable segments coexist.
#[allow(clippy::type_complexity)]
pub fn jumps(
    branches: &[PeriodicBranch],
) -> (Vec<PredictedJump>, Vec<PredictedJump>, Vec<(f64, f64)>) {
    let sides = segment_sides(branches);
    // One crossing reached along two branches (one of them ending short of the other
    // side of its segment) is one prediction: the first listed.
    let once = |sides: Vec<SegmentSide>, branch_of: Vec<usize>| {
        let mut kept: Vec<(SegmentSide, usize)> = Vec::new();
        for (side, branch) in sides.into_iter().zip(branch_of) {
            if located(&side) && !kept.iter().any(|(k, _)| same_side(k, &side)) {
                kept.push((side, branch));
            }
        }
        let mut jumps: Vec<PredictedJump> = kept
            .into_iter()
            .filter_map(|(side, branch)| predicted(side, branch))
            .collect();
        jumps.sort_by(|a, b| a.spin.total_cmp(&b.spin));
        jumps
    };
    let branch_of: Vec<usize> = sides.iter().map(|s| s.branch).collect();
    let up = once(sides.iter().map(|s| s.high).collect(), branch_of.clone());
    let down = once(sides.iter().map(|s| s.low).collect(), branch_of);
    let mut coexistence = Vec::new();
    for (i, a) in sides.iter().enumerate() {
        for b in &sides[i + 1..] {
            // A segment that shares a located end with another is that one traced again
            // past a failed step: not a second stable solution.
            let shared = (located(&a.low) && same_side(&a.low, &b.low))
                || (located(&a.high) && same_side(&a.high, &b.high));
            let lo = a.low.stable_until.max(b.low.stable_until);
            let hi = a.high.stable_until.min(b.high.stable_until);
            if hi > lo && !shared {
                coexistence.push((lo, hi));
            }
        }
    }
    coexistence.sort_by(|a, b| a.0.total_cmp(&b.0));
    (up, down, coexistence)
}

/// The prediction of the traced branches over `settings`' spin range.
pub fn prediction(trace: &PeriodicTrace, settings: &SweepSettings) -> SteadyPrediction {
    let (lo, hi) = crate::steady::sweep_spin_range(settings);
    let (jump_up, jump_down, coexistence) = jumps(&trace.branches);
    let stop: String = trace
        .branches
        .iter()
        .enumerate()
        .map(|(index, branch)| match (&branch.stop, &branch.failure) {
            (_, Some(message)) => format!("; branch {index} ended on a failure: {message}"),
            (StopReason::ParameterRange, None) => String::new(),
            (stop, None) => format!("; branch {index} ended short of the range ({stop:?})"),
        })
        .chain(
            trace
                .top_seed
                .iter()
                .map(|message| format!("; no branch from the highest speed: {message}")),
        )
        .collect();
    SteadyPrediction {
        method: METHOD.to_string(),
        spin_range: [lo, hi],
        branches: trace.branches.len(),
        jump_up,
        jump_down,
        coexistence,
        convergence: Err(format!(
            "not computed for periodic orbits (one friction level, the configured v_eps){stop}"
        )),
    }
}

/// The start of one speed of a `StartState::Steady` sweep on periodic orbits.
#[derive(Debug, Clone, PartialEq)]
pub enum OrbitStart {
    /// The stable synchronous orbit at the speed: its stable segment's index along the
    /// branch and the state at `t = 0` in the equations' coordinates (the unbalance at its
    /// configured phase, as every speed of a sweep starts at `t = 0`).
    Orbit {
        /// Stable segment index, counted over the branches in order.
        segment: usize,
        /// The state `[q, q̇, z]` of the sweep's equations.
        state: Vec<f64>,
    },
    /// No stable synchronous orbit converged at this speed: start from rest.
    Fallback,
}

/// The start of a `StartState::Steady` sweep at `spin` (rad/s) in `direction` on the traced
/// branches: rising, the first stable segment along the branch traced up from the lowest
/// speed that covers the speed, then those of the branch traced down from the highest
/// speed from its far end; falling, the reverse order (the branch from the highest speed
/// first, along its continuation). A segment covers the spins from one bifurcation that
/// ends it to the other (its stable points, extended to the crossings). The orbit is
/// solved by Newton at the speed from the segment's points interpolated there, and kept
/// when it is stable; else the next segment is tried. `segment` counts the stable
/// segments of every branch in order, the first branch's first.
pub fn speed_start(trace: &PeriodicTrace, spin: f64, direction: Direction) -> OrbitStart {
    let sides = segment_sides(&trace.branches);
    let mut order: Vec<usize> = (0..sides.len()).collect();
    // Rising: the first branch in its (upward) order, the second from its low end.
    // Falling: the second branch in its (downward) order, the first from its high end.
    order.sort_by_key(|&i| {
        let s = &sides[i];
        let along = if s.branch == 0 {
            s.segment as isize
        } else {
            -(s.segment as isize)
        };
        match direction {
            Direction::Up => (s.branch, along),
            Direction::Down => (usize::from(s.branch == 0), -along),
        }
    });
    for idx in order {
        let side = sides[idx];
        let (lo, hi) = (
            side.low.crossing.min(side.low.stable_until),
            side.high.crossing.max(side.high.stable_until),
        );
        if !(lo..=hi).contains(&spin) {
            continue;
        }
        let branch = &trace.branches[side.branch];
        let segment = &branch.segments[side.segment];
        let run = &branch.points[segment.points.0..=segment.points.1];
        let guess = interpolated(run, spin);
        let mut model = trace.model.clone();
        if let Ok(orbit) = solve_periodic(&mut model, &guess, 0.0, spin) {
            if orbit.stability.is_stable() {
                return OrbitStart::Orbit {
                    segment: idx,
                    state: orbit.state,
                };
            }
        }
    }
    OrbitStart::Fallback
}

/// The state of `run` (consecutive orbits of one segment) interpolated linearly in spin
/// at `spin`, the nearest end's outside the run.
fn interpolated(run: &[PeriodicOrbit], spin: f64) -> Vec<f64> {
    for pair in run.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (lo, hi) = (a.spin.min(b.spin), a.spin.max(b.spin));
        if (lo..=hi).contains(&spin) && hi > lo {
            let t = (spin - a.spin) / (b.spin - a.spin);
            return a
                .state
                .iter()
                .zip(&b.state)
                .map(|(x, y)| x + t * (y - x))
                .collect();
        }
    }
    run.iter()
        .min_by(|a, b| (a.spin - spin).abs().total_cmp(&(b.spin - spin).abs()))
        .map(|orbit| orbit.state.clone())
        .unwrap_or_default()
}
