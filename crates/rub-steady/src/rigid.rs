//! Stability of the rigid-contact solutions of `rub_analytic` (set-valued normal law,
//! Coulomb friction): the linearisation of the equations of motion with the contact
//! constraints enforced (docs/analytic.md, "Rigid contact: the
//! constrained linearisation").
//!
//! The equations are those of the integrator without its compliant contact law:
//! `M q̈ + (C + ΩG) q̇ + K q = Σ_j P_jᵀ f_j` (`rub_model::RealForm`, `P_j` the `2 × n` map of
//! the relative contact displacement `d_j`), with the contact force
//! `f_j = −N_j u_j + F_j t_j` (`u_j = d_j/|d_j|`, `t_j = i u_j`, physics.md §1) now a
//! Lagrange multiplier of the constraints
//!
//! * contact: `g_j = |d_j| − C_j = 0` (holonomic), for every contact;
//! * whirl (rolling, [`RigidKinematics::Rolling`]): the slip
//!   `s_j = t_j·ḋ_j + ΩR_j = 0` (non-holonomic), multipliers `(N_j, F_j)`;
//! * whip (sliding, [`RigidKinematics::Sliding`]): no slip constraint, `F_j = −μ_j N_j sgn(v_j)`
//!   (the slip keeps its sign under a small perturbation), multiplier `N_j`.
//!
//! In the frame rotating at `ω` (the same rotation as [`crate::SteadyModel`]; the
//! constraints are invariant under it) the state `x = [q, v]` obeys
//! `q' = v − ωJq`, `v' = M⁻¹(−Kq − (C + ΩG)v + Σ P_jᵀ f_j) − ωJv`, and the steady solution is an
//! equilibrium with its multipliers. Linearised: `x' = A x + B λ` with the constraint rows
//! `H_p x = 0` (`∇g_j = u_jᵀP_j` on `δq`) and the velocity-level rows `H_v x = 0`
//! (`u_jᵀP_j(δv − ωJδq)`, the derivative of `H_p x` along `q' = v − ωJq`, and the
//! linearised slip `t_jᵀP_jδv − (u_j·ḋ_j)(t_jᵀP_jδq)/|d_j|`). The multipliers follow
//! from `H_v x' = 0`: `λ = −(H_v B)⁻¹ H_v A x` (index reduction; `H_v B` is the contact
//! mobility, invertible when the contacts carry mass), so `A_c = (I − B(H_v B)⁻¹H_v) A`
//! maps the constraint subspace `null [H_p; H_v]` into itself. Its orthonormal basis `Z`
//! (eigenvectors of the projector `I − Hᵀ(HHᵀ)⁻¹H` with eigenvalue 1, rows of `H`
//! normalised) gives the reduced matrix `Zᵀ A_c Z` of dimension
//! `2n − 3n_c` (whirl) or `2n − 2n_c` (whip), whose eigenvalues are the constrained
//! linearisation's: the finite limit of the compliant model's as `k_c → ∞` (and, for
//! whirl, `v_ε → 0`), the fast contact modes removed. The rotation's zero (`J x₀` satisfies
//! every constraint) is removed as in [`crate::stability()`].
//!
//! Units SI; no IO.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use num_complex::Complex64;
use rub_analytic::{ContactForces, RubModel};
use rub_model::System;

use crate::contact_rows::ContactRows;
use crate::error::{Result, SteadyError};
use crate::solution::circular_state;
use crate::stability::{contact_mode_shape, stability_of_matrix, Stability};

/// Which contact constraints a rigid-contact solution satisfies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RigidKinematics {
    /// Every contact rolls: `|d_j| = C_j` and no slip (whirl).
    Rolling,
    /// Every contact slides with Coulomb friction `F_j = −μ_j N_j sgn(v_j)` (whip).
    Sliding,
}

impl RigidKinematics {
    /// Lower-case name for output ("rolling", "sliding").
    pub fn name(&self) -> &'static str {
        match self {
            RigidKinematics::Rolling => "rolling",
            RigidKinematics::Sliding => "sliding",
        }
    }
}

/// A rigid-contact steady solution: state and multipliers.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidSolution {
    /// Spin `Ω` (rad/s).
    pub spin: f64,
    /// Precession `ω` (rad/s, signed; whirl and whip are backward).
    pub precession: f64,
    /// `[q, q̇]` of the circular orbit at `t = 0`.
    pub state: Vec<f64>,
    /// `N_j` (N).
    pub normal_force: Vec<f64>,
    /// `F_j` along `i u_j` (N).
    pub friction_force: Vec<f64>,
    /// Rolling or sliding.
    pub kinematics: RigidKinematics,
}

/// The constrained linearisation about one rigid-contact solution.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedLinearisation {
    /// Orthonormal basis `Z` (`2n × k`) of the constraint subspace `null [H_p; H_v]`.
    pub basis: DMatrix<f64>,
    /// `A_c` (`2n × 2n`): the linearisation with the multipliers eliminated.
    pub matrix: DMatrix<f64>,
    /// `Zᵀ A_c Z` (`k × k`), whose eigenvalues decide the stability.
    pub reduced: DMatrix<f64>,
    /// `‖(I − ZZᵀ) A_c Z‖_max / ‖A_c‖_max`: how far `A_c` leaves the constraint subspace
    /// (rounding-small when the index reduction is consistent).
    pub leakage: f64,
}

/// The rigid-contact equations of one isotropic rotor–stator model.
#[derive(Debug, Clone)]
pub struct RigidContactModel {
    rows: ContactRows,
}

impl RigidContactModel {
    /// The rigid-contact equations of `system` (full real coordinates; the model must be
    /// isotropic, as for [`crate::SteadyModel`]).
    pub fn new(system: &System) -> Result<Self> {
        Ok(Self {
            rows: ContactRows::new(system)?,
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

    /// The solution of the rigid analytic model `analytic` (`rub_analytic::ContactLaw::Rigid`)
    /// with contact forces `forces` at spin `Ω` (rad/s). The state is the circular orbit
    /// `q = Z(ω, Ω)⁻¹Bᵀf`; `|d_j| = C_j` is checked to 1e-9 (a compliant analytic model
    /// is refused: its solution does not satisfy the constraint).
    pub fn solution(
        &self,
        analytic: &RubModel,
        forces: &ContactForces,
        spin: f64,
        kinematics: RigidKinematics,
    ) -> Result<RigidSolution> {
        let state = circular_state(analytic, &self.rows.pairs, 2 * self.rows.n, forces, spin)?;
        for (contact, clearance) in self.rows.clearances.iter().enumerate() {
            let [dx, dy] = self.rows.displacement(contact, &state[..self.rows.n]);
            let gap = (dx.hypot(dy) - clearance) / clearance;
            if gap.abs() > 1e-9 {
                return Err(SteadyError::OutOfRange {
                    name: format!(
                        "|d_{}|/C_{} − 1 of the rigid solution",
                        contact + 1,
                        contact + 1
                    ),
                    value: gap,
                    requirement: "must be 0 to 1e-9 (rigid contact)".into(),
                });
            }
        }
        Ok(RigidSolution {
            spin,
            precession: -forces.backward_precession,
            state,
            normal_force: forces.normal_force.clone(),
            friction_force: forces.friction_force.clone(),
            kinematics,
        })
    }

    /// The constrained linearisation about `solution` in the frame rotating at its
    /// precession (see the module doc).
    pub fn linearise(&self, solution: &RigidSolution) -> Result<ConstrainedLinearisation> {
        let n = self.rows.n;
        let dim = 2 * n;
        let n_c = self.n_contacts();
        let (q0, v0) = solution.state.split_at(n);
        let omega = solution.precession;
        let spin = solution.spin;
        let rolling = solution.kinematics == RigidKinematics::Rolling;
        let multipliers = if rolling { 2 * n_c } else { n_c };

        // Per contact: normal u, tangent t (= i u), |d|, the rows uᵀP and tᵀP (length n).
        let mut force_stiffness = DMatrix::<f64>::zeros(n, n);
        let mut by_multiplier = DMatrix::<f64>::zeros(n, multipliers);
        let mut position_rows = DMatrix::<f64>::zeros(n_c, dim);
        let mut velocity_rows = DMatrix::<f64>::zeros(multipliers, dim);
        for contact in 0..n_c {
            let [dx, dy] = self.rows.displacement(contact, q0);
            let distance = dx.hypot(dy);
            let u = [dx / distance, dy / distance];
            let t = [-u[1], u[0]];
            let rate = self.rows.displacement(contact, v0);
            let radial_rate = rate[0] * u[0] + rate[1] * u[1];
            let row = |dir: [f64; 2]| -> Vec<f64> {
                (0..n)
                    .map(|col| {
                        dir[0] * self.rows.relative_x[(contact, col)]
                            + dir[1] * self.rows.relative_y[(contact, col)]
                    })
                    .collect()
            };
            let (normal_row, tangent_row) = (row(u), row(t));
            let normal = solution.normal_force[contact];
            // Sliding: F = σN, σ = −μ sgn(v) (the slip v = t·ḋ + ΩR of physics.md §1).
            let slip = rate[0] * t[0] + rate[1] * t[1] + spin * self.rows.radii[contact];
            let sliding = -self.rows.friction_coefficients[contact] * slip.signum();
            let friction = if rolling {
                solution.friction_force[contact]
            } else {
                sliding * normal
            };
            // f = −N u + F t with u, t turning with d: ∂f/∂d = −(N t + F u) tᵀ/|d|, so
            // ∂(Pᵀf)/∂q = −(N Pᵀt + F Pᵀu)(tᵀP)/|d|.
            for row_idx in 0..n {
                let left = -(normal * tangent_row[row_idx] + friction * normal_row[row_idx]);
                for col in 0..n {
                    force_stiffness[(row_idx, col)] += left * tangent_row[col] / distance;
                }
            }
            // Columns of ∂(Pᵀf)/∂λ.
            if rolling {
                for idx in 0..n {
                    by_multiplier[(idx, 2 * contact)] = -normal_row[idx];
                    by_multiplier[(idx, 2 * contact + 1)] = tangent_row[idx];
                }
            } else {
                // The column of N is −Pᵀu + σPᵀt.
                for idx in 0..n {
                    by_multiplier[(idx, contact)] = -normal_row[idx] + sliding * tangent_row[idx];
                }
            }
            // H_p: uᵀP δq. H_v: uᵀP(δv − ωJδq) and, rolling, the linearised slip.
            let velocity_row = if rolling { 2 * contact } else { contact };
            for col in 0..n {
                position_rows[(contact, col)] = normal_row[col];
                velocity_rows[(velocity_row, n + col)] = normal_row[col];
            }
            // uᵀP(−ωJ)δq: row vector (uᵀP)(−ωJ).
            for pair in &self.rows.pairs {
                let (x, y) = (pair.x_plane, pair.y_plane);
                // (rᵀJ)[y] = r[x]·J[x][y] = −s r[x]; (rᵀJ)[x] = r[y]·J[y][x] = s r[y].
                velocity_rows[(velocity_row, x)] += -omega * pair.y_sign * normal_row[y];
                velocity_rows[(velocity_row, y)] += omega * pair.y_sign * normal_row[x];
            }
            if rolling {
                for col in 0..n {
                    velocity_rows[(2 * contact + 1, n + col)] = tangent_row[col];
                    velocity_rows[(2 * contact + 1, col)] =
                        -radial_rate * tangent_row[col] / distance;
                }
            }
        }

        // A and B of x' = A x + B λ.
        let mut a = DMatrix::<f64>::zeros(dim, dim);
        for idx in 0..n {
            a[(idx, n + idx)] = 1.0;
        }
        self.rows.add_generator(&mut a, 0, 0, -omega);
        let coupling = &self.rows.mass_inverse * (&force_stiffness - &self.rows.stiffness);
        let dissipation =
            -(&self.rows.mass_inverse * (&self.rows.damping + &self.rows.gyroscopic * spin));
        a.view_mut((n, 0), (n, n)).copy_from(&coupling);
        a.view_mut((n, n), (n, n)).copy_from(&dissipation);
        self.rows.add_generator(&mut a, n, n, -omega);
        let mut b = DMatrix::<f64>::zeros(dim, multipliers);
        b.view_mut((n, 0), (n, multipliers))
            .copy_from(&(&self.rows.mass_inverse * &by_multiplier));

        let mobility = &velocity_rows * &b;
        let solved =
            mobility
                .clone()
                .lu()
                .solve(&(&velocity_rows * &a))
                .ok_or(SteadyError::Singular {
                    what: "contact mobility H_v M⁻¹ B".into(),
                    spin,
                })?;
        let matrix = &a - &b * solved;

        let mut constraints = DMatrix::<f64>::zeros(n_c + multipliers, dim);
        constraints
            .view_mut((0, 0), (n_c, dim))
            .copy_from(&position_rows);
        constraints
            .view_mut((n_c, 0), (multipliers, dim))
            .copy_from(&velocity_rows);
        restrict_to_constraints(matrix, constraints, spin)
    }

    /// The stability of `solution`: eigenvalues of the constrained linearisation without
    /// its structural zeros, the least-damped one, and its mode shape at the contacts
    /// (radial part zero by the constraint, to rounding). Rolling removes `n_c` zeros: the
    /// rigid whirl equations are real-linear in `(N_j, F_j)` and solvable at any contact
    /// phases `φ_j`, so the solutions form an `n_c`-parameter family (the rotation and the
    /// `n_c − 1` relative phases) along which the constrained linearisation is neutral;
    /// whether the phases drift back is decided by the compliance (an eigenvalue `O(1/k_c)`
    /// of the compliant model, docs/analytic.md). Sliding removes the rotation's zero only
    /// (whip roots are isolated in `(W, φ)`).
    pub fn stability(&self, solution: &RigidSolution) -> Result<Stability> {
        let linearisation = self.linearise(solution)?;
        let q0 = &solution.state[..self.rows.n];
        let neutral = match solution.kinematics {
            RigidKinematics::Rolling => self.n_contacts(),
            RigidKinematics::Sliding => 1,
        };
        stability_of_matrix(
            &linearisation.reduced,
            solution.spin,
            neutral,
            |reduced_vector| {
                let basis = linearisation.basis.map(|v| Complex64::new(v, 0.0));
                let full: DVector<Complex64> = basis * reduced_vector;
                contact_mode_shape(&self.rows.relative_x, &self.rows.relative_y, q0, &full)
            },
        )
    }
}

/// One rigid-contact solution of the analytic solver and its constrained stability.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidPoint {
    /// Rolling (a whirl band) or sliding (a whip root).
    pub kinematics: RigidKinematics,
    /// Contact phases `φ_j` (rad).
    pub phases: Vec<f64>,
    /// Spin `Ω` (rad/s).
    pub spin: f64,
    /// Precession `ω` (rad/s, signed).
    pub precession: f64,
    /// `N_j` (N).
    pub normal_force: Vec<f64>,
    /// `F_j` (N).
    pub friction_force: Vec<f64>,
    /// The constrained stability.
    pub stability: Stability,
    /// Structural zeros removed (1, or `n_c` for rolling: the phase family).
    pub neutral: usize,
}

/// Points per rigid whirl band at which [`rigid_points`] evaluates the stability.
pub const RIGID_POINTS_PER_BAND: usize = 5;

/// The constrained stability of the rigid-contact solutions `rub_analytic` finds for
/// `request` (the same search as the compliant seeds of [`crate::trace_branches`]): on
/// each whirl band (per phase case) at [`RIGID_POINTS_PER_BAND`] spins evenly inside its
/// rolling spin window's overlap with the range (fractions `(k + ½)/5`), and each whip
/// root at `max(1.05 Ω_min, Ω_lo)` below `Ω_hi` (its forces solved again at that spin when
/// polar inertia makes them depend on it). Sorted by kind, then spin.
pub fn rigid_points(system: &System, request: &crate::BranchRequest) -> Result<Vec<RigidPoint>> {
    use crate::branches::{band_in_range, whip_request, whip_seed_spin, whirl_request};
    use rub_analytic::{whip_solutions, whirl_scan, ContactLaw, WhipSpin, WhirlOutcome};
    let analytic = RubModel::new(system, ContactLaw::Rigid)?;
    let model = RigidContactModel::new(system)?;
    let mut out = Vec::new();
    let mut push = |forces: &ContactForces, spin: f64, kinematics| -> Result<()> {
        let solution = model.solution(&analytic, forces, spin, kinematics)?;
        let stability = model.stability(&solution)?;
        out.push(RigidPoint {
            kinematics,
            phases: forces.phases.clone(),
            spin,
            precession: solution.precession,
            normal_force: forces.normal_force.clone(),
            friction_force: forces.friction_force.clone(),
            stability,
            neutral: match kinematics {
                RigidKinematics::Rolling => model.n_contacts(),
                RigidKinematics::Sliding => 1,
            },
        });
        Ok(())
    };
    for phases in &request.whirl_phases {
        let WhirlOutcome::Solved(scan) = whirl_scan(&analytic, &whirl_request(request, phases))?
        else {
            continue;
        };
        for band in &scan.bands {
            let Some((lo, hi)) = band_in_range(band, request.spin_range) else {
                continue;
            };
            for k in 0..RIGID_POINTS_PER_BAND {
                let spin = lo + (hi - lo) * (k as f64 + 0.5) / RIGID_POINTS_PER_BAND as f64;
                let forces = crate::solution::rolling_forces(&analytic, spin, phases)?;
                push(&forces, spin, RigidKinematics::Rolling)?;
            }
        }
    }
    for root in &whip_solutions(&analytic, &whip_request(request, WhipSpin::Onset))?.solutions {
        let Some(spin) = whip_seed_spin(root, request.spin_range) else {
            continue;
        };
        let onset = &root.forces;
        if model
            .solution(&analytic, onset, spin, RigidKinematics::Sliding)
            .is_ok()
        {
            push(onset, spin, RigidKinematics::Sliding)?;
            continue;
        }
        // Polar inertia: the root moves with the spin; the nearest root at this spin.
        let at_spin = whip_solutions(&analytic, &whip_request(request, WhipSpin::Fixed(spin)))?;
        if let Some(nearest) = at_spin.solutions.iter().min_by(|a, b| {
            let distance = |s: &rub_analytic::WhipSolution| {
                (s.forces.backward_precession - onset.backward_precession).abs()
            };
            distance(a).total_cmp(&distance(b))
        }) {
            push(&nearest.forces, spin, RigidKinematics::Sliding)?;
        }
    }
    out.sort_by(|a, b| {
        (a.kinematics as u8)
            .cmp(&(b.kinematics as u8))
            .then(a.spin.total_cmp(&b.spin))
    });
    Ok(out)
}

/// `A_c` restricted to the constraint subspace `null H` (rows of `constraints`, any
/// scaling): the orthonormal basis `Z` (eigenvectors of the projector
/// `I − Hᵀ(HHᵀ)⁻¹H`, rows normalised, with eigenvalue 1), `Zᵀ A_c Z` and the leakage.
/// Shared by the rigid-contact and the exact-friction ([`crate::coulomb`]) linearisations.
pub(crate) fn restrict_to_constraints(
    matrix: DMatrix<f64>,
    mut constraints: DMatrix<f64>,
    spin: f64,
) -> Result<ConstrainedLinearisation> {
    let dim = matrix.nrows();
    let rows = constraints.nrows();
    let basis = if rows == 0 {
        DMatrix::<f64>::identity(dim, dim)
    } else {
        for mut row in constraints.row_iter_mut() {
            let norm = row.norm();
            if norm > 0.0 {
                row /= norm;
            }
        }
        let gram = &constraints * constraints.transpose();
        let inverse = gram.try_inverse().ok_or(SteadyError::Singular {
            what: "constraint Gram matrix H Hᵀ".into(),
            spin,
        })?;
        let projector =
            DMatrix::<f64>::identity(dim, dim) - constraints.transpose() * inverse * &constraints;
        let eigen = SymmetricEigen::new(0.5 * (&projector + projector.transpose()));
        let kept: Vec<usize> = (0..dim).filter(|&i| eigen.eigenvalues[i] > 0.5).collect();
        let expected = dim - rows;
        if kept.len() != expected {
            return Err(SteadyError::Singular {
                what: format!(
                    "constraint subspace (dimension {} instead of {expected})",
                    kept.len()
                ),
                spin,
            });
        }
        DMatrix::from_fn(dim, kept.len(), |row, col| {
            eigen.eigenvectors[(row, kept[col])]
        })
    };
    let image = &matrix * &basis;
    let reduced = basis.transpose() * &image;
    let outside = &image - &basis * &reduced;
    let leakage = outside.amax() / matrix.amax().max(f64::MIN_POSITIVE);
    Ok(ConstrainedLinearisation {
        basis,
        matrix,
        reduced,
        leakage,
    })
}
