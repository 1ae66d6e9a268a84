//! Velocity QP => `min 1/2 v'Hv - c'v  s.t.  A_eq v = b_eq,  A_in v >= b_in`: the boundary
//! between the step and its solvers. A `QpProblem` is the problem (the Hessian and its
//! factor, the linear term, the equality and inequality rows), a [`QpStatus`] what became of
//! it.
//!
//! Two solvers behind one boundary:
//! * the fast path (`active_set.rs`), an exact active-set KKT solve: guess the active set
//!   (last step's), solve the equality-constrained KKT system through the Schur complement
//!   `A H^-1 A'` with dense Cholesky factors, and accept only if the KKT conditions hold
//!   (inactive rows feasible, active multipliers >= 0); otherwise update the set (primal-dual
//!   active-set rule) and retry;
//! * Clarabel (`clarabel.rs`), the reference interior-point solver, used when the fast path
//!   does not converge within the iteration budget (or always, in [`SolverMode::Clarabel`]).
//!
//! Post-stabilisation's projection (`projection.rs`) is a third KKT solve on the same factor
//! and rows. The three share `kkt.rs`: the cached row solves `L^-1 a_i`, the Schur complement
//! of a set of rows, the residuals and the combination `L^-T (z + Y' lam)`. `factor.rs` holds
//! the factorisation of H, the one part that knows H is dense.
//!
//! Linearly dependent active rows (e.g. a contact corner at a hinge) are detected as vanishing
//! pivots of the Schur complement and take no multiplier; they must still be satisfied
//! ([`QpStatus::InconsistentRows`] where they cannot be).

mod active_set;
pub(crate) mod clarabel;
mod factor;
mod kkt;
mod ldl;
mod projection;
mod sparse_kkt;

use crate::dense::RowSet;
pub(crate) use factor::Factor;
use serde::{Deserialize, Serialize};
use sparse_kkt::SparseKkt;

/// Which QP solver a [`crate::Workspace`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SolverMode {
    /// Active-set KKT fast path with Clarabel as the fallback (default).
    #[default]
    Auto,
    /// Fast path only: a step whose fast path does not converge is an error.
    FastOnly,
    /// Clarabel only (the reference).
    Clarabel,
}

/// How the fast path and the projection solve their KKT systems.
///
/// Both give the same solution up to round-off; they differ in cost. A model's default
/// ([`KktMethod::for_dofs`]) is the range-space method below [`SPARSE_KKT_MIN_DOFS`]
/// coordinates (every built-in model) and the sparse factorisation from there on.
///
/// ```
/// use strand_sim::qp::KktMethod;
/// assert_eq!(KktMethod::for_dofs(15), KktMethod::RangeSpace);
/// assert_eq!(KktMethod::for_dofs(111), KktMethod::SparseLdl);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum KktMethod {
    /// The Cholesky factor of H (on its envelope) and the Schur complement `A H^-1 A'` of the
    /// active rows, with the row solves `L^-1 a_i` cached over a step's active-set iterations:
    /// fastest for small, densely coupled models; O(m^2 n) in the active rows m.
    RangeSpace,
    /// One sparse `L D L'` factorisation of the whole KKT matrix `[H A'; A 0]` per active set,
    /// in a fill-reducing order computed once per model: linear in the bodies of a chain or a
    /// tree.
    SparseLdl,
}

/// Coordinates from which [`KktMethod::for_dofs`] chooses the sparse factorisation (measured:
/// docs/PERFORMANCE.md, "The sparse KKT factorisation").
pub const SPARSE_KKT_MIN_DOFS: usize = 32;

impl KktMethod {
    /// The default method for a model with `n_dof` coordinates.
    pub fn for_dofs(n_dof: usize) -> Self {
        if n_dof >= SPARSE_KKT_MIN_DOFS {
            KktMethod::SparseLdl
        } else {
            KktMethod::RangeSpace
        }
    }
}

/// What became of a QP (the velocity solve or post-stabilisation's projection).
///
/// [`QpStatus::is_solved`] tells a solution from a failure; a failed step's
/// [`crate::StepError::SolverFailed`] and [`crate::StepError::StabilizationFailed`] carry it.
///
/// ```
/// use strand_sim::QpStatus;
/// assert!(QpStatus::Converged { iterations: 1 }.is_solved());
/// let failed = QpStatus::IterationLimit { iterations: 12 };
/// assert!(!failed.is_solved());
/// assert_eq!(failed.to_string(), "active-set fast path did not converge within 12 iterations");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum QpStatus {
    /// The active-set solve converged: the KKT conditions hold after this many iterations
    /// (active-set updates, the first solve included).
    Converged {
        /// Iterations taken, at least 1.
        iterations: u32,
    },
    /// The active-set solve did not converge within its budget
    /// (`solver.active_set_iterations`).
    IterationLimit {
        /// The budget, all taken.
        iterations: u32,
    },
    /// Linearly dependent rows (vanishing pivots of the Schur complement) whose right-hand
    /// sides disagree: no solution satisfies them all.
    InconsistentRows,
    /// The solution (or the projection's correction) is not finite.
    NonFinite,
    /// The sparse KKT factorisation met a coordinate pivot that is not positive: the KKT
    /// matrix is not quasidefinite (H is not positive definite on the rows' null space; the
    /// step checks H itself before, and fails with `StepError::Diverged` where it is not
    /// positive definite).
    HessianNotPositiveDefinite,
    /// Clarabel's own status at the tolerance it ended with: `Solved` (or `AlmostSolved` at the
    /// loosest tolerance) when accepted, else why the last attempt stopped.
    Clarabel {
        /// Clarabel's status.
        status: ::clarabel::solver::SolverStatus,
        /// The gap and feasibility tolerance of that attempt.
        tolerance: f64,
    },
    /// Clarabel refused the problem or its settings (its message).
    ClarabelRefused(String),
}

impl QpStatus {
    /// Did the solve produce a solution (the active set converged, or Clarabel's status was
    /// accepted)?
    pub fn is_solved(&self) -> bool {
        use ::clarabel::solver::SolverStatus;
        match self {
            QpStatus::Converged { .. } => true,
            QpStatus::Clarabel { status, .. } => {
                matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
            }
            _ => false,
        }
    }
}

impl std::fmt::Display for QpStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            QpStatus::Converged { iterations } => {
                write!(f, "converged in {iterations} active-set iterations")
            }
            QpStatus::IterationLimit { iterations } => {
                write!(
                    f,
                    "active-set fast path did not converge within {iterations} iterations"
                )
            }
            QpStatus::InconsistentRows => {
                write!(f, "dependent constraint rows with inconsistent right-hand sides")
            }
            QpStatus::NonFinite => write!(f, "the solution is not finite"),
            QpStatus::HessianNotPositiveDefinite => {
                write!(f, "the QP Hessian is not positive definite")
            }
            QpStatus::Clarabel { status, tolerance } => {
                write!(f, "Clarabel status {status:?} at tolerance {tolerance:e}")
            }
            QpStatus::ClarabelRefused(what) => write!(f, "{what}"),
        }
    }
}

/// A velocity QP `min 1/2 v'Hv - c'v  s.t.  A_eq v = b_eq,  A_in v >= b_in` as the step built
/// it (borrowed from its [`crate::Workspace`]): what every solver takes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct QpProblem<'a> {
    /// H, n x n row-major; only its lower triangle is read.
    pub hessian: &'a [f64],
    /// The factor of H (factorised by the caller, once per H).
    pub factor: &'a Factor,
    /// The linear term c.
    pub rhs: &'a [f64],
    /// Equality rows `A_eq v = b_eq`.
    pub eq: &'a RowSet,
    /// Inequality rows `A_in v >= b_in`, in the step's fixed order.
    pub ineq: &'a RowSet,
}

/// Rows solved together: the cached solves `L^-1 a_i` are stored in groups of this many,
/// interleaved, so one pass over L serves the whole group.
const LANES: usize = 4;

/// Scratch for the active-set fast path and the post-stabilisation projection, which share
/// the factor of H and the rows of one step.
///
/// The solves `y_i = L^-1 a_i` of the rows are cached for the current factor and rows (every
/// [`Factor::factor`], once per step after the rows are built, invalidates them). They live in
/// slots; slot `s = LANES g + r` holds entry k at `y[(g n + k) LANES + r]`, and every batch of
/// new rows starts a new group. When the slots handed out follow the active set's order (the
/// first active-set iteration of a step, by far the most common case), the Schur complement,
/// the residuals and the combination `Y' lam` run over whole groups.
#[derive(Debug, Clone)]
pub(crate) struct QpWorkspace {
    n: usize,
    cap: usize,
    /// The factor epoch the cached row solves belong to.
    epoch: Option<u64>,
    /// z = L^-1 c.
    z: Vec<f64>,
    y: Vec<f64>,
    groups: usize,
    /// Per group: the lowest first nonzero column of its rows.
    group_first: Vec<usize>,
    /// Per row: its slot (if `y_valid`) and its first nonzero column.
    y_slot: Vec<usize>,
    y_first: Vec<usize>,
    y_valid: Vec<bool>,
    /// Slots handed out (a multiple of LANES between batches).
    n_slots: usize,
    /// Rows to solve next (scratch).
    pending: Vec<usize>,
    active: Vec<usize>,
    next: Vec<usize>,
    in_active: Vec<bool>,
    /// Cholesky factor of the Schur complement of the last active set (row stride `s_m`),
    /// valid for the current factor if `s_valid`; its leading block belongs to the equality
    /// rows, which lead every active set.
    s: Vec<f64>,
    s_m: usize,
    s_valid: bool,
    s_inv: Vec<f64>,
    lam: Vec<f64>,
    dropped: Vec<bool>,
    /// Projection scratch: its rows, right sides, Schur factor and flags.
    p_rows: Vec<usize>,
    p_b: Vec<f64>,
    p_s: Vec<f64>,
    p_inv: Vec<f64>,
    p_dropped: Vec<bool>,
    /// Multiplier of every row (eq then ineq) after the last solve.
    pub multipliers: Vec<f64>,
    /// The sparse KKT factorisation, when the workspace uses [`KktMethod::SparseLdl`] (then
    /// the row-solve cache and the Schur factors above are not used).
    sparse: Option<Box<SparseKkt>>,
}

impl QpWorkspace {
    /// With the sparse KKT method: is H positive definite (its own sparse factorisation)? The
    /// range-space method's factor of H checks that itself: always true there.
    pub(crate) fn sparse_hessian_ok(&mut self, hess: &[f64], eq: &RowSet, ineq: &RowSet) -> bool {
        match self.sparse.as_mut() {
            Some(sp) => sp.hessian_is_positive_definite(hess, eq, ineq),
            None => true,
        }
    }

    /// Scratch for `method`, n coordinates and at most `cap` rows; `pattern` is H's (see
    /// `Layout::h_pattern`), read by the sparse method alone.
    pub fn new(n: usize, cap: usize, method: KktMethod, pattern: &[Vec<usize>]) -> Self {
        let cap = cap.max(1);
        // The range-space buffers (row solves, Schur factors) only where they are used.
        let dense = method == KktMethod::RangeSpace;
        let sq = if dense { cap * cap } else { 0 };
        // Enough groups for every row at once, plus room for a few batches (when they run out,
        // the cache starts over).
        let groups = cap.div_ceil(LANES) + 4;
        Self {
            n,
            cap,
            epoch: None,
            z: vec![0.0; n],
            y: vec![0.0; if dense { groups * n * LANES } else { 0 }],
            groups,
            group_first: vec![0; groups],
            y_slot: vec![0; cap],
            y_first: vec![0; cap],
            y_valid: vec![false; cap],
            n_slots: 0,
            pending: Vec::with_capacity(cap),
            active: Vec::with_capacity(cap),
            next: Vec::with_capacity(cap),
            in_active: vec![false; cap],
            s: vec![0.0; sq],
            s_m: 0,
            s_valid: false,
            s_inv: vec![0.0; cap],
            lam: vec![0.0; cap],
            dropped: vec![false; cap],
            p_rows: Vec::with_capacity(cap),
            p_b: vec![0.0; cap],
            p_s: vec![0.0; sq],
            p_inv: vec![0.0; cap],
            p_dropped: vec![false; cap],
            multipliers: vec![0.0; cap],
            sparse: (method == KktMethod::SparseLdl).then(|| Box::new(SparseKkt::new(n, pattern))),
        }
    }
}
