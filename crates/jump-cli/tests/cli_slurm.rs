//! A sweep through a real Slurm (the single node of `tools/slurm/start-single-node.sh`, which
//! `.ci/run` starts): plan a 2 x 2 sweep, submit `sweep.sbatch` with `sbatch --wait`, requeue
//! a task in the middle of its case (Slurm's SIGTERM stops it at a generation boundary, the
//! requeued task resumes it from its journal), let one case fail on purpose (its run.json
//! damaged after planning), merge (which lists it and fails), resubmit that case once repaired,
//! merge again, and compare sweep.csv with the same sweep run in one go on this machine: the
//! same bytes.
//!
//! Without Slurm the test says so loudly and passes; with `JUMP_REQUIRE_SLURM=1` (as in CI) it
//! fails instead.

use crate::common;

use common::{journal_lines, read_json, run, run_ok, TempDir};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Why Slurm cannot be used here, if it cannot.
fn slurm_missing() -> Option<String> {
    match Command::new("sinfo").args(["-h", "-o", "%t"]).output() {
        Err(e) => Some(format!("sinfo cannot be run ({e})")),
        Ok(o) if !o.status.success() => Some(format!(
            "sinfo failed: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Ok(o) => {
            let states = String::from_utf8_lossy(&o.stdout).into_owned();
            let up = states
                .lines()
                .any(|s| ["idle", "mix", "alloc"].iter().any(|u| s.starts_with(u)));
            if !up {
                return Some(format!("no node takes jobs (sinfo: {})", states.trim()));
            }
            match Command::new("sbatch").arg("--version").output() {
                Ok(o) if o.status.success() => None,
                _ => Some("sbatch cannot be run".into()),
            }
        }
    }
}

/// Run a Slurm command, returning its stdout; panics with its stderr if it fails.
fn slurm(cmd: &str, args: &[&str]) -> String {
    let o = Command::new(cmd)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd}: {e}"));
    assert!(
        o.status.success(),
        "`{cmd} {}` failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `sbatch --wait` running; its job is cancelled if the test ends before it did.
struct Submitted {
    child: Child,
    job: String,
}

impl Submitted {
    fn new(cwd: &Path, args: &[&str]) -> Submitted {
        let mut child = Command::new("sbatch")
            .args(["--wait", "--parsable"])
            .args(args)
            .current_dir(cwd)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting sbatch");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .expect("reading the job id");
        // `--parsable` prints `jobid` or `jobid;cluster`.
        let job = line.trim().split(';').next().unwrap_or("").to_string();
        assert!(!job.is_empty(), "sbatch printed no job id");
        Submitted { child, job }
    }

    /// Wait for sbatch to return (every task of the array ended); its exit code.
    fn wait(&mut self, timeout: Duration) -> Option<i32> {
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.child.try_wait().expect("polling sbatch") {
                return s.code();
            }
            assert!(t0.elapsed() < timeout, "job {} did not end", self.job);
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Submitted {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = Command::new("scancel").arg(&self.job).status();
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The sweep: human, two VAS strengths by two activation weights, 5 generations of 6.
fn sweep_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "sweep",
        "human-calibrated",
        "--set",
        "muscles.VAS.max_force=5000,7000",
        "--set",
        "objective.w_activation=0,0.1",
        "--generations",
        "5",
        "--population",
        "6",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.push(out.display().to_string());
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

#[test]
fn a_sweep_through_slurm_gives_the_local_sweep_csv() {
    if let Some(why) = slurm_missing() {
        let required = std::env::var("JUMP_REQUIRE_SLURM").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "JUMP_REQUIRE_SLURM=1 but Slurm is not usable: {why}; start it with \
             tools/slurm/start-single-node.sh"
        );
        // Straight to the process's stderr, past the test harness's capture: seen in every run.
        let _ = writeln!(
            std::io::stderr(),
            "\n!!!!!!!! SKIPPED: the Slurm test did not run: {why}.\n!!!!!!!! Start a \
             single-node Slurm with tools/slurm/start-single-node.sh (as root), or set \
             JUMP_REQUIRE_SLURM=1 to make this a failure.\n"
        );
        return;
    }
    let t = TempDir::new("a_sweep_through_slurm_gives_the_local_sweep_csv");
    let (s, local) = (t.join("slurm"), t.join("local"));
    let sd = s.display().to_string();
    let plan = run_ok(
        t.path(),
        &sweep_args(&s, &["--plan", "--cpus-per-task", "1", "--max-running", "2"]),
    );
    assert!(plan.stdout.contains("sbatch"), "{}", plan.describe());
    // case-004 fails at run time: its run.json is damaged after the plan validated it.
    let run_json = s.join("case-004/run.json");
    let good = std::fs::read(&run_json).unwrap();
    std::fs::write(&run_json, "{\"settings\": null}\n").unwrap();

    let script = s.join("sweep.sbatch").display().to_string();
    let mut job = Submitted::new(t.path(), &[&script]);
    // Requeue task 1 in the middle of its case: Slurm's SIGTERM stops it at a generation
    // boundary; the requeued task resumes it from its journal.
    let case1 = s.join("case-001");
    let t0 = Instant::now();
    while journal_lines(&case1) < 1 {
        assert!(t0.elapsed() < Duration::from_secs(300), "case-001 never started");
        std::thread::sleep(Duration::from_millis(5));
    }
    let task = format!("{}_1", job.job);
    slurm("scontrol", &["requeue", &task]);
    // A requeued job waits about two minutes before it may start again: let it start now.
    let t0 = Instant::now();
    loop {
        let state = slurm("squeue", &["-h", "-j", &task, "-o", "%t %r"]);
        if state.starts_with("PD") && state.contains("BeginTime") {
            slurm("scontrol", &["update", &format!("jobid={task}"), "StartTime=now"]);
            break;
        }
        let done = case1.join("result.json").exists() && state.trim().is_empty();
        assert!(!done, "task 1 ended without being requeued");
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "task 1 was not requeued: {state}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let code = job.wait(Duration::from_secs(600));
    assert_ne!(code, Some(0), "the array had a failing task");

    let log = std::fs::read_to_string(s.join("logs/case-001.out")).unwrap();
    assert!(log.contains("interrupted by SIGTERM after"), "{log}");
    assert!(log.contains("case-001: resuming from its journal"), "{log}");
    let sessions = read_json(&case1.join("run.json"))["sessions"].clone();
    assert_eq!(sessions.as_array().unwrap().len(), 2, "{sessions}");
    assert_eq!(read_json(&case1.join("result.json"))["interrupted"], false);
    assert_eq!(journal_lines(&case1), 5);
    let log4 = std::fs::read_to_string(s.join("logs/case-004.out")).unwrap();
    assert!(
        log4.contains("case-004 failed") && log4.contains("run.json"),
        "{log4}"
    );

    // The merge lists the failed case and fails.
    let m = run(t.path(), &["sweep", "--merge", &sd]);
    assert_eq!(m.code, Some(1), "{}", m.describe());
    assert!(
        m.stderr.contains("(failed: case-004)") && m.stderr.contains("sbatch --array=4 "),
        "{}",
        m.describe()
    );

    // Repaired and resubmitted, the case runs; the merge is complete.
    std::fs::write(&run_json, good).unwrap();
    let mut again = Submitted::new(t.path(), &["--array=4", &script]);
    assert_eq!(
        again.wait(Duration::from_secs(600)),
        Some(0),
        "case-004 resubmitted"
    );
    run_ok(t.path(), &["sweep", "--merge", &sd, "--quiet"]);

    // The same sweep in one go on this machine: the same sweep.csv, byte for byte.
    run_ok(t.path(), &sweep_args(&local, &["--threads", "2", "--quiet"]));
    let (a, b) = (
        std::fs::read(s.join("sweep.csv")).unwrap(),
        std::fs::read(local.join("sweep.csv")).unwrap(),
    );
    assert!(
        a == b,
        "sweep.csv differs:\n{}\n---\n{}",
        String::from_utf8_lossy(&a),
        String::from_utf8_lossy(&b)
    );
}
