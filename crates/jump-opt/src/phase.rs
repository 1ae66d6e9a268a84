//! Per-step observations => the jump's phase and when the rollout stops: the phase machine of
//! [`crate::rollout`], as a pure type (no simulator in it) so that it can be tested on
//! hand-made observation sequences.
//!
//! Phases: `stance` (feet on the ground) -> `flight` (takeoff: the feet left the ground,
//! whichever way the centre of mass moves) -> `apex` (at least [`MIN_FLIGHT_S`] after takeoff,
//! the measurement point and the centre of mass both descend: a trunk rotating forward can
//! lower the measured corner while the body still rises, which must not end the jump) ->
//! `descent` -> `landing` (touchdown: the feet hit the ground again, the "second collision"; a
//! touchdown within [`MIN_FLIGHT_S`] of takeoff is a scuff and goes back to `stance`, the
//! takeoff forgotten) -> back to `stance` when several landings are allowed.
//!
//! No event depends on the sign of a velocity at the step the feet leave the ground, or on
//! a descent in the first [`MIN_FLIGHT_S`] of a flight: either would make a rollout's end, and
//! with it H, depend on the time step for a foot that leaves the ground slowly.
//!
//! Stops: at the apex of a flight once `landings - 1` touchdowns have happened (with the
//! default `landings = 1`: the first apex); at the `landings`-th touchdown (reached only by a
//! flight whose apex was not seen before it touched down); when the model has fallen. A
//! machine made [`PhaseMachine::until_touchdown`] (the distance objective, which is scored
//! where the feet land) does not stop at an apex: it stops at the `landings`-th touchdown.

use crate::rollout::RolloutStopReason;
use serde::{Deserialize, Serialize};

/// Shortest flight (s) that counts: feet touching down sooner is a scuff, not a landing, and
/// the takeoff is forgotten.
pub const MIN_FLIGHT_S: f64 = 0.02;

/// Phase of the jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Feet on the ground.
    Stance,
    /// Airborne and the measurement point rising.
    Flight,
    /// The step at which the measurement point started to descend.
    Apex,
    /// Airborne, descending.
    Descent,
    /// The step of a touchdown.
    Landing,
}

impl Phase {
    /// Lower-case name (`"stance"`, ...), as in `trajectory.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Stance => "stance",
            Phase::Flight => "flight",
            Phase::Apex => "apex",
            Phase::Descent => "descent",
            Phase::Landing => "landing",
        }
    }
}

/// What the phase machine sees after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Simulated time at the end of the step, s.
    pub time: f64,
    /// Height of the measurement point, m.
    pub measure_y: f64,
    /// Height of the centre of mass, m.
    pub com_y: f64,
    /// Horizontal velocity of the centre of mass, m/s.
    pub com_vx: f64,
    /// Vertical velocity of the centre of mass, m/s.
    pub com_vy: f64,
    /// Are the feet (the friction body) on the ground?
    pub on_ground: bool,
    /// Has a body that started clear of the ground touched it?
    pub fallen: bool,
}

/// The first takeoff that turned into a real flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Takeoff {
    /// Time of the step the feet left the ground, s.
    pub time: f64,
    /// Centre-of-mass height then, m.
    pub com_y: f64,
    /// Centre-of-mass horizontal velocity then, m/s.
    pub com_vx: f64,
    /// Centre-of-mass vertical velocity then, m/s.
    pub com_vy: f64,
}

/// The outcome of one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// The phase after the step.
    pub phase: Phase,
    /// Why the rollout stops after this step, if it does.
    pub stop: Option<RolloutStopReason>,
}

/// The phase machine: feed it one [`Observation`] per step with [`PhaseMachine::update`].
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseMachine {
    landings: u32,
    /// Whether the apex of the last allowed flight stops the rollout (the height objective);
    /// false: only the touchdown does (the distance objective).
    stop_at_apex: bool,
    timestep: f64,
    phase: Phase,
    /// Takeoff candidate, committed as [`Takeoff`] once the flight is real.
    pending: Option<Takeoff>,
    was_on_ground: bool,
    prev_measure: f64,
    touchdowns: u32,
    takeoff: Option<Takeoff>,
    apex_time: Option<f64>,
}

impl PhaseMachine {
    /// A machine in `stance` at the initial state: the measurement point's height, whether the
    /// feet are on the ground, the simulator's time step (the apex is dated one step before it
    /// is seen) and the number of touchdowns allowed (at least 1).
    pub fn new(measure_y: f64, on_ground: bool, timestep: f64, landings: u32) -> Self {
        Self {
            landings,
            stop_at_apex: true,
            timestep,
            phase: Phase::Stance,
            pending: None,
            was_on_ground: on_ground,
            prev_measure: measure_y,
            touchdowns: 0,
            takeoff: None,
            apex_time: None,
        }
    }

    /// The same machine, stopping at the `landings`-th touchdown instead of at the apex of the
    /// last allowed flight (the apex is still dated): the distance objective, scored where the
    /// feet land.
    ///
    /// ```
    /// use jump_opt::phase::{Observation, PhaseMachine, Phase};
    /// let mut pm = PhaseMachine::new(1.0, false, 0.001, 1).until_touchdown();
    /// let (mut y, mut vy) = (1.0, 2.0);
    /// let mut t = 0.0;
    /// loop {
    ///     t += 0.001;
    ///     vy -= 9.81 * 0.001;
    ///     y += vy * 0.001;
    ///     let on_ground = y <= 0.5;
    ///     let o = Observation { time: t, measure_y: y, com_y: y, com_vx: 1.0, com_vy: vy, on_ground, fallen: false };
    ///     if pm.update(&o).stop.is_some() {
    ///         assert_eq!(pm.phase(), Phase::Landing);
    ///         assert!(pm.apex_time().is_some());
    ///         break;
    ///     }
    /// }
    /// ```
    pub fn until_touchdown(mut self) -> Self {
        self.stop_at_apex = false;
        self
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The first real takeoff, once there is one.
    pub fn takeoff(&self) -> Option<Takeoff> {
        self.takeoff
    }

    /// Time of the first apex (the last step the measurement point rose), s.
    pub fn apex_time(&self) -> Option<f64> {
        self.apex_time
    }

    /// Touchdowns so far (scuffs not counted).
    pub fn touchdowns(&self) -> u32 {
        self.touchdowns
    }

    /// Whether the next [`PhaseMachine::update`], fed an observation with `on_ground`, reads
    /// its centre-of-mass velocity (`com_vx`, `com_vy`): at a takeoff and in the air. On the
    /// ground in stance it does not, and a rollout need not compute it (the values passed are
    /// then never read).
    ///
    /// ```
    /// use jump_opt::phase::PhaseMachine;
    /// let pm = PhaseMachine::new(1.0, true, 0.001, 1);
    /// assert!(!pm.reads_com_velocity(true));
    /// assert!(pm.reads_com_velocity(false));
    /// ```
    pub fn reads_com_velocity(&self, on_ground: bool) -> bool {
        !on_ground || !matches!(self.phase, Phase::Stance | Phase::Landing)
    }

    /// Advance by one step.
    pub fn update(&mut self, o: &Observation) -> Transition {
        let on = o.on_ground;
        let mut stop = None;
        self.phase = match self.phase {
            Phase::Stance | Phase::Landing => {
                if !on {
                    self.pending = Some(Takeoff {
                        time: o.time,
                        com_y: o.com_y,
                        com_vx: o.com_vx,
                        com_vy: o.com_vy,
                    });
                    Phase::Flight
                } else {
                    Phase::Stance
                }
            }
            Phase::Flight | Phase::Apex | Phase::Descent => {
                let off = self.pending.unwrap_or(Takeoff {
                    time: o.time,
                    com_y: o.com_y,
                    com_vx: o.com_vx,
                    com_vy: o.com_vy,
                });
                let flown = o.time - off.time;
                let touchdown = on && !self.was_on_ground;
                let descending = o.measure_y < self.prev_measure && o.com_vy < 0.0;
                if touchdown && flown < MIN_FLIGHT_S && self.phase == Phase::Flight {
                    // A scuff, not a flight: back to stance, the takeoff does not count.
                    self.pending = None;
                    Phase::Stance
                } else {
                    let real = flown >= MIN_FLIGHT_S;
                    if real || self.phase != Phase::Flight {
                        self.takeoff.get_or_insert(off);
                    }
                    if touchdown {
                        self.touchdowns += 1;
                        Phase::Landing
                    } else if self.phase == Phase::Flight && descending && real {
                        self.apex_time.get_or_insert(o.time - self.timestep);
                        if self.stop_at_apex && self.touchdowns + 1 >= self.landings {
                            stop = Some(RolloutStopReason::Apex);
                        }
                        Phase::Apex
                    } else if self.phase == Phase::Flight {
                        Phase::Flight
                    } else {
                        Phase::Descent
                    }
                }
            }
        };
        if self.phase == Phase::Landing && self.touchdowns >= self.landings {
            stop = Some(RolloutStopReason::Landing);
        }
        if stop.is_none() && o.fallen {
            stop = Some(RolloutStopReason::Fallen);
        }
        self.was_on_ground = on;
        self.prev_measure = o.measure_y;
        Transition {
            phase: self.phase,
            stop,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: f64 = 0.0005;

    /// Drives a machine with observations one time step apart.
    struct Driver {
        pm: PhaseMachine,
        t: f64,
        log: Vec<Transition>,
    }

    impl Driver {
        fn new(landings: u32) -> Self {
            Self {
                pm: PhaseMachine::new(1.0, true, H, landings),
                t: 0.0,
                log: Vec::new(),
            }
        }

        /// One step to `measure_y` with the CoM at `com_y` moving at `com_vy`.
        fn step(&mut self, on_ground: bool, measure_y: f64, com_y: f64, com_vy: f64) -> Transition {
            self.t += H;
            let tr = self.pm.update(&Observation {
                time: self.t,
                measure_y,
                com_y,
                com_vx: 0.0,
                com_vy,
                on_ground,
                fallen: false,
            });
            self.log.push(tr);
            tr
        }

        /// Up to `n` steps of ballistic flight after a takeoff at `t_off`: the CoM follows
        /// y0 + vy0 t - g t^2 / 2 and the measurement point is 0.1 m above it. Stops early at a
        /// transition that ends the rollout, which it returns (else the last one).
        fn fly(&mut self, n: usize, t_off: f64, y0: f64, vy0: f64) -> Transition {
            let mut last = None;
            for _ in 0..n {
                let t = self.t + H - t_off;
                let y = y0 + vy0 * t - 4.905 * t * t;
                let tr = self.step(false, y + 0.1, y, vy0 - 9.81 * t);
                last = Some(tr);
                if tr.stop.is_some() {
                    break;
                }
            }
            last.expect("n > 0")
        }

        fn phases(&self) -> Vec<Phase> {
            let mut p: Vec<Phase> = self.log.iter().map(|t| t.phase).collect();
            p.dedup();
            p
        }
    }

    #[test]
    fn a_scuff_within_20_ms_is_forgotten_and_the_real_takeoff_counts() {
        let mut d = Driver::new(1);
        for _ in 0..10 {
            assert_eq!(d.step(true, 1.0, 0.9, -0.1).phase, Phase::Stance);
        }
        // Off the ground rising, back down 15 ms later: a scuff.
        let t_scuff = d.t + H;
        assert_eq!(d.step(false, 1.0, 0.9, 0.2).phase, Phase::Flight);
        assert_eq!(d.fly(29, t_scuff, 0.9, 0.2).phase, Phase::Flight);
        assert!(d.t + H - t_scuff < MIN_FLIGHT_S);
        let tr = d.step(true, 1.0, 0.9, -0.1);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Stance,
                stop: None
            }
        );
        assert_eq!(d.pm.takeoff(), None);
        assert_eq!(d.pm.touchdowns(), 0);
        // The real takeoff: committed once it has flown 20 ms, the apex ends the rollout.
        for _ in 0..20 {
            d.step(true, 1.0, 0.9, 0.5);
        }
        let t_off = d.t + H;
        d.step(false, 1.01, 0.91, 2.0);
        d.fly(30, t_off, 0.91, 2.0);
        assert_eq!(d.pm.takeoff(), None, "not before it has flown 20 ms");
        d.fly(15, t_off, 0.91, 2.0);
        let off = d.pm.takeoff().expect("a 20 ms flight is a takeoff");
        assert_eq!((off.time, off.com_y, off.com_vy), (t_off, 0.91, 2.0));
        // 2 m/s: the apex after 2 / g = 0.204 s of flight.
        let tr = d.fly(1000, t_off, 0.91, 2.0);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Apex,
                stop: Some(RolloutStopReason::Apex)
            }
        );
        let flight = d.pm.apex_time().unwrap() - t_off;
        assert!(
            (flight - 2.0 / 9.81).abs() < 2.0 * H,
            "apex after {flight} s of flight"
        );
        assert_eq!(
            d.phases(),
            [
                Phase::Stance,
                Phase::Flight,
                Phase::Stance,
                Phase::Flight,
                Phase::Apex
            ]
        );
    }

    #[test]
    fn feet_leaving_while_the_com_sinks_are_a_flight_whose_apex_waits_20_ms() {
        // The feet leave the ground while the CoM already descends (a slow lift-off: at one
        // time step its last ground step rises, at another it sinks). Either way it is a
        // flight, and a descent in its first 20 ms is not an apex.
        for vy_off in [0.01, -0.01] {
            let mut d = Driver::new(1);
            d.step(true, 1.0, 0.9, 0.0);
            let t_off = d.t + H;
            let mut first_stop = None;
            for _ in 0..100 {
                let t = d.t + H - t_off;
                let y = 0.9 + vy_off * t - 4.905 * t * t;
                let tr = d.step(false, y + 0.1, y, vy_off - 9.81 * t);
                if tr.stop.is_some() {
                    first_stop = Some((d.t, tr));
                    break;
                }
                assert_eq!(tr.phase, Phase::Flight, "vy_off {vy_off}, t {}", d.t);
            }
            let (t_stop, tr) = first_stop.expect("the flight's apex ends the rollout");
            assert_eq!(
                tr,
                Transition {
                    phase: Phase::Apex,
                    stop: Some(RolloutStopReason::Apex)
                }
            );
            // The first step at or after 20 ms of flight (to round-off in the step count).
            assert!(
                (t_stop - t_off - MIN_FLIGHT_S).abs() < 1.5 * H,
                "vy_off {vy_off}: stopped {} s after takeoff",
                t_stop - t_off
            );
            let off = d.pm.takeoff().expect("a 20 ms flight is a takeoff");
            assert_eq!((off.time, off.com_vy), (t_off, vy_off));
        }
    }

    #[test]
    fn no_apex_while_the_com_still_rises() {
        let mut d = Driver::new(1);
        d.step(true, 1.0, 0.9, 0.5);
        let t_off = d.t + H;
        d.step(false, 1.0, 0.9, 1.5);
        assert_eq!(d.fly(50, t_off, 0.9, 1.5).phase, Phase::Flight);
        // The measured corner drops (the trunk pitches forward) while the CoM rises: flight.
        for k in 0..40 {
            let tr = d.step(false, 0.9 - 0.001 * k as f64, 1.0 + 0.001 * k as f64, 0.5);
            assert_eq!(
                tr,
                Transition {
                    phase: Phase::Flight,
                    stop: None
                }
            );
        }
        // The point rises again while the CoM descends: still flight.
        let tr = d.step(false, 0.95, 1.04, -0.01);
        assert_eq!(tr.phase, Phase::Flight);
        // Both descend: the apex, dated at the step before.
        let tr = d.step(false, 0.949, 1.039, -0.02);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Apex,
                stop: Some(RolloutStopReason::Apex)
            }
        );
        assert_eq!(d.pm.apex_time(), Some(d.t - H));
    }

    #[test]
    fn several_landings_hop_until_the_last_flight_s_apex() {
        // landings = 3: two hops land and go on; the third flight's apex ends it.
        let mut d = Driver::new(3);
        let mut stops = Vec::new();
        for hop in 0..3 {
            d.step(true, 1.0, 0.9, 0.1);
            let t_off = d.t + H;
            d.step(false, 1.0, 0.9, 1.0);
            // 1 m/s: back at the takeoff height after 2 / g = 0.204 s (408 steps).
            let tr = d.fly(400, t_off, 0.9, 1.0);
            if let Some(s) = tr.stop {
                stops.push((hop, s));
                break;
            }
            assert_eq!(tr.phase, Phase::Descent);
            let tr = d.step(true, 1.0, 0.9, -1.0);
            assert_eq!(
                tr,
                Transition {
                    phase: Phase::Landing,
                    stop: None
                },
                "hop {hop}"
            );
            assert_eq!(d.pm.touchdowns(), hop + 1);
            assert_eq!(d.step(true, 1.0, 0.9, 0.0).phase, Phase::Stance);
        }
        assert_eq!(stops, [(2, RolloutStopReason::Apex)]);
        assert_eq!(d.pm.touchdowns(), 2);
        assert_eq!(
            d.phases(),
            [
                Phase::Stance,
                Phase::Flight,
                Phase::Apex,
                Phase::Descent,
                Phase::Landing,
                Phase::Stance,
                Phase::Flight,
                Phase::Apex,
                Phase::Descent,
                Phase::Landing,
                Phase::Stance,
                Phase::Flight,
                Phase::Apex,
            ]
        );
    }

    #[test]
    fn until_touchdown_the_apex_is_dated_and_the_touchdown_stops() {
        let mut d = Driver::new(1);
        d.pm = PhaseMachine::new(1.0, true, H, 1).until_touchdown();
        d.step(true, 1.0, 0.9, 0.1);
        let t_off = d.t + H;
        d.step(false, 1.0, 0.9, 1.0);
        // 1 m/s: the apex after 0.102 s, back at the takeoff height after 0.204 s (408 steps).
        let tr = d.fly(400, t_off, 0.9, 1.0);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Descent,
                stop: None
            }
        );
        let apex = d.pm.apex_time().expect("the apex is dated") - t_off;
        assert!((apex - 1.0 / 9.81).abs() < 2.0 * H, "apex after {apex} s");
        let tr = d.step(true, 1.0, 0.9, -1.0);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Landing,
                stop: Some(RolloutStopReason::Landing)
            }
        );
        assert_eq!(
            d.phases(),
            [
                Phase::Stance,
                Phase::Flight,
                Phase::Apex,
                Phase::Descent,
                Phase::Landing
            ]
        );
    }

    #[test]
    fn a_touchdown_before_any_apex_is_the_landing_that_stops() {
        // The measurement point keeps rising until the feet hit (e.g. the body pitching up):
        // no apex, so the first touchdown is the landing that ends a 1-landing rollout.
        let mut d = Driver::new(1);
        d.step(true, 1.0, 0.9, 0.1);
        d.step(false, 1.0, 0.9, 1.0);
        for k in 0..100 {
            let tr = d.step(false, 1.0 + 0.001 * k as f64, 0.9, 1.0 - 0.05 * k as f64);
            assert_eq!(tr.phase, Phase::Flight);
        }
        let tr = d.step(true, 1.2, 0.85, -4.0);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Landing,
                stop: Some(RolloutStopReason::Landing)
            }
        );
        assert!(d.pm.takeoff().is_some());
        assert_eq!(d.pm.apex_time(), None);
    }

    #[test]
    fn a_fall_stops_the_rollout_in_any_phase_unless_it_already_stopped() {
        let obs = |time, on_ground, fallen| Observation {
            time,
            measure_y: 1.0,
            com_y: 0.9,
            com_vx: 0.0,
            com_vy: -0.5,
            on_ground,
            fallen,
        };
        let mut pm = PhaseMachine::new(1.0, true, H, 1);
        assert_eq!(pm.update(&obs(H, true, false)).stop, None);
        let tr = pm.update(&obs(2.0 * H, true, true));
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Stance,
                stop: Some(RolloutStopReason::Fallen)
            }
        );
        // A landing that ends the rollout is reported as the landing even if the body also
        // touched the ground.
        let mut pm = PhaseMachine::new(1.0, true, H, 1);
        let up = Observation {
            com_vy: 1.0,
            ..obs(H, false, false)
        };
        pm.update(&up);
        for k in 2..60 {
            pm.update(&Observation {
                measure_y: 1.0 + k as f64 * 1e-3,
                time: k as f64 * H,
                ..up
            });
        }
        let tr = pm.update(&obs(60.0 * H, true, true));
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Landing,
                stop: Some(RolloutStopReason::Landing)
            }
        );
    }

    /// A machine fed NaN for the centre of mass's velocity wherever `reads_com_velocity` says
    /// it is not read goes through the same transitions, takeoff, apex and touchdowns as one
    /// fed the true velocity: stance with a scuff, three flights with hops between them.
    #[test]
    fn the_com_velocity_is_read_only_where_reads_com_velocity_says() {
        let (mut exact, mut lazy) = (
            PhaseMachine::new(1.0, true, H, 3),
            PhaseMachine::new(1.0, true, H, 3),
        );
        let t = std::cell::Cell::new(0.0);
        let mut feed = |on_ground: bool, measure_y: f64, com_y: f64, com_vy: f64| {
            t.set(t.get() + H);
            let t = t.get();
            let o = Observation {
                time: t,
                measure_y,
                com_y,
                com_vx: 0.3,
                com_vy,
                on_ground,
                fallen: false,
            };
            let hidden = if lazy.reads_com_velocity(on_ground) {
                o
            } else {
                Observation {
                    com_vx: f64::NAN,
                    com_vy: f64::NAN,
                    ..o
                }
            };
            let (a, b) = (exact.update(&o), lazy.update(&hidden));
            assert_eq!(a, b, "t = {t}");
            a
        };
        for _ in 0..20 {
            feed(true, 1.0, 0.9, -0.05);
        }
        // A scuff: 10 ms off the ground.
        for _ in 0..20 {
            feed(false, 1.01, 0.91, 0.1);
        }
        feed(true, 1.0, 0.9, -0.1);
        let mut stops = 0;
        for _hop in 0..3 {
            for _ in 0..40 {
                feed(true, 1.0, 0.9, 0.0);
            }
            // Ballistic flight from 0.9 m at 1 m/s, measure 0.1 m above the CoM.
            let t0 = t.get();
            loop {
                let dt = t.get() + H - t0;
                let y = 0.9 + dt - 4.905 * dt * dt;
                let on = y < 0.9;
                let tr = feed(on, y + 0.1, y.max(0.9), 1.0 - 9.81 * dt);
                if tr.stop.is_some() {
                    stops += 1;
                    break;
                }
                if on {
                    break;
                }
            }
        }
        assert_eq!(stops, 1, "the third flight's apex stops the rollout");
        assert_eq!(exact.touchdowns(), 2);
        assert_eq!(exact.takeoff(), lazy.takeoff());
        assert!(exact
            .takeoff()
            .is_some_and(|o| o.com_vy.is_finite() && o.com_vx == 0.3));
        assert_eq!(exact.apex_time(), lazy.apex_time());
    }
}
