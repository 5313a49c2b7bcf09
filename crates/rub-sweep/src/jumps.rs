//! Jump detection on stepped sweeps (physics.md §4), on the system regime of each speed
//! ([`crate::SpeedResult::regime`]):
//!
//! * **jump-up**: in the up sweep (rising), the first step `k` with regime `Whirl` at
//!   speed `k − 1` and not `Whirl` at speed `k` (the regime leaves whirl);
//! * **jump-down**: in the down sweep (falling), the first step `k` with regime not
//!   `Whirl` at speed `k − 1` and `Whirl` at speed `k` (it re-enters whirl);
//! * each is reported as the bracketing pair (last whirl speed, first non-whirl speed)
//!   and its midpoint, which is the estimate: its error is at most half the step;
//! * **hysteresis** = jump-up midpoint − jump-down midpoint (rad/s); `Some(0.0)` is a valid
//!   answer, `None` when either jump was not seen (e.g. no whirl at all).
//!
//! The other edges a sweep crosses are reported too: rising into whirl, and falling out of
//! whirl (the lower edge of the whirl window seen from above). Pure functions of results.

use rub_dynamics::Regime;

use crate::plan::Direction;
use crate::run::SweepResult;

/// Where a sweep crosses the whirl boundary between two neighbouring speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpLocation {
    /// The speed in whirl on one side (rad/s).
    pub whirl_spin: f64,
    /// The neighbouring speed not in whirl (rad/s).
    pub non_whirl_spin: f64,
    /// The regime at `non_whirl_spin`.
    pub non_whirl_regime: Regime,
    /// `(whirl_spin + non_whirl_spin)/2` (rad/s): the estimate, within half a step.
    pub midpoint: f64,
    /// Index of the later of the two speeds in the sweep's own order.
    pub speed_idx: usize,
}

/// Every whirl boundary one sweep crosses, in its own speed order.
#[derive(Debug, Clone, PartialEq)]
pub struct WhirlCrossings {
    /// The sweep's direction.
    pub direction: Direction,
    /// Steps from not-whirl into whirl.
    pub entries: Vec<JumpLocation>,
    /// Steps from whirl out of whirl.
    pub exits: Vec<JumpLocation>,
    /// Lowest and highest speed classified as whirl (rad/s), if any.
    pub whirl_spin_range: Option<[f64; 2]>,
}

/// Jumps of a sweep pair (one grid point, up and down).
#[derive(Debug, Clone, PartialEq)]
pub struct JumpReport {
    /// Grid index.
    pub grid_idx: usize,
    /// The up sweep's first exit from whirl.
    pub jump_up: Option<JumpLocation>,
    /// The down sweep's first entry into whirl.
    pub jump_down: Option<JumpLocation>,
    /// `jump_up.midpoint − jump_down.midpoint` (rad/s).
    pub hysteresis: Option<f64>,
    /// The up sweep's first entry into whirl (rising from no contact or rub).
    pub up_entry: Option<JumpLocation>,
    /// The down sweep's first exit from whirl after `jump_down` (the lower edge of the
    /// whirl window, falling).
    pub down_exit: Option<JumpLocation>,
    /// All crossings of the up sweep.
    pub up: Option<WhirlCrossings>,
    /// All crossings of the down sweep.
    pub down: Option<WhirlCrossings>,
}

/// The whirl crossings of one sweep's completed speeds.
pub fn whirl_crossings(result: &SweepResult) -> WhirlCrossings {
    let spins: Vec<f64> = result.speeds.iter().map(|s| s.spin).collect();
    let regimes: Vec<Regime> = result.speeds.iter().map(|s| s.regime).collect();
    crossings(result.direction, &spins, &regimes)
}

/// The whirl crossings of a sequence of `(spin, regime)` in sweep order: the form a
/// stored record has (files, resumed runs, merged shards use it).
pub fn crossings(direction: Direction, spins: &[f64], regimes: &[Regime]) -> WhirlCrossings {
    let mut crossings = WhirlCrossings {
        direction,
        entries: Vec::new(),
        exits: Vec::new(),
        whirl_spin_range: None,
    };
    let n = spins.len().min(regimes.len());
    for speed_idx in 1..n {
        let was = regimes[speed_idx - 1] == Regime::Whirl;
        let is = regimes[speed_idx] == Regime::Whirl;
        if was != is {
            let (whirl, other) = if was {
                (speed_idx - 1, speed_idx)
            } else {
                (speed_idx, speed_idx - 1)
            };
            let location = JumpLocation {
                whirl_spin: spins[whirl],
                non_whirl_spin: spins[other],
                non_whirl_regime: regimes[other],
                midpoint: 0.5 * (spins[whirl] + spins[other]),
                speed_idx,
            };
            if was {
                crossings.exits.push(location);
            } else {
                crossings.entries.push(location);
            }
        }
    }
    for (spin, _) in spins
        .iter()
        .zip(regimes)
        .take(n)
        .filter(|(_, r)| **r == Regime::Whirl)
    {
        let range = crossings.whirl_spin_range.get_or_insert([*spin, *spin]);
        range[0] = range[0].min(*spin);
        range[1] = range[1].max(*spin);
    }
    crossings
}

/// The jumps of a grid point from its up and down sweeps (either may be missing).
pub fn jump_report(
    grid_idx: usize,
    up: Option<&SweepResult>,
    down: Option<&SweepResult>,
) -> JumpReport {
    jump_report_from_crossings(grid_idx, up.map(whirl_crossings), down.map(whirl_crossings))
}

/// The jumps of a grid point from the crossings of its up and down sweeps.
pub fn jump_report_from_crossings(
    grid_idx: usize,
    up: Option<WhirlCrossings>,
    down: Option<WhirlCrossings>,
) -> JumpReport {
    let jump_up = up.as_ref().and_then(|c| c.exits.first().copied());
    let up_entry = up.as_ref().and_then(|c| c.entries.first().copied());
    let jump_down = down.as_ref().and_then(|c| c.entries.first().copied());
    let down_exit = down.as_ref().and_then(|c| {
        c.exits
            .iter()
            .find(|exit| jump_down.is_none_or(|entry| exit.speed_idx > entry.speed_idx))
            .copied()
    });
    let hysteresis = match (jump_up, jump_down) {
        (Some(rising), Some(falling)) => Some(rising.midpoint - falling.midpoint),
        _ => None,
    };
    JumpReport {
        grid_idx,
        jump_up,
        jump_down,
        hysteresis,
        up_entry,
        down_exit,
        up,
        down,
    }
}

/// One report per grid point present in `results`, by increasing grid index.
pub fn jump_reports(results: &[SweepResult]) -> Vec<JumpReport> {
    let mut grid_indices: Vec<usize> = results.iter().map(|r| r.grid_idx).collect();
    grid_indices.sort_unstable();
    grid_indices.dedup();
    grid_indices
        .into_iter()
        .map(|grid_idx| {
            let find = |direction| {
                results
                    .iter()
                    .find(|r| r.grid_idx == grid_idx && r.direction == direction)
            };
            jump_report(grid_idx, find(Direction::Up), find(Direction::Down))
        })
        .collect()
}

/// The largest step of the settled orbit's size along one sweep: where a forced
/// (unbalance) response jumps, which need not cross the whirl boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmplitudeStep {
    /// The speed before the step, in the sweep's order (rad/s).
    pub from_spin: f64,
    /// The speed after it (rad/s).
    pub to_spin: f64,
    /// `(from_spin + to_spin)/2` (rad/s): the estimate, within half a step.
    pub midpoint: f64,
    /// The change `(a_to − a_from)/max(a_from, a_to)` of the contact whose mean `|d|`
    /// changes most (dimensionless, in (−1, 1]).
    pub relative_change: f64,
    /// Index of the later of the two speeds in the sweep's own order.
    pub speed_idx: usize,
}

/// The step between neighbouring speeds (sweep order) over which the mean contact
/// amplitude `|d|` changes most, relative to the larger of the two (over the contacts,
/// `amplitudes[contact][speed]`); `None` with fewer than two speeds or no amplitude.
/// A step with a non-finite amplitude at either end, or zero at both, is left out.
pub fn largest_amplitude_step(spins: &[f64], amplitudes: &[Vec<f64>]) -> Option<AmplitudeStep> {
    let mut best: Option<AmplitudeStep> = None;
    for speed_idx in 1..spins.len() {
        for contact in amplitudes {
            let (Some(a), Some(b)) = (contact.get(speed_idx - 1), contact.get(speed_idx)) else {
                continue;
            };
            let larger = a.max(*b);
            if !(a.is_finite() && b.is_finite() && larger > 0.0) {
                continue;
            }
            let change = (b - a) / larger;
            if best.is_none_or(|s| change.abs() > s.relative_change.abs()) {
                best = Some(AmplitudeStep {
                    from_spin: spins[speed_idx - 1],
                    to_spin: spins[speed_idx],
                    midpoint: 0.5 * (spins[speed_idx - 1] + spins[speed_idx]),
                    relative_change: change,
                    speed_idx,
                });
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ten speeds 1.0, 1.1, …, 1.9 and an amplitude rising smoothly by 2 % a step with
    /// one step by a factor 3 after speed index `at` (none when `at` is past the
    /// end; rising when `up`, else the mirror image: the same curve read from the last
    /// speed to the first).
    fn curve(at: usize, up: bool) -> (Vec<f64>, Vec<f64>) {
        let spins: Vec<f64> = (0..10).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut amplitude = vec![0.1];
        for i in 1..10 {
            let factor = if i == at.saturating_add(1) { 3.0 } else { 1.02 };
            amplitude.push(amplitude[i - 1] * factor);
        }
        if !up {
            amplitude.reverse();
        }
        (spins, amplitude)
    }

    #[test]
    fn the_clear_step_is_found_in_both_directions() {
        // Rising: the step from index 4 to 5, change (3a − a)/3a = 2/3; the smooth
        // steps change by 0.02/1.02 ≈ 0.0196.
        let (spins, amplitude) = curve(4, true);
        let step = largest_amplitude_step(&spins, &[amplitude]).unwrap();
        assert_eq!(step.speed_idx, 5);
        assert_eq!((step.from_spin, step.to_spin), (spins[4], spins[5]));
        assert_eq!(step.midpoint, 0.5 * (spins[4] + spins[5]));
        assert!((step.relative_change - 2.0 / 3.0).abs() < 1e-12);
        // Falling (reversed): the factor-3 step sits between indices 4 and 5 again
        // (9 − 5 = 4), now a drop of −2/3.
        let (spins, amplitude) = curve(4, false);
        let step = largest_amplitude_step(&spins, &[amplitude]).unwrap();
        assert_eq!(step.speed_idx, 5);
        assert!((step.relative_change + 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn the_contact_with_the_largest_step_wins() {
        let (spins, smooth) = curve(usize::MAX, true);
        assert!(
            largest_amplitude_step(&spins, std::slice::from_ref(&smooth)).is_some_and(|s| (s
                .relative_change
                - 0.02 / 1.02)
                .abs()
                < 1e-12)
        );
        let (_, stepped) = curve(6, false);
        let step = largest_amplitude_step(&spins, &[smooth, stepped]).unwrap();
        // Reversed, the step after index 6 falls between indices 2 and 3.
        assert_eq!(step.speed_idx, 3);
        assert!((step.relative_change + 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn fewer_than_two_speeds_have_no_step() {
        assert_eq!(largest_amplitude_step(&[], &[]), None);
        assert_eq!(largest_amplitude_step(&[1.0], &[vec![0.3]]), None);
        assert_eq!(largest_amplitude_step(&[1.0, 1.1], &[]), None);
        assert_eq!(largest_amplitude_step(&[1.0, 1.1], &[vec![0.0, 0.0]]), None);
    }

    #[test]
    fn steps_with_a_nan_amplitude_are_left_out() {
        let (spins, mut amplitude) = curve(6, true);
        // A NaN at the first speed (the first step looked at) and one at index 3: the
        // four steps touching them are skipped, the clear step still wins.
        amplitude[0] = f64::NAN;
        amplitude[3] = f64::NAN;
        let step = largest_amplitude_step(&spins, &[amplitude]).unwrap();
        assert_eq!(step.speed_idx, 7);
        assert!((step.relative_change - 2.0 / 3.0).abs() < 1e-12);
        // NaN on the clear step itself: the largest of the smooth ones remains, finite.
        let (spins, mut amplitude) = curve(6, true);
        amplitude[7] = f64::NAN;
        let step = largest_amplitude_step(&spins, &[amplitude]).unwrap();
        assert!(step.relative_change.is_finite());
        assert!(step.speed_idx != 7 && step.speed_idx != 8);
        // Nothing but NaN: no step.
        let nan = vec![f64::NAN; spins.len()];
        assert_eq!(largest_amplitude_step(&spins, &[nan]), None);
    }
}
