//! Per-step observations => the jump's phase and when the rollout stops: the phase machine of
//! [`crate::rollout`], as a pure type (no simulator in it) so that it can be tested on
//! hand-made observation sequences.
//!
//! Phases: `stance` (the model touches the ground) -> `flight` (takeoff: nothing touches the
//! ground any more and the centre of mass moves up) -> `apex` (the step at which the centre of
//! mass's upward motion ends, at least [`MIN_FLIGHT_S`] after takeoff) -> `descent` ->
//! `landing` (touchdown: the model touches the ground again, the "second collision"; a
//! touchdown within [`MIN_FLIGHT_S`] of takeoff is a scuff and goes back to `stance`, the
//! takeoff forgotten) -> back to `stance` when several landings are allowed. Leaving the
//! ground with the centre of mass not moving up (a topple whose feet lift as it tips, a
//! collapse) is not a takeoff: it is `falling`, which goes back to `stance` if the model
//! touches the ground on a body allowed to (the feet), and is scored as a fall if the rollout
//! ends in it. A standing jump ([`PhaseMachine::standing`], the model's `standing`) keeps its
//! feet down until the takeoff: `falling` for [`MIN_FLIGHT_S`] before it stops the rollout as a
//! fall.
//!
//! "Touches the ground" means any body that started on it: the feet (the friction body) or,
//! for a model lying on the ground (the fish), any other body that started there. A fish that
//! lifts its tail while lying on its body has not taken off.
//!
//! The height H is the highest point of the measured point over the whole rollout, flight
//! included up to its touchdown: a rollout does not stop at the apex (a head that dips while
//! the body rotates and then rises again is measured the same at every time step).
//!
//! Stops: at the `landings`-th touchdown; when the model has fallen. No event depends on a
//! descent in the first [`MIN_FLIGHT_S`] of a flight.
//!
//! With SCONE's jump measure ([`JumpMeasure`], `--objective peak-com`, set by
//! [`PhaseMachine::with_jump_measure`]) the machine goes through the same phases, but the
//! measure decides when the rollout stops: at the apex of the flight, at a failed takeoff, or
//! when the centre of mass falls below a fraction of its start ([`JumpMeasure`] says how).

pub use crate::outcome::MeasureEnd;
use crate::outcome::RolloutStopReason;
use serde::{Deserialize, Serialize};

/// Shortest flight (s) that counts: feet touching down sooner is a scuff, not a landing, and
/// the takeoff is forgotten.
pub const MIN_FLIGHT_S: f64 = 0.02;

/// Phase of the jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// The model touches the ground.
    Stance,
    /// Airborne after a takeoff, the centre of mass rising.
    Flight,
    /// The step at which the centre of mass's upward motion ended.
    Apex,
    /// Airborne after the apex, descending.
    Descent,
    /// The step of a touchdown.
    Landing,
    /// Off the ground without a takeoff: the centre of mass was not moving up when the model
    /// left the ground (a topple, a collapse). Not a jump.
    Falling,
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
            Phase::Falling => "falling",
        }
    }

    /// Whether the model is in the air after a takeoff (flight, apex or descent).
    pub fn is_airborne_jump(self) -> bool {
        matches!(self, Phase::Flight | Phase::Apex | Phase::Descent)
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
    /// Does the model touch the ground: the feet (the friction body) or a body that started on
    /// it?
    pub on_ground: bool,
    /// Has a body that started clear of the ground touched it?
    pub fallen: bool,
}

/// The first takeoff that turned into a real flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Takeoff {
    /// Time of the step the model left the ground, s.
    pub time: f64,
    /// Centre-of-mass height then, m.
    pub com_y: f64,
    /// Centre-of-mass horizontal velocity then, m/s.
    pub com_vx: f64,
    /// Centre-of-mass vertical velocity then (positive: a takeoff needs it), m/s.
    pub com_vy: f64,
}

impl Takeoff {
    fn of(o: &Observation) -> Self {
        Takeoff {
            time: o.time,
            com_y: o.com_y,
            com_vx: o.com_vx,
            com_vy: o.com_vy,
        }
    }
}

/// The stage of SCONE's jump measure ([`JumpMeasure`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeasureStage {
    /// The first [`JumpMeasure::prepare_time`] s, and after it until the centre of mass moves
    /// up (or the feet leave the ground): the centre of mass may go down.
    Prepare,
    /// Pushing off: on the ground, the centre of mass moving up.
    Takeoff,
    /// Off the ground after the takeoff phase.
    Flight,
    /// The measure has ended the rollout (its [`JumpMeasure::end`] says why).
    Done,
}

/// SCONE's `JumpMeasure` of a high jump (no target body: the whole-body centre of mass), fed
/// one [`Observation`] per step through the [`PhaseMachine`] that owns it:
///
/// - the rollout stops when the centre of mass falls below `termination_height` (0.75) times
///   its initial height, or at the time limit (SCONE's `max_duration`, 2 s);
/// - `prepare`: the first `prepare_time` (0.2 s), where the centre of mass may go down; then,
///   as soon as it moves up (or nothing touches the ground), `takeoff`, the centre of mass
///   height at that moment kept;
/// - `takeoff`: off the ground, `flight`; a downward centre of mass on the ground ends the
///   rollout (a failed takeoff);
/// - `flight`: the rollout ends at the apex, when the centre of mass moves down (or the model
///   touches the ground again).
///
/// SCONE's score (maximised, in 100 x metres: centimetres) is `100 peak - 100 max(0, rise)`,
/// the peak centre-of-mass height over the rollout (from its initial height) less the rise of
/// the centre of mass above its start at the beginning of the takeoff phase (a penalty for
/// jumping before the preparation); a rollout that never left `prepare` scores the projected
/// `100 (y0 + (y_end - y0) / t_end)`. [`JumpMeasure::score`].
#[derive(Debug, Clone, PartialEq)]
pub struct JumpMeasure {
    /// Length of the preparation, s (SCONE's `prepare_time`, 0.2).
    pub prepare_time: f64,
    /// The fall detector's fraction of the initial centre-of-mass height (0.75).
    pub termination_height: f64,
    init_com_y: f64,
    stage: MeasureStage,
    end: Option<MeasureEnd>,
    peak_com_y: f64,
    /// Time and centre-of-mass height when the takeoff phase began.
    takeoff_begin: Option<(f64, f64)>,
    /// The last observation's time and centre-of-mass height.
    last: (f64, f64),
}

/// SCONE's standing-high-jump tutorial's `prepare_time`, s.
pub const SCONE_PREPARE_TIME_S: f64 = 0.2;
/// SCONE's standing-high-jump tutorial's `termination_height`.
pub const SCONE_TERMINATION_HEIGHT: f64 = 0.75;

impl JumpMeasure {
    /// The tutorial's measure (prepare 0.2 s, termination height 0.75) for a rollout whose
    /// centre of mass starts at `init_com_y` (m).
    pub fn scone(init_com_y: f64) -> Self {
        Self::new(init_com_y, SCONE_PREPARE_TIME_S, SCONE_TERMINATION_HEIGHT)
    }

    /// A measure with its own preparation time (s) and termination height.
    pub fn new(init_com_y: f64, prepare_time: f64, termination_height: f64) -> Self {
        Self {
            prepare_time,
            termination_height,
            init_com_y,
            stage: MeasureStage::Prepare,
            end: None,
            peak_com_y: init_com_y,
            takeoff_begin: None,
            last: (0.0, init_com_y),
        }
    }

    /// Advance by one observation; `Some` when the measure ends the rollout.
    pub fn update(&mut self, o: &Observation) -> Option<MeasureEnd> {
        if self.end.is_some() {
            return self.end;
        }
        self.last = (o.time, o.com_y);
        let end = if o.com_y < self.termination_height * self.init_com_y {
            Some(MeasureEnd::ComFell)
        } else {
            self.peak_com_y = self.peak_com_y.max(o.com_y);
            match self.stage {
                MeasureStage::Prepare => {
                    if o.time >= self.prepare_time && (o.com_vy > 0.0 || !o.on_ground) {
                        self.stage = MeasureStage::Takeoff;
                        self.takeoff_begin = Some((o.time, o.com_y));
                    }
                    None
                }
                MeasureStage::Takeoff if !o.on_ground => {
                    self.stage = MeasureStage::Flight;
                    None
                }
                MeasureStage::Takeoff => (o.com_vy < 0.0).then_some(MeasureEnd::FailedTakeoff),
                MeasureStage::Flight => (o.com_vy < 0.0 || o.on_ground).then_some(MeasureEnd::Apex),
                MeasureStage::Done => None,
            }
        };
        if end.is_some() {
            self.end = end;
        }
        end
    }

    /// The stage reached (the one the measure ended in, if it has ended: see
    /// [`JumpMeasure::left_prepare`]).
    pub fn stage(&self) -> MeasureStage {
        if self.end.is_some() {
            MeasureStage::Done
        } else {
            self.stage
        }
    }

    /// Whether the takeoff phase was reached.
    pub fn left_prepare(&self) -> bool {
        self.takeoff_begin.is_some()
    }

    /// Why the measure ended the rollout, if it has.
    pub fn end(&self) -> Option<MeasureEnd> {
        self.end
    }

    /// The highest centre of mass seen (from the initial height on), m.
    pub fn peak_com_y(&self) -> f64 {
        self.peak_com_y
    }

    /// When the takeoff phase began and the centre-of-mass height then, (s, m).
    pub fn takeoff_begin(&self) -> Option<(f64, f64)> {
        self.takeoff_begin
    }

    /// The centre of mass's rise above its start when the takeoff phase began (0 if it was
    /// lower), m: SCONE's early-jump penalty / 100.
    pub fn early_rise_m(&self) -> f64 {
        self.takeoff_begin
            .map_or(0.0, |(_, y)| (y - self.init_com_y).max(0.0))
    }

    /// SCONE's score (maximised), 100 x m: `100 (peak - early rise)` once the takeoff phase
    /// was reached, else the projected `100 (y0 + (y_end - y0) / t_end)` of the last
    /// observation (a rollout of zero length: `100 y0`).
    pub fn score(&self) -> f64 {
        if self.left_prepare() {
            100.0 * self.peak_com_y - 100.0 * self.early_rise_m()
        } else {
            let (t, y) = self.last;
            if t > 0.0 {
                100.0 * (self.init_com_y + (y - self.init_com_y) / t)
            } else {
                100.0 * self.init_com_y
            }
        }
    }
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
///
/// ```
/// use jump_opt::phase::{Observation, PhaseMachine, Phase};
/// let mut pm = PhaseMachine::new(true, 0.001, 1);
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
///         // 2 m/s: the centre of mass stops rising after 2 / g = 0.204 s.
///         assert!((pm.apex_time().unwrap() - 2.0 / 9.81).abs() < 0.002);
///         break;
///     }
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseMachine {
    landings: u32,
    timestep: f64,
    phase: Phase,
    /// Takeoff candidate, committed as [`Takeoff`] once the flight is real.
    pending: Option<Takeoff>,
    was_on_ground: bool,
    touchdowns: u32,
    takeoff: Option<Takeoff>,
    apex_time: Option<f64>,
    /// SCONE's jump measure, which then decides the stops.
    measure: Option<JumpMeasure>,
    /// A standing jump ([`PhaseMachine::standing`]): falling before the takeoff stops it.
    standing: bool,
    /// When the current `falling` phase began.
    falling_since: Option<f64>,
}

impl PhaseMachine {
    /// A machine in `stance` at the initial state: whether the model touches the ground, the
    /// simulator's time step (the apex is dated one step before it is seen) and the number of
    /// touchdowns allowed (at least 1).
    pub fn new(on_ground: bool, timestep: f64, landings: u32) -> Self {
        Self {
            landings,
            timestep,
            phase: Phase::Stance,
            pending: None,
            was_on_ground: on_ground,
            touchdowns: 0,
            takeoff: None,
            apex_time: None,
            measure: None,
            standing: false,
            falling_since: None,
        }
    }

    /// The same machine for a standing jump (the model's `standing`): off the ground without a
    /// takeoff for [`MIN_FLIGHT_S`] or longer, before the first takeoff, is a fall, which
    /// stops the rollout (`Fallen`). The feet must stay down until they push off.
    ///
    /// ```
    /// use jump_opt::phase::{Observation, PhaseMachine};
    /// use jump_opt::outcome::RolloutStopReason;
    /// let mut pm = PhaseMachine::new(true, 0.001, 1).standing();
    /// let mut o = Observation {
    ///     time: 0.0, measure_y: 1.8, com_y: 1.0, com_vx: 0.0, com_vy: -0.5, on_ground: true, fallen: false,
    /// };
    /// pm.update(&o);
    /// o.on_ground = false; // the feet pulled up while the body sinks
    /// let mut stop = None;
    /// for k in 1..=30 {
    ///     o.time = k as f64 * 0.001;
    ///     stop = stop.or(pm.update(&o).stop);
    /// }
    /// assert_eq!(stop, Some(RolloutStopReason::Fallen));
    /// ```
    pub fn standing(mut self) -> Self {
        self.standing = true;
        self
    }

    /// The same machine with SCONE's jump measure, which then decides when the rollout stops
    /// (the apex, a failed takeoff, the centre of mass's fall); the phases go on as before,
    /// and neither a touchdown nor a body on the ground stops the rollout by itself.
    pub fn with_jump_measure(mut self, measure: JumpMeasure) -> Self {
        self.measure = Some(measure);
        self
    }

    /// SCONE's jump measure, if the machine has one.
    pub fn jump_measure(&self) -> Option<&JumpMeasure> {
        self.measure.as_ref()
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The first real takeoff, once there is one.
    pub fn takeoff(&self) -> Option<Takeoff> {
        self.takeoff
    }

    /// Time of the first apex (the last step the centre of mass rose), s.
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
    /// let pm = PhaseMachine::new(true, 0.001, 1);
    /// assert!(!pm.reads_com_velocity(true));
    /// assert!(pm.reads_com_velocity(false));
    /// ```
    pub fn reads_com_velocity(&self, on_ground: bool) -> bool {
        self.measure.is_some()
            || !on_ground
            || !matches!(self.phase, Phase::Stance | Phase::Landing | Phase::Falling)
    }

    /// Advance by one step.
    pub fn update(&mut self, o: &Observation) -> Transition {
        let on = o.on_ground;
        let mut stop = None;
        self.phase = match self.phase {
            Phase::Stance | Phase::Landing | Phase::Falling => {
                if on {
                    Phase::Stance
                } else if self.phase == Phase::Falling {
                    Phase::Falling
                } else if o.com_vy > 0.0 {
                    self.pending = Some(Takeoff::of(o));
                    Phase::Flight
                } else {
                    Phase::Falling
                }
            }
            Phase::Flight | Phase::Apex | Phase::Descent => {
                let off = self.pending.unwrap_or_else(|| Takeoff::of(o));
                let flown = o.time - off.time;
                let real = flown >= MIN_FLIGHT_S;
                let touchdown = on && !self.was_on_ground;
                if touchdown && !real {
                    // A scuff, not a flight: back to stance, the takeoff does not count.
                    self.pending = None;
                    Phase::Stance
                } else {
                    if real {
                        self.takeoff.get_or_insert(off);
                    }
                    if touchdown {
                        self.touchdowns += 1;
                        Phase::Landing
                    } else if self.phase == Phase::Flight && real && o.com_vy <= 0.0 {
                        self.apex_time.get_or_insert(o.time - self.timestep);
                        Phase::Apex
                    } else if self.phase == Phase::Flight {
                        Phase::Flight
                    } else {
                        Phase::Descent
                    }
                }
            }
        };
        self.falling_since = match self.phase {
            Phase::Falling => self.falling_since.or(Some(o.time)),
            _ => None,
        };
        if let Some(m) = self.measure.as_mut() {
            stop = m.update(o).map(RolloutStopReason::Measure);
        } else {
            let dropped = self.falling_since.is_some_and(|t0| o.time - t0 >= MIN_FLIGHT_S);
            if self.standing && self.takeoff.is_none() && dropped {
                stop = Some(RolloutStopReason::Fallen);
            }
            if self.phase == Phase::Landing && self.touchdowns >= self.landings {
                stop = Some(RolloutStopReason::Landing);
            }
            if stop.is_none() && o.fallen {
                stop = Some(RolloutStopReason::Fallen);
            }
        }
        self.was_on_ground = on;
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
                pm: PhaseMachine::new(true, H, landings),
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

        /// Ballistic flight after a takeoff at `t_off` from `y0` at `vy0` (the measurement
        /// point 0.1 m above the CoM) until the CoM is back at `y0` (the touchdown, on the
        /// ground) or `n` steps; stops early at a transition that ends the rollout, which it
        /// returns (else the last one).
        fn fly(&mut self, n: usize, t_off: f64, y0: f64, vy0: f64) -> Transition {
            let mut last = None;
            for _ in 0..n {
                let t = self.t + H - t_off;
                let y = y0 + vy0 * t - 4.905 * t * t;
                let on = y < y0;
                let tr = self.step(on, y.max(y0) + 0.1, y.max(y0), vy0 - 9.81 * t);
                last = Some(tr);
                if tr.stop.is_some() || on {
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
    fn a_scuff_within_20_ms_is_forgotten_and_the_real_flight_runs_to_its_touchdown() {
        let mut d = Driver::new(1);
        for _ in 0..10 {
            assert_eq!(d.step(true, 1.0, 0.9, -0.1).phase, Phase::Stance);
        }
        // Off the ground rising, back down 15 ms later: a scuff.
        let t_scuff = d.t + H;
        assert_eq!(d.step(false, 1.0, 0.9, 0.2).phase, Phase::Flight);
        for _ in 0..29 {
            assert_eq!(d.step(false, 1.0, 0.9, 0.1).phase, Phase::Flight);
        }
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
        // The real takeoff: committed once it has flown 20 ms; the apex does not end the
        // rollout, the touchdown does.
        for _ in 0..20 {
            d.step(true, 1.0, 0.9, 0.5);
        }
        let t_off = d.t + H;
        d.step(false, 1.01, 0.91, 2.0);
        for _ in 0..30 {
            d.step(false, 1.02, 0.92, 1.9);
        }
        assert_eq!(d.pm.takeoff(), None, "not before it has flown 20 ms");
        let tr = d.fly(2000, t_off, 0.91, 2.0);
        let off = d.pm.takeoff().expect("a 20 ms flight is a takeoff");
        assert_eq!((off.time, off.com_y, off.com_vy), (t_off, 0.91, 2.0));
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Landing,
                stop: Some(RolloutStopReason::Landing)
            }
        );
        // 2 m/s: the apex after 2 / g = 0.204 s of flight, the touchdown after 0.408 s.
        let apex = d.pm.apex_time().unwrap() - t_off;
        assert!(
            (apex - 2.0 / 9.81).abs() < 2.0 * H,
            "apex after {apex} s of flight"
        );
        assert!((d.t - t_off - 4.0 / 9.81).abs() < 2.0 * H);
        assert_eq!(
            d.phases(),
            [
                Phase::Stance,
                Phase::Flight,
                Phase::Stance,
                Phase::Flight,
                Phase::Apex,
                Phase::Descent,
                Phase::Landing
            ]
        );
    }

    /// A standing jump (the model's `standing`): feet pulled off the ground while the body
    /// sinks, before any takeoff, stop the rollout as a fall once they have been off for
    /// MIN_FLIGHT_S; a shorter lift-off (a scuff) goes back to stance; after a real takeoff
    /// (several landings allowed) falling is judged as without the rule; and without it the
    /// same drop goes on.
    #[test]
    fn a_standing_jump_that_lifts_its_feet_while_sinking_is_a_fall() {
        let drop = |standing: bool, steps: usize| {
            let mut d = Driver::new(1);
            if standing {
                d.pm = d.pm.standing();
            }
            d.step(true, 1.0, 0.9, -0.5);
            let mut stop = None;
            for k in 0..steps {
                let tr = d.step(false, 1.0 - 1e-3 * k as f64, 0.9 - 1e-3 * k as f64, -1.0);
                if let Some(why) = tr.stop {
                    stop = Some((k, why));
                    break;
                }
            }
            (d, stop)
        };
        // Off for MIN_FLIGHT_S = 40 steps of H: the 41st off-ground step (k = 40) stops it.
        let (_, stop) = drop(true, 200);
        assert_eq!(stop, Some((40, RolloutStopReason::Fallen)));
        let (_, stop) = drop(false, 200);
        assert_eq!(stop, None);
        // A scuff: 20 steps off, then the feet are down again: stance, no stop, and the rule
        // starts afresh at the next lift-off.
        let (mut d, stop) = drop(true, 20);
        assert_eq!(stop, None);
        assert_eq!(d.step(true, 0.98, 0.88, -0.5).phase, Phase::Stance);
        for k in 0..40 {
            assert_eq!(d.step(false, 0.9, 0.8, -0.5).stop, None, "step {k}");
        }
        assert_eq!(
            d.step(false, 0.9, 0.8, -0.5).stop,
            Some(RolloutStopReason::Fallen)
        );
        // After a real takeoff and its landing (3 landings allowed), a lift-off while sinking
        // is falling as without the rule.
        let mut d = Driver::new(3);
        d.pm = d.pm.standing();
        d.step(true, 1.0, 0.9, 0.0);
        let t_off = d.t;
        let landed = d.fly(1000, t_off, 0.9, 1.5);
        assert_eq!(landed.phase, Phase::Landing);
        for k in 0..100 {
            assert_eq!(d.step(false, 0.95, 0.85, -0.5).stop, None, "step {k}");
        }
        assert_eq!(d.pm.phase(), Phase::Falling);
    }

    /// The README's hopper, toppling: its foot lifts as it tips, the centre of mass moving
    /// down. That is no takeoff and no apex: the machine is `falling`, and the rollout goes on
    /// (to the fall, or back to stance if the feet come down first).
    #[test]
    fn leaving_the_ground_with_the_com_moving_down_is_falling_not_a_takeoff() {
        let mut d = Driver::new(1);
        d.step(true, 1.0, 0.9, -0.5);
        for k in 0..200 {
            let tr = d.step(false, 1.0 - 1e-3 * k as f64, 0.9 - 1e-3 * k as f64, -1.13);
            assert_eq!(
                tr,
                Transition {
                    phase: Phase::Falling,
                    stop: None
                },
                "step {k}"
            );
        }
        assert_eq!((d.pm.takeoff(), d.pm.apex_time()), (None, None));
        // The feet come down again: stance, no landing counted.
        assert_eq!(d.step(true, 0.8, 0.7, -1.2).phase, Phase::Stance);
        assert_eq!(d.pm.touchdowns(), 0);
        // Falling, then a body that may not touch the ground does: the fall stops it.
        d.step(false, 0.8, 0.7, -1.0);
        let tr = d.pm.update(&Observation {
            time: d.t + H,
            measure_y: 0.5,
            com_y: 0.4,
            com_vx: 0.0,
            com_vy: -2.0,
            on_ground: true,
            fallen: true,
        });
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Stance,
                stop: Some(RolloutStopReason::Fallen)
            }
        );
    }

    #[test]
    fn a_slow_takeoff_has_its_apex_20_ms_after_it() {
        // The feet leave with the CoM barely rising: a flight, whose apex waits 20 ms.
        let mut d = Driver::new(1);
        d.step(true, 1.0, 0.9, 0.0);
        let t_off = d.t + H;
        let mut apex_step = None;
        for _ in 0..100 {
            let t = d.t + H - t_off;
            let y = 0.9 + 0.01 * t - 4.905 * t * t;
            let tr = d.step(false, y + 0.1, y, 0.01 - 9.81 * t);
            assert_eq!(tr.stop, None);
            if tr.phase == Phase::Apex {
                apex_step = Some(d.t);
            }
        }
        let t_apex = apex_step.expect("an apex");
        assert!(
            (t_apex - t_off - MIN_FLIGHT_S).abs() < 1.5 * H,
            "apex {} s after takeoff",
            t_apex - t_off
        );
        assert_eq!(d.pm.takeoff().map(|o| o.com_vy), Some(0.01));
    }

    #[test]
    fn the_apex_is_where_the_com_stops_rising_whatever_the_measured_point_does() {
        let mut d = Driver::new(1);
        d.step(true, 1.0, 0.9, 0.5);
        let t_off = d.t + H;
        d.step(false, 1.0, 0.9, 1.5);
        for _ in 0..50 {
            d.step(false, 1.0, 0.95, 1.4);
        }
        // The measured corner drops (the trunk pitches forward) while the CoM rises: flight.
        for k in 0..40 {
            let tr = d.step(false, 0.9 - 0.001 * k as f64, 1.0 + 0.001 * k as f64, 0.5);
            assert_eq!(tr.phase, Phase::Flight);
        }
        // The CoM stops rising while the point still rises: the apex, dated the step before;
        // the rollout goes on.
        let tr = d.step(false, 0.95, 1.04, -0.01);
        assert_eq!(
            tr,
            Transition {
                phase: Phase::Apex,
                stop: None
            }
        );
        assert_eq!(d.pm.apex_time(), Some(d.t - H));
        assert_eq!(d.step(false, 0.97, 1.03, -0.02).phase, Phase::Descent);
        let tr = d.step(true, 0.5, 0.9, -1.5);
        assert_eq!(tr.stop, Some(RolloutStopReason::Landing));
        assert!(d.pm.takeoff().is_some_and(|o| o.time == t_off));
    }

    #[test]
    fn several_landings_hop_until_the_last_touchdown() {
        // landings = 3: two hops land and go on; the third touchdown ends it.
        let mut d = Driver::new(3);
        let mut stops = Vec::new();
        for hop in 0..3 {
            d.step(true, 1.0, 0.9, 0.1);
            let t_off = d.t + H;
            d.step(false, 1.0, 0.9, 1.0);
            // 1 m/s: back at the takeoff height after 2 / g = 0.204 s (408 steps).
            let tr = d.fly(1000, t_off, 0.9, 1.0);
            assert_eq!(tr.phase, Phase::Landing, "hop {hop}");
            assert_eq!(d.pm.touchdowns(), hop + 1);
            if let Some(s) = tr.stop {
                stops.push((hop, s));
                break;
            }
            assert_eq!(d.step(true, 1.0, 0.9, 0.0).phase, Phase::Stance);
        }
        assert_eq!(stops, [(2, RolloutStopReason::Landing)]);
        let hop = [
            Phase::Stance,
            Phase::Flight,
            Phase::Apex,
            Phase::Descent,
            Phase::Landing,
        ];
        let mut expected = Vec::new();
        for _ in 0..3 {
            expected.extend(hop);
        }
        expected.dedup();
        assert_eq!(d.phases(), expected);
    }

    #[test]
    fn a_touchdown_before_any_apex_is_the_landing_that_stops() {
        // The CoM still rises when the feet hit (a takeoff onto a step): no apex, and the
        // first touchdown is the landing that ends a 1-landing rollout.
        let mut d = Driver::new(1);
        d.step(true, 1.0, 0.9, 0.1);
        d.step(false, 1.0, 0.9, 1.0);
        for k in 0..100 {
            let tr = d.step(false, 1.0 + 0.001 * k as f64, 0.9, 1.0 - 0.005 * k as f64);
            assert_eq!(tr.phase, Phase::Flight);
        }
        let tr = d.step(true, 1.2, 0.95, 0.2);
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
        let mut pm = PhaseMachine::new(true, H, 1);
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
        // touched the ground (the rollout judges that case from the last state).
        let mut pm = PhaseMachine::new(true, H, 1);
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

    /// A constructed centre-of-mass trajectory at 1 ms: `y(t)` with its velocity, on the
    /// ground while `on(t)`, fed to a machine with SCONE's measure until it stops (or 2 s).
    fn measured(
        y: impl Fn(f64) -> (f64, f64),
        on: impl Fn(f64) -> bool,
    ) -> (PhaseMachine, Option<RolloutStopReason>, f64) {
        let mut pm = PhaseMachine::new(true, 0.001, 1).with_jump_measure(JumpMeasure::scone(y(0.0).0));
        for k in 1..=2000 {
            let t = k as f64 * 0.001;
            let (com_y, com_vy) = y(t);
            let tr = pm.update(&Observation {
                time: t,
                measure_y: com_y,
                com_y,
                com_vx: 0.0,
                com_vy,
                on_ground: on(t),
                fallen: false,
            });
            if tr.stop.is_some() {
                return (pm, tr.stop, t);
            }
        }
        (pm, None, 2.0)
    }

    /// A countermovement jump: down 0.1 m by 0.3 s, up on the ground to 0.5 s, then a
    /// ballistic flight from 0.95 m at 2 m/s: the takeoff phase begins at 0.301 s (the first
    /// step the CoM moves up after the 0.2 s preparation), below the start (no penalty), the
    /// flight at 0.501 s, and the measure stops at the apex with SCONE's score 100 x the peak.
    #[test]
    fn scone_measure_a_countermovement_jump_stops_at_the_apex() {
        let y = |t: f64| {
            if t <= 0.3 {
                (1.0 - 0.1 * (t / 0.3), -1.0 / 3.0)
            } else if t <= 0.5 {
                (0.9 + 0.25 * (t - 0.3), 0.25)
            } else {
                let f = t - 0.5;
                (0.95 + 2.0 * f - 4.903325 * f * f, 2.0 - 9.80665 * f)
            }
        };
        let (pm, stop, t) = measured(y, |t| t <= 0.5);
        assert_eq!(stop, Some(RolloutStopReason::Measure(MeasureEnd::Apex)));
        let m = pm.jump_measure().unwrap();
        assert_eq!(m.takeoff_begin().map(|(t, _)| (t * 1e3).round()), Some(301.0));
        assert_eq!(m.early_rise_m(), 0.0);
        // Apex after 2 / g = 0.204 s: the first step with vy < 0.
        assert!((t - 0.5 - 2.0 / 9.80665).abs() < 1.5e-3, "stopped at {t}");
        let peak = 0.95 + 2.0 * 2.0 / 9.80665 - 4.903325 * (2.0 / 9.80665f64).powi(2);
        assert!((m.peak_com_y() - peak).abs() < 1e-5, "{}", m.peak_com_y());
        assert!((m.score() - 100.0 * m.peak_com_y()).abs() < 1e-12);
        // The phases went on beneath: a takeoff at 0.501 s.
        assert!(pm.takeoff().is_some_and(|o| (o.time - 0.501).abs() < 1e-9));
    }

    /// Rising from t = 0: the takeoff phase begins at 0.2 s with the CoM 0.02 m above its
    /// start, which the score takes off; then the CoM moves down on the ground: a failed
    /// takeoff ends it there.
    #[test]
    fn scone_measure_penalises_an_early_rise_and_ends_a_failed_takeoff() {
        let y = |t: f64| {
            if t <= 0.4 {
                (1.0 + 0.1 * t, 0.1)
            } else {
                (1.04 - 0.1 * (t - 0.4), -0.1)
            }
        };
        let (pm, stop, t) = measured(y, |_| true);
        assert_eq!(stop, Some(RolloutStopReason::Measure(MeasureEnd::FailedTakeoff)));
        assert!((t - 0.401).abs() < 1e-9);
        let m = pm.jump_measure().unwrap();
        assert!((m.early_rise_m() - 0.02).abs() < 1e-9);
        assert!((m.peak_com_y() - 1.04).abs() < 1e-9);
        assert!((m.score() - 100.0 * (1.04 - 0.02)).abs() < 1e-9);
    }

    /// A collapse: the CoM sinks and never moves up; below 0.75 of its start the measure
    /// stops (not a fall of a body onto the ground: none is reported), and the score is
    /// SCONE's projection `100 (y0 + (y - y0) / t)`.
    #[test]
    fn scone_measure_projects_a_run_that_never_leaves_the_preparation() {
        let y = |t: f64| (1.0 - 0.5 * t, -0.5);
        let (pm, stop, t) = measured(y, |_| true);
        assert_eq!(stop, Some(RolloutStopReason::Measure(MeasureEnd::ComFell)));
        // 1 - 0.5 t < 0.75 first at t = 0.501 s.
        assert!((t - 0.501).abs() < 1e-9, "{t}");
        let m = pm.jump_measure().unwrap();
        assert!(!m.left_prepare());
        assert_eq!(m.peak_com_y(), 1.0);
        let expected = 100.0 * (1.0 + (y(t).0 - 1.0) / t);
        assert!((m.score() - expected).abs() < 1e-9, "{} vs {expected}", m.score());
        // Standing still to the time limit: no stop, projected 100 y0.
        let (pm, stop, _) = measured(|_| (1.0, 0.0), |_| true);
        assert_eq!(stop, None);
        assert_eq!(pm.jump_measure().unwrap().score(), 100.0);
        // A touchdown or a body on the ground does not stop a measured rollout.
        let mut pm = PhaseMachine::new(true, 0.001, 1).with_jump_measure(JumpMeasure::scone(1.0));
        let tr = pm.update(&Observation {
            time: 0.001,
            measure_y: 1.0,
            com_y: 1.0,
            com_vx: 0.0,
            com_vy: 0.0,
            on_ground: true,
            fallen: true,
        });
        assert_eq!(tr.stop, None);
        assert!(pm.reads_com_velocity(true));
    }

    /// A machine fed NaN for the centre of mass's velocity wherever `reads_com_velocity` says
    /// it is not read goes through the same transitions, takeoff, apex and touchdowns as one
    /// fed the true velocity: stance with a scuff, a topple's lift-off, three flights with
    /// hops between them.
    #[test]
    fn the_com_velocity_is_read_only_where_reads_com_velocity_says() {
        let (mut exact, mut lazy) = (PhaseMachine::new(true, H, 3), PhaseMachine::new(true, H, 3));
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
        // A lift-off while sinking: falling, then back on the ground.
        for _ in 0..20 {
            feed(false, 0.99, 0.89, -0.2);
        }
        feed(true, 0.98, 0.88, -0.2);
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
        assert_eq!(stops, 1, "the third touchdown stops the rollout");
        assert_eq!(exact.touchdowns(), 3);
        assert_eq!(exact.takeoff(), lazy.takeoff());
        assert!(exact
            .takeoff()
            .is_some_and(|o| o.com_vy.is_finite() && o.com_vx == 0.3));
        assert_eq!(exact.apex_time(), lazy.apex_time());
    }
}
