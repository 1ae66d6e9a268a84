//! Thelen (2003)'s muscle curves as OpenSim's `Thelen2003Muscle` evaluates them (Thelen 2003,
//! J Biomech Eng 125:70; OpenSim's constants, which make the tendon's toe region end exactly
//! where its linear region starts):
//!
//! - active force-length: the Gaussian `exp(-(l~ - 1)^2 / KshapeActive)`;
//! - passive force-length: `(exp(KshapePassive (l~ - 1) / FmaxMuscleStrain) - 1) /
//!   (exp(KshapePassive) - 1)` for l~ > 1, 0 below;
//! - tendon: exponential toe up to 0.33 F_max, then linear, strain `FmaxTendonStrain` at
//!   F_max;
//! - force-velocity: Thelen's equations 6 and 7, which give the fibre velocity from the force
//!   `f~ = F / (a f_L F_max)` with a top speed `(0.25 + 0.75 a) v_max` that grows with the
//!   activation, and are extrapolated linearly below zero force and above
//!   `fv_linear_extrap_threshold Flen`, as OpenSim does. Here they are also inverted in
//!   closed form (f~ from the velocity), which is what the engine's rigid tendon needs.
//!
//! OpenSim's model is an equilibrium model without fibre damping: the fibre velocity follows
//! from the tendon force, and needs an activation above zero. Like OpenSim (its
//! `minimum_activation`, 0.01 by default) the force-velocity relation uses an activation of at
//! least [`MIN_ACTIVATION`].

use serde::{Deserialize, Serialize};

/// The activation below which Thelen's force-velocity relation is not evaluated (OpenSim's
/// default `minimum_activation`).
pub const MIN_ACTIVATION: f64 = 0.01;
/// The shortest normalised fibre length the engine lets a Thelen fibre reach (its active
/// force is a Gaussian, never zero).
pub const MIN_FIBRE_LENGTH: f64 = 0.01;

/// Thelen's curve parameters, OpenSim's property names and defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThelenShape {
    /// Passive fibre strain at one normalised force (`FmaxMuscleStrain`, 0.6).
    pub fmax_muscle_strain: f64,
    /// Width of the active force-length Gaussian (`KshapeActive`, 0.45).
    pub kshape_active: f64,
    /// Exponential shape of the passive curve (`KshapePassive`, 5).
    pub kshape_passive: f64,
    /// Force-velocity shape factor (`Af`, 0.25).
    pub af: f64,
    /// Force under fast lengthening, units of the isometric force (`Flen`, 1.4).
    pub flen: f64,
    /// Fraction of `Flen` above which the lengthening branch is extrapolated linearly
    /// (`fv_linear_extrap_threshold`, 0.95).
    pub fv_linear_extrap_threshold: f64,
}

impl Default for ThelenShape {
    fn default() -> Self {
        Self {
            fmax_muscle_strain: 0.6,
            kshape_active: 0.45,
            kshape_passive: 5.0,
            af: 0.25,
            flen: 1.4,
            fv_linear_extrap_threshold: 0.95,
        }
    }
}

impl ThelenShape {
    /// The first property that OpenSim's model cannot use, with why.
    ///
    /// ```
    /// use strand_sim::curves::thelen::ThelenShape;
    /// assert!(ThelenShape::default().check().is_ok());
    /// let bad = ThelenShape { flen: 1.0, ..ThelenShape::default() };
    /// assert_eq!(bad.check().unwrap_err().0, "Flen");
    /// ```
    pub fn check(&self) -> Result<(), (&'static str, &'static str)> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.fmax_muscle_strain) {
            return Err(("FmaxMuscleStrain", "must be positive"));
        }
        if !positive(self.kshape_active) {
            return Err(("KshapeActive", "must be positive"));
        }
        if !positive(self.kshape_passive) {
            return Err(("KshapePassive", "must be positive"));
        }
        if !positive(self.af) {
            return Err(("Af", "must be positive"));
        }
        if !(self.flen.is_finite() && self.flen > 1.0) {
            return Err((
                "Flen",
                "must be above 1 (the lengthening force exceeds the isometric one)",
            ));
        }
        let t = self.fv_linear_extrap_threshold;
        if !(t.is_finite() && t * self.flen > 1.0 && t < 1.0) {
            return Err((
                "fv_linear_extrap_threshold",
                "must lie below 1 and above 1 / Flen (the extrapolation starts on the lengthening branch)",
            ));
        }
        Ok(())
    }

    /// Active force-length multiplier and its slope at normalised fibre length `l`.
    ///
    /// ```
    /// use strand_sim::curves::thelen::ThelenShape;
    /// let (f, s) = ThelenShape::default().active_force_length_with_slope(1.0);
    /// assert_eq!((f, s), (1.0, 0.0));
    /// ```
    pub fn active_force_length_with_slope(&self, l: f64) -> (f64, f64) {
        let x = l - 1.0;
        let f = (-x * x / self.kshape_active).exp();
        (f, -2.0 * x / self.kshape_active * f)
    }

    /// Passive force-length multiplier and its slope at `l` (0 up to l~ = 1).
    pub fn passive_force_length_with_slope(&self, l: f64) -> (f64, f64) {
        if l <= 1.0 {
            return (0.0, 0.0);
        }
        let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
        let e = (k * (l - 1.0) / e0).exp();
        let d = k.exp() - 1.0;
        ((e - 1.0) / d, k / e0 * e / d)
    }

    /// Integral of the passive curve from l~ = 1 to `l`.
    pub fn passive_force_length_integral(&self, l: f64) -> f64 {
        if l <= 1.0 {
            return 0.0;
        }
        let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
        let x = l - 1.0;
        (e0 / k * ((k * x / e0).exp() - 1.0) - x) / (k.exp() - 1.0)
    }

    /// `1 / (Flen - 1)` times `2 + 2 / Af`: the lengthening branch's denominator per unit of
    /// `Flen - f~`.
    fn lengthening_scale(&self) -> f64 {
        (2.0 + 2.0 / self.af) / (self.flen - 1.0)
    }

    /// The force multiplier where the lengthening branch turns linear.
    fn lengthening_threshold(&self) -> f64 {
        self.fv_linear_extrap_threshold * self.flen
    }

    /// Thelen's normalised fibre velocity (lengthening positive, units of v_max) at force
    /// multiplier `f` (`F / (a f_L F_max)`) and activation `a`, with its slope in `f`: OpenSim's
    /// `calcdlceN`.
    ///
    /// ```
    /// use strand_sim::curves::thelen::ThelenShape;
    /// let s = ThelenShape::default();
    /// // Isometric at f~ = 1; at zero force a fully active fibre shortens at v_max.
    /// assert_eq!(s.fibre_velocity_with_slope(1.0, 1.0).0, 0.0);
    /// assert!((s.fibre_velocity_with_slope(0.0, 1.0).0 + 1.0).abs() < 1e-15);
    /// ```
    pub fn fibre_velocity_with_slope(&self, f: f64, a: f64) -> (f64, f64) {
        let k = 0.25 + 0.75 * a.max(MIN_ACTIVATION);
        let af = self.af;
        let c = self.lengthening_scale();
        // The branches as functions of f, with their slopes.
        let shortening = |f: f64| {
            let b = 1.0 + f / af;
            (k * (f - 1.0) / b, k / b - k * (f - 1.0) / (b * b * af))
        };
        let lengthening = |f: f64| {
            let b = c * (self.flen - f);
            (k * (f - 1.0) / b, k / b + k * (f - 1.0) * c / (b * b))
        };
        let top = self.lengthening_threshold();
        if f <= 0.0 {
            let (v0, s0) = shortening(0.0);
            (v0 + s0 * f, s0)
        } else if f <= 1.0 {
            shortening(f)
        } else if f < top {
            lengthening(f)
        } else {
            let (v0, s0) = lengthening(top);
            (v0 + s0 * (f - top), s0)
        }
    }

    /// The force multiplier f~ at normalised fibre velocity `v` and activation `a`, and its
    /// slope in `v`: [`Self::fibre_velocity_with_slope`] inverted (negative beyond the fastest
    /// shortening, where Thelen's relation is extrapolated).
    ///
    /// ```
    /// use strand_sim::curves::thelen::ThelenShape;
    /// let s = ThelenShape::default();
    /// for f in [-0.2, 0.3, 1.0, 1.2, 1.38] {
    ///     let v = s.fibre_velocity_with_slope(f, 0.6).0;
    ///     assert!((s.force_velocity_with_slope(v, 0.6).0 - f).abs() < 1e-12);
    /// }
    /// ```
    pub fn force_velocity_with_slope(&self, v: f64, a: f64) -> (f64, f64) {
        let k = 0.25 + 0.75 * a.max(MIN_ACTIVATION);
        let af = self.af;
        if v <= 0.0 {
            let slowest = -k; // the velocity at zero force
            if v <= slowest {
                let (_, s0) = self.fibre_velocity_with_slope(0.0, a);
                return ((v - slowest) / s0, 1.0 / s0);
            }
            // v (1 + f / Af) = k (f - 1)  =>  f = (v + k) / (k - v / Af).
            let d = k - v / af;
            return ((v + k) / d, k * (1.0 + 1.0 / af) / (d * d));
        }
        let c = self.lengthening_scale();
        let top = self.lengthening_threshold();
        let (v_top, s_top) = self.fibre_velocity_with_slope(top, a);
        if v >= v_top {
            return (top + (v - v_top) / s_top, 1.0 / s_top);
        }
        // v c (Flen - f) = k (f - 1)  =>  f = (v c Flen + k) / (k + v c).
        let d = k + v * c;
        ((v * c * self.flen + k) / d, c * k * (self.flen - 1.0) / (d * d))
    }
}

/// `(eToe, kLin)` of Thelen's tendon for strain `e0` at F_max: OpenSim's exact forms of the
/// paper's rounded 0.609 e0 and 1.712 / e0.
fn tendon_constants(e0: f64) -> (f64, f64) {
    let t = 3.0f64.exp();
    let e_toe = 99.0 * e0 * t / (166.0 * t - 67.0);
    (e_toe, 0.67 / (e0 - e_toe))
}

/// Toe-region force at the transition to the linear region.
const F_TOE: f64 = 0.33;
/// Toe-region exponential shape.
const K_TOE: f64 = 3.0;

/// Tendon force multiplier and its slope per unit strain at tendon strain `e` (0 when slack),
/// for strain `e0` at one normalised force.
///
/// ```
/// let (f, _) = strand_sim::curves::thelen::tendon_force_with_slope(0.04, 0.04);
/// assert!((f - 1.0).abs() < 1e-12);
/// ```
pub fn tendon_force_with_slope(e: f64, e0: f64) -> (f64, f64) {
    let (e_toe, k_lin) = tendon_constants(e0);
    if e <= 0.0 {
        (0.0, 0.0)
    } else if e <= e_toe {
        let s = F_TOE / (K_TOE.exp() - 1.0);
        let x = (K_TOE * e / e_toe).exp();
        (s * (x - 1.0), s * K_TOE / e_toe * x)
    } else {
        (k_lin * (e - e_toe) + F_TOE, k_lin)
    }
}

/// The tendon strain beyond which the tendon curve is straight (the end of its toe).
pub fn tendon_linear_from(e0: f64) -> f64 {
    tendon_constants(e0).0
}

/// The tendon curve's largest |d^2 f / d e^2|: the exponential toe's, at its end.
pub fn tendon_curvature_bound(e0: f64) -> f64 {
    let (e_toe, _) = tendon_constants(e0);
    let s = F_TOE / (K_TOE.exp() - 1.0);
    s * (K_TOE / e_toe).powi(2) * K_TOE.exp()
}

/// Integral of the tendon curve over strain from 0 to `e`.
pub fn tendon_force_integral(e: f64, e0: f64) -> f64 {
    let (e_toe, k_lin) = tendon_constants(e0);
    let s = F_TOE / (K_TOE.exp() - 1.0);
    let toe = |x: f64| s * (e_toe / K_TOE * ((K_TOE * x / e_toe).exp() - 1.0) - x);
    if e <= 0.0 {
        0.0
    } else if e <= e_toe {
        toe(e)
    } else {
        let x = e - e_toe;
        toe(e_toe) + F_TOE * x + 0.5 * k_lin * x * x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slope_matches(f: impl Fn(f64) -> (f64, f64), x: f64) {
        let h = 1e-6;
        let fd = (f(x + h).0 - f(x - h).0) / (2.0 * h);
        let s = f(x).1;
        assert!(
            (fd - s).abs() <= 1e-6 * (1.0 + s.abs()),
            "at {x}: slope {s}, finite difference {fd}"
        );
    }

    #[test]
    fn slopes_are_the_derivatives_and_the_branches_join() {
        let s = ThelenShape::default();
        for x in [0.3, 0.8, 1.0 + 1e-3, 1.3, 1.7] {
            slope_matches(|l| s.active_force_length_with_slope(l), x);
            slope_matches(|l| s.passive_force_length_with_slope(l), x);
        }
        for a in [0.0, 0.3, 1.0] {
            for f in [-0.5, 0.2, 0.7, 1.1, 1.3, 1.5] {
                slope_matches(|f| s.fibre_velocity_with_slope(f, a), f);
            }
            for v in [-1.5, -0.6, -0.1, 0.05, 0.2, 2.0] {
                slope_matches(|v| s.force_velocity_with_slope(v, a), v);
            }
            // Continuous where the branches meet: zero force, isometric, the threshold.
            for f in [0.0, 1.0, s.lengthening_threshold()] {
                let below = s.fibre_velocity_with_slope(f - 1e-12, a).0;
                let above = s.fibre_velocity_with_slope(f + 1e-12, a).0;
                assert!(
                    (below - above).abs() < 1e-9,
                    "a {a}, f {f}: {below} against {above}"
                );
            }
        }
        for e in [0.005, 0.02, 0.035, 0.06] {
            slope_matches(|e| tendon_force_with_slope(e, 0.04), e);
        }
        // The toe region ends at 0.33 F_max with the linear region's slope.
        let (e_toe, k_lin) = tendon_constants(0.04);
        let (f, d) = tendon_force_with_slope(e_toe, 0.04);
        assert!((f - F_TOE).abs() < 1e-12 && (d - k_lin).abs() < 1e-9 * k_lin);
    }

    #[test]
    fn integrals_have_the_curves_as_slopes() {
        let s = ThelenShape::default();
        let h = 1e-6;
        for l in [1.05, 1.3, 1.6] {
            let fd =
                (s.passive_force_length_integral(l + h) - s.passive_force_length_integral(l - h)) / (2.0 * h);
            assert!((fd - s.passive_force_length_with_slope(l).0).abs() < 1e-7);
        }
        for e in [0.01, 0.03, 0.05] {
            let fd = (tendon_force_integral(e + h, 0.04) - tendon_force_integral(e - h, 0.04)) / (2.0 * h);
            assert!((fd - tendon_force_with_slope(e, 0.04).0).abs() < 1e-7);
        }
    }
}
