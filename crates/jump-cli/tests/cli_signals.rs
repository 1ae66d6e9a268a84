//! Graceful stops with the real binary: SIGINT and SIGTERM stop `jump optimize` at the next
//! generation boundary (exit 130 / 143) with the best so far written and marked as interrupted,
//! the lock released and one line telling how to resume; the resumed run ends byte for byte
//! where an uninterrupted one ends. A second signal ends the process at once without losing a
//! finished generation.

pub mod common;

use common::{assert_same_bits, journal_lines, read_json, run_ok, wait_for_lines, Running, TempDir};
use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};

/// `jump optimize human` with 8 generations of 8 (about 0.5 s a generation on one thread),
/// restarts every 3 generations so that the stop and the resume cross restart boundaries.
fn optimize_args(out: &Path, population: &str, generations: &str) -> Vec<String> {
    [
        "optimize",
        "human-calibrated",
        "--generations",
        generations,
        "--population",
        population,
        "--run-generations",
        "3",
        "--threads",
        "1",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

/// The text of `dir/result.json` without the lines of the fields that say how the run was
/// carried out (wall time, sessions).
fn reproducible_text(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("result.json"))
        .expect("reading result.json")
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            !l.starts_with("\"wall_time_s\":") && !l.starts_with("\"sessions\":")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn journal(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("journal.jsonl"))
        .expect("reading journal.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("a whole journal line"))
        .collect()
}

/// Stop a run with `signal` once its journal has a line, check what it left, resume it with
/// the command it printed and compare with an uninterrupted run.
fn stop_and_resume(test: &str, signal: &str, name: &str, code: i32) {
    let t = TempDir::new(test);
    let (cut, full) = (t.join("cut"), t.join("full"));
    let mut r = Running::spawn(t.path(), &optimize_args(&cut, "8", "8"));
    wait_for_lines(&mut r, &cut, 1);
    r.signal(signal);
    let e = r.wait(Duration::from_secs(120));
    assert_eq!(e.code, Some(code), "exit code after SIG{signal}: {}", e.stderr);
    assert!(!e.stderr.contains("panicked"), "{}", e.stderr);

    // The journal holds every finished generation, result.json the best of them.
    let done = journal(&cut);
    let k = done.len();
    assert!((1..8).contains(&k), "stopped after {k} of 8 generations");
    let res = read_json(&cut.join("result.json"));
    assert_eq!(res["interrupted"], true);
    assert_eq!(res["interrupted_by"], name);
    assert_eq!(res["generations"].as_array().unwrap().len(), k);
    assert_same_bits(&res["objective"], &done[k - 1]["best_so_far"], "objective");
    assert_eq!(res["evaluations"], 8 * k);
    for f in ["trajectory.csv", "convergence.svg", "filmstrip.svg"] {
        assert!(cut.join(f).is_file(), "{f} is written");
    }
    let conv = std::fs::read_to_string(cut.join("convergence.svg")).unwrap();
    assert!(
        conv.contains(&format!("interrupted after {k} of 8 generations")),
        "convergence.svg says it was interrupted"
    );
    let film = std::fs::read_to_string(cut.join("filmstrip.svg")).unwrap();
    assert!(film.contains("run interrupted"), "filmstrip.svg says it");
    assert!(!cut.join(".lock").exists(), "the lock is released");

    // One line says how to resume: the program as called, `optimize --resume DIR`.
    let lines: Vec<&str> = e.stderr.lines().filter(|l| l.contains("resume with: ")).collect();
    assert_eq!(lines.len(), 1, "one resume line: {}", e.stderr);
    assert!(
        lines[0].starts_with(&format!("interrupted by {name} after {k} of 8 generations")),
        "{}",
        lines[0]
    );
    let command = lines[0].split("resume with: ").nth(1).unwrap();
    let words: Vec<&str> = command.split(' ').collect();
    assert_eq!(
        words,
        [
            env!("CARGO_BIN_EXE_jump"),
            "optimize",
            "--resume",
            &cut.display().to_string()
        ]
    );
    let resumed = run_ok(t.path(), &words[1..]);
    assert!(!resumed.stderr.contains("resume with"), "{}", resumed.describe());

    // The uninterrupted run.
    run_ok(t.path(), &optimize_args(&full, "8", "8"));
    let (a, b) = (reproducible_text(&cut), reproducible_text(&full));
    assert!(a == b, "result.json differs:\n{a}\n---\n{b}");
    assert!(a.contains("\"interrupted\": false"), "{a}");
    assert_same_bits(
        &Value::Array(journal(&cut)),
        &Value::Array(journal(&full)),
        "journal",
    );
    for f in ["trajectory.csv", "convergence.svg", "filmstrip.svg"] {
        let (x, y) = (
            std::fs::read(cut.join(f)).unwrap(),
            std::fs::read(full.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs after the stop and resume");
    }
    let run_json = read_json(&cut.join("run.json"));
    assert_eq!(run_json["sessions"].as_array().unwrap().len(), 2);
    assert!(!cut.join(".lock").exists());
}

#[test]
fn sigint_stops_at_a_generation_boundary_and_resumes_to_the_uninterrupted_result() {
    stop_and_resume(
        "sigint_stops_at_a_generation_boundary_and_resumes_to_the_uninterrupted_result",
        "INT",
        "SIGINT",
        130,
    );
}

#[test]
fn sigterm_stops_at_a_generation_boundary_and_resumes_to_the_uninterrupted_result() {
    stop_and_resume(
        "sigterm_stops_at_a_generation_boundary_and_resumes_to_the_uninterrupted_result",
        "TERM",
        "SIGTERM",
        143,
    );
}

/// A second signal ends the run at once, inside the generation the first one waited for: no
/// result.json, every journal line whole, and a resume goes on from them.
#[test]
fn a_second_signal_ends_the_run_at_once() {
    let t = TempDir::new("a_second_signal_ends_the_run_at_once");
    let dir = t.join("run");
    // Generations of 24 human rollouts on one thread: over a second each, far longer than the
    // 30 ms between the signals.
    let mut r = Running::spawn(t.path(), &optimize_args(&dir, "24", "3"));
    wait_for_lines(&mut r, &dir, 1);
    r.signal("INT");
    std::thread::sleep(Duration::from_millis(30));
    r.signal("TERM");
    let t0 = Instant::now();
    let e = r.wait(Duration::from_secs(120));
    assert_eq!(e.code, Some(143), "the second signal's exit code: {}", e.stderr);
    assert!(
        t0.elapsed() < Duration::from_secs(1),
        "ended at once, not at the generation boundary ({:?})",
        t0.elapsed()
    );
    assert!(
        !dir.join("result.json").exists(),
        "it did not wait for the boundary"
    );
    let lines = journal(&dir);
    assert_eq!(lines.len(), 1, "the finished generation is in the journal");
    // The process's lock ended with it; a resume takes the folder over and finishes the run.
    let d = dir.display().to_string();
    let resumed = run_ok(t.path(), &["optimize", "--resume", &d, "--quiet"]);
    assert!(resumed.stderr.contains("stale lock"), "{}", resumed.describe());
    let res = read_json(&dir.join("result.json"));
    assert_eq!(res["interrupted"], false);
    assert_eq!(res["generations"].as_array().unwrap().len(), 3);
    assert!(!dir.join(".lock").exists());
}

/// A signal as early as it can be handled (right after run.json is written, at the start of
/// the first generation): the run stops cleanly at the first boundary it reaches. That is
/// usually the end of the first generation; if the signal comes before the first generation
/// starts, nothing is written but run.json's session (no result.json), and the resume line
/// works all the same. Which of the two happened depends on scheduling; both are checked.
#[test]
fn a_signal_at_the_start_stops_cleanly() {
    let t = TempDir::new("a_signal_at_the_start_stops_cleanly");
    let dir = t.join("run");
    let mut r = Running::spawn(t.path(), &optimize_args(&dir, "16", "2"));
    // run.json is written after the handlers are installed.
    let t0 = Instant::now();
    while !dir.join("run.json").exists() {
        assert!(!r.exited(), "`jump {}` ended early", r.line);
        assert!(t0.elapsed() < Duration::from_secs(60), "no run.json");
        std::thread::sleep(Duration::from_millis(1));
    }
    r.signal("INT");
    let e = r.wait(Duration::from_secs(120));
    assert_eq!(e.code, Some(130), "{}", e.stderr);
    assert!(!dir.join(".lock").exists(), "the lock is released");
    let k = journal_lines(&dir);
    assert!(
        k <= 1,
        "stopped at the first boundary it reached, not after {k} generations"
    );
    eprintln!("stopped after {k} generations");
    let sessions = read_json(&dir.join("run.json"))["sessions"].clone();
    assert_eq!(sessions.as_array().unwrap().len(), 1, "{sessions}");
    assert_eq!(sessions[0]["new_generations"], k);
    if k == 0 {
        assert!(!dir.join("result.json").exists(), "no best so far to write");
    } else {
        assert_eq!(read_json(&dir.join("result.json"))["interrupted"], true);
    }
    let line = e
        .stderr
        .lines()
        .find(|l| l.contains("resume with: "))
        .unwrap_or_else(|| panic!("no resume line: {}", e.stderr));
    assert!(
        line.starts_with(&format!("interrupted by SIGINT after {k} of 2 generations")),
        "{line}"
    );
    let d = dir.display().to_string();
    run_ok(t.path(), &["optimize", "--resume", &d, "--quiet"]);
    let res = read_json(&dir.join("result.json"));
    assert_eq!(res["interrupted"], false);
    assert_eq!(res["generations"].as_array().unwrap().len(), 2);
}
