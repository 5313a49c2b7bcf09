//! Output through a trait: the simulation calls an [`Observer`] at the start, at every
//! uniform output sample, at every located contact onset and offset, and at the end.
//! [`Recorder`] is the in-memory implementation (decimated histories of the contact
//! states and of chosen physical coordinates); the binary's HDF5 writer is another.
//! [`ObserverSink`] is the one adapter from the integrators' output to an observer, for
//! the prescribed spin, the free spin and the stick–slip runs of both (each a
//! [`SampleSource`]). Nothing here writes files or prints.

use crate::model::{ContactState, EquationsOfMotion};
use crate::ode::{Integration, Method, SolverKind, StepSink, StepStats};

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

impl SimulationReport {
    /// The report of a finished `integration` of `model` (its reduction error) run with
    /// `requested_method`.
    pub(crate) fn of(
        integration: Integration,
        requested_method: Method,
        model: &EquationsOfMotion,
    ) -> Self {
        Self {
            final_time: integration.time,
            final_state: integration.state,
            stats: integration.stats,
            requested_method,
            solver: integration.solver,
            switched_at: integration.switched_at,
            method_reason: integration.method_reason,
            reduction_error: model.reduction_error(),
        }
    }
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

/// What [`ObserverSink`] reads of a run at a sample or an event: the lateral equations,
/// and the contact states with the spin at `(t, y)`.
pub(crate) trait SampleSource {
    /// The lateral equations (sizes and the physical displacement).
    fn equations(&self) -> &EquationsOfMotion;
    /// Fills `contacts` (one per model contact) at `(t, y)` and returns `Ω` (rad/s).
    fn contact_states(&mut self, time: f64, state: &[f64], contacts: &mut [ContactState]) -> f64;
}

/// Adapts the generic driver's output to an [`Observer`]: contact states, spin and
/// physical displacement at the samples, contact states at the events, read from the
/// source (buffers allocated once, before the run).
pub(crate) struct ObserverSink<'a, S: SampleSource, O: Observer> {
    source: S,
    /// The observer fed.
    pub observer: &'a mut O,
    contacts: Vec<ContactState>,
    physical: Vec<f64>,
}

impl<'a, S: SampleSource, O: Observer> ObserverSink<'a, S, O> {
    /// A sink feeding `observer` from `source`.
    pub fn new(source: S, observer: &'a mut O) -> Self {
        let model = source.equations();
        Self {
            contacts: vec![ContactState::default(); model.n_contacts()],
            physical: vec![0.0; model.n_physical()],
            source,
            observer,
        }
    }

    /// The source's lateral equations.
    pub fn source_equations(&self) -> &EquationsOfMotion {
        self.source.equations()
    }
}

impl<S: SampleSource, O: Observer> StepSink for ObserverSink<'_, S, O> {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        let spin = self.source.contact_states(time, state, &mut self.contacts);
        self.source
            .equations()
            .physical_displacement(state, &mut self.physical);
        self.observer.on_sample(&Sample {
            time,
            spin,
            state,
            physical_displacement: &self.physical,
            contacts: &self.contacts,
        });
    }

    fn on_event(&mut self, event_idx: usize, rising: bool, time: f64, state: &[f64]) {
        self.source.contact_states(time, state, &mut self.contacts);
        self.observer.on_event(&ContactEvent {
            contact_idx: event_idx,
            kind: if rising {
                ContactEventKind::Onset
            } else {
                ContactEventKind::Offset
            },
            time,
            contact: self.contacts[event_idx],
        });
    }
}
