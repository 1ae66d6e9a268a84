//! An OpenSim 4 model file (`.osim`) => our model format ([`ModelSpec`]) and the notes on what
//! was represented differently, for the planar subset our engine can represent:
//!
//! - bodies (mass, mass centre, `Izz`; a `WeldJoint` merges its child into its parent, mass
//!   properties combined);
//! - joints: `PinJoint`, a `CustomJoint` whose one coordinate is a rotation about z with
//!   translations constant (folded into the joint's frame) or functions of it (`SimmSpline`,
//!   `PiecewiseLinearFunction`, `LinearFunction`, `Constant` along the parent frame's x and y:
//!   our `translation`, the knee of Delp-derived models), and the free planar root: a
//!   `PlanarJoint` or a `CustomJoint` with a z rotation and free x and y translations, to the
//!   ground;
//! - `PathPoint`s, `MovingPathPoint`s (our `moving`) and `ConditionalPathPoint`s (our
//!   `conditional`) of a hinge's coordinate; a via point on the chain of bodies its path
//!   crosses becomes a sliding node (one tension along the path, as OpenSim's);
//!   `Millard2012EquilibriumMuscle`s and `DeGrooteFregly2016Muscle`s with their
//!   default curves (our `"curves": "millard2012"` and `"degroote2016"`); `CoordinateLimitForce`s (the joint limits; else a coordinate's
//!   range); `HuntCrossleyForce` spheres against a half-space at y = 0; `Marker`s (measures).
//!
//! Anything else is refused with the element, its name and why ([`Error::Unsupported`]): a
//! joint axis or a translation out of the plane, other function kinds, a moving or
//! conditional point of the root's coordinates, wrap objects, other muscle types,
//! constraints, OpenSim 3 files (the message gives the one-line conversion with OpenSim 4's
//! Python package). Malformed XML is [`Error::Xml`] with its line and column.
//!
//! Frames. Our body's frame is its centre of mass, turned by a constant angle from OpenSim's
//! body frame so that each hinge's angle `theta_child - theta_parent` is its OpenSim
//! coordinate (same name, sign and zero): the joints take the coordinates' names. A path
//! point keeps its z (`NodeSpec::z`: in a planar model a point's z never changes, so OpenSim's
//! path length, which counts the z offsets between consecutive points, is ours). What a planar
//! model cannot hold is dropped and said in the notes: the change of a `MovingPathPoint`'s z
//! with its coordinate (its z at the coordinate's default is kept). A muscle's
//! `minimum_activation` (Millard's and Thelen's, 0.01 by default) is its `min_activation`.
//! The root's `<root>_tx`/`_ty` are its centre of mass.
//!
//! ```
//! let osim = r#"<OpenSimDocument Version="40000"><Model name="bar">
//!   <BodySet><objects><Body name="bar"><mass>2</mass><mass_center>0 0 0</mass_center>
//!     <inertia>0.1 0.1 0.1 0 0 0</inertia></Body></objects></BodySet>
//!   <JointSet><objects><PlanarJoint name="free">
//!     <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/bar</socket_child_frame>
//!     <coordinates><Coordinate name="bar_tilt"><default_value>0.1</default_value></Coordinate>
//!       <Coordinate name="bar_tx"/><Coordinate name="bar_ty"><default_value>1</default_value></Coordinate>
//!     </coordinates></PlanarJoint></objects></JointSet></Model></OpenSimDocument>"#;
//! let import = jump_osim::import::import_osim(osim, "bar.osim").unwrap();
//! let model = strand_sim::Model::from_spec(import.spec).unwrap();
//! assert_eq!(model.bodies[0].mass, 2.0);
//! ```

use crate::xml_read::{parse, sanitize, tag};
use crate::Error;
use roxmltree::Node;
use strand_sim::spec::{
    ActivationSpec, BodySpec, ConditionalSpec, FunctionSpec, GroundSpec, HuntCrossleySpec, JointSpec,
    MeasureSpec, MillardCurvesSpec, ModelSpec, MovingSpec, MuscleSpec, NodeKind, NodeSpec, SolverSpec,
    SphereSpec, ThelenCurvesSpec, TranslationSpec,
};

/// An imported model and the notes on what it represents differently.
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    /// Our model.
    pub spec: ModelSpec,
    /// One sentence each.
    pub notes: Vec<String>,
    /// The file's Hunt-Crossley contact as a compliant ground (`GroundSpec::hunt_crossley`),
    /// which [`Import::with_compliant_contact`] puts in `spec`; `None` if the file has none or
    /// its forces' parameters differ (a note says which).
    pub hunt_crossley: Option<HuntCrossleySpec>,
}

/// Which ground an imported model stands on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Contact {
    /// The file's: its Hunt-Crossley spheres as a compliant ground where one set of contact
    /// parameters describes them, else hard contacts (a note says why).
    #[default]
    File,
    /// Hard contacts: the rigid ground, each sphere's lowest point a contact corner
    /// (`--contact hard`).
    Hard,
    /// The compliant ground, refused when the file has no Hunt-Crossley contact that one set
    /// of parameters describes (`--contact hunt-crossley`).
    HuntCrossley,
}

impl Import {
    /// The import on the ground `contact` asks for; an error (why, in words) when
    /// [`Contact::HuntCrossley`] is asked of a file without such a contact.
    pub fn with_contact(self, contact: Contact) -> Result<Import, String> {
        let why = || {
            self.notes
                .iter()
                .find(|n| n.contains("--contact hunt-crossley"))
                .cloned()
                .unwrap_or_else(|| "it has no HuntCrossleyForce between spheres and a half-space".into())
        };
        match contact {
            Contact::Hard => Ok(self),
            Contact::File if self.hunt_crossley.is_none() => Ok(self),
            Contact::File => Ok(self.with_compliant_contact().expect("a Hunt-Crossley contact")),
            Contact::HuntCrossley => {
                let why = why();
                self.with_compliant_contact().ok_or(why)
            }
        }
    }

    /// The import with OpenSim's compliant contact instead of hard contacts
    /// (`jump import --contact hunt-crossley`): `None` when the file has no Hunt-Crossley
    /// contact that one set of parameters describes.
    pub fn with_compliant_contact(mut self) -> Option<Import> {
        let hc = self.hunt_crossley.clone()?;
        // The hard import stood the lowest contact corner on the ground; the spheres' lowest
        // point (up to a few mm from the corners that stand for them) stands there instead.
        let lowest = lowest_sphere_point(&self.spec, &hc)?;
        if let Some(p) = self.spec.bodies[0].position.as_mut() {
            p[1] -= lowest;
        }
        let ground = self.spec.ground.as_mut()?;
        ground.hunt_crossley = Some(hc);
        self.notes.retain(|n| !n.starts_with(HARD_CONTACT_NOTE));
        self.notes.push(format!(
            "The contact is OpenSim's: Hunt-Crossley spheres ({}) against a compliant ground.",
            ground
                .hunt_crossley
                .as_ref()
                .map(|h| h
                    .spheres
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "))
                .unwrap_or_default()
        ));
        Some(self)
    }
}

/// The lowest point of the spheres `hc` of `spec` in its initial pose, m (`None` if the
/// model without its ground does not load).
fn lowest_sphere_point(spec: &ModelSpec, hc: &HuntCrossleySpec) -> Option<f64> {
    let mut free = spec.clone();
    free.ground = None;
    let model = strand_sim::Model::from_spec(free).ok()?;
    let q = model.initial_state().q;
    let lowest = hc
        .spheres
        .iter()
        .map(|s| {
            let b = model.body_index(&s.body).expect("an imported body");
            let (sn, c) = q[3 * b + 2].sin_cos();
            q[3 * b + 1] + sn * s.centre[0] + c * s.centre[1] - s.radius
        })
        .fold(f64::INFINITY, f64::min);
    lowest.is_finite().then_some(lowest)
}

/// How the note on hard contacts begins.
const HARD_CONTACT_NOTE: &str = "The contact models differ";

/// A 2D rigid transform: a point `p` of the frame is `t + R(angle) p` in the outer frame.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Xf {
    t: [f64; 2],
    angle: f64,
}

impl Xf {
    const ID: Xf = Xf {
        t: [0.0, 0.0],
        angle: 0.0,
    };
    fn apply(self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        [self.t[0] + c * p[0] - s * p[1], self.t[1] + s * p[0] + c * p[1]]
    }
    fn then(self, inner: Xf) -> Xf {
        Xf {
            t: self.apply(inner.t),
            angle: self.angle + inner.angle,
        }
    }
    fn inverse(self) -> Xf {
        let (s, c) = (-self.angle).sin_cos();
        let t = [-(c * self.t[0] - s * self.t[1]), -(s * self.t[0] + c * self.t[1])];
        Xf {
            t,
            angle: -self.angle,
        }
    }
}

/// Reading context: the file name and the text (for line numbers).
struct Ctx<'a> {
    origin: &'a str,
    doc: &'a roxmltree::Document<'a>,
}

impl Ctx<'_> {
    fn line(&self, n: Node) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }
    fn name_of(n: Node) -> String {
        n.attribute("name")
            .map(str::to_string)
            .unwrap_or_else(|| n.tag_name().name().to_string())
    }
    fn value_error(&self, n: Node, why: impl Into<String>) -> Error {
        Error::Value {
            origin: self.origin.into(),
            line: self.line(n),
            element: n.tag_name().name().replace("__", "::"),
            name: Self::name_of(n),
            why: why.into(),
        }
    }
    fn unsupported(&self, n: Node, why: impl Into<String>) -> Error {
        Error::Unsupported {
            element: format!(
                "{}: line {}: {}",
                self.origin,
                self.line(n),
                n.tag_name().name().replace("__", "::")
            ),
            name: Self::name_of(n),
            why: why.into(),
        }
    }
    /// The text of child `tag`, trimmed, if present.
    fn text<'b>(&self, n: Node<'b, 'b>, tag: &str) -> Option<&'b str> {
        n.children()
            .find(|c| c.has_tag_name(tag))
            .map(|c| c.text().unwrap_or("").trim())
    }
    fn numbers(&self, n: Node, tag: &str, len: usize) -> Result<Option<Vec<f64>>, Error> {
        let Some(t) = self.text(n, tag) else {
            return Ok(None);
        };
        let v: Result<Vec<f64>, _> = t.split_whitespace().map(str::parse::<f64>).collect();
        match v {
            Ok(v) if v.len() == len && v.iter().all(|x| x.is_finite()) => Ok(Some(v)),
            _ => Err(self.value_error(n, format!("<{tag}> is {t:?}, expected {len} finite number(s)"))),
        }
    }
    fn number(&self, n: Node, tag: &str, default: Option<f64>) -> Result<f64, Error> {
        match self.numbers(n, tag, 1)? {
            Some(v) => Ok(v[0]),
            None => default.ok_or_else(|| self.value_error(n, format!("<{tag}> is missing"))),
        }
    }
    fn flag(&self, n: Node, tag: &str, default: bool) -> Result<bool, Error> {
        match self.text(n, tag) {
            None => Ok(default),
            Some("true") => Ok(true),
            Some("false") => Ok(false),
            Some(t) => Err(self.value_error(n, format!("<{tag}> is {t:?}, expected true or false"))),
        }
    }
}

/// The element children of `n`'s child `set`'s `<objects>` (or of `n` itself if `set` is
/// empty).
fn objects<'a>(n: Node<'a, 'a>, set: &str) -> Vec<Node<'a, 'a>> {
    let Some(s) = n.children().find(|c| c.has_tag_name(set)) else {
        return Vec::new();
    };
    s.children()
        .filter(|c| c.has_tag_name("objects"))
        .flat_map(|o| o.children().filter(|c| c.is_element()))
        .collect()
}

/// The last component of a frame path (`../../../bodyset/pelvis`, `/bodyset/pelvis`,
/// `pelvis_offset`, `/ground`).
fn last_component(path: &str) -> &str {
    path.trim().rsplit('/').next().unwrap_or("")
}

/// A body of the file with its mass properties.
struct OsimBody {
    name: String,
    mass: f64,
    com: [f64; 3],
    izz: f64,
}

/// Where a file's body went: `(our body index, transform from the file body's frame to our
/// body's frame)`.
#[derive(Clone, Copy)]
struct Placed {
    body: usize,
    xf: Xf,
    z: f64,
}

/// One side of a joint: the body and the joint frame in it (a 2D transform and the frame's z).
struct Side {
    body: Option<String>,
    xf: Xf,
    z: f64,
}

/// The largest `.osim` file [`import_osim_file`] reads (SCONE's models are about 150 kB).
pub const MAX_OSIM_BYTES: u64 = 64 << 20;

/// Why [`import_osim_file`] could not import a file: each message names the file (these are
/// `jump import`'s messages).
#[derive(Debug, thiserror::Error)]
pub enum ImportFileError {
    /// The file cannot be read.
    #[error("{path}: cannot read it: {source}")]
    Read {
        /// The file, as given.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Larger than any OpenSim model file ([`MAX_OSIM_BYTES`]).
    #[error("{path}: {size} bytes is larger than an OpenSim model file (at most {MAX_OSIM_BYTES})")]
    TooLarge {
        /// The file, as given.
        path: String,
        /// Its size, bytes.
        size: u64,
    },
    /// Not text.
    #[error("{path}: cannot read it as text: {source}")]
    NotText {
        /// The file, as given.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Read, but not imported ([`import_osim`]'s error).
    #[error("cannot import {path}: {source}")]
    Import {
        /// The file, as given.
        path: String,
        /// The cause (boxed: the import's errors are large).
        source: Box<Error>,
    },
}

/// [`import_osim`] of the file at `path` (at most [`MAX_OSIM_BYTES`]), named in errors as
/// given: what `jump import` and the Python package's `jump.Model.load` read.
pub fn import_osim_file(path: &std::path::Path) -> Result<Import, ImportFileError> {
    let shown = path.display().to_string();
    let size = std::fs::metadata(path)
        .map_err(|source| ImportFileError::Read {
            path: shown.clone(),
            source,
        })?
        .len();
    if size > MAX_OSIM_BYTES {
        return Err(ImportFileError::TooLarge { path: shown, size });
    }
    let text = std::fs::read_to_string(path).map_err(|source| ImportFileError::NotText {
        path: shown.clone(),
        source,
    })?;
    import_osim(&text, &shown).map_err(|source| ImportFileError::Import {
        path: shown,
        source: Box::new(source),
    })
}

/// Read `text`, an OpenSim 4 model file (`origin` names it in errors), into our format.
pub fn import_osim(text: &str, origin: &str) -> Result<Import, Error> {
    let clean = sanitize(text);
    let doc = parse(origin, &clean)?;
    let ctx = Ctx { origin, doc: &doc };
    let root = doc.root_element();
    if !root.has_tag_name("OpenSimDocument") {
        return Err(ctx.unsupported(
            root,
            "not an OpenSim model file (the root element is not OpenSimDocument)",
        ));
    }
    let version: u32 = root
        .attribute("Version")
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    if version < 40000 {
        return Err(ctx.unsupported(
            root,
            format!("OpenSim {version} format: only OpenSim 4 files (Version 40000 or later) are read; convert it with OpenSim 4 (pip install opensim): python -c \"import opensim as o; o.Model('IN').printToXML('OUT')\" with IN this file and OUT the new one"),
        ));
    }
    let model = root
        .children()
        .find(|c| c.has_tag_name("Model"))
        .ok_or_else(|| ctx.unsupported(root, "no <Model> element"))?;
    let mut notes = Vec::new();
    for (set, what) in [
        ("ConstraintSet", "constraints"),
        ("ComponentSet", "components"),
        ("ProbeSet", "probes"),
    ] {
        if let Some(o) = objects(model, set).first() {
            return Err(ctx.unsupported(*o, format!("{what} are not part of our model format")));
        }
    }
    if let Some(c) = objects(model, "ControllerSet").first() {
        notes.push(format!(
            "The controller \"{}\" is not imported (our controls come from the optimiser).",
            Ctx::name_of(*c)
        ));
    }
    let gravity = ctx
        .numbers(model, "gravity", 3)?
        .unwrap_or(vec![0.0, -9.80665, 0.0]);
    if gravity[2] != 0.0 {
        return Err(ctx.unsupported(model, "gravity has a z component: not a planar model"));
    }
    let bodies = read_bodies(&ctx, model)?;
    let frames = Frames::read(&ctx, model, &bodies)?;
    let mut b = build_tree(&ctx, model, &bodies, &frames, &mut notes)?;
    read_limits(&ctx, model, &mut b)?;
    let muscles = read_muscles(&ctx, model, &b, &mut notes)?;
    let (ground, hunt_crossley) = read_contacts(&ctx, model, &mut b, &mut notes)?;
    let mut measures = Vec::new();
    for m in objects(model, "MarkerSet") {
        let body = frames.body_of(&ctx, m, "socket_parent_frame")?;
        let p = ctx.numbers(m, "location", 3)?.unwrap_or(vec![0.0; 3]);
        let placed = b.place(&ctx, m, &body)?;
        measures.push(MeasureSpec {
            name: Ctx::name_of(m),
            body: b.bodies[placed.body].name.clone(),
            point: placed.xf.apply([p[0], p[1]]),
        });
    }
    if measures.is_empty() {
        let root = b.bodies[0].name.clone();
        notes.push(format!(
            "The file has no markers: the measure \"{root}\" (the root body's centre of mass) is added, for jump optimize's height."
        ));
        measures.push(MeasureSpec {
            name: root.clone(),
            body: root,
            point: [0.0, 0.0],
        });
    }
    let contact: Vec<String> = ground
        .as_ref()
        .and_then(|g| g.contact_bodies.clone())
        .unwrap_or_default();
    size_boxes(&mut b, &contact, &muscles, &measures);
    let spec = ModelSpec {
        name: model.attribute("name").unwrap_or("imported").to_string(),
        source: Some(format!(
            "Imported by jump from the OpenSim model {origin}.{}",
            ctx.text(model, "credits")
                .filter(|c| !c.is_empty())
                .map(|c| format!(" Credits: {c}"))
                .unwrap_or_default()
        )),
        gravity: [gravity[0], gravity[1]],
        timestep: 0.0005,
        bodies: b.bodies,
        joints: b.joints,
        ground,
        muscles,
        measures,
        solver: SolverSpec::default(),
        // Placed on the ground below (`stand_on_ground`).
        starts_airborne: false,
        standing: false,
        poses: Default::default(),
        curriculum: None,
    };
    notes.extend(b.notes);
    // The model checks' errors name the file the model came from.
    let named = |e: strand_sim::ModelError| Error::from(e.with_origin(&format!("{origin} (imported)")));
    let spec = stand_on_ground(spec, &mut notes).map_err(|e| match e {
        Error::Model(m) => named(m),
        other => other,
    })?;
    strand_sim::Model::from_spec(spec.clone()).map_err(named)?;
    Ok(Import {
        spec,
        notes,
        hunt_crossley,
    })
}

/// Raise the root so that no contact point starts below the ground (our loader refuses that;
/// OpenSim's default pose may have its spheres in the ground).
fn stand_on_ground(mut spec: ModelSpec, notes: &mut Vec<String>) -> Result<ModelSpec, Error> {
    let Some(g) = spec.ground.clone() else {
        return Ok(spec);
    };
    let mut free = spec.clone();
    free.ground = None;
    let model = strand_sim::Model::from_spec(free)?;
    let q = model.initial_state().q;
    let y_of = |b: usize, p: [f64; 2]| {
        let (s, c) = q[3 * b + 2].sin_cos();
        q[3 * b + 1] + s * p[0] + c * p[1]
    };
    let fb = model.body_index(&g.friction_body).expect("an imported body");
    let mut lowest = y_of(fb, g.friction_point);
    for name in g.contact_bodies.iter().flatten() {
        let b = model.body_index(name).expect("an imported body");
        for c in model.bodies[b].corners {
            lowest = lowest.min(y_of(b, c));
        }
    }
    if lowest != 0.0 {
        if let Some(p) = spec.bodies[0].position.as_mut() {
            p[1] -= lowest;
        }
        notes.push(if lowest < 0.0 {
            format!(
                "The default pose has contact points {:.4} m below the ground: the root is raised by that much.",
                -lowest
            )
        } else {
            format!(
                "The default pose has its lowest contact point {lowest:.4} m above the ground: the root is lowered by that much, so the model stands on the ground (SCONE lifts it until the feet carry 0.2 body weight)."
            )
        });
    }
    Ok(spec)
}

fn read_bodies(ctx: &Ctx, model: Node) -> Result<Vec<OsimBody>, Error> {
    let mut out = Vec::new();
    for n in objects(model, "BodySet") {
        if !n.has_tag_name("Body") {
            return Err(ctx.unsupported(n, "only <Body> elements are read in the BodySet"));
        }
        if let Some(w) = objects(n, "WrapObjectSet").first() {
            return Err(ctx.unsupported(
                *w,
                "wrap objects are not represented (our paths are straight between nodes)",
            ));
        }
        let com = ctx.numbers(n, "mass_center", 3)?.unwrap_or(vec![0.0; 3]);
        let inertia = ctx.numbers(n, "inertia", 6)?.unwrap_or(vec![0.0; 6]);
        out.push(OsimBody {
            name: Ctx::name_of(n),
            mass: ctx.number(n, "mass", None)?,
            com: [com[0], com[1], com[2]],
            izz: inertia[2],
        });
    }
    Ok(out)
}

/// The joints' offset frames, by `(joint name, frame name)`.
struct Frames<'a> {
    /// `(joint node, frame name, side)`.
    frames: Vec<(Node<'a, 'a>, String, Side)>,
    bodies: Vec<String>,
}

impl<'a> Frames<'a> {
    fn read(ctx: &Ctx, model: Node<'a, 'a>, bodies: &[OsimBody]) -> Result<Frames<'a>, Error> {
        let mut frames = Vec::new();
        let names: Vec<String> = bodies.iter().map(|b| b.name.clone()).collect();
        for j in objects(model, "JointSet") {
            for f in j
                .children()
                .filter(|c| c.has_tag_name("frames"))
                .flat_map(|c| c.children().filter(|x| x.is_element()))
            {
                if !f.has_tag_name("PhysicalOffsetFrame") {
                    return Err(ctx.unsupported(f, "only PhysicalOffsetFrames are read as joint frames"));
                }
                let parent = ctx
                    .text(f, "socket_parent")
                    .ok_or_else(|| ctx.value_error(f, "<socket_parent> is missing"))?;
                let body = body_name(ctx, f, parent, &names)?;
                let t = ctx.numbers(f, "translation", 3)?.unwrap_or(vec![0.0; 3]);
                let o = ctx.numbers(f, "orientation", 3)?.unwrap_or(vec![0.0; 3]);
                if o[0].abs() > 1e-12 || o[1].abs() > 1e-12 {
                    return Err(ctx.unsupported(
                        f,
                        format!("the frame is turned out of the plane (orientation {} {} {}): only rotations about z are planar", o[0], o[1], o[2]),
                    ));
                }
                frames.push((
                    j,
                    Ctx::name_of(f),
                    Side {
                        body,
                        xf: Xf {
                            t: [t[0], t[1]],
                            angle: o[2],
                        },
                        z: t[2],
                    },
                ));
            }
        }
        Ok(Frames {
            frames,
            bodies: names,
        })
    }

    /// The side a joint's socket names: one of its frames, or a body (or the ground) itself.
    fn side(&self, ctx: &Ctx, joint: Node, socket: &str) -> Result<Side, Error> {
        let path = ctx
            .text(joint, socket)
            .ok_or_else(|| ctx.value_error(joint, format!("<{socket}> is missing")))?;
        let last = last_component(path);
        if let Some((_, _, s)) = self
            .frames
            .iter()
            .find(|(j, name, _)| *j == joint && name == last)
        {
            return Ok(Side {
                body: s.body.clone(),
                xf: s.xf,
                z: s.z,
            });
        }
        Ok(Side {
            body: body_name(ctx, joint, path, &self.bodies)?,
            xf: Xf::ID,
            z: 0.0,
        })
    }

    /// The body (never the ground) a path point, marker or sphere is on.
    fn body_of(&self, ctx: &Ctx, n: Node, socket: &str) -> Result<String, Error> {
        let path = ctx
            .text(n, socket)
            .ok_or_else(|| ctx.value_error(n, format!("<{socket}> is missing")))?;
        body_name(ctx, n, path, &self.bodies)?.ok_or_else(|| {
            ctx.unsupported(
                n,
                "a point on the ground is not part of our model format (a strand's ends are on bodies)",
            )
        })
    }
}

/// The body a frame path names (`None` for the ground).
fn body_name(ctx: &Ctx, n: Node, path: &str, bodies: &[String]) -> Result<Option<String>, Error> {
    let last = last_component(path);
    if last == "ground" {
        return Ok(None);
    }
    if bodies.iter().any(|b| b == last) {
        return Ok(Some(last.to_string()));
    }
    Err(ctx.unsupported(
        n,
        format!("the frame {path:?} is not a body or the ground (frames on frames are not read)"),
    ))
}

/// The tree under construction: our bodies and joints, where each file body went.
struct Built {
    bodies: Vec<BodySpec>,
    joints: Vec<JointSpec>,
    /// Per file body: where it went.
    placed: Vec<(String, Placed)>,
    /// Per our body: its mass centre's z (for the notes) and the file bodies merged into it.
    notes: Vec<String>,
    /// Per joint: the coordinate's range (rad).
    ranges: Vec<Option<[f64; 2]>>,
    /// Per joint: the coordinate's default value (rad).
    defaults: Vec<f64>,
    /// The root's coordinate names.
    root_coordinates: Vec<String>,
}

impl Built {
    fn place(&self, ctx: &Ctx, n: Node, body: &str) -> Result<Placed, Error> {
        self.placed
            .iter()
            .find(|(b, _)| b == body)
            .map(|(_, p)| *p)
            .ok_or_else(|| {
                ctx.unsupported(
                    n,
                    format!("body \"{body}\" is not connected to the ground through joints"),
                )
            })
    }
}

/// A joint of the file, classified.
enum Kind {
    /// A hinge, and how its child moves besides turning (`None`: it only turns).
    Hinge(Option<HingeMoves>),
    /// The free planar root: tilt, tx, ty coordinates.
    Free,
    /// A weld.
    Weld,
}

/// A CustomJoint hinge's translations, in its parent frame: a function of the coordinate or a
/// constant per axis (x, y), and the constant z (dropped: the plane).
struct HingeMoves {
    x: FunctionSpec,
    y: FunctionSpec,
    z: f64,
}

impl HingeMoves {
    /// Does the child move with the coordinate (else the moves are constants, folded into the
    /// joint's frame)?
    fn follows(&self) -> bool {
        !(matches!(self.x, FunctionSpec::Constant { .. }) && matches!(self.y, FunctionSpec::Constant { .. }))
    }
    fn constant(f: &FunctionSpec) -> f64 {
        match f {
            FunctionSpec::Constant { value } => *value,
            _ => 0.0,
        }
    }
}

/// An OpenSim function element (`Constant`, `LinearFunction`, `PiecewiseLinearFunction`,
/// `SimmSpline`) as ours; any other kind is refused naming it.
fn read_function(ctx: &Ctx, f: Node) -> Result<FunctionSpec, Error> {
    let list = |tag: &str| -> Result<Vec<f64>, Error> {
        let t = ctx
            .text(f, tag)
            .ok_or_else(|| ctx.value_error(f, format!("<{tag}> is missing")))?;
        t.split_whitespace()
            .map(|x| x.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| ctx.value_error(f, format!("<{tag}> is {t:?}, expected finite numbers")))
    };
    let spec = match f.tag_name().name() {
        "Constant" => FunctionSpec::Constant {
            value: ctx.number(f, "value", Some(0.0))?,
        },
        "LinearFunction" => {
            let c = ctx.numbers(f, "coefficients", 2)?.unwrap_or(vec![1.0, 0.0]);
            FunctionSpec::Linear {
                slope: c[0],
                intercept: c[1],
            }
        }
        "PiecewiseLinearFunction" => FunctionSpec::PiecewiseLinear {
            x: list("x")?,
            y: list("y")?,
        },
        "SimmSpline" => FunctionSpec::SimmSpline {
            x: list("x")?,
            y: list("y")?,
        },
        other => {
            return Err(ctx.unsupported(
                f,
                format!("a {other} is not read (the functions read: Constant, LinearFunction, PiecewiseLinearFunction, SimmSpline)"),
            ))
        }
    };
    strand_sim::functions::Function::new(&spec)
        .map_err(|e| ctx.value_error(f, format!("<{}>: {}", e.field, e.problem)))?;
    Ok(spec)
}

/// Classify a joint (refusing what is not planar).
fn classify<'a>(ctx: &Ctx, j: Node<'a, 'a>) -> Result<(Kind, Vec<Node<'a, 'a>>), Error> {
    let coords: Vec<Node> = j
        .children()
        .filter(|c| c.has_tag_name("coordinates"))
        .flat_map(|c| c.children().filter(|x| x.has_tag_name("Coordinate")))
        .collect();
    for c in &coords {
        if ctx.flag(*c, "locked", false)? {
            return Err(ctx.unsupported(
                *c,
                "a locked coordinate is not represented (weld the joint instead)",
            ));
        }
        if ctx.text(*c, "prescribed_function").is_some_and(|t| !t.is_empty())
            || ctx.flag(*c, "prescribed", false)?
        {
            return Err(ctx.unsupported(*c, "a prescribed coordinate is not represented"));
        }
    }
    let tag = j.tag_name().name();
    match tag {
        "PinJoint" | "PlanarJoint" => {
            let (kind, want) = if tag == "PinJoint" {
                (Kind::Hinge(None), 1)
            } else {
                (Kind::Free, 3)
            };
            if coords.len() != want {
                return Err(ctx.unsupported(
                    j,
                    format!(
                        "a {tag} has {want} coordinate(s) in its <coordinates>, this one {}",
                        coords.len()
                    ),
                ));
            }
            Ok((kind, coords))
        }
        "WeldJoint" => Ok((Kind::Weld, coords)),
        "CustomJoint" => classify_custom(ctx, j, coords),
        other => Err(ctx.unsupported(
            j,
            format!("{other} is not read: the planar subset is PinJoint, PlanarJoint, WeldJoint and CustomJoints of z rotations and free, constant or coordinate-following translations"),
        )),
    }
}

/// A CustomJoint: a hinge (one z rotation; translations constant or functions of its
/// coordinate, in the parent frame) or the free root (a z rotation and free x and y
/// translations).
fn classify_custom<'a>(
    ctx: &Ctx,
    j: Node<'a, 'a>,
    coords: Vec<Node<'a, 'a>>,
) -> Result<(Kind, Vec<Node<'a, 'a>>), Error> {
    let st = j
        .children()
        .find(|c| c.has_tag_name("SpatialTransform"))
        .ok_or_else(|| ctx.value_error(j, "<SpatialTransform> is missing"))?;
    let mut order: Vec<Node> = Vec::new();
    // The hinge's translations per axis (x, y, z): a function of its coordinate or a constant.
    let mut moves: [Option<FunctionSpec>; 3] = [None, None, None];
    let mut moves_at: Option<Node> = None;
    for axis in st.children().filter(|c| c.has_tag_name("TransformAxis")) {
        let name = axis.attribute("name").unwrap_or("");
        let cs: Vec<&str> = ctx
            .text(axis, "coordinates")
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let dir = ctx.numbers(axis, "axis", 3)?.unwrap_or(vec![0.0; 3]);
        let function = axis
            .children()
            .find(|c| c.is_element() && !c.has_tag_name("coordinates") && !c.has_tag_name("axis"));
        let fname = function.map(|f| f.tag_name().name()).unwrap_or("");
        let rotation = name.starts_with("rotation");
        // The translation axis (0 x, 1 y, 2 z), for a translation along a frame axis.
        let along = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            .iter()
            .position(|a| *a == dir[..]);
        if cs.is_empty() {
            let constant = match function {
                None => 0.0,
                Some(f) if f.has_tag_name("Constant") => ctx.number(f, "value", Some(0.0))?,
                Some(f) => return Err(ctx.unsupported(f, format!("{name} has a {fname} but no coordinate"))),
            };
            if constant != 0.0 && rotation {
                return Err(ctx.unsupported(
                    axis,
                    format!(
                        "{name} is a constant rotation of {constant} rad: fold it into the joint's frames"
                    ),
                ));
            }
            if constant != 0.0 {
                let Some(a) = along else {
                    return Err(ctx.unsupported(
                        axis,
                        format!(
                            "{name} is a constant translation along ({} {} {}); only the frame's x, y and z axes are read",
                            dir[0], dir[1], dir[2]
                        ),
                    ));
                };
                if moves[a].is_some() {
                    return Err(ctx.unsupported(
                        axis,
                        format!("{name} translates along an axis another translation already moves along"),
                    ));
                }
                moves[a] = Some(FunctionSpec::Constant { value: constant });
                moves_at.get_or_insert(axis);
            }
            continue;
        }
        if cs.len() > 1 {
            return Err(ctx.unsupported(axis, format!("{name} follows {} coordinates", cs.len())));
        }
        let linear_identity = function.is_some_and(|f| {
            f.has_tag_name("LinearFunction")
                && ctx
                    .numbers(f, "coefficients", 2)
                    .ok()
                    .flatten()
                    .is_some_and(|c| c == [1.0, 0.0])
        });
        if !rotation {
            // A translation that follows a coordinate: the free root's own, or a moving hinge's.
            let own = linear_identity
                && coords.iter().any(|c| Ctx::name_of(*c) == cs[0])
                && !order.iter().any(|o| Ctx::name_of(*o) == cs[0]);
            if coords.len() == 1 {
                if Ctx::name_of(coords[0]) != cs[0] {
                    return Err(ctx.value_error(
                        axis,
                        format!("coordinate \"{}\" is not one of the joint's", cs[0]),
                    ));
                }
                let Some(f) = function else {
                    return Err(ctx.value_error(axis, format!("{name} has no function")));
                };
                let Some(a) = along else {
                    return Err(ctx.unsupported(
                        axis,
                        format!(
                            "{name} moves along ({} {} {}); only the frame's x, y and z axes are read",
                            dir[0], dir[1], dir[2]
                        ),
                    ));
                };
                let spec = read_function(ctx, f)?;
                if a == 2 && !matches!(spec, FunctionSpec::Constant { .. }) {
                    return Err(ctx.unsupported(
                        axis,
                        format!(
                            "{name} moves the child along z with \"{}\": out of the plane",
                            cs[0]
                        ),
                    ));
                }
                if moves[a].is_some() {
                    return Err(ctx.unsupported(
                        axis,
                        format!("{name} translates along an axis another translation already moves along"),
                    ));
                }
                moves[a] = Some(spec);
                moves_at.get_or_insert(axis);
                continue;
            }
            if !own {
                return Err(ctx.unsupported(
                    j,
                    format!(
                        "its {name} follows coordinate \"{}\" through a {fname}: only a hinge's translations may follow its coordinate (the free root's are its own)",
                        cs[0]
                    ),
                ));
            }
        } else if !linear_identity {
            return Err(ctx.unsupported(
                axis,
                format!(
                    "{name} follows \"{}\" through a {fname}, not as the coordinate itself",
                    cs[0]
                ),
            ));
        }
        if (dir[0].abs() > 1e-12 || dir[1].abs() > 1e-12) && rotation {
            return Err(ctx.unsupported(
                axis,
                format!(
                    "{name} turns about ({} {} {}): only rotations about z are planar",
                    dir[0], dir[1], dir[2]
                ),
            ));
        }
        if !rotation && dir[2].abs() > 1e-12 {
            return Err(ctx.unsupported(
                axis,
                format!(
                    "{name} moves along ({} {} {}), out of the plane",
                    dir[0], dir[1], dir[2]
                ),
            ));
        }
        if rotation && dir[2] < 0.0 {
            return Err(ctx.unsupported(
                axis,
                format!("{name} turns about -z: write the axis as 0 0 1 with the coordinate's sign flipped"),
            ));
        }
        if !(rotation || dir == [1.0, 0.0, 0.0] || dir == [0.0, 1.0, 0.0]) {
            return Err(ctx.unsupported(
                axis,
                format!(
                    "{name} moves along ({} {} {}); only x and y axes are read",
                    dir[0], dir[1], dir[2]
                ),
            ));
        }
        let c = coords
            .iter()
            .find(|c| Ctx::name_of(**c) == cs[0])
            .ok_or_else(|| {
                ctx.value_error(
                    axis,
                    format!("coordinate \"{}\" is not one of the joint's", cs[0]),
                )
            })?;
        order.push(*c);
    }
    let [mx, my, mz] = moves;
    // A constant z of the free root moves the whole model out of the plane: no z offset
    // between any two points changes.
    let planar_root = mx.is_none()
        && my.is_none()
        && mz
            .as_ref()
            .is_none_or(|z| matches!(z, FunctionSpec::Constant { .. }));
    let hinge_moves = (mx.is_some() || my.is_some() || mz.is_some()).then(|| HingeMoves {
        x: mx.unwrap_or(FunctionSpec::Constant { value: 0.0 }),
        y: my.unwrap_or(FunctionSpec::Constant { value: 0.0 }),
        z: mz.as_ref().map_or(0.0, HingeMoves::constant),
    });
    match order.len() {
        1 => Ok((Kind::Hinge(hinge_moves), order)),
        3 if planar_root => Ok((Kind::Free, order)),
        3 => Err(ctx.unsupported(
            moves_at.unwrap_or(j),
            "a free root with translations besides its own coordinates' is not represented: fold them into the joint's frames",
        )),
        n => Err(ctx.unsupported(
            j,
            format!(
                "{n} coordinates: a planar CustomJoint is a hinge (one) or the free root (rotation, x, y)"
            ),
        )),
    }
}

/// Bodies and joints from the ground down (breadth first), welds merged.
fn build_tree(
    ctx: &Ctx,
    model: Node,
    bodies: &[OsimBody],
    frames: &Frames,
    notes: &mut Vec<String>,
) -> Result<Built, Error> {
    let joints: Vec<Node> = objects(model, "JointSet");
    let mut sides = Vec::new();
    for j in &joints {
        let parent = frames.side(ctx, *j, "socket_parent_frame")?;
        let child = frames.side(ctx, *j, "socket_child_frame")?;
        let Some(cb) = child.body.clone() else {
            return Err(ctx.unsupported(
                *j,
                "the ground is the joint's child: write the joint with the ground as its parent",
            ));
        };
        sides.push((parent, child, cb));
    }
    let mut built = Built {
        bodies: Vec::new(),
        joints: Vec::new(),
        placed: Vec::new(),
        notes: Vec::new(),
        ranges: Vec::new(),
        defaults: Vec::new(),
        root_coordinates: Vec::new(),
    };
    // Our bodies' mass properties as welds accumulate: (mass, com (in our frame, before the
    // final shift), inertia about the frame origin, z of com).
    struct Acc {
        mass: f64,
        first: [f64; 2],
        second: f64,
    }
    let mut acc: Vec<Acc> = Vec::new();
    let mut merged_into: Vec<Vec<String>> = Vec::new();
    // The root.
    let roots: Vec<usize> = sides
        .iter()
        .enumerate()
        .filter(|(_, s)| s.0.body.is_none())
        .map(|(i, _)| i)
        .collect();
    if roots.len() != 1 {
        return Err(ctx.unsupported(
            model,
            format!(
                "{} joints hang from the ground: our model has one root (a free planar body)",
                roots.len()
            ),
        ));
    }
    let find_body = |name: &str| {
        bodies
            .iter()
            .find(|b| b.name == name)
            .expect("a checked body name")
    };
    let mut queue: Vec<usize> = roots.clone();
    let mut done = vec![false; joints.len()];
    let mut k = 0;
    while k < queue.len() {
        let ji = queue[k];
        k += 1;
        if done[ji] {
            continue;
        }
        done[ji] = true;
        let j = joints[ji];
        let (parent, child, cb) = (&sides[ji].0, &sides[ji].1, &sides[ji].2);
        if built.placed.iter().any(|(b, _)| b == cb) {
            return Err(ctx.unsupported(
                j,
                format!("body \"{cb}\" is the child of two joints: a closed loop"),
            ));
        }
        let (kind, coords) = classify(ctx, j)?;
        let ob = find_body(cb);
        match kind {
            Kind::Free => {
                if parent.body.is_some() {
                    return Err(ctx.unsupported(j, "a free planar joint between two bodies is not represented (our only free body is the root)"));
                }
                let vals: Vec<f64> = coords
                    .iter()
                    .map(|c| ctx.number(*c, "default_value", Some(0.0)))
                    .collect::<Result<_, _>>()?;
                let (tilt, tx, ty) = (vals[0], vals[1], vals[2]);
                // The child frame in ground; our frame turned so that our angle is the tilt.
                let frame_in_ground = parent.xf.then(Xf {
                    t: [tx, ty],
                    angle: tilt,
                });
                let body_in_ground = frame_in_ground.then(child.xf.inverse());
                let delta = tilt - body_in_ground.angle;
                let xf = Xf {
                    t: [0.0, 0.0],
                    angle: -delta,
                }; // file frame -> our (pre-shift) frame
                built.placed.push((cb.clone(), Placed { body: 0, xf, z: 0.0 }));
                let com = xf.apply([ob.com[0], ob.com[1]]);
                // The pre-shift origin (the file body's); moved to the centre of mass below.
                built.bodies.push(body_spec(ob, tilt, Some(body_in_ground.t)));
                acc.push(Acc {
                    mass: ob.mass,
                    first: [ob.mass * com[0], ob.mass * com[1]],
                    second: ob.izz + ob.mass * (com[0] * com[0] + com[1] * com[1]),
                });
                merged_into.push(vec![cb.clone()]);
                built.root_coordinates = coords.iter().map(|c| Ctx::name_of(*c)).collect();
            }
            Kind::Weld | Kind::Hinge(_) => {
                let pb = parent.body.clone().ok_or_else(|| {
                    ctx.unsupported(j, "a hinge or weld to the ground is not represented (our root is free in the plane; a fixed body has no hinge to the ground)")
                })?;
                let pp = built.place(ctx, j, &pb)?;
                // The joint frame in our parent's (pre-shift) frame.
                let jf = pp.xf.then(parent.xf);
                if let Kind::Weld = kind {
                    // The child's file frame in our parent's frame: the joint frames coincide.
                    let cxf = jf.then(child.xf.inverse());
                    let z = pp.z + parent.z - child.z;
                    built.placed.push((
                        cb.clone(),
                        Placed {
                            body: pp.body,
                            xf: cxf,
                            z,
                        },
                    ));
                    let com = cxf.apply([ob.com[0], ob.com[1]]);
                    let a = &mut acc[pp.body];
                    a.mass += ob.mass;
                    a.first[0] += ob.mass * com[0];
                    a.first[1] += ob.mass * com[1];
                    a.second += ob.izz + ob.mass * (com[0] * com[0] + com[1] * com[1]);
                    merged_into[pp.body].push(cb.clone());
                } else {
                    let c = coords[0];
                    let q = ctx.number(c, "default_value", Some(0.0))?;
                    let range = ctx.numbers(c, "range", 2)?.map(|r| [r[0], r[1]]);
                    // Our child frame: turned so that our joint angle is the coordinate.
                    // theta_child_ours = theta_parent_ours + q, i.e. the child's joint frame
                    // at angle (jf.angle + q) in our parent's frame, and our child frame at
                    // angle q from our parent frame: file child frame -> ours turns by
                    // (jf.angle - child.xf.angle).
                    let delta = jf.angle - child.xf.angle;
                    let xf = Xf {
                        t: [0.0, 0.0],
                        angle: delta,
                    };
                    let ci = built.bodies.len();
                    built.placed.push((
                        cb.clone(),
                        Placed {
                            body: ci,
                            xf,
                            z: pp.z + parent.z - child.z,
                        },
                    ));
                    let parent_angle = built.bodies[pp.body].angle;
                    let com = xf.apply([ob.com[0], ob.com[1]]);
                    built.bodies.push(body_spec(ob, parent_angle + q, None));
                    acc.push(Acc {
                        mass: ob.mass,
                        first: [ob.mass * com[0], ob.mass * com[1]],
                        second: ob.izz + ob.mass * (com[0] * com[0] + com[1] * com[1]),
                    });
                    merged_into.push(vec![cb.clone()]);
                    // Anchors in the pre-shift frames (shifted to the centres of mass below).
                    let child_anchor = xf.then(child.xf).t;
                    // The child's translations are in the joint's parent frame (OpenSim's
                    // CustomJoint): constants fold into the parent anchor, functions of the
                    // coordinate make the anchor move with it.
                    let mut parent_anchor = jf.t;
                    let mut translation = None;
                    if let Kind::Hinge(Some(m)) = kind {
                        if m.follows() {
                            translation = Some(TranslationSpec {
                                frame_angle: jf.angle,
                                x: m.x,
                                y: m.y,
                            });
                        } else {
                            let (cx, cy) = (HingeMoves::constant(&m.x), HingeMoves::constant(&m.y));
                            parent_anchor = jf.apply([cx, cy]);
                        }
                        if m.z != 0.0 {
                            built.placed.last_mut().expect("just placed").1.z += m.z;
                        }
                    }
                    built.joints.push(JointSpec {
                        name: Ctx::name_of(c),
                        parent: built.bodies[pp.body].name.clone(),
                        child: ob.name.clone(),
                        parent_anchor,
                        child_anchor,
                        limits: None,
                        translation,
                    });
                    built.ranges.push(range);
                    built.defaults.push(q);
                }
            }
        }
        for (i, s) in sides.iter().enumerate() {
            if !done[i] && s.0.body.as_deref() == Some(cb.as_str()) {
                queue.push(i);
            }
        }
    }
    if let Some(i) = (0..joints.len()).find(|&i| !done[i]) {
        return Err(ctx.unsupported(
            joints[i],
            "the joint is not connected to the ground through the others",
        ));
    }
    if let Some(b) = bodies
        .iter()
        .find(|b| !built.placed.iter().any(|(p, _)| *p == b.name))
    {
        return Err(Error::Unsupported {
            element: format!("{}: Body", ctx.origin),
            name: b.name.clone(),
            why: "no joint connects it to the ground".into(),
        });
    }
    // Shift every frame to its body's centre of mass; mass properties combined.
    let mut shift = Vec::with_capacity(acc.len());
    for (i, a) in acc.iter().enumerate() {
        let c = [a.first[0] / a.mass, a.first[1] / a.mass];
        let izz = a.second - a.mass * (c[0] * c[0] + c[1] * c[1]);
        built.bodies[i].mass = a.mass;
        built.bodies[i].inertia = izz;
        shift.push(c);
        if merged_into[i].len() > 1 {
            built.notes.push(format!(
                "Bodies {} are welded: one body \"{}\" of {} kg.",
                merged_into[i].join(", "),
                built.bodies[i].name,
                a.mass
            ));
        }
    }
    for (_, p) in &mut built.placed {
        let c = shift[p.body];
        p.xf.t = [p.xf.t[0] - c[0], p.xf.t[1] - c[1]];
    }
    for j in &mut built.joints {
        let (pi, ci) = (
            built
                .bodies
                .iter()
                .position(|b| b.name == j.parent)
                .expect("placed"),
            built
                .bodies
                .iter()
                .position(|b| b.name == j.child)
                .expect("placed"),
        );
        j.parent_anchor = [
            j.parent_anchor[0] - shift[pi][0],
            j.parent_anchor[1] - shift[pi][1],
        ];
        j.child_anchor = [j.child_anchor[0] - shift[ci][0], j.child_anchor[1] - shift[ci][1]];
    }
    // The root's position: its (combined) centre of mass.
    if let Some(origin) = built.bodies[0].position {
        let c = shift[0];
        let (s, co) = built.bodies[0].angle.sin_cos();
        built.bodies[0].position = Some([origin[0] + co * c[0] - s * c[1], origin[1] + s * c[0] + co * c[1]]);
    }
    let root = built.bodies[0].name.clone();
    let ours = [format!("{root}_tilt"), format!("{root}_tx"), format!("{root}_ty")];
    if built.root_coordinates != ours {
        notes.push(format!(
            "The root's coordinates {} are named {} here.",
            built.root_coordinates.join(", "),
            ours.join(", ")
        ));
    }
    notes.push(format!(
        "The root's {root}_tx and {root}_ty are the position of its centre of mass (OpenSim's: of its joint frame)."
    ));
    Ok(built)
}

fn body_spec(b: &OsimBody, angle: f64, position: Option<[f64; 2]>) -> BodySpec {
    BodySpec {
        name: b.name.clone(),
        mass: b.mass,
        inertia: b.izz,
        size: [0.1, 0.05],
        angle,
        position,
        velocity: [0.0; 3],
        fixed: false,
        source: Some("imported from OpenSim".into()),
    }
}

/// Joint limits: a CoordinateLimitForce's, else the coordinate's range.
fn read_limits(ctx: &Ctx, model: Node, b: &mut Built) -> Result<(), Error> {
    let mut from_force = vec![false; b.joints.len()];
    for f in objects(model, "ForceSet")
        .into_iter()
        .filter(|f| f.has_tag_name("CoordinateLimitForce"))
    {
        let c = ctx.text(f, "coordinate").unwrap_or("");
        let Some(j) = b.joints.iter().position(|j| j.name == c) else {
            if b.root_coordinates.iter().any(|r| r == c) {
                b.notes.push(format!(
                    "The CoordinateLimitForce \"{}\" on the root's {c} is not represented.",
                    Ctx::name_of(f)
                ));
                continue;
            }
            return Err(ctx.value_error(f, format!("coordinate \"{c}\" is not a hinge's")));
        };
        let lo = ctx.number(f, "lower_limit", None)?.to_radians();
        let hi = ctx.number(f, "upper_limit", None)?.to_radians();
        b.joints[j].limits = Some([lo.min(hi), lo.max(hi)]);
        from_force[j] = true;
    }
    let mut n_soft = 0;
    for (j, joint) in b.joints.iter_mut().enumerate() {
        if !from_force[j] {
            joint.limits = b.ranges[j];
        } else {
            n_soft += 1;
        }
    }
    if n_soft > 0 {
        b.notes.push(format!(
            "{n_soft} CoordinateLimitForce(s) are hard joint limits here."
        ));
    }
    Ok(())
}

/// The Millard curve properties that must keep their defaults (a file that changes one is
/// refused); the active and passive force-length shapes are read (MILLARD_SHAPE).
/// DeGrooteFregly2016Muscle's curve properties and their defaults (OpenSim 4.6): another value
/// changes its curves, which are not ours then.
const DEGROOTE_DEFAULTS: &[(&str, f64)] = &[
    ("active_force_width_scale", 1.0),
    ("passive_fiber_strain_at_one_norm_force", 0.6),
];

const CURVE_DEFAULTS: &[(&str, &[(&str, f64)])] = &[
    ("ActiveForceLengthCurve", &[("minimum_value", 0.0)]),
    (
        "ForceVelocityCurve",
        &[
            ("concentric_slope_at_vmax", 0.0),
            ("concentric_slope_near_vmax", 0.25),
            ("isometric_slope", 5.0),
            ("eccentric_slope_at_vmax", 0.0),
            ("eccentric_slope_near_vmax", 0.15),
            ("max_eccentric_velocity_force_multiplier", 1.4),
            ("concentric_curviness", 0.6),
            ("eccentric_curviness", 0.9),
        ],
    ),
];

/// The Millard curve shape a file may set: (curve element, property) in MillardCurvesSpec's
/// order.
const MILLARD_SHAPE: [(&str, &str); 9] = [
    ("ActiveForceLengthCurve", "min_norm_active_fiber_length"),
    ("ActiveForceLengthCurve", "transition_norm_fiber_length"),
    ("ActiveForceLengthCurve", "max_norm_active_fiber_length"),
    ("ActiveForceLengthCurve", "shallow_ascending_slope"),
    ("FiberForceLengthCurve", "strain_at_zero_force"),
    ("FiberForceLengthCurve", "strain_at_one_norm_force"),
    ("FiberForceLengthCurve", "stiffness_at_low_force"),
    ("FiberForceLengthCurve", "stiffness_at_one_norm_force"),
    ("FiberForceLengthCurve", "curviness"),
];

/// A Millard muscle's active and passive force-length shape as its file sets it (None where
/// it sets nothing: the default curves), checked against OpenSim's conditions.
fn millard_shape(ctx: &Ctx, m: Node) -> Result<Option<MillardCurvesSpec>, Error> {
    let mut v: [Option<f64>; 9] = [None; 9];
    for (slot, (curve, prop)) in v.iter_mut().zip(MILLARD_SHAPE) {
        if let Some(c) = m.children().find(|c| c.has_tag_name(curve)) {
            *slot = ctx.numbers(c, prop, 1)?.map(|x| x[0]);
        }
    }
    if v.iter().all(Option::is_none) {
        return Ok(None);
    }
    let spec = MillardCurvesSpec {
        min_norm_active_fiber_length: v[0],
        transition_norm_fiber_length: v[1],
        max_norm_active_fiber_length: v[2],
        shallow_ascending_slope: v[3],
        strain_at_zero_force: v[4],
        strain_at_one_norm_force: v[5],
        stiffness_at_low_force: v[6],
        stiffness_at_one_norm_force: v[7],
        curviness: v[8],
    };
    if let Err((prop, why)) = spec.shape().check() {
        let curve = MILLARD_SHAPE.iter().find(|(_, p)| *p == prop).map_or("", |c| c.0);
        let at = m.children().find(|c| c.has_tag_name(curve)).unwrap_or(m);
        return Err(ctx.value_error(at, format!("{prop}: {why}")));
    }
    Ok(Some(spec))
}

/// A Thelen2003Muscle's curve parameters, `None` where every one is OpenSim's default; its
/// largest pennation and its minimum activation must be OpenSim's defaults (the ones our
/// engine uses), named otherwise.
fn thelen_shape(ctx: &Ctx, m: Node, a_min: f64) -> Result<Option<ThelenCurvesSpec>, Error> {
    let get = |prop: &str| -> Result<Option<f64>, Error> { Ok(ctx.numbers(m, prop, 1)?.map(|v| v[0])) };
    let max_pennation = strand_sim::muscle_law::MIN_COS_PENNATION.acos();
    if let Some(p) = get("maximum_pennation_angle")? {
        if (p - max_pennation).abs() > 1e-9 {
            return Err(ctx.unsupported(m, format!("maximum_pennation_angle is {p} (default acos(0.1) = {max_pennation:.6}): only OpenSim's default largest pennation is ours")));
        }
    }
    if (a_min - strand_sim::curves::thelen::MIN_ACTIVATION).abs() > 1e-12 {
        return Err(ctx.unsupported(m, format!("minimum_activation is {a_min} (default 0.01): a Thelen muscle's force-velocity relation here uses OpenSim's default 0.01")));
    }
    let spec = ThelenCurvesSpec {
        fmax_muscle_strain: get("FmaxMuscleStrain")?,
        kshape_active: get("KshapeActive")?,
        kshape_passive: get("KshapePassive")?,
        af: get("Af")?,
        flen: get("Flen")?,
        fv_linear_extrap_threshold: get("fv_linear_extrap_threshold")?,
    };
    if let Err((prop, why)) = spec.shape().check() {
        return Err(ctx.value_error(m, format!("{prop}: {why}")));
    }
    let d = strand_sim::curves::thelen::ThelenShape::default();
    Ok((spec.shape() != d).then_some(spec))
}

/// The muscles, each path point with its z.
fn read_muscles(
    ctx: &Ctx,
    model: Node,
    b: &Built,
    notes: &mut Vec<String>,
) -> Result<Vec<MuscleSpec>, Error> {
    let frames_bodies: Vec<String> = b.placed.iter().map(|(n, _)| n.clone()).collect();
    let mut out = Vec::new();
    let mut z_moving = Vec::new();
    for m in objects(model, "ForceSet") {
        let t = m.tag_name().name();
        match t {
            "Millard2012EquilibriumMuscle" | "DeGrooteFregly2016Muscle" | "Thelen2003Muscle" => {}
            "CoordinateLimitForce" | "HuntCrossleyForce" => continue,
            _ if t.ends_with("Muscle") => {
                return Err(ctx.unsupported(
                    m,
                    format!(
                        "{t} is not read (the subset: Millard2012EquilibriumMuscle, with its default curves or its own active and passive force-length shapes, DeGrooteFregly2016Muscle with its default curves, and Thelen2003Muscle)"
                    ),
                ))
            }
            _ => return Err(ctx.unsupported(m, format!("the force {t} is not part of our model format"))),
        }
        let name = Ctx::name_of(m);
        if !ctx.flag(m, "appliesForce", true)? {
            notes.push(format!(
                "The muscle \"{name}\" applies no force (appliesForce false) and is not imported."
            ));
            continue;
        }
        let path = m
            .children()
            .find(|c| c.has_tag_name("GeometryPath"))
            .ok_or_else(|| ctx.value_error(m, "<GeometryPath> is missing"))?;
        if let Some(w) = objects(path, "PathWrapSet").first() {
            return Err(ctx.unsupported(
                *w,
                "path wrapping is not represented (our paths are straight between nodes)",
            ));
        }
        let mut nodes = Vec::new();
        for p in objects(path, "PathPointSet") {
            let pt = p.tag_name().name();
            if !matches!(pt, "PathPoint" | "ConditionalPathPoint" | "MovingPathPoint") {
                return Err(ctx.unsupported(
                    p,
                    "only PathPoints, ConditionalPathPoints and MovingPathPoints are read",
                ));
            }
            let body = {
                let path = ctx
                    .text(p, "socket_parent_frame")
                    .ok_or_else(|| ctx.value_error(p, "<socket_parent_frame> is missing"))?;
                body_name(ctx, p, path, &frames_bodies)?.ok_or_else(|| {
                    ctx.unsupported(
                        p,
                        "a path point on the ground is not represented (a strand's nodes are on bodies)",
                    )
                })?
            };
            let placed = b.place(ctx, p, &body)?;
            // A hinge's coordinate named by socket `tag` (our joint of that name).
            let hinge = |tag: &str| -> Result<String, Error> {
                let c = last_component(
                    ctx.text(p, tag)
                        .ok_or_else(|| ctx.value_error(p, format!("<{tag}> is missing")))?,
                )
                .to_string();
                if b.joints.iter().any(|j| j.name == c) {
                    Ok(c)
                } else {
                    Err(ctx.unsupported(
                        p,
                        format!("its coordinate \"{c}\" is not a hinge's (only a hinge's angle can move or switch a path point here)"),
                    ))
                }
            };
            let mut node = NodeSpec {
                body: b.bodies[placed.body].name.clone(),
                point: [0.0, 0.0],
                z: 0.0,
                kind: NodeKind::Attached,
                s: None,
                moving: None,
                conditional: None,
            };
            if pt == "MovingPathPoint" {
                let coordinate = hinge("socket_x_coordinate")?;
                if hinge("socket_y_coordinate")? != coordinate {
                    return Err(ctx.unsupported(p, "its x and y follow different coordinates (one is read)"));
                }
                let function = |tag: &str| -> Result<FunctionSpec, Error> {
                    let holder = p
                        .children()
                        .find(|c| c.has_tag_name(tag))
                        .ok_or_else(|| ctx.value_error(p, format!("<{tag}> is missing")))?;
                    let f = holder
                        .children()
                        .find(|c| c.is_element())
                        .ok_or_else(|| ctx.value_error(holder, format!("<{tag}> holds no function")))?;
                    read_function(ctx, f)
                };
                let (fx, fy) = (function("x_location")?, function("y_location")?);
                // The z: its value at the coordinate's default (our z is constant; where the
                // file's changes over the coordinate's range, the notes say so).
                let z = match p.children().find(|c| c.has_tag_name("z_location")) {
                    Some(holder) => match holder.children().find(|c| c.is_element()) {
                        Some(f) => {
                            let spec = read_function(ctx, f)?;
                            let j = b.joints.iter().position(|j| j.name == coordinate);
                            let q0 = j.map_or(0.0, |j| b.defaults[j]);
                            let range = j.and_then(|j| b.ranges[j]);
                            // read_function checked it: the error is not met, but named.
                            let f = strand_sim::functions::Function::new(&spec).map_err(|e| {
                                ctx.value_error(holder, format!("<z_location> <{}>: {}", e.field, e.problem))
                            })?;
                            let z0 = f.eval(q0).0;
                            let [lo, hi] = range.unwrap_or([q0, q0]);
                            let varies = (0..=16).any(|i| {
                                let q = lo + (hi - lo) * i as f64 / 16.0;
                                (f.eval(q).0 - z0).abs() > 1e-9
                            });
                            if varies {
                                z_moving.push(Ctx::name_of(p).to_string());
                            }
                            z0
                        }
                        None => 0.0,
                    },
                    None => 0.0,
                };
                // Its location in our body's frame: our frame's offset and turn of the file's.
                node.point = placed.xf.t;
                node.moving = Some(MovingSpec {
                    joint: coordinate,
                    frame_angle: placed.xf.angle,
                    x: fx,
                    y: fy,
                });
                node.z = placed.z + z;
            } else {
                let loc = ctx.numbers(p, "location", 3)?.unwrap_or(vec![0.0; 3]);
                node.point = placed.xf.apply([loc[0], loc[1]]);
                node.z = placed.z + loc[2];
            }
            if pt == "ConditionalPathPoint" {
                let coordinate = hinge("socket_coordinate")?;
                let r = ctx
                    .numbers(p, "range", 2)?
                    .ok_or_else(|| ctx.value_error(p, "<range> is missing"))?;
                node.conditional = Some(ConditionalSpec {
                    joint: coordinate,
                    range: [r[0], r[1]],
                });
            }
            nodes.push(node);
        }
        // Via points are frictionless pulleys (sliding nodes) where the strand crosses their
        // body, so that the tension is one along the path, as OpenSim's.
        if nodes.len() >= 2 {
            let chain = body_chain_names(&b.joints, &nodes[0].body, &nodes[nodes.len() - 1].body);
            let last = nodes.len() - 1;
            for n in nodes.iter_mut().take(last).skip(1) {
                if chain.contains(&n.body) {
                    n.kind = NodeKind::Sliding;
                }
            }
        }
        if nodes.len() < 2 {
            return Err(ctx.value_error(path, format!("{} path point(s): a path needs two", nodes.len())));
        }
        let degroote = t == "DeGrooteFregly2016Muscle";
        let thelen = t == "Thelen2003Muscle";
        if degroote && ctx.flag(m, "ignore_passive_fiber_force", false)? {
            return Err(ctx.unsupported(
                m,
                "ignore_passive_fiber_force is true: a muscle without its passive force is not ours",
            ));
        }
        if degroote {
            for (prop, default) in DEGROOTE_DEFAULTS {
                if let Some(v) = ctx.numbers(m, prop, 1)? {
                    if (v[0] - default).abs() > 1e-9 * default.abs().max(1.0) {
                        return Err(ctx.unsupported(m, format!("{prop} is {} (default {default}): only De Groote and Fregly's default curves are ours", v[0])));
                    }
                }
            }
        }
        for (curve, props) in CURVE_DEFAULTS.iter().filter(|_| !degroote && !thelen) {
            if let Some(c) = m.children().find(|c| c.has_tag_name(*curve)) {
                for (prop, default) in props.iter() {
                    if let Some(v) = ctx.numbers(c, prop, 1)? {
                        if (v[0] - default).abs() > 1e-9 * default.abs().max(1.0) {
                            return Err(ctx.unsupported(c, format!("{prop} is {} (default {default}): only Millard's default curves are ours", v[0])));
                        }
                    }
                }
            }
        }
        let rigid = ctx.flag(m, "ignore_tendon_compliance", false)?;
        if thelen && rigid {
            return Err(ctx.unsupported(
                m,
                "ignore_tendon_compliance is true: OpenSim's Thelen2003Muscle implements no rigid tendon (OpenSim itself refuses it); set it false",
            ));
        }
        let tendon_strain = if degroote {
            ctx.number(m, "tendon_strain_at_one_norm_force", Some(0.049))?
        } else if thelen {
            ctx.number(m, "FmaxTendonStrain", Some(0.04))?
        } else {
            match m.children().find(|c| c.has_tag_name("TendonForceLengthCurve")) {
                Some(c) => ctx.number(c, "strain_at_one_norm_force", Some(0.049))?,
                None => 0.049,
            }
        };
        // OpenSim's defaults: Millard's fibre damping 0.1, De Groote's 0; Thelen's model has
        // none (its undamped equilibrium is ours too).
        let damping = if thelen {
            0.0
        } else {
            ctx.number(m, "fiber_damping", Some(if degroote { 0.0 } else { 0.1 }))?
        };
        if !rigid && damping <= 0.0 && !thelen {
            return Err(ctx.unsupported(m, "a compliant tendon without fibre damping (the undamped equilibrium) is not ours; give fiber_damping > 0 (0.1)"));
        }
        let pennation = ctx.number(m, "pennation_angle_at_optimal", Some(0.0))?;
        // Millard's and Thelen's least activation (De Groote's muscle has none).
        let a_min = if degroote {
            0.0
        } else {
            ctx.number(m, "minimum_activation", Some(0.01))?
        };
        let thelen_curves = if thelen {
            thelen_shape(ctx, m, a_min)?
        } else {
            None
        };
        let dynamics = !ctx.flag(m, "ignore_activation_dynamics", false)?;
        out.push(MuscleSpec {
            name: name.clone(),
            max_force: ctx.number(m, "max_isometric_force", None)?,
            optimal_length: ctx.number(m, "optimal_fiber_length", None)?,
            slack_length: ctx.number(m, "tendon_slack_length", None)?,
            max_velocity: ctx.number(m, "max_contraction_velocity", Some(10.0))?,
            mass: 0.0,
            strain_max: 1.0,
            min_segment_fraction: 0.05,
            fl_min: 0.5,
            fl_max: 1.6,
            fv_max: 1.4,
            fp_max: 1.3,
            tendon_strain: if rigid { 0.0 } else { tendon_strain },
            fibre_damping: if rigid {
                strand_strain_default_damping()
            } else {
                damping
            },
            curves: if degroote {
                "degroote2016"
            } else if thelen {
                "thelen2003"
            } else {
                "millard2012"
            }
            .into(),
            millard_curves: if degroote || thelen {
                None
            } else {
                millard_shape(ctx, m)?
            },
            thelen_curves,
            pennation,
            activation_dynamics: dynamics
                .then(|| {
                    Ok::<_, Error>(ActivationSpec {
                        // OpenSim's defaults: Millard's 10/40 ms, De Groote's 15/60 ms,
                        // Thelen's 15/50 ms.
                        tau_act: ctx.number(
                            m,
                            "activation_time_constant",
                            Some(if degroote || thelen { 0.015 } else { 0.01 }),
                        )?,
                        tau_deact: ctx.number(
                            m,
                            "deactivation_time_constant",
                            Some(if degroote {
                                0.06
                            } else if thelen {
                                0.05
                            } else {
                                0.04
                            }),
                        )?,
                    })
                })
                .transpose()?,
            initial_activation: ctx
                .number(m, "default_activation", Some(if degroote { 0.5 } else { 0.05 }))?
                .clamp(0.0, 1.0),
            min_activation: a_min,
            nodes,
            source: Some("imported from OpenSim".into()),
        });
    }
    if !out.is_empty() {
        notes.push("Muscles are massless strands (OpenSim's paths are massless) with their type's curves (\"curves\": \"millard2012\", \"degroote2016\" or \"thelen2003\").".into());
    }
    if !z_moving.is_empty() {
        notes.push(format!(
            "The z of MovingPathPoint(s) {} changes with its coordinate; its value at the coordinate's default is kept (our z is constant).",
            z_moving.join(", ")
        ));
    }
    Ok(out)
}

/// The bodies on the chain of joints between bodies `a` and `b` (both included; only `a`
/// when no chain joins them).
fn body_chain_names(joints: &[JointSpec], a: &str, b: &str) -> Vec<String> {
    // Breadth first from a, remembering where each body was reached from.
    let mut from: Vec<(String, Option<usize>)> = vec![(a.to_string(), None)];
    let mut k = 0;
    while k < from.len() {
        let here = from[k].0.clone();
        if here == b {
            let mut chain = vec![here];
            let mut at = from[k].1;
            while let Some(i) = at {
                chain.push(from[i].0.clone());
                at = from[i].1;
            }
            return chain;
        }
        for j in joints {
            for (x, y) in [(&j.parent, &j.child), (&j.child, &j.parent)] {
                if *x == here && !from.iter().any(|(n, _)| n == y) {
                    from.push((y.clone(), Some(k)));
                }
            }
        }
        k += 1;
    }
    vec![a.to_string()]
}

/// Our rigid tendon ignores the damping; keep the format's default so the file stays minimal.
fn strand_strain_default_damping() -> f64 {
    strand_sim::muscle_law::default_fibre_damping()
}

/// Hunt-Crossley spheres against the ground's half-space => the friction point (the first
/// sphere's lowest point in the default pose) and contact bodies whose box corners stand for
/// their spheres' lowest points.
fn read_contacts(
    ctx: &Ctx,
    model: Node,
    b: &mut Built,
    notes: &mut Vec<String>,
) -> Result<(Option<GroundSpec>, Option<HuntCrossleySpec>), Error> {
    let geometry = objects(model, "ContactGeometrySet");
    let forces: Vec<Node> = objects(model, "ForceSet")
        .into_iter()
        .filter(|f| f.has_tag_name("HuntCrossleyForce"))
        .collect();
    if forces.is_empty() {
        if let Some(g) = geometry.first() {
            notes.push(format!(
                "Contact geometry (\"{}\", ...) without a HuntCrossleyForce is not imported.",
                Ctx::name_of(*g)
            ));
        }
        return Ok((None, None));
    }
    let bodies: Vec<String> = b.placed.iter().map(|(n, _)| n.clone()).collect();
    let mut spheres: Vec<(String, usize, [f64; 2])> = Vec::new(); // (name, our body, lowest point local)
    let mut first = None;
    // Each force's contact parameters, and the spheres as compliant contacts.
    let mut laws: Vec<(String, [f64; 6])> = Vec::new();
    let mut balls: Vec<SphereSpec> = Vec::new();
    for f in &forces {
        let params_tag = tag("HuntCrossleyForce::ContactParametersSet");
        let set = f.children().find(|c| c.has_tag_name(params_tag.as_str()));
        let one_tag = tag("HuntCrossleyForce::ContactParameters");
        let params: Vec<Node> = set
            .iter()
            .flat_map(|s| s.descendants().filter(|d| d.has_tag_name(one_tag.as_str())))
            .collect();
        for p in &params {
            let value = |t: &str| ctx.number(*p, t, Some(0.0));
            laws.push((
                Ctx::name_of(*f),
                [
                    value("stiffness")?,
                    value("dissipation")?,
                    value("static_friction")?,
                    value("dynamic_friction")?,
                    value("viscous_friction")?,
                    // OpenSim's default transition velocity.
                    ctx.number(*f, "transition_velocity", Some(0.001))?,
                ],
            ));
        }
        let names: Vec<String> = set
            .iter()
            .flat_map(|s| s.descendants().filter(|d| d.has_tag_name("geometry")))
            .flat_map(|g| {
                g.text()
                    .unwrap_or("")
                    .split_whitespace()
                    .map(str::to_string)
                    .collect::<Vec<_>>()
            })
            .collect();
        for n in &names {
            let g = geometry.iter().find(|g| Ctx::name_of(**g) == *n).ok_or_else(|| {
                ctx.value_error(
                    *f,
                    format!("contact geometry \"{n}\" is not in the ContactGeometrySet"),
                )
            })?;
            match g.tag_name().name() {
                "ContactHalfSpace" => {
                    let frame = ctx.text(*g, "socket_frame").unwrap_or("");
                    let loc = ctx.numbers(*g, "location", 3)?.unwrap_or(vec![0.0; 3]);
                    let o = ctx.numbers(*g, "orientation", 3)?.unwrap_or(vec![0.0; 3]);
                    let level =
                        (o[2] + std::f64::consts::FRAC_PI_2).abs() < 1e-9 && o[0] == 0.0 && o[1] == 0.0;
                    if last_component(frame) != "ground" || loc[1] != 0.0 || !level {
                        return Err(ctx.unsupported(
                            *g,
                            "only a half-space on the ground at y = 0 (orientation 0 0 -pi/2) is our ground",
                        ));
                    }
                }
                "ContactSphere" => {
                    if spheres.iter().any(|s| s.0 == *n) {
                        continue;
                    }
                    let body = body_name(ctx, *g, ctx.text(*g, "socket_frame").unwrap_or(""), &bodies)?
                        .ok_or_else(|| ctx.unsupported(*g, "a sphere on the ground is not represented"))?;
                    let loc = ctx.numbers(*g, "location", 3)?.unwrap_or(vec![0.0; 3]);
                    let r = ctx.number(*g, "radius", None)?;
                    let placed = b.place(ctx, *g, &body)?;
                    let centre = placed.xf.apply([loc[0], loc[1]]);
                    // The lowest point in the default pose: the centre minus r along the
                    // world's y, in the body's frame.
                    let angle = b.bodies[placed.body].angle;
                    let down = [-r * angle.sin(), -r * angle.cos()];
                    let lowest = [centre[0] + down[0], centre[1] + down[1]];
                    if first.is_none() {
                        first = Some((placed.body, lowest, n.clone()));
                    }
                    spheres.push((n.clone(), placed.body, lowest));
                    balls.push(SphereSpec {
                        name: n.clone(),
                        body: b.bodies[placed.body].name.clone(),
                        centre,
                        radius: r,
                    });
                }
                other => {
                    return Err(
                        ctx.unsupported(*g, format!("{other} is not read (spheres against a half-space)"))
                    )
                }
            }
        }
    }
    let Some((fb, fp, fname)) = first else {
        return Ok((None, None));
    };
    // A law our compliant ground holds: stiffness and transition velocity > 0, the rest >= 0.
    let holds = |l: &[f64; 6]| l[0] > 0.0 && l[5] > 0.0 && l.iter().all(|x| x.is_finite() && *x >= 0.0);
    let hunt_crossley = match laws.first() {
        Some((name, law)) if !holds(law) => {
            notes.push(format!(
                "The HuntCrossleyForce \"{name}\" has a stiffness or transition_velocity that is not positive (or a negative parameter), which a compliant ground cannot hold: --contact hunt-crossley is not available for this file (give its ContactParameters a stiffness > 0)."
            ));
            None
        }
        Some((_, law)) if laws.iter().all(|(_, l)| l == law) => Some(HuntCrossleySpec {
            stiffness: law[0],
            dissipation: law[1],
            static_friction: law[2],
            dynamic_friction: law[3],
            viscous_friction: law[4],
            transition_velocity: law[5],
            spheres: balls,
        }),
        Some((name, _)) => {
            let other = laws
                .iter()
                .find(|(_, l)| *l != laws[0].1)
                .map_or("", |(n, _)| n.as_str());
            notes.push(format!(
                "The HuntCrossleyForces \"{name}\" and \"{other}\" have different contact parameters, which one compliant ground cannot hold: --contact hunt-crossley is not available for this file (give both the same parameters)."
            ));
            None
        }
        None => None,
    };
    // Each contact body's box: its bottom corners at the extreme x and the lowest y of its
    // spheres' lowest points (the box is centred on the centre of mass).
    let mut contact_bodies: Vec<usize> = Vec::new();
    for s in &spheres {
        if !contact_bodies.contains(&s.1) {
            contact_bodies.push(s.1);
        }
    }
    let mut worst = (0.0f64, String::new());
    for &cb in &contact_bodies {
        let own: Vec<&(String, usize, [f64; 2])> = spheres.iter().filter(|s| s.1 == cb).collect();
        let hx = own.iter().map(|s| s.2[0].abs()).fold(1e-3, f64::max);
        let hy = own.iter().map(|s| -s.2[1]).fold(1e-3, f64::max);
        b.bodies[cb].size = [2.0 * hx, 2.0 * hy];
        for s in own {
            let corners = [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]];
            let d = corners
                .iter()
                .map(|c| ((c[0] - s.2[0]).powi(2) + (c[1] - s.2[1]).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            if d > worst.0 {
                worst = (d, s.0.clone());
            }
        }
    }
    let names: Vec<&str> = spheres.iter().map(|s| s.0.as_str()).collect();
    notes.push(format!(
        "{HARD_CONTACT_NOTE}: the spheres {} are hard contacts here: the friction point (pinned while it bears) is {fname}'s lowest point in the default pose, each other contact body is pinned at its lowest bearing corner (more_friction_bodies: OpenSim's spheres all have friction), and each contact body's box corners stand for its spheres' lowest points (the farthest {:.4} m away, {}).",
        names.join(", "),
        worst.0,
        if worst.1.is_empty() { "none".to_string() } else { worst.1.clone() }
    ));
    let ground = GroundSpec {
        friction_body: b.bodies[fb].name.clone(),
        friction_point: fp,
        contact_bodies: Some(contact_bodies.iter().map(|&i| b.bodies[i].name.clone()).collect()),
        more_friction_bodies: contact_bodies
            .iter()
            .filter(|&&i| i != fb)
            .map(|&i| b.bodies[i].name.clone())
            .collect(),
        hunt_crossley: None,
    };
    Ok((Some(ground), hunt_crossley))
}

/// Boxes of the bodies without contacts: long enough to reach their joints and nodes (they
/// are drawn, and touch nothing).
fn size_boxes(b: &mut Built, contact: &[String], muscles: &[MuscleSpec], measures: &[MeasureSpec]) {
    for body in b.bodies.iter_mut() {
        if contact.contains(&body.name) {
            continue;
        }
        let mut reach = 0.02f64;
        let name = body.name.clone();
        for j in &b.joints {
            if j.parent == name {
                reach = reach.max(j.parent_anchor[0].abs());
            }
            if j.child == name {
                reach = reach.max(j.child_anchor[0].abs());
            }
        }
        for n in muscles
            .iter()
            .flat_map(|m| m.nodes.iter())
            .filter(|n| n.body == name)
        {
            reach = reach.max(n.point[0].abs());
        }
        for m in measures.iter().filter(|m| m.body == name) {
            reach = reach.max(m.point[0].abs());
        }
        body.size = [2.0 * reach, 0.05];
    }
}
