//! Hill-type muscle law => pure scalar functions of normalised length, velocity and activation.
//!
//! Curve shapes follow MuJoCo's muscle model (piecewise quadratic force-length bump, piecewise
//! quadratic force-velocity curve, cubic-then-linear passive curve) unless the muscle's
//! `curves` picks OpenSim's Millard (2012), De Groote-Fregly (2016) or Thelen (2003) curves
//! ([`crate::curves`]); every curve function here dispatches on it. Activation dynamics follow
//! Millard et al. 2012 (also MuJoCo's default): `da/dt = (u - a) / tau(u, a)`.
//!
//! The tendon is rigid by default: the fibre length follows from the strand's strain. With a
//! compliant tendon (`tendon_strain > 0`, a series elastic element) the normalised fibre length
//! l~ is a state of its own. The strand then carries the tendon force
//! `F_max f_T(e)`, e = (L - l~ L_opt) / L_slack - 1 the tendon strain for the strand length
//! L = (1 + eps) L_rest, with the quadratic series elastic element of van Soest and Bobbert
//! (1993): f_T = (e / e0)^2 up to the strain e0 at F_max, linear beyond (the other families:
//! their own tendon curve through e0 at F_max). The fibre follows the
//! damped equilibrium of Millard et al. 2012, `a f_L(l~) f_V(v~) + f_P(l~) + beta v~ = f_T(e)`,
//! solved for the fibre velocity v~ (unique: the left side increases strictly in v~), and
//! `dl~/dt = v_max v~`, integrated linearly implicitly (`fibre_step`).
//!
//! ```
//! use strand_sim::muscle_law::MuscleParams;
//! let p = MuscleParams::default();
//! assert_eq!(p.force_length(1.0), 1.0);
//! assert_eq!(p.force_velocity(0.0), 1.0);
//! assert_eq!(p.passive(1.0), 0.0);
//! ```

use crate::curves::{degroote, millard, thelen, Curves};
use serde::{Deserialize, Serialize};

/// Parameters of one muscle's Hill law, in SI units unless normalised.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MuscleParams {
    /// Peak isometric force F_max, N.
    pub max_force: f64,
    /// Optimal fibre length L_opt, m.
    pub optimal_length: f64,
    /// Tendon slack length, m (rigid tendon).
    pub slack_length: f64,
    /// Rest length of the whole strand (material length), m.
    pub rest_length: f64,
    /// Maximum contraction velocity, L_opt per second.
    pub max_velocity: f64,
    /// Force-length: shortest normalised length with force (MuJoCo `lmin`).
    pub fl_min: f64,
    /// Force-length: longest normalised length with force (MuJoCo `lmax`).
    pub fl_max: f64,
    /// Force-velocity: force multiplier under fast lengthening (MuJoCo `fvmax`).
    pub fv_max: f64,
    /// Passive force at `fl_max`, units of F_max (MuJoCo `fpmax`).
    pub fp_max: f64,
    /// Activation time constant, s (used when activation dynamics is on).
    pub tau_act: f64,
    /// Deactivation time constant, s.
    pub tau_deact: f64,
    /// The least excitation and activation ([`crate::spec::MuscleSpec::min_activation`]).
    #[serde(default)]
    pub min_activation: f64,
    /// Tendon strain at F_max (e0); 0 = rigid tendon.
    #[serde(default)]
    pub tendon_strain: f64,
    /// Fibre damping beta, units of F_max per normalised velocity (compliant tendon only).
    #[serde(default = "default_fibre_damping")]
    pub fibre_damping: f64,
    /// The curve family (`fl_min`, `fl_max`, `fv_max` and `fp_max` shape the MuJoCo curves
    /// only).
    #[serde(default)]
    pub curves: Curves,
    /// Pennation angle at the optimal fibre length, rad (constant-thickness model, as
    /// OpenSim's `MuscleFixedWidthPennationModel`); 0: fibres along the tendon.
    #[serde(default)]
    pub pennation: f64,
    /// The Millard curves' active and passive force-length shape (`curves` millard2012
    /// only; default OpenSim's).
    #[serde(default)]
    pub millard: millard::MillardRef,
    /// Thelen's curve parameters (`curves` thelen2003 only; default OpenSim's).
    #[serde(default)]
    pub thelen: thelen::ThelenShape,
}

/// cos of the largest pennation angle, OpenSim's `maximum_pennation_angle` acos(0.1): the
/// fibre is not shorter than `h / sin(acos(0.1))`, h its constant width.
pub const MIN_COS_PENNATION: f64 = 0.1;

/// A pennated fibre's geometry at one length along the tendon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pennate {
    /// Normalised fibre length l~ (along the fibre).
    pub fibre: f64,
    /// cos of the pennation angle.
    pub cos: f64,
    /// d l~ / dx, x the fibre's length along the tendon (m): cos / L_opt.
    pub dfibre_dx: f64,
    /// d cos / dx = h^2 / l^3, 1/m.
    pub dcos_dx: f64,
}

/// Default fibre damping beta = 0.1 (Millard et al. 2012).
pub fn default_fibre_damping() -> f64 {
    0.1
}

impl Default for MuscleParams {
    /// A unit muscle: F_max 1 N, L_opt 1 m, no tendon, rest length 1 m, MuJoCo curve defaults.
    fn default() -> Self {
        Self {
            max_force: 1.0,
            optimal_length: 1.0,
            slack_length: 0.0,
            rest_length: 1.0,
            max_velocity: 10.0,
            fl_min: 0.5,
            fl_max: 1.6,
            fv_max: 1.4,
            fp_max: 1.3,
            tau_act: 0.010,
            tau_deact: 0.040,
            min_activation: 0.0,
            tendon_strain: 0.0,
            fibre_damping: default_fibre_damping(),
            curves: Curves::Mujoco,
            pennation: 0.0,
            millard: millard::MillardRef::default(),
            thelen: thelen::ThelenShape::default(),
        }
    }
}

/// Tension of a segment and its partial derivatives (for the linearly implicit step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tension {
    /// Tension, N (>= 0).
    pub force: f64,
    /// d(force)/d(strain), N.
    pub d_strain: f64,
    /// d(force)/d(strain rate), N s.
    pub d_strain_rate: f64,
}

impl MuscleParams {
    /// Normalised fibre length l~ = ((1 + eps) L_rest - L_slack) / L_opt for strand strain eps
    /// (a rigid tendon); with pennation, the fibre whose length along the tendon that is
    /// ([`Self::pennate`]).
    pub fn normalized_length(&self, strain: f64) -> f64 {
        if self.pennation != 0.0 {
            return self
                .pennate((1.0 + strain) * self.rest_length - self.slack_length)
                .fibre;
        }
        ((1.0 + strain) * self.rest_length - self.slack_length) / self.optimal_length
    }

    /// The constant fibre width h = L_opt sin(alpha_opt), m.
    pub fn fibre_width(&self) -> f64 {
        self.optimal_length * self.pennation.sin()
    }

    /// The shortest fibre length along the tendon, m: where the pennation angle reaches
    /// acos(0.1) (0 without pennation).
    fn shortest_along_tendon(&self) -> f64 {
        let h = self.fibre_width();
        h * MIN_COS_PENNATION / (1.0 - MIN_COS_PENNATION * MIN_COS_PENNATION).sqrt()
    }

    /// The fibre of length `x` (m) along the tendon: `l = sqrt(x^2 + h^2)`,
    /// `cos alpha = x / l`; below the shortest length (pennation acos(0.1)) the fibre stays
    /// there, with zero derivatives (OpenSim clamps the fibre the same way).
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams { optimal_length: 0.1, pennation: 0.3, ..MuscleParams::default() };
    /// // At the optimal fibre length the angle is the pennation at optimal length.
    /// let g = p.pennate(0.1 * 0.3f64.cos());
    /// assert!((g.fibre - 1.0).abs() < 1e-12 && (g.cos - 0.3f64.cos()).abs() < 1e-12);
    /// ```
    pub fn pennate(&self, x: f64) -> Pennate {
        let h = self.fibre_width();
        let x_min = self.shortest_along_tendon();
        if x <= x_min {
            let l = (x_min * x_min + h * h).sqrt();
            return Pennate {
                fibre: l / self.optimal_length,
                cos: MIN_COS_PENNATION,
                dfibre_dx: 0.0,
                dcos_dx: 0.0,
            };
        }
        let l = (x * x + h * h).sqrt();
        let cos = x / l;
        Pennate {
            fibre: l / self.optimal_length,
            cos,
            dfibre_dx: cos / self.optimal_length,
            dcos_dx: h * h / (l * l * l),
        }
    }

    /// The pennated fibre of normalised length `fibre` (its length along the fibre): its
    /// [`Pennate`] geometry and its length along the tendon, m.
    fn pennate_fibre(&self, fibre: f64) -> (Pennate, f64) {
        let h = self.fibre_width();
        let l = fibre * self.optimal_length;
        let x = (l * l - h * h).max(0.0).sqrt().max(self.shortest_along_tendon());
        (self.pennate(x), x)
    }

    /// d l~ / d eps.
    pub fn normalized_length_per_strain(&self) -> f64 {
        self.rest_length / self.optimal_length
    }

    /// Normalised fibre velocity v~ = eps_dot L_rest / (L_opt v_max); positive when lengthening.
    pub fn normalized_velocity(&self, strain_rate: f64) -> f64 {
        strain_rate * self.normalized_velocity_per_strain_rate()
    }

    /// d v~ / d eps_dot.
    pub fn normalized_velocity_per_strain_rate(&self) -> f64 {
        self.rest_length / (self.optimal_length * self.max_velocity)
    }

    /// Active force-length multiplier f_L(l~): 0 outside (lmin, lmax), 1 at l~ = 1.
    ///
    /// Knots: f_L(lmin) = 0, f_L((lmin+1)/2) = 0.5, f_L(1) = 1, f_L((1+lmax)/2) = 0.5,
    /// f_L(lmax) = 0.
    pub fn force_length(&self, l: f64) -> f64 {
        self.force_length_with_slope(l).0
    }

    /// `(f_L(l), f_L'(l))`.
    pub fn force_length_with_slope(&self, l: f64) -> (f64, f64) {
        match self.curves {
            Curves::Mujoco => {}
            Curves::Millard2012 => return self.millard.curves().active.value_slope(l),
            Curves::DeGroote2016 => return degroote::active_force_length_with_slope(l),
            Curves::Thelen2003 => return self.thelen.active_force_length_with_slope(l),
        }
        let (lmin, lmax) = (self.fl_min, self.fl_max);
        let a = 0.5 * (lmin + 1.0);
        let b = 0.5 * (1.0 + lmax);
        if l <= lmin || l >= lmax {
            (0.0, 0.0)
        } else if l <= a {
            let w = a - lmin;
            let x = (l - lmin) / w;
            (0.5 * x * x, x / w)
        } else if l <= 1.0 {
            let w = 1.0 - a;
            let x = (1.0 - l) / w;
            (1.0 - 0.5 * x * x, x / w)
        } else if l <= b {
            let w = b - 1.0;
            let x = (l - 1.0) / w;
            (1.0 - 0.5 * x * x, -x / w)
        } else {
            let w = lmax - b;
            let x = (lmax - l) / w;
            (0.5 * x * x, -x / w)
        }
    }

    /// Force-velocity multiplier f_V(v~): 0 at v~ <= -1 (maximal shortening), 1 at rest,
    /// `fv_max` for lengthening faster than `fv_max - 1`.
    pub fn force_velocity(&self, v: f64) -> f64 {
        self.force_velocity_with_slope(v).0
    }

    /// `(f_V(v), f_V'(v))` (Thelen's at full activation: see [`Self::force_velocity_at`]).
    pub fn force_velocity_with_slope(&self, v: f64) -> (f64, f64) {
        match self.curves {
            Curves::Mujoco => {}
            Curves::Millard2012 => return millard::force_velocity_with_slope(v),
            Curves::DeGroote2016 => return degroote::force_velocity_with_slope(v),
            Curves::Thelen2003 => return self.thelen.force_velocity_with_slope(v, 1.0),
        }
        let y = self.fv_max - 1.0;
        if v <= -1.0 {
            (0.0, 0.0)
        } else if v <= 0.0 {
            ((v + 1.0) * (v + 1.0), 2.0 * (v + 1.0))
        } else if v <= y {
            (self.fv_max - (y - v) * (y - v) / y, 2.0 * (y - v) / y)
        } else {
            (self.fv_max, 0.0)
        }
    }

    /// `(f_V(v), f_V'(v))` at activation `a`: Thelen's curve depends on it (its top speed is
    /// `(0.25 + 0.75 a) v_max`); the others do not.
    pub fn force_velocity_at(&self, v: f64, a: f64) -> (f64, f64) {
        if self.curves == Curves::Thelen2003 {
            return self.thelen.force_velocity_with_slope(v, a);
        }
        self.force_velocity_with_slope(v)
    }

    /// Passive force multiplier f_P(l~): 0 up to l~ = 1, cubic to `fp_max / 4` at
    /// (1 + lmax)/2, then linear, reaching `fp_max` at lmax.
    pub fn passive(&self, l: f64) -> f64 {
        self.passive_with_slope(l).0
    }

    /// `(f_P(l), f_P'(l))`.
    pub fn passive_with_slope(&self, l: f64) -> (f64, f64) {
        match self.curves {
            Curves::Mujoco => {}
            Curves::Millard2012 => return self.millard.curves().passive.value_slope(l),
            Curves::DeGroote2016 => {
                // Zero below where OpenSim's curve crosses zero (a strand does not push).
                if l <= degroote::MIN_FIBRE_LENGTH {
                    return (0.0, 0.0);
                }
                return degroote::passive_force_length_with_slope(l);
            }
            Curves::Thelen2003 => return self.thelen.passive_force_length_with_slope(l),
        }
        let b = 0.5 * (1.0 + self.fl_max);
        let w = b - 1.0;
        if l <= 1.0 {
            (0.0, 0.0)
        } else if l <= b {
            let x = (l - 1.0) / w;
            (0.25 * self.fp_max * x * x * x, 0.75 * self.fp_max * x * x / w)
        } else {
            let x = (l - b) / w;
            (0.25 * self.fp_max * (1.0 + 3.0 * x), 0.75 * self.fp_max / w)
        }
    }

    /// Segment tension T = F_max (a f_L(l~) f_V(v~) + f_P(l~)) for strain `strain`, strain rate
    /// `strain_rate` and activation `a`, with its partial derivatives.
    pub fn tension(&self, strain: f64, strain_rate: f64, a: f64) -> Tension {
        if self.pennation != 0.0 {
            return self.pennated_tension(strain, strain_rate, a);
        }
        let l = self.normalized_length(strain);
        let v = self.normalized_velocity(strain_rate);
        let (fl, dfl) = self.force_length_with_slope(l);
        let (fv, dfv) = self.force_velocity_at(v, a);
        let (fp, dfp) = self.passive_with_slope(l);
        let f = self.max_force;
        let t = Tension {
            force: f * (a * fl * fv + fp),
            d_strain: f * (a * dfl * fv + dfp) * self.normalized_length_per_strain(),
            d_strain_rate: f * a * fl * dfv * self.normalized_velocity_per_strain_rate(),
        };
        // De Groote's and Thelen's force-velocity curves turn negative beyond maximal
        // shortening: a strand does not push.
        if matches!(self.curves, Curves::DeGroote2016 | Curves::Thelen2003) && t.force < 0.0 {
            return Tension::default();
        }
        t
    }

    /// [`Self::tension`] of a pennated fibre: `F_max (a f_L f_V + f_P) cos alpha`, the fibre's
    /// velocity `cos alpha` times the rate of its length along the tendon.
    fn pennated_tension(&self, strain: f64, strain_rate: f64, a: f64) -> Tension {
        let g = self.pennate((1.0 + strain) * self.rest_length - self.slack_length);
        let per_v = 1.0 / (self.optimal_length * self.max_velocity);
        let xdot = strain_rate * self.rest_length;
        let v = g.cos * xdot * per_v;
        let (fl, dfl) = self.force_length_with_slope(g.fibre);
        let (fv, dfv) = self.force_velocity_at(v, a);
        let (fp, dfp) = self.passive_with_slope(g.fibre);
        let f = self.max_force;
        let along = a * fl * fv + fp;
        let dalong_dx = (a * dfl * fv + dfp) * g.dfibre_dx + a * fl * dfv * g.dcos_dx * xdot * per_v;
        let t = Tension {
            force: f * along * g.cos,
            d_strain: f * (dalong_dx * g.cos + along * g.dcos_dx) * self.rest_length,
            d_strain_rate: f * a * fl * dfv * g.cos * g.cos * self.rest_length * per_v,
        };
        if t.force < 0.0 {
            return Tension::default();
        }
        t
    }

    /// Does the muscle have a compliant tendon (its fibre length a state of its own)?
    pub fn compliant_tendon(&self) -> bool {
        self.tendon_strain > 0.0
    }

    /// Segment tension for either tendon: [`Self::tension`] for a rigid tendon, otherwise
    /// [`Self::tendon_tension`] at normalised fibre length `fibre`.
    pub fn segment_tension(&self, strain: f64, strain_rate: f64, a: f64, fibre: f64) -> Tension {
        if self.compliant_tendon() {
            self.tendon_tension(strain, fibre)
        } else {
            self.tension(strain, strain_rate, a)
        }
    }

    /// Series elastic element f_T(e) and its slope: 0 when slack, `(e/e0)^2` up to e0 (where
    /// it reaches 1, i.e. F_max), then linear with the same slope `2/e0`. With Millard's or De
    /// Groote's curves, their tendon curve with strain e0 at one normalised force (zero when
    /// slack).
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams { tendon_strain: 0.04, ..MuscleParams::default() };
    /// assert_eq!(p.tendon_force_with_slope(-0.01), (0.0, 0.0));
    /// assert!((p.tendon_force_with_slope(0.04).0 - 1.0).abs() < 1e-12);
    /// assert!((p.tendon_force_with_slope(0.05).0 - 1.5).abs() < 1e-12);
    /// ```
    pub fn tendon_force_with_slope(&self, e: f64) -> (f64, f64) {
        let e0 = self.tendon_strain;
        match self.curves {
            Curves::Mujoco => {}
            Curves::Millard2012 => return millard::tendon_force_with_slope(e, e0),
            Curves::DeGroote2016 => {
                if e <= 0.0 {
                    return (0.0, 0.0);
                }
                return degroote::tendon_force_with_slope(e, e0);
            }
            Curves::Thelen2003 => return thelen::tendon_force_with_slope(e, e0),
        }
        if e <= 0.0 {
            (0.0, 0.0)
        } else if e <= e0 {
            let x = e / e0;
            (x * x, 2.0 * x / e0)
        } else {
            (1.0 + 2.0 * (e - e0) / e0, 2.0 / e0)
        }
    }

    /// The tendon strain beyond which the tendon curve is straight: `tendon_strain` e0 for
    /// MuJoCo's curve, the end of the toe for Millard's and Thelen's, none (infinity) for De
    /// Groote's exponential. Below zero every tendon curve is zero (slack).
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams { tendon_strain: 0.04, ..MuscleParams::default() };
    /// let e = p.tendon_linear_from();
    /// let (f, k) = p.tendon_force_with_slope(e + 0.01);
    /// assert!((f - p.tendon_force_with_slope(e).0 - 0.01 * k).abs() < 1e-12);
    /// ```
    pub fn tendon_linear_from(&self) -> f64 {
        let e0 = self.tendon_strain;
        match self.curves {
            Curves::Mujoco => e0,
            Curves::Millard2012 => millard::tendon_linear_from(e0),
            Curves::DeGroote2016 => f64::INFINITY,
            Curves::Thelen2003 => thelen::tendon_linear_from(e0),
        }
    }

    /// A bound of the tendon curve's |d^2 f_T / d e^2| (normalised force per tendon strain
    /// squared), so that a linearisation of f_T misses by at most `1/2 bound de^2`: `2 / e0^2`
    /// for MuJoCo's quadratic toe, the toe's for Millard's and Thelen's, none (infinity) for De
    /// Groote's exponential.
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams { tendon_strain: 0.04, ..MuscleParams::default() };
    /// let (e, de) = (0.01, 0.02);
    /// let (f, k) = p.tendon_force_with_slope(e);
    /// let miss = (p.tendon_force_with_slope(e + de).0 - f - k * de).abs();
    /// assert!(miss <= 0.5 * p.tendon_curvature_bound() * de * de + 1e-15);
    /// ```
    pub fn tendon_curvature_bound(&self) -> f64 {
        let e0 = self.tendon_strain;
        match self.curves {
            Curves::Mujoco => 2.0 / (e0 * e0),
            Curves::Millard2012 => millard::tendon_curvature_bound(e0),
            Curves::DeGroote2016 => f64::INFINITY,
            Curves::Thelen2003 => thelen::tendon_curvature_bound(e0),
        }
    }

    /// Tendon strain e = (L - l~ L_opt) / L_slack - 1 for muscle-tendon length `mtu_length` (m)
    /// and normalised fibre length `fibre`.
    pub fn tendon_strain_at(&self, mtu_length: f64, fibre: f64) -> f64 {
        if self.pennation != 0.0 {
            let (_, x) = self.pennate_fibre(fibre);
            return (mtu_length - x) / self.slack_length - 1.0;
        }
        (mtu_length - fibre * self.optimal_length) / self.slack_length - 1.0
    }

    /// Compliant-tendon segment tension `F_max f_T(e)` at strand strain `strain`, with e the
    /// tendon strain of the strand length `(1 + strain) L_rest` and fibre length `fibre`. Its
    /// strain derivative is the tendon stiffness; it does not depend on the strain rate (the
    /// fibre's damping acts through [`Self::fibre_step`]).
    pub fn tendon_tension(&self, strain: f64, fibre: f64) -> Tension {
        let e = self.tendon_strain_at((1.0 + strain) * self.rest_length, fibre);
        let (ft, dft) = self.tendon_force_with_slope(e);
        Tension {
            force: self.max_force * ft,
            d_strain: self.max_force * dft * self.rest_length / self.slack_length,
            d_strain_rate: 0.0,
        }
    }

    /// Normalised fibre velocity v~ of the damped equilibrium
    /// `c f_V(v~) + beta v~ = r`, c = a f_L(l~) >= 0 and r = f_T - f_P, with dv~/dr.
    /// Solved in closed form on the piece of f_V the solution lies on.
    pub fn fibre_velocity(&self, c: f64, r: f64) -> (f64, f64) {
        let (v, dv, _) = self.fibre_velocity_and_force(c, r, 1.0);
        (v, dv)
    }

    /// [`Self::fibre_velocity`] and f_V(v~).
    /// Thelen's curve depends on the activation `a` too (`c = a f_L`), and without damping its
    /// equilibrium is Thelen's own inverse ([`Self::thelen_equilibrium_velocity`]).
    fn fibre_velocity_and_force(&self, c: f64, r: f64, a: f64) -> (f64, f64, f64) {
        if self.curves == Curves::Thelen2003 && self.fibre_damping == 0.0 {
            return self.thelen_equilibrium_velocity(c, r, a);
        }
        if self.curves != Curves::Mujoco {
            return self.fibre_velocity_newton(c, r, a);
        }
        let beta = self.fibre_damping;
        let y = self.fv_max - 1.0;
        let at_rest = c; // c f_V(0) + 0
        let at_y = c * self.fv_max + beta * y;
        let v = if c <= 0.0 || r <= -beta {
            // No active force, or beyond maximal shortening (f_V = 0): damping alone.
            r / beta
        } else if r <= at_rest {
            // -1 < v <= 0: c w^2 + beta w - beta - r = 0, w = v + 1 in (0, 1].
            let disc = beta * beta + 4.0 * c * (beta + r);
            let w = 2.0 * (beta + r) / (beta + disc.sqrt());
            w - 1.0
        } else if r <= at_y {
            // 0 < v <= y: (c/y) z^2 + beta z + (r - c fvmax - beta y) = 0, z = y - v in [0, y).
            let k = c / y;
            let q = c * self.fv_max + beta * y - r; // >= 0
            let z = 2.0 * q / (beta + (beta * beta + 4.0 * k * q).sqrt());
            y - z
        } else {
            (r - c * self.fv_max) / beta
        };
        let (fv, dfv) = self.force_velocity_with_slope(v);
        (v, 1.0 / (c * dfv + beta), fv)
    }

    /// [`Self::fibre_velocity_and_force`] for curves without a closed form (Millard's: solved
    /// on the Bezier curve's own parameter, [`millard::damped_velocity`]): Newton's method on
    /// `g(v) = c f_V(v) + beta v - r` (g' >= beta > 0) inside a bracket that bisection
    /// shrinks whenever a Newton step leaves it. The bracket: g(0) = c - r decides the side of
    /// 0; `r / beta` bounds v above when r > c (f_V >= 0 for v >= -1), and
    /// `min(-1, r / beta)` below when r < c (f_V <= 0 for v <= -1).
    fn fibre_velocity_newton(&self, c: f64, r: f64, a: f64) -> (f64, f64, f64) {
        let beta = self.fibre_damping;
        if c <= 0.0 {
            let v = r / beta;
            let (fv, _) = self.force_velocity_at(v, a);
            return (v, 1.0 / beta, fv);
        }
        if self.curves == Curves::Millard2012 {
            let (v, fv, dfv) = millard::damped_velocity(c, beta, r);
            return (v, 1.0 / (c * dfv + beta), fv);
        }
        let g = |v: f64| {
            let (fv, dfv) = self.force_velocity_at(v, a);
            (c * fv + beta * v - r, c * dfv + beta, fv)
        };
        let (mut lo, mut hi) = if c - r <= 0.0 {
            (0.0, (r / beta).max(0.0))
        } else {
            ((r / beta).min(-1.0), 0.0)
        };
        let tol = 1e-14 * (1.0 + r.abs() + c);
        let mut v = 0.0;
        let (mut gv, mut dg, mut fv) = g(v);
        for _ in 0..200 {
            if gv.abs() <= tol {
                break;
            }
            if gv < 0.0 {
                lo = v;
            } else {
                hi = v;
            }
            let next = v - gv / dg;
            v = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            (gv, dg, fv) = g(v);
            if hi - lo <= 4.0 * f64::EPSILON * (1.0 + v.abs()) {
                break;
            }
        }
        (v, 1.0 / dg, fv)
    }

    /// The undamped equilibrium of a Thelen fibre, `c f_V(v~) = r`, as OpenSim's
    /// `Thelen2003Muscle` solves it: `f_V = r / c` and Thelen's velocity for that force, with
    /// the activation (in `c = a f_L` too) at least OpenSim's minimum activation
    /// ([`thelen::MIN_ACTIVATION`]).
    fn thelen_equilibrium_velocity(&self, c: f64, r: f64, a: f64) -> (f64, f64, f64) {
        let a_eff = a.max(thelen::MIN_ACTIVATION);
        let c_eff = if a > 0.0 { c * (a_eff / a) } else { 0.0 };
        let c_eff = if c_eff > 0.0 {
            c_eff
        } else {
            // No active force-length (beyond the Gaussian's reach in floating point): the
            // smallest representable one, so the fibre moves at its extrapolated speed.
            f64::MIN_POSITIVE.max(a_eff * f64::EPSILON)
        };
        let fv = r / c_eff;
        let (v, dv_df) = self.thelen.fibre_velocity_with_slope(fv, a_eff);
        (v, dv_df / c_eff, fv)
    }

    /// The shortest normalised fibre length with active force: `fl_min` for the MuJoCo
    /// curves, OpenSim's `min_norm_active_fiber_length` (0.4441 by default) for Millard's and
    /// its shortest fibre (0.2) for De Groote's.
    pub fn shortest_active_length(&self) -> f64 {
        match self.curves {
            Curves::Mujoco => self.fl_min,
            Curves::Millard2012 => self.millard.shape().min_norm_active_fiber_length,
            Curves::DeGroote2016 => degroote::MIN_FIBRE_LENGTH,
            Curves::Thelen2003 => thelen::MIN_FIBRE_LENGTH,
        }
    }

    /// One linearly implicit Euler step of length `h` of the normalised fibre length `fibre`
    /// at activation `a` and muscle-tendon length `mtu_length` (m): `dl~/dt = v_max v~(l~)`
    /// with `dl~ = h v_max v~ / (1 + h v_max max(0, -dv~/dl~))`, so a stiff tendon does not
    /// limit the step.
    pub fn fibre_step(&self, mtu_length: f64, fibre: f64, a: f64, h: f64) -> f64 {
        if self.pennation != 0.0 {
            return self.pennated_fibre_step(mtu_length, fibre, a, h);
        }
        let lm = fibre;
        let e = self.tendon_strain_at(mtu_length, lm);
        let (ft, dft) = self.tendon_force_with_slope(e);
        let (fl, dfl) = self.force_length_with_slope(lm);
        let (fp, dfp) = self.passive_with_slope(lm);
        let (v, dv_dr, fv) = self.fibre_velocity_and_force(a * fl, ft - fp, a);
        // dr/dl~ with c's dependence: d(c f_V)/dl~ = a f_L' f_V moves to the right side.
        let dft_dl = -dft * self.optimal_length / self.slack_length;
        let dv_dl = dv_dr * (dft_dl - dfp - a * dfl * fv);
        let rate = h * self.max_velocity;
        lm + rate * v / (1.0 + rate * (-dv_dl).max(0.0))
    }

    /// [`Self::fibre_step`] of a pennated fibre: the damped equilibrium
    /// `(a f_L f_V + f_P + beta v~) cos alpha = f_T` (Millard et al. 2013's damped model) gives
    /// `c f_V + beta v~ = f_T / cos alpha - f_P`. At its shortest (pennation acos(0.1)) the
    /// fibre does not shorten further.
    fn pennated_fibre_step(&self, mtu_length: f64, fibre: f64, a: f64, h: f64) -> f64 {
        let (g, _) = self.pennate_fibre(fibre);
        let lm = g.fibre;
        let e = self.tendon_strain_at(mtu_length, lm);
        let (ft, dft) = self.tendon_force_with_slope(e);
        let (fl, dfl) = self.force_length_with_slope(lm);
        let (fp, dfp) = self.passive_with_slope(lm);
        let (v, dv_dr, fv) = self.fibre_velocity_and_force(a * fl, ft / g.cos - fp, a);
        // d/dl~ of f_T / cos: the tendon shortens by dx = dl / cos along it, and
        // d(1/cos)/dl = -h^2 / (l^2 - h^2)^(3/2) = -(h^2 / l^3) / cos^3.
        let dl = self.optimal_length;
        let dft_dl = if g.dfibre_dx > 0.0 {
            -dft * dl / (self.slack_length * g.cos) / g.cos - ft * g.dcos_dx * dl / (g.cos * g.cos * g.cos)
        } else {
            0.0
        };
        let dv_dl = dv_dr * (dft_dl - dfp - a * dfl * fv);
        let rate = h * self.max_velocity;
        let next = lm + rate * v / (1.0 + rate * (-dv_dl).max(0.0));
        next.max(self.pennate(self.shortest_along_tendon()).fibre)
    }

    /// Static equilibrium fibre length (v~ = 0) at muscle-tendon length `mtu_length` and
    /// activation `a`: `f_T(e(l~)) = a f_L(l~) + f_P(l~)`, by bisection. With a slack tendon
    /// and no fibre force it returns the longest such fibre (the tendon exactly at slack length),
    /// but not less than `fl_min`.
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams { optimal_length: 0.1, slack_length: 0.3, rest_length: 0.4,
    ///     tendon_strain: 0.04, ..MuscleParams::default() };
    /// // Fully active at L = L_opt + L_slack (1 + e0): the fibre sits at l~ = 1 and pulls F_max.
    /// let lm = p.equilibrium_fibre_length(0.1 + 0.3 * 1.04, 1.0);
    /// assert!((lm - 1.0).abs() < 1e-9);
    /// ```
    pub fn equilibrium_fibre_length(&self, mtu_length: f64, a: f64) -> f64 {
        if self.pennation != 0.0 {
            return self.pennated_equilibrium(mtu_length, a);
        }
        let resid = |lm: f64| {
            let ft = self
                .tendon_force_with_slope(self.tendon_strain_at(mtu_length, lm))
                .0;
            ft - a * self.force_length(lm) - self.passive(lm)
        };
        let mut hi = (mtu_length - self.slack_length) / self.optimal_length;
        if resid(hi) >= 0.0 {
            // Slack tendon and no fibre force: the fibre is not shorter than where its active
            // force ends (a shorter relaxed fibre would be unphysical, and is never reached).
            return hi.max(self.shortest_active_length());
        }
        let mut step = (self.tendon_strain * self.slack_length / self.optimal_length).max(1e-6);
        let mut lo = hi - step;
        let mut tries = 0;
        while resid(lo) <= 0.0 && tries < 60 {
            hi = lo;
            step *= 2.0;
            lo -= step;
            tries += 1;
        }
        bisect(lo, hi, resid)
    }

    /// [`Self::equilibrium_fibre_length`] of a pennated fibre: `f_T = (a f_L + f_P) cos alpha`,
    /// by bisection on the fibre length between its shortest (pennation acos(0.1)) and where
    /// the tendon is slack.
    fn pennated_equilibrium(&self, mtu_length: f64, a: f64) -> f64 {
        let shortest = self.pennate(self.shortest_along_tendon()).fibre;
        let resid = |lm: f64| {
            let (g, _) = self.pennate_fibre(lm);
            let ft = self
                .tendon_force_with_slope(self.tendon_strain_at(mtu_length, lm))
                .0;
            ft - (a * self.force_length(lm) + self.passive(lm)) * g.cos
        };
        let hi = self.pennate(mtu_length - self.slack_length).fibre;
        if resid(hi) >= 0.0 {
            return hi.max(self.shortest_active_length()).max(shortest);
        }
        let lo = shortest;
        if resid(lo) <= 0.0 {
            // Even at its shortest the fibre out-pulls the tendon: it stays there.
            return lo;
        }
        bisect(lo, hi, resid)
    }

    /// Tendon elastic energy of a strand of length `mtu_length` (m) with fibre `fibre`, J:
    /// `F_max L_slack` times the integral of f_T over the tendon strain.
    pub fn tendon_energy(&self, mtu_length: f64, fibre: f64) -> f64 {
        let e = self.tendon_strain_at(mtu_length, fibre);
        let e0 = self.tendon_strain;
        let integral = if e <= 0.0 {
            0.0
        } else if self.curves == Curves::Millard2012 {
            millard::tendon_force_integral(e, e0)
        } else if self.curves == Curves::DeGroote2016 {
            degroote::tendon_force_integral(e, e0)
        } else if self.curves == Curves::Thelen2003 {
            thelen::tendon_force_integral(e, e0)
        } else if e <= e0 {
            e * e * e / (3.0 * e0 * e0)
        } else {
            e0 / 3.0 + (e - e0) + (e - e0) * (e - e0) / e0
        };
        self.max_force * self.slack_length * integral
    }

    /// Integral of the passive curve f_P up to `l` from where it starts (l~ = 1 for the MuJoCo
    /// and default Millard curves, 1 + strain_at_zero_force for a shaped Millard curve, 0.2 for
    /// De Groote's; normalised: units of F_max L_opt).
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams::default();
    /// assert_eq!(p.passive_integral(0.9), 0.0);
    /// // Its slope is the passive curve itself.
    /// let (l, d) = (1.4, 1e-6);
    /// let slope = (p.passive_integral(l + d) - p.passive_integral(l - d)) / (2.0 * d);
    /// assert!((slope - p.passive(l)).abs() < 1e-8);
    /// ```
    pub fn passive_integral(&self, l: f64) -> f64 {
        match self.curves {
            Curves::Mujoco => {}
            Curves::Millard2012 => return self.millard.curves().passive.integral(l),
            Curves::DeGroote2016 => {
                if l <= degroote::MIN_FIBRE_LENGTH {
                    return 0.0;
                }
                return degroote::passive_force_length_integral(l);
            }
            Curves::Thelen2003 => return self.thelen.passive_force_length_integral(l),
        }
        let b = 0.5 * (1.0 + self.fl_max);
        let w = b - 1.0;
        if l <= 1.0 {
            0.0
        } else if l <= b {
            let x = (l - 1.0) / w;
            0.25 * self.fp_max * w * x.powi(4) / 4.0
        } else {
            let x = (l - b) / w;
            0.25 * self.fp_max * w * (0.25 + x + 1.5 * x * x)
        }
    }

    /// Elastic energy per unit rest length W(eps) of a strand segment at strain `strain`, N
    /// (J/m): a segment of material length ds stores `ds W(eps)`, and `dW/d eps` is the
    /// segment's elastic tension. Rigid tendon: the passive fibre,
    /// `F_max (L_opt / L_rest) int_1^l~ f_P`; compliant tendon (normalised fibre length
    /// `fibre`): the tendon's energy at the strand length `(1 + eps) L_rest`, per unit rest
    /// length. The active tension has no potential (it is not conservative).
    ///
    /// ```
    /// use strand_sim::muscle_law::MuscleParams;
    /// let p = MuscleParams { max_force: 100.0, optimal_length: 0.1, slack_length: 0.2,
    ///     rest_length: 0.3, ..MuscleParams::default() };
    /// // dW/d eps is the passive tension.
    /// let (e, d) = (0.25, 1e-7);
    /// let slope = (p.elastic_energy_density(e + d, 0.0) - p.elastic_energy_density(e - d, 0.0))
    ///     / (2.0 * d);
    /// assert!((slope - p.tension(e, 0.0, 0.0).force).abs() < 1e-5);
    /// ```
    pub fn elastic_energy_density(&self, strain: f64, fibre: f64) -> f64 {
        if self.compliant_tendon() {
            self.tendon_energy((1.0 + strain) * self.rest_length, fibre) / self.rest_length
        } else {
            let l = self.normalized_length(strain);
            self.max_force * (self.optimal_length / self.rest_length) * self.passive_integral(l)
        }
    }

    /// Activation rate da/dt = (u - a) / tau with tau = tau_act (0.5 + 1.5 a) when rising and
    /// tau_deact / (0.5 + 1.5 a) when falling (Millard 2012), for excitation `u` and activation
    /// `a`, both clamped to [0, 1].
    pub fn activation_rate(&self, u: f64, a: f64) -> f64 {
        let (u, a, tau) = self.activation_tau(u, a);
        (u - a) / tau
    }

    /// `(u, a, tau)` with u and a clamped to [min_activation, 1] and tau the rising or falling
    /// time constant.
    fn activation_tau(&self, u: f64, a: f64) -> (f64, f64, f64) {
        let u = self.floor_activation(u);
        let a = self.floor_activation(a);
        let tau = if u > a {
            self.tau_act * (0.5 + 1.5 * a)
        } else {
            self.tau_deact / (0.5 + 1.5 * a)
        };
        (u, a, tau)
    }

    /// One step of activation dynamics of length `h`, unconditionally stable: the linear ODE with
    /// tau frozen at the start of the step is integrated exactly, so `a` never overshoots `u`.
    pub fn activation_step(&self, u: f64, a: f64, h: f64) -> f64 {
        let (u, a, tau) = self.activation_tau(u, a);
        self.floor_activation(u + (a - u) * (-h / tau).exp())
    }

    /// An excitation or activation clamped to `[min_activation, 1]`.
    ///
    /// ```
    /// let p = strand_sim::MuscleParams { min_activation: 0.01, ..Default::default() };
    /// assert_eq!(p.floor_activation(0.0), 0.01);
    /// assert_eq!(p.floor_activation(0.5), 0.5);
    /// assert_eq!(p.floor_activation(2.0), 1.0);
    /// ```
    pub fn floor_activation(&self, a: f64) -> f64 {
        a.clamp(self.min_activation, 1.0)
    }
}

/// The root of `resid` between `lo` (where it is positive) and `hi` (where it is not), by
/// bisection to the last representable midpoint (at most 200 halvings): the midpoint of the
/// final bracket.
fn bisect(mut lo: f64, mut hi: f64, resid: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if resid(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
