//! One steady solution of the compliant model: its start from the rigid (or linearly
//! compliant) solution of the analytic solver, its Newton solve in the rotating frame,
//! and what it looks like at the contacts.
//!
//! Start: with the analytic contact forces `f_j = (−N_j + iF_j)e^{iφ_j}` at `ω = −W`, the
//! complex coordinates are `q = Z(ω, Ω)⁻¹ Bᵀ f` (physics.md §2.2) and the state is the
//! circular motion `q e^{iωt}` at `t = 0` (`RealForm::physical_state`). The analytic model
//! uses the linear contact spring `k_c = k` for a linear normal law; for `N = kδⁿ`, `n ≠ 1`,
//! the secant stiffness `k δ^{n−1}` at the analytic penetration (three fixed-point passes),
//! so that the start is pressed in and Newton sees a live contact.

use nalgebra::DMatrix;
use num_complex::Complex64;
use rub_analytic::{ContactForces, RubModel, SpinRule};
use rub_dynamics::ContactLaw;
use rub_model::system::CoordinatePair;
use rub_model::System;

use crate::continuation::{newton, ContinuationSettings};
use crate::error::{Result, SteadyError};
use crate::model::SteadyModel;

/// Whether a contact rolls or slips in a steady solution: the simulation's rule
/// (physics.md §4, [`rub_dynamics::rolling_slip_scales`] and
/// [`rub_dynamics::ROLLING_CONE_MARGIN`]), so that predicted and simulated regime
/// boundaries are the same definition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactRegime {
    /// Utilisation `|F_t|/(μN) ≤ 1 − ε` (`ε` = 0.02) and, for a regularised law,
    /// `|v| ≤ atanh(1 − ε) v_ε ≈ 2.30 v_ε`: whirl.
    Rolling,
    /// Otherwise, with forward slip: whip.
    Slipping,
    /// Otherwise, with backward slip.
    BackwardSlip,
}

/// How far a contact is from slipping by the rule of [`ContactRegime`]: the larger of
/// `u − (1 − ε)` and `|v|/v_ε − atanh(1 − ε)` (the second only for a regularised law,
/// `slip_scale = Some(v_ε)`); the contact rolls iff this is `≤ 0`. Continuous in the
/// solution, so a label change between two branch points can be bisected on it.
pub fn slip_margin(utilisation: f64, slip_velocity: f64, slip_scale: Option<f64>) -> f64 {
    let cone = utilisation - (1.0 - rub_dynamics::ROLLING_CONE_MARGIN);
    match slip_scale {
        Some(scale) => cone.max(slip_velocity.abs() / scale - rub_dynamics::rolling_slip_scales()),
        None => cone,
    }
}

/// A steady solution at one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyContact {
    /// `|d_j|/C_j` (dimensionless).
    pub displacement_ratio: f64,
    /// Phase of `d_j` (rad, fixed frame at `t = 0`; 0 at contact 1).
    pub phase: f64,
    /// `N_j` (N).
    pub normal_force: f64,
    /// `F_t` along `i u` (N).
    pub friction_force: f64,
    /// Slip `v = ω|d| + ΩR` (m/s).
    pub slip_velocity: f64,
    /// `|F_t|/(μ N)` (dimensionless).
    pub utilisation: f64,
    /// Rolling or slipping.
    pub regime: ContactRegime,
}

/// Regime of a whole steady solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolutionRegime {
    /// Every contact rolls.
    Whirl,
    /// Every contact slips forward.
    Whip,
    /// Some roll, some slip.
    Mixed,
}

impl SolutionRegime {
    /// Lower-case name for output.
    pub fn name(&self) -> &'static str {
        match self {
            SolutionRegime::Whirl => "whirl",
            SolutionRegime::Whip => "whip",
            SolutionRegime::Mixed => "mixed",
        }
    }
}

/// A steady circular solution of the compliant model.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadySolution {
    /// Spin `Ω` (rad/s).
    pub spin: f64,
    /// Precession `ω` (rad/s, signed; whirl and whip are backward, `ω < 0`).
    pub precession: f64,
    /// The integrator's state `[q, q̇, z]` at `t = 0` (contact 1 along +x).
    pub state: Vec<f64>,
    /// Per contact.
    pub contacts: Vec<SteadyContact>,
}

impl SteadySolution {
    /// Whirl, whip or mixed.
    pub fn regime(&self) -> SolutionRegime {
        let slipping = self
            .contacts
            .iter()
            .filter(|c| c.regime == ContactRegime::Slipping)
            .count();
        match slipping {
            0 if self
                .contacts
                .iter()
                .all(|c| c.regime == ContactRegime::Rolling) =>
            {
                SolutionRegime::Whirl
            }
            s if s == self.contacts.len() => SolutionRegime::Whip,
            _ => SolutionRegime::Mixed,
        }
    }
}

/// The analytic model matching the integrator's normal law: linear spring `k` for `n = 1`,
/// else the secant stiffness at penetration `delta_guess` (m).
fn analytic_model(system: &System, law: &ContactLaw, delta_guess: f64) -> Result<RubModel> {
    let normal = law.normal();
    let stiffness = if normal.exponent == 1.0 {
        normal.stiffness
    } else {
        normal.stiffness * delta_guess.powf(normal.exponent - 1.0)
    };
    Ok(RubModel::new(
        system,
        rub_analytic::ContactLaw::Linear { stiffness },
    )?)
}

/// The analytic model for `system` with the integrator's law of contact 1, its secant
/// stiffness refined at the penetration of forces found by `solve`. For `n ≠ 1` the first
/// penetration guess is `1e-3 C`, then `1e-2 C`, `1e-1 C`, `1e-4 C`, `1e-5 C`: a guess far
/// from the real penetration gives a secant spring so soft or stiff against the structure
/// that the analytic solve fails (for `N = kδ²` on black-case-a, `1e-3 C` gives 0.4 N/m
/// against a 4 N/m rotor and a rolling fixed point at `|d| = 0`); the first guess whose
/// three passes succeed is kept, else the last error is returned.
pub fn matched_analytic_model<F>(system: &System, law: &ContactLaw, solve: F) -> Result<RubModel>
where
    F: Fn(&RubModel) -> Result<Option<ContactForces>>,
{
    let clearance = system.contacts()[0].clearance;
    if law.normal().exponent == 1.0 {
        return analytic_model(system, law, 1e-3 * clearance);
    }
    let mut last_error = None;
    for guess in [1e-3, 1e-2, 1e-1, 1e-4, 1e-5] {
        let attempt = (|| -> Result<RubModel> {
            let mut delta = guess * clearance;
            let mut model = analytic_model(system, law, delta)?;
            for _ in 0..3 {
                let Some(forces) = solve(&model)? else { break };
                let normal = forces.normal_force[0];
                if !(normal.is_finite() && normal > 0.0) {
                    return Err(SteadyError::OutOfRange {
                        name: "analytic normal force of the secant start".into(),
                        value: normal,
                        requirement: "must be finite and > 0".into(),
                    });
                }
                delta = (normal / law.normal().stiffness).powf(1.0 / law.normal().exponent);
                model = analytic_model(system, law, delta)?;
            }
            Ok(model)
        })();
        match attempt {
            Ok(model) => return Ok(model),
            Err(error) => last_error = Some(error),
        }
    }
    Err(last_error.expect("at least one guess"))
}

/// The state `[q, q̇, 0]` of the circular orbit with contact forces `forces` at spin `Ω`.
pub fn orbit_state(
    analytic: &RubModel,
    steady: &SteadyModel,
    forces: &ContactForces,
    spin: f64,
) -> Result<Vec<f64>> {
    let n_real = steady.n_coordinates();
    let state = circular_state(
        analytic,
        steady.pairs(),
        steady.state_dimension(),
        forces,
        spin,
    )?;
    // Contact 1 along +x (the phase condition).
    let [dx, dy] = steady.contact_displacement(0, &state[..n_real]);
    Ok(steady.rotate(&state, -dy.atan2(dx)))
}

/// The real state `[q, q̇, 0…]` (length `dimension`, coordinates placed by `pairs`) of the
/// circular motion `q e^{iωt}` at `t = 0`, `q = Z(ω, Ω)⁻¹ Bᵀ f`, for the contact forces
/// `forces` of `analytic` at spin `Ω` (rad/s).
pub(crate) fn circular_state(
    analytic: &RubModel,
    pairs: &[CoordinatePair],
    dimension: usize,
    forces: &ContactForces,
    spin: f64,
) -> Result<Vec<f64>> {
    let form = analytic.form();
    let precession = -forces.backward_precession;
    let dynamic = form.dynamic_stiffness(precession, spin);
    let map = form.relative_contact_map();
    let n = form.n_dofs();
    let generalised = DMatrix::from_fn(n, 1, |row, _| {
        (0..map.nrows())
            .map(|contact| {
                Complex64::new(
                    -forces.normal_force[contact],
                    forces.friction_force[contact],
                ) * Complex64::from_polar(1.0, forces.phases[contact])
                    * map[(contact, row)]
            })
            .sum::<Complex64>()
    });
    let coordinates = dynamic
        .lu()
        .solve(&generalised)
        .ok_or(SteadyError::Singular {
            what: "dynamic stiffness of the start".into(),
            spin,
        })?;
    let mut state = vec![0.0; dimension];
    let n_real = 2 * pairs.len();
    for (pair, value) in pairs.iter().zip(coordinates.iter()) {
        let rate = Complex64::new(0.0, precession) * value;
        state[pair.x_plane] = value.re;
        state[pair.y_plane] = pair.y_sign * value.im;
        state[n_real + pair.x_plane] = rate.re;
        state[n_real + pair.y_plane] = pair.y_sign * rate.im;
    }
    Ok(state)
}

/// Newton settings scaled to a start `(y₀, ω)` at spin `Ω`: each coordinate pair by its
/// complex magnitude (floor `1e-2` of the largest, so a coordinate that vanishes on the
/// orbit, e.g. the tilt of a cylindrical whirl, is not scaled by its rounding noise), velocities by `|ω|` times that, `ω`
/// by `|ω|`, the spin by `|Ω|`.
pub fn scaled_settings(
    steady: &SteadyModel,
    state: &[f64],
    precession: f64,
    spin: f64,
) -> ContinuationSettings {
    let dim = steady.state_dimension();
    let mut scales = vec![1.0; dim + 1];
    let rate = precession.abs().max(f64::MIN_POSITIVE);
    orbit_scales(
        &mut scales,
        steady.pairs(),
        steady.n_coordinates(),
        state,
        steady.length_scale(),
        rate,
    );
    scales[dim] = rate;
    orbit_settings(scales, spin)
}

/// Writes the scales of `[q, v]` (`q` at `0..n`, `v` at `n..2n`) of a circular orbit whose
/// coordinates `state` starts with `q`: each coordinate pair by its complex magnitude,
/// floored at `1e-2` of the largest (itself at least `length`), the velocities by `rate`
/// times that.
pub(crate) fn orbit_scales(
    scales: &mut [f64],
    pairs: &[CoordinatePair],
    n: usize,
    state: &[f64],
    length: f64,
    rate: f64,
) {
    let magnitudes: Vec<f64> = pairs
        .iter()
        .map(|pair| state[pair.x_plane].hypot(state[pair.y_plane]))
        .collect();
    let largest = magnitudes.iter().fold(length, |a, b| a.max(*b));
    for (pair, magnitude) in pairs.iter().zip(&magnitudes) {
        let scale = magnitude.max(1e-2 * largest);
        for idx in [pair.x_plane, pair.y_plane] {
            scales[idx] = scale;
            scales[n + idx] = scale * rate;
        }
    }
}

/// The continuation settings of a steady branch with the unknowns scaled by
/// `unknown_scales` and the spin by `|Ω|`.
pub(crate) fn orbit_settings(unknown_scales: Vec<f64>, spin: f64) -> ContinuationSettings {
    ContinuationSettings {
        unknown_scales,
        parameter_scale: spin.abs().max(f64::MIN_POSITIVE),
        parameter_range: (f64::NEG_INFINITY, f64::INFINITY),
        initial_step: 0.01,
        min_step: 1e-9,
        max_step: 0.05,
        max_points: 4000,
        // Scaled Newton steps of 1e-11 leave the solution at ~1e-11 of its size: two
        // decades below the 1e-9 agreement the tests ask of it.
        tolerance: 1e-11,
        max_iterations: 8,
        max_turn: 0.2,
    }
}

/// Solves the steady solution at spin `Ω` from the guess `(state, ω)`.
pub fn solve_steady(
    steady: &mut SteadyModel,
    state: &[f64],
    precession: f64,
    spin: f64,
) -> Result<SteadySolution> {
    let settings = scaled_settings(steady, state, precession, spin);
    let mut unknowns = state.to_vec();
    unknowns.push(precession);
    let solved = newton(steady, &unknowns, spin, &settings)?;
    describe(
        steady,
        &solved[..solved.len() - 1],
        solved[solved.len() - 1],
        spin,
    )
}

/// The contact description of a converged `(y₀, ω)` at spin `Ω`.
pub fn describe(
    steady: &mut SteadyModel,
    state: &[f64],
    precession: f64,
    spin: f64,
) -> Result<SteadySolution> {
    let states = steady.contact_states(state, spin)?;
    let slip_scales = steady.slip_scales(spin)?;
    let contacts = states
        .iter()
        .enumerate()
        .map(|(idx, contact)| {
            let mu_n = steady.friction_coefficients()[idx] * contact.normal_force;
            let utilisation = if mu_n > 0.0 {
                contact.friction_force.abs() / mu_n
            } else {
                0.0
            };
            let slipping = slip_margin(utilisation, contact.slip_velocity, slip_scales[idx]) > 0.0;
            let regime = match (slipping, contact.slip_velocity > 0.0) {
                (false, _) => ContactRegime::Rolling,
                (true, true) => ContactRegime::Slipping,
                (true, false) => ContactRegime::BackwardSlip,
            };
            SteadyContact {
                displacement_ratio: contact.displacement.norm() / steady.clearances()[idx],
                phase: contact.displacement.arg(),
                normal_force: contact.normal_force,
                friction_force: contact.friction_force,
                slip_velocity: contact.slip_velocity,
                utilisation,
                regime,
            }
        })
        .collect();
    Ok(SteadySolution {
        spin,
        precession,
        state: state.to_vec(),
        contacts,
    })
}

/// Rolling forces of the analytic model at spin `Ω` with phases `φ` (rad): the backward
/// precession `W` with `W|d_1| = ΩR_1` (fixed point in `|d_1|`, exact for rigid contact).
/// Where the fixed-point iteration fails (a contact spring soft against the structure
/// makes it diverge, down to `|d_1| = 0` and `W = ∞`), the same equation is solved by a
/// bracketed root search ([`rolling_forces_bracketed`]).
pub fn rolling_forces(model: &RubModel, spin: f64, phases: &[f64]) -> Result<ContactForces> {
    match rolling_fixed_point(model, spin, phases) {
        Ok(forces) => Ok(forces),
        Err(error) => rolling_forces_bracketed(model, spin, phases).map_err(|_| error),
    }
}

/// The fixed-point iteration of [`rolling_forces`]: at most 50 passes, stopped when
/// `|d_1|` changes by at most `1e-15 C_1`; an error where a pass fails or `|d_1|` is not
/// positive and finite.
fn rolling_fixed_point(model: &RubModel, spin: f64, phases: &[f64]) -> Result<ContactForces> {
    let contact = &model.contacts()[0];
    let mut workspace = model.workspace();
    let mut displacement = contact.clearance;
    let mut forces = None;
    for _ in 0..50 {
        if !(displacement.is_finite() && displacement > 0.0) {
            return Err(SteadyError::OutOfRange {
                name: "rolling fixed point |d_1|".into(),
                value: displacement,
                requirement: "must be finite and > 0".into(),
            });
        }
        let backward = spin * contact.radius / displacement;
        let solved = model
            .solve_forces(backward, SpinRule::Fixed(spin), phases, &mut workspace)?
            .clone();
        let next = solved.displacement_magnitude[0];
        let change = (next - displacement).abs();
        displacement = next;
        forces = Some(solved);
        if change <= 1e-15 * contact.clearance {
            break;
        }
    }
    forces.ok_or(SteadyError::Singular {
        what: "rolling fixed point (no pass)".into(),
        spin,
    })
}

/// [`rolling_forces`] by a root search on `h(d) = g(d) − d`, `g(d)` the contact-1
/// displacement of the forces at `W = ΩR_1/d`: `h(C_1) > 0` on a pressed rolling
/// solution, and `h` turns negative as `d` grows (`W → 0`: no centrifugal load presses
/// the contact), so `d` doubles from `C_1` until `h` changes sign (at most 60 times),
/// and the Illinois variant of regula falsi closes the bracket to `1e-15 C_1`.
fn rolling_forces_bracketed(model: &RubModel, spin: f64, phases: &[f64]) -> Result<ContactForces> {
    let contact = &model.contacts()[0];
    let clearance = contact.clearance;
    let mut workspace = model.workspace();
    let mut at = |d: f64| -> Result<(f64, ContactForces)> {
        let solved = model
            .solve_forces(
                spin * contact.radius / d,
                SpinRule::Fixed(spin),
                phases,
                &mut workspace,
            )?
            .clone();
        Ok((solved.displacement_magnitude[0] - d, solved))
    };
    let no_root = |value: f64| SteadyError::OutOfRange {
        name: "rolling whirl |d_1|/C_1".into(),
        value,
        requirement: "W|d_1| = ΩR_1 has no pressed root above the clearance".into(),
    };
    let (mut low, (mut h_low, mut best)) = (clearance, at(clearance)?);
    if h_low.is_nan() || h_low <= 0.0 {
        return Err(no_root(1.0));
    }
    let mut high = 2.0 * clearance;
    let mut h_high = at(high)?.0;
    let mut doublings = 0;
    while h_high > 0.0 {
        (low, h_low) = (high, h_high);
        high *= 2.0;
        h_high = at(high)?.0;
        doublings += 1;
        if doublings > 60 || !h_high.is_finite() {
            return Err(no_root(high / clearance));
        }
    }
    let mut side = 0;
    for _ in 0..200 {
        let d = (low * h_high - high * h_low) / (h_high - h_low);
        let (h, forces) = at(d)?;
        best = forces;
        if (high - low).abs() <= 1e-15 * clearance || h == 0.0 {
            break;
        }
        if h > 0.0 {
            (low, h_low) = (d, h);
            if side == 1 {
                h_high *= 0.5;
            }
            side = 1;
        } else {
            (high, h_high) = (d, h);
            if side == -1 {
                h_low *= 0.5;
            }
            side = -1;
        }
        if h.abs() <= 1e-15 * clearance {
            break;
        }
    }
    Ok(best)
}
