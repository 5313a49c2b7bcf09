//! PNG figures drawn with plotters. Text uses the DejaVu Sans font embedded in
//! this crate (`assets/`, Bitstream Vera licence), registered once per process.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;
use rub_model::{Campbell, WhirlDirection};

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

/// Campbell diagram: one panel per model, damped natural frequency `|Im λ|`
/// against spin, forward modes blue, backward red, the synchronous line `ω = Ω`
/// dashed grey. Axes in rad/s.
pub fn campbell_png(
    path: &Path,
    title: &str,
    models: &[(String, Campbell)],
    per_direction: usize,
) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let panels = models.len().max(1) as u32;
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (620 * panels, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((1, models.len().max(1)));
    for ((name, campbell), area) in models.iter().zip(areas.iter()) {
        let spin_max = campbell
            .spins
            .iter()
            .cloned()
            .fold(0.0_f64, f64::max)
            .max(1e-12);
        let spin_min = campbell.spins.iter().cloned().fold(f64::INFINITY, f64::min);
        let mut frequency_max = 0.0_f64;
        for direction in [WhirlDirection::Forward, WhirlDirection::Backward] {
            for row in campbell.lowest(direction, per_direction) {
                for mode in row {
                    frequency_max = frequency_max.max(mode.damped_frequency());
                }
            }
        }
        let frequency_max = if frequency_max > 0.0 {
            frequency_max * 1.1
        } else {
            1.0
        };
        let mut chart = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(spin_min..spin_max, 0.0..frequency_max)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("spin Ω (rad/s)")
            .y_desc("natural frequency |Im λ| (rad/s)")
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(*v))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let synchronous_top = spin_max.min(frequency_max);
        chart
            .draw_series(DashedLineSeries::new(
                vec![
                    (0.0_f64.max(spin_min), 0.0_f64.max(spin_min)),
                    (synchronous_top, synchronous_top),
                ],
                6,
                4,
                ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?
            .label("ω = Ω")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120)));
        for (direction, color, label) in [
            (WhirlDirection::Forward, RGBColor(31, 90, 180), "forward"),
            (WhirlDirection::Backward, RGBColor(200, 40, 40), "backward"),
        ] {
            let rows = campbell.lowest(direction, per_direction);
            for k in 0..per_direction {
                let points: Vec<(f64, f64)> = campbell
                    .spins
                    .iter()
                    .zip(&rows)
                    .filter_map(|(spin, row)| row.get(k).map(|m| (*spin, m.damped_frequency())))
                    .collect();
                if points.is_empty() {
                    continue;
                }
                // Join the k-th mode of neighbouring spins only where it moved by less
                // than 15 %: a mode appearing (e.g. nutation leaving zero) renumbers the
                // list, and a line across the jump would mislead.
                for pair in points.windows(2) {
                    let (a, b) = (pair[0].1, pair[1].1);
                    if (a - b).abs() <= 0.15 * a.max(b) || (a - b).abs() <= 0.05 * frequency_max {
                        chart
                            .draw_series(LineSeries::new(pair.to_vec(), color.stroke_width(2)))
                            .map_err(|e| err(e.to_string()))?;
                    }
                }
                if k == 0 {
                    chart
                        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                        .map_err(|e| err(e.to_string()))?
                        .label(label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                }
                chart
                    .draw_series(points.iter().map(|p| Circle::new(*p, 3, color.filled())))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        crate::figures::legend(&mut chart, SeriesLabelPosition::UpperLeft, 15).map_err(&err)?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}

/// Draws the legend of `chart` in the house style (translucent white box, black border,
/// DejaVu Sans at `font_size` px) at `position`.
pub(crate) fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_size: u32,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", font_size))
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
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
