//! The `rubsim branches` file of a model whose steady motions are periodic orbits
//! (anisotropic, unbalanced or gravity-loaded): the orbits traced in spin by shooting,
//! their Floquet multipliers and the crossings of the unit circle, as plain columns under
//! `/branches/periodic` (layout in `docs/output.md`).

use crate::h5::{
    write_matrix, write_root, write_string_attr, write_strings, write_vector, AtomicFile,
};
use crate::IoError;

/// One branch of periodic orbits as columns, one entry per point along it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PeriodicColumns {
    /// How it was seeded.
    pub seed: String,
    /// Why the continuation ended.
    pub stop: String,
    /// Spin `Ω` (rad/s).
    pub spin: Vec<f64>,
    /// Period `T` (s).
    pub period: Vec<f64>,
    /// Shooting closure `‖Φ_T(y₀) − y₀‖∞` over the state scales (1).
    pub closure: Vec<f64>,
    /// Whether the orbit is stable (1) or not (0).
    pub stable: Vec<f64>,
    /// Multipliers outside the unit circle.
    pub unstable_count: Vec<f64>,
    /// `|μ|` of the least-stable multiplier.
    pub least_stable_modulus: Vec<f64>,
    /// `arg μ` (rad) of the least-stable multiplier.
    pub least_stable_angle: Vec<f64>,
    /// Kind of the least-stable multiplier: fold, flip or neimark-sacker.
    pub least_stable_kind: Vec<String>,
    /// Number of multipliers per point.
    pub n_multipliers: usize,
    /// Real parts of every multiplier, `n_points × n_multipliers` row-major.
    pub multipliers_real: Vec<f64>,
    /// Imaginary parts, same layout.
    pub multipliers_imag: Vec<f64>,
    /// The state at `t = 0` of each orbit, `n_points × n_state` row-major (SI).
    pub n_state: usize,
    /// See `n_state`.
    pub state: Vec<f64>,
    /// Crossings: kind (fold, flip, neimark-sacker).
    pub crossing_kind: Vec<String>,
    /// Crossings: spin (rad/s).
    pub crossing_spin: Vec<f64>,
    /// Crossings: period (s).
    pub crossing_period: Vec<f64>,
    /// Crossings: `arg μ` (rad) of the crossing multiplier.
    pub crossing_angle: Vec<f64>,
    /// Crossings: 1 when refined, 0 when interpolated between two points.
    pub crossing_located: Vec<f64>,
    /// Stable segments: lowest and highest spin (rad/s), `n_segments × 2`.
    pub segment_spin: Vec<f64>,
    /// Stable segments: what ends each side, "start-end; finish-end".
    pub segment_ends: Vec<String>,
}

/// The whole periodic-branch content.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PeriodicContent {
    /// "periodic orbits by shooting".
    pub method: String,
    /// Why the model needs periodic orbits (anisotropic supports, unbalance, gravity).
    pub reasons: Vec<String>,
    /// "synchronous" (unbalance, `T = 2π/Ω`) or "autonomous" (free period).
    pub forcing: String,
    /// How `v_ε` was resolved.
    pub slip_rule: String,
    /// Integration steps per period of the shooting.
    pub steps_per_period: f64,
    /// The branches.
    pub branches: Vec<PeriodicColumns>,
}

/// Writes `content` into the open file (provenance already written).
pub fn write_periodic_branches(
    file: &AtomicFile,
    content: &PeriodicContent,
) -> Result<(), IoError> {
    write_root(file, |root| {
        write_string_attr(root, "method", &content.method)?;
        write_string_attr(root, "slip_rule", &content.slip_rule)?;
        let group = root.create_group("branches")?.create_group("periodic")?;
        write_string_attr(&group, "method", &content.method)?;
        write_string_attr(&group, "forcing", &content.forcing)?;
        write_strings(&group, "reasons", &content.reasons)?;
        write_vector(&group, "steps_per_period", &[content.steps_per_period], "1")?;
        for (idx, branch) in content.branches.iter().enumerate() {
            write_branch(&group.create_group(&format!("{idx}"))?, branch)?;
        }
        Ok(())
    })
}

fn write_branch(g: &hdf5::Group, branch: &PeriodicColumns) -> hdf5::Result<()> {
    let n = branch.spin.len();
    write_string_attr(g, "seed", &branch.seed)?;
    write_string_attr(g, "stop", &branch.stop)?;
    for (name, values, units) in [
        ("spin", &branch.spin, "rad/s"),
        ("period", &branch.period, "s"),
        ("closure", &branch.closure, "1"),
        ("stable", &branch.stable, "1"),
        ("unstable_count", &branch.unstable_count, "1"),
        ("least_stable_modulus", &branch.least_stable_modulus, "1"),
        ("least_stable_angle", &branch.least_stable_angle, "rad"),
    ] {
        write_vector(g, name, values, units)?;
    }
    write_strings(g, "least_stable_kind", &branch.least_stable_kind)?;
    let m = branch.n_multipliers;
    write_matrix(g, "multipliers_real", n, m, &branch.multipliers_real, "1")?;
    write_matrix(g, "multipliers_imag", n, m, &branch.multipliers_imag, "1")?;
    write_matrix(g, "state", n, branch.n_state, &branch.state, "SI")?;
    let c = g.create_group("crossings")?;
    write_strings(&c, "kind", &branch.crossing_kind)?;
    write_vector(&c, "spin", &branch.crossing_spin, "rad/s")?;
    write_vector(&c, "period", &branch.crossing_period, "s")?;
    write_vector(&c, "angle", &branch.crossing_angle, "rad")?;
    write_vector(&c, "located", &branch.crossing_located, "1")?;
    let s = g.create_group("stable_segments")?;
    let k = branch.segment_ends.len();
    write_matrix(&s, "spin", k, 2, &branch.segment_spin, "rad/s")?;
    write_strings(&s, "ends", &branch.segment_ends)
}
