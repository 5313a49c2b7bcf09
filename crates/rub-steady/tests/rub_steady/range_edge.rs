//! Continuation that reaches the edge of its parameter's valid range: a constructed
//! problem whose model exists only above a known edge ends its run there with
//! `StopReason::RangeEdge` and the rule, its last point within the step floor of the
//! edge, and evaluates the problem at no parameter outside the range.

use crate::common;

use rub_steady::{
    continue_branch, ContinuationSettings, Jacobians, Problem, SteadyError, StopReason,
};

/// The valid range's lower edge of [`Line`].
const EDGE: f64 = 0.25;

/// `F(u; p) = u − p` (the branch `u = p`, tangent `(1, 1)/√2`), whose model exists only
/// for `p > EDGE`; it counts the evaluations made outside.
#[derive(Default)]
struct Line {
    evaluated_outside: usize,
    residuals: usize,
}

impl Problem for Line {
    type Error = SteadyError;
    fn size(&self) -> usize {
        1
    }
    fn residual(&mut self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), SteadyError> {
        self.residuals += 1;
        if p <= EDGE {
            self.evaluated_outside += 1;
        }
        out[0] = u[0] - p;
        Ok(())
    }
    fn jacobian(&mut self, _u: &[f64], p: f64, out: &mut Jacobians) -> Result<(), SteadyError> {
        if p <= EDGE {
            self.evaluated_outside += 1;
        }
        out.by_unknowns[(0, 0)] = 1.0;
        out.by_parameter[0] = -1.0;
        Ok(())
    }
    fn check_parameter(&mut self, p: f64) -> Result<(), SteadyError> {
        if p > EDGE {
            Ok(())
        } else {
            Err(SteadyError::OutOfRange {
                name: "p".into(),
                value: p,
                requirement: format!("must be > {EDGE}"),
            })
        }
    }
}

#[test]
fn a_run_ends_at_the_edge_of_the_valid_range_with_the_rule() {
    let settings = ContinuationSettings {
        max_points: 10_000,
        ..common::unit_settings(1, (-10.0, 10.0), 0.2)
    };
    let mut line = Line::default();
    let run = continue_branch(&mut line, &[1.0], 1.0, -1.0, &settings).unwrap();
    assert_eq!(run.stop, StopReason::RangeEdge, "{:?}", run.failure);
    let rule = run.failure.as_deref().unwrap_or_default();
    assert!(rule.contains("must be > 0.25"), "{rule}");
    assert_eq!(line.evaluated_outside, 0);
    // The run stops when a step s refused at the edge halves below min_step, so
    // s < 2 min_step; refused means it reached the edge, s/√2 ≥ gap in p (the tangent's
    // p-component is 1/√2): the last point is within √2 min_step of the edge. Every
    // point lies on u = p.
    let last = run.points.last().expect("a point");
    let gap = last.parameter - EDGE;
    assert!(
        gap > 0.0 && gap < std::f64::consts::SQRT_2 * settings.min_step,
        "gap {gap:e}"
    );
    for point in &run.points {
        assert!((point.unknowns[0] - point.parameter).abs() <= 1e-12);
    }
    // Closing in on the edge costs a bounded number of evaluations: each approach halves
    // the step from at most max_step to min_step (log2(0.2/1e-9) ≈ 28 refusals) and
    // grows it by 1.5 per accepted point, so a few hundred residuals, not the point budget.
    assert!(line.residuals < 1000, "{} residuals", line.residuals);
    assert!(run.points.len() < 500, "{} points", run.points.len());
}
