//! The plan of a sweep: `--set` axes => every case's model and settings, validated before any
//! runs => `plan.json`, each case's run folder with its fully resolved `run.json`, and
//! `sweep.sbatch` (a Slurm array script, task K running case K).
//!
//! A PATH starting with `objective.` / `jump.` sets a jump setting (`objective.w_activation`,
//! `jump.knots`, ...), `cmaes.` a CMA-ES setting (`cmaes.sigma`), anything else a model field,
//! where a list of named items is indexed by name (`muscles.VAS.max_force`,
//! `bodies.trunk.mass`, `timestep`).
//!
//! The plan is the one description of the sweep that every way of running it reads: the local
//! `jump sweep`, `--run-case` in a Slurm task, `--merge`. Planning a folder that holds the same
//! sweep again keeps every case that was started (its files untouched) and rewrites only the
//! run.json of the cases that were not.

use crate::cli::{OptimizeFlags, SlurmFlags};
use crate::optimize_cmd::{after_lock, make_problem, write_json};
use crate::settings::{FromFlags, RunJson, RunSettings};
use crate::signals::shell_word;
use crate::{builtin, Error};
use anyhow::{Context, Result};
use jump_report::export::{create_run_dir, LockError, RunLock};
pub use jump_report::files::{case_name, FAILED_JSON, LOGS, PLAN_JSON, SBATCH};
use jump_report::files::{CONVERGENCE_SVG, FILMSTRIP_SVG, JOURNAL, RESULT_JSON, RUN_JSON, TRAJECTORY_CSV};
pub use jump_report::sweep::{read_plan, Axis, PlannedCase, SweepPlan};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use strand_sim::{Model, ModelSpec};

/// The files a case's run writes (removed by `--force`, which starts every case over).
const CASE_OUTPUTS: &[&str] = &[
    JOURNAL,
    RESULT_JSON,
    FAILED_JSON,
    TRAJECTORY_CSV,
    CONVERGENCE_SVG,
    FILMSTRIP_SVG,
];

/// A case's model and settings, validated.
pub struct BuiltCase {
    /// The case's model.
    pub model: Arc<Model>,
    /// Its settings.
    pub settings: RunSettings,
}

fn parse_set(s: &str) -> Result<Axis> {
    let (path, vals) = s.split_once('=').ok_or_else(|| {
        Error::Input(format!(
            "--set {s}: expected PATH=V1,V2,... e.g. muscles.VAS.max_force=4000,6000"
        ))
    })?;
    if path.is_empty() || vals.is_empty() {
        return Err(Error::Input(format!("--set {s}: expected PATH=V1,V2,...")).into());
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
                    .ok_or_else(|| {
                        let names: Vec<&str> = items
                            .iter()
                            .filter_map(|it| it.get("name").and_then(Value::as_str))
                            .collect();
                        format!(
                            "no item named `{part}` in `{}` (its items: {})",
                            parts[..i].join("."),
                            names.join(", ")
                        )
                    })?;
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

/// The plan of `jump sweep MODEL --set ...`: every case built and validated (its model, its
/// settings against its model) before anything is written.
pub fn build(model: &str, sets: &[String], flags: &OptimizeFlags) -> Result<(SweepPlan, Vec<BuiltCase>)> {
    let options = builtin::LoadOptions {
        starts_airborne: flags.starts_airborne,
        ..Default::default()
    };
    let loaded = builtin::load_with(model, options)?;
    let base_settings = RunSettings::from_flags(flags, &loaded.model)?;
    let axes: Vec<Axis> = sets.iter().map(|s| parse_set(s)).collect::<Result<_>>()?;
    // `objective.X` and `jump.X` are one path.
    let same = |p: &str| {
        p.strip_prefix("objective.")
            .map_or(p.to_string(), |r| format!("jump.{r}"))
    };
    for (i, a) in axes.iter().enumerate() {
        if let Some(b) = axes[..i].iter().find(|b| same(&b.path) == same(&a.path)) {
            return Err(Error::Input(format!(
                "--set {} and --set {} set the same path: the later would overwrite the earlier in \
                 every case; give its values once (--set {}=V1,V2,...)",
                b.path, a.path, b.path
            ))
            .into());
        }
    }
    // Cartesian product of the axes, first axis slowest.
    let mut combos: Vec<Vec<usize>> = vec![vec![]];
    for a in &axes {
        combos = combos
            .into_iter()
            .flat_map(|c| (0..a.values.len()).map(move |k| [c.clone(), vec![k]].concat()))
            .collect();
    }
    let spec_value = serde_json::to_value(&loaded.model.spec)?;
    let settings_value = serde_json::to_value(&base_settings)?;
    let mut cases = Vec::new();
    let mut built = Vec::new();
    for (ci, c) in combos.iter().enumerate() {
        let case = case_name(ci);
        let values: Vec<Value> = axes.iter().zip(c).map(|(a, &k)| a.values[k].clone()).collect();
        let mut spec = spec_value.clone();
        let mut sv = settings_value.clone();
        for (a, v) in axes.iter().zip(&values) {
            let (target, path) =
                if let Some(p) = a.path.strip_prefix("objective.").or(a.path.strip_prefix("jump.")) {
                    (&mut sv, format!("jump.{p}"))
                } else if let Some(p) = a.path.strip_prefix("cmaes.") {
                    (&mut sv, format!("cmaes.{p}"))
                } else {
                    (&mut spec, a.path.clone())
                };
            set_path(target, &path, v).map_err(|e| Error::Input(format!("{case}: --set {}: {e}", a.path)))?;
        }
        let what = describe(&axes, &values);
        let spec: ModelSpec = serde_json::from_value(spec)
            .map_err(|e| Error::Input(format!("sweep {case} ({what}): model: {e}")))?;
        let model = Model::from_spec(spec)
            .map_err(|e| Error::from(e.with_origin(&format!("sweep {case} ({what})"))))?;
        let mut settings: RunSettings = serde_json::from_value(sv)
            .map_err(|e| Error::Input(format!("sweep {case} ({what}): settings: {e}")))?;
        // A case that changes the kind of controls searches that kind's box, as `optimize
        // --controls` does (SCONE's [0, 1] for piecewise-constant levels and intervals, the
        // splines' default knot bounds), unless the sweep sets the bounds itself.
        let sets_bounds = axes.iter().any(|a| a.path.starts_with("cmaes.bounds"));
        if !sets_bounds && settings.jump.controls.is_spline() != base_settings.jump.controls.is_spline() {
            settings.cmaes.bounds = Some(if settings.jump.controls.is_spline() {
                jump_opt::cmaes_driver::DEFAULT_KNOT_BOUNDS
            } else {
                jump_opt::cmaes_driver::Bounds::UNIT
            });
        }
        let model = Arc::new(model);
        make_problem(&model, &settings).with_context(|| format!("sweep {case} ({what})"))?;
        cases.push(PlannedCase { case, values });
        built.push(BuiltCase { model, settings });
    }
    let plan = SweepPlan {
        jump_version: env!("CARGO_PKG_VERSION").to_string(),
        command: std::env::args().collect(),
        model_source: loaded.source,
        settings: base_settings,
        model: loaded.model.spec.clone(),
        axes,
        cases,
    };
    Ok((plan, built))
}

fn describe(axes: &[Axis], values: &[Value]) -> String {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{}={v}", a.path))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Whether the case in `dir` was ever started (it has a journal or a result): its run.json is
/// then the one it runs with and is never rewritten by a plan.
fn started(dir: &Path) -> bool {
    dir.join(JOURNAL).exists() || dir.join(RESULT_JSON).exists()
}

/// The sweep folder for a new plan: `--out` (a folder holding the same sweep is taken as it
/// is, to be resumed; another sweep or other files are refused unless `--force`) or a fresh
/// `runs/<model>-sweep[-N]`. Whether it holds the same sweep already.
pub fn prepare_dir(out: Option<&Path>, force: bool, plan: &SweepPlan, stem: &str) -> Result<(PathBuf, bool)> {
    if let Some(dir) = out {
        if !force && dir.join(PLAN_JSON).is_file() {
            let old = read_plan(dir).map_err(|e| {
                anyhow::Error::from(e).context(format!(
                    "{} holds a sweep whose plan cannot be read; give --force to start the sweep \
                     over there, or choose another --out",
                    dir.display()
                ))
            })?;
            if let Some(what) = plan.differs_from(&old) {
                return Err(Error::Input(format!(
                    "{} holds another sweep (its {PLAN_JSON} differs in {what}); to go on with it \
                     use `jump sweep --resume {}`, to start this one over there give --force, or \
                     choose another --out",
                    dir.display(),
                    dir.display()
                ))
                .into());
            }
            return Ok((dir.to_path_buf(), true));
        }
    }
    let dir = crate::optimize_cmd::prepare_out(out, force, stem)?;
    Ok((dir, false))
}

/// Write the plan into the sweep folder `dir` (locked by the caller): the case folders with
/// their run.json (only for cases never started; with `force` every case is started over,
/// its outputs removed), `logs/`, `plan.json` and `sweep.sbatch`.
pub fn write(
    dir: &Path,
    plan: &SweepPlan,
    built: &[BuiltCase],
    slurm: &SlurmFlags,
    force: bool,
) -> Result<()> {
    let script = sbatch_script(dir, plan, slurm)?;
    for (i, (case, b)) in plan.cases.iter().zip(built).enumerate() {
        let case_dir = dir.join(&case.case);
        create_run_dir(&case_dir, true).map_err(|e| Error::Input(format!("{}: {e}", case.case)))?;
        // The case's own lock: a case being run by another process (an array task) was
        // started, so the plan has nothing to write there; starting it over is refused.
        let lock = match RunLock::acquire(&case_dir) {
            Ok(lock) => lock,
            Err(LockError::Held { .. }) if !force => continue,
            Err(e) => return Err(Error::Input(format!("{}: {e}", case.case)).into()),
        };
        after_lock(&lock, &case_dir);
        if force {
            for f in CASE_OUTPUTS {
                let p = case_dir.join(f);
                if p.exists() {
                    std::fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
                }
            }
        }
        if started(&case_dir) {
            continue;
        }
        let mut settings = b.settings.clone();
        settings.cmaes.threads = slurm.cpus_per_task.unwrap_or(1) as usize;
        let manifest = RunJson {
            jump_version: plan.jump_version.clone(),
            command: plan
                .command
                .iter()
                .cloned()
                .chain([format!("# {}: {}", case.case, plan.describe(i))])
                .collect(),
            model_source: plan.model_source.clone(),
            settings,
            model: b.model.spec.clone(),
            sessions: Vec::new(),
        };
        write_json(&case_dir.join(RUN_JSON), &manifest)?;
    }
    let logs = dir.join(LOGS);
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    write_json(&dir.join(PLAN_JSON), plan)?;
    jump_report::export::write_atomic(dir.join(SBATCH), script)
        .with_context(|| format!("writing {}", dir.join(SBATCH).display()))
}

/// Seconds before a Slurm time limit at which `sweep.sbatch` asks for SIGTERM
/// (`#SBATCH --signal=B:TERM@60`): the grace period in which a case stops at its generation
/// boundary.
const GRACE_S: u64 = 60;

/// A time limit as `--time` takes it, in seconds.
fn time_limit_seconds(days: Option<&str>, fields: &[&str]) -> Option<u64> {
    let n: Vec<u64> = fields.iter().map(|f| f.parse().ok()).collect::<Option<_>>()?;
    let d: u64 = days.map_or(Some(0), |d| d.parse().ok())?;
    let (h, m, sec) = match (days.is_some(), n.as_slice()) {
        (false, [m]) => (0, *m, 0),
        (false, [m, s]) => (0, *m, *s),
        (_, [h, m, s]) => (*h, *m, *s),
        (true, [h]) => (*h, 0, 0),
        (true, [h, m]) => (*h, *m, 0),
        _ => return None,
    };
    Some(((d * 24 + h) * 60 + m) * 60 + sec)
}

/// A Slurm time limit as `--time` takes it: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`,
/// longer than the grace period [`GRACE_S`].
fn check_time_limit(t: &str) -> Result<()> {
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let fields: Vec<&str> = rest.split(':').collect();
    let numeric = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
    let ok = days.is_none_or(numeric) && fields.iter().all(|f| numeric(f)) && fields.len() <= 3;
    if ok {
        match time_limit_seconds(days, &fields) {
            Some(secs) if secs <= GRACE_S => Err(Error::Input(format!(
                "--time-limit {t}: {secs} s is not longer than the {GRACE_S} s before the limit at \
                 which sweep.sbatch asks Slurm for SIGTERM (so each case would be stopped as it \
                 starts); give a longer limit, e.g. `30` (minutes)"
            ))
            .into()),
            _ => Ok(()),
        }
    } else {
        Err(Error::Input(format!(
            "--time-limit {t}: not a Slurm time limit; use minutes (`90`), `HH:MM:SS` (`1:30:00`) \
             or `D-HH:MM` (`2-00:00`)"
        ))
        .into())
    }
}

/// Check the Slurm flags (before anything is written).
pub fn check_slurm(slurm: &SlurmFlags) -> Result<()> {
    if let Some(p) = &slurm.partition {
        let plain = !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || "-_.,".contains(c));
        if !plain {
            return Err(Error::Input(format!(
                "--partition {p}: not a partition name (letters, digits, `-`, `_`, `.`; a list \
                 separated by `,`)"
            ))
            .into());
        }
    }
    slurm.time_limit.as_deref().map_or(Ok(()), check_time_limit)
}

/// `text` in a `#SBATCH` line: as it is when it needs no quoting, else in double quotes.
fn sbatch_word(text: &str) -> Result<String> {
    if text.contains(['"', '\n', '\r']) {
        return Err(Error::Input(format!(
            "{text}: a path or name with a quote or a line break cannot go into {SBATCH}; choose \
             another --out"
        ))
        .into());
    }
    Ok(if text.contains(char::is_whitespace) {
        format!("\"{text}\"")
    } else {
        text.to_string()
    })
}

/// `sweep.sbatch`: a Slurm array with one task per case (task K runs case K), at most
/// `--max-running` at once, each with `--cpus-per-task` CPUs as the case's threads, logs in
/// `logs/case-K.out` (appended to on a requeue), requeued on node failure or preemption. A
/// task `exec`s jump, so Slurm's SIGTERM (time limit, preemption, `scancel`, `scontrol
/// requeue`) reaches it and stops its case at a generation boundary; a requeued task resumes
/// the case from its journal.
fn sbatch_script(dir: &Path, plan: &SweepPlan, slurm: &SlurmFlags) -> Result<String> {
    let abs = std::path::absolute(dir).with_context(|| format!("the absolute path of {}", dir.display()))?;
    let exe = std::env::current_exe().context("finding the path of the jump binary")?;
    let n = plan.cases.len();
    let most = slurm.max_running.map_or(n, |m| m as usize);
    let cpus = slurm.cpus_per_task.unwrap_or(1);
    let abs_text = abs.display().to_string();
    let logs = sbatch_word(&format!("{abs_text}/{LOGS}/case-%3a.out"))?;
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# The Slurm array of the sweep in {abs_text}: task K runs case K, resuming it from its\n\
         # journal if it was started before. Written by `jump sweep --plan`.\n\
         #   submit:   sbatch {0}\n\
         #   watch:    squeue --me; tail {abs_text}/{LOGS}/case-001.out\n\
         #   merge:    jump sweep --merge {1}\n\
         #   resubmit: sbatch --array=2,5 {0}   (the cases merge lists as failed or missing)\n",
        shell_word(&format!("{abs_text}/{SBATCH}")),
        shell_word(&abs_text),
    ));
    let name = abs
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    let name: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.push_str(&format!("#SBATCH --job-name=jump-{name}\n"));
    s.push_str(&format!("#SBATCH --array=1-{n}%{most}\n"));
    s.push_str(&format!("#SBATCH --cpus-per-task={cpus}\n"));
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str(&format!("#SBATCH --output={logs}\n"));
    s.push_str("#SBATCH --open-mode=append\n");
    s.push_str("#SBATCH --requeue\n");
    check_slurm(slurm)?;
    if let Some(p) = &slurm.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &slurm.time_limit {
        s.push_str(&format!("#SBATCH --time={t}\n"));
        // SIGTERM a minute before the limit, so that the generation under way can finish and
        // the case stops at its boundary before the SIGKILL.
        s.push_str(&format!("#SBATCH --signal=B:TERM@{GRACE_S}\n"));
    }
    s.push_str(&format!(
        "exec {} sweep --run-case {} --case env --threads \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n",
        shell_word(&exe.display().to_string()),
        shell_word(&abs_text)
    ));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits() {
        for ok in ["90", "30:00", "1:30:00", "2-00", "2-00:00", "2-00:00:00"] {
            assert!(check_time_limit(ok).is_ok(), "{ok}");
        }
        for bad in ["", "1h", "1:2:3:4", "-1", "1-", "a-1", "1:", "1 h"] {
            let e = check_time_limit(bad).unwrap_err().to_string();
            assert!(e.contains("--time-limit") && e.contains("HH:MM:SS"), "{bad}: {e}");
        }
        // Issue 30: a limit within the grace period would have Slurm send SIGTERM at the start.
        for short in ["1", "0:30", "0:01:00", "0-0:1"] {
            let e = check_time_limit(short).unwrap_err().to_string();
            assert!(
                e.contains("not longer than the 60 s") && e.contains("SIGTERM"),
                "{short}: {e}"
            );
        }
        for long in ["2", "1:01", "0-1"] {
            assert!(check_time_limit(long).is_ok(), "{long}");
        }
    }

    #[test]
    fn sbatch_words() {
        assert_eq!(sbatch_word("/a/b").unwrap(), "/a/b");
        assert_eq!(sbatch_word("/a b/c").unwrap(), "\"/a b/c\"");
        assert!(sbatch_word("/a\"b").is_err());
    }

    #[test]
    fn set_path_indexes_lists_by_name() {
        let mut v = serde_json::json!({"muscles": [{"name": "A", "max_force": 1}], "timestep": 0.001});
        set_path(&mut v, "muscles.A.max_force", &serde_json::json!(5)).unwrap();
        set_path(&mut v, "timestep", &serde_json::json!(0.002)).unwrap();
        assert_eq!(v["muscles"][0]["max_force"], 5);
        assert_eq!(v["timestep"], 0.002);
        let e = set_path(&mut v, "muscles.B.max_force", &serde_json::json!(5)).unwrap_err();
        assert!(e.contains("no item named `B`"), "{e}");
    }
}
