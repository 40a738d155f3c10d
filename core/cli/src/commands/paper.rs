//! `tetherdem paper`: the study's operating conditions on one or more bed seeds.
//! Every run is a resumable shard in its own folder (see [`crate::shard`]); the
//! study merges them into its comparison, tables and plots (see [`crate::merge`]).
//! With one condition and `--seed`, it runs that shard alone, as a cluster job.

use crate::common::CliResult;
use crate::overrides::parse_sets;
use crate::shard::Shard;
use crate::shard::StudyOptions;
use crate::signals;
use crate::study::{
    check_seeds, parse_ocs, resume, run_study, shard_job, write_study, Study, StudyFlags,
};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `tetherdem paper`.
#[derive(Args)]
pub struct PaperArgs {
    #[command(flatten)]
    study: StudyFlags,
    /// Number of beds (seeds 1..=K); metrics are then means with standard deviations.
    #[arg(long, default_value_t = 1, conflicts_with = "seed")]
    seeds: u64,
    /// One bed seed K. With a single --oc, the run is one shard: its time series and
    /// manifest.json go to --out and nothing else is written (but the bed cache).
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder.
    #[arg(long, default_value = "out/paper")]
    out: PathBuf,
    /// Write ParaView frames every T simulated seconds (first seed only).
    #[arg(long)]
    vtk_every: Option<f64>,
    /// Record every run for the page's study replay: ten frames per simulated
    /// second (the detectors, the tether and the grains in motion) in each shard's
    /// replay.rec; the merge packs each comparison into replay_c{K}.bin.
    #[arg(long)]
    record: bool,
    /// Continue the shard or study in DIR from its last checkpoints (shards already
    /// done are kept). Its options come from its manifests; --jobs still applies.
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// Set a scenario key in every condition's scenario, KEY=VALUE (repeatable), e.g.
    /// `--set tether.attach_below_equator_deg=90`; recorded in the manifests, so a
    /// resume keeps it.
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "resume")]
    sets: Vec<String>,
}

/// Runs the selected conditions and writes every output.
pub fn paper(a: PaperArgs) -> CliResult<()> {
    signals::install()?;
    let workers = a.study.workers();
    if let Some(dir) = &a.resume {
        return resume(dir, workers);
    }
    let ocs = parse_ocs(&a.study.oc)?;
    check_seeds(a.seeds)?;
    let seeds: Vec<u64> = match a.seed {
        Some(0) => return Err("invalid --seed 0: allowed: 1 or more".into()),
        Some(k) => vec![k],
        None => (1..=a.seeds).collect(),
    };
    if let Some(t) = a.vtk_every {
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("invalid --vtk-every {t}: allowed: > 0 s"));
        }
    }
    let options = StudyOptions {
        vtk_every_s: a.vtk_every,
        record: a.record,
        overrides: parse_sets(&a.sets)?,
        ..a.study.options()?
    };
    // Validate every condition before anything is written.
    for &oc in &ocs {
        options
            .scenario(oc, seeds[0])?
            .validate()
            .map_err(|e| e.to_string())?;
    }
    if a.seed.is_some() && ocs.len() == 1 {
        let shard = Shard {
            dir: a.out.clone(),
            oc: ocs[0],
            seed: seeds[0],
            vtk_dir: a.vtk_every.map(|_| a.out.join("vtk")),
            options,
        };
        return shard_job(&shard, false);
    }
    let study = Study {
        options,
        ocs,
        seeds,
    };
    write_study(&a.out, &study)?;
    run_study(&a.out, &study, workers, false)
}
