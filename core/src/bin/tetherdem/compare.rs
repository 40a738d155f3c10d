//! `tetherdem compare`: merges finished shards (one run each) into the study's
//! comparison: `comparison.json`, `comparison.md`, the plots and the per-run time
//! series, exactly as `tetherdem paper` writes them (it merges its own shards with
//! the same code).

use crate::common::CliResult;
use crate::plots;
use crate::shard::{Manifest, Status, EVENTS, MANIFEST};
use clap::Args;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use tetherdem::metrics::Metrics;
use tetherdem::run::Sample;
use tetherdem::{OperatingCondition, COMPARISONS};

/// Arguments of `tetherdem compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// Shard folders (each with a manifest.json), or folders holding them (such as
    /// a `tetherdem paper` output with its `runs/`).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out/paper")]
    out: PathBuf,
}

/// Merges the shards found in `a.dirs`.
pub fn compare(a: CompareArgs) -> CliResult<()> {
    let mut dirs = Vec::new();
    for d in &a.dirs {
        dirs.extend(find_shards(d)?);
    }
    let report = merge(&dirs, &a.out)?;
    println!(
        "{} shards merged into {}: oc*.csv, comparison.json, comparison.md, plots/",
        report.done,
        a.out.display()
    );
    report.into_result()
}

/// The shard folders in `dir`: itself if it has a manifest, else its subfolders
/// (and those of its `runs/`) that do, in name order.
pub fn find_shards(dir: &Path) -> CliResult<Vec<PathBuf>> {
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
        return Err(format!(
            "{}: no shard there (no {MANIFEST} in it, its subfolders or runs/)",
            dir.display()
        ));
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
    pub fn into_result(self) -> CliResult<()> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "not every run is done (the comparison holds the others):\n  {}",
                self.problems.join("\n  ")
            ))
        }
    }
}

struct Loaded {
    m: Manifest,
    csv: String,
    events_csv: Option<String>,
    samples: Vec<Sample>,
}

impl Loaded {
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

/// The eight metric cells of a `comparison.md` row, " | "-separated: the mean, with
/// ± the standard deviation when there are `several` seeds.
fn metric_cells(mean: &Metrics, sd: &Metrics, several: bool) -> String {
    let pm = |v: f64, s: f64| {
        if several {
            format!("{v:.3} ± {s:.3}")
        } else {
            format!("{v:.3}")
        }
    };
    [
        pm(mean.max_dev_mm.x, sd.max_dev_mm.x),
        pm(mean.max_dev_mm.y, sd.max_dev_mm.y),
        pm(mean.max_dev_mm.z, sd.max_dev_mm.z),
        pm(mean.final_dx_pct.a, sd.final_dx_pct.a),
        pm(mean.final_dx_pct.b, sd.final_dx_pct.b),
        pm(mean.z_spread_ratio.a, sd.z_spread_ratio.a),
        pm(mean.z_spread_ratio.b, sd.z_spread_ratio.b),
        pm(mean.peak_connection_force_n, sd.peak_connection_force_n),
    ]
    .join(" | ")
}

/// The first wall contact of either of two runs (s).
fn first_wall(u: &Loaded, t: &Loaded) -> Option<f64> {
    [u.first_wall_s(), t.first_wall_s()]
        .into_iter()
        .flatten()
        .min_by(f64::total_cmp)
}

/// Reads the shards in `dirs`, checks that they belong to one study, and writes the
/// comparison of the runs that are done to `out`. Missing runs (a condition or seed
/// that other shards have), failed and unfinished ones are listed in
/// `comparison.md` and in the report.
pub fn merge(dirs: &[PathBuf], out: &Path) -> CliResult<MergeReport> {
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    for d in dirs {
        let m = Manifest::read(d)?;
        if let Some((d0, m0)) = shards.first() {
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
            } else if m.study_hash != m0.study_hash {
                Some(format!(
                    "a scenario that differs beyond condition and seed (study hash {}, not {})",
                    m.study_hash, m0.study_hash
                ))
            } else {
                None
            };
            if let Some(why) = differs {
                return Err(format!(
                    "shard {} ({}) does not belong with {} ({}): it has {why}",
                    d.display(),
                    m.label(),
                    d0.display(),
                    m0.label()
                ));
            }
        }
        if let Some((d0, _)) = shards
            .iter()
            .find(|(_, o)| o.oc == m.oc && o.seed == m.seed)
        {
            return Err(format!(
                "shards {} and {} are both {}",
                d0.display(),
                d.display(),
                m.label()
            ));
        }
        shards.push((d.clone(), m));
    }
    let Some((_, first)) = shards.first() else {
        return Err("no shards to merge".into());
    };
    let (scale, duration) = (first.scale, first.duration_s);
    let mut ocs: Vec<u8> = shards.iter().map(|(_, m)| m.oc).collect();
    let mut seeds: Vec<u64> = shards.iter().map(|(_, m)| m.seed).collect();
    ocs.sort_unstable();
    ocs.dedup();
    seeds.sort_unstable();
    seeds.dedup();

    // The runs: done ones are compared; failed ones keep their rows; the rest are
    // listed.
    let mut runs: Vec<Loaded> = Vec::new();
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
                    let csv =
                        std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                    let samples =
                        Sample::parse_csv(&csv).map_err(|e| format!("{}: {e}", p.display()))?;
                    runs.push(Loaded {
                        m: m.clone(),
                        csv,
                        events_csv: std::fs::read_to_string(d.join(EVENTS)).ok(),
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

    // Per-run time series: the first seed's at the top, each seed's in seed{K}/.
    for r in &runs {
        let mut to = Vec::new();
        if r.m.seed == seeds[0] {
            to.push(out.to_path_buf());
        }
        if seeds.len() > 1 {
            to.push(out.join(format!("seed{}", r.m.seed)));
        }
        for d in to {
            std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
            let p = d.join(r.m.csv_name());
            std::fs::write(&p, &r.csv).map_err(|e| format!("{}: {e}", p.display()))?;
            if let Some(ev) = &r.events_csv {
                let p = d.join(format!("oc{}_events.csv", r.m.oc));
                std::fs::write(&p, ev).map_err(|e| format!("{}: {e}", p.display()))?;
            }
        }
    }

    // Comparisons of the pairs that were run.
    let find = |oc: u8, seed: u64| {
        runs.iter()
            .find(|r| r.m.oc == oc && r.m.seed == seed && r.m.status == Status::Done)
    };
    let several = seeds.len() > 1;
    let mut comparisons = Vec::new();
    let mut table = String::new();
    let mut before_table = String::new();
    for (id, (u_oc, t_oc)) in COMPARISONS {
        if !(ocs.contains(&u_oc) && ocs.contains(&t_oc)) {
            continue;
        }
        // Per seed: the metrics over the whole run, the first wall contact of
        // either run, and the metrics up to it.
        let mut per_seed = Vec::new();
        let mut before_wall = Vec::new();
        let mut walls = Vec::new();
        for &sd in &seeds {
            let (Some(u), Some(t)) = (find(u_oc, sd), find(t_oc, sd)) else {
                continue;
            };
            let Some(m) = Metrics::compare(&u.samples, &t.samples) else {
                continue;
            };
            let wall = first_wall(u, t);
            let cut = |s: &[Sample]| -> Vec<Sample> {
                s.iter()
                    .filter(|p| wall.is_none_or(|w| p.t_s <= w))
                    .copied()
                    .collect()
            };
            if let Some(b) = Metrics::compare(&cut(&u.samples), &cut(&t.samples)) {
                before_wall.push(b);
            }
            per_seed.push(m);
            walls.push(wall);
        }
        if per_seed.is_empty() {
            continue;
        }
        let touched: Vec<f64> = walls.iter().flatten().copied().collect();
        let (mean, sd) = Metrics::mean_sd(&per_seed);
        let cond = OperatingCondition::get(u_oc).map_err(|e| e.to_string())?;
        let mut entry = json!({
            "id": id,
            "ocs": [u_oc, t_oc],
            "vx_mm_s": (cond.vx_m_s * 1000.0).round() as i64,
            "vy_mm_s": (cond.vy_m_s * 1000.0).round() as i64,
            "seeds_compared": per_seed.len(),
        });
        let mo = serde_json::to_value(mean).map_err(|e| e.to_string())?;
        let so = serde_json::to_value(sd).map_err(|e| e.to_string())?;
        if let (Value::Object(e), Value::Object(mo), Value::Object(so)) = (&mut entry, mo, so) {
            for (k, v) in mo {
                e.insert(k, v);
            }
            if several {
                for (k, v) in so {
                    e.insert(format!("{k}_sd"), v);
                }
            }
            // Up to the first wall contact of either run (the whole run where none).
            if !before_wall.is_empty() {
                let (bm, bs) = Metrics::mean_sd(&before_wall);
                let bm = serde_json::to_value(bm).map_err(|e| e.to_string())?;
                let bs = serde_json::to_value(bs).map_err(|e| e.to_string())?;
                if let (Value::Object(bm), Value::Object(bs)) = (bm, bs) {
                    for (k, v) in bm {
                        e.insert(format!("{k}_before_wall"), v);
                    }
                    if several {
                        for (k, v) in bs {
                            e.insert(format!("{k}_before_wall_sd"), v);
                        }
                    }
                }
            }
            e.insert("seeds_with_wall_contact".into(), json!(touched.len()));
            e.insert("first_wall_contact_s".into(), json!(walls));
        }
        comparisons.push(entry);
        let wall_cell = match (several, touched.len()) {
            (_, 0) => "none".to_string(),
            (false, _) => format!("⚠ {:.2} s", touched[0]),
            (true, k) => format!("⚠ {k} of {}", walls.len()),
        };
        if !before_wall.is_empty() {
            let (bm, bs) = Metrics::mean_sd(&before_wall);
            before_table.push_str(&format!(
                "| {id} | OC{u_oc} vs OC{t_oc} | {} |\n",
                metric_cells(&bm, &bs, several)
            ));
        }
        table.push_str(&format!(
            "| {id} | OC{u_oc} vs OC{t_oc} | {:.0} | {:.0} | {} | {wall_cell} |\n",
            cond.vx_m_s * 1000.0,
            cond.vy_m_s * 1000.0,
            metric_cells(&mean, &sd, several)
        ));
        if let (Some(u), Some(t)) = (find(u_oc, seeds[0]), find(t_oc, seeds[0])) {
            plots::comparison_plots(
                &out.join("plots"),
                id,
                (u_oc, t_oc),
                &u.samples,
                &t.samples,
                first_wall(u, t),
            )?;
        }
    }
    let doc = json!({
        "scale": scale.name(),
        "seeds": seeds.len(),
        "seed_list": seeds,
        "duration_s": duration,
        "comparisons": comparisons,
        "runs": runs.iter().map(|r| json!({
            "oc": r.m.oc,
            "seed": r.m.seed,
            "status": r.m.status.name(),
            "detectors": r.m.events,
        })).collect::<Vec<_>>(),
        "not_compared": problems,
    });
    let jp = out.join("comparison.json");
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    std::fs::write(
        &jp,
        serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?,
    )
    .map_err(|e| format!("{}: {e}", jp.display()))?;
    let run_list = runs
        .iter()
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
        .join(", ");
    let f3 = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3}"));
    let bounces: String = runs
        .iter()
        .filter(|r| r.m.seed == seeds[0])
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
        .collect();
    let missing = if problems.is_empty() {
        String::new()
    } else {
        format!("\nNot compared:\n\n- {}\n", problems.join("\n- "))
    };
    let md = format!(
        "# tetherdem comparison ({} scale, {} seed{}, {duration} s)\n\n\
         Metrics as in MODEL.md; with several seeds, mean ± standard deviation over beds.\n\n\
         | comparison | conditions | Vx (mm/s) | Vy (mm/s) | max ΔX (mm) | max ΔY (mm) | max ΔZ (mm) | final ΔX a (%) | final ΔX b (%) | Z spread a | Z spread b | peak connection force (N) | wall contact before T |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n{table}\n\
         ⚠: a detector of the pair touched a side, front or rear wall before the end \
         (when, or in how many seeds); the metrics then compare positions after a wall \
         bounce. The same metrics up to the first wall contact of either run:\n\n\
         | comparison | conditions | max ΔX (mm) | max ΔY (mm) | max ΔZ (mm) | final ΔX a (%) | final ΔX b (%) | Z spread a | Z spread b | peak connection force (N) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n{before_table}\n\
         Bounces and walls (first seed; each run's events are in `oc{{N}}_events.csv`):\n\n\
         | run | detector | first impact: normal restitution | horizontal speed kept | hops | first wall contact |\n\
         |---|---|---|---|---|---|\n{bounces}\n\
         Runs: {run_list}\n{missing}",
        scale.name(),
        seeds.len(),
        if several { "s" } else { "" },
    );
    let mdp = out.join("comparison.md");
    std::fs::write(&mdp, md).map_err(|e| format!("{}: {e}", mdp.display()))?;
    Ok(MergeReport {
        done: runs.iter().filter(|r| r.m.status == Status::Done).count(),
        problems,
    })
}
