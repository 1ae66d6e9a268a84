//! One case of a planned sweep: its run folder (`<sweep>/case-K`, with the run.json the plan
//! wrote) => a finished run, by the code of `jump optimize --resume`.
//!
//! The one code path of every way a case runs (the local `jump sweep`, `--run-case` in a Slurm
//! task): lock the case's folder only; a case with a finished result.json is left untouched; a
//! case started before (a journal) is resumed from it; a case that fails leaves `failed.json`
//! with its error for `--merge`. A stop request (SIGINT, SIGTERM) ends the case at its next
//! generation boundary, its result.json marked as interrupted.

use crate::optimize_cmd::{
    after_lock, execute, finished_result, make_problem, open_journal, read_run_json, write_json,
};
use crate::progress::Mode;
use crate::signals::{StopRequest, StopSignal};
use crate::Error;
use anyhow::{Context, Result};
use jump_report::export::{LockError, RunLock};
use jump_report::files::FAILED_JSON;
use jump_report::sweep::CaseFailure;
use jump_report::ResultJson;
use std::path::Path;
use std::sync::Arc;

/// How a case ended.
#[derive(Debug)]
pub enum CaseEnd {
    /// Its finished result.json was there already: nothing was run, nothing changed.
    AlreadyDone(ResultJson),
    /// It ran to its end; `replayed` generations came from its journal.
    Finished {
        /// Its result.
        result: ResultJson,
        /// Generations replayed from its journal (0 for a fresh case).
        replayed: usize,
    },
    /// A signal stopped it at a generation boundary, after `generations` of `budget`.
    Interrupted {
        /// The signal.
        signal: StopSignal,
        /// Generations in its journal.
        generations: usize,
        /// Its budget.
        budget: usize,
    },
    /// A signal came before it started: nothing was done.
    NotStarted(StopSignal),
}

impl CaseEnd {
    /// The case's result, if it has its final one.
    pub fn result(&self) -> Option<&ResultJson> {
        match self {
            CaseEnd::AlreadyDone(r) | CaseEnd::Finished { result: r, .. } => Some(r),
            _ => None,
        }
    }
}

/// Run (or resume, or leave as it is) the case `case` of the sweep in `sweep`, with `threads`
/// worker threads if given (else its run.json's), progress as `mode`.
pub fn run_case(
    sweep: &Path,
    case: &str,
    threads: Option<usize>,
    mode: Mode,
    stop: &StopRequest,
) -> Result<CaseEnd> {
    let dir = sweep.join(case);
    if !dir.is_dir() {
        return Err(Error::Input(format!(
            "{case}: no folder {}; plan the sweep again with `jump sweep MODEL --set ... --out {} --plan`",
            dir.display(),
            sweep.display()
        ))
        .into());
    }
    if let Some(signal) = stop.signal() {
        return Ok(CaseEnd::NotStarted(signal));
    }
    let lock = RunLock::acquire(&dir).map_err(|e| match e {
        LockError::Held { pid, .. } => anyhow::Error::from(Error::Input(format!(
            "{case} is being run by another jump process{} (its folder {} is locked); wait for it \
             to finish, or stop it and run the case again",
            pid.map_or(String::new(), |p| format!(" (pid {p})")),
            dir.display()
        ))),
        other => anyhow::Error::from(Error::from(other)),
    })?;
    after_lock(&lock, &dir);
    if let Some(result) = finished_result(&dir) {
        return Ok(CaseEnd::AlreadyDone(result));
    }
    let failed = dir.join(FAILED_JSON);
    if failed.exists() {
        std::fs::remove_file(&failed).with_context(|| format!("removing {}", failed.display()))?;
    }
    let attempt = (|| {
        let (mut manifest, model) = read_run_json(&dir)?;
        if let Some(t) = threads {
            manifest.settings.cmaes.threads = t;
        }
        let problem = make_problem(&Arc::new(model), &manifest.settings)?;
        let (mut journal, contents) = open_journal(&dir)?;
        if let Some(w) = &contents.warning {
            errln!("warning: {}: {w}", journal.path().display());
        }
        if !contents.lines.is_empty() && matches!(mode, Mode::Lines | Mode::Bar) {
            errln!(
                "{case}: resuming from its journal: replaying {} generations",
                contents.lines.len()
            );
        }
        let outcome = execute(
            &problem,
            &mut manifest,
            &dir,
            &contents.lines,
            &mut journal,
            mode,
            stop,
        )?;
        Ok::<_, anyhow::Error>((outcome, contents.lines.len()))
    })();
    let (outcome, replayed) = match attempt {
        Ok(x) => x,
        Err(e) => {
            let record = CaseFailure {
                case: case.to_string(),
                error: format!("{e:#}"),
                command: std::env::args().collect(),
            };
            if let Err(w) = write_json(&failed, &record) {
                errln!("warning: {case}: cannot record its failure: {w:#}");
            }
            return Err(e.context(format!("{case} failed")));
        }
    };
    drop(lock);
    match (outcome.result, outcome.interrupted, outcome.signal) {
        (Some(result), false, _) => Ok(CaseEnd::Finished {
            result,
            replayed: replayed.min(outcome.generations),
        }),
        (_, _, Some(signal)) => Ok(CaseEnd::Interrupted {
            signal,
            generations: outcome.generations,
            budget: outcome.budget,
        }),
        (_, _, None) => Err(anyhow::anyhow!("{case}: the run ended without a result")),
    }
}
