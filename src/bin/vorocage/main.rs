//! The `vorocage` command line: parse, run a subcommand (`commands/`).

// `!(x > 0.0)` refuses NaN with the bad values on purpose (see lib.rs).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod args;
mod commands;
mod error;
mod output;
mod values;

use clap::{Parser, Subcommand};
use commands::{analyze, ensemble, generate, merge, merge_cells, packing, report, verify, voronoi};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    version,
    about = "Exact Voronoi geometry of random sphere packings",
    after_help = "Exit codes: 0 done, 1 an input or the work failed, 2 wrong arguments."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Voronoi cells of a point file: volume and neighbour count per point.
    Voronoi(voronoi::Args),
    /// Run the built-in self-checks and print what each measured; with the
    /// validation programs built, cross-check against CGAL and voro++.
    Verify(verify::Args),
    /// Grow an ensemble of clusters around a central sphere and print its
    /// shell-by-shell averages; the full result goes to --out as JSON.
    /// Finished clusters are logged beside it (FILE with extension .jsonl):
    /// run the same command again to resume an interrupted run.
    Ensemble(ensemble::Args),
    /// A dense random packing in a periodic cube by the modified mechanical
    /// contraction method. Writes FILE (JSON: positions, box, diameter, the
    /// volume fraction against the diameter) and FILE-stem.xyz (extended
    /// XYZ, for OVITO and `vorocage analyze`).
    Packing(packing::Args),
    /// Analyse a packing file: local phi from Voronoi cells, contacts against
    /// the tolerance, g(r), Q4/Q6, crystallinity. Reads `x y z [d]` columns,
    /// extended XYZ, LAMMPS dumps and binary .xyzd.
    Analyze(analyze::Args),
    /// The whole study as a document: every cluster method (3D) and a
    /// periodic packing, run or loaded, written as DIR/report.md with SVG
    /// figures and their CSV numbers.
    Report(report::Args),
    /// Merge the logs (.jsonl) of the shards of one ensemble into its result,
    /// exactly as one unsplit run would have written it.
    Merge(merge::Args),
    /// Join the blocks of `voronoi --block K/N` into the cells of all
    /// points, checking that every block and every cell is there once: the
    /// file `voronoi` writes without blocks, byte for byte.
    MergeCells(merge_cells::Args),
    /// Write a generated point set (a test input family) as a point file.
    Generate(generate::Args),
}

fn main() -> ExitCode {
    fixed_mmap_threshold();
    quiet_on_closed_pipe();
    let done = match Cli::parse().command {
        Command::Voronoi(args) => voronoi::exec(args),
        Command::Ensemble(args) => ensemble::exec(args),
        Command::Packing(args) => packing::exec(args),
        Command::Analyze(args) => analyze::exec(&args),
        Command::Report(args) => report::exec(args),
        Command::Merge(args) => merge::exec(args),
        Command::MergeCells(args) => merge_cells::exec(args),
        Command::Generate(args) => generate::exec(args),
        Command::Verify(args) => verify::exec(args),
    };
    done.unwrap_or_else(error::CliError::told)
}

/// glibc raises its mmap threshold after each large free, so a phase's
/// buffers are later served from the heap, where their holes stay resident
/// (a million cells peaked 14 % higher). A fixed threshold keeps every
/// allocation of 256 KiB or more in its own mapping, freed to the system.
fn fixed_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: changes a malloc parameter, before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 10);
    }
}

/// `vorocage ... | head` ends quietly when the reader goes, as Unix tools
/// do, instead of panicking on the failed write.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restores a signal's default, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
