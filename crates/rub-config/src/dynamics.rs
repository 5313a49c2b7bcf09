//! Validation of `[contact_law]` and `[simulate]` into the time integrator's types.
//! Defaults that depend on the model (contact stiffness, duration, sample interval)
//! stay `None` here and are resolved by the binary from the model, as documented in
//! `docs/config.md`.

use rub_dynamics::{
    relative_slip_scale, ContactLaw, FrictionLaw, Method, NormalDamping, NormalLaw, Reduction,
    SpinProfile, Unbalance,
};

use crate::error::ConfigError;
use crate::schema::{keys_given, ContactLawFile, CouplingFile, SimulateFile, SupportFile};
use rub_model::ReductionBasis;

use crate::rules::{
    at_least, at_most, finite, identity, in_interval, integer_or, invalid, non_negative,
    one_of_units, positive, structural, End, Shown,
};

/// Longest simulated time accepted (s): about 116 days.
const MAX_DURATION_S: f64 = 1e7;

type Result<T> = std::result::Result<T, ConfigError>;

/// How the friction regularisation speed `v_ε` is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlipScale {
    /// `v_ε` (m/s).
    Absolute(f64),
    /// `v_ε = fraction × C_min ω_p` (physics.md §3): the fraction of the model's contact
    /// speed scale; [`resolve_slip_scale`] turns it into [`SlipScale::Absolute`] once per
    /// case, so every engine of the case uses one `v_ε`.
    Relative(f64),
}

/// `start_imperfection_rad` of `[simulate]` and `[sweep]` when it is not given (rad):
/// contacts 2.. of a start are rotated by it (physics.md §4.1), so rounding does not carry a
/// symmetric unstable state.
pub const DEFAULT_START_IMPERFECTION: f64 = 1e-6;

/// `[contact_law] friction_law` when it is not given in a file of
/// `schema_version = 1` (docs/config.md "Schema versions"): such files keep the numbers
/// they were written for.
pub const DEFAULT_FRICTION_LAW: &str = "tanh";

/// `[contact_law] friction_law` when it is not given in a file of `schema_version = 2`
/// ([`crate::SCHEMA_VERSION`]): the exact, set-valued limit (physics.md §3).
pub const DEFAULT_FRICTION_LAW_V2: &str = "coulomb";

/// The default `[contact_law] friction_law` of a file of schema version `version`
/// (a version the validator accepts, `1` or `2`).
pub fn default_friction_law(version: i64) -> &'static str {
    if version >= 2 {
        DEFAULT_FRICTION_LAW_V2
    } else {
        DEFAULT_FRICTION_LAW
    }
}

/// Which friction law, before `v_ε` is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionKind {
    /// Set-valued Coulomb friction (no `v_ε`): integrated by the event-driven stick–slip
    /// integrator.
    Coulomb,
    /// `tanh(v/v_ε)`.
    Tanh,
    /// `clamp(v/v_ε, −1, 1)`.
    LinearSaturated,
    /// Stribeck curve with its speed (m/s) and static-to-kinetic ratio.
    Stribeck {
        /// Stribeck speed (m/s).
        stribeck_speed: f64,
        /// Static over kinetic coefficient (≥ 1).
        static_to_kinetic: f64,
    },
    /// Elastic-plastic tangential spring capped at μN.
    ElasticPlastic {
        /// Break-away displacement (m).
        breakaway_displacement: f64,
    },
}

/// The validated contact law; [`ContactLawSpec::build`] makes the integrator's law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLawSpec {
    /// `k` (N/mⁿ); `None`: 100 × the largest displacement stiffness of the model.
    pub stiffness: Option<f64>,
    /// `n`.
    pub exponent: f64,
    /// Damping rule; `FixedAlpha` with `alpha = NaN` means "default α = 1/(C_min ω_p)".
    pub damping: Option<NormalDamping>,
    /// Friction law.
    pub friction: FrictionKind,
    /// `v_ε`: absolute once the case is validated ([`resolve_slip_scale`]); not read by
    /// [`FrictionKind::Coulomb`], which has none.
    pub slip_scale: SlipScale,
    /// For a relative `v_ε`: the fraction given and the model's contact speed scale
    /// `C_min ω_p` (m/s) it multiplies; `None` when `v_ε` was given in m/s.
    pub slip_scale_rule: Option<(f64, f64)>,
}

impl ContactLawSpec {
    /// The law at spin `Ω` (rad/s) for a contact of radius `R` (m), with the model
    /// defaults `default_stiffness` (N/mⁿ) and `default_alpha` (s/m).
    pub fn build(
        &self,
        spin: f64,
        radius: f64,
        default_stiffness: f64,
        default_alpha: f64,
    ) -> std::result::Result<ContactLaw, String> {
        let slip_scale = match self.slip_scale {
            SlipScale::Absolute(value) => value,
            SlipScale::Relative(fraction) => relative_slip_scale(fraction, spin, radius),
        };
        let friction = match self.friction {
            FrictionKind::Coulomb => FrictionLaw::Coulomb,
            FrictionKind::Tanh => FrictionLaw::Tanh { slip_scale },
            FrictionKind::LinearSaturated => FrictionLaw::LinearSaturated { slip_scale },
            FrictionKind::Stribeck {
                stribeck_speed,
                static_to_kinetic,
            } => FrictionLaw::Stribeck {
                slip_scale,
                stribeck_speed,
                static_to_kinetic,
            },
            FrictionKind::ElasticPlastic {
                breakaway_displacement,
            } => FrictionLaw::ElasticPlastic {
                breakaway_displacement,
            },
        };
        ContactLaw::new(
            NormalLaw {
                stiffness: self.stiffness.unwrap_or(default_stiffness),
                exponent: self.exponent,
                damping: self.damping.unwrap_or(NormalDamping::FixedAlpha {
                    alpha: default_alpha,
                }),
            },
            friction,
        )
        .map_err(|e| e.to_string())
    }
}

/// Initial condition of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialState {
    /// The backward rolling orbit at `W = Ω R/C` (rigid-contact solution, pressed in by
    /// the contact compliance).
    Rolling,
    /// At rest, every contact displaced along +x by `offset_fraction × C` (minimum-norm
    /// coordinates; needs no isotropy).
    Rest {
        /// Fraction of the clearance.
        offset_fraction: f64,
    },
}

/// Validated `[simulate]`. Its integrator, forcing and reduction settings also apply to
/// every speed of `rubsim sweep`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateSettings {
    /// Spin profile (rad/s); `None` when not given (`rubsim simulate` then refuses).
    pub spin: Option<SpinProfile>,
    /// Simulated time (s); `None`: `10/(ζ ω)` of the least-damped pinned mode.
    pub duration: Option<f64>,
    /// Analysed window at the end (s); `None`: 0.4 × duration.
    pub analysis_window: Option<f64>,
    /// Initial condition.
    pub initial_state: InitialState,
    /// Start imperfection ε (rad, >= 0): contacts 2.. of a rolling start are rotated by ε,
    /// those of a rest start displaced by `(1 + ε)` times (physics.md §4.1); 0 = symmetric.
    pub start_imperfection: f64,
    /// Integrator choice.
    pub method: Method,
    /// ρ∞ of [`Method::GeneralizedAlpha`] (0.8 unless given; read by no other method).
    pub spectral_radius: f64,
    /// Relative tolerance: `relative_tolerance`, or resolved from `accuracy`
    /// ([`crate::accuracy::resolve`]).
    pub relative_tolerance: f64,
    /// `accuracy` as given: the relative accuracy asked of the answers.
    pub accuracy: Option<f64>,
    /// How `relative_tolerance` was set, its numbers written out (recorded with the run).
    pub tolerance_rule: String,
    /// Absolute tolerance (m); `None`: `1e-2 × rtol × C_min`.
    pub absolute_tolerance: Option<f64>,
    /// Sample interval (s); `None`: 1/32 of the shortest period of interest.
    pub sample_interval: Option<f64>,
    /// Largest step (s).
    pub max_step: Option<f64>,
    /// Step budget of one integration; `None`: the integrator's default (2e7).
    pub max_steps: Option<usize>,
    /// Full model or modal reduction.
    pub reduction: Reduction,
    /// Gravity `[g_x, g_y]` (m/s²).
    pub gravity: [f64; 2],
    /// Unbalances.
    pub unbalances: Vec<Unbalance>,
    /// HDF5 decimation of the time histories.
    pub record_decimation: usize,
    /// Rotor stations (m) recorded in the time histories.
    pub record_stations: Vec<f64>,
}

/// `relative_tolerance` (in [1e-13, 1e-2]) and `accuracy` (in
/// [`crate::accuracy::ACCURACY_RANGE`]) checked, and the relative tolerance they resolve
/// to for `method` with the rule that set it ([`crate::accuracy::resolve`]).
fn tolerances(section: &str, method: Method, file: &SimulateFile) -> Result<(f64, String)> {
    let relative_tolerance = match file.relative_tolerance {
        Some(value) => Some(in_interval(
            &format!("{section}.relative_tolerance"),
            positive(&format!("{section}.relative_tolerance"), value)?,
            End::Closed(1e-13),
            End::Closed(1e-2),
        )?),
        None => None,
    };
    let (tightest, loosest) = crate::accuracy::ACCURACY_RANGE;
    let accuracy = match file.accuracy {
        Some(value) => Some(in_interval(
            &format!("{section}.accuracy"),
            value,
            End::Closed(tightest),
            End::Closed(loosest),
        )?),
        None => None,
    };
    Ok(crate::accuracy::resolve(
        method,
        relative_tolerance,
        accuracy,
    ))
}

/// Validates `[contact_law]` (absent: all defaults) of a file of schema version
/// `schema_version` (it sets the default friction law, [`default_friction_law`]).
pub fn contact_law(file: Option<&ContactLawFile>, schema_version: i64) -> Result<ContactLawSpec> {
    let default = ContactLawFile::default();
    let file = file.unwrap_or(&default);
    let section = "contact_law";
    let stiffness = match file.normal_stiffness_n_per_m {
        Some(value) => Some(positive(
            &format!("{section}.normal_stiffness_n_per_m"),
            value,
        )?),
        None => None,
    };
    let exponent_path = format!("{section}.normal_exponent");
    let exponent = in_interval(
        &exponent_path,
        file.normal_exponent.unwrap_or(1.0),
        End::Closed(1.0),
        End::Closed(3.0),
    )?;
    let restitution = |rule: &str| -> Result<(f64, f64)> {
        let path = format!("{section}.restitution");
        let e = file.restitution.ok_or_else(|| ConfigError::Invalid {
            path: section.into(),
            value: None,
            requirement: format!(
                "normal_damping = \"{rule}\" needs restitution and approach_speed_m_per_s"
            ),
        })?;
        let e = in_interval(&path, e, End::Open(0.0), End::Closed(1.0))?;
        let speed = file
            .approach_speed_m_per_s
            .ok_or_else(|| ConfigError::Invalid {
                path: section.into(),
                value: None,
                requirement: format!(
                    "normal_damping = \"{rule}\" needs restitution and approach_speed_m_per_s"
                ),
            })?;
        Ok((
            e,
            positive(&format!("{section}.approach_speed_m_per_s"), speed)?,
        ))
    };
    let damping = match file.normal_damping.as_deref() {
        None | Some("fixed-alpha") => match file.alpha_s_per_m {
            Some(alpha) => Some(NormalDamping::FixedAlpha { alpha: non_negative(&format!("{section}.alpha_s_per_m"), alpha)? }),
            None => None,
        },
        Some("none") => Some(NormalDamping::Undamped),
        Some("hunt-crossley") => {
            let (restitution, approach_speed) = restitution("hunt-crossley")?;
            Some(NormalDamping::HuntCrossley { restitution, approach_speed })
        }
        Some("lankarani-nikravesh") => {
            let (restitution, approach_speed) = restitution("lankarani-nikravesh")?;
            Some(NormalDamping::LankaraniNikravesh { restitution, approach_speed })
        }
        Some("flores") => {
            let (restitution, approach_speed) = restitution("flores")?;
            Some(NormalDamping::Flores { restitution, approach_speed })
        }
        Some(other) => {
            return Err(invalid(
                &format!("{section}.normal_damping"),
                format!("\"{other}\""),
                "must be one of \"none\", \"fixed-alpha\", \"hunt-crossley\", \"lankarani-nikravesh\", \"flores\"",
            ))
        }
    };
    let friction = match file
        .friction_law
        .as_deref()
        .unwrap_or(default_friction_law(schema_version)) {
        "tanh" => FrictionKind::Tanh,
        "coulomb" => {
            for (key, given) in keys_given!(file; slip_scale_m_per_s, slip_scale_relative) {
                if given {
                    return Err(structural(
                        &format!("{section}.{key}"),
                        if file.friction_law.is_some() {
                            "friction_law = \"coulomb\" is set-valued and has no slip scale v_ε: remove the key"
                        } else {
                            "friction_law = \"coulomb\" (the default at schema_version = 2) is set-valued and has no slip scale v_ε: remove the key, or set friction_law = \"tanh\" (the default at schema_version = 1) to keep a regularised law"
                        },
                    ));
                }
            }
            FrictionKind::Coulomb
        }
        "linear-saturated" => FrictionKind::LinearSaturated,
        "stribeck" => {
            let ratio_path = format!("{section}.static_to_kinetic");
            let ratio = at_least(&ratio_path, file.static_to_kinetic.unwrap_or(1.5), 1.0)?;
            FrictionKind::Stribeck {
                stribeck_speed: positive(
                    &format!("{section}.stribeck_speed_m_per_s"),
                    file.stribeck_speed_m_per_s
                        .ok_or_else(|| ConfigError::Invalid {
                            path: section.into(),
                            value: None,
                            requirement: "friction_law = \"stribeck\" needs stribeck_speed_m_per_s"
                                .into(),
                        })?,
                )?,
                static_to_kinetic: ratio,
            }
        }
        "elastic-plastic" => FrictionKind::ElasticPlastic {
            breakaway_displacement: positive(
                &format!("{section}.breakaway_displacement_m"),
                file.breakaway_displacement_m
                    .ok_or_else(|| ConfigError::Invalid {
                        path: section.into(),
                        value: None,
                        requirement:
                            "friction_law = \"elastic-plastic\" needs breakaway_displacement_m"
                                .into(),
                    })?,
            )?,
        },
        other => {
            return Err(invalid(
                &format!("{section}.friction_law"),
                format!("\"{other}\""),
                "must be one of \"tanh\", \"linear-saturated\", \"stribeck\", \"elastic-plastic\", \"coulomb\"",
            ))
        }
    };
    let slip_scale = match (file.slip_scale_m_per_s, file.slip_scale_relative) {
        (Some(_), Some(_)) => {
            return Err(ConfigError::Invalid {
                path: section.into(),
                value: None,
                requirement: "give slip_scale_m_per_s or slip_scale_relative, not both".into(),
            })
        }
        (Some(value), None) => {
            SlipScale::Absolute(positive(&format!("{section}.slip_scale_m_per_s"), value)?)
        }
        (None, Some(value)) => {
            let path = format!("{section}.slip_scale_relative");
            let value = positive(&path, value)?;
            if value > 0.1 {
                return Err(invalid(
                    &path,
                    value,
                    "must be <= 0.1 (physics.md §3 asks ≤ 1e-3 for comparisons)",
                ));
            }
            SlipScale::Relative(value)
        }
        (None, None) => SlipScale::Relative(1e-3),
    };
    Ok(ContactLawSpec {
        stiffness,
        exponent,
        damping,
        friction,
        slip_scale,
        slip_scale_rule: None,
    })
}

/// Resolves a relative `v_ε` of `case` to m/s, once per case (physics.md §3): `v_ε =
/// fraction × C_min ω_p`, with `C_min` the smallest clearance and `ω_p` the highest of the
/// lowest eight oscillatory pinned frequencies ([`ModelScales::contact_speed`]). The rule
/// reads the model only (rotor, stator, contacts, contact law), never the spin of a run,
/// a sweep's range or a drive, so a simulation, every sweep mode and `rubsim branches` of
/// one case integrate one contact law.
pub fn resolve_slip_scale(case: &mut crate::Case) -> Result<()> {
    if case.system.contacts().is_empty() {
        return Ok(());
    }
    if let SlipScale::Relative(fraction) = case.contact_law.slip_scale {
        let speed = model_scales(case)?.contact_speed();
        if !(speed.is_finite() && speed > 0.0) {
            return Err(invalid(
                "contact_law.slip_scale_relative",
                fraction,
                &format!(
                    "needs the model's contact speed scale C_min x omega_p > 0 (it is {speed} m/s): give slip_scale_m_per_s"
                ),
            ));
        }
        case.contact_law.slip_scale = SlipScale::Absolute(fraction * speed);
        case.contact_law.slip_scale_rule = Some((fraction, speed));
    }
    Ok(())
}

/// Largest fixed contact damping `α` (s/m) relative to the model's `1/(C_min ω_p)`, the
/// default: at the model's contact speed `C_min ω_p` the damping force is then at most
/// 1e6 × the elastic one. Above it the contact's damping rate swamps the model's time
/// scales by more than any integrator's step floor can follow (α = 1e308 collapsed BDF,
/// RODAS4 and DP5 at t = 0), as [`MAX_DAMPING_RATIO`] bounds the supports' damping.
pub const MAX_CONTACT_ALPHA_RATIO: f64 = 1e6;

/// Refuses a fixed `contact_law.alpha_s_per_m` above [`MAX_CONTACT_ALPHA_RATIO`] ×
/// `1/(C_min ω_p)`. Reads the model's scales only when an `α` is given.
pub fn check_contact_damping(case: &crate::Case) -> Result<()> {
    let Some(NormalDamping::FixedAlpha { alpha }) = case.contact_law.damping else {
        return Ok(());
    };
    if case.system.contacts().is_empty() || !alpha.is_finite() || alpha == 0.0 {
        return Ok(());
    }
    let speed = model_scales(case)?.contact_speed();
    if speed.is_finite() && speed > 0.0 && alpha * speed > MAX_CONTACT_ALPHA_RATIO {
        return Err(invalid(
            "contact_law.alpha_s_per_m",
            alpha,
            &format!(
                "must be <= {} / (C_min omega_p) = {} s/m (C_min omega_p = {} m/s, the \
                 model's contact speed scale; the default alpha is 1 / (C_min omega_p))",
                MAX_CONTACT_ALPHA_RATIO.shown(),
                (MAX_CONTACT_ALPHA_RATIO / speed).shown(),
                speed.shown()
            ),
        ));
    }
    Ok(())
}

impl ContactLawSpec {
    /// `v_ε` (m/s) once resolved; `None` for the elastic-plastic law (it has none) or a
    /// relative scale not yet resolved.
    pub fn slip_speed(&self) -> Option<f64> {
        match (self.friction, self.slip_scale) {
            (FrictionKind::ElasticPlastic { .. } | FrictionKind::Coulomb, _) => None,
            (_, SlipScale::Absolute(value)) => Some(value),
            (_, SlipScale::Relative(_)) => None,
        }
    }

    /// How `v_ε` was resolved, for output: `v_eps = … m/s` with its rule.
    pub fn slip_scale_description(&self) -> String {
        match (self.slip_speed(), self.slip_scale_rule) {
            (None, _) => "no v_eps (elastic-plastic or set-valued Coulomb friction)".to_string(),
            (Some(v), Some((fraction, speed))) => format!(
                "v_eps = {v:e} m/s = {fraction:e} x C_min omega_p ({speed:e} m/s), one value for every engine of the case"
            ),
            (Some(v), None) => format!("v_eps = {v:e} m/s (slip_scale_m_per_s)"),
        }
    }
}

/// Validates `[simulate]` (absent: `None`; `rubsim simulate` then asks for it).
pub fn simulate(file: Option<&SimulateFile>) -> Result<Option<SimulateSettings>> {
    let Some(file) = file else { return Ok(None) };
    let section = "simulate";
    let spin = match one_of_units(
        section,
        ("spin_rpm", file.spin_rpm, rub_model::rpm_to_rad_per_s),
        ("spin_rad_per_s", file.spin_rad_per_s, identity),
    )? {
        Some((path, value)) => Some(non_negative(&path, value)?),
        None => None,
    };
    let ramp_end = one_of_units(
        section,
        (
            "ramp_end_spin_rpm",
            file.ramp_end_spin_rpm,
            rub_model::rpm_to_rad_per_s,
        ),
        (
            "ramp_end_spin_rad_per_s",
            file.ramp_end_spin_rad_per_s,
            identity,
        ),
    )?;
    let spin_profile = match (spin, ramp_end, file.ramp_duration_s) {
        (None, None, None) => None,
        (Some(spin), None, None) => Some(SpinProfile::Constant { spin }),
        (Some(spin), Some((path, end)), Some(duration)) => Some(SpinProfile::Ramp {
            start_time: 0.0,
            end_time: positive(&format!("{section}.ramp_duration_s"), duration)?,
            start_spin: spin,
            end_spin: non_negative(&path, end)?,
        }),
        (None, Some(_), _) | (None, _, Some(_)) => {
            return Err(ConfigError::Invalid {
                path: section.into(),
                value: None,
                requirement: "a ramp starts from spin_rad_per_s or spin_rpm: give one".into(),
            })
        }
        (Some(_), _, _) => {
            return Err(ConfigError::Invalid {
                path: section.into(),
                value: None,
                requirement: "a ramp needs both ramp_end_spin_* and ramp_duration_s".into(),
            })
        }
    };
    let duration = match file.duration_s {
        Some(value) => {
            let path = format!("{section}.duration_s");
            let value = positive(&path, value)?;
            if value > MAX_DURATION_S {
                return Err(crate::rules::invalid(
                    &path,
                    value,
                    &format!(
                        "must be <= {MAX_DURATION_S:e} s (the integrators' step-size floor is \
                         1e-12 × duration, too coarse beyond this)"
                    ),
                ));
            }
            Some(value)
        }
        None => None,
    };
    let window_path = format!("{section}.analysis_window_s");
    let analysis_window = match file.analysis_window_s {
        Some(value) => {
            let value = positive(&window_path, value)?;
            if let Some(duration) = duration {
                if value > duration {
                    return Err(invalid(
                        &window_path,
                        value,
                        &format!("must be <= duration_s ({duration})"),
                    ));
                }
            }
            Some(value)
        }
        None => None,
    };
    let initial_state = match file.initial_state.as_deref() {
        None | Some("rolling") => InitialState::Rolling,
        Some("rest") => {
            let path = format!("{section}.initial_offset_fraction");
            let fraction = non_negative(&path, file.initial_offset_fraction.unwrap_or(0.5))?;
            let fraction = at_most(&path, fraction, 2.0)?;
            InitialState::Rest {
                offset_fraction: fraction,
            }
        }
        Some(other) => {
            return Err(invalid(
                &format!("{section}.initial_state"),
                format!("\"{other}\""),
                "must be \"rolling\" or \"rest\"",
            ))
        }
    };
    let method = match file.method.as_deref() {
        None | Some("automatic") => Method::Automatic,
        Some("explicit") => Method::DormandPrince,
        // The implicit path is RODAS4 (4th order, L-stable).
        Some("implicit") | Some("rodas4") => Method::Rodas,
        // Removed in 0.1 (superseded by RODAS4): say so rather than "unknown".
        Some("rosenbrock23") => {
            return Err(invalid(
                &format!("{section}.method"),
                "\"rosenbrock23\"",
                "Rosenbrock 2(3) was removed (superseded by RODAS4): use \"implicit\" (= \"rodas4\") or \"bdf\"",
            ))
        }
        // Variable-order BDF: the fastest on steady rolling orbits (whirl).
        Some("bdf") => Method::Bdf,
        // Second-order implicit with the contacts by the Woodbury identity.
        Some("generalized-alpha") => Method::GeneralizedAlpha,
        // Radau IIA order 5: L-stable at high order (lightly damped modes).
        Some("radau5") => Method::Radau,
        Some(other) => {
            return Err(invalid(
                &format!("{section}.method"),
                format!("\"{other}\""),
                "must be one of \"automatic\", \"explicit\", \"implicit\" (= \"rodas4\"), \"bdf\", \"radau5\", \"generalized-alpha\"",
            ))
        }
    };
    let spectral_radius = match file.spectral_radius {
        None => rub_dynamics::IntegratorOptions::default().spectral_radius,
        Some(_) if method != Method::GeneralizedAlpha => {
            return Err(structural(
                &format!("{section}.spectral_radius"),
                "is read only by method = \"generalized-alpha\"",
            ))
        }
        Some(value) => in_interval(
            &format!("{section}.spectral_radius"),
            value,
            End::Closed(0.0),
            End::Closed(1.0),
        )?,
    };
    let (relative_tolerance, tolerance_rule) = tolerances(section, method, file)?;
    let optional_positive = |key: &str, value: Option<f64>| -> Result<Option<f64>> {
        match value {
            Some(v) => Ok(Some(positive(&format!("{section}.{key}"), v)?)),
            None => Ok(None),
        }
    };
    let mut unbalances = Vec::with_capacity(file.unbalance.len());
    for (idx, unbalance) in file.unbalance.iter().enumerate() {
        let path = format!("{section}.unbalance[{idx}]");
        unbalances.push(Unbalance {
            station: finite(&format!("{path}.station_m"), unbalance.station_m)?,
            mass_eccentricity: non_negative(
                &format!("{path}.mass_eccentricity_kg_m"),
                unbalance.mass_eccentricity_kg_m,
            )?,
            phase: finite(
                &format!("{path}.phase_deg"),
                unbalance.phase_deg.unwrap_or(0.0),
            )?
            .to_radians(),
        });
    }
    let sample_interval = optional_positive("sample_interval_s", file.sample_interval_s)?;
    // With the duration and interval given, the window is checked at load (the same check
    // runs again in `SimulateSettings::sampling` once the model's defaults are known).
    if let (Some(duration), Some(interval)) = (duration, sample_interval) {
        let interval = interval.max(duration / MAX_SAMPLES);
        check_analysis_window(
            analysis_window.is_some(),
            analysis_window.unwrap_or(DEFAULT_WINDOW_FRACTION * duration),
            interval,
        )?;
    }
    Ok(Some(SimulateSettings {
        spin: spin_profile,
        duration,
        analysis_window,
        initial_state,
        start_imperfection: non_negative(
            &format!("{section}.start_imperfection_rad"),
            file.start_imperfection_rad
                .unwrap_or(DEFAULT_START_IMPERFECTION),
        )?,
        method,
        spectral_radius,
        relative_tolerance,
        accuracy: file.accuracy,
        tolerance_rule,
        absolute_tolerance: optional_positive("absolute_tolerance_m", file.absolute_tolerance_m)?,
        sample_interval,
        max_step: optional_positive("max_step_s", file.max_step_s)?,
        max_steps: match file.max_steps {
            Some(value) => {
                let path = format!("{section}.max_steps");
                if !(value.is_finite() && value >= 1.0 && value.fract() == 0.0 && value <= 1e12) {
                    return Err(invalid(&path, value, "must be a whole number in [1, 1e12]"));
                }
                Some(value as usize)
            }
            None => None,
        },
        reduction: match optional_positive(
            "reduction_cutoff_rad_per_s",
            file.reduction_cutoff_rad_per_s,
        )? {
            Some(cutoff) => Reduction::Modal {
                cutoff,
                basis: reduction_basis(
                    section,
                    file.reduction_basis.as_deref(),
                    file.reduction_static_order,
                )?,
            },
            None if file.reduction_basis.is_some() || file.reduction_static_order.is_some() => {
                return Err(structural(
                    &format!(
                        "{section}.{}",
                        if file.reduction_basis.is_some() {
                            "reduction_basis"
                        } else {
                            "reduction_static_order"
                        }
                    ),
                    "is given without reduction_cutoff_rad_per_s (the full model has no basis to choose)",
                ))
            }
            None => Reduction::Full,
        },
        gravity: [
            finite(
                &format!("{section}.gravity_x_m_per_s2"),
                file.gravity_x_m_per_s2.unwrap_or(0.0),
            )?,
            finite(
                &format!("{section}.gravity_y_m_per_s2"),
                file.gravity_y_m_per_s2.unwrap_or(0.0),
            )?,
        ],
        unbalances,
        record_stations: file
            .record_stations_m
            .iter()
            .enumerate()
            .map(|(idx, v)| finite(&format!("{section}.record_stations_m[{idx}]"), *v))
            .collect::<Result<Vec<_>>>()?,
        record_decimation: integer_or(&format!("{section}.record_decimation"), file.record_decimation, 1, 1..=1_000_000)?,
    }))
}

/// The modal-reduction basis of `section`: `reduction_basis` `"static-corrected"`
/// (default) or `"truncated"`, and `reduction_static_order` (1–4, default 1; only with
/// `"static-corrected"`).
pub(crate) fn reduction_basis(
    section: &str,
    basis: Option<&str>,
    order: Option<i64>,
) -> Result<ReductionBasis> {
    let order_path = format!("{section}.reduction_static_order");
    match basis {
        None | Some("static-corrected") => Ok(ReductionBasis::StaticCorrected {
            order: integer_or(&order_path, order, 1, 1..=rub_model::MAX_STATIC_ORDER as i64)?,
        }),
        Some("truncated") if order.is_some() => Err(structural(
            &order_path,
            "is given with reduction_basis = \"truncated\" (a truncated basis has no static vectors)",
        )),
        Some("truncated") => Ok(ReductionBasis::Truncated),
        Some(other) => Err(invalid(
            &format!("{section}.reduction_basis"),
            format!("\"{other}\""),
            "must be \"static-corrected\" or \"truncated\"",
        )),
    }
}

/// Most samples `rubsim simulate` stores: a finer `sample_interval_s` (given or default)
/// is raised to `duration_s / MAX_SAMPLES`, with a warning (docs/config.md).
pub const MAX_SAMPLES: f64 = 2.0e6;

/// Most bytes the stored samples of one `rubsim simulate` run may take (2 GB).
pub const MAX_SAMPLE_BYTES: f64 = 2.0e9;

/// Default analysis window as a fraction of the duration.
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.4;

/// The analysed window at `interval` holds at least
/// [`rub_dynamics::analysis::MIN_WINDOW_SAMPLES`]; `given` says whether
/// `analysis_window_s` was given (else the key is `duration_s`, whose 0.4 sets it).
fn check_analysis_window(given: bool, window: f64, interval: f64) -> Result<()> {
    let required = rub_dynamics::analysis::MIN_WINDOW_SAMPLES;
    let samples = (window / interval).floor() + 1.0;
    if samples < required as f64 {
        let (path, value, what) = if given {
            ("simulate.analysis_window_s", window, String::new())
        } else {
            (
                "simulate.duration_s",
                window / DEFAULT_WINDOW_FRACTION,
                format!(
                    "sets the analysis window to 0.4 x duration = {} s, which ",
                    window.shown()
                ),
            )
        };
        return Err(invalid(
            path,
            value,
            &format!(
                "{what}holds {samples} samples at sample_interval_s = {} s; at least {required} \
                 are needed (lengthen the window or lower sample_interval_s)",
                interval.shown()
            ),
        ));
    }
    Ok(())
}

/// The sample interval `rubsim simulate` uses, and why it differs from the one asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampling {
    /// Interval used (s).
    pub interval: f64,
    /// Interval asked for (s): `sample_interval_s`, or the model default.
    pub requested: f64,
    /// Set when `requested` was raised to `duration / MAX_SAMPLES`: the text of the warning.
    pub warning: Option<String>,
}

impl SimulateSettings {
    /// Resolves the sample interval of a run of `duration` (s) analysed over its last
    /// `window` (s), `default_interval` (s) standing in for an absent `sample_interval_s`;
    /// `bytes_per_sample` is what the recorder stores per sample. Raises the interval to
    /// `duration / MAX_SAMPLES` (with a warning); refuses a window holding too few
    /// samples and a run storing more than [`MAX_SAMPLE_BYTES`].
    pub fn sampling(
        &self,
        duration: f64,
        window: f64,
        default_interval: f64,
        bytes_per_sample: usize,
    ) -> Result<Sampling> {
        let requested = self.sample_interval.unwrap_or(default_interval);
        let floor = duration / MAX_SAMPLES;
        let (interval, warning) = if requested < floor {
            let origin = if self.sample_interval.is_some() {
                "simulate.sample_interval_s"
            } else {
                "the default sample interval"
            };
            (
                floor,
                Some(format!(
                    "{origin} = {} s raised to duration_s / 2e6 = {} s: at most 2e6 samples are stored",
                    requested.shown(),
                    floor.shown()
                )),
            )
        } else {
            (requested, None)
        };
        check_analysis_window(self.analysis_window.is_some(), window, interval)?;
        let samples = (duration / interval).floor() + 1.0;
        let bytes = samples * bytes_per_sample as f64;
        if bytes > MAX_SAMPLE_BYTES {
            return Err(structural(
                "simulate",
                format!(
                    "would store {samples} samples x {bytes_per_sample} bytes = {} GB, more than \
                     the 2 GB limit: raise sample_interval_s, shorten duration_s or record fewer \
                     stations",
                    (bytes / 1e9).shown()
                ),
            ));
        }
        Ok(Sampling {
            interval,
            requested,
            warning,
        })
    }
}

/// Scales of a case that the model-dependent defaults are built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelScales {
    /// Largest displacement stiffness on the diagonal of the coupled model (N/m).
    pub largest_stiffness: f64,
    /// Highest damped frequency among the 8 lowest oscillatory pinned modes (rad/s).
    pub highest_pinned: f64,
    /// `(ζ, |λ|)` of the least-damped pinned mode (smallest `ζ|λ|`).
    pub slowest_pinned: (f64, f64),
    /// Smallest clearance (m).
    pub min_clearance: f64,
    /// Largest `R/C`.
    pub max_radius_to_clearance: f64,
}

impl ModelScales {
    /// Default contact stiffness: `100 ×` the largest stiffness (physics.md §3).
    pub fn contact_stiffness(&self) -> f64 {
        100.0 * self.largest_stiffness.max(f64::MIN_POSITIVE)
    }
    /// Default fixed α: `1/(C_min ω_p)` (s/m), so `χ δ̇ ~ 1` at the orbit's speed scale.
    pub fn alpha(&self) -> f64 {
        1.0 / (self.min_clearance * self.highest_pinned)
    }
    /// The model's contact speed scale `C_min ω_p` (m/s): the surface speed of an orbit of
    /// radius `C_min` precessing at the highest pinned frequency, the whip's slip scale and
    /// the rolling speed `ΩR` at the upper whirl edge `W_1 ≈ ω_p` (physics.md §3); a
    /// relative `v_ε` is a fraction of it.
    pub fn contact_speed(&self) -> f64 {
        self.min_clearance * self.highest_pinned
    }
    /// The decay time `1/(ζ ω)` of the least-damped pinned mode (s).
    pub fn decay_time(&self) -> f64 {
        1.0 / (self.slowest_pinned.0 * self.slowest_pinned.1)
    }
    /// Default sample interval at spins up to `spin` (rad/s): 1/32 of the shortest period
    /// of the pinned modes and of rolling `ΩR/C`.
    pub fn sample_interval(&self, spin: f64) -> f64 {
        let fastest = self.highest_pinned.max(spin * self.max_radius_to_clearance);
        2.0 * std::f64::consts::PI / (32.0 * fastest)
    }
}

/// A table with a spring–damper's damping keys: a support or a coupling.
trait DamperFile {
    /// `damping_n_s_per_m`, `damping_x_n_s_per_m` and `damping_y_n_s_per_m` (N·s/m).
    fn dampings(&self) -> [Option<f64>; 3];
}

impl DamperFile for SupportFile {
    fn dampings(&self) -> [Option<f64>; 3] {
        [
            self.damping_n_s_per_m,
            self.damping_x_n_s_per_m,
            self.damping_y_n_s_per_m,
        ]
    }
}

impl DamperFile for CouplingFile {
    fn dampings(&self) -> [Option<f64>; 3] {
        [
            self.damping_n_s_per_m,
            self.damping_x_n_s_per_m,
            self.damping_y_n_s_per_m,
        ]
    }
}

/// The isotropic, x and y dampings (N·s/m) of the support or coupling `file` at `path`,
/// each with its key path.
fn dampings(path: &str, file: &impl DamperFile) -> [(String, Option<f64>); 3] {
    let keys = [
        "damping_n_s_per_m",
        "damping_x_n_s_per_m",
        "damping_y_n_s_per_m",
    ];
    let values = file.dampings();
    [0, 1, 2].map(|k| (format!("{path}.{}", keys[k]), values[k]))
}

/// Lateral scales of a system that the value ranges of [`check_value_ranges`] are
/// relative to: the largest displacement stiffness `K_s` (N/m) and mass `M_s` (kg) on the
/// diagonals of the coupled model.
fn lateral_scales(system: &rub_model::System) -> (f64, f64) {
    let coupled = system.coupled();
    let mut stiffness = 0.0_f64;
    let mut mass = 0.0_f64;
    for (idx, kind) in coupled.dof_kinds.iter().enumerate() {
        if *kind == rub_model::DofKind::Displacement {
            stiffness = stiffness
                .max(coupled.stiffness[0][(idx, idx)])
                .max(coupled.stiffness[1][(idx, idx)]);
            mass = mass.max(coupled.mass[(idx, idx)]);
        }
    }
    (stiffness, mass)
}

/// Contact stiffness range relative to the model's lateral stiffness scale `K_s`: the
/// stiffness at one clearance of penetration, `n k C_min^{n−1}` (N/m), must lie in
/// `[1e-6, 1e12] × K_s`. Below it the contact is a cobweb a rotor passes through
/// (penetrations of 1e6 clearances); above it the contact's frequency is 1e6 × the
/// model's, and every integrator's step collapses. The default is 100 × `K_s`.
pub const CONTACT_STIFFNESS_RANGE: (f64, f64) = (1e-6, 1e12);

/// Largest support or coupling damping relative to the model's damping scale
/// `2 √(K_s M_s)` (critical damping of its stiffest and heaviest coordinate): a damping
/// ratio of 1e6 there. Above it the damping terms swamp the mass and stiffness terms in
/// the state matrix by more than double precision can resolve (1e308 overflows it).
pub const MAX_DAMPING_RATIO: f64 = 1e6;

/// Refuses values that break an engine though each is finite and of the right sign:
/// a contact stiffness outside [`CONTACT_STIFFNESS_RANGE`], a support or coupling
/// damping above [`MAX_DAMPING_RATIO`], a largest step too short for the step budget
/// ([`check_max_step`]). Called by `validate` on the built system.
pub(crate) fn check_value_ranges(
    file: &crate::schema::ConfigFile,
    system: &rub_model::System,
    law: &ContactLawSpec,
    simulate: Option<&SimulateSettings>,
) -> Result<()> {
    let (stiffness_scale, mass_scale) = lateral_scales(system);
    if let Some(stiffness) = law.stiffness {
        let clearance = system
            .contacts()
            .iter()
            .map(|c| c.clearance)
            .fold(f64::INFINITY, f64::min);
        let linear = law.exponent * stiffness * clearance.powf(law.exponent - 1.0);
        let (low, high) = CONTACT_STIFFNESS_RANGE;
        if stiffness_scale > 0.0
            && clearance.is_finite()
            && !(linear >= low * stiffness_scale && linear <= high * stiffness_scale)
        {
            let at_clearance = if law.exponent == 1.0 {
                String::new()
            } else {
                format!(
                    " (n k C_min^(n-1) = {} N/m at C_min = {} m)",
                    linear.shown(),
                    clearance.shown()
                )
            };
            return Err(invalid(
                "contact_law.normal_stiffness_n_per_m",
                stiffness,
                &format!(
                    "must give a contact stiffness{at_clearance} within [{}, {}] x the model's \
                     largest lateral stiffness ({} N/m), i.e. [{}, {}] N/m",
                    low.shown(),
                    high.shown(),
                    stiffness_scale.shown(),
                    (low * stiffness_scale).shown(),
                    (high * stiffness_scale).shown()
                ),
            ));
        }
    }
    let damping_scale = 2.0 * (stiffness_scale * mass_scale).sqrt();
    if damping_scale > 0.0 {
        let limit = MAX_DAMPING_RATIO * damping_scale;
        let mut dampers: Vec<(String, Option<f64>)> = Vec::new();
        for (name, body) in [("rotor", &file.rotor), ("stator", &file.stator)] {
            for (idx, support) in body.supports.iter().enumerate() {
                dampers.extend(dampings(&format!("{name}.supports[{idx}]"), support));
            }
        }
        for (idx, coupling) in file.couplings.iter().enumerate() {
            dampers.extend(dampings(&format!("couplings[{idx}]"), coupling));
        }
        for (path, value) in dampers {
            if let Some(value) = value.filter(|v| *v > limit) {
                return Err(invalid(
                    &path,
                    value,
                    &format!(
                        "must be <= {} x the model's damping scale 2 sqrt(K_s M_s) = {} N.s/m \
                         (K_s = {} N/m, M_s = {} kg: its largest lateral stiffness and mass), \
                         i.e. <= {} N.s/m",
                        MAX_DAMPING_RATIO.shown(),
                        damping_scale.shown(),
                        stiffness_scale.shown(),
                        mass_scale.shown(),
                        limit.shown()
                    ),
                ));
            }
        }
    }
    if let Some(settings) = simulate {
        if let (Some(max_step), Some(duration)) = (settings.max_step, settings.duration) {
            let budget = settings
                .max_steps
                .unwrap_or(rub_dynamics::IntegratorOptions::default().max_steps);
            check_max_step(
                "simulate.max_step_s",
                max_step,
                ("simulate.duration_s", duration),
                budget,
            )?;
        }
        if let (Some(profile), Some(duration)) = (&settings.spin, settings.duration) {
            let budget = settings
                .max_steps
                .unwrap_or(rub_dynamics::IntegratorOptions::default().max_steps);
            let (path, spin) = match *profile {
                rub_dynamics::SpinProfile::Constant { spin } => ("simulate.spin_rad_per_s", spin),
                rub_dynamics::SpinProfile::Ramp {
                    start_spin,
                    end_spin,
                    ..
                } if end_spin > start_spin => ("simulate.ramp_end_spin_rad_per_s", end_spin),
                rub_dynamics::SpinProfile::Ramp { start_spin, .. } => {
                    ("simulate.spin_rad_per_s", start_spin)
                }
            };
            check_spin_span(
                path,
                spin,
                system,
                ("simulate.duration_s", duration),
                budget,
            )?;
        }
    }
    Ok(())
}

/// `|Ω| max_j(R_j/C_j) span <= 2π max_steps`: the rolling whirl a contact can reach
/// precesses at `Ω R_j/C_j` (physics.md §1), so a span makes that many orbits over 2π;
/// a run with fewer steps in its budget than orbits cannot follow the motion (each
/// integrator needs several steps per orbit, so this is a floor the run must clear, not
/// a promise that it finishes). A spin given as rpm is checked in rad/s under the same
/// key's rule.
pub fn check_spin_span(
    path: &str,
    spin: f64,
    system: &rub_model::System,
    (span_name, span): (&str, f64),
    max_steps: usize,
) -> Result<()> {
    let ratio = system
        .contacts()
        .iter()
        .map(|c| c.radius / c.clearance)
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max);
    let limit = 2.0 * std::f64::consts::PI * max_steps as f64 / (ratio * span);
    if ratio > 0.0 && span > 0.0 && spin.abs() > limit {
        return Err(invalid(
            path,
            spin,
            &format!(
                "must be <= 2 pi max_steps / (max R/C x {span_name}) = 2 pi x {} / ({} x {} s) \
                 = {} rad/s: the rolling whirl at Omega R/C would make more orbits than the \
                 step budget has steps",
                (max_steps as f64).shown(),
                ratio.shown(),
                span.shown(),
                limit.shown()
            ),
        ));
    }
    Ok(())
}

/// `max_step ≥ span / max_steps`: a largest step shorter than that cannot reach the end
/// of a span (s) within the step budget, which every method of a run shares; the floor
/// the integrators allow a step (`1e-12 × span`) is below it, since `max_steps ≤ 1e12`.
pub fn check_max_step(
    path: &str,
    max_step: f64,
    (span_name, span): (&str, f64),
    max_steps: usize,
) -> Result<()> {
    let floor = span / max_steps as f64;
    if max_step < floor {
        return Err(invalid(
            path,
            max_step,
            &format!(
                "must be >= {span_name} / max_steps = {} s / {} = {} s: shorter steps cannot \
                 reach the end within the step budget",
                span.shown(),
                (max_steps as f64).shown(),
                floor.shown()
            ),
        ));
    }
    Ok(())
}

/// Computes the [`ModelScales`] of a case.
pub fn model_scales(case: &crate::Case) -> Result<ModelScales> {
    let coupled = case.system.coupled();
    let modes = match coupled.complex_form() {
        Ok(form) => rub_model::complex_modes(&form.pinned(), 0.0),
        Err(_) => rub_model::real_modes(&coupled.real_form().pinned(), 0.0),
    }
    .map_err(|e| ConfigError::Invalid {
        path: "config".into(),
        value: None,
        requirement: format!("pinned modes: {e}"),
    })?;
    let oscillatory: Vec<_> = modes
        .iter()
        .filter(|m| m.direction != rub_model::WhirlDirection::NonOscillatory)
        .collect();
    let highest = oscillatory
        .iter()
        .take(8)
        .fold(0.0_f64, |acc, m| acc.max(m.damped_frequency()))
        .max(1e-12);
    let slowest = oscillatory
        .iter()
        .map(|m| (m.damping_ratio.max(1e-6), m.eigenvalue.norm()))
        .fold((1.0, highest), |acc, (zeta, omega)| {
            if zeta * omega < acc.0 * acc.1 {
                (zeta, omega)
            } else {
                acc
            }
        });
    let largest_stiffness = coupled
        .dof_kinds
        .iter()
        .enumerate()
        .filter(|(_, kind)| **kind == rub_model::DofKind::Displacement)
        .map(|(idx, _)| coupled.stiffness[0][(idx, idx)].max(coupled.stiffness[1][(idx, idx)]))
        .fold(0.0_f64, f64::max);
    let contacts = case.system.contacts();
    Ok(ModelScales {
        largest_stiffness,
        highest_pinned: highest,
        slowest_pinned: slowest,
        min_clearance: contacts
            .iter()
            .map(|c| c.clearance)
            .fold(f64::INFINITY, f64::min),
        max_radius_to_clearance: contacts
            .iter()
            .map(|c| c.radius_to_clearance())
            .fold(0.0_f64, f64::max),
    })
}

#[cfg(test)]
mod tests {
    use crate::{parse_case, ConfigError, DEFAULT_CASE};

    /// The default case with `schema_version = version` and without its explicit
    /// `friction_law`, `slip_scale_m_per_s` and `simulate.method = "bdf"` lines (Coulomb
    /// friction takes the automatic method only).
    fn default_case_at(version: i64) -> String {
        DEFAULT_CASE
            .lines()
            .filter(|line| {
                !line.starts_with("friction_law")
                    && !line.starts_with("slip_scale")
                    && !line.starts_with("method")
            })
            .map(|line| {
                if line.starts_with("schema_version") {
                    format!("schema_version = {version}")
                } else {
                    line.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn the_default_friction_law_follows_the_schema_version() {
        let old = parse_case(&default_case_at(1)).unwrap();
        assert_eq!(old.contact_law.friction, super::FrictionKind::Tanh);
        let new = parse_case(&default_case_at(2)).unwrap();
        assert_eq!(new.contact_law.friction, super::FrictionKind::Coulomb);
        // The resolved config writes the default out, so re-reading it gives the same law.
        assert!(crate::resolved_toml(&new).contains("friction_law = \"coulomb\""));
        assert!(crate::resolved_toml(&old).contains("friction_law = \"tanh\""));
    }

    #[test]
    fn a_slip_scale_under_the_coulomb_default_names_both_defaults() {
        let text = default_case_at(2).replace(
            "[contact_law]",
            "[contact_law]\nslip_scale_m_per_s = 9.0e-4",
        );
        match parse_case(&text) {
            Err(ConfigError::Invalid {
                path, requirement, ..
            }) => {
                assert_eq!(path, "contact_law.slip_scale_m_per_s");
                assert!(requirement.contains("the default at schema_version = 2"));
                assert!(requirement.contains("friction_law = \"tanh\""));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_coulomb_default_with_a_fixed_method_is_refused_at_the_method() {
        let text = DEFAULT_CASE
            .lines()
            .filter(|line| !line.starts_with("friction_law") && !line.starts_with("slip_scale"))
            .map(|line| line.replace("schema_version = 1", "schema_version = 2"))
            .collect::<Vec<_>>()
            .join("\n");
        let message = parse_case(&text).unwrap_err().to_string();
        assert!(
            message.starts_with("simulate.method") && message.contains("\"coulomb\""),
            "{message}"
        );
    }

    #[test]
    fn an_unknown_schema_version_is_refused_with_both_defaults() {
        let message = parse_case(&default_case_at(3)).unwrap_err().to_string();
        assert!(
            message.contains("schema_version = 3")
                && message.contains("\"tanh\" at 1")
                && message.contains("\"coulomb\" at 2"),
            "{message}"
        );
    }
}
