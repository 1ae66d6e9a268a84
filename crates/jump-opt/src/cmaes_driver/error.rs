//! [`DriverError`]: everything that can stop a run.

use thiserror::Error;

use crate::journal::JournalError;

/// Errors of a run ([`Optimizer`](super::Optimizer)).
#[derive(Debug, Error)]
pub enum DriverError {
    /// A setting is out of range.
    #[error("invalid CMA-ES settings: {0}")]
    InvalidSettings(String),
    /// `x0` does not match the objective's dimension.
    #[error("x0 has {got} values but the objective has dimension {expected}")]
    DimensionMismatch {
        /// `objective.dim()`.
        expected: usize,
        /// `x0.len()`.
        got: usize,
    },
    /// The objective has dimension 0.
    #[error("the objective has dimension 0; nothing to optimise")]
    ZeroDimension,
    /// A start value is NaN or infinite.
    #[error("x0[{index}] is not finite ({value})")]
    NonFiniteStart {
        /// Index into `x0`.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A start value lies outside [`CmaesSettings::bounds`](super::CmaesSettings::bounds).
    #[error("x0[{index}] = {value} lies outside the bounds [{lower}, {upper}]")]
    StartOutsideBounds {
        /// Index into `x0`.
        index: usize,
        /// The offending value.
        value: f64,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
    /// The rayon pool could not be built.
    #[error("could not build a pool of {threads} threads: {message}")]
    ThreadPool {
        /// Requested threads.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// `cmaes` rejected its options.
    #[error("cmaes rejected the options: {0}")]
    Cmaes(String),
    /// A journal line for replay has a different number of fitness values than the population
    /// of the generation it is replayed into.
    #[error(
        "journal generation {generation} has {found} fitness values but the population is \
         {expected}: the journal was made with other settings"
    )]
    SampleCountMismatch {
        /// Generation of the line.
        generation: usize,
        /// Population of the generation being replayed.
        expected: usize,
        /// Values in the journal line.
        found: usize,
    },
    /// A journal line does not fit the run being rebuilt.
    #[error("replaying journal generation {generation}: {reason}")]
    ReplayMismatch {
        /// Generation index (the driver's).
        generation: usize,
        /// What differs.
        reason: String,
    },
    /// After replay, re-evaluating the best journaled sample gave another fitness: the
    /// objective differs from the one that wrote the journal.
    #[error(
        "the objective changed since the journal was written: the best sample after {generations} \
         replayed generations was journaled with fitness {journaled:e} but now evaluates to \
         {recomputed:e}"
    )]
    ReplayVerification {
        /// Generations replayed.
        generations: usize,
        /// Fitness in the journal (after penalty replacement).
        journaled: f64,
        /// Fitness now (after penalty replacement).
        recomputed: f64,
    },
    /// The objective panicked.
    #[error("the objective panicked: {0}")]
    ObjectivePanicked(String),
    /// Writing the journal failed.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// An internal consistency check failed (a bug, or a non-deterministic objective).
    #[error("internal error: {0}")]
    Internal(String),
}

/// The message of a caught panic payload.
pub(super) fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}
