//! The validated problem of the analytic solver: a contact receptance, the contact
//! geometry and friction, and the contact law (rigid or linear compliant); plus the
//! one kernel every solution type calls, the contact forces of a steady precession.
//!
//! Kernel (physics.md §2.2): with contact `j` in direction `e^{iφ_j}` and force on
//! the rotor `f_j = (−N_j + iF_j)e^{iφ_j}`, a steady precession satisfies
//! `A f − diag(e^{iφ_j}) N/k_c = c`, `c_j = C_j e^{iφ_j}` (the `1/k_c` term only with a
//! compliant contact; the contact then sits at `|d_j| = C_j + N_j/k_c`). Multiplying row
//! `j` by `e^{−iφ_j}` and writing `P_jk = A_jk e^{i(φ_k − φ_j)}`:
//!
//! ```text
//! Σ_k (−Re P_jk N_k − Im P_jk F_k) − N_j/k_c = C_j
//! Σ_k (−Im P_jk N_k + Re P_jk F_k)           = 0
//! ```
//!
//! a real `2n_c × 2n_c` system in `(N, F)`, solved without allocation. This module
//! knows nothing of bands, roots or maps.

use num_complex::Complex64;
use rub_model::{complex_modes, lu, ComplexForm, ContactStation, System};

use crate::error::{require_non_negative, require_positive, AnalyticError, Result};
use crate::receptance::{ContactReceptance, ReceptanceWorkspace};

/// How the rotor and stator surfaces meet at a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactLaw {
    /// Rigid contact: `|d_j| = C_j` exactly.
    Rigid,
    /// A linear contact spring of stiffness `k_c` (N/m), the same at every contact:
    /// `N_j = k_c (|d_j| − C_j)`.
    Linear {
        /// `k_c` (N/m), finite and > 0.
        stiffness: f64,
    },
}

impl ContactLaw {
    /// `1/k_c` (m/N); 0 for a rigid contact.
    pub fn compliance(&self) -> f64 {
        match self {
            ContactLaw::Rigid => 0.0,
            ContactLaw::Linear { stiffness } => 1.0 / stiffness,
        }
    }
}

/// One contact's geometry and friction, copied from the model's [`ContactStation`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactParameters {
    /// Name used in output.
    pub name: String,
    /// Rotor radius `R` (m).
    pub radius: f64,
    /// Radial clearance `C` (m).
    pub clearance: f64,
    /// Coulomb coefficient `μ` (dimensionless, ≥ 0).
    pub friction_coefficient: f64,
}

impl ContactParameters {
    /// `RCl = R/C` (dimensionless): rigid-contact whirl precesses at `ω = −RCl·Ω`.
    pub fn radius_to_clearance(&self) -> f64 {
        self.radius / self.clearance
    }
}

/// How the spin `Ω` (rad/s) that enters `A(ω, Ω)` through `ωΩM_p` is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpinRule {
    /// A given spin (rad/s).
    Fixed(f64),
    /// Contact `j` rolls: `Ω = W |d_j| / R_j` (physics.md §1, `v = 0`).
    RollingAt(usize),
    /// The least spin at which every contact slips forwards (`v_j ≥ 0`):
    /// `Ω = W max_j |d_j|/R_j`, zero slip at the limiting contact.
    OnsetOfSlip,
}

/// Contact forces of one steady precession: the output of the kernel.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactForces {
    /// Backward precession `W = −ω` (rad/s).
    pub backward_precession: f64,
    /// Spin `Ω` used in `A(ω, Ω)` (rad/s).
    pub spin: f64,
    /// Phase `φ_j` of each contact normal (rad, fixed frame, `φ_1 = 0` by convention).
    pub phases: Vec<f64>,
    /// Normal force `N_j` (N), positive = pressing.
    pub normal_force: Vec<f64>,
    /// Friction force `F_j` on the rotor along `i u` (N), positive = forward.
    pub friction_force: Vec<f64>,
    /// Contact displacement magnitude `|d_j| = C_j + N_j/k_c` (m).
    pub displacement_magnitude: Vec<f64>,
}

impl ContactForces {
    fn zeros(n_contacts: usize) -> Self {
        Self {
            backward_precession: 0.0,
            spin: 0.0,
            phases: vec![0.0; n_contacts],
            normal_force: vec![0.0; n_contacts],
            friction_force: vec![0.0; n_contacts],
            displacement_magnitude: vec![0.0; n_contacts],
        }
    }
}

/// Preallocated scratch of the kernel (one per thread of work).
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) receptance_workspace: ReceptanceWorkspace,
    pub(crate) receptance: Vec<Complex64>,
    system: Vec<f64>,
    right_hand_side: Vec<f64>,
    pivots: Vec<usize>,
    /// `e^{iφ_j}` of the current solve.
    directions: Vec<Complex64>,
    /// `(ω, Ω)` of the receptance held in `receptance`: a solve at the same `(ω, Ω)` with
    /// other phases (the phase cases of a map) reuses it.
    cached_arguments: Option<(f64, f64)>,
    pub(crate) forces: ContactForces,
}

impl Workspace {
    /// Receptance evaluations done with this workspace (for cost reports).
    pub fn receptance_evaluations(&self) -> u64 {
        self.receptance_workspace.evaluations()
    }
}

/// Relative tolerance for "equal `R/C`": a few ulps of the ratio, since equal
/// ratios come from equal user numbers.
const EQUAL_RATIO_TOLERANCE: f64 = 1e-12;
/// Compliant, gyroscopic models: the spin depends on `N` through `|d|`; the fixed point
/// converges geometrically with rate `~ (δ/C)·(gyroscopic share)`, far below 1 (about
/// 2e-8 per iteration on `configs/study/flex.toml`).
const SPIN_FIXED_POINT_TOLERANCE: f64 = 1e-15;
/// Near a coupled resonance the receptance solve is ill-conditioned and its rounding
/// sets a floor under the iteration's relative change (9.5e-13 on `study/flex.toml` at
/// `W = 1262.5 rad/s`, where the iterate cycles between two values). A change that no
/// longer shrinks is that floor once it is below this bound: 1000× the floor seen, and
/// far below any speed resolution a sweep compares with (steps ≥ 1e-3 relative). A
/// change that stalls above it is a genuine non-convergence and is reported.
const SPIN_ROUNDING_FLOOR_BOUND: f64 = 1e-9;
const SPIN_FIXED_POINT_ITERATIONS: usize = 100;

/// A validated analytic problem.
#[derive(Debug, Clone)]
pub struct RubModel {
    form: ComplexForm,
    receptance: ContactReceptance,
    contacts: Vec<ContactParameters>,
    contact_law: ContactLaw,
}

impl RubModel {
    /// Rotor and stator joined by their couplings (`System::coupled`).
    pub fn new(system: &System, contact_law: ContactLaw) -> Result<Self> {
        Self::from_form(
            system.coupled().complex_form()?,
            system.contacts(),
            contact_law,
        )
    }

    /// The rotor alone against a rigid stator: `A = B_r Z_r⁻¹ B_rᵀ` exactly (the stator
    /// contact map is zero). Couplings to the stator become ground supports only if the
    /// rotor body carries them; `System::rotor_alone` ignores couplings.
    pub fn with_rigid_stator(system: &System, contact_law: ContactLaw) -> Result<Self> {
        Self::from_form(
            system.rotor_alone().complex_form()?,
            system.contacts(),
            contact_law,
        )
    }

    /// From an assembled complex form and its contact stations (same order as the map rows).
    pub fn from_form(
        form: ComplexForm,
        contacts: &[ContactStation],
        contact_law: ContactLaw,
    ) -> Result<Self> {
        if contacts.is_empty() {
            return Err(AnalyticError::NoContacts);
        }
        if form.rotor_contact_map.nrows() != contacts.len() {
            return Err(AnalyticError::PhaseCount {
                expected: form.rotor_contact_map.nrows(),
                got: contacts.len(),
            });
        }
        for contact in contacts {
            require_positive("radius", contact.radius)?;
            require_positive("clearance", contact.clearance)?;
            require_non_negative("friction_coefficient", contact.friction_coefficient)?;
        }
        if let ContactLaw::Linear { stiffness } = contact_law {
            require_positive("contact stiffness", stiffness)?;
        }
        let receptance = ContactReceptance::from_form(&form)?;
        Ok(Self {
            form,
            receptance,
            contacts: contacts
                .iter()
                .map(|contact| ContactParameters {
                    name: contact.name.clone(),
                    radius: contact.radius,
                    clearance: contact.clearance,
                    friction_coefficient: contact.friction_coefficient,
                })
                .collect(),
            contact_law,
        })
    }

    /// The same model with every contact's `μ` set to `friction_coefficient`.
    pub fn with_friction_coefficient(&self, friction_coefficient: f64) -> Result<Self> {
        require_non_negative("friction_coefficient", friction_coefficient)?;
        let mut out = self.clone();
        for contact in &mut out.contacts {
            contact.friction_coefficient = friction_coefficient;
        }
        Ok(out)
    }

    /// The contact parameters.
    pub fn contacts(&self) -> &[ContactParameters] {
        &self.contacts
    }

    /// Number of contacts.
    pub fn n_contacts(&self) -> usize {
        self.contacts.len()
    }

    /// The contact law.
    pub fn contact_law(&self) -> ContactLaw {
        self.contact_law
    }

    /// The receptance evaluator.
    pub fn receptance(&self) -> &ContactReceptance {
        &self.receptance
    }

    /// The complex form the model was built from.
    pub fn form(&self) -> &ComplexForm {
        &self.form
    }

    /// `R_j/C_j` of every contact.
    pub fn radius_to_clearance_ratios(&self) -> Vec<f64> {
        self.contacts
            .iter()
            .map(ContactParameters::radius_to_clearance)
            .collect()
    }

    /// The common `R/C` if every contact has the same (within `1e-12` relative), else `None`.
    pub fn common_radius_to_clearance(&self) -> Option<f64> {
        let first = self.contacts[0].radius_to_clearance();
        self.contacts
            .iter()
            .all(|contact| {
                (contact.radius_to_clearance() - first).abs() <= EQUAL_RATIO_TOLERANCE * first
            })
            .then_some(first)
    }

    /// Precessions (rad/s, signed, sorted) of the oscillatory modes of the pinned system
    /// (rotor and stator locked at every contact) at spin `Ω` (rad/s).
    pub fn pinned_precessions(&self, spin: f64) -> Result<Vec<f64>> {
        let pinned = self.form.pinned();
        if pinned.n_dofs() == 0 {
            return Ok(Vec::new());
        }
        let mut precessions: Vec<f64> = complex_modes(&pinned, spin)?
            .into_iter()
            .filter(|mode| mode.direction != rub_model::WhirlDirection::NonOscillatory)
            .map(|mode| mode.precession)
            .collect();
        precessions.sort_by(f64::total_cmp);
        Ok(precessions)
    }

    /// Scratch for [`RubModel::solve_forces`].
    pub fn workspace(&self) -> Workspace {
        let n_c = self.n_contacts();
        Workspace {
            receptance_workspace: self.receptance.workspace(),
            receptance: vec![Complex64::new(0.0, 0.0); n_c * n_c],
            system: vec![0.0; 4 * n_c * n_c],
            right_hand_side: vec![0.0; 2 * n_c],
            pivots: vec![0; 2 * n_c],
            directions: vec![Complex64::new(1.0, 0.0); n_c],
            cached_arguments: None,
            forces: ContactForces::zeros(n_c),
        }
    }

    pub(crate) fn check_phases(&self, phases: &[f64]) -> Result<()> {
        if phases.len() != self.n_contacts() {
            return Err(AnalyticError::PhaseCount {
                expected: self.n_contacts(),
                got: phases.len(),
            });
        }
        Ok(())
    }

    pub(crate) fn check_contact_index(&self, index: usize) -> Result<()> {
        if index >= self.n_contacts() {
            return Err(AnalyticError::ContactIndex {
                index,
                n_contacts: self.n_contacts(),
            });
        }
        Ok(())
    }

    /// Spin (rad/s) of `rule` at backward precession `W` for displacement magnitudes `|d_j|`.
    fn rule_spin(&self, rule: SpinRule, backward_precession: f64, displacement: &[f64]) -> f64 {
        match rule {
            SpinRule::Fixed(spin) => spin,
            SpinRule::RollingAt(contact_idx) => {
                backward_precession * displacement[contact_idx] / self.contacts[contact_idx].radius
            }
            SpinRule::OnsetOfSlip => {
                let ratio = self
                    .contacts
                    .iter()
                    .zip(displacement)
                    .fold(0.0_f64, |acc, (contact, d)| acc.max(d / contact.radius));
                backward_precession * ratio
            }
        }
    }

    /// The kernel: contact forces of a steady precession at backward precession `W`
    /// (rad/s), contact phases `φ_j` (rad), with the spin chosen by `rule`. The result is
    /// left in `workspace.forces` and returned by reference. No allocation.
    pub fn solve_forces<'w>(
        &self,
        backward_precession: f64,
        rule: SpinRule,
        phases: &[f64],
        workspace: &'w mut Workspace,
    ) -> Result<&'w ContactForces> {
        self.solve_forces_into(backward_precession, rule, phases, workspace)?;
        Ok(&workspace.forces)
    }

    /// [`RubModel::solve_forces`] leaving the result in `workspace.forces`.
    pub(crate) fn solve_forces_into(
        &self,
        backward_precession: f64,
        rule: SpinRule,
        phases: &[f64],
        workspace: &mut Workspace,
    ) -> Result<()> {
        let n_c = self.n_contacts();
        let compliance = self.contact_law.compliance();
        for (contact_idx, contact) in self.contacts.iter().enumerate() {
            workspace.forces.displacement_magnitude[contact_idx] = contact.clearance;
            workspace.forces.phases[contact_idx] = phases[contact_idx];
        }
        let mut spin = self.rule_spin(
            rule,
            backward_precession,
            &workspace.forces.displacement_magnitude,
        );
        let iterate = compliance > 0.0
            && self.receptance.has_polar_inertia()
            && !matches!(rule, SpinRule::Fixed(_));
        let mut iteration = 0;
        let mut previous_change = f64::INFINITY;
        loop {
            self.solve_forces_at_spin(backward_precession, spin, phases, compliance, workspace)?;
            for contact_idx in 0..n_c {
                workspace.forces.displacement_magnitude[contact_idx] = self.contacts[contact_idx]
                    .clearance
                    + compliance * workspace.forces.normal_force[contact_idx];
            }
            let new_spin = self.rule_spin(
                rule,
                backward_precession,
                &workspace.forces.displacement_magnitude,
            );
            if !iterate {
                spin = new_spin;
                break;
            }
            let change = (new_spin - spin).abs() / new_spin.abs().max(f64::MIN_POSITIVE);
            spin = new_spin;
            iteration += 1;
            let at_rounding_floor =
                change >= previous_change && change <= SPIN_ROUNDING_FLOOR_BOUND;
            if change <= SPIN_FIXED_POINT_TOLERANCE || at_rounding_floor {
                break;
            }
            previous_change = change;
            if iteration >= SPIN_FIXED_POINT_ITERATIONS {
                return Err(AnalyticError::SpinFixedPoint {
                    backward_precession,
                    iterations: iteration,
                    last_change: change,
                });
            }
        }
        workspace.forces.backward_precession = backward_precession;
        workspace.forces.spin = spin;
        Ok(())
    }

    fn solve_forces_at_spin(
        &self,
        backward_precession: f64,
        spin: f64,
        phases: &[f64],
        compliance: f64,
        workspace: &mut Workspace,
    ) -> Result<()> {
        let n_c = self.n_contacts();
        let size = 2 * n_c;
        let arguments = (-backward_precession, spin);
        if workspace.cached_arguments != Some(arguments) {
            workspace.cached_arguments = None;
            self.receptance.evaluate(
                arguments.0,
                arguments.1,
                &mut workspace.receptance_workspace,
                &mut workspace.receptance,
            )?;
            workspace.cached_arguments = Some(arguments);
        }
        for (direction, phase) in workspace.directions.iter_mut().zip(phases) {
            *direction = Complex64::from_polar(1.0, *phase);
        }
        // Rows 0..n_c: real parts; rows n_c..2n_c: imaginary parts. Columns: N then F.
        for row in 0..n_c {
            for col in 0..n_c {
                let rotated = workspace.receptance[row * n_c + col]
                    * workspace.directions[col]
                    * workspace.directions[row].conj();
                workspace.system[row * size + col] = -rotated.re;
                workspace.system[row * size + n_c + col] = -rotated.im;
                workspace.system[(n_c + row) * size + col] = -rotated.im;
                workspace.system[(n_c + row) * size + n_c + col] = rotated.re;
            }
            workspace.system[row * size + row] -= compliance;
            workspace.right_hand_side[row] = self.contacts[row].clearance;
            workspace.right_hand_side[n_c + row] = 0.0;
        }
        if lu::factor(&mut workspace.system, size, &mut workspace.pivots).is_err() {
            return Err(AnalyticError::SingularContactEquations {
                backward_precession,
                spin,
            });
        }
        lu::solve(
            &workspace.system,
            size,
            &workspace.pivots,
            &mut workspace.right_hand_side,
        );
        for contact_idx in 0..n_c {
            workspace.forces.normal_force[contact_idx] = workspace.right_hand_side[contact_idx];
            workspace.forces.friction_force[contact_idx] =
                workspace.right_hand_side[n_c + contact_idx];
        }
        Ok(())
    }

    /// Residual of the contact equations `A f − diag(e^{iφ}) N/k_c − c = 0` for given
    /// forces, recomputed from a fresh receptance evaluation: `max_j |r_j| / C_j`
    /// (dimensionless). An independent check of a solution.
    pub fn contact_equation_residual(&self, forces: &ContactForces) -> Result<f64> {
        let n_c = self.n_contacts();
        let receptance = self
            .receptance
            .evaluate_matrix(-forces.backward_precession, forces.spin)?;
        let compliance = self.contact_law.compliance();
        let force_vector: Vec<Complex64> = (0..n_c)
            .map(|k| {
                Complex64::new(-forces.normal_force[k], forces.friction_force[k])
                    * Complex64::from_polar(1.0, forces.phases[k])
            })
            .collect();
        let mut worst = 0.0_f64;
        for row in 0..n_c {
            let direction = Complex64::from_polar(1.0, forces.phases[row]);
            let mut displacement = Complex64::new(0.0, 0.0);
            for col in 0..n_c {
                displacement += receptance[(row, col)] * force_vector[col];
            }
            let residual = displacement
                - direction * (compliance * forces.normal_force[row])
                - direction * self.contacts[row].clearance;
            worst = worst.max(residual.norm() / self.contacts[row].clearance);
        }
        Ok(worst)
    }
}
