//! `jump simulate`: parameters (a file, or a run folder's best) => trajectory.csv,
//! trajectory.sto, filmstrip.svg, viewer.html, result.json of one rollout.

use crate::cli::SimulateArgs;
use crate::optimize_cmd::{make_problem, prepare_out, read_run_json, write_json, RESULT_JSON};
use crate::result_json::ResultJson;
use crate::settings::RunSettings;
use crate::trajectory::{self, Trajectory};
use crate::{builtin, json_input, UsageError};
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use strand_sim::Model;

/// Entry point of `jump simulate`.
pub fn run(args: SimulateArgs) -> Result<()> {
    let (model, settings, params) = match &args.from {
        Some(dir) => {
            let run = from_run(dir)?;
            (run.model, run.settings, run.params)
        }
        None => {
            let name = args
                .model
                .as_deref()
                .ok_or_else(|| UsageError("give a MODEL with --params".into()))?;
            let loaded = builtin::load(name)?;
            let path = args
                .params
                .as_deref()
                .ok_or_else(|| UsageError("give --params FILE or --from RUN_DIR".into()))?;
            let by_muscle = read_params(path, &loaded.model)?;
            let knots = by_muscle.values().next().map_or(0, Vec::len);
            let flags = crate::cli::OptimizeFlags {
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
    let title = format!(
        "{} ({}): height {} m",
        model.name(),
        settings.measure(),
        crate::fixed(rec.report.height_m, 3)
    );
    trajectory::write_motion_files(&out, &model, &problem, &rec, &title)?;
    let r = &rec.report;
    let result = ResultJson::from_trajectory(&model, &settings, &params, &rec);
    write_json(&out.join(RESULT_JSON), &result)?;
    outln!("output folder: {}", out.display())?;
    outln!(
        "height {} m  CoM rise {} m  stop {}{}",
        crate::fixed(r.height_m, 3),
        crate::fixed(r.com_rise_m, 3),
        result.stop_reason,
        r.detail.as_deref().map(|d| format!(" ({d})")).unwrap_or_default()
    )?;
    Ok(())
}

/// What a run folder holds to replay its best rollout.
pub struct RunReplay {
    /// The run's own model copy (from run.json).
    pub model: Arc<Model>,
    /// The run's settings (from run.json).
    pub settings: RunSettings,
    /// The best parameters (result.json's `best_params`), muscle-major.
    pub params: Vec<f64>,
    /// Whether result.json is that of an interrupted run (its best so far).
    pub interrupted: bool,
}

/// Read the model, the settings and the best parameters of the run folder `dir`.
pub fn from_run(dir: &Path) -> Result<RunReplay> {
    let (manifest, model) = read_run_json(dir)?;
    let result_path = dir.join(RESULT_JSON);
    let result = read_result(&result_path)?;
    let by_muscle = check_params(result.best_params, &model, &result_path)?;
    let params = model
        .muscles
        .iter()
        .flat_map(|m| by_muscle[&m.name].iter().copied())
        .collect();
    Ok(RunReplay {
        model: Arc::new(model),
        settings: manifest.settings,
        params,
        interrupted: result.interrupted,
    })
}

/// The parts of `result.json` needed to replay it (other fields are ignored).
#[derive(serde::Deserialize)]
struct BestParams {
    best_params: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    interrupted: bool,
}

fn read_result(path: &Path) -> Result<BestParams> {
    let text = json_input::read_text(
        path,
        "result file",
        "has the run finished? (resume it with `jump optimize --resume`)",
    )?;
    Ok(json_input::parse(path, &text, None)?)
}

fn read_params_from_result(path: &Path, model: &Model) -> Result<BTreeMap<String, Vec<f64>>> {
    check_params(read_result(path)?.best_params, model, path)
}

/// Read a params file `{"<MUSCLE>": [knots...]}`, or a `result.json` (its `best_params`), and
/// check it against the model.
pub fn read_params(path: &Path, model: &Model) -> Result<BTreeMap<String, Vec<f64>>> {
    let text = json_input::read_text(path, "params file", "check the path")?;
    let is_result = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .is_some_and(|v| v.get("best_params").is_some());
    if is_result {
        return read_params_from_result(path, model);
    }
    let map: BTreeMap<String, Vec<f64>> =
        json_input::parse(path, &text, Some("{\"<MUSCLE>\": [knot values], ...}"))?;
    check_params(map, model, path)
}

fn check_params(
    map: BTreeMap<String, Vec<f64>>,
    model: &Model,
    path: &Path,
) -> Result<BTreeMap<String, Vec<f64>>> {
    let names: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
    for k in map.keys() {
        if !names.contains(&k.as_str()) {
            return Err(UsageError(format!(
                "{}: muscle \"{k}\" is not in model \"{}\" (muscles: {})",
                path.display(),
                model.name(),
                names.join(", ")
            ))
            .into());
        }
    }
    let mut knots = None;
    for n in &names {
        let Some(v) = map.get(*n) else {
            return Err(UsageError(format!("{}: no knot values for muscle \"{n}\"", path.display())).into());
        };
        if v.is_empty() {
            return Err(UsageError(format!("{}: muscle \"{n}\" has no knot values", path.display())).into());
        }
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(UsageError(format!("{}: {n}[{i}] = {x} is not finite", path.display())).into());
        }
        match knots {
            None => knots = Some(v.len()),
            Some(k) if k != v.len() => {
                return Err(UsageError(format!(
                    "{}: muscle \"{n}\" has {} knots but others have {k}; every muscle needs the same number",
                    path.display(),
                    v.len()
                ))
                .into())
            }
            _ => {}
        }
    }
    Ok(map)
}
