//! An advisory lock on an output, so that two runs never write one log,
//! progress file or folder at once. The lock is a file beside the output
//! (`x.jsonl` -> `x.jsonl.lock`) locked with the system's advisory lock and
//! holding the holder's process id; it is removed when the lock is
//! released, and a lock whose holder died is free (the system releases it
//! with the process).

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Why an output could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error("{} is being written by another vorocage run{}; wait for it to finish, or choose another output", target.display(), pid.map_or(String::new(), |p| format!(" (pid {p})")))]
    Held {
        target: PathBuf,
        /// The holder's process id, as it wrote it in the lock file.
        pid: Option<u32>,
    },
    #[error("{}: cannot lock: {source}", lock.display())]
    Io {
        lock: PathBuf,
        source: std::io::Error,
    },
}

/// A held lock on an output; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct OutputLock {
    file: File,
    path: PathBuf,
}

/// The lock file of `target`.
pub fn lock_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

impl OutputLock {
    /// Locks `target`: at once, or refused naming the holder when another
    /// run holds it; with `wait`, blocks until the holder is done.
    pub fn acquire(target: &Path, wait: bool) -> Result<OutputLock, LockError> {
        let path = lock_path(target);
        let io = |source| LockError::Io {
            lock: path.clone(),
            source,
        };
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io)?;
            if wait {
                file.lock().map_err(io)?;
            } else if let Err(e) = file.try_lock() {
                return match e {
                    std::fs::TryLockError::WouldBlock => Err(LockError::Held {
                        target: target.to_path_buf(),
                        pid: holder(&mut file),
                    }),
                    std::fs::TryLockError::Error(e) => Err(io(e)),
                };
            }
            // The holder before us removes the file as it lets go: a lock
            // taken on a file no longer at the path locks nothing, so try
            // again on the path's own file.
            if !same_file(&file, &path) {
                continue;
            }
            file.set_len(0).map_err(io)?;
            file.rewind().map_err(io)?;
            writeln!(file, "{}", std::process::id()).map_err(io)?;
            return Ok(OutputLock { file, path });
        }
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still held, so that no other run holds a file
        // that is about to disappear; the lock goes with the file handle.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// The process id a lock file holds, if it says one.
fn holder(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.take(32).read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// Whether `file` is the file now at `path`.
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_naming_the_holder_until_the_first_is_gone() {
        let dir = std::env::temp_dir().join(format!("vorocage-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("e.jsonl");
        let first = OutputLock::acquire(&target, false).unwrap();
        assert!(lock_path(&target).exists());
        let e = OutputLock::acquire(&target, false).unwrap_err();
        let pid = std::process::id();
        assert!(matches!(e, LockError::Held { pid: Some(p), .. } if p == pid));
        assert!(e.to_string().contains(&format!("(pid {pid})")), "{e}");
        // A waiting run gets the lock once the first lets go.
        let waiter = {
            let target = target.clone();
            std::thread::spawn(move || OutputLock::acquire(&target, true).map(drop))
        };
        std::thread::sleep(std::time::Duration::from_millis(50));
        drop(first);
        waiter.join().unwrap().unwrap();
        assert!(!lock_path(&target).exists());
        let again = OutputLock::acquire(&target, false).unwrap();
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
