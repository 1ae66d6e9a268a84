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
        return Err(not_positive_definite(model, state, ws));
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
            return Err(not_positive_definite(model, state, ws));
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

fn not_positive_definite(model: &Model, state: &State, ws: &Workspace) -> StepError {
    StepError::Diverged {
        time: state.time,
        what: format!(
            "the QP Hessian M + hD + h^2K is not positive definite (non-finite or degenerate masses): {}",
            why_not_positive_definite(model, ws)
        ),
    }
}

/// What keeps H from factoring, named for the error: the first coordinate whose row of H holds
/// a non-finite entry, else the first strand segment whose material length is not positive and
/// finite, else the first coordinate whose Cholesky pivot is not positive. The failure path
/// only (it copies H).
fn why_not_positive_definite(model: &Model, ws: &Workspace) -> String {
    let n = model.n_dof();
    let hess = &ws.hess[..n * n];
    if let Some(i) = (0..n).find(|&i| hess[i * n..i * n + i + 1].iter().any(|x| !x.is_finite())) {
        return format!("a non-finite entry in the row of {}", coordinate(model, i));
    }
    for (mi, m) in model.muscles.iter().enumerate() {
        for k in 0..m.nodes.len() - 1 {
            let s = &ws.segments[m.first_segment + k];
            if !(s.ds > 0.0 && s.ds.is_finite()) {
                return format!(
                    "muscle {mi} \"{}\" segment {k} has material length {} m",
                    m.name, s.ds
                );
            }
        }
    }
    let (mut l, mut inv) = (hess.to_vec(), vec![0.0; n]);
    if let Err(j) = crate::dense::cholesky(&mut l, n, n, None, &mut inv) {
        return format!("no positive pivot at {}", coordinate(model, j));
    }
    "no coordinate found (the sparse method's KKT matrix is not quasidefinite)".into()
}

/// A coordinate's name: a body's x, y or angle, or a strand node's material coordinate.
fn coordinate(model: &Model, i: usize) -> String {
    if i < 3 * model.bodies.len() {
        let axis = ["x", "y", "angle"][i % 3];
        return format!("coordinate {i} (body \"{}\", {axis})", model.bodies[i / 3].name);
    }
    for m in &model.muscles {
        for (k, node) in m.nodes.iter().enumerate() {
            let Some(c) = node.dof else {
                continue;
            };
            let width = if node.kind == crate::spec::NodeKind::Free {
                2
            } else {
                1
            };
            if (c..c + width).contains(&i) {
                return format!(
                    "coordinate {i} (muscle \"{}\", node {k}, {:?})",
                    m.name, node.kind
                );
            }
        }
    }
    format!("coordinate {i}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn human() -> Model {
        Model::from_json_str(include_str!("../../../../models/human.json")).unwrap()
    }

    /// A workspace whose H is the identity and whose segments all have material.
    fn factorable_workspace(model: &Model) -> Workspace {
        let mut ws = Workspace::new(model);
        let n = model.n_dof();
        for i in 0..n {
            ws.hess[i * n + i] = 1.0;
        }
        for s in ws.segments.iter_mut() {
            s.ds = 0.1;
        }
        ws
    }

    #[test]
    fn a_non_finite_hessian_row_is_named_by_its_body_and_axis() {
        let model = human();
        let mut ws = Workspace::new(&model);
        let n = model.n_dof();
        // Body 2 (the thigh), its angle: coordinate 8.
        ws.hess[8 * n + 8] = f64::NAN;
        let why = why_not_positive_definite(&model, &ws);
        assert_eq!(
            why,
            "a non-finite entry in the row of coordinate 8 (body \"thigh\", angle)"
        );
    }

    #[test]
    fn a_segment_without_material_is_named_by_its_muscle() {
        let model = human();
        let mut ws = factorable_workspace(&model);
        let m = model.muscle_index("ILPSO").unwrap();
        ws.segments[model.muscles[m].first_segment + 1].ds = -0.04;
        let why = why_not_positive_definite(&model, &ws);
        assert_eq!(
            why,
            format!("muscle {m} \"ILPSO\" segment 1 has material length -0.04 m")
        );
    }

    #[test]
    fn a_pivot_that_is_not_positive_is_named_by_its_coordinate() {
        let model = human();
        let mut ws = factorable_workspace(&model);
        let n = model.n_dof();
        // Coordinates 0 and 1 coupled so that the second pivot is 1 - 4 < 0.
        ws.hess[n] = 2.0;
        ws.hess[1] = 2.0;
        let why = why_not_positive_definite(&model, &ws);
        assert!(
            why.starts_with("no positive pivot at coordinate 1 (body \"foot\", y)"),
            "{why}"
        );
        // A strand node's coordinate is named by its muscle and node.
        let m = &model.muscles[model.muscle_index("VAS").unwrap()];
        let c = m.nodes[1].dof.unwrap();
        assert_eq!(
            coordinate(&model, c),
            format!("coordinate {c} (muscle \"VAS\", node 1, Sliding)")
        );
    }
}
