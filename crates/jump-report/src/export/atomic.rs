//! Atomic file writes: a reader sees either the old file or the whole new one, never a torn write.
//!
//! The bytes go to a temporary file in the destination's directory (so the final rename stays on
//! one file system), are flushed to disk with `sync_all`, and the temporary file is renamed over
//! the destination. The directory is then synced (best effort) so the rename itself survives a
//! crash. Errors name the path and the operation that failed.

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Counter that makes temporary names unique among threads of one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The error inside the [`io::Error`] returned by [`write_atomic`]: which step failed on which
/// path, and why. Its `Display` reads e.g.
/// `cannot create temporary file runs/x/.result.json.tmp.123.0: Permission denied (os error 13)`.
///
/// The returned `io::Error` keeps the original [`io::ErrorKind`], so callers can still match on
/// the kind; `err.get_ref()` and a downcast give this struct back.
#[derive(Debug)]
pub struct AtomicWriteError {
    /// What was being done, e.g. `"rename"`.
    pub op: &'static str,
    /// The path the operation was applied to.
    pub path: PathBuf,
    /// The underlying error.
    pub source: io::Error,
}

impl fmt::Display for AtomicWriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot {} {}: {}", self.op, self.path.display(), self.source)
    }
}

// The cause is already part of the message; `source()` stays `None` so that an error chain
// printer does not show it twice.
impl std::error::Error for AtomicWriteError {}

fn ctx(op: &'static str, path: &Path, source: io::Error) -> io::Error {
    io::Error::new(
        source.kind(),
        AtomicWriteError {
            op,
            path: path.to_path_buf(),
            source,
        },
    )
}

/// Removes the temporary file on drop unless disarmed (after a successful rename).
struct TempGuard<'a> {
    path: &'a Path,
    armed: bool,
}

impl Drop for TempGuard<'_> {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(self.path);
        }
    }
}

/// Writes `bytes` to `path` atomically, replacing any existing file.
///
/// Steps: create `.<name>.tmp.<pid>.<counter>` next to `path` (exclusively), `write_all`,
/// `sync_all`, rename it over `path`, then sync the directory (errors ignored: not every
/// platform or file system allows it). On failure the temporary file is removed and the
/// destination is left as it was. The parent directory must already exist.
///
/// Errors are [`io::Error`]s of the original kind whose message (an [`AtomicWriteError`])
/// names the step and the path.
pub fn write_atomic(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    let path = path.as_ref();
    let bytes = bytes.as_ref();
    let file_name = path.file_name().ok_or_else(|| {
        ctx(
            "write",
            path,
            io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name"),
        )
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };

    // Find a free temporary name; `create_new` makes the choice race-free.
    let pid = std::process::id();
    let mut attempts = 0u32;
    let (tmp_path, mut file) = loop {
        attempts += 1;
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut name = std::ffi::OsString::from(".");
        name.push(file_name);
        name.push(format!(".tmp.{pid}.{n}"));
        let candidate = dir.join(name);
        match OpenOptions::new().write(true).create_new(true).open(&candidate) {
            Ok(f) => break (candidate, f),
            // A leftover from a crashed process with the same pid: try the next counter.
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempts < 1000 => continue,
            Err(e) => return Err(ctx("create temporary file", &candidate, e)),
        }
    };
    let mut guard = TempGuard {
        path: &tmp_path,
        armed: true,
    };

    file.write_all(bytes).map_err(|e| ctx("write", &tmp_path, e))?;
    file.sync_all().map_err(|e| ctx("sync", &tmp_path, e))?;
    drop(file);

    fs::rename(&tmp_path, path).map_err(|e| {
        ctx(
            "rename temporary file onto",
            path,
            io::Error::new(e.kind(), format!("{e} (from {})", tmp_path.display())),
        )
    })?;
    guard.armed = false;

    // Make the rename durable. Opening a directory for reading works on Unix; elsewhere this
    // fails harmlessly.
    if let Ok(d) = File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Is `name` a temporary file of [`write_atomic`] (`.<name>.tmp.<pid>.<counter>`)?
fn is_temp_name(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    let mut parts = rest.rsplitn(4, '.');
    let (Some(n), Some(pid), Some("tmp"), Some(base)) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return false;
    };
    !base.is_empty()
        && !n.is_empty()
        && !pid.is_empty()
        && n.bytes().all(|b| b.is_ascii_digit())
        && pid.bytes().all(|b| b.is_ascii_digit())
}

/// Removes the temporary files that [`write_atomic`] left in `dir` when its process was killed
/// between creating and renaming them, and returns their paths. Call it only while holding the
/// folder's [`crate::export::RunLock`], when no other process writes there. Files of the lock's
/// own protocol (`.lock.*`) are left alone. Errors are ignored (best effort).
pub fn remove_leftover_temp_files(dir: &Path) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    let Ok(entries) = fs::read_dir(dir) else {
        return removed;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let is_file = e.file_type().is_ok_and(|t| t.is_file());
        if is_file && !name.starts_with(".lock.") && is_temp_name(&name) && fs::remove_file(e.path()).is_ok()
        {
            removed.push(e.path());
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let d = std::env::temp_dir().join(format!("jump-atomic-test-{tag}-{}-{n}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_new_file() {
        let d = temp_dir("new");
        let p = d.join("result.json");
        write_atomic(&p, b"{\"a\":1}\n").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"{\"a\":1}\n");
        assert_eq!(entries(&d), vec!["result.json".to_string()]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn overwrites_existing_file_and_leaves_no_temp() {
        let d = temp_dir("over");
        let p = d.join("trajectory.csv");
        fs::write(&p, "old contents that are longer than the new ones").unwrap();
        write_atomic(&p, "new").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "new");
        write_atomic(&p, "").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "");
        assert_eq!(entries(&d), vec!["trajectory.csv".to_string()]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn many_threads_write_the_same_file() {
        let d = temp_dir("threads");
        let p = d.join("x.txt");
        std::thread::scope(|s| {
            for i in 0..8 {
                let p = &p;
                s.spawn(move || write_atomic(p, format!("writer {i}")).unwrap());
            }
        });
        let got = fs::read_to_string(&p).unwrap();
        assert!(got.starts_with("writer "), "{got}");
        assert_eq!(entries(&d), vec!["x.txt".to_string()]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn error_names_the_path_and_leaves_nothing() {
        let d = temp_dir("err");
        let p = d.join("missing-subdir").join("f.txt");
        let err = write_atomic(&p, "x").unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::NotFound);
        let msg = err.to_string();
        assert!(msg.contains("missing-subdir"), "{msg}");
        assert!(err
            .get_ref()
            .and_then(|e| e.downcast_ref::<AtomicWriteError>())
            .is_some());

        // Renaming onto a non-empty directory fails; the temp file must be cleaned up.
        let target = d.join("occupied");
        fs::create_dir(&target).unwrap();
        fs::write(target.join("inner"), "x").unwrap();
        let err = write_atomic(&target, "x").unwrap_err();
        assert!(err.to_string().contains("occupied"), "{err}");
        assert_eq!(entries(&d), vec!["occupied".to_string()]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn leftover_temp_files_are_recognised_and_removed() {
        assert!(is_temp_name(".result.json.tmp.123.0"));
        assert!(is_temp_name(".a.tmp.1.22"));
        for n in [
            "result.json",
            ".lock",
            ".tmp.1.2",
            ".result.json.tmp.x.0",
            ".result.json.tmp.1.",
            ".result.json.tmp.1",
            "result.json.tmp.1.2",
        ] {
            assert!(!is_temp_name(n), "{n}");
        }
        let d = temp_dir("leftover");
        fs::write(d.join(".result.json.tmp.4242.7"), "half").unwrap();
        fs::write(d.join(".lock.tmp.4242.1"), "lock staging").unwrap();
        fs::write(d.join("result.json"), "{}").unwrap();
        let removed = remove_leftover_temp_files(&d);
        assert_eq!(removed, vec![d.join(".result.json.tmp.4242.7")]);
        assert_eq!(
            entries(&d),
            vec![".lock.tmp.4242.1".to_string(), "result.json".to_string()]
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn rejects_path_without_file_name() {
        let err = write_atomic(Path::new("/"), "x").unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
    }
}
