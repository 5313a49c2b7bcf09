//! `[sweep]`: validation into the sweep driver's plan, and the grid mechanism. A grid
//! axis is any numeric key of the config, named by its path
//! (`"contacts[*].friction_coefficient"`, `"rotor.rigid_body.cg_station_m"`,
//! `"stator.supports[0].stiffness_n_per_m"`; `[*]` means every element). Each grid point
//! is the config with those keys set, validated like any file, so a bad grid value gets
//! the same key-path message as a bad file.

use rub_dynamics::IntegratorOptions;
use rub_sweep::{
    AnalyticSettings, CaseBuilder, GridPoint, MapPlan, ParameterAxis, SettleSettings,
    SpectrumSettings, StartState, SweepCase, SweepError, SweepMode, SweepSettings,
};

use crate::error::ConfigError;
use crate::rules::{
    finite, integer_or, invalid, non_negative, positive, speed_of_units, structural, Shown,
};
use crate::schema::SweepFile;
use crate::Case;

type Result<T> = std::result::Result<T, ConfigError>;

/// One step of a key path: a table key, optionally indexed.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(String, usize),
    All(String),
}

fn parse_path(path: &str) -> std::result::Result<Vec<Segment>, String> {
    path.split('.')
        .map(|part| {
            if let Some(open) = part.find('[') {
                let name = &part[..open];
                let inner = part[open + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| format!("`{part}`: unclosed `[`"))?;
                if name.is_empty() {
                    return Err(format!("`{part}`: missing key before `[`"));
                }
                if inner == "*" {
                    Ok(Segment::All(name.to_string()))
                } else {
                    inner
                        .parse::<usize>()
                        .map(|idx| Segment::Index(name.to_string(), idx))
                        .map_err(|_| format!("`{part}`: index must be a number or *"))
                }
            } else if part.is_empty() {
                Err("empty key in path".to_string())
            } else {
                Ok(Segment::Key(part.to_string()))
            }
        })
        .collect()
}

/// Sets every value the path names to `value`; the last key must exist already or be
/// an optional key of the schema (validation tells which).
fn set_path(
    table: &mut toml::Table,
    segments: &[Segment],
    value: f64,
) -> std::result::Result<usize, String> {
    let (first, rest) = segments.split_first().ok_or("empty path")?;
    let last = rest.is_empty();
    match first {
        Segment::Key(key) if last => {
            table.insert(key.clone(), toml::Value::Float(value));
            Ok(1)
        }
        Segment::Key(key) => match table.get_mut(key) {
            Some(toml::Value::Table(inner)) => set_path(inner, rest, value),
            Some(_) => Err(format!("`{key}` is not a table")),
            None => Err(format!("`{key}` is not in the config")),
        },
        Segment::Index(key, _) | Segment::All(key) if last => {
            Err(format!("`{key}[…]` must be followed by a key"))
        }
        Segment::Index(key, idx) => match table.get_mut(key) {
            Some(toml::Value::Array(items)) => match items.get_mut(*idx) {
                Some(toml::Value::Table(inner)) => set_path(inner, rest, value),
                _ => Err(format!(
                    "`{key}` has no table at index {idx} ({} entries)",
                    items.len()
                )),
            },
            _ => Err(format!("`{key}` is not an array of tables")),
        },
        Segment::All(key) => match table.get_mut(key) {
            Some(toml::Value::Array(items)) => {
                let mut count = 0;
                for item in items.iter_mut() {
                    match item {
                        toml::Value::Table(inner) => count += set_path(inner, rest, value)?,
                        _ => return Err(format!("`{key}` holds a non-table")),
                    }
                }
                Ok(count)
            }
            _ => Err(format!("`{key}` is not an array of tables")),
        },
    }
}

/// The config text with the grid keys set to a point's values, validated.
pub fn case_at(source: &str, names: &[String], values: &[f64]) -> Result<Case> {
    case_at_table(gridless_table(source)?, names, values)
}

/// A config text parsed once, its `[sweep.grid]` removed, to be validated at many values
/// of its numeric keys: [`case_at`] without reading the text again at every value (a
/// continuation in a key builds its model at every corrector step).
#[derive(Debug, Clone)]
pub struct CaseTemplate {
    table: toml::Table,
}

impl CaseTemplate {
    /// Parses `source` (a TOML syntax error is refused here, once).
    pub fn parse(source: &str) -> Result<Self> {
        Ok(Self {
            table: gridless_table(source)?,
        })
    }

    /// The case with the keys `names` set to `values`, validated: [`case_at`] of the
    /// template's text.
    pub fn case_at(&self, names: &[String], values: &[f64]) -> Result<Case> {
        case_at_table(self.table.clone(), names, values)
    }
}

/// The config text parsed, its `[sweep.grid]` removed (a point's own grid must not
/// re-expand). Parsed once per map, so planning is linear in the number of grid points:
/// the grid's value lists are not re-read at every point.
fn gridless_table(source: &str) -> Result<toml::Table> {
    #[cfg(test)]
    tests::count_parse(source);
    let mut table: toml::Table =
        source
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::Parse {
                message: format!("TOML syntax error: {}", e.message()),
            })?;
    if let Some(toml::Value::Table(sweep)) = table.get_mut("sweep") {
        sweep.remove("grid");
    }
    Ok(table)
}

/// [`case_at`] from the parsed, grid-less table of [`gridless_table`].
fn case_at_table(mut table: toml::Table, names: &[String], values: &[f64]) -> Result<Case> {
    for (name, value) in names.iter().zip(values) {
        let segments =
            parse_path(name).map_err(|m| structural(&format!("sweep.grid.\"{name}\""), m))?;
        set_path(&mut table, &segments, *value)
            .map_err(|m| structural(&format!("sweep.grid.\"{name}\""), m))?;
    }
    let text = toml::to_string(&table).map_err(|e| structural("sweep.grid", e.to_string()))?;
    #[cfg(test)]
    tests::count_parse(&text);
    crate::parse_case(&text)
}

/// Validated `[sweep]`: the plan and the grid axes.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig {
    /// Sweep settings shared by every grid point.
    pub settings: SweepSettings,
    /// Grid axes (config key paths), in the file's (sorted) order.
    pub axes: Vec<ParameterAxis>,
    /// Whether the relative slip scale is taken at the lowest speed.
    pub slip_reference_spin: f64,
    /// `start_imperfection_rad` as resolved (rad): already folded into `settings.start`
    /// (physics.md §4.1); kept for the resolved config.
    pub start_imperfection: f64,
}

/// `[sweep] spin_min_*` and `spin_max_*` (rad/s), validated `0 < min < max`.
pub(crate) fn speed_range(file: &SweepFile) -> Result<(f64, f64)> {
    let (_, spin_min) = required_speed("spin_min", file.spin_min_rpm, file.spin_min_rad_per_s)?;
    let (path, spin_max) = required_speed("spin_max", file.spin_max_rpm, file.spin_max_rad_per_s)?;
    if spin_max <= spin_min {
        return Err(invalid(
            &path,
            spin_max,
            &format!("must be > the lowest speed ({spin_min} rad/s)"),
        ));
    }
    Ok((spin_min, spin_max))
}

/// `[sweep] <name>_rpm` or `<name>_rad_per_s`, exactly one given: its key path and its
/// value (rad/s), validated `> 0`.
fn required_speed(name: &str, rpm: Option<f64>, rad_per_s: Option<f64>) -> Result<(String, f64)> {
    let section = "sweep";
    match speed_of_units(section, name, rpm, rad_per_s)? {
        Some((path, value)) => {
            let value = positive(&path, value)?;
            Ok((path, value))
        }
        None => Err(structural(
            section,
            format!("give {name}_rad_per_s or {name}_rpm"),
        )),
    }
}

/// `[sweep] directions`: `(up, down)`.
pub(crate) fn directions(file: &SweepFile) -> Result<(bool, bool)> {
    match file.directions.as_deref() {
        None | Some("up-down") => Ok((true, true)),
        Some("up") => Ok((true, false)),
        Some("down") => Ok((false, true)),
        Some(other) => Err(invalid(
            "sweep.directions",
            format!("\"{other}\""),
            "must be \"up-down\", \"up\" or \"down\"",
        )),
    }
}

/// Validates `[sweep]` of `case` (its `[simulate]` supplies the integrator and forcing).
pub fn sweep_config(case: &Case, file: &SweepFile) -> Result<SweepConfig> {
    let section = "sweep";
    let (spin_min, spin_max) = speed_range(file)?;
    let steps = integer_or("sweep.spin_steps", file.spin_steps, 21, 2..=100_000)?;
    let speeds: Vec<f64> = (0..steps)
        .map(|idx| spin_min + (spin_max - spin_min) * idx as f64 / (steps - 1) as f64)
        .collect();
    let up_speeds: Vec<f64> = match file.up_start_rad_per_s {
        None => speeds.clone(),
        Some(start) => {
            let path = "sweep.up_start_rad_per_s";
            let start = positive(path, start)?;
            if start < spin_min || start > spin_max {
                return Err(invalid(
                    path,
                    start,
                    &format!("must be within [{spin_min}, {spin_max}] rad/s"),
                ));
            }
            // A speed within 1e-12 relative of `start` counts as at it.
            speeds
                .iter()
                .copied()
                .filter(|s| *s >= start * (1.0 - 1e-12))
                .collect()
        }
    };
    if up_speeds.len() < 2 {
        return Err(structural(
            "sweep.up_start_rad_per_s",
            "leaves fewer than 2 speeds for the up sweep",
        ));
    }
    let (up, down) = directions(file)?;
    let scales = crate::dynamics::model_scales(case)?;
    let decay = scales.decay_time();
    let check_window = match file.check_window_s {
        Some(value) => positive("sweep.check_window_s", value)?,
        None => decay,
    };
    let settle_min = non_negative(
        "sweep.settle_min_s",
        file.settle_min_s.unwrap_or(2.0 * decay),
    )?;
    let settle_max = non_negative(
        "sweep.settle_max_s",
        file.settle_max_s.unwrap_or(10.0 * decay),
    )?;
    if settle_min > settle_max {
        return Err(invalid(
            "sweep.settle_min_s",
            settle_min,
            &format!("must be <= settle_max_s ({settle_max})"),
        ));
    }
    let settle = SettleSettings {
        min_settle_time: settle_min,
        max_settle_time: settle_max,
        check_window,
        stationarity_tolerance: positive(
            "sweep.stationarity_tolerance",
            file.stationarity_tolerance.unwrap_or(1e-3),
        )?,
    };
    let mode = match file.mode.as_deref() {
        None | Some("stepped") => SweepMode::Stepped(settle),
        Some("ramp") => SweepMode::Ramp {
            ramp_rate: positive(
                "sweep.ramp_rate_rad_per_s2",
                file.ramp_rate_rad_per_s2.ok_or_else(|| {
                    structural(section, "mode = \"ramp\" needs ramp_rate_rad_per_s2")
                })?,
            )?,
            initial_settle: settle,
        },
        Some(other) => {
            return Err(invalid(
                "sweep.mode",
                format!("\"{other}\""),
                "must be \"stepped\", \"ramp\" or \"transient\" (with [spin] mode = \"free\")",
            ))
        }
    };
    let record_window = positive(
        "sweep.record_window_s",
        file.record_window_s.unwrap_or(decay),
    )?;
    let steady_prediction = file.steady_prediction.unwrap_or(true);
    let start_imperfection = crate::rules::non_negative(
        "sweep.start_imperfection_rad",
        file.start_imperfection_rad
            .unwrap_or(crate::dynamics::DEFAULT_START_IMPERFECTION),
    )?;
    let start = match file.start.as_deref() {
        None | Some("rolling") | Some("steady") => {
            let n_c = case.system.contacts().len();
            if !file.start_phases_deg.is_empty() && file.start_phases_deg.len() != n_c {
                return Err(invalid(
                    "sweep.start_phases_deg",
                    format!("{:?}", file.start_phases_deg),
                    &format!("needs one phase per contact ({n_c})"),
                ));
            }
            let mut phases = Vec::with_capacity(file.start_phases_deg.len());
            for (idx, phase) in file.start_phases_deg.iter().enumerate() {
                phases.push(
                    crate::rules::finite(&format!("sweep.start_phases_deg[{idx}]"), *phase)?
                        .to_radians(),
                );
            }
            // Contacts 2.. rotated by the start imperfection (physics.md §4.1); with ε = 0
            // and no phases given the start stays the exactly symmetric one.
            if start_imperfection > 0.0 && n_c > 1 {
                phases.resize(n_c, 0.0);
                for phase in phases.iter_mut().skip(1) {
                    *phase += start_imperfection;
                }
            }
            if file.start.as_deref() == Some("steady") {
                if file.steady_prediction == Some(false) {
                    return Err(invalid(
                        "sweep.steady_prediction",
                        "false",
                        "start = \"steady\" needs the steady branches (set it true or drop it)",
                    ));
                }
                if matches!(mode, SweepMode::Ramp { .. }) {
                    return Err(invalid(
                        "sweep.start",
                        "\"steady\"",
                        "needs mode = \"stepped\" (a ramp carries each speed's state into the \
                         next, so its speeds cannot start from their own steady solutions)",
                    ));
                }
                StartState::Steady { phases }
            } else {
                StartState::Rolling { phases }
            }
        }
        Some("rest") => StartState::Rest {
            perturbation: crate::rules::finite(
                "sweep.rest_perturbation_m",
                file.rest_perturbation_m
                    .unwrap_or(0.5 * scales.min_clearance),
            )?,
            imperfection: start_imperfection,
        },
        Some(other) => {
            return Err(invalid(
                "sweep.start",
                format!("\"{other}\""),
                "must be \"rolling\", \"rest\" or \"steady\"",
            ))
        }
    };
    let spectrum = SpectrumSettings {
        bins: integer_or("sweep.spectrum_bins", file.spectrum_bins, 256, 0..=65_536)?,
        max_frequency: match file.spectrum_max_rad_per_s {
            Some(value) => positive("sweep.spectrum_max_rad_per_s", value)?,
            None => 1.5 * (spin_max * scales.max_radius_to_clearance).max(scales.highest_pinned),
        },
    };
    crate::limits::check_spectrum_size(steps, spectrum.bins)?;
    let mut axes = Vec::with_capacity(file.grid.len());
    for (name, values) in &file.grid {
        let path = format!("sweep.grid.\"{name}\"");
        if values.is_empty() {
            return Err(structural(&path, "an axis needs at least one value"));
        }
        for (idx, value) in values.iter().enumerate() {
            finite(&format!("{path}[{idx}]"), *value)?;
        }
        parse_path(name).map_err(|m| structural(&path, m))?;
        axes.push(ParameterAxis {
            name: name.clone(),
            values: values.clone(),
        });
    }
    Ok(SweepConfig {
        settings: SweepSettings {
            up_speeds: if up { up_speeds } else { Vec::new() },
            down_speeds: if down {
                speeds.iter().rev().copied().collect()
            } else {
                Vec::new()
            },
            mode,
            record_window,
            start,
            spectrum,
            analytic: AnalyticSettings {
                steady_prediction,
                ..AnalyticSettings::default()
            },
        },
        axes,
        slip_reference_spin: spin_min,
        start_imperfection,
    })
}

/// Builds each grid point's [`SweepCase`] from the config text.
pub struct ConfigCaseBuilder {
    /// The config parsed once, without its grid (or the parse error, told per point).
    table: Result<toml::Table>,
    slip_reference_spin: f64,
}

impl ConfigCaseBuilder {
    /// A builder over the config `source` (TOML text).
    pub fn new(source: &str, slip_reference_spin: f64) -> Self {
        Self {
            table: gridless_table(source),
            slip_reference_spin,
        }
    }

    /// The validated case of a point (its grid keys set), or the config error.
    pub fn case(&self, point: &GridPoint) -> Result<Case> {
        case_at_table(self.table.clone()?, &point.names, &point.values)
    }
}

/// The sweep case of a validated case: contact laws at the reference spin, the
/// integrator, forcing and reduction of `[simulate]` (or its defaults).
pub fn sweep_case(case: &Case, slip_reference_spin: f64) -> Result<SweepCase> {
    let scales = crate::dynamics::model_scales(case)?;
    let contact_stiffness = case
        .contact_law
        .stiffness
        .unwrap_or(scales.contact_stiffness());
    let laws = case
        .system
        .contacts()
        .iter()
        .map(|contact| {
            case.contact_law
                .build(
                    slip_reference_spin,
                    contact.radius,
                    contact_stiffness,
                    scales.alpha(),
                )
                .map_err(|m| structural("contact_law", m))
        })
        .collect::<Result<Vec<_>>>()?;
    let simulate = case.simulate.clone();
    let relative_tolerance = simulate
        .as_ref()
        .map(|s| s.relative_tolerance)
        .unwrap_or(crate::accuracy::DEFAULT_RELATIVE_TOLERANCE);
    let integrator = IntegratorOptions {
        method: simulate
            .as_ref()
            .map(|s| s.method)
            .unwrap_or(rub_dynamics::Method::Automatic),
        spectral_radius: simulate
            .as_ref()
            .map_or(IntegratorOptions::default().spectral_radius, |s| {
                s.spectral_radius
            }),
        relative_tolerance,
        absolute_tolerance: simulate
            .as_ref()
            .and_then(|s| s.absolute_tolerance)
            .unwrap_or(crate::accuracy::default_absolute_tolerance(
                relative_tolerance,
                scales.min_clearance,
            )),
        sample_interval: simulate
            .as_ref()
            .and_then(|s| s.sample_interval)
            .unwrap_or(scales.sample_interval(slip_reference_spin.max(0.0))),
        max_step: simulate
            .as_ref()
            .and_then(|s| s.max_step)
            .unwrap_or(f64::INFINITY),
        max_steps: simulate
            .as_ref()
            .and_then(|s| s.max_steps)
            .unwrap_or(IntegratorOptions::default().max_steps),
        ..IntegratorOptions::default()
    };
    if let Some(sweep) = &case.sweep {
        // The driver checks this too (rub-sweep's plan), without the key path.
        let required = rub_dynamics::analysis::MIN_WINDOW_SAMPLES;
        for (path, window) in [
            ("sweep.record_window_s", sweep.settings.record_window),
            (
                "sweep.check_window_s",
                sweep.settings.first_settle().check_window,
            ),
        ] {
            let samples = (window / integrator.sample_interval).floor() + 1.0;
            if samples < required as f64 {
                return Err(invalid(
                    path,
                    window,
                    &format!(
                        "holds {samples} samples at sample_interval_s = {} s; at least \
                         {required} are needed (lengthen the window or lower \
                         simulate.sample_interval_s)",
                        integrator.sample_interval.shown()
                    ),
                ));
            }
        }
    }
    Ok(SweepCase {
        system: case.system.clone(),
        contact_laws: laws,
        unbalances: simulate
            .as_ref()
            .map(|s| s.unbalances.clone())
            .unwrap_or_default(),
        gravity: simulate.as_ref().map(|s| s.gravity).unwrap_or([0.0, 0.0]),
        reduction: simulate
            .as_ref()
            .map(|s| s.reduction)
            .unwrap_or(rub_dynamics::Reduction::Full),
        integrator,
    })
}

/// A grid point's config error told through the grid: the axis whose key the error
/// names (`[*]` matching any index), as `sweep.grid."<axis>"[<k>] = <value>: <error>`,
/// or every axis of the point when none matches.
pub fn grid_point_error(point: &GridPoint, error: &ConfigError) -> String {
    let path = match error {
        ConfigError::Invalid { path, .. } => Some(path.as_str()),
        _ => None,
    };
    let matches = |axis: &str, path: &str| -> bool {
        let mut pattern = axis.split("[*]");
        let mut rest = match pattern.next().and_then(|head| path.strip_prefix(head)) {
            Some(rest) => rest,
            None => return false,
        };
        for tail in pattern {
            let Some(open) = rest.strip_prefix('[') else {
                return false;
            };
            let digits = open.chars().take_while(char::is_ascii_digit).count();
            let Some(after) = open[digits..].strip_prefix(']') else {
                return false;
            };
            if digits == 0 {
                return false;
            }
            match after.strip_prefix(tail) {
                Some(next) => rest = next,
                None => return false,
            }
        }
        rest.is_empty()
    };
    let axis_text = |k: usize| {
        format!(
            "sweep.grid.\"{}\"[{}] = {}",
            point.names[k],
            point.indices.get(k).copied().unwrap_or(0),
            point.values[k].shown()
        )
    };
    let cited: Vec<String> = match path {
        Some(path) => (0..point.names.len())
            .filter(|&k| matches(&point.names[k], path))
            .map(axis_text)
            .collect(),
        None => Vec::new(),
    };
    let cited = if cited.is_empty() {
        (0..point.names.len()).map(axis_text).collect()
    } else {
        cited
    };
    format!("{}: {error}", cited.join(", "))
}

impl CaseBuilder for ConfigCaseBuilder {
    fn build(&self, point: &GridPoint) -> rub_sweep::Result<SweepCase> {
        let wrap = |error: ConfigError| SweepError::Case {
            grid_idx: point.grid_idx,
            message: grid_point_error(point, &error),
        };
        let case = self.case(point).map_err(wrap)?;
        sweep_case(&case, self.slip_reference_spin).map_err(wrap)
    }
}

/// The map plan of a case with a `[sweep]` section.
pub fn map_plan(config: &SweepConfig) -> std::result::Result<MapPlan, SweepError> {
    MapPlan::new(config.axes.clone(), config.settings.clone())
}

#[cfg(test)]
mod tests {
    //! Planning's work is linear in the grid size: the config text is parsed once for the
    //! map and once per grid point at a size that does not grow with the grid.

    use std::cell::Cell;

    use super::{map_plan, ConfigCaseBuilder};
    use rub_sweep::{CaseBuilder, GridPoint};

    thread_local! {
        /// Parses of config text on this thread and their bytes.
        static PARSED: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
    }

    /// Counts one parse of `text`.
    pub(super) fn count_parse(text: &str) {
        PARSED.with(|parsed| {
            let (count, bytes) = parsed.get();
            parsed.set((count + 1, bytes + text.len()));
        });
    }

    /// Plans the default case with its friction grid replaced by one of `n` values, the
    /// way `rubsim sweep` does (one builder, every job); returns the builder calls, the
    /// parses and their bytes.
    fn planning_work(n: usize) -> (usize, usize, usize) {
        let base = &crate::DEFAULT_CASE[..crate::DEFAULT_CASE
            .find("[sweep.grid]")
            .expect("the default case has a grid")];
        let values: Vec<String> = (0..n)
            .map(|idx| format!("{:.6}", 0.2 + 0.2 * idx as f64 / n as f64))
            .collect();
        let source = format!(
            "{base}[sweep.grid]\n\"contacts[*].friction_coefficient\" = [{}]\n",
            values.join(", ")
        );
        let case = crate::parse_case(&source).unwrap();
        let config = case.sweep.as_ref().unwrap();
        let plan = map_plan(config).unwrap();
        assert_eq!(plan.n_grid_points(), n);
        PARSED.with(|parsed| parsed.set((0, 0)));
        let builder = ConfigCaseBuilder::new(&case.source, config.slip_reference_spin);
        let calls = Cell::new(0);
        let counting = |point: &GridPoint| {
            calls.set(calls.get() + 1);
            builder.build(point)
        };
        let jobs = plan.jobs(&counting).unwrap();
        assert_eq!(jobs.len(), plan.n_jobs());
        let (parses, bytes) = PARSED.with(Cell::get);
        (calls.get(), parses, bytes)
    }

    #[test]
    fn planning_ten_times_the_grid_points_does_ten_times_the_work() {
        let (small, large) = (100, 1000);
        let (calls_small, parses_small, bytes_small) = planning_work(small);
        let (calls_large, parses_large, bytes_large) = planning_work(large);
        // One build per grid point; one parse of the map's text, one per point.
        assert_eq!((calls_small, calls_large), (small, large));
        assert_eq!((parses_small, parses_large), (small + 1, large + 1));
        // Bytes parsed: the map's text (which holds the grid, so it grows with it) once,
        // and each point's gridless text, whose size does not depend on the grid (its
        // value digits are fixed by the format above). The ratio for 10x the points is
        // therefore 10 up to the map text's share; a planner that parsed the text with its
        // grid at every point would pay n x (the 2.6 kB case + 10 bytes a value): 10 x
        // 12.6 kB / 3.6 kB, about 35x, so [9, 11] separates the two.
        let ratio = bytes_large as f64 / bytes_small as f64;
        assert!(
            (9.0..=11.0).contains(&ratio),
            "bytes parsed {bytes_small} for {small} points, {bytes_large} for {large}: {ratio}"
        );
    }
}
