//! `rubsim branches --param KEY` on a model of periodic orbits (anisotropic supports,
//! unbalance or gravity): the orbits at the fixed spin continued in a numeric config key
//! ([`rub_steady::PeriodicFamily`]), the model built at each value by the sweep grid's
//! key resolution and validation, with the Floquet multipliers, the unit-circle
//! crossings and the stable intervals in the jump language of the spin branches.
//!
//! Seeds at the middle of the key's range: with unbalance the synchronous orbit by
//! Newton from rest; without, every circular solution at the spin of the isotropic
//! average (a spin tracing over ±1 % around it), carried onto the model by the homotopy
//! in the anisotropy and gravity ([`rub_steady::homotopy_to_model`]).

use anyhow::Context;
use rub_steady::{
    solve_periodic, trace_branches, trace_periodic_over, BranchRequest, Forcing, PeriodicBranch,
    PeriodicFamily, PeriodicModel, PeriodicOrbit, SlipScaling, SteadyError, SteadyModel,
};
use serde::Serialize;

use crate::branches_periodic::{periodic_options, OrbitStability, METHOD};
use crate::InputError;

/// Most points of one run.
const MAX_POINTS: usize = 400;

/// One orbit of a branch in a key.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ParameterPoint {
    /// The key's value.
    pub value: f64,
    /// Its period and stability.
    #[serde(flatten)]
    pub orbit: OrbitStability,
    /// The state `[q, q̇, z]` at `t = 0` (SI).
    pub state: Vec<f64>,
}

/// A unit-circle crossing in the key.
#[derive(Debug, Serialize)]
#[allow(missing_docs)]
pub struct ParameterCrossing {
    /// fold, flip or neimark-sacker.
    pub kind: String,
    /// The key's value there.
    pub value: f64,
    pub period_s: f64,
    pub angle_rad: f64,
    /// Refined rather than interpolated.
    pub located: bool,
}

/// One branch in the key.
#[derive(Debug, Serialize)]
#[allow(missing_docs)]
pub struct ParameterOrbitBranch {
    /// How it was seeded.
    pub seed: String,
    /// Why the continuation ended.
    pub stop: String,
    pub crossings: Vec<ParameterCrossing>,
    /// `[min, max]` of each stable run in the key's unit and what ends it at each side
    /// (fold, flip, neimark-sacker, none).
    pub stable_intervals: Vec<([f64; 2], [String; 2])>,
    pub table: Vec<ParameterPoint>,
}

/// What `rubsim branches --param` prints (`--json`) on a model of periodic orbits.
#[derive(Debug, Serialize)]
#[allow(missing_docs)]
pub struct PeriodicParameterSummary {
    /// "periodic orbits by shooting".
    pub method: String,
    pub case: String,
    pub key: String,
    pub range: [f64; 2],
    pub spin_rad_per_s: f64,
    pub seeded_at: f64,
    /// synchronous or autonomous.
    pub forcing: String,
    pub slip_rule: String,
    pub branches: Vec<ParameterOrbitBranch>,
    /// Seeds that gave no branch, with why.
    pub failed_seeds: Vec<String>,
}

/// The shooting model of the config `template` with `key = value`, its laws at `spin`.
fn model_with(
    template: &rub_config::sweep::CaseTemplate,
    key: &str,
    value: f64,
    spin: f64,
) -> Result<PeriodicModel, String> {
    let case = template
        .case_at(&[key.to_string()], &[value])
        .map_err(|e| e.to_string())?;
    let (options, _) = periodic_options(&case, spin).map_err(|e| e.to_string())?;
    PeriodicModel::new(&case.system, &options).map_err(|e| e.to_string())
}

/// Seed orbits with their texts, and the texts of the seeds that failed.
type Seeds = (Vec<(PeriodicOrbit, String)>, Vec<String>);

/// The seeds at `spin` of the case `seeded` (the key at its middle value): the orbit and
/// its text, and the seeds that failed.
fn seeds(seeded: &rub_config::Case, spin: f64) -> anyhow::Result<Seeds> {
    let (options, _) = periodic_options(seeded, spin)?;
    let mut model = PeriodicModel::new(&seeded.system, &options)
        .map_err(|e| InputError(format!("branches (periodic orbits): {e}")))?;
    if model.forcing() == Forcing::Synchronous {
        let rest = vec![0.0; model.state_dimension()];
        let orbit = solve_periodic(&mut model, &rest, 0.0, spin)
            .with_context(|| format!("synchronous orbit at {spin} rad/s (Newton from rest)"))?;
        let text = format!("synchronous orbit at {spin} rad/s, Newton from rest");
        return Ok((vec![(orbit, text)], Vec::new()));
    }
    let average = seeded.system.with_anisotropy_scaled(0.0);
    let request = BranchRequest::for_system(
        &average,
        (0.99 * spin, 1.01 * spin),
        seeded.regions.precession_range,
        seeded.regions.whip_precession_points,
        seeded.regions.whip_phase_points,
    )
    .map_err(|e| InputError(format!("branches (isotropic average): {e}")))?;
    let report = trace_branches(
        &average,
        &options.contact_laws,
        SlipScaling::Fixed,
        &request,
    )
    .context("circular branches of the isotropic average at the seed")?;
    let mut circular = SteadyModel::new(&average, options.contact_laws.clone(), SlipScaling::Fixed)
        .context("steady model of the isotropic average")?;
    let (mut found, mut failed) = (Vec::new(), Vec::new());
    for (branch, solution) in rub_steady::solutions_at(&mut circular, &report, spin) {
        let text = format!(
            "{} of circular branch {branch} of the isotropic average at {spin} rad/s, carried onto the model (homotopy in anisotropy and gravity)",
            crate::branches::seed_label(&report.branches[branch].seed)
        );
        let period = 2.0 * std::f64::consts::PI / solution.precession.abs();
        match rub_steady::homotopy_to_model(&seeded.system, &options, &solution.state, period, spin)
        {
            Ok(outcome) => match outcome.orbit {
                Some(orbit) => found.push((orbit, text)),
                None => failed.push(format!(
                    "{text}: {}",
                    outcome.lost.unwrap_or_else(|| "no orbit".into())
                )),
            },
            Err(error) => failed.push(format!("{text}: {error}")),
        }
    }
    Ok((found, failed))
}

fn branch_summary(
    branch: &PeriodicBranch,
    values: &[f64],
    seed: String,
    key: &str,
) -> ParameterOrbitBranch {
    ParameterOrbitBranch {
        seed,
        stop: match &branch.failure {
            Some(message) => format!("{:?}: {message}", branch.stop),
            None => format!("{:?}", branch.stop),
        }
        .replace("ParameterRange", &format!("{key} range")),
        crossings: branch
            .bifurcations
            .iter()
            .map(|b| ParameterCrossing {
                kind: b.kind.name().to_string(),
                value: b.spin,
                period_s: b.period,
                angle_rad: b.angle,
                located: b.located,
            })
            .collect(),
        stable_intervals: branch
            .segments
            .iter()
            .map(|s| {
                (
                    [s.spins.0.min(s.spins.1), s.spins.0.max(s.spins.1)],
                    [s.ends.0.name().to_string(), s.ends.1.name().to_string()],
                )
            })
            .collect(),
        table: branch
            .points
            .iter()
            .zip(values)
            .map(|(p, value)| ParameterPoint {
                value: *value,
                orbit: OrbitStability::of(p),
                state: p.state.clone(),
            })
            .collect(),
    }
}

/// `rubsim branches --param KEY` on a model of periodic orbits: the seeds at the middle
/// of `[lo, hi]` at the fixed `spin`, each continued in the key over the range. Writes
/// no file.
pub fn execute_parameter(
    case: &rub_config::Case,
    key: &str,
    (lo, hi): (f64, f64),
    spin: f64,
) -> anyhow::Result<PeriodicParameterSummary> {
    let template = crate::branches::parameter_template(case, key, (lo, hi), spin)?;
    let seed_value = 0.5 * (lo + hi);
    let seeded = template
        .case_at(&[key.to_string()], &[seed_value])
        .map_err(|e| InputError(format!("--param {key} = {seed_value}: {e}")))?;
    let (options, _) = periodic_options(&seeded, spin)?;
    let slip_rule = format!(
        "v_eps = {:?} m/s, the contact laws of the case at the spin",
        options
            .contact_laws
            .iter()
            .map(|law| law.friction().slip_scale().unwrap_or(f64::NAN))
            .collect::<Vec<_>>()
    );
    let (found, mut failed_seeds) = seeds(&seeded, spin)?;
    let build = |value: f64| {
        model_with(&template, key, value, spin).map_err(|message| SteadyError::OutOfRange {
            name: key.to_string(),
            value,
            requirement: message,
        })
    };
    let scale = seed_value.abs().max(hi - lo);
    let mut family = PeriodicFamily::new(build, spin, seed_value, scale)
        .map_err(|e| InputError(format!("--param {key} = {seed_value}: {e}")))?;
    let forcing = match rub_steady::OrbitFamily::forcing(&family) {
        Forcing::Synchronous => "synchronous (unbalance, T = 2 pi / spin)",
        Forcing::Autonomous => "autonomous (free period)",
    };
    // A seed whose continuation fails is listed with why among the failed seeds; the
    // other seeds are still traced (as the spin trace does).
    let mut branches = Vec::new();
    for (orbit, seed) in found {
        match trace_periodic_over(&mut family, &orbit, seed_value, (lo, hi), MAX_POINTS) {
            Ok((branch, values)) => branches.push(branch_summary(&branch, &values, seed, key)),
            Err(error) => failed_seeds.push(format!("{seed}: continuation in {key}: {error}")),
        }
    }
    Ok(PeriodicParameterSummary {
        method: METHOD.to_string(),
        case: case.name.clone(),
        key: key.to_string(),
        range: [lo, hi],
        spin_rad_per_s: spin,
        seeded_at: seed_value,
        forcing: forcing.to_string(),
        slip_rule,
        branches,
        failed_seeds,
    })
}
