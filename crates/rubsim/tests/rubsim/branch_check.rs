//! Every settled sweep speed against the steady branches (docs/sweep.md, "Settled states
//! on unstable branches"): the centred two-bushing rotor (`configs/study/tb-centred.toml`,
//! tanh `v_ε` = 8e-6 m/s) at 6.0 rad/s lands on the in-phase whirl, the branch the
//! exact-limit stability calls stable; started exactly symmetric there it is flagged
//! unstable with the branch eigenvalue as its growth rate, which the simulated relative
//! phase grows at; a stable settled whirl (black-case-a) is not flagged.

use rub_config::{parse_case, Case};
use rub_dynamics::{simulate, EquationsOfMotion, Recorder, SimulationSettings, SpinProfile};
use rub_steady::{trace_exact_branches, BranchRequest, SlipScaling, SteadyModel};
use rub_sweep::{run_sweep, Direction, GridPoint, SweepJob, SweepResult};
use std::path::Path;

fn config(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(name);
    std::fs::read_to_string(path).unwrap()
}

/// tb-centred with its speed grid replaced by `grid` (the `[sweep]` lines up to
/// `up_start`), every other setting as shipped (default start imperfection unless `extra`
/// sets one).
fn centred(grid: &str, extra: &str) -> Case {
    let text = config("study/tb-centred.toml");
    let shipped = "spin_min_rad_per_s = 4.0\nspin_max_rad_per_s = 14.0\nspin_steps = 41\nup_start_rad_per_s = 4.0\n";
    assert!(text.contains(shipped));
    parse_case(&text.replace(shipped, &format!("{grid}\n{extra}\n"))).unwrap()
}

/// The up sweep of `case`'s `[sweep]`, run here (no file).
fn up_sweep(case: &Case) -> (SweepJob, SweepResult) {
    let sweep = case.sweep.as_ref().unwrap();
    let job = SweepJob {
        job_id: 0,
        grid_idx: 0,
        direction: Direction::Up,
        point: GridPoint {
            grid_idx: 0,
            indices: vec![],
            names: vec![],
            values: vec![],
        },
        case: rub_config::sweep::sweep_case(case, sweep.slip_reference_spin).unwrap(),
        settings: sweep.settings.clone(),
    };
    let result = run_sweep(&job);
    assert!(result.is_complete(), "{:?}", result.failure);
    assert_eq!(result.branch_checks.len(), result.speeds.len());
    (job, result)
}

/// The steady-branch request over `spin_range` for the sweep's model, with the sweep's
/// own whip search resolution.
fn branch_request(job: &SweepJob, spin_range: (f64, f64)) -> BranchRequest {
    BranchRequest::for_system(
        &job.case.system,
        spin_range,
        None,
        job.settings.analytic.whip_precession_points,
        job.settings.analytic.whip_phase_points,
    )
    .unwrap()
}

/// The regularised steady branches of the sweep's model over `spin_range` (fixed `v_ε`).
fn traced(job: &SweepJob, spin_range: (f64, f64)) -> rub_steady::BranchReport {
    rub_steady::trace_branches(
        &job.case.system,
        &job.case.contact_laws,
        SlipScaling::Fixed,
        &branch_request(job, spin_range),
    )
    .unwrap()
}

/// Relative phase `arg(d₂/d₁)` wrapped to (−π, π].
fn wrapped(phase: f64) -> f64 {
    phase.sin().atan2(phase.cos())
}

#[test]
fn the_centred_sweep_lands_at_6_on_the_branch_the_exact_limit_calls_stable() {
    // Three speeds up to 6.0 with the shipped settle settings and the default 1e-6 rad
    // start imperfection.
    let case = centred(
        "spin_min_rad_per_s = 5.5\nspin_max_rad_per_s = 6.0\nspin_steps = 3\nup_start_rad_per_s = 5.5",
        "",
    );
    let (job, result) = up_sweep(&case);
    let last = result.speeds.last().unwrap();
    assert_eq!(last.spin, 6.0);
    assert_eq!(last.regime, rub_dynamics::Regime::Whirl);
    let settled_phase = wrapped(last.phase_second_to_first.unwrap());

    // The exact-limit (set-valued Coulomb) branches of the same model at 6.0 rad/s: the
    // stable circular solutions there, by their relative contact phase (the two points
    // bracketing 6.0 both stable).
    let request = branch_request(&job, (5.5, 6.0));
    let exact = trace_exact_branches(&job.case.system, &job.case.contact_laws, &request).unwrap();
    let mut stable_phases = Vec::new();
    let mut unstable_phases = Vec::new();
    for branch in &exact.report.branches {
        for pair in branch.points.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let (lo, hi) = (
                a.solution.spin.min(b.solution.spin),
                a.solution.spin.max(b.solution.spin),
            );
            if !(6.0 >= lo && 6.0 <= hi) || a.solution.contacts.len() != 2 {
                continue;
            }
            let phase = wrapped(a.solution.contacts[1].phase);
            if a.stability.is_stable() && b.stability.is_stable() {
                stable_phases.push(phase);
            } else if !a.stability.is_stable() && !b.stability.is_stable() {
                unstable_phases.push(phase);
            }
        }
    }
    // docs/analytic.md ("The exact friction limit"): the in-phase whirl is (weakly) stable
    // at 6.0 and no out-of-phase (conical) whirl point is.
    assert!(!stable_phases.is_empty(), "no stable exact solution at 6.0");
    assert!(
        stable_phases.iter().all(|p| p.abs() < 1e-6),
        "stable exact phases {stable_phases:?}"
    );
    // The settled state is on that branch: its relative phase is within the departure
    // distance of the branch's (it is 0 to a few 1e-5 rad, the grown imperfection).
    assert!(
        (settled_phase - stable_phases[0]).abs() < rub_sweep::DEPARTURE_DISTANCE,
        "settled relative phase {settled_phase} rad"
    );
    // The check of the configured (tanh) law finds the same branch: the in-phase whirl.
    let check = result.branch_checks.last().unwrap().as_ref().unwrap();
    assert_eq!(check.regime, rub_steady::SolutionRegime::Whirl);
    assert!(check.distance < rub_sweep::DEPARTURE_DISTANCE);
}

#[test]
fn a_symmetric_start_on_the_unstable_cylindrical_whirl_is_flagged_with_its_eigenvalue() {
    let case = centred(
        "spin_min_rad_per_s = 5.9\nspin_max_rad_per_s = 6.0\nspin_steps = 2\nup_start_rad_per_s = 5.9",
        "start_imperfection_rad = 0.0",
    );
    let (job, result) = up_sweep(&case);
    // Started exactly symmetric at 5.9, carried to 6.0.
    assert_eq!(result.speeds[1].spin, 6.0);
    let check = result.branch_checks[1]
        .as_ref()
        .expect("the symmetric whirl is on a branch");
    assert!(check.is_unstable(), "{check:?}");
    assert_eq!(check.regime, rub_steady::SolutionRegime::Whirl);
    assert!(check.time_to_leave > 0.0, "{check:?}");

    // The branch eigenvalue, independently: the traced branch points of the in-phase whirl
    // (rub_steady::trace_branches over the sweep's range, as `rubsim branches` traces them)
    // bracketing the speed, their largest real parts interpolated linearly.
    let report = traced(&job, (5.9, 6.1));
    let branch = &report.branches[check.branch];
    let pair = branch
        .points
        .windows(2)
        .find(|p| {
            let (a, b) = (p[0].solution.spin, p[1].solution.spin);
            6.0 >= a.min(b) && 6.0 <= a.max(b)
        })
        .unwrap();
    let t = (6.0 - pair[0].solution.spin) / (pair[1].solution.spin - pair[0].solution.spin);
    let eigenvalue = pair[0].stability.least_damped.re
        + t * (pair[1].stability.least_damped.re - pair[0].stability.least_damped.re);
    // 1e-3 relative: the check solves the branch at 6.0 exactly; the interpolation between
    // points a few 1e-2 rad/s apart errs by (h²/8)|λ''|, λ changing by 0.46 1/s over
    // 0.5 rad/s (5.5 to 6.0) nearly linearly: below 1e-4 of λ.
    assert!(
        (check.growth_rate - eigenvalue).abs() <= 1e-3 * eigenvalue.abs(),
        "predicted {} vs branch {eigenvalue}",
        check.growth_rate
    );
    // docs/analytic.md: +4.08 1/s at 6.0 rad/s for v_ε = 8e-6 m/s.
    assert!((check.growth_rate - 4.08).abs() < 0.01, "{check:?}");

    // Measured: the relative contact phase of a run at 6.0 from the rolling start turned by
    // 1e-6 rad grows like e^{λt}; fitted on [1, 1.99] s (the other modes, damped at ≈ 10 1/s
    // and more, have decayed by e^{-10} by then; the phase stays below 1e-2 rad, the linear
    // range). 2 %: the fit over one window of a growth with decayed transients left, and the
    // phase's small modulation at the orbit frequency.
    let mut model = EquationsOfMotion::new(
        &job.case.system,
        &job.case.model_options(SpinProfile::Constant { spin: 6.0 }),
    )
    .unwrap();
    let start = rub_sweep::initial_state(
        &job.case,
        &rub_sweep::StartState::Rolling {
            phases: vec![0.0, 1e-6],
        },
        &model,
        6.0,
    )
    .unwrap();
    let mut recorder = Recorder::new(1, vec![]);
    simulate(
        &mut model,
        &start,
        &SimulationSettings {
            start_time: 0.0,
            end_time: 2.0,
            integrator: job.case.integrator,
        },
        &mut recorder,
    )
    .unwrap();
    let phase_at = |time: f64| {
        let idx = recorder
            .times
            .iter()
            .position(|t| *t >= time)
            .unwrap_or_else(|| {
                panic!(
                    "{} samples to {:?}",
                    recorder.times.len(),
                    recorder.times.last()
                )
            });
        let (d1, d2) = (
            recorder.contacts[0][idx].displacement,
            recorder.contacts[1][idx].displacement,
        );
        ((d2 * d1.conj()).arg().abs(), recorder.times[idx])
    };
    let (p1, t1) = phase_at(1.0);
    let (p2, t2) = phase_at(1.99);
    assert!(p2 < 1e-2, "left the linear range: {p2}");
    let measured = (p2 / p1).ln() / (t2 - t1);
    assert!(
        (measured - check.growth_rate).abs() <= 0.02 * check.growth_rate,
        "measured {measured} vs predicted {} 1/s",
        check.growth_rate
    );
}

#[test]
fn a_stable_settled_whirl_is_not_flagged() {
    // black-case-a at μ = 0.3 (its base case), 0.0245 and 0.025 rad/s inside the whirl
    // window 0.0207–0.0306 (docs/analytic.md), shortened settles.
    let text = config("black-case-a.toml");
    let grid = text.find("[sweep.grid]").unwrap();
    let text = text[..grid]
        .replace("spin_min_rad_per_s = 0.018", "spin_min_rad_per_s = 0.0245")
        .replace("spin_max_rad_per_s = 0.036", "spin_max_rad_per_s = 0.025")
        .replace("spin_steps = 46", "spin_steps = 2")
        .replace("up_start_rad_per_s = 0.0216\n", "")
        .replace("settle_min_s = 80.0", "settle_min_s = 25.0")
        .replace("settle_max_s = 400.0", "settle_max_s = 50.0")
        .replace("record_window_s = 50.0", "record_window_s = 20.0");
    assert!(text.contains("spin_steps = 2"));
    let case = parse_case(&text).unwrap();
    let (job, result) = up_sweep(&case);
    assert_eq!(result.speeds[1].spin, 0.025);
    assert_eq!(result.speeds[1].regime, rub_dynamics::Regime::Whirl);
    let check = result.branch_checks[1]
        .as_ref()
        .expect("a settled whirl is on the whirl branch");
    assert_eq!(check.regime, rub_steady::SolutionRegime::Whirl);
    assert!(!check.is_unstable(), "{check:?}");
    assert!(check.growth_rate < 0.0, "{check:?}");
    assert!(check.time_to_leave.is_nan(), "{check:?}");
    // Independently: the stable steady solutions at 0.025 on the sweep's own model
    // (rub_steady::stable_solutions_at) include a whirl at the settled precession.
    let report = traced(&job, (0.024, 0.026));
    let mut model = SteadyModel::new(
        &job.case.system,
        job.case.contact_laws.clone(),
        SlipScaling::Fixed,
    )
    .unwrap();
    let stable = rub_steady::stable_solutions_at(
        &mut model,
        &report,
        0.025,
        &[rub_steady::SolutionRegime::Whirl],
    );
    let settled = result.speeds[1].contacts[0].mean_precession;
    // 1e-3: the check's own match tolerance is the departure distance 0.1; a settled
    // whirl sits on its steady solution to the settle tolerance (1e-4).
    assert!(
        stable.iter().any(|(_, solution, _)| {
            solution.regime() == rub_steady::SolutionRegime::Whirl
                && (solution.precession - settled).abs() <= 1e-3 * settled.abs()
        }),
        "settled precession {settled}"
    );
}
