//! Numerical failures are results, not errors: a rollout that diverges (absurd forces, a large
//! time step) scores a finite penalty, the optimisation goes on and counts it in
//! `failed_evaluations`, and the command exits 0.

use crate::common;

use common::{read_json, repo_model, run, run_ok, write_json, TempDir};
use serde_json::{json, Value};
use std::path::Path;

/// The objective of a failed rollout (`JumpSettings::failure_penalty`, default 10).
const FAILURE_PENALTY: f64 = 10.0;

/// fish.json with the time step raised to 20 ms and `max_force` of the muscles `which` set to
/// `force`, written to `<dir>/<name>`.
fn absurd_fish(dir: &Path, name: &str, which: &[usize], force: f64) -> String {
    let mut m = repo_model("fish");
    m["timestep"] = json!(0.02);
    for &i in which {
        m["muscles"][i]["max_force"] = json!(force);
    }
    let file = dir.join(name);
    write_json(&file, &m);
    file.display().to_string()
}

fn num(v: &Value, field: &str) -> f64 {
    v[field]
        .as_f64()
        .unwrap_or_else(|| panic!("result.json `{field}` is not a number: {v}"))
}

#[test]
fn diverging_rollouts_are_penalised_and_counted_while_the_optimisation_goes_on() {
    let t = TempDir::new("diverging_rollouts_are_penalised_and_counted");
    // One muscle a billion times too strong: samples that switch it on diverge, the others
    // jump (the initial mean 0, searched unbounded, leaves it off in part of the samples:
    // their knots below 0 clamp its excitation to 0; bounded knots are never all 0).
    let model = absurd_fish(t.path(), "absurd.json", &[0], 1e18);
    let out = t.join("out");
    let r = run_ok(t.path(), &optimize_args(&model, &out, "2", true));
    assert!(!r.stderr.contains("panicked"), "{}", r.describe());
    let res = read_json(&out.join("result.json"));
    let evaluations = res["evaluations"].as_u64().unwrap();
    let failed = res["failed_evaluations"].as_u64().unwrap();
    assert_eq!(evaluations, 24, "every generation evaluated: {res}");
    assert_eq!(res["generations"].as_array().unwrap().len(), 3);
    assert!(failed > 0, "some rollouts must have diverged: {res}");
    assert!(failed < evaluations, "some rollouts must have succeeded: {res}");
    let objective = num(&res, "objective");
    assert!(
        objective.is_finite() && objective < FAILURE_PENALTY,
        "the best is a real jump: {res}"
    );
    // The journal holds the penalty (finite) for the failed samples, in sample order.
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let penalties: usize = journal
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            v["fitness"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|f| f.as_f64() == Some(FAILURE_PENALTY))
                .count()
        })
        .sum();
    assert_eq!(penalties as u64, failed);
    for f in ["trajectory.csv", "filmstrip.svg", "convergence.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // Why they failed: every failed evaluation classified (fewer than 256), the kinds' counts
    // add up, and each kind's first sample is a penalty in the journal.
    let failures = res["failures"].as_array().expect("failures");
    assert_eq!(res["failures_classified"].as_u64(), Some(failed), "{res}");
    let counted: u64 = failures.iter().map(|f| f["count"].as_u64().unwrap()).sum();
    assert_eq!(counted, failed, "{res}");
    let lines: Vec<Value> = journal
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for f in failures {
        let kind = f["kind"].as_str().unwrap();
        assert!(
            [
                "constraint_violated",
                "diverged",
                "solver_failed",
                "stabilization_failed",
                "muscle_tension",
                "body_speed"
            ]
            .contains(&kind),
            "a failure of the physics, not of jump: {f}"
        );
        let (g, i) = (f["generation"].as_u64().unwrap(), f["sample"].as_u64().unwrap());
        assert_eq!(
            lines[g as usize - 1]["fitness"][i as usize - 1],
            FAILURE_PENALTY,
            "{f}"
        );
        assert!(!f["detail"].as_str().unwrap().is_empty() && !f["hint"].as_str().unwrap().is_empty());
    }
    // The summary says it too, a line per kind.
    let plain = run_ok(t.path(), &optimize_args(&model, &t.join("plain"), "1", false));
    for f in failures {
        let line = format!(
            "{} x {}, first in generation",
            f["count"],
            f["kind"].as_str().unwrap()
        );
        assert!(plain.stdout.contains(&line), "`{line}` in: {}", plain.describe());
    }
    // The same classes on one thread.
    let one = read_json(&t.join("plain").join("result.json"));
    assert_eq!(one["failures"], res["failures"]);
    // Each kind's first sample fails the same way again under `jump simulate --params`.
    for (k, f) in failures.iter().enumerate() {
        let p = t.join(&format!("failure{k}.json"));
        write_json(&p, &f["params"]);
        let sim = t.join(&format!("sim{k}"));
        let (ps, so) = (p.display().to_string(), sim.display().to_string());
        run_ok(t.path(), &["simulate", &model, "--params", &ps, "--out", &so]);
        let r = read_json(&sim.join("result.json"));
        assert_eq!(r["failures"][0]["kind"], f["kind"], "{r}");
        assert_eq!(r["failures"][0]["detail"], f["detail"], "{r}");
        assert_eq!(num(&r, "objective"), FAILURE_PENALTY);
        // And straight from the run folder, with the run's own model and settings.
        let kind = f["kind"].as_str().unwrap();
        let from = t.join(&format!("from{k}"));
        let (o, fo) = (out.display().to_string(), from.display().to_string());
        run_ok(
            t.path(),
            &["simulate", "--from", &o, "--failure", kind, "--out", &fo],
        );
        let r2 = read_json(&from.join("result.json"));
        assert_eq!(
            r2["failures"], r["failures"],
            "the same failure, the same message"
        );
    }
    // A kind the run does not list is refused with the kinds it lists; --failure needs --from.
    let (o, no) = (out.display().to_string(), t.join("none").display().to_string());
    let bad = run(
        t.path(),
        &["simulate", "--from", &o, "--failure", "body_speed", "--out", &no],
    );
    assert_eq!(bad.code, Some(2), "{}", bad.describe());
    for f in failures {
        let listed = format!("{} ({})", f["kind"].as_str().unwrap(), f["count"]);
        assert!(bad.stderr.contains(&listed), "`{listed}` in: {}", bad.describe());
    }
    let alone = run(
        t.path(),
        &["simulate", &model, "--params", "p.json", "--failure", "diverged"],
    );
    assert_eq!(alone.code, Some(2), "{}", alone.describe());
    assert!(alone.stderr.contains("--from RUN_DIR"), "{}", alone.describe());
}

/// `jump optimize MODEL` with the arguments of the diverging-rollouts test, into `out`.
fn optimize_args(model: &str, out: &Path, threads: &str, quiet: bool) -> Vec<String> {
    let mut a: Vec<String> = [
        "optimize",
        model,
        "--generations",
        "3",
        "--population",
        "8",
        "--restarts",
        "0",
        "--initial-mean",
        "0",
        "--sigma",
        "0.25",
        "--threads",
        threads,
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.push(out.display().to_string());
    // Unbounded knots around 0 leave a muscle off in part of the samples (bounded ones are
    // never all 0).
    a.push("--unbounded".to_string());
    if quiet {
        a.push("--quiet".to_string());
    }
    a
}

#[test]
fn a_diverging_replay_ends_as_diverged_with_a_finite_penalty() {
    let t = TempDir::new("a_diverging_replay_ends_as_diverged");
    let model = absurd_fish(t.path(), "absurd.json", &[0, 1, 2, 3, 4, 5], 1e20);
    let mut params = serde_json::Map::new();
    for name in common::names(&repo_model("fish"), "muscles") {
        params.insert(name, json!([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]));
    }
    let p = t.join("params.json");
    write_json(&p, &Value::Object(params));
    let out = t.join("out");
    let (ps, o) = (p.display().to_string(), out.display().to_string());
    let r = run_ok(t.path(), &["simulate", &model, "--params", &ps, "--out", &o]);
    assert!(r.stdout.contains("stop diverged"), "{}", r.describe());
    let res = read_json(&out.join("result.json"));
    assert_eq!(res["stop_reason"], "diverged", "{res}");
    assert_eq!(num(&res, "objective"), FAILURE_PENALTY, "{res}");
    assert_eq!(res["failed_evaluations"], 1);
    assert!(num(&res, "height_m").is_finite());
    // The recorded trajectory stops at the failed step and holds no NaN.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(csv.lines().count() >= 2, "at least the initial state");
    for (i, line) in csv.lines().enumerate().skip(1) {
        for cell in line.split(',') {
            if let Ok(x) = cell.parse::<f64>() {
                assert!(x.is_finite(), "trajectory.csv line {}: {cell}", i + 1);
            }
        }
    }
}

/// A run in which every evaluation failed reports no figures (its "best" is a penalty, and the
/// old summary led with a "height" of 281 m) and exits 3 ("nothing succeeded"), with the run
/// folder written and the failures named.
#[test]
fn a_run_in_which_every_evaluation_failed_exits_3_and_prints_no_figures() {
    let t = TempDir::new("a_run_in_which_every_evaluation_failed");
    let n = repo_model("fish")["muscles"].as_array().unwrap().len();
    let all: Vec<usize> = (0..n).collect();
    let model = absurd_fish(t.path(), "absurd.json", &all, 1e18);
    let out = t.join("out");
    let mut args = optimize_args(&model, &out, "2", false);
    let mean = args.iter().position(|a| a == "--initial-mean").unwrap() + 1;
    args[mean] = "0.6".to_string();
    let r = run(t.path(), &args);
    assert_eq!(r.code, Some(3), "{}", r.describe());
    assert!(
        r.stderr.contains("nothing succeeded: all 24 evaluations failed"),
        "{}",
        r.describe()
    );
    assert!(
        r.stderr.contains("diverged"),
        "the failures are named: {}",
        r.describe()
    );
    for figure in ["height", "flight", "CoM rise", "half the time step"] {
        assert!(!r.stdout.contains(figure), "`{figure}` printed: {}", r.describe());
        assert!(!r.stderr.contains(figure), "`{figure}` printed: {}", r.describe());
    }
    let res = read_json(&out.join("result.json"));
    assert_eq!(res["failed_evaluations"], 24, "{res}");
}

#[test]
fn a_run_json_from_before_the_knot_bounds_resumes_unbounded() {
    // A run.json written before the bounds existed has no `settings.cmaes.bounds`; it reads
    // as unbounded, so its journal replays. Made here with --unbounded, the field then removed.
    let t = TempDir::new("a_run_json_from_before_the_knot_bounds");
    let dir = t.join("old");
    common::optimize_fish(t.path(), &dir, &["--generations", "2", "--unbounded"]);
    let mut run_json = read_json(&dir.join("run.json"));
    assert_eq!(run_json["settings"]["cmaes"]["bounds"], Value::Null);
    run_json["settings"]["cmaes"]
        .as_object_mut()
        .unwrap()
        .remove("bounds");
    write_json(&dir.join("run.json"), &run_json);
    let d = dir.display().to_string();
    run_ok(
        t.path(),
        &["optimize", "--resume", &d, "--generations", "3", "--quiet"],
    );
    let res = read_json(&dir.join("result.json"));
    assert_eq!(res["generations"].as_array().unwrap().len(), 3, "{res}");
    // A bounded run records its bounds.
    let new = t.join("new");
    common::optimize_fish(t.path(), &new, &["--generations", "1"]);
    let bounds = &read_json(&new.join("run.json"))["settings"]["cmaes"]["bounds"];
    assert_eq!(bounds, &json!({"lower": -4.0, "upper": 5.0}));
    // Wider bounds, recorded and kept: every knot reported lies in them.
    let wide = t.join("wide");
    common::optimize_fish(t.path(), &wide, &["--generations", "3", "--knot-bounds", "-1,2"]);
    let bounds = &read_json(&wide.join("run.json"))["settings"]["cmaes"]["bounds"];
    assert_eq!(bounds, &json!({"lower": -1.0, "upper": 2.0}));
    let res = read_json(&wide.join("result.json"));
    for knots in res["best_params"].as_object().unwrap().values() {
        for k in knots.as_array().unwrap() {
            assert!((-1.0..=2.0).contains(&k.as_f64().unwrap()), "{res}");
        }
    }
}
