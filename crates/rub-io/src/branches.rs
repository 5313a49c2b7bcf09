//! The `rubsim branches` file and figure: branches of steady whirl and whip of the
//! compliant model (rub-steady), their stability, folds, Hopf points and the predicted
//! jumps, as plain columns (layout in `docs/output.md`), and the bifurcation diagram.

use std::path::Path;

use plotters::prelude::*;

use crate::figures::{
    axes_chart, draw_png, legend_strip, line_pixels, pixels, split_legend_strip, Axes, Chart2d,
    Layout, Marker, Sample, Units,
};
use crate::h5::{
    write_columns, write_matrix, write_root, write_string_attr, write_strings, write_vector,
    AtomicFile,
};
use crate::IoError;

/// One branch as columns, one entry per point along the branch.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BranchColumns {
    /// How it was found (e.g. "whirl, phases 0°, 180°").
    pub seed: String,
    /// Why each end stopped, "start-end; finish-end".
    pub stops: String,
    /// Spin `Ω` (rad/s).
    pub spin: Vec<f64>,
    /// Precession `ω` (rad/s, signed).
    pub precession: Vec<f64>,
    /// `|d_j|/C_j`, `n_points × n_contacts` row-major.
    pub displacement_ratio: Vec<f64>,
    /// Phase of `d_j` (rad), `n_points × n_contacts`.
    pub contact_phase: Vec<f64>,
    /// `N_j` (N), `n_points × n_contacts`.
    pub normal_force: Vec<f64>,
    /// `F_t` (N), `n_points × n_contacts`.
    pub friction_force: Vec<f64>,
    /// Slip `v` (m/s), `n_points × n_contacts`.
    pub slip_velocity: Vec<f64>,
    /// `|F_t|/(μN)`, `n_points × n_contacts`.
    pub utilisation: Vec<f64>,
    /// "whirl", "whip" or "mixed" per point.
    pub regime: Vec<String>,
    /// 1 stable, 0 unstable.
    pub stable: Vec<f64>,
    /// Eigenvalues with a positive real part.
    pub unstable_count: Vec<f64>,
    /// Least-damped eigenvalue, real part (1/s).
    pub least_damped_real: Vec<f64>,
    /// Least-damped eigenvalue, imaginary part (rad/s).
    pub least_damped_imag: Vec<f64>,
    /// `|λ|` of the removed rotational-symmetry eigenvalue (1/s).
    pub symmetry_eigenvalue: Vec<f64>,
    /// All eigenvalues (symmetry zero removed), real parts, `n_points × n_eigenvalues`.
    pub eigenvalues_real: Vec<f64>,
    /// Imaginary parts, same shape.
    pub eigenvalues_imag: Vec<f64>,
    /// Eigenvalues per point.
    pub n_eigenvalues: usize,
    /// Least-damped mode at the contacts: radial amplitude magnitude, `n_points × n_contacts`.
    pub mode_radial_magnitude: Vec<f64>,
    /// Radial amplitude phase (rad).
    pub mode_radial_phase: Vec<f64>,
    /// Tangential amplitude magnitude.
    pub mode_tangential_magnitude: Vec<f64>,
    /// Tangential amplitude phase (rad).
    pub mode_tangential_phase: Vec<f64>,
    /// Folds: spin (rad/s).
    pub fold_spin: Vec<f64>,
    /// Folds: precession (rad/s).
    pub fold_precession: Vec<f64>,
    /// Folds: `|d_1|/C_1`.
    pub fold_displacement_ratio: Vec<f64>,
    /// Hopf points: spin (rad/s).
    pub hopf_spin: Vec<f64>,
    /// Hopf points: precession (rad/s).
    pub hopf_precession: Vec<f64>,
    /// Hopf points: modulation frequency in the rotating frame (rad/s).
    pub hopf_frequency: Vec<f64>,
    /// Hopf points: "supercritical", "subcritical", "undecided" or "nonsmooth".
    pub hopf_criticality: Vec<String>,
    /// Hopf points: how the criticality was decided, or why it is undecided.
    pub hopf_criticality_note: Vec<String>,
    /// Real eigenvalue crossings away from folds (branch points): spin (rad/s).
    pub real_crossing_spin: Vec<f64>,
    /// The branch this one was switched from at one of its branch points (`None`: seeded
    /// from the analytic solver). Stored as `parent`, −1 for `None`.
    pub parent: Option<usize>,
}

/// A predicted jump as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpColumns {
    /// Spin where the regime ends on the stable segment (rad/s).
    pub spin: Vec<f64>,
    /// Where the stable segment ends on that side (rad/s).
    pub stable_until: Vec<f64>,
    /// Branch index.
    pub branch: Vec<f64>,
    /// "fold", "hopf (supercritical, continuous)", "hopf (subcritical|undecided|nonsmooth)",
    /// "branch-point (subcritical|undecided)", "loss-of-contact" or "continuous"
    /// (docs/output.md).
    pub kind: Vec<String>,
}

/// The rigid-contact solutions of the analytic solver with their constrained stability
/// (`rub_steady::rigid_points`), one entry per solution.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RigidColumns {
    /// "rolling" (whirl band) or "sliding" (whip root).
    pub kinematics: Vec<String>,
    /// Spin (rad/s).
    pub spin: Vec<f64>,
    /// Precession `ω` (rad/s, signed).
    pub precession: Vec<f64>,
    /// Contact phases `φ_j` (rad), `n × n_contacts`.
    pub phases: Vec<f64>,
    /// `N_j` (N), `n × n_contacts`.
    pub normal_force: Vec<f64>,
    /// `F_j` (N), `n × n_contacts`.
    pub friction_force: Vec<f64>,
    /// 1 stable, 0 unstable.
    pub stable: Vec<f64>,
    /// Eigenvalues with a positive real part.
    pub unstable_count: Vec<f64>,
    /// Least-damped eigenvalue, real part (1/s).
    pub least_damped_real: Vec<f64>,
    /// Imaginary part (rad/s).
    pub least_damped_imag: Vec<f64>,
    /// Structural zeros removed (1; `n_c` for rolling: rotation and relative phases).
    pub neutral: Vec<f64>,
    /// Largest `|λ|` of the removed zeros (1/s).
    pub neutral_eigenvalue: Vec<f64>,
    /// Least-damped mode at the contacts, tangential magnitude, `n × n_contacts`
    /// (the radial part is zero by the constraint).
    pub mode_tangential_magnitude: Vec<f64>,
    /// Tangential phase (rad), `n × n_contacts`.
    pub mode_tangential_phase: Vec<f64>,
}

/// Everything `rubsim branches` stores.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchesContent {
    /// Contact names.
    pub contact_names: Vec<String>,
    /// Branches.
    pub branches: Vec<BranchColumns>,
    /// Stable segments: `[spin_min, spin_max]` (rad/s), row-major `n × 2`.
    pub stable_segments: Vec<f64>,
    /// Branch index of each stable segment.
    pub stable_segment_branch: Vec<f64>,
    /// Predicted jump-up (rising).
    pub jump_up: JumpColumns,
    /// Predicted jump-down (falling).
    pub jump_down: JumpColumns,
    /// Where the seed search stopped short of its range, with the reason (strings).
    pub search_ends: Vec<String>,
    /// Spin intervals with two or more stable branches, `n × 2` (rad/s).
    pub coexistence: Vec<f64>,
    /// Friction `v_ε` used (m/s) per contact, and how it was chosen.
    pub slip_scale: Vec<f64>,
    /// A sentence on the `v_ε` rule.
    pub slip_rule: String,
    /// Rigid-contact solutions and their constrained stability.
    pub rigid: RigidColumns,
    /// The verdicts at the configured `v_ε`, at `v_ε/10` and in the exact limit.
    pub convergence: ConvergenceColumns,
}

/// The verdicts of the branches at each friction level (`/convergence`): one row per
/// verdict of a level.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvergenceColumns {
    /// Level of the row ("configured", "v_eps/10", "exact").
    pub level: Vec<String>,
    /// The verdict, as the table prints it.
    pub verdict: Vec<String>,
    /// 1 if some other level has no matching verdict, else 0.
    pub changed: Vec<f64>,
    /// The levels without a match, comma-separated ("" when unchanged).
    pub missing_at: Vec<String>,
    /// Spin tolerance (rad/s) within which verdicts match.
    pub spin_tolerance: f64,
    /// "" for a regularised law (three levels); for set-valued Coulomb friction, why
    /// there is one level only (the exact limit).
    pub regularisation: String,
}

fn write_jumps(group: &hdf5::Group, jumps: &JumpColumns) -> hdf5::Result<()> {
    write_vector(group, "spin", &jumps.spin, "rad/s")?;
    write_vector(group, "stable_until", &jumps.stable_until, "rad/s")?;
    write_vector(group, "branch", &jumps.branch, "1")?;
    write_strings(group, "kind", &jumps.kind)
}

/// The `method` attribute of a file of circular branches.
pub const CIRCULAR_METHOD: &str = "circular branches";

/// Writes `content` into the open file (provenance already written).
pub fn write_branches(file: &AtomicFile, content: &BranchesContent) -> Result<(), IoError> {
    write_root(file, |root| {
        write_string_attr(root, "method", CIRCULAR_METHOD)?;
        let n_c = content.contact_names.len();
        write_strings(root, "contact_names", &content.contact_names)?;
        write_vector(root, "slip_scale", &content.slip_scale, "m/s")?;
        write_string_attr(root, "slip_rule", &content.slip_rule)?;
        let group = root.create_group("branches")?;
        for (idx, branch) in content.branches.iter().enumerate() {
            write_branch(&group.create_group(&format!("{idx}"))?, branch, n_c)?;
        }
        write_rigid(&root.create_group("rigid")?, &content.rigid, n_c)?;
        let predictions = root.create_group("predictions")?;
        let segments = &content.stable_segments;
        write_matrix(
            &predictions,
            "stable_segments",
            segments.len() / 2,
            2,
            segments,
            "rad/s",
        )?;
        let segment_branch = &content.stable_segment_branch;
        write_vector(&predictions, "stable_segment_branch", segment_branch, "1")?;
        let coexistence = &content.coexistence;
        let n_coexistence = coexistence.len() / 2;
        write_matrix(
            &predictions,
            "coexistence",
            n_coexistence,
            2,
            coexistence,
            "rad/s",
        )?;
        write_jumps(&predictions.create_group("jump_up")?, &content.jump_up)?;
        write_jumps(&predictions.create_group("jump_down")?, &content.jump_down)?;
        write_strings(&predictions, "search_ends", &content.search_ends)?;
        let c = &content.convergence;
        let convergence = root.create_group("convergence")?;
        write_strings(&convergence, "level", &c.level)?;
        write_strings(&convergence, "verdict", &c.verdict)?;
        write_vector(&convergence, "changed", &c.changed, "1")?;
        write_strings(&convergence, "missing_at", &c.missing_at)?;
        write_vector(&convergence, "spin_tolerance", &[c.spin_tolerance], "rad/s")?;
        write_string_attr(&convergence, "regularisation", &c.regularisation)
    })
}

/// One branch `/branches/<idx>`: its points, stability, folds and Hopf points.
fn write_branch(g: &hdf5::Group, branch: &BranchColumns, n_c: usize) -> hdf5::Result<()> {
    let n = branch.spin.len();
    write_string_attr(g, "seed", &branch.seed)?;
    write_string_attr(g, "stops", &branch.stops)?;
    write_vector(g, "spin", &branch.spin, "rad/s")?;
    write_vector(g, "precession", &branch.precession, "rad/s")?;
    for (name, values, units) in [
        ("displacement_ratio", &branch.displacement_ratio, "1"),
        ("contact_phase", &branch.contact_phase, "rad"),
        ("normal_force", &branch.normal_force, "N"),
        ("friction_force", &branch.friction_force, "N"),
        ("slip_velocity", &branch.slip_velocity, "m/s"),
        ("utilisation", &branch.utilisation, "1"),
        ("mode_radial_magnitude", &branch.mode_radial_magnitude, "1"),
        ("mode_radial_phase", &branch.mode_radial_phase, "rad"),
        (
            "mode_tangential_magnitude",
            &branch.mode_tangential_magnitude,
            "1",
        ),
        (
            "mode_tangential_phase",
            &branch.mode_tangential_phase,
            "rad",
        ),
    ] {
        write_matrix(g, name, n, n_c, values, units)?;
    }
    write_strings(g, "regime", &branch.regime)?;
    write_columns(
        g,
        &[
            ("stable", &branch.stable, "1"),
            ("unstable_count", &branch.unstable_count, "1"),
            ("least_damped_real", &branch.least_damped_real, "1/s"),
            ("least_damped_imag", &branch.least_damped_imag, "rad/s"),
            ("symmetry_eigenvalue", &branch.symmetry_eigenvalue, "1/s"),
        ],
    )?;
    let m = branch.n_eigenvalues;
    write_matrix(g, "eigenvalues_real", n, m, &branch.eigenvalues_real, "1/s")?;
    write_matrix(
        g,
        "eigenvalues_imag",
        n,
        m,
        &branch.eigenvalues_imag,
        "rad/s",
    )?;
    write_columns(
        &g.create_group("folds")?,
        &[
            ("spin", &branch.fold_spin, "rad/s"),
            ("precession", &branch.fold_precession, "rad/s"),
            ("displacement_ratio", &branch.fold_displacement_ratio, "1"),
        ],
    )?;
    let hopf = g.create_group("hopf")?;
    write_columns(
        &hopf,
        &[
            ("spin", &branch.hopf_spin, "rad/s"),
            ("precession", &branch.hopf_precession, "rad/s"),
            ("frequency", &branch.hopf_frequency, "rad/s"),
        ],
    )?;
    write_strings(&hopf, "criticality", &branch.hopf_criticality)?;
    write_strings(&hopf, "criticality_note", &branch.hopf_criticality_note)?;
    write_vector(g, "real_crossing_spin", &branch.real_crossing_spin, "rad/s")?;
    let parent = branch.parent.map_or(-1.0, |p| p as f64);
    write_vector(g, "parent", &[parent], "1")
}

/// `/rigid`: the rigid-contact solutions and their constrained stability.
fn write_rigid(rigid: &hdf5::Group, r: &RigidColumns, n_c: usize) -> hdf5::Result<()> {
    let n_r = r.spin.len();
    write_strings(rigid, "kinematics", &r.kinematics)?;
    write_columns(
        rigid,
        &[
            ("spin", &r.spin, "rad/s"),
            ("precession", &r.precession, "rad/s"),
            ("stable", &r.stable, "1"),
            ("unstable_count", &r.unstable_count, "1"),
            ("least_damped_real", &r.least_damped_real, "1/s"),
            ("least_damped_imag", &r.least_damped_imag, "rad/s"),
            ("neutral", &r.neutral, "1"),
            ("neutral_eigenvalue", &r.neutral_eigenvalue, "1/s"),
        ],
    )?;
    for (name, values, units) in [
        ("phases", &r.phases, "rad"),
        ("normal_force", &r.normal_force, "N"),
        ("friction_force", &r.friction_force, "N"),
        (
            "mode_tangential_magnitude",
            &r.mode_tangential_magnitude,
            "1",
        ),
        ("mode_tangential_phase", &r.mode_tangential_phase, "rad"),
    ] {
        write_matrix(rigid, name, n_r, n_c, values, units)?;
    }
    Ok(())
}

/// Simulated sweep points to overlay: `(spin, precession, |d|/C)` at contact 1, per direction.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOverlay {
    /// Label, e.g. "sweep up".
    pub label: String,
    /// `(Ω (rad/s), ω (rad/s), |d_1|/C_1)`.
    pub points: Vec<(f64, f64, f64)>,
}

const BRANCH_COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A value of a branch point: `(branch, point index, number of contacts) → value`.
type Accessor = fn(&BranchColumns, usize, usize) -> f64;
/// A value of an overlay point `(Ω, ω, |d₁|/C₁)`.
type OverlayAccessor = fn(&(f64, f64, f64)) -> f64;

/// Colour of the `idx`-th sweep overlay.
fn overlay_colour(idx: usize) -> RGBColor {
    if idx % 2 == 0 {
        BLACK
    } else {
        RGBColor(120, 120, 120)
    }
}

/// Overlay points drawn: those with an orbit (`|d₁|/C₁ > 0`; a point at rest has no
/// precession) and finite values.
fn overlay_points(overlay: &SweepOverlay) -> impl Iterator<Item = &(f64, f64, f64)> {
    overlay
        .points
        .iter()
        .filter(|p| p.2 > 0.0 && p.0.is_finite() && p.1.is_finite() && p.2.is_finite())
}

/// Legend of the bifurcation diagram: each branch in its colour, the line styles of
/// stable and unstable, the fold and Hopf markers (where drawn), each overlay.
fn bifurcation_entries(
    content: &BranchesContent,
    overlays: &[SweepOverlay],
) -> Vec<(String, Sample)> {
    let line = |colour: RGBColor, width: u32, dashed: bool, marker: Marker| Sample::Line {
        colour: colour.to_rgba(),
        width,
        dashed,
        marker,
    };
    let mut entries: Vec<(String, Sample)> = content
        .branches
        .iter()
        .enumerate()
        .map(|(idx, branch)| {
            let colour = BRANCH_COLOURS[idx % BRANCH_COLOURS.len()];
            (
                format!("branch {idx}: {}", branch.seed),
                line(colour, 3, false, Marker::None),
            )
        })
        .collect();
    entries.push(("stable".into(), line(BLACK, 3, false, Marker::None)));
    entries.push(("unstable".into(), line(BLACK, 2, true, Marker::None)));
    if content.branches.iter().any(|b| !b.fold_spin.is_empty()) {
        entries.push(("fold".into(), line(BLACK, 0, false, Marker::Triangle)));
    }
    if content.branches.iter().any(|b| !b.hopf_spin.is_empty()) {
        entries.push(("Hopf point".into(), line(BLACK, 0, false, Marker::Ring)));
    }
    for (idx, overlay) in overlays.iter().enumerate() {
        entries.push((
            overlay.label.clone(),
            line(overlay_colour(idx), 0, false, Marker::Cross),
        ));
    }
    entries
}

/// The bifurcation diagram: precession (top) and `|d_1|/C_1` (bottom) against spin, every
/// branch in its colour, stable solid, unstable dashed, folds as black triangles, Hopf
/// points as open circles; simulated sweep points (if given) as crosses. The legend in
/// a strip below the panels. Returns what it drew where.
pub fn bifurcation_png(
    path: &Path,
    title_text: &str,
    content: &BranchesContent,
    overlays: &[SweepOverlay],
    units: Units,
) -> Result<Layout, IoError> {
    let size = (1150, 1000);
    draw_png(path, size, (title_text, 22), |root, layout| {
        let entries = bifurcation_entries(content, overlays);
        let (root, strip) = split_legend_strip(root, entries.len(), 2, 14);
        let panels = root.split_evenly((2, 1));
        let all_spins = content
            .branches
            .iter()
            .flat_map(|b| b.spin.iter().copied())
            .chain(overlays.iter().flat_map(|o| overlay_points(o).map(|p| p.0)));
        let (x_low, x_high) = all_spins.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s), b.max(s))
        });
        let x_range = if x_low < x_high {
            (x_low, x_high)
        } else {
            (0.0, 1.0)
        };
        let precession = units.label("precession ω", "rad/s");
        let quantities: [(&str, Accessor, OverlayAccessor); 2] = [
            (&precession, |b, i, _| b.precession[i], |p| p.1),
            (
                "|d₁|/C₁",
                |b, i, n_c| b.displacement_ratio[i * n_c],
                |p| p.2,
            ),
        ];
        for (top, (panel, quantity)) in [true, false].into_iter().zip(panels.iter().zip(quantities))
        {
            bifurcation_panel(
                panel,
                layout,
                content,
                overlays,
                (x_range, top, quantity, units),
            )?;
        }
        legend_strip(&strip, layout, &entries, 14, 2)?;
        Ok(())
    })
}

/// What one panel of the bifurcation diagram shows: the spin range, whether it is the
/// precession panel (with the Hopf points), its y label and values, the case's units.
type PanelSpec<'q> = (
    (f64, f64),
    bool,
    (&'q str, Accessor, OverlayAccessor),
    Units,
);

/// One panel of [`bifurcation_png`].
fn bifurcation_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, plotters::coord::Shift>,
    layout: &mut Layout,
    content: &BranchesContent,
    overlays: &[SweepOverlay],
    ((x_low, x_high), top, (label, value, overlay_value), units): PanelSpec<'_>,
) -> Result<(), String> {
    let n_c = content.contact_names.len().max(1);
    let values = content
        .branches
        .iter()
        .flat_map(|b| (0..b.spin.len()).map(move |i| value(b, i, n_c)))
        .chain(
            overlays
                .iter()
                .flat_map(|o| overlay_points(o).map(overlay_value)),
        )
        .filter(|v| v.is_finite());
    let (y_low, y_high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (y_low, y_high) = if y_low < y_high {
        let pad = 0.05 * (y_high - y_low);
        (y_low - pad, y_high + pad)
    } else if y_low.is_finite() {
        (y_low - 1.0, y_low + 1.0)
    } else {
        (0.0, 1.0)
    };
    let x_desc = units.label("spin Ω", "rad/s");
    let mut chart = axes_chart(
        panel,
        layout,
        (14, 36),
        (x_low..x_high, y_low..y_high),
        &Axes::new(&x_desc, label, (15, 16), (45, 90)),
    )?;
    let mut points = Vec::new();
    for (idx, branch) in content.branches.iter().enumerate() {
        let colour = BRANCH_COLOURS[idx % BRANCH_COLOURS.len()];
        draw_branch(
            &mut chart,
            branch,
            colour,
            |i| value(branch, i, n_c),
            &mut points,
        )?;
        let folds: Vec<(f64, f64)> = (0..branch.fold_spin.len())
            .map(|i| {
                let y = if top {
                    branch.fold_precession[i]
                } else {
                    branch.fold_displacement_ratio[i]
                };
                (branch.fold_spin[i], y)
            })
            .collect();
        chart
            .draw_series(
                folds
                    .iter()
                    .map(|&p| TriangleMarker::new(p, 9, BLACK.filled())),
            )
            .map_err(|e| e.to_string())?;
        points.extend(pixels(&chart, folds.iter().copied()));
        if top {
            let hopf: Vec<(f64, f64)> = branch
                .hopf_spin
                .iter()
                .copied()
                .zip(branch.hopf_precession.iter().copied())
                .collect();
            chart
                .draw_series(
                    hopf.iter()
                        .map(|&p| Circle::new(p, 6, BLACK.stroke_width(2))),
                )
                .map_err(|e| e.to_string())?;
            points.extend(pixels(&chart, hopf.iter().copied()));
        }
    }
    for (idx, overlay) in overlays.iter().enumerate() {
        let crosses: Vec<(f64, f64)> = overlay_points(overlay)
            .map(|p| (p.0, overlay_value(p)))
            .collect();
        let colour = overlay_colour(idx);
        chart
            .draw_series(
                crosses
                    .iter()
                    .map(|&p| Cross::new(p, 5, colour.stroke_width(2))),
            )
            .map_err(|e| e.to_string())?;
        points.extend(pixels(&chart, crosses.iter().copied()));
    }
    layout.points.extend(points);
    Ok(())
}

/// Draws `branch` in `colour`: runs of equal stability, each solid (stable) or dashed
/// (unstable); consecutive runs share their boundary point so the line is unbroken.
fn draw_branch<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    branch: &BranchColumns,
    colour: RGBColor,
    value: impl Fn(usize) -> f64,
    points: &mut Vec<(i32, i32)>,
) -> Result<(), String> {
    let n = branch.spin.len();
    let mut start = 0;
    while start + 1 < n {
        let stable = branch.stable[start + 1] > 0.5;
        let mut end = start + 1;
        while end + 1 < n && (branch.stable[end + 1] > 0.5) == stable {
            end += 1;
        }
        let run: Vec<(f64, f64)> = (start..=end).map(|i| (branch.spin[i], value(i))).collect();
        points.extend(line_pixels(chart, &run));
        if stable {
            chart
                .draw_series(LineSeries::new(run, colour.stroke_width(3)))
                .map_err(|e| e.to_string())?;
        } else {
            chart
                .draw_series(DashedLineSeries::new(run, 8, 5, colour.stroke_width(2)))
                .map_err(|e| e.to_string())?;
        }
        start = end;
    }
    Ok(())
}
