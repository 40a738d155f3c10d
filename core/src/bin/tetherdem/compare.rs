//! `tetherdem compare`: merges finished shards (one run each) into the study's
//! comparison: `comparison.json`, `comparison.md`, the plots and the per-run time
//! series, exactly as `tetherdem paper` writes them (it merges its own shards with
//! the same code).

use crate::common::CliResult;
use crate::plots;
use crate::shard::{Manifest, Status, MANIFEST};
use clap::Args;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use tetherdem::metrics::Metrics;
use tetherdem::run::Sample;
use tetherdem::OperatingCondition;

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

/// The three comparisons of MODEL.md: (id, (untethered OC, tethered OC)).
pub const COMPARISONS: [(u8, (u8, u8)); 3] = [(1, (1, 2)), (2, (3, 4)), (3, (5, 6))];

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
    samples: Vec<Sample>,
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
                    let p = d.join(m.csv_name());
                    let csv =
                        std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                    let samples =
                        Sample::parse_csv(&csv).map_err(|e| format!("{}: {e}", p.display()))?;
                    if m.status == Status::Failed {
                        problems.push(format!(
                            "{}: failed: {}",
                            m.label(),
                            m.error.as_deref().unwrap_or("?")
                        ));
                    }
                    runs.push(Loaded {
                        m: m.clone(),
                        csv,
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
    for (id, (u_oc, t_oc)) in COMPARISONS {
        if !(ocs.contains(&u_oc) && ocs.contains(&t_oc)) {
            continue;
        }
        let per_seed: Vec<Metrics> = seeds
            .iter()
            .filter_map(|&sd| Metrics::compare(&find(u_oc, sd)?.samples, &find(t_oc, sd)?.samples))
            .collect();
        if per_seed.is_empty() {
            continue;
        }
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
        }
        comparisons.push(entry);
        let pm = |v: f64, s: f64| {
            if several {
                format!("{v:.3} ± {s:.3}")
            } else {
                format!("{v:.3}")
            }
        };
        table.push_str(&format!(
            "| {id} | OC{u_oc} vs OC{t_oc} | {:.0} | {:.0} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            cond.vx_m_s * 1000.0,
            cond.vy_m_s * 1000.0,
            pm(mean.max_dev_mm.x, sd.max_dev_mm.x),
            pm(mean.max_dev_mm.y, sd.max_dev_mm.y),
            pm(mean.max_dev_mm.z, sd.max_dev_mm.z),
            pm(mean.final_dx_pct.a, sd.final_dx_pct.a),
            pm(mean.final_dx_pct.b, sd.final_dx_pct.b),
            pm(mean.z_spread_ratio.a, sd.z_spread_ratio.a),
            pm(mean.z_spread_ratio.b, sd.z_spread_ratio.b),
            pm(mean.peak_connection_force_n, sd.peak_connection_force_n),
        ));
        if let (Some(u), Some(t)) = (find(u_oc, seeds[0]), find(t_oc, seeds[0])) {
            plots::comparison_plots(&out.join("plots"), id, (u_oc, t_oc), &u.samples, &t.samples)?;
        }
    }
    let doc = json!({
        "scale": scale.name(),
        "seeds": seeds.len(),
        "seed_list": seeds,
        "duration_s": duration,
        "comparisons": comparisons,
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
    let missing = if problems.is_empty() {
        String::new()
    } else {
        format!("\nNot compared:\n\n- {}\n", problems.join("\n- "))
    };
    let md = format!(
        "# tetherdem comparison ({} scale, {} seed{}, {duration} s)\n\n\
         Metrics as in MODEL.md; with several seeds, mean ± standard deviation over beds.\n\n\
         | comparison | conditions | Vx (mm/s) | Vy (mm/s) | max ΔX (mm) | max ΔY (mm) | max ΔZ (mm) | final ΔX a (%) | final ΔX b (%) | Z spread a | Z spread b | peak connection force (N) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n{table}\n\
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
