//! Command-line interface definition (clap).

// The doc comments are the `--help` texts, written for a terminal: `runs/<model>-...` is meant
// literally there, not as HTML.
#![allow(rustdoc::invalid_html_tags)]

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Discover by simulation and optimisation how a musculoskeletal model must fire its muscles
/// to jump as high as possible.
#[derive(Debug, Parser)]
#[command(name = "jump", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Optimise a jump with CMA-ES and write a run folder.
    Optimize(OptimizeArgs),
    /// Replay one rollout from parameters or a run folder.
    Simulate(SimulateArgs),
    /// Run a grid of optimisations over model or settings values.
    Sweep(SweepArgs),
    /// Measure simulation and optimisation speed.
    Bench(BenchArgs),
    /// Describe models (default: every built-in one): bodies, muscles, measurement points.
    Models(ModelsArgs),
    /// Write the interactive viewer (viewer.html) of a run folder.
    View(ViewArgs),
    /// Write a model as an OpenSim 4 model file (.osim).
    Export(crate::export_cmd::ExportArgs),
    /// Each muscle's length, moment arms and isometric force at a pose.
    Inspect(crate::inspect_cmd::InspectArgs),
    /// Read an OpenSim 4 model file (.osim) into our JSON model format.
    Import(crate::import_cmd::ImportArgs),
}

/// What a jump is scored by (`--objective`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveFlag {
    /// The highest point of the measurement point; the rollout stops at the apex.
    Height,
    /// The standing long jump: from the toes at t = 0 to the rearmost foot point at
    /// touchdown, a fall backwards penalised; the rollout stops at the touchdown.
    Distance,
    /// SCONE's JumpMeasure of a high jump: the peak height of the centre of mass less its rise
    /// above the start when the takeoff phase begins (after 0.2 s); stops at the apex, a
    /// failed takeoff, a CoM below 0.75 of its start, or 2 s. Minimised as -score / 100
    /// (SCONE maximises score = 100 x that height, in cm); no activation term by default.
    PeakCom,
}

/// The initial state of a rollout (`--initial-state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InitialStateFlag {
    /// The model file's pose, velocities and initial activations.
    Model,
    /// SCONE's: the model's default pose at rest on the ground, each activation at its
    /// muscle's excitation at t = 0, the fibres equilibrated there.
    Scone,
}

impl InitialStateFlag {
    /// The jump-opt initial state.
    pub fn initial_state(self) -> jump_opt::rollout::InitialState {
        match self {
            InitialStateFlag::Model => jump_opt::rollout::InitialState::Model,
            InitialStateFlag::Scone => jump_opt::rollout::InitialState::Scone,
        }
    }
}

/// `--controls`: `spline` or `piecewise-constant:N`.
pub fn parse_controls(text: &str) -> Result<jump_opt::controls::ControlKind, String> {
    text.parse()
        .map_err(|e: jump_opt::controls::ControlKindError| e.to_string())
}

impl ObjectiveFlag {
    /// The jump-opt objective.
    pub fn objective(self) -> jump_opt::rollout::Objective {
        match self {
            ObjectiveFlag::Height => jump_opt::rollout::Objective::Height,
            ObjectiveFlag::Distance => jump_opt::rollout::Objective::Distance,
            ObjectiveFlag::PeakCom => jump_opt::rollout::Objective::PeakCom,
        }
    }
}

/// Settings shared by `optimize` and `sweep`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeFlags {
    /// What the jump is scored by [default: height].
    #[arg(long, value_enum)]
    pub objective: Option<ObjectiveFlag>,
    /// Measurement point whose height is maximised [default: the model's first].
    #[arg(long)]
    pub measure: Option<String>,
    /// CMA-ES seed (restart r uses N + r * 0x9E3779B97F4A7C15) [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Generation budget across restarts [default: 120].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub generations: Option<u64>,
    /// Samples per generation (the paper: 40) [default: 40].
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=100_000))]
    pub population: Option<u64>,
    /// Initial CMA-ES step size, in activation units [default: 0.4].
    #[arg(long)]
    pub sigma: Option<f64>,
    /// Spline knots per muscle, uniform over [0, duration] [default: 6].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=64))]
    pub knots: Option<u64>,
    /// Time span of the control splines, s (the excitation holds its last value after it)
    /// [default: 0.8].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Initial mean of the knot values: a number for every knot of every muscle, or
    /// `relax-then-push` (0 for knots before 0.25 s, 0.5 after: a timing prior); with
    /// piecewise-constant controls also LEVEL@SWITCH (every level, every interval before a
    /// switch in s) or `scone` (0.3@0.2, SCONE's tutorial's guess); or FILE, a warm start: a
    /// params file `{"<MUSCLE>": [knots]}`, a result.json or a run folder (its best), of this
    /// run's knots per muscle [default: 0.3 for every knot, no timing; piecewise-constant:
    /// levels 0.3, switch intervals 0.2 s].
    #[arg(long, value_name = "X|relax-then-push|LEVEL@SWITCH|scone|FILE")]
    pub initial_mean: Option<String>,
    /// Excitation controls: `spline` (natural splines of --knots knots) or
    /// `piecewise-constant:N` (SCONE's FeedForwardController: per muscle N levels Y0.. and
    /// N - 1 switch intervals DT0.., held for SCONE's 1 ms control step; searched in [0, 1])
    /// [default: spline].
    #[arg(long, value_name = "spline|piecewise-constant:N", value_parser = parse_controls)]
    pub controls: Option<jump_opt::controls::ControlKind>,
    /// The initial state: `model` (the file's) or `scone` (the default pose on the ground,
    /// activations at the controls' values at t = 0) [default: model].
    #[arg(long, value_enum)]
    pub initial_state: Option<InitialStateFlag>,
    /// Worker threads; results do not depend on it [default: all cores].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Search the knots unbounded, the excitations clamped to [0, 1] (the search before the
    /// knots were bounded) [default: every knot in [-4, 5] by CMA-ES' boundary
    /// transformation, see the README].
    #[arg(long)]
    pub unbounded: bool,
    /// Search every knot in [LO, HI] (the boundary transformation; the excitations are clamped
    /// to [0, 1] all the same, so a knot beyond them makes a steeper, saturated ramp)
    /// [default: -4,5].
    #[arg(
        long,
        value_name = "LO,HI",
        conflicts_with = "unbounded",
        allow_hyphen_values = true
    )]
    pub knot_bounds: Option<String>,
    /// The model starts in the air on purpose (a drop jump): as if its file said
    /// `"starts_airborne": true`, so a friction body above the ground is not refused.
    #[arg(long)]
    pub starts_airborne: bool,
    /// Touchdowns that end a rollout (1: stop at the apex; more: allow hops) [default: 1].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub landings: Option<u64>,
    /// Generations of one CMA-ES run; the budget is spent in consecutive runs of this length
    /// from the initial mean with fresh seeds (a multi-start: the default budget is four runs)
    /// [default: 30].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub run_generations: Option<u64>,
    /// Population growth factor per restart: 2 doubles it each restart (IPOP-CMA-ES), 1 keeps
    /// it (a multi-start) [default: 1].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=16))]
    pub restart_growth: Option<u64>,
    /// Most restarts after the first run [default: as many as the budget allows].
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=1000))]
    pub restarts: Option<u64>,
    /// Weight of the mean activation in the objective [default: 0.05].
    #[arg(long)]
    pub w_activation: Option<f64>,
    /// Two-legged models: share every knot between the muscles NAME_r and NAME_l (one knot
    /// vector per pair, so both sides get the same excitation; a muscle without its partner
    /// keeps its own); refused for a model with no such pair.
    #[arg(long)]
    pub symmetric: bool,
    /// No progress; stdout holds the run folder's path alone, on one line.
    #[arg(long, conflicts_with = "json")]
    pub quiet: bool,
    /// JSON Lines events on stdout (start, generation, finish) instead of human-readable progress.
    #[arg(long)]
    pub json: bool,
}

/// `jump optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Built-in model name (human, human-calibrated, human-full, ostrich, fish), or path to a JSON model file or
    /// an OpenSim .osim file (imported as `jump import` does).
    #[arg(required_unless_present = "resume")]
    pub model: Option<String>,
    /// Settings.
    #[command(flatten)]
    pub flags: OptimizeFlags,
    /// Run folder; an existing non-empty one is refused unless --force [default:
    /// runs/<model>-<measure>-seed<N> (<model>-distance-seed<N> with --objective distance), with
    /// a numeric suffix if it exists].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Reuse an existing --out folder.
    #[arg(long)]
    pub force: bool,
    /// Resume the run in this folder (optionally with another --generations or --threads;
    /// the other settings are those of its run.json and cannot be changed).
    #[arg(long, conflicts_with_all = ["model", "out", "force"])]
    pub resume: Option<PathBuf>,
    /// Search by the model's curriculum of start poses (its "curriculum"): a first search from
    /// one of its "poses", then warm-started searches from poses ever nearer its own, each a
    /// run folder inside --out, the last one's files copied into --out (README, "A curriculum
    /// of start poses"). The default for a model that has a curriculum (the built-in human).
    #[arg(long, conflicts_with = "resume")]
    pub curriculum: bool,
    /// One search from the model's own start pose even where the model has a curriculum
    /// (which `jump optimize` otherwise runs): the settings flags then apply to that search.
    #[arg(long, conflicts_with_all = ["resume", "curriculum"])]
    pub no_curriculum: bool,
}

/// `jump simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Built-in model name, or path to a JSON or .osim model (not with --from, which replays
    /// the run's own model copy).
    #[arg(required_unless_present = "from", conflicts_with = "from")]
    pub model: Option<String>,
    /// Parameters file: `{"<MUSCLE>": [knot values], ...}` (the shape of `best_params`).
    #[arg(long, conflicts_with = "from", required_unless_present_any = ["from", "scone_par"])]
    pub params: Option<PathBuf>,
    /// A SCONE solution (.par: one `NAME VALUE MEAN STD` a line, `MUSCLE.Y0`, `MUSCLE.DT0`,
    /// `MUSCLE.Y1`) replayed as SCONE replays it: piecewise-constant controls (2 points
    /// unless --controls), the pair NAME_r/NAME_l sharing a side-free name, SCONE's initial
    /// state and --objective peak-com.
    #[arg(long, value_name = "FILE.par", conflicts_with_all = ["from", "params", "symmetric"])]
    pub scone_par: Option<PathBuf>,
    /// Excitation controls of --params / --scone-par (as `jump optimize --controls`)
    /// [default: spline; piecewise-constant:2 with --scone-par].
    #[arg(long, value_name = "spline|piecewise-constant:N", value_parser = parse_controls, conflicts_with = "from")]
    pub controls: Option<jump_opt::controls::ControlKind>,
    /// The initial state (with --params; --scone-par: scone) [default: model].
    #[arg(long, value_enum, conflicts_with = "from")]
    pub initial_state: Option<InitialStateFlag>,
    /// Replay the best solution of this run folder.
    #[arg(long)]
    pub from: Option<PathBuf>,
    /// With --from: replay instead the run's first evaluation that failed so (a `kind` of its
    /// result.json's `failures`, e.g. `constraint_violated`).
    #[arg(long, requires = "from", value_name = "KIND")]
    pub failure: Option<String>,
    /// Output folder (default: runs/<model>-simulate, suffixed if it exists).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// What the rollout is scored by (with --params) [default: height].
    #[arg(long, value_enum, conflicts_with = "from")]
    pub objective: Option<ObjectiveFlag>,
    /// Measurement point (with --params; --from uses the run's).
    #[arg(long, conflicts_with = "from")]
    pub measure: Option<String>,
    /// Spline time span, s (with --params; --from uses the run's).
    #[arg(long, conflicts_with = "from")]
    pub duration: Option<f64>,
    /// Touchdowns that end the rollout (with --params; --from uses the run's).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100), conflicts_with = "from")]
    pub landings: Option<u64>,
    /// Knots shared between NAME_r and NAME_l, as `jump optimize --symmetric` (with --params:
    /// the file may then give one muscle of a pair for both; a run's result.json and --from
    /// use the run's).
    #[arg(long, conflicts_with = "from")]
    pub symmetric: bool,
    /// The model starts in the air on purpose (a drop jump): as if its file said
    /// `"starts_airborne": true`.
    #[arg(long, conflicts_with = "from")]
    pub starts_airborne: bool,
    /// Reuse an existing --out folder.
    #[arg(long)]
    pub force: bool,
}

/// `jump sweep`: plan a grid of cases, run them (here, or one case per Slurm array task) and
/// merge their results.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Built-in model name, or path to a JSON or .osim model.
    #[arg(required_unless_present_any = ["run_case", "merge", "resume"])]
    pub model: Option<String>,
    /// `PATH=V1,V2,...`, e.g. `muscles.VAS.max_force=4000,6000` or
    /// `objective.w_activation=0,0.1`. Repeat for a grid.
    #[arg(long = "set", required_unless_present_any = ["run_case", "merge", "resume"])]
    pub set: Vec<String>,
    /// Settings of every case.
    #[command(flatten)]
    pub flags: OptimizeFlags,
    /// Sweep folder (default: runs/<model>-sweep, suffixed). A folder holding the same sweep
    /// is resumed: finished cases are kept, partial ones go on from their journals.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Start the sweep in --out over: every case from scratch, whatever the folder holds.
    #[arg(long)]
    pub force: bool,
    /// Validate every case and write plan.json, each case's run folder (with its run.json) and
    /// sweep.sbatch (a Slurm array script, one task per case); run nothing.
    #[arg(long)]
    pub plan: bool,
    /// Slurm settings of sweep.sbatch.
    #[command(flatten)]
    pub slurm: SlurmFlags,
    /// Run cases of the sweep planned in this folder (which ones: --case or --shard); each
    /// case resumes from its journal if it was started before.
    #[arg(
        long,
        value_name = "SWEEP_DIR",
        conflicts_with_all = ["model", "set", "out", "force", "plan", "merge", "resume"]
    )]
    pub run_case: Option<PathBuf>,
    /// With --run-case: the case K (`3`, `003` or `case-003`), or `env`: K from
    /// SLURM_ARRAY_TASK_ID (from 1), else from Kubernetes' JOB_COMPLETION_INDEX (from 0).
    #[arg(long, value_name = "K|env", requires = "run_case", conflicts_with = "shard")]
    pub case: Option<String>,
    /// With --run-case: every N-th case from case I (I from 1 to N): I, I + N, I + 2N, ...,
    /// one after the other.
    #[arg(long, value_name = "I/N", requires = "run_case")]
    pub shard: Option<String>,
    /// Write sweep.csv and the plots of the sweep in this folder from the cases' results; list
    /// the cases that failed or have not finished (exit 1 if there are any).
    #[arg(
        long,
        value_name = "SWEEP_DIR",
        conflicts_with_all = ["model", "set", "out", "force", "plan", "resume"]
    )]
    pub merge: Option<PathBuf>,
    /// Go on with the sweep in this folder on this machine: finished cases are kept, partial
    /// ones resume from their journals, the rest are run; then merge.
    #[arg(
        long,
        value_name = "SWEEP_DIR",
        conflicts_with_all = ["model", "set", "out", "force", "plan"]
    )]
    pub resume: Option<PathBuf>,
}

/// The Slurm settings written into `sweep.sbatch`.
#[derive(Debug, Clone, Args)]
pub struct SlurmFlags {
    /// Slurm partition of the array tasks [default: the cluster's default partition].
    #[arg(long, conflicts_with_all = ["run_case", "merge", "resume"])]
    pub partition: Option<String>,
    /// Time limit of each array task, in Slurm's format (`MM`, `HH:MM:SS`, `D-HH:MM`, ...)
    /// [default: the partition's].
    #[arg(long, value_name = "TIME", conflicts_with_all = ["run_case", "merge", "resume"])]
    pub time_limit: Option<String>,
    /// CPUs of each array task, the threads of its case [default: 1].
    #[arg(
        long,
        value_parser = clap::value_parser!(u64).range(1..=1024),
        conflicts_with_all = ["run_case", "merge", "resume"]
    )]
    pub cpus_per_task: Option<u64>,
    /// Most array tasks running at once (`#SBATCH --array=1-N%M`) [default: every case].
    #[arg(
        long,
        value_name = "M",
        value_parser = clap::value_parser!(u64).range(1..=1_000_000),
        conflicts_with_all = ["run_case", "merge", "resume"]
    )]
    pub max_running: Option<u64>,
}

/// `jump view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Run folder written by `jump optimize` (or a sweep's case-NNN folder).
    pub run_dir: PathBuf,
    /// Where to write the page [default: RUN_DIR/viewer.html].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `jump models`.
#[derive(Debug, Args)]
pub struct ModelsArgs {
    /// Built-in model names or paths to JSON or .osim model files (default: every built-in
    /// model).
    pub models: Vec<String>,
}

/// `jump bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Models to measure (default: every built-in model: human human-calibrated human-full ostrich fish).
    pub models: Vec<String>,
    /// Rollouts per generation (the paper's population: 40).
    #[arg(long, default_value_t = 40)]
    pub rollouts: usize,
    /// Generations to time, each a batch of `--rollouts` distinct parameter vectors evaluated
    /// one after the other (1 thread) and in parallel (`--threads`), as the optimiser does.
    #[arg(long, default_value_t = 5)]
    pub generations: usize,
    /// Threads of the parallel figure [default: all cores].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// How the parallel figure spreads a generation over the threads.
    #[arg(long, value_enum, default_value_t = BenchSchedule::Balanced)]
    pub schedule: BenchSchedule,
    /// Which parameter vectors the generations evaluate.
    #[arg(long, value_enum, default_value_t = BenchSamples::Synthetic)]
    pub samples: BenchSamples,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

/// `jump bench --samples`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchSamples {
    /// Fixed vectors spread around all knots 0.3 (rollouts of similar length).
    Synthetic,
    /// The generations of a CMA-ES run from all knots 0.3 (recorded on one thread first), as
    /// uneven in length as those of `jump optimize`.
    Cmaes,
}

/// `jump bench --schedule`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchSchedule {
    /// One rollout at a time, any thread takes the next (`jump optimize`'s schedule).
    Balanced,
    /// rayon's `par_iter` over the generation (contiguous chunks per thread), the schedule of
    /// the `cmaes` crate's own `next_parallel()`.
    Rayon,
}
