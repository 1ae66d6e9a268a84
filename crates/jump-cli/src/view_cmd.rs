//! `jump view`: a run folder => its `viewer.html` (the best rollout replayed from run.json and
//! result.json, as `jump simulate --from` does, so the page equals the one `jump optimize`
//! wrote, byte for byte).

use crate::cli::ViewArgs;
use crate::export::write_atomic;
use crate::optimize_cmd::{make_problem, RESULT_JSON, RUN_JSON};
use crate::simulate_cmd::from_run;
use crate::trajectory::{self, Trajectory};
use crate::UsageError;
use anyhow::{Context, Result};
use std::path::Path;

/// Entry point of `jump view`.
pub fn run(args: ViewArgs) -> Result<()> {
    let dir = args.run_dir.as_path();
    check_run_dir(dir)?;
    let run = from_run(dir)?;
    let problem = make_problem(&run.model, &run.settings)?;
    let rec = Trajectory::record(&problem, &run.params)?;
    let title = trajectory::run_title(&run.model, run.settings.measure(), &rec, run.interrupted);
    let html = trajectory::viewer_html(&run.model, &problem, &rec, &title);
    let out = args.out.unwrap_or_else(|| dir.join("viewer.html"));
    write_atomic(&out, html).with_context(|| {
        format!(
            "writing {} (does its folder exist, and may it be written?)",
            out.display()
        )
    })?;
    outln!("{}", out.display())?;
    Ok(())
}

/// The folders `jump view` cannot replay, each with what to do instead.
fn check_run_dir(dir: &Path) -> Result<()> {
    let d = dir.display();
    if !dir.is_dir() {
        return Err(UsageError(format!(
            "{d}: no such folder; give a run folder written by `jump optimize` (or a case-NNN \
             folder of a sweep)"
        ))
        .into());
    }
    if dir.join(RUN_JSON).exists() {
        return Ok(());
    }
    if dir.join("sweep.csv").exists() {
        return Err(UsageError(format!(
            "{d} is a sweep folder: give one of its cases (`jump view {}`), or open {} for \
             all of them",
            dir.join("case-001").display(),
            dir.join("index.html").display()
        ))
        .into());
    }
    if dir.join(RESULT_JSON).exists() {
        return Err(UsageError(format!(
            "{d} has no {RUN_JSON}, so its rollout cannot be replayed: `jump view` needs a run \
             folder of `jump optimize`; a folder written by `jump simulate` has its viewer.html \
             already (write it again with `jump simulate ... --out {d} --force`)"
        ))
        .into());
    }
    Ok(())
}
