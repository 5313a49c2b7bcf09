//! Image tests of the figures of `regions` (μ × W map, spin map), `simulate` (orbit,
//! spectrum, forces) and `branches` (bifurcation diagram), drawn by the commands'
//! pipelines from a real case: the default case black-case-a (nondimensional, shortened
//! as below) and the same numbers declared SI. Each figure renders a PNG, and the layout
//! it reports (every text box, the tick labels, the legend boxes and the plotted points,
//! in canvas pixels) has no text outside the canvas, no tick labels running together, no
//! legend or text over a data point, and axis units that match the case (a
//! nondimensional case says so, an SI case quotes SI units). The checks themselves are
//! shown to fail on bad layouts in the unit tests of `rub_io::figures`.

use std::path::Path;

use rub_io::figures::{Layout, Units};
use rubsim::RunOptions;

use crate::common;

/// The default case with its simulation cut to 60 time units (30 analysed), under
/// `units`; the branches span its sweep's speed range.
fn case(units: Units) -> rub_config::Case {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let declared = match units {
        Units::Si => "units = \"si\"",
        Units::Nondimensional => "units = \"nondimensional\"",
    };
    let shortened = text
        .replace("units = \"nondimensional\"", declared)
        .replace("duration_s = 600.0", "duration_s = 60.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 30.0");
    assert_ne!(shortened, text, "the shipped case changed: update the test");
    let case = rub_config::parse_case(&shortened).unwrap();
    assert_eq!(case.nondimensional, units == Units::Nondimensional);
    case
}

fn options() -> RunOptions {
    RunOptions {
        force: true,
        figures: true,
        command_line: "figure layout test".into(),
    }
}

/// Every figure `layouts` names is a PNG and its layout has no problem under `units`;
/// `expected` figure names (file-name endings) are all there.
fn check(layouts: &[(String, Layout)], units: Units, expected: &[&str]) {
    let names: Vec<&str> = layouts.iter().map(|(p, _)| p.as_str()).collect();
    for ending in expected {
        assert!(
            names.iter().any(|n| n.ends_with(ending)),
            "no figure {ending} among {names:?}"
        );
    }
    assert_eq!(layouts.len(), expected.len(), "{names:?}");
    for (path, layout) in layouts {
        let bytes = std::fs::read(path).expect("figure written");
        assert!(
            bytes.starts_with(&[0x89, b'P', b'N', b'G']),
            "{path} is not a PNG"
        );
        let problems = layout.problems(units);
        assert!(problems.is_empty(), "{path}: {}", problems.join("; "));
        assert!(!layout.points.is_empty(), "{path}: no data points recorded");
        assert!(
            layout.axis_labels.len() >= 2,
            "{path}: axis labels not recorded"
        );
        // Every figure here has a legend: inside a plot (the orbit) or in a strip below.
        assert!(
            !layout.legends.is_empty() || layout.texts.iter().any(|(t, _)| t == "legend box"),
            "{path}: no legend recorded"
        );
    }
}

#[test]
fn regions_figures_are_laid_out_cleanly_in_both_unit_systems() {
    for units in [Units::Nondimensional, Units::Si] {
        let dir = common::scratch("figure-layouts", &format!("regions-{units:?}"));
        let summary =
            rubsim::regions::execute(&case(units), &dir.join("regions.h5"), &options()).unwrap();
        check(
            &summary.written.figure_layouts,
            units,
            &["regions-mu-map.png", "regions-spin-map.png"],
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn simulate_figures_are_laid_out_cleanly_in_both_unit_systems() {
    for units in [Units::Nondimensional, Units::Si] {
        let dir = common::scratch("figure-layouts", &format!("simulate-{units:?}"));
        let case = case(units);
        let settings = case.simulate.clone().unwrap();
        let (summary, _) =
            rubsim::simulate::execute(&case, &settings, &dir.join("run.h5"), &options()).unwrap();
        check(
            &summary.written.figure_layouts,
            units,
            &["run-orbit.png", "run-spectrum.png", "run-forces.png"],
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn the_bifurcation_diagram_is_laid_out_cleanly_in_both_unit_systems() {
    for units in [Units::Nondimensional, Units::Si] {
        let dir = common::scratch("figure-layouts", &format!("branches-{units:?}"));
        let options = rubsim::branches::BranchesOptions {
            run: options(),
            spin_min: None,
            spin_max: None,
            sweep: None,
            allow_foreign_map: false,
        };
        let (summary, _) =
            rubsim::branches::execute(&case(units), &dir.join("branches.h5"), &options).unwrap();
        check(&summary.written.figure_layouts, units, &["branches.png"]);
        let layout = &summary.written.figure_layouts[0].1;
        // The line styles and markers are explained in the legend, not the title.
        for entry in ["stable", "unstable"] {
            assert!(
                layout.texts.iter().any(|(t, _)| t == entry),
                "no legend entry {entry:?}"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
