//! Mode tracking across spin for Campbell diagrams: each line follows one mode by
//! mode-shape correlation (the modal assurance criterion, MAC), not by sorting
//! frequencies, so lines cross where modes cross and a mode that appears or vanishes
//! (a root that becomes overdamped, a spin whose solve failed) does not shift the
//! others. Labels come from the orbit at the mode's dominant station (physics.md §1:
//! forward is the sense of the spin).
//!
//! `MAC(φ, ψ) = |φᴴψ|² / (|φ|²|ψ|²)`: 1 for the same shape, 0 for orthogonal ones.
//! Between consecutive spins each line is matched to the mode of highest score
//! `MAC − FREQUENCY_WEIGHT·|Δω|/max(|ω|)`, greedily from the best pair down; the
//! frequency term only separates shapes the MAC cannot (the equal shapes of a
//! forward/backward pair of the complex form at `Ω = 0`). A pair scoring below
//! `MIN_MAC` is not matched: the mode starts a line of its own. This module does no IO.

use num_complex::Complex64;

use crate::modal::{Mode, WhirlDirection};

/// Below this MAC two shapes are different modes.
pub const MIN_MAC: f64 = 0.1;

/// Weight of the relative frequency difference in the matching score.
const FREQUENCY_WEIGHT: f64 = 0.1;

/// `|minor/major|` of the orbit at the dominant station below which a mode is
/// `Mixed` (near-linear: its forward and backward content are within 5 % of each
/// other in amplitude, `(|F| − |B|)/(|F| + |B|) < 0.05`).
pub const MIXED_ELLIPTICITY: f64 = 0.05;

/// Label of one point of a tracked Campbell line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackLabel {
    /// The orbit at the dominant station turns with the spin.
    Forward,
    /// Against the spin.
    Backward,
    /// A near-linear orbit (`|minor/major| < MIXED_ELLIPTICITY`): anisotropic supports
    /// at low spin, where neither sense dominates. The real form's `Indeterminate`
    /// modes (forward and backward content equal) are of this kind.
    Mixed,
    /// Not oscillatory (overdamped, `ζ ≥ OVERDAMPED_RATIO`): no whirl sense to
    /// draw, so a neutral colour.
    Neutral,
    /// A mode of a non-rotating model (the stator alone): no whirl sense.
    Stationary,
}

impl TrackLabel {
    /// Code stored in files: 1 forward, −1 backward, 3 mixed, 0 neutral, 4 stationary
    /// (1, −1 and 0 as the `direction` codes).
    pub fn code(self) -> f64 {
        match self {
            TrackLabel::Forward => 1.0,
            TrackLabel::Backward => -1.0,
            TrackLabel::Mixed => 3.0,
            TrackLabel::Neutral => 0.0,
            TrackLabel::Stationary => 4.0,
        }
    }

    /// Label of a mode (of a rotating model).
    pub fn of(mode: &Mode) -> Self {
        match mode.direction {
            WhirlDirection::NonOscillatory => TrackLabel::Neutral,
            _ if mode.ellipticity.abs() < MIXED_ELLIPTICITY => TrackLabel::Mixed,
            _ if mode.ellipticity > 0.0 => TrackLabel::Forward,
            _ => TrackLabel::Backward,
        }
    }
}

/// The tracked lines of a Campbell diagram.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tracks {
    /// `mode_index[spin][line]`: the index into that spin's modes of the line's mode,
    /// `None` where the line has no mode (before it starts, after it ends, at a
    /// missing spin).
    pub mode_index: Vec<Vec<Option<usize>>>,
    /// Number of lines.
    pub n_lines: usize,
}

/// Whether a mode is drawn as a line: it has a frequency (`|Im λ| > 0` beyond
/// rounding, so rigid-body and real roots are left out) and, in the real form, is the
/// `Im λ > 0` one of its conjugate pair (the form keeps only that one).
pub(crate) fn has_frequency(mode: &Mode) -> bool {
    mode.eigenvalue.im.abs() > 1e-9 * mode.eigenvalue.norm() && mode.eigenvalue.norm() > 0.0
}

fn mac(a: &[Complex64], b: &[Complex64]) -> f64 {
    let dot: Complex64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if na > 0.0 && nb > 0.0 {
        dot.norm_sqr() / (na * nb)
    } else {
        0.0
    }
}

/// Tracks lines through `modes[spin]` with their shapes `shapes[spin][mode]` (any
/// fixed coordinates; empty rows at missing spins). A line keeps its last shape over
/// spins where it has no mode.
pub fn track(modes: &[Vec<Mode>], shapes: &[Vec<Vec<Complex64>>]) -> Tracks {
    // Each line: its last shape and signed frequency.
    let mut lines: Vec<(Vec<Complex64>, f64)> = Vec::new();
    let mut rows: Vec<Vec<Option<usize>>> = Vec::with_capacity(modes.len());
    for (row_modes, row_shapes) in modes.iter().zip(shapes) {
        let candidates: Vec<usize> = (0..row_modes.len())
            .filter(|&idx| has_frequency(&row_modes[idx]))
            .collect();
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (line, (shape, frequency)) in lines.iter().enumerate() {
            for &candidate in &candidates {
                let correlation = mac(shape, &row_shapes[candidate]);
                if correlation < MIN_MAC {
                    continue;
                }
                let other = row_modes[candidate].eigenvalue.im;
                let scale = frequency.abs().max(other.abs()).max(f64::MIN_POSITIVE);
                let score = correlation - FREQUENCY_WEIGHT * (frequency - other).abs() / scale;
                pairs.push((score, line, candidate));
            }
        }
        // Best pair first; ties broken by line then mode index, so the result does not
        // depend on the sort's stability.
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut row = vec![None; lines.len()];
        let mut taken = vec![false; row_modes.len()];
        for (_, line, candidate) in pairs {
            if row[line].is_none() && !taken[candidate] {
                row[line] = Some(candidate);
                taken[candidate] = true;
            }
        }
        for (line, entry) in row.iter().enumerate() {
            if let Some(candidate) = entry {
                lines[line] = (
                    row_shapes[*candidate].clone(),
                    row_modes[*candidate].eigenvalue.im,
                );
            }
        }
        // Unmatched modes start lines, lowest frequency first.
        let mut fresh: Vec<usize> = candidates.into_iter().filter(|&c| !taken[c]).collect();
        fresh.sort_by(|&a, &b| {
            row_modes[a]
                .damped_frequency()
                .total_cmp(&row_modes[b].damped_frequency())
                .then(a.cmp(&b))
        });
        for candidate in fresh {
            lines.push((
                row_shapes[candidate].clone(),
                row_modes[candidate].eigenvalue.im,
            ));
            row.push(Some(candidate));
        }
        rows.push(row);
    }
    let n_lines = lines.len();
    for row in &mut rows {
        row.resize(n_lines, None);
    }
    Tracks {
        mode_index: rows,
        n_lines,
    }
}
