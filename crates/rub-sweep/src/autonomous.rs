//! Free-period orbits beside a sweep of an anisotropic or gravity-loaded model without
//! unbalance (rub-steady's shooting, docs/analytic.md, "Periodic orbits by shooting"):
//! its steady whirl and whip are autonomous periodic orbits, of a period that is an
//! unknown, not circles. They are found as `rubsim branches` finds them: the circular
//! branches of the model's isotropic average (supports averaged, cross-plane terms and
//! gravity dropped; the sweep's contact laws, seeds and precession range) seed them,
//! each carried onto the model by a homotopy in the anisotropy and gravity at its seed
//! spin and continued in spin over the sweep's range ([`rub_steady::trace_autonomous`]).
//!
//! Predicted jumps: per branch as for the synchronous orbits ([`crate::periodic::jumps`]):
//! rising where a stable segment ends at its highest spin, falling where it ends at its
//! lowest, at the located crossing, of kind fold, flip or Neimark–Sacker. Two seeds
//! carried onto one family of orbits give one branch: a branch whose every point lies on
//! an earlier branch (in spin and period) is dropped.
//!
//! `start = "steady"`: the stable orbit at each speed, by Newton at the speed from the
//! branch's points around it. An autonomous orbit has no phase of its own: any point of
//! it starts the speed at `t = 0`.

use rub_steady::{
    solve_periodic, trace_autonomous, PeriodicBranch, PeriodicModel, PeriodicOptions,
    PeriodicOrbit, PredictedJump, Seed, SlipScaling, StopReason, DEFAULT_STEPS_PER_PERIOD,
};

use rub_dynamics::{EquationsOfMotion, SpinProfile};

use crate::plan::{Direction, StartState, SweepCase, SweepJob, SweepSettings};
use crate::run::{SweepFailure, SweepResult};
use crate::steady::{steady_scope, SteadyOutcome, SteadyPrediction};

/// The method label of this prediction (tables, `--json`, the file's `steady` group).
pub const METHOD: &str = "free-period orbits by shooting";

/// Most points of each continuation in spin (one down and one up from every seed).
pub const MAX_POINTS: usize = 200;

/// Relative distance in spin and period within which a point lies on another branch
/// (see [`distinct`]): the continuation's largest step is 0.1 of the spin, over which
/// the period of a whirl or whip curves by well under 1e-3 of itself, while the whirl's
/// and whip's periods differ by tens of percent.
const SAME_BRANCH: f64 = 1e-3;

/// The free-period branches traced beside one sweep and the model they were traced on.
#[derive(Debug, Clone)]
pub struct AutonomousTrace {
    /// The shooting equations of the sweep's model.
    pub model: PeriodicModel,
    /// The distinct branches, each with the seed of the isotropic average's circular
    /// branch it was carried from.
    pub branches: Vec<(PeriodicBranch, Seed)>,
    /// Seeds that gave no branch on the model, with why.
    pub lost: Vec<String>,
}

/// Whether the sweep's steady prediction of `case` is made from free-period orbits: its
/// steady motions are not circles ([`steady_scope`] refuses it) and no unbalance forces
/// them ([`crate::periodic::applies`] false).
pub fn applies(case: &SweepCase) -> bool {
    steady_scope(case).is_err() && !crate::periodic::applies(case)
}

/// The shooting options of `case`: its contact laws as the sweep holds them (a relative
/// `v_ε` fixed at the lowest speed by the config layer), gravity and reduction; an
/// unbalance of zero `m e` is no forcing and is left out.
fn options(case: &SweepCase) -> Result<PeriodicOptions, String> {
    if case
        .contact_laws
        .iter()
        .any(|law| law.friction().is_set_valued())
    {
        return Err(
            "friction_law = \"coulomb\": free-period orbits by shooting need a regularised \
             friction law (\"tanh\" or another smooth law)"
                .into(),
        );
    }
    Ok(PeriodicOptions {
        contact_laws: case.contact_laws.clone(),
        slip: SlipScaling::Fixed,
        unbalances: Vec::new(),
        gravity: case.gravity,
        reduction: case.reduction,
        steps_per_period: DEFAULT_STEPS_PER_PERIOD,
    })
}

/// The free-period branches of `case` over the spin `range` (rad/s), seeded from the
/// circular branches of its isotropic average traced with `settings`' analytic settings.
pub fn trace(
    case: &SweepCase,
    range: (f64, f64),
    settings: &SweepSettings,
) -> Result<AutonomousTrace, String> {
    let options = options(case)?;
    let average = SweepCase {
        system: case.system.with_anisotropy_scaled(0.0),
        unbalances: Vec::new(),
        gravity: [0.0, 0.0],
        ..case.clone()
    };
    let (report, _) = crate::steady::trace_over_range(&average, range, &settings.analytic)
        .map_err(|e| format!("circular branches of the isotropic average (the seeds): {e}"))?;
    let seeded = trace_autonomous(&case.system, &options, &report, range, MAX_POINTS)
        .map_err(|e| format!("free-period orbits seeded from the isotropic average: {e}"))?;
    let model = PeriodicModel::new(&case.system, &options).map_err(|e| e.to_string())?;
    let mut branches: Vec<(PeriodicBranch, Seed)> = Vec::new();
    let mut lost = Vec::new();
    for s in seeded {
        match s.branch {
            Some(branch) => {
                if distinct(&branch, branches.iter().map(|(b, _)| b)) {
                    branches.push((branch, s.seed));
                }
            }
            None => lost.push(format!(
                "circular branch {} of the isotropic average, its orbit at {:.6} rad/s: {}",
                s.circular_branch,
                s.seed_spin,
                s.lost.unwrap_or_else(|| "no orbit".into())
            )),
        }
    }
    if branches.is_empty() {
        return Err(format!(
            "no seed of the isotropic average reached the model ({} circular branches{})",
            report.branches.len(),
            if lost.is_empty() {
                String::new()
            } else {
                format!(": {}", lost.join("; "))
            }
        ));
    }
    Ok(AutonomousTrace {
        model,
        branches,
        lost,
    })
}

/// Whether `branch` has a point off every one of `earlier` (farther than [`SAME_BRANCH`]
/// in relative spin and period from each of its polylines).
fn distinct<'a>(
    branch: &PeriodicBranch,
    earlier: impl Iterator<Item = &'a PeriodicBranch>,
) -> bool {
    let earlier: Vec<&PeriodicBranch> = earlier.collect();
    earlier.iter().all(|other| {
        branch
            .points
            .iter()
            .any(|point| distance_to(point, other) > SAME_BRANCH)
    })
}

/// Relative distance in `(spin, period)` from `point` to the polyline of `branch`'s points.
fn distance_to(point: &PeriodicOrbit, branch: &PeriodicBranch) -> f64 {
    let (spin, period) = (point.spin.abs(), point.period);
    let scaled = |orbit: &PeriodicOrbit| (orbit.spin / spin, orbit.period / period);
    let here = (point.spin / spin, 1.0);
    let mut best = f64::INFINITY;
    for pair in branch.points.windows(2) {
        let (a, b) = (scaled(&pair[0]), scaled(&pair[1]));
        let ab = (b.0 - a.0, b.1 - a.1);
        let ap = (here.0 - a.0, here.1 - a.1);
        let length = ab.0 * ab.0 + ab.1 * ab.1;
        let t = if length > 0.0 {
            ((ap.0 * ab.0 + ap.1 * ab.1) / length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let nearest = (a.0 + t * ab.0, a.1 + t * ab.1);
        best = best.min((here.0 - nearest.0).hypot(here.1 - nearest.1));
    }
    if branch.points.len() == 1 {
        let a = scaled(&branch.points[0]);
        best = (here.0 - a.0).hypot(here.1 - a.1);
    }
    best
}

/// The free-period trace beside a sweep: `None` when this method does not apply
/// ([`applies`] false); else the trace, or the outcome saying why there is none.
#[allow(clippy::result_large_err)]
pub fn trace_for_sweep(
    case: &SweepCase,
    settings: &SweepSettings,
) -> Option<Result<AutonomousTrace, SteadyOutcome>> {
    crate::steady::trace_beside_sweep(applies(case), settings, |range| {
        trace(case, range, settings)
    })
}

/// Whether two predicted jumps are one: same kind, spins within 1e-6 relative (two
/// located crossings of one family agree to the crossing tolerance, 1e-10).
fn same_jump(a: &PredictedJump, b: &PredictedJump) -> bool {
    a.kind == b.kind && (a.spin - b.spin).abs() <= 1e-6 * a.spin.abs().max(b.spin.abs())
}

/// The prediction of the traced branches over `settings`' spin range: every branch's
/// jumps ([`crate::periodic::jumps`], with the branch's index), each listed once, by
/// increasing spin; the intervals where stable segments of two branches, or two of one
/// branch, coexist.
pub fn prediction(trace: &AutonomousTrace, settings: &SweepSettings) -> SteadyPrediction {
    let (lo, hi) = crate::steady::sweep_spin_range(settings);
    let mut jump_up: Vec<PredictedJump> = Vec::new();
    let mut jump_down: Vec<PredictedJump> = Vec::new();
    let mut notes = Vec::new();
    for (idx, (branch, _)) in trace.branches.iter().enumerate() {
        let (up, down, _) = crate::periodic::jumps(std::slice::from_ref(branch));
        for (list, found) in [(&mut jump_up, up), (&mut jump_down, down)] {
            for mut jump in found {
                jump.branch = idx;
                if !list.iter().any(|j| same_jump(j, &jump)) {
                    list.push(jump);
                }
            }
        }
        match (&branch.stop, &branch.failure) {
            (_, Some(message)) => notes.push(format!("branch {idx} ended on a failure: {message}")),
            (StopReason::ParameterRange, None) => {}
            (stop, None) => notes.push(format!("branch {idx} ended short of the range ({stop:?})")),
        }
    }
    // Coexistence over all branches at once: a family traced from two seeds shares its
    // located segment ends and is not a second stable solution (`periodic::jumps`).
    let all: Vec<PeriodicBranch> = trace.branches.iter().map(|(b, _)| b.clone()).collect();
    let mut coexistence = crate::periodic::jumps(&all).2;
    for list in [&mut jump_up, &mut jump_down] {
        list.sort_by(|a, b| a.spin.total_cmp(&b.spin));
    }
    coexistence.sort_by(|a, b| a.0.total_cmp(&b.0));
    notes.extend(trace.lost.iter().map(|l| format!("seed lost: {l}")));
    let notes = if notes.is_empty() {
        String::new()
    } else {
        format!("; {}", notes.join("; "))
    };
    SteadyPrediction {
        method: METHOD.to_string(),
        spin_range: [lo, hi],
        branches: trace.branches.len(),
        jump_up,
        jump_down,
        coexistence,
        convergence: Err(format!(
            "not computed for free-period orbits (one friction level, the configured v_eps){notes}"
        )),
    }
}

/// The start of one speed of a `StartState::Steady` sweep on free-period orbits.
#[derive(Debug, Clone, PartialEq)]
pub enum OrbitStart {
    /// A stable free-period orbit at the speed.
    Orbit {
        /// Index of its branch in [`AutonomousTrace::branches`].
        branch: usize,
        /// A point `[q, q̇, z]` of the orbit in the sweep's equations' coordinates.
        state: Vec<f64>,
        /// Its period (s).
        period: f64,
    },
    /// No stable free-period orbit converged at this speed.
    Fallback,
}

/// The branches in the order a sweep in `direction` prefers them: rising, those seeded
/// by a whirl first; falling, by a whip first; then by index.
fn preferred(trace: &AutonomousTrace, direction: Direction) -> Vec<usize> {
    let first = |seed: &Seed| match (direction, seed) {
        (Direction::Up, Seed::Whirl { .. }) | (Direction::Down, Seed::Whip { .. }) => 0,
        _ => 1,
    };
    let mut order: Vec<usize> = (0..trace.branches.len()).collect();
    order.sort_by_key(|idx| first(&trace.branches[*idx].1));
    order
}

/// The start of a `StartState::Steady` sweep at `spin` (rad/s) in `direction`: in the
/// order of [`preferred`], the first branch with a stable segment that covers the speed
/// (its stable points, extended to the crossings that end it) whose orbit, solved by
/// Newton at the speed from the segment's points interpolated there, is stable.
pub fn speed_start(trace: &AutonomousTrace, spin: f64, direction: Direction) -> OrbitStart {
    for idx in preferred(trace, direction) {
        let branch = &trace.branches[idx].0;
        for segment in &branch.segments {
            let crossing = |after: Option<usize>| {
                after.and_then(|a| branch.bifurcations.iter().find(|b| b.after_point == a))
            };
            let mut lo = segment.spins.0.min(segment.spins.1);
            let mut hi = segment.spins.0.max(segment.spins.1);
            for b in [
                crossing(segment.points.0.checked_sub(1)),
                crossing(Some(segment.points.1)),
            ]
            .into_iter()
            .flatten()
            {
                lo = lo.min(b.spin);
                hi = hi.max(b.spin);
            }
            if !(lo..=hi).contains(&spin) {
                continue;
            }
            let run = &branch.points[segment.points.0..=segment.points.1];
            let Some((guess, period)) = interpolated(run, spin) else {
                continue;
            };
            let mut model = trace.model.clone();
            if let Ok(orbit) = solve_periodic(&mut model, &guess, period, spin) {
                if orbit.stability.is_stable() {
                    return OrbitStart::Orbit {
                        branch: idx,
                        state: orbit.state,
                        period: orbit.period,
                    };
                }
            }
        }
    }
    OrbitStart::Fallback
}

/// The state and period of `run` (consecutive orbits of one segment, each on the section
/// through its neighbour, so that their states are close) interpolated linearly in spin
/// at `spin`; the nearest orbit's outside the run.
fn interpolated(run: &[PeriodicOrbit], spin: f64) -> Option<(Vec<f64>, f64)> {
    for pair in run.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (lo, hi) = (a.spin.min(b.spin), a.spin.max(b.spin));
        if (lo..=hi).contains(&spin) && hi > lo {
            let t = (spin - a.spin) / (b.spin - a.spin);
            let state = a
                .state
                .iter()
                .zip(&b.state)
                .map(|(x, y)| x + t * (y - x))
                .collect();
            return Some((state, a.period + t * (b.period - a.period)));
        }
    }
    run.iter()
        .min_by(|a, b| (a.spin - spin).abs().total_cmp(&(b.spin - spin).abs()))
        .map(|orbit| (orbit.state.clone(), orbit.period))
}

/// The speeds of a `StartState::Steady` sweep on free-period orbits, each from the stable
/// orbit at its speed ([`speed_start`]), else from the `Rolling { phases }` orbit at that
/// speed (the fallback of the circular branches); or, with no trace, the sweep's failure
/// at its first speed saying why.
pub(crate) fn run_started(
    job: &SweepJob,
    traced: &Result<AutonomousTrace, SteadyOutcome>,
    phases: &[f64],
    result: &mut SweepResult,
    progress: &mut dyn FnMut(usize, f64),
) {
    let trace = match traced {
        Ok(trace) => trace,
        Err(outcome) => {
            result.failure = Some(SweepFailure {
                speed_idx: 0,
                spin: job.speeds().first().copied().unwrap_or(f64::NAN),
                message: format!(
                    "start = \"steady\": no free-period orbits: {}",
                    crate::run::outcome_message(outcome)
                ),
            });
            return;
        }
    };
    crate::run::run_started(
        job,
        &|spin| match speed_start(trace, spin, job.direction) {
            OrbitStart::Orbit { branch, state, .. } => Ok((state, Some(branch))),
            OrbitStart::Fallback => {
                let equations = EquationsOfMotion::new(
                    &job.case.system,
                    &job.case.model_options(SpinProfile::Constant { spin }),
                )
                .map_err(crate::run::dynamics_message)?;
                let rolling = StartState::Rolling {
                    phases: phases.to_vec(),
                };
                Ok((
                    crate::run::initial_state(&job.case, &rolling, &equations, spin)?,
                    None,
                ))
            }
        },
        result,
        progress,
    );
}
