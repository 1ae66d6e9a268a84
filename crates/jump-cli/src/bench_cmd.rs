//! `jump bench`: steps/s, us per step, rollouts/s on 1 thread and on all threads, the speedup
//! and the share of steps that fell back to Clarabel, per model.

use crate::builtin;
use crate::cli::BenchArgs;
use crate::settings::default_threads;
use anyhow::Result;
use jump_opt::rollout::{JumpProblem, JumpSettings};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;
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
    /// rollouts_per_s_all / rollouts_per_s_1.
    pub speedup: f64,
    /// Share of steps solved by the Clarabel fallback.
    pub fallback_fraction: f64,
}

/// Varied but deterministic parameter vectors, so rollouts differ as in a CMA-ES generation.
fn params(dim: usize, k: usize) -> Vec<f64> {
    (0..dim)
        .map(|i| 0.3 + 0.25 * ((i * 7 + k * 13) as f64 * 0.61).sin())
        .collect()
}

/// Entry point of `jump bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    let names = if args.models.is_empty() {
        vec!["human".to_string(), "ostrich".into(), "fish".into()]
    } else {
        args.models.clone()
    };
    let threads = default_threads();
    let mut rows = Vec::new();
    for name in &names {
        let loaded = builtin::load(name)?;
        let model = Arc::new(loaded.model);
        let problem = JumpProblem::new(model.clone(), JumpSettings::default())?;
        let n = args.rollouts.max(2);
        let gens = args.generations.max(1);
        let total = n * gens;
        let dim = problem.dim();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        // Warm up the caches and the pool's threads.
        let _ = problem.rollout(&params(dim, 0))?;
        pool.install(|| {
            (0..threads)
                .into_par_iter()
                .for_each(|k| drop(problem.rollout(&params(dim, k))))
        });
        // One thread: per-rollout timing over every generation's vectors.
        let mut per_step = Vec::with_capacity(total);
        let (mut steps, mut fallbacks) = (0u64, 0u64);
        let t0 = Instant::now();
        for k in 0..total {
            let t = Instant::now();
            let r = problem.rollout(&params(dim, k))?;
            per_step.push(t.elapsed().as_secs_f64() / r.steps.max(1) as f64);
            steps += r.steps;
            fallbacks += r.fallbacks;
        }
        let serial = t0.elapsed().as_secs_f64();
        per_step.sort_by(f64::total_cmp);
        // All threads: one generation at a time, each a parallel batch of n rollouts, so the
        // tail of every generation (its longest rollout) counts as in `jump optimize`.
        let t1 = Instant::now();
        let mut ok = true;
        for g in 0..gens {
            ok &= pool.install(|| {
                (g * n..(g + 1) * n)
                    .into_par_iter()
                    .map(|k| problem.rollout(&params(dim, k)).is_ok())
                    .reduce(|| true, |a, b| a && b)
            });
        }
        let parallel = t1.elapsed().as_secs_f64();
        anyhow::ensure!(ok, "a rollout failed during the benchmark");
        rows.push(BenchRow {
            model: model.name().to_string(),
            steps_per_s: steps as f64 / serial,
            us_per_step: 1e6 * per_step[per_step.len() / 2],
            steps_per_rollout: steps as f64 / total as f64,
            rollouts_per_s_1: total as f64 / serial,
            rollouts_per_s_all: total as f64 / parallel,
            threads,
            speedup: serial / parallel,
            fallback_fraction: fallbacks as f64 / steps.max(1) as f64,
        });
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?)?;
    } else {
        outln!(
            "{:<8} {:>12} {:>10} {:>10} {:>12} {:>14} {:>8} {:>10}",
            "model",
            "steps/s",
            "us/step",
            "steps/roll",
            "rollouts/s 1",
            format!("rollouts/s {threads}"),
            "speedup",
            "fallback"
        )?;
        for r in &rows {
            outln!(
                "{:<8} {:>12.0} {:>10.2} {:>10.0} {:>12.1} {:>14.1} {:>8.2} {:>9.3}%",
                r.model,
                r.steps_per_s,
                r.us_per_step,
                r.steps_per_rollout,
                r.rollouts_per_s_1,
                r.rollouts_per_s_all,
                r.speedup,
                100.0 * r.fallback_fraction
            )?;
        }
    }
    Ok(())
}
