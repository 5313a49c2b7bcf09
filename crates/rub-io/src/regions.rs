//! The `/regions` group of `rubsim regions` (layout in `docs/output.md`) and its
//! two figures: the μ × W map and the spin map.

use std::path::Path;

use plotters::prelude::*;
use rub_analytic::{FrictionPrecessionMap, RegionReport, SpinMap, WhipSolution, WhirlOutcome};

use crate::figures::{figure_error, format_tick, register_font};
use crate::h5::{write_matrix, write_string_attr, write_vector, AtomicFile};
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

fn bools(values: &[bool]) -> Vec<f64> {
    values.iter().map(|v| if *v { 1.0 } else { 0.0 }).collect()
}

/// Writes `/regions` into an open output file.
pub fn write_regions(output: &AtomicFile, regions: &RegionsOutput) -> Result<(), IoError> {
    let map = crate::h5::map_error(output.temporary_path());
    let root = output.file().create_group("regions").map_err(&map)?;
    write_string_attr(&root, "contact_law", &regions.contact_law).map_err(&map)?;
    crate::h5::write_strings(&root, "contact_names", &regions.contact_names).map_err(&map)?;
    write_vector(
        &root,
        "pinned_precession_at_rest",
        &regions.report.pinned_precessions_at_rest,
        "rad/s",
    )
    .map_err(&map)?;
    let whirl_root = root.create_group("whirl").map_err(&map)?;
    for case in &regions.report.whirl {
        let group = whirl_root
            .create_group(&case.label.replace(' ', "_"))
            .map_err(&map)?;
        write_vector(&group, "phases", &case.phases, "rad").map_err(&map)?;
        match &case.outcome {
            WhirlOutcome::Solved(scan) => {
                write_vector(
                    &group,
                    "backward_precession",
                    &scan.backward_precession,
                    "rad/s",
                )
                .map_err(&map)?;
                write_vector(&group, "spin", &scan.spin, "rad/s").map_err(&map)?;
                for (name, rows, units) in [
                    ("normal_force", &scan.normal_force, "N"),
                    ("friction_force", &scan.friction_force, "N"),
                    ("cone_margin", &scan.cone_margin, "N"),
                ] {
                    let (r, c, flat) = flatten(rows);
                    write_matrix(&group, name, r, c, &flat, units).map_err(&map)?;
                }
                write_vector(&group, "required_friction", &scan.required_friction, "1")
                    .map_err(&map)?;
                write_vector(&group, "admissible", &bools(&scan.admissible), "1").map_err(&map)?;
                let bands: Vec<f64> = scan
                    .bands
                    .iter()
                    .flat_map(|b| {
                        [
                            b.lower.backward_precession,
                            b.upper.backward_precession,
                            b.lower.spin,
                            b.upper.spin,
                        ]
                    })
                    .collect();
                write_matrix(&group, "bands", scan.bands.len(), 4, &bands, "rad/s")
                    .map_err(&map)?;
                let bands_ds = group.dataset("bands").map_err(&map)?;
                write_string_attr(
                    &bands_ds,
                    "columns",
                    "W_lower, W_upper, spin_lower, spin_upper",
                )
                .map_err(&map)?;
            }
            WhirlOutcome::UnequalRadiusToClearance { ratios } => {
                write_string_attr(
                    &group,
                    "not_solved",
                    "rolling at every contact needs equal R/C",
                )
                .map_err(&map)?;
                write_vector(&group, "radius_to_clearance", ratios, "1").map_err(&map)?;
            }
        }
    }
    let whip = root.create_group("whip").map_err(&map)?;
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
        write_vector(&whip, name, &values, units).map_err(&map)?;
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
        write_matrix(&whip, name, solutions.len(), n_c, &flat, units).map_err(&map)?;
    }
    let mixed = root.create_group("mixed").map_err(&map)?;
    for report in &regions.report.mixed {
        let group = mixed
            .create_group(&format!("rolling_{}", report.rolling_contact))
            .map_err(&map)?;
        let bands: Vec<f64> = report
            .bands
            .iter()
            .flat_map(|b| {
                [
                    b.min_backward_precession,
                    b.max_backward_precession,
                    b.min_spin,
                    b.max_spin,
                ]
            })
            .collect();
        write_matrix(&group, "bands", report.bands.len(), 4, &bands, "rad/s").map_err(&map)?;
        write_vector(
            &group,
            "backward_precession",
            &report
                .solutions
                .iter()
                .map(|s| s.forces.backward_precession)
                .collect::<Vec<_>>(),
            "rad/s",
        )
        .map_err(&map)?;
        write_vector(
            &group,
            "admissible",
            &bools(
                &report
                    .solutions
                    .iter()
                    .map(|s| s.admissible)
                    .collect::<Vec<_>>(),
            ),
            "1",
        )
        .map_err(&map)?;
    }
    let fmap = &regions.friction_map;
    let group = root.create_group("friction_map").map_err(&map)?;
    write_vector(
        &group,
        "friction_coefficient",
        &fmap.friction_coefficients,
        "1",
    )
    .map_err(&map)?;
    write_vector(
        &group,
        "backward_precession",
        &fmap.backward_precession,
        "rad/s",
    )
    .map_err(&map)?;
    write_vector(&group, "spin", &fmap.spin, "rad/s").map_err(&map)?;
    for (idx, case) in fmap.cases.iter().enumerate() {
        let admissible: Vec<f64> = fmap
            .admissible_grid(idx)
            .iter()
            .map(|v| *v as f64)
            .collect();
        write_matrix(
            &group,
            &format!("admissible_case_{idx}"),
            fmap.friction_coefficients.len(),
            fmap.backward_precession.len(),
            &admissible,
            "1",
        )
        .map_err(&map)?;
        write_vector(
            &group,
            &format!("required_friction_case_{idx}"),
            &case.required_friction,
            "1",
        )
        .map_err(&map)?;
        write_vector(&group, &format!("phases_case_{idx}"), &case.phases, "rad").map_err(&map)?;
    }
    write_vector(
        &group,
        "whip_friction_coefficient",
        &fmap.whip_friction_coefficient,
        "1",
    )
    .map_err(&map)?;
    write_vector(
        &group,
        "whip_backward_precession",
        &fmap.whip_backward_precession,
        "rad/s",
    )
    .map_err(&map)?;
    write_vector(
        &group,
        "whip_minimum_spin",
        &fmap.whip_minimum_spin,
        "rad/s",
    )
    .map_err(&map)?;
    let smap = &regions.spin_map;
    let group = root.create_group("spin_map").map_err(&map)?;
    write_vector(&group, "whirl_spin", &smap.whirl_spin, "rad/s").map_err(&map)?;
    write_vector(
        &group,
        "whirl_backward_precession",
        &smap.whirl_backward_precession,
        "rad/s",
    )
    .map_err(&map)?;
    write_vector(
        &group,
        "whirl_admissible",
        &bools(&smap.whirl_admissible),
        "1",
    )
    .map_err(&map)?;
    let windows: Vec<f64> = smap
        .whirl_windows
        .iter()
        .flat_map(|w| {
            [
                w.min_spin,
                w.max_spin,
                w.min_backward_precession,
                w.max_backward_precession,
            ]
        })
        .collect();
    write_matrix(
        &group,
        "whirl_windows",
        smap.whirl_windows.len(),
        4,
        &windows,
        "rad/s",
    )
    .map_err(&map)?;
    write_vector(&group, "whip_spin", &smap.whip_spin, "rad/s").map_err(&map)?;
    write_vector(
        &group,
        "whip_backward_precession",
        &smap.whip_backward_precession,
        "rad/s",
    )
    .map_err(&map)?;
    Ok(())
}

/// μ × W map: whirl-admissible cells of the first phase case shaded, whip roots as
/// dots, pinned frequencies dashed.
pub fn friction_map_png(path: &Path, title: &str, regions: &RegionsOutput) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let fmap = &regions.friction_map;
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (1100, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let w_min = fmap.backward_precession.first().copied().unwrap_or(0.0);
    let w_max = fmap.backward_precession.last().copied().unwrap_or(1.0);
    let mu_max = fmap
        .friction_coefficients
        .iter()
        .cloned()
        .fold(0.0_f64, f64::max)
        * 1.05;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(75)
        .build_cartesian_2d(w_min..w_max, 0.0..mu_max.max(1e-3))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("backward precession W = −ω (rad/s)")
        .y_desc("friction coefficient μ")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|v| format_tick(*v))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let colours = [RGBColor(120, 170, 230), RGBColor(240, 170, 90)];
    let n_mu = fmap.friction_coefficients.len();
    let n_w = fmap.backward_precession.len();
    for (case_idx, case) in fmap.cases.iter().enumerate().take(2) {
        let grid = fmap.admissible_grid(case_idx);
        let colour = colours[case_idx];
        for mu_idx in 0..n_mu {
            let mu = fmap.friction_coefficients[mu_idx];
            let half = if n_mu > 1 {
                0.5 * (fmap.friction_coefficients[1] - fmap.friction_coefficients[0]).abs()
            } else {
                0.02
            };
            let mut start: Option<usize> = None;
            for w_idx in 0..=n_w {
                let on = w_idx < n_w && grid[mu_idx * n_w + w_idx] == 1;
                match (on, start) {
                    (true, None) => start = Some(w_idx),
                    (false, Some(s)) => {
                        let x0 = fmap.backward_precession[s];
                        let x1 = fmap.backward_precession[w_idx - 1];
                        let offset = if case_idx == 0 { 0.0 } else { half * 0.5 };
                        chart
                            .draw_series(std::iter::once(Rectangle::new(
                                [(x0, mu - half + offset), (x1, mu + half - offset)],
                                colour.mix(if case_idx == 0 { 0.6 } else { 0.8 }).filled(),
                            )))
                            .map_err(|e| err(e.to_string()))?;
                        start = None;
                    }
                    _ => {}
                }
            }
        }
        let label = match case.phases.len() {
            1 => "whirl admissible".to_string(),
            _ if case.phases[1] == 0.0 => "whirl admissible, in phase".to_string(),
            _ => "whirl admissible, out of phase".to_string(),
        };
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|e| err(e.to_string()))?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], colour.filled()));
    }
    chart
        .draw_series(
            fmap.whip_backward_precession
                .iter()
                .zip(&fmap.whip_friction_coefficient)
                .map(|(w, mu)| Circle::new((*w, *mu), 4, BLACK.filled())),
        )
        .map_err(|e| err(e.to_string()))?
        .label("whip root")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
    for (idx, pinned) in regions
        .report
        .pinned_precessions_at_rest
        .iter()
        .filter(|p| **p > 0.0)
        .enumerate()
    {
        if *pinned < w_min || *pinned > w_max {
            continue;
        }
        let series = chart
            .draw_series(DashedLineSeries::new(
                vec![(*pinned, 0.0), (*pinned, mu_max)],
                8,
                5,
                RED.stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?;
        if idx == 0 {
            series
                .label("pinned frequency")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        }
    }
    if fmap.cases.is_empty() {
        root.draw(&Text::new(
            "rolling at every contact needs equal R/C: no whirl map",
            (200, 60),
            ("sans-serif", 18),
        ))
        .map_err(|e| err(e.to_string()))?;
    }
    crate::figures::legend(&mut chart, SeriesLabelPosition::UpperRight, 16).map_err(&err)?;
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}

/// Spin map: precession against spin, the rolling line `ω = −Ω R/C` (bold where
/// whirl is admissible), whip frequencies beyond their onset, pinned frequencies.
pub fn spin_map_png(
    path: &Path,
    title: &str,
    regions: &RegionsOutput,
    radius_to_clearance: f64,
) -> Result<(), IoError> {
    register_font();
    let err = figure_error(path);
    let smap = &regions.spin_map;
    let staged = crate::h5::StagedFile::new(path)?;
    let staged_path = staged.path().to_path_buf();
    let root = BitMapBackend::new(&staged_path, (1100, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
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
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(75)
        .build_cartesian_2d(spin_min..spin_max, -w_max..0.0)
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("spin Ω (rad/s)")
        .y_desc("precession ω (rad/s), negative = backward")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|v| format_tick(*v))
        .y_label_formatter(&|v| format_tick(*v))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(DashedLineSeries::new(
            vec![
                (spin_min, -spin_min * radius_to_clearance),
                (spin_max, -spin_max * radius_to_clearance),
            ],
            6,
            4,
            RGBColor(110, 110, 110).stroke_width(1),
        ))
        .map_err(|e| err(e.to_string()))?
        .label("rolling line ω = −Ω R/C")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(110, 110, 110)));
    for (idx, window) in smap.whirl_windows.iter().enumerate() {
        let series = chart
            .draw_series(LineSeries::new(
                vec![
                    (window.min_spin, -window.min_backward_precession),
                    (window.max_spin, -window.max_backward_precession),
                ],
                RGBColor(31, 90, 180).stroke_width(5),
            ))
            .map_err(|e| err(e.to_string()))?;
        if idx == 0 {
            series.label("whirl (rolling) admissible").legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 20, y)],
                    RGBColor(31, 90, 180).stroke_width(5),
                )
            });
        }
    }
    chart
        .draw_series(
            smap.whip_spin
                .iter()
                .zip(&smap.whip_backward_precession)
                .map(|(s, w)| Circle::new((*s, -*w), 3, RGBColor(200, 40, 40).filled())),
        )
        .map_err(|e| err(e.to_string()))?
        .label("whip (slipping) solution")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, RGBColor(200, 40, 40).filled()));
    for (idx, pinned) in regions
        .report
        .pinned_precessions_at_rest
        .iter()
        .filter(|p| **p > 0.0 && **p < w_max)
        .enumerate()
    {
        let series = chart
            .draw_series(DashedLineSeries::new(
                vec![(spin_min, -pinned), (spin_max, -pinned)],
                8,
                5,
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?;
        if idx == 0 {
            series
                .label("−pinned frequency")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
    }
    crate::figures::legend(&mut chart, SeriesLabelPosition::LowerLeft, 16).map_err(&err)?;
    root.present().map_err(|e| err(e.to_string()))?;
    staged.commit()
}
