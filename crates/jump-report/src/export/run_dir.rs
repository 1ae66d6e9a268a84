//! Run folders: choosing a fresh name, creating it safely, and a lock so that two `jump`
//! processes never write into the same folder at once.
//!
//! The lock is the operating system's advisory lock ([`File::try_lock`]) on `<dir>/.lock`,
//! held as long as the [`RunLock`] lives. The operating system releases it when its process
//! ends however it ends, so a dead holder never blocks: a killed run leaves the file behind
//! and the next run simply locks it again (and says so, see [`RunLock::note`]). The file holds
//! the holder's pid (`pid=N`) for the messages; it is removed when the lock is released.

use std::fmt;
use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Name of the lock file inside a run folder.
pub const LOCK_FILE_NAME: &str = ".lock";

// ---------------------------------------------------------------------------------------------
// Choosing and creating the folder
// ---------------------------------------------------------------------------------------------

fn numbered(base: &Path, stem: &str, n: u64) -> PathBuf {
    if n <= 1 {
        base.join(stem)
    } else {
        base.join(format!("{stem}-{n}"))
    }
}

/// Creates and returns the first free folder among `base/stem`, `base/stem-2`, ...; `base` is
/// created if needed. Each candidate is made with a single `create_dir`, so two processes
/// starting together get different folders.
pub fn create_unique_run_dir(base: &Path, stem: &str) -> Result<PathBuf, RunDirError> {
    fs::create_dir_all(base).map_err(|e| RunDirError::io("create", base, e))?;
    let mut n = 1;
    loop {
        let p = numbered(base, stem, n);
        match fs::create_dir(&p) {
            Ok(()) => return Ok(p),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && n < 1_000_000 => n += 1,
            Err(e) => return Err(RunDirError::io("create", &p, e)),
        }
    }
}

/// Creates the run folder `path` (and its parents). An existing empty folder is accepted. An
/// existing non-empty folder is refused with [`RunDirError::NotEmpty`] unless `force`, in which
/// case it is reused as is: nothing is deleted, files the new run writes replace the old ones,
/// files it does not write stay.
pub fn create_run_dir(path: &Path, force: bool) -> Result<(), RunDirError> {
    match fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            let mut rd = fs::read_dir(path).map_err(|e| RunDirError::io("read", path, e))?;
            let empty = rd.next().is_none();
            if empty || force {
                Ok(())
            } else {
                Err(RunDirError::NotEmpty {
                    path: path.to_path_buf(),
                })
            }
        }
        Ok(_) => Err(RunDirError::NotADirectory {
            path: path.to_path_buf(),
        }),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            fs::create_dir_all(path).map_err(|e| RunDirError::io("create", path, e))
        }
        Err(e) => Err(RunDirError::io("inspect", path, e)),
    }
}

/// Why a run folder could not be chosen or created.
#[derive(Debug)]
pub enum RunDirError {
    /// The folder exists and holds files, and `force` was not given.
    NotEmpty {
        /// The folder.
        path: PathBuf,
    },
    /// Something that is not a folder is in the way.
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// A file-system operation failed.
    Io {
        /// What was being done, e.g. `"create"`.
        op: &'static str,
        /// The path it was done to.
        path: PathBuf,
        /// The underlying error.
        source: io::Error,
    },
}

impl RunDirError {
    fn io(op: &'static str, path: &Path, source: io::Error) -> Self {
        RunDirError::Io {
            op,
            path: path.to_path_buf(),
            source,
        }
    }
}

impl fmt::Display for RunDirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunDirError::NotEmpty { path } => write!(
                f,
                "run folder {} already exists and is not empty; reuse it (`force`) or choose \
                 another folder",
                path.display()
            ),
            RunDirError::NotADirectory { path } => write!(
                f,
                "{} exists and is not a folder; choose another folder",
                path.display()
            ),
            RunDirError::Io { op, path, .. } => {
                write!(f, "cannot {op} run folder {}", path.display())
            }
        }
    }
}

impl std::error::Error for RunDirError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunDirError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The lock
// ---------------------------------------------------------------------------------------------

/// An exclusive claim on a run folder: the advisory lock on `<dir>/.lock`, held until dropped,
/// which removes the file and releases the lock.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
    file: File,
    note: Option<String>,
}

/// Why a run folder could not be locked.
#[derive(Debug)]
pub enum LockError {
    /// Another process holds the lock.
    Held {
        /// The pid written in the lock file, if it could be read.
        pid: Option<u32>,
        /// The run folder.
        dir: PathBuf,
        /// The lock file.
        lock: PathBuf,
    },
    /// A file-system operation on the lock failed.
    Io {
        /// What was being done.
        op: &'static str,
        /// The path.
        path: PathBuf,
        /// The underlying error.
        source: io::Error,
    },
}

impl fmt::Display for LockError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LockError::Held {
                pid: Some(pid), dir, ..
            } => write!(
                f,
                "run folder {} is in use by another jump process (pid {pid}); wait for it to \
                 finish or choose another --out",
                dir.display()
            ),
            LockError::Held { pid: None, dir, lock } => write!(
                f,
                "run folder {} is in use by another jump process (it holds the lock on {}); \
                 wait for it to finish or choose another --out",
                dir.display(),
                lock.display()
            ),
            LockError::Io { op, path, .. } => write!(f, "cannot {op} lock file {}", path.display()),
        }
    }
}

impl std::error::Error for LockError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LockError::Io { source, .. } => Some(source),
            LockError::Held { .. } => None,
        }
    }
}

fn lock_io(op: &'static str, path: &Path, source: io::Error) -> LockError {
    LockError::Io {
        op,
        path: path.to_path_buf(),
        source,
    }
}

/// The pid in the text of a lock file (`pid=N` on a line of its own).
fn parse_pid(text: &str) -> Option<u32> {
    text.lines()
        .filter_map(|l| l.split_once('='))
        .find(|(k, _)| k.trim() == "pid")
        .and_then(|(_, v)| v.trim().parse().ok())
}

fn read_all(file: &mut File) -> io::Result<String> {
    let mut text = String::new();
    file.rewind()?;
    file.read_to_string(&mut text)?;
    Ok(text)
}

/// Whether `path` still names the file `file` is open on. The holder removes the file before
/// it releases the lock, so a process that opened the file just before and locked it just
/// after holds the lock of a removed file: it must see that and try again.
#[cfg(unix)]
fn names_file(path: &Path, file: &File) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (fs::metadata(path), file.metadata()) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Whether `path` still exists (the file identity cannot be compared on this platform without
/// extra dependencies).
#[cfg(not(unix))]
fn names_file(path: &Path, _file: &File) -> bool {
    path.exists()
}

impl RunLock {
    /// Locks the run folder `dir` (which must exist) through `dir/.lock`.
    ///
    /// A lock file left by a process that ended without releasing it (killed) is locked
    /// again, and [`RunLock::note`] says so; a lock held by a running process, including
    /// this one, gives [`LockError::Held`] naming the pid and the folder.
    pub fn acquire(dir: &Path) -> Result<RunLock, LockError> {
        let path = dir.join(LOCK_FILE_NAME);
        for _attempt in 0..8 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| lock_io("open", &path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let pid = read_all(&mut file).ok().as_deref().and_then(parse_pid);
                    return Err(LockError::Held {
                        pid,
                        dir: dir.to_path_buf(),
                        lock: path,
                    });
                }
                Err(TryLockError::Error(e)) => return Err(lock_io("lock", &path, e)),
            }
            if !names_file(&path, &file) {
                continue; // Its holder removed it as we locked it: try again.
            }
            let previous = read_all(&mut file).map_err(|e| lock_io("read", &path, e))?;
            let note = (!previous.trim().is_empty()).then(|| {
                let who = parse_pid(&previous).map_or("a process".to_string(), |p| format!("pid {p}"));
                format!(
                    "took over a stale lock in {} ({who} ended without releasing it)",
                    dir.display()
                )
            });
            let written = (|| {
                file.set_len(0)?;
                file.rewind()?;
                file.write_all(format!("pid={}\n", std::process::id()).as_bytes())?;
                file.sync_all()
            })();
            written.map_err(|e| lock_io("write", &path, e))?;
            return Ok(RunLock { path, file, note });
        }
        Err(LockError::Held {
            pid: None,
            dir: dir.to_path_buf(),
            lock: path,
        })
    }

    /// A message for the user if a stale lock was taken over, e.g.
    /// `took over a stale lock in runs/x (pid 4242 ended without releasing it)`.
    pub fn note(&self) -> Option<&str> {
        self.note.as_deref()
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Remove the file while it is still locked (and only if it is still ours); closing
        // `self.file` afterwards releases the lock.
        if names_file(&self.path, &self.file) {
            let _ = fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    static COUNTER: AtomicU64 = AtomicU64::new(0);

    fn temp_dir(tag: &str) -> PathBuf {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let d = std::env::temp_dir().join(format!("jump-rundir-test-{tag}-{}-{n}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn create_unique_makes_distinct_folders() {
        let d = temp_dir("unique");
        let base = d.join("runs");
        let a = create_unique_run_dir(&base, "human").unwrap();
        let b = create_unique_run_dir(&base, "human").unwrap();
        assert_eq!(a, base.join("human"));
        assert_eq!(b, base.join("human-2"));
        assert!(a.is_dir() && b.is_dir());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn create_refuses_non_empty_without_force() {
        let d = temp_dir("create");
        let run = d.join("a").join("b");
        create_run_dir(&run, false).unwrap();
        assert!(run.is_dir());
        create_run_dir(&run, false).unwrap(); // empty: fine
        fs::write(run.join("result.json"), "{}").unwrap();
        let err = create_run_dir(&run, false).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, RunDirError::NotEmpty { .. }));
        // A library error names no command-line flag (the CLI adds them).
        assert!(msg.contains("`force`") && !msg.contains("--"), "{msg}");
        create_run_dir(&run, true).unwrap();
        assert!(run.join("result.json").exists(), "force must not delete");
        let file = d.join("plain");
        fs::write(&file, "x").unwrap();
        assert!(matches!(
            create_run_dir(&file, true),
            Err(RunDirError::NotADirectory { .. })
        ));
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn fresh_lock_is_created_and_removed_on_drop() {
        let d = temp_dir("fresh");
        let lock = RunLock::acquire(&d).unwrap();
        assert!(lock.note().is_none());
        let text = fs::read_to_string(d.join(LOCK_FILE_NAME)).unwrap();
        assert_eq!(parse_pid(&text), Some(std::process::id()));
        drop(lock);
        assert!(!d.join(LOCK_FILE_NAME).exists());
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        // And it can be taken again.
        drop(RunLock::acquire(&d).unwrap());
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn held_lock_is_refused_even_for_the_same_process() {
        let d = temp_dir("live");
        let first = RunLock::acquire(&d).unwrap();
        let err = RunLock::acquire(&d).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(&std::process::id().to_string()),
            "message names the pid: {msg}"
        );
        assert!(msg.contains(&d.display().to_string()), "names the folder: {msg}");
        assert!(matches!(err, LockError::Held { pid: Some(_), .. }));
        // The refused attempt must not have disturbed the holder's lock.
        assert!(d.join(LOCK_FILE_NAME).exists());
        assert!(matches!(RunLock::acquire(&d), Err(LockError::Held { .. })));
        drop(first);
        assert!(!d.join(LOCK_FILE_NAME).exists());
        RunLock::acquire(&d).unwrap();
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn lock_file_left_by_a_dead_holder_is_taken_over() {
        // What a killed run leaves: the file with its pid (here in the format of earlier
        // versions, which also wrote start_ticks and token), and no lock on it.
        let d = temp_dir("stale");
        fs::write(
            d.join(LOCK_FILE_NAME),
            "pid=2147483000\nstart_ticks=1\ntoken=old\n",
        )
        .unwrap();
        let lock = RunLock::acquire(&d).unwrap();
        let note = lock.note().expect("a takeover note");
        assert!(note.contains("2147483000") && note.contains("stale"), "{note}");
        let text = fs::read_to_string(d.join(LOCK_FILE_NAME)).unwrap();
        assert_eq!(text, format!("pid={}\n", std::process::id()));
        drop(lock);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        // An empty or unreadable file is taken over too.
        fs::write(d.join(LOCK_FILE_NAME), "").unwrap();
        assert!(RunLock::acquire(&d).unwrap().note().is_none());
        fs::write(d.join(LOCK_FILE_NAME), "garbage").unwrap();
        assert!(RunLock::acquire(&d)
            .unwrap()
            .note()
            .unwrap()
            .contains("a process"));
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn drop_does_not_remove_someone_elses_lock_file() {
        let d = temp_dir("foreign");
        let lock = RunLock::acquire(&d).unwrap();
        // Someone removed our file and another process made a new one.
        fs::remove_file(d.join(LOCK_FILE_NAME)).unwrap();
        fs::write(d.join(LOCK_FILE_NAME), "pid=1\n").unwrap();
        drop(lock);
        assert_eq!(fs::read_to_string(d.join(LOCK_FILE_NAME)).unwrap(), "pid=1\n");
        fs::remove_dir_all(&d).unwrap();
    }
}
