//! Identifying the motion over a steady window (physics.md §4), per contact, from a
//! [`Recorder`]'s uniform samples: mean instantaneous precession `ω = mean Im(ḋ/d)`,
//! slip ratio `s = mean(v)/(ΩR)`, contact fraction, `|d|`, `N`, `F_t` statistics,
//! `ρ = −ω|d|/(ΩR)`, the signed spin torque, the friction utilisation, the phase of
//! `d₂/d₁` and whether the contacts share one precession, the full spectrum of
//! `d = x + iy` with the peak interpolated, and the contact and system states (rolling
//! decided by the friction cone, not by a slip-ratio threshold). Pure functions of
//! recorded data; no IO.

use std::f64::consts::PI;

use num_complex::Complex64;

use crate::contact::{ContactGeometry, ContactLaw, FrictionLaw};
use crate::error::{require_length, DynamicsError, Result};
use crate::model::ContactState;
use crate::observer::Recorder;

/// The state of one contact over the window (physics.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactRegime {
    /// Never in contact: contact fraction 0 and `max|d| < C`.
    Open,
    /// In contact for part of the window (fraction below [`FULL_CONTACT_FRACTION`]).
    Intermittent,
    /// Full contact, rolling: the friction inside the cone with margin (see
    /// [`ROLLING_CONE_MARGIN`]) and, for a regularised law, the slip of the order of its
    /// creep.
    Rolling,
    /// Full contact, slipping with `v > 0` (the rotor surface ahead of the stator's: for
    /// `Ω > 0` the friction brakes the spin; the signed spin torque says which).
    SlippingForward,
    /// Full contact, slipping with `v < 0` (for `Ω > 0` the friction drives the spin).
    SlippingBackward,
}

impl ContactRegime {
    /// The name used in tables and files.
    pub fn name(&self) -> &'static str {
        match self {
            ContactRegime::Open => "open",
            ContactRegime::Intermittent => "intermittent",
            ContactRegime::Rolling => "rolling",
            ContactRegime::SlippingForward => "slipping forward",
            ContactRegime::SlippingBackward => "slipping backward",
        }
    }

    /// Whether the contact touches at all in the window.
    pub fn touches(&self) -> bool {
        *self != ContactRegime::Open
    }

    /// Whether the contact is in full contact and slips (either way).
    pub fn slips(&self) -> bool {
        matches!(
            self,
            ContactRegime::SlippingForward | ContactRegime::SlippingBackward
        )
    }
}

/// The motion of the whole system, built from the contact states (physics.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// Every contact open.
    NoContact,
    /// Some contact in contact for part of the window.
    IntermittentRub,
    /// Every contact rolling (dry-friction whirl).
    Whirl,
    /// Every contact that touches slips (dry-friction whip), the others open.
    Whip,
    /// Every contact that touches rolls, and at least one is open.
    SingleContactWhirl,
    /// Some contacts roll, others slip.
    Mixed,
    /// Whip whose contacts stick for part of the window (stick–slip, a modulated whip):
    /// every contact that touches slips on the mean, and one rolls on at least
    /// [`MODULATED_WHIP_ROLLING_FRACTION`] of its samples (physics.md §4).
    ModulatedWhip,
}

impl Regime {
    /// The name used in tables and files.
    pub fn name(&self) -> &'static str {
        match self {
            Regime::NoContact => "no contact",
            Regime::IntermittentRub => "intermittent rub",
            Regime::Whirl => "whirl",
            Regime::Whip => "whip",
            Regime::SingleContactWhirl => "single-contact whirl",
            Regime::Mixed => "mixed",
            Regime::ModulatedWhip => "modulated whip",
        }
    }

    /// The system state of analysed contacts (the table of physics.md §4): that of their
    /// states, and a whip in which a contact rolls on at least
    /// [`MODULATED_WHIP_ROLLING_FRACTION`] of its samples is a modulated whip.
    pub fn of_analyses(contacts: &[ContactAnalysis]) -> Regime {
        let states: Vec<ContactRegime> = contacts.iter().map(|c| c.regime).collect();
        let regime = Regime::of_contacts(&states);
        if regime == Regime::Whip
            && contacts
                .iter()
                .any(|c| c.regime.slips() && c.rolling_fraction >= MODULATED_WHIP_ROLLING_FRACTION)
        {
            Regime::ModulatedWhip
        } else {
            regime
        }
    }

    /// The system state of a set of contact states (the table of physics.md §4).
    pub fn of_contacts(contacts: &[ContactRegime]) -> Regime {
        let touching: Vec<ContactRegime> =
            contacts.iter().copied().filter(|c| c.touches()).collect();
        if touching.is_empty() {
            Regime::NoContact
        } else if touching.contains(&ContactRegime::Intermittent) {
            Regime::IntermittentRub
        } else if touching.iter().all(|c| *c == ContactRegime::Rolling) {
            if touching.len() == contacts.len() {
                Regime::Whirl
            } else {
                Regime::SingleContactWhirl
            }
        } else if touching.iter().all(|c| c.slips()) {
            Regime::Whip
        } else {
            Regime::Mixed
        }
    }
}

/// A whip is a modulated (stick–slip) whip when a contact rolls on at least this share
/// of its samples in contact (physics.md §4). A circular whip rolls on none (its slip is
/// constant and far above `2.3 v_ε`); black-case-a's modulated whip at 0.035 rad/s rolls on
/// 24 %; one share in a hundred is above a lone sample at a modulation's slowest point
/// of a long window and far below any stick–slip cycle seen.
pub const MODULATED_WHIP_ROLLING_FRACTION: f64 = 0.01;

/// A set-valued Coulomb contact in full contact rolls over a window when it sticks on at
/// least this share of its samples in contact (physics.md §4): `1 −`
/// [`MODULATED_WHIP_ROLLING_FRACTION`], the mirror of the modulated-whip rule. The
/// stick–slip integrator's record of a rolling orbit slips on a few samples at its
/// switching events (0.1–0.3 % in the exact-limit sweeps of docs/jumps.md); a stick–slip whip slips
/// on a share of every cycle (black-case-a at 0.035 rad/s: 76 %).
pub const COULOMB_ROLLING_STICK_FRACTION: f64 = 1.0 - MODULATED_WHIP_ROLLING_FRACTION;

/// Margin `ε` of the friction cone (physics.md §4): a contact rolls only while its mean
/// friction utilisation `|F_t|/(μ_max N)` (elastic-plastic: `|z|`) is at most `1 − ε`. A
/// tanh-regularised slipping contact exceeds `1 − ε` once `|v| > atanh(1 − ε)·v_ε ≈ 2.3 v_ε`.
pub const ROLLING_CONE_MARGIN: f64 = 0.02;
/// A regularised contact rolls only while `|mean v| ≤` this many `v_ε`: `atanh(1 − ε)`,
/// the creep of the tanh law at utilisation `1 − ε`.
pub fn rolling_slip_scales() -> f64 {
    (1.0 - ROLLING_CONE_MARGIN).atanh()
}
/// Relative tolerance of frequency locking (physics.md §4): the contacts that touch share
/// one precession iff `max ω_j − min ω_j ≤ 10⁻² max|ω_j|`.
pub const FREQUENCY_LOCK_TOLERANCE: f64 = 1e-2;
/// A contact whose window fraction in contact is at least this is in full contact
/// (one sample in a thousand may miss, e.g. a grazing sample on a compliant contact).
pub const FULL_CONTACT_FRACTION: f64 = 0.999;

/// `min`, `mean`, `max` of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Statistics {
    /// Smallest value.
    pub min: f64,
    /// Mean value.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

impl Statistics {
    fn of(values: impl Iterator<Item = f64>) -> Self {
        let (mut min, mut max, mut sum, mut count) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for value in values {
            min = min.min(value);
            max = max.max(value);
            sum += value;
            count += 1;
        }
        Self {
            min,
            mean: sum / count.max(1) as f64,
            max,
        }
    }
}

/// The strongest line of the full spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumPeak {
    /// Signed frequency (rad/s): positive forward, negative backward; parabolic
    /// interpolation of the log magnitude around the peak bin.
    pub frequency: f64,
    /// Amplitude of the line (m), from the Hann-windowed spectrum.
    pub amplitude: f64,
    /// Bin spacing of the (zero-padded) transform (rad/s).
    pub resolution: f64,
}

/// The analysis of one contact over the window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactAnalysis {
    /// Mean instantaneous precession `ω = mean (x ẏ − y ẋ)/(x² + y²)` (rad/s).
    pub mean_precession: f64,
    /// The instantaneous precession's range and mean (rad/s; `mean` is
    /// `mean_precession`): the envelope of a modulated orbit.
    pub precession: Statistics,
    /// Slip ratio `mean(v)/(ΩR)` (dimensionless).
    pub slip_ratio: f64,
    /// Fraction of samples with `N > 0`.
    pub contact_fraction: f64,
    /// `|d|` (m).
    pub displacement: Statistics,
    /// `N` (N).
    pub normal_force: Statistics,
    /// `F_t` (N), signed (negative = backward).
    pub friction_force: Statistics,
    /// Drag torque `R|F_t|` (N·m).
    pub drag_torque: Statistics,
    /// Spin torque `sgn(Ω) R F_t` (N·m), signed: positive drives the spin (physics.md §1).
    pub spin_torque: Statistics,
    /// Mean friction utilisation over the samples in contact: `|F_t|/(μ_max N)` with
    /// `μ_max = μ` (Stribeck: `μ_s`), the bristle `|z|` for the elastic-plastic law; 0
    /// when never in contact.
    pub friction_utilisation: f64,
    /// Mean slip in units of the law's `v_ε` (`mean(v)/v_ε`); `None` for the
    /// elastic-plastic law, which has no `v_ε`.
    pub slip_in_slip_scales: Option<f64>,
    /// Mean penetration relative to the clearance, `δ/C = mean|d|/C − 1`.
    pub penetration_ratio: f64,
    /// Share of the samples in contact on which the contact rolls by the sample's own
    /// friction (utilisation `≤ 1 − ε` and `|v| ≤ 2.3 v_ε`; elastic-plastic `|z| ≤ 1 − ε`):
    /// 0 in a circular whip, between 0 and 1 in a stick–slip whip (physics.md §4).
    pub rolling_fraction: f64,
    /// `ρ = −ω mean|d|/(ΩR)` (1 in whirl, below 1 in whip).
    pub rolling_ratio: f64,
    /// `|ω + ΩR/|d|| / (ΩR/|d|)` with the mean `|d|`: the rolling error.
    pub rolling_error: f64,
    /// Strongest line of the full spectrum of `d`.
    pub spectrum_peak: SpectrumPeak,
    /// The contact's state.
    pub regime: ContactRegime,
}

/// The analysis of a run over a window.
#[derive(Debug, Clone, PartialEq)]
pub struct RunAnalysis {
    /// Window start (s).
    pub window_start: f64,
    /// Window end (s).
    pub window_end: f64,
    /// Samples in the window.
    pub samples: usize,
    /// Mean spin (rad/s).
    pub mean_spin: f64,
    /// One per contact.
    pub contacts: Vec<ContactAnalysis>,
    /// The system state from the contact states.
    pub regime: Regime,
    /// Total mean spin torque `Σ_j sgn(Ω) R_j F_t,j` (N·m), positive = drives the spin.
    pub spin_torque: f64,
    /// For two or more contacts that touch: `(max ω_j − min ω_j)/max|ω_j|` over them.
    pub precession_spread: Option<f64>,
    /// For two or more contacts that touch: whether they share one precession
    /// (`precession_spread ≤` [`FREQUENCY_LOCK_TOLERANCE`]). When `false`, the phase of
    /// `d₂/d₁` is not a property of the orbit.
    pub precession_locked: Option<bool>,
    /// For two or more contacts: phase of `d₂/d₁` (rad, in (−π, π]) from the mean of
    /// `d₂ conj(d₁)` (0 cylindrical, π conical).
    pub phase_second_to_first: Option<f64>,
}

/// Fewest samples a window may hold.
pub const MIN_WINDOW_SAMPLES: usize = 16;

/// Analyses the recorded samples with `window_start ≤ t ≤ window_end`; `laws` (one per
/// contact, as given to the model: [`crate::EquationsOfMotion::contact_laws`]) decide
/// roll against slip (physics.md §4).
pub fn analyse(
    recorder: &Recorder,
    geometries: &[ContactGeometry],
    laws: &[ContactLaw],
    window_start: f64,
    window_end: f64,
) -> Result<RunAnalysis> {
    require_length(
        "contact geometries",
        recorder.contacts.len(),
        geometries.len(),
    )?;
    require_length("contact laws", recorder.contacts.len(), laws.len())?;
    let indices: Vec<usize> = (0..recorder.times.len())
        .filter(|&idx| recorder.times[idx] >= window_start && recorder.times[idx] <= window_end)
        .collect();
    if indices.len() < MIN_WINDOW_SAMPLES {
        return Err(DynamicsError::WindowTooShort {
            start: window_start,
            end: window_end,
            samples: indices.len(),
            required: MIN_WINDOW_SAMPLES,
        });
    }
    let mean_spin =
        indices.iter().map(|&idx| recorder.spins[idx]).sum::<f64>() / indices.len() as f64;
    let interval = (recorder.times[indices[indices.len() - 1]] - recorder.times[indices[0]])
        / (indices.len() - 1) as f64;
    let contacts: Vec<ContactAnalysis> = geometries
        .iter()
        .zip(laws)
        .zip(&recorder.contacts)
        .map(|((geometry, law), series)| {
            let window: Vec<ContactState> = indices.iter().map(|&idx| series[idx]).collect();
            analyse_contact(&window, geometry, law.friction(), mean_spin, interval)
        })
        .collect();
    let regime = Regime::of_analyses(&contacts);
    let spin_torque = contacts.iter().map(|c| c.spin_torque.mean).sum();
    let touching: Vec<f64> = contacts
        .iter()
        .filter(|c| c.regime.touches())
        .map(|c| c.mean_precession)
        .collect();
    let precession_spread = (touching.len() >= 2).then(|| {
        let max = touching.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = touching.iter().copied().fold(f64::INFINITY, f64::min);
        let scale = touching.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
        if scale > 0.0 {
            (max - min) / scale
        } else {
            0.0
        }
    });
    let precession_locked = precession_spread.map(|spread| spread <= FREQUENCY_LOCK_TOLERANCE);
    let phase_second_to_first = (recorder.contacts.len() >= 2).then(|| {
        let sum: Complex64 = indices
            .iter()
            .map(|&idx| {
                recorder.contacts[1][idx].displacement
                    * recorder.contacts[0][idx].displacement.conj()
            })
            .sum();
        sum.arg()
    });
    Ok(RunAnalysis {
        window_start,
        window_end,
        samples: indices.len(),
        mean_spin,
        contacts,
        regime,
        spin_torque,
        precession_spread,
        precession_locked,
        phase_second_to_first,
    })
}

fn analyse_contact(
    window: &[ContactState],
    geometry: &ContactGeometry,
    friction: &FrictionLaw,
    spin: f64,
    interval: f64,
) -> ContactAnalysis {
    let count = window.len() as f64;
    // Summed in sample order and divided by the count: `mean_precession` is the same
    // number it was before the range was kept.
    let precession = Statistics::of(window.iter().map(|state| {
        let norm = state.displacement.norm_sqr();
        if norm > 0.0 {
            (state.velocity / state.displacement).im
        } else {
            0.0
        }
    }));
    let mean_precession = precession.mean;
    let surface_speed = spin * geometry.radius;
    let mean_slip = window.iter().map(|state| state.slip_velocity).sum::<f64>() / count;
    let slip_ratio = mean_slip / surface_speed;
    let contact_fraction = window
        .iter()
        .filter(|state| state.normal_force > 0.0)
        .count() as f64
        / count;
    let displacement = Statistics::of(window.iter().map(|state| state.displacement.norm()));
    let normal_force = Statistics::of(window.iter().map(|state| state.normal_force));
    let friction_force = Statistics::of(window.iter().map(|state| state.friction_force));
    let drag_torque = Statistics::of(window.iter().map(|state| state.drag_torque));
    let spin_torque = Statistics::of(window.iter().map(|state| state.spin_torque));
    let penetration_ratio = displacement.mean / geometry.clearance - 1.0;
    // Friction utilisation over the samples in contact (physics.md §4).
    let (cone_scale, slip_scale) = match *friction {
        FrictionLaw::Tanh { slip_scale } | FrictionLaw::LinearSaturated { slip_scale } => {
            (1.0, Some(slip_scale))
        }
        FrictionLaw::Stribeck {
            slip_scale,
            static_to_kinetic,
            ..
        } => (static_to_kinetic, Some(slip_scale)),
        FrictionLaw::ElasticPlastic { .. } | FrictionLaw::Coulomb => (1.0, None),
    };
    // Set-valued Coulomb: the mode is exact (`bristle` carries it, 0 in stick), so a
    // sample rolls iff it sticks; no threshold on the slip.
    let coulomb = matches!(friction, FrictionLaw::Coulomb);
    let (utilisation_sum, in_contact, rolling_samples) = window
        .iter()
        .filter(|state| state.normal_force > 0.0)
        .fold((0.0, 0usize, 0usize), |(sum, count, rolling), state| {
            let limit = cone_scale * geometry.friction_coefficient * state.normal_force;
            let utilisation = match slip_scale {
                None if coulomb && limit > 0.0 => state.friction_force.abs() / limit,
                None if coulomb => 1.0,
                None => state.bristle.abs(),
                // No friction available: the contact is on its (zero) limit.
                Some(_) if limit <= 0.0 => 1.0,
                Some(_) => state.friction_force.abs() / limit,
            };
            let rolls = if coulomb {
                state.bristle == 0.0
            } else {
                utilisation <= 1.0 - ROLLING_CONE_MARGIN
                    && slip_scale.is_none_or(|scale| {
                        state.slip_velocity.abs() <= rolling_slip_scales() * scale
                    })
            };
            (sum + utilisation, count + 1, rolling + usize::from(rolls))
        });
    let rolling_fraction = if in_contact > 0 {
        rolling_samples as f64 / in_contact as f64
    } else {
        0.0
    };
    let friction_utilisation = if in_contact > 0 {
        utilisation_sum / in_contact as f64
    } else {
        0.0
    };
    let slip_in_slip_scales = slip_scale.map(|scale| mean_slip / scale);
    let rolling_ratio = -mean_precession * displacement.mean / surface_speed;
    let rolling_speed = surface_speed / displacement.mean;
    let rolling_error = (mean_precession + rolling_speed).abs() / rolling_speed.abs();
    let signal: Vec<Complex64> = window.iter().map(|state| state.displacement).collect();
    let spectrum_peak = spectrum_peak(&signal, interval);
    // Set-valued Coulomb: from the integrator's stick state, the share of the samples in
    // contact (uniform in time: the time fraction stuck, to one sample) on which the
    // contact sticks. A rolling orbit sticks on all but the samples at its switching
    // events; a stick-slip whip slips on a share of each cycle.
    let inside_cone = if coulomb {
        in_contact > 0 && rolling_fraction >= COULOMB_ROLLING_STICK_FRACTION
    } else {
        friction_utilisation <= 1.0 - ROLLING_CONE_MARGIN
    };
    let creeping = slip_in_slip_scales.is_none_or(|slips| slips.abs() <= rolling_slip_scales());
    let regime = if displacement.max < geometry.clearance && contact_fraction == 0.0 {
        ContactRegime::Open
    } else if contact_fraction < FULL_CONTACT_FRACTION {
        ContactRegime::Intermittent
    } else if inside_cone && creeping {
        ContactRegime::Rolling
    } else if mean_slip >= 0.0 {
        ContactRegime::SlippingForward
    } else {
        ContactRegime::SlippingBackward
    };
    ContactAnalysis {
        mean_precession,
        precession,
        slip_ratio,
        contact_fraction,
        displacement,
        normal_force,
        friction_force,
        drag_torque,
        spin_torque,
        friction_utilisation,
        slip_in_slip_scales,
        penetration_ratio,
        rolling_fraction,
        rolling_ratio,
        rolling_error,
        spectrum_peak,
        regime,
    }
}

/// In-place iterative radix-2 FFT, `X_k = Σ x_j e^{−2πijk/n}`; `n` a power of two.
pub fn fft_in_place(data: &mut [Complex64]) {
    let n = data.len();
    if n < 2 {
        return;
    }
    let mut swap_idx = 0;
    for idx in 1..n {
        let mut bit = n >> 1;
        while swap_idx & bit != 0 {
            swap_idx ^= bit;
            bit >>= 1;
        }
        swap_idx |= bit;
        if idx < swap_idx {
            data.swap(idx, swap_idx);
        }
    }
    let mut length = 2;
    while length <= n {
        let root = Complex64::from_polar(1.0, -2.0 * PI / length as f64);
        for start in (0..n).step_by(length) {
            let mut twiddle = Complex64::new(1.0, 0.0);
            for offset in 0..length / 2 {
                let even = data[start + offset];
                let odd = data[start + offset + length / 2] * twiddle;
                data[start + offset] = even + odd;
                data[start + offset + length / 2] = even - odd;
                twiddle *= root;
            }
        }
        length <<= 1;
    }
}

/// The signal with its mean removed and a Hann window applied, zero-padded to `padded`
/// samples (≥ `signal.len()`), and the window's sum (the amplitude normalisation: a line
/// `A e^{iωt}` on a bin has transform modulus `A × sum`). Shared by every spectrum here
/// and by the sweep's fixed-grid spectrum.
pub fn hann_windowed(signal: &[Complex64], padded: usize) -> (Vec<Complex64>, f64) {
    let n = signal.len();
    let mut data = vec![Complex64::new(0.0, 0.0); padded.max(n)];
    if n == 0 {
        return (data, 0.0);
    }
    let mean: Complex64 = signal.iter().sum::<Complex64>() / n as f64;
    let mut window_sum = 0.0;
    for (idx, value) in signal.iter().enumerate() {
        let weight = 0.5 - 0.5 * (2.0 * PI * idx as f64 / (n - 1).max(1) as f64).cos();
        window_sum += weight;
        data[idx] = (value - mean) * weight;
    }
    (data, window_sum)
}

/// Full spectrum of the complex signal `z` sampled every `interval` s: mean removed, Hann
/// window, zero-padded to 4× the next power of two, strongest bin refined by a parabola
/// through the log magnitudes of it and its neighbours (Gaussian interpolation; for a
/// Hann window its error is well below a tenth of a bin).
pub fn spectrum_peak(signal: &[Complex64], interval: f64) -> SpectrumPeak {
    let n = signal.len();
    let padded = 4 * n.next_power_of_two();
    let (mut data, window_sum) = hann_windowed(signal, padded);
    fft_in_place(&mut data);
    let (peak_bin, _) = data
        .iter()
        .enumerate()
        .fold((0, -1.0), |best, (idx, value)| {
            if value.norm() > best.1 {
                (idx, value.norm())
            } else {
                best
            }
        });
    let magnitude = |bin: usize| data[bin % padded].norm().max(f64::MIN_POSITIVE).ln();
    let below = magnitude(peak_bin + padded - 1);
    let centre = magnitude(peak_bin);
    let above = magnitude(peak_bin + 1);
    let curvature = below - 2.0 * centre + above;
    let offset = if curvature < 0.0 {
        (0.5 * (below - above) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let signed_bin = if peak_bin >= padded / 2 {
        peak_bin as f64 - padded as f64
    } else {
        peak_bin as f64
    };
    let resolution = 2.0 * PI / (padded as f64 * interval);
    let log_peak = centre - 0.25 * (below - above) * offset;
    SpectrumPeak {
        frequency: (signed_bin + offset) * resolution,
        amplitude: log_peak.exp() / window_sum.max(f64::MIN_POSITIVE),
        resolution,
    }
}

/// Full spectrum of a complex signal `z = x + iy` sampled every `interval` s
/// (physics.md §4): mean removed, Hann window, zero-padded to the next power of two, shifted so
/// frequencies run from `−π/interval` to `+π/interval`. Returns `(ω, |Z|)`: precession
/// frequencies in rad/s (negative = backward) and amplitudes normalised so a pure
/// `A e^{iωt}` on a bin shows `A` (m).
pub fn full_spectrum(signal: &[Complex64], interval: f64) -> (Vec<f64>, Vec<f64>) {
    let n = signal.len();
    if n < 2 || interval.is_nan() || interval <= 0.0 {
        return (Vec::new(), Vec::new());
    }
    let padded = n.next_power_of_two();
    let (mut data, window_sum) = hann_windowed(signal, padded);
    fft_in_place(&mut data);
    let resolution = 2.0 * PI / (padded as f64 * interval);
    let half = padded / 2;
    let mut frequencies = Vec::with_capacity(padded);
    let mut magnitudes = Vec::with_capacity(padded);
    for shifted in 0..padded {
        let bin = (shifted + half) % padded;
        let signed = if bin >= half {
            bin as f64 - padded as f64
        } else {
            bin as f64
        };
        frequencies.push(signed * resolution);
        magnitudes.push(data[bin].norm() / window_sum);
    }
    (frequencies, magnitudes)
}
