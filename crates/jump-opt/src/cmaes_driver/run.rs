//! The generation loop: [`Optimizer`] builds a run, [`Run`] is its state between generations
//! and [`Run::run_generation`] advances it by one generation (starting a restart when the last
//! one ended), and [`OptimizeResult`] is what a finished run returns.
//!
//! The data flow of a whole optimisation is [`Optimizer::run`]:
//! [`Optimizer::start`] (checks, thread pool, [`Observer::on_start`]), then
//! [`Run::run_generation`] until the run stops, then [`Run::finish`] (replay verification,
//! [`Observer::on_finish`]). A caller that stops early (a signal) ends the run with
//! [`Run::interrupt`] at a generation boundary instead.

use std::time::Instant;

use cmaes::CMAESOptions;
use serde::{Deserialize, Serialize};

use super::bounds::{feasible, Bounds};
use super::error::DriverError;
use super::gate::GateProbe;
use super::parallel::Pair;
use super::replay;
use super::settings::CmaesSettings;
use super::Objective;
use crate::journal::{JournalLine, JournalWriter};
use crate::observer::{GenerationStats, Observer, RestartInfo, RunStopReason, RunSummary, StartInfo};

/// What [`Optimizer::run`] returns.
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
    pub stop_reason: RunStopReason,
    /// Generations rebuilt from the journal instead of evaluated.
    pub replayed_generations: usize,
    /// Journal lines passed for replay that were not used because the run ended first (more
    /// lines than `max_generations`, or fewer restarts allowed than the journal has).
    pub unused_replay_lines: usize,
    /// Distribution mean at the end of the last restart (often as good as `best_x`).
    pub final_mean: Vec<f64>,
    /// The [`ELITE_SIZE`] best samples of the whole run, best first (ties: in global sample
    /// order); the first is `best_x`. Candidates for a check of the optimum that the objective
    /// cannot make itself, such as [`crate::step_check::select`].
    pub elite: Vec<EliteSample>,
    /// The first [`FAILED_SAMPLES_KEPT`] samples that failed, in global sample order
    /// (replayed generations included): whose fitness is the objective's
    /// [`failure_value`](super::Objective::failure_value) or the failure penalty that replaced
    /// a non-finite value ([`CmaesSettings::failure_penalty`]). For a look at why they failed,
    /// such as [`crate::failure::classify`].
    pub failed: Vec<FailedSample>,
    /// Wall-clock seconds, for display only.
    pub elapsed_s: f64,
}

/// How many of the best samples a run keeps ([`OptimizeResult::elite`]).
pub const ELITE_SIZE: usize = 12;

/// How many failed samples a run keeps ([`OptimizeResult::failed`]): the first, in sample
/// order; the failures beyond are counted in the generations' fitness but not kept.
pub const FAILED_SAMPLES_KEPT: usize = 256;

/// A sample whose fitness was the failure penalty ([`OptimizeResult::failed`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedSample {
    /// Global generation it was drawn in, from 0.
    pub generation: usize,
    /// Its place in the generation's samples (sample order), from 0.
    pub sample: usize,
    /// The sample.
    pub x: Vec<f64>,
}

/// One of the best samples of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EliteSample {
    /// Its fitness.
    pub fitness: f64,
    /// Global generation it was drawn in.
    pub generation: usize,
    /// Its restart.
    pub restart: usize,
    /// The sample.
    pub x: Vec<f64>,
}

/// Insert the samples of one generation into `elite` (sorted best first, at most
/// [`ELITE_SIZE`]); a sample ties after every earlier one, so the order is that of the run.
fn keep_elite(elite: &mut Vec<EliteSample>, generation: usize, restart: usize, samples: &[(Vec<f64>, f64)]) {
    for (x, f) in samples {
        if elite.len() == ELITE_SIZE && elite.last().is_some_and(|w| w.fitness <= *f) {
            continue;
        }
        let at = elite.partition_point(|e| e.fitness <= *f);
        elite.insert(
            at,
            EliteSample {
                fitness: *f,
                generation,
                restart,
                x: x.clone(),
            },
        );
        elite.truncate(ELITE_SIZE);
    }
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

/// Minimises an [`Objective`] from `x0` with CMA-ES (restarts optional), reproducibly.
///
/// A builder: [`Optimizer::new`] takes the objective and the start point, the other inputs
/// have defaults (the settings of `jump optimize`, a fresh run, no journal, no observers).
///
/// - [`Optimizer::replay`]: lines of an earlier run's journal (see [`crate::journal`]) to
///   rebuild the optimiser from instead of evaluating. See the
///   [module documentation](super) for how replay is checked.
/// - [`Optimizer::journal`]: where to append one line per newly evaluated generation (replayed
///   generations are not written again). Each line is durable before the next generation
///   starts.
/// - [`Optimizer::observer`]: told about the start, every generation (replayed ones included)
///   and the end.
///
/// Results are bitwise identical for any `settings.threads` and between a run and the same
/// run resumed from its journal.
///
/// # Example
///
/// ```
/// use jump_opt::cmaes_driver::{CmaesSettings, Objective, Optimizer};
///
/// struct Sphere;
/// impl Objective for Sphere {
///     fn dim(&self) -> usize {
///         4
///     }
///     fn evaluate(&self, x: &[f64]) -> f64 {
///         x.iter().map(|v| (v - 0.7) * (v - 0.7)).sum()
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
/// // Every coordinate is searched in [-4, 5] (the default `bounds`), starting from 0.
/// let result = Optimizer::new(&Sphere, &[0.0; 4]).settings(settings).run().unwrap();
/// assert!(result.best_fitness < 1e-8);
/// assert!(result.best_x.iter().all(|v| (v - 0.7).abs() < 1e-3));
/// ```
pub struct Optimizer<'a, O: ?Sized> {
    objective: &'a O,
    x0: &'a [f64],
    settings: CmaesSettings,
    replay: &'a [JournalLine],
    journal: Option<&'a mut JournalWriter>,
    observers: Vec<&'a mut dyn Observer>,
    gate_probe: Option<&'a GateProbe>,
}

impl<'a, O: Objective + ?Sized> Optimizer<'a, O> {
    /// An optimisation of `objective` from `x0` (the initial mean of every restart, inside
    /// [`CmaesSettings::bounds`] when they are set) with
    /// [`CmaesSettings::default`], no replay, no journal and no observers.
    pub fn new(objective: &'a O, x0: &'a [f64]) -> Self {
        Optimizer {
            objective,
            x0,
            settings: CmaesSettings::default(),
            replay: &[],
            journal: None,
            observers: Vec::new(),
            gate_probe: None,
        }
    }

    /// The settings of the run.
    pub fn settings(mut self, settings: CmaesSettings) -> Self {
        self.settings = settings;
        self
    }

    /// Journal lines of an earlier run to rebuild the optimiser from (a resume).
    pub fn replay(mut self, lines: &'a [JournalLine]) -> Self {
        self.replay = lines;
        self
    }

    /// Appends a line per newly evaluated generation to `journal`.
    pub fn journal(mut self, journal: &'a mut JournalWriter) -> Self {
        self.journal = Some(journal);
        self
    }

    /// Adds an observer (observers are called in the order they were added).
    pub fn observer(mut self, observer: &'a mut dyn Observer) -> Self {
        self.observers.push(observer);
        self
    }

    /// Test seam, not for normal runs: evaluate through the gate with `probe`'s timing (which
    /// forces the stall fallback) and count its batches there. Results are the same as without
    /// it; see [`GateProbe`].
    #[doc(hidden)]
    pub fn gate_probe(mut self, probe: &'a GateProbe) -> Self {
        self.gate_probe = Some(probe);
        self
    }

    /// Runs the optimisation to its end: [`Optimizer::start`], [`Run::run_generation`] until
    /// the run stops, [`Run::finish`].
    pub fn run(self) -> Result<OptimizeResult, DriverError> {
        let mut run = self.start()?;
        while run.run_generation()?.is_some() {}
        run.finish()
    }

    /// Checks the inputs, builds the thread pool and tells the observers that the run starts;
    /// no generation runs yet.
    pub fn start(self) -> Result<Run<'a, O>, DriverError> {
        let start_time = Instant::now();
        let Optimizer {
            objective,
            x0,
            settings,
            replay,
            journal,
            mut observers,
            gate_probe,
        } = self;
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
        if let Some(Bounds { lower, upper }) = settings.bounds {
            if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !(lower..=upper).contains(*v))
            {
                return Err(DriverError::StartOutsideBounds {
                    index,
                    value,
                    lower,
                    upper,
                });
            }
        }
        // Where CMA-ES starts: the search point whose feasible point is x0.
        let x0_search = match &settings.bounds {
            Some(b) => x0.iter().map(|&v| b.to_search(v)).collect(),
            None => x0.to_vec(),
        };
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
        Ok(Run {
            objective,
            x0: x0.to_vec(),
            x0_search,
            settings,
            replay: &replay[..replay_usable],
            replay_lines_given: replay.len(),
            journal,
            observers,
            gate_probe,
            pool,
            start_time,
            generations: Vec::new(),
            restarts: Vec::new(),
            evaluations: 0,
            best_x: x0.to_vec(),
            best_fitness: f64::INFINITY,
            elite: Vec::new(),
            failed_samples: Vec::new(),
            replayed: 0,
            verified: false,
            final_mean: x0.to_vec(),
            current: None,
            next_restart: 0,
            stop_reason: None,
            failed: false,
        })
    }
}

/// A restart in progress: its two `cmaes` instances and its summary so far.
struct Restart<'a, O: ?Sized> {
    pair: Pair<'a, O>,
    info: RestartInfo,
}

/// The state of a run between generations; made by [`Optimizer::start`], advanced by
/// [`Run::run_generation`], ended by [`Run::finish`].
pub struct Run<'a, O: ?Sized> {
    objective: &'a O,
    /// The start point, feasible.
    x0: Vec<f64>,
    /// The start point in the space CMA-ES samples ([`Bounds::to_search`] of `x0`).
    x0_search: Vec<f64>,
    settings: CmaesSettings,
    /// The journal lines to replay (capped at `max_generations`).
    replay: &'a [JournalLine],
    /// How many journal lines were given (those not replayed are reported unused).
    replay_lines_given: usize,
    journal: Option<&'a mut JournalWriter>,
    observers: Vec<&'a mut dyn Observer>,
    /// The test seam of [`Optimizer::gate_probe`] (`None` in normal runs).
    gate_probe: Option<&'a GateProbe>,
    pool: rayon::ThreadPool,
    start_time: Instant,
    generations: Vec<GenerationStats>,
    restarts: Vec<RestartInfo>,
    evaluations: usize,
    best_x: Vec<f64>,
    best_fitness: f64,
    /// The best samples so far ([`OptimizeResult::elite`]).
    elite: Vec<EliteSample>,
    /// The failed samples so far ([`OptimizeResult::failed`]).
    failed_samples: Vec<FailedSample>,
    /// Generations rebuilt from the journal so far.
    replayed: usize,
    /// Whether the best replayed sample was re-evaluated (once replay is over).
    verified: bool,
    final_mean: Vec<f64>,
    current: Option<Restart<'a, O>>,
    /// Index of the restart to begin when `current` ends.
    next_restart: usize,
    /// Set once the run stopped.
    stop_reason: Option<RunStopReason>,
    /// Set once a generation failed.
    failed: bool,
}

impl<'a, O: Objective + ?Sized> Run<'a, O> {
    /// Runs the next generation (replayed from the journal while journal lines remain,
    /// evaluated afterwards), beginning the next restart if the last one ended, and returns
    /// its statistics; `None` once the run has stopped (generation budget spent, or no
    /// restarts left). An error ends the run: later calls return [`DriverError::Internal`].
    pub fn run_generation(&mut self) -> Result<Option<&GenerationStats>, DriverError> {
        if self.failed {
            return Err(DriverError::Internal(
                "run_generation() after the run failed".to_string(),
            ));
        }
        match self.next_generation() {
            Ok(true) => Ok(self.generations.last()),
            Ok(false) => Ok(None),
            Err(e) => {
                self.failed = true;
                Err(e)
            }
        }
    }

    /// The body of [`Run::run_generation`]: whether a generation ran.
    fn next_generation(&mut self) -> Result<bool, DriverError> {
        if self.stop_reason.is_some() {
            return Ok(false);
        }
        let g = self.generations.len();
        let max_generations = self.settings.max_generations;

        // 1. The restart this generation belongs to: the current one, or the next.
        if let Some(restart) = self.current.take_if(|_| g >= max_generations) {
            self.end_restart(restart, vec!["MaxGenerations".to_string()]);
            self.stop_reason = Some(RunStopReason::MaxGenerations);
            return Ok(false);
        }
        if self.current.is_none() {
            if self.next_restart > self.settings.ipop_restarts {
                self.stop_reason = Some(RunStopReason::RestartsExhausted);
                return Ok(false);
            }
            if g >= max_generations {
                self.stop_reason = Some(RunStopReason::MaxGenerations);
                return Ok(false);
            }
            self.current = Some(self.begin_restart(self.next_restart)?);
            self.next_restart += 1;
        }
        let replay: &'a [JournalLine] = self.replay;
        let replay_line = replay.get(g);
        if replay_line.is_none() && self.replayed > 0 && !self.verified {
            self.verify_replay()?;
        }
        let Some(Restart { pair, info }) = self.current.as_mut() else {
            return Err(DriverError::Internal("no restart in progress".to_string()));
        };
        let population = info.population;

        // 2. Draw the samples and their fitness: journaled values or the objective's.
        let drawn = match replay_line {
            Some(line) => {
                replay::check_line(line, g, info.restart, population)?;
                pair.replay(&line.fitness, g, population)?
            }
            None => pair.evaluate(&self.pool, g, population, self.gate_probe)?,
        };

        // 3. Bookkeeping, in sample order (the first minimum wins ties), of the feasible
        //    points the objective saw.
        let bounds = self.settings.bounds;
        let seen: Vec<(Vec<f64>, f64)> = drawn
            .samples
            .iter()
            .map(|(x, f)| (feasible(bounds.as_ref(), x), *f))
            .collect();
        let fitness: Vec<f64> = seen.iter().map(|(_, f)| *f).collect();
        let mut gen_best = f64::INFINITY;
        let mut gen_best_idx = 0usize;
        for (i, &f) in fitness.iter().enumerate() {
            if f < gen_best {
                gen_best = f;
                gen_best_idx = i;
            }
        }
        if gen_best < self.best_fitness {
            self.best_fitness = gen_best;
            self.best_x = seen[gen_best_idx].0.clone();
        }
        if gen_best < info.best_fitness {
            info.best_fitness = gen_best;
            info.best_x = seen[gen_best_idx].0.clone();
        }
        keep_elite(&mut self.elite, g, info.restart, &seen);
        let marks = [
            Some(self.settings.failure_penalty),
            self.objective.failure_value(),
        ];
        for (i, (x, f)) in seen.iter().enumerate() {
            let failed = marks.iter().flatten().any(|m| m.to_bits() == f.to_bits());
            if failed && self.failed_samples.len() < FAILED_SAMPLES_KEPT {
                self.failed_samples.push(FailedSample {
                    generation: g,
                    sample: i,
                    x: x.clone(),
                });
            }
        }
        self.evaluations += population;
        info.evaluations += population;
        info.generations += 1;
        let mut end_reasons = drawn.end_reasons;
        if let Some(cap) = self.settings.max_generations_per_restart {
            if info.generations >= cap && end_reasons.is_empty() {
                end_reasons.push("MaxGenerationsPerRestart".to_string());
            }
        }
        let hash = replay::sample_hash(&drawn.samples);

        // 4. The journal: a replayed line must match what was rebuilt; a new one is appended.
        match replay_line {
            Some(line) => {
                replay::check_outcome(line, g, &hash, &end_reasons, self.best_fitness)?;
                self.replayed += 1;
            }
            None => {
                if let Some(w) = self.journal.as_deref_mut() {
                    w.write_line(&JournalLine {
                        generation: g,
                        restart: info.restart,
                        fitness: fitness.clone(),
                        best_so_far: self.best_fitness,
                        sample_hash: Some(hash),
                        termination: end_reasons.clone(),
                    })?;
                }
            }
        }

        // 5. Report the generation.
        let sum: f64 = fitness.iter().sum();
        let stats = GenerationStats {
            generation: g,
            restart: info.restart,
            generation_in_restart: info.generations - 1,
            population,
            best: gen_best,
            best_so_far: self.best_fitness,
            mean: sum / population as f64,
            median: median(&fitness),
            sigma: pair.sigma(),
            evaluations: self.evaluations,
            elapsed_s: self.start_time.elapsed().as_secs_f64(),
            fitness,
        };
        for o in self.observers.iter_mut() {
            o.on_generation(&stats);
        }
        self.generations.push(stats);

        // 6. The restart ends when a termination criterion fired or its cap is reached.
        if let Some(restart) = self.current.take_if(|_| !end_reasons.is_empty()) {
            self.end_restart(restart, end_reasons);
        }
        Ok(true)
    }

    /// Runs the remaining generations (if any), verifies the replay and tells the observers
    /// that the run finished.
    pub fn finish(mut self) -> Result<OptimizeResult, DriverError> {
        while self.run_generation()?.is_some() {}
        if self.replayed > 0 && !self.verified {
            self.verify_replay()?;
        }
        let result = OptimizeResult {
            best_x: self.best_x,
            best_fitness: self.best_fitness,
            evaluations: self.evaluations,
            replayed_generations: self.replayed,
            unused_replay_lines: self.replay_lines_given - self.replayed,
            generations: self.generations,
            restarts: self.restarts,
            stop_reason: self.stop_reason.unwrap_or(RunStopReason::RestartsExhausted),
            final_mean: self.final_mean,
            elite: self.elite,
            failed: self.failed_samples,
            elapsed_s: self.start_time.elapsed().as_secs_f64(),
        };
        let summary = result.summary();
        for o in self.observers.iter_mut() {
            o.on_finish(&summary);
        }
        Ok(result)
    }

    /// Ends the run at this generation boundary, without running the remaining generations
    /// (a stop asked for from outside, e.g. by a signal), and returns what [`Run::finish`]
    /// returns: the best so far, every generation run, the restart in progress closed with the
    /// termination `"Interrupted"`, the replay verified if it was not yet. The stop reason is
    /// [`RunStopReason::Interrupted`] if generations remained; a run that had nothing left to
    /// do finishes as usual.
    ///
    /// Everything returned is what an uninterrupted run had at this generation: a resume from
    /// the journal goes on exactly as if the run had never stopped.
    pub fn interrupt(mut self) -> Result<OptimizeResult, DriverError> {
        if self.failed {
            return Err(DriverError::Internal(
                "interrupt() after the run failed".to_string(),
            ));
        }
        if self.stop_reason.is_none() && self.generations_remain() {
            if let Some(restart) = self.current.take() {
                self.end_restart(restart, vec!["Interrupted".to_string()]);
            }
            self.stop_reason = Some(RunStopReason::Interrupted);
        }
        self.finish()
    }

    /// Whether [`Run::run_generation`] would run another generation (the checks of its first
    /// step, without their effects).
    fn generations_remain(&self) -> bool {
        self.generations.len() < self.settings.max_generations
            && (self.current.is_some() || self.next_restart <= self.settings.ipop_restarts)
    }

    /// Every generation's statistics so far, in order.
    pub fn generations(&self) -> &[GenerationStats] {
        &self.generations
    }

    /// The best sample so far and its fitness (`x0` and infinity before the first
    /// generation).
    pub fn best(&self) -> (&[f64], f64) {
        (&self.best_x, self.best_fitness)
    }

    /// Builds the two `cmaes` instances of restart `restart`: population and seed of that
    /// restart, from `x0` with step size `sigma`.
    fn begin_restart(&self, restart: usize) -> Result<Restart<'a, O>, DriverError> {
        let s = &self.settings;
        let population = s
            .population_for_restart(restart)
            .ok_or_else(|| DriverError::InvalidSettings("population overflow".to_string()))?;
        let seed = s.seed_for_restart(restart);
        let options = CMAESOptions::new(self.x0_search.clone(), s.sigma)
            .population_size(population)
            .seed(seed)
            .parallel_update(false);
        Ok(Restart {
            pair: Pair::new(self.objective, options, s.failure_penalty, s.bounds)?,
            info: RestartInfo {
                restart,
                population,
                seed,
                first_generation: self.generations.len(),
                generations: 0,
                evaluations: 0,
                best_fitness: f64::INFINITY,
                best_x: Vec::new(),
                final_mean: self.x0.clone(),
                termination: Vec::new(),
            },
        })
    }

    /// Closes a restart with the reasons it ended for.
    fn end_restart(&mut self, restart: Restart<'a, O>, termination: Vec<String>) {
        let mut info = restart.info;
        info.termination = termination;
        info.final_mean = feasible(self.settings.bounds.as_ref(), &restart.pair.mean());
        self.final_mean = info.final_mean.clone();
        self.restarts.push(info);
    }

    /// The check once replay is over: see [`replay::verify_best`].
    fn verify_replay(&mut self) -> Result<(), DriverError> {
        replay::verify_best(
            self.objective,
            self.settings.failure_penalty,
            &self.best_x,
            self.best_fitness,
            self.replayed,
        )?;
        self.verified = true;
        Ok(())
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
