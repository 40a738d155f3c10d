//! The shared cache of prepared beds, keyed by everything that shapes a bed and its
//! seed. Several jobs (threads or processes, as in a cluster job array) can use one
//! cache at once: a job that finds a bed being prepared waits for it (an advisory
//! `flock` on `KEY.lock`, released by the kernel if its holder dies), and files are
//! written to temporary names, synced and renamed into place, contacts before
//! grains, so a bed file that exists is whole and has its contacts beside it.

use crate::common::{check_settled, CliResult, Progress};
use indicatif::MultiProgress;
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use tetherdem::bed::{prep_time_bound, prepare_bed};
use tetherdem::hash::StateHasher;
use tetherdem::io::{contacts_path, read_bed, read_contacts, write_bed, write_contacts};
use tetherdem::{ContactRecord, GrainRecord, Scenario};

/// A bed's grains and the tangential histories of their contacts.
pub type Bed = (Vec<GrainRecord>, Vec<ContactRecord>);

/// The cache key of a bed: everything that shapes it, and its seed.
pub fn bed_key(s: &Scenario) -> String {
    let parts = serde_json::to_string(&(
        tetherdem::bed::REVISION,
        &s.grains,
        &s.groove,
        &s.bed,
        &s.gravity_m_s2,
        &s.pairs.grain_grain,
        &s.pairs.grain_wall,
        &s.time_step,
    ))
    .unwrap_or_default();
    let mut h = StateHasher::new();
    h.bytes(parts.as_bytes());
    format!(
        "bed_{}_seed{}_{:016x}",
        s.name.split_whitespace().next().unwrap_or("bed"),
        s.bed.seed,
        h.finish()
    )
}

/// The cached bed file of scenario `s` in `cache`.
pub fn bed_path(cache: &Path, s: &Scenario) -> PathBuf {
    cache.join(format!("{}.csv", bed_key(s)))
}

fn read_cached(path: &Path) -> Option<Bed> {
    match (read_bed(path), read_contacts(path)) {
        (Ok(b), Ok(Some(c))) => Some((b, c)),
        _ => None,
    }
}

/// An exclusive advisory lock on a file, held until dropped.
struct FileLock(std::fs::File);

impl FileLock {
    /// Locks `path` (created if missing), calling `waiting` first if another holder
    /// has it.
    fn acquire(path: &Path, waiting: impl FnOnce()) -> CliResult<FileLock> {
        let f = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let fd = f.as_raw_fd();
        // SAFETY: flock on a descriptor we own.
        if unsafe { libc::flock(fd, libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            waiting();
            // SAFETY: as above; blocks until the holder releases (or dies).
            if unsafe { libc::flock(fd, libc::LOCK_EX) } != 0 {
                return Err(format!(
                    "{}: cannot lock: {}",
                    path.display(),
                    std::io::Error::last_os_error()
                ));
            }
        }
        Ok(FileLock(f))
    }
}

impl Drop for FileLock {
    fn drop(&mut self) {
        // SAFETY: unlocking a descriptor we own (closing it would do the same).
        unsafe { libc::flock(self.0.as_raw_fd(), libc::LOCK_UN) };
    }
}

/// The bed of scenario `s` (its seed in `s.bed.seed`): from `cache` if there, else
/// prepared (with a progress bar labelled `label`) and cached.
pub fn load_or_prepare(
    cache: &Path,
    s: &Scenario,
    mp: Option<&MultiProgress>,
    label: &str,
) -> CliResult<Bed> {
    let path = bed_path(cache, s);
    if let Some(b) = read_cached(&path) {
        return Ok(b);
    }
    std::fs::create_dir_all(cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let _lock = FileLock::acquire(&path.with_extension("lock"), || {
        eprintln!(
            "{label}: waiting for another job preparing {}",
            path.display()
        )
    })?;
    // Another job may have finished it while this one waited.
    if let Some(b) = read_cached(&path) {
        return Ok(b);
    }
    let mut pb = Progress::new(mp, prep_time_bound(s), label);
    let b = prepare_bed(s, &mut |t| pb.set(t, None)).map_err(|e| e.to_string())?;
    pb.finish();
    // Preparation is deterministic and the key holds `bed.max_settle_time_s`, so a
    // bed that did not come to rest in time is cached too (with a warning):
    // preparing it again would give the same bed.
    check_settled(&b, s, label);
    write_contacts(&contacts_path(&path), &b.contacts).map_err(|e| e.to_string())?;
    write_bed(&path, &b.grains).map_err(|e| e.to_string())?;
    Ok((b.grains, b.contacts))
}
