//! `viewer.html`: the jump as an interactive page, one self-contained file.
//!
//! The page is the template `viewer.html` beside this file (markup, style and script) with the
//! data of every recorded state injected as JSON: the same [`FilmstripFrame`]s the filmstrip
//! draws a few of (bodies, strand nodes, activations, measured point, centre of mass), plus each
//! muscle's tension and the phase of each state. Nothing is fetched: a content security policy
//! forbids every request, so the file works from `file://` and shows the same everywhere.
//!
//! The output is deterministic: numbers are rounded to fixed steps (0.01 mm, 1e-5 rad, 1e-4 of
//! activation, 0.01 N, 1 us) and printed as the shortest text that parses back to them.

use super::filmstrip::{FilmstripFrame, NodeKind};
use super::svg::xml_escape;
use serde::Serialize;

/// The page around the data: `{{TITLE}}` and `{{DATA}}` are replaced, once each.
const TEMPLATE: &str = include_str!("viewer.html");

/// What `viewer.html` shows; render with [`Viewer::to_html`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Viewer {
    /// Title of the page.
    pub title: String,
    /// Every state of the rollout, in time order. The body sizes, muscle names and node kinds
    /// are taken from the first frame.
    pub frames: Vec<FilmstripFrame>,
    /// Tension of each muscle at each frame, N (parallel to `frames`).
    pub forces: Vec<Vec<f64>>,
    /// Peak isometric force of each muscle, N: the scale of the colours by force.
    pub max_forces: Vec<f64>,
    /// Phase of each frame (`stance`, `flight`, `apex`, ...), parallel to `frames`.
    pub phases: Vec<String>,
    /// Moments marked on the time axis: `(label, time in s)`, e.g. `("takeoff", 0.43)`.
    pub events: Vec<(String, f64)>,
    /// Height of the ground line (m).
    pub ground_y: f64,
}

/// `x` rounded to a multiple of `1 / scale`; non-finite values become `null` in the JSON.
fn round(x: f64, scale: f64) -> f64 {
    // `+ 0.0` turns a negative zero into a positive one.
    (x * scale).round() / scale + 0.0
}

const POSITION: f64 = 1e5;
const ANGLE: f64 = 1e5;
const ACTIVATION: f64 = 1e4;
const FORCE: f64 = 1e2;
const TIME: f64 = 1e6;

#[derive(Serialize)]
struct BodyData {
    size: [f64; 2],
}

#[derive(Serialize)]
struct MuscleData<'a> {
    name: &'a str,
    /// One letter per node: `A`ttached, `S`liding, `F`ree.
    kinds: String,
    max_force: f64,
}

#[derive(Serialize)]
struct EventData<'a> {
    label: &'a str,
    t: f64,
}

/// The JSON the page's script reads (see the template for the meaning of each field).
#[derive(Serialize)]
struct Data<'a> {
    title: &'a str,
    ground_y: f64,
    bodies: Vec<BodyData>,
    muscles: Vec<MuscleData<'a>>,
    events: Vec<EventData<'a>>,
    phase_names: Vec<&'a str>,
    /// Per frame: time, s.
    t: Vec<f64>,
    /// Per frame: index into `phase_names`.
    phase: Vec<usize>,
    /// Per frame: `x, y, angle` of every body.
    body: Vec<Vec<f64>>,
    /// Per frame, per muscle: `x0, y0, x1, y1, ...` of its nodes.
    nodes: Vec<Vec<Vec<f64>>>,
    /// Per frame, per muscle: activation.
    act: Vec<Vec<f64>>,
    /// Per frame, per muscle: tension, N.
    force: Vec<Vec<f64>>,
    /// Per frame: centre of mass.
    com: Vec<Option<[f64; 2]>>,
    /// Per frame: the measured point.
    measure: Vec<Option<[f64; 2]>>,
}

fn point(p: [f64; 2]) -> [f64; 2] {
    [round(p[0], POSITION), round(p[1], POSITION)]
}

impl Viewer {
    fn data(&self) -> Data<'_> {
        let first = self.frames.first();
        let bodies = first.map_or_else(Vec::new, |f| {
            f.bodies
                .iter()
                .map(|b| BodyData {
                    size: [round(b.size[0], POSITION), round(b.size[1], POSITION)],
                })
                .collect()
        });
        let muscles = first.map_or_else(Vec::new, |f| {
            f.muscles
                .iter()
                .enumerate()
                .map(|(i, m)| MuscleData {
                    name: &m.name,
                    kinds: m
                        .node_kinds
                        .iter()
                        .map(|k| match k {
                            NodeKind::Attached => 'A',
                            NodeKind::Sliding => 'S',
                            NodeKind::Free => 'F',
                        })
                        .collect(),
                    max_force: self.max_forces.get(i).copied().unwrap_or(f64::NAN),
                })
                .collect()
        });
        let mut phase_names: Vec<&str> = Vec::new();
        let phase = (0..self.frames.len())
            .map(|k| {
                let name = self.phases.get(k).map_or("", String::as_str);
                match phase_names.iter().position(|p| *p == name) {
                    Some(i) => i,
                    None => {
                        phase_names.push(name);
                        phase_names.len() - 1
                    }
                }
            })
            .collect();
        Data {
            title: &self.title,
            ground_y: round(self.ground_y, POSITION),
            bodies,
            muscles,
            events: self
                .events
                .iter()
                .map(|(label, t)| EventData {
                    label,
                    t: round(*t, TIME),
                })
                .collect(),
            phase_names,
            t: self.frames.iter().map(|f| round(f.time_s, TIME)).collect(),
            phase,
            body: self
                .frames
                .iter()
                .map(|f| {
                    f.bodies
                        .iter()
                        .flat_map(|b| {
                            [
                                round(b.center[0], POSITION),
                                round(b.center[1], POSITION),
                                round(b.angle, ANGLE),
                            ]
                        })
                        .collect()
                })
                .collect(),
            nodes: self
                .frames
                .iter()
                .map(|f| {
                    f.muscles
                        .iter()
                        .map(|m| m.points.iter().flat_map(|&p| point(p)).collect())
                        .collect()
                })
                .collect(),
            act: self
                .frames
                .iter()
                .map(|f| {
                    f.muscles
                        .iter()
                        .map(|m| round(m.activation, ACTIVATION))
                        .collect()
                })
                .collect(),
            force: (0..self.frames.len())
                .map(|k| {
                    self.forces
                        .get(k)
                        .map_or_else(Vec::new, |f| f.iter().map(|&x| round(x, FORCE)).collect())
                })
                .collect(),
            com: self.frames.iter().map(|f| f.com.map(point)).collect(),
            measure: self.frames.iter().map(|f| f.measure.map(point)).collect(),
        }
    }

    /// The data the page reads, as JSON that is safe inside a `<script>` element (every `<` is
    /// written `\u003c`, so no `</script>` or `<!--` can appear in it).
    pub fn data_json(&self) -> String {
        // Serialising plain structs of numbers and strings cannot fail.
        let json = serde_json::to_string(&self.data()).unwrap_or_else(|_| "{}".to_string());
        json.replace('<', "\\u003c")
    }

    /// The complete page.
    pub fn to_html(&self) -> String {
        let data = self.data_json();
        let title = xml_escape(&self.title);
        let (head, rest) = TEMPLATE
            .split_once("{{TITLE}}")
            .expect("the viewer template has a {{TITLE}}");
        let (middle, tail) = rest
            .split_once("{{DATA}}")
            .expect("the viewer template has a {{DATA}} after its {{TITLE}}");
        let mut out = String::with_capacity(TEMPLATE.len() + title.len() + data.len());
        out.push_str(head);
        out.push_str(&title);
        out.push_str(middle);
        out.push_str(&data);
        out.push_str(tail);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::{BoxShape, MusclePath};

    fn frame(t: f64, a: f64) -> FilmstripFrame {
        FilmstripFrame {
            time_s: t,
            bodies: vec![BoxShape {
                center: [0.1, 0.5 + t],
                angle: -0.0,
                size: [0.2, 0.05],
            }],
            muscles: vec![MusclePath {
                name: "M</script><b>".into(),
                points: vec![[0.0, 0.1], [f64::NAN, 0.2], [0.123456789, 0.3]],
                activation: a,
                node_kinds: vec![NodeKind::Attached, NodeKind::Sliding, NodeKind::Free],
            }],
            measure: Some([0.0, 1.0]),
            com: None,
            label: None,
        }
    }

    fn viewer() -> Viewer {
        Viewer {
            title: "a <b> & c".into(),
            frames: vec![frame(0.0, 0.0), frame(0.0005, 0.25)],
            forces: vec![vec![10.0], vec![12.345]],
            max_forces: vec![1000.0],
            phases: vec!["stance".into(), "flight".into()],
            events: vec![("takeoff".into(), 0.0005)],
            ground_y: 0.0,
        }
    }

    #[test]
    fn data_is_rounded_json_without_markup() {
        let json = viewer().data_json();
        assert!(!json.contains('<'), "{json}");
        let v: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
        assert_eq!(v["muscles"][0]["name"], "M</script><b>");
        assert_eq!(v["muscles"][0]["kinds"], "ASF");
        assert_eq!(v["t"], serde_json::json!([0.0, 0.0005]));
        assert_eq!(v["phase_names"], serde_json::json!(["stance", "flight"]));
        assert_eq!(v["phase"], serde_json::json!([0, 1]));
        assert_eq!(v["body"][1], serde_json::json!([0.1, 0.5005, 0.0]));
        // The NaN node coordinate is null, the long one rounded to 0.01 mm.
        assert_eq!(
            v["nodes"][0][0],
            serde_json::json!([0.0, 0.1, null, 0.2, 0.12346, 0.3])
        );
        assert_eq!(v["force"][1], serde_json::json!([12.35]));
        assert_eq!(v["com"][0], serde_json::Value::Null);
        assert_eq!(v["events"][0]["label"], "takeoff");
    }

    #[test]
    fn page_is_self_contained_and_deterministic() {
        let html = viewer().to_html();
        assert_eq!(html, viewer().to_html());
        assert!(html.contains("<title>a &lt;b&gt; &amp; c</title>"));
        assert!(html.contains("Content-Security-Policy"));
        assert!(html.contains("default-src 'none'"));
        assert!(!html.contains("{{DATA}}") && !html.contains("{{TITLE}}"));
        // No address to fetch anything from.
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert!(!html.contains(" src="), "no external script or image");
    }

    /// The curve palette gives each of human-full's 12 muscles its own colour (a 10-colour
    /// palette gave SOL and ES, GAS and ABD one colour each), and the status line the tests
    /// read is hidden unless a script error shows it.
    #[test]
    fn every_muscle_of_human_full_has_its_own_colour_and_the_status_line_is_hidden() {
        let start = TEMPLATE.find("const PALETTE = [").expect("a PALETTE") + "const PALETTE = [".len();
        let end = start + TEMPLATE[start..].find(']').unwrap();
        let colours: Vec<&str> = TEMPLATE[start..end]
            .split(',')
            .map(|c| c.trim().trim_matches('"'))
            .collect();
        let human_full: serde_json::Value =
            serde_json::from_str(include_str!("../../../../models/human-full.json")).unwrap();
        let muscles = human_full["muscles"].as_array().unwrap().len();
        assert_eq!(muscles, 12);
        assert!(
            colours.len() >= muscles,
            "{} colours for {muscles} muscles",
            colours.len()
        );
        let rgb = |c: &str| -> [f64; 3] {
            let v = |k: usize| u8::from_str_radix(&c[k..k + 2], 16).unwrap() as f64;
            [v(1), v(3), v(5)]
        };
        for (i, a) in colours.iter().enumerate() {
            for b in &colours[..i] {
                let (x, y) = (rgb(a), rgb(b));
                let d = ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt();
                assert!(d > 60.0, "{a} and {b} look alike ({d:.0} apart in RGB)");
            }
        }
        assert!(TEMPLATE.contains("#status { white-space: pre-wrap; margin: 4px 0; display: none; }"));
        assert!(TEMPLATE.contains("body.page-error #status { display: block; }"));
    }
}
