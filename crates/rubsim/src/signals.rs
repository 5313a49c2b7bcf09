//! SIGINT and SIGTERM. A handler thread (signal-hook's safe iterator) turns them into
//! a clean stop. During `rubsim sweep` the first signal stops new sweeps while the
//! running ones finish and are persisted; a second signal, or any signal during another
//! command, abandons the work in progress. Either way the process waits until no output
//! is half written ([`rub_io::quiesce_writes`]: no temporary file exists), says what is
//! kept and how to resume, and exits 128 + signal number (130 for SIGINT, 143 for
//! SIGTERM).

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::Mutex;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Set by the first signal: start no new sweep.
pub static STOP: AtomicBool = AtomicBool::new(false);
/// The signal received (0 for none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// A sweep map is running: the first signal lets the running sweeps finish.
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// What is kept and how to resume, told when a signal abandons the run.
static RESUME_HINT: Mutex<String> = Mutex::new(String::new());

fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "signal",
    }
}

/// Starts the handler thread.
pub fn install() -> anyhow::Result<()> {
    let mut signals = Signals::new([SIGINT, SIGTERM])
        .map_err(|e| anyhow::anyhow!("installing the SIGINT/SIGTERM handler: {e}"))?;
    std::thread::spawn(move || {
        for signal in signals.forever() {
            let first = !STOP.swap(true, Ordering::SeqCst);
            SIGNAL.store(signal, Ordering::SeqCst);
            if first && GRACEFUL.load(Ordering::SeqCst) {
                eprintln!(
                    "rubsim: {} received: finishing the sweeps now running, starting no new \
                     one (send it again to abandon them)",
                    name(signal)
                );
                continue;
            }
            stop(signal);
        }
    });
    Ok(())
}

/// Waits until no output is being written, says what is kept and exits 128 + `signal`.
fn stop(signal: i32) -> ! {
    let _no_write_in_progress = rub_io::quiesce_writes();
    let hint = RESUME_HINT
        .lock()
        .map(|h| h.clone())
        .unwrap_or_else(|p| p.into_inner().clone());
    let hint = if hint.is_empty() {
        "no partial output file is left (outputs already renamed into place are complete)"
            .to_string()
    } else {
        hint
    };
    eprintln!("rubsim: {} received: stopped; {hint}", name(signal));
    std::process::exit(128 + signal);
}

/// For a command that returned after a signal arrived (the signal came during its last
/// write, and the handler thread has not exited yet): stops the same way, so the exit
/// code is 128 + signal, never success. Returns if no signal arrived.
pub fn stop_if_signalled() {
    if let Some((signal, _)) = received() {
        stop(signal);
    }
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
