//! Bad input: every case exits with code 2 and one clear `error:` message on stderr naming the
//! file, field or item, without a panic or a backtrace, and without creating the run folder.

use crate::common;

use common::{repo_model, run, write_json, Run, TempDir};
use serde_json::{json, Value};
use std::path::Path;

/// Require exit code 2, a single `error:` line on stderr holding every needle, nothing on
/// stdout, no panic and no backtrace.
fn assert_usage_error(r: &Run, needles: &[&str]) {
    assert_eq!(r.code, Some(2), "expected exit code 2: {}", r.describe());
    let errors = r.stderr.lines().filter(|l| l.starts_with("error:")).count();
    assert_eq!(errors, 1, "expected one `error:` line: {}", r.describe());
    assert!(
        r.stderr.starts_with("error:"),
        "stderr should start with the message: {}",
        r.describe()
    );
    for n in needles {
        assert!(
            r.stderr.contains(n),
            "the message should mention `{n}`: {}",
            r.describe()
        );
    }
    for bad in ["panicked", "stack backtrace", "RUST_BACKTRACE", "Backtrace"] {
        assert!(
            !r.stderr.contains(bad),
            "stderr contains `{bad}`: {}",
            r.describe()
        );
    }
    assert!(
        r.stdout.is_empty(),
        "nothing should be printed on stdout: {}",
        r.describe()
    );
}

/// `jump optimize MODEL_FILE --out OUT` with a tiny budget; the out folder must not appear.
fn optimize_model_file(t: &TempDir, file: &Path, needles: &[&str]) {
    let out = t.join("out");
    let (f, o) = (file.display().to_string(), out.display().to_string());
    let r = run(
        t.path(),
        &[
            "optimize",
            &f,
            "--generations",
            "1",
            "--population",
            "2",
            "--threads",
            "1",
            "--quiet",
            "--out",
            &o,
        ],
    );
    assert_usage_error(&r, needles);
    assert!(
        !out.exists(),
        "a rejected model left a run folder: {}",
        r.describe()
    );
}

/// Write fish.json changed by `edit` to `<name>.json` and check `jump optimize` rejects it.
fn bad_fish(test: &str, edit: impl FnOnce(&mut Value), needles: &[&str]) {
    let t = TempDir::new(test);
    let mut model = repo_model("fish");
    edit(&mut model);
    let file = t.join(&format!("{test}.json"));
    write_json(&file, &model);
    let mut all = vec![format!("{test}.json")];
    all.extend(needles.iter().map(|s| s.to_string()));
    optimize_model_file(&t, &file, &all.iter().map(String::as_str).collect::<Vec<_>>());
}

/// A valid params file (6 knots per fish muscle) as JSON.
fn fish_params() -> Value {
    let mut m = serde_json::Map::new();
    for name in common::names(&repo_model("fish"), "muscles") {
        m.insert(name, json!([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]));
    }
    Value::Object(m)
}

/// `jump simulate fish --params FILE EXTRA --out OUT` with FILE holding `text`.
fn simulate_params_text(test: &str, text: &str, extra: &[&str], needles: &[&str]) {
    let t = TempDir::new(test);
    let file = t.join("params.json");
    std::fs::write(&file, text).unwrap();
    let out = t.join("out");
    let (f, o) = (file.display().to_string(), out.display().to_string());
    let mut args = vec!["simulate", "fish", "--params", &f, "--out", &o];
    args.extend(extra);
    let r = run(t.path(), &args);
    assert_usage_error(&r, needles);
    assert!(
        !out.exists(),
        "rejected parameters left an output folder: {}",
        r.describe()
    );
}

/// A bad params file: the message must name the file and every needle.
fn simulate_params(test: &str, params: &Value, needles: &[&str]) {
    let text = serde_json::to_string_pretty(params).unwrap();
    simulate_params_text(test, &text, &[], &[&["params.json"], needles].concat());
}

/// `jump optimize fish FLAGS --out OUT` (tiny budget unless overridden).
fn optimize_flags(test: &str, flags: &[&str], needles: &[&str]) {
    let t = TempDir::new(test);
    let out = t.join("out");
    let o = out.display().to_string();
    let mut args = vec!["optimize", "fish", "--quiet", "--out", &o];
    args.extend(flags);
    let r = run(t.path(), &args);
    assert_usage_error(&r, needles);
    assert!(
        !out.exists(),
        "rejected flags left a run folder: {}",
        r.describe()
    );
}

// ---------------------------------------------------------------------------------------------
// Model files
// ---------------------------------------------------------------------------------------------

#[test]
fn missing_model_file() {
    let t = TempDir::new("missing_model_file");
    optimize_model_file(&t, &t.join("no_such_model.json"), &["no_such_model.json"]);
}

#[test]
fn unknown_model_name_lists_the_builtin_models() {
    let t = TempDir::new("unknown_model_name_lists_the_builtin_models");
    let r = run(t.path(), &["optimize", "fsh", "--quiet", "--out", "out"]);
    assert_usage_error(&r, &["fsh", "human-calibrated", "human-full", "ostrich", "fish"]);
}

#[test]
fn malformed_json_reports_line_and_column() {
    let t = TempDir::new("malformed_json_reports_line_and_column");
    let text = serde_json::to_string_pretty(&repo_model("fish")).unwrap();
    // Drop the comma after the first mass field: the parser stops at the next line.
    let lines: Vec<&str> = text.lines().collect();
    let k = lines
        .iter()
        .position(|l| l.trim().starts_with("\"mass\":") && l.ends_with(','))
        .expect("a mass line followed by another field");
    let mut bad: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    bad[k] = bad[k].trim_end_matches(',').to_string();
    let file = t.join("malformed.json");
    std::fs::write(&file, bad.join("\n")).unwrap();
    // Line numbers are 1-based: the error is on line k + 2.
    optimize_model_file(
        &t,
        &file,
        &["malformed.json", &format!("line {}", k + 2), "column"],
    );
}

#[test]
fn truncated_json() {
    let t = TempDir::new("truncated_json");
    let text = serde_json::to_string_pretty(&repo_model("fish")).unwrap();
    let file = t.join("truncated.json");
    std::fs::write(&file, &text[..text.len() / 2]).unwrap();
    optimize_model_file(&t, &file, &["truncated.json", "line", "column"]);
}

#[test]
fn unknown_field() {
    bad_fish(
        "unknown_field",
        |m| m["bodies"][1]["colour"] = json!("red"),
        &["colour"],
    );
    bad_fish(
        "unknown_top_level_field",
        |m| m["gravitty"] = json!([0.0, -9.81]),
        &["gravitty"],
    );
    bad_fish(
        "unknown_muscle_field",
        |m| m["muscles"][2]["max_forse"] = json!(100.0),
        &["max_forse"],
    );
}

#[test]
fn wrong_type() {
    // The message names the value, its position and its JSON path (list items by name).
    bad_fish(
        "wrong_type",
        |m| m["bodies"][1]["mass"] = json!("heavy"),
        &[
            "heavy",
            "line",
            "column",
            "bodies[1] \"body\".mass",
            "give a number",
        ],
    );
    bad_fish(
        "wrong_type_list",
        |m| m["bodies"][0]["size"] = json!(0.24),
        &["line", "column", "bodies[0] \"tail\".size"],
    );
    bad_fish(
        "wrong_type_muscles",
        |m| m["muscles"] = json!({"M1": 1}),
        &["line", "column", "muscles:", "expected a sequence"],
    );
}

/// Bug (a): a wrong type named only serde's message, not the field.
#[test]
fn wrong_type_names_the_json_path() {
    bad_fish(
        "wrong_type_names_the_json_path",
        |m| m["muscles"][2]["max_force"] = json!("strong"),
        &["muscles[2] \"M3\".max_force", "\"strong\"", "expected f64"],
    );
    bad_fish(
        "wrong_type_in_a_node",
        |m| m["muscles"][4]["nodes"][1]["point"] = json!([0.1, "x"]),
        &["muscles[4] \"M5\".nodes[1].point[1]"],
    );
}

/// Bug (a) for params files: the path names the muscle and the knot.
#[test]
fn params_wrong_type_names_the_json_path() {
    let mut p = fish_params();
    p["M4"][2] = json!(true);
    simulate_params("params_wrong_type_path", &p, &["M4[2]", "boolean"]);
}

/// Bug (b): the OS error of a missing model file was printed twice (message and cause).
#[test]
fn missing_model_file_prints_the_os_error_once() {
    let t = TempDir::new("missing_model_file_prints_the_os_error_once");
    let f = t.join("gone.json").display().to_string();
    let r = run(t.path(), &["optimize", &f, "--quiet", "--out", "out"]);
    assert_usage_error(&r, &["gone.json", "check the path"]);
    let n = r.stderr.matches("No such file or directory").count();
    assert_eq!(n, 1, "the OS error should appear once: {}", r.describe());
    assert!(!r.stderr.contains("caused by"), "{}", r.describe());
    assert_eq!(r.stderr.lines().count(), 1, "one line: {}", r.describe());
}

/// Bug (c): JSON positions appeared twice ("line 1, column 25: ... at line 1 column 25").
#[test]
fn json_error_position_is_given_once() {
    let t = TempDir::new("json_error_position_is_given_once");
    let file = t.join("bad.json");
    std::fs::write(&file, r#"{"name": "x", "bodies": [}"#).unwrap();
    let r = run(
        t.path(),
        &["optimize", &file.display().to_string(), "--quiet", "--out", "out"],
    );
    assert_usage_error(&r, &["bad.json", "line 1, column 26"]);
    assert_eq!(r.stderr.matches("line").count(), 1, "{}", r.describe());
    assert!(!r.stderr.contains(" at line "), "{}", r.describe());
    // The same for params files.
    simulate_params_text(
        "params_position_once",
        "{\"M1\": [0.1,, 0.2]}",
        &[],
        &["line 1, column 13"],
    );
    let t = TempDir::new("params_position_once_count");
    let file = t.join("params.json");
    std::fs::write(&file, "{\"M1\": [0.1,, 0.2]}").unwrap();
    let r = run(
        t.path(),
        &[
            "simulate",
            "fish",
            "--params",
            &file.display().to_string(),
            "--out",
            "out",
        ],
    );
    assert_eq!(r.stderr.matches("line").count(), 1, "{}", r.describe());
}

#[test]
fn non_finite_number_in_a_model_file() {
    let t = TempDir::new("non_finite_number_in_a_model_file");
    let mut model = repo_model("fish");
    model["muscles"][0]["max_force"] = json!(123456.789);
    let text = serde_json::to_string_pretty(&model)
        .unwrap()
        .replacen("123456.789", "1e999", 1);
    assert!(text.contains("1e999"));
    let file = t.join("infinite.json");
    std::fs::write(&file, text).unwrap();
    optimize_model_file(
        &t,
        &file,
        &[
            "infinite.json",
            "line",
            "muscles[0].max_force",
            "out of range",
            "finite",
        ],
    );
}

#[test]
fn model_file_that_is_not_json_text() {
    let t = TempDir::new("model_file_that_is_not_json_text");
    let file = t.join("binary.json");
    std::fs::write(&file, [0x7fu8, b'E', b'L', b'F', 0xff, 0xfe, 0, 1]).unwrap();
    optimize_model_file(&t, &file, &["binary.json", "UTF-8"]);
    optimize_model_file(&t, t.path(), &["folder"]);
}

#[test]
fn nonpositive_mass() {
    bad_fish(
        "zero_mass",
        |m| m["bodies"][1]["mass"] = json!(0.0),
        &["bodies[1] \"body\".mass"],
    );
    bad_fish(
        "negative_mass",
        |m| m["bodies"][0]["mass"] = json!(-0.7),
        &["\"tail\".mass", "-0.7"],
    );
    bad_fish(
        "negative_muscle_mass",
        |m| m["muscles"][3]["mass"] = json!(-0.1),
        &["\"M4\".mass"],
    );
}

#[test]
fn nonpositive_inertia() {
    bad_fish(
        "zero_inertia",
        |m| m["bodies"][2]["inertia"] = json!(0.0),
        &["\"head\".inertia"],
    );
    bad_fish(
        "negative_inertia",
        |m| m["bodies"][2]["inertia"] = json!(-1.0),
        &["\"head\".inertia"],
    );
}

#[test]
fn nonpositive_size() {
    bad_fish(
        "zero_size",
        |m| m["bodies"][0]["size"] = json!([0.24, 0.0]),
        &["\"tail\".size[1]"],
    );
    bad_fish(
        "negative_size",
        |m| m["bodies"][1]["size"] = json!([-0.16, 0.06]),
        &["\"body\".size[0]"],
    );
}

#[test]
fn nonpositive_force() {
    bad_fish(
        "zero_force",
        |m| m["muscles"][0]["max_force"] = json!(0.0),
        &["\"M1\".max_force"],
    );
    bad_fish(
        "negative_force",
        |m| m["muscles"][2]["max_force"] = json!(-5.0),
        &["\"M3\".max_force"],
    );
}

#[test]
fn nonpositive_length() {
    bad_fish(
        "zero_length",
        |m| m["muscles"][3]["optimal_length"] = json!(0.0),
        &["\"M4\".optimal_length"],
    );
    bad_fish(
        "negative_length",
        |m| m["muscles"][5]["optimal_length"] = json!(-0.25),
        &["\"M6\".optimal_length"],
    );
    bad_fish(
        "negative_slack_length",
        |m| m["muscles"][1]["slack_length"] = json!(-0.06),
        &["\"M2\".slack_length"],
    );
}

#[test]
fn node_on_a_missing_body() {
    bad_fish(
        "node_on_a_missing_body",
        |m| m["muscles"][4]["nodes"][2]["body"] = json!("fin"),
        &["\"M5\".nodes[2].body", "\"fin\""],
    );
}

#[test]
fn strand_with_one_node() {
    bad_fish(
        "strand_with_one_node",
        |m| {
            let first = m["muscles"][0]["nodes"][0].clone();
            m["muscles"][0]["nodes"] = json!([first]);
        },
        &["\"M1\".nodes", "two nodes"],
    );
}

#[test]
fn non_increasing_material_coordinates() {
    for (test, s) in [
        ("decreasing_s", [0.0, 0.1, 0.05]),
        ("repeated_s", [0.0, 0.1, 0.1]),
    ] {
        bad_fish(
            test,
            |m| {
                for (node, s) in m["muscles"][1]["nodes"].as_array_mut().unwrap().iter_mut().zip(s) {
                    node["s"] = json!(s);
                }
            },
            &["\"M2\".nodes[2].s"],
        );
    }
}

#[test]
fn joint_joining_a_body_to_itself() {
    bad_fish(
        "joint_joining_a_body_to_itself",
        |m| m["joints"][1]["child"] = json!("body"),
        &["joints[1] \"head_joint\"", "itself"],
    );
}

#[test]
fn joint_limits_lower_above_upper() {
    bad_fish(
        "joint_limits_lower_above_upper",
        |m| m["joints"][0]["limits"] = json!([1.0, -1.0]),
        &["joints[0] \"tail_joint\".limits"],
    );
}

#[test]
fn model_errors_from_simulate_too() {
    let t = TempDir::new("model_errors_from_simulate_too");
    let mut model = repo_model("fish");
    model["bodies"][1]["mass"] = json!(0.0);
    let file = t.join("massless.json");
    write_json(&file, &model);
    let params = t.join("params.json");
    write_json(&params, &fish_params());
    let (f, p, o) = (
        file.display().to_string(),
        params.display().to_string(),
        t.join("out").display().to_string(),
    );
    let r = run(t.path(), &["simulate", &f, "--params", &p, "--out", &o]);
    assert_usage_error(&r, &["massless.json", "\"body\".mass"]);
}

// ---------------------------------------------------------------------------------------------
// Flags
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_measure() {
    optimize_flags(
        "unknown_measure",
        &["--measure", "tail_fin"],
        &["tail_fin", "head", "head_tip"],
    );
}

#[test]
fn unknown_measure_in_simulate() {
    simulate_params_text(
        "unknown_measure_in_simulate",
        &fish_params().to_string(),
        &["--measure", "tail_fin"],
        &["tail_fin", "head_tip"],
    );
}

#[test]
fn population_of_one() {
    optimize_flags("population_of_one", &["--population", "1"], &["--population"]);
}

#[test]
fn zero_generations() {
    optimize_flags("zero_generations", &["--generations", "0"], &["--generations"]);
}

/// Bug (d): `jump simulate --landings` had no range check (and was truncated to u32).
#[test]
fn simulate_landings_out_of_range() {
    for (test, v) in [
        ("landings_zero", "0"),
        ("landings_101", "101"),
        ("landings_huge", "4294967297"),
    ] {
        simulate_params_text(
            test,
            &fish_params().to_string(),
            &["--landings", v],
            &["--landings", "1..=100"],
        );
    }
}

/// Bug (e): `--resume` silently ignored settings flags other than --generations/--threads.
#[test]
fn resume_refuses_settings_that_cannot_change() {
    let t = TempDir::new("resume_refuses_settings_that_cannot_change");
    let dir = t.join("run");
    common::optimize_fish(t.path(), &dir, &["--generations", "1", "--population", "2"]);
    let before = std::fs::read(dir.join("run.json")).unwrap();
    let d = dir.display().to_string();
    for flags in [
        &["--seed", "1"][..],
        &["--population", "6"],
        &["--measure", "head"],
        &["--sigma", "0.1"],
        &["--knots", "3"],
        &["--duration", "0.5"],
        &["--initial-mean", "0.2"],
        &["--unbounded"],
        &["--landings", "2"],
        &["--restarts", "1"],
        &["--w-activation", "0.5"],
    ] {
        let mut args = vec!["optimize", "--resume", &d, "--generations", "2", "--quiet"];
        args.extend(flags);
        let r = run(t.path(), &args);
        assert_usage_error(
            &r,
            &[
                flags[0],
                "cannot be changed on resume",
                "--generations",
                "--threads",
            ],
        );
    }
    let r = run(
        t.path(),
        &[
            "optimize", "--resume", &d, "--seed", "4", "--sigma", "0.2", "--quiet",
        ],
    );
    assert_usage_error(&r, &["--seed, --sigma cannot be changed"]);
    assert_eq!(
        std::fs::read(dir.join("run.json")).unwrap(),
        before,
        "run.json untouched"
    );
    assert!(!dir.join(".lock").exists());
}

#[test]
fn an_initial_mean_outside_the_knots_bounds_is_refused_unless_unbounded() {
    optimize_flags(
        "initial_mean_outside_bounds",
        &["--initial-mean", "5.5"],
        &["--initial-mean 5.5", "in [-4, 5]", "--unbounded", "--knot-bounds"],
    );
    for bad in ["2,1", "0", "a,b", "0,inf"] {
        optimize_flags(
            "knot_bounds_bad",
            &["--knot-bounds", bad],
            &[&format!("--knot-bounds {bad}"), "LO < HI"],
        );
    }
    optimize_flags(
        "initial_mean_far_outside_unbounded",
        &["--initial-mean", "7", "--unbounded"],
        &["--initial-mean 7", "near [0, 1]"],
    );
}

#[test]
fn unknown_objective_names_the_flag_and_the_choices() {
    optimize_flags(
        "unknown_objective",
        &["--objective", "sideways"],
        &["--objective", "sideways", "height", "distance"],
    );
}

#[test]
fn restarts_whose_population_grows_too_large_name_both_flags() {
    optimize_flags(
        "restart_growth_too_large",
        &["--restart-growth", "2", "--restarts", "20"],
        &["--restarts 20", "--restart-growth 2", "100000"],
    );
}

#[test]
fn zero_threads() {
    optimize_flags("zero_threads", &["--threads", "0"], &["--threads"]);
}

#[test]
fn out_of_range_settings() {
    optimize_flags("zero_duration", &["--duration", "0"], &["--duration"]);
    optimize_flags("infinite_duration", &["--duration", "inf"], &["--duration"]);
    optimize_flags("nan_sigma", &["--sigma", "NaN"], &["--sigma"]);
    optimize_flags("negative_weight", &["--w-activation=-1"], &["--w-activation"]);
    optimize_flags("zero_knots", &["--knots", "0"], &["--knots"]);
}

#[test]
fn out_is_a_file() {
    let t = TempDir::new("out_is_a_file");
    let file = t.join("taken");
    std::fs::write(&file, "x").unwrap();
    let o = file.display().to_string();
    let r = run(
        t.path(),
        &[
            "optimize",
            "fish",
            "--generations",
            "1",
            "--population",
            "4",
            "--quiet",
            "--out",
            &o,
        ],
    );
    assert_usage_error(&r, &["taken"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}

#[test]
fn resume_of_a_folder_that_is_not_a_run() {
    let t = TempDir::new("resume_of_a_folder_that_is_not_a_run");
    std::fs::create_dir_all(t.join("empty")).unwrap();
    let d = t.join("empty").display().to_string();
    let r = run(t.path(), &["optimize", "--resume", &d, "--quiet"]);
    assert_usage_error(&r, &["run.json"]);
}

#[test]
fn simulate_from_an_unfinished_run() {
    let t = TempDir::new("simulate_from_an_unfinished_run");
    let run_dir = t.join("run");
    common::optimize_fish(t.path(), &run_dir, &["--generations", "1", "--population", "2"]);
    std::fs::remove_file(run_dir.join("result.json")).unwrap();
    let (d, o) = (run_dir.display().to_string(), t.join("out").display().to_string());
    let r = run(t.path(), &["simulate", "--from", &d, "--out", &o]);
    assert_usage_error(&r, &["result.json"]);
}

// ---------------------------------------------------------------------------------------------
// Parameter files
// ---------------------------------------------------------------------------------------------

#[test]
fn params_file_of_the_wrong_shape() {
    simulate_params(
        "params_list",
        &json!([0.1, 0.2, 0.3]),
        &["line", "column", "MUSCLE"],
    );
    let mut scalar = fish_params();
    scalar["M3"] = json!(0.5);
    simulate_params("params_scalar", &scalar, &["line", "column"]);
    let mut empty = fish_params();
    empty["M2"] = json!([]);
    simulate_params("params_empty_muscle", &empty, &["\"M2\""]);
}

#[test]
fn params_file_with_nan() {
    let mut p = fish_params();
    p["M2"][3] = json!("NaN");
    simulate_params("params_with_nan", &p, &["NaN", "line", "column"]);
    // A number too large for f64 (JSON's nearest to infinity).
    let text = fish_params().to_string().replacen("0.4", "1e999", 1);
    simulate_params_text(
        "params_with_infinity",
        &text,
        &[],
        &["params.json", "line", "column"],
    );
}

#[test]
fn damaged_journal_is_refused_on_resume() {
    let t = TempDir::new("damaged_journal_is_refused_on_resume");
    let dir = t.join("run");
    common::optimize_fish(
        t.path(),
        &dir,
        &["--generations", "3", "--population", "2", "--restarts", "0"],
    );
    let journal = dir.join("journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    lines[1] = "{\"generation\": 1, oops";
    std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
    let d = dir.display().to_string();
    let r = run(t.path(), &["optimize", "--resume", &d, "--quiet"]);
    assert_usage_error(&r, &["journal.jsonl", "line 2", "restore"]);
}

#[test]
fn journal_of_another_run_is_refused_on_resume() {
    let t = TempDir::new("journal_of_another_run_is_refused_on_resume");
    let (a, b) = (t.join("a"), t.join("b"));
    let budget = ["--generations", "2", "--population", "2", "--restarts", "0"];
    common::optimize_fish(t.path(), &a, &[&budget[..], &["--seed", "1"]].concat());
    common::optimize_fish(t.path(), &b, &[&budget[..], &["--seed", "2"]].concat());
    std::fs::copy(b.join("journal.jsonl"), a.join("journal.jsonl")).unwrap();
    let d = a.display().to_string();
    let r = run(
        t.path(),
        &["optimize", "--resume", &d, "--generations", "3", "--quiet"],
    );
    assert_usage_error(&r, &["journal.jsonl", "does not match run.json", "generation 0"]);
}

#[test]
fn params_file_with_a_missing_muscle() {
    let mut p = fish_params();
    p.as_object_mut().unwrap().remove("M4");
    simulate_params("params_missing_muscle", &p, &["\"M4\""]);
}

#[test]
fn params_file_with_different_knot_counts() {
    let mut p = fish_params();
    p["M5"] = json!([0.1, 0.2, 0.3, 0.4, 0.5]);
    simulate_params("params_knot_counts", &p, &["\"M5\"", "5", "6"]);
}

#[test]
fn params_file_with_an_unknown_muscle() {
    let mut p = fish_params();
    p["M9"] = json!([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    simulate_params("params_unknown_muscle", &p, &["\"M9\"", "fish"]);
}

#[test]
fn missing_params_file() {
    let t = TempDir::new("missing_params_file");
    let (p, o) = (
        t.join("nope.json").display().to_string(),
        t.join("out").display().to_string(),
    );
    let r = run(t.path(), &["simulate", "fish", "--params", &p, "--out", &o]);
    assert_usage_error(&r, &["nope.json"]);
}
