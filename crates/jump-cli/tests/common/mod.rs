//! Shared helpers of the `jump` integration tests: a temporary folder per test, running the
//! binary, reading JSON and trajectory.csv, and bitwise comparison of JSON numbers.
//!
//! Each test binary (`integration.rs`, `cli_signals.rs`) declares it `pub mod common;`, so the
//! helpers one binary does not call are exported items rather than dead code; the test files
//! of `integration` reach it with `use crate::common;`.

use serde_json::Value;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Budget flags of a tiny fish optimisation (2 generations of 4, one thread, no progress).
pub const TINY: &[&str] = &[
    "--generations",
    "2",
    "--population",
    "4",
    "--threads",
    "1",
    "--quiet",
];

/// A folder under the system temp folder, unique per test and process, removed on drop unless
/// the test is failing (the workspace's shared fixture).
pub use jump_tests::TempDir;

/// A `jump` command running in `cwd`, with a backtrace requested so that a panic would show it.
pub fn jump(cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_jump"));
    c.current_dir(cwd)
        .env("RUST_BACKTRACE", "1")
        .env_remove("RUST_LOG");
    c
}

/// What a finished `jump` process left.
pub struct Run {
    /// Exit code (`None`: killed by a signal).
    pub code: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// The command line, for messages.
    pub line: String,
}

impl Run {
    fn from(line: String, o: Output) -> Run {
        Run {
            code: o.status.code(),
            stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
            line,
        }
    }

    /// A description of the run for assertion messages.
    pub fn describe(&self) -> String {
        format!(
            "`jump {}` exited with {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
            self.line, self.code, self.stdout, self.stderr
        )
    }
}

/// Run `jump ARGS` in `cwd`.
pub fn run<S: AsRef<std::ffi::OsStr>>(cwd: &Path, args: &[S]) -> Run {
    let line = args
        .iter()
        .map(|a| a.as_ref().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ");
    let o = jump(cwd).args(args).output().expect("starting the jump binary");
    Run::from(line, o)
}

/// Run `jump ARGS` in `cwd` and require exit code 0.
pub fn run_ok<S: AsRef<std::ffi::OsStr>>(cwd: &Path, args: &[S]) -> Run {
    let r = run(cwd, args);
    assert_eq!(r.code, Some(0), "expected success: {}", r.describe());
    r
}

/// `jump optimize fish TINY EXTRA --out OUT`, required to succeed; a flag in `extra` replaces
/// the same flag of `TINY`.
pub fn optimize_fish(cwd: &Path, out: &Path, extra: &[&str]) -> Run {
    let mut args: Vec<String> = vec!["optimize".into(), "fish".into()];
    let mut tiny = TINY.iter().peekable();
    while let Some(flag) = tiny.next() {
        let value = tiny.next_if(|v| !v.starts_with("--"));
        if !extra.contains(flag) {
            args.push(flag.to_string());
            args.extend(value.map(|v| v.to_string()));
        }
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    args.push("--out".into());
    args.push(out.display().to_string());
    run_ok(cwd, &args)
}

/// A parsed `trajectory.csv`: header, numeric columns, and the text column `phase`.
pub struct Csv {
    /// Column names, `phase` included.
    pub header: Vec<String>,
    /// The numbers of each row (every column but `phase`).
    pub rows: Vec<Vec<f64>>,
    /// The `phase` of each row.
    pub phases: Vec<String>,
}

impl Csv {
    /// The values of the numeric column `name`.
    pub fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .filter(|c| *c != "phase")
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no numeric column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// Read and check a `trajectory.csv`: every row has every column, every number is finite.
pub fn read_csv(path: &Path) -> Csv {
    let text = std::fs::read_to_string(path).expect("reading trajectory.csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("trajectory.csv is empty")
        .split(',')
        .map(String::from)
        .collect();
    let phase_col = header.iter().position(|c| c == "phase").expect("no phase column");
    let mut rows = Vec::new();
    let mut phases = Vec::new();
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(
            cells.len(),
            header.len(),
            "row {k} has {} cells: {line}",
            cells.len()
        );
        let mut row = Vec::with_capacity(cells.len() - 1);
        for (c, cell) in cells.iter().enumerate() {
            if c == phase_col {
                phases.push(cell.to_string());
            } else {
                let x: f64 = cell
                    .parse()
                    .unwrap_or_else(|_| panic!("row {k} column {}: `{cell}` is not a number", header[c]));
                assert!(x.is_finite(), "row {k} column {}: {x}", header[c]);
                row.push(x);
            }
        }
        rows.push(row);
    }
    Csv { header, rows, phases }
}

/// Parse a JSON file.
pub fn read_json(path: &Path) -> Value {
    let text =
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is not JSON: {e}", path.display()))
}

/// Write `value` as pretty JSON.
pub fn write_json(path: &Path, value: &Value) {
    std::fs::write(
        path,
        serde_json::to_string_pretty(value).expect("serialising JSON"),
    )
    .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

/// A model file of the repository (`models/<name>.json`) as a JSON value.
pub fn repo_model(name: &str) -> Value {
    read_json(&jump_tests::builtin_model_path(name))
}

/// The `name` of every item of `model[list]` (bodies, muscles, ...), in file order.
pub fn names(model: &Value, list: &str) -> Vec<String> {
    model[list]
        .as_array()
        .unwrap_or_else(|| panic!("model has no `{list}` list"))
        .iter()
        .map(|it| it["name"].as_str().expect("item without a name").to_string())
        .collect()
}

/// Assert that two JSON values have the same shape and bitwise-equal numbers.
pub fn assert_same_bits(a: &Value, b: &Value, what: &str) {
    fn walk(a: &Value, b: &Value, at: &str) -> Result<(), String> {
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (fx, fy) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                if fx.to_bits() != fy.to_bits() || x.is_f64() != y.is_f64() {
                    return Err(format!("{at}: {x} != {y}"));
                }
                Ok(())
            }
            (Value::Array(x), Value::Array(y)) => {
                if x.len() != y.len() {
                    return Err(format!("{at}: {} items != {} items", x.len(), y.len()));
                }
                x.iter()
                    .zip(y)
                    .enumerate()
                    .try_for_each(|(i, (p, q))| walk(p, q, &format!("{at}[{i}]")))
            }
            (Value::Object(x), Value::Object(y)) => {
                let kx: Vec<&String> = x.keys().collect();
                let ky: Vec<&String> = y.keys().collect();
                if kx != ky {
                    return Err(format!("{at}: keys {kx:?} != {ky:?}"));
                }
                x.iter()
                    .try_for_each(|(k, p)| walk(p, &y[k], &format!("{at}.{k}")))
            }
            _ if a == b => Ok(()),
            _ => Err(format!("{at}: {a} != {b}")),
        }
    }
    if let Err(e) = walk(a, b, what) {
        panic!("not bitwise equal: {e}");
    }
}

/// A running `jump` whose stderr is captured; killed (SIGKILL) and reaped if dropped before it
/// ended, so a failing test leaves no process behind.
pub struct Running {
    child: Option<Child>,
    /// The command line, for messages.
    pub line: String,
}

/// What a signalled `jump` left.
pub struct Ended {
    /// Exit code (`None`: killed by a signal).
    pub code: Option<i32>,
    /// Standard error.
    pub stderr: String,
}

impl Running {
    pub fn spawn(cwd: &Path, args: &[String]) -> Running {
        let child = jump(cwd)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting the jump binary");
        Running {
            child: Some(child),
            line: args.join(" "),
        }
    }

    pub fn child(&mut self) -> &mut Child {
        self.child.as_mut().expect("the child was reaped")
    }

    /// Send `signal` (`INT`, `TERM`) with kill(1).
    pub fn signal(&mut self, signal: &str) {
        let pid = self.child().id().to_string();
        let s = Command::new("kill")
            .args([format!("-{signal}"), pid])
            .status()
            .expect("running kill");
        assert!(s.success(), "kill -{signal} failed");
    }

    pub fn pid(&mut self) -> u32 {
        self.child().id()
    }

    /// Has it exited, and with which code (`Some(None)`: killed by a signal)?
    pub fn exit_status(&mut self) -> Option<Option<i32>> {
        self.child()
            .try_wait()
            .expect("polling the child")
            .map(|s| s.code())
    }

    pub fn exited(&mut self) -> bool {
        self.exit_status().is_some()
    }

    /// SIGKILL (std's `Child::kill` on Unix) and reap.
    pub fn kill(mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    /// Wait for the end (at most `timeout`) and collect the exit code and stderr.
    pub fn wait(mut self, timeout: Duration) -> Ended {
        let t0 = Instant::now();
        while !self.exited() {
            assert!(t0.elapsed() < timeout, "`jump {}` did not end", self.line);
            std::thread::sleep(Duration::from_millis(5));
        }
        let o = self
            .child
            .take()
            .unwrap()
            .wait_with_output()
            .expect("collecting the output");
        Ended {
            code: o.status.code(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(c) = self.child.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Complete lines of the journal now (0 if it does not exist yet).
pub fn journal_lines(dir: &Path) -> usize {
    std::fs::read(dir.join("journal.jsonl")).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// Wait until the journal of `dir` has at least `n` complete lines (at most 120 s).
pub fn wait_for_lines(r: &mut Running, dir: &Path, n: usize) {
    wait_for_lines_within(r, dir, n, Duration::from_secs(120));
}

/// Wait until the journal of `dir` has at least `n` complete lines, polling every millisecond;
/// panics if `r` exits first or after `timeout`.
pub fn wait_for_lines_within(r: &mut Running, dir: &Path, n: usize, timeout: Duration) {
    let t0 = Instant::now();
    while journal_lines(dir) < n {
        if let Some(code) = r.exit_status() {
            panic!(
                "`jump {}` exited ({code:?}) before its journal had {n} lines",
                r.line
            );
        }
        assert!(
            t0.elapsed() < timeout,
            "`jump {}`: no {n} journal lines after {timeout:?}",
            r.line
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}
