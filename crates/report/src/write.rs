//! Atomic file output.
//!
//! A file is written to a temporary sibling (`.<name>.tmp.<pid>.<n>`), flushed to disk, renamed
//! over the target and its directory is synced: readers see the old file or the new one, never a
//! part. A tree of files goes to a staging directory beside the target, renamed into place once
//! complete; on any error the staging directory is removed.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use thiserror::Error;

/// Why output could not be written; each variant names the path.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WriteError {
    /// An operating-system call failed.
    #[error("cannot {operation} {path}: {source}")]
    Io {
        /// What was being done, e.g. `"create"`, `"rename to target"`.
        operation: &'static str,
        /// The path concerned.
        path: PathBuf,
        /// The system error.
        source: io::Error,
    },
    /// The output directory exists and is not empty, and `force` was not given.
    #[error("output directory {path} exists and is not empty; allowed: a new or empty directory, or force")]
    DirectoryNotEmpty {
        /// The output directory.
        path: PathBuf,
    },
    /// The output path exists and is not a directory.
    #[error("output path {path} exists and is not a directory")]
    NotADirectory {
        /// The output path.
        path: PathBuf,
    },
    /// A file path of the tree is not a plain relative path inside the directory.
    #[error("file path {path} is not allowed: {reason}")]
    InvalidRelativePath {
        /// The offending relative path.
        path: PathBuf,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// Two files of the tree have the same path.
    #[error("file path {path} appears more than once")]
    DuplicatePath {
        /// The repeated relative path.
        path: PathBuf,
    },
}

fn io_error<'a>(
    operation: &'static str,
    path: &'a Path,
) -> impl FnOnce(io::Error) -> WriteError + 'a {
    move |source| WriteError::Io {
        operation,
        path: path.to_path_buf(),
        source,
    }
}

/// A process-unique suffix for temporary names.
fn unique_suffix() -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    format!(
        "{}.{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

/// Writes `bytes` to `path` atomically; the parent directory must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let file_name = path
        .file_name()
        .ok_or_else(|| WriteError::InvalidRelativePath {
            path: path.to_path_buf(),
            reason: "it has no file name",
        })?;
    let parent = parent_dir(path);
    let temporary = parent.join(format!(
        ".{}.tmp.{}",
        file_name.to_string_lossy(),
        unique_suffix()
    ));
    let result = write_synced(&temporary, bytes)
        .and_then(|()| fs::rename(&temporary, path).map_err(io_error("rename to target", path)))
        .and_then(|()| sync_dir(parent));
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// The directory holding `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(io_error("create", path))?;
    file.write_all(bytes).map_err(io_error("write", path))?;
    file.sync_all().map_err(io_error("sync", path))
}

fn sync_dir(dir: &Path) -> Result<(), WriteError> {
    File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io_error("sync directory", dir))
}

/// Writes `files` (paths relative to `dir`, with sub-folders created as needed) under `dir`.
///
/// `dir` must not exist, or be empty, unless `force`; with `force` the files are written into the
/// existing directory one by one, each atomically, and other files there are left alone.
/// Otherwise the whole tree is built in a staging directory beside `dir` and renamed into place,
/// so on error nothing is left. Relative paths must be plain (no `..`, no root) and distinct.
pub fn write_tree<P: AsRef<Path>, B: AsRef<[u8]>>(
    dir: &Path,
    files: &[(P, B)],
    force: bool,
) -> Result<(), WriteError> {
    check_relative_paths(files.iter().map(|(p, _)| p.as_ref()))?;
    let is_empty = match fs::read_dir(dir) {
        Ok(mut entries) => entries.next().is_none(),
        Err(e) if e.kind() == io::ErrorKind::NotFound => true,
        Err(_) if dir.exists() && !dir.is_dir() => {
            return Err(WriteError::NotADirectory {
                path: dir.to_path_buf(),
            })
        }
        Err(e) => return Err(io_error("read directory", dir)(e)),
    };
    if !is_empty && !force {
        return Err(WriteError::DirectoryNotEmpty {
            path: dir.to_path_buf(),
        });
    }
    if !is_empty {
        return write_files(dir, files);
    }
    let parent = parent_dir(dir);
    fs::create_dir_all(parent).map_err(io_error("create directory", parent))?;
    let dir_name = dir
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy());
    let staging = parent.join(format!(".{dir_name}.staging.{}", unique_suffix()));
    let result = fs::create_dir(&staging)
        .map_err(io_error("create directory", &staging))
        .and_then(|()| write_files(&staging, files))
        .and_then(|()| {
            fs::rename(&staging, dir).map_err(io_error("rename staging directory to", dir))
        })
        .and_then(|()| sync_dir(parent));
    if result.is_err() {
        let _ = fs::remove_dir_all(&staging);
    }
    result
}

fn write_files<P: AsRef<Path>, B: AsRef<[u8]>>(
    dir: &Path,
    files: &[(P, B)],
) -> Result<(), WriteError> {
    for (relative, bytes) in files {
        let path = dir.join(relative.as_ref());
        let parent = parent_dir(&path);
        fs::create_dir_all(parent).map_err(io_error("create directory", parent))?;
        write_atomic(&path, bytes.as_ref())?;
    }
    Ok(())
}

fn check_relative_paths<'a>(paths: impl Iterator<Item = &'a Path>) -> Result<(), WriteError> {
    let mut seen = std::collections::BTreeSet::new();
    for path in paths {
        let invalid = |reason| WriteError::InvalidRelativePath {
            path: path.to_path_buf(),
            reason,
        };
        if path.as_os_str().is_empty() {
            return Err(invalid("it is empty"));
        }
        for component in path.components() {
            match component {
                Component::Normal(_) | Component::CurDir => {}
                Component::ParentDir => return Err(invalid("it contains `..`")),
                Component::RootDir | Component::Prefix(_) => return Err(invalid("it is absolute")),
            }
        }
        if !seen.insert(path.components().collect::<PathBuf>()) {
            return Err(WriteError::DuplicatePath {
                path: path.to_path_buf(),
            });
        }
    }
    Ok(())
}
