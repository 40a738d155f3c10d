//! `tetherdem paper`: the study's operating conditions, run in parallel, compared,
//! tabulated and plotted.

use crate::common::{check_settled, CliResult, Progress};
use crate::{plots, vtk};
use clap::{Args, ValueEnum};
use indicatif::MultiProgress;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tetherdem::bed::{prep_time_bound, prepare_bed};
use tetherdem::hash::StateHasher;
use tetherdem::io::{contacts_path, read_bed, read_contacts, write_bed, write_contacts};
use tetherdem::metrics::Metrics;
use tetherdem::run::Run;
use tetherdem::{ContactRecord, GrainRecord, OperatingCondition, Scale, Scenario};

/// Scale of the study.
#[derive(Clone, Copy, ValueEnum)]
pub enum ScaleArg {
    /// At most a few thousand grains (the default; see the README).
    Reduced,
    /// MODEL.md at full size, about 162,000 grains.
    Full,
}

/// Arguments of `tetherdem paper`.
#[derive(Args)]
pub struct PaperArgs {
    /// Scale of the beds.
    #[arg(long, value_enum, default_value = "reduced")]
    scale: ScaleArg,
    /// Operating conditions to run, e.g. 1,2 or 1-6.
    #[arg(long, default_value = "1-6")]
    oc: String,
    /// Number of beds (seeds 1..=K); metrics are then means with standard deviations.
    #[arg(long, default_value_t = 1)]
    seeds: u64,
    /// Output folder.
    #[arg(long, default_value = "out/paper")]
    out: PathBuf,
    /// Folder of prepared beds, keyed by their parameters and seed.
    #[arg(long, default_value = "out/bed-cache")]
    cache: PathBuf,
    /// Write ParaView frames every T simulated seconds (first seed only).
    #[arg(long)]
    vtk_every: Option<f64>,
    /// Simulated duration (s), overriding the preset's 20 s.
    #[arg(long)]
    duration: Option<f64>,
    /// Parallel runs (default: the machine's cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Integrate every grain in every step (by default grains at rest sleep).
    #[arg(long)]
    no_sleep: bool,
}

fn parse_ocs(spec: &str) -> CliResult<Vec<u8>> {
    let mut out = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || {
            format!(
                "invalid --oc `{spec}`: allowed: numbers 1 to 6, as a list (1,2) or range (1-6)"
            )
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
        return Err(format!("invalid --oc `{spec}`: no condition selected"));
    }
    Ok(out)
}

/// The cache key of a bed: everything that shapes it, and its seed.
fn bed_key(s: &Scenario) -> String {
    let mut h = StateHasher::new();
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
    for chunk in parts.as_bytes().chunks(8) {
        let mut b = [0u8; 8];
        b[..chunk.len()].copy_from_slice(chunk);
        h.f64(f64::from_bits(u64::from_le_bytes(b)));
    }
    format!(
        "bed_{}_seed{}_{:016x}",
        s.name.split_whitespace().next().unwrap_or("bed"),
        s.bed.seed,
        h.finish()
    )
}

/// Runs `jobs` closures on up to `workers` threads, in order of index.
fn parallel<T: Send>(n: usize, workers: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|sc| {
        for _ in 0..workers.clamp(1, n.max(1)) {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                let r = f(i);
                if let Ok(mut v) = results.lock() {
                    v[i] = Some(r);
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect()
}

struct Outcome {
    oc: u8,
    seed: u64,
    samples: Vec<tetherdem::run::Sample>,
    error: Option<String>,
    wall_s: f64,
    awake: Option<[f64; 3]>,
}

/// Runs the selected conditions and writes every output.
pub fn paper(a: PaperArgs) -> CliResult<()> {
    let scale = match a.scale {
        ScaleArg::Reduced => Scale::Reduced,
        ScaleArg::Full => Scale::Full,
    };
    let ocs = parse_ocs(&a.oc)?;
    if a.seeds == 0 || a.seeds > 100 {
        return Err(format!("invalid --seeds {}: allowed: 1 to 100", a.seeds));
    }
    if let Some(t) = a.vtk_every {
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("invalid --vtk-every {t}: allowed: > 0 s"));
        }
    }
    let mut base = Scenario::preset(scale);
    if let Some(d) = a.duration {
        base.duration_s = d;
    }
    if a.no_sleep {
        base.sleep.enabled = false;
    }
    // Validate every condition before anything is written.
    for &oc in &ocs {
        let mut s = base.clone();
        s.apply_condition(&OperatingCondition::get(oc).map_err(|e| e.to_string())?);
        s.validate().map_err(|e| e.to_string())?;
    }
    let workers = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    std::fs::create_dir_all(&a.cache).map_err(|e| format!("{}: {e}", a.cache.display()))?;
    let started = std::time::Instant::now();
    let mp = MultiProgress::new();

    // Beds: one per seed, from the cache or prepared (in parallel).
    let seeds: Vec<u64> = (1..=a.seeds).collect();
    type Bed = (Vec<GrainRecord>, Vec<ContactRecord>);
    let beds: Vec<Result<Bed, String>> = parallel(seeds.len(), workers, |i| {
        let mut s = base.clone();
        s.bed.seed = seeds[i];
        let path = a.cache.join(format!("{}.csv", bed_key(&s)));
        // The contacts are written first and the grains last (each renamed into
        // place), so a bed file that exists has its contacts beside it.
        if let (Ok(b), Ok(Some(c))) = (read_bed(&path), read_contacts(&path)) {
            return Ok((b, c));
        }
        let mut pb = Progress::new(
            Some(&mp),
            prep_time_bound(&s),
            &format!("bed seed {}", seeds[i]),
        );
        let b = prepare_bed(&s, &mut |t| pb.set(t, None)).map_err(|e| e.to_string())?;
        pb.finish();
        // Preparation is deterministic and the key holds `bed.max_settle_time_s`, so
        // a bed that did not come to rest in time is cached too (with a warning):
        // preparing it again would give the same bed.
        check_settled(&b, &s, &format!("bed seed {}", seeds[i]));
        write_contacts(&contacts_path(&path), &b.contacts).map_err(|e| e.to_string())?;
        write_bed(&path, &b.grains).map_err(|e| e.to_string())?;
        Ok((b.grains, b.contacts))
    });
    let beds: Vec<Bed> = beds.into_iter().collect::<Result<_, _>>()?;

    // Runs: every (seed, condition), in parallel; both runs of a pair share the bed.
    let jobs: Vec<(usize, u8)> = (0..seeds.len())
        .flat_map(|k| ocs.iter().map(move |&o| (k, o)))
        .collect();
    let outcomes: Vec<Outcome> = parallel(jobs.len(), workers, |j| {
        let (k, oc) = jobs[j];
        let t0 = std::time::Instant::now();
        let cond = OperatingCondition::get(oc).expect("validated");
        let mut s = base.clone();
        s.bed.seed = seeds[k];
        s.apply_condition(&cond);
        let mut run = match Run::with_contacts(&s, &beds[k].0, &beds[k].1) {
            Ok(r) => r,
            Err(e) => {
                return Outcome {
                    oc,
                    seed: seeds[k],
                    samples: Vec::new(),
                    error: Some(e.to_string()),
                    wall_s: 0.0,
                    awake: None,
                }
            }
        };
        let mut pb = Progress::new(
            Some(&mp),
            s.duration_s,
            &format!("OC{oc} seed {}", seeds[k]),
        );
        let vtk_steps = a
            .vtk_every
            .filter(|_| k == 0)
            .map(|t| ((t / run.world.dt).round() as u64).max(1));
        let vtk_dir = a.out.join("vtk");
        let mut error = None;
        let mut frame = 0;
        while !run.finished() {
            if let Some(every) = vtk_steps {
                if run.world.steps % every == 0 {
                    if let Err(e) =
                        vtk::write_frame(&vtk_dir, &format!("oc{oc}"), frame, &run.world)
                    {
                        error = Some(format!("{}: {e}", vtk_dir.display()));
                        break;
                    }
                    frame += 1;
                }
            }
            if let Err(e) = run.step() {
                error = Some(e.to_string());
                break;
            }
            if run.world.steps % 200 == 0 {
                let w = &run.world;
                pb.set(w.time_s, w.sleep.enabled.then(|| w.awake_fraction()));
            }
        }
        pb.finish();
        Outcome {
            oc,
            seed: seeds[k],
            awake: run.world.sleep.enabled.then(|| run.awake_summary()),
            samples: run.samples,
            error,
            wall_s: t0.elapsed().as_secs_f64(),
        }
    });

    // Per-run CSVs.
    let mut failures = Vec::new();
    for o in &outcomes {
        let dirs: Vec<PathBuf> = if a.seeds == 1 {
            vec![a.out.clone()]
        } else if o.seed == 1 {
            vec![a.out.clone(), a.out.join(format!("seed{}", o.seed))]
        } else {
            vec![a.out.join(format!("seed{}", o.seed))]
        };
        let mut text = String::from(tetherdem::run::CSV_HEADER);
        text.push('\n');
        for s in &o.samples {
            text.push_str(&s.csv_row());
            text.push('\n');
        }
        for d in dirs {
            std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
            let p = d.join(format!("oc{}.csv", o.oc));
            std::fs::write(&p, &text).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        if let Some(e) = &o.error {
            failures.push(format!(
                "OC{} seed {}: {e} (rows up to the last good output kept)",
                o.oc, o.seed
            ));
        }
    }

    // Comparisons of the pairs that were run.
    let mut comparisons = Vec::new();
    let mut table = String::new();
    for (id, (u_oc, t_oc)) in [(1u8, (1u8, 2u8)), (2, (3, 4)), (3, (5, 6))] {
        if !(ocs.contains(&u_oc) && ocs.contains(&t_oc)) {
            continue;
        }
        let find = |oc: u8, seed: u64| outcomes.iter().find(|o| o.oc == oc && o.seed == seed);
        let per_seed: Vec<Metrics> = seeds
            .iter()
            .filter_map(|&sd| {
                // A run that stopped early is reported as failed, not compared.
                let (u, t) = (find(u_oc, sd)?, find(t_oc, sd)?);
                if u.error.is_some() || t.error.is_some() {
                    return None;
                }
                Metrics::compare(&u.samples, &t.samples)
            })
            .collect();
        if per_seed.is_empty() {
            continue;
        }
        let (mean, sd) = Metrics::mean_sd(&per_seed);
        let cond = OperatingCondition::get(u_oc).expect("valid");
        let mut entry = json!({
            "id": id,
            "ocs": [u_oc, t_oc],
            "vx_mm_s": (cond.vx_m_s * 1000.0).round() as i64,
            "vy_mm_s": (cond.vy_m_s * 1000.0).round() as i64,
        });
        let m = serde_json::to_value(mean).map_err(|e| e.to_string())?;
        let s = serde_json::to_value(sd).map_err(|e| e.to_string())?;
        if let (Value::Object(e), Value::Object(mo), Value::Object(so)) = (&mut entry, m, s) {
            for (k, v) in mo {
                e.insert(k, v);
            }
            if a.seeds > 1 {
                for (k, v) in so {
                    e.insert(format!("{k}_sd"), v);
                }
            }
        }
        comparisons.push(entry);
        let pm = |v: f64, s: f64| {
            if a.seeds > 1 {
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
        if let (Some(u), Some(t)) = (find(u_oc, 1), find(t_oc, 1)) {
            plots::comparison_plots(
                &a.out.join("plots"),
                id,
                (u_oc, t_oc),
                &u.samples,
                &t.samples,
            )?;
        }
    }
    let duration = base.duration_s;
    let doc = json!({
        "scale": scale.name(),
        "seeds": a.seeds,
        "duration_s": duration,
        "comparisons": comparisons,
    });
    let jp = a.out.join("comparison.json");
    std::fs::write(
        &jp,
        serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?,
    )
    .map_err(|e| format!("{}: {e}", jp.display()))?;
    let md = format!(
        "# tetherdem comparison ({} scale, {} seed{}, {duration} s)\n\n\
         Metrics as in MODEL.md; with several seeds, mean ± standard deviation over beds.\n\n\
         | comparison | conditions | Vx (mm/s) | Vy (mm/s) | max ΔX (mm) | max ΔY (mm) | max ΔZ (mm) | final ΔX a (%) | final ΔX b (%) | Z spread a | Z spread b | peak connection force (N) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n{table}\n\
         Runs: {}\n",
        scale.name(),
        a.seeds,
        if a.seeds == 1 { "" } else { "s" },
        outcomes.iter().map(|o| {
            let awake = o.awake.map_or(String::new(), |[lo, med, hi]| {
                format!(" (awake {:.1}/{:.1}/{:.1}% min/median/max)", 100.0 * lo, 100.0 * med, 100.0 * hi)
            });
            format!("OC{} seed {} {:.1} s wall{awake}", o.oc, o.seed, o.wall_s)
        }).collect::<Vec<_>>().join(", ")
    );
    let mdp = a.out.join("comparison.md");
    std::fs::write(&mdp, md).map_err(|e| format!("{}: {e}", mdp.display()))?;
    println!(
        "{} runs in {:.1} s wall; outputs in {}: oc*.csv, comparison.json, comparison.md, plots/{}",
        outcomes.len(),
        started.elapsed().as_secs_f64(),
        a.out.display(),
        if a.vtk_every.is_some() { ", vtk/" } else { "" }
    );
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("\n"))
    }
}
