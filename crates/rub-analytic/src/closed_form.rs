//! The closed form of one contact between a Jeffcott rotor and a particle stator
//! (physics.md §2.1, Black 1968, Crandall 1990), written independently of the
//! receptance code so that the two can check each other.
//!
//! With `a_j = k_j − m_j W²` (N/m):
//!
//! ```text
//! P(W) = (a_r² + c_r²W²)(μ a_s + c_s W) + (a_s² + c_s²W²)(μ a_r + c_r W)
//! ```
//!
//! whirl at `W` is admissible iff `P(W) ≤ 0`, and the whip frequencies are the positive
//! real roots of `P`. `P` is a polynomial of degree 6 in `W`; its roots are the
//! eigenvalues of the companion matrix, polished by Newton on `P`. This module knows
//! nothing of the general solver.

use nalgebra::DMatrix;

use crate::error::{require_non_negative, require_positive, Result};

/// One contact, Jeffcott rotor against a particle stator (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleContact {
    /// Rotor mass `m_r` (kg), > 0.
    pub rotor_mass: f64,
    /// Rotor stiffness `k_r` (N/m), ≥ 0.
    pub rotor_stiffness: f64,
    /// Rotor damping `c_r` (N·s/m), ≥ 0.
    pub rotor_damping: f64,
    /// Stator mass `m_s` (kg), > 0.
    pub stator_mass: f64,
    /// Stator stiffness `k_s` (N/m), ≥ 0.
    pub stator_stiffness: f64,
    /// Stator damping `c_s` (N·s/m), ≥ 0.
    pub stator_damping: f64,
    /// Coulomb coefficient `μ`, > 0.
    pub friction_coefficient: f64,
    /// Clearance `C` (m), > 0.
    pub clearance: f64,
    /// Rotor radius `R` (m), > 0.
    pub radius: f64,
}

impl SingleContact {
    /// Checks every parameter's documented range.
    pub fn validate(&self) -> Result<()> {
        require_positive("rotor_mass", self.rotor_mass)?;
        require_non_negative("rotor_stiffness", self.rotor_stiffness)?;
        require_non_negative("rotor_damping", self.rotor_damping)?;
        require_positive("stator_mass", self.stator_mass)?;
        require_non_negative("stator_stiffness", self.stator_stiffness)?;
        require_non_negative("stator_damping", self.stator_damping)?;
        require_positive("friction_coefficient", self.friction_coefficient)?;
        require_positive("clearance", self.clearance)?;
        require_positive("radius", self.radius)
    }

    /// `P(W)` (N³/m³ up to the unit of `c W`), `W` the backward precession (rad/s).
    pub fn polynomial(&self, backward_precession: f64) -> f64 {
        let w = backward_precession;
        let mu = self.friction_coefficient;
        let a_r = self.rotor_stiffness - self.rotor_mass * w * w;
        let a_s = self.stator_stiffness - self.stator_mass * w * w;
        let c_r = self.rotor_damping;
        let c_s = self.stator_damping;
        (a_r * a_r + c_r * c_r * w * w) * (mu * a_s + c_s * w)
            + (a_s * a_s + c_s * c_s * w * w) * (mu * a_r + c_r * w)
    }

    /// Coefficients of `P`, lowest degree first (`p[k]` multiplies `W^k`), by expanding
    /// the products of the module doc term by term.
    pub fn coefficients(&self) -> [f64; 7] {
        let mu = self.friction_coefficient;
        // (a² + c²W²) with a = k − mW²: k² + (c² − 2km)W² + m²W⁴.
        let square = |k: f64, m: f64, c: f64| [k * k, 0.0, c * c - 2.0 * k * m, 0.0, m * m];
        // (μ a + c W) = μk + cW − μmW².
        let linear = |k: f64, m: f64, c: f64| [mu * k, c, -mu * m];
        let mut out = [0.0; 7];
        let pairs = [
            (
                square(self.rotor_stiffness, self.rotor_mass, self.rotor_damping),
                linear(self.stator_stiffness, self.stator_mass, self.stator_damping),
            ),
            (
                square(self.stator_stiffness, self.stator_mass, self.stator_damping),
                linear(self.rotor_stiffness, self.rotor_mass, self.rotor_damping),
            ),
        ];
        for (quartic, quadratic) in pairs {
            for (i, a) in quartic.iter().enumerate() {
                for (j, b) in quadratic.iter().enumerate() {
                    out[i + j] += a * b;
                }
            }
        }
        out
    }

    /// The positive real roots of `P` (rad/s), ascending: the whip frequencies and the
    /// whirl band edges. Roots at `W = 0` (a free rotor or stator) are left out.
    pub fn positive_roots(&self) -> Vec<f64> {
        let coefficients = self.coefficients();
        let scale = coefficients.iter().fold(0.0_f64, |acc, c| acc.max(c.abs()));
        // Strip negligible leading coefficients and zero roots (trailing zeros).
        let mut high = 6;
        while high > 0 && coefficients[high].abs() <= 1e-14 * scale {
            high -= 1;
        }
        let mut low = 0;
        while low < high && coefficients[low].abs() <= 1e-300 {
            low += 1;
        }
        let degree = high - low;
        if degree == 0 {
            return Vec::new();
        }
        // Companion matrix of the monic polynomial Σ c_k/c_high W^(k−low).
        let leading = coefficients[high];
        let companion = DMatrix::from_fn(degree, degree, |row, col| {
            if row == 0 {
                -coefficients[high - 1 - col] / leading
            } else if col + 1 == row {
                1.0
            } else {
                0.0
            }
        });
        let eigenvalues = companion.complex_eigenvalues();
        let mut roots: Vec<f64> = eigenvalues
            .iter()
            .filter(|lambda| lambda.re > 0.0 && lambda.im.abs() <= 1e-6 * lambda.norm())
            .map(|lambda| self.polish(lambda.re))
            .collect();
        roots.sort_by(f64::total_cmp);
        roots.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
        roots
    }

    /// Newton on `P` from `start` with the derivative from the coefficients.
    fn polish(&self, start: f64) -> f64 {
        let coefficients = self.coefficients();
        let mut w = start;
        for _ in 0..20 {
            let (mut value, mut slope) = (0.0, 0.0);
            for c in coefficients.iter().rev() {
                slope = slope * w + value;
                value = value * w + c;
            }
            if slope == 0.0 {
                break;
            }
            let step = value / slope;
            w -= step;
            if step.abs() <= 1e-15 * w.abs() {
                break;
            }
        }
        w
    }

    /// Whirl spin window `[W_0, W_1]·C/R` (rad/s) of a band `[W_0, W_1]` (rad/s).
    pub fn spin_window(&self, lower: f64, upper: f64) -> (f64, f64) {
        let ratio = self.clearance / self.radius;
        (lower * ratio, upper * ratio)
    }

    /// Normal and friction force (N) of whirl at `W` from Black's polar receptances,
    /// `−N + iF = C D_r D_s/(D_r + D_s)` with `D_j = k_j − m_j ω² + i c_j ω`, `ω = −W`.
    pub fn whirl_forces(&self, backward_precession: f64) -> (f64, f64) {
        let omega = -backward_precession;
        let direct =
            |k: f64, m: f64, c: f64| num_complex::Complex64::new(k - m * omega * omega, c * omega);
        let rotor = direct(self.rotor_stiffness, self.rotor_mass, self.rotor_damping);
        let stator = direct(self.stator_stiffness, self.stator_mass, self.stator_damping);
        let force = self.clearance * rotor * stator / (rotor + stator);
        (-force.re, force.im)
    }
}
