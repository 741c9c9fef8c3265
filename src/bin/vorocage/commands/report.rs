//! `vorocage report`: the whole study gathered, then written as a
//! document.

use crate::args::{at_least, point, threads_or_all};
use crate::error::CliError;
use crate::output::check_writable;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vorocage::geom::Dim;
use vorocage::io::lock::OutputLock;
use vorocage::report::study::write_report;
use vorocage::study;

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage report --out report --clusters 200")]
pub struct Args {
    /// Folder of the report (created; ensemble logs kept there for
    /// reuse).
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Clusters per method [default: each method's ensemble default]
    #[arg(long, value_parser = at_least::<1, u64>)]
    clusters: Option<u64>,
    /// Saved ensemble results or a packing (JSON) to use instead of
    /// running them.
    #[arg(long, num_args = 1.., value_name = "JSON")]
    from: Vec<PathBuf>,
    /// Worker threads; results do not depend on it [default: all cores]
    #[arg(long, value_parser = at_least::<1, u16>)]
    threads: Option<u16>,
    /// A reference packing (repeatable): a packing file, analysed as
    /// `vorocage analyze FILE` does with its defaults and the file's own
    /// box, or the JSON of `analyze --out` (for other options). Shown
    /// beside the methods and the packing in every comparison.
    #[arg(long, value_name = "FILE")]
    reference: Vec<PathBuf>,
    /// The label of each --reference, in order [default: its file stem]
    #[arg(long, value_name = "TEXT")]
    reference_label: Vec<String>,
    /// A point Z:PHI (contact number, volume fraction) the second line
    /// of phi against contacts is drawn through, for example the random
    /// loose packing's 4:0.55.
    #[arg(long, value_name = "Z:PHI", value_parser = point)]
    fit_through: Option<(f64, f64)>,
    /// Dimensions: 3, or 3,2 for the 2D ensembles' table too.
    #[arg(long, value_delimiter = ',', default_value = "3")]
    dim: Vec<Dim>,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    let Args {
        out,
        clusters,
        from,
        threads,
        reference,
        reference_label,
        fit_through,
        dim,
    } = args;
    if reference_label.len() > reference.len() {
        return Err(CliError::usage(format!(
            "{} --reference-label for {} --reference",
            reference_label.len(),
            reference.len()
        )));
    }
    if !dim.contains(&Dim::Three) {
        return Err(CliError::usage(
            "--dim: the report is of the 3D study; 3,2 adds the 2D table",
        ));
    }
    let extras = study::Extras {
        references: reference
            .into_iter()
            .enumerate()
            .map(|(k, r)| (r, reference_label.get(k).cloned()))
            .collect(),
        fit_through,
        with_2d: dim.contains(&Dim::Two),
    };
    let threads = threads_or_all(threads);
    let created = create_folder(&out)?;
    let done = write(&out, clusters, &from, threads, &extras);
    if done.is_err() && created {
        // Only when nothing was written in it: the logs are kept for reuse.
        let _ = std::fs::remove_dir(&out);
    }
    done
}

/// The report in `out`, which one run at a time writes.
fn write(
    out: &Path,
    clusters: Option<u64>,
    from: &[PathBuf],
    threads: usize,
    extras: &study::Extras,
) -> Result<ExitCode, CliError> {
    let document = out.join("report.md");
    check_writable(&document)?;
    let _lock = OutputLock::acquire(&document, false)
        .map_err(|e| CliError::data(format!("{e} (--out chooses another folder)")))?;
    let start = std::time::Instant::now();
    let study = study::gather(out, clusters, from, threads, extras, &mut |step| {
        eprintln!("report: {step}")
    })?;
    let path = write_report(out, &study)?;
    println!(
        "report {} in {:.1} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

/// Creates the report's folder, as every output a command writes, in a
/// folder that exists; true when it was not there before.
fn create_folder(out: &Path) -> Result<bool, CliError> {
    if out.is_dir() {
        return Ok(false);
    }
    check_writable(out)?;
    std::fs::create_dir(out)
        .map_err(|e| CliError::data(format!("{}: cannot create: {e}", out.display())))?;
    Ok(true)
}
