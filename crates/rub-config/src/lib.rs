//! The rubsim config: a versioned TOML schema with explicit units, parsed into
//! serde mirror structs ([`schema`]) and then validated into model types
//! ([`validate`]). The model crates derive no `Deserialize`; this crate is the
//! only place that knows the file format. It prints nothing.

pub mod accuracy;
pub mod digest;
pub mod dynamics;
pub mod error;
pub mod limits;
pub mod ross;
pub mod ross_spline;
mod rules;
pub mod schema;
pub mod spin;
pub mod sweep;
pub mod transient;
pub mod validate;

pub use error::ConfigError;
use rub_model::System;

/// The schema version this build writes, and the newest it reads. Version 2 differs
/// from 1 only in the default of `[contact_law] friction_law`
/// ([`dynamics::default_friction_law`], docs/config.md "Schema versions").
pub const SCHEMA_VERSION: i64 = 2;

/// The oldest schema version this build reads.
pub const OLDEST_SCHEMA_VERSION: i64 = 1;

/// The embedded default case: `configs/black-case-a.toml`.
pub const DEFAULT_CASE: &str = include_str!("../../../configs/black-case-a.toml");

/// Settings of `rubsim modes`, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesSettings {
    /// Lowest spin of the Campbell diagram (rad/s), default 0.
    pub spin_min: f64,
    /// Highest spin (rad/s); `None` lets the tool choose 1.5 × the highest pinned
    /// frequency it reports.
    pub spin_max: Option<f64>,
    /// Number of spins, default 41, range [2, 10000].
    pub spin_points: usize,
    /// Modes per direction and model, default 6, range [1, 1000].
    pub modes_per_direction: usize,
    /// Modal-reduction cut-off to check (rad/s); `None` skips the check.
    pub reduction_cutoff: Option<f64>,
    /// Basis of the checked reduction (default static-corrected).
    pub reduction_basis: rub_model::ReductionBasis,
}

/// Settings of `rubsim regions`, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionsSettings {
    /// Backward precession range `[W_min, W_max]` (rad/s); `None` lets the tool use
    /// `[1e-3, 3] × the highest pinned frequency at rest`.
    pub precession_range: Option<(f64, f64)>,
    /// Whirl grid points, default 2001, range [11, 1000000].
    pub whirl_points: usize,
    /// Phase-scan points (two or more contacts), default 37, range [0, 3601].
    pub phase_points: usize,
    /// Whip search precession points, default 400, range [10, 100000].
    pub whip_precession_points: usize,
    /// Whip search phase points, default 24, range [4, 3600].
    pub whip_phase_points: usize,
    /// Friction coefficients of the μ × W map, default 0.05, 0.10, …, 1.0.
    pub map_friction_coefficients: Vec<f64>,
    /// Linear contact stiffness (N/m); `None` is rigid contact.
    pub contact_stiffness: Option<f64>,
}

/// A validated case: everything the engines need, in model types.
#[derive(Debug, Clone)]
pub struct Case {
    /// Case name.
    pub name: String,
    /// Free-text description.
    pub description: String,
    /// `units = "nondimensional"`: the numbers are nondimensional (figures say so
    /// instead of quoting SI units).
    pub nondimensional: bool,
    /// The linear model.
    pub system: System,
    /// Modal-analysis settings.
    pub modes: ModesSettings,
    /// Region-solver settings.
    pub regions: RegionsSettings,
    /// Contact law of the time integrator.
    pub contact_law: dynamics::ContactLawSpec,
    /// Settings of `rubsim simulate` (`None` when the file has no `[simulate]`).
    pub simulate: Option<dynamics::SimulateSettings>,
    /// Settings of `rubsim sweep` (`None` when the file has no `[sweep]`, or a transient one).
    pub sweep: Option<sweep::SweepConfig>,
    /// `[sweep] mode = "transient"`: the free-spin run-up and coast-down of `rubsim sweep`.
    pub transient: Option<transient::TransientConfig>,
    /// The free spin of `[spin] mode = "free"` (`None`: the spin is prescribed).
    pub spin: Option<rub_dynamics::FreeSpinOptions>,
    /// `[spin] track_window_s`: regime track of a free-spin transient (s).
    pub spin_track_window: Option<f64>,
    /// The file text as given.
    pub source: String,
}

impl Case {
    /// The name of every contact, in the model's order.
    pub fn contact_names(&self) -> Vec<String> {
        self.system
            .contacts()
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// The contact law of every contact at spin `Ω` (rad/s), with the model's default
    /// stiffness and α ([`dynamics::ModelScales`]) where the config leaves them out; a
    /// relative `v_ε` unresolved by the case is taken at this spin.
    pub fn contact_laws(&self, spin: f64) -> Result<Vec<rub_dynamics::ContactLaw>, String> {
        let scales = dynamics::model_scales(self).map_err(|e| e.to_string())?;
        let stiffness = self
            .contact_law
            .stiffness
            .unwrap_or(scales.contact_stiffness());
        self.system
            .contacts()
            .iter()
            .enumerate()
            .map(|(idx, contact)| {
                self.contact_law
                    .build(spin, contact.radius, stiffness, scales.alpha())
                    .map_err(|e| format!("contact_law (contact {idx}): {e}"))
            })
            .collect()
    }
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Parses the mirror structs, with key paths in every message.
pub fn parse_file(text: &str) -> Result<schema::ConfigFile, ConfigError> {
    let deserializer = toml::Deserializer::parse(text).map_err(|error| {
        let mut message = error.message().trim().to_string();
        // Name the key: the span of a duplicate key is the key itself.
        if message == "duplicate key" {
            if let Some(key) = error.span().and_then(|span| text.get(span)) {
                message = format!("duplicate key {}", rules::shown(key.trim()));
            }
        }
        ConfigError::Parse {
            message: format!(
                "TOML syntax error{}: {message}",
                error
                    .span()
                    .map(|span| format!(" (line {})", line_of(text, span.start)))
                    .unwrap_or_default(),
            ),
        }
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|error| {
        let path = error.path().to_string();
        let inner = error.inner();
        // A missing key has no line of its own: the span is the enclosing table.
        let line = match inner.span() {
            Some(span) if !inner.message().starts_with("missing field") => {
                format!(" (line {})", line_of(text, span.start))
            }
            _ => String::new(),
        };
        ConfigError::Parse {
            message: if path == "." || path.is_empty() {
                format!("{}{line}", inner.message().trim())
            } else {
                format!("{path}: {}{line}", inner.message().trim())
            },
        }
    })
}

/// Parses and validates config text.
pub fn parse_case(text: &str) -> Result<Case, ConfigError> {
    let file = parse_file(text)?;
    limits::check_file_sizes(&file)?;
    validate::validate(&file, text)
}

/// Reads, parses and validates a config file.
pub fn load_case(path: &std::path::Path) -> Result<Case, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Read {
        path: path.display().to_string(),
        message: error.to_string(),
    })?;
    parse_case(&text)
}

/// The tolerances of `[simulate]` written out in a resolved config: the relative one
/// (`accuracy`, when given, is kept beside it; `relative_tolerance` wins on re-reading,
/// so the same tolerance results) and the absolute one of the default rule
/// `1e-2 × rtol × C_min`, except for a key a `[sweep.grid]` sets per point (a written
/// value would override the grid's).
fn resolved_tolerances(
    simulate: &mut schema::SimulateFile,
    resolved: &dynamics::SimulateSettings,
    sweep: &Option<schema::SweepFile>,
    case: &Case,
) {
    let gridded = |key: &str| {
        sweep
            .as_ref()
            .is_some_and(|s| s.grid.keys().any(|name| name == &format!("simulate.{key}")))
    };
    if gridded("accuracy") || gridded("relative_tolerance") {
        return;
    }
    simulate.relative_tolerance = Some(resolved.relative_tolerance);
    if let (None, Ok(scales)) = (resolved.absolute_tolerance, dynamics::model_scales(case)) {
        simulate.absolute_tolerance_m = Some(accuracy::default_absolute_tolerance(
            resolved.relative_tolerance,
            scales.min_clearance,
        ));
    }
}

/// The resolved config as TOML: the file with every default written out.
pub fn resolved_toml(case: &Case) -> String {
    let mut file = parse_file(&case.source).expect("a validated case re-parses");
    file.units = Some(
        if case.nondimensional {
            "nondimensional"
        } else {
            "si"
        }
        .into(),
    );
    for body in [&mut file.rotor, &mut file.stator] {
        if let Some(shaft) = body.shaft.as_mut() {
            shaft.theory.get_or_insert_with(|| "timoshenko".into());
            shaft.start_station_m.get_or_insert(0.0);
            shaft.rayleigh_alpha_per_s.get_or_insert(0.0);
            shaft.rayleigh_beta_s.get_or_insert(0.0);
            for segment in &mut shaft.segments {
                segment.inner_diameter_m.get_or_insert(0.0);
                segment.elements.get_or_insert(1);
            }
        }
        for disk in &mut body.disks {
            disk.diametral_inertia_kg_m2.get_or_insert(0.0);
            disk.polar_inertia_kg_m2.get_or_insert(0.0);
        }
    }
    let modes = &case.modes;
    file.modes = Some(schema::ModesFile {
        spin_min_rad_per_s: Some(modes.spin_min),
        spin_max_rad_per_s: modes.spin_max,
        spin_points: Some(modes.spin_points as i64),
        modes_per_direction: Some(modes.modes_per_direction as i64),
        reduction_cutoff_rad_per_s: modes.reduction_cutoff,
        reduction_basis: modes
            .reduction_cutoff
            .map(|_| modes.reduction_basis.name().to_string()),
        reduction_static_order: match (modes.reduction_cutoff, modes.reduction_basis) {
            (Some(_), rub_model::ReductionBasis::StaticCorrected { order }) => Some(order as i64),
            _ => None,
        },
        ..Default::default()
    });
    let regions = &case.regions;
    file.regions = Some(schema::RegionsFile {
        precession_min_rad_per_s: regions.precession_range.map(|r| r.0),
        precession_max_rad_per_s: regions.precession_range.map(|r| r.1),
        whirl_points: Some(regions.whirl_points as i64),
        phase_points: Some(regions.phase_points as i64),
        whip_precession_points: Some(regions.whip_precession_points as i64),
        whip_phase_points: Some(regions.whip_phase_points as i64),
        map_friction_coefficients: Some(regions.map_friction_coefficients.clone()),
        contact_stiffness_n_per_m: regions.contact_stiffness,
    });
    // The contact law with its model-dependent defaults written out.
    if let Ok(scales) = dynamics::model_scales(case) {
        let law = file.contact_law.get_or_insert_with(Default::default);
        let spec = &case.contact_law;
        law.normal_stiffness_n_per_m = Some(spec.stiffness.unwrap_or(scales.contact_stiffness()));
        law.normal_exponent = Some(spec.exponent);
        if law.normal_damping.is_none() || law.normal_damping.as_deref() == Some("fixed-alpha") {
            law.normal_damping = Some("fixed-alpha".into());
            law.alpha_s_per_m.get_or_insert(scales.alpha());
        }
        law.friction_law
            .get_or_insert_with(|| dynamics::default_friction_law(file.schema_version).into());
        // v_ε as resolved for the case (physics.md §3), in m/s: re-parsing the resolved
        // config gives the same law whatever run reads it.
        if let Some(v) = spec.slip_speed() {
            law.slip_scale_m_per_s = Some(v);
            law.slip_scale_relative = None;
        }
    }
    // The reduction basis written out when a reduction is asked for.
    if let (Some(simulate), Some(resolved)) = (file.simulate.as_mut(), case.simulate.as_ref()) {
        if let rub_dynamics::Reduction::Modal { basis, .. } = resolved.reduction {
            simulate.reduction_basis = Some(basis.name().to_string());
            if let rub_model::ReductionBasis::StaticCorrected { order } = basis {
                simulate.reduction_static_order = Some(order as i64);
            }
        }
        simulate.start_imperfection_rad = Some(resolved.start_imperfection);
        resolved_tolerances(simulate, resolved, &file.sweep, case);
        // ρ∞ written out with the method that reads it.
        if resolved.method == rub_dynamics::Method::GeneralizedAlpha {
            simulate.spectral_radius = Some(resolved.spectral_radius);
        }
    }
    if let (Some(sweep), Some(resolved)) = (file.sweep.as_mut(), case.sweep.as_ref()) {
        let settings = &resolved.settings;
        let settle = match settings.mode {
            rub_sweep::SweepMode::Stepped(settle) => settle,
            rub_sweep::SweepMode::Ramp { initial_settle, .. } => initial_settle,
        };
        sweep.settle_min_s = Some(settle.min_settle_time);
        sweep.settle_max_s = Some(settle.max_settle_time);
        sweep.check_window_s = Some(settle.check_window);
        sweep.stationarity_tolerance = Some(settle.stationarity_tolerance);
        sweep.record_window_s = Some(settings.record_window);
        sweep.spectrum_bins = Some(settings.spectrum.bins as i64);
        sweep.spectrum_max_rad_per_s = Some(settings.spectrum.max_frequency);
        sweep.directions.get_or_insert_with(|| "up-down".into());
        sweep.mode.get_or_insert_with(|| "stepped".into());
        sweep.start.get_or_insert_with(|| "rolling".into());
        sweep.start_imperfection_rad = Some(resolved.start_imperfection);
        let steps = settings.up_speeds.len().max(settings.down_speeds.len());
        sweep.spin_steps.get_or_insert(steps as i64);
    }
    // A free spin with its defaults written out (nothing is added for a prescribed one).
    if let (Some(spin), Some(resolved)) = (file.spin.as_mut(), case.spin.as_ref()) {
        spin.polar_inertia_kg_m2 = Some(resolved.polar_inertia);
        spin.bearing_drag_n_m_s_per_rad = Some(resolved.bearing_damping);
        spin.drive.get_or_insert_with(|| "none".into());
        if let (Some(cup), rub_dynamics::DriveTorque::Anemometer(model)) =
            (spin.anemometer.as_mut(), resolved.drive)
        {
            cup.cups = Some(model.cups as i64);
            cup.air_density_kg_m3 = Some(model.air_density);
            cup.drag_coefficient_concave = Some(model.drag_concave);
            cup.drag_coefficient_convex = Some(model.drag_convex);
        }
    }
    toml::to_string(&file).expect("mirror structs serialise")
}

/// `[sweep] start_imperfection_rad` as recorded in a resolved config (`resolved_toml`);
/// `None` when the text does not parse or records none (a file written before the key).
pub fn recorded_sweep_imperfection(resolved_config: &str) -> Option<f64> {
    parse_file(resolved_config)
        .ok()?
        .sweep?
        .start_imperfection_rad
}

/// The config error for a modal-reduction cut-off below every mode of the model (the
/// reduction would keep nothing): `<section>.reduction_cutoff_rad_per_s = <cut-off>:
/// ...`. The lowest frequency is only known once the model is built, so the binary maps
/// the model's error through this.
pub fn reduction_cutoff_error(section: &str, cutoff: f64, lowest: f64) -> ConfigError {
    use rules::Shown;
    rules::invalid(
        &format!("{section}.reduction_cutoff_rad_per_s"),
        cutoff,
        &format!(
            "is below every mode of the model (the lowest is {} rad/s): the reduction would \
             keep nothing; raise it above the lowest mode",
            lowest.shown()
        ),
    )
}
