//! Root finding used by the solvers: Brent's method on a bracket, and all roots of
//! `g: ℝᵐ → ℝᵐ` on a box by a grid scan (cells where every component changes sign
//! among the corners) followed by Newton with a central-difference Jacobian.
//! Knows nothing of contacts: callers pass closures.

use crate::error::AnalyticError;

/// Brent's method (Brent 1973, "Algorithms for minimization without derivatives",
/// ch. 4, procedure `zero`): a root of a continuous `f` on `[a, b]` with
/// `f(a) f(b) ≤ 0`, to the absolute tolerance `4 ε|x| + tolerance`. Returns `(x, f(x))`,
/// or [`AnalyticError::RootNotConverged`] if `f` is not finite at an end or an iterate, the
/// ends do not bracket a sign change, or [`BRENT_MAX_ITERATIONS`] pass without
/// convergence (Brent's bound for these tolerances is far below it: ≈ 60 on `[0, 1]`).
pub(crate) fn brent<E: From<AnalyticError>>(
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    tolerance: f64,
    f: &mut dyn FnMut(f64) -> Result<f64, E>,
) -> Result<(f64, f64), E> {
    brent_limited(a, b, (fa, fb), tolerance, BRENT_MAX_ITERATIONS, f)
}

/// Iteration limit of [`brent`].
pub(crate) const BRENT_MAX_ITERATIONS: usize = 200;

fn brent_limited<E: From<AnalyticError>>(
    mut a: f64,
    mut b: f64,
    (mut fa, mut fb): (f64, f64),
    tolerance: f64,
    max_iterations: usize,
    f: &mut dyn FnMut(f64) -> Result<f64, E>,
) -> Result<(f64, f64), E> {
    let failure = |(a, b, x, fx): (f64, f64, f64, f64), iterations, reason| {
        E::from(AnalyticError::RootNotConverged {
            lower: a.min(b),
            upper: a.max(b),
            estimate: x,
            residual: fx,
            iterations,
            reason,
        })
    };
    if !(fa.is_finite() && fb.is_finite()) {
        return Err(failure((a, b, b, fb), 0, "f is not finite at an end"));
    }
    if (fa > 0.0 && fb > 0.0) || (fa < 0.0 && fb < 0.0) {
        return Err(failure(
            (a, b, b, fb),
            0,
            "f has the same sign at both ends",
        ));
    }
    if fa == 0.0 {
        return Ok((a, fa));
    }
    if fb == 0.0 {
        return Ok((b, fb));
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for iteration in 0..max_iterations {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tolerance;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok((b, fb));
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let q0 = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * q0 * (q0 - r) - (b - a) * (r - 1.0));
                q = (q0 - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < 3.0 * m * q - (tol * q).abs() && p < (0.5 * e * q).abs() {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
        if !fb.is_finite() {
            return Err(failure(
                (b, c, b, fb),
                iteration + 1,
                "f is not finite inside the bracket",
            ));
        }
    }
    // The bracket as the next iteration would see it.
    let other = if (fb > 0.0) == (fc > 0.0) { a } else { c };
    Err(failure(
        (b, other, b, fb),
        max_iterations,
        "iteration limit reached",
    ))
}

/// `g(x, out)`: writes `g(x)` into `out`, `Ok(false)` where `g` is undefined.
pub(crate) type VectorFunction<'a, E> = dyn FnMut(&[f64], &mut [f64]) -> Result<bool, E> + 'a;

/// One axis of a scan box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    pub min: f64,
    pub max: f64,
    /// Grid nodes, ≥ 2 (for a periodic axis the node at `max` is the one at `min`).
    pub points: usize,
    /// Periodic with period `max − min` (phases).
    pub periodic: bool,
}

impl Axis {
    fn node(&self, idx: usize) -> f64 {
        let intervals = if self.periodic {
            self.points
        } else {
            self.points - 1
        };
        self.min + (self.max - self.min) * idx as f64 / intervals as f64
    }
    fn cells(&self) -> usize {
        if self.periodic {
            self.points
        } else {
            self.points - 1
        }
    }
    fn node_of_corner(&self, cell: usize, offset: usize) -> usize {
        (cell + offset) % self.points
    }
}

/// Work done by a grid root search (for cost reports and tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RootSearchWork {
    /// Function evaluations on the scan grid.
    pub grid_evaluations: usize,
    /// Cells that passed the sign-change test and started a local solve.
    pub local_starts: usize,
    /// Newton iterations (or Brent steps) over all local solves.
    pub local_iterations: usize,
}

/// Tolerances of [`grid_roots`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RootTolerances {
    /// Brent's absolute tolerance on the single unknown (`m = 1`).
    pub brent: f64,
    /// Newton stops once `max |g|` is below this.
    pub newton_residual: f64,
    /// A local solve is accepted only if `max |g|` ends below this (rejects poles,
    /// where a bounded `g` changes sign without vanishing).
    pub accept_residual: f64,
    /// Roots closer than this per axis (periodic axes modulo the period) are merged.
    pub merge: Vec<f64>,
}

/// Every root found of `g` on the box. `g(x, out)` returns `false` where `g` is undefined.
/// For `m = 1` each bracket is refined by Brent; for `m > 1` Newton runs from the cell
/// centre (see [`RootTolerances`]).
pub(crate) fn grid_roots<E: From<AnalyticError>>(
    axes: &[Axis],
    tolerances: &RootTolerances,
    g: &mut VectorFunction<'_, E>,
) -> Result<(Vec<Vec<f64>>, RootSearchWork), E> {
    let dims = axes.len();
    let n_nodes: usize = axes.iter().map(|axis| axis.points).product();
    let mut values = vec![f64::NAN; n_nodes * dims];
    let mut valid = vec![false; n_nodes];
    let mut work = RootSearchWork::default();
    let mut point = vec![0.0; dims];
    let mut out = vec![0.0; dims];
    let index_of = |multi: &[usize]| -> usize {
        let mut flat = 0;
        for (axis_idx, axis) in axes.iter().enumerate() {
            flat = flat * axis.points + multi[axis_idx];
        }
        flat
    };
    let mut multi = vec![0usize; dims];
    for flat in 0..n_nodes {
        let mut rest = flat;
        for axis_idx in (0..dims).rev() {
            multi[axis_idx] = rest % axes[axis_idx].points;
            rest /= axes[axis_idx].points;
        }
        for axis_idx in 0..dims {
            point[axis_idx] = axes[axis_idx].node(multi[axis_idx]);
        }
        work.grid_evaluations += 1;
        if g(&point, &mut out)? && out.iter().all(|v| v.is_finite()) {
            valid[flat] = true;
            values[flat * dims..(flat + 1) * dims].copy_from_slice(&out);
        }
    }
    let n_cells: usize = axes.iter().map(Axis::cells).product();
    let n_corners = 1usize << dims;
    let mut roots: Vec<Vec<f64>> = Vec::new();
    let mut cell_multi = vec![0usize; dims];
    let mut corner_multi = vec![0usize; dims];
    for cell in 0..n_cells {
        let mut rest = cell;
        for axis_idx in (0..dims).rev() {
            cell_multi[axis_idx] = rest % axes[axis_idx].cells();
            rest /= axes[axis_idx].cells();
        }
        // Sign-change test: every component takes both signs (or a zero) over the corners.
        let mut all_valid = true;
        let mut has_negative = vec![false; dims];
        let mut has_positive = vec![false; dims];
        for corner in 0..n_corners {
            for axis_idx in 0..dims {
                corner_multi[axis_idx] =
                    axes[axis_idx].node_of_corner(cell_multi[axis_idx], (corner >> axis_idx) & 1);
            }
            let flat = index_of(&corner_multi);
            if !valid[flat] {
                all_valid = false;
                break;
            }
            for component in 0..dims {
                let value = values[flat * dims + component];
                has_negative[component] |= value <= 0.0;
                has_positive[component] |= value >= 0.0;
            }
        }
        if !all_valid || !(0..dims).all(|c| has_negative[c] && has_positive[c]) {
            continue;
        }
        work.local_starts += 1;
        let root = if dims == 1 {
            let axis = axes[0];
            let lower = axis.node(cell_multi[0]);
            let upper = lower + (axis.max - axis.min) / axis.cells() as f64;
            let f_lower = values[axis.node_of_corner(cell_multi[0], 0)];
            let f_upper = values[axis.node_of_corner(cell_multi[0], 1)];
            let mut iterations = 0usize;
            let mut undefined = false;
            let mut scalar = |x: f64| -> Result<f64, E> {
                iterations += 1;
                let mut value = [f64::NAN];
                if g(&[x], &mut value)? {
                    Ok(value[0])
                } else {
                    undefined = true;
                    Ok(f64::NAN)
                }
            };
            let found = brent(
                lower,
                upper,
                f_lower,
                f_upper,
                tolerances.brent,
                &mut scalar,
            );
            work.local_iterations += iterations;
            match found {
                Ok((x, fx)) => (fx.abs() <= tolerances.accept_residual).then(|| vec![x]),
                // `g` undefined inside the cell (Brent stops at the first such point): the
                // sign change is across a gap, not a root.
                Err(_) if undefined => None,
                Err(error) => return Err(error),
            }
        } else {
            for axis_idx in 0..dims {
                let lower = axes[axis_idx].node(cell_multi[axis_idx]);
                point[axis_idx] = lower
                    + 0.5 * (axes[axis_idx].max - axes[axis_idx].min)
                        / axes[axis_idx].cells() as f64;
            }
            newton(axes, &point, tolerances, &mut work, g)?
        };
        if let Some(mut root) = root {
            let inside = root
                .iter()
                .zip(axes)
                .all(|(x, axis)| axis.periodic || (*x >= axis.min && *x <= axis.max));
            if !inside {
                continue;
            }
            for (x, axis) in root.iter_mut().zip(axes) {
                if axis.periodic {
                    let period = axis.max - axis.min;
                    let mut offset = (*x - axis.min).rem_euclid(period);
                    // rem_euclid of −ε is period − ε: fold that back onto 0.
                    if period - offset <= 1e-12 * period {
                        offset = 0.0;
                    }
                    *x = axis.min + offset;
                }
            }
            let duplicate = roots.iter().any(|existing| {
                existing
                    .iter()
                    .zip(&root)
                    .zip(axes)
                    .zip(&tolerances.merge)
                    .all(|(((a, b), axis), tol)| {
                        let mut difference = (a - b).abs();
                        if axis.periodic {
                            let period = axis.max - axis.min;
                            difference = difference.min(period - difference);
                        }
                        difference <= *tol
                    })
            });
            if !duplicate {
                roots.push(root);
            }
        }
    }
    Ok((roots, work))
}

/// Newton from `start` with a central-difference Jacobian and step halving on `max |g|`.
fn newton<E>(
    axes: &[Axis],
    start: &[f64],
    tolerances: &RootTolerances,
    work: &mut RootSearchWork,
    g: &mut VectorFunction<'_, E>,
) -> Result<Option<Vec<f64>>, E> {
    let dims = axes.len();
    let mut x = start.to_vec();
    let mut value = vec![0.0; dims];
    if !g(&x, &mut value)? {
        return Ok(None);
    }
    let norm = |v: &[f64]| v.iter().fold(0.0_f64, |acc, e| acc.max(e.abs()));
    let mut jacobian = vec![0.0; dims * dims];
    let mut plus = vec![0.0; dims];
    let mut minus = vec![0.0; dims];
    let mut trial = vec![0.0; dims];
    let mut trial_value = vec![0.0; dims];
    let mut pivots = vec![0usize; dims];
    for _ in 0..60 {
        if norm(&value) <= tolerances.newton_residual {
            return Ok(Some(x));
        }
        work.local_iterations += 1;
        // Central differences: step 1e-6 of the axis span gives truncation error ~1e-12
        // relative, ample since Newton only needs a descent direction near the root.
        for col in 0..dims {
            let step = 1e-6 * (axes[col].max - axes[col].min);
            trial.copy_from_slice(&x);
            trial[col] += step;
            if !g(&trial, &mut plus)? {
                return Ok(None);
            }
            trial[col] -= 2.0 * step;
            if !g(&trial, &mut minus)? {
                return Ok(None);
            }
            for row in 0..dims {
                jacobian[row * dims + col] = (plus[row] - minus[row]) / (2.0 * step);
            }
        }
        let mut delta: Vec<f64> = value.iter().map(|v| -v).collect();
        if rub_model::lu::factor(&mut jacobian, dims, &mut pivots).is_err() {
            return Ok(None);
        }
        rub_model::lu::solve(&jacobian, dims, &pivots, &mut delta);
        let current = norm(&value);
        let mut factor = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            for idx in 0..dims {
                trial[idx] = x[idx] + factor * delta[idx];
            }
            if g(&trial, &mut trial_value)? && norm(&trial_value) < current {
                accepted = true;
                break;
            }
            factor *= 0.5;
        }
        if !accepted {
            // Stalled at the rounding floor: accept if close enough.
            return Ok((current <= tolerances.accept_residual).then_some(x));
        }
        x.copy_from_slice(&trial);
        value.copy_from_slice(&trial_value);
        // Leave when wandering far outside the box (another cell will find that root).
        let far = x.iter().zip(axes).any(|(v, axis)| {
            !axis.periodic
                && (*v < axis.min - (axis.max - axis.min) || *v > axis.max + (axis.max - axis.min))
        });
        if far {
            return Ok(None);
        }
    }
    Ok((norm(&value) <= tolerances.accept_residual).then_some(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_the_cube_root_of_two() {
        let mut calls = 0;
        let mut f = |x: f64| -> Result<f64, AnalyticError> {
            calls += 1;
            Ok(x * x * x - 2.0)
        };
        let (x, _) = brent(0.0, 2.0, -2.0, 6.0, 1e-14, &mut f).unwrap();
        // Brent's stopping rule: |x − root| ≤ 4ε|x| + tolerance ≈ 1.5e-14.
        assert!((x - 2f64.powf(1.0 / 3.0)).abs() < 2e-14);
        assert!(calls < 20, "{calls} evaluations");
    }

    #[test]
    fn brent_that_runs_out_of_iterations_is_an_error_not_an_answer() {
        // Far from converged after 3 iterations on [0, 2] (needs ≈ 10): an error that
        // names the bracket, not Ok with a wrong root.
        let mut f = |x: f64| -> Result<f64, AnalyticError> { Ok(x * x * x - 2.0) };
        let error = brent_limited(0.0, 2.0, (-2.0, 6.0), 1e-14, 3, &mut f).unwrap_err();
        let AnalyticError::RootNotConverged {
            lower,
            upper,
            iterations,
            reason,
            ..
        } = error
        else {
            panic!("{error:?}");
        };
        assert_eq!((iterations, reason), (3, "iteration limit reached"));
        let root = 2f64.powf(1.0 / 3.0);
        assert!(lower <= root && root <= upper, "[{lower}, {upper}]");
        assert!(upper - lower > 1e-14, "[{lower}, {upper}] is converged");
    }

    #[test]
    fn brent_refuses_a_non_finite_function_and_a_missing_bracket() {
        let mut nan_inside = |x: f64| -> Result<f64, AnalyticError> {
            Ok(if x > 0.5 && x < 1.5 {
                f64::NAN
            } else {
                x - 1.0
            })
        };
        let error = brent(0.0, 2.0, -1.0, 1.0, 1e-14, &mut nan_inside).unwrap_err();
        assert!(
            error.to_string().contains("not finite inside the bracket"),
            "{error}"
        );
        let mut f = |x: f64| -> Result<f64, AnalyticError> { Ok(x * x + 1.0) };
        let error = brent(-1.0, 1.0, 2.0, 2.0, 1e-14, &mut f).unwrap_err();
        assert!(error.to_string().contains("same sign"), "{error}");
    }

    #[test]
    fn grid_roots_finds_all_intersections_of_a_circle_and_a_line() {
        // x² + y² = 1 and y = x/2: roots ±(2, 1)/√5.
        let axes = [
            Axis {
                min: -2.0,
                max: 2.0,
                points: 41,
                periodic: false,
            },
            Axis {
                min: -2.0,
                max: 2.0,
                points: 41,
                periodic: false,
            },
        ];
        let mut g = |x: &[f64], out: &mut [f64]| -> Result<bool, AnalyticError> {
            out[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
            out[1] = x[1] - 0.5 * x[0];
            Ok(true)
        };
        let tolerances = RootTolerances {
            brent: 1e-15,
            newton_residual: 1e-14,
            accept_residual: 1e-12,
            merge: vec![1e-9, 1e-9],
        };
        let (roots, work) = grid_roots(&axes, &tolerances, &mut g).unwrap();
        assert_eq!(roots.len(), 2, "{roots:?}");
        for root in roots {
            assert!((root[0].abs() - 2.0 / 5f64.sqrt()).abs() < 1e-12);
        }
        assert_eq!(work.grid_evaluations, 41 * 41);
    }
}
