//! `jump bench`: steps/s, us per step, rollouts/s on 1 thread and on `--threads` threads, the
//! speedup, the parallel run's idle share and the share of steps that fell back to Clarabel,
//! per model. The one-thread and the all-thread runs alternate generation by generation, so
//! that a drift of the machine's speed over the run falls on both alike.
//!
//! Two idle shares describe the schedule's balance, both in rollout steps (a proxy for CPU time,
//! which the standard library does not expose), averaged over the generations, each
//! `idle = 1 - sum(busy) / (threads * max(busy))` with `busy` the steps per thread:
//!
//! - `idle` (as run): `busy` from which pool thread actually ran which rollout. Under other
//!   load this mixes the schedule's imbalance with preemption (a thread the kernel preempts
//!   takes fewer rollouts under the balanced schedule, which shows here as imbalance);
//! - `ideal idle`: the balanced schedule (one rollout at a time, the next to the first free
//!   thread, in sample order) simulated on an otherwise idle machine from the step counts. It
//!   does not depend on load at all.

use crate::builtin;
use crate::cli::{BenchArgs, BenchSamples, BenchSchedule};
use crate::settings::default_threads;
use anyhow::Result;
use jump_opt::balance::map_balanced;
use jump_opt::cmaes_driver::{CmaesSettings, Objective, Optimizer};
use jump_opt::rollout::{JumpProblem, JumpSettings};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

/// Figures for one model.
#[derive(Debug, Serialize)]
pub struct BenchRow {
    /// Model name.
    pub model: String,
    /// Simulated steps per second on one thread.
    pub steps_per_s: f64,
    /// Microseconds per step on one thread (median over rollouts).
    pub us_per_step: f64,
    /// Steps per rollout (default jump settings, all knots 0.3).
    pub steps_per_rollout: f64,
    /// Rollouts per second, one thread.
    pub rollouts_per_s_1: f64,
    /// Rollouts per second, all threads.
    pub rollouts_per_s_all: f64,
    /// Threads used for the parallel figure.
    pub threads: usize,
    /// How the parallel figure scheduled the rollouts.
    pub schedule: BenchSchedule,
    /// rollouts_per_s_all / rollouts_per_s_1.
    pub speedup: f64,
    /// Mean over generations of the parallel run's idle share of the makespan in steps
    /// (module documentation).
    pub idle_fraction: f64,
    /// Mean over generations of the balanced schedule's idle share on an idle machine,
    /// simulated from the step counts (module documentation).
    pub ideal_idle_fraction: f64,
    /// Share of steps solved by the Clarabel fallback.
    pub fallback_fraction: f64,
}

/// Varied but deterministic parameter vectors, so rollouts differ as in a CMA-ES generation.
fn params(dim: usize, k: usize) -> Vec<f64> {
    (0..dim)
        .map(|i| 0.3 + 0.25 * ((i * 7 + k * 13) as f64 * 0.61).sin())
        .collect()
}

/// The points a CMA-ES run (population `n`, `gens` generations, from all knots 0.3, the
/// default seed and step size) evaluates, generation by generation: rollout lengths as uneven
/// as in `jump optimize`.
fn cmaes_samples(problem: &JumpProblem, n: usize, gens: usize) -> Result<Vec<Vec<f64>>> {
    let recorder = Recorder {
        problem,
        seen: Mutex::new(Vec::with_capacity(n * gens)),
    };
    let settings = CmaesSettings {
        population: n,
        max_generations: gens,
        threads: 1,
        ..CmaesSettings::default()
    };
    Optimizer::new(&recorder, &vec![0.3; problem.dim()])
        .settings(settings)
        .run()?;
    let mut seen = recorder.seen.into_inner().unwrap_or_else(PoisonError::into_inner);
    anyhow::ensure!(
        seen.len() == n * gens,
        "the CMA-ES run stopped after {} samples",
        seen.len()
    );
    // The driver's evaluation order is not the sample order: a fixed order per generation.
    let key = |x: &Vec<f64>| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    for generation in seen.chunks_mut(n) {
        generation.sort_by_key(key);
    }
    Ok(seen)
}

/// The jump objective, recording every point it is asked for.
struct Recorder<'a> {
    problem: &'a JumpProblem,
    seen: Mutex<Vec<Vec<f64>>>,
}

impl Objective for Recorder<'_> {
    fn dim(&self) -> usize {
        self.problem.dim()
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.seen
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(x.to_vec());
        Objective::evaluate(self.problem, x)
    }
}

/// Entry point of `jump bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    let names = if args.models.is_empty() {
        crate::builtin::BUILTIN
            .iter()
            .map(|(n, _)| n.to_string())
            .collect()
    } else {
        args.models.clone()
    };
    let threads = args.threads.map_or_else(default_threads, |t| t as usize);
    let mut rows = Vec::new();
    for name in &names {
        let loaded = builtin::load(name)?;
        let model = Arc::new(loaded.model);
        let problem = JumpProblem::new(model.clone(), JumpSettings::default())?;
        let n = args.rollouts.max(2);
        let gens = args.generations.max(1);
        let total = n * gens;
        let dim = problem.dim();
        let xs: Vec<Vec<f64>> = match args.samples {
            BenchSamples::Synthetic => (0..total).map(|k| params(dim, k)).collect(),
            BenchSamples::Cmaes => cmaes_samples(&problem, n, gens)?,
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        // Warm up the caches and the pool's threads.
        let _ = problem.rollout(&params(dim, 0))?;
        pool.install(|| {
            (0..threads)
                .into_par_iter()
                .for_each(|k| drop(problem.rollout(&params(dim, k))))
        });
        // One thread and all threads generation by generation, alternating which goes first:
        // the host's speed drifts over seconds to minutes (a shared virtual machine), so a
        // one-thread phase and an all-thread phase run one after the other would measure the
        // drift as much as the parallelism. Each generation's n rollouts run once on one
        // thread (per-rollout timing) and once as a parallel batch, so the tail of every
        // generation (its longest rollout) counts as in `jump optimize`.
        let mut per_step = Vec::with_capacity(total);
        let (mut steps, mut fallbacks) = (0u64, 0u64);
        let (mut serial, mut parallel) = (0.0, 0.0);
        let timed = |k: usize| {
            let r = problem.rollout(&xs[k]);
            Timed {
                ok: r.is_ok(),
                thread: rayon::current_thread_index().unwrap_or(0),
                steps: r.map_or(0, |r| r.steps),
            }
        };
        let mut ok = true;
        let (mut idle, mut ideal_idle) = (0.0, 0.0);
        for g in 0..gens {
            let ks: Vec<usize> = (g * n..(g + 1) * n).collect();
            for one_thread in [g % 2 == 0, g % 2 == 1] {
                let t0 = Instant::now();
                if one_thread {
                    for &k in &ks {
                        let t = Instant::now();
                        let r = problem.rollout(&xs[k])?;
                        per_step.push(t.elapsed().as_secs_f64() / r.steps.max(1) as f64);
                        steps += r.steps;
                        fallbacks += r.fallbacks;
                    }
                    serial += t0.elapsed().as_secs_f64();
                    continue;
                }
                let done: Vec<Timed> = match args.schedule {
                    BenchSchedule::Balanced => {
                        let order: Vec<usize> = (0..n).collect();
                        map_balanced(&pool, &ks, &order, |_, &k| timed(k))
                    }
                    BenchSchedule::Rayon => pool.install(|| ks.par_iter().map(|&k| timed(k)).collect()),
                };
                parallel += t0.elapsed().as_secs_f64();
                ok &= done.iter().all(|t| t.ok);
                idle += idle_share(&done, threads);
                let steps: Vec<u64> = done.iter().map(|t| t.steps).collect();
                ideal_idle += list_schedule_idle(&steps, threads);
            }
        }
        per_step.sort_by(f64::total_cmp);
        anyhow::ensure!(ok, "a rollout failed during the benchmark");
        rows.push(BenchRow {
            model: model.name().to_string(),
            steps_per_s: steps as f64 / serial,
            us_per_step: 1e6 * per_step[per_step.len() / 2],
            steps_per_rollout: steps as f64 / total as f64,
            rollouts_per_s_1: total as f64 / serial,
            rollouts_per_s_all: total as f64 / parallel,
            threads,
            schedule: args.schedule,
            speedup: serial / parallel,
            idle_fraction: idle / gens as f64,
            ideal_idle_fraction: ideal_idle / gens as f64,
            fallback_fraction: fallbacks as f64 / steps.max(1) as f64,
        });
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?)?;
    } else {
        outln!(
            "{:<8} {:>12} {:>10} {:>10} {:>12} {:>14} {:>8} {:>6} {:>11} {:>10}",
            "model",
            "steps/s",
            "us/step",
            "steps/roll",
            "rollouts/s 1",
            format!("rollouts/s {threads}"),
            "speedup",
            "idle",
            "ideal idle",
            "fallback"
        )?;
        for r in &rows {
            outln!(
                "{:<8} {:>12.0} {:>10.2} {:>10.0} {:>12.1} {:>14.1} {:>8.2} {:>6} {:>11} {:>9.3}%",
                r.model,
                r.steps_per_s,
                r.us_per_step,
                r.steps_per_rollout,
                r.rollouts_per_s_1,
                r.rollouts_per_s_all,
                r.speedup,
                format!("{:.1}%", 100.0 * r.idle_fraction),
                format!("{:.1}%", 100.0 * r.ideal_idle_fraction),
                100.0 * r.fallback_fraction
            )?;
        }
    }
    Ok(())
}

/// One parallel rollout: whether it succeeded, the pool thread that ran it and its steps.
struct Timed {
    ok: bool,
    thread: usize,
    steps: u64,
}

/// `1 - sum(busy) / (threads * max(busy))` over one generation, busy = steps per thread.
fn idle_share(done: &[Timed], threads: usize) -> f64 {
    let n = threads.max(1);
    let mut busy = vec![0u64; n];
    for t in done {
        busy[t.thread.min(n - 1)] += t.steps;
    }
    idle_of(&busy)
}

/// The idle share of one generation under the balanced schedule on an idle machine: each
/// rollout (cost `steps`, in sample order) goes to the thread that is free first.
fn list_schedule_idle(steps: &[u64], threads: usize) -> f64 {
    let mut busy = vec![0u64; threads.max(1)];
    for &s in steps {
        let first_free = (0..busy.len()).min_by_key(|&t| busy[t]).unwrap_or(0);
        busy[first_free] += s;
    }
    idle_of(&busy)
}

/// `1 - sum(busy) / (threads * max(busy))`; 0 for no work.
fn idle_of(busy: &[u64]) -> f64 {
    let max = busy.iter().copied().max().unwrap_or(0);
    if max == 0 {
        return 0.0;
    }
    1.0 - busy.iter().sum::<u64>() as f64 / (busy.len() as f64 * max as f64)
}
