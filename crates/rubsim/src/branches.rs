//! `rubsim branches`: steady whirl and whip of the compliant contact model (the
//! integrator's `[contact_law]`) traced in spin with their stability (rub-steady): folds,
//! Hopf points, predicted jump-up/jump-down and the spin intervals where stable branches
//! coexist. HDF5, a bifurcation figure (with a sweep file's points overlaid), and the
//! summary the binary prints as a table or JSON (`src/cli/branches.rs`).
//!
//! A subcommand of its own rather than a flag of `regions`: `regions` is the rigid (or
//! linear-spring) analytic solver and needs no contact law, runs in milliseconds and writes
//! maps; `branches` solves the integrator's nonlinear equations, needs `[contact_law]`
//! and a spin range, and writes a different file. Sharing a name would give one command
//! two inputs, two costs and two file layouts.

use std::path::PathBuf;

use anyhow::Context;
use rub_dynamics::ContactLaw;
use rub_steady::{
    trace_branches, BranchReport, BranchRequest, Seed, SegmentEnd, SlipScaling, StopReason,
};
use serde::Serialize;

use crate::InputError;

/// One branch traced in a config key: its range, folds, Hopf points and stable intervals.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ParameterBranchSummary {
    pub seed_branch: usize,
    pub points: usize,
    pub parameter_min: f64,
    pub parameter_max: f64,
    pub folds: Vec<f64>,
    pub hopf: Vec<f64>,
    pub real_crossings: Vec<f64>,
    /// `[min, max]` of each run of stable points, in the key's unit, with its regimes.
    pub stable_intervals: Vec<(f64, f64, Vec<String>)>,
    pub stops: String,
    /// Per point: parameter value, precession (rad/s), `|d_1|/C_1`, regime, stable.
    pub table: Vec<(f64, f64, f64, String, bool)>,
}

/// What `rubsim branches --param` prints (`--json`): the steady branches continued in a
/// config key at a fixed spin.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ParameterSummary {
    pub case: String,
    pub key: String,
    pub range: [f64; 2],
    pub spin_rad_per_s: f64,
    pub seeded_at: f64,
    pub slip_rule: String,
    pub branches: Vec<ParameterBranchSummary>,
}

/// The steady model of the config `template` with `key = value` (the sweep grid's key resolution and
/// validation), its laws at spin `spin` (a relative `v_ε` taken there).
fn model_with(
    template: &rub_config::sweep::CaseTemplate,
    key: &str,
    value: f64,
    spin: f64,
) -> Result<rub_steady::SteadyModel, String> {
    let case = template
        .case_at(&[key.to_string()], &[value])
        .map_err(|e| e.to_string())?;
    let laws = case.contact_laws(spin)?;
    rub_steady::SteadyModel::new(&case.system, laws, SlipScaling::Fixed).map_err(|e| e.to_string())
}

/// The case as a template in `key` for `rubsim branches --param KEY` over `[lo, hi]` at
/// the fixed `spin`, after checking the range and the spin: both ends of the range are
/// values the config validator accepts for the key on this model (its rule, in its
/// wording), checked before any solve.
pub(crate) fn parameter_template(
    case: &rub_config::Case,
    key: &str,
    (lo, hi): (f64, f64),
    spin: f64,
) -> anyhow::Result<rub_config::sweep::CaseTemplate> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(InputError(format!(
            "--param-min {lo} --param-max {hi}: must be finite with min < max"
        ))
        .into());
    }
    if !(spin.is_finite() && spin > 0.0) {
        return Err(InputError(format!("--spin-rad-per-s {spin}: must be finite and > 0")).into());
    }
    let template = rub_config::sweep::CaseTemplate::parse(&case.source)
        .map_err(|e| InputError(format!("--param {key}: {e}")))?;
    for (flag, value) in [("--param-min", lo), ("--param-max", hi)] {
        template
            .case_at(&[key.to_string()], &[value])
            .map_err(|e| InputError(format!("{flag} {value} (--param {key}): {e}")))?;
    }
    Ok(template)
}

/// `rubsim branches --param KEY`: seeds at the middle of the key's range `[lo, hi]`
/// (every steady solution at the spin, from a spin tracing over ±1 % around it), each
/// continued in the key at the fixed spin `spin`; returns what the CLI prints. Writes no
/// file.
pub fn execute_parameter(
    case: &rub_config::Case,
    key: &str,
    (lo, hi): (f64, f64),
    spin: f64,
) -> anyhow::Result<ParameterSummary> {
    let template = parameter_template(case, key, (lo, hi), spin)?;
    let seed_value = 0.5 * (lo + hi);
    let source = case.source.clone();
    let mut model = model_with(&template, key, seed_value, spin)
        .map_err(|e| InputError(format!("--param {key} = {seed_value}: {e}")))?;
    let seeded = rub_config::sweep::case_at(&source, &[key.to_string()], &[seed_value])
        .map_err(|e| InputError(format!("--param {key}: {e}")))?;
    let request = BranchRequest::for_system(
        &seeded.system,
        (0.99 * spin, 1.01 * spin),
        seeded.regions.precession_range,
        seeded.regions.whip_precession_points,
        seeded.regions.whip_phase_points,
    )
    .map_err(|e| InputError(format!("branches: {e}")))?;
    let seed_laws = seeded.contact_laws(spin).map_err(InputError)?;
    let report = trace_branches(&seeded.system, &seed_laws, SlipScaling::Fixed, &request)
        .context("steady branches at the seed")?;
    let seeds = rub_steady::solutions_at(&mut model, &report, spin);
    let mut branches = Vec::new();
    for (seed_branch, solution) in &seeds {
        let branch = rub_steady::trace_in_parameter(
            |value| {
                model_with(&template, key, value, spin).map_err(|message| {
                    rub_steady::SteadyError::OutOfRange {
                        name: key.to_string(),
                        value,
                        requirement: message,
                    }
                })
            },
            solution,
            seed_value,
            (lo, hi),
            2000,
        )
        .with_context(|| format!("continuation in {key} from seed branch {seed_branch}"))?;
        let mut stable_intervals: Vec<(f64, f64, Vec<String>)> = Vec::new();
        let mut open: Option<(f64, f64, Vec<String>)> = None;
        for (point, value) in branch.points.iter().zip(&branch.parameter) {
            let regime = point.solution.regime().name().to_string();
            if point.stability.is_stable() {
                let run = open.get_or_insert((*value, *value, Vec::new()));
                run.0 = run.0.min(*value);
                run.1 = run.1.max(*value);
                if run.2.last() != Some(&regime) {
                    run.2.push(regime);
                }
            } else if let Some(run) = open.take() {
                stable_intervals.push(run);
            }
        }
        stable_intervals.extend(open);
        let (pmin, pmax) = branch
            .parameter
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        branches.push(ParameterBranchSummary {
            seed_branch: *seed_branch,
            points: branch.points.len(),
            parameter_min: pmin,
            parameter_max: pmax,
            folds: branch.folds.iter().map(|f| f.0).collect(),
            hopf: branch.hopf.iter().map(|h| h.0).collect(),
            real_crossings: branch.real_crossings.clone(),
            stable_intervals,
            stops: stops_label(branch.stops, &branch.failures).replace("spin range", "key range"),
            table: branch
                .points
                .iter()
                .zip(&branch.parameter)
                .map(|(p, v)| {
                    (
                        *v,
                        p.solution.precession,
                        p.solution.contacts[0].displacement_ratio,
                        p.solution.regime().name().to_string(),
                        p.stability.is_stable(),
                    )
                })
                .collect(),
        });
    }
    let summary = ParameterSummary {
        case: case.name.clone(),
        key: key.to_string(),
        range: [lo, hi],
        spin_rad_per_s: spin,
        seeded_at: seed_value,
        slip_rule: "contact laws of the case (v_eps resolved once for it, physics.md §3)".into(),
        branches,
    };
    Ok(summary)
}

/// One branch traced in spin: its ranges, folds, Hopf points and why it stopped.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct BranchSummary {
    pub seed: String,
    pub points: usize,
    pub spin_min_rad_per_s: f64,
    pub spin_max_rad_per_s: f64,
    pub precession_min_rad_per_s: f64,
    pub precession_max_rad_per_s: f64,
    pub folds_rad_per_s: Vec<f64>,
    pub hopf_rad_per_s: Vec<f64>,
    /// Per Hopf point: "supercritical", "subcritical", "undecided" or "nonsmooth".
    pub hopf_criticality: Vec<String>,
    /// Per Hopf point: how its criticality was decided, or why it is undecided.
    pub hopf_criticality_note: Vec<String>,
    /// Real eigenvalue crossings away from folds (branch points).
    pub real_crossings_rad_per_s: Vec<f64>,
    /// `[min, max]` over the branch of the relative contact phase `φ_j − φ_1` (degrees,
    /// in (−180, 180]) of every contact after the first: 0 in phase, 180 out of phase,
    /// intermediate on a switched branch.
    pub phase_range_deg: Vec<[f64; 2]>,
    pub stops: String,
}

fn phase_range(branch: &rub_steady::Branch) -> Vec<[f64; 2]> {
    let n_c = branch
        .points
        .first()
        .map_or(0, |p| p.solution.contacts.len());
    (1..n_c)
        .map(|j| {
            branch
                .points
                .iter()
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, p| {
                    let c = &p.solution.contacts;
                    let d = (c[j].phase - c[0].phase).to_degrees();
                    let d = d - 360.0 * ((d + 180.0) / 360.0).ceil() + 360.0;
                    [r[0].min(d), r[1].max(d)]
                })
        })
        .collect()
}

/// A stretch of one branch that is stable, with its regimes and how it ends.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct SegmentSummary {
    pub branch: usize,
    pub spin_min_rad_per_s: f64,
    pub spin_max_rad_per_s: f64,
    pub regimes: Vec<String>,
    pub ends: [String; 2],
}

/// A predicted jump: the branch it leaves, its spin and kind.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct JumpSummary {
    pub branch: usize,
    pub spin_rad_per_s: f64,
    pub kind: String,
    pub stable_until_rad_per_s: f64,
}

/// What `rubsim branches` prints (`--json`): the steady branches in spin, their
/// stability, predicted jumps, coexistence, rigid-contact points and the convergence in
/// the friction regularisation.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct Summary {
    /// The case, the file and its figures.
    #[serde(flatten)]
    pub written: crate::Written,
    pub spin_range_rad_per_s: [f64; 2],
    pub slip_rule: String,
    pub branches: Vec<BranchSummary>,
    pub stable_segments: Vec<SegmentSummary>,
    pub jump_up: Vec<JumpSummary>,
    pub jump_down: Vec<JumpSummary>,
    pub coexistence_rad_per_s: Vec<[f64; 2]>,
    pub failed_seeds: Vec<String>,
    /// Where the seed search stopped short of its range, with the reason.
    pub search_ends: Vec<String>,
    /// Rigid-contact solutions with their constrained stability.
    pub rigid: Vec<RigidSummary>,
    /// The verdicts at the configured `v_eps`, at `v_eps/10` and in the exact limit.
    pub convergence: ConvergenceSummary,
}

/// The verdicts at one regularisation level `v_ε`.
#[derive(Debug, Serialize, Default)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct LevelSummary {
    pub level: String,
    pub slip_scale_m_per_s: Vec<Option<f64>>,
    pub verdicts: Vec<VerdictSummary>,
}

/// One verdict (a jump, a coexistence interval) at one level.
#[derive(Debug, Serialize, Default)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct VerdictSummary {
    /// "stable", "jump-up", "jump-down" or "coexistence".
    pub what: String,
    /// A jump's spin twice.
    pub spin_min_rad_per_s: f64,
    pub spin_max_rad_per_s: f64,
    /// The table's line.
    pub text: String,
    /// Some other level has no matching verdict.
    pub changed: bool,
    pub missing_at: Vec<String>,
}

/// A verdict that differs from one level to the next.
#[derive(Debug, Serialize, Default)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ChangeSummary {
    pub level: String,
    pub verdict: String,
    pub missing_at: Vec<String>,
}

/// The convergence block of a set-valued Coulomb case.
const EXACT_BY_CONSTRUCTION: &str = "none: friction_law = \"coulomb\" is the exact (set-valued) limit, so every verdict is exact by construction";

/// The verdicts at the configured `v_ε`, `v_ε/10` and the exact Coulomb limit.
#[derive(Debug, Serialize, Default)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct ConvergenceSummary {
    /// "none: …" for set-valued Coulomb friction (one level, the exact limit); empty
    /// for a regularised law (three levels).
    pub regularisation: String,
    /// Spins of two verdicts match within this (rad/s).
    pub spin_tolerance_rad_per_s: String,
    pub spin_tolerance_value_rad_per_s: f64,
    pub levels: Vec<LevelSummary>,
    /// Every verdict that some other level does not have.
    pub changed: Vec<ChangeSummary>,
}

fn convergence_summary(report: &rub_steady::ConvergenceReport, rule: &str) -> ConvergenceSummary {
    ConvergenceSummary {
        regularisation: String::new(),
        spin_tolerance_rad_per_s: rule.to_string(),
        spin_tolerance_value_rad_per_s: report.spin_tolerance,
        levels: report
            .flagged()
            .map(|(level, verdicts)| LevelSummary {
                level: level.level.name().to_string(),
                slip_scale_m_per_s: level.slip_scales.clone(),
                verdicts: verdicts
                    .into_iter()
                    .map(|(v, missing)| {
                        let missing_at: Vec<String> =
                            missing.iter().map(|l| l.name().to_string()).collect();
                        VerdictSummary {
                            what: v.what().to_string(),
                            spin_min_rad_per_s: v.spins().0,
                            spin_max_rad_per_s: v.spins().1,
                            text: v.describe(),
                            changed: !missing_at.is_empty(),
                            missing_at,
                        }
                    })
                    .collect(),
            })
            .collect(),
        changed: report
            .changes
            .iter()
            .map(|c| ChangeSummary {
                level: c.level.name().to_string(),
                verdict: c.verdict.describe(),
                missing_at: c.missing_at.iter().map(|l| l.name().to_string()).collect(),
            })
            .collect(),
    }
}

fn convergence_columns(
    report: &rub_steady::ConvergenceReport,
) -> rub_io::branches::ConvergenceColumns {
    let mut c = rub_io::branches::ConvergenceColumns {
        spin_tolerance: report.spin_tolerance,
        ..Default::default()
    };
    for (level, verdicts) in report.flagged() {
        for (verdict, missing) in verdicts {
            let missing: Vec<String> = missing.iter().map(|l| l.name().to_string()).collect();
            c.level.push(level.level.name().to_string());
            c.verdict.push(verdict.describe());
            c.changed.push(if missing.is_empty() { 0.0 } else { 1.0 });
            c.missing_at.push(missing.join(", "));
        }
    }
    c
}

/// One rigid-contact steady solution with its constrained stability.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct RigidSummary {
    pub kinematics: String,
    pub phases_deg: Vec<f64>,
    pub spin_rad_per_s: f64,
    pub precession_rad_per_s: f64,
    pub stable: bool,
    pub unstable_count: usize,
    pub least_damped: [f64; 2],
    pub neutral_modes: usize,
    pub mode_tangential_magnitude: Vec<f64>,
}

fn rigid_summary(point: &rub_steady::RigidPoint) -> RigidSummary {
    RigidSummary {
        kinematics: point.kinematics.name().to_string(),
        phases_deg: point.phases.iter().map(|p| p.to_degrees()).collect(),
        spin_rad_per_s: point.spin,
        precession_rad_per_s: point.precession,
        stable: point.stability.is_stable(),
        unstable_count: point.stability.unstable_count,
        least_damped: [
            point.stability.least_damped.re,
            point.stability.least_damped.im,
        ],
        neutral_modes: point.neutral,
        mode_tangential_magnitude: point
            .stability
            .mode_shape
            .iter()
            .map(|m| m.tangential.norm())
            .collect(),
    }
}

fn rigid_columns(points: &[rub_steady::RigidPoint]) -> rub_io::branches::RigidColumns {
    let mut c = rub_io::branches::RigidColumns::default();
    for point in points {
        let st = &point.stability;
        c.kinematics.push(point.kinematics.name().to_string());
        c.spin.push(point.spin);
        c.precession.push(point.precession);
        c.phases.extend(&point.phases);
        c.normal_force.extend(&point.normal_force);
        c.friction_force.extend(&point.friction_force);
        c.stable.push(if st.is_stable() { 1.0 } else { 0.0 });
        c.unstable_count.push(st.unstable_count as f64);
        c.least_damped_real.push(st.least_damped.re);
        c.least_damped_imag.push(st.least_damped.im);
        c.neutral.push(point.neutral as f64);
        c.neutral_eigenvalue.push(st.symmetry_eigenvalue);
        for shape in &st.mode_shape {
            c.mode_tangential_magnitude.push(shape.tangential.norm());
            c.mode_tangential_phase.push(shape.tangential.arg());
        }
    }
    c
}

pub(crate) fn seed_label(seed: &Seed) -> String {
    let phases = |phases: &[f64]| {
        phases
            .iter()
            .map(|p| format!("{:.0}°", p.to_degrees()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match seed {
        Seed::Whirl { phases: p } => format!("whirl seed, phases {}", phases(p)),
        Seed::Whip {
            backward_precession,
            phases: p,
        } => format!(
            "whip seed W = {backward_precession:.6}, phases {}",
            phases(p)
        ),
        Seed::BranchPoint { branch, spin } => {
            format!("switched at the branch point {spin:.6} rad/s of branch {branch}")
        }
    }
}

fn stop_label(stop: StopReason) -> &'static str {
    match stop {
        StopReason::ParameterRange => "spin range",
        StopReason::Failed => "failed evaluation",
        StopReason::RangeEdge => "range edge",
        StopReason::MaxPoints => "point budget",
        StopReason::StepTooSmall => "step limit",
        StopReason::Inadmissible => "lift-off",
    }
}

fn end_label(end: SegmentEnd) -> String {
    end.name()
}

/// `"start-end; finish-end"` of a branch, each stop with its failure message if any.
fn stops_label(stops: [StopReason; 2], failures: &[Option<String>; 2]) -> String {
    let one = |idx: usize| match &failures[idx] {
        Some(message) => format!("{} ({message})", stop_label(stops[idx])),
        None => stop_label(stops[idx]).to_string(),
    };
    format!("{}; {}", one(0), one(1))
}

/// The options of [`execute`] beyond the case and the output path.
#[derive(Debug, Clone)]
pub struct BranchesOptions {
    /// Force, figures and provenance.
    pub run: crate::RunOptions,
    /// Lowest spin (rad/s); default the `[sweep]` range's lowest speed.
    pub spin_min: Option<f64>,
    /// Highest spin (rad/s); default the `[sweep]` range's highest speed.
    pub spin_max: Option<f64>,
    /// A sweep file whose points (grid point 0) are drawn on the figure.
    pub sweep: Option<PathBuf>,
    /// Draw a map of another model with a warning instead of refusing it.
    pub allow_foreign_map: bool,
}

/// The spin range of `rubsim branches`: the given bounds, else the `[sweep]` range's,
/// refused (exit 2) unless `0 < min < max`.
pub fn spin_range(
    case: &rub_config::Case,
    spin_min: Option<f64>,
    spin_max: Option<f64>,
) -> anyhow::Result<(f64, f64)> {
    let sweep_range = case.sweep.as_ref().map(|config| {
        let speeds = config
            .settings
            .up_speeds
            .iter()
            .chain(&config.settings.down_speeds);
        speeds.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(*s), b.max(*s))
        })
    });
    let spin_min = spin_min.or(sweep_range.map(|r| r.0)).ok_or_else(|| {
        InputError(format!(
            "{}: branches: give --spin-min-rad-per-s (the case has no [sweep])",
            case.name
        ))
    })?;
    let spin_max = spin_max.or(sweep_range.map(|r| r.1)).ok_or_else(|| {
        InputError(format!(
            "{}: branches: give --spin-max-rad-per-s (the case has no [sweep])",
            case.name
        ))
    })?;
    if !(spin_min.is_finite() && spin_max.is_finite() && spin_min > 0.0 && spin_max > spin_min) {
        return Err(InputError(format!(
            "branches: spin range [{spin_min}, {spin_max}] rad/s: must satisfy 0 < min < max"
        ))
        .into());
    }
    Ok((spin_min, spin_max))
}

/// The method label of the isotropic path (table header, JSON `method`, file attribute).
pub const CIRCULAR_METHOD: &str = rub_io::branches::CIRCULAR_METHOD;

/// Traces the steady branches of `case` in spin with their stability, the rigid-contact
/// points and the three-level convergence, writes them to `output` (and the
/// bifurcation figure beside it, with the `sweep` map's points), and returns the summary
/// `rubsim branches` prints with the warnings it prints on stderr.
pub fn execute(
    case: &rub_config::Case,
    output: &std::path::Path,
    options: &BranchesOptions,
) -> anyhow::Result<(Summary, Vec<String>)> {
    let (spin_min, spin_max) = spin_range(case, options.spin_min, options.spin_max)?;
    let mut warnings = Vec::new();
    // The sweep map is read, its seal and sizes checked and its model compared with
    // the case's (grid point 0, the one drawn), before any computation.
    let sweep_map = match &options.sweep {
        Some(path) if options.run.figures => {
            let content = rub_io::sweep::read_map(path)
                .map_err(|e| InputError(format!("--sweep {}: {e}", path.display())))?;
            let shown = path.display().to_string();
            let check = crate::map_model::check(
                "--sweep",
                &shown,
                &content,
                0,
                case,
                options.allow_foreign_map,
            )?;
            warnings.extend(check);
            Some(content)
        }
        _ => None,
    };
    // The sweep's rule: a relative v_ε is taken at the lowest speed and held (so the
    // branches are those of the model every speed of `rubsim sweep` integrates).
    let laws: Vec<ContactLaw> = case.contact_laws(spin_min).map_err(InputError)?;
    let slip_scale: Vec<f64> = laws
        .iter()
        .map(|law| law.friction().slip_scale().unwrap_or(f64::NAN))
        .collect();
    let slip_rule = match case.contact_law.slip_scale {
        _ if matches!(
            case.contact_law.friction,
            rub_config::dynamics::FrictionKind::Coulomb
        ) =>
        {
            "set-valued Coulomb friction, no v_eps (the exact limit)".to_string()
        }
        rub_config::dynamics::SlipScale::Absolute(v) => format!("v_eps = {v} m/s"),
        rub_config::dynamics::SlipScale::Relative(f) => {
            format!("v_eps = {f} x Omega_min R = {slip_scale:?} m/s, held over the range (as in rubsim sweep)")
        }
    };
    let coupled = case.system.coupled();
    coupled.complex_form().map_err(|e| {
        InputError(format!(
            "branches: {e} (steady circular orbits need an isotropic model; see docs/analytic.md on shooting). What works on an anisotropic model: `rubsim branches` on the whole config (periodic orbits by shooting), `rubsim modes`, and `rubsim simulate` / `rubsim sweep` started from rest (`[simulate] initial_state = \"rest\"`, `[sweep] start = \"rest\"`) or from the rolling orbit of its isotropic average (`\"rolling\"`, the mismatch reported)"
        ))
    })?;
    let request = BranchRequest::for_system(
        &case.system,
        (spin_min, spin_max),
        case.regions.precession_range,
        case.regions.whip_precession_points,
        case.regions.whip_phase_points,
    )
    .map_err(|e| InputError(format!("branches: {e}")))?;
    // Set-valued Coulomb friction (physics.md §3) has no regularised model: its branches
    // are the exact-limit ones, traced with the convergence report below.
    let exact_law = laws.iter().all(|law| law.friction().is_set_valued());
    let report = if exact_law {
        None
    } else {
        Some(
            trace_branches(&case.system, &laws, SlipScaling::Fixed, &request)
                .context("steady branches")?,
        )
    };
    let rigid =
        rub_steady::rigid_points(&case.system, &request).context("rigid-contact stability")?;
    // Verdicts match across friction levels within one speed step of the case's sweep
    // (the resolution a simulated jump is compared at), else 1e-3 of the highest spin.
    let (tolerance, tolerance_rule) = match case
        .sweep
        .as_ref()
        .and_then(|sweep| sweep.settings.speed_step())
    {
        Some(step) => (step, format!("one sweep speed step, {step} rad/s")),
        None => (
            1e-3 * spin_max,
            format!(
                "1e-3 x the highest spin, {} rad/s (no [sweep])",
                1e-3 * spin_max
            ),
        ),
    };
    let convergence =
        rub_steady::three_level_branches(&case.system, &laws, &request, tolerance, report.clone())
            .context(if exact_law {
                "steady branches in the exact friction limit"
            } else {
                "steady branches at v_eps/10 and in the exact friction limit"
            })?;
    let report = match report {
        Some(report) => report,
        None => convergence.levels[0].report.clone(),
    };
    let mut content = columns(case, &report, slip_scale, slip_rule.clone());
    content.rigid = rigid_columns(&rigid);
    content.convergence = convergence_columns(&convergence);
    if exact_law {
        content.convergence.regularisation = EXACT_BY_CONSTRUCTION.to_string();
    }
    let file = options.run.create_output("branches", case, output)?;
    rub_io::branches::write_branches(&file, &content)?;
    let written = file.finish()?;
    let mut files = crate::Written::new(&case.name, &written);
    if options.run.figures {
        let overlays = match &sweep_map {
            None => Vec::new(),
            Some(map) => map
                .records
                .iter()
                .filter(|r| r.grid_idx == 0)
                .map(|r| rub_io::branches::SweepOverlay {
                    label: format!("simulated sweep {}", r.direction),
                    points: (0..r.spin.len())
                        .map(|i| {
                            (
                                r.spin[i],
                                r.contacts[0].precession[i],
                                r.contacts[0].amplitude[i] / case.system.contacts()[0].clearance,
                            )
                        })
                        .collect(),
                })
                .collect(),
        };
        let png = crate::figure_beside(&written, ".png");
        let layout = rub_io::branches::bifurcation_png(
            &png,
            &format!("Steady branches: {}", case.name),
            &content,
            &overlays,
            rub_io::figures::Units::from_nondimensional(case.nondimensional),
        )?;
        files.add_figure(&png, layout);
    }
    let mut summary = summarise(files, &request, slip_rule, &report);
    summary.rigid = rigid.iter().map(rigid_summary).collect();
    summary.convergence = convergence_summary(&convergence, &tolerance_rule);
    if exact_law {
        summary.convergence.regularisation = EXACT_BY_CONSTRUCTION.to_string();
    }
    Ok((summary, warnings))
}

fn columns(
    case: &rub_config::Case,
    report: &BranchReport,
    slip_scale: Vec<f64>,
    slip_rule: String,
) -> rub_io::branches::BranchesContent {
    let branches = report
        .branches
        .iter()
        .map(|branch| {
            let mut c = rub_io::branches::BranchColumns {
                seed: seed_label(&branch.seed),
                stops: stops_label(branch.stops, &branch.failures),
                // The most of any point: the constrained linearisation of the exact
                // limit has fewer where more contacts roll (the rest padded with NaN).
                n_eigenvalues: branch
                    .points
                    .iter()
                    .map(|p| p.stability.eigenvalues.len())
                    .max()
                    .unwrap_or(0),
                ..Default::default()
            };
            for point in &branch.points {
                let s = &point.solution;
                let st = &point.stability;
                c.spin.push(s.spin);
                c.precession.push(s.precession);
                for contact in &s.contacts {
                    c.displacement_ratio.push(contact.displacement_ratio);
                    c.contact_phase.push(contact.phase);
                    c.normal_force.push(contact.normal_force);
                    c.friction_force.push(contact.friction_force);
                    c.slip_velocity.push(contact.slip_velocity);
                    c.utilisation.push(contact.utilisation);
                }
                for shape in &st.mode_shape {
                    c.mode_radial_magnitude.push(shape.radial.norm());
                    c.mode_radial_phase.push(shape.radial.arg());
                    c.mode_tangential_magnitude.push(shape.tangential.norm());
                    c.mode_tangential_phase.push(shape.tangential.arg());
                }
                c.regime.push(s.regime().name().to_string());
                c.stable.push(if st.is_stable() { 1.0 } else { 0.0 });
                c.unstable_count.push(st.unstable_count as f64);
                c.least_damped_real.push(st.least_damped.re);
                c.least_damped_imag.push(st.least_damped.im);
                c.symmetry_eigenvalue.push(st.symmetry_eigenvalue);
                for value in &st.eigenvalues {
                    c.eigenvalues_real.push(value.re);
                    c.eigenvalues_imag.push(value.im);
                }
                for _ in st.eigenvalues.len()..c.n_eigenvalues {
                    c.eigenvalues_real.push(f64::NAN);
                    c.eigenvalues_imag.push(f64::NAN);
                }
            }
            for fold in &branch.folds {
                c.fold_spin.push(fold.spin);
                c.fold_precession.push(fold.precession);
                c.fold_displacement_ratio.push(fold.displacement_ratio);
            }
            for hopf in &branch.hopf {
                c.hopf_spin.push(hopf.spin);
                c.hopf_precession.push(hopf.precession);
                c.hopf_frequency.push(hopf.frequency);
                c.hopf_criticality.push(hopf.criticality.name().to_string());
                c.hopf_criticality_note.push(hopf.criticality_note.clone());
            }
            c.real_crossing_spin = branch.real_crossings.iter().map(|r| r.spin).collect();
            c.parent = match branch.seed {
                Seed::BranchPoint { branch, .. } => Some(branch),
                _ => None,
            };
            c
        })
        .collect();
    let jumps = |jumps: &[rub_steady::PredictedJump]| rub_io::branches::JumpColumns {
        spin: jumps.iter().map(|j| j.spin).collect(),
        stable_until: jumps.iter().map(|j| j.stable_until).collect(),
        branch: jumps.iter().map(|j| j.branch as f64).collect(),
        kind: jumps.iter().map(|j| j.kind.name().to_string()).collect(),
    };
    rub_io::branches::BranchesContent {
        contact_names: case.contact_names(),
        branches,
        stable_segments: report
            .stable_segments
            .iter()
            .flat_map(|s| [s.spin_interval.0, s.spin_interval.1])
            .collect(),
        stable_segment_branch: report
            .stable_segments
            .iter()
            .map(|s| s.branch as f64)
            .collect(),
        jump_up: jumps(&report.jump_up),
        jump_down: jumps(&report.jump_down),
        coexistence: report.coexistence.iter().flat_map(|c| [c.0, c.1]).collect(),
        search_ends: report.search_ends.clone(),
        slip_scale,
        slip_rule,
        rigid: Default::default(),
        convergence: Default::default(),
    }
}

fn summarise(
    written: crate::Written,
    request: &BranchRequest,
    slip_rule: String,
    report: &BranchReport,
) -> Summary {
    let jumps = |jumps: &[rub_steady::PredictedJump]| {
        jumps
            .iter()
            .map(|j| JumpSummary {
                branch: j.branch,
                spin_rad_per_s: j.spin,
                kind: j.kind.name().to_string(),
                stable_until_rad_per_s: j.stable_until,
            })
            .collect()
    };
    Summary {
        written,
        spin_range_rad_per_s: [request.spin_range.0, request.spin_range.1],
        slip_rule,
        branches: report
            .branches
            .iter()
            .map(|b| {
                let range = |f: &dyn Fn(&rub_steady::BranchPoint) -> f64| {
                    b.points
                        .iter()
                        .map(f)
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), v| {
                            (x.min(v), y.max(v))
                        })
                };
                let spins = range(&|p| p.solution.spin);
                let precessions = range(&|p| p.solution.precession);
                BranchSummary {
                    seed: seed_label(&b.seed),
                    points: b.points.len(),
                    spin_min_rad_per_s: spins.0,
                    spin_max_rad_per_s: spins.1,
                    precession_min_rad_per_s: precessions.0,
                    precession_max_rad_per_s: precessions.1,
                    folds_rad_per_s: b.folds.iter().map(|f| f.spin).collect(),
                    hopf_rad_per_s: b.hopf.iter().map(|h| h.spin).collect(),
                    hopf_criticality: b
                        .hopf
                        .iter()
                        .map(|h| h.criticality.name().to_string())
                        .collect(),
                    hopf_criticality_note: b
                        .hopf
                        .iter()
                        .map(|h| h.criticality_note.clone())
                        .collect(),
                    real_crossings_rad_per_s: b.real_crossings.iter().map(|r| r.spin).collect(),
                    phase_range_deg: phase_range(b),
                    stops: stops_label(b.stops, &b.failures),
                }
            })
            .collect(),
        stable_segments: report
            .stable_segments
            .iter()
            .map(|s| {
                let mut regimes: Vec<String> = report.branches[s.branch].points
                    [s.points.0..=s.points.1]
                    .iter()
                    .map(|p| p.solution.regime().name().to_string())
                    .collect();
                regimes.dedup();
                SegmentSummary {
                    branch: s.branch,
                    spin_min_rad_per_s: s.spin_interval.0,
                    spin_max_rad_per_s: s.spin_interval.1,
                    regimes,
                    ends: [end_label(s.ends.0), end_label(s.ends.1)],
                }
            })
            .collect(),
        jump_up: jumps(&report.jump_up),
        jump_down: jumps(&report.jump_down),
        coexistence_rad_per_s: report.coexistence.iter().map(|c| [c.0, c.1]).collect(),
        failed_seeds: report
            .failed_seeds
            .iter()
            .map(|(seed, message)| format!("{}: {message}", seed_label(seed)))
            .collect(),
        search_ends: report.search_ends.clone(),
        rigid: Vec::new(),
        convergence: ConvergenceSummary::default(),
    }
}

/// What `rubsim branches` traces for a model: the circular branches of an isotropic model
/// (with the warnings printed on stderr), or the periodic orbits
/// ([`crate::branches_periodic`]) of one with anisotropy, unbalance or gravity. Serialised
/// as the summary it holds.
#[derive(Debug)]
pub enum Traced {
    /// Circular branches ([`execute`]) and the warnings printed on stderr.
    Circular(Summary, Vec<String>),
    /// Periodic orbits ([`crate::branches_periodic::execute`]).
    Periodic(crate::branches_periodic::PeriodicSummary),
}

impl Serialize for Traced {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Traced::Circular(summary, _) => summary.serialize(serializer),
            Traced::Periodic(summary) => summary.serialize(serializer),
        }
    }
}

/// `rubsim branches` on any model: the circular branches ([`execute`]) of an isotropic
/// model, the periodic orbits ([`crate::branches_periodic::execute`]) of one the circular
/// orbits do not describe ([`crate::branches_periodic::reasons`]). The CLI and the Python
/// package both choose through this function.
pub fn execute_any(
    case: &rub_config::Case,
    output: &std::path::Path,
    options: &BranchesOptions,
) -> anyhow::Result<Traced> {
    if crate::branches_periodic::reasons(case).is_empty() {
        let (summary, warnings) = execute(case, output, options)?;
        Ok(Traced::Circular(summary, warnings))
    } else {
        crate::branches_periodic::execute(case, output, options).map(Traced::Periodic)
    }
}

/// What `rubsim branches --param KEY` traces: the circular branches in the key, or the
/// periodic orbits in it ([`crate::branches_periodic_param`]). Serialised as the summary it
/// holds.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum TracedParameter {
    /// Circular branches in the key ([`execute_parameter`]).
    Circular(ParameterSummary),
    /// Periodic orbits in the key ([`crate::branches_periodic_param::execute_parameter`]).
    Periodic(crate::branches_periodic_param::PeriodicParameterSummary),
}

/// `rubsim branches --param KEY` on any model, choosing as [`execute_any`] does.
pub fn execute_parameter_any(
    case: &rub_config::Case,
    key: &str,
    range: (f64, f64),
    spin: f64,
) -> anyhow::Result<TracedParameter> {
    if crate::branches_periodic::reasons(case).is_empty() {
        execute_parameter(case, key, range, spin).map(TracedParameter::Circular)
    } else {
        crate::branches_periodic_param::execute_parameter(case, key, range, spin)
            .map(TracedParameter::Periodic)
    }
}
