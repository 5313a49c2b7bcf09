//! Figures of a sweep map: precession and amplitude against speed (up and down, jumps
//! marked, the rigid-contact analytic whirl line and whip level overlaid), drag torque
//! against speed, a full-spectrum cascade, and the regime over parameter × speed.

use std::path::Path;

use plotters::prelude::*;

use crate::figures::{figure_error, format_tick, register_font};
use crate::sweep::{JumpRow, MapHeader, SweepRecord};
use crate::IoError;

/// The chart type of every speed panel.
type SpeedChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws the analytic overlay of a speed panel.
type Overlay<'o> = &'o dyn Fn(&mut SpeedChart<'_, '_>) -> Result<(), IoError>;

const UP: RGBColor = RGBColor(31, 90, 180);
const DOWN: RGBColor = RGBColor(200, 40, 40);
/// Colours of the analytic whirl cases (single/in phase, out of phase, …).
const CASE_COLOURS: [RGBColor; 3] = [
    RGBColor(90, 90, 90),
    RGBColor(150, 100, 30),
    RGBColor(40, 130, 120),
];

/// Colour of a regime code.
fn regime_colour(code: f64) -> RGBColor {
    match code as i64 {
        2 => RGBColor(31, 90, 180),
        3 => RGBColor(210, 60, 40),
        6 => RGBColor(240, 120, 90),
        4 => RGBColor(120, 170, 230),
        5 => RGBColor(150, 60, 150),
        1 => RGBColor(240, 180, 60),
        _ => RGBColor(225, 225, 225),
    }
}

fn speed_range(records: &[&SweepRecord]) -> (f64, f64) {
    let low = records
        .iter()
        .flat_map(|r| r.spin.iter())
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let high = records
        .iter()
        .flat_map(|r| r.spin.iter())
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    if low.is_finite() && high > low {
        (low, high)
    } else {
        (0.0, 1.0)
    }
}

/// One panel of a per-speed quantity for the up and down sweeps of a grid point.
fn speed_panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    path: &Path,
    records: &[&SweepRecord],
    y_label: &str,
    value: &dyn Fn(&SweepRecord, usize) -> f64,
    jumps: Option<&JumpRow>,
    theory: Overlay<'_>,
    include_zero: bool,
) -> Result<(), IoError> {
    let err = figure_error(path);
    let (x_low, x_high) = speed_range(records);
    let mut low = f64::INFINITY;
    let mut high = f64::NEG_INFINITY;
    for record in records {
        for idx in 0..record.spin.len() {
            let v = value(record, idx);
            if v.is_finite() {
                low = low.min(v);
                high = high.max(v);
            }
        }
    }
    if include_zero {
        low = low.min(0.0);
        high = high.max(0.0);
    }
    if !(low.is_finite() && high.is_finite()) || high <= low {
        low = -1.0;
        high = 1.0;
    }
    let pad = 0.08 * (high - low);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x_low..x_high, (low - pad)..(high + pad))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("spin Ω (rad/s)")
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .x_label_formatter(&|v| format_tick(*v))
        .y_label_formatter(&|v| format_tick(*v))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    theory(&mut chart)?;
    for record in records {
        let (colour, label) = if record.direction == "down" {
            (DOWN, "speed down")
        } else {
            (UP, "speed up")
        };
        let points: Vec<(f64, f64)> = (0..record.spin.len())
            .map(|idx| (record.spin[idx], value(record, idx)))
            .filter(|(_, v)| v.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(1)))
            .map_err(|e| err(e.to_string()))?;
        let up = record.direction != "down";
        chart
            .draw_series(points.iter().map(|p| {
                let (x, y) = *p;
                if up {
                    TriangleMarker::new((x, y), 5, colour.filled()).into_dyn()
                } else {
                    Cross::new((x, y), 4, colour.stroke_width(2)).into_dyn()
                }
            }))
            .map_err(|e| err(e.to_string()))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    if let Some(jumps) = jumps {
        for (spin, colour, label) in [
            (jumps.jump_up, UP, "jump-up"),
            (jumps.jump_down, DOWN, "jump-down"),
        ] {
            if spin.is_finite() {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(spin, low - pad), (spin, high + pad)],
                        6,
                        6,
                        colour.stroke_width(2),
                    ))
                    .map_err(|e| err(e.to_string()))?
                    .label(format!("{label} Ω = {}", format_tick(spin)))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            }
        }
    }
    crate::figures::legend(&mut chart, SeriesLabelPosition::LowerLeft, 14).map_err(&err)?;
    Ok(())
}

/// Precession of contact 1 against speed, with the rigid-contact analytic whirl line
/// `ω = −Ω R/C` over its window and the whip level `ω = −W_1` above it.
pub fn precession_png(
    path: &Path,
    title: &str,
    records: &[&SweepRecord],
    jumps: Option<&JumpRow>,
) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (1150, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(e.to_string()))?;
    let analytic = records.first().copied();
    let (x_low, x_high) = speed_range(records);
    let theory = |chart: &mut SpeedChart<'_, '_>| -> Result<(), IoError> {
        let Some(record) = analytic else {
            return Ok(());
        };
        let ratio = record.analytic_radius_to_clearance;
        if ratio.is_finite() {
            let mut labelled = std::collections::BTreeSet::new();
            for (window, case) in record
                .analytic_windows
                .iter()
                .zip(&record.analytic_window_case)
            {
                let (a, b) = (window[0].max(x_low), window[1].min(x_high));
                let case = *case as usize;
                if b > a {
                    let colour = CASE_COLOURS[case % CASE_COLOURS.len()].mix(0.45);
                    let series = chart
                        .draw_series(LineSeries::new(
                            vec![(a, -ratio * a), (b, -ratio * b)],
                            colour.stroke_width(7 + 4 * case as u32),
                        ))
                        .map_err(|e| err(e.to_string()))?;
                    if labelled.insert(case) {
                        let label = record.analytic_cases.get(case).cloned().unwrap_or_default();
                        series
                            .label(format!("analytic whirl ω = −ΩR/C, {label} (rigid)"))
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(7))
                            });
                    }
                }
            }
        }
        // The compliant windows (the simulation's contact stiffness): the edges
        // `(Ω, −W)` joined, a thin solid line over the rigid band.
        let mut labelled = std::collections::BTreeSet::new();
        for (window, case) in record
            .analytic_compliant_windows
            .iter()
            .zip(&record.analytic_compliant_window_case)
        {
            let (a, b) = (window[0].max(x_low), window[1].min(x_high));
            if b <= a || window[1] <= window[0] {
                continue;
            }
            let case = *case as usize;
            let slope = (window[3] - window[2]) / (window[1] - window[0]);
            let at = |spin: f64| -(window[2] + slope * (spin - window[0]));
            let colour = CASE_COLOURS[case % CASE_COLOURS.len()];
            let series = chart
                .draw_series(LineSeries::new(
                    vec![(a, at(a)), (b, at(b))],
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(e.to_string()))?;
            if labelled.insert(case) {
                let label = record.analytic_cases.get(case).cloned().unwrap_or_default();
                series
                    .label(format!(
                        "analytic whirl, {label}, compliant k_c = {} ({:.5}–{:.5})",
                        format_tick(record.analytic_contact_stiffness),
                        window[0],
                        window[1]
                    ))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
            }
        }
        for (case, whip) in record.analytic_case_whip.iter().enumerate() {
            if !whip.is_finite() {
                continue;
            }
            // From the top of the case's lowest window onwards.
            let start = record
                .analytic_windows
                .iter()
                .zip(&record.analytic_window_case)
                .find(|(_, c)| **c as usize == case)
                .map(|(w, _)| w[1])
                .unwrap_or(x_low)
                .max(x_low);
            let colour = CASE_COLOURS[case % CASE_COLOURS.len()];
            let label = record.analytic_cases.get(case).cloned().unwrap_or_default();
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(start, -whip), (x_high, -whip)],
                    10,
                    5,
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(e.to_string()))?
                .label(format!(
                    "analytic whip ω = −W₁ = −{}, {label}",
                    format_tick(*whip)
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        Ok(())
    };
    speed_panel(
        &root,
        path,
        records,
        "precession ω at contact 1 (rad/s)",
        &|r, i| r.contacts[0].precession[i],
        jumps,
        &theory,
        true,
    )?;
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}

/// Amplitude `|d|/C` and drag torque against speed, contact 1.
pub fn amplitude_torque_png(
    path: &Path,
    title: &str,
    records: &[&SweepRecord],
    jumps: Option<&JumpRow>,
    clearance: f64,
) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (1150, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(e.to_string()))?;
    let panels = root.split_evenly((2, 1));
    let none = |_: &mut SpeedChart<'_, '_>| -> Result<(), IoError> { Ok(()) };
    speed_panel(
        &panels[0],
        path,
        records,
        "amplitude mean |d| / C at contact 1",
        &|r, i| r.contacts[0].amplitude[i] / clearance,
        jumps,
        &none,
        true,
    )?;
    speed_panel(
        &panels[1],
        path,
        records,
        "drag torque R|F_t| at contact 1 (N m)",
        &|r, i| r.contacts[0].drag_torque[i],
        jumps,
        &none,
        true,
    )?;
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}

/// Full-spectrum cascade: spectrum of `d` at contact 1 (colour, log scale) against
/// precession frequency and speed, for one sweep.
pub fn cascade_png(
    path: &Path,
    title: &str,
    record: &SweepRecord,
    frequencies: &[f64],
) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (1150, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let bins = record.spectrum_bins;
    let n = record.spin.len();
    if bins == 0 || n == 0 || frequencies.len() != bins {
        root.draw(&Text::new(
            "no spectrum stored (sweep.spectrum_bins = 0)",
            (100, 100),
            ("sans-serif", 20),
        ))
        .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
        return staged.commit();
    }
    let f_low = frequencies[0];
    let f_high = frequencies[bins - 1];
    let df = (f_high - f_low) / (bins - 1).max(1) as f64;
    let mut spins: Vec<(usize, f64)> = record.spin.iter().copied().enumerate().collect();
    spins.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (s_low, s_high) = (spins[0].1, spins[n - 1].1);
    let ds = if n > 1 {
        (s_high - s_low) / (n - 1) as f64
    } else {
        1.0
    };
    let top = record
        .spectrum
        .iter()
        .cloned()
        .fold(0.0_f64, f64::max)
        .max(1e-300);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (f_low - 0.5 * df)..(f_high + 0.5 * df),
            (s_low - 0.5 * ds)..(s_high + 0.5 * ds),
        )
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("precession frequency ω (rad/s); negative = backward")
        .y_desc(format!("spin Ω (rad/s), {} sweep", record.direction))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .x_label_formatter(&|v| format_tick(*v))
        .y_label_formatter(&|v| format_tick(*v))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    // Colour: 0 (white) at 1e-4 of the peak and below, to dark at the peak (log scale).
    let shade = |value: f64| {
        let level = ((value / top).max(1e-4).log10() + 4.0) / 4.0;
        let level = level.clamp(0.0, 1.0);
        RGBColor(
            (255.0 * (1.0 - level)) as u8,
            (255.0 * (1.0 - 0.75 * level)) as u8,
            (255.0 * (1.0 - 0.35 * level)) as u8,
        )
    };
    for (speed_idx, spin) in &spins {
        let row = &record.spectrum[speed_idx * bins..(speed_idx + 1) * bins];
        chart
            .draw_series(row.iter().enumerate().map(|(bin, value)| {
                let f = frequencies[bin];
                Rectangle::new(
                    [
                        (f - 0.5 * df, spin - 0.5 * ds),
                        (f + 0.5 * df, spin + 0.5 * ds),
                    ],
                    shade(*value).filled(),
                )
            }))
            .map_err(|e| err(e.to_string()))?;
    }
    if record.analytic_radius_to_clearance.is_finite() {
        let ratio = record.analytic_radius_to_clearance;
        chart
            .draw_series(DashedLineSeries::new(
                vec![(-ratio * s_low, s_low), (-ratio * s_high, s_high)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?
            .label("rolling ω = −ΩR/C")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        crate::figures::legend(&mut chart, SeriesLabelPosition::MiddleRight, 14).map_err(&err)?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}

/// Regime over the first grid axis × speed, up and down panels.
pub fn regime_map_png(
    path: &Path,
    title: &str,
    header: &MapHeader,
    records: &[SweepRecord],
) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (1400, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(e.to_string()))?;
    let axis_name = header
        .axis_names
        .first()
        .cloned()
        .unwrap_or_else(|| "grid point".into());
    let axis_value = |record: &SweepRecord| {
        record
            .axis_values
            .first()
            .copied()
            .unwrap_or(record.grid_idx as f64)
    };
    let mut values: Vec<f64> = records.iter().map(axis_value).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let all: Vec<&SweepRecord> = records.iter().collect();
    let (x_low, x_high) = speed_range(&all);
    for (area, direction) in root.split_evenly((1, 2)).iter().zip(["up", "down"]) {
        // Row k spans the midpoints to its neighbours, so uneven axes leave no gaps.
        let n_rows = values.len();
        let edge = |k: usize| -> (f64, f64) {
            let v = values[k];
            let below = if k > 0 {
                0.5 * (v - values[k - 1])
            } else if n_rows > 1 {
                0.5 * (values[1] - v)
            } else {
                0.5
            };
            let above = if k + 1 < n_rows {
                0.5 * (values[k + 1] - v)
            } else {
                below
            };
            (v - below, v + above)
        };
        let (y_low, y_high) = if n_rows == 0 {
            (0.0, 1.0)
        } else {
            (edge(0).0, edge(n_rows - 1).1)
        };
        let mut chart = ChartBuilder::on(area)
            .caption(format!("speed {direction}"), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(x_low..x_high, y_low..y_high)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("spin Ω (rad/s)")
            .y_desc(axis_name.clone())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(*v))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for record in records.iter().filter(|r| r.direction == direction) {
            let y = axis_value(record);
            let row = values.iter().position(|v| *v == y).unwrap_or(0);
            let (row_low, row_high) = edge(row);
            let mut sorted: Vec<(f64, f64)> = record
                .spin
                .iter()
                .copied()
                .zip(record.regime.iter().copied())
                .collect();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (idx, (spin, code)) in sorted.iter().enumerate() {
                let left = if idx == 0 {
                    *spin
                } else {
                    0.5 * (spin + sorted[idx - 1].0)
                };
                let right = if idx + 1 == sorted.len() {
                    *spin
                } else {
                    0.5 * (spin + sorted[idx + 1].0)
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(left, row_low), (right, row_high)],
                        regime_colour(*code).filled(),
                    )))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        for (code, label) in [
            (0.0, "no contact"),
            (1.0, "intermittent rub"),
            (2.0, "whirl (all rolling)"),
            (3.0, "whip (all slipping)"),
            (4.0, "single-contact whirl"),
            (5.0, "mixed roll/slip"),
        ] {
            let colour = regime_colour(code);
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(|e| err(e.to_string()))?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 18, y + 6)], colour.filled())
                });
        }
        crate::figures::legend(&mut chart, SeriesLabelPosition::UpperLeft, 13).map_err(&err)?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}
