//! The [`Trajectory`] of one rollout (every state, recorded step by step) and what is made of
//! it: `trajectory.csv`, `filmstrip.svg`, and the per-muscle figures of `result.json`.

use crate::export::{self, BoxShape, CsvWriter, Filmstrip, MusclePath};
use jump_opt::rollout::{JumpProblem, Phase, RolloutReport};
use std::collections::BTreeMap;
use strand_sim::{observe, spec::NodeKind, Model, State, Workspace};

/// A recorded rollout: every state of it.
pub struct Trajectory {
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

impl Trajectory {
    /// Rolls out `params` and keeps every state.
    pub fn record(problem: &JumpProblem, params: &[f64]) -> anyhow::Result<Trajectory> {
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
        Ok(Trajectory {
            states,
            phases,
            forces,
            measure_y,
            report,
        })
    }
}

/// `trajectory.csv`: one row per state.
pub fn trajectory_csv(model: &Model, rec: &Trajectory) -> anyhow::Result<String> {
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
pub fn onsets(model: &Model, rec: &Trajectory) -> BTreeMap<String, Option<f64>> {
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

/// `filmstrip.svg` of a trajectory.
pub fn filmstrip(model: &Model, problem: &JumpProblem, rec: &Trajectory, title: &str) -> String {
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
            export::FilmstripFrame {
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
