//! Circular whirl and whip of the compliant contact model as equilibria of the
//! equations of motion in the frame rotating at the precession `ω`.
//!
//! The integrator's state is `y = [q, q̇, z]` (real coordinates of `rub_model::RealForm`,
//! bristle states `z`) with `ẏ = f(y; Ω)` ([`rub_dynamics::EquationsOfMotion`]). For an
//! isotropic model with no gravity and no unbalance, `f` commutes with the rotation `R(θ)`
//! that turns every complex coordinate `q[x] + i·s·q[y]` (physics.md §1, `s = y_sign`) by
//! `e^{iθ}` in both `q` and `q̇` and leaves `z` alone. A circular orbit `y(t) = R(ωt) y₀`
//! therefore solves `ẏ = f(y)` iff
//!
//! ```text
//! f(y₀; Ω) − ω J y₀ = 0,       J = dR/dθ at θ = 0   (J[x][y] = −s, J[y][x] = +s per pair)
//! ```
//!
//! which is `dim` equations in `dim + 1` unknowns `(y₀, ω)`; the phase condition
//! `Im d₁ = By₁ q = 0` (contact 1 along +x, physics.md §2.2's `φ₁ = 0`) removes the
//! rotational freedom. In a steady circular orbit the penetration rate is zero, so the
//! normal damping does not enter the solution (it does enter its stability).
//!
//! The residual and its Jacobian call the integrator's own right-hand side and analytic
//! Jacobian: there is no second contact or friction law here. `∂/∂Ω` (spin enters through
//! the gyroscopic term, the slip `ΩR` and a `v_ε` that scales with `Ω`) is a central
//! difference of the same right-hand side.
//!
//! Units SI; `ω` signed (forward > 0), `Ω` the spin (rad/s).

use nalgebra::DMatrix;
use rub_dynamics::{
    relative_slip_scale, ContactLaw, ContactState, EquationsOfMotion, ModelOptions, OdeSystem,
    Reduction, SpinProfile,
};
use rub_model::system::CoordinatePair;
use rub_model::System;

use crate::contact_rows::relative_displacement;
use crate::continuation::{Jacobians, Problem};
use crate::error::{Result, SteadyError};

/// How the friction regularisation speed `v_ε` follows the spin (the config's
/// `slip_scale_m_per_s` or `slip_scale_relative`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlipScaling {
    /// `v_ε` as given in the contact laws, at every spin.
    Fixed,
    /// `v_ε = fraction × |Ω| R_j` at each spin and contact.
    RelativeToSpin {
        /// The fraction (dimensionless, > 0).
        fraction: f64,
    },
}

/// Relative central-difference step of `∂f/∂Ω`: the right-hand side is smooth in `Ω`
/// (polynomial in the gyroscopic term, `tanh` in the slip), so the truncation error
/// `h²f'''` and the rounding `ε f/h` balance near `h ~ ε^{1/3} ≈ 6e-6`.
const SPIN_DIFFERENCE_STEP: f64 = 6e-6;

/// The contact laws `base` (one per contact, rotor radii `radii` in m) at spin `Ω`
/// (rad/s): unchanged for [`SlipScaling::Fixed`], with `v_ε = fraction × |Ω| R_j` for
/// [`SlipScaling::RelativeToSpin`].
pub(crate) fn laws_at_spin(
    base: &[ContactLaw],
    radii: &[f64],
    slip: SlipScaling,
    spin: f64,
) -> Result<Vec<ContactLaw>> {
    base.iter()
        .zip(radii)
        .map(|(law, radius)| {
            let SlipScaling::RelativeToSpin { fraction } = slip else {
                return Ok(*law);
            };
            let slip_scale = relative_slip_scale(fraction, spin, *radius);
            let friction = law.friction().with_slip_scale(slip_scale);
            Ok(ContactLaw::new(*law.normal(), friction)?)
        })
        .collect()
}

/// The rotating-frame equations of one isotropic rotor–stator model.
#[derive(Debug, Clone)]
pub struct SteadyModel {
    equations: EquationsOfMotion,
    base_laws: Vec<ContactLaw>,
    laws: Vec<ContactLaw>,
    slip: SlipScaling,
    radii: Vec<f64>,
    clearances: Vec<f64>,
    friction_coefficients: Vec<f64>,
    n: usize,
    dim: usize,
    pairs: Vec<CoordinatePair>,
    /// `n_c × n` maps of the relative contact displacement, x and y.
    relative_x: DMatrix<f64>,
    relative_y: DMatrix<f64>,
    spin: f64,
    rates: Vec<f64>,
    rates_shifted: Vec<f64>,
    jacobian: Vec<f64>,
    contact_states: Vec<ContactState>,
}

impl SteadyModel {
    /// The rotating-frame equations of `system` with one contact law per contact (laws
    /// as the integrator takes them; `slip` says how their `v_ε` follows `Ω`). Full real
    /// coordinates, no gravity, no unbalance (either breaks the rotational symmetry).
    pub fn new(system: &System, laws: Vec<ContactLaw>, slip: SlipScaling) -> Result<Self> {
        let coupled = system.coupled();
        coupled
            .complex_form()
            .map_err(|error| SteadyError::Anisotropic(error.to_string()))?;
        if laws.iter().any(|law| law.friction().is_set_valued()) {
            return Err(rub_dynamics::DynamicsError::SetValuedFriction {
                what: "the regularised steady-solution model".into(),
                rule:
                    "has no smooth right-hand side to continue: use a regularised friction law here"
                        .into(),
            }
            .into());
        }
        if let SlipScaling::RelativeToSpin { fraction } = slip {
            if !(fraction.is_finite() && fraction > 0.0) {
                return Err(SteadyError::OutOfRange {
                    name: "slip scale fraction".into(),
                    value: fraction,
                    requirement: "must be finite and > 0".into(),
                });
            }
        }
        let real = coupled.real_form();
        let equations = EquationsOfMotion::new(
            system,
            &ModelOptions {
                contact_laws: laws.clone(),
                unbalances: Vec::new(),
                gravity: [0.0, 0.0],
                spin: SpinProfile::Constant { spin: 0.0 },
                reduction: Reduction::Full,
            },
        )?;
        let n = equations.n_coordinates();
        let dim = equations.state_dimension();
        let contacts = system.contacts();
        let mut model = Self {
            base_laws: laws.clone(),
            laws,
            slip,
            radii: contacts.iter().map(|c| c.radius).collect(),
            clearances: contacts.iter().map(|c| c.clearance).collect(),
            friction_coefficients: contacts.iter().map(|c| c.friction_coefficient).collect(),
            n,
            dim,
            pairs: real.pairs.clone(),
            relative_x: &real.rotor_contact_x - &real.stator_contact_x,
            relative_y: &real.rotor_contact_y - &real.stator_contact_y,
            spin: f64::NAN,
            rates: vec![0.0; dim],
            rates_shifted: vec![0.0; dim],
            jacobian: vec![0.0; dim * dim],
            contact_states: vec![ContactState::default(); contacts.len()],
            equations,
        };
        model.set_spin(0.0)?;
        Ok(model)
    }

    /// Number of real coordinates `n`.
    pub fn n_coordinates(&self) -> usize {
        self.n
    }

    /// Length of the integrator's state `[q, q̇, z]`.
    pub fn state_dimension(&self) -> usize {
        self.dim
    }

    /// Number of contacts.
    pub fn n_contacts(&self) -> usize {
        self.radii.len()
    }

    /// Clearance `C_j` (m) of each contact.
    pub fn clearances(&self) -> &[f64] {
        &self.clearances
    }

    /// Rotor radius `R_j` (m) of each contact.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Coulomb coefficient `μ_j` of each contact.
    pub fn friction_coefficients(&self) -> &[f64] {
        &self.friction_coefficients
    }

    /// The coordinate pairs (complex value `q[x] + i·y_sign·q[y]`).
    pub fn pairs(&self) -> &[CoordinatePair] {
        &self.pairs
    }

    /// The contact laws at spin `Ω` (rad/s).
    pub fn laws_at(&self, spin: f64) -> Result<Vec<ContactLaw>> {
        laws_at_spin(&self.base_laws, &self.radii, self.slip, spin)
    }

    /// The integrator's equations at spin `Ω` (constant spin profile, the laws of that spin).
    pub fn equations_at(&mut self, spin: f64) -> Result<EquationsOfMotion> {
        self.set_spin(spin)?;
        Ok(self.equations.clone())
    }

    fn set_spin(&mut self, spin: f64) -> Result<()> {
        if spin.to_bits() != self.spin.to_bits() {
            self.laws = self.laws_at(spin)?;
            self.equations.set_operating_point(spin, &self.laws)?;
            self.spin = spin;
        }
        Ok(())
    }

    /// `out = J y`: the generator of the rotation on the state (see the module doc).
    pub fn apply_generator(&self, state: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for offset in [0, self.n] {
            for pair in &self.pairs {
                let (x, y) = (offset + pair.x_plane, offset + pair.y_plane);
                out[x] = -pair.y_sign * state[y];
                out[y] = pair.y_sign * state[x];
            }
        }
    }

    /// The state rotated by `θ` (rad): `R(θ) y`.
    pub fn rotate(&self, state: &[f64], angle: f64) -> Vec<f64> {
        let (sin, cos) = angle.sin_cos();
        let mut out = state.to_vec();
        for offset in [0, self.n] {
            for pair in &self.pairs {
                let (x, y) = (offset + pair.x_plane, offset + pair.y_plane);
                let re = state[x];
                let im = pair.y_sign * state[y];
                out[x] = cos * re - sin * im;
                out[y] = pair.y_sign * (sin * re + cos * im);
            }
        }
        out
    }

    /// Relative displacement `d_j = (x, y)` (m) of contact `j` from coordinates `q`.
    pub fn contact_displacement(&self, contact: usize, coordinates: &[f64]) -> [f64; 2] {
        relative_displacement(&self.relative_x, &self.relative_y, contact, coordinates)
    }

    /// `(x, y)` rows of contact `j`'s relative displacement map (length `n` each).
    pub fn contact_rows(&self, contact: usize) -> (Vec<f64>, Vec<f64>) {
        (
            self.relative_x.row(contact).iter().copied().collect(),
            self.relative_y.row(contact).iter().copied().collect(),
        )
    }

    /// The `n_c × n` maps of the relative contact displacement `(x, y)`.
    pub(crate) fn relative_maps(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        (&self.relative_x, &self.relative_y)
    }

    /// The integrator's contact states (force law outputs) at `state` and spin `Ω`.
    pub fn contact_states(&mut self, state: &[f64], spin: f64) -> Result<Vec<ContactState>> {
        self.set_spin(spin)?;
        let mut states = std::mem::take(&mut self.contact_states);
        self.equations.contact_states(0.0, state, &mut states);
        let out = states.clone();
        self.contact_states = states;
        Ok(out)
    }

    /// The friction laws' `v_ε` (m/s) per contact at spin `Ω` (`None` for the bristle law).
    pub fn slip_scales(&self, spin: f64) -> Result<Vec<Option<f64>>> {
        Ok(self
            .laws_at(spin)?
            .iter()
            .map(|law| law.friction().slip_scale())
            .collect())
    }

    /// The rotating-frame Jacobian `∂f/∂y − ωJ` (`dim × dim`) at state `y`, precession
    /// `ω` (rad/s) and spin `Ω` (rad/s): the linearisation whose eigenvalues decide the
    /// stability of a steady solution (physics.md §1 sign convention, rotating frame).
    pub fn rotating_jacobian(
        &mut self,
        state: &[f64],
        precession: f64,
        spin: f64,
    ) -> Result<DMatrix<f64>> {
        self.set_spin(spin)?;
        let dim = self.dim;
        self.equations.jacobian(0.0, state, &mut self.jacobian);
        let mut out = DMatrix::from_row_slice(dim, dim, &self.jacobian);
        for offset in [0, self.n] {
            for pair in &self.pairs {
                let (x, y) = (offset + pair.x_plane, offset + pair.y_plane);
                out[(x, y)] += precession * pair.y_sign;
                out[(y, x)] -= precession * pair.y_sign;
            }
        }
        Ok(out)
    }

    /// The integrator's right-hand side `f(y; Ω)` (for tests and checks).
    pub fn rhs(&mut self, state: &[f64], spin: f64) -> Result<Vec<f64>> {
        self.set_spin(spin)?;
        let mut out = vec![0.0; self.dim];
        self.equations.rhs(0.0, state, &mut out);
        Ok(out)
    }

    /// Scale (m) of displacements: the least clearance.
    pub fn length_scale(&self) -> f64 {
        self.clearances.iter().fold(f64::INFINITY, |a, b| a.min(*b))
    }

    fn residual_into(&mut self, unknowns: &[f64], spin: f64, out: &mut [f64]) -> Result<()> {
        self.set_spin(spin)?;
        let dim = self.dim;
        let (state, precession) = (&unknowns[..dim], unknowns[dim]);
        self.equations.rhs(0.0, state, &mut self.rates);
        let mut rotated = std::mem::take(&mut self.rates_shifted);
        self.apply_generator(state, &mut rotated);
        for idx in 0..dim {
            out[idx] = self.rates[idx] - precession * rotated[idx];
        }
        self.rates_shifted = rotated;
        out[dim] = self.contact_displacement(0, &state[..self.n])[1];
        Ok(())
    }
}

impl Problem for SteadyModel {
    type Error = SteadyError;

    /// Unknowns `[y₀ (dim), ω]`.
    fn size(&self) -> usize {
        self.dim + 1
    }

    fn residual(&mut self, unknowns: &[f64], spin: f64, out: &mut [f64]) -> Result<()> {
        self.residual_into(unknowns, spin, out)
    }

    fn jacobian(&mut self, unknowns: &[f64], spin: f64, out: &mut Jacobians) -> Result<()> {
        let (by_unknowns, by_parameter) = (&mut out.by_unknowns, &mut out.by_parameter);
        let dim = self.dim;
        let (state, precession) = (&unknowns[..dim], unknowns[dim]);
        let rotating = self.rotating_jacobian(state, precession, spin)?;
        by_unknowns.fill(0.0);
        by_unknowns
            .view_mut((0, 0), (dim, dim))
            .copy_from(&rotating);
        let mut rotated = vec![0.0; dim];
        self.apply_generator(state, &mut rotated);
        for idx in 0..dim {
            by_unknowns[(idx, dim)] = -rotated[idx];
        }
        for col in 0..self.n {
            by_unknowns[(dim, col)] = self.relative_y[(0, col)];
        }
        let step = SPIN_DIFFERENCE_STEP * spin.abs().max(1e-300);
        let mut plus = vec![0.0; dim + 1];
        let mut minus = vec![0.0; dim + 1];
        self.residual_into(unknowns, spin + step, &mut plus)?;
        self.residual_into(unknowns, spin - step, &mut minus)?;
        for idx in 0..=dim {
            by_parameter[idx] = (plus[idx] - minus[idx]) / (2.0 * step);
        }
        self.set_spin(spin)?;
        Ok(())
    }
}
