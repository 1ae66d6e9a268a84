//! Body geometry => world positions of body points and body rotations, the leaf every stage,
//! the loader and the observables share (it depends on nothing in the crate).
//!
//! A body's pose is `(x, y, theta)` at columns `3b, 3b + 1, 3b + 2` of `q`; a local point `r`
//! is at `(x, y) + R(theta) r` in the world.

/// Rotate local vector `r` by the rotation with `(sin, cos)` = `sc`.
#[inline(always)]
pub(crate) fn rotate_sc(sc: (f64, f64), r: [f64; 2]) -> [f64; 2] {
    let (s, c) = sc;
    [c * r[0] - s * r[1], s * r[0] + c * r[1]]
}

/// World position of local point `r` on body `b` and the rotated offset `d = R r`.
#[inline]
pub(crate) fn body_point(q: &[f64], b: usize, r: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    body_point_sc(q, q[3 * b + 2].sin_cos(), b, r)
}

/// [`body_point`] with the body's `(sin theta, cos theta)` given (from `Workspace::rot`).
#[inline(always)]
pub(crate) fn body_point_sc(q: &[f64], sc: (f64, f64), b: usize, r: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let d = rotate_sc(sc, r);
    ([q[3 * b] + d[0], q[3 * b + 1] + d[1]], d)
}

/// `(sin theta, cos theta)` of every body at configuration `q` into `rot`.
#[inline]
pub(crate) fn rotations(q: &[f64], rot: &mut [(f64, f64)]) {
    for (b, sc) in rot.iter_mut().enumerate() {
        *sc = q[3 * b + 2].sin_cos();
    }
}

/// Every body's `(sin theta, cos theta)` for the configuration last given to
/// [`Rotations::update`], remembering the angles they belong to bit for bit: a body whose
/// angle has not changed keeps its values without a new `sin_cos` (the same function of the
/// same bits, so the same values). The step ends by updating the workspace's to the
/// configuration it commits, which the observables of that state and the next step's
/// kinematics then read without computing them again.
#[derive(Debug, Clone)]
pub(crate) struct Rotations {
    sc: Vec<(f64, f64)>,
    /// The angle bits `sc` was computed from (meaningful once `known`).
    angle: Vec<u64>,
    /// Has any update happened yet?
    known: bool,
}

impl Rotations {
    /// For `bodies` bodies, none computed yet.
    pub(crate) fn new(bodies: usize) -> Self {
        Self {
            sc: vec![(0.0, 1.0); bodies],
            angle: vec![0; bodies],
            known: false,
        }
    }

    /// The rotations of configuration `q`: `sin_cos` of every body angle that differs (bit
    /// for bit) from the last update's (of every angle at the first update).
    #[inline]
    pub(crate) fn update(&mut self, q: &[f64]) -> &[(f64, f64)] {
        for (b, (sc, a)) in self.sc.iter_mut().zip(self.angle.iter_mut()).enumerate() {
            let theta = q[3 * b + 2];
            if !self.known || theta.to_bits() != *a {
                *sc = theta.sin_cos();
                *a = theta.to_bits();
            }
        }
        self.known = true;
        &self.sc
    }

    /// The rotations of the last update's configuration.
    #[inline]
    pub(crate) fn get(&self) -> &[(f64, f64)] {
        &self.sc
    }
}

/// World position of local point `r` on a body at `pose = (x, y, theta)`, summed as
/// `(x + c r_x) - s r_y` (the loader's order, which places the initial pose and the strands'
/// initial material coordinates; [`body_point`] sums `x + (c r_x - s r_y)` and may differ from
/// it in the last bit, so the two are not interchangeable without changing every output).
#[inline]
pub(crate) fn pose_point(pose: [f64; 3], r: [f64; 2]) -> [f64; 2] {
    let (s, c) = pose[2].sin_cos();
    [pose[0] + c * r[0] - s * r[1], pose[1] + s * r[0] + c * r[1]]
}
