//! De Groote et al. (2016)'s analytic muscle curves with the constants of OpenSim's
//! `DeGrooteFregly2016Muscle` (which corrects the paper's rounded constants so that the
//! curves pass through their nominal points: f_L(1) = 1, f_V(-1) = 0, f_V(0) = 1, f_T at zero
//! strain 0) and its defaults: active force width scale 1, passive fibre strain 0.6 at one
//! normalised force, tendon strain 0.049 at one normalised force (here a parameter).
//!
//! These are the curves as OpenSim evaluates them: the passive curve is negative below
//! l~ = 0.2, the tendon curve below zero strain and the force-velocity curve beyond maximal
//! shortening. The engine clamps a strand's forces at zero ([`crate::muscle_law`]).

/// Active force-length: three Gaussian-like terms `b1 exp(-(x - b2)^2 / (2 (b3 + b4 x)^2))`.
const ACTIVE: [[f64; 4]; 3] = [
    [
        0.8150671134243542,
        1.055033428970575,
        0.162384573599574,
        0.063303448465465,
    ],
    [
        0.433004984392647,
        0.716775413397760,
        -0.029947116970696,
        0.200356847296188,
    ],
    [0.1, 1.0, 0.353553390593274, 0.0],
];
/// Passive exponential shape factor kPE.
const K_PE: f64 = 4.0;
/// Passive fibre strain at one normalised force (OpenSim's default).
pub const PASSIVE_STRAIN: f64 = 0.6;
/// The shortest normalised fibre length of OpenSim's model, where the passive curve is 0.
pub const MIN_FIBRE_LENGTH: f64 = 0.2;
/// Tendon curve `c1 exp(kT (l_T - c2)) - c3`.
const C1: f64 = 0.2;
const C2: f64 = 1.0;
const C3: f64 = 0.2;
/// Force-velocity curve `d1 ln(d2 v + d3 + sqrt((d2 v + d3)^2 + 1)) + d4`.
const D1: f64 = -0.3211346127989808;
const D2: f64 = -8.149;
const D3: f64 = -0.374;
const D4: f64 = 0.8825327733249912;

/// Active force-length multiplier and its slope at normalised fibre length `l`.
///
/// ```
/// let (f, s) = strand_sim::curves::degroote::active_force_length_with_slope(1.0);
/// assert!((f - 1.0).abs() < 1e-9 && s.abs() < 1e-3);
/// ```
pub fn active_force_length_with_slope(l: f64) -> (f64, f64) {
    let mut f = 0.0;
    let mut d = 0.0;
    for [b1, b2, b3, b4] in ACTIVE {
        let w = b3 + b4 * l;
        let g = b1 * (-0.5 * (l - b2) * (l - b2) / (w * w)).exp();
        f += g;
        // d/dl of -(l - b2)^2 / (2 w^2) = -(l - b2) (b3 + b2 b4) / w^3.
        d += g * (b2 - l) * (b3 + b2 * b4) / (w * w * w);
    }
    (f, d)
}

/// `(offset, denominator)` of the passive curve: it is 0 at l~ = 0.2 and 1 at 1 + e0.
fn passive_terms() -> (f64, f64) {
    let offset = (K_PE * (MIN_FIBRE_LENGTH - 1.0) / PASSIVE_STRAIN).exp();
    (offset, K_PE.exp() - offset)
}

/// Passive force-length multiplier and its slope at `l` (negative below l~ = 0.2).
pub fn passive_force_length_with_slope(l: f64) -> (f64, f64) {
    let (offset, denom) = passive_terms();
    let e = (K_PE * (l - 1.0) / PASSIVE_STRAIN).exp();
    ((e - offset) / denom, K_PE * e / (PASSIVE_STRAIN * denom))
}

/// Integral of the passive curve from l~ = 0.2 to `l`.
pub fn passive_force_length_integral(l: f64) -> f64 {
    let (offset, denom) = passive_terms();
    let prim = |x: f64| PASSIVE_STRAIN / K_PE * (K_PE * (x - 1.0) / PASSIVE_STRAIN).exp() - offset * x;
    (prim(l) - prim(MIN_FIBRE_LENGTH)) / denom
}

/// Force-velocity multiplier and its slope at normalised velocity `v` (lengthening positive).
pub fn force_velocity_with_slope(v: f64) -> (f64, f64) {
    let t = D2 * v + D3;
    let root = (t * t + 1.0).sqrt();
    (D1 * (t + root).ln() + D4, D1 * D2 / root)
}

/// The tendon stiffness parameter kT for strain `e0` at one normalised force.
pub fn tendon_stiffness(e0: f64) -> f64 {
    ((1.0 + C3) / C1).ln() / (1.0 + e0 - C2)
}

/// Tendon force multiplier and its slope per unit strain at tendon strain `e` (negative below
/// zero strain), for strain `e0` at one normalised force.
pub fn tendon_force_with_slope(e: f64, e0: f64) -> (f64, f64) {
    let k = tendon_stiffness(e0);
    let x = C1 * (k * (1.0 + e - C2)).exp();
    (x - C3, k * x)
}

/// Integral of the tendon curve over strain from 0 to `e`.
pub fn tendon_force_integral(e: f64, e0: f64) -> f64 {
    let k = tendon_stiffness(e0);
    let prim = |s: f64| C1 / k * (k * (1.0 + s - C2)).exp() - C3 * s;
    prim(e) - prim(0.0)
}
