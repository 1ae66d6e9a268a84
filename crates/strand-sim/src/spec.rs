//! JSON model format => plain serde structs (unvalidated). [`crate::Model::from_spec`] validates.
//!
//! Every struct rejects unknown fields, so a typo such as `"max_froce"` is an error rather than
//! a silently ignored value. Units are SI throughout (m, kg, s, N, rad); angles are world angles
//! measured counter-clockwise from the +x axis; y points up and the ground is the line y = 0.

use serde::{Deserialize, Serialize};

/// A whole model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Model name, e.g. `"human"`.
    pub name: String,
    /// Free text: where the values came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Gravity in m/s^2. Default `[0, -9.81]`.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 2],
    /// Time step in s. Default 0.0005 (0.5 ms).
    #[serde(default = "default_timestep")]
    pub timestep: f64,
    /// Rigid cuboids. The first body is the root of the initial-pose placement.
    pub bodies: Vec<BodySpec>,
    /// Hinge joints.
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    /// Ground contact: friction joint and which bodies may touch the ground.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundSpec>,
    /// Strand muscles.
    #[serde(default)]
    pub muscles: Vec<MuscleSpec>,
    /// Named points whose height can be maximised.
    #[serde(default)]
    pub measures: Vec<MeasureSpec>,
    /// Solver and stabilisation settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// The model starts in the air on purpose (a drop jump, a thrown body). Default false: a
    /// model with a ground whose friction body starts more than `solver.liftoff_height` above
    /// it is refused (usually a root position in the wrong units or a forgotten foot offset).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub starts_airborne: bool,
    /// The model jumps from standing: its feet stay on the ground until the takeoff. Leaving
    /// the ground with the centre of mass not moving up before the takeoff (a drop that
    /// folds the legs up) for longer than a scuff is then a fall: the rollout stops there and
    /// is scored as one. Default false (off the ground while sinking is `falling` and goes
    /// back to stance when the feet touch down). Read by the optimiser, not by the physics.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub standing: bool,
    /// Named poses: each a map from body name to that body's world angle (rad) in the pose;
    /// a body not listed keeps its own `angle`. [`ModelSpec::posed`] starts the model from one
    /// (or part of the way to it), e.g. the static squat a curriculum's first search starts
    /// from (`jump optimize MODEL --curriculum`).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub poses: std::collections::BTreeMap<String, std::collections::BTreeMap<String, f64>>,
    /// How `jump optimize MODEL --curriculum` searches this model: a chain of warm-started
    /// searches from one of its `poses` back to its own pose. Read by the optimiser (jump-opt,
    /// jump-report), not by the physics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curriculum: Option<CurriculumSpec>,
}

/// A curriculum of start poses (the README's "A curriculum of start poses"): a first search from
/// the named pose, its best controls delayed onto the stages' grid, then one search per stage,
/// each started `fraction` of the way from the model's own pose to the named one and warm-started
/// from the last accepted stage's best; a stage that flies more than `max_loss` below the last
/// accepted one is rejected and the pose half-way to it tried first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurriculumSpec {
    /// The pose (a key of the model's `poses`) the first search starts from, e.g. `"squat"`.
    pub pose: String,
    /// The first search's knots per muscle. Default 6.
    #[serde(default = "default_first_knots")]
    pub first_knots: usize,
    /// The first search's control duration, s. Default 0.8.
    #[serde(default = "default_first_duration")]
    pub first_duration: f64,
    /// The first search's initial mean, every knot. Default 0.5.
    #[serde(default = "default_first_initial_mean")]
    pub first_initial_mean: f64,
    /// The first search's population. Default: `jump optimize`'s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_population: Option<usize>,
    /// The first search's generations. Default: `jump optimize`'s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_generations: Option<usize>,
    /// The time the first search's controls are delayed by on the stages' grid, s. Default 0.3.
    #[serde(default = "default_delay")]
    pub delay: f64,
    /// Every knot before the delay. Default 0.3 (the default initial mean).
    #[serde(default = "default_rest")]
    pub rest: f64,
    /// Muscles whose knots before the delay are not `rest`: name => level.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub rest_muscles: std::collections::BTreeMap<String, f64>,
    /// The stages' knots per muscle. Default 9.
    #[serde(default = "default_stage_knots")]
    pub knots: usize,
    /// The stages' control duration, s. Default 1.2.
    #[serde(default = "default_stage_duration")]
    pub duration: f64,
    /// The stages' poses, as fractions of the way from the model's own pose (0) to `pose` (1),
    /// decreasing to 0. Default `[0.6, 0.4, 0.2, 0.1, 0]`.
    #[serde(default = "default_stages")]
    pub stages: Vec<f64>,
    /// Each stage's population. Default 16.
    #[serde(default = "default_stage_population")]
    pub population: usize,
    /// Each stage's generations. Default 80.
    #[serde(default = "default_stage_generations")]
    pub generations: usize,
    /// Each stage's initial step size. Default 0.3.
    #[serde(default = "default_stage_sigma")]
    pub sigma: f64,
    /// A stage flying more than this (m) below the last accepted stage (the first search's
    /// flight for the first stage) is rejected. Default 0.02.
    #[serde(default = "default_max_loss")]
    pub max_loss: f64,
    /// The smallest step in pose fraction a rejection may halve to. Default 0.02.
    #[serde(default = "default_min_step")]
    pub min_step: f64,
    /// The most stages run (rejected ones included). Default 16.
    #[serde(default = "default_max_stages")]
    pub max_stages: usize,
}

fn default_first_knots() -> usize {
    6
}
fn default_first_duration() -> f64 {
    0.8
}
fn default_first_initial_mean() -> f64 {
    0.5
}
fn default_delay() -> f64 {
    0.3
}
fn default_rest() -> f64 {
    0.3
}
fn default_stage_knots() -> usize {
    9
}
fn default_stage_duration() -> f64 {
    1.2
}
fn default_stages() -> Vec<f64> {
    vec![0.6, 0.4, 0.2, 0.1, 0.0]
}
fn default_stage_population() -> usize {
    16
}
fn default_stage_generations() -> usize {
    80
}
fn default_stage_sigma() -> f64 {
    0.3
}
fn default_max_loss() -> f64 {
    0.02
}
fn default_min_step() -> f64 {
    0.02
}
fn default_max_stages() -> usize {
    16
}

impl ModelSpec {
    /// This spec started `fraction` of the way (0 = its own pose, 1 = the pose) from its own
    /// pose to the named pose `name`: each listed body's angle `a0 + fraction (a - a0)`, the
    /// root keeping its position and the other bodies placed by their joints as the file
    /// places them. `None` if the spec has no pose of that name. The result is unvalidated,
    /// as every spec: [`crate::Model::from_spec`] checks it (a pose that puts a body through
    /// the ground is refused there).
    ///
    /// ```
    /// use strand_sim::Model;
    /// let mut spec = Model::from_json_str(&std::fs::read_to_string(
    ///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/human.json")).unwrap())
    ///     .unwrap().spec;
    /// let squat = spec.posed("squat", 1.0).unwrap();
    /// assert!((squat.bodies[1].angle - spec.poses["squat"]["shank"]).abs() < 1e-15);
    /// let half = spec.posed("squat", 0.5).unwrap();
    /// let a0 = spec.bodies[1].angle;
    /// assert_eq!(half.bodies[1].angle, a0 + 0.5 * (spec.poses["squat"]["shank"] - a0));
    /// assert!(spec.posed("handstand", 1.0).is_none());
    /// spec.poses.clear();
    /// assert!(spec.posed("squat", 1.0).is_none());
    /// ```
    pub fn posed(&self, name: &str, fraction: f64) -> Option<ModelSpec> {
        let pose = self.poses.get(name)?;
        let mut spec = self.clone();
        for b in &mut spec.bodies {
            if let Some(&a) = pose.get(&b.name) {
                b.angle += fraction * (a - b.angle);
            }
        }
        Some(spec)
    }
}

/// A planar cuboid (a rectangle of width `size[0]` along its local x axis and height `size[1]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: String,
    /// Mass in kg (> 0).
    pub mass: f64,
    /// Moment of inertia about the centre of mass, kg m^2 (> 0).
    pub inertia: f64,
    /// Box size `[length, thickness]` in m, along the local x and y axes (> 0).
    pub size: [f64; 2],
    /// World angle of the local x axis, rad. Default 0.
    #[serde(default)]
    pub angle: f64,
    /// World position of the centre of mass in m. Optional for a body that is the child of a
    /// joint whose parent is placed before it: then it is placed so the joint anchors coincide.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 2]>,
    /// Initial velocity `[vx, vy, omega]` (m/s, m/s, rad/s). Default zero.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Welded to the world at its initial pose (a test rig or a fixed pivot). Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fixed: bool,
    /// Free text: where the values came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// A hinge joint tying a point of `parent` to a point of `child`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name.
    pub name: String,
    /// Parent body name.
    pub parent: String,
    /// Child body name.
    pub child: String,
    /// Anchor in the parent's local frame, m.
    pub parent_anchor: [f64; 2],
    /// Anchor in the child's local frame, m.
    pub child_anchor: [f64; 2],
    /// Optional `[lower, upper]` limits, rad, on the joint angle `angle(child) - angle(parent)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<[f64; 2]>,
    /// A parent anchor that moves with the joint angle (OpenSim's `CustomJoint` whose
    /// translations are functions of its coordinate: the knee of Delp-derived models). Absent:
    /// a plain hinge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation: Option<TranslationSpec>,
}

/// How a point moves in its body's frame with a joint angle theta: by
/// `R(frame_angle) [x(theta), y(theta)]` from its fixed part (a joint's `parent_anchor`, a
/// node's `point`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranslationSpec {
    /// The angle, rad, from the body's axes to the axes `x` and `y` are along. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub frame_angle: f64,
    /// The move along the first axis, m, as a function of the joint angle (rad).
    pub x: FunctionSpec,
    /// The move along the second axis, m.
    pub y: FunctionSpec,
}

/// A function of one variable, tagged by `"type"` (OpenSim's function kinds; see
/// [`crate::functions`]).
///
/// ```
/// let f: strand_sim::spec::FunctionSpec =
///     serde_json::from_str(r#"{"type": "simm_spline", "x": [0, 1, 2], "y": [0, 0.5, 0.7]}"#).unwrap();
/// assert!(matches!(f, strand_sim::spec::FunctionSpec::SimmSpline { .. }));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum FunctionSpec {
    /// OpenSim's `Constant`.
    Constant {
        /// The value.
        value: f64,
    },
    /// OpenSim's `LinearFunction` (`coefficients` = slope, intercept).
    Linear {
        /// d f / dx.
        slope: f64,
        /// f(0).
        intercept: f64,
    },
    /// OpenSim's `PiecewiseLinearFunction`: straight between knots, extended along the end
    /// segments.
    PiecewiseLinear {
        /// Knots, strictly increasing.
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
    },
    /// OpenSim's `SimmSpline`, the Forsythe-Malcolm-Moler cubic spline, extended along its
    /// end tangents.
    SimmSpline {
        /// Knots, strictly increasing.
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
    },
}

/// The ground (the line y = 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSpec {
    /// The body carrying the friction joint (the paper's "fake friction joint": the point is pinned
    /// horizontally while it touches the ground and may lift off).
    pub friction_body: String,
    /// The friction-joint point in `friction_body`'s local frame, m.
    pub friction_point: [f64; 2],
    /// Bodies whose four corners are unilateral ground contacts. Default: every body.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_bodies: Option<Vec<String>>,
    /// More feet with friction (a two-legged model's other foot): contact bodies, other than
    /// `friction_body`, each of which is pinned horizontally at its lowest contact corner that
    /// bears on the ground, while one does, as the friction body is at a corner when its
    /// friction point is off the ground. Default: none (only `friction_body` has friction).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub more_friction_bodies: Vec<String>,
    /// A compliant ground instead of the rigid one: OpenSim's `HuntCrossleyForce` between
    /// contact spheres and the ground's half-space. Then no contact corner and no friction
    /// joint is a constraint; each sphere pushes with the Hunt-Crossley force of its depth and
    /// rubs with OpenSim's friction law (`friction_body` stays the foot whose spheres tell
    /// takeoff and touchdown). Default: absent (the rigid ground).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hunt_crossley: Option<HuntCrossleySpec>,
}

/// OpenSim's `HuntCrossleyForce` of spheres against the ground (one set of contact parameters,
/// the half-space's the same as the spheres', as SCONE's models set them). The normal force of
/// a sphere of radius `R` sunk `d` into the ground, approaching at `v`, is
/// `f = 4/3 k^{3/2} sqrt(R) d^{3/2} (1 + 3/2 c v)` (not below 0), with `k = stiffness^{2/3} / 2`
/// (the two surfaces in series) and `c = dissipation`; the friction force, against the slip
/// speed `s` at the contact point, is `f (min(s/v_t, 1) (u_d + 2 (u_s - u_d) / (1 + (s/v_t)^2))
/// + u_v s)`, as Simbody computes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HuntCrossleySpec {
    /// OpenSim's `stiffness`, N/m^2 (> 0; SCONE's models: 2e6).
    pub stiffness: f64,
    /// OpenSim's `dissipation` c, s/m (>= 0).
    pub dissipation: f64,
    /// `static_friction` u_s (>= 0).
    pub static_friction: f64,
    /// `dynamic_friction` u_d (>= 0).
    pub dynamic_friction: f64,
    /// `viscous_friction` u_v, s/m (>= 0).
    pub viscous_friction: f64,
    /// `transition_velocity` v_t: the slip speed of peak static friction, m/s (> 0).
    pub transition_velocity: f64,
    /// The spheres (at least one).
    pub spheres: Vec<SphereSpec>,
}

/// A contact sphere on a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Its name (OpenSim's `ContactSphere` name), for messages.
    pub name: String,
    /// The body it is fixed to.
    pub body: String,
    /// Its centre in the body's frame, m.
    pub centre: [f64; 2],
    /// Its radius, m (> 0).
    pub radius: f64,
}

/// How a strand node is tied to its body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NodeKind {
    /// Lagrangian: fixed to a body point, material coordinate fixed (origin, insertion, via point).
    Attached,
    /// Eulerian: fixed to a body point, material slides through it (a frictionless pulley).
    Sliding,
    /// Free: position is its own degree of freedom (starts at the given body point), material
    /// coordinate fixed.
    Free,
}

/// A node of a strand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    /// Body name.
    pub body: String,
    /// Point in the body's local frame, m.
    pub point: [f64; 2],
    /// The point's constant distance out of the plane, m (OpenSim's z: in a planar model a
    /// point's z never changes, so a segment's length is `sqrt(chord^2 + (z_b - z_a)^2)`, its
    /// chord the in-plane distance). Only on a massless strand (`mass` 0). Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub z: f64,
    /// Node kind. Default `attached`.
    #[serde(default = "default_node_kind")]
    pub kind: NodeKind,
    /// Material coordinate (arc length in the rest state), m. If omitted on every node of a
    /// strand, the arc length of the initial pose is used (so the initial strain is zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<f64>,
    /// The point moves on its body with a joint's angle (OpenSim's `MovingPathPoint`): it is
    /// `point + R(frame_angle) [x(theta), y(theta)]`, theta the angle of `joint`, whose child
    /// or parent the node's body must be. Only on a massless strand (`mass` 0), and not on a
    /// free node. Absent: fixed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moving: Option<MovingSpec>,
    /// The node is part of the path only while a joint's angle lies in a range (OpenSim's
    /// `ConditionalPathPoint`); elsewhere the strand runs straight past it. Not on a strand's
    /// first or last node, nor on a free node. Absent: always on the path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conditional: Option<ConditionalSpec>,
}

/// A strand node's motion on its body (see [`NodeSpec::moving`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingSpec {
    /// The joint whose angle (`angle(child) - angle(parent)`, rad) the point follows.
    pub joint: String,
    /// The angle, rad, from the body's axes to the axes `x` and `y` are along. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub frame_angle: f64,
    /// The move along the first axis, m, as a function of the joint angle.
    pub x: FunctionSpec,
    /// The move along the second axis, m.
    pub y: FunctionSpec,
}

/// When a strand node is on the path (see [`NodeSpec::conditional`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionalSpec {
    /// The joint whose angle decides.
    pub joint: String,
    /// `[lower, upper]`, rad: on the path while `lower <= angle <= upper`.
    pub range: [f64; 2],
}

/// First-order activation dynamics time constants (Millard 2012).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivationSpec {
    /// Activation time constant, s. Default 0.010.
    #[serde(default = "default_tau_act")]
    pub tau_act: f64,
    /// Deactivation time constant, s. Default 0.040.
    #[serde(default = "default_tau_deact")]
    pub tau_deact: f64,
}

/// A Hill-type strand muscle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Unique name.
    pub name: String,
    /// Peak isometric force F_max, N (> 0).
    pub max_force: f64,
    /// Optimal fibre length L_opt, m (> 0).
    pub optimal_length: f64,
    /// Tendon slack length L_slack, m (>= 0).
    pub slack_length: f64,
    /// Maximum contraction velocity in optimal lengths per second. Default 10.
    #[serde(default = "default_vmax")]
    pub max_velocity: f64,
    /// Muscle mass in kg (>= 0): the strand's own inertia (Pai 2010). Default 0.
    #[serde(default)]
    pub mass: f64,
    /// Upper strain limit of every segment (unilateral constraint). Default 1.0.
    #[serde(default = "default_strain_max")]
    pub strain_max: f64,
    /// Floor on a segment's material length as a fraction of its rest value. Default 0.05.
    #[serde(default = "default_min_segment")]
    pub min_segment_fraction: f64,
    /// Force-length curve: shortest normalised fibre length with force. Default 0.5.
    #[serde(default = "default_lmin")]
    pub fl_min: f64,
    /// Force-length curve: longest normalised fibre length with force. Default 1.6.
    #[serde(default = "default_lmax")]
    pub fl_max: f64,
    /// Force-velocity curve: force multiplier under fast lengthening. Default 1.4.
    #[serde(default = "default_fvmax")]
    pub fv_max: f64,
    /// Passive curve: passive force at `fl_max`, in units of F_max. Default 1.3.
    #[serde(default = "default_fpmax")]
    pub fp_max: f64,
    /// Tendon strain at F_max (series elastic element, van Soest and Bobbert 1993: about
    /// 0.04). Default 0: a rigid tendon. Positive: the fibre length becomes a state and the
    /// strand carries the tendon force (see [`crate::muscle_law`]); needs `slack_length > 0`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub tendon_strain: f64,
    /// Fibre damping beta (compliant tendon only), units of F_max per normalised velocity.
    /// Default 0.1 (Millard et al. 2012).
    #[serde(
        default = "crate::muscle_law::default_fibre_damping",
        skip_serializing_if = "is_default_damping"
    )]
    pub fibre_damping: f64,
    /// The muscle's curve family: `"mujoco"` (the default: MuJoCo's curves shaped by
    /// `fl_min`, `fl_max`, `fv_max`, `fp_max` and van Soest's tendon), `"millard2012"`
    /// (OpenSim's Millard2012EquilibriumMuscle default curves), `"degroote2016"` (OpenSim's
    /// DeGrooteFregly2016Muscle curves) or `"thelen2003"` (OpenSim's Thelen2003Muscle curves);
    /// see [`crate::curves`]. The loader refuses any other name.
    #[serde(default = "default_curves", skip_serializing_if = "is_default_curves")]
    pub curves: String,
    /// The shape of a `"millard2012"` muscle's active and passive force-length curves, as
    /// OpenSim's `ActiveForceLengthCurve` and `FiberForceLengthCurve` properties (the
    /// Rajagopal et al. 2016 family of models sets them per muscle); absent: OpenSim's
    /// defaults. The loader refuses it with another curve family.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub millard_curves: Option<MillardCurvesSpec>,
    /// The parameters of a `"thelen2003"` muscle's curves, as OpenSim's `Thelen2003Muscle`
    /// properties; absent: OpenSim's defaults. The loader refuses it with another curve family.
    /// A Thelen muscle's compliant tendon may have `fibre_damping` 0: OpenSim's undamped
    /// equilibrium.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thelen_curves: Option<ThelenCurvesSpec>,
    /// Pennation angle at optimal fibre length, rad, in [0, acos(0.1)): fibres of constant
    /// thickness `L_opt sin(pennation)` at an angle to the tendon, which carries `cos` of the
    /// fibre force (OpenSim's constant-thickness pennation). Default 0: fibres along the tendon.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub pennation: f64,
    /// Optional first-order activation dynamics; without it the control is the activation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub activation_dynamics: Option<ActivationSpec>,
    /// Initial activation in [0, 1]. Default 0.
    #[serde(default)]
    pub initial_activation: f64,
    /// The least activation, in [0, 1) (OpenSim's `minimum_activation` of Millard's and
    /// Thelen's muscles, 0.01 by default there): the excitation and the activation are kept in
    /// `[min_activation, 1]`. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub min_activation: f64,
    /// Nodes from origin to insertion (at least two).
    pub nodes: Vec<NodeSpec>,
    /// Free text: where the values came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// A Millard muscle's curve shape, every property optional (OpenSim's default where absent),
/// named as OpenSim names them.
///
/// ```
/// use strand_sim::spec::MillardCurvesSpec;
/// let spec: MillardCurvesSpec = serde_json::from_str(
///     r#"{"max_norm_active_fiber_length": 1.9, "strain_at_one_norm_force": 0.6}"#).unwrap();
/// let shape = spec.shape();
/// assert_eq!(shape.max_norm_active_fiber_length, 1.9);
/// // OpenSim's rule for an unset stiffness: 2 / (strain at one - strain at zero).
/// assert!((shape.stiffness_at_one_norm_force - 2.0 / 0.6).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MillardCurvesSpec {
    /// `ActiveForceLengthCurve.min_norm_active_fiber_length` (0.4441).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_norm_active_fiber_length: Option<f64>,
    /// `transition_norm_fiber_length` (0.73).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transition_norm_fiber_length: Option<f64>,
    /// `max_norm_active_fiber_length` (1.8123).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_norm_active_fiber_length: Option<f64>,
    /// `shallow_ascending_slope` (0.8616).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shallow_ascending_slope: Option<f64>,
    /// `FiberForceLengthCurve.strain_at_zero_force` (0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strain_at_zero_force: Option<f64>,
    /// `strain_at_one_norm_force` (0.7).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strain_at_one_norm_force: Option<f64>,
    /// `stiffness_at_low_force` (0.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_at_low_force: Option<f64>,
    /// `stiffness_at_one_norm_force` (2 / (strain at one - strain at zero)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_at_one_norm_force: Option<f64>,
    /// The passive curve's `curviness` (0.75).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curviness: Option<f64>,
}

impl MillardCurvesSpec {
    /// The shape: every absent property OpenSim's default (the stiffness at one normalised
    /// force from the strains, as OpenSim computes it).
    pub fn shape(&self) -> crate::curves::millard::MillardShape {
        let d = crate::curves::millard::MillardShape::default();
        let e0 = self.strain_at_zero_force.unwrap_or(d.strain_at_zero_force);
        let e1 = self
            .strain_at_one_norm_force
            .unwrap_or(d.strain_at_one_norm_force);
        crate::curves::millard::MillardShape {
            min_norm_active_fiber_length: self
                .min_norm_active_fiber_length
                .unwrap_or(d.min_norm_active_fiber_length),
            transition_norm_fiber_length: self
                .transition_norm_fiber_length
                .unwrap_or(d.transition_norm_fiber_length),
            max_norm_active_fiber_length: self
                .max_norm_active_fiber_length
                .unwrap_or(d.max_norm_active_fiber_length),
            shallow_ascending_slope: self.shallow_ascending_slope.unwrap_or(d.shallow_ascending_slope),
            strain_at_zero_force: e0,
            strain_at_one_norm_force: e1,
            stiffness_at_low_force: self.stiffness_at_low_force.unwrap_or(d.stiffness_at_low_force),
            stiffness_at_one_norm_force: self.stiffness_at_one_norm_force.unwrap_or(2.0 / (e1 - e0)),
            curviness: self.curviness.unwrap_or(d.curviness),
        }
    }
}

/// A Thelen muscle's curve parameters, every property optional (OpenSim's default where
/// absent), named as OpenSim's `Thelen2003Muscle` names them.
///
/// ```
/// use strand_sim::spec::ThelenCurvesSpec;
/// let spec: ThelenCurvesSpec = serde_json::from_str(r#"{"KshapeActive": 0.5}"#).unwrap();
/// assert_eq!(spec.shape().kshape_active, 0.5);
/// assert_eq!(spec.shape().flen, 1.4);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThelenCurvesSpec {
    /// `FmaxMuscleStrain` (0.6).
    #[serde(rename = "FmaxMuscleStrain", default, skip_serializing_if = "Option::is_none")]
    pub fmax_muscle_strain: Option<f64>,
    /// `KshapeActive` (0.45).
    #[serde(rename = "KshapeActive", default, skip_serializing_if = "Option::is_none")]
    pub kshape_active: Option<f64>,
    /// `KshapePassive` (5).
    #[serde(rename = "KshapePassive", default, skip_serializing_if = "Option::is_none")]
    pub kshape_passive: Option<f64>,
    /// `Af` (0.25).
    #[serde(rename = "Af", default, skip_serializing_if = "Option::is_none")]
    pub af: Option<f64>,
    /// `Flen` (1.4).
    #[serde(rename = "Flen", default, skip_serializing_if = "Option::is_none")]
    pub flen: Option<f64>,
    /// `fv_linear_extrap_threshold` (0.95).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fv_linear_extrap_threshold: Option<f64>,
}

impl ThelenCurvesSpec {
    /// The parameters: every absent property OpenSim's default.
    pub fn shape(&self) -> crate::curves::thelen::ThelenShape {
        let d = crate::curves::thelen::ThelenShape::default();
        crate::curves::thelen::ThelenShape {
            fmax_muscle_strain: self.fmax_muscle_strain.unwrap_or(d.fmax_muscle_strain),
            kshape_active: self.kshape_active.unwrap_or(d.kshape_active),
            kshape_passive: self.kshape_passive.unwrap_or(d.kshape_passive),
            af: self.af.unwrap_or(d.af),
            flen: self.flen.unwrap_or(d.flen),
            fv_linear_extrap_threshold: self
                .fv_linear_extrap_threshold
                .unwrap_or(d.fv_linear_extrap_threshold),
        }
    }
}

/// A named point on a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureSpec {
    /// Unique name, e.g. `"A"`.
    pub name: String,
    /// Body name.
    pub body: String,
    /// Point in the body's local frame, m.
    pub point: [f64; 2],
}

/// Solver and stabilisation settings, all with documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Treat strand forces linearly implicitly (`M + h D + h^2 K`). Default true.
    #[serde(default = "default_true")]
    pub implicit_strands: bool,
    /// Post-stabilisation projection (Cline and Pai 2003). Default true.
    #[serde(default = "default_true")]
    pub post_stabilization: bool,
    /// Maximum active-set iterations before falling back to Clarabel. Default 12.
    #[serde(default = "default_active_set_iterations")]
    pub active_set_iterations: usize,
    /// Feasibility / multiplier tolerance of the fast path (velocity units). Default 1e-10.
    #[serde(default = "default_kkt_tolerance")]
    pub kkt_tolerance: f64,
    /// Height above the ground (m) to which the friction body's lowest point must rise for a
    /// takeoff, and come back for a touchdown (the events of `ContactState`). Default 1e-4.
    /// The friction joint does not use it: it holds a point only while that point bears on
    /// the ground (docs/PHYSICS.md, the friction joint's row).
    #[serde(default = "default_liftoff_height")]
    pub liftoff_height: f64,
    /// Mass floor (kg) added to sliding/free node coordinates so the mass matrix stays positive
    /// definite for massless strands. Default 1e-3 kg (1 g: negligible beside the bodies, and
    /// enough to keep a slack massless strand's material coordinate from being flung by a
    /// constraint impulse; 1e-6 kg let it reach 114 m/s).
    #[serde(default = "default_mass_floor")]
    pub strand_mass_floor: f64,
    /// Share alpha in [0, 1] of a compliant tendon's implicit stiffness that acts on the new
    /// velocity rather than on the velocity change: the step solves
    /// `(M + h^2 K)(v_new - v) = h f - alpha h^2 K v`, a numerical damping of the tendon's
    /// stiffness (no physical viscosity). 0 is the undamped linearly implicit step, 1 the plain
    /// backward-Euler one. Default 0.2: it stops strand material sliding over a node from
    /// ringing (a mode no muscle damper reaches) within about 0.1 s while damping the body's
    /// motion on its tendons little (docs/PHYSICS.md, "Tendon stiffness damping").
    #[serde(default = "default_tendon_stiffness_damping")]
    pub tendon_stiffness_damping: f64,
}

impl Default for SolverSpec {
    fn default() -> Self {
        Self {
            implicit_strands: true,
            post_stabilization: true,
            active_set_iterations: default_active_set_iterations(),
            kkt_tolerance: default_kkt_tolerance(),
            liftoff_height: default_liftoff_height(),
            strand_mass_floor: default_mass_floor(),
            tendon_stiffness_damping: default_tendon_stiffness_damping(),
        }
    }
}

fn default_tendon_stiffness_damping() -> f64 {
    0.2
}
fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}
fn default_timestep() -> f64 {
    0.0005
}
fn default_node_kind() -> NodeKind {
    NodeKind::Attached
}
fn default_tau_act() -> f64 {
    0.010
}
fn default_tau_deact() -> f64 {
    0.040
}
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_curves() -> String {
    crate::curves::Curves::Mujoco.name().to_string()
}

fn is_default_curves(x: &str) -> bool {
    x == crate::curves::Curves::Mujoco.name()
}

fn is_default_damping(x: &f64) -> bool {
    *x == crate::muscle_law::default_fibre_damping()
}

fn default_vmax() -> f64 {
    10.0
}
fn default_strain_max() -> f64 {
    1.0
}
fn default_min_segment() -> f64 {
    0.05
}
fn default_lmin() -> f64 {
    0.5
}
fn default_lmax() -> f64 {
    1.6
}
fn default_fvmax() -> f64 {
    1.4
}
fn default_fpmax() -> f64 {
    1.3
}
fn default_true() -> bool {
    true
}
fn default_active_set_iterations() -> usize {
    12
}
fn default_kkt_tolerance() -> f64 {
    1e-10
}
fn default_liftoff_height() -> f64 {
    1e-4
}
fn default_mass_floor() -> f64 {
    1e-3
}
