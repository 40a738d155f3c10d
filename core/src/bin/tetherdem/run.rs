//! `tetherdem run`: one scenario, its final grains and its time series.

use crate::common::{check_settled, load_scenario, CliResult, Progress};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use tetherdem::bed::{check_grains, prep_time_bound, prepare_bed};
use tetherdem::io::{
    contacts_path, read_bed_with_fixed, read_contacts, write_bed_with_fixed, write_contacts,
};
use tetherdem::run::{Sample, CSV_HEADER};
use tetherdem::World;

/// Arguments of `tetherdem run`.
#[derive(Args)]
pub struct RunArgs {
    /// Scenario TOML (default: the reduced preset).
    scenario: Option<PathBuf>,
    /// Bed CSV to start from (overrides `bed.file`).
    #[arg(long)]
    grains: Option<PathBuf>,
    /// Gravity magnitude along −Y (m/s²), overriding `gravity_m_s2`.
    #[arg(long)]
    gravity: Option<f64>,
    /// Remove the floor and the side walls.
    #[arg(long)]
    no_walls: bool,
    /// Simulated duration (s), overriding `duration_s`.
    #[arg(long)]
    duration: Option<f64>,
    /// Time step (s), overriding `time_step.dt_s`.
    #[arg(long)]
    dt: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "out/run")]
    out: PathBuf,
    /// Integrate every grain in every step (by default grains at rest sleep).
    #[arg(long)]
    no_sleep: bool,
    /// Set a scenario key, KEY=VALUE (repeatable), e.g.
    /// `--set detectors.velocity_m_s=[0.1,-0.1,0]` or `--set tether.enabled=false`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

/// Runs the scenario.
pub fn run(a: RunArgs) -> CliResult<()> {
    let mut s = load_scenario(a.scenario.as_deref())?;
    let overrides = a
        .sets
        .iter()
        .map(|spec| {
            spec.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), crate::sweep::parse_value(v)))
                .ok_or_else(|| format!("invalid --set `{spec}`: allowed: KEY=VALUE"))
        })
        .collect::<CliResult<Vec<_>>>()?;
    s = crate::shard::with_overrides(&s, &overrides)?;
    if let Some(g) = &a.grains {
        s.bed.file = Some(g.display().to_string());
    }
    if let Some(g) = a.gravity {
        s.gravity_m_s2 = [0.0, -g, 0.0];
    }
    if a.no_walls {
        s.groove.walls = false;
    }
    if let Some(t) = a.duration {
        s.duration_s = t;
    }
    if let Some(dt) = a.dt {
        s.time_step.dt_s = Some(dt);
    }
    if a.no_sleep {
        s.sleep.enabled = false;
    }
    s.validate().map_err(|e| e.to_string())?;
    let (grains, contacts, fixed) = match &s.bed.file {
        Some(f) => {
            let p = std::path::Path::new(f);
            let (g, fixed) = read_bed_with_fixed(p).map_err(|e| e.to_string())?;
            check_grains(&s, &g).map_err(|e| format!("{f}: {e}"))?;
            (
                g,
                read_contacts(p)
                    .map_err(|e| e.to_string())?
                    .unwrap_or_default(),
                fixed,
            )
        }
        None => {
            let mut pb = Progress::new(None, prep_time_bound(&s), "bed");
            let b = prepare_bed(&s, &mut |t| pb.set(t, None)).map_err(|e| e.to_string())?;
            pb.finish();
            check_settled(&b, &s, "run");
            (b.grains, b.contacts, Vec::new())
        }
    };
    let mut w = World::new(&s, &grains).map_err(|e| e.to_string())?;
    w.fix_grains(&fixed);
    w.restore_contacts(&contacts)
        .map_err(|e| format!("bed contacts: {e}"))?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let ts_path = a.out.join("timeseries.csv");
    let file =
        std::fs::File::create(&ts_path).map_err(|e| format!("{}: {e}", ts_path.display()))?;
    let mut ts = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| format!("{}: {e}", ts_path.display());
    writeln!(
        ts,
        "t_s,kinetic_energy_j,contacts,mean_speed_m_s,max_overlap_ratio"
    )
    .map_err(io)?;
    let row = |w: &World, ts: &mut std::io::BufWriter<std::fs::File>| {
        writeln!(
            ts,
            "{:.6},{:.9e},{},{:.6e},{:.6e}",
            w.time_s,
            w.kinetic_energy(),
            w.stats.count,
            w.grains.mean_speed(),
            w.stats.max_overlap_ratio
        )
    };
    row(&w, &mut ts).map_err(io)?;
    let steps = (s.duration_s / w.dt).round() as u64;
    let every = ((s.output_interval_s / w.dt).round() as u64).max(1);
    let mut pb = Progress::new(None, s.duration_s, "run");
    let mut last_good = w.grains.records();
    let mut last_good_t = 0.0;
    // With detectors, their track in the columns of `tetherdem paper`'s oc files.
    let det_path = a.out.join("detectors.csv");
    let mut det_rows =
        (!w.detectors.is_empty()).then(|| format!("{CSV_HEADER}\n{}\n", Sample::of(&w).csv_row()));
    let write_det = |rows: &Option<String>| -> CliResult<()> {
        match rows {
            Some(text) => {
                std::fs::write(&det_path, text).map_err(|e| format!("{}: {e}", det_path.display()))
            }
            None => Ok(()),
        }
    };
    for k in 1..=steps {
        if let Err(e) = w.step() {
            pb.abandon();
            ts.flush().map_err(io)?;
            let p = a.out.join("grains_last_good.csv");
            write_bed_with_fixed(&p, &last_good, &fixed).map_err(|e| e.to_string())?;
            write_det(&det_rows)?;
            return Err(format!(
                "{e}\n  time series up to t = {last_good_t:.4} s kept in {}; grains at that time in {}",
                ts_path.display(),
                p.display()
            ));
        }
        if k % every == 0 || k == steps {
            row(&w, &mut ts).map_err(io)?;
            last_good = w.grains.records();
            last_good_t = w.time_s;
            if let Some(rows) = &mut det_rows {
                rows.push_str(&Sample::of(&w).csv_row());
                rows.push('\n');
            }
            pb.set(w.time_s, w.sleep.enabled.then(|| w.awake_fraction()));
        }
    }
    pb.finish();
    ts.flush().map_err(io)?;
    let gf = a.out.join("grains_final.csv");
    write_bed_with_fixed(&gf, &w.grains.records(), &fixed).map_err(|e| e.to_string())?;
    write_contacts(&contacts_path(&gf), &w.contact_records()).map_err(|e| e.to_string())?;
    write_det(&det_rows)?;
    println!(
        "ran {} grains for {:.3} s in {steps} steps of {:.3e} s\n  {}\n  {}",
        w.grains.len(),
        w.time_s,
        w.dt,
        gf.display(),
        ts_path.display()
    );
    if det_rows.is_some() {
        println!("  {}", det_path.display());
    }
    Ok(())
}
