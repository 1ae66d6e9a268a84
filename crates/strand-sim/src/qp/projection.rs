//! Post-stabilisation's projection: `dq = argmin 1/2 dq' H dq  s.t.  a_i . dq = t_i` on the
//! velocity QP's factor and rows, reusing the fast path's Schur factor where it can.

use super::kkt::{row, solve_schur};
use super::{QpProblem, QpStatus, QpWorkspace};
use crate::dense::{cholesky_semidefinite, RowSet};

impl QpWorkspace {
    /// Post-stabilisation projection `dq = argmin 1/2 dq' H dq  s.t.  a_i . dq = t_i` over all
    /// equality rows (targets `b_eq`) and the inequality rows listed in `extra` (index into
    /// `ineq`, target), with the rows and the factor of the step's velocity QP `problem` (its
    /// linear term is not read). When only equality rows take part and the fast path
    /// factorised a Schur complement, its leading block (the equality rows lead every active
    /// set) is reused as it is. Fails with [`QpStatus::NonFinite`] for a non-finite correction
    /// and [`QpStatus::InconsistentRows`] for inconsistent targets of dependent rows (then `dq`
    /// is not to be used).
    #[inline(never)]
    pub fn project(
        &mut self,
        problem: &QpProblem,
        b_eq: &[f64],
        extra: &[(u32, f64)],
        tol: f64,
        dq: &mut [f64],
    ) -> Result<(), QpStatus> {
        let (fac, eq, ineq) = (problem.factor, problem.eq, problem.ineq);
        self.sync(fac);
        let m_eq = eq.len;
        let m = m_eq + extra.len();
        let mut rows = std::mem::take(&mut self.p_rows);
        rows.clear();
        rows.extend(0..m_eq);
        rows.extend(extra.iter().map(|&(i, _)| m_eq + i as usize));
        self.p_b[..m_eq].copy_from_slice(&b_eq[..m_eq]);
        for (b, &(_, t)) in self.p_b[m_eq..m].iter_mut().zip(extra) {
            *b = t;
        }
        if let Some(sp) = self.sparse.as_mut() {
            // The velocity solve's factorisation where these rows are among its rows, else one
            // factorisation of H with these rows; the right-hand side is (0, t).
            let mut lam = std::mem::take(&mut self.lam);
            lam[..m].copy_from_slice(&self.p_b[..m]);
            if !sp.solve_subset(fac.epoch, &rows, &mut lam[..m], dq, &mut self.p_dropped[..m]) {
                if sp.factor(problem.hessian, fac.epoch, eq, ineq, &rows).is_err() {
                    self.lam = lam;
                    self.p_rows = rows;
                    return Err(QpStatus::HessianNotPositiveDefinite);
                }
                lam[..m].copy_from_slice(&self.p_b[..m]);
                sp.solve(None, &mut lam[..m], dq, &mut self.p_dropped[..m]);
            }
            self.lam = lam;
            let outcome = self.check_projection(eq, ineq, &rows, &self.p_dropped, tol, dq);
            self.p_rows = rows;
            return outcome;
        }
        self.pending.clear();
        self.pending.extend_from_slice(&rows);
        self.prepare(fac, eq, ineq);
        // The equality rows lead the last active set of the fast path: its Schur factor's
        // leading block is theirs. Reuse it as it is (only equality rows), or border it with
        // the extra rows; without it, factorise from scratch.
        let lead = if self.s_valid && self.s_m >= m_eq { m_eq } else { 0 };
        let reuse = extra.is_empty() && lead == m_eq && self.s_valid;
        if !reuse {
            let mut ps = std::mem::take(&mut self.p_s);
            for i in 0..lead {
                for (d, &x) in ps[i * m..i * m + i + 1].iter_mut().zip(&self.s[i * self.s_m..]) {
                    *d = x;
                }
            }
            self.p_dropped[..lead].copy_from_slice(&self.dropped[..lead]);
            self.p_inv[..lead].copy_from_slice(&self.s_inv[..lead]);
            self.schur(&rows, lead, &mut ps);
            self.p_s = ps;
            cholesky_semidefinite(
                &mut self.p_s,
                m,
                m,
                lead,
                1e-11,
                &mut self.p_dropped,
                &mut self.p_inv,
            );
        }
        let (s, inv, stride, dropped) = if reuse {
            (&self.s[..], &self.s_inv[..], self.s_m, &self.dropped[..])
        } else {
            (&self.p_s[..], &self.p_inv[..], m, &self.p_dropped[..])
        };
        let mut lam = std::mem::take(&mut self.lam);
        lam[..m].copy_from_slice(&self.p_b[..m]);
        solve_schur(s, inv, m, stride, dropped, &mut lam);
        dq.fill(0.0);
        self.combine(fac, &rows, &lam[..m], dq);
        let outcome = self.check_projection(eq, ineq, &rows, dropped, tol, dq);
        self.lam = lam;
        self.p_rows = rows;
        outcome
    }

    /// A projection's correction `dq` is finite, and dependent rows (`dropped`: no
    /// multiplier) meet their targets `p_b` anyway.
    fn check_projection(
        &self,
        eq: &RowSet,
        ineq: &RowSet,
        rows: &[usize],
        dropped: &[bool],
        tol: f64,
        dq: &[f64],
    ) -> Result<(), QpStatus> {
        let vmax = dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let finite = dq.iter().all(|x| x.is_finite());
        let mut consistent = true;
        for (p, &id) in rows.iter().enumerate() {
            if dropped[p] {
                let (r, _) = row(eq, ineq, id);
                let b = self.p_b[p];
                if (r.dot(dq) - b).abs() > tol * (1.0 + b.abs() + vmax) * 1e3 {
                    consistent = false;
                }
            }
        }
        if !finite {
            Err(QpStatus::NonFinite)
        } else if !consistent {
            Err(QpStatus::InconsistentRows)
        } else {
            Ok(())
        }
    }
}
