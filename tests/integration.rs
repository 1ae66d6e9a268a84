//! The cross-crate tests, linked into one binary: every test binary is linked with the release
//! profile's fat LTO, so one binary instead of one per file saves time in
//! `cargo test --workspace --release` (docs/PERFORMANCE.md, the test suite).
//!
//! A new test file `tests/NAME.rs` gets its line `mod NAME;` below; run it alone with
//! `cargo test --release -p jump-tests --test integration NAME::`. `every_test_file_is_compiled`
//! fails for a file that is not compiled (see README.md here).

mod countermovement;
mod end_to_end;
mod golden;
mod repository;
mod validation;

/// Every `.rs` file of this folder is compiled into a test binary (the package sets
/// `autotests = false`).
#[test]
fn every_test_file_is_compiled() {
    jump_tests::test_files::assert_all_compiled(env!("CARGO_MANIFEST_DIR"), ".");
}
