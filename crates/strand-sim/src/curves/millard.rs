//! Millard et al. (2013)'s muscle curves with OpenSim's default parameters, as
//! `Millard2012EquilibriumMuscle` (its damped model) uses them: `ActiveForceLengthCurve`, `FiberForceLengthCurve`,
//! `ForceVelocityCurve` and `TendonForceLengthCurve`, each a segmented quintic Bezier curve
//! built as OpenSim's `SmoothSegmentedFunctionFactory` builds it (see [`super::bezier`]).
//!
//! The tendon curve for a strain `e0` at one normalised force is `G(e / e0)` with `G` the
//! curve for e0 = 1: every abscissa of the factory's construction is `1 + e0 x` and every
//! slope `s / e0`, so the control points scale exactly.

use super::bezier::{corner, scale_curviness, SegmentedCurve};
use std::sync::OnceLock;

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

/// The four default curves.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MillardCurves {
    pub active: SegmentedCurve,
    pub passive: SegmentedCurve,
    pub velocity: SegmentedCurve,
    /// The tendon curve over tendon strain for a strain of 1 at one normalised force.
    pub tendon_unit: SegmentedCurve,
}

/// The curves, built once.
pub(crate) fn curves() -> &'static MillardCurves {
    static CURVES: OnceLock<MillardCurves> = OnceLock::new();
    CURVES.get_or_init(|| MillardCurves {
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
        // TendonForceLengthCurve's fitted values: stiffness 1.375 / e0 at one force, toe ends
        // at 2/3 of it, curviness 0.5.
        tendon_unit: tendon_force_length_unit(1.375, 2.0 / 3.0, 0.5),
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

/// Tendon force-length multiplier and its slope (per unit strain) at tendon strain `e`, for
/// a tendon strained `e0` at one normalised force (OpenSim's default 0.049).
pub fn tendon_force_with_slope(e: f64, e0: f64) -> (f64, f64) {
    let (f, s) = curves().tendon_unit.value_slope(e / e0);
    (f, s / e0)
}

/// Integral of the tendon curve over strain from 0 to `e`.
pub fn tendon_force_integral(e: f64, e0: f64) -> f64 {
    e0 * curves().tendon_unit.integral(e / e0)
}
