//! `jump export --osim` and `jump inspect` through the binary: the file is written and its
//! notes go to stderr; inspect's JSON lines carry every muscle with its moment arms keyed by
//! the export's coordinate names; an unknown coordinate is exit 2 with the valid names.

use crate::common;

use common::{run, run_ok, TempDir};
use serde_json::Value;

#[test]
fn export_writes_the_osim_file_and_its_notes_on_stderr() {
    let dir = TempDir::new("cli_osim_export");
    let r = run_ok(dir.path(), &["export", "ostrich", "--osim", "ostrich.osim"]);
    assert_eq!(r.stdout.trim(), "ostrich.osim");
    assert!(
        r.stderr.contains("note: Strand mass is not represented"),
        "{}",
        r.describe()
    );
    assert!(
        r.stderr.contains("note: The contact models differ"),
        "{}",
        r.describe()
    );
    let xml = std::fs::read_to_string(dir.path().join("ostrich.osim")).unwrap();
    assert!(xml.contains("<PinJoint name=\"intertarsal\">"));
    assert!(xml.contains("<Millard2012EquilibriumMuscle name=\"GAS\">"));
}

#[test]
fn inspect_json_has_one_object_per_muscle_keyed_by_coordinate() {
    let dir = TempDir::new("cli_osim_inspect");
    let r = run_ok(
        dir.path(),
        &[
            "inspect",
            "human-calibrated",
            "--pose",
            "knee=1.2,hip=-0.3",
            "--json",
        ],
    );
    let lines: Vec<Value> = r
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 8, "{}", r.describe());
    for m in &lines {
        assert!(m["length_m"].as_f64().unwrap() > 0.1);
        assert!(m["isometric_force_n"].as_f64().unwrap() >= 0.0);
        let arms = m["moment_arms_m"].as_object().unwrap();
        let keys: Vec<&str> = arms.keys().map(String::as_str).collect();
        assert_eq!(keys, ["ankle", "foot_tilt", "foot_tx", "foot_ty", "hip", "knee"]);
    }
    let vas = lines.iter().find(|m| m["name"] == "VAS").unwrap();
    assert!(
        vas["moment_arms_m"]["knee"].as_f64().unwrap() < -0.03,
        "the vasti extend the knee"
    );
    let text = run_ok(
        dir.path(),
        &["inspect", "human-calibrated", "--pose", "knee=1.2,hip=-0.3"],
    );
    assert!(text.stdout.contains("VAS"), "{}", text.describe());
}

#[test]
fn inspect_refuses_an_unknown_coordinate_naming_the_valid_ones() {
    let dir = TempDir::new("cli_osim_unknown");
    let r = run(dir.path(), &["inspect", "fish", "--pose", "tail=0.1"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("unknown coordinate \"tail\"; the model's coordinates: tail_tilt, tail_tx, tail_ty, tail_joint, head_joint"),
        "{}",
        r.describe()
    );
    assert!(r.stdout.is_empty());
}

#[test]
fn import_writes_a_model_that_loads_and_refuses_malformed_xml_with_exit_2() {
    let dir = TempDir::new("cli_osim_import");
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../jump-osim/tests/fixtures/scone/H0914M_osim4.osim");
    let r = run_ok(
        dir.path(),
        &[
            std::ffi::OsStr::new("import"),
            fixture.as_os_str(),
            "--out".as_ref(),
            "h0914m.json".as_ref(),
        ],
    );
    assert_eq!(r.stdout.trim(), "h0914m.json");
    assert!(
        r.stderr.contains("note: ") && !r.stderr.contains("projected into the plane"),
        "{}",
        r.describe()
    );
    // The path points keep their z (H0914M's are up to several cm out of the plane).
    let imported: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("h0914m.json")).unwrap()).unwrap();
    let out_of_plane = imported["muscles"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| m["nodes"].as_array().unwrap())
        .filter(|n| n["z"].as_f64().is_some_and(|z| z.abs() > 1e-3))
        .count();
    assert!(out_of_plane > 0, "no node keeps a z: {}", r.describe());
    let inspect = run_ok(
        dir.path(),
        &["inspect", "h0914m.json", "--pose", "knee_angle_r=-1.0", "--json"],
    );
    assert_eq!(inspect.stdout.lines().count(), 14, "{}", inspect.describe());
    let text = std::fs::read_to_string(&fixture)
        .unwrap()
        .replacen("</JointSet>", "</JointSett>", 1);
    std::fs::write(dir.path().join("broken.osim"), text).unwrap();
    let bad = run(dir.path(), &["import", "broken.osim"]);
    assert_eq!(bad.code, Some(2), "{}", bad.describe());
    assert!(
        bad.stderr.contains("broken.osim: line ") && bad.stderr.contains(", column 3: malformed XML"),
        "{}",
        bad.describe()
    );
    assert!(bad.stdout.is_empty());
}

#[test]
fn every_command_takes_an_osim_model_as_its_model() {
    let dir = TempDir::new("cli_osim_as_model");
    let d = dir.path();
    // A built-in model exported to OpenSim, then optimised, replayed and listed from the file.
    run_ok(d, &["export", "fish", "--osim", "fish.osim"]);
    let r = run_ok(
        d,
        &[
            "optimize",
            "fish.osim",
            "--generations",
            "2",
            "--population",
            "4",
            "--threads",
            "1",
            "--out",
            "run",
            "--quiet",
        ],
    );
    assert!(r.stderr.contains("note: fish.osim: "), "{}", r.describe());
    let run_json: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("run/run.json")).unwrap()).unwrap();
    assert_eq!(run_json["model_source"], "fish.osim", "{run_json}");
    let sim = run_ok(
        d,
        &[
            "simulate",
            "fish.osim",
            "--params",
            "run/result.json",
            "--out",
            "replay",
        ],
    );
    let (a, b): (Value, Value) = (
        serde_json::from_str(&std::fs::read_to_string(d.join("run/result.json")).unwrap()).unwrap(),
        serde_json::from_str(&std::fs::read_to_string(d.join("replay/result.json")).unwrap()).unwrap(),
    );
    assert_eq!(a["objective"], b["objective"], "{}", sim.describe());
    let listed = run_ok(d, &["models", "fish.osim"]);
    assert!(listed.stdout.contains("muscles:  M1"), "{}", listed.describe());
    // SCONE's model, as it is.
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../jump-osim/tests/fixtures/scone/H0914M_osim4.osim");
    let listed = run_ok(d, &[std::ffi::OsStr::new("models"), fixture.as_os_str()]);
    assert!(listed.stdout.contains("soleus_l"), "{}", listed.describe());
    // A broken .osim given as a MODEL: exit 2 with its line and column.
    let text = std::fs::read_to_string(&fixture)
        .unwrap()
        .replacen("</JointSet>", "</JointSett>", 1);
    std::fs::write(d.join("broken.osim"), text).unwrap();
    for args in [
        &["models", "broken.osim"][..],
        &["optimize", "broken.osim", "--out", "never", "--quiet"],
    ] {
        let bad = run(d, args);
        assert_eq!(bad.code, Some(2), "{}", bad.describe());
        assert!(bad.stderr.contains("broken.osim: line "), "{}", bad.describe());
    }
    assert!(!d.join("never").exists());
}
