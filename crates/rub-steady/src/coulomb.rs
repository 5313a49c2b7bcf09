//! Steady whirl and whip with exact (set-valued) Coulomb friction and the compliant
//! normal law of the integrator: the `v_ε → 0` limit of [`crate::SteadyModel`]'s branches,
//! whose `k_c → ∞` limit is [`crate::rigid`] (physics.md §3, "Coulomb friction as the
//! set-valued limit"; docs/analytic.md, "The exact friction limit").
//!
//! The equations are `M q̈ + (C + ΩG) q̇ + K q = Σ_j P_jᵀ f_j` (`rub_model::RealForm`,
//! `P_j` the `2 × n` map of the relative contact displacement `d_j`) with
//! `f_j = −N_j u_j + F_j t_j` (`u_j = d_j/|d_j|`, `t_j = i u_j`, physics.md §1). The normal
//! force `N_j = N(δ_j, δ̇_j)` is the integrator's own law (`rub_dynamics::evaluate_contact`
//! with the friction switched off), `δ_j = |d_j| − C_j`, `δ̇_j = u_j·ḋ_j`. Each contact is
//! labelled ([`CoulombContact`]):
//!
//! * **rolling**: the slip `s_j = t_j·ḋ_j + ΩR_j = 0` is a constraint and `F_j` its
//!   multiplier, admissible while `|F_j| ≤ μ_j N_j`;
//! * **slipping** with direction `σ_j = sgn v_j`: `F_j = −μ_j N_j σ_j`, admissible while
//!   `σ_j v_j ≥ 0`;
//!
//! and every contact must press, `N_j > 0`. In the frame rotating at the precession `ω`
//! (the rotation of [`crate::SteadyModel`]) the state `x = [q, v]` obeys
//! `q' = v − ωJq`, `v' = M⁻¹(−Kq − (C + ΩG)v + Σ P_jᵀ f_j) − ωJv`; a circular orbit is an
//! equilibrium. Unknowns `[q, v, ω, F_rolling]`, equations the `2n` rates, the phase
//! condition `Im d₁ = 0` and one slip row per rolling contact. On the orbit `δ̇_j = 0`, so
//! the normal damping does not enter the solution; it enters its linearisation.
//!
//! **Linearisation** (index reduction on the velocity-level slip rows, as
//! [`crate::rigid`]): `x' = A x + B λ` with `λ` the rolling multipliers `δF_j` and
//! `H_v x = 0` the linearised slip rows `t_jᵀP_jδv − (u_j·ḋ_j)(t_jᵀP_jδq)/|d_j|`. Then
//! `λ = −(H_v B)⁻¹H_v A x`, `A_c = (I − B(H_v B)⁻¹H_v)A` maps `null H_v` into itself, and
//! `Zᵀ A_c Z` (dimension `2n − n_rolling`) has the eigenvalues. `A` carries `∂N/∂δ` and
//! `∂N/∂δ̇` of the compliant law (the normal damping). A slipping contact is smooth (its
//! `σ_j` is constant nearby). The rotation's zero is removed as in [`crate::stability()`]:
//! with a compliant normal law the rolling solutions are isolated in the relative contact
//! phases (`|d_j| = ΩR_j/W` fixes each penetration), so only the rotation is neutral.
//!
//! **Continuation**: [`CoulombModel`] is a [`Problem`] at fixed labels; [`trace_exact_branch`]
//! continues it, and where a label's admissibility ends (a rolling contact reaches
//! `|F_j| = μ_j N_j`, a slipping one `v_j = 0`, a contact `N_j = 0`) it locates the
//! boundary by Newton on the rates with the boundary condition appended, changes the label
//! (stick ↔ slip; lift-off ends the branch) and continues on the other side. A label change
//! that keeps the direction in spin is continuous (the same family goes on); one that turns
//! back is a nonsmooth fold. Where the corrector stalls on a near-family of relative phases
//! and the step reaches its limit, the direction is restarted a little further in spin
//! (`restart_beyond`), so the traced extent does not depend on where the seed fell.
//!
//! Units SI; `ω` signed (forward > 0), `Ω` the spin (rad/s). No IO.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rub_analytic::{ContactForces, RubModel};
use rub_dynamics::{
    evaluate_contact, ContactGeometry, ContactKinematics, ContactLaw, ContactResponse,
};
use rub_model::System;

use crate::branches::{
    checked_spin_range, seed_analytic_model, BranchPoint, BranchReport, BranchRequest, Fold, Seed,
};
use crate::contact_rows::ContactRows;
use crate::continuation::{
    continue_branch, newton, ContinuationPoint, ContinuationSettings, ContinuationWork, Jacobians,
    Problem, StopReason,
};
use crate::error::{Result, SteadyError};
use crate::rigid::{restrict_to_constraints, ConstrainedLinearisation};
use crate::solution::{
    orbit_scales, orbit_settings, orbit_state, ContactRegime, SteadyContact, SteadySolution,
};
use crate::stability::{contact_mode_shape, stability_of_matrix, Stability};
use crate::{Branch, SteadyModel};

/// The kinematics label of one contact in an exact-friction steady solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoulombContact {
    /// No slip, `|F| ≤ μN` (whirl).
    Rolling,
    /// Slip of sign `direction` (`+1` forward: whip; `−1` backward), `F = −μN·direction`.
    Slipping {
        /// `sgn v` (±1).
        direction: f64,
    },
}

impl CoulombContact {
    /// Lower-case name for output ("rolling", "slipping", "backward-slipping").
    pub fn name(&self) -> &'static str {
        match self {
            CoulombContact::Rolling => "rolling",
            CoulombContact::Slipping { direction } if *direction > 0.0 => "slipping",
            CoulombContact::Slipping { .. } => "backward-slipping",
        }
    }
}

/// One contact of a point: forces, slip and the geometry of the contact frame.
#[derive(Debug, Clone, Copy)]
struct ContactEval {
    response: ContactResponse,
    distance: f64,
    normal: [f64; 2],
    tangent: [f64; 2],
    /// `∂N/∂d` and `∂N/∂ḋ` (row vectors, 2 each).
    normal_by_displacement: [f64; 2],
    normal_by_velocity: [f64; 2],
    /// `F_t` (N): the multiplier (rolling) or `−μN σ` (slipping).
    friction: f64,
}

/// Why a label stops being admissible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundaryKind {
    /// A rolling contact reaches the cone `|F| = μN` (it starts to slip).
    StickToSlip,
    /// A slipping contact's slip reaches zero (it sticks).
    SlipToStick,
    /// A contact's normal force reaches zero (it opens).
    LiftOff,
    /// The precession reaches zero.
    Precession,
}

/// A label change (or a branch end) on a traced exact-friction branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    /// Spin (rad/s), located to Newton's tolerance.
    pub spin: f64,
    /// Precession `ω` (rad/s).
    pub precession: f64,
    /// Contact index.
    pub contact: usize,
    /// What happens.
    pub kind: BoundaryKind,
    /// `true` if the branch goes on in the same spin direction with the new label (a
    /// continuous change of regime), `false` if it turns back (a nonsmooth fold) or ends.
    pub continuous: bool,
}

/// The exact-friction equations of one isotropic rotor–stator model at fixed labels.
#[derive(Debug, Clone)]
pub struct CoulombModel {
    rows: ContactRows,
    laws: Vec<ContactLaw>,
    labels: Vec<CoulombContact>,
    /// Force scale (N) of the margins.
    force_scale: f64,
    /// The last point [`Problem::admissible`] refused: `(unknowns, spin)`.
    refused: Option<(Vec<f64>, f64)>,
}

impl CoulombModel {
    /// The exact-friction equations of `system` with the normal laws of `laws` (one per
    /// contact; their friction laws are not used), every contact rolling.
    pub fn new(system: &System, laws: Vec<ContactLaw>) -> Result<Self> {
        let rows = ContactRows::new(system)?;
        if laws.len() != rows.n_contacts() {
            return Err(SteadyError::OutOfRange {
                name: "number of contact laws".into(),
                value: laws.len() as f64,
                requirement: format!("must equal the number of contacts ({})", rows.n_contacts()),
            });
        }
        let labels = vec![CoulombContact::Rolling; rows.n_contacts()];
        Ok(Self {
            rows,
            laws,
            labels,
            force_scale: 1.0,
            refused: None,
        })
    }

    /// Number of real coordinates `n` (the state is `[q, q̇]`, length `2n`).
    pub fn n_coordinates(&self) -> usize {
        self.rows.n
    }

    /// Number of contacts.
    pub fn n_contacts(&self) -> usize {
        self.rows.n_contacts()
    }

    /// The current labels.
    pub fn labels(&self) -> &[CoulombContact] {
        &self.labels
    }

    /// Sets the labels (the unknowns' layout follows: one `F_j` per rolling contact).
    pub fn set_labels(&mut self, labels: Vec<CoulombContact>) -> Result<()> {
        if labels.len() != self.n_contacts() {
            return Err(SteadyError::OutOfRange {
                name: "number of contact labels".into(),
                value: labels.len() as f64,
                requirement: format!("must equal the number of contacts ({})", self.n_contacts()),
            });
        }
        self.labels = labels;
        Ok(())
    }

    /// Rolling contacts, in index order (the order of the `F_j` unknowns).
    fn rolling(&self) -> Vec<usize> {
        (0..self.n_contacts())
            .filter(|&j| self.labels[j] == CoulombContact::Rolling)
            .collect()
    }

    /// Contact `j` at unknowns `u` and spin `Ω`.
    fn contact(&self, contact: usize, unknowns: &[f64], spin: f64) -> ContactEval {
        let n = self.rows.n;
        let displacement = self.rows.displacement(contact, &unknowns[..n]);
        let velocity = self.rows.displacement(contact, &unknowns[n..2 * n]);
        // The integrator's normal law: friction off (μ = 0), so the force is −N u.
        let response = evaluate_contact(
            &self.laws[contact],
            &ContactGeometry {
                radius: self.rows.radii[contact],
                clearance: self.rows.clearances[contact],
                friction_coefficient: 0.0,
            },
            &ContactKinematics {
                displacement,
                velocity,
                spin,
                bristle: 0.0,
            },
        );
        let distance = displacement[0]
            .hypot(displacement[1])
            .max(f64::MIN_POSITIVE);
        let normal = [displacement[0] / distance, displacement[1] / distance];
        let tangent = [-normal[1], normal[0]];
        // ∂(−N u)/∂d = −u ∂N/∂d − N t tᵀ/r, and uᵀt = 0: ∂N/∂d = −uᵀ ∂(−Nu)/∂d.
        let project = |jac: &[[f64; 2]; 2]| {
            [
                -(normal[0] * jac[0][0] + normal[1] * jac[1][0]),
                -(normal[0] * jac[0][1] + normal[1] * jac[1][1]),
            ]
        };
        let normal_by_displacement = project(&response.jacobian_displacement);
        let normal_by_velocity = project(&response.jacobian_velocity);
        let friction = match self.labels[contact] {
            CoulombContact::Rolling => {
                let index = self.rolling().iter().position(|&j| j == contact);
                index.map_or(0.0, |k| unknowns[2 * n + 1 + k])
            }
            CoulombContact::Slipping { direction } => {
                -self.rows.friction_coefficients[contact] * response.normal_force * direction
            }
        };
        ContactEval {
            response,
            distance,
            normal,
            tangent,
            normal_by_displacement,
            normal_by_velocity,
            friction,
        }
    }

    /// `(Jy)` of the rotation's generator on an `n`-vector (physics.md §1).
    fn generator(&self, vector: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; vector.len()];
        for pair in &self.rows.pairs {
            out[pair.x_plane] = -pair.y_sign * vector[pair.y_plane];
            out[pair.y_plane] = pair.y_sign * vector[pair.x_plane];
        }
        out
    }

    /// The slip `v_j = t_j·ḋ_j + ΩR_j` (m/s).
    fn slip(&self, eval: &ContactEval) -> f64 {
        eval.response.slip_velocity
    }

    /// Per contact `(N_j, F_j, v_j)` at unknowns `u`, spin `Ω`.
    pub fn forces(&self, unknowns: &[f64], spin: f64) -> Vec<(f64, f64, f64)> {
        (0..self.n_contacts())
            .map(|j| {
                let eval = self.contact(j, unknowns, spin);
                (eval.response.normal_force, eval.friction, self.slip(&eval))
            })
            .collect()
    }

    /// The admissibility margins (dimensionless, ≥ 0 inside): per contact the normal force
    /// `N_j/N_s`, and the cone `(μN_j − |F_j|)/(μN_s)` (rolling) or the slip
    /// `σ_j v_j/(|Ω|R_j)` (slipping); last the precession `−ω/|ω_s|`.
    fn margins(&self, unknowns: &[f64], spin: f64) -> Vec<(usize, BoundaryKind, f64)> {
        let mut out = Vec::new();
        for j in 0..self.n_contacts() {
            let eval = self.contact(j, unknowns, spin);
            let normal = eval.response.normal_force;
            // The penetration, signed, so the margin is smooth through N = 0 (on a
            // steady orbit δ̇ = 0 and N > 0 exactly when δ > 0).
            out.push((
                j,
                BoundaryKind::LiftOff,
                eval.response.penetration / self.rows.clearances[j],
            ));
            match self.labels[j] {
                CoulombContact::Rolling => {
                    let mu = self.rows.friction_coefficients[j];
                    out.push((
                        j,
                        BoundaryKind::StickToSlip,
                        (mu * normal - eval.friction.abs()) / (mu * self.force_scale),
                    ));
                }
                CoulombContact::Slipping { direction } => {
                    let speed = (spin * self.rows.radii[j]).abs().max(f64::MIN_POSITIVE);
                    out.push((
                        j,
                        BoundaryKind::SlipToStick,
                        direction * self.slip(&eval) / speed,
                    ));
                }
            }
        }
        let precession = unknowns[2 * self.rows.n];
        out.push((0, BoundaryKind::Precession, -precession.signum()));
        out
    }

    /// The rates `[q', v']` (length `2n`), and when `jacobians` is given, `∂/∂[q, v]`
    /// (`2n × 2n`), `∂/∂F_rolling` (`2n × n_r`) and `∂/∂Ω` (length `2n`).
    #[allow(clippy::type_complexity)]
    fn rates(
        &self,
        unknowns: &[f64],
        spin: f64,
        mut jacobians: Option<(&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DVector<f64>)>,
    ) -> (Vec<f64>, Vec<ContactEval>) {
        let n = self.rows.n;
        let (q, rest) = unknowns.split_at(n);
        let v = &rest[..n];
        let omega = unknowns[2 * n];
        let evals: Vec<ContactEval> = (0..self.n_contacts())
            .map(|j| self.contact(j, unknowns, spin))
            .collect();
        let mut generalised = DVector::<f64>::zeros(n);
        let mut by_q = DMatrix::<f64>::zeros(n, n);
        let mut by_v = DMatrix::<f64>::zeros(n, n);
        let rolling = self.rolling();
        let mut by_f = DMatrix::<f64>::zeros(n, rolling.len());
        for (j, eval) in evals.iter().enumerate() {
            let ContactEval {
                response,
                distance,
                normal,
                tangent,
                normal_by_displacement,
                normal_by_velocity,
                friction,
            } = *eval;
            let force = [
                -response.normal_force * normal[0] + friction * tangent[0],
                -response.normal_force * normal[1] + friction * tangent[1],
            ];
            let slipping = match self.labels[j] {
                CoulombContact::Rolling => None,
                CoulombContact::Slipping { direction } => {
                    Some(-self.rows.friction_coefficients[j] * direction)
                }
            };
            // ∂f/∂d = ∂(−Nu)/∂d − F u tᵀ/r (+ c t ∂N/∂d slipping, F = cN);
            // ∂f/∂ḋ = ∂(−Nu)/∂ḋ (+ c t ∂N/∂ḋ).
            let mut by_d = response.jacobian_displacement;
            let mut by_rate = response.jacobian_velocity;
            if response.normal_force > 0.0 {
                for row in 0..2 {
                    for col in 0..2 {
                        by_d[row][col] -= friction * normal[row] * tangent[col] / distance;
                        if let Some(c) = slipping {
                            by_d[row][col] += c * tangent[row] * normal_by_displacement[col];
                            by_rate[row][col] += c * tangent[row] * normal_by_velocity[col];
                        }
                    }
                }
            } else {
                // An open contact carries no force; a rolling multiplier still acts.
                for row in 0..2 {
                    for col in 0..2 {
                        by_d[row][col] = -friction * normal[row] * tangent[col] / distance;
                        by_rate[row][col] = 0.0;
                    }
                }
            }
            let p = |axis: usize, col: usize| {
                if axis == 0 {
                    self.rows.relative_x[(j, col)]
                } else {
                    self.rows.relative_y[(j, col)]
                }
            };
            for row in 0..n {
                generalised[row] += p(0, row) * force[0] + p(1, row) * force[1];
            }
            if jacobians.is_some() {
                for row in 0..n {
                    for a in 0..2 {
                        let pa = p(a, row);
                        if pa == 0.0 {
                            continue;
                        }
                        for b in 0..2 {
                            let (kd, kv) = (by_d[a][b], by_rate[a][b]);
                            for col in 0..n {
                                let pb = p(b, col);
                                by_q[(row, col)] += pa * kd * pb;
                                by_v[(row, col)] += pa * kv * pb;
                            }
                        }
                    }
                }
                if let Some(k) = rolling.iter().position(|&c| c == j) {
                    for row in 0..n {
                        by_f[(row, k)] = p(0, row) * tangent[0] + p(1, row) * tangent[1];
                    }
                }
            }
        }
        let qv = DVector::from_column_slice(q);
        let vv = DVector::from_column_slice(v);
        let damping = &self.rows.damping + &self.rows.gyroscopic * spin;
        let accel =
            &self.rows.mass_inverse * (generalised - &self.rows.stiffness * &qv - &damping * &vv);
        let jq = self.generator(q);
        let jv = self.generator(v);
        let mut out = vec![0.0; 2 * n];
        for idx in 0..n {
            out[idx] = v[idx] - omega * jq[idx];
            out[n + idx] = accel[idx] - omega * jv[idx];
        }
        if let Some((by_state, by_force, by_spin)) = jacobians.as_mut() {
            by_state.fill(0.0);
            for idx in 0..n {
                by_state[(idx, n + idx)] = 1.0;
            }
            self.rows.add_generator(by_state, 0, 0, -omega);
            let coupling = &self.rows.mass_inverse * (by_q - &self.rows.stiffness);
            let dissipation = &self.rows.mass_inverse * (by_v - &damping);
            by_state.view_mut((n, 0), (n, n)).copy_from(&coupling);
            by_state.view_mut((n, n), (n, n)).copy_from(&dissipation);
            self.rows.add_generator(by_state, n, n, -omega);
            by_force.fill(0.0);
            by_force
                .view_mut((n, 0), (n, rolling.len()))
                .copy_from(&(&self.rows.mass_inverse * &by_f));
            by_spin.fill(0.0);
            let gyro = -(&self.rows.mass_inverse * (&self.rows.gyroscopic * &vv));
            for idx in 0..n {
                by_spin[n + idx] = gyro[idx];
            }
        }
        (out, evals)
    }

    /// The linearised slip rows `H_v` (`n_r × 2n`) of the rolling contacts.
    fn slip_rows(&self, unknowns: &[f64], evals: &[ContactEval]) -> DMatrix<f64> {
        let n = self.rows.n;
        let rolling = self.rolling();
        let mut rows = DMatrix::<f64>::zeros(rolling.len(), 2 * n);
        for (k, &j) in rolling.iter().enumerate() {
            let eval = &evals[j];
            let rate = self.rows.displacement(j, &unknowns[n..2 * n]);
            let radial_rate = rate[0] * eval.normal[0] + rate[1] * eval.normal[1];
            for col in 0..n {
                let tangent_row = eval.tangent[0] * self.rows.relative_x[(j, col)]
                    + eval.tangent[1] * self.rows.relative_y[(j, col)];
                rows[(k, n + col)] = tangent_row;
                rows[(k, col)] = -radial_rate * tangent_row / eval.distance;
            }
        }
        rows
    }

    /// `A_c` and the slip rows `H_v` about a converged `u` at spin `Ω` (module doc).
    fn constrained_parts(
        &self,
        unknowns: &[f64],
        spin: f64,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
        let dim = 2 * self.rows.n;
        let n_r = self.rolling().len();
        let mut a = DMatrix::zeros(dim, dim);
        let mut b = DMatrix::zeros(dim, n_r);
        let mut by_spin = DVector::zeros(dim);
        let (_, evals) = self.rates(unknowns, spin, Some((&mut a, &mut b, &mut by_spin)));
        let h = self.slip_rows(unknowns, &evals);
        if n_r == 0 {
            return Ok((a, h));
        }
        let mobility = &h * &b;
        let solved = mobility
            .lu()
            .solve(&(&h * &a))
            .ok_or(SteadyError::Singular {
                what: "rolling-contact mobility H_v M⁻¹ B".into(),
                spin,
            })?;
        Ok((&a - &b * solved, h))
    }

    /// The constrained linearisation about a converged `u` at spin `Ω` (module doc).
    pub fn linearise(&self, unknowns: &[f64], spin: f64) -> Result<ConstrainedLinearisation> {
        let (matrix, h) = self.constrained_parts(unknowns, spin)?;
        restrict_to_constraints(matrix, h, spin)
    }

    /// The stability of a converged `u` at spin `Ω`: the constrained linearisation's
    /// eigenvalues without the rotation's zero.
    ///
    /// The zero is removed by deflation rather than by picking the eigenvalue of least
    /// modulus: the rotation's direction `z = J x₀` is known and `A_c z = 0`, so in an
    /// orthonormal basis `[z, Q]` of the constraint subspace `A_c` is block upper
    /// triangular and the other eigenvalues are exactly those of `Qᵀ A_c Q`. On a
    /// near-family of relative contact phases (tb-centred's in-phase whirl, whose phase
    /// eigenvalue is `O(10⁻³)` 1/s) the rotation's zero and the phase eigenvalue are close,
    /// and removing "the smallest" would remove either. `symmetry_eigenvalue` reports
    /// `‖A_c z‖/‖z‖` (1/s), rounding-small on a converged solution.
    ///
    /// The restriction and the deflation are done in the balanced coordinates
    /// `x = D x̃` of `A_c` ([`crate::stability::balancing_scale`], powers of two): an
    /// orthonormal basis of the raw coordinates mixes displacements (metres) with
    /// velocities (m/s) and entries of `A_c` of order `k_c/m` (1e8 1/s²) with the rotor's,
    /// and the eigenvalues of `Qᵀ A_c Q` then carry errors of order 1e-2 1/s at some
    /// points, larger than the phase eigenvalue, whose sign they flip (docs/analytic.md,
    /// "The phase eigenvalue"). Any basis gives the same exact eigenvalues; the balanced
    /// one keeps their rounding at the balanced matrix's.
    pub fn stability(&self, unknowns: &[f64], spin: f64) -> Result<Stability> {
        let (raw, h) = self.constrained_parts(unknowns, spin)?;
        let scale = crate::stability::balancing_scale(&raw);
        let matrix = DMatrix::from_fn(raw.nrows(), raw.ncols(), |row, col| {
            raw[(row, col)] * scale[col] / scale[row]
        });
        let h = DMatrix::from_fn(h.nrows(), h.ncols(), |row, col| h[(row, col)] * scale[col]);
        let linearisation = restrict_to_constraints(matrix, h, spin)?;
        let n = self.rows.n;
        let q0 = &unknowns[..n];
        let mut rotation = self.generator(q0);
        rotation.extend(self.generator(&unknowns[n..2 * n]));
        let rotation = DVector::from_iterator(
            rotation.len(),
            rotation.iter().zip(scale.iter()).map(|(v, d)| v / d),
        );
        let basis = &linearisation.basis;
        let mut z = basis.transpose() * &rotation;
        let norm = z.norm();
        if norm.is_nan() || norm <= 0.0 {
            return Err(SteadyError::Singular {
                what: "rotation direction J x₀".into(),
                spin,
            });
        }
        z /= norm;
        let k = z.len();
        let complement = DMatrix::<f64>::identity(k, k) - &z * z.transpose();
        let eigen = nalgebra::SymmetricEigen::new(complement);
        let kept: Vec<usize> = (0..k).filter(|&i| eigen.eigenvalues[i] > 0.5).collect();
        let q = DMatrix::from_fn(k, kept.len(), |row, col| {
            eigen.eigenvectors[(row, kept[col])]
        });
        let deflated = q.transpose() * &linearisation.reduced * &q;
        let residual = (&linearisation.reduced * &z).norm();
        let mut stability = stability_of_matrix(&deflated, spin, 0, |vector| {
            let to_raw = DMatrix::from_diagonal(&scale) * (basis * &q);
            let full: DVector<Complex64> = to_raw.map(|v| Complex64::new(v, 0.0)) * vector;
            contact_mode_shape(&self.rows.relative_x, &self.rows.relative_y, q0, &full)
        })?;
        stability.symmetry_eigenvalue = residual;
        Ok(stability)
    }

    /// The steady solution description of a converged `u` at spin `Ω` (state `[q, q̇]`;
    /// a rolling contact's slip is exactly zero, by construction).
    pub fn describe(&self, unknowns: &[f64], spin: f64) -> SteadySolution {
        let n = self.rows.n;
        let contacts = (0..self.n_contacts())
            .map(|j| {
                let eval = self.contact(j, unknowns, spin);
                let normal = eval.response.normal_force;
                let mu_n = self.rows.friction_coefficients[j] * normal;
                let (slip, regime) = match self.labels[j] {
                    CoulombContact::Rolling => (0.0, ContactRegime::Rolling),
                    CoulombContact::Slipping { direction } if direction > 0.0 => {
                        (self.slip(&eval), ContactRegime::Slipping)
                    }
                    CoulombContact::Slipping { .. } => {
                        (self.slip(&eval), ContactRegime::BackwardSlip)
                    }
                };
                let displacement = self.rows.displacement(j, &unknowns[..n]);
                SteadyContact {
                    displacement_ratio: eval.distance / self.rows.clearances[j],
                    phase: displacement[1].atan2(displacement[0]),
                    normal_force: normal,
                    friction_force: eval.friction,
                    slip_velocity: slip,
                    utilisation: if mu_n > 0.0 {
                        eval.friction.abs() / mu_n
                    } else {
                        0.0
                    },
                    regime,
                }
            })
            .collect();
        SteadySolution {
            spin,
            precession: unknowns[2 * n],
            state: unknowns[..2 * n].to_vec(),
            contacts,
        }
    }

    /// Unknowns `[q, v, ω, F_rolling]` from a state `[q, q̇, …]`, a precession and the
    /// friction forces of every contact (N; those of slipping contacts are not used).
    pub fn unknowns(&self, state: &[f64], precession: f64, friction: &[f64]) -> Vec<f64> {
        let mut out = state[..2 * self.rows.n].to_vec();
        out.push(precession);
        out.extend(self.rolling().iter().map(|&j| friction[j]));
        out
    }

    /// Newton settings scaled like [`crate::scaled_settings`]: coordinate pairs by their
    /// magnitude (floor 1e-2 of the largest), velocities by `|ω|` times that, `ω` by
    /// `|ω|`, each `F_j` by the largest `μ_j N_j`, the spin by `|Ω|`.
    pub fn settings(&mut self, unknowns: &[f64], spin: f64) -> ContinuationSettings {
        let n = self.rows.n;
        let forces = self.forces(unknowns, spin);
        self.force_scale = forces
            .iter()
            .zip(&self.rows.friction_coefficients)
            .map(|((normal, friction, _), mu)| normal.max(friction.abs() / mu))
            .fold(f64::MIN_POSITIVE, f64::max);
        let length = self
            .rows
            .clearances
            .iter()
            .fold(f64::INFINITY, |a, b| a.min(*b));
        let rate = unknowns[2 * n].abs().max(f64::MIN_POSITIVE);
        let mut scales = vec![1.0; self.size()];
        orbit_scales(&mut scales, &self.rows.pairs, n, unknowns, length, rate);
        scales[2 * n] = rate;
        let mu = self
            .rows
            .friction_coefficients
            .iter()
            .fold(0.0_f64, |a, b| a.max(*b));
        for scale in scales.iter_mut().skip(2 * n + 1) {
            *scale = (mu * self.force_scale).max(f64::MIN_POSITIVE);
        }
        orbit_settings(scales, spin)
    }

    /// Newton at fixed labels and spin from `start` (unknowns).
    ///
    /// Where the rolling solutions form a family in the relative contact phases (the
    /// symmetric two-bushing rotors: every rigid rolling phase has equal normal forces, so
    /// the compliant law selects none), the Jacobian is singular along the family and
    /// Newton's step there is rounding amplified without converging. Its last iterate is
    /// accepted when the residual is at rounding level, `‖F‖∞ ≤ 1e-10` of the rates' scale
    /// `ω²|q|_max` (the accelerations of the orbit): a point of the family.
    pub fn solve(&mut self, start: &[f64], spin: f64) -> Result<Vec<f64>> {
        let settings = self.settings(start, spin);
        match newton(self, start, spin, &settings) {
            Err(SteadyError::NewtonFailed { residual, .. })
                if residual <= 1e-10 * self.rate_scale(start) =>
            {
                let mut unknowns = start.to_vec();
                // Re-run the iterations to recover the last iterate.
                for _ in 0..4 * settings.max_iterations.max(10) {
                    let mut jacobians = Jacobians::zeros(self.size());
                    let mut residual = vec![0.0; self.size()];
                    self.residual(&unknowns, spin, &mut residual)?;
                    self.jacobian(&unknowns, spin, &mut jacobians)?;
                    let Some(step) = jacobians
                        .by_unknowns
                        .lu()
                        .solve(&DVector::from_column_slice(&residual))
                    else {
                        break;
                    };
                    let largest = (0..unknowns.len())
                        .map(|i| (step[i] / settings.unknown_scales[i]).abs())
                        .fold(0.0, f64::max);
                    let damping = if largest > 0.5 { 0.5 / largest } else { 1.0 };
                    for (value, delta) in unknowns.iter_mut().zip(step.iter()) {
                        *value -= damping * delta;
                    }
                }
                let mut residual = vec![0.0; self.size()];
                self.residual(&unknowns, spin, &mut residual)?;
                let largest = residual.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
                if largest <= 1e-10 * self.rate_scale(&unknowns) {
                    Ok(unknowns)
                } else {
                    newton(self, start, spin, &settings)
                }
            }
            other => other,
        }
    }

    /// `ω² max_j |q_j|` (m/s²): the scale of the accelerations on the orbit.
    fn rate_scale(&self, unknowns: &[f64]) -> f64 {
        let largest = self
            .rows
            .pairs
            .iter()
            .map(|pair| unknowns[pair.x_plane].hypot(unknowns[pair.y_plane]))
            .fold(0.0_f64, f64::max);
        let omega = unknowns[2 * self.rows.n];
        (omega * omega * largest).max(f64::MIN_POSITIVE)
    }
}

impl Problem for CoulombModel {
    type Error = SteadyError;

    /// Unknowns `[q (n), v (n), ω, F_j of each rolling contact]`.
    fn size(&self) -> usize {
        2 * self.rows.n + 1 + self.rolling().len()
    }

    fn residual(&mut self, unknowns: &[f64], spin: f64, out: &mut [f64]) -> Result<()> {
        let n = self.rows.n;
        let (rates, evals) = self.rates(unknowns, spin, None);
        out[..2 * n].copy_from_slice(&rates);
        out[2 * n] = self.rows.displacement(0, &unknowns[..n])[1];
        for (k, j) in self.rolling().into_iter().enumerate() {
            out[2 * n + 1 + k] = self.slip(&evals[j]);
        }
        Ok(())
    }

    fn jacobian(&mut self, unknowns: &[f64], spin: f64, out: &mut Jacobians) -> Result<()> {
        let (by_unknowns, by_parameter) = (&mut out.by_unknowns, &mut out.by_parameter);
        let n = self.rows.n;
        let dim = 2 * n;
        let rolling = self.rolling();
        let mut a = DMatrix::zeros(dim, dim);
        let mut b = DMatrix::zeros(dim, rolling.len());
        let mut by_spin = DVector::zeros(dim);
        let (_, evals) = self.rates(unknowns, spin, Some((&mut a, &mut b, &mut by_spin)));
        by_unknowns.fill(0.0);
        by_unknowns.view_mut((0, 0), (dim, dim)).copy_from(&a);
        by_unknowns
            .view_mut((0, dim + 1), (dim, rolling.len()))
            .copy_from(&b);
        let jq = self.generator(&unknowns[..n]);
        let jv = self.generator(&unknowns[n..dim]);
        for idx in 0..n {
            by_unknowns[(idx, dim)] = -jq[idx];
            by_unknowns[(n + idx, dim)] = -jv[idx];
        }
        for col in 0..n {
            by_unknowns[(dim, col)] = self.rows.relative_y[(0, col)];
        }
        let h = self.slip_rows(unknowns, &evals);
        by_unknowns
            .view_mut((dim + 1, 0), (rolling.len(), dim))
            .copy_from(&h);
        by_parameter.fill(0.0);
        by_parameter.rows_mut(0, dim).copy_from(&by_spin);
        for (k, &j) in rolling.iter().enumerate() {
            by_parameter[dim + 1 + k] = self.rows.radii[j];
        }
        Ok(())
    }

    /// Every label admissible (every margin ≥ 0) and the spin positive; a refused point
    /// is kept for [`trace_exact_branch`]'s boundary location.
    fn admissible(&mut self, unknowns: &[f64], spin: f64) -> bool {
        let ok = spin > 0.0 && self.margins(unknowns, spin).iter().all(|m| m.2 >= 0.0);
        if !ok {
            self.refused = Some((unknowns.to_vec(), spin));
        }
        ok
    }
}

/// The rates with one admissibility margin appended as an equation, in `[u, Ω]`: its root
/// is the point of the branch where that margin vanishes (the margin's gradient by
/// central differences of `1e-7` of each unknown's scale: it is smooth there, and the
/// error `O(h²)` only slows Newton, not the root).
struct Boundary<'a> {
    model: &'a mut CoulombModel,
    contact: usize,
    kind: BoundaryKind,
    scales: Vec<f64>,
}

impl Boundary<'_> {
    fn margin(&self, unknowns: &[f64], spin: f64) -> f64 {
        self.model
            .margins(unknowns, spin)
            .iter()
            .find(|m| m.0 == self.contact && m.1 == self.kind)
            .map_or(f64::NAN, |m| m.2)
    }
}

impl Problem for Boundary<'_> {
    type Error = SteadyError;
    fn size(&self) -> usize {
        self.model.size() + 1
    }
    fn residual(&mut self, unknowns: &[f64], _: f64, out: &mut [f64]) -> Result<()> {
        let m = self.model.size();
        let spin = unknowns[m];
        self.model.residual(&unknowns[..m], spin, &mut out[..m])?;
        out[m] = self.margin(&unknowns[..m], spin);
        Ok(())
    }
    fn jacobian(&mut self, unknowns: &[f64], _: f64, out: &mut Jacobians) -> Result<()> {
        let m = self.model.size();
        let spin = unknowns[m];
        let mut inner = Jacobians::zeros(m);
        self.model.jacobian(&unknowns[..m], spin, &mut inner)?;
        let by_unknowns = &mut out.by_unknowns;
        by_unknowns.fill(0.0);
        by_unknowns
            .view_mut((0, 0), (m, m))
            .copy_from(&inner.by_unknowns);
        by_unknowns
            .view_mut((0, m), (m, 1))
            .copy_from(&inner.by_parameter);
        let mut probe = unknowns.to_vec();
        for col in 0..=m {
            let h = 1e-7 * self.scales[col];
            probe[col] = unknowns[col] + h;
            let plus = self.margin(&probe[..m], probe[m]);
            probe[col] = unknowns[col] - h;
            let minus = self.margin(&probe[..m], probe[m]);
            probe[col] = unknowns[col];
            by_unknowns[(m, col)] = (plus - minus) / (2.0 * h);
        }
        Ok(())
    }
}

/// One point of an exact-friction branch: the labels it was solved with, its unknowns
/// `[q, v, ω, F_rolling]` and spin (rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct CoulombPoint {
    /// Labels.
    pub labels: Vec<CoulombContact>,
    /// Unknowns.
    pub unknowns: Vec<f64>,
    /// Spin (rad/s).
    pub spin: f64,
}

/// An exact-friction branch traced through its label changes.
#[derive(Debug, Clone, PartialEq)]
pub struct CoulombBranch {
    /// Points along the branch (a label change appears twice, once per label).
    pub points: Vec<CoulombPoint>,
    /// Label changes and lift-offs, ordered along the branch.
    pub transitions: Vec<Transition>,
    /// Folds in spin: smooth ones (the continuation's) and nonsmooth ones (a label change
    /// that turns the branch back in spin).
    pub folds: Vec<(f64, f64)>,
    /// Why each end stopped.
    pub stops: [StopReason; 2],
    /// Continuation work.
    pub work: ContinuationWork,
}

/// Normalised margin below which another contact changes label together with the one
/// whose boundary was located.
const SIMULTANEOUS_MARGIN: f64 = 1e-8;

/// Largest number of label changes followed in one direction of one branch.
const MAX_LABEL_CHANGES: usize = 8;

struct Direction {
    points: Vec<CoulombPoint>,
    transitions: Vec<Transition>,
    folds: Vec<(f64, f64)>,
    stop: StopReason,
    work: ContinuationWork,
}

fn add_work(total: &mut ContinuationWork, work: &ContinuationWork) {
    total.residuals += work.residuals;
    total.jacobians += work.jacobians;
    total.refused_steps += work.refused_steps;
}

/// The boundary crossed between the admissible `last` and the refused point: the margin
/// that turns negative first along the segment (linear interpolation of each).
fn first_crossing(
    model: &CoulombModel,
    last: (&[f64], f64),
    refused: (&[f64], f64),
) -> Option<(usize, BoundaryKind, f64)> {
    let before = model.margins(last.0, last.1);
    let after = model.margins(refused.0, refused.1);
    before
        .iter()
        .zip(&after)
        .filter(|(_, a)| a.2 < 0.0)
        .map(|(b, a)| {
            let fraction = if b.2 > a.2 { b.2 / (b.2 - a.2) } else { 0.0 };
            (b.0, b.1, fraction.clamp(0.0, 1.0))
        })
        .min_by(|x, y| x.2.total_cmp(&y.2))
}

/// Restarts past a step limit per direction of one branch. Each moves the spin by at
/// least the smallest of [`RESTART_OFFSETS`], and the point budget bounds them too; on a
/// near-family of relative phases the corrector can stall every few hundred points.
const MAX_RESTARTS: usize = 200;

/// Largest change of a contact phase (rad) a restart accepts: on a near-family of relative
/// phases the phase moves faster in spin than the radii; 0.05 rad (2.9°) is far below
/// the distance to another phase case (0 against π).
const RESTART_PHASE: f64 = 0.05;

/// The spin offsets (relative to `|Ω|`) a restart tries, largest first.
const RESTART_OFFSETS: [f64; 4] = [1e-2, 3e-3, 1e-3, 3e-4];

/// A restart of a direction that stopped on its step limit at `last` (travelling `travel`
/// in spin): Newton at fixed labels ([`CoulombModel::solve`], which accepts a point of a
/// near-family of relative phases at rounding-level residual, where the continuation's
/// corrector stagnates) at a spin a little beyond, from `last`'s unknowns. `None` when no
/// offset gives an admissible solution close to `last` inside the range: the branch ends
/// there (a boundary within the offset is left to the continuation's own location).
fn restart_beyond(
    model: &mut CoulombModel,
    last: &ContinuationPoint,
    travel: f64,
    spin_range: (f64, f64),
) -> Option<CoulombPoint> {
    let from = model.describe(&last.unknowns, last.parameter);
    RESTART_OFFSETS.iter().find_map(|&offset| {
        let spin = last.parameter + travel * offset * last.parameter.abs();
        if !(spin > spin_range.0 && spin < spin_range.1) {
            return None;
        }
        let solved = model.solve(&last.unknowns, spin).ok()?;
        if !model.admissible(&solved, spin) {
            return None;
        }
        // The same solution family: every contact's |d|/C within 10 × the offset of
        // `last`'s (a smooth branch moves by O(offset) there), its phase within
        // RESTART_PHASE or 10 × the offset.
        let to = model.describe(&solved, spin);
        let near = from.contacts.iter().zip(&to.contacts).all(|(a, b)| {
            let phase = (b.phase - a.phase).sin().atan2((b.phase - a.phase).cos());
            (b.displacement_ratio - a.displacement_ratio).abs()
                <= 10.0 * offset * a.displacement_ratio
                && phase.abs() <= (10.0 * offset).max(RESTART_PHASE)
        });
        near.then(|| CoulombPoint {
            labels: model.labels().to_vec(),
            unknowns: solved,
            spin,
        })
    })
}

fn trace_direction(
    model: &mut CoulombModel,
    start: CoulombPoint,
    direction: f64,
    spin_range: (f64, f64),
    max_points: usize,
    known: &[Branch],
) -> Result<Direction> {
    let mut out = Direction {
        points: Vec::new(),
        transitions: Vec::new(),
        folds: Vec::new(),
        stop: StopReason::MaxPoints,
        work: ContinuationWork::default(),
    };
    let mut current = start;
    let mut candidates = vec![direction];
    let mut travel = direction;
    let mut restarts = 0;
    // Whether `current` is a restart past a step limit (no label change to account for).
    let mut restarted = false;
    let mut change = 0;
    while change <= MAX_LABEL_CHANGES {
        let after_change = change > 0 && !restarted;
        if !restarted {
            change += 1;
        }
        restarted = false;
        model.set_labels(current.labels.clone())?;
        let mut settings = model.settings(&current.unknowns, current.spin);
        settings.parameter_range = spin_range;
        settings.max_points = max_points.saturating_sub(out.points.len()).max(2);
        let mut chosen = None;
        for &candidate in &candidates {
            model.refused = None;
            let run =
                continue_branch(model, &current.unknowns, current.spin, candidate, &settings)?;
            add_work(&mut out.work, &run.work);
            if run.points.len() > 1 || candidates.len() == 1 {
                chosen = Some((candidate, run, model.refused.take()));
                break;
            }
        }
        let Some((candidate, run, refused)) = chosen else {
            // Neither side admits the new label: the branch ends at the boundary.
            out.stop = StopReason::Inadmissible;
            return Ok(out);
        };
        if after_change {
            if let Some(last) = out.transitions.last_mut() {
                last.continuous = candidate == travel;
                if !last.continuous {
                    out.folds.push((last.spin, last.precession));
                }
            }
        }
        let omega_index = 2 * model.rows.n;
        // After a label change the branch may run onto one traced already (a whip branch
        // turning into a whirl band seeded on its own): it stops where it joins it.
        if after_change && run.points.len() > 1 {
            let next = &run.points[1];
            let probe = model.describe(&next.unknowns, next.parameter);
            if known
                .iter()
                .any(|branch| crate::branches::on_branch(branch, &probe))
            {
                out.stop = StopReason::Inadmissible;
                return Ok(out);
            }
        }
        for fold in &run.folds {
            out.folds.push((fold.parameter, fold.unknowns[omega_index]));
        }
        let skip = usize::from(!out.points.is_empty());
        out.points
            .extend(run.points.iter().skip(skip).map(|p| CoulombPoint {
                labels: current.labels.clone(),
                unknowns: p.unknowns.clone(),
                spin: p.parameter,
            }));
        let last: &ContinuationPoint = run.points.last().expect("the start point");
        travel = last.tangent[last.tangent.len() - 1].signum();
        if run.stop == StopReason::StepTooSmall && restarts < MAX_RESTARTS {
            if let Some(restart) = restart_beyond(model, last, travel, spin_range) {
                restarts += 1;
                out.points.push(restart.clone());
                current = restart;
                candidates = vec![travel];
                restarted = true;
                continue;
            }
        }
        if run.stop != StopReason::Inadmissible {
            out.stop = run.stop;
            return Ok(out);
        }
        let Some((refused_unknowns, refused_spin)) = refused else {
            out.stop = run.stop;
            return Ok(out);
        };
        let Some((contact, kind, fraction)) = first_crossing(
            model,
            (&last.unknowns, last.parameter),
            (&refused_unknowns, refused_spin),
        ) else {
            out.stop = run.stop;
            return Ok(out);
        };
        out.stop = StopReason::Inadmissible;
        if kind == BoundaryKind::Precession {
            return Ok(out);
        }
        // Newton on [rates; margin] = 0 in [u, Ω] from the interpolated crossing.
        let mut guess: Vec<f64> = last
            .unknowns
            .iter()
            .zip(&refused_unknowns)
            .map(|(a, b)| a + fraction * (b - a))
            .collect();
        guess.push(last.parameter + fraction * (refused_spin - last.parameter));
        let mut scales = settings.unknown_scales.clone();
        scales.push(settings.parameter_scale);
        let mut boundary_settings = settings.clone();
        boundary_settings.unknown_scales = scales.clone();
        let mut boundary = Boundary {
            model,
            contact,
            kind,
            scales,
        };
        let solved = newton(&mut boundary, &guess, 0.0, &boundary_settings)?;
        let model = boundary.model;
        let m = solved.len() - 1;
        let (unknowns, spin) = (solved[..m].to_vec(), solved[m]);
        out.points.push(CoulombPoint {
            labels: current.labels.clone(),
            unknowns: unknowns.clone(),
            spin,
        });
        out.transitions.push(Transition {
            spin,
            precession: unknowns[omega_index],
            contact,
            kind,
            continuous: false,
        });
        if kind == BoundaryKind::LiftOff || !(spin > spin_range.0 && spin < spin_range.1) {
            return Ok(out);
        }
        // The other label of `contact`, and of every contact whose stick or slip margin
        // vanishes at the same point (symmetric contacts reach the cone together; 1e-8 of
        // the normalised margin is three decades above Newton's tolerance), with the
        // unknowns re-laid.
        let forces = model.forces(&unknowns, spin);
        let friction: Vec<f64> = forces.iter().map(|f| f.1).collect();
        let mut labels = current.labels.clone();
        let switching: Vec<usize> = model
            .margins(&unknowns, spin)
            .iter()
            .filter(|m| {
                m.0 == contact
                    || (matches!(m.1, BoundaryKind::StickToSlip | BoundaryKind::SlipToStick)
                        && m.2.abs() <= SIMULTANEOUS_MARGIN)
            })
            .map(|m| m.0)
            .collect();
        for &j in &switching {
            labels[j] = match labels[j] {
                CoulombContact::Rolling => CoulombContact::Slipping {
                    direction: -friction[j].signum(),
                },
                CoulombContact::Slipping { .. } => CoulombContact::Rolling,
            };
        }
        model.set_labels(labels.clone())?;
        let relaid = model.unknowns(&unknowns, unknowns[omega_index], &friction);
        current = CoulombPoint {
            labels,
            unknowns: relaid,
            spin,
        };
        candidates = vec![travel, -travel];
    }
    Ok(out)
}

/// Traces the exact-friction branch through the converged `start` both ways in spin
/// within `spin_range` (rad/s), following its label changes; at most `max_points` points
/// per direction. A direction stops where, after a label change, it runs onto one of the
/// `known` branches.
pub fn trace_exact_branch(
    model: &mut CoulombModel,
    start: &CoulombPoint,
    spin_range: (f64, f64),
    max_points: usize,
    known: &[Branch],
) -> Result<CoulombBranch> {
    let down = trace_direction(model, start.clone(), -1.0, spin_range, max_points, known)?;
    let up = trace_direction(model, start.clone(), 1.0, spin_range, max_points, known)?;
    let mut points: Vec<CoulombPoint> = down.points.into_iter().rev().collect();
    points.extend(up.points.into_iter().skip(1));
    let mut transitions: Vec<Transition> = down.transitions.into_iter().rev().collect();
    transitions.extend(up.transitions);
    let mut folds = down.folds;
    folds.extend(up.folds);
    folds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut work = down.work;
    add_work(&mut work, &up.work);
    Ok(CoulombBranch {
        points,
        transitions,
        folds,
        stops: [down.stop, up.stop],
        work,
    })
}

impl CoulombBranch {
    /// The branch as [`crate::branches`] reports it: each point described and its
    /// constrained stability, folds, Hopf points and real crossings.
    pub fn to_branch(&self, model: &mut CoulombModel, seed: Seed) -> Result<Branch> {
        let labels = model.labels().to_vec();
        let mut points = Vec::with_capacity(self.points.len());
        for point in &self.points {
            model.set_labels(point.labels.clone())?;
            let solution = model.describe(&point.unknowns, point.spin);
            let stability = model.stability(&point.unknowns, point.spin)?;
            points.push(BranchPoint {
                solution,
                stability,
            });
        }
        model.set_labels(labels)?;
        let folds: Vec<Fold> = self
            .folds
            .iter()
            .map(|&(spin, precession)| {
                // |d_1|/C_1 at the nearest point.
                let nearest = points
                    .iter()
                    .enumerate()
                    .min_by(|(_, a), (_, b)| {
                        (a.solution.spin - spin)
                            .abs()
                            .total_cmp(&(b.solution.spin - spin).abs())
                    })
                    .map(|(k, p)| (k, p.solution.contacts[0].displacement_ratio));
                Fold {
                    spin,
                    precession,
                    displacement_ratio: nearest.map_or(f64::NAN, |(_, ratio)| ratio),
                    after_point: nearest.map_or(0, |(k, _)| k),
                }
            })
            .collect();
        let (hopf, real_crossings) = crate::branches::crossings(&points, &folds, &[]);
        let label_changes = self
            .points
            .windows(2)
            .enumerate()
            .filter(|(_, pair)| pair[0].labels != pair[1].labels)
            .map(|(k, _)| k)
            .collect();
        Ok(Branch {
            seed,
            points,
            folds,
            hopf,
            label_changes,
            real_crossings,
            branch_points: Vec::new(),
            stops: self.stops,
            lift_off: [false, false],
            failures: [None, None],
            work: self.work,
        })
    }
}

/// Relative spread of `|d_j|/R_j` below which the contacts of a whirl seed count as
/// equally pressed (all rolling): far above the analytic solver's rounding (1e-15 of
/// `C`), far below the spread of an off-centre rotor (1e-4 and more on tb-three-quarter).
const EQUAL_PENETRATION: f64 = 1e-9;

/// The exact-limit labels of a whirl seed with contact forces `forces` (radii `radii`):
/// rolling needs `ω = −ΩR_j/|d_j|` at every rolling contact, so with unequal `|d_j|/R_j`
/// only the contacts at the largest ratio roll (they set `ω`) and the others slip
/// forward, `v_j = ΩR_j(1 − (|d_j|/R_j)/(|d_r|/R_r)) > 0`. Equal ratios (a symmetric
/// rotor, one contact): every contact rolling.
pub(crate) fn mixed_whirl_labels(forces: &ContactForces, radii: &[f64]) -> Vec<CoulombContact> {
    let ratios: Vec<f64> = forces
        .displacement_magnitude
        .iter()
        .zip(radii)
        .map(|(d, r)| d / r)
        .collect();
    let largest = ratios.iter().fold(f64::MIN_POSITIVE, |a, b| a.max(*b));
    ratios
        .iter()
        .map(|ratio| {
            if largest - ratio <= EQUAL_PENETRATION * largest {
                CoulombContact::Rolling
            } else {
                CoulombContact::Slipping { direction: 1.0 }
            }
        })
        .collect()
}

/// The exact-limit whirl through a whirl seed (`forces` of `analytic` at spin `Ω`, state
/// layout of `layout`) whose contacts are unequally pressed: the mixed solution of
/// [`mixed_whirl_labels`], solved and admissible, as `(state [q, q̇], precession ω,
/// contact phases φ_j with φ_1 = 0)`. `None` when the seed's contacts are equally pressed
/// or the solve fails. It is the `v_ε → 0` limit of a regularised whirl, a start where the
/// analytic phase case (0 or π) is far from the branch.
pub(crate) fn exact_whirl(
    system: &System,
    laws: &[ContactLaw],
    analytic: &RubModel,
    layout: &SteadyModel,
    forces: &ContactForces,
    spin: f64,
) -> Option<(Vec<f64>, f64, Vec<f64>)> {
    let mut model = CoulombModel::new(system, laws.to_vec()).ok()?;
    let labels = mixed_whirl_labels(forces, &model.rows.radii);
    if labels.iter().all(|l| *l == CoulombContact::Rolling) {
        return None;
    }
    model.set_labels(labels).ok()?;
    let state = orbit_state(analytic, layout, forces, spin).ok()?;
    let start = model.unknowns(&state, -forces.backward_precession, &forces.friction_force);
    let solved = model.solve(&start, spin).ok()?;
    if !model.admissible(&solved, spin) {
        return None;
    }
    let solution = model.describe(&solved, spin);
    let phases = solution.contacts.iter().map(|c| c.phase).collect();
    Some((solution.state, solution.precession, phases))
}

/// Every exact-friction branch of a request, as a [`BranchReport`], with each branch's
/// label changes.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactBranchReport {
    /// The branches, stable segments, predicted jumps and coexistence, as
    /// [`crate::trace_branches`] reports them.
    pub report: BranchReport,
    /// Per branch (same order), its label changes and lift-offs.
    pub transitions: Vec<Vec<Transition>>,
}

/// Traces every exact-friction branch of `system` with the normal laws of `laws` over
/// `request`: the seeds of [`crate::trace_branches`] (whirl bands rolling, whip roots
/// slipping forward), Newton at the seed spin, continuation through label changes.
pub fn trace_exact_branches(
    system: &System,
    laws: &[ContactLaw],
    request: &BranchRequest,
) -> Result<ExactBranchReport> {
    let spin_range = checked_spin_range(request)?;
    let mut model = CoulombModel::new(system, laws.to_vec())?;
    // Only for the seeds' layout ([q, q̇] and the phase condition), which no friction law
    // changes: a set-valued law stands in as tanh there (its scale is never evaluated).
    let layout_laws = laws
        .iter()
        .map(|law| {
            if law.friction().is_set_valued() {
                Ok(ContactLaw::new(
                    *law.normal(),
                    rub_dynamics::FrictionLaw::Tanh { slip_scale: 1.0 },
                )?)
            } else {
                Ok(*law)
            }
        })
        .collect::<Result<Vec<_>>>()?;
    let layout = SteadyModel::new(system, layout_laws, crate::SlipScaling::Fixed)?;
    let analytic = seed_analytic_model(system, laws, spin_range)?;
    let mut branches: Vec<Branch> = Vec::new();
    let mut transitions = Vec::new();
    let mut failed_seeds = Vec::new();
    let (seeds, search_ends) = crate::branches::seeds(&analytic, request)?;
    for (seed, forces, spin) in seeds {
        let labels = match seed {
            Seed::Whirl { .. } => vec![CoulombContact::Rolling; model.n_contacts()],
            Seed::Whip { .. } => {
                vec![CoulombContact::Slipping { direction: 1.0 }; model.n_contacts()]
            }
            // The analytic seeds are whirl bands and whip roots only.
            Seed::BranchPoint { .. } => continue,
        };
        let state = orbit_state(&analytic, &layout, &forces, spin)?;
        // A whirl seed whose rolling contacts sit at unequal `|d_j|/R_j` has no solution
        // with every contact rolling (each would need its own precession `−ΩR_j/|d_j|`):
        // the contacts below the largest ratio slip forward (`mixed_whirl_labels`).
        let mut attempts = vec![labels];
        if matches!(seed, Seed::Whirl { .. }) {
            let mixed = mixed_whirl_labels(&forces, &model.rows.radii);
            if mixed != attempts[0] {
                attempts.push(mixed);
            }
        }
        let mut outcome = Err(String::new());
        for attempt in attempts {
            model.set_labels(attempt.clone())?;
            // The start's friction forces turned with the state into the phase condition's
            // frame are the analytic ones (they are scalars along each contact's own frame).
            let start = model.unknowns(&state, -forces.backward_precession, &forces.friction_force);
            match model.solve(&start, spin) {
                Ok(solved) if model.admissible(&solved, spin) => {
                    outcome = Ok((attempt, solved));
                    break;
                }
                Ok(_) => {
                    outcome =
                        Err("the exact-friction solution at the seed is not admissible".into())
                }
                Err(error) => outcome = Err(error.to_string()),
            }
        }
        let (labels, solved) = match outcome {
            Ok(found) => found,
            Err(error) => {
                failed_seeds.push((seed, error));
                continue;
            }
        };
        model.set_labels(labels.clone())?;
        let solution = model.describe(&solved, spin);
        if branches
            .iter()
            .any(|branch| crate::branches::on_branch(branch, &solution))
        {
            continue;
        }
        let traced = trace_exact_branch(
            &mut model,
            &CoulombPoint {
                labels,
                unknowns: solved,
                spin,
            },
            request.spin_range,
            request.max_points,
            &branches,
        )?;
        branches.push(traced.to_branch(&mut model, seed)?);
        transitions.push(traced.transitions);
    }
    let report = crate::branches::assemble_report(None, branches, failed_seeds, search_ends, false);
    Ok(ExactBranchReport {
        report,
        transitions,
    })
}
