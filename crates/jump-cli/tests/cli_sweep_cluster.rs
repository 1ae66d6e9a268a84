//! Sweeps that outgrow one machine, without Slurm: `--plan` writes the plan, the case folders
//! and the array script and runs nothing; `--run-case` (with `--case K`, `--case env` or
//! `--shard I/N`) runs cases one at a time; `--merge` lists what failed or has not run; a
//! rerun or `--resume` keeps the finished cases and resumes the partial ones; SIGINT / SIGTERM
//! stop a sweep at a generation boundary. Every way of running a sweep gives the same
//! sweep.csv, byte for byte.

use crate::common;

use common::{jump, read_json, run, run_ok, wait_for_lines, Running, TempDir};
use std::path::Path;
use std::time::{Duration, Instant, SystemTime};

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// A 2 x 2 fish sweep (2 generations of 4) into `out`, with `extra` flags.
fn fish_sweep(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = strings(&[
        "sweep",
        "fish",
        "--set",
        "muscles.M1.max_force=300,500",
        "--set",
        "objective.w_activation=0,0.1",
        "--generations",
        "2",
        "--population",
        "4",
        "--out",
    ]);
    a.push(out.display().to_string());
    a.extend(strings(extra));
    a
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The files of a case folder with their bytes and modification times.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>, SystemTime)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let m = e.metadata().unwrap().modified().unwrap();
            (name, read(&e.path()), m)
        })
        .collect();
    files.sort_by(|a, b| a.0.cmp(&b.0));
    files
}

#[test]
fn plan_writes_the_plan_the_case_folders_and_the_array_script_and_runs_nothing() {
    let t = TempDir::new("plan_writes_the_plan_the_case_folders_and_the_array_script");
    let s = t.join("sweep");
    let r = run_ok(
        t.path(),
        &fish_sweep(
            &s,
            &[
                "--plan",
                "--partition",
                "debug",
                "--time-limit",
                "10:00",
                "--cpus-per-task",
                "2",
                "--max-running",
                "3",
            ],
        ),
    );
    assert!(r.stdout.contains("planned 4 cases"), "{}", r.describe());
    assert!(r.stdout.contains("sbatch"), "{}", r.describe());
    let plan = read_json(&s.join("plan.json"));
    let cases = plan["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    assert_eq!(cases[2]["case"], "case-003");
    assert_eq!(cases[2]["values"], serde_json::json!([500, 0]));
    for (k, force, w) in [(1, 300.0, 0.0), (2, 300.0, 0.1), (3, 500.0, 0.0), (4, 500.0, 0.1)] {
        let dir = s.join(format!("case-00{k}"));
        let rj = read_json(&dir.join("run.json"));
        let m1 = rj["model"]["muscles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == "M1")
            .unwrap();
        assert_eq!(m1["max_force"].as_f64(), Some(force), "case-00{k}");
        assert_eq!(rj["settings"]["jump"]["w_activation"].as_f64(), Some(w));
        assert_eq!(rj["settings"]["cmaes"]["max_generations"], 2);
        assert_eq!(rj["settings"]["cmaes"]["threads"], 2, "the task's CPUs");
        assert!(
            !dir.join("journal.jsonl").exists() && !dir.join("result.json").exists(),
            "--plan runs nothing"
        );
    }
    assert!(s.join("logs").is_dir(), "Slurm does not create the log folder");
    let script = std::fs::read_to_string(s.join("sweep.sbatch")).unwrap();
    let abs = s.display().to_string();
    for line in [
        "#!/bin/bash",
        "#SBATCH --array=1-4%3",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=debug",
        "#SBATCH --time=10:00",
        "#SBATCH --requeue",
        &format!("#SBATCH --output={abs}/logs/case-%3a.out"),
        &format!(
            "exec {} sweep --run-case {abs} --case env --threads \"${{SLURM_CPUS_PER_TASK:-2}}\"",
            env!("CARGO_BIN_EXE_jump")
        ),
    ] {
        assert!(
            script.lines().any(|l| l == line),
            "no line `{line}` in:\n{script}"
        );
    }
    assert!(!s.join("sweep.csv").exists());

    // The same sweep planned again is taken as it is; another one is refused.
    run_ok(t.path(), &fish_sweep(&s, &["--plan"]));
    let other = run(t.path(), &fish_sweep(&s, &["--plan", "--seed", "7"]));
    assert_eq!(other.code, Some(2), "{}", other.describe());
    assert!(
        other.stderr.contains("holds another sweep") && other.stderr.contains("--force"),
        "{}",
        other.describe()
    );
    // A bad Slurm flag writes nothing.
    let bad_dir = t.join("bad");
    let bad = run(t.path(), &fish_sweep(&bad_dir, &["--plan", "--time-limit", "1h"]));
    assert_eq!(bad.code, Some(2), "{}", bad.describe());
    assert!(bad.stderr.contains("--time-limit 1h"), "{}", bad.describe());
    assert!(!bad_dir.exists(), "nothing written for rejected input");

    // A folder that is not a sweep, and a damaged plan, are named with what would fix them.
    let none = run(
        t.path(),
        &["sweep", "--merge", &t.join("nothing").display().to_string()],
    );
    assert_eq!(none.code, Some(2), "{}", none.describe());
    assert!(none.stderr.contains("plan.json"), "{}", none.describe());
    let mut plan = read_json(&s.join("plan.json"));
    plan["cases"][1]["values"] = serde_json::json!([300]);
    common::write_json(&s.join("plan.json"), &plan);
    let damaged = run(t.path(), &["sweep", "--merge", &s.display().to_string()]);
    assert_eq!(damaged.code, Some(2), "{}", damaged.describe());
    assert!(
        damaged
            .stderr
            .contains("cases[1] should be case-002 with one value per axis (2)"),
        "{}",
        damaged.describe()
    );
}

#[test]
fn run_case_shard_and_merge_give_the_sweep_csv_of_the_local_sweep() {
    let t = TempDir::new("run_case_shard_and_merge_give_the_sweep_csv_of_the_local_sweep");
    let (s, local) = (t.join("planned"), t.join("local"));
    let sd = s.display().to_string();
    run_ok(t.path(), &fish_sweep(&s, &["--plan", "--quiet"]));

    // Nothing has run: merge lists every case and fails.
    let m = run(t.path(), &["sweep", "--merge", &sd]);
    assert_eq!(m.code, Some(1), "{}", m.describe());
    assert!(
        m.stderr
            .contains("not run: case-001, case-002, case-003, case-004"),
        "{}",
        m.describe()
    );
    assert!(m.stderr.contains("sbatch --array=1,2,3,4"), "{}", m.describe());

    // Cases named three ways, and from the environment of a Slurm or a Kubernetes task.
    run_ok(
        t.path(),
        &["sweep", "--run-case", &sd, "--case", "case-001", "--quiet"],
    );
    let slurm = jump(t.path())
        .args(["sweep", "--run-case", &sd, "--case", "env", "--quiet"])
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    assert!(
        slurm.status.success(),
        "{}",
        String::from_utf8_lossy(&slurm.stderr)
    );
    let k8s = jump(t.path())
        .args(["sweep", "--run-case", &sd, "--case", "env", "--quiet"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env("JOB_COMPLETION_INDEX", "2")
        .output()
        .unwrap();
    assert!(k8s.status.success(), "{}", String::from_utf8_lossy(&k8s.stderr));
    for k in 1..=3 {
        assert!(
            s.join(format!("case-00{k}/result.json")).is_file(),
            "case-00{k} ran"
        );
    }
    assert!(!s.join("case-004/journal.jsonl").exists(), "case-004 did not run");
    // Shard 2 of 2 is cases 2 and 4: case 2 is finished (left as it is), case 4 runs.
    let before = snapshot(&s.join("case-002"));
    let sh = run_ok(t.path(), &["sweep", "--run-case", &sd, "--shard", "2/2"]);
    assert!(
        sh.stderr.contains("case-002 was finished before: nothing to do"),
        "{}",
        sh.describe()
    );
    assert_eq!(
        snapshot(&s.join("case-002")),
        before,
        "a finished case is untouched"
    );
    assert!(s.join("case-004/result.json").is_file());
    let m = run_ok(t.path(), &["sweep", "--merge", &sd, "--quiet"]);
    assert_eq!(m.stdout, format!("{sd}\n"));

    // The same sweep in one go, on two threads.
    run_ok(t.path(), &fish_sweep(&local, &["--threads", "2", "--quiet"]));
    assert!(
        read(&s.join("sweep.csv")) == read(&local.join("sweep.csv")),
        "sweep.csv differs:\n{}\n---\n{}",
        String::from_utf8_lossy(&read(&s.join("sweep.csv"))),
        String::from_utf8_lossy(&read(&local.join("sweep.csv")))
    );
    for svg in [
        "sweep_muscles_M1_max_force.svg",
        "sweep_objective_w_activation.svg",
    ] {
        assert!(read(&s.join(svg)) == read(&local.join(svg)), "{svg} differs");
    }
    let csv = String::from_utf8(read(&s.join("sweep.csv"))).unwrap();
    assert!(!csv.contains("wall"), "no wall times in sweep.csv: {csv}");

    // Wrong cases and settings are refused, naming what would fix them.
    let far = run(t.path(), &["sweep", "--run-case", &sd, "--case", "9"]);
    assert_eq!(far.code, Some(2), "{}", far.describe());
    assert!(far.stderr.contains("from 1 to 4"), "{}", far.describe());
    let none = jump(t.path())
        .args(["sweep", "--run-case", &sd, "--case", "env"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    assert_eq!(none.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&none.stderr).contains("SLURM_ARRAY_TASK_ID"));
    let shard = run(t.path(), &["sweep", "--run-case", &sd, "--shard", "3/2"]);
    assert_eq!(shard.code, Some(2), "{}", shard.describe());
    let seed = run(
        t.path(),
        &["sweep", "--run-case", &sd, "--case", "1", "--seed", "4"],
    );
    assert_eq!(seed.code, Some(2), "{}", seed.describe());
    assert!(
        seed.stderr.contains("--seed cannot be given"),
        "{}",
        seed.describe()
    );
    let which = run(t.path(), &["sweep", "--run-case", &sd]);
    assert_eq!(which.code, Some(2), "{}", which.describe());
    assert!(which.stderr.contains("--case K"), "{}", which.describe());
}

#[test]
fn a_case_that_fails_at_run_time_is_listed_by_merge_and_runs_once_repaired() {
    let t = TempDir::new("a_case_that_fails_at_run_time_is_listed_by_merge");
    let s = t.join("sweep");
    let sd = s.display().to_string();
    run_ok(t.path(), &fish_sweep(&s, &["--plan", "--quiet"]));
    // What the plan validated is damaged before the case runs.
    std::fs::write(s.join("case-002/run.json"), "{\"not\": \"a run\"}\n").unwrap();
    let r = run(t.path(), &["sweep", "--resume", &sd, "--threads", "2"]);
    assert_eq!(r.code, Some(1), "{}", r.describe());
    assert!(
        r.stderr.contains("sweep case-002") && r.stderr.contains("run.json"),
        "{}",
        r.describe()
    );
    assert!(s.join("case-002/failed.json").is_file());
    let m = run(t.path(), &["sweep", "--merge", &sd]);
    assert_eq!(m.code, Some(1), "{}", m.describe());
    assert!(
        m.stderr
            .contains("case-002 (muscles.M1.max_force=300 objective.w_activation=0.1) failed")
            && m.stderr.contains("case-002/run.json")
            && m.stderr.contains("(failed: case-002)")
            && m.stderr.contains("sbatch --array=2 "),
        "{}",
        m.describe()
    );
    let csv = std::fs::read_to_string(s.join("sweep.csv")).unwrap();
    let row = csv.lines().nth(2).unwrap();
    assert!(row.starts_with("2,NaN,") && row.contains(",failed: "), "{row}");
    // Planning the sweep again rewrites the run.json of a case that never started; the case
    // then runs and the merge is complete.
    run_ok(t.path(), &fish_sweep(&s, &["--plan", "--quiet"]));
    run_ok(t.path(), &["sweep", "--run-case", &sd, "--case", "2", "--quiet"]);
    assert!(!s.join("case-002/failed.json").exists());
    run_ok(t.path(), &["sweep", "--merge", &sd, "--quiet"]);
}

/// `jump sweep human` with two cases of 4 generations of 6 (about 0.4 s a generation on one
/// thread), one case at a time.
fn human_sweep(out: &Path, population: &str) -> Vec<String> {
    let mut a = strings(&[
        "sweep",
        "human-calibrated",
        "--set",
        "muscles.VAS.max_force=5000,7000",
        "--generations",
        "4",
        "--population",
        population,
        "--threads",
        "1",
        "--out",
    ]);
    a.push(out.display().to_string());
    a
}

#[test]
fn a_signal_stops_a_sweep_and_a_rerun_resumes_it_to_the_uninterrupted_sweep_csv() {
    let t = TempDir::new("a_signal_stops_a_sweep_and_a_rerun_resumes_it");
    let (cut, full) = (t.join("cut"), t.join("full"));
    let args = human_sweep(&cut, "6");
    let mut r = Running::spawn(t.path(), &args);
    // With one thread the cases run one after the other: stop during the second.
    wait_for_lines(&mut r, &cut.join("case-002"), 1);
    r.signal("INT");
    let e = r.wait(Duration::from_secs(120));
    assert_eq!(e.code, Some(130), "{}", e.stderr);
    assert!(!e.stderr.contains("panicked"), "{}", e.stderr);
    let line = e
        .stderr
        .lines()
        .find(|l| l.contains("resume with: "))
        .unwrap_or_else(|| panic!("no resume line: {}", e.stderr));
    assert!(
        line.starts_with("interrupted by SIGINT with 1 of 2 cases finished"),
        "{line}"
    );
    let command = line.split("resume with: ").nth(1).unwrap();
    assert_eq!(
        command,
        format!("{} sweep --resume {}", env!("CARGO_BIN_EXE_jump"), cut.display())
    );
    assert!(!cut.join(".lock").exists() && !cut.join("case-002/.lock").exists());
    let partial = read_json(&cut.join("case-002/result.json"));
    assert_eq!(partial["interrupted"], true);
    assert_eq!(partial["interrupted_by"], "SIGINT");
    assert!(
        !cut.join("sweep.csv").exists(),
        "no merge of an interrupted sweep"
    );
    let finished = snapshot(&cut.join("case-001"));

    // Rerunning the same command goes on: case-001 untouched, case-002 from its journal.
    let again = run_ok(t.path(), &args);
    assert!(
        again.stderr.contains("holds this sweep already")
            && again
                .stderr
                .contains("sweep case-001 (muscles.VAS.max_force=5000) finished before: kept")
            && again
                .stderr
                .contains("sweep case-002 (muscles.VAS.max_force=7000) done (resumed after"),
        "{}",
        again.describe()
    );
    assert_eq!(snapshot(&cut.join("case-001")), finished, "case-001 untouched");
    assert_eq!(read_json(&cut.join("case-002/result.json"))["interrupted"], false);
    assert_eq!(
        read_json(&cut.join("case-002/run.json"))["sessions"]
            .as_array()
            .unwrap()
            .len(),
        2
    );

    // The uninterrupted sweep, on two threads: the same sweep.csv, byte for byte.
    let mut full_args = human_sweep(&full, "6");
    let threads = full_args.iter().position(|a| a == "--threads").unwrap();
    full_args[threads + 1] = "2".into();
    run_ok(t.path(), &full_args);
    let (a, b) = (read(&cut.join("sweep.csv")), read(&full.join("sweep.csv")));
    assert!(
        a == b,
        "sweep.csv differs:\n{}\n---\n{}",
        String::from_utf8_lossy(&a),
        String::from_utf8_lossy(&b)
    );
    for f in ["result.json", "trajectory.csv", "journal.jsonl"] {
        let strip = |p: &Path| -> String {
            String::from_utf8(read(p))
                .unwrap()
                .lines()
                .filter(|l| !l.contains("\"wall_time_s\"") && !l.contains("\"sessions\""))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(
            strip(&cut.join("case-002").join(f)),
            strip(&full.join("case-002").join(f)),
            "case-002/{f}"
        );
    }
    // --resume of a finished sweep changes no case.
    let all: Vec<_> = ["case-001", "case-002"]
        .iter()
        .map(|c| snapshot(&cut.join(c)))
        .collect();
    run_ok(
        t.path(),
        &["sweep", "--resume", &cut.display().to_string(), "--quiet"],
    );
    for (c, s) in ["case-001", "case-002"].iter().zip(&all) {
        assert_eq!(&snapshot(&cut.join(c)), s, "{c} untouched");
    }
}

#[test]
fn a_second_signal_ends_a_sweep_at_once() {
    let t = TempDir::new("a_second_signal_ends_a_sweep_at_once");
    let s = t.join("sweep");
    // Generations of 24 human rollouts on one thread: over a second each.
    let mut r = Running::spawn(t.path(), &human_sweep(&s, "24"));
    wait_for_lines(&mut r, &s.join("case-001"), 1);
    r.signal("TERM");
    std::thread::sleep(Duration::from_millis(30));
    r.signal("INT");
    let t0 = Instant::now();
    let e = r.wait(Duration::from_secs(120));
    assert_eq!(e.code, Some(130), "the second signal's exit code: {}", e.stderr);
    assert!(
        t0.elapsed() < Duration::from_secs(1),
        "ended at once ({:?})",
        t0.elapsed()
    );
    assert!(!s.join("case-001/result.json").exists(), "it did not wait");
    assert_eq!(common::journal_lines(&s.join("case-001")), 1);
}

/// What a Slurm task gets at its time limit: SIGTERM stops `--run-case` at a generation
/// boundary (exit 143) with the command that goes on, which resumes the case from its journal.
#[test]
fn sigterm_stops_run_case_at_a_generation_boundary_and_the_case_resumes() {
    let t = TempDir::new("sigterm_stops_run_case_at_a_generation_boundary");
    let s = t.join("sweep");
    let mut plan = human_sweep(&s, "6");
    plan.push("--plan".into());
    run_ok(t.path(), &plan);
    let sd = s.display().to_string();
    let mut r = Running::spawn(t.path(), &strings(&["sweep", "--run-case", &sd, "--case", "2"]));
    wait_for_lines(&mut r, &s.join("case-002"), 1);
    // Planning the same sweep again meanwhile leaves the running case alone.
    let before = read(&s.join("case-002/run.json"));
    run_ok(t.path(), &plan);
    assert!(read(&s.join("case-002/run.json")) == before);
    r.signal("TERM");
    let e = r.wait(Duration::from_secs(120));
    assert_eq!(e.code, Some(143), "{}", e.stderr);
    let line = e
        .stderr
        .lines()
        .find(|l| l.contains("resume with: "))
        .unwrap_or_else(|| panic!("no resume line: {}", e.stderr));
    assert!(line.starts_with("interrupted by SIGTERM after "), "{line}");
    assert!(line.contains(" of 4 generations of case-002"), "{line}");
    let command = line.split("resume with: ").nth(1).unwrap();
    assert_eq!(
        command,
        format!("{} sweep --run-case {sd} --case 2", env!("CARGO_BIN_EXE_jump"))
    );
    assert_eq!(read_json(&s.join("case-002/result.json"))["interrupted"], true);
    assert!(!s.join("case-002/.lock").exists());
    let words: Vec<&str> = command.split(' ').skip(1).collect();
    let resumed = run_ok(t.path(), &words);
    assert!(
        resumed.stderr.contains("case-002: resuming from its journal"),
        "{}",
        resumed.describe()
    );
    let result = read_json(&s.join("case-002/result.json"));
    assert_eq!(result["interrupted"], false);
    assert_eq!(result["generations"].as_array().unwrap().len(), 4);
}
