//! `result.json` and the per-rollout recording behind `trajectory.csv` and `filmstrip.svg`.

use crate::export::{self, BoxShape, CsvWriter, Filmstrip, MusclePath};
use jump_opt::rollout::{JumpProblem, Phase, RolloutReport};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use strand_sim::{observe, spec::NodeKind, Model, State, Workspace};

/// One generation's figures in `result.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct GenerationRecord {
    /// Global generation index.
    pub generation: usize,
    /// Best objective of the generation.
    pub best: f64,
    /// Mean objective.
    pub mean: f64,
    /// Median objective.
    pub median: f64,
    /// Step size after the update.
    pub sigma: f64,
}

/// `result.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ResultRecord {
    /// Model name.
    pub model: String,
    /// Measurement point.
    pub measure: String,
    /// CMA-ES seed.
    pub seed: u64,
    /// Worker threads used.
    pub threads: usize,
    /// Best objective (minimised).
    pub objective: f64,
    /// Highest point of the measurement point, m.
    pub height_m: f64,
    /// CoM rise above the initial CoM, m.
    pub com_rise_m: f64,
    /// CoM dip before takeoff (negative = squat), m.
    pub com_dip_m: f64,
    /// Takeoff time, s.
    pub takeoff_time_s: Option<f64>,
    /// Apex time, s.
    pub apex_time_s: Option<f64>,
    /// CoM vertical velocity at takeoff, m/s.
    pub takeoff_com_vy_m_s: Option<f64>,
    /// Mean activation.
    pub activation_cost: f64,
    /// Why the best rollout stopped.
    pub stop_reason: String,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Evaluations that failed numerically (diverged or solver failure).
    pub failed_evaluations: usize,
    /// Wall-clock time of the run, s, summed over every process that worked on it (the first
    /// run and each resume; not reproducible).
    pub wall_time_s: f64,
    /// Processes that worked on the run: 1, plus one per resume (their commands and figures
    /// are in run.json's `sessions`; not reproducible).
    #[serde(default)]
    pub sessions: usize,
    /// Per-generation figures.
    pub generations: Vec<GenerationRecord>,
    /// Best parameters: knot values per muscle.
    pub best_params: BTreeMap<String, Vec<f64>>,
    /// First time each muscle's activation exceeds 0.5, s.
    pub onsets_s: BTreeMap<String, Option<f64>>,
}

impl ResultRecord {
    /// The record of one replayed rollout `rec` of `params` under `settings`, as `jump
    /// simulate` writes it: one evaluation on one thread, no generations, no wall time.
    /// `jump optimize` overrides the optimiser's fields (threads, objective, evaluations,
    /// failures, wall time, generations).
    pub fn from_recording(
        model: &Model,
        settings: &crate::settings::RunSettings,
        params: &[f64],
        rec: &Recording,
    ) -> ResultRecord {
        let r = &rec.report;
        ResultRecord {
            model: model.name().to_string(),
            measure: settings.measure().to_string(),
            seed: settings.cmaes.seed,
            threads: 1,
            objective: r.objective,
            height_m: r.height_m,
            com_rise_m: r.com_rise_m,
            com_dip_m: r.com_dip_m,
            takeoff_time_s: r.takeoff_time_s,
            apex_time_s: r.apex_time_s,
            takeoff_com_vy_m_s: r.takeoff_com_vy_m_s,
            activation_cost: r.activation_cost,
            stop_reason: serde_json::to_value(r.stop_reason)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            evaluations: 1,
            failed_evaluations: usize::from(r.stop_reason.is_failure()),
            wall_time_s: 0.0,
            sessions: 1,
            generations: Vec::new(),
            best_params: params_by_muscle(model, settings.jump.knots, params),
            onsets_s: onsets(model, rec),
        }
    }
}

/// A recorded rollout.
pub struct Recording {
    /// States after each step, with the initial state first.
    pub states: Vec<State>,
    /// Phase of each state.
    pub phases: Vec<Phase>,
    /// First-segment tension of each muscle at each state, N.
    pub forces: Vec<Vec<f64>>,
    /// Measurement point height at each state.
    pub measure_y: Vec<f64>,
    /// The rollout's report.
    pub report: RolloutReport,
}

/// Roll out `params` and keep every state.
pub fn record(problem: &JumpProblem, params: &[f64]) -> anyhow::Result<Recording> {
    let model = problem.model().clone();
    let init = model.initial_state();
    let nm = model.muscles.len();
    let mut states = vec![init.clone()];
    let mut phases = vec![Phase::Stance];
    let mut ws = Workspace::new(&model);
    // The initial state's tensions (the muscles may already pull: passive force, initial
    // activation), each muscle's first segment as in the rows after it.
    let initial_segments = observe::segments(&model, &init, &mut ws);
    let mut forces = vec![(0..nm)
        .map(|m| {
            initial_segments
                .iter()
                .find(|s| s.muscle == m)
                .map_or(0.0, |s| s.tension)
        })
        .collect::<Vec<f64>>()];
    let mut measure_y = vec![observe::measure_position(&model, &init, problem.measure())[1]];
    let mut ws = Workspace::new(&model);
    let report = problem.rollout_with(params, &mut ws, |f| {
        states.push(f.state.clone());
        phases.push(f.phase);
        forces.push(
            (0..nm)
                .map(|m| f.workspace.segment_tensions(f.model, m).next().unwrap_or(0.0))
                .collect(),
        );
        measure_y.push(f.measure_y);
    })?;
    Ok(Recording {
        states,
        phases,
        forces,
        measure_y,
        report,
    })
}

/// `trajectory.csv`: one row per state.
pub fn trajectory_csv(model: &Model, rec: &Recording) -> anyhow::Result<String> {
    let mut cols = vec!["time_s".to_string()];
    for b in &model.bodies {
        cols.push(format!("{}_x_m", b.name));
        cols.push(format!("{}_y_m", b.name));
        cols.push(format!("{}_angle_rad", b.name));
    }
    for m in &model.muscles {
        cols.push(format!("act_{}", m.name));
    }
    for m in &model.muscles {
        cols.push(format!("force_{}_n", m.name));
    }
    cols.extend(["com_x_m", "com_y_m", "measure_y_m"].map(String::from));
    let mut w = CsvWriter::new(&cols, &["phase"]);
    let mut row = Vec::with_capacity(cols.len());
    for (k, s) in rec.states.iter().enumerate() {
        row.clear();
        row.push(s.time);
        for b in 0..model.bodies.len() {
            row.extend_from_slice(&s.body_pose(b));
        }
        row.extend_from_slice(&s.activation);
        row.extend_from_slice(&rec.forces[k]);
        let com = observe::center_of_mass(model, s);
        row.extend_from_slice(&com);
        row.push(rec.measure_y[k]);
        w.row(&row, &[rec.phases[k].name()])?;
    }
    Ok(w.finish())
}

/// First time each muscle's activation exceeds 0.5.
pub fn onsets(model: &Model, rec: &Recording) -> BTreeMap<String, Option<f64>> {
    model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            (
                m.name.clone(),
                rec.states.iter().find(|s| s.activation[i] > 0.5).map(|s| s.time),
            )
        })
        .collect()
}

/// Knot values per muscle.
pub fn params_by_muscle(model: &Model, knots: usize, params: &[f64]) -> BTreeMap<String, Vec<f64>> {
    model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| (m.name.clone(), params[i * knots..(i + 1) * knots].to_vec()))
        .collect()
}

/// `filmstrip.svg` of a recording.
pub fn filmstrip(model: &Model, problem: &JumpProblem, rec: &Recording, title: &str) -> String {
    let times: Vec<f64> = rec.states.iter().map(|s| s.time).collect();
    let mut keys = Vec::new();
    let mut labels: Vec<(f64, &str)> = Vec::new();
    if let Some(t) = rec.report.takeoff_time_s {
        keys.push(t);
        labels.push((t, "takeoff"));
    }
    if let Some(t) = rec.report.apex_time_s {
        keys.push(t);
        labels.push((t, "apex"));
    }
    // The deepest point of the countermovement.
    if let Some((k, _)) = rec
        .states
        .iter()
        .enumerate()
        .take_while(|(_, s)| rec.report.takeoff_time_s.is_none_or(|t| s.time < t))
        .map(|(k, s)| (k, observe::center_of_mass(model, s)[1]))
        .min_by(|a, b| a.1.total_cmp(&b.1))
    {
        if k > 0 {
            keys.push(times[k]);
            labels.push((times[k], "lowest"));
        }
    }
    let picks = export::pick_frame_indices(&times, 8, &keys);
    let frames = picks
        .iter()
        .map(|&k| {
            let s = &rec.states[k];
            let bodies = (0..model.bodies.len())
                .map(|b| {
                    let p = s.body_pose(b);
                    BoxShape {
                        center: [p[0], p[1]],
                        angle: p[2],
                        size: model.bodies[b].size,
                    }
                })
                .collect();
            let muscles = model
                .muscles
                .iter()
                .enumerate()
                .map(|(i, m)| MusclePath {
                    name: m.name.clone(),
                    points: observe::node_positions(model, s, i),
                    activation: s.activation[i],
                    node_kinds: m
                        .nodes
                        .iter()
                        .map(|n| match n.kind {
                            NodeKind::Attached => export::NodeKind::Attached,
                            NodeKind::Sliding => export::NodeKind::Sliding,
                            NodeKind::Free => export::NodeKind::Free,
                        })
                        .collect(),
                })
                .collect();
            let label = labels
                .iter()
                .find(|(t, _)| (t - s.time).abs() < 0.5 * model.timestep)
                .map(|(_, l)| l.to_string());
            export::Frame {
                time_s: s.time,
                bodies,
                muscles,
                measure: Some(observe::measure_position(model, s, problem.measure())),
                com: Some(observe::center_of_mass(model, s)),
                label,
            }
        })
        .collect();
    Filmstrip::new(title, frames).to_svg()
}
