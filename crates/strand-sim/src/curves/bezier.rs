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

/// One Bezier segment in power form.
#[derive(Debug, Clone, Copy)]
struct Segment {
    x: [f64; 6],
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
            *s = Segment {
                x,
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

/// The u in [0, 1] with x(u) = x on segment `s` (x within it): Newton from the linear guess,
/// kept inside a bracket that bisection shrinks whenever a Newton step leaves it.
#[inline]
fn solve_u(s: &Segment, x: f64) -> f64 {
    let width = s.x_hi - s.x_lo;
    let tol = 1e2 * f64::EPSILON * s.x_hi.abs().max(s.x_lo.abs()).max(width);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut u = ((x - s.x_lo) / width).clamp(0.0, 1.0);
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
    // One last Newton step from the converged u polishes to the last bits.
    let (f, d) = horner_d(&s.x, u);
    if d > 0.0 {
        u = (u - (f - x) / d).clamp(0.0, 1.0);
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
