//! The standing long jump's score: the model's foot points and the state where the feet land
//! => the distance from the start line to the rearmost foot point, and how far the body would
//! fall back behind that point; the projected landing of a rollout that ran out of time in the
//! air.
//!
//! The jump goes towards +x over the ground line y = 0, and is measured as in the standing long
//! jump (and in Ashby & Heegaard 2002): from the start line, the foremost foot point at t = 0
//! (the toes), to the rearmost foot point where the feet land (the heel mark).
//!
//! - Foot points ([`FootPoints`]): the contact points the model declares on its friction body
//!   (the foot; the fish's tail): the friction point and the friction body's contact corners.
//! - Distance D = x of the rearmost foot point at the first touchdown after a real flight
//!   (the phase machine's landing, [`crate::phase`]) minus x of the foremost foot point at
//!   t = 0.
//! - A fall backwards ([`DistanceScore::fall_back_m`]): the landing holds only if the body's
//!   momentum carries its centre of mass over the feet. The test is the extrapolated centre of
//!   mass of Hof, Gazendam & Sinke (2005, J Biomech 38:1-8), `x + vx / omega` with
//!   `omega = sqrt(g / y)` (the CoM's height y above the ground): if it lies behind the rearmost
//!   foot point, the jumper sits down behind the heels, and the mark that counts is the
//!   extrapolated CoM's, `fall_back_m` = how far it lies behind the heel. The objective scores
//!   `D - fall_back_m`: continuous in the landing state (zero while the CoM carries over), so a
//!   candidate gains nothing by throwing its feet further forward than its CoM can follow.
//! - A fall (a body other than the feet reaches the ground first, or with them) scores no
//!   distance ahead of where the heel stood at t = 0: its objective counts only
//!   `min(D - fall_back_m, D0)`, with D0 the heel's starting D (minus the foot's length), plus
//!   the fall penalty, so a dive forward never beats standing still (the calibrated human
//!   found one: falling forward like a plank put its feet 1.9 m past the line).
//! - No flight (no takeoff with the centre of mass rising): the same `min(D - fall_back_m,
//!   D0)`, without the penalty. Feet that slide, tip over their toes or leave the ground while
//!   the body topples forward have not jumped (the calibrated human found both: kneeling
//!   forward onto its face, its tipped feet put the rearmost foot point 0.12-0.16 m past the
//!   line).
//! - No touchdown within the time limit ([`Landing::projected`]): the foot is carried on
//!   ballistically with its centre's velocity (its rotation frozen) until its lowest point
//!   reaches the ground, and the centre of mass with it; a foot still on the ground is scored
//!   where it stands. If another body, carried on the same way, would reach the ground before
//!   the feet, the body is falling: a fall (the calibrated human found that hole too, diving
//!   forward so that the time limit came before its trunk reached the ground).

use strand_sim::{observe, Model, State};

/// The contact points of a model's friction body (its foot), in that body's frame.
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/human-calibrated.json");
/// let model = strand_sim::Model::from_file(path).unwrap();
/// let feet = jump_opt::distance::FootPoints::of(&model).unwrap();
/// let state = model.initial_state();
/// // The human's foot is 0.21 m long: its toes lie 0.21 m ahead of its heel.
/// let length = feet.foremost_x(&state) - feet.rearmost_x(&state);
/// assert!((length - 0.21).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FootPoints {
    body: usize,
    points: Vec<[f64; 2]>,
}

impl FootPoints {
    /// The friction point and every contact corner of the friction body (`Ground::contacts` on
    /// `Ground::body`); `None` for a model without ground.
    pub fn of(model: &Model) -> Option<FootPoints> {
        let ground = model.ground.as_ref()?;
        let mut points = vec![ground.point];
        points.extend(
            ground
                .contacts
                .iter()
                .filter(|(b, _)| *b == ground.body)
                .map(|(_, p)| *p),
        );
        Some(FootPoints {
            body: ground.body,
            points,
        })
    }

    /// The body that carries the foot points.
    pub fn body(&self) -> usize {
        self.body
    }

    /// The foot points' world positions in `state`, m.
    pub fn world<'a>(&'a self, state: &'a State) -> impl Iterator<Item = [f64; 2]> + 'a {
        self.points
            .iter()
            .map(move |&p| observe::point_position(state, self.body, p))
    }

    /// x of the foremost foot point (the toes), m.
    pub fn foremost_x(&self, state: &State) -> f64 {
        self.world(state).map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max)
    }

    /// x of the rearmost foot point (the heel), m.
    pub fn rearmost_x(&self, state: &State) -> f64 {
        self.world(state).map(|p| p[0]).fold(f64::INFINITY, f64::min)
    }

    /// y of the lowest foot point, m.
    pub fn lowest_y(&self, state: &State) -> f64 {
        self.world(state).map(|p| p[1]).fold(f64::INFINITY, f64::min)
    }
}

/// Where the body meets the ground at the end of a distance rollout, and how its centre of mass
/// moves then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landing {
    /// x of the mark that counts: the rearmost foot point (after a fall, the rearmost point on
    /// the ground), m.
    pub mark_x: f64,
    /// Centre of mass, m.
    pub com: [f64; 2],
    /// Centre-of-mass velocity, m/s.
    pub com_v: [f64; 2],
}

impl Landing {
    /// The landing of `state` as it is: the rearmost foot point, the centre of mass now.
    pub fn at(feet: &FootPoints, model: &Model, state: &State) -> Landing {
        Landing {
            mark_x: feet.rearmost_x(state),
            com: observe::center_of_mass(model, state),
            com_v: observe::center_of_mass_velocity(model, state),
        }
    }

    /// The landing that a body in the air in `state` would make under gravity `g` (m/s^2,
    /// downwards): the foot points carried on with the foot's centre velocity (its rotation
    /// frozen) until the lowest one reaches y = 0, the centre of mass moved ballistically over
    /// the same time. With the seconds ahead of `state`. A foot on or below the ground (or no
    /// gravity) gives [`Landing::at`] and 0 s.
    ///
    /// ```
    /// use jump_opt::distance::{FootPoints, Landing};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/fish.json");
    /// let model = strand_sim::Model::from_file(path).unwrap();
    /// let feet = FootPoints::of(&model).unwrap();
    /// let mut state = model.initial_state();
    /// // Lift the fish 0.2 m and throw it forward at 1 m/s, up at 2 m/s.
    /// for b in 0..model.bodies.len() {
    ///     state.q[3 * b + 1] += 0.2;
    ///     state.v[3 * b] = 1.0;
    ///     state.v[3 * b + 1] = 2.0;
    /// }
    /// let (landing, ahead) = Landing::projected(&feet, &model, &state, 9.81);
    /// let t = (2.0 + (4.0f64 + 2.0 * 9.81 * 0.2).sqrt()) / 9.81;
    /// assert!((ahead - t).abs() < 1e-12);
    /// assert!((landing.mark_x - (feet.rearmost_x(&state) + t)).abs() < 1e-12);
    /// ```
    pub fn projected(feet: &FootPoints, model: &Model, state: &State, g: f64) -> (Landing, f64) {
        let now = Landing::at(feet, model, state);
        let low = feet.lowest_y(state);
        let b = feet.body();
        let (vx, vy) = (state.v[3 * b], state.v[3 * b + 1]);
        if !(low > 0.0 && g > 0.0) {
            return (now, 0.0);
        }
        let t = time_to_ground(low, vy, g);
        let [cx, cy] = now.com;
        let [cvx, cvy] = now.com_v;
        let landing = Landing {
            mark_x: now.mark_x + vx * t,
            com: [cx + cvx * t, cy + cvy * t - 0.5 * g * t * t],
            com_v: [cvx, cvy - g * t],
        };
        (landing, t)
    }
}

/// Seconds until a point at height `y` (m) moving up at `vy` (m/s) falls to y = 0 under
/// gravity `g` (m/s^2, downwards): 0 for a point on or below the ground, infinite without
/// gravity for a point above it.
///
/// ```
/// // Dropped from 4.905 m it lands after 1 s; thrown up at 9.81 m/s from the ground, after 2 s.
/// assert!((jump_opt::distance::time_to_ground(4.905, 0.0, 9.81) - 1.0).abs() < 1e-12);
/// assert!((jump_opt::distance::time_to_ground(0.0, 9.81, 9.81) - 2.0).abs() < 1e-12);
/// ```
pub fn time_to_ground(y: f64, vy: f64, g: f64) -> f64 {
    if y < 0.0 || (y == 0.0 && vy <= 0.0) {
        return 0.0;
    }
    if g <= 0.0 {
        return f64::INFINITY;
    }
    (vy + (vy * vy + 2.0 * g * y).sqrt()) / g
}

/// A landing's distance and its fall backwards, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceScore {
    /// D: the landing mark's x minus the start line's, m (negative behind the start line).
    pub distance_m: f64,
    /// How far the extrapolated centre of mass lies behind the landing mark (0 when the body's
    /// momentum carries it over the feet), m.
    pub fall_back_m: f64,
}

impl DistanceScore {
    /// The distance the objective scores: D less the fall backwards, m.
    pub fn scored_m(&self) -> f64 {
        self.distance_m - self.fall_back_m
    }
}

/// The extrapolated centre of mass `x + vx / omega`, `omega = sqrt(g / y)` (Hof et al. 2005):
/// where an inverted pendulum over the feet with this CoM state would come to rest, m. The CoM
/// position alone if it is not above the ground or there is no gravity.
///
/// ```
/// // 1 m high, 2 m/s forward: omega = sqrt(9.81) = 3.13 rad/s, 0.64 m ahead.
/// let x = jump_opt::distance::extrapolated_com_x([0.0, 1.0], [2.0, -1.0], 9.81);
/// assert!((x - 2.0 / 9.81f64.sqrt()).abs() < 1e-12);
/// ```
pub fn extrapolated_com_x(com: [f64; 2], com_v: [f64; 2], g: f64) -> f64 {
    if com[1] > 0.0 && g > 0.0 {
        com[0] + com_v[0] / (g / com[1]).sqrt()
    } else {
        com[0]
    }
}

/// The score of `landing` for a jump from the start line `start_x` under gravity `g`.
///
/// ```
/// use jump_opt::distance::{score, Landing};
/// // Heel 1.5 m past the start line, the CoM 0.3 m behind it at 0.8 m moving at 2 m/s: it
/// // carries over (extrapolated 0.3 m past the heel), nothing falls back.
/// let ok = Landing { mark_x: 1.6, com: [1.3, 0.8], com_v: [2.0, -2.0] };
/// let s = score(0.1, &ok, 9.81);
/// assert!((s.distance_m - 1.5).abs() < 1e-12 && s.fall_back_m == 0.0);
/// // Moving at 0.5 m/s it does not: it falls back behind the heel.
/// let back = Landing { com_v: [0.5, -2.0], ..ok };
/// assert!(score(0.1, &back, 9.81).fall_back_m > 0.1);
/// ```
pub fn score(start_x: f64, landing: &Landing, g: f64) -> DistanceScore {
    let behind = landing.mark_x - extrapolated_com_x(landing.com, landing.com_v, g);
    DistanceScore {
        distance_m: landing.mark_x - start_x,
        fall_back_m: behind.max(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    /// A synthetic long jump: the heel and the CoM move ballistically from the takeoff until the
    /// heel, which starts `heel_y` above the ground, reaches it; scored as the rollout scores a
    /// touchdown.
    fn ballistic_landing(vx: f64, vy: f64, heel: [f64; 2], com: [f64; 2], h: f64) -> Landing {
        let (mut t, mut heel_y) = (0.0, heel[1]);
        while heel_y > 0.0 {
            t += h;
            heel_y = heel[1] + vy * t - 0.5 * G * t * t;
        }
        Landing {
            mark_x: heel[0] + vx * t,
            com: [com[0] + vx * t, com[1] + vy * t - 0.5 * G * t * t],
            com_v: [vx, vy - G * t],
        }
    }

    #[test]
    fn a_synthetic_jump_scores_its_ballistic_heel_distance_to_one_step() {
        // Takeoff at 45 degrees, 3 m/s: toes at the start line x = 0.2, heel 0.2 m behind
        // them, both 0.05 m up; the CoM 1 m above the heel and 0.4 m ahead of it.
        let (v, h) = (3.0f64, 1e-4);
        let (vx, vy) = (v / 2f64.sqrt(), v / 2f64.sqrt());
        let landing = ballistic_landing(vx, vy, [0.0, 0.05], [0.4, 1.05], h);
        let s = score(0.2, &landing, G);
        let t = (vy + (vy * vy + 2.0 * G * 0.05).sqrt()) / G;
        let exact = vx * t - 0.2;
        assert!(
            (s.distance_m - exact).abs() <= vx * h,
            "{} vs {exact}",
            s.distance_m
        );
        // The CoM lands 1 m above and 0.4 m ahead of the heel: it carries over.
        assert_eq!(s.fall_back_m, 0.0);
        assert_eq!(s.scored_m(), s.distance_m);
    }

    #[test]
    fn the_fall_back_penalty_grows_continuously_from_zero() {
        // The same landing with the CoM placed further and further behind the heel: the score
        // is the distance until the extrapolated CoM passes behind the heel, then falls with
        // it at slope 1, without a jump.
        let base = Landing {
            mark_x: 1.8,
            com: [1.8, 0.7],
            com_v: [1.5, -2.5],
        };
        let reach = 1.5 / (G / 0.7).sqrt();
        let mut prev = f64::INFINITY;
        for k in 0..=100 {
            let behind = 0.01 * k as f64;
            let l = Landing {
                com: [1.8 - behind, 0.7],
                ..base
            };
            let s = score(0.0, &l, G);
            assert_eq!(s.distance_m, 1.8);
            let expected = (behind - reach).max(0.0);
            assert!((s.fall_back_m - expected).abs() < 1e-12, "behind {behind}");
            assert!(s.scored_m() <= prev);
            assert!(prev == f64::INFINITY || prev - s.scored_m() <= 0.01 + 1e-12);
            prev = s.scored_m();
        }
    }

    #[test]
    fn a_backward_jump_scores_negative_and_falls_back() {
        let l = Landing {
            mark_x: -0.5,
            com: [-0.3, 0.9],
            com_v: [-1.0, -2.0],
        };
        let s = score(0.2, &l, G);
        assert!((s.distance_m + 0.7).abs() < 1e-12);
        // Moving backwards, the extrapolated CoM lies 0.10 m behind the rearmost point: it
        // falls back too.
        let behind = -0.5 - (-0.3 - 1.0 / (G / 0.9).sqrt());
        assert!((s.fall_back_m - behind).abs() < 1e-12);
        assert!(s.scored_m() < s.distance_m);
    }
}
