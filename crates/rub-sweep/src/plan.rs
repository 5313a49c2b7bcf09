//! Sweep plans as validated data: the speed lists and settling rules of one sweep
//! ([`SweepSettings`]), one grid point's model ([`SweepCase`]), the cartesian product of
//! parameter axes ([`MapPlan`]) and the list of independent jobs it expands to
//! ([`SweepJob`], one per grid point and direction), and deterministic sharding.
//!
//! What an axis *means* (μ, clearance, CG station, …) is not known here: the caller's
//! [`CaseBuilder`] turns a [`GridPoint`]'s values into a [`SweepCase`]. Job ids come from
//! the grid index only, `job_id = grid_idx · n_directions + direction_idx`, so they do not
//! depend on sharding, resuming or thread count. Units SI; speeds in rad/s.

use rub_dynamics::analysis::MIN_WINDOW_SAMPLES;
use rub_dynamics::{
    ContactLaw, EquationsOfMotion, IntegratorOptions, ModelOptions, Reduction, SpinProfile,
    Unbalance,
};
use rub_model::rules::{require_non_negative, require_positive};
use rub_model::System;

use crate::error::{Result, SweepError};

/// Most grid points of one map (the product of the axis lengths): every grid point's
/// model is built and kept while the map runs.
pub const MAX_GRID_POINTS: usize = 100_000;

/// Most parameter axes of one map.
pub const MAX_AXES: usize = 16;

/// Most speeds of one sweep direction (`[sweep] spin_steps` allows as many).
pub const MAX_SPEEDS: usize = 100_000;

/// Most stored spectrum bins (`[sweep] spectrum_bins` allows as many).
pub const MAX_SPECTRUM_BINS: usize = 65_536;

/// Direction of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Direction {
    /// Rising spin (speed-up).
    Up,
    /// Falling spin (speed-down).
    Down,
}

impl Direction {
    /// "up" or "down".
    pub fn name(&self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// Settling of a stepped sweep at each speed (physics.md §4: settle well above
/// `1/(ζ_p ω_p)`).
///
/// The motion is integrated in check windows of `check_window` s; after each window its
/// mean precession `ω` and mean `|d|` at every contact are compared with the previous
/// window's. Settling stops at the first window end `t ≥ min_settle_time` where both
/// changed by at most `stationarity_tolerance` (`|Δω| ≤ tol·|ω|`, `|Δ|d|| ≤ tol·C`), or at the
/// first window end `t ≥ max_settle_time` (so the longest settle is `max_settle_time`
/// rounded up to whole check windows). Then the record window is integrated and analysed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleSettings {
    /// Least settle time per speed (s), ≥ 0.
    pub min_settle_time: f64,
    /// Largest settle time per speed (s), ≥ `min_settle_time`.
    pub max_settle_time: f64,
    /// Check window length (s), > 0; must hold at least 16 output samples.
    pub check_window: f64,
    /// Relative change allowed between successive check windows (dimensionless), > 0.
    pub stationarity_tolerance: f64,
}

/// How the spin moves from one listed speed to the next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepMode {
    /// Constant spin at each listed speed: settle, then record.
    Stepped(SettleSettings),
    /// A continuous ramp at `ramp_rate` (rad/s²) between successive listed speeds; the first
    /// speed is settled as in the stepped mode, and each later speed is analysed over the
    /// last `record_window` s of the ramp segment that ends at it (spin varies by
    /// `ramp_rate · record_window` across that window). For comparison with run-up and
    /// run-down experiments; quasi-static ramps overshoot transitions (physics.md §4).
    Ramp {
        /// `|dΩ/dt|` (rad/s²), > 0.
        ramp_rate: f64,
        /// Settling at the first speed.
        initial_settle: SettleSettings,
    },
}

/// Where a sweep starts, at its first speed.
#[derive(Debug, Clone, PartialEq)]
pub enum StartState {
    /// At rest except for a displacement `d = perturbation` (m) along +x at contact 1 and
    /// `d = (1 + imperfection) perturbation` at contacts 2.. (minimum-norm displacement of
    /// the coordinates), zero velocity.
    Rest {
        /// Relative displacement at the contacts (m), finite, may be 0.
        perturbation: f64,
        /// Relative amplitude imperfection ε of contacts 2.. (finite, >= 0; 0 = every
        /// contact displaced alike).
        imperfection: f64,
    },
    /// The backward rolling orbit with rigid contact at `W = RCl·Ω` of the first speed
    /// (rolling at contact 1 when `R/C` differs): `|d_j| = C_j` with phases `φ_j`, forces
    /// `f = A⁻¹c`, coordinates `q = Z(ω, Ω)⁻¹ Bᵀ f` (physics.md §2.2), velocity `iωq`.
    Rolling {
        /// Phase `φ_j` of each contact (rad); empty = all in phase (0).
        phases: Vec<f64>,
    },
    /// Every speed from the stable steady solution of the compliant model at that speed
    /// (`crate::steady`): rising sweeps prefer whirl, falling sweeps whip. The speeds are
    /// then independent of each other and run in parallel. A speed with no stable steady
    /// solution starts from the `Rolling` orbit with `phases` at that speed (the
    /// fallback, recorded per speed). Stepped mode only; the case must be in the steady
    /// solver's scope (`crate::steady::steady_scope`) or carry an unbalance, whose speeds
    /// start from the stable synchronous periodic orbit (`crate::periodic`; the fallback
    /// there is rest).
    Steady {
        /// Phases `φ_j` (rad) of the fallback rolling orbit; empty = all in phase.
        phases: Vec<f64>,
    },
}

/// The fixed-grid full spectrum stored per speed (for a cascade figure).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumSettings {
    /// Number of frequency bins (0 stores none).
    pub bins: usize,
    /// The bins span `[−max_frequency, +max_frequency]` (rad/s) evenly, ends included.
    pub max_frequency: f64,
}

/// The analytic comparison's search range and grids (rigid contact, physics.md §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyticSettings {
    /// Lowest backward precession searched (rad/s); `None`: `0.5 · min RCl · min Ω`.
    pub min_backward_precession: Option<f64>,
    /// Highest backward precession searched (rad/s); `None`: `1.5 · max RCl · max Ω`.
    pub max_backward_precession: Option<f64>,
    /// Whirl scan points, ≥ 2.
    pub whirl_points: usize,
    /// Whip search `W` points, ≥ 2.
    pub whip_precession_points: usize,
    /// Whip search phase points (two or more contacts), ≥ 4.
    pub whip_phase_points: usize,
    /// Trace the steady branches of the model beside the sweep (`crate::steady`).
    pub steady_prediction: bool,
}

impl Default for AnalyticSettings {
    /// 2000 whirl points and 400 × 24 whip points: band edges are refined by Brent, so the
    /// grids only need to separate roots (their spacing `~10⁻³ W`).
    fn default() -> Self {
        Self {
            min_backward_precession: None,
            max_backward_precession: None,
            whirl_points: 2000,
            whip_precession_points: 400,
            whip_phase_points: 24,
            steady_prediction: true,
        }
    }
}

/// Everything about how one sweep runs, shared by every grid point of a map.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSettings {
    /// Speeds of the up sweep (rad/s), strictly ascending; empty = no up sweep.
    pub up_speeds: Vec<f64>,
    /// Speeds of the down sweep (rad/s), strictly descending; empty = no down sweep.
    pub down_speeds: Vec<f64>,
    /// Stepped or ramp.
    pub mode: SweepMode,
    /// Record (analysis) window per speed (s), > 0.
    pub record_window: f64,
    /// Start state of each sweep.
    pub start: StartState,
    /// The stored spectrum.
    pub spectrum: SpectrumSettings,
    /// The analytic comparison.
    pub analytic: AnalyticSettings,
}

fn check_speeds(what: &str, speeds: &[f64], direction: Direction) -> Result<()> {
    for (index, &value) in speeds.iter().enumerate() {
        if !value.is_finite() {
            return Err(SweepError::NonFinite {
                what: what.into(),
                index,
                value,
            });
        }
        if index > 0 {
            let previous = speeds[index - 1];
            let ordered = match direction {
                Direction::Up => value > previous,
                Direction::Down => value < previous,
            };
            if !ordered {
                return Err(SweepError::NotMonotonic {
                    what: what.into(),
                    index,
                    previous,
                    value,
                    direction: direction.name().into(),
                    order: match direction {
                        Direction::Up => "ascending".into(),
                        Direction::Down => "descending".into(),
                    },
                });
            }
        }
    }
    Ok(())
}

impl SettleSettings {
    /// Checks every documented range.
    pub fn validate(&self) -> Result<()> {
        require_non_negative("min_settle_time", self.min_settle_time)?;
        require_non_negative("max_settle_time", self.max_settle_time)?;
        if self.min_settle_time > self.max_settle_time {
            return Err(SweepError::SettleBounds {
                min: self.min_settle_time,
                max: self.max_settle_time,
            });
        }
        require_positive("check_window", self.check_window)?;
        require_positive("stationarity_tolerance", self.stationarity_tolerance)?;
        Ok(())
    }
}

impl SweepSettings {
    /// The smallest spacing (rad/s) of the sweep's speeds (both directions); `None` for a
    /// single speed.
    pub fn speed_step(&self) -> Option<f64> {
        let mut speeds: Vec<f64> = self
            .up_speeds
            .iter()
            .chain(&self.down_speeds)
            .copied()
            .collect();
        speeds.sort_by(f64::total_cmp);
        speeds
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 0.0)
            .reduce(f64::min)
    }

    /// Checks every documented range (speed lists finite and strictly monotonic, at least
    /// one non-empty; settle bounds ordered; windows and rates positive).
    pub fn validate(&self) -> Result<()> {
        if self.up_speeds.is_empty() && self.down_speeds.is_empty() {
            return Err(SweepError::NoSpeeds);
        }
        check_speeds("up_speeds", &self.up_speeds, Direction::Up)?;
        check_speeds("down_speeds", &self.down_speeds, Direction::Down)?;
        match &self.mode {
            SweepMode::Stepped(settle) => settle.validate()?,
            SweepMode::Ramp {
                ramp_rate,
                initial_settle,
            } => {
                require_positive("ramp_rate", *ramp_rate)?;
                initial_settle.validate()?;
            }
        }
        require_positive("record_window", self.record_window)?;
        match &self.start {
            StartState::Rest {
                perturbation,
                imperfection,
            } => {
                if !perturbation.is_finite() {
                    return Err(SweepError::OutOfRange {
                        name: "perturbation".into(),
                        value: *perturbation,
                        requirement: "must be finite".into(),
                    });
                }
                if !(imperfection.is_finite() && *imperfection >= 0.0) {
                    return Err(SweepError::OutOfRange {
                        name: "imperfection".into(),
                        value: *imperfection,
                        requirement: "must be finite and >= 0".into(),
                    });
                }
            }
            StartState::Rolling { phases } | StartState::Steady { phases } => {
                if matches!(self.start, StartState::Steady { .. })
                    && matches!(self.mode, SweepMode::Ramp { .. })
                {
                    return Err(SweepError::OutOfRange {
                        name: "start".into(),
                        value: f64::NAN,
                        requirement: "a steady start needs the stepped mode (a ramp carries \
                                      each speed's state into the next)"
                            .into(),
                    });
                }
                for (index, &value) in phases.iter().enumerate() {
                    if !value.is_finite() {
                        return Err(SweepError::NonFinite {
                            what: "rolling phases".into(),
                            index,
                            value,
                        });
                    }
                }
            }
        }
        if self.spectrum.bins > 0 {
            require_positive("spectrum max_frequency", self.spectrum.max_frequency)?;
        }
        let analytic = &self.analytic;
        if let Some(value) = analytic.min_backward_precession {
            require_positive("analytic min_backward_precession", value)?;
        }
        if let Some(value) = analytic.max_backward_precession {
            require_positive("analytic max_backward_precession", value)?;
        }
        for (name, value, least) in [
            ("analytic whirl_points", analytic.whirl_points, 2),
            (
                "analytic whip_precession_points",
                analytic.whip_precession_points,
                2,
            ),
            ("analytic whip_phase_points", analytic.whip_phase_points, 4),
        ] {
            if value < least {
                return Err(SweepError::OutOfRange {
                    name: name.into(),
                    value: value as f64,
                    requirement: format!("must be >= {least}"),
                });
            }
        }
        Ok(())
    }

    /// The directions with a non-empty speed list, up first.
    pub fn directions(&self) -> Vec<Direction> {
        let mut directions = Vec::new();
        if !self.up_speeds.is_empty() {
            directions.push(Direction::Up);
        }
        if !self.down_speeds.is_empty() {
            directions.push(Direction::Down);
        }
        directions
    }

    /// The speed list of a direction (rad/s).
    pub fn speeds(&self, direction: Direction) -> &[f64] {
        match direction {
            Direction::Up => &self.up_speeds,
            Direction::Down => &self.down_speeds,
        }
    }

    /// The settling rule at the first speed.
    pub fn first_settle(&self) -> SettleSettings {
        match self.mode {
            SweepMode::Stepped(settle) => settle,
            SweepMode::Ramp { initial_settle, .. } => initial_settle,
        }
    }
}

/// One grid point's model: the linear system, the per-contact laws, the forcing and
/// the integrator (the spin profile is set by the sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCase {
    /// The linear rotor–stator model with its contact stations.
    pub system: System,
    /// One contact law per contact station, in order.
    pub contact_laws: Vec<ContactLaw>,
    /// Rotor unbalances.
    pub unbalances: Vec<Unbalance>,
    /// Gravity `[g_x, g_y]` (m/s²), fixed frame.
    pub gravity: [f64; 2],
    /// Full or modally reduced.
    pub reduction: Reduction,
    /// Integrator options (method, tolerances, output interval, budgets).
    pub integrator: IntegratorOptions,
}

impl SweepCase {
    /// The equations-of-motion options at constant `spin` (rad/s).
    pub fn model_options(&self, spin: SpinProfile) -> ModelOptions {
        ModelOptions {
            contact_laws: self.contact_laws.clone(),
            unbalances: self.unbalances.clone(),
            gravity: self.gravity,
            spin,
            reduction: self.reduction,
        }
    }

    /// Checks the case against the settings: the model builds, the integrator options are
    /// valid, and every analysis window holds at least 16 samples.
    pub fn validate(&self, settings: &SweepSettings, grid_idx: usize) -> Result<()> {
        let wrap = |message: String| SweepError::Case { grid_idx, message };
        self.integrator
            .validate()
            .map_err(|error| wrap(error.to_string()))?;
        if matches!(settings.start, StartState::Steady { .. })
            && !crate::periodic::applies(self)
            && !crate::autonomous::applies(self)
        {
            crate::steady::steady_scope(self).map_err(|reason| {
                wrap(format!(
                    "start = \"steady\": the model is outside the steady solver's scope: \
                     {reason}; use start = \"rolling\" or \"rest\""
                ))
            })?;
        }
        let first_speed = settings
            .up_speeds
            .first()
            .or(settings.down_speeds.first())
            .copied()
            .unwrap_or(0.0);
        EquationsOfMotion::new(
            &self.system,
            &self.model_options(SpinProfile::Constant { spin: first_speed }),
        )
        .map_err(|error| wrap(error.to_string()))?;
        let interval = self.integrator.sample_interval;
        let mut windows = vec![
            ("record_window", settings.record_window),
            ("check_window", settings.first_settle().check_window),
        ];
        if let SweepMode::Ramp { ramp_rate, .. } = settings.mode {
            for direction in settings.directions() {
                for pair in settings.speeds(direction).windows(2) {
                    let duration = (pair[1] - pair[0]).abs() / ramp_rate;
                    windows.push(("ramp segment", duration.min(settings.record_window)));
                }
            }
        }
        for (what, window) in windows {
            let samples = (window / interval).floor() as usize + 1;
            if samples < MIN_WINDOW_SAMPLES {
                return Err(SweepError::WindowTooShort {
                    what: what.into(),
                    window,
                    sample_interval: interval,
                    samples,
                    required: MIN_WINDOW_SAMPLES,
                });
            }
        }
        Ok(())
    }
}

/// One parameter axis of a map: a name the [`CaseBuilder`] understands and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterAxis {
    /// Axis name (e.g. "friction_coefficient"), unique and non-empty.
    pub name: String,
    /// Values (in the unit the builder documents), finite, at least one.
    pub values: Vec<f64>,
}

/// The number of axes and grid points within [`MAX_AXES`] and [`MAX_GRID_POINTS`],
/// checked before any grid point is made.
fn check_plan_sizes(axes: &[ParameterAxis]) -> Result<()> {
    if axes.len() > MAX_AXES {
        return Err(SweepError::OutOfRange {
            name: "grid axes".into(),
            value: axes.len() as f64,
            requirement: format!("at most {MAX_AXES} axes (a limit of rubsim)"),
        });
    }
    let points = axes.iter().try_fold(1usize, |product, axis| {
        product.checked_mul(axis.values.len())
    });
    match points {
        Some(points) if points <= MAX_GRID_POINTS => Ok(()),
        _ => Err(SweepError::OutOfRange {
            name: "grid points (product of the axis lengths)".into(),
            value: axes.iter().map(|a| a.values.len() as f64).product(),
            requirement: format!("at most {MAX_GRID_POINTS} grid points (a limit of rubsim)"),
        }),
    }
}

/// One point of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Row-major index over the axes (last axis fastest).
    pub grid_idx: usize,
    /// Index into each axis.
    pub indices: Vec<usize>,
    /// Axis names, in axis order.
    pub names: Vec<String>,
    /// The value on each axis.
    pub values: Vec<f64>,
}

impl GridPoint {
    /// The value of the axis called `name`, if there is one.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|axis| axis == name)
            .map(|idx| self.values[idx])
    }
}

/// Builds the model of a grid point from its axis values (the config layer decides what
/// the axes mean). Closures `Fn(&GridPoint) -> Result<SweepCase>` implement it.
pub trait CaseBuilder {
    /// The case at `point`; use [`SweepError::Case`] for the builder's own errors.
    fn build(&self, point: &GridPoint) -> Result<SweepCase>;
}

impl<F> CaseBuilder for F
where
    F: Fn(&GridPoint) -> Result<SweepCase>,
{
    fn build(&self, point: &GridPoint) -> Result<SweepCase> {
        self(point)
    }
}

/// One independent sweep: a grid point in one direction.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepJob {
    /// `grid_idx · n_directions + direction_idx` (the map's stable id).
    pub job_id: usize,
    /// Grid index.
    pub grid_idx: usize,
    /// Up or down.
    pub direction: Direction,
    /// The grid point's axis values.
    pub point: GridPoint,
    /// The model.
    pub case: SweepCase,
    /// The sweep settings.
    pub settings: SweepSettings,
}

impl SweepJob {
    /// The speeds of this job's direction (rad/s).
    pub fn speeds(&self) -> &[f64] {
        self.settings.speeds(self.direction)
    }
}

/// The cartesian product of parameter axes with the sweep settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPlan {
    axes: Vec<ParameterAxis>,
    settings: SweepSettings,
}

impl MapPlan {
    /// A validated plan. No axes is a single grid point.
    pub fn new(axes: Vec<ParameterAxis>, settings: SweepSettings) -> Result<Self> {
        settings.validate()?;
        check_plan_sizes(&axes)?;
        for (index, axis) in axes.iter().enumerate() {
            if axis.name.is_empty() {
                return Err(SweepError::AxisName {
                    index,
                    name: axis.name.clone(),
                    requirement: "must not be empty".into(),
                });
            }
            if axes[..index].iter().any(|other| other.name == axis.name) {
                return Err(SweepError::AxisName {
                    index,
                    name: axis.name.clone(),
                    requirement: "appears twice".into(),
                });
            }
            if axis.values.is_empty() {
                return Err(SweepError::EmptyAxis {
                    index,
                    name: axis.name.clone(),
                });
            }
            for (value_idx, &value) in axis.values.iter().enumerate() {
                if !value.is_finite() {
                    return Err(SweepError::NonFinite {
                        what: format!("axis {:?}", axis.name),
                        index: value_idx,
                        value,
                    });
                }
            }
        }
        Ok(Self { axes, settings })
    }

    /// The axes.
    pub fn axes(&self) -> &[ParameterAxis] {
        &self.axes
    }

    /// The settings.
    pub fn settings(&self) -> &SweepSettings {
        &self.settings
    }

    /// Number of grid points (product of the axis lengths).
    pub fn n_grid_points(&self) -> usize {
        self.axes.iter().map(|axis| axis.values.len()).product()
    }

    /// Number of jobs (grid points × directions).
    pub fn n_jobs(&self) -> usize {
        self.n_grid_points() * self.settings.directions().len()
    }

    /// The grid point at `grid_idx` (row-major, last axis fastest).
    pub fn grid_point(&self, grid_idx: usize) -> GridPoint {
        let mut remainder = grid_idx;
        let mut indices = vec![0; self.axes.len()];
        for (axis_idx, axis) in self.axes.iter().enumerate().rev() {
            indices[axis_idx] = remainder % axis.values.len();
            remainder /= axis.values.len();
        }
        GridPoint {
            grid_idx,
            values: indices
                .iter()
                .zip(&self.axes)
                .map(|(&idx, axis)| axis.values[idx])
                .collect(),
            indices,
            names: self.axes.iter().map(|axis| axis.name.clone()).collect(),
        }
    }

    /// Every grid point in index order.
    pub fn grid_points(&self) -> Vec<GridPoint> {
        (0..self.n_grid_points())
            .map(|idx| self.grid_point(idx))
            .collect()
    }

    /// Every job in id order; each case is built by `builder` and validated
    /// ([`SweepCase::validate`]).
    pub fn jobs(&self, builder: &dyn CaseBuilder) -> Result<Vec<SweepJob>> {
        let directions = self.settings.directions();
        let mut jobs = Vec::with_capacity(self.n_jobs());
        for point in self.grid_points() {
            let case = builder.build(&point)?;
            case.validate(&self.settings, point.grid_idx)?;
            for (direction_idx, &direction) in directions.iter().enumerate() {
                jobs.push(SweepJob {
                    job_id: point.grid_idx * directions.len() + direction_idx,
                    grid_idx: point.grid_idx,
                    direction,
                    point: point.clone(),
                    case: case.clone(),
                    settings: self.settings.clone(),
                });
            }
        }
        Ok(jobs)
    }
}

/// Whether `job_id` belongs to shard `index` of `count` (`job_id % count == index`).
pub fn in_shard(job_id: usize, index: usize, count: usize) -> Result<bool> {
    if count == 0 || index >= count {
        return Err(SweepError::Shard { index, count });
    }
    Ok(job_id % count == index)
}

/// The jobs of shard `index` of `count` (`job_id % count == index`), order kept.
pub fn shard(jobs: Vec<SweepJob>, index: usize, count: usize) -> Result<Vec<SweepJob>> {
    in_shard(0, index, count)?;
    Ok(jobs
        .into_iter()
        .filter(|job| job.job_id % count == index)
        .collect())
}
