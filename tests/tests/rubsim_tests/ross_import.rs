//! `rubsim import-ross` against ROSS itself: rotors built and saved by ROSS 2.3.0 and
//! 3.0.0 (`tests/data/ross/*.toml`, written by `scripts/peers/ross_export_rotor.py` and
//! `ross_export_examples.py` together with ROSS's `run_modal` output) are imported,
//! and rubsim's rotor-alone modes must give ROSS's lateral frequencies and damping
//! ratios.

use std::path::PathBuf;

use rub_config::ross::{import_ross, uncomment_template, RossImportOptions};
use rub_model::campbell_real;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/ross")
        .join(name)
}

fn read(name: &str) -> String {
    std::fs::read_to_string(data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn options(speed: Option<f64>) -> RossImportOptions {
    RossImportOptions {
        name: "stepped-rotor".into(),
        speed,
        source_name: "stepped-rotor.toml".into(),
    }
}

/// ROSS's damped lateral frequencies (rad/s) at each recorded speed.
fn ross_reference() -> Vec<(f64, Vec<f64>)> {
    let json = read("stepped-rotor-modes.json");
    let value: toml::Value = serde_json_like(&json);
    value["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|entry| {
            let speed = entry["speed_rad_per_s"].as_float().unwrap();
            let frequencies = entry["damped_natural_frequencies_rad_per_s"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f.as_float().unwrap())
                .collect();
            (speed, frequencies)
        })
        .collect()
}

/// The reference JSON is flat numbers, strings and lists: TOML's inline syntax reads
/// it once `key: value` becomes `key = value` (no JSON crate needed for one file).
fn serde_json_like(json: &str) -> toml::Value {
    let body = json.trim().trim_start_matches('{').trim_end_matches('}');
    let mut text = String::new();
    let mut depth = 0i32;
    let mut in_string = false;
    let mut previous = ' ';
    for c in body.chars() {
        match c {
            '"' if previous != '\\' => in_string = !in_string,
            '{' | '[' if !in_string => depth += 1,
            '}' | ']' if !in_string => depth -= 1,
            _ => {}
        }
        if !in_string && c == ':' {
            text.push('=');
        } else if !in_string && c == ',' && depth == 0 {
            text.push('\n');
        } else if !in_string && c == '\n' {
            text.push(' ');
        } else {
            text.push(c);
        }
        previous = c;
    }
    text.parse::<toml::Table>()
        .map(toml::Value::Table)
        .expect("reference JSON")
}

#[test]
fn imported_rotor_has_the_frequencies_ross_reported() {
    let reference = ross_reference();
    assert_eq!(reference.len(), 2, "two speeds recorded");
    for (speed, ross_frequencies) in reference {
        // The left bearing is tabulated at 0 and 600 rad/s; ROSS interpolates a
        // two-point table linearly (interp1d), as the importer does, so importing at
        // each recorded speed gives ROSS's coefficients exactly.
        let import = import_ross(&read("stepped-rotor.toml"), &options(Some(speed))).unwrap();
        let case = rub_config::parse_case(&uncomment_template(&import.config_text))
            .unwrap_or_else(|e| panic!("the filled-in import validates: {e}"));
        let rotor = case.system.rotor_alone();
        let campbell = campbell_real(&rotor.real_form(), &[speed]).unwrap();
        let mut frequencies: Vec<f64> = campbell.modes[0]
            .iter()
            .map(|mode| mode.damped_frequency())
            .collect();
        frequencies.sort_by(f64::total_cmp);
        if std::env::var_os("RUBSIM_SHOW_ROSS_DIFF").is_some() {
            let worst = ross_frequencies
                .iter()
                .zip(&frequencies)
                .map(|(ross, ours)| (ours / ross - 1.0).abs())
                .fold(0.0, f64::max);
            eprintln!("speed {speed}: max |rubsim/ROSS - 1| = {worst:.2e}");
        }
        for (idx, ross) in ross_frequencies.iter().enumerate() {
            let ours = frequencies[idx];
            // Same element matrices (Timoshenko, Cowper shear) and the same
            // assembly; the eigensolvers agree to ~1e-12, so 1e-6 is the bound
            // with orders of margin, and any mapping error (a station, a material
            // constant, a bearing axis) moves these frequencies by far more.
            assert!(
                (ours / ross - 1.0).abs() < 1e-6,
                "speed {speed} rad/s, mode {idx}: rubsim {ours} vs ROSS {ross}"
            );
        }
    }
}

#[test]
fn speed_dependent_bearing_needs_a_speed() {
    let error = import_ross(&read("stepped-rotor.toml"), &options(None)).unwrap_err();
    let message = error.to_string();
    assert!(
        message.starts_with("\"BearingElement_bearing L\".kxx"),
        "{message}"
    );
    assert!(message.contains("--speed-rad-per-s"), "{message}");
}

#[test]
fn an_element_rubsim_cannot_represent_is_refused_by_name() {
    let error = import_ross(&read("magnetic-bearing-rotor.toml"), &options(None)).unwrap_err();
    let message = error.to_string();
    // ROSS saves a MagneticBearingElement under the BearingElement class prefix, with
    // its controller keys; it must be refused, not read as a plain bearing.
    assert!(
        message.starts_with("BearingElement_amb: a magnetic bearing"),
        "{message}"
    );
}

#[test]
fn the_written_template_is_commented_out_until_filled() {
    let import = import_ross(&read("stepped-rotor.toml"), &options(Some(0.0))).unwrap();
    // As written, the stator is missing: the user must fill it in.
    let error = rub_config::parse_case(&import.config_text)
        .unwrap_err()
        .to_string();
    assert!(error.contains("stator"), "{error}");
    assert!(import
        .config_text
        .contains(rub_config::ross::TEMPLATE_BEGIN));
}

/// ROSS's lateral modes of one of its example rotors, per speed: `(speed, [(Im λ, ζ)])`,
/// as `scripts/peers/ross_export_examples.py` recorded them from `run_modal`.
fn ross_example_modes(name: &str) -> Vec<(f64, Vec<(f64, f64)>)> {
    let value = serde_json_like(&read(name));
    value["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|entry| {
            let floats = |key: &str| -> Vec<f64> {
                entry[key]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|f| f.as_float().unwrap())
                    .collect()
            };
            let modes = floats("damped_frequency_rad_per_s")
                .into_iter()
                .zip(floats("damping_ratio"))
                .collect();
            (entry["speed_rad_per_s"].as_float().unwrap(), modes)
        })
        .collect()
}

#[test]
fn ross_rotor_example_with_damping_has_ross_frequencies_and_damping_ratios() {
    // ROSS's `rotor_example_with_damping()`: 33 Timoshenko elements with element
    // Rayleigh damping (alpha, beta), two disks, two anisotropic bearings.
    let reference = ross_example_modes("rotor-example-with-damping-modes.json");
    assert_eq!(
        reference.iter().map(|r| r.0).collect::<Vec<_>>(),
        [0.0, 1000.0]
    );
    let options = RossImportOptions {
        name: "rotor-example-with-damping".into(),
        speed: None,
        source_name: "rotor-example-with-damping.toml".into(),
    };
    let import = import_ross(&read("rotor-example-with-damping.toml"), &options).unwrap();
    let case = rub_config::parse_case(&uncomment_template(&import.config_text))
        .unwrap_or_else(|e| panic!("the filled-in import validates: {e}"));
    let rotor = case.system.rotor_alone();
    for (speed, ross) in reference {
        let campbell = campbell_real(&rotor.real_form(), &[speed]).unwrap();
        // The comparison recipe of docs/ross.md: oscillatory modes only (rubsim lists
        // overdamped and rigid-body roots as non-oscillatory, ROSS's filter drops
        // torsional and axial modes), lowest damped frequency first.
        let mut ours: Vec<(f64, f64)> = campbell.modes[0]
            .iter()
            .filter(|m| m.direction != rub_model::WhirlDirection::NonOscillatory)
            .map(|m| (m.damped_frequency(), m.damping_ratio))
            .collect();
        ours.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (idx, (ross_wd, ross_zeta)) in ross.iter().take(6).enumerate() {
            let (wd, zeta) = ours[idx];
            // Same element, damping and bearing matrices; both solve the 2n state
            // eigenproblem in double precision, whose error on these eigenvalues is
            // ~eps‖A‖/|λ| ≲ 1e-9 relative. 1e-6 (the bound) is orders above it
            // and below any mapping error (a station, a bearing axis, alpha/beta).
            assert!(
                (wd / ross_wd - 1.0).abs() < 1e-6,
                "speed {speed}, mode {idx}: rubsim ω_d {wd} vs ROSS {ross_wd}"
            );
            // ζ is dimensionless and compared absolutely at the 1e-6. Measured:
            // ≤ 1e-9 at 0 rad/s, up to 1.1e-8 (1.9e-6 relative, mode 1) at 1000 rad/s,
            // a spin-dependent difference whose source is not identified here. A
            // mapping error (alpha or beta lost or misplaced) moves ζ by ~ζ itself.
            assert!(
                (zeta - ross_zeta).abs() < 1e-6,
                "speed {speed}, mode {idx}: rubsim ζ {zeta} vs ROSS {ross_zeta}"
            );
        }
    }
}

/// The oscillatory modes of the imported rotor alone at `speed`, `(ω_d, ζ)` lowest
/// first: the comparison recipe of docs/ross.md (rubsim lists overdamped and rigid-body
/// roots as non-oscillatory; ROSS's filter dropped torsional and axial modes).
fn rubsim_lateral_modes(config_text: &str, speed: f64) -> Vec<(f64, f64)> {
    let case = rub_config::parse_case(&uncomment_template(config_text))
        .unwrap_or_else(|e| panic!("the filled-in import validates: {e}"));
    let rotor = case.system.rotor_alone();
    let campbell = campbell_real(&rotor.real_form(), &[speed]).unwrap();
    let mut ours: Vec<(f64, f64)> = campbell.modes[0]
        .iter()
        .filter(|m| m.direction != rub_model::WhirlDirection::NonOscillatory)
        .map(|m| (m.damped_frequency(), m.damping_ratio))
        .collect();
    ours.sort_by(|a, b| a.0.total_cmp(&b.0));
    ours
}

/// Imports `rotor` at each speed of `modes` (ROSS's run_modal output recorded beside
/// it) and compares the first six lateral modes: damped frequency relative, damping
/// ratio absolute, both to 1e-6.
fn check_against_ross(rotor: &str, modes: &str) {
    let reference = ross_example_modes(modes);
    assert_eq!(
        reference.iter().map(|r| r.0).collect::<Vec<_>>(),
        [0.0, 1000.0]
    );
    let show = std::env::var_os("RUBSIM_SHOW_ROSS_DIFF").is_some();
    for (speed, ross) in reference {
        let options = RossImportOptions {
            name: "ross-example".into(),
            speed: Some(speed),
            source_name: rotor.into(),
        };
        let import = import_ross(&read(rotor), &options).unwrap();
        let ours = rubsim_lateral_modes(&import.config_text, speed);
        for (idx, (ross_wd, ross_zeta)) in ross.iter().take(6).enumerate() {
            let (wd, zeta) = ours[idx];
            if show {
                eprintln!(
                    "{rotor} speed {speed} mode {idx}: ω_d {wd} vs {ross_wd} ({:.2e}), ζ {zeta} vs {ross_zeta} ({:.2e})",
                    wd / ross_wd - 1.0,
                    zeta - ross_zeta
                );
            }
            // Same element, layer, disk and seal matrices (the tables evaluated by the
            // same spline or PCHIP, whose own round-off is ~1e-12 relative); both solve
            // the state eigenproblem in double precision (~1e-9 relative on these
            // eigenvalues). 1e-6 is the bound; a lost layer, material,
            // cross-coupled term or damping term moves these by 1e-4 or more.
            assert!(
                (wd / ross_wd - 1.0).abs() < 1e-6,
                "{rotor} speed {speed}, mode {idx}: rubsim ω_d {wd} vs ROSS {ross_wd}"
            );
            assert!(
                (zeta - ross_zeta).abs() < 1e-6,
                "{rotor} speed {speed}, mode {idx}: rubsim ζ {zeta} vs ROSS {ross_zeta}"
            );
        }
    }
}

#[test]
fn ross_compressor_example_has_ross_frequencies_and_damping_ratios() {
    // ROSS's `compressor_example()` saved by ROSS 2.3.0: 91 Timoshenko elements of three
    // materials, sleeve elements layered on the shaft at shared nodes, seven disks, two
    // bearings and twelve seals with cross-coupled coefficients tabulated over speed
    // (6 to 9 points, evaluated as ROSS 2 does by FITPACK's smoothing spline,
    // extrapolated below the table at 0 rad/s).
    check_against_ross("compressor-example.toml", "compressor-example-modes.json");
}

#[test]
fn ross3_files_have_ross3_frequencies_and_damping_ratios() {
    // The same two example rotors saved by ROSS 3.0.0 and its run_modal output: the
    // compressor's tables over `speed` by PCHIP (linear beyond the table), and
    // rotor_example_with_damping's rotor-level Rayleigh damping (`[parameters] alpha,
    // beta`, alpha on the disks' mass too).
    check_against_ross(
        "compressor-example-ross3.toml",
        "compressor-example-ross3-modes.json",
    );
    check_against_ross(
        "rotor-example-with-damping-ross3.toml",
        "rotor-example-with-damping-ross3-modes.json",
    );
}

#[test]
fn a_layer_of_the_same_material_adds_to_the_section_as_euler_bernoulli_beams_do() {
    // Euler–Bernoulli beams (no shear, no rotary inertia): mass ∝ A and stiffness ∝ I
    // are additive over concentric sections, so a 50 mm solid shaft with a 50/80 mm
    // sleeve layered on every element is exactly an 80 mm solid shaft. The two
    // imports must have the same modes to round-off of the assembly and eigensolver
    // (1e-9 relative); a layer dropped or added twice changes them by ~50 %.
    let element = |tag: &str, node: usize, idl: f64, odl: f64| {
        format!(
            "[\"ShaftElement_{tag}\"]\nL = 0.25\nidl = {idl:?}\nodl = {odl:?}\nidr = {idl:?}\n\
             odr = {odl:?}\nn = {node}\nshear_effects = false\nrotary_inertia = false\n\
             gyroscopic = true\n[\"ShaftElement_{tag}\".material]\nrho = 7810.0\n\
             E = 211000000000.0\nG_s = 81200000000.0\n"
        )
    };
    let bearings = "[BearingElement_a]\nn = 0\nkxx = 1e7\nkyy = 1e7\ncxx = 0.0\n\
                    [BearingElement_b]\nn = 4\nkxx = 1e7\nkyy = 1e7\ncxx = 0.0\n";
    let mut layered = String::from(bearings);
    let mut solid = String::from(bearings);
    for node in 0..4 {
        layered.push_str(&element(&format!("shaft {node}"), node, 0.0, 0.05));
        layered.push_str(&element(&format!("sleeve {node}"), node, 0.05, 0.08));
        solid.push_str(&element(&format!("shaft {node}"), node, 0.0, 0.08));
    }
    let options = RossImportOptions {
        name: "layers".into(),
        speed: None,
        source_name: "layers.toml".into(),
    };
    let layered = import_ross(&layered, &options).unwrap();
    let solid = import_ross(&solid, &options).unwrap();
    assert_eq!(
        layered.rotor.shaft.as_ref().unwrap().segments[0]
            .layers
            .len(),
        1
    );
    let (a, b) = (
        rubsim_lateral_modes(&layered.config_text, 300.0),
        rubsim_lateral_modes(&solid.config_text, 300.0),
    );
    assert_eq!(a.len(), b.len());
    assert!(a.len() >= 6);
    for ((wa, _), (wb, _)) in a.iter().zip(&b) {
        assert!((wa / wb - 1.0).abs() < 1e-9, "{wa} vs {wb}");
    }
}
