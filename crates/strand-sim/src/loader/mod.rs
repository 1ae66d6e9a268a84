//! Model file (JSON) => validated [`Model`]: the loader. [`Model::from_spec`] is the list of
//! its build steps, in the order their errors are reported: the world (gravity, time step),
//! bodies, joints, the initial pose (bodies placed through their joints, joint gaps and
//! limits checked), the ground, muscles (with the strand coordinates of the DOF layout),
//! measures, solver settings, the model-wide layout (`Model::layout`: row counts, segment
//! flags, the constant mass and force), and the initial-state check (`crate::initial`).
//!
//! `checks.rs` holds the value checks and the error constructor, `json_text.rs` finds a
//! validation error's line and column in the JSON text and reads model files.

mod checks;
pub(crate) mod json_text;

use crate::curves::Curves;
use crate::error::ModelError;
use crate::functions::Function;
use crate::geometry::{pose_point, rotate_sc};
use crate::model::{
    Body, Ground, HuntCrossley, Joint, Layout, Measure, Model, Muscle, Node, NodeCondition, NodeMotion,
    Translation, MAX_ANIMAL_LENGTH, MAX_COORDINATE,
};
use crate::muscle_law::MuscleParams;
use crate::spec::{FunctionSpec, HuntCrossleySpec, ModelSpec, MuscleSpec, NodeKind, SolverSpec};
use checks::{
    body_chain, check_angle, check_body_units, check_finite, check_muscle_length, check_nonneg,
    check_positive, find, invalid,
};
use json_text::{locate, non_finite_literal, read_model_text};
use std::path::Path;

impl Model {
    /// Parse and validate a model from a JSON string. A JSON error names the line, the column
    /// and the JSON path of the offending value (e.g. `muscles[2] "M3".max_force`).
    ///
    /// A value error (a missing body, a negative mass) names the line and column of the value
    /// too, and a literal `NaN` or `Infinity` (which JSON does not have) is named as such.
    pub fn from_json_str(json: &str) -> Result<Model, ModelError> {
        Model::from_json_str_with(json, |_| {})
    }

    /// [`Model::from_json_str`] with `adjust` applied to the parsed spec before it is
    /// validated (a caller's override of a field, such as a command-line flag); errors still
    /// name the line and column of the text.
    ///
    /// ```
    /// use strand_sim::Model;
    ///
    /// let json = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/fish.json")).unwrap();
    /// let model = Model::from_json_str_with(&json, |spec| spec.starts_airborne = true).unwrap();
    /// assert!(model.spec.starts_airborne);
    /// ```
    pub fn from_json_str_with(json: &str, adjust: impl FnOnce(&mut ModelSpec)) -> Result<Model, ModelError> {
        let mut spec: ModelSpec = crate::error::parse_json(json).map_err(|mut failure| {
            if let Some(word) = non_finite_literal(json, failure.line, failure.column) {
                failure.message = format!("`{word}` is not a number in JSON");
                failure.fix = "write a finite number (JSON has no NaN or infinity)".into();
            }
            ModelError::Json {
                origin: "<model>".into(),
                failure,
            }
        })?;
        adjust(&mut spec);
        Model::from_spec(spec).map_err(|e| match e {
            ModelError::Invalid {
                origin,
                location,
                problem,
                fix,
            } => {
                let location = match locate(json, &location) {
                    Some((line, column)) => format!("line {line}, column {column}: {location}"),
                    None => location,
                };
                ModelError::Invalid {
                    origin,
                    location,
                    problem,
                    fix,
                }
            }
            other => other,
        })
    }

    /// Load and validate a model file; errors name the file. Files larger than
    /// [`MAX_MODEL_FILE_BYTES`](crate::model::MAX_MODEL_FILE_BYTES) are refused (a model file is a few tens of kB).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        Model::from_file_with(path, |_| {})
    }

    /// [`Model::from_file`] with `adjust` applied to the parsed spec before it is validated
    /// (see [`Model::from_json_str_with`]).
    pub fn from_file_with(
        path: impl AsRef<Path>,
        adjust: impl FnOnce(&mut ModelSpec),
    ) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text = read_model_text(path)?;
        Model::from_json_str_with(&text, adjust).map_err(|e| e.with_origin(&path.display().to_string()))
    }

    /// Validate a parsed spec: the build steps in order, each refusing what it cannot build
    /// with an error that names the item, the field and the fix.
    pub fn from_spec(spec: ModelSpec) -> Result<Model, ModelError> {
        check_world(&spec)?;
        let names: Vec<&str> = spec.bodies.iter().map(|b| b.name.as_str()).collect();
        let mut bodies = build_bodies(&spec, &names)?;
        let joints = build_joints(&spec, &names)?;
        let poses = place_bodies(&spec, &mut bodies, &joints)?;
        let ground = build_ground(&spec, &names, &bodies, &poses)?;
        let strands = build_muscles(&spec, &names, &joints, &poses)?;
        let measures = build_measures(&spec, &names)?;
        check_poses(&spec, &names)?;
        check_curriculum(&spec)?;
        if spec.standing && (spec.starts_airborne || spec.ground.is_none()) {
            return Err(invalid(
                "standing",
                "a standing jump keeps its feet on the ground until its takeoff, but the model \
                 has no ground or starts in the air (starts_airborne): every rollout would be a fall",
                "remove \"standing\", or give the model a ground it stands on",
            ));
        }
        check_solver(&spec.solver)?;
        let (q0, v0) = initial_coordinates(&spec, &poses, &strands);
        let layout = Layout::new(
            &spec,
            &bodies,
            &joints,
            ground.as_ref().filter(|g| g.rigid()),
            &strands.muscles,
            strands.n_dof,
        );
        let model = Model {
            gravity: spec.gravity,
            timestep: spec.timestep,
            solver: spec.solver.clone(),
            spec,
            bodies,
            joints,
            ground,
            muscles: strands.muscles,
            measures,
            n_dof: strands.n_dof,
            n_segments: strands.n_segments,
            n_nodes: strands.n_nodes,
            q0,
            v0,
            layout,
        };
        check_initial_state(&model)?;
        Ok(model)
    }
}

/// Gravity and time step finite and plausible; at least one body.
fn check_world(spec: &ModelSpec) -> Result<(), ModelError> {
    check_finite("model", "gravity", &spec.gravity)?;
    check_positive("model", "timestep", spec.timestep)?;
    if spec.timestep > 0.05 {
        return Err(invalid(
            "timestep",
            format!("{} s is too large for a stable step", spec.timestep),
            "use a time step of at most 0.05 s (default 0.0005)",
        ));
    }
    if spec.bodies.is_empty() {
        return Err(invalid(
            "bodies",
            "the model has no bodies",
            "add at least one body",
        ));
    }
    Ok(())
}

/// Bodies, each checked (unique name, positive mass, inertia and size, finite pose and
/// velocity); `fixed` is set by [`place_bodies`].
fn build_bodies(spec: &ModelSpec, names: &[&str]) -> Result<Vec<Body>, ModelError> {
    let mut bodies = Vec::with_capacity(spec.bodies.len());
    for (i, b) in spec.bodies.iter().enumerate() {
        let loc = format!("bodies[{i}] \"{}\"", b.name);
        if names[..i].contains(&b.name.as_str()) {
            return Err(invalid(
                &loc,
                "duplicate body name",
                "give every body a unique name",
            ));
        }
        check_positive(&loc, "mass", b.mass)?;
        check_positive(&loc, "inertia", b.inertia)?;
        check_positive(&loc, "size[0]", b.size[0])?;
        check_positive(&loc, "size[1]", b.size[1])?;
        check_finite(&loc, "angle", &[b.angle])?;
        check_angle(&loc, "angle", b.angle)?;
        if !b.fixed {
            check_body_units(&loc, b.mass, b.size)?;
        }
        check_finite(&loc, "velocity", &b.velocity)?;
        if let Some(p) = b.position {
            check_finite(&loc, "position", &p)?;
        }
        let (hx, hy) = (0.5 * b.size[0], 0.5 * b.size[1]);
        bodies.push(Body {
            name: b.name.clone(),
            mass: b.mass,
            inertia: b.inertia,
            size: b.size,
            corners: [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]],
            fixed: None,
        });
    }
    Ok(bodies)
}

/// Joints, each checked (unique name, two different existing bodies, finite anchors, ordered
/// limits).
fn build_joints(spec: &ModelSpec, names: &[&str]) -> Result<Vec<Joint>, ModelError> {
    let mut joints = Vec::with_capacity(spec.joints.len());
    for (i, j) in spec.joints.iter().enumerate() {
        let loc = format!("joints[{i}] \"{}\"", j.name);
        if spec.joints[..i].iter().any(|o| o.name == j.name) {
            return Err(invalid(
                &loc,
                "duplicate joint name",
                "give every joint a unique name",
            ));
        }
        let parent = find(names, &j.parent, format!("{loc}.parent"), "body")?;
        let child = find(names, &j.child, format!("{loc}.child"), "body")?;
        if parent == child {
            return Err(invalid(
                format!("{loc}.child"),
                format!("joint joins body \"{}\" to itself", j.parent),
                "set parent and child to two different bodies",
            ));
        }
        check_finite(&loc, "parent_anchor", &j.parent_anchor)?;
        check_finite(&loc, "child_anchor", &j.child_anchor)?;
        if let Some([lo, hi]) = j.limits {
            check_finite(&loc, "limits", &[lo, hi])?;
            check_angle(&loc, "limits[0]", lo)?;
            check_angle(&loc, "limits[1]", hi)?;
            if lo > hi {
                return Err(invalid(
                    format!("{loc}.limits"),
                    format!("lower limit {lo} is above upper limit {hi}"),
                    "write limits as [lower, upper] in rad",
                ));
            }
        }
        let translation = match &j.translation {
            None => None,
            Some(t) => {
                let tloc = format!("{loc}.translation");
                check_finite(&tloc, "frame_angle", &[t.frame_angle])?;
                Some(translation(&tloc, t.frame_angle, &t.x, &t.y)?)
            }
        };
        joints.push(Joint {
            name: j.name.clone(),
            parent,
            child,
            parent_anchor: j.parent_anchor,
            child_anchor: j.child_anchor,
            limits: j.limits,
            translation,
        });
    }
    Ok(joints)
}

/// The functions `x` and `y` of a moving point at `loc` (a joint's translation, a node's
/// motion), checked and built.
fn translation(
    loc: &str,
    frame_angle: f64,
    x: &FunctionSpec,
    y: &FunctionSpec,
) -> Result<Translation, ModelError> {
    let build = |axis: &str, f: &FunctionSpec| {
        Function::new(f).map_err(|e| {
            invalid(
                format!("{loc}.{axis}.{}", e.field),
                e.problem,
                "give finite values, and knots that increase strictly with one value each",
            )
        })
    };
    let (fx, fy) = (build("x", x)?, build("y", y)?);
    // A point that moves farther than any body is long is a unit mistake (mm for m).
    for (axis, f) in [("x", &fx), ("y", &fy)] {
        let knots: &[f64] = match f {
            Function::Spline { x, .. } | Function::PiecewiseLinear { x, .. } => x,
            _ => &[0.0],
        };
        if let Some(v) = knots
            .iter()
            .map(|&t| f.eval(t).0)
            .find(|v| !(v.abs() <= MAX_ANIMAL_LENGTH))
        {
            return Err(invalid(
                format!("{loc}.{axis}"),
                format!("the point moves by {v} m, more than any body is long ({MAX_ANIMAL_LENGTH} m)"),
                "give the move in m (not mm), as a function of the joint angle in rad",
            ));
        }
    }
    Ok(Translation {
        frame: frame_angle.sin_cos(),
        x: fx,
        y: fy,
    })
}

/// The initial pose of every body, in file order: its own position, or placed from an earlier
/// body through a joint; fixed bodies get their pose. Every joint's anchors must meet and its
/// angle lie within its limits.
fn place_bodies(
    spec: &ModelSpec,
    bodies: &mut [Body],
    joints: &[Joint],
) -> Result<Vec<[f64; 3]>, ModelError> {
    let nb = bodies.len();
    let mut poses: Vec<Option<[f64; 3]>> = vec![None; nb];
    for (i, b) in spec.bodies.iter().enumerate() {
        if let Some(p) = b.position {
            poses[i] = Some([p[0], p[1], b.angle]);
            continue;
        }
        let j = joints.iter().find(|j| j.child == i && poses[j.parent].is_some());
        let Some(j) = j else {
            return Err(invalid(
                format!("bodies[{i}] \"{}\".position", b.name),
                "no position given and no joint places this body from an earlier body",
                "give the body a position, or list its parent body (in a joint where this body is the child) before it",
            ));
        };
        let pp = poses[j.parent].expect("checked above");
        let a = pose_point(pp, j.parent_anchor_at(b.angle - pp[2]));
        let d = rotate_sc(b.angle.sin_cos(), j.child_anchor);
        poses[i] = Some([a[0] - d[0], a[1] - d[1], b.angle]);
    }
    let poses: Vec<[f64; 3]> = poses.into_iter().map(|p| p.expect("all placed")).collect();
    for (i, p) in poses.iter().enumerate() {
        if !p.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
            return Err(invalid(
                format!("bodies[{i}] \"{}\"", spec.bodies[i].name),
                format!("the initial pose {p:?} is not finite or beyond {MAX_COORDINATE:e} m"),
                "use positions, anchors and angles of a plausible size (SI units: m, rad)",
            ));
        }
    }
    for (i, b) in spec.bodies.iter().enumerate() {
        if b.fixed {
            bodies[i].fixed = Some(poses[i]);
        }
    }
    for (i, j) in joints.iter().enumerate() {
        let a = pose_point(
            poses[j.parent],
            j.parent_anchor_at(poses[j.child][2] - poses[j.parent][2]),
        );
        let b = pose_point(poses[j.child], j.child_anchor);
        let gap = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        // `!(a <= b)` so that a NaN also fails.
        if !(gap <= 1e-6) {
            return Err(invalid(
                format!("joints[{i}] \"{}\"", j.name),
                format!("the anchors are {gap:.6} m apart in the initial pose"),
                format!(
                    "omit bodies \"{}\".position so it is placed from this joint, or fix the anchors",
                    bodies[j.child].name
                ),
            ));
        }
        if let Some([lo, hi]) = j.limits {
            let ang = poses[j.child][2] - poses[j.parent][2];
            if !(ang >= lo - 1e-9 && ang <= hi + 1e-9) {
                return Err(invalid(
                    format!("joints[{i}] \"{}\".limits", j.name),
                    format!("initial joint angle {ang:.4} rad lies outside [{lo}, {hi}]"),
                    "widen the limits or change the bodies' initial angles",
                ));
            }
        }
    }
    Ok(poses)
}

/// The ground: the friction body and point, the contact corners (none below the ground at the
/// start).
fn build_ground(
    spec: &ModelSpec,
    names: &[&str],
    bodies: &[Body],
    poses: &[[f64; 3]],
) -> Result<Option<Ground>, ModelError> {
    let nb = bodies.len();
    let ground = match &spec.ground {
        None => None,
        Some(g) => {
            let body = find(names, &g.friction_body, "ground.friction_body".into(), "body")?;
            check_finite("ground", "friction_point", &g.friction_point)?;
            let contact_bodies: Vec<usize> = match &g.contact_bodies {
                None => (0..nb).collect(),
                Some(list) => {
                    let mut v = Vec::new();
                    for (k, n) in list.iter().enumerate() {
                        let b = find(names, n, format!("ground.contact_bodies[{k}]"), "body")?;
                        if v.contains(&b) {
                            return Err(invalid(
                                format!("ground.contact_bodies[{k}]"),
                                format!("body \"{n}\" is listed twice"),
                                "list every contact body once",
                            ));
                        }
                        v.push(b);
                    }
                    v
                }
            };
            let mut contacts = Vec::new();
            for &b in &contact_bodies {
                for c in bodies[b].corners {
                    let same = b == body
                        && (c[0] - g.friction_point[0]).abs() < 1e-12
                        && (c[1] - g.friction_point[1]).abs() < 1e-12;
                    if !same {
                        contacts.push((b, c));
                    }
                }
            }
            let compliant = match &g.hunt_crossley {
                None => None,
                Some(hc) => Some(build_hunt_crossley(hc, names, bodies, body, poses)?),
            };
            // On a compliant ground the spheres touch it, not the corners or the friction
            // point: the bodies with spheres are exempt from the corner checks.
            let sphere_bodies: Vec<usize> = compliant
                .iter()
                .flat_map(|c| c.spheres.iter().map(|s| s.0))
                .collect();
            if compliant.is_none() {
                for &(b, c) in &contacts {
                    let p = pose_point(poses[b], c);
                    if !(p[1] >= -1e-6) {
                        return Err(invalid(
                            format!("bodies \"{}\"", bodies[b].name),
                            format!("a corner starts {:.6} m below the ground (y = 0)", -p[1]),
                            "raise the root body's position so no contact corner is below y = 0",
                        ));
                    }
                }
                let fp = pose_point(poses[body], g.friction_point);
                if !(fp[1] >= -1e-6) {
                    return Err(invalid(
                        "ground.friction_point",
                        format!("the friction point starts {:.6} m below the ground", -fp[1]),
                        "raise the model or move the friction point to the body's bottom edge",
                    ));
                }
            }
            check_bodies_above_ground(spec, bodies, poses, &sphere_bodies)?;
            // The foot's lowest point: its spheres' on a compliant ground, else its corners'.
            let foot = match &compliant {
                Some(c) => c
                    .spheres
                    .iter()
                    .filter(|s| s.0 == body)
                    .map(|&(b, centre, r)| pose_point(poses[b], centre)[1] - r)
                    .fold(f64::INFINITY, f64::min),
                None => contacts
                    .iter()
                    .filter(|&&(b, _)| b == body)
                    .map(|&(b, c)| pose_point(poses[b], c)[1])
                    .fold(pose_point(poses[body], g.friction_point)[1], f64::min),
            };
            let tol = spec.solver.liftoff_height;
            if !spec.starts_airborne && foot > tol {
                return Err(invalid(
                    "ground.friction_body",
                    format!(
                        "the model starts in the air: the friction body \"{}\"'s lowest point is {foot:.6} m above the ground (y = 0), above the takeoff height solver.liftoff_height {tol} m, so every rollout would count a takeoff at its first step",
                        bodies[body].name
                    ),
                    "lower the root body's position so the friction body stands on y = 0, or set \"starts_airborne\": true at the model's top level if it starts in the air on purpose (a drop jump)",
                ));
            }
            let mut more = Vec::new();
            for (k, n) in g.more_friction_bodies.iter().enumerate() {
                let field = format!("ground.more_friction_bodies[{k}]");
                let b = find(names, n, field.clone(), "body")?;
                if b == body || more.contains(&b) {
                    return Err(invalid(
                        field,
                        format!("body \"{n}\" is the friction body or listed twice"),
                        "list each other foot once, not the friction body",
                    ));
                }
                if !contacts.iter().any(|&(cb, _)| cb == b) {
                    return Err(invalid(
                        field,
                        format!("body \"{n}\" is not a contact body, so it never bears on the ground"),
                        "add it to ground.contact_bodies, or leave it out",
                    ));
                }
                more.push(b);
            }
            Some(Ground {
                body,
                point: g.friction_point,
                contacts,
                more,
                compliant,
            })
        }
    };
    Ok(ground)
}

/// `ground.hunt_crossley`: the parameters checked, the spheres' bodies found (at least one
/// sphere on the friction body `foot`, whose spheres tell takeoff and touchdown), no sphere
/// starting sunk deeper than half its radius.
fn build_hunt_crossley(
    hc: &HuntCrossleySpec,
    names: &[&str],
    bodies: &[Body],
    foot: usize,
    poses: &[[f64; 3]],
) -> Result<HuntCrossley, ModelError> {
    let loc = "ground.hunt_crossley";
    check_positive(loc, "stiffness", hc.stiffness)?;
    check_positive(loc, "transition_velocity", hc.transition_velocity)?;
    for (field, v) in [
        ("dissipation", hc.dissipation),
        ("static_friction", hc.static_friction),
        ("dynamic_friction", hc.dynamic_friction),
        ("viscous_friction", hc.viscous_friction),
    ] {
        check_nonneg(loc, field, v)?;
    }
    if hc.spheres.is_empty() {
        return Err(invalid(
            format!("{loc}.spheres"),
            "is empty: nothing would touch the ground",
            "list the contact spheres (name, body, centre, radius)",
        ));
    }
    let mut spheres = Vec::new();
    for (k, sp) in hc.spheres.iter().enumerate() {
        let at = format!("{loc}.spheres[{k}]");
        if sp.name.trim().is_empty() || hc.spheres[..k].iter().any(|o| o.name == sp.name) {
            return Err(invalid(
                format!("{at}.name"),
                format!("\"{}\" is empty or another sphere's name", sp.name),
                "give each sphere a name of its own",
            ));
        }
        let b = find(names, &sp.body, format!("{at}.body"), "body")?;
        check_finite(&at, "centre", &sp.centre)?;
        check_positive(&at, "radius", sp.radius)?;
        let depth = sp.radius - pose_point(poses[b], sp.centre)[1];
        if depth > 0.5 * sp.radius {
            return Err(invalid(
                at,
                format!(
                    "sphere \"{}\" starts {depth:.4} m deep in the ground, more than half its radius {}",
                    sp.name, sp.radius
                ),
                "raise the root body's position so the spheres touch the ground (y = radius at their centres)",
            ));
        }
        spheres.push((b, sp.centre, sp.radius));
    }
    if !spheres.iter().any(|s| s.0 == foot) {
        return Err(invalid(
            format!("{loc}.spheres"),
            format!(
                "no sphere is on the friction body \"{}\", whose spheres tell takeoff and touchdown",
                bodies[foot].name
            ),
            "put a sphere on ground.friction_body, or name a body with spheres there",
        ));
    }
    Ok(HuntCrossley::new(
        hc.stiffness,
        hc.dissipation,
        [hc.static_friction, hc.dynamic_friction, hc.viscous_friction],
        hc.transition_velocity,
        spheres,
        hc.spheres.iter().map(|s| s.name.clone()).collect(),
    ))
}

/// No body that moves starts below the ground, contact body or not: a body that is not a
/// contact body passes through the ground, and one that starts below it makes every height
/// measured on it negative.
fn check_bodies_above_ground(
    spec: &ModelSpec,
    bodies: &[Body],
    poses: &[[f64; 3]],
    exempt: &[usize],
) -> Result<(), ModelError> {
    for (i, b) in bodies.iter().enumerate() {
        if b.fixed.is_some() || exempt.contains(&i) {
            continue;
        }
        let lowest = b
            .corners
            .iter()
            .map(|&c| pose_point(poses[i], c)[1])
            .fold(f64::INFINITY, f64::min);
        if !(lowest >= -1e-6) {
            return Err(invalid(
                format!("bodies[{i}] \"{}\"", b.name),
                format!(
                    "the body starts below the ground: its lowest corner is {:.6} m below y = 0 (its centre at y = {:.6} m)",
                    -lowest, poses[i][1]
                ),
                if spec.bodies[i].position.is_some() {
                    "raise its position, or change its angle, so the whole body starts at y >= 0"
                } else {
                    "change its angle or its joint's anchors (it is placed from its joint), or raise the root body, so the whole body starts at y >= 0"
                },
            ));
        }
    }
    Ok(())
}

/// The muscles and the strand coordinates they add to the DOF layout.
struct Strands {
    muscles: Vec<Muscle>,
    /// Generalised coordinates, bodies' and strands'.
    n_dof: usize,
    n_segments: usize,
    n_nodes: usize,
    /// Initial values of the strand coordinates (after the bodies' in `q`).
    extra_q: Vec<f64>,
}

/// Muscles, each checked (its law's parameters, its nodes, its sliding nodes on the bodies it
/// crosses, a positive rest length), with the strand coordinates of the DOF layout
/// `s per sliding node | (x, y) per free node` after the bodies' `3 nb`.
fn build_muscles(
    spec: &ModelSpec,
    names: &[&str],
    joints: &[Joint],
    poses: &[[f64; 3]],
) -> Result<Strands, ModelError> {
    let nb = poses.len();
    let mut n_dof = 3 * nb;
    let mut muscles = Vec::with_capacity(spec.muscles.len());
    let mut n_segments = 0;
    let mut n_nodes = 0;
    let mut extra_q: Vec<f64> = Vec::new();
    for (i, m) in spec.muscles.iter().enumerate() {
        let loc = format!("muscles[{i}] \"{}\"", m.name);
        if spec.muscles[..i].iter().any(|o| o.name == m.name) {
            return Err(invalid(
                &loc,
                "duplicate muscle name",
                "give every muscle a unique name",
            ));
        }
        let (tau_act, tau_deact, dynamics) = check_muscle_law(&loc, m)?;
        let curves = check_curves(&loc, m)?;
        let millard = check_millard_curves(&loc, m, curves)?;
        let thelen = check_thelen_curves(&loc, m, curves)?;
        let nodes = build_nodes(&loc, m, names, joints, poses, &mut n_dof, &mut extra_q)?;
        check_sliding_nodes(&loc, &nodes, nb, joints, names)?;
        let varying_path = nodes
            .iter()
            .any(|n| n.moving.is_some() || n.conditional.is_some());
        if let Some(k) = m.nodes.iter().position(|n| n.z != 0.0).filter(|_| m.mass != 0.0) {
            return Err(invalid(
                format!("{loc}.nodes[{k}].z"),
                format!(
                    "a node out of the plane (z {} m) must be on a massless strand, this one has {} kg",
                    m.nodes[k].z, m.mass
                ),
                "set the muscle's mass to 0 (OpenSim's paths are massless), or drop `z`",
            ));
        }
        if varying_path && m.mass != 0.0 {
            return Err(invalid(
                format!("{loc}.mass"),
                format!(
                    "a strand with moving or conditional nodes must be massless, this one has {} kg",
                    m.mass
                ),
                "set the muscle's mass to 0 (OpenSim's paths are massless), or drop `moving` and `conditional`",
            ));
        }
        let rest_length = nodes.last().map(|n| n.s0).unwrap_or(0.0) - nodes[0].s0;
        if !(rest_length.is_finite() && rest_length > 0.0) {
            return Err(invalid(
                format!("{loc}.nodes"),
                format!("the strand's rest length {rest_length} is not a finite positive length"),
                "give material coordinates `s` of a plausible size (m), or omit them",
            ));
        }
        let params = MuscleParams {
            max_force: m.max_force,
            optimal_length: m.optimal_length,
            slack_length: m.slack_length,
            rest_length,
            max_velocity: m.max_velocity,
            fl_min: m.fl_min,
            fl_max: m.fl_max,
            fv_max: m.fv_max,
            fp_max: m.fp_max,
            tau_act,
            tau_deact,
            min_activation: m.min_activation,
            tendon_strain: m.tendon_strain,
            fibre_damping: m.fibre_damping,
            curves,
            pennation: m.pennation,
            millard,
            thelen,
        };
        muscles.push(Muscle {
            name: m.name.clone(),
            params,
            mass_per_length: m.mass / rest_length,
            strain_max: m.strain_max,
            min_segment_fraction: m.min_segment_fraction,
            activation_dynamics: dynamics,
            initial_activation: m.initial_activation,
            first_segment: n_segments,
            first_node: n_nodes,
            varying_path,
            nodes,
        });
        n_segments += m.nodes.len() - 1;
        n_nodes += m.nodes.len();
    }
    Ok(Strands {
        muscles,
        n_dof,
        n_segments,
        n_nodes,
        extra_q,
    })
}

/// The muscle's Millard curve shape: only with the `millard2012` family, every property within
/// OpenSim's conditions.
fn check_millard_curves(
    loc: &str,
    m: &MuscleSpec,
    curves: Curves,
) -> Result<crate::curves::millard::MillardRef, ModelError> {
    let Some(spec) = &m.millard_curves else {
        return Ok(Default::default());
    };
    if curves != Curves::Millard2012 {
        return Err(invalid(
            format!("{loc}.millard_curves"),
            format!(
                "millard_curves shapes the \"millard2012\" curves only, but the muscle's curves are \"{}\"",
                curves.name()
            ),
            "remove millard_curves, or use \"curves\": \"millard2012\"",
        ));
    }
    crate::curves::millard::MillardRef::new(&spec.shape()).map_err(|(field, why)| {
        invalid(
            format!("{loc}.millard_curves.{field}"),
            why,
            "give a value within OpenSim's range for that property, or leave it out for OpenSim's default",
        )
    })
}

/// The muscle's Thelen curve parameters: only with the `thelen2003` family, each within what
/// OpenSim's model can use.
fn check_thelen_curves(
    loc: &str,
    m: &MuscleSpec,
    curves: Curves,
) -> Result<crate::curves::thelen::ThelenShape, ModelError> {
    let Some(spec) = &m.thelen_curves else {
        return Ok(Default::default());
    };
    if curves != Curves::Thelen2003 {
        return Err(invalid(
            format!("{loc}.thelen_curves"),
            format!(
                "thelen_curves shapes the \"thelen2003\" curves only, but the muscle's curves are \"{}\"",
                curves.name()
            ),
            "remove thelen_curves, or use \"curves\": \"thelen2003\"",
        ));
    }
    let shape = spec.shape();
    shape.check().map_err(|(field, why)| {
        invalid(
            format!("{loc}.thelen_curves.{field}"),
            why,
            "give a value OpenSim's Thelen2003Muscle accepts, or leave it out for OpenSim's default",
        )
    })?;
    Ok(shape)
}

/// The muscle's curve family: a known name, and the MuJoCo curves' shape parameters left at
/// their defaults when another family is picked (they would be silently ignored).
fn check_curves(loc: &str, m: &MuscleSpec) -> Result<Curves, ModelError> {
    let Some(curves) = Curves::from_name(&m.curves) else {
        return Err(invalid(
            format!("{loc}.curves"),
            format!("unknown curve family \"{}\"", crate::error::one_line(&m.curves)),
            format!("use one of {}", Curves::names()),
        ));
    };
    let max_pennation = crate::muscle_law::MIN_COS_PENNATION.acos();
    if !(m.pennation.is_finite() && (0.0..max_pennation).contains(&m.pennation)) {
        return Err(invalid(
            format!("{loc}.pennation"),
            format!(
                "must lie in [0, {max_pennation:.4}) rad (acos(0.1), OpenSim's largest pennation), got {}",
                m.pennation
            ),
            "give the pennation angle at optimal fibre length in radians (0 for parallel fibres)",
        ));
    }
    if curves != Curves::Mujoco {
        let d = MuscleParams::default();
        for (field, x, default) in [
            ("fl_min", m.fl_min, d.fl_min),
            ("fl_max", m.fl_max, d.fl_max),
            ("fv_max", m.fv_max, d.fv_max),
            ("fp_max", m.fp_max, d.fp_max),
        ] {
            if x != default {
                return Err(invalid(
                    format!("{loc}.{field}"),
                    format!(
                        "{field} shapes the \"mujoco\" curves only, but the muscle's curves are \"{}\"",
                        curves.name()
                    ),
                    format!("remove {field}, or use \"curves\": \"mujoco\""),
                ));
            }
        }
    }
    Ok(curves)
}

/// The checks of a muscle's law parameters; its activation time constants `(tau_act,
/// tau_deact)` and whether activation dynamics is on.
fn check_muscle_law(loc: &str, m: &MuscleSpec) -> Result<(f64, f64, bool), ModelError> {
    check_positive(loc, "max_force", m.max_force)?;
    check_positive(loc, "optimal_length", m.optimal_length)?;
    check_nonneg(loc, "slack_length", m.slack_length)?;
    check_muscle_length(loc, "optimal_length", m.optimal_length)?;
    check_muscle_length(loc, "slack_length", m.slack_length)?;
    check_positive(loc, "max_velocity", m.max_velocity)?;
    check_nonneg(loc, "mass", m.mass)?;
    check_positive(loc, "strain_max", m.strain_max)?;
    check_positive(loc, "min_segment_fraction", m.min_segment_fraction)?;
    if m.min_segment_fraction >= 1.0 {
        return Err(invalid(
            format!("{loc}.min_segment_fraction"),
            format!("must be below 1, got {}", m.min_segment_fraction),
            "use a small fraction such as 0.05",
        ));
    }
    check_positive(loc, "fv_max", m.fv_max - 1.0 + f64::MIN_POSITIVE).map_err(|_| {
        invalid(
            format!("{loc}.fv_max"),
            format!("must be > 1, got {}", m.fv_max),
            "use a value such as 1.4",
        )
    })?;
    check_nonneg(loc, "fp_max", m.fp_max)?;
    check_nonneg(loc, "tendon_strain", m.tendon_strain)?;
    if m.tendon_strain >= 0.5 {
        return Err(invalid(
            format!("{loc}.tendon_strain"),
            format!("must be below 0.5, got {}", m.tendon_strain),
            "give the tendon's strain at peak force, about 0.04 (or 0 for a rigid tendon)",
        ));
    }
    if m.tendon_strain > 0.0 && m.tendon_strain < 1e-3 {
        return Err(invalid(
            format!("{loc}.tendon_strain"),
            format!(
                "{} is too stiff a tendon to simulate (below 1e-3)",
                m.tendon_strain
            ),
            "use 0 for a rigid tendon, or a realistic strain at peak force such as 0.04",
        ));
    }
    if m.curves == Curves::Thelen2003.name() && m.tendon_strain == 0.0 {
        return Err(invalid(
            format!("{loc}.tendon_strain"),
            "a \"thelen2003\" muscle has a compliant tendon (OpenSim's Thelen2003Muscle implements no rigid one)",
            "give the tendon's strain at F_max (Thelen's default 0.04)",
        ));
    }
    if m.tendon_strain > 0.0 {
        // Thelen's equilibrium needs no damping (OpenSim's Thelen2003Muscle has none).
        if m.curves == Curves::Thelen2003.name() {
            check_nonneg(loc, "fibre_damping", m.fibre_damping)?;
        } else {
            check_positive(loc, "fibre_damping", m.fibre_damping)?;
        }
        if m.slack_length <= 0.0 {
            return Err(invalid(
                format!("{loc}.slack_length"),
                "a compliant tendon (tendon_strain > 0) needs a positive slack length",
                "give the tendon slack length in m, or set tendon_strain to 0",
            ));
        }
    }
    if !(m.fl_min.is_finite() && m.fl_max.is_finite() && 0.0 < m.fl_min && m.fl_min < 1.0 && m.fl_max > 1.0) {
        return Err(invalid(
            format!("{loc}.fl_min/fl_max"),
            format!("need 0 < fl_min < 1 < fl_max, got {} and {}", m.fl_min, m.fl_max),
            "use the defaults 0.5 and 1.6",
        ));
    }
    if !(m.initial_activation.is_finite() && (0.0..=1.0).contains(&m.initial_activation)) {
        return Err(invalid(
            format!("{loc}.initial_activation"),
            format!("must lie in [0, 1], got {}", m.initial_activation),
            "use a value between 0 and 1",
        ));
    }
    if !(m.min_activation.is_finite() && (0.0..1.0).contains(&m.min_activation)) {
        return Err(invalid(
            format!("{loc}.min_activation"),
            format!("must lie in [0, 1), got {}", m.min_activation),
            "use 0 (the default) or OpenSim's minimum_activation, 0.01",
        ));
    }
    let out = match m.activation_dynamics {
        Some(a) => {
            check_positive(&format!("{loc}.activation_dynamics"), "tau_act", a.tau_act)?;
            check_positive(&format!("{loc}.activation_dynamics"), "tau_deact", a.tau_deact)?;
            (a.tau_act, a.tau_deact, true)
        }
        None => (0.010, 0.040, false),
    };
    Ok(out)
}

/// A strand's nodes (at least two; `s` on all or none, increasing; sliding nodes not at the
/// ends), with the columns of its sliding and free nodes appended to the layout
/// (`n_dof`, `extra_q`).
fn build_nodes(
    loc: &str,
    m: &MuscleSpec,
    names: &[&str],
    joints: &[Joint],
    poses: &[[f64; 3]],
    n_dof: &mut usize,
    extra_q: &mut Vec<f64>,
) -> Result<Vec<Node>, ModelError> {
    if m.nodes.len() < 2 {
        return Err(invalid(
            format!("{loc}.nodes"),
            format!("a strand needs at least two nodes, got {}", m.nodes.len()),
            "give the origin and the insertion (and any via or sliding nodes between)",
        ));
    }
    let n_given = m.nodes.iter().filter(|n| n.s.is_some()).count();
    if n_given != 0 && n_given != m.nodes.len() {
        return Err(invalid(
            format!("{loc}.nodes"),
            "material coordinate `s` is given on some nodes but not all",
            "give `s` on every node of the strand or on none (then the initial arc length is used)",
        ));
    }
    let joint_names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
    let angle0 = |j: usize| poses[joints[j].child][2] - poses[joints[j].parent][2];
    // Each node's body, motion, condition and initial position.
    let mut parts = Vec::with_capacity(m.nodes.len());
    for (k, n) in m.nodes.iter().enumerate() {
        let nloc = format!("{loc}.nodes[{k}]");
        let body = find(names, &n.body, format!("{nloc}.body"), "body")?;
        check_finite(&nloc, "point", &n.point)?;
        let moving = match &n.moving {
            None => None,
            Some(mv) => {
                let mloc = format!("{nloc}.moving");
                let j = find(&joint_names, &mv.joint, format!("{mloc}.joint"), "joint")?;
                let (c, p) = (joints[j].child, joints[j].parent);
                let (other, sign) = if body == c {
                    (p, 1.0)
                } else if body == p {
                    (c, -1.0)
                } else {
                    return Err(invalid(
                        format!("{mloc}.joint"),
                        format!(
                            "the node is on body \"{}\", which joint \"{}\" does not join (it joins \"{}\" to \"{}\")",
                            names[body], mv.joint, names[p], names[c]
                        ),
                        "let the node follow a joint of its own body",
                    ));
                };
                if n.kind == NodeKind::Free {
                    return Err(invalid(
                        format!("{nloc}.kind"),
                        "a free node cannot move with a joint (it is a degree of freedom of its own)",
                        "make the node attached or sliding, or drop `moving`",
                    ));
                }
                check_finite(&mloc, "frame_angle", &[mv.frame_angle])?;
                Some(NodeMotion {
                    joint: j,
                    other,
                    sign,
                    translation: translation(&mloc, mv.frame_angle, &mv.x, &mv.y)?,
                })
            }
        };
        let conditional = match &n.conditional {
            None => None,
            Some(cd) => {
                let cloc = format!("{nloc}.conditional");
                let j = find(&joint_names, &cd.joint, format!("{cloc}.joint"), "joint")?;
                check_finite(&cloc, "range", &cd.range)?;
                if !(cd.range[0] <= cd.range[1]) {
                    return Err(invalid(
                        format!("{cloc}.range"),
                        format!("lower end {} is above upper end {}", cd.range[0], cd.range[1]),
                        "write the range as [lower, upper] in rad",
                    ));
                }
                if k == 0 || k + 1 == m.nodes.len() {
                    return Err(invalid(
                        cloc,
                        "an end node of a strand is always on its path",
                        "make only via nodes (between origin and insertion) conditional",
                    ));
                }
                if n.kind == NodeKind::Free {
                    return Err(invalid(
                        format!("{nloc}.kind"),
                        "a free node cannot be conditional",
                        "make the node attached or sliding, or drop `conditional`",
                    ));
                }
                Some(NodeCondition {
                    joint: j,
                    range: cd.range,
                })
            }
        };
        check_finite(&nloc, "z", &[n.z])?;
        if !(n.z.abs() <= MAX_COORDINATE) {
            return Err(invalid(
                format!("{nloc}.z"),
                format!("z {} m is beyond {MAX_COORDINATE:e} m", n.z),
                "use a z of a plausible size (m)",
            ));
        }
        let mut node = Node {
            body,
            point: n.point,
            z: n.z,
            kind: n.kind,
            s0: 0.0,
            dof: None,
            moving,
            conditional,
        };
        let local = match &node.moving {
            None => n.point,
            Some(mv) => {
                let (d, _, _) = mv.translation.eval(angle0(mv.joint));
                [n.point[0] + d[0], n.point[1] + d[1]]
            }
        };
        let x = pose_point(poses[body], local);
        if !x.iter().all(|c| c.is_finite() && c.abs() <= MAX_COORDINATE) {
            return Err(invalid(
                format!("{nloc}.point"),
                format!("the node starts at {x:?}, not finite or beyond {MAX_COORDINATE:e} m"),
                "use a point of a plausible size in the body's frame (m)",
            ));
        }
        let active = node.conditional.is_none_or(|c| {
            let a = angle0(c.joint);
            a >= c.range[0] && a <= c.range[1]
        });
        node.dof = None;
        let x = [x[0], x[1], node.z];
        parts.push((node, x, active));
    }
    // The initial arc length along the path (the nodes on it); a node off it starts where it
    // divides the straight run past it in the ratio of its distances to the run's ends (the
    // distances with the nodes' constant z, which is 0 but on massless strands).
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mut arcs = vec![0.0; parts.len()];
    let mut last = 0;
    for k in 1..parts.len() {
        if !parts[k].2 {
            continue;
        }
        let run = dist(parts[last].1, parts[k].1);
        let base = arcs[last];
        for i in last + 1..k {
            let (a, b) = (dist(parts[last].1, parts[i].1), dist(parts[i].1, parts[k].1));
            arcs[i] = base + if a + b > 0.0 { run * a / (a + b) } else { 0.0 };
        }
        arcs[k] = base + run;
        last = k;
    }
    let mut nodes: Vec<Node> = Vec::with_capacity(m.nodes.len());
    for (k, ((mut node, x, _), n)) in parts.into_iter().zip(&m.nodes).enumerate() {
        let nloc = format!("{loc}.nodes[{k}]");
        let s0 = match n.s {
            Some(s) => {
                check_finite(&nloc, "s", &[s])?;
                s
            }
            None => arcs[k],
        };
        if k > 0 {
            let sp: f64 = nodes.last().map(|p: &Node| p.s0).unwrap_or(0.0);
            if !(s0 > sp) {
                return Err(invalid(
                    format!("{nloc}.s"),
                    format!(
                        "material coordinates must increase along the strand, but s = {s0} follows s = {sp} (coincident nodes?)"
                    ),
                    "separate the nodes or give strictly increasing `s`",
                ));
            }
        }
        if n.kind == NodeKind::Sliding && (k == 0 || k + 1 == m.nodes.len()) {
            return Err(invalid(
                format!("{nloc}.kind"),
                "an end node of a strand cannot be sliding",
                "make origin and insertion `attached`; put sliding nodes between them",
            ));
        }
        let dof = match n.kind {
            NodeKind::Attached => None,
            NodeKind::Sliding => {
                let d = *n_dof;
                *n_dof += 1;
                extra_q.push(s0);
                Some(d)
            }
            NodeKind::Free => {
                let d = *n_dof;
                *n_dof += 2;
                extra_q.push(x[0]);
                extra_q.push(x[1]);
                Some(d)
            }
        };
        node.s0 = s0;
        node.dof = dof;
        nodes.push(node);
    }
    Ok(nodes)
}

/// A sliding node must lie on the chain of joints between the strand's origin and insertion
/// bodies.
fn check_sliding_nodes(
    loc: &str,
    nodes: &[Node],
    nb: usize,
    joints: &[Joint],
    names: &[&str],
) -> Result<(), ModelError> {
    // A sliding node is a pulley on a body the strand crosses: one on the chain of
    // joints between the origin's and the insertion's bodies. Elsewhere it drags the
    // strand through a body it does not touch, with unbounded forces.
    let (first, last) = (nodes[0].body, nodes[nodes.len() - 1].body);
    let chain = body_chain(nb, joints, first, last);
    for (k, n) in nodes.iter().enumerate() {
        if n.kind == NodeKind::Sliding && !chain.contains(&n.body) {
            let on: Vec<&str> = chain.iter().map(|&b| names[b]).collect();
            return Err(invalid(
                format!("{loc}.nodes[{k}].body"),
                format!(
                    "sliding node on body \"{}\", which the strand does not cross (it runs from \"{}\" to \"{}\" over {})",
                    names[n.body],
                    names[first],
                    names[last],
                    on.join(", ")
                ),
                format!("put the sliding node on one of {}, or make it attached", on.join(", ")),
            ));
        }
    }
    Ok(())
}

/// Named poses: a non-empty name, and finite angles of existing bodies.
fn check_poses(spec: &ModelSpec, names: &[&str]) -> Result<(), ModelError> {
    for (name, pose) in &spec.poses {
        let loc = format!("poses \"{name}\"");
        if name.trim().is_empty() {
            return Err(invalid(&loc, "empty pose name", "name the pose, e.g. \"squat\""));
        }
        for (body, angle) in pose {
            find(names, body, format!("{loc}.{body}"), "body")?;
            if !angle.is_finite() {
                return Err(invalid(
                    format!("{loc}.{body}"),
                    format!("angle {angle} is not finite"),
                    "give the body's world angle in the pose in radians",
                ));
            }
        }
    }
    Ok(())
}

/// A curriculum's pose must be one of the model's, its muscles the model's, its numbers in range.
fn check_curriculum(spec: &ModelSpec) -> Result<(), ModelError> {
    let Some(c) = &spec.curriculum else {
        return Ok(());
    };
    let loc = "curriculum";
    if !spec.poses.contains_key(&c.pose) {
        let known: Vec<&str> = spec.poses.keys().map(|k| k.as_str()).collect();
        return Err(invalid(
            format!("{loc}.pose"),
            format!("no pose named \"{}\"", c.pose),
            if known.is_empty() {
                "add the pose to the model's \"poses\" (body name => world angle, rad)".to_string()
            } else {
                format!("use one of the model's poses: {}", known.join(", "))
            },
        ));
    }
    let muscles: Vec<&str> = spec.muscles.iter().map(|m| m.name.as_str()).collect();
    for (name, level) in &c.rest_muscles {
        find(&muscles, name, format!("{loc}.rest_muscles.{name}"), "muscle")?;
        if !level.is_finite() {
            return Err(invalid(
                format!("{loc}.rest_muscles.{name}"),
                format!("{level} is not finite"),
                "give the knot level before the delay (0 to 1)",
            ));
        }
    }
    // The ranges of `jump optimize`'s flags that these fields set for the searches (so that a
    // curriculum is refused here, naming its field, not after its first search).
    let ranged = [
        ("first_duration", c.first_duration, 0.0, 30.0),
        ("duration", c.duration, 0.0, 30.0),
        ("sigma", c.sigma, 0.0, 10.0),
        ("min_step", c.min_step, 1e-6, 1.0),
    ];
    for (field, x, lo, hi) in ranged {
        if !(x.is_finite() && x > lo && x <= hi) {
            return Err(invalid(
                format!("{loc}.{field}"),
                format!("{x} is not in ({lo}, {hi}]"),
                format!("give a number above {lo} and at most {hi}"),
            ));
        }
    }
    let finite = [
        ("first_initial_mean", c.first_initial_mean),
        ("rest", c.rest),
        ("max_loss", c.max_loss),
        ("delay", c.delay),
    ];
    for (field, x) in finite {
        if !x.is_finite() || (field != "first_initial_mean" && field != "rest" && x < 0.0) {
            return Err(invalid(
                format!("{loc}.{field}"),
                format!("{x} must be finite and not negative"),
                "give a number of 0 or more",
            ));
        }
    }
    if c.delay >= c.duration {
        return Err(invalid(
            format!("{loc}.delay"),
            format!(
                "{} s is not shorter than the stages' duration {} s",
                c.delay, c.duration
            ),
            "give a delay shorter than `duration`",
        ));
    }
    for (field, n) in [("first_knots", c.first_knots), ("knots", c.knots)] {
        if !(2..=64).contains(&n) {
            return Err(invalid(
                format!("{loc}.{field}"),
                format!("{n} knots"),
                "give 2 to 64 knots",
            ));
        }
    }
    let firsts = [
        ("first_population", c.first_population.unwrap_or(2)),
        ("first_generations", c.first_generations.unwrap_or(1)),
    ];
    for (field, n) in [("population", c.population), ("generations", c.generations)]
        .into_iter()
        .chain(firsts)
    {
        let lo = if field.ends_with("population") { 2 } else { 1 };
        if !(lo..=100_000).contains(&n) {
            return Err(invalid(
                format!("{loc}.{field}"),
                format!("{n} is out of range"),
                format!("give a count from {lo} to 100000"),
            ));
        }
    }
    let decreasing = c.stages.windows(2).all(|w| w[1] < w[0]);
    let in_range = c.stages.iter().all(|f| (0.0..1.0).contains(f));
    if c.stages.last() != Some(&0.0) || !decreasing || !in_range {
        return Err(invalid(
            format!("{loc}.stages"),
            format!("{:?} is not a decreasing list of fractions in [0, 1) ending with 0", c.stages),
            "list the stages' poses from the named pose's side to the model's own, e.g. [0.6, 0.4, 0.2, 0.1, 0]",
        ));
    }
    if c.max_stages < c.stages.len() {
        return Err(invalid(
            format!("{loc}.max_stages"),
            format!(
                "{} is fewer than the {} stages listed",
                c.max_stages,
                c.stages.len()
            ),
            "allow at least as many stages as `stages` lists",
        ));
    }
    Ok(())
}

/// Measurement points, each on an existing body with a finite point and a unique name.
fn build_measures(spec: &ModelSpec, names: &[&str]) -> Result<Vec<Measure>, ModelError> {
    let mut measures = Vec::with_capacity(spec.measures.len());
    for (i, ms) in spec.measures.iter().enumerate() {
        let loc = format!("measures[{i}] \"{}\"", ms.name);
        if spec.measures[..i].iter().any(|o| o.name == ms.name) {
            return Err(invalid(
                &loc,
                "duplicate measure name",
                "give every measure a unique name",
            ));
        }
        let body = find(names, &ms.body, format!("{loc}.body"), "body")?;
        check_finite(&loc, "point", &ms.point)?;
        measures.push(Measure {
            name: ms.name.clone(),
            body,
            point: ms.point,
        });
    }
    Ok(measures)
}

/// The solver settings' checks.
fn check_solver(s: &SolverSpec) -> Result<(), ModelError> {
    if s.active_set_iterations == 0 {
        return Err(invalid(
            "solver.active_set_iterations",
            "must be at least 1",
            "use the default 12",
        ));
    }
    check_positive("solver", "kkt_tolerance", s.kkt_tolerance)?;
    check_positive("solver", "liftoff_height", s.liftoff_height)?;
    check_positive("solver", "strand_mass_floor", s.strand_mass_floor)?;
    if !(0.0..=1.0).contains(&s.tendon_stiffness_damping) {
        return Err(invalid(
            "solver.tendon_stiffness_damping",
            format!("must be in [0, 1], got {}", s.tendon_stiffness_damping),
            "use the default 0.2 (0: no numerical damping, 1: backward Euler)",
        ));
    }
    Ok(())
}

/// The initial `q` (body poses, then the strand coordinates) and `v` (the bodies' velocities,
/// zero for fixed bodies and strand coordinates).
fn initial_coordinates(spec: &ModelSpec, poses: &[[f64; 3]], strands: &Strands) -> (Vec<f64>, Vec<f64>) {
    let n_dof = strands.n_dof;
    let extra_q = &strands.extra_q;
    let mut q0 = Vec::with_capacity(n_dof);
    let mut v0 = vec![0.0; n_dof];
    for (i, p) in poses.iter().enumerate() {
        q0.extend_from_slice(p);
        if !spec.bodies[i].fixed {
            v0[3 * i..3 * i + 3].copy_from_slice(&spec.bodies[i].velocity);
        }
    }
    q0.extend_from_slice(extra_q);
    (q0, v0)
}

/// The initial-state check: every value valid on its own can still make the initial state
/// overflow (an `optimal_length` of 1e-300 m puts the compliant fibre's equilibrium at
/// infinity): refuse such a model, naming the muscle, instead of letting it start non-finite.
fn check_initial_state(model: &Model) -> Result<(), ModelError> {
    let s = model.initial_state();
    if let Some(i) = s.fibre_length.iter().position(|x| !x.is_finite()) {
        return Err(invalid(
            format!("muscles[{i}] \"{}\"", model.muscles[i].name),
            format!(
                "its fibre's equilibrium length in the initial pose is {} (optimal_length {} m, slack_length {} m)",
                s.fibre_length[i], model.muscles[i].params.optimal_length, model.muscles[i].params.slack_length
            ),
            "give optimal_length and slack_length the lengths of a real muscle (centimetres, not 1e-300 m)",
        ));
    }
    if !s.is_finite() {
        return Err(invalid(
            "model",
            "the initial state is not finite",
            "check the bodies' positions, angles and velocities and the nodes' positions",
        ));
    }
    Ok(())
}
