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

use super::ldl::{Ldl, NotQuasidefinite};
use crate::dense::RowSet;
use std::collections::BTreeSet;

/// Relative size below which a constraint row's pivot counts as vanishing (a dependent row);
/// the range-space solve's semidefinite Cholesky uses the same.
const DROP_TOL: f64 = 1e-11;

/// The sparse KKT solver of one model: H's graph, the coordinate order, and the buffers of the
/// assembled matrix and its factor.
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
    /// Per place of the assembled matrix: a coordinate `< n`, or `n + p` for row `p` of the
    /// row list.
    node: Vec<usize>,
    /// Per coordinate and per row of the list: its place.
    place: Vec<usize>,
    row_place: Vec<usize>,
    /// Per row of the list: the rank of its last coordinate; per rank: rows placed after it.
    key: Vec<usize>,
    count: Vec<usize>,
    /// The rows of the list bucketed by `key`, in list order within a bucket.
    bucket: Vec<usize>,
    kp: Vec<usize>,
    ki: Vec<usize>,
    kx: Vec<f64>,
    negative: Vec<bool>,
    ldl: Ldl,
    x: Vec<f64>,
    /// Rows in the last factorisation.
    m: usize,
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
            node: Vec::new(),
            place: vec![0; n],
            row_place: Vec::new(),
            key: Vec::new(),
            count: vec![0; n + 1],
            bucket: Vec::new(),
            kp: Vec::new(),
            ki: Vec::new(),
            kx: Vec::new(),
            negative: Vec::new(),
            ldl: Ldl::default(),
            x: Vec::new(),
            m: 0,
        }
    }

    /// The coordinate order: minimum degree on H's graph plus a clique per row of `eq` and
    /// `ineq` (ties to the lowest coordinate, so the order is a function of the model).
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
    /// `id - eq.len`).
    pub fn factor(
        &mut self,
        hess: &[f64],
        eq: &RowSet,
        ineq: &RowSet,
        rows: &[usize],
    ) -> Result<(), NotQuasidefinite> {
        let n = self.n;
        if self.order.len() != n {
            self.compute_order(eq, ineq);
        }
        let m = rows.len();
        self.m = m;
        let total = n + m;
        let row_of = |id: usize| {
            if id < eq.len {
                eq.row(id)
            } else {
                ineq.row(id - eq.len)
            }
        };
        // Places: each row right after the last of its coordinates (an empty row at the end),
        // rows of the same coordinate in list order.
        self.key.resize(m, 0);
        self.row_place.resize(m, 0);
        self.count[..=n].fill(0);
        for (p, &id) in rows.iter().enumerate() {
            let (idx, _) = row_of(id).entries();
            let k = idx.iter().map(|&c| self.rank[c]).max().unwrap_or(n - 1);
            self.key[p] = k;
            self.count[k + 1] += 1;
        }
        self.node.resize(total, 0);
        let mut at = 0;
        let mut next_row = 0;
        // count[r + 1] = rows after rank r; into the start of rank r's rows.
        for r in 0..n {
            self.count[r + 1] += self.count[r];
        }
        // Bucket the rows by rank (stable).
        self.x.resize(total, 0.0);
        self.bucket.resize(m, 0);
        for (p, &k) in self.key.iter().enumerate() {
            self.bucket[self.count[k]] = p;
            self.count[k] += 1;
        }
        // count[k] is now the end of rank k's rows; walk ranks in order.
        for r in 0..n {
            let i = self.order[r];
            self.node[at] = i;
            self.place[i] = at;
            at += 1;
            while next_row < self.count[r] {
                let p = self.bucket[next_row];
                self.node[at] = n + p;
                self.row_place[p] = at;
                at += 1;
                next_row += 1;
            }
        }
        debug_assert_eq!(at, total);
        // Columns of the upper triangle, place by place.
        self.kp.clear();
        self.ki.clear();
        self.kx.clear();
        self.negative.resize(total, false);
        self.kp.push(0);
        for k in 0..total {
            let node = self.node[k];
            if node < n {
                let i = node;
                self.ki.push(k);
                self.kx.push(hess[i * n + i]);
                for &j in &self.adj[self.adj_ptr[i]..self.adj_ptr[i + 1]] {
                    let pj = self.place[j];
                    if pj < k {
                        let (hi, lo) = if i > j { (i, j) } else { (j, i) };
                        self.ki.push(pj);
                        self.kx.push(hess[hi * n + lo]);
                    }
                }
                self.negative[k] = false;
            } else {
                let (idx, val) = row_of(rows[node - n]).entries();
                for (&c, &a) in idx.iter().zip(val) {
                    self.ki.push(self.place[c]);
                    self.kx.push(a);
                }
                self.negative[k] = true;
            }
            self.kp.push(self.ki.len());
        }
        self.ldl
            .factor(total, &self.kp, &self.ki, &self.kx, &self.negative, DROP_TOL)
    }

    /// With the last factorisation: solve for `v` and the rows' multipliers. `c` is the
    /// linear term (`None`: zero), `lam` holds the rows' right-hand sides b on entry and their
    /// multipliers on exit (0 for a dropped row, whose `dropped` entry is set).
    pub fn solve(&mut self, c: Option<&[f64]>, lam: &mut [f64], v: &mut [f64], dropped: &mut [bool]) {
        let (n, m) = (self.n, self.m);
        let x = &mut self.x[..n + m];
        for i in 0..n {
            x[self.place[i]] = c.map_or(0.0, |c| c[i]);
        }
        for p in 0..m {
            x[self.row_place[p]] = lam[p];
        }
        self.ldl.solve(x);
        for i in 0..n {
            v[i] = x[self.place[i]];
        }
        for p in 0..m {
            let k = self.row_place[p];
            dropped[p] = self.ldl.dropped(k);
            // The system's unknown is -lam.
            lam[p] = if dropped[p] { 0.0 } else { -x[k] };
        }
    }

    /// Entries of the last factor's L.
    #[allow(dead_code)]
    pub fn factor_nnz(&self) -> usize {
        self.ldl.nnz()
    }
}
