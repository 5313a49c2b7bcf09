//! Import of a rotor saved by ROSS (`ross-rotordynamics`, `Rotor.save(path)` to TOML)
//! into rubsim's schema: shaft elements become one Timoshenko/Rayleigh/Euler–Bernoulli
//! shaft, disks bearings and seals become linear supports to ground. It knows ROSS's
//! file layout (tested: files saved by ROSS 2.3.0 and 3.0.0) and
//! rubsim's mirror structs; it knows no physics beyond the mapping below, and it does
//! no IO (the caller reads the file and writes the result).
//!
//! ROSS's saved file is one TOML table per element, named `<Class>_<tag>`
//! (`"ShaftElement_Shaft Element 0"`), with the material as a sub-table. The mapping:
//!
//! | ROSS | rubsim |
//! |---|---|
//! | `ShaftElement` `L, idl, odl` (`idl = idr`, `odl = odr`), `material.{E, G_s, rho}` | one `[[rotor.shaft.segments]]` per run of equal elements (material included), the first element's material the shaft's |
//! | further elements at one node (layers) | `[[rotor.shaft.segments.layers]]` |
//! | `shear_effects`, `rotary_inertia` | `theory`: both → `timoshenko`, rotary only → `rayleigh`, neither → `euler-bernoulli` |
//! | `shear_method_calc = "cowper"` | rubsim's shear coefficient (Cowper 1966, the only one it has) |
//! | `alpha`, `beta` (element Rayleigh damping), `[parameters] alpha, beta` | `rayleigh_alpha_per_s`, `rayleigh_beta_s` (`rayleigh_includes_disks` for the rotor-level alpha) |
//! | `DiskElement` `n, m, Id, Ip`; `PointMass` on a shaft node | `[[rotor.disks]]` at node `n`'s station |
//! | `*BearingElement`, `*SealElement` `kxx, kyy, cxx, cyy, kxy, kyx, cxy, cyx` | `[[rotor.supports]]` per axis, with the cross-coupled keys |
//!
//! Node `n`'s station is the sum of the lengths of shaft elements `0..n` (ROSS's
//! `nodes_pos` with the first node at 0). Anything rubsim cannot represent is refused
//! by the element's table name and field: tapered, axially loaded or non-gyroscopic
//! elements, other shear coefficients, per-element theories or damping, mass
//! coefficients, links to off-shaft nodes (`n_link`) and their point masses, tables over
//! the whirl frequency, and every other element class. Speed-dependent coefficients are
//! evaluated at a speed the caller states (refused without one), as the file's ROSS
//! version does: ROSS 2 by a line, a quadratic or FITPACK's smoothing spline
//! ([`crate::ross_spline`]), ROSS 3 by PCHIP or a line, extrapolated as ROSS does.

use toml::{Table, Value};

use crate::error::ConfigError;
use crate::rules::{finite, invalid, non_negative, positive, structural};
use crate::schema::{
    BodyFile, DiskFile, LayerFile, MaterialFile, SegmentFile, ShaftFile, SupportFile,
};
use crate::SCHEMA_VERSION;

type Result<T> = std::result::Result<T, ConfigError>;

/// ROSS versions whose saved files this importer was tested on.
pub const TESTED_ROSS_VERSIONS: &[&str] = &["2.3.0", "3.0.0"];

/// Options of [`import_ross`].
#[derive(Debug, Clone, Default)]
pub struct RossImportOptions {
    /// Case name written to the config; default: derived from the file name.
    pub name: String,
    /// Speed (rad/s) at which speed-dependent bearing coefficients are interpolated;
    /// `None` refuses such bearings.
    pub speed: Option<f64>,
    /// File name shown in the written config's header and in messages.
    pub source_name: String,
}

/// The imported rotor: the config text and what the user should know about it.
#[derive(Debug, Clone)]
pub struct RossImport {
    /// The rubsim config (TOML), rotor complete, stator and contacts left as a
    /// marked, commented template.
    pub config_text: String,
    /// The rotor as mirror structs (what `config_text` holds under `[rotor]`).
    pub rotor: BodyFile,
    /// The `ross_version` the file names (`"unknown"` when absent).
    pub ross_version: String,
    /// Notes for the user: ignored axial coefficients, interpolated bearings.
    pub notes: Vec<String>,
    /// Station (m) of every shaft node, node 0 first.
    pub node_stations: Vec<f64>,
}

/// Cross-coupled coefficients this small against the direct ones are round-off.
const CROSS_COUPLING_NOISE: f64 = 1e-9;

/// Largest shaft element length or diameter accepted from a ROSS file (m): the longest
/// turbine-generator trains are some 50 m long, so a larger value is a unit or typing
/// error, and its square or fourth power (areas, second moments) leaves the range the
/// eigenproblem can hold.
pub const MAX_ROSS_DIMENSION_M: f64 = 1e3;

/// Longest `ross_version` string accepted (characters); it is written into a comment of
/// the generated config.
const MAX_VERSION_CHARS: usize = 64;

/// First line of the template block the user fills in.
pub const TEMPLATE_BEGIN: &str = "# >>> TO FILL IN: stator and contacts";
/// Last line of the template block.
pub const TEMPLATE_END: &str = "# <<< END OF TO FILL IN";

/// One ROSS shaft element, as read.
struct ShaftElement {
    table: String,
    node: usize,
    length: f64,
    outer_diameter: f64,
    inner_diameter: f64,
    material: (f64, f64, f64),
    theory: &'static str,
    alpha: f64,
    beta: f64,
}

/// A length in metres as a user reads it: at most 9 decimals (1 nm), trailing zeros
/// dropped, so the sum of ROSS's element lengths shows as `0.5`, not
/// `0.49999999999999994`.
pub fn format_metres(value: f64) -> String {
    let text = format!("{value:.9}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// Rotor-level damping of the file's `[parameters]` table: `(alpha, beta)` when either
/// is non-zero. ROSS builds it as `C = alpha M0 + beta K0` over every non-bearing
/// element (rotor_assembly.py, `_build_base_matrices`) and then ignores the elements'
/// own alpha/beta. `K0` is the shafts' stiffness alone, so `beta` is exactly a `beta`
/// on every shaft element; `M0` includes the disks' and point masses' mass, which the
/// shaft's `rayleigh_includes_disks = true` gives. Modal damping
/// (`modal_damping_ratio`) has no rubsim counterpart and is refused.
fn rotor_level_damping(parameters: Option<&Value>) -> Result<Option<(f64, f64)>> {
    let Some(parameters) = parameters else {
        return Ok(None);
    };
    let Value::Table(table) = parameters else {
        return Err(invalid("parameters", parameters, "must be a table"));
    };
    for name in ["modal_damping_ratio", "default_damping_ratio"] {
        if let Some(value) = table.get(name) {
            let zero = numbers(&format!("parameters.{name}"), value)
                .map(|values| values.iter().all(|v| *v == 0.0))
                .unwrap_or(false);
            if !zero {
                return Err(structural(
                    &format!("parameters.{name}"),
                    format!(
                        "= {value}: ROSS's modal damping (a damping matrix built from chosen \
                         modal damping ratios) cannot be represented: rubsim's shaft damping is \
                         Rayleigh (alpha M + beta K); give alpha/beta in ROSS instead"
                    ),
                ));
            }
        }
    }
    let alpha = non_negative_optional(table, "parameters", "alpha")?;
    let beta = non_negative_optional(table, "parameters", "beta")?;
    if alpha == 0.0 && beta == 0.0 {
        return Ok(None);
    }
    Ok(Some((alpha, beta)))
}

/// Reads ROSS TOML text into rubsim config text.
pub fn import_ross(text: &str, options: &RossImportOptions) -> Result<RossImport> {
    crate::rules::check_name(
        "name (--name, or the ROSS file's stem)",
        &options.name,
        true,
    )?;
    let root: Table = text
        .parse()
        .map_err(|error: toml::de::Error| ConfigError::Parse {
            message: toml_error(text, &error),
        })?;
    crate::limits::check_ross_size(root.len())?;
    let ross_version = match root.get("ross_version") {
        Some(Value::String(version))
            if version.chars().count() > MAX_VERSION_CHARS
                || version.chars().any(char::is_control) =>
        {
            return Err(invalid(
                "ross_version",
                format!("{version:?}"),
                &format!(
                    "must be one line of at most {MAX_VERSION_CHARS} printable characters \
                     (a version such as \"2.3.0\")"
                ),
            ))
        }
        Some(Value::String(version)) => version.clone(),
        Some(other) => return Err(invalid("ross_version", other, "must be a string")),
        None => "unknown".to_string(),
    };
    // ROSS 3 changed the coefficient tables (`speed` axis, PCHIP); 2.x files and files
    // without a version keep ROSS 2's (`frequency` axis read as the speed).
    let ross3 = ross_version.starts_with("3.");
    let mut shaft_elements = Vec::new();
    let mut disks = Vec::new();
    let mut point_masses = Vec::new();
    let mut bearings = Vec::new();
    let mut n_elements = 0usize;
    for (key, value) in &root {
        if key == "ross_version" || key == "parameters" {
            continue;
        }
        let Value::Table(table) = value else {
            return Err(invalid(
                &quoted(key),
                value,
                "must be an element table `<Class>_<tag>` (is this a file saved by ROSS's Rotor.save?)",
            ));
        };
        let class = key.split('_').next().unwrap_or_default();
        n_elements += 1;
        match class {
            "ShaftElement" => shaft_elements.push(read_shaft_element(key, table)?),
            "DiskElement" => disks.push((key.clone(), table)),
            "PointMass" => point_masses.push((key.clone(), table)),
            _ if class.ends_with("BearingElement") || class.ends_with("SealElement") => {
                bearings.push((key.clone(), table))
            }
            _ => {
                return Err(structural(
                    &quoted(key),
                    format!(
                        "element class `{class}` cannot be represented in rubsim (it has shaft \
                         elements of constant section, disks, point masses on shaft nodes and \
                         linear bearings/seals); remove it or replace it in ROSS and save again"
                    ),
                ))
            }
        }
    }
    if n_elements == 0 || shaft_elements.is_empty() {
        return Err(structural(
            "ShaftElement_*",
            "the file holds no shaft element; is it a rotor saved by ROSS's Rotor.save?",
        ));
    }
    shaft_elements.sort_by_key(|element| element.node);
    // Layered elements: every element after the first at one node is a layer on it (a
    // sleeve), whose matrices ROSS adds to the first's; rubsim adds them the same way
    // (`[[rotor.shaft.segments.layers]]`). A layer must have its node's length.
    let mut layers_of: Vec<Vec<ShaftElement>> = Vec::new();
    {
        let mut bases: Vec<ShaftElement> = Vec::new();
        for element in shaft_elements {
            match bases.last() {
                Some(base) if base.node == element.node => {
                    if element.length != base.length {
                        return Err(invalid(
                            &format!("{}.L", quoted(&element.table)),
                            element.length,
                            &format!(
                                "a layered element must have the length of the element it \
                                 layers (`{}`, L = {}): rubsim adds a layer's matrices on the \
                                 same two nodes",
                                base.table, base.length
                            ),
                        ));
                    }
                    if element.theory != base.theory
                        || element.alpha != base.alpha
                        || element.beta != base.beta
                    {
                        return Err(structural(
                            &quoted(&element.table),
                            format!(
                                "a layered element whose shear_effects / rotary_inertia or \
                                 alpha / beta differ from `{}`'s; rubsim has one beam theory \
                                 and one Rayleigh damping per shaft",
                                base.table
                            ),
                        ));
                    }
                    layers_of.last_mut().expect("a base").push(element);
                }
                _ => {
                    bases.push(element);
                    layers_of.push(Vec::new());
                }
            }
        }
        shaft_elements = bases;
    }
    for (expected, element) in shaft_elements.iter().enumerate() {
        if element.node != expected {
            return Err(invalid(
                &format!("{}.n", quoted(&element.table)),
                element.node,
                &format!(
                    "shaft elements must form one line of nodes 0, 1, 2, …: expected n = {expected} \
                     (co-axial or multi-rotor shafts cannot be imported)"
                ),
            ));
        }
    }
    let rotor_damping = rotor_level_damping(root.get("parameters"))?;
    let mut notes = Vec::new();
    if let Some((alpha, beta)) = rotor_damping {
        if shaft_elements
            .iter()
            .any(|element| element.alpha != 0.0 || element.beta != 0.0)
        {
            notes.push(
                "the shaft elements' own alpha/beta are ignored: the file gives rotor-level \
                 damping (`parameters.alpha`, `parameters.beta`), which ROSS uses instead"
                    .to_string(),
            );
        }
        for element in &mut shaft_elements {
            element.alpha = alpha;
            element.beta = beta;
        }
    }
    let first = &shaft_elements[0];
    for element in &shaft_elements[1..] {
        let (what, same) = if element.theory != first.theory {
            ("shear_effects / rotary_inertia", false)
        } else if element.alpha != first.alpha || element.beta != first.beta {
            ("alpha / beta damping", false)
        } else {
            ("", true)
        };
        if !same {
            return Err(structural(
                &quoted(&element.table),
                format!(
                    "its {what} differs from `{}`'s; rubsim has one beam theory and one \
                     Rayleigh damping per shaft",
                    first.table
                ),
            ));
        }
    }
    let mut node_stations = vec![0.0];
    for element in &shaft_elements {
        let last = *node_stations.last().expect("node 0");
        node_stations.push(last + element.length);
    }
    let station_of = |table: &str, node_value: &Value| -> Result<f64> {
        let node = node_index(&format!("{}.n", quoted(table)), node_value)?;
        node_stations.get(node).copied().ok_or_else(|| {
            invalid(
                &format!("{}.n", quoted(table)),
                node,
                &format!(
                    "must be a shaft node, 0 ..= {} (off-shaft nodes cannot be imported)",
                    node_stations.len() - 1
                ),
            )
        })
    };

    // Shaft: one segment per run of equal consecutive elements. Elements are compared
    // by their own values as ROSS wrote them (equal elements are equal bit for bit),
    // never by a segment length divided by its count, which rounds.
    let material_file = |material: (f64, f64, f64)| MaterialFile {
        youngs_modulus_pa: material.0,
        shear_modulus_pa: Some(material.1),
        poisson_ratio: None,
        density_kg_m3: material.2,
    };
    let own_material = |material: (f64, f64, f64), default: (f64, f64, f64)| {
        (material != default).then(|| material_file(material))
    };
    let mut segments: Vec<SegmentFile> = Vec::new();
    let mut run: Option<usize> = None;
    for (idx, element) in shaft_elements.iter().enumerate() {
        let same_layers = |a: &[ShaftElement], b: &[ShaftElement]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(p, q)| {
                    p.outer_diameter == q.outer_diameter
                        && p.inner_diameter == q.inner_diameter
                        && p.material == q.material
                })
        };
        let same_run = run.is_some_and(|previous_idx| {
            let previous = &shaft_elements[previous_idx];
            previous.length == element.length
                && previous.outer_diameter == element.outer_diameter
                && previous.inner_diameter == element.inner_diameter
                && previous.material == element.material
                && same_layers(&layers_of[previous_idx], &layers_of[idx])
        });
        run = Some(idx);
        match segments.last_mut() {
            Some(last) if same_run => {
                let count = last.elements.unwrap_or(1);
                last.length_m = element.length * (count + 1) as f64;
                last.elements = Some(count + 1);
            }
            _ => segments.push(SegmentFile {
                length_m: element.length,
                outer_diameter_m: element.outer_diameter,
                inner_diameter_m: Some(element.inner_diameter),
                elements: Some(1),
                material: own_material(element.material, first.material),
                layers: layers_of[idx]
                    .iter()
                    .map(|layer| LayerFile {
                        outer_diameter_m: layer.outer_diameter,
                        inner_diameter_m: Some(layer.inner_diameter),
                        material: own_material(layer.material, element.material),
                    })
                    .collect(),
            }),
        }
    }
    let shaft = ShaftFile {
        theory: Some(first.theory.to_string()),
        start_station_m: Some(0.0),
        material: material_file(first.material),
        segments,
        rayleigh_alpha_per_s: Some(first.alpha),
        rayleigh_beta_s: Some(first.beta),
        // ROSS's rotor-level `alpha M₀` multiplies the disks' and point masses' mass too.
        rayleigh_includes_disks: (rotor_damping.is_some_and(|(alpha, _)| alpha != 0.0)
            && !(disks.is_empty() && point_masses.is_empty()))
        .then_some(true),
    };

    let mut disk_files = Vec::new();
    for (table_name, table) in &disks {
        let path = quoted(table_name);
        disk_files.push(DiskFile {
            station_m: station_of(table_name, require(table, &path, "n")?)?,
            mass_kg: positive_number(table, &path, "m")?,
            diametral_inertia_kg_m2: Some(number(table, &path, "Id")?),
            polar_inertia_kg_m2: Some(number(table, &path, "Ip")?),
        });
    }
    // A point mass on a shaft node is a disk without inertia; one on an off-shaft node
    // (ROSS's support masses, linked by a bearing's n_link) is refused.
    for (table_name, table) in &point_masses {
        let path = quoted(table_name);
        let node_value = require(table, &path, "n")?;
        let node = node_index(&format!("{path}.n"), node_value)?;
        if node >= node_stations.len() {
            return Err(structural(
                &path,
                format!(
                    "a point mass on off-shaft node {node} (a support mass linked by a \
                     bearing's n_link); rubsim imports bearings to ground only: remove the link \
                     and its mass, or model the support as the stator by hand"
                ),
            ));
        }
        let mass_x = positive_number(table, &path, "mx")?;
        let mass_y = positive_number(table, &path, "my")?;
        if mass_x != mass_y {
            return Err(invalid(
                &format!("{path}.my"),
                mass_y,
                &format!("must equal mx = {mass_x}: rubsim's masses are the same in x and y"),
            ));
        }
        disk_files.push(DiskFile {
            station_m: station_of(table_name, node_value)?,
            mass_kg: mass_x,
            diametral_inertia_kg_m2: Some(0.0),
            polar_inertia_kg_m2: Some(0.0),
        });
    }
    let mut supports = Vec::new();
    for (table_name, table) in &bearings {
        let path = quoted(table_name);
        if let Some(link) = table.get("n_link") {
            if !matches!(link, Value::String(s) if s.is_empty() || s == "None") {
                return Err(structural(
                    &format!("{path}.n_link"),
                    format!(
                        "= {link}: the bearing links node n to another node (a support mass or \
                         a second rotor); rubsim imports bearings to ground only"
                    ),
                ));
            }
        }
        if table.contains_key("kp_pid") || table.contains_key("k_amp") {
            return Err(structural(
                &path,
                "a magnetic bearing (its table holds the PID controller keys kp_pid, k_amp, …): \
                 its coefficients are a controller's, which depend on the whirl frequency; \
                 rubsim's supports are frequency-independent springs and dampers",
            ));
        }
        // The table's speed axis: ROSS 2's `frequency` (the rotor speed at which the
        // coefficients hold), ROSS 3's `speed`; ROSS 3's `frequency` is the whirl
        // frequency, which a constant-coefficient support cannot follow.
        let (axis_name, rule) = if ross3 {
            if let Some(value) = table.get("frequency") {
                if numbers(&format!("{path}.frequency"), value)?.len() > 1 {
                    return Err(structural(
                        &format!("{path}.frequency"),
                        "coefficients tabulated over the whirl frequency (ROSS 3's \
                         `frequency` axis) cannot be represented: rubsim's supports hold \
                         one value per coefficient, independent of the whirl frequency; a \
                         table over the rotor `speed` is imported at --speed-rad-per-s",
                    ));
                }
            }
            let rule = match table.get("interpolation") {
                None => TableRule::Ross3Pchip,
                Some(Value::String(kind)) if kind == "pchip" => TableRule::Ross3Pchip,
                Some(Value::String(kind)) if kind == "linear" => TableRule::Ross3Linear,
                Some(other) => {
                    return Err(invalid(
                        &format!("{path}.interpolation"),
                        other,
                        "must be \"pchip\" or \"linear\" (ROSS 3's interpolations)",
                    ))
                }
            };
            ("speed", rule)
        } else {
            ("frequency", TableRule::Ross2)
        };
        let frequency = match table.get(axis_name) {
            None => None,
            Some(value) => Some(numbers(&format!("{path}.{axis_name}"), value)?),
        };
        let coefficient = |name: &str| -> Result<Option<f64>> {
            let key = format!("{path}.{name}");
            let Some(value) = table.get(name) else {
                return Ok(None);
            };
            let values = numbers(&key, value)?;
            evaluate(
                &key,
                &values,
                frequency.as_deref(),
                options.speed,
                axis_name,
                rule,
            )
            .map(Some)
        };
        let direct_k = coefficient("kxx")?
            .unwrap_or(0.0)
            .abs()
            .max(coefficient("kyy")?.unwrap_or(0.0).abs());
        let direct_c = coefficient("cxx")?
            .unwrap_or(0.0)
            .abs()
            .max(coefficient("cyy")?.unwrap_or(0.0).abs());
        let mut cross = [0.0; 4];
        for (slot, name) in ["kxy", "kyx", "cxy", "cyx"].into_iter().enumerate() {
            if let Some(value) = coefficient(name)? {
                // ROSS's own computed bearings carry round-off of ~1e-16 relative here.
                let scale = if name.starts_with('k') {
                    direct_k
                } else {
                    direct_c
                };
                if value != 0.0 && value.abs() <= CROSS_COUPLING_NOISE * scale {
                    notes.push(format!(
                        "{path}.{name} = {value} taken as 0 (round-off: below {CROSS_COUPLING_NOISE:e} of the direct coefficient)"
                    ));
                } else {
                    cross[slot] = value;
                }
            }
        }
        for name in ["mxx", "myy", "mxy", "myx"] {
            if let Some(value) = coefficient(name)? {
                if value != 0.0 {
                    return Err(invalid(
                        &format!("{path}.{name}"),
                        value,
                        "bearing mass coefficients cannot be represented: rubsim's supports are \
                         springs and dampers",
                    ));
                }
            }
        }
        for name in ["kzz", "czz", "mzz"] {
            if let Some(value) = coefficient(name)? {
                if value != 0.0 {
                    notes.push(format!(
                        "{path}.{name} = {value} ignored: it is axial, and rubsim's model is lateral"
                    ));
                }
            }
        }
        let stiffness_x = coefficient("kxx")?
            .ok_or_else(|| structural(&format!("{path}.kxx"), "missing field `kxx`"))?;
        let stiffness_y = coefficient("kyy")?.unwrap_or(stiffness_x);
        let damping_x = coefficient("cxx")?.unwrap_or(0.0);
        let damping_y = coefficient("cyy")?.unwrap_or(damping_x);
        if let (Some(frequency), Some(speed)) = (&frequency, options.speed) {
            if frequency.len() > 1 {
                let (low, high) = (frequency[0], frequency[frequency.len() - 1]);
                let method = match (rule, frequency.len()) {
                    (_, 2) | (TableRule::Ross3Linear, _) => "linearly",
                    (TableRule::Ross3Pchip, _) => {
                        "by ROSS 3's PCHIP (linear beyond the table's ends)"
                    }
                    (TableRule::Ross2, 3) => "by the quadratic through the table",
                    (TableRule::Ross2, _) => "by ROSS 2's cubic smoothing spline",
                };
                notes.push(format!(
                    "{path}: coefficients evaluated at {speed} rad/s {method}, as ROSS does{}",
                    if (low..=high).contains(&speed) {
                        String::new()
                    } else {
                        format!(" (extrapolated: the table covers {low} … {high} rad/s only)")
                    }
                ));
            }
        }
        for (name, value) in [("cxx", damping_x), ("cyy", damping_y)] {
            if value < 0.0 {
                return Err(invalid(
                    &format!("{path}.{name}"),
                    value,
                    "must be >= 0: rubsim's supports dissipate, which a negative direct \
                     damping coefficient does not",
                ));
            }
        }
        for (name, value) in [("kxx", stiffness_x), ("kyy", stiffness_y)] {
            // The file's own values must be >= 0; ROSS's spline or line through them may
            // still extrapolate below 0 outside the table, and ROSS uses that value.
            if let Some(raw) = table.get(name) {
                if let Some(negative) = numbers(&format!("{path}.{name}"), raw)?
                    .into_iter()
                    .find(|v| *v < 0.0)
                {
                    return Err(invalid(
                        &format!("{path}.{name}"),
                        negative,
                        "must be >= 0: a direct bearing or seal stiffness below 0 is a \
                         typing or sign error",
                    ));
                }
            }
            if value < 0.0 {
                notes.push(format!(
                    "{path}.{name} = {value} at {} rad/s: ROSS's extrapolation of the table \
                     below 0, imported as ROSS uses it (a negative support stiffness)",
                    options.speed.unwrap_or(0.0)
                ));
            }
        }
        let isotropic = stiffness_x == stiffness_y && damping_x == damping_y;
        supports.push(SupportFile {
            station_m: Some(station_of(table_name, require(table, &path, "n")?)?),
            stiffness_n_per_m: isotropic.then_some(stiffness_x),
            stiffness_x_n_per_m: (!isotropic).then_some(stiffness_x),
            stiffness_y_n_per_m: (!isotropic).then_some(stiffness_y),
            damping_n_s_per_m: isotropic.then_some(damping_x),
            damping_x_n_s_per_m: (!isotropic).then_some(damping_x),
            damping_y_n_s_per_m: (!isotropic).then_some(damping_y),
            stiffness_xy_n_per_m: (cross[0] != 0.0).then_some(cross[0]),
            stiffness_yx_n_per_m: (cross[1] != 0.0).then_some(cross[1]),
            damping_xy_n_s_per_m: (cross[2] != 0.0).then_some(cross[2]),
            damping_yx_n_s_per_m: (cross[3] != 0.0).then_some(cross[3]),
        });
    }

    let rotor = BodyFile {
        point_mass: None,
        rigid_body: None,
        shaft: Some(shaft),
        disks: disk_files,
        supports,
    };
    let config_text = write_config(
        &rotor,
        &ross_version,
        options,
        &node_stations,
        &shaft_elements,
    );
    Ok(RossImport {
        config_text,
        rotor,
        ross_version,
        notes,
        node_stations,
    })
}

fn read_shaft_element(key: &str, table: &Table) -> Result<ShaftElement> {
    let path = quoted(key);
    let length = dimension(table, &path, "L")?;
    let outer_left = dimension(table, &path, "odl")?;
    let outer_right = optional_number(table, &path, "odr")?.unwrap_or(outer_left);
    let inner_left = optional_number(table, &path, "idl")?.unwrap_or(0.0);
    let inner_right = optional_number(table, &path, "idr")?.unwrap_or(inner_left);
    if outer_left != outer_right || inner_left != inner_right {
        return Err(structural(
            &path,
            format!(
                "tapered element (odl = {outer_left}, odr = {outer_right}, idl = {inner_left}, \
                 idr = {inner_right}) cannot be represented: rubsim's elements have a constant \
                 section; split it into constant-section elements in ROSS"
            ),
        ));
    }
    if !(0.0..outer_left).contains(&inner_left) {
        return Err(invalid(
            &format!("{path}.idl"),
            inner_left,
            "must be >= 0 and < odl",
        ));
    }
    for name in ["axial_force", "torque"] {
        if let Some(value) = optional_number(table, &path, name)? {
            if value != 0.0 {
                return Err(invalid(
                    &format!("{path}.{name}"),
                    value,
                    "must be 0: rubsim's shaft elements carry no axial-load or torque stiffening",
                ));
            }
        }
    }
    let flag = |name: &str| -> Result<bool> {
        match table.get(name) {
            None => Ok(true),
            Some(Value::Boolean(value)) => Ok(*value),
            Some(Value::Integer(value)) if *value == 0 || *value == 1 => Ok(*value == 1),
            Some(other) => Err(invalid(
                &format!("{path}.{name}"),
                other,
                "must be true or false",
            )),
        }
    };
    let theory = match (flag("shear_effects")?, flag("rotary_inertia")?) {
        (true, true) => "timoshenko",
        (false, true) => "rayleigh",
        (false, false) => "euler-bernoulli",
        (true, false) => {
            return Err(structural(
                &path,
                "shear_effects = true with rotary_inertia = false has no rubsim beam theory \
                 (timoshenko has both, rayleigh rotary inertia only, euler-bernoulli neither)",
            ))
        }
    };
    if !flag("gyroscopic")? {
        return Err(invalid(
            &format!("{path}.gyroscopic"),
            false,
            "must be true: rubsim's shaft elements always carry their gyroscopic matrix",
        ));
    }
    if theory == "timoshenko" {
        match table.get("shear_method_calc") {
            None => {}
            Some(Value::String(method)) if method == "cowper" => {}
            Some(other) => {
                return Err(invalid(
                    &format!("{path}.shear_method_calc"),
                    other,
                    "must be \"cowper\": rubsim's Timoshenko element uses Cowper's (1966) shear \
                     coefficient only",
                ))
            }
        }
    }
    let material_path = format!("{path}.material");
    let material = match table.get("material") {
        Some(Value::Table(material)) => material,
        Some(other) => return Err(invalid(&material_path, other, "must be a table")),
        None => return Err(structural(&material_path, "missing table `material`")),
    };
    let youngs = positive_number(material, &material_path, "E")?;
    let shear = positive_number(material, &material_path, "G_s")?;
    let density = positive_number(material, &material_path, "rho")?;
    let node = node_index(&format!("{path}.n"), require(table, &path, "n")?)?;
    Ok(ShaftElement {
        table: key.to_string(),
        node,
        length,
        outer_diameter: outer_left,
        inner_diameter: inner_left,
        material: (youngs, shear, density),
        theory,
        alpha: non_negative_optional(table, &path, "alpha")?,
        beta: non_negative_optional(table, &path, "beta")?,
    })
}

/// `"Table name"` as a TOML key path.
fn quoted(key: &str) -> String {
    if key
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        key.to_string()
    } else {
        format!("\"{key}\"")
    }
}

fn require<'a>(table: &'a Table, path: &str, name: &str) -> Result<&'a Value> {
    table
        .get(name)
        .ok_or_else(|| structural(&format!("{path}.{name}"), format!("missing field `{name}`")))
}

fn as_number(path: &str, value: &Value) -> Result<f64> {
    let number = match value {
        Value::Float(x) => *x,
        Value::Integer(i) => *i as f64,
        other => return Err(invalid(path, other, "must be a number")),
    };
    finite(path, number)
}

fn number(table: &Table, path: &str, name: &str) -> Result<f64> {
    let key = format!("{path}.{name}");
    non_negative(&key, as_number(&key, require(table, path, name)?)?)
}

fn positive_number(table: &Table, path: &str, name: &str) -> Result<f64> {
    let key = format!("{path}.{name}");
    positive(&key, as_number(&key, require(table, path, name)?)?)
}

/// A length or diameter (m): `> 0` and at most [`MAX_ROSS_DIMENSION_M`].
fn dimension(table: &Table, path: &str, name: &str) -> Result<f64> {
    let value = positive_number(table, path, name)?;
    if value > MAX_ROSS_DIMENSION_M {
        return Err(invalid(
            &format!("{path}.{name}"),
            value,
            &format!(
                "must be <= {MAX_ROSS_DIMENSION_M:e} m (ROSS lengths are in metres; no rotor \
                 is longer)"
            ),
        ));
    }
    Ok(value)
}

/// A TOML error of a ROSS file with its line and, for a duplicate key, the key.
fn toml_error(text: &str, error: &toml::de::Error) -> String {
    let message = error.message().trim();
    let Some(span) = error.span() else {
        return format!("not a ROSS rotor file: TOML syntax error: {message}");
    };
    let start = span.start.min(text.len());
    let line = text[..start].matches('\n').count() + 1;
    let key = if message.contains("duplicate key") {
        let end = span.end.clamp(start, text.len());
        let key = text[start..end].trim();
        if key.is_empty() || message.contains(key) {
            String::new()
        } else {
            format!(" `{}`", key.chars().take(80).collect::<String>())
        }
    } else {
        String::new()
    };
    format!("not a ROSS rotor file: TOML syntax error at line {line}: {message}{key}")
}

fn optional_number(table: &Table, path: &str, name: &str) -> Result<Option<f64>> {
    table
        .get(name)
        .map(|value| as_number(&format!("{path}.{name}"), value))
        .transpose()
}

fn non_negative_optional(table: &Table, path: &str, name: &str) -> Result<f64> {
    let value = optional_number(table, path, name)?.unwrap_or(0.0);
    non_negative(&format!("{path}.{name}"), value)
}

fn node_index(path: &str, value: &Value) -> Result<usize> {
    match value {
        Value::Integer(i) if *i >= 0 => Ok(*i as usize),
        Value::Float(x) if *x >= 0.0 && x.fract() == 0.0 && *x < 1e9 => Ok(*x as usize),
        other => Err(invalid(path, other, "must be a node number >= 0")),
    }
}

/// A coefficient: a number, or an array of numbers (one per tabulated frequency).
fn numbers(path: &str, value: &Value) -> Result<Vec<f64>> {
    match value {
        Value::Array(items) if !items.is_empty() => items
            .iter()
            .enumerate()
            .map(|(idx, item)| as_number(&format!("{path}[{idx}]"), item))
            .collect(),
        Value::Array(_) => Err(structural(path, "must not be empty")),
        other => Ok(vec![as_number(path, other)?]),
    }
}

/// The coefficient's value: constant, or linearly interpolated at `speed`.
/// How a ROSS version evaluates a coefficient table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TableRule {
    /// ROSS 2: line, quadratic or FITPACK smoothing spline by the number of points.
    Ross2,
    /// ROSS 3 `interpolation = "pchip"` (its default).
    Ross3Pchip,
    /// ROSS 3 `interpolation = "linear"`.
    Ross3Linear,
}

fn evaluate(
    path: &str,
    values: &[f64],
    frequency: Option<&[f64]>,
    speed: Option<f64>,
    axis_name: &str,
    rule: TableRule,
) -> Result<f64> {
    if values.len() == 1 {
        return Ok(values[0]);
    }
    let Some(frequency) = frequency else {
        return Err(structural(
            path,
            format!(
                "has {} values but the bearing has no `{axis_name}` table",
                values.len()
            ),
        ));
    };
    if frequency.len() != values.len() {
        return Err(structural(
            path,
            format!(
                "has {} values but `{axis_name}` has {}",
                values.len(),
                frequency.len()
            ),
        ));
    }
    if values.iter().all(|value| *value == values[0]) {
        return Ok(values[0]);
    }
    let Some(speed) = speed else {
        return Err(structural(
            path,
            format!(
                "is speed-dependent ({} values over {} … {} rad/s); pass --speed-rad-per-s (or \
                 --speed-rpm) to interpolate it at one speed",
                values.len(),
                frequency[0],
                frequency[frequency.len() - 1]
            ),
        ));
    };
    if frequency.windows(2).any(|pair| pair[1] <= pair[0]) {
        return Err(structural(
            path,
            "its `frequency` table must increase strictly",
        ));
    }
    Ok(match rule {
        TableRule::Ross2 => ross_interpolation(frequency, values, speed),
        TableRule::Ross3Linear => linear_extrapolated(frequency, values, speed),
        TableRule::Ross3Pchip if frequency.len() == 2 => {
            linear_extrapolated(frequency, values, speed)
        }
        TableRule::Ross3Pchip => pchip_extrapolated(frequency, values, speed),
    })
}

/// `interp1d(kind = "linear", fill_value = "extrapolate")`: the segment of the table
/// that holds `speed`, or the end segment beyond the table.
fn linear_extrapolated(axis: &[f64], values: &[f64], speed: f64) -> f64 {
    let n = axis.len();
    let upper = axis.partition_point(|f| *f < speed).clamp(1, n - 1);
    let (f0, f1) = (axis[upper - 1], axis[upper]);
    let (v0, v1) = (values[upper - 1], values[upper]);
    if speed == f1 {
        return v1;
    }
    v0 + (v1 - v0) * (speed - f0) / (f1 - f0)
}

/// ROSS 3's `_AxisInterpolator` with `"pchip"` (three or more points): SciPy's
/// `PchipInterpolator` (Fritsch–Butland derivatives, the one-sided three-point end
/// derivatives with their shape-preserving limits) inside the table, and beyond it the
/// end value continued linearly with the end derivative.
fn pchip_extrapolated(axis: &[f64], values: &[f64], speed: f64) -> f64 {
    let n = axis.len();
    let h: Vec<f64> = axis.windows(2).map(|w| w[1] - w[0]).collect();
    let m: Vec<f64> = (0..n - 1)
        .map(|k| (values[k + 1] - values[k]) / h[k])
        .collect();
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (m0, m1) = (m[k - 1], m[k]);
        if m0 == 0.0 || m1 == 0.0 || (m0 > 0.0) != (m1 > 0.0) {
            d[k] = 0.0;
        } else {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            let harmonic = (w1 / m0 + w2 / m1) / (w1 + w2);
            d[k] = 1.0 / harmonic;
        }
    }
    // numpy's sign: 0 for 0 (Rust's signum gives ±1 there).
    let sign = |x: f64| {
        if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    let edge = |h0: f64, h1: f64, m0: f64, m1: f64| {
        let value = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if sign(value) != sign(m0) {
            0.0
        } else if sign(m0) != sign(m1) && value.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            value
        }
    };
    d[0] = edge(h[0], h[1], m[0], m[1]);
    d[n - 1] = edge(h[n - 2], h[n - 3], m[n - 2], m[n - 3]);
    // The cubic Hermite piece on interval k, in SciPy's PPoly form.
    let piece = |k: usize, x: f64| {
        let t = (d[k] + d[k + 1] - 2.0 * m[k]) / h[k];
        let c0 = t / h[k];
        let c1 = (m[k] - d[k]) / h[k] - t;
        let s = x - axis[k];
        ((c0 * s + c1) * s + d[k]) * s + values[k]
    };
    let slope_at = |k: usize, x: f64| {
        let t = (d[k] + d[k + 1] - 2.0 * m[k]) / h[k];
        let c0 = t / h[k];
        let c1 = (m[k] - d[k]) / h[k] - t;
        let s = x - axis[k];
        (3.0 * c0 * s + 2.0 * c1) * s + d[k]
    };
    let (lower, upper) = (axis[0], axis[n - 1]);
    let clipped = speed.clamp(lower, upper);
    let k = axis
        .partition_point(|f| *f <= clipped)
        .saturating_sub(1)
        .min(n - 2);
    let inside = piece(k, clipped);
    if speed < lower {
        inside + (speed - lower) * slope_at(0, lower)
    } else if speed > upper {
        inside + (speed - upper) * slope_at(n - 2, upper)
    } else {
        inside
    }
}

/// ROSS's value of a coefficient table at `speed` (bearing_seal_element.py,
/// `_process_coefficient`): two points linearly and three by the quadratic through them
/// (`interp1d(kind = len − 1, fill_value = "extrapolate")`, which FITPACK refuses to
/// spline), four or more by `UnivariateSpline`'s cubic smoothing spline
/// ([`crate::ross_spline`]); all three extrapolate outside the table, as ROSS does.
fn ross_interpolation(frequency: &[f64], values: &[f64], speed: f64) -> f64 {
    match frequency.len() {
        2 => {
            let (f0, f1) = (frequency[0], frequency[1]);
            let (v0, v1) = (values[0], values[1]);
            if speed == f1 {
                return v1;
            }
            v0 + (v1 - v0) * (speed - f0) / (f1 - f0)
        }
        3 => {
            // Lagrange form of the quadratic through the three points.
            let mut total = 0.0;
            for i in 0..3 {
                let mut basis = 1.0;
                for j in 0..3 {
                    if i != j {
                        basis *= (speed - frequency[j]) / (frequency[i] - frequency[j]);
                    }
                }
                total += values[i] * basis;
            }
            total
        }
        _ => crate::ross_spline::SmoothingSpline::fit(frequency, values).evaluate(speed),
    }
}

/// The config text: header, `[rotor]` from the mirror structs, then the template.
fn write_config(
    rotor: &BodyFile,
    ross_version: &str,
    options: &RossImportOptions,
    node_stations: &[f64],
    shaft_elements: &[ShaftElement],
) -> String {
    #[derive(serde::Serialize)]
    struct Head<'a> {
        schema_version: i64,
        name: &'a str,
        description: String,
        rotor: &'a BodyFile,
    }
    let head = Head {
        schema_version: SCHEMA_VERSION,
        name: &options.name,
        description: format!(
            "Rotor imported from the ROSS {ross_version} file {} by `rubsim import-ross`{}.",
            options.source_name,
            options
                .speed
                .map(|s| format!(", bearing coefficients at {s} rad/s"))
                .unwrap_or_default()
        ),
        rotor,
    };
    let body = toml::to_string(&head).expect("mirror structs serialise");
    let stations: Vec<String> = node_stations.iter().map(|s| format!("{s}")).collect();
    // A representative contact: mid-span node, radius of the element there.
    let mid = node_stations.len() / 2;
    let element = &shaft_elements[mid.min(shaft_elements.len() - 1)];
    let radius = element.outer_diameter / 2.0;
    let template = format!(
        "\n{TEMPLATE_BEGIN} ==================================================\n\
# rubsim needs a stator and at least one contact; a ROSS rotor has neither.\n\
# Remove the leading \"# \" from every line up to the END marker and replace each\n\
# REPLACE value with your machine's (docs/config.md gives every key's unit and range).\n\
# The rotor's node stations (m), where contacts and couplings may sit:\n\
#   {stations}\n\
#\n\
# [stator.point_mass]\n\
# mass_kg = 1.0                 # REPLACE: casing mass (kg)\n\
#\n\
# [[stator.supports]]\n\
# station_m = 0.0\n\
# stiffness_n_per_m = 1.0e7     # REPLACE: casing mounting stiffness (N/m)\n\
# damping_n_s_per_m = 100.0     # REPLACE (N·s/m)\n\
#\n\
# [[contacts]]\n\
# name = \"seal\"                 # REPLACE\n\
# rotor_station_m = {rotor_station}     # REPLACE: one of the node stations above\n\
# stator_station_m = 0.0\n\
# radius_m = {radius}              # REPLACE: rotor radius at the contact (m)\n\
# clearance_m = 1.0e-4          # REPLACE: radial clearance (m)\n\
# friction_coefficient = 0.2    # REPLACE\n\
{TEMPLATE_END} ===========================================================\n",
        stations = stations.join(", "),
        rotor_station = node_stations[mid],
    );
    let header = format!(
        "# Written by `rubsim import-ross` from {} (ROSS {ross_version}; importer tested on ROSS {}).\n\
# The rotor below is complete; the stator and contacts at the end are for you to fill in.\n",
        options.source_name,
        TESTED_ROSS_VERSIONS.join(", ")
    );
    format!("{header}{body}{template}")
}

/// The template block of an imported config with its lines uncommented, for tests and
/// for users who accept the representative values as a starting point.
pub fn uncomment_template(config_text: &str) -> String {
    let mut out = String::new();
    let mut inside = false;
    for line in config_text.lines() {
        if line.starts_with(TEMPLATE_BEGIN) {
            inside = true;
        } else if line.starts_with(TEMPLATE_END) {
            inside = false;
        } else if inside {
            let stripped = line.strip_prefix("# ").or_else(|| line.strip_prefix('#'));
            match stripped {
                Some(rest) if rest.starts_with('[') || rest.contains(" = ") => {
                    out.push_str(rest);
                    out.push('\n');
                    continue;
                }
                _ => {}
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options() -> RossImportOptions {
        RossImportOptions {
            name: "t".into(),
            speed: None,
            source_name: "t.toml".into(),
        }
    }

    /// The message of the import's refusal of `text`.
    fn refusal(text: &str) -> String {
        import_ross(text, &options()).unwrap_err().to_string()
    }

    const ELEMENT: &str = r#"
["ShaftElement_Shaft Element 0"]
L = 0.25
idl = 0.0
odl = 0.05
idr = 0.0
odr = 0.05
n = 0
shear_effects = true
rotary_inertia = true
gyroscopic = true
shear_method_calc = "cowper"
["ShaftElement_Shaft Element 0".material]
rho = 7810.0
E = 211000000000.0
G_s = 81200000000.0
"#;

    #[test]
    fn two_and_three_point_tables_are_evaluated_as_ross_does() {
        // Two points: the line through them, extrapolated (interp1d kind 1).
        assert_eq!(
            evaluate(
                "k",
                &[1.0, 3.0],
                Some(&[0.0, 10.0]),
                Some(10.0),
                "frequency",
                TableRule::Ross2
            )
            .unwrap(),
            3.0
        );
        assert_eq!(
            evaluate(
                "k",
                &[1.0, 3.0],
                Some(&[0.0, 10.0]),
                Some(15.0),
                "frequency",
                TableRule::Ross2
            )
            .unwrap(),
            4.0
        );
        // Three points: the quadratic through them, 1 + x²/100 for these (interp1d
        // kind 2); at 15 it is 3.25, exact in binary up to the Lagrange round-off.
        let value = evaluate(
            "k",
            &[1.0, 2.0, 5.0],
            Some(&[0.0, 10.0, 20.0]),
            Some(15.0),
            "frequency",
            TableRule::Ross2,
        )
        .unwrap();
        assert!((value - 3.25).abs() < 1e-14, "{value}");
        let error = evaluate(
            "k",
            &[1.0, 3.0],
            Some(&[0.0, 10.0]),
            None,
            "frequency",
            TableRule::Ross2,
        )
        .unwrap_err();
        assert!(error.to_string().contains("--speed-rad-per-s"), "{error}");
    }

    #[test]
    fn ross3_pchip_tables_match_scipy_inside_and_beyond_the_table() {
        // References: ROSS 3.0's `_AxisInterpolator` (SciPy 1.17.1 `PchipInterpolator`,
        // continued linearly with its end derivative) on two tables of
        // tests/data/ross/compressor-example-ross3.toml at 0, 500, 1000 and 1500 rad/s:
        // bearing 0's kxx (monotone) and seal 3's cxy (a maximum inside the table, so
        // interior derivatives set to 0 where the slope changes sign). Same formulas in
        // double precision: 1e-12 of the table's largest value is round-off room only.
        let bearing_speed = crate::ross_spline::BEARING_0_SPEEDS;
        let kxx = [
            114058356.52767764,
            133516699.19191365,
            151278062.82261127,
            167517574.25501704,
            182482162.32682845,
            196142055.47605363,
            208733674.93027526,
            220397122.1576906,
        ];
        let seal_speed = [
            418.8790204788,
            523.5987755985,
            628.3185307182,
            733.0382858378999,
            837.7580409576,
            942.4777960773,
            1047.197551197,
            1151.9173063167,
            2094.395102394,
        ];
        let cxy = [
            327.498095371777,
            358.733673950888,
            373.552265248427,
            373.313275236128,
            359.267683770068,
            332.586462550931,
            294.376327892065,
            245.689271656646,
            -511.811286666433,
        ];
        for (axis, values, reference) in [
            (
                &bearing_speed[..],
                &kxx[..],
                [
                    32831027.803656846,
                    129285079.26289827,
                    203181288.82360813,
                    257623181.17251423,
                ],
            ),
            (
                &seal_speed[..],
                &cxy[..],
                [
                    169.7218064921893,
                    353.523318524123,
                    312.9817274439705,
                    25.785486253840773,
                ],
            ),
        ] {
            let scale = values.iter().fold(0.0_f64, |a, b: &f64| a.max(b.abs()));
            for (speed, expected) in [0.0, 500.0, 1000.0, 1500.0].iter().zip(reference) {
                let ours = pchip_extrapolated(axis, values, *speed);
                assert!(
                    (ours - expected).abs() <= 1e-12 * scale,
                    "{speed}: {ours} vs SciPy {expected}"
                );
            }
        }
    }

    #[test]
    fn a_single_element_becomes_one_segment() {
        let import = import_ross(ELEMENT, &options()).unwrap();
        let shaft = import.rotor.shaft.unwrap();
        assert_eq!(shaft.segments.len(), 1);
        assert_eq!(shaft.theory.as_deref(), Some("timoshenko"));
        assert_eq!(import.node_stations, vec![0.0, 0.25]);
    }

    #[test]
    fn a_tapered_element_and_hutchinson_shear_are_refused_by_name() {
        let tapered = refusal(&ELEMENT.replace("odr = 0.05", "odr = 0.06"));
        let hutchinson = refusal(&ELEMENT.replace("\"cowper\"", "\"hutchinson\""));
        assert!(
            tapered.starts_with("\"ShaftElement_Shaft Element 0\": tapered"),
            "{tapered}"
        );
        assert!(
            hutchinson.contains("shear_method_calc = \"hutchinson\""),
            "{hutchinson}"
        );
    }

    const DISK_AND_BEARING: &str = r#"
[DiskElement_0]
n = 1
m = 2.0
Id = 0.01
Ip = 0.02
[BearingElement_0]
n = 0
kxx = 1e6
cxx = 10.0
"#;

    fn rotor(edit: impl Fn(&str) -> String) -> String {
        edit(&format!("{ELEMENT}{DISK_AND_BEARING}"))
    }

    #[test]
    fn values_that_break_the_model_are_refused_by_element_and_field() {
        assert!(import_ross(&rotor(|t| t.to_string()), &options()).is_ok());
        let cases = [
            (
                rotor(|t| t.replace("m = 2.0", "m = 0.0")),
                "DiskElement_0.m = 0: must be > 0",
            ),
            (
                rotor(|t| t.replace("kxx = 1e6", "kxx = -1e6")),
                "BearingElement_0.kxx = -1e6: must be >= 0",
            ),
            (
                rotor(|t| t.replace("cxx = 10.0", "cxx = -10.0")),
                "BearingElement_0.cxx = -10: must be >= 0",
            ),
            (
                rotor(|t| t.replace("L = 0.25", "L = 1e300")),
                "\"ShaftElement_Shaft Element 0\".L = 1e300: must be <= 1e3 m",
            ),
            (
                format!(
                    "ross_version = \"2.3.0\\nschema_version = 9\"\n{}",
                    rotor(|t| t.to_string())
                ),
                "ross_version = \"2.3.0\\nschema_version = 9\": must be one line",
            ),
        ];
        for (text, expected) in cases {
            let error = refusal(&text);
            assert!(error.starts_with(expected), "{error}\nexpected: {expected}");
        }
    }

    #[test]
    fn toml_errors_carry_their_line_and_a_duplicate_key_its_name() {
        let text = rotor(|t| t.replace("kxx = 1e6\n", "kxx = 1e6\nkxx = 2e6\n"));
        let line = text.lines().position(|l| l == "kxx = 2e6").unwrap() + 1;
        let error = refusal(&text);
        assert!(
            error.contains(&format!("TOML syntax error at line {line}: duplicate key")),
            "{error}"
        );
        assert!(error.contains("kxx"), "{error}");
        let error = refusal("a = 1\nb = = 2\n");
        assert!(error.contains("at line 2:"), "{error}");
    }
    #[test]
    fn rotor_level_damping_and_point_masses_are_imported_or_refused_by_field() {
        // ROSS's rotor-level beta multiplies the shafts' stiffness only: every
        // element's beta.
        let text = format!("[parameters]\nbeta = 2e-5\n{ELEMENT}");
        let import = import_ross(&text, &options()).unwrap();
        assert_eq!(import.rotor.shaft.unwrap().rayleigh_beta_s, Some(2e-5));
        // Its alpha multiplies the disks' mass too: the shaft's Rayleigh damping then
        // takes the disks' mass (on a bare shaft there is none to take).
        let text = format!("[parameters]\nalpha = 3.0\n{}", rotor(|t| t.to_string()));
        let shaft = import_ross(&text, &options()).unwrap().rotor.shaft.unwrap();
        assert_eq!(shaft.rayleigh_alpha_per_s, Some(3.0));
        assert_eq!(shaft.rayleigh_includes_disks, Some(true));
        let text = format!("[parameters]\nalpha = 3.0\n{ELEMENT}");
        let shaft = import_ross(&text, &options()).unwrap().rotor.shaft.unwrap();
        assert_eq!(shaft.rayleigh_includes_disks, None);
        let text = format!("[parameters]\nmodal_damping_ratio = [0.02]\n{ELEMENT}");
        let error = refusal(&text);
        assert!(
            error.starts_with("parameters.modal_damping_ratio"),
            "{error}"
        );
        // A point mass on a shaft node is a disk without inertia; off the shaft, refused.
        let point = "[PointMass_p]\nn = 1\nmx = 2.5\nmy = 2.5\n";
        let import = import_ross(&format!("{ELEMENT}{point}"), &options()).unwrap();
        assert_eq!(import.rotor.disks.len(), 1);
        assert_eq!(import.rotor.disks[0].mass_kg, 2.5);
        assert_eq!(import.rotor.disks[0].station_m, 0.25);
        let off = point.replace("n = 1", "n = 7");
        let error = refusal(&format!("{ELEMENT}{off}"));
        assert!(
            error.starts_with("PointMass_p: a point mass on off-shaft node 7"),
            "{error}"
        );
    }

    #[test]
    fn equal_elements_form_one_segment_and_lengths_print_rounded() {
        // Twelve elements of 1/24 m: a segment length divided by its count is not
        // 1/24 bit for bit after a few additions, which split such runs before.
        let mut text = String::new();
        for idx in 0..12 {
            text.push_str(
                &ELEMENT
                    .replace("Shaft Element 0", &format!("Shaft Element {idx}"))
                    .replace("L = 0.25", &format!("L = {:?}", 1.0 / 24.0))
                    .replace("n = 0", &format!("n = {idx}")),
            );
        }
        let import = import_ross(&text, &options()).unwrap();
        let segments = import.rotor.shaft.unwrap().segments;
        assert_eq!(segments.len(), 1);
        assert_eq!(segments[0].elements, Some(12));
        assert_eq!(format_metres(0.49999999999999994), "0.5");
        assert_eq!(format_metres(1.25), "1.25");
        assert_eq!(format_metres(0.0), "0");
    }

    #[test]
    fn layered_elements_become_layers_and_materials_stay_per_element() {
        let sleeve = ELEMENT
            .replace("Shaft Element 0", "Sleeve 0")
            .replace("idl = 0.0", "idl = 0.05")
            .replace("idr = 0.0", "idr = 0.05")
            .replace("odl = 0.05", "odl = 0.08")
            .replace("odr = 0.05", "odr = 0.08")
            .replace("rho = 7810.0", "rho = 2700.0");
        let import = import_ross(&format!("{ELEMENT}{sleeve}"), &options()).unwrap();
        let segments = import.rotor.shaft.unwrap().segments;
        assert_eq!(segments.len(), 1);
        assert_eq!(segments[0].outer_diameter_m, 0.05);
        assert!(segments[0].material.is_none(), "the shaft's own material");
        assert_eq!(segments[0].layers.len(), 1);
        let layer = &segments[0].layers[0];
        assert_eq!(layer.outer_diameter_m, 0.08);
        assert_eq!(layer.inner_diameter_m, Some(0.05));
        assert_eq!(layer.material.as_ref().unwrap().density_kg_m3, 2700.0);
        // A layer of another length cannot share the element's two nodes.
        let short = sleeve.replace("L = 0.25", "L = 0.2");
        let error = refusal(&format!("{ELEMENT}{short}"));
        assert!(
            error.starts_with("\"ShaftElement_Sleeve 0\".L = 0.2: a layered element"),
            "{error}"
        );
    }
}
