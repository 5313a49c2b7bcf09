//! The `/simulate` group of `rubsim simulate` (layout in `docs/output.md`) and its
//! figures: orbits at the contacts, the full spectrum, penetration and forces in time.

use std::path::Path;

use num_complex::Complex64;
use plotters::prelude::*;
use rub_dynamics::{full_spectrum, ContactAnalysis, Recorder, RunAnalysis, SimulationReport};

use crate::figures::{
    axes_chart, draw_png, legend_inside, legend_strip, line_pixels, split_legend_strip, title,
    Axes, Canvas, DrawResult, Layout, Sample, Units,
};
use crate::h5::{
    write_columns, write_root_group, write_scalars, write_string_attr, write_strings, write_vector,
    AtomicFile,
};
use crate::IoError;

/// What `rubsim simulate` writes.
pub struct SimulationOutput<'a> {
    /// Contact names.
    pub contact_names: Vec<String>,
    /// Recorded samples.
    pub recorder: &'a Recorder,
    /// Integrator report.
    pub report: &'a SimulationReport,
    /// Steady-window analysis.
    pub analysis: &'a RunAnalysis,
    /// Keep every n-th sample in the time histories.
    pub decimation: usize,
    /// Recorded rotor stations: `(station (m), x(t) (m), y(t) (m))`, every sample.
    pub stations: &'a [(f64, Vec<f64>, Vec<f64>)],
    /// Sample interval of the recorder (s).
    pub sample_interval: f64,
    /// Warnings about settings the binary changed (e.g. a raised sample interval); stored
    /// as the `/simulate` attribute `warnings`, one per line, empty when none.
    pub warnings: Vec<String>,
    /// Model-dependent defaults resolved by the binary: (name, value, unit).
    pub resolved: Vec<(&'static str, f64, &'static str)>,
    /// How the relative tolerance was set (given, default, or from `accuracy` by its
    /// rule), stored as the `/simulate/resolved` attribute `tolerance_rule`.
    pub tolerance_rule: String,
    /// The free spin's energy balance and speeds, (name, value, unit), written as
    /// `/simulate/free_spin/<name>`; empty (no group) for a prescribed spin.
    pub free_spin: Vec<(&'static str, f64, &'static str)>,
}

impl SimulationOutput<'_> {
    fn window_signal(&self, contact: usize) -> Vec<Complex64> {
        // `Recorder::contacts` is `[contact][sample]`.
        self.recorder
            .times
            .iter()
            .zip(&self.recorder.contacts[contact])
            .filter(|(t, _)| **t >= self.analysis.window_start && **t <= self.analysis.window_end)
            .map(|(_, state)| state.displacement)
            .collect()
    }
}

/// Writes `/simulate` into an open output file.
pub fn write_simulation(
    output: &AtomicFile,
    simulation: &SimulationOutput<'_>,
) -> Result<(), IoError> {
    write_root_group(output, "simulate", |root| {
        let report = simulation.report;
        write_string_attr(root, "solver", &format!("{:?}", report.solver))?;
        let requested = format!("{:?}", report.requested_method);
        write_string_attr(root, "requested_method", &requested)?;
        let reason = report.method_reason.as_deref().unwrap_or("");
        write_string_attr(root, "method_reason", reason)?;
        write_string_attr(root, "warnings", &simulation.warnings.join("\n"))?;
        write_strings(root, "contact_names", &simulation.contact_names)?;
        let resolved = root.create_group("resolved")?;
        write_scalars(&resolved, &simulation.resolved)?;
        write_string_attr(&resolved, "tolerance_rule", &simulation.tolerance_rule)?;
        if !simulation.free_spin.is_empty() {
            write_scalars(&root.create_group("free_spin")?, &simulation.free_spin)?;
        }
        write_stats(&root.create_group("stats")?, report)?;
        write_vector(root, "final_state", &report.final_state, "SI")?;
        write_history(&root.create_group("history")?, simulation)?;
        write_analysis(&root.create_group("analysis")?, simulation)
    })
}

/// `/simulate/stats`: the integrator's work counts and the time of a method switch.
fn write_stats(stats: &hdf5::Group, report: &SimulationReport) -> hdf5::Result<()> {
    let s = &report.stats;
    let counts = [
        ("steps", s.steps),
        ("rejections", s.rejections),
        ("event_retries", s.event_retries),
        ("rhs_calls", s.rhs_calls),
        ("jacobian_calls", s.jacobian_calls),
        ("factorisations", s.factorisations),
        ("newton_iterations", s.newton_iterations),
        ("events", s.events),
    ];
    for (name, value) in counts {
        write_vector(stats, name, &[value as f64], "1")?;
    }
    let switched_at = report.switched_at.unwrap_or(f64::NAN);
    write_vector(stats, "switched_at", &[switched_at], "s")
}

/// `/simulate/history`: time, spin, every contact's state and the rotor stations, every
/// `decimation`-th sample.
fn write_history(history: &hdf5::Group, simulation: &SimulationOutput<'_>) -> hdf5::Result<()> {
    let step = simulation.decimation.max(1);
    let recorder = simulation.recorder;
    let every = |values: &[f64]| -> Vec<f64> { values.iter().step_by(step).copied().collect() };
    write_vector(history, "time", &every(&recorder.times), "s")?;
    write_vector(history, "spin", &every(&recorder.spins), "rad/s")?;
    for (idx, name) in simulation.contact_names.iter().enumerate() {
        let group = history.create_group(name)?;
        let pick = |f: &dyn Fn(&rub_dynamics::ContactState) -> f64| -> Vec<f64> {
            recorder.contacts[idx].iter().step_by(step).map(f).collect()
        };
        for (dataset, values, unit) in [
            ("displacement_x", pick(&|s| s.displacement.re), "m"),
            ("displacement_y", pick(&|s| s.displacement.im), "m"),
            ("velocity_x", pick(&|s| s.velocity.re), "m/s"),
            ("velocity_y", pick(&|s| s.velocity.im), "m/s"),
            ("penetration", pick(&|s| s.penetration), "m"),
            ("normal_force", pick(&|s| s.normal_force), "N"),
            ("friction_force", pick(&|s| s.friction_force), "N"),
            ("slip_velocity", pick(&|s| s.slip_velocity), "m/s"),
            ("drag_torque", pick(&|s| s.drag_torque), "N m"),
            ("spin_torque", pick(&|s| s.spin_torque), "N m"),
        ] {
            write_vector(&group, dataset, &values, unit)?;
        }
    }
    let stations = history.create_group("stations")?;
    for (idx, (station, x, y)) in simulation.stations.iter().enumerate() {
        let group = stations.create_group(&format!("station_{idx}"))?;
        write_vector(&group, "station", &[*station], "m")?;
        write_columns(&group, &[("x", &every(x), "m"), ("y", &every(y), "m")])?;
    }
    Ok(())
}

/// `/simulate/analysis`: the steady window's regime, spin and phase, and per contact its
/// ratios, statistics and full spectrum.
fn write_analysis(group: &hdf5::Group, simulation: &SimulationOutput<'_>) -> hdf5::Result<()> {
    let analysis = simulation.analysis;
    let window = [analysis.window_start, analysis.window_end];
    write_vector(group, "window", &window, "s")?;
    write_vector(group, "mean_spin", &[analysis.mean_spin], "rad/s")?;
    write_string_attr(group, "regime", analysis.regime.name())?;
    let locked = match analysis.precession_locked {
        Some(true) => 1.0,
        Some(false) => 0.0,
        None => f64::NAN,
    };
    let phase = analysis.phase_second_to_first.unwrap_or(f64::NAN);
    write_scalars(
        group,
        &[
            ("spin_torque", analysis.spin_torque, "N m"),
            ("precession_locked", locked, "1"),
            ("phase_second_to_first", phase, "rad"),
        ],
    )?;
    let contacts = simulation.contact_names.iter().zip(&analysis.contacts);
    for (idx, (name, contact)) in contacts.enumerate() {
        let sub = group.create_group(name)?;
        write_contact_analysis(&sub, contact)?;
        let (frequencies, magnitudes) =
            full_spectrum(&simulation.window_signal(idx), simulation.sample_interval);
        write_vector(&sub, "spectrum_frequency", &frequencies, "rad/s")?;
        write_vector(&sub, "spectrum_amplitude", &magnitudes, "m")?;
    }
    Ok(())
}

/// One contact's regime, ratios and `<name>_min_mean_max` statistics.
fn write_contact_analysis(sub: &hdf5::Group, contact: &ContactAnalysis) -> hdf5::Result<()> {
    write_string_attr(sub, "regime", contact.regime.name())?;
    let peak = &contact.spectrum_peak;
    write_scalars(
        sub,
        &[
            ("friction_utilisation", contact.friction_utilisation, "1"),
            ("penetration_ratio", contact.penetration_ratio, "1"),
            ("rolling_fraction", contact.rolling_fraction, "1"),
            ("precession_min", contact.precession.min, "rad/s"),
            ("precession_max", contact.precession.max, "rad/s"),
            ("mean_precession", contact.mean_precession, "rad/s"),
            ("slip_ratio", contact.slip_ratio, "1"),
            ("contact_fraction", contact.contact_fraction, "1"),
            ("rolling_ratio", contact.rolling_ratio, "1"),
            ("rolling_error", contact.rolling_error, "1"),
            ("spectrum_peak_frequency", peak.frequency, "rad/s"),
            ("spectrum_peak_amplitude", peak.amplitude, "m"),
            ("spectrum_resolution", peak.resolution, "rad/s"),
        ],
    )?;
    for (dataset, stats, unit) in [
        ("displacement", contact.displacement, "m"),
        ("normal_force", contact.normal_force, "N"),
        ("friction_force", contact.friction_force, "N"),
        ("drag_torque", contact.drag_torque, "N m"),
        ("spin_torque", contact.spin_torque, "N m"),
    ] {
        let name = format!("{dataset}_min_mean_max");
        write_vector(sub, &name, &[stats.min, stats.mean, stats.max], unit)?;
    }
    Ok(())
}

/// Reads one scalar of a contact state.
type StateValue = fn(&rub_dynamics::ContactState) -> f64;

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 90, 180),
    RGBColor(200, 40, 40),
    RGBColor(30, 140, 60),
    RGBColor(120, 60, 160),
];

/// Orbit of `d = z_r − z_s` at each contact over the analysis window, with the
/// clearance circle; the legend in the emptiest corner.
pub fn orbit_png(
    path: &Path,
    case: &str,
    simulation: &SimulationOutput<'_>,
    clearances: &[f64],
    units: Units,
) -> Result<Layout, IoError> {
    let signals: Vec<Vec<num_complex::Complex64>> = (0..simulation.contact_names.len())
        .map(|idx| simulation.window_signal(idx))
        .collect();
    orbit_png_of(
        path,
        case,
        &simulation.contact_names,
        &signals,
        clearances,
        units,
    )
}

/// [`orbit_png`] of the window signals `d(t)` of each contact.
pub fn orbit_png_of(
    path: &Path,
    case: &str,
    contact_names: &[String],
    signals: &[Vec<num_complex::Complex64>],
    clearances: &[f64],
    units: Units,
) -> Result<Layout, IoError> {
    let n = contact_names.len().max(1);
    let size = (600 * n as u32, 640);
    draw_png(
        path,
        size,
        (
            &format!("Relative orbit at the contacts (steady window): {case}"),
            22,
        ),
        |root, layout| {
            for (idx, area) in root.split_evenly((1, n)).iter().enumerate() {
                let signal = &signals[idx];
                let clearance = clearances[idx];
                let extent = signal.iter().fold(clearance, |acc, z| acc.max(z.norm())) * 1.15;
                let area = title(area, layout, &contact_names[idx], 20)?;
                let (x_desc, y_desc) = (units.label("x", "m"), units.label("y", "m"));
                let mut chart = axes_chart(
                    &area,
                    layout,
                    (12, 30),
                    (-extent..extent, -extent..extent),
                    &Axes::new(&x_desc, &y_desc, (14, 15), (45, 75)),
                )?;
                let circle: Vec<(f64, f64)> = (0..=360)
                    .map(|k| {
                        let angle = (k as f64).to_radians();
                        (clearance * angle.cos(), clearance * angle.sin())
                    })
                    .collect();
                chart.draw_series(DashedLineSeries::new(
                    circle.clone(),
                    6,
                    4,
                    BLACK.stroke_width(1),
                ))?;
                let orbit: Vec<(f64, f64)> = signal.iter().map(|z| (z.re, z.im)).collect();
                let colour = COLOURS[idx % 4];
                chart.draw_series(LineSeries::new(
                    orbit.iter().copied(),
                    colour.stroke_width(1),
                ))?;
                let mut points = line_pixels(&chart, &circle);
                let stride = (orbit.len() / 4000).max(1);
                let sampled: Vec<(f64, f64)> = orbit.iter().step_by(stride).copied().collect();
                points.extend(line_pixels(&chart, &sampled));
                layout.points.extend(points.iter().copied());
                let entries = [
                    (
                        "clearance C".to_string(),
                        Sample::line(BLACK.to_rgba(), 1, true),
                    ),
                    (
                        "d = z_r − z_s".to_string(),
                        Sample::line(colour.to_rgba(), 1, false),
                    ),
                ];
                legend_inside(&chart, layout, &entries, 14, &points)?;
            }
            Ok(())
        },
    )
}

/// Legend entries of the contacts: one line per contact in its colour.
fn contact_entries(names: &[String], width: u32) -> Vec<(String, Sample)> {
    names
        .iter()
        .enumerate()
        .map(|(idx, name)| {
            (
                name.clone(),
                Sample::line(COLOURS[idx % 4].to_rgba(), width, false),
            )
        })
        .collect()
}

/// A figure of every contact's lines (one colour each) whose legend, one entry per
/// contact at `font_size`, is in a strip below the plots `body` draws ([`draw_png`]).
fn contacts_png(
    path: &Path,
    (size, heading): ((u32, u32), &str),
    font_size: u32,
    names: &[String],
    body: impl FnOnce(&Canvas<'_>, &mut Layout) -> DrawResult,
) -> Result<Layout, IoError> {
    draw_png(path, size, (heading, 22), |root, layout| {
        let entries = contact_entries(names, 2);
        let columns = entries.len().clamp(1, 4);
        let (plots, strip) = split_legend_strip(root, entries.len(), columns, font_size);
        body(&plots, layout)?;
        Ok(legend_strip(&strip, layout, &entries, font_size, columns)?)
    })
}

/// Full spectrum (FFT of `x + iy` over the window): backward lines at negative
/// frequency; the legend in a strip below the plot. Returns what it drew where.
pub fn spectrum_png(
    path: &Path,
    case: &str,
    simulation: &SimulationOutput<'_>,
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1100, 650);
    let heading = format!("Full spectrum of d at the contacts: {case}");
    let names = &simulation.contact_names;
    contacts_png(path, (size, &heading), 15, names, |root, layout| {
        let spectra: Vec<(Vec<f64>, Vec<f64>)> = (0..simulation.contact_names.len())
            .map(|idx| full_spectrum(&simulation.window_signal(idx), simulation.sample_interval))
            .collect();
        // Show ±2.5 × the strongest line, or the whole band if that is narrower.
        let peak = simulation
            .analysis
            .contacts
            .iter()
            .fold(0.0_f64, |acc, c| acc.max(c.spectrum_peak.frequency.abs()));
        let nyquist = std::f64::consts::PI / simulation.sample_interval;
        let span = if peak > 0.0 {
            (2.5 * peak).min(nyquist)
        } else {
            nyquist
        };
        let top = spectra
            .iter()
            .flat_map(|(_, m)| m.iter())
            .fold(0.0_f64, |acc, v| acc.max(*v))
            .max(1e-300)
            * 1.1;
        let x_desc = format!(
            "{}; negative = backward",
            units.label("precession frequency ω", "rad/s")
        );
        let y_desc = units.label("amplitude |Z(ω)|", "m");
        let mut chart = axes_chart(
            root,
            layout,
            (14, 36),
            (-span..span, 0.0..top),
            &Axes::new(&x_desc, &y_desc, (15, 17), (50, 90)),
        )?;
        for (idx, (frequencies, magnitudes)) in spectra.iter().enumerate() {
            let line: Vec<(f64, f64)> = frequencies
                .iter()
                .zip(magnitudes)
                .filter(|(f, _)| f.abs() <= span)
                .map(|(f, m)| (*f, *m))
                .collect();
            chart.draw_series(LineSeries::new(
                line.iter().copied(),
                COLOURS[idx % 4].stroke_width(2),
            ))?;
            layout.points.extend(line_pixels(&chart, &line));
        }
        Ok(())
    })
}

/// Penetration, normal force and friction force against time at each contact, one
/// panel each; the legend in a strip below them. Returns what it drew where.
pub fn forces_png(
    path: &Path,
    case: &str,
    simulation: &SimulationOutput<'_>,
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1100, 900);
    let heading = format!("Contact penetration and forces: {case}");
    let names = &simulation.contact_names;
    contacts_png(path, (size, &heading), 14, names, |root, layout| {
        let recorder = simulation.recorder;
        let t_end = recorder.times.last().copied().unwrap_or(1.0).max(1e-300);
        let t_start = recorder.times.first().copied().unwrap_or(0.0);
        let t_end = if t_end > t_start {
            t_end
        } else {
            t_start + 1.0
        };
        let rows: [(String, StateValue); 3] = [
            (units.label("penetration δ", "m"), |s| s.penetration),
            (units.label("normal force N", "N"), |s| s.normal_force),
            (units.label("friction force F_t", "N"), |s| s.friction_force),
        ];
        let x_desc = units.label("time", "s");
        let stride = (recorder.times.len() / 20_000).max(1);
        for (area, (label, value)) in root.split_evenly((3, 1)).iter().zip(rows) {
            let (mut low, mut high) = (0.0_f64, 0.0_f64);
            for series in &recorder.contacts {
                for state in series.iter().step_by(stride) {
                    low = low.min(value(state));
                    high = high.max(value(state));
                }
            }
            if high <= low {
                high = low + 1.0;
            }
            let pad = 0.05 * (high - low);
            let mut chart = axes_chart(
                area,
                layout,
                (10, 36),
                (t_start..t_end, (low - pad)..(high + pad)),
                &Axes::new(&x_desc, &label, (14, 15), (45, 90)),
            )?;
            for idx in 0..simulation.contact_names.len() {
                let line: Vec<(f64, f64)> = recorder
                    .times
                    .iter()
                    .zip(&recorder.contacts[idx])
                    .step_by(stride)
                    .map(|(t, s)| (*t, value(s)))
                    .collect();
                chart.draw_series(LineSeries::new(
                    line.iter().copied(),
                    COLOURS[idx % 4].stroke_width(1),
                ))?;
                layout.points.extend(line_pixels(&chart, &line));
            }
        }
        Ok(())
    })
}
