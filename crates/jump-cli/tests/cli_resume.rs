//! Resuming runs and the determinism contract: a resumed run equals an uninterrupted one, and
//! the thread count never changes a result (all compared bitwise).

use crate::common;

use common::{assert_same_bits, optimize_fish, read_json, run_ok, TempDir};
use serde_json::Value;
use std::path::Path;

/// The fields of `result.json` that must not depend on how the run was carried out.
const REPRODUCIBLE: &[&str] = &[
    "best_params",
    "objective",
    "generations",
    "evaluations",
    "height_m",
    "com_rise_m",
    "takeoff_time_s",
    "onsets_s",
];

fn assert_same_result(a: &Path, b: &Path) {
    let (ra, rb) = (
        read_json(&a.join("result.json")),
        read_json(&b.join("result.json")),
    );
    for f in REPRODUCIBLE {
        assert!(ra.get(*f).is_some(), "result.json has no `{f}`");
        assert_same_bits(&ra[*f], &rb[*f], f);
    }
}

/// Generation and fitness of every journal line.
fn journal(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("journal.jsonl"))
        .expect("reading journal.jsonl")
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).expect("journal line");
            serde_json::json!({"generation": v["generation"], "fitness": v["fitness"]})
        })
        .collect()
}

#[test]
fn resume_with_more_generations_equals_an_uninterrupted_run() {
    let t = TempDir::new("resume_with_more_generations_equals_an_uninterrupted_run");
    let (part, full) = (t.join("part"), t.join("full"));
    optimize_fish(t.path(), &part, &["--generations", "3"]);
    assert_eq!(
        read_json(&part.join("result.json"))["generations"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    let p = part.display().to_string();
    let r = run_ok(
        t.path(),
        &["optimize", "--resume", &p, "--generations", "6", "--json"],
    );
    let start: Value = serde_json::from_str(r.stdout.lines().next().expect("no start event")).unwrap();
    assert_eq!(start["type"], "start");
    assert_eq!(start["replayed"], 3, "three generations come from the journal");
    assert_eq!(start["generations"], 6);
    let last: Value = serde_json::from_str(r.stdout.lines().last().unwrap()).unwrap();
    assert_eq!(last["type"], "finish");

    optimize_fish(t.path(), &full, &["--generations", "6"]);
    assert_same_result(&part, &full);
    assert_eq!(
        read_json(&part.join("result.json"))["generations"]
            .as_array()
            .unwrap()
            .len(),
        6
    );
    assert_same_bits(
        &Value::Array(journal(&part)),
        &Value::Array(journal(&full)),
        "journal",
    );
    let a = std::fs::read(part.join("trajectory.csv")).unwrap();
    let b = std::fs::read(full.join("trajectory.csv")).unwrap();
    assert!(a == b, "trajectory.csv differs after the resume");
    // The run record now asks for the larger budget, so `--resume` again changes nothing.
    let rec = read_json(&part.join("run.json"));
    assert_eq!(rec["settings"]["cmaes"]["max_generations"], 6);
    run_ok(t.path(), &["optimize", "--resume", &p, "--quiet"]);
    assert_same_result(&part, &full);
}

#[test]
fn resume_after_an_interruption_equals_an_uninterrupted_run() {
    let t = TempDir::new("resume_after_an_interruption_equals_an_uninterrupted_run");
    let (cut, full) = (t.join("cut"), t.join("full"));
    optimize_fish(t.path(), &full, &["--generations", "5"]);
    // What a run killed in generation 3 leaves: run.json, 3 journal lines and half a 4th.
    std::fs::create_dir_all(&cut).unwrap();
    std::fs::copy(full.join("run.json"), cut.join("run.json")).unwrap();
    let text = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5);
    let partial = format!("{}\n{}", lines[..3].join("\n"), &lines[3][..lines[3].len() / 2]);
    std::fs::write(cut.join("journal.jsonl"), partial).unwrap();

    let c = cut.display().to_string();
    let r = run_ok(t.path(), &["optimize", "--resume", &c, "--quiet"]);
    assert!(
        r.stderr.contains("journal.jsonl"),
        "the dropped journal line should be reported: {}",
        r.describe()
    );
    assert_same_result(&cut, &full);
    assert_same_bits(
        &Value::Array(journal(&cut)),
        &Value::Array(journal(&full)),
        "journal",
    );
    for f in ["trajectory.csv", "convergence.svg", "filmstrip.svg"] {
        assert!(cut.join(f).is_file(), "{f} not written by the resumed run");
    }
}

#[test]
fn thread_count_does_not_change_the_result() {
    let t = TempDir::new("thread_count_does_not_change_the_result");
    let (one, two) = (t.join("one"), t.join("two"));
    let budget = ["--generations", "3", "--population", "6"];
    optimize_fish(t.path(), &one, &[&budget[..], &["--threads", "1"]].concat());
    optimize_fish(t.path(), &two, &[&budget[..], &["--threads", "2"]].concat());
    let (r1, r2) = (
        read_json(&one.join("result.json")),
        read_json(&two.join("result.json")),
    );
    assert_eq!(r1["threads"], 1);
    assert_eq!(r2["threads"], 2);
    assert_same_result(&one, &two);
    for f in ["trajectory.csv", "trajectory.sto", "viewer.html"] {
        let a = std::fs::read(one.join(f)).unwrap();
        let b = std::fs::read(two.join(f)).unwrap();
        assert!(a == b, "{f} depends on --threads");
    }

    // Resuming with another thread count changes nothing either.
    let (part, full) = (t.join("part"), t.join("full"));
    optimize_fish(
        t.path(),
        &part,
        &["--generations", "2", "--population", "6", "--threads", "2"],
    );
    let p = part.display().to_string();
    run_ok(
        t.path(),
        &[
            "optimize",
            "--resume",
            &p,
            "--generations",
            "4",
            "--threads",
            "1",
            "--quiet",
        ],
    );
    optimize_fish(
        t.path(),
        &full,
        &["--generations", "4", "--population", "6", "--threads", "2"],
    );
    assert_same_result(&part, &full);
}
