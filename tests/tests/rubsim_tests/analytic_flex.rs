//! The compliant analytic whirl scan on the flexible rotor/casing study case: the spin ↔
//! normal-force fixed point of a gyroscopic, compliant model must converge at every
//! precession of the scan, so the study's flexible sweep gets its analytic window.

use std::path::Path;

use rub_analytic::{whirl_point, whirl_scan, ContactLaw, RubModel, WhirlRequest, WhirlScan};

/// The contact stiffness of `configs/study/flex.toml` (N/m).
const CONTACT_STIFFNESS: f64 = 1.0e9;

fn model(law: ContactLaw) -> RubModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/study/flex.toml");
    let case = rub_config::load_case(&path).unwrap_or_else(|e| panic!("study/flex.toml: {e}"));
    RubModel::new(&case.system, law).unwrap()
}

/// The study's in-phase scan: 400 points over `W ∈ [50, 3000]` rad/s.
fn scan(model: &RubModel) -> WhirlScan {
    let request = WhirlRequest {
        min_backward_precession: 50.0,
        max_backward_precession: 3000.0,
        points: 400,
        phases: vec![0.0, 0.0],
    };
    whirl_scan(model, &request)
        .unwrap_or_else(|e| panic!("{e}"))
        .scan()
        .expect("equal R/C: whirl is possible")
        .clone()
}

#[test]
fn compliant_scan_of_the_flexible_case_converges_everywhere() {
    let rigid = scan(&model(ContactLaw::Rigid));
    let compliant_model = model(ContactLaw::Linear {
        stiffness: CONTACT_STIFFNESS,
    });
    // Before the fix the spin fixed point cycled at its rounding floor at this grid
    // point (W = 1262.53 rad/s) and the whole scan failed.
    let compliant = scan(&compliant_model);
    let contact = &compliant_model.contacts()[0];
    let mut probes = vec![1262.531328320802];
    assert_eq!(
        compliant.bands.len(),
        rigid.bands.len(),
        "one compliant band per rigid band"
    );
    for (soft, hard) in compliant.bands.iter().zip(&rigid.bands) {
        for (soft_edge, hard_edge) in [(soft.lower, hard.lower), (soft.upper, hard.upper)] {
            let w = soft_edge.backward_precession;
            probes.push(w);
            let point = whirl_point(&compliant_model, w, &[0.0, 0.0]).unwrap();
            // The spring's share of the contact displacement, δ/C = N/(k_c C), is the
            // small parameter of the compliant correction: the edge moves by O(δ/C).
            let deflection = point.forces.normal_force[0] / (CONTACT_STIFFNESS * contact.clearance);
            let shift = (w - hard_edge.backward_precession).abs() / hard_edge.backward_precession;
            assert!(
                shift <= 10.0 * deflection,
                "edge {w}: shift {shift:e} against δ/C = {deflection:e}"
            );
        }
    }
    for w in probes {
        let point = whirl_point(&compliant_model, w, &[0.0, 0.0]).unwrap();
        let forces = &point.forces;
        // The fixed point's defining equation, from the normal force the solve returns:
        // Ω = W (C + N/k_c)/R. Its rounding floor is 9.5e-13 (see model.rs).
        let displacement = contact.clearance + forces.normal_force[0] / CONTACT_STIFFNESS;
        let rolling = w * displacement / contact.radius;
        let residual = (forces.spin - rolling).abs() / rolling;
        assert!(residual <= 1e-11, "W = {w}: Ω residual {residual:e}");
    }
}
