//! The `/regions` group of `rubsim regions` (layout in `docs/output.md`) and its
//! two figures: the μ × W map and the spin map.

use std::path::Path;

use plotters::prelude::*;
use rub_analytic::{FrictionPrecessionMap, RegionReport, SpinMap, WhipSolution, WhirlOutcome};

use crate::figures::{
    axes_chart, draw_png, legend_strip, line_pixels, pixels, split_legend_strip, Axes, Chart2d,
    Layout, Marker, Sample, Units,
};
use crate::h5::{
    bools, write_columns, write_dataset_attr, write_matrix, write_root_group, write_string_attr,
    write_strings, write_vector, AtomicFile,
};
use crate::IoError;

/// Everything `rubsim regions` writes.
#[derive(Debug, Clone)]
pub struct RegionsOutput {
    /// `rigid` or `linear k = … N/m`.
    pub contact_law: String,
    /// Contact names.
    pub contact_names: Vec<String>,
    /// The region summary.
    pub report: RegionReport,
    /// The μ × W map.
    pub friction_map: FrictionPrecessionMap,
    /// The spin map.
    pub spin_map: SpinMap,
}

fn flatten(rows: &[Vec<f64>]) -> (usize, usize, Vec<f64>) {
    let cols = rows.first().map(Vec::len).unwrap_or(0);
    (rows.len(), cols, rows.iter().flatten().copied().collect())
}

/// Writes `/regions` into an open output file.
pub fn write_regions(output: &AtomicFile, regions: &RegionsOutput) -> Result<(), IoError> {
    write_root_group(output, "regions", |root| {
        write_string_attr(root, "contact_law", &regions.contact_law)?;
        write_strings(root, "contact_names", &regions.contact_names)?;
        let report = &regions.report;
        let pinned = &report.pinned_precessions_at_rest;
        write_vector(root, "pinned_precession_at_rest", pinned, "rad/s")?;
        let whirl = root.create_group("whirl")?;
        for case in &report.whirl {
            write_whirl_case(&whirl.create_group(&case.label.replace(' ', "_"))?, case)?;
        }
        write_whip(&root.create_group("whip")?, regions)?;
        let mixed = root.create_group("mixed")?;
        for report in &report.mixed {
            let group = mixed.create_group(&format!("rolling_{}", report.rolling_contact))?;
            let bands: Vec<f64> = (report.bands.iter())
                .flat_map(|b| {
                    let (w, spin) = (b.min_backward_precession, b.min_spin);
                    [w, b.max_backward_precession, spin, b.max_spin]
                })
                .collect();
            write_matrix(&group, "bands", report.bands.len(), 4, &bands, "rad/s")?;
            let solutions = &report.solutions;
            let w: Vec<f64> = solutions
                .iter()
                .map(|s| s.forces.backward_precession)
                .collect();
            let admissible: Vec<bool> = solutions.iter().map(|s| s.admissible).collect();
            write_columns(
                &group,
                &[
                    ("backward_precession", &w, "rad/s"),
                    ("admissible", &bools(&admissible), "1"),
                ],
            )?;
        }
        write_friction_map(&root.create_group("friction_map")?, &regions.friction_map)?;
        write_spin_map(&root.create_group("spin_map")?, &regions.spin_map)
    })
}

/// One whirl case of `/regions/whirl`: its scan, or why it has none.
fn write_whirl_case(group: &hdf5::Group, case: &rub_analytic::WhirlCase) -> hdf5::Result<()> {
    write_vector(group, "phases", &case.phases, "rad")?;
    let scan = match &case.outcome {
        WhirlOutcome::Solved(scan) => scan,
        WhirlOutcome::UnequalRadiusToClearance { ratios } => {
            let reason = "rolling at every contact needs equal R/C";
            write_string_attr(group, "not_solved", reason)?;
            return write_vector(group, "radius_to_clearance", ratios, "1");
        }
    };
    write_columns(
        group,
        &[
            ("backward_precession", &scan.backward_precession, "rad/s"),
            ("spin", &scan.spin, "rad/s"),
        ],
    )?;
    for (name, rows, units) in [
        ("normal_force", &scan.normal_force, "N"),
        ("friction_force", &scan.friction_force, "N"),
        ("cone_margin", &scan.cone_margin, "N"),
    ] {
        let (r, c, flat) = flatten(rows);
        write_matrix(group, name, r, c, &flat, units)?;
    }
    write_columns(
        group,
        &[
            ("required_friction", &scan.required_friction, "1"),
            ("admissible", &bools(&scan.admissible), "1"),
        ],
    )?;
    let bands: Vec<f64> = (scan.bands.iter())
        .flat_map(|b| {
            let (lower, upper) = (&b.lower, &b.upper);
            [
                lower.backward_precession,
                upper.backward_precession,
                lower.spin,
                upper.spin,
            ]
        })
        .collect();
    write_matrix(group, "bands", scan.bands.len(), 4, &bands, "rad/s")?;
    let columns = "W_lower, W_upper, spin_lower, spin_upper";
    write_dataset_attr(group, "bands", "columns", columns)
}

/// `/regions/whip`: the whip solutions, one row each.
fn write_whip(whip: &hdf5::Group, regions: &RegionsOutput) -> hdf5::Result<()> {
    let solutions = &regions.report.whip.solutions;
    let n_c = regions.contact_names.len();
    type Scalar = fn(&WhipSolution) -> f64;
    let scalars: [(&str, Scalar, &str); 3] = [
        (
            "backward_precession",
            |s| s.forces.backward_precession,
            "rad/s",
        ),
        ("minimum_spin", |s| s.minimum_spin, "rad/s"),
        ("residual", |s| s.residual, "1"),
    ];
    for (name, value, units) in scalars {
        let values: Vec<f64> = solutions.iter().map(value).collect();
        write_vector(whip, name, &values, units)?;
    }
    type PerContact = fn(&WhipSolution) -> &Vec<f64>;
    let per_contact: [(&str, PerContact, &str); 4] = [
        ("phases", |s| &s.forces.phases, "rad"),
        ("normal_force", |s| &s.forces.normal_force, "N"),
        ("friction_force", |s| &s.forces.friction_force, "N"),
        ("slip_ratio", |s| &s.slip_ratio, "1"),
    ];
    for (name, values, units) in per_contact {
        let flat: Vec<f64> = solutions
            .iter()
            .flat_map(|s| values(s).iter().copied())
            .collect();
        write_matrix(whip, name, solutions.len(), n_c, &flat, units)?;
    }
    Ok(())
}

/// `/regions/friction_map`: the μ × W grids, one per whirl case, and the whip curve.
fn write_friction_map(group: &hdf5::Group, fmap: &FrictionPrecessionMap) -> hdf5::Result<()> {
    write_columns(
        group,
        &[
            ("friction_coefficient", &fmap.friction_coefficients, "1"),
            ("backward_precession", &fmap.backward_precession, "rad/s"),
            ("spin", &fmap.spin, "rad/s"),
        ],
    )?;
    let (rows, cols) = (
        fmap.friction_coefficients.len(),
        fmap.backward_precession.len(),
    );
    for (idx, case) in fmap.cases.iter().enumerate() {
        let admissible: Vec<f64> = fmap
            .admissible_grid(idx)
            .iter()
            .map(|v| *v as f64)
            .collect();
        let name = format!("admissible_case_{idx}");
        write_matrix(group, &name, rows, cols, &admissible, "1")?;
        let required = format!("required_friction_case_{idx}");
        write_vector(group, &required, &case.required_friction, "1")?;
        write_vector(group, &format!("phases_case_{idx}"), &case.phases, "rad")?;
    }
    write_columns(
        group,
        &[
            (
                "whip_friction_coefficient",
                &fmap.whip_friction_coefficient,
                "1",
            ),
            (
                "whip_backward_precession",
                &fmap.whip_backward_precession,
                "rad/s",
            ),
            ("whip_minimum_spin", &fmap.whip_minimum_spin, "rad/s"),
        ],
    )
}

/// `/regions/spin_map`: the whirl scan and windows and the whip curve in spin.
fn write_spin_map(group: &hdf5::Group, smap: &SpinMap) -> hdf5::Result<()> {
    write_columns(
        group,
        &[
            ("whirl_spin", &smap.whirl_spin, "rad/s"),
            (
                "whirl_backward_precession",
                &smap.whirl_backward_precession,
                "rad/s",
            ),
            ("whirl_admissible", &bools(&smap.whirl_admissible), "1"),
        ],
    )?;
    let windows: Vec<f64> = (smap.whirl_windows.iter())
        .flat_map(|w| {
            let (w_min, w_max) = (w.min_backward_precession, w.max_backward_precession);
            [w.min_spin, w.max_spin, w_min, w_max]
        })
        .collect();
    let n_windows = smap.whirl_windows.len();
    write_matrix(group, "whirl_windows", n_windows, 4, &windows, "rad/s")?;
    write_columns(
        group,
        &[
            ("whip_spin", &smap.whip_spin, "rad/s"),
            (
                "whip_backward_precession",
                &smap.whip_backward_precession,
                "rad/s",
            ),
        ],
    )
}

/// Draws `series` (a polyline in data coordinates) on `chart`, dashed `(dash, gap)` or
/// solid, and records its pixels in `points`.
fn polyline<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    series: Vec<(f64, f64)>,
    style: ShapeStyle,
    dashed: Option<(u32, u32)>,
    points: &mut Vec<(i32, i32)>,
) -> Result<(), String> {
    points.extend(line_pixels(chart, &series));
    match dashed {
        Some((dash, gap)) => chart
            .draw_series(DashedLineSeries::new(series, dash, gap, style))
            .map(|_| ()),
        None => chart
            .draw_series(LineSeries::new(series, style))
            .map(|_| ()),
    }
    .map_err(|e| e.to_string())
}

/// Colours of the μ × W map's two phase cases.
const CASE_COLOURS: [RGBColor; 2] = [RGBColor(120, 170, 230), RGBColor(240, 170, 90)];

/// Legend text of a phase case of the μ × W map.
fn case_label(case: &rub_analytic::PhaseCaseMap) -> &'static str {
    match case.phases.len() {
        1 => "whirl admissible",
        _ if case.phases[1] == 0.0 => "whirl admissible, in phase",
        _ => "whirl admissible, out of phase",
    }
}

/// Pinned frequencies of `regions` within `[low, high]`.
fn pinned_within(regions: &RegionsOutput, low: f64, high: f64) -> Vec<f64> {
    regions
        .report
        .pinned_precessions_at_rest
        .iter()
        .copied()
        .filter(|p| *p > 0.0 && *p >= low && *p <= high)
        .collect()
}

/// μ × W map: whirl-admissible cells of the first two phase cases shaded, whip roots as
/// dots, pinned frequencies dashed; the legend in a strip below the plot. Returns what
/// it drew where.
pub fn friction_map_png(
    path: &Path,
    title_text: &str,
    regions: &RegionsOutput,
    units: Units,
) -> Result<Layout, IoError> {
    let fmap = &regions.friction_map;
    let size = (1100, 760);
    draw_png(path, size, (title_text, 24), |root, layout| {
        let w_min = fmap.backward_precession.first().copied().unwrap_or(0.0);
        let w_max = fmap.backward_precession.last().copied().unwrap_or(1.0);
        let w_max = if w_max > w_min { w_max } else { w_min + 1.0 };
        let mu_max = (fmap
            .friction_coefficients
            .iter()
            .cloned()
            .fold(0.0_f64, f64::max)
            * 1.05)
            .max(1e-3);
        let pinned = pinned_within(regions, w_min, w_max);
        let mut entries: Vec<(String, Sample)> = fmap
            .cases
            .iter()
            .take(2)
            .enumerate()
            .map(|(k, case)| {
                let alpha = if k == 0 { 0.6 } else { 0.8 };
                (
                    case_label(case).to_string(),
                    Sample::Patch(CASE_COLOURS[k].mix(alpha)),
                )
            })
            .collect();
        if !fmap.whip_backward_precession.is_empty() {
            entries.push(("whip root".into(), dot(BLACK)));
        }
        if !pinned.is_empty() {
            entries.push(("pinned frequency".into(), dashed_line(RED, 2)));
        }
        if fmap.cases.is_empty() {
            entries.push((
                "no whirl map: rolling at every contact needs equal R/C".into(),
                Sample::Patch(WHITE.to_rgba()),
            ));
        }
        let (root, strip) = split_legend_strip(root, entries.len(), 2, 15);
        let x_desc = units.label("backward precession W = −ω", "rad/s");
        let mut chart = axes_chart(
            &root,
            layout,
            (16, 36),
            (w_min..w_max, 0.0..mu_max),
            &Axes::new(&x_desc, "friction coefficient μ", (16, 18), (55, 80)),
        )?;
        let cells = admissible_cells(fmap);
        for (case_idx, x0, x1, mu, half) in &cells {
            let offset = if *case_idx == 0 { 0.0 } else { half * 0.5 };
            let alpha = if *case_idx == 0 { 0.6 } else { 0.8 };
            chart.draw_series(std::iter::once(Rectangle::new(
                [(*x0, mu - half + offset), (*x1, mu + half - offset)],
                CASE_COLOURS[*case_idx].mix(alpha).filled(),
            )))?;
            layout.points.extend(pixels(
                &chart,
                [(*x0, *mu), (0.5 * (x0 + x1), *mu), (*x1, *mu)],
            ));
        }
        let roots: Vec<(f64, f64)> = fmap
            .whip_backward_precession
            .iter()
            .copied()
            .zip(fmap.whip_friction_coefficient.iter().copied())
            .collect();
        chart.draw_series(roots.iter().map(|p| Circle::new(*p, 4, BLACK.filled())))?;
        layout.points.extend(pixels(&chart, roots.iter().copied()));
        for p in &pinned {
            polyline(
                &mut chart,
                vec![(*p, 0.0), (*p, mu_max)],
                RED.stroke_width(2),
                Some((8, 5)),
                &mut layout.points,
            )?;
        }
        legend_strip(&strip, layout, &entries, 15, 2)?;
        Ok(())
    })
}

/// The shaded runs of the μ × W map: `(case, W from, W to, μ, half row height)` for
/// each run of admissible cells of the first two phase cases.
fn admissible_cells(fmap: &FrictionPrecessionMap) -> Vec<(usize, f64, f64, f64, f64)> {
    let n_mu = fmap.friction_coefficients.len();
    let n_w = fmap.backward_precession.len();
    let half = if n_mu > 1 {
        0.5 * (fmap.friction_coefficients[1] - fmap.friction_coefficients[0]).abs()
    } else {
        0.02
    };
    let mut cells = Vec::new();
    for case_idx in 0..fmap.cases.len().min(2) {
        let grid = fmap.admissible_grid(case_idx);
        for mu_idx in 0..n_mu {
            let mu = fmap.friction_coefficients[mu_idx];
            let mut start: Option<usize> = None;
            for w_idx in 0..=n_w {
                let on = w_idx < n_w && grid.get(mu_idx * n_w + w_idx) == Some(&1);
                match (on, start) {
                    (true, None) => start = Some(w_idx),
                    (false, Some(s)) => {
                        let x0 = fmap.backward_precession[s];
                        let x1 = fmap.backward_precession[w_idx - 1];
                        cells.push((case_idx, x0, x1, mu, half));
                        start = None;
                    }
                    _ => {}
                }
            }
        }
    }
    cells
}

/// A legend sample: a filled dot.
fn dot(colour: RGBColor) -> Sample {
    Sample::Line {
        colour: colour.to_rgba(),
        width: 0,
        dashed: false,
        marker: Marker::Dot,
    }
}

/// A legend sample: a dashed line of `width`.
fn dashed_line(colour: RGBColor, width: u32) -> Sample {
    Sample::line(colour.to_rgba(), width, true)
}

/// Spin map: precession against spin, the rolling line `ω = −Ω R/C` (bold where
/// whirl is admissible), whip frequencies beyond their onset, pinned frequencies; the
/// legend in a strip below the plot. Returns what it drew where.
pub fn spin_map_png(
    path: &Path,
    title_text: &str,
    regions: &RegionsOutput,
    radius_to_clearance: f64,
    units: Units,
) -> Result<Layout, IoError> {
    let smap = &regions.spin_map;
    let size = (1100, 760);
    draw_png(path, size, (title_text, 24), |root, layout| {
        let spins: Vec<f64> = smap
            .whirl_spin
            .iter()
            .chain(&smap.whip_spin)
            .copied()
            .collect();
        let spin_max = spins.iter().cloned().fold(0.0_f64, f64::max).max(1e-12);
        let spin_min = spins
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
            .min(spin_max * 0.999);
        let w_max = smap
            .whirl_backward_precession
            .iter()
            .chain(&smap.whip_backward_precession)
            .cloned()
            .fold(0.0_f64, f64::max)
            .max(1e-12)
            * 1.05;
        let blue = RGBColor(31, 90, 180);
        let red = RGBColor(200, 40, 40);
        let grey = RGBColor(110, 110, 110);
        let pinned = pinned_within(regions, 0.0, w_max);
        let mut entries = vec![("rolling line ω = −Ω R/C".to_string(), dashed_line(grey, 1))];
        if !smap.whirl_windows.is_empty() {
            entries.push((
                "whirl (rolling) admissible".into(),
                Sample::line(blue.to_rgba(), 5, false),
            ));
        }
        if !smap.whip_spin.is_empty() {
            entries.push(("whip (slipping) solution".into(), dot(red)));
        }
        if !pinned.is_empty() {
            entries.push(("−pinned frequency".into(), dashed_line(BLACK, 1)));
        }
        let (root, strip) = split_legend_strip(root, entries.len(), 2, 15);
        let x_desc = units.label("spin Ω", "rad/s");
        let y_desc = format!(
            "{}, negative = backward",
            units.label("precession ω", "rad/s")
        );
        let mut chart = axes_chart(
            &root,
            layout,
            (16, 36),
            (spin_min..spin_max, -w_max..0.0),
            &Axes::new(&x_desc, &y_desc, (16, 18), (55, 80)),
        )?;
        let mut points = Vec::new();
        polyline(
            &mut chart,
            vec![
                (spin_min, -spin_min * radius_to_clearance),
                (spin_max, -spin_max * radius_to_clearance),
            ],
            grey.stroke_width(1),
            Some((6, 4)),
            &mut points,
        )?;
        for window in &smap.whirl_windows {
            polyline(
                &mut chart,
                vec![
                    (window.min_spin, -window.min_backward_precession),
                    (window.max_spin, -window.max_backward_precession),
                ],
                blue.stroke_width(5),
                None,
                &mut points,
            )?;
        }
        let whip: Vec<(f64, f64)> = smap
            .whip_spin
            .iter()
            .zip(&smap.whip_backward_precession)
            .map(|(s, w)| (*s, -*w))
            .collect();
        chart.draw_series(whip.iter().map(|p| Circle::new(*p, 3, red.filled())))?;
        points.extend(pixels(&chart, whip.iter().copied()));
        for p in &pinned {
            polyline(
                &mut chart,
                vec![(spin_min, -p), (spin_max, -p)],
                BLACK.stroke_width(1),
                Some((8, 5)),
                &mut points,
            )?;
        }
        layout.points.extend(points);
        legend_strip(&strip, layout, &entries, 15, 2)?;
        Ok(())
    })
}
