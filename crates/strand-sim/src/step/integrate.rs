//! Stage 6, integrate: q, v_new => q_new = q + h v_new (symplectic Euler / leapfrog).

use crate::error::StepError;
use crate::model::Model;
use crate::spec::NodeKind;
use crate::state::State;
use crate::workspace::Workspace;

/// Largest speed (m/s, rad/s or material m/s) a state may reach before it counts as diverged.
pub const MAX_SPEED: f64 = 1.0e4;

/// Position update with a divergence check.
pub(crate) fn advance(state: &State, h: f64, ws: &mut Workspace) -> Result<(), StepError> {
    for i in 0..ws.n {
        let v = ws.v_new[i];
        if !v.is_finite() || v.abs() > MAX_SPEED {
            return Err(StepError::Diverged {
                time: state.time,
                what: format!("velocity component {i} reached {v}"),
            });
        }
        ws.q_new[i] = state.q[i] + h * v;
    }
    if let Some(i) = ws.fibre_new.iter().position(|l| !l.is_finite()) {
        return Err(StepError::Diverged {
            time: state.time,
            what: format!("the fibre length of muscle {i} became {}", ws.fibre_new[i]),
        });
    }
    Ok(())
}

/// The sliding nodes of a massless strand, set where its strains are equal: the strand's
/// material has no inertia, so it is always in equilibrium, which in tension is one tension
/// along the path (OpenSim's massless path) and slack is a free gauge of the material
/// coordinates (left to themselves, material drifted across a slack strand's nodes and came
/// back taut with a centimetre-long segment at twenty times its rest length, whose tension
/// then rang between nothing and tens of kN). Between two nodes whose material coordinate
/// is fixed (attached nodes and the ends), each sliding node on the path takes the share of
/// the material that its distance along the path has; a sliding node off its path (a
/// conditional node outside its range, where its `s` is a free gauge too) the share of its
/// distance through its own point between the path's nodes around it, so that the strand
/// comes back onto it with one tension. Within the material-length floors; moved in `q_new`
/// with the velocity that moves it there (`q_new = q + h v_new` holds). Only on massless
/// strands with sliding nodes (every strand with moving or conditional nodes is massless).
pub(crate) fn equalize_massless_strands(model: &Model, state: &State, h: f64, ws: &mut Workspace) {
    // Moved out and back (no allocation), to read and write it in the same loop.
    let mut q_new = std::mem::take(&mut ws.q_new);
    for m in &model.muscles {
        if m.mass_per_length != 0.0 || !m.nodes.iter().any(|n| n.kind == NodeKind::Sliding) {
            continue;
        }
        let nodes = &m.nodes;
        let on = |q: &[f64], k: usize| nodes[k].active(q, &model.joints);
        let x = |q: &[f64], k: usize| {
            crate::geometry::body_point(q, nodes[k].body, nodes[k].point_at(q, &model.joints)).0
        };
        let dist = |q: &[f64], i: usize, k: usize| {
            let (p, r) = (x(q, i), x(q, k));
            let dz = nodes[k].z - nodes[i].z;
            if dz == 0.0 {
                (r[0] - p[0]).hypot(r[1] - p[1])
            } else {
                ((r[0] - p[0]).powi(2) + (r[1] - p[1]).powi(2) + dz * dz).sqrt()
            }
        };
        let s = |q: &[f64], k: usize| match (nodes[k].kind, nodes[k].dof) {
            (NodeKind::Sliding, Some(c)) => q[c],
            _ => nodes[k].s0,
        };
        let seg = &model.layout.segments;
        let frac = m.min_segment_fraction;
        // Set sliding node i to the share `share` of the material between nodes a and b.
        let mut set = |q: &mut Vec<f64>, i: usize, a: usize, b: usize, share: f64| {
            if let (NodeKind::Sliding, Some(c)) = (nodes[i].kind, nodes[i].dof) {
                let (sa, sb) = (s(q, a), s(q, b));
                let lo = s(q, i - 1) + frac * seg[m.first_segment + i - 1].ds_rest;
                let hi = sb - frac * seg[m.first_segment + i].ds_rest;
                let target = (sa + (sb - sa) * share).min(hi).max(lo);
                ws.v_new[c] = (target - state.q[c]) / h;
                q[c] = state.q[c] + h * ws.v_new[c];
            }
        };
        let mut a = 0;
        while a + 1 < nodes.len() {
            // The next node whose material is fixed (the insertion at the latest).
            let b = (a + 1..nodes.len())
                .find(|&i| nodes[i].kind != NodeKind::Sliding)
                .unwrap_or(nodes.len() - 1);
            if b > a + 1 && on(&q_new, a) && on(&q_new, b) {
                // The nodes on the path from a to b, in their share of the path's length.
                let mut total = 0.0;
                let mut prev = a;
                for i in a + 1..=b {
                    if on(&q_new, i) {
                        total += dist(&q_new, prev, i);
                        prev = i;
                    }
                }
                let mut along = 0.0;
                let mut prev = a;
                for i in a + 1..b {
                    if on(&q_new, i) {
                        along += dist(&q_new, prev, i);
                        prev = i;
                        let share = if total > 0.0 { along / total } else { 0.5 };
                        set(&mut q_new, i, a, b, share);
                    }
                }
                // The nodes off the path, between the path's nodes around them.
                let mut p = a;
                while p < b {
                    let Some(r) = (p + 1..=b).find(|&i| on(&q_new, i)) else {
                        break;
                    };
                    if r > p + 1 {
                        let mut run = 0.0;
                        for i in p..r {
                            run += dist(&q_new, i, i + 1);
                        }
                        let mut through = 0.0;
                        for i in p + 1..r {
                            through += dist(&q_new, i - 1, i);
                            let share = if run > 0.0 { through / run } else { 0.5 };
                            set(&mut q_new, i, p, r, share);
                        }
                    }
                    p = r;
                }
            }
            a = b;
        }
    }
    ws.q_new = q_new;
}
