//! `tetherdem run`: one scenario, its final grains and its time series.

use crate::common::{check_settled, load_scenario, CliResult, Progress};
use crate::files::{
    contacts_path, read_bed_with_fixed, read_contacts, write_bed_with_fixed, write_contacts,
};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use tetherdem::bed::{check_grains, prep_time_bound, prepare_bed};
use tetherdem::run::Run;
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
                .map(|(k, v)| (k.trim().to_string(), crate::commands::sweep::parse_value(v)))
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
    // Through `Run`, so detectors.csv and events.csv mean what `paper`'s outputs
    // mean (the peak force is the peak since the last row).
    let mut run = Run::with_contacts(&s, &grains, &contacts).map_err(|e| e.to_string())?;
    run.world.fix_grains(&fixed);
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
            w.time_s(),
            w.kinetic_energy(),
            w.stats().count,
            w.grains().mean_speed(),
            w.stats().max_overlap_ratio
        )
    };
    row(&run.world, &mut ts).map_err(io)?;
    let mut pb = Progress::new(None, s.duration_s, "run");
    let mut last_good = run.world.grains().records();
    let mut last_good_t = 0.0;
    let has_detectors = !run.world.detectors().is_empty();
    // With detectors, their track in the columns of `paper`'s oc files, and their
    // bounce and wall events.
    let write_detectors = |run: &Run| -> CliResult<()> {
        if !has_detectors {
            return Ok(());
        }
        for (name, text) in [
            ("detectors.csv", run.csv()),
            ("events.csv", run.events.csv()),
        ] {
            let p = a.out.join(name);
            std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        Ok(())
    };
    while !run.finished() {
        let rows = run.samples.len();
        if let Err(e) = run.step() {
            pb.abandon();
            ts.flush().map_err(io)?;
            let p = a.out.join("grains_last_good.csv");
            write_bed_with_fixed(&p, &last_good, &fixed).map_err(|e| e.to_string())?;
            write_detectors(&run)?;
            return Err(format!(
                "{e}\n  time series up to t = {last_good_t:.4} s kept in {}; grains at that time in {}",
                ts_path.display(),
                p.display()
            ));
        }
        if run.samples.len() > rows {
            row(&run.world, &mut ts).map_err(io)?;
            last_good = run.world.grains().records();
            last_good_t = run.world.time_s();
            let w = &run.world;
            pb.set(
                w.time_s(),
                w.sleep().rule.enabled.then(|| w.awake_fraction()),
            );
        }
    }
    pb.finish();
    ts.flush().map_err(io)?;
    let w = &run.world;
    let steps = w.steps();
    let gf = a.out.join("grains_final.csv");
    write_bed_with_fixed(&gf, &w.grains().records(), &fixed).map_err(|e| e.to_string())?;
    write_contacts(&contacts_path(&gf), &w.contact_records()).map_err(|e| e.to_string())?;
    write_detectors(&run)?;
    println!(
        "ran {} grains for {:.3} s in {steps} steps of {:.3e} s\n  {}\n  {}",
        w.grains().len(),
        w.time_s(),
        w.dt(),
        gf.display(),
        ts_path.display()
    );
    if has_detectors {
        println!(
            "  {}\n  {}",
            a.out.join("detectors.csv").display(),
            a.out.join("events.csv").display()
        );
    }
    Ok(())
}
