//! The Clarabel adapter: a [`QpProblem`] as Clarabel's conic problem (P the upper triangle of
//! H, equalities in a zero cone, inequalities negated into the nonnegative cone), solved at
//! tight tolerances first, then looser; Clarabel's status is the [`QpStatus`].

use super::{QpProblem, QpStatus};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Clarabel reference solve of `problem` (H is read, its factor is not). Solved (a
/// [`QpStatus::Clarabel`] whose [`QpStatus::is_solved`] holds), it writes v and the active
/// inequality rows (those with a positive dual); otherwise the status says why not.
pub(crate) fn solve(problem: &QpProblem, v: &mut [f64], active_out: &mut Vec<u32>) -> QpStatus {
    let (h, c, eq, ineq) = (problem.hessian, problem.rhs, problem.eq, problem.ineq);
    let n = problem.factor.n;
    // P: upper triangle of H (from its lower triangle, the part the step assembles), dense
    // pattern (structural zeros kept).
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(h[j * n + i]);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(n, n, colptr, rowval, nzval);
    let q: Vec<f64> = c[..n].iter().map(|x| -x).collect();
    let m_eq = eq.len;
    let m = m_eq + ineq.len;
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    // Dense copies of the rows (this path allocates; it is the reference and the fallback).
    let mut dense = vec![0.0; m * n];
    for i in 0..m_eq {
        eq.dense_into(i, &mut dense[i * n..(i + 1) * n]);
    }
    for i in 0..ineq.len {
        ineq.dense_into(i, &mut dense[(m_eq + i) * n..(m_eq + i + 1) * n]);
    }
    for j in 0..n {
        for i in 0..m_eq {
            rowval.push(i);
            nzval.push(dense[i * n + j]);
        }
        for i in 0..ineq.len {
            rowval.push(m_eq + i);
            nzval.push(-dense[(m_eq + i) * n + j]);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, n, colptr, rowval, nzval);
    let mut b = Vec::with_capacity(m);
    b.extend_from_slice(&eq.b[..m_eq]);
    b.extend(ineq.b[..ineq.len].iter().map(|x| -x));
    let mut cones = Vec::new();
    if m_eq > 0 {
        cones.push(SupportedConeT::ZeroConeT(m_eq));
    }
    if ineq.len > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(ineq.len));
    }
    // Tight tolerances first; if Clarabel stalls there, once more at its defaults (1e-8).
    let mut last = None;
    // Only `Solved` counts at the tight levels: `AlmostSolved` there can be far off (seen: 5e-2).
    for (level, tol) in [1e-12, 1e-10, 1e-8].into_iter().enumerate() {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .max_iter(200)
            .build();
        let settings = match settings {
            Ok(s) => s,
            Err(e) => return QpStatus::ClarabelRefused(format!("bad Clarabel settings: {e}")),
        };
        let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, settings) {
            Ok(s) => s,
            Err(e) => return QpStatus::ClarabelRefused(format!("malformed QP: {e}")),
        };
        solver.solve();
        let sol = &solver.solution;
        let accept = match sol.status {
            SolverStatus::Solved => true,
            SolverStatus::AlmostSolved => level == 2,
            _ => false,
        };
        if !accept {
            last = Some(QpStatus::Clarabel {
                status: sol.status,
                tolerance: tol,
            });
            continue;
        }
        if sol.x.iter().any(|x| !x.is_finite()) {
            return QpStatus::NonFinite;
        }
        v[..n].copy_from_slice(&sol.x);
        active_out.clear();
        let zmax = sol.z[m_eq..].iter().fold(0.0f64, |a, z| a.max(z.abs()));
        for i in 0..ineq.len {
            if sol.z[m_eq + i] > 1e-7 * (1.0 + zmax) {
                active_out.push(i as u32);
            }
        }
        return QpStatus::Clarabel {
            status: sol.status,
            tolerance: tol,
        };
    }
    // (Three levels were tried: `last` is the third's status.)
    last.unwrap_or(QpStatus::ClarabelRefused("no tolerance level tried".into()))
}
