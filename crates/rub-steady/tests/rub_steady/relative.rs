//! Relative periodic orbits: the modulated whip born at black-case-a's Hopf point.

use std::f64::consts::PI;

use crate::common;

use rub_steady::{
    continue_branch, find_hopf, solve_relative, AmplitudeProblem, RelativeModel, SlipScaling,
    SteadyModel, DEFAULT_STEPS_PER_PERIOD,
};

fn fixed_slip_model(slip_scale: f64) -> SteadyModel {
    let (system, laws, _) = common::black_case_a();
    let laws = laws
        .iter()
        .map(|law| {
            rub_dynamics::ContactLaw::new(
                *law.normal(),
                rub_dynamics::FrictionLaw::Tanh { slip_scale },
            )
            .unwrap()
        })
        .collect();
    SteadyModel::new(&system, laws, SlipScaling::Fixed).unwrap()
}

#[test]
#[ignore = "exploration"]
fn explore_modulated_whip() {
    for which in ["relative", "fixed"] {
        let (mut circular, whirl) = common::black_whirl(0.029);
        if which == "fixed" {
            let mut model = fixed_slip_model(9e-4);
            let w = rub_steady::solve_steady(&mut model, &whirl.state, whirl.precession, 0.029)
                .unwrap();
            circular = model;
            let hopf = find_hopf(&mut circular, &w, 1e-4, 0.0315).unwrap();
            report(&circular, &hopf, which);
        } else {
            let hopf = find_hopf(&mut circular, &whirl, 1e-4, 0.0315).unwrap();
            report(&circular, &hopf, which);
        }
    }
}

fn report(circular: &SteadyModel, hopf: &rub_steady::HopfPoint, which: &str) {
    eprintln!(
        "{which}: Hopf at {:.10} lambda {} slope {} precession {}",
        hopf.circular.spin, hopf.eigenvalue, hopf.growth_slope, hopf.circular.precession
    );
    let mut model = RelativeModel::new(circular, DEFAULT_STEPS_PER_PERIOD).unwrap();
    let mut problem = AmplitudeProblem::new(&mut model, hopf);
    let amplitude = 2e-3;
    let start = problem.start(hopf, amplitude);
    let first = problem.solve(&start, amplitude).unwrap();
    let n = first.len() - 1;
    eprintln!(
        "first: spin {} T {} theta {}",
        first[n],
        first[n - 2],
        first[n - 1]
    );
    let mut settings = problem.settings(&first);
    settings.initial_step = 0.01;
    settings.max_step = 0.05;
    settings.parameter_range = (0.0, 0.2);
    settings.max_points = 60;
    let run = continue_branch(&mut problem, &first, amplitude, 1.0, &settings).unwrap();
    eprintln!("stop {:?} {:?}", run.stop, run.failure);
    for point in run.points.iter() {
        let orbit = problem.orbit(&point.unknowns).unwrap();
        let distances = problem.model.contact_distances(&orbit, 0, 200).unwrap();
        let max = distances.iter().fold(f64::MIN, |a, b| a.max(*b));
        let min = distances.iter().fold(f64::MAX, |a, b| a.min(*b));
        eprintln!(
            "eps {:.4} spin {:.10} dOmega {:+.3e} T {:.6} nu {:.6} mean-prec {:.6} amp {:.6e} mean {:.6} mu {:.6} |mu| {:.8} trivial {:?} unstable {}",
            point.parameter,
            orbit.spin,
            orbit.spin - hopf.circular.spin,
            orbit.period,
            2.0 * PI / orbit.period,
            orbit.mean_precession(),
            0.5 * (max - min),
            0.5 * (max + min),
            orbit.stability.least_stable,
            orbit.stability.least_stable.norm(),
            orbit.trivial_distances,
            orbit.stability.unstable_count
        );
    }
    let _ = solve_relative;
}
