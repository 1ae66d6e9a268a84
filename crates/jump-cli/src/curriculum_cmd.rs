//! `jump optimize MODEL --curriculum`: the model's curriculum of start poses
//! (jump_report::curriculum), each search an ordinary run folder inside OUT, and at the end the
//! last stage's files copied into OUT itself (so `jump simulate --from OUT` and `jump view OUT`
//! replay the result). OUT/curriculum.json records the stages; `jump optimize --resume OUT`
//! goes on where a stopped curriculum stopped (a stage cut short runs again from its start).

use crate::cli::{OptimizeArgs, OptimizeFlags};
use crate::events::Event;
use crate::optimize_cmd::{after_lock, execute, prepare_out, resume_command, start_run, write_json};
use crate::progress::Mode;
use crate::settings::{request, RunJson};
use crate::signals::{StopRequest, StopSignal};
use crate::Error;
use anyhow::{Context, Result};
use jump_report::builtin::LoadedModel;
use jump_report::curriculum::{self, CurriculumRecord, Driven, StageRow, StageRunner};
use jump_report::files::CURRICULUM_JSON;
use jump_report::run_folder::make_problem;
use jump_report::settings::RunSettings;
use jump_report::ResultJson;
use std::path::Path;
use std::sync::Arc;
use strand_sim::Model;

/// The flags a curriculum sets for each of its searches (from the model's `curriculum`), so
/// that giving one is refused.
fn set_by_curriculum(flags: &OptimizeFlags) -> Vec<&'static str> {
    let given = [
        ("--knots", flags.knots.is_some()),
        ("--duration", flags.duration.is_some()),
        ("--initial-mean", flags.initial_mean.is_some()),
        ("--population", flags.population.is_some()),
        ("--generations", flags.generations.is_some()),
        ("--run-generations", flags.run_generations.is_some()),
        ("--sigma", flags.sigma.is_some()),
        ("--controls", flags.controls.is_some()),
    ];
    given.iter().filter(|(_, g)| *g).map(|(f, _)| *f).collect()
}

/// Why `flags` ask for a single search of `model` instead of its curriculum, if they do: a flag
/// the curriculum sets for its searches, or what its first search refuses (another objective).
pub fn single_search_reason(flags: &OptimizeFlags, model: &Model) -> Result<Option<String>> {
    let set = set_by_curriculum(flags);
    if !set.is_empty() {
        return Ok(Some(format!("{} given", set.join(", "))));
    }
    let request = request(flags)?;
    Ok(curriculum::check_start(model, &request)
        .err()
        .map(|e| format!("its curriculum does not take these settings ({e})")))
}

/// Start the curriculum of `loaded` into a new folder.
pub fn run(args: &OptimizeArgs, loaded: LoadedModel, stop: &StopRequest) -> Result<Option<StopSignal>> {
    if loaded.model.spec.curriculum.is_none() {
        return Err(Error::Input(format!(
            "{}: --curriculum: the model has no \"curriculum\" (its searches from one of its \
             \"poses\"; the README's \"A curriculum of start poses\"): add one to the model file, \
             or drop --curriculum",
            loaded.source
        ))
        .into());
    }
    let set = set_by_curriculum(&args.flags);
    if !set.is_empty() {
        return Err(Error::Input(format!(
            "--curriculum: {} {} set by the model's curriculum for each of its searches (its \
             \"curriculum\" fields); drop {}, or change the model's curriculum",
            set.join(", "),
            if set.len() == 1 { "is" } else { "are" },
            if set.len() == 1 { "it" } else { "them" }
        ))
        .into());
    }
    let request = request(&args.flags)?;
    curriculum::check_start(&loaded.model, &request)
        .map_err(|e| Error::Input(format!("{}: {e}", loaded.source)))?;
    // The folder's default name: the model, "curriculum" and the seed.
    let seed = RunSettings::resolve(&request, &loaded.model)?.settings.cmaes.seed;
    let stem = format!("{}-curriculum-seed{seed}", loaded.model.name());
    let out = prepare_out(args.out.as_deref(), args.force, &stem)?;
    let lock = lock_folder(&out)?;
    curriculum::clear_previous(&out)?;
    let record = CurriculumRecord {
        jump_version: env!("CARGO_PKG_VERSION").to_string(),
        command: std::env::args().collect(),
        model_source: loaded.source.clone(),
        model: loaded.model.spec.clone(),
        request,
        stages: Vec::new(),
        result_stage: None,
    };
    write_json(&out.join(CURRICULUM_JSON), &record)?;
    let mode = Mode::choose(args.flags.quiet, args.flags.json);
    let ended = go_on(&out, record, mode, stop);
    drop(lock);
    ended
}

/// The curriculum folder's own lock (each stage's folder has its own too): one process at a
/// time goes on with a curriculum.
fn lock_folder(out: &Path) -> Result<jump_report::export::RunLock> {
    let lock = jump_report::export::RunLock::acquire(out).map_err(|e| match e {
        jump_report::export::LockError::Held { pid, .. } => anyhow::Error::from(Error::Input(format!(
            "{}: the curriculum folder is in use by another jump process{}; wait for it to \
             finish, or stop it and resume again",
            out.display(),
            pid.map_or(String::new(), |p| format!(" (pid {p})"))
        ))),
        other => anyhow::Error::from(Error::from(other)),
    })?;
    after_lock(&lock, out);
    Ok(lock)
}

/// `jump optimize --resume DIR` of a curriculum folder: only `--threads`, `--quiet` and
/// `--json` may be given.
pub fn resume(dir: &Path, flags: &OptimizeFlags, stop: &StopRequest) -> Result<Option<StopSignal>> {
    let path = dir.join(CURRICULUM_JSON);
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut record: CurriculumRecord = serde_json::from_str(&text).map_err(|e| {
        Error::Input(format!(
            "{}: not a curriculum record ({e}); a folder that `jump optimize --curriculum` started holds one",
            path.display()
        ))
    })?;
    record
        .spec()
        .map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
    let mut changed = crate::optimize_cmd::fixed_on_resume(flags);
    if flags.generations.is_some() {
        changed.push("--generations");
    }
    if !changed.is_empty() {
        return Err(Error::Input(format!(
            "--resume {}: a curriculum keeps the settings it started with; only --threads (and \
             --quiet, --json) may be given: drop {}",
            dir.display(),
            changed.join(", ")
        ))
        .into());
    }
    if let Some(t) = flags.threads {
        record.request.threads = Some(t);
    }
    let mode = Mode::choose(flags.quiet, flags.json);
    let lock = lock_folder(dir)?;
    let ended = go_on(dir, record, mode, stop);
    drop(lock);
    ended
}

/// The binary's searches: `optimize_cmd::execute` (its progress, `--json` events and signals).
struct Runner<'a> {
    mode: Mode,
    stop: &'a StopRequest,
    pose: String,
}

impl StageRunner for Runner<'_> {
    fn run(
        &mut self,
        dir: &Path,
        model: Arc<Model>,
        settings: RunSettings,
        source: String,
    ) -> jump_report::Result<Option<ResultJson>> {
        let problem = make_problem(&model, &settings)?;
        let mut manifest = RunJson::new(std::env::args().collect(), source, settings, &model);
        let (lock, mut journal) = start_run(dir, &manifest)?;
        after_lock(&lock, dir);
        // Quiet: no stage prints its folder, only the curriculum's at the end.
        let mode = if self.mode == Mode::Quiet {
            Mode::Silent
        } else {
            self.mode
        };
        let outcome =
            execute(&problem, &mut manifest, dir, &[], &mut journal, mode, self.stop).map_err(|e| {
                match e.downcast::<jump_report::Error>() {
                    Ok(e) => e,
                    Err(e) => jump_report::Error::Input(format!("{e:#}")),
                }
            })?;
        drop(lock);
        Ok(outcome.result.filter(|_| !outcome.interrupted))
    }

    fn stop_requested(&self) -> bool {
        self.stop.signal().is_some()
    }

    fn on_stage_start(&mut self, stage: usize, fraction: f64, dir: &str, from: Option<&str>) {
        if !matches!(self.mode, Mode::Lines | Mode::Bar) {
            return;
        }
        match from {
            None => errln!("curriculum: stage 0, the first search, from the pose \"{}\" ({dir})", self.pose),
            Some(f) => errln!(
                "curriculum: stage {stage}, from {fraction} of the way to the pose \"{}\", warm-started from {f} ({dir})",
                self.pose
            ),
        }
    }

    fn on_stage_end(&mut self, row: &StageRow) {
        if self.mode == Mode::Json {
            Event::CurriculumStage {
                stage: row.stage,
                fraction: row.fraction,
                dir: row.dir.clone(),
                flight_height_m: row.flight_height_m,
                com_dip_m: row.com_dip_m,
                accepted: row.accepted,
            }
            .emit();
        }
        if !matches!(self.mode, Mode::Lines | Mode::Bar) {
            return;
        }
        errln!(
            "curriculum: stage {}: flight {}, dip {:.3} m: {}",
            row.stage,
            row.flight_height_m
                .map_or("none".to_string(), |f| format!("{f:.3} m")),
            -row.com_dip_m,
            if row.accepted {
                "accepted"
            } else {
                "rejected (more than max_loss below the last accepted stage)"
            }
        );
    }

    fn on_warning(&mut self, warning: &str) {
        errln!("warning: {warning}");
    }
}

/// Run the curriculum's next searches until it is done, fails, or a signal stops it.
fn go_on(
    out: &Path,
    mut record: CurriculumRecord,
    mode: Mode,
    stop: &StopRequest,
) -> Result<Option<StopSignal>> {
    let pose = record.spec()?.pose.clone();
    let mut runner = Runner { mode, stop, pose };
    match curriculum::drive(out, &mut record, &mut runner)? {
        Driven::Stopped { stage } => {
            let signal = stop.signal();
            if mode == Mode::Json {
                Event::CurriculumInterrupted {
                    out: out.display().to_string(),
                    stage,
                    interrupted_by: signal.map(StopSignal::name),
                    resume: resume_command(out),
                }
                .emit();
            }
            errln!(
                "interrupted{} in stage {stage} of the curriculum; resume with: {}",
                signal.map_or(String::new(), |s| format!(" by {}", s.name())),
                resume_command(out)
            );
            Ok(signal)
        }
        Driven::Done { dir, already } => {
            match mode {
                Mode::Json => Event::CurriculumDone {
                    out: out.display().to_string(),
                    result_stage: dir.clone(),
                    stages: record.stages.len(),
                    nothing_to_do: already,
                }
                .emit(),
                Mode::Quiet => outln!("{}", out.display())?,
                Mode::Lines | Mode::Bar if already => {
                    outln!("nothing to do: the curriculum in {} is complete", out.display())?
                }
                Mode::Lines | Mode::Bar => {
                    let accepted = record.stages.iter().filter(|r| r.accepted).count();
                    outln!(
                        "curriculum: {} searches ({accepted} accepted); the result, {dir}, is copied into {}",
                        record.stages.len(),
                        out.display()
                    )?;
                }
                _ => {}
            }
            Ok(None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::single_search_reason;
    use crate::cli::{Cli, Command};
    use clap::Parser;

    fn reason(args: &[&str]) -> Option<String> {
        let cli = Cli::try_parse_from([&["jump", "optimize", "human"][..], args].concat()).unwrap();
        let Command::Optimize(o) = cli.command else {
            panic!("not optimize")
        };
        let human = jump_report::builtin::load("human").unwrap().model;
        single_search_reason(&o.flags, &human).unwrap()
    }

    /// What makes `jump optimize human` one search instead of its curriculum: a budget flag,
    /// or an objective the curriculum does not take; the seed and threads do not.
    #[test]
    fn a_budget_or_another_objective_makes_one_search() {
        assert_eq!(reason(&["--seed", "3", "--threads", "1"]), None);
        assert_eq!(
            reason(&["--generations", "5", "--sigma", "0.2"]).as_deref(),
            Some("--generations, --sigma given")
        );
        let why = reason(&["--objective", "distance"]).expect("one search");
        assert!(
            why.starts_with("its curriculum does not take these settings")
                && why.contains("--objective distance"),
            "{why}"
        );
    }
}
