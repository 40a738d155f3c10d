//! `tetherdem compare`: merge finished shards (runs of `paper`) into the comparison,
//! its tables and its plots (see [`crate::merge`]).

use crate::common::CliResult;
use crate::merge::{find_shards, merge};
use clap::Args;
use std::path::PathBuf;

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
