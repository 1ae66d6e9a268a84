//! Post-stabilisation's projection: `dq = argmin 1/2 dq' H dq  s.t.  a_i . dq = t_i` on the
//! velocity QP's factor and rows, reusing the fast path's Schur factor where it can; a held
//! inequality row whose multiplier comes out negative is let go and the projection made again.

use super::kkt::{failure_status, row, solve_schur};
use super::{QpProblem, QpStatus, QpWorkspace};
use crate::dense::{cholesky_semidefinite, RowSet};

impl QpWorkspace {
    /// Post-stabilisation projection `dq = argmin 1/2 dq' H dq  s.t.  a_i . dq = t_i` over all
    /// equality rows (targets `b_eq`) and the inequality rows listed in `extra` (index into
    /// `ineq`, target), with the rows and the factor of the step's velocity QP `problem` (its
    /// linear term is not read). When only equality rows take part and the fast path
    /// factorised a Schur complement, its leading block (the equality rows lead every active
    /// set) is reused as it is.
    ///
    /// An inequality row is held only while it pushes: where a held row's multiplier comes
    /// out negative (it would pull the bodies into the constraint, as two nearly parallel
    /// ground rows with slightly different depths do), the row with the most negative one is
    /// released and the projection made again, until every held row's multiplier is at least
    /// zero (at most `extra.len()` more solves; where none is negative, the first solve is the
    /// result). Returns how many rows were released.
    ///
    /// Fails with [`QpStatus::NonFinite`] for a non-finite correction and
    /// [`QpStatus::InconsistentRows`] for inconsistent targets of dependent rows (then `dq`
    /// is not to be used).
    #[inline(never)]
    pub fn project(
        &mut self,
        problem: &QpProblem,
        b_eq: &[f64],
        extra: &[(u32, f64)],
        tol: f64,
        dq: &mut [f64],
    ) -> Result<u32, QpStatus> {
        let (fac, eq, ineq) = (problem.factor, problem.eq, problem.ineq);
        self.sync(fac);
        let m_eq = eq.len;
        let mut rows = std::mem::take(&mut self.p_rows);
        rows.clear();
        rows.extend(0..m_eq);
        rows.extend(extra.iter().map(|&(i, _)| m_eq + i as usize));
        self.p_b[..m_eq].copy_from_slice(&b_eq[..m_eq]);
        for (b, &(_, t)) in self.p_b[m_eq..m_eq + extra.len()].iter_mut().zip(extra) {
            *b = t;
        }
        let mut released = 0u32;
        let outcome = loop {
            let reused = match self.project_rows(problem, &rows, tol, dq) {
                Ok(reused) => reused,
                Err(status) => break Err(status),
            };
            let m = rows.len();
            let dropped = if reused { &self.dropped } else { &self.p_dropped };
            // The held inequality row that pulls hardest (a dependent row has no multiplier).
            let mut pulls: Option<usize> = None;
            for (p, (&l, &d)) in self.lam[..m].iter().zip(&dropped[..m]).enumerate().skip(m_eq) {
                if !d && l < 0.0 && pulls.is_none_or(|w| l < self.lam[w]) {
                    pulls = Some(p);
                }
            }
            match pulls {
                Some(p) => {
                    rows.remove(p);
                    self.p_b.copy_within(p + 1..m, p);
                    released += 1;
                }
                None => {
                    break self
                        .check_projection(eq, ineq, &rows, dropped, tol, dq)
                        .map(|()| released)
                }
            }
        };
        self.p_rows = rows;
        outcome
    }

    /// One projection onto `rows` (targets `self.p_b`): `dq`, and the rows' multipliers in
    /// `self.lam`. Returns whether the fast path's Schur factor was used as it is (its
    /// dependent rows are then `self.dropped`, else `self.p_dropped`).
    fn project_rows(
        &mut self,
        problem: &QpProblem,
        rows: &[usize],
        tol: f64,
        dq: &mut [f64],
    ) -> Result<bool, QpStatus> {
        let (fac, eq, ineq) = (problem.factor, problem.eq, problem.ineq);
        let m_eq = eq.len;
        let m = rows.len();
        if let Some(sp) = self.sparse.as_mut() {
            // The velocity solve's factorisation (or the last projection's) where these rows
            // are among its rows, else one factorisation of H with these rows; the right-hand
            // side is (0, t).
            let lam = &mut self.lam;
            lam[..m].copy_from_slice(&self.p_b[..m]);
            // The subset solve loses digits where a freed row is nearly dependent on the
            // wanted ones: its result stands only if the wanted rows hold to the tolerance.
            let by_subset = sp.solve_subset(fac.epoch, rows, &mut lam[..m], dq, &mut self.p_dropped[..m])
                && rows_hold(eq, ineq, rows, &self.p_b[..m], tol, dq);
            if !by_subset {
                sp.factor(problem.hessian, fac.epoch, eq, ineq, rows)
                    .map_err(failure_status)?;
                lam[..m].copy_from_slice(&self.p_b[..m]);
                sp.solve(None, &mut lam[..m], dq, &mut self.p_dropped[..m]);
            }
            return Ok(false);
        }
        self.pending.clear();
        self.pending.extend_from_slice(rows);
        self.prepare(fac, eq, ineq);
        // The equality rows lead the last active set of the fast path: its Schur factor's
        // leading block is theirs. Reuse it as it is (only equality rows), or border it with
        // the extra rows; without it, factorise from scratch.
        let lead = if self.s_valid && self.s_m >= m_eq { m_eq } else { 0 };
        let reuse = m == m_eq && lead == m_eq && self.s_valid;
        if !reuse {
            let mut ps = std::mem::take(&mut self.p_s);
            for i in 0..lead {
                for (d, &x) in ps[i * m..i * m + i + 1].iter_mut().zip(&self.s[i * self.s_m..]) {
                    *d = x;
                }
            }
            self.p_dropped[..lead].copy_from_slice(&self.dropped[..lead]);
            self.p_inv[..lead].copy_from_slice(&self.s_inv[..lead]);
            self.schur(rows, lead, &mut ps);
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
        self.combine(fac, rows, &lam[..m], dq);
        self.lam = lam;
        Ok(reuse)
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

/// Do the rows `rows` (targets `b`) hold at `dq` to `tol * (1 + |b| + max |dq|)`?
fn rows_hold(eq: &RowSet, ineq: &RowSet, rows: &[usize], b: &[f64], tol: f64, dq: &[f64]) -> bool {
    let vmax = dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    rows.iter()
        .zip(b)
        .all(|(&id, &t)| (row(eq, ineq, id).0.dot(dq) - t).abs() <= tol * (1.0 + t.abs() + vmax))
}

#[cfg(test)]
mod tests {
    use super::super::{Factor, KktMethod, QpProblem, QpWorkspace};
    use crate::dense::RowSet;

    /// A 3 x 3 Hessian, diagonal 2, 3, 4 with H[1][0] = 0.5 (row-major), and the lower
    /// pattern of a dense one.
    fn small_hessian() -> (usize, Vec<f64>, Vec<Vec<usize>>) {
        let n = 3;
        let mut hess = vec![0.0; n * n];
        for (i, d) in [2.0, 3.0, 4.0].into_iter().enumerate() {
            hess[i * n + i] = d;
        }
        hess[n] = 0.5; // H[1][0]
        let pattern = (0..n).map(|i| (0..i).collect()).collect();
        (n, hess, pattern)
    }

    /// The velocity solve's rows are `a` and a row nearly parallel to it; the projection wants
    /// `a` alone. Freeing the near-parallel row on the velocity solve's factor loses digits
    /// (the residual of `a` came out 1.5e-6 at eps = 1e-5); the projection then factors its
    /// own rows, and `a . dq = t` holds to round-off.
    #[test]
    fn a_nearly_dependent_freed_row_falls_back_to_a_factorisation() {
        let (n, hess, pattern) = small_hessian();
        let eq = RowSet::new(1);
        let mut ineq = RowSet::new(2);
        let eps = 1e-5;
        ineq.push(0.0, [0, 1, 2], [1.0, 1.0, 0.5]);
        ineq.push(0.0, [0, 1, 2], [1.0, 1.0 + eps, 0.5]);
        let mut fac = Factor::new(&[0, 0, 0], KktMethod::SparseLdl);
        assert!(fac.factor(&hess));
        let mut qp = QpWorkspace::new(n, 2, KktMethod::SparseLdl, &pattern);
        qp.sparse
            .as_mut()
            .expect("sparse")
            .factor(&hess, fac.epoch, &eq, &ineq, &[0, 1])
            .expect("factor the velocity solve's rows");
        let c = [0.0; 3];
        let problem = QpProblem {
            hessian: &hess,
            factor: &fac,
            rhs: &c,
            eq: &eq,
            ineq: &ineq,
        };
        let t = 0.3;
        let mut dq = [0.0; 3];
        qp.project(&problem, &[], &[(0, t)], 1e-9, &mut dq)
            .expect("projection");
        let residual = ineq.row(0).dot(&dq) - t;
        assert!(residual.abs() < 1e-14, "a . dq - t = {residual:e}");
        // dq = H^-1 a' lam: H dq is parallel to a.
        let hd = [2.0 * dq[0] + 0.5 * dq[1], 0.5 * dq[0] + 3.0 * dq[1], 4.0 * dq[2]];
        let lam = hd[0];
        for (x, a) in hd.iter().zip([1.0, 1.0, 0.5]) {
            assert!((x - lam * a).abs() < 1e-14, "{hd:?}");
        }
    }

    /// Two nearly parallel inequality rows (the fish's tail and body corners on the ground
    /// under their hinge) with slightly different targets, beside an equality row. Held both
    /// as equalities, they take multipliers of opposite signs and a correction of
    /// (t2 - t1) / eps, about 300 times the targets; the active-set step lets go of the
    /// pulling row: the correction stays of the targets' size, the larger target is met and
    /// the other row holds. On both KKT methods.
    #[test]
    fn a_pulling_row_of_two_nearly_parallel_rows_is_let_go() {
        for method in [KktMethod::RangeSpace, KktMethod::SparseLdl] {
            let (n, hess, pattern) = small_hessian();
            let mut eq = RowSet::new(1);
            eq.push(0.0, [0, 2], [1.0, -1.0]);
            let mut ineq = RowSet::new(3);
            let eps = 1e-3;
            ineq.push(0.0, [2], [1.0]); // not violated: not held
            ineq.push(0.0, [0, 1, 2], [1.0, 1.0, 0.5]);
            ineq.push(0.0, [0, 1, 2], [1.0, 1.0 + eps, 0.5]);
            let mut fac = Factor::new(&[0, 0, 0], method);
            assert!(fac.factor(&hess));
            let mut qp = QpWorkspace::new(n, 4, method, &pattern);
            let c = [0.0; 3];
            let problem = QpProblem {
                hessian: &hess,
                factor: &fac,
                rhs: &c,
                eq: &eq,
                ineq: &ineq,
            };
            let (t1, t2) = (4.5e-9, 6.2e-9);
            let mut dq = [0.0; 3];
            let released = qp
                .project(&problem, &[0.0], &[(1, t1), (2, t2)], 1e-9, &mut dq)
                .expect("projection");
            let dq_max = dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(
                dq_max < 10.0 * t2,
                "{method:?}: correction {dq_max:e} for targets {t1:e}, {t2:e}"
            );
            assert_eq!(released, 1, "{method:?}");
            let (r1, r2) = (ineq.row(1).dot(&dq), ineq.row(2).dot(&dq));
            assert!(
                (r2 - t2).abs() < 1e-6 * t2,
                "{method:?}: a2 . dq = {r2:e}, target {t2:e}"
            );
            assert!(r1 >= t1, "{method:?}: a1 . dq = {r1:e}, target {t1:e}");
            assert!(eq.row(0).dot(&dq).abs() < 1e-6 * t2, "{method:?}: equality row");

            // Rows that both push are both held: nothing is released, both targets are met.
            let mut dq = [0.0; 3];
            let released = qp
                .project(&problem, &[0.0], &[(0, 3e-9), (1, t1)], 1e-9, &mut dq)
                .expect("projection");
            assert_eq!(released, 0, "{method:?}");
            for (i, t) in [(0, 3e-9), (1, t1)] {
                let r = ineq.row(i).dot(&dq);
                assert!(
                    (r - t).abs() < 1e-6 * t,
                    "{method:?}: row {i}: {r:e}, target {t:e}"
                );
            }
        }
    }
}
