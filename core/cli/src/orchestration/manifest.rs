//! A shard's manifest (`manifest.json`): what the run is (its condition, seed, scale,
//! scenario and the build that ran it), how far it got, and the length and hash of
//! every file a later step reads; and the hashes that say which runs belong together.

use crate::io::error::IoError;
use crate::io::files::{write_atomically, FileDigest};
use crate::orchestration::error::StudyResult;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tetherdem::math::hash::StateHasher;
use tetherdem::params::TimeStepParams;
use tetherdem::study::events::{DetectorEvents, TetherSoil};
use tetherdem::{OperatingCondition, Scale, Scenario};

/// The events' file name in a shard folder.
pub const EVENTS: &str = "events.csv";
/// The manifest's file name in a shard folder.
pub const MANIFEST: &str = "manifest.json";
/// The checkpoint's file name in a shard folder.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// Version of the manifest and checkpoint layout (2: grain–wall candidates carry
/// the planes they are near; 3: the tether–soil columns of the samples, the
/// tether's soil force and the run's drape).
pub const FORMAT: u32 = 3;

/// The build: its version and, when built in a git checkout, its revision. A
/// checkpoint records it, but resumes under any build of the same physics revision
/// and checkpoint format (see [`tetherdem::study::golden::PHYSICS_HISTORY`]).
pub fn build_id() -> String {
    match git_revision() {
        Some(r) => format!("{} ({r})", env!("CARGO_PKG_VERSION")),
        None => env!("CARGO_PKG_VERSION").to_string(),
    }
}

/// The git revision the binary was built from, if known.
pub fn git_revision() -> Option<String> {
    Some(env!("TETHERDEM_GIT_REVISION").to_string()).filter(|r| !r.is_empty())
}

/// A 64-bit hash of a scenario's JSON text, in hex.
pub fn scenario_hash(s: &Scenario) -> String {
    let mut h = StateHasher::new();
    h.bytes(serde_json::to_string(s).unwrap_or_default().as_bytes());
    format!("{:016x}", h.finish())
}

/// The hash of what shards of one study share: the scenario with the condition's
/// speeds, tether, name and bed seed taken out. The overlap limit
/// (`time_step.max_overlap_ratio`) only stops a run and changes no state, so a run
/// let through with a higher limit belongs with its study: the hash takes the
/// default limit in its place, which keeps every earlier shard's hash.
pub fn study_hash(s: &Scenario) -> String {
    let mut c = s.clone();
    c.name.clear();
    c.bed.seed = 0;
    c.detectors.velocity_m_s = [0.0; 3];
    c.tether.enabled = false;
    c.time_step = with_default_overlap_limit(&c.time_step);
    scenario_hash(&c)
}

/// `t` with the overlap limit (`max_overlap_ratio`) at its default. The limit only
/// stops a run or a bed's preparation and changes no state, so the hashes of what
/// runs share (a study's, a cached bed's) take this in its place.
pub fn with_default_overlap_limit(t: &TimeStepParams) -> TimeStepParams {
    TimeStepParams {
        max_overlap_ratio: TimeStepParams::default().max_overlap_ratio,
        ..t.clone()
    }
}

/// The options of a study that every shard of it shares (recorded in manifests, so
/// that a shard resumes with them).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StudyOptions {
    /// Scale of the beds.
    pub scale: Scale,
    /// Simulated duration (s), when not the preset's.
    pub duration_s: Option<f64>,
    /// Whether sleeping is off.
    pub no_sleep: bool,
    /// Simulated time between checkpoints (s); 0 for none.
    pub checkpoint_every_s: f64,
    /// Simulated time between ParaView frames (s), for the first seed only.
    pub vtk_every_s: Option<f64>,
    /// Folder of prepared beds.
    pub cache: PathBuf,
    /// Whether each run records frames for the page's study replay (`paper
    /// --record`; see [`crate::orchestration::recording`]).
    #[serde(default)]
    pub record: bool,
    /// Scenario keys set on top of the preset (a sweep's grid point): dotted paths
    /// such as `tether.diameter_m`, with their values.
    #[serde(default)]
    pub overrides: Vec<(String, serde_json::Value)>,
}

impl StudyOptions {
    /// The scenario of condition `oc` on the bed of `seed`.
    pub fn scenario(&self, oc: u8, seed: u64) -> StudyResult<Scenario> {
        let mut s = Scenario::preset(self.scale);
        if let Some(d) = self.duration_s {
            s.duration_s = d;
        }
        if self.no_sleep {
            s.sleep.enabled = false;
        }
        s = crate::orchestration::overrides::with_overrides(&s, &self.overrides)?;
        s.bed.seed = seed;
        s.apply_condition(&OperatingCondition::get(oc)?);
        Ok(s)
    }
}

/// How far a shard got.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Running now, or killed without a word (SIGKILL, a crash): resume it.
    Running,
    /// Finished: its time series is complete.
    Done,
    /// Stopped by an error; its time series holds the rows up to the last good one.
    Failed,
    /// Stopped by SIGINT or SIGTERM after writing a checkpoint: resume it.
    Interrupted,
}

impl Status {
    /// Its name, as in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            Status::Running => "running",
            Status::Done => "done",
            Status::Failed => "failed",
            Status::Interrupted => "interrupted",
        }
    }
}

/// The last checkpoint of a shard.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct CheckpointInfo {
    /// Simulated time it holds (s).
    pub time_s: f64,
    /// Steps it holds.
    pub steps: u64,
    /// Its size (bytes).
    pub bytes: u64,
    /// Wall time to write it (s).
    pub write_s: f64,
}

/// The largest overlap a run met.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct PeakOverlap {
    /// Overlap over the smaller radius of the pair (0–1).
    pub ratio: f64,
    /// Simulated time of the step that met it (s).
    pub time_s: f64,
}

impl PeakOverlap {
    /// `peak` raised to `ratio` at `time_s` when that is larger (or the first).
    pub fn raise(peak: Option<PeakOverlap>, ratio: f64, time_s: f64) -> Option<PeakOverlap> {
        match peak {
            Some(p) if p.ratio >= ratio => Some(p),
            _ => Some(PeakOverlap { ratio, time_s }),
        }
    }
}

/// `manifest.json`: what a shard is, and how far it got.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    /// Layout version of manifests and checkpoints.
    pub format: u32,
    /// tetherdem's version.
    pub tetherdem_version: String,
    /// The git revision of the build, if known.
    pub git_revision: Option<String>,
    /// The physics revision of the build (see [`tetherdem::study::golden::PHYSICS_HISTORY`]).
    #[serde(default)]
    pub physics_revision: u32,
    /// Operating condition, 1 to 6.
    pub oc: u8,
    /// Bed seed.
    pub seed: u64,
    /// Scale of the study.
    pub scale: Scale,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// How far it got.
    pub status: Status,
    /// Simulated time reached (s).
    pub time_s: f64,
    /// Steps taken, of `total_steps`.
    pub steps: u64,
    /// Steps of the whole duration.
    pub total_steps: u64,
    /// Wall time of all its sessions (s).
    pub wall_s: f64,
    /// Why it failed.
    pub error: Option<String>,
    /// Share of the grains awake over its samples, min / median / max (0–1), when
    /// grains sleep.
    pub awake_share: Option<[f64; 3]>,
    /// Hash of the final state (hex), once done.
    pub state_hash: Option<String>,
    /// Each detector's bounces and wall contacts in brief (see `events.csv`).
    #[serde(default)]
    pub events: Option<[DetectorEvents; 2]>,
    /// The tether's contact with the soil in brief, when tethered.
    #[serde(default)]
    pub tether_soil: Option<TetherSoil>,
    /// The largest overlap of any contact over the steps taken (all sittings), and
    /// when: how near the run came to `time_step.max_overlap_ratio`. Absent in
    /// manifests of builds before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_overlap: Option<PeakOverlap>,
    /// The last checkpoint written, if any.
    pub checkpoint: Option<CheckpointInfo>,
    /// The files it wrote that later steps read (time series, events, recording,
    /// marks), by name, with their lengths and hashes: checked before use. Empty in
    /// manifests of builds before it.
    #[serde(default)]
    pub files: BTreeMap<String, FileDigest>,
    /// Hash of the scenario (hex).
    pub scenario_hash: String,
    /// Hash of what the shards of one study share (hex; see [`study_hash`]).
    pub study_hash: String,
    /// The study's options.
    pub options: StudyOptions,
    /// Folder of its ParaView frames, if it writes them.
    pub vtk_dir: Option<PathBuf>,
    /// The scenario.
    pub scenario: Scenario,
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> StudyResult<Manifest> {
        let p = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&p).map_err(|e| IoError::file(&p, e))?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| IoError::content(&p, format!("not a tetherdem shard manifest: {e}")))?;
        if m.format != FORMAT {
            return Err(IoError::content(
                &p,
                format!("manifest format {} (this build reads {FORMAT})", m.format),
            )
            .into());
        }
        Ok(m)
    }

    /// Writes `dir/manifest.json` atomically.
    pub fn write(&self, dir: &Path) -> StudyResult<()> {
        let text = serde_json::to_string_pretty(self)?;
        Ok(write_atomically(
            &dir.join(MANIFEST),
            text.as_bytes(),
            None,
        )?)
    }

    /// The time series' file name, `oc{N}.csv`.
    pub fn csv_name(&self) -> String {
        format!("oc{}.csv", self.oc)
    }

    /// "OC2 seed 1".
    pub fn label(&self) -> String {
        format!("OC{} seed {}", self.oc, self.seed)
    }

    /// The bytes of file `name` in shard folder `dir`, checked against the digest
    /// this manifest lists for it (a manifest of an older build lists none: then the
    /// file is read unchecked).
    pub fn read_listed(&self, dir: &Path, name: &str) -> StudyResult<Vec<u8>> {
        let p = dir.join(name);
        match self.files.get(name) {
            Some(d) => Ok(d.read_checked(&p)?),
            None => Ok(std::fs::read(&p).map_err(|e| IoError::file(&p, e))?),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The overlap limit only stops a run: a shard let through with a higher one
    /// belongs with its study; any input that changes the state does not.
    #[test]
    fn the_study_hash_ignores_the_overlap_limit_and_nothing_that_changes_the_state() {
        let s = Scenario::preset(Scale::Surrogate);
        let mut higher = s.clone();
        higher.time_step.max_overlap_ratio = 0.15;
        assert_eq!(study_hash(&s), study_hash(&higher));
        assert_ne!(scenario_hash(&s), scenario_hash(&higher));
        let mut softer = s.clone();
        softer.grains.material.youngs_modulus_pa *= 0.5;
        assert_ne!(study_hash(&s), study_hash(&softer));
    }
}
