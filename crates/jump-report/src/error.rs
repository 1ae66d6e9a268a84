//! [`Error`]: everything that can go wrong reading or writing a run folder, each kind with the
//! exit code a program should end with ([`Error::exit_code`]).

use crate::export::{CsvError, LockError, RunDirError, StoError};
use jump_opt::cmaes_driver::DriverError;
use jump_opt::journal::JournalError;
use jump_opt::rollout::JumpError;
use std::path::PathBuf;

/// Exit code of a failure that is not the user's input's fault.
pub const EXIT_FAILURE: u8 = 1;
/// Exit code of bad input: a model file, flags, parameters, a run folder in use or damaged.
pub const EXIT_INPUT: u8 = 2;
/// Exit code of an optimisation in which every evaluation failed: the run folder is written
/// (its result.json lists why they failed), but nothing in it is a jump.
pub const EXIT_NOTHING_SUCCEEDED: u8 = 3;

/// An error of jump-report. The message names the file, the field or the item at fault and
/// what would fix it.
///
/// ```
/// use jump_report::Error;
/// let e = Error::Input("--sigma -1: use a step size in (0, 10]".into());
/// assert_eq!(e.exit_code(), jump_report::error::EXIT_INPUT);
/// assert_eq!(e.to_string(), "--sigma -1: use a step size in (0, 10]");
/// ```
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input (flags, a file's contents, a run folder that cannot be used), with its fix.
    #[error("{0}")]
    Input(String),
    /// A model that does not load.
    #[error(transparent)]
    Model(#[from] strand_sim::ModelError),
    /// A run folder that cannot be created or reused.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// A run folder's lock.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// The journal (a damaged line other than the last is bad input).
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// Replaying a rollout failed.
    #[error(transparent)]
    Rollout(#[from] JumpError),
    /// The optimisation failed.
    #[error("optimisation failed")]
    Optimize(#[source] DriverError),
    /// Every evaluation of an optimisation failed.
    #[error(
        "nothing succeeded: all {evaluations} evaluations failed, so no jump was simulated; \
         {} lists why (result.json `failures`; replay one with `jump simulate --from {} --failure \
         KIND`)",
        .dir.display(),
        .dir.display()
    )]
    NothingSucceeded {
        /// Evaluations made.
        evaluations: usize,
        /// The run folder.
        dir: PathBuf,
    },
    /// A CSV value could not be written.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// An OpenSim Storage file could not be written.
    #[error(transparent)]
    Sto(#[from] StoError),
    /// A file could not be written (or a folder made).
    #[error("{what} {}", .path.display())]
    Write {
        /// What was being done, e.g. `writing`.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A record could not be serialised.
    #[error("serialising {what}")]
    Serialize {
        /// The record, e.g. `result.json`.
        what: String,
        /// The cause.
        #[source]
        source: serde_json::Error,
    },
}

impl Error {
    /// The exit code a program should end with: [`EXIT_INPUT`] for bad input (a model, a
    /// flag, a file's contents, a run folder in use or damaged), [`EXIT_NOTHING_SUCCEEDED`]
    /// when every evaluation failed, [`EXIT_FAILURE`] otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) | Error::Model(_) | Error::RunDir(_) | Error::Lock(_) => EXIT_INPUT,
            Error::Journal(JournalError::Parse { .. }) => EXIT_INPUT,
            Error::NothingSucceeded { .. } => EXIT_NOTHING_SUCCEEDED,
            Error::Journal(_)
            | Error::Rollout(_)
            | Error::Optimize(_)
            | Error::Csv(_)
            | Error::Sto(_)
            | Error::Write { .. }
            | Error::Serialize { .. } => EXIT_FAILURE,
        }
    }

    /// An [`Error::Write`] of `path`.
    pub fn writing(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Write {
            what: "writing",
            path: path.into(),
            source,
        }
    }
}

/// The result type of jump-report.
pub type Result<T, E = Error> = std::result::Result<T, E>;
