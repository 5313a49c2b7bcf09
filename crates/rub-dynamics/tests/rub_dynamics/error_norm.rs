//! Error norms in each state's own units (docs/config.md "Tolerances") on the beam
//! rotor/casing of `banded_beam.rs` (56 coordinates, two seals, R = 10 mm, C = 0.1 mm):
//!
//! * the absolute tolerance of each component follows the documented rule, checked
//!   against an independent computation from the real form's coordinate pairs (full) and
//!   from the reduction basis `Φ` (reduced, static-correction vectors included);
//! * which components dominate the error norm of BDF with one `atol` for every component
//!   and with each in its own units ([`error_shares`]), printed per group
//!   (`cargo test -p rub-dynamics --test rub_dynamics error_norm:: -- --nocapture`).

use rub_dynamics::{
    absolute_tolerances, error_shares, EquationsOfMotion, IntegratorOptions, Method, NormalDamping,
    OdeSystem, Reduction,
};
use rub_model::{ReductionBasis, System};

use crate::common;
use common::beam::elastic_law;

const SPIN: f64 = 5.0;
const RADIUS: f64 = 0.01;
const CLEARANCE: f64 = 1e-4;

/// The beam at [`SPIN`] with seals of `k_c = 1e9` N/m, `α = 10` s/m and tanh friction of
/// slip scale 3e-5 m/s, in the coordinates of `reduction`.
fn model(system: &System, reduction: Reduction) -> EquationsOfMotion {
    let law = elastic_law(1e9, NormalDamping::FixedAlpha { alpha: 10.0 }, 3e-5);
    common::beam::model(system, law, SPIN, reduction)
}

/// Physical displacement per unit physical coordinate: 1 m/m for a displacement, R for
/// a rotation (the rule of docs/config.md), from the real form's pairs.
fn physical_lengths(system: &System) -> Vec<f64> {
    let form = system.coupled().real_form();
    let mut lengths = vec![1.0; form.n_dofs()];
    for pair in &form.pairs {
        if pair.y_sign < 0.0 {
            lengths[pair.x_plane] = RADIUS;
            lengths[pair.y_plane] = RADIUS;
        }
    }
    lengths
}

#[test]
fn full_model_tolerances_are_in_metres_radians_and_their_rates() {
    let system = common::beam::system(true, CLEARANCE, 0.2);
    let model = model(&system, Reduction::Full);
    let n = model.n_coordinates();
    let state = vec![0.0; 2 * n];
    let atol = 1e-10;
    let absolute = absolute_tolerances(&model, 0.0, &state, atol);
    // The reference frequency |Ω| R/C, the fastest precession of a rub orbit.
    let frequency = SPIN * RADIUS / CLEARANCE;
    let lengths = physical_lengths(&system);
    let rotations = lengths.iter().filter(|l| **l != 1.0).count();
    assert_eq!(
        rotations,
        n / 2,
        "a beam node has two displacements, two rotations"
    );
    for (j, length) in lengths.iter().enumerate() {
        // Exact up to the rounding of one division and one product.
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b;
        assert!(close(absolute[j], atol / length), "q[{j}]: {}", absolute[j]);
        assert!(
            close(absolute[n + j], atol * frequency / length),
            "v[{j}]: {}",
            absolute[n + j]
        );
    }
}

#[test]
fn reduced_coordinates_are_weighted_by_the_displacement_they_produce() {
    let system = common::beam::system(true, CLEARANCE, 0.2);
    let model = model(
        &system,
        Reduction::Modal {
            cutoff: 2e4,
            basis: ReductionBasis::StaticCorrected { order: 1 },
        },
    );
    let n = model.n_coordinates();
    let phi = model
        .reduction_basis()
        .expect("a reduced model has a basis")
        .clone();
    let lengths = physical_lengths(&system);
    let atol = 1e-10;
    let absolute = absolute_tolerances(&model, 0.0, &vec![0.0; 2 * n], atol);
    let frequency = SPIN * RADIUS / CLEARANCE;
    for j in 0..n {
        // ℓ_j = max_i |Φ_ij| ℓ_i: the largest displacement (m) one unit of η_j produces.
        let length = (0..phi.nrows())
            .map(|i| (phi[(i, j)] * lengths[i]).abs())
            .fold(0.0, f64::max);
        assert!(length > 0.0);
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b;
        assert!(close(absolute[j], atol / length), "η[{j}]");
        assert!(close(absolute[n + j], atol * frequency / length), "η̇[{j}]");
    }
}

/// Group shares `[displacements, rotations, velocities, angular velocities]`.
fn groups(system: &System, shares: &[f64]) -> [f64; 4] {
    let lengths = physical_lengths(system);
    let n = lengths.len();
    let mut out = [0.0; 4];
    for (j, length) in lengths.iter().enumerate() {
        let rotation = usize::from(*length != 1.0);
        out[rotation] += shares[j];
        out[2 + rotation] += shares[n + j];
    }
    out
}

#[test]
fn error_shares_by_state_kind() {
    let system = common::beam::system(true, CLEARANCE, 0.2);
    let mut model = model(&system, Reduction::Full);
    let n = model.n_coordinates();
    // The rotor pressed 1.2 C into both seals with a forward whirl velocity (as
    // `banded_beam.rs`), stator at rest.
    let form = system.coupled().real_form();
    let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
    for (idx, pair) in form.pairs.iter().enumerate() {
        if idx < system.rotor().n_dofs() && pair.y_sign > 0.0 {
            q[pair.x_plane] = 1.2 * CLEARANCE;
            v[pair.y_plane] = 1.2 * CLEARANCE * 500.0;
        }
    }
    let start = model.state_from_physical(&q, &v).unwrap();
    let rtol = 1e-4;
    let options = IntegratorOptions {
        method: Method::Bdf,
        relative_tolerance: rtol,
        absolute_tolerance: 1e-2 * rtol * CLEARANCE,
        ..IntegratorOptions::default()
    };
    assert_eq!(model.dimension(), 2 * n);
    let mut report = Vec::new();
    for own_units in [false, true] {
        let (stats, shares) =
            error_shares(&mut model, 0.0, &start, 2e-3, &options, own_units).unwrap();
        let total: f64 = shares.iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "shares sum to {total}");
        let [disp, rot, vel, ang] = groups(&system, &shares);
        println!(
            "{}: {} steps; share of the error norm: displacements {disp:.3}, rotations \
             {rot:.3}, velocities {vel:.3}, angular velocities {ang:.3}",
            if own_units { "own units" } else { "one atol " },
            stats.steps
        );
        report.push((stats.steps, [disp, rot, vel, ang]));
    }
    let (one_atol, own) = (report[0], report[1]);
    // With one atol (m) for every component, the angular velocities (rad/s) carry most
    // of the norm, as measured on the study case: an error the contact does not feel.
    assert!(one_atol.1[3] > 0.5, "one atol: {:?}", one_atol.1);
    // In their own units (rad/s held to atol·ω_ref/R, 5e4 × looser) their share falls
    // (0.80 → 0.69 measured) but stays the largest: the norm follows the casing's lightly
    // damped modes at 0.7–1.5e5 rad/s, whose BDF error is set by their stability at
    // high order, not by the tolerance of any one component.
    assert!(own.1[3] < one_atol.1[3], "own units: {:?}", own.1);
    assert!(
        own.0 <= one_atol.0,
        "own units take {} steps > {}",
        own.0,
        one_atol.0
    );
}
