//! Every settled sweep speed against the steady branches of its own model
//! (docs/sweep.md, "Settled states on unstable branches"): the branch the settled state is
//! on, whether the linearisation calls that branch unstable, its growth rate and the time
//! the state would take to leave it.
//!
//! The distance of a settled state from a steady circular solution is the relative size
//! of its departure, `max_j |δd_j|/|d_j|`, measured from the record window's statistics as
//! the largest of: the relative contact phase `arg(d₂/d₁)` against the branch's (rad: the
//! tangential part of `δd₂/|d₂|`), the relative mean radius `|mean|d_j| − |d_j*|| / |d_j*|`
//! and the radius ripple `(max|d_j| − min|d_j|)/(2 mean|d_j|)` at every contact (the radial
//! part), and the relative mean precession `|ω̄_j − ω*|/|ω*|` (the orbit's speed). The state
//! is on the nearest branch when that distance is below [`DEPARTURE_DISTANCE`]; on an
//! unstable branch with growth rate `λ` (the largest real part of its eigenvalues, 1/s) it
//! leaves after `t_leave = ln(d_leave/d_now)/λ`.

use rub_dynamics::{Regime, COULOMB_ROLLING_STICK_FRACTION, MODULATED_WHIP_ROLLING_FRACTION};
use rub_steady::{
    solutions_at, stability, BranchReport, ContactRegime, SolutionRegime, SteadyModel,
};

use crate::plan::SweepCase;
use crate::run::SpeedResult;

/// `d_leave`: the relative departure (dimensionless; rad of relative contact phase) at
/// which a state has left its branch. 0.1 is outside the linear range of the departure
/// (its square, 1 %, is no longer negligible) and far above the solver and settling
/// errors of a state on a branch (1e-6 and below).
pub const DEPARTURE_DISTANCE: f64 = 0.1;

/// The check of one settled speed.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchCheck {
    /// The branch the state is on (index into the traced branches).
    pub branch: usize,
    /// That branch's regime at this speed.
    pub regime: SolutionRegime,
    /// `d_now`: the measured distance of the state from the branch (dimensionless).
    pub distance: f64,
    /// The largest real part of the branch's eigenvalues at this speed (1/s).
    pub growth_rate: f64,
    /// Eigenvalues with a positive real part.
    pub unstable_count: usize,
    /// `ln(d_leave/d_now)/λ` (s) on an unstable branch; `+∞` when `d_now = 0` (an exactly
    /// symmetric state, left only when rounding seeds the instability); NaN on a stable one.
    pub time_to_leave: f64,
}

impl BranchCheck {
    /// Whether the linearisation calls the branch unstable.
    pub fn is_unstable(&self) -> bool {
        self.unstable_count > 0
    }
}

/// One steady solution at the speed, in the quantities the distance compares.
struct Candidate {
    branch: usize,
    regime: SolutionRegime,
    precession: f64,
    /// `|d_j|/C_j`.
    ratios: Vec<f64>,
    /// Phase of `d_j` relative to contact 1 (rad).
    phases: Vec<f64>,
    /// `(growth rate, unstable count)` when known without a re-solve (exact limit).
    stability: Option<(f64, usize)>,
    /// The solution's state (regularised: for the linearisation at this speed).
    state: Vec<f64>,
}

/// The distance (see the module text) of `speed` from `candidate`; `None` when a contact
/// is not in contact throughout the record window (no circular orbit).
fn distance(speed: &SpeedResult, case: &SweepCase, candidate: &Candidate) -> Option<f64> {
    let contacts = case.system.contacts();
    if speed.contacts.len() != candidate.ratios.len() {
        return None;
    }
    let mut d: f64 = 0.0;
    for ((analysis, station), ratio) in speed.contacts.iter().zip(contacts).zip(&candidate.ratios) {
        if analysis.contact_fraction < 1.0 {
            return None;
        }
        let radius = ratio * station.clearance;
        let stats = &analysis.displacement;
        d = d.max((stats.mean - radius).abs() / radius);
        d = d.max((stats.max - stats.min) / (2.0 * stats.mean));
        d = d.max(
            (analysis.mean_precession - candidate.precession).abs() / candidate.precession.abs(),
        );
    }
    if let (Some(measured), Some(branch)) = (speed.phase_second_to_first, candidate.phases.get(1)) {
        let delta = measured - branch;
        d = d.max(delta.sin().atan2(delta.cos()).abs());
    }
    d.is_finite().then_some(d)
}

/// The exact-limit candidates at `spin`: linear interpolation between the two branch
/// points that bracket it (the exact branches have no regularised model to re-solve on).
fn interpolated(report: &BranchReport, spin: f64) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (idx, branch) in report.branches.iter().enumerate() {
        for pair in branch.points.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let (sa, sb) = (a.solution.spin, b.solution.spin);
            if !(spin >= sa.min(sb) && spin <= sa.max(sb)) || sa == sb {
                continue;
            }
            let t = (spin - sa) / (sb - sa);
            let lerp = |x: f64, y: f64| x + t * (y - x);
            let phases = a
                .solution
                .contacts
                .iter()
                .zip(&b.solution.contacts)
                .map(|(ca, cb)| {
                    let delta = cb.phase - ca.phase;
                    ca.phase + t * delta.sin().atan2(delta.cos())
                })
                .collect();
            let growth = lerp(a.stability.least_damped.re, b.stability.least_damped.re);
            let unstable_count = if a.stability.unstable_count == b.stability.unstable_count {
                a.stability.unstable_count
            } else {
                usize::from(growth > 0.0)
                    * a.stability.unstable_count.max(b.stability.unstable_count)
            };
            out.push(Candidate {
                branch: idx,
                regime: if t < 0.5 {
                    a.solution.regime()
                } else {
                    b.solution.regime()
                },
                precession: lerp(a.solution.precession, b.solution.precession),
                ratios: a
                    .solution
                    .contacts
                    .iter()
                    .zip(&b.solution.contacts)
                    .map(|(ca, cb)| lerp(ca.displacement_ratio, cb.displacement_ratio))
                    .collect(),
                phases,
                stability: Some((growth, unstable_count)),
                state: Vec::new(),
            });
        }
    }
    out
}

/// Checks one settled speed against the steady branches `report` traced for the sweep
/// (`model`: the regularised model they were traced on, `None` for the exact limit).
/// `None` when the state is on no branch: not every contact in contact throughout the
/// record window, or no steady solution within [`DEPARTURE_DISTANCE`] at the speed.
///
/// Regularised laws: every steady solution at the speed is solved there (Newton from the
/// bracketing branch points, `rub_steady::solutions_at`) and the nearest one linearised
/// at the speed. Exact limit: the branch points are interpolated linearly in spin,
/// eigenvalues included.
pub fn check_speed(
    speed: &SpeedResult,
    case: &SweepCase,
    report: &BranchReport,
    model: Option<&SteadyModel>,
) -> Option<BranchCheck> {
    if !matches!(speed.regime, Regime::Whirl | Regime::Whip | Regime::Mixed) {
        return None;
    }
    check_state(speed, case, report, model)
}

/// As [`check_speed`], by the distance alone, whatever the window's label: for a
/// transient's windows (`crate::departure`), where a window that spans the end of a branch
/// can carry another label while the state is still within [`DEPARTURE_DISTANCE`] of it.
/// Every contact must still be in contact throughout the window.
pub fn check_state(
    speed: &SpeedResult,
    case: &SweepCase,
    report: &BranchReport,
    model: Option<&SteadyModel>,
) -> Option<BranchCheck> {
    nearest_admissible(speed, case, report, model, &|_| true)
}

/// As [`check_state`] for a transient's window whose spin runs over `span` (rad/s), with
/// the stick record as a further condition (docs/dynamics.md "Jumps by departure from the
/// branch"): the state is on a branch only when each contact sticks as the branch's
/// contact does, by the rules the regime labels read (physics.md §4). A contact slipping on
/// a circular orbit slips at every sample, so one that sticks on
/// [`MODULATED_WHIP_ROLLING_FRACTION`] or more of its samples is on no branch where it
/// slips (the modulated-whip rule: a stick–slip orbit, whatever its mean radius, phase and
/// precession). In the exact friction limit (`model = None`) a rolling contact sticks on
/// all but its switching samples, so one stuck on less than
/// [`COULOMB_ROLLING_STICK_FRACTION`] is on no branch where it rolls; a regularised rolling
/// contact has no such record (its label reads the window's mean slip and utilisation).
/// Where the branch's contact changes between rolling and slipping within `span` (a window
/// across the friction cone's edge), either record is admitted.
pub fn check_window(
    speed: &SpeedResult,
    span: (f64, f64),
    case: &SweepCase,
    report: &BranchReport,
    model: Option<&SteadyModel>,
) -> Option<BranchCheck> {
    let exact = model.is_none();
    let admissible = |branch: usize| {
        let states = contact_states(report, branch, span);
        speed
            .contacts
            .iter()
            .zip(&states)
            .all(|(analysis, state)| match state {
                Some(false) => analysis.rolling_fraction < MODULATED_WHIP_ROLLING_FRACTION,
                Some(true) if exact => analysis.rolling_fraction >= COULOMB_ROLLING_STICK_FRACTION,
                _ => true,
            })
    };
    nearest_admissible(speed, case, report, model, &admissible)
}

/// Per contact of branch `branch` over the spin span `(lo, hi)`: `Some(true)` when every
/// traced point of the branch in the span (and the two bracketing it) rolls, `Some(false)`
/// when every one slips, `None` when they differ or the branch does not reach the span.
fn contact_states(report: &BranchReport, branch: usize, span: (f64, f64)) -> Vec<Option<bool>> {
    let Some(branch) = report.branches.get(branch) else {
        return Vec::new();
    };
    let (lo, hi) = (span.0.min(span.1), span.0.max(span.1));
    let n = branch
        .points
        .first()
        .map_or(0, |p| p.solution.contacts.len());
    let mut seen: Vec<(bool, bool)> = vec![(false, false); n];
    for pair in branch.points.windows(2) {
        let (sa, sb) = (pair[0].solution.spin, pair[1].solution.spin);
        if sa.max(sb) < lo || sa.min(sb) > hi {
            continue;
        }
        for point in pair {
            for (s, c) in seen.iter_mut().zip(&point.solution.contacts) {
                if c.regime == ContactRegime::Rolling {
                    s.0 = true;
                } else {
                    s.1 = true;
                }
            }
        }
    }
    seen.into_iter()
        .map(|(rolls, slips)| (rolls != slips).then_some(rolls))
        .collect()
}

/// The nearest steady solution within [`DEPARTURE_DISTANCE`] of `speed` on a branch that
/// `admissible` accepts, and its linearisation (the body of [`check_state`]).
fn nearest_admissible(
    speed: &SpeedResult,
    case: &SweepCase,
    report: &BranchReport,
    model: Option<&SteadyModel>,
    admissible: &dyn Fn(usize) -> bool,
) -> Option<BranchCheck> {
    let spin = speed.mean_spin;
    let mut model = model.cloned();
    let candidates: Vec<Candidate> = match model.as_mut() {
        Some(model) => solutions_at(model, report, spin)
            .into_iter()
            .map(|(branch, solution)| Candidate {
                branch,
                regime: solution.regime(),
                precession: solution.precession,
                ratios: solution
                    .contacts
                    .iter()
                    .map(|c| c.displacement_ratio)
                    .collect(),
                phases: solution.contacts.iter().map(|c| c.phase).collect(),
                stability: None,
                state: solution.state,
            })
            .collect(),
        None => interpolated(report, spin),
    };
    let (best, d_now) = candidates
        .iter()
        .filter(|c| admissible(c.branch))
        .filter_map(|c| distance(speed, case, c).map(|d| (c, d)))
        .filter(|(_, d)| *d < DEPARTURE_DISTANCE)
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let (growth_rate, unstable_count) = match (best.stability, model.as_mut()) {
        (Some(known), _) => known,
        (None, Some(model)) => {
            let linear = stability(model, &best.state, best.precession, spin).ok()?;
            (linear.least_damped.re, linear.unstable_count)
        }
        (None, None) => return None,
    };
    let time_to_leave = if unstable_count == 0 || growth_rate <= 0.0 {
        f64::NAN
    } else if d_now == 0.0 {
        f64::INFINITY
    } else {
        (DEPARTURE_DISTANCE / d_now).ln() / growth_rate
    };
    Some(BranchCheck {
        branch: best.branch,
        regime: best.regime,
        distance: d_now,
        growth_rate,
        unstable_count,
        time_to_leave,
    })
}
