//! The KKT machinery the active-set solve and the projection share: row solves `y_i = L^-1 a_i`
//! cached in groups of [`LANES`] for the current factor, the Schur complement `S = Y Y'` of a
//! set of rows, its semidefinite solve (dependent rows take no multiplier), the residuals of
//! the unconstrained solution and the combination `v = L^-T (z + Y' lam)`.

use super::{Factor, QpProblem, QpStatus, QpWorkspace, LANES};
use crate::dense::{backward, cholesky_semidefinite, forward, RowSet, SparseRow};

/// The status of a failed sparse KKT factorisation.
pub(super) fn failure_status(f: super::ldl::LdlFailure) -> QpStatus {
    match f {
        super::ldl::LdlFailure::NotPositive { .. } => QpStatus::HessianNotPositiveDefinite,
        super::ldl::LdlFailure::NonFinite { .. } => QpStatus::NonFinite,
    }
}

#[inline]
pub(super) fn row<'a>(eq: &'a RowSet, ineq: &'a RowSet, id: usize) -> (&'a SparseRow, f64) {
    if id < eq.len {
        (eq.row(id), eq.b[id])
    } else {
        let i = id - eq.len;
        (ineq.row(i), ineq.b[i])
    }
}

/// The multipliers of `S lam = r` for a semidefinite Cholesky factor of S (lower triangle,
/// row stride `stride`): dependent rows take none.
pub(super) fn solve_schur(
    s: &[f64],
    inv: &[f64],
    m: usize,
    stride: usize,
    dropped: &[bool],
    lam: &mut [f64],
) {
    let lam = &mut lam[..m];
    let dropped = &dropped[..m];
    let zero_dropped = |lam: &mut [f64]| {
        for (l, &d) in lam.iter_mut().zip(dropped) {
            if d {
                *l = 0.0;
            }
        }
    };
    zero_dropped(lam);
    forward(s, inv, m, stride, None, lam);
    zero_dropped(lam);
    backward(s, inv, m, stride, None, lam);
    zero_dropped(lam);
}

/// Forward substitution `L x = b` on one group of LANES interleaved right sides
/// (`x[k LANES + r]`), all zero before `first`: each lane is computed exactly as a single
/// solve would be, `x_i = (b_i - sum_k L_ik x_k) / L_ii` with k ascending (from row i's
/// envelope `env[i]` on: the terms before it are exact zeros).
#[inline(always)]
pub(super) fn forward_group(
    l: &[f64],
    inv: &[f64],
    env: Option<&[usize]>,
    n: usize,
    first: usize,
    x: &mut [f64],
) {
    assert!(l.len() >= n * n && inv.len() >= n && env.is_none_or(|e| e.len() >= n) && x.len() >= n * LANES);
    for (i, lrow) in l.chunks_exact(n).enumerate().take(n).skip(first) {
        let (done, rest) = x.split_at_mut(i * LANES);
        let xi = &mut rest[..LANES];
        let mut acc = [xi[0], xi[1], xi[2], xi[3]];
        let k0 = first.max(env.map_or(0, |e| e[i]));
        for (lk, xk) in lrow[k0..i].iter().zip(done[k0 * LANES..].chunks_exact(LANES)) {
            acc[0] -= lk * xk[0];
            acc[1] -= lk * xk[1];
            acc[2] -= lk * xk[2];
            acc[3] -= lk * xk[3];
        }
        let d = inv[i];
        for (x, a) in xi.iter_mut().zip(acc) {
            *x = a * d;
        }
    }
}

/// [`forward_group`] on two groups at once (`x0`, `x1`), both zero before `first`: one pass
/// over L for eight right sides, each lane bitwise as [`forward_group`] computes it.
#[inline(always)]
pub(super) fn forward_groups2(
    l: &[f64],
    inv: &[f64],
    env: Option<&[usize]>,
    n: usize,
    first: usize,
    x0: &mut [f64],
    x1: &mut [f64],
) {
    assert!(l.len() >= n * n && inv.len() >= n && env.is_none_or(|e| e.len() >= n));
    assert!(x0.len() >= n * LANES && x1.len() >= n * LANES);
    for (i, lrow) in l.chunks_exact(n).enumerate().take(n).skip(first) {
        let k0 = first.max(env.map_or(0, |e| e[i]));
        let (done0, rest0) = x0.split_at_mut(i * LANES);
        let (done1, rest1) = x1.split_at_mut(i * LANES);
        let (xi0, xi1) = (&mut rest0[..LANES], &mut rest1[..LANES]);
        let mut a0 = [xi0[0], xi0[1], xi0[2], xi0[3]];
        let mut a1 = [xi1[0], xi1[1], xi1[2], xi1[3]];
        let ks = done0[k0 * LANES..]
            .chunks_exact(LANES)
            .zip(done1[k0 * LANES..].chunks_exact(LANES));
        for (lk, (y0, y1)) in lrow[k0..i].iter().zip(ks) {
            a0[0] -= lk * y0[0];
            a0[1] -= lk * y0[1];
            a0[2] -= lk * y0[2];
            a0[3] -= lk * y0[3];
            a1[0] -= lk * y1[0];
            a1[1] -= lk * y1[1];
            a1[2] -= lk * y1[2];
            a1[3] -= lk * y1[3];
        }
        let d = inv[i];
        for (x, a) in xi0.iter_mut().zip(a0) {
            *x = a * d;
        }
        for (x, a) in xi1.iter_mut().zip(a1) {
            *x = a * d;
        }
    }
}

/// [`forward_group`] for lane `r` alone (the other lanes are left as they are).
#[inline(always)]
pub(super) fn forward_lane(
    l: &[f64],
    inv: &[f64],
    env: Option<&[usize]>,
    n: usize,
    first: usize,
    r: usize,
    x: &mut [f64],
) {
    assert!(
        l.len() >= n * n
            && inv.len() >= n
            && env.is_none_or(|e| e.len() >= n)
            && x.len() >= n * LANES
            && r < LANES
    );
    for (i, lrow) in l.chunks_exact(n).enumerate().take(n).skip(first) {
        let (done, rest) = x.split_at_mut(i * LANES);
        let mut acc = rest[r];
        let k0 = first.max(env.map_or(0, |e| e[i]));
        for (lk, xk) in lrow[k0..i].iter().zip(done[k0 * LANES..].chunks_exact(LANES)) {
            acc -= lk * xk[r];
        }
        rest[r] = acc * inv[i];
    }
}

impl QpWorkspace {
    /// Forget cached solves that belong to an older factor.
    pub(super) fn sync(&mut self, fac: &Factor) {
        if self.epoch != Some(fac.epoch) {
            self.epoch = Some(fac.epoch);
            self.forget();
        }
    }

    pub(super) fn forget(&mut self) {
        self.y_valid.fill(false);
        self.n_slots = 0;
        self.s_valid = false;
    }

    /// Solve the rows listed in `self.pending` that have no solve yet, in that order, into
    /// fresh groups (starting over when the groups run out: every listed row then gets one).
    pub(super) fn prepare(&mut self, fac: &Factor, eq: &RowSet, ineq: &RowSet) {
        let n = self.n;
        let fresh = self.pending.iter().filter(|&&id| !self.y_valid[id]).count();
        if fresh == 0 {
            return;
        }
        if self.n_slots / LANES + fresh.div_ceil(LANES) > self.groups {
            self.forget();
        }
        let mut slot = self.n_slots;
        for k in 0..self.pending.len() {
            let id = self.pending[k];
            if self.y_valid[id] {
                continue;
            }
            let (g, r) = (slot / LANES, slot % LANES);
            let block = &mut self.y[g * n * LANES..(g + 1) * n * LANES];
            if r == 0 {
                block.fill(0.0);
                self.group_first[g] = n;
            }
            let (rw, _) = row(eq, ineq, id);
            let (idx, val) = rw.entries();
            for (&c, &a) in idx.iter().zip(val) {
                block[c * LANES + r] += a;
            }
            let first = rw.first_col().min(n);
            self.y_first[id] = first;
            self.group_first[g] = self.group_first[g].min(first);
            self.y_slot[id] = slot;
            self.y_valid[id] = true;
            slot += 1;
        }
        // Two groups per pass over L where there are two, a lone row by itself.
        let (g0, g1) = (self.n_slots / LANES, slot.div_ceil(LANES));
        let mut g = g0;
        while g < g1 {
            let gs = n * LANES;
            if g + 1 < g1 {
                let first = self.group_first[g].min(self.group_first[g + 1]);
                let (b0, b1) = self.y[g * gs..(g + 2) * gs].split_at_mut(gs);
                match fac.envelope() {
                    None => forward_groups2(&fac.l, &fac.inv_diag, None, n, first, b0, b1),
                    Some(e) => forward_groups2(&fac.l, &fac.inv_diag, Some(e), n, first, b0, b1),
                }
                g += 2;
                continue;
            }
            let block = &mut self.y[g * gs..(g + 1) * gs];
            let (l, inv, f) = (&fac.l[..], &fac.inv_diag[..], self.group_first[g]);
            // One copy of each kernel per case (the dense one without the envelope's bookkeeping).
            match (slot - g * LANES == 1, fac.envelope()) {
                (true, None) => forward_lane(l, inv, None, n, f, 0, block),
                (true, Some(e)) => forward_lane(l, inv, Some(e), n, f, 0, block),
                (false, None) => forward_group(l, inv, None, n, f, block),
                (false, Some(e)) => forward_group(l, inv, Some(e), n, f, block),
            }
            g += 1;
        }
        self.n_slots = g1 * LANES;
    }

    /// How many leading `rows` sit in slots 0, 1, 2, ... in order (their solves then form
    /// whole groups, used together).
    pub(super) fn slot_prefix(&self, rows: &[usize]) -> usize {
        rows.iter()
            .enumerate()
            .take_while(|&(p, &id)| self.y_slot[id] == p)
            .count()
    }

    /// Rows `from..` of the lower triangle of the Schur complement `S = Y Y'` of `rows`, into
    /// `out` (row stride `rows.len()`); entry (p, q) is summed from row p's first nonzero
    /// column on.
    pub(super) fn schur(&self, rows: &[usize], from: usize, out: &mut [f64]) {
        let (n, y) = (self.n, &self.y[..]);
        let m = rows.len();
        let prefix = self.slot_prefix(rows);
        for (p, &ip) in rows.iter().enumerate().skip(from) {
            let fp = self.y_first[ip];
            let sp = self.y_slot[ip];
            let (gp, rp) = (sp / LANES, sp % LANES);
            let yp = &y[(gp * n + fp) * LANES..(gp + 1) * n * LANES];
            let out_p = &mut out[p * m..p * m + p + 1];
            // Against the rows of the prefix, two groups (or the last one) at a time.
            let in_prefix = prefix.min(p + 1);
            let groups = in_prefix.div_ceil(LANES);
            let mut store = |g: usize, acc: [f64; LANES]| {
                let q0 = g * LANES;
                let len = (in_prefix - q0).min(LANES);
                for (o, a) in out_p[q0..q0 + len].iter_mut().zip(acc) {
                    *o = a;
                }
            };
            let mut g = 0;
            while g + 1 < groups {
                let y0 = &y[(g * n + fp) * LANES..(g + 1) * n * LANES];
                let y1 = &y[((g + 1) * n + fp) * LANES..(g + 2) * n * LANES];
                let (mut a0, mut a1) = ([0.0f64; LANES], [0.0f64; LANES]);
                let ks = y0.chunks_exact(LANES).zip(y1.chunks_exact(LANES));
                for (a, (b0, b1)) in yp.chunks_exact(LANES).zip(ks) {
                    let x = a[rp];
                    a0[0] += x * b0[0];
                    a0[1] += x * b0[1];
                    a0[2] += x * b0[2];
                    a0[3] += x * b0[3];
                    a1[0] += x * b1[0];
                    a1[1] += x * b1[1];
                    a1[2] += x * b1[2];
                    a1[3] += x * b1[3];
                }
                store(g, a0);
                store(g + 1, a1);
                g += 2;
            }
            if g < groups {
                let yg = &y[(g * n + fp) * LANES..(g + 1) * n * LANES];
                let mut acc = [0.0f64; LANES];
                for (a, b) in yp.chunks_exact(LANES).zip(yg.chunks_exact(LANES)) {
                    let x = a[rp];
                    acc[0] += x * b[0];
                    acc[1] += x * b[1];
                    acc[2] += x * b[2];
                    acc[3] += x * b[3];
                }
                store(g, acc);
            }
            // Against the others, one at a time.
            for q in in_prefix..=p {
                let sq = self.y_slot[rows[q]];
                let (gq, rq) = (sq / LANES, sq % LANES);
                let yq = &y[(gq * n + fp) * LANES..(gq + 1) * n * LANES];
                let mut acc = 0.0;
                for (a, b) in yp.chunks_exact(LANES).zip(yq.chunks_exact(LANES)) {
                    acc += a[rp] * b[rq];
                }
                out_p[q] = acc;
            }
        }
    }

    /// `lam[p] = b_p - y_p . z` for the active rows (the residuals of the unconstrained
    /// solution).
    pub(super) fn residuals(&mut self, eq: &RowSet, ineq: &RowSet) {
        let n = self.n;
        let m = self.active.len();
        let prefix = self.slot_prefix(&self.active);
        for g in 0..prefix.div_ceil(LANES) {
            let f = self.group_first[g];
            let yg = &self.y[(g * n + f) * LANES..(g + 1) * n * LANES];
            let mut acc = [0.0f64; LANES];
            for (b, zk) in yg.chunks_exact(LANES).zip(&self.z[f..]) {
                acc[0] += b[0] * zk;
                acc[1] += b[1] * zk;
                acc[2] += b[2] * zk;
                acc[3] += b[3] * zk;
            }
            for (r, a) in acc.into_iter().enumerate().take(prefix - g * LANES) {
                let p = g * LANES + r;
                self.lam[p] = row(eq, ineq, self.active[p]).1 - a;
            }
        }
        for p in prefix..m {
            let id = self.active[p];
            let (f, sp) = (self.y_first[id], self.y_slot[id]);
            let (g, r) = (sp / LANES, sp % LANES);
            let yg = &self.y[(g * n + f) * LANES..(g + 1) * n * LANES];
            let mut acc = 0.0;
            for (b, zk) in yg.chunks_exact(LANES).zip(&self.z[f..]) {
                acc += b[r] * zk;
            }
            self.lam[p] = row(eq, ineq, id).1 - acc;
        }
    }

    /// `out = L^-T (out + sum_p lam_p y_p)` over `rows` (in their order).
    pub(super) fn combine(&self, fac: &Factor, rows: &[usize], lam: &[f64], out: &mut [f64]) {
        let (n, y) = (self.n, &self.y[..]);
        let m = rows.len();
        let prefix = self.slot_prefix(rows);
        for g in 0..prefix.div_ceil(LANES) {
            let mut l = [0.0f64; LANES];
            let used = (prefix - g * LANES).min(LANES);
            for (d, &x) in l.iter_mut().zip(&lam[g * LANES..g * LANES + used]) {
                *d = x;
            }
            let f = self.group_first[g];
            let yg = &y[(g * n + f) * LANES..(g + 1) * n * LANES];
            // Lanes without a multiplier (zero, or not in `rows`) add 0 * y = +-0: no change.
            for (t, b) in out[f..n].iter_mut().zip(yg.chunks_exact(LANES)) {
                *t = *t + l[0] * b[0] + l[1] * b[1] + l[2] * b[2] + l[3] * b[3];
            }
        }
        for p in prefix..m {
            let (ip, l) = (rows[p], lam[p]);
            if l != 0.0 {
                let (f, sp) = (self.y_first[ip], self.y_slot[ip]);
                let (g, r) = (sp / LANES, sp % LANES);
                let yg = &y[(g * n + f) * LANES..(g + 1) * n * LANES];
                for (t, b) in out[f..n].iter_mut().zip(yg.chunks_exact(LANES)) {
                    *t += l * b[r];
                }
            }
        }
        fac.backward(out);
    }
    /// Solve the equality-constrained KKT system for the rows in `self.active`, writing v and
    /// the multipliers `self.lam` (`self.z` holds `L^-1 c`, or c itself for the sparse
    /// method). Fails only in the sparse method, on an H that is not positive definite.
    pub(super) fn solve_active(&mut self, problem: &QpProblem, v: &mut [f64]) -> Result<(), QpStatus> {
        let (fac, eq, ineq) = (problem.factor, problem.eq, problem.ineq);
        let m = self.active.len();
        if let Some(sp) = self.sparse.as_mut() {
            sp.factor(problem.hessian, fac.epoch, eq, ineq, &self.active)
                .map_err(failure_status)?;
            for (l, &id) in self.lam[..m].iter_mut().zip(&self.active) {
                *l = row(eq, ineq, id).1;
            }
            sp.solve(Some(&self.z), &mut self.lam[..m], v, &mut self.dropped[..m]);
            return Ok(());
        }
        self.pending.clear();
        self.pending.extend_from_slice(&self.active);
        self.prepare(fac, eq, ineq);
        // With z = L^-1 c (so the unconstrained solution is v0 = L^-T z): r = b - A v0 =
        // b - Y z, S = Y Y' (its lower triangle: all the factorisation reads).
        self.residuals(eq, ineq);
        let mut s = std::mem::take(&mut self.s);
        self.schur(&self.active, 0, &mut s);
        self.s = s;
        cholesky_semidefinite(&mut self.s, m, m, 0, 1e-11, &mut self.dropped, &mut self.s_inv);
        self.s_m = m;
        self.s_valid = true;
        solve_schur(&self.s, &self.s_inv, m, m, &self.dropped, &mut self.lam);
        // v = L^-T (z + Y' lam)
        v.copy_from_slice(&self.z);
        self.combine(fac, &self.active, &self.lam[..m], v);
        Ok(())
    }
}
