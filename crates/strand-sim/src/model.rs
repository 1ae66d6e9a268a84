//! The validated, immutable [`Model`]: bodies, joints, ground, muscles, measures, solver
//! settings, and what the step needs of them computed once (`Layout`: row counts, segment
//! flags, the constant parts of the mass matrix and the force). Built by the loader
//! (`crate::loader`: [`Model::from_json_str`], [`Model::from_file`], [`Model::from_spec`]);
//! its initial state and warnings are in `crate::initial`.
//!
//! Generalised coordinates `q` (and velocities `v`) are laid out as
//! `[x, y, theta] per body | s per sliding node | (x, y) per free node`.

use crate::functions::Function;
use crate::muscle_law::MuscleParams;
use crate::spec::{ModelSpec, NodeKind, SolverSpec};

/// A validated rigid cuboid.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of mass, kg m^2.
    pub inertia: f64,
    /// `[length, thickness]`, m.
    pub size: [f64; 2],
    /// Corners in the local frame (counter-clockwise from bottom-left), m.
    pub corners: [[f64; 2]; 4],
    /// Welded to the world at this pose, if fixed.
    pub fixed: Option<[f64; 3]>,
}

/// A validated hinge joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Parent body index.
    pub parent: usize,
    /// Child body index.
    pub child: usize,
    /// Anchor in the parent frame, m.
    pub parent_anchor: [f64; 2],
    /// Anchor in the child frame, m.
    pub child_anchor: [f64; 2],
    /// Limits on `theta_child - theta_parent`, rad.
    pub limits: Option<[f64; 2]>,
    /// The parent anchor's move with the joint angle, if it moves.
    pub translation: Option<Translation>,
}

impl Joint {
    /// The joint angle `theta_child - theta_parent` at configuration `q`, rad.
    #[inline]
    pub fn angle(&self, q: &[f64]) -> f64 {
        q[3 * self.child + 2] - q[3 * self.parent + 2]
    }

    /// The parent anchor (parent frame, m) at joint angle `theta`.
    #[inline]
    pub fn parent_anchor_at(&self, theta: f64) -> [f64; 2] {
        match &self.translation {
            None => self.parent_anchor,
            Some(t) => {
                let (p, _, _) = t.eval(theta);
                [self.parent_anchor[0] + p[0], self.parent_anchor[1] + p[1]]
            }
        }
    }
}

/// A point's move in its body's frame with a joint angle: `R(frame) [x(theta), y(theta)]`
/// (from `spec::TranslationSpec` or `spec::MovingSpec`).
#[derive(Debug, Clone, PartialEq)]
pub struct Translation {
    /// `(sin, cos)` of the frame angle.
    pub frame: (f64, f64),
    /// Along the frame's first axis.
    pub x: Function,
    /// Along its second axis.
    pub y: Function,
}

impl Translation {
    /// The move, its first and its second derivative in theta, in the body's frame.
    #[inline]
    pub fn eval(&self, theta: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let (x, dx, ddx) = self.x.eval(theta);
        let (y, dy, ddy) = self.y.eval(theta);
        let r = |a: f64, b: f64| crate::geometry::rotate_sc(self.frame, [a, b]);
        (r(x, y), r(dx, dy), r(ddx, ddy))
    }
}

/// A strand node's move with a joint angle (`spec::MovingSpec`).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeMotion {
    /// The joint index.
    pub joint: usize,
    /// The other body of the joint (its parent if the node is on its child, and conversely):
    /// the node's velocity gains a column on its angle.
    pub other: usize,
    /// +1 if the node's body is the joint's child, -1 if its parent (d theta = sign (omega_body
    /// - omega_other)).
    pub sign: f64,
    /// The move.
    pub translation: Translation,
}

/// When a node is on its strand's path (`spec::ConditionalSpec`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeCondition {
    /// The joint index.
    pub joint: usize,
    /// On the path while the joint angle lies in `[range[0], range[1]]`.
    pub range: [f64; 2],
}

/// The ground: friction joint and contact corners.
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    /// Body carrying the friction point.
    pub body: usize,
    /// Friction point in that body's frame, m.
    pub point: [f64; 2],
    /// `(body, local corner)` pairs that are unilateral contacts (the friction point excluded
    /// when it coincides with a corner: its own unilateral row covers it).
    pub contacts: Vec<(usize, [f64; 2])>,
    /// More friction bodies (`GroundSpec::more_friction_bodies`): each pinned at one of its
    /// bearing contact corners ([`crate::ContactState::more_pins`]).
    pub more: Vec<usize>,
    /// A compliant ground (`GroundSpec::hunt_crossley`): then `contacts` and the friction
    /// joint are no constraints (they still describe the feet for measurements).
    pub compliant: Option<HuntCrossley>,
}

/// A validated `HuntCrossleySpec`: OpenSim's Hunt-Crossley contact of spheres on the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct HuntCrossley {
    /// OpenSim's `stiffness`, as in the model file.
    pub stiffness: f64,
    /// Simbody's combined Hertz stiffness `k = stiffness^{2/3} / 2` (the spheres' and the
    /// ground's alike, in series).
    pub k: f64,
    /// Dissipation c, s/m.
    pub dissipation: f64,
    /// Static, dynamic and viscous friction (u_s, u_d, u_v).
    pub friction: [f64; 3],
    /// Transition velocity, m/s.
    pub transition_velocity: f64,
    /// The spheres: `(body, centre in the body frame, radius)`.
    pub spheres: Vec<(usize, [f64; 2], f64)>,
    /// Their names.
    pub names: Vec<String>,
}

impl HuntCrossley {
    /// The static Hertz force of a sphere of `radius` sunk `depth` into the ground (0 when not
    /// positive), N: `4/3 k d sqrt(R k d)`.
    ///
    /// ```
    /// use strand_sim::model::HuntCrossley;
    /// let c = HuntCrossley::new(2e6, 1.0, [0.9, 0.8, 0.6], 0.1, vec![], vec![]);
    /// // Human0914's spheres (R 4 cm, stiffness 2e6) carry 188.6 N at a depth of 1 cm.
    /// assert!((c.hertz(0.01, 0.04) - 188.6).abs() < 0.5, "{}", c.hertz(0.01, 0.04));
    /// assert_eq!(c.hertz(-0.001, 0.04), 0.0);
    /// ```
    pub fn hertz(&self, depth: f64, radius: f64) -> f64 {
        if !(depth > 0.0) {
            return 0.0;
        }
        4.0 / 3.0 * self.k * depth * (radius * self.k * depth).sqrt()
    }

    /// The contact from OpenSim's parameters (`stiffness` as in the `.osim` file).
    pub fn new(
        stiffness: f64,
        dissipation: f64,
        friction: [f64; 3],
        transition_velocity: f64,
        spheres: Vec<(usize, [f64; 2], f64)>,
        names: Vec<String>,
    ) -> Self {
        HuntCrossley {
            stiffness,
            k: 0.5 * stiffness.powf(2.0 / 3.0),
            dissipation,
            friction,
            transition_velocity,
            spheres,
            names,
        }
    }

    /// The friction coefficient at slip speed `s` (m/s): the force per newton of normal force
    /// (Simbody's law: the Stribeck peak `u_s` at `v_t`, `u_d` beyond, plus `u_v s`).
    pub fn friction_coefficient(&self, s: f64) -> f64 {
        let [us, ud, uv] = self.friction;
        let r = s / self.transition_velocity;
        r.min(1.0) * (ud + 2.0 * (us - ud) / (1.0 + r * r)) + uv * s
    }

    /// The slope of [`Self::friction_coefficient`] at rest (`s` = 0), per m/s:
    /// `(2 u_s - u_d) / v_t + u_v`, the limit of its secant `mu(s) / s`.
    ///
    /// ```
    /// use strand_sim::model::HuntCrossley;
    /// let c = HuntCrossley::new(2e6, 1.0, [0.9, 0.8, 0.6], 0.1, vec![], vec![]);
    /// let secant = c.friction_coefficient(1e-9) / 1e-9;
    /// assert!((c.friction_slope_at_rest() - secant).abs() < 1e-6 * secant);
    /// ```
    pub fn friction_slope_at_rest(&self) -> f64 {
        let [us, ud, uv] = self.friction;
        (ud + 2.0 * (us - ud)) / self.transition_velocity + uv
    }
}

impl Ground {
    /// Whether the ground is rigid (contact corners and the friction joint are constraints),
    /// not compliant ([`Ground::compliant`]).
    pub fn rigid(&self) -> bool {
        self.compliant.is_none()
    }

    /// The local point on `body` that the friction joint holds for `pin_point` (see
    /// [`crate::ContactState::pin_point`]).
    pub fn pinned_point(&self, pin_point: Option<usize>) -> [f64; 2] {
        match pin_point {
            Some(i) => self.contacts[i].1,
            None => self.point,
        }
    }
}

/// A validated strand node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Body the node is on (for a free node: the body it started on).
    pub body: usize,
    /// Local point, m.
    pub point: [f64; 2],
    /// Constant distance out of the plane, m ([`crate::spec::NodeSpec::z`]; 0 but on massless
    /// strands).
    pub z: f64,
    /// Kind.
    pub kind: NodeKind,
    /// Initial material coordinate, m.
    pub s0: f64,
    /// Column of `s` (sliding) or of `x` (free, `x` then `y`) in `q`; `None` for attached.
    pub dof: Option<usize>,
    /// Its move on the body with a joint angle, if it moves.
    pub moving: Option<NodeMotion>,
    /// When it is on the path, if not always.
    pub conditional: Option<NodeCondition>,
}

impl Node {
    /// The node's local point on its body at configuration `q`.
    #[inline]
    pub fn point_at(&self, q: &[f64], joints: &[Joint]) -> [f64; 2] {
        match &self.moving {
            None => self.point,
            Some(m) => {
                let (p, _, _) = m.translation.eval(joints[m.joint].angle(q));
                [self.point[0] + p[0], self.point[1] + p[1]]
            }
        }
    }

    /// Is the node on its strand's path at configuration `q`?
    #[inline]
    pub fn active(&self, q: &[f64], joints: &[Joint]) -> bool {
        match &self.conditional {
            None => true,
            Some(c) => {
                let a = joints[c.joint].angle(q);
                a >= c.range[0] && a <= c.range[1]
            }
        }
    }
}

/// A validated strand muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Name.
    pub name: String,
    /// Hill law parameters (including the strand's rest length).
    pub params: MuscleParams,
    /// Mass per unit rest length, kg/m.
    pub mass_per_length: f64,
    /// Upper strain limit per segment.
    pub strain_max: f64,
    /// Fraction of a segment's rest material length below which it may not shrink.
    pub min_segment_fraction: f64,
    /// First-order activation dynamics on?
    pub activation_dynamics: bool,
    /// Initial activation.
    pub initial_activation: f64,
    /// Nodes, origin to insertion.
    pub nodes: Vec<Node>,
    /// Index of this muscle's first segment in the model-wide segment list.
    pub first_segment: usize,
    /// Index of this muscle's first node in the model-wide node list.
    pub first_node: usize,
    /// Does a node move on its body or leave the path (a `moving` or `conditional` node)?
    /// Such a strand's segments are measured by the general path of `step::strands`.
    pub varying_path: bool,
}

/// A named measurement point.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// Name.
    pub name: String,
    /// Body index.
    pub body: usize,
    /// Local point, m.
    pub point: [f64; 2],
}

/// An immutable, validated model. Share it as `Arc<Model>`; all mutable data lives in
/// [`crate::State`] and [`crate::Workspace`].
///
/// ```
/// let json = r#"{ "name": "box", "bodies": [
///     { "name": "box", "mass": 1.0, "inertia": 0.1, "size": [0.2, 0.1], "position": [0, 1] } ] }"#;
/// let model = strand_sim::Model::from_json_str(json).unwrap();
/// assert_eq!(model.n_dof(), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The file this model was built from (for run records).
    pub spec: ModelSpec,
    /// Gravity, m/s^2.
    pub gravity: [f64; 2],
    /// Time step, s.
    pub timestep: f64,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Joints.
    pub joints: Vec<Joint>,
    /// Ground, if any.
    pub ground: Option<Ground>,
    /// Muscles.
    pub muscles: Vec<Muscle>,
    /// Measurement points.
    pub measures: Vec<Measure>,
    /// Solver settings.
    pub solver: SolverSpec,
    pub(crate) n_dof: usize,
    pub(crate) n_segments: usize,
    pub(crate) n_nodes: usize,
    pub(crate) q0: Vec<f64>,
    pub(crate) v0: Vec<f64>,
    pub(crate) layout: Layout,
}

/// Initial passive force of a relaxed muscle, as a multiple of its `max_force`, above which
/// [`Model::warnings`] warns: 1.5 (a real relaxed muscle in its starting pose carries a small
/// fraction of its peak force; this much makes the muscle act without being excited).
pub const PASSIVE_WARNING_MULTIPLE: f64 = 1.5;

/// Something in a valid model that is probably a mistake: the model loads and runs, but not
/// as its author likely meant.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelWarning {
    /// Where, as a JSON path: `muscles[0] "calf"`.
    pub location: String,
    /// What is suspicious.
    pub problem: String,
    /// What would fix it.
    pub fix: String,
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}; {}", self.location, self.problem, self.fix)
    }
}

/// Largest magnitude of an initial coordinate (body position, strand node), m: far beyond any
/// real model, small enough that squares and sums of coordinates stay finite.
pub const MAX_COORDINATE: f64 = 1e6;

/// Largest body length (either side of a body's `size`) and muscle length (`optimal_length`,
/// `slack_length`) the loader accepts, m: 10 m, beyond any animal's segment or muscle (a
/// giraffe's neck is about 2 m). A model written in millimetres goes far past it.
pub const MAX_ANIMAL_LENGTH: f64 = 10.0;

/// Plausible range of a body's density, kg/m^3, the loader's check that masses and lengths are
/// in kg and m: the planar box `size = [l, t]` has an unknown depth, so the density is judged
/// from the widest (depth `max(l, t)`: the density's lowest estimate, which must not exceed the
/// upper bound) and the narrowest (depth `min(l, t)`: its highest estimate, which must not fall
/// below the lower bound) depth. Tissue is about 1000 kg/m^3; the bounds are lighter than air
/// (1) and twice the densest metal (50 000). Masses in grams make a body about 1000 times too
/// dense; lengths in millimetres about 10^9 times too light.
pub const ANIMAL_DENSITY_RANGE: [f64; 2] = [1.0, 5.0e4];

/// Largest model file [`Model::from_file`] reads, bytes (64 MiB).
pub const MAX_MODEL_FILE_BYTES: u64 = 64 << 20;

impl Model {
    /// Number of generalised coordinates.
    pub fn n_dof(&self) -> usize {
        self.n_dof
    }

    /// Number of strand segments over all muscles.
    pub fn n_segments(&self) -> usize {
        self.n_segments
    }

    /// Number of strand nodes over all muscles.
    pub fn n_nodes(&self) -> usize {
        self.n_nodes
    }

    /// The ground if it is rigid: its contact corners and friction joint are constraint
    /// rows. `None` without a ground or with a compliant one ([`Ground::compliant`]).
    pub fn rigid_ground(&self) -> Option<&Ground> {
        self.ground.as_ref().filter(|g| g.rigid())
    }

    /// Model name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// Index of the muscle called `name`.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Index of the measurement point called `name`.
    pub fn measure_index(&self, name: &str) -> Option<usize> {
        self.measures.iter().position(|m| m.name == name)
    }

    /// Total mass of the bodies (strand masses excluded), kg.
    pub fn total_body_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

/// What a strand segment is, as the model fixes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SegmentLayout {
    /// Rest material length `s_{j+1} - s_j` of the initial material coordinates, m.
    pub ds_rest: f64,
    /// Does its material length vary (an end node slides)? Such a segment has a material-length
    /// floor row and the elastic force `-W(eps) d(ds)/dq` on its sliding coordinates.
    pub variable_ds: bool,
}

/// What every step needs of a model that the model alone fixes, computed once when it is
/// built: the per-segment flags, the row counts of the velocity QP, and the constant parts of
/// the mass matrix's diagonal and of the generalised force.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    /// One per segment, in model order (`Muscle::first_segment`).
    pub segments: Vec<SegmentLayout>,
    /// Upper bound on the equality rows: 3 per fixed body, 2 per joint, the friction pin.
    pub max_equality_rows: usize,
    /// Number of inequality rows (fixed for a model): 2 per limited joint, the friction point
    /// and every contact corner, one strain limit per segment, one material-length floor per
    /// segment whose `ds` varies; in that order.
    pub inequality_rows: usize,
    /// Index of the friction point's ground row among the inequality rows (after the joint
    /// limits); contact corner `i` of `Ground::contacts` follows at `+ 1 + i`.
    pub ground_row_base: usize,
    /// The constant part of M's diagonal: the bodies' `(m, m, I)`, plus the solver's
    /// `strand_mass_floor` on every strand coordinate.
    pub base_mass_diag: Vec<f64>,
    /// The constant part of f: gravity on the bodies.
    pub base_force: Vec<f64>,
    /// The envelope of H = M + hD + h^2K (and of its Cholesky factor, which fills only inside
    /// it): `h_envelope[i]` is the first column of row i's lower triangle that can be nonzero
    /// (see [`hessian_envelope`]).
    pub h_envelope: Vec<usize>,
    /// The pattern of H's lower triangle: `h_pattern[i]` lists the columns below i that row i
    /// can be nonzero in (see [`hessian_pattern`]); the sparse KKT method's graph of H.
    pub h_pattern: Vec<Vec<usize>>,
    /// The pattern of M (and of H) as a whole, row by row: row i's columns (sorted, the
    /// diagonal included) are `m_cols[m_row_ptr[i]..m_row_ptr[i + 1]]`. The sparse KKT method
    /// clears, sums and multiplies M and H over these entries alone.
    pub m_row_ptr: Vec<usize>,
    pub m_cols: Vec<usize>,
}

impl Layout {
    /// The columns row i of M can be nonzero in (sorted).
    #[inline]
    pub(crate) fn mass_row_cols(&self, i: usize) -> &[usize] {
        &self.m_cols[self.m_row_ptr[i]..self.m_row_ptr[i + 1]]
    }
}

/// The columns of `q` a node's position depends on: its body's `(x, y, theta)` and, on a
/// sliding node, its `s`; on a free node its own `(x, y)`.
fn node_columns(node: &Node) -> ([usize; 5], usize) {
    let (mut cols, mut len) = match (node.kind, node.dof) {
        (NodeKind::Free, Some(c)) => ([c, c + 1, 0, 0, 0], 2),
        (NodeKind::Sliding, Some(c)) => {
            let b = 3 * node.body;
            ([b, b + 1, b + 2, c, 0], 4)
        }
        _ => {
            let b = 3 * node.body;
            ([b, b + 1, b + 2, 0, 0], 3)
        }
    };
    if let Some(m) = &node.moving {
        cols[len] = 3 * m.other + 2;
        len += 1;
    }
    (cols, len)
}

/// The symbolic analysis of H, computed once per model: the first structurally nonzero
/// column of every row's lower triangle. H couples a body's own three coordinates (its mass
/// block) and, per strand segment, every column either end node depends on (the segment's
/// inertia block, its `w g g'` term): nothing else is ever written into M or H. A Cholesky
/// factor of H fills only inside this envelope (row i's entries before `h_envelope[i]` stay
/// exact zeros), which the factorisation and the triangular solves skip.
pub(crate) fn hessian_envelope(bodies: &[Body], muscles: &[Muscle], n_dof: usize) -> Vec<usize> {
    let mut first: Vec<usize> = (0..n_dof).collect();
    for b in 0..bodies.len() {
        for i in 3 * b..3 * b + 3 {
            first[i] = first[i].min(3 * b);
        }
    }
    for m in muscles {
        for (a, b) in segment_pairs(&m.nodes) {
            let (ca, la) = node_columns(&m.nodes[a]);
            let (cb, lb) = node_columns(&m.nodes[b]);
            let cols = ca[..la].iter().chain(&cb[..lb]);
            let low = cols.clone().copied().min().unwrap_or(0);
            for &c in cols {
                first[c] = first[c].min(low);
            }
        }
    }
    first
}

/// The pattern of H's lower triangle, computed once per model: for every row, the columns
/// below the diagonal it can be nonzero in (sorted). From the same couplings as
/// [`hessian_envelope`]: a body's own three coordinates, and per strand segment every column
/// either end node depends on.
pub(crate) fn hessian_pattern(bodies: &[Body], muscles: &[Muscle], n_dof: usize) -> Vec<Vec<usize>> {
    let mut rows: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); n_dof];
    for b in 0..bodies.len() {
        for i in 3 * b..3 * b + 3 {
            rows[i].extend(3 * b..i);
        }
    }
    for m in muscles {
        for (a, b) in segment_pairs(&m.nodes) {
            let (ca, la) = node_columns(&m.nodes[a]);
            let (cb, lb) = node_columns(&m.nodes[b]);
            let cols: Vec<usize> = ca[..la].iter().chain(&cb[..lb]).copied().collect();
            for &i in &cols {
                rows[i].extend(cols.iter().copied().filter(|&j| j < i));
            }
        }
    }
    rows.into_iter().map(|r| r.into_iter().collect()).collect()
}

/// The pairs of nodes `(a, b)` a strand's segments can run between: each node and the next,
/// and past a conditional node (off the path) the next node after it, up to the first that is
/// always on the path.
pub(crate) fn segment_pairs(nodes: &[Node]) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    for a in 0..nodes.len() - 1 {
        let mut b = a + 1;
        loop {
            pairs.push((a, b));
            if nodes[b].conditional.is_none() || b + 1 == nodes.len() {
                break;
            }
            b += 1;
        }
    }
    pairs
}

/// Does a segment between nodes `a` and `b` have a varying material length (one of them
/// slides)? The one definition of it.
#[inline]
pub(crate) fn segment_slides(a: &Node, b: &Node) -> bool {
    a.kind == NodeKind::Sliding || b.kind == NodeKind::Sliding
}

impl Layout {
    /// The layout of a model with these parts and `n_dof` coordinates.
    pub(crate) fn new(
        spec: &ModelSpec,
        bodies: &[Body],
        joints: &[Joint],
        ground: Option<&Ground>,
        muscles: &[Muscle],
        n_dof: usize,
    ) -> Layout {
        let mut segments = Vec::new();
        for m in muscles {
            for k in 0..m.nodes.len() - 1 {
                segments.push(SegmentLayout {
                    ds_rest: m.nodes[k + 1].s0 - m.nodes[k].s0,
                    variable_ds: segment_slides(&m.nodes[k], &m.nodes[k + 1]),
                });
            }
        }
        let fixed = bodies.iter().filter(|b| b.fixed.is_some()).count();
        let max_equality_rows = 2 * joints.len() + ground.map_or(0, |g| 1 + g.more.len()) + 3 * fixed;
        let ground_row_base = 2 * joints.iter().filter(|j| j.limits.is_some()).count();
        let ground_rows = ground.map_or(0, |g| 1 + g.contacts.len());
        let floors = segments.iter().filter(|s| s.variable_ds).count();
        let inequality_rows = ground_row_base + ground_rows + segments.len() + floors;
        let mut base_mass_diag = vec![0.0; n_dof];
        let mut base_force = vec![0.0; n_dof];
        for (b, body) in bodies.iter().enumerate() {
            base_mass_diag[3 * b..3 * b + 3].copy_from_slice(&[body.mass, body.mass, body.inertia]);
            base_force[3 * b] = body.mass * spec.gravity[0];
            base_force[3 * b + 1] = body.mass * spec.gravity[1];
        }
        for m in muscles {
            for node in &m.nodes {
                if let Some(c) = node.dof {
                    let k = if node.kind == NodeKind::Free { 2 } else { 1 };
                    for d in base_mass_diag[c..c + k].iter_mut() {
                        *d += spec.solver.strand_mass_floor;
                    }
                }
            }
        }
        let h_pattern = hessian_pattern(bodies, muscles, n_dof);
        let mut full: Vec<Vec<usize>> = (0..n_dof).map(|i| vec![i]).collect();
        for (i, cols) in h_pattern.iter().enumerate() {
            for &j in cols {
                full[i].push(j);
                full[j].push(i);
            }
        }
        let (mut m_row_ptr, mut m_cols) = (vec![0], Vec::new());
        for mut row in full {
            row.sort_unstable();
            m_cols.extend(row);
            m_row_ptr.push(m_cols.len());
        }
        Layout {
            segments,
            max_equality_rows,
            inequality_rows,
            ground_row_base,
            base_mass_diag,
            base_force,
            h_envelope: hessian_envelope(bodies, muscles, n_dof),
            m_row_ptr,
            m_cols,
            h_pattern,
        }
    }
}
