//! `jump sweep`: a grid of full optimisations over model or settings values => one run folder
//! per case, `sweep.csv`, a plot of height against each swept value and `index.html`.
//!
//! One code path in three steps, which a cluster runs apart and `jump sweep` runs together:
//!
//! 1. plan (`sweep_plan.rs`): validate every case, write `plan.json`, each case's run folder
//!    with its run.json, and `sweep.sbatch` (`--plan` stops here);
//! 2. run cases (`sweep_case.rs`): here in parallel, or one per Slurm array task
//!    (`--run-case S --case K|env`, `--shard I/N`); a case finished before is kept, a case
//!    started before resumes from its journal;
//! 3. merge (here): `sweep.csv` and the plots from the cases' result.json files, with the
//!    cases that failed or have not finished listed (`--merge S` alone).
//!
//! `sweep.csv` holds only what the cases' results determine (no wall time, no thread count),
//! so a sweep run in one go, resumed after a kill, or run through Slurm gives the same bytes.

use crate::cli::{OptimizeFlags, SweepArgs};
use crate::events::{CaseDetail, Event};
use crate::optimize_cmd::{after_lock, finished_result, fixed_on_resume};
use crate::progress::Mode;
use crate::settings::default_threads;
use crate::signals::{shell_word, StopRequest, StopSignal};
use crate::sweep_case::{run_case, CaseEnd};
use crate::sweep_plan::{self, case_name, read_plan, SweepPlan, FAILED_JSON, SBATCH};
use crate::Error;
use anyhow::{Context, Result};
use jump_report::export::RunLock;
use jump_report::files::SWEEP_CSV;
use jump_report::sweep::Merged;
use serde_json::Value;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Entry point of `jump sweep`: the signal that stopped it, if one came.
pub fn run(args: SweepArgs) -> Result<Option<StopSignal>> {
    let mode = Mode::choose(args.flags.quiet, args.flags.json);
    if let Some(dir) = &args.merge {
        refuse_settings(&args.flags, "--merge", dir, true)?;
        let plan = read_plan(dir)?;
        let lock = lock_sweep(dir)?;
        let merged = merge(dir, &plan, mode)?;
        drop(lock);
        return verdict(dir, &plan, &merged).map(|()| None);
    }
    // From here on the first SIGINT or SIGTERM stops the cases at a generation boundary.
    let stop = StopRequest::install().context("installing the SIGINT and SIGTERM handlers")?;
    if let Some(dir) = &args.run_case {
        refuse_settings(&args.flags, "--run-case", dir, false)?;
        return run_cases(dir, &args, mode, &stop);
    }
    let (dir, plan, lock) = if let Some(dir) = &args.resume {
        refuse_settings(&args.flags, "--resume", dir, false)?;
        let plan = read_plan(dir)?;
        let lock = lock_sweep(dir)?;
        (dir.clone(), plan, lock)
    } else {
        let model = args
            .model
            .as_deref()
            .ok_or_else(|| Error::Input("give a MODEL and --set PATH=V1,V2,...".into()))?;
        let (plan, built) = sweep_plan::build(model, &args.set, &args.flags)?;
        sweep_plan::check_slurm(&args.slurm)?;
        if plan.model.curriculum.is_some() && !matches!(mode, Mode::Quiet | Mode::Json) {
            errln!(
                "note: {}: each case is one search from the model's own start pose; its \
                 curriculum of start poses is not run (`jump optimize` runs it, case by case)",
                plan.model_source
            );
        }
        let stem = format!("{}-sweep", plan.model.name);
        let (dir, same) = sweep_plan::prepare_dir(args.out.as_deref(), args.force, &plan, &stem)?;
        let lock = lock_sweep(&dir)?;
        sweep_plan::write(&dir, &plan, &built, &args.slurm, args.force)?;
        if args.plan {
            report_plan(&dir, &plan, mode)?;
            return Ok(None);
        }
        if same && !matches!(mode, Mode::Quiet | Mode::Json) {
            errln!(
                "{} holds this sweep already: finished cases are kept, started ones resume from \
                 their journals",
                dir.display()
            );
        }
        (dir, plan, lock)
    };
    let threads = args.flags.threads.map_or_else(default_threads, |t| t as usize);
    let signal = run_here(&dir, &plan, threads, mode, &stop)?;
    if let Some(signal) = signal.filter(|_| !all_finished(&dir, &plan)) {
        drop(lock);
        let done = (0..plan.cases.len())
            .filter(|&i| finished_result(&dir.join(case_name(i))).is_some())
            .count();
        let resume = format!(
            "{} sweep --resume {}",
            shell_word(&program()),
            shell_word(&dir.display().to_string())
        );
        if mode == Mode::Json {
            Event::SweepInterrupted {
                out: dir.display().to_string(),
                cases: plan.cases.len(),
                finished: done,
                interrupted: true,
                interrupted_by: signal.name(),
                resume: resume.clone(),
            }
            .emit();
        }
        errln!(
            "interrupted by {} with {done} of {} cases finished; resume with: {resume}",
            signal.name(),
            plan.cases.len()
        );
        return Ok(Some(signal));
    }
    let merged = merge(&dir, &plan, mode)?;
    drop(lock);
    if let Some(signal) = signal {
        errln!(
            "note: {} came after the last case's last generation; the sweep is complete",
            signal.name()
        );
    }
    verdict(&dir, &plan, &merged)?;
    Ok(signal)
}

/// The program as it was called, for the commands printed.
fn program() -> String {
    std::env::args().next().unwrap_or_else(|| "jump".to_string())
}

/// The settings flags a planned sweep cannot honour: its cases keep their run.json's settings
/// (only `--threads`, and for `--merge` not even that, with `--quiet` and `--json`).
fn refuse_settings(flags: &OptimizeFlags, what: &str, dir: &Path, merge: bool) -> Result<()> {
    let mut fixed = fixed_on_resume(flags);
    if flags.generations.is_some() {
        fixed.push("--generations");
    }
    if merge && flags.threads.is_some() {
        fixed.push("--threads");
    }
    if fixed.is_empty() {
        return Ok(());
    }
    Err(Error::Input(format!(
        "{what} {}: {} cannot be given: every case keeps the settings of its run.json, written \
         when the sweep was planned; {}drop {}, or plan a new sweep with another --out",
        dir.display(),
        fixed.join(", "),
        if merge {
            "only --quiet and --json may be given; "
        } else {
            "only --threads, --quiet and --json may be given; "
        },
        if fixed.len() == 1 { "it" } else { "them" }
    ))
    .into())
}

/// Lock the sweep folder (its plan and merged files have one writer; each case has its own
/// lock).
fn lock_sweep(dir: &Path) -> Result<RunLock> {
    let lock = RunLock::acquire(dir).map_err(Error::from)?;
    after_lock(&lock, dir);
    Ok(lock)
}

fn report_plan(dir: &Path, plan: &SweepPlan, mode: Mode) -> Result<()> {
    let sbatch = dir.join(SBATCH);
    match mode {
        Mode::Json => Event::Plan {
            out: dir.display().to_string(),
            cases: plan.cases.len(),
            sbatch: sbatch.display().to_string(),
        }
        .emit(),
        Mode::Quiet | Mode::Silent => outln!("{}", dir.display())?,
        _ => {
            outln!("planned {} cases in {}", plan.cases.len(), dir.display())?;
            outln!(
                "submit with: sbatch {}",
                shell_word(&sbatch.display().to_string())
            )?;
            outln!(
                "then merge with: {} sweep --merge {}",
                shell_word(&program()),
                shell_word(&dir.display().to_string())
            )?;
        }
    }
    Ok(())
}

/// Whether every case of the plan has its finished result.
fn all_finished(dir: &Path, plan: &SweepPlan) -> bool {
    (0..plan.cases.len()).all(|i| finished_result(&dir.join(case_name(i))).is_some())
}

/// Run the cases of the sweep in `dir` on this machine, `threads` at once (one thread each);
/// the signal that stopped them, if one came.
fn run_here(
    dir: &Path,
    plan: &SweepPlan,
    threads: usize,
    mode: Mode,
    stop: &StopRequest,
) -> Result<Option<StopSignal>> {
    let n = plan.cases.len();
    match mode {
        Mode::Json => Event::SweepStart {
            model: plan.model.name.clone(),
            cases: n,
            threads,
            axes: serde_json::to_value(&plan.axes).context("serialising the sweep's axes")?,
            out: dir.display().to_string(),
        }
        .emit(),
        Mode::Quiet | Mode::Silent => {}
        _ => errln!("sweep: {n} cases on {threads} threads into {}", dir.display()),
    }
    // `threads` workers take the cases in order, one case (on one thread) at a time each.
    let next = AtomicUsize::new(0);
    let report = |i: usize, end: Result<CaseEnd>| {
        let case = case_name(i);
        let what = plan.describe(i);
        match (mode, &end) {
            (Mode::Json, _) => {
                if let Some(event) = case_event(plan, i, &end) {
                    event.emit();
                }
            }
            (Mode::Quiet | Mode::Silent, _) => {}
            (_, Ok(CaseEnd::AlreadyDone(_))) => errln!("sweep {case} ({what}) finished before: kept"),
            (_, Ok(CaseEnd::Finished { replayed: 0, .. })) => errln!("sweep {case} ({what}) done"),
            (_, Ok(CaseEnd::Finished { replayed, .. })) => {
                errln!("sweep {case} ({what}) done (resumed after {replayed} journaled generations)")
            }
            (
                _,
                Ok(CaseEnd::Interrupted {
                    generations, budget, ..
                }),
            ) => errln!("sweep {case} ({what}) interrupted after {generations} of {budget} generations"),
            (_, Ok(CaseEnd::NotStarted(_))) => {}
            (_, Err(e)) => errln!("sweep {case} ({what}) failed: {e:#}"),
        }
    };
    std::thread::scope(|scope| {
        for _ in 0..threads.min(n) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                report(i, run_case(dir, &case_name(i), Some(1), Mode::Silent, stop));
            });
        }
    });
    Ok(stop.signal())
}

/// The `case` JSON event of a case that ended (none for a case a signal kept from starting).
fn case_event(plan: &SweepPlan, i: usize, end: &Result<CaseEnd>) -> Option<Event> {
    let values: serde_json::Map<String, Value> = plan
        .axes
        .iter()
        .zip(&plan.cases[i].values)
        .map(|(a, v)| (a.path.clone(), v.clone()))
        .collect();
    let (status, detail) = match end {
        Ok(CaseEnd::NotStarted(_)) => return None,
        Ok(CaseEnd::Interrupted { generations, .. }) => (
            "interrupted",
            CaseDetail::Interrupted {
                generations: *generations,
            },
        ),
        Ok(e) => {
            let rr = e.result()?;
            (
                "ok",
                CaseDetail::Ok {
                    height_m: rr.height_m,
                    distance_m: rr.distance.as_ref().and_then(|d| d.distance_m),
                    com_rise_m: rr.com_rise_m,
                    objective: rr.objective,
                    evaluations: rr.evaluations,
                    stop_reason: rr.stop_reason.clone(),
                    already_done: matches!(e, CaseEnd::AlreadyDone(_)),
                },
            )
        }
        Err(e) => (
            "failed",
            CaseDetail::Failed {
                error: format!("{e:#}"),
            },
        ),
    };
    Some(Event::Case {
        case: case_name(i),
        status,
        values,
        detail,
    })
}

/// `--run-case S --case K|env` or `--shard I/N`: the chosen cases, one after the other.
fn run_cases(dir: &Path, args: &SweepArgs, mode: Mode, stop: &StopRequest) -> Result<Option<StopSignal>> {
    let plan = read_plan(dir)?;
    let n = plan.cases.len();
    let picked: Vec<usize> = match (&args.case, &args.shard) {
        (Some(k), _) => vec![pick_case(k, n, dir)?],
        (None, Some(s)) => shard(s, n)?,
        (None, None) => {
            return Err(Error::Input(format!(
                "--run-case {}: give the case to run: --case K (1 to {n}), --case env (from \
                 SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX) or --shard I/N",
                dir.display()
            ))
            .into())
        }
    };
    if picked.is_empty() {
        errln!(
            "note: shard {} has no case (the sweep has {n}); nothing to do",
            args.shard.as_deref().unwrap_or("")
        );
        return Ok(None);
    }
    let threads = args.flags.threads.map(|t| t as usize);
    let mut failed = Vec::new();
    for &i in &picked {
        let case = case_name(i);
        let again = format!(
            "{} sweep --run-case {} --case {}",
            shell_word(&program()),
            shell_word(&dir.display().to_string()),
            i + 1
        );
        match run_case(dir, &case, threads, mode, stop) {
            Ok(CaseEnd::AlreadyDone(_)) => match mode {
                Mode::Json => Event::NothingToDo {
                    out: dir.join(&case).display().to_string(),
                    nothing_to_do: true,
                    generations: None,
                }
                .emit(),
                Mode::Quiet | Mode::Silent => {}
                _ => errln!("{case} was finished before: nothing to do"),
            },
            Ok(CaseEnd::Finished { .. }) => {}
            Ok(CaseEnd::Interrupted {
                signal,
                generations,
                budget,
            }) => {
                errln!(
                    "interrupted by {} after {generations} of {budget} generations of {case}; \
                     resume with: {again}",
                    signal.name()
                );
                return Ok(Some(signal));
            }
            Ok(CaseEnd::NotStarted(signal)) => {
                errln!(
                    "interrupted by {} before {case} started; run it with: {again}",
                    signal.name()
                );
                return Ok(Some(signal));
            }
            Err(e) if picked.len() == 1 => return Err(e.context(format!("{case} failed"))),
            Err(e) => {
                errln!("error: {case} failed: {e:#}");
                failed.push(case);
            }
        }
    }
    if !failed.is_empty() {
        anyhow::bail!(
            "{} of the {} cases of shard {} failed: {} (the errors are above and in each \
             case's {FAILED_JSON})",
            failed.len(),
            picked.len(),
            args.shard.as_deref().unwrap_or(""),
            failed.join(", ")
        );
    }
    Ok(None)
}

/// The case index (from 0) that `--case` names: `K`, `00K`, `case-00K`, or `env`.
fn pick_case(k: &str, n: usize, dir: &Path) -> Result<usize> {
    let (number, source) = if k == "env" {
        if let Ok(v) = std::env::var("SLURM_ARRAY_TASK_ID") {
            (v.trim().parse::<usize>().ok(), format!("SLURM_ARRAY_TASK_ID={v}"))
        } else if let Ok(v) = std::env::var("JOB_COMPLETION_INDEX") {
            // Kubernetes' indexed jobs count from 0.
            let k = v.trim().parse::<usize>().ok().and_then(|x| x.checked_add(1));
            (k, format!("JOB_COMPLETION_INDEX={v}"))
        } else {
            return Err(Error::Input(
                "--case env: neither SLURM_ARRAY_TASK_ID (a Slurm array task) nor \
                 JOB_COMPLETION_INDEX (a Kubernetes indexed job) is set; give the case as --case K"
                    .into(),
            )
            .into());
        }
    } else {
        let digits = k.strip_prefix("case-").unwrap_or(k);
        (digits.parse::<usize>().ok(), format!("--case {k}"))
    };
    match number {
        Some(k) if (1..=n).contains(&k) => Ok(k - 1),
        _ => Err(Error::Input(format!(
            "{source}: not a case of the sweep in {}, which has {n} (case-001 to {}); give K \
             from 1 to {n}",
            dir.display(),
            case_name(n - 1)
        ))
        .into()),
    }
}

/// The case indices (from 0) of `--shard I/N`: cases I, I + N, I + 2N, ... (from 1).
fn shard(s: &str, n: usize) -> Result<Vec<usize>> {
    let parsed = s
        .split_once('/')
        .and_then(|(i, m)| Some((i.trim().parse::<usize>().ok()?, m.trim().parse::<usize>().ok()?)))
        .filter(|&(i, m)| m >= 1 && (1..=m).contains(&i));
    let (i, m) = parsed.ok_or_else(|| {
        Error::Input(format!(
            "--shard {s}: expected I/N with 1 <= I <= N, e.g. --shard 2/8 for cases 2, 10, 18, ..."
        ))
    })?;
    Ok((i - 1..n).step_by(m).collect())
}

/// Merge the sweep in `dir` ([`jump_report::sweep::merge`]) and report what was merged.
pub fn merge(dir: &Path, plan: &SweepPlan, mode: Mode) -> Result<Merged> {
    let merged = jump_report::sweep::merge(dir, plan)?;
    let not_done = merged.failed.len() + merged.unfinished.len() + merged.missing.len();
    match mode {
        Mode::Json => {
            let best = merged.highest;
            let names = |v: &[usize]| v.iter().map(|&i| case_name(i)).collect::<Vec<_>>();
            Event::SweepMerged {
                out: dir.display().to_string(),
                cases: merged.cases,
                failed: merged.failed.len(),
                failed_cases: merged.failed.iter().map(|(i, _)| case_name(*i)).collect(),
                unfinished_cases: names(&merged.unfinished),
                missing_cases: names(&merged.missing),
                sweep_csv: dir.join(SWEEP_CSV).display().to_string(),
                highest_case: best.map(|(i, _)| case_name(i)),
                highest_height_m: best.map(|b| b.1),
                longest_case: merged.longest.map(|(i, _)| case_name(i)),
                longest_distance_m: merged.longest.map(|b| b.1),
            }
            .emit()
        }
        Mode::Quiet | Mode::Silent => outln!("{}", dir.display())?,
        _ => outln!(
            "sweep folder: {} ({} cases, {} failed, {} not finished)",
            dir.display(),
            merged.cases,
            merged.failed.len(),
            not_done - merged.failed.len()
        )?,
    }
    Ok(merged)
}

/// An error listing the cases without a result, with the commands that run them, if any.
fn verdict(dir: &Path, plan: &SweepPlan, merged: &Merged) -> Result<()> {
    let mut indices: Vec<usize> = merged
        .failed
        .iter()
        .map(|(i, _)| *i)
        .chain(merged.unfinished.iter().copied())
        .chain(merged.missing.iter().copied())
        .collect();
    if indices.is_empty() {
        return Ok(());
    }
    indices.sort_unstable();
    for (i, e) in &merged.failed {
        errln!("{} ({}) failed: {e}", case_name(*i), plan.describe(*i));
    }
    let list = |what: &str, v: &[usize]| {
        (!v.is_empty()).then(|| {
            format!(
                "{what}: {}",
                v.iter().map(|&i| case_name(i)).collect::<Vec<_>>().join(", ")
            )
        })
    };
    let failed: Vec<usize> = merged.failed.iter().map(|(i, _)| *i).collect();
    let parts: Vec<String> = [
        list("failed", &failed),
        list("not finished", &merged.unfinished),
        list("not run", &merged.missing),
    ]
    .into_iter()
    .flatten()
    .collect();
    let d = shell_word(&dir.display().to_string());
    anyhow::bail!(
        "{} of {} sweep cases have no result ({}); sweep.csv lists them; run them here with `{} \
         sweep --resume {d}`, or on Slurm with `sbatch --array={} {}`, then merge again",
        indices.len(),
        merged.cases,
        parts.join("; "),
        shell_word(&program()),
        indices
            .iter()
            .map(|i| (i + 1).to_string())
            .collect::<Vec<_>>()
            .join(","),
        shell_word(&dir.join(SBATCH).display().to_string())
    )
}
