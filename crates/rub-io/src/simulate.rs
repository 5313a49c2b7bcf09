//! The `/simulate` group of `rubsim simulate` (layout in `docs/output.md`) and its
//! figures: orbits at the contacts, the full spectrum, penetration and forces in time.

use std::path::Path;

use num_complex::Complex64;
use plotters::prelude::*;
use rub_dynamics::{full_spectrum, Recorder, RunAnalysis, SimulationReport};

use crate::figures::{
    figure_error, legend_inside, legend_strip, legend_strip_height, line_pixels, mesh,
    register_font, title, Axes, Layout, Marker, Sample, Units,
};
use crate::h5::{write_string_attr, write_vector, AtomicFile};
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
    let map = crate::h5::map_error(output.temporary_path());
    let root = output.file().create_group("simulate").map_err(&map)?;
    let report = simulation.report;
    write_string_attr(&root, "solver", &format!("{:?}", report.solver)).map_err(&map)?;
    write_string_attr(
        &root,
        "requested_method",
        &format!("{:?}", report.requested_method),
    )
    .map_err(&map)?;
    write_string_attr(
        &root,
        "method_reason",
        report.method_reason.as_deref().unwrap_or(""),
    )
    .map_err(&map)?;
    write_string_attr(&root, "warnings", &simulation.warnings.join("\n")).map_err(&map)?;
    crate::h5::write_strings(&root, "contact_names", &simulation.contact_names).map_err(&map)?;
    let resolved = root.create_group("resolved").map_err(&map)?;
    for (name, value, unit) in &simulation.resolved {
        write_vector(&resolved, name, &[*value], unit).map_err(&map)?;
    }
    write_string_attr(&resolved, "tolerance_rule", &simulation.tolerance_rule).map_err(&map)?;
    if !simulation.free_spin.is_empty() {
        let group = root.create_group("free_spin").map_err(&map)?;
        for (name, value, unit) in &simulation.free_spin {
            write_vector(&group, name, &[*value], unit).map_err(&map)?;
        }
    }
    let stats = root.create_group("stats").map_err(&map)?;
    for (name, value) in [
        ("steps", report.stats.steps),
        ("rejections", report.stats.rejections),
        ("event_retries", report.stats.event_retries),
        ("rhs_calls", report.stats.rhs_calls),
        ("jacobian_calls", report.stats.jacobian_calls),
        ("factorisations", report.stats.factorisations),
        ("newton_iterations", report.stats.newton_iterations),
        ("events", report.stats.events),
    ] {
        write_vector(&stats, name, &[value as f64], "1").map_err(&map)?;
    }
    write_vector(
        &stats,
        "switched_at",
        &[report.switched_at.unwrap_or(f64::NAN)],
        "s",
    )
    .map_err(&map)?;
    write_vector(&root, "final_state", &report.final_state, "SI").map_err(&map)?;
    let step = simulation.decimation.max(1);
    let recorder = simulation.recorder;
    let times: Vec<f64> = recorder.times.iter().step_by(step).copied().collect();
    let history = root.create_group("history").map_err(&map)?;
    write_vector(&history, "time", &times, "s").map_err(&map)?;
    write_vector(
        &history,
        "spin",
        &recorder
            .spins
            .iter()
            .step_by(step)
            .copied()
            .collect::<Vec<_>>(),
        "rad/s",
    )
    .map_err(&map)?;
    for (idx, name) in simulation.contact_names.iter().enumerate() {
        let group = history.create_group(name).map_err(&map)?;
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
            write_vector(&group, dataset, &values, unit).map_err(&map)?;
        }
    }
    let stations = history.create_group("stations").map_err(&map)?;
    for (idx, (station, x, y)) in simulation.stations.iter().enumerate() {
        let group = stations
            .create_group(&format!("station_{idx}"))
            .map_err(&map)?;
        write_vector(&group, "station", &[*station], "m").map_err(&map)?;
        write_vector(
            &group,
            "x",
            &x.iter().step_by(step).copied().collect::<Vec<_>>(),
            "m",
        )
        .map_err(&map)?;
        write_vector(
            &group,
            "y",
            &y.iter().step_by(step).copied().collect::<Vec<_>>(),
            "m",
        )
        .map_err(&map)?;
    }
    let analysis = simulation.analysis;
    let group = root.create_group("analysis").map_err(&map)?;
    write_vector(
        &group,
        "window",
        &[analysis.window_start, analysis.window_end],
        "s",
    )
    .map_err(&map)?;
    write_vector(&group, "mean_spin", &[analysis.mean_spin], "rad/s").map_err(&map)?;
    write_string_attr(&group, "regime", analysis.regime.name()).map_err(&map)?;
    write_vector(&group, "spin_torque", &[analysis.spin_torque], "N m").map_err(&map)?;
    write_vector(
        &group,
        "precession_locked",
        &[match analysis.precession_locked {
            Some(true) => 1.0,
            Some(false) => 0.0,
            None => f64::NAN,
        }],
        "1",
    )
    .map_err(&map)?;
    write_vector(
        &group,
        "phase_second_to_first",
        &[analysis.phase_second_to_first.unwrap_or(f64::NAN)],
        "rad",
    )
    .map_err(&map)?;
    for (idx, (name, contact)) in simulation
        .contact_names
        .iter()
        .zip(&analysis.contacts)
        .enumerate()
    {
        let sub = group.create_group(name).map_err(&map)?;
        write_string_attr(&sub, "regime", contact.regime.name()).map_err(&map)?;
        for (dataset, value, unit) in [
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
            (
                "spectrum_peak_frequency",
                contact.spectrum_peak.frequency,
                "rad/s",
            ),
            (
                "spectrum_peak_amplitude",
                contact.spectrum_peak.amplitude,
                "m",
            ),
            (
                "spectrum_resolution",
                contact.spectrum_peak.resolution,
                "rad/s",
            ),
        ] {
            write_vector(&sub, dataset, &[value], unit).map_err(&map)?;
        }
        for (dataset, stats, unit) in [
            ("displacement", contact.displacement, "m"),
            ("normal_force", contact.normal_force, "N"),
            ("friction_force", contact.friction_force, "N"),
            ("drag_torque", contact.drag_torque, "N m"),
            ("spin_torque", contact.spin_torque, "N m"),
        ] {
            write_vector(
                &sub,
                &format!("{dataset}_min_mean_max"),
                &[stats.min, stats.mean, stats.max],
                unit,
            )
            .map_err(&map)?;
        }
        let (frequencies, magnitudes) =
            full_spectrum(&simulation.window_signal(idx), simulation.sample_interval);
        write_vector(&sub, "spectrum_frequency", &frequencies, "rad/s").map_err(&map)?;
        write_vector(&sub, "spectrum_amplitude", &magnitudes, "m").map_err(&map)?;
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
    register_font();
    let err = figure_error(path);
    let n = contact_names.len().max(1);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let size = (600 * n as u32, 640);
    let mut layout = Layout::new(size.0, size.1);
    let root = BitMapBackend::new(&staged_path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = title(
        &root,
        &mut layout,
        &format!("Relative orbit at the contacts (steady window): {case}"),
        22,
    )
    .map_err(&err)?;
    for (idx, area) in root.split_evenly((1, n)).iter().enumerate() {
        let signal = &signals[idx];
        let clearance = clearances[idx];
        let extent = signal.iter().fold(clearance, |acc, z| acc.max(z.norm())) * 1.15;
        let area = title(area, &mut layout, &contact_names[idx], 20).map_err(&err)?;
        let label_areas = (45, 75);
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .margin_right(30)
            .x_label_area_size(label_areas.0)
            .y_label_area_size(label_areas.1)
            .build_cartesian_2d(-extent..extent, -extent..extent)
            .map_err(|e| err(e.to_string()))?;
        let (x_desc, y_desc) = (units.label("x", "m"), units.label("y", "m"));
        mesh(
            &mut chart,
            &mut layout,
            &Axes {
                x_desc: &x_desc,
                y_desc: &y_desc,
                label_size: 14,
                desc_size: 15,
                grid: true,
                label_areas,
            },
        )
        .map_err(&err)?;
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|k| {
                let angle = (k as f64).to_radians();
                (clearance * angle.cos(), clearance * angle.sin())
            })
            .collect();
        chart
            .draw_series(DashedLineSeries::new(
                circle.clone(),
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?;
        let orbit: Vec<(f64, f64)> = signal.iter().map(|z| (z.re, z.im)).collect();
        let colour = COLOURS[idx % 4];
        chart
            .draw_series(LineSeries::new(
                orbit.iter().copied(),
                colour.stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?;
        let mut points = line_pixels(&chart, &circle);
        let stride = (orbit.len() / 4000).max(1);
        let sampled: Vec<(f64, f64)> = orbit.iter().step_by(stride).copied().collect();
        points.extend(line_pixels(&chart, &sampled));
        layout.points.extend(points.iter().copied());
        let entries = [
            (
                "clearance C".to_string(),
                Sample::Line {
                    colour: BLACK.to_rgba(),
                    width: 1,
                    dashed: true,
                    marker: Marker::None,
                },
            ),
            (
                "d = z_r − z_s".to_string(),
                Sample::Line {
                    colour: colour.to_rgba(),
                    width: 1,
                    dashed: false,
                    marker: Marker::None,
                },
            ),
        ];
        legend_inside(&chart, &mut layout, &entries, 14, &points).map_err(&err)?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()?;
    Ok(layout)
}

/// Legend entries of the contacts: one line per contact in its colour.
fn contact_entries(names: &[String], width: u32) -> Vec<(String, Sample)> {
    names
        .iter()
        .enumerate()
        .map(|(idx, name)| {
            (
                name.clone(),
                Sample::Line {
                    colour: COLOURS[idx % 4].to_rgba(),
                    width,
                    dashed: false,
                    marker: Marker::None,
                },
            )
        })
        .collect()
}

/// Full spectrum (FFT of `x + iy` over the window): backward lines at negative
/// frequency; the legend in a strip below the plot. Returns what it drew where.
pub fn spectrum_png(
    path: &Path,
    case: &str,
    simulation: &SimulationOutput<'_>,
    units: Units,
) -> Result<Layout, IoError> {
    register_font();
    let err = figure_error(path);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let size = (1100, 650);
    let mut layout = Layout::new(size.0, size.1);
    let root = BitMapBackend::new(&staged_path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = title(
        &root,
        &mut layout,
        &format!("Full spectrum of d at the contacts: {case}"),
        22,
    )
    .map_err(&err)?;
    let entries = contact_entries(&simulation.contact_names, 2);
    let columns = entries.len().clamp(1, 4);
    let strip_height = legend_strip_height(entries.len(), columns, 15);
    let height = root.dim_in_pixel().1 as i32;
    let (root, strip) = root.split_vertically(height - strip_height);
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
    let label_areas = (50, 90);
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .margin_right(36)
        .x_label_area_size(label_areas.0)
        .y_label_area_size(label_areas.1)
        .build_cartesian_2d(-span..span, 0.0..top)
        .map_err(|e| err(e.to_string()))?;
    let x_desc = format!(
        "{}; negative = backward",
        units.label("precession frequency ω", "rad/s")
    );
    let y_desc = units.label("amplitude |Z(ω)|", "m");
    mesh(
        &mut chart,
        &mut layout,
        &Axes {
            x_desc: &x_desc,
            y_desc: &y_desc,
            label_size: 15,
            desc_size: 17,
            grid: true,
            label_areas,
        },
    )
    .map_err(&err)?;
    for (idx, (frequencies, magnitudes)) in spectra.iter().enumerate() {
        let line: Vec<(f64, f64)> = frequencies
            .iter()
            .zip(magnitudes)
            .filter(|(f, _)| f.abs() <= span)
            .map(|(f, m)| (*f, *m))
            .collect();
        chart
            .draw_series(LineSeries::new(
                line.iter().copied(),
                COLOURS[idx % 4].stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?;
        layout.points.extend(line_pixels(&chart, &line));
    }
    legend_strip(&strip, &mut layout, &entries, 15, columns).map_err(&err)?;
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()?;
    Ok(layout)
}

/// Penetration, normal force and friction force against time at each contact, one
/// panel each; the legend in a strip below them. Returns what it drew where.
pub fn forces_png(
    path: &Path,
    case: &str,
    simulation: &SimulationOutput<'_>,
    units: Units,
) -> Result<Layout, IoError> {
    register_font();
    let err = figure_error(path);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let size = (1100, 900);
    let mut layout = Layout::new(size.0, size.1);
    let root = BitMapBackend::new(&staged_path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = title(
        &root,
        &mut layout,
        &format!("Contact penetration and forces: {case}"),
        22,
    )
    .map_err(&err)?;
    let entries = contact_entries(&simulation.contact_names, 2);
    let columns = entries.len().clamp(1, 4);
    let strip_height = legend_strip_height(entries.len(), columns, 14);
    let height = root.dim_in_pixel().1 as i32;
    let (root, strip) = root.split_vertically(height - strip_height);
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
        let label_areas = (45, 90);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .margin_right(36)
            .x_label_area_size(label_areas.0)
            .y_label_area_size(label_areas.1)
            .build_cartesian_2d(t_start..t_end, (low - pad)..(high + pad))
            .map_err(|e| err(e.to_string()))?;
        mesh(
            &mut chart,
            &mut layout,
            &Axes {
                x_desc: &x_desc,
                y_desc: &label,
                label_size: 14,
                desc_size: 15,
                grid: true,
                label_areas,
            },
        )
        .map_err(&err)?;
        for idx in 0..simulation.contact_names.len() {
            let line: Vec<(f64, f64)> = recorder
                .times
                .iter()
                .zip(&recorder.contacts[idx])
                .step_by(stride)
                .map(|(t, s)| (*t, value(s)))
                .collect();
            chart
                .draw_series(LineSeries::new(
                    line.iter().copied(),
                    COLOURS[idx % 4].stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
            layout.points.extend(line_pixels(&chart, &line));
        }
    }
    legend_strip(&strip, &mut layout, &entries, 14, columns).map_err(&err)?;
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()?;
    Ok(layout)
}
