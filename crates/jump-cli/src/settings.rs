//! Resolved run settings and the contents of `run.json` ([`RunJson`]).

use crate::cli::OptimizeFlags;
use jump_opt::cmaes_driver::CmaesSettings;
use jump_opt::rollout::JumpSettings;
use serde::{Deserialize, Serialize};
use strand_sim::Model;

pub use jump_opt::cmaes_driver::default_threads;

/// The CMA-ES initial mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialMean {
    /// [`jump_opt::rollout::relax_then_push_mean`]: every muscle relaxed before 0.25 s, 0.5
    /// after (the same shape for every muscle). The default.
    RelaxThenPush,
    /// Every knot at this value.
    Constant(f64),
}

impl InitialMean {
    /// The initial mean vector for `n_muscles` muscles of `knots` knots over `duration`.
    pub fn vector(self, n_muscles: usize, knots: usize, duration: f64) -> Vec<f64> {
        match self {
            InitialMean::RelaxThenPush => jump_opt::rollout::relax_then_push_mean(n_muscles, knots, duration),
            InitialMean::Constant(v) => vec![v; n_muscles * knots],
        }
    }
}

/// Everything an optimisation depends on besides the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Jump task.
    pub jump: JumpSettings,
    /// CMA-ES.
    pub cmaes: CmaesSettings,
    /// Initial mean of the knot values.
    pub initial_mean: InitialMean,
}

fn check(name: &str, v: f64, ok: bool, fix: &str) -> anyhow::Result<()> {
    if !v.is_finite() || !ok {
        return Err(crate::UsageError(format!("--{name} {v}: {fix}")).into());
    }
    Ok(())
}

impl RunSettings {
    /// Resolve flags over the defaults for `model`.
    pub fn from_flags(flags: &OptimizeFlags, model: &Model) -> anyhow::Result<RunSettings> {
        let mut jump = JumpSettings {
            measure: Some(match &flags.measure {
                Some(m) => m.clone(),
                None => model.measures.first().map(|m| m.name.clone()).ok_or_else(|| {
                    crate::UsageError(format!("model \"{}\" has no measurement point", model.name()))
                })?,
            }),
            ..JumpSettings::default()
        };
        if let Some(k) = flags.knots {
            jump.knots = k as usize;
        }
        if let Some(d) = flags.duration {
            check(
                "duration",
                d,
                d > 0.0 && d <= 30.0,
                "use a positive duration in s (at most 30)",
            )?;
            jump.duration = d;
            jump.t_max = jump.t_max.max(d + 0.7);
        }
        if let Some(l) = flags.landings {
            jump.landings = u32::try_from(l)
                .map_err(|_| crate::UsageError(format!("--landings {l}: use a count from 1 to 100")))?;
            if l > 1 {
                jump.t_max = jump.t_max.max(2.5);
            }
        }
        if let Some(w) = flags.w_activation {
            check("w-activation", w, w >= 0.0, "use a weight >= 0")?;
            jump.w_activation = w;
        }
        // The library's defaults are the CLI's: one source (`CmaesSettings::default()`).
        let mut cmaes = CmaesSettings::default();
        if let Some(seed) = flags.seed {
            cmaes.seed = seed;
        }
        if let Some(g) = flags.generations {
            cmaes.max_generations = g as usize;
        }
        if let Some(t) = flags.threads {
            cmaes.threads = t as usize;
        }
        if let Some(p) = flags.population {
            cmaes.population = p as usize;
        }
        if let Some(s) = flags.sigma {
            check("sigma", s, s > 0.0 && s <= 10.0, "use a step size in (0, 10]")?;
            cmaes.sigma = s;
        }
        if let Some(r) = flags.restarts {
            cmaes.ipop_restarts = r as usize;
        }
        if let Some(g) = flags.run_generations {
            cmaes.max_generations_per_restart = Some(g as usize);
        }
        let initial_mean = match flags.initial_mean {
            None => InitialMean::RelaxThenPush,
            Some(v) => {
                check(
                    "initial-mean",
                    v,
                    (-5.0..=5.0).contains(&v),
                    "use a value near [0, 1]",
                )?;
                InitialMean::Constant(v)
            }
        };
        Ok(RunSettings {
            jump,
            cmaes,
            initial_mean,
        })
    }

    /// The measurement point's name.
    pub fn measure(&self) -> &str {
        self.jump.measure.as_deref().unwrap_or("")
    }
}

/// `run.json`: what is needed to reproduce a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunJson {
    /// Version of `jump` that made the run.
    pub jump_version: String,
    /// The command line.
    pub command: Vec<String>,
    /// `builtin:<name>` or the model file path.
    pub model_source: String,
    /// Resolved settings (seed included).
    pub settings: RunSettings,
    /// A copy of the model (every field, defaults resolved).
    pub model: strand_sim::ModelSpec,
    /// Every finished `jump optimize` process that worked on the run, in order: the first
    /// run, then each resume (absent in run folders written before it existed).
    #[serde(default)]
    pub sessions: Vec<Session>,
}

/// One `jump optimize` process that worked on a run (the first run or a resume).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Session {
    /// Its command line.
    pub command: Vec<String>,
    /// Generations rebuilt from the journal (not simulated).
    pub replayed_generations: usize,
    /// Generations evaluated by this process.
    pub new_generations: usize,
    /// Objective evaluations made by this process.
    pub new_evaluations: usize,
    /// Its wall-clock time, s (not reproducible).
    pub wall_time_s: f64,
}
