//! strand-sim's integration tests, linked into one binary: every test binary is linked with the release
//! profile's fat LTO, so one binary instead of one per file saves minutes of
//! `cargo test --workspace --release` (docs/PERFORMANCE.md, the test suite).
//!
//! A new test file `tests/NAME.rs` gets its line `mod NAME;` below (it reaches the shared
//! helpers as `crate::common`); run it alone with `cargo test --release -p strand-sim --test
//! integration NAME::`. A test that needs a process of its own gets a `[[test]]` in Cargo.toml
//! instead (see tests/README.md). `every_test_file_is_compiled` fails for a file that is neither.
//!
//! `alloc_free.rs` is a binary of its own: it replaces the global allocator.

pub mod common;
#[path = "../../../tests/src/test_files.rs"]
mod test_files;

mod compliant_ground;
mod contact;
mod curves;
mod determinism;
mod energy;
mod free_body;
mod human_full;
mod model_loading;
mod momentum;
mod moving_points;
mod muscle_law;
mod opensim_curves;
mod out_of_plane;
mod passive_energy;
mod pendulum;
mod proptest_loader;
mod proptest_step;
mod qp_agreement;
mod qp_status;
mod sparse_kkt;
mod step_failure;
mod strand_mass;
mod strands;
mod tendon;

/// Every `tests/*.rs` file is compiled into a test binary (the package sets `autotests = false`).
#[test]
fn every_test_file_is_compiled() {
    test_files::assert_all_compiled(env!("CARGO_MANIFEST_DIR"), "tests");
}
