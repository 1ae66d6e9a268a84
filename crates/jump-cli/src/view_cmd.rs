//! `jump view`: a run folder => its `viewer.html` (the best rollout replayed from run.json and
//! result.json, as `jump simulate --from` does, so the page equals the one `jump optimize`
//! wrote, byte for byte).

use crate::cli::ViewArgs;
use crate::Error;
use anyhow::{Context, Result};
use jump_report::export::write_atomic;
use jump_report::files::{INDEX_HTML, RESULT_JSON, RUN_JSON, SWEEP_CSV, VIEWER_HTML};
use jump_report::run_folder::{from_run, make_problem};
use jump_report::trajectory::{self, Trajectory};
use std::path::Path;

/// Entry point of `jump view`.
pub fn run(args: ViewArgs) -> Result<()> {
    let dir = args.run_dir.as_path();
    check_run_dir(dir)?;
    let run = from_run(dir)?;
    let problem = make_problem(&run.model, &run.settings)?;
    let rec = Trajectory::record(&problem, &run.params)?;
    let title = trajectory::run_title(&run.model, run.settings.measure(), &rec, run.interrupted);
    let html = trajectory::viewer_html(&run.model, &rec, &title);
    let out = args.out.unwrap_or_else(|| dir.join(VIEWER_HTML));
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
        return Err(Error::Input(format!(
            "{d}: no such folder; give a run folder written by `jump optimize` (or a case-NNN \
             folder of a sweep)"
        ))
        .into());
    }
    if dir.join(RUN_JSON).exists() {
        return Ok(());
    }
    if dir.join(SWEEP_CSV).exists() {
        return Err(Error::Input(format!(
            "{d} is a sweep folder: give one of its cases (`jump view {}`), or open {} for \
             all of them",
            dir.join(jump_report::files::case_name(0)).display(),
            dir.join(INDEX_HTML).display()
        ))
        .into());
    }
    if dir.join(RESULT_JSON).exists() {
        return Err(Error::Input(format!(
            "{d} has no {RUN_JSON}, so its rollout cannot be replayed: `jump view` needs a run \
             folder of `jump optimize`; a folder written by `jump simulate` has its viewer.html \
             already (write it again with `jump simulate ... --out {d} --force`)"
        ))
        .into());
    }
    Ok(())
}
