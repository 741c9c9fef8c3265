//! `vorocage merge`: the logs of an ensemble's shards joined into its
//! result.

use crate::error::CliError;
use crate::output::{check_writable, warn_duplicates, write_json};
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::analysis::stats::USUAL_RESAMPLES;
use vorocage::ensemble;
use vorocage::report::ensemble::summary_table;

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage merge shard-1.jsonl shard-2.jsonl --out ensemble.json")]
pub struct Args {
    /// The shards' logs (FILE.jsonl beside each shard's result), in any
    /// order.
    #[arg(required = true)]
    logs: Vec<PathBuf>,
    /// Bootstrap resamples over clusters for the 95 % percentile
    /// intervals (0: none); as for the unsplit run.
    #[arg(long, default_value_t = USUAL_RESAMPLES)]
    bootstrap: u32,
    /// The merged result (JSON).
    #[arg(long)]
    out: PathBuf,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    check_writable(&args.out)?;
    let merged = ensemble::merge(&args.logs)?;
    warn_duplicates(merged.duplicates);
    let result = ensemble::result(&merged.config, &merged.records, args.bootstrap);
    write_json(&args.out, &result)?;
    print!("{}", summary_table(&result));
    Ok(ExitCode::SUCCESS)
}
