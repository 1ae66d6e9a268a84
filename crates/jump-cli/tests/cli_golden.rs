//! The golden run folder (`tests/golden/fish-2gen`, see its README) through the binary:
//! `jump simulate --from` reproduces its `trajectory.csv` byte for byte, and `jump optimize
//! --resume` goes on from its journal.

use crate::common;

use jump_tests::{copy_run, golden_run, TempDir};
use std::path::Path;
use std::process::Output;

fn jump(args: &[&str], cwd: &Path) -> Output {
    let out = common::jump(cwd).args(args).output().expect("running jump");
    assert!(
        out.status.success(),
        "jump {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn simulate_from_the_golden_run_reproduces_its_trajectory_csv() {
    let t = TempDir::new("simulate_from_the_golden_run");
    let golden = golden_run();
    jump(
        &[
            "simulate",
            "--from",
            &golden.display().to_string(),
            "--out",
            "sim",
        ],
        t.path(),
    );
    let replayed = std::fs::read(t.join("sim/trajectory.csv")).expect("simulate wrote trajectory.csv");
    let committed = std::fs::read(golden.join("trajectory.csv")).expect("the golden trajectory.csv");
    assert!(
        replayed == committed,
        "`jump simulate --from tests/golden/fish-2gen` no longer gives its trajectory.csv (see \
         tests/golden/README.md)"
    );
}

#[test]
fn the_golden_run_resumes_from_its_journal() {
    let t = TempDir::new("the_golden_run_resumes");
    copy_run(&golden_run(), &t.join("run"));
    let out = jump(
        &["optimize", "--resume", "run", "--generations", "3", "--json"],
        t.path(),
    );
    let stdout = String::from_utf8(out.stdout).expect("UTF-8");
    let finish: serde_json::Value =
        serde_json::from_str(stdout.lines().last().expect("a finish event")).expect("JSON");
    assert_eq!(finish["type"], "finish");
    assert_eq!(finish["replayed_generations"], 2);
    assert_eq!(finish["new_generations"], 1);
    assert_eq!(finish["evaluations"], 24);
}
