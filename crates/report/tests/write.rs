//! Atomic output: write_atomic and write_tree semantics.
use clusterflex_report::write::{write_atomic, write_tree, WriteError};
use std::fs;
use std::path::{Path, PathBuf};

fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterflex-write-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const FILES: [(&str, &[u8]); 3] = [
    ("report.html", b"<html>"),
    ("figures/fig5.svg", b"<svg/>"),
    ("data/fig5.csv", b"t_s\n0\n"),
];

#[test]
fn write_atomic_replaces_and_leaves_no_temporary() {
    let dir = fresh_dir("atomic");
    let path = dir.join("metrics.json");
    write_atomic(&path, b"first").unwrap();
    write_atomic(&path, b"second").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"second");
    assert_eq!(entries(&dir), ["metrics.json"]);
    let error = write_atomic(&dir.join("missing/x.txt"), b"x").unwrap_err();
    assert!(error.to_string().contains("missing"), "{error}");
}

#[test]
fn write_tree_creates_folders_and_refuses_non_empty_dir_without_force() {
    let parent = fresh_dir("tree");
    let out = parent.join("study");
    write_tree(&out, &FILES, false).unwrap();
    for (relative, bytes) in FILES {
        assert_eq!(fs::read(out.join(relative)).unwrap(), bytes);
    }
    assert_eq!(entries(&parent), ["study"], "no staging directory left");
    let error = write_tree(&out, &[("report.html", b"new")], false).unwrap_err();
    assert!(
        matches!(error, WriteError::DirectoryNotEmpty { .. })
            && error.to_string().contains("study"),
        "{error}"
    );
    assert_eq!(
        fs::read(out.join("report.html")).unwrap(),
        b"<html>",
        "refused call changes nothing"
    );
    fs::write(out.join("notes.txt"), "mine").unwrap();
    write_tree(&out, &[("report.html", b"new")], true).unwrap();
    assert_eq!(fs::read(out.join("report.html")).unwrap(), b"new");
    // --force replaces the whole set: stale files of an earlier run do not stay beside the new ones.
    assert_eq!(entries(&out), ["report.html"]);
    assert_eq!(entries(&parent), ["study"], "no staging directory left");
}

/// A process killed while writing leaves a staging directory (or, where directories cannot be
/// exchanged, the old set moved aside); the next write beside it cleans up: the moved-aside set comes
/// back if the target is missing, and every leftover of a dead process goes.
#[test]
fn write_tree_cleans_up_after_a_killed_run() {
    let parent = fresh_dir("killed");
    let out = parent.join("study");
    // No process has this id (Linux pids stay below 2²²).
    let dead = 999_999_999u32;
    let staging = parent.join(format!(".study.staging.{dead}.0"));
    fs::create_dir_all(staging.join("figures")).unwrap();
    fs::write(staging.join("figures/half.svg"), "<sv").unwrap();
    let aside = parent.join(format!(".study.old.{dead}.1"));
    fs::create_dir_all(&aside).unwrap();
    fs::write(aside.join("report.html"), "old set").unwrap();
    let alive = parent.join(format!(".study.staging.{}.999999", std::process::id()));
    fs::create_dir_all(&alive).unwrap();
    // The target is missing: the moved-aside set is the last complete one and is put back first, so
    // without --force the write is refused as for any full directory.
    let error = write_tree(&out, &FILES, false).unwrap_err();
    assert!(
        matches!(error, WriteError::DirectoryNotEmpty { .. }),
        "{error}"
    );
    assert_eq!(fs::read(out.join("report.html")).unwrap(), b"old set");
    write_tree(&out, &FILES, true).unwrap();
    assert_eq!(entries(&out), ["data", "figures", "report.html"]);
    let left = entries(&parent);
    assert_eq!(
        left,
        [
            alive.file_name().unwrap().to_string_lossy().into_owned(),
            "study".into()
        ],
        "a running process's staging stays"
    );
}

#[test]
fn write_tree_accepts_an_empty_existing_dir() {
    let out = fresh_dir("empty");
    write_tree(&out, &FILES, false).unwrap();
    assert_eq!(entries(&out), ["data", "figures", "report.html"]);
}

#[test]
fn write_tree_leaves_nothing_on_error() {
    let parent = fresh_dir("failing");
    let out = parent.join("study");
    // "a" is written as a file, then "a/b" needs it to be a folder.
    let error = write_tree(
        &out,
        &[("a", b"x".as_slice()), ("a/b", b"y".as_slice())],
        false,
    )
    .unwrap_err();
    assert!(error.to_string().contains("a"), "{error}");
    assert!(
        entries(&parent).is_empty(),
        "left behind: {:?}",
        entries(&parent)
    );
}

#[test]
fn write_tree_rejects_bad_paths_before_writing() {
    let parent = fresh_dir("paths");
    let out = parent.join("study");
    for (files, needle) in [
        (vec!["../escape.txt"], "../escape.txt"),
        (vec!["/etc/x"], "/etc/x"),
        (vec!["data/a.csv", "data/./a.csv"], "a.csv"),
        (vec![""], "empty"),
    ] {
        let files: Vec<(&str, &[u8])> = files.into_iter().map(|p| (p, b"x".as_slice())).collect();
        let error = write_tree(&out, &files, false).unwrap_err();
        assert!(error.to_string().contains(needle), "{error}");
    }
    assert!(entries(&parent).is_empty());
    let file_target = parent.join("plain-file");
    fs::write(&file_target, "x").unwrap();
    assert!(matches!(
        write_tree(&file_target, &FILES, true),
        Err(WriteError::NotADirectory { .. })
    ));
}
