//! The model digest: a 64-bit fingerprint of the physics-bearing parts of a case (the
//! rotor, the stator, the couplings, the contacts, the contact law with its resolved
//! stiffness, damping and `v_ε`, and the `[[simulate.unbalance]]` forcing), taken from
//! the resolved config ([`crate::resolved_toml`]) so that every default is written out.
//! The sweep plan, the integrator settings, `[modes]`, `[regions]` and `[spin]` are not
//! part of it: two maps of one model swept differently share a digest.
//!
//! The digest is FNV-1a 64 over a canonical listing of those tables, one
//! `key.path = value` line each, keys sorted, numbers in Rust's shortest round-trip form.
//! It tells maps of different models apart (an accidental mismatch); it is not a
//! cryptographic hash.

use crate::Case;

/// Top-level tables of the resolved config that define the model.
const MODEL_TABLES: [&str; 5] = ["rotor", "stator", "couplings", "contacts", "contact_law"];

/// A case's model digest with the canonical lines it was taken over.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelDigest {
    /// `fnv1a64:<16 hex digits>`.
    pub digest: String,
    /// The canonical `key.path = value` lines, sorted.
    lines: Vec<(String, String)>,
}

/// The model digest of a validated case.
pub fn model_digest(case: &Case) -> ModelDigest {
    let table: toml::Table = crate::resolved_toml(case)
        .parse()
        .expect("the resolved config is TOML");
    let mut lines = Vec::new();
    for name in MODEL_TABLES {
        if let Some(value) = table.get(name) {
            flatten(name, value, &mut lines);
        }
    }
    if let Some(unbalance) = table
        .get("simulate")
        .and_then(|s| s.as_table())
        .and_then(|s| s.get("unbalance"))
    {
        flatten("simulate.unbalance", unbalance, &mut lines);
    }
    lines.sort();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for (key, value) in &lines {
        for byte in key
            .bytes()
            .chain(*b" = ")
            .chain(value.bytes())
            .chain(*b"\n")
        {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    ModelDigest {
        digest: format!("fnv1a64:{hash:016x}"),
        lines,
    }
}

/// The keys whose values differ between two digests' models, as
/// `key: <value in a> vs <value in b>` (`absent` for a key only one holds), at most
/// `limit` of them, then a count of the rest.
pub fn differences(a: &ModelDigest, b: &ModelDigest, limit: usize) -> Vec<String> {
    let a_map: std::collections::BTreeMap<_, _> = a.lines.iter().cloned().collect();
    let b_map: std::collections::BTreeMap<_, _> = b.lines.iter().cloned().collect();
    let keys: std::collections::BTreeSet<&String> = a_map.keys().chain(b_map.keys()).collect();
    let differing: Vec<String> = keys
        .into_iter()
        .filter(|key| a_map.get(*key) != b_map.get(*key))
        .map(|key| {
            let shown = |m: &std::collections::BTreeMap<String, String>| {
                m.get(key).cloned().unwrap_or_else(|| "absent".into())
            };
            format!("{key}: {} vs {}", shown(&a_map), shown(&b_map))
        })
        .collect();
    let mut out: Vec<String> = differing.iter().take(limit).cloned().collect();
    if differing.len() > limit {
        out.push(format!("{} more", differing.len() - limit));
    }
    out
}

/// Appends the `path = value` lines of `value` (arrays indexed as `path[i]`).
fn flatten(path: &str, value: &toml::Value, lines: &mut Vec<(String, String)>) {
    match value {
        toml::Value::Table(table) => {
            for (key, inner) in table {
                flatten(&format!("{path}.{key}"), inner, lines);
            }
        }
        toml::Value::Array(items) => {
            for (idx, inner) in items.iter().enumerate() {
                flatten(&format!("{path}[{idx}]"), inner, lines);
            }
        }
        toml::Value::Float(x) => lines.push((path.to_string(), format!("{x:?}"))),
        toml::Value::Integer(n) => lines.push((path.to_string(), n.to_string())),
        toml::Value::String(s) => lines.push((path.to_string(), format!("{s:?}"))),
        toml::Value::Boolean(b) => lines.push((path.to_string(), b.to_string())),
        toml::Value::Datetime(d) => lines.push((path.to_string(), d.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(text: &str) -> Case {
        crate::parse_case(text).unwrap()
    }

    /// The sweep plan and the integrator are not the model; a contact value is.
    #[test]
    fn digest_covers_the_model_and_not_the_plan() {
        let base = crate::DEFAULT_CASE;
        let own = model_digest(&case(base));
        assert!(own.digest.starts_with("fnv1a64:") && own.digest.len() == 24);
        let replanned = base.replacen("spin_steps = ", "spin_steps = 1", 1);
        assert_ne!(replanned, base, "the default case has spin_steps");
        assert_eq!(model_digest(&case(&replanned)), own);
        let (key, _) = base
            .split_once("clearance_m = ")
            .expect("the default case has a clearance");
        let rest = &base[key.len() + "clearance_m = ".len()..];
        let end = rest.find('\n').unwrap();
        let clearance: f64 = rest[..end].trim().parse().unwrap();
        let other = format!("{key}clearance_m = {}{}", clearance * 2.0, &rest[end..]);
        let foreign = model_digest(&case(&other));
        assert_ne!(foreign.digest, own.digest);
        let diff = differences(&foreign, &own, 5);
        assert_eq!(diff.len(), 1, "{diff:?}");
        assert!(diff[0].starts_with("contacts[0].clearance_m: "), "{diff:?}");
    }
}
