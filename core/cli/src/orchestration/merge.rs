//! Merging finished shards into the study's comparison: check that they belong
//! together, load their samples and events, compute the metrics and findings per
//! comparison and seed, and write `comparison.json`, `comparison.md` and the plots.

use crate::io::error::{IoError, IoResult};
use crate::orchestration::comparison_json::{
    AxisCounts, ComparisonDoc, ComparisonEntry, EndTime, EndTimeEntry, FindingsDoc, Fraction,
    Fractions, MetricSet, PeakFalls, PerDetector, RunEntry, Variant,
};
use crate::orchestration::error::{StudyError, StudyResult};
use crate::orchestration::manifest::{study_hash, Manifest, Status, EVENTS, MANIFEST};
use crate::reports::plots;
use crate::reports::stats::{clopper_pearson, sign_test_p};
use std::path::{Path, PathBuf};
use tetherdem::study::comparison::PairComparison;
use tetherdem::study::findings::{peak_force_falls, Axis, Findings};
use tetherdem::study::metrics::Metrics;
use tetherdem::study::run::Sample;
use tetherdem::{OperatingCondition, COMPARISONS};

/// The shard folders in `dir`: itself if it has a manifest, else its subfolders
/// (and those of its `runs/`) that do, in name order.
pub fn find_shards(dir: &Path) -> StudyResult<Vec<PathBuf>> {
    if dir.join(MANIFEST).exists() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut found = Vec::new();
    for base in [dir.to_path_buf(), dir.join("runs")] {
        let Ok(entries) = std::fs::read_dir(&base) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.join(MANIFEST).exists() {
                found.push(p);
            }
        }
    }
    if found.is_empty() {
        return Err(StudyError::Shards(format!(
            "{}: no shard there (no {MANIFEST} in it, its subfolders or runs/)",
            dir.display()
        )));
    }
    found.sort();
    Ok(found)
}

/// What a merge found besides the runs it compared.
pub struct MergeReport {
    /// Shards done.
    pub done: usize,
    /// Runs that are missing, failed or unfinished, one line each.
    pub problems: Vec<String>,
}

impl MergeReport {
    /// An error listing the problems, if any.
    pub fn into_result(self) -> StudyResult<()> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(StudyError::Shards(format!(
                "not every run is done (the comparison holds the others):\n  {}",
                self.problems.join("\n  ")
            )))
        }
    }
}

/// One run of a merge: its manifest, its time series (text and samples) and events.
struct LoadedRun {
    m: Manifest,
    csv: String,
    events_csv: Option<String>,
    samples: Vec<Sample>,
}

impl LoadedRun {
    /// When a detector of this run first touched a wall other than the floor (s).
    fn first_wall_s(&self) -> Option<f64> {
        self.m
            .events
            .iter()
            .flatten()
            .filter_map(|d| d.first_wall_s)
            .min_by(f64::total_cmp)
    }
}

/// The eight metric cells of a `comparison.md` row, " | "-separated: the mean over
/// the seeds `per_seed`, with ± the standard deviation when there are several. A
/// ratio (final ΔX, Z spread) is averaged over the seeds where `flags` call it
/// meaningful (its denominator at least a grain diameter), with "(k of n)" when some
/// are not, and reads "n/m" (not meaningful) when none is.
fn metric_cells(per_seed: &[Metrics], flags: &[Findings]) -> String {
    cells_of(per_seed, flags, &|vals| match mean_sd(vals) {
        (mean, Some(sd)) => format!("{mean:.3} ± {sd:.3}"),
        (mean, None) => format!("{mean:.3}"),
    })
}

/// The eight cells of a range row: each metric's min – max over the seeds, the
/// ratios over the seeds where they are meaningful (as [`metric_cells`]).
fn range_cells(per_seed: &[Metrics], flags: &[Findings]) -> String {
    cells_of(per_seed, flags, &|vals| {
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        format!("{lo:.3} – {hi:.3}")
    })
}

/// The eight metric cells, " | "-separated, each the seeds' values of one metric
/// summed up by `summary`; a ratio's over the seeds where `flags` call it meaningful,
/// with "(k of n)" when some are not, and "n/m" when none is.
fn cells_of(
    per_seed: &[Metrics],
    flags: &[Findings],
    summary: &dyn Fn(&[f64]) -> String,
) -> String {
    let several = per_seed.len() > 1;
    let cell = |vals: Vec<f64>, of: usize| {
        if vals.is_empty() {
            return "n/m".to_string();
        }
        let text = summary(&vals);
        if several && vals.len() < of {
            format!("{text} ({} of {of})", vals.len())
        } else {
            text
        }
    };
    let all = |f: &dyn Fn(&Metrics) -> f64| cell(per_seed.iter().map(f).collect(), per_seed.len());
    let ratio = |f: &dyn Fn(&Metrics) -> f64, ok: &dyn Fn(&Findings) -> bool| {
        let vals = per_seed
            .iter()
            .zip(flags)
            .filter(|(_, g)| ok(g))
            .map(|(m, _)| f(m))
            .collect();
        cell(vals, per_seed.len())
    };
    [
        all(&|m| m.max_dev_mm.x),
        all(&|m| m.max_dev_mm.y),
        all(&|m| m.max_dev_mm.z),
        ratio(&|m| m.final_dx_pct.a, &|g| g.final_dx_meaningful.a),
        ratio(&|m| m.final_dx_pct.b, &|g| g.final_dx_meaningful.b),
        ratio(&|m| m.z_spread_ratio.a, &|g| g.z_spread_meaningful.a),
        ratio(&|m| m.z_spread_ratio.b, &|g| g.z_spread_meaningful.b),
        all(&|m| m.peak_connection_force_n),
    ]
    .join(" | ")
}

/// "k of n [lo–hi %]" (or "yes"/"no" for one seed): in how many of the findings `f`
/// holds, with the exact 95 % interval on that fraction of beds.
fn count_cell(fs: &[Findings], f: impl Fn(&Findings) -> bool) -> String {
    let k = fs.iter().filter(|g| f(g)).count();
    if fs.is_empty() {
        "–".to_string()
    } else if fs.len() == 1 {
        (if k == 1 { "yes" } else { "no" }).to_string()
    } else {
        let (lo, hi) = clopper_pearson(k as u64, fs.len() as u64, 0.95);
        format!(
            "{k} of {} [{:.0}–{:.0} %]",
            fs.len(),
            100.0 * lo,
            100.0 * hi
        )
    }
}

/// How often a finding holds over n beds, for `comparison.json`: k, n, the exact
/// 95 % interval on k/n and the two-sided sign test's p against a coin toss.
fn fraction(k: usize, n: usize) -> Fraction {
    if n == 0 {
        return Fraction::default();
    }
    let (lo, hi) = clopper_pearson(k as u64, n as u64, 0.95);
    Fraction {
        k,
        n,
        ci95: Some([lo, hi]),
        sign_test_p: Some(sign_test_p(k as u64, n as u64)),
    }
}

/// The axis each seed found largest: "X", or "X 2, Z 1" when seeds differ.
fn axis_cell(fs: &[Findings], f: impl Fn(&Findings) -> Axis) -> String {
    let parts: Vec<String> = [Axis::X, Axis::Y, Axis::Z]
        .into_iter()
        .filter_map(|a| {
            let k = fs.iter().filter(|g| f(g) == a).count();
            (k > 0).then_some((a, k))
        })
        .map(|(a, k)| {
            if k == fs.len() {
                a.name().to_string()
            } else {
                format!("{} {k}", a.name())
            }
        })
        .collect();
    parts.join(", ")
}

/// Mean (and ± sd with several) of `f` over the findings, to 1 decimal, with its
/// sign when `signed`.
fn mean_cell(fs: &[Findings], signed: bool, f: impl Fn(&Findings) -> f64) -> String {
    let (mean, sd) = mean_sd(&fs.iter().map(f).collect::<Vec<_>>());
    let m = if signed {
        format!("{mean:+.1}")
    } else {
        format!("{mean:.1}")
    };
    match sd {
        Some(sd) => format!("{m} ± {sd:.1}"),
        None => m,
    }
}

/// The smallest and largest of each metric over `all` (one per bed).
fn min_max(all: &[Metrics]) -> (Metrics, Metrics) {
    let (mut lo, mut hi) = ([f64::INFINITY; 8], [f64::NEG_INFINITY; 8]);
    for m in all {
        for (j, (_, v)) in m.flat().iter().enumerate() {
            lo[j] = lo[j].min(*v);
            hi[j] = hi[j].max(*v);
        }
    }
    (Metrics::from_flat(&lo), Metrics::from_flat(&hi))
}

/// The mean of `v`, and its sample standard deviation (n − 1) when there are two
/// values or more.
fn mean_sd(v: &[f64]) -> (f64, Option<f64>) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.len() > 1)
        .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (mean, sd)
}

/// The findings of one comparison as `comparison.json` holds them: per seed, and
/// counted over seeds.
fn findings_doc(fs: &[Findings]) -> FindingsDoc {
    let count = |f: &dyn Fn(&Findings) -> bool| fs.iter().filter(|g| f(g)).count();
    let axes = |f: &dyn Fn(&Findings) -> Axis| AxisCounts {
        X: count(&|g| f(g) == Axis::X),
        Y: count(&|g| f(g) == Axis::Y),
        Z: count(&|g| f(g) == Axis::Z),
    };
    let of = |f: &dyn Fn(&Findings) -> bool| fraction(count(f), fs.len());
    FindingsDoc {
        seeds: fs.len(),
        tethered_travels_less: PerDetector {
            a: count(&|g| g.tethered_travels_less(0)),
            b: count(&|g| g.tethered_travels_less(1)),
        },
        tethered_closer_in_z: count(&|g| g.closer_in_z()),
        dominant_axis: axes(&|g| g.dominant_axis),
        dominant_axis_before_wall: axes(&|g| g.dominant_axis_before_wall),
        y_smallest: count(&|g| g.y_smallest),
        fractions: Fractions {
            tethered_a_travels_less: of(&|g| g.tethered_travels_less(0)),
            tethered_b_travels_less: of(&|g| g.tethered_travels_less(1)),
            tethered_closer_in_z: of(&|g| g.closer_in_z()),
            y_smallest: of(&|g| g.y_smallest),
        },
        per_seed: fs.to_vec(),
    }
}

/// Whether condition `oc`'s runs in `study` are tethered.
fn beds_tethered(study: &Shards, oc: u8) -> bool {
    study
        .runs
        .iter()
        .find(|r| r.m.oc == oc)
        .is_some_and(|r| r.m.scenario.tether.enabled)
}

/// The first wall contact of either of two runs (s).
fn first_wall(u: &LoadedRun, t: &LoadedRun) -> Option<f64> {
    [u.first_wall_s(), t.first_wall_s()]
        .into_iter()
        .flatten()
        .min_by(f64::total_cmp)
}

/// The shards of a merge, loaded: every run that is done or failed (with its rows),
/// the problems of the others, and the conditions and seeds the shards have.
struct Shards {
    runs: Vec<LoadedRun>,
    problems: Vec<String>,
    ocs: Vec<u8>,
    seeds: Vec<u64>,
    scale: tetherdem::Scale,
    duration_s: f64,
}

impl Shards {
    /// The run of condition `oc` on seed `seed`, if it is done.
    fn done(&self, oc: u8, seed: u64) -> Option<&LoadedRun> {
        self.runs
            .iter()
            .find(|r| r.m.oc == oc && r.m.seed == seed && r.m.status == Status::Done)
    }
}

/// One comparison over the seeds where both its runs are done.
struct Compared {
    id: u8,
    ocs: (u8, u8),
    cond: OperatingCondition,
    /// Per seed: the metrics over the whole run, up to the first wall contact (where
    /// there are two samples before it), that contact, and the findings of each.
    per_seed: Vec<Metrics>,
    before_wall: Vec<Metrics>,
    walls: Vec<Option<f64>>,
    found: Vec<Findings>,
    found_before: Vec<Findings>,
}

/// Reads the shards in `dirs`, checks that they belong to one study, and writes the
/// comparison of the runs that are done to `out`. Missing runs (a condition or seed
/// that other shards have), failed and unfinished ones are listed in
/// `comparison.md` and in the report.
pub fn merge(dirs: &[PathBuf], out: &Path) -> StudyResult<MergeReport> {
    merge_expecting(dirs, out, &[])
}

/// The shards of a merge, read and checked, before anything is written.
pub struct MergeInputs {
    shards: Vec<(PathBuf, Manifest)>,
    study: Shards,
}

/// Reads and checks the shards in `dirs` (they belong together, their files match
/// their manifests' hashes, their rows are whole and finite), writing nothing; with
/// `expected` as in [`merge_expecting`].
pub fn load_inputs(dirs: &[PathBuf], expected: &[(u8, u64)]) -> StudyResult<MergeInputs> {
    let shards = check(dirs)?;
    let study = load(&shards, expected)?;
    Ok(MergeInputs { shards, study })
}

/// As [`merge`], with the runs (condition, seed) that the study lists (its
/// `paper.json`): one that has no shard is reported missing even when no other
/// shard has its condition or seed.
pub fn merge_expecting(
    dirs: &[PathBuf],
    out: &Path,
    expected: &[(u8, u64)],
) -> StudyResult<MergeReport> {
    write_merge(load_inputs(dirs, expected)?, out)
}

/// Writes the comparison of the shards `inputs` (see [`load_inputs`]) to `out`.
pub fn write_merge(inputs: MergeInputs, out: &Path) -> StudyResult<MergeReport> {
    let MergeInputs { shards, study } = inputs;
    copy_series(out, &study)?;
    let compared = compute(&study, None)?;
    let at_ends: Vec<(f64, Vec<Compared>)> = END_TIMES_S
        .iter()
        .filter(|&&e| e < study.duration_s && study.seeds.len() > 1)
        .map(|&e| compute(&study, Some(e)).map(|c| (e, c)))
        .collect::<StudyResult<_>>()?;
    for c in &compared {
        let s0 = study.seeds[0];
        if let (Some(u), Some(t)) = (study.done(c.ocs.0, s0), study.done(c.ocs.1, s0)) {
            plots::comparison_plots(
                &out.join("plots"),
                c.id,
                c.ocs,
                &u.samples,
                &t.samples,
                first_wall(u, t),
                (
                    u.m.scenario.groove.length_x_m,
                    u.m.scenario.groove.width_z_m,
                ),
            )?;
        }
    }
    if study.seeds.len() > 1 {
        for &oc in &study.ocs {
            let beds: Vec<(u64, &[Sample])> = study
                .seeds
                .iter()
                .filter_map(|&k| study.done(oc, k).map(|r| (k, r.samples.as_slice())))
                .collect();
            if beds.len() > 1 {
                let tethered = beds_tethered(&study, oc);
                plots::bed_fan(&out.join("plots"), oc, tethered, &beds)?;
            }
        }
        let over_beds: Vec<plots::ComparisonOverBeds> = compared
            .iter()
            .map(|c| plots::ComparisonOverBeds {
                vx_mm_s: 1000.0 * c.cond.vx_m_s,
                whole: &c.per_seed,
                before_wall: &c.before_wall,
            })
            .collect();
        plots::metrics_over_beds(&out.join("plots"), &over_beds)?;
    }
    let falls = peak_falls(&compared);
    write_json(out, &study, &compared, &falls, &at_ends)?;
    write_markdown(out, &study, &compared, &falls, &at_ends)?;
    for p in crate::orchestration::recording::pack_replays(&shards, out)? {
        eprintln!("replay: {}", p.display());
    }
    Ok(MergeReport {
        done: study
            .runs
            .iter()
            .filter(|r| r.m.status == Status::Done)
            .count(),
        problems: study.problems,
    })
}

/// The manifests of the shards in `dirs`, checked to belong to one study (scale,
/// duration and scenario) with no condition and seed twice.
fn check(dirs: &[PathBuf]) -> StudyResult<Vec<(PathBuf, Manifest)>> {
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    // The first shard's study hash, which every other shard's must equal.
    let mut first_hash: Option<String> = None;
    for d in dirs {
        let m = Manifest::read(d)?;
        let hash = study_hash(&m.scenario);
        if let (Some((d0, m0)), Some(hash0)) = (shards.first(), &first_hash) {
            let differs = if m.scale != m0.scale {
                Some(format!(
                    "scale {} (not {})",
                    m.scale.name(),
                    m0.scale.name()
                ))
            } else if m.duration_s != m0.duration_s {
                Some(format!(
                    "duration {} s (not {} s)",
                    m.duration_s, m0.duration_s
                ))
            } else if hash != *hash0 {
                // From the scenarios, not the hashes the manifests recorded: a
                // shard that an older build let through with a raised overlap
                // limit recorded a hash with the limit in it.
                Some(format!(
                    "a scenario that differs beyond condition and seed (study hash {hash}, not {hash0})"
                ))
            } else {
                None
            };
            if let Some(why) = differs {
                return Err(StudyError::Shards(format!(
                    "shard {} ({}) does not belong with {} ({}): it has {why}",
                    d.display(),
                    m.label(),
                    d0.display(),
                    m0.label()
                )));
            }
        }
        if let Some((d0, _)) = shards
            .iter()
            .find(|(_, o)| o.oc == m.oc && o.seed == m.seed)
        {
            return Err(StudyError::Shards(format!(
                "shards {} and {} are both {}",
                d0.display(),
                d.display(),
                m.label()
            )));
        }
        first_hash.get_or_insert(hash);
        shards.push((d.clone(), m));
    }
    if shards.is_empty() {
        return Err(StudyError::Shards("no shards to merge".into()));
    }
    Ok(shards)
}

/// The runs of `shards` that are done or failed, with their rows and events, and
/// the problems of the others.
fn load(shards: &[(PathBuf, Manifest)], expected: &[(u8, u64)]) -> StudyResult<Shards> {
    let first = &shards[0].1;
    let (scale, duration_s) = (first.scale, first.duration_s);
    let mut ocs: Vec<u8> = shards.iter().map(|(_, m)| m.oc).collect();
    let mut seeds: Vec<u64> = shards.iter().map(|(_, m)| m.seed).collect();
    ocs.extend(expected.iter().map(|e| e.0));
    seeds.extend(expected.iter().map(|e| e.1));
    ocs.sort_unstable();
    ocs.dedup();
    seeds.sort_unstable();
    seeds.dedup();
    // The runs: done ones are compared; failed ones keep their rows; the rest are
    // listed.
    let mut runs: Vec<LoadedRun> = Vec::new();
    let mut problems = Vec::new();
    for &seed in &seeds {
        for &oc in &ocs {
            let Some((d, m)) = shards.iter().find(|(_, m)| m.oc == oc && m.seed == seed) else {
                problems.push(format!("OC{oc} seed {seed}: missing (no shard)"));
                continue;
            };
            match m.status {
                Status::Done | Status::Failed => {
                    if m.status == Status::Failed {
                        problems.push(format!(
                            "{}: failed: {}",
                            m.label(),
                            m.error.as_deref().unwrap_or("?")
                        ));
                    }
                    let p = d.join(m.csv_name());
                    // A run that failed before its first step has no rows.
                    if m.status == Status::Failed && !p.exists() {
                        continue;
                    }
                    let text = |name: &str| -> StudyResult<String> {
                        String::from_utf8(m.read_listed(d, name)?)
                            .map_err(|_| IoError::content(&d.join(name), "not UTF-8 text").into())
                    };
                    let csv = text(&m.csv_name())?;
                    let samples = check_series(&csv, m, &p)?;
                    let events_csv = match d.join(EVENTS).exists() || m.files.contains_key(EVENTS) {
                        true => Some(text(EVENTS)?),
                        false => None,
                    };
                    runs.push(LoadedRun {
                        m: m.clone(),
                        csv,
                        events_csv,
                        samples,
                    });
                }
                s => problems.push(format!(
                    "{}: {} at t = {:.3} of {} s ({}); resume it with: tetherdem paper --resume {}",
                    m.label(),
                    s.name(),
                    m.time_s,
                    m.duration_s,
                    d.display(),
                    d.display()
                )),
            }
        }
    }

    Ok(Shards {
        runs,
        problems,
        ocs,
        seeds,
        scale,
        duration_s,
    })
}

/// The samples of a run's time series `csv`, checked against its manifest `m`: every
/// value finite, and, when the run is done, rows from t = 0 to its duration at the
/// scenario's output interval (so a file cut short is refused).
fn check_series(csv: &str, m: &Manifest, path: &Path) -> IoResult<Vec<Sample>> {
    let samples = Sample::parse_csv(csv).map_err(|e| IoError::content(path, e))?;
    for (k, line) in csv.lines().enumerate().skip(1) {
        if let Some((c, cell)) = line
            .split(',')
            .enumerate()
            .find(|(_, c)| !c.trim().parse::<f64>().is_ok_and(f64::is_finite))
        {
            return Err(IoError::content(
                path,
                format!(
                    "line {}, column {}: `{cell}` is not a finite number",
                    k + 1,
                    c + 1
                ),
            ));
        }
    }
    if m.status == Status::Done && m.total_steps > 0 {
        // Rows at step 0, every `every` steps and at the last step (as `Run` takes
        // them), with the step count from the manifest.
        let n = m.total_steps;
        let every =
            ((m.scenario.output_interval_s * n as f64 / m.duration_s).round() as u64).max(1);
        let want = (n / every + 1 + u64::from(n % every != 0)) as usize;
        let end = samples.last().map_or(f64::NAN, |s| s.t_s);
        let dt_out = m.duration_s * every as f64 / n as f64;
        let ends_at_duration = (m.duration_s - end).abs() <= dt_out;
        if samples.len().abs_diff(want) > 1 || !ends_at_duration {
            return Err(IoError::content(path, format!(
                "{} rows ending at t = {end} s, where a run done to {} s ({n} steps, a row every {every}) has {want} ending there: the file is incomplete",
                samples.len(),
                m.duration_s
            )));
        }
    }
    Ok(samples)
}

/// Copies each run's time series and events to `out`: the first seed's at the top,
/// each seed's in `seed{K}/` when there are several.
fn copy_series(out: &Path, study: &Shards) -> StudyResult<()> {
    let (runs, seeds) = (&study.runs, &study.seeds);
    for r in runs {
        let mut to = Vec::new();
        if r.m.seed == seeds[0] {
            to.push(out.to_path_buf());
        }
        if seeds.len() > 1 {
            to.push(out.join(format!("seed{}", r.m.seed)));
        }
        for d in to {
            std::fs::create_dir_all(&d).map_err(|e| IoError::file(&d, e))?;
            let p = d.join(r.m.csv_name());
            crate::io::files::write_atomically(&p, r.csv.as_bytes(), None)?;
            if let Some(ev) = &r.events_csv {
                let p = d.join(format!("oc{}_events.csv", r.m.oc));
                crate::io::files::write_atomically(&p, ev.as_bytes(), None)?;
            }
        }
    }

    Ok(())
}

/// The end times (s) a study's figures are also given at, where shorter than its
/// duration: the study marks its plots every 5 s and does not say when its runs end.
pub const END_TIMES_S: [f64; 3] = [5.0, 10.0, 15.0];

/// The comparisons of the pairs that were run, per seed, over the whole run (`end`
/// None) or up to `end` seconds.
fn compute(study: &Shards, end: Option<f64>) -> StudyResult<Vec<Compared>> {
    let mut out = Vec::new();
    for (id, (u_oc, t_oc)) in COMPARISONS {
        if !(study.ocs.contains(&u_oc) && study.ocs.contains(&t_oc)) {
            continue;
        }
        let mut c = Compared {
            id,
            ocs: (u_oc, t_oc),
            cond: OperatingCondition::get(u_oc)?,
            per_seed: Vec::new(),
            before_wall: Vec::new(),
            walls: Vec::new(),
            found: Vec::new(),
            found_before: Vec::new(),
        };
        for &sd in &study.seeds {
            let (Some(u), Some(t)) = (study.done(u_oc, sd), study.done(t_oc, sd)) else {
                continue;
            };
            let upto = |s: &'_ [Sample]| -> usize {
                let half = 0.5 * u.m.scenario.output_interval_s;
                end.map_or(s.len(), |e| {
                    s.iter().take_while(|p| p.t_s <= e + half).count()
                })
            };
            let (us, ts) = (
                &u.samples[..upto(&u.samples)],
                &t.samples[..upto(&t.samples)],
            );
            let wall = first_wall(u, t).filter(|w| end.is_none_or(|e| *w <= e));
            let grain = u.m.scenario.grains.diameter_m;
            let Some(p) = PairComparison::of(us, ts, wall, grain) else {
                continue;
            };
            if let (Some(b), Some(fb)) = (p.before_wall, p.findings_before_wall) {
                c.before_wall.push(b);
                c.found_before.push(fb);
            }
            c.per_seed.push(p.whole);
            c.walls.push(wall);
            c.found.push(p.findings);
        }
        if !c.per_seed.is_empty() {
            out.push(c);
        }
    }
    Ok(out)
}

/// Whether the peak connection force falls as Vx falls (comparisons 1, 2, 3), per
/// seed compared in all of those run; empty with fewer than two comparisons.
fn peak_falls(compared: &[Compared]) -> Vec<bool> {
    if compared.len() < 2 {
        return Vec::new();
    }
    let n = compared.iter().map(|c| c.per_seed.len()).min().unwrap_or(0);
    (0..n)
        .filter_map(|k| {
            peak_force_falls(
                &compared
                    .iter()
                    .map(|c| c.per_seed[k].peak_connection_force_n)
                    .collect::<Vec<_>>(),
            )
        })
        .collect()
}

/// The metrics `per_seed` over beds: their mean, and with `several` seeds their sd,
/// min and max too.
fn over_beds(per_seed: &[Metrics], several: bool) -> MetricSet {
    let mut set = MetricSet::default();
    let (mean, sd) = Metrics::mean_sd(per_seed);
    set.put(Variant::Mean, mean);
    if several {
        let (lo, hi) = min_max(per_seed);
        set.put(Variant::Sd, sd);
        set.put(Variant::Min, lo);
        set.put(Variant::Max, hi);
    }
    set
}

/// A comparison up to an earlier end time, as `comparison.json` holds it: its
/// metrics' mean, sd, min and max over beds, and its findings' fractions of beds.
fn end_time_entry(c: &Compared) -> EndTimeEntry {
    EndTimeEntry {
        id: c.id,
        seeds_compared: c.per_seed.len(),
        metrics: over_beds(&c.per_seed, true),
        findings: findings_doc(&c.found),
    }
}

/// The sections of `comparison.md` that only several beds have: each metric's
/// range over beds, and the metrics and findings at the earlier end times.
fn over_beds_sections(compared: &[Compared], at_ends: &[(f64, Vec<Compared>)]) -> String {
    if compared.iter().all(|c| c.per_seed.len() < 2) {
        return String::new();
    }
    let headings = Metrics::HEADINGS.join(" | ");
    let rule = "|---".repeat(Metrics::HEADINGS.len() + 1) + "|";
    let range_rows = |cs: &[Compared]| -> String {
        cs.iter()
            .map(|c| format!("| {} | {} |\n", c.id, range_cells(&c.per_seed, &c.found)))
            .collect()
    };
    let findings_rows = |cs: &[Compared], before: bool| -> String {
        cs.iter()
            .map(|c| {
                let f = if before { &c.found_before } else { &c.found };
                format!(
                    "| {} | {} | {} | {} | {} | {} |\n",
                    c.id,
                    count_cell(f, |g| g.tethered_travels_less(0)),
                    count_cell(f, |g| g.tethered_travels_less(1)),
                    count_cell(f, |g| g.closer_in_z()),
                    axis_cell(f, |g| g.dominant_axis),
                    count_cell(f, |g| g.y_smallest),
                )
            })
            .collect()
    };
    let findings_head = "| comparison | tethered a travels less | tethered b travels less | tethered pair closer in Z | largest deviation | Y smallest deviation |\n|---|---|---|---|---|---|\n";
    let mut md = format!(
        "Range over beds (min – max of each metric over the whole run):\n\n\
         | comparison | {headings} |\n{rule}\n{}\n\
         Signed findings up to the first wall contact of either run (the whole run \
         where there is none), k of n beds with the exact 95 % interval on that \
         fraction:\n\n{findings_head}{}\n",
        range_rows(compared),
        findings_rows(compared, true)
    );
    for (end, cs) in at_ends {
        let rows: String = cs
            .iter()
            .map(|c| format!("| {} | {} |\n", c.id, metric_cells(&c.per_seed, &c.found)))
            .collect();
        let findings = findings_rows(cs, false);
        md.push_str(&format!(
            "Up to t = {end} s (mean ± sd over beds; range min – max below):\n\n\
             | comparison | {headings} |\n{rule}\n{rows}\n\
             | comparison | {headings} |\n{rule}\n{}\n\
             {findings_head}{findings}\n",
            range_rows(cs)
        ));
    }
    md
}

/// Writes `comparison.json`: per comparison its metrics (mean, sd, up to the wall),
/// wall contacts, ratio flags and findings; the peak-force trend; the runs.
fn write_json(
    out: &Path,
    study: &Shards,
    compared: &[Compared],
    falls: &[bool],
    at_ends: &[(f64, Vec<Compared>)],
) -> StudyResult<()> {
    let several = study.seeds.len() > 1;
    let comparisons = compared
        .iter()
        .map(|c| {
            let mut metrics = over_beds(&c.per_seed, several);
            // Up to the first wall contact of either run (the whole run where none).
            if !c.before_wall.is_empty() {
                let (bm, bs) = Metrics::mean_sd(&c.before_wall);
                metrics.put(Variant::BeforeWall, bm);
                if several {
                    metrics.put(Variant::BeforeWallSd, bs);
                }
            }
            // The ratios' raw values stay in the metrics; these say whether each
            // seed's denominator was at least a grain diameter.
            let flags = |f: &dyn Fn(&Findings) -> bool| c.found.iter().map(f).collect::<Vec<_>>();
            ComparisonEntry {
                id: c.id,
                ocs: [c.ocs.0, c.ocs.1],
                vx_mm_s: (c.cond.vx_m_s * 1000.0).round() as i64,
                vy_mm_s: (c.cond.vy_m_s * 1000.0).round() as i64,
                seeds_compared: c.per_seed.len(),
                metrics,
                seeds_with_wall_contact: c.walls.iter().flatten().count(),
                first_wall_contact_s: c.walls.clone(),
                final_dx_pct_meaningful: PerDetector {
                    a: flags(&|g| g.final_dx_meaningful.a),
                    b: flags(&|g| g.final_dx_meaningful.b),
                },
                z_spread_ratio_meaningful: PerDetector {
                    a: flags(&|g| g.z_spread_meaningful.a),
                    b: flags(&|g| g.z_spread_meaningful.b),
                },
                findings: findings_doc(&c.found),
            }
        })
        .collect();
    let doc = ComparisonDoc {
        scale: study.scale.name().to_string(),
        seeds: study.seeds.len(),
        seed_list: study.seeds.clone(),
        duration_s: study.duration_s,
        comparisons,
        peak_force_falls_with_vx: PeakFalls {
            comparisons: compared.iter().map(|c| c.id).collect(),
            per_seed: falls.to_vec(),
            count: falls.iter().filter(|&&f| f).count(),
        },
        runs: study
            .runs
            .iter()
            .map(|r| RunEntry {
                oc: r.m.oc,
                seed: r.m.seed,
                status: r.m.status.name().to_string(),
                detectors: r.m.events,
                tether_soil: r.m.tether_soil,
            })
            .collect(),
        not_compared: study.problems.clone(),
        end_times: at_ends
            .iter()
            .map(|(e, cs)| EndTime {
                end_s: *e,
                comparisons: cs.iter().map(end_time_entry).collect(),
            })
            .collect(),
    };
    let jp = out.join("comparison.json");
    std::fs::create_dir_all(out).map_err(|e| IoError::file(out, e))?;
    let text = serde_json::to_string_pretty(&doc)?;
    Ok(crate::io::files::write_atomically(
        &jp,
        text.as_bytes(),
        None,
    )?)
}

/// The tethered runs' contact with the soil, one row per condition over its seeds
/// (mean ± sd): share of the run on the soil, first touch, the soil's impulse on the
/// tether, its peak force, and the peak connection force; empty without such runs.
fn tether_soil_table(study: &Shards) -> String {
    let mut rows = String::new();
    for &oc in &study.ocs {
        let done: Vec<&LoadedRun> = study
            .seeds
            .iter()
            .filter_map(|&seed| study.done(oc, seed))
            .collect();
        let soil: Vec<_> = done.iter().filter_map(|r| r.m.tether_soil).collect();
        if soil.is_empty() {
            continue;
        }
        let cell = |v: Vec<f64>, prec: usize| match mean_sd(&v) {
            (m, Some(sd)) => format!("{m:.prec$} ± {sd:.prec$}"),
            (m, None) => format!("{m:.prec$}"),
        };
        let touched: Vec<f64> = soil.iter().filter_map(|t| t.first_touch_s).collect();
        let first = if touched.is_empty() {
            "never".to_string()
        } else {
            format!(
                "{} ({} of {})",
                cell(touched.clone(), 2),
                touched.len(),
                soil.len()
            )
        };
        let peak = done
            .iter()
            .map(|r| tetherdem::study::run::peak_force_n(&r.samples))
            .collect();
        rows.push_str(&format!(
            "| OC{oc} | {} | {first} | {} | {} | {} | {} |\n",
            cell(soil.iter().map(|t| 100.0 * t.contact_share).collect(), 1),
            cell(soil.iter().map(|t| t.impulse_n_s).collect(), 4),
            cell(soil.iter().map(|t| t.peak_force_n).collect(), 3),
            cell(soil.iter().map(|t| t.max_contacts as f64).collect(), 1),
            cell(peak, 3),
        ));
    }
    if rows.is_empty() {
        return String::new();
    }
    format!(
        "The tether on the soil (tethered runs, over seeds; the spells are in \
         `oc{{N}}_events.csv`, the soil's force on the tether in the `soil_tether_*` \
         columns of `oc{{N}}.csv`):\n\n\
         | run | on the soil (% of the run) | first touch (s) | soil impulse on the tether (N·s) | peak soil force on it (N) | most grain–rod contacts | peak connection force (N) |\n\
         |---|---|---|---|---|---|---|\n{rows}\n"
    )
}

/// Writes `comparison.md`: the metrics' table, the same up to the first wall
/// contact, the signed findings, the peak-force trend, the bounces and the runs.
/// The rows of the two metric tables, over the whole run and up to the first wall
/// contact, one per comparison.
fn metric_rows(compared: &[Compared], several: bool) -> (String, String) {
    let (mut table, mut before_table) = (String::new(), String::new());
    for c in compared {
        let (id, (u_oc, t_oc)) = (c.id, c.ocs);
        let touched: Vec<f64> = c.walls.iter().flatten().copied().collect();
        let wall_cell = match (several, touched.len()) {
            (_, 0) => "none".to_string(),
            (false, _) => format!("⚠ {:.2} s", touched[0]),
            (true, k) => format!("⚠ {k} of {}", c.walls.len()),
        };
        if !c.before_wall.is_empty() {
            before_table.push_str(&format!(
                "| {id} | OC{u_oc} vs OC{t_oc} | {} |\n",
                metric_cells(&c.before_wall, &c.found_before)
            ));
        }
        table.push_str(&format!(
            "| {id} | OC{u_oc} vs OC{t_oc} | {:.0} | {:.0} | {} | {wall_cell} |\n",
            c.cond.vx_m_s * 1000.0,
            c.cond.vy_m_s * 1000.0,
            metric_cells(&c.per_seed, &c.found)
        ));
    }
    (table, before_table)
}

/// The rows of the signed findings' table, one per comparison.
fn findings_rows(compared: &[Compared]) -> String {
    compared
        .iter()
        .map(|c| {
            let found = &c.found;
            format!(
                "| {} | {} | {} | {} | {} | {} | {} mm vs {} mm | {} | {} | {} |\n",
                c.id,
                count_cell(found, |g| g.tethered_travels_less(0)),
                mean_cell(found, true, |g| g.forward_travel_difference_mm.a),
                count_cell(found, |g| g.tethered_travels_less(1)),
                mean_cell(found, true, |g| g.forward_travel_difference_mm.b),
                count_cell(found, |g| g.closer_in_z()),
                mean_cell(found, false, |g| g.tethered_final_z_gap_mm),
                mean_cell(found, false, |g| g.untethered_final_z_gap_mm),
                axis_cell(found, |g| g.dominant_axis),
                axis_cell(found, |g| g.dominant_axis_before_wall),
                count_cell(found, |g| g.y_smallest),
            )
        })
        .collect()
}

/// The line on the peak force's trend with Vx.
fn falls_line(compared: &[Compared], falls: &[bool]) -> String {
    if falls.is_empty() {
        return "Peak force against Vx: needs at least two comparisons.".to_string();
    }
    let k = falls.iter().filter(|&&f| f).count();
    format!(
        "Peak connection force falls as Vx falls (comparisons {}): {k} of {} seeds.",
        compared
            .iter()
            .map(|c| c.id.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        falls.len()
    )
}

/// Every run merged, with its status and awake share.
fn run_list(runs: &[LoadedRun]) -> String {
    runs.iter()
        .map(|r| {
            let awake = r.m.awake_share.map_or(String::new(), |[lo, med, hi]| {
                format!(
                    " (awake {:.1}/{:.1}/{:.1}% min/median/max)",
                    100.0 * lo,
                    100.0 * med,
                    100.0 * hi
                )
            });
            format!("{} {}{awake}", r.m.label(), r.m.status.name())
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The rows of the bounces-and-walls table: each detector of each run on bed `seed`.
fn bounce_rows(runs: &[LoadedRun], seed: u64) -> String {
    let f3 = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3}"));
    runs.iter()
        .filter(|r| r.m.seed == seed)
        .flat_map(|r| {
            let ev = r.m.events.unwrap_or_default();
            (0..2).map(move |k| {
                let d = ev[k];
                let wall = match (d.first_wall_s, d.first_wall) {
                    (Some(t), Some(w)) => format!("{} at {t:.2} s", w.name()),
                    _ => "none".into(),
                };
                format!(
                    "| OC{} | {} | {} | {} | {} | {wall} |\n",
                    r.m.oc,
                    ["a", "b"][k],
                    f3(d.first_restitution),
                    f3(d.first_speed_kept),
                    d.hops
                )
            })
        })
        .collect()
}

fn write_markdown(
    out: &Path,
    study: &Shards,
    compared: &[Compared],
    falls: &[bool],
    at_ends: &[(f64, Vec<Compared>)],
) -> StudyResult<()> {
    let (seeds, duration) = (&study.seeds, study.duration_s);
    let several = seeds.len() > 1;
    let (table, before_table) = metric_rows(compared, several);
    let findings_table = findings_rows(compared);
    let falls_line = falls_line(compared, falls);
    let run_list = run_list(&study.runs);
    let bounces = bounce_rows(&study.runs, seeds[0]);
    let tether = tether_soil_table(study);
    let missing = if study.problems.is_empty() {
        String::new()
    } else {
        format!("\nNot compared:\n\n- {}\n", study.problems.join("\n- "))
    };
    let headings = Metrics::HEADINGS.join(" | ");
    let over_beds = over_beds_sections(compared, at_ends);
    let md = format!(
        "# tetherdem comparison ({} scale, {} seed{}, {duration} s)\n\n\
         Metrics as in the model (core/docs/model.md); with several seeds, mean ± standard deviation over beds.\n\n\
         | comparison | conditions | Vx (mm/s) | Vy (mm/s) | {headings} | wall contact before T |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n{table}\n\
         ⚠: a detector of the pair touched a side, front or rear wall before the end \
         (when, or in how many seeds); the metrics then compare positions after a wall \
         bounce. The same metrics up to the first wall contact of either run:\n\n\
         | comparison | conditions | {headings} |\n\
         |---|---|---|---|---|---|---|---|---|---|\n{before_table}\n\
         n/m: not meaningful: the ratio divides by the untethered detector's final \
         displacement along that axis, which is under one grain diameter (the detector \
         came back near its start); `comparison.json` keeps the raw value beside a flag.\n\n\
         Signed findings (tethered against untethered; counts over seeds, means ± sd; \
         ΔX(T) < 0 mm: the tethered detector travels less far forward):\n\n\
         | comparison | tethered a travels less | ΔX(T) a (mm) | tethered b travels less | ΔX(T) b (mm) | tethered pair closer in Z | final Z gap, tethered vs untethered | largest deviation (run) | largest deviation (before wall) | Y smallest deviation |\n\
         |---|---|---|---|---|---|---|---|---|---|\n{findings_table}\n\
         {falls_line}\n\n\
         Bounces and walls (first seed; each run's events are in `oc{{N}}_events.csv`):\n\n\
         | run | detector | first impact: normal restitution | horizontal speed kept | hops | first wall contact |\n\
         |---|---|---|---|---|---|\n{bounces}\n\
         {tether}\
         {over_beds}\
         Runs: {run_list}\n{missing}",
        study.scale.name(),
        seeds.len(),
        if several { "s" } else { "" },
    );
    let mdp = out.join("comparison.md");
    Ok(crate::io::files::write_atomically(
        &mdp,
        md.as_bytes(),
        None,
    )?)
}
