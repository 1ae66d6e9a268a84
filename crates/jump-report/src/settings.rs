//! Resolved run settings and the contents of `run.json` ([`RunJson`]).

use jump_opt::cmaes_driver::CmaesSettings;
use jump_opt::rollout::JumpSettings;
use serde::{Deserialize, Serialize};
use strand_sim::Model;

/// The default initial mean: this constant for every knot of every muscle (no timing prior).
/// Chosen by measurement on the calibrated human (docs/VALIDATION.md, section "A jump
/// discovered without hints").
pub const DEFAULT_INITIAL_MEAN: f64 = 0.3;

/// The CMA-ES initial mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialMean {
    /// [`jump_opt::rollout::relax_then_push_mean`]: every muscle relaxed before 0.25 s, 0.5
    /// after (the same shape for every muscle): a timing prior (`--initial-mean
    /// relax-then-push`).
    RelaxThenPush,
    /// Every knot at this value (the default: [`DEFAULT_INITIAL_MEAN`]).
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

impl RunSettings {
    /// The measurement point's name.
    pub fn measure(&self) -> &str {
        self.jump.measure.as_deref().unwrap_or("")
    }

    /// The label of a run of model `model` in its progress and convergence plot:
    /// `model/measure` for the height, `model/distance` for the distance.
    ///
    /// ```
    /// let mut settings = jump_report::RunSettings {
    ///     jump: Default::default(),
    ///     cmaes: Default::default(),
    ///     initial_mean: jump_report::InitialMean::RelaxThenPush,
    /// };
    /// settings.jump.measure = Some("head".into());
    /// assert_eq!(settings.label("human"), "human/head");
    /// settings.jump.objective = jump_opt::rollout::Objective::Distance;
    /// assert_eq!(settings.label("human"), "human/distance");
    /// ```
    pub fn label(&self, model: &str) -> String {
        match self.jump.objective {
            jump_opt::rollout::Objective::Height => format!("{model}/{}", self.measure()),
            jump_opt::rollout::Objective::Distance => format!("{model}/distance"),
        }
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

impl RunJson {
    /// The run.json of a new run of `model` (which came from `model_source`: `builtin:<name>`
    /// or a file path) under `settings`, started by the command line `command`; no sessions
    /// yet. Its `jump_version` is this crate's.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/fish.json");
    /// let model = strand_sim::Model::from_file(path).unwrap();
    /// let settings = jump_report::RunSettings {
    ///     jump: Default::default(),
    ///     cmaes: Default::default(),
    ///     initial_mean: jump_report::InitialMean::RelaxThenPush,
    /// };
    /// let run = jump_report::RunJson::new(vec!["my-app".into()], path, settings, &model);
    /// assert!(run.sessions.is_empty());
    /// assert_eq!(run.model, model.spec);
    /// ```
    pub fn new(
        command: Vec<String>,
        model_source: impl Into<String>,
        settings: RunSettings,
        model: &Model,
    ) -> RunJson {
        RunJson {
            jump_version: env!("CARGO_PKG_VERSION").to_string(),
            command,
            model_source: model_source.into(),
            settings,
            model: model.spec.clone(),
            sessions: Vec::new(),
        }
    }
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
