//! The shared cache of prepared beds, keyed by everything that shapes a bed and its
//! seed. Several jobs (threads or processes, as in a cluster job array) can use one
//! cache at once: a job that finds a bed being prepared waits for it (an advisory
//! `flock` on `KEY.lock`, released by the kernel if its holder dies), and files are
//! written to temporary names, synced and renamed into place, contacts before
//! grains, then a check file with both files' counts and hashes: a bed whose files
//! do not match it (cut short, changed, or never checked) is prepared again, with a
//! warning that says why.

use crate::io::common::{check_settled, Progress};
use crate::io::error::{BedFileError, IoError, IoResult};
use crate::io::files::{contacts_path, read_bed, read_contacts, write_bed, write_contacts};
use crate::io::locks::FileLock;
use crate::orchestration::error::{StudyError, StudyResult};
use crate::orchestration::manifest::with_default_overlap_limit;
use indicatif::MultiProgress;
use std::path::{Path, PathBuf};
use tetherdem::bed::{prep_time_bound, prepare_bed_until};
use tetherdem::math::hash::StateHasher;
use tetherdem::{ContactRecord, GrainRecord, Scenario};
use thiserror::Error;

/// A bed's grains and the tangential histories of their contacts.
pub type Bed = (Vec<GrainRecord>, Vec<ContactRecord>);

/// The cache key of a bed: everything that shapes it, and its seed. The overlap
/// limit (`time_step.max_overlap_ratio`) is left out (taken at its default): it
/// only stops a preparation and shapes no bed, so a run with the limit raised
/// starts from the same cached bed.
pub fn bed_key(s: &Scenario) -> String {
    let time_step = with_default_overlap_limit(&s.time_step);
    let parts = serde_json::to_string(&(
        tetherdem::bed::REVISION,
        &s.grains,
        &s.groove,
        &s.bed,
        &s.gravity_m_s2,
        &s.pairs.grain_grain,
        &s.pairs.grain_wall,
        &time_step,
    ))
    .unwrap_or_default();
    let mut h = StateHasher::new();
    h.bytes(parts.as_bytes());
    // The name's first word, kept to letters, digits, `_` and `-` (validation
    // refuses names that could leave the cache; this keeps any other out too).
    let word: String = s
        .name
        .split_whitespace()
        .next()
        .unwrap_or("bed")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!(
        "bed_{}_seed{}_{:016x}",
        if word.is_empty() { "bed" } else { &word },
        s.bed.seed,
        h.finish()
    )
}

/// The cached bed file of scenario `s` in `cache`.
pub fn bed_path(cache: &Path, s: &Scenario) -> PathBuf {
    cache.join(format!("{}.csv", bed_key(s)))
}

/// What a cached bed's sidecar (`KEY.check.json`) records of its two files, written
/// after both: a bed whose files do not match it was cut short or changed, and is
/// not used.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct BedCheck {
    /// Grains in the bed file.
    grains: usize,
    /// Contacts in the contacts file.
    contacts: usize,
    /// FNV-1a hashes of the two files' bytes, in hex.
    bed_hash: String,
    contacts_hash: String,
}

/// The sidecar of cached bed `path`.
fn check_path(path: &Path) -> PathBuf {
    path.with_extension("check.json")
}

fn file_hash(path: &Path) -> IoResult<String> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    Ok(crate::io::files::FileDigest::of(&bytes).hash)
}

/// Why a cached bed is not used.
#[derive(Debug, Error)]
enum Stale {
    #[error("it has no check file (grain count and hashes)")]
    NoCheckFile,
    #[error("its check file is unreadable: {0}")]
    UnreadableCheck(serde_json::Error),
    #[error(transparent)]
    Unreadable(#[from] IoError),
    #[error(transparent)]
    Bed(#[from] BedFileError),
    #[error("{} is missing", .0.display())]
    NoContacts(PathBuf),
    #[error("it holds {} grains and {} contacts (hashes {}, {}) where its check file says {} and {} ({}, {})",
        .got.grains, .got.contacts, .got.bed_hash, .got.contacts_hash,
        .want.grains, .want.contacts, .want.bed_hash, .want.contacts_hash)]
    Differs {
        got: Box<BedCheck>,
        want: Box<BedCheck>,
    },
    #[error("{}: {why}", path.display())]
    Contacts { path: PathBuf, why: String },
}

/// The cached bed at `path`: None when there is none, an error saying why when its
/// files are there but fail their check (cut short, changed, or without a sidecar).
fn read_cached(path: &Path, s: &Scenario) -> Option<Result<Bed, Stale>> {
    if !path.exists() {
        return None;
    }
    let cp = contacts_path(path);
    let check = || -> Result<Bed, Stale> {
        let text = std::fs::read_to_string(check_path(path)).map_err(|_| Stale::NoCheckFile)?;
        let want: BedCheck = serde_json::from_str(&text).map_err(Stale::UnreadableCheck)?;
        let grains = read_bed(path)?;
        let contacts = read_contacts(path)?.ok_or_else(|| Stale::NoContacts(cp.clone()))?;
        let got = BedCheck {
            grains: grains.len(),
            contacts: contacts.len(),
            bed_hash: file_hash(path)?,
            contacts_hash: file_hash(&cp)?,
        };
        if got != want {
            return Err(Stale::Differs {
                got: Box::new(got),
                want: Box::new(want),
            });
        }
        tetherdem::bed::check_contacts(s, &grains, &contacts).map_err(|why| Stale::Contacts {
            path: cp.clone(),
            why: why.to_string(),
        })?;
        Ok((grains, contacts))
    };
    Some(check())
}

/// Writes the sidecar of the cached bed `path` (its files already in place).
fn write_check(path: &Path, grains: usize, contacts: usize) -> IoResult<()> {
    let c = BedCheck {
        grains,
        contacts,
        bed_hash: file_hash(path)?,
        contacts_hash: file_hash(&contacts_path(path))?,
    };
    let text = serde_json::to_string_pretty(&c)?;
    crate::io::files::write_atomically(&check_path(path), text.as_bytes(), None)
}

/// The bed of scenario `s` (its seed in `s.bed.seed`): from `cache` if there, else
/// prepared (with a progress bar labelled `label`) and cached.
pub fn load_or_prepare(
    cache: &Path,
    s: &Scenario,
    mp: Option<&MultiProgress>,
    label: &str,
) -> StudyResult<Bed> {
    let path = bed_path(cache, s);
    if let Some(Ok(b)) = read_cached(&path, s) {
        return Ok(b);
    }
    crate::io::common::check_bed_size(s)?;
    std::fs::create_dir_all(cache).map_err(|e| IoError::file(cache, e))?;
    let _lock = FileLock::acquire(&path.with_extension("lock"), || {
        eprintln!(
            "{label}: waiting for another job preparing {}",
            path.display()
        )
    })?;
    // Another job may have finished it while this one waited; a bed that fails its
    // check is prepared again.
    match read_cached(&path, s) {
        Some(Ok(b)) => return Ok(b),
        Some(Err(why)) => eprintln!(
            "{label}: warning: the cached bed {} is not used: {why}; preparing it again",
            path.display()
        ),
        None => {}
    }
    let mut pb = Progress::new(mp, prep_time_bound(s), label);
    let b = prepare_bed_until(s, &mut |t| {
        pb.set(t, None);
        crate::io::signals::requested().is_none()
    })
    .map_err(|e| {
        pb.abandon();
        StudyError::Shard(format!(
            "{label}: {e} (nothing cached; the next job prepares it again)"
        ))
    })?;
    pb.finish();
    // Preparation is deterministic and the key holds `bed.max_settle_time_s`, so a
    // bed that did not come to rest in time is cached too (with a warning):
    // preparing it again would give the same bed.
    check_settled(&b, s, label);
    write_contacts(&contacts_path(&path), &b.contacts).map_err(IoError::from)?;
    write_bed(&path, &b.grains).map_err(IoError::from)?;
    write_check(&path, b.grains.len(), b.contacts.len())?;
    Ok((b.grains, b.contacts))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The overlap limit does not change a bed's key (it shapes no bed), the
    /// time step and the seed do.
    #[test]
    fn the_overlap_limit_leaves_the_bed_key_alone() {
        let s = Scenario::preset(tetherdem::Scale::Surrogate);
        let key = bed_key(&s);
        let mut higher = s.clone();
        higher.time_step.max_overlap_ratio = 0.5;
        println!("{key}; limit 50 %: {}", bed_key(&higher));
        assert_eq!(bed_key(&higher), key);
        let mut finer = s.clone();
        finer.time_step.rayleigh_fraction *= 0.5;
        assert_ne!(bed_key(&finer), key, "the time step shapes the bed");
        let mut other = s;
        other.bed.seed += 1;
        assert_ne!(bed_key(&other), key, "the seed shapes the bed");
    }
}
