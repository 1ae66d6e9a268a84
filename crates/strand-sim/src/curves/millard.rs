//! Millard et al. (2013)'s muscle curves with OpenSim's default parameters, as
//! `Millard2012EquilibriumMuscle` (its damped model) uses them: `ActiveForceLengthCurve`, `FiberForceLengthCurve`,
//! `ForceVelocityCurve` and `TendonForceLengthCurve`, each a segmented quintic Bezier curve
//! built as OpenSim's `SmoothSegmentedFunctionFactory` builds it (see `curves/bezier.rs`).
//!
//! The tendon curve for a strain `e0` at one normalised force is `G(e / e0)` with `G` the
//! curve for e0 = 1: every abscissa of the factory's construction is `1 + e0 x` and every
//! slope `s / e0`, so the control points scale exactly.

use super::bezier::{corner, scale_curviness, SegmentedCurve};
use serde::{Deserialize, Serialize};
use std::sync::{Mutex, OnceLock};

/// OpenSim's defaults of `ActiveForceLengthCurve`: shortest active normalised fibre length.
pub const ACTIVE_MIN_LENGTH: f64 = 0.47 - 0.0259;
/// `transition_norm_fiber_length`: where the shallow ascending limb ends.
pub const ACTIVE_TRANSITION_LENGTH: f64 = 0.73;
/// `max_norm_active_fiber_length`.
pub const ACTIVE_MAX_LENGTH: f64 = 1.8123;
/// `shallow_ascending_slope`.
pub const ACTIVE_SHALLOW_SLOPE: f64 = 0.8616;
/// `minimum_value`: the active curve's floor (also its value outside its domain). The curve's
/// own default is 0.1, but `Millard2012EquilibriumMuscle` sets it to 0 whenever the fibre is
/// damped or the tendon rigid (its "damped model", its default and the only one this engine
/// runs), so the muscle's active force vanishes outside [0.4441, 1.8123].
pub const ACTIVE_MINIMUM: f64 = 0.0;

/// The shape of a muscle's Millard active and passive force-length curves: the properties of
/// OpenSim's `ActiveForceLengthCurve` and `FiberForceLengthCurve` that a model may set (the
/// Rajagopal et al. 2016 family of models sets them per muscle). [`MillardShape::default`] is
/// OpenSim's defaults, the curves of [`active_force_length_with_slope`] and its siblings.
///
/// ```
/// use strand_sim::curves::millard::{MillardShape, ACTIVE_MAX_LENGTH};
/// let wide = MillardShape { max_norm_active_fiber_length: 1.9, ..MillardShape::default() };
/// assert!(wide.check().is_ok());
/// // Wider on the descending limb: more active force at 1.6 L_opt than the default curve.
/// assert!(wide.active_with_slope(1.6).0 > MillardShape::default().active_with_slope(1.6).0);
/// assert_eq!(MillardShape::default().max_norm_active_fiber_length, ACTIVE_MAX_LENGTH);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MillardShape {
    /// `ActiveForceLengthCurve.min_norm_active_fiber_length` (default 0.4441).
    pub min_norm_active_fiber_length: f64,
    /// `transition_norm_fiber_length` (0.73): where the shallow ascending limb ends.
    pub transition_norm_fiber_length: f64,
    /// `max_norm_active_fiber_length` (1.8123).
    pub max_norm_active_fiber_length: f64,
    /// `shallow_ascending_slope` (0.8616).
    pub shallow_ascending_slope: f64,
    /// `FiberForceLengthCurve.strain_at_zero_force` (0).
    pub strain_at_zero_force: f64,
    /// `strain_at_one_norm_force` (0.7).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_low_force` (0.2).
    pub stiffness_at_low_force: f64,
    /// `stiffness_at_one_norm_force` (2 / (strain at one - strain at zero)).
    pub stiffness_at_one_norm_force: f64,
    /// The passive curve's `curviness` (0.75).
    pub curviness: f64,
}

impl Default for MillardShape {
    fn default() -> Self {
        Self {
            min_norm_active_fiber_length: ACTIVE_MIN_LENGTH,
            transition_norm_fiber_length: ACTIVE_TRANSITION_LENGTH,
            max_norm_active_fiber_length: ACTIVE_MAX_LENGTH,
            shallow_ascending_slope: ACTIVE_SHALLOW_SLOPE,
            strain_at_zero_force: 0.0,
            strain_at_one_norm_force: 0.7,
            stiffness_at_low_force: 0.2,
            stiffness_at_one_norm_force: 2.0 / 0.7,
            curviness: 0.75,
        }
    }
}

impl MillardShape {
    /// The shape's problem, if any, as (property, what is wrong): OpenSim's own conditions on
    /// the curves' properties (`ActiveForceLengthCurve`, `FiberForceLengthCurve`).
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let s = self;
        let finite = [
            ("min_norm_active_fiber_length", s.min_norm_active_fiber_length),
            ("transition_norm_fiber_length", s.transition_norm_fiber_length),
            ("max_norm_active_fiber_length", s.max_norm_active_fiber_length),
            ("shallow_ascending_slope", s.shallow_ascending_slope),
            ("strain_at_zero_force", s.strain_at_zero_force),
            ("strain_at_one_norm_force", s.strain_at_one_norm_force),
            ("stiffness_at_low_force", s.stiffness_at_low_force),
            ("stiffness_at_one_norm_force", s.stiffness_at_one_norm_force),
            ("curviness", s.curviness),
        ];
        for (name, x) in finite {
            if !x.is_finite() {
                return Err((name, format!("{x} is not a finite number")));
            }
        }
        if !(s.min_norm_active_fiber_length > 0.0) {
            return Err(("min_norm_active_fiber_length", "must be positive".into()));
        }
        // The plateau's ascending corner starts 0.05 below the optimum (half a sarcomere).
        if !(s.transition_norm_fiber_length > s.min_norm_active_fiber_length
            && s.transition_norm_fiber_length < 0.95)
        {
            return Err((
                "transition_norm_fiber_length",
                format!(
                    "must lie between min_norm_active_fiber_length ({}) and 0.95",
                    s.min_norm_active_fiber_length
                ),
            ));
        }
        if !(s.max_norm_active_fiber_length > 1.05) {
            return Err(("max_norm_active_fiber_length", "must exceed 1.05".into()));
        }
        let steepest = 1.0 / (0.95 - s.transition_norm_fiber_length);
        if !(s.shallow_ascending_slope >= 0.0 && s.shallow_ascending_slope < steepest) {
            return Err((
                "shallow_ascending_slope",
                format!("must lie in [0, {steepest:.4}) (1 / (0.95 - transition_norm_fiber_length))"),
            ));
        }
        if !(s.strain_at_one_norm_force > s.strain_at_zero_force) {
            return Err((
                "strain_at_one_norm_force",
                "must exceed strain_at_zero_force".into(),
            ));
        }
        let linear = 1.0 / (s.strain_at_one_norm_force - s.strain_at_zero_force);
        if !(s.stiffness_at_one_norm_force > linear) {
            return Err((
                "stiffness_at_one_norm_force",
                format!("must exceed 1 / (strain at one - strain at zero) = {linear:.4}"),
            ));
        }
        if !(s.stiffness_at_low_force > 0.0 && s.stiffness_at_low_force < linear) {
            return Err((
                "stiffness_at_low_force",
                format!("must lie in (0, {linear:.4}) (1 / (strain at one - strain at zero))"),
            ));
        }
        if !(0.0..=1.0).contains(&s.curviness) {
            return Err(("curviness", "must lie in [0, 1]".into()));
        }
        Ok(())
    }

    /// The active force-length multiplier of this shape and its slope at normalised fibre
    /// length `l` (builds the curves on first use; see [`MillardShape::check`]).
    pub fn active_with_slope(&self, l: f64) -> (f64, f64) {
        shaped(self).active.value_slope(l)
    }

    /// The passive force-length multiplier of this shape and its slope at `l`.
    pub fn passive_with_slope(&self, l: f64) -> (f64, f64) {
        shaped(self).passive.value_slope(l)
    }

    /// Integral of this shape's passive curve from where it starts (l~ = 1 + strain at zero
    /// force) to `l`.
    pub fn passive_integral(&self, l: f64) -> f64 {
        shaped(self).passive.integral(l)
    }
}

/// The curves of `shape`, built once per distinct shape for the life of the process (a
/// model's muscles hold a reference to them; the default shape is [`curves`]).
pub(crate) fn shaped(shape: &MillardShape) -> &'static MillardCurves {
    if *shape == MillardShape::default() {
        return curves();
    }
    static BUILT: Mutex<Vec<(MillardShape, &'static MillardCurves)>> = Mutex::new(Vec::new());
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, c)) = built.iter().find(|(s, _)| s == shape) {
        return c;
    }
    let d = curves();
    let c: &'static MillardCurves = Box::leak(Box::new(MillardCurves {
        active: active_force_length(
            shape.min_norm_active_fiber_length,
            shape.transition_norm_fiber_length,
            1.0,
            shape.max_norm_active_fiber_length,
            ACTIVE_MINIMUM,
            shape.shallow_ascending_slope,
            1.0,
        ),
        passive: fiber_force_length(
            shape.strain_at_zero_force,
            shape.strain_at_one_norm_force,
            shape.stiffness_at_low_force,
            shape.stiffness_at_one_norm_force,
            shape.curviness,
        ),
        velocity: d.velocity,
        tendon_unit: d.tendon_unit,
        tendon_unit_curvature: d.tendon_unit_curvature,
        shape: *shape,
    }));
    built.push((*shape, c));
    c
}

/// A muscle's Millard curves: the curves of a [`MillardShape`], built once per distinct shape
/// for the life of the process and held by reference (cheap to copy). Serialised as its shape.
///
/// ```
/// use strand_sim::curves::millard::{MillardRef, MillardShape};
/// let shape = MillardShape { strain_at_zero_force: 0.19, stiffness_at_one_norm_force: 3.86,
///                            strain_at_one_norm_force: 0.71, ..MillardShape::default() };
/// let r = MillardRef::new(&shape).unwrap();
/// assert_eq!(*r.shape(), shape);
/// assert_eq!(MillardRef::default().shape(), &MillardShape::default());
/// ```
#[derive(Clone, Copy)]
pub struct MillardRef(&'static MillardCurves);

impl MillardRef {
    /// The curves of `shape`, or the property and what is wrong with it
    /// ([`MillardShape::check`]).
    pub fn new(shape: &MillardShape) -> Result<Self, (&'static str, String)> {
        shape.check()?;
        Ok(Self(shaped(shape)))
    }

    /// The shape these curves were built for.
    pub fn shape(&self) -> &MillardShape {
        &self.0.shape
    }

    pub(crate) fn curves(&self) -> &'static MillardCurves {
        self.0
    }
}

impl Default for MillardRef {
    /// OpenSim's default curves.
    fn default() -> Self {
        Self(curves())
    }
}

impl PartialEq for MillardRef {
    fn eq(&self, other: &Self) -> bool {
        self.shape() == other.shape()
    }
}

impl std::fmt::Debug for MillardRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.shape().fmt(f)
    }
}

impl Serialize for MillardRef {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.shape().serialize(s)
    }
}

impl<'de> Deserialize<'de> for MillardRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let shape = MillardShape::deserialize(d)?;
        MillardRef::new(&shape).map_err(|(field, why)| serde::de::Error::custom(format!("{field}: {why}")))
    }
}

/// The four default curves.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MillardCurves {
    pub active: SegmentedCurve,
    pub passive: SegmentedCurve,
    pub velocity: SegmentedCurve,
    /// The tendon curve over tendon strain for a strain of 1 at one normalised force.
    pub tendon_unit: SegmentedCurve,
    /// `tendon_unit.curvature_bound()`.
    pub tendon_unit_curvature: f64,
    /// The shape the active and passive curves were built for.
    pub shape: MillardShape,
}

/// The curves, built once.
pub(crate) fn curves() -> &'static MillardCurves {
    static CURVES: OnceLock<MillardCurves> = OnceLock::new();
    CURVES.get_or_init(|| {
        // TendonForceLengthCurve's fitted values: stiffness 1.375 / e0 at one force, toe ends
        // at 2/3 of it, curviness 0.5.
        let tendon_unit = tendon_force_length_unit(1.375, 2.0 / 3.0, 0.5);
        MillardCurves {
            active: active_force_length(
                ACTIVE_MIN_LENGTH,
                ACTIVE_TRANSITION_LENGTH,
                1.0,
                ACTIVE_MAX_LENGTH,
                ACTIVE_MINIMUM,
                ACTIVE_SHALLOW_SLOPE,
                1.0,
            ),
            // FiberForceLengthCurve: strain 0 at zero force, 0.7 at one normalised force; its
            // fitted optional values: stiffness 2 / 0.7 at one force, 0.2 at low force, curviness
            // 0.75.
            passive: fiber_force_length(0.0, 0.7, 0.2, 2.0 / 0.7, 0.75),
            // ForceVelocityCurve: concentric slope 0 at v_max and 0.25 near it, isometric slope 5,
            // eccentric slope 0 at v_max and 0.15 near it, 1.4 x under fast lengthening,
            // curviness 0.6 (concentric) and 0.9 (eccentric).
            velocity: force_velocity(1.4, 0.0, 0.25, 5.0, 0.0, 0.15, 0.6, 0.9),
            tendon_unit_curvature: tendon_unit.curvature_bound(),
            tendon_unit,
            shape: MillardShape::default(),
        }
    })
}

/// The factory's active force-length curve: zero slope at `x0` and `x3` (value `ylow`), a
/// shallow ascending limb of slope `dydx` from `x1`, plateau 1 at `x2`.
fn active_force_length(
    x0: f64,
    x1: f64,
    x2: f64,
    x3: f64,
    ylow: f64,
    dydx: f64,
    curviness: f64,
) -> SegmentedCurve {
    let c = scale_curviness(curviness);
    let x_delta = 0.05 * x2; // half a sarcomere's width
    let xs = x2 - x_delta;
    let y0 = 0.0;
    let y1 = 1.0 - dydx * (xs - x1);
    let dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
    let x01 = x0 + 0.5 * (x1 - x0);
    let y01 = y0 + 0.5 * (y1 - y0);
    let x1s = x1 + 0.5 * (xs - x1);
    let y1s = y1 + 0.5 * (1.0 - y1);
    let (y2, y3) = (1.0, 0.0);
    let x23 = (x2 + x_delta) + 0.5 * (x3 - (x2 + x_delta));
    let y23 = y2 + 0.5 * (y3 - y2);
    let dydx23 = (y3 - y2) / ((x3 - x_delta) - (x2 + x_delta));
    let pts = [
        corner((x0, ylow, 0.0), (x01, y01, dydx01), c),
        corner((x01, y01, dydx01), (x1s, y1s, dydx), c),
        corner((x1s, y1s, dydx), (x2, y2, 0.0), c),
        corner((x2, y2, 0.0), (x23, y23, dydx23), c),
        corner((x23, y23, dydx23), (x3, ylow, 0.0), c),
    ];
    SegmentedCurve::new(&pts, 0.0, 0.0)
}

/// The factory's fibre (passive) force-length curve from strain `e_zero` (zero force) to
/// `e_iso` (one normalised force, slope `k_iso`), with slope `k_low` near its foot.
fn fiber_force_length(e_zero: f64, e_iso: f64, k_low: f64, k_iso: f64, curviness: f64) -> SegmentedCurve {
    let c = scale_curviness(curviness);
    let x_zero = 1.0 + e_zero;
    let x_iso = 1.0 + e_iso;
    let delta_x = (0.1 * (1.0 / k_iso)).min(0.1 * (x_iso - x_zero));
    let x_low = x_zero + delta_x;
    let x_foot = x_zero + 0.5 * (x_low - x_zero);
    let y_low = k_low * (x_low - x_foot);
    let pts = [
        corner((x_zero, 0.0, 0.0), (x_low, y_low, k_low), c),
        corner((x_low, y_low, k_low), (x_iso, 1.0, k_iso), c),
    ];
    SegmentedCurve::new(&pts, 0.0, k_iso)
}

/// The factory's force-velocity curve over normalised velocity in [-1, 1] (lengthening
/// positive), flat (slopes `dydx_c`, `dydx_e`) beyond.
#[allow(clippy::too_many_arguments)]
fn force_velocity(
    fmax_e: f64,
    dydx_c: f64,
    dydx_near_c: f64,
    dydx_iso: f64,
    dydx_e: f64,
    dydx_near_e: f64,
    conc_curviness: f64,
    ecc_curviness: f64,
) -> SegmentedCurve {
    let cc = scale_curviness(conc_curviness);
    let ce = scale_curviness(ecc_curviness);
    let (xc, yc) = (-1.0, 0.0);
    let x_near_c = -0.9;
    let y_near_c = yc + 0.5 * dydx_near_c * (x_near_c - xc) + 0.5 * dydx_c * (x_near_c - xc);
    let (x_iso, y_iso) = (0.0, 1.0);
    let (xe, ye) = (1.0, fmax_e);
    let x_near_e = 0.9;
    let y_near_e = ye + 0.5 * dydx_near_e * (x_near_e - xe) + 0.5 * dydx_e * (x_near_e - xe);
    let pts = [
        corner((xc, yc, dydx_c), (x_near_c, y_near_c, dydx_near_c), cc),
        corner((x_near_c, y_near_c, dydx_near_c), (x_iso, y_iso, dydx_iso), cc),
        corner((x_iso, y_iso, dydx_iso), (x_near_e, y_near_e, dydx_near_e), ce),
        corner((x_near_e, y_near_e, dydx_near_e), (xe, ye, dydx_e), ce),
    ];
    SegmentedCurve::new(&pts, dydx_c, dydx_e)
}

/// The factory's tendon force-length curve, over tendon strain divided by the strain at one
/// normalised force (so the curve is 1 at 1, with slope `k_iso`): a toe region up to
/// `f_toe`, then linear.
fn tendon_force_length_unit(k_iso: f64, f_toe: f64, curviness: f64) -> SegmentedCurve {
    let c = scale_curviness(curviness);
    let (x0, y0, dydx0) = (0.0, 0.0, 0.0);
    let (x_iso, y_iso) = (1.0, 1.0);
    let y_toe = f_toe;
    let x_toe = (y_toe - 1.0) / k_iso + x_iso;
    let x_foot = x0 + (x_toe - x0) / 10.0;
    let y_foot = 0.0;
    let y_toe_mid = y_toe * 0.5;
    let x_toe_mid = (y_toe_mid - y_iso) / k_iso + x_iso;
    let dydx_toe_mid = (y_toe_mid - y_foot) / (x_toe_mid - x_foot);
    let x_toe_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
    let y_toe_ctrl = y_foot + dydx_toe_mid * (x_toe_ctrl - x_foot);
    let pts = [
        corner((x0, y0, dydx0), (x_toe_ctrl, y_toe_ctrl, dydx_toe_mid), c),
        corner((x_toe_ctrl, y_toe_ctrl, dydx_toe_mid), (x_toe, y_toe, k_iso), c),
    ];
    SegmentedCurve::new(&pts, dydx0, k_iso)
}

/// Active force-length multiplier and its slope at normalised fibre length `l`.
///
/// ```
/// let (f, _) = strand_sim::curves::millard::active_force_length_with_slope(1.0);
/// assert!((f - 1.0).abs() < 1e-12);
/// ```
pub fn active_force_length_with_slope(l: f64) -> (f64, f64) {
    curves().active.value_slope(l)
}

/// Passive (fibre) force-length multiplier and its slope at normalised fibre length `l`.
pub fn passive_force_length_with_slope(l: f64) -> (f64, f64) {
    curves().passive.value_slope(l)
}

/// Integral of the passive force-length curve from l~ = 1 (where it starts) to `l`.
pub fn passive_force_length_integral(l: f64) -> f64 {
    curves().passive.integral(l)
}

/// Force-velocity multiplier and its slope at normalised fibre velocity `v` (lengthening
/// positive, -1 at maximal shortening).
pub fn force_velocity_with_slope(v: f64) -> (f64, f64) {
    curves().velocity.value_slope(v)
}

/// The normalised fibre velocity v~ of the damped equilibrium `c f_V(v~) + beta v~ = r`
/// (c >= 0, beta > 0), with f_V(v~) and f_V'(v~) there.
pub fn damped_velocity(c: f64, beta: f64, r: f64) -> (f64, f64, f64) {
    curves().velocity.solve_affine(c, beta, r)
}

/// Tendon force-length multiplier and its slope (per unit strain) at tendon strain `e`, for
/// a tendon strained `e0` at one normalised force (OpenSim's default 0.049).
pub fn tendon_force_with_slope(e: f64, e0: f64) -> (f64, f64) {
    let (f, s) = curves().tendon_unit.value_slope(e / e0);
    (f, s / e0)
}

/// The tendon strain beyond which the tendon curve is straight (the end of its toe).
pub fn tendon_linear_from(e0: f64) -> f64 {
    e0 * curves().tendon_unit.x_end()
}

/// A bound of the tendon curve's |d^2 f / d e^2| (normalised force per strain squared).
pub fn tendon_curvature_bound(e0: f64) -> f64 {
    curves().tendon_unit_curvature / (e0 * e0)
}

/// Integral of the tendon curve over strain from 0 to `e`.
pub fn tendon_force_integral(e: f64, e0: f64) -> f64 {
    e0 * curves().tendon_unit.integral(e / e0)
}
