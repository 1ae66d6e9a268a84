//! `--objective distance` through the binary: the standing long jump's figures in result.json,
//! run.json, the terminal, `--json`, trajectory.csv and the titles; the same bits on 1 and 2
//! threads; a resume keeps the run's objective.

use crate::common;

use common::{assert_same_bits, optimize_fish, read_csv, read_json, run, run_ok, TempDir};
use serde_json::Value;

#[test]
fn optimize_fish_for_distance_writes_and_prints_the_distance() {
    let t = TempDir::new("optimize_fish_for_distance");
    let out = t.join("run");
    let o = out.display().to_string();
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
            "6",
            "--threads",
            "2",
            "--out",
            &o,
        ],
    );
    let result = read_json(&out.join("result.json"));
    let d = result["distance_m"]
        .as_f64()
        .expect("result.json has a numeric distance_m");
    let fall_back = result["fall_back_m"].as_f64().expect("fall_back_m");
    assert!(d.is_finite() && fall_back >= 0.0);
    for key in [
        "landing_time_s",
        "landing_projected",
        "takeoff_speed_m_s",
        "takeoff_angle_deg",
    ] {
        assert!(result.get(key).is_some(), "result.json has no `{key}`");
    }
    // The objective is the scored distance with the activation term: D less the fall back,
    // of which nothing ahead of where the heel stood counts after a fall or without a flight
    // (the fish stands on its 0.24 m tail: its rear end starts 0.24 m behind the start line).
    let w = 0.05 * result["activation_cost"].as_f64().unwrap();
    let fell = result["stop_reason"] == "fallen";
    let flew = result["takeoff_com_vy_m_s"].as_f64().is_some_and(|vy| vy > 0.0);
    let scored = result["scored_m"].as_f64().expect("scored_m");
    if fell || !flew {
        assert!(scored <= -0.2 && scored <= d - fall_back, "{result}");
    } else {
        assert_eq!(scored, d - fall_back, "{result}");
    }
    let objective = result["objective"].as_f64().unwrap();
    let penalty = if fell { 1.0 } else { 0.0 };
    assert!((objective - (-scored + w + penalty)).abs() < 1e-12, "{result}");
    // The terminal says it, to the millimetre.
    assert!(
        r.stdout.contains(&format!("distance {d:.3} m")),
        "stdout should give the distance: {}",
        r.describe()
    );
    // run.json records the objective; trajectory.csv the rearmost foot point.
    let manifest = read_json(&out.join("run.json"));
    assert_eq!(manifest["settings"]["jump"]["objective"], "distance");
    let csv = read_csv(&out.join("trajectory.csv"));
    let rear = csv.column("rear_foot_x_m");
    assert_eq!(rear.len(), csv.rows.len());
    if result["stop_reason"] == "landing" {
        // Measured at the last state from the first state's toes: the foot is 0.24 m long.
        let toes = rear[0] + 0.24;
        assert!((rear[rear.len() - 1] - toes - d).abs() < 1e-9, "D {d}");
    }
    let title = std::fs::read_to_string(out.join("filmstrip.svg")).unwrap();
    assert!(
        title.contains(&format!("fish: distance {d:.3} m")),
        "the filmstrip's title"
    );
}

#[test]
fn distance_runs_are_the_same_on_one_and_two_threads_and_json_reports_them() {
    let t = TempDir::new("distance_runs_threads");
    let (a, b) = (t.join("a"), t.join("b"));
    optimize_fish(t.path(), &a, &["--objective", "distance", "--threads", "1"]);
    let bo = b.display().to_string();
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
            "2",
            "--json",
            "--out",
            &bo,
        ],
    );
    let (ra, rb) = (
        read_json(&a.join("result.json")),
        read_json(&b.join("result.json")),
    );
    for f in [
        "objective",
        "distance_m",
        "fall_back_m",
        "best_params",
        "generations",
    ] {
        assert_same_bits(&ra[f], &rb[f], f);
    }
    let events: Vec<Value> = r
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert_eq!(events[0]["type"], "start");
    assert_eq!(events[0]["objective"], "distance");
    let finish = events.last().unwrap();
    assert_eq!(finish["type"], "finish");
    assert_same_bits(
        &finish["distance_m"],
        &rb["distance_m"],
        "the finish event's distance_m",
    );
}

#[test]
fn a_height_run_has_no_distance_figures() {
    let t = TempDir::new("a_height_run_has_no_distance");
    let out = t.join("run");
    optimize_fish(t.path(), &out, &["--objective", "height"]);
    let result = read_json(&out.join("result.json"));
    for key in ["distance_m", "fall_back_m", "landing_time_s", "takeoff_angle_deg"] {
        assert!(
            result.get(key).is_none(),
            "a height run's result.json has `{key}`"
        );
    }
    assert_eq!(
        read_json(&out.join("run.json"))["settings"]["jump"]["objective"],
        "height"
    );
    assert!(!read_csv(&out.join("trajectory.csv"))
        .header
        .iter()
        .any(|c| c == "rear_foot_x_m"));
}

#[test]
fn resume_refuses_another_objective_and_takes_the_same_one() {
    let t = TempDir::new("resume_refuses_another_objective");
    let dir = t.join("run");
    optimize_fish(t.path(), &dir, &["--objective", "distance", "--generations", "1"]);
    let before = std::fs::read(dir.join("run.json")).unwrap();
    let d = dir.display().to_string();
    let r = run(
        t.path(),
        &[
            "optimize",
            "--resume",
            &d,
            "--objective",
            "height",
            "--generations",
            "2",
            "--quiet",
        ],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    for needle in [
        "--objective height",
        "settings.jump.objective",
        "distance",
        "run.json",
    ] {
        assert!(
            r.stderr.contains(needle),
            "the error should name `{needle}`: {}",
            r.describe()
        );
    }
    assert_eq!(
        std::fs::read(dir.join("run.json")).unwrap(),
        before,
        "run.json untouched"
    );
    // The run's own objective may be repeated.
    run_ok(
        t.path(),
        &[
            "optimize",
            "--resume",
            &d,
            "--objective",
            "distance",
            "--generations",
            "2",
            "--quiet",
        ],
    );
    assert_eq!(
        read_json(&dir.join("result.json"))["generations"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
}

#[test]
fn simulate_from_a_distance_run_reproduces_its_distance() {
    let t = TempDir::new("simulate_from_a_distance_run");
    let (dir, sim) = (t.join("run"), t.join("sim"));
    optimize_fish(t.path(), &dir, &["--objective", "distance"]);
    let (d, s) = (dir.display().to_string(), sim.display().to_string());
    let r = run_ok(t.path(), &["simulate", "--from", &d, "--out", &s]);
    let (a, b) = (
        read_json(&dir.join("result.json")),
        read_json(&sim.join("result.json")),
    );
    assert_same_bits(&a["distance_m"], &b["distance_m"], "distance_m");
    let dist = b["distance_m"].as_f64().unwrap();
    assert!(
        r.stdout.contains(&format!("distance {dist:.3} m")),
        "{}",
        r.describe()
    );
    assert_eq!(
        std::fs::read(dir.join("trajectory.csv")).unwrap(),
        std::fs::read(sim.join("trajectory.csv")).unwrap()
    );
}

#[test]
fn a_distance_sweep_has_a_distance_column_and_plot() {
    let t = TempDir::new("a_distance_sweep");
    let out = t.join("sweep");
    let o = out.display().to_string();
    let r = run_ok(
        t.path(),
        &[
            "sweep",
            "fish",
            "--objective",
            "distance",
            "--set",
            "objective.w_activation=0,0.1",
            "--generations",
            "1",
            "--restarts",
            "0",
            "--population",
            "4",
            "--threads",
            "2",
            "--json",
            "--out",
            &o,
        ],
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|c| *c == "distance_m")
        .expect("sweep.csv has a distance_m column");
    assert_eq!(header[col - 1], "height_m");
    let mut longest = f64::NEG_INFINITY;
    for (i, line) in lines.enumerate() {
        let case = out.join(format!("case-{:03}", i + 1));
        let d = read_json(&case.join("result.json"))["distance_m"]
            .as_f64()
            .unwrap();
        let cell: f64 = line.split(',').nth(col).unwrap().parse().unwrap();
        assert_eq!(cell.to_bits(), d.to_bits(), "case {}", i + 1);
        assert_eq!(
            read_json(&case.join("run.json"))["settings"]["jump"]["objective"],
            "distance"
        );
        longest = longest.max(d);
    }
    let plot = std::fs::read_to_string(out.join("sweep_objective_w_activation.svg")).unwrap();
    assert!(plot.contains("distance (m)"), "the plot shows the distance");
    let finish: Value = serde_json::from_str(r.stdout.lines().last().unwrap()).unwrap();
    assert_eq!(finish["longest_distance_m"].as_f64(), Some(longest));
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(index.contains("<th>distance (m)</th>"));
}
