//! Image tests of every figure type: each renders a PNG, and the layout it reports
//! (every text box, the tick labels, the legend boxes and the plotted points, in
//! canvas pixels) has no text outside the canvas, no tick labels running together, no
//! legend or text over a data point, and axis units that match the case (a
//! nondimensional case says so). The checks themselves are shown to fail on bad
//! layouts in the unit tests of `rub_io::figures`.

use crate::common;

use num_complex::Complex64;
use rub_io::figures::{Layout, Units};
use rub_io::sweep::{JumpRow, MapHeader, SweepRecord};

/// Speeds of the synthetic sweeps (the range of black-case-a's sweep).
fn spins() -> Vec<f64> {
    (0..12).map(|k| 0.018 + 0.018 * k as f64 / 11.0).collect()
}

/// A sweep shaped like black-case-a's: at rest below Ω = 0.022 (zero amplitude, the
/// precession of a vanishing orbit −1), whirl ω = −50 Ω up to 0.030, whip −1.48 above;
/// a spectrum line at the precession.
fn shaped(job_id: usize, grid_idx: usize, direction: &str, bins: usize) -> SweepRecord {
    let mut record = common::record(job_id);
    let spins = spins();
    let n = spins.len();
    record.grid_idx = grid_idx;
    record.direction = direction.into();
    record.axis_values = vec![0.2 + 0.1 * grid_idx as f64];
    record.spin = spins.clone();
    let regime: Vec<f64> = spins
        .iter()
        .map(|s| {
            if *s < 0.022 {
                0.0
            } else if *s < 0.030 {
                2.0
            } else {
                3.0
            }
        })
        .collect();
    let precession: Vec<f64> = spins
        .iter()
        .map(|s| {
            if *s < 0.022 {
                -1.0
            } else if *s < 0.030 {
                -50.0 * s
            } else {
                -1.48
            }
        })
        .collect();
    let amplitude: Vec<f64> = spins
        .iter()
        .map(|s| if *s < 0.022 { 0.0 } else { 1.0 })
        .collect();
    let fill = |v: &[f64]| v.to_vec();
    for contact in &mut record.contacts {
        contact.precession = fill(&precession);
        contact.amplitude = fill(&amplitude);
        contact.drag_torque = amplitude
            .iter()
            .zip(&spins)
            .map(|(a, s)| a * 1000.0 * s)
            .collect();
        contact.regime = fill(&regime);
    }
    record.regime = regime;
    for column in [
        &mut record.mean_spin,
        &mut record.settle_time,
        &mut record.stationary,
        &mut record.phase,
        &mut record.spin_torque,
        &mut record.precession_locked,
        &mut record.steps,
        &mut record.rhs_calls,
    ] {
        *column = vec![1.0; n];
    }
    record.solver = vec!["bdf".into(); n];
    record.method_reason = vec![String::new(); n];
    record.analytic_windows = vec![[0.0211, 0.0297]];
    record.analytic_radius_to_clearance = 50.0;
    record.analytic_case_whip = vec![1.482];
    record.analytic_compliant_windows = vec![[0.0211, 0.0299, 1.05, 1.49]];
    record.analytic_contact_stiffness = 400.0;
    record.spectrum_bins = bins;
    let frequencies = frequencies(bins);
    record.spectrum = precession
        .iter()
        .zip(&amplitude)
        .flat_map(|(w, a)| {
            let frequencies = frequencies.clone();
            frequencies
                .into_iter()
                .map(move |f| a * (-((f - w) / 0.1).powi(2)).exp() + 1e-6)
        })
        .collect();
    record.failure = None;
    record
}

fn frequencies(bins: usize) -> Vec<f64> {
    (0..bins)
        .map(|k| -3.0 + 6.0 * k as f64 / (bins - 1) as f64)
        .collect()
}

fn jumps() -> JumpRow {
    JumpRow {
        grid_idx: 0,
        jump_up: 0.0303,
        jump_down: 0.0301,
        hysteresis: 0.0002,
        lower_exit: f64::NAN,
        up_entry: 0.0221,
        whip_precession: 1.48,
    }
}

/// The PNG exists and starts with the PNG signature; the layout has no problem.
fn check(path: &std::path::Path, layout: &Layout, units: Units) {
    let bytes = std::fs::read(path).expect("figure written");
    assert!(
        bytes.starts_with(&[0x89, b'P', b'N', b'G']),
        "{} is not a PNG",
        path.display()
    );
    let problems = layout.problems(units);
    assert!(
        problems.is_empty(),
        "{}: {}",
        path.display(),
        problems.join("; ")
    );
    assert!(
        !layout.points.is_empty(),
        "{}: no data points recorded",
        path.display()
    );
    assert!(
        !layout.texts.is_empty(),
        "{}: no text recorded",
        path.display()
    );
}

#[test]
fn sweep_figures_are_laid_out_cleanly_in_both_unit_systems() {
    let dir = common::scratch("figures-sweep");
    let bins = 128;
    let records = vec![
        shaped(0, 0, "up", bins),
        shaped(1, 0, "down", bins),
        shaped(2, 1, "up", bins),
        shaped(3, 1, "down", bins),
    ];
    let refs: Vec<&SweepRecord> = records.iter().take(2).collect();
    let header = MapHeader {
        axis_names: vec!["contacts[*].friction_coefficient".into()],
        axis_values: vec![vec![0.2, 0.3]],
        contact_names: vec!["contact".into()],
        n_jobs: 4,
        n_grid_points: 2,
        spectrum_frequency: frequencies(bins),
        shard: String::new(),
        model_digest: String::new(),
    };
    for units in [Units::Si, Units::Nondimensional] {
        let tag = format!("{units:?}");
        let path = dir.join(format!("precession-{tag}.png"));
        let layout = rub_io::sweep_figures::precession_png(
            &path,
            "Precession against speed: a title long enough to need its full width, shrunk to fit when it would not",
            &refs,
            Some(&jumps()),
            units,
        )
        .unwrap();
        check(&path, &layout, units);
        assert_eq!(layout.legends.len(), 1, "one legend inside the plot");
        let path = dir.join(format!("amplitude-{tag}.png"));
        let layout = rub_io::sweep_figures::amplitude_torque_png(
            &path,
            "Amplitude and drag torque",
            &refs,
            Some(&jumps()),
            1.0,
            units,
        )
        .unwrap();
        check(&path, &layout, units);
        assert_eq!(layout.legends.len(), 2, "one legend per panel");
        let path = dir.join(format!("cascade-{tag}.png"));
        let layout = rub_io::sweep_figures::cascade_png(
            &path,
            "Full-spectrum cascade",
            &records[0],
            &header.spectrum_frequency,
            50.0,
            units,
        )
        .unwrap();
        check(&path, &layout, units);
        assert!(
            layout.texts.iter().any(|(t, _)| t.contains("peak")),
            "the cascade has a colour bar"
        );
        // 2π/50 = 0.12566 rad/s, to three decimals; in the case's units.
        let resolution = match units {
            Units::Si => "= 0.126 rad/s",
            Units::Nondimensional => "= 0.126",
        };
        assert!(
            layout.texts.iter().any(|(t, _)| t == resolution),
            "the cascade states its resolution {resolution}: {:?}",
            layout.texts.iter().map(|(t, _)| t).collect::<Vec<_>>()
        );
        let path = dir.join(format!("regimes-{tag}.png"));
        let layout =
            rub_io::sweep_figures::regime_map_png(&path, "Regime map", &header, &records, units)
                .unwrap();
        check(&path, &layout, units);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The distinct pixels of the points the precession figure of `record` alone (SI units)
/// draws, the figure written to `path`.
fn precession_pixels(path: &std::path::Path, record: &SweepRecord) -> Vec<(i32, i32)> {
    let layout =
        rub_io::sweep_figures::precession_png(path, "p", &[record], None, Units::Si).unwrap();
    let mut points = layout.points;
    points.sort();
    points.dedup();
    points
}

#[test]
fn precession_leaves_out_speeds_without_an_orbit() {
    // Speeds at rest (regime 0, zero amplitude) as in `shaped`: nothing drawn at ω = −1.
    let dir = common::scratch("figures-no-orbit");
    let path = dir.join("precession.png");
    let drawn = |record: &SweepRecord| precession_pixels(&path, record);
    let records = [shaped(0, 0, "up", 0)];
    let with_rest = drawn(&records[0]);
    // The same sweep without its speeds at rest, its first speed kept (precession NaN)
    // so the speed range and the pixel mapping are the same: the same points.
    let keep: Vec<usize> = (0..records[0].spin.len())
        .filter(|k| *k == 0 || records[0].regime[*k] != 0.0)
        .collect();
    assert!(keep.len() < records[0].spin.len());
    let mut moving = records[0].clone();
    let pick = |v: &Vec<f64>| keep.iter().map(|k| v[*k]).collect::<Vec<f64>>();
    moving.spin = pick(&moving.spin);
    moving.regime = pick(&moving.regime);
    for contact in &mut moving.contacts {
        contact.precession = pick(&contact.precession);
        contact.precession[0] = f64::NAN;
        contact.amplitude = pick(&contact.amplitude);
    }
    assert_eq!(with_rest, drawn(&moving), "speeds at rest drew points");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn precession_leaves_out_a_no_contact_orbit_whatever_its_amplitude() {
    // black-case-a, spin_steps = 12, μ = 0.3, down: at Ω = 0.0213 a decaying orbit of
    // 1.7 % of C out of contact (regime 0, precession −0.9999, not settled). The same
    // record with that speed marked in contact draws it; out of contact it draws exactly
    // the points of the record without that speed's precession.
    let dir = common::scratch("figures-no-contact");
    let path = dir.join("precession.png");
    let drawn = |record: &SweepRecord| precession_pixels(&path, record);
    let mut record = shaped(1, 0, "down", 0);
    // The last speed at rest below the whirl window (spins()[1] = 0.0196).
    let k = 1;
    assert_eq!(record.regime[k], 0.0);
    for contact in &mut record.contacts {
        contact.amplitude[k] = 0.017;
        contact.precession[k] = -0.9999;
    }
    record.stationary[k] = 0.0;
    // Without the point at all (NaN precession): the reference set.
    let mut absent = record.clone();
    for contact in &mut absent.contacts {
        contact.precession[k] = f64::NAN;
    }
    let reference = drawn(&absent);
    assert_eq!(drawn(&record), reference, "a no-contact orbit was drawn");
    // Marked in contact (intermittent rub, code 1), the same point is drawn.
    let mut touching = record.clone();
    touching.regime[k] = 1.0;
    let with_point = drawn(&touching);
    // The y range holds 0 and the whirl line either way, so the mapping is the same.
    assert!(reference.iter().all(|p| with_point.contains(p)));
    assert!(
        with_point.len() > reference.len(),
        "a point in contact was not drawn ({} points, {} without it)",
        with_point.len(),
        reference.len()
    );
    assert!(rub_io::sweep_figures::precession_drawn(&touching, k));
    assert!(!rub_io::sweep_figures::precession_drawn(&record, k));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn campbell_is_laid_out_cleanly_and_draws_the_stator_as_stationary() {
    use rub_model::{Campbell, Mode, WhirlDirection};
    let dir = common::scratch("figures-campbell");
    let spins: Vec<f64> = (0..26).map(|k| 0.002 * k as f64).collect();
    let mode = |frequency: f64, direction: WhirlDirection| Mode {
        eigenvalue: Complex64::new(-0.01 * frequency, frequency),
        precession: frequency,
        damping_ratio: 0.01,
        direction,
        forward_fraction: 0.5,
        ellipticity: match direction {
            WhirlDirection::Forward => 1.0,
            _ => -1.0,
        },
        rotor_contact_shape: vec![Complex64::new(1.0, 0.0)],
        stator_contact_shape: vec![Complex64::new(0.0, 0.0)],
    };
    let campbell = |name: &str, f: f64| Campbell {
        name: name.into(),
        spins: spins.clone(),
        modes: spins
            .iter()
            .map(|s| {
                vec![
                    mode(f - 0.5 * s, WhirlDirection::Backward),
                    mode(f + 0.5 * s, WhirlDirection::Forward),
                ]
            })
            .collect(),
        missing: Vec::new(),
        tracks: Default::default(),
        stationary: false,
    };
    // The stator: degenerate pairs the solver may label either way.
    let stator = Campbell {
        name: "stator".into(),
        spins: spins.clone(),
        modes: spins
            .iter()
            .map(|_| {
                vec![
                    mode(2.0, WhirlDirection::Backward),
                    mode(2.0, WhirlDirection::Backward),
                ]
            })
            .collect(),
        missing: Vec::new(),
        tracks: Default::default(),
        stationary: true,
    };
    let models = vec![
        ("rotor".to_string(), campbell("rotor", 1.0)),
        ("stator".to_string(), stator),
        ("pinned".to_string(), campbell("pinned", 1.58)),
    ];
    for units in [Units::Si, Units::Nondimensional] {
        let path = dir.join(format!("campbell-{units:?}.png"));
        let layout =
            rub_io::figures::campbell_png(&path, "Campbell diagram", &models, 2, units).unwrap();
        check(&path, &layout, units);
        assert_eq!(layout.legends.len(), 3);
        let stationary = layout
            .texts
            .iter()
            .filter(|(t, _)| t.starts_with("stationary"))
            .count();
        let backward = layout.texts.iter().filter(|(t, _)| t == "backward").count();
        assert_eq!(
            (stationary, backward),
            (1, 2),
            "the stator is stationary, not backward"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn orbit_is_laid_out_cleanly_with_small_si_coordinates() {
    let dir = common::scratch("figures-orbit");
    // A 0.1 mm clearance: tick labels like 1.0e-4 are the widest an orbit gets.
    for (units, clearance) in [(Units::Si, 1e-4), (Units::Nondimensional, 1.0)] {
        let signals: Vec<Vec<Complex64>> = (0..2)
            .map(|c| {
                (0..2000)
                    .map(|k| {
                        let t = k as f64 * 0.01;
                        Complex64::from_polar(clearance * (1.0 - 0.1 * c as f64), -t)
                    })
                    .collect()
            })
            .collect();
        let path = dir.join(format!("orbit-{units:?}.png"));
        let layout = rub_io::simulate::orbit_png_of(
            &path,
            "a case name long enough to overflow a narrow panel title",
            &["left".into(), "right".into()],
            &signals,
            &[clearance, clearance],
            units,
        )
        .unwrap();
        check(&path, &layout, units);
        assert_eq!(layout.legends.len(), 2);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn campbell_draws_the_tracked_lines_in_the_style_of_their_labels() {
    use rub_model::{Campbell, Mode, Tracks, WhirlDirection};
    let dir = common::scratch("figures-campbell-tracked");
    // Two modes crossing near Ω = 0.94 (a forward one rising, a backward one falling) and a
    // near-linear (mixed) one below them. Sorted by frequency the first two swap
    // places at the crossing; the tracks keep each on its own line.
    let spins: Vec<f64> = (0..5).map(|k| 0.5 * k as f64).collect();
    let mode = |frequency: f64, direction: WhirlDirection, ellipticity: f64| Mode {
        eigenvalue: Complex64::new(-0.01 * frequency, frequency),
        precession: frequency,
        damping_ratio: 0.01,
        direction,
        forward_fraction: 0.5,
        ellipticity,
        rotor_contact_shape: vec![Complex64::new(1.0, 0.0)],
        stator_contact_shape: vec![Complex64::new(0.0, 0.0)],
    };
    let mut modes = Vec::new();
    let mut mode_index = Vec::new();
    for spin in &spins {
        let forward = mode(1.0 + 0.4 * spin, WhirlDirection::Forward, 0.9);
        let backward = mode(1.85 - 0.5 * spin, WhirlDirection::Backward, -0.9);
        let mixed = mode(0.5, WhirlDirection::Forward, 0.01);
        // Modes sorted by frequency, as the solvers return them.
        if *spin <= 0.5 {
            modes.push(vec![mixed, forward, backward]);
            mode_index.push(vec![Some(1), Some(2), Some(0)]);
        } else {
            modes.push(vec![mixed, backward, forward]);
            mode_index.push(vec![Some(2), Some(1), Some(0)]);
        }
    }
    let campbell = Campbell {
        name: "rotor".into(),
        spins: spins.clone(),
        modes,
        missing: Vec::new(),
        tracks: Tracks {
            mode_index,
            n_lines: 3,
        },
        stationary: false,
    };
    let path = dir.join("campbell-tracked.png");
    let models = vec![("rotor".to_string(), campbell)];
    let layout =
        rub_io::figures::campbell_png(&path, "Campbell diagram", &models, 2, Units::Si).unwrap();
    check(&path, &layout, Units::Si);
    let texts: Vec<&str> = layout.texts.iter().map(|(t, _)| t.as_str()).collect();
    for label in ["forward", "backward", "mixed (near-linear orbit)"] {
        assert!(texts.contains(&label), "legend lacks {label}: {texts:?}");
    }
    // Every point of the three lines is drawn: five pixel columns (one per spin) hold
    // three points each, four where the synchronous line's trace crosses the column
    // (its trace is one pixel per column elsewhere).
    let mut points = layout.points.clone();
    points.sort();
    points.dedup();
    let mut columns: std::collections::BTreeMap<i32, usize> = Default::default();
    for (x, _) in &points {
        *columns.entry(*x).or_default() += 1;
    }
    let spin_columns: Vec<usize> = columns.values().copied().filter(|n| *n >= 3).collect();
    assert_eq!(spin_columns.len(), spins.len(), "{points:?}");
    assert!(
        spin_columns.iter().all(|n| *n == 3 || *n == 4),
        "{points:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
