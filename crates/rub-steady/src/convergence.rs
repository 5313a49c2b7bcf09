//! Convergence in the friction regularisation as a reported fact: the verdicts of the
//! steady branches (which branch is stable over which spins, the predicted jumps with their
//! kinds, the coexistence intervals) at the configured `v_ε`, at `v_ε/10` and in the exact
//! (set-valued) Coulomb limit ([`crate::coulomb`]), and every verdict that changes between
//! them (docs/analytic.md, "The exact friction limit").
//!
//! Two verdicts match when they are of the same kind (the same seed for a stable interval,
//! the same jump kind, any criticality of a smooth Hopf point) and their spins agree
//! within the caller's `spin_tolerance` (rad/s; `rubsim branches` uses one speed step of
//! the case's sweep). No IO.

use rub_dynamics::{ContactLaw, FrictionLaw};
use rub_model::System;

use crate::branches::{
    phase_degrees, trace_branches, trace_branches_deciding, BranchReport, BranchRequest,
    PredictedJump, Seed,
};
use crate::coulomb::{trace_exact_branches, Transition};
use crate::error::Result;
use crate::model::SlipScaling;

/// One level of the friction regularisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionLevel {
    /// The laws as configured.
    Configured,
    /// Every `v_ε` divided by 10.
    TenthSlipScale,
    /// Set-valued Coulomb friction (`v_ε → 0`) with the same normal laws.
    Exact,
}

impl FrictionLevel {
    /// Name for output ("configured", "v_eps/10", "exact").
    pub fn name(&self) -> &'static str {
        match self {
            FrictionLevel::Configured => "configured",
            FrictionLevel::TenthSlipScale => "v_eps/10",
            FrictionLevel::Exact => "exact",
        }
    }
}

/// The branches traced at one level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelReport {
    /// Which level.
    pub level: FrictionLevel,
    /// `v_ε` (m/s) per contact (`None`: the law has none, or the exact limit).
    pub slip_scales: Vec<Option<f64>>,
    /// The branches and their predictions.
    pub report: BranchReport,
    /// Label changes per branch (exact level only; empty otherwise).
    pub transitions: Vec<Vec<Transition>>,
}

/// One verdict of a level, in a form that compares across levels.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// A stable spin interval (rad/s) of a branch grown from `seed`, with the regimes on it.
    Stable {
        /// Seed label ("whirl 0°, 180°", "whip W = …").
        seed: String,
        /// `[Ω_min, Ω_max]` (rad/s).
        interval: (f64, f64),
        /// Regimes met on it, in order ("whirl", "whip", "mixed").
        regimes: Vec<String>,
    },
    /// A predicted jump-up.
    JumpUp {
        /// Spin (rad/s).
        spin: f64,
        /// Its kind ([`crate::JumpKind::name`]).
        kind: String,
    },
    /// A predicted jump-down.
    JumpDown {
        /// Spin (rad/s).
        spin: f64,
        /// Its kind.
        kind: String,
    },
    /// A coexistence interval (rad/s).
    Coexistence {
        /// `[Ω_min, Ω_max]`.
        interval: (f64, f64),
    },
}

/// `x` with 7 significant digits (spins of any scale: 0.03 or 13 rad/s).
fn significant(x: f64) -> String {
    let magnitude = if x == 0.0 {
        0
    } else {
        x.abs().log10().floor() as i32
    };
    let decimals = (6 - magnitude).clamp(0, 15) as usize;
    format!("{x:.decimals$}")
}

impl Verdict {
    /// What it is: "stable", "jump-up", "jump-down" or "coexistence".
    pub fn what(&self) -> &'static str {
        match self {
            Verdict::Stable { .. } => "stable",
            Verdict::JumpUp { .. } => "jump-up",
            Verdict::JumpDown { .. } => "jump-down",
            Verdict::Coexistence { .. } => "coexistence",
        }
    }

    /// `[Ω_min, Ω_max]` (rad/s); a jump's spin twice.
    pub fn spins(&self) -> (f64, f64) {
        match self {
            Verdict::Stable { interval, .. } | Verdict::Coexistence { interval } => *interval,
            Verdict::JumpUp { spin, .. } | Verdict::JumpDown { spin, .. } => (*spin, *spin),
        }
    }

    /// One-line description for tables.
    pub fn describe(&self) -> String {
        match self {
            Verdict::Stable {
                seed,
                interval,
                regimes,
            } => format!(
                "stable {}–{} rad/s ({}; {})",
                significant(interval.0),
                significant(interval.1),
                regimes.join(" → "),
                seed
            ),
            Verdict::JumpUp { spin, kind } => {
                format!("jump-up {} rad/s ({kind})", significant(*spin))
            }
            Verdict::JumpDown { spin, kind } => {
                format!("jump-down {} rad/s ({kind})", significant(*spin))
            }
            Verdict::Coexistence { interval } => format!(
                "coexistence {}–{} rad/s",
                significant(interval.0),
                significant(interval.1)
            ),
        }
    }

    fn matches(&self, other: &Verdict, tolerance: f64) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= tolerance;
        match (self, other) {
            (
                Verdict::Stable {
                    seed: a,
                    interval: x,
                    ..
                },
                Verdict::Stable {
                    seed: b,
                    interval: y,
                    ..
                },
            ) => a == b && close(x.0, y.0) && close(x.1, y.1),
            (Verdict::JumpUp { spin: a, kind: k }, Verdict::JumpUp { spin: b, kind: l })
            | (Verdict::JumpDown { spin: a, kind: k }, Verdict::JumpDown { spin: b, kind: l }) => {
                same_kind(k, l) && close(*a, *b)
            }
            (Verdict::Coexistence { interval: x }, Verdict::Coexistence { interval: y }) => {
                close(x.0, y.0) && close(x.1, y.1)
            }
            _ => false,
        }
    }
}

/// Whether two jump kinds match across levels: equal, or both a smooth Hopf point (its
/// criticality is decided at the configured level only; `hopf (nonsmooth)`, the exact
/// limit's cone edge, is a kind of its own).
fn same_kind(a: &str, b: &str) -> bool {
    let smooth_hopf = |k: &str| k.starts_with("hopf (") && k != "hopf (nonsmooth)";
    a == b || (smooth_hopf(a) && smooth_hopf(b))
}

/// A verdict of one level with no match at another.
#[derive(Debug, Clone, PartialEq)]
pub struct VerdictChange {
    /// The verdict.
    pub verdict: Verdict,
    /// The level it belongs to.
    pub level: FrictionLevel,
    /// The levels where it has no match.
    pub missing_at: Vec<FrictionLevel>,
}

/// The verdicts at every level and what changes between them.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceReport {
    /// Configured, `v_ε/10` (when the laws have a `v_ε`) and exact.
    pub levels: Vec<LevelReport>,
    /// The verdicts of each level, same order.
    pub verdicts: Vec<Vec<Verdict>>,
    /// Every verdict that some other level does not have.
    pub changes: Vec<VerdictChange>,
    /// The tolerance (rad/s) within which spins match.
    pub spin_tolerance: f64,
}

/// A level's verdicts, each with the levels at which it has no match.
pub type FlaggedVerdicts<'a> = Vec<(&'a Verdict, Vec<FrictionLevel>)>;

impl ConvergenceReport {
    /// The levels at which `verdict`, a verdict of `level`, has no match (none when
    /// every level has it).
    pub fn missing_at(&self, level: FrictionLevel, verdict: &Verdict) -> Vec<FrictionLevel> {
        self.changes
            .iter()
            .filter(|change| change.level == level && &change.verdict == verdict)
            .flat_map(|change| change.missing_at.iter().copied())
            .collect()
    }

    /// Each level with its verdicts, each verdict beside the levels at which it has no
    /// match ([`Self::missing_at`]).
    pub fn flagged(&self) -> impl Iterator<Item = (&LevelReport, FlaggedVerdicts<'_>)> + '_ {
        self.levels
            .iter()
            .zip(&self.verdicts)
            .map(move |(level, verdicts)| {
                let flagged = verdicts
                    .iter()
                    .map(|verdict| (verdict, self.missing_at(level.level, verdict)))
                    .collect();
                (level, flagged)
            })
    }
}

/// Seed label used to compare stable intervals across levels.
pub fn seed_label(seed: &Seed) -> String {
    match seed {
        Seed::Whirl { phases } => format!("whirl seed {}", phase_degrees(phases)),
        Seed::Whip { phases, .. } => format!("whip seed {}", phase_degrees(phases)),
        Seed::BranchPoint { branch, spin } => {
            format!("switched from branch {branch} at {spin:.6} rad/s")
        }
    }
}

/// The verdicts of a report.
pub fn verdicts(report: &BranchReport) -> Vec<Verdict> {
    let mut out = Vec::new();
    for segment in &report.stable_segments {
        let branch = &report.branches[segment.branch];
        let mut regimes: Vec<String> = Vec::new();
        for point in &branch.points[segment.points.0..=segment.points.1] {
            let name = point.solution.regime().name().to_string();
            if regimes.last() != Some(&name) {
                regimes.push(name);
            }
        }
        out.push(Verdict::Stable {
            seed: seed_label(&branch.seed),
            interval: segment.spin_interval,
            regimes,
        });
    }
    let jump = |jump: &PredictedJump| (jump.spin, jump.kind.name().to_string());
    for (spin, kind) in report.jump_up.iter().map(jump) {
        out.push(Verdict::JumpUp { spin, kind });
    }
    for (spin, kind) in report.jump_down.iter().map(jump) {
        out.push(Verdict::JumpDown { spin, kind });
    }
    for interval in &report.coexistence {
        out.push(Verdict::Coexistence {
            interval: *interval,
        });
    }
    out
}

/// `law` with its `v_ε` divided by `factor` (`None` for a law without one).
fn scaled_slip(law: &ContactLaw, factor: f64) -> Result<Option<ContactLaw>> {
    let friction = match *law.friction() {
        FrictionLaw::Tanh { slip_scale } => FrictionLaw::Tanh {
            slip_scale: slip_scale / factor,
        },
        FrictionLaw::LinearSaturated { slip_scale } => FrictionLaw::LinearSaturated {
            slip_scale: slip_scale / factor,
        },
        FrictionLaw::Stribeck {
            slip_scale,
            stribeck_speed,
            static_to_kinetic,
        } => FrictionLaw::Stribeck {
            slip_scale: slip_scale / factor,
            stribeck_speed,
            static_to_kinetic,
        },
        FrictionLaw::ElasticPlastic { .. } | FrictionLaw::Coulomb => return Ok(None),
    };
    Ok(Some(ContactLaw::new(*law.normal(), friction)?))
}

/// The branches of `system` at the configured laws (`v_ε` fixed, as `rubsim branches`
/// holds it over the range), at `v_ε/10` and in the exact limit, their verdicts, and the
/// verdicts that change. `configured` may pass an already traced report of the
/// configured laws (it is traced here otherwise).
pub fn three_level_branches(
    system: &System,
    laws: &[ContactLaw],
    request: &BranchRequest,
    spin_tolerance: f64,
    configured: Option<BranchReport>,
) -> Result<ConvergenceReport> {
    let slip_scales = |laws: &[ContactLaw]| -> Vec<Option<f64>> {
        laws.iter().map(|l| l.friction().slip_scale()).collect()
    };
    if laws.iter().all(|law| law.friction().is_set_valued()) {
        // Set-valued friction is the exact limit itself: one level, nothing to compare.
        let (report, transitions) = match configured {
            Some(report) => {
                let transitions = vec![Vec::new(); report.branches.len()];
                (report, transitions)
            }
            None => {
                let exact = trace_exact_branches(system, laws, request)?;
                (exact.report, exact.transitions)
            }
        };
        let level = LevelReport {
            level: FrictionLevel::Exact,
            slip_scales: vec![None; laws.len()],
            report,
            transitions,
        };
        return Ok(ConvergenceReport {
            verdicts: vec![verdicts(&level.report)],
            levels: vec![level],
            changes: Vec::new(),
            spin_tolerance,
        });
    }
    let configured = match configured {
        Some(report) => report,
        None => trace_branches(system, laws, SlipScaling::Fixed, request)?,
    };
    let mut levels = vec![LevelReport {
        level: FrictionLevel::Configured,
        slip_scales: slip_scales(laws),
        report: configured,
        transitions: Vec::new(),
    }];
    let tenth: Option<Vec<ContactLaw>> = laws
        .iter()
        .map(|law| scaled_slip(law, 10.0))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .collect();
    if let Some(tenth) = tenth {
        levels.push(LevelReport {
            level: FrictionLevel::TenthSlipScale,
            slip_scales: slip_scales(&tenth),
            // Hopf criticality is decided at the configured level only (its cost:
            // crate::criticality); verdicts match across the Hopf kinds ([`same_kind`]).
            report: trace_branches_deciding(system, &tenth, SlipScaling::Fixed, request, false)?,
            transitions: Vec::new(),
        });
    }
    let exact = trace_exact_branches(system, laws, request)?;
    levels.push(LevelReport {
        level: FrictionLevel::Exact,
        slip_scales: vec![None; laws.len()],
        report: exact.report,
        transitions: exact.transitions,
    });
    let all: Vec<Vec<Verdict>> = levels.iter().map(|l| verdicts(&l.report)).collect();
    let mut changes = Vec::new();
    for (idx, level) in levels.iter().enumerate() {
        for verdict in &all[idx] {
            let missing_at: Vec<FrictionLevel> = levels
                .iter()
                .enumerate()
                .filter(|(other, _)| *other != idx)
                .filter(|(other, _)| {
                    !all[*other]
                        .iter()
                        .any(|v| v.matches(verdict, spin_tolerance))
                })
                .map(|(_, l)| l.level)
                .collect();
            if !missing_at.is_empty() {
                changes.push(VerdictChange {
                    verdict: verdict.clone(),
                    level: level.level,
                    missing_at,
                });
            }
        }
    }
    Ok(ConvergenceReport {
        levels,
        verdicts: all,
        changes,
        spin_tolerance,
    })
}
