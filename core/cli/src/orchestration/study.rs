//! The study's machinery: its options and flags shared by `paper` and `sweep`, the
//! conditions and seeds it runs (`paper.json`), and running its shards, fresh or
//! resumed, a few at a time, then merging them (see [`crate::orchestration::merge`]).

use crate::io::error::IoError;
use crate::io::signals::{self, Signal};
use crate::orchestration::bed_cache::load_or_prepare;
use crate::orchestration::error::{StudyError, StudyResult};
use crate::orchestration::manifest::{Manifest, StudyOptions, CHECKPOINT, MANIFEST};
use crate::orchestration::merge::merge_expecting;
use crate::orchestration::pool::parallel;
use crate::orchestration::shard::{run_shard, Ended, Shard};
use clap::{Args, ValueEnum};
use indicatif::MultiProgress;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tetherdem::Scale;

/// Scale of the study.
#[derive(Clone, Copy, ValueEnum)]
pub enum ScaleArg {
    /// At most a few thousand grains (the default; see core/docs/command-line.md).
    Reduced,
    /// The model at full size, about 162,000 grains.
    Full,
    /// The page's live default: the reduced groove with a bed of 45 mm grains
    /// calibrated against the full bed's landing (core/docs/coarse-graining.md).
    Calibrated,
    /// The full bed at about a sixth of the cost: grains far from the detectors and
    /// the tether are frozen, and the grains are three times softer; an
    /// approximation (core/docs/surrogate.md).
    Surrogate,
}

impl From<ScaleArg> for Scale {
    fn from(s: ScaleArg) -> Scale {
        match s {
            ScaleArg::Reduced => Scale::Reduced,
            ScaleArg::Full => Scale::Full,
            ScaleArg::Calibrated => Scale::Calibrated,
            ScaleArg::Surrogate => Scale::Surrogate,
        }
    }
}

/// Checks `--seeds K` (1 to 100).
pub fn check_seeds(k: u64) -> StudyResult<()> {
    if k == 0 || k > 100 {
        return Err(StudyError::Refused(format!(
            "invalid --seeds {k}: allowed: 1 to 100"
        )));
    }
    Ok(())
}

/// The simulated time between checkpoints: `--checkpoint-every` if given (checked),
/// else 0.5 s at the full and surrogate scales and 5 s at the reduced and calibrated
/// ones.
pub fn checkpoint_every(scale: Scale, given: Option<f64>) -> StudyResult<f64> {
    let t = given.unwrap_or(match scale {
        Scale::Full | Scale::Surrogate => 0.5,
        Scale::Reduced | Scale::Calibrated => 5.0,
    });
    if !(t.is_finite() && t >= 0.0) {
        return Err(StudyError::Refused(format!(
            "invalid --checkpoint-every {t}: allowed: 0 (none) or more simulated seconds"
        )));
    }
    Ok(t)
}

/// The options of a study that `paper` and `sweep` share.
#[derive(Args, Clone)]
pub struct StudyFlags {
    /// Scale of the beds.
    #[arg(long, value_enum, default_value = "reduced")]
    scale: ScaleArg,
    /// Operating conditions to run, e.g. 1,2 or 1-6.
    #[arg(long, default_value = "1-6")]
    pub oc: String,
    /// Folder of prepared beds, keyed by their parameters and seed; several jobs can
    /// share it.
    #[arg(long, default_value = "out/bed-cache")]
    cache: PathBuf,
    /// Simulated duration (s), overriding the preset's 20 s.
    #[arg(long)]
    duration: Option<f64>,
    /// Parallel runs (default: the machine's cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Integrate every grain in every step (by default grains at rest sleep).
    #[arg(long)]
    no_sleep: bool,
    /// Simulated seconds between checkpoints, 0 for none (default: 0.5 s at full
    /// scale, 5 s at the reduced scale).
    #[arg(long)]
    checkpoint_every: Option<f64>,
}

impl StudyFlags {
    /// The parallel runs: `--jobs` (1 to 1024), or the machine's cores.
    pub fn workers(&self) -> StudyResult<usize> {
        match self.jobs {
            Some(j) if (1..=1024).contains(&j) => Ok(j),
            Some(j) => Err(StudyError::Refused(format!(
                "invalid --jobs {j}: allowed: 1 to 1024 parallel runs"
            ))),
            None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
        }
    }

    /// The flags among `given` (ids of options given on the command line) whose
    /// values differ from the study options `o` and conditions `ocs` that a resumed
    /// shard or study records, each as "--flag now (it was then)".
    pub fn conflicts(&self, given: &[String], o: &StudyOptions, ocs: &[u8]) -> Vec<String> {
        let mut out = Vec::new();
        let mut differs = |flag: &str, now: String, was: String| differs(&mut out, flag, now, was);
        for id in given {
            match id.as_str() {
                "scale" => differs(
                    "--scale",
                    Scale::from(self.scale).name().into(),
                    o.scale.name().into(),
                ),
                "oc" => differs(
                    "--oc",
                    parse_ocs(&self.oc).map_or(self.oc.clone(), |v| format!("{v:?}")),
                    format!("{ocs:?}"),
                ),
                "cache" => differs(
                    "--cache",
                    absolute(&self.cache).display().to_string(),
                    o.cache.display().to_string(),
                ),
                "duration" => differs(
                    "--duration",
                    seconds(self.duration, "the preset's"),
                    seconds(o.duration_s, "the preset's"),
                ),
                "no_sleep" => differs(
                    "--no-sleep",
                    self.no_sleep.to_string(),
                    o.no_sleep.to_string(),
                ),
                "checkpoint_every" => differs(
                    "--checkpoint-every",
                    checkpoint_every(o.scale, self.checkpoint_every)
                        .map_or("invalid".into(), |t| t.to_string()),
                    o.checkpoint_every_s.to_string(),
                ),
                _ => {}
            }
        }
        out
    }

    /// The study options these flags give (checked), with no scenario overrides and
    /// no ParaView frames.
    pub fn options(&self) -> StudyResult<StudyOptions> {
        let scale = Scale::from(self.scale);
        Ok(StudyOptions {
            scale,
            duration_s: self.duration,
            no_sleep: self.no_sleep,
            checkpoint_every_s: checkpoint_every(scale, self.checkpoint_every)?,
            vtk_every_s: None,
            cache: absolute(&self.cache),
            record: false,
            overrides: Vec::new(),
        })
    }
}

/// Adds "FLAG NOW (it was WAS)" to `out` when `now` and `was` differ: an option of a
/// resume that conflicts with what its manifest records.
pub fn differs(out: &mut Vec<String>, flag: &str, now: String, was: String) {
    if now != was {
        out.push(format!("{flag} {now} (it was {was})"));
    }
}

/// "3 s", or `none` when there is no value.
pub fn seconds(t: Option<f64>, none: &str) -> String {
    t.map_or(none.to_string(), |t| format!("{t} s"))
}

/// The study file of a `paper` output folder: what to run, for `--resume`.
pub const STUDY_FILE: &str = "paper.json";

/// `paper.json`: the options, conditions and seeds of a study.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Study {
    /// The options every run shares.
    pub options: StudyOptions,
    /// Operating conditions.
    pub ocs: Vec<u8>,
    /// Bed seeds.
    pub seeds: Vec<u64>,
}

impl Study {
    /// What a resume that asks for `new` changes in this study, as the option that
    /// differs (and both values), if anything: more seeds are allowed, nothing else.
    pub fn conflict(&self, new: &Study) -> Option<String> {
        let (a, b) = (&self.options, &new.options);
        let differs =
            |name: &str, was: String, now: String| Some(format!("{name}: it was {was}, now {now}"));
        if a.scale != b.scale {
            return differs("--scale", a.scale.name().into(), b.scale.name().into());
        }
        if a.duration_s != b.duration_s {
            return differs(
                "--duration",
                format!("{:?}", a.duration_s),
                format!("{:?}", b.duration_s),
            );
        }
        if a.no_sleep != b.no_sleep {
            return differs("--no-sleep", a.no_sleep.to_string(), b.no_sleep.to_string());
        }
        if a.checkpoint_every_s != b.checkpoint_every_s {
            return differs(
                "--checkpoint-every",
                a.checkpoint_every_s.to_string(),
                b.checkpoint_every_s.to_string(),
            );
        }
        if a.cache != b.cache {
            return differs(
                "--cache",
                a.cache.display().to_string(),
                b.cache.display().to_string(),
            );
        }
        if a.overrides != b.overrides {
            let show = |o: &[(String, serde_json::Value)]| {
                o.iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return differs("--set", show(&a.overrides), show(&b.overrides));
        }
        if self.ocs != new.ocs {
            return differs("--oc", format!("{:?}", self.ocs), format!("{:?}", new.ocs));
        }
        if !self.seeds.iter().all(|k| new.seeds.contains(k)) {
            return differs(
                "--seeds",
                self.seeds.len().to_string(),
                new.seeds.len().to_string(),
            );
        }
        None
    }

    /// Reads `dir/paper.json`.
    pub fn read(dir: &Path) -> StudyResult<Study> {
        let sp = dir.join(STUDY_FILE);
        let text = std::fs::read_to_string(&sp).map_err(|e| IoError::file(&sp, e))?;
        serde_json::from_str(&text)
            .map_err(|e| IoError::content(&sp, format!("not a tetherdem study file: {e}")).into())
    }
}

/// The conditions of `--oc`: numbers 1 to 6 as a list (1,2) or range (1-6).
pub fn parse_ocs(spec: &str) -> StudyResult<Vec<u8>> {
    let mut out = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || {
            StudyError::Refused(format!(
                "invalid --oc `{spec}`: allowed: numbers 1 to 6, as a list (1,2) or range (1-6)"
            ))
        };
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (
                a.trim().parse::<u8>().map_err(|_| bad())?,
                b.trim().parse::<u8>().map_err(|_| bad())?,
            ),
            None => {
                let v = part.parse::<u8>().map_err(|_| bad())?;
                (v, v)
            }
        };
        if a < 1 || b > 6 || a > b {
            return Err(bad());
        }
        out.extend(a..=b);
    }
    out.sort_unstable();
    out.dedup();
    if out.is_empty() {
        return Err(StudyError::Refused(format!(
            "invalid --oc `{spec}`: no condition selected"
        )));
    }
    Ok(out)
}

/// Writes `out/paper.json`, what `--resume out` runs.
pub fn write_study(out: &Path, study: &Study) -> StudyResult<()> {
    std::fs::create_dir_all(out).map_err(|e| IoError::file(out, e))?;
    let sp = out.join(STUDY_FILE);
    let text = serde_json::to_string_pretty(study)?;
    Ok(crate::io::files::write_atomically(
        &sp,
        text.as_bytes(),
        None,
    )?)
}

/// `path` made absolute against the working folder (manifests record it, and a
/// resumed job may start elsewhere).
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Continues the shard (a folder with `manifest.json`) or the study (with
/// `paper.json`) in `dir`.
pub fn resume(dir: &Path, workers: usize) -> StudyResult<()> {
    if dir.join(MANIFEST).exists() {
        let m = Manifest::read(dir)?;
        let shard = Shard {
            dir: dir.to_path_buf(),
            oc: m.oc,
            seed: m.seed,
            options: m.options,
            vtk_dir: m.vtk_dir,
        };
        return shard_job(&shard, true);
    }
    let sp = dir.join(STUDY_FILE);
    if sp.exists() {
        let _lock = crate::io::locks::FileLock::output(dir)?;
        return run_study(dir, &Study::read(dir)?, workers, true);
    }
    Err(StudyError::Shards(format!(
        "{}: nothing to resume: no {MANIFEST} (a shard) or {STUDY_FILE} (a study) there",
        dir.display()
    )))
}

/// Runs one shard on its own and reports how it ended; exits with 130 or 143 when a
/// signal stopped it.
pub fn shard_job(shard: &Shard, resume: bool) -> StudyResult<()> {
    let started = std::time::Instant::now();
    let ended = run_shard(shard, resume, None)?;
    let dir = shard.dir.display();
    match ended {
        Ended::Done => {
            let peak = Manifest::read(&shard.dir).ok().and_then(|m| m.peak_overlap);
            println!(
                "{} done ({:.1} s wall this session); outputs in {dir}: oc{}.csv, {MANIFEST}{}",
                shard.label(),
                started.elapsed().as_secs_f64(),
                shard.oc,
                peak.map_or(String::new(), |p| format!(
                    "; peak overlap {:.2}% of a radius at t = {:.3} s",
                    100.0 * p.ratio,
                    p.time_s
                ))
            );
            Ok(())
        }
        Ended::Failed(e) => Err(StudyError::Shard(format!(
            "{}: {e} (rows up to the last good output kept in {dir})",
            shard.label()
        ))),
        Ended::Interrupted(sig) => std::process::exit(sig.exit_code()),
    }
}

/// Runs (or with `resume`, continues) every shard of `study` in `out/runs/`, then
/// merges them into `out`. The caller holds `out`'s lock
/// ([`crate::io::locks::FileLock::output`]).
pub fn run_study(out: &Path, study: &Study, workers: usize, resume: bool) -> StudyResult<()> {
    let started = std::time::Instant::now();
    let mp = MultiProgress::new();
    let first_seed = study.seeds[0];
    let shards: Vec<Shard> = study
        .seeds
        .iter()
        .flat_map(|&seed| {
            study.ocs.iter().map(move |&oc| Shard {
                dir: out.join("runs").join(format!("oc{oc}-seed{seed}")),
                oc,
                seed,
                options: study.options.clone(),
                vtk_dir: study
                    .options
                    .vtk_every_s
                    .filter(|_| seed == first_seed)
                    .map(|_| out.join("vtk")),
            })
        })
        .collect();

    // Beds first, one per seed in parallel, for the shards that start from the bed.
    let starts_fresh = |s: &Shard| {
        !resume
            || !(s.dir.join(CHECKPOINT).exists()
                || Manifest::read(&s.dir)
                    .is_ok_and(|m| m.status == crate::orchestration::manifest::Status::Done))
    };
    let bed_seeds: Vec<u64> = study
        .seeds
        .iter()
        .copied()
        .filter(|&k| shards.iter().any(|s| s.seed == k && starts_fresh(s)))
        .collect();
    let beds = parallel(bed_seeds.len(), workers, |i| {
        let s = study.options.scenario(study.ocs[0], bed_seeds[i])?;
        load_or_prepare(
            &study.options.cache,
            &s,
            Some(&mp),
            &format!("bed seed {}", bed_seeds[i]),
        )
        .map(|_| ())
    });
    beds.into_iter().collect::<StudyResult<Vec<()>>>()?;

    // Runs: every (seed, condition), in parallel.
    let ended: Vec<StudyResult<Ended>> = parallel(shards.len(), workers, |i| {
        if let Some(sig) = signals::requested() {
            return Ok(Ended::Interrupted(sig));
        }
        run_shard(&shards[i], resume, Some(&mp))
    });
    let mut errors = Vec::new();
    let mut stopped: Option<Signal> = None;
    for (s, e) in shards.iter().zip(&ended) {
        match e {
            Err(e) => errors.push(format!("{}: {e}", s.label())),
            Ok(Ended::Interrupted(sig)) => stopped = Some(*sig),
            Ok(_) => {}
        }
    }
    let dirs: Vec<PathBuf> = shards
        .iter()
        .filter(|s| s.dir.join(MANIFEST).exists())
        .map(|s| s.dir.clone())
        .collect();
    let expected: Vec<(u8, u64)> = shards.iter().map(|s| (s.oc, s.seed)).collect();
    let report = merge_expecting(&dirs, out, &expected)?;
    let walls = shards
        .iter()
        .filter_map(|s| Manifest::read(&s.dir).ok())
        .map(|m| format!("{} {:.1} s", m.label(), m.wall_s))
        .collect::<Vec<_>>()
        .join(", ");
    println!(
        "{} runs in {:.1} s wall ({walls}); outputs in {}: oc*.csv, comparison.json, comparison.md, plots/{}, runs/ (one shard per run)",
        shards.len(),
        started.elapsed().as_secs_f64(),
        out.display(),
        if study.options.vtk_every_s.is_some() {
            ", vtk/"
        } else {
            ""
        }
    );
    if let Some(sig) = stopped {
        eprintln!(
            "stopped by {}: checkpoints and rows so far are in {}/runs; resume with: tetherdem paper --resume {}",
            sig.name(),
            out.display(),
            out.display()
        );
        std::process::exit(sig.exit_code());
    }
    errors.extend(report.into_result().err().map(|e| e.to_string()));
    if errors.is_empty() {
        Ok(())
    } else {
        Err(StudyError::Jobs(errors))
    }
}
