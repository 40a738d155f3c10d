//! One run of the study (one operating condition on the bed of one seed) as a
//! self-contained, resumable job in its own folder: its time series `oc{N}.csv`, its
//! bounce and wall events `events.csv`, a `manifest.json` saying what it is and how far it got, and while it runs a
//! `checkpoint.bin` it can be resumed from, byte for byte.

use super::checkpoint::{read_checkpoint, write_checkpoint};
use super::manifest::*;
use crate::io::common::Progress;
use crate::io::error::IoError;
use crate::io::files::write_hashed;
use crate::io::locks::FileLock;
use crate::io::signals::{self, Signal};
use crate::orchestration::bed_cache::load_or_prepare;
use crate::orchestration::error::{StudyError, StudyResult};
use crate::orchestration::recording;
use crate::reports::vtk;
use indicatif::MultiProgress;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tetherdem::study::golden::PHYSICS_REVISION;
use tetherdem::study::replay::Recorder;
use tetherdem::study::run::Run;
use tetherdem::Scenario;

/// One shard to run: condition `oc` on the bed of `seed`, in `dir`.
#[derive(Clone, Debug)]
pub struct Shard {
    /// Its folder.
    pub dir: PathBuf,
    /// Operating condition.
    pub oc: u8,
    /// Bed seed.
    pub seed: u64,
    /// The study's options.
    pub options: StudyOptions,
    /// Folder of its ParaView frames, if it writes them.
    pub vtk_dir: Option<PathBuf>,
}

impl Shard {
    /// "OC2 seed 1".
    pub fn label(&self) -> String {
        format!("OC{} seed {}", self.oc, self.seed)
    }
}

/// How a shard's session ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ended {
    /// It finished (now or before).
    Done,
    /// It stopped with this error; its rows up to the last good output are kept.
    Failed(String),
    /// A signal stopped it after a checkpoint.
    Interrupted(Signal),
}

/// Runs `shard` from its start, or with `resume` from its last checkpoint (from its
/// start if it has none; nothing if it is done). Its outputs go to its folder only
/// (and the bed, when prepared, to the shared cache).
pub fn run_shard(shard: &Shard, resume: bool, mp: Option<&MultiProgress>) -> StudyResult<Ended> {
    let dir = &shard.dir;
    std::fs::create_dir_all(dir).map_err(|e| IoError::file(dir, e))?;
    // Held until the shard ends; the kernel drops it if this job dies.
    let _lock = FileLock::job(dir)?;
    let s = shard.options.scenario(shard.oc, shard.seed)?;
    let mut m = Manifest::start(shard, &s);
    if resume {
        if let Ok(p) = Manifest::read(dir) {
            if m.carry_on_from(&p, dir)? {
                eprintln!("{}: already done in {}", shard.label(), dir.display());
                return Ok(Ended::Done);
            }
        }
    }
    let clock = WallClock::new(m.wall_s);
    let started = match start_run(shard, &s, &mut m, resume, mp) {
        Ok(started) => started,
        Err(e) => {
            let Some(sig) = signals::requested() else {
                return Err(e);
            };
            m.status = Status::Interrupted;
            m.wall_s = clock.total();
            m.write(dir)?;
            eprintln!(
                "{}: stopped by {} before its first step ({e}); resume with: tetherdem paper --resume {}",
                shard.label(),
                sig.name(),
                dir.display()
            );
            return Ok(Ended::Interrupted(sig));
        }
    };
    let mut run = match started {
        Ok(run) => run,
        Err(e) => {
            m.status = Status::Failed;
            m.error = Some(e.to_string());
            m.wall_s = clock.total();
            m.write(dir)?;
            return Ok(Ended::Failed(e.to_string()));
        }
    };
    m.total_steps = run.total_steps;
    m.sync(&run);
    m.write(dir)?;
    let mut rec = match shard.options.record {
        true => Some(recording::recorder_for(dir, &run, resume)?),
        false => None,
    };
    let ended = step_to_the_end(shard, &s, &mut m, &mut run, &mut rec, &clock, mp)?;
    match (&mut rec, &ended) {
        (Some(r), None) => m.files.extend(recording::finish(dir, r, &run)?),
        (Some(r), Some(Ended::Failed(_))) => {
            m.files.extend([recording::save(dir, r)?]);
            m.write(dir)?;
        }
        _ => {}
    }
    match ended {
        Some(ended) => Ok(ended),
        None => finish(dir, &mut m, &run, &clock, None),
    }
}

/// Wall time of a shard over its sittings (s).
struct WallClock {
    before: f64,
    started: Instant,
}

impl WallClock {
    /// A clock that has `before` seconds from earlier sittings.
    fn new(before: f64) -> WallClock {
        WallClock {
            before,
            started: Instant::now(),
        }
    }

    /// The wall time so far, all sittings (s).
    fn total(&self) -> f64 {
        self.before + self.started.elapsed().as_secs_f64()
    }
}

impl Manifest {
    /// The manifest of `shard`'s run of scenario `s` as it starts.
    fn start(shard: &Shard, s: &Scenario) -> Manifest {
        Manifest {
            format: FORMAT,
            tetherdem_version: env!("CARGO_PKG_VERSION").into(),
            git_revision: git_revision(),
            physics_revision: PHYSICS_REVISION,
            oc: shard.oc,
            seed: shard.seed,
            scale: shard.options.scale,
            duration_s: s.duration_s,
            status: Status::Running,
            time_s: 0.0,
            steps: 0,
            total_steps: 0,
            wall_s: 0.0,
            error: None,
            awake_share: None,
            state_hash: None,
            events: None,
            tether_soil: None,
            peak_overlap: None,
            checkpoint: None,
            files: BTreeMap::new(),
            scenario_hash: scenario_hash(s),
            study_hash: study_hash(s),
            options: shard.options.clone(),
            vtk_dir: shard.vtk_dir.clone(),
            scenario: s.clone(),
        }
    }

    /// Takes over what the manifest `p` found in `dir` says of the sittings before
    /// (their wall time and checkpoint); whether that shard is done already. A shard
    /// of another scenario there is refused.
    fn carry_on_from(&mut self, p: &Manifest, dir: &Path) -> StudyResult<bool> {
        if p.scenario_hash != self.scenario_hash {
            return Err(StudyError::Refused(format!(
                "{}: the shard there is for another scenario (hash {}, this one {}): run it without --resume, or in another folder",
                dir.display(),
                p.scenario_hash,
                self.scenario_hash
            )));
        }
        if p.status == Status::Done && dir.join(self.csv_name()).exists() {
            return Ok(true);
        }
        self.wall_s = p.wall_s;
        self.checkpoint = p.checkpoint.clone();
        self.peak_overlap = p.peak_overlap;
        Ok(false)
    }

    /// How far `run` got: time, steps, awake share, events.
    fn sync(&mut self, run: &Run) {
        self.time_s = run.world.time_s();
        self.steps = run.world.steps();
        self.awake_share = run.world.sleep().rule.enabled.then(|| run.awake_summary());
        self.events = Some([run.events.summary(0), run.events.summary(1)]);
        self.tether_soil = run
            .world
            .tether()
            .is_some()
            .then(|| run.events.tether_summary());
    }
}

/// The shard's run: from its checkpoint when resuming and there is one, else fresh
/// on its bed (from the cache, or prepared); Err with the reason when the scenario
/// cannot start on that bed.
fn start_run(
    shard: &Shard,
    s: &Scenario,
    m: &mut Manifest,
    resume: bool,
    mp: Option<&MultiProgress>,
) -> StudyResult<Result<Run, IoError>> {
    let dir = &shard.dir;
    let checkpoint_path = dir.join(CHECKPOINT);
    if resume && checkpoint_path.exists() {
        let r = read_checkpoint(dir, m)?;
        eprintln!(
            "{}: resuming from the checkpoint at t = {:.3} s (step {})",
            shard.label(),
            r.world.time_s(),
            r.world.steps()
        );
        return Ok(Ok(r));
    }
    let _ = std::fs::remove_file(&checkpoint_path);
    m.checkpoint = None;
    m.peak_overlap = None;
    // A fresh start: the manifest is there before the bed, so a job stopped while
    // its bed is prepared leaves a shard that says so.
    m.write(dir)?;
    let (grains, contacts) = load_or_prepare(
        &shard.options.cache,
        s,
        mp,
        &format!("bed seed {}", shard.seed),
    )?;
    Ok(crate::io::common::prepared_run(s, &grains, &contacts, mp))
}

/// The shard's rows and events so far, each file replaced whole and listed with its
/// digest in the manifest (written after them).
fn write_rows(dir: &Path, m: &mut Manifest, run: &Run) -> StudyResult<()> {
    let name = m.csv_name();
    let d = write_hashed(&dir.join(&name), run.csv().as_bytes())?;
    m.files.insert(name, d);
    let d = write_hashed(&dir.join(EVENTS), run.events.csv().as_bytes())?;
    m.files.insert(EVENTS.into(), d);
    Ok(())
}

/// Steps `run` to its end, with ParaView frames and checkpoints when due; a signal
/// stops it after a checkpoint (Some(Interrupted)), an error that the step or a
/// frame meets ends it as failed (Some(Failed), its rows kept), the end gives None.
fn step_to_the_end(
    shard: &Shard,
    s: &Scenario,
    m: &mut Manifest,
    run: &mut Run,
    rec: &mut Option<Recorder>,
    clock: &WallClock,
    mp: Option<&MultiProgress>,
) -> StudyResult<Option<Ended>> {
    let (dir, label) = (&shard.dir, shard.label());
    let every = |t: Option<f64>| {
        t.filter(|t| *t > 0.0)
            .map(|t| ((t / run.world.dt()).round() as u64).max(1))
    };
    let checkpoint_steps = every(Some(shard.options.checkpoint_every_s));
    let vtk_steps = every(
        shard
            .options
            .vtk_every_s
            .filter(|_| shard.vtk_dir.is_some()),
    );
    let mut pb = Progress::new(mp, s.duration_s, &label);
    while !run.finished() {
        if let (Some(n), Some(vdir)) = (vtk_steps, &shard.vtk_dir) {
            if run.world.steps() % n == 0 {
                let frame = (run.world.steps() / n) as usize;
                if let Err(e) =
                    vtk::write_frame(vdir, &format!("oc{}", shard.oc), frame, &run.world)
                {
                    pb.finish();
                    return finish(dir, m, run, clock, Some(format!("{}: {e}", vdir.display())))
                        .map(Some);
                }
            }
        }
        if let Err(e) = run.step() {
            pb.finish();
            return finish(dir, m, run, clock, Some(e.to_string())).map(Some);
        }
        let w = &run.world;
        m.peak_overlap =
            PeakOverlap::raise(m.peak_overlap, w.stats().max_overlap_ratio, w.time_s());
        if let Some(r) = rec.as_mut().filter(|r| r.due(&run.world)) {
            r.record(&run.world);
        }
        if run.world.steps() % 200 == 0 {
            let w = &run.world;
            pb.set(
                w.time_s(),
                w.sleep().rule.enabled.then(|| w.awake_fraction()),
            );
        }
        let stop = signals::requested();
        let due = checkpoint_steps.is_some_and(|n| run.world.steps() % n == 0);
        if (due || stop.is_some()) && !run.finished() {
            // The recording first: one ahead of the checkpoint is cut back to it on
            // resuming, one behind it could not record on.
            let saved = match rec {
                Some(r) => recording::save(dir, r).map(|f| m.files.extend([f])),
                None => Ok(()),
            }
            .and_then(|_| save_checkpoint(dir, m, run, clock));
            if let Err(e) = saved {
                // The shard stops as failed (its last good checkpoint and rows kept,
                // so a resume goes on from there), saying why.
                pb.abandon();
                m.status = Status::Failed;
                m.error = Some(format!(
                    "{e} (the last good checkpoint and rows are kept: free the space or lift the limit, then resume)"
                ));
                m.wall_s = clock.total();
                let _ = m.write(dir);
                return Err(e);
            }
        }
        if let Some(sig) = stop {
            if !run.finished() {
                pb.abandon();
                m.status = Status::Interrupted;
                m.write(dir)?;
                eprintln!(
                    "{label}: stopped by {} at t = {:.3} s; checkpoint and rows so far in {}; resume with: tetherdem paper --resume {}",
                    sig.name(),
                    run.world.time_s(),
                    dir.display(),
                    dir.display()
                );
                return Ok(Some(Ended::Interrupted(sig)));
            }
        }
    }
    pb.finish();
    Ok(None)
}

/// A checkpoint of `run` now, with its rows and the manifest that points at it.
fn save_checkpoint(dir: &Path, m: &mut Manifest, run: &Run, clock: &WallClock) -> StudyResult<()> {
    let t0 = Instant::now();
    let bytes = write_checkpoint(dir, run, &m.scenario_hash)?;
    m.checkpoint = Some(CheckpointInfo {
        time_s: run.world.time_s(),
        steps: run.world.steps(),
        bytes,
        write_s: t0.elapsed().as_secs_f64(),
    });
    write_rows(dir, m, run)?;
    m.sync(run);
    m.wall_s = clock.total();
    m.write(dir)
}

/// The end of the shard: its rows, and its manifest done (with the state hash; the
/// checkpoint goes) or failed with `error` (its rows up to the last good output kept).
fn finish(
    dir: &Path,
    m: &mut Manifest,
    run: &Run,
    clock: &WallClock,
    error: Option<String>,
) -> StudyResult<Ended> {
    write_rows(dir, m, run)?;
    m.sync(run);
    m.wall_s = clock.total();
    match error {
        Some(e) => {
            m.status = Status::Failed;
            m.error = Some(format!("{e} (rows up to the last good output kept)"));
            m.write(dir)?;
            Ok(Ended::Failed(e))
        }
        None => {
            m.status = Status::Done;
            m.state_hash = Some(format!("{:016x}", run.world.state_hash()));
            m.write(dir)?;
            let _ = std::fs::remove_file(dir.join(CHECKPOINT));
            Ok(Ended::Done)
        }
    }
}
