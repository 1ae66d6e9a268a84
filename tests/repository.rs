//! What the repository holds (issue 30): no tracked file that `.gitignore` ignores, no path of
//! the machine that made a committed file, generated viewer pages only where the docs link
//! them and small, and a validation script that removes only a folder it made.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Tracked files (`git ls-files` with `args`), or `None` outside a git checkout.
fn git_files(args: &[&str]) -> Option<Vec<String>> {
    let o = Command::new("git")
        .args(["ls-files"])
        .args(args)
        .current_dir(root())
        .output()
        .ok()?;
    o.status.success().then(|| {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(str::to_string)
            .collect()
    })
}

#[test]
fn no_tracked_file_is_one_gitignore_ignores() {
    let Some(ignored) = git_files(&["--cached", "--ignored", "--exclude-standard"]) else {
        panic!("git ls-files failed: the repository test runs in a git checkout");
    };
    assert!(
        ignored.is_empty(),
        "tracked but ignored: {ignored:?} (git rm --cached them)"
    );
}

#[test]
fn the_validation_summary_holds_no_temporary_folder_of_the_machine_that_made_it() {
    let text = std::fs::read_to_string(root().join("docs/validation/runs_summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (name, run) in summary.as_object().unwrap() {
        assert_eq!(
            run["run"],
            serde_json::json!(name),
            "{name}: its run is named by its folder"
        );
    }
    assert!(
        !text.contains("/tmp/"),
        "docs/validation/runs_summary.json names a /tmp folder"
    );
}

#[test]
fn the_experiments_keep_only_the_viewer_pages_the_readme_links_and_small() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let dir = root().join("docs/experiments");
    let mut total = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Some(case) = name.strip_suffix("-viewer.html") else {
            continue;
        };
        // The README links them as `docs/experiments/<case>-viewer.html` "for each case of
        // this paragraph": those whose filmstrip it shows beside that sentence.
        assert!(
            readme.contains(&format!("docs/experiments/{case}-filmstrip.svg")),
            "{name}: the README shows no {case} beside its viewer pages"
        );
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(
            size < 700_000,
            "{name}: {size} bytes (keep every 4th frame: tools/experiments/paper.py)"
        );
        total += size;
    }
    assert!(
        total < 1_500_000,
        "docs/experiments holds {total} bytes of viewer pages"
    );
}

#[test]
fn run_all_refuses_to_empty_a_folder_it_did_not_make() {
    let t = jump_tests::TempDir::new("run_all_refuses_to_empty_a_folder_it_did_not_make");
    let mine = t.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    // J, V and A fail at once, so a script that went on would stop at its first measurement.
    let o = Command::new("bash")
        .arg(root().join("tools/validation/run_all.sh"))
        .arg(&mine)
        .current_dir(root())
        .envs([("J", "false"), ("V", "false"), ("A", "false")])
        .output()
        .expect("running bash");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("was not made by run_all.sh"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "keep me"
    );
}

/// The README gives the CoM dip with the sign the output and result.json's `com_dip_m` have:
/// negative, below the starting height.
#[test]
fn the_readme_gives_the_com_dip_with_the_outputs_sign() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let mut columns = 0;
    let mut column: Option<usize> = None;
    for line in readme.lines() {
        if !line.starts_with('|') {
            column = None;
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if let Some(k) = cells.iter().position(|c| c.starts_with("CoM dip")) {
            column = Some(k);
            columns += 1;
            continue;
        }
        let Some(k) = column else { continue };
        let cell = cells.get(k).copied().unwrap_or("");
        if let Some(first) = cell.split_whitespace().next().and_then(|w| w.parse::<f64>().ok()) {
            assert!(
                first <= 0.0,
                "README: a CoM dip of {first} (the output's are negative): {line}"
            );
        }
    }
    assert!(columns >= 2, "the README's CoM dip columns: {columns}");
    let prose = "CoM dips of 0.";
    assert!(
        !readme.contains(prose),
        "README says `{prose}`: the output's dips are negative"
    );
}

/// The README's opening says how long the first build takes, before its first command runs.
#[test]
fn the_readme_says_how_long_the_first_build_takes() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let opening = &readme[..readme.find("\n## ").unwrap_or(readme.len())];
    let at = opening
        .find("The first build")
        .expect("the README's opening names the first build");
    let sentence = &opening[at..at + opening[at..].find(';').unwrap_or(200)];
    assert!(sentence.contains("minutes"), "{sentence}");
}
