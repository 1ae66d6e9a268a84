//! `jump optimize`: settings => run folder with run.json, journal.jsonl, result.json,
//! trajectory.csv, trajectory.sto, convergence.svg, filmstrip.svg, viewer.html.

use crate::cli::{OptimizeArgs, OptimizeFlags};
use crate::export::{self, write_atomic, LinePlot, LockError, RunLock, Series};
use crate::progress::{emit, Mode, Progress};
use crate::result_json::{ResultGeneration, ResultJson};
use crate::settings::{RunJson, RunSettings, Session};
use crate::signals::{shell_word, StopRequest, StopSignal};
use crate::trajectory::{self, Trajectory};
use crate::{builtin, json_input, UsageError};
use anyhow::{Context, Result};
use jump_opt::cmaes_driver::{DriverError, OptimizeResult, Optimizer};
use jump_opt::journal::{JournalContents, JournalError, JournalLine, JournalWriter};
use jump_opt::observer::RunStopReason;
use jump_opt::rollout::JumpProblem;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use strand_sim::Model;

/// Files of a run folder.
pub const RUN_JSON: &str = "run.json";
/// The journal.
pub const JOURNAL: &str = "journal.jsonl";
/// The result.
pub const RESULT_JSON: &str = "result.json";

/// Entry point of `jump optimize`: the signal that stopped it (SIGINT, SIGTERM), if one came.
pub fn run(args: OptimizeArgs) -> Result<Option<StopSignal>> {
    // From here on the first SIGINT or SIGTERM stops the run at a generation boundary.
    let stop = StopRequest::install().context("installing the SIGINT and SIGTERM handlers")?;
    if let Some(dir) = &args.resume {
        return resume(dir, &args.flags, &stop);
    }
    let name = args
        .model
        .as_deref()
        .ok_or_else(|| UsageError("give a MODEL or --resume DIR".into()))?;
    let loaded = builtin::load(name)?;
    let settings = RunSettings::from_flags(&args.flags, &loaded.model)?;
    let model = Arc::new(loaded.model);
    let problem = make_problem(&model, &settings)?;
    let out = prepare_out(
        args.out.as_deref(),
        args.force,
        &format!(
            "{}-{}-seed{}",
            model.name(),
            settings.measure(),
            settings.cmaes.seed
        ),
    )?;
    let lock = RunLock::acquire(&out)?;
    after_lock(&lock, &out);
    let mut manifest = RunJson {
        jump_version: env!("CARGO_PKG_VERSION").to_string(),
        command: std::env::args().collect(),
        model_source: loaded.source,
        settings: settings.clone(),
        model: model.spec.clone(),
        sessions: Vec::new(),
    };
    write_json(&out.join(RUN_JSON), &manifest)?;
    let journal_path = out.join(JOURNAL);
    if journal_path.exists() {
        std::fs::remove_file(&journal_path)
            .with_context(|| format!("removing old {}", journal_path.display()))?;
    }
    let mut journal = JournalWriter::create(&journal_path)?;
    let mode = Mode::choose(args.flags.quiet, args.flags.json);
    let outcome = execute(&problem, &mut manifest, &out, &[], &mut journal, mode, &stop)?;
    drop(lock);
    Ok(report_stop(&outcome, &out))
}

/// After the lock is released: one line on stderr if a signal came, with the command that
/// resumes an interrupted run; the signal, for the exit code.
fn report_stop(outcome: &Outcome, dir: &Path) -> Option<StopSignal> {
    let signal = outcome.signal?;
    if outcome.interrupted {
        errln!(
            "interrupted by {} after {} of {} generations; resume with: {}",
            signal.name(),
            outcome.generations,
            outcome.budget,
            resume_command(dir)
        );
    } else {
        errln!(
            "note: {} came after the last generation; the run is complete",
            signal.name()
        );
    }
    Some(signal)
}

/// The command that resumes the run in `dir`, for this process's working directory: the
/// program as it was called, `optimize --resume DIR` (the budget and the thread count are in
/// the run's run.json).
pub fn resume_command(dir: &Path) -> String {
    let program = std::env::args().next().unwrap_or_else(|| "jump".to_string());
    format!(
        "{} optimize --resume {}",
        shell_word(&program),
        shell_word(&dir.display().to_string())
    )
}

/// Once the run folder is ours: report a stale lock taken over, and remove the temporary files
/// of atomic writes that a killed run left behind.
pub fn after_lock(lock: &RunLock, dir: &Path) {
    if let Some(n) = lock.note() {
        errln!("note: {n}");
    }
    let removed = export::remove_leftover_temp_files(dir);
    if !removed.is_empty() {
        errln!(
            "note: removed {} temporary file(s) left by an interrupted run in {}",
            removed.len(),
            dir.display()
        );
    }
}

/// Validate settings against the model and build the problem.
pub fn make_problem(model: &Arc<Model>, settings: &RunSettings) -> Result<JumpProblem> {
    settings.cmaes.validate().map_err(|e| UsageError(e.to_string()))?;
    JumpProblem::new(model.clone(), settings.jump.clone()).map_err(|e| UsageError(e.to_string()).into())
}

/// Create the run folder: `--out` (refused if non-empty without `--force`) or a fresh
/// `runs/<stem>[-N]`.
pub fn prepare_out(out: Option<&Path>, force: bool, stem: &str) -> Result<PathBuf> {
    match out {
        Some(p) => {
            export::create_run_dir(p, force).map_err(|e| UsageError(e.to_string()))?;
            Ok(p.to_path_buf())
        }
        None => {
            std::fs::create_dir_all("runs").context("creating the runs/ folder")?;
            Ok(export::create_unique_run_dir(Path::new("runs"), stem)?)
        }
    }
}

/// Read and check `<dir>/run.json`: its contents and its validated model.
pub fn read_run_json(dir: &Path) -> Result<(RunJson, Model)> {
    let run_json = dir.join(RUN_JSON);
    let text = json_input::read_text(
        &run_json,
        "run record",
        &format!("is {} a run folder made by `jump optimize`?", dir.display()),
    )?;
    let manifest: RunJson = json_input::parse(&run_json, &text, None)?;
    let model = Model::from_spec(manifest.model.clone())
        .map_err(|e| e.with_origin(&run_json.display().to_string()))?;
    Ok((manifest, model))
}

/// The settings flags given on the command line that a resume cannot honour (the run's
/// settings are fixed in its run.json; only the budget and the thread count may change).
pub fn fixed_on_resume(flags: &OptimizeFlags) -> Vec<&'static str> {
    let OptimizeFlags {
        measure,
        seed,
        generations: _,
        population,
        sigma,
        knots,
        duration,
        initial_mean,
        threads: _,
        landings,
        restarts,
        run_generations,
        w_activation,
        quiet: _,
        json: _,
    } = flags;
    [
        ("--measure", measure.is_some()),
        ("--seed", seed.is_some()),
        ("--population", population.is_some()),
        ("--sigma", sigma.is_some()),
        ("--knots", knots.is_some()),
        ("--duration", duration.is_some()),
        ("--initial-mean", initial_mean.is_some()),
        ("--landings", landings.is_some()),
        ("--restarts", restarts.is_some()),
        ("--run-generations", run_generations.is_some()),
        ("--w-activation", w_activation.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect()
}

fn resume(dir: &Path, flags: &OptimizeFlags, stop: &StopRequest) -> Result<Option<StopSignal>> {
    let fixed = fixed_on_resume(flags);
    if !fixed.is_empty() {
        return Err(UsageError(format!(
            "--resume {}: {} cannot be changed on resume (the run keeps the settings of its \
             run.json); only --generations and --threads (and --quiet, --json) may be given; \
             drop {} or start a new run with --out",
            dir.display(),
            fixed.join(", "),
            if fixed.len() == 1 { "it" } else { "them" }
        ))
        .into());
    }
    let (mut manifest, model) = read_run_json(dir)?;
    let model = Arc::new(model);
    if let Some(g) = flags.generations {
        manifest.settings.cmaes.max_generations = g as usize;
    }
    if let Some(t) = flags.threads {
        manifest.settings.cmaes.threads = t as usize;
    }
    let settings = manifest.settings.clone();
    let problem = make_problem(&model, &settings)?;
    let lock = RunLock::acquire(dir).map_err(|e| match e {
        LockError::Held { pid, .. } => UsageError(format!(
            "cannot resume {}: the run folder is in use by another jump process{}; wait for it \
             to finish, or stop it and resume again",
            dir.display(),
            pid.map_or(String::new(), |p| format!(" (pid {p})"))
        ))
        .into(),
        other => anyhow::Error::from(other),
    })?;
    after_lock(&lock, dir);
    let journal_path = dir.join(JOURNAL);
    let (mut journal, contents) = open_journal(dir)?;
    let done = contents.lines.len();
    let budget = manifest.settings.cmaes.max_generations;
    if budget < done {
        return Err(UsageError(format!(
            "--resume {}: the run already has {done} generations, so --generations {budget} would \
             replace its result with a worse, shorter one; give --generations above {done} to go \
             on, or start a new run with --out to compare a smaller budget",
            dir.display()
        ))
        .into());
    }
    let mode = Mode::choose(flags.quiet, flags.json);
    if budget == done && finished_result(dir).map(|r| r.generations.len()) == Some(done) {
        // Everything up to the budget is journaled and written: change nothing.
        match mode {
            Mode::Json => emit(json!({
                "type": "finish", "out": dir.display().to_string(), "nothing_to_do": true,
                "generations": done,
            })),
            Mode::Quiet => outln!("{}", dir.display())?,
            _ => outln!(
                "nothing to do: {} already has its {done} generations (give --generations above \
                 {done} to go on)",
                dir.display()
            )?,
        }
        return Ok(None);
    }
    if let Some(w) = &contents.warning {
        errln!("warning: {}: {w}", journal_path.display());
    }
    write_json(&dir.join(RUN_JSON), &manifest)?;
    if mode == Mode::Lines || mode == Mode::Bar {
        errln!(
            "resuming {}: replaying {} journaled generations",
            dir.display(),
            contents.lines.len()
        );
    }
    let outcome = execute(
        &problem,
        &mut manifest,
        dir,
        &contents.lines,
        &mut journal,
        mode,
        stop,
    )?;
    drop(lock);
    Ok(report_stop(&outcome, dir))
}

/// The journal of the run in `dir`, opened to go on from where it ends: its lines to replay (a
/// damaged last line dropped, with a warning in the contents), or a fresh journal if there is
/// none yet. Damage anywhere else is bad input (the message says how to repair it).
pub fn open_journal(dir: &Path) -> Result<(JournalWriter, JournalContents)> {
    let journal_path = dir.join(JOURNAL);
    if !journal_path.exists() {
        let fresh = JournalContents {
            lines: Vec::new(),
            warning: None,
            valid_len: 0,
            missing_newline: false,
        };
        return Ok((JournalWriter::create(&journal_path)?, fresh));
    }
    JournalWriter::resume(&journal_path).map_err(|e| match e {
        JournalError::Parse { .. } => anyhow::Error::from(UsageError(format!(
            "{}: {e}; only a damaged last line is repaired on resume: restore the file, or cut \
             it after the last good line to resume from there",
            journal_path.display()
        ))),
        other => other.into(),
    })
}

/// `<dir>/result.json` if it is there, readable and not that of an interrupted run: the
/// result of a finished run.
pub fn finished_result(dir: &Path) -> Option<ResultJson> {
    let text = std::fs::read_to_string(dir.join(RESULT_JSON)).ok()?;
    let result: ResultJson = serde_json::from_str(&text).ok()?;
    (!result.interrupted).then_some(result)
}

/// Serialise `value` as pretty JSON and write it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Evaluations that hit the failure penalty (diverged or solver failure).
pub fn failed_evaluations(result: &OptimizeResult, penalty: f64) -> usize {
    result
        .generations
        .iter()
        .flat_map(|g| g.fitness.iter())
        .filter(|f| f.to_bits() == penalty.to_bits())
        .count()
}

/// What [`execute`] did.
#[derive(Debug)]
pub struct Outcome {
    /// The result written; `None` if a signal stopped the run before its first generation
    /// (then only run.json's session was written).
    pub result: Option<ResultJson>,
    /// Whether a signal stopped the run before its budget was spent.
    pub interrupted: bool,
    /// The signal that came during the run, whether or not it cut the run short.
    pub signal: Option<StopSignal>,
    /// Generations the run has (replayed ones included).
    pub generations: usize,
    /// Its generation budget.
    pub budget: usize,
}

/// Run (or finish) the optimisation and write every output file. Between generations it
/// looks at `stop`: once a signal came, the run ends at that boundary and the files hold the
/// best so far, marked as interrupted.
pub fn execute(
    problem: &JumpProblem,
    manifest: &mut RunJson,
    out: &Path,
    replay: &[JournalLine],
    journal: &mut JournalWriter,
    mode: Mode,
    stop: &StopRequest,
) -> Result<Outcome> {
    let settings = &manifest.settings.clone();
    let model = problem.model().clone();
    let c = &settings.cmaes;
    let label = format!("{}/{}", model.name(), settings.measure());
    if mode == Mode::Json {
        emit(json!({
            "type": "start", "model": model.name(), "measure": settings.measure(), "seed": c.seed,
            "population": c.population, "generations": c.max_generations, "threads": c.threads,
            "dim": problem.dim(), "replayed": replay.len().min(c.max_generations), "out": out.display().to_string(),
        }));
    }
    let started = std::time::Instant::now();
    let mut progress = Progress::new(mode, c.max_generations, &label);
    let x0 = settings
        .initial_mean
        .vector(model.muscles.len(), settings.jump.knots, settings.jump.duration);
    let optimizer = Optimizer::new(problem, &x0)
        .settings(c.clone())
        .replay(replay)
        .journal(journal)
        .observer(&mut progress);
    // The generation loop of `Optimizer::run`, with a look at the stop request between
    // generations.
    let result = (|| {
        let mut run = optimizer.start()?;
        loop {
            if stop.signal().is_some() {
                return run.interrupt();
            }
            let more = run.run_generation()?.is_some();
            if !more {
                return run.finish();
            }
        }
    })();
    progress.finish();
    let result = result.map_err(|e| match e {
        // The journal does not belong to this run's settings, model or jump version: bad input.
        DriverError::SampleCountMismatch { .. }
        | DriverError::ReplayMismatch { .. }
        | DriverError::ReplayVerification { .. } => anyhow::Error::from(UsageError(format!(
            "{}: {e}; the journal does not match {RUN_JSON} (edited, or written by another \
             version of jump): restore it, or move it away to start the run over",
            journal.path().display()
        ))),
        other => anyhow::anyhow!(other).context("optimisation failed"),
    })?;
    let interrupted = result.stop_reason == RunStopReason::Interrupted;
    let budget = c.max_generations;
    let done = result.generations.len();
    let new_generations = done - result.replayed_generations;
    let replayed_evaluations: usize = result.generations[..result.replayed_generations]
        .iter()
        .map(|g| g.population)
        .sum();
    let session = |wall_time_s: f64| Session {
        command: std::env::args().collect(),
        replayed_generations: result.replayed_generations,
        new_generations,
        new_evaluations: result.evaluations - replayed_evaluations,
        wall_time_s,
    };
    if done == 0 {
        // Stopped before its first generation: no best so far to write; the session is recorded.
        manifest.sessions.push(session(started.elapsed().as_secs_f64()));
        write_json(&out.join(RUN_JSON), &*manifest)?;
        if mode == Mode::Json {
            emit(json!({
                "type": "finish", "out": out.display().to_string(), "interrupted": true,
                "interrupted_by": stop.signal().map(StopSignal::name), "generations": 0,
                "resume": resume_command(out),
            }));
        }
        return Ok(Outcome {
            result: None,
            interrupted,
            signal: stop.signal(),
            generations: 0,
            budget,
        });
    }
    let interrupted_by = stop.signal().filter(|_| interrupted).map(StopSignal::name);
    // What the plots say of an interrupted run.
    let cut = if interrupted {
        format!(", interrupted after {done} of {budget} generations")
    } else {
        String::new()
    };
    let rec = Trajectory::record(problem, &result.best_x)?;
    if rec.report.objective.to_bits() != result.best_fitness.to_bits() {
        errln!(
            "warning: replaying the best parameters gave objective {} instead of {} (non-deterministic objective?)",
            rec.report.objective, result.best_fitness
        );
    }
    let title = trajectory::run_title(&model, settings.measure(), &rec, interrupted);
    trajectory::write_motion_files(out, &model, problem, &rec, &title)?;
    write_atomic(
        out.join("convergence.svg"),
        convergence_svg(&result, &format!("{label}{cut}")),
    )
    .context("writing convergence.svg")?;
    let wall = started.elapsed().as_secs_f64();
    manifest.sessions.push(session(wall));
    let total_wall: f64 = manifest.sessions.iter().map(|s| s.wall_time_s).sum();
    write_json(&out.join(RUN_JSON), &*manifest)?;
    let r = &rec.report;
    let result_json = ResultJson {
        threads: c.threads,
        objective: result.best_fitness,
        evaluations: result.evaluations,
        failed_evaluations: failed_evaluations(&result, settings.jump.failure_penalty),
        wall_time_s: total_wall,
        sessions: manifest.sessions.len(),
        interrupted,
        interrupted_by: interrupted_by.map(String::from),
        generations: result
            .generations
            .iter()
            .map(|g| ResultGeneration {
                generation: g.generation + 1,
                best: g.best,
                mean: g.mean,
                median: g.median,
                sigma: g.sigma,
            })
            .collect(),
        ..ResultJson::from_trajectory(&model, settings, &result.best_x, &rec)
    };
    write_json(&out.join(RESULT_JSON), &result_json)?;
    let fmt_t = |t: Option<f64>| t.map_or("none".to_string(), |t| format!("{} s", crate::fixed(t, 3)));
    match mode {
        Mode::Json => emit(json!({
            "type": "finish", "out": out.display().to_string(), "objective": result_json.objective,
            "height_m": r.height_m, "com_rise_m": r.com_rise_m, "takeoff_time_s": r.takeoff_time_s,
            "evaluations": result.evaluations, "replayed_generations": result.replayed_generations,
            "new_generations": new_generations, "new_evaluations": result.evaluations - replayed_evaluations,
            "session_wall_time_s": wall, "wall_time_s": total_wall,
            "interrupted": interrupted, "interrupted_by": interrupted_by,
            "resume": interrupted.then(|| resume_command(out)),
        })),
        Mode::Silent => {}
        Mode::Quiet => outln!("{}", out.display())?,
        _ => {
            outln!("run folder: {}", out.display())?;
            if interrupted {
                outln!("interrupted after {done} of {budget} generations: the best so far")?;
            }
            outln!(
                "height {} m  CoM rise {} m  CoM dip {} m  takeoff {}  stop {}",
                crate::fixed(r.height_m, 3),
                crate::fixed(r.com_rise_m, 3),
                crate::fixed(r.com_dip_m, 3),
                fmt_t(r.takeoff_time_s),
                result_json.stop_reason
            )?;
            if result.replayed_generations > 0 {
                outln!(
                    "{} evaluations ({} failed): {} replayed from the journal ({} generations), {} new \
                     ({} generations) in {:.1} s on {} threads; {:.1} s over {} sessions",
                    result.evaluations,
                    result_json.failed_evaluations,
                    replayed_evaluations,
                    result.replayed_generations,
                    result.evaluations - replayed_evaluations,
                    new_generations,
                    wall,
                    c.threads,
                    total_wall,
                    manifest.sessions.len()
                )?;
            } else {
                outln!(
                    "{} evaluations ({} failed) in {:.1} s on {} threads",
                    result.evaluations,
                    result_json.failed_evaluations,
                    wall,
                    c.threads
                )?;
            }
        }
    }
    Ok(Outcome {
        result: Some(result_json),
        interrupted,
        signal: stop.signal(),
        generations: done,
        budget,
    })
}

/// Best-so-far, generation best and generation mean objective per generation (the paper's
/// Figure 10), generations numbered from 1, the start of every restart marked by a vertical
/// line. The y-range is chosen for the best-so-far line: it fills at least a third of the
/// height, however far a generation's mean (or a failure penalty) lies above it.
pub fn convergence_svg(result: &OptimizeResult, label: &str) -> String {
    let gens = &result.generations;
    let x = |g: usize| (g + 1) as f64;
    let best: Vec<(f64, f64)> = gens.iter().map(|g| (x(g.generation), g.best)).collect();
    let so_far: Vec<(f64, f64)> = gens.iter().map(|g| (x(g.generation), g.best_so_far)).collect();
    let mean: Vec<(f64, f64)> = gens.iter().map(|g| (x(g.generation), g.mean)).collect();
    let lo = so_far.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let first = so_far.first().map_or(lo + 1.0, |p| p.1);
    let span = (first - lo).max(1e-3);
    // The medians give context above the best-so-far line, but never squash it.
    let median_hi = gens
        .iter()
        .map(|g| g.median)
        .filter(|m| m.is_finite())
        .fold(first, f64::max);
    let hi = median_hi.min(first + 2.0 * span).max(lo + 1e-3);
    let pad = 0.1 * (hi - lo);
    let (ylo, yhi) = (lo - pad, hi + pad);
    let mut plot = LinePlot::new(
        format!("Convergence: {label}"),
        "generation",
        "objective (lower is better)",
    )
    .with_series(Series::new("best so far", so_far))
    .with_series(Series::new("generation best", best).with_dashes())
    .with_series(Series::new("generation mean", mean));
    // A vertical line where each restart after the first begins (a break between lines).
    let marks: Vec<(f64, f64)> = result
        .restarts
        .iter()
        .skip(1)
        .flat_map(|r| {
            let at = x(r.first_generation) - 0.5;
            [(at, ylo), (at, yhi), (f64::NAN, f64::NAN)]
        })
        .collect();
    if !marks.is_empty() {
        plot = plot.with_series(Series::new("restart", marks).with_color("#999999").with_dashes());
    }
    plot.y_range = Some((ylo, yhi));
    plot.to_svg()
}
