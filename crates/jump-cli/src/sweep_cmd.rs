//! `jump sweep`: a grid of full optimisations over model or settings values => one run folder
//! per case, `sweep.csv`, a plot of height against each swept value and `index.html`.
//!
//! A PATH starting with `objective.` / `jump.` sets a jump setting (`objective.w_activation`,
//! `jump.knots`, ...), `cmaes.` a CMA-ES setting (`cmaes.sigma`), anything else a model field,
//! where a list of named items is indexed by name (`muscles.VAS.max_force`,
//! `bodies.trunk.mass`, `timestep`).

use crate::cli::SweepArgs;
use crate::export::{write_atomic, CsvWriter, LinePlot, RunLock, Series};
use crate::optimize_cmd::{execute, make_problem, prepare_out, write_json, JOURNAL, RUN_JSON};
use crate::progress::{emit, Mode};
use crate::settings::{RunJson, RunSettings};
use crate::signals::StopRequest;
use crate::{builtin, UsageError};
use anyhow::{Context, Result};
use jump_opt::journal::JournalWriter;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;
use strand_sim::{Model, ModelSpec};

/// One swept parameter.
#[derive(Debug, Clone)]
struct Axis {
    path: String,
    values: Vec<Value>,
}

fn parse_set(s: &str) -> Result<Axis> {
    let (path, vals) = s.split_once('=').ok_or_else(|| {
        UsageError(format!(
            "--set {s}: expected PATH=V1,V2,... e.g. muscles.VAS.max_force=4000,6000"
        ))
    })?;
    if path.is_empty() || vals.is_empty() {
        return Err(UsageError(format!("--set {s}: expected PATH=V1,V2,...")).into());
    }
    let values = vals
        .split(',')
        .map(|v| {
            serde_json::from_str::<Value>(v.trim()).unwrap_or_else(|_| Value::String(v.trim().to_string()))
        })
        .collect();
    Ok(Axis {
        path: path.to_string(),
        values,
    })
}

/// Set `path` in a JSON value: object keys, and lists of objects indexed by their `name`.
fn set_path(root: &mut Value, path: &str, value: &Value) -> std::result::Result<(), String> {
    let mut cur = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            Value::Object(map) => {
                if last {
                    if !map.contains_key(*part) && map.contains_key("name") {
                        // allow setting an optional field
                    }
                    map.insert(part.to_string(), value.clone());
                    return Ok(());
                }
                map.get_mut(*part)
                    .ok_or_else(|| format!("no field `{part}` at `{}`", parts[..i].join(".")))?
            }
            Value::Array(items) => {
                let idx = items
                    .iter()
                    .position(|it| it.get("name").and_then(Value::as_str) == Some(part))
                    .or_else(|| part.parse::<usize>().ok().filter(|&k| k < items.len()))
                    .ok_or_else(|| format!("no item named `{part}` in `{}`", parts[..i].join(".")))?;
                if last {
                    items[idx] = value.clone();
                    return Ok(());
                }
                &mut items[idx]
            }
            _ => return Err(format!("`{}` is not an object or a list", parts[..i].join("."))),
        };
    }
    Err("empty path".into())
}

/// Entry point of `jump sweep`.
pub fn run(args: SweepArgs) -> Result<()> {
    let loaded = builtin::load(&args.model)?;
    let base_settings = RunSettings::from_flags(&args.flags, &loaded.model)?;
    let axes: Vec<Axis> = args.set.iter().map(|s| parse_set(s)).collect::<Result<_>>()?;
    // Cartesian product of the axes, first axis slowest.
    let mut cases: Vec<Vec<usize>> = vec![vec![]];
    for a in &axes {
        cases = cases
            .into_iter()
            .flat_map(|c| (0..a.values.len()).map(move |k| [c.clone(), vec![k]].concat()))
            .collect();
    }
    // Build and validate every case before running any.
    let spec_value = serde_json::to_value(&loaded.model.spec)?;
    let settings_value = serde_json::to_value(&base_settings)?;
    let mut built = Vec::new();
    for (ci, c) in cases.iter().enumerate() {
        let case = case_name(ci);
        let mut spec = spec_value.clone();
        let mut sv = settings_value.clone();
        for (a, &k) in axes.iter().zip(c) {
            let v = &a.values[k];
            let (target, path) =
                if let Some(p) = a.path.strip_prefix("objective.").or(a.path.strip_prefix("jump.")) {
                    (&mut sv, format!("jump.{p}"))
                } else if let Some(p) = a.path.strip_prefix("cmaes.") {
                    (&mut sv, format!("cmaes.{p}"))
                } else {
                    (&mut spec, a.path.clone())
                };
            set_path(target, &path, v).map_err(|e| UsageError(format!("{case}: --set {}: {e}", a.path)))?;
        }
        let what = describe(&axes, c);
        let spec: ModelSpec = serde_json::from_value(spec)
            .map_err(|e| UsageError(format!("sweep {case} ({what}): model: {e}")))?;
        let model = Model::from_spec(spec).map_err(|e| e.with_origin(&format!("sweep {case} ({what})")))?;
        let settings: RunSettings = serde_json::from_value(sv)
            .map_err(|e| UsageError(format!("sweep {case} ({what}): settings: {e}")))?;
        built.push((c.clone(), Arc::new(model), settings));
    }
    let out = prepare_out(
        args.out.as_deref(),
        args.force,
        &format!("{}-sweep", loaded.model.name()),
    )?;
    // One writer per sweep folder, as for a run folder (the cases are written inside it).
    let lock = RunLock::acquire(&out)?;
    if let Some(n) = lock.note() {
        errln!("note: {n}");
    }
    let threads = base_settings.cmaes.threads;
    let mode = Mode::choose(args.flags.quiet, args.flags.json);
    match mode {
        Mode::Json => emit(json!({
            "type": "start", "model": loaded.model.name(), "cases": built.len(), "threads": threads,
            "axes": axes.iter().map(|a| json!({"path": a.path, "values": a.values})).collect::<Vec<_>>(),
            "out": out.display().to_string(),
        })),
        Mode::Quiet | Mode::Silent => {}
        _ => errln!(
            "sweep: {} cases on {} threads into {}",
            built.len(),
            threads,
            out.display()
        ),
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let outcomes: Vec<(Vec<usize>, Result<crate::result_json::ResultJson>)> = pool.install(|| {
        built
            .par_iter()
            .enumerate()
            .map(|(i, (c, model, settings))| {
                let mut settings = settings.clone();
                settings.cmaes.threads = 1;
                let case = case_name(i);
                let what = describe(&axes, c);
                let dir = out.join(&case);
                let r = run_case(&dir, model, &settings, &loaded.source, &what);
                match (&r, mode) {
                    (_, Mode::Json) => emit(case_event(&case, &axes, c, &r)),
                    (Err(e), _) => errln!("sweep {case} ({what}) failed: {e:#}"),
                    (Ok(_), Mode::Bar | Mode::Lines) => errln!("sweep {case} ({what}) done"),
                    (Ok(_), _) => {}
                }
                (c.clone(), r)
            })
            .collect()
    });
    // sweep.csv
    let mut numeric: Vec<String> = vec!["case".into()];
    numeric.extend(["height_m", "com_rise_m", "objective", "evaluations"].map(String::from));
    let mut text_cols: Vec<String> = axes.iter().map(|a| a.path.clone()).collect();
    text_cols.extend(["stop_reason", "status"].map(String::from));
    let mut w = CsvWriter::new(&numeric, &text_cols);
    let mut failed = 0;
    for (i, (c, r)) in outcomes.iter().enumerate() {
        let mut text: Vec<String> = axes
            .iter()
            .zip(c)
            .map(|(a, &k)| a.values[k].to_string())
            .collect();
        match r {
            Ok(rr) => {
                text.push(rr.stop_reason.clone());
                text.push("ok".into());
                w.row(
                    &[
                        (i + 1) as f64,
                        rr.height_m,
                        rr.com_rise_m,
                        rr.objective,
                        rr.evaluations as f64,
                    ],
                    &text,
                )?;
            }
            Err(e) => {
                failed += 1;
                text.push(String::new());
                text.push(format!("failed: {}", e.to_string().replace([',', '\n'], ";")));
                w.row(&[(i + 1) as f64, f64::NAN, f64::NAN, f64::NAN, 0.0], &text)?;
            }
        }
    }
    write_atomic(out.join("sweep.csv"), w.finish()).context("writing sweep.csv")?;
    for (ai, a) in axes.iter().enumerate() {
        let pts: Vec<(f64, f64)> = outcomes
            .iter()
            .filter_map(|(c, r)| {
                let x = a.values[c[ai]].as_f64()?;
                r.as_ref().ok().map(|rr| (x, rr.height_m))
            })
            .collect();
        let plot = LinePlot {
            markers: true,
            ..LinePlot::new(format!("Sweep of {}", a.path), a.path.clone(), "height (m)")
        }
        .with_series(Series::new("height_m", pts));
        let file = format!("sweep_{}.svg", a.path.replace(['.', '/'], "_"));
        write_atomic(out.join(&file), plot.to_svg()).with_context(|| format!("writing {file}"))?;
    }
    crate::export::sweep_index::write_sweep_index(
        &out,
        &format!("Sweep of {}: {}", loaded.model.name(), args.set.join(" ")),
        &outcomes
            .iter()
            .enumerate()
            .map(|(i, (c, r))| crate::export::sweep_index::IndexCase {
                name: case_name(i),
                description: describe(&axes, c),
                result: r.as_ref().map_err(|e| format!("{e:#}")),
            })
            .collect::<Vec<_>>(),
    )
    .context("writing index.html")?;
    match mode {
        Mode::Json => {
            let best = outcomes
                .iter()
                .enumerate()
                .filter_map(|(i, (_, r))| r.as_ref().ok().map(|rr| (i, rr.height_m)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            emit(json!({
                "type": "finish", "out": out.display().to_string(), "cases": outcomes.len(),
                "failed": failed, "sweep_csv": out.join("sweep.csv").display().to_string(),
                "highest_case": best.map(|(i, _)| case_name(i)), "highest_height_m": best.map(|b| b.1),
            }))
        }
        Mode::Quiet | Mode::Silent => outln!("{}", out.display())?,
        _ => outln!(
            "sweep folder: {} ({} cases, {} failed)",
            out.display(),
            outcomes.len(),
            failed
        )?,
    }
    if failed > 0 {
        anyhow::bail!(
            "{failed} of {} sweep cases failed (see sweep.csv)",
            outcomes.len()
        );
    }
    Ok(())
}

fn run_case(
    dir: &Path,
    model: &Arc<Model>,
    settings: &RunSettings,
    source: &str,
    name: &str,
) -> Result<crate::result_json::ResultJson> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let problem = make_problem(model, settings)?;
    let mut manifest = RunJson {
        jump_version: env!("CARGO_PKG_VERSION").to_string(),
        command: std::env::args().chain([format!("# case: {name}")]).collect(),
        model_source: source.to_string(),
        settings: settings.clone(),
        model: model.spec.clone(),
        sessions: Vec::new(),
    };
    write_json(&dir.join(RUN_JSON), &manifest)?;
    // A case folder reused with --force: start its journal afresh, as `jump optimize` does.
    let journal_path = dir.join(JOURNAL);
    if journal_path.exists() {
        std::fs::remove_file(&journal_path)
            .with_context(|| format!("removing old {}", journal_path.display()))?;
    }
    let mut journal = JournalWriter::create(&journal_path)?;
    // Signals end a sweep at once, as before (its graceful stop is not built yet).
    let outcome = execute(
        &problem,
        &mut manifest,
        dir,
        &[],
        &mut journal,
        Mode::Silent,
        &StopRequest::never(),
    )?;
    outcome
        .result
        .context("the case ended before its first generation")
}

/// The name of case `i` (from 0), as its folder is called: `case-001`.
fn case_name(i: usize) -> String {
    format!("case-{:03}", i + 1)
}

/// `PATH=VALUE ...` of a case.
fn describe(axes: &[Axis], c: &[usize]) -> String {
    axes.iter()
        .zip(c)
        .map(|(a, &k)| format!("{}={}", a.path, a.values[k]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The `case` JSON event of a finished case.
fn case_event(
    case: &str,
    axes: &[Axis],
    c: &[usize],
    r: &Result<crate::result_json::ResultJson>,
) -> serde_json::Value {
    let values: serde_json::Map<String, Value> = axes
        .iter()
        .zip(c)
        .map(|(a, &k)| (a.path.clone(), a.values[k].clone()))
        .collect();
    match r {
        Ok(rr) => json!({
            "type": "case", "case": case, "status": "ok", "values": values,
            "height_m": rr.height_m, "com_rise_m": rr.com_rise_m, "objective": rr.objective,
            "evaluations": rr.evaluations, "stop_reason": rr.stop_reason,
        }),
        Err(e) => json!({
            "type": "case", "case": case, "status": "failed", "values": values,
            "error": format!("{e:#}"),
        }),
    }
}
