//! Replays the fuzz corpus and every saved crash on the stable toolchain (docs/fuzzing.md):
//! each file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/` goes through its
//! target (the same functions the cargo-fuzz binaries run, `fuzz/src/lib.rs`) under
//! `catch_unwind`; the test fails naming every file that panics or takes longer than 1 s.

#[path = "../../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod targets;

use std::collections::BTreeSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The slowest an input may be (libFuzzer's `-timeout=1` in scripts/fuzz.sh).
const LIMIT: Duration = Duration::from_secs(1);

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files of a folder, sorted; none if it does not exist.
fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .map(|e| e.expect("a readable folder entry").path())
        .filter(|p| p.is_file() && !p.file_name().is_some_and(|n| n == ".gitkeep"))
        .collect();
    v.sort();
    v
}

/// The sub-folders' names of a folder.
fn subdirs(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// Runs every file of `fuzz/<kind>/<target>/`; the failures, one line each. Prints each
/// target's slowest input (`slowest <kind> <target>: <time> <file>`, which scripts/fuzz.sh
/// reads).
fn replay(kind: &str) -> (usize, Vec<String>) {
    let mut failures = Vec::new();
    let mut count = 0;
    for t in targets::TARGETS {
        let mut slowest: Option<(Duration, String)> = None;
        for path in files(&fuzz_dir().join(kind).join(t.name)) {
            let bytes = std::fs::read(&path).expect("a readable corpus file");
            let start = Instant::now();
            let r = catch_unwind(AssertUnwindSafe(|| (t.run)(&bytes)));
            let took = start.elapsed();
            count += 1;
            let shown = format!(
                "fuzz/{kind}/{}/{}",
                t.name,
                path.file_name().unwrap().to_string_lossy()
            );
            if let Err(p) = r {
                let msg = p
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| p.downcast_ref::<&str>().copied())
                    .unwrap_or("(no message)");
                failures.push(format!("{shown}: panicked: {msg}"));
            } else if took > LIMIT {
                failures.push(format!("{shown}: took {took:.2?} (limit {LIMIT:?})"));
            }
            if slowest.as_ref().map_or(true, |(d, _)| took > *d) {
                slowest = Some((took, shown));
            }
        }
        if let Some((d, f)) = slowest {
            eprintln!("slowest {kind} {}: {d:.2?} {f}", t.name);
        }
    }
    (count, failures)
}

#[test]
fn fuzz_corpus_replays_without_panic_or_timeout() {
    let (count, failures) = replay("corpus");
    assert!(count > 0, "no corpus files under fuzz/corpus");
    assert!(
        failures.is_empty(),
        "{} of {count} corpus inputs failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn fuzz_regressions_replay_without_panic_or_timeout() {
    let (count, failures) = replay("regressions");
    assert!(
        failures.is_empty(),
        "{} of {count} saved crashes fail again:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Every target has a seeded corpus and a cargo-fuzz binary, and every corpus or regression
/// folder belongs to a target (a folder no target reads would never be replayed).
#[test]
fn fuzz_targets_corpus_folders_and_binaries_agree() {
    let names: BTreeSet<String> = targets::TARGETS
        .iter()
        .map(|t| t.name.to_string())
        .collect();
    assert_eq!(
        names.len(),
        targets::TARGETS.len(),
        "two targets with one name"
    );
    for t in targets::TARGETS {
        assert!(
            !files(&fuzz_dir().join("corpus").join(t.name)).is_empty(),
            "fuzz/corpus/{} is empty: seed it (scripts/fuzz.sh)",
            t.name
        );
    }
    for kind in ["corpus", "regressions"] {
        let extra: Vec<_> = subdirs(&fuzz_dir().join(kind))
            .difference(&names)
            .cloned()
            .collect();
        assert!(
            extra.is_empty(),
            "fuzz/{kind}/ has folders of no target: {extra:?}"
        );
    }
    let manifest = std::fs::read_to_string(fuzz_dir().join("Cargo.toml")).unwrap();
    let bins: BTreeSet<String> = manifest
        .lines()
        .filter_map(|l| l.trim().strip_prefix("name = \""))
        .filter_map(|l| l.strip_suffix('"'))
        .filter(|n| *n != "soma-fuzz")
        .map(str::to_string)
        .collect();
    assert_eq!(
        bins, names,
        "fuzz/Cargo.toml [[bin]] names against TARGETS in fuzz/src/lib.rs"
    );
    for n in &names {
        let bin = fuzz_dir().join("fuzz_targets").join(format!("{n}.rs"));
        let src = std::fs::read_to_string(&bin).unwrap_or_default();
        assert!(
            src.contains(&format!("soma_fuzz::{n}(data)")),
            "{} does not run soma_fuzz::{n}",
            bin.display()
        );
    }
}
