//! black-case-a integrated by rubsim, for the instruction counts of
//! `scripts/peers/run_compiled_peers.sh` (callgrind, against diffsol's BDF and compiled
//! LSODA on the same equations).
//!
//! The model, its settled state and the tolerances are the dynamics bench's
//! (`rubsim_benches::black_case_a`).
//!
//! Usage:
//!   black_case_a_work settled      (prints `SETTLED name spin y1,…,y8` for whirl and whip)
//!   black_case_a_work run          (jobs on stdin: `label spin method rtol atol span y1,…,y8`,
//!                                   method dp5 | rodas4 | bdf)
//!   black_case_a_work rhs N SPIN y1,…,y8    (N right-hand sides, for the RHS count)
//!
//! `run` prints `RESULT label final=… steps=… …` per job. The integration of a job is the
//! function `peer_integrate_span` (one `rub_dynamics::simulate` call, with its set-up); the
//! RHS loop is `peer_rhs_loop` (callgrind `--toggle-collect` names them). The model is built
//! outside both.

use std::hint::black_box;
use std::io::BufRead;

use rub_dynamics::{
    simulate, EquationsOfMotion, IntegratorOptions, Method, NullObserver, OdeSystem,
    SimulationReport,
};
use rubsim_benches::black_case_a::{method_options, model, settled, span};

/// One `simulate` call over `[0, span]` from `state`: the part of a job the count covers.
#[inline(never)]
fn peer_integrate_span(
    model: &mut EquationsOfMotion,
    state: &[f64],
    options: IntegratorOptions,
    end_time: f64,
) -> SimulationReport {
    simulate(
        model,
        state,
        &span(0.0, end_time, options),
        &mut NullObserver,
    )
    .unwrap()
}

/// `n` right-hand sides at `state` (the per-RHS count is this function's total over `n`).
#[inline(never)]
fn peer_rhs_loop(model: &mut EquationsOfMotion, state: &[f64], n: usize) -> f64 {
    let mut derivative = vec![0.0; state.len()];
    let mut sum = 0.0;
    for _ in 0..n {
        model.rhs(black_box(1.0), black_box(state), &mut derivative);
        sum += black_box(derivative[4]);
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("settled") => {
            for (name, spin) in [("whirl", 0.025), ("whip", 0.035)] {
                println!("SETTLED {name} {spin} {}", list(&settled(spin).1));
            }
        }
        Some("run") => {
            for line in std::io::stdin().lock().lines() {
                let line = line.expect("stdin");
                let fields: Vec<&str> = line.split_whitespace().collect();
                if fields.is_empty() {
                    continue;
                }
                let [label, spin, method, rtol, atol, end_time, state] = fields[..] else {
                    panic!("job line `{line}`: want `label spin method rtol atol span y1,…,y8`");
                };
                let parse = |s: &str| -> f64 { s.parse().expect("number") };
                let method = match method {
                    "dp5" => Method::DormandPrince,
                    "rodas4" => Method::Rodas,
                    "bdf" => Method::Bdf,
                    other => panic!("method {other}: want dp5, rodas4 or bdf"),
                };
                let options = IntegratorOptions {
                    relative_tolerance: parse(rtol),
                    absolute_tolerance: parse(atol),
                    ..method_options(method)
                };
                let mut model = model(parse(spin));
                let report =
                    peer_integrate_span(&mut model, &parse_state(state), options, parse(end_time));
                let stats = &report.stats;
                println!(
                    "RESULT {label} final={} steps={} rejections={} rhs={} jacobians={} lu={}",
                    list(&report.final_state),
                    stats.steps,
                    stats.rejections,
                    stats.rhs_calls,
                    stats.jacobian_calls,
                    stats.factorisations
                );
            }
        }
        Some("rhs") => {
            let n: usize = args[2].parse().expect("N");
            let mut model = model(args[3].parse().expect("spin"));
            let sum = peer_rhs_loop(&mut model, &parse_state(&args[4]), n);
            println!("RHS sum={sum:e}");
        }
        _ => {
            eprintln!("usage: black_case_a_work settled | run | rhs N SPIN STATE");
            std::process::exit(2);
        }
    }
}
