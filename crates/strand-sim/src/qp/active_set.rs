//! The active-set fast path: from a warm start (last step's active rows), the equality
//! constrained KKT solve of the active rows, accepted when the KKT conditions hold, else the
//! primal-dual active-set update, at most `max_iter` times.

use super::kkt::row;
use super::{QpProblem, QpStatus, QpWorkspace};

impl QpWorkspace {
    /// Active-set fast path for `problem` (its factor of H is used; H itself is not read).
    /// `warm` lists inequality rows believed active. On [`QpStatus::Converged`] writes v, the
    /// multipliers, and the new active inequality rows into `active_out`; otherwise
    /// [`QpStatus::IterationLimit`], [`QpStatus::InconsistentRows`] (inconsistent dependent
    /// equality rows) or, with the sparse KKT method, [`QpStatus::HessianNotPositiveDefinite`],
    /// and `v` is not to be used.
    #[inline(never)]
    pub fn solve_active_set(
        &mut self,
        problem: &QpProblem,
        warm: &[u32],
        max_iter: usize,
        tol: f64,
        v: &mut [f64],
        active_out: &mut Vec<u32>,
    ) -> QpStatus {
        let (fac, c, eq, ineq) = (problem.factor, problem.rhs, problem.eq, problem.ineq);
        let n = self.n;
        debug_assert_eq!(fac.n, n);
        self.sync(fac);
        let m_eq = eq.len;
        let m_tot = m_eq + ineq.len;
        debug_assert!(m_tot <= self.cap);
        self.z.copy_from_slice(&c[..n]);
        if self.sparse.is_none() {
            fac.forward(&mut self.z);
        }
        self.in_active[..m_tot].fill(false);
        self.active.clear();
        for id in 0..m_eq {
            self.active.push(id);
            self.in_active[id] = true;
        }
        for &w in warm {
            let id = m_eq + w as usize;
            if id < m_tot && !self.in_active[id] {
                self.active.push(id);
                self.in_active[id] = true;
            }
        }
        let mut vmax;
        for iter in 1..=max_iter as u32 {
            if let Err(status) = self.solve_active(problem, v) {
                return status;
            }
            vmax = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let lam_max = self.lam[..self.active.len()]
                .iter()
                .fold(0.0f64, |a, x| a.max(x.abs()));
            let lam_tol = tol * (1.0 + lam_max);
            // Check KKT conditions and build the next set.
            let mut ok = true;
            self.next.clear();
            for p in 0..self.active.len() {
                let id = self.active[p];
                // Rows with a multiplier hold exactly (up to round-off); only dependent rows,
                // which took none, need their residual checked.
                let resid = || {
                    let (r, b) = row(eq, ineq, id);
                    (r.dot(v) - b, tol * (1.0 + b.abs() + vmax))
                };
                if id < m_eq {
                    if self.dropped[p] {
                        let (resid, ftol) = resid();
                        if resid.abs() > ftol * 1e3 {
                            return QpStatus::InconsistentRows;
                        }
                    }
                    self.next.push(id);
                } else if self.dropped[p] {
                    let (resid, ftol) = resid();
                    if resid < -ftol {
                        ok = false;
                    }
                    // keep it: it may become independent as the set changes
                    self.next.push(id);
                } else if self.lam[p] < -lam_tol {
                    ok = false; // drop it
                } else {
                    self.next.push(id);
                }
            }
            let rows = ineq.rows[..ineq.len].iter().zip(&ineq.b).zip(&ineq.norm1);
            for (i, ((r, &b), &norm1)) in rows.enumerate() {
                let id = m_eq + i;
                // |a . v| <= norm1 vmax: a row with b <= -norm1 vmax holds with a margin far
                // above round-off (the check below could not fail), so its dot is skipped.
                if !self.in_active[id] && b + norm1 * vmax > 0.0 {
                    let resid = r.dot(v) - b;
                    if resid < -tol * (1.0 + b.abs() + vmax) {
                        ok = false;
                        self.next.push(id);
                    }
                }
            }
            if ok {
                self.multipliers[..m_tot].fill(0.0);
                active_out.clear();
                for p in 0..self.active.len() {
                    let id = self.active[p];
                    self.multipliers[id] = self.lam[p];
                    if id >= m_eq {
                        active_out.push((id - m_eq) as u32);
                    }
                }
                return QpStatus::Converged { iterations: iter };
            }
            self.in_active[..m_tot].fill(false);
            std::mem::swap(&mut self.active, &mut self.next);
            for &id in &self.active {
                self.in_active[id] = true;
            }
        }
        QpStatus::IterationLimit {
            iterations: max_iter as u32,
        }
    }
}
