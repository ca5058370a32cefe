//! The fuzzer's invariant (`clusterflex::invariant`) replayed over the seed corpus on every `cargo test`,
//! without nightly: the bundled examples, the reproducers of issue 12 (`fuzz/seeds/`) and, when a fuzz
//! run has left them, the inputs libFuzzer kept (`fuzz/corpus/*`, not in the repository).

use clusterflex::invariant::{check_input, Depth, Outcome};
use std::path::{Path, PathBuf};

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn seeds() -> Vec<PathBuf> {
    let mut files = files_in(&root().join("examples"));
    files.retain(|p| {
        matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("toml" | "json")
        )
    });
    files.extend(files_in(&root().join("fuzz/seeds")));
    files
}

#[track_caller]
fn replay(path: &Path, depth: Depth) -> Outcome {
    let bytes = std::fs::read(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    check_input(&bytes, &name, depth).unwrap_or_else(|v| panic!("{}: {v}", path.display()))
}

/// Every seed, through the whole pipeline when accepted; the reproducers that must be refused are, and
/// those that must be accepted (the valid vehicles once refused) are, with every analysis succeeding.
#[test]
fn the_seed_corpus_keeps_the_invariant_through_the_whole_pipeline() {
    let must_refuse = [
        "velocity-1e-300",
        "velocity-1e-20",
        "tank-name-65535",
        "tank-name-bidi",
        "liquid-mass-1e-12",
        "liquid-mass-5e-324",
        "duration-1e4",
        "overlapping-tanks",
        "engine-and-point-mass",
        "boosters-same-side",
        "station-ei-negative",
        "missing-field",
    ];
    let seeds = seeds();
    assert!(seeds.len() >= 18, "{seeds:?}");
    for path in seeds {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let outcome = replay(&path, Depth::Pipeline);
        match (&outcome, must_refuse.contains(&stem.as_str())) {
            (Outcome::Refused(_), true) => {}
            (Outcome::Accepted { refusals }, false) => {
                assert!(refusals.is_empty(), "{stem}: {refusals:?}");
            }
            _ => panic!("{stem}: {outcome:?}"),
        }
    }
}

/// What a fuzz run kept (parser target: parse only; pipeline target: everything) also keeps it.
#[test]
fn the_fuzzers_corpus_keeps_the_invariant() {
    for (dir, depth) in [
        ("vehicle_file", Depth::Parse),
        ("pipeline", Depth::Pipeline),
    ] {
        for path in files_in(&root().join("fuzz/corpus").join(dir)) {
            if depth == Depth::Parse {
                for name in ["fuzz.toml", "fuzz.json"] {
                    let bytes = std::fs::read(&path).unwrap();
                    check_input(&bytes, name, depth)
                        .unwrap_or_else(|v| panic!("{}: {v}", path.display()));
                }
            } else {
                replay(&path, depth);
            }
        }
    }
}
