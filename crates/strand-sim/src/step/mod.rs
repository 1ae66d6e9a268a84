//! One time step, as the list of its stages (each stage file opens with "inputs => outputs").

pub(crate) mod compliant_ground;
pub(crate) mod constraints;
pub(crate) mod events;
pub(crate) mod forces;
pub(crate) mod integrate;
pub(crate) mod kinematics;
pub(crate) mod solve;
pub(crate) mod stabilize;
pub(crate) mod strands;

use crate::error::StepError;
use crate::model::Model;
use crate::qp::QpStatus;
use crate::state::State;
use crate::workspace::Workspace;

/// Most re-linearisations of the force-velocity law in one (sub-)step.
const MAX_RELINEARIZATIONS: u32 = 8;

/// What a successful step did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepInfo {
    /// Solved by the exact active-set fast path (`false`: Clarabel fallback).
    pub fast_path: bool,
    /// Active-set iterations of the fast path (0 for Clarabel).
    pub iterations: u32,
}

/// Advance `state` by one time step `model.timestep` under muscle `excitation` (one value in
/// [0, 1] per muscle, in model order; out-of-range values are clamped, NaN counts as 0).
///
/// On error the state is left exactly as it was.
///
/// ```
/// use strand_sim::{Model, Workspace, step};
/// let json = r#"{ "name": "ball", "bodies": [
///     { "name": "box", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 1] } ] }"#;
/// let model = Model::from_json_str(json).unwrap();
/// let mut state = model.initial_state();
/// let mut ws = Workspace::new(&model);
/// for _ in 0..100 {
///     step(&model, &mut state, &mut ws, &[]).unwrap();
/// }
/// assert!(state.q[1] < 1.0); // it fell
/// ```
pub fn step(
    model: &Model,
    state: &mut State,
    ws: &mut Workspace,
    excitation: &[f64],
) -> Result<StepInfo, StepError> {
    if excitation.len() != model.muscles.len() {
        return Err(StepError::ExcitationLength {
            expected: model.muscles.len(),
            got: excitation.len(),
        });
    }
    check_shape(model, state)?;
    let h = model.timestep;
    let t_end = state.time + h;
    // A contact point that reaches the ground, or a joint angle that reaches a limit, within
    // the step splits it at the moment of impact, so that the impact (and the friction pin's
    // anchor) does not depend on h.
    // The rotations of the state's configuration: those the last step committed, unless the
    // state was changed since (then computed here); the kinematics below reuse them.
    let rot = ws.rot.update(&state.q);
    let info = match events::time_of_impact(model, state, rot, h) {
        None => sub_step(model, state, ws, excitation, h, t_end),
        Some(t1) => {
            ws.backup.copy_from(state);
            let first = sub_step(model, state, ws, excitation, t1, state.time + t1);
            let both = first.and_then(|a| {
                let b = sub_step(model, state, ws, excitation, h - t1, t_end)?;
                Ok(StepInfo {
                    fast_path: a.fast_path && b.fast_path,
                    iterations: a.iterations + b.iterations,
                })
            });
            if both.is_err() {
                state.copy_from(&ws.backup);
            } else {
                ws.stats.impact_splits += 1;
            }
            both
        }
    }?;
    state.steps += 1;
    ws.stats.steps += 1;
    Ok(info)
}

/// The stages over `h` (the whole step, or the part before or after an impact), ending at
/// time `t_end`: kinematics, strands, forces, constraints, the velocity solve (re-linearised
/// where the force-velocity law needs it), integration, post-stabilisation, contact events,
/// then the commit into `state`. On error `state` is unchanged.
fn sub_step(
    model: &Model,
    state: &mut State,
    ws: &mut Workspace,
    excitation: &[f64],
    h: f64,
    t_end: f64,
) -> Result<StepInfo, StepError> {
    kinematics::update(model, &state.q, ws);
    strands::measure(model, &state.v, ws);
    forces::assemble(model, state, excitation, h, ws);
    constraints::build(model, state, h, ws);
    let mut active = std::mem::take(&mut ws.active_scratch);
    if active.capacity() < ws.ineq.len {
        active.reserve(ws.ineq.len);
    }
    let mut solved = solve::velocity(model, state, ws, &mut active);
    // Newton steps on the force-velocity law and the tendon curve where their linearisation
    // missed (at most
    // MAX_RELINEARIZATIONS; the last solve stands).
    let mut again = 0;
    while solved.is_ok() && again < MAX_RELINEARIZATIONS && forces::needs_relinearization(model, ws, h, again)
    {
        again += 1;
        ws.stats.relinearizations += 1;
        forces::reassemble(model, state, excitation, h, ws);
        solved = solve::velocity(model, state, ws, &mut active);
    }
    let outcome = match solved {
        Ok(o) => o,
        Err(e) => {
            ws.active_scratch = active;
            return Err(e);
        }
    };
    let advanced =
        integrate::advance(state, h, ws).map(|_| integrate::equalize_massless_strands(model, state, h, ws));
    if let Err(e) = advanced.and_then(|_| stabilize::project(model, state, h, ws)) {
        ws.active_scratch = active;
        return Err(e);
    }
    // The rotations of the configuration committed: for the contact events, the observables
    // of the new state and the next step's kinematics.
    ws.rot.update(&ws.q_new);
    events::update_contact(model, &ws.q_new, ws.rot.get(), &active, t_end, &mut state.contact);
    commit(model, state, ws, active, t_end);
    Ok(match outcome {
        QpStatus::Converged { iterations } => StepInfo {
            fast_path: true,
            iterations,
        },
        _ => StepInfo {
            fast_path: false,
            iterations: 0,
        },
    })
}

/// The sub-step's results into `state` (the stages all succeeded): q, v, activations, fibre
/// lengths, the momentum `M(q_n) v_{n+1}` the step produced (M at the start of the step), the
/// time, and the active set for the next warm start; `active`'s buffer goes back to `ws`.
#[inline]
fn commit(model: &Model, state: &mut State, ws: &mut Workspace, mut active: Vec<u32>, t_end: f64) {
    state.q.copy_from_slice(&ws.q_new);
    state.v.copy_from_slice(&ws.v_new);
    state.activation.copy_from_slice(&ws.act_new);
    state.fibre_length.copy_from_slice(&ws.fibre_new);
    let n = ws.n;
    let mom = &mut state.momentum;
    mom.p.resize(n, 0.0);
    mom.v.resize(n, 0.0);
    if ws.kkt == crate::qp::KktMethod::SparseLdl {
        for i in 0..n {
            mom.p[i] = forces::pattern_row_dot(model, &ws.mass, i, &ws.v_new);
        }
    } else {
        for (i, row) in ws.mass.chunks_exact(n).enumerate() {
            mom.p[i] = crate::dense::dot(row, &ws.v_new);
        }
    }
    mom.v.copy_from_slice(&ws.v_new);
    state.time = t_end;
    if state.active_rows.capacity() >= active.len() {
        state.active_rows.clear();
        state.active_rows.extend_from_slice(&active);
    } else {
        std::mem::swap(&mut state.active_rows, &mut active);
    }
    ws.active_scratch = active;
}

fn check_shape(model: &Model, state: &State) -> Result<(), StepError> {
    let n = model.n_dof();
    let m = model.muscles.len();
    let bad = [
        ("q", state.q.len(), n),
        ("v", state.v.len(), n),
        ("activation", state.activation.len(), m),
        ("fibre_length", state.fibre_length.len(), m),
    ]
    .into_iter()
    .find(|&(_, got, want)| got != want);
    if let Some(i) = state.fibre_length.iter().position(|l| !l.is_finite()) {
        return Err(StepError::StateShape {
            model: model.name().to_string(),
            what: format!("`fibre_length[{i}]` is {}", state.fibre_length[i]),
        });
    }
    match bad {
        None => Ok(()),
        Some((name, got, want)) => Err(StepError::StateShape {
            model: model.name().to_string(),
            what: format!("`{name}` has {got} entries, the model needs {want}"),
        }),
    }
}
