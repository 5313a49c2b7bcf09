//! The entry point the CLI and the sweep call: integrate [`EquationsOfMotion`] from an
//! initial state and feed an [`Observer`]. Separates the validated model, the integrated
//! state (returned in the report), the integrator's scratch (inside [`crate::ode`]) and
//! the output (the observer). No IO.

use num_complex::Complex64;

use crate::error::{require_length, Result};
use crate::model::EquationsOfMotion;
use crate::observer::{Observer, ObserverSink, RunInfo, SampleSource, SimulationReport};
use crate::ode::{integrate, IntegratorOptions, OdeSystem};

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

impl SimulationSettings {
    /// What a run of `model` over these settings is, for [`Observer::on_start`].
    pub(crate) fn run_info(&self, model: &EquationsOfMotion) -> RunInfo {
        RunInfo {
            n_coordinates: model.n_coordinates(),
            n_physical: model.n_physical(),
            n_contacts: model.n_contacts(),
            start_time: self.start_time,
            end_time: self.end_time,
            sample_interval: self.integrator.sample_interval,
            method: self.integrator.method,
        }
    }
}

/// Integrates `system` from `initial_state` over the settings' span with the settings'
/// integrator, feeding `observer` through an [`ObserverSink`] over `source` (the
/// prescribed or the free spin, smooth contact laws): start, samples, events, finish.
pub(crate) fn observed_run<Y: OdeSystem, S: SampleSource, O: Observer>(
    system: &mut Y,
    source: S,
    initial_state: &[f64],
    settings: &SimulationSettings,
    observer: &mut O,
) -> Result<SimulationReport> {
    observer.on_start(&settings.run_info(source.equations()));
    let mut sink = ObserverSink::new(source, observer);
    let integration = integrate(
        system,
        settings.start_time,
        initial_state,
        settings.end_time,
        &settings.integrator,
        &mut sink,
    )?;
    let report = SimulationReport::of(
        integration,
        settings.integrator.method,
        sink.source_equations(),
    );
    sink.observer.on_finish(&report);
    Ok(report)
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
    require_length(
        "initial state [q, q̇, z]",
        model.dimension(),
        initial_state.len(),
    )?;
    let source = model.clone();
    observed_run(model, source, initial_state, settings, observer)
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
