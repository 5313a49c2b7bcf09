//! The iteration matrix `I − cJ` of the implicit methods, factorised once and solved many
//! times.
//!
//! For a mechanical state `y = (q, q̇)` (see [`OdeSystem::second_order`]) the Jacobian is
//! `J = [[0, I], [A, B]]`, and `(I − cJ) x = r` splits into
//! `(I − cB − c²A) x₂ = r₂ + cA r₁`, `x₁ = r₁ + c x₂`: one `n × n` LU (the Schur complement
//! of the identity block) instead of a `2n × 2n` one, 8× fewer operations, and a solve of
//! about half the cost. Other systems factor the full matrix. Plain slices, preallocated;
//! the LU is the workspace's one ([`rub_model::lu`], with its size-specialised copies).
//!
//! A system in banded mass form (`M q̈ = F(t, q, q̇)` with `M`, `∂F/∂q`, `∂F/∂q̇` banded
//! after a reordering, [`OdeSystem::mass_band`]) skips `M⁻¹` altogether:
//! `I − cB − c²A = M⁻¹ (M − c ∂F/∂q̇ − c² ∂F/∂q) = M⁻¹ S_M`, so
//! `x₂ = S_M⁻¹ (M r₂ + c ∂F/∂q r₁)` with one banded LU of `S_M`
//! ([`rub_model::band::BandMatrix`]) and two banded products. For the 80-coordinate
//! flexible rotor/casing the factorisation is ≈ 3× and the Jacobian 10× cheaper than on
//! the dense Schur complement, and the Jacobian is written straight into the band.
//!
//! RADAU5 ([`crate::radau`]) also factors the same matrix at a complex coefficient `c`
//! ([`IterationMatrix::enable_complex`], [`IterationMatrix::factor_complex`]): the same
//! three forms in complex arithmetic (the complex banded `S_M` is a
//! `BandMatrix<Complex64>`), one complex LU of order `n` rather than a real one of order
//! `2n` on `[[Re, −Im], [Im, Re]]`, about half the operations for the same band.
//!
//! Also the linearisation the implicit methods share: `J` (analytic or differenced) and
//! `∂f/∂t` ([`linearise`], [`jacobian`]).
//!
//! [`OdeSystem::second_order`]: crate::OdeSystem::second_order
//! [`OdeSystem::mass_band`]: crate::OdeSystem::mass_band

use std::ops::{AddAssign, Mul, Neg};

use num_complex::Complex64;
use rub_model::band::BandMatrix;
use rub_model::lu;

use crate::error::{OdeError, Result};
use crate::{MassBand, OdeSystem, SolverKind, StepStats};

/// The banded mass form `M q̈ = F(t, q, q̇)` of an implicit method's matrix (see the
/// module docs), in the band order: shared by the iteration matrix and generalised-α's
/// factored matrix.
pub(crate) struct Banded {
    /// `order[new] = old`.
    pub(crate) order: Vec<usize>,
    pub(crate) mass: BandMatrix,
    /// `∂F/∂q`.
    pub(crate) stiffness: BandMatrix,
    /// `∂F/∂q̇`.
    pub(crate) damping: BandMatrix,
    /// LU of `m M − c_v ∂F/∂q̇ − c_q ∂F/∂q` (the iteration matrix's
    /// `S_M = M − c ∂F/∂q̇ − c² ∂F/∂q`).
    pub(crate) factors: BandMatrix,
    /// Scratch vectors in the band order.
    pub(crate) first: Vec<f64>,
    pub(crate) second: Vec<f64>,
    pub(crate) product: Vec<f64>,
}

impl Banded {
    /// For the mass band `mass` in the coordinate order `order`; the Jacobian bands and the
    /// factors take its shape.
    pub(crate) fn new(order: Vec<usize>, mass: BandMatrix) -> Self {
        let n = mass.n();
        let shape = || BandMatrix::new(n, mass.lower(), mass.upper());
        Self {
            order,
            stiffness: shape(),
            damping: shape(),
            factors: shape(),
            mass,
            first: vec![0.0; n],
            second: vec![0.0; n],
            product: vec![0.0; n],
        }
    }

    /// Writes `∂F/∂q`, `∂F/∂q̇` of `system` at `(time, state)` into the cleared bands,
    /// counted as one Jacobian evaluation.
    pub(crate) fn load<S: OdeSystem>(
        &mut self,
        system: &mut S,
        (time, state): (f64, &[f64]),
        stats: &mut StepStats,
    ) {
        self.stiffness.clear();
        self.damping.clear();
        let written = system.force_jacobian(time, state, &mut self.stiffness, &mut self.damping);
        assert!(
            written,
            "a system with a mass band must write its force Jacobian"
        );
        stats.jacobian_calls += 1;
    }

    /// Factors `m M − c_v ∂F/∂q̇ − c_q ∂F/∂q` from the loaded bands; `false` if singular.
    pub(crate) fn factor(&mut self, (leading, c_v, c_q): (f64, f64, f64)) -> bool {
        self.factors.set_combination(
            (leading, &self.mass),
            (-c_v, &self.damping),
            (-c_q, &self.stiffness),
        );
        self.factors.factor().is_ok()
    }
}

/// Forms `I − cJ` from the row-major `jacobian` into `matrix` and factorises it with
/// `pivots`; `false` if singular. With `half = Some(n)` (a `(q, q̇)` state of
/// `dimension = 2n`) the matrix is the Schur complement `S = I − cB − c²A` of the lower
/// block row `[A, B]` of `J`, else the full `dimension × dimension` matrix. The one form of
/// the real factorisation and of the complex one at a complex `c`.
fn factor_dense<T>(
    jacobian: &[f64],
    (half, dimension): (Option<usize>, usize),
    coefficient: T,
    (matrix, pivots): (&mut [T], &mut [usize]),
) -> bool
where
    T: lu::LuScalar + From<f64> + Neg<Output = T> + Mul<f64, Output = T> + AddAssign,
{
    let one = T::from(1.0);
    match half {
        Some(n) => {
            let square = coefficient * coefficient;
            for row in 0..n {
                let jacobian_row = &jacobian[(n + row) * dimension..(n + row + 1) * dimension];
                let (a, b) = jacobian_row.split_at(n);
                let entries = &mut matrix[row * n..(row + 1) * n];
                for col in 0..n {
                    entries[col] = -coefficient * b[col] - square * a[col];
                }
                entries[row] += one;
            }
            lu::factor(matrix, n, pivots).is_ok()
        }
        None => {
            for (entry, jac) in matrix.iter_mut().zip(jacobian) {
                *entry = -coefficient * *jac;
            }
            for i in 0..dimension {
                matrix[i * dimension + i] += one;
            }
            lu::factor(matrix, dimension, pivots).is_ok()
        }
    }
}

/// LU factors of `I − cJ` (full or on the second-order Schur complement).
pub(crate) struct IterationMatrix {
    dimension: usize,
    /// `n` when the state is `(q, q̇)` of `n` coordinates each.
    half: Option<usize>,
    coefficient: f64,
    /// `A = ∂q̈/∂q` (`n × n`), kept for the solve's `cA r₁`.
    lower_left: Vec<f64>,
    matrix: Vec<f64>,
    pivots: Vec<usize>,
    banded: Option<Box<Banded>>,
    /// The complex companion ([`IterationMatrix::enable_complex`]); `None` if not enabled.
    complex: Option<Box<ComplexFactors>>,
}

/// LU factors of `I − cJ` at a complex `c`, in the form of the real matrix beside it.
struct ComplexFactors {
    coefficient: Complex64,
    /// Dense: `n × n` (Schur complement) or full; empty when banded.
    matrix: Vec<Complex64>,
    pivots: Vec<usize>,
    /// Banded: LU of `M − c ∂F/∂q̇ − c² ∂F/∂q`.
    band: Option<BandMatrix<Complex64>>,
    /// Scratch of the solve: a complex vector and two real ones (`n` or the full size).
    vector: Vec<Complex64>,
    real: Vec<f64>,
    imaginary: Vec<f64>,
}

impl IterationMatrix {
    /// For a system of `dimension` states; `half` from [`OdeSystem::second_order`], used
    /// only if `2·half == dimension`.
    ///
    /// [`OdeSystem::second_order`]: crate::OdeSystem::second_order
    pub(crate) fn new(dimension: usize, half: Option<usize>) -> Self {
        let half = half.filter(|&n| 2 * n == dimension && n > 0);
        let size = half.unwrap_or(dimension);
        Self {
            dimension,
            half,
            coefficient: 0.0,
            lower_left: vec![0.0; if half.is_some() { size * size } else { 0 }],
            matrix: vec![0.0; size * size],
            pivots: vec![0; size],
            banded: None,
            complex: None,
        }
    }

    /// The iteration matrix `system` asks for: banded mass form if it offers one
    /// ([`OdeSystem::mass_band`]) on a `(q, q̇)` state, else the dense Schur complement
    /// ([`OdeSystem::second_order`]), else the full matrix.
    ///
    /// [`OdeSystem::mass_band`]: crate::OdeSystem::mass_band
    /// [`OdeSystem::second_order`]: crate::OdeSystem::second_order
    pub(crate) fn for_system<S: OdeSystem>(system: &S) -> Self {
        let dimension = system.dimension();
        let half = system.second_order();
        match (half, system.mass_band()) {
            (Some(n), Some(MassBand { order, mass }))
                if 2 * n == dimension && n > 0 && order.len() == n && mass.n() == n =>
            {
                Self {
                    dimension,
                    half: Some(n),
                    coefficient: 0.0,
                    lower_left: Vec::new(),
                    matrix: Vec::new(),
                    pivots: Vec::new(),
                    banded: Some(Box::new(Banded::new(order, mass))),
                    complex: None,
                }
            }
            _ => Self::new(dimension, half),
        }
    }

    /// Whether the Jacobian goes straight into the band ([`IterationMatrix::load_banded`])
    /// rather than through a dense `J`.
    pub(crate) fn is_banded(&self) -> bool {
        self.banded.is_some()
    }

    /// Loads `∂F/∂q`, `∂F/∂q̇` of a banded system at `(time, state)` (counted as a
    /// Jacobian evaluation); the next [`IterationMatrix::factor`] uses them.
    pub(crate) fn load_banded<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        stats: &mut StepStats,
    ) {
        let banded = self
            .banded
            .as_mut()
            .expect("load_banded on a banded iteration matrix");
        banded.load(system, (time, state), stats);
    }

    /// Loads `J` at `(time, state)` for the next [`IterationMatrix::factor`]: into the band
    /// ([`IterationMatrix::load_banded`]), else into the dense `jacobian`
    /// ([`dense_jacobian`], with `f(t, y)` from `start`).
    pub(crate) fn load_jacobian<S: OdeSystem>(
        &mut self,
        system: &mut S,
        at: (f64, &[f64]),
        jacobian: &mut [f64],
        start: StartRate<'_>,
        scratch: (&mut [f64], &mut [f64]),
        stats: &mut StepStats,
    ) {
        if self.is_banded() {
            self.load_banded(system, at.0, at.1, stats);
        } else {
            dense_jacobian(system, at, start, jacobian, scratch, stats);
        }
    }

    /// [`IterationMatrix::factor`] for an attempt of `solver` at `(time, step)`: counts the
    /// factorisation and turns a singular matrix into the error that names them.
    pub(crate) fn factor_for_step(
        &mut self,
        jacobian: &[f64],
        coefficient: f64,
        (solver, time, step): (SolverKind, f64, f64),
        stats: &mut StepStats,
    ) -> Result<()> {
        stats.factorisations += 1;
        regular_or_error(self.factor(jacobian, coefficient), (solver, time, step))
    }

    /// Factorises `I − cJ` for the row-major `jacobian`; `false` if singular.
    /// For a banded matrix `jacobian` is not read: `S_M` comes from the loaded band.
    pub(crate) fn factor(&mut self, jacobian: &[f64], coefficient: f64) -> bool {
        let dimension = self.dimension;
        self.coefficient = coefficient;
        if let Some(banded) = self.banded.as_mut() {
            // S_M = M − c ∂F/∂q̇ − c² ∂F/∂q.
            return banded.factor((1.0, coefficient, coefficient * coefficient));
        }
        if let Some(n) = self.half {
            // A = ∂q̈/∂q, the left block of J's lower block row, for the solve's cA r₁.
            for row in 0..n {
                let start = (n + row) * dimension;
                self.lower_left[row * n..(row + 1) * n]
                    .copy_from_slice(&jacobian[start..start + n]);
            }
        }
        let factors = (&mut self.matrix[..], &mut self.pivots[..]);
        factor_dense(jacobian, (self.half, dimension), coefficient, factors)
    }

    /// Overwrites `rhs` with `(I − cJ)⁻¹ rhs`.
    pub(crate) fn solve(&mut self, rhs: &mut [f64]) {
        if let Some(banded) = self.banded.as_mut() {
            Self::solve_banded(banded, self.coefficient, rhs);
            return;
        }
        match self.half {
            // Small sizes with the size a constant, as in `lu::solve`.
            Some(1) => self.solve_second_order(1, rhs),
            Some(2) => self.solve_second_order(2, rhs),
            Some(3) => self.solve_second_order(3, rhs),
            Some(4) => self.solve_second_order(4, rhs),
            Some(5) => self.solve_second_order(5, rhs),
            Some(6) => self.solve_second_order(6, rhs),
            Some(7) => self.solve_second_order(7, rhs),
            Some(8) => self.solve_second_order(8, rhs),
            Some(n) => self.solve_second_order(n, rhs),
            None => lu::solve(&self.matrix, self.dimension, &self.pivots, rhs),
        }
    }

    /// `x₂ = S_M⁻¹ (M r₂ + c ∂F/∂q r₁)`, `x₁ = r₁ + c x₂`, in the band order.
    fn solve_banded(banded: &mut Banded, coefficient: f64, rhs: &mut [f64]) {
        let n = banded.order.len();
        let (first, second) = rhs[..2 * n].split_at_mut(n);
        for (new, &old) in banded.order.iter().enumerate() {
            banded.first[new] = first[old];
            banded.second[new] = second[old];
        }
        banded.mass.multiply(&banded.second, &mut banded.product);
        banded.stiffness.multiply(&banded.first, &mut banded.second);
        for (product, through_stiffness) in banded.product.iter_mut().zip(&banded.second) {
            *product += coefficient * through_stiffness;
        }
        banded.factors.solve(&mut banded.product);
        for (new, &old) in banded.order.iter().enumerate() {
            second[old] = banded.product[new];
        }
        for (first, second) in first.iter_mut().zip(second.iter()) {
            *first += coefficient * second;
        }
    }

    /// Allocates the complex companion of this matrix, for
    /// [`IterationMatrix::factor_complex`] and [`IterationMatrix::solve_complex`].
    pub(crate) fn enable_complex(&mut self) {
        const ZERO: Complex64 = Complex64::new(0.0, 0.0);
        let size = self.half.unwrap_or(self.dimension);
        let band = self
            .banded
            .as_ref()
            .map(|b| BandMatrix::<Complex64>::zeros(size, b.mass.lower(), b.mass.upper()));
        let dense = if band.is_some() { 0 } else { size * size };
        self.complex = Some(Box::new(ComplexFactors {
            coefficient: ZERO,
            matrix: vec![ZERO; dense],
            pivots: vec![0; size],
            band,
            vector: vec![ZERO; size],
            real: vec![0.0; size],
            imaginary: vec![0.0; size],
        }));
    }

    /// [`IterationMatrix::factor_complex`] for an attempt of `solver` at `(time, step)`,
    /// counted as one factorisation.
    pub(crate) fn factor_complex_for_step(
        &mut self,
        jacobian: &[f64],
        coefficient: Complex64,
        (solver, time, step): (SolverKind, f64, f64),
        stats: &mut StepStats,
    ) -> Result<()> {
        stats.factorisations += 1;
        regular_or_error(
            self.factor_complex(jacobian, coefficient),
            (solver, time, step),
        )
    }

    /// Factorises `I − cJ` at a complex `c` (after [`IterationMatrix::enable_complex`];
    /// `false` if singular or not enabled), in the form of the real matrix. The
    /// second-order solve reads `A` from the last real [`IterationMatrix::factor`], which
    /// must have been given the same `jacobian`.
    pub(crate) fn factor_complex(&mut self, jacobian: &[f64], coefficient: Complex64) -> bool {
        let dimension = self.dimension;
        let Some(complex) = self.complex.as_mut() else {
            return false;
        };
        complex.coefficient = coefficient;
        let one = Complex64::new(1.0, 0.0);
        if let (Some(banded), Some(band)) = (self.banded.as_ref(), complex.band.as_mut()) {
            band.set_complex_combination(
                (one, &banded.mass),
                (-coefficient, &banded.damping),
                (-coefficient * coefficient, &banded.stiffness),
            );
            return band.factor().is_ok();
        }
        let factors = (&mut complex.matrix[..], &mut complex.pivots[..]);
        factor_dense(jacobian, (self.half, dimension), coefficient, factors)
    }

    /// Overwrites `(re, im)` with `(I − cJ)⁻¹ (re + i·im)` at the `c` of the last
    /// [`IterationMatrix::factor_complex`] (unchanged if the companion is not enabled).
    pub(crate) fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) {
        let Some(complex) = self.complex.as_mut() else {
            return;
        };
        let coefficient = complex.coefficient;
        if let Some(banded) = self.banded.as_mut() {
            Self::solve_banded_complex(banded, complex, re, im);
            return;
        }
        let ComplexFactors {
            matrix,
            pivots,
            vector,
            ..
        } = &mut **complex;
        match self.half {
            Some(n) => {
                let (re_first, re_second) = re[..2 * n].split_at_mut(n);
                let (im_first, im_second) = im[..2 * n].split_at_mut(n);
                let lower_left = &self.lower_left[..n * n];
                for row in 0..n {
                    let a = &lower_left[row * n..(row + 1) * n];
                    let (mut sum_re, mut sum_im) = (0.0, 0.0);
                    for col in 0..n {
                        sum_re += a[col] * re_first[col];
                        sum_im += a[col] * im_first[col];
                    }
                    vector[row] = Complex64::new(re_second[row], im_second[row])
                        + coefficient * Complex64::new(sum_re, sum_im);
                }
                lu::solve(matrix, n, pivots, vector);
                for row in 0..n {
                    let second = vector[row];
                    let first = coefficient * second;
                    re_second[row] = second.re;
                    im_second[row] = second.im;
                    re_first[row] += first.re;
                    im_first[row] += first.im;
                }
            }
            None => {
                let dimension = self.dimension;
                for ((value, re), im) in vector.iter_mut().zip(&*re).zip(&*im) {
                    *value = Complex64::new(*re, *im);
                }
                lu::solve(matrix, dimension, pivots, vector);
                for ((value, re), im) in vector.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
                    *re = value.re;
                    *im = value.im;
                }
            }
        }
    }

    /// The complex counterpart of [`IterationMatrix::solve_banded`]:
    /// `x₂ = S_M⁻¹ (M r₂ + c ∂F/∂q r₁)`, `x₁ = r₁ + c x₂`, in the band order.
    fn solve_banded_complex(
        banded: &mut Banded,
        complex: &mut ComplexFactors,
        re: &mut [f64],
        im: &mut [f64],
    ) {
        let n = banded.order.len();
        let coefficient = complex.coefficient;
        let (re_first, re_second) = re[..2 * n].split_at_mut(n);
        let (im_first, im_second) = im[..2 * n].split_at_mut(n);
        // M r₂, part by part.
        for (new, &old) in banded.order.iter().enumerate() {
            banded.first[new] = re_second[old];
            banded.second[new] = im_second[old];
        }
        banded.mass.multiply(&banded.first, &mut complex.real);
        banded.mass.multiply(&banded.second, &mut complex.imaginary);
        for ((value, re), im) in complex
            .vector
            .iter_mut()
            .zip(&complex.real)
            .zip(&complex.imaginary)
        {
            *value = Complex64::new(*re, *im);
        }
        // + c ∂F/∂q r₁.
        for (new, &old) in banded.order.iter().enumerate() {
            banded.first[new] = re_first[old];
            banded.second[new] = im_first[old];
        }
        banded.stiffness.multiply(&banded.first, &mut complex.real);
        banded
            .stiffness
            .multiply(&banded.second, &mut complex.imaginary);
        for ((value, re), im) in complex
            .vector
            .iter_mut()
            .zip(&complex.real)
            .zip(&complex.imaginary)
        {
            *value += coefficient * Complex64::new(*re, *im);
        }
        if let Some(band) = complex.band.as_ref() {
            band.solve(&mut complex.vector);
        }
        for (new, &old) in banded.order.iter().enumerate() {
            let second = complex.vector[new];
            let first = coefficient * second;
            re_second[old] = second.re;
            im_second[old] = second.im;
            re_first[old] += first.re;
            im_first[old] += first.im;
        }
    }

    #[inline(always)]
    fn solve_second_order(&self, n: usize, rhs: &mut [f64]) {
        let coefficient = self.coefficient;
        let lower_left = &self.lower_left[..n * n];
        let (first, second) = rhs[..2 * n].split_at_mut(n);
        // x₂ from S x₂ = r₂ + cA r₁.
        for row in 0..n {
            let mut sum = 0.0;
            for col in 0..n {
                sum += lower_left[row * n + col] * first[col];
            }
            second[row] += coefficient * sum;
        }
        lu::solve(&self.matrix, n, &self.pivots, second);
        // x₁ = r₁ + c x₂.
        for row in 0..n {
            first[row] += coefficient * second[row];
        }
    }
}

/// Where [`linearise`] writes: `∂f/∂t`, `J` (row-major), and two scratch vectors.
pub(crate) struct Linearisation<'a> {
    /// `∂f/∂t` (out).
    pub rate_time: &'a mut [f64],
    /// `J = ∂f/∂y`, row-major `n × n` (out).
    pub jacobian: &'a mut [f64],
    /// Scratch state, length `n`.
    pub scratch_state: &'a mut [f64],
    /// Scratch rate, length `n`.
    pub scratch_rate: &'a mut [f64],
}

/// The linearisation RODAS4 needs at `(t, y)` with `f(t, y)` given in
/// `rate_start`: `∂f/∂t` by a forward difference (one RHS call), and `J` from the system's
/// analytic Jacobian, or by forward differences (one RHS call per column) if it has none.
pub(crate) fn linearise<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    rate_start: &[f64],
    out: Linearisation<'_>,
    stats: &mut StepStats,
) {
    rate_time(system, time, state, rate_start, out.rate_time, stats);
    jacobian(
        system,
        time,
        state,
        rate_start,
        out.jacobian,
        (out.scratch_state, out.scratch_rate),
        stats,
    );
}

/// `∂f/∂t` at `(t, y)` by a forward difference about `f(t, y)` (`rate_start`), one RHS call.
pub(crate) fn rate_time<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    rate_start: &[f64],
    rate_time: &mut [f64],
    stats: &mut StepStats,
) {
    let time_step = f64::EPSILON.sqrt() * time.abs().max(1.0);
    system.rhs(time + time_step, state, rate_time);
    stats.rhs_calls += 1;
    for (value, start) in rate_time.iter_mut().zip(rate_start) {
        *value = (*value - start) / time_step;
    }
}

/// Where the differenced Jacobian takes `f(t, y)` from: the rate the method already holds
/// (RADAU5's `f(t₀, y₀)`), or a buffer it is evaluated into (one RHS call) only once the
/// system has said it has no analytic Jacobian (BDF, generalised-α).
pub(crate) enum StartRate<'a> {
    /// `f(t, y)`, held by the method.
    Held(&'a [f64]),
    /// Scratch for `f(t, y)`.
    Evaluate(&'a mut [f64]),
}

/// `J = ∂f/∂y` at `(t, y)` (row-major) with `f(t, y)` from `start`: the system's analytic
/// Jacobian, else forward differences ([`jacobian`]).
pub(crate) fn dense_jacobian<S: OdeSystem>(
    system: &mut S,
    (time, state): (f64, &[f64]),
    start: StartRate<'_>,
    out: &mut [f64],
    scratch: (&mut [f64], &mut [f64]),
    stats: &mut StepStats,
) {
    match start {
        StartRate::Held(rate) => jacobian(system, time, state, rate, out, scratch, stats),
        StartRate::Evaluate(rate) => {
            if system.jacobian(time, state, out) {
                stats.jacobian_calls += 1;
            } else {
                system.rhs(time, state, rate);
                stats.rhs_calls += 1;
                jacobian(system, time, state, rate, out, scratch, stats);
            }
        }
    }
}

/// `J = ∂f/∂y` at `(t, y)` (row-major), from the system's analytic Jacobian, or by forward
/// differences about `f(t, y)` (`rate`, used only then) with one RHS call per column.
pub(crate) fn jacobian<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    rate: &[f64],
    jacobian: &mut [f64],
    (scratch_state, scratch_rate): (&mut [f64], &mut [f64]),
    stats: &mut StepStats,
) {
    let n = state.len();
    stats.jacobian_calls += 1;
    if !system.jacobian(time, state, jacobian) {
        scratch_state.copy_from_slice(state);
        for col in 0..n {
            let increment = f64::EPSILON.sqrt() * state[col].abs().max(1e-5);
            scratch_state[col] = state[col] + increment;
            system.rhs(time, scratch_state, scratch_rate);
            stats.rhs_calls += 1;
            for row in 0..n {
                jacobian[row * n + col] = (scratch_rate[row] - rate[row]) / increment;
            }
            scratch_state[col] = state[col];
        }
    }
}

/// `Ok` for a factorisation that succeeded (`regular`), else the error naming the solver,
/// time and step of the attempt whose iteration matrix is singular.
fn regular_or_error(regular: bool, (solver, time, step): (SolverKind, f64, f64)) -> Result<()> {
    if regular {
        Ok(())
    } else {
        Err(OdeError::SingularIterationMatrix {
            solver: solver.name(),
            time,
            step,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::IterationMatrix;

    /// `J = [[0, I], [A, B]]` with a fixed pseudo-random `A`, `B` (`n` coordinates).
    fn mechanical_jacobian(n: usize) -> Vec<f64> {
        let dimension = 2 * n;
        let mut jacobian = vec![0.0; dimension * dimension];
        let mut seed = 12345_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
        };
        for row in 0..n {
            jacobian[row * dimension + n + row] = 1.0;
            for col in 0..dimension {
                jacobian[(n + row) * dimension + col] = next();
            }
        }
        jacobian
    }

    /// The Schur-complement solve and the full LU solve agree to rounding, and both
    /// invert `I − cJ` (residual below 1e-12 relative), for sizes on both sides of the
    /// unrolled ones.
    #[test]
    fn second_order_solve_matches_the_full_solve() {
        for n in [1, 2, 4, 8, 11] {
            let dimension = 2 * n;
            let jacobian = mechanical_jacobian(n);
            let coefficient = 0.037;
            let mut reduced = IterationMatrix::new(dimension, Some(n));
            let mut full = IterationMatrix::new(dimension, None);
            assert!(reduced.factor(&jacobian, coefficient));
            assert!(full.factor(&jacobian, coefficient));
            let rhs: Vec<f64> = (0..dimension).map(|i| (i as f64 * 0.7).sin()).collect();
            let mut x_reduced = rhs.clone();
            let mut x_full = rhs.clone();
            reduced.solve(&mut x_reduced);
            full.solve(&mut x_full);
            let scale = x_full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (a, b) in x_reduced.iter().zip(&x_full) {
                assert!((a - b).abs() <= 1e-12 * scale, "n {n}: {a} vs {b}");
            }
            for row in 0..dimension {
                let mut product = x_reduced[row];
                for col in 0..dimension {
                    product -= coefficient * jacobian[row * dimension + col] * x_reduced[col];
                }
                assert!(
                    (product - rhs[row]).abs() <= 1e-12 * scale,
                    "n {n}, row {row}"
                );
            }
        }
    }

    /// `M q̈ = −K q − C q̇ + F_c` on a chain of `n` masses numbered out of axial order,
    /// with `M`, `K`, `C` tridiagonal in the axial order and a cross-coupling (`C` not
    /// symmetric, as `C + ΩG`): the banded mass form and the dense Schur complement of
    /// `J = [[0, I], [−M⁻¹K, −M⁻¹C]]` solve `(I − cJ) x = r` alike.
    struct Chain {
        n: usize,
        /// `axial[k]` = coordinate at axial position `k`.
        axial: Vec<usize>,
        mass: Vec<f64>,
        stiffness: Vec<f64>,
        damping: Vec<f64>,
    }

    impl Chain {
        fn new(n: usize) -> Self {
            let axial: Vec<usize> = (0..n).map(|k| (k * 7 + 3) % n).collect();
            let (mut mass, mut stiffness, mut damping) =
                (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
            for k in 0..n {
                let i = axial[k];
                mass[i * n + i] = 2.0 + 0.1 * k as f64;
                stiffness[i * n + i] = 3e4 + 1e3 * k as f64;
                damping[i * n + i] = 5.0;
                if k + 1 < n {
                    let j = axial[k + 1];
                    mass[i * n + j] = 0.4;
                    mass[j * n + i] = 0.4;
                    stiffness[i * n + j] = -1e4;
                    stiffness[j * n + i] = -1e4;
                    damping[i * n + j] = 1.5;
                    damping[j * n + i] = -0.5;
                }
            }
            Self {
                n,
                axial,
                mass,
                stiffness,
                damping,
            }
        }
    }

    impl crate::OdeSystem for Chain {
        fn dimension(&self) -> usize {
            2 * self.n
        }
        fn rhs(&mut self, _time: f64, _state: &[f64], _derivative: &mut [f64]) {
            unreachable!("only the linearisation is used")
        }
        fn second_order(&self) -> Option<usize> {
            Some(self.n)
        }
        fn jacobian(&mut self, _time: f64, _state: &[f64], jacobian: &mut [f64]) -> bool {
            let n = self.n;
            let mass = nalgebra::DMatrix::from_row_slice(n, n, &self.mass);
            let inverse = mass.try_inverse().unwrap();
            let a = -&inverse * nalgebra::DMatrix::from_row_slice(n, n, &self.stiffness);
            let b = -&inverse * nalgebra::DMatrix::from_row_slice(n, n, &self.damping);
            jacobian.fill(0.0);
            for row in 0..n {
                jacobian[row * 2 * n + n + row] = 1.0;
                for col in 0..n {
                    jacobian[(n + row) * 2 * n + col] = a[(row, col)];
                    jacobian[(n + row) * 2 * n + n + col] = b[(row, col)];
                }
            }
            true
        }
        fn mass_band(&self) -> Option<crate::MassBand> {
            let n = self.n;
            let mut position = vec![0; n];
            for (k, &i) in self.axial.iter().enumerate() {
                position[i] = k;
            }
            let mut mass = rub_model::band::BandMatrix::new(n, 1, 1);
            for i in 0..n {
                for j in 0..n {
                    if self.mass[i * n + j] != 0.0 {
                        mass.add(position[i], position[j], self.mass[i * n + j]);
                    }
                }
            }
            Some(crate::MassBand {
                order: self.axial.clone(),
                mass,
            })
        }
        fn force_jacobian(
            &mut self,
            _time: f64,
            _state: &[f64],
            stiffness: &mut rub_model::band::BandMatrix,
            damping: &mut rub_model::band::BandMatrix,
        ) -> bool {
            let n = self.n;
            let mut position = vec![0; n];
            for (k, &i) in self.axial.iter().enumerate() {
                position[i] = k;
            }
            for i in 0..n {
                for j in 0..n {
                    if self.stiffness[i * n + j] != 0.0 {
                        stiffness.add(position[i], position[j], -self.stiffness[i * n + j]);
                    }
                    if self.damping[i * n + j] != 0.0 {
                        damping.add(position[i], position[j], -self.damping[i * n + j]);
                    }
                }
            }
            true
        }
    }

    /// Agreement to 1e-12 relative: both are backward-stable solves of the same
    /// well-conditioned system (`c = 3e-3`: `c²K/M ≈ 0.2`), in different operation orders.
    #[test]
    fn the_banded_mass_form_solves_as_the_dense_schur_complement() {
        use crate::{OdeSystem, StepStats};
        let n = 9;
        let mut chain = Chain::new(n);
        let dimension = 2 * n;
        let mut banded = IterationMatrix::for_system(&chain);
        assert!(banded.is_banded());
        let mut dense = IterationMatrix::new(dimension, Some(n));
        let mut jacobian = vec![0.0; dimension * dimension];
        assert!(chain.jacobian(0.0, &[0.0; 18], &mut jacobian));
        let mut stats = StepStats::default();
        banded.load_banded(&mut chain, 0.0, &[0.0; 18], &mut stats);
        assert_eq!(stats.jacobian_calls, 1);
        let coefficient = 3e-3;
        assert!(banded.factor(&[], coefficient));
        assert!(dense.factor(&jacobian, coefficient));
        let rhs: Vec<f64> = (0..dimension).map(|i| (i as f64 * 0.9).cos()).collect();
        let (mut x_banded, mut x_dense) = (rhs.clone(), rhs.clone());
        banded.solve(&mut x_banded);
        dense.solve(&mut x_dense);
        let scale = x_dense.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in x_banded.iter().zip(&x_dense) {
            assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
        }
    }

    /// The complex companion inverts `I − cJ` at a complex `c` in each of its three forms:
    /// the full and the second-order dense solves leave a residual below 1e-12 relative
    /// (backward-stable LUs of well-conditioned matrices, `|c|` such that `|c|²‖A‖ ≈ 0.3`),
    /// and the banded mass form agrees with the dense Schur complement to 1e-12.
    #[test]
    fn the_complex_solves_invert_the_complex_shifted_matrix() {
        use crate::{OdeSystem, StepStats};
        use num_complex::Complex64;
        let coefficient = Complex64::new(2.0e-3, -1.5e-3);
        let residual = |jacobian: &[f64], dimension: usize, x: &[Complex64], r: &[Complex64]| {
            let scale = x.iter().fold(0.0_f64, |m, v| m.max(v.norm()));
            (0..dimension)
                .map(|row| {
                    let mut product = x[row];
                    for col in 0..dimension {
                        product -= coefficient * jacobian[row * dimension + col] * x[col];
                    }
                    (product - r[row]).norm() / scale
                })
                .fold(0.0, f64::max)
        };
        let n = 9;
        let dimension = 2 * n;
        let mut chain = Chain::new(n);
        let mut jacobian = vec![0.0; dimension * dimension];
        assert!(chain.jacobian(0.0, &[0.0; 18], &mut jacobian));
        let rhs: Vec<Complex64> = (0..dimension)
            .map(|i| Complex64::new((i as f64 * 0.9).cos(), (i as f64 * 0.4).sin()))
            .collect();
        let solve = |matrix: &mut IterationMatrix| {
            let mut re: Vec<f64> = rhs.iter().map(|v| v.re).collect();
            let mut im: Vec<f64> = rhs.iter().map(|v| v.im).collect();
            matrix.solve_complex(&mut re, &mut im);
            re.iter()
                .zip(&im)
                .map(|(re, im)| Complex64::new(*re, *im))
                .collect::<Vec<_>>()
        };
        let mut full = IterationMatrix::new(dimension, None);
        let mut schur = IterationMatrix::new(dimension, Some(n));
        let mut banded = IterationMatrix::for_system(&chain);
        let mut stats = StepStats::default();
        banded.load_banded(&mut chain, 0.0, &[0.0; 18], &mut stats);
        for matrix in [&mut full, &mut schur, &mut banded] {
            matrix.enable_complex();
            assert!(matrix.factor(&jacobian, coefficient.re));
            assert!(matrix.factor_complex(&jacobian, coefficient));
        }
        let x_full = solve(&mut full);
        let x_schur = solve(&mut schur);
        let x_banded = solve(&mut banded);
        assert!(residual(&jacobian, dimension, &x_full, &rhs) < 1e-12);
        assert!(residual(&jacobian, dimension, &x_schur, &rhs) < 1e-12);
        let scale = x_schur.iter().fold(0.0_f64, |m, v| m.max(v.norm()));
        for (a, b) in x_banded.iter().zip(&x_schur) {
            assert!((a - b).norm() <= 1e-12 * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn a_state_that_is_not_q_and_q_dot_uses_the_full_matrix() {
        // Odd dimension (a bristle state added): `half` is ignored.
        let matrix = IterationMatrix::new(5, Some(2));
        assert!(matrix.half.is_none());
    }
}
