//! The golden run folder (`tests/golden/fish-2gen`, see its README): an old journal still
//! resumes, and its best rollout replays to its `trajectory.csv` byte for byte.

use jump_opt::observer::Observer;
use jump_report::files::{JOURNAL, RESULT_JSON, TRAJECTORY_CSV};
use jump_report::record::optimize_into;
use jump_report::run_folder::{from_run, make_problem, open_journal, read_run_json};
use jump_report::trajectory::trajectory_csv;
use jump_report::{ResultJson, Trajectory};
use jump_tests::{copy_run, golden_run, TempDir};
use std::path::Path;
use std::sync::Arc;

struct Silent;
impl Observer for Silent {}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn result(dir: &Path) -> ResultJson {
    serde_json::from_str(&read(&dir.join(RESULT_JSON))).expect("result.json is a ResultJson")
}

/// Resume the run in `dir` from its journal to a budget of `generations`.
fn resume(dir: &Path, generations: usize) -> jump_report::record::Outcome {
    let (mut manifest, model) = read_run_json(dir).expect("its run.json reads");
    manifest.settings.cmaes.max_generations = generations;
    let problem = make_problem(&Arc::new(model), &manifest.settings).expect("a problem");
    let (mut journal, contents) = open_journal(dir).expect("its journal opens");
    assert_eq!(contents.lines.len(), 2);
    assert!(contents.warning.is_none(), "{:?}", contents.warning);
    optimize_into(
        &problem,
        &mut manifest,
        dir,
        &contents.lines,
        &mut journal,
        &mut Silent,
        &|| None,
        &["test".to_string()],
    )
    .expect("the run resumes")
}

#[test]
fn the_best_rollout_replays_to_the_committed_trajectory_csv_byte_for_byte() {
    let golden = golden_run();
    let run = from_run(&golden).expect("the golden run folder reads");
    let problem = make_problem(&run.model, &run.settings).expect("its settings fit its model");
    let rec = Trajectory::record(&problem, &run.params).expect("its best rollout replays");
    let csv = trajectory_csv(&run.model, &rec).expect("a CSV");
    assert!(
        csv == read(&golden.join(TRAJECTORY_CSV)),
        "the replayed trajectory.csv differs from tests/golden/fish-2gen/trajectory.csv: the \
         physics or the exporter changed its output (see tests/golden/README.md)"
    );
    let committed = result(&golden);
    assert_eq!(rec.report.objective.to_bits(), committed.objective.to_bits());
    assert_eq!(rec.report.height_m.to_bits(), committed.height_m.to_bits());
}

#[test]
fn an_old_journal_still_resumes() {
    let t = TempDir::new("an_old_journal_still_resumes");
    let dir = t.join("run");
    copy_run(&golden_run(), &dir);
    let old_journal = read(&dir.join(JOURNAL));
    let old = result(&dir);

    let outcome = resume(&dir, 3);
    assert_eq!((outcome.replayed_generations, outcome.new_generations), (2, 1));

    // The journal goes on from its two lines, untouched.
    let journal = read(&dir.join(JOURNAL));
    assert!(journal.starts_with(&old_journal));
    assert_eq!(journal.lines().count(), 3);
    // The first two generations are those of the golden run; the best is at least as good.
    let new = result(&dir);
    assert_eq!(new.generations.len(), 3);
    assert_eq!(new.generations[..2], old.generations[..]);
    assert!(new.objective <= old.objective);
    assert_eq!(new.sessions, 2);
}

#[test]
fn replaying_the_journal_to_its_own_budget_writes_the_same_trajectory() {
    let t = TempDir::new("replaying_the_journal_to_its_own_budget");
    let dir = t.join("run");
    copy_run(&golden_run(), &dir);
    let outcome = resume(&dir, 2);
    assert_eq!((outcome.replayed_generations, outcome.new_generations), (2, 0));
    assert!(read(&dir.join(TRAJECTORY_CSV)) == read(&golden_run().join(TRAJECTORY_CSV)));
    let (old, new) = (result(&golden_run()), result(&dir));
    let same_up_to_wall_time = ResultJson {
        wall_time_s: old.wall_time_s,
        sessions: old.sessions,
        ..new
    };
    assert_eq!(same_up_to_wall_time, old);
}
