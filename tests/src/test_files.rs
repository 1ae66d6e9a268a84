//! The check that every test file is compiled into some test binary.
//!
//! Each package of the workspace links its integration tests into one binary (`integration`,
//! whose root `integration.rs` has a `mod NAME;` line per test file), because every test
//! binary is linked with the release profile's fat LTO and `cargo test --workspace --release`
//! spent most of its time linking forty of them. The packages therefore set
//! `autotests = false`, and a new test file that is neither a module of `integration.rs` nor a
//! `[[test]]` of its own in `Cargo.toml` would silently not run: [`assert_all_compiled`] fails
//! for it instead.
//!
//! strand-sim and jump-opt cannot depend on this crate (it depends on them), so they include
//! this file by path; it uses the standard library only.

use std::path::Path;

/// Panics, naming the files and the line that would fix it, unless every `.rs` file directly
/// in `package_dir/tests_dir` is a `[[test]]` root of `package_dir/Cargo.toml` (a `path = "..."`
/// line) or a module (`mod NAME;`) of one of those roots.
pub fn assert_all_compiled(package_dir: &str, tests_dir: &str) {
    let package = Path::new(package_dir);
    let read =
        |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()));
    let manifest = read(&package.join("Cargo.toml"));
    let roots: Vec<String> = manifest
        .lines()
        .filter_map(|l| l.trim().strip_prefix("path = \"")?.strip_suffix('"'))
        .map(|p| p.to_string())
        .collect();
    let mut modules = Vec::new();
    for root in roots.iter().filter(|r| r.ends_with(".rs")) {
        let path = package.join(root);
        if !path.exists() {
            continue;
        }
        for l in read(&path).lines() {
            let l = l.trim();
            let l = l.strip_prefix("pub ").unwrap_or(l);
            if let Some(name) = l.strip_prefix("mod ").and_then(|m| m.strip_suffix(';')) {
                modules.push(name.trim().to_string());
            }
        }
    }
    let dir = package.join(tests_dir);
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("listing {}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("rs") {
            continue;
        }
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("a UTF-8 file name")
            .to_string();
        let file = format!("{stem}.rs");
        let as_root = if tests_dir == "." {
            file
        } else {
            format!("{tests_dir}/{file}")
        };
        let is_root = roots.iter().any(|r| Path::new(r) == Path::new(&as_root));
        if !is_root && !modules.contains(&stem) {
            missing.push(stem);
        }
    }
    missing.sort();
    assert!(
        missing.is_empty(),
        "test files that no test binary compiles (so their tests never run): {}. Add `mod NAME;` \
         for each to {}/integration.rs, or, for a test that needs a process of its own, a \
         `[[test]]` with its `path` to {}/Cargo.toml (see tests/README.md)",
        missing
            .iter()
            .map(|m| format!("{}/{m}.rs", dir.display()))
            .collect::<Vec<_>>()
            .join(", "),
        dir.display(),
        package.display()
    );
}
