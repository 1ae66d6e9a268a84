//! Embedding example: load a model file, optimise a few generations, print the best jump.
//!
//! `cargo run --release -p jump-opt --example jump -- models/human-calibrated.json 10 40 2`
//! (model, generations, population, threads)

use jump_opt::cmaes_driver::{CmaesSettings, Optimizer};
use jump_opt::observer::{GenerationStats, Observer};
use jump_opt::rollout::{JumpProblem, JumpSettings};
use std::sync::Arc;

struct Print;
impl Observer for Print {
    fn on_generation(&mut self, g: &GenerationStats) {
        println!(
            "gen {:3}  best {:+.4}  mean {:+.4}  sigma {:.3}  evals {}  {:.1}s",
            g.generation, g.best_so_far, g.mean, g.sigma, g.evaluations, g.elapsed_s
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("models/human-calibrated.json");
    let generations: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(10);
    let population: usize = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(40);
    let threads: usize = args.get(4).map(|s| s.parse()).transpose()?.unwrap_or(2);
    // Knot pattern shared by every muscle, e.g. "0,0,0.5,0.5,0.5,0.5" (default 0.3 everywhere).
    let pattern: Vec<f64> = args
        .get(5)
        .map(|s| s.split(',').map(|v| v.parse()).collect())
        .transpose()?
        .unwrap_or_default();
    let sigma: f64 = args.get(6).map(|s| s.parse()).transpose()?.unwrap_or(0.25);
    let restarts: usize = args.get(7).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let seed: u64 = args.get(8).map(|s| s.parse()).transpose()?.unwrap_or(1);
    let growth: usize = args.get(9).map(|s| s.parse()).transpose()?.unwrap_or(2);
    let model = Arc::new(strand_sim::Model::from_file(path)?);
    let knots = if pattern.is_empty() { 6 } else { pattern.len() };
    let problem = JumpProblem::new(
        model,
        JumpSettings {
            knots,
            ..JumpSettings::default()
        },
    )?;
    let settings = CmaesSettings {
        seed,
        population,
        sigma,
        max_generations: generations,
        threads,
        ipop_restarts: restarts,
        restart_growth: growth,
        max_generations_per_restart: (restarts > 0).then_some(generations / (restarts + 1)),
        ..CmaesSettings::default()
    };
    let x0: Vec<f64> = (0..problem.dim())
        .map(|i| {
            if pattern.is_empty() {
                0.3
            } else {
                pattern[i % knots]
            }
        })
        .collect();
    let result = Optimizer::new(&problem, &x0)
        .settings(settings)
        .observer(&mut Print)
        .run()?;
    let best = problem.rollout(&result.best_x)?;
    println!("{best:#?}");
    Ok(())
}
