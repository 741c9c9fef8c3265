//! `vorocage merge-cells`: the blocks of `voronoi --block` joined into the
//! cells of all points.

use crate::error::CliError;
use crate::output::{check_writable, write_out, Failure};
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::report::blocks::merge_blocks;

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage merge-cells cells-1.txt cells-2.txt --out cells.txt")]
pub struct Args {
    /// The N block files, in any order.
    #[arg(required = true)]
    blocks: Vec<PathBuf>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    if let Some(path) = &args.out {
        check_writable(path)?;
    }
    write_out(args.out.as_deref(), |w| {
        merge_blocks(&args.blocks, w).map_err(|e| Failure::Said(CliError::data(e.to_string())))
    })?;
    Ok(ExitCode::SUCCESS)
}
