//! The records of a sweep folder: its plan (`plan.json`: [`SweepPlan`]), what a case that
//! failed leaves ([`CaseFailure`], `failed.json`), and where each case stands from its files
//! alone ([`case_state`]), from which [`merge`] writes the sweep's `sweep.csv`, plots and
//! `index.html` however its cases were run.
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

use crate::export::{write_atomic, CsvWriter, LinePlot, Series};
use crate::files::{case_name, FAILED_JSON, INDEX_HTML, JOURNAL, PLAN_JSON, RESULT_JSON, SWEEP_CSV};
use crate::run_folder::finished_result;
use crate::{json_input, Error, Result, ResultJson, RunSettings};
use jump_opt::rollout::Objective;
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

    /// Whether some case may be scored by the distance: the base settings' objective is
    /// `distance`, or an axis sets the objective (`objective.objective`, `jump.objective`).
    /// Then `sweep.csv` has a `distance_m` column and the plots show the distance.
    pub fn scores_distance(&self) -> bool {
        self.settings.jump.objective == Objective::Distance
            || self
                .axes
                .iter()
                .any(|a| a.path == "objective.objective" || a.path == "jump.objective")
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
                 restore the file, or plan the sweep again over it (`jump sweep ... --force`)",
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

/// What the merge found.
#[derive(Debug, Default)]
pub struct Merged {
    /// Cases in the plan.
    pub cases: usize,
    /// Cases whose last attempt failed, with the error.
    pub failed: Vec<(usize, String)>,
    /// Cases started but not finished (interrupted, killed, or running now).
    pub unfinished: Vec<usize>,
    /// Cases never started.
    pub missing: Vec<usize>,
    /// The finished case of the highest jump and its height, m.
    pub highest: Option<(usize, f64)>,
    /// The finished case of the longest jump and its distance, m (distance cases only).
    pub longest: Option<(usize, f64)>,
}

/// A finished case's flight height and takeoff velocity: 0 m and NaN without a takeoff (a
/// model that never left the ground flew no height).
fn case_jump(r: &ResultJson) -> [f64; 2] {
    match (r.took_off, r.flight_height_m) {
        (true, Some(f)) => [f, r.takeoff_com_vy_m_s.unwrap_or(f64::NAN)],
        _ => [0.0, f64::NAN],
    }
}

/// The distance of a finished case's best rollout, if it was scored by the distance.
fn case_distance(r: &ResultJson) -> Option<f64> {
    r.distance.as_ref().and_then(|d| d.distance_m)
}

/// Merge the sweep in `dir`: `sweep.csv` (no wall time, no thread count: the same bytes
/// however the cases were run; a `distance_m` column after `height_m` when
/// [`SweepPlan::scores_distance`]), a plot of the height (of the distance) against each axis
/// (`sweep_<path>.svg`) and `index.html`, from its cases' files alone ([`case_state`]); what
/// it found.
pub fn merge(dir: &Path, plan: &SweepPlan) -> Result<Merged> {
    let states: Vec<CaseState> = (0..plan.cases.len())
        .map(|i| case_state(&dir.join(case_name(i))))
        .collect();
    let distance = plan.scores_distance();
    let mut numeric: Vec<String> = vec![
        "case".into(),
        "flight_height_m".into(),
        "takeoff_velocity_m_s".into(),
        "height_m".into(),
    ];
    if distance {
        numeric.push("distance_m".into());
    }
    numeric.extend(["com_rise_m", "objective", "evaluations"].map(String::from));
    // A row's numbers in the order of `numeric`: the case, the flight height and takeoff
    // velocity (0 and NaN without a takeoff), H, ...
    let numbers = |case: f64, jump: [f64; 2], height: f64, d: f64, rest: [f64; 3]| {
        let mut row = vec![case, jump[0], jump[1], height];
        if distance {
            row.push(d);
        }
        row.extend(rest);
        row
    };
    let mut text_cols: Vec<String> = plan.axes.iter().map(|a| a.path.clone()).collect();
    text_cols.extend(["stop_reason", "status"].map(String::from));
    let mut w = CsvWriter::new(&numeric, &text_cols);
    let mut merged = Merged {
        cases: plan.cases.len(),
        ..Merged::default()
    };
    for (i, (case, state)) in plan.cases.iter().zip(&states).enumerate() {
        let mut text: Vec<String> = case.values.iter().map(Value::to_string).collect();
        let number = (i + 1) as f64;
        let status = match state {
            CaseState::Done(rr) => {
                text.push(rr.stop_reason.clone());
                text.push(rr.jump_status().into());
                w.row(
                    &numbers(
                        number,
                        case_jump(rr),
                        rr.height_m,
                        case_distance(rr).unwrap_or(f64::NAN),
                        [rr.com_rise_m, rr.objective, rr.evaluations as f64],
                    ),
                    &text,
                )?;
                continue;
            }
            CaseState::Failed(e) => {
                merged.failed.push((i, e.clone()));
                format!("failed: {}", e.replace([',', '\n'], ";"))
            }
            CaseState::Unfinished => {
                merged.unfinished.push(i);
                "unfinished".to_string()
            }
            CaseState::Missing => {
                merged.missing.push(i);
                "not run".to_string()
            }
        };
        text.push(String::new());
        text.push(status);
        w.row(
            &numbers(
                number,
                [f64::NAN; 2],
                f64::NAN,
                f64::NAN,
                [f64::NAN, f64::NAN, 0.0],
            ),
            &text,
        )?;
    }
    let csv = dir.join(SWEEP_CSV);
    write_atomic(&csv, w.finish()).map_err(|e| Error::writing(csv, e))?;
    for (ai, a) in plan.axes.iter().enumerate() {
        let pts: Vec<(f64, f64)> = plan
            .cases
            .iter()
            .zip(&states)
            .filter_map(|(c, s)| match s {
                CaseState::Done(rr) if distance => Some((c.values[ai].as_f64()?, case_distance(rr)?)),
                CaseState::Done(rr) => Some((c.values[ai].as_f64()?, case_jump(rr)[0])),
                _ => None,
            })
            .collect();
        let (y_label, series) = if distance {
            ("distance (m)", "distance_m")
        } else {
            ("flight height (m)", "flight_height_m")
        };
        let plot = LinePlot {
            markers: true,
            y_range: sweep_y_range(&pts),
            ..LinePlot::new(format!("Sweep of {}", a.path), a.path.clone(), y_label)
        }
        .with_series(Series::new(series, pts));
        let file = format!("sweep_{}.svg", a.path.replace(['.', '/'], "_"));
        write_atomic(dir.join(&file), plot.to_svg()).map_err(|e| Error::writing(dir.join(&file), e))?;
    }
    let axes_text: Vec<String> = plan
        .axes
        .iter()
        .map(|a| {
            let vals: Vec<String> = a.values.iter().map(Value::to_string).collect();
            format!("{}={}", a.path, vals.join(","))
        })
        .collect();
    crate::export::sweep_index::write_sweep_index(
        dir,
        &format!("Sweep of {}: {}", plan.model.name, axes_text.join(" ")),
        &states
            .iter()
            .enumerate()
            .map(|(i, st)| crate::export::sweep_index::IndexCase {
                name: case_name(i),
                description: plan.describe(i),
                result: match st {
                    CaseState::Done(rr) => Ok(rr.as_ref()),
                    CaseState::Failed(e) => Err(format!("failed: {e}")),
                    CaseState::Unfinished => Err("unfinished".to_string()),
                    CaseState::Missing => Err("not run".to_string()),
                },
            })
            .collect::<Vec<_>>(),
    )
    .map_err(|e| Error::writing(dir.join(INDEX_HTML), e))?;
    merged.highest = states
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match s {
            CaseState::Done(rr) => Some((i, rr.height_m)),
            _ => None,
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    merged.longest = states
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match s {
            CaseState::Done(rr) => Some((i, case_distance(rr)?)),
            _ => None,
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    Ok(merged)
}

/// Smallest y span of a sweep plot, m: 20 mm, ten times the half-step check's tolerance, so
/// that differences of a fraction of a millimetre (noise of the search) do not fill the
/// plot's height and look like a trend.
pub const SWEEP_PLOT_MIN_SPAN_M: f64 = 0.02;

/// The y range of a sweep plot of `pts`: the data's, widened about its middle to
/// [`SWEEP_PLOT_MIN_SPAN_M`] (None, the plot's own fit, without finite points).
fn sweep_y_range(pts: &[(f64, f64)]) -> Option<(f64, f64)> {
    let ys = pts.iter().map(|p| p.1).filter(|y| y.is_finite());
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    if lo > hi {
        return None;
    }
    let mid = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo).max(SWEEP_PLOT_MIN_SPAN_M) * 1.1;
    Some((mid - half, mid + half))
}

#[cfg(test)]
mod plot_tests {
    use super::*;

    #[test]
    fn a_sweep_plot_spans_at_least_20_mm() {
        // Issue 30: four heights within 0.2 mm filled the plot's height.
        let pts = [
            (4000.0, 1.8712),
            (6000.0, 1.8713),
            (8000.0, 1.8714),
            (10000.0, 1.8711),
        ];
        let (lo, hi) = sweep_y_range(&pts).unwrap();
        assert!(
            hi - lo >= SWEEP_PLOT_MIN_SPAN_M && lo < 1.8711 && hi > 1.8714,
            "{lo} {hi}"
        );
        // A wide spread keeps its own span (with a margin).
        let (lo, hi) = sweep_y_range(&[(1.0, 0.2), (2.0, 0.5)]).unwrap();
        assert!(lo < 0.2 && hi > 0.5 && hi - lo < 0.4, "{lo} {hi}");
        assert_eq!(sweep_y_range(&[(1.0, f64::NAN)]), None);
    }
}
