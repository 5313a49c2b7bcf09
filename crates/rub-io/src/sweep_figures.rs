//! Figures of a sweep map: precession and amplitude against speed (up and down, jumps
//! marked, the rigid-contact analytic whirl line and whip level overlaid), drag torque
//! against speed, a full-spectrum cascade, and the regime over parameter × speed.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figures::{
    axes_chart, draw_png, format_tick, legend_inside, legend_strip, line_pixels, pixels,
    split_legend_strip, title, Axes, DrawResult, Layout, Marker, Sample, Units,
};
use crate::sweep::{JumpRow, MapHeader, SweepRecord};
use crate::IoError;

/// The chart type of every speed panel.
type SpeedChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Legend entries and the plotted points (data coordinates) of what a panel drew.
type Drawn = (Vec<(String, Sample)>, Vec<(f64, f64)>);

/// Draws the analytic overlay of a speed panel.
type Overlay<'o> = &'o dyn Fn(&mut SpeedChart<'_, '_>) -> DrawResult<Drawn>;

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

/// Line sample of a legend entry.
fn line(colour: RGBColor, width: u32, dashed: bool, marker: Marker) -> Sample {
    Sample::Line {
        colour: colour.to_rgba(),
        width,
        dashed,
        marker,
    }
}

/// One panel of a per-speed quantity for the up and down sweeps of a grid point, its
/// legend inside the plot where it covers no point or line.
#[allow(clippy::too_many_arguments)]
fn speed_panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    layout: &mut Layout,
    units: Units,
    records: &[&SweepRecord],
    y_label: &str,
    value: &dyn Fn(&SweepRecord, usize) -> f64,
    jumps: Option<&JumpRow>,
    theory: Overlay<'_>,
    include_zero: bool,
) -> DrawResult {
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
    let x_desc = units.label("spin Ω", "rad/s");
    let mut chart = axes_chart(
        area,
        layout,
        (12, 36),
        (x_low..x_high, (low - pad)..(high + pad)),
        &Axes::new(&x_desc, y_label, (15, 17), (50, 80)),
    )?;
    let (mut entries, theory_points) = theory(&mut chart)?;
    let mut points = line_pixels(&chart, &theory_points);
    for record in records {
        let up = record.direction != "down";
        let (colour, label, marker) = if up {
            (UP, "speed up", Marker::Triangle)
        } else {
            (DOWN, "speed down", Marker::Cross)
        };
        let series: Vec<(f64, f64)> = (0..record.spin.len())
            .map(|idx| (record.spin[idx], value(record, idx)))
            .filter(|(_, v)| v.is_finite())
            .collect();
        chart.draw_series(LineSeries::new(series.clone(), colour.stroke_width(1)))?;
        chart.draw_series(series.iter().map(|p| {
            let (x, y) = *p;
            if up {
                TriangleMarker::new((x, y), 5, colour.filled()).into_dyn()
            } else {
                Cross::new((x, y), 4, colour.stroke_width(2)).into_dyn()
            }
        }))?;
        points.extend(line_pixels(&chart, &series));
        entries.push((label.to_string(), line(colour, 1, false, marker)));
    }
    if let Some(jumps) = jumps {
        for (spin, colour, label) in [
            (jumps.jump_up, UP, "jump-up"),
            (jumps.jump_down, DOWN, "jump-down"),
        ] {
            if spin.is_finite() {
                let vertical = vec![(spin, low - pad), (spin, high + pad)];
                chart.draw_series(DashedLineSeries::new(
                    vertical.clone(),
                    6,
                    6,
                    colour.stroke_width(2),
                ))?;
                points.extend(line_pixels(&chart, &vertical));
                entries.push((
                    format!("{label} Ω = {}", crate::figures::format_value(spin)),
                    line(colour, 2, true, Marker::None),
                ));
            }
        }
    }
    layout.points.extend(points.iter().copied());
    legend_inside(&chart, layout, &entries, 14, &points)?;
    Ok(())
}

/// Whether a speed's precession is drawn: the system was in contact over its analysis
/// window (regime code ≠ 0, physics.md §4). With every contact open (`max|d| < C` and no
/// sample with `N > 0` at each) the orbit is the free motion of the linear rotor and
/// stator, its `mean Im(ḋ/d)` a ring-down frequency (black-case-a: ω = −1, the rotor's own
/// mode) or the unbalance's synchronous `+Ω`, not the precession of a whirl or whip, however
/// large the orbit. The regime, not whether the speed settled, decides, so ramped and
/// transient sweeps (never settled) follow the same rule. A contact that is open while
/// another touches still shows the rotor's whirl, locked to the touching contact's, and is
/// drawn.
pub fn precession_drawn(record: &SweepRecord, idx: usize) -> bool {
    record.regime.get(idx).is_some_and(|code| *code != 0.0)
}

/// Precession of contact 1 against speed, with the rigid-contact analytic whirl line
/// `ω = −Ω R/C` over its window and the whip level `ω = −W_1` above it. Speeds out of
/// contact ([`precession_drawn`]) are left out.
pub fn precession_png(
    path: &Path,
    title_text: &str,
    records: &[&SweepRecord],
    jumps: Option<&JumpRow>,
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1150, 760);
    draw_png(path, size, (title_text, 22), |root, layout| {
        let analytic = records.first().copied();
        let (x_low, x_high) = speed_range(records);
        let theory = |chart: &mut SpeedChart<'_, '_>| -> DrawResult<Drawn> {
            let mut drawn = (Vec::new(), Vec::new());
            if let Some(record) = analytic {
                let analytic = Analytic {
                    record,
                    x_low,
                    x_high,
                };
                analytic.rigid_whirl_bands(chart, &mut drawn)?;
                analytic.compliant_whirl_windows(chart, &mut drawn)?;
                analytic.whip_levels(chart, &mut drawn)?;
            }
            Ok(drawn)
        };
        speed_panel(
            root,
            layout,
            units,
            records,
            &units.label("precession ω at contact 1", "rad/s"),
            &|r, i| {
                if precession_drawn(r, i) {
                    r.contacts[0].precession[i]
                } else {
                    f64::NAN
                }
            },
            jumps,
            &theory,
            true,
        )?;
        Ok(())
    })
}

/// The analytic overlay of the precession figure: one sweep's analytic windows and whip
/// levels over the speed range `x_low..x_high`.
struct Analytic<'r> {
    record: &'r SweepRecord,
    x_low: f64,
    x_high: f64,
}

impl Analytic<'_> {
    /// The rigid-contact analytic whirl line `ω = −Ω R/C` over each case's window, wide and
    /// pale, labelled once per case.
    fn rigid_whirl_bands(&self, chart: &mut SpeedChart<'_, '_>, drawn: &mut Drawn) -> DrawResult {
        let (record, x_low, x_high) = (self.record, self.x_low, self.x_high);
        let (entries, points) = drawn;
        let ratio = record.analytic_radius_to_clearance;
        if ratio.is_finite() {
            let mut labelled = std::collections::BTreeSet::new();
            for (window, case) in
                std::iter::zip(&record.analytic_windows, &record.analytic_window_case)
            {
                let (a, b) = (window[0].max(x_low), window[1].min(x_high));
                let case = *case as usize;
                if b > a {
                    let colour = CASE_COLOURS[case % CASE_COLOURS.len()].mix(0.45);
                    let width = 7 + 4 * case as u32;
                    let band = vec![(a, -ratio * a), (b, -ratio * b)];
                    chart.draw_series(LineSeries::new(band.clone(), colour.stroke_width(width)))?;
                    points.extend(band);
                    if labelled.insert(case) {
                        let label = record.analytic_cases.get(case).cloned().unwrap_or_default();
                        entries.push((
                            format!("analytic whirl ω = −ΩR/C, {label} (rigid)"),
                            Sample::line(colour, width, false),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The compliant windows (the simulation's contact stiffness): the edges `(Ω, −W)`
    /// joined, a thin solid line over the rigid band, labelled once per case.
    fn compliant_whirl_windows(
        &self,
        chart: &mut SpeedChart<'_, '_>,
        drawn: &mut Drawn,
    ) -> DrawResult {
        let (record, x_low, x_high) = (self.record, self.x_low, self.x_high);
        let (entries, points) = drawn;
        let mut labelled = std::collections::BTreeSet::new();
        let windows = &record.analytic_compliant_windows;
        for (window, case) in std::iter::zip(windows, &record.analytic_compliant_window_case) {
            let (a, b) = (window[0].max(x_low), window[1].min(x_high));
            if b <= a || window[1] <= window[0] {
                continue;
            }
            let case = *case as usize;
            let slope = (window[3] - window[2]) / (window[1] - window[0]);
            let at = |spin: f64| -(window[2] + slope * (spin - window[0]));
            let colour = CASE_COLOURS[case % CASE_COLOURS.len()];
            let thin = vec![(a, at(a)), (b, at(b))];
            chart.draw_series(LineSeries::new(thin.clone(), colour.stroke_width(2)))?;
            points.extend(thin);
            if labelled.insert(case) {
                let label = record.analytic_cases.get(case).cloned().unwrap_or_default();
                entries.push((
                    format!(
                        "analytic whirl, {label}, compliant k_c = {} (Ω {}–{})",
                        format_tick(record.analytic_contact_stiffness),
                        format_tick(window[0]),
                        format_tick(window[1])
                    ),
                    line(colour, 2, false, Marker::None),
                ));
            }
        }
        Ok(())
    }

    /// Each case's whip level `ω = −W₁`, dashed, from the top of its lowest whirl window.
    fn whip_levels(&self, chart: &mut SpeedChart<'_, '_>, drawn: &mut Drawn) -> DrawResult {
        let (record, x_low, x_high) = (self.record, self.x_low, self.x_high);
        let (entries, points) = drawn;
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
            let level = vec![(start, -whip), (x_high, -whip)];
            chart.draw_series(DashedLineSeries::new(
                level.clone(),
                10,
                5,
                colour.stroke_width(2),
            ))?;
            points.extend(level);
            entries.push((
                format!("analytic whip ω = −W₁ = −{}, {label}", format_tick(*whip)),
                line(colour, 2, true, Marker::None),
            ));
        }
        Ok(())
    }
}

/// Amplitude `|d|/C` and drag torque against speed, contact 1.
pub fn amplitude_torque_png(
    path: &Path,
    title_text: &str,
    records: &[&SweepRecord],
    jumps: Option<&JumpRow>,
    clearance: f64,
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1150, 1000);
    draw_png(path, size, (title_text, 22), |root, layout| {
        let panels = root.split_evenly((2, 1));
        let none =
            |_: &mut SpeedChart<'_, '_>| -> DrawResult<Drawn> { Ok((Vec::new(), Vec::new())) };
        speed_panel(
            &panels[0],
            layout,
            units,
            records,
            "amplitude mean |d| / C at contact 1",
            &|r, i| r.contacts[0].amplitude[i] / clearance,
            jumps,
            &none,
            true,
        )?;
        speed_panel(
            &panels[1],
            layout,
            units,
            records,
            &units.label("drag torque R|F_t| at contact 1", "N m"),
            &|r, i| r.contacts[0].drag_torque[i],
            jumps,
            &none,
            true,
        )?;
        Ok(())
    })
}

/// Decades of the cascade's colour scale below the peak: amplitudes under
/// `10^-CASCADE_DECADES` of the peak are white. Two decades keep the Hann window's
/// leakage (first side lobe −31 dB, i.e. 0.028 of a line) from filling the picture.
pub const CASCADE_DECADES: f64 = 2.0;

/// Colour of a cascade cell at `level` in `[0, 1]` (0 white at the floor, 1 the peak).
fn cascade_shade(level: f64) -> RGBColor {
    let level = level.clamp(0.0, 1.0);
    RGBColor(
        (255.0 * (1.0 - level)) as u8,
        (255.0 * (1.0 - 0.75 * level)) as u8,
        (255.0 * (1.0 - 0.35 * level)) as u8,
    )
}

/// Frequency resolution `Δω = 2π/T` (rad/s) of a spectrum over a window of `T` s: the
/// spacing of the window's own DFT bins. The Hann window's main lobe spans `±2Δω`, so a
/// pure line fills about `2Δω` above half its peak whatever the stored bin spacing; only a
/// longer window sharpens it.
pub fn cascade_resolution(record_window: f64) -> f64 {
    2.0 * std::f64::consts::PI / record_window
}

/// Full-spectrum cascade: spectrum of `d` at contact 1 (colour, log scale over
/// [`CASCADE_DECADES`] decades below the peak, with a colour bar) against precession
/// frequency and speed, for one sweep. The frequency axis spans the band where some
/// speed rises above the colour floor, and zero. Under the colour bar the figure states
/// its resolution [`cascade_resolution`] for the analysis window `record_window` (s;
/// NaN: not stated): a line is as wide as the window allows, not as the stored bins.
pub fn cascade_png(
    path: &Path,
    title_text: &str,
    record: &SweepRecord,
    frequencies: &[f64],
    record_window: f64,
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1150, 800);
    let bins = record.spectrum_bins;
    let n = record.spin.len();
    draw_png(path, size, (title_text, 22), |root, layout| {
        if bins == 0 || n == 0 || frequencies.len() != bins {
            let text = "no spectrum stored (sweep.spectrum_bins = 0)";
            title(root, layout, text, 20)?;
            return Ok(());
        }
        let df = (frequencies[bins - 1] - frequencies[0]) / (bins - 1).max(1) as f64;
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
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max)
            .max(1e-300);
        let floor = 10f64.powf(-CASCADE_DECADES);
        let level =
            |value: f64| ((value / top).max(floor).log10() + CASCADE_DECADES) / CASCADE_DECADES;
        // Frequency band holding every cell above the floor, and the strongest line.
        let mut band = (f64::INFINITY, f64::NEG_INFINITY);
        for row in record.spectrum.chunks(bins) {
            for (bin, value) in row.iter().enumerate() {
                if *value > floor * top {
                    band = (band.0.min(frequencies[bin]), band.1.max(frequencies[bin]));
                }
            }
        }
        let (f_low, f_high) = if band.0 <= band.1 {
            let (low, high) = (band.0.min(0.0), band.1.max(0.0));
            let pad = 0.08 * (high - low).max(4.0 * df);
            (
                (low - pad).max(frequencies[0]),
                (high + pad).min(frequencies[bins - 1]),
            )
        } else {
            (frequencies[0], frequencies[bins - 1])
        };
        let (plot, side) = root.split_horizontally(root.dim_in_pixel().0 as i32 - 190);
        let x_desc = units.label("precession frequency ω, negative = backward", "rad/s");
        let y_desc = units.label(&format!("spin Ω, {} sweep", record.direction), "rad/s");
        let mut chart = axes_chart(
            &plot,
            layout,
            (14, 30),
            (f_low..f_high, (s_low - 0.5 * ds)..(s_high + 0.5 * ds)),
            &Axes {
                grid: false,
                ..Axes::new(&x_desc, &y_desc, (15, 17), (50, 80))
            },
        )?;
        for (speed_idx, spin) in &spins {
            let row = &record.spectrum[speed_idx * bins..(speed_idx + 1) * bins];
            let shown = row
                .iter()
                .enumerate()
                .filter(|(bin, v)| {
                    **v > floor * top && (f_low..=f_high).contains(&frequencies[*bin])
                })
                .map(|(bin, _)| (frequencies[bin], *spin));
            layout.points.extend(pixels(&chart, shown));
            chart.draw_series(
                row.iter()
                    .enumerate()
                    .filter(|(bin, v)| {
                        let f = frequencies[*bin];
                        f >= f_low - df && f <= f_high + df && **v > floor * top
                    })
                    .map(|(bin, value)| {
                        let f = frequencies[bin];
                        Rectangle::new(
                            [
                                ((f - 0.5 * df).max(f_low), spin - 0.5 * ds),
                                ((f + 0.5 * df).min(f_high), spin + 0.5 * ds),
                            ],
                            cascade_shade(level(*value)).filled(),
                        )
                    }),
            )?;
        }
        let mut entries = Vec::new();
        if record.analytic_radius_to_clearance.is_finite() {
            let ratio = record.analytic_radius_to_clearance;
            let rolling: Vec<(f64, f64)> = [s_low, s_high]
                .iter()
                .map(|s| (-ratio * s, *s))
                .filter(|(f, _)| *f >= f_low && *f <= f_high)
                .collect();
            chart.draw_series(DashedLineSeries::new(rolling, 6, 4, BLACK.stroke_width(1)))?;
            entries.push((
                "rolling ω = −ΩR/C".to_string(),
                line(BLACK, 1, true, Marker::None),
            ));
        }
        // Colour bar: level against |D|/peak, log scale.
        let (sx, sy) = side.get_pixel_range();
        let (bar_x0, bar_x1) = (sx.start + 20, sx.start + 50);
        let (bar_y0, bar_y1) = (sy.start + 40, sy.start + 40 + (sy.end - sy.start) / 2);
        let (ox, oy) = side.get_base_pixel();
        let local = |(x, y): (i32, i32)| (x - ox, y - oy);
        for y in bar_y0..bar_y1 {
            let lv = 1.0 - (y - bar_y0) as f64 / (bar_y1 - bar_y0) as f64;
            side.draw(&Rectangle::new(
                [local((bar_x0, y)), local((bar_x1, y + 1))],
                cascade_shade(lv).filled(),
            ))?;
        }
        side.draw(&Rectangle::new(
            [local((bar_x0, bar_y0)), local((bar_x1, bar_y1))],
            BLACK.stroke_width(1),
        ))?;
        let tick_style = TextStyle::from(("sans-serif", 14).into_font());
        // Draws `text` anchored at `anchor` (canvas pixels) by `vpos` and its left edge,
        // recording its box.
        let mut label = |text: &str, anchor: (i32, i32), vpos: VPos| -> DrawResult {
            let pos = (HPos::Left, vpos);
            let text_box = crate::figures::text_box(&side, text, &tick_style, anchor, pos);
            layout.texts.push((text.to_string(), text_box));
            let style = tick_style.pos(Pos::new(HPos::Left, vpos));
            Ok(side.draw(&Text::new(text, local(anchor), style))?)
        };
        let decades = CASCADE_DECADES as i32;
        for k in 0..=decades {
            let y = bar_y0 + (bar_y1 - bar_y0) * k / decades;
            let text = if k == 0 {
                "1 (peak)".to_string()
            } else {
                format!("1e-{k}")
            };
            label(&text, (bar_x1 + 6, y), VPos::Center)?;
        }
        label("|D(ω)| / peak", (bar_x0, bar_y0 - 12), VPos::Bottom)?;
        let mut below = bar_y1 + 30;
        if record_window.is_finite() && record_window > 0.0 {
            let resolution = cascade_resolution(record_window);
            let (per_second, second) = match units {
                Units::Si => (" rad/s", " s"),
                Units::Nondimensional => ("", ""),
            };
            let lines = [
                "resolution Δω = 2π/T".to_string(),
                format!("= {}{per_second}", format_tick(resolution)),
                format!("T = record window {}{second}", format_tick(record_window)),
                "(a longer T sharpens)".to_string(),
            ];
            for text in &lines {
                label(text, (bar_x0 - 10, below), VPos::Top)?;
                below += 20;
            }
            below += 10;
        }
        let (_, strip) = side.split_vertically(below - sy.start);
        legend_strip(&strip, layout, &entries, 13, 1)?;
        Ok(())
    })
}

/// Regime codes and their legend labels, in the order the legend lists them.
const REGIMES: [(f64, &str); 7] = [
    (0.0, "no contact"),
    (1.0, "intermittent rub"),
    (2.0, "whirl (all rolling)"),
    (3.0, "whip (all slipping)"),
    (6.0, "modulated whip"),
    (4.0, "single-contact whirl"),
    (5.0, "mixed roll/slip"),
];

/// Regime over the first grid axis × speed, up and down panels, the legend in a strip
/// below both (the map fills its plots).
pub fn regime_map_png(
    path: &Path,
    title_text: &str,
    header: &MapHeader,
    records: &[SweepRecord],
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1400, 760);
    draw_png(path, size, (title_text, 22), |root, layout| {
        let (root, strip) = split_legend_strip(root, REGIMES.len(), 4, 14);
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
            let area = title(area, layout, &format!("speed {direction}"), 18)?;
            let x_desc = units.label("spin Ω", "rad/s");
            let mut chart = axes_chart(
                &area,
                layout,
                (12, 36),
                (x_low..x_high, y_low..y_high),
                &Axes {
                    grid: false,
                    ..Axes::new(&x_desc, &axis_name, (14, 15), (50, 90))
                },
            )?;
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
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(left, row_low), (right, row_high)],
                        regime_colour(*code).filled(),
                    )))?;
                    layout
                        .points
                        .extend(pixels(&chart, [(*spin, 0.5 * (row_low + row_high))]));
                }
            }
        }
        let entries: Vec<(String, Sample)> = REGIMES
            .iter()
            .map(|(code, label)| {
                (
                    label.to_string(),
                    Sample::Patch(regime_colour(*code).to_rgba()),
                )
            })
            .collect();
        legend_strip(&strip, layout, &entries, 14, 4)?;
        Ok(())
    })
}
