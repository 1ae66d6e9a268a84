//! One rollout => the jump driving the simulator from a snapshot of the initial state under
//! spline excitations, through the phase machine of [`crate::phase`], and the named score
//! components: the height of the measurement point ([`Objective::Height`]) or the standing long
//! jump's distance of [`crate::distance`] ([`Objective::Distance`]).

use crate::controls::{ControlKind, MuscleControls};
use crate::distance::{self, FootPoints, Landing};
pub use crate::outcome::{stop_reason, FailureKind, RolloutStopReason};
use crate::phase::{JumpMeasure, Observation, PhaseMachine};
use crate::spline::ControlsError;
use crate::symmetry::{KnotSharing, SharingError};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};
use strand_sim::{observe, step, Model, State, Workspace};
use thiserror::Error;

/// Largest tension (N) a strand segment may carry, as a multiple of its muscle's `max_force`:
/// 20. A Hill muscle's active force peaks at `fv_max` (about 1.4-1.8) times `max_force` when
/// lengthening, and its passive force at `fp_max` (1.3 by default) at `fl_max`; a tendon at
/// twice its peak strain carries a few times `max_force`. Twenty times is beyond any of these
/// together: a tension above it is a strand or sliding node routed through nonsense, and the
/// rollout is a failed evaluation (`unphysical`), not a jump.
pub const MAX_TENSION_MULTIPLE: f64 = 20.0;

/// Largest speed (m/s) of a body's centre of mass: 50. Sprinters reach about 12 m/s and the
/// fastest limb segments of a throw about 30 m/s; a body faster than 50 m/s has been flung by
/// an unphysical force, and the rollout is a failed evaluation (`unphysical`).
pub const MAX_BODY_SPEED_M_S: f64 = 50.0;

pub use crate::phase::{Phase, MIN_FLIGHT_S};

/// What a jump is scored by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// H, the highest point of the measurement point over the rollout, a flight's included up
    /// to its touchdown (the default).
    #[default]
    Height,
    /// D, the standing long jump's distance ([`crate::distance`]): from the foremost foot point
    /// at t = 0 to the rearmost foot point at touchdown, less the fall backwards; the rollout
    /// stops at the touchdown.
    Distance,
    /// SCONE's `JumpMeasure` of a high jump ([`crate::phase::JumpMeasure`]): the peak height
    /// of the whole-body centre of mass less its rise above the start when the takeoff phase
    /// began (after a 0.2 s preparation); the rollout stops at the apex, at a failed takeoff,
    /// when the centre of mass falls below 0.75 of its start, or at `t_max` (2 s). The
    /// objective (minimised) is `-w1 (peak - rise) + w2 mean(a)`, so with `w1 = 1` and
    /// `w2 = 0` (the defaults of `--objective peak-com`) it is minus SCONE's score / 100 (SCONE
    /// maximises `100 (peak - rise)`, in cm).
    #[serde(rename = "peak-com")]
    PeakCom,
}

impl Objective {
    /// Every objective, in the order of `--objective`'s help.
    pub const ALL: [Objective; 3] = [Objective::Height, Objective::Distance, Objective::PeakCom];

    /// Its name: `"height"`, `"distance"` or `"peak-com"` (as in run.json and `--objective`).
    ///
    /// ```
    /// use jump_opt::rollout::Objective;
    /// assert_eq!(Objective::default().name(), "height");
    /// assert_eq!(Objective::Distance.name(), "distance");
    /// assert_eq!(Objective::PeakCom.name(), "peak-com");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Objective::Height => "height",
            Objective::Distance => "distance",
            Objective::PeakCom => "peak-com",
        }
    }
}

/// The initial state of a rollout (`--initial-state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InitialState {
    /// The model file's pose, velocities and initial activations (the default).
    #[default]
    Model,
    /// SCONE's: the model's default pose at rest on the ground, every activation set to its
    /// muscle's excitation at t = 0 and the compliant fibres equilibrated there (SCONE sets
    /// 0.05, equilibrates, then the control at t = 0 and equilibrates again: the same state).
    /// The pose is the model file's: an imported OpenSim model's coordinate defaults, placed on
    /// the ground (SCONE lifts its model until its compliant contact carries 0.2 body weight;
    /// the ground here is rigid and carries any load at zero penetration: docs/VALIDATION.md).
    Scone,
}

impl InitialState {
    /// Whether this is the default ([`InitialState::Model`]): run.json leaves it out then.
    pub fn is_model(&self) -> bool {
        *self == InitialState::Model
    }

    /// Its name (`"model"`, `"scone"`).
    pub fn name(self) -> &'static str {
        match self {
            InitialState::Model => "model",
            InitialState::Scone => "scone",
        }
    }
}

/// Jump task settings, all with documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JumpSettings {
    /// Name of the measurement point whose height is maximised. Default: the model's first.
    pub measure: Option<String>,
    /// What the jump is scored by: the height (default) or the distance.
    pub objective: Objective,
    /// Spline knots per muscle, uniformly spaced over `[0, duration]`. Default 6.
    pub knots: usize,
    /// Time span of the control splines, s. After it the excitation holds its last value.
    /// Default 0.8 s.
    pub duration: f64,
    /// Hard time limit of a rollout, s. Default 1.5 s.
    pub t_max: f64,
    /// Weight w1 of the height H (m) in the objective `-w1 H + w2 mean(a)` (with
    /// [`Objective::Distance`], of the scored distance: `-w1 (D - fall back) + w2 mean(a)`).
    /// Default 1.
    pub w_height: f64,
    /// Weight w2 of the mean activation. Default 0.05.
    pub w_activation: f64,
    /// Touchdowns that end the rollout. 1 (default): stop at the touchdown of the first flight
    /// (the "second collision"), so that H is the highest point of the whole flight. N > 1:
    /// keep going through N - 1 landings (the ostrich's small hops) and stop at the N-th
    /// touchdown (see [`crate::phase`]). With [`Objective::Distance`] the distance is measured
    /// at that touchdown.
    pub landings: u32,
    /// Added to the objective when the model falls (a body that started off the ground touches
    /// it), in metres of height (of distance with [`Objective::Distance`]). Default 1. With
    /// [`Objective::Distance`] a fall also scores no distance ahead of where the heel stood at
    /// t = 0 (only a distance behind it counts), so no fall outscores standing still.
    pub fall_penalty: f64,
    /// Objective of a failed rollout (diverged, solver failure). Default 10.
    pub failure_penalty: f64,
    /// Share every knot between the muscles `NAME_r` and `NAME_l` of a two-legged model
    /// ([`crate::symmetry`], `--symmetric`): the search holds one knot vector per pair (and one
    /// per muscle without a partner), and both muscles of a pair get the same excitation.
    /// Default false (left out of run.json when false).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub symmetric: bool,
    /// The kind of excitation controls: natural splines of [`JumpSettings::knots`] knots (the
    /// default, left out of run.json), or SCONE's piecewise-constant levels
    /// ([`crate::controls`], `--controls piecewise-constant:2`).
    #[serde(skip_serializing_if = "ControlKind::is_spline")]
    pub controls: ControlKind,
    /// The initial state: the model file's (default, left out of run.json) or SCONE's
    /// ([`InitialState::Scone`], `--initial-state scone`).
    #[serde(skip_serializing_if = "InitialState::is_model")]
    pub initial_state: InitialState,
}

impl JumpSettings {
    /// Parameters per muscle (per shared pair with [`JumpSettings::symmetric`]): the knots, or
    /// the levels and intervals of piecewise-constant controls.
    pub fn params_per_muscle(&self) -> usize {
        self.controls.params_per_muscle(self.knots)
    }
}

impl Default for JumpSettings {
    fn default() -> Self {
        Self {
            measure: None,
            objective: Objective::Height,
            knots: 6,
            duration: 0.8,
            t_max: 1.5,
            w_height: 1.0,
            w_activation: 0.05,
            landings: 1,
            fall_penalty: 1.0,
            failure_penalty: 10.0,
            symmetric: false,
            controls: ControlKind::Spline,
            initial_state: InitialState::Model,
        }
    }
}

/// Score components of one rollout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutReport {
    /// Objective (minimised): `-w1 H + w2 mean(a)` plus penalties.
    pub objective: f64,
    /// H: highest y of the measurement point over the whole rollout (a flight's included, up
    /// to its touchdown), m.
    pub height_m: f64,
    /// Mean activation over steps and muscles.
    pub activation_cost: f64,
    /// Whether the model took off: left the ground with its centre of mass moving up and
    /// stayed off it for at least [`MIN_FLIGHT_S`]. Without a takeoff there was no jump,
    /// whatever H says (H of a model that never left the ground is its highest reach).
    #[serde(default)]
    pub took_off: bool,
    /// Flight height: the centre of mass's highest point in the first flight minus its height
    /// at takeoff, m (what a force plate's flight time measures); `None` without a takeoff.
    #[serde(default)]
    pub flight_height_m: Option<f64>,
    /// First takeoff (the model off the ground, CoM rising), s.
    pub takeoff_time_s: Option<f64>,
    /// Time of the first flight's apex (the last step its centre of mass rose), s.
    pub apex_time_s: Option<f64>,
    /// Highest CoM height minus the initial CoM height, m.
    pub com_rise_m: f64,
    /// CoM height at takeoff, m.
    pub takeoff_com_y_m: Option<f64>,
    /// CoM vertical velocity at takeoff, m/s.
    pub takeoff_com_vy_m_s: Option<f64>,
    /// CoM horizontal velocity at takeoff, m/s.
    pub takeoff_com_vx_m_s: Option<f64>,
    /// With [`Objective::Distance`] (and a rollout that did not fail): D, the rearmost foot
    /// point's x where the feet land minus the foremost foot point's x at t = 0, m (after a
    /// fall: the rearmost point on the ground; at the time limit in the air: the projected
    /// landing, [`distance::Landing::projected`]).
    pub distance_m: Option<f64>,
    /// With [`Objective::Distance`]: how far the extrapolated centre of mass lies behind the
    /// landing mark (a fall backwards; 0 when the body carries over its feet), m.
    pub fall_back_m: Option<f64>,
    /// With [`Objective::Distance`]: the time of the touchdown (of the fall; of the projected
    /// landing at the time limit), s.
    pub landing_time_s: Option<f64>,
    /// With [`Objective::Distance`]: whether the landing was projected (the time limit came
    /// with the feet in the air).
    pub landing_projected: bool,
    /// Lowest CoM height before takeoff minus the initial CoM height (the countermovement), m.
    pub com_dip_m: f64,
    /// Why it stopped.
    pub stop_reason: RolloutStopReason,
    /// Failure detail, if any.
    pub detail: Option<String>,
    /// What made it a failed evaluation (scored [`JumpSettings::failure_penalty`]); `None` if
    /// it was not one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<FailureKind>,
    /// Steps simulated.
    pub steps: u64,
    /// Steps whose QP fell back to Clarabel.
    pub fallbacks: u64,
    /// The length the objective counted, m: the height H, or with [`Objective::Distance`] D
    /// less the fall backwards, of which nothing ahead of where the heel stood at t = 0 counts
    /// after a fall or without a flight (no takeoff with the centre of mass rising); with
    /// [`Objective::PeakCom`], SCONE's score / 100.
    pub counted_m: f64,
    /// With [`Objective::PeakCom`]: SCONE's jump measure's figures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jump_measure: Option<JumpMeasureFigures>,
}

/// What SCONE's jump measure made of a rollout ([`Objective::PeakCom`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JumpMeasureFigures {
    /// SCONE's score, maximised, in 100 x m (cm): `100 (peak - early rise)`, or the projected
    /// height of a rollout that never left the preparation.
    pub score: f64,
    /// The peak centre-of-mass height, m (from the initial height on).
    pub peak_com_y_m: f64,
    /// The centre of mass's rise above its start when the takeoff phase began, m (SCONE's
    /// early-jump penalty / 100).
    pub early_rise_m: f64,
    /// When the takeoff phase began, s; `None` if the rollout never left the preparation
    /// (its score is then the projected height).
    pub takeoff_begin_s: Option<f64>,
    /// The centre of mass's initial height, m.
    pub initial_com_y_m: f64,
}

impl RolloutReport {
    /// The length the objective scores, m: [`RolloutReport::counted_m`].
    pub fn scored_m(&self) -> f64 {
        self.counted_m
    }

    /// With [`Objective::Distance`]: D less the fall backwards, before a fall or a missing
    /// flight takes away what lies ahead of the heel's start ([`RolloutReport::counted_m`]).
    pub fn scored_distance_m(&self) -> f64 {
        self.distance_m.unwrap_or(f64::NAN) - self.fall_back_m.unwrap_or(0.0)
    }
}

/// What a rollout observer sees after every step.
pub struct StepView<'a> {
    /// The model.
    pub model: &'a Model,
    /// The state after the step.
    pub state: &'a State,
    /// The workspace after the step (segment tensions of the step).
    pub workspace: &'a Workspace,
    /// Excitations applied during the step.
    pub excitation: &'a [f64],
    /// Phase after the step.
    pub phase: Phase,
    /// Height of the measurement point, m.
    pub measure_y: f64,
}

/// Errors setting up a jump problem.
#[derive(Debug, Error)]
pub enum JumpError {
    /// The measurement point does not exist.
    #[error("model \"{model}\" has no measurement point \"{name}\"; it has: {available}")]
    UnknownMeasure {
        /// Model name.
        model: String,
        /// Requested name.
        name: String,
        /// Available names.
        available: String,
    },
    /// The model has no measurement point at all.
    #[error("model \"{0}\" defines no measurement point; add one to `measures`")]
    NoMeasure(String),
    /// The model has no muscles.
    #[error("model \"{0}\" has no muscles to optimise")]
    NoMuscles(String),
    /// The model has no ground.
    #[error("model \"{0}\" has no `ground`; a jump needs the ground and a friction joint")]
    NoGround(String),
    /// SCONE's initial-load search found no height where the feet carry 0.2 body weight.
    #[error(
        "model \"{model}\": --initial-state scone found no height where the contact spheres carry 0.2 body weight ({target:.1} N; {load:.1} N where the search ended): check ground.hunt_crossley's stiffness and spheres, or use --initial-state model"
    )]
    InitialLoad {
        /// Model name.
        model: String,
        /// The load where the search ended, N.
        load: f64,
        /// The load sought, N.
        target: f64,
    },
    /// A setting is out of range.
    #[error("jump setting {field} = {value}: {fix}")]
    Setting {
        /// Field name.
        field: &'static str,
        /// Value given.
        value: String,
        /// What would fix it.
        fix: &'static str,
    },
    /// Parameters of the wrong shape.
    #[error(transparent)]
    Controls(#[from] ControlsError),
    /// Symmetric knots asked of a model without a muscle pair `NAME_r` + `NAME_l`.
    #[error(
        "model \"{model}\" has no muscle pair NAME_r + NAME_l to share knots between (symmetric \
         knots, --symmetric); its muscles: {muscles}; name a pair of muscles NAME_r and NAME_l \
         (a two-legged model, e.g. imported from OpenSim), or optimise without --symmetric"
    )]
    NoPairs {
        /// Model name.
        model: String,
        /// Its muscles, comma-separated.
        muscles: String,
    },
    /// A vector that does not fit the knot sharing (its length, or a pair given two sets of
    /// knots).
    #[error(transparent)]
    Sharing(#[from] SharingError),
    /// The model could not be rebuilt at another time step (the half-step check).
    #[error("the model at time step {h} s: {detail}")]
    Timestep {
        /// The time step asked for, s.
        h: f64,
        /// Why the model refused it.
        detail: String,
    },
}

/// A jump task: model, initial state, settings. Evaluate parameter vectors with
/// [`JumpProblem::rollout`] or through the [`crate::cmaes_driver::Objective`] impl.
pub struct JumpProblem {
    model: Arc<Model>,
    initial: State,
    settings: JumpSettings,
    measure: usize,
    /// The foot points of the distance objective.
    feet: FootPoints,
    /// The start line of the distance objective: the foremost foot point's x at t = 0, m.
    start_x: f64,
    /// Where the heel stands at t = 0 (the rearmost foot point's x less `start_x`, negative),
    /// m: the most a distance rollout after a fall or without a flight counts.
    start_heel_m: f64,
    /// Bodies that may not touch the ground: every body that starts clear of it, whether it is
    /// a contact body or not (one that is not passes through the ground, which is a fall too).
    fall_bodies: Vec<usize>,
    /// Bodies other than the feet that start on the ground (the fish's body and head): while
    /// one of them touches it, the model has not taken off.
    ground_bodies: Vec<usize>,
    initial_com_y: f64,
    /// Which knot vector of the search drives each muscle.
    sharing: KnotSharing,
    pool: Mutex<Vec<Workspace>>,
}

impl JumpProblem {
    /// Set up the task from the model's initial state.
    pub fn new(model: Arc<Model>, settings: JumpSettings) -> Result<Self, JumpError> {
        let name = model.name().to_string();
        if model.muscles.is_empty() {
            return Err(JumpError::NoMuscles(name));
        }
        let Some(ground) = model.ground.as_ref() else {
            return Err(JumpError::NoGround(name));
        };
        let measure = match &settings.measure {
            None => {
                if model.measures.is_empty() {
                    return Err(JumpError::NoMeasure(name));
                }
                0
            }
            Some(m) => model.measure_index(m).ok_or_else(|| JumpError::UnknownMeasure {
                model: name.clone(),
                name: m.clone(),
                available: model
                    .measures
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?,
        };
        let s = &settings;
        let bad = |field, value: String, fix| Err(JumpError::Setting { field, value, fix });
        if s.knots == 0 || s.knots > 64 {
            return bad(
                "knots",
                s.knots.to_string(),
                "use between 1 and 64 knots per muscle",
            );
        }
        if !(s.duration.is_finite() && s.duration > 0.0) {
            return bad(
                "duration",
                s.duration.to_string(),
                "use a positive duration in s, e.g. 0.8",
            );
        }
        if !(s.t_max.is_finite() && s.t_max > 0.0 && s.t_max <= 60.0) {
            return bad(
                "t_max",
                s.t_max.to_string(),
                "use a time limit between 0 and 60 s",
            );
        }
        for (field, v) in [
            ("w_height", s.w_height),
            ("w_activation", s.w_activation),
            ("fall_penalty", s.fall_penalty),
            ("failure_penalty", s.failure_penalty),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v.to_string(), "use a finite value >= 0");
            }
        }
        if let ControlKind::PiecewiseConstant { points } = s.controls {
            if !(1..=crate::controls::MAX_CONTROL_POINTS).contains(&points) {
                return bad(
                    "controls",
                    s.controls.name(),
                    "use piecewise-constant:N with N from 1 to 32 control points",
                );
            }
        }
        if s.landings == 0 {
            return bad(
                "landings",
                "0".into(),
                "use 1 (stop at the first landing) or more (allow hops)",
            );
        }
        let names: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
        let sharing = if s.symmetric {
            let sharing = KnotSharing::symmetric(&names);
            if !sharing.shares() {
                return Err(JumpError::NoPairs {
                    model: name,
                    muscles: names.join(", "),
                });
            }
            sharing
        } else {
            KnotSharing::per_muscle(&names)
        };
        let mut initial = model.initial_state();
        let fixed = model.bodies.iter().any(|b| b.fixed.is_some());
        if settings.initial_state == InitialState::Scone && !fixed {
            // On a compliant ground SCONE's search sinks the feet until they carry 0.2 body
            // weight (on the rigid one they stand at zero depth, where the model is; a model
            // with a fixed body is not moved).
            let weight = -model.gravity[1] * observe::total_mass(&model);
            if model.compliant_ground_load(&initial, 0.0).is_some() {
                let start = initial.clone();
                let target = crate::scone::INITIAL_LOAD * weight;
                let found = crate::scone::lift_to_load(0.0, target, |dy| {
                    model.compliant_ground_load(&start, dy).unwrap_or(0.0)
                });
                if !found.found {
                    return Err(JumpError::InitialLoad {
                        model: name,
                        load: found.load,
                        target,
                    });
                }
                model.translate_vertically(&mut initial, found.height);
            }
        }
        let (mut fall_bodies, mut ground_bodies) = (Vec::new(), Vec::new());
        for b in 0..model.bodies.len() {
            if b == ground.body || model.bodies[b].fixed.is_some() {
                continue;
            }
            let lowest = lowest_y(&observe::body_corners(&model, &initial, b));
            if lowest > 0.01 {
                fall_bodies.push(b);
            } else {
                ground_bodies.push(b);
            }
        }
        let initial_com_y = observe::center_of_mass(&model, &initial)[1];
        let feet = FootPoints::of(&model).ok_or_else(|| JumpError::NoGround(name.clone()))?;
        let start_x = feet.foremost_x(&initial);
        let start_heel_m = feet.rearmost_x(&initial) - start_x;
        Ok(Self {
            model,
            initial,
            settings,
            measure,
            feet,
            start_x,
            start_heel_m,
            fall_bodies,
            ground_bodies,
            initial_com_y,
            sharing,
            pool: Mutex::new(Vec::new()),
        })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The settings.
    pub fn settings(&self) -> &JumpSettings {
        &self.settings
    }

    /// Index of the measurement point.
    pub fn measure(&self) -> usize {
        self.measure
    }

    /// Number of parameters of the search: knot vectors x knots, the knot vectors one per
    /// muscle, or with [`JumpSettings::symmetric`] one per pair `NAME_r` + `NAME_l` and one per
    /// muscle without a partner.
    pub fn dim(&self) -> usize {
        self.sharing.n_controls() * self.settings.params_per_muscle()
    }

    /// Which knot vector of the search drives each muscle ([`crate::symmetry`]).
    pub fn sharing(&self) -> &KnotSharing {
        &self.sharing
    }

    /// Every muscle's knots (muscle-major) of the search vector `params` (the identity without
    /// [`JumpSettings::symmetric`]; with it, each muscle of a pair gets a copy of the pair's).
    pub fn muscle_knots(&self, params: &[f64]) -> Result<Vec<f64>, JumpError> {
        Ok(self.sharing.expand(params, self.settings.params_per_muscle())?)
    }

    /// The search vector of every muscle's knots `knots` (muscle-major): the inverse of
    /// [`JumpProblem::muscle_knots`]; with [`JumpSettings::symmetric`], a pair given two
    /// different sets of knots is refused.
    pub fn search_params(&self, knots: &[f64]) -> Result<Vec<f64>, JumpError> {
        Ok(self.sharing.reduce(knots, self.settings.params_per_muscle())?)
    }

    /// Turn a parameter vector of the search into controls: every muscle's spline, or its
    /// piecewise-constant levels (with [`JumpSettings::symmetric`], both muscles of a pair get
    /// the same parameters, so the same excitation bit for bit).
    pub fn controls(&self, params: &[f64]) -> Result<MuscleControls, ControlsError> {
        let expanded;
        let per_muscle = if self.sharing.shares() {
            expanded = self.sharing.expand(params, self.settings.params_per_muscle())?;
            expanded.as_slice()
        } else {
            params
        };
        MuscleControls::from_params(
            self.settings.controls,
            per_muscle,
            self.model.muscles.len(),
            self.settings.knots,
            self.settings.duration,
        )
    }

    /// The state a rollout under `controls` starts from: the model's initial state, or with
    /// [`InitialState::Scone`] that pose with every activation at its muscle's excitation at
    /// t = 0 and the compliant fibres equilibrated there.
    pub fn initial_state(&self, controls: &MuscleControls) -> State {
        let mut state = self.initial.clone();
        if self.settings.initial_state == InitialState::Scone {
            controls.excitations_into(0.0, &mut state.activation);
            for (a, m) in state.activation.iter_mut().zip(&self.model.muscles) {
                *a = m.params.floor_activation(*a);
            }
            self.model.equilibrate_fibres(&mut state);
        }
        state
    }

    fn lowest_corner(&self, state: &State, b: usize) -> f64 {
        lowest_y(&observe::body_corners(&self.model, state, b))
    }

    /// Roll out `params` from the initial state, calling `on_step` after every step. The
    /// stages: the controls, the steps until the phase machine (or a failure) stops them, the
    /// falls the last state shows, the score.
    pub fn rollout_with(
        &self,
        params: &[f64],
        ws: &mut Workspace,
        on_step: impl FnMut(&StepView<'_>),
    ) -> Result<RolloutReport, JumpError> {
        let controls = self.controls(params)?;
        let fallbacks0 = ws.stats().fallbacks;
        let mut run = self.start(&controls);
        self.simulate(&controls, &mut run, ws, on_step);
        self.judge_end(&mut run);
        Ok(self.score(run, ws.stats().fallbacks - fallbacks0))
    }

    /// The initial state, its phase machine (with SCONE's jump measure for
    /// [`Objective::PeakCom`]) and an empty tally.
    fn start(&self, controls: &MuscleControls) -> RunState {
        let model = &*self.model;
        let state = self.initial_state(controls);
        let on_ground = state.contact.on_ground || self.ground_body_touches(&state);
        let mut machine = PhaseMachine::new(on_ground, model.timestep, self.settings.landings);
        if self.settings.objective == Objective::PeakCom {
            machine = machine.with_jump_measure(JumpMeasure::scone(self.initial_com_y));
        } else if model.spec.standing {
            machine = machine.standing();
        }
        let tally = Tally {
            height: observe::measure_position(model, &state, self.measure)[1],
            max_com: self.initial_com_y,
            min_com_before_takeoff: self.initial_com_y,
            act_sum: 0.0,
            act_count: 0,
            flight_peak: None,
            first_flight_peak: None,
        };
        RunState {
            state,
            machine,
            tally,
            stop: RolloutStopReason::TimeLimit,
            detail: None,
            failure: None,
        }
    }

    /// Steps `run` under `controls` until the phase machine stops it, a step fails or the
    /// state leaves the physical range, or `t_max`; `on_step` sees every step.
    fn simulate(
        &self,
        controls: &MuscleControls,
        run: &mut RunState,
        ws: &mut Workspace,
        mut on_step: impl FnMut(&StepView<'_>),
    ) {
        let model = &*self.model;
        let mut u = vec![0.0; model.muscles.len()];
        let n_steps = (self.settings.t_max / model.timestep).round() as u64;
        for _ in 0..n_steps {
            controls.excitations_into(run.state.time, &mut u);
            if let Err(e) = step(model, &mut run.state, ws, &u) {
                run.fail(stop_reason(&e), FailureKind::of_step_error(&e), e.to_string());
                return;
            }
            if let Some((kind, why)) = self.unphysical(&run.state, ws) {
                run.fail(RolloutStopReason::Unphysical, kind, why);
                return;
            }
            let o = self.observe(&run.state, ws, &run.machine);
            run.tally.before_update(&run.state.activation, &o, &run.machine);
            let tr = run.machine.update(&o);
            run.tally.after_update(o.com_y, tr.phase, &run.machine);
            on_step(&StepView {
                model,
                state: &run.state,
                workspace: ws,
                excitation: &u,
                phase: tr.phase,
                measure_y: o.measure_y,
            });
            if let Some(reason) = tr.stop {
                run.stop = reason;
                return;
            }
        }
    }

    /// What the phase machine sees of the state after a step, on the rotations the step left
    /// in `ws`; the centre of mass's velocity only where the machine reads it (NaN elsewhere,
    /// never read).
    fn observe(&self, state: &State, ws: &mut Workspace, machine: &PhaseMachine) -> Observation {
        let model = &*self.model;
        let frame = observe::Frame::new(model, state, ws);
        let touches = |b: usize| lowest_y(&frame.body_corners(b)) <= model.solver.liftoff_height;
        let on_ground = state.contact.on_ground || self.ground_bodies.iter().any(|&b| touches(b));
        let com_v = if machine.reads_com_velocity(on_ground) {
            frame.center_of_mass_velocity()
        } else {
            [f64::NAN; 2]
        };
        let fallen = self
            .fall_bodies
            .iter()
            .any(|&b| lowest_y(&frame.body_corners(b)) <= 1e-4);
        let com = frame.center_of_mass();
        Observation {
            time: state.time,
            measure_y: frame.measure_position(self.measure)[1],
            com_y: com[1],
            com_vx: com_v[0],
            com_vy: com_v[1],
            on_ground,
            fallen,
        }
    }

    /// Whether a body other than the feet that started on the ground touches it.
    fn ground_body_touches(&self, state: &State) -> bool {
        let tol = self.model.solver.liftoff_height;
        self.ground_bodies
            .iter()
            .any(|&b| self.lowest_corner(state, b) <= tol)
    }

    /// The falls the last state shows that the phase machine could not see step by step: a
    /// landing on the feet and another body at once, and a rollout that reached `t_max` while
    /// falling (off the ground without a takeoff: a rollout cut short while falling is a fall).
    fn judge_end(&self, run: &mut RunState) {
        if self.settings.objective == Objective::PeakCom {
            // SCONE's measure has its own fall detector and no fall penalty.
            return;
        }
        let fell = match run.stop {
            RolloutStopReason::Landing => self
                .fall_bodies
                .iter()
                .any(|&b| self.lowest_corner(&run.state, b) <= 1e-4),
            RolloutStopReason::TimeLimit => run.machine.phase() == Phase::Falling,
            _ => false,
        };
        if fell {
            run.stop = RolloutStopReason::Fallen;
        }
    }

    /// The objective and the report of a finished rollout. A flight cut by `t_max` whose other
    /// body would reach the ground before its feet is a fall, as is any rollout that ended
    /// falling.
    fn score(&self, run: RunState, fallbacks: u64) -> RolloutReport {
        let model = &*self.model;
        let s = &self.settings;
        let RunState {
            state,
            machine,
            tally,
            mut stop,
            detail,
            mut failure,
        } = run;
        let nm = model.muscles.len();
        let takeoff = machine.takeoff();
        let activation_cost = if tally.act_count > 0 {
            tally.act_sum / (tally.act_count as f64 * nm as f64)
        } else {
            0.0
        };
        let landing = match s.objective {
            Objective::Distance if !stop.is_failure() => Some(self.landing(&state, stop)),
            _ => None,
        };
        // In the air at the time limit, another body would reach the ground before the feet:
        // falling, not landing.
        if stop == RolloutStopReason::TimeLimit
            && s.objective != Objective::PeakCom
            && machine.phase().is_airborne_jump()
            && self.falls_first(&state)
        {
            stop = RolloutStopReason::Fallen;
        }
        let score = landing
            .as_ref()
            .map(|(l, _, _)| distance::score(self.start_x, l, -model.gravity[1]));
        // The length scored: the distance less its fall backwards, or the height. After a
        // fall (a dive forward is not a long jump) or without a flight (no takeoff: feet that
        // slide, tip over their toes or are pulled up while the body topples forward, a body
        // lying on the ground with its tail up, have not jumped), a distance jump scores
        // nothing ahead of where its heel stood at the start, only what lies behind it:
        // neither outscores standing still.
        let measure = machine.jump_measure().map(|m| JumpMeasureFigures {
            score: m.score(),
            peak_com_y_m: m.peak_com_y(),
            early_rise_m: m.early_rise_m(),
            takeoff_begin_s: m.takeoff_begin().map(|(t, _)| t),
            initial_com_y_m: self.initial_com_y,
        });
        let scored = match &measure {
            Some(m) => m.score / 100.0,
            None => score.map_or(tally.height, |d| d.scored_m()),
        };
        let counted = if s.objective == Objective::Distance
            && (stop == RolloutStopReason::Fallen || takeoff.is_none())
        {
            scored.min(self.start_heel_m)
        } else {
            scored
        };
        let mut objective = -s.w_height * counted + s.w_activation * activation_cost;
        if stop == RolloutStopReason::Fallen {
            objective += s.w_height * s.fall_penalty;
        }
        if stop.is_failure() || !objective.is_finite() {
            objective = s.failure_penalty;
            failure = failure.or(Some(FailureKind::NonFiniteObjective));
        }
        let first_peak = tally.first_flight_peak.or(tally.flight_peak);
        RolloutReport {
            objective,
            height_m: tally.height,
            activation_cost,
            took_off: takeoff.is_some(),
            flight_height_m: takeoff.zip(first_peak).map(|(t, peak)| peak - t.com_y),
            takeoff_time_s: takeoff.map(|t| t.time),
            apex_time_s: machine.apex_time(),
            com_rise_m: tally.max_com - self.initial_com_y,
            takeoff_com_y_m: takeoff.map(|t| t.com_y),
            takeoff_com_vy_m_s: takeoff.map(|t| t.com_vy),
            takeoff_com_vx_m_s: takeoff.map(|t| t.com_vx),
            distance_m: score.map(|d| d.distance_m),
            fall_back_m: score.map(|d| d.fall_back_m),
            landing_time_s: landing.as_ref().map(|(_, t, _)| *t),
            landing_projected: landing.as_ref().is_some_and(|(_, _, projected)| *projected),
            com_dip_m: tally.min_com_before_takeoff - self.initial_com_y,
            stop_reason: stop,
            detail,
            failure,
            steps: state.steps,
            fallbacks,
            counted_m: counted,
            jump_measure: measure,
        }
    }

    /// The landing a distance rollout that stopped for `stop` in `state` is scored by, its time
    /// and whether it was projected: at a touchdown, where the feet are; after a fall, the
    /// rearmost point on the ground (a foot point if the feet are on it, a corner of a body
    /// that touched it); at the time limit with the feet in the air, the projected landing
    /// ([`Landing::projected`]), else where the feet stand.
    fn landing(&self, state: &State, stop: RolloutStopReason) -> (Landing, f64, bool) {
        let model = &*self.model;
        let here = Landing::at(&self.feet, model, state);
        match stop {
            RolloutStopReason::Fallen => {
                let mut mark = if state.contact.on_ground {
                    here.mark_x
                } else {
                    f64::INFINITY
                };
                for &b in &self.fall_bodies {
                    for c in observe::body_corners(model, state, b) {
                        if c[1] <= 1e-4 {
                            mark = mark.min(c[0]);
                        }
                    }
                }
                let mark_x = if mark.is_finite() { mark } else { here.mark_x };
                (Landing { mark_x, ..here }, state.time, false)
            }
            RolloutStopReason::TimeLimit if !state.contact.on_ground => {
                let (l, ahead) = Landing::projected(&self.feet, model, state, -model.gravity[1]);
                (l, state.time + ahead, ahead > 0.0)
            }
            _ => (here, state.time, false),
        }
    }

    /// Whether, carried on ballistically from `state` as [`Landing::projected`] carries the foot
    /// (each body with its centre's velocity, its rotation frozen), a fall body (never the
    /// feet: they start on the ground) would reach the ground before the feet do.
    fn falls_first(&self, state: &State) -> bool {
        let g = -self.model.gravity[1];
        let foot = self.feet.body();
        let t_feet = distance::time_to_ground(self.feet.lowest_y(state), state.v[3 * foot + 1], g);
        self.fall_bodies
            .iter()
            .any(|&b| distance::time_to_ground(self.lowest_corner(state, b), state.v[3 * b + 1], g) < t_feet)
    }

    /// Why the state after a step is outside the physical range, if it is: a segment tension
    /// above [`MAX_TENSION_MULTIPLE`] times its muscle's `max_force`, or a body faster than
    /// [`MAX_BODY_SPEED_M_S`].
    fn unphysical(&self, state: &State, ws: &Workspace) -> Option<(FailureKind, String)> {
        let model = &*self.model;
        for (m, mus) in model.muscles.iter().enumerate() {
            let limit = MAX_TENSION_MULTIPLE * mus.params.max_force;
            if let Some(t) = ws
                .segment_tensions(model, m)
                .find(|t| t.is_nan() || t.abs() > limit)
            {
                return Some((
                    FailureKind::MuscleTension,
                    format!(
                        "muscle \"{}\" carried {t:.0} N at t = {:.4} s, above the physical limit of \
                     {MAX_TENSION_MULTIPLE} x max_force = {limit:.0} N (check its nodes' bodies and \
                     lengths)",
                        mus.name, state.time
                    ),
                ));
            }
        }
        for (b, body) in model.bodies.iter().enumerate() {
            let (vx, vy) = (state.v[3 * b], state.v[3 * b + 1]);
            let speed = (vx * vx + vy * vy).sqrt();
            if speed.is_nan() || speed > MAX_BODY_SPEED_M_S {
                return Some((
                    FailureKind::BodySpeed,
                    format!(
                        "body \"{}\" moved at {speed:.1} m/s at t = {:.4} s, above the physical limit \
                     of {MAX_BODY_SPEED_M_S} m/s",
                        body.name, state.time
                    ),
                ));
            }
        }
        None
    }

    /// Roll out `params` with a workspace from the problem's pool.
    pub fn rollout(&self, params: &[f64]) -> Result<RolloutReport, JumpError> {
        let mut ws = self.take_workspace();
        let r = self.rollout_with(params, &mut ws, |_| {});
        self.return_workspace(ws);
        r
    }

    fn take_workspace(&self) -> Workspace {
        let popped = self.pool.lock().map(|mut p| p.pop()).unwrap_or(None);
        popped.unwrap_or_else(|| Workspace::new(&self.model))
    }

    fn return_workspace(&self, ws: Workspace) {
        if let Ok(mut p) = self.pool.lock() {
            p.push(ws);
        }
    }
}

/// The lowest of a body's corners, m.
fn lowest_y(corners: &[[f64; 2]; 4]) -> f64 {
    corners.iter().map(|c| c[1]).fold(f64::MAX, f64::min)
}

/// A rollout under way: the state, its phase machine, what has been tallied, and how it
/// stopped (a failure's kind and message).
struct RunState {
    state: State,
    machine: PhaseMachine,
    tally: Tally,
    stop: RolloutStopReason,
    detail: Option<String>,
    failure: Option<FailureKind>,
}

impl RunState {
    fn fail(&mut self, stop: RolloutStopReason, kind: FailureKind, detail: String) {
        self.stop = stop;
        self.failure = Some(kind);
        self.detail = Some(detail);
    }
}

/// The figures a rollout accumulates step by step.
struct Tally {
    /// H so far: the highest the measurement point has been, m.
    height: f64,
    max_com: f64,
    min_com_before_takeoff: f64,
    act_sum: f64,
    act_count: u64,
    /// The highest centre of mass of the flight under way, m.
    flight_peak: Option<f64>,
    /// That of the first real flight, once it has ended, m.
    first_flight_peak: Option<f64>,
}

impl Tally {
    /// What is counted from a step's observation before the phase machine sees it.
    fn before_update(&mut self, activation: &[f64], o: &Observation, machine: &PhaseMachine) {
        for a in activation {
            self.act_sum += a;
        }
        self.act_count += 1;
        self.height = self.height.max(o.measure_y);
        self.max_com = self.max_com.max(o.com_y);
        if !machine.phase().is_airborne_jump() && machine.takeoff().is_none() {
            self.min_com_before_takeoff = self.min_com_before_takeoff.min(o.com_y);
        }
    }

    /// The flight's peak after the machine has placed the step: kept while airborne after a
    /// takeoff, and that of the first real flight once it ends.
    fn after_update(&mut self, com_y: f64, phase: Phase, machine: &PhaseMachine) {
        if phase.is_airborne_jump() {
            self.flight_peak = Some(self.flight_peak.map_or(com_y, |p| p.max(com_y)));
        } else {
            if self.first_flight_peak.is_none() && machine.takeoff().is_some() {
                self.first_flight_peak = self.flight_peak;
            }
            self.flight_peak = None;
        }
    }
}

impl crate::cmaes_driver::Objective for JumpProblem {
    fn dim(&self) -> usize {
        JumpProblem::dim(self)
    }

    fn evaluate(&self, x: &[f64]) -> f64 {
        match self.rollout(x) {
            Ok(r) => r.objective,
            Err(_) => self.settings.failure_penalty,
        }
    }

    fn failure_value(&self) -> Option<f64> {
        Some(self.settings.failure_penalty)
    }
}

/// Time (s) before which the relax-then-push initial mean keeps every muscle relaxed.
pub const RELAX_UNTIL_S: f64 = 0.25;
/// Knot value of the relax-then-push initial mean after [`RELAX_UNTIL_S`].
pub const PUSH_LEVEL: f64 = 0.5;

/// The relax-then-push CMA-ES initial mean (`jump optimize --initial-mean relax-then-push`;
/// the CLI's default before it became a constant), the same shape for every muscle (so it
/// carries no anatomical knowledge, but a timing prior): knots before 0.25 s at 0 (let the
/// body sink), the others at 0.5 (co-contract). docs/VALIDATION.md compares it with the
/// constant default.
///
/// ```
/// let x0 = jump_opt::rollout::relax_then_push_mean(2, 6, 0.8);
/// assert_eq!(x0, vec![0.0, 0.0, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5]);
/// ```
pub fn relax_then_push_mean(n_muscles: usize, knots: usize, duration: f64) -> Vec<f64> {
    let knot_time = |k: usize| {
        if knots > 1 {
            duration * k as f64 / (knots - 1) as f64
        } else {
            0.0
        }
    };
    (0..n_muscles * knots)
        .map(|i| {
            if knot_time(i % knots) < RELAX_UNTIL_S {
                0.0
            } else {
                PUSH_LEVEL
            }
        })
        .collect()
}
