//! black-case-a whirl with set-valued Coulomb friction (the event-driven stick–slip
//! integrator) against the tanh law with BDF, for callgrind instruction counts per settled
//! time unit (docs/validation.md "Stick–slip integrator against BDF with tanh").
//!
//! Usage: `stick_slip_work CASE SPAN RTOL` with CASE `coulomb-dp5`, `coulomb-bdf` or
//! `tanh-bdf`: settles 400 units at the bench tolerances (not counted), then integrates
//! `SPAN` units at `RTOL` (atol = 1e-2·RTOL·C) in `counted_span` (the function callgrind's
//! `--toggle-collect` names) and prints the work and the errors of the mean precession
//! `Im(ḋ/d)` and the mean normal force over the last unit's samples against the exact
//! compliant rolling whirl (physics.md §2.2: `−N + iF_t = |d|G(ω)`, `ω = −ΩR/|d|`,
//! `|d| = C + N/k_c`), the quantities a user reads.

use num_complex::Complex64;
use rub_dynamics::{
    simulate, simulate_coulomb_with, EquationsOfMotion, IntegratorOptions, Method, Recorder,
    SimulationReport,
};
use rubsim_benches::black_case_a::{coulomb_settled, method_options, settled, span};

const SPIN: f64 = 0.025;

/// One integration over `[0, end_time]` from `state`: the counted part.
#[inline(never)]
fn counted_span(
    model: &mut EquationsOfMotion,
    state: &[f64],
    case: &str,
    end_time: f64,
    rtol: f64,
    recorder: &mut Recorder,
) -> SimulationReport {
    let options = |method| IntegratorOptions {
        relative_tolerance: rtol,
        absolute_tolerance: 1e-2 * rtol,
        ..method_options(method)
    };
    match case {
        "coulomb-dp5" | "coulomb-bdf" => {
            let segment = if case == "coulomb-dp5" {
                Method::DormandPrince
            } else {
                Method::Bdf
            };
            let settings = span(0.0, end_time, options(Method::Automatic));
            simulate_coulomb_with(model, state, &settings, recorder, segment)
                .unwrap()
                .0
        }
        _ => simulate(
            model,
            state,
            &span(0.0, end_time, options(Method::Bdf)),
            recorder,
        )
        .unwrap(),
    }
}

/// The exact compliant rolling whirl `(ω, N)` at `SPIN` by fixed-point iteration on `|d|`.
fn exact_whirl() -> (f64, f64) {
    let stiffness = |k: f64, m: f64, c: f64, w: f64| Complex64::new(k - m * w * w, c * w);
    let mut distance = 1.0;
    let mut normal = 0.0;
    for _ in 0..200 {
        let precession = -SPIN * 50.0 / distance;
        let rotor = stiffness(1.0, 1.0, 0.02, precession);
        let stator = stiffness(4.0, 1.0, 0.08, precession);
        normal = -(distance * rotor * stator / (rotor + stator)).re;
        distance = 1.0 + normal / 400.0;
    }
    (-SPIN * 50.0 / distance, normal)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map(String::as_str).unwrap_or("coulomb-dp5");
    let end_time: f64 = args.get(2).map_or(1.0, |v| v.parse().expect("span"));
    let rtol: f64 = args.get(3).map_or(1e-8, |v| v.parse().expect("rtol"));
    let (mut model, state) = if case.starts_with("coulomb") {
        coulomb_settled(SPIN)
    } else {
        settled(SPIN)
    };
    let mut recorder = Recorder::new(1, vec![]);
    let report = counted_span(&mut model, &state, case, end_time, rtol, &mut recorder);
    let last: Vec<_> = recorder
        .times
        .iter()
        .zip(&recorder.contacts[0])
        .filter(|(t, _)| **t >= end_time - 1.0)
        .map(|(_, c)| c)
        .collect();
    let count = last.len() as f64;
    let precession = last
        .iter()
        .map(|c| (c.velocity / c.displacement).im)
        .sum::<f64>()
        / count;
    let normal = last.iter().map(|c| c.normal_force).sum::<f64>() / count;
    let (exact_precession, exact_normal) = exact_whirl();
    println!(
        "RESULT {case} span={end_time} rtol={rtol:e} steps={} rejections={} rhs={} jacobians={} \
         lu={} precession_error={:.3e} normal_error={:.3e}",
        report.stats.steps,
        report.stats.rejections,
        report.stats.rhs_calls,
        report.stats.jacobian_calls,
        report.stats.factorisations,
        (precession - exact_precession) / exact_precession,
        (normal - exact_normal) / exact_normal,
    );
}
