//! ROSS's evaluation of a speed-dependent bearing or seal coefficient table of four
//! or more points: the cubic smoothing spline of `scipy.interpolate.UnivariateSpline`
//! with its defaults (degree 3, unit weights, smoothing `s = m` for `m` points,
//! extrapolated outside the table), which is Dierckx's FITPACK `curfit` (Dierckx,
//! *Curve and Surface Fitting with Splines*, 1993, §5.2; routines `fpcurf`, `fpknot`,
//! `fpdisc`, `fprati`, `fpgivs`, `fprota`, `fpback`, `fpbspl`, `splev`).
//!
//! The algorithm is followed step for step, knots and iteration included, because the
//! smoothing spline is defined by them: the least-squares polynomial first, knots
//! added one interval at a time (at the data point in the middle of the interval of
//! largest residual) until the residual sum drops below `s` or the spline
//! interpolates, then the smoothing parameter `p` found by FITPACK's rational
//! iteration to `|fp − s| < 0.001 s`. Arrays are indexed from 1, as in the routines,
//! with slot 0 unused. Nothing here knows ROSS's file format.

// The loops keep FITPACK's counters and element-by-element copies, so that each line
// can be checked against the Fortran it follows.
#![allow(clippy::explicit_counter_loop, clippy::manual_memcpy)]

/// Degree of ROSS's spline.
const K: usize = 3;
const K1: usize = K + 1;
const K2: usize = K + 2;
/// FITPACK `curfit`'s relative tolerance on `fp − s` and its iteration limit.
const TOL: f64 = 0.001;
const MAXIT: usize = 20;

/// A fitted spline: knots and B-spline coefficients (1-based, slot 0 unused).
#[derive(Debug, Clone)]
pub struct SmoothingSpline {
    t: Vec<f64>,
    c: Vec<f64>,
    n: usize,
}

fn fpgivs(piv: f64, ww: &mut f64) -> (f64, f64) {
    let store = piv.abs();
    let dd = if store >= *ww {
        store * (1.0 + (*ww / piv).powi(2)).sqrt()
    } else {
        *ww * (1.0 + (piv / *ww).powi(2)).sqrt()
    };
    let cos = *ww / dd;
    let sin = piv / dd;
    *ww = dd;
    (cos, sin)
}

fn fprota(cos: f64, sin: f64, a: &mut f64, b: &mut f64) {
    let stor1 = *a;
    let stor2 = *b;
    *b = cos * stor2 + sin * stor1;
    *a = cos * stor1 - sin * stor2;
}

/// The `k + 1` non-zero B-splines of degree `k` at `x`, `t(l) <= x < t(l+1)`.
fn fpbspl(t: &[f64], k: usize, x: f64, l: usize) -> [f64; 7] {
    let mut h = [0.0; 7];
    let mut hh = [0.0; 7];
    h[1] = 1.0;
    for j in 1..=k {
        hh[1..=j].copy_from_slice(&h[1..=j]);
        h[1] = 0.0;
        for i in 1..=j {
            let li = l + i;
            let lj = li - j;
            if t[li] == t[lj] {
                h[i + 1] = 0.0;
                continue;
            }
            let f = hh[i] / (t[li] - t[lj]);
            h[i] += f * (t[li] - x);
            h[i + 1] = f * (x - t[lj]);
        }
    }
    h
}

/// Back substitution of the banded upper-triangular `a c = z` (bandwidth `k`).
fn fpback(a: &[Vec<f64>], z: &[f64], n: usize, k: usize) -> Vec<f64> {
    let mut c = vec![0.0; n + 1];
    let k1 = k - 1;
    c[n] = z[n] / a[n][1];
    let mut i = n - 1;
    if i == 0 {
        return c;
    }
    for j in 2..=n {
        let mut store = z[i];
        let i1 = if j <= k1 { j - 1 } else { k1 };
        let mut m = i;
        for l in 1..=i1 {
            m += 1;
            store -= c[m] * a[i][l + 1];
        }
        c[i] = store / a[i][1];
        i -= 1;
    }
    c
}

/// Discontinuity jumps of the k-th derivative of the B-splines at the interior knots.
fn fpdisc(t: &[f64], n: usize) -> Vec<Vec<f64>> {
    let nk1 = n - K1;
    let nrint = nk1 - K;
    let an = nrint as f64;
    let fac = an / (t[nk1 + 1] - t[K1]);
    let mut b = vec![vec![0.0; K2 + 1]; n + 1];
    let mut h = [0.0; 12];
    for l in K2..=nk1 {
        let lmk = l - K1;
        for j in 1..=K1 {
            let ik = j + K1;
            let lj = l + j;
            let lk = lj - K2;
            h[j] = t[l] - t[lk];
            h[ik] = t[l] - t[lj];
        }
        let mut lp = lmk;
        for j in 1..=K2 {
            let mut jk = j;
            let mut prod = h[j];
            for _ in 1..=K {
                jk += 1;
                prod = prod * h[jk] * fac;
            }
            let lk = lp + K1;
            b[lmk][j] = (t[lk] - t[lp]) / prod;
            lp += 1;
        }
    }
    b
}

fn fprati(p1: &mut f64, f1: &mut f64, p2: f64, f2: f64, p3: &mut f64, f3: &mut f64) -> f64 {
    let p = if *p3 > 0.0 {
        let h1 = *f1 * (f2 - *f3);
        let h2 = f2 * (*f3 - *f1);
        let h3 = *f3 * (*f1 - f2);
        -(*p1 * p2 * h3 + p2 * *p3 * h1 + *p3 * *p1 * h2) / (*p1 * h1 + p2 * h2 + *p3 * h3)
    } else {
        (*p1 * (*f1 - *f3) * f2 - p2 * (f2 - *f3) * *f1) / ((*f1 - f2) * *f3)
    };
    if f2 < 0.0 {
        *p3 = p2;
        *f3 = f2;
    } else {
        *p1 = p2;
        *f1 = f2;
    }
    p
}

/// Adds a knot at the middle data point of the interval of largest residual sum that
/// holds data (FITPACK `fpknot`); `false` when no interval qualifies.
#[allow(clippy::too_many_arguments)]
fn fpknot(
    x: &[f64],
    t: &mut [f64],
    n: &mut usize,
    fpint: &mut [f64],
    nrdata: &mut [usize],
    nrint: &mut usize,
    istart: usize,
) -> bool {
    let k = (*n - *nrint - 1) / 2;
    let mut fpmax = 0.0;
    let mut jbegin = istart;
    let (mut number, mut maxpt, mut maxbeg) = (0, 0, 0);
    for j in 1..=*nrint {
        let jpoint = nrdata[j];
        if !(fpmax >= fpint[j] || jpoint == 0) {
            fpmax = fpint[j];
            number = j;
            maxpt = jpoint;
            maxbeg = jbegin;
        }
        jbegin += jpoint + 1;
    }
    if maxpt == 0 {
        // No interval with data inside and a residual (FITPACK never gets here on
        // finite data, since fp > s; non-finite data can): add no knot.
        return false;
    }
    let ihalf = maxpt / 2 + 1;
    let nrx = maxbeg + ihalf;
    let next = number + 1;
    if next <= *nrint {
        for j in next..=*nrint {
            let jj = next + *nrint - j;
            fpint[jj + 1] = fpint[jj];
            nrdata[jj + 1] = nrdata[jj];
            let jk = jj + k;
            t[jk + 1] = t[jk];
        }
    }
    nrdata[number] = ihalf - 1;
    nrdata[next] = maxpt - ihalf;
    let am = maxpt as f64;
    fpint[number] = fpmax * nrdata[number] as f64 / am;
    fpint[next] = fpmax * nrdata[next] as f64 / am;
    t[next + k] = x[nrx];
    *n += 1;
    *nrint += 1;
    true
}

impl SmoothingSpline {
    /// Fits `UnivariateSpline(x, y)` (strictly increasing `x`, at least four points).
    pub fn fit(x_data: &[f64], y_data: &[f64]) -> Self {
        let m = x_data.len();
        assert!(
            m > K && y_data.len() == m,
            "at least k + 1 points, x and y alike"
        );
        // 1-based copies.
        let mut x = vec![0.0; m + 1];
        let mut y = vec![0.0; m + 1];
        x[1..].copy_from_slice(x_data);
        y[1..].copy_from_slice(y_data);
        let w = 1.0;
        let s = m as f64;
        let xb = x[1];
        let xe = x[m];
        let nest = (m + K1).max(2 * K + 3);
        let nmin = 2 * K1;
        let nmax = m + K1;
        let acc = TOL * s;
        let mut t = vec![0.0; nest + 1];
        let mut fpint = vec![0.0; nest + 1];
        let mut nrdata = vec![0usize; nest + 1];
        let mut a = vec![vec![0.0; K1 + 1]; nest + 1];
        let mut z = vec![0.0; nest + 1];
        let mut q = vec![[0.0; K1 + 1]; m + 1];
        let mut c = vec![0.0; nest + 1];
        let mut n = nmin;
        let mut fpold = 0.0;
        let mut nplus: usize = 0;
        nrdata[1] = m - 2;
        let mut ier: i32 = 0;
        let mut fp0 = 0.0;
        // Part 1: the number of knots and their position.
        'knots: loop {
            if n == nmax {
                // Knots as for interpolation (k odd: at the data points); reached when
                // knots were added up to nmax (with m = k + 1 there are none inside).
                let mk1 = m - K1;
                let mut i = K2;
                let mut j = K / 2 + 2;
                for _ in 0..mk1 {
                    t[i] = x[j];
                    i += 1;
                    j += 1;
                }
            }
            for _iteration in 1..=m {
                if n == nmin {
                    ier = -2;
                }
                let nrint = n - nmin + 1;
                let nk1 = n - K1;
                let mut i = n;
                for j in 1..=K1 {
                    t[j] = xb;
                    t[i] = xe;
                    i -= 1;
                }
                let mut fp = 0.0;
                for i in 1..=nk1 {
                    z[i] = 0.0;
                    a[i][1..=K1].fill(0.0);
                }
                let mut l = K1;
                for it in 1..=m {
                    let xi = x[it];
                    let mut yi = y[it] * w;
                    while !(xi < t[l + 1] || l == nk1) {
                        l += 1;
                    }
                    let mut h = fpbspl(&t, K, xi, l);
                    for i in 1..=K1 {
                        q[it][i] = h[i];
                        h[i] *= w;
                    }
                    let mut j = l - K1;
                    for i in 1..=K1 {
                        j += 1;
                        let piv = h[i];
                        if piv == 0.0 {
                            continue;
                        }
                        let (cos, sin) = fpgivs(piv, &mut a[j][1]);
                        fprota(cos, sin, &mut yi, &mut z[j]);
                        if i == K1 {
                            break;
                        }
                        let mut i2 = 1;
                        for i1 in i + 1..=K1 {
                            i2 += 1;
                            let (left, right) = (&mut h[i1], &mut a[j][i2]);
                            fprota(cos, sin, left, right);
                        }
                    }
                    fp += yi * yi;
                }
                if ier == -2 {
                    fp0 = fp;
                }
                let solved = fpback(&a, &z, nk1, K1);
                c[..solved.len()].copy_from_slice(&solved);
                let fpms = fp - s;
                if fpms.abs() < acc {
                    return Self { t, c, n };
                }
                if fpms < 0.0 {
                    // Part 2 unless the polynomial is already the answer.
                    if ier == -2 {
                        return Self { t, c, n };
                    }
                    return Self::smooth(&x, &y, w, s, acc, t, n, &a, &z, &q, fp0, fpms);
                }
                if n == nmax {
                    // Interpolating spline.
                    return Self { t, c, n };
                }
                if ier == 0 {
                    let mut npl1 = nplus * 2;
                    let rn = nplus as f64;
                    if fpold - fp > acc {
                        npl1 = (rn * fpms / (fpold - fp)) as usize;
                    }
                    nplus = (nplus * 2).min(npl1.max(nplus / 2).max(1));
                } else {
                    nplus = 1;
                    ier = 0;
                }
                fpold = fp;
                // Residual sums per knot interval.
                let mut fpart = 0.0;
                let mut i = 1;
                let mut l = K2;
                let mut new = false;
                for it in 1..=m {
                    if !(x[it] < t[l] || l > nk1) {
                        new = true;
                        l += 1;
                    }
                    let mut term = 0.0;
                    let mut l0 = l - K2;
                    for j in 1..=K1 {
                        l0 += 1;
                        term += c[l0] * q[it][j];
                    }
                    let term = (w * (term - y[it])).powi(2);
                    fpart += term;
                    if new {
                        let store = term * 0.5;
                        fpint[i] = fpart - store;
                        i += 1;
                        fpart = store;
                        new = false;
                    }
                }
                fpint[nrint] = fpart;
                let mut nrint = nrint;
                for _ in 1..=nplus {
                    if !fpknot(&x, &mut t, &mut n, &mut fpint, &mut nrdata, &mut nrint, 1) {
                        return Self { t, c, n };
                    }
                    if n == nmax {
                        continue 'knots;
                    }
                    if n == nest {
                        break;
                    }
                }
            }
            // FITPACK's safe bound on the number of trials: keep the last spline.
            return Self { t, c, n };
        }
    }

    /// Part 2 of `fpcurf`: the smoothing spline on the knots found, `p` iterated to
    /// `f(p) = fp − s = 0`.
    #[allow(clippy::too_many_arguments)]
    fn smooth(
        x: &[f64],
        y: &[f64],
        w: f64,
        s: f64,
        acc: f64,
        t: Vec<f64>,
        n: usize,
        a: &[Vec<f64>],
        z: &[f64],
        q: &[[f64; K1 + 1]],
        fp0: f64,
        fpms_inf: f64,
    ) -> Self {
        let m = x.len() - 1;
        let nk1 = n - K1;
        let nmin = 2 * K1;
        let b = fpdisc(&t, n);
        let mut p1 = 0.0;
        let mut f1 = fp0 - s;
        let mut p3 = -1.0;
        let mut f3 = fpms_inf;
        let mut p: f64 = (1..=nk1).map(|i| a[i][1]).sum();
        p = nk1 as f64 / p;
        let mut ich1 = false;
        let mut ich3 = false;
        let n8 = n - nmin;
        let mut c = vec![0.0; n + 1];
        for iteration in 1..=MAXIT {
            let pinv = 1.0 / p;
            let mut g = vec![vec![0.0; K2 + 1]; n + 1];
            let mut rhs = vec![0.0; n + 1];
            for i in 1..=nk1 {
                rhs[i] = z[i];
                g[i][K2] = 0.0;
                g[i][1..=K1].copy_from_slice(&a[i][1..=K1]);
            }
            for it in 1..=n8 {
                let mut h = [0.0; K2 + 2];
                for i in 1..=K2 {
                    h[i] = b[it][i] * pinv;
                }
                let mut yi = 0.0;
                for j in it..=nk1 {
                    let piv = h[1];
                    let (cos, sin) = fpgivs(piv, &mut g[j][1]);
                    fprota(cos, sin, &mut yi, &mut rhs[j]);
                    if j == nk1 {
                        break;
                    }
                    let i2 = if j > n8 { nk1 - j } else { K1 };
                    for i in 1..=i2 {
                        let i1 = i + 1;
                        fprota(cos, sin, &mut h[i1], &mut g[j][i1]);
                        h[i] = h[i1];
                    }
                    h[i2 + 1] = 0.0;
                }
            }
            let solved = fpback(&g, &rhs, nk1, K2);
            c[..solved.len()].copy_from_slice(&solved);
            let mut fp = 0.0;
            let mut l = K2;
            for it in 1..=m {
                if !(x[it] < t[l] || l > nk1) {
                    l += 1;
                }
                let mut l0 = l - K2;
                let mut term = 0.0;
                for j in 1..=K1 {
                    l0 += 1;
                    term += c[l0] * q[it][j];
                }
                fp += (w * (term - y[it])).powi(2);
            }
            let fpms = fp - s;
            if fpms.abs() < acc || iteration == MAXIT {
                break;
            }
            let p2 = p;
            let f2 = fpms;
            if !ich3 {
                if f2 - f3 <= acc {
                    // The initial p is too large.
                    p3 = p2;
                    f3 = f2;
                    p *= 0.04;
                    if p <= p1 {
                        p = p1 * 0.9 + p2 * 0.1;
                    }
                    continue;
                }
                if f2 < 0.0 {
                    ich3 = true;
                }
            }
            if !ich1 {
                if f1 - f2 <= acc {
                    // The initial p is too small.
                    p1 = p2;
                    f1 = f2;
                    p /= 0.04;
                    if p3 < 0.0 {
                        continue;
                    }
                    if p >= p3 {
                        p = p2 * 0.1 + p3 * 0.9;
                    }
                    continue;
                }
                if f2 > 0.0 {
                    ich1 = true;
                }
            }
            if f2 >= f1 || f2 <= f3 {
                // FITPACK's ier = 2: the iteration left its bracket; keep this spline.
                break;
            }
            p = fprati(&mut p1, &mut f1, p2, f2, &mut p3, &mut f3);
        }
        Self { t, c, n }
    }

    /// The spline at `x`, extrapolated by the end polynomial pieces outside the knots
    /// (`splev` with `ext = 0`, UnivariateSpline's default).
    pub fn evaluate(&self, x: f64) -> f64 {
        let n = self.n;
        let nk1 = n - K1;
        let mut l = K1;
        let mut l1 = l + 1;
        while !(x < self.t[l1] || l == nk1) {
            l = l1;
            l1 = l + 1;
        }
        let h = fpbspl(&self.t, K, x, l);
        let mut ll = l - K1;
        let mut sp = 0.0;
        for hj in h.iter().skip(1).take(K1) {
            ll += 1;
            sp += self.c[ll] * hj;
        }
        sp
    }
}

/// The speed column (rad/s, 4000 to 11000 rpm) of bearing 0's tables in both compressor
/// examples of tests/data/ross (ROSS 2 and ROSS 3 files), shared by the tests that compare
/// this crate's interpolation of those tables with SciPy's.
#[cfg(test)]
pub(crate) const BEARING_0_SPEEDS: [f64; 8] = [
    418.87902047863906,
    523.5987755982989,
    628.3185307179587,
    733.0382858376183,
    837.7580409572781,
    942.4777960769379,
    1047.1975511965977,
    1151.9173063162575,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_reproduced_exactly_inside_and_outside_the_table() {
        // A cubic polynomial is its own least-squares polynomial (fp = 0 <= s), so
        // the fit must return it; extrapolation extends the same polynomial. Round-off
        // of the Givens reduction on values ~1e7: 1e-9 relative is ample.
        let x: Vec<f64> = (0..7).map(|i| 100.0 + 150.0 * i as f64).collect();
        let cubic = |x: f64| 2.0e6 + 3.0e3 * x - 1.5 * x * x + 4.0e-4 * x * x * x;
        let y: Vec<f64> = x.iter().map(|&x| cubic(x)).collect();
        let spline = SmoothingSpline::fit(&x, &y);
        for probe in [0.0, 100.0, 333.0, 1000.0, 1200.0] {
            let expected = cubic(probe);
            assert!(
                (spline.evaluate(probe) / expected - 1.0).abs() < 1e-9,
                "{probe}: {} vs {expected}",
                spline.evaluate(probe)
            );
        }
    }

    #[test]
    fn scipy_gives_the_same_splines_on_ross_compressor_tables() {
        // References: SciPy 1.17.1 `UnivariateSpline(frequency, values)(speed)` on two
        // tables of tests/data/ross/compressor-example.toml
        // (scripts/peers/ross_spline_reference.py): bearing 0's cxy needs FITPACK's
        // smoothing iteration on 10 knots (of 8 points), seal 1's cxx is the
        // least-squares cubic. The same algorithm in the same arithmetic agreed bit for
        // bit on all 112 tables of that file at 0, 500, 1000 and 1500 rad/s; 1e-12 of
        // the table's largest value leaves room for a compiler's different rounding
        // (fused multiply-adds) and nothing for a different knot or p.
        let bearing_frequency = BEARING_0_SPEEDS;
        let cxy = [
            -551.6670437099255,
            -310.1496252215098,
            -188.54155082635654,
            -119.07924289419412,
            -75.18019910295988,
            -44.84647996991768,
            -22.339179104040536,
            -5.18935838202359,
        ];
        let cxy_scipy = [
            -3987.518284339093,
            -353.5452081232683,
            -31.52726900414642,
            5.4200146904505075,
        ];
        let seal_frequency = [
            209.43951023931953,
            418.87902047863906,
            628.3185307179587,
            837.7580409572781,
            1047.1975511965977,
            1256.6370614359173,
        ];
        let cxx = [74107.0, 73866.0, 73474.0, 72946.0, 72298.0, 71545.0];
        let cxx_scipy = [
            74181.33333333337,
            73731.2513150122,
            72453.71595449504,
            70558.86615582327,
        ];
        for (x, y, reference, knots) in [
            (&bearing_frequency[..], &cxy[..], cxy_scipy, 10),
            (&seal_frequency[..], &cxx[..], cxx_scipy, 8),
        ] {
            let spline = SmoothingSpline::fit(x, y);
            assert_eq!(spline.n, knots);
            let scale = y.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
            for (speed, expected) in [0.0, 500.0, 1000.0, 1500.0].iter().zip(reference) {
                let ours = spline.evaluate(*speed);
                assert!(
                    (ours - expected).abs() <= 1e-12 * scale,
                    "{speed}: {ours} vs SciPy {expected}"
                );
            }
        }
    }

    #[test]
    fn large_scattered_values_end_on_interpolation_knots_with_fp_equal_to_s() {
        // Values of order 1e8 with scatter far above sqrt(s) need every knot
        // (n = m + k + 1, the interpolation knots); the least-squares spline on them
        // interpolates (fp = 0 < s), so FITPACK goes on to the smoothing spline on those
        // knots with fp = s: its sum of squared residuals must equal s = m to FITPACK's
        // own tolerance, 0.001 s (this is the definition, not a measured value).
        let x = [418.9, 523.6, 628.3, 733.0, 837.8, 942.5, 1047.2, 1151.9];
        let y = [
            1.14e8, 1.33e8, 1.52e8, 1.66e8, 1.83e8, 1.95e8, 2.09e8, 2.21e8,
        ];
        let spline = SmoothingSpline::fit(&x, &y);
        assert_eq!(spline.n, x.len() + K1);
        let fp: f64 = x
            .iter()
            .zip(y)
            .map(|(xi, yi)| (spline.evaluate(*xi) - yi).powi(2))
            .sum();
        let s = x.len() as f64;
        assert!((fp - s).abs() < TOL * s, "fp = {fp}, s = {s}");
    }
}
