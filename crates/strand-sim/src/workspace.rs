//! Scratch buffers => preallocated once per model, reused by every step, never saved.

use crate::dense::{RowSet, SparseRow};
use crate::geometry::Rotations;
use crate::model::Model;
use crate::qp::{Factor, KktMethod, QpWorkspace, SolverMode};
use crate::state::State;

/// Velocity Jacobian of a strand node: `xdot = sum_k cols[k].1 * v[cols[k].0]`, and the column
/// of its material coordinate `s` if it slides.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NodeJac {
    pub idx: [usize; 3],
    pub val: [[f64; 2]; 3],
    pub len: usize,
    pub s_col: Option<usize>,
    /// A node that moves with a joint: the column of the joint's other body's angle and its
    /// 2-vector (`-sign R dp/dtheta`).
    pub extra: Option<(usize, [f64; 2])>,
}

/// Per-segment geometry, strain and force.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Segment {
    /// Material length s_{j+1} - s_j, m.
    pub ds: f64,
    /// Spatial vector x_{j+1} - x_j, m.
    pub dx: [f64; 2],
    /// Spatial length |dx|, m.
    pub l: f64,
    /// Strain l/ds - 1.
    pub strain: f64,
    /// Strain rate g . v, 1/s.
    pub strain_rate: f64,
    /// The strain rate at which the tension's velocity dependence is linearised for the step's
    /// velocity solve: `strain_rate` at first, the last solve's when the step re-linearises
    /// (`step::forces::needs_relinearization`).
    pub rate_lin: f64,
    /// Tension, N.
    pub tension: f64,
    /// d tension / d strain, N.
    pub d_strain: f64,
    /// d tension / d strain rate, N s.
    pub d_strain_rate: f64,
    /// The elastic energy density W(eps) of a segment whose length ds varies (a sliding node,
    /// a varying path), N: the step's first assembly computes it, a re-linearisation reuses it.
    pub energy_density: f64,
    /// The strain at which a compliant tendon's tension is linearised for the step's velocity
    /// solve: `strain` at first, moved towards the strain the last solve predicts when the
    /// step re-linearises (`step::forces::needs_relinearization`).
    pub strain_lin: f64,
    /// A compliant tendon's linearisation was moved in this step: its stiffness then acts on the
    /// whole new velocity (a backward Euler step on the tendon), not mostly on its change.
    pub strain_moved: bool,
    /// The last re-linearisation moved this segment's `rate_lin` (rigid tendon) or
    /// `strain_lin` (compliant tendon): the next assembly computes its tension again; every
    /// other segment's stands.
    pub rate_moved: bool,
    /// Strain-rate row g = d eps / dq (so eps_dot = g . v).
    pub g: SparseRow,
    /// Off the path: its start node is a conditional node off the path, so the segment before
    /// it runs past it (no length, no force, an empty g). Only on a strand with a varying path.
    pub off: bool,
    /// The node (model-wide index) the segment ends at: the next node on the path (set on a
    /// strand with a varying path only).
    pub end: usize,
}

/// Counters of what the solver did, for benchmarks and diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Steps taken with this workspace.
    pub steps: u64,
    /// Velocity QPs solved exactly by the active-set KKT fast path.
    pub fast_path: u64,
    /// Velocity QPs that fell back to Clarabel.
    pub fallbacks: u64,
    /// Active-set iterations summed over all fast-path attempts.
    pub active_set_iterations: u64,
    /// Steps whose post-stabilisation found a violation above its tolerance and projected
    /// (the others skipped the projection).
    pub projections: u64,
    /// Violated inequality rows the projections let go of because their multiplier came out
    /// negative (the row would have pulled; `QpWorkspace::project`'s active-set step).
    pub projection_releases: u64,
    /// Steps split at the moment a contact point reached the ground (two sub-steps).
    pub impact_splits: u64,
    /// Velocity solves repeated with the force-velocity law re-linearised at the last solve's
    /// strain rates.
    pub relinearizations: u64,
}

/// Preallocated scratch for [`crate::step`]. Create one per thread with [`Workspace::new`].
///
/// ```
/// # let json = r#"{ "name": "box", "bodies": [
/// #     { "name": "box", "mass": 1.0, "inertia": 0.1, "size": [0.2, 0.1], "position": [0, 1] } ] }"#;
/// # let model = strand_sim::Model::from_json_str(json).unwrap();
/// let mut ws = strand_sim::Workspace::new(&model);
/// assert_eq!(ws.stats().steps, 0);
/// ```
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) n: usize,
    /// `(sin theta, cos theta)` of every body for the configuration of the last
    /// `kinematics::update`, and after a step for the configuration it committed (one
    /// `sin_cos` per body and configuration: the next step's kinematics, its impact check and
    /// the observables of the committed state read them).
    pub(crate) rot: Rotations,
    pub(crate) node_x: Vec<[f64; 2]>,
    pub(crate) node_s: Vec<f64>,
    pub(crate) node_jac: Vec<NodeJac>,
    /// Is each node on its strand's path (a conditional node may be off it)?
    pub(crate) node_on: Vec<bool>,
    pub(crate) segments: Vec<Segment>,
    /// Mass matrix M (dense, row-major n x n).
    pub(crate) mass: Vec<f64>,
    /// QP Hessian M + h D + h^2 K (its lower triangle; the strict upper triangle holds M's).
    pub(crate) hess: Vec<f64>,
    /// Generalised force f (gravity + muscles).
    pub(crate) force: Vec<f64>,
    /// QP linear term M v + h f + h D v.
    pub(crate) rhs: Vec<f64>,
    /// h D v, the implicit damping's share of c.
    pub(crate) dv: Vec<f64>,
    pub(crate) eq: RowSet,
    pub(crate) ineq: RowSet,
    /// Cholesky factor of H.
    pub(crate) h_factor: Factor,
    pub(crate) qp: QpWorkspace,
    pub(crate) v_new: Vec<f64>,
    pub(crate) q_new: Vec<f64>,
    pub(crate) act_new: Vec<f64>,
    /// Fibre lengths at the end of the step (compliant tendons; 0 otherwise).
    pub(crate) fibre_new: Vec<f64>,
    /// Post-stabilisation: body rotations at q_new, the position errors of the equality rows,
    /// the violated inequality rows (index, target) and the correction.
    pub(crate) rot_new: Vec<(f64, f64)>,
    pub(crate) proj_b: Vec<f64>,
    pub(crate) proj_extra: Vec<(u32, f64)>,
    /// |r| of every node's local point (bounds a node's move over a step).
    pub(crate) node_r: Vec<f64>,
    pub(crate) dq: Vec<f64>,
    pub(crate) stats: SolverStats,
    pub(crate) active_scratch: Vec<u32>,
    /// The state before a step that is split at an impact (restored if a sub-step fails).
    pub(crate) backup: State,
    pub(crate) mode: SolverMode,
    /// How the KKT systems are solved (the factor of H and `qp` are built for it).
    pub(crate) kkt: KktMethod,
    pub(crate) v_polish: Vec<f64>,
    pub(crate) active_polish: Vec<u32>,
}

impl Workspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Workspace {
        let n = model.n_dof();
        let nn = model.n_nodes();
        let layout = &model.layout;
        let (n_eq, n_in) = (layout.max_equality_rows, layout.inequality_rows);
        let kkt = KktMethod::for_dofs(n);
        Workspace {
            n,
            rot: Rotations::new(model.bodies.len()),
            node_x: vec![[0.0; 2]; nn],
            node_s: vec![0.0; nn],
            node_jac: vec![NodeJac::default(); nn],
            node_on: vec![true; nn],
            segments: vec![Segment::default(); model.n_segments()],
            mass: vec![0.0; n * n],
            hess: vec![0.0; n * n],
            force: vec![0.0; n],
            rhs: vec![0.0; n],
            dv: vec![0.0; n],
            eq: RowSet::new(n_eq),
            ineq: RowSet::new(n_in),
            h_factor: Factor::new(&layout.h_envelope, kkt),
            qp: QpWorkspace::new(n, n_eq + n_in, kkt, &layout.h_pattern),
            kkt,
            v_new: vec![0.0; n],
            q_new: vec![0.0; n],
            act_new: vec![0.0; model.muscles.len()],
            fibre_new: vec![0.0; model.muscles.len()],
            rot_new: vec![(0.0, 1.0); model.bodies.len()],
            proj_b: vec![0.0; n_eq.max(1)],
            proj_extra: Vec::with_capacity(n_in),
            node_r: model
                .muscles
                .iter()
                .flat_map(|m| {
                    m.nodes
                        .iter()
                        .map(|n| (n.point[0] * n.point[0] + n.point[1] * n.point[1]).sqrt())
                })
                .collect(),
            dq: vec![0.0; n],
            stats: SolverStats::default(),
            active_scratch: Vec::with_capacity(n_in),
            backup: State {
                time: 0.0,
                steps: 0,
                q: vec![0.0; n],
                v: vec![0.0; n],
                activation: vec![0.0; model.muscles.len()],
                fibre_length: vec![0.0; model.muscles.len()],
                momentum: crate::state::Momentum {
                    p: vec![0.0; n],
                    v: vec![0.0; n],
                },
                contact: Default::default(),
                active_rows: Vec::with_capacity(n_in),
            },
            mode: SolverMode::Auto,
            v_polish: vec![0.0; n],
            active_polish: Vec::with_capacity(n_in),
        }
    }

    /// Choose the QP solver (default [`SolverMode::Auto`]).
    pub fn set_solver_mode(&mut self, mode: SolverMode) {
        self.mode = mode;
    }

    /// Choose how the KKT systems of `model` (the model this workspace was made for) are
    /// solved; the default is [`KktMethod::for_dofs`] of its coordinates. Both methods give
    /// the same motion up to round-off (not bit for bit): results are reproducible for a given
    /// method.
    ///
    /// ```
    /// use strand_sim::{qp::KktMethod, step, Model, Workspace};
    /// let json = r#"{ "name": "ball", "bodies": [
    ///     { "name": "box", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 1] } ] }"#;
    /// let model = Model::from_json_str(json).unwrap();
    /// let mut ws = Workspace::new(&model);
    /// assert_eq!(ws.kkt_method(), KktMethod::RangeSpace);
    /// ws.set_kkt_method(&model, KktMethod::SparseLdl);
    /// let mut state = model.initial_state();
    /// step(&model, &mut state, &mut ws, &[]).unwrap();
    /// ```
    pub fn set_kkt_method(&mut self, model: &Model, method: KktMethod) {
        let layout = &model.layout;
        let cap = layout.max_equality_rows + layout.inequality_rows;
        self.kkt = method;
        self.h_factor = Factor::new(&layout.h_envelope, method);
        self.qp = QpWorkspace::new(self.n, cap, method, &layout.h_pattern);
    }

    /// How this workspace solves its KKT systems.
    pub fn kkt_method(&self) -> KktMethod {
        self.kkt
    }

    /// What the solver did so far.
    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// Tension (N) of every segment of muscle `m` as of the last step's force stage.
    pub fn segment_tensions<'a>(&'a self, model: &Model, m: usize) -> impl Iterator<Item = f64> + 'a {
        let mus = &model.muscles[m];
        let range = mus.first_segment..mus.first_segment + mus.nodes.len() - 1;
        self.segments[range].iter().map(|s| s.tension)
    }

    /// Strain of every segment of muscle `m` at the start of the last step (the strains the
    /// tensions of [`Workspace::segment_tensions`] were computed from).
    pub fn segment_strains<'a>(&'a self, model: &Model, m: usize) -> impl Iterator<Item = f64> + 'a {
        let mus = &model.muscles[m];
        let range = mus.first_segment..mus.first_segment + mus.nodes.len() - 1;
        self.segments[range].iter().map(|s| s.strain)
    }
}

/// The step's velocity QP as a [`crate::qp::QpProblem`] borrowed from workspace `$ws` field by
/// field (so the solver scratch `$ws.qp` and the output buffers stay free to borrow mutably).
macro_rules! qp_problem {
    ($ws:expr) => {
        $crate::qp::QpProblem {
            hessian: &$ws.hess,
            factor: &$ws.h_factor,
            rhs: &$ws.rhs,
            eq: &$ws.eq,
            ineq: &$ws.ineq,
        }
    };
}
pub(crate) use qp_problem;
