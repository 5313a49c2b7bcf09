//! One body (the rotor or the stator) as planar matrices: a point mass, a rigid
//! body, or a beam-element shaft with disks, plus its supports to ground.
//!
//! Coordinates are planar (`w` or `θ` per degree of freedom, see [`crate::element`]);
//! supports may differ between the x and y planes, so stiffness and damping are
//! stored per plane, and a cross-coupled support (a seal or fluid-film bearing whose x
//! force depends on y) adds the cross-plane matrices `K_xy`, `K_yx`, `C_xy`, `C_yx`.
//! This module knows nothing of the other body or of contacts.

use nalgebra::{DMatrix, DVector};

use crate::element::{BeamElement, Disk, PlanarElementMatrices, RigidBody};
use crate::error::{require_finite, require_non_negative, require_positive, ModelError, Result};

/// What a planar coordinate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofKind {
    /// Lateral displacement `w` (m): `x` in the x–z plane, `y` in the y–z plane.
    Displacement,
    /// Rotation `θ = dw/ds` (rad): `β_y` in the x–z plane, `−β_x` in the y–z plane.
    Rotation,
}

/// Stiffness and damping of a support, per plane (isotropic when x equals y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Stiffness in x (N/m).
    pub stiffness_x: f64,
    /// Stiffness in y (N/m).
    pub stiffness_y: f64,
    /// Damping in x (N·s/m).
    pub damping_x: f64,
    /// Damping in y (N·s/m).
    pub damping_y: f64,
}

/// Cross-coupled coefficients of a support: the force on the x plane from the y
/// displacement and velocity and the reverse, `f_x = −(k_xy y + c_xy ẏ)`,
/// `f_y = −(k_yx x + c_yx ẋ)` beside the direct terms of [`Support`]. Any sign is
/// allowed (a seal's cross-coupled stiffness is what destabilises a rotor).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CrossCoupling {
    /// `k_xy` (N/m): x force per unit y displacement.
    pub stiffness_xy: f64,
    /// `k_yx` (N/m): y force per unit x displacement.
    pub stiffness_yx: f64,
    /// `c_xy` (N·s/m): x force per unit y velocity.
    pub damping_xy: f64,
    /// `c_yx` (N·s/m): y force per unit x velocity.
    pub damping_yx: f64,
}

impl CrossCoupling {
    /// Checks every coefficient is finite.
    pub fn validate(&self) -> Result<()> {
        require_finite("support stiffness_xy", self.stiffness_xy)?;
        require_finite("support stiffness_yx", self.stiffness_yx)?;
        require_finite("support damping_xy", self.damping_xy)?;
        require_finite("support damping_yx", self.damping_yx)
    }

    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.stiffness_xy == 0.0
            && self.stiffness_yx == 0.0
            && self.damping_xy == 0.0
            && self.damping_yx == 0.0
    }
}

impl Support {
    /// An isotropic support.
    pub fn isotropic(stiffness: f64, damping: f64) -> Self {
        Self {
            stiffness_x: stiffness,
            stiffness_y: stiffness,
            damping_x: damping,
            damping_y: damping,
        }
    }

    /// Checks every coefficient is finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        require_non_negative("support stiffness_x", self.stiffness_x)?;
        require_non_negative("support stiffness_y", self.stiffness_y)?;
        require_non_negative("support damping_x", self.damping_x)?;
        require_non_negative("support damping_y", self.damping_y)
    }
}

/// A uniform shaft segment, meshed into `elements` equal beam elements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftSegment {
    /// The element template (its `length` is the whole segment's length).
    pub element: BeamElement,
    /// Number of equal elements (≥ 1).
    pub elements: usize,
}

/// The shape of a body: what its coordinates are.
#[derive(Debug, Clone, PartialEq)]
enum Shape {
    PointMass,
    Rigid,
    Shaft { node_stations: Vec<f64> },
}

/// One body as planar matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    name: String,
    shape: Shape,
    dof_kinds: Vec<DofKind>,
    mass: DMatrix<f64>,
    polar: DMatrix<f64>,
    stiffness: [DMatrix<f64>; 2],
    damping: [DMatrix<f64>; 2],
    /// Cross-plane stiffness `[K_xy, K_yx]` (x-plane rows, y-plane columns, and the
    /// reverse), zero unless a cross-coupled support was added.
    cross_stiffness: [DMatrix<f64>; 2],
    /// Cross-plane damping `[C_xy, C_yx]`.
    cross_damping: [DMatrix<f64>; 2],
    /// Moment of inertia about the spin axis (kg·m²), see [`Body::spin_inertia`].
    spin_inertia: f64,
}

/// Tolerance for matching a station to a shaft node (m): node stations are sums
/// of user lengths, so allow a few ulps of the shaft's length scale.
const STATION_TOLERANCE: f64 = 1e-9;

impl Body {
    fn with_dofs(name: &str, shape: Shape, dof_kinds: Vec<DofKind>) -> Self {
        let n = dof_kinds.len();
        Self {
            name: name.to_string(),
            shape,
            dof_kinds,
            mass: DMatrix::zeros(n, n),
            polar: DMatrix::zeros(n, n),
            stiffness: [DMatrix::zeros(n, n), DMatrix::zeros(n, n)],
            damping: [DMatrix::zeros(n, n), DMatrix::zeros(n, n)],
            cross_stiffness: [DMatrix::zeros(n, n), DMatrix::zeros(n, n)],
            cross_damping: [DMatrix::zeros(n, n), DMatrix::zeros(n, n)],
            spin_inertia: 0.0,
        }
    }

    /// A particle with lateral freedom only (the Jeffcott rotor, or a particle stator).
    pub fn point_mass(name: &str, mass: f64) -> Result<Self> {
        require_positive("mass", mass)?;
        let mut body = Self::with_dofs(name, Shape::PointMass, vec![DofKind::Displacement]);
        body.mass[(0, 0)] = mass;
        Ok(body)
    }

    /// A rigid body with coordinates `[w, θ]` at station 0 (physics.md §2.2).
    pub fn rigid(name: &str, rigid: RigidBody) -> Result<Self> {
        require_positive("mass", rigid.mass)?;
        require_positive("transverse_inertia", rigid.transverse_inertia)?;
        require_non_negative("polar_inertia", rigid.polar_inertia)?;
        require_finite("cg_station", rigid.cg_station)?;
        let mut body = Self::with_dofs(
            name,
            Shape::Rigid,
            vec![DofKind::Displacement, DofKind::Rotation],
        );
        body.mass.copy_from(&rigid.mass_matrix());
        body.polar.copy_from(&rigid.polar_matrix());
        body.spin_inertia = rigid.polar_inertia;
        Ok(body)
    }

    /// A beam-element shaft starting at `start_station` (m), segments end to end.
    pub fn shaft(name: &str, start_station: f64, segments: &[ShaftSegment]) -> Result<Self> {
        require_finite("start_station", start_station)?;
        if segments.is_empty() {
            return Err(ModelError::OutOfRange {
                name: "segments".into(),
                value: 0.0,
                requirement: "a shaft needs at least one segment".into(),
            });
        }
        let mut node_stations = vec![start_station];
        let mut elements = Vec::new();
        for segment in segments {
            validate_element(&segment.element)?;
            if segment.elements == 0 {
                return Err(ModelError::OutOfRange {
                    name: "elements".into(),
                    value: 0.0,
                    requirement: "must be >= 1".into(),
                });
            }
            let mut element = segment.element;
            element.length = segment.element.length / segment.elements as f64;
            let segment_start = *node_stations.last().expect("at least the start node");
            for element_idx in 0..segment.elements {
                elements.push(element);
                node_stations.push(
                    segment_start
                        + segment.element.length * (element_idx + 1) as f64
                            / segment.elements as f64,
                );
            }
        }
        let n_nodes = node_stations.len();
        let dof_kinds = (0..n_nodes)
            .flat_map(|_| [DofKind::Displacement, DofKind::Rotation])
            .collect();
        let mut body = Self::with_dofs(name, Shape::Shaft { node_stations }, dof_kinds);
        for (element_idx, element) in elements.iter().enumerate() {
            body.add_element(element, &element.matrices(), element_idx);
        }
        Ok(body)
    }

    /// Adds `element` (its matrices `mats`) between shaft nodes `node` and `node + 1`: its
    /// mass, polar and stiffness blocks, and its `ρ J L` (polar second moment of area
    /// `J = 2I`) to the spin inertia.
    fn add_element(&mut self, element: &BeamElement, mats: &PlanarElementMatrices, node: usize) {
        self.spin_inertia +=
            element.material.density * 2.0 * element.second_moment() * element.length;
        let offset = 2 * node;
        for row in 0..4 {
            for col in 0..4 {
                self.mass[(offset + row, offset + col)] += mats.mass[(row, col)];
                self.polar[(offset + row, offset + col)] += mats.polar[(row, col)];
                for plane in 0..2 {
                    self.stiffness[plane][(offset + row, offset + col)] +=
                        mats.stiffness[(row, col)];
                }
            }
        }
    }

    /// Body name, used in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of planar coordinates.
    pub fn n_dofs(&self) -> usize {
        self.dof_kinds.len()
    }

    /// What each planar coordinate is.
    pub fn dof_kinds(&self) -> &[DofKind] {
        &self.dof_kinds
    }

    /// Node stations of a shaft (m); `None` for a point mass or rigid body.
    pub fn node_stations(&self) -> Option<&[f64]> {
        match &self.shape {
            Shape::Shaft { node_stations } => Some(node_stations),
            Shape::PointMass | Shape::Rigid => None,
        }
    }

    /// Moment of inertia about the spin axis (kg·m²): a rigid body's `polar_inertia`, a
    /// shaft's `Σ ρ J L` over its elements (`J = π(D_o⁴ − D_i⁴)/32`), plus every disk's
    /// polar inertia; 0 for a point mass. The inertia of a free spin (physics.md §6).
    pub fn spin_inertia(&self) -> f64 {
        self.spin_inertia
    }

    /// Total mass (kg): the mass matrix seen by a uniform unit translation.
    pub fn total_mass(&self) -> f64 {
        let u = DVector::from_iterator(
            self.n_dofs(),
            self.dof_kinds.iter().map(|kind| match kind {
                DofKind::Displacement => 1.0,
                DofKind::Rotation => 0.0,
            }),
        );
        (u.transpose() * &self.mass * &u)[0]
    }

    /// Row vector `b` with lateral displacement at `station` = `b · q` (planar).
    pub fn station_map(&self, station: f64) -> Result<DVector<f64>> {
        require_finite("station", station)?;
        let mut map = DVector::zeros(self.n_dofs());
        match &self.shape {
            Shape::PointMass => map[0] = 1.0,
            Shape::Rigid => {
                map[0] = 1.0;
                map[1] = station;
            }
            Shape::Shaft { node_stations } => {
                let scale = node_stations
                    .iter()
                    .fold(1.0_f64, |acc, s| acc.max(s.abs()));
                let node = node_stations
                    .iter()
                    .position(|s| (s - station).abs() <= STATION_TOLERANCE * scale)
                    .ok_or_else(|| ModelError::NotANode {
                        body: self.name.clone(),
                        station,
                        nodes: format_stations(node_stations),
                    })?;
                map[2 * node] = 1.0;
            }
        }
        Ok(map)
    }

    /// Index of the rotation coordinate at `station` of a shaft or rigid body.
    fn rotation_index(&self, station: f64, what: &str) -> Result<Option<usize>> {
        match &self.shape {
            Shape::PointMass => Ok(None),
            Shape::Rigid => Ok(Some(1)),
            Shape::Shaft { .. } => {
                let map = self.station_map(station)?;
                let node_dof =
                    map.iter()
                        .position(|v| *v == 1.0)
                        .ok_or_else(|| ModelError::OutOfRange {
                            name: what.into(),
                            value: station,
                            requirement: "station not on the shaft".into(),
                        })?;
                Ok(Some(node_dof + 1))
            }
        }
    }

    /// Adds a rigid disk at a shaft node, or extra mass and inertia to a rigid body at
    /// `station` (m). On a point mass only the mass may be added.
    pub fn add_disk(&mut self, station: f64, disk: Disk) -> Result<()> {
        require_positive("disk mass", disk.mass)?;
        require_non_negative("disk diametral_inertia", disk.diametral_inertia)?;
        require_non_negative("disk polar_inertia", disk.polar_inertia)?;
        let map = self.station_map(station)?;
        // Translational mass m b bᵀ at the station.
        self.mass += disk.mass * &map * map.transpose();
        match self.rotation_index(station, "disk station")? {
            Some(rotation) => {
                self.mass[(rotation, rotation)] += disk.diametral_inertia;
                self.polar[(rotation, rotation)] += disk.polar_inertia;
                self.spin_inertia += disk.polar_inertia;
            }
            None if disk.diametral_inertia > 0.0 || disk.polar_inertia > 0.0 => {
                return Err(ModelError::OutOfRange {
                    name: "disk inertia".into(),
                    value: disk.diametral_inertia.max(disk.polar_inertia),
                    requirement: "a point mass has no rotation: inertias must be 0".into(),
                })
            }
            None => {}
        }
        Ok(())
    }

    /// Adds a support to ground at `station` (m): `k b bᵀ` (physics.md §2.2 `K_s`).
    /// The stiffness of a support to ground may be negative (a seal's direct stiffness
    /// can be); its damping must be >= 0.
    pub fn add_support(&mut self, station: f64, support: Support) -> Result<()> {
        require_finite("support stiffness_x", support.stiffness_x)?;
        require_finite("support stiffness_y", support.stiffness_y)?;
        require_non_negative("support damping_x", support.damping_x)?;
        require_non_negative("support damping_y", support.damping_y)?;
        let map = self.station_map(station)?;
        let outer = &map * map.transpose();
        self.stiffness[0] += support.stiffness_x * &outer;
        self.stiffness[1] += support.stiffness_y * &outer;
        self.damping[0] += support.damping_x * &outer;
        self.damping[1] += support.damping_y * &outer;
        Ok(())
    }

    /// Adds the cross-coupled terms of a support to ground at `station` (m):
    /// `K_xy += k_xy b bᵀ`, and likewise `K_yx`, `C_xy`, `C_yx` (the direct terms are
    /// [`Body::add_support`]'s).
    pub fn add_cross_coupling(&mut self, station: f64, cross: CrossCoupling) -> Result<()> {
        cross.validate()?;
        let map = self.station_map(station)?;
        let outer = &map * map.transpose();
        self.cross_stiffness[0] += cross.stiffness_xy * &outer;
        self.cross_stiffness[1] += cross.stiffness_yx * &outer;
        self.cross_damping[0] += cross.damping_xy * &outer;
        self.cross_damping[1] += cross.damping_yx * &outer;
        Ok(())
    }

    /// Adds a layer to a shaft: the matrices of `element` (its `length` is the whole
    /// run's) summed over the `elements` consecutive shaft elements that start at node
    /// `first_node`, as a sleeve or a second section shares the shaft's nodes. Each of
    /// the run's shaft elements must have the layer element's length, `length /
    /// elements`, to 1e-9 relative.
    pub fn add_layer(
        &mut self,
        first_node: usize,
        elements: usize,
        element: BeamElement,
    ) -> Result<()> {
        validate_element(&element)?;
        let Shape::Shaft { node_stations } = &self.shape else {
            return Err(ModelError::OutOfRange {
                name: "layer".into(),
                value: first_node as f64,
                requirement: "only a shaft can carry a layer".into(),
            });
        };
        if elements == 0 || first_node + elements >= node_stations.len() {
            return Err(ModelError::OutOfRange {
                name: "layer elements".into(),
                value: elements as f64,
                requirement: format!(
                    "the layer must lie on the shaft's elements 0 .. {} (from element {first_node})",
                    node_stations.len() - 2
                ),
            });
        }
        let mut layer = element;
        layer.length = element.length / elements as f64;
        for idx in first_node..first_node + elements {
            let shaft_length = node_stations[idx + 1] - node_stations[idx];
            if (shaft_length - layer.length).abs() > 1e-9 * shaft_length.abs() {
                return Err(ModelError::OutOfRange {
                    name: "layer element length".into(),
                    value: layer.length,
                    requirement: format!(
                        "must equal the shaft element's length {shaft_length} m under it (element {idx})"
                    ),
                });
            }
        }
        let mats = layer.matrices();
        for idx in first_node..first_node + elements {
            self.add_element(&layer, &mats, idx);
        }
        Ok(())
    }

    /// Adds stiffness-proportional and mass-proportional (Rayleigh) damping,
    /// `C += α M + β K` with `α` (1/s) and `β` (s), using the current `K`.
    pub fn add_rayleigh_damping(&mut self, alpha: f64, beta: f64) -> Result<()> {
        require_non_negative("rayleigh alpha", alpha)?;
        require_non_negative("rayleigh beta", beta)?;
        for plane in 0..2 {
            self.damping[plane] += alpha * &self.mass + beta * &self.stiffness[plane];
        }
        Ok(())
    }

    /// The body with its anisotropy scaled by `s`: each plane's stiffness and damping
    /// `K̄ + s (K_plane − K̄)` about the mean `K̄ = (K_x + K_y)/2`, the cross-plane terms
    /// `s K_xy`, `s K_yx` (likewise damping). `s = 0` is the isotropic average,
    /// `s = 1` the body itself; every matrix is linear in `s`.
    pub fn with_anisotropy_scaled(&self, s: f64) -> Self {
        let mut out = self.clone();
        for pair in [&mut out.stiffness, &mut out.damping] {
            let mean = (&pair[0] + &pair[1]) * 0.5;
            for plane in pair.iter_mut() {
                *plane = &mean + (&*plane - &mean) * s;
            }
        }
        for cross in [&mut out.cross_stiffness, &mut out.cross_damping] {
            for matrix in cross.iter_mut() {
                *matrix *= s;
            }
        }
        out
    }

    /// Sets the polar inertia matrix to zero: a stator does not spin.
    pub fn clear_polar(&mut self) {
        self.polar.fill(0.0);
        self.spin_inertia = 0.0;
    }

    /// Mass matrix (planar).
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }
    /// Polar-inertia matrix (planar).
    pub fn polar(&self) -> &DMatrix<f64> {
        &self.polar
    }
    /// Stiffness matrix of plane 0 (x) or 1 (y).
    pub fn stiffness(&self, plane: usize) -> &DMatrix<f64> {
        &self.stiffness[plane]
    }
    /// Damping matrix of plane 0 (x) or 1 (y).
    pub fn damping(&self, plane: usize) -> &DMatrix<f64> {
        &self.damping[plane]
    }
    /// Cross-plane stiffness: 0 is `K_xy` (x-plane rows, y-plane columns), 1 is `K_yx`.
    pub fn cross_stiffness(&self, which: usize) -> &DMatrix<f64> {
        &self.cross_stiffness[which]
    }
    /// Cross-plane damping: 0 is `C_xy`, 1 is `C_yx`.
    pub fn cross_damping(&self, which: usize) -> &DMatrix<f64> {
        &self.cross_damping[which]
    }
}

fn validate_element(element: &BeamElement) -> Result<()> {
    require_positive("length", element.length)?;
    require_positive("outer_diameter", element.outer_diameter)?;
    require_non_negative("inner_diameter", element.inner_diameter)?;
    if element.inner_diameter >= element.outer_diameter {
        return Err(ModelError::OutOfRange {
            name: "inner_diameter".into(),
            value: element.inner_diameter,
            requirement: format!("must be < outer_diameter ({})", element.outer_diameter),
        });
    }
    require_positive("youngs_modulus", element.material.youngs_modulus)?;
    require_positive("shear_modulus", element.material.shear_modulus)?;
    require_non_negative("density", element.material.density)
}

pub(crate) fn format_stations(stations: &[f64]) -> String {
    let shown: Vec<String> = stations.iter().take(12).map(|s| format!("{s}")).collect();
    if stations.len() > 12 {
        format!("[{}, … ({} nodes)]", shown.join(", "), stations.len())
    } else {
        format!("[{}]", shown.join(", "))
    }
}
