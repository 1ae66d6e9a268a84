//! A reproducible, resumable CMA-ES driver on top of the `cmaes` crate (0.2).
//!
//! [`Optimizer`] minimises an [`Objective`] one generation at a time, evaluating each
//! generation's samples in parallel on an explicit rayon pool of `settings.threads` threads,
//! with an optional IPOP restart loop (each restart doubles the population and starts again from
//! `x0`). After every generation it can append a line to a [`JournalWriter`](crate::journal::JournalWriter) and it reports
//! [`GenerationStats`](crate::observer::GenerationStats) to [`Observer`](crate::observer::Observer)s.
//!
//! # Determinism
//!
//! The result is a function of the objective, `x0` and the settings only; in particular it is
//! bitwise identical for any thread count and across runs:
//!
//! - `cmaes` draws all random numbers serially from a seeded ChaCha RNG, and with
//!   `parallel_update` off (always, here) its state update is serial too. Only the objective
//!   evaluations run in parallel, and each is deterministic.
//! - `cmaes` exposes neither the samples nor the order it drew them in (it sorts the evaluated
//!   points by fitness internally, and a parallel evaluation runs in no particular order). The
//!   driver therefore runs **two identical `cmaes` instances in lock step**: the *leader*
//!   hands the generation's samples to the driver from inside `next_parallel()`, which
//!   evaluates them with its own load-balanced schedule and records `exact bits of x ->
//!   fitness` (see `parallel.rs` and `gate.rs`);
//!   the *follower* then runs the same generation with the serial `next()`, whose objective
//!   calls arrive in sample order and are answered from the leader's record. So the follower
//!   sees the samples in sample order (this is the order of `GenerationStats::fitness` and of
//!   the journal), without evaluating anything twice. Afterwards both instances must have the
//!   same mean, step size and termination state (checked: a mismatch is
//!   [`DriverError::Internal`]). The cost is a second copy of the (cheap) CMA-ES update.
//! - Non-finite fitness values (NaN, +-inf) are replaced by `settings.failure_penalty` before
//!   `cmaes` sees them, so a failed evaluation never ends the run (`cmaes` stops on NaN).
//! - With [`CmaesSettings::bounds`] (the default: [`DEFAULT_KNOT_BOUNDS`]), CMA-ES samples an unbounded
//!   space and the objective sees each sample through the boundary transformation of
//!   [`Bounds`]; every point the result reports (best, elite, failed, means) is the
//!   transformed, feasible one, and the journal's sample hash is that of the untransformed
//!   samples.
//! - Ties in fitness keep sample order (`cmaes` uses a stable sort), and the best sample is the
//!   first minimum in sample order.
//!
//! # Resume
//!
//! `cmaes` state cannot be serialised, but CMA-ES is a deterministic function of its seed and of
//! the fitness values it was told. To resume, pass the lines of a previous run's journal to
//! [`Optimizer::replay`]: the driver rebuilds the optimiser by running the same generations again, feeding
//! both instances the journaled values in sample order through the serial `next()` instead of
//! calling the objective, and then continues with the real objective. A resumed run ends
//! bitwise equal to an uninterrupted one (same best point, statistics and journal lines).
//! Replayed lines are not written to the journal again (open it with
//! [`JournalWriter::resume`](crate::journal::JournalWriter::resume), which appends).
//!
//! Replay is checked, so a journal from a different problem or different settings is rejected
//! rather than silently producing a different run:
//!
//! - each line's `generation` and `restart` must be the ones the driver is at, and its number of
//!   fitness values must equal the population size ([`DriverError::SampleCountMismatch`]);
//! - the hash of the exact bits of the regenerated samples must equal the line's `sample_hash`
//!   (catches another seed, start point, step size or dimension);
//! - the restart must end (CMA-ES termination criteria or per-restart cap) at the same
//!   generations as recorded in the journal, and `best_so_far` must match bitwise;
//! - once replay is over, the best sample found so far is evaluated once with the real
//!   objective and must reproduce its journaled fitness bitwise (catches a changed objective);
//!   this one evaluation is not counted in `evaluations`.
//!
//! A journal with more generations than `max_generations` is replayed up to `max_generations`
//! only; a larger `max_generations` than the original run continues after the replay.

//!
//! # Files
//!
//! - `settings.rs`: [`CmaesSettings`] and the defaults of `jump optimize`.
//! - `bounds.rs`: [`Bounds`], the boundary transformation between the space CMA-ES samples
//!   and the feasible box the objective sees.
//! - `error.rs`: [`DriverError`].
//! - `parallel.rs`: the leader/follower pair of `cmaes` instances and the bridge that
//!   evaluates a generation in parallel and hands the values back in sample order.
//! - `gate.rs`: where the leader's objective calls hand their samples to the driver and wait
//!   for the values of its balanced evaluation
//!   ([`balance::map_balanced`](crate::balance::map_balanced)), and the test seam that forces
//!   its stall fallback (`GateProbe`, hidden).
//! - `replay.rs`: the checks of a resume from a journal.
//! - `run.rs`: the builder [`Optimizer`], the run state [`Run`] with its
//!   [`Run::run_generation`], and [`OptimizeResult`].

mod bounds;
mod error;
mod gate;
mod parallel;
mod replay;
mod run;
mod settings;

pub use bounds::Bounds;
pub use error::DriverError;
#[doc(hidden)]
pub use gate::GateProbe;
pub use run::{EliteSample, FailedSample, OptimizeResult, Optimizer, Run, ELITE_SIZE, FAILED_SAMPLES_KEPT};
pub use settings::{
    default_threads, CmaesSettings, DEFAULT_GENERATIONS, DEFAULT_KNOT_BOUNDS, DEFAULT_POPULATION,
    DEFAULT_RUN_GENERATIONS, DEFAULT_SEED, DEFAULT_SIGMA, UNLIMITED_RESTARTS,
};

/// A function to minimise.
///
/// `evaluate` must be deterministic (same `x` bits, same result bits) and safe to call from
/// several threads at once. Non-finite results are allowed: the driver replaces them by
/// [`CmaesSettings::failure_penalty`].
pub trait Objective: Sync {
    /// Number of parameters `x` has.
    fn dim(&self) -> usize;
    /// The fitness of `x` (lower is better); `x.len() == self.dim()`.
    fn evaluate(&self, x: &[f64]) -> f64;
    /// The fitness this objective gives a failed evaluation, if it marks failures by one
    /// (the run keeps such samples in [`OptimizeResult::failed`], beside those whose
    /// non-finite fitness became [`CmaesSettings::failure_penalty`]). Default: none.
    fn failure_value(&self) -> Option<f64> {
        None
    }
}

impl<T: Objective + ?Sized> Objective for &T {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        (**self).evaluate(x)
    }
    fn failure_value(&self) -> Option<f64> {
        (**self).failure_value()
    }
}
