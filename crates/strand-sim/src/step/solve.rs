//! Stage 5, solve: H, c, rows => new velocity v (fast active-set KKT path, Clarabel fallback).

use crate::error::StepError;
use crate::model::Model;
use crate::qp::{solve_clarabel, QpOutcome, SolverMode};
use crate::state::State;
use crate::workspace::Workspace;

/// Solve the velocity QP into `ws.v_new`; the new active set goes to `active`.
#[inline(never)]
pub(crate) fn velocity(
    model: &Model,
    state: &State,
    ws: &mut Workspace,
    active: &mut Vec<u32>,
) -> Result<QpOutcome, StepError> {
    let mode = ws.mode;
    let factored = ws.h_factor.factor(&ws.hess);
    if !factored {
        return Err(StepError::Diverged {
            time: state.time,
            what: "the QP Hessian M + hD + h^2K is not positive definite (non-finite or degenerate masses)"
                .into(),
        });
    }
    if mode != SolverMode::Clarabel {
        let r = ws.qp.solve_fast(
            &ws.h_factor,
            &ws.rhs,
            &ws.eq,
            &ws.ineq,
            &state.active_rows,
            model.solver.active_set_iterations,
            model.solver.kkt_tolerance,
            &mut ws.v_new,
            active,
        );
        if let Some(it) = r {
            ws.stats.fast_path += 1;
            ws.stats.active_set_iterations += u64::from(it);
            return Ok(QpOutcome::Fast(it));
        }
        if mode == SolverMode::FastOnly {
            return Err(StepError::SolverFailed {
                time: state.time,
                status: "active-set fast path did not converge (fast-only mode)".into(),
            });
        }
    }
    let out = solve_clarabel(ws.n, &ws.hess, &ws.rhs, &ws.eq, &ws.ineq, &mut ws.v_new, active).map_err(
        |status| StepError::SolverFailed {
            time: state.time,
            status,
        },
    )?;
    ws.stats.fallbacks += 1;
    if mode == SolverMode::Auto {
        // Polish: the exact KKT solve on Clarabel's active set (kept only if it verifies).
        let guess = std::mem::take(active);
        let mut polished = std::mem::take(&mut ws.active_polish);
        let r = ws.qp.solve_fast(
            &ws.h_factor,
            &ws.rhs,
            &ws.eq,
            &ws.ineq,
            &guess,
            model.solver.active_set_iterations,
            model.solver.kkt_tolerance,
            &mut ws.v_polish,
            &mut polished,
        );
        if r.is_some() {
            ws.v_new.copy_from_slice(&ws.v_polish);
            *active = polished;
            ws.active_polish = guess;
        } else {
            *active = guess;
            ws.active_polish = polished;
        }
    }
    Ok(out)
}
