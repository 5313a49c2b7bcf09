//! The entry point the CLI and the sweep call: integrate [`EquationsOfMotion`] from an
//! initial state and feed an [`Observer`]. Separates the validated model, the integrated
//! state (returned in the report), the integrator's scratch (inside [`crate::ode`]) and
//! the output (the observer). No IO.

use num_complex::Complex64;

use crate::error::{DynamicsError, Result};
use crate::model::{ContactState, EquationsOfMotion};
use crate::observer::{
    ContactEvent, ContactEventKind, Observer, RunInfo, Sample, SimulationReport,
};
use crate::ode::{integrate, IntegratorOptions, OdeSystem, StepSink};

/// Time span and integrator options of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSettings {
    /// Start time (s).
    pub start_time: f64,
    /// End time (s), > `start_time`.
    pub end_time: f64,
    /// Integrator options (method, tolerances, output interval).
    pub integrator: IntegratorOptions,
}

/// Adapts the generic driver's output to an [`Observer`], computing contact states and
/// physical displacements at the samples (buffers allocated once, before the run).
struct ObserverSink<'a, O: Observer> {
    model: EquationsOfMotion,
    observer: &'a mut O,
    contacts: Vec<ContactState>,
    physical: Vec<f64>,
}

impl<O: Observer> StepSink for ObserverSink<'_, O> {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        self.model.contact_states(time, state, &mut self.contacts);
        self.model.physical_displacement(state, &mut self.physical);
        let (spin, _, _) = self.model.spin_profile().evaluate(time);
        self.observer.on_sample(&Sample {
            time,
            spin,
            state,
            physical_displacement: &self.physical,
            contacts: &self.contacts,
        });
    }

    fn on_event(&mut self, event_idx: usize, rising: bool, time: f64, state: &[f64]) {
        self.model.contact_states(time, state, &mut self.contacts);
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

/// Integrates the model from `initial_state` (`[q, q̇, z]`, see
/// [`EquationsOfMotion::state_from_physical`]) over the settings' span. A model with
/// set-valued Coulomb contacts goes to the event-driven stick–slip integrator
/// ([`crate::stick_slip::simulate_coulomb`]).
pub fn simulate<O: Observer>(
    model: &mut EquationsOfMotion,
    initial_state: &[f64],
    settings: &SimulationSettings,
    observer: &mut O,
) -> Result<SimulationReport> {
    if crate::stick_slip::has_coulomb_contacts(model) {
        return crate::stick_slip::simulate_coulomb(model, initial_state, settings, observer)
            .map(|(report, _)| report);
    }
    if initial_state.len() != model.dimension() {
        return Err(DynamicsError::WrongLength {
            what: "initial state [q, q̇, z]".into(),
            expected: model.dimension(),
            got: initial_state.len(),
        });
    }
    observer.on_start(&RunInfo {
        n_coordinates: model.n_coordinates(),
        n_physical: model.n_physical(),
        n_contacts: model.n_contacts(),
        start_time: settings.start_time,
        end_time: settings.end_time,
        sample_interval: settings.integrator.sample_interval,
        method: settings.integrator.method,
    });
    let mut sink = ObserverSink {
        model: model.clone(),
        contacts: vec![ContactState::default(); model.n_contacts()],
        physical: vec![0.0; model.n_physical()],
        observer,
    };
    let integration = integrate(
        model,
        settings.start_time,
        initial_state,
        settings.end_time,
        &settings.integrator,
        &mut sink,
    )?;
    let report = SimulationReport {
        final_time: integration.time,
        final_state: integration.state,
        stats: integration.stats,
        requested_method: settings.integrator.method,
        solver: integration.solver,
        switched_at: integration.switched_at,
        method_reason: integration.method_reason,
        reduction_error: model.reduction_error(),
    };
    sink.observer.on_finish(&report);
    Ok(report)
}

/// Helper for initial conditions: the physical state of a circular orbit
/// `z_k(t) = a_k e^{iωt}` at `t = 0` of complex lateral amplitudes `a_k` (m) placed on the
/// real coordinate pairs `(x_k, y_k) = (re, im)`, velocities `iω a_k`. `pairs[k] = (x index,
/// y index)` in full real coordinates.
pub fn circular_orbit_state(
    n_physical: usize,
    pairs: &[(usize, usize)],
    amplitudes: &[Complex64],
    precession: f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut displacement = vec![0.0; n_physical];
    let mut velocity = vec![0.0; n_physical];
    for (&(x_idx, y_idx), amplitude) in pairs.iter().zip(amplitudes) {
        let rate = Complex64::new(0.0, precession) * amplitude;
        displacement[x_idx] = amplitude.re;
        displacement[y_idx] = amplitude.im;
        velocity[x_idx] = rate.re;
        velocity[y_idx] = rate.im;
    }
    (displacement, velocity)
}
