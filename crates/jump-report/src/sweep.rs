//! The records of a sweep folder: its plan (`plan.json`: [`SweepPlan`]), what a case that
//! failed leaves ([`CaseFailure`], `failed.json`), and where each case stands from its files
//! alone ([`case_state`]), which the merge of a sweep reads however its cases were run.
//!
//! ```
//! use jump_report::sweep::{case_state, CaseState};
//! let dir = std::env::temp_dir().join(format!("jump-report-sweep-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! assert!(matches!(case_state(&dir), CaseState::Missing));
//! std::fs::write(dir.join(jump_report::files::JOURNAL), "").unwrap();
//! assert!(matches!(case_state(&dir), CaseState::Unfinished));
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

use crate::files::{case_name, FAILED_JSON, JOURNAL, PLAN_JSON, RESULT_JSON};
use crate::run_folder::finished_result;
use crate::{json_input, Error, Result, ResultJson, RunSettings};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;
use strand_sim::ModelSpec;

/// One swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The `--set` path.
    pub path: String,
    /// Its values, in the order given.
    pub values: Vec<Value>,
}

/// One case of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannedCase {
    /// Its name, the name of its folder: `case-001`.
    pub case: String,
    /// Its value of each axis, in the order of `axes`.
    pub values: Vec<Value>,
}

/// `plan.json`: the sweep's axes, base model and settings, and its cases (the first axis
/// varies slowest). Each case's own model and settings are in its run folder's run.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPlan {
    /// Version of `jump` that planned the sweep.
    pub jump_version: String,
    /// The command that planned it.
    pub command: Vec<String>,
    /// `builtin:<name>` or the model file path.
    pub model_source: String,
    /// The settings every case starts from (before its `--set` values).
    pub settings: RunSettings,
    /// The model every case starts from.
    pub model: ModelSpec,
    /// The swept parameters.
    pub axes: Vec<Axis>,
    /// The cases, case-001 first.
    pub cases: Vec<PlannedCase>,
}

impl SweepPlan {
    /// `PATH=VALUE ...` of case `i` (from 0).
    pub fn describe(&self, i: usize) -> String {
        self.axes
            .iter()
            .zip(&self.cases[i].values)
            .map(|(a, v)| format!("{}={v}", a.path))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// What makes `self` another sweep than `other` (the plans of one sweep differ only in
    /// the command and the thread count), or `None`.
    pub fn differs_from(&self, other: &SweepPlan) -> Option<&'static str> {
        let mut a = self.settings.clone();
        let mut b = other.settings.clone();
        a.cmaes.threads = 1;
        b.cmaes.threads = 1;
        if self.jump_version != other.jump_version {
            Some("the version of jump")
        } else if self.axes != other.axes {
            Some("the swept paths or values (--set)")
        } else if a != b {
            Some("the settings (optimize flags)")
        } else if serde_json::to_value(&self.model).ok() != serde_json::to_value(&other.model).ok() {
            Some("the model")
        } else {
            None
        }
    }
}

/// Read `<dir>/plan.json`.
pub fn read_plan(dir: &Path) -> Result<SweepPlan> {
    let path = dir.join(PLAN_JSON);
    let text = json_input::read_text(
        &path,
        "sweep plan",
        &format!(
            "is {} a sweep folder made by `jump sweep` (or `jump sweep --plan`)?",
            dir.display()
        ),
    )?;
    let plan: SweepPlan = json_input::parse(&path, &text, None)?;
    if plan.cases.is_empty() {
        return Err(Error::Input(format!(
            "{}: the plan has no cases; plan the sweep again with `jump sweep MODEL --set ... --out {}`",
            path.display(),
            dir.display()
        )));
    }
    for (i, c) in plan.cases.iter().enumerate() {
        if c.case != case_name(i) || c.values.len() != plan.axes.len() {
            return Err(Error::Input(format!(
                "{}: cases[{i}] should be {} with one value per axis ({}), not {} with {}; \
                 restore the file, or plan the sweep again with --force",
                path.display(),
                case_name(i),
                plan.axes.len(),
                c.case,
                c.values.len()
            )));
        }
    }
    Ok(plan)
}

/// `failed.json`: why the last attempt at a case failed.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFailure {
    /// The case.
    pub case: String,
    /// The error, with its causes.
    pub error: String,
    /// The command of the attempt.
    pub command: Vec<String>,
}

/// Where a case of the plan stands, from the files of its folder.
pub enum CaseState {
    /// Finished: its result.json.
    Done(Box<ResultJson>),
    /// Its last attempt failed: the error of its failed.json.
    Failed(String),
    /// Started (a journal, or the result.json of an interrupted run) but not finished.
    Unfinished,
    /// Never started.
    Missing,
}

pub fn case_state(dir: &Path) -> CaseState {
    if let Some(r) = finished_result(dir) {
        return CaseState::Done(Box::new(r));
    }
    let failed = dir.join(FAILED_JSON);
    if failed.exists() {
        let error = std::fs::read_to_string(&failed)
            .ok()
            .and_then(|t| serde_json::from_str::<CaseFailure>(&t).ok())
            .map_or_else(
                || format!("{} is there but cannot be read", failed.display()),
                |f| f.error,
            );
        return CaseState::Failed(error);
    }
    if dir.join(JOURNAL).exists() || dir.join(RESULT_JSON).exists() {
        CaseState::Unfinished
    } else {
        CaseState::Missing
    }
}
