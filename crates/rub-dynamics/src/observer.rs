//! Output through a trait: the simulation calls an [`Observer`] at the start, at every
//! uniform output sample, at every located contact onset and offset, and at the end.
//! [`Recorder`] is the in-memory implementation (decimated histories of the contact
//! states and of chosen physical coordinates); the binary's HDF5 writer is another.
//! Nothing here writes files or prints.

use crate::model::ContactState;
use crate::ode::{Method, SolverKind, StepStats};

/// What a run is, told once before the first sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunInfo {
    /// Generalised coordinates `n`.
    pub n_coordinates: usize,
    /// Physical real coordinates `N`.
    pub n_physical: usize,
    /// Contacts.
    pub n_contacts: usize,
    /// Start time (s).
    pub start_time: f64,
    /// End time (s).
    pub end_time: f64,
    /// Output sampling interval (s).
    pub sample_interval: f64,
    /// The method requested.
    pub method: Method,
}

/// One uniform output sample.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Time (s).
    pub time: f64,
    /// Spin `Ω` (rad/s).
    pub spin: f64,
    /// The integrated state `[q, q̇, z]` (generalised coordinates).
    pub state: &'a [f64],
    /// Physical displacement `q` (m, rad), full real coordinates.
    pub physical_displacement: &'a [f64],
    /// Each contact's state.
    pub contacts: &'a [ContactState],
}

/// Contact onset (`|d|` rises through `C`) or offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactEventKind {
    /// `|d| − C` went from negative to positive.
    Onset,
    /// `|d| − C` went from positive to negative.
    Offset,
}

/// A located contact event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Which contact.
    pub contact_idx: usize,
    /// Onset or offset.
    pub kind: ContactEventKind,
    /// Time of the root (s), from dense output.
    pub time: f64,
    /// Contact state at the root (interpolated).
    pub contact: ContactState,
}

/// The run summary handed to [`Observer::on_finish`] and returned by [`crate::simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationReport {
    /// Final time (s).
    pub final_time: f64,
    /// Final state `[q, q̇, z]`.
    pub final_state: Vec<f64>,
    /// Work done.
    pub stats: StepStats,
    /// The method requested.
    pub requested_method: Method,
    /// The integrator that finished the run.
    pub solver: SolverKind,
    /// When the automatic mode switched to the implicit method (s).
    pub switched_at: Option<f64>,
    /// What the automatic mode chose and why (the numbers that decided it); `None` for an
    /// explicitly requested method.
    pub method_reason: Option<String>,
    /// Reduction error at the contacts (dimensionless), if reduced.
    pub reduction_error: Option<f64>,
}

/// Receives a simulation's output.
pub trait Observer {
    /// Before the first sample.
    fn on_start(&mut self, _info: &RunInfo) {}
    /// At each uniform output sample, including the start.
    fn on_sample(&mut self, sample: &Sample<'_>);
    /// At each located contact onset and offset.
    fn on_event(&mut self, _event: &ContactEvent) {}
    /// After the last step.
    fn on_finish(&mut self, _report: &SimulationReport) {}
}

/// An observer that keeps nothing (for benchmarks).
#[derive(Debug, Clone, Copy, Default)]
pub struct NullObserver;

impl Observer for NullObserver {
    fn on_sample(&mut self, _sample: &Sample<'_>) {}
}

/// In-memory recorder: every `decimation`-th sample of the time, the spin, each contact's
/// state and the chosen physical coordinates; every contact event.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recorder {
    decimation: usize,
    coordinate_indices: Vec<usize>,
    seen: usize,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Spin at each sample (rad/s).
    pub spins: Vec<f64>,
    /// `contacts[contact_idx][sample_idx]`.
    pub contacts: Vec<Vec<ContactState>>,
    /// `coordinates[k][sample_idx]`: physical coordinate `coordinate_indices[k]`.
    pub coordinates: Vec<Vec<f64>>,
    /// Every located event.
    pub events: Vec<ContactEvent>,
    /// The report, once finished.
    pub report: Option<SimulationReport>,
}

impl Recorder {
    /// Keeps every `decimation`-th sample (`0` is taken as 1) and the physical coordinates
    /// listed (full real coordinate indices).
    pub fn new(decimation: usize, coordinate_indices: Vec<usize>) -> Self {
        Self {
            decimation: decimation.max(1),
            coordinates: vec![Vec::new(); coordinate_indices.len()],
            coordinate_indices,
            ..Self::default()
        }
    }

    /// Number of stored samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}

impl Observer for Recorder {
    fn on_start(&mut self, info: &RunInfo) {
        self.contacts = vec![Vec::new(); info.n_contacts];
    }

    fn on_sample(&mut self, sample: &Sample<'_>) {
        let keep = self.seen % self.decimation == 0;
        self.seen += 1;
        if !keep {
            return;
        }
        self.times.push(sample.time);
        self.spins.push(sample.spin);
        if self.contacts.len() != sample.contacts.len() {
            self.contacts = vec![Vec::new(); sample.contacts.len()];
        }
        for (series, state) in self.contacts.iter_mut().zip(sample.contacts) {
            series.push(*state);
        }
        for (series, &idx) in self.coordinates.iter_mut().zip(&self.coordinate_indices) {
            series.push(
                sample
                    .physical_displacement
                    .get(idx)
                    .copied()
                    .unwrap_or(f64::NAN),
            );
        }
    }

    fn on_event(&mut self, event: &ContactEvent) {
        self.events.push(*event);
    }

    fn on_finish(&mut self, report: &SimulationReport) {
        self.report = Some(report.clone());
    }
}
