//! Equations of motion of the rotor–stator system with contacts, in real coordinates:
//!
//! ```text
//! M q̈ + (C + Ω(t) G) q̇ + K q = f_g + Σ_u f_u(t) + Σ_c (Bx_cᵀ F_cx + By_cᵀ F_cy)
//! ```
//!
//! * `M, C, K, G` from [`rub_model::RealForm`] (full), or its modal reduction `q = Φ η`
//!   (`Φᵀ M Φ = I`) from [`rub_model::reduce`];
//! * gravity `f_g = M r_g`, `r_g` the rigid translation by `g` (m/s²) of every lateral coordinate;
//! * unbalance `F_u = m e (Ω² − i Ω̇) e^{i(θ(t) + φ_u)}` (N) at a rotor station, `θ = ∫Ω dt`;
//! * contact `c`: `d_c = Bx_c q + i By_c q` (rotor minus stator), force `F_c` from
//!   [`crate::contact::evaluate_contact`], acting on the rotor and (through the minus sign
//!   in `B`) reacting on the stator.
//!
//! State `y = [q, q̇, z]` with one bristle state `z` per elastic-plastic contact. The
//! right-hand side and the analytic Jacobian use the preallocated sparse rows of
//! [`crate::terms`] only, in one of two forms chosen at construction by operation count:
//!
//! * **inverted**: `M⁻¹K`, `M⁻¹(C + ΩG)`, `M⁻¹Bᵀ`, … precomputed, so `q̈` is a sum of
//!   products (point masses, rigid bodies, modal reductions: `M` diagonal or `I`);
//! * **banded mass form** (beam models, `M` banded): `K`, `C + ΩG` and `Bᵀ` applied on
//!   their own non-zeros, then one solve `M q̈ = f` with the banded LU of `M` factored once
//!   in a bandwidth-reducing order of its own pattern ([`rub_model::band`]; `M` is block
//!   diagonal by body and by plane, half-bandwidth 3 for a beam); the implicit methods then get
//!   the force Jacobians `∂F/∂q`, `∂F/∂q̇` in the band ([`OdeSystem::mass_band`]), and
//!   the dense Jacobian (for callers that want one) is `M⁻¹` applied column by column.
//!   The two forms agree to rounding; the choice is the smaller multiply-add count per
//!   right-hand side, so small models keep the inverted form and their numbers.
//!
//! The right-hand side (the right-hand side evaluates the contact law without its
//! Jacobians, [`crate::contact::contact_force`]); nothing allocates after
//! [`EquationsOfMotion::new`]. No IO.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rub_model::band::{band_ordering, bandwidth, BandMatrix};
use rub_model::{reduce_with, RealForm, ReductionBasis, ReductionCheck, ReductionOptions, System};

use crate::contact::{
    contact_force, evaluate_contact, ContactGeometry, ContactKinematics, ContactLaw,
    ContactResponse,
};
use crate::error::{require_finite, require_non_negative, DynamicsError, Result};
use crate::ode::{MassBand, OdeSystem, RankTwo};
use crate::terms::{ContactMap, LinearTerms};

/// A rotor unbalance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unbalance {
    /// Axial station on the rotor (m).
    pub station: f64,
    /// Mass times eccentricity `m e` (kg·m), ≥ 0.
    pub mass_eccentricity: f64,
    /// Angular position at `θ = 0` (rad), counter-clockwise from +x.
    pub phase: f64,
}

/// The prescribed spin `Ω(t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpinProfile {
    /// `Ω` constant (rad/s).
    Constant {
        /// `Ω` (rad/s).
        spin: f64,
    },
    /// `Ω` linear from `start_spin` at `start_time` to `end_spin` at `end_time`, constant
    /// outside; the angular acceleration `Ω̇` enters the unbalance force.
    Ramp {
        /// Start of the ramp (s).
        start_time: f64,
        /// End of the ramp (s), > `start_time`.
        end_time: f64,
        /// `Ω` before the ramp (rad/s).
        start_spin: f64,
        /// `Ω` after the ramp (rad/s).
        end_spin: f64,
    },
}

impl SpinProfile {
    /// `(Ω (rad/s), Ω̇ (rad/s²), θ = ∫₀ᵗ Ω dt (rad))` at `time` (s).
    pub fn evaluate(&self, time: f64) -> (f64, f64, f64) {
        match *self {
            SpinProfile::Constant { spin } => (spin, 0.0, spin * time),
            SpinProfile::Ramp {
                start_time,
                end_time,
                start_spin,
                end_spin,
            } => {
                let rate = (end_spin - start_spin) / (end_time - start_time);
                if time <= start_time {
                    (start_spin, 0.0, start_spin * time)
                } else if time < end_time {
                    let elapsed = time - start_time;
                    (
                        start_spin + rate * elapsed,
                        rate,
                        start_spin * time + 0.5 * rate * elapsed * elapsed,
                    )
                } else {
                    let ramp_angle =
                        start_spin * end_time + 0.5 * rate * (end_time - start_time).powi(2);
                    (end_spin, 0.0, ramp_angle + end_spin * (time - end_time))
                }
            }
        }
    }

    fn validate(&self) -> Result<()> {
        match *self {
            SpinProfile::Constant { spin } => require_finite("spin", spin),
            SpinProfile::Ramp {
                start_time,
                end_time,
                start_spin,
                end_spin,
            } => {
                require_finite("ramp start_spin", start_spin)?;
                require_finite("ramp end_spin", end_spin)?;
                require_finite("ramp start_time", start_time)?;
                if !(end_time.is_finite() && end_time > start_time) {
                    return Err(DynamicsError::OutOfRange {
                        name: "ramp end_time".into(),
                        value: end_time,
                        requirement: format!("must be finite and > start_time ({start_time})"),
                    });
                }
                Ok(())
            }
        }
    }
}

/// Full model or modal reduction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reduction {
    /// Every coordinate of the real form.
    Full,
    /// Undamped modes of the non-spinning system up to `cutoff` (rad/s), by default with
    /// the static-correction vectors of the contact, unbalance and gravity loads
    /// ([`rub_model::ReductionBasis`]).
    Modal {
        /// Cut-off frequency (rad/s), > 0.
        cutoff: f64,
        /// Static-corrected (default) or truncated.
        basis: ReductionBasis,
    },
}

/// Everything beyond the linear model that the equations of motion need.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOptions {
    /// One contact law per contact station of the system, in order.
    pub contact_laws: Vec<ContactLaw>,
    /// Unbalances.
    pub unbalances: Vec<Unbalance>,
    /// Gravity `[g_x, g_y]` (m/s²), fixed frame, e.g. `[0, −9.81]`.
    pub gravity: [f64; 2],
    /// Spin profile.
    pub spin: SpinProfile,
    /// Full or reduced.
    pub reduction: Reduction,
}

/// The state of one contact at one instant, for observers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactState {
    /// `d = z_r − z_s` (m), fixed frame.
    pub displacement: Complex64,
    /// `ḋ` (m/s).
    pub velocity: Complex64,
    /// `δ = |d| − C` (m), positive = penetration.
    pub penetration: f64,
    /// `δ̇` (m/s), positive = closing.
    pub penetration_rate: f64,
    /// `N` (N), ≥ 0.
    pub normal_force: f64,
    /// `F_t` along `i u` (N), positive forward.
    pub friction_force: f64,
    /// Slip `v = Im(ḋ conj(u)) + ΩR` (m/s).
    pub slip_velocity: f64,
    /// Drag torque `R|F_t|` on the spin (N·m).
    pub drag_torque: f64,
    /// Signed spin torque `sgn(Ω) R F_t` (N·m), positive = drives the spin (physics.md §1).
    pub spin_torque: f64,
    /// Bristle state `z` (elastic-plastic law; 0 otherwise).
    pub bristle: f64,
}

impl ContactState {
    /// The state of a contact at `kinematics` whose law responds with `response`.
    pub fn new(kinematics: &ContactKinematics, response: &ContactResponse) -> Self {
        ContactState {
            displacement: Complex64::new(kinematics.displacement[0], kinematics.displacement[1]),
            velocity: Complex64::new(kinematics.velocity[0], kinematics.velocity[1]),
            penetration: response.penetration,
            penetration_rate: response.penetration_rate,
            normal_force: response.normal_force,
            friction_force: response.friction_force,
            slip_velocity: response.slip_velocity,
            drag_torque: response.drag_torque,
            spin_torque: response.spin_torque,
            bristle: kinematics.bristle,
        }
    }
}

/// `(p J_d, p J_v)`: the row `p` of a contact's input map `P` (the weights of the contact
/// force's two axes on one coordinate) through the law's Jacobians `∂F/∂d`, `∂F/∂ḋ`.
fn through_jacobians(input: [f64; 2], response: &ContactResponse) -> ([f64; 2], [f64; 2]) {
    let mut through_displacement = [0.0; 2];
    let mut through_velocity = [0.0; 2];
    for axis in 0..2 {
        for force_axis in 0..2 {
            through_displacement[axis] +=
                input[force_axis] * response.jacobian_displacement[force_axis][axis];
            through_velocity[axis] +=
                input[force_axis] * response.jacobian_velocity[force_axis][axis];
        }
    }
    (through_displacement, through_velocity)
}

/// The banded mass form: `M` factored in the order of its own pattern (block diagonal
/// by body and by plane, half-bandwidth 3 for a beam of 2 coordinates per node and plane),
/// and `M` in the wider order of the iteration matrix (`M`, `K`, `C`, `G` and the contacts
/// together).
#[derive(Debug, Clone)]
struct MassForm {
    /// `solve_order[new] = old` for the solve with `M`.
    solve_order: Vec<usize>,
    /// LU of `M` in `solve_order`.
    factors: BandMatrix,
    /// A vector in `solve_order`.
    scratch: Vec<f64>,
    /// `order[new] = old` of the iteration matrix.
    order: Vec<usize>,
    /// `position[old] = new` of the iteration matrix.
    position: Vec<usize>,
    /// `M` (not factored) in `order`.
    mass: BandMatrix,
}

impl MassForm {
    /// `values ← M⁻¹ values` (natural order in and out).
    fn solve(&mut self, values: &mut [f64]) {
        for (new, &old) in self.solve_order.iter().enumerate() {
            self.scratch[new] = values[old];
        }
        self.factors.solve(&mut self.scratch);
        for (new, &old) in self.solve_order.iter().enumerate() {
            values[old] = self.scratch[new];
        }
    }
}

/// The validated, preallocated equations of motion (an [`OdeSystem`]).
#[derive(Debug, Clone)]
pub struct EquationsOfMotion {
    n_coordinates: usize,
    n_physical: usize,
    n_contacts: usize,
    /// `M⁻¹K` and `M⁻¹(C + ΩG)` on their sparsity pattern (inverted form), or `K` and
    /// `C + ΩG` (mass form).
    linear: LinearTerms,
    /// Per contact: `Bx`, `By` and `M⁻¹Bxᵀ`, `M⁻¹Byᵀ` (or `Bxᵀ`, `Byᵀ`) on their non-zeros.
    contact_maps: Vec<ContactMap>,
    /// `M⁻¹ f_g` (or `f_g`).
    gravity_term: Vec<f64>,
    /// Per unbalance `(M⁻¹ u_x, M⁻¹ u_y, m e, φ)` (or `u_x`, `u_y`).
    unbalance_terms: Vec<(Vec<f64>, Vec<f64>, f64, f64)>,
    /// The banded mass form, when it is the cheaper one.
    mass_form: Option<Box<MassForm>>,
    geometries: Vec<ContactGeometry>,
    laws: Vec<ContactLaw>,
    /// State index of each contact's bristle, if it has one.
    bristle_index: Vec<Option<usize>>,
    spin: SpinProfile,
    /// `Φ` (`N × n`) of a reduction.
    basis: Option<DMatrix<f64>>,
    /// `Φᵀ M` (`n × N`) of a reduction: `η = Φᵀ M q`.
    projection: Option<DMatrix<f64>>,
    reduction_check: Option<ReductionCheck>,
    responses: Vec<ContactResponse>,
    /// The physical displacement (m) one unit of each coordinate produces
    /// ([`OdeSystem::tolerance_scales`]).
    coordinate_lengths: Vec<f64>,
    /// The imposed friction multiplier `φ` of each set-valued Coulomb contact
    /// ([`crate::contact::FrictionLaw::Coulomb`]; 0 until the stick–slip integrator sets it).
    coulomb_multipliers: Vec<f64>,
}

impl EquationsOfMotion {
    /// Builds the equations from the system and the options.
    pub fn new(system: &System, options: &ModelOptions) -> Result<Self> {
        let contacts = system.contacts();
        if options.contact_laws.len() != contacts.len() {
            return Err(DynamicsError::WrongLength {
                what: "contact laws (one per contact station)".into(),
                expected: contacts.len(),
                got: options.contact_laws.len(),
            });
        }
        options.spin.validate()?;
        require_finite("gravity x", options.gravity[0])?;
        require_finite("gravity y", options.gravity[1])?;
        let assembly = system.coupled();
        let full = assembly.real_form();
        let n_physical = full.n_dofs();
        let n_rotor_planar = system.rotor().n_dofs();
        // Rigid translation by g, and the unit unbalance maps, in full real coordinates.
        let mut translation = DVector::zeros(n_physical);
        for pair in &full.pairs {
            if pair.y_sign > 0.0 {
                translation[pair.x_plane] = options.gravity[0];
                translation[pair.y_plane] = options.gravity[1];
            }
        }
        let gravity_force = &full.mass * translation;
        let mut unbalance_maps = Vec::with_capacity(options.unbalances.len());
        for unbalance in &options.unbalances {
            require_non_negative("mass_eccentricity", unbalance.mass_eccentricity)?;
            require_finite("unbalance phase", unbalance.phase)?;
            let planar = system.rotor().station_map(unbalance.station)?;
            let mut map_x = DVector::zeros(n_physical);
            let mut map_y = DVector::zeros(n_physical);
            for planar_idx in 0..n_rotor_planar {
                let pair = full.pairs[planar_idx];
                map_x[pair.x_plane] += planar[planar_idx];
                map_y[pair.y_plane] += pair.y_sign * planar[planar_idx];
            }
            unbalance_maps.push((map_x, map_y, unbalance.mass_eccentricity, unbalance.phase));
        }
        let (form, basis, projection, reduction_check): (RealForm, _, _, _) =
            match options.reduction {
                Reduction::Full => (full.clone(), None, None, None),
                Reduction::Modal { cutoff, basis } => {
                    // The loads that get a static vector besides the contacts': gravity
                    // and each unbalance's two axes (the couplings are inside K).
                    let mut extra_loads = Vec::new();
                    if gravity_force.iter().any(|v| *v != 0.0) {
                        extra_loads.push(gravity_force.clone());
                    }
                    for (map_x, map_y, _, _) in &unbalance_maps {
                        extra_loads.push(map_x.clone());
                        extra_loads.push(map_y.clone());
                    }
                    // The check runs up to the contact-loaded frequency of the linear
                    // laws' stiffness (a Hertzian law has no single stiffness).
                    let contact_stiffness = options
                        .contact_laws
                        .iter()
                        .filter(|law| law.normal().exponent == 1.0)
                        .map(|law| law.normal().stiffness)
                        .reduce(f64::max);
                    let reduction = reduce_with(
                        &full,
                        &ReductionOptions {
                            cutoff,
                            basis,
                            extra_loads,
                            contact_stiffness,
                        },
                    )?;
                    let projection = reduction.basis.transpose() * &full.mass;
                    (
                        reduction.form,
                        Some(reduction.basis),
                        Some(projection),
                        Some(reduction.check),
                    )
                }
            };
        let project = |vector: &DVector<f64>| match &basis {
            Some(phi) => phi.transpose() * vector,
            None => vector.clone(),
        };
        let n = form.n_dofs();
        let cholesky = form.mass.clone().cholesky().ok_or_else(|| {
            DynamicsError::Model(rub_model::ModelError::SingularMass {
                body: form.name.clone(),
            })
        })?;
        let relative_x = &form.rotor_contact_x - &form.stator_contact_x;
        let relative_y = &form.rotor_contact_y - &form.stator_contact_y;
        let inverted = |matrix: &DMatrix<f64>| cholesky.solve(matrix);
        let mass_form = banded_mass_form(&form, &relative_x, &relative_y, &inverted);
        // The mass form applies M⁻¹ by its band solve; the inverted form precomputes it.
        let banded = mass_form.is_some();
        let inverse_times = |matrix: &DMatrix<f64>| {
            if banded {
                matrix.clone()
            } else {
                inverted(matrix)
            }
        };
        // The contact inputs M⁻¹Bᵀ of every contact, solved once.
        let input_x = inverse_times(&relative_x.transpose());
        let input_y = inverse_times(&relative_y.transpose());
        let gravity_term = inverse_times(&DMatrix::from_column_slice(
            n,
            1,
            project(&gravity_force).as_slice(),
        ));
        let unbalance_terms = unbalance_maps
            .iter()
            .map(|(map_x, map_y, mass_eccentricity, phase)| {
                let x = inverse_times(&DMatrix::from_column_slice(n, 1, project(map_x).as_slice()));
                let y = inverse_times(&DMatrix::from_column_slice(n, 1, project(map_y).as_slice()));
                (
                    x.as_slice().to_vec(),
                    y.as_slice().to_vec(),
                    *mass_eccentricity,
                    *phase,
                )
            })
            .collect();
        // Physical displacement per unit coordinate: 1 for a displacement, the largest
        // contact radius R for a rotation (a tilt β moves a rim at R by βR; 1 m without
        // contacts); a reduced coordinate η_j, the largest such displacement of its column
        // of Φ (static-correction vectors included).
        let lever = contacts
            .iter()
            .map(|contact| contact.radius)
            .fold(0.0, f64::max);
        let lever = if lever > 0.0 { lever } else { 1.0 };
        let mut physical_lengths = vec![1.0; n_physical];
        for pair in &full.pairs {
            if pair.y_sign < 0.0 {
                physical_lengths[pair.x_plane] = lever;
                physical_lengths[pair.y_plane] = lever;
            }
        }
        let coordinate_lengths = match &basis {
            None => physical_lengths,
            Some(phi) => (0..n)
                .map(|j| {
                    let length = phi
                        .column(j)
                        .iter()
                        .zip(&physical_lengths)
                        .map(|(value, length)| (value * length).abs())
                        .fold(0.0, f64::max);
                    if length > 0.0 {
                        length
                    } else {
                        1.0
                    }
                })
                .collect(),
        };
        let mut laws = Vec::with_capacity(contacts.len());
        let mut geometries = Vec::with_capacity(contacts.len());
        let mut bristle_index = Vec::with_capacity(contacts.len());
        let mut next_state = 2 * n;
        for (contact, law) in contacts.iter().zip(&options.contact_laws) {
            geometries.push(ContactGeometry {
                radius: contact.radius,
                clearance: contact.clearance,
                friction_coefficient: contact.friction_coefficient,
            });
            laws.push(*law);
            if law.friction().has_state() {
                bristle_index.push(Some(next_state));
                next_state += 1;
            } else {
                bristle_index.push(None);
            }
        }
        Ok(Self {
            n_coordinates: n,
            n_physical,
            n_contacts: contacts.len(),
            linear: LinearTerms::new(
                &inverse_times(&form.stiffness),
                &inverse_times(&form.damping),
                &inverse_times(&form.gyroscopic),
            ),
            contact_maps: (0..contacts.len())
                .map(|contact| {
                    ContactMap::new(contact, &relative_x, &relative_y, &input_x, &input_y)
                })
                .collect(),
            gravity_term: gravity_term.as_slice().to_vec(),
            unbalance_terms,
            mass_form: mass_form.map(Box::new),
            geometries,
            laws,
            bristle_index,
            spin: options.spin,
            basis,
            projection,
            reduction_check,
            responses: vec![ContactResponse::default(); contacts.len()],
            coulomb_multipliers: vec![0.0; contacts.len()],
            coordinate_lengths,
        })
    }

    /// Moves the equations to another operating point without rebuilding them: a
    /// constant spin `Ω` (rad/s) and new contact laws (one per contact, each with the
    /// same friction-state layout as before, e.g. a `v_ε` that scales with `Ω`). Used by
    /// steady-solution continuation, which evaluates the same model at many spins.
    pub fn set_operating_point(&mut self, spin: f64, laws: &[ContactLaw]) -> Result<()> {
        require_finite("spin", spin)?;
        if laws.len() != self.n_contacts {
            return Err(DynamicsError::WrongLength {
                what: "contact laws (one per contact station)".into(),
                expected: self.n_contacts,
                got: laws.len(),
            });
        }
        for (contact_idx, law) in laws.iter().enumerate() {
            if law.friction().has_state() != self.bristle_index[contact_idx].is_some() {
                return Err(DynamicsError::OutOfRange {
                    name: format!("contact {contact_idx} friction law"),
                    value: f64::NAN,
                    requirement: "must keep the friction-state layout (bristle or none)".into(),
                });
            }
        }
        self.laws.copy_from_slice(laws);
        self.spin = SpinProfile::Constant { spin };
        Ok(())
    }

    /// The reduction basis `Φ` (physical × reduced coordinates), `None` for the full model.
    pub fn reduction_basis(&self) -> Option<&DMatrix<f64>> {
        self.basis.as_ref()
    }

    /// Number of generalised coordinates `n` (physical, or modal after a reduction).
    pub fn n_coordinates(&self) -> usize {
        self.n_coordinates
    }

    /// Number of physical real coordinates `N` of the full model.
    pub fn n_physical(&self) -> usize {
        self.n_physical
    }

    /// Number of contacts.
    pub fn n_contacts(&self) -> usize {
        self.n_contacts
    }

    /// Length of the state `[q, q̇, z]`.
    pub fn state_dimension(&self) -> usize {
        2 * self.n_coordinates + self.bristle_index.iter().flatten().count()
    }

    /// Geometry of each contact.
    pub fn contact_geometries(&self) -> &[ContactGeometry] {
        &self.geometries
    }

    /// Contact law of each contact (what [`crate::analyse`] needs to tell roll from slip).
    pub fn contact_laws(&self) -> &[ContactLaw] {
        &self.laws
    }

    /// The spin profile.
    pub fn spin_profile(&self) -> &SpinProfile {
        &self.spin
    }

    /// The largest relative error of the reduced contact receptance (dimensionless), if
    /// reduced ([`rub_model::ReductionCheck`]).
    pub fn reduction_error(&self) -> Option<f64> {
        self.reduction_check.as_ref().map(|c| c.max_relative_error)
    }

    /// The whole contact-receptance check of a reduction (over `[0, cutoff]` and up to
    /// the contact-loaded frequency), if reduced.
    pub fn reduction_check(&self) -> Option<&ReductionCheck> {
        self.reduction_check.as_ref()
    }

    /// The state `[q, q̇, 0]` for physical displacement `q` (m, rad) and velocity `q̇`
    /// (full real coordinates); projected `η = Φᵀ M q` when reduced.
    pub fn state_from_physical(&self, displacement: &[f64], velocity: &[f64]) -> Result<Vec<f64>> {
        for (what, values) in [
            ("physical displacement", displacement),
            ("physical velocity", velocity),
        ] {
            if values.len() != self.n_physical {
                return Err(DynamicsError::WrongLength {
                    what: what.into(),
                    expected: self.n_physical,
                    got: values.len(),
                });
            }
        }
        let n = self.n_coordinates;
        let mut state = vec![0.0; self.state_dimension()];
        match &self.projection {
            None => {
                state[..n].copy_from_slice(displacement);
                state[n..2 * n].copy_from_slice(velocity);
            }
            Some(projection) => {
                let q = projection * DVector::from_column_slice(displacement);
                let v = projection * DVector::from_column_slice(velocity);
                state[..n].copy_from_slice(q.as_slice());
                state[n..2 * n].copy_from_slice(v.as_slice());
            }
        }
        Ok(state)
    }

    /// Physical displacement `q = Φ η` (or `q` itself) from a state, into `out` (length `N`).
    pub fn physical_displacement(&self, state: &[f64], out: &mut [f64]) {
        let n = self.n_coordinates;
        match &self.basis {
            None => out.copy_from_slice(&state[..n]),
            Some(basis) => {
                for row in 0..self.n_physical {
                    out[row] = (0..n).map(|col| basis[(row, col)] * state[col]).sum();
                }
            }
        }
    }

    /// The contact states at `(time, state)`, into `out` (length `n_contacts`).
    pub fn contact_states(&mut self, time: f64, state: &[f64], out: &mut [ContactState]) {
        let (spin, _, _) = self.spin.evaluate(time);
        let n = self.n_coordinates;
        for contact_idx in 0..self.n_contacts {
            let kinematics = self.kinematics(contact_idx, state, spin);
            let response = contact_force(
                &self.laws[contact_idx],
                &self.geometries[contact_idx],
                &kinematics,
            );
            let _ = n;
            out[contact_idx] = ContactState::new(&kinematics, &response);
        }
    }

    #[inline(always)]
    fn kinematics(&self, contact_idx: usize, state: &[f64], spin: f64) -> ContactKinematics {
        let n = self.n_coordinates;
        let map = &self.contact_maps[contact_idx];
        ContactKinematics {
            displacement: map.relative(&state[..n]),
            velocity: map.relative(&state[n..2 * n]),
            spin,
            bristle: self.bristle_index[contact_idx]
                .map_or(self.coulomb_multipliers[contact_idx], |idx| state[idx]),
        }
    }

    /// Evaluates every contact into the preallocated responses.
    fn evaluate_contacts(&mut self, state: &[f64], spin: f64) {
        for contact_idx in 0..self.n_contacts {
            let kinematics = self.kinematics(contact_idx, state, spin);
            self.responses[contact_idx] = evaluate_contact(
                &self.laws[contact_idx],
                &self.geometries[contact_idx],
                &kinematics,
            );
        }
    }
}

/// The banded mass form of `form` if it costs fewer multiply-adds per right-hand side
/// than the inverted form: `2·nnz(K ∪ C ∪ G) + n (1 + 3·w_M)` (the products and one
/// band solve with `M`, half-bandwidth `w_M` in the order of `M`'s own pattern) against
/// `2·nnz(M⁻¹K ∪ M⁻¹C ∪ M⁻¹G)`. The iteration matrices' order comes from the joint
/// pattern of `M`, `K`, `C`, `G` and each contact's `BᵀB` (the contact Jacobian's
/// footprint), so they fit one band.
fn banded_mass_form(
    form: &RealForm,
    relative_x: &DMatrix<f64>,
    relative_y: &DMatrix<f64>,
    inverted: &dyn Fn(&DMatrix<f64>) -> DMatrix<f64>,
) -> Option<MassForm> {
    let n = form.n_dofs();
    let matrices = [&form.mass, &form.stiffness, &form.damping, &form.gyroscopic];
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut mass_neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut linear_nonzeros = 0;
    for row in 0..n {
        for col in 0..n {
            let entry = |m: &DMatrix<f64>| m[(row, col)] != 0.0 || m[(col, row)] != 0.0;
            if matrices.iter().any(|m| entry(m)) {
                neighbours[row].push(col);
            }
            if entry(&form.mass) {
                mass_neighbours[row].push(col);
            }
            if matrices[1..].iter().any(|m| m[(row, col)] != 0.0) {
                linear_nonzeros += 1;
            }
        }
    }
    for contact in 0..relative_x.nrows() {
        let cols: Vec<usize> = (0..n)
            .filter(|&col| relative_x[(contact, col)] != 0.0 || relative_y[(contact, col)] != 0.0)
            .collect();
        for &a in &cols {
            for &b in &cols {
                if !neighbours[a].contains(&b) {
                    neighbours[a].push(b);
                }
            }
        }
    }
    let solve_order = band_ordering(&mass_neighbours);
    let mass_width = bandwidth(&mass_neighbours, &solve_order);
    let band_cost = 2 * linear_nonzeros + n * (1 + 3 * mass_width);
    let inverse = [
        inverted(&form.stiffness),
        inverted(&form.damping),
        inverted(&form.gyroscopic),
    ];
    let inverse_nonzeros = (0..n * n)
        .filter(|&idx| inverse.iter().any(|m| m.as_slice()[idx] != 0.0))
        .count();
    if band_cost >= 2 * inverse_nonzeros {
        return None;
    }
    let in_order = |order: &[usize], width: usize| {
        let mut position = vec![0; n];
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        let mut mass = BandMatrix::new(n, width, width);
        for row in 0..n {
            for col in 0..n {
                let value = form.mass[(row, col)];
                if value != 0.0 {
                    mass.add(position[row], position[col], value);
                }
            }
        }
        (position, mass)
    };
    let (_, mut factors) = in_order(&solve_order, mass_width);
    // M is symmetric positive definite (its Cholesky succeeded above): no zero pivot.
    factors.factor().ok()?;
    let order = band_ordering(&neighbours);
    let width = bandwidth(&neighbours, &order);
    let (position, mass) = in_order(&order, width);
    Some(MassForm {
        solve_order,
        factors,
        scratch: vec![0.0; n],
        order,
        position,
        mass,
    })
}

/// `|Ω| · max_j R_j/C_j` (rad/s), the reference frequency of [`OdeSystem::reference_frequency`]
/// for a rotor spinning at `spin` in contacts of these geometries (0 without contacts).
pub(crate) fn reference_frequency(spin: f64, geometries: &[ContactGeometry]) -> f64 {
    let ratio = geometries
        .iter()
        .map(|g| g.radius / g.clearance)
        .fold(0.0, f64::max);
    spin.abs() * ratio
}

impl OdeSystem for EquationsOfMotion {
    fn dimension(&self) -> usize {
        self.state_dimension()
    }

    /// `(q, q̇)` without bristle states.
    fn second_order(&self) -> Option<usize> {
        (self.state_dimension() == 2 * self.n_coordinates).then_some(self.n_coordinates)
    }

    /// `max_j |Ω| R_j/C_j`, the rolling-whirl precession: no rub orbit precesses faster
    /// (whip precesses below it). A ramp takes the larger of its two speeds.
    fn reference_frequency(&self, time: f64, _state: &[f64]) -> Option<f64> {
        let spin = match self.spin {
            SpinProfile::Constant { spin } => spin.abs(),
            SpinProfile::Ramp {
                start_spin,
                end_spin,
                ..
            } => start_spin
                .abs()
                .max(end_spin.abs())
                .max(self.spin.evaluate(time).0.abs()),
        };
        Some(reference_frequency(spin, &self.geometries))
    }

    /// Coordinate `j`: `1/ℓ_j`, `ℓ_j` the physical displacement one unit of it produces
    /// (1 for a displacement, the largest contact radius for a rotation, the largest
    /// such displacement of a reduced coordinate's basis vector); its velocity: `ω_s/ℓ_j`,
    /// `ω_s` = [`OdeSystem::reference_frequency`] (1 rad/s when that is 0), so that a
    /// velocity error is weighed as the displacement error of motion at `ω_s`; a bristle
    /// (m): 1. With `atol` in metres: metres, radians, m/s and rad/s (docs/config.md).
    fn tolerance_scales(&self, time: f64, state: &[f64], scales: &mut [f64]) {
        let n = self.n_coordinates;
        let frequency = self
            .reference_frequency(time, state)
            .filter(|w| w.is_finite() && *w > 0.0)
            .unwrap_or(1.0);
        for (j, length) in self.coordinate_lengths.iter().enumerate() {
            scales[j] = 1.0 / length;
            scales[n + j] = frequency / length;
        }
    }

    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]) {
        let n = self.n_coordinates;
        let (spin, spin_rate, angle) = self.spin.evaluate(time);
        let (q, rest) = state.split_at(n);
        let velocity = &rest[..n];
        let (rates, rest) = derivative.split_at_mut(n);
        rates.copy_from_slice(velocity);
        let (accelerations, bristle_rates) = rest.split_at_mut(n);
        self.linear
            .subtract_into(spin, &self.gravity_term, q, velocity, accelerations);
        for (map_x, map_y, mass_eccentricity, phase) in &self.unbalance_terms {
            // F_u = m e (Ω² − i Ω̇) e^{i(θ + φ)}.
            let rotation = Complex64::from_polar(1.0, angle + phase);
            let force = *mass_eccentricity * Complex64::new(spin * spin, -spin_rate) * rotation;
            for row in 0..n {
                accelerations[row] += map_x[row] * force.re + map_y[row] * force.im;
            }
        }
        // One pass over the contacts' slices together (no per-contact bounds checks).
        let contacts = self
            .laws
            .iter()
            .zip(&self.geometries)
            .zip(&self.contact_maps)
            .zip(self.bristle_index.iter().zip(&self.coulomb_multipliers));
        for (((law, geometry), map), (&bristle, &multiplier)) in contacts {
            let kinematics = ContactKinematics {
                displacement: map.relative(q),
                velocity: map.relative(velocity),
                spin,
                bristle: bristle.map_or(multiplier, |idx| state[idx]),
            };
            let response = contact_force(law, geometry, &kinematics);
            if response.normal_force > 0.0 {
                map.add_input(response.force, accelerations);
            }
            if let Some(idx) = bristle {
                bristle_rates[idx - 2 * n] = response.bristle_rate;
            }
        }
        if let Some(mass_form) = self.mass_form.as_mut() {
            mass_form.solve(accelerations);
        }
    }

    fn jacobian(&mut self, time: f64, state: &[f64], jacobian: &mut [f64]) -> bool {
        let n = self.n_coordinates;
        let dim = self.state_dimension();
        let (spin, _, _) = self.spin.evaluate(time);
        self.evaluate_contacts(state, spin);
        jacobian.fill(0.0);
        for row in 0..n {
            jacobian[row * dim + n + row] = 1.0;
        }
        self.linear
            .for_each_negated(spin, |row, col, stiffness, velocity| {
                jacobian[(n + row) * dim + col] = stiffness;
                jacobian[(n + row) * dim + n + col] = velocity;
            });
        for contact_idx in 0..self.n_contacts {
            let response = self.responses[contact_idx];
            let map = &self.contact_maps[contact_idx];
            let bristle = self.bristle_index[contact_idx];
            if response.normal_force > 0.0 {
                for &(row, input_x, input_y) in map.inputs() {
                    let input = [input_x, input_y];
                    // P J_d B and P J_v B, with B = [Bx; By].
                    let (through_displacement, through_velocity) =
                        through_jacobians(input, &response);
                    for &(col, row_x, row_y) in map.rows() {
                        jacobian[(n + row) * dim + col] +=
                            through_displacement[0] * row_x + through_displacement[1] * row_y;
                        jacobian[(n + row) * dim + n + col] +=
                            through_velocity[0] * row_x + through_velocity[1] * row_y;
                    }
                    if let Some(idx) = bristle {
                        jacobian[(n + row) * dim + idx] += input[0] * response.jacobian_bristle[0]
                            + input[1] * response.jacobian_bristle[1];
                    }
                }
            }
            if let Some(idx) = bristle {
                for &(col, row_x, row_y) in map.rows() {
                    jacobian[idx * dim + col] = response.bristle_rate_displacement[0] * row_x
                        + response.bristle_rate_displacement[1] * row_y;
                    jacobian[idx * dim + n + col] = response.bristle_rate_velocity[0] * row_x
                        + response.bristle_rate_velocity[1] * row_y;
                }
                jacobian[idx * dim + idx] = response.bristle_rate_bristle;
            }
        }
        if let Some(mass_form) = self.mass_form.as_mut() {
            // The rows n..2n hold ∂F/∂y; J's are M⁻¹ times them, column by column.
            for col in 0..dim {
                for (new, &old) in mass_form.solve_order.iter().enumerate() {
                    mass_form.scratch[new] = jacobian[(n + old) * dim + col];
                }
                mass_form.factors.solve(&mut mass_form.scratch);
                for (new, &old) in mass_form.solve_order.iter().enumerate() {
                    jacobian[(n + old) * dim + col] = mass_form.scratch[new];
                }
            }
        }
        true
    }

    /// The banded mass form, when the equations use it and carry no bristle states.
    fn mass_band(&self) -> Option<MassBand> {
        let mass_form = self.mass_form.as_ref()?;
        self.second_order()?;
        Some(MassBand {
            order: mass_form.order.clone(),
            mass: mass_form.mass.clone(),
        })
    }

    fn force_jacobian(
        &mut self,
        time: f64,
        state: &[f64],
        stiffness: &mut BandMatrix,
        damping: &mut BandMatrix,
    ) -> bool {
        if self.mass_form.is_none() || self.second_order().is_none() {
            return false;
        }
        let (spin, _, _) = self.spin.evaluate(time);
        self.evaluate_contacts(state, spin);
        let position = &self.mass_form.as_ref().expect("checked above").position;
        self.linear
            .for_each_negated(spin, |row, col, through_q, through_velocity| {
                stiffness.add(position[row], position[col], through_q);
                damping.add(position[row], position[col], through_velocity);
            });
        for contact_idx in 0..self.n_contacts {
            let response = self.responses[contact_idx];
            if response.normal_force <= 0.0 {
                continue;
            }
            let map = &self.contact_maps[contact_idx];
            // Bᵀ J_d B and Bᵀ J_v B on the contact's columns.
            for &(row, input_x, input_y) in map.inputs() {
                let (through_displacement, through_velocity) =
                    through_jacobians([input_x, input_y], &response);
                for &(col, row_x, row_y) in map.rows() {
                    stiffness.add(
                        position[row],
                        position[col],
                        through_displacement[0] * row_x + through_displacement[1] * row_y,
                    );
                    damping.add(
                        position[row],
                        position[col],
                        through_velocity[0] * row_x + through_velocity[1] * row_y,
                    );
                }
            }
        }
        true
    }

    /// One term per contact on a `(q, q̇)` state: `P = Bᵀ` (mass form) or `M⁻¹Bᵀ`,
    /// `R = B`, `D` the contact law's `∂F/∂d`, `∂F/∂ḋ` (zero out of contact).
    fn rank_two_terms(&self) -> usize {
        if self.second_order().is_some() {
            self.n_contacts
        } else {
            0
        }
    }

    fn rank_two_maps(&self, term: usize) -> (&[(usize, f64, f64)], &[(usize, f64, f64)]) {
        let map = &self.contact_maps[term];
        (map.rows(), map.inputs())
    }

    fn rank_two_jacobians(&mut self, time: f64, state: &[f64], blocks: &mut [RankTwo]) {
        let (spin, _, _) = self.spin.evaluate(time);
        self.evaluate_contacts(state, spin);
        for (block, response) in blocks.iter_mut().zip(&self.responses) {
            *block = if response.normal_force > 0.0 {
                RankTwo {
                    displacement: response.jacobian_displacement,
                    velocity: response.jacobian_velocity,
                }
            } else {
                RankTwo::default()
            };
        }
    }

    fn n_events(&self) -> usize {
        self.n_contacts
    }

    /// `g_c = |d_c| − C_c`: positive in contact.
    fn events(&mut self, _time: f64, state: &[f64], values: &mut [f64]) {
        for contact_idx in 0..self.n_contacts {
            let kinematics = self.kinematics(contact_idx, state, 0.0);
            let [dx, dy] = kinematics.displacement;
            values[contact_idx] =
                (dx * dx + dy * dy).sqrt() - self.geometries[contact_idx].clearance;
        }
    }

    /// Contact onset resets the elastic-plastic bristle to `z = 0`.
    fn apply_event(
        &mut self,
        event_idx: usize,
        rising: bool,
        _time: f64,
        state: &mut [f64],
    ) -> bool {
        match self.bristle_index[event_idx] {
            Some(idx) if rising && state[idx] != 0.0 => {
                state[idx] = 0.0;
                true
            }
            _ => false,
        }
    }
}

/// What the free spin ([`crate::spin`]) reads from and sets on the lateral equations.
/// Nothing here is used on the prescribed-spin path.
impl EquationsOfMotion {
    /// Sets a constant spin `Ω` (rad/s) without any check: the free spin's state at the
    /// instant of a right-hand-side or Jacobian call.
    pub(crate) fn set_state_spin(&mut self, spin: f64) {
        self.spin = SpinProfile::Constant { spin };
    }

    /// Whether any unbalance is modelled.
    pub(crate) fn has_unbalance(&self) -> bool {
        !self.unbalance_terms.is_empty()
    }

    /// `Φ` of a reduction (`None`: full model).
    pub(crate) fn basis_matrix(&self) -> Option<&DMatrix<f64>> {
        self.basis.as_ref()
    }

    /// `M⁻¹ f_g` (generalised coordinates).
    pub(crate) fn gravity_acceleration(&self) -> &[f64] {
        &self.gravity_term
    }

    /// Contact `contact_idx`'s kinematics at `state` and spin `Ω` (rad/s).
    pub(crate) fn contact_kinematics(
        &self,
        contact_idx: usize,
        state: &[f64],
        spin: f64,
    ) -> ContactKinematics {
        self.kinematics(contact_idx, state, spin)
    }

    /// Contact `contact_idx`'s maps `B` and inputs `M⁻¹Bᵀ`.
    pub(crate) fn contact_map(&self, contact_idx: usize) -> &ContactMap {
        &self.contact_maps[contact_idx]
    }

    /// State index of contact `contact_idx`'s bristle, if any.
    pub(crate) fn bristle_state(&self, contact_idx: usize) -> Option<usize> {
        self.bristle_index[contact_idx]
    }

    /// Imposes the friction multiplier `φ` (`F_t = −μNφ`) of each set-valued Coulomb
    /// contact (the stick–slip integrator's mode: `±1` slipping, 0 sticking); ignored by
    /// every other law.
    pub(crate) fn set_coulomb_multipliers(&mut self, multipliers: &[f64]) {
        self.coulomb_multipliers.copy_from_slice(multipliers);
    }

    /// `values ← M⁻¹ values` in generalised coordinates for the banded mass form; the
    /// inverted form's contact inputs already hold `M⁻¹Bᵀ`, so there it does nothing.
    pub(crate) fn solve_mass_form(&mut self, values: &mut [f64]) {
        if let Some(mass_form) = self.mass_form.as_mut() {
            mass_form.solve(values);
        }
    }

    /// `out = M⁻¹ G q̇` (the spin derivative of the gyroscopic acceleration, negated).
    pub(crate) fn gyroscopic_acceleration(&self, velocity: &[f64], out: &mut [f64]) {
        self.linear.gyroscopic_product(velocity, out);
    }
}
