//! Natural frequencies of the element library against closed forms: beams, the
//! Jeffcott rotor, gyroscopic splitting, and real-versus-complex assembly.

use crate::common::beside_free_stator;
use nalgebra::DMatrix;
use num_complex::Complex64;
use rub_model::{
    complex_modes, real_modes, BeamElement, BeamTheory, Body, ComplexForm, ContactStation,
    Coupling, Disk, Material, RigidBody, ShaftSegment, Support, System, WhirlDirection,
};

const STEEL: Material = Material {
    youngs_modulus: 2.0e11,
    shear_modulus: 2.0e11 / (2.0 * 1.3),
    density: 7800.0,
};

fn shaft(
    length: f64,
    diameter: f64,
    elements: usize,
    theory: BeamTheory,
    material: Material,
) -> Body {
    Body::shaft(
        "shaft",
        0.0,
        &[ShaftSegment {
            element: BeamElement {
                length,
                outer_diameter: diameter,
                inner_diameter: 0.0,
                material,
                theory,
            },
            elements,
        }],
    )
    .unwrap()
}

/// Complex form of a lone body with `w = 0` imposed at `pinned` stations and `θ = 0`
/// too at `clamped` ones (constraints are exact, through a null-space basis).
fn constrained_form(body: &Body, pinned: &[f64], clamped: &[f64]) -> ComplexForm {
    let system = beside_free_stator(body.clone());
    let form = system.rotor_alone().complex_form().unwrap();
    let n = form.n_dofs();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for &station in pinned.iter().chain(clamped) {
        rows.push(body.station_map(station).unwrap().iter().copied().collect());
    }
    for &station in clamped {
        let map = body.station_map(station).unwrap();
        let displacement = map.iter().position(|v| *v == 1.0).unwrap();
        let mut row = vec![0.0; n];
        row[displacement + 1] = 1.0;
        rows.push(row);
    }
    let constraint = DMatrix::from_fn(rows.len(), n, |r, c| rows[r][c]);
    form.constrained(&constraint, "constrained")
}

fn forward_frequencies(form: &ComplexForm, spin: f64) -> Vec<f64> {
    complex_modes(form, spin)
        .unwrap()
        .into_iter()
        .filter(|mode| mode.direction == WhirlDirection::Forward)
        .map(|mode| mode.precession)
        .collect()
}

#[test]
fn simply_supported_euler_bernoulli_beam_first_three_modes_within_a_tenth_of_a_percent() {
    // ω_n = (nπ/L)² √(EI/(ρA)) (Euler–Bernoulli, pinned–pinned).
    let (length, diameter) = (1.0, 0.02);
    let body = shaft(length, diameter, 20, BeamTheory::EulerBernoulli, STEEL);
    let form = constrained_form(&body, &[0.0, length], &[]);
    let frequencies = forward_frequencies(&form, 0.0);
    let area = std::f64::consts::PI * diameter * diameter / 4.0;
    let inertia = std::f64::consts::PI * diameter.powi(4) / 64.0;
    for n in 1..=3 {
        let exact = (n as f64 * std::f64::consts::PI / length).powi(2)
            * (STEEL.youngs_modulus * inertia / (STEEL.density * area)).sqrt();
        let error = (frequencies[n - 1] - exact).abs() / exact;
        // Cubic Hermite elements converge as h⁴: 20 elements leave < 1e-5 on mode 3.
        assert!(
            error < 1e-3,
            "mode {n}: {} vs {exact} ({error:e})",
            frequencies[n - 1]
        );
    }
}

/// Exact Timoshenko pinned–pinned frequencies for `w = W sin kx, θ = Θ cos kx`:
/// `(κGAk² − ρAω²)(EIk² + κGA − ρIω²) − (κGAk)² = 0`, the lower root in ω².
fn timoshenko_exact(k: f64, element: &BeamElement) -> f64 {
    let kga = element.shear_coefficient() * element.material.shear_modulus * element.area();
    let ei = element.material.youngs_modulus * element.second_moment();
    let rho_a = element.material.density * element.area();
    let rho_i = element.material.density * element.second_moment();
    // a ω⁴ + b ω² + c = 0
    let a = rho_a * rho_i;
    let b = -(rho_a * (ei * k * k + kga) + rho_i * kga * k * k);
    let c = kga * k * k * (ei * k * k + kga) - (kga * k).powi(2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    ((-b - disc) / (2.0 * a)).sqrt()
}

#[test]
fn timoshenko_shear_correction_lowers_frequencies_by_the_exact_amount() {
    // A stubby beam, L/D = 5, where shear and rotary inertia matter (several percent).
    let (length, diameter) = (0.5, 0.1);
    let timoshenko = shaft(length, diameter, 80, BeamTheory::Timoshenko, STEEL);
    let bernoulli = shaft(length, diameter, 40, BeamTheory::EulerBernoulli, STEEL);
    let f_t = forward_frequencies(&constrained_form(&timoshenko, &[0.0, length], &[]), 0.0);
    let f_b = forward_frequencies(&constrained_form(&bernoulli, &[0.0, length], &[]), 0.0);
    let element = BeamElement {
        length,
        outer_diameter: diameter,
        inner_diameter: 0.0,
        material: STEEL,
        theory: BeamTheory::Timoshenko,
    };
    for n in 1..=3 {
        let k = n as f64 * std::f64::consts::PI / length;
        let exact = timoshenko_exact(k, &element);
        let exact_correction = 1.0 - exact / f_b[n - 1];
        let fe_correction = 1.0 - f_t[n - 1] / f_b[n - 1];
        // Direction: shear and rotary inertia soften the beam.
        assert!(f_t[n - 1] < f_b[n - 1]);
        // Size: the FE correction matches the exact one to 1 % of itself.
        assert!(
            (fe_correction - exact_correction).abs() < 0.01 * exact_correction,
            "mode {n}: correction {fe_correction} vs exact {exact_correction}"
        );
        // The Friedman–Kosmatka element converges as h² in frequency (its rotation field is
        // one order below its displacement field): measured 2.1e-4 on mode 2 at 40 elements,
        // 5.2e-5 at 80, and 2.0e-4 on mode 3 at 80; allow 3e-4 with 80 elements.
        assert!(
            (f_t[n - 1] - exact).abs() / exact < 3e-4,
            "mode {n}: {} vs {exact}",
            f_t[n - 1]
        );
    }
    // The first-mode correction of an L/D = 5 beam is a few percent.
    assert!((0.01..0.1).contains(&(1.0 - f_t[0] / f_b[0])));
}

#[test]
fn jeffcott_rotor_critical_speed_is_sqrt_of_48ei_over_ml3() {
    // Disk at midspan of a pinned–pinned shaft whose own mass is 2.5e-5 of the disk's.
    // Two cubic elements hold the exact static deflection shape, so the FE result is
    // Rayleigh's quotient, m_eff = m + (17/35) m_shaft, to second order in the mass
    // ratio (6e-10 here).
    let (length, diameter, disk_mass) = (0.8, 0.02, 10.0);
    let light = Material {
        density: 1.0,
        ..STEEL
    };
    let mut body = shaft(length, diameter, 2, BeamTheory::EulerBernoulli, light);
    body.add_disk(
        length / 2.0,
        Disk {
            mass: disk_mass,
            diametral_inertia: 0.0,
            polar_inertia: 0.0,
        },
    )
    .unwrap();
    let form = constrained_form(&body, &[0.0, length], &[]);
    let inertia = std::f64::consts::PI * diameter.powi(4) / 64.0;
    let shaft_mass = light.density * std::f64::consts::PI * diameter * diameter / 4.0 * length;
    let exact = (48.0 * STEEL.youngs_modulus * inertia
        / ((disk_mass + 17.0 / 35.0 * shaft_mass) * length.powi(3)))
    .sqrt();
    // With no gyroscopic coupling the critical speed equals the natural frequency
    // at every spin; check it at zero and at the critical speed itself.
    for spin in [0.0, exact] {
        let first = forward_frequencies(&form, spin)[0];
        assert!((first - exact).abs() / exact < 1e-8, "{first} vs {exact}");
    }
}

/// Roots in ω of `(k11 − mω²)(k22 − I_dω² + I_pΩω) − k12²` by bracketing on a grid and bisection.
fn cantilever_roots(k: [[f64; 2]; 2], mass: f64, i_d: f64, i_p: f64, spin: f64) -> Vec<f64> {
    let f = |w: f64| {
        (k[0][0] - mass * w * w) * (k[1][1] - i_d * w * w + i_p * spin * w) - k[0][1] * k[1][0]
    };
    let mut roots = Vec::new();
    let (lo, hi, steps) = (-5000.0, 5000.0, 200_000);
    let mut previous = lo;
    for step in 1..=steps {
        let w = lo + (hi - lo) * step as f64 / steps as f64;
        if f(previous).signum() != f(w).signum() {
            let (mut a, mut b) = (previous, w);
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if f(a).signum() == f(mid).signum() {
                    a = mid
                } else {
                    b = mid
                }
            }
            roots.push(0.5 * (a + b));
        }
        previous = w;
    }
    roots
}

#[test]
fn gyroscopic_splitting_of_a_disk_on_a_massless_cantilever() {
    let (length, diameter) = (0.3, 0.02);
    let disk = Disk {
        mass: 5.0,
        diametral_inertia: 0.02,
        polar_inertia: 0.04,
    };
    let massless = Material {
        density: 0.0,
        ..STEEL
    };
    let mut body = shaft(length, diameter, 1, BeamTheory::EulerBernoulli, massless);
    body.add_disk(length, disk).unwrap();
    let form = constrained_form(&body, &[], &[0.0]);
    let ei = STEEL.youngs_modulus * std::f64::consts::PI * diameter.powi(4) / 64.0;
    let l = length;
    // Tip stiffness: inverse of the flexibility [[L³/3EI, L²/2EI], [L²/2EI, L/EI]].
    let k = [
        [12.0 * ei / l.powi(3), -6.0 * ei / l.powi(2)],
        [-6.0 * ei / l.powi(2), 4.0 * ei / l],
    ];
    for spin in [0.0, 300.0, 1500.0] {
        let exact = cantilever_roots(
            k,
            disk.mass,
            disk.diametral_inertia,
            disk.polar_inertia,
            spin,
        );
        assert_eq!(exact.len(), 4, "two forward and two backward roots");
        let mut computed: Vec<f64> = complex_modes(&form, spin)
            .unwrap()
            .iter()
            .map(|m| m.precession)
            .collect();
        computed.sort_by(f64::total_cmp);
        for (c, e) in computed.iter().zip(&exact) {
            assert!((c - e).abs() < 1e-6 * e.abs(), "spin {spin}: {c} vs {e}");
        }
        if spin > 0.0 {
            // Gyroscopic stiffening: forward modes above, backward below their Ω = 0 values.
            let rest = cantilever_roots(
                k,
                disk.mass,
                disk.diametral_inertia,
                disk.polar_inertia,
                0.0,
            );
            assert!(exact[3] > rest[3] && exact[0].abs() < rest[0].abs());
        }
    }
}

/// A flexible rotor with a disk, on bearings in a flexible casing, two contacts.
fn flexible_system(anisotropic: bool) -> System {
    let mut rotor = Body::shaft(
        "rotor",
        0.0,
        &[ShaftSegment {
            element: BeamElement {
                length: 1.0,
                outer_diameter: 0.05,
                inner_diameter: 0.0,
                material: STEEL,
                theory: BeamTheory::Timoshenko,
            },
            elements: 8,
        }],
    )
    .unwrap();
    rotor
        .add_disk(
            0.5,
            Disk {
                mass: 20.0,
                diametral_inertia: 0.2,
                polar_inertia: 0.4,
            },
        )
        .unwrap();
    let mut stator = Body::shaft(
        "casing",
        0.0,
        &[ShaftSegment {
            element: BeamElement {
                length: 1.0,
                outer_diameter: 0.3,
                inner_diameter: 0.26,
                material: STEEL,
                theory: BeamTheory::Timoshenko,
            },
            elements: 4,
        }],
    )
    .unwrap();
    let ground = if anisotropic {
        Support {
            stiffness_x: 2e7,
            stiffness_y: 3e7,
            damping_x: 2e3,
            damping_y: 2e3,
        }
    } else {
        Support::isotropic(2e7, 2e3)
    };
    stator.add_support(0.0, ground).unwrap();
    stator.add_support(1.0, ground).unwrap();
    let bearing = Support::isotropic(5e7, 1e3);
    let couplings = vec![
        Coupling {
            rotor_station: 0.0,
            stator_station: 0.0,
            support: bearing,
        },
        Coupling {
            rotor_station: 1.0,
            stator_station: 1.0,
            support: bearing,
        },
    ];
    let contacts = vec![
        ContactStation {
            name: "seal-1".into(),
            rotor_station: 0.25,
            stator_station: 0.25,
            radius: 0.025,
            clearance: 2e-4,
            friction_coefficient: 0.2,
        },
        ContactStation {
            name: "seal-2".into(),
            rotor_station: 0.75,
            stator_station: 0.75,
            radius: 0.025,
            clearance: 2e-4,
            friction_coefficient: 0.2,
        },
    ];
    System::new(rotor, stator, couplings, contacts).unwrap()
}

#[test]
fn real_and_complex_assemblies_have_the_same_eigenvalues() {
    let assembly = flexible_system(false).coupled();
    let complex = assembly.complex_form().unwrap();
    let real = assembly.real_form();
    for spin in [0.0, 500.0, 2000.0] {
        let from_complex = complex_modes(&complex, spin).unwrap();
        let from_real = real_modes(&real, spin).unwrap();
        // Every complex-form eigenvalue appears in the real spectrum (or as its conjugate,
        // which belongs to the same real motion), and every real-form eigenvalue appears
        // in the complex spectrum (or its conjugate): the two spectra are the same set.
        for mode in &from_real {
            let nearest = from_complex
                .iter()
                .map(|m| {
                    (m.eigenvalue - mode.eigenvalue)
                        .norm()
                        .min((m.eigenvalue.conj() - mode.eigenvalue).norm())
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-7 * mode.eigenvalue.norm().max(1.0),
                "spin {spin}: {} not found ({nearest:e})",
                mode.eigenvalue
            );
        }
        for mode in &from_complex {
            let target = if mode.eigenvalue.im >= 0.0 {
                mode.eigenvalue
            } else {
                mode.eigenvalue.conj()
            };
            let nearest = from_real
                .iter()
                .map(|m| (m.eigenvalue - target).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-7 * target.norm().max(1.0),
                "spin {spin}: {target} not found ({nearest:e})"
            );
        }
        // Directions agree where the real form can tell them apart (spin > 0).
        if spin > 0.0 {
            for mode in from_real
                .iter()
                .filter(|m| m.direction != WhirlDirection::NonOscillatory)
                .take(8)
            {
                let twin = from_complex
                    .iter()
                    .min_by(|a, b| {
                        let da = (Complex64::new(a.eigenvalue.re, a.eigenvalue.im.abs())
                            - mode.eigenvalue)
                            .norm();
                        let db = (Complex64::new(b.eigenvalue.re, b.eigenvalue.im.abs())
                            - mode.eigenvalue)
                            .norm();
                        da.total_cmp(&db)
                    })
                    .unwrap();
                assert_eq!(
                    twin.direction, mode.direction,
                    "spin {spin}, λ = {}",
                    mode.eigenvalue
                );
            }
        }
    }
}

#[test]
fn anisotropic_supports_are_rejected_by_the_complex_form_only() {
    let assembly = flexible_system(true).coupled();
    let message = assembly.complex_form().unwrap_err().to_string();
    assert_eq!(message, "system: stiffness differs between x and y (anisotropic); the complex isotropic form needs equal values (use the real form)");
    let modes = real_modes(&assembly.real_form(), 1000.0).unwrap();
    assert!(
        modes.iter().all(|m| m.eigenvalue.re < 0.0),
        "damped supports: every mode decays"
    );
}

#[test]
fn rigid_rotor_nutation_is_ip_omega_over_it() {
    // A free rigid rotor alone: zero-frequency rigid-body modes plus the forward
    // nutation at ω = I_p Ω / I_t (about the CG).
    let rigid = RigidBody {
        mass: 2.0,
        transverse_inertia: 0.01,
        polar_inertia: 0.004,
        cg_station: 0.05,
    };
    let system = beside_free_stator(Body::rigid("rotor", rigid).unwrap());
    let form = system.rotor_alone().complex_form().unwrap();
    let spin = 1000.0;
    let nutation: Vec<f64> = complex_modes(&form, spin)
        .unwrap()
        .iter()
        .filter(|m| m.direction == WhirlDirection::Forward)
        .map(|m| m.precession)
        .collect();
    assert_eq!(nutation.len(), 1);
    assert!((nutation[0] - 0.004 * spin / 0.01).abs() < 1e-6 * nutation[0]);
}

#[test]
fn station_rows_of_the_real_form_match_its_contact_maps() {
    let system = flexible_system(false);
    let coupled = system.coupled();
    let real = coupled.real_form();
    for (idx, contact) in system.contacts().iter().enumerate() {
        let (row_x, row_y) =
            coupled.real_rows(&system.rotor_station_map(contact.rotor_station).unwrap());
        assert_eq!(row_x.transpose(), real.rotor_contact_x.row(idx));
        assert_eq!(row_y.transpose(), real.rotor_contact_y.row(idx));
    }
    // A rigid body's station map carries the tilt: z(s) = z + s ψ, so x(s) = x + s β_y and
    // y(s) = y − s β_x (physics.md §1).
    let rigid = RigidBody {
        mass: 1.0,
        transverse_inertia: 0.1,
        polar_inertia: 0.0,
        cg_station: 0.0,
    };
    let system = beside_free_stator(Body::rigid("r", rigid).unwrap());
    let (row_x, row_y) = system
        .coupled()
        .real_rows(&system.rotor_station_map(0.5).unwrap());
    // Real coordinates [x, y, β_x, β_y, x_s, y_s].
    assert_eq!(row_x.as_slice(), &[1.0, 0.0, 0.0, 0.5, 0.0, 0.0]);
    assert_eq!(row_y.as_slice(), &[0.0, 1.0, -0.5, 0.0, 0.0, 0.0]);
}

/// A rotor mass of 1e-300 kg on a 1 N/m support overflows `M⁻¹K` into NaN eigenvalues;
/// the eigenproblem refuses them with an error rather than listing them as "no oscillatory
/// modes".
#[test]
fn non_finite_eigenvalues_are_an_error_not_a_result() {
    let mut rotor = Body::point_mass("rotor", 1e-300).unwrap();
    rotor
        .add_support(0.0, Support::isotropic(1.0, 0.02))
        .unwrap();
    let system = beside_free_stator(rotor);
    let form = system.rotor_alone().complex_form().unwrap();
    let message = complex_modes(&form, 0.0).unwrap_err().to_string();
    assert!(
        message.contains("is not finite") && message.contains("scales are too far apart"),
        "{message}"
    );
    // A well-scaled mass on the same support still solves: sqrt(k/m) = 1 rad/s.
    let mut rotor = Body::point_mass("rotor", 1.0).unwrap();
    rotor
        .add_support(0.0, Support::isotropic(1.0, 0.0))
        .unwrap();
    let system = beside_free_stator(rotor);
    let frequencies = forward_frequencies(&system.rotor_alone().complex_form().unwrap(), 0.0);
    assert!((frequencies[0] - 1.0).abs() < 1e-12, "{frequencies:?}");
}
