//! Box bounds for the search: a boundary transformation between the space CMA-ES samples in
//! (unbounded) and the feasible box the objective sees, the way CMA-ES users know it from
//! Hansen's `cma` package (its linear-quadratic `BoundTransform`; the construction is
//! described in the docstring there and re-derived below, not copied).
//!
//! For bounds `[l, u]` with margins `a_l = min((u - l) / 2, (1 + |l|) / 20)` and
//! `a_u = min((u - l) / 2, (1 + |u|) / 20)` (for `[0, 1]`: 0.05 and 0.1), a coordinate `x` of
//! the search space maps to the box in two steps:
//!
//! 1. **Fold** `x` into `[l - a_l, u + a_u]` by reflecting it at both ends, periodically
//!    (period `2 (u - l + a_l + a_u)`), so every real number lands in the interval and the map
//!    is continuous.
//! 2. **Bend** the ends: `y = x` inside `[l + a_l, u - a_u]`; below, the parabola
//!    `y = l + (x - (l - a_l))^2 / (4 a_l)`, which meets the identity with the same slope at
//!    `l + a_l` and reaches `l` with slope 0 at `l - a_l`; above, its mirror image
//!    `y = u - (x - (u + a_u))^2 / (4 a_u)`.
//!
//! So the map is the identity in the interior (a sample there is what the objective sees),
//! continuously differentiable, onto `[l, u]` (the bounds themselves are reached), and a
//! sample beyond a bound comes back inside instead of being clamped, which would flatten the
//! objective there and let the step size grow without bound. The inverse
//! ([`Bounds::to_search`]) maps a feasible start point to the search space, in the fold's
//! first period.

use serde::{Deserialize, Serialize};

/// Lower and upper bound of every coordinate ([`CmaesSettings::bounds`](super::CmaesSettings::bounds)).
///
/// ```
/// use jump_opt::cmaes_driver::Bounds;
///
/// let b = Bounds::UNIT;
/// assert_eq!(b.to_feasible(0.5), 0.5); // the identity inside
/// assert_eq!(b.to_feasible(1.1), 1.0); // the upper bound is reached ...
/// assert!((b.to_feasible(1.3) - b.to_feasible(0.9)).abs() < 1e-12); // ... and reflected
/// assert!(b.to_feasible(-7.3) >= 0.0 && b.to_feasible(42.0) <= 1.0);
/// assert!((b.to_feasible(b.to_search(0.02)) - 0.02).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Lower bound `l`.
    pub lower: f64,
    /// Upper bound `u`, above `l`.
    pub upper: f64,
}

impl Bounds {
    /// `[0, 1]`, the range of an excitation (not the default of `jump optimize`:
    /// [`DEFAULT_KNOT_BOUNDS`](super::DEFAULT_KNOT_BOUNDS) says why).
    pub const UNIT: Bounds = Bounds {
        lower: 0.0,
        upper: 1.0,
    };

    /// Whether the bounds are finite with `lower < upper`.
    pub fn is_valid(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite() && self.lower < self.upper
    }

    /// The margins `(a_l, a_u)` of the bent ends.
    fn margins(&self) -> (f64, f64) {
        let half = 0.5 * (self.upper - self.lower);
        (
            half.min((1.0 + self.lower.abs()) / 20.0),
            half.min((1.0 + self.upper.abs()) / 20.0),
        )
    }

    /// The feasible value of search coordinate `x` (the module's fold, then bend); a NaN stays
    /// NaN.
    pub fn to_feasible(&self, x: f64) -> f64 {
        let (l, u) = (self.lower, self.upper);
        let (al, au) = self.margins();
        let (lo, hi) = (l - al, u + au);
        let width = hi - lo;
        // Fold: the distance from `lo`, modulo the period, reflected in its second half.
        let r = (x - lo).rem_euclid(2.0 * width);
        let folded = if r > width { lo + (2.0 * width - r) } else { lo + r };
        if folded < l + al {
            let d = folded - lo;
            l + d * d / (4.0 * al)
        } else if folded > u - au {
            let d = hi - folded;
            u - d * d / (4.0 * au)
        } else {
            folded
        }
    }

    /// A search coordinate whose feasible value is `y` (`y` is first clamped to the bounds):
    /// the identity inside, the parabolas' inverse near the bounds.
    pub fn to_search(&self, y: f64) -> f64 {
        let (l, u) = (self.lower, self.upper);
        let (al, au) = self.margins();
        let y = y.clamp(l, u);
        if y < l + al {
            (l - al) + (4.0 * al * (y - l)).sqrt()
        } else if y > u - au {
            (u + au) - (4.0 * au * (u - y)).sqrt()
        } else {
            y
        }
    }

    /// [`Bounds::to_feasible`] of every coordinate.
    pub fn feasible(&self, x: &[f64]) -> Vec<f64> {
        x.iter().map(|&v| self.to_feasible(v)).collect()
    }
}

/// The feasible point of sample `x` under `bounds` (`x` itself without bounds).
pub(super) fn feasible(bounds: Option<&Bounds>, x: &[f64]) -> Vec<f64> {
    match bounds {
        Some(b) => b.feasible(x),
        None => x.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_is_continuous_and_once_differentiable_onto_the_box() {
        let b = Bounds::UNIT;
        let n = 200_000;
        let (x0, x1) = (-5.0, 6.0);
        let dx = (x1 - x0) / n as f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut prev = b.to_feasible(x0);
        let mut prev_slope: Option<f64> = None;
        for i in 1..=n {
            let x = x0 + i as f64 * dx;
            let y = b.to_feasible(x);
            assert!((0.0..=1.0).contains(&y), "T({x}) = {y}");
            let slope = (y - prev) / dx;
            assert!(slope.abs() <= 1.0 + 1e-6, "slope {slope} at {x}");
            if let Some(p) = prev_slope {
                // C1: the slope changes by O(dx / margin), never jumps.
                assert!((slope - p).abs() < 1e-3, "slope jumps {p} -> {slope} at {x}");
            }
            prev_slope = Some(slope);
            lo = lo.min(y);
            hi = hi.max(y);
            prev = y;
        }
        assert!(lo < 1e-9 && hi > 1.0 - 1e-9, "onto [0, 1]: [{lo}, {hi}]");
    }

    #[test]
    fn the_inverse_inverts_on_the_box_and_the_interior_is_the_identity() {
        for b in [
            Bounds::UNIT,
            Bounds {
                lower: -2.0,
                upper: 3.0,
            },
        ] {
            for i in 0..=1000 {
                let y = b.lower + (b.upper - b.lower) * i as f64 / 1000.0;
                let x = b.to_search(y);
                assert!((b.to_feasible(x) - y).abs() < 1e-12, "{b:?}: {y} -> {x}");
            }
            let mid = 0.5 * (b.lower + b.upper);
            assert_eq!(b.to_feasible(mid), mid);
            assert_eq!(b.to_search(mid), mid);
        }
    }

    #[test]
    fn samples_beyond_a_bound_are_reflected_not_clamped() {
        let b = Bounds::UNIT;
        // Beyond the upper fold point (1.1) the value comes back down symmetrically.
        assert_eq!(b.to_feasible(1.1), 1.0);
        assert!((b.to_feasible(1.1 + 0.3) - b.to_feasible(1.1 - 0.3)).abs() < 1e-12);
        // Below the lower fold point (-0.05) likewise.
        assert_eq!(b.to_feasible(-0.05), 0.0);
        assert!((b.to_feasible(-0.05 - 0.4) - b.to_feasible(-0.05 + 0.4)).abs() < 1e-12);
        // Periodic: one period (2.3) further gives the same value.
        assert!((b.to_feasible(0.37 + 2.3) - 0.37).abs() < 1e-12);
        assert!(b.to_feasible(f64::NAN).is_nan());
    }
}
