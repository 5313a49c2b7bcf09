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
//!
//! Each departure has a kind in the language of jumps (physics.md §4): `loss-of-contact`
//! when a contact of the first window off the branch is not in contact throughout it;
//! otherwise the end of the branch's stable segment that the state passed last on the
//! branch in its direction of travel (`fold`, `hopf (…)`, `branch-point (…)`,
//! `loss-of-contact`), or `none` when it passed none (it left a branch the steady
//! analysis calls stable there: a start transient, or a departure the branches do not
//! predict). A label change while the state stays on one branch is `continuous`.

use rub_steady::{BranchReport, SolutionRegime};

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
    /// Whether a contact of the first window off the branch is out of contact over part
    /// of it.
    pub loss_of_contact: bool,
    /// The kind (module text): `loss-of-contact`, a stable-segment end's name, or `none`;
    /// `none` until [`name_kinds`] names it.
    pub kind: String,
}

/// The departures along a track: `windows[k] = (start, end)` (s) of the window whose
/// mean spin is `mean_spins[k]` (rad/s), whose check is `checks[k]` (`None`: on no
/// branch) and every contact of which is in contact throughout iff `full_contact[k]`. A
/// state that never was on a branch departs from none; one still on its branch at the end
/// of the track has not departed.
pub fn departures(
    windows: &[(f64, f64)],
    mean_spins: &[f64],
    checks: &[Option<BranchCheck>],
    full_contact: &[bool],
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
            loss_of_contact: !full_contact.get(k + 1).copied().unwrap_or(true),
            kind: "none".into(),
        });
    }
    out
}

/// The jump of a transient by departure: the last departure from a branch the state was
/// on in `regime` (whirl for a run-up's jump-up, whip for a coast-down's jump-down). From
/// a branch it was on in that regime, because the state can follow a branch continuously
/// from whirl into whip before it leaves it; the last, because a state that leaves one
/// whirl branch for another (a symmetric whirl for its conical neighbour) has not yet
/// jumped. A jump-down leaves whip for whirl, so it is a departure of a state that is not
/// in whirl when it leaves (a branch followed from whip down into whirl and left at the
/// whirl window's lower end is left from whirl) and that stays in contact (a whip that
/// loses contact has not come back to whirl).
pub fn departure_jump(departures: &[Departure], regime: SolutionRegime) -> Option<&Departure> {
    departures.iter().rev().find(|d| {
        d.regimes_on.contains(&regime)
            && (regime != SolutionRegime::Whip
                || (d.regime != SolutionRegime::Whirl && !d.loss_of_contact))
    })
}

/// Names the kind (module text) of each departure of a track with mean spins `mean_spins`
/// (rad/s, the spins [`departures`] was given) against the stable segments of `report`;
/// `rising` for a run-up.
pub fn name_kinds(
    departures: &mut [Departure],
    report: &BranchReport,
    mean_spins: &[f64],
    rising: bool,
) {
    for d in departures.iter_mut() {
        if d.loss_of_contact {
            d.kind = "loss-of-contact".into();
            continue;
        }
        // The spins the state covered on the branch, widened by the departure's own
        // uncertainty (the crossing lies within it).
        let first = d.last_window + 1 - d.windows_on.max(1);
        let from = mean_spins.get(first).copied().unwrap_or(d.spin);
        let (lo, hi) = if rising {
            (from, d.spin + d.spin_uncertainty)
        } else {
            (d.spin - d.spin_uncertainty, from)
        };
        let ends = report
            .stable_segments
            .iter()
            .filter(|s| s.branch == d.branch)
            .map(|s| {
                if rising {
                    (s.spin_interval.1, s.ends.1)
                } else {
                    (s.spin_interval.0, s.ends.0)
                }
            })
            .filter(|(spin, _)| (lo..=hi).contains(spin));
        // The last end passed in the direction of travel.
        let passed = if rising {
            ends.max_by(|a, b| a.0.total_cmp(&b.0))
        } else {
            ends.min_by(|a, b| a.0.total_cmp(&b.0))
        };
        d.kind = passed.map_or_else(|| "none".into(), |(_, end)| end.name());
    }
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
        let found = departures(&windows, &spins, &checks, &[true; 7]);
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
        let found = departures(&windows, &[1.0, 2.0, 3.0, 4.0], &checks, &[true; 4]);
        assert_eq!(found.len(), 1);
        assert_eq!(
            (found[0].regime, found[0].regimes_on.clone()),
            (whip, vec![whirl, whip])
        );
        assert_eq!(departure_jump(&found, whirl), Some(&found[0]));
        assert_eq!(departure_jump(&found, whip), Some(&found[0]));
    }

    #[test]
    fn a_whip_followed_down_into_whirl_and_left_as_contact_is_lost_is_no_jump_down() {
        // A coast-down: whip, then whirl on the same branch (a continuous change), then
        // off it with a contact out of contact (the whirl window's lower end).
        let windows: Vec<(f64, f64)> = (0..4).map(|k| (k as f64, (k + 1) as f64)).collect();
        let (whirl, whip) = (SolutionRegime::Whirl, SolutionRegime::Whip);
        let checks = vec![
            Some(on(0, whip, -1.0, 1e-3)),
            Some(on(0, whirl, -1.0, 1e-3)),
            Some(on(0, whirl, -1.0, 1e-3)),
            None,
        ];
        let spins = [4.0, 3.0, 2.0, 1.0];
        let found = departures(&windows, &spins, &checks, &[true, true, true, false]);
        assert_eq!(found.len(), 1);
        assert!(found[0].loss_of_contact);
        assert_eq!(found[0].regimes_on, vec![whip, whirl]);
        assert_eq!(departure_jump(&found, whip), None);
        // The same branch left from whip in contact is the jump-down.
        let checks = vec![Some(on(0, whip, 5.0, 1e-2)), None];
        let found = departures(&windows[..2], &spins[..2], &checks, &[true; 2]);
        assert_eq!(departure_jump(&found, whip), Some(&found[0]));
        // Left from whip as contact is lost: no jump-down either.
        let found = departures(&windows[..2], &spins[..2], &checks, &[true, false]);
        assert_eq!(departure_jump(&found, whip), None);
    }

    #[test]
    fn a_state_on_its_branch_to_the_end_has_not_departed() {
        let windows = [(0.0, 1.0), (1.0, 2.0)];
        let checks = vec![
            Some(on(0, SolutionRegime::Whip, -1.0, 1e-3)),
            Some(on(0, SolutionRegime::Whip, -1.0, 1e-3)),
        ];
        assert!(departures(&windows, &[1.0, 2.0], &checks, &[true; 2]).is_empty());
        assert!(departures(&windows, &[1.0, 2.0], &[None, None], &[true; 2]).is_empty());
    }
}
