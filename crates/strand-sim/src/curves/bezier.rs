//! Segmented quintic Bezier curves y(x), the construction of OpenSim's
//! `SmoothSegmentedFunction` (Millard et al. 2013, appendix), written from its description:
//! each segment is a quintic Bezier curve `(x(u), y(u))`, u in [0, 1], whose six control
//! points make a "corner" between two points with given slopes; beyond the first and last
//! segment the curve continues as a straight line with the end slope.
//!
//! Evaluation finds u with x(u) = x by a safeguarded Newton iteration (x(u) increases strictly
//! on every segment: its control points increase), then y(u) and dy/dx = y'(u) / x'(u). The
//! integral of y over x is exact: `int y dx = int y(u) x'(u) du`, a polynomial of degree 10 in
//! u, kept per segment in power form. Nothing here allocates after construction.

/// The curviness scaling of OpenSim's factory: a user curviness in [0, 1] becomes the
/// fraction 0.1 + 0.8 c of the way from each end point to the corner.
pub(crate) fn scale_curviness(c: f64) -> f64 {
    0.1 + 0.8 * c
}

/// The six control points (x, y) of a quintic Bezier corner from `(x0, y0)` with slope `s0`
/// to `(x1, y1)` with slope `s1`, at scaled curviness `c`: the two tangent lines meet at the
/// corner C; the middle control points lie, doubled, a fraction c of the way from each end to C
/// (so the curve leaves each end along its tangent with zero curvature).
pub(crate) fn corner(p0: (f64, f64, f64), p1: (f64, f64, f64), c: f64) -> ([f64; 6], [f64; 6]) {
    let (x0, y0, s0) = p0;
    let (x1, y1, s1) = p1;
    let xc = if (s0 - s1).abs() > f64::EPSILON.sqrt() {
        (y1 - y0 - x1 * s1 + x0 * s0) / (s0 - s1)
    } else {
        0.5 * (x1 + x0)
    };
    let yc = (xc - x1) * s1 + y1;
    let xm0 = x0 + c * (xc - x0);
    let ym0 = y0 + c * (yc - y0);
    let xm1 = x1 + c * (xc - x1);
    let ym1 = y1 + c * (yc - y1);
    ([x0, xm0, xm0, xm1, xm1, x1], [y0, ym0, ym0, ym1, ym1, y1])
}

/// The power-basis coefficients `a_0..a_5` of the quintic Bezier polynomial with control
/// points `p`: `B(u) = sum a_k u^k`.
fn power_basis(p: &[f64; 6]) -> [f64; 6] {
    [
        p[0],
        5.0 * (p[1] - p[0]),
        10.0 * (p[2] - 2.0 * p[1] + p[0]),
        10.0 * (p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0]),
        5.0 * (p[4] - 4.0 * p[3] + 6.0 * p[2] - 4.0 * p[1] + p[0]),
        p[5] - 5.0 * p[4] + 10.0 * p[3] - 10.0 * p[2] + 5.0 * p[1] - p[0],
    ]
}

#[inline]
fn horner<const N: usize>(a: &[f64; N], u: f64) -> f64 {
    let mut s = a[N - 1];
    for k in (0..N - 1).rev() {
        s = s * u + a[k];
    }
    s
}

/// `(p(u), p'(u))` of the quintic with power coefficients `a`.
#[inline]
fn horner_d(a: &[f64; 6], u: f64) -> (f64, f64) {
    let mut p = a[5];
    let mut d = 0.0;
    for k in (0..5).rev() {
        d = d * u + p;
        p = p * u + a[k];
    }
    (p, d)
}

/// Samples of x(u) per segment (at u = k / TABLE) for the initial guess of u.
const TABLE: usize = 32;

/// One Bezier segment in power form.
#[derive(Debug, Clone, Copy)]
struct Segment {
    x: [f64; 6],
    /// x(k / TABLE), k = 0..=TABLE (increasing).
    xs: [f64; TABLE + 1],
    /// y(k / TABLE).
    ys: [f64; TABLE + 1],
    /// x'(k / TABLE) (> 0).
    dxs: [f64; TABLE + 1],
    y: [f64; 6],
    /// Antiderivative of y(u) x'(u) in u, zero at u = 0 (degree 10).
    area: [f64; 11],
    x_lo: f64,
    x_hi: f64,
    /// Integral of y dx from the curve's start to this segment's start.
    area_before: f64,
}

/// A segmented quintic Bezier curve with linear extensions (at most [`MAX_SEGMENTS`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SegmentedCurve {
    segments: [Segment; MAX_SEGMENTS],
    n: usize,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    slope0: f64,
    slope1: f64,
    area_total: f64,
}

/// The most segments a curve has (OpenSim's active force-length curve has five).
pub(crate) const MAX_SEGMENTS: usize = 5;

impl SegmentedCurve {
    /// The curve through the segments' control points `(x, y)` (consecutive segments share
    /// their end points), continued by straight lines of slope `slope0` before the first point
    /// and `slope1` after the last.
    pub(crate) fn new(points: &[([f64; 6], [f64; 6])], slope0: f64, slope1: f64) -> Self {
        assert!(!points.is_empty() && points.len() <= MAX_SEGMENTS);
        let blank = Segment {
            x: [0.0; 6],
            xs: [0.0; TABLE + 1],
            ys: [0.0; TABLE + 1],
            dxs: [0.0; TABLE + 1],
            y: [0.0; 6],
            area: [0.0; 11],
            x_lo: 0.0,
            x_hi: 0.0,
            area_before: 0.0,
        };
        let mut segments = [blank; MAX_SEGMENTS];
        let mut before = 0.0;
        for (s, (px, py)) in segments.iter_mut().zip(points) {
            let x = power_basis(px);
            let y = power_basis(py);
            // x'(u) = sum (k+1) x_{k+1} u^k; the product y(u) x'(u) has degree 9.
            let mut dx = [0.0; 5];
            for k in 0..5 {
                dx[k] = (k as f64 + 1.0) * x[k + 1];
            }
            let mut prod = [0.0; 10];
            for (i, yi) in y.iter().enumerate() {
                for (j, dj) in dx.iter().enumerate() {
                    prod[i + j] += yi * dj;
                }
            }
            let mut area = [0.0; 11];
            for k in 0..10 {
                area[k + 1] = prod[k] / (k as f64 + 1.0);
            }
            let mut xs = [0.0; TABLE + 1];
            for (k, xk) in xs.iter_mut().enumerate() {
                *xk = horner(&x, k as f64 / TABLE as f64);
            }
            (xs[0], xs[TABLE]) = (px[0], px[5]);
            let mut dxs = [0.0; TABLE + 1];
            for (k, dk) in dxs.iter_mut().enumerate() {
                *dk = horner_d(&x, k as f64 / TABLE as f64).1;
            }
            let mut ys = [0.0; TABLE + 1];
            for (k, yk) in ys.iter_mut().enumerate() {
                *yk = horner(&y, k as f64 / TABLE as f64);
            }
            (ys[0], ys[TABLE]) = (py[0], py[5]);
            *s = Segment {
                x,
                xs,
                ys,
                dxs,
                y,
                area,
                x_lo: px[0],
                x_hi: px[5],
                area_before: before,
            };
            before += horner(&area, 1.0);
        }
        let n = points.len();
        Self {
            segments,
            n,
            x0: points[0].0[0],
            x1: points[n - 1].0[5],
            y0: points[0].1[0],
            y1: points[n - 1].1[5],
            slope0,
            slope1,
            area_total: before,
        }
    }

    /// The segment holding x (x0 <= x <= x1) and the parameter u of x on it.
    #[inline]
    fn locate(&self, x: f64) -> (&Segment, f64) {
        let mut i = 0;
        while i + 1 < self.n && x >= self.segments[i].x_hi {
            i += 1;
        }
        let s = &self.segments[i];
        (s, solve_u(s, x))
    }

    /// An upper bound of |d^2y/dx^2| over the curve (zero on the straight continuations):
    /// the largest of `(y'' x' - y' x'') / x'^3` at 2001 points of each segment's parameter,
    /// with a quarter more for what lies between them. Computed once per curve; a bound on how
    /// far a linearisation of the curve can miss, `1/2 bound dx^2`.
    pub(crate) fn curvature_bound(&self) -> f64 {
        let d = |a: &[f64; 6], u: f64| {
            let (mut d1, mut d2) = (0.0, 0.0);
            for k in 1..6 {
                d1 += k as f64 * a[k] * u.powi(k as i32 - 1);
                if k > 1 {
                    d2 += (k * (k - 1)) as f64 * a[k] * u.powi(k as i32 - 2);
                }
            }
            (d1, d2)
        };
        let mut most = 0.0f64;
        for s in &self.segments[..self.n] {
            for k in 0..=2000 {
                let u = k as f64 / 2000.0;
                let ((x1, x2), (y1, y2)) = (d(&s.x, u), d(&s.y, u));
                most = most.max(((y2 * x1 - y1 * x2) / (x1 * x1 * x1)).abs());
            }
        }
        1.25 * most
    }

    /// The last point's x: beyond it the curve is the straight line of slope `slope1`.
    pub(crate) fn x_end(&self) -> f64 {
        self.x1
    }

    /// `(y(x), dy/dx(x))`.
    #[inline]
    pub(crate) fn value_slope(&self, x: f64) -> (f64, f64) {
        if x < self.x0 {
            return (self.y0 + self.slope0 * (x - self.x0), self.slope0);
        }
        if x > self.x1 {
            return (self.y1 + self.slope1 * (x - self.x1), self.slope1);
        }
        let (s, u) = self.locate(x);
        let (_, dxdu) = horner_d(&s.x, u);
        let (y, dydu) = horner_d(&s.y, u);
        (y, dydu / dxdu)
    }

    /// The x with `c y(x) + beta x = r` for a curve that does not decrease (dy/dx >= 0), c >= 0
    /// and beta > 0 (the left side then increases strictly in x), with y(x) and dy/dx there:
    /// in closed form on the straight extensions; on a Bezier segment Newton's method on
    /// `G(u) = c y(u) + beta x(u) - r` directly in u (one iteration, not one inside another),
    /// from the sample interval of the table where G changes sign.
    pub(crate) fn solve_affine(&self, c: f64, beta: f64, r: f64) -> (f64, f64, f64) {
        let g = |x: f64, y: f64| c * y + beta * x - r;
        if g(self.x0, self.y0) > 0.0 {
            let x = (r - c * self.y0 + c * self.slope0 * self.x0) / (c * self.slope0 + beta);
            return (x, self.y0 + self.slope0 * (x - self.x0), self.slope0);
        }
        if g(self.x1, self.y1) < 0.0 {
            let x = (r - c * self.y1 + c * self.slope1 * self.x1) / (c * self.slope1 + beta);
            return (x, self.y1 + self.slope1 * (x - self.x1), self.slope1);
        }
        let mut i = 0;
        while i + 1 < self.n && g(self.segments[i].x_hi, self.segments[i].ys[TABLE]) < 0.0 {
            i += 1;
        }
        let s = &self.segments[i];
        let (mut a, mut b) = (0usize, TABLE);
        while b - a > 1 {
            let m = (a + b) / 2;
            if g(s.xs[m], s.ys[m]) <= 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        let step = 1.0 / TABLE as f64;
        let (ga, gb) = (g(s.xs[a], s.ys[a]), g(s.xs[b], s.ys[b]));
        let (mut lo, mut hi) = (a as f64 * step, b as f64 * step);
        let t = if gb > ga {
            (-ga / (gb - ga)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let mut u = lo + t * step;
        let tol =
            1e2 * f64::EPSILON * (r.abs() + c * s.ys[TABLE].abs() + beta * s.x_hi.abs().max(s.x_lo.abs()));
        let at = |u: f64| {
            let (x, dx) = horner_d(&s.x, u);
            let (y, dy) = horner_d(&s.y, u);
            (x, dx, y, dy)
        };
        let (mut x, mut dx, mut y, mut dy) = at(u);
        for _ in 0..60 {
            let gu = c * y + beta * x - r;
            if gu.abs() <= tol {
                break;
            }
            if gu < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let d = c * dy + beta * dx;
            let next = u - gu / d;
            u = if d > 0.0 && next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            (x, dx, y, dy) = at(u);
            if hi - lo <= f64::EPSILON {
                break;
            }
        }
        (x, y, dy / dx)
    }

    /// The integral of y over x from the curve's first point x0 to `x` (negative for x < x0).
    pub(crate) fn integral(&self, x: f64) -> f64 {
        if x < self.x0 {
            let d = x - self.x0;
            return self.y0 * d + 0.5 * self.slope0 * d * d;
        }
        if x > self.x1 {
            let d = x - self.x1;
            return self.area_total + self.y1 * d + 0.5 * self.slope1 * d * d;
        }
        let (s, u) = self.locate(x);
        s.area_before + horner(&s.area, u)
    }
}

/// The u in [0, 1] with x(u) = x on segment `s` (x within it): the sample interval of the
/// table holding x brackets u, and the cubic Hermite interpolant of u(x) over it (slopes
/// 1 / x'(u) at its ends) gives the first guess, good to about 1e-7; Newton's method from
/// there, kept inside the bracket (bisection shrinks it whenever a Newton step leaves it).
#[inline]
fn solve_u(s: &Segment, x: f64) -> f64 {
    let width = s.x_hi - s.x_lo;
    let tol = 1e2 * f64::EPSILON * s.x_hi.abs().max(s.x_lo.abs()).max(width);
    // The last k with xs[k] <= x (binary search; xs increases).
    let (mut a, mut b) = (0usize, TABLE);
    while b - a > 1 {
        let m = (a + b) / 2;
        if s.xs[m] <= x {
            a = m;
        } else {
            b = m;
        }
    }
    let step = 1.0 / TABLE as f64;
    let (mut lo, mut hi) = (a as f64 * step, b as f64 * step);
    let span = s.xs[b] - s.xs[a];
    let t = if span > 0.0 {
        ((x - s.xs[a]) / span).clamp(0.0, 1.0)
    } else {
        0.5
    };
    // Hermite basis on t in [0, 1]: u = lo + step (h01 + m0 h10 + m1 h11), m = (du/dt) / step.
    let (m0, m1) = (span / (s.dxs[a] * step), span / (s.dxs[b] * step));
    let (t2, t3) = (t * t, t * t * t);
    let h01 = 3.0 * t2 - 2.0 * t3;
    let h10 = t3 - 2.0 * t2 + t;
    let h11 = t3 - t2;
    let mut u = (lo + step * (h01 + m0 * h10 + m1 * h11)).clamp(lo, hi);
    for _ in 0..60 {
        let (f, d) = horner_d(&s.x, u);
        let r = f - x;
        if r.abs() <= tol {
            break;
        }
        if r < 0.0 {
            lo = u;
        } else {
            hi = u;
        }
        let next = u - r / d;
        u = if d > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= f64::EPSILON {
            break;
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_ends_along_its_tangents() {
        let (x, y) = corner((0.0, 0.0, 0.0), (1.0, 2.0, 4.0), 0.5);
        let c = SegmentedCurve::new(&[(x, y)], 0.0, 4.0);
        let (y0, s0) = c.value_slope(0.0);
        let (y1, s1) = c.value_slope(1.0);
        assert!(y0.abs() < 1e-15 && s0.abs() < 1e-12, "{y0} {s0}");
        assert!((y1 - 2.0).abs() < 1e-12 && (s1 - 4.0).abs() < 1e-9, "{y1} {s1}");
        // Linear beyond the ends.
        assert!((c.value_slope(2.0).0 - 6.0).abs() < 1e-12);
    }

    #[test]
    fn integral_matches_quadrature() {
        let (x, y) = corner((0.0, 0.0, 0.0), (1.0, 1.0, 3.0), 0.8);
        let c = SegmentedCurve::new(&[(x, y)], 0.0, 3.0);
        let n = 20000;
        let mut sum = 0.0;
        for i in 0..n {
            let xm = (i as f64 + 0.5) / n as f64 * 1.5;
            sum += c.value_slope(xm).0 * 1.5 / n as f64;
        }
        assert!((c.integral(1.5) - sum).abs() < 1e-8, "{} {sum}", c.integral(1.5));
    }
}
