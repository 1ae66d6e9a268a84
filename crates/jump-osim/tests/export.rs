//! The exporter and the joint coordinates on the built-in models, without OpenSim: the file
//! is well-formed XML whose values read back to the model's, the coordinates' defaults place
//! every body where the model's initial state has it, the inspection's moment arms equal
//! strand-sim's own (`observe::moment_arm`), and what cannot be exported is refused by name.

mod common;

use jump_osim::{export, inspect, parse_pose, CoordinateKind, Error, Tree};
use std::path::PathBuf;
use strand_sim::Model;

const BUILTIN: [&str; 4] = ["human-calibrated", "human-full", "ostrich", "fish"];

fn builtin(name: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(format!("{name}.json"));
    Model::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn child_text<'a>(node: roxmltree::Node<'a, 'a>, tag: &str) -> &'a str {
    node.children()
        .find(|c| c.has_tag_name(tag))
        .and_then(|c| c.text())
        .unwrap_or_else(|| panic!("<{}> has no <{tag}>", node.tag_name().name()))
}

fn numbers(text: &str) -> Vec<f64> {
    text.split_whitespace().map(|x| x.parse().unwrap()).collect()
}

#[test]
fn every_builtin_exports_to_xml_whose_values_read_back() {
    for name in BUILTIN {
        let model = builtin(name);
        let out = export(&model).unwrap();
        let text = jump_osim::xml_read::sanitize(&out.xml);
        let doc = jump_osim::xml_read::parse(name, &text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let named = |tag: &str, n: &str| {
            doc.descendants()
                .find(|d| d.has_tag_name(tag) && d.attribute("name") == Some(n))
                .unwrap_or_else(|| panic!("{name}: no <{tag} name=\"{n}\">"))
        };
        for b in &model.bodies {
            let body = named("Body", &b.name);
            assert_eq!(numbers(child_text(body, "mass")), [b.mass]);
            assert_eq!(numbers(child_text(body, "inertia"))[2], b.inertia);
            assert_eq!(numbers(child_text(body, "mass_center")), [0.0; 3]);
        }
        let tree = Tree::of(&model).unwrap();
        for (c, d) in tree.coordinates.iter().zip(tree.defaults()) {
            let coord = named("Coordinate", &c.name);
            assert_eq!(
                numbers(child_text(coord, "default_value")),
                [d],
                "{name} {}",
                c.name
            );
            if let Some(l) = c.limits {
                assert_eq!(numbers(child_text(coord, "range")), l);
                named("CoordinateLimitForce", &format!("{}_limit", c.name));
            }
        }
        for j in &model.joints {
            named("PinJoint", &j.name);
        }
        named("PlanarJoint", &format!("ground_{}", model.bodies[0].name));
        for m in &model.muscles {
            let mu = named("Millard2012EquilibriumMuscle", &m.name);
            assert_eq!(
                numbers(child_text(mu, "max_isometric_force")),
                [m.params.max_force]
            );
            assert_eq!(
                numbers(child_text(mu, "optimal_fiber_length")),
                [m.params.optimal_length]
            );
            assert_eq!(
                numbers(child_text(mu, "tendon_slack_length")),
                [m.params.slack_length]
            );
            assert_eq!(
                child_text(mu, "ignore_tendon_compliance"),
                if m.params.compliant_tendon() {
                    "false"
                } else {
                    "true"
                }
            );
            let points: Vec<_> = mu.descendants().filter(|d| d.has_tag_name("PathPoint")).collect();
            assert_eq!(
                points.len(),
                m.nodes.len(),
                "{name} {}: one path point per node",
                m.name
            );
            for (p, n) in points.iter().zip(&m.nodes) {
                assert_eq!(
                    child_text(*p, "socket_parent_frame"),
                    format!("/bodyset/{}", model.bodies[n.body].name)
                );
                assert_eq!(numbers(child_text(*p, "location")), [n.point[0], n.point[1], 0.0]);
            }
        }
        let spheres = doc
            .descendants()
            .filter(|d| d.has_tag_name("ContactSphere"))
            .count();
        let g = model.ground.as_ref().unwrap();
        assert_eq!(
            spheres,
            g.contacts.len() + 1,
            "{name}: the friction point and every corner"
        );
        let notes = child_text(named("Model", model.name()), "notes");
        assert!(
            notes.contains("Strand mass is not represented"),
            "{name}: {notes}"
        );
        assert!(notes.contains("contact models differ"), "{name}: {notes}");
        assert_eq!(out.notes.join(" "), notes);
    }
}

#[test]
fn the_coordinates_defaults_place_every_body_at_its_initial_pose() {
    for name in BUILTIN {
        let model = builtin(name);
        let tree = Tree::of(&model).unwrap();
        let q0 = model.initial_state().q;
        let q = tree.q(&model, &tree.defaults());
        for (b, body) in model.bodies.iter().enumerate() {
            for k in 0..3 {
                assert!(
                    (q[3 * b + k] - q0[3 * b + k]).abs() < 1e-12,
                    "{name} {}: coordinate {k} {} vs {}",
                    body.name,
                    q[3 * b + k],
                    q0[3 * b + k]
                );
            }
        }
    }
}

#[test]
fn hinge_moment_arms_equal_strand_sims_own_at_other_poses() {
    // The built-in models, and SCONE's Human0914 imported (translating knees: strand-sim's
    // moment arm moves the child side with the anchor's translation too).
    let human0914 = Model::from_spec(
        jump_osim::import::import_osim_file(&common::human0914_fixture())
            .unwrap()
            .spec,
    )
    .unwrap();
    for name in BUILTIN.iter().copied().chain(["Human0914"]) {
        let model = if name == "Human0914" {
            human0914.clone()
        } else {
            builtin(name)
        };
        let tree = Tree::of(&model).unwrap();
        // Every hinge moved off its initial angle by 0.2 rad (inside or at its limits).
        let mut values = tree.defaults();
        for (c, v) in tree.coordinates.iter().zip(values.iter_mut()) {
            if let (CoordinateKind::Hinge(_), Some([lo, hi])) = (c.kind, c.limits) {
                *v = (*v + 0.2).min(hi).max(lo);
            }
        }
        let report = inspect(&model, &tree, &values).unwrap();
        let mut state = model.initial_state();
        state.q = tree.q(&model, &values);
        for (m, r) in report.iter().enumerate() {
            let length = strand_sim::observe::muscle_length(&model, &state, m);
            assert_eq!(r.length_m, length);
            for (i, c) in tree.coordinates.iter().enumerate() {
                let ours = r.moment_arms_m[i].1;
                match c.kind {
                    CoordinateKind::Hinge(j) => {
                        let theirs = strand_sim::observe::moment_arm(&model, &state, m, j);
                        assert!(
                            (ours - theirs).abs() < 1e-8,
                            "{name} {} about {}: {ours} vs {theirs}",
                            r.name,
                            c.name
                        );
                    }
                    // The root moves the whole model: the path's length does not change.
                    _ => assert!(ours.abs() < 1e-8, "{name} {} about {}: {ours}", r.name, c.name),
                }
            }
        }
    }
}

#[test]
fn an_unknown_coordinate_is_refused_with_the_valid_names() {
    let model = builtin("human-calibrated");
    let tree = Tree::of(&model).unwrap();
    let e = parse_pose(&tree, "knee=0.5,kne=1").unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown coordinate \"kne\"; the model's coordinates: foot_tilt, foot_tx, foot_ty, ankle, knee, hip"
    );
    let e = parse_pose(&tree, "knee").unwrap_err();
    assert!(matches!(e, Error::Pose { .. }), "{e}");
    let e = parse_pose(&tree, "knee=abc").unwrap_err();
    assert!(e.to_string().contains("\"abc\" is not a number"), "{e}");
    let pose = parse_pose(&tree, " knee = 0.5 , hip=-0.25").unwrap();
    assert_eq!(pose[4], 0.5);
    assert_eq!(pose[5], -0.25);
    assert_eq!(pose[3], tree.defaults()[3]);
}

#[test]
fn a_closed_loop_and_a_free_node_are_refused_by_name() {
    let lp = Model::from_json_str(
        r#"{ "name": "loop", "bodies": [
        { "name": "a", "mass": 1, "inertia": 0.01, "size": [0.2, 0.05], "position": [0, 1] },
        { "name": "b", "mass": 1, "inertia": 0.01, "size": [0.2, 0.05] },
        { "name": "c", "mass": 1, "inertia": 0.01, "size": [0.2, 0.05], "position": [0.1, 1] } ],
      "joints": [
        { "name": "ab", "parent": "a", "child": "b", "parent_anchor": [0.1, 0], "child_anchor": [-0.1, 0] },
        { "name": "cb", "parent": "c", "child": "b", "parent_anchor": [0, 0], "child_anchor": [-0.1, 0] } ] }"#,
    )
    .unwrap();
    let e = export(&lp).unwrap_err().to_string();
    assert!(
        e.starts_with("joint \"cb\": body \"b\" is already the child of joint \"ab\": a closed loop"),
        "{e}"
    );
    let free = Model::from_json_str(
        r#"{ "name": "free", "bodies": [
        { "name": "a", "mass": 1, "inertia": 0.01, "size": [0.2, 0.05], "position": [0, 1] },
        { "name": "b", "mass": 1, "inertia": 0.01, "size": [0.2, 0.05] } ],
      "joints": [ { "name": "ab", "parent": "a", "child": "b", "parent_anchor": [0.1, 0], "child_anchor": [-0.1, 0] } ],
      "muscles": [ { "name": "m", "max_force": 10, "optimal_length": 0.1, "slack_length": 0.05, "nodes": [
        { "body": "a", "point": [0, 0.02] }, { "body": "a", "point": [0.1, 0.03], "kind": "free" },
        { "body": "b", "point": [0, 0.02] } ] } ] }"#,
    )
    .unwrap();
    let e = export(&free).unwrap_err().to_string();
    assert!(
        e.starts_with("muscles[0].nodes[1] \"m\": a free node moves on its own"),
        "{e}"
    );
}

#[test]
fn the_export_is_the_same_bytes_every_time() {
    let model = builtin("ostrich");
    assert_eq!(export(&model).unwrap().xml, export(&model).unwrap().xml);
}
