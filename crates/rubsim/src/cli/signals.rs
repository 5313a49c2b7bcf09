//! The SIGINT/SIGTERM handler of the `rubsim` binary: a thread (signal-hook's safe
//! iterator) that records each signal in [`rubsim::signals`], lets the running sweeps of
//! a map finish on the first one, and otherwise waits until no output is half written,
//! says what is kept and how to resume, and exits 128 + signal number.

use rubsim::signals::{arrive, name, received, resume_hint};
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Starts the handler thread.
pub fn install() -> anyhow::Result<()> {
    let mut signals = Signals::new([SIGINT, SIGTERM])
        .map_err(|e| anyhow::anyhow!("installing the SIGINT/SIGTERM handler: {e}"))?;
    std::thread::spawn(move || {
        for signal in signals.forever() {
            if arrive(signal) {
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
    let hint = resume_hint();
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
