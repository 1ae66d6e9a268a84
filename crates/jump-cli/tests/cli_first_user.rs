//! What a first user runs into (issue 18), on the real binary: physically meaningless models
//! are refused or warned about, unphysical rollouts are failed evaluations, bodies cannot sink
//! through the floor unnoticed, and the flags do what their help says.

use crate::common;

use common::{optimize_fish, read_json, repo_model, run, run_ok, write_json, TempDir};
use serde_json::{json, Value};
use std::path::Path;

/// The hopper of the README's "Model files" section, as written there.
fn readme_hopper() -> Value {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
        .expect("reading README.md");
    let at = readme
        .find("## Model files")
        .expect("README has a Model files section");
    let start = readme[at..].find("```json\n").expect("a json block") + at + "```json\n".len();
    let end = readme[start..].find("```").expect("end of the json block") + start;
    serde_json::from_str(&readme[start..end]).expect("the README's model example is JSON")
}

/// Write `model` and a params file with every knot of every muscle at `level`.
fn model_and_params(t: &TempDir, name: &str, model: &Value, level: f64) -> (String, String) {
    let mpath = t.join(&format!("{name}.json"));
    write_json(&mpath, model);
    let params: serde_json::Map<String, Value> = common::names(model, "muscles")
        .into_iter()
        .map(|m| (m, json!(vec![level; 6])))
        .collect();
    let ppath = t.join(&format!("{name}-params.json"));
    write_json(&ppath, &Value::Object(params));
    (mpath.display().to_string(), ppath.display().to_string())
}

fn simulate(t: &TempDir, model: &str, params: &str, out: &str) -> (common::Run, Value) {
    let o = t.join(out).display().to_string();
    let r = run_ok(t.path(), &["simulate", model, "--params", params, "--out", &o]);
    let result = read_json(&t.join(out).join("result.json"));
    (r, result)
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

// Item 1 ------------------------------------------------------------------------------------

#[test]
fn readme_model_example_does_not_jump_with_its_muscle_off() {
    let t = TempDir::new("readme_model_example_does_not_jump_with_its_muscle_off");
    let hopper = readme_hopper();
    let (m, p) = model_and_params(&t, "hopper", &hopper, 0.0);
    let (r, result) = simulate(&t, &m, &p, "off");
    assert!(
        !r.stderr.contains("warning"),
        "the README example warns: {}",
        r.describe()
    );
    assert_eq!(
        result["took_off"], false,
        "it jumps with its muscle off: {result}"
    );
    assert!(
        result["takeoff_time_s"].is_null(),
        "it takes off with its muscle off"
    );
    let traj = std::fs::read_to_string(t.join("off/trajectory.csv")).unwrap();
    let force = column(&traj, "force_calf_n");
    assert!(
        force[0].abs() < 0.5 * 2000.0,
        "the relaxed calf pulls with {} N at the start",
        force[0]
    );
}

#[test]
fn a_large_initial_passive_force_is_warned_about_with_the_slack_length_that_fixes_it() {
    let t = TempDir::new("a_large_initial_passive_force_is_warned_about");
    let mut hopper = readme_hopper();
    // The README's old example: path 0.38 m, slack + optimal 0.26 m.
    hopper["muscles"][0]["max_force"] = json!(800);
    hopper["muscles"][0]["slack_length"] = json!(0.2);
    let (m, _) = model_and_params(&t, "old-hopper", &hopper, 0.0);
    let r = run_ok(t.path(), &["models", &m]);
    assert!(
        r.stderr.contains("warning:")
            && r.stderr.contains("muscles[0] \"calf\"")
            && r.stderr.contains("passive force")
            && r.stderr.contains("5.8 x max_force")
            && r.stderr.contains("a slack_length of 0.319 m"),
        "{}",
        r.describe()
    );
    // The built-in models carry no such warning.
    let r = run_ok(t.path(), &["models"]);
    assert!(!r.stderr.contains("warning"), "{}", r.describe());
}

// Item 2 ------------------------------------------------------------------------------------

#[test]
fn a_body_that_is_not_a_contact_body_cannot_sink_through_the_floor_unnoticed() {
    let t = TempDir::new("a_body_that_is_not_a_contact_body_cannot_sink");
    let hopper = readme_hopper();
    assert_eq!(hopper["ground"]["contact_bodies"], json!(["foot"]));
    let (m, p) = model_and_params(&t, "hopper", &hopper, 0.0);
    let (_, result) = simulate(&t, &m, &p, "sag");
    assert_eq!(result["stop_reason"], "fallen", "{result}");
    let traj = std::fs::read_to_string(t.join("sag/trajectory.csv")).unwrap();
    let leg_y = column(&traj, "leg_y_m");
    let lowest = leg_y.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        lowest > 0.0,
        "the leg's centre went {lowest} m below the ground before the fall ended the rollout"
    );
    // The objective carries the fall penalty: H - 1 m.
    let h = result["height_m"].as_f64().unwrap();
    assert!(result["objective"].as_f64().unwrap() > -h + 0.99, "{result}");
}

// Item 3 ------------------------------------------------------------------------------------

#[test]
fn a_sliding_node_on_a_body_the_strand_does_not_cross_is_refused() {
    let t = TempDir::new("a_sliding_node_on_a_body_the_strand_does_not_cross");
    let mut human = repo_model("human-calibrated");
    let sol = human["muscles"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|m| m["name"] == "SOL")
        .unwrap();
    let nodes = sol["nodes"].as_array_mut().unwrap();
    nodes.insert(
        1,
        json!({"body": "trunk", "point": [0.0, 0.0], "kind": "sliding"}),
    );
    let path = t.join("bad.json");
    write_json(&path, &human);
    let out = t.join("run");
    let r = run(
        t.path(),
        &["optimize", path.to_str().unwrap(), "--out", out.to_str().unwrap()],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("muscles[0] \"SOL\".nodes[1].body")
            && r.stderr.contains("\"trunk\"")
            && r.stderr.contains("does not cross"),
        "{}",
        r.describe()
    );
    assert!(!out.exists(), "a run folder was created for a refused model");
}

#[test]
fn a_muscle_on_one_body_is_warned_about() {
    let t = TempDir::new("a_muscle_on_one_body_is_warned_about");
    let mut human = repo_model("human-calibrated");
    let ta = human["muscles"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|m| m["name"] == "TA")
        .unwrap();
    ta["nodes"][1] = json!({"body": "shank", "point": [0.0, 0.02]});
    let path = t.join("one-body.json");
    write_json(&path, &human);
    let r = run_ok(t.path(), &["models", path.to_str().unwrap()]);
    assert!(
        r.stderr.contains("warning:")
            && r.stderr.contains("muscles[3] \"TA\".nodes")
            && r.stderr.contains("spans no joint"),
        "{}",
        r.describe()
    );
}

#[test]
fn an_unphysical_tension_or_body_speed_is_a_failed_evaluation() {
    let t = TempDir::new("an_unphysical_tension_or_body_speed_is_a_failed_evaluation");
    // A passive curve a hundred times too strong: the relaxed calf pulls with hundreds of kN.
    let mut strong = readme_hopper();
    strong["muscles"][0]["slack_length"] = json!(0.2);
    strong["muscles"][0]["fp_max"] = json!(100);
    let (m, p) = model_and_params(&t, "strong", &strong, 0.0);
    let (r, result) = simulate(&t, &m, &p, "strong");
    assert_eq!(result["stop_reason"], "unphysical", "{result}");
    assert_eq!(result["objective"], 10.0);
    assert_eq!(result["failed_evaluations"], 1);
    assert!(
        r.stdout.contains("muscle \"calf\"") && r.stdout.contains("20 x max_force"),
        "the reason names the muscle and the limit: {}",
        r.describe()
    );
    // An optimisation counts every such rollout as failed; as every one failed, it exits 3.
    let out = t.join("opt");
    let r = common::run(
        t.path(),
        &[
            "optimize",
            &m,
            "--generations",
            "1",
            "--population",
            "4",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(r.code, Some(3), "{}", r.describe());
    let res = read_json(&out.join("result.json"));
    assert_eq!(res["failed_evaluations"], 4, "{res}");
    assert_eq!(res["stop_reason"], "unphysical");
    // result.json says why: all four for the calf's tension, the first being the first sample.
    assert_eq!(res["failures"].as_array().map(Vec::len), Some(1), "{res}");
    let f = &res["failures"][0];
    assert_eq!(
        (&f["kind"], &f["count"], &f["generation"], &f["sample"]),
        (&json!("muscle_tension"), &json!(4), &json!(1), &json!(1)),
        "{f}"
    );
    assert!(f["detail"].as_str().unwrap().contains("muscle \"calf\""), "{f}");
    assert_eq!(
        result["failures"][0]["kind"], "muscle_tension",
        "jump simulate too: {result}"
    );

    // A body flung at 400 m/s.
    let mut fast = readme_hopper();
    fast["bodies"][0]["position"] = json!([0.0, 0.5]);
    fast["starts_airborne"] = json!(true);
    fast["bodies"][0]["velocity"] = json!([0.0, 400.0, 0.0]);
    let (m, p) = model_and_params(&t, "fast", &fast, 0.0);
    let (r, result) = simulate(&t, &m, &p, "fast");
    assert_eq!(result["stop_reason"], "unphysical", "{result}");
    assert_eq!(result["failures"][0]["kind"], "body_speed", "{result}");
    assert!(
        r.stdout.contains("body \"foot\"") && r.stdout.contains("50 m/s"),
        "{}",
        r.describe()
    );
}

// Items 4 and 8 -----------------------------------------------------------------------------

fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    [
        "run.json",
        "result.json",
        "journal.jsonl",
        "trajectory.csv",
        "trajectory.sto",
        "convergence.svg",
        "filmstrip.svg",
        "viewer.html",
    ]
    .iter()
    .map(|f| (f.to_string(), std::fs::read(dir.join(f)).unwrap()))
    .collect()
}

#[test]
fn resume_to_fewer_generations_is_refused_and_to_as_many_changes_nothing() {
    let t = TempDir::new("resume_to_fewer_generations_is_refused");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &["--generations", "3"]);
    let before = snapshot(&out);
    let o = out.display().to_string();
    let r = run(t.path(), &["optimize", "--resume", &o, "--generations", "2"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("already has 3 generations") && r.stderr.contains("--generations 2"),
        "{}",
        r.describe()
    );
    assert!(
        snapshot(&out) == before,
        "a refused resume changed the run folder"
    );
    let r = run_ok(t.path(), &["optimize", "--resume", &o]);
    assert!(r.stdout.contains("nothing to do"), "{}", r.describe());
    let r = run_ok(
        t.path(),
        &["optimize", "--resume", &o, "--generations", "3", "--quiet"],
    );
    assert_eq!(r.stdout, format!("{o}\n"));
    assert!(
        snapshot(&out) == before,
        "a resume with nothing to do changed the run folder"
    );
}

#[test]
fn resume_reports_replayed_and_new_work_apart_and_keeps_every_command() {
    let t = TempDir::new("resume_reports_replayed_and_new_work_apart");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &["--generations", "2"]);
    let o = out.display().to_string();
    // Plain progress (stderr is not a terminal): replayed generations are marked, no rate.
    let r = run_ok(
        t.path(),
        &["optimize", "--resume", &o, "--generations", "4", "--threads", "1"],
    );
    let gen_lines: Vec<&str> = r.stderr.lines().filter(|l| l.contains(" gen ")).collect();
    assert_eq!(gen_lines.len(), 4, "{}", r.describe());
    for l in &gen_lines[..2] {
        assert!(l.ends_with("replayed") && !l.contains("evals/s"), "{l}");
    }
    for l in &gen_lines[2..] {
        assert!(l.contains("evals/s"), "{l}");
    }
    assert!(
        r.stdout
            .contains("8 replayed from the journal (2 generations), 8 new (2 generations)"),
        "{}",
        r.describe()
    );
    let r = run_ok(
        t.path(),
        &["optimize", "--resume", &o, "--generations", "5", "--json"],
    );
    let finish: Value = serde_json::from_str(r.stdout.lines().last().unwrap()).unwrap();
    assert_eq!(finish["type"], "finish");
    assert_eq!(finish["replayed_generations"], 4);
    assert_eq!(finish["new_generations"], 1);
    assert_eq!(finish["new_evaluations"], 4);
    assert_eq!(finish["evaluations"], 20);
    let run_json = read_json(&out.join("run.json"));
    let sessions = run_json["sessions"].as_array().expect("run.json has sessions");
    assert_eq!(sessions.len(), 3);
    let budgets: Vec<&str> = sessions
        .iter()
        .map(|s| {
            let c: Vec<&str> = s["command"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a.as_str().unwrap())
                .collect();
            let k = c.iter().position(|a| *a == "--generations").unwrap();
            c[k + 1]
        })
        .collect();
    assert_eq!(budgets, ["2", "4", "5"], "every command that contributed");
    let news: Vec<u64> = sessions
        .iter()
        .map(|s| s["new_generations"].as_u64().unwrap())
        .collect();
    assert_eq!(news, [2, 2, 1]);
    assert_eq!(run_json["settings"]["cmaes"]["max_generations"], 5);
    let result = read_json(&out.join("result.json"));
    let total: f64 = sessions.iter().map(|s| s["wall_time_s"].as_f64().unwrap()).sum();
    assert_eq!(result["wall_time_s"].as_f64().unwrap().to_bits(), total.to_bits());
    assert_eq!(result["sessions"], 3);
    assert_eq!(finish["wall_time_s"].as_f64().unwrap().to_bits(), total.to_bits());
}

// Items 5 and 6 -----------------------------------------------------------------------------

#[test]
fn sweep_json_emits_json_lines_and_names_cases_by_folder() {
    let t = TempDir::new("sweep_json_emits_json_lines");
    let out = t.join("sweep");
    let o = out.display().to_string();
    let r = run_ok(
        t.path(),
        &[
            "sweep",
            "fish",
            "--set",
            "muscles.M1.max_force=300,500",
            "--generations",
            "1",
            "--population",
            "2",
            "--threads",
            "2",
            "--json",
            "--out",
            &o,
        ],
    );
    let events: Vec<Value> = r
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("`{l}` is not JSON: {e}")))
        .collect();
    let types: Vec<&str> = events.iter().map(|e| e["type"].as_str().unwrap()).collect();
    assert_eq!(types, ["start", "case", "case", "finish"], "{}", r.describe());
    assert_eq!(events[0]["cases"], 2);
    let mut cases: Vec<&str> = events[1..3].iter().map(|e| e["case"].as_str().unwrap()).collect();
    cases.sort();
    assert_eq!(cases, ["case-001", "case-002"]);
    for e in &events[1..3] {
        assert_eq!(e["status"], "ok");
        assert!(e["height_m"].is_number() && e["values"]["muscles.M1.max_force"].is_number());
    }
    assert_eq!(events[3]["failed"], 0);
    assert!(events[3]["highest_case"].is_string());
    assert!(
        !r.stderr.contains("case-0"),
        "per-case progress with --json: {}",
        r.describe()
    );
}

#[test]
fn sweep_errors_name_cases_as_their_folders() {
    let t = TempDir::new("sweep_errors_name_cases_as_their_folders");
    let r = run(
        t.path(),
        &[
            "sweep",
            "fish",
            "--set",
            "muscles.M1.max_force=300,-5",
            "--generations",
            "1",
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("case-002") && r.stderr.contains("max_force"),
        "{}",
        r.describe()
    );
}

#[test]
fn quiet_optimize_prints_the_suffixed_run_folder_alone() {
    let t = TempDir::new("quiet_optimize_prints_the_suffixed_run_folder_alone");
    let args = [
        "optimize",
        "fish",
        "--generations",
        "1",
        "--population",
        "2",
        "--threads",
        "1",
        "--quiet",
    ];
    let first = run_ok(t.path(), &args);
    let second = run_ok(t.path(), &args);
    assert_eq!(first.stdout, "runs/fish-head-seed1\n");
    assert_eq!(second.stdout, "runs/fish-head-seed1-2\n");
    assert!(t.join(second.stdout.trim()).join("result.json").exists());
}

// Item 7 ------------------------------------------------------------------------------------

#[test]
fn the_library_defaults_are_the_commands_defaults() {
    let t = TempDir::new("the_library_defaults_are_the_commands_defaults");
    let out = t.join("run");
    run_ok(
        t.path(),
        &[
            "optimize",
            "fish",
            "--generations",
            "1",
            "--population",
            "2",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let run_json = read_json(&out.join("run.json"));
    let lib = jump_opt::cmaes_driver::CmaesSettings {
        max_generations: 1,
        population: 2,
        ..Default::default()
    };
    assert_eq!(run_json["settings"]["cmaes"], serde_json::to_value(&lib).unwrap());
    let jump = jump_opt::rollout::JumpSettings {
        measure: Some("head".into()),
        ..Default::default()
    };
    assert_eq!(run_json["settings"]["jump"], serde_json::to_value(&jump).unwrap());
    let mean = jump_report::InitialMean::Constant(jump_report::DEFAULT_INITIAL_MEAN);
    assert_eq!(
        run_json["settings"]["initial_mean"],
        serde_json::to_value(mean).unwrap()
    );
}

// Item 9 ------------------------------------------------------------------------------------

#[test]
fn the_first_trajectory_row_reports_the_initial_forces() {
    let t = TempDir::new("the_first_trajectory_row_reports_the_initial_forces");
    let human = repo_model("human-calibrated");
    // Relaxed: the passive force of a stretched fibre. Since the strength calibration (issue
    // 12) the upright human's relaxed soleus is slack (0 N) and its tibialis anterior is
    // stretched (measured 399.5 N in the first two rows).
    let (m, p) = model_and_params(&t, "human-calibrated", &human, 0.0);
    simulate(&t, &m, &p, "sim");
    let traj = std::fs::read_to_string(t.join("sim/trajectory.csv")).unwrap();
    let sol = column(&traj, "force_TA_n");
    assert!(sol[1] > 10.0, "TA pulls from the first step: {}", sol[1]);
    assert!(
        (sol[0] - sol[1]).abs() < 0.1 * sol[1],
        "the initial row shows {} N, the next {} N",
        sol[0],
        sol[1]
    );
}

// Item 10 -----------------------------------------------------------------------------------

#[test]
fn help_shows_every_default_the_readme_lists() {
    let t = TempDir::new("help_shows_every_default_the_readme_lists");
    let help = run_ok(t.path(), &["optimize", "--help"]).stdout;
    for d in [
        "[default: the model's first]",
        "[default: 1]",
        "[default: 120]",
        "[default: 40]",
        "[default: 0.4]",
        "[default: 6]",
        "[default: 0.8]",
        "[default: 0.3 for every knot",
        "[default: 30]",
        "[default: as many as the budget allows]",
        "[default: all cores]",
        "[default: 0.05]",
        "runs/<model>-<measure>-seed<N>",
    ] {
        assert!(help.contains(d), "`jump optimize --help` lacks {d}:\n{help}");
    }
}

#[test]
fn value_errors_give_the_line_and_column_and_nan_is_named() {
    let t = TempDir::new("value_errors_give_the_line_and_column");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/fish.json"))
        .unwrap();
    // The first body's mass made negative, in place, so the line is known.
    let at = text.find("\"mass\":").unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let value_at = at + text[at..].find(|c: char| c.is_ascii_digit()).unwrap();
    let column = value_at - text[..value_at].rfind('\n').map_or(0, |k| k + 1) + 1;
    let bad = format!("{}-{}", &text[..value_at], &text[value_at..]);
    let path = t.join("negative.json");
    std::fs::write(&path, bad).unwrap();
    let r = run(t.path(), &["models", path.to_str().unwrap()]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr
            .contains(&format!("line {line}, column {column}: bodies[0] \"tail\".mass")),
        "expected line {line}, column {column}: {}",
        r.describe()
    );
    let nan = format!("{}NaN, \"x\": {}", &text[..value_at], &text[value_at..]);
    let path = t.join("nan.json");
    std::fs::write(&path, nan).unwrap();
    let r = run(t.path(), &["models", path.to_str().unwrap()]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("`NaN` is not a number in JSON"),
        "{}",
        r.describe()
    );
}

#[test]
fn models_describes_a_custom_model_file() {
    let t = TempDir::new("models_describes_a_custom_model_file");
    let (m, _) = model_and_params(&t, "hopper", &readme_hopper(), 0.0);
    let r = run_ok(t.path(), &["models", &m]);
    assert!(
        r.stdout.starts_with("hopper (")
            && r.stdout.contains("calf (1 sliding)")
            && !r.stdout.contains("ostrich"),
        "{}",
        r.describe()
    );
}

#[test]
fn simulate_params_accepts_a_result_json() {
    let t = TempDir::new("simulate_params_accepts_a_result_json");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &[]);
    let result = out.join("result.json");
    let sim = t.join("sim");
    run_ok(
        t.path(),
        &[
            "simulate",
            "fish",
            "--params",
            result.to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
        ],
    );
    common::assert_same_bits(
        &read_json(&sim.join("result.json"))["objective"],
        &read_json(&result)["objective"],
        "objective",
    );
}

#[test]
fn restarts_are_marked_on_the_convergence_plot_and_no_negative_zero_is_printed() {
    let t = TempDir::new("restarts_are_marked_on_the_convergence_plot");
    let out = t.join("run");
    let o = out.display().to_string();
    let r = run_ok(
        t.path(),
        &[
            "optimize",
            "human-calibrated",
            "--generations",
            "4",
            "--run-generations",
            "2",
            "--population",
            "4",
            "--out",
            &o,
        ],
    );
    assert!(!r.stdout.contains("-0.000"), "{}", r.describe());
    let svg = std::fs::read_to_string(out.join("convergence.svg")).unwrap();
    assert!(svg.contains(">restart<"), "no restart marker in the legend");
    let gens = read_json(&out.join("result.json"))["generations"].clone();
    assert_eq!(gens[0]["generation"], 1);
    assert_eq!(gens[3]["generation"], 4);
}
