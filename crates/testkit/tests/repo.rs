//! The repository stands alone: no tracked file refers to a folder beside the checkout, and
//! every fixture the tests read is under `data/`.

use std::process::Command;

use prefsched_testkit::{data, workspace_root};

/// Tracked files, or `None` outside a git checkout (a source tarball).
fn tracked_files() -> Option<Vec<String>> {
    let out = Command::new("git")
        .arg("ls-files")
        .arg("-z")
        .current_dir(workspace_root())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let list = String::from_utf8(out.stdout).expect("file names are UTF-8");
    Some(
        list.split('\0')
            .filter(|f| !f.is_empty())
            .map(str::to_string)
            .collect(),
    )
}

#[test]
fn no_tracked_file_refers_to_a_folder_beside_the_checkout() {
    let Some(files) = tracked_files() else {
        println!(
            "skipping: {} is not a git checkout",
            workspace_root().display()
        );
        return;
    };
    assert!(
        files.len() > 50,
        "git ls-files listed {} files",
        files.len()
    );
    // Built at run time, so this file does not match itself.
    let needle = ["..", "shared"].join("/");
    let mut offenders = Vec::new();
    for f in &files {
        let path = workspace_root().join(f);
        // A file deleted in the work tree but still in the index is not read.
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        let hay = String::from_utf8_lossy(&bytes);
        let lines: Vec<usize> = hay
            .lines()
            .enumerate()
            .filter(|(_, l)| l.contains(&needle))
            .map(|(i, _)| i + 1)
            .collect();
        if !lines.is_empty() {
            offenders.push(format!("{f} (lines {lines:?})"));
        }
    }
    assert!(
        offenders.is_empty(),
        "{} tracked files refer to {needle:?}:\n  {}",
        offenders.len(),
        offenders.join("\n  ")
    );
}

#[test]
fn the_fixtures_are_in_the_data_folder() {
    for rel in [
        "README.md",
        "case-study.json",
        "tiny.json",
        "optimal-makespans.json",
        "plans-t150-low-s1.json.gz",
        "reference-python-cpsat.md",
        "prefs/cases.json",
        "graph2vec-oracle.json",
    ] {
        assert!(data(rel).is_file(), "data/{rel} is missing");
    }
    let instances = std::fs::read_dir(data("instances"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "json")
        })
        .count();
    assert_eq!(
        instances, 27,
        "the Table I grid: 3 sizes × 3 densities × 3 seeds"
    );
    assert_eq!(prefsched_testkit::case_study().tasks.len(), 44);
    assert_eq!(prefsched_testkit::tiny().tasks.len(), 7);
}
