//! A validated [`Model`] => an OpenSim 4 model file (`.osim`) and the notes on what it could
//! not carry over.
//!
//! What is written (the frames are those of [`crate::Tree`], computed once: a body's frame is
//! its box centre with its local axes, a hinge's frame on each side its anchor):
//!
//! - each body a `Body` with its mass, the mass centre at its origin and `Izz` our inertia
//!   (`Ixx = Iyy = Izz`, which no planar motion reads), and a `Brick` of its box to look at;
//! - each root a `PlanarJoint` to the ground (coordinates `<root>_tilt`, `<root>_tx`,
//!   `<root>_ty`: its pose), a fixed root a `WeldJoint` at its pose; each hinge a `PinJoint`
//!   whose coordinate is named after the joint, defaults to its angle in our initial pose and
//!   has our limits as its range, with a `CoordinateLimitForce` at those limits; a hinge with
//!   a `translation` a `CustomJoint` (a z rotation by its coordinate, translations along the
//!   joint frame's x and y by its functions, both joint frames turned by its `frame_angle`);
//! - each strand a `Millard2012EquilibriumMuscle` (our pennation at optimal length) with one `PathPoint` per
//!   node on the node's body (a sliding node is a path point where it sits: the path
//!   geometry is the same; a `moving` node a `MovingPathPoint`, its functions plus its point,
//!   refused with a turned `frame_angle`; a `conditional` one a `ConditionalPathPoint`); a rigid tendon is `ignore_tendon_compliance`, a model without
//!   activation dynamics `ignore_activation_dynamics`; a muscle with `"curves":
//!   "degroote2016"` a `DeGrooteFregly2016Muscle` (its curves are the engine's), any other a
//!   Millard muscle, whose default curves are the engine's for `"millard2012"` (the notes name
//!   the MuJoCo-curve muscles, whose curves differ);
//! - each ground contact point (the friction point, the contact bodies' corners) a
//!   `ContactSphere` whose lowest point in the initial pose of a level body is the point,
//!   against a `ContactHalfSpace` at y = 0, through two `HuntCrossleyForce`s (the friction
//!   point's with friction, the corners' without, as in our model); a compliant ground's
//!   spheres (`ground.hunt_crossley`) as they are, with its parameters, through one
//!   `HuntCrossleyForce` per body with spheres;
//! - each measurement point a `Marker`.
//!
//! ```
//! let model = strand_sim::Model::from_json_str(r#"{ "name": "arm", "bodies": [
//!     { "name": "upper", "mass": 1, "inertia": 0.01, "size": [0.3, 0.05], "position": [0, 1] },
//!     { "name": "fore", "mass": 1, "inertia": 0.01, "size": [0.3, 0.05] } ],
//!   "joints": [ { "name": "elbow", "parent": "upper", "child": "fore",
//!     "parent_anchor": [0.15, 0], "child_anchor": [-0.15, 0], "limits": [0, 2.5] } ] }"#).unwrap();
//! let export = jump_osim::export(&model).unwrap();
//! assert!(export.xml.contains("<PinJoint name=\"elbow\">"));
//! assert!(export.xml.contains("<Coordinate name=\"elbow\">"));
//! ```

use crate::inspect::check_paths;
use crate::xml_writer::XmlWriter;
use crate::{Error, Tree};
use strand_sim::curves::Curves;
use strand_sim::model::HuntCrossley;
use strand_sim::spec::{FunctionSpec, NodeKind};
use strand_sim::Model;

/// The radius of every exported contact sphere, m.
pub const CONTACT_SPHERE_RADIUS: f64 = 0.01;
/// Hunt-Crossley stiffness (OpenSim's plane-strain modulus, Pa) of the exported contacts: a
/// human's weight on two 1 cm spheres sinks them about 4 mm.
pub const CONTACT_STIFFNESS: f64 = 1e7;
/// Hunt-Crossley dissipation, s/m.
pub const CONTACT_DISSIPATION: f64 = 1.0;
/// Friction of the friction point's sphere: static, dynamic, viscous (SCONE's models').
pub const CONTACT_FRICTION: [f64; 3] = [0.9, 0.8, 0.6];
/// Slip speed of full static friction, m/s.
pub const CONTACT_TRANSITION_VELOCITY: f64 = 0.1;
/// `CoordinateLimitForce` stiffness per kg of the model's body mass, N m per degree per kg
/// (a 75 kg human: 750 N m/deg, so its weight on a 0.5 m lever presses a limit in by 0.5 deg).
pub const LIMIT_STIFFNESS_PER_KG: f64 = 10.0;
/// `CoordinateLimitForce` damping as a fraction of its stiffness, s (N m s/deg per N m/deg).
pub const LIMIT_DAMPING_FRACTION: f64 = 0.02;
/// `CoordinateLimitForce` transition width, degrees.
pub const LIMIT_TRANSITION_DEG: f64 = 1.0;

/// The least default activation of an exported `DeGrooteFregly2016Muscle` (OpenSim refuses
/// 0).
pub const DEGROOTE_MIN_DEFAULT_ACTIVATION: f64 = 0.01;

/// An exported model: the `.osim` text and the notes on what it does not carry over (also
/// written into the file's `<notes>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// The OpenSim model file.
    pub xml: String,
    /// What OpenSim does not represent or represents differently, one sentence each.
    pub notes: Vec<String>,
}

/// Export `model` as an OpenSim 4 model. Refused: what [`Tree::of`] refuses (loops, fixed
/// bodies that are not roots) and free strand nodes.
pub fn export(model: &Model) -> Result<Export, Error> {
    let tree = Tree::of(model)?;
    check_paths(model)?;
    for (i, m) in model.spec.muscles.iter().enumerate() {
        for (k, n) in m.nodes.iter().enumerate() {
            if n.moving.as_ref().is_some_and(|mv| mv.frame_angle != 0.0) {
                return Err(Error::Unsupported {
                    element: format!("muscles[{i}].nodes[{k}].moving"),
                    name: m.name.clone(),
                    why: "a moving node whose functions are along turned axes (frame_angle not 0) is not one OpenSim MovingPathPoint (its location functions are along the body's axes)".into(),
                });
            }
        }
    }
    let notes = notes(model);
    let mut w = XmlWriter::new();
    w.open_attrs("OpenSimDocument", &[("Version", "40000")]);
    w.open("Model", Some(model.name()));
    w.leaf(
        "credits",
        &format!(
            "Exported by jump (jump export) from the model \"{}\".{}",
            model.name(),
            model
                .spec
                .source
                .as_ref()
                .map(|s| format!(" Source: {s}"))
                .unwrap_or_default()
        ),
    );
    w.leaf("notes", &notes.join(" "));
    w.leaf_numbers("gravity", &[model.gravity[0], model.gravity[1], 0.0]);
    w.leaf("length_units", "meters");
    w.leaf("force_units", "N");
    w.open("Ground", Some("ground"));
    w.close();
    write_bodies(&mut w, model);
    write_joints(&mut w, model, &tree);
    w.open("ForceSet", Some("forceset"));
    w.open("objects", None);
    write_muscles(&mut w, model);
    write_limits(&mut w, model, &tree);
    write_contact_forces(&mut w, model);
    w.close();
    w.close();
    write_markers(&mut w, model);
    write_contact_geometry(&mut w, model);
    w.close();
    w.close();
    Ok(Export {
        xml: w.finish(),
        notes,
    })
}

/// What the file does not carry over, one sentence each.
fn notes(model: &Model) -> Vec<String> {
    let mut notes = Vec::new();
    let strand_mass: f64 = model.spec.muscles.iter().map(|m| m.mass).sum();
    if strand_mass > 0.0 {
        notes.push(format!(
            "Strand mass is not represented: OpenSim's muscle paths are massless, so the {strand_mass} kg of the strands (their inertia and weight) is missing from this model."
        ));
    }
    if !model.muscles.is_empty() {
        notes.push("Strain limits are not represented: our strands' segment strain limits (strain_max) and material-length floors (min_segment_fraction) have no OpenSim equivalent.".into());
    }
    let mujoco: Vec<&str> = model
        .muscles
        .iter()
        .filter(|m| m.params.curves == Curves::Mujoco)
        .map(|m| m.name.as_str())
        .collect();
    if !mujoco.is_empty() {
        notes.push(format!(
            "Muscle curves differ for {}: OpenSim computes Millard 2012's default active and passive force-length, force-velocity and tendon curves, where our engine uses these muscles' MuJoCo curves (fl_min, fl_max, fv_max, fp_max) and a quadratic tendon (van Soest and Bobbert 1993) of the same strain at peak force (give a muscle \"curves\": \"millard2012\" for the same curves in both).",
            mujoco.join(", ")
        ));
    }
    if model.muscles.iter().any(|m| {
        m.params.curves == Curves::DeGroote2016 && m.initial_activation < DEGROOTE_MIN_DEFAULT_ACTIVATION
    }) {
        notes.push(format!(
            "The DeGrooteFregly2016Muscles' default activation is at least {DEGROOTE_MIN_DEFAULT_ACTIVATION} (OpenSim refuses 0)."
        ));
    }
    if model
        .muscles
        .iter()
        .any(|m| m.params.curves == Curves::DeGroote2016 && m.activation_dynamics)
    {
        notes.push("Activation dynamics differ for the DeGrooteFregly2016Muscles: OpenSim smooths the switch between activation and deactivation (tanh), our engine switches at u = a.".into());
    }
    if model
        .muscles
        .iter()
        .any(|m| m.nodes.iter().any(|n| n.kind == NodeKind::Sliding))
    {
        notes.push("Sliding nodes are path points on their bodies: the path geometry is the same, but strand material sliding through them (and a tension that differs on the two sides in motion) is not represented.".into());
    }
    if model.joints.iter().any(|j| j.limits.is_some()) {
        notes.push(format!(
            "Joint limits are CoordinateLimitForces (stiffness {LIMIT_STIFFNESS_PER_KG} N m/deg per kg of body mass, damping {LIMIT_DAMPING_FRACTION} s of it, transition {LIMIT_TRANSITION_DEG} deg), where our engine's are hard unilateral constraints."
        ));
    }
    if model.rigid_ground().is_some() {
        notes.push(format!(
            "The contact models differ: our engine's ground contacts are hard unilateral constraints at the contact points and a friction point pinned horizontally while it bears; here each point is a Hunt-Crossley sphere of radius {CONTACT_SPHERE_RADIUS} m (stiffness {CONTACT_STIFFNESS:e} Pa, dissipation {CONTACT_DISSIPATION} s/m) touching y = 0 where the point does when its body is level, the friction point's with friction {}/{}/{} (static/dynamic/viscous), the others frictionless.",
            CONTACT_FRICTION[0], CONTACT_FRICTION[1], CONTACT_FRICTION[2]
        ));
    }
    notes
}

fn write_bodies(w: &mut XmlWriter, model: &Model) {
    w.open("BodySet", Some("bodyset"));
    w.open("objects", None);
    for b in &model.bodies {
        w.open("Body", Some(&b.name));
        w.open("attached_geometry", None);
        w.open("Brick", Some(&format!("{}_geom", b.name)));
        w.leaf("socket_frame", "..");
        w.leaf_numbers("half_lengths", &[0.5 * b.size[0], 0.5 * b.size[1], 0.05]);
        w.close();
        w.close();
        w.leaf_numbers("mass", &[b.mass]);
        w.leaf_numbers("mass_center", &[0.0, 0.0, 0.0]);
        w.leaf_numbers("inertia", &[b.inertia, b.inertia, b.inertia, 0.0, 0.0, 0.0]);
        w.close();
    }
    w.close();
    w.close();
}

/// One `PhysicalOffsetFrame` at `(x, y, 0)` of `parent` (an absolute component path).
fn offset_frame(w: &mut XmlWriter, name: &str, parent: &str, at: [f64; 2], angle: f64) {
    w.open("PhysicalOffsetFrame", Some(name));
    w.leaf("socket_parent", parent);
    w.leaf_numbers("translation", &[at[0], at[1], 0.0]);
    w.leaf_numbers("orientation", &[0.0, 0.0, angle]);
    w.close();
}

/// A CustomJoint's `SpatialTransform`: a rotation about z by `coordinate`, translations along
/// x and y by the functions `x` and `y` of it.
fn spatial_transform(w: &mut XmlWriter, coordinate: &str, x: &FunctionSpec, y: &FunctionSpec) {
    w.open("SpatialTransform", None);
    let axes: [(&str, &str, [f64; 3], Option<&FunctionSpec>); 6] = [
        ("rotation1", coordinate, [0.0, 0.0, 1.0], None),
        ("rotation2", "", [1.0, 0.0, 0.0], None),
        ("rotation3", "", [0.0, 1.0, 0.0], None),
        ("translation1", coordinate, [1.0, 0.0, 0.0], Some(x)),
        ("translation2", coordinate, [0.0, 1.0, 0.0], Some(y)),
        ("translation3", "", [0.0, 0.0, 1.0], None),
    ];
    for (name, coord, axis, f) in axes {
        w.open_attrs("TransformAxis", &[("name", name)]);
        w.leaf("coordinates", coord);
        w.leaf_numbers("axis", &axis);
        match (f, coord.is_empty()) {
            (Some(f), _) => function(w, f, 0.0, Some("function")),
            (None, false) => function(
                w,
                &FunctionSpec::Linear {
                    slope: 1.0,
                    intercept: 0.0,
                },
                0.0,
                Some("function"),
            ),
            (None, true) => function(w, &FunctionSpec::Constant { value: 0.0 }, 0.0, Some("function")),
        }
        w.close();
    }
    w.close();
}

/// An OpenSim function element of `f` plus `shift`.
fn function(w: &mut XmlWriter, f: &FunctionSpec, shift: f64, name: Option<&str>) {
    let shifted = |y: &[f64]| y.iter().map(|v| v + shift).collect::<Vec<f64>>();
    match f {
        FunctionSpec::Constant { value } => {
            w.open("Constant", name);
            w.leaf_numbers("value", &[value + shift]);
        }
        FunctionSpec::Linear { slope, intercept } => {
            w.open("LinearFunction", name);
            w.leaf_numbers("coefficients", &[*slope, intercept + shift]);
        }
        FunctionSpec::PiecewiseLinear { x, y } => {
            w.open("PiecewiseLinearFunction", name);
            w.leaf_numbers("x", x);
            w.leaf_numbers("y", &shifted(y));
        }
        FunctionSpec::SimmSpline { x, y } => {
            w.open("SimmSpline", name);
            w.leaf_numbers("x", x);
            w.leaf_numbers("y", &shifted(y));
        }
    }
    w.close();
}

fn coordinate(w: &mut XmlWriter, name: &str, default: f64, speed: f64, range: [f64; 2]) {
    w.open("Coordinate", Some(name));
    w.leaf_numbers("default_value", &[default]);
    w.leaf_numbers("default_speed_value", &[speed]);
    w.leaf_numbers("range", &range);
    w.leaf("clamped", "false");
    w.leaf("locked", "false");
    w.close();
}

fn write_joints(w: &mut XmlWriter, model: &Model, tree: &Tree) {
    use std::f64::consts::PI;
    w.open("JointSet", Some("jointset"));
    w.open("objects", None);
    let initial = model.initial_state();
    let (q0, v0) = (&initial.q, &initial.v);
    for &b in &tree.order {
        let body = &model.bodies[b].name;
        let body_path = format!("/bodyset/{body}");
        if let Some(j) = tree.parent_joint[b] {
            let joint = &model.joints[j];
            let parent = &model.bodies[joint.parent].name;
            let c = tree
                .coordinates
                .iter()
                .find(|c| c.kind == crate::CoordinateKind::Hinge(j))
                .expect("every joint has its coordinate");
            let moves = model.spec.joints[j].translation.as_ref();
            w.open(
                if moves.is_some() {
                    "CustomJoint"
                } else {
                    "PinJoint"
                },
                Some(&joint.name),
            );
            w.leaf("socket_parent_frame", &format!("{parent}_offset"));
            w.leaf("socket_child_frame", &format!("{body}_offset"));
            w.open("coordinates", None);
            let speed = v0[3 * joint.child + 2] - v0[3 * joint.parent + 2];
            coordinate(
                w,
                &c.name,
                c.default,
                speed,
                joint.limits.unwrap_or([-2.0 * PI, 2.0 * PI]),
            );
            w.close();
            // A translating hinge's joint frames are turned by its frame angle on both sides
            // (so its coordinate stays theta_child - theta_parent); its translations move the
            // child's frame along the parent frame's axes, as ours move the parent anchor.
            let turn = moves.map_or(0.0, |m| m.frame_angle);
            w.open("frames", None);
            offset_frame(
                w,
                &format!("{parent}_offset"),
                &format!("/bodyset/{parent}"),
                joint.parent_anchor,
                turn,
            );
            offset_frame(w, &format!("{body}_offset"), &body_path, joint.child_anchor, turn);
            w.close();
            if let Some(m) = moves {
                spatial_transform(w, &c.name, &m.x, &m.y);
            }
            w.close();
        } else if let Some(p) = model.bodies[b].fixed {
            w.open("WeldJoint", Some(&format!("ground_{body}")));
            w.leaf("socket_parent_frame", "ground_offset");
            w.leaf("socket_child_frame", &format!("{body}_offset"));
            w.open("frames", None);
            offset_frame(w, "ground_offset", "/ground", [p[0], p[1]], p[2]);
            offset_frame(w, &format!("{body}_offset"), &body_path, [0.0, 0.0], 0.0);
            w.close();
            w.close();
        } else {
            w.open("PlanarJoint", Some(&format!("ground_{body}")));
            w.leaf("socket_parent_frame", "ground_offset");
            w.leaf("socket_child_frame", &format!("{body}_offset"));
            w.open("coordinates", None);
            coordinate(
                w,
                &format!("{body}_tilt"),
                q0[3 * b + 2],
                v0[3 * b + 2],
                [-2.0 * PI, 2.0 * PI],
            );
            coordinate(w, &format!("{body}_tx"), q0[3 * b], v0[3 * b], [-100.0, 100.0]);
            coordinate(
                w,
                &format!("{body}_ty"),
                q0[3 * b + 1],
                v0[3 * b + 1],
                [-100.0, 100.0],
            );
            w.close();
            w.open("frames", None);
            offset_frame(w, "ground_offset", "/ground", [0.0, 0.0], 0.0);
            offset_frame(w, &format!("{body}_offset"), &body_path, [0.0, 0.0], 0.0);
            w.close();
            w.close();
        }
    }
    w.close();
    w.close();
}

fn write_muscles(w: &mut XmlWriter, model: &Model) {
    for m in &model.muscles {
        let p = &m.params;
        let rigid = !p.compliant_tendon();
        let degroote = p.curves == Curves::DeGroote2016;
        let thelen = p.curves == Curves::Thelen2003;
        let tag = if degroote {
            "DeGrooteFregly2016Muscle"
        } else if thelen {
            "Thelen2003Muscle"
        } else {
            "Millard2012EquilibriumMuscle"
        };
        w.open(tag, Some(&m.name));
        w.open("GeometryPath", Some("path"));
        w.open("PathPointSet", None);
        w.open("objects", None);
        let spec = model
            .spec
            .muscles
            .iter()
            .find(|s| s.name == m.name)
            .expect("the model's muscle");
        for (k, (n, ns)) in m.nodes.iter().zip(&spec.nodes).enumerate() {
            let name = format!("{}-P{}", m.name, k + 1);
            let frame = format!("/bodyset/{}", model.bodies[n.body].name);
            if let Some(mv) = &ns.moving {
                // Its location is the functions plus the node's point (`export` refuses a
                // turned frame).
                let coordinate = format!("/jointset/{0}/{0}", mv.joint);
                w.open("MovingPathPoint", Some(&name));
                w.leaf("socket_parent_frame", &frame);
                for axis in ["x", "y", "z"] {
                    w.leaf(&format!("socket_{axis}_coordinate"), &coordinate);
                }
                for (tag, f, shift) in [
                    ("x_location", &mv.x, n.point[0]),
                    ("y_location", &mv.y, n.point[1]),
                    ("z_location", &FunctionSpec::Constant { value: 0.0 }, n.z),
                ] {
                    w.open(tag, None);
                    function(w, f, shift, None);
                    w.close();
                }
                w.close();
                continue;
            }
            let tag = if ns.conditional.is_some() {
                "ConditionalPathPoint"
            } else {
                "PathPoint"
            };
            w.open(tag, Some(&name));
            w.leaf("socket_parent_frame", &frame);
            w.leaf_numbers("location", &[n.point[0], n.point[1], n.z]);
            if let Some(c) = &ns.conditional {
                w.leaf("socket_coordinate", &format!("/jointset/{0}/{0}", c.joint));
                w.leaf_numbers("range", &c.range);
            }
            w.close();
        }
        w.close();
        w.close();
        w.close();
        w.leaf_numbers("max_isometric_force", &[p.max_force]);
        w.leaf_numbers("optimal_fiber_length", &[p.optimal_length]);
        w.leaf_numbers("tendon_slack_length", &[p.slack_length]);
        w.leaf_numbers("pennation_angle_at_optimal", &[p.pennation]);
        w.leaf_numbers("max_contraction_velocity", &[p.max_velocity]);
        w.leaf_numbers("activation_time_constant", &[p.tau_act]);
        w.leaf_numbers("deactivation_time_constant", &[p.tau_deact]);
        // DeGrooteFregly2016Muscle requires a positive default activation.
        let a0 = if degroote {
            m.initial_activation.max(DEGROOTE_MIN_DEFAULT_ACTIVATION)
        } else {
            m.initial_activation
        };
        w.leaf_numbers("default_activation", &[a0]);
        w.leaf("ignore_tendon_compliance", if rigid { "true" } else { "false" });
        w.leaf(
            "ignore_activation_dynamics",
            if m.activation_dynamics { "false" } else { "true" },
        );
        if thelen {
            write_thelen(w, p);
            w.close();
            continue;
        }
        // Our rigid tendon's law has no damping; a compliant one's fibre has beta.
        w.leaf_numbers("fiber_damping", &[if rigid { 0.0 } else { p.fibre_damping }]);
        if degroote {
            if !rigid {
                w.leaf_numbers("tendon_strain_at_one_norm_force", &[p.tendon_strain]);
            }
        } else {
            w.leaf_numbers("minimum_activation", &[p.min_activation]);
            // OpenSim's damped and rigid-tendon models set the active curve's floor to 0 (the
            // curve's own default is 0.1); written so the file says what OpenSim computes.
            w.open(
                "ActiveForceLengthCurve",
                Some(&format!("{}_ActiveForceLengthCurve", m.name)),
            );
            w.leaf_numbers("minimum_value", &[0.0]);
            let shape = p.millard.shape();
            let shaped = *shape != strand_sim::curves::millard::MillardShape::default();
            if shaped {
                w.leaf_numbers(
                    "min_norm_active_fiber_length",
                    &[shape.min_norm_active_fiber_length],
                );
                w.leaf_numbers(
                    "transition_norm_fiber_length",
                    &[shape.transition_norm_fiber_length],
                );
                w.leaf_numbers(
                    "max_norm_active_fiber_length",
                    &[shape.max_norm_active_fiber_length],
                );
                w.leaf_numbers("shallow_ascending_slope", &[shape.shallow_ascending_slope]);
            }
            w.close();
            if shaped {
                w.open(
                    "FiberForceLengthCurve",
                    Some(&format!("{}_FiberForceLengthCurve", m.name)),
                );
                w.leaf_numbers("strain_at_zero_force", &[shape.strain_at_zero_force]);
                w.leaf_numbers("strain_at_one_norm_force", &[shape.strain_at_one_norm_force]);
                w.leaf_numbers("stiffness_at_low_force", &[shape.stiffness_at_low_force]);
                w.leaf_numbers(
                    "stiffness_at_one_norm_force",
                    &[shape.stiffness_at_one_norm_force],
                );
                w.leaf_numbers("curviness", &[shape.curviness]);
                w.close();
            }
            if !rigid {
                w.open(
                    "TendonForceLengthCurve",
                    Some(&format!("{}_TendonForceLengthCurve", m.name)),
                );
                w.leaf_numbers("strain_at_one_norm_force", &[p.tendon_strain]);
                w.close();
            }
        }
        w.close();
    }
}

/// A Thelen2003Muscle's own properties: its tendon's strain at F_max (OpenSim's default where
/// the tendon is rigid), its curve parameters, and OpenSim's minimum activation, which our
/// engine's Thelen force-velocity relation uses too.
fn write_thelen(w: &mut XmlWriter, p: &strand_sim::muscle_law::MuscleParams) {
    let t = &p.thelen;
    let e0 = if p.compliant_tendon() {
        p.tendon_strain
    } else {
        0.04
    };
    w.leaf_numbers("FmaxTendonStrain", &[e0]);
    w.leaf_numbers("FmaxMuscleStrain", &[t.fmax_muscle_strain]);
    w.leaf_numbers("KshapeActive", &[t.kshape_active]);
    w.leaf_numbers("KshapePassive", &[t.kshape_passive]);
    w.leaf_numbers("Af", &[t.af]);
    w.leaf_numbers("Flen", &[t.flen]);
    w.leaf_numbers("fv_linear_extrap_threshold", &[t.fv_linear_extrap_threshold]);
    w.leaf_numbers(
        "minimum_activation",
        &[strand_sim::curves::thelen::MIN_ACTIVATION],
    );
}

fn write_limits(w: &mut XmlWriter, model: &Model, tree: &Tree) {
    let stiffness = LIMIT_STIFFNESS_PER_KG * model.total_body_mass();
    for c in &tree.coordinates {
        let Some([lo, hi]) = c.limits else { continue };
        w.open("CoordinateLimitForce", Some(&format!("{}_limit", c.name)));
        w.leaf("coordinate", &c.name);
        w.leaf_numbers("upper_stiffness", &[stiffness]);
        w.leaf_numbers("upper_limit", &[hi.to_degrees()]);
        w.leaf_numbers("lower_stiffness", &[stiffness]);
        w.leaf_numbers("lower_limit", &[lo.to_degrees()]);
        w.leaf_numbers("damping", &[LIMIT_DAMPING_FRACTION * stiffness]);
        w.leaf_numbers("transition", &[LIMIT_TRANSITION_DEG]);
        w.close();
    }
}

/// The contact points: `(sphere name, body, local point)`, the friction point first (none on
/// a compliant ground: its spheres are written as they are).
fn contact_points(model: &Model) -> Vec<(String, usize, [f64; 2])> {
    let Some(g) = model.rigid_ground() else {
        return Vec::new();
    };
    let mut out = vec![(
        format!("{}_friction_point", model.bodies[g.body].name),
        g.body,
        g.point,
    )];
    for (k, &(b, c)) in g.contacts.iter().enumerate() {
        out.push((format!("{}_contact{}", model.bodies[b].name, k), b, c));
    }
    out
}

/// A compliant ground's spheres and parameters: one `HuntCrossleyForce` per body with spheres
/// (`contact_<body>`: the ground's half-space and that body's spheres, as SCONE's `foot_r` and
/// `foot_l`), so no sphere touches another body's, as in the engine.
fn write_compliant_forces(w: &mut XmlWriter, model: &Model, contact: &HuntCrossley) {
    let mut bodies: Vec<usize> = Vec::new();
    for s in &contact.spheres {
        if !bodies.contains(&s.0) {
            bodies.push(s.0);
        }
    }
    let law = ContactLaw {
        stiffness: contact.stiffness,
        dissipation: contact.dissipation,
        friction: contact.friction,
        transition_velocity: contact.transition_velocity,
    };
    for b in bodies {
        let spheres: Vec<String> = (0..contact.spheres.len())
            .filter(|&k| contact.spheres[k].0 == b)
            .map(|k| contact.names[k].clone())
            .collect();
        hunt_crossley(w, &format!("contact_{}", model.bodies[b].name), &spheres, law);
    }
}

/// The parameters of one `HuntCrossleyForce`.
#[derive(Clone, Copy)]
struct ContactLaw {
    stiffness: f64,
    dissipation: f64,
    friction: [f64; 3],
    transition_velocity: f64,
}

impl ContactLaw {
    /// The exported hard contacts' spheres, with `friction`.
    fn hard(friction: [f64; 3]) -> ContactLaw {
        ContactLaw {
            stiffness: CONTACT_STIFFNESS,
            dissipation: CONTACT_DISSIPATION,
            friction,
            transition_velocity: CONTACT_TRANSITION_VELOCITY,
        }
    }
}

/// A `HuntCrossleyForce` named `name` between the ground's half-space and `spheres`.
fn hunt_crossley(w: &mut XmlWriter, name: &str, spheres: &[String], law: ContactLaw) {
    w.open("HuntCrossleyForce", Some(name));
    w.open(
        "HuntCrossleyForce::ContactParametersSet",
        Some("contact_parameters"),
    );
    w.open("objects", None);
    w.open("HuntCrossleyForce::ContactParameters", None);
    let mut geometry = vec!["ground_plane".to_string()];
    geometry.extend(spheres.iter().cloned());
    w.leaf("geometry", &geometry.join(" "));
    w.leaf_numbers("stiffness", &[law.stiffness]);
    w.leaf_numbers("dissipation", &[law.dissipation]);
    w.leaf_numbers("static_friction", &[law.friction[0]]);
    w.leaf_numbers("dynamic_friction", &[law.friction[1]]);
    w.leaf_numbers("viscous_friction", &[law.friction[2]]);
    w.close();
    w.close();
    w.close();
    w.leaf_numbers("transition_velocity", &[law.transition_velocity]);
    w.close();
}

fn write_contact_forces(w: &mut XmlWriter, model: &Model) {
    if let Some(c) = model.ground.as_ref().and_then(|g| g.compliant.as_ref()) {
        write_compliant_forces(w, model, c);
        return;
    }
    let points = contact_points(model);
    if points.is_empty() {
        return;
    }
    hunt_crossley(
        w,
        "contact_friction_point",
        &[points[0].0.clone()],
        ContactLaw::hard(CONTACT_FRICTION),
    );
    let rest: Vec<String> = points[1..].iter().map(|p| p.0.clone()).collect();
    if !rest.is_empty() {
        hunt_crossley(w, "contact_corners", &rest, ContactLaw::hard([0.0, 0.0, 0.0]));
    }
}

fn write_contact_geometry(w: &mut XmlWriter, model: &Model) {
    let points = contact_points(model);
    let compliant = model.ground.as_ref().and_then(|g| g.compliant.as_ref());
    if points.is_empty() && compliant.is_none() {
        return;
    }
    w.open("ContactGeometrySet", Some("contactgeometryset"));
    w.open("objects", None);
    w.open("ContactHalfSpace", Some("ground_plane"));
    w.leaf("socket_frame", "/ground");
    w.leaf_numbers("location", &[0.0, 0.0, 0.0]);
    // The half-space's x > 0 side is solid; turned by -90 degrees about z it is y < 0.
    w.leaf_numbers("orientation", &[0.0, 0.0, -std::f64::consts::FRAC_PI_2]);
    w.close();
    for (name, b, point) in &points {
        // The centre one radius inside the body along its local y: the lowest point of the
        // sphere is the contact point while the body is level.
        let inward = if point[1] > 0.0 { -1.0 } else { 1.0 };
        w.open("ContactSphere", Some(name));
        w.leaf("socket_frame", &format!("/bodyset/{}", model.bodies[*b].name));
        w.leaf_numbers(
            "location",
            &[point[0], point[1] + inward * CONTACT_SPHERE_RADIUS, 0.0],
        );
        w.leaf_numbers("orientation", &[0.0, 0.0, 0.0]);
        w.leaf_numbers("radius", &[CONTACT_SPHERE_RADIUS]);
        w.close();
    }
    for (k, &(b, centre, radius)) in compliant.iter().flat_map(|c| c.spheres.iter().enumerate()) {
        let name = &compliant.map_or(&[][..], |c| &c.names[..])[k];
        w.open("ContactSphere", Some(name));
        w.leaf("socket_frame", &format!("/bodyset/{}", model.bodies[b].name));
        w.leaf_numbers("location", &[centre[0], centre[1], 0.0]);
        w.leaf_numbers("orientation", &[0.0, 0.0, 0.0]);
        w.leaf_numbers("radius", &[radius]);
        w.close();
    }
    w.close();
    w.close();
}

fn write_markers(w: &mut XmlWriter, model: &Model) {
    if model.measures.is_empty() {
        return;
    }
    w.open("MarkerSet", Some("markerset"));
    w.open("objects", None);
    for ms in &model.measures {
        w.open("Marker", Some(&ms.name));
        w.leaf(
            "socket_parent_frame",
            &format!("/bodyset/{}", model.bodies[ms.body].name),
        );
        w.leaf_numbers("location", &[ms.point[0], ms.point[1], 0.0]);
        w.close();
    }
    w.close();
    w.close();
}
