//! The recovery of a failed integration: fresh starts of the failed method from the last
//! accepted state ([`MAX_RESTARTS`]), then the other methods in turn ([`fallbacks`]), and
//! the notes that say what was done.

use crate::driver::{run_method, Driver, RunEnd};
use crate::error::{OdeError, Result};
use crate::options::{IntegratorOptions, SolverKind};
use crate::stats::StepStats;
use crate::traits::{OdeSystem, StepSink};

/// Fresh starts of one method after a failure, each granted only when the method got
/// past the time of its previous failure; after that (or when it failed again where it
/// failed before) the run moves on to the next method of [`fallbacks`].
pub const MAX_RESTARTS: usize = 4;

/// The methods tried, in turn, once `kind` has failed for good: an implicit method hands
/// over to the other implicit one, then to DP5 (a step collapse of an implicit method is
/// often a kink its error estimate cannot pass, which the explicit method steps across);
/// DP5 hands over to the implicit methods (its step collapses under stiffness).
pub fn fallbacks(kind: SolverKind) -> &'static [SolverKind] {
    match kind {
        SolverKind::Bdf => &[SolverKind::Rodas, SolverKind::DormandPrince],
        SolverKind::Rodas => &[SolverKind::Bdf, SolverKind::DormandPrince],
        SolverKind::DormandPrince => &[SolverKind::Rodas, SolverKind::Bdf],
        SolverKind::GeneralizedAlpha => &[
            SolverKind::Bdf,
            SolverKind::Rodas,
            SolverKind::DormandPrince,
        ],
        SolverKind::Radau => &[
            SolverKind::Bdf,
            SolverKind::Rodas,
            SolverKind::DormandPrince,
        ],
    }
}

/// Failures that a fresh start or another method may get past (not a spent step budget,
/// which every method of the run shares, nor a bad argument).
fn recoverable(error: &OdeError) -> bool {
    matches!(
        error,
        OdeError::StepSizeCollapse { .. }
            | OdeError::TooManyRejections { .. }
            | OdeError::NonFiniteState { .. }
            | OdeError::SingularIterationMatrix { .. }
    )
}

/// The recovery of [`integrate`]: restarts and method switches from the last accepted
/// state, and the notes that say what was done.
pub(crate) struct Recovery {
    enabled: bool,
    options: IntegratorOptions,
    /// The method the run started with (for the notes of an explicitly requested one).
    requested: Option<SolverKind>,
    /// One sentence per restart or switch, in order.
    notes: Vec<String>,
}

impl Recovery {
    pub(crate) fn new(enabled: bool, options: &IntegratorOptions) -> Self {
        Self {
            enabled,
            options: *options,
            requested: None,
            notes: Vec::new(),
        }
    }

    /// Takes the outcome of `kind`'s run; on a recoverable failure restarts it and then
    /// runs the [`fallbacks`] from the driver's last accepted state until one reaches the
    /// end. Returns the method that finished.
    pub(crate) fn finish<S: OdeSystem, K: StepSink>(
        &mut self,
        outcome: Result<RunEnd>,
        kind: SolverKind,
        driver: &mut Driver,
        system: &mut S,
        sink: &mut K,
        stats: &mut StepStats,
    ) -> Result<SolverKind> {
        self.requested.get_or_insert(kind);
        let mut error = match outcome {
            Ok(_) => return Ok(kind),
            Err(error) if self.enabled && recoverable(&error) => error,
            Err(error) => return Err(error),
        };
        let mut current = kind;
        let mut chain = fallbacks(kind).iter().copied();
        let mut restarts = 0;
        let mut failed_at = f64::NEG_INFINITY;
        let mut failures = Vec::new();
        loop {
            let at = driver.time;
            if restarts < MAX_RESTARTS && at > failed_at {
                restarts += 1;
                failed_at = at;
                let fresh = match current {
                    SolverKind::Bdf => " at order 1 with a fresh Jacobian",
                    SolverKind::DormandPrince => "",
                    _ => " with a fresh Jacobian",
                };
                self.notes.push(format!(
                    "{error}; {} restarted from t = {at} s{fresh}",
                    current.name()
                ));
            } else {
                failures.push(error.to_string());
                let Some(next) = chain.next() else {
                    return Err(OdeError::AllMethodsFailed {
                        time: at,
                        end_time: driver.end_time,
                        failures: failures.join("; "),
                        stats: *stats,
                    });
                };
                self.notes
                    .push(format!("{error}; {} from t = {at} s", next.name()));
                current = next;
                restarts = 0;
                failed_at = f64::NEG_INFINITY;
            }
            // A fresh step-size guess at the restart state.
            driver.step = 0.0;
            match self.run(current, driver, system, sink, stats) {
                Ok(()) => return Ok(current),
                Err(next_error) if recoverable(&next_error) => error = next_error,
                Err(next_error) => return Err(next_error),
            }
        }
    }

    /// One run of `kind` from the driver's state to the end (no stiffness test).
    fn run<S: OdeSystem, K: StepSink>(
        &self,
        kind: SolverKind,
        driver: &mut Driver,
        system: &mut S,
        sink: &mut K,
        stats: &mut StepStats,
    ) -> Result<()> {
        run_method(kind, &self.options, driver, system, sink, stats, false)?;
        Ok(())
    }

    /// `reason` with the notes of every restart and switch appended; when the method was
    /// requested (no reason), the notes after its name.
    pub(crate) fn annotate(&self, reason: Option<String>) -> Option<String> {
        if self.notes.is_empty() {
            return reason;
        }
        let notes = self.notes.join("; ");
        Some(match reason {
            Some(reason) => format!("{reason}; recovered: {notes}"),
            None => format!(
                "{}: requested; recovered: {notes}",
                self.requested.map_or("", |kind| kind.name())
            ),
        })
    }
}
