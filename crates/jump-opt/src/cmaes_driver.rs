//! A reproducible, resumable CMA-ES driver on top of the `cmaes` crate (0.2).
//!
//! [`optimize`] minimises an [`Objective`] one generation at a time, evaluating each
//! generation's samples in parallel on an explicit rayon pool of `settings.threads` threads,
//! with an optional IPOP restart loop (each restart doubles the population and starts again from
//! `x0`). After every generation it can append a line to a [`JournalWriter`] and it reports
//! [`GenerationStats`] to [`Observer`]s.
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
//!   evaluates the generation with `next_parallel()`, recording `exact bits of x -> fitness`;
//!   the *follower* then runs the same generation with the serial `next()`, whose objective
//!   calls arrive in sample order and are answered from the leader's record. So the follower
//!   sees the samples in sample order (this is the order of `GenerationStats::fitness` and of
//!   the journal), without evaluating anything twice. Afterwards both instances must have the
//!   same mean, step size and termination state (checked: a mismatch is
//!   [`DriverError::Internal`]). The cost is a second copy of the (cheap) CMA-ES update.
//! - Non-finite fitness values (NaN, +-inf) are replaced by `settings.failure_penalty` before
//!   `cmaes` sees them, so a failed evaluation never ends the run (`cmaes` stops on NaN).
//! - Ties in fitness keep sample order (`cmaes` uses a stable sort), and the best sample is the
//!   first minimum in sample order.
//!
//! # Resume
//!
//! `cmaes` state cannot be serialised, but CMA-ES is a deterministic function of its seed and of
//! the fitness values it was told. To resume, pass the lines of a previous run's journal as
//! `replay`: the driver rebuilds the optimiser by running the same generations again, feeding
//! both instances the journaled values in sample order through the serial `next()` instead of
//! calling the objective, and then continues with the real objective. A resumed run ends
//! bitwise equal to an uninterrupted one (same best point, statistics and journal lines).
//! Replayed lines are not written to the journal again (open it with
//! [`JournalWriter::resume`], which appends).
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

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::Instant;

use cmaes::{CMAESOptions, DVector, ObjectiveFunction, ParallelObjectiveFunction, CMAES};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::journal::{JournalError, JournalLine, JournalWriter};
use crate::observer::{GenerationStats, Observer, RestartInfo, RunSummary, StartInfo, StopReason};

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
}

impl<T: Objective + ?Sized> Objective for &T {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        (**self).evaluate(x)
    }
}

/// Default seed of the first run: 1.
pub const DEFAULT_SEED: u64 = 1;
/// Default population per generation: 40 (the paper's).
pub const DEFAULT_POPULATION: usize = 40;
/// Default initial step size, in parameter (activation) units: 0.4.
pub const DEFAULT_SIGMA: f64 = 0.4;
/// Default generation budget across restarts: 120 (population 40 x 120 = 4800 rollouts).
pub const DEFAULT_GENERATIONS: usize = 120;
/// Default length of one CMA-ES run: the budget is spent in consecutive runs of 30
/// generations from the same initial mean with fresh seeds (a multi-start: jumping is riddled
/// with local minima; one run lands in a toe hop for some seeds, the best of four found the
/// countermovement on every seed tried). Fixed, not derived from the budget, so a resume to a
/// larger budget keeps the run boundaries of the journal.
pub const DEFAULT_RUN_GENERATIONS: usize = 30;
/// Default number of restarts: as many as the budget allows (1000, far more than any budget
/// holds).
pub const UNLIMITED_RESTARTS: usize = 1000;

/// Default worker threads: all cores (results do not depend on it).
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Settings of [`optimize`]. Missing fields take their defaults when deserialising.
///
/// The defaults are those of `jump optimize` (the CLI builds its settings from
/// `CmaesSettings::default()`): seed 1, population 40, sigma 0.4, 120 generations spent in
/// consecutive runs of 30 from the initial mean with fresh seeds and the same population
/// (`ipop_restarts` 1000, `restart_growth` 1), all cores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CmaesSettings {
    /// Seed of the first run; restart `r` uses [`CmaesSettings::seed_for_restart`]. Default
    /// [`DEFAULT_SEED`] (1); record it with the results.
    pub seed: u64,
    /// Population size (lambda) of the first run, at least 2. Default [`DEFAULT_POPULATION`]
    /// (40).
    pub population: usize,
    /// Initial step size, finite and > 0, in parameter units. Default [`DEFAULT_SIGMA`] (0.4).
    pub sigma: f64,
    /// Generation budget of the whole run, counted across restarts, at least 1. Default
    /// [`DEFAULT_GENERATIONS`] (120).
    pub max_generations: usize,
    /// Optional cap on the generations of each restart (`None`: a restart runs until a CMA-ES
    /// termination criterion fires or the budget is spent). Default
    /// `Some(`[`DEFAULT_RUN_GENERATIONS`]`)` (30).
    pub max_generations_per_restart: Option<usize>,
    /// Number of restarts after the first run (0 = none). Restart `r` uses population
    /// `population * restart_growth^r`, seed [`CmaesSettings::seed_for_restart`], and starts again from `x0` with step size `sigma`.
    /// A restart begins when the previous one ends by a CMA-ES termination criterion or by the
    /// per-restart cap. Default [`UNLIMITED_RESTARTS`] (as many as the budget allows).
    pub ipop_restarts: usize,
    /// Population growth factor per restart: 2 is IPOP, 1 (default) keeps the population (a
    /// plain multi-start from `x0` with fresh seeds).
    pub restart_growth: usize,
    /// Worker threads for evaluating a generation, at least 1. Default [`default_threads`]
    /// (all cores); results do not depend on it.
    pub threads: usize,
    /// Finite fitness given to evaluations returning NaN or +-infinity. Default `1e6`.
    pub failure_penalty: f64,
}

impl Default for CmaesSettings {
    fn default() -> Self {
        Self {
            seed: DEFAULT_SEED,
            population: DEFAULT_POPULATION,
            sigma: DEFAULT_SIGMA,
            max_generations: DEFAULT_GENERATIONS,
            max_generations_per_restart: Some(DEFAULT_RUN_GENERATIONS),
            ipop_restarts: UNLIMITED_RESTARTS,
            restart_growth: 1,
            threads: default_threads(),
            failure_penalty: 1e6,
        }
    }
}

impl CmaesSettings {
    /// Checks the settings, naming the first problem found.
    pub fn validate(&self) -> Result<(), DriverError> {
        let bad = |m: String| Err(DriverError::InvalidSettings(m));
        if self.population < 2 {
            return bad(format!("population must be >= 2 (got {})", self.population));
        }
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return bad(format!("sigma must be finite and > 0 (got {})", self.sigma));
        }
        if self.max_generations == 0 {
            return bad("max_generations must be >= 1 (got 0)".to_string());
        }
        if self.max_generations_per_restart == Some(0) {
            return bad("max_generations_per_restart must be >= 1 when set (got 0)".to_string());
        }
        if self.threads == 0 {
            return bad("threads must be >= 1 (got 0)".to_string());
        }
        if self.restart_growth == 0 {
            return bad("restart_growth must be >= 1 (got 0)".to_string());
        }
        if !self.failure_penalty.is_finite() {
            return bad(format!(
                "failure_penalty must be finite (got {})",
                self.failure_penalty
            ));
        }
        if self.population_for_restart(self.ipop_restarts).is_none() {
            return bad(format!(
                "ipop_restarts = {} is too many: population {} * {}^{} overflows",
                self.ipop_restarts, self.population, self.restart_growth, self.ipop_restarts
            ));
        }
        Ok(())
    }

    /// Population of restart `restart` (`population * restart_growth^restart`), `None` on
    /// overflow.
    pub fn population_for_restart(&self, restart: usize) -> Option<usize> {
        let exp = u32::try_from(restart).ok()?;
        let factor = self.restart_growth.max(1).checked_pow(exp)?;
        self.population.checked_mul(factor)
    }

    /// Seed of restart `restart`: `seed` itself for the first run, then
    /// `seed + restart * 0x9E3779B97F4A7C15` (wrapping), so the restarts of neighbouring seeds
    /// do not share seeds (with `seed + restart`, seed 1's second run would be seed 2's first).
    pub fn seed_for_restart(&self, restart: usize) -> u64 {
        self.seed
            .wrapping_add((restart as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }
}

/// Errors from [`optimize`].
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

/// What [`optimize`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeResult {
    /// Best sample of the whole run (first in global sample order on ties).
    pub best_x: Vec<f64>,
    /// Its fitness (after penalty replacement).
    pub best_fitness: f64,
    /// Total objective evaluations, replayed ones included (the replay verification
    /// evaluation is not counted).
    pub evaluations: usize,
    /// Every generation's statistics, in order.
    pub generations: Vec<GenerationStats>,
    /// Per-restart summaries.
    pub restarts: Vec<RestartInfo>,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Generations rebuilt from the journal instead of evaluated.
    pub replayed_generations: usize,
    /// Journal lines passed for replay that were not used because the run ended first (more
    /// lines than `max_generations`, or fewer restarts allowed than the journal has).
    pub unused_replay_lines: usize,
    /// Distribution mean at the end of the last restart (often as good as `best_x`).
    pub final_mean: Vec<f64>,
    /// Wall-clock seconds, for display only.
    pub elapsed_s: f64,
}

impl OptimizeResult {
    /// The summary passed to [`Observer::on_finish`].
    pub fn summary(&self) -> RunSummary {
        RunSummary {
            best_x: self.best_x.clone(),
            best_fitness: self.best_fitness,
            evaluations: self.evaluations,
            generations: self.generations.len(),
            replayed_generations: self.replayed_generations,
            stop_reason: self.stop_reason,
            restarts: self.restarts.clone(),
            elapsed_s: self.elapsed_s,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The bridge between `cmaes` and an `Objective`.

/// Where a [`Bridge`] gets fitness values from.
enum Feed {
    /// Evaluate the objective (parallel calls); record `(x bits, f)` in call order.
    Live,
    /// Return these values in call order (serial calls come in sample order).
    Replay { values: Vec<f64>, next: usize },
    /// Return the value recorded for the exact bits of `x`.
    Lookup { map: HashMap<Vec<u64>, f64> },
}

struct BridgeState {
    feed: Feed,
    /// Live evaluations, in completion order (not deterministic; only used as a lookup table).
    live: Vec<(Vec<u64>, f64)>,
    /// Serial calls `(x, f)`, in call order = sample order.
    serial: Vec<(Vec<f64>, f64)>,
    /// First inconsistency seen, reported after the generation.
    fault: Option<String>,
}

struct Bridge<'a, O: ?Sized> {
    objective: &'a O,
    penalty: f64,
    state: Mutex<BridgeState>,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl<'a, O: Objective + ?Sized> Bridge<'a, O> {
    fn new(objective: &'a O, penalty: f64) -> Self {
        Self {
            objective,
            penalty,
            state: Mutex::new(BridgeState {
                feed: Feed::Live,
                live: Vec::new(),
                serial: Vec::new(),
                fault: None,
            }),
        }
    }

    fn lock(&self) -> MutexGuard<'_, BridgeState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn set_feed(&self, feed: Feed) {
        let mut st = self.lock();
        st.feed = feed;
        st.live.clear();
        st.serial.clear();
        st.fault = None;
    }

    fn eval_objective(&self, x: &[f64]) -> f64 {
        let f = self.objective.evaluate(x);
        if f.is_finite() {
            f
        } else {
            self.penalty
        }
    }

    /// Called by `next()`: serial, in sample order.
    fn serial_eval(&self, x: &DVector<f64>) -> f64 {
        let xs = x.as_slice();
        let live = matches!(self.lock().feed, Feed::Live);
        let f = if live {
            self.eval_objective(xs)
        } else {
            let mut st = self.lock();
            let st = &mut *st;
            let got = match &mut st.feed {
                Feed::Live => None,
                Feed::Replay { values, next } => {
                    let v = values.get(*next).copied();
                    *next += 1;
                    v
                }
                Feed::Lookup { map } => map.get(&bits(xs)).copied(),
            };
            match got {
                Some(v) => v,
                None => {
                    if st.fault.is_none() {
                        st.fault = Some(match st.feed {
                            Feed::Replay { .. } => {
                                "cmaes asked for more samples than the journal line holds".to_string()
                            }
                            _ => "a sample of the serial instance was not evaluated by the \
                                  parallel instance (the two diverged)"
                                .to_string(),
                        });
                    }
                    // Any finite value keeps cmaes going; the fault aborts the run afterwards.
                    self.penalty
                }
            }
        };
        self.lock().serial.push((xs.to_vec(), f));
        f
    }

    /// Called by `next_parallel()`: any thread, any order.
    fn parallel_eval(&self, x: &DVector<f64>) -> f64 {
        let xs = x.as_slice();
        if !matches!(self.lock().feed, Feed::Live) {
            let mut st = self.lock();
            if st.fault.is_none() {
                st.fault = Some("parallel evaluation outside live mode".to_string());
            }
            return self.penalty;
        }
        let f = self.eval_objective(xs);
        self.lock().live.push((bits(xs), f));
        f
    }

    fn take(&self) -> Taken {
        let mut st = self.lock();
        let unread = match &st.feed {
            Feed::Replay { values, next } => values.len().saturating_sub(*next),
            _ => 0,
        };
        Taken {
            live: std::mem::take(&mut st.live),
            serial: std::mem::take(&mut st.serial),
            fault: st.fault.take(),
            unread,
        }
    }
}

/// What a [`Bridge`] recorded during one generation.
struct Taken {
    /// Live evaluations `(x bits, f)`, in completion order.
    live: Vec<(Vec<u64>, f64)>,
    /// Serial calls `(x, f)`, in sample order.
    serial: Vec<(Vec<f64>, f64)>,
    /// First inconsistency seen.
    fault: Option<String>,
    /// Replay values not consumed.
    unread: usize,
}

impl<O: Objective + ?Sized> ObjectiveFunction for &Bridge<'_, O> {
    fn evaluate(&mut self, x: &DVector<f64>) -> f64 {
        self.serial_eval(x)
    }
}

impl<O: Objective + ?Sized> ParallelObjectiveFunction for &Bridge<'_, O> {
    fn evaluate_parallel(&self, x: &DVector<f64>) -> f64 {
        self.parallel_eval(x)
    }
}

// ---------------------------------------------------------------------------------------------

/// FNV-1a 64-bit hash of the little-endian bytes of every coordinate of every sample, in
/// sample order, as 16 lowercase hex digits.
fn sample_hash(samples: &[(Vec<f64>, f64)]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (x, _) in samples {
        for v in x {
            for b in v.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    format!("{h:016x}")
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn reason_names(t: &Option<cmaes::TerminationData>) -> Vec<String> {
    t.as_ref()
        .map(|d| d.reasons.iter().map(|r| format!("{r:?}")).collect())
        .unwrap_or_default()
}

/// Minimises `objective` from `x0` with CMA-ES (IPOP restarts optional), reproducibly.
///
/// - `replay`: lines of an earlier run's journal (see [`crate::journal`]) to rebuild the
///   optimiser from instead of evaluating; pass `&[]` for a fresh run. See the
///   [module documentation](self) for how replay is checked.
/// - `journal`: where to append one line per newly evaluated generation (replayed generations
///   are not written again). Each line is durable before the next generation starts.
/// - `observers`: told about the start, every generation (replayed ones included) and the end.
///
/// Results are bitwise identical for any `settings.threads` and between a run and the same
/// run resumed from its journal.
///
/// # Example
///
/// ```
/// use jump_opt::cmaes_driver::{optimize, CmaesSettings, Objective};
///
/// struct Sphere;
/// impl Objective for Sphere {
///     fn dim(&self) -> usize {
///         4
///     }
///     fn evaluate(&self, x: &[f64]) -> f64 {
///         x.iter().map(|v| (v - 1.0) * (v - 1.0)).sum()
///     }
/// }
///
/// let settings = CmaesSettings {
///     seed: 7,
///     population: 12,
///     sigma: 0.5,
///     max_generations: 150,
///     threads: 2,
///     // One run of 150 generations (the default is a multi-start of runs of 30).
///     max_generations_per_restart: None,
///     ipop_restarts: 0,
///     ..CmaesSettings::default()
/// };
/// let result = optimize(&Sphere, &[0.0; 4], &settings, &[], None, &mut []).unwrap();
/// assert!(result.best_fitness < 1e-8);
/// assert!(result.best_x.iter().all(|v| (v - 1.0).abs() < 1e-3));
/// ```
pub fn optimize<O: Objective + ?Sized>(
    objective: &O,
    x0: &[f64],
    settings: &CmaesSettings,
    replay: &[JournalLine],
    mut journal: Option<&mut JournalWriter>,
    observers: &mut [&mut dyn Observer],
) -> Result<OptimizeResult, DriverError> {
    let start_time = Instant::now();
    settings.validate()?;
    let dim = objective.dim();
    if dim == 0 {
        return Err(DriverError::ZeroDimension);
    }
    if x0.len() != dim {
        return Err(DriverError::DimensionMismatch {
            expected: dim,
            got: x0.len(),
        });
    }
    if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(DriverError::NonFiniteStart { index, value });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(settings.threads)
        .build()
        .map_err(|e| DriverError::ThreadPool {
            threads: settings.threads,
            message: e.to_string(),
        })?;

    let replay_usable = replay.len().min(settings.max_generations);
    let info = StartInfo {
        dim,
        x0: x0.to_vec(),
        settings: settings.clone(),
        replay_generations: replay_usable,
    };
    for o in observers.iter_mut() {
        o.on_start(&info);
    }

    let mut generations: Vec<GenerationStats> = Vec::new();
    let mut restarts: Vec<RestartInfo> = Vec::new();
    let mut evaluations = 0usize;
    let mut best_x: Vec<f64> = x0.to_vec();
    let mut best_fitness = f64::INFINITY;
    let mut replayed = 0usize;
    let mut verified = false;
    let mut final_mean = x0.to_vec();
    let mut stop_reason = StopReason::RestartsExhausted;

    // Re-evaluates the best replayed sample with the real objective (see module docs).
    let verify = |best_x: &[f64], best_fitness: f64, replayed: usize| {
        let f = catch_unwind(AssertUnwindSafe(|| objective.evaluate(best_x)))
            .map_err(|p| DriverError::ObjectivePanicked(panic_message(p)))?;
        let f = if f.is_finite() {
            f
        } else {
            settings.failure_penalty
        };
        if f.to_bits() != best_fitness.to_bits() {
            return Err(DriverError::ReplayVerification {
                generations: replayed,
                journaled: best_fitness,
                recomputed: f,
            });
        }
        Ok(())
    };

    'restarts: for restart in 0..=settings.ipop_restarts {
        if generations.len() >= settings.max_generations {
            stop_reason = StopReason::MaxGenerations;
            break;
        }
        let population = settings
            .population_for_restart(restart)
            .ok_or_else(|| DriverError::InvalidSettings("population overflow".to_string()))?;
        let seed = settings.seed_for_restart(restart);
        let options = CMAESOptions::new(x0.to_vec(), settings.sigma)
            .population_size(population)
            .seed(seed)
            .parallel_update(false);
        let leader_bridge = Bridge::new(objective, settings.failure_penalty);
        let follower_bridge = Bridge::new(objective, settings.failure_penalty);
        let mut leader: CMAES<&Bridge<'_, O>> = options
            .clone()
            .build(&leader_bridge)
            .map_err(|e| DriverError::Cmaes(format!("{e:?}")))?;
        let mut follower: CMAES<&Bridge<'_, O>> = options
            .build(&follower_bridge)
            .map_err(|e| DriverError::Cmaes(format!("{e:?}")))?;

        let mut info = RestartInfo {
            restart,
            population,
            seed,
            first_generation: generations.len(),
            generations: 0,
            evaluations: 0,
            best_fitness: f64::INFINITY,
            best_x: Vec::new(),
            final_mean: x0.to_vec(),
            termination: Vec::new(),
        };

        loop {
            let g = generations.len();
            if g >= settings.max_generations {
                stop_reason = StopReason::MaxGenerations;
                info.termination = vec!["MaxGenerations".to_string()];
                info.final_mean = follower.mean().as_slice().to_vec();
                final_mean = info.final_mean.clone();
                restarts.push(info);
                break 'restarts;
            }
            let replay_line = if g < replay_usable { Some(&replay[g]) } else { None };
            if replay_line.is_none() && replayed > 0 && !verified {
                verify(&best_x, best_fitness, replayed)?;
                verified = true;
            }

            // --- Run one generation on both instances. ---
            let (lead_term, fol_term, samples) = if let Some(line) = replay_line {
                if line.generation != g {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: format!("the journal line is for generation {}", line.generation),
                    });
                }
                if line.restart != restart {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: format!(
                            "the journal line is for restart {} but the run is in restart \
                             {restart} (different restart settings?)",
                            line.restart
                        ),
                    });
                }
                if line.fitness.len() != population {
                    return Err(DriverError::SampleCountMismatch {
                        generation: g,
                        expected: population,
                        found: line.fitness.len(),
                    });
                }
                if let Some(v) = line.fitness.iter().find(|v| !v.is_finite()) {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: format!("non-finite fitness {v} in the journal"),
                    });
                }
                leader_bridge.set_feed(Feed::Replay {
                    values: line.fitness.clone(),
                    next: 0,
                });
                follower_bridge.set_feed(Feed::Replay {
                    values: line.fitness.clone(),
                    next: 0,
                });
                let lead_term = leader.next();
                let fol_term = follower.next();
                let lead = leader_bridge.take();
                let fol = follower_bridge.take();
                if let Some(f) = lead.fault.or(fol.fault) {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: f,
                    });
                }
                if lead.unread != 0 || fol.unread != 0 {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: "cmaes used fewer samples than the journal line holds".to_string(),
                    });
                }
                (lead_term, fol_term, fol.serial)
            } else {
                leader_bridge.set_feed(Feed::Live);
                let lead_term = catch_unwind(AssertUnwindSafe(|| pool.install(|| leader.next_parallel())))
                    .map_err(|p| DriverError::ObjectivePanicked(panic_message(p)))?;
                let Taken {
                    live,
                    fault: lead_fault,
                    ..
                } = leader_bridge.take();
                if let Some(f) = lead_fault {
                    return Err(DriverError::Internal(f));
                }
                if live.len() != population {
                    return Err(DriverError::Internal(format!(
                        "generation {g}: {} evaluations for a population of {population}",
                        live.len()
                    )));
                }
                let mut map: HashMap<Vec<u64>, f64> = HashMap::with_capacity(live.len());
                for (key, f) in live {
                    if let Some(old) = map.insert(key, f) {
                        if old.to_bits() != f.to_bits() {
                            return Err(DriverError::Internal(format!(
                                "generation {g}: the objective returned {old:e} and {f:e} for \
                                 the same point; it must be deterministic"
                            )));
                        }
                    }
                }
                follower_bridge.set_feed(Feed::Lookup { map });
                let fol_term = follower.next();
                let fol = follower_bridge.take();
                if let Some(f) = fol.fault {
                    return Err(DriverError::Internal(format!("generation {g}: {f}")));
                }
                (lead_term, fol_term, fol.serial)
            };

            // --- Both instances must agree exactly. ---
            if samples.len() != population {
                return Err(DriverError::Internal(format!(
                    "generation {g}: {} samples for a population of {population}",
                    samples.len()
                )));
            }
            let lead_reasons = reason_names(&lead_term);
            let fol_reasons = reason_names(&fol_term);
            if lead_term.is_some() != fol_term.is_some()
                || lead_reasons != fol_reasons
                || leader.sigma().to_bits() != follower.sigma().to_bits()
                || !same_bits(leader.mean().as_slice(), follower.mean().as_slice())
            {
                return Err(DriverError::Internal(format!(
                    "generation {g}: the parallel and serial CMA-ES instances diverged"
                )));
            }

            // --- Bookkeeping, in sample order. ---
            let fitness: Vec<f64> = samples.iter().map(|(_, f)| *f).collect();
            let mut gen_best = f64::INFINITY;
            let mut gen_best_idx = 0usize;
            for (i, &f) in fitness.iter().enumerate() {
                if f < gen_best {
                    gen_best = f;
                    gen_best_idx = i;
                }
            }
            if gen_best < best_fitness {
                best_fitness = gen_best;
                best_x = samples[gen_best_idx].0.clone();
            }
            if gen_best < info.best_fitness {
                info.best_fitness = gen_best;
                info.best_x = samples[gen_best_idx].0.clone();
            }
            evaluations += population;
            info.evaluations += population;
            info.generations += 1;

            let mut end_reasons = fol_reasons;
            if let Some(cap) = settings.max_generations_per_restart {
                if info.generations >= cap && end_reasons.is_empty() {
                    end_reasons.push("MaxGenerationsPerRestart".to_string());
                }
            }
            let hash = sample_hash(&samples);

            if let Some(line) = replay_line {
                if let Some(h) = &line.sample_hash {
                    if *h != hash {
                        return Err(DriverError::ReplayMismatch {
                            generation: g,
                            reason: format!(
                                "the samples differ from the journaled ones (hash {hash} vs \
                                 {h}): another seed, start point, step size or dimension?"
                            ),
                        });
                    }
                }
                if line.termination != end_reasons {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: format!(
                            "the journal records restart end {:?} here but the rebuilt \
                             optimiser gives {:?}",
                            line.termination, end_reasons
                        ),
                    });
                }
                if line.best_so_far.to_bits() != best_fitness.to_bits() {
                    return Err(DriverError::ReplayMismatch {
                        generation: g,
                        reason: format!(
                            "best_so_far is {:e} in the journal but {:e} rebuilt",
                            line.best_so_far, best_fitness
                        ),
                    });
                }
                replayed += 1;
            } else if let Some(w) = journal.as_deref_mut() {
                w.write_line(&JournalLine {
                    generation: g,
                    restart,
                    fitness: fitness.clone(),
                    best_so_far: best_fitness,
                    sample_hash: Some(hash),
                    termination: end_reasons.clone(),
                })?;
            }

            let sum: f64 = fitness.iter().sum();
            let stats = GenerationStats {
                generation: g,
                restart,
                generation_in_restart: info.generations - 1,
                population,
                best: gen_best,
                best_so_far: best_fitness,
                mean: sum / population as f64,
                median: median(&fitness),
                sigma: follower.sigma(),
                evaluations,
                elapsed_s: start_time.elapsed().as_secs_f64(),
                fitness,
            };
            for o in observers.iter_mut() {
                o.on_generation(&stats);
            }
            generations.push(stats);

            if !end_reasons.is_empty() {
                info.termination = end_reasons;
                info.final_mean = follower.mean().as_slice().to_vec();
                final_mean = info.final_mean.clone();
                restarts.push(info);
                break;
            }
        }
    }

    if replayed > 0 && !verified {
        verify(&best_x, best_fitness, replayed)?;
    }

    let result = OptimizeResult {
        best_x,
        best_fitness,
        evaluations,
        replayed_generations: replayed,
        unused_replay_lines: replay.len() - replayed,
        generations,
        restarts,
        stop_reason,
        final_mean,
        elapsed_s: start_time.elapsed().as_secs_f64(),
    };
    let summary = result.summary();
    for o in observers.iter_mut() {
        o.on_finish(&summary);
    }
    Ok(result)
}
