//! Model file (JSON) => validated, immutable [`Model`] with its degree-of-freedom layout.
//!
//! Generalised coordinates `q` (and velocities `v`) are laid out as
//! `[x, y, theta] per body | s per sliding node | (x, y) per free node`.

use crate::error::ModelError;
use crate::geometry::{pose_point, rotate_sc};
use crate::muscle_law::MuscleParams;
use crate::spec::{ModelSpec, NodeKind, SolverSpec};
use crate::state::{ContactState, State};
use std::path::Path;

/// A validated rigid cuboid.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of mass, kg m^2.
    pub inertia: f64,
    /// `[length, thickness]`, m.
    pub size: [f64; 2],
    /// Corners in the local frame (counter-clockwise from bottom-left), m.
    pub corners: [[f64; 2]; 4],
    /// Welded to the world at this pose, if fixed.
    pub fixed: Option<[f64; 3]>,
}

/// A validated hinge joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Parent body index.
    pub parent: usize,
    /// Child body index.
    pub child: usize,
    /// Anchor in the parent frame, m.
    pub parent_anchor: [f64; 2],
    /// Anchor in the child frame, m.
    pub child_anchor: [f64; 2],
    /// Limits on `theta_child - theta_parent`, rad.
    pub limits: Option<[f64; 2]>,
}

/// The ground: friction joint and contact corners.
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    /// Body carrying the friction point.
    pub body: usize,
    /// Friction point in that body's frame, m.
    pub point: [f64; 2],
    /// `(body, local corner)` pairs that are unilateral contacts (the friction point excluded
    /// when it coincides with a corner: its own unilateral row covers it).
    pub contacts: Vec<(usize, [f64; 2])>,
}

impl Ground {
    /// The local point on `body` that the friction joint holds for `pin_point` (see
    /// [`crate::ContactState::pin_point`]).
    pub fn pinned_point(&self, pin_point: Option<usize>) -> [f64; 2] {
        match pin_point {
            Some(i) => self.contacts[i].1,
            None => self.point,
        }
    }
}

/// A validated strand node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Body the node is on (for a free node: the body it started on).
    pub body: usize,
    /// Local point, m.
    pub point: [f64; 2],
    /// Kind.
    pub kind: NodeKind,
    /// Initial material coordinate, m.
    pub s0: f64,
    /// Column of `s` (sliding) or of `x` (free, `x` then `y`) in `q`; `None` for attached.
    pub dof: Option<usize>,
}

/// A validated strand muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Name.
    pub name: String,
    /// Hill law parameters (including the strand's rest length).
    pub params: MuscleParams,
    /// Mass per unit rest length, kg/m.
    pub mass_per_length: f64,
    /// Upper strain limit per segment.
    pub strain_max: f64,
    /// Fraction of a segment's rest material length below which it may not shrink.
    pub min_segment_fraction: f64,
    /// First-order activation dynamics on?
    pub activation_dynamics: bool,
    /// Initial activation.
    pub initial_activation: f64,
    /// Nodes, origin to insertion.
    pub nodes: Vec<Node>,
    /// Index of this muscle's first segment in the model-wide segment list.
    pub first_segment: usize,
    /// Index of this muscle's first node in the model-wide node list.
    pub first_node: usize,
}

/// A named measurement point.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// Name.
    pub name: String,
    /// Body index.
    pub body: usize,
    /// Local point, m.
    pub point: [f64; 2],
}

/// An immutable, validated model. Share it as `Arc<Model>`; all mutable data lives in
/// [`State`] and [`crate::Workspace`].
///
/// ```
/// let json = r#"{ "name": "box", "bodies": [
///     { "name": "box", "mass": 1.0, "inertia": 0.1, "size": [0.2, 0.1], "position": [0, 1] } ] }"#;
/// let model = strand_sim::Model::from_json_str(json).unwrap();
/// assert_eq!(model.n_dof(), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The file this model was built from (for run records).
    pub spec: ModelSpec,
    /// Gravity, m/s^2.
    pub gravity: [f64; 2],
    /// Time step, s.
    pub timestep: f64,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Joints.
    pub joints: Vec<Joint>,
    /// Ground, if any.
    pub ground: Option<Ground>,
    /// Muscles.
    pub muscles: Vec<Muscle>,
    /// Measurement points.
    pub measures: Vec<Measure>,
    /// Solver settings.
    pub solver: SolverSpec,
    n_dof: usize,
    n_segments: usize,
    n_nodes: usize,
    q0: Vec<f64>,
    v0: Vec<f64>,
}

/// A validation error; its texts quote names from the file, so control characters are escaped
/// to keep the message one line.
fn invalid(location: impl Into<String>, problem: impl Into<String>, fix: impl Into<String>) -> ModelError {
    use crate::error::one_line;
    ModelError::Invalid {
        origin: "<model>".into(),
        location: one_line(&location.into()),
        problem: one_line(&problem.into()),
        fix: one_line(&fix.into()),
    }
}

fn check_positive(loc: &str, field: &str, x: f64) -> Result<(), ModelError> {
    if !(x.is_finite() && x > 0.0) {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!("must be a finite number > 0, got {x}"),
            format!("set {field} to a positive value in SI units"),
        ));
    }
    Ok(())
}

fn check_nonneg(loc: &str, field: &str, x: f64) -> Result<(), ModelError> {
    if !(x.is_finite() && x >= 0.0) {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!("must be a finite number >= 0, got {x}"),
            format!("set {field} to zero or a positive value"),
        ));
    }
    Ok(())
}

fn check_finite(loc: &str, field: &str, xs: &[f64]) -> Result<(), ModelError> {
    if xs.iter().any(|x| !x.is_finite()) {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!("must be finite, got {xs:?}"),
            "replace NaN/inf with a finite number",
        ));
    }
    Ok(())
}

fn find(names: &[&str], name: &str, loc: String, what: &str) -> Result<usize, ModelError> {
    names.iter().position(|n| *n == name).ok_or_else(|| {
        invalid(
            loc,
            format!("no {what} named \"{name}\""),
            format!("use one of: {}", names.join(", ")),
        )
    })
}

/// The literal `NaN`, `Infinity` (or a spelling of them) that a JSON syntax error at `line`,
/// `column` (1-based, as serde_json reports) stopped at, if it is one.
fn non_finite_literal(text: &str, line: usize, column: usize) -> Option<String> {
    let l = text.lines().nth(line.checked_sub(1)?)?;
    let chars: Vec<char> = l.chars().collect();
    // serde_json points at (or just after) the first character it could not take.
    let mut start = column.saturating_sub(1).min(chars.len());
    while start > 0
        && (chars[start - 1].is_ascii_alphabetic() || chars[start - 1] == '-' || chars[start - 1] == '+')
    {
        start -= 1;
    }
    let word: String = chars[start..]
        .iter()
        .take_while(|c| c.is_ascii_alphabetic() || **c == '-' || **c == '+')
        .collect();
    let bare = word.trim_start_matches(['-', '+']).to_ascii_lowercase();
    matches!(bare.as_str(), "nan" | "inf" | "infinity").then_some(word)
}

/// Line and column (1-based) of the value a validation error's location names
/// (`muscles[2] "M3".nodes[1].body`, `ground.contact_bodies[0]`, `timestep`), found by walking
/// the JSON text; the innermost item present when the field itself is absent (a default).
fn locate(text: &str, location: &str) -> Option<(usize, usize)> {
    // Drop the quoted item names (`bodies[1] "leg"`), which may hold dots.
    let mut plain = String::new();
    let mut in_name = false;
    let mut escaped = false;
    for c in location.chars() {
        if in_name {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_name = false;
            }
        } else if c == '"' {
            in_name = true;
        } else if c != ' ' {
            plain.push(c);
        }
    }
    let mut segments: Vec<Result<String, usize>> = Vec::new();
    for part in plain.split('.') {
        let part = part.split('/').next().unwrap_or(part);
        let mut pieces = part.split('[');
        let key = pieces.next().unwrap_or("");
        let leading_model = segments.is_empty() && key == "model";
        if !key.is_empty() && !leading_model {
            segments.push(Ok(key.to_string()));
        }
        for idx in pieces {
            segments.push(Err(idx.trim_end_matches(']').parse().ok()?));
        }
    }
    let b = text.as_bytes();
    let mut pos = skip_ws(b, 0);
    for seg in &segments {
        let found = match seg {
            Ok(key) => object_member(b, pos, key),
            Err(i) => array_item(b, pos, *i),
        };
        match found {
            Some(p) => pos = p,
            None => break,
        }
    }
    let before = text.get(..pos.min(text.len()))?;
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// End (exclusive) of the JSON string starting at `i` (a quote).
fn skip_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// End (exclusive) of the JSON value starting at `i`.
fn skip_value(b: &[u8], i: usize) -> usize {
    match b.get(i) {
        Some(b'"') => skip_string(b, i),
        Some(b'{') | Some(b'[') => {
            let mut depth = 0usize;
            let mut j = i;
            while j < b.len() {
                match b[j] {
                    b'"' => {
                        j = skip_string(b, j);
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return j + 1;
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            j
        }
        _ => {
            let mut j = i;
            while j < b.len() && !matches!(b[j], b',' | b'}' | b']') && !b[j].is_ascii_whitespace() {
                j += 1;
            }
            j
        }
    }
}

/// Start of the value of member `key` of the object at `i`.
fn object_member(b: &[u8], i: usize, key: &str) -> Option<usize> {
    if b.get(i) != Some(&b'{') {
        return None;
    }
    let mut j = skip_ws(b, i + 1);
    while b.get(j) == Some(&b'"') {
        let end = skip_string(b, j);
        let name = std::str::from_utf8(&b[j + 1..end.saturating_sub(1)]).ok()?;
        j = skip_ws(b, end);
        if b.get(j) != Some(&b':') {
            return None;
        }
        j = skip_ws(b, j + 1);
        if name == key {
            return Some(j);
        }
        j = skip_ws(b, skip_value(b, j));
        if b.get(j) == Some(&b',') {
            j = skip_ws(b, j + 1);
        }
    }
    None
}

/// Start of item `index` of the array at `i`.
fn array_item(b: &[u8], i: usize, index: usize) -> Option<usize> {
    if b.get(i) != Some(&b'[') {
        return None;
    }
    let mut j = skip_ws(b, i + 1);
    for _ in 0..index {
        if matches!(b.get(j), None | Some(b']')) {
            return None;
        }
        j = skip_ws(b, skip_value(b, j));
        if b.get(j) != Some(&b',') {
            return None;
        }
        j = skip_ws(b, j + 1);
    }
    (!matches!(b.get(j), None | Some(b']'))).then_some(j)
}

/// The bodies on the chain of joints from body `from` to body `to`, both included, in order
/// (just the two when no chain of joints connects them).
fn body_chain(nb: usize, joints: &[Joint], from: usize, to: usize) -> Vec<usize> {
    let mut prev: Vec<Option<usize>> = vec![None; nb];
    let mut seen = vec![false; nb];
    let mut queue = std::collections::VecDeque::from([from]);
    seen[from] = true;
    while let Some(b) = queue.pop_front() {
        if b == to {
            break;
        }
        for j in joints {
            for (a, c) in [(j.parent, j.child), (j.child, j.parent)] {
                if a == b && !seen[c] {
                    seen[c] = true;
                    prev[c] = Some(b);
                    queue.push_back(c);
                }
            }
        }
    }
    if !seen[to] {
        return if from == to { vec![from] } else { vec![from, to] };
    }
    let mut chain = vec![to];
    let mut b = to;
    while let Some(p) = prev[b] {
        chain.push(p);
        b = p;
    }
    chain.reverse();
    chain
}

/// Initial passive force of a relaxed muscle, as a multiple of its `max_force`, above which
/// [`Model::warnings`] warns: 1.5 (a real relaxed muscle in its starting pose carries a small
/// fraction of its peak force; this much makes the muscle act without being excited).
pub const PASSIVE_WARNING_MULTIPLE: f64 = 1.5;

/// Something in a valid model that is probably a mistake: the model loads and runs, but not
/// as its author likely meant.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelWarning {
    /// Where, as a JSON path: `muscles[0] "calf"`.
    pub location: String,
    /// What is suspicious.
    pub problem: String,
    /// What would fix it.
    pub fix: String,
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}; {}", self.location, self.problem, self.fix)
    }
}

/// Largest magnitude of an initial coordinate (body position, strand node), m: far beyond any
/// real model, small enough that squares and sums of coordinates stay finite.
pub const MAX_COORDINATE: f64 = 1e6;

/// Largest model file [`Model::from_file`] reads, bytes (64 MiB).
pub const MAX_MODEL_FILE_BYTES: u64 = 64 << 20;

/// Read a model file as UTF-8 text, at most [`MAX_MODEL_FILE_BYTES`] (so that a device such as
/// `/dev/zero` given by mistake ends in an error, not an endless read).
fn read_model_text(path: &Path) -> Result<String, ModelError> {
    use std::io::Read;
    let io = |error| ModelError::Io {
        path: path.to_path_buf(),
        error,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::other("it is a folder, not a file")));
    }
    let mut bytes = Vec::new();
    file.take(MAX_MODEL_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_MODEL_FILE_BYTES {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {} MiB", MAX_MODEL_FILE_BYTES >> 20),
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ))
    })
}

impl Model {
    /// Parse and validate a model from a JSON string. A JSON error names the line, the column
    /// and the JSON path of the offending value (e.g. `muscles[2] "M3".max_force`).
    ///
    /// A value error (a missing body, a negative mass) names the line and column of the value
    /// too, and a literal `NaN` or `Infinity` (which JSON does not have) is named as such.
    pub fn from_json_str(json: &str) -> Result<Model, ModelError> {
        let spec: ModelSpec = crate::error::parse_json(json).map_err(|mut failure| {
            if let Some(word) = non_finite_literal(json, failure.line, failure.column) {
                failure.message = format!("`{word}` is not a number in JSON");
                failure.fix = "write a finite number (JSON has no NaN or infinity)".into();
            }
            ModelError::Json {
                origin: "<model>".into(),
                failure,
            }
        })?;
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
    /// [`MAX_MODEL_FILE_BYTES`] are refused (a model file is a few tens of kB).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text = read_model_text(path)?;
        Model::from_json_str(&text).map_err(|e| e.with_origin(&path.display().to_string()))
    }

    /// Validate a parsed spec.
    pub fn from_spec(spec: ModelSpec) -> Result<Model, ModelError> {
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
        let names: Vec<&str> = spec.bodies.iter().map(|b| b.name.as_str()).collect();
        // Bodies.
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
        // Joints.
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
            let parent = find(&names, &j.parent, format!("{loc}.parent"), "body")?;
            let child = find(&names, &j.child, format!("{loc}.child"), "body")?;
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
                if lo > hi {
                    return Err(invalid(
                        format!("{loc}.limits"),
                        format!("lower limit {lo} is above upper limit {hi}"),
                        "write limits as [lower, upper] in rad",
                    ));
                }
            }
            joints.push(Joint {
                name: j.name.clone(),
                parent,
                child,
                parent_anchor: j.parent_anchor,
                child_anchor: j.child_anchor,
                limits: j.limits,
            });
        }
        // Initial pose: place bodies in file order.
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
            let a = pose_point(pp, j.parent_anchor);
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
            let a = pose_point(poses[j.parent], j.parent_anchor);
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
        // Ground.
        let ground = match &spec.ground {
            None => None,
            Some(g) => {
                let body = find(&names, &g.friction_body, "ground.friction_body".into(), "body")?;
                check_finite("ground", "friction_point", &g.friction_point)?;
                let contact_bodies: Vec<usize> = match &g.contact_bodies {
                    None => (0..nb).collect(),
                    Some(list) => {
                        let mut v = Vec::new();
                        for (k, n) in list.iter().enumerate() {
                            let b = find(&names, n, format!("ground.contact_bodies[{k}]"), "body")?;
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
                Some(Ground {
                    body,
                    point: g.friction_point,
                    contacts,
                })
            }
        };
        // Muscles and DOF layout.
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
            check_positive(&loc, "max_force", m.max_force)?;
            check_positive(&loc, "optimal_length", m.optimal_length)?;
            check_nonneg(&loc, "slack_length", m.slack_length)?;
            check_positive(&loc, "max_velocity", m.max_velocity)?;
            check_nonneg(&loc, "mass", m.mass)?;
            check_positive(&loc, "strain_max", m.strain_max)?;
            check_positive(&loc, "min_segment_fraction", m.min_segment_fraction)?;
            if m.min_segment_fraction >= 1.0 {
                return Err(invalid(
                    format!("{loc}.min_segment_fraction"),
                    format!("must be below 1, got {}", m.min_segment_fraction),
                    "use a small fraction such as 0.05",
                ));
            }
            check_positive(&loc, "fv_max", m.fv_max - 1.0 + f64::MIN_POSITIVE).map_err(|_| {
                invalid(
                    format!("{loc}.fv_max"),
                    format!("must be > 1, got {}", m.fv_max),
                    "use a value such as 1.4",
                )
            })?;
            check_nonneg(&loc, "fp_max", m.fp_max)?;
            check_nonneg(&loc, "tendon_strain", m.tendon_strain)?;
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
            if m.tendon_strain > 0.0 {
                check_positive(&loc, "fibre_damping", m.fibre_damping)?;
                for (field, x) in [
                    ("slack_length", m.slack_length),
                    ("optimal_length", m.optimal_length),
                ] {
                    if x > 100.0 {
                        return Err(invalid(
                            format!("{loc}.{field}"),
                            format!("{x} m is not a plausible length for a compliant tendon's muscle"),
                            "give lengths in metres (a human tendon is about 0.1-0.4 m)",
                        ));
                    }
                }
                if m.slack_length <= 0.0 {
                    return Err(invalid(
                        format!("{loc}.slack_length"),
                        "a compliant tendon (tendon_strain > 0) needs a positive slack length",
                        "give the tendon slack length in m, or set tendon_strain to 0",
                    ));
                }
            }
            if !(m.fl_min.is_finite()
                && m.fl_max.is_finite()
                && 0.0 < m.fl_min
                && m.fl_min < 1.0
                && m.fl_max > 1.0)
            {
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
            let (tau_act, tau_deact, dynamics) = match m.activation_dynamics {
                Some(a) => {
                    check_positive(&format!("{loc}.activation_dynamics"), "tau_act", a.tau_act)?;
                    check_positive(&format!("{loc}.activation_dynamics"), "tau_deact", a.tau_deact)?;
                    (a.tau_act, a.tau_deact, true)
                }
                None => (0.010, 0.040, false),
            };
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
            let mut nodes = Vec::with_capacity(m.nodes.len());
            let mut arc = 0.0;
            let mut prev: Option<[f64; 2]> = None;
            for (k, n) in m.nodes.iter().enumerate() {
                let nloc = format!("{loc}.nodes[{k}]");
                let body = find(&names, &n.body, format!("{nloc}.body"), "body")?;
                check_finite(&nloc, "point", &n.point)?;
                let x = pose_point(poses[body], n.point);
                if !x.iter().all(|c| c.is_finite() && c.abs() <= MAX_COORDINATE) {
                    return Err(invalid(
                        format!("{nloc}.point"),
                        format!("the node starts at {x:?}, not finite or beyond {MAX_COORDINATE:e} m"),
                        "use a point of a plausible size in the body's frame (m)",
                    ));
                }
                if let Some(p) = prev {
                    arc += ((x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2)).sqrt();
                }
                prev = Some(x);
                let s0 = match n.s {
                    Some(s) => {
                        check_finite(&nloc, "s", &[s])?;
                        s
                    }
                    None => arc,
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
                        let d = n_dof;
                        n_dof += 1;
                        extra_q.push(s0);
                        Some(d)
                    }
                    NodeKind::Free => {
                        let d = n_dof;
                        n_dof += 2;
                        extra_q.push(x[0]);
                        extra_q.push(x[1]);
                        Some(d)
                    }
                };
                nodes.push(Node {
                    body,
                    point: n.point,
                    kind: n.kind,
                    s0,
                    dof,
                });
            }
            // A sliding node is a pulley on a body the strand crosses: one on the chain of
            // joints between the origin's and the insertion's bodies. Elsewhere it drags the
            // strand through a body it does not touch, with unbounded forces.
            let (first, last) = (nodes[0].body, nodes[nodes.len() - 1].body);
            let chain = body_chain(nb, &joints, first, last);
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
                tendon_strain: m.tendon_strain,
                fibre_damping: m.fibre_damping,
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
                nodes,
            });
            n_segments += m.nodes.len() - 1;
            n_nodes += m.nodes.len();
        }
        // Measures.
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
            let body = find(&names, &ms.body, format!("{loc}.body"), "body")?;
            check_finite(&loc, "point", &ms.point)?;
            measures.push(Measure {
                name: ms.name.clone(),
                body,
                point: ms.point,
            });
        }
        let s = &spec.solver;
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

        let mut q0 = Vec::with_capacity(n_dof);
        let mut v0 = vec![0.0; n_dof];
        for (i, p) in poses.iter().enumerate() {
            q0.extend_from_slice(p);
            if !spec.bodies[i].fixed {
                v0[3 * i..3 * i + 3].copy_from_slice(&spec.bodies[i].velocity);
            }
        }
        q0.extend_from_slice(&extra_q);
        let model = Model {
            gravity: spec.gravity,
            timestep: spec.timestep,
            solver: spec.solver.clone(),
            spec,
            bodies,
            joints,
            ground,
            muscles,
            measures,
            n_dof,
            n_segments,
            n_nodes,
            q0,
            v0,
        };
        model.check_initial_state()?;
        Ok(model)
    }

    /// Every value valid on its own can still make the initial state overflow (an
    /// `optimal_length` of 1e-300 m puts the compliant fibre's equilibrium at infinity): refuse
    /// such a model here, naming the muscle, instead of letting it start non-finite.
    fn check_initial_state(&self) -> Result<(), ModelError> {
        let s = self.initial_state();
        if let Some(i) = s.fibre_length.iter().position(|x| !x.is_finite()) {
            return Err(invalid(
                format!("muscles[{i}] \"{}\"", self.muscles[i].name),
                format!(
                    "its fibre's equilibrium length in the initial pose is {} (optimal_length {} m, slack_length {} m)",
                    s.fibre_length[i], self.muscles[i].params.optimal_length, self.muscles[i].params.slack_length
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

    /// What in this valid model is probably a mistake, in file order:
    ///
    /// - a muscle whose relaxed fibre carries more than [`PASSIVE_WARNING_MULTIPLE`] times its
    ///   `max_force` in the initial pose (its path is much longer than `slack_length +
    ///   optimal_length`): it pulls hard with no excitation at all; the warning gives the slack
    ///   length that would put the relaxed fibre at its optimal length;
    /// - a muscle whose nodes all lie on one body: it spans no joint and cannot move anything.
    pub fn warnings(&self) -> Vec<ModelWarning> {
        let mut out = Vec::new();
        let mut relaxed = self.initial_state();
        relaxed.activation.iter_mut().for_each(|a| *a = 0.0);
        self.equilibrate_fibres(&mut relaxed);
        let mut ws = crate::Workspace::new(self);
        let segments = crate::observe::segments(self, &relaxed, &mut ws);
        for (i, m) in self.muscles.iter().enumerate() {
            let loc = format!("muscles[{i}] \"{}\"", crate::error::one_line(&m.name));
            let passive = segments
                .iter()
                .filter(|s| s.muscle == i)
                .map(|s| s.tension)
                .fold(0.0, f64::max);
            let p = &m.params;
            if passive > PASSIVE_WARNING_MULTIPLE * p.max_force {
                let path = crate::observe::muscle_length(self, &relaxed, i);
                out.push(ModelWarning {
                    location: loc.clone(),
                    problem: format!(
                        "relaxed, it already pulls with {passive:.0} N of passive force in the initial \
                         pose ({:.1} x max_force {}): its path is {path:.3} m but slack_length + \
                         optimal_length is {:.3} m, so the fibre starts at {:.1} x its optimal length",
                        passive / p.max_force,
                        p.max_force,
                        p.slack_length + p.optimal_length,
                        (path - p.slack_length) / p.optimal_length
                    ),
                    fix: format!(
                        "a slack_length of {:.3} m would put the relaxed fibre at its optimal length \
                         (or lengthen optimal_length, or reroute the nodes)",
                        (path - p.optimal_length).max(0.0)
                    ),
                });
            }
            let on_body = |n: &Node| (n.kind != NodeKind::Free).then_some(n.body);
            let bodies: Vec<usize> = m.nodes.iter().filter_map(on_body).collect();
            if bodies.len() == m.nodes.len() && bodies.iter().all(|&b| b == bodies[0]) {
                out.push(ModelWarning {
                    location: format!("{loc}.nodes"),
                    problem: format!(
                        "every node lies on body \"{}\": the muscle spans no joint and cannot move anything",
                        self.bodies[bodies[0]].name
                    ),
                    fix: "attach the origin and the insertion to different bodies".into(),
                });
            }
        }
        out
    }

    /// Number of generalised coordinates.
    pub fn n_dof(&self) -> usize {
        self.n_dof
    }

    /// Number of strand segments over all muscles.
    pub fn n_segments(&self) -> usize {
        self.n_segments
    }

    /// Number of strand nodes over all muscles.
    pub fn n_nodes(&self) -> usize {
        self.n_nodes
    }

    /// Model name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// Index of the muscle called `name`.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Index of the measurement point called `name`.
    pub fn measure_index(&self, name: &str) -> Option<usize> {
        self.measures.iter().position(|m| m.name == name)
    }

    /// Total mass of the bodies (strand masses excluded), kg.
    pub fn total_body_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The initial state: the file's pose and velocities, initial activations, contact state
    /// derived from the pose.
    pub fn initial_state(&self) -> State {
        let mut state = State {
            time: 0.0,
            steps: 0,
            q: self.q0.clone(),
            v: self.v0.clone(),
            activation: self.muscles.iter().map(|m| m.initial_activation).collect(),
            fibre_length: vec![0.0; self.muscles.len()],
            // At rest the momentum is zero whatever the mass matrix (a moving start gets
            // M(q0) v0 from its first step).
            momentum: if self.v0.iter().all(|&x| x == 0.0) {
                crate::state::Momentum {
                    p: vec![0.0; self.n_dof],
                    v: self.v0.clone(),
                }
            } else {
                Default::default()
            },
            contact: ContactState::default(),
            active_rows: Vec::new(),
        };
        crate::step::events::initialize_contact(self, &mut state);
        self.equilibrate_fibres(&mut state);
        state
    }

    /// Set every compliant-tendon fibre of `state` to its static equilibrium (fibre at rest,
    /// fibre force equal to tendon force) at the state's pose and activations. Rigid-tendon
    /// muscles keep 0. `initial_state` calls this; call it after posing a state by hand.
    pub fn equilibrate_fibres(&self, state: &mut State) {
        state.fibre_length.resize(self.muscles.len(), 0.0);
        for (i, m) in self.muscles.iter().enumerate() {
            state.fibre_length[i] = if m.params.compliant_tendon() {
                let l = crate::observe::muscle_length(self, state, i);
                m.params.equilibrium_fibre_length(l, state.activation[i])
            } else {
                0.0
            };
        }
    }
}
