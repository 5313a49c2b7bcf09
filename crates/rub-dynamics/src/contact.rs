//! The contact force law, written once: the Hunt–Crossley-family normal force and the
//! regularised or elastic-plastic Coulomb friction of physics.md §3, as pure functions of
//! the relative displacement `d`, its rate `ḋ`, the spin `Ω` and (elastic-plastic only) the
//! bristle state `z`, with analytic Jacobians. The integrators, the stiff solver and the
//! tests all call [`evaluate_contact`]; nothing else computes a contact force.
//!
//! Frame: the fixed (stator) frame, real 2-vectors `[x, y]` standing for `x + iy`.
//! The force returned acts on the rotor; the stator feels its opposite.
//! This module knows nothing of the rotor model, the integrator or the output.

use crate::error::{require_finite, require_non_negative, require_positive, DynamicsError, Result};

/// How the hysteresis factor `χ` (s/m) of `N = k δⁿ (1 + χ δ̇)` is chosen (physics.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalDamping {
    /// `χ = 0`: a purely elastic contact.
    Undamped,
    /// A fixed `α` (s/m), `χ = 3α/2`: the option for continuous rub, where there is no
    /// single approach speed.
    FixedAlpha {
        /// `α` (s/m), ≥ 0.
        alpha: f64,
    },
    /// Hunt–Crossley (textbook `χ = 3(1 − e)/(2 v⁻)`); the contact achieves `e` exactly
    /// at `v⁻` ([`NormalDamping::hysteresis_factor`]).
    HuntCrossley {
        /// Coefficient of restitution `e` (0 < e ≤ 1) the contact achieves at `v⁻`.
        restitution: f64,
        /// Approach speed `v⁻` the law is tuned for (m/s, > 0).
        approach_speed: f64,
    },
    /// Lankarani–Nikravesh (textbook `χ = 3(1 − e²)/(4 v⁻)`); achieves `e` exactly.
    LankaraniNikravesh {
        /// Coefficient of restitution `e` (0 < e ≤ 1) the contact achieves at `v⁻`.
        restitution: f64,
        /// Approach speed `v⁻` (m/s, > 0).
        approach_speed: f64,
    },
    /// Flores et al. (textbook `χ = 8(1 − e)/(5 e v⁻)`); achieves `e` exactly.
    Flores {
        /// Coefficient of restitution `e` (0 < e ≤ 1) the contact achieves at `v⁻`.
        restitution: f64,
        /// Approach speed `v⁻` (m/s, > 0).
        approach_speed: f64,
    },
}

impl NormalDamping {
    /// The hysteresis factor `χ` (s/m). For the `e`-based rules it is the exact inverse
    /// of the restitution relation of physics.md §3 ([`restitution_hysteresis_factor`]),
    /// so the contact achieves the configured `e` at `v⁻`: the three rules give the same
    /// `χ` (they differed only in their approximations, [`Self::textbook_hysteresis_factor`]).
    pub fn hysteresis_factor(&self) -> f64 {
        match *self {
            NormalDamping::Undamped => 0.0,
            NormalDamping::FixedAlpha { alpha } => 1.5 * alpha,
            NormalDamping::HuntCrossley {
                restitution,
                approach_speed,
            }
            | NormalDamping::LankaraniNikravesh {
                restitution,
                approach_speed,
            }
            | NormalDamping::Flores {
                restitution,
                approach_speed,
            } => restitution_hysteresis_factor(restitution, approach_speed),
        }
    }

    /// The rule's own closed-form `χ` (s/m): Hunt–Crossley `3(1 − e)/(2v⁻)`,
    /// Lankarani–Nikravesh `3(1 − e²)/(4v⁻)`, Flores `8(1 − e)/(5ev⁻)`. An approximation of
    /// the exact root (Hunt–Crossley with `e = 0.8` achieves 0.833); not used by the
    /// contact, kept to document the difference.
    pub fn textbook_hysteresis_factor(&self) -> f64 {
        match *self {
            NormalDamping::Undamped => 0.0,
            NormalDamping::FixedAlpha { alpha } => 1.5 * alpha,
            NormalDamping::HuntCrossley {
                restitution,
                approach_speed,
            } => 3.0 * (1.0 - restitution) / (2.0 * approach_speed),
            NormalDamping::LankaraniNikravesh {
                restitution,
                approach_speed,
            } => 3.0 * (1.0 - restitution * restitution) / (4.0 * approach_speed),
            NormalDamping::Flores {
                restitution,
                approach_speed,
            } => 8.0 * (1.0 - restitution) / (5.0 * restitution * approach_speed),
        }
    }

    fn validate(&self) -> Result<()> {
        match *self {
            NormalDamping::Undamped => Ok(()),
            NormalDamping::FixedAlpha { alpha } => require_non_negative("alpha", alpha),
            NormalDamping::HuntCrossley {
                restitution,
                approach_speed,
            }
            | NormalDamping::LankaraniNikravesh {
                restitution,
                approach_speed,
            }
            | NormalDamping::Flores {
                restitution,
                approach_speed,
            } => {
                require_positive("approach_speed", approach_speed)?;
                if restitution.is_finite() && restitution > 0.0 && restitution <= 1.0 {
                    Ok(())
                } else {
                    Err(DynamicsError::OutOfRange {
                        name: "restitution".into(),
                        value: restitution,
                        requirement: "must be in (0, 1]".into(),
                    })
                }
            }
        }
    }
}

/// Bisection for the root of a function positive at `low` and negative at `high`:
/// 200 halvings reach the spacing of adjacent doubles on any bracket in `[0, 1/e]`.
fn bisect(mut low: f64, mut high: f64, function: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..200 {
        let middle = 0.5 * (low + high);
        if middle <= low || middle >= high {
            break;
        }
        if function(middle) > 0.0 {
            low = middle;
        } else {
            high = middle;
        }
    }
    0.5 * (low + high)
}

/// The coefficient of restitution `e = v⁺/v⁻` that a contact `N = kδⁿ(1 + χδ̇)` achieves
/// in an unclipped impact at approach speed `v⁻` (m/s): the root `y = χv⁺ ∈ (0, 1)` of
/// `χv⁻ − ln(1 + χv⁻) = −y − ln(1 − y)` (physics.md §3), independent of `k`, `n` and the
/// mass; 1 for `χ = 0`.
pub fn achieved_restitution(hysteresis_factor: f64, approach_speed: f64) -> f64 {
    let x = hysteresis_factor * approach_speed;
    if x <= 0.0 {
        return 1.0;
    }
    let left = x - x.ln_1p();
    let y = bisect(0.0, 1.0, |y| left + y + (-y).ln_1p());
    y / x
}

/// The hysteresis factor `χ` (s/m) with which the contact achieves restitution `e`
/// (0 < e ≤ 1) at approach speed `v⁻` (m/s): `χ = x/v⁻` with `x ∈ (0, 1/e)` the root of
/// `x − ln(1 + x) + ex + ln(1 − ex) = 0` (the exact relation of physics.md §3 with
/// `v⁺ = ev⁻`); 0 for `e = 1`. The left side is `(1 − e²)x²/2 + O(x³) > 0` near 0 and
/// tends to `−∞` at `1/e`, so bisection brackets the one root.
pub fn restitution_hysteresis_factor(restitution: f64, approach_speed: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let e = restitution;
    let x = bisect(0.0, 1.0 / e, |x| x - x.ln_1p() + e * x + (-e * x).ln_1p());
    x / approach_speed
}

/// Normal law `N = max(0, k δⁿ (1 + χ δ̇))`, `δ = |d| − C` (m, positive = penetration),
/// `δ̇ = Re(ḋ conj(u))` (m/s, positive = closing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalLaw {
    /// `k` (N/mⁿ), > 0.
    pub stiffness: f64,
    /// `n` (dimensionless), ≥ 1 so that the Jacobian stays finite at `δ = 0`
    /// (1 linear, 1.5 Hertzian).
    pub exponent: f64,
    /// How `χ` is chosen.
    pub damping: NormalDamping,
}

/// Friction along the contact tangent `i u`, opposing the slip `v = Im(ḋ conj(u)) + ΩR`.
/// The regularised laws give `F_t = −μ N φ(v)` with `|φ| ≤ 1` (Stribeck: `≤ μ_s/μ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionLaw {
    /// `φ = tanh(v / v_ε)`.
    Tanh {
        /// `v_ε` (m/s), > 0.
        slip_scale: f64,
    },
    /// `φ = clamp(v / v_ε, −1, 1)`.
    LinearSaturated {
        /// `v_ε` (m/s), > 0.
        slip_scale: f64,
    },
    /// `φ = tanh(v/v_ε) · (1 + (μ_s/μ − 1) exp(−(v/v_s)²))`: static friction `μ_s` falling to the
    /// kinetic `μ` (the contact's coefficient) above the Stribeck speed `v_s`.
    Stribeck {
        /// `v_ε` (m/s), > 0.
        slip_scale: f64,
        /// `v_s` (m/s), > 0.
        stribeck_speed: f64,
        /// `μ_s/μ` (dimensionless), ≥ 1.
        static_to_kinetic: f64,
    },
    /// Elastic-plastic tangential spring capped at `μN` (a normalised Dahl bristle):
    /// `F_t = −μ N z`, `ż = (v − |v| z)/s_b` in contact, `ż = 0` out of contact, `z` reset
    /// to 0 at contact onset. `|z| ≤ 1` is invariant, so `|F_t| ≤ μN` always; in stick the
    /// bristle is a tangential spring of stiffness `μN/s_b` (N/m), so rolling needs no steep
    /// slope of a regularised sign.
    ElasticPlastic {
        /// Breakaway displacement `s_b` (m), > 0: tangential travel to reach `μN`.
        breakaway_displacement: f64,
    },
    /// Set-valued Coulomb friction (physics.md §3, "Set-valued Coulomb friction"): a
    /// sticking contact (`v = 0`) carries whatever tangential force the no-slip constraint
    /// needs inside the cone `|F_t| ≤ μN`, a slipping one `F_t = −μN sgn(v)`. No slip
    /// scale. Only the event-driven stick–slip integrator ([`crate::stick_slip`]) resolves
    /// it: there the law's multiplier `φ` of `F_t = −μNφ` is imposed per contact through
    /// [`ContactKinematics::bristle`] (`±1` in slip, 0 in stick, where the constraint
    /// force is added apart).
    Coulomb,
}

/// `v_ε = fraction × |Ω R|` (m/s): a slip scale relative to the surface speed of a
/// contact of radius `R` (m) at spin `Ω` (rad/s), `|Ω R|` floored at the smallest positive
/// `f64` so that the law stays valid at `Ω = 0`.
pub fn relative_slip_scale(fraction: f64, spin: f64, radius: f64) -> f64 {
    fraction * (spin * radius).abs().max(f64::MIN_POSITIVE)
}

/// `tanh x` within a few ulp of `f64::tanh` (the unit test bounds it by 4 ulp) but a
/// few times faster: `(e − 1)/(e + 1)` with one `exp` for `|x| ≥ 1/8`, where `e = e^{2|x|}`
/// is far enough from 1 that `e − 1` loses at most two bits; `expm1` below; exactly `±1`
/// beyond `|x| = 19.1`, where `1 − tanh|x| < 2⁻⁵⁴`. The friction laws call it on every
/// right-hand side, and libm's `tanh` was a quarter of the cost of a black-case-a step.
#[inline]
pub fn tanh(x: f64) -> f64 {
    let magnitude = x.abs();
    let value = if magnitude >= 19.1 {
        1.0
    } else if magnitude >= 0.125 {
        let growth = (2.0 * magnitude).exp();
        (growth - 1.0) / (growth + 1.0)
    } else {
        let growth = (2.0 * magnitude).exp_m1();
        growth / (growth + 2.0)
    };
    value.copysign(x)
}

impl FrictionLaw {
    /// `(φ(v), dφ/dv)` of a regularised law at slip `v` (m/s); `None` for the
    /// elastic-plastic law, whose multiplier is its state `z`.
    #[inline]
    pub fn multiplier(&self, slip_velocity: f64) -> Option<(f64, f64)> {
        self.multiplier_with::<true>(slip_velocity)
    }

    /// `(φ, dφ/dv)`, the slope left at zero unless `SLOPE`.
    #[inline(always)]
    fn multiplier_with<const SLOPE: bool>(&self, slip_velocity: f64) -> Option<(f64, f64)> {
        let slope = |compute: &dyn Fn() -> f64| if SLOPE { compute() } else { 0.0 };
        match *self {
            FrictionLaw::Tanh { slip_scale } => {
                let phi = tanh(slip_velocity / slip_scale);
                Some((phi, slope(&|| (1.0 - phi * phi) / slip_scale)))
            }
            FrictionLaw::LinearSaturated { slip_scale } => {
                let ratio = slip_velocity / slip_scale;
                if ratio.abs() < 1.0 {
                    Some((ratio, slope(&|| 1.0 / slip_scale)))
                } else {
                    Some((ratio.signum(), 0.0))
                }
            }
            FrictionLaw::Stribeck {
                slip_scale,
                stribeck_speed,
                static_to_kinetic,
            } => {
                let sign = tanh(slip_velocity / slip_scale);
                let reduced = slip_velocity / stribeck_speed;
                let bump = (-reduced * reduced).exp();
                let level = 1.0 + (static_to_kinetic - 1.0) * bump;
                let level_slope = || {
                    let sign_slope = (1.0 - sign * sign) / slip_scale;
                    let level_slope =
                        (static_to_kinetic - 1.0) * bump * (-2.0 * reduced / stribeck_speed);
                    sign_slope * level + sign * level_slope
                };
                Some((sign * level, slope(&level_slope)))
            }
            FrictionLaw::ElasticPlastic { .. } | FrictionLaw::Coulomb => None,
        }
    }

    /// Whether the law is set-valued Coulomb friction (no regularisation: it needs the
    /// event-driven stick–slip integrator).
    pub fn is_set_valued(&self) -> bool {
        matches!(self, FrictionLaw::Coulomb)
    }

    /// Largest `|F_t|/(μN)` the law can produce (`μ_s/μ` for Stribeck, else 1).
    pub fn peak_ratio(&self) -> f64 {
        match *self {
            FrictionLaw::Stribeck {
                static_to_kinetic, ..
            } => static_to_kinetic,
            _ => 1.0,
        }
    }

    /// Whether the law carries a bristle state.
    pub fn has_state(&self) -> bool {
        matches!(self, FrictionLaw::ElasticPlastic { .. })
    }

    /// The regularisation velocity `v_ε` (m/s), if the law has one.
    pub fn slip_scale(&self) -> Option<f64> {
        match *self {
            FrictionLaw::Tanh { slip_scale }
            | FrictionLaw::LinearSaturated { slip_scale }
            | FrictionLaw::Stribeck { slip_scale, .. } => Some(slip_scale),
            FrictionLaw::ElasticPlastic { .. } | FrictionLaw::Coulomb => None,
        }
    }

    /// The same law with its regularisation velocity `v_ε` set to `slip_scale` (m/s); a
    /// law without one (elastic-plastic, set-valued Coulomb) unchanged.
    pub fn with_slip_scale(mut self, slip_scale: f64) -> Self {
        match &mut self {
            FrictionLaw::Tanh { slip_scale: own }
            | FrictionLaw::LinearSaturated { slip_scale: own }
            | FrictionLaw::Stribeck {
                slip_scale: own, ..
            } => *own = slip_scale,
            FrictionLaw::ElasticPlastic { .. } | FrictionLaw::Coulomb => {}
        }
        self
    }

    fn validate(&self) -> Result<()> {
        match *self {
            FrictionLaw::Tanh { slip_scale } | FrictionLaw::LinearSaturated { slip_scale } => {
                require_positive("slip_scale", slip_scale)
            }
            FrictionLaw::Stribeck {
                slip_scale,
                stribeck_speed,
                static_to_kinetic,
            } => {
                require_positive("slip_scale", slip_scale)?;
                require_positive("stribeck_speed", stribeck_speed)?;
                if static_to_kinetic.is_finite() && static_to_kinetic >= 1.0 {
                    Ok(())
                } else {
                    Err(DynamicsError::OutOfRange {
                        name: "static_to_kinetic".into(),
                        value: static_to_kinetic,
                        requirement: "must be finite and >= 1".into(),
                    })
                }
            }
            FrictionLaw::ElasticPlastic {
                breakaway_displacement,
            } => require_positive("breakaway_displacement", breakaway_displacement),
            FrictionLaw::Coulomb => Ok(()),
        }
    }
}

/// A validated contact law: normal and friction parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    normal: NormalLaw,
    friction: FrictionLaw,
    /// `χ` of the damping rule, computed once.
    hysteresis: f64,
}

impl ContactLaw {
    /// Checks `k > 0`, `n ≥ 1`, the damping rule's range and the friction law's range.
    pub fn new(normal: NormalLaw, friction: FrictionLaw) -> Result<Self> {
        require_positive("contact stiffness", normal.stiffness)?;
        require_finite("contact exponent", normal.exponent)?;
        if normal.exponent < 1.0 {
            return Err(DynamicsError::OutOfRange {
                name: "contact exponent".into(),
                value: normal.exponent,
                requirement: "must be >= 1 (the Jacobian is infinite at first touch below 1)"
                    .into(),
            });
        }
        normal.damping.validate()?;
        friction.validate()?;
        Ok(Self {
            normal,
            friction,
            hysteresis: normal.damping.hysteresis_factor(),
        })
    }

    /// The normal law.
    pub fn normal(&self) -> &NormalLaw {
        &self.normal
    }

    /// The friction law.
    pub fn friction(&self) -> &FrictionLaw {
        &self.friction
    }
}

/// Geometry and Coulomb coefficient of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// Rotor radius `R` (m).
    pub radius: f64,
    /// Radial clearance `C` (m).
    pub clearance: f64,
    /// Kinetic Coulomb coefficient `μ` (dimensionless).
    pub friction_coefficient: f64,
}

/// Inputs of the force law at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactKinematics {
    /// `d = z_r − z_s` as `[x, y]` (m), stator frame.
    pub displacement: [f64; 2],
    /// `ḋ` as `[ẋ, ẏ]` (m/s).
    pub velocity: [f64; 2],
    /// Spin `Ω` (rad/s), positive counter-clockwise.
    pub spin: f64,
    /// Bristle state `z` of the elastic-plastic law (dimensionless, |z| ≤ 1), or the
    /// imposed multiplier `φ` of a [`FrictionLaw::Coulomb`] contact (`F_t = −μNφ`); ignored
    /// by the regularised laws.
    pub bristle: f64,
}

/// Output of the force law: the force on the rotor, the scalar quantities reported, and
/// the analytic Jacobians.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactResponse {
    /// `F = (−N + i F_t) u` on the rotor, `[F_x, F_y]` (N).
    pub force: [f64; 2],
    /// `N ≥ 0` (N).
    pub normal_force: f64,
    /// `F_t` along `i u` (N), positive forward.
    pub friction_force: f64,
    /// `δ = |d| − C` (m), positive = penetration (reported also when negative).
    pub penetration: f64,
    /// `δ̇` (m/s), positive = closing.
    pub penetration_rate: f64,
    /// `v = Im(ḋ conj(u)) + ΩR` (m/s).
    pub slip_velocity: f64,
    /// Drag torque on the spin `R |F_t|` (N·m), opposing the spin when `v > 0`.
    pub drag_torque: f64,
    /// Spin torque `sgn(Ω) R F_t` (N·m, physics.md §1): positive when the friction drives
    /// the spin (backward slip), negative when it brakes it (forward slip); `sgn(0) = +1`.
    pub spin_torque: f64,
    /// `∂F_i/∂d_j` (N/m), row `i` = force component.
    pub jacobian_displacement: [[f64; 2]; 2],
    /// `∂F_i/∂ḋ_j` (N·s/m).
    pub jacobian_velocity: [[f64; 2]; 2],
    /// `∂F_i/∂z` (N), elastic-plastic only.
    pub jacobian_bristle: [f64; 2],
    /// `ż` (1/s), elastic-plastic only.
    pub bristle_rate: f64,
    /// `∂ż/∂d_j` (1/(m·s)).
    pub bristle_rate_displacement: [f64; 2],
    /// `∂ż/∂ḋ_j` (1/m).
    pub bristle_rate_velocity: [f64; 2],
    /// `∂ż/∂z` (1/s).
    pub bristle_rate_bristle: f64,
}

/// Evaluates the contact law (physics.md §3) and its Jacobians.
///
/// With `r = |d|`, `u = d/r`, `t = i u = [−u_y, u_x]`:
/// `δ = r − C`, `δ̇ = u·ḋ`, `v = t·ḋ + ΩR`, `N = max(0, k δⁿ (1 + χ δ̇))`,
/// `F_t = −μ N φ(v)` (regularised) or `−μ N z` (elastic-plastic), `F = −N u + F_t t`.
/// Derivatives used: `∂u/∂d = t tᵀ/r`, `∂t/∂d = −u tᵀ/r`, `∂δ̇/∂d = (t·ḋ) tᵀ/r`,
/// `∂v/∂d = −(u·ḋ) tᵀ/r`, `∂δ̇/∂ḋ = uᵀ`, `∂v/∂ḋ = tᵀ`.
#[inline]
pub fn evaluate_contact(
    law: &ContactLaw,
    geometry: &ContactGeometry,
    kinematics: &ContactKinematics,
) -> ContactResponse {
    respond::<true>(law, geometry, kinematics)
}

/// The forces of [`evaluate_contact`] without its Jacobians (those fields stay zero):
/// the right-hand side's path. The same arithmetic, so the force, `N`, `F_t`, `v` and
/// `ż` are bit-for-bit those of [`evaluate_contact`].
#[inline]
pub fn contact_force(
    law: &ContactLaw,
    geometry: &ContactGeometry,
    kinematics: &ContactKinematics,
) -> ContactResponse {
    respond::<false>(law, geometry, kinematics)
}

/// The contact law, with (`JACOBIAN = true`) or without its derivatives.
#[inline(always)]
fn respond<const JACOBIAN: bool>(
    law: &ContactLaw,
    geometry: &ContactGeometry,
    kinematics: &ContactKinematics,
) -> ContactResponse {
    let [dx, dy] = kinematics.displacement;
    let [vx, vy] = kinematics.velocity;
    let distance = (dx * dx + dy * dy).sqrt();
    let mut response = ContactResponse {
        penetration: distance - geometry.clearance,
        ..ContactResponse::default()
    };
    if distance <= 0.0 {
        return response;
    }
    let normal = [dx / distance, dy / distance];
    let tangent = [-normal[1], normal[0]];
    let penetration_rate = normal[0] * vx + normal[1] * vy;
    let tangential_rate = tangent[0] * vx + tangent[1] * vy;
    let slip_velocity = tangential_rate + kinematics.spin * geometry.radius;
    response.penetration_rate = penetration_rate;
    response.slip_velocity = slip_velocity;
    let penetration = response.penetration;
    if penetration <= 0.0 {
        return response;
    }
    let NormalLaw {
        stiffness,
        exponent,
        ..
    } = law.normal;
    let hysteresis = law.hysteresis;
    // δⁿ and δⁿ⁻¹, without `powf` for the common linear law.
    let (power, power_below) = if exponent == 1.0 {
        (penetration, 1.0)
    } else {
        let power_below = penetration.powf(exponent - 1.0);
        (power_below * penetration, power_below)
    };
    let elastic = stiffness * power;
    let raw_normal = elastic * (1.0 + hysteresis * penetration_rate);
    if raw_normal <= 0.0 {
        // Clipped: separating faster than the damping allows; no force, no bristle motion.
        return response;
    }
    let normal_force = raw_normal;
    let mu = geometry.friction_coefficient;
    // F_t = −μ N φ, with φ either φ(v) or the bristle z.
    let (phi, phi_by_slip) = match law.friction.multiplier_with::<JACOBIAN>(slip_velocity) {
        Some(pair) => pair,
        None => (kinematics.bristle, 0.0),
    };
    let friction_force = -mu * normal_force * phi;
    response.normal_force = normal_force;
    response.friction_force = friction_force;
    response.drag_torque = geometry.radius * friction_force.abs();
    let spin_sign = if kinematics.spin < 0.0 { -1.0 } else { 1.0 };
    response.spin_torque = spin_sign * geometry.radius * friction_force;
    for row in 0..2 {
        response.force[row] = -normal_force * normal[row] + friction_force * tangent[row];
    }
    // ∂v/∂d = −(u·ḋ) tᵀ / r.
    let slip_by_displacement = [
        -penetration_rate * tangent[0] / distance,
        -penetration_rate * tangent[1] / distance,
    ];
    if JACOBIAN {
        // ∂N/∂δ and ∂N/∂δ̇.
        let normal_by_penetration =
            stiffness * exponent * power_below * (1.0 + hysteresis * penetration_rate);
        let normal_by_rate = elastic * hysteresis;
        // ∂δ̇/∂d = (t·ḋ) tᵀ / r.
        let rate_by_displacement = [
            tangential_rate * tangent[0] / distance,
            tangential_rate * tangent[1] / distance,
        ];
        let mut normal_by_displacement = [0.0; 2];
        let mut normal_by_velocity = [0.0; 2];
        for axis in 0..2 {
            normal_by_displacement[axis] =
                normal_by_penetration * normal[axis] + normal_by_rate * rate_by_displacement[axis];
            normal_by_velocity[axis] = normal_by_rate * normal[axis];
        }
        let mut friction_by_displacement = [0.0; 2];
        let mut friction_by_velocity = [0.0; 2];
        for axis in 0..2 {
            friction_by_displacement[axis] = -mu * phi * normal_by_displacement[axis]
                - mu * normal_force * phi_by_slip * slip_by_displacement[axis];
            friction_by_velocity[axis] = -mu * phi * normal_by_velocity[axis]
                - mu * normal_force * phi_by_slip * tangent[axis];
        }
        for row in 0..2 {
            for col in 0..2 {
                // ∂F/∂d = −u ∂N/∂d − N t tᵀ/r + t ∂F_t/∂d − F_t u tᵀ/r.
                response.jacobian_displacement[row][col] = -normal[row]
                    * normal_by_displacement[col]
                    - normal_force * tangent[row] * tangent[col] / distance
                    + tangent[row] * friction_by_displacement[col]
                    - friction_force * normal[row] * tangent[col] / distance;
                // ∂F/∂ḋ = −u ∂N/∂ḋ + t ∂F_t/∂ḋ.
                response.jacobian_velocity[row][col] = -normal[row] * normal_by_velocity[col]
                    + tangent[row] * friction_by_velocity[col];
            }
        }
    }
    if let FrictionLaw::ElasticPlastic {
        breakaway_displacement,
    } = law.friction
    {
        let bristle = kinematics.bristle;
        // ż = (v − |v| z)/s_b; ∂ż/∂v = (1 − sgn(v) z)/s_b, ∂ż/∂z = −|v|/s_b.
        response.bristle_rate =
            (slip_velocity - slip_velocity.abs() * bristle) / breakaway_displacement;
        if JACOBIAN {
            let rate_by_slip = (1.0 - slip_velocity.signum() * bristle) / breakaway_displacement;
            for axis in 0..2 {
                response.bristle_rate_displacement[axis] =
                    rate_by_slip * slip_by_displacement[axis];
                response.bristle_rate_velocity[axis] = rate_by_slip * tangent[axis];
                response.jacobian_bristle[axis] = -mu * normal_force * tangent[axis];
            }
            response.bristle_rate_bristle = -slip_velocity.abs() / breakaway_displacement;
        }
    }
    response
}
