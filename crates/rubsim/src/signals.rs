//! SIGINT and SIGTERM: the state the binary's handler thread (`src/cli/signals.rs`,
//! signal-hook's safe iterator) shares with the pipelines. During `rubsim sweep` the
//! first signal stops new sweeps while the running ones finish and are persisted
//! ([`STOP`], handed to [`crate::sweep::execute`]); a second signal, or any signal during
//! another command, abandons the work in progress. Either way the process waits until no
//! output is half written ([`rub_io::quiesce_writes`]: no temporary file exists), says
//! what is kept and how to resume ([`set_resume_hint`]), and exits 128 + signal number
//! (130 for SIGINT, 143 for SIGTERM).

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::Mutex;

use signal_hook::consts::{SIGINT, SIGTERM};

/// Set by the first signal: start no new sweep.
pub static STOP: AtomicBool = AtomicBool::new(false);
/// The signal received (0 for none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// A sweep map is running: the first signal lets the running sweeps finish.
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// What is kept and how to resume, told when a signal abandons the run.
static RESUME_HINT: Mutex<String> = Mutex::new(String::new());

/// The signal's name for messages (`SIGINT`, `SIGTERM`).
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "signal",
    }
}

/// Records the arrival of `signal`. True when it is the first signal during a sweep map
/// ([`set_graceful`]): the running sweeps then finish and the process goes on; false
/// when the process is to stop now.
pub fn arrive(signal: i32) -> bool {
    let first = !STOP.swap(true, Ordering::SeqCst);
    SIGNAL.store(signal, Ordering::SeqCst);
    first && GRACEFUL.load(Ordering::SeqCst)
}

/// What is kept and how to resume, as last set by [`set_resume_hint`] (empty if never).
pub fn resume_hint() -> String {
    RESUME_HINT
        .lock()
        .map(|h| h.clone())
        .unwrap_or_else(|p| p.into_inner().clone())
}

/// Marks a sweep map as running (the first signal then lets running sweeps finish) or
/// no longer running.
pub fn set_graceful(on: bool) {
    GRACEFUL.store(on, Ordering::SeqCst);
}

/// Sets what a signal's message says is kept and how to resume.
pub fn set_resume_hint(hint: String) {
    match RESUME_HINT.lock() {
        Ok(mut h) => *h = hint,
        Err(p) => *p.into_inner() = hint,
    }
}

/// Sets the resume hint and returns the one it replaces.
pub fn replace_resume_hint(hint: String) -> String {
    let mut current = RESUME_HINT.lock().unwrap_or_else(|p| p.into_inner());
    std::mem::replace(&mut *current, hint)
}

/// The signal that stopped the run, if one did.
pub fn received() -> Option<(i32, &'static str)> {
    let signal = SIGNAL.load(Ordering::SeqCst);
    (signal != 0).then(|| (signal, name(signal)))
}

/// A run stopped by a signal: exit code `128 + signal`.
#[derive(Debug)]
pub struct Interrupted {
    /// Exit code.
    pub code: u8,
    /// What is kept and how to resume.
    pub message: String,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Interrupted {}
