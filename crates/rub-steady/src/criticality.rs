//! Sub- or supercritical Hopf points of circular branches, decided by the relative
//! periodic orbits born there ([`crate::relative`]; docs/analytic.md, "Predictions" and
//! "The modulated whip").
//!
//! At a Hopf point of a rotating-frame equilibrium the modulated orbits of small amplitude
//! `ε` exist on one side of `Ω_H` only, at `Ω − Ω_H ∝ ε²`, and their stability is fixed by
//! that side: on the side where the circular orbit is unstable they are stable
//! (supercritical: the circular orbit turns continuously into a modulated one, no jump), on
//! the side where it is stable they are unstable (subcritical: the motion jumps). The
//! decision here solves three of them, at `ε₀`, `2ε₀` and `3ε₀`, and reads both facts:
//!
//! 1. the Hopf point is bisected on the crossing pair's real part between the two branch
//!    points around it ([`find_hopf`], 1e-12 relative in spin), which gives `Ω_H`, the
//!    pair `iν`, its eigenvector and `dσ/dΩ` (the side on which the circular orbit is
//!    unstable);
//! 2. the relative orbit of amplitude `ε` is solved by Newton on the amplitude problem
//!    ([`AmplitudeProblem`]: the spin an unknown) from its first-order start, for
//!    `ε = ε₀`, `2ε₀`, `3ε₀`, `ε₀ = 10⁻² v_ε/(νL)` (the modulation's slip velocity `ενL` a
//!    hundredth of the friction's slip band, the smallest `v_ε` of the contacts; `L` the
//!    least clearance), at most `10⁻⁵`;
//! 3. their spins must follow the square-root law of a Hopf point, `Ω(ε) = Ω* + cε²`:
//!    `(Ω(3ε₀) − Ω(ε₀))/(Ω(2ε₀) − Ω(ε₀)) ∈ [2, 3.5]` (8/3 to leading order), or the orbits
//!    are not the Hopf point's family at resolved amplitude. Differences, because the
//!    discrete map's own Hopf point `Ω*` lies off `Ω_H` by the SDIRK error;
//! 4. supercritical when the orbits lie on the unstable side (`c` of the sign of `dσ/dΩ`)
//!    and all are stable (every multiplier, the time shift and rotation deflated, inside
//!    the unit circle); subcritical when they lie on the stable side and all are
//!    unstable; any other outcome is undecided, with the reason.
//!
//! Cost: the bisection (about 40 steady solves and eigenvalue problems of the circular
//! orbit) and three shooting solves, each a few Newton iterations (at most 8 when it
//! does not converge) of one period in [`STEPS_PER_PERIOD`] SDIRK steps with the monodromy
//! (`dim` variational columns), and one multiplier problem per orbit.
//!
//! Units SI; the sign convention is physics.md §1's.

use crate::branches::Criticality;
use crate::continuation::newton_within;
use crate::model::SteadyModel;
use crate::relative::{find_hopf, AmplitudeProblem, HopfPoint, RelativeModel, RelativeOrbit};
use crate::solution::SteadySolution;

/// Fraction of the slip band `v_ε` that the first amplitude's modulation velocity `ενL`
/// takes: the orbit stays in the band's linear part, where the first-order start is
/// accurate to `O(ε²)` (docs/analytic.md: at `ενC ≈ 5 v_ε` Newton does not converge, at
/// `2 × 10⁻² v_ε` the start is `4 × 10⁻⁹` off).
const SLIP_FRACTION: f64 = 1e-2;

/// SDIRK steps per modulation period of the decision's shooting: an eighth of the
/// periodic orbits' default 2000. The decision needs the orbits' side and stability, not
/// their digits: the discrete map's Hopf point moves off `Ω_H` by the `O((νh)⁴)` error
/// (on black-case-a by −8.6e-11 rad/s at 500 steps, as large as the first orbit's
/// offset, and by −1.86e-9 rad/s at 250), which the differences of [`decide`] cancel.
const STEPS_PER_PERIOD: usize = 250;

/// The largest first amplitude (in least clearances).
const LARGEST_AMPLITUDE: f64 = 1e-5;

/// Bounds of `(Ω(3ε₀) − Ω(ε₀))/(Ω(2ε₀) − Ω(ε₀))`: `(9 − 1)/(4 − 1) = 8/3` for a Hopf
/// point, up to the `O(ε²)` correction of `Ω − Ω_H ∝ ε²`.
const RATIO_BOUNDS: (f64, f64) = (2.0, 3.5);

/// Newton iterations per orbit: the first-order start is `O(ε²)` off, so a converging
/// solve takes a handful; a start that does not converge costs no more than this.
const NEWTON_ITERATIONS: usize = 8;

/// The criticality of one Hopf point and how it was decided, or why not.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfVerdict {
    /// Supercritical, subcritical or undecided.
    pub criticality: Criticality,
    /// The bisected Hopf spin `Ω_H` (rad/s), when the bisection converged.
    pub spin: Option<f64>,
    /// The evidence (amplitudes, offsets, stability) or the reason it is undecided.
    pub note: String,
}

impl HopfVerdict {
    fn undecided(spin: Option<f64>, note: String) -> Self {
        Self {
            criticality: Criticality::Undecided,
            spin,
            note,
        }
    }
}

/// The criticality of the Hopf point between the consecutive branch points `stable` (on
/// the side where the circular orbit is stable: every complex pair damped) and `beyond`
/// (where the pair has crossed), on `model` (module doc).
pub fn hopf_criticality(
    model: &SteadyModel,
    stable: &SteadySolution,
    beyond: &SteadySolution,
) -> HopfVerdict {
    let mut circular = model.clone();
    let step = beyond.spin - stable.spin;
    if step == 0.0 {
        return HopfVerdict::undecided(
            None,
            "not decided: the two points around the Hopf point have the same spin".into(),
        );
    }
    let hopf = match find_hopf(&mut circular, stable, step, beyond.spin) {
        Ok(hopf) => hopf,
        Err(error) => {
            return HopfVerdict::undecided(
                None,
                format!("not decided: the Hopf point was not bisected ({error})"),
            )
        }
    };
    let spin_h = hopf.circular.spin;
    let first = first_amplitude(&mut circular, &hopf);
    let mut relative = match RelativeModel::new(&circular, STEPS_PER_PERIOD) {
        Ok(relative) => relative,
        Err(error) => {
            return HopfVerdict::undecided(Some(spin_h), format!("not decided: {error}"));
        }
    };
    let n = circular.n_coordinates();
    let rate = hopf
        .circular
        .precession
        .abs()
        .max(hopf.eigenvalue.im)
        .max(1.0);
    let mut problem = AmplitudeProblem::new(&mut relative, &hopf);
    let mut orbits: Vec<RelativeOrbit> = Vec::new();
    for amplitude in [first, 2.0 * first, 3.0 * first] {
        let start = problem.start(&hopf, amplitude);
        let solved = solve_scaled(&mut problem, &start, amplitude, n, rate)
            .and_then(|unknowns| problem.orbit(&unknowns));
        match solved {
            Ok(orbit) => orbits.push(orbit),
            Err(error) => {
                return HopfVerdict::undecided(
                    Some(spin_h),
                    format!(
                        "not decided: the relative periodic orbit of amplitude {amplitude:.2e} \
                         did not converge ({error})"
                    ),
                )
            }
        }
    }
    decide(&hopf, first, &orbits)
}

/// Newton on `problem` at `amplitude` from `start` (sections through the start), with the
/// velocities `q̇` (state entries `n..2n`) scaled by `rate` (rad/s) times the length
/// scale: the velocity of an orbit precessing at `ω` is `ωL`, and a step measured against
/// `L` alone would ask a fast rotor's velocities for more digits than a double holds.
fn solve_scaled(
    problem: &mut AmplitudeProblem<'_>,
    start: &[f64],
    amplitude: f64,
    n: usize,
    rate: f64,
) -> crate::error::Result<Vec<f64>> {
    let dim = problem.model.state_dimension();
    let (period, rotation, spin) = (start[dim], start[dim + 1], start[dim + 2]);
    problem
        .model
        .set_reference(&start[..dim], period, rotation, spin)?;
    let mut settings = problem.settings(start);
    for scale in &mut settings.unknown_scales[n..2 * n] {
        *scale *= rate;
    }
    newton_within(problem, start, amplitude, &settings, NEWTON_ITERATIONS)
}

/// `ε₀` of the module doc at the Hopf point.
fn first_amplitude(model: &mut SteadyModel, hopf: &HopfPoint) -> f64 {
    let slip = model
        .slip_scales(hopf.circular.spin)
        .ok()
        .and_then(|scales| scales.into_iter().flatten().reduce(f64::min));
    let length = model.length_scale();
    let frequency = hopf.eigenvalue.im;
    match slip {
        Some(slip) if slip > 0.0 && frequency > 0.0 && length > 0.0 => {
            (SLIP_FRACTION * slip / (frequency * length)).min(LARGEST_AMPLITUDE)
        }
        _ => LARGEST_AMPLITUDE,
    }
}

/// The verdict of the orbits of `hopf` at amplitudes `ε₀`, `2ε₀` and `3ε₀`. The side is
/// read from the differences of their spins, `Ω(kε₀) − Ω(ε₀) = c(k² − 1)ε₀²`, which the
/// offset of the discrete map's own Hopf point from `Ω_H` (the SDIRK error) cancels out of.
fn decide(hopf: &HopfPoint, first: f64, orbits: &[RelativeOrbit]) -> HopfVerdict {
    let spin_h = hopf.circular.spin;
    let offsets: Vec<f64> = orbits.iter().map(|o| o.spin - spin_h).collect();
    let (d2, d3) = (offsets[1] - offsets[0], offsets[2] - offsets[0]);
    let unstable_above = hopf.growth_slope > 0.0;
    let side = |above: bool| if above { "above" } else { "below" };
    let stability: Vec<String> = orbits
        .iter()
        .map(|orbit| {
            format!(
                "{} (|μ| = {:.6})",
                if orbit.stability.is_stable() {
                    "stable"
                } else {
                    "unstable"
                },
                orbit.stability.least_stable.norm()
            )
        })
        .collect();
    let evidence = format!(
        "Ω_H = {spin_h:.10} rad/s (the circular orbit unstable {} it, dσ/dΩ = {:.3e}); \
         relative periodic orbits of amplitude {first:.2e}, {:.2e}, {:.2e} at Ω − Ω_H = \
         {:.3e}, {:.3e}, {:.3e} rad/s, {}",
        side(unstable_above),
        hopf.growth_slope,
        2.0 * first,
        3.0 * first,
        offsets[0],
        offsets[1],
        offsets[2],
        stability.join(", "),
    );
    let ratio = d3 / d2;
    if !(ratio >= RATIO_BOUNDS.0 && ratio <= RATIO_BOUNDS.1) {
        return HopfVerdict::undecided(
            Some(spin_h),
            format!(
                "not decided: the orbits' spins do not follow the square-root law of a Hopf \
                 point (difference ratio {ratio:.3}, 8/3 expected); {evidence}"
            ),
        );
    }
    let orbits_above = d2 > 0.0;
    let stable = orbits.iter().all(|o| o.stability.is_stable());
    let unstable = orbits.iter().all(|o| !o.stability.is_stable());
    let criticality = if orbits_above == unstable_above && stable {
        Criticality::Supercritical
    } else if orbits_above != unstable_above && unstable {
        Criticality::Subcritical
    } else {
        return HopfVerdict::undecided(
            Some(spin_h),
            format!(
                "not decided: the orbits' side and stability disagree (supercritical needs \
                 stable orbits on the unstable side, subcritical unstable ones on the stable \
                 side); {evidence}"
            ),
        );
    };
    HopfVerdict {
        criticality,
        spin: Some(spin_h),
        note: evidence,
    }
}
