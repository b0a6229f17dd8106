//! Reading a user's file: the one function every reader uses (model, pose, scenario and
//! measurement files; motion readers with their own cap), and the rule that resolves a name that
//! may be a built-in or a file.
//!
//! - Only regular files are read: a directory, FIFO, socket or device (`/dev/zero`) is refused
//!   before it is opened, so nothing blocks and nothing grows without bound.
//! - At most `cap` bytes are read; a larger file is refused with the cap in the message.
//! - A missing file, a symbolic link loop and a permission error are told apart.

use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The cap on a text file a person writes (model, pose, state, scenario, measurement file):
/// 64 MiB, far above any real one (the built-in models are about 20 KiB).
pub const TEXT_CAP: u64 = 64 * 1024 * 1024;

/// The cap on a recorded file (motion, marker and results files: `.mot`/`.sto`, BVH, C3D,
/// TRC, a results folder's files): 2 GiB, above an hour of full-body capture at 1 kHz.
pub const DATA_CAP: u64 = 2 * 1024 * 1024 * 1024;

/// Why a user's file cannot be read. The message does not repeat the file name: the reader's
/// error names it.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ReadError {
    /// Nothing of that name.
    #[error("no such file")]
    NotFound,
    /// A symbolic link that leads, directly or not, back to itself (ELOOP).
    #[error("a symbolic link loop (too many levels of symbolic links)")]
    SymlinkLoop,
    /// The file exists but may not be read.
    #[error("permission denied")]
    PermissionDenied,
    /// A directory, FIFO, socket or device.
    #[error("{what}, not a regular file (soma reads only regular files)")]
    NotRegular {
        /// `a directory`, `a FIFO (named pipe)`, `a device`, ...
        what: &'static str,
    },
    /// Larger than the cap.
    #[error("the file is larger than the {} cap for this kind of file", size_text(*.cap))]
    TooLarge {
        /// The cap, bytes.
        cap: u64,
    },
    /// Not UTF-8 text.
    #[error("not UTF-8 text (byte {offset} is not valid UTF-8)")]
    NotUtf8 {
        /// The 0-based byte offset of the first invalid byte.
        offset: usize,
    },
    /// Any other operating-system error.
    #[error("{0}")]
    Other(String),
}

/// `64 MiB`, `512 KiB`, `100 bytes`.
pub fn size_text(bytes: u64) -> String {
    const MIB: u64 = 1024 * 1024;
    if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else if bytes >= 1024 && bytes.is_multiple_of(1024) {
        format!("{} KiB", bytes / 1024)
    } else {
        format!("{bytes} bytes")
    }
}

fn from_io(e: &std::io::Error) -> ReadError {
    #[cfg(target_os = "linux")]
    const ELOOP: i32 = 40;
    #[cfg(any(target_os = "macos", target_os = "ios", target_os = "freebsd"))]
    const ELOOP: i32 = 62;
    #[cfg(not(any(
        target_os = "linux",
        target_os = "macos",
        target_os = "ios",
        target_os = "freebsd"
    )))]
    const ELOOP: i32 = -1;
    if e.raw_os_error() == Some(ELOOP) {
        return ReadError::SymlinkLoop;
    }
    match e.kind() {
        std::io::ErrorKind::NotFound => ReadError::NotFound,
        std::io::ErrorKind::PermissionDenied => ReadError::PermissionDenied,
        _ => ReadError::Other(e.to_string()),
    }
}

fn check_regular(meta: &std::fs::Metadata) -> Result<(), ReadError> {
    if meta.is_file() {
        return Ok(());
    }
    let ft = meta.file_type();
    let what = if ft.is_dir() {
        "a directory"
    } else {
        kind_of_special(&ft)
    };
    Err(ReadError::NotRegular { what })
}

#[cfg(unix)]
fn kind_of_special(ft: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_fifo() {
        "a FIFO (named pipe)"
    } else if ft.is_socket() {
        "a socket"
    } else if ft.is_char_device() || ft.is_block_device() {
        "a device"
    } else {
        "not a regular file"
    }
}

#[cfg(not(unix))]
fn kind_of_special(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

/// Read a regular file of at most `cap` bytes. Symbolic links are followed.
pub fn read_bytes(path: &Path, cap: u64) -> Result<Vec<u8>, ReadError> {
    // The type is checked before opening: opening a FIFO would block until a writer comes.
    let meta = std::fs::metadata(path).map_err(|e| from_io(&e))?;
    check_regular(&meta)?;
    if meta.len() > cap {
        return Err(ReadError::TooLarge { cap });
    }
    let file = std::fs::File::open(path).map_err(|e| from_io(&e))?;
    // The file may have been replaced between the two calls: check what was opened.
    check_regular(&file.metadata().map_err(|e| from_io(&e))?)?;
    let mut out = Vec::with_capacity(meta.len() as usize);
    file.take(cap.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(|e| from_io(&e))?;
    if out.len() as u64 > cap {
        return Err(ReadError::TooLarge { cap });
    }
    Ok(out)
}

/// Read a regular file of at most `cap` bytes as UTF-8 text (see [`read_bytes`]).
pub fn read_text(path: &Path, cap: u64) -> Result<String, ReadError> {
    String::from_utf8(read_bytes(path, cap)?).map_err(|e| ReadError::NotUtf8 {
        offset: e.utf8_error().valid_up_to(),
    })
}

/// The prefix that makes a name mean a built-in only: `builtin:fall`, `builtin:huston-male-50`.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// What a model or scenario argument names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source<'a> {
    /// A built-in, by the name after any `builtin:` prefix (not checked to exist).
    Builtin(&'a str),
    /// A file: the argument, relative to `dir` if one was given and the argument is relative.
    File(PathBuf),
}

/// The one resolution rule for a model or scenario argument:
/// - `builtin:NAME` means the built-in `NAME`, whatever files exist;
/// - a bare name is a file if a regular file of that name exists (following symbolic links);
/// - else the built-in of that name, if `is_builtin(name)`: a directory (e.g. the results
///   folder `fall` that `soma simulate --out fall` makes) does not shadow a built-in;
/// - else a file, so that reading it reports what is there (nothing, a loop, a directory).
///
/// A relative file name is taken relative to `dir` when one is given (a scenario's model is
/// found beside the scenario).
pub fn resolve_source<'a>(
    arg: &'a str,
    dir: Option<&Path>,
    is_builtin: impl Fn(&str) -> bool,
) -> Source<'a> {
    if let Some(name) = arg.strip_prefix(BUILTIN_PREFIX) {
        return Source::Builtin(name);
    }
    let path = match dir {
        Some(d) if Path::new(arg).is_relative() => d.join(arg),
        _ => PathBuf::from(arg),
    };
    if std::fs::metadata(&path).is_ok_and(|m| m.is_file()) {
        return Source::File(path);
    }
    if is_builtin(arg) {
        return Source::Builtin(arg);
    }
    Source::File(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("soma-read-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_regular_file_reads_whole() {
        let d = dir("regular");
        let f = d.join("a.toml");
        std::fs::write(&f, "name = \"x\"\n").unwrap();
        assert_eq!(read_text(&f, TEXT_CAP).unwrap(), "name = \"x\"\n");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn missing_file_is_no_such_file() {
        let e = read_text(Path::new("/nonexistent/soma/x.toml"), TEXT_CAP).unwrap_err();
        assert_eq!(e, ReadError::NotFound);
        assert_eq!(e.to_string(), "no such file");
    }

    #[test]
    fn directory_is_not_a_regular_file() {
        let d = dir("directory");
        let e = read_text(&d, TEXT_CAP).unwrap_err();
        assert_eq!(
            e,
            ReadError::NotRegular {
                what: "a directory"
            }
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn dev_zero_is_refused_without_reading() {
        let e = read_text(Path::new("/dev/zero"), TEXT_CAP).unwrap_err();
        assert_eq!(e, ReadError::NotRegular { what: "a device" });
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn fifo_is_refused_without_blocking() {
        let d = dir("fifo");
        let f = d.join("pipe.toml");
        let ok = std::process::Command::new("mkfifo")
            .arg(&f)
            .status()
            .is_ok_and(|s| s.success());
        if ok {
            let e = read_text(&f, TEXT_CAP).unwrap_err();
            assert_eq!(
                e,
                ReadError::NotRegular {
                    what: "a FIFO (named pipe)"
                }
            );
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn symlink_loop_is_not_no_such_file() {
        let d = dir("loop");
        let a = d.join("a.toml");
        let b = d.join("b.toml");
        std::os::unix::fs::symlink(&b, &a).unwrap();
        std::os::unix::fs::symlink(&a, &b).unwrap();
        let e = read_text(&a, TEXT_CAP).unwrap_err();
        assert_eq!(e, ReadError::SymlinkLoop);
        assert!(e.to_string().contains("symbolic link loop"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn file_over_the_cap_names_the_cap() {
        let d = dir("cap");
        let f = d.join("big.toml");
        std::fs::write(&f, vec![b'#'; 2049]).unwrap();
        let e = read_text(&f, 2048).unwrap_err();
        assert_eq!(e, ReadError::TooLarge { cap: 2048 });
        assert!(e.to_string().contains("2 KiB cap"), "{e}");
        assert_eq!(read_text(&f, 2049).unwrap().len(), 2049);
        assert_eq!(size_text(TEXT_CAP), "64 MiB");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn invalid_utf8_names_the_byte() {
        let d = dir("utf8");
        let f = d.join("bad.toml");
        std::fs::write(&f, b"ab\xffcd").unwrap();
        assert_eq!(
            read_text(&f, TEXT_CAP).unwrap_err(),
            ReadError::NotUtf8 { offset: 2 }
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn directory_does_not_shadow_a_builtin_but_a_file_does() {
        let d = dir("resolve");
        let fall_dir = d.join("fall");
        std::fs::create_dir_all(&fall_dir).unwrap();
        let arg = fall_dir.to_str().unwrap();
        let is = |n: &str| n == arg;
        assert_eq!(resolve_source(arg, None, is), Source::Builtin(arg));
        let file = d.join("drop");
        std::fs::write(&file, "x").unwrap();
        let farg = file.to_str().unwrap();
        assert_eq!(
            resolve_source(farg, None, |_| true),
            Source::File(file.clone())
        );
        assert_eq!(
            resolve_source("drop", Some(&d), |_| true),
            Source::File(file.clone())
        );
        assert_eq!(
            resolve_source("builtin:fall", None, |_| false),
            Source::Builtin("fall")
        );
        assert_eq!(
            resolve_source("no-such-thing", None, |_| false),
            Source::File(PathBuf::from("no-such-thing"))
        );
        let _ = std::fs::remove_dir_all(&d);
    }
}
