//! Graceful stops: the first SIGINT or SIGTERM asks the run to stop at the next generation
//! boundary ([`StopRequest::signal`] is polled between generations); a second one ends the
//! process at once with exit code 130 (SIGINT) or 143 (SIGTERM).
//!
//! The handlers only set atomics (through `signal-hook`, which keeps the handlers
//! async-signal-safe); nothing is written from a signal handler. Ending at once on the second
//! signal loses nothing that was finished: journal lines are fsynced per generation and every
//! other file is written atomically (a leftover temporary file is removed by the next run).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use signal_hook::consts::signal::{SIGINT, SIGTERM};
use signal_hook::flag;

/// A signal that asks the run to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSignal {
    /// SIGINT (Ctrl-C).
    Interrupt,
    /// SIGTERM (`kill`, Slurm at its time limit or on preemption).
    Terminate,
}

impl StopSignal {
    /// The signal's number.
    fn number(self) -> i32 {
        match self {
            StopSignal::Interrupt => SIGINT,
            StopSignal::Terminate => SIGTERM,
        }
    }

    /// The exit code of a process it stopped: 128 + the signal's number (130, 143), as a shell
    /// reports a process killed by it.
    pub fn exit_code(self) -> u8 {
        // SIGINT = 2 and SIGTERM = 15 on every Unix.
        (128 + self.number()) as u8
    }

    /// Its name, `SIGINT` or `SIGTERM`.
    pub fn name(self) -> &'static str {
        match self {
            StopSignal::Interrupt => "SIGINT",
            StopSignal::Terminate => "SIGTERM",
        }
    }
}

/// Whether a stop was asked for, and by which signal; cheap to clone (shared atomics).
#[derive(Debug, Clone)]
pub struct StopRequest {
    /// Set by the first signal; arms the immediate exit on the second.
    requested: Arc<AtomicBool>,
    /// The number of the first signal that came.
    first: Arc<AtomicUsize>,
}

impl StopRequest {
    /// Installs the handlers of SIGINT and SIGTERM for the rest of the process.
    pub fn install() -> std::io::Result<StopRequest> {
        let stop = StopRequest {
            requested: Arc::new(AtomicBool::new(false)),
            first: Arc::new(AtomicUsize::new(0)),
        };
        for s in [StopSignal::Interrupt, StopSignal::Terminate] {
            let n = s.number();
            // Order matters: the exit is armed only once an earlier signal set `requested`.
            flag::register_conditional_shutdown(n, i32::from(s.exit_code()), stop.requested.clone())?;
            // Only the first signal gets here: a later one exits in the action above.
            flag::register_usize(n, stop.first.clone(), n as usize)?;
            flag::register(n, stop.requested.clone())?;
        }
        Ok(stop)
    }

    /// The signal that asked for a stop, if one came.
    pub fn signal(&self) -> Option<StopSignal> {
        if !self.requested.load(Ordering::SeqCst) {
            return None;
        }
        match self.first.load(Ordering::SeqCst) {
            n if n == SIGTERM as usize => Some(StopSignal::Terminate),
            _ => Some(StopSignal::Interrupt),
        }
    }
}

/// `path` as one shell word: as it is when it needs no quoting, else in single quotes.
pub fn shell_word(path: &str) -> String {
    let plain = !path.is_empty()
        && path
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-./+,:@%".contains(c));
    if plain {
        path.to_string()
    } else {
        format!("'{}'", path.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_are_128_plus_the_signal() {
        assert_eq!(StopSignal::Interrupt.exit_code(), 130);
        assert_eq!(StopSignal::Terminate.exit_code(), 143);
    }

    #[test]
    fn shell_words() {
        assert_eq!(shell_word("runs/human-head-seed1"), "runs/human-head-seed1");
        assert_eq!(shell_word("my runs/a"), "'my runs/a'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
        assert_eq!(shell_word(""), "''");
    }
}
