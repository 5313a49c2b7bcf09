//! Exploration (temporary).
mod common;
use common::*;
use rub_dynamics::FrictionLaw;
use rub_sweep::*;

#[test]
fn explore() {
    let law = match std::env::var("LAW").unwrap_or_default().as_str() {
        "ep" => FrictionLaw::ElasticPlastic {
            breakaway_displacement: 1e-3,
        },
        _ => FrictionLaw::Tanh {
            slip_scale: std::env::var("VEPS")
                .map(|v| v.parse().unwrap())
                .unwrap_or(9e-4),
        },
    };
    let rtol: f64 = std::env::var("RTOL")
        .map(|v| v.parse().unwrap())
        .unwrap_or(1e-7);
    let step: f64 = std::env::var("STEP")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.0005);
    let hi: f64 = std::env::var("HI")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.036);
    let lo: f64 = std::env::var("LO")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.018);
    let uplo: f64 = std::env::var("UPLO")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.0215);
    let n = ((hi - lo) / step).round() as usize;
    let down: Vec<f64> = (0..=n).map(|k| hi - step * k as f64).collect();
    let n_up = ((hi - uplo) / step).round() as usize;
    let up: Vec<f64> = if uplo > hi {
        vec![]
    } else {
        (0..=n_up).map(|k| uplo + step * k as f64).collect()
    };
    let settings = SweepSettings {
        up_speeds: up,
        down_speeds: down,
        mode: SweepMode::Stepped(SettleSettings {
            min_settle_time: 50.0,
            max_settle_time: 400.0,
            check_window: 25.0,
            stationarity_tolerance: 1e-4,
        }),
        record_window: 50.0,
        start: StartState::Rolling { phases: vec![] },
        spectrum: SpectrumSettings {
            bins: 64,
            max_frequency: 3.0,
        },
        analytic: AnalyticSettings::default(),
    };
    let plan = MapPlan::new(vec![], settings).unwrap();
    let builder = move |_p: &GridPoint| Ok(black_case(0.3, law, integrator(rtol)));
    let jobs = plan.jobs(&builder).unwrap();
    let t0 = std::time::Instant::now();
    let results = run_map(&jobs, 2, &Default::default(), &mut NullSink).unwrap();
    eprintln!("time {:?}", t0.elapsed());
    for r in &results {
        eprintln!(
            "{:?} failure {:?} stats {:?}",
            r.direction, r.failure, r.total_stats
        );
        for s in &r.speeds {
            let c = &s.contacts[0];
            eprintln!("{:.4} {:?} settle {} stat {} w {:.5} s {:.2e} rerr {:.2e} frac {:.3} |d| {:.4} steps {}", s.spin, s.regime, s.settle_time, s.stationary, c.mean_precession, c.slip_ratio, c.rolling_error, c.contact_fraction, c.displacement.mean, s.stats.steps);
        }
    }
    eprintln!("{:#?}", results[0].analytic);
    eprintln!("{:#?}", jump_reports(&results)[0].jump_up);
    let r = &jump_reports(&results)[0];
    eprintln!(
        "up {:?}\ndown {:?}\nhyst {:?}\ndown_exit {:?}",
        r.jump_up, r.jump_down, r.hysteresis, r.down_exit
    );
}
