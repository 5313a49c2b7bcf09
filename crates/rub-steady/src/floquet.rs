//! Floquet stability of a periodic orbit: the eigenvalues (multipliers) of its monodromy
//! matrix `M = ∂Φ_T/∂y₀`, the least-stable one and the kind of bifurcation it would
//! cause by leaving the unit circle.
//!
//! An autonomous orbit (free period) has one multiplier equal to 1 exactly: `f(y₀)` is
//! mapped to itself (`M f(y₀) = f(Φ_T(y₀)) = f(y₀)`), the time-shift symmetry. It is
//! removed as the rotating-frame zero of the circular solutions is (the multiplier
//! nearest to 1; its distance from 1 is reported so a caller can see it is
//! rounding-small). A forced orbit (period `2π/Ω`) has no such multiplier.
//!
//! The orbit is stable when every other multiplier lies inside the unit circle. The
//! least-stable multiplier (largest modulus) names how stability is lost when it crosses:
//! a real multiplier through +1 is a fold (saddle-node of periodic orbits), a real one
//! through −1 a flip (period doubling), a complex pair a Neimark–Sacker bifurcation (a
//! torus: the orbit becomes modulated). The Floquet exponent `ln μ / T` of a multiplier is
//! its growth rate (1/s), comparable to the eigenvalues of the circular branches
//! (docs/analytic.md, "Periodic orbits by shooting").

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{Result, SteadyError};
use crate::stability::{eigenvalues, eigenvector, ContactModeShape};

/// How a multiplier leaves (or would leave) the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MultiplierKind {
    /// Real and positive: through +1, a fold of periodic orbits.
    Fold,
    /// Real and negative: through −1, a flip (period doubling).
    Flip,
    /// One of a complex pair: a Neimark–Sacker bifurcation onto a torus.
    NeimarkSacker,
}

impl MultiplierKind {
    /// The kind of multiplier `value` (real when its imaginary part is exactly zero, as
    /// the real Schur form returns real eigenvalues).
    pub fn of(value: Complex64) -> Self {
        if value.im != 0.0 {
            MultiplierKind::NeimarkSacker
        } else if value.re >= 0.0 {
            MultiplierKind::Fold
        } else {
            MultiplierKind::Flip
        }
    }

    /// Lower-case name for output.
    pub fn name(&self) -> &'static str {
        match self {
            MultiplierKind::Fold => "fold",
            MultiplierKind::Flip => "flip",
            MultiplierKind::NeimarkSacker => "neimark-sacker",
        }
    }
}

/// The Floquet stability of one periodic orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct FloquetStability {
    /// Multipliers without the time-shift's 1 (autonomous orbits), sorted by decreasing
    /// modulus.
    pub multipliers: Vec<Complex64>,
    /// `|μ − 1|` of the removed time-shift multiplier (autonomous orbits; rounding-small
    /// on a converged orbit), `None` for a forced orbit.
    pub trivial_distance: Option<f64>,
    /// Number of multipliers outside the unit circle.
    pub unstable_count: usize,
    /// The least-stable multiplier (largest modulus).
    pub least_stable: Complex64,
    /// Its kind.
    pub least_stable_kind: MultiplierKind,
    /// Its Floquet exponent `ln μ / T` (1/s; imaginary part modulo `2π/T`).
    pub least_stable_exponent: Complex64,
    /// Its mode shape at each contact (the eigenvector of `M` at `t = 0`).
    pub mode_shape: Vec<ContactModeShape>,
}

impl FloquetStability {
    /// Every multiplier (the time-shift's 1 removed) lies inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.unstable_count == 0
    }

    /// Numbers of multipliers outside the unit circle, all and real ones, for the
    /// continuation's event refinement (a complex pair counts two).
    pub fn signature(&self) -> crate::continuation::Signature {
        crate::continuation::Signature {
            unstable: self.unstable_count,
            unstable_real: self
                .multipliers
                .iter()
                .filter(|m| m.norm() > 1.0 && m.im == 0.0)
                .count(),
        }
    }
}

/// The Floquet stability of the orbit with monodromy `monodromy` and period `period`
/// (s); `autonomous` removes the time-shift multiplier; `mode_at` resolves the
/// least-stable eigenvector at the contacts; `spin` (rad/s) only labels errors.
pub fn floquet<F>(
    monodromy: &DMatrix<f64>,
    period: f64,
    autonomous: bool,
    spin: f64,
    mode_at: F,
) -> Result<FloquetStability>
where
    F: FnOnce(&nalgebra::DVector<Complex64>) -> Vec<ContactModeShape>,
{
    let dimension = monodromy.nrows();
    let mut values = eigenvalues(monodromy).ok_or(SteadyError::Eigenvalues { spin, dimension })?;
    let trivial_distance = if autonomous {
        let one = Complex64::new(1.0, 0.0);
        let nearest = (0..values.len())
            .min_by(|a, b| {
                (values[*a] - one)
                    .norm()
                    .total_cmp(&(values[*b] - one).norm())
            })
            .ok_or(SteadyError::Eigenvalues { spin, dimension })?;
        Some((values.remove(nearest) - one).norm())
    } else {
        None
    };
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    let least_stable = *values
        .first()
        .ok_or(SteadyError::Eigenvalues { spin, dimension })?;
    let vector = eigenvector(monodromy, least_stable).ok_or(SteadyError::Singular {
        what: "inverse iteration on the monodromy".into(),
        spin,
    })?;
    Ok(FloquetStability {
        unstable_count: values.iter().filter(|m| m.norm() > 1.0).count(),
        least_stable,
        least_stable_kind: MultiplierKind::of(least_stable),
        least_stable_exponent: least_stable.ln() / period,
        mode_shape: mode_at(&vector),
        multipliers: values,
        trivial_distance,
    })
}
