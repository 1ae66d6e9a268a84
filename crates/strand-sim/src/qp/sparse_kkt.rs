//! H, a set of constraint rows => the KKT system `[H A'; A 0] (v, -lam) = (c, b)` factored as
//! one sparse `L D L'` (`ldl.rs`), for models whose range-space solve (the Schur complement
//! `A H^-1 A'` of every active row against every other, O(m^2 n)) costs more than their size
//! warrants: long chains and full skeletons.
//!
//! The ordering makes the factor sparse and the factorisation stable without pivoting: H's
//! coordinates in a minimum-degree order of the graph of H plus every row's columns (computed
//! once, at the first factorisation), and each constraint row right after the last of its
//! coordinates. A row's pivot is then `-(a S^-1 a')` for a positive definite S (the part of H
//! eliminated before it, updated by the rows before it), negative unless the row depends on
//! earlier ones (then it is dropped, `ldl.rs`), and every coordinate's pivot is positive when
//! H is positive definite. For a chain the factor is banded, for a tree it follows the tree:
//! the cost is linear in the number of bodies.

use super::kkt::row;
use super::ldl::{Ldl, LdlFailure};
use crate::dense::RowSet;
use std::collections::BTreeSet;

/// Relative size below which a constraint row's pivot counts as vanishing (a dependent row);
/// the range-space solve's semidefinite Cholesky uses the same.
const DROP_TOL: f64 = 1e-11;

/// The sparse KKT solver of one model: H's graph, the coordinate order, and the analyses of
/// the last two row sets it factored (a step alternates between the velocity solve's active
/// set and the projection's rows, and both mostly repeat from step to step).
#[derive(Debug, Clone)]
pub(crate) struct SparseKkt {
    n: usize,
    /// H's graph: the coordinates coupled to coordinate i are `adj[adj_ptr[i]..adj_ptr[i + 1]]`
    /// (i itself left out).
    adj_ptr: Vec<usize>,
    adj: Vec<usize>,
    /// Coordinates in elimination order (empty until the first factorisation).
    order: Vec<usize>,
    /// Per coordinate, its place in `order`.
    rank: Vec<usize>,
    /// Per row of the list: the rank of its last coordinate; per rank: rows placed after it.
    key: Vec<usize>,
    count: Vec<usize>,
    /// The rows of the list bucketed by `key`, in list order within a bucket.
    bucket: Vec<usize>,
    /// The pattern signature of the row set being factored (scratch).
    signature: Vec<usize>,
    /// Values of the assembled matrix (scratch) and the solve's right-hand side.
    kx: Vec<f64>,
    x: Vec<f64>,
    slots: [Slot; 2],
    /// H alone (no rows), analysed once: the check that H is positive definite, which the KKT
    /// factor's coordinate pivots do not make (a coordinate after a row has a pivot of H
    /// restricted by that row, positive when H is positive definite on the row's null space).
    h_alone: Slot,
    /// The slot of the last factorisation.
    current: usize,
    /// Factorisations so far (the slots' recency).
    clock: u64,
    /// The rows of the last factorisation (ids) and the epoch of H it factored
    /// (`Factor::epoch`), for [`SparseKkt::solve_subset`].
    last_rows: Vec<usize>,
    last_epoch: Option<u64>,
    /// Scratch of `solve_subset`: per row id, 1 + its position in `last_rows` (0: absent);
    /// per row of `last_rows`, 1 + its position in the subset (0: removed); the removed rows;
    /// their solves `K^-1 e_r`; the Schur complement on them.
    mark: Vec<usize>,
    in_subset: Vec<usize>,
    removed: Vec<usize>,
    zs: Vec<f64>,
    schur: [[f64; MAX_REMOVED + 1]; MAX_REMOVED],
}

/// Most rows [`SparseKkt::solve_subset`] frees before a refactorisation is the cheaper way.
const MAX_REMOVED: usize = 4;

/// One row set's analysis: where every coordinate and row sits, the pattern of the KKT matrix
/// and its `L D L'` factor.
#[derive(Debug, Clone, Default)]
struct Slot {
    /// The row set's signature (`SparseKkt::signature`); empty: unused.
    signature: Vec<usize>,
    /// Per place: a coordinate `< n`, or `n + p` for row `p` of the row list.
    node: Vec<usize>,
    /// Per coordinate and per row of the list: its place.
    place: Vec<usize>,
    row_place: Vec<usize>,
    kp: Vec<usize>,
    ki: Vec<usize>,
    /// Per entry of `ki` in a coordinate's column: where in H (row-major, lower triangle) its
    /// value is (unused in a row's column).
    hsrc: Vec<usize>,
    negative: Vec<bool>,
    ldl: Ldl,
    m: usize,
    used: u64,
}

impl SparseKkt {
    /// The solver for n x n Hessians whose lower triangle's row i couples the columns
    /// `pattern[i]` (each below i; the diagonal is implied).
    pub fn new(n: usize, pattern: &[Vec<usize>]) -> Self {
        let mut sets = vec![BTreeSet::new(); n];
        for (i, cols) in pattern.iter().enumerate() {
            for &j in cols {
                if j != i {
                    sets[i].insert(j);
                    sets[j].insert(i);
                }
            }
        }
        let mut adj_ptr = vec![0];
        let mut adj = Vec::new();
        for s in &sets {
            adj.extend(s.iter().copied());
            adj_ptr.push(adj.len());
        }
        Self {
            n,
            adj_ptr,
            adj,
            order: Vec::new(),
            rank: vec![0; n],
            key: Vec::new(),
            count: vec![0; n + 1],
            bucket: Vec::new(),
            signature: Vec::new(),
            kx: Vec::new(),
            x: Vec::new(),
            slots: Default::default(),
            h_alone: Slot::default(),
            current: 0,
            clock: 0,
            last_rows: Vec::new(),
            last_epoch: None,
            mark: Vec::new(),
            in_subset: Vec::new(),
            removed: Vec::new(),
            zs: Vec::new(),
            schur: [[0.0; MAX_REMOVED + 1]; MAX_REMOVED],
        }
    }

    /// The coordinate order: minimum degree on H's graph plus a clique per row of `eq` and
    /// `ineq` at the first factorisation (ties to the lowest coordinate). Every inequality row
    /// is always present and its columns are fixed by the model, so the order is a function of
    /// the model (the friction pin's row, present or not, couples one body's own coordinates,
    /// already a clique of H). Any order gives a correct factor; this one keeps it sparse.
    fn compute_order(&mut self, eq: &RowSet, ineq: &RowSet) {
        let n = self.n;
        let mut sets: Vec<BTreeSet<usize>> = (0..n)
            .map(|i| {
                self.adj[self.adj_ptr[i]..self.adj_ptr[i + 1]]
                    .iter()
                    .copied()
                    .collect()
            })
            .collect();
        let rows = eq.rows[..eq.len].iter().chain(&ineq.rows[..ineq.len]);
        for r in rows {
            let (idx, _) = r.entries();
            for &a in idx {
                for &b in idx {
                    if a != b && a < n && b < n {
                        sets[a].insert(b);
                    }
                }
            }
        }
        let mut alive = vec![true; n];
        self.order.clear();
        for _ in 0..n {
            let i = (0..n)
                .filter(|&i| alive[i])
                .min_by_key(|&i| (sets[i].len(), i))
                .expect("a coordinate is left");
            let nb: Vec<usize> = sets[i].iter().copied().collect();
            for &a in &nb {
                sets[a].remove(&i);
                for &b in &nb {
                    if a != b {
                        sets[a].insert(b);
                    }
                }
            }
            sets[i].clear();
            alive[i] = false;
            self.order.push(i);
        }
        for (r, &i) in self.order.iter().enumerate() {
            self.rank[i] = r;
        }
    }

    /// Assemble and factor the KKT matrix of H (`hess`, n x n row-major, lower triangle read)
    /// and the rows `rows` (ids: `< eq.len` an equality row, else inequality row
    /// `id - eq.len`); `epoch` names this H (`Factor::epoch`). A row set whose pattern was
    /// analysed by one of the last two factorisations reuses that analysis.
    pub fn factor(
        &mut self,
        hess: &[f64],
        epoch: u64,
        eq: &RowSet,
        ineq: &RowSet,
        rows: &[usize],
    ) -> Result<(), LdlFailure> {
        let n = self.n;
        self.last_rows.clear();
        self.last_rows.extend_from_slice(rows);
        self.last_epoch = None;
        if self.order.len() != n {
            self.compute_order(eq, ineq);
        }
        // The signature: every row's columns, in list order.
        self.signature.clear();
        self.signature.push(rows.len());
        for &id in rows {
            let (idx, _) = row(eq, ineq, id).0.entries();
            self.signature.push(idx.len());
            self.signature.extend_from_slice(idx);
        }
        self.clock += 1;
        let hit = (0..2).find(|&k| self.slots[k].signature == self.signature);
        let k = match hit {
            Some(k) => k,
            None => {
                let k = if self.slots[0].used <= self.slots[1].used {
                    0
                } else {
                    1
                };
                self.analyse(k, eq, ineq, rows);
                k
            }
        };
        self.current = k;
        self.slots[k].used = self.clock;
        let slot = &mut self.slots[k];
        fill_values(&mut self.kx, slot, n, hess, eq, ineq, rows);
        slot.ldl.refactor(&self.kx[..slot.ki.len()], DROP_TOL)?;
        self.last_epoch = Some(epoch);
        Ok(())
    }

    /// Is H (`hess`, n x n row-major, lower triangle read) positive definite? Its own
    /// `L D L'` in the coordinate order (the KKT layout without rows, analysed on the first
    /// call): every pivot positive.
    pub fn hessian_is_positive_definite(&mut self, hess: &[f64], eq: &RowSet, ineq: &RowSet) -> bool {
        let n = self.n;
        if self.order.len() != n {
            self.compute_order(eq, ineq);
        }
        let mut h = std::mem::take(&mut self.h_alone);
        if h.node.len() != n {
            self.signature.clear();
            self.signature.push(0);
            self.analyse_into(&mut h, eq, ineq, &[]);
        }
        fill_values(&mut self.kx, &h, n, hess, eq, ineq, &[]);
        let ok = h.ldl.refactor(&self.kx[..h.ki.len()], DROP_TOL).is_ok();
        self.h_alone = h;
        ok
    }

    /// Lay out the KKT matrix of `rows` in slot `k` and analyse its pattern.
    fn analyse(&mut self, k: usize, eq: &RowSet, ineq: &RowSet, rows: &[usize]) {
        let mut slot = std::mem::take(&mut self.slots[k]);
        self.analyse_into(&mut slot, eq, ineq, rows);
        self.slots[k] = slot;
    }

    /// Lay out the KKT matrix of `rows` in `slot` (signed with `self.signature`) and analyse
    /// its pattern.
    fn analyse_into(&mut self, slot: &mut Slot, eq: &RowSet, ineq: &RowSet, rows: &[usize]) {
        let n = self.n;
        let m = rows.len();
        let total = n + m;
        slot.signature.clear();
        slot.signature.extend_from_slice(&self.signature);
        slot.m = m;
        // Places: each row right after the last of its coordinates (an empty row at the end),
        // rows of the same coordinate in list order.
        self.key.resize(m, 0);
        slot.row_place.resize(m, 0);
        slot.place.resize(n, 0);
        self.count[..=n].fill(0);
        for (p, &id) in rows.iter().enumerate() {
            let (idx, _) = row(eq, ineq, id).0.entries();
            let r = idx.iter().map(|&c| self.rank[c]).max().unwrap_or(n - 1);
            self.key[p] = r;
            self.count[r + 1] += 1;
        }
        // count[r + 1] = rows after rank r; into the start of rank r's rows.
        for r in 0..n {
            self.count[r + 1] += self.count[r];
        }
        // Bucket the rows by rank (stable).
        self.bucket.resize(m, 0);
        for (p, &r) in self.key.iter().enumerate() {
            self.bucket[self.count[r]] = p;
            self.count[r] += 1;
        }
        // count[r] is now the end of rank r's rows; walk the ranks in order.
        slot.node.resize(total, 0);
        let (mut at, mut next_row) = (0, 0);
        for r in 0..n {
            let i = self.order[r];
            slot.node[at] = i;
            slot.place[i] = at;
            at += 1;
            while next_row < self.count[r] {
                let p = self.bucket[next_row];
                slot.node[at] = n + p;
                slot.row_place[p] = at;
                at += 1;
                next_row += 1;
            }
        }
        debug_assert_eq!(at, total);
        // The upper triangle's pattern, column by column (the order `factor` fills values in).
        slot.kp.clear();
        slot.ki.clear();
        slot.hsrc.clear();
        slot.negative.resize(total, false);
        slot.kp.push(0);
        for at in 0..total {
            let node = slot.node[at];
            if node < n {
                let i = node;
                slot.ki.push(at);
                slot.hsrc.push(i * n + i);
                for &j in &self.adj[self.adj_ptr[i]..self.adj_ptr[i + 1]] {
                    let pj = slot.place[j];
                    if pj < at {
                        let (hi, lo) = if i > j { (i, j) } else { (j, i) };
                        slot.ki.push(pj);
                        slot.hsrc.push(hi * n + lo);
                    }
                }
                slot.negative[at] = false;
            } else {
                let (idx, _) = row(eq, ineq, rows[node - n]).0.entries();
                for &c in idx {
                    slot.ki.push(slot.place[c]);
                    slot.hsrc.push(0);
                }
                slot.negative[at] = true;
            }
            slot.kp.push(slot.ki.len());
        }
        slot.ldl.analyse(total, &slot.kp, &slot.ki, &slot.negative);
        self.x.resize(self.x.len().max(total), 0.0);
    }

    /// With the last factorisation: solve for `v` and the rows' multipliers. `c` is the
    /// linear term (`None`: zero), `lam` holds the rows' right-hand sides b on entry and their
    /// multipliers on exit (0 for a dropped row, whose `dropped` entry is set).
    pub fn solve(&mut self, c: Option<&[f64]>, lam: &mut [f64], v: &mut [f64], dropped: &mut [bool]) {
        let n = self.n;
        let slot = &self.slots[self.current];
        let m = slot.m;
        let x = &mut self.x[..n + m];
        for i in 0..n {
            x[slot.place[i]] = c.map_or(0.0, |c| c[i]);
        }
        for p in 0..m {
            x[slot.row_place[p]] = lam[p];
        }
        slot.ldl.solve(x);
        for i in 0..n {
            v[i] = x[slot.place[i]];
        }
        for p in 0..m {
            let k = slot.row_place[p];
            dropped[p] = slot.ldl.dropped(k);
            // The system's unknown is -lam.
            lam[p] = if dropped[p] { 0.0 } else { -x[k] };
        }
    }

    /// With the last factorisation (of H at `epoch`, rows V): solve the KKT system of H and a
    /// subset W of V (`rows`, in any order) for c = 0 without factoring again. `lam` holds W's
    /// right-hand sides on entry and their multipliers on exit, `v` the solution, `dropped`
    /// is cleared. The rows of V outside W are freed: with `K_V x = r + E t`, E their unit
    /// columns, t is chosen so that their unknowns vanish (a Schur complement of their
    /// `K_V^-1` block, negative definite for independent rows), which leaves exactly W's system:
    /// 1 + |V \ W| solves. Returns false, writing nothing, where it does not apply: another
    /// H, W not inside V, a dropped row in V (removing a row may make it independent), or more
    /// than [`MAX_REMOVED`] rows to free.
    pub fn solve_subset(
        &mut self,
        epoch: u64,
        rows: &[usize],
        lam: &mut [f64],
        v: &mut [f64],
        dropped: &mut [bool],
    ) -> bool {
        if self.last_epoch != Some(epoch) {
            return false;
        }
        let n = self.n;
        let slot = &self.slots[self.current];
        let m = slot.m;
        if (0..m).any(|p| slot.ldl.dropped(slot.row_place[p])) {
            return false;
        }
        let top = self
            .last_rows
            .iter()
            .chain(rows)
            .copied()
            .max()
            .map_or(0, |t| t + 1);
        if self.mark.len() < top {
            self.mark.resize(top, 0);
        }
        for (p, &id) in self.last_rows.iter().enumerate() {
            self.mark[id] = p + 1;
        }
        self.in_subset.clear();
        self.in_subset.resize(m, 0);
        let mut inside = true;
        for (w, &id) in rows.iter().enumerate() {
            match self.mark[id] {
                0 => inside = false,
                p => self.in_subset[p - 1] = w + 1,
            }
        }
        for &id in &self.last_rows {
            self.mark[id] = 0;
        }
        self.removed.clear();
        self.removed.extend((0..m).filter(|&p| self.in_subset[p] == 0));
        let k = self.removed.len();
        if !inside || k > MAX_REMOVED || m - k != rows.len() {
            return false;
        }
        let total = n + m;
        // x0 = K^-1 (0, b_W, 0 on the freed rows); z_j = K^-1 e_{r_j}.
        let x = &mut self.x[..total];
        x.fill(0.0);
        for p in 0..m {
            if let Some(w) = self.in_subset[p].checked_sub(1) {
                x[slot.row_place[p]] = lam[w];
            }
        }
        slot.ldl.solve(x);
        self.zs.resize(total * MAX_REMOVED, 0.0);
        for (j, &r) in self.removed.iter().enumerate() {
            let z = &mut self.zs[j * total..(j + 1) * total];
            z.fill(0.0);
            z[slot.row_place[r]] = 1.0;
            slot.ldl.solve(z);
        }
        // S t = -x0 on the freed rows (Gaussian elimination with partial pivoting, k <= 4).
        let s = &mut self.schur;
        for (a, &ra) in self.removed.iter().enumerate() {
            let at = slot.row_place[ra];
            for b in 0..k {
                s[a][b] = self.zs[b * total + at];
            }
            s[a][k] = -x[at];
        }
        for col in 0..k {
            let piv = (col..k)
                .max_by(|&a, &b| s[a][col].abs().total_cmp(&s[b][col].abs()))
                .unwrap_or(col);
            s.swap(col, piv);
            let d = s[col][col];
            if !(d.abs() > 0.0) || !d.is_finite() {
                return false;
            }
            for r in col + 1..k {
                let f = s[r][col] / d;
                for c in col..=k {
                    s[r][c] -= f * s[col][c];
                }
            }
        }
        let mut t = [0.0; MAX_REMOVED];
        for a in (0..k).rev() {
            let mut acc = s[a][k];
            for b in a + 1..k {
                acc -= s[a][b] * t[b];
            }
            t[a] = acc / s[a][a];
        }
        for (j, &tj) in t.iter().enumerate().take(k) {
            let z = &self.zs[j * total..(j + 1) * total];
            for (xi, zi) in x.iter_mut().zip(z) {
                *xi += tj * zi;
            }
        }
        for i in 0..n {
            v[i] = x[slot.place[i]];
        }
        for p in 0..m {
            if let Some(w) = self.in_subset[p].checked_sub(1) {
                lam[w] = -x[slot.row_place[p]];
                dropped[w] = false;
            }
        }
        true
    }

    /// Entries of the last factor's L.
    #[cfg(test)]
    pub fn factor_nnz(&self) -> usize {
        self.slots[self.current].ldl.nnz()
    }
}

/// The values of the KKT matrix laid out in `slot` for H (`hess`) and `rows`, into `kx` in
/// the pattern's order: a coordinate's column from H through `hsrc`, a row's from its entries.
fn fill_values(
    kx: &mut Vec<f64>,
    slot: &Slot,
    n: usize,
    hess: &[f64],
    eq: &RowSet,
    ineq: &RowSet,
    rows: &[usize],
) {
    kx.resize(slot.ki.len(), 0.0);
    for (at, &node) in slot.node.iter().enumerate() {
        let (a, b) = (slot.kp[at], slot.kp[at + 1]);
        if node < n {
            for (x, &o) in kx[a..b].iter_mut().zip(&slot.hsrc[a..b]) {
                *x = hess[o];
            }
        } else {
            kx[a..b].copy_from_slice(row(eq, ineq, rows[node - n]).0.entries().1);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::qp::KktMethod;
    use crate::{step, Model, Workspace};

    /// A chain of `links` rods hanging from a fixed anchor, swinging.
    fn hanging_chain(links: usize) -> Model {
        let mut bodies = vec![
            r#"{ "name": "b0", "mass": 1e9, "inertia": 1e9, "size": [0.1, 0.1],
            "position": [0, 10], "fixed": true }"#
                .to_string(),
        ];
        let mut joints = Vec::new();
        for i in 1..=links {
            bodies.push(format!(
                r#"{{ "name": "b{i}", "mass": 1.0, "inertia": 0.01, "size": [0.2, 0.02], "angle": 0.4 }}"#
            ));
            let parent_anchor = if i == 1 { "[0, 0]" } else { "[-0.1, 0]" };
            joints.push(format!(
                r#"{{ "name": "j{i}", "parent": "b{}", "child": "b{i}", "parent_anchor": {parent_anchor},
                    "child_anchor": [0.1, 0] }}"#,
                i - 1
            ));
        }
        let json = format!(
            r#"{{ "name": "chain", "bodies": [{}], "joints": [{}] }}"#,
            bodies.join(","),
            joints.join(",")
        );
        Model::from_json_str(&json).expect("hanging chain")
    }

    /// `solve_subset` on the velocity solve's factor gives the projection's system (a subset
    /// of the rows, in another order, two rows freed) as a factorisation of that system does.
    #[test]
    fn a_subset_of_the_rows_solves_as_its_own_factorisation() {
        use super::SparseKkt;
        use crate::dense::RowSet;
        let n = 6;
        // H: diagonally dominant, coupling everything (the pattern says so).
        let mut hess = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                hess[i * n + j] = if i == j {
                    4.0 + i as f64
                } else {
                    0.3 + 0.1 * (i + 2 * j) as f64 / n as f64
                };
            }
        }
        let pattern: Vec<Vec<usize>> = (0..n).map(|i| (0..i).collect()).collect();
        let eq = RowSet::new(1);
        let mut ineq = RowSet::new(4);
        ineq.push(0.0, [0, 2], [1.0, -0.5]);
        ineq.push(0.0, [1, 4], [0.7, 1.0]);
        ineq.push(0.0, [3], [1.0]);
        ineq.push(0.0, [2, 5], [-1.0, 0.4]);
        let mut kkt = SparseKkt::new(n, &pattern);
        kkt.factor(&hess, 7, &eq, &ineq, &[0, 1, 2, 3]).expect("factor V");
        let subset = [3, 0];
        let b = [0.25, -0.4];
        let (mut lam, mut v, mut dropped) = (b, [0.0; 6], [true; 2]);
        assert!(kkt.solve_subset(7, &subset, &mut lam, &mut v, &mut dropped));
        assert!(
            !kkt.solve_subset(8, &subset, &mut b.clone(), &mut [0.0; 6], &mut [false; 2]),
            "another H"
        );
        assert!(
            !kkt.solve_subset(7, &[0, 4], &mut [0.0; 2], &mut [0.0; 6], &mut [false; 2]),
            "row 4 not in V"
        );
        kkt.factor(&hess, 7, &eq, &ineq, &subset).expect("factor W");
        let (mut lam2, mut v2, mut dropped2) = (b, [0.0; 6], [true; 2]);
        kkt.solve(None, &mut lam2, &mut v2, &mut dropped2);
        for (x, y) in v.iter().zip(&v2).chain(lam.iter().zip(&lam2)) {
            assert!((x - y).abs() < 1e-13, "{v:?} {lam:?} against {v2:?} {lam2:?}");
        }
        assert_eq!(dropped, [false; 2]);
        // The rows hold: a . v = b.
        for (w, &id) in subset.iter().enumerate() {
            assert!((ineq.row(id).dot(&v) - b[w]).abs() < 1e-13);
        }
    }

    /// The factor of a chain's KKT matrix is banded: its entries per unknown stay the same
    /// from 8 to 64 links (the Schur complement of the range-space method would be dense in
    /// the 2 rows per hinge).
    #[test]
    fn a_chains_factor_grows_linearly() {
        let mut per_unknown = Vec::new();
        for links in [8, 16, 32, 64] {
            let model = hanging_chain(links);
            let mut ws = Workspace::new(&model);
            ws.set_kkt_method(&model, KktMethod::SparseLdl);
            let mut state = model.initial_state();
            for _ in 0..20 {
                step(&model, &mut state, &mut ws, &[]).expect("step");
            }
            let sp = ws.qp.sparse.as_ref().expect("sparse method");
            let unknowns = model.n_dof() + ws.eq.len;
            per_unknown.push(sp.factor_nnz() as f64 / unknowns as f64);
        }
        eprintln!("entries of L per unknown, 8 / 16 / 32 / 64 links: {per_unknown:?}");
        assert!(per_unknown.iter().all(|&r| r > 1.0), "{per_unknown:?}");
        assert!(
            per_unknown[3] < 1.2 * per_unknown[0],
            "L per unknown: {per_unknown:?}"
        );
    }
}
