//! What `jump optimize`, `jump simulate` and `jump models` write: the run folder's files and
//! their contents, JSON Lines progress, run folder naming and the `--force` guard.

use crate::common;

use common::{names, optimize_fish, read_csv, read_json, repo_model, run, run_ok, write_json, TempDir};
use serde_json::Value;
use std::collections::BTreeSet;

const RUN_FILES: &[&str] = &[
    "run.json",
    "journal.jsonl",
    "result.json",
    "trajectory.csv",
    "trajectory.sto",
    "convergence.svg",
    "filmstrip.svg",
    "viewer.html",
];

fn muscles_of(model: &str) -> BTreeSet<String> {
    names(&repo_model(model), "muscles").into_iter().collect()
}

fn num(v: &Value, field: &str) -> f64 {
    v[field]
        .as_f64()
        .unwrap_or_else(|| panic!("`{field}` is not a number: {}", v[field]))
}

fn expected_header(model: &str) -> Vec<String> {
    let m = repo_model(model);
    let mut cols = vec!["time_s".to_string()];
    for b in names(&m, "bodies") {
        cols.extend([format!("{b}_x_m"), format!("{b}_y_m"), format!("{b}_angle_rad")]);
    }
    let muscles = names(&m, "muscles");
    cols.extend(muscles.iter().map(|n| format!("act_{n}")));
    cols.extend(muscles.iter().map(|n| format!("force_{n}_n")));
    cols.extend(["com_x_m", "com_y_m", "measure_y_m"].map(String::from));
    cols.extend(["grf_x_n", "grf_y_n"].map(String::from));
    for j in names(&m, "joints") {
        cols.extend([
            format!("{j}_angle_rad"),
            format!("{j}_velocity_rad_s"),
            format!("{j}_moment_nm"),
        ]);
    }
    for n in &muscles {
        cols.extend([format!("fibre_{n}_m"), format!("fibre_velocity_{n}_m_s")]);
    }
    cols.push("phase".to_string());
    cols
}

#[test]
fn optimize_writes_every_run_file() {
    let t = TempDir::new("optimize_writes_every_run_file");
    let out = t.join("run");
    let r = optimize_fish(t.path(), &out, &[]);
    assert_eq!(
        r.stdout,
        format!("{}\n", out.display()),
        "--quiet prints the run folder alone: {}",
        r.describe()
    );
    for f in RUN_FILES {
        let p = out.join(f);
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{f} is missing or empty");
    }
    for f in ["convergence.svg", "filmstrip.svg"] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.contains("<svg"), "{f} has no <svg> element");
        assert!(svg.trim_end().ends_with("</svg>"), "{f} does not end with </svg>");
    }
    let run_json = read_json(&out.join("run.json"));
    assert!(run_json.get("settings").is_some(), "run.json has no settings");
    assert_eq!(
        run_json["model"]["name"], "fish",
        "run.json holds a copy of the model"
    );
    assert!(!out.join(".lock").exists(), "the run lock was left behind");
}

#[test]
fn result_json_has_every_documented_field() {
    let t = TempDir::new("result_json_has_every_documented_field");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &["--knots", "3", "--seed", "5"]);
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["model"], "fish");
    assert_eq!(r["measure"], "head", "the default measure is the model's first");
    assert_eq!(r["seed"], 5);
    assert_eq!(r["threads"], 1);
    for f in ["objective", "height_m", "com_rise_m", "wall_time_s"] {
        assert!(num(&r, f).is_finite(), "{f}");
    }
    assert!(num(&r, "wall_time_s") >= 0.0);
    assert!(
        r["takeoff_time_s"].is_null() || r["takeoff_time_s"].is_f64(),
        "takeoff_time_s: {}",
        r["takeoff_time_s"]
    );
    let stop = r["stop_reason"].as_str().expect("stop_reason is a string");
    assert!(!stop.is_empty());
    let evaluations = r["evaluations"].as_u64().expect("evaluations");
    assert_eq!(evaluations, 2 * 4, "2 generations of 4");
    assert!(r["failed_evaluations"].as_u64().expect("failed_evaluations") <= evaluations);

    let gens = r["generations"].as_array().expect("generations is an array");
    assert_eq!(gens.len(), 2);
    for (k, g) in gens.iter().enumerate() {
        assert_eq!(g["generation"], k as u64 + 1, "generations are numbered from 1");
        for f in ["best", "mean", "median", "sigma"] {
            assert!(num(g, f).is_finite(), "generations[{k}].{f}");
        }
        assert!(num(g, "sigma") > 0.0);
        assert!(
            num(g, "best") <= num(g, "median"),
            "generations[{k}]: best above the median"
        );
        assert!(
            num(g, "best") <= num(g, "mean"),
            "generations[{k}]: best above the mean"
        );
    }
    let best_of_gens = gens.iter().map(|g| num(g, "best")).fold(f64::INFINITY, f64::min);
    assert_eq!(
        num(&r, "objective").to_bits(),
        best_of_gens.to_bits(),
        "objective is the best generation best"
    );

    let bp = r["best_params"].as_object().expect("best_params is an object");
    let keys: BTreeSet<String> = bp.keys().cloned().collect();
    assert_eq!(keys, muscles_of("fish"), "best_params has every muscle");
    for (m, knots) in bp {
        let knots = knots
            .as_array()
            .unwrap_or_else(|| panic!("best_params.{m} is not a list"));
        assert_eq!(knots.len(), 3, "best_params.{m} has --knots values");
        // The knots are searched in [-4, 5] (the boundary transformation): what is reported
        // lies in the box.
        assert!(
            knots
                .iter()
                .all(|x| x.as_f64().is_some_and(|v| (-4.0..=5.0).contains(&v))),
            "best_params.{m} = {knots:?} outside [-4, 5]"
        );
    }
    let onsets = r["onsets_s"].as_object().expect("onsets_s is an object");
    let keys: BTreeSet<String> = onsets.keys().cloned().collect();
    assert_eq!(keys, muscles_of("fish"), "onsets_s has every muscle");
    assert!(onsets
        .values()
        .all(|v| v.is_null() || v.as_f64().is_some_and(|t| t >= 0.0)));
}

#[test]
fn trajectory_csv_has_every_column_and_one_row_per_state() {
    let t = TempDir::new("trajectory_csv_has_every_column_and_one_row_per_state");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &[]);
    let csv = read_csv(&out.join("trajectory.csv"));
    assert_eq!(csv.header, expected_header("fish"));
    let result = read_json(&out.join("result.json"));
    let n = csv.rows.len();
    assert!(n > 2, "only {n} rows");
    // Row k is the state after k steps: time 0, dt, 2 dt, ...
    assert_eq!(csv.rows[0][0], 0.0, "the first row is the initial state");
    let dt = csv.rows[1][0];
    assert!(dt > 0.0);
    for (k, row) in csv.rows.iter().enumerate() {
        assert!(
            (row[0] - k as f64 * dt).abs() < 1e-9,
            "row {k}: time {} is not {k} steps of {dt}",
            row[0]
        );
    }
    let known = ["stance", "flight", "apex", "descent", "landing", "falling"];
    for (k, p) in csv.phases.iter().enumerate() {
        assert!(known.contains(&p.as_str()), "row {k}: unknown phase `{p}`");
    }
    assert_eq!(csv.phases[0], "stance");
    // Activations lie in [0, 1]; the first row is the resting state.
    let first_act = csv.header.iter().position(|c| c.starts_with("act_")).unwrap();
    let nm = muscles_of("fish").len();
    for row in &csv.rows {
        for a in &row[first_act..first_act + nm] {
            assert!((0.0..=1.0).contains(a), "activation {a}");
        }
    }
    // The takeoff is the first flight row (a scuff's rows read stance); a landing stop is the
    // last row.
    if let Some(takeoff) = result["takeoff_time_s"].as_f64() {
        let k = csv
            .phases
            .iter()
            .position(|p| p == "flight")
            .expect("no flight row");
        assert!(
            (csv.rows[k][0] - takeoff).abs() < 0.5 * dt,
            "takeoff {takeoff} vs row time {}",
            csv.rows[k][0]
        );
    }
    if result["stop_reason"] == "landing" {
        assert_eq!(
            csv.phases[n - 1],
            "landing",
            "a landing stop ends on the landing row"
        );
    }
}

#[test]
fn trajectory_csv_header_for_every_builtin_model() {
    let t = TempDir::new("trajectory_csv_header_for_every_builtin_model");
    for model in ["human-calibrated", "human-full", "ostrich", "fish"] {
        let out = t.join(model);
        let o = out.display().to_string();
        run_ok(
            t.path(),
            &[
                "optimize",
                model,
                "--generations",
                "1",
                "--population",
                "2",
                "--threads",
                "1",
                "--knots",
                "2",
                "--duration",
                "0.3",
                "--quiet",
                "--out",
                &o,
            ],
        );
        let csv = read_csv(&out.join("trajectory.csv"));
        assert_eq!(csv.header, expected_header(model), "{model}");
        assert!(csv.rows.len() > 1, "{model}");
        let r = read_json(&out.join("result.json"));
        let keys: BTreeSet<String> = r["best_params"].as_object().unwrap().keys().cloned().collect();
        assert_eq!(keys, muscles_of(model), "{model}: best_params");
        assert!(r["best_params"]
            .as_object()
            .unwrap()
            .values()
            .all(|v| v.as_array().unwrap().len() == 2));
    }
}

#[test]
fn journal_has_one_line_per_generation() {
    let t = TempDir::new("journal_has_one_line_per_generation");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &["--generations", "3"]);
    let text = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    assert!(text.ends_with('\n'), "the journal's last line is not terminated");
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("journal line `{l}`: {e}")))
        .collect();
    assert_eq!(lines.len(), 3, "one line per generation");
    let result = read_json(&out.join("result.json"));
    let mut evaluations = 0;
    for (k, l) in lines.iter().enumerate() {
        assert_eq!(l["generation"], k as u64, "line {k}");
        let fitness: Vec<f64> = l["fitness"]
            .as_array()
            .expect("fitness list")
            .iter()
            .map(|f| f.as_f64().unwrap())
            .collect();
        assert_eq!(fitness.len(), 4, "one fitness per population member");
        evaluations += fitness.len();
        let best = fitness.iter().copied().fold(f64::INFINITY, f64::min);
        let recorded = result["generations"][k]["best"].as_f64().unwrap();
        assert_eq!(
            best.to_bits(),
            recorded.to_bits(),
            "generation {k}: journal vs result.json best"
        );
    }
    assert_eq!(result["evaluations"], evaluations as u64);
}

#[test]
fn json_flag_emits_json_lines_start_generation_finish() {
    let t = TempDir::new("json_flag_emits_json_lines_start_generation_finish");
    let out = t.join("run");
    let o = out.display().to_string();
    let r = run_ok(
        t.path(),
        &[
            "optimize",
            "fish",
            "--generations",
            "3",
            "--population",
            "4",
            "--threads",
            "1",
            "--json",
            "--out",
            &o,
        ],
    );
    let events: Vec<Value> = r
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("stdout line `{l}` is not JSON: {e}")))
        .collect();
    let types: Vec<&str> = events
        .iter()
        .map(|e| e["type"].as_str().expect("event without type"))
        .collect();
    assert_eq!(
        types,
        ["start", "generation", "generation", "generation", "finish"]
    );
    let start = &events[0];
    assert_eq!(start["model"], "fish");
    assert_eq!(start["measure"], "head");
    assert_eq!(start["seed"], 1);
    assert_eq!(start["population"], 4);
    assert_eq!(start["generations"], 3);
    assert_eq!(start["threads"], 1);
    assert_eq!(start["dim"], 6 * 6, "6 muscles x 6 default knots");
    assert_eq!(start["replayed"], 0);
    assert_eq!(start["out"], o.as_str());
    for (k, g) in events[1..4].iter().enumerate() {
        assert_eq!(g["generation"], k as u64 + 1, "generations are numbered from 1");
        assert_eq!(g["replayed"], false);
        assert_eq!(g["evaluations"], 4 * (k as u64 + 1));
        for f in ["best", "best_so_far", "mean", "median", "sigma", "elapsed_s"] {
            assert!(g[f].is_number(), "generation event without `{f}`: {g}");
        }
    }
    let finish = &events[4];
    let result = read_json(&out.join("result.json"));
    assert_eq!(finish["out"], o.as_str());
    for f in ["objective", "height_m", "com_rise_m"] {
        assert_eq!(
            finish[f].as_f64().unwrap().to_bits(),
            result[f].as_f64().unwrap().to_bits(),
            "finish.{f} vs result.json"
        );
    }
    assert_eq!(finish["evaluations"], 12);
    assert!(finish["wall_time_s"].is_number());
    assert!(finish.get("takeoff_time_s").is_some());
}

#[test]
fn default_run_folder_is_named_and_suffixed() {
    let t = TempDir::new("default_run_folder_is_named_and_suffixed");
    let args = [
        "optimize",
        "fish",
        "--generations",
        "1",
        "--population",
        "2",
        "--threads",
        "1",
        "--knots",
        "2",
    ];
    let first = run_ok(t.path(), &args);
    let second = run_ok(t.path(), &args);
    let a = t.join("runs/fish-head-seed1");
    let b = t.join("runs/fish-head-seed1-2");
    assert!(a.join("result.json").is_file(), "{}", first.describe());
    assert!(b.join("result.json").is_file(), "{}", second.describe());
    assert!(
        first.stdout.contains("run folder: runs/fish-head-seed1\n"),
        "{}",
        first.describe()
    );
    assert!(
        second.stdout.contains("run folder: runs/fish-head-seed1-2\n"),
        "{}",
        second.describe()
    );
    // Without --quiet and with stderr not a terminal, progress is one line per generation.
    assert!(first.stderr.contains("gen 1/1"), "{}", first.describe());
    // The same command gives the same result in both folders.
    let (ra, rb) = (
        read_json(&a.join("result.json")),
        read_json(&b.join("result.json")),
    );
    common::assert_same_bits(&ra["best_params"], &rb["best_params"], "best_params");

    run_ok(
        t.path(),
        &[
            "optimize",
            "fish",
            "--generations",
            "1",
            "--population",
            "2",
            "--threads",
            "1",
            "--knots",
            "2",
            "--quiet",
            "--seed",
            "7",
            "--measure",
            "head_tip",
        ],
    );
    assert!(t.join("runs/fish-head_tip-seed7/result.json").is_file());

    // `jump simulate` names its folder runs/<model>-simulate the same way.
    let params = t.join("params.json");
    write_json(&params, &ra["best_params"]);
    let p = params.display().to_string();
    run_ok(t.path(), &["simulate", "fish", "--params", &p]);
    run_ok(t.path(), &["simulate", "fish", "--params", &p]);
    assert!(t.join("runs/fish-simulate/trajectory.csv").is_file());
    assert!(t.join("runs/fish-simulate-2/trajectory.csv").is_file());
}

#[test]
fn existing_out_folder_is_refused_without_force() {
    let t = TempDir::new("existing_out_folder_is_refused_without_force");
    let out = t.join("run");
    let o = out.display().to_string();
    // An existing empty folder is fine.
    std::fs::create_dir_all(&out).unwrap();
    optimize_fish(t.path(), &out, &[]);
    let before = std::fs::read(out.join("result.json")).unwrap();
    std::fs::write(out.join("notes.txt"), "keep me").unwrap();

    let mut args: Vec<&str> = vec!["optimize", "fish"];
    args.extend(common::TINY);
    args.extend(["--seed", "2", "--out", &o]);
    let r = run(t.path(), &args);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("--force"),
        "the message should mention --force: {}",
        r.describe()
    );
    assert!(
        r.stderr.contains(&o),
        "the message should name the folder: {}",
        r.describe()
    );
    assert!(!r.stderr.contains("panicked"), "{}", r.describe());
    assert_eq!(
        std::fs::read(out.join("result.json")).unwrap(),
        before,
        "a refused run wrote into the folder"
    );

    args.push("--force");
    run_ok(t.path(), &args);
    let result = read_json(&out.join("result.json"));
    assert_eq!(result["seed"], 2, "--force reuses the folder");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "keep me");
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 2, "--force starts a fresh journal");
}

#[test]
fn models_lists_builtin_models_with_their_muscles() {
    let t = TempDir::new("models_lists_builtin_models_with_their_muscles");
    let r = run_ok(t.path(), &["models"]);
    // One paragraph per model: the name unindented, details indented.
    let mut paragraphs: Vec<(String, String)> = Vec::new();
    for line in r.stdout.lines() {
        if !line.starts_with(char::is_whitespace) && !line.is_empty() {
            paragraphs.push((line.trim().to_string(), String::new()));
        } else if let Some(p) = paragraphs.last_mut() {
            p.1.push_str(line);
            p.1.push('\n');
        }
    }
    let listed: Vec<&str> = paragraphs.iter().map(|p| p.0.as_str()).collect();
    assert_eq!(
        listed,
        ["human", "human-calibrated", "human-full", "ostrich", "fish"],
        "{}",
        r.describe()
    );
    for (model, body) in &paragraphs {
        let muscle_line = body
            .lines()
            .find(|l| l.trim_start().starts_with("muscles:"))
            .unwrap_or_else(|| panic!("{model}: no muscles line"));
        let words: BTreeSet<&str> = muscle_line
            .split(|c: char| c == ',' || c == ':' || c == '(' || c == ')' || c.is_whitespace())
            .filter(|w| !w.is_empty())
            .collect();
        for m in muscles_of(model) {
            assert!(
                words.contains(m.as_str()),
                "{model}: muscle {m} not listed in `{muscle_line}`"
            );
        }
        // The built-in models are small: the range-space solve.
        assert!(
            body.contains("coordinates (range-space KKT solve)"),
            "{model}: {body}"
        );
    }
    // A 16-segment fish (78 coordinates) gets the sparse factorisation.
    let big = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../strand-sim/tests/fixtures/fish_16s.json"
    );
    let r = run_ok(t.path(), &["models", big]);
    assert!(
        r.stdout.contains("78 coordinates (sparse KKT factorisation)"),
        "{}",
        r.describe()
    );
}

#[test]
fn simulate_from_run_reproduces_trajectory_byte_for_byte() {
    let t = TempDir::new("simulate_from_run_reproduces_trajectory_byte_for_byte");
    let run_dir = t.join("run");
    // Non-default settings, which `--from` must take from run.json.
    optimize_fish(
        t.path(),
        &run_dir,
        &["--knots", "3", "--duration", "0.3", "--measure", "head_tip"],
    );
    let out = t.join("replay");
    let (rd, o) = (run_dir.display().to_string(), out.display().to_string());
    run_ok(t.path(), &["simulate", "--from", &rd, "--out", &o]);
    let original = std::fs::read(run_dir.join("trajectory.csv")).unwrap();
    let replay = std::fs::read(out.join("trajectory.csv")).unwrap();
    assert!(
        original == replay,
        "simulate --from did not reproduce trajectory.csv"
    );
    assert!(out.join("filmstrip.svg").is_file());
    let (a, b) = (
        read_json(&run_dir.join("result.json")),
        read_json(&out.join("result.json")),
    );
    for f in [
        "objective",
        "height_m",
        "com_rise_m",
        "best_params",
        "onsets_s",
        "stop_reason",
        "measure",
    ] {
        common::assert_same_bits(&a[f], &b[f], f);
    }
}

#[test]
fn simulate_params_file_takes_best_params() {
    let t = TempDir::new("simulate_params_file_takes_best_params");
    let run_dir = t.join("run");
    optimize_fish(t.path(), &run_dir, &[]);
    let result = read_json(&run_dir.join("result.json"));
    let params = t.join("params.json");
    write_json(&params, &result["best_params"]);
    let (p, o) = (params.display().to_string(), t.join("sim").display().to_string());
    let r = run_ok(t.path(), &["simulate", "fish", "--params", &p, "--out", &o]);
    assert!(r.stdout.contains(" H "), "{}", r.describe());
    let sim = read_json(&t.join("sim/result.json"));
    common::assert_same_bits(&sim["objective"], &result["objective"], "objective");
    common::assert_same_bits(&sim["best_params"], &result["best_params"], "best_params");
    assert_eq!(sim["evaluations"], 1);
    let a = std::fs::read(run_dir.join("trajectory.csv")).unwrap();
    let b = std::fs::read(t.join("sim/trajectory.csv")).unwrap();
    assert!(a == b, "the same parameters gave another trajectory");

    // With non-default settings, the same flags reproduce the run.
    let run2 = t.join("run2");
    optimize_fish(
        t.path(),
        &run2,
        &["--knots", "2", "--duration", "0.3", "--measure", "head_tip"],
    );
    let result2 = read_json(&run2.join("result.json"));
    write_json(&params, &result2["best_params"]);
    let o2 = t.join("sim2").display().to_string();
    run_ok(
        t.path(),
        &[
            "simulate",
            "fish",
            "--params",
            &p,
            "--duration",
            "0.3",
            "--measure",
            "head_tip",
            "--out",
            &o2,
        ],
    );
    let sim2 = read_json(&t.join("sim2/result.json"));
    assert_eq!(sim2["measure"], "head_tip");
    common::assert_same_bits(&sim2["objective"], &result2["objective"], "objective");
    let a = std::fs::read(run2.join("trajectory.csv")).unwrap();
    let b = std::fs::read(t.join("sim2/trajectory.csv")).unwrap();
    assert!(a == b, "the same parameters and settings gave another trajectory");
}

#[test]
fn sweep_reuses_its_folder_with_force() {
    let t = TempDir::new("sweep_reuses_its_folder_with_force");
    let out = t.join("sweep");
    let o = out.display().to_string();
    let args = [
        "sweep",
        "fish",
        "--set",
        "muscles.M1.max_force=300,500",
        "--generations",
        "1",
        "--restarts",
        "0",
        "--population",
        "2",
        "--threads",
        "2",
        "--quiet",
        "--force",
        "--out",
        &o,
    ];
    run_ok(t.path(), &args);
    // Again into the same folder: every case starts a fresh journal instead of failing.
    let r = run_ok(t.path(), &args);
    assert_eq!(
        r.stdout,
        format!("{o}\n"),
        "--quiet prints the sweep folder alone"
    );
    assert!(
        !r.stderr.contains("case-0"),
        "--quiet printed per-case progress: {}",
        r.describe()
    );
    for case in ["case-001", "case-002"] {
        let journal = std::fs::read_to_string(out.join(case).join("journal.jsonl")).unwrap();
        assert_eq!(
            journal.lines().count(),
            1,
            "{case}: one generation, journal started afresh"
        );
    }
    assert!(!out.join(".lock").exists(), "the sweep released its lock");
}

#[test]
fn bench_json_reports_consistent_figures() {
    let tmp = TempDir::new("bench_json");
    let out = run_ok(
        tmp.path(),
        &["bench", "fish", "--rollouts", "3", "--generations", "2", "--json"],
    );
    let rows: Value = serde_json::from_str(&out.stdout).expect("bench --json is one JSON array");
    let rows = rows.as_array().expect("an array of rows");
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r["model"], "fish");
    let (steps_per_s, us) = (num(r, "steps_per_s"), num(r, "us_per_step"));
    assert!(steps_per_s > 0.0 && us > 0.0);
    // The default fish rollout lasts between the first apex and t_max = 1.5 s at h = 0.5 ms.
    let steps = num(r, "steps_per_rollout");
    assert!((100.0..=3001.0).contains(&steps), "steps/rollout {steps}");
    // rollouts/s and steps/s on one thread describe the same timing.
    let implied = num(r, "rollouts_per_s_1") * steps;
    assert!(
        (implied / steps_per_s - 1.0).abs() < 1e-9,
        "{implied} vs {steps_per_s}"
    );
    let speedup = num(r, "speedup");
    let ratio = num(r, "rollouts_per_s_all") / num(r, "rollouts_per_s_1");
    assert!((speedup / ratio - 1.0).abs() < 1e-9);
    let f = num(r, "fallback_fraction");
    assert!((0.0..=1.0).contains(&f));
    for key in ["idle_fraction", "ideal_idle_fraction"] {
        let idle = num(r, key);
        assert!((0.0..1.0).contains(&idle), "{key} {idle}");
    }
    assert_eq!(r["schedule"], "balanced");
}

#[test]
fn bench_on_cmaes_samples_with_the_rayon_schedule() {
    let tmp = TempDir::new("bench_cmaes");
    let out = run_ok(
        tmp.path(),
        &[
            "bench",
            "fish",
            "--rollouts",
            "4",
            "--generations",
            "2",
            "--threads",
            "2",
            "--samples",
            "cmaes",
            "--schedule",
            "rayon",
            "--json",
        ],
    );
    let rows: Value = serde_json::from_str(&out.stdout).expect("bench --json is one JSON array");
    let r = &rows.as_array().expect("an array of rows")[0];
    assert_eq!(r["threads"], 2);
    assert_eq!(r["schedule"], "rayon");
    // Two threads, four rollouts of at least one step: the ideal schedule idles less than half.
    let ideal = num(r, "ideal_idle_fraction");
    assert!((0.0..0.5).contains(&ideal), "ideal idle {ideal}");
}

/// A jump's summary leads with the flight height, the takeoff velocity and the CoM's rise
/// (result.json `took_off`, `flight_height_m`), and says plainly when there was no takeoff;
/// trajectory.csv carries the ground reaction force, joint angles, velocities and muscle
/// moments, and fibre lengths and velocities, and they obey the physics: no ground force in
/// the air, and the vertical impulse of the ground less gravity's is the takeoff momentum.
#[test]
fn a_jump_leads_with_its_flight_and_the_trajectory_has_the_kinetics() {
    let t = TempDir::new("a_jump_leads_with_its_flight");
    let fixture = format!(
        "{}/../jump-opt/tests/fixtures/human_robust_optimum.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = t.join("jump");
    let o = out.display().to_string();
    let r = run_ok(
        t.path(),
        &["simulate", "human-calibrated", "--params", &fixture, "--out", &o],
    );
    let res = read_json(&out.join("result.json"));
    assert_eq!(res["took_off"], true, "{res}");
    let (flight, vy) = (num(&res, "flight_height_m"), num(&res, "takeoff_com_vy_m_s"));
    assert!((flight - vy * vy / (2.0 * 9.81)).abs() < 0.01 * flight, "{res}");
    let last = r.stdout.lines().last().unwrap_or_default();
    assert!(
        last.starts_with(&format!("flight {flight:.3} m, takeoff {vy:.2} m/s")),
        "{}",
        r.describe()
    );
    let csv = read_csv(&out.join("trajectory.csv"));
    let model = repo_model("human-calibrated");
    let mass: f64 = ["bodies", "muscles"]
        .iter()
        .flat_map(|l| model[l].as_array().unwrap())
        .map(|x| x["mass"].as_f64().unwrap_or(0.0))
        .sum();
    let (time, grf) = (csv.column("time_s"), csv.column("grf_y_n"));
    let h = time[1] - time[0];
    let takeoff = num(&res, "takeoff_time_s");
    let mut impulse = 0.0;
    for (k, p) in csv.phases.iter().enumerate().skip(1) {
        if ["flight", "apex", "descent"].contains(&p.as_str()) {
            assert!(grf[k].abs() < 1e-6, "row {k} in the air: GRF {} N", grf[k]);
        }
        if time[k] < takeoff - 0.5 * h {
            impulse += (grf[k] - mass * 9.81) * h;
        }
    }
    // The model starts at rest: the ground's impulse less gravity's is the momentum at takeoff
    // (its CoM velocity there is the step's mean, hence the tolerance).
    assert!(
        (impulse - mass * vy).abs() < 0.03 * mass * vy,
        "impulse {impulse} N s, takeoff momentum {} N s",
        mass * vy
    );
    let (ankle, foot, shank) = (
        csv.column("ankle_angle_rad"),
        csv.column("foot_angle_rad"),
        csv.column("shank_angle_rad"),
    );
    for k in 0..ankle.len() {
        assert!((ankle[k] - (shank[k] - foot[k])).abs() < 1e-12, "row {k}");
    }
    let knee = csv.column("knee_moment_nm");
    assert!(knee.iter().any(|m| m.abs() > 50.0), "the knee's muscles pull");
    let vas = csv.column("fibre_VAS_m");
    assert!(vas.iter().all(|l| *l > 0.0 && *l < 0.5), "VAS fibre length in m");
    // No takeoff: said plainly.
    let params = t.join("zero.json");
    let zero: serde_json::Map<String, Value> = names(&model, "muscles")
        .into_iter()
        .map(|m| (m, serde_json::json!(vec![0.0; 6])))
        .collect();
    write_json(&params, &serde_json::json!({ "best_params": zero }));
    let out = t.join("still");
    let r = run_ok(
        t.path(),
        &[
            "simulate",
            "human-calibrated",
            "--params",
            &params.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
    );
    assert!(r.stdout.contains("no takeoff"), "{}", r.describe());
    assert_eq!(read_json(&out.join("result.json"))["took_off"], false);
}
