//! Campbell diagrams on anisotropic supports against a closed form, and the recovery
//! of a diagram from a spin whose eigenproblem fails.

use rub_model::{
    campbell_real, campbell_with, real_modes_and_shapes, Body, ModelError, RigidBody, Support,
    System, TrackLabel,
};

const MASS: f64 = 10.0;
const TRANSVERSE: f64 = 0.5;
const POLAR: f64 = 0.8;
const ARM: f64 = 0.2;
const KX: f64 = 1.0e6;
const KY: f64 = 2.0e6;

/// A rigid rotor, centre of mass at station 0, on two equal orthotropic supports at
/// ±ARM: translation and tilt decouple. Translation: `ω² = 2k/m` per axis. Tilt, with
/// `K = 2k·ARM²` per axis: `I_t² ω⁴ − (I_t (K_x + K_y) + I_p² Ω²) ω² + K_x K_y = 0`.
fn orthotropic_rigid_rotor() -> System {
    let mut rotor = Body::rigid(
        "rotor",
        RigidBody {
            mass: MASS,
            transverse_inertia: TRANSVERSE,
            polar_inertia: POLAR,
            cg_station: 0.0,
        },
    )
    .unwrap();
    for station in [-ARM, ARM] {
        let support = Support {
            stiffness_x: KX,
            stiffness_y: KY,
            damping_x: 0.0,
            damping_y: 0.0,
        };
        rotor.add_support(station, support).unwrap();
    }
    crate::common::beside_free_stator(rotor)
}

/// The four exact frequencies at spin `Ω`, in the order of the lines at `Ω = 0`
/// (lowest first): backward tilt, x translation, forward tilt, y translation.
fn exact(spin: f64) -> [f64; 4] {
    let (kx, ky) = (2.0 * KX * ARM * ARM, 2.0 * KY * ARM * ARM);
    let b = TRANSVERSE * (kx + ky) + (POLAR * spin).powi(2);
    let disc = (b * b - 4.0 * TRANSVERSE * TRANSVERSE * kx * ky).sqrt();
    let tilt = |sign: f64| ((b + sign * disc) / (2.0 * TRANSVERSE * TRANSVERSE)).sqrt();
    [
        tilt(-1.0),
        (2.0 * KX / MASS).sqrt(),
        tilt(1.0),
        (2.0 * KY / MASS).sqrt(),
    ]
}

fn spins() -> Vec<f64> {
    (0..=40).map(|idx| 25.0 * idx as f64).collect()
}

#[test]
fn tracked_lines_follow_the_closed_form_through_crossings_with_stable_labels() {
    let form = orthotropic_rigid_rotor().rotor_alone().real_form();
    let spins = spins();
    let campbell = campbell_real(&form, &spins).unwrap();
    // The forward tilt mode crosses both translation modes on this grid, so sorting by
    // frequency would switch lines there.
    assert!(exact(1000.0)[2] > exact(0.0)[3] && exact(0.0)[2] < exact(0.0)[3]);
    assert_eq!(campbell.tracks.n_lines, 4, "one line per mode");
    for (spin_idx, &spin) in spins.iter().enumerate() {
        let expected = exact(spin);
        for (line, frequency) in expected.iter().enumerate() {
            // Every line is continuous: it has a mode at every spin, Ω = 0 included.
            let mode = campbell
                .line_mode(spin_idx, line)
                .unwrap_or_else(|| panic!("line {line} has no mode at spin {spin}"));
            // An 8-state undamped eigenproblem: the eigensolver's relative error is
            // ~1e-14; 1e-9 leaves room and is far below the spacing of the branches
            // (≥ 1e-3 relative away from the crossings, which fall between grid spins).
            assert!(
                (mode.damped_frequency() / frequency - 1.0).abs() < 1e-9,
                "line {line} at spin {spin}: {} vs exact {frequency}",
                mode.damped_frequency()
            );
        }
    }
    // Labels: the translation modes are straight-line orbits (x or y alone) at every
    // spin; the tilt modes are straight lines at Ω = 0 and elliptical once gyroscopic
    // coupling acts, the rising one forward, the falling one backward, never flipping.
    for spin_idx in 0..spins.len() {
        for line in [1, 3] {
            assert_eq!(campbell.line_label(spin_idx, line), Some(TrackLabel::Mixed));
        }
    }
    assert_eq!(campbell.line_label(0, 0), Some(TrackLabel::Mixed));
    assert_eq!(campbell.line_label(0, 2), Some(TrackLabel::Mixed));
    let last = spins.len() - 1;
    assert_eq!(campbell.line_label(last, 0), Some(TrackLabel::Backward));
    assert_eq!(campbell.line_label(last, 2), Some(TrackLabel::Forward));
    for (line, wrong) in [(0, TrackLabel::Forward), (2, TrackLabel::Backward)] {
        for spin_idx in 0..spins.len() {
            assert_ne!(
                campbell.line_label(spin_idx, line),
                Some(wrong),
                "line {line} flips at spin {}",
                spins[spin_idx]
            );
        }
    }
    // A stationary model's lines are all `Stationary`.
    let stationary = campbell.clone().into_stationary();
    assert_eq!(stationary.line_label(last, 2), Some(TrackLabel::Stationary));
}

#[test]
fn a_spin_whose_eigenproblem_fails_is_missing_and_every_other_spin_is_kept() {
    let form = orthotropic_rigid_rotor().rotor_alone().real_form();
    let spins = spins();
    let whole = campbell_real(&form, &spins).unwrap();
    let failing = 17;
    let recovered = campbell_with("rotor", &spins, |spin| {
        if spin == spins[failing] {
            Err(ModelError::EigenFailed {
                what: "injected".into(),
                spin,
                size: 8,
            })
        } else {
            real_modes_and_shapes(&form, spin)
        }
    })
    .unwrap();
    assert_eq!(recovered.missing.len(), 1);
    assert_eq!(recovered.missing[0].index, failing);
    assert!(recovered.missing[0].reason.contains("injected"));
    for idx in 0..spins.len() {
        if idx == failing {
            assert!(recovered.modes[idx].is_empty());
            assert!((0..4).all(|line| recovered.line_mode(idx, line).is_none()));
        } else {
            assert_eq!(recovered.modes[idx], whole.modes[idx], "spin {idx} kept");
            // The lines resume after the gap: same modes on the same lines.
            for line in 0..4 {
                assert_eq!(recovered.line_mode(idx, line), whole.line_mode(idx, line));
            }
        }
    }
    // Any other error, or a failure at every spin, is still an error.
    let all_fail = campbell_with("rotor", &spins, |spin| {
        Err(ModelError::EigenFailed {
            what: "injected".into(),
            spin,
            size: 8,
        })
    });
    assert!(all_fail.is_err());
}
