//! `jump optimize MODEL --curriculum`: the model's curriculum of start poses, each search a run
//! folder inside --out, the last one's files in --out itself; the same bits for any thread
//! count and across a resume; the refusals.

use crate::common;

use common::{read_json, run, run_ok, write_json, TempDir};
use serde_json::Value;
use std::path::Path;

/// models/human.json with a tiny curriculum: the first search 16 x 8 (enough to take
/// off), stages of 6 x 3, and a max_loss of 10 cm that rejects the first stage at seed 4 (so
/// the step halving runs too).
fn tiny_model(dir: &Path) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/human.json");
    let mut m = read_json(&root);
    m["curriculum"] = serde_json::json!({
        "pose": "squat", "first_population": 16, "first_generations": 8, "population": 6,
        "generations": 3, "stages": [0.5, 0], "rest": 0.0, "rest_muscles": {"TA": 0.6},
        "max_loss": 0.1, "min_step": 0.2, "max_stages": 8
    });
    let path = dir.join("tiny.json");
    write_json(&path, &m);
    path
}

/// Each stage's folder, objective bits and verdict, from a curriculum.json.
fn objectives(record: &Value) -> Vec<(String, u64, bool)> {
    record["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["dir"].as_str().unwrap().to_string(),
                s["objective"].as_f64().unwrap().to_bits(),
                s["accepted"].as_bool().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_curriculum_runs_its_stages_and_leaves_the_last_in_out() {
    let t = TempDir::new("a_curriculum_runs_its_stages_and_leaves_the_last_in_out");
    let model = tiny_model(t.path());
    let out = t.join("cur");
    let args = |out: &Path, threads: &str| {
        let m = model.display().to_string();
        let o = out.display().to_string();
        [
            "optimize",
            &m,
            "--curriculum",
            "--seed",
            "4",
            "--threads",
            threads,
            "--out",
            &o,
        ]
        .map(String::from)
        .to_vec()
    };
    run_ok(t.path(), &args(&out, "1"));
    let record = read_json(&out.join("curriculum.json"));
    let stages = objectives(&record);
    // The first search, then stage 1 from pose 0.5: it flies more than max_loss below the
    // squat jump and is rejected, so the pose half-way, 0.75, runs next (min_step 0.2 allows
    // that one halving), and the plan goes on from there to the model's own pose.
    let dirs: Vec<&str> = stages.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(
        &dirs[..3],
        ["stage-0-squat", "stage-1-f0.5", "stage-2-f0.75"],
        "{dirs:?}"
    );
    assert!(
        !stages[1].2 && stages[2].2,
        "stage 1 rejected, the half-way pose accepted: {stages:?}"
    );
    assert_eq!(&dirs[3..], ["stage-3-f0.5", "stage-4-f0"], "{dirs:?}");
    for dir in &dirs {
        let result = read_json(&out.join(dir).join("result.json"));
        assert!(result["objective"].is_number(), "{dir} has its result");
    }
    // The first stage starts from the first search's knots delayed onto 9 knots over 1.2 s.
    let mean = read_json(&out.join("stage-0-mean.json"));
    assert_eq!(mean["TA"].as_array().unwrap().len(), 9);
    assert_eq!(
        mean["TA"][0].as_f64(),
        Some(0.6),
        "TA rests at its rest_muscles level"
    );
    assert_eq!(mean["SOL"][1].as_f64(), Some(0.0), "the others at rest");
    let run1 = read_json(&out.join("stage-1-f0.5").join("run.json"));
    let start = run1["model"]["bodies"][1]["angle"].as_f64();
    let squat = record["model"]["poses"]["squat"]["shank"].as_f64().unwrap();
    let own = record["model"]["bodies"][1]["angle"].as_f64().unwrap();
    assert_eq!(
        start,
        Some(own + 0.5 * (squat - own)),
        "stage 1 starts half-way to the squat"
    );
    // OUT replays as its last stage.
    let last = record["result_stage"].as_str().expect("done").to_string();
    assert_eq!(last, *dirs.last().unwrap());
    for name in ["result.json", "run.json", "trajectory.csv"] {
        assert_eq!(
            std::fs::read(out.join(name)).unwrap(),
            std::fs::read(out.join(&last).join(name)).unwrap(),
            "OUT's {name} is the last stage's"
        );
    }
    let replay = t.join("replay").display().to_string();
    run_ok(
        t.path(),
        &["simulate", "--from", &out.display().to_string(), "--out", &replay],
    );
    let again = run_ok(t.path(), &["optimize", "--resume", &out.display().to_string()]);
    assert!(again.stdout.contains("nothing to do"), "{}", again.describe());
    let json = run_ok(
        t.path(),
        &["optimize", "--resume", &out.display().to_string(), "--json"],
    );
    let done: Value = serde_json::from_str(json.stdout.lines().last().unwrap()).unwrap();
    assert_eq!(done["type"], "curriculum_done", "{}", json.stdout);
    assert_eq!(done["result_stage"].as_str(), Some(last.as_str()));
    assert_eq!(done["nothing_to_do"], true);
    // Two threads, with --json: the same bits in every stage, and a curriculum_stage event
    // after each search's own events.
    let out2 = t.join("cur2");
    let mut json_args = args(&out2, "2");
    json_args.push("--json".into());
    let events: Vec<Value> = run_ok(t.path(), &json_args)
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let judged: Vec<&str> = events
        .iter()
        .filter(|e| e["type"] == "curriculum_stage")
        .map(|e| e["dir"].as_str().unwrap())
        .collect();
    assert_eq!(judged, dirs, "one curriculum_stage event per search");
    assert_eq!(events.last().unwrap()["type"], "curriculum_done");
    assert_eq!(
        objectives(&read_json(&out2.join("curriculum.json"))),
        stages,
        "threads changed the bits"
    );
    // A resume after the record lost its last two rows (as after a crash): the last stage's
    // result.json is kept (it ended, its row was not written) and the one before it runs
    // again; the same stages, and the same result in OUT.
    let mut cut = read_json(&out2.join("curriculum.json"));
    let n = stages.len();
    cut["stages"].as_array_mut().unwrap().truncate(n - 2);
    cut["result_stage"] = Value::Null;
    write_json(&out2.join("curriculum.json"), &cut);
    std::fs::remove_file(out2.join(&stages[n - 2].0).join("result.json")).unwrap();
    for f in ["result.json", "run.json"] {
        std::fs::remove_file(out2.join(f)).unwrap();
    }
    let r = run(t.path(), &["simulate", "--from", &out2.display().to_string()]);
    assert!(
        r.stderr
            .contains("a curriculum folder whose last stage has not finished"),
        "{}",
        r.describe()
    );
    run_ok(
        t.path(),
        &[
            "optimize",
            "--resume",
            &out2.display().to_string(),
            "--threads",
            "1",
        ],
    );
    assert_eq!(
        objectives(&read_json(&out2.join("curriculum.json"))),
        stages,
        "a resume changed the bits"
    );
    // (result.json also holds the wall time and thread count: its figures are compared.)
    let (a, b) = (
        read_json(&out2.join("result.json")),
        read_json(&out.join("result.json")),
    );
    assert_eq!(a["objective"], b["objective"], "the resumed curriculum's result");
    assert_eq!(
        a["best_params"], b["best_params"],
        "the resumed curriculum's knots"
    );
}

#[test]
fn a_curriculum_refuses_what_it_sets_and_a_model_without_one() {
    let t = TempDir::new("a_curriculum_refuses_what_it_sets_and_a_model_without_one");
    let model = tiny_model(t.path());
    let m = model.display().to_string();
    let r = run(
        t.path(),
        &["optimize", &m, "--curriculum", "--knots", "5", "--sigma", "0.2"],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr
            .contains("--knots, --sigma are set by the model's curriculum"),
        "{}",
        r.describe()
    );
    let r = run(t.path(), &["optimize", "fish", "--curriculum"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr
            .contains("builtin:fish: --curriculum: the model has no \"curriculum\""),
        "{}",
        r.describe()
    );
    let r = run(
        t.path(),
        &["optimize", &m, "--curriculum", "--objective", "distance"],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr
            .contains("--objective distance: a curriculum judges each stage by its flight height"),
        "{}",
        r.describe()
    );
    // A resume of a curriculum keeps its settings.
    let out = t.join("cur");
    let o = out.display().to_string();
    run_ok(
        t.path(),
        &["optimize", &m, "--curriculum", "--out", &o, "--seed", "4"],
    );
    let r = run(t.path(), &["optimize", "--resume", &o, "--seed", "3"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr
            .contains("a curriculum keeps the settings it started with"),
        "{}",
        r.describe()
    );
    // --force starts afresh: nothing of the earlier curriculum is kept (a stage folder the new
    // plan does not reach is gone; the new record and stages are the new seed's).
    std::fs::create_dir(out.join("stage-9-f0.123")).unwrap();
    std::fs::write(out.join("stage-9-f0.123").join("run.json"), "{}").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // (Seed 3's tiny first search may not take off, which stops the curriculum with exit 2
    // after its first stage: the folder is the new curriculum's either way.)
    let r = run(
        t.path(),
        &[
            "optimize",
            &m,
            "--curriculum",
            "--out",
            &o,
            "--seed",
            "3",
            "--force",
        ],
    );
    assert!(
        r.code == Some(0) || (r.code == Some(2) && r.stderr.contains("the curriculum stopped")),
        "{}",
        r.describe()
    );
    assert!(
        !out.join("stage-9-f0.123").exists(),
        "the old curriculum's folders are removed"
    );
    assert!(
        out.join("notes.txt").exists(),
        "a file that is not a curriculum's is kept"
    );
    let record = read_json(&out.join("curriculum.json"));
    assert_eq!(record["request"]["seed"].as_u64(), Some(3));
    let first = read_json(&out.join("stage-0-squat").join("run.json"));
    assert_eq!(first["settings"]["cmaes"]["seed"].as_u64(), Some(3));
}

#[test]
fn a_model_with_a_curriculum_runs_it_by_default_and_no_curriculum_runs_one_search() {
    let t = TempDir::new("a_model_with_a_curriculum_runs_it_by_default");
    let model = tiny_model(t.path());
    let m = model.display().to_string();
    // No flag: the curriculum, the same stages and bits as with --curriculum.
    let (a, b) = (t.join("default"), t.join("flag"));
    let (ao, bo) = (a.display().to_string(), b.display().to_string());
    // (Seed 5's tiny curriculum stops at its min_step, exit 2, the same way both times.)
    let ra_run = run(
        t.path(),
        &[
            "optimize",
            &m,
            "--seed",
            "5",
            "--threads",
            "2",
            "--out",
            &ao,
            "--quiet",
        ],
    );
    let rb_run = run(
        t.path(),
        &[
            "optimize",
            &m,
            "--curriculum",
            "--seed",
            "5",
            "--out",
            &bo,
            "--quiet",
        ],
    );
    assert_eq!(
        ra_run.code,
        rb_run.code,
        "{}\n{}",
        ra_run.describe(),
        rb_run.describe()
    );
    assert!(
        ra_run.code == Some(0) || ra_run.stderr.contains("the curriculum stopped"),
        "{}",
        ra_run.describe()
    );
    let (ra, rb) = (
        read_json(&a.join("curriculum.json")),
        read_json(&b.join("curriculum.json")),
    );
    assert!(objectives(&ra).len() >= 2, "{ra}");
    assert_eq!(objectives(&ra), objectives(&rb));
    // A single search's flag without --no-curriculum: one search, and a note naming the flag
    // and --no-curriculum.
    let one_search = |name: &str, extra: &[&str]| {
        let d = t.join(name);
        let d_o = d.display().to_string();
        let mut args = vec!["optimize", m.as_str(), "--generations", "1", "--population", "4"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", &d_o]);
        let r = run_ok(t.path(), &args);
        assert!(!d.join("curriculum.json").exists() && d.join("run.json").exists());
        (d, r)
    };
    let (_, r) = one_search("budget", &[]);
    assert!(
        r.stderr.contains("runs its curriculum of start poses by default; --population, --generations given, so this is one search")
            && r.stderr.contains("--no-curriculum"),
        "{}",
        r.describe()
    );
    let (d, r) = one_search("distance", &["--objective", "distance"]);
    assert!(r.stderr.contains("one search"), "{}", r.describe());
    assert_eq!(
        read_json(&d.join("run.json"))["settings"]["jump"]["objective"],
        "distance"
    );
    let d_o = d.display().to_string();
    // With --json no note (the events are stdout's, stderr stays for errors).
    let r = run(
        t.path(),
        &[
            "optimize",
            &m,
            "--out",
            &d_o,
            "--force",
            "--generations",
            "1",
            "--population",
            "4",
            "--json",
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.describe());
    assert!(
        !r.stderr.contains("note:"),
        "--json prints no note: {}",
        r.describe()
    );
    // The built-in human is such a model: `jump optimize human` is its curriculum, and a
    // budget makes it one search.
    let h = t.join("human");
    let h_o = h.display().to_string();
    let r = run_ok(
        t.path(),
        &[
            "optimize",
            "human",
            "--generations",
            "1",
            "--population",
            "4",
            "--out",
            &h_o,
        ],
    );
    assert!(
        r.stderr
            .contains("builtin:human runs its curriculum of start poses by default"),
        "{}",
        r.describe()
    );
    // --no-curriculum: one search from the model's own pose, with the flags given.
    let c = t.join("one");
    let co = c.display().to_string();
    run_ok(
        t.path(),
        &[
            "optimize",
            &m,
            "--no-curriculum",
            "--generations",
            "1",
            "--population",
            "4",
            "--out",
            &co,
            "--quiet",
        ],
    );
    assert!(!c.join("curriculum.json").exists());
    let run_json = read_json(&c.join("run.json"));
    assert_eq!(run_json["settings"]["cmaes"]["max_generations"].as_u64(), Some(1));
    assert_eq!(run_json["settings"]["cmaes"]["population"].as_u64(), Some(4));
    let r = run(t.path(), &["optimize", &m, "--no-curriculum", "--curriculum"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
}
