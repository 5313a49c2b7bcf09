mod common;
use common::*;
use rub_dynamics::*;

fn run(spin: f64, start_w: f64, scale: f64, method: Method, end: f64, rtol: f64) {
    let friction = FrictionLaw::Tanh { slip_scale: scale * spin * RADIUS };
    let mut model = black_case_a(spin, friction);
    let state = black_rolling_state(&model, start_w);
    let settings = SimulationSettings { start_time: 0.0, end_time: end, integrator: IntegratorOptions { method, relative_tolerance: rtol, absolute_tolerance: rtol*1e-2, sample_interval: 0.05, ..Default::default() } };
    let mut rec = Recorder::new(1, vec![]);
    let t0 = std::time::Instant::now();
    let report = simulate(&mut model, &state, &settings, &mut rec);
    let el = t0.elapsed();
    match report {
        Err(e) => eprintln!("spin {spin} err {e}"),
        Ok(report) => {
            let a = analyse(&rec, model.contact_geometries(), end * 0.6, end).unwrap();
            let c = a.contacts[0];
            eprintln!("spin {spin} W0 {start_w} scale {scale} {method:?} -> {:?} {:?} t={:?}\n  ω={} peak={} s={} frac={} |d|={:?} rollerr={:e} ρ={} N={:?} events={}", report.solver, report.stats, el, c.mean_precession, c.spectrum_peak.frequency, c.slip_ratio, c.contact_fraction, c.displacement, c.rolling_error, c.rolling_ratio, c.normal_force, rec.events.len());
        }
    }
}

#[test]
fn probe() {
    run(0.025, 1.25, 1e-4, Method::Rosenbrock, 600.0, 1e-6);
    run(0.025, 1.25, 1e-4, Method::Automatic, 600.0, 1e-8);
    run(0.025, 1.25, 1e-4, Method::Automatic, 600.0, 1e-6);
    run(0.015, 0.75, 1e-3, Method::DormandPrince, 600.0, 1e-8);
    run(0.035, 1.75, 1e-3, Method::DormandPrince, 600.0, 1e-8);
    run(0.035, 1.25, 1e-4, Method::Automatic, 600.0, 1e-8);
    run(0.035, 1.25, 1e-3, Method::DormandPrince, 1200.0, 1e-8);
}
