//! The banded mass form of the equations of motion on a beam model: a
//! Timoshenko shaft in a Timoshenko casing (8 + 4 elements, 56 coordinates) with two
//! seals, pressed into both so the contact terms count.
//!
//! * the right-hand side equals an independent dense evaluation
//!   `q̈ = M⁻¹(−K q − (C + ΩG) q̇ + Σ Bᵀ F_c)` (nalgebra LU of the assembled `M`, contact
//!   force from [`contact_force`] on `d = B q`) to 1e-9 relative: both are backward-stable
//!   solves with `M` (condition number ≈ 1e5 here), so they agree to `κ ε ≈ 1e-11`;
//! * the dense Jacobian (the mass form's `∂F/∂y` times `M⁻¹` column by column) matches
//!   central differences of the right-hand side;
//! * the implicit methods run on it: BDF and RODAS4 over 0.2 ms agree with DP5 at rtol 1e-9
//!   on the contact forces.

use nalgebra::DVector;
use rub_dynamics::{contact_force, ContactGeometry, ContactKinematics, Method, OdeSystem};
use rub_model::System;

use crate::common;
use common::beam::{pressed_forces, pressed_law, pressed_model, pressed_state, PRESSED_SPIN};

/// The beam rotor/casing with damping, clearance 1e-4 m and μ = 0.2.
fn system() -> System {
    common::beam::system(true, 1e-4, 0.2)
}

#[test]
fn banded_right_hand_side_equals_the_dense_evaluation() {
    let system = system();
    let mut model = pressed_model(&system);
    let state = pressed_state(&system, &model);
    let form = system.coupled().real_form();
    let n = form.n_dofs();
    assert_eq!(n, 56);
    let band = model
        .mass_band()
        .expect("a beam model takes the banded mass form");
    // 4 coordinates per node, coupled node to node and across the seals and bearings.
    assert!(
        band.mass.lower() <= 20,
        "half-bandwidth {}",
        band.mass.lower()
    );
    let mut derivative = vec![0.0; 2 * n];
    model.rhs(0.0, &state, &mut derivative);
    let q = DVector::from_column_slice(&state[..n]);
    let v = DVector::from_column_slice(&state[n..]);
    let mut force =
        -(&form.stiffness * &q) - (&form.damping + PRESSED_SPIN * &form.gyroscopic) * &v;
    let relative_x = &form.rotor_contact_x - &form.stator_contact_x;
    let relative_y = &form.rotor_contact_y - &form.stator_contact_y;
    let mut pressed = 0;
    for contact in 0..2 {
        let (bx, by) = (relative_x.row(contact), relative_y.row(contact));
        let kinematics = ContactKinematics {
            displacement: [(bx * &q)[0], (by * &q)[0]],
            velocity: [(bx * &v)[0], (by * &v)[0]],
            spin: PRESSED_SPIN,
            bristle: 0.0,
        };
        let geometry = ContactGeometry {
            radius: 0.01,
            clearance: 1e-4,
            friction_coefficient: 0.2,
        };
        let response = contact_force(&pressed_law(), &geometry, &kinematics);
        if response.normal_force > 0.0 {
            pressed += 1;
            force += bx.transpose() * response.force[0] + by.transpose() * response.force[1];
        }
    }
    assert_eq!(pressed, 2, "both seals in contact");
    let expected = form.mass.clone().lu().solve(&force).unwrap();
    let scale = expected.amax();
    for row in 0..n {
        assert_eq!(derivative[row], state[n + row]);
        let got = derivative[n + row];
        assert!(
            (got - expected[row]).abs() <= 1e-9 * scale,
            "q̈[{row}] {got} vs {}",
            expected[row]
        );
    }
}

#[test]
fn banded_dense_jacobian_matches_differences() {
    let system = system();
    let mut model = pressed_model(&system);
    let state = pressed_state(&system, &model);
    let dim = model.dimension();
    // Central differences with a step 1e-4 of the state's scale: truncation
    // O(h² f''') and rounding ε|f|/h both far below 1e-6 of the largest entry.
    let step = |col: usize| if col < dim / 2 { 1e-8 } else { 1e-5 };
    let (jacobian, differences) = common::jacobian_and_differences(&mut model, &state, step);
    let scale = jacobian.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (idx, (analytic, numeric)) in jacobian.iter().zip(&differences).enumerate() {
        let (row, col) = (idx / dim, idx % dim);
        assert!(
            (numeric - analytic).abs() <= 1e-6 * scale,
            "J[{row},{col}] {analytic} vs {numeric}"
        );
    }
}

#[test]
fn implicit_methods_on_the_band_agree_with_dormand_prince() {
    let system = system();
    let run = |method: Method| pressed_forces(&system, method, 1e-9, 1e-13);
    let (reference, _) = run(Method::DormandPrince);
    let peak = reference
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(peak > 1.0, "the seals carry load: peak N {peak}");
    for method in [Method::Bdf, Method::Rodas] {
        let (normal, stats) = run(method);
        assert!(stats.factorisations > 0 && stats.jacobian_calls > 0);
        // rtol 1e-9 on states of ~1e-4 m with k_c = 1e8: a force error of
        // 1e-9·1e-4·1e8 = 1e-5 N per unit of accumulated error; 1e-4 of the peak leaves
        // room for the global error growth over 0.2 ms (several contact periods).
        for (a, b) in normal.iter().flatten().zip(reference.iter().flatten()) {
            assert!(
                (a - b).abs() <= 1e-4 * peak,
                "{method:?}: N {a} vs DP5 {b} (peak {peak})"
            );
        }
    }
}
