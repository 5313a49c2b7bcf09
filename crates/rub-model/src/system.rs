//! The rotor, the stator, the supports that couple them, and the contact
//! stations, assembled into one linear model in two forms:
//!
//! * [`ComplexForm`]: isotropic, coordinates `z = x + iy` and `ψ = β_y − iβ_x`
//!   (physics.md §1); dynamic stiffness `Z(ω, Ω) = K − ω²M + iωC + ωΩM_p`
//!   (physics.md §2.2). Used by modal analysis and the analytic solver.
//! * [`RealForm`]: `M q̈ + (C + ΩG) q̇ + K q = f` in real coordinates, four per
//!   shaft node `[x, y, β_x, β_y]`, for the time integrator. Anisotropic supports
//!   are allowed here only.
//!
//! Coordinates: the rotor's first, then the stator's. Contact maps give the lateral
//! displacement of the rotor station and of the stator station of each contact;
//! their difference is `d = z_r − z_s` of physics.md §1.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::body::{Body, DofKind, Support};
use crate::error::{require_positive, ModelError, Result};

/// A contact station: where the rotor can touch the stator.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactStation {
    /// Name used in output.
    pub name: String,
    /// Axial station on the rotor (m).
    pub rotor_station: f64,
    /// Axial station on the stator (m).
    pub stator_station: f64,
    /// Rotor radius at the contact `R` (m).
    pub radius: f64,
    /// Radial clearance `C` (m).
    pub clearance: f64,
    /// Coulomb friction coefficient `μ` (dimensionless, ≥ 0).
    pub friction_coefficient: f64,
}

impl ContactStation {
    /// `R/C`, the rolling ratio (whirl precesses at `−Ω R/C`).
    pub fn radius_to_clearance(&self) -> f64 {
        self.radius / self.clearance
    }
}

/// A support between a rotor station and a stator station (a bearing in its casing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// Rotor station (m).
    pub rotor_station: f64,
    /// Stator station (m).
    pub stator_station: f64,
    /// Stiffness and damping of the connection.
    pub support: Support,
}

/// The whole linear model.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    rotor: Body,
    stator: Body,
    couplings: Vec<Coupling>,
    contacts: Vec<ContactStation>,
}

/// Planar matrices of an assembled (sub)system, with its contact maps.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarAssembly {
    /// Name used in messages ("rotor", "stator", "system").
    pub name: String,
    /// Coordinate kinds, in order.
    pub dof_kinds: Vec<DofKind>,
    /// Mass matrix.
    pub mass: DMatrix<f64>,
    /// Polar-inertia matrix (non-zero on rotor rotations only).
    pub polar: DMatrix<f64>,
    /// Stiffness per plane (x, y).
    pub stiffness: [DMatrix<f64>; 2],
    /// Damping per plane (x, y).
    pub damping: [DMatrix<f64>; 2],
    /// Cross-plane stiffness `[K_xy, K_yx]` of cross-coupled supports (zero otherwise).
    pub cross_stiffness: [DMatrix<f64>; 2],
    /// Cross-plane damping `[C_xy, C_yx]`.
    pub cross_damping: [DMatrix<f64>; 2],
    /// `n_c × n`: lateral displacement of each contact's rotor station.
    pub rotor_contact_map: DMatrix<f64>,
    /// `n_c × n`: lateral displacement of each contact's stator station.
    pub stator_contact_map: DMatrix<f64>,
}

impl System {
    /// Builds the system; checks every station and contact geometry.
    pub fn new(
        rotor: Body,
        mut stator: Body,
        couplings: Vec<Coupling>,
        contacts: Vec<ContactStation>,
    ) -> Result<Self> {
        stator.clear_polar();
        for coupling in &couplings {
            coupling.support.validate()?;
            rotor.station_map(coupling.rotor_station)?;
            stator.station_map(coupling.stator_station)?;
        }
        for contact in &contacts {
            require_positive("radius", contact.radius)?;
            require_positive("clearance", contact.clearance)?;
            crate::error::require_non_negative(
                "friction_coefficient",
                contact.friction_coefficient,
            )?;
            rotor.station_map(contact.rotor_station)?;
            stator.station_map(contact.stator_station)?;
        }
        Ok(Self {
            rotor,
            stator,
            couplings,
            contacts,
        })
    }

    /// The system with its anisotropy scaled by `s` (a homotopy parameter): every
    /// body's planes and cross-plane terms as [`Body::with_anisotropy_scaled`], every
    /// coupling's x and y coefficients `k̄ ± s (k_x − k_y)/2`. `s = 0` is the isotropic
    /// average of [`PlanarAssembly::isotropic_average`] (the same matrices), `s = 1`
    /// the system itself. Coefficients are not re-validated: a blend of valid supports
    /// with `0 ≤ s ≤ 1` is valid.
    pub fn with_anisotropy_scaled(&self, s: f64) -> System {
        let blend = |x: f64, y: f64| {
            let mean = 0.5 * (x + y);
            (mean + s * (x - mean), mean + s * (y - mean))
        };
        let couplings = self
            .couplings
            .iter()
            .map(|c| {
                let (stiffness_x, stiffness_y) =
                    blend(c.support.stiffness_x, c.support.stiffness_y);
                let (damping_x, damping_y) = blend(c.support.damping_x, c.support.damping_y);
                Coupling {
                    support: Support {
                        stiffness_x,
                        stiffness_y,
                        damping_x,
                        damping_y,
                    },
                    ..*c
                }
            })
            .collect();
        System {
            rotor: self.rotor.with_anisotropy_scaled(s),
            stator: self.stator.with_anisotropy_scaled(s),
            couplings,
            contacts: self.contacts.clone(),
        }
    }

    /// The rotor.
    pub fn rotor(&self) -> &Body {
        &self.rotor
    }
    /// The stator.
    pub fn stator(&self) -> &Body {
        &self.stator
    }
    /// The contact stations.
    pub fn contacts(&self) -> &[ContactStation] {
        &self.contacts
    }
    /// The rotor–stator couplings.
    pub fn couplings(&self) -> &[Coupling] {
        &self.couplings
    }

    fn contact_maps(&self, body: &Body, rotor_side: bool) -> DMatrix<f64> {
        let mut map = DMatrix::zeros(self.contacts.len(), body.n_dofs());
        for (contact_idx, contact) in self.contacts.iter().enumerate() {
            let station = if rotor_side {
                contact.rotor_station
            } else {
                contact.stator_station
            };
            let row = body.station_map(station).expect("validated in System::new");
            map.row_mut(contact_idx).copy_from(&row.transpose());
        }
        map
    }

    /// Planar row of the coupled model giving the rotor's lateral displacement at
    /// `station` (m); an error if the station is not on the rotor.
    pub fn rotor_station_map(&self, station: f64) -> Result<DVector<f64>> {
        let rotor = self.rotor.station_map(station)?;
        let mut row = DVector::zeros(self.rotor.n_dofs() + self.stator.n_dofs());
        row.rows_mut(0, self.rotor.n_dofs()).copy_from(&rotor);
        Ok(row)
    }

    /// The rotor alone (free of the stator and of the couplings).
    pub fn rotor_alone(&self) -> PlanarAssembly {
        let n_c = self.contacts.len();
        PlanarAssembly::from_body(
            &self.rotor,
            self.contact_maps(&self.rotor, true),
            DMatrix::zeros(n_c, self.rotor.n_dofs()),
        )
    }

    /// The stator alone.
    pub fn stator_alone(&self) -> PlanarAssembly {
        let n_c = self.contacts.len();
        PlanarAssembly::from_body(
            &self.stator,
            DMatrix::zeros(n_c, self.stator.n_dofs()),
            self.contact_maps(&self.stator, false),
        )
    }

    /// Rotor and stator together, joined by the couplings, contacts open.
    pub fn coupled(&self) -> PlanarAssembly {
        let n_r = self.rotor.n_dofs();
        let n_s = self.stator.n_dofs();
        let n = n_r + n_s;
        let block = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
            let mut out = DMatrix::zeros(n, n);
            out.view_mut((0, 0), (n_r, n_r)).copy_from(a);
            out.view_mut((n_r, n_r), (n_s, n_s)).copy_from(b);
            out
        };
        let mut stiffness = [
            block(self.rotor.stiffness(0), self.stator.stiffness(0)),
            block(self.rotor.stiffness(1), self.stator.stiffness(1)),
        ];
        let mut damping = [
            block(self.rotor.damping(0), self.stator.damping(0)),
            block(self.rotor.damping(1), self.stator.damping(1)),
        ];
        let cross_stiffness = [
            block(
                self.rotor.cross_stiffness(0),
                self.stator.cross_stiffness(0),
            ),
            block(
                self.rotor.cross_stiffness(1),
                self.stator.cross_stiffness(1),
            ),
        ];
        let cross_damping = [
            block(self.rotor.cross_damping(0), self.stator.cross_damping(0)),
            block(self.rotor.cross_damping(1), self.stator.cross_damping(1)),
        ];
        for coupling in &self.couplings {
            let mut relative = DVector::zeros(n);
            relative.rows_mut(0, n_r).copy_from(
                &self
                    .rotor
                    .station_map(coupling.rotor_station)
                    .expect("validated"),
            );
            relative.rows_mut(n_r, n_s).copy_from(
                &(-self
                    .stator
                    .station_map(coupling.stator_station)
                    .expect("validated")),
            );
            let outer = &relative * relative.transpose();
            stiffness[0] += coupling.support.stiffness_x * &outer;
            stiffness[1] += coupling.support.stiffness_y * &outer;
            damping[0] += coupling.support.damping_x * &outer;
            damping[1] += coupling.support.damping_y * &outer;
        }
        let n_c = self.contacts.len();
        let mut rotor_contact_map = DMatrix::zeros(n_c, n);
        rotor_contact_map
            .view_mut((0, 0), (n_c, n_r))
            .copy_from(&self.contact_maps(&self.rotor, true));
        let mut stator_contact_map = DMatrix::zeros(n_c, n);
        stator_contact_map
            .view_mut((0, n_r), (n_c, n_s))
            .copy_from(&self.contact_maps(&self.stator, false));
        let mut dof_kinds = self.rotor.dof_kinds().to_vec();
        dof_kinds.extend_from_slice(self.stator.dof_kinds());
        PlanarAssembly {
            name: "system".into(),
            dof_kinds,
            mass: block(self.rotor.mass(), self.stator.mass()),
            polar: block(self.rotor.polar(), &DMatrix::zeros(n_s, n_s)),
            stiffness,
            damping,
            cross_stiffness,
            cross_damping,
            rotor_contact_map,
            stator_contact_map,
        }
    }
}

impl PlanarAssembly {
    fn from_body(
        body: &Body,
        rotor_contact_map: DMatrix<f64>,
        stator_contact_map: DMatrix<f64>,
    ) -> Self {
        Self {
            name: body.name().to_string(),
            dof_kinds: body.dof_kinds().to_vec(),
            mass: body.mass().clone(),
            polar: body.polar().clone(),
            stiffness: [body.stiffness(0).clone(), body.stiffness(1).clone()],
            damping: [body.damping(0).clone(), body.damping(1).clone()],
            cross_stiffness: [
                body.cross_stiffness(0).clone(),
                body.cross_stiffness(1).clone(),
            ],
            cross_damping: [body.cross_damping(0).clone(), body.cross_damping(1).clone()],
            rotor_contact_map,
            stator_contact_map,
        }
    }

    /// Number of planar coordinates.
    pub fn n_dofs(&self) -> usize {
        self.dof_kinds.len()
    }

    /// The isotropic average of an anisotropic assembly: each plane's stiffness and
    /// damping replaced by the mean of the two, `(K_x + K_y)/2`, and the cross-coupled
    /// terms dropped, with the relative mismatch it makes,
    /// `max(‖K_x − K_y‖, ‖K_xy‖, ‖K_yx‖) / ‖(K_x + K_y)/2‖` over stiffness and damping
    /// alike (largest entries; a matrix of zeros contributes 0). An isotropic assembly
    /// is returned unchanged with mismatch 0. A start for the integrators (the rolling
    /// orbit of this average), never a model of the anisotropic machine.
    pub fn isotropic_average(&self) -> (PlanarAssembly, f64) {
        let mut average = self.clone();
        let mut mismatch: f64 = 0.0;
        for (pair, cross) in [
            (&mut average.stiffness, &mut average.cross_stiffness),
            (&mut average.damping, &mut average.cross_damping),
        ] {
            let mean = (&pair[0] + &pair[1]) * 0.5;
            let scale = mean.abs().max();
            let difference = (&pair[0] - &pair[1])
                .abs()
                .max()
                .max(cross[0].abs().max())
                .max(cross[1].abs().max());
            if difference > 0.0 {
                mismatch = mismatch.max(if scale > 0.0 {
                    difference / scale
                } else {
                    f64::INFINITY
                });
            }
            pair[0] = mean.clone();
            pair[1] = mean;
            cross[0].fill(0.0);
            cross[1].fill(0.0);
        }
        (average, mismatch)
    }

    /// Rows `(r_x, r_y)` of the real form giving the x and y displacement `r · q` of a
    /// lateral map `planar_row · q` (planar coordinates, e.g. from
    /// [`System::rotor_station_map`]): the real-form image of one planar row.
    pub fn real_rows(&self, planar_row: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let n_real = 2 * self.n_dofs();
        let mut row_x = DVector::zeros(n_real);
        let mut row_y = DVector::zeros(n_real);
        for (dof, kind) in self.dof_kinds.iter().enumerate() {
            let coefficient = planar_row[dof];
            match kind {
                DofKind::Displacement => {
                    row_x[2 * dof] += coefficient;
                    row_y[2 * dof + 1] += coefficient;
                }
                // x–z plane reads β_y; y–z plane reads −β_x (see `real_form`).
                DofKind::Rotation => {
                    row_x[2 * dof + 1] += coefficient;
                    row_y[2 * dof] -= coefficient;
                }
            }
        }
        (row_x, row_y)
    }

    /// The complex isotropic form; an error if x and y differ.
    pub fn complex_form(&self) -> Result<ComplexForm> {
        for (what, pair) in [("stiffness", &self.stiffness), ("damping", &self.damping)] {
            let scale = pair[0].abs().max().max(pair[1].abs().max());
            if (&pair[0] - &pair[1]).abs().max() > 1e-12 * scale {
                return Err(ModelError::Anisotropic {
                    body: self.name.clone(),
                    what: what.into(),
                });
            }
        }
        for (what, pair) in [
            ("cross-coupled stiffness", &self.cross_stiffness),
            ("cross-coupled damping", &self.cross_damping),
        ] {
            if pair.iter().any(|matrix| matrix.iter().any(|v| *v != 0.0)) {
                return Err(ModelError::Anisotropic {
                    body: self.name.clone(),
                    what: what.into(),
                });
            }
        }
        Ok(ComplexForm {
            name: self.name.clone(),
            mass: self.mass.clone(),
            damping: self.damping[0].clone(),
            stiffness: self.stiffness[0].clone(),
            polar: self.polar.clone(),
            rotor_contact_map: self.rotor_contact_map.clone(),
            stator_contact_map: self.stator_contact_map.clone(),
        })
    }

    /// The real form, four real coordinates per (displacement, rotation) pair:
    /// planar coordinate `p` becomes real `2p` and `2p + 1`, i.e. `(x, y)` for a
    /// displacement and `(β_x, β_y)` for a rotation.
    pub fn real_form(&self) -> RealForm {
        let n = self.n_dofs();
        let n_real = 2 * n;
        // a_plane = T_plane q: plane 0 (x–z) reads (x, β_y), plane 1 (y–z) reads (y, −β_x).
        let mut t_x = DMatrix::zeros(n, n_real);
        let mut t_y = DMatrix::zeros(n, n_real);
        let mut pairs = Vec::with_capacity(n);
        for (dof, kind) in self.dof_kinds.iter().enumerate() {
            match kind {
                DofKind::Displacement => {
                    t_x[(dof, 2 * dof)] = 1.0;
                    t_y[(dof, 2 * dof + 1)] = 1.0;
                    pairs.push(CoordinatePair {
                        x_plane: 2 * dof,
                        y_plane: 2 * dof + 1,
                        y_sign: 1.0,
                    });
                }
                DofKind::Rotation => {
                    t_x[(dof, 2 * dof + 1)] = 1.0;
                    t_y[(dof, 2 * dof)] = -1.0;
                    pairs.push(CoordinatePair {
                        x_plane: 2 * dof + 1,
                        y_plane: 2 * dof,
                        y_sign: -1.0,
                    });
                }
            }
        }
        let both = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
            t_x.transpose() * a * &t_x + t_y.transpose() * b * &t_y
        };
        // Cross-plane terms: x-plane rows read the y plane (K_xy) and the reverse.
        let cross = |xy: &DMatrix<f64>, yx: &DMatrix<f64>| {
            t_x.transpose() * xy * &t_y + t_y.transpose() * yx * &t_x
        };
        // G = T_xᵀ M_p T_y − T_yᵀ M_p T_x (skew): the x–z plane feels +Ω M_p ȧ_y and the
        // y–z plane −Ω M_p ȧ_x, which is −iΩ M_p q̇ in the complex form.
        let gyroscopic =
            t_x.transpose() * &self.polar * &t_y - t_y.transpose() * &self.polar * &t_x;
        RealForm {
            name: self.name.clone(),
            mass: both(&self.mass, &self.mass),
            damping: both(&self.damping[0], &self.damping[1])
                + cross(&self.cross_damping[0], &self.cross_damping[1]),
            stiffness: both(&self.stiffness[0], &self.stiffness[1])
                + cross(&self.cross_stiffness[0], &self.cross_stiffness[1]),
            gyroscopic,
            rotor_contact_x: &self.rotor_contact_map * &t_x,
            rotor_contact_y: &self.rotor_contact_map * &t_y,
            stator_contact_x: &self.stator_contact_map * &t_x,
            stator_contact_y: &self.stator_contact_map * &t_y,
            pairs,
        }
    }
}

/// Where the two plane components of one complex coordinate sit in a real vector:
/// complex value `= q[x_plane] + i · y_sign · q[y_plane]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatePair {
    /// Index of the x–z plane component (`x` or `β_y`).
    pub x_plane: usize,
    /// Index of the y–z plane component (`y` or `β_x`).
    pub y_plane: usize,
    /// `+1` for `y`, `−1` for `β_x` (since `ψ = β_y − iβ_x`).
    pub y_sign: f64,
}

/// Complex isotropic form of a (sub)system (physics.md §2.2).
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexForm {
    /// Name used in messages.
    pub name: String,
    /// `M`.
    pub mass: DMatrix<f64>,
    /// `C`.
    pub damping: DMatrix<f64>,
    /// `K`.
    pub stiffness: DMatrix<f64>,
    /// `M_p`: the gyroscopic term is `−iΩ M_p q̇`.
    pub polar: DMatrix<f64>,
    /// `n_c × n` lateral displacement of the rotor station of each contact.
    pub rotor_contact_map: DMatrix<f64>,
    /// `n_c × n` lateral displacement of the stator station of each contact.
    pub stator_contact_map: DMatrix<f64>,
}

impl ComplexForm {
    /// Number of complex coordinates.
    pub fn n_dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// `B`: relative displacement `d = B q` at the contacts (rotor minus stator).
    pub fn relative_contact_map(&self) -> DMatrix<f64> {
        &self.rotor_contact_map - &self.stator_contact_map
    }

    /// Dynamic stiffness `Z(ω, Ω) = K − ω²M + iωC + ωΩ M_p` for `q ∝ e^{iωt}`,
    /// `ω` the signed precession (rad/s) and `Ω` the spin (rad/s).
    pub fn dynamic_stiffness(&self, precession: f64, spin: f64) -> DMatrix<Complex64> {
        let n = self.n_dofs();
        DMatrix::from_fn(n, n, |row, col| {
            Complex64::new(
                self.stiffness[(row, col)] - precession * precession * self.mass[(row, col)]
                    + precession * spin * self.polar[(row, col)],
                precession * self.damping[(row, col)],
            )
        })
    }

    /// The form with `constraint · q = 0` imposed exactly through a null-space basis.
    pub fn constrained(&self, constraint: &DMatrix<f64>, name: &str) -> ComplexForm {
        let basis = null_space(constraint);
        let project = |a: &DMatrix<f64>| basis.transpose() * a * &basis;
        ComplexForm {
            name: name.to_string(),
            mass: project(&self.mass),
            damping: project(&self.damping),
            stiffness: project(&self.stiffness),
            polar: project(&self.polar),
            rotor_contact_map: &self.rotor_contact_map * &basis,
            stator_contact_map: &self.stator_contact_map * &basis,
        }
    }

    /// Rotor and stator locked together at every contact station (`d = 0`).
    pub fn pinned(&self) -> ComplexForm {
        self.constrained(&self.relative_contact_map(), "pinned system")
    }
}

/// Real form `M q̈ + (C + ΩG) q̇ + K q = f`.
#[derive(Debug, Clone, PartialEq)]
pub struct RealForm {
    /// Name used in messages.
    pub name: String,
    /// `M` (symmetric).
    pub mass: DMatrix<f64>,
    /// `C`.
    pub damping: DMatrix<f64>,
    /// `K`.
    pub stiffness: DMatrix<f64>,
    /// `G` (skew-symmetric), multiplied by the spin `Ω` (rad/s).
    pub gyroscopic: DMatrix<f64>,
    /// `n_c × N`: x displacement of each contact's rotor station.
    pub rotor_contact_x: DMatrix<f64>,
    /// `n_c × N`: y displacement of each contact's rotor station.
    pub rotor_contact_y: DMatrix<f64>,
    /// `n_c × N`: x displacement of each contact's stator station.
    pub stator_contact_x: DMatrix<f64>,
    /// `n_c × N`: y displacement of each contact's stator station.
    pub stator_contact_y: DMatrix<f64>,
    /// Physical coordinate pairs (empty after a change of basis).
    pub pairs: Vec<CoordinatePair>,
}

impl RealForm {
    /// Number of real coordinates.
    pub fn n_dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// `2n_c × N` relative displacement map: rows `[x_1 … x_nc, y_1 … y_nc]`.
    pub fn relative_contact_map(&self) -> DMatrix<f64> {
        let n_c = self.rotor_contact_x.nrows();
        let mut map = DMatrix::zeros(2 * n_c, self.n_dofs());
        map.rows_mut(0, n_c)
            .copy_from(&(&self.rotor_contact_x - &self.stator_contact_x));
        map.rows_mut(n_c, n_c)
            .copy_from(&(&self.rotor_contact_y - &self.stator_contact_y));
        map
    }

    /// The form in a new basis `q = Φ η` (rows and columns projected).
    pub fn in_basis(&self, basis: &DMatrix<f64>, name: &str) -> RealForm {
        let project = |a: &DMatrix<f64>| basis.transpose() * a * basis;
        RealForm {
            name: name.to_string(),
            mass: project(&self.mass),
            damping: project(&self.damping),
            stiffness: project(&self.stiffness),
            gyroscopic: project(&self.gyroscopic),
            rotor_contact_x: &self.rotor_contact_x * basis,
            rotor_contact_y: &self.rotor_contact_y * basis,
            stator_contact_x: &self.stator_contact_x * basis,
            stator_contact_y: &self.stator_contact_y * basis,
            pairs: Vec::new(),
        }
    }

    /// Physical displacement and velocity of the circular motion `q e^{iωt}` at `t = 0`,
    /// from complex coordinates `q` in the planar order (`z` or `ψ` per pair):
    /// `q[x_plane] = Re`, `q[y_plane] = y_sign · Im`, velocity from `iω q` (rad/s).
    /// Needs the physical pairs (`pairs` non-empty).
    pub fn physical_state(
        &self,
        coordinates: &[Complex64],
        precession: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut displacement = vec![0.0; self.n_dofs()];
        let mut velocity = vec![0.0; self.n_dofs()];
        for (pair, value) in self.pairs.iter().zip(coordinates) {
            let rate = Complex64::new(0.0, precession) * value;
            displacement[pair.x_plane] = value.re;
            displacement[pair.y_plane] = pair.y_sign * value.im;
            velocity[pair.x_plane] = rate.re;
            velocity[pair.y_plane] = pair.y_sign * rate.im;
        }
        (displacement, velocity)
    }

    /// The minimum-norm displacement with relative contact displacement `d_j` along +x
    /// equal to `relative_x[j]` (m) at every contact; `None` if the contact maps are
    /// linearly dependent. A start "at rest, displaced" that needs no isotropy.
    ///
    /// With a reduction basis `Φ` (columns over these coordinates) the displacement is
    /// `Φ η` with `η` of minimum norm, so it lies in the reduced space and the reduced
    /// model starts exactly at the requested contact displacements (a physical
    /// minimum-norm shape projected onto `Φ` would lose most of its amplitude).
    pub fn rest_displacement(
        &self,
        relative_x: &[f64],
        basis: Option<&DMatrix<f64>>,
    ) -> Option<Vec<f64>> {
        let physical_map = &self.rotor_contact_x - &self.stator_contact_x;
        if physical_map.nrows() == 0 || relative_x.iter().all(|v| *v == 0.0) {
            return Some(vec![0.0; self.n_dofs()]);
        }
        let map = match basis {
            None => physical_map,
            Some(phi) => &physical_map * phi,
        };
        let gram = &map * map.transpose();
        let target = DVector::from_column_slice(relative_x);
        let multipliers = gram.lu().solve(&target)?;
        let coordinates = map.transpose() * multipliers;
        Some(match basis {
            None => coordinates.as_slice().to_vec(),
            Some(phi) => (phi * coordinates).as_slice().to_vec(),
        })
    }

    /// Rotor and stator locked together at every contact station, in x and y.
    pub fn pinned(&self) -> RealForm {
        self.in_basis(&null_space(&self.relative_contact_map()), "pinned system")
    }
}

/// Orthonormal basis (columns) of the null space of `a` (`m × n`, `m < n`), from the
/// eigenvectors of `aᵀa` whose eigenvalues are below `1e-12 × max`.
pub fn null_space(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.ncols();
    if a.nrows() == 0 {
        return DMatrix::identity(n, n);
    }
    let gram = a.transpose() * a;
    let eigen = gram.symmetric_eigen();
    let largest = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |acc, v| acc.max(v.abs()));
    let keep: Vec<usize> = (0..n)
        .filter(|&idx| eigen.eigenvalues[idx].abs() <= 1e-12 * largest.max(f64::MIN_POSITIVE))
        .collect();
    DMatrix::from_fn(n, keep.len(), |row, col| {
        eigen.eigenvectors[(row, keep[col])]
    })
}
