//! `--symmetric` through the binary, on SCONE's two-legged H0914M (imported from its `.osim`):
//! the search holds one knot vector per pair `NAME_r` + `NAME_l`, the pair's muscles get the
//! same activation, result.json's `best_params` hold every muscle's knots and replay with
//! `jump simulate` (with and without `--symmetric`, from the run folder and from a plain file)
//! to the same score bit for bit; a resumed run is the uninterrupted one and the thread count
//! changes nothing; a sweep's cases carry it; a model without a pair is refused with exit 2.

use crate::common;

use common::{assert_same_bits, read_csv, read_json, run, run_ok, write_json, TempDir};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// SCONE's H0914M: 14 muscles, 7 pairs.
fn h0914m() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../jump-osim/tests/fixtures/scone/H0914M_osim4.osim")
}

/// `jump optimize H0914M --symmetric` with a small budget and `extra` flags, into `out`.
fn optimize(cwd: &Path, out: &Path, extra: &[&str]) -> common::Run {
    let model = h0914m().display().to_string();
    let out = out.display().to_string();
    let mut args = vec![
        "optimize",
        &model,
        "--symmetric",
        "--population",
        "6",
        "--out",
        &out,
    ];
    args.extend_from_slice(extra);
    run_ok(cwd, &args)
}

fn objective(dir: &Path) -> Value {
    read_json(&dir.join("result.json"))["objective"].clone()
}

const PAIRS: [&str; 7] = [
    "hamstrings",
    "glut_max",
    "iliopsoas",
    "vasti",
    "gastroc",
    "soleus",
    "tib_ant",
];

#[test]
fn a_symmetric_optimum_searches_one_vector_per_pair_and_replays_to_the_same_score() {
    let t = TempDir::new("cli_symmetric_replay");
    let run_dir = t.join("run");
    let r = optimize(
        t.path(),
        &run_dir,
        &["--generations", "3", "--threads", "2", "--json"],
    );
    let start: Value = serde_json::from_str(r.stdout.lines().next().unwrap()).unwrap();
    assert_eq!(start["type"], "start", "{}", r.describe());
    // 14 muscles x 6 knots = 84 per muscle; 7 pairs share theirs.
    assert_eq!(start["dim"], 7 * 6, "{}", r.describe());
    let result = read_json(&run_dir.join("result.json"));
    let best = result["best_params"].as_object().unwrap();
    assert_eq!(best.len(), 14, "every muscle's knots");
    for p in PAIRS {
        assert_same_bits(&best[&format!("{p}_r")], &best[&format!("{p}_l")], p);
    }
    // The pair's two muscles are activated alike, bit for bit, at every state.
    let csv = read_csv(&run_dir.join("trajectory.csv"));
    for p in PAIRS {
        let (r, l) = (
            csv.column(&format!("act_{p}_r")),
            csv.column(&format!("act_{p}_l")),
        );
        assert!(r.len() > 100 && r.iter().any(|&a| a > 0.01), "{p}");
        for (a, b) in r.iter().zip(&l) {
            assert_eq!(a.to_bits(), b.to_bits(), "{p}");
        }
    }
    let model = h0914m().display().to_string();
    let result_path = run_dir.join("result.json").display().to_string();
    // Its result.json replayed by `jump simulate` (the run's settings, from its run.json).
    let s1 = t.join("s1").display().to_string();
    run_ok(
        t.path(),
        &["simulate", &model, "--params", &result_path, "--out", &s1],
    );
    assert_same_bits(
        &objective(Path::new(&s1)),
        &result["objective"],
        "simulate --params result.json",
    );
    assert_eq!(
        std::fs::read(run_dir.join("trajectory.csv")).unwrap(),
        std::fs::read(Path::new(&s1).join("trajectory.csv")).unwrap()
    );
    // `best_params` as a plain file: the same jump with and without --symmetric.
    let plain = t.join("params.json");
    write_json(&plain, &result["best_params"]);
    let plain = plain.display().to_string();
    for (name, extra) in [("s2", None), ("s3", Some("--symmetric"))] {
        let out = t.join(name).display().to_string();
        let mut args = vec!["simulate", &model, "--params", &plain, "--out", &out];
        args.extend(extra);
        run_ok(t.path(), &args);
        assert_same_bits(&objective(Path::new(&out)), &result["objective"], name);
    }
    // With --symmetric, one muscle of each pair is enough; without it, that is refused.
    let right: serde_json::Map<String, Value> = best
        .iter()
        .filter(|(k, _)| k.ends_with("_r"))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    let right_path = t.join("right.json");
    write_json(&right_path, &Value::Object(right));
    let right_path = right_path.display().to_string();
    let s4 = t.join("s4").display().to_string();
    run_ok(
        t.path(),
        &[
            "simulate",
            &model,
            "--params",
            &right_path,
            "--symmetric",
            "--out",
            &s4,
        ],
    );
    assert_same_bits(&objective(Path::new(&s4)), &result["objective"], "one side given");
    let refused = run(t.path(), &["simulate", &model, "--params", &right_path]);
    assert_eq!(refused.code, Some(2), "{}", refused.describe());
    assert!(
        refused
            .stderr
            .contains("no knot values for muscle \"hamstrings_l\"")
            && refused.stderr.contains("give --symmetric"),
        "{}",
        refused.describe()
    );
    // Two different sets of knots for a pair have no symmetric replay.
    let mut uneven = result["best_params"].clone();
    uneven["vasti_l"][2] = (uneven["vasti_l"][2].as_f64().unwrap() + 0.25).into();
    let uneven_path = t.join("uneven.json");
    write_json(&uneven_path, &uneven);
    let uneven_path = uneven_path.display().to_string();
    let bad = run(
        t.path(),
        &["simulate", &model, "--params", &uneven_path, "--symmetric"],
    );
    assert_eq!(bad.code, Some(2), "{}", bad.describe());
    assert!(
        bad.stderr.contains("\"vasti_l\" has knot 2"),
        "{}",
        bad.describe()
    );
    // `simulate --from` and `jump view` replay the run folder to its own files.
    let s5 = t.join("s5").display().to_string();
    let d = run_dir.display().to_string();
    run_ok(t.path(), &["simulate", "--from", &d, "--out", &s5]);
    assert_same_bits(
        &objective(Path::new(&s5)),
        &result["objective"],
        "simulate --from",
    );
    // A failure of the run, as result.json lists it (every muscle's knots), replays through
    // the run's symmetric search: here one listed with the optimum's knots.
    let mut with_failure = result.clone();
    with_failure["failures"] = serde_json::json!([{
        "kind": "diverged", "count": 1, "generation": 1, "sample": 1, "detail": "listed by the test",
        "hint": "", "params": result["best_params"].clone()
    }]);
    write_json(&run_dir.join("result.json"), &with_failure);
    let s6 = t.join("s6").display().to_string();
    run_ok(
        t.path(),
        &["simulate", "--from", &d, "--failure", "diverged", "--out", &s6],
    );
    assert_same_bits(
        &objective(Path::new(&s6)),
        &result["objective"],
        "simulate --failure",
    );
    write_json(&run_dir.join("result.json"), &result);
    let page = t.join("view.html").display().to_string();
    run_ok(t.path(), &["view", &d, "--out", &page]);
    assert_eq!(
        std::fs::read(&page).unwrap(),
        std::fs::read(run_dir.join("viewer.html")).unwrap(),
        "jump view's page is the run's"
    );
}

#[test]
fn a_resumed_symmetric_run_is_the_uninterrupted_one_on_any_thread_count() {
    let t = TempDir::new("cli_symmetric_resume");
    let (part, full, one) = (t.join("part"), t.join("full"), t.join("one"));
    optimize(
        t.path(),
        &part,
        &["--generations", "2", "--threads", "1", "--quiet"],
    );
    let p = part.display().to_string();
    // --symmetric may be repeated on the resume of a symmetric run.
    run_ok(
        t.path(),
        &[
            "optimize",
            "--resume",
            &p,
            "--generations",
            "4",
            "--threads",
            "2",
            "--symmetric",
            "--quiet",
        ],
    );
    let run_json = read_json(&part.join("run.json"));
    assert_eq!(run_json["settings"]["jump"]["symmetric"], true);
    optimize(
        t.path(),
        &full,
        &["--generations", "4", "--threads", "2", "--quiet"],
    );
    optimize(
        t.path(),
        &one,
        &["--generations", "4", "--threads", "1", "--quiet"],
    );
    for other in [&full, &one] {
        let (a, b) = (
            read_json(&part.join("result.json")),
            read_json(&other.join("result.json")),
        );
        for f in [
            "best_params",
            "objective",
            "generations",
            "height_m",
            "failures",
            "step_check",
        ] {
            assert_same_bits(&a[f], &b[f], f);
        }
        assert_eq!(
            std::fs::read(part.join("journal.jsonl")).unwrap(),
            std::fs::read(other.join("journal.jsonl")).unwrap()
        );
    }
}

#[test]
fn symmetric_is_refused_without_a_pair_or_on_a_resume_and_a_sweeps_cases_carry_it() {
    let t = TempDir::new("cli_symmetric_refused");
    let r = run(
        t.path(),
        &[
            "optimize",
            "human-calibrated",
            "--symmetric",
            "--generations",
            "1",
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr
            .contains("--symmetric: model \"human-calibrated\" has no muscle pair NAME_r + NAME_l")
            && r.stderr.contains("SOL, GAS")
            && r.stderr.contains("drop --symmetric"),
        "{}",
        r.describe()
    );
    assert!(!t.join("runs").exists(), "nothing was written");
    // A sweep's case of a model without a pair is refused before anything is written too.
    let s = run(
        t.path(),
        &["sweep", "fish", "--set", "jump.symmetric=false,true", "--plan"],
    );
    assert_eq!(s.code, Some(2), "{}", s.describe());
    assert!(
        s.stderr.contains("model \"fish\" has no muscle pair"),
        "{}",
        s.describe()
    );
    // A sweep's cases carry it.
    let model = h0914m().display().to_string();
    let plan = t.join("sweep").display().to_string();
    run_ok(
        t.path(),
        &[
            "sweep",
            &model,
            "--symmetric",
            "--set",
            "objective.w_activation=0,0.1",
            "--plan",
            "--out",
            &plan,
        ],
    );
    for case in ["case-001", "case-002"] {
        let run_json = read_json(&t.join("sweep").join(case).join("run.json"));
        assert_eq!(run_json["settings"]["jump"]["symmetric"], true, "{case}");
    }
    // A run made without --symmetric keeps its per-muscle search.
    let plain = t.join("plain");
    common::optimize_fish(t.path(), &plain, &[]);
    let d = plain.display().to_string();
    let resumed = run(
        t.path(),
        &["optimize", "--resume", &d, "--generations", "3", "--symmetric"],
    );
    assert_eq!(resumed.code, Some(2), "{}", resumed.describe());
    assert!(
        resumed.stderr.contains("--symmetric cannot be changed on resume"),
        "{}",
        resumed.describe()
    );
}
