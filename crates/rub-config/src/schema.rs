//! Serde mirror of the TOML file: every key the file may hold, with its unit in
//! its name, and nothing else (`deny_unknown_fields`). No validation happens
//! here; see [`crate::validate`]. These structs are not used outside this crate.
//! Every optional key is left out of the serialised file when absent
//! (`skip_serializing_none` on each struct).

use serde::{Deserialize, Serialize};
use serde_with::skip_serializing_none;

/// The whole file.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// Must equal [`crate::SCHEMA_VERSION`].
    pub schema_version: i64,
    /// Short case name, used in output.
    pub name: String,
    /// Free text: what the case is and where its numbers come from.
    #[serde(default)]
    pub description: String,
    /// "si" (default) or "nondimensional": how the figures label the case's numbers.
    #[serde(default)]
    pub units: Option<String>,
    /// The spinning body.
    pub rotor: BodyFile,
    /// The stationary body.
    pub stator: BodyFile,
    /// Supports between a rotor station and a stator station.
    #[serde(default)]
    pub couplings: Vec<CouplingFile>,
    /// Where the rotor can touch the stator.
    pub contacts: Vec<ContactFile>,
    /// Settings of `rubsim modes`.
    #[serde(default)]
    pub modes: Option<ModesFile>,
    /// Settings of `rubsim regions`.
    #[serde(default)]
    pub regions: Option<RegionsFile>,
    /// Contact law of the time integrator.
    #[serde(default)]
    pub contact_law: Option<ContactLawFile>,
    /// Settings of `rubsim simulate`.
    #[serde(default)]
    pub simulate: Option<SimulateFile>,
    /// Settings of `rubsim sweep`.
    #[serde(default)]
    pub sweep: Option<SweepFile>,
    /// The spin: prescribed (default) or a free state driven by torques.
    #[serde(default)]
    pub spin: Option<SpinFile>,
}

/// `[spin]`: prescribed (the `[simulate]` spin or ramp) or free (physics.md §6).
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpinFile {
    /// "prescribed" (default) or "free".
    pub mode: Option<String>,
    /// Polar inertia about the spin axis (kg·m²); default: the rotor model's.
    pub polar_inertia_kg_m2: Option<f64>,
    /// Viscous bearing drag `c_b` (N·m·s/rad): torque `−c_b Ω`.
    pub bearing_drag_n_m_s_per_rad: Option<f64>,
    /// "none" (default), "constant", "motor", "anemometer".
    pub drive: Option<String>,
    /// Constant drive torque (N·m).
    pub drive_torque_n_m: Option<f64>,
    /// Motor stall torque (N·m).
    pub stall_torque_n_m: Option<f64>,
    /// Motor no-load speed (rad/s).
    pub no_load_speed_rad_per_s: Option<f64>,
    /// Motor no-load speed (rpm).
    pub no_load_speed_rpm: Option<f64>,
    /// The drive is removed at this time (s): a coast-down after it.
    pub drive_end_time_s: Option<f64>,
    /// Regime track of the transient: windows of this length (s), with the jump speeds.
    pub track_window_s: Option<f64>,
    /// Cup-anemometer aerodynamic drive.
    pub anemometer: Option<AnemometerFile>,
}

/// `[spin.anemometer]`: the drag-difference cup model (physics.md §6).
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AnemometerFile {
    /// Wind speed `V` (m/s).
    pub wind_speed_m_per_s: f64,
    /// Frontal area of one cup (m²).
    pub cup_area_m2: f64,
    /// Arm radius, axis to cup centre (m).
    pub arm_radius_m: f64,
    /// Number of cups (default 3).
    pub cups: Option<i64>,
    /// Air density (kg/m³, default 1.2).
    pub air_density_kg_m3: Option<f64>,
    /// Drag coefficient of the concave face (default 1.42).
    pub drag_coefficient_concave: Option<f64>,
    /// Drag coefficient of the convex face (default 0.38).
    pub drag_coefficient_convex: Option<f64>,
}

/// One body: exactly one of `point_mass`, `rigid_body`, `shaft`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    /// A particle (Jeffcott rotor, particle stator).
    pub point_mass: Option<PointMassFile>,
    /// A rigid body with tilt.
    pub rigid_body: Option<RigidBodyFile>,
    /// A beam-element shaft or casing.
    pub shaft: Option<ShaftFile>,
    /// Disks on a shaft, or added masses on a rigid body.
    #[serde(default)]
    pub disks: Vec<DiskFile>,
    /// Supports to ground.
    #[serde(default)]
    pub supports: Vec<SupportFile>,
}

/// `[*.point_mass]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassFile {
    /// Mass (kg).
    pub mass_kg: f64,
}

/// `[*.rigid_body]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodyFile {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Transverse inertia about the CG (kg·m²).
    pub transverse_inertia_kg_m2: f64,
    /// Polar inertia (kg·m²); rotor only.
    pub polar_inertia_kg_m2: Option<f64>,
    /// Axial station of the CG (m).
    pub cg_station_m: f64,
}

/// `[*.shaft]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftFile {
    /// "timoshenko" (default), "rayleigh" or "euler-bernoulli".
    pub theory: Option<String>,
    /// Station of the first node (m), default 0.
    pub start_station_m: Option<f64>,
    /// Material of every segment.
    pub material: MaterialFile,
    /// Segments, end to end.
    pub segments: Vec<SegmentFile>,
    /// Rayleigh damping `C += α M + β K`: α (1/s).
    pub rayleigh_alpha_per_s: Option<f64>,
    /// Rayleigh damping: β (s).
    pub rayleigh_beta_s: Option<f64>,
    /// `true`: the Rayleigh damping's `α M` takes the mass of the shaft and its disks
    /// (ROSS 3's rotor-level damping); default `false`, the bare shaft's.
    #[serde(default)]
    pub rayleigh_includes_disks: Option<bool>,
}

/// `[*.shaft.material]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Shear modulus (Pa); give this or `poisson_ratio`.
    pub shear_modulus_pa: Option<f64>,
    /// Poisson's ratio; give this or `shear_modulus_pa`.
    pub poisson_ratio: Option<f64>,
    /// Density (kg/m³).
    pub density_kg_m3: f64,
}

/// `[[*.shaft.segments]]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentFile {
    /// Length (m).
    pub length_m: f64,
    /// Outer diameter (m).
    pub outer_diameter_m: f64,
    /// Inner diameter (m), default 0.
    pub inner_diameter_m: Option<f64>,
    /// Number of equal elements, default 1.
    pub elements: Option<i64>,
    /// This segment's material; default: the shaft's `[*.shaft.material]`.
    #[serde(default)]
    pub material: Option<MaterialFile>,
    /// Layers on this segment (sleeves, a second section): each a beam of its own
    /// section and material on the segment's nodes, its matrices added to the
    /// segment's (`[[*.shaft.segments.layers]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub layers: Vec<LayerFile>,
}

/// `[[*.shaft.segments.layers]]`: a layer of a segment, meshed like it.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LayerFile {
    /// Outer diameter (m).
    pub outer_diameter_m: f64,
    /// Inner diameter (m), default 0.
    pub inner_diameter_m: Option<f64>,
    /// The layer's material; default: the segment's.
    #[serde(default)]
    pub material: Option<MaterialFile>,
}

/// `[[*.disks]]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DiskFile {
    /// Station (m).
    pub station_m: f64,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Diametral inertia (kg·m²), default 0.
    pub diametral_inertia_kg_m2: Option<f64>,
    /// Polar inertia (kg·m²), default 0.
    pub polar_inertia_kg_m2: Option<f64>,
}

/// `[[*.supports]]` and the spring of `[[couplings]]`: isotropic values, or per axis.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SupportFile {
    /// Station (m); supports to ground only.
    pub station_m: Option<f64>,
    /// Isotropic stiffness (N/m).
    pub stiffness_n_per_m: Option<f64>,
    /// x stiffness (N/m), anisotropic form.
    pub stiffness_x_n_per_m: Option<f64>,
    /// y stiffness (N/m), anisotropic form.
    pub stiffness_y_n_per_m: Option<f64>,
    /// Isotropic damping (N·s/m).
    pub damping_n_s_per_m: Option<f64>,
    /// x damping (N·s/m).
    pub damping_x_n_s_per_m: Option<f64>,
    /// y damping (N·s/m).
    pub damping_y_n_s_per_m: Option<f64>,
    /// Cross-coupled stiffness `k_xy` (N/m): x force per unit y displacement, any sign;
    /// supports to ground only.
    #[serde(default)]
    pub stiffness_xy_n_per_m: Option<f64>,
    /// Cross-coupled stiffness `k_yx` (N/m): y force per unit x displacement.
    #[serde(default)]
    pub stiffness_yx_n_per_m: Option<f64>,
    /// Cross-coupled damping `c_xy` (N·s/m).
    #[serde(default)]
    pub damping_xy_n_s_per_m: Option<f64>,
    /// Cross-coupled damping `c_yx` (N·s/m).
    #[serde(default)]
    pub damping_yx_n_s_per_m: Option<f64>,
}

/// `[[couplings]]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingFile {
    /// Rotor station (m).
    pub rotor_station_m: f64,
    /// Stator station (m).
    pub stator_station_m: f64,
    /// Isotropic stiffness (N/m).
    pub stiffness_n_per_m: Option<f64>,
    /// x stiffness (N/m).
    pub stiffness_x_n_per_m: Option<f64>,
    /// y stiffness (N/m).
    pub stiffness_y_n_per_m: Option<f64>,
    /// Isotropic damping (N·s/m).
    pub damping_n_s_per_m: Option<f64>,
    /// x damping (N·s/m).
    pub damping_x_n_s_per_m: Option<f64>,
    /// y damping (N·s/m).
    pub damping_y_n_s_per_m: Option<f64>,
}

/// `[[contacts]]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactFile {
    /// Name used in output.
    pub name: String,
    /// Rotor station (m).
    pub rotor_station_m: f64,
    /// Stator station (m).
    pub stator_station_m: f64,
    /// Rotor radius at the contact (m).
    pub radius_m: f64,
    /// Radial clearance (m).
    pub clearance_m: f64,
    /// Coulomb coefficient.
    pub friction_coefficient: f64,
}

/// `[modes]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModesFile {
    /// Lowest spin of the Campbell diagram (rpm).
    pub spin_min_rpm: Option<f64>,
    /// Lowest spin (rad/s).
    pub spin_min_rad_per_s: Option<f64>,
    /// Highest spin (rpm).
    pub spin_max_rpm: Option<f64>,
    /// Highest spin (rad/s).
    pub spin_max_rad_per_s: Option<f64>,
    /// Number of spins, ≥ 2.
    pub spin_points: Option<i64>,
    /// Modes reported per direction and model.
    pub modes_per_direction: Option<i64>,
    /// Modal reduction cut-off (rad/s) checked by `rubsim modes`.
    pub reduction_cutoff_rad_per_s: Option<f64>,
    /// Modal reduction cut-off (Hz).
    pub reduction_cutoff_hz: Option<f64>,
    /// "static-corrected" (default) or "truncated": the basis of the checked reduction.
    pub reduction_basis: Option<String>,
    /// Residual blocks of a static-corrected basis, 1–4 (default 1).
    pub reduction_static_order: Option<i64>,
}

/// `[regions]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RegionsFile {
    /// Lowest backward precession `W` scanned (rad/s).
    pub precession_min_rad_per_s: Option<f64>,
    /// Highest backward precession `W` scanned (rad/s).
    pub precession_max_rad_per_s: Option<f64>,
    /// Whirl grid points.
    pub whirl_points: Option<i64>,
    /// Relative-phase points of the phase scan (two or more contacts).
    pub phase_points: Option<i64>,
    /// Precession points of the whip search.
    pub whip_precession_points: Option<i64>,
    /// Phase points of the whip search.
    pub whip_phase_points: Option<i64>,
    /// Friction coefficients of the μ × W map.
    pub map_friction_coefficients: Option<Vec<f64>>,
    /// Linear contact stiffness (N/m) for the compliant correction; absent = rigid.
    pub contact_stiffness_n_per_m: Option<f64>,
}

/// `[contact_law]`: the contact law of every contact in time integration.
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactLawFile {
    /// Contact stiffness `k` (N/mⁿ).
    pub normal_stiffness_n_per_m: Option<f64>,
    /// Exponent `n` (≥ 1), default 1.
    pub normal_exponent: Option<f64>,
    /// "none", "fixed-alpha" (default), "hunt-crossley", "lankarani-nikravesh", "flores".
    pub normal_damping: Option<String>,
    /// Fixed α (s/m) of "fixed-alpha".
    pub alpha_s_per_m: Option<f64>,
    /// Coefficient of restitution of the e-based rules.
    pub restitution: Option<f64>,
    /// Approach speed `v⁻` (m/s) of the e-based rules.
    pub approach_speed_m_per_s: Option<f64>,
    /// "tanh" (default), "linear-saturated", "stribeck", "elastic-plastic".
    pub friction_law: Option<String>,
    /// Slip regularisation `v_ε` (m/s).
    pub slip_scale_m_per_s: Option<f64>,
    /// Slip regularisation as a fraction of the surface speed `ΩR` of the run.
    pub slip_scale_relative: Option<f64>,
    /// Stribeck speed (m/s).
    pub stribeck_speed_m_per_s: Option<f64>,
    /// Static-to-kinetic friction ratio of the Stribeck curve.
    pub static_to_kinetic: Option<f64>,
    /// Break-away displacement (m) of the elastic-plastic (bristle) model.
    pub breakaway_displacement_m: Option<f64>,
}

/// `[[simulate.unbalance]]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceFile {
    /// Rotor station (m).
    pub station_m: f64,
    /// Mass × eccentricity (kg·m).
    pub mass_eccentricity_kg_m: f64,
    /// Phase (degrees).
    pub phase_deg: Option<f64>,
}

/// `[simulate]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateFile {
    /// Spin (rad/s).
    pub spin_rad_per_s: Option<f64>,
    /// Spin (rpm).
    pub spin_rpm: Option<f64>,
    /// End spin of a ramp from `spin` (rad/s).
    pub ramp_end_spin_rad_per_s: Option<f64>,
    /// End spin of a ramp (rpm).
    pub ramp_end_spin_rpm: Option<f64>,
    /// Duration of the ramp from t = 0 (s).
    pub ramp_duration_s: Option<f64>,
    /// Simulated time (s).
    pub duration_s: Option<f64>,
    /// Length of the analysed window at the end (s).
    pub analysis_window_s: Option<f64>,
    /// "rolling" (default) or "rest".
    pub initial_state: Option<String>,
    /// For "rest": displacement of contact 1 as a fraction of its clearance.
    pub initial_offset_fraction: Option<f64>,
    /// Start imperfection ε (rad, >= 0, default 1e-6; 0 = exactly symmetric start):
    /// contacts 2.. start rotated by ε ("rolling") or displaced by (1 + ε) times ("rest").
    pub start_imperfection_rad: Option<f64>,
    /// "automatic" (default), "explicit", "implicit" (= "rodas4"), "bdf", "radau5",
    /// "generalized-alpha".
    pub method: Option<String>,
    /// High-frequency spectral radius ρ∞ of "generalized-alpha" (dimensionless, [0, 1],
    /// default 0.8); only with that method.
    pub spectral_radius: Option<f64>,
    /// Relative accuracy wanted of the answers (mean N, precession, orbit radius); sets
    /// the tolerances by a per-method rule (docs/config.md "Tolerances").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<f64>,
    /// Relative tolerance.
    pub relative_tolerance: Option<f64>,
    /// Absolute tolerance (m).
    pub absolute_tolerance_m: Option<f64>,
    /// Output sample interval (s).
    pub sample_interval_s: Option<f64>,
    /// Largest step (s).
    pub max_step_s: Option<f64>,
    /// Step budget of one integration (an integer; a float so a sweep grid may set it).
    pub max_steps: Option<f64>,
    /// Modal reduction cut-off (rad/s).
    pub reduction_cutoff_rad_per_s: Option<f64>,
    /// "static-corrected" (default) or "truncated": the basis of the modal reduction.
    pub reduction_basis: Option<String>,
    /// Residual blocks of a static-corrected basis, 1–4 (default 1).
    pub reduction_static_order: Option<i64>,
    /// Gravity along x (m/s²).
    pub gravity_x_m_per_s2: Option<f64>,
    /// Gravity along y (m/s²).
    pub gravity_y_m_per_s2: Option<f64>,
    /// Rotor stations (m) whose x, y displacement is recorded in the time histories.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub record_stations_m: Vec<f64>,
    /// Keep every n-th sample in the HDF5 time histories.
    pub record_decimation: Option<i64>,
    /// Unbalances on the rotor.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unbalance: Vec<UnbalanceFile>,
}

/// `[sweep]`.
#[skip_serializing_none]
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Lowest speed (rad/s).
    pub spin_min_rad_per_s: Option<f64>,
    /// Lowest speed (rpm).
    pub spin_min_rpm: Option<f64>,
    /// Highest speed (rad/s).
    pub spin_max_rad_per_s: Option<f64>,
    /// Highest speed (rpm).
    pub spin_max_rpm: Option<f64>,
    /// Number of speeds.
    pub spin_steps: Option<i64>,
    /// The up sweep starts at the first listed speed at or above this (rad/s).
    pub up_start_rad_per_s: Option<f64>,
    /// "up-down" (default), "up", "down".
    pub directions: Option<String>,
    /// "stepped" (default), "ramp" or "transient" (free spin: run-up and coast-down).
    pub mode: Option<String>,
    /// Ramp rate (rad/s²) of "ramp".
    pub ramp_rate_rad_per_s2: Option<f64>,
    /// Least settle time per speed (s).
    pub settle_min_s: Option<f64>,
    /// Largest settle time per speed (s).
    pub settle_max_s: Option<f64>,
    /// Stationarity check window (s).
    pub check_window_s: Option<f64>,
    /// Relative change allowed between check windows.
    pub stationarity_tolerance: Option<f64>,
    /// Record window per speed (s).
    pub record_window_s: Option<f64>,
    /// "rolling" (default) or "rest".
    pub start: Option<String>,
    /// Contact phases of a "rolling" start (degrees, one per contact; default all 0:
    /// [0, 180] starts on the conical orbit of two contacts).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start_phases_deg: Vec<f64>,
    /// Relative displacement at the contacts of a "rest" start (m).
    pub rest_perturbation_m: Option<f64>,
    /// Start imperfection ε of the first speed (rad, >= 0, default 1e-6; 0 = exactly
    /// symmetric start): contacts 2.. start rotated by ε ("rolling", "steady" fallback) or
    /// displaced by (1 + ε) times ("rest").
    pub start_imperfection_rad: Option<f64>,
    /// Bins of the stored full spectrum per speed.
    pub spectrum_bins: Option<i64>,
    /// Half-width of the stored spectrum (rad/s).
    pub spectrum_max_rad_per_s: Option<f64>,
    /// Trace the steady branches beside every sweep (default true).
    pub steady_prediction: Option<bool>,
    /// `mode = "transient"`: simulated time of the run-up (s).
    pub run_up_duration_s: Option<f64>,
    /// `mode = "transient"`: simulated time of the coast-down (s).
    pub coast_down_duration_s: Option<f64>,
    /// Parameter grid: config key path → values.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub grid: std::collections::BTreeMap<String, Vec<f64>>,
}

/// Whether a key of the mirror is given in the file: an optional value present, a list
/// or a table not empty.
pub(crate) trait Given {
    /// `true` when the file gives the key.
    fn is_given(&self) -> bool;
}

impl<T> Given for Option<T> {
    fn is_given(&self) -> bool {
        self.is_some()
    }
}

impl<T> Given for Vec<T> {
    fn is_given(&self) -> bool {
        !self.is_empty()
    }
}

impl<K, V> Given for std::collections::BTreeMap<K, V> {
    fn is_given(&self) -> bool {
        !self.is_empty()
    }
}

/// `keys_given!(file; a, b)` is `[("a", file.a given), ("b", file.b given)]`: each key's
/// name is its field's, so the two cannot part. `keys_given!(file; a => x, b => y)` adds
/// `x`, `y` as a third element of each entry.
macro_rules! keys_given {
    ($file:expr; $($key:ident),+ $(,)?) => {
        [$((stringify!($key), $crate::schema::Given::is_given(&$file.$key))),+]
    };
    ($file:expr; $($key:ident => $extra:expr),+ $(,)?) => {
        [$((stringify!($key), $crate::schema::Given::is_given(&$file.$key), $extra)),+]
    };
}
pub(crate) use keys_given;
