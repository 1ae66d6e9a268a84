//! `jump import`'s reader on SCONE's H0914M model (tests/fixtures/scone, CC BY 3.0) and on
//! small files of our own: the model loads with OpenSim's coordinate names, its paths and
//! moment arms equal OpenSim's on the file itself, z offsets counted (the real OpenSim 4.6,
//! as in opensim_crosscheck.rs), an exported model reads back to the same paths, and what
//! the subset does not hold is refused by element, name and reason; malformed XML by line
//! and column.

mod common;

use common::{builtin, repo};
use jump_osim::import::import_osim;
use jump_osim::{export, inspect, Error, Tree};
use jump_tests::opensim_python;
use jump_tests::TempDir;
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;
use strand_sim::spec::FunctionSpec;
use strand_sim::Model;

fn fixture_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scone/H0914M_osim4.osim")
}

fn fixture() -> String {
    std::fs::read_to_string(fixture_path()).unwrap()
}

fn imported() -> (Model, Vec<String>) {
    let import = import_osim(&fixture(), "H0914M_osim4.osim").unwrap();
    (Model::from_spec(import.spec).unwrap(), import.notes)
}

#[test]
fn scone_h0914m_imports_with_opensims_coordinates_and_masses() {
    let (model, notes) = imported();
    let tree = Tree::of(&model).unwrap();
    let mut names: Vec<&str> = tree.coordinates.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    assert_eq!(
        names,
        [
            "ankle_angle_l",
            "ankle_angle_r",
            "hip_flexion_l",
            "hip_flexion_r",
            "knee_angle_l",
            "knee_angle_r",
            "pelvis_tilt",
            "pelvis_tx",
            "pelvis_ty"
        ]
    );
    // The defaults are OpenSim's (the knee at -70 degrees, the hip at 80).
    let knee = tree.index("knee_angle_r").unwrap();
    assert!((tree.coordinates[knee].default + 1.22173047639603).abs() < 1e-12);
    let hip = tree.index("hip_flexion_l").unwrap();
    assert!((tree.coordinates[hip].default - 1.39626340159546).abs() < 1e-12);
    // The knee's CoordinateLimitForce is its limit: -120 to -5 degrees.
    let limits = tree.coordinates[knee].limits.unwrap();
    assert!(
        (limits[0] - (-120f64).to_radians()).abs() < 1e-12
            && (limits[1] - (-5f64).to_radians()).abs() < 1e-12
    );
    assert_eq!(model.muscles.len(), 14);
    assert_eq!(model.bodies.len(), 7, "the torso welded to the pelvis");
    let file_mass = 11.777 + 2.0 * (9.3014 + 3.7075 + 1.25) + 34.2366;
    assert!(
        (model.total_body_mass() - file_mass).abs() < 1e-9,
        "{}",
        model.total_body_mass()
    );
    let vasti = model.muscles.iter().find(|m| m.name == "vasti_r").unwrap();
    assert_eq!(
        vasti.params.pennation, 0.05235988,
        "OpenSim's pennation at optimal length"
    );
    // The path points keep their z: iliopsoas_r is 12.6 mm longer than its in-plane path at
    // the default pose (the importer's note said so while it dropped the z).
    let ilio = model
        .muscles
        .iter()
        .position(|m| m.name == "iliopsoas_r")
        .unwrap();
    assert!(model.muscles[ilio].nodes.iter().any(|n| n.z != 0.0));
    let state = model.initial_state();
    let p = strand_sim::observe::node_positions(&model, &state, ilio);
    let in_plane: f64 = p
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let full = strand_sim::observe::muscle_length(&model, &state, ilio);
    assert!(
        ((full - in_plane) - 0.0126).abs() < 5e-5,
        "{} mm",
        1e3 * (full - in_plane)
    );
    assert!(
        notes.iter().all(|n| !n.contains("projected into the plane")),
        "{notes:#?}"
    );
    for needle in ["The contact models differ", "Bodies pelvis, torso are welded"] {
        assert!(
            notes.iter().any(|n| n.contains(needle)),
            "no note with {needle:?}: {notes:#?}"
        );
    }
    let g = model.ground.as_ref().unwrap();
    assert_eq!(model.bodies[g.body].name, "calcn_r");
}

#[test]
fn scone_h0914m_paths_equal_opensims() {
    let Some(python) = opensim_python() else {
        return;
    };
    let (model, _) = imported();
    let tree = Tree::of(&model).unwrap();
    let dir = TempDir::new("osim_import_paths");
    // 50 seeded poses: each hinge uniform in its limits, the root as it starts.
    let mut seed = 0x5C0Eu64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let poses: Vec<Vec<f64>> = (0..50)
        .map(|_| {
            tree.coordinates
                .iter()
                .map(|c| match c.limits {
                    Some([lo, hi]) => lo + (hi - lo) * uniform(),
                    None => c.default,
                })
                .collect()
        })
        .collect();
    let json: Vec<Value> = poses
        .iter()
        .map(|p| {
            Value::Object(
                tree.coordinates
                    .iter()
                    .zip(p)
                    .map(|(c, v)| (c.name.clone(), Value::from(*v)))
                    .collect(),
            )
        })
        .collect();
    let poses_file = dir.join("poses.json");
    std::fs::write(&poses_file, Value::Array(json).to_string()).unwrap();
    let out = dir.join("opensim.json");
    let o = Command::new(&python)
        .arg(repo().join("tools/osim/crosscheck.py"))
        .arg(fixture_path())
        .arg(&poses_file)
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let os: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let (mut worst_l, mut worst_r) = (0.0f64, 0.0f64);
    for (p, pose) in poses.iter().enumerate() {
        for m in inspect(&model, &tree, pose).unwrap() {
            let l = os["poses"][p]["length"][&m.name].as_f64().unwrap();
            worst_l = worst_l.max((l - m.length_m).abs());
            for (c, r) in &m.moment_arms_m {
                // OpenSim's root tx/ty are its joint frame's, ours the centre of mass's: the
                // same translations, so the same (zero) moment arms.
                let rr = os["poses"][p]["moment_arm"][&m.name][c].as_f64().unwrap();
                worst_r = worst_r.max((rr - r).abs());
            }
        }
    }
    println!("H0914M: largest length difference {worst_l:.2e} m, moment arm {worst_r:.2e} m over 50 poses");
    assert!(worst_l < 1e-4, "length {worst_l}");
    assert!(worst_r < 5e-4, "moment arm {worst_r}");
}

#[test]
fn an_exported_model_reads_back_to_the_same_paths() {
    for name in ["human-calibrated", "ostrich", "fish"] {
        let model = builtin(name);
        let xml = export(&model).unwrap().xml;
        let back = Model::from_spec(import_osim(&xml, name).unwrap().spec).unwrap();
        let (t0, t1) = (Tree::of(&model).unwrap(), Tree::of(&back).unwrap());
        let n0: Vec<&str> = t0.coordinates.iter().map(|c| c.name.as_str()).collect();
        let n1: Vec<&str> = t1.coordinates.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(n0, n1, "{name}");
        let mut values = t0.defaults();
        for (v, c) in values.iter_mut().zip(&t0.coordinates) {
            if let Some([lo, hi]) = c.limits {
                *v = 0.3 * lo + 0.7 * hi;
            }
        }
        let (a, b) = (
            inspect(&model, &t0, &values).unwrap(),
            inspect(&back, &t1, &values).unwrap(),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x.length_m - y.length_m).abs() < 1e-12, "{name} {}", x.name);
            for (p, q) in x.moment_arms_m.iter().zip(&y.moment_arms_m) {
                assert!((p.1 - q.1).abs() < 1e-8, "{name} {} about {}", x.name, p.0);
            }
        }
        for (b0, b1) in model.bodies.iter().zip(&back.bodies) {
            assert_eq!(b0.mass, b1.mass);
            assert!((b0.inertia - b1.inertia).abs() < 1e-12);
        }
    }
}

/// A model of two bars: a free root and `joint` (an XML joint element hanging `b` from `a`).
fn two_bars(joint: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="bars">
  <BodySet><objects>
    <Body name="a"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
    <Body name="b"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
  </objects></BodySet>
  <JointSet><objects>
    <PlanarJoint name="free"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/a</socket_child_frame>
      <coordinates><Coordinate name="a_tilt"/><Coordinate name="a_tx"/><Coordinate name="a_ty"><default_value>1</default_value></Coordinate></coordinates>
    </PlanarJoint>
    {joint}
  </objects></JointSet>
</Model></OpenSimDocument>"#
    )
}

#[test]
fn a_knee_whose_translations_follow_its_angle_is_read_and_what_leaves_the_plane_refused() {
    let knee = r#"<CustomJoint name="knee">
      <socket_parent_frame>/bodyset/a</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
      <coordinates><Coordinate name="knee_angle"/></coordinates>
      <SpatialTransform>
        <TransformAxis name="rotation1"><coordinates>knee_angle</coordinates><axis>0 0 1</axis>
          <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
        <TransformAxis name="translation1"><coordinates>knee_angle</coordinates><axis>1 0 0</axis>
          <SimmSpline name="function"><x>-2 0</x><y>-0.003 0.001</y></SimmSpline></TransformAxis>
        <TransformAxis name="translation2"><coordinates></coordinates><axis>0 1 0</axis>
          <Constant name="function"><value>-0.4</value></Constant></TransformAxis>
      </SpatialTransform></CustomJoint>"#;
    // The x translation follows the angle, the constant y is the other axis' function.
    let spec = import_osim(&two_bars(knee), "knee.osim").unwrap().spec;
    let t = spec.joints[0].translation.as_ref().expect("a translating hinge");
    assert_eq!(t.frame_angle, 0.0);
    assert_eq!(
        t.x,
        FunctionSpec::SimmSpline {
            x: vec![-2.0, 0.0],
            y: vec![-0.003, 0.001]
        }
    );
    assert_eq!(t.y, FunctionSpec::Constant { value: -0.4 });
    let model = strand_sim::Model::from_spec(spec).unwrap();
    let j = &model.joints[0];
    let at = j.parent_anchor_at(-1.0);
    assert!(
        (at[0] - j.parent_anchor[0] + 0.001).abs() < 1e-15
            && (at[1] - j.parent_anchor[1] + 0.4).abs() < 1e-15
    );
    // Constant translations alone fold into the parent anchor: a plain hinge.
    let constant = knee.replace(
        r#"<coordinates>knee_angle</coordinates><axis>1 0 0</axis>
          <SimmSpline name="function"><x>-2 0</x><y>-0.003 0.001</y></SimmSpline>"#,
        r#"<coordinates></coordinates><axis>1 0 0</axis>
          <Constant name="function"><value>0.02</value></Constant>"#,
    );
    let spec = import_osim(&two_bars(&constant), "knee.osim").unwrap().spec;
    assert!(spec.joints[0].translation.is_none());
    assert_eq!(spec.joints[0].name, "knee_angle");
    // A translation out of the plane, another function kind, knots that do not increase.
    let refused = [
        (
            knee.replace("<axis>0 1 0</axis>", "<axis>0 0 1</axis>")
                .replace(
                    "<coordinates></coordinates><axis>0 0 1</axis>",
                    "<coordinates>knee_angle</coordinates><axis>0 0 1</axis>",
                )
                .replace(
                    "<Constant name=\"function\"><value>-0.4</value></Constant>",
                    "<SimmSpline name=\"function\"><x>-2 0</x><y>0 0.01</y></SimmSpline>",
                ),
            "moves the child along z with \"knee_angle\": out of the plane",
        ),
        (
            knee.replace("SimmSpline", "NaturalCubicSpline"),
            "NaturalCubicSpline \"function\": a NaturalCubicSpline is not read",
        ),
        (
            knee.replace("<x>-2 0</x>", "<x>0 -2</x>"),
            "SimmSpline \"function\": <x>: knot 1 (-2) is not above knot 0 (0)",
        ),
    ];
    for (variant, needle) in refused {
        let e = import_osim(&two_bars(&variant), "knee.osim")
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "expected {needle:?} in: {e}");
        assert!(e.starts_with("knee.osim: line "), "{e}");
    }
}

#[test]
fn an_opensim_3_file_is_refused_with_the_one_line_conversion() {
    let v3 = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scone/Human0914.osim"),
    )
    .unwrap();
    let e = import_osim(&v3, "Human0914.osim").unwrap_err().to_string();
    assert!(e.contains("OpenSim 30000 format"), "{e}");
    assert!(
        e.contains(r#"python -c "import opensim as o; o.Model('IN').printToXML('OUT')""#),
        "{e}"
    );
}

#[test]
fn what_the_subset_does_not_hold_is_refused_by_element_and_name() {
    let text = fixture();
    let cases = [
        (
            text.replacen("<PathPoint name=\"bifemlh_r-P2\">", "<ConditionalPathPoint name=\"bifemlh_r-P2\">", 1)
                .replacen("</PathPoint>\n\t\t\t\t\t\t\t\t<PathPoint name=\"bifemlh_r-P3\">", "</ConditionalPathPoint>\n\t\t\t\t\t\t\t\t<PathPoint name=\"bifemlh_r-P3\">", 1),
            "ConditionalPathPoint \"bifemlh_r-P2\": <socket_coordinate> is missing",
        ),
        (
            text.replacen("<PathPoint name=\"bifemlh_r-P2\">", "<ConditionalPathPoint name=\"bifemlh_r-P2\"><socket_coordinate>/jointset/ground_pelvis/pelvis_tilt</socket_coordinate><range>-1 1</range>", 1)
                .replacen("</PathPoint>\n\t\t\t\t\t\t\t\t<PathPoint name=\"bifemlh_r-P3\">", "</ConditionalPathPoint>\n\t\t\t\t\t\t\t\t<PathPoint name=\"bifemlh_r-P3\">", 1),
            "ConditionalPathPoint \"bifemlh_r-P2\": its coordinate \"pelvis_tilt\" is not a hinge's",
        ),
        (
            text.replacen("<Millard2012EquilibriumMuscle name=\"hamstrings_r\">", "<RigidTendonMuscle name=\"hamstrings_r\">", 1)
                .replacen("</Millard2012EquilibriumMuscle>", "</RigidTendonMuscle>", 1),
            "RigidTendonMuscle \"hamstrings_r\": RigidTendonMuscle is not read",
        ),
        (
            text.replacen("<OpenSimDocument Version=\"40000\">", "<OpenSimDocument Version=\"30000\">", 1),
            "OpenSim 30000 format",
        ),
        (
            text.replacen("<PinJoint name=\"knee_r\">", "<BallJoint name=\"knee_r\">", 1)
                .replacen("</PinJoint>\n\t\t\t\t<PinJoint name=\"ankle_r\">", "</BallJoint>\n\t\t\t\t<PinJoint name=\"ankle_r\">", 1),
            "BallJoint \"knee_r\": BallJoint is not read",
        ),
    ];
    for (variant, needle) in cases {
        let e = import_osim(&variant, "H0914M.osim").unwrap_err().to_string();
        assert!(e.contains(needle), "expected {needle:?} in: {e}");
        assert!(e.starts_with("H0914M.osim: line "), "{e}");
    }
}

#[test]
fn malformed_xml_is_reported_with_its_line_and_column() {
    let text = fixture().replacen("</BodySet>", "</BodySett>", 1);
    let line = text.lines().position(|l| l.contains("</BodySett>")).unwrap() + 1;
    let e = import_osim(&text, "broken.osim").unwrap_err();
    match &e {
        Error::Xml { line: l, column, .. } => {
            assert_eq!(*l as usize, line, "{e}");
            assert_eq!(*column, 3, "{e}");
        }
        other => panic!("expected an XML error, got {other}"),
    }
    assert!(
        e.to_string()
            .starts_with(&format!("broken.osim: line {line}, column 3: malformed XML")),
        "{e}"
    );
}

#[test]
fn exported_muscles_read_back_with_their_parameters_millard_de_groote_and_thelen() {
    // The fish with every muscle on De Groote and Fregly's curves, the ostrich on Millard's
    // (with compliant tendons and activation dynamics as the files say), the human on
    // Thelen's with changed curve parameters: each muscle's parameters come back as they went
    // out.
    let mut spec = builtin("fish").spec.clone();
    for m in &mut spec.muscles {
        m.curves = "degroote2016".into();
        m.tendon_strain = 0.04;
        m.fibre_damping = 0.05;
        m.initial_activation = 0.2;
        m.activation_dynamics = Some(strand_sim::spec::ActivationSpec {
            tau_act: 0.012,
            tau_deact: 0.05,
        });
    }
    let degroote = Model::from_spec(spec).unwrap();
    let mut spec = builtin("human-calibrated").spec.clone();
    for (k, m) in spec.muscles.iter_mut().enumerate() {
        m.curves = "thelen2003".into();
        m.fibre_damping = 0.0;
        m.thelen_curves = (k % 2 == 0).then(|| strand_sim::spec::ThelenCurvesSpec {
            kshape_active: Some(0.5),
            flen: Some(1.6),
            af: Some(0.3),
            ..Default::default()
        });
    }
    let thelen = Model::from_spec(spec).unwrap();
    for (name, model, curves) in [
        ("fish-degroote", degroote, "degroote2016"),
        ("human-thelen", thelen, "thelen2003"),
        ("ostrich", builtin("ostrich"), "millard2012"),
        ("human", builtin("human"), "millard2012"),
    ] {
        let xml = export(&model).unwrap().xml;
        if curves == "degroote2016" {
            assert!(xml.contains("<DeGrooteFregly2016Muscle"), "{name}");
        }
        if curves == "thelen2003" {
            assert!(xml.contains("<Thelen2003Muscle"), "{name}");
        }
        let back = import_osim(&xml, name).unwrap().spec;
        assert_eq!(back.muscles.len(), model.muscles.len());
        for (m0, m1) in model.spec.muscles.iter().zip(&back.muscles) {
            let what = format!("{name} {}", m0.name);
            assert_eq!(m1.curves, curves, "{what}");
            for (a, b, field) in [
                (m0.max_force, m1.max_force, "max_force"),
                (m0.optimal_length, m1.optimal_length, "optimal_length"),
                (m0.slack_length, m1.slack_length, "slack_length"),
                (m0.max_velocity, m1.max_velocity, "max_velocity"),
                (m0.pennation, m1.pennation, "pennation"),
            ] {
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "{what}.{field}: {a} -> {b}"
                );
            }
            // The Millard curves' shapes (human's are its source's) come back too.
            let shape =
                |m: &strand_sim::spec::MuscleSpec| m.millard_curves.clone().unwrap_or_default().shape();
            assert_eq!(shape(m0), shape(m1), "{what}: millard_curves");
            assert_eq!(m0.millard_curves.is_some(), m1.millard_curves.is_some(), "{what}");
            let thelen =
                |m: &strand_sim::spec::MuscleSpec| m.thelen_curves.clone().unwrap_or_default().shape();
            assert_eq!(thelen(m0), thelen(m1), "{what}: thelen_curves");
            if m0.tendon_strain > 0.0 {
                assert!((m0.tendon_strain - m1.tendon_strain).abs() < 1e-12, "{what}");
                assert!((m0.fibre_damping - m1.fibre_damping).abs() < 1e-12, "{what}");
            }
            match (&m0.activation_dynamics, &m1.activation_dynamics) {
                (Some(a), Some(b)) => {
                    assert!((a.tau_act - b.tau_act).abs() < 1e-12, "{what}");
                    assert!((a.tau_deact - b.tau_deact).abs() < 1e-12, "{what}");
                }
                (None, None) => {}
                other => panic!("{what}: activation dynamics {other:?}"),
            }
        }
        Model::from_spec(back).unwrap();
    }
}

#[test]
fn de_grootes_defaults_are_opensims_and_changed_curves_or_other_muscles_are_refused() {
    let model = {
        let mut spec = builtin("fish").spec.clone();
        for m in &mut spec.muscles {
            m.curves = "degroote2016".into();
            m.activation_dynamics = Some(strand_sim::spec::ActivationSpec {
                tau_act: 0.012,
                tau_deact: 0.05,
            });
        }
        Model::from_spec(spec).unwrap()
    };
    let xml = export(&model).unwrap().xml;
    // Without the time constants, OpenSim's De Groote defaults (15 and 60 ms) apply.
    let mut bare = xml.clone();
    for tag in ["activation_time_constant", "deactivation_time_constant"] {
        while let Some(start) = bare.find(&format!("<{tag}>")) {
            let close = format!("</{tag}>");
            let end = bare[start..].find(&close).unwrap() + start + close.len();
            bare.replace_range(start..end, "");
        }
    }
    let back = import_osim(&bare, "bare.osim").unwrap().spec;
    for m in &back.muscles {
        let dynamics = m.activation_dynamics.as_ref().unwrap();
        assert_eq!(
            (dynamics.tau_act, dynamics.tau_deact),
            (0.015, 0.06),
            "{}",
            m.name
        );
    }
    for (edit, words) in [
        (
            (
                "<max_isometric_force>",
                "<active_force_width_scale>1.5</active_force_width_scale><max_isometric_force>",
            ),
            &["DeGrooteFregly2016Muscle", "active_force_width_scale is 1.5"][..],
        ),
        (
            (
                "<max_isometric_force>",
                "<ignore_passive_fiber_force>true</ignore_passive_fiber_force><max_isometric_force>",
            ),
            &["ignore_passive_fiber_force"],
        ),
        (
            ("DeGrooteFregly2016Muscle", "RigidTendonMuscle"),
            &["RigidTendonMuscle is not read", "and Thelen2003Muscle)"],
        ),
    ] {
        let text = xml.replacen(edit.0, edit.1, 1);
        let text = if edit.0 == "DeGrooteFregly2016Muscle" {
            xml.replace(edit.0, edit.1)
        } else {
            text
        };
        let e = import_osim(&text, "changed.osim").unwrap_err().to_string();
        for w in words {
            assert!(e.contains(w), "no `{w}` in: {e}");
        }
    }
}

#[test]
fn a_millard_shape_outside_opensims_conditions_is_refused_naming_the_property() {
    // human's export with one muscle's active curve ending below its optimum.
    let xml = export(&builtin("human")).unwrap().xml;
    let bad = xml.replacen(
        "<max_norm_active_fiber_length>1.9</max_norm_active_fiber_length>",
        "<max_norm_active_fiber_length>0.9</max_norm_active_fiber_length>",
        1,
    );
    assert_ne!(bad, xml, "the export writes the source's active curve");
    let err = import_osim(&bad, "bad.osim").unwrap_err().to_string();
    assert!(
        err.contains("max_norm_active_fiber_length") && err.contains("must exceed 1.05"),
        "{err}"
    );
    assert!(err.contains("ActiveForceLengthCurve"), "names the element: {err}");
}

/// The H0914M fixture with its hamstrings_r a Thelen2003Muscle carrying `extra` properties.
fn with_thelen_hamstrings(extra: &str) -> String {
    fixture()
        .replacen(
            "<Millard2012EquilibriumMuscle name=\"hamstrings_r\">",
            &format!("<Thelen2003Muscle name=\"hamstrings_r\">{extra}"),
            1,
        )
        .replacen("</Millard2012EquilibriumMuscle>", "</Thelen2003Muscle>", 1)
}

#[test]
fn a_thelen_muscle_imports_with_its_properties_and_its_limits_are_named() {
    let xml = with_thelen_hamstrings(
        "<FmaxTendonStrain>0.033</FmaxTendonStrain><KshapeActive>0.5</KshapeActive><Flen>1.8</Flen>",
    );
    let spec = import_osim(&xml, "thelen.osim").unwrap().spec;
    let m = spec.muscles.iter().find(|m| m.name == "hamstrings_r").unwrap();
    assert_eq!(m.curves, "thelen2003");
    assert_eq!(m.tendon_strain, 0.033);
    assert_eq!(m.fibre_damping, 0.0, "OpenSim's Thelen model is undamped");
    let shape = m.thelen_curves.clone().unwrap().shape();
    assert_eq!((shape.kshape_active, shape.flen), (0.5, 1.8));
    assert_eq!(
        shape.kshape_passive, 5.0,
        "an absent property is OpenSim's default"
    );
    let a = m.activation_dynamics.unwrap();
    assert_eq!(
        (a.tau_act, a.tau_deact),
        (0.01, 0.04),
        "the file's time constants"
    );
    let model = Model::from_spec(spec).unwrap();
    let p = model
        .muscles
        .iter()
        .find(|m| m.name == "hamstrings_r")
        .unwrap()
        .params;
    assert_eq!(p.curves, strand_sim::curves::Curves::Thelen2003);
    // Refused, each naming the muscle and the property: a rigid tendon (OpenSim has none for
    // Thelen), another largest pennation or minimum activation, a curve parameter OpenSim's
    // model cannot use.
    for (extra, words) in [
        (
            "<ignore_tendon_compliance>true</ignore_tendon_compliance>",
            &[
                "Thelen2003Muscle \"hamstrings_r\"",
                "ignore_tendon_compliance is true",
            ][..],
        ),
        (
            "<maximum_pennation_angle>1.2</maximum_pennation_angle>",
            &["hamstrings_r", "maximum_pennation_angle is 1.2"],
        ),
        ("<Flen>0.9</Flen>", &["hamstrings_r", "Flen: must be above 1"]),
    ] {
        let xml = with_thelen_hamstrings(extra);
        let e = import_osim(&xml, "thelen.osim").unwrap_err().to_string();
        for w in words {
            assert!(e.contains(w), "{extra}: {e} lacks {w}");
        }
    }
    let xml = with_thelen_hamstrings("<minimum_activation>0.05</minimum_activation>").replacen(
        "<minimum_activation>0.01</minimum_activation>",
        "",
        1,
    );
    let e = import_osim(&xml, "thelen.osim").unwrap_err().to_string();
    assert!(e.contains("minimum_activation is 0.05"), "{e}");
}

/// Human0914's vasti insert through MovingPathPoints whose z is a constant spline: kept as
/// the node's z, with no note. A z that changes with the knee keeps its value at the
/// coordinate's default and says so; a z function that is not one is refused by line.
#[test]
fn a_moving_points_z_is_kept_and_a_changing_one_noted() {
    let text = std::fs::read_to_string(common::human0914_fixture()).unwrap();
    let import = import_osim(&text, "Human0914_osim4.osim").unwrap();
    let vasti = import.spec.muscles.iter().find(|m| m.name == "vasti_r").unwrap();
    let moving = vasti.nodes.iter().find(|n| n.moving.is_some()).unwrap();
    assert!(moving.z != 0.0, "the insertion's z");
    assert!(
        import.notes.iter().all(|n| !n.contains("z of MovingPathPoint")),
        "{:#?}",
        import.notes
    );
    let constant = "<x> -2.0944 2.0944</x>\n\t\t\t\t\t\t\t\t\t\t\t<y> 0.0018 0.0018</y>";
    assert!(text.contains(constant), "the vasti's constant z spline");
    let changing = text.replacen(
        constant,
        "<x> -2.0944 2.0944</x>\n\t\t\t\t\t\t\t\t\t\t\t<y> 0.0018 0.0058</y>",
        1,
    );
    let import = import_osim(&changing, "changing.osim").unwrap();
    assert!(
        import
            .notes
            .iter()
            .any(|n| n.contains("z of MovingPathPoint(s) vas_int_r-P4 changes")),
        "{:#?}",
        import.notes
    );
    let broken = text.replacen(
        constant,
        "<x> 2.0944 -2.0944</x>\n\t\t\t\t\t\t\t\t\t\t\t<y> 0.0018 0.0018</y>",
        1,
    );
    let e = import_osim(&broken, "broken.osim").unwrap_err().to_string();
    assert!(e.starts_with("broken.osim: line ") && e.contains("<x>"), "{e}");
}

/// SCONE's Hunt-Crossley contact: kept by the import as a compliant ground (its parameters and
/// each sphere's centre in our body frame and radius), put in the model by
/// `with_compliant_contact`, written back by the export and read again unchanged.
#[test]
fn the_hunt_crossley_contact_is_read_and_written_back_unchanged() {
    let import = import_osim(&fixture(), "H0914M_osim4.osim").unwrap();
    let hc = import.hunt_crossley.clone().expect("H0914M's contact");
    assert_eq!(hc.stiffness, 2e6);
    assert_eq!(hc.spheres.len(), 4);
    assert!(hc.spheres.iter().all(|s| s.radius == 0.03), "{:?}", hc.spheres);
    assert!(import
        .notes
        .iter()
        .any(|n| n.starts_with("The contact models differ")));
    let compliant = import.with_compliant_contact().unwrap();
    assert_eq!(
        compliant.spec.ground.as_ref().unwrap().hunt_crossley.as_ref(),
        Some(&hc)
    );
    assert!(!compliant
        .notes
        .iter()
        .any(|n| n.starts_with("The contact models differ")));
    let model = Model::from_spec(compliant.spec.clone()).unwrap();
    let xml = export(&model).unwrap().xml;
    let again = import_osim(&xml, "exported.osim")
        .unwrap()
        .with_compliant_contact()
        .unwrap();
    assert_eq!(again.spec.ground.unwrap().hunt_crossley, Some(hc));
}
