//! `vorocage analyze`: a packing file's frames analysed, summarised as a
//! table, and written as the analysis document and per-sphere CSV.

use crate::args::{box_sides, cell_kind, three};
use crate::error::{with_flag, CliError};
use crate::output::{check_all_writable, emit, warn, write_json};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::analysis::packing::{CellKind, PackingSummary};
use vorocage::analysis::stats::{Bootstrap, USUAL_RESAMPLES};
use vorocage::analyze::{analyse_frames, Analysis, AnalyzeOptions, CONTACT_TOL, MARGIN};
use vorocage::io::sample::FrameSelection;
use vorocage::report::documents::AnalysisDocument;
use vorocage::report::ensemble::{frames_table, packing_table};
use vorocage::report::spheres::{per_sphere_header, per_sphere_rows};

#[derive(clap::Args)]
#[command(
    after_help = "Example: vorocage analyze packing.xyz --per-sphere spheres.csv --out analysis.json"
)]
pub struct Args {
    /// The packing: x y z [d] columns, extended XYZ, LAMMPS dump or .xyzd.
    file: PathBuf,
    /// Periodic box: one side (cube) or three; overrides the file's box.
    #[arg(long = "box", num_args = 1..=3, value_name = "L", allow_negative_numbers = true)]
    sides: Option<Vec<f64>>,
    /// The given box's tilts XY XZ YZ, as LAMMPS gives them (the triclinic
    /// box spanned by (LX, 0, 0), (XY, LY, 0), (XZ, YZ, LZ)).
    #[arg(long, num_args = 3, value_names = ["XY", "XZ", "YZ"], allow_negative_numbers = true, requires = "sides")]
    tilt: Option<Vec<f64>>,
    /// Gap, in diameters, below which two spheres touch (unequal spheres:
    /// in the pair's mean diameter).
    #[arg(long, default_value_t = CONTACT_TOL)]
    contact_tol: f64,
    /// Sphere diameter, when the file gives none (or to override it: all
    /// spheres of that size).
    #[arg(long)]
    diameter: Option<f64>,
    /// The cells of local phi and of the neighbours (Q4, Q6): voronoi or
    /// laguerre (power cells; for equal spheres the same cells) [default:
    /// laguerre when the file's diameters differ, voronoi otherwise]
    #[arg(long, value_name = "KIND", value_parser = cell_kind)]
    cells: Option<CellKind>,
    /// Finite samples: spheres closer than this (in diameters) to the
    /// edge of the sample are left out of the statistics.
    #[arg(long, default_value_t = MARGIN)]
    margin: f64,
    /// Ignore the file's box: analyse the spheres as a finite sample.
    #[arg(long, conflicts_with = "sides")]
    finite: bool,
    /// The spheres are soft (overlaps are expected): no warning for
    /// overlaps, and volume fractions above 1 are accepted.
    #[arg(long)]
    soft: bool,
    /// Frames of a trajectory (multi-frame extended XYZ or LAMMPS
    /// dump) to analyse: all, K, A:B or A:B:S (from 0, B excluded),
    /// each summarised and then pooled [default: 0, the first]
    #[arg(long, value_name = "SELECTION")]
    frames: Option<FrameSelection>,
    /// Also write one CSV row per sphere here (index, position,
    /// diameter, cell volume, local phi, contacts, Voronoi neighbours,
    /// Q4, Q6, weighted Q4 and Q6, rattler, locally jammed, excluded;
    /// a first column frame with --frames).
    #[arg(long, value_name = "FILE")]
    per_sphere: Option<PathBuf>,
    /// Bootstrap resamples over spheres (frames, when pooled) for the
    /// 95 % percentile intervals of the means, seed 1 (0: none).
    #[arg(long, default_value_t = USUAL_RESAMPLES)]
    bootstrap: u32,
    /// Also write the full result as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn exec(args: &Args) -> Result<ExitCode, CliError> {
    let options = AnalyzeOptions {
        sides: args.sides.as_deref().map(box_sides).transpose()?,
        tilts: args.tilt.as_deref().map(three),
        contact_tol: args.contact_tol,
        diameter: args.diameter,
        cells: args.cells,
        margin: args.margin,
        finite: args.finite,
        soft: args.soft,
        // Over spheres (frames, when pooled), seed 1.
        bootstrap: (args.bootstrap > 0).then_some(Bootstrap {
            resamples: args.bootstrap,
            seed: 1,
        }),
    };
    options.validate()?;
    check_all_writable(args.out.iter().chain(&args.per_sphere))?;
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{bar:40} frame {pos}/{len}, {elapsed} elapsed, {eta} left")
            .expect("a valid template"),
    );
    let analysis = analyse_frames(
        &args.file,
        args.frames,
        &options,
        &mut |w| warn(with_flag(&w)),
        &mut |done, of| {
            bar.set_length(of as u64);
            bar.set_position(done as u64);
        },
    )?;
    bar.finish_and_clear();
    let name = args.file.display().to_string();
    print!("{}", table(&name, &analysis));
    if let Some(path) = &args.per_sphere {
        emit(Some(path), &per_sphere_csv(&analysis))?;
    }
    if let Some(path) = &args.out {
        write_json(
            path,
            &AnalysisDocument::of_file(&name, &analysis, args.soft).to_value(),
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The summary of one frame, or each selected frame's and the pooled.
fn table(name: &str, analysis: &Analysis) -> String {
    match &analysis.pooled {
        None => {
            let f = &analysis.done[0];
            packing_table(name, f.format, &f.summary)
        }
        Some(pooled) => {
            let summaries: Vec<PackingSummary> =
                analysis.done.iter().map(|f| f.summary.clone()).collect();
            frames_table(name, &analysis.frames, &summaries, pooled)
        }
    }
}

/// A row per sphere, and with selected frames a first column frame.
fn per_sphere_csv(analysis: &Analysis) -> String {
    let selected = analysis.pooled.is_some();
    let mut csv = per_sphere_header(selected);
    for (&k, f) in analysis.frames.iter().zip(&analysis.done) {
        let frame = selected.then_some(k);
        csv.push_str(&per_sphere_rows(
            frame,
            &f.file_positions,
            f.diameter,
            &f.spheres,
        ));
    }
    csv
}
