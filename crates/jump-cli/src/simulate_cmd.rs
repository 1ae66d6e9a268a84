//! `jump simulate`: parameters (a file, or a run folder's best) => trajectory.csv,
//! trajectory.sto, filmstrip.svg, viewer.html, result.json of one rollout.

use crate::cli::SimulateArgs;
use crate::settings::{FromFlags, RunSettings};
use crate::{builtin, Error};
use anyhow::Result;
use jump_opt::rollout::Objective;
use jump_report::files::RESULT_JSON;
pub use jump_report::run_folder::{from_run, from_run_failure, read_params};
use jump_report::run_folder::{make_problem, prepare_out, write_json};
use jump_report::trajectory::{self, Trajectory};
use jump_report::ResultJson;
use std::sync::Arc;

/// Entry point of `jump simulate`.
pub fn run(args: SimulateArgs) -> Result<()> {
    if args.failure.is_some() && args.from.is_none() {
        return Err(Error::Input(
            "--failure KIND replays a failure of a run: give the run folder with --from RUN_DIR \
             (for a parameters file, --params FILE alone)"
                .into(),
        )
        .into());
    }
    let (model, settings, params) = match &args.from {
        Some(dir) => {
            let run = match &args.failure {
                Some(kind) => from_run_failure(dir, kind)?,
                None => from_run(dir)?,
            };
            (run.model, run.settings, run.params)
        }
        None => {
            let name = args
                .model
                .as_deref()
                .ok_or_else(|| Error::Input("give a MODEL with --params".into()))?;
            let loaded = builtin::load(name)?;
            let path = args
                .params
                .as_deref()
                .ok_or_else(|| Error::Input("give --params FILE or --from RUN_DIR".into()))?;
            let by_muscle = read_params(path, &loaded.model)?;
            let knots = by_muscle.values().next().map_or(0, Vec::len);
            let flags = crate::cli::OptimizeFlags {
                objective: args.objective,
                measure: args.measure.clone(),
                seed: Some(0),
                generations: None,
                population: None,
                sigma: None,
                knots: Some(knots as u64),
                duration: args.duration,
                initial_mean: None,
                threads: Some(1),
                landings: args.landings,
                restarts: None,
                restart_growth: None,
                run_generations: None,
                w_activation: None,
                quiet: true,
                json: false,
            };
            let settings = RunSettings::from_flags(&flags, &loaded.model)?;
            let params: Vec<f64> = loaded
                .model
                .muscles
                .iter()
                .flat_map(|m| by_muscle[&m.name].iter().copied())
                .collect();
            (Arc::new(loaded.model), settings, params)
        }
    };
    let problem = make_problem(&model, &settings)?;
    let out = prepare_out(
        args.out.as_deref(),
        args.force,
        &format!("{}-simulate", model.name()),
    )?;
    let rec = Trajectory::record(&problem, &params)?;
    let r = &rec.report;
    let title = match settings.jump.objective {
        Objective::Height => format!(
            "{} ({}): {}",
            model.name(),
            settings.measure(),
            trajectory::jump_caption(r)
        ),
        Objective::Distance => format!("{}: {}", model.name(), trajectory::score_caption(r)),
    };
    trajectory::write_motion_files(&out, &model, &rec, &title)?;
    let result = ResultJson::from_trajectory(&model, &settings, &params, &rec);
    write_json(&out.join(RESULT_JSON), &result)?;
    outln!("output folder: {}", out.display())?;
    if settings.jump.objective == Objective::Distance {
        outln!("{}", trajectory::score_caption(r))?;
    }
    outln!(
        "{}  stop {}{}",
        trajectory::jump_caption(r),
        result.stop_reason,
        r.detail.as_deref().map(|d| format!(" ({d})")).unwrap_or_default()
    )?;
    Ok(())
}
