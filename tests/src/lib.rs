//! The workspace's shared test fixtures: the small test models of `tests/fixtures/models/`,
//! the built-in models of `models/`, the golden run folder of `tests/golden/`, and a
//! temporary folder that cleans up after a passing test, and the Python with OpenSim that the
//! cross-checks run (`opensim_python`).
//!
//! The tests of this crate (`tests/*.rs` of the repository) are the ones that cross crates:
//! the golden run folder (an old journal still resumes; its best rollout replays to its
//! `trajectory.csv` byte for byte), the end-to-end path from a model file to result.json, and
//! the physics validation on the built-in models.
//!
//! ```
//! let leg = jump_tests::leg();
//! assert_eq!(leg.name(), "leg");
//! assert!(jump_tests::golden_run().join(jump_report::files::JOURNAL).exists());
//! ```

pub mod test_files;

use std::path::{Path, PathBuf};
use std::process::Command;
use strand_sim::Model;

/// The repository's root folder.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ lies in the repository")
        .to_path_buf()
}

/// The path of the test model `tests/fixtures/models/<name>.json`.
pub fn fixture_model_path(name: &str) -> PathBuf {
    repo_root()
        .join("tests/fixtures/models")
        .join(format!("{name}.json"))
}

/// The test model `tests/fixtures/models/<name>.json`, loaded (a test fails if it does not
/// load).
pub fn fixture_model(name: &str) -> Model {
    let path = fixture_model_path(name);
    Model::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A small jumping leg: foot, shank, thigh on the ground, four muscles (one sliding over the
/// knee, one with activation dynamics), joint limits, friction point at the toe
/// (`tests/fixtures/models/leg.json`, also read by strand-sim's tests).
pub fn leg() -> Model {
    fixture_model("leg")
}

/// The path of the built-in model `models/<name>.json` (`human`, `ostrich`, `fish`).
pub fn builtin_model_path(name: &str) -> PathBuf {
    repo_root().join("models").join(format!("{name}.json"))
}

/// The built-in model `models/<name>.json`, loaded.
pub fn builtin_model(name: &str) -> Model {
    let path = builtin_model_path(name);
    Model::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The golden run folder (`tests/golden/fish-2gen`: `jump optimize fish` with 2 generations of
/// 8, committed; see `tests/golden/README.md`). Tests copy it before they write.
pub fn golden_run() -> PathBuf {
    repo_root().join("tests/golden/fish-2gen")
}

/// Copy the files of the folder `from` (not its subfolders) into the new folder `to`.
pub fn copy_run(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("creating the copy's folder");
    for entry in std::fs::read_dir(from).expect("reading the run folder") {
        let entry = entry.expect("a folder entry");
        if entry.file_type().expect("its type").is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).expect("copying a file");
        }
    }
}

/// A folder under the system temp folder, unique per test and process, removed on drop unless
/// the test is failing (then it is kept for inspection and its path is printed).
pub struct TempDir {
    path: PathBuf,
}

impl TempDir {
    /// A fresh, empty folder named after `test`.
    pub fn new(test: &str) -> TempDir {
        let path = std::env::temp_dir().join(format!("jump-test-{test}-{}", std::process::id()));
        if path.exists() {
            std::fs::remove_dir_all(&path).expect("removing a leftover test folder");
        }
        std::fs::create_dir_all(&path).expect("creating the test folder");
        TempDir { path }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A path inside the folder.
    pub fn join(&self, rel: &str) -> PathBuf {
        self.path.join(rel)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("test folder kept for inspection: {}", self.path.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

/// The Python with `opensim` (`JUMP_OPENSIM_PYTHON`, else `python3`), or `None` (the test then passes with a message) unless
/// `JUMP_REQUIRE_OPENSIM=1`.
pub fn opensim_python() -> Option<String> {
    let python = std::env::var("JUMP_OPENSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&python)
        .args(["-c", "import opensim"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(python);
    }
    assert!(
        std::env::var("JUMP_REQUIRE_OPENSIM").as_deref() != Ok("1"),
        "JUMP_REQUIRE_OPENSIM=1 but the opensim Python package is not importable by {python} \
         (set JUMP_OPENSIM_PYTHON to a Python that has it: pip install opensim)"
    );
    eprintln!(
        "skipped: the opensim Python package is not importable by {python} (pip install \
         opensim; or set JUMP_OPENSIM_PYTHON to a Python that has it)"
    );
    None
}
