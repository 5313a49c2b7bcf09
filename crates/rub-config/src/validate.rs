//! Validation of the mirror structs into model types: the bodies, couplings, contacts and
//! the `[modes]` and `[regions]` settings here, the other sections by their own modules,
//! in the order [`validate`] calls them. Every check names the key path, the value and
//! the allowed range in the one wording of the crate's value checks (`rules.rs`), e.g.
//! `rotor.disks[1].mass_kg = -2: must be > 0`.

use rub_model::{
    BeamElement, BeamTheory, Body, ContactStation, Coupling, CrossCoupling, Disk, Material,
    RigidBody, ShaftSegment, Support, System,
};

use crate::error::ConfigError;
use crate::rules::{
    check_name, finite, identity, in_interval, integer_or, invalid, non_negative, one_of_units,
    positive, speed_of_units, structural, End, Shown,
};
use crate::schema::{
    keys_given, BodyFile, ConfigFile, ContactFile, LayerFile, MaterialFile, ModesFile, RegionsFile,
    SegmentFile, SupportFile,
};
use crate::{Case, ModesSettings, RegionsSettings, OLDEST_SCHEMA_VERSION, SCHEMA_VERSION};

type Result<T> = std::result::Result<T, ConfigError>;

fn hz_to_rad_per_s(value: f64) -> f64 {
    value * 2.0 * std::f64::consts::PI
}

/// Validates a parsed file into a [`Case`]. `source` is the file text, kept for output.
pub fn validate(file: &ConfigFile, source: &str) -> Result<Case> {
    if !(OLDEST_SCHEMA_VERSION..=SCHEMA_VERSION).contains(&file.schema_version) {
        return Err(invalid(
            "schema_version",
            file.schema_version,
            &format!(
                "this rubsim reads schema_version = {OLDEST_SCHEMA_VERSION} or {SCHEMA_VERSION} \
                 (they differ only in the default contact_law.friction_law: \"{}\" at 1, \"{}\" \
                 at 2; docs/config.md \"Schema versions\")",
                crate::dynamics::default_friction_law(OLDEST_SCHEMA_VERSION),
                crate::dynamics::default_friction_law(SCHEMA_VERSION),
            ),
        ));
    }
    check_name("name", &file.name, true)?;
    let rotor = build_body("rotor", &file.rotor, true)?;
    let stator = build_body("stator", &file.stator, false)?;
    let mut couplings = Vec::with_capacity(file.couplings.len());
    for (idx, coupling) in file.couplings.iter().enumerate() {
        let path = format!("couplings[{idx}]");
        let rotor_station = station(
            &rotor,
            &format!("{path}.rotor_station_m"),
            coupling.rotor_station_m,
        )?;
        let stator_station = station(
            &stator,
            &format!("{path}.stator_station_m"),
            coupling.stator_station_m,
        )?;
        let as_support = SupportFile {
            station_m: None,
            stiffness_n_per_m: coupling.stiffness_n_per_m,
            stiffness_x_n_per_m: coupling.stiffness_x_n_per_m,
            stiffness_y_n_per_m: coupling.stiffness_y_n_per_m,
            damping_n_s_per_m: coupling.damping_n_s_per_m,
            damping_x_n_s_per_m: coupling.damping_x_n_s_per_m,
            damping_y_n_s_per_m: coupling.damping_y_n_s_per_m,
            stiffness_xy_n_per_m: None,
            stiffness_yx_n_per_m: None,
            damping_xy_n_s_per_m: None,
            damping_yx_n_s_per_m: None,
        };
        couplings.push(Coupling {
            rotor_station,
            stator_station,
            support: support(&path, &as_support, false)?,
        });
    }
    if file.contacts.is_empty() {
        return Err(structural(
            "contacts",
            "at least one [[contacts]] entry is needed",
        ));
    }
    let mut contacts = Vec::with_capacity(file.contacts.len());
    for (idx, contact) in file.contacts.iter().enumerate() {
        contacts.push(build_contact(
            &format!("contacts[{idx}]"),
            contact,
            &rotor,
            &stator,
        )?);
    }
    for (idx, contact) in contacts.iter().enumerate() {
        if contacts[..idx]
            .iter()
            .any(|other| other.name == contact.name)
        {
            return Err(invalid(
                &format!("contacts[{idx}].name"),
                format!("\"{}\"", contact.name),
                "contact names must be unique",
            ));
        }
    }
    check_scales(file)?;
    let system = System::new(rotor, stator, couplings, contacts)
        .map_err(|error| structural("config", error.to_string()))?;
    let modes = modes_settings(file.modes.as_ref())?;
    let regions = regions_settings(file.regions.as_ref())?;
    let contact_law = crate::dynamics::contact_law(file.contact_law.as_ref(), file.schema_version)?;
    let simulate = crate::dynamics::simulate(file.simulate.as_ref())?;
    if let Some(settings) = &simulate {
        for (idx, at) in settings.record_stations.iter().enumerate() {
            let path = format!("simulate.record_stations_m[{idx}]");
            station(system.rotor(), &path, *at)?;
            if let Some(first) = settings.record_stations[..idx].iter().position(|x| x == at) {
                return Err(invalid(
                    &path,
                    *at,
                    &format!("duplicates record_stations_m[{first}]; list each station once"),
                ));
            }
        }
        for (idx, unbalance) in settings.unbalances.iter().enumerate() {
            station(
                system.rotor(),
                &format!("simulate.unbalance[{idx}].station_m"),
                unbalance.station,
            )?;
        }
    }
    crate::dynamics::check_value_ranges(file, &system, &contact_law, simulate.as_ref())?;
    let spin = crate::spin::spin(file.spin.as_ref(), &system)?;
    if contact_law.friction == crate::dynamics::FrictionKind::Coulomb {
        // Set-valued friction has no smooth right-hand side: only the event-driven
        // stick–slip integrator (chosen by "automatic") carries it, with a prescribed or a
        // free spin.
        if let Some(settings) = &simulate {
            if settings.method != rub_dynamics::Method::Automatic {
                return Err(structural(
                    "simulate.method",
                    "friction_law = \"coulomb\" is integrated only by the event-driven stick–slip integrator: use method = \"automatic\" (it chooses it)",
                ));
            }
        }
    }
    if let Some(settings) = &simulate {
        // Generalised-α integrates (q, q̇) only: no bristle or spin state.
        if settings.method == rub_dynamics::Method::GeneralizedAlpha {
            if matches!(
                contact_law.friction,
                crate::dynamics::FrictionKind::ElasticPlastic { .. }
            ) {
                return Err(structural(
                    "simulate.method",
                    "\"generalized-alpha\" integrates displacements and velocities only; the elastic-plastic friction law adds a bristle state: use another friction law or method",
                ));
            }
            if spin.is_some() {
                return Err(structural(
                    "simulate.method",
                    "\"generalized-alpha\" integrates displacements and velocities only; spin.mode = \"free\" adds the spin as a state: use another method",
                ));
            }
        }
    }
    if let (Some(_), Some(settings)) = (&spin, &simulate) {
        if matches!(settings.spin, Some(rub_dynamics::SpinProfile::Ramp { .. })) {
            return Err(structural(
                "simulate.ramp_end_spin_rad_per_s",
                "a prescribed ramp and spin.mode = \"free\" exclude each other: with a free spin the drive torque moves the speed; [simulate] spin_* is its start",
            ));
        }
        if !settings.unbalances.is_empty() {
            return Err(structural(
                "simulate.unbalance",
                "spin.mode = \"free\" takes no unbalance yet (the rotation angle is not a state)",
            ));
        }
    }
    let nondimensional = match file.units.as_deref() {
        None | Some("si") => false,
        Some("nondimensional") => true,
        Some(other) => {
            return Err(invalid(
                "units",
                crate::rules::shown(other),
                "must be \"si\" or \"nondimensional\"",
            ))
        }
    };
    let mut case = Case {
        name: file.name.clone(),
        description: file.description.clone(),
        nondimensional,
        system,
        modes,
        regions,
        contact_law,
        simulate,
        sweep: None,
        transient: None,
        spin,
        spin_track_window: crate::spin::track_window(file.spin.as_ref())?,
        source: source.to_string(),
    };
    crate::dynamics::resolve_slip_scale(&mut case)?;
    crate::dynamics::check_contact_damping(&case)?;
    if let Some(sweep) = &file.sweep {
        if crate::transient::is_transient(sweep) {
            case.transient = Some(crate::transient::transient_config(
                &case,
                sweep,
                file.spin.as_ref(),
            )?);
        } else {
            crate::transient::refuse_transient_keys(sweep)?;
            case.sweep = Some(crate::sweep::sweep_config(&case, sweep)?);
        }
    }
    if let Some(config) = &case.sweep {
        check_sweep_spin_span(&case, &config.settings)?;
    }
    Ok(case)
}

/// The sweep's highest speed under the rule of [`crate::dynamics::check_spin_span`]: one
/// speed's integration spans its longest settling and its record window (stepped), or
/// the first settling and the whole ramp (ramp), within `[simulate] max_steps`.
fn check_sweep_spin_span(case: &Case, settings: &rub_sweep::SweepSettings) -> Result<()> {
    let speeds = settings.up_speeds.iter().chain(&settings.down_speeds);
    let (low, high) = speeds.fold((f64::INFINITY, 0.0_f64), |(a, b), s| (a.min(*s), b.max(*s)));
    if !high.is_finite() || high <= 0.0 {
        return Ok(());
    }
    let (span_name, span) = match &settings.mode {
        rub_sweep::SweepMode::Stepped(settle) => (
            "sweep.settle_max_s + sweep.record_window_s",
            settle.max_settle_time + settings.record_window,
        ),
        rub_sweep::SweepMode::Ramp {
            ramp_rate,
            initial_settle,
        } => (
            "sweep.settle_max_s + the ramp's duration",
            initial_settle.max_settle_time + (high - low.min(high)) / *ramp_rate,
        ),
    };
    let budget = case
        .simulate
        .as_ref()
        .and_then(|s| s.max_steps)
        .unwrap_or(rub_dynamics::IntegratorOptions::default().max_steps);
    crate::dynamics::check_spin_span(
        "sweep.spin_max_rad_per_s",
        high,
        &case.system,
        (span_name, span),
        budget,
    )
}

/// Largest ratio accepted between the largest and the smallest mass of a system, and
/// between the largest and smallest support or coupling stiffness. The state matrix
/// holds `M⁻¹K`; its eigenvalues are found to about `ε ‖M⁻¹K‖` (ε = 2.2e-16), so a
/// ratio of 1e12 in mass or stiffness leaves the smallest frequencies with about 4
/// significant digits, and a ratio of 1e300 (a rotor mass of 1e-300 kg next to a 1 kg
/// stator) overflows to NaN.
pub(crate) const MAX_SCALE_RATIO: f64 = 1e12;

/// Largest magnitude accepted for a single mass (kg) or stiffness (N/m): `[1e-30, 1e30]`.
/// Physical rotors lie far inside (1e-9 kg MEMS to 1e6 kg turbine rotors); outside it
/// products of a few entries leave double precision's normal range.
pub(crate) const MAX_SCALE_MAGNITUDE: f64 = 1e30;
/// Lower end of the accepted magnitude (see [`MAX_SCALE_MAGNITUDE`]).
pub(crate) const MIN_SCALE_MAGNITUDE: f64 = 1e-30;

/// Refuses mass and stiffness scales the eigenproblem cannot resolve (see
/// [`MAX_SCALE_RATIO`], [`MAX_SCALE_MAGNITUDE`]). Called after every value was checked
/// finite and positive. A shaft counts with its whole mass (density × volume), reported
/// at its `density_kg_m3` key.
fn check_scales(file: &ConfigFile) -> Result<()> {
    // (key path, value as given, mass or stiffness it stands for)
    let mut masses: Vec<(String, f64, f64)> = Vec::new();
    let mut stiffnesses: Vec<(String, f64)> = Vec::new();
    let mut supports = |path: String, support: &SupportFile| {
        for (key, value) in [
            ("stiffness_n_per_m", support.stiffness_n_per_m),
            ("stiffness_x_n_per_m", support.stiffness_x_n_per_m),
            ("stiffness_y_n_per_m", support.stiffness_y_n_per_m),
        ] {
            if let Some(value) = value.filter(|v| *v > 0.0) {
                stiffnesses.push((format!("{path}.{key}"), value));
            }
        }
    };
    for (name, body) in [("rotor", &file.rotor), ("stator", &file.stator)] {
        if let Some(point) = &body.point_mass {
            let path = format!("{name}.point_mass.mass_kg");
            masses.push((path, point.mass_kg, point.mass_kg));
        }
        if let Some(rigid) = &body.rigid_body {
            let path = format!("{name}.rigid_body.mass_kg");
            masses.push((path, rigid.mass_kg, rigid.mass_kg));
        }
        if let Some(shaft) = &body.shaft {
            let density = shaft.material.density_kg_m3;
            let volume: f64 = shaft
                .segments
                .iter()
                .map(|segment| {
                    let inner = segment.inner_diameter_m.unwrap_or(0.0);
                    std::f64::consts::FRAC_PI_4
                        * (segment.outer_diameter_m.powi(2) - inner.powi(2))
                        * segment.length_m
                })
                .sum();
            let path = format!("{name}.shaft.material.density_kg_m3");
            masses.push((path, density, density * volume));
        }
        for (idx, disk) in body.disks.iter().enumerate() {
            let path = format!("{name}.disks[{idx}].mass_kg");
            masses.push((path, disk.mass_kg, disk.mass_kg));
        }
        for (idx, support) in body.supports.iter().enumerate() {
            supports(format!("{name}.supports[{idx}]"), support);
        }
    }
    for (idx, coupling) in file.couplings.iter().enumerate() {
        let as_support = SupportFile {
            station_m: None,
            stiffness_n_per_m: coupling.stiffness_n_per_m,
            stiffness_x_n_per_m: coupling.stiffness_x_n_per_m,
            stiffness_y_n_per_m: coupling.stiffness_y_n_per_m,
            damping_n_s_per_m: None,
            damping_x_n_s_per_m: None,
            damping_y_n_s_per_m: None,
            stiffness_xy_n_per_m: None,
            stiffness_yx_n_per_m: None,
            damping_xy_n_s_per_m: None,
            damping_yx_n_s_per_m: None,
        };
        supports(format!("couplings[{idx}]"), &as_support);
    }
    let magnitude = |path: &str, value: f64, scale: f64, unit: &str| -> Result<()> {
        if !(MIN_SCALE_MAGNITUDE..=MAX_SCALE_MAGNITUDE).contains(&scale) {
            let gives = if (scale - value).abs() > 0.0 {
                format!("gives {} {unit}, ", scale.shown())
            } else {
                String::new()
            };
            return Err(invalid(
                path,
                value,
                &format!(
                    "{gives}outside [{}, {}] {unit}, where double precision cannot hold the eigenproblem",
                    MIN_SCALE_MAGNITUDE.shown(),
                    MAX_SCALE_MAGNITUDE.shown()
                ),
            ));
        }
        Ok(())
    };
    let ratio = |all: &[(String, f64, f64)], what: &str, unit: &str| -> Result<()> {
        let (Some(small), Some(large)) = (
            all.iter().min_by(|a, b| a.2.total_cmp(&b.2)),
            all.iter().max_by(|a, b| a.2.total_cmp(&b.2)),
        ) else {
            return Ok(());
        };
        if large.2 > small.2 * MAX_SCALE_RATIO {
            let gives = if small.1 != small.2 {
                format!("gives {} {unit}, ", small.2.shown())
            } else {
                String::new()
            };
            return Err(invalid(
                &small.0,
                small.1,
                &format!(
                    "{gives}below 1e-12 x the largest {what} ({} = {} {unit}); \
                     the eigenproblem cannot resolve scales that far apart",
                    large.0,
                    large.2.shown()
                ),
            ));
        }
        Ok(())
    };
    ratio(&masses, "mass", "kg")?;
    let stiffnesses: Vec<(String, f64, f64)> =
        stiffnesses.into_iter().map(|(p, v)| (p, v, v)).collect();
    ratio(&stiffnesses, "stiffness", "N/m")?;
    for (path, value, scale) in &masses {
        magnitude(path, *value, *scale, "kg")?;
    }
    for (path, value, _) in &stiffnesses {
        magnitude(path, *value, *value, "N/m")?;
    }
    Ok(())
}

fn station(body: &Body, path: &str, value: f64) -> Result<f64> {
    finite(path, value)?;
    body.station_map(value).map_err(|error| match error {
        rub_model::ModelError::NotANode { nodes, .. } => invalid(
            path,
            value,
            &format!("no {} node there; nodes are at {nodes}", body.name()),
        ),
        other => invalid(path, value, &other.to_string()),
    })?;
    Ok(value)
}

fn build_body(path: &str, file: &BodyFile, is_rotor: bool) -> Result<Body> {
    let given: Vec<&str> = keys_given!(file; point_mass, rigid_body, shaft)
        .iter()
        .filter(|(_, present)| *present)
        .map(|(name, _)| *name)
        .collect();
    if given.len() != 1 {
        return Err(structural(
            path,
            format!(
                "exactly one of point_mass, rigid_body, shaft must be given (found {})",
                if given.is_empty() {
                    "none".to_string()
                } else {
                    given.join(", ")
                }
            ),
        ));
    }
    let model_error = |key: &str, error: rub_model::ModelError| {
        structural(&format!("{path}.{key}"), error.to_string())
    };
    // Rayleigh damping taken after the disks (ROSS 3's rotor-level `alpha M₀`).
    let mut rayleigh_after_disks: Option<(String, f64, f64)> = None;
    let mut body = if let Some(point) = &file.point_mass {
        let mass = positive(&format!("{path}.point_mass.mass_kg"), point.mass_kg)?;
        Body::point_mass(path, mass).map_err(|e| model_error("point_mass", e))?
    } else if let Some(rigid) = &file.rigid_body {
        let section = format!("{path}.rigid_body");
        let polar = match rigid.polar_inertia_kg_m2 {
            Some(value) if !is_rotor => {
                return Err(invalid(
                    &format!("{section}.polar_inertia_kg_m2"),
                    value,
                    "the stator does not spin: remove this key",
                ))
            }
            Some(value) => non_negative(&format!("{section}.polar_inertia_kg_m2"), value)?,
            None => 0.0,
        };
        Body::rigid(
            path,
            RigidBody {
                mass: positive(&format!("{section}.mass_kg"), rigid.mass_kg)?,
                transverse_inertia: positive(
                    &format!("{section}.transverse_inertia_kg_m2"),
                    rigid.transverse_inertia_kg_m2,
                )?,
                polar_inertia: polar,
                cg_station: finite(&format!("{section}.cg_station_m"), rigid.cg_station_m)?,
            },
        )
        .map_err(|e| model_error("rigid_body", e))?
    } else {
        let shaft = file.shaft.as_ref().expect("exactly one given");
        let section = format!("{path}.shaft");
        let theory = match shaft.theory.as_deref() {
            None | Some("timoshenko") => BeamTheory::Timoshenko,
            Some("rayleigh") => BeamTheory::Rayleigh,
            Some("euler-bernoulli") => BeamTheory::EulerBernoulli,
            Some(other) => {
                return Err(invalid(
                    &format!("{section}.theory"),
                    format!("\"{other}\""),
                    "must be one of \"timoshenko\", \"rayleigh\", \"euler-bernoulli\"",
                ))
            }
        };
        let material = parse_material(&format!("{section}.material"), &shaft.material)?;
        if shaft.segments.is_empty() {
            return Err(structural(
                &format!("{section}.segments"),
                "at least one segment is needed",
            ));
        }
        let mut segments = Vec::with_capacity(shaft.segments.len());
        // (segment index, key path, layer element over the whole segment)
        let mut layers: Vec<(usize, String, BeamElement)> = Vec::new();
        for (idx, segment) in shaft.segments.iter().enumerate() {
            let segment_path = format!("{section}.segments[{idx}]");
            let (outer, inner, segment_material) = cross_section(&segment_path, segment, material)?;
            let length = positive(&format!("{segment_path}.length_m"), segment.length_m)?;
            for (layer_idx, layer) in segment.layers.iter().enumerate() {
                let layer_path = format!("{segment_path}.layers[{layer_idx}]");
                let (layer_outer, layer_inner, layer_material) =
                    cross_section(&layer_path, layer, segment_material)?;
                layers.push((
                    idx,
                    layer_path,
                    BeamElement {
                        length,
                        outer_diameter: layer_outer,
                        inner_diameter: layer_inner,
                        material: layer_material,
                        theory,
                    },
                ));
            }
            segments.push(ShaftSegment {
                element: BeamElement {
                    length,
                    outer_diameter: outer,
                    inner_diameter: inner,
                    material: segment_material,
                    theory,
                },
                elements: integer_or(
                    &format!("{segment_path}.elements"),
                    segment.elements,
                    1,
                    1..=10_000,
                )?,
            });
        }
        let start = finite(
            &format!("{section}.start_station_m"),
            shaft.start_station_m.unwrap_or(0.0),
        )?;
        let mut body = Body::shaft(path, start, &segments).map_err(|e| model_error("shaft", e))?;
        for (segment_idx, layer_path, element) in layers {
            let first_node: usize = segments[..segment_idx].iter().map(|s| s.elements).sum();
            body.add_layer(first_node, segments[segment_idx].elements, element)
                .map_err(|e| structural(&layer_path, e.to_string()))?;
        }
        let alpha = non_negative(
            &format!("{section}.rayleigh_alpha_per_s"),
            shaft.rayleigh_alpha_per_s.unwrap_or(0.0),
        )?;
        let beta = non_negative(
            &format!("{section}.rayleigh_beta_s"),
            shaft.rayleigh_beta_s.unwrap_or(0.0),
        )?;
        // Rayleigh damping uses the shaft's own K and M, before disks and supports, or
        // with `rayleigh_includes_disks` the M of the shaft and its disks (K is the
        // shaft's either way: disks add none).
        if shaft.rayleigh_includes_disks == Some(true) {
            rayleigh_after_disks = Some((section.clone(), alpha, beta));
        } else {
            body.add_rayleigh_damping(alpha, beta)
                .map_err(|e| model_error("shaft", e))?;
        }
        body
    };
    for (idx, disk) in file.disks.iter().enumerate() {
        let disk_path = format!("{path}.disks[{idx}]");
        let at = station(&body, &format!("{disk_path}.station_m"), disk.station_m)?;
        let diametral = non_negative(
            &format!("{disk_path}.diametral_inertia_kg_m2"),
            disk.diametral_inertia_kg_m2.unwrap_or(0.0),
        )?;
        let polar_path = format!("{disk_path}.polar_inertia_kg_m2");
        let polar = non_negative(&polar_path, disk.polar_inertia_kg_m2.unwrap_or(0.0))?;
        if !is_rotor && polar > 0.0 {
            return Err(invalid(
                &polar_path,
                polar,
                "the stator does not spin: remove this key",
            ));
        }
        if file.point_mass.is_some() && (diametral > 0.0 || polar > 0.0) {
            return Err(structural(
                &disk_path,
                "a point mass has no tilt: only mass_kg may be added",
            ));
        }
        body.add_disk(
            at,
            Disk {
                mass: positive(&format!("{disk_path}.mass_kg"), disk.mass_kg)?,
                diametral_inertia: diametral,
                polar_inertia: polar,
            },
        )
        .map_err(|e| structural(&disk_path, e.to_string()))?;
    }
    if let Some((section, alpha, beta)) = rayleigh_after_disks {
        body.add_rayleigh_damping(alpha, beta).map_err(|e| {
            structural(&format!("{section}.rayleigh_includes_disks"), e.to_string())
        })?;
    }
    for (idx, support_file) in file.supports.iter().enumerate() {
        let support_path = format!("{path}.supports[{idx}]");
        let at_path = format!("{support_path}.station_m");
        let at = match support_file.station_m {
            Some(value) => station(&body, &at_path, value)?,
            None => return Err(structural(&support_path, "station_m is required")),
        };
        let parsed = support(&support_path, support_file, true)?;
        body.add_support(at, parsed)
            .map_err(|e| structural(&support_path, e.to_string()))?;
        let cross = cross_coupling(&support_path, support_file)?;
        if !cross.is_zero() {
            body.add_cross_coupling(at, cross)
                .map_err(|e| structural(&support_path, e.to_string()))?;
        }
    }
    Ok(body)
}

#[allow(clippy::too_many_arguments)]
fn axis_pair(
    path: &str,
    iso_key: &str,
    iso: Option<f64>,
    x_key: &str,
    x: Option<f64>,
    y_key: &str,
    y: Option<f64>,
    required: bool,
    any_sign: bool,
) -> Result<(f64, f64)> {
    let check = |key: &str, value: f64| {
        let key = format!("{path}.{key}");
        if any_sign {
            finite(&key, value)
        } else {
            non_negative(&key, value)
        }
    };
    match (iso, x, y) {
        (Some(value), None, None) => {
            let value = check(iso_key, value)?;
            Ok((value, value))
        }
        (None, Some(vx), Some(vy)) => Ok((check(x_key, vx)?, check(y_key, vy)?)),
        (None, None, None) if !required => Ok((0.0, 0.0)),
        (None, None, None) => Err(structural(
            path,
            format!("give {iso_key}, or both {x_key} and {y_key}"),
        )),
        _ => Err(structural(
            path,
            format!("give {iso_key}, or both {x_key} and {y_key}, not a mixture"),
        )),
    }
}

/// The cross-coupled coefficients of a support to ground (each finite, any sign,
/// default 0).
fn cross_coupling(path: &str, file: &SupportFile) -> Result<CrossCoupling> {
    let value = |key: &str, value: Option<f64>| -> Result<f64> {
        finite(&format!("{path}.{key}"), value.unwrap_or(0.0))
    };
    Ok(CrossCoupling {
        stiffness_xy: value("stiffness_xy_n_per_m", file.stiffness_xy_n_per_m)?,
        stiffness_yx: value("stiffness_yx_n_per_m", file.stiffness_yx_n_per_m)?,
        damping_xy: value("damping_xy_n_s_per_m", file.damping_xy_n_s_per_m)?,
        damping_yx: value("damping_yx_n_s_per_m", file.damping_yx_n_s_per_m)?,
    })
}

/// A `[*.material]` table: Young's modulus, the shear modulus (or Poisson's ratio) and
/// the density, each checked under `material_path`.
/// A table with a tube's keys: a shaft segment or a layer of one.
trait TubeFile {
    /// `outer_diameter_m`, `inner_diameter_m` and `material`.
    fn tube(&self) -> (f64, Option<f64>, Option<&MaterialFile>);
}

impl TubeFile for SegmentFile {
    fn tube(&self) -> (f64, Option<f64>, Option<&MaterialFile>) {
        (
            self.outer_diameter_m,
            self.inner_diameter_m,
            self.material.as_ref(),
        )
    }
}

impl TubeFile for LayerFile {
    fn tube(&self) -> (f64, Option<f64>, Option<&MaterialFile>) {
        (
            self.outer_diameter_m,
            self.inner_diameter_m,
            self.material.as_ref(),
        )
    }
}

/// The diameters (m) and material of the segment or layer `file` at `path`:
/// `outer_diameter_m > 0`, `0 <= inner_diameter_m < outer_diameter_m` (default 0), and its
/// own `material`, or `default` when it has none.
fn cross_section(
    path: &str,
    file: &impl TubeFile,
    default: Material,
) -> Result<(f64, f64, Material)> {
    let (outer, inner, material) = file.tube();
    let outer = positive(&format!("{path}.outer_diameter_m"), outer)?;
    let inner_path = format!("{path}.inner_diameter_m");
    let inner = non_negative(&inner_path, inner.unwrap_or(0.0))?;
    if inner >= outer {
        return Err(invalid(
            &inner_path,
            inner,
            &format!("must be < outer_diameter_m ({outer})"),
        ));
    }
    let material = match material {
        Some(own) => parse_material(&format!("{path}.material"), own)?,
        None => default,
    };
    Ok((outer, inner, material))
}

fn parse_material(material_path: &str, file: &MaterialFile) -> Result<Material> {
    let youngs = positive(
        &format!("{material_path}.youngs_modulus_pa"),
        file.youngs_modulus_pa,
    )?;
    let shear = match (file.shear_modulus_pa, file.poisson_ratio) {
        (Some(_), Some(_)) => {
            return Err(structural(
                material_path,
                "give shear_modulus_pa or poisson_ratio, not both",
            ))
        }
        (Some(shear), None) => positive(&format!("{material_path}.shear_modulus_pa"), shear)?,
        (None, Some(nu)) => {
            let nu_path = format!("{material_path}.poisson_ratio");
            let nu = in_interval(&nu_path, nu, End::Open(-1.0), End::Open(0.5))?;
            youngs / (2.0 * (1.0 + nu))
        }
        (None, None) => {
            return Err(structural(
                material_path,
                "give shear_modulus_pa or poisson_ratio",
            ))
        }
    };
    Ok(Material {
        youngs_modulus: youngs,
        shear_modulus: shear,
        // > 0: a massless shaft leaves every node without a disk with no mass or
        // inertia, a singular mass matrix (docs/config.md).
        density: positive(
            &format!("{material_path}.density_kg_m3"),
            file.density_kg_m3,
        )?,
    })
}

/// A support's direct coefficients. `ground`: a support to ground, whose stiffness may
/// be negative (a seal's direct stiffness can be: the linearised fluid force can push
/// outwards); a coupling's spring and every damping must be >= 0.
fn support(path: &str, file: &SupportFile, ground: bool) -> Result<Support> {
    let (stiffness_x, stiffness_y) = axis_pair(
        path,
        "stiffness_n_per_m",
        file.stiffness_n_per_m,
        "stiffness_x_n_per_m",
        file.stiffness_x_n_per_m,
        "stiffness_y_n_per_m",
        file.stiffness_y_n_per_m,
        true,
        ground,
    )?;
    let (damping_x, damping_y) = axis_pair(
        path,
        "damping_n_s_per_m",
        file.damping_n_s_per_m,
        "damping_x_n_s_per_m",
        file.damping_x_n_s_per_m,
        "damping_y_n_s_per_m",
        file.damping_y_n_s_per_m,
        false,
        false,
    )?;
    Ok(Support {
        stiffness_x,
        stiffness_y,
        damping_x,
        damping_y,
    })
}

/// Largest radius-to-clearance ratio accepted (a 1 m rotor with a 1 µm gap).
const MAX_RADIUS_TO_CLEARANCE: f64 = 1e6;

fn build_contact(
    path: &str,
    file: &ContactFile,
    rotor: &Body,
    stator: &Body,
) -> Result<ContactStation> {
    check_name(&format!("{path}.name"), &file.name, false)?;
    let radius = positive(&format!("{path}.radius_m"), file.radius_m)?;
    let clearance_path = format!("{path}.clearance_m");
    let clearance = positive(&clearance_path, file.clearance_m)?;
    if radius / clearance > MAX_RADIUS_TO_CLEARANCE {
        return Err(invalid(
            &clearance_path,
            clearance,
            &format!(
                "must be >= radius_m / {MAX_RADIUS_TO_CLEARANCE:e} ({}): the contact \
                 stiffness and time step scale with R/C",
                (radius / MAX_RADIUS_TO_CLEARANCE).shown()
            ),
        ));
    }
    if clearance >= radius {
        return Err(invalid(
            &clearance_path,
            clearance,
            &format!(
                "must be < radius_m ({radius}): the clearance is a small gap around the rotor"
            ),
        ));
    }
    let mu_path = format!("{path}.friction_coefficient");
    let mu = non_negative(&mu_path, file.friction_coefficient)?;
    if mu > 10.0 {
        return Err(invalid(&mu_path, mu, "must be <= 10 (Coulomb coefficient)"));
    }
    Ok(ContactStation {
        name: file.name.clone(),
        rotor_station: station(
            rotor,
            &format!("{path}.rotor_station_m"),
            file.rotor_station_m,
        )?,
        stator_station: station(
            stator,
            &format!("{path}.stator_station_m"),
            file.stator_station_m,
        )?,
        radius,
        clearance,
        friction_coefficient: mu,
    })
}

fn modes_settings(file: Option<&ModesFile>) -> Result<ModesSettings> {
    let default = ModesFile::default();
    let file = file.unwrap_or(&default);
    let spin_min = speed_of_units(
        "modes",
        "spin_min",
        file.spin_min_rpm,
        file.spin_min_rad_per_s,
    )?;
    let spin_max = speed_of_units(
        "modes",
        "spin_max",
        file.spin_max_rpm,
        file.spin_max_rad_per_s,
    )?;
    let spin_min = match spin_min {
        Some((path, value)) => non_negative(&path, value)?,
        None => 0.0,
    };
    let spin_max = match spin_max {
        Some((path, value)) => {
            positive(&path, value)?;
            if value <= spin_min {
                return Err(invalid(
                    &path,
                    value,
                    &format!("must be > the lowest spin ({spin_min} rad/s)"),
                ));
            }
            Some(value)
        }
        None => None,
    };
    let cutoff = match one_of_units(
        "modes",
        (
            "reduction_cutoff_rad_per_s",
            file.reduction_cutoff_rad_per_s,
            identity,
        ),
        (
            "reduction_cutoff_hz",
            file.reduction_cutoff_hz,
            hz_to_rad_per_s,
        ),
    )? {
        Some((path, value)) => Some(positive(&path, value)?),
        None => None,
    };
    if cutoff.is_none() && (file.reduction_basis.is_some() || file.reduction_static_order.is_some())
    {
        return Err(structural(
            if file.reduction_basis.is_some() {
                "modes.reduction_basis"
            } else {
                "modes.reduction_static_order"
            },
            "is given without reduction_cutoff_rad_per_s or reduction_cutoff_hz (no reduction to check)",
        ));
    }
    let reduction_basis = crate::dynamics::reduction_basis(
        "modes",
        file.reduction_basis.as_deref(),
        file.reduction_static_order,
    )?;
    Ok(ModesSettings {
        spin_min,
        spin_max,
        spin_points: integer_or("modes.spin_points", file.spin_points, 41, 2..=10_000)?,
        modes_per_direction: integer_or(
            "modes.modes_per_direction",
            file.modes_per_direction,
            6,
            1..=1000,
        )?,
        reduction_cutoff: cutoff,
        reduction_basis,
    })
}

fn regions_settings(file: Option<&RegionsFile>) -> Result<RegionsSettings> {
    let default = RegionsFile::default();
    let file = file.unwrap_or(&default);
    let precession_range = match (file.precession_min_rad_per_s, file.precession_max_rad_per_s) {
        (None, None) => None,
        (Some(min), Some(max)) => {
            let min = positive("regions.precession_min_rad_per_s", min)?;
            let max = positive("regions.precession_max_rad_per_s", max)?;
            if max <= min {
                return Err(invalid(
                    "regions.precession_max_rad_per_s",
                    max,
                    &format!("must be > precession_min_rad_per_s ({min})"),
                ));
            }
            Some((min, max))
        }
        _ => {
            return Err(structural(
                "regions",
                "give both precession_min_rad_per_s and precession_max_rad_per_s, or neither",
            ))
        }
    };
    let map_friction_coefficients = match &file.map_friction_coefficients {
        None => (1..=20).map(|k| 0.05 * k as f64).collect(),
        Some(list) if list.is_empty() => {
            return Err(structural(
                "regions.map_friction_coefficients",
                "must not be empty",
            ))
        }
        Some(list) => {
            let mut out = Vec::with_capacity(list.len());
            for (idx, mu) in list.iter().enumerate() {
                out.push(non_negative(
                    &format!("regions.map_friction_coefficients[{idx}]"),
                    *mu,
                )?);
            }
            out
        }
    };
    Ok(RegionsSettings {
        precession_range,
        whirl_points: integer_or(
            "regions.whirl_points",
            file.whirl_points,
            2001,
            11..=1_000_000,
        )?,
        phase_points: integer_or("regions.phase_points", file.phase_points, 37, 0..=3601)?,
        whip_precession_points: integer_or(
            "regions.whip_precession_points",
            file.whip_precession_points,
            400,
            10..=100_000,
        )?,
        whip_phase_points: integer_or(
            "regions.whip_phase_points",
            file.whip_phase_points,
            24,
            4..=3600,
        )?,
        map_friction_coefficients,
        contact_stiffness: match file.contact_stiffness_n_per_m {
            Some(value) => Some(positive("regions.contact_stiffness_n_per_m", value)?),
            None => None,
        },
    })
}
