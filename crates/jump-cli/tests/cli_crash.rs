//! Crash safety with the real binary: `jump optimize` killed with SIGKILL at several points and
//! resumed ends bitwise where an uninterrupted run ends, and one writer per run folder (a live
//! run's folder is refused, the stale lock of a killed run is not).

use crate::common;

use common::{
    assert_same_bits, journal_lines, jump, read_json, run, run_ok, wait_for_lines_within as wait_for_lines,
    Run, Running, TempDir,
};
use serde_json::Value;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

/// Budget of the runs that get killed: 14 generations of 6 fish rollouts (about 30 ms each on
/// one thread), two restarts so that a resume also crosses a restart boundary.
fn budget() -> Vec<String> {
    [
        "--generations",
        "14",
        "--population",
        "6",
        "--restarts",
        "1",
        "--threads",
        "1",
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

fn fresh_args(out: &Path) -> Vec<String> {
    let mut a = vec!["optimize".to_string(), "fish".into()];
    a.extend(budget());
    a.extend(["--out".into(), out.display().to_string()]);
    a
}

fn resume_args(dir: &Path) -> Vec<String> {
    vec![
        "optimize".into(),
        "--resume".into(),
        dir.display().to_string(),
        "--quiet".into(),
    ]
}

/// `result.json` fields that must not depend on interruptions (timings aside).
const REPRODUCIBLE: &[&str] = &[
    "best_params",
    "objective",
    "generations",
    "evaluations",
    "failed_evaluations",
    "height_m",
    "com_rise_m",
    "takeoff_time_s",
    "stop_reason",
    "onsets_s",
];

fn journal_values(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("journal.jsonl")).unwrap();
    Value::Array(
        text.lines()
            .map(|l| serde_json::from_str::<Value>(l).expect("a whole journal line"))
            .collect(),
    )
}

#[test]
fn killed_runs_resume_to_the_uninterrupted_result() {
    let t = TempDir::new("killed_runs_resume_to_the_uninterrupted_result");
    let (full, cut) = (t.join("full"), t.join("cut"));
    run_ok(t.path(), &fresh_args(&full));

    // Kill the run once its journal has 1 line, kill the resumed run at 3 lines, again at 5
    // and at 9 (after the restart at 7), three more resumes a few ms after they start, then
    // let a last resume finish.
    let timeout = Duration::from_secs(60);
    let mut r = Running::spawn(t.path(), &fresh_args(&cut));
    let mut killed_at = Vec::new();
    for n in [1, 3, 5, 9] {
        wait_for_lines(&mut r, &cut, n, timeout);
        r.kill();
        killed_at.push(journal_lines(&cut));
        assert!(
            !cut.join("result.json").exists(),
            "the run finished before the kill at {n} lines"
        );
        assert!(cut.join(".lock").exists(), "a killed run leaves its lock");
        r = Running::spawn(t.path(), &resume_args(&cut));
    }
    // And resumes killed early, while they start up (lock, run.json, journal repair, replay).
    for ms in [2, 6, 15] {
        std::thread::sleep(Duration::from_millis(ms));
        r.kill();
        r = Running::spawn(t.path(), &resume_args(&cut));
    }
    let t0 = Instant::now();
    loop {
        if let Some(code) = r.exit_status() {
            assert_eq!(code, Some(0), "the last resume failed");
            break;
        }
        assert!(t0.elapsed() < timeout, "the last resume did not finish");
        std::thread::sleep(Duration::from_millis(5));
    }
    drop(r);
    eprintln!("killed with {killed_at:?} journal lines");

    let (a, b) = (
        read_json(&full.join("result.json")),
        read_json(&cut.join("result.json")),
    );
    for f in REPRODUCIBLE {
        assert!(a.get(*f).is_some(), "result.json has no `{f}`");
        assert_same_bits(&a[*f], &b[*f], f);
    }
    assert_eq!(b["generations"].as_array().unwrap().len(), 14);
    assert_same_bits(&journal_values(&full), &journal_values(&cut), "journal");
    for f in ["trajectory.csv", "convergence.svg"] {
        let (x, y) = (
            std::fs::read(full.join(f)).unwrap(),
            std::fs::read(cut.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs after the interruptions");
    }
    assert!(!cut.join(".lock").exists(), "the finished run released its lock");
    // A kill during an atomic write leaves its temporary file; the next run removes it.
    let left: Vec<String> = std::fs::read_dir(&cut)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && !n.starts_with(".lock."))
        .collect();
    assert!(left.is_empty(), "temporary or lock files left behind: {left:?}");
}

fn assert_refused(r: &Run, needles: &[&str]) {
    assert_eq!(r.code, Some(2), "expected exit code 2: {}", r.describe());
    assert_eq!(
        r.stderr.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "one error message: {}",
        r.describe()
    );
    for n in needles {
        assert!(
            r.stderr.contains(n),
            "the message should mention `{n}`: {}",
            r.describe()
        );
    }
    assert!(!r.stderr.contains("panicked"), "{}", r.describe());
}

#[test]
fn a_run_folder_in_use_is_refused_and_a_stale_lock_is_not() {
    let t = TempDir::new("a_run_folder_in_use_is_refused_and_a_stale_lock_is_not");
    let dir = t.join("run");
    let d = dir.display().to_string();
    let mut args = vec!["optimize".to_string(), "fish".into()];
    args.extend(
        [
            "--generations",
            "100000",
            "--population",
            "6",
            "--restarts",
            "0",
            "--threads",
            "1",
            "--quiet",
            "--out",
            &d,
        ]
        .map(String::from),
    );
    let mut long = Running::spawn(t.path(), &args);
    wait_for_lines(&mut long, &dir, 1, Duration::from_secs(60));
    let pid = long.pid().to_string();
    let run_json = std::fs::read(dir.join("run.json")).unwrap();

    // A resume while it runs.
    let r = run(t.path(), &resume_args(&dir));
    assert_refused(&r, &["in use by another jump process", &pid, &d, "wait"]);
    // A fresh run forced into the same folder.
    let r = run(
        t.path(),
        &[
            "optimize",
            "fish",
            "--generations",
            "1",
            "--population",
            "2",
            "--quiet",
            "--force",
            "--out",
            &d,
        ],
    );
    assert_refused(&r, &["in use by another jump process", &pid]);
    assert_eq!(
        std::fs::read(dir.join("run.json")).unwrap(),
        run_json,
        "run.json untouched"
    );
    assert!(long.exit_status().is_none(), "the long run goes on");

    // Killed, it leaves a stale lock that a resume takes over.
    long.kill();
    assert!(dir.join(".lock").exists());
    let n = journal_lines(&dir);
    let g = (n + 2).to_string();
    let r = run_ok(
        t.path(),
        &["optimize", "--resume", &d, "--generations", &g, "--quiet"],
    );
    assert!(
        r.stderr.contains("took over a stale lock") && r.stderr.contains(&pid),
        "the takeover is reported: {}",
        r.describe()
    );
    let res = read_json(&dir.join("result.json"));
    assert_eq!(res["generations"].as_array().unwrap().len(), n + 2);
    assert!(!dir.join(".lock").exists());
}

/// Output pipes closed early (`jump models | head -1`, `jump optimize ... 2>&1 | head -1`) end
/// the printing, not the program: no panic, and the run still writes all its files.
#[test]
fn closed_output_pipes_do_not_crash() {
    let t = TempDir::new("closed_output_pipes_do_not_crash");
    // stdout closed before `jump models` prints.
    let mut c = jump(t.path())
        .arg("models")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stdout.take());
    let o = c.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    // stderr (progress lines, one per generation) closed before the run starts.
    let out = t.join("run");
    let mut args = vec!["optimize", "fish", "--generations", "3", "--population", "4"];
    args.extend(["--threads", "1", "--out"]);
    let o_s = out.display().to_string();
    args.push(&o_s);
    let mut c = jump(t.path())
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stderr.take());
    let status = c.wait().unwrap();
    assert_eq!(status.code(), Some(0), "jump optimize with a closed stderr");
    assert!(out.join("result.json").is_file(), "the run finished");
}

/// Every file `jump` writes goes through `export::write_atomic` (or, for the journal, the
/// fsync'd `JournalWriter`): no other file-creating call in the sources outside the exporters
/// that implement atomic writes and the lock.
#[test]
fn every_output_file_is_written_atomically() {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    assert!(files.len() > 5, "sources not found under {}", src.display());
    let allowed = ["atomic.rs", "run_dir.rs"];
    let forbidden = [
        "fs::write(",
        "File::create",
        "OpenOptions",
        "fs::copy(",
        "fs::rename(",
        "BufWriter::new(File",
    ];
    let mut bad = Vec::new();
    for f in &files {
        if allowed.iter().any(|a| f.ends_with(Path::new("export").join(a))) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("//") {
                continue;
            }
            for pat in forbidden {
                if line.contains(pat) {
                    bad.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "non-atomic writes (use export::write_atomic):\n{}",
        bad.join("\n")
    );
}
