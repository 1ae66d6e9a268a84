//! Stage 5, solve: H, c, rows => new velocity v (fast active-set KKT path, Clarabel fallback).

use crate::error::StepError;
use crate::model::Model;
use crate::qp::{clarabel, KktMethod, QpStatus, SolverMode};
use crate::state::State;
use crate::workspace::{qp_problem, Workspace};

/// Solve the velocity QP into `ws.v_new`; the new active set goes to `active`. The status
/// returned is solved: [`QpStatus::Converged`] (the fast path) or [`QpStatus::Clarabel`].
#[inline(never)]
pub(crate) fn velocity(
    model: &Model,
    state: &State,
    ws: &mut Workspace,
    active: &mut Vec<u32>,
) -> Result<QpStatus, StepError> {
    let mode = ws.mode;
    // The range-space method's factor of H fails on an H that is not positive definite. The
    // sparse method's KKT factor would not notice (docs/PHYSICS.md, "Solvers"): it factors H by
    // itself, unless every segment's material length is positive. Then H is positive definite
    // by construction: M is the bodies' masses and inertias and the strand coordinates' mass
    // floor (all positive, checked by the loader) on the diagonal plus the segments'
    // (mu ds / 6) U'[[2I, I], [I, 2I]]U blocks, and hD + h^2 K is a sum of w g g' with
    // w = ds (h max(dT/d eps_dot, 0) + h^2 max(dT/d eps, 0)) >= 0.
    let factored = ws.h_factor.factor(&ws.hess)
        && (ws.kkt == KktMethod::RangeSpace
            || ws.segments.iter().all(|s| s.ds > 0.0 && s.ds.is_finite())
            || ws.qp.sparse_hessian_ok(&ws.hess, &ws.eq, &ws.ineq));
    if !factored {
        return Err(not_positive_definite(state));
    }
    let problem = qp_problem!(ws);
    let (max_iter, tol) = (model.solver.active_set_iterations, model.solver.kkt_tolerance);
    if mode != SolverMode::Clarabel {
        let status =
            ws.qp
                .solve_active_set(&problem, &state.active_rows, max_iter, tol, &mut ws.v_new, active);
        if let QpStatus::Converged { iterations } = status {
            ws.stats.fast_path += 1;
            ws.stats.active_set_iterations += u64::from(iterations);
            return Ok(status);
        }
        if status == QpStatus::HessianNotPositiveDefinite {
            return Err(not_positive_definite(state));
        }
        if mode == SolverMode::FastOnly {
            return Err(StepError::SolverFailed {
                time: state.time,
                status,
            });
        }
    }
    let status = clarabel::solve(&problem, &mut ws.v_new, active);
    if !status.is_solved() {
        return Err(StepError::SolverFailed {
            time: state.time,
            status,
        });
    }
    ws.stats.fallbacks += 1;
    if mode == SolverMode::Auto {
        // Polish: the exact KKT solve on Clarabel's active set (kept only if it verifies).
        let guess = std::mem::take(active);
        let mut polished = std::mem::take(&mut ws.active_polish);
        let r = ws
            .qp
            .solve_active_set(&problem, &guess, max_iter, tol, &mut ws.v_polish, &mut polished);
        if r.is_solved() {
            ws.v_new.copy_from_slice(&ws.v_polish);
            *active = polished;
            ws.active_polish = guess;
        } else {
            *active = guess;
            ws.active_polish = polished;
        }
    }
    Ok(status)
}

fn not_positive_definite(state: &State) -> StepError {
    StepError::Diverged {
        time: state.time,
        what: "the QP Hessian M + hD + h^2K is not positive definite (non-finite or degenerate masses)"
            .into(),
    }
}
