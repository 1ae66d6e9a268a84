//! `jump optimize`: settings => run folder with run.json, journal.jsonl, result.json,
//! trajectory.csv, trajectory.sto, convergence.svg, filmstrip.svg, viewer.html.

use crate::cli::{OptimizeArgs, OptimizeFlags};
use crate::events::Event;
use crate::progress::{Mode, Progress};
use crate::settings::{FromFlags, RunJson, RunSettings};
use crate::signals::{shell_word, StopRequest, StopSignal};
use crate::{builtin, Error};
use anyhow::{Context, Result};
use jump_opt::journal::{JournalLine, JournalWriter};
use jump_opt::rollout::{JumpProblem, Objective};
use jump_report::export::{self, LockError, RunLock};
use jump_report::files::{JOURNAL, RUN_JSON};
use jump_report::format::count;
use jump_report::record::optimize_into;
pub use jump_report::run_folder::{
    finished_result, make_problem, open_journal, read_run_json, start_run, write_json,
};
use jump_report::ResultJson;
use std::path::Path;
use std::sync::Arc;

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
        .ok_or_else(|| Error::Input("give a MODEL or --resume DIR".into()))?;
    let options = builtin::LoadOptions {
        starts_airborne: args.flags.starts_airborne,
        ..Default::default()
    };
    let loaded = builtin::load_with(name, options)?;
    // A model with a curriculum runs it unless --no-curriculum says otherwise, or a flag asks
    // for what only a single search does (a budget, another objective): then one search, and
    // a note says so.
    let mut by_default = !args.curriculum && !args.no_curriculum && loaded.model.spec.curriculum.is_some();
    if by_default {
        if let Some(why) = crate::curriculum_cmd::single_search_reason(&args.flags, &loaded.model)? {
            by_default = false;
            if !args.flags.quiet && !args.flags.json {
                errln!(
                    "note: {} runs its curriculum of start poses by default; {why}, so this is one \
                     search from the model's own start pose (--no-curriculum says so and \
                     silences this note; README, \"A curriculum of start poses\")",
                    loaded.source
                );
            }
        }
    }
    if args.curriculum || by_default {
        return crate::curriculum_cmd::run(&args, loaded, &stop);
    }
    let settings = RunSettings::from_flags(&args.flags, &loaded.model)?;
    let model = Arc::new(loaded.model);
    let problem = make_problem(&model, &settings)?;
    let out = prepare_out(args.out.as_deref(), args.force, &settings.run_stem(model.name()))?;
    let mut manifest = RunJson::new(std::env::args().collect(), loaded.source, settings, &model);
    let (lock, mut journal) = start_run(&out, &manifest)?;
    after_lock(&lock, &out);
    let mode = Mode::choose(args.flags.quiet, args.flags.json);
    let outcome = execute(&problem, &mut manifest, &out, &[], &mut journal, mode, &stop)?;
    drop(lock);
    Ok(report_stop(&outcome, &out))
}

/// [`jump_report::run_folder::prepare_out`] in the command line's words: a non-empty `--out`
/// without `--force` is refused naming both flags (the library's error names none).
pub fn prepare_out(out: Option<&Path>, force: bool, stem: &str) -> Result<std::path::PathBuf> {
    jump_report::run_folder::prepare_out(out, force, stem).map_err(|e| {
        let nonempty = |p: &Path| std::fs::read_dir(p).is_ok_and(|mut d| d.next().is_some());
        match out {
            Some(p) if !force && nonempty(p) => {
                Error::Input(format!("{e}: give --force to reuse it, or another --out")).into()
            }
            Some(p) if p.exists() && !p.is_dir() => Error::Input(format!("{e} (--out)")).into(),
            _ => anyhow::Error::from(e),
        }
    })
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

/// The settings flags given on the command line that a resume cannot honour (the run's
/// settings are fixed in its run.json; only the budget and the thread count may change).
pub fn fixed_on_resume(flags: &OptimizeFlags) -> Vec<&'static str> {
    let OptimizeFlags {
        objective,
        measure,
        seed,
        generations: _,
        population,
        sigma,
        knots,
        duration,
        initial_mean,
        threads: _,
        unbounded,
        knot_bounds,
        starts_airborne,
        landings,
        restarts,
        restart_growth,
        run_generations,
        w_activation,
        symmetric,
        controls,
        initial_state,
        quiet: _,
        json: _,
    } = flags;
    [
        ("--objective", objective.is_some()),
        ("--measure", measure.is_some()),
        ("--seed", seed.is_some()),
        ("--population", population.is_some()),
        ("--sigma", sigma.is_some()),
        ("--knots", knots.is_some()),
        ("--duration", duration.is_some()),
        ("--initial-mean", initial_mean.is_some()),
        ("--unbounded", *unbounded),
        ("--knot-bounds", knot_bounds.is_some()),
        ("--starts-airborne", *starts_airborne),
        ("--landings", landings.is_some()),
        ("--restarts", restarts.is_some()),
        ("--restart-growth", restart_growth.is_some()),
        ("--run-generations", run_generations.is_some()),
        ("--w-activation", w_activation.is_some()),
        ("--symmetric", *symmetric),
        ("--controls", controls.is_some()),
        ("--initial-state", initial_state.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect()
}

fn resume(dir: &Path, flags: &OptimizeFlags, stop: &StopRequest) -> Result<Option<StopSignal>> {
    if dir.join(jump_report::files::CURRICULUM_JSON).exists() {
        return crate::curriculum_cmd::resume(dir, flags, stop);
    }
    // The objective may be repeated, not changed: a mismatch names run.json's field.
    if let Some(asked) = flags.objective.map(|o| o.objective()) {
        let (manifest, _) = read_run_json(dir)?;
        let has = manifest.settings.jump.objective;
        if asked != has {
            return Err(Error::Input(format!(
                "--resume {}: --objective {} differs from the run's objective, {} in {}'s                  settings.jump.objective; a run keeps its objective (its journal was scored by                  it): drop --objective, or start a new run with --out",
                dir.display(),
                asked.name(),
                has.name(),
                dir.join(RUN_JSON).display()
            ))
            .into());
        }
    }
    // --symmetric, --controls and --initial-state may be repeated as the run has them (a
    // copied command line), not changed.
    let jump = read_run_json(dir)
        .ok()
        .map(|(manifest, _)| manifest.settings.jump);
    let repeated = |flag: &str| {
        jump.as_ref().is_some_and(|j| match flag {
            "--symmetric" => j.symmetric,
            "--controls" => flags.controls == Some(j.controls),
            "--initial-state" => flags.initial_state.map(|s| s.initial_state()) == Some(j.initial_state),
            _ => false,
        })
    };
    let fixed: Vec<&str> = fixed_on_resume(flags)
        .into_iter()
        .filter(|f| *f != "--objective" && !repeated(f))
        .collect();
    if !fixed.is_empty() {
        return Err(Error::Input(format!(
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
    let old_budget = manifest.settings.cmaes.max_generations;
    if let Some(g) = flags.generations {
        manifest.settings.cmaes.max_generations = g as usize;
    }
    if let Some(t) = flags.threads {
        manifest.settings.cmaes.threads = t as usize;
    }
    let settings = manifest.settings.clone();
    let problem = make_problem(&model, &settings)?;
    let lock = RunLock::acquire(dir).map_err(|e| match e {
        LockError::Held { pid, .. } => Error::Input(format!(
            "cannot resume {}: the run folder is in use by another jump process{}; wait for it \
             to finish, or stop it and resume again",
            dir.display(),
            pid.map_or(String::new(), |p| format!(" (pid {p})"))
        ))
        .into(),
        other => anyhow::Error::from(Error::from(other)),
    })?;
    after_lock(&lock, dir);
    let journal_path = dir.join(JOURNAL);
    let (mut journal, contents) = open_journal(dir)?;
    let done = contents.lines.len();
    let budget = manifest.settings.cmaes.max_generations;
    if budget < done {
        return Err(Error::Input(format!(
            "--resume {}: the run already has {done} generations, so --generations {budget} would \
             replace its result with a worse, shorter one; give --generations above {done} to go \
             on, or start a new run with --out to compare a smaller budget",
            dir.display()
        ))
        .into());
    }
    let mode = Mode::choose(flags.quiet, flags.json);
    let finished = finished_result(dir).map(|r| r.generations.len()) == Some(done);
    // The last CMA-ES run ended and no restart is left: no budget makes the run go on.
    let last = contents.lines.last();
    let restarts_over =
        last.is_some_and(|l| !l.termination.is_empty() && l.restart >= manifest.settings.cmaes.ipop_restarts);
    if finished && restarts_over && budget > done && flags.generations.is_some() {
        return Err(Error::Input(format!(
            "--resume {}: the run ended after {done} of its {old_budget} generations: its last \
             CMA-ES run ended ({}) and --restarts {} leaves no restart, so --generations {budget} \
             would run nothing; start a new run with --out and more --restarts (or without \
             --restarts: as many as the budget allows)",
            dir.display(),
            last.map(|l| l.termination.join(", "))
                .unwrap_or_default()
                .replace(
                    "MaxGenerationsPerRestart",
                    &format!(
                        "MaxGenerationsPerRestart: its --run-generations {}",
                        manifest
                            .settings
                            .cmaes
                            .max_generations_per_restart
                            .unwrap_or(old_budget)
                    )
                ),
            manifest.settings.cmaes.ipop_restarts
        ))
        .into());
    }
    if finished && (budget == done || restarts_over) {
        // Everything up to the budget is journaled and written: change nothing.
        match mode {
            Mode::Json => Event::NothingToDo {
                out: dir.display().to_string(),
                nothing_to_do: true,
                generations: Some(done),
            }
            .emit(),
            Mode::Quiet => outln!("{}", dir.display())?,
            _ if budget != done => outln!(
                "nothing to do: {} is complete: its last CMA-ES run ended after {done} \
                 generations and no restart is left",
                dir.display()
            )?,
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
    let label = settings.label(model.name());
    if mode == Mode::Json {
        Event::Start {
            objective: settings.jump.objective.name(),
            model: model.name().to_string(),
            measure: settings.measure().to_string(),
            seed: c.seed,
            population: c.population,
            generations: c.max_generations,
            threads: c.threads,
            dim: problem.dim(),
            replayed: replay.len().min(c.max_generations),
            out: out.display().to_string(),
        }
        .emit();
    }
    let sharing = problem.sharing();
    if sharing.shares() && matches!(mode, Mode::Lines | Mode::Bar) {
        let pairs: Vec<String> = (0..sharing.n_controls())
            .filter(|&c| sharing.muscles_of(c).len() > 1)
            .map(|c| sharing.control_name(c))
            .collect();
        errln!(
            "symmetric knots: {} share their knots ({}): {} parameters searched instead of {}",
            count(pairs.len(), "muscle pair"),
            pairs.join(", "),
            problem.dim(),
            sharing.n_muscles() * settings.jump.params_per_muscle()
        );
    }
    let mut progress = Progress::new(mode, c.max_generations, &label);
    let command: Vec<String> = std::env::args().collect();
    let ran = optimize_into(
        problem,
        manifest,
        out,
        replay,
        journal,
        &mut progress,
        &|| stop.signal().map(StopSignal::name),
        &command,
    );
    progress.finish();
    let o = ran?;
    if let Some(r) = o.result.as_ref().filter(|r| r.nothing_succeeded()) {
        // No figure of such a run means anything (its "best" is a penalty): say why it failed.
        for line in r.failure_lines() {
            errln!("{line}");
        }
        return Err(Error::NothingSucceeded {
            evaluations: r.evaluations,
            dir: out.to_path_buf(),
        }
        .into());
    }
    for w in &o.warnings {
        errln!("warning: {w}");
    }
    let (budget, done) = (o.budget, o.generations);
    let (Some(result_json), Some(r)) = (o.result, o.report) else {
        if mode == Mode::Json {
            Event::StoppedBeforeStart {
                out: out.display().to_string(),
                interrupted: true,
                interrupted_by: stop.signal().map(StopSignal::name),
                generations: 0,
                resume: resume_command(out),
            }
            .emit();
        }
        return Ok(Outcome {
            result: None,
            interrupted: o.interrupted,
            signal: stop.signal(),
            generations: 0,
            budget,
        });
    };
    let interrupted = o.interrupted;
    match mode {
        Mode::Json => Event::Finished {
            out: out.display().to_string(),
            objective: result_json.objective,
            height_m: r.height_m,
            distance_m: r.distance_m,
            com_rise_m: r.com_rise_m,
            takeoff_time_s: r.takeoff_time_s,
            evaluations: result_json.evaluations,
            failed_evaluations: result_json.failed_evaluations,
            failures: result_json.failures.clone(),
            replayed_generations: o.replayed_generations,
            new_generations: o.new_generations,
            new_evaluations: o.new_evaluations,
            session_wall_time_s: o.session_wall_time_s,
            wall_time_s: o.wall_time_s,
            interrupted,
            interrupted_by: stop.signal().filter(|_| interrupted).map(StopSignal::name),
            resume: interrupted.then(|| resume_command(out)),
        }
        .emit(),
        Mode::Silent => {}
        Mode::Quiet => outln!("{}", out.display())?,
        _ => {
            outln!("run folder: {}", out.display())?;
            if interrupted {
                outln!("interrupted after {done} of {budget} generations: the best so far")?;
            }
            if settings.jump.objective == Objective::Distance {
                outln!("{}", jump_report::trajectory::score_caption(&r))?;
            }
            if settings.jump.objective == Objective::PeakCom {
                outln!("{}", jump_report::trajectory::peak_com_caption(&r))?;
            }
            outln!(
                "{}  CoM dip {} m  stop {}",
                jump_report::trajectory::jump_caption(&r),
                crate::fixed(r.com_dip_m, 3),
                result_json.stop_reason
            )?;
            if let Some(sc) = &result_json.step_check {
                if let Some(c) = sc.reported() {
                    outln!(
                        "at half the time step: {} {} m ({:+.2} mm{}; {} of the run's best samples checked)",
                        if result_json.distance.is_some() {
                            "scored distance"
                        } else if result_json.jump_measure.is_some() {
                            "SCONE score / 100"
                        } else {
                            "height"
                        },
                        crate::fixed(c.half_step_score_m, 3),
                        1e3 * (c.half_step_score_m - c.score_m),
                        if sc.holds { ", holds" } else { ", does NOT hold" },
                        sc.checked.len()
                    )?;
                }
            }
            if o.replayed_generations > 0 {
                outln!(
                    "{} evaluations ({} failed): {} replayed from the journal ({}), {} new \
                     ({}) in {:.1} s on {}; {:.1} s over {}",
                    result_json.evaluations,
                    result_json.failed_evaluations,
                    o.replayed_evaluations,
                    count(o.replayed_generations, "generation"),
                    o.new_evaluations,
                    count(o.new_generations, "generation"),
                    o.session_wall_time_s,
                    count(c.threads, "thread"),
                    o.wall_time_s,
                    count(manifest.sessions.len(), "session")
                )?;
            } else {
                outln!(
                    "{} evaluations ({} failed) in {:.1} s on {}",
                    result_json.evaluations,
                    result_json.failed_evaluations,
                    o.session_wall_time_s,
                    count(c.threads, "thread")
                )?;
            }
            for line in result_json.failure_lines() {
                outln!("{line}")?;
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
