//! Transient jumps by departure from the steady branch (docs/dynamics.md, "Jumps by
//! departure from the branch"): along a run-up or a coast-down, each window of the regime
//! track is checked against the steady branches of its own model
//! ([`crate::branch_check::check_state`]: by the distance below
//! [`crate::DEPARTURE_DISTANCE`] alone, whatever the window's label); the
//! state departs from a branch at the first window that is no longer on it after one
//! that was.
//!
//! The departure lies between the start of the last window on the branch and the end of
//! the first window off it (the distance mixes window means and window extremes), so its
//! spin is the mean of the two windows' mean spins and its uncertainty their difference,
//! `|Ω̇| T` with `T` the window: the spin interval `spin ± uncertainty` covers both windows.
//! Beside it stands the growth rate of the branch where the state was last on it (its
//! least-damped eigenvalue there) and the departure time the linearisation predicts from
//! that window, `t_mid + ln(d_leave/d_last)/λ`.

use rub_steady::SolutionRegime;

use crate::branch_check::BranchCheck;

/// One departure from a steady branch along a transient.
#[derive(Debug, Clone, PartialEq)]
pub struct Departure {
    /// The branch left (index into the traced branches).
    pub branch: usize,
    /// Its regime where the state was last on it.
    pub regime: SolutionRegime,
    /// The branch's regimes over the windows the state was on it, in order of first
    /// appearance (a branch can pass from whirl to whip continuously, and the state with it).
    pub regimes_on: Vec<SolutionRegime>,
    /// Index of the last window on the branch (the next one is off it).
    pub last_window: usize,
    /// Boundary between the last window on the branch and the first off it (s).
    pub time: f64,
    /// Mean of the two windows' mean spins (rad/s).
    pub spin: f64,
    /// The difference of the two windows' mean spins, `|Ω̇| T` (rad/s).
    pub spin_uncertainty: f64,
    /// The check of the last window on the branch: `d_last`, the growth rate `λ` there,
    /// the unstable count and `ln(d_leave/d_last)/λ`.
    pub last: BranchCheck,
    /// `t_mid + ln(d_leave/d_last)/λ` of the last window on the branch (s): when the
    /// linearisation has the state leave; NaN on a branch it calls stable, `+∞` at
    /// `d_last = 0`.
    pub predicted_time: f64,
    /// Consecutive windows the state was on the branch before leaving it.
    pub windows_on: usize,
    /// The branch the first window off it is on, if any.
    pub next_branch: Option<usize>,
}

/// The departures along a track: `windows[k] = (start, end)` (s) of the window whose
/// mean spin is `mean_spins[k]` (rad/s) and whose check is `checks[k]` (`None`: on no
/// branch). A state that never was on a branch departs from none; one still on its branch
/// at the end of the track has not departed.
pub fn departures(
    windows: &[(f64, f64)],
    mean_spins: &[f64],
    checks: &[Option<BranchCheck>],
) -> Vec<Departure> {
    let n = windows.len().min(mean_spins.len()).min(checks.len());
    let mut out = Vec::new();
    let mut run = 0usize;
    let mut regimes: Vec<SolutionRegime> = Vec::new();
    for k in 0..n {
        let Some(current) = &checks[k] else {
            run = 0;
            continue;
        };
        run = match k.checked_sub(1).and_then(|p| checks[p].as_ref()) {
            Some(previous) if previous.branch == current.branch => run + 1,
            _ => 1,
        };
        if run == 1 {
            regimes.clear();
        }
        if !regimes.contains(&current.regime) {
            regimes.push(current.regime);
        }
        let next = checks.get(k + 1).filter(|_| k + 1 < n);
        let Some(next) = next else { continue };
        if next.as_ref().is_some_and(|c| c.branch == current.branch) {
            continue;
        }
        let (start, end) = windows[k];
        let (a, b) = (mean_spins[k], mean_spins[k + 1]);
        let predicted_time = 0.5 * (start + end) + current.time_to_leave;
        out.push(Departure {
            branch: current.branch,
            regime: current.regime,
            regimes_on: regimes.clone(),
            last_window: k,
            time: end,
            spin: 0.5 * (a + b),
            spin_uncertainty: (b - a).abs(),
            last: current.clone(),
            predicted_time,
            windows_on: run,
            next_branch: next.as_ref().map(|c| c.branch),
        });
    }
    out
}

/// The jump of a transient by departure: the last departure from a branch the state was
/// on in `regime` (whirl for a run-up's jump-up, whip for a coast-down's jump-down). From
/// a branch it was on in that regime, because the state can follow a branch continuously
/// from whirl into whip before it leaves it; the last, because a state that leaves one
/// whirl branch for another (a symmetric whirl for its conical neighbour) has not yet
/// jumped.
pub fn departure_jump(departures: &[Departure], regime: SolutionRegime) -> Option<&Departure> {
    departures
        .iter()
        .rev()
        .find(|d| d.regimes_on.contains(&regime))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(branch: usize, regime: SolutionRegime, growth_rate: f64, distance: f64) -> BranchCheck {
        let unstable_count = usize::from(growth_rate > 0.0);
        BranchCheck {
            branch,
            regime,
            distance,
            growth_rate,
            unstable_count,
            time_to_leave: if unstable_count > 0 {
                (crate::DEPARTURE_DISTANCE / distance).ln() / growth_rate
            } else {
                f64::NAN
            },
        }
    }

    #[test]
    fn a_constructed_track_departs_where_it_leaves_each_branch() {
        // Windows of 0.5 s, spin 1 + 2t (rad/s): window k has mean spin 1.5 + k.
        let windows: Vec<(f64, f64)> = (0..7)
            .map(|k| (0.5 * k as f64, 0.5 * (k + 1) as f64))
            .collect();
        let spins: Vec<f64> = (0..7).map(|k| 1.5 + k as f64).collect();
        let whirl = SolutionRegime::Whirl;
        let checks = vec![
            None,                           // a start transient
            Some(on(0, whirl, 2.0, 1e-3)),  // on the unstable branch 0
            Some(on(0, whirl, 2.0, 1e-2)),  // growing
            Some(on(1, whirl, -1.0, 1e-3)), // on branch 1: a departure from 0
            Some(on(1, whirl, -1.0, 1e-3)),
            None, // off every branch: from 1
            None,
        ];
        let found = departures(&windows, &spins, &checks);
        assert_eq!(found.len(), 2);
        let first = &found[0];
        assert_eq!(
            (first.branch, first.last_window, first.windows_on),
            (0, 2, 2)
        );
        assert_eq!(first.next_branch, Some(1));
        // The boundary of windows 2 and 3, the mean of their mean spins and their
        // difference (exact: the same numbers).
        assert_eq!(first.time, 1.5);
        assert_eq!(first.spin, 0.5 * (3.5 + 4.5));
        assert_eq!(first.spin_uncertainty, 1.0);
        // From the middle of window 2 (1.25 s), ln(0.1/1e-2)/2 later.
        assert_eq!(first.predicted_time, 1.25 + (0.1_f64 / 1e-2).ln() / 2.0);
        let second = &found[1];
        assert_eq!(
            (second.branch, second.last_window, second.windows_on),
            (1, 4, 2)
        );
        assert_eq!(second.next_branch, None);
        assert!(
            second.predicted_time.is_nan(),
            "a stable branch predicts none"
        );
        assert_eq!(second.regimes_on, vec![whirl]);
        // The jump is the last departure from a branch the state whirled on (compared by
        // identity: its NaN prediction is unequal to itself).
        assert!(departure_jump(&found, whirl).is_some_and(|d| std::ptr::eq(d, second)));
        assert_eq!(departure_jump(&found, SolutionRegime::Whip), None);
    }

    #[test]
    fn a_branch_followed_from_whirl_into_whip_is_left_as_a_jump_up() {
        let windows: Vec<(f64, f64)> = (0..4).map(|k| (k as f64, (k + 1) as f64)).collect();
        let (whirl, whip) = (SolutionRegime::Whirl, SolutionRegime::Whip);
        let checks = vec![
            Some(on(0, whirl, -1.0, 1e-3)),
            Some(on(0, whip, 5.0, 1e-2)),
            None,
            Some(on(1, whip, -1.0, 1e-3)),
        ];
        let found = departures(&windows, &[1.0, 2.0, 3.0, 4.0], &checks);
        assert_eq!(found.len(), 1);
        assert_eq!(
            (found[0].regime, found[0].regimes_on.clone()),
            (whip, vec![whirl, whip])
        );
        assert_eq!(departure_jump(&found, whirl), Some(&found[0]));
        assert_eq!(departure_jump(&found, whip), Some(&found[0]));
    }

    #[test]
    fn a_state_on_its_branch_to_the_end_has_not_departed() {
        let windows = [(0.0, 1.0), (1.0, 2.0)];
        let checks = vec![
            Some(on(0, SolutionRegime::Whip, -1.0, 1e-3)),
            Some(on(0, SolutionRegime::Whip, -1.0, 1e-3)),
        ];
        assert!(departures(&windows, &[1.0, 2.0], &checks).is_empty());
        assert!(departures(&windows, &[1.0, 2.0], &[None, None]).is_empty());
    }
}
