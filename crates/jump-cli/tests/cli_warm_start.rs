//! `jump optimize --initial-mean FILE`: a search that starts from a parameters file, a run's
//! result.json or a run folder (a warm start, as tools/experiments/cmj_curriculum.py chains
//! them), checked against the run it starts from.

use crate::common;

use common::{optimize_fish, read_json, run, write_json, TempDir};
use serde_json::{json, Value};

/// The first generation's best objective of a warm start with a tiny step size is the source
/// run's optimum: the search really starts at the source's knots (every sample within 1e-9 of
/// them, so the rollouts are the source's best up to that).
#[test]
fn a_warm_start_from_a_run_folder_begins_at_its_optimum() {
    let t = TempDir::new("a_warm_start_from_a_run_folder_begins_at_its_optimum");
    let source = t.join("source");
    optimize_fish(t.path(), &source, &[]);
    let src = read_json(&source.join("result.json"));
    let best = src["objective"].as_f64().unwrap();
    let default_start = t.join("cold");
    optimize_fish(
        t.path(),
        &default_start,
        &["--generations", "1", "--sigma", "0.000000001"],
    );
    let cold = read_json(&default_start.join("result.json"))["objective"]
        .as_f64()
        .unwrap();
    for (given, name) in [(source.clone(), "dir"), (source.join("result.json"), "result")] {
        let warm = t.join(&format!("warm-{name}"));
        optimize_fish(
            t.path(),
            &warm,
            &[
                "--generations",
                "1",
                "--sigma",
                "0.000000001",
                "--initial-mean",
                &given.display().to_string(),
            ],
        );
        let r = read_json(&warm.join("result.json"));
        let got = r["generations"][0]["best"].as_f64().unwrap();
        assert!(
            (got - best).abs() < 1e-6,
            "{name}: the warm start's first generation scored {got}, the source's optimum {best}"
        );
        let run_json = read_json(&warm.join("run.json"));
        let values = run_json["settings"]["initial_mean"]["knots"]["values"]
            .as_array()
            .unwrap();
        let params = src["best_params"].as_object().unwrap();
        let flat: Vec<f64> = params
            .values()
            .flat_map(|v| v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect();
        assert_eq!(values.len(), flat.len(), "{name}: one value per knot");
    }
    // The source's optimum is far from where the default mean starts (else the test above
    // could not tell a warm start from a cold one).
    assert!(
        cold - best > 1e-3,
        "the default start scores {cold}, the source's optimum {best}"
    );
}

/// A params file of another shape, or a path that is not there, is refused with exit 2,
/// naming the file, the muscle and the fix.
#[test]
fn a_warm_start_of_the_wrong_shape_is_refused_with_the_fix() {
    let t = TempDir::new("a_warm_start_of_the_wrong_shape_is_refused_with_the_fix");
    let fish = common::repo_model("fish");
    let params: serde_json::Map<String, Value> = common::names(&fish, "muscles")
        .into_iter()
        .map(|m| (m, json!([0.3, 0.4, 0.5])))
        .collect();
    let p = t.join("three-knots.json");
    write_json(&p, &Value::Object(params));
    let r = run(
        t.path(),
        &[
            "optimize",
            "fish",
            "--initial-mean",
            &p.display().to_string(),
            "--generations",
            "1",
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("three-knots.json")
            && r.stderr.contains("has 3 values")
            && r.stderr.contains("--knots 3"),
        "{}",
        r.describe()
    );
    let r = run(
        t.path(),
        &[
            "optimize",
            "fish",
            "--initial-mean",
            "no-such-run",
            "--generations",
            "1",
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("no-such-run") && r.stderr.contains("run folder"),
        "{}",
        r.describe()
    );
    // With the file's own number of knots it runs.
    let out = t.join("ok");
    let r = run(
        t.path(),
        &[
            "optimize",
            "fish",
            "--initial-mean",
            &p.display().to_string(),
            "--knots",
            "3",
            "--generations",
            "1",
            "--population",
            "4",
            "--threads",
            "1",
            "--out",
            &out.display().to_string(),
        ],
    );
    assert_eq!(r.code, Some(0), "{}", r.describe());
}
