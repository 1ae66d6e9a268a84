//! Model files: valid placement, and errors that name the item, the field and the fix.

use strand_sim::{Model, ModelError};

const GOOD: &str = r#"{ "name": "leg", "bodies": [
    { "name": "foot", "mass": 1.0, "inertia": 0.01, "size": [0.2, 0.05], "position": [0, 0.025] },
    { "name": "shank", "mass": 3.0, "inertia": 0.05, "size": [0.4, 0.08], "angle": 1.5707963267948966 } ],
  "joints": [ { "name": "ankle", "parent": "foot", "child": "shank",
                "parent_anchor": [-0.05, 0.025], "child_anchor": [-0.2, 0], "limits": [0.5, 2.5] } ],
  "ground": { "friction_body": "foot", "friction_point": [0.1, -0.025] },
  "muscles": [ { "name": "SOL", "max_force": 1000, "optimal_length": 0.05, "slack_length": 0.25,
      "nodes": [ { "body": "shank", "point": [0.0, -0.04] }, { "body": "foot", "point": [-0.1, 0.0] } ] } ],
  "measures": [ { "name": "knee", "body": "shank", "point": [0.2, 0] } ] }"#;

fn err(json: &str) -> String {
    match Model::from_json_str(json) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn good_model_places_child_from_joint() {
    let m = Model::from_json_str(GOOD).unwrap();
    let s = m.initial_state();
    // ankle at foot (-0.05, 0.05) world; shank centre 0.2 above it.
    assert!((s.q[3] + 0.05).abs() < 1e-12);
    assert!((s.q[4] - 0.25).abs() < 1e-12);
    assert_eq!(m.n_dof(), 6);
    assert!(s.contact.pin_x.is_some() && s.contact.on_ground);
}

#[test]
fn unknown_field_is_rejected_with_line_and_column() {
    let e = err(&GOOD.replace("\"max_force\"", "\"max_froce\""));
    assert!(e.contains("max_froce") && e.contains("line"), "{e}");
}

#[test]
fn wrong_type_is_rejected() {
    let e = err(&GOOD.replace("\"mass\": 3.0", "\"mass\": \"heavy\""));
    assert!(e.contains("line") && e.contains("expected"), "{e}");
}

#[test]
fn non_positive_values_name_the_field() {
    for (from, to, field) in [
        ("\"mass\": 3.0", "\"mass\": -3.0", "mass"),
        ("\"inertia\": 0.05", "\"inertia\": 0", "inertia"),
        ("\"size\": [0.4, 0.08]", "\"size\": [0.4, 0]", "size[1]"),
        ("\"max_force\": 1000", "\"max_force\": 0", "max_force"),
        (
            "\"optimal_length\": 0.05",
            "\"optimal_length\": -1",
            "optimal_length",
        ),
    ] {
        let e = err(&GOOD.replace(from, to));
        assert!(e.contains(field) && e.contains("> 0"), "{field}: {e}");
    }
}

#[test]
fn names_are_checked() {
    let e = err(&GOOD.replace(
        "{ \"body\": \"foot\", \"point\": [-0.1, 0.0] }",
        "{ \"body\": \"toe\", \"point\": [-0.1, 0.0] }",
    ));
    assert!(
        e.contains("muscles[0] \"SOL\".nodes[1].body") && e.contains("toe") && e.contains("foot, shank"),
        "{e}"
    );
    let e = err(&GOOD.replace("\"child\": \"shank\"", "\"child\": \"foot\""));
    assert!(e.contains("itself"), "{e}");
    let e = err(&GOOD.replace("\"friction_body\": \"foot\"", "\"friction_body\": \"heel\""));
    assert!(e.contains("ground.friction_body"), "{e}");
}

#[test]
fn limits_and_strands_are_checked() {
    let e = err(&GOOD.replace("[0.5, 2.5]", "[2.5, 0.5]"));
    assert!(e.contains("lower limit"), "{e}");
    let e = err(&GOOD.replace("[0.5, 2.5]", "[0.0, 1.0]"));
    assert!(e.contains("outside"), "{e}");
    let e = err(&GOOD.replace(", { \"body\": \"foot\", \"point\": [-0.1, 0.0] }", ""));
    assert!(e.contains("at least two nodes"), "{e}");
    let e = err(&GOOD
        .replace(
            "\"point\": [0.0, -0.04] }",
            "\"point\": [0.0, -0.04], \"s\": 0.3 }",
        )
        .replace("\"point\": [-0.1, 0.0] }", "\"point\": [-0.1, 0.0], \"s\": 0.2 }"));
    assert!(e.contains("must increase"), "{e}");
}

#[test]
fn penetrating_pose_is_rejected() {
    let e = err(&GOOD.replace("\"position\": [0, 0.025]", "\"position\": [0, 0.0]"));
    assert!(e.contains("below the ground"), "{e}");
}

#[test]
fn missing_file_names_the_path() {
    match Model::from_file("/nonexistent/model.json") {
        Err(e @ ModelError::Io { .. }) => assert!(e.to_string().contains("/nonexistent/model.json")),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn compliant_tendons_are_checked() {
    let tendon = |extra: &str| {
        GOOD.replace(
            "\"slack_length\": 0.25,",
            &format!("\"slack_length\": 0.15, {extra}"),
        )
    };
    let m = Model::from_json_str(&tendon("\"tendon_strain\": 0.04,")).expect("a compliant tendon loads");
    assert!(m.muscles[0].params.compliant_tendon());
    // The initial fibre is at its static equilibrium (activation 0: tendon slack or balancing
    // the passive force).
    let s = m.initial_state();
    assert!(
        s.fibre_length[0].is_finite() && s.fibre_length[0] > 0.0,
        "{:?}",
        s.fibre_length
    );
    let e = err(&tendon("\"tendon_strain\": 0.7,"));
    assert!(e.contains("tendon_strain") && e.contains("below 0.5"), "{e}");
    let e = err(&tendon("\"tendon_strain\": -0.01,"));
    assert!(e.contains("tendon_strain"), "{e}");
    let e = err(&tendon("\"tendon_strain\": 0.04, \"fibre_damping\": 0,"));
    assert!(e.contains("fibre_damping"), "{e}");
    let e = err(&GOOD.replace(
        "\"slack_length\": 0.25,",
        "\"slack_length\": 0, \"tendon_strain\": 0.04,",
    ));
    assert!(
        e.contains("slack_length") && e.contains("positive slack length"),
        "{e}"
    );
    let e = err(&GOOD.replace(
        "\"slack_length\": 0.25,",
        "\"slack_length\": 1e300, \"tendon_strain\": 0.04,",
    ));
    assert!(e.contains("slack_length") && e.contains("millimetres?"), "{e}");
}

#[test]
fn a_muscle_whose_fibre_equilibrium_overflows_is_refused_by_name() {
    // Found by tests/proptest_loader.rs: an optimal length of 1e-320 m (positive, so every
    // field check passed) gave a compliant fibre an infinite equilibrium length, and the
    // model started non-finite.
    let mut spec: serde_json::Value =
        serde_json::from_str(include_str!("../../../models/human-calibrated.json")).unwrap();
    spec["muscles"][2]["optimal_length"] = serde_json::json!(1e-320);
    let name = spec["muscles"][2]["name"].as_str().unwrap().to_string();
    let err = strand_sim::Model::from_json_str(&spec.to_string())
        .unwrap_err()
        .to_string();
    assert!(err.contains(&format!("muscles[2] \"{name}\"")), "{err}");
    assert!(err.contains("equilibrium length"), "{err}");
}

// Issue 30, meaningless model files -----------------------------------------------------------

#[test]
fn a_model_starting_in_the_air_is_refused_unless_it_says_so() {
    let lifted = GOOD.replace("\"position\": [0, 0.025]", "\"position\": [0, 2.025]");
    let e = err(&lifted);
    assert!(
        e.contains("ground.friction_body")
            && e.contains("starts in the air")
            && e.contains("2.000000 m above the ground")
            && e.contains("\"starts_airborne\": true"),
        "{e}"
    );
    // A drop jump says so, and loads in the air.
    let drop = lifted.replacen(
        "{ \"name\": \"leg\",",
        "{ \"name\": \"leg\", \"starts_airborne\": true,",
        1,
    );
    let m = Model::from_json_str(&drop).expect("a model that says it starts airborne loads");
    assert!(m.spec.starts_airborne && !m.initial_state().contact.on_ground);
    // Within the takeoff height it stands on the ground.
    let m = Model::from_json_str(&GOOD.replace("\"position\": [0, 0.025]", "\"position\": [0, 0.02505]"))
        .expect("50 um up is on the ground");
    assert!(!m.spec.starts_airborne && m.initial_state().contact.on_ground);
}

#[test]
fn a_body_starting_below_the_ground_is_refused_contact_body_or_not() {
    // The shank is no contact body; pointing down from the ankle it starts below the ground.
    let sunk = GOOD
        .replace(
            "\"friction_point\": [0.1, -0.025] }",
            "\"friction_point\": [0.1, -0.025], \"contact_bodies\": [\"foot\"] }",
        )
        .replace("\"angle\": 1.5707963267948966", "\"angle\": -1.5707963267948966")
        .replace("[0.5, 2.5]", "[-2.5, 2.5]");
    let e = err(&sunk);
    assert!(
        e.contains("bodies[1] \"shank\"")
            && e.contains("starts below the ground")
            && e.contains("m below y = 0"),
        "{e}"
    );
}

#[test]
fn angles_beyond_two_pi_are_refused_as_degrees() {
    let e = err(&GOOD.replace("\"angle\": 1.5707963267948966", "\"angle\": 75"));
    assert!(
        e.contains("bodies[1] \"shank\".angle") && e.contains("radians?") && e.contains("1.3090 rad"),
        "{e}"
    );
    let e = err(&GOOD.replace("[0.5, 2.5]", "[17, 115]"));
    assert!(
        e.contains("joints[0] \"ankle\".limits[0]") && e.contains("radians?"),
        "{e}"
    );
    // 2 pi itself is an angle.
    let m = GOOD.replace("[0.5, 2.5]", "[-6.283185307179586, 6.283185307179586]");
    Model::from_json_str(&m).expect("limits of +-2 pi load");
}

#[test]
fn lengths_in_millimetres_and_masses_in_grams_are_refused_with_the_units() {
    // Masses in grams: a 1000 kg foot of 20 cm.
    let e = err(&GOOD.replace("\"mass\": 1.0", "\"mass\": 1000.0"));
    assert!(
        e.contains("bodies[0] \"foot\".mass") && e.contains("kg/m^3") && e.contains("masses in grams?"),
        "{e}"
    );
    // Lengths in millimetres: a 200 m foot.
    let e = err(&GOOD.replace("\"size\": [0.2, 0.05]", "\"size\": [200, 50]"));
    assert!(
        e.contains("bodies[0] \"foot\".size[0]") && e.contains("200 m") && e.contains("millimetres?"),
        "{e}"
    );
    // A small animal's millimetres (a 2 m, 10 g segment) are far too light.
    let e = err(&GOOD.replace(
        "\"mass\": 1.0, \"inertia\": 0.01, \"size\": [0.2, 0.05]",
        "\"mass\": 0.01, \"inertia\": 0.01, \"size\": [2, 0.5]",
    ));
    assert!(
        e.contains("bodies[0] \"foot\".mass") && e.contains("lengths in millimetres?"),
        "{e}"
    );
    // A muscle's lengths in millimetres.
    let e = err(&GOOD.replace("\"slack_length\": 0.25", "\"slack_length\": 250"));
    assert!(
        e.contains("muscles[0] \"SOL\".slack_length") && e.contains("250 m") && e.contains("millimetres?"),
        "{e}"
    );
}

#[test]
fn every_built_in_model_and_fixture_loads_and_stands_on_the_ground() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    for dir in [
        "models",
        "tests/fixtures/models",
        "crates/strand-sim/tests/fixtures",
    ] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "json") {
                files.push(path);
            }
        }
    }
    assert!(files.len() >= 7, "{files:?}");
    for path in files {
        let m = Model::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!m.spec.starts_airborne, "{}", path.display());
        assert!(m.initial_state().contact.on_ground, "{}", path.display());
    }
}

#[test]
fn curve_families_load_and_unknown_ones_are_refused_by_name() {
    use strand_sim::curves::Curves;
    let with = |extra: &str| {
        GOOD.replace(
            "\"slack_length\": 0.25,",
            &format!("\"slack_length\": 0.15, {extra}"),
        )
    };
    for family in Curves::ALL {
        for tendon in [
            "",
            "\"tendon_strain\": 0.049,",
            "\"tendon_strain\": 0.049, \"pennation\": 0.3,",
            "\"pennation\": 0.3,",
        ] {
            let json = with(&format!("\"curves\": \"{}\", {tendon}", family.name()));
            if family == Curves::Thelen2003 && !tendon.contains("tendon_strain") {
                // OpenSim's Thelen muscle has no rigid tendon: refused, naming the field.
                let e = err(&json);
                assert!(e.contains("tendon_strain") && e.contains("thelen2003"), "{e}");
                continue;
            }
            let m = Model::from_json_str(&json).unwrap_or_else(|e| panic!("{}: {e}", family.name()));
            assert_eq!(m.muscles[0].params.curves, family);
            // It steps, at full excitation, with finite results.
            let mut s = m.initial_state();
            let mut ws = strand_sim::Workspace::new(&m);
            for _ in 0..400 {
                strand_sim::step(&m, &mut s, &mut ws, &[1.0]).unwrap();
            }
            assert!(s.q.iter().chain(&s.v).all(|x| x.is_finite()), "{}", family.name());
        }
    }
    // The default is MuJoCo's.
    assert_eq!(
        Model::from_json_str(GOOD).unwrap().muscles[0].params.curves,
        Curves::Mujoco
    );
    let e = err(&with("\"curves\": \"hill1938\","));
    for part in [
        "muscles[0]",
        "curves",
        "hill1938",
        "\"mujoco\"",
        "\"millard2012\"",
        "\"degroote2016\"",
        "\"thelen2003\"",
    ] {
        assert!(e.contains(part), "{part} missing from: {e}");
    }
    // Pennation: loads; out of range refused by field.
    let m = Model::from_json_str(&with(
        "\"curves\": \"millard2012\", \"pennation\": 0.3, \"tendon_strain\": 0.049,",
    ))
    .unwrap();
    assert_eq!(m.muscles[0].params.pennation, 0.3);
    let e = err(&with("\"pennation\": 1.6,"));
    assert!(e.contains("pennation") && e.contains("rad"), "{e}");
    // MuJoCo's shape parameters with another family would be ignored: refused.
    let e = err(&with("\"curves\": \"millard2012\", \"fl_max\": 1.8,"));
    assert!(e.contains("fl_max") && e.contains("millard2012"), "{e}");
    // Thelen's parameters: with Thelen's curves only, each within what OpenSim's model uses.
    let thelen = "\"curves\": \"thelen2003\", \"tendon_strain\": 0.04, \"fibre_damping\": 0.0,";
    let m = Model::from_json_str(&with(&format!("{thelen} \"thelen_curves\": {{\"Flen\": 1.8}},"))).unwrap();
    assert_eq!(m.muscles[0].params.thelen.flen, 1.8);
    let e = err(&with(&format!("{thelen} \"thelen_curves\": {{\"Flen\": 0.8}},")));
    assert!(e.contains("thelen_curves.Flen") && e.contains("above 1"), "{e}");
    let e = err(&with(
        "\"curves\": \"millard2012\", \"thelen_curves\": {\"Af\": 0.3},",
    ));
    assert!(e.contains("thelen_curves") && e.contains("millard2012"), "{e}");
    // Undamped is Thelen's own equilibrium; any other family needs its damping.
    let e = err(&with(
        "\"curves\": \"millard2012\", \"tendon_strain\": 0.04, \"fibre_damping\": 0.0,",
    ));
    assert!(e.contains("fibre_damping"), "{e}");
}

#[test]
fn more_friction_bodies_are_contact_bodies_other_than_the_friction_body() {
    let with = |more: &str| {
        GOOD.replace(
            "\"friction_point\": [0.1, -0.025] }",
            &format!("\"friction_point\": [0.1, -0.025], \"more_friction_bodies\": {more} }}"),
        )
    };
    // The shank (a contact body: every body is by default) may be pinned too; it starts off the
    // ground, so its pin is not engaged.
    let m = Model::from_json_str(&with("[\"shank\"]")).unwrap();
    assert_eq!(m.ground.as_ref().unwrap().more.len(), 1);
    let s = m.initial_state();
    assert_eq!(s.contact.more_pins, vec![None]);
    for (more, words) in [
        ("[\"tail\"]", &["ground.more_friction_bodies[0]", "tail"][..]),
        ("[\"foot\"]", &["ground.more_friction_bodies[0]", "friction body"]),
        (
            "[\"shank\", \"shank\"]",
            &["ground.more_friction_bodies[1]", "listed twice"],
        ),
    ] {
        let e = err(&with(more));
        for w in words {
            assert!(e.contains(w), "{more}: {e} lacks {w}");
        }
    }
}

/// Named poses and a curriculum: a pose names bodies of the model, a curriculum a pose and
/// muscles of it, and its stages run down to the model's own pose; `ModelSpec::posed` moves
/// each listed body's angle that far towards the pose.
#[test]
fn poses_and_curricula_are_checked() {
    let with = |extra: &str| GOOD.replacen("\"measures\"", &format!("{extra}, \"measures\""), 1);
    let squat = r#""poses": {"squat": {"shank": 1.0}}"#;
    let m = Model::from_json_str(&with(squat)).unwrap();
    let half = m.spec.posed("squat", 0.5).unwrap();
    let a0 = std::f64::consts::FRAC_PI_2; // the shank's angle in GOOD
    assert_eq!(half.bodies[1].angle, a0 + 0.5 * (1.0 - a0));
    assert_eq!(
        half.bodies[0].angle, m.spec.bodies[0].angle,
        "an unlisted body keeps its angle"
    );
    assert!(Model::from_spec(half).is_ok());
    let e = err(&with(r#""poses": {"squat": {"knee": 1.0}}"#));
    assert!(
        e.contains("poses \"squat\".knee") && e.contains("no body named \"knee\""),
        "{e}"
    );
    let mut spec = m.spec.clone();
    spec.poses
        .get_mut("squat")
        .unwrap()
        .insert("shank".into(), f64::INFINITY);
    let e = Model::from_spec(spec).unwrap_err().to_string();
    assert!(
        e.contains("poses \"squat\".shank") && e.contains("not finite"),
        "{e}"
    );
    let cur = |c: &str| with(&format!("{squat}, \"curriculum\": {c}"));
    assert!(Model::from_json_str(&cur(r#"{"pose": "squat"}"#)).is_ok());
    let e = err(&cur(r#"{"pose": "lunge"}"#));
    assert!(
        e.contains("curriculum.pose") && e.contains("use one of the model's poses: squat"),
        "{e}"
    );
    let e = err(&cur(r#"{"pose": "squat", "rest_muscles": {"TA": 0.5}}"#));
    assert!(
        e.contains("curriculum.rest_muscles.TA") && e.contains("no muscle named \"TA\""),
        "{e}"
    );
    for stages in ["[0.6, 0.2]", "[0.2, 0.6, 0]", "[1.2, 0]", "[]"] {
        let e = err(&cur(&format!(r#"{{"pose": "squat", "stages": {stages}}}"#)));
        assert!(
            e.contains("curriculum.stages") && e.contains("ending with 0"),
            "{stages}: {e}"
        );
    }
    let e = err(&cur(r#"{"pose": "squat", "delay": 2.0}"#));
    assert!(e.contains("curriculum.delay") && e.contains("shorter"), "{e}");
    let e = err(&cur(r#"{"pose": "squat", "first_population": 1}"#));
    assert!(e.contains("curriculum.first_population"), "{e}");
    let e = err(&cur(r#"{"pose": "squat", "knots": 100}"#));
    assert!(e.contains("curriculum.knots") && e.contains("2 to 64"), "{e}");
    let e = err(&cur(r#"{"pose": "squat", "min_step": 1e-9}"#));
    assert!(e.contains("curriculum.min_step"), "{e}");
    let e = err(&cur(r#"{"pose": "squat", "max_stages": 2}"#));
    assert!(e.contains("curriculum.max_stages"), "{e}");
    let e = err(&cur(r#"{"pose": "squat", "stagez": [0]}"#));
    assert!(e.contains("stagez"), "{e}");
}

#[test]
fn standing_needs_a_ground_it_stands_on() {
    let with = |extra: &str| GOOD.replacen("\"measures\"", &format!("{extra}, \"measures\""), 1);
    let m = Model::from_json_str(&with(r#""standing": true"#)).unwrap();
    assert!(m.spec.standing);
    assert!(
        !Model::from_json_str(GOOD).unwrap().spec.standing,
        "off by default"
    );
    let e = err(&with(r#""standing": true, "starts_airborne": true"#));
    assert!(
        e.contains("standing") && e.contains("starts in the air") && e.contains("remove \"standing\""),
        "{e}"
    );
}
