//! black-case-a (docs/physics.md §2.1) integrated with diffsol's BDF, for the instruction
//! counts of `scripts/peers/run_compiled_peers.sh` (a peer of rubsim, not part of it).
//!
//! The same equations as `scripts/peers/scipy_black_case_a.py` and the rubsim bench
//! (`benches/src/black_case_a.rs`): m_r = 1, k_r = 1, c_r = 0.02; m_s = 1, k_s = 4,
//! c_s = 0.08; compliant contact N = max(0, k_c δ (1 + χ δ̇)), k_c = 400, χ = 3α/2,
//! α = 1 s/m, clearance C = 1; tanh friction F_t = −μ N tanh(v / v_ε) along i·u with slip
//! v = Im(ḋ ū) + ΩR, v_ε = 1e-3·ΩR, μ = 0.3, R = 50. The Jacobian is given as the exact
//! Jacobian-vector product (diffsol's `rhs_implicit` closure pair); `check` compares it with
//! central differences.
//!
//! Usage:
//!   diffsol-black-case-a run      (jobs on stdin: `label spin rtol atol span y1,…,y8`)
//!   diffsol-black-case-a rhs N SPIN y1,…,y8     (N right-hand sides, for the RHS count)
//!   diffsol-black-case-a check SPIN y1,…,y8     (Jacobian-vector product vs differences)
//!
//! `run` prints one line per job: `RESULT label final=… steps=… …`. The integration of a
//! job, from building the problem to reaching `span`, is the function
//! `peer_integrate_span`; the RHS loop is `peer_rhs_loop` (callgrind `--toggle-collect`
//! names them).

use std::hint::black_box;
use std::io::BufRead;

use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason};

const M_R: f64 = 1.0;
const K_R: f64 = 1.0;
const C_R: f64 = 0.02;
const M_S: f64 = 1.0;
const K_S: f64 = 4.0;
const C_S: f64 = 0.08;
const MU: f64 = 0.3;
const CLEARANCE: f64 = 1.0;
const RADIUS: f64 = 50.0;
const K_C: f64 = 400.0;
const CHI: f64 = 1.5; // 3α/2 with α = 1 s/m

/// The spin-dependent constants: surface speed ΩR and slip scale v_ε = 1e-3·ΩR.
#[derive(Clone, Copy)]
struct Spin {
    surface_speed: f64,
    slip_scale: f64,
}

impl Spin {
    fn new(spin: f64) -> Self {
        Self {
            surface_speed: spin * RADIUS,
            slip_scale: 1e-3 * spin * RADIUS,
        }
    }
}

/// Contact force F = (fx, fy) on the rotor (minus on the stator) at relative displacement
/// `d` and velocity `v`.
#[inline]
fn contact_force(spin: &Spin, d: [f64; 2], v: [f64; 2]) -> [f64; 2] {
    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if r <= CLEARANCE {
        return [0.0; 2];
    }
    let (ux, uy) = (d[0] / r, d[1] / r);
    let pen = r - CLEARANCE;
    let normal = K_C * pen * (1.0 + CHI * (ux * v[0] + uy * v[1]));
    if normal <= 0.0 {
        return [0.0; 2];
    }
    let slip = -uy * v[0] + ux * v[1] + spin.surface_speed;
    let ft = -MU * normal * (slip / spin.slip_scale).tanh();
    [-normal * ux - ft * uy, -normal * uy + ft * ux]
}

/// ẏ = f(y) on y = (x_r, y_r, x_s, y_s, ẋ_r, ẏ_r, ẋ_s, ẏ_s).
#[inline]
fn rhs(spin: &Spin, y: &[f64], out: &mut [f64]) {
    let f = contact_force(spin, [y[0] - y[2], y[1] - y[3]], [y[4] - y[6], y[5] - y[7]]);
    out[0] = y[4];
    out[1] = y[5];
    out[2] = y[6];
    out[3] = y[7];
    out[4] = (f[0] - K_R * y[0] - C_R * y[4]) / M_R;
    out[5] = (f[1] - K_R * y[1] - C_R * y[5]) / M_R;
    out[6] = (-f[0] - K_S * y[2] - C_S * y[6]) / M_S;
    out[7] = (-f[1] - K_S * y[3] - C_S * y[7]) / M_S;
}

/// δF = A δd + B δḋ, the exact derivative of `contact_force` (zero out of contact).
#[inline]
fn contact_force_derivative(
    spin: &Spin,
    d: [f64; 2],
    v: [f64; 2],
    dd: [f64; 2],
    dv: [f64; 2],
) -> [f64; 2] {
    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if r <= CLEARANCE {
        return [0.0; 2];
    }
    let u = [d[0] / r, d[1] / r];
    let t = [-u[1], u[0]];
    let pen = r - CLEARANCE;
    let pen_rate = u[0] * v[0] + u[1] * v[1];
    let normal = K_C * pen * (1.0 + CHI * pen_rate);
    if normal <= 0.0 {
        return [0.0; 2];
    }
    let slip = t[0] * v[0] + t[1] * v[1] + spin.surface_speed;
    let g = (slip / spin.slip_scale).tanh();
    let g_slope = (1.0 - g * g) / spin.slip_scale;
    let ft = -MU * normal * g;
    // δu = P δd / r with P = I − u uᵀ; δt = i δu.
    let along = u[0] * dd[0] + u[1] * dd[1];
    let du = [(dd[0] - u[0] * along) / r, (dd[1] - u[1] * along) / r];
    let dt = [-du[1], du[0]];
    let d_pen = along;
    let d_pen_rate = du[0] * v[0] + du[1] * v[1] + u[0] * dv[0] + u[1] * dv[1];
    let d_normal = K_C * (d_pen * (1.0 + CHI * pen_rate) + pen * CHI * d_pen_rate);
    let d_slip = dt[0] * v[0] + dt[1] * v[1] + t[0] * dv[0] + t[1] * dv[1];
    let d_ft = -MU * (d_normal * g + normal * g_slope * d_slip);
    // F = −N u + f_t t.
    [
        -d_normal * u[0] - normal * du[0] + d_ft * t[0] + ft * dt[0],
        -d_normal * u[1] - normal * du[1] + d_ft * t[1] + ft * dt[1],
    ]
}

/// (∂f/∂y) w.
#[inline]
fn jacobian_times(spin: &Spin, y: &[f64], w: &[f64], out: &mut [f64]) {
    let df = contact_force_derivative(
        spin,
        [y[0] - y[2], y[1] - y[3]],
        [y[4] - y[6], y[5] - y[7]],
        [w[0] - w[2], w[1] - w[3]],
        [w[4] - w[6], w[5] - w[7]],
    );
    out[0] = w[4];
    out[1] = w[5];
    out[2] = w[6];
    out[3] = w[7];
    out[4] = (df[0] - K_R * w[0] - C_R * w[4]) / M_R;
    out[5] = (df[1] - K_R * w[1] - C_R * w[5]) / M_R;
    out[6] = (-df[0] - K_S * w[2] - C_S * w[6]) / M_S;
    out[7] = (-df[1] - K_S * w[3] - C_S * w[7]) / M_S;
}

/// Work counts of one integration.
struct Work {
    steps: usize,
    error_test_failures: usize,
    newton_iterations: usize,
    newton_failures: usize,
    setups: usize,
}

/// The problem at `spin`, `rtol`, `atol`, starting from `y0` (built outside the count, as
/// rubsim's model is).
fn problem(
    spin: Spin,
    rtol: f64,
    atol: f64,
    y0: &[f64],
) -> diffsol::OdeSolverProblem<
    impl diffsol::OdeEquationsImplicit<
        M = NalgebraMat<f64>,
        V = diffsol::NalgebraVec<f64>,
        T = f64,
        C = diffsol::NalgebraContext,
    >,
> {
    let init = y0.to_vec();
    OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol([atol])
        .rhs_implicit(
            move |x, _p, _t, out| rhs(&spin, x, out),
            move |x, _p, _t, w, out| jacobian_times(&spin, x, w, out),
        )
        .init(move |_p, _t, y| y.copy_from_slice(&init), 8)
        .build()
        .expect("diffsol problem")
}

/// Integrates `problem` over `[0, span]` with diffsol's BDF (nalgebra dense LU), from
/// creating the solver (initial step, state) to reaching `span`: the part of a job the
/// callgrind count covers.
#[inline(never)]
fn peer_integrate_span<Eqn>(problem: &diffsol::OdeSolverProblem<Eqn>, span: f64) -> (Vec<f64>, Work)
where
    Eqn: diffsol::OdeEquationsImplicit<
        M = NalgebraMat<f64>,
        V = diffsol::NalgebraVec<f64>,
        T = f64,
        C = diffsol::NalgebraContext,
    >,
{
    let mut solver = problem.bdf::<NalgebraLU<f64>>().expect("diffsol BDF");
    solver.set_stop_time(span).expect("stop time");
    loop {
        match solver.step().expect("diffsol BDF step") {
            OdeSolverStopReason::TstopReached => break,
            OdeSolverStopReason::InternalTimestep => {}
            OdeSolverStopReason::RootFound(..) => unreachable!("no root function"),
        }
    }
    let stats = solver.get_statistics();
    let work = Work {
        steps: stats.number_of_steps,
        error_test_failures: stats.number_of_error_test_failures,
        newton_iterations: stats.number_of_nonlinear_solver_iterations,
        newton_failures: stats.number_of_nonlinear_solver_fails,
        setups: stats.number_of_linear_solver_setups,
    };
    (solver.state().y.batch_as_slice(0).to_vec(), work)
}

/// `n` right-hand sides at `y` (the per-RHS count is this function's total over `n`).
#[inline(never)]
fn peer_rhs_loop(spin: Spin, y: &[f64], n: usize) -> f64 {
    let mut out = [0.0; 8];
    let mut sum = 0.0;
    for _ in 0..n {
        rhs(black_box(&spin), black_box(y), &mut out);
        sum += black_box(out[4]);
    }
    sum
}

fn parse_state(text: &str) -> Vec<f64> {
    let state: Vec<f64> = text
        .split(',')
        .map(|v| v.parse().expect("state entry"))
        .collect();
    assert_eq!(state.len(), 8, "black-case-a has 8 states");
    state
}

fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:.17e}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Largest |(J w) − central difference| over unit vectors w, relative to max |J w|.
fn check(spin: Spin, y: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for col in 0..8 {
        let mut w = [0.0; 8];
        w[col] = 1.0;
        let mut exact = [0.0; 8];
        jacobian_times(&spin, y, &w, &mut exact);
        let h = 1e-6;
        let (mut plus, mut minus) = (y.to_vec(), y.to_vec());
        plus[col] += h;
        minus[col] -= h;
        let (mut fp, mut fm) = ([0.0; 8], [0.0; 8]);
        rhs(&spin, &plus, &mut fp);
        rhs(&spin, &minus, &mut fm);
        let scale = exact.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for row in 0..8 {
            worst = worst.max((exact[row] - (fp[row] - fm[row]) / (2.0 * h)).abs() / scale);
        }
    }
    worst
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("run") => {
            for line in std::io::stdin().lock().lines() {
                let line = line.expect("stdin");
                let fields: Vec<&str> = line.split_whitespace().collect();
                if fields.is_empty() {
                    continue;
                }
                let [label, spin, rtol, atol, span, state] = fields[..] else {
                    panic!("job line `{line}`: want `label spin rtol atol span y1,…,y8`");
                };
                let parse = |s: &str| -> f64 { s.parse().expect("number") };
                let problem = problem(
                    Spin::new(parse(spin)),
                    parse(rtol),
                    parse(atol),
                    &parse_state(state),
                );
                let (y, work) = peer_integrate_span(&problem, parse(span));
                println!(
                    "RESULT {label} final={} steps={} error_test_failures={} newton_iterations={} newton_failures={} lu={}",
                    list(&y),
                    work.steps,
                    work.error_test_failures,
                    work.newton_iterations,
                    work.newton_failures,
                    work.setups
                );
            }
        }
        Some("rhs") => {
            let n: usize = args[2].parse().expect("N");
            let spin = Spin::new(args[3].parse().expect("spin"));
            println!(
                "RHS sum={:e}",
                peer_rhs_loop(spin, &parse_state(&args[4]), n)
            );
        }
        Some("check") => {
            let spin = Spin::new(args[2].parse().expect("spin"));
            println!(
                "JACOBIAN max_rel_diff={:.1e}",
                check(spin, &parse_state(&args[3]))
            );
        }
        _ => {
            eprintln!("usage: diffsol-black-case-a run|rhs N SPIN STATE|check SPIN STATE");
            std::process::exit(2);
        }
    }
}
