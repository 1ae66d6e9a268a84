//! Observables => read-only quantities of a state: centre of mass, measurement points, strand
//! node positions, corners, energy.

use crate::geometry::{body_point, body_point_sc};
use crate::model::Model;
use crate::state::State;
use crate::workspace::Workspace;

/// `f` with every body's `(sin, cos)` at `q`: one `sin_cos` per body, not per strand node; on
/// the stack for up to 16 bodies.
fn with_rotations<R>(model: &Model, q: &[f64], f: impl FnOnce(&[(f64, f64)]) -> R) -> R {
    let nb = model.bodies.len();
    let mut small = [(0.0, 1.0); 16];
    let mut large = Vec::new();
    let rot: &mut [(f64, f64)] = if nb <= small.len() {
        &mut small[..nb]
    } else {
        large.resize(nb, (0.0, 1.0));
        &mut large
    };
    crate::geometry::rotations(q, rot);
    f(rot)
}

/// Visit every strand segment's material at `q` (body rotations `rot`):
/// `f(muscle, mass_per_length, ds, x_j, x_k)` with the end nodes' world positions.
fn segments_with(
    model: &Model,
    q: &[f64],
    rot: &[(f64, f64)],
    mut f: impl FnMut(usize, f64, f64, [f64; 2], [f64; 2]),
) {
    let node_x = |n: &crate::model::Node| -> [f64; 2] {
        match n.kind {
            crate::spec::NodeKind::Free => {
                let c = n.dof.unwrap_or(0);
                [q[c], q[c + 1]]
            }
            _ => crate::geometry::body_point_sc(q, rot[n.body], n.body, n.point).0,
        }
    };
    let node_s = |n: &crate::model::Node| -> f64 {
        match (n.kind, n.dof) {
            (crate::spec::NodeKind::Sliding, Some(c)) => q[c],
            _ => n.s0,
        }
    };
    for (mi, m) in model.muscles.iter().enumerate() {
        if m.mass_per_length <= 0.0 {
            continue;
        }
        let mut prev = (node_x(&m.nodes[0]), node_s(&m.nodes[0]));
        for n in &m.nodes[1..] {
            let cur = (node_x(n), node_s(n));
            f(mi, m.mass_per_length, cur.1 - prev.1, prev.0, cur.0);
            prev = cur;
        }
    }
}

/// Centre of mass of the whole model, bodies and strand material, m.
///
/// A segment's material (mass `mu ds`) lies on the straight line between its end nodes with
/// uniform density, so it counts at the segment's midpoint. The solver's mass floor on strand
/// coordinates (`solver.strand_mass_floor`) is numerical and not counted.
pub fn center_of_mass(model: &Model, state: &State) -> [f64; 2] {
    with_rotations(model, &state.q, |rot| {
        Frame::with_rotations(model, state, rot).center_of_mass()
    })
}

/// Centre-of-mass velocity of the whole model (the mean over the last step), m/s: the linear
/// momentum of bodies and strand material (`M v` along a rigid translation) over the total
/// mass.
pub fn center_of_mass_velocity(model: &Model, state: &State) -> [f64; 2] {
    with_rotations(model, &state.q, |rot| {
        Frame::with_rotations(model, state, rot).center_of_mass_velocity()
    })
}

/// The observables of one state that need its bodies' rotations, with the rotations computed
/// once for all of them, or taken from the workspace that stepped to the state (which has them
/// for the configuration it committed): what a rollout reads after every step. The values are
/// bit for bit those of the free functions ([`center_of_mass`], [`measure_position`], ...).
///
/// ```
/// use strand_sim::{observe, step, Model, Workspace};
/// let model = Model::from_json_str(r#"{ "name": "ball", "bodies": [
///     { "name": "box", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 1], "angle": 0.3 } ] }"#).unwrap();
/// let mut state = model.initial_state();
/// let mut ws = Workspace::new(&model);
/// step(&model, &mut state, &mut ws, &[]).unwrap();
/// let frame = observe::Frame::new(&model, &state, &mut ws);
/// assert_eq!(frame.center_of_mass(), observe::center_of_mass(&model, &state));
/// assert_eq!(frame.body_corners(0), observe::body_corners(&model, &state, 0));
/// ```
pub struct Frame<'a> {
    model: &'a Model,
    state: &'a State,
    rot: &'a [(f64, f64)],
}

impl<'a> Frame<'a> {
    /// The observables of `state`, with the rotations of `ws` (refreshed where the state's
    /// angles differ from the configuration `ws` last saw: after [`crate::step()`] on this state,
    /// none do). `ws` is a workspace of `model` (`Workspace::new(model)`), as for
    /// [`crate::step()`]; which state it stepped last does not matter.
    pub fn new(model: &'a Model, state: &'a State, ws: &'a mut Workspace) -> Self {
        let rot = ws.rot.update(&state.q);
        Self::with_rotations(model, state, rot)
    }

    fn with_rotations(model: &'a Model, state: &'a State, rot: &'a [(f64, f64)]) -> Self {
        debug_assert_eq!(rot.len(), model.bodies.len());
        Self { model, state, rot }
    }

    /// [`center_of_mass`].
    pub fn center_of_mass(&self) -> [f64; 2] {
        let (model, q) = (self.model, &self.state.q);
        let (mut mx, mut my, mut m) = (0.0, 0.0, 0.0);
        for (b, body) in model.bodies.iter().enumerate() {
            mx += body.mass * q[3 * b];
            my += body.mass * q[3 * b + 1];
            m += body.mass;
        }
        segments_with(model, q, self.rot, |_, mu, ds, xa, xb| {
            let w = 0.5 * mu * ds;
            mx += w * (xa[0] + xb[0]);
            my += w * (xa[1] + xb[1]);
            m += mu * ds;
        });
        [mx / m, my / m]
    }

    /// [`center_of_mass_velocity`].
    pub fn center_of_mass_velocity(&self) -> [f64; 2] {
        let (p, m) = linear_momentum_with(self.model, &self.state.q, &self.state.v, self.rot);
        [p[0] / m, p[1] / m]
    }

    /// [`point_position`]: local point `local` of body `b`.
    pub fn point_position(&self, b: usize, local: [f64; 2]) -> [f64; 2] {
        body_point_sc(&self.state.q, self.rot[b], b, local).0
    }

    /// [`measure_position`].
    pub fn measure_position(&self, i: usize) -> [f64; 2] {
        let ms = &self.model.measures[i];
        self.point_position(ms.body, ms.point)
    }

    /// [`body_corners`].
    pub fn body_corners(&self, b: usize) -> [[f64; 2]; 4] {
        let c = self.model.bodies[b].corners;
        [0, 1, 2, 3].map(|k| self.point_position(b, c[k]))
    }
}

/// Linear momentum (kg m/s) of bodies and strand material at configuration `q` and velocity
/// `v`, and the total mass (kg). A segment's material moves with the velocity
/// `u = xdot - x' sdot` interpolated linearly between its ends, so its momentum is
/// `mu ds (u_j + u_k) / 2`.
fn linear_momentum_with(model: &Model, q: &[f64], v: &[f64], rot: &[(f64, f64)]) -> ([f64; 2], f64) {
    let (mut px, mut py, mut m) = (0.0, 0.0, 0.0);
    for (b, body) in model.bodies.iter().enumerate() {
        px += body.mass * v[3 * b];
        py += body.mass * v[3 * b + 1];
        m += body.mass;
    }
    for mu in &model.muscles {
        if mu.mass_per_length <= 0.0 {
            continue;
        }
        let node = |n: &crate::model::Node| -> ([f64; 2], [f64; 2], f64, f64) {
            // (position, velocity, s, sdot)
            match n.kind {
                crate::spec::NodeKind::Free => {
                    let c = n.dof.unwrap_or(0);
                    ([q[c], q[c + 1]], [v[c], v[c + 1]], n.s0, 0.0)
                }
                kind => {
                    let b = n.body;
                    let (x, d) = crate::geometry::body_point_sc(q, rot[b], b, n.point);
                    let w = v[3 * b + 2];
                    let xd = [v[3 * b] - w * d[1], v[3 * b + 1] + w * d[0]];
                    match (kind, n.dof) {
                        (crate::spec::NodeKind::Sliding, Some(c)) => (x, xd, q[c], v[c]),
                        _ => (x, xd, n.s0, 0.0),
                    }
                }
            }
        };
        let mut prev = node(&mu.nodes[0]);
        for n in &mu.nodes[1..] {
            let cur = node(n);
            let ds = cur.2 - prev.2;
            let xp = [(cur.0[0] - prev.0[0]) / ds, (cur.0[1] - prev.0[1]) / ds];
            let uj = [prev.1[0] - xp[0] * prev.3, prev.1[1] - xp[1] * prev.3];
            let uk = [cur.1[0] - xp[0] * cur.3, cur.1[1] - xp[1] * cur.3];
            let w = 0.5 * mu.mass_per_length * ds;
            px += w * (uj[0] + uk[0]);
            py += w * (uj[1] + uk[1]);
            m += mu.mass_per_length * ds;
            prev = cur;
        }
    }
    ([px, py], m)
}

/// Total mass of the model, bodies plus strands, kg (the solver's numerical mass floor on
/// strand coordinates excluded).
pub fn total_mass(model: &Model) -> f64 {
    model.total_body_mass()
        + model
            .muscles
            .iter()
            .map(|m| m.mass_per_length * m.params.rest_length)
            .sum::<f64>()
}

/// Momentum of the whole model, bodies and strands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumInfo {
    /// Linear momentum, kg m/s.
    pub linear: [f64; 2],
    /// Angular momentum about the centre of mass, kg m^2/s (counter-clockwise positive).
    pub angular: f64,
}

/// The integrator's momentum of `state`: the generalised momentum the last step carried
/// ([`State::momentum`], `M(q_{n-1}) v_n`; `M(q_n) v_n` for a state without one), taken along a
/// rigid translation (linear) and a rigid rotation about the centre of mass (angular). This is
/// what the step conserves: linear momentum to round-off in free flight, angular momentum to
/// O(h) (docs/PHYSICS.md, "What the integrator conserves"). Uses `ws` as scratch.
pub fn momentum(model: &Model, state: &State, ws: &mut Workspace) -> MomentumInfo {
    let n = model.n_dof();
    let p: Vec<f64> = if state.momentum.applies_to(&state.v) {
        state.momentum.p.clone()
    } else {
        crate::step::kinematics::update(model, &state.q, ws);
        crate::step::strands::measure(model, &state.v, ws);
        let zeros = vec![0.0; model.muscles.len()];
        crate::step::forces::assemble(model, state, &zeros, model.timestep, ws);
        ws.mass
            .chunks_exact(n)
            .map(|row| crate::dense::dot(row, &state.v))
            .collect()
    };
    // Generators of a translation and of a rotation about the centre of mass, at q.
    let c = center_of_mass(model, state);
    let mut linear = [0.0, 0.0];
    let mut angular = 0.0;
    // A point coordinate pair (x, y) at column `col`: translation and rotation generators.
    let mut point = |col: usize, x: f64, y: f64, angular: &mut f64| {
        linear[0] += p[col];
        linear[1] += p[col + 1];
        *angular += -(y - c[1]) * p[col] + (x - c[0]) * p[col + 1];
    };
    for b in 0..model.bodies.len() {
        point(3 * b, state.q[3 * b], state.q[3 * b + 1], &mut angular);
        angular += p[3 * b + 2];
    }
    for m in &model.muscles {
        for node in &m.nodes {
            if let (crate::spec::NodeKind::Free, Some(col)) = (node.kind, node.dof) {
                point(col, state.q[col], state.q[col + 1], &mut angular);
            }
        }
    }
    MomentumInfo { linear, angular }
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
            _ => body_point(&state.q, n.body, n.point_at(&state.q, &model.joints)).0,
        })
        .collect()
}

/// Is each of muscle `m`'s nodes on its path at `state` (a conditional node may be off it)?
pub fn nodes_on_path(model: &Model, state: &State, m: usize) -> Vec<bool> {
    model.muscles[m]
        .nodes
        .iter()
        .map(|n| n.active(&state.q, &model.joints))
        .collect()
}

/// Path length of muscle `m` (sum of its segments' spatial lengths through the nodes on its
/// path, with the nodes' constant z), m.
pub fn muscle_length(model: &Model, state: &State, m: usize) -> f64 {
    let nodes = &model.muscles[m].nodes;
    let mut p: Vec<([f64; 2], f64)> = node_positions(model, state, m)
        .into_iter()
        .zip(nodes.iter().map(|n| n.z))
        .collect();
    if model.muscles[m].varying_path {
        let on = nodes_on_path(model, state, m);
        let mut k = 0;
        p.retain(|_| {
            k += 1;
            on[k - 1]
        });
    }
    p.windows(2)
        .map(|w| {
            let ((a, za), (b, zb)) = (w[0], w[1]);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (zb - za).powi(2)).sqrt()
        })
        .sum()
}

/// Energy split, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// 1/2 v' M v (bodies and strands).
    pub kinetic: f64,
    /// Gravitational potential of the bodies and strand material (zero at y = 0).
    pub gravity: f64,
    /// Elastic energy of the strands, `sum ds W(eps)` over segments (passive fibres; a compliant
    /// tendon's tendon and parallel element): the potential of the step's elastic forces,
    /// sliding nodes included.
    pub elastic: f64,
}

impl Energy {
    /// Sum of the three parts.
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.elastic
    }
}

/// Energy of `state` (uses `ws` as scratch).
pub fn energy(model: &Model, state: &State, ws: &mut Workspace) -> Energy {
    crate::step::kinematics::update(model, &state.q, ws);
    crate::step::strands::measure(model, &state.v, ws);
    let zeros = vec![0.0; model.muscles.len()];
    crate::step::forces::assemble(model, state, &zeros, model.timestep, ws);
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
            if seg.off {
                continue;
            }
            let xa = ws.node_x[m.first_node + k];
            let xb = ws.node_x[m.first_node + k + 1];
            let mid = [0.5 * (xa[0] + xb[0]), 0.5 * (xa[1] + xb[1])];
            gravity -= m.mass_per_length * seg.ds * (g[0] * mid[0] + g[1] * mid[1]);
            // ds W(eps): the energy whose gradient the step's elastic forces are.
            elastic += seg.ds * p.elastic_energy_density(seg.strain, fibre);
        }
        if p.compliant_tendon() {
            // The fibre's parallel elastic element, once per muscle.
            elastic += p.max_force * p.optimal_length * p.passive_integral(fibre);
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
/// tendon the one its path length implies, `(L - L_slack) / L_opt` (with pennation the fibre
/// whose length along the tendon that is).
pub fn fibre_length(model: &Model, state: &State, m: usize) -> f64 {
    let mu = &model.muscles[m];
    if mu.params.compliant_tendon() {
        state_fibre(state, m)
    } else if mu.params.pennation != 0.0 {
        mu.params
            .pennate(muscle_length(model, state, m) - mu.params.slack_length)
            .fibre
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
    crate::step::kinematics::update(model, &state.q, ws);
    crate::step::strands::measure(model, &state.v, ws);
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
                tension: if s.off {
                    0.0
                } else {
                    m.params
                        .segment_tension(
                            s.strain,
                            s.strain_rate,
                            state.activation[mi],
                            state_fibre(state, mi),
                        )
                        .force
                },
            });
        }
    }
    out
}

/// The muscles' generalised force at `state` and its activations (gravity excluded), one entry
/// per coordinate: `Q = -sum_k T_k ds_k (d eps_k / dq)`, plus on a sliding node's coordinate
/// `-W(eps_k) d(ds_k)/dq` of the elastic energy (the step's force).
pub fn muscle_generalized_force(model: &Model, state: &State, ws: &mut Workspace) -> Vec<f64> {
    crate::step::kinematics::update(model, &state.q, ws);
    crate::step::strands::measure(model, &state.v, ws);
    let mut q = vec![0.0; model.n_dof()];
    for (mi, m) in model.muscles.iter().enumerate() {
        for k in 0..m.nodes.len() - 1 {
            let s = &ws.segments[m.first_segment + k];
            if s.off {
                continue;
            }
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
            if model.layout.segments[m.first_segment + k].variable_ds || m.varying_path {
                let end = if m.varying_path {
                    s.end
                } else {
                    m.first_node + k + 1
                };
                let (ja, jb) = (&ws.node_jac[m.first_node + k], &ws.node_jac[end]);
                let e = m.params.elastic_energy_density(s.strain, state_fibre(state, mi));
                crate::step::forces::sliding_elastic_force(e, ja, jb, &mut q);
            }
        }
    }
    q
}

/// The bodies on the child side of joint `j`: reachable from its child without crossing it.
fn child_side(model: &Model, j: usize) -> Vec<bool> {
    let joint = &model.joints[j];
    let mut side = vec![false; model.bodies.len()];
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
    side
}

/// Moment arm (m) of muscle `m` about joint `j` at `state`: minus the derivative of the path
/// length with respect to the joint angle, rotating the child side of the joint.
///
/// Computed by central differences of the muscle path length over a small rotation of the
/// joint's child body about the joint anchor, with every body on the child side moved along
/// (and, for a translating hinge, moved with its anchor's translation).
pub fn moment_arm(model: &Model, state: &State, m: usize, j: usize) -> f64 {
    let joint = &model.joints[j];
    let side = child_side(model, j);
    let pivot = body_point(&state.q, joint.child, joint.child_anchor).0;
    let theta = joint.angle(&state.q);
    let parent_angle = state.q[3 * joint.parent + 2];
    let rotated = |d: f64| {
        let mut s = state.clone();
        let (sn, cs) = d.sin_cos();
        // The anchor's move in the world (none for a plain hinge).
        let shift = joint.translation.as_ref().map_or([0.0, 0.0], |t| {
            let (a, _, _) = t.eval(theta);
            let (b, _, _) = t.eval(theta + d);
            crate::geometry::rotate_sc(parent_angle.sin_cos(), [b[0] - a[0], b[1] - a[1]])
        });
        for (b, _) in side.iter().enumerate().filter(|(_, on)| **on) {
            let (x, y) = (s.q[3 * b] - pivot[0], s.q[3 * b + 1] - pivot[1]);
            s.q[3 * b] = pivot[0] + cs * x - sn * y + shift[0];
            s.q[3 * b + 1] = pivot[1] + sn * x + cs * y + shift[1];
            s.q[3 * b + 2] += d;
        }
        muscle_length(model, &s, m)
    };
    let d = 1e-6;
    -(rotated(d) - rotated(-d)) / (2.0 * d)
}

/// The muscles' net moment about every joint at `state` and its activations, N m, in the
/// order of the model's joints: the virtual work of the muscles' generalised force
/// ([`muscle_generalized_force`], the step's own) over a unit rotation of the joint's child
/// side about the joint's anchor. Positive: the moment turns the child counter-clockwise
/// relative to the parent (it increases the joint angle, as a positive
/// [`moment_arm`] times a tension does). Uses `ws` as scratch.
///
/// ```
/// use strand_sim::{observe, Model, Workspace};
/// // The ostrich's tendons are rigid: its tensions follow the activation at once.
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ostrich.json");
/// let model = Model::from_file(path).unwrap();
/// let mut state = model.initial_state();
/// let mut ws = Workspace::new(&model);
/// let relaxed = observe::joint_muscle_moments(&model, &state, &mut ws);
/// assert_eq!(relaxed.len(), model.joints.len());
/// state.activation.iter_mut().for_each(|a| *a = 1.0);
/// let active = observe::joint_muscle_moments(&model, &state, &mut ws);
/// assert!(active.iter().zip(&relaxed).any(|(a, r)| (a - r).abs() > 10.0));
/// ```
pub fn joint_muscle_moments(model: &Model, state: &State, ws: &mut Workspace) -> Vec<f64> {
    let gq = muscle_generalized_force(model, state, ws);
    (0..model.joints.len())
        .map(|j| {
            let joint = &model.joints[j];
            let pivot = body_point(&state.q, joint.child, joint.child_anchor).0;
            // A translating hinge's child side also moves with its anchor, R_p g'(theta).
            let e = joint.translation.as_ref().map_or([0.0, 0.0], |t| {
                let (_, slope, _) = t.eval(joint.angle(&state.q));
                crate::geometry::rotate_sc(state.q[3 * joint.parent + 2].sin_cos(), slope)
            });
            child_side(model, j)
                .iter()
                .enumerate()
                .filter(|(_, on)| **on)
                .map(|(b, _)| {
                    let (x, y) = (state.q[3 * b] - pivot[0], state.q[3 * b + 1] - pivot[1]);
                    let turn = -y * gq[3 * b] + x * gq[3 * b + 1] + gq[3 * b + 2];
                    if joint.translation.is_some() {
                        turn + e[0] * gq[3 * b] + e[1] * gq[3 * b + 1]
                    } else {
                        turn
                    }
                })
                .sum()
        })
        .collect()
}
