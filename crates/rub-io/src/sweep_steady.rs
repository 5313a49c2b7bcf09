//! The steady-branch prediction stored with each sweep record: the predicted
//! jump-up and jump-down of the model's stable steady whirl and whip (rub-steady), the
//! spin intervals where stable steady solutions coexist, why there is no prediction when
//! there is none, and, for `start = "steady"`, the branch each speed started on. Kept in
//! its own subgroup `/sweep/jobs/job_NNNNN/steady` (layout in docs/output.md) so the
//! record's own columns stay as they were; files written before it read as "not stored".

use rub_sweep::{SteadyOutcome, SweepResult};

use crate::h5::{write_string_attr, write_strings, write_vector};
use crate::sweep::{check_rows, read_scalar, read_string_attr, read_strings, read_vector};

/// The message of a record read from a file written before the prediction existed.
pub const NOT_STORED: &str = "not stored (file written before the steady prediction)";

/// One side's predicted jumps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PredictedJumps {
    /// Spin (rad/s) where the regime ends on the stable segment.
    pub spin: Vec<f64>,
    /// Spin (rad/s) where the stable segment ends on that side.
    pub stable_until: Vec<f64>,
    /// "continuous", "fold", "loss-of-stability" or "branch-end".
    pub kind: Vec<String>,
}

/// The steady prediction's verdicts at each friction level (`steady/convergence`): one
/// row per verdict of each level (configured `v_ε`, `v_ε/10`, exact limit).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvergenceColumns {
    /// "" when traced, else why not ("off (…)", the solver's message, [`NOT_STORED`]).
    pub message: String,
    /// Spin tolerance (rad/s) within which verdicts of two levels match (NaN: none).
    pub spin_tolerance: f64,
    /// Level of the row ("configured", "v_eps/10", "exact").
    pub level: Vec<String>,
    /// "stable", "jump-up", "jump-down" or "coexistence".
    pub what: Vec<String>,
    /// `[Ω_min, Ω_max]` of the verdict (rad/s; a jump's spin twice).
    pub spin_min: Vec<f64>,
    /// See `spin_min`.
    pub spin_max: Vec<f64>,
    /// The verdict as the table prints it (kind, regimes, seed).
    pub verdict: Vec<String>,
    /// 1 when some other level has no matching verdict, else 0.
    pub changed: Vec<f64>,
    /// The levels without a match, comma-separated ("" when unchanged).
    pub missing_at: Vec<String>,
}

impl ConvergenceColumns {
    fn from_prediction(
        convergence: &Result<rub_sweep::steady::ConvergencePrediction, String>,
    ) -> Self {
        let prediction = match convergence {
            Ok(prediction) => prediction,
            Err(message) => {
                return Self {
                    message: message.clone(),
                    spin_tolerance: f64::NAN,
                    ..Default::default()
                }
            }
        };
        let mut c = Self {
            spin_tolerance: prediction.spin_tolerance,
            ..Default::default()
        };
        for level in &prediction.levels {
            for flagged in &level.verdicts {
                let (lo, hi) = flagged.verdict.spins();
                c.level.push(level.level.name().to_string());
                c.what.push(flagged.verdict.what().to_string());
                c.spin_min.push(lo);
                c.spin_max.push(hi);
                c.verdict.push(flagged.verdict.describe());
                c.changed.push(if flagged.missing_at.is_empty() {
                    0.0
                } else {
                    1.0
                });
                c.missing_at.push(
                    flagged
                        .missing_at
                        .iter()
                        .map(|l| l.name())
                        .collect::<Vec<_>>()
                        .join(", "),
                );
            }
        }
        c
    }

    fn without(message: &str) -> Self {
        Self {
            message: message.into(),
            spin_tolerance: f64::NAN,
            ..Default::default()
        }
    }

    fn write(&self, steady: &hdf5::Group) -> hdf5::Result<()> {
        let group = steady.create_group("convergence")?;
        write_string_attr(&group, "message", &self.message)?;
        write_vector(&group, "spin_tolerance", &[self.spin_tolerance], "rad/s")?;
        write_strings(&group, "level", &self.level)?;
        write_strings(&group, "what", &self.what)?;
        write_vector(&group, "spin_min", &self.spin_min, "rad/s")?;
        write_vector(&group, "spin_max", &self.spin_max, "rad/s")?;
        write_strings(&group, "verdict", &self.verdict)?;
        write_vector(&group, "changed", &self.changed, "1")?;
        write_strings(&group, "missing_at", &self.missing_at)
    }

    fn read(steady: &hdf5::Group) -> hdf5::Result<Self> {
        if !steady.link_exists("convergence") {
            return Ok(Self {
                message: NOT_STORED.into(),
                spin_tolerance: f64::NAN,
                ..Default::default()
            });
        }
        let group = steady.group("convergence")?;
        let (vector, strings) = (
            |name: &str| read_vector(&group, name),
            |name: &str| read_strings(&group, name),
        );
        let c = Self {
            message: read_string_attr(&group, "message")?,
            spin_tolerance: read_scalar(&group, "spin_tolerance")?,
            level: strings("level")?,
            what: strings("what")?,
            spin_min: vector("spin_min")?,
            spin_max: vector("spin_max")?,
            verdict: strings("verdict")?,
            changed: vector("changed")?,
            missing_at: strings("missing_at")?,
        };
        check_rows(
            "steady/convergence",
            ("level", c.level.len()),
            &[
                ("what", c.what.len()),
                ("spin_min", c.spin_min.len()),
                ("spin_max", c.spin_max.len()),
                ("verdict", c.verdict.len()),
                ("changed", c.changed.len()),
                ("missing_at", c.missing_at.len()),
            ],
        )?;
        Ok(c)
    }
}

/// Every settled speed against the steady branches (`steady/branch_check`, one row per
/// completed speed, `rub_sweep::branch_check`); empty when no branches were traced or the
/// file was written before the check existed.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchCheckColumns {
    /// `d_leave` (dimensionless): the departure at which a state has left its branch.
    pub departure_distance: f64,
    /// Branch index the settled state is on (NaN: on no traced branch).
    pub branch: Vec<f64>,
    /// That branch's regime ("whirl", "whip", "mixed"; "" on no branch).
    pub regime: Vec<String>,
    /// 1 when the linearisation calls the branch unstable, 0 when stable, NaN on no branch.
    pub unstable: Vec<f64>,
    /// Largest real part of the branch's eigenvalues at the speed (1/s).
    pub growth_rate: Vec<f64>,
    /// `d_now`: the measured distance of the state from the branch (dimensionless).
    pub distance: Vec<f64>,
    /// `ln(d_leave/d_now)/growth_rate` (s) on an unstable branch (`+∞` at `d_now = 0`), NaN
    /// otherwise.
    pub time_to_leave: Vec<f64>,
}

impl Default for BranchCheckColumns {
    /// No rows; `departure_distance` NaN, as an empty check is written and read.
    fn default() -> Self {
        Self {
            departure_distance: f64::NAN,
            branch: Vec::new(),
            regime: Vec::new(),
            unstable: Vec::new(),
            growth_rate: Vec::new(),
            distance: Vec::new(),
            time_to_leave: Vec::new(),
        }
    }
}

impl BranchCheckColumns {
    fn from_result(result: &SweepResult) -> Self {
        Self::from_checks(&result.branch_checks)
    }

    /// The columns of one check per row (`None`: on no branch).
    pub(crate) fn from_checks(checks: &[Option<rub_sweep::BranchCheck>]) -> Self {
        let mut c = Self::default();
        if !checks.is_empty() {
            c.departure_distance = rub_sweep::DEPARTURE_DISTANCE;
        }
        for check in checks {
            match check {
                Some(check) => {
                    c.branch.push(check.branch as f64);
                    c.regime.push(check.regime.name().to_string());
                    c.unstable.push(f64::from(u8::from(check.is_unstable())));
                    c.growth_rate.push(check.growth_rate);
                    c.distance.push(check.distance);
                    c.time_to_leave.push(check.time_to_leave);
                }
                None => {
                    c.branch.push(f64::NAN);
                    c.regime.push(String::new());
                    c.unstable.push(f64::NAN);
                    c.growth_rate.push(f64::NAN);
                    c.distance.push(f64::NAN);
                    c.time_to_leave.push(f64::NAN);
                }
            }
        }
        c
    }

    /// Writes the group `branch_check` into `parent`.
    pub(crate) fn write(&self, parent: &hdf5::Group) -> hdf5::Result<()> {
        let group = parent.create_group("branch_check")?;
        write_vector(
            &group,
            "departure_distance",
            &[self.departure_distance],
            "1",
        )?;
        write_vector(&group, "branch", &self.branch, "1")?;
        write_strings(&group, "regime", &self.regime)?;
        write_vector(&group, "unstable", &self.unstable, "1")?;
        write_vector(&group, "growth_rate", &self.growth_rate, "1/s")?;
        write_vector(&group, "distance", &self.distance, "1")?;
        write_vector(&group, "time_to_leave", &self.time_to_leave, "s")
    }

    fn read(steady: &hdf5::Group) -> hdf5::Result<Self> {
        if !steady.link_exists("branch_check") {
            return Ok(Self::default());
        }
        let group = steady.group("branch_check")?;
        let vector = |name: &str| read_vector(&group, name);
        let c = Self {
            departure_distance: read_scalar(&group, "departure_distance")?,
            branch: vector("branch")?,
            regime: read_strings(&group, "regime")?,
            unstable: vector("unstable")?,
            growth_rate: vector("growth_rate")?,
            distance: vector("distance")?,
            time_to_leave: vector("time_to_leave")?,
        };
        check_rows(
            "steady/branch_check",
            ("branch", c.branch.len()),
            &[
                ("regime", c.regime.len()),
                ("unstable", c.unstable.len()),
                ("growth_rate", c.growth_rate.len()),
                ("distance", c.distance.len()),
                ("time_to_leave", c.time_to_leave.len()),
            ],
        )?;
        Ok(c)
    }
}

/// The steady prediction of one record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SteadyColumns {
    /// Which method made the prediction: "circular branches" or "periodic orbits by
    /// shooting" (attribute `method`; read as "circular branches" from files without it,
    /// which only that method wrote); "" when there is no prediction.
    pub method: String,
    /// Number of branches traced (NaN when there is no prediction).
    pub branches: f64,
    /// Rising: where a stable steady whirl ends.
    pub jump_up: PredictedJumps,
    /// Falling: where a stable steady whip ends.
    pub jump_down: PredictedJumps,
    /// `[min, max]` spin intervals (rad/s) with two or more stable steady solutions.
    pub coexistence: Vec<[f64; 2]>,
    /// "" when predicted, else "out of scope: …", "failed: …", "off (…)" or [`NOT_STORED`].
    pub message: String,
    /// `start = "steady"`: branch index each speed started on (NaN: no stable steady
    /// solution there, the rolling fallback); empty for other starts.
    pub start_branch: Vec<f64>,
    /// The verdicts at each friction level (`steady/convergence`).
    pub convergence: ConvergenceColumns,
    /// Each settled speed against the branches (`steady/branch_check`).
    pub branch_check: BranchCheckColumns,
}

impl SteadyColumns {
    /// The columns of a finished sweep.
    pub fn from_result(result: &SweepResult) -> Self {
        let start_branch = result
            .steady_starts
            .iter()
            .map(|b| b.map_or(f64::NAN, |b| b as f64))
            .collect();
        let jumps = |jumps: &[rub_sweep::steady::PredictedJump]| PredictedJumps {
            spin: jumps.iter().map(|j| j.spin).collect(),
            stable_until: jumps.iter().map(|j| j.stable_until).collect(),
            kind: jumps.iter().map(|j| j.kind.name().to_string()).collect(),
        };
        match &result.steady {
            SteadyOutcome::Predicted(p) => Self {
                method: p.method.clone(),
                branches: p.branches as f64,
                jump_up: jumps(&p.jump_up),
                jump_down: jumps(&p.jump_down),
                coexistence: p.coexistence.iter().map(|c| [c.0, c.1]).collect(),
                message: String::new(),
                start_branch,
                convergence: ConvergenceColumns::from_prediction(&p.convergence),
                branch_check: BranchCheckColumns::from_result(result),
            },
            SteadyOutcome::OutOfScope(reason) => Self {
                branches: f64::NAN,
                message: format!("out of scope: {reason}"),
                start_branch,
                convergence: ConvergenceColumns::without("no steady prediction"),
                ..Default::default()
            },
            SteadyOutcome::Off => Self {
                branches: f64::NAN,
                message: "off (sweep.steady_prediction = false)".into(),
                start_branch,
                convergence: ConvergenceColumns::without("no steady prediction"),
                ..Default::default()
            },
            SteadyOutcome::Failed(reason) => Self {
                branches: f64::NAN,
                message: format!("failed: {reason}"),
                start_branch,
                convergence: ConvergenceColumns::without("no steady prediction"),
                ..Default::default()
            },
        }
    }

    /// Writes the subgroup `steady` of a record group.
    pub(crate) fn write(&self, record: &hdf5::Group) -> hdf5::Result<()> {
        let group = record.create_group("steady")?;
        write_string_attr(&group, "message", &self.message)?;
        write_string_attr(&group, "method", &self.method)?;
        write_vector(&group, "branches", &[self.branches], "1")?;
        for (name, jumps) in [("jump_up", &self.jump_up), ("jump_down", &self.jump_down)] {
            write_vector(&group, name, &jumps.spin, "rad/s")?;
            write_vector(
                &group,
                &format!("{name}_stable_until"),
                &jumps.stable_until,
                "rad/s",
            )?;
            write_strings(&group, &format!("{name}_kind"), &jumps.kind)?;
        }
        let flat: Vec<f64> = self.coexistence.iter().flatten().copied().collect();
        write_vector(&group, "coexistence", &flat, "rad/s")?;
        write_vector(&group, "start_branch", &self.start_branch, "1")?;
        self.convergence.write(&group)?;
        self.branch_check.write(&group)
    }

    /// Reads the subgroup `steady` of a record group ([`NOT_STORED`] when absent).
    pub(crate) fn read(record: &hdf5::Group) -> hdf5::Result<Self> {
        if !record.link_exists("steady") {
            return Ok(Self {
                branches: f64::NAN,
                message: NOT_STORED.into(),
                convergence: ConvergenceColumns::without(NOT_STORED),
                ..Default::default()
            });
        }
        let group = record.group("steady")?;
        let (vector, strings) = (
            |name: &str| read_vector(&group, name),
            |name: &str| read_strings(&group, name),
        );
        let jumps = |name: &str| -> hdf5::Result<PredictedJumps> {
            Ok(PredictedJumps {
                spin: vector(name)?,
                stable_until: vector(&format!("{name}_stable_until"))?,
                kind: strings(&format!("{name}_kind"))?,
            })
        };
        let flat = vector("coexistence")?;
        if flat.len() % 2 != 0 {
            return Err(hdf5::Error::from(format!(
                "dataset steady/coexistence holds {} values, not pairs",
                flat.len()
            )));
        }
        let message = read_string_attr(&group, "message")?;
        let method = if group.attr_names()?.iter().any(|name| name == "method") {
            read_string_attr(&group, "method")?
        } else if message.is_empty() {
            rub_sweep::steady::METHOD.to_string()
        } else {
            String::new()
        };
        Ok(Self {
            method,
            branches: read_scalar(&group, "branches")?,
            jump_up: jumps("jump_up")?,
            jump_down: jumps("jump_down")?,
            coexistence: flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            message,
            start_branch: vector("start_branch")?,
            convergence: ConvergenceColumns::read(&group)?,
            branch_check: BranchCheckColumns::read(&group)?,
        })
    }
}
