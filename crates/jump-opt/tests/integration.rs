//! jump-opt's integration tests, linked into one binary: every test binary is linked with the release
//! profile's fat LTO, so one binary instead of one per file saves minutes of
//! `cargo test --workspace --release` (docs/PERFORMANCE.md, the test suite).
//!
//! A new test file `tests/NAME.rs` gets its line `mod NAME;` below (it reaches the shared
//! helpers as `crate::common`); run it alone with `cargo test --release -p jump-opt --test
//! integration NAME::`. A test that needs a process of its own gets a `[[test]]` in Cargo.toml
//! instead (see tests/README.md). `every_test_file_is_compiled` fails for a file that is neither.

pub mod common;
#[path = "../../../tests/src/test_files.rs"]
mod test_files;

mod discretisation;
mod distance;
mod driver;
mod jump_problem;
mod qp_agreement_models;
mod spline;
mod stabilization_chatter;
mod step_check;
mod symmetry;

/// Every `tests/*.rs` file is compiled into a test binary (the package sets `autotests = false`).
#[test]
fn every_test_file_is_compiled() {
    test_files::assert_all_compiled(env!("CARGO_MANIFEST_DIR"), "tests");
}
