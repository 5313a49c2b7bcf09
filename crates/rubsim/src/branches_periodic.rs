//! `rubsim branches` on a model whose steady motions are periodic orbits rather than
//! circles: anisotropic supports, unbalance or gravity (docs/analytic.md, "Periodic
//! orbits by shooting"). The orbits are found by shooting on the integrator's own
//! equations, continued in spin with [`rub_steady::trace_periodic`], and reported with
//! their Floquet multipliers, the least-stable one and its kind (fold, flip,
//! neimark-sacker), the unit-circle crossings and the stable segments.
//!
//! Seeding: with unbalance the orbit is synchronous (`T = 2π/Ω`) and Newton starts from
//! rest at the lowest spin, which converges onto the forced response where it is close
//! to the linear one. An autonomous orbit (anisotropy or gravity without unbalance) is
//! seeded by the circular whirl and whip of the isotropic average, carried onto the
//! model by a homotopy ([`crate::branches_autonomous`]).

use anyhow::Context;
use rub_dynamics::ContactLaw;
use rub_steady::{
    solve_periodic, trace_periodic, Forcing, PeriodicBranch, PeriodicModel, PeriodicOptions,
    PeriodicOrbit, SlipScaling, DEFAULT_STEPS_PER_PERIOD,
};
use serde::Serialize;

use crate::branches::BranchesOptions;
use crate::InputError;

/// The method label of this path (table header, JSON `method`, file attribute).
pub const METHOD: &str = "periodic orbits by shooting";

/// Most points of one continuation.
const MAX_POINTS: usize = 400;

/// Why `case` needs periodic orbits: its anisotropic supports, unbalance or gravity; empty
/// when its steady motions are the circular branches.
pub fn reasons(case: &rub_config::Case) -> Vec<String> {
    let mut out = Vec::new();
    if case.system.coupled().complex_form().is_err() {
        out.push("anisotropic (not rotationally symmetric) model".to_string());
    }
    if let Some(simulate) = &case.simulate {
        if simulate
            .unbalances
            .iter()
            .any(|u| u.mass_eccentricity > 0.0)
        {
            out.push("unbalance ([[simulate.unbalance]])".to_string());
        }
        if simulate.gravity.iter().any(|g| *g != 0.0) {
            out.push("gravity (simulate.gravity_*_m_per_s2)".to_string());
        }
    }
    out
}

/// The period and Floquet stability of one orbit: the columns the spin table
/// ([`PointSummary`]) and the `--param` table
/// ([`crate::branches_periodic_param::ParameterPoint`]) share, flattened into each.
#[derive(Debug, Serialize)]
pub struct OrbitStability {
    /// Period (s).
    pub period_s: f64,
    /// `|μ|` of the least-stable multiplier.
    pub least_stable_modulus: f64,
    /// Its kind: fold, flip or neimark-sacker.
    pub least_stable_kind: String,
    /// Every multiplier `[re, im]`.
    pub multipliers: Vec<[f64; 2]>,
    /// Multipliers outside the unit circle.
    pub unstable_count: usize,
    /// Stable orbit.
    pub stable: bool,
}

impl OrbitStability {
    /// The period and stability of `orbit`.
    pub fn of(orbit: &PeriodicOrbit) -> Self {
        let stability = &orbit.stability;
        Self {
            period_s: orbit.period,
            least_stable_modulus: stability.least_stable.norm(),
            least_stable_kind: stability.least_stable_kind.name().to_string(),
            multipliers: stability.multipliers.iter().map(|m| [m.re, m.im]).collect(),
            unstable_count: stability.unstable_count,
            stable: stability.is_stable(),
        }
    }
}

/// One point of the printed table.
#[derive(Debug, Serialize)]
pub struct PointSummary {
    /// Spin (rad/s).
    pub spin_rad_per_s: f64,
    /// Its period and stability.
    #[serde(flatten)]
    pub orbit: OrbitStability,
}

/// A unit-circle crossing.
#[derive(Debug, Serialize)]
pub struct CrossingSummary {
    /// fold, flip or neimark-sacker.
    pub kind: String,
    /// Spin (rad/s).
    pub spin_rad_per_s: f64,
    /// Period (s).
    pub period_s: f64,
    /// `arg μ` (rad).
    pub angle_rad: f64,
    /// Refined rather than interpolated.
    pub located: bool,
}

/// A stable run and what ends it at each side.
#[derive(Debug, Serialize)]
pub struct SegmentSummary {
    /// Lowest and highest spin (rad/s).
    pub spin_rad_per_s: [f64; 2],
    /// What ends it before its first and after its last point.
    pub ends: [String; 2],
}

/// One branch of periodic orbits.
#[derive(Debug, Serialize)]
pub struct PeriodicBranchSummary {
    /// How it was seeded.
    pub seed: String,
    /// Why the continuation ended.
    pub stop: String,
    /// Crossings of the unit circle.
    pub crossings: Vec<CrossingSummary>,
    /// Stable segments.
    pub stable_segments: Vec<SegmentSummary>,
    /// Every point.
    pub table: Vec<PointSummary>,
}

/// What `rubsim branches` prints (`--json`) on a model of periodic orbits.
#[derive(Debug, Serialize)]
pub struct PeriodicSummary {
    /// "periodic orbits by shooting".
    pub method: String,
    /// Why the circular branches do not apply.
    pub reasons: Vec<String>,
    /// synchronous or autonomous.
    pub forcing: String,
    /// Case name.
    pub case: String,
    /// The HDF5 file.
    pub output: String,
    /// Figures written (none: see `figure_note`).
    pub figures: Vec<String>,
    /// Why no figure was drawn.
    pub figure_note: String,
    /// Spin range (rad/s).
    pub spin_range_rad_per_s: [f64; 2],
    /// How `v_ε` was resolved.
    pub slip_rule: String,
    /// Integration steps per period.
    pub steps_per_period: usize,
    /// The branches.
    pub branches: Vec<PeriodicBranchSummary>,
    /// Seeds that gave no branch, with why.
    pub failed_seeds: Vec<String>,
}

/// The shooting model of `case` with its contact laws at `spin_min` (the sweep's rule:
/// a relative `v_ε` is taken at the lowest speed and held), and the slip rule's text.
pub fn periodic_model(
    case: &rub_config::Case,
    spin_min: f64,
) -> anyhow::Result<(PeriodicModel, String)> {
    let (options, slip_rule) = periodic_options(case, spin_min)?;
    let model = PeriodicModel::new(&case.system, &options)
        .map_err(|e| InputError(format!("branches (periodic orbits): {e}")))?;
    Ok((model, slip_rule))
}

/// The shooting options of `case` ([`periodic_model`]) and the slip rule's text.
pub fn periodic_options(
    case: &rub_config::Case,
    spin_min: f64,
) -> anyhow::Result<(PeriodicOptions, String)> {
    let laws: Vec<ContactLaw> = case.contact_laws(spin_min).map_err(InputError)?;
    if laws.iter().any(|law| law.friction().is_set_valued()) {
        return Err(InputError(format!(
            "contact_law.friction_law = \"coulomb\": periodic orbits by shooting ({}) need a regularised friction law (\"tanh\" or another smooth law)",
            reasons(case).join(", ")
        ))
        .into());
    }
    let slip_rule = format!(
        "v_eps = {:?} m/s at the lowest spin, held over the range (as in rubsim sweep)",
        laws.iter()
            .map(|law| law.friction().slip_scale().unwrap_or(f64::NAN))
            .collect::<Vec<_>>()
    );
    let simulate = case.simulate.as_ref();
    let options = PeriodicOptions {
        contact_laws: laws,
        slip: SlipScaling::Fixed,
        unbalances: simulate.map(|s| s.unbalances.clone()).unwrap_or_default(),
        gravity: simulate.map_or([0.0, 0.0], |s| s.gravity),
        reduction: simulate.map_or(rub_dynamics::Reduction::Full, |s| s.reduction),
        steps_per_period: DEFAULT_STEPS_PER_PERIOD,
    };
    Ok((options, slip_rule))
}

/// The traced branches of a periodic model, each with its seed's text.
pub struct Traced {
    /// The shooting model (forced or autonomous).
    pub model: PeriodicModel,
    /// Branches and how each was seeded.
    pub branches: Vec<(PeriodicBranch, String)>,
    /// Seeds that gave no branch, with why.
    pub failed_seeds: Vec<String>,
    /// How `v_ε` was resolved.
    pub slip_rule: String,
}

/// Forced: the synchronous orbit at the lowest spin (Newton from rest) continued up to
/// the highest. Autonomous: the isotropic average's circular branches carried onto the
/// model ([`crate::branches_autonomous::trace`]).
pub fn trace(case: &rub_config::Case, (spin_min, spin_max): (f64, f64)) -> anyhow::Result<Traced> {
    let (options, slip_rule) = periodic_options(case, spin_min)?;
    let mut model = PeriodicModel::new(&case.system, &options)
        .map_err(|e| InputError(format!("branches (periodic orbits): {e}")))?;
    if model.forcing() == Forcing::Autonomous {
        let found = crate::branches_autonomous::trace(
            case,
            (spin_min, spin_max),
            &options.contact_laws,
            &options,
            MAX_POINTS,
        )?;
        return Ok(Traced {
            model,
            branches: found.branches,
            failed_seeds: found.failed_seeds,
            slip_rule,
        });
    }
    model.set_natural_scales(spin_min);
    let rest = vec![0.0; model.state_dimension()];
    let start = solve_periodic(&mut model, &rest, 0.0, spin_min)
        .with_context(|| format!("synchronous orbit at {spin_min} rad/s (Newton from rest)"))?;
    let branch = trace_periodic(&mut model, &start, (spin_min, spin_max), 1.0, MAX_POINTS)
        .context("continuation of the periodic orbits in spin")?;
    let seed = format!("synchronous orbit at {spin_min} rad/s, Newton from rest");
    Ok(Traced {
        model,
        branches: vec![(branch, seed)],
        failed_seeds: Vec::new(),
        slip_rule,
    })
}

fn branch_summary(branch: &PeriodicBranch, seed: &str) -> PeriodicBranchSummary {
    PeriodicBranchSummary {
        seed: seed.to_string(),
        stop: stop_text(branch),
        crossings: branch
            .bifurcations
            .iter()
            .map(|b| CrossingSummary {
                kind: b.kind.name().to_string(),
                spin_rad_per_s: b.spin,
                period_s: b.period,
                angle_rad: b.angle,
                located: b.located,
            })
            .collect(),
        stable_segments: branch
            .segments
            .iter()
            .map(|s| SegmentSummary {
                spin_rad_per_s: [s.spins.0.min(s.spins.1), s.spins.0.max(s.spins.1)],
                ends: [s.ends.0.name().to_string(), s.ends.1.name().to_string()],
            })
            .collect(),
        table: branch
            .points
            .iter()
            .map(|p| PointSummary {
                spin_rad_per_s: p.spin,
                orbit: OrbitStability::of(p),
            })
            .collect(),
    }
}

fn stop_text(branch: &PeriodicBranch) -> String {
    match &branch.failure {
        Some(message) => format!("{:?}: {message}", branch.stop),
        None => format!("{:?}", branch.stop),
    }
}

fn columns(
    summary: &PeriodicBranchSummary,
    branch: &PeriodicBranch,
) -> rub_io::periodic_branches::PeriodicColumns {
    let n_state = branch.points.first().map_or(0, |p| p.state.len());
    let n_multipliers = branch
        .points
        .first()
        .map_or(0, |p| p.stability.multipliers.len());
    let flat = |f: fn(&[f64; 2]) -> f64| -> Vec<f64> {
        summary
            .table
            .iter()
            .flat_map(|p| p.orbit.multipliers.iter().map(f))
            .collect()
    };
    rub_io::periodic_branches::PeriodicColumns {
        seed: summary.seed.clone(),
        stop: summary.stop.clone(),
        spin: summary.table.iter().map(|p| p.spin_rad_per_s).collect(),
        period: summary.table.iter().map(|p| p.orbit.period_s).collect(),
        closure: branch.points.iter().map(|p| p.closure).collect(),
        stable: summary
            .table
            .iter()
            .map(|p| f64::from(u8::from(p.orbit.stable)))
            .collect(),
        unstable_count: summary
            .table
            .iter()
            .map(|p| p.orbit.unstable_count as f64)
            .collect(),
        least_stable_modulus: summary
            .table
            .iter()
            .map(|p| p.orbit.least_stable_modulus)
            .collect(),
        least_stable_angle: branch
            .points
            .iter()
            .map(|p| p.stability.least_stable.arg())
            .collect(),
        least_stable_kind: summary
            .table
            .iter()
            .map(|p| p.orbit.least_stable_kind.clone())
            .collect(),
        n_multipliers,
        multipliers_real: flat(|m| m[0]),
        multipliers_imag: flat(|m| m[1]),
        n_state,
        state: branch
            .points
            .iter()
            .flat_map(|p| p.state.iter().copied())
            .collect(),
        crossing_kind: summary.crossings.iter().map(|c| c.kind.clone()).collect(),
        crossing_spin: summary.crossings.iter().map(|c| c.spin_rad_per_s).collect(),
        crossing_period: summary.crossings.iter().map(|c| c.period_s).collect(),
        crossing_angle: summary.crossings.iter().map(|c| c.angle_rad).collect(),
        crossing_located: summary
            .crossings
            .iter()
            .map(|c| f64::from(u8::from(c.located)))
            .collect(),
        segment_spin: summary
            .stable_segments
            .iter()
            .flat_map(|s| s.spin_rad_per_s)
            .collect(),
        segment_ends: summary
            .stable_segments
            .iter()
            .map(|s| s.ends.join("; "))
            .collect(),
    }
}

/// Traces the periodic orbits of `case` in spin, writes them to `output` and returns
/// what `rubsim branches` prints.
pub fn execute(
    case: &rub_config::Case,
    output: &std::path::Path,
    options: &BranchesOptions,
) -> anyhow::Result<PeriodicSummary> {
    let range = crate::branches::spin_range(case, options.spin_min, options.spin_max)?;
    let traced = trace(case, range)?;
    let slip_rule = traced.slip_rule.clone();
    let forcing = match traced.model.forcing() {
        Forcing::Synchronous => "synchronous (unbalance, T = 2 pi / spin)",
        Forcing::Autonomous => "autonomous (free period)",
    };
    let summaries: Vec<PeriodicBranchSummary> = traced
        .branches
        .iter()
        .map(|(branch, seed)| branch_summary(branch, seed))
        .collect();
    let content = rub_io::periodic_branches::PeriodicContent {
        method: METHOD.to_string(),
        reasons: reasons(case),
        forcing: forcing.to_string(),
        slip_rule: slip_rule.clone(),
        steps_per_period: DEFAULT_STEPS_PER_PERIOD as f64,
        branches: summaries
            .iter()
            .zip(&traced.branches)
            .map(|(summary, (branch, _))| columns(summary, branch))
            .collect(),
    };
    let file = options.run.create_output("branches", case, output)?;
    rub_io::periodic_branches::write_periodic_branches(&file, &content)?;
    let written = file.finish()?;
    let figure_note = if options.run.figures {
        "no bifurcation figure: the figure draws circular branches only; the periodic orbits are in the HDF5 file".to_string()
    } else {
        "figures off".to_string()
    };
    Ok(PeriodicSummary {
        method: METHOD.to_string(),
        reasons: content.reasons,
        forcing: content.forcing,
        case: case.name.clone(),
        output: written.display().to_string(),
        figures: Vec::new(),
        figure_note,
        spin_range_rad_per_s: [range.0, range.1],
        slip_rule,
        steps_per_period: DEFAULT_STEPS_PER_PERIOD,
        branches: summaries,
        failed_seeds: traced.failed_seeds,
    })
}
