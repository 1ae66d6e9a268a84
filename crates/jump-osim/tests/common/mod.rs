//! What the OpenSim cross-check tests share: the repository, the built-in models, and the
//! Python that has the `opensim` package.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use strand_sim::Model;

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The built-in model `models/<name>.json`, loaded.
pub fn builtin(name: &str) -> Model {
    let path = repo().join("models").join(format!("{name}.json"));
    Model::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// SCONE's Human0914 (the standing-high-jump tutorial's model) as OpenSim 4.6 converts it
/// (tests/fixtures/scone/README.md).
pub fn human0914_fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scone/Human0914_osim4.osim")
}
