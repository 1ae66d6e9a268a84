//! Progress hooks for the CMA-ES driver and the data they receive.
//!
//! [`Optimizer`](crate::cmaes_driver::Optimizer) calls every [`Observer`] once at the start, once
//! after each generation (replayed generations included, so a resumed run reports exactly the
//! same statistics as an uninterrupted one) and once at the end of a successful run.
//!
//! Everything here except the `elapsed_s` fields is a deterministic function of the settings,
//! the start point and the fitness values; `elapsed_s` is wall-clock time, for display only.

use serde::{Deserialize, Serialize};

use crate::cmaes_driver::CmaesSettings;

/// Passed to [`Observer::on_start`] before the first generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartInfo {
    /// Problem dimension.
    pub dim: usize,
    /// Initial mean of every restart.
    pub x0: Vec<f64>,
    /// The settings of the run.
    pub settings: CmaesSettings,
    /// Number of journal lines supplied for replay, capped at `settings.max_generations`.
    /// Generations with a global index below this are replayed (not evaluated) unless the run
    /// ends first.
    pub replay_generations: usize,
}

/// Statistics of one generation, passed to [`Observer::on_generation`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    /// Global generation index, counting across restarts, from 0.
    pub generation: usize,
    /// Restart index (0 for the first run, 1 for the first IPOP restart, ...).
    pub restart: usize,
    /// Generation index within this restart, from 0.
    pub generation_in_restart: usize,
    /// Population size (number of samples) of this generation.
    pub population: usize,
    /// Best (lowest) fitness of this generation.
    pub best: f64,
    /// Best fitness of the whole run so far (all restarts), including this generation.
    pub best_so_far: f64,
    /// Arithmetic mean of this generation's fitness values (summed in sample order).
    pub mean: f64,
    /// Median of this generation's fitness values (mean of the two middle values for an even
    /// population).
    pub median: f64,
    /// CMA-ES step size after this generation's update.
    pub sigma: f64,
    /// Cumulative objective evaluations of the run (replayed ones included), after this
    /// generation.
    pub evaluations: usize,
    /// Wall-clock seconds since the start of the run. For display only: never used for any
    /// decision, and not reproducible.
    pub elapsed_s: f64,
    /// This generation's fitness values, in sample order (the order CMA-ES drew the samples),
    /// with non-finite values already replaced by the failure penalty.
    pub fitness: Vec<f64>,
}

/// Why the whole run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RunStopReason {
    /// The generation budget `max_generations` (counted across restarts) was reached.
    MaxGenerations,
    /// The last allowed restart ended (by a CMA-ES termination criterion or the per-restart
    /// generation cap) and no restarts remain.
    RestartsExhausted,
    /// The caller ended the run with [`Run::interrupt`](crate::cmaes_driver::Run::interrupt)
    /// while generations remained (the budget was not spent).
    Interrupted,
}

/// Summary of one restart (run 0 is the initial run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestartInfo {
    /// Restart index.
    pub restart: usize,
    /// Population size (`settings.population * 2^restart`).
    pub population: usize,
    /// CMA-ES seed used (`CmaesSettings::seed_for_restart`).
    pub seed: u64,
    /// Global index of this restart's first generation.
    pub first_generation: usize,
    /// Generations completed in this restart.
    pub generations: usize,
    /// Objective evaluations in this restart.
    pub evaluations: usize,
    /// Best fitness found in this restart (`f64::INFINITY` if it ran no generation).
    pub best_fitness: f64,
    /// The sample with that fitness (first in sample order on ties; empty if none).
    pub best_x: Vec<f64>,
    /// Distribution mean at the end of this restart.
    pub final_mean: Vec<f64>,
    /// Why this restart ended: CMA-ES termination criteria by name (e.g. `"TolFun"`),
    /// `"MaxGenerationsPerRestart"`, `"MaxGenerations"` when the run's generation budget
    /// cut it short, or `"Interrupted"` when [`Run::interrupt`](crate::cmaes_driver::Run::interrupt)
    /// ended the run during it.
    pub termination: Vec<String>,
}

/// Passed to [`Observer::on_finish`] at the end of a successful run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Best sample of the whole run (first in global sample order on ties).
    pub best_x: Vec<f64>,
    /// Its fitness.
    pub best_fitness: f64,
    /// Total objective evaluations (replayed ones included).
    pub evaluations: usize,
    /// Total generations (replayed ones included).
    pub generations: usize,
    /// How many of those generations were replayed from a journal.
    pub replayed_generations: usize,
    /// Why the run stopped.
    pub stop_reason: RunStopReason,
    /// Per-restart summaries, in order.
    pub restarts: Vec<RestartInfo>,
    /// Wall-clock seconds of the run, for display only.
    pub elapsed_s: f64,
}

/// Receives progress from [`Optimizer`](crate::cmaes_driver::Optimizer). All methods default to
/// doing nothing.
pub trait Observer {
    /// Called once before the first generation.
    fn on_start(&mut self, _info: &StartInfo) {}
    /// Called after every generation (after its journal line is durably written).
    fn on_generation(&mut self, _g: &GenerationStats) {}
    /// Called once when the run finishes successfully.
    fn on_finish(&mut self, _r: &RunSummary) {}
}

/// An [`Observer`] that stores everything it is told.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CollectingObserver {
    /// The start information, once the run started.
    pub start: Option<StartInfo>,
    /// Every generation's statistics, in order.
    pub generations: Vec<GenerationStats>,
    /// The summary, once the run finished.
    pub summary: Option<RunSummary>,
}

impl CollectingObserver {
    /// An empty collector.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Observer for CollectingObserver {
    fn on_start(&mut self, info: &StartInfo) {
        self.start = Some(info.clone());
    }

    fn on_generation(&mut self, g: &GenerationStats) {
        self.generations.push(g.clone());
    }

    fn on_finish(&mut self, r: &RunSummary) {
        self.summary = Some(r.clone());
    }
}
