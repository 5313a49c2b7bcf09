//! PNG figures drawn with plotters. Text uses the DejaVu Sans font embedded in
//! this crate (`assets/`, Bitstream Vera licence), registered once per process.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, RGBAColor};
use rub_model::{Campbell, TrackLabel, WhirlDirection};

use crate::IoError;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font as "sans-serif" (idempotent).
pub fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType font shipped with the crate.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, FONT);
    });
}

/// Maps a drawing error on `path` into [`IoError::Figure`].
pub(crate) fn figure_error(path: &Path) -> impl Fn(String) -> IoError + '_ {
    move |message| IoError::Figure {
        path: path.display().to_string(),
        message,
    }
}

/// What a drawing step fails with: a plotters error or a message.
pub(crate) type DrawResult<T = ()> = Result<T, Box<dyn std::error::Error>>;

/// The drawing area of a figure's bitmap.
pub(crate) type Canvas<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// Draws one PNG figure of `size` pixels to `path` through a temporary file
/// ([`crate::h5::StagedFile`]): a white canvas, the title `heading` (text, font size)
/// centred at its top, then `body` in the area below the title. The file is renamed into
/// place only when the whole figure is drawn; a drawing error is an [`IoError::Figure`]
/// naming `path`. Returns what was drawn where.
pub(crate) fn draw_png(
    path: &Path,
    size: (u32, u32),
    heading: (&str, u32),
    body: impl FnOnce(&Canvas<'_>, &mut Layout) -> DrawResult,
) -> Result<Layout, IoError> {
    register_font();
    let staged = crate::h5::StagedFile::new(path)?;
    let mut layout = Layout::new(size.0, size.1);
    let drawn = (|| -> DrawResult {
        let root = BitMapBackend::new(staged.path(), size).into_drawing_area();
        root.fill(&WHITE)?;
        let below = title(&root, &mut layout, heading.0, heading.1)?;
        body(&below, &mut layout)?;
        root.present()?;
        Ok(())
    })();
    drawn.map_err(|e| figure_error(path)(e.to_string()))?;
    staged.commit()?;
    Ok(layout)
}

/// The chart on `area`, margins `(all sides, right)` px, over `x × y`, its axes drawn
/// and recorded by [`mesh`].
pub(crate) fn axes_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    layout: &mut Layout,
    margins: (u32, u32),
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    axes: &Axes<'_>,
) -> Result<Chart2d<'a, DB>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(margins.0)
        .margin_right(margins.1)
        .x_label_area_size(axes.label_areas.0)
        .y_label_area_size(axes.label_areas.1)
        .build_cartesian_2d(x, y)
        .map_err(|e| e.to_string())?;
    mesh(&mut chart, layout, axes)?;
    Ok(chart)
}

/// Relative gap below which two frequencies of a non-rotating body are one degenerate
/// forward/backward pair (drawn once).
const DEGENERATE: f64 = 1e-6;

/// Campbell diagram: one panel per model, damped natural frequency `|Im λ|` against
/// spin, the synchronous line `ω = Ω` dashed grey. A rotating model's lines are its
/// tracked lines (`Campbell::tracks`, modes followed by shape correlation, so lines
/// cross where modes cross), each point in the style of its label there: forward blue
/// (solid), backward red (dashed, so a degenerate pair shows both), mixed purple,
/// neutral (overdamped) grey; a diagram without tracks is drawn from the lowest modes
/// of each direction by frequency. The stator does not spin: its modes are drawn once,
/// black, as "stationary". Axes in rad/s, or nondimensional.
pub fn campbell_png(
    path: &Path,
    title_text: &str,
    models: &[(String, Campbell)],
    per_direction: usize,
    units: Units,
) -> Result<Layout, IoError> {
    let panels = models.len().max(1) as u32;
    let size = (620 * panels, 560);
    draw_png(path, size, (title_text, 26), |root, layout| {
        let areas = root.split_evenly((1, models.len().max(1)));
        let grey = RGBColor(120, 120, 120).to_rgba();
        for ((name, campbell), area) in models.iter().zip(areas.iter()) {
            let stationary = name == "stator" || campbell.name == "stator";
            let mut families = mode_families(campbell, stationary, per_direction);
            // Tracked lines (rotating models with tracks): the 2·per_direction lines of
            // lowest frequency, each drawn spin to spin in the style of its label there.
            let tracked = if stationary || campbell.tracks.n_lines == 0 {
                Vec::new()
            } else {
                tracked_lines(campbell, 2 * per_direction)
            };
            if !tracked.is_empty() {
                families.clear();
            }
            let spin_max = campbell
                .spins
                .iter()
                .cloned()
                .fold(0.0_f64, f64::max)
                .max(1e-12);
            let spin_min = campbell.spins.iter().cloned().fold(f64::INFINITY, f64::min);
            let spin_min = if spin_min < spin_max { spin_min } else { 0.0 };
            let frequency_max = families
                .iter()
                .flat_map(|f| f.3.iter().flatten())
                .chain(tracked.iter().flatten().flatten().map(|(_, (_, f))| f))
                .fold(0.0_f64, |a, b| a.max(*b));
            // Head room above the highest line for the legend.
            let frequency_max = if frequency_max > 0.0 {
                frequency_max * 1.35
            } else {
                1.0
            };
            let area = title(area, layout, name, 22)?;
            let x_desc = units.label("spin Ω", "rad/s");
            let y_desc = units.label("natural frequency |Im λ|", "rad/s");
            let mut chart = axes_chart(
                &area,
                layout,
                (12, 36),
                (spin_min..spin_max, 0.0..frequency_max),
                &Axes::new(&x_desc, &y_desc, (15, 17), (50, 80)),
            )?;
            let synchronous_top = spin_max.min(frequency_max);
            let synchronous = vec![
                (spin_min.max(0.0), spin_min.max(0.0)),
                (synchronous_top, synchronous_top),
            ];
            chart.draw_series(DashedLineSeries::new(
                synchronous.clone(),
                6,
                4,
                grey.stroke_width(1),
            ))?;
            let mut points = line_pixels(&chart, &synchronous);
            let mut entries = vec![("ω = Ω".to_string(), Sample::line(grey, 1, true))];
            let drawn = (&mut points, &mut entries);
            draw_families(
                &mut chart,
                campbell,
                &families,
                (per_direction, frequency_max),
                drawn,
            )?;
            draw_tracked(&mut chart, &tracked, (&mut points, &mut entries))?;
            layout.points.extend(points.iter().copied());
            legend_inside(&chart, layout, &entries, 15, &points)?;
        }
        Ok(())
    })
}

/// Where a panel's drawing functions record what they drew: the plotted points (canvas
/// pixels) and the legend entries.
type Recorded<'r> = (&'r mut Vec<(i32, i32)>, &'r mut Vec<(String, Sample)>);

/// Lines of one Campbell panel drawn mode by mode: (legend label, colour, dashed,
/// `rows[spin][k]` of frequencies).
type Family<'l> = (&'l str, RGBAColor, bool, Vec<Vec<f64>>);

/// The mode families of one panel: a stationary model's modes once, black; a rotating
/// model's lowest forward (solid blue) and backward (dashed red) modes.
fn mode_families(
    campbell: &Campbell,
    stationary: bool,
    per_direction: usize,
) -> Vec<Family<'static>> {
    // Lines to draw: (label, colour, dashed, rows[spin][k] of frequencies).
    let mut families: Vec<Family<'_>> = Vec::new();
    if stationary {
        let rows = campbell
            .modes
            .iter()
            .map(|modes| {
                let mut f: Vec<f64> = modes
                    .iter()
                    .filter(|m| {
                        !matches!(m.direction, WhirlDirection::NonOscillatory)
                            && m.damped_frequency() > 0.0
                    })
                    .map(|m| m.damped_frequency())
                    .collect();
                f.sort_by(f64::total_cmp);
                f.dedup_by(|a, b| (*a - *b).abs() <= DEGENERATE * a.abs().max(b.abs()));
                f.truncate(per_direction);
                f
            })
            .collect();
        families.push(("stationary (does not spin)", BLACK.to_rgba(), false, rows));
    } else {
        for (direction, colour, label, dashed) in [
            (
                WhirlDirection::Forward,
                RGBColor(31, 90, 180),
                "forward",
                false,
            ),
            (
                WhirlDirection::Backward,
                RGBColor(200, 40, 40),
                "backward",
                true,
            ),
        ] {
            let rows = campbell
                .lowest(direction, per_direction)
                .iter()
                .map(|row| row.iter().map(|m| m.damped_frequency()).collect())
                .collect();
            families.push((label, colour.to_rgba(), dashed, rows));
        }
    }
    families
}

/// Draws `families` mode by mode (a point per spin, neighbours joined where the mode
/// moved by little) with a legend entry each; `(per_direction, frequency_max)` are the
/// modes per family and the top of the frequency axis.
fn draw_families(
    chart: &mut Chart2d<'_, BitMapBackend<'_>>,
    campbell: &Campbell,
    families: &[Family<'_>],
    (per_direction, frequency_max): (usize, f64),
    (points, entries): Recorded<'_>,
) -> DrawResult {
    for (label, colour, dashed, rows) in families {
        let style = colour.stroke_width(2);
        for k in 0..per_direction {
            let line: Vec<(f64, f64)> = campbell
                .spins
                .iter()
                .zip(rows)
                .filter_map(|(spin, row)| row.get(k).map(|f| (*spin, *f)))
                .collect();
            if line.is_empty() {
                continue;
            }
            // Join the k-th mode of neighbouring spins only where it moved by less
            // than 15 %: a mode appearing (e.g. nutation leaving zero) renumbers the
            // list, and a line across the jump would mislead.
            for pair in line.windows(2) {
                let (a, b) = (pair[0].1, pair[1].1);
                if (a - b).abs() <= 0.15 * a.max(b) || (a - b).abs() <= 0.05 * frequency_max {
                    if *dashed {
                        chart.draw_series(DashedLineSeries::new(pair.to_vec(), 7, 5, style))?;
                    } else {
                        chart.draw_series(LineSeries::new(pair.to_vec(), style))?;
                    }
                }
            }
            chart.draw_series(line.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
            points.extend(line_pixels(chart, &line));
        }
        entries.push((
            label.to_string(),
            Sample::Line {
                colour: *colour,
                width: 2,
                dashed: *dashed,
                marker: Marker::Dot,
            },
        ));
    }
    Ok(())
}

/// Draws the tracked lines spin to spin, each piece in the style of its label, and a
/// legend entry per label drawn.
fn draw_tracked(
    chart: &mut Chart2d<'_, BitMapBackend<'_>>,
    tracked: &[Vec<TrackedPoint>],
    (points, entries): Recorded<'_>,
) -> DrawResult {
    let mut drawn_labels: Vec<TrackLabel> = Vec::new();
    for line in tracked {
        for pair in line.windows(2) {
            let (Some((label, a)), Some((_, b))) = (pair[0], pair[1]) else {
                continue;
            };
            let (colour, dashed) = track_style(label);
            let style = colour.stroke_width(2);
            if dashed {
                chart.draw_series(DashedLineSeries::new(vec![a, b], 7, 5, style))?;
            } else {
                chart.draw_series(LineSeries::new(vec![a, b], style))?;
            }
        }
        for (label, point) in line.iter().filter_map(|p| p.as_ref()) {
            let (colour, _) = track_style(*label);
            chart.draw_series(std::iter::once(Circle::new(*point, 3, colour.filled())))?;
            points.extend(line_pixels(chart, &[*point]));
            if !drawn_labels.contains(label) {
                drawn_labels.push(*label);
            }
        }
    }
    for label in [
        TrackLabel::Forward,
        TrackLabel::Backward,
        TrackLabel::Mixed,
        TrackLabel::Neutral,
    ] {
        if drawn_labels.contains(&label) {
            let (colour, dashed) = track_style(label);
            entries.push((
                track_text(label).to_string(),
                Sample::Line {
                    colour,
                    width: 2,
                    dashed,
                    marker: Marker::Dot,
                },
            ));
        }
    }
    Ok(())
}

/// One point of a tracked line: its label and `(spin, |Im λ|)`, `None` where the line
/// has no mode.
type TrackedPoint = Option<(TrackLabel, (f64, f64))>;

/// The `count` tracked lines of lowest frequency (their lowest `|Im λ|` over the spins),
/// each as `[spin] → Some((label, (spin, |Im λ|)))`, `None` where the line has no mode;
/// consecutive `Some` points are joined.
fn tracked_lines(campbell: &Campbell, count: usize) -> Vec<Vec<TrackedPoint>> {
    let mut lines: Vec<(f64, Vec<TrackedPoint>)> = (0..campbell.tracks.n_lines)
        .map(|line| {
            let points: Vec<TrackedPoint> = campbell
                .spins
                .iter()
                .enumerate()
                .map(|(spin_idx, spin)| {
                    let mode = campbell.line_mode(spin_idx, line)?;
                    let label = campbell.line_label(spin_idx, line)?;
                    Some((label, (*spin, mode.damped_frequency().abs())))
                })
                .collect();
            let lowest = points
                .iter()
                .flatten()
                .map(|(_, (_, f))| *f)
                .fold(f64::INFINITY, f64::min);
            (lowest, points)
        })
        .filter(|(lowest, _)| lowest.is_finite())
        .collect();
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    lines.truncate(count);
    lines.into_iter().map(|(_, points)| points).collect()
}

/// Colour and dash of a tracked label: forward blue solid, backward red dashed (so a
/// degenerate pair shows both), mixed (near-linear orbits) purple solid, neutral
/// (overdamped) grey dashed.
fn track_style(label: TrackLabel) -> (RGBAColor, bool) {
    match label {
        TrackLabel::Forward => (RGBColor(31, 90, 180).to_rgba(), false),
        TrackLabel::Backward => (RGBColor(200, 40, 40).to_rgba(), true),
        TrackLabel::Mixed => (RGBColor(130, 50, 160).to_rgba(), false),
        TrackLabel::Neutral => (RGBColor(150, 150, 150).to_rgba(), true),
        TrackLabel::Stationary => (BLACK.to_rgba(), false),
    }
}

/// Legend text of a tracked label.
fn track_text(label: TrackLabel) -> &'static str {
    match label {
        TrackLabel::Forward => "forward",
        TrackLabel::Backward => "backward",
        TrackLabel::Mixed => "mixed (near-linear orbit)",
        TrackLabel::Neutral => "neutral (overdamped)",
        TrackLabel::Stationary => "stationary (does not spin)",
    }
}

/// A value to four significant digits (legend text: a jump speed, a stiffness).
pub fn format_value(value: f64) -> String {
    let magnitude = value.abs();
    if !value.is_finite() || magnitude < 1e-300 {
        return format!("{value}");
    }
    if (1e-3..1e5).contains(&magnitude) {
        let decimals = (3 - magnitude.log10().floor() as i32).max(0) as usize;
        let text = format!("{value:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        format!("{value:.3e}")
    }
}

/// Compact tick labels: plain for moderate magnitudes, scientific otherwise.
pub fn format_tick(value: f64) -> String {
    let magnitude = value.abs();
    // Rounding leaves ticks like 1e-16 where 0 is meant.
    if magnitude < 1e-14 {
        "0".into()
    } else if (1e-2..1e5).contains(&magnitude) {
        let text = format!("{value:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{value:.1e}")
    }
}

/// Unit system of a case, for the axis labels of its figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// SI units (`rad/s`, `m`, `N`, …), the schema's.
    #[default]
    Si,
    /// The case's numbers are nondimensional (config `units = "nondimensional"`): the
    /// labels say so instead of quoting SI units.
    Nondimensional,
}

impl Units {
    /// `units = "nondimensional"` or not.
    pub fn from_nondimensional(nondimensional: bool) -> Self {
        if nondimensional {
            Units::Nondimensional
        } else {
            Units::Si
        }
    }

    /// Axis label of `quantity` in `si_unit`: `"spin Ω (rad/s)"`, or
    /// `"spin Ω (nondimensional)"`; a ratio (`si_unit` `"1"` or empty) has no unit.
    pub fn label(self, quantity: &str, si_unit: &str) -> String {
        match (self, si_unit) {
            (_, "" | "1") => quantity.to_string(),
            (Units::Si, unit) => format!("{quantity} ({unit})"),
            (Units::Nondimensional, _) => format!("{quantity} (nondimensional)"),
        }
    }
}

/// SI unit tokens an axis label of a nondimensional case must not carry.
const SI_TOKENS: [&str; 8] = [
    "(rad/s)", "(m)", "(N)", "(N m)", "(s)", "(1/s)", "(m/s)", "(N/m)",
];

/// A box in pixels of the canvas: `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelBox {
    /// Left edge.
    pub x0: i32,
    /// Top edge.
    pub y0: i32,
    /// Right edge (exclusive).
    pub x1: i32,
    /// Bottom edge (exclusive).
    pub y1: i32,
}

impl PixelBox {
    /// Whether `(x, y)` lies inside.
    pub fn contains(&self, (x, y): (i32, i32)) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }

    /// Whether the two boxes share a pixel.
    pub fn overlaps(&self, other: &PixelBox) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }
}

/// What a figure drew where, in canvas pixels: every text element's box (from the
/// font's measured extent at the position it was drawn), the tick labels of each axis,
/// the legend boxes, the plotted data points and the axis labels. [`Layout::problems`]
/// checks it; the image tests read it.
#[derive(Debug, Clone, Default)]
pub struct Layout {
    /// Canvas width in pixels.
    pub width: i32,
    /// Canvas height in pixels.
    pub height: i32,
    /// Every text element drawn, with its box.
    pub texts: Vec<(String, PixelBox)>,
    /// Tick labels, one row per axis (neighbours must not touch).
    pub tick_rows: Vec<Vec<PixelBox>>,
    /// Legend boxes drawn inside a plotting area.
    pub legends: Vec<PixelBox>,
    /// Plotted data points (markers and line vertices).
    pub points: Vec<(i32, i32)>,
    /// Axis descriptions.
    pub axis_labels: Vec<String>,
}

impl Layout {
    /// An empty layout of a `width × height` canvas.
    pub fn new(width: u32, height: u32) -> Self {
        Layout {
            width: width as i32,
            height: height as i32,
            ..Default::default()
        }
    }

    /// Every defect of the layout, as text (empty when none): text outside the canvas,
    /// touching tick labels, a legend box over a data point, axis units that do not
    /// match `units`.
    pub fn problems(&self, units: Units) -> Vec<String> {
        let mut problems = Vec::new();
        let canvas = PixelBox {
            x0: 0,
            y0: 0,
            x1: self.width,
            y1: self.height,
        };
        for (text, b) in &self.texts {
            if b.x0 < canvas.x0 || b.y0 < canvas.y0 || b.x1 > canvas.x1 || b.y1 > canvas.y1 {
                problems.push(format!(
                    "text {text:?} at {b:?} leaves the {}×{} canvas",
                    self.width, self.height
                ));
            }
        }
        for row in &self.tick_rows {
            for pair in row.windows(2) {
                if pair[0].overlaps(&pair[1]) {
                    problems.push(format!(
                        "tick labels at {:?} and {:?} run together",
                        pair[0], pair[1]
                    ));
                }
            }
        }
        for (text, b) in &self.texts {
            let covered = self.points.iter().filter(|p| b.contains(**p)).count();
            if covered > 0 {
                problems.push(format!(
                    "text {text:?} at {b:?} covers {covered} data points"
                ));
            }
        }
        for legend in &self.legends {
            let covered = self.points.iter().filter(|p| legend.contains(**p)).count();
            if covered > 0 {
                problems.push(format!("legend at {legend:?} covers {covered} data points"));
            }
        }
        for label in &self.axis_labels {
            let nondimensional = label.contains("nondimensional");
            match units {
                Units::Nondimensional => {
                    if let Some(token) = SI_TOKENS.iter().find(|t| label.contains(**t)) {
                        problems.push(format!(
                            "axis label {label:?} of a nondimensional case quotes {token}"
                        ));
                    }
                }
                Units::Si => {
                    if nondimensional {
                        problems.push(format!(
                            "axis label {label:?} of an SI case says nondimensional"
                        ));
                    }
                }
            }
        }
        if units == Units::Nondimensional
            && !self
                .axis_labels
                .iter()
                .any(|l| l.contains("nondimensional"))
        {
            problems.push("no axis label of a nondimensional case says so".into());
        }
        problems
    }
}

/// Box of `text` in `style` drawn with its anchor at `(x, y)` and alignment `pos`.
pub(crate) fn text_box<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    text: &str,
    style: &TextStyle<'_>,
    (x, y): (i32, i32),
    (h, v): (HPos, VPos),
) -> PixelBox {
    let (w, ht) = area.estimate_text_size(text, style).unwrap_or((0, 0));
    let (w, ht) = (w as i32, ht as i32);
    let x0 = match h {
        HPos::Left => x,
        HPos::Center => x - w / 2,
        HPos::Right => x - w,
    };
    let y0 = match v {
        VPos::Top => y,
        VPos::Center => y - ht / 2,
        VPos::Bottom => y - ht,
    };
    PixelBox {
        x0,
        y0,
        x1: x0 + w,
        y1: y0 + ht,
    }
}

/// Draws `text` centred at the top of `area` (shrinking the font until it fits the
/// width), records its box, and returns the area below it.
pub(crate) fn title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: &mut Layout,
    text: &str,
    size: u32,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (x_range, y_range) = area.get_pixel_range();
    let width = x_range.end - x_range.start;
    let mut size = size;
    let mut style = TextStyle::from(("sans-serif", size).into_font());
    while size > 9 {
        let (w, _) = area
            .estimate_text_size(text, &style)
            .map_err(|e| e.to_string())?;
        if (w as i32) <= width - 16 {
            break;
        }
        size -= 1;
        style = TextStyle::from(("sans-serif", size).into_font());
    }
    let (_, h) = area
        .estimate_text_size(text, &style)
        .map_err(|e| e.to_string())?;
    let pad = 6;
    let centre = (x_range.start + x_range.end) / 2;
    let top = y_range.start + pad;
    layout.texts.push((
        text.to_string(),
        text_box(area, text, &style, (centre, top), (HPos::Center, VPos::Top)),
    ));
    area.draw(&Text::new(
        text.to_string(),
        (width / 2, pad),
        style.pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .map_err(|e| e.to_string())?;
    let (_, below) = area.split_vertically(h as i32 + 2 * pad);
    Ok(below)
}

/// The 2-D f64 chart every figure draws on.
pub(crate) type Chart2d<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Axis settings of [`mesh`].
pub(crate) struct Axes<'s> {
    /// x axis description.
    pub x_desc: &'s str,
    /// y axis description.
    pub y_desc: &'s str,
    /// Tick label size (px).
    pub label_size: u32,
    /// Axis description size (px).
    pub desc_size: u32,
    /// Draw the grid lines.
    pub grid: bool,
    /// Height of the x label area and width of the y label area (px), as built.
    pub label_areas: (i32, i32),
}

impl<'s> Axes<'s> {
    /// Axes described `x_desc` and `y_desc`, tick labels and descriptions of `sizes`
    /// (px), label areas `label_areas` as built, with grid lines.
    pub(crate) fn new(
        x_desc: &'s str,
        y_desc: &'s str,
        (label_size, desc_size): (u32, u32),
        label_areas: (i32, i32),
    ) -> Self {
        Self {
            x_desc,
            y_desc,
            label_size,
            desc_size,
            grid: true,
            label_areas,
        }
    }
}

/// Gap kept between neighbouring tick labels (px).
const TICK_GAP: i32 = 10;

/// Draws the axes of `chart` with as many tick labels as fit without touching (at
/// most 10 per axis) and records every label's and description's box in `layout`.
pub(crate) fn mesh<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    layout: &mut Layout,
    axes: &Axes<'_>,
) -> Result<(), String> {
    use plotters::coord::ranged1d::Ranged;
    let label_style = TextStyle::from(("sans-serif", axes.label_size).into_font());
    let desc_style = TextStyle::from(("sans-serif", axes.desc_size).into_font());
    let (px, py) = chart.plotting_area().get_pixel_range();
    let x_range = chart.x_range();
    let y_range = chart.y_range();
    let area = chart.plotting_area().strip_coord_spec();
    // x labels: centred under their tick, top 10 px below the axis (plotters' layout).
    let mut x_boxes = Vec::new();
    let mut x_count = 10;
    while x_count >= 2 {
        let keys =
            plotters::coord::types::RangedCoordf64::from(x_range.clone()).key_points(x_count);
        let boxes: Vec<PixelBox> = keys
            .iter()
            .map(|v| {
                let (x, _) = chart.backend_coord(&(*v, y_range.start));
                text_box(
                    &area,
                    &format_tick(*v),
                    &label_style,
                    (x, py.end + 10),
                    (HPos::Center, VPos::Top),
                )
            })
            .collect();
        let spaced = boxes.windows(2).all(|p| p[0].x1 + TICK_GAP <= p[1].x0);
        x_boxes = boxes;
        if spaced {
            break;
        }
        x_count -= 1;
    }
    let mut y_boxes = Vec::new();
    let mut y_count = 10;
    while y_count >= 2 {
        let keys =
            plotters::coord::types::RangedCoordf64::from(y_range.clone()).key_points(y_count);
        let mut boxes: Vec<PixelBox> = keys
            .iter()
            .map(|v| {
                let (_, y) = chart.backend_coord(&(x_range.start, *v));
                text_box(
                    &area,
                    &format_tick(*v),
                    &label_style,
                    (px.start - 10, y),
                    (HPos::Right, VPos::Center),
                )
            })
            .collect();
        boxes.sort_by_key(|b| b.y0);
        let spaced = boxes.windows(2).all(|p| p[0].y1 + 4 <= p[1].y0);
        y_boxes = boxes;
        if spaced {
            break;
        }
        y_count -= 1;
    }
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .x_labels(x_count)
        .y_labels(y_count)
        .label_style(label_style.clone())
        .axis_desc_style(desc_style.clone())
        .x_label_formatter(&|v| format_tick(*v))
        .y_label_formatter(&|v| format_tick(*v));
    if !axes.grid {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(|e| e.to_string())?;
    for b in x_boxes.iter().chain(&y_boxes) {
        layout.texts.push(("tick label".into(), *b));
    }
    layout.tick_rows.push(x_boxes);
    layout.tick_rows.push(y_boxes);
    // x description: centred under the plot, at the bottom of the x label area.
    let (x_area, y_area) = axes.label_areas;
    layout.texts.push((
        axes.x_desc.to_string(),
        text_box(
            &area,
            axes.x_desc,
            &desc_style,
            ((px.start + px.end) / 2, py.end + x_area),
            (HPos::Center, VPos::Bottom),
        ),
    ));
    // y description: rotated, its top at the left edge of the y label area.
    let (w, h) = area
        .estimate_text_size(axes.y_desc, &desc_style)
        .map_err(|e| e.to_string())?;
    let centre = (py.start + py.end) / 2;
    let left = px.start - y_area;
    layout.texts.push((
        axes.y_desc.to_string(),
        PixelBox {
            x0: left,
            y0: centre - w as i32 / 2,
            x1: left + h as i32,
            y1: centre + w as i32 / 2,
        },
    ));
    layout.axis_labels.push(axes.x_desc.to_string());
    layout.axis_labels.push(axes.y_desc.to_string());
    Ok(())
}

/// How a legend entry shows its series: the same colour, width, dash and marker.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Sample {
    /// A line of this width, dashed or solid, optionally with a marker.
    Line {
        colour: RGBAColor,
        width: u32,
        dashed: bool,
        marker: Marker,
    },
    /// A filled patch (regime colours, cascade shading).
    Patch(RGBAColor),
}

impl Sample {
    /// A line of `colour` and `width`, dashed or solid, without a marker.
    pub(crate) fn line(colour: RGBAColor, width: u32, dashed: bool) -> Self {
        Self::Line {
            colour,
            width,
            dashed,
            marker: Marker::None,
        }
    }
}

/// Marker of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    /// No marker.
    None,
    /// Filled triangle.
    Triangle,
    /// Cross.
    Cross,
    /// Filled circle.
    Dot,
    /// Open circle.
    Ring,
}

/// Draws `marker` at `(x, y)` in `colour` on `area` (pixel coordinates).
pub(crate) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    marker: Marker,
    (x, y): (i32, i32),
    colour: RGBAColor,
) -> Result<(), String> {
    let result = match marker {
        Marker::None => Ok(()),
        Marker::Triangle => area.draw(&TriangleMarker::new((x, y), 5, colour.filled())),
        Marker::Cross => area.draw(&Cross::new((x, y), 4, colour.stroke_width(2))),
        Marker::Dot => area.draw(&Circle::new((x, y), 3, colour.filled())),
        Marker::Ring => area.draw(&Circle::new((x, y), 5, colour.stroke_width(2))),
    };
    result.map_err(|e| e.to_string())
}

/// Size of a legend of `entries` in `font_size` px: width, height, row height.
fn legend_size<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    entries: &[(String, Sample)],
    font_size: u32,
) -> (i32, i32, i32) {
    let style = TextStyle::from(("sans-serif", font_size).into_font());
    let widest = entries
        .iter()
        .map(|(label, _)| {
            area.estimate_text_size(label, &style)
                .map(|s| s.0)
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0) as i32;
    let row = font_size as i32 + 6;
    (widest + 30 + 3 * 8, row * entries.len() as i32 + 10, row)
}

/// Draws a legend box of `entries` with its top-left corner at `(x, y)` and records it.
fn draw_legend_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: &mut Layout,
    entries: &[(String, Sample)],
    font_size: u32,
    (x, y): (i32, i32),
    inside: bool,
) -> Result<(), String> {
    let (w, h, row) = legend_size(area, entries, font_size);
    let (ox, oy) = area.get_base_pixel();
    let rect = PixelBox {
        x0: x,
        y0: y,
        x1: x + w,
        y1: y + h,
    };
    let local = |(px, py): (i32, i32)| (px - ox, py - oy);
    area.draw(&Rectangle::new(
        [local((rect.x0, rect.y0)), local((rect.x1, rect.y1))],
        WHITE.mix(0.92).filled(),
    ))
    .map_err(|e| e.to_string())?;
    area.draw(&Rectangle::new(
        [local((rect.x0, rect.y0)), local((rect.x1, rect.y1))],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| e.to_string())?;
    let style = TextStyle::from(("sans-serif", font_size).into_font());
    for (idx, (label, sample)) in entries.iter().enumerate() {
        let cy = y + 5 + row * idx as i32 + row / 2;
        let (sx0, sx1) = (x + 8, x + 8 + 30);
        match *sample {
            Sample::Line {
                colour,
                width,
                dashed,
                marker,
            } => {
                let style = colour.stroke_width(width);
                // Width 0: a marker alone (points not joined by a line).
                let segments: Vec<(i32, i32)> = match (width, dashed) {
                    (0, _) => Vec::new(),
                    (_, true) => (0..3)
                        .map(|k| (sx0 + 11 * k, (sx0 + 11 * k + 7).min(sx1)))
                        .collect(),
                    (_, false) => vec![(sx0, sx1)],
                };
                for (a, b) in segments {
                    area.draw(&PathElement::new(
                        vec![local((a, cy)), local((b, cy))],
                        style,
                    ))
                    .map_err(|e| e.to_string())?;
                }
                draw_marker(area, marker, local(((sx0 + sx1) / 2, cy)), colour)?;
            }
            Sample::Patch(colour) => {
                area.draw(&Rectangle::new(
                    [local((sx0, cy - 6)), local((sx1, cy + 6))],
                    colour.filled(),
                ))
                .map_err(|e| e.to_string())?;
            }
        }
        let anchor = (sx1 + 8, cy);
        layout.texts.push((
            label.clone(),
            text_box(area, label, &style, anchor, (HPos::Left, VPos::Center)),
        ));
        area.draw(&Text::new(
            label.clone(),
            local(anchor),
            style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(|e| e.to_string())?;
    }
    if inside {
        layout.legends.push(rect);
    } else {
        layout.texts.push(("legend box".into(), rect));
    }
    Ok(())
}

/// Draws the legend inside the plotting area of `chart`, in the candidate position
/// (corners, then edge middles) that covers the fewest of `points` (pixels), and
/// records it. A legend too big for the plot goes in its emptiest corner anyway; the
/// layout check then reports the points it covers.
pub(crate) fn legend_inside<DB: DrawingBackend>(
    chart: &Chart2d<'_, DB>,
    layout: &mut Layout,
    entries: &[(String, Sample)],
    font_size: u32,
    points: &[(i32, i32)],
) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let area = chart.plotting_area().strip_coord_spec();
    let (px, py) = area.get_pixel_range();
    let (w, h, _) = legend_size(&area, entries, font_size);
    let pad = 8;
    let (left, right) = (px.start + pad, px.end - pad - w);
    let (top, bottom) = (py.start + pad, py.end - pad - h);
    let (mid_x, mid_y) = ((px.start + px.end - w) / 2, (py.start + py.end - h) / 2);
    let candidates = [
        (left, top),
        (right, top),
        (left, bottom),
        (right, bottom),
        (mid_x, top),
        (mid_x, bottom),
        (left, mid_y),
        (right, mid_y),
    ];
    let covered = |(x, y): (i32, i32)| {
        let b = PixelBox {
            x0: x - 4,
            y0: y - 4,
            x1: x + w + 4,
            y1: y + h + 4,
        };
        points.iter().filter(|p| b.contains(**p)).count()
    };
    let best = candidates
        .iter()
        .copied()
        .min_by_key(|c| covered(*c))
        .unwrap_or((left, top));
    let root = area;
    draw_legend_at(&root, layout, entries, font_size, best, true)
}

/// `area` split into the plot above and a strip below it that fits a legend of `entries`
/// in `columns` columns at `font_size` ([`legend_strip`]).
pub(crate) fn split_legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: usize,
    columns: usize,
    font_size: u32,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let height = area.dim_in_pixel().1 as i32;
    area.split_vertically(height - legend_strip_height(entries, columns, font_size))
}

/// Height a legend of `entries` needs in a strip of `columns` columns (px).
fn legend_strip_height(entries: usize, columns: usize, font_size: u32) -> i32 {
    let rows = entries.div_ceil(columns.max(1)) as i32;
    rows * (font_size as i32 + 6) + 22
}

/// Draws the legend in `strip` (an area outside every plot), entries in `columns`
/// columns, left to right.
pub(crate) fn legend_strip<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    layout: &mut Layout,
    entries: &[(String, Sample)],
    font_size: u32,
    columns: usize,
) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let (px, py) = strip.get_pixel_range();
    let columns = columns.max(1);
    let per_column = entries.len().div_ceil(columns);
    let column_width = (px.end - px.start - 20) / columns as i32;
    for (c, chunk) in entries.chunks(per_column).enumerate() {
        let x = px.start + 10 + c as i32 * column_width;
        draw_legend_at(strip, layout, chunk, font_size, (x, py.start + 6), false)?;
    }
    Ok(())
}

/// Pixel positions of `points` (data coordinates) on `chart`, those inside its plot.
pub(crate) fn pixels<DB: DrawingBackend>(
    chart: &Chart2d<'_, DB>,
    points: impl IntoIterator<Item = (f64, f64)>,
) -> Vec<(i32, i32)> {
    let (px, py) = chart.plotting_area().get_pixel_range();
    points
        .into_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|p| chart.backend_coord(&p))
        .filter(|(x, y)| px.contains(x) && py.contains(y))
        .collect()
}

/// Pixels along the polyline through `points` (data coordinates), every few pixels,
/// so a legend can avoid the lines and not only their vertices.
pub(crate) fn line_pixels<DB: DrawingBackend>(
    chart: &Chart2d<'_, DB>,
    points: &[(f64, f64)],
) -> Vec<(i32, i32)> {
    let vertices = pixels(chart, points.iter().copied());
    let mut out = Vec::new();
    for pair in vertices.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 4).max(1);
        for k in 0..=steps {
            out.push((a.0 + (b.0 - a.0) * k / steps, a.1 + (b.1 - a.1) * k / steps));
        }
    }
    out.extend(vertices);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(x0: i32, y0: i32, x1: i32, y1: i32) -> PixelBox {
        PixelBox { x0, y0, x1, y1 }
    }

    /// A clean layout: one text inside, spaced ticks, a legend away from the points,
    /// SI axis labels.
    fn clean() -> Layout {
        let mut layout = Layout::new(400, 300);
        layout.texts.push(("title".into(), boxed(100, 5, 300, 25)));
        layout
            .tick_rows
            .push(vec![boxed(50, 270, 70, 285), boxed(90, 270, 110, 285)]);
        layout.legends.push(boxed(300, 40, 390, 80));
        layout.points = vec![(100, 150), (200, 160)];
        layout.axis_labels = vec!["spin Ω (rad/s)".into(), "amplitude |d| / C".into()];
        layout
    }

    #[test]
    fn a_clean_layout_has_no_problem() {
        assert!(
            clean().problems(Units::Si).is_empty(),
            "{:?}",
            clean().problems(Units::Si)
        );
    }

    #[test]
    fn clipped_text_is_found() {
        let mut layout = clean();
        // The orbit title of a 560 px panel before the fix: wider than the canvas.
        layout
            .texts
            .push(("long title".into(), boxed(-20, 5, 420, 25)));
        let problems = layout.problems(Units::Si);
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains("leaves the 400×300 canvas"));
        // The rightmost tick label half outside.
        let mut layout = clean();
        layout
            .texts
            .push(("0.036".into(), boxed(385, 270, 410, 285)));
        assert_eq!(layout.problems(Units::Si).len(), 1);
    }

    #[test]
    fn tick_labels_running_together_are_found() {
        let mut layout = clean();
        layout
            .tick_rows
            .push(vec![boxed(50, 270, 95, 285), boxed(90, 270, 135, 285)]);
        let problems = layout.problems(Units::Si);
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains("run together"));
    }

    #[test]
    fn a_legend_over_data_is_found() {
        let mut layout = clean();
        layout.points.push((350, 60));
        let problems = layout.problems(Units::Si);
        // The legend box covers the point.
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains("covers 1 data points"));
        // A text element over a point is found as well.
        let mut layout = clean();
        layout.points.push((150, 15));
        assert_eq!(layout.problems(Units::Si).len(), 1);
    }

    #[test]
    fn units_not_matching_the_case_are_found() {
        // SI labels on a nondimensional case: the unit is quoted.
        let problems = clean().problems(Units::Nondimensional);
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].contains("quotes (rad/s)"));
        assert!(problems[1].contains("no axis label"));
        // Nondimensional labels on an SI case.
        let mut layout = clean();
        layout.axis_labels[0] = Units::Nondimensional.label("spin Ω", "rad/s");
        assert_eq!(layout.problems(Units::Si).len(), 1);
        assert!(layout.problems(Units::Nondimensional).is_empty());
    }

    #[test]
    fn labels_follow_the_unit_system() {
        assert_eq!(Units::Si.label("spin Ω", "rad/s"), "spin Ω (rad/s)");
        assert_eq!(
            Units::Nondimensional.label("spin Ω", "rad/s"),
            "spin Ω (nondimensional)"
        );
        assert_eq!(Units::Nondimensional.label("|d| / C", "1"), "|d| / C");
    }

    #[test]
    fn values_keep_four_significant_digits() {
        assert_eq!(format_value(0.030273), "0.03027");
        assert_eq!(format_value(400.0), "400");
        assert_eq!(format_value(1.5e-6), "1.500e-6");
    }
}
