//! Replays the fuzz corpus and every saved crash on the stable toolchain (docs/fuzzing.md):
//! each file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/` goes through its
//! target (the same functions the cargo-fuzz binaries run, `fuzz/src/lib.rs`). The test fails
//! naming every file that panics, takes longer than 1 s, or takes the process down (a stack
//! overflow or an allocation failure aborts: each folder is therefore replayed in a child
//! process, this test binary run again, which reports each file as it begins and ends).

#[path = "../../../fuzz/src/lib.rs"]
mod targets;

use std::collections::BTreeSet;
use std::io::{BufRead, BufReader, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The slowest an input may be (libFuzzer's `-timeout=1` in scripts/fuzz.sh).
const LIMIT: Duration = Duration::from_secs(1);
/// How long the parent waits for one input before it stops the child.
const HANG: Duration = Duration::from_secs(20);
/// The child's order: replay `<kind>/<target>`.
const CHILD: &str = "SOMA_FUZZ_REPLAY_CHILD";
/// The child's files to skip (those before the one that took the last child down).
const SKIP: &str = "SOMA_FUZZ_REPLAY_SKIP";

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
        .filter(|p| p.is_file() && p.file_name() != Some(std::ffi::OsStr::new(".gitkeep")))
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

/// In the child: runs every file of `fuzz/<kind>/<target>/`, writing `begin FILE`, then
/// `end NANOS FILE` or `panic FILE: MESSAGE`, a line each, to stdout as it goes. A panic counts
/// even where it is caught: a hook records every one that reaches it. The inputs run on a thread with the main thread's 8 MiB stack,
/// as in `soma` and under libFuzzer.
#[test]
fn fuzz_replay_child() {
    let Ok(order) = std::env::var(CHILD) else {
        return; // only the child replays
    };
    let (kind, name) = order.split_once('/').expect("CHILD is <kind>/<target>");
    let t = targets::TARGETS
        .iter()
        .find(|t| t.name == name)
        .expect("a target");
    let dir = fuzz_dir().join(kind).join(name);
    let prefix = format!("fuzz/{kind}/{name}");
    let panics = std::sync::Arc::new(std::sync::Mutex::new(Vec::<String>::new()));
    let seen = panics.clone();
    std::panic::set_hook(Box::new(move |info| {
        seen.lock()
            .unwrap()
            .push(info.to_string().replace('\n', " "));
    }));
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let mut out = std::io::stdout().lock();
            // The harness has written `test fuzz_replay_child ... ` without a line end.
            writeln!(out).unwrap();
            // Once before the timed inputs: the target's one-time set-up (the built-in model
            // it reads against, the fixed motion of a mapping target) is not an input's time.
            let _ = catch_unwind(AssertUnwindSafe(|| (t.run)(b"")));
            panics.lock().unwrap().clear();
            let skip = std::env::var(SKIP).map_or(0, |s| s.parse().unwrap());
            for path in files(&dir).into_iter().skip(skip) {
                let shown = format!("{prefix}/{}", path.file_name().unwrap().to_string_lossy());
                let bytes = std::fs::read(&path).expect("a readable corpus file");
                writeln!(out, "begin {shown}").unwrap();
                out.flush().unwrap();
                let start = Instant::now();
                let _ = catch_unwind(AssertUnwindSafe(|| (t.run)(&bytes)));
                let took = start.elapsed();
                let caught = std::mem::take(&mut *panics.lock().unwrap());
                match caught.first() {
                    None => writeln!(out, "end {} {shown}", took.as_nanos()).unwrap(),
                    Some(p) => writeln!(out, "panic {shown}: {p}").unwrap(),
                }
                out.flush().unwrap();
            }
        })
        .unwrap()
        .join()
        .unwrap();
}

/// What a replay of one folder found.
#[derive(Default)]
struct Replay {
    files: usize,
    failures: Vec<String>,
    slowest: Option<(Duration, String)>,
}

/// Replays `fuzz/<kind>/<target>/` in child processes: one, and after a file that takes it
/// down, another from the next file on.
fn replay_folder(kind: &str, name: &str) -> Replay {
    let mut r = Replay::default();
    let total = files(&fuzz_dir().join(kind).join(name)).len();
    let mut done = 0;
    while done < total {
        let before = done;
        replay_from(kind, name, &mut done, &mut r);
        if done == before {
            break; // the child failed before its first file (reported)
        }
    }
    r
}

/// One child replaying `fuzz/<kind>/<target>/` from file `done` on; counts the files it got
/// through in `done` (a file that took it down counts).
fn replay_from(kind: &str, name: &str, done: &mut usize, r: &mut Replay) {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "fuzz_replay_child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, format!("{kind}/{name}"))
        .env(SKIP, done.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the test binary runs again");
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if tx.send(line.unwrap_or_default()).is_err() {
                break;
            }
        }
    });
    let mut current: Option<String> = None;
    loop {
        match rx.recv_timeout(HANG) {
            Ok(line) => {
                if let Some(f) = line.strip_prefix("begin ") {
                    current = Some(f.to_string());
                    *done += 1;
                } else if let Some(rest) = line.strip_prefix("end ") {
                    let (nanos, f) = rest.split_once(' ').unwrap();
                    let took = Duration::from_nanos(nanos.parse().unwrap());
                    r.files += 1;
                    if took > LIMIT {
                        r.failures
                            .push(format!("{f}: took {took:.2?} (limit {LIMIT:?})"));
                    }
                    if !matches!(&r.slowest, Some((d, _)) if *d >= took) {
                        r.slowest = Some((took, f.to_string()));
                    }
                    current = None;
                } else if let Some(rest) = line.strip_prefix("panic ") {
                    r.files += 1;
                    r.failures.push(format!("{rest} (panicked)"));
                    current = None;
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let _ = child.kill();
                r.failures.push(format!(
                    "{}: still running after {HANG:?}",
                    current
                        .take()
                        .unwrap_or_else(|| format!("fuzz/{kind}/{name}"))
                ));
                break;
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
    let output = child.wait_with_output().expect("the child ends");
    if let Some(f) = current {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr
            .lines()
            .find(|l| l.contains("memory allocation of") || l.contains("fatal runtime error"))
            .or_else(|| stderr.lines().rev().find(|l| !l.trim().is_empty()));
        r.files += 1;
        r.failures.push(format!(
            "{f}: took the process down ({}): {}",
            output.status,
            last.unwrap_or("")
        ));
    } else if !output.status.success() && r.failures.is_empty() {
        r.failures.push(format!(
            "fuzz/{kind}/{name}: the replay failed ({})",
            output.status
        ));
    }
}

/// Replays every target's folder of `kind`; prints each target's slowest input
/// (`slowest <kind> <target>: <time> <file>`, which scripts/fuzz.sh reads).
fn replay(kind: &str) -> (usize, Vec<String>) {
    let mut count = 0;
    let mut failures = Vec::new();
    for t in targets::TARGETS {
        let r = replay_folder(kind, t.name);
        count += r.files;
        failures.extend(r.failures);
        if let Some((d, f)) = r.slowest {
            eprintln!("slowest {kind} {}: {d:.2?} {f}", t.name);
        }
    }
    (count, failures)
}

#[test]
fn fuzz_corpus_replays_without_panic_or_timeout() {
    if std::env::var(CHILD).is_ok() {
        return;
    }
    let (count, failures) = replay("corpus");
    assert!(count > 0, "no corpus files under fuzz/corpus");
    assert!(
        failures.is_empty(),
        "{} corpus inputs fail:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn fuzz_regressions_replay_without_panic_or_timeout() {
    if std::env::var(CHILD).is_ok() {
        return;
    }
    let (count, failures) = replay("regressions");
    assert!(
        failures.is_empty(),
        "{} of the saved crashes fail again:\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!("{count} saved crashes replayed");
}

/// Every target has a seeded corpus and a cargo-fuzz binary that runs it, and every corpus or
/// regression folder belongs to a target (a folder no target reads would never be replayed).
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
