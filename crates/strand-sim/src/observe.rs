//! Observables => read-only quantities of a state: centre of mass, measurement points, strand
//! node positions, corners, energy.

use crate::model::Model;
use crate::state::State;
use crate::step::kinematics::body_point;
use crate::workspace::Workspace;

/// Centre of mass of the bodies (strand masses excluded), m.
pub fn center_of_mass(model: &Model, state: &State) -> [f64; 2] {
    let (mut mx, mut my, mut m) = (0.0, 0.0, 0.0);
    for (b, body) in model.bodies.iter().enumerate() {
        mx += body.mass * state.q[3 * b];
        my += body.mass * state.q[3 * b + 1];
        m += body.mass;
    }
    [mx / m, my / m]
}

/// Centre-of-mass velocity of the bodies (the mean over the last step), m/s.
pub fn center_of_mass_velocity(model: &Model, state: &State) -> [f64; 2] {
    let (mut mx, mut my, mut m) = (0.0, 0.0, 0.0);
    for (b, body) in model.bodies.iter().enumerate() {
        mx += body.mass * state.v[3 * b];
        my += body.mass * state.v[3 * b + 1];
        m += body.mass;
    }
    [mx / m, my / m]
}

/// World position of measurement point `i`, m.
pub fn measure_position(model: &Model, state: &State, i: usize) -> [f64; 2] {
    let ms = &model.measures[i];
    body_point(&state.q, ms.body, ms.point).0
}

/// World position of a local point on body `b`, m.
pub fn point_position(state: &State, b: usize, local: [f64; 2]) -> [f64; 2] {
    body_point(&state.q, b, local).0
}

/// World corners of body `b` (counter-clockwise from local bottom-left), m.
pub fn body_corners(model: &Model, state: &State, b: usize) -> [[f64; 2]; 4] {
    let c = model.bodies[b].corners;
    [0, 1, 2, 3].map(|k| body_point(&state.q, b, c[k]).0)
}

/// World positions of muscle `m`'s nodes, origin to insertion, m.
pub fn node_positions(model: &Model, state: &State, m: usize) -> Vec<[f64; 2]> {
    model.muscles[m]
        .nodes
        .iter()
        .map(|n| match n.kind {
            crate::spec::NodeKind::Free => {
                let c = n.dof.expect("free dof");
                [state.q[c], state.q[c + 1]]
            }
            _ => body_point(&state.q, n.body, n.point).0,
        })
        .collect()
}

/// Path length of muscle `m` (sum of its segments' spatial lengths), m.
pub fn muscle_length(model: &Model, state: &State, m: usize) -> f64 {
    let p = node_positions(model, state, m);
    p.windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

/// Energy split, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// 1/2 v' M v (bodies and strands).
    pub kinetic: f64,
    /// Gravitational potential of the bodies and strand material (zero at y = 0).
    pub gravity: f64,
    /// Elastic energy of the passive force-length curves (exact for strands whose material
    /// coordinates are fixed, i.e. without sliding nodes).
    pub elastic: f64,
}

impl Energy {
    /// Sum of the three parts.
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.elastic
    }
}

/// Integral of the passive curve f_P from 1 to `l` (in units of F_max times L_opt).
fn passive_integral(p: &crate::muscle_law::MuscleParams, l: f64) -> f64 {
    let b = 0.5 * (1.0 + p.fl_max);
    let w = b - 1.0;
    if l <= 1.0 {
        0.0
    } else if l <= b {
        let x = (l - 1.0) / w;
        0.25 * p.fp_max * w * x.powi(4) / 4.0
    } else {
        let x = (l - b) / w;
        0.25 * p.fp_max * w * (0.25 + x + 1.5 * x * x)
    }
}

/// Energy of `state` (uses `ws` as scratch).
pub fn energy(model: &Model, state: &State, ws: &mut Workspace) -> Energy {
    crate::step::kinematics::run(model, &state.q, ws);
    crate::step::strands::run(model, &state.v, ws);
    let zeros = vec![0.0; model.muscles.len()];
    crate::step::forces::run(model, state, &zeros, ws);
    let n = ws.n;
    let mut kinetic = 0.0;
    for i in 0..n {
        for j in 0..n {
            kinetic += 0.5 * state.v[i] * ws.mass[i * n + j] * state.v[j];
        }
    }
    let g = model.gravity;
    let mut gravity = 0.0;
    for (b, body) in model.bodies.iter().enumerate() {
        gravity -= body.mass * (g[0] * state.q[3 * b] + g[1] * state.q[3 * b + 1]);
    }
    let mut elastic = 0.0;
    for (mi, m) in model.muscles.iter().enumerate() {
        let p = &m.params;
        let fibre = state_fibre(state, mi);
        for k in 0..m.nodes.len() - 1 {
            let seg = &ws.segments[m.first_segment + k];
            let xa = ws.node_x[m.first_node + k];
            let xb = ws.node_x[m.first_node + k + 1];
            let mid = [0.5 * (xa[0] + xb[0]), 0.5 * (xa[1] + xb[1])];
            gravity -= m.mass_per_length * seg.ds * (g[0] * mid[0] + g[1] * mid[1]);
            if p.compliant_tendon() {
                // The segment's share ds / L_rest of a tendon at the segment's strain.
                let l = (1.0 + seg.strain) * p.rest_length;
                elastic += seg.ds / p.rest_length * p.tendon_energy(l, fibre);
            } else {
                let l = p.normalized_length(seg.strain);
                // dE = T ds d(eps); d(eps) = (L_opt / L_rest) dl
                elastic += seg.ds * p.max_force * (p.optimal_length / p.rest_length) * passive_integral(p, l);
            }
        }
        if p.compliant_tendon() {
            // The fibre's parallel elastic element, once per muscle.
            elastic += p.max_force * p.optimal_length * passive_integral(p, fibre);
        }
    }
    Energy {
        kinetic,
        gravity,
        elastic,
    }
}

/// The state's fibre length of muscle `m`; 0 (a rigid tendon's) for a state saved before
/// compliant tendons existed, whose `fibre_length` is empty.
fn state_fibre(state: &State, m: usize) -> f64 {
    state.fibre_length.get(m).copied().unwrap_or(0.0)
}

/// Normalised fibre length l~ of muscle `m`: the state's for a compliant tendon; for a rigid
/// tendon the one its path length implies, `(L - L_slack) / L_opt`.
pub fn fibre_length(model: &Model, state: &State, m: usize) -> f64 {
    let mu = &model.muscles[m];
    if mu.params.compliant_tendon() {
        state_fibre(state, m)
    } else {
        (muscle_length(model, state, m) - mu.params.slack_length) / mu.params.optimal_length
    }
}

/// One strand segment's geometry and force at a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentInfo {
    /// Muscle index.
    pub muscle: usize,
    /// Material length ds, m.
    pub material_length: f64,
    /// Spatial length l, m.
    pub length: f64,
    /// Strain l/ds - 1.
    pub strain: f64,
    /// Strain rate, 1/s.
    pub strain_rate: f64,
    /// Hill tension at the state's activation, N.
    pub tension: f64,
}

/// Every segment's geometry and tension at `state` (uses `ws` as scratch).
pub fn segments(model: &Model, state: &State, ws: &mut Workspace) -> Vec<SegmentInfo> {
    crate::step::kinematics::run(model, &state.q, ws);
    crate::step::strands::run(model, &state.v, ws);
    let mut out = Vec::with_capacity(model.n_segments());
    for (mi, m) in model.muscles.iter().enumerate() {
        for k in 0..m.nodes.len() - 1 {
            let s = &ws.segments[m.first_segment + k];
            out.push(SegmentInfo {
                muscle: mi,
                material_length: s.ds,
                length: s.l,
                strain: s.strain,
                strain_rate: s.strain_rate,
                tension: m
                    .params
                    .segment_tension(
                        s.strain,
                        s.strain_rate,
                        state.activation[mi],
                        state_fibre(state, mi),
                    )
                    .force,
            });
        }
    }
    out
}

/// The muscles' generalised force Q = -sum_k T_k ds_k (d eps_k / dq) at `state` and its
/// activations (gravity excluded), one entry per coordinate.
pub fn muscle_generalized_force(model: &Model, state: &State, ws: &mut Workspace) -> Vec<f64> {
    crate::step::kinematics::run(model, &state.q, ws);
    crate::step::strands::run(model, &state.v, ws);
    let mut q = vec![0.0; model.n_dof()];
    for (mi, m) in model.muscles.iter().enumerate() {
        for k in 0..m.nodes.len() - 1 {
            let s = &ws.segments[m.first_segment + k];
            let t = m
                .params
                .segment_tension(
                    s.strain,
                    s.strain_rate,
                    state.activation[mi],
                    state_fibre(state, mi),
                )
                .force;
            s.g.axpy_into(-t * s.ds, &mut q);
        }
    }
    q
}

/// Moment arm (m) of muscle `m` about joint `j` at `state`: minus the derivative of the path
/// length with respect to the joint angle, rotating the child side of the joint.
///
/// Computed by central differences of the muscle path length over a small rotation of the
/// joint's child body about the joint anchor, with every body on the child side moved along.
pub fn moment_arm(model: &Model, state: &State, m: usize, j: usize) -> f64 {
    let joint = &model.joints[j];
    // Bodies on the child side: reachable from the child without crossing joint j.
    let nb = model.bodies.len();
    let mut side = vec![false; nb];
    side[joint.child] = true;
    let mut changed = true;
    while changed {
        changed = false;
        for (k, o) in model.joints.iter().enumerate() {
            if k == j {
                continue;
            }
            for (a, b) in [(o.parent, o.child), (o.child, o.parent)] {
                if side[a] && !side[b] && b != joint.parent {
                    side[b] = true;
                    changed = true;
                }
            }
        }
    }
    let pivot = body_point(&state.q, joint.child, joint.child_anchor).0;
    let rotated = |d: f64| {
        let mut s = state.clone();
        let (sn, cs) = d.sin_cos();
        for b in 0..nb {
            if side[b] {
                let (x, y) = (s.q[3 * b] - pivot[0], s.q[3 * b + 1] - pivot[1]);
                s.q[3 * b] = pivot[0] + cs * x - sn * y;
                s.q[3 * b + 1] = pivot[1] + sn * x + cs * y;
                s.q[3 * b + 2] += d;
            }
        }
        muscle_length(model, &s, m)
    };
    let d = 1e-6;
    -(rotated(d) - rotated(-d)) / (2.0 * d)
}
