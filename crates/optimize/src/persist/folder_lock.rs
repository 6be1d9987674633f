//! The study-folder lock: an advisory `flock(2)` on `DIR/.lock`, held for a run's lifetime, so
//! that two processes (two array tasks, or a user starting the same study twice) never
//! interleave checkpoint writes in one folder.
//!
//! The kernel releases the lock when the holding process ends, however it ends (`kill -9`,
//! node reboot of a local disk, a Slurm job killed at its time limit), so a lock left by a
//! dead process never blocks a resume: the file stays, but nothing holds it. The file is never
//! deleted (deleting it would let two processes lock two different files of the same name).
//! It contains the holder's pid, host and start time, for the refusal message and
//! `optimize status`. On a cluster file system, `flock` works across nodes on NFS (Linux maps
//! it to NFS locks) and on Lustre mounted with `-o flock`.

use rustix::fs::{flock, FlockOperation};
use rustix::io::Errno;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Name of the lock file inside a study folder.
pub const LOCK_FILE: &str = ".lock";

/// How often and how long a busy lock is retried before refusing: `optimize status` holds a
/// shared lock for microseconds while it tests a folder, which must not refuse a starting run.
const RETRIES: u32 = 25;
const RETRY_PAUSE: Duration = Duration::from_millis(20);

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error("{path}: study folder in use by another optimize process ({holder}); wait for it to finish or stop it, or use another output folder")]
    Busy { path: String, holder: String },
    #[error("{path}: cannot lock the study folder: {reason}")]
    Io { path: String, reason: String },
}

/// An exclusive lock on a study folder, released when dropped (or when the process ends).
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
    #[cfg_attr(not(test), allow(dead_code))]
    path: PathBuf,
}

impl FolderLock {
    /// Locks `dir` (which must exist), retrying briefly, and records this process as holder.
    pub fn acquire(dir: &Path) -> Result<FolderLock, LockError> {
        let path = dir.join(LOCK_FILE);
        let io = |e: &dyn std::fmt::Display| LockError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| io(&e))?;
        let mut attempt = 0;
        loop {
            match flock(&file, FlockOperation::NonBlockingLockExclusive) {
                Ok(()) => break,
                Err(Errno::WOULDBLOCK) if attempt + 1 < RETRIES => {
                    attempt += 1;
                    std::thread::sleep(RETRY_PAUSE);
                }
                Err(Errno::WOULDBLOCK) => {
                    return Err(LockError::Busy {
                        path: path.display().to_string(),
                        holder: read_holder(&path),
                    })
                }
                Err(e) => return Err(io(&e)),
            }
        }
        file.set_len(0).map_err(|e| io(&e))?;
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        writeln!(
            file,
            "pid {} on {} since {}",
            std::process::id(),
            host_name(),
            utc(now)
        )
        .map_err(|e| io(&e))?;
        Ok(FolderLock { _file: file, path })
    }

    /// The lock file (for the tests).
    #[cfg(test)]
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// If a live process holds the lock of `dir`, its description (pid, host, start time).
/// Never creates the lock file.
pub fn holder(dir: &Path) -> Option<String> {
    let path = dir.join(LOCK_FILE);
    let file = File::open(&path).ok()?;
    match flock(&file, FlockOperation::NonBlockingLockShared) {
        Ok(()) => None, // unlocked (the shared lock is released when `file` is closed)
        Err(Errno::WOULDBLOCK) => Some(read_holder(&path)),
        Err(_) => None,
    }
}

fn read_holder(path: &Path) -> String {
    std::fs::read_to_string(path)
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "holder unknown".into())
}

fn host_name() -> String {
    rustix::system::uname()
        .nodename()
        .to_string_lossy()
        .into_owned()
}

/// `YYYY-MM-DDTHH:MM:SSZ` of a Unix time (days to civil date: H. Hinnant's algorithm).
fn utc(t: u64) -> String {
    let (days, s) = ((t / 86_400) as i64, t % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        s / 3600,
        s / 60 % 60,
        s % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("folder-lock-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn second_lock_is_refused_until_the_first_is_dropped() {
        let d = temp("second");
        let first = FolderLock::acquire(&d).unwrap();
        // flock locks belong to the open file description: a second open in the same process
        // conflicts like another process would.
        let err = FolderLock::acquire(&d).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("in use by another optimize process"), "{msg}");
        assert!(
            msg.contains(&format!("pid {}", std::process::id())),
            "{msg}"
        );
        assert!(holder(&d).is_some());
        drop(first);
        assert!(holder(&d).is_none());
        let again = FolderLock::acquire(&d).unwrap();
        assert!(again.path().ends_with(LOCK_FILE));
    }

    #[test]
    fn a_lock_file_left_behind_does_not_block() {
        let d = temp("stale");
        std::fs::write(
            d.join(LOCK_FILE),
            "pid 999999 on elsewhere since 1970-01-01T00:00:00Z\n",
        )
        .unwrap();
        assert!(holder(&d).is_none());
        let _lock = FolderLock::acquire(&d).unwrap();
        let text = std::fs::read_to_string(d.join(LOCK_FILE)).unwrap();
        assert!(
            text.starts_with(&format!("pid {} on ", std::process::id())),
            "{text}"
        );
    }

    #[test]
    fn utc_dates() {
        // Reference values: `date -u -d @T +%FT%TZ`.
        assert_eq!(utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_797_292_923), "2026-12-15T00:02:03Z");
    }

    #[test]
    fn holder_of_a_folder_without_lock_file_is_none_and_creates_nothing() {
        let d = temp("none");
        assert!(holder(&d).is_none());
        assert!(!d.join(LOCK_FILE).exists());
    }
}
