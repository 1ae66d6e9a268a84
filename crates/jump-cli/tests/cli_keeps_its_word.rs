//! Issue 30, on the real binary: meaningless model files are refused with exit 2, and the
//! flags and commands keep their word (simulate with a run's result.json, simulate --from,
//! --restarts 0 and its resume, --quiet --json, --population 2, sweep --set, --time-limit).

use crate::common;

use common::{optimize_fish, read_json, repo_model, run, run_ok, write_json, TempDir};
use serde_json::json;

// Meaningless model files -------------------------------------------------------------------

/// A case of a meaningless model: its name, how it spoils the model, what the error must say.
type Spoiled = (&'static str, fn(&mut serde_json::Value), &'static [&'static str]);

#[test]
fn meaningless_model_files_are_refused_with_exit_2_and_the_likely_mistake() {
    let t = TempDir::new("meaningless_model_files_are_refused_with_exit_2");
    let cases: [Spoiled; 5] = [
        (
            "air",
            |m| m["bodies"][0]["position"] = json!([0.0, 2.03]),
            &["starts in the air", "\"starts_airborne\": true"],
        ),
        (
            "degrees",
            |m| m["joints"][0]["limits"] = json!([-60, 60]),
            &["joints[0] \"tail_joint\".limits[0]", "radians?"],
        ),
        (
            "grams",
            |m| m["bodies"][1]["mass"] = json!(807.8),
            &["bodies[1] \"body\".mass", "masses in grams?"],
        ),
        (
            "millimetres",
            |m| m["muscles"][0]["optimal_length"] = json!(151.7),
            &["muscles[0] \"M1\".optimal_length", "millimetres?"],
        ),
        (
            "sunk",
            |m| {
                m["ground"]["contact_bodies"] = json!(["tail"]);
                m["joints"][1]["limits"] = json!([-3.0, 3.0]);
                m["bodies"][2]["angle"] = json!(-1.5);
            },
            &["bodies[2] \"head\"", "starts below the ground"],
        ),
    ];
    for (name, edit, words) in cases {
        let mut fish = repo_model("fish");
        edit(&mut fish);
        let path = t.join(&format!("{name}.json"));
        write_json(&path, &fish);
        let r = run(t.path(), &["models", path.to_str().unwrap()]);
        assert_eq!(r.code, Some(2), "{name}: {}", r.describe());
        for w in words {
            assert!(r.stderr.contains(w), "{name}: no `{w}`: {}", r.describe());
        }
    }
    // The model may say it starts in the air.
    let mut fish = repo_model("fish");
    fish["bodies"][0]["position"] = json!([0.0, 2.03]);
    fish["starts_airborne"] = json!(true);
    let path = t.join("drop.json");
    write_json(&path, &fish);
    run_ok(t.path(), &["models", path.to_str().unwrap()]);
    // Or the command line: --starts-airborne, recorded in the run's model.
    let air = t.join("air.json").display().to_string();
    let out = t.join("drop-run");
    let mut args = vec![
        "optimize",
        &air,
        "--generations",
        "1",
        "--population",
        "4",
        "--threads",
        "1",
        "--quiet",
        "--out",
    ];
    let o = out.display().to_string();
    args.push(&o);
    let refused = run(t.path(), &args);
    assert_eq!(refused.code, Some(2), "{}", refused.describe());
    args.push("--starts-airborne");
    run_ok(t.path(), &args);
    let run_json = read_json(&out.join("run.json"));
    assert_eq!(run_json["model"]["starts_airborne"], json!(true), "{run_json}");
    let params = out.join("result.json").display().to_string();
    let replay = t.join("drop-replay").display().to_string();
    let sim = ["simulate", &air, "--params", &params, "--out", &replay];
    assert_eq!(run(t.path(), &sim).code, Some(2));
    let mut sim = sim.to_vec();
    sim.push("--starts-airborne");
    run_ok(t.path(), &sim);
}

// simulate ----------------------------------------------------------------------------------

#[test]
fn simulate_with_a_runs_result_json_replays_that_run_and_refuses_another_model() {
    let t = TempDir::new("simulate_with_a_runs_result_json_replays_that_run");
    let run_dir = t.join("run");
    optimize_fish(t.path(), &run_dir, &["--duration", "0.5", "--landings", "2"]);
    let result = read_json(&run_dir.join("result.json"));
    let params = run_dir.join("result.json").display().to_string();
    let out = t.join("replay").display().to_string();
    run_ok(
        t.path(),
        &["simulate", "fish", "--params", &params, "--out", &out],
    );
    let replay = read_json(&t.join("replay/result.json"));
    assert_eq!(
        replay["objective"], result["objective"],
        "the replay is not the run's jump (its duration and landings dropped?)"
    );
    // Another model's result is refused, even with the same muscles.
    let mut other = repo_model("fish");
    other["muscles"][0]["max_force"] = json!(2.0 * other["muscles"][0]["max_force"].as_f64().unwrap());
    let path = t.join("other.json");
    write_json(&path, &other);
    let out2 = t.join("replay2").display().to_string();
    let r = run(
        t.path(),
        &[
            "simulate",
            path.to_str().unwrap(),
            "--params",
            &params,
            "--out",
            &out2,
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("whose model") && r.stderr.contains("--from"),
        "{}",
        r.describe()
    );
    // A setting that would replay another jump is refused.
    let r = run(
        t.path(),
        &[
            "simulate",
            "fish",
            "--params",
            &params,
            "--duration",
            "0.8",
            "--out",
            &out2,
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("--duration") && r.stderr.contains("run's settings"),
        "{}",
        r.describe()
    );
}

#[test]
fn simulate_from_refuses_a_model_a_measure_a_duration_and_landings() {
    let t = TempDir::new("simulate_from_refuses_a_model_a_measure_a_duration");
    let run_dir = t.join("run");
    optimize_fish(t.path(), &run_dir, &[]);
    let d = run_dir.display().to_string();
    for extra in [
        &["human-calibrated"][..],
        &["--measure", "A"][..],
        &["--duration", "0.5"][..],
        &["--landings", "2"][..],
    ] {
        let mut args = vec!["simulate", "--from", &d];
        args.extend(extra);
        let r = run(t.path(), &args);
        assert_eq!(r.code, Some(2), "{}", r.describe());
        assert!(r.stderr.contains("cannot be used with"), "{}", r.describe());
    }
}

// optimize ----------------------------------------------------------------------------------

#[test]
fn restarts_0_says_why_it_stops_and_a_larger_budget_on_resume_is_refused() {
    let t = TempDir::new("restarts_0_says_why_it_stops");
    let run_dir = t.join("run");
    let r = optimize_fish(
        t.path(),
        &run_dir,
        &["--restarts", "0", "--run-generations", "3", "--generations", "8"],
    );
    assert!(
        r.stderr.contains("stopped after 3 of its 8 generations")
            && r.stderr.contains("--restarts 0")
            && r.stderr.contains("--run-generations 3"),
        "{}",
        r.describe()
    );
    let before = std::fs::read(run_dir.join("run.json")).unwrap();
    let d = run_dir.display().to_string();
    let r = run(t.path(), &["optimize", "--resume", &d, "--generations", "20"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(r.stderr.contains("would run nothing"), "{}", r.describe());
    assert_eq!(
        std::fs::read(run_dir.join("run.json")).unwrap(),
        before,
        "the refused resume recorded a new budget"
    );
    // Without --generations, the run is complete.
    let r = run_ok(t.path(), &["optimize", "--resume", &d]);
    assert!(
        r.stdout.contains("nothing to do") && r.stdout.contains("no restart is left"),
        "{}",
        r.describe()
    );
}

#[test]
fn quiet_and_json_together_are_refused_and_a_population_of_2_is_warned_about() {
    let t = TempDir::new("quiet_and_json_together_are_refused");
    let out = t.join("run").display().to_string();
    let r = run(
        t.path(),
        &["optimize", "fish", "--quiet", "--json", "--out", &out],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("'--quiet' cannot be used with '--json'"),
        "{}",
        r.describe()
    );
    let r = optimize_fish(
        t.path(),
        &t.join("small"),
        &["--generations", "1", "--population", "2"],
    );
    assert!(
        r.stderr.contains("warning: --population 2") && r.stderr.contains("at least 4"),
        "{}",
        r.describe()
    );
    let r = optimize_fish(
        t.path(),
        &t.join("four"),
        &["--generations", "1", "--population", "4"],
    );
    assert!(!r.stderr.contains("warning"), "{}", r.describe());
}

// sweep -------------------------------------------------------------------------------------

#[test]
fn sweep_refuses_a_path_set_twice_an_unknown_muscle_and_a_time_limit_within_the_grace() {
    let t = TempDir::new("sweep_refuses_a_path_set_twice");
    let out = t.join("sweep").display().to_string();
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "fish",
            "--generations",
            "1",
            "--population",
            "4",
            "--plan",
            "--out",
            &out,
        ];
        args.extend(extra);
        run(t.path(), &args)
    };
    let r = sweep(&[
        "--set",
        "muscles.M1.max_force=100,200",
        "--set",
        "muscles.M1.max_force=300",
    ]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(r.stderr.contains("set the same path"), "{}", r.describe());
    let r = sweep(&[
        "--set",
        "objective.w_activation=0,0.1",
        "--set",
        "jump.w_activation=0.2",
    ]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(r.stderr.contains("set the same path"), "{}", r.describe());
    let r = sweep(&["--set", "muscles.VAS.max_force=100,200"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("no item named `VAS`") && r.stderr.contains("M1, M2, M3, M4, M5, M6"),
        "{}",
        r.describe()
    );
    let r = sweep(&["--set", "muscles.M1.max_force=100,200", "--time-limit", "1"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(r.stderr.contains("SIGTERM"), "{}", r.describe());
    run_ok(
        t.path(),
        &[
            "sweep",
            "fish",
            "--set",
            "muscles.M1.max_force=100,200",
            "--plan",
            "--out",
            &out,
            "--time-limit",
            "30",
        ],
    );
}

// Names -------------------------------------------------------------------------------------

#[test]
fn help_errors_and_bench_name_every_built_in_model() {
    let t = TempDir::new("help_errors_and_bench_name_every_built_in_model");
    let builtins = ["human", "human-calibrated", "human-full", "ostrich", "fish"];
    let r = run_ok(t.path(), &["optimize", "--help"]);
    let r2 = run_ok(t.path(), &["bench", "--help"]);
    let r3 = run(t.path(), &["models", "no/such/model.json"]);
    assert_eq!(r3.code, Some(2), "{}", r3.describe());
    for name in builtins {
        assert!(
            r.stdout.contains(name),
            "optimize --help leaves out {name}: {}",
            r.describe()
        );
        assert!(
            r2.stdout.contains(name),
            "bench --help leaves out {name}: {}",
            r2.describe()
        );
        assert!(
            r3.stderr.contains(name),
            "the error leaves out {name}: {}",
            r3.describe()
        );
    }
    assert!(r2.stdout.contains("every built-in model"), "{}", r2.describe());
}

#[test]
fn a_resume_of_a_run_with_one_recorded_session_says_1_session() {
    let t = TempDir::new("a_resume_of_a_run_with_one_recorded_session");
    let run_dir = t.join("run");
    optimize_fish(t.path(), &run_dir, &["--generations", "1"]);
    // A run killed before it recorded its session: run.json has none, no result.json.
    let mut manifest = read_json(&run_dir.join("run.json"));
    manifest["sessions"] = json!([]);
    write_json(&run_dir.join("run.json"), &manifest);
    std::fs::remove_file(run_dir.join("result.json")).unwrap();
    let d = run_dir.display().to_string();
    let r = run_ok(t.path(), &["optimize", "--resume", &d, "--threads", "1"]);
    assert!(
        r.stdout.contains("over 1 session\n")
            && r.stdout.contains("(1 generation)")
            && r.stdout.contains("on 1 thread;"),
        "{}",
        r.describe()
    );
}

// Pictures ----------------------------------------------------------------------------------

#[test]
fn the_convergence_plot_marks_the_optimum_reported() {
    let t = TempDir::new("the_convergence_plot_marks_the_optimum_reported");
    let run_dir = t.join("run");
    optimize_fish(t.path(), &run_dir, &[]);
    let svg = std::fs::read_to_string(run_dir.join("convergence.svg")).unwrap();
    assert!(
        svg.contains(">reported optimum<"),
        "no reported optimum in the legend"
    );
    let dot = svg
        .find("<circle")
        .map(|i| &svg[i..i + svg[i..].find('>').unwrap()]);
    assert!(dot.is_some_and(|d| d.contains("#d62728")), "no red dot: {dot:?}");
    let result = read_json(&run_dir.join("result.json"));
    assert!(result["step_check"]["generation"].is_u64(), "{result}");
}

#[test]
fn restarts_count_from_1_like_generations_and_takeoff_names_a_time_or_a_velocity() {
    let t = TempDir::new("restarts_count_from_1_like_generations");
    let run_dir = t.join("run");
    let out = run_dir.display().to_string();
    let r = run_ok(
        t.path(),
        &[
            "optimize",
            "fish",
            "--objective",
            "distance",
            "--generations",
            "2",
            "--population",
            "4",
            "--threads",
            "1",
            "--out",
            &out,
        ],
    );
    let result = read_json(&run_dir.join("result.json"));
    let sc = &result["step_check"];
    assert_eq!(
        sc["restart"], 1,
        "the first CMA-ES run is restart 1, as generation 1: {sc}"
    );
    assert!(
        sc["checked"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["restart"] == 1),
        "{sc}"
    );
    // "takeoff" followed by a number is a velocity (`takeoff 1.01 m/s ...`), never a time.
    for (i, _) in r.stdout.match_indices("takeoff ") {
        let next = &r.stdout[i + "takeoff ".len()..];
        let mut words = next.split_whitespace();
        let first = words.next().unwrap_or("");
        if first.parse::<f64>().is_ok() {
            assert_eq!(
                words.next(),
                Some("m/s"),
                "`takeoff {first}` is not a velocity: {}",
                r.describe()
            );
        } else {
            assert!(
                ["velocity", "at"].contains(&first),
                "a bare `takeoff {first}`: {}",
                r.describe()
            );
        }
    }
}
