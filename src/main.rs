//! The `vorocage` command line: parse, call the library, print.

// `!(x > 0.0)` refuses NaN with the bad values on purpose (see lib.rs).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::analysis::packing::{jamming_of_packing, pool_frames, CellKind, PackingSummary};
use vorocage::analysis::stats::{Bootstrap, USUAL_RESAMPLES};
use vorocage::analysis::tuning::{BALL_CENTRES, BALL_SHELLS};
use vorocage::analyze::{
    analyse_sample, outside_box_warning, AnalysedFrame, AnalyzeError, AnalyzeOptions, Remedy,
    Warning,
};
use vorocage::check::crosscheck::{Method, Tools};
use vorocage::check::families::{generate, radii_of, to_sphere_text, to_text, Family, Radii, Spec};
use vorocage::check::matrix::{self, markdown, run_matrix};
use vorocage::check::matrix::{speed_accuracy, speed_accuracy_csv};
use vorocage::check::verify;
use vorocage::cluster::mcm::Protocol;
use vorocage::ensemble::{self, Config, ConfigError, MethodOptions, Shard};
use vorocage::geom::predicates::Arithmetic;
use vorocage::geom::Dim;
use vorocage::io::points as input;
use vorocage::io::sample::{is_plain_columns, FrameSelection, Frames, Sample};
use vorocage::packing::{resume, PackingParams, Progress, Sizes};
use vorocage::report::blocks::merge_blocks;
use vorocage::report::cells::{
    write_cells, write_parts, CellsFormat, CellsSource, Parts, PartsError,
};
use vorocage::report::ensemble::{frames_table, packing_table, summary_table};
use vorocage::report::figures::{speed_accuracy_svg, SpeedPanel};
use vorocage::report::spheres::{per_sphere_header, per_sphere_json, per_sphere_rows};
use vorocage::report::study;
use vorocage::report::{write_atomic, write_atomic_with};
use vorocage::voronoi::{
    cells_by_parts, laguerre_table, periodic_parallelogram_cells, periodic_table, planar_cells,
    triclinic_cells, triclinic_laguerre_cells, CellRows, Triclinic, VoronoiError,
};

#[derive(Parser)]
#[command(
    name = "vorocage",
    version,
    about = "Exact Voronoi geometry of random sphere packings"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Voronoi cells of a point file: volume and neighbour count per point.
    Voronoi(VoronoiArgs),
    /// Run the built-in self-checks and print what each measured; with the
    /// validation programs built, cross-check against CGAL and voro++.
    Verify(VerifyArgs),
    /// Grow an ensemble of clusters around a central sphere and print its
    /// shell-by-shell averages; the full result goes to --out as JSON.
    /// Finished clusters are logged beside it (FILE with extension .jsonl):
    /// run the same command again to resume an interrupted run.
    Ensemble(EnsembleArgs),
    /// A dense random packing in a periodic cube by the modified mechanical
    /// contraction method. Writes FILE (JSON: positions, box, diameter, the
    /// volume fraction against the diameter) and FILE-stem.xyz (extended
    /// XYZ, for OVITO and `vorocage analyze`).
    Packing(PackingArgs),
    /// Analyse a packing file: local phi from Voronoi cells, contacts against
    /// the tolerance, g(r), Q4/Q6, crystallinity. Reads `x y z [d]` columns,
    /// extended XYZ, LAMMPS dumps and binary .xyzd.
    Analyze(AnalyzeArgs),
    /// The whole study as a document: every cluster method (3D) and a
    /// periodic packing, run or loaded, written as DIR/report.md with SVG
    /// figures and their CSV numbers.
    Report(ReportArgs),
    /// Merge the logs (.jsonl) of the shards of one ensemble into its result,
    /// exactly as one unsplit run would have written it.
    Merge(MergeArgs),
    /// Join the blocks of `voronoi --block K/N` into the cells of all
    /// points, checking that every block and every cell is there once: the
    /// file `voronoi` writes without blocks, byte for byte.
    MergeCells(MergeCellsArgs),
    /// Write a generated point set (a test input family) as a point file.
    Generate(GenerateArgs),
}

fn main() -> ExitCode {
    fixed_mmap_threshold();
    quiet_on_closed_pipe();
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("vorocage: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, String> {
    match cli.command {
        Command::Voronoi(args) => voronoi_command(args),
        Command::Ensemble(args) => ensemble_command(args),
        Command::Packing(args) => packing_command(args),
        Command::Analyze(args) => analyze_command(&args),
        Command::Report(args) => report_command(args),
        Command::Merge(args) => merge_command(args),
        Command::MergeCells(args) => merge_cells_command(args),
        Command::Generate(args) => generate_command(args),
        Command::Verify(args) => verify_command(args),
    }
}

#[derive(clap::Args)]
struct EnsembleArgs {
    /// How the clusters are grown.
    #[arg(long, value_enum)]
    method: vorocage::cluster::Method,
    /// 3 for spheres, 2 for disks.
    #[arg(long, default_value = "3")]
    dim: Dim,
    /// Clusters (default 1000; mcm 200, whose clusters take about a second each on one core).
    #[arg(long, value_parser = at_least::<1, u64>)]
    clusters: Option<u64>,
    /// Seed of every random number: cluster j draws from stream j of
    /// it, so the result does not depend on threads, resumes or shards.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Shells grown; the outer one closes the cells of the one inside it
    /// and is not reported.
    #[arg(long, default_value_t = 3, value_parser = at_least::<1, u32>)]
    shells: u32,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = at_least::<1, u16>)]
    threads: Option<u16>,
    /// Grow only shard K of N (clusters j with j mod N = K - 1); merge
    /// the shards' logs with `vorocage merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// droproll: spheres dropped after the parked first shell (default
    /// 500 in 3D, 100 in 2D: where shells 0 to 2 stop changing).
    #[arg(long, value_parser = at_least::<1, u32>)]
    drops: Option<u32>,
    /// mcm: gas spheres around the central one (default 0.64 (2K+3)^3
    /// for K shells: a ball of radius K + 1.5 at random close packing;
    /// 2D 0.82 (2K+3)^2; the piston: a ball of radius K + 3,
    /// 0.64 (2K+6)^3, 2D 0.82 (2K+6)^2).
    #[arg(long, value_parser = at_least::<4, u32>)]
    gas: Option<u32>,
    /// mcm: relative contraction per step (default 0.01).
    #[arg(long)]
    step: Option<f64>,
    /// mcm: pairwise sweeps per relaxation before it counts as stuck
    /// (protocols paper and halving-sweeps; default 1000).
    #[arg(long, value_parser = at_least::<1, u32>)]
    sweeps: Option<u32>,
    /// mcm: overlap that counts as removed (default 1e-10).
    #[arg(long)]
    overlap: Option<f64>,
    /// mcm: gap below which two spheres are in contact (default 1e-4).
    #[arg(long)]
    contact_tol: Option<f64>,
    /// mcm: when to stop and how overlaps are removed (default piston, the
    /// one whose shells are collectively jammed; paper is the original rule).
    #[arg(long, value_enum)]
    protocol: Option<Protocol>,
    /// Also write the first N clusters' coordinates, with each sphere's
    /// shell, as extended XYZ (FILE-clusters.xyz; OVITO opens it).
    #[arg(long, value_name = "N")]
    save_clusters: Option<usize>,
    /// Bootstrap resamples over clusters for the 95 % percentile
    /// intervals of the means, seeded by --seed (0: none).
    #[arg(long, default_value_t = USUAL_RESAMPLES)]
    bootstrap: u32,
    /// Result file (default ensemble-METHOD-DIMd.json).
    #[arg(long)]
    out: Option<PathBuf>,
    /// When another run is writing the same log, wait for it to finish
    /// instead of refusing.
    #[arg(long)]
    wait: bool,
}

#[derive(clap::Args)]
struct PackingArgs {
    /// Spheres (at least 32; default 1000, or as many as --diameters gives).
    #[arg(long, value_parser = at_least::<32, u64>)]
    n: Option<u64>,
    /// Log-normal diameters, `lognormal:SIGMA`: SIGMA the standard
    /// deviation of ln d (at most 1).
    #[arg(long, value_name = "lognormal:SIGMA", value_parser = lognormal, conflicts_with_all = ["bidisperse", "diameters"])]
    dist: Option<Sizes>,
    /// Two sizes, `RATIO:FRACTION`: a number fraction FRACTION of spheres
    /// RATIO times the diameter of the others (for example 1.4:0.5).
    #[arg(long, value_name = "RATIO:FRACTION", value_parser = bidisperse, conflicts_with = "diameters")]
    bidisperse: Option<Sizes>,
    /// One diameter per sphere from FILE (numbers separated by white
    /// space, `#` starts a comment): as many spheres, in any unit (the
    /// packing's sizes are relative to their mean).
    #[arg(long, value_name = "FILE")]
    diameters: Option<PathBuf>,
    /// Seed of the random start; it fixes the packing on any number of
    /// threads.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How the jamming point is reached: from-above or halving.
    #[arg(long, default_value = "from-above")]
    protocol: vorocage::packing::Protocol,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = at_least::<1, u16>)]
    threads: Option<u16>,
    /// Result file (JSON); the extended XYZ goes beside it.
    #[arg(long, default_value = "packing.json")]
    out: PathBuf,
}

#[derive(clap::Args)]
struct ReportArgs {
    /// Folder of the report (created; ensemble logs kept there for
    /// reuse).
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Clusters per method (default: each method's ensemble default).
    #[arg(long, value_parser = at_least::<1, u64>)]
    clusters: Option<u64>,
    /// Saved ensemble results or a packing (JSON) to use instead of
    /// running them.
    #[arg(long, num_args = 1.., value_name = "JSON")]
    from: Vec<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = at_least::<1, u16>)]
    threads: Option<u16>,
    /// A reference packing (repeatable): a packing file, analysed as
    /// `vorocage analyze FILE` does with its defaults and the file's own
    /// box, or the JSON of `analyze --out` (for other options). Shown
    /// beside the methods and the packing in every comparison.
    #[arg(long, value_name = "FILE")]
    reference: Vec<PathBuf>,
    /// The label of each --reference, in order (default: its file stem).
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

#[derive(clap::Args)]
struct MergeArgs {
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

#[derive(clap::Args)]
struct MergeCellsArgs {
    /// The N block files, in any order.
    #[arg(required = true)]
    blocks: Vec<PathBuf>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// The input family (those of the stability matrix and the
    /// cross-checks).
    #[arg(value_enum)]
    family: Family,
    /// Points, for the random families.
    #[arg(long, default_value_t = 1000)]
    n: usize,
    /// Unit cells per side, for the lattices.
    #[arg(long, default_value_t = 5)]
    cells: usize,
    /// Side of the cube the points fill.
    #[arg(long, default_value_t = 1.0)]
    side: f64,
    /// Move each coordinate by a uniform random amount up to this.
    #[arg(long, default_value_t = 0.0)]
    perturb: f64,
    /// Seed of the random families and of the perturbation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Spheres with log-normal radii, `MEDIAN:SIGMA`: MEDIAN exp(SIGMA z),
    /// z a standard normal deviate from the seed (rows `x y z r`, for
    /// `voronoi --radii`).
    #[arg(long, value_name = "MEDIAN:SIGMA", value_parser = lognormal_radii)]
    radii: Option<Radii>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `MEDIAN:SIGMA` of `generate --radii`.
fn lognormal_radii(s: &str) -> Result<Radii, String> {
    let (radius, sigma) =
        number_pair(s).ok_or_else(|| format!("expected MEDIAN:SIGMA (numbers), got {s:?}"))?;
    if !(radius.is_finite() && radius > 0.0 && sigma.is_finite() && sigma >= 0.0) {
        return Err(format!(
            "the median radius must be positive and sigma at least 0, got {s:?}"
        ));
    }
    Ok(Radii::Lognormal { radius, sigma })
}

fn ensemble_command(args: EnsembleArgs) -> Result<ExitCode, String> {
    let EnsembleArgs {
        method,
        dim,
        clusters,
        seed,
        shells,
        threads,
        shard,
        drops,
        gas,
        step,
        sweeps,
        overlap,
        contact_tol,
        protocol,
        save_clusters,
        bootstrap,
        out,
        wait,
    } = args;
    let options = MethodOptions {
        drops,
        gas,
        step,
        sweeps,
        overlap,
        contact_tol,
        protocol,
    };
    let config = Config {
        seed,
        shard,
        ..ensemble::default_config(method, dim, shells, clusters)
    }
    .with_options(&options)
    .map_err(|e| match e {
        // The library's option names, as the command line spells them.
        ConfigError::NotForMethod {
            option,
            applies,
            method,
        } => format!(
            "--{} applies to --method {applies}, not {method}",
            option.replace('_', "-")
        ),
        ConfigError::OutOfRange {
            option,
            range,
            value,
        } => format!(
            "--{} must be in {range}, got {value}",
            option.replace('_', "-")
        ),
    })?;
    let threads = threads_or_all(threads);
    run_ensemble(&config, threads, out, save_clusters, bootstrap, wait)
}

fn packing_command(args: PackingArgs) -> Result<ExitCode, String> {
    let PackingArgs {
        n,
        dist,
        bidisperse,
        diameters,
        seed,
        protocol,
        threads,
        out,
    } = args;
    let sizes = match (dist.or(bidisperse), diameters) {
        (Some(sizes), _) => sizes,
        (None, Some(path)) => Sizes::Given {
            diameters: read_diameters(&path)?,
        },
        (None, None) => Sizes::Equal,
    };
    let n = match (&sizes, n) {
        (Sizes::Given { diameters }, Some(n)) if n as usize != diameters.len() => {
            return Err(format!(
                "--n {n}, but --diameters gives {} diameters",
                diameters.len()
            ))
        }
        (Sizes::Given { diameters }, _) => diameters.len() as u64,
        (_, n) => n.unwrap_or(1000),
    };
    check_writable(&out)?;
    let threads = threads_or_all(threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
    let params = PackingParams {
        sizes,
        protocol,
        ..PackingParams::new(n as usize, seed)
    };
    pool.install(|| run_packing(&params, threads, &out))
}

/// `voronoi` or `laguerre`.
fn cell_kind(s: &str) -> Result<CellKind, String> {
    match s {
        "voronoi" => Ok(CellKind::Voronoi),
        "laguerre" => Ok(CellKind::Laguerre),
        _ => Err(format!("{s:?} is neither voronoi nor laguerre")),
    }
}

/// `lognormal:SIGMA`.
fn lognormal(s: &str) -> Result<Sizes, String> {
    let bad = || format!("{s:?} is not lognormal:SIGMA (for example lognormal:0.2)");
    let sigma = s.strip_prefix("lognormal:").ok_or_else(bad)?;
    let sigma: f64 = sigma.trim().parse().map_err(|_| bad())?;
    let sizes = Sizes::Lognormal { sigma };
    sizes.relative(1, 0).map_err(|e| e.to_string())?;
    Ok(sizes)
}

/// `RATIO:FRACTION`.
fn bidisperse(s: &str) -> Result<Sizes, String> {
    let (ratio, fraction) = number_pair(s)
        .ok_or_else(|| format!("{s:?} is not RATIO:FRACTION (for example 1.4:0.5)"))?;
    let sizes = Sizes::Bidisperse { ratio, fraction };
    sizes.relative(1, 0).map_err(|e| e.to_string())?;
    Ok(sizes)
}

/// The diameters of `--diameters FILE`, each checked where it stands.
fn read_diameters(path: &std::path::Path) -> Result<Vec<f64>, String> {
    let text = vorocage::io::text::read_text(path).map_err(|e| match e.line() {
        Some(line) => format!("{}:{line}: {e}", path.display()),
        None => format!("{}: {e}", path.display()),
    })?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for word in line.split_whitespace() {
            match word.parse::<f64>() {
                Ok(d) if d.is_finite() && d > 0.0 => out.push(d),
                _ => {
                    return Err(format!(
                        "{}:{}: {} is not a positive diameter",
                        path.display(),
                        k + 1,
                        vorocage::io::text::quote(word)
                    ))
                }
            }
        }
    }
    if out.is_empty() {
        return Err(format!("{}: no diameters", path.display()));
    }
    Ok(out)
}

fn report_command(args: ReportArgs) -> Result<ExitCode, String> {
    let ReportArgs {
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
        return Err(format!(
            "{} --reference-label for {} --reference",
            reference_label.len(),
            reference.len()
        ));
    }
    if !dim.contains(&Dim::Three) {
        return Err("--dim: the report is of the 3D study; 3,2 adds the 2D table".into());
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
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    check_writable(&out.join("report.md"))?;
    let start = std::time::Instant::now();
    let study = study::gather(&out, clusters, &from, threads, &extras).map_err(report_message)?;
    let path = study::write_report(&out, &study).map_err(report_message)?;
    println!(
        "report {} in {:.1} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

fn merge_command(args: MergeArgs) -> Result<ExitCode, String> {
    let MergeArgs {
        logs,
        bootstrap,
        out,
    } = args;
    check_writable(&out)?;
    let merged = ensemble::merge(&logs).map_err(|e| ensemble_message(&e))?;
    warn_duplicates(merged.duplicates);
    let result = ensemble::result(&merged.config, &merged.records, bootstrap);
    write_json(&out, &result)?;
    print!("{}", summary_table(&result));
    Ok(ExitCode::SUCCESS)
}

fn merge_cells_command(args: MergeCellsArgs) -> Result<ExitCode, String> {
    let MergeCellsArgs { blocks, out } = args;
    if let Some(path) = &out {
        check_writable(path)?;
    }
    write_out(out.as_deref(), |w| {
        merge_blocks(&blocks, w).map_err(|e| Failure::Said(e.to_string()))
    })?;
    Ok(ExitCode::SUCCESS)
}

fn generate_command(args: GenerateArgs) -> Result<ExitCode, String> {
    let GenerateArgs {
        family,
        n,
        cells,
        side,
        perturb,
        seed,
        radii,
        out,
    } = args;
    if !(side.is_finite() && side > 0.0) {
        return Err(format!("--side must be finite and positive, got {side}"));
    }
    if let Some(path) = &out {
        check_writable(path)?;
    }
    let spec = Spec {
        family,
        n,
        cells,
        side,
        perturb,
        seed,
    };
    let points = generate(&spec);
    let header = format!("vorocage generate {spec:?}");
    let text = match radii {
        Some(radii) => to_sphere_text(
            &points,
            &radii_of(radii, &points, seed),
            &format!("{header}, radii {radii:?}"),
        ),
        None => to_text(&points, &header),
    };
    emit(out.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}

/// A whole number of at least `MIN`, refused with a message that says so
/// (clap's ranges print their upper bound, 2^64 - 1).
fn at_least<const MIN: u64, T: TryFrom<u64>>(s: &str) -> Result<T, String> {
    let n: u64 = s
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number"))?;
    if n < MIN {
        return Err(format!("must be at least {MIN}, got {n}"));
    }
    T::try_from(n).map_err(|_| format!("{n} is too large"))
}

/// `Z:PHI`, a point of the phi-contacts plane.
fn point(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("{s:?} is not Z:PHI (for example 4:0.55)");
    let (z, phi) = number_pair(s).ok_or_else(bad)?;
    if !(z.is_finite() && phi.is_finite()) {
        return Err(bad());
    }
    Ok((z, phi))
}

/// `A:B`, two numbers (spaces around each allowed).
fn number_pair(s: &str) -> Option<(f64, f64)> {
    let (a, b) = s.split_once(':')?;
    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
}

/// `--threads`, or all cores.
fn threads_or_all(threads: Option<u16>) -> usize {
    threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |t| t as usize,
    )
}

fn run_ensemble(
    config: &Config,
    threads: usize,
    out: Option<PathBuf>,
    save_clusters: Option<usize>,
    bootstrap: u32,
    wait: bool,
) -> Result<ExitCode, String> {
    let out = out.unwrap_or_else(|| {
        let shard = config.shard.map_or(String::new(), |s| {
            format!("-shard-{}-of-{}", s.index, s.count)
        });
        let method = config.method.name();
        PathBuf::from(format!("ensemble-{method}-{}d{shard}.json", config.dim))
    });
    check_writable(&out)?;
    let log = ensemble::log_path(&out);
    let total = config.indices().count() as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} clusters, {elapsed} elapsed, {eta} left",
        )
        .expect("a valid template"),
    );
    let start = std::time::Instant::now();
    let open = ensemble::open_log(config, &log, wait).map_err(|e| ensemble_message(&e))?;
    warn_duplicates(open.duplicates);
    let reused = open.reused();
    if reused > 0 {
        eprintln!(
            "resuming: {reused} of {total} clusters reused from the log {} (delete it to grow them again)",
            log.display()
        );
    }
    bar.set_position(reused as u64);
    let records = open
        .grow(threads, &|| bar.inc(1))
        .map_err(|e| ensemble_message(&e))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let result = ensemble::result(config, &records, bootstrap);
    write_json(&out, &result)?;
    print!("{}", summary_table(&result));
    if reused > 0 {
        println!(
            "{reused} clusters reused from the log {}, {} grown",
            log.display(),
            records.len() - reused
        );
    }
    println!(
        "{} clusters in {seconds:.1} s on {}; result {} (log {})",
        records.len(),
        threads_phrase(threads),
        out.display(),
        log.display()
    );
    if let Some(n) = save_clusters {
        let stem = out
            .file_stem()
            .map_or("ensemble".into(), |s| s.to_string_lossy().into_owned());
        let path = out.with_file_name(format!("{stem}-clusters.xyz"));
        emit(Some(&path), &ensemble::clusters_xyz(config, n))?;
        println!(
            "first {} clusters' coordinates: {}",
            n.min(records.len()),
            path.display()
        );
    }
    if config.shard.is_some() {
        println!(
            "this is one shard: merge the shards' logs with `vorocage merge LOG... --out FILE`"
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn run_packing(
    params: &PackingParams,
    threads: usize,
    out: &std::path::Path,
) -> Result<ExitCode, String> {
    let (n, seed) = (params.spheres, params.seed);
    let stem = out
        .file_stem()
        .map_or("packing".into(), |s| s.to_string_lossy().into_owned());
    let saved = out.with_file_name(format!("{stem}.progress.json"));
    let progress = match read_progress(&saved, params)? {
        Some(p) => {
            eprintln!(
                "resuming from {} (round {} of {})",
                saved.display(),
                p.round,
                params.rounds
            );
            p
        }
        None => Progress::start(params).map_err(|e| e.to_string())?,
    };
    let bar = ProgressBar::new(params.rounds as u64).with_style(
        ProgressStyle::with_template("{bar:40} round {pos}/{len}, {msg}, {elapsed}")
            .expect("a valid template"),
    );
    bar.set_position(progress.round as u64);
    let start = std::time::Instant::now();
    let mut last_save = start;
    let mut save = |p: &Progress| {
        if last_save.elapsed() < SAVE_PROGRESS_EVERY || p.is_done() {
            return;
        }
        if let Err(e) = write_atomic(&saved, p.to_json().as_bytes()) {
            bar.suspend(|| {
                eprintln!(
                    "vorocage: warning: {}: cannot save progress: {e}",
                    saved.display()
                )
            });
        }
        last_save = std::time::Instant::now();
    };
    let packing = resume(
        progress,
        &|round, phi| {
            bar.set_position(round as u64);
            bar.set_message(format!("phi {phi:.5}"));
        },
        &mut save,
    )
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    write_json(
        out,
        &serde_json::json!({"schema": "vorocage-packing/1", "packing": &packing}),
    )?;
    let xyz = out.with_file_name(format!("{stem}.xyz"));
    let l = packing.side;
    let mut text = format!(
        "{}\nLattice=\"{l} 0 0 0 {l} 0 0 0 {l}\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\" phi={} seed={seed}\n",
        packing.positions.len(),
        packing.phi
    );
    // "X": a neutral type (ASE's dummy atom), not an element.
    let diameter = |i: usize| {
        packing
            .diameters
            .get(i)
            .copied()
            .unwrap_or(packing.diameter)
    };
    for (i, p) in packing.positions.iter().enumerate() {
        text.push_str(&format!(
            "X {} {} {} {}\n",
            p[0],
            p[1],
            p[2],
            0.5 * diameter(i)
        ));
    }
    emit(Some(&xyz), &text)?;
    if saved.exists() {
        std::fs::remove_file(&saved)
            .map_err(|e| format!("{}: cannot remove: {e}", saved.display()))?;
    }
    println!(
        "{n} spheres, seed {seed}: phi = {:.5} after {} growth steps, {} FIRE iterations, {} rounds ({} relaxations unconverged); largest overlap {:.1e} diameters",
        packing.phi, packing.growth_steps, packing.iterations, params.rounds, packing.unconverged, packing.max_overlap
    );
    let unit: Vec<[f64; 3]> = packing
        .positions
        .iter()
        .map(|q| q.map(|x| x / packing.diameter))
        .collect();
    let sides = [packing.side / packing.diameter; 3];
    let sizes: Vec<f64> = packing
        .diameters
        .iter()
        .map(|d| d / packing.diameter)
        .collect();
    if !sizes.is_empty() {
        let largest = sizes.iter().copied().fold(0.0, f64::max);
        let smallest = sizes.iter().copied().fold(f64::INFINITY, f64::min);
        println!("diameters from {smallest:.4} to {largest:.4} of the mean {:.6}; gaps relative to each pair's mean diameter", packing.diameter);
    }
    for tol in [1e-6, 1e-4] {
        let (d, balls) = jamming_of_packing(&unit, &sizes, sides, tol);
        let rattlers = d.rattler.iter().filter(|&&r| r).count();
        let kept = unit.len() - rattlers;
        let contacts: u64 = (0..unit.len())
            .filter(|&i| !d.rattler[i])
            .map(|i| d.contacts[i] as u64)
            .sum();
        let jammed = d.locally_jammed.iter().filter(|&&j| j).count();
        println!(
            "gaps up to {tol:e}: non-rattler contact number {:.4}, rattlers {:.4}, locally jammed {:.4} of non-rattlers, Maxwell excess {} ({})",
            contacts as f64 / kept.max(1) as f64,
            rattlers as f64 / unit.len() as f64,
            jammed as f64 / kept.max(1) as f64,
            d.excess(),
            if d.excess() < 0 { "hypostatic" } else { "not hypostatic" }
        );
        println!(
            "  balls of {BALL_SHELLS} shells around up to {BALL_CENTRES} non-rattlers, the rest held: {}",
            balls
        );
    }
    println!("volume fraction against diameter (every tenth point and the last):");
    let curve = &packing.curve;
    for (k, c) in curve.iter().enumerate() {
        if k % 10 == 0 || k + 1 == curve.len() {
            println!(
                "  diameter {:.6}  box {:.6}  phi {:.5}",
                c.diameter, c.side, c.phi
            );
        }
    }
    println!(
        "{seconds:.1} s on {}; result {} and {}",
        threads_phrase(threads),
        out.display(),
        xyz.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[derive(clap::Args)]
struct VoronoiArgs {
    /// The points: one per line, whitespace-separated coordinates, `#`
    /// comments; or (3D) an extended XYZ file, a LAMMPS dump, a .xyzd or a
    /// packing JSON, whose box is used unless --box is given.
    file: PathBuf,
    /// 3 for spheres, 2 for disks.
    #[arg(long, default_value = "3")]
    dim: Dim,
    /// Periodic box: one side (cube, square) or three (2D two); points
    /// outside are wrapped.
    #[arg(long = "box", num_args = 1..=3, value_name = "L", allow_negative_numbers = true)]
    side: Option<Vec<f64>>,
    /// The periodic box's tilts, as LAMMPS gives them: 2D one, XY (the
    /// parallelogram spanned by (LX, 0) and (XY, LY)); 3D three, XY XZ YZ
    /// (the triclinic box spanned by (LX, 0, 0), (XY, LY, 0), (XZ, YZ, LZ)).
    #[arg(
        long,
        num_args = 1..=3,
        value_name = "T",
        requires = "side",
        allow_negative_numbers = true
    )]
    tilt: Option<Vec<f64>>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// text: index volume neighbour-count; table: the neighbours too;
    /// json: facet areas too; csv: with a header row.
    #[arg(long, value_enum, default_value_t = CellsFormat::Text)]
    format: CellsFormat,
    /// Print the time and peak memory of each phase on standard error.
    #[arg(long)]
    timings: bool,
    /// Decide signs in plain f64 instead of exactly: a deliberately
    /// fragile baseline for the stability matrix, never for results.
    #[arg(long)]
    naive_predicates: bool,
    /// 3D: write the cells as the spatial parts finish, part by part (each
    /// part's rows in index order, every row with its index), holding a
    /// part per thread instead of all cells: for sets too large to hold.
    #[arg(long)]
    stream: bool,
    /// 3D: only block K of N (1 <= K <= N; a job array's task), the K-th of
    /// N spatial parts, its rows in index order (text or table format).
    /// `vorocage merge-cells` joins the N blocks into the file a run
    /// without blocks writes, byte for byte.
    #[arg(long, value_name = "K/N", conflicts_with = "stream")]
    block: Option<Block>,
    /// 3D: Laguerre (radical) cells of spheres of their own sizes: plain
    /// columns x y z r, or the radii of an extended XYZ, LAMMPS dump or
    /// .xyzd file. A sphere whose power cell is empty (hidden by larger
    /// neighbours) gets volume 0 and no neighbours. Free or in a periodic
    /// box, orthorhombic or tilted.
    #[arg(long, conflicts_with_all = ["stream", "block", "naive_predicates"])]
    radii: bool,
}

/// Block K of N, 1-based as job arrays count.
#[derive(Clone, Copy, Debug)]
struct Block {
    index: usize,
    count: usize,
}

impl std::str::FromStr for Block {
    type Err = String;
    fn from_str(s: &str) -> Result<Block, String> {
        let (index, count) = ensemble::k_of_n(s, "block")?;
        Ok(Block {
            index: index as usize,
            count: count as usize,
        })
    }
}

fn voronoi_command(args: VoronoiArgs) -> Result<ExitCode, String> {
    let VoronoiArgs {
        file,
        dim,
        side,
        tilt,
        out,
        format,
        timings,
        naive_predicates,
        stream,
        block,
        radii,
    } = args;
    let name = file.display().to_string();
    if radii {
        let sides = side.as_deref().map(box_sides).transpose()?;
        let tilt = tilt.as_ref().map(|t| [t[0], t[1], t[2]]);
        return laguerre_command(&file, dim, sides, tilt, out.as_deref(), format, timings);
    }
    if dim == Dim::Two && (stream || block.is_some()) {
        return Err("--stream and --block are for 3D cells".into());
    }
    if let Some(t) = &tilt {
        if t.len() != dim.count() * (dim.count() - 1) / 2 {
            return Err(format!(
                "--tilt takes {} in {dim}D (XY{}), got {}",
                if dim == Dim::Two {
                    "one tilt"
                } else {
                    "three tilts"
                },
                if dim == Dim::Two { "" } else { " XZ YZ" },
                t.len()
            ));
        }
        if let Some(bad) = t.iter().find(|x| !x.is_finite()) {
            return Err(format!("--tilt must be finite, got {bad}"));
        }
        if stream || block.is_some() {
            return Err("--stream and --block are for untilted boxes".into());
        }
    }
    if block.is_some() && !matches!(format, CellsFormat::Text | CellsFormat::Table) {
        return Err("--block writes text or table rows (the formats merge-cells joins)".into());
    }
    // In 2D a side (a square) or two; in 3D one (a cube) or three.
    let given = side.clone();
    let side = match (dim, side.as_deref()) {
        (Dim::Two, Some([a, b, c])) => {
            return Err(format!(
                "--box with --dim 2 takes one side or two, got {a} {b} {c}"
            ))
        }
        (Dim::Two, Some(_)) | (_, None) => None,
        (_, Some(l)) => Some(box_sides(l)?),
    };
    let planar_box = match (dim, given.as_deref()) {
        (Dim::Two, Some(l)) => Some(planar_sides(l)?),
        _ => None,
    };
    if let Some(path) = &out {
        check_writable(path)?;
    }
    let arithmetic = if naive_predicates {
        Arithmetic::Naive
    } else {
        Arithmetic::Exact
    };
    let mut clock = Phases::new(timings);
    // The header says the box the cells were computed in (read from the
    // file when --box is not given).
    let source_of = |sides: Option<Vec<f64>>, tilt: Option<Vec<f64>>| CellsSource {
        input: &name,
        dim,
        periodic_box: sides,
        tilt,
        laguerre: false,
    };
    let keep = format.keep();
    let write = |source: &CellsSource, rows: &dyn CellRows| -> Result<(), String> {
        write_out(out.as_deref(), |w| {
            Ok(write_cells(w, source, rows, format)?)
        })
    };
    match (dim, side) {
        (Dim::Two, _) => {
            let points = input::read_points::<2>(&file).map_err(|e| e.to_string())?;
            clock.done("read");
            let cells = match planar_box {
                Some(l) => {
                    let xy = tilt.as_ref().map_or(0.0, |t| t[0]);
                    periodic_parallelogram_cells(&points, l, xy)
                }
                None => planar_cells(&points),
            }
            .map_err(|e| {
                let places = Places::Columns(file.clone());
                let place = |i: usize| places.of(i);
                format!("{name}: {}", e.explain(planar_box.is_some(), &place))
            })?;
            clock.done("cells");
            write(
                &source_of(planar_box.map(|l| l.to_vec()), tilt.clone()),
                &cells,
            )?;
        }
        (_, given) => {
            let Points3 {
                points,
                side,
                tilts,
                places,
                ..
            } = read_3d(&file, given, false)?;
            let tilts = tilt.as_ref().map(|t| [t[0], t[1], t[2]]).or(tilts);
            let source = source_of(side.map(|l| l.to_vec()), tilts.map(|t| t.to_vec()));
            clock.done("read");
            let explained = |e: VoronoiError| {
                format!("{name}: {}", e.explain(side.is_some(), &|i| places.of(i)))
            };
            if let (Some(l), Some(t)) = (side, tilts) {
                if stream || block.is_some() {
                    return Err("--stream and --block are for untilted boxes".into());
                }
                let cell = Triclinic::new(l, t).map_err(explained)?;
                let cells = triclinic_cells(&points, &cell).map_err(explained)?;
                clock.done("cells");
                write(&source, &cells)?;
                clock.done("write");
                return Ok(ExitCode::SUCCESS);
            }
            if let Some(l) = side {
                warn_outside_box(&name, &points, l);
            }
            let parts = match (stream, block) {
                (_, Some(b)) if b.count > points.len() => {
                    return Err(format!(
                        "--block {}/{}: {name} has only {} points",
                        b.index,
                        b.count,
                        points.len()
                    ))
                }
                (_, Some(b)) => Some(Parts::Block {
                    index: b.index,
                    count: b.count,
                }),
                (true, None) => Some(Parts::Streamed),
                (false, None) => None,
            };
            if let Some(parts) = parts {
                write_out(out.as_deref(), |w| {
                    write_parts(w, &source, points, side, arithmetic, format, parts).map_err(|e| {
                        match e {
                            PartsError::Cells(e) => Failure::Said(explained(e)),
                            PartsError::Write(e) => Failure::Io(e),
                        }
                    })
                })?;
                clock.done("cells");
            } else if let Some(l) = side {
                let table = periodic_table(points, l, arithmetic, keep).map_err(explained)?;
                clock.done("periodic cells");
                write(&source, &table)?;
            } else {
                let table = cells_by_parts(points, arithmetic, keep, &mut |p| clock.done(p))
                    .map_err(explained)?;
                clock.done("cells");
                write(&source, &table)?;
            }
        }
    }
    clock.done("write");
    Ok(ExitCode::SUCCESS)
}

/// `voronoi --radii`: Laguerre cells of spheres, in open space or a
/// periodic box (`--box` and `--tilt`, else the file's), orthorhombic or
/// triclinic.
fn laguerre_command(
    file: &std::path::Path,
    dim: Dim,
    given: Option<[f64; 3]>,
    tilt: Option<[f64; 3]>,
    out: Option<&std::path::Path>,
    format: CellsFormat,
    timings: bool,
) -> Result<ExitCode, String> {
    let name = file.display().to_string();
    if dim == Dim::Two {
        return Err("--radii is for 3D cells".into());
    }
    if let Some(path) = out {
        check_writable(path)?;
    }
    let mut clock = Phases::new(timings);
    let Points3 {
        points,
        side: sides,
        tilts,
        places,
        radii,
    } = read_3d(file, given, true)?;
    let tilts = tilt.or(tilts);
    let radii = radii.expect("read with radii");
    clock.done("read");
    let explained = |e: VoronoiError| match e {
        VoronoiError::BadRadius { index, radius } => format!(
            "{name}: {}: the radius {radius} is not a finite, non-negative number",
            places.of(index)
        ),
        e => format!("{name}: {}", e.explain(sides.is_some(), &|i| places.of(i))),
    };
    let source = CellsSource {
        input: &name,
        dim,
        periodic_box: sides.map(|l| l.to_vec()),
        tilt: tilts.filter(|_| sides.is_some()).map(|t| t.to_vec()),
        laguerre: true,
    };
    if let (Some(l), Some(t)) = (sides, tilts) {
        let cell = Triclinic::new(l, t).map_err(explained)?;
        let cells = triclinic_laguerre_cells(&points, &radii, &cell).map_err(explained)?;
        clock.done("cells");
        write_out(out, |w| Ok(write_cells(w, &source, &cells, format)?))?;
        clock.done("write");
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(l) = sides {
        warn_outside_box(&name, &points, l);
    }
    let keep = format.keep();
    let table = laguerre_table(&points, &radii, sides, keep).map_err(explained)?;
    clock.done("cells");
    write_out(out, |w| Ok(write_cells(w, &source, &table, format)?))?;
    clock.done("write");
    Ok(ExitCode::SUCCESS)
}

#[derive(clap::Args)]
struct VerifyArgs {
    /// Where `cgal_cells` and `voro_cells` are (default: validation/bin,
    /// when it exists).
    #[arg(long, value_name = "DIR")]
    against: Option<PathBuf>,
    /// Also run every method on every family and write the stability
    /// matrix (Markdown) here.
    #[arg(long, value_name = "FILE")]
    stability: Option<PathBuf>,
    /// Also run every method on every family and draw time per cell
    /// against the worst volume error as SVG here (CSV beside it).
    #[arg(long, value_name = "FILE")]
    chart: Option<PathBuf>,
    /// Largest random input of the cross-checks.
    #[arg(long, default_value_t = 100_000)]
    largest: usize,
    /// Seconds before a cross-checked run counts as a hang.
    #[arg(long, default_value_t = 60.0)]
    timeout: f64,
}

fn verify_command(args: VerifyArgs) -> Result<ExitCode, String> {
    let VerifyArgs {
        against,
        stability,
        chart,
        largest,
        timeout,
    } = args;
    let mut checks = verify::run_builtin();
    let default_bin = PathBuf::from("validation/bin");
    let bin = against.or_else(|| default_bin.is_dir().then_some(default_bin));
    let skipped = match &bin {
        Some(dir) if !dir.is_dir() => {
            return Err(format!("--against {}: no such directory", dir.display()))
        }
        Some(dir) => {
            let tools = Tools {
                vorocage: std::env::current_exe().map_err(|e| e.to_string())?,
                validation_bin: Some(dir.clone()),
            };
            let methods: &[Method] = if stability.is_some() || chart.is_some() {
                &Method::ALL
            } else {
                &[
                    Method::Vorocage,
                    Method::CgalExact,
                    Method::CgalInexact,
                    Method::VoroPlusPlus,
                ]
            };
            let scratch =
                std::env::temp_dir().join(format!("vorocage-verify-{}", std::process::id()));
            let rows = run_matrix(
                &tools,
                &matrix::cases(largest),
                methods,
                std::time::Duration::from_secs_f64(timeout),
                &scratch,
                |name| eprintln!("cross-checking {name}"),
            )
            .map_err(|e| format!("{}: {e}", scratch.display()))?;
            let _ = std::fs::remove_dir_all(&scratch);
            checks.extend(verify::cross_checks(&rows));
            if let Some(path) = &stability {
                let page = markdown(&rows, methods, "bash validation/stability.sh");
                emit(Some(path), &page)?;
            }
            if let Some(path) = &chart {
                let (voronoi, laguerre) =
                    (speed_accuracy(&rows, false), speed_accuracy(&rows, true));
                let timed_on = |weighted: bool, what: &str| {
                    let n = rows
                        .iter()
                        .filter(|r| r.case.radii.is_some() == weighted && r.case.periodic.is_none())
                        .filter(|r| r.case.spec.family == Family::Uniform)
                        .map(|r| r.case.spec.n)
                        .max()
                        .unwrap_or(0);
                    format!("uniform random {n} {what}")
                };
                let panels = [
                    SpeedPanel {
                        cells: "Voronoi",
                        points: &voronoi,
                        timed_on: timed_on(false, "points"),
                    },
                    SpeedPanel {
                        cells: "Laguerre",
                        points: &laguerre,
                        timed_on: timed_on(true, "spheres"),
                    },
                ];
                let chart = speed_accuracy_svg(&panels).map_err(|e| e.to_string())?;
                emit(Some(path), &chart)?;
                emit(
                    Some(&path.with_extension("csv")),
                    &speed_accuracy_csv(&[("voronoi", &voronoi), ("laguerre", &laguerre)]),
                )?;
            }
            None
        }
        None => Some(
            "skipped: cross-checks against CGAL and voro++; build them with \
             `bash validation/build.sh` and run from the project root (or pass \
             --against DIR)",
        ),
    };
    let width = checks.iter().map(|c| c.name.len()).max().unwrap_or(0);
    for c in &checks {
        let verdict = if c.passed { "ok  " } else { "FAIL" };
        println!("{verdict} {:width$}  {}", c.name, c.figure);
    }
    let failed = checks.iter().filter(|c| !c.passed).count();
    println!("{} passed, {failed} failed", checks.len() - failed);
    if let Some(note) = skipped {
        println!("{note}");
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

#[derive(clap::Args)]
struct AnalyzeArgs {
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
    #[arg(long, default_value_t = AnalyzeOptions::default().contact_tol)]
    contact_tol: f64,
    /// Sphere diameter, when the file gives none (or to override it: all
    /// spheres of that size).
    #[arg(long)]
    diameter: Option<f64>,
    /// The cells of local phi and of the neighbours (Q4, Q6): voronoi or
    /// laguerre (power cells). Default: laguerre when the file's diameters
    /// differ, voronoi otherwise (the same cells then).
    #[arg(long, value_name = "KIND", value_parser = cell_kind)]
    cells: Option<CellKind>,
    /// Finite samples: spheres closer than this (in diameters) to the
    /// edge of the sample are left out of the statistics.
    #[arg(long, default_value_t = AnalyzeOptions::default().margin)]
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
    /// each summarised and then pooled. Default: the first.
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

fn analyze_command(args: &AnalyzeArgs) -> Result<ExitCode, String> {
    let (contact_tol, margin) = (args.contact_tol, args.margin);
    if !(contact_tol > 0.0 && contact_tol < 1.0) {
        return Err(format!(
            "--contact-tol must be in (0, 1), got {contact_tol}"
        ));
    }
    if !(margin >= 0.0 && margin.is_finite()) {
        return Err(format!(
            "--margin must be finite and not negative, got {margin}"
        ));
    }
    for path in args.out.iter().chain(&args.per_sphere) {
        check_writable(path)?;
    }
    let options = AnalyzeOptions {
        sides: args.sides.as_deref().map(box_sides).transpose()?,
        tilts: args.tilt.as_deref().map(|t| [t[0], t[1], t[2]]),
        contact_tol,
        diameter: args.diameter,
        cells: args.cells,
        margin,
        finite: args.finite,
        soft: args.soft,
        // Over spheres (frames, when pooled), seed 1.
        bootstrap: (args.bootstrap > 0).then_some(Bootstrap {
            resamples: args.bootstrap,
            seed: 1,
        }),
    };
    let name = args.file.display().to_string();
    let file = Frames::open(&args.file).map_err(|e| e.to_string())?;
    let frames = match args.frames {
        Some(selection) => selection.indices(file.count()),
        None => {
            if file.count() > 1 {
                eprintln!(
                    "vorocage: warning: {name} holds {} frames; only the first is analysed (--frames all for every one)",
                    file.count()
                );
            }
            vec![0]
        }
    };
    if frames.is_empty() {
        return Err(format!(
            "{name}: --frames selects none of its {} frames",
            file.count()
        ));
    }
    let bar = ProgressBar::new(frames.len() as u64).with_style(
        ProgressStyle::with_template("{bar:40} frame {pos}/{len}, {elapsed} elapsed, {eta} left")
            .expect("a valid template"),
    );
    let mut done = Vec::with_capacity(frames.len());
    for &k in &frames {
        let sample = file.frame(k).map_err(|e| e.to_string())?;
        let at = if args.frames.is_some() {
            format!("{name}, frame {k}")
        } else {
            name.clone()
        };
        done.push(
            analyse_sample(&args.file, &at, sample, &options, &mut |w| {
                eprintln!("vorocage: warning: {}", with_flag(&w))
            })
            .map_err(|e| analyze_message(&e))?,
        );
        bar.inc(1);
    }
    bar.finish_and_clear();
    let source = |f: &AnalysedFrame| serde_json::json!({"file": name, "format": f.format, "diameter": f.diameter, "box": f.sides, "tilts": f.tilts, "soft": args.soft});
    let json = if args.frames.is_none() {
        let f = &done[0];
        print!("{}", packing_table(&name, f.format, &f.summary));
        serde_json::json!({
            "schema": "vorocage-analysis/1",
            "source": source(f),
            "summary": f.summary,
            "spheres": per_sphere_json(&f.file_positions, f.diameter, &f.spheres),
        })
    } else {
        let summaries: Vec<PackingSummary> = done.iter().map(|f| f.summary.clone()).collect();
        let pooled = pool_frames(&summaries, options.bootstrap);
        print!("{}", frames_table(&name, &frames, &summaries, &pooled));
        serde_json::json!({
            "schema": "vorocage-analysis/1",
            "source": source(&done[0]),
            "frames": frames.iter().zip(&done).map(|(k, f)| serde_json::json!({
                "frame": k,
                "summary": f.summary,
                "spheres": per_sphere_json(&f.file_positions, f.diameter, &f.spheres),
            })).collect::<Vec<_>>(),
            "pooled": pooled,
        })
    };
    if let Some(path) = &args.per_sphere {
        let mut csv = per_sphere_header(args.frames.is_some());
        for (&k, f) in frames.iter().zip(&done) {
            let frame = args.frames.is_some().then_some(k);
            csv.push_str(&per_sphere_rows(
                frame,
                &f.file_positions,
                f.diameter,
                &f.spheres,
            ));
        }
        emit(Some(path), &csv)?;
    }
    if let Some(path) = &args.out {
        write_json(path, &json)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Fails unless a file can be written at `path`: checked before the work,
/// so that a long run does not end in a path that cannot be created.
fn check_writable(path: &std::path::Path) -> Result<(), String> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    if !dir.is_dir() {
        return Err(format!(
            "{}: the folder {} does not exist",
            path.display(),
            dir.display()
        ));
    }
    let probe = dir.join(format!(".{name}.probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| format!("{}: cannot write here: {e}", path.display()))?;
    let _ = std::fs::remove_file(&probe);
    if path.is_dir() {
        return Err(format!("{}: is a folder, not a file", path.display()));
    }
    Ok(())
}

/// Where point i of an input is, told for messages: its line and text.
enum Places {
    /// A plain point file, its lines found again when asked.
    Columns(PathBuf),
    /// A packing file read by the sample reader.
    Sample(PathBuf, Box<Sample>),
}

impl Places {
    fn of(&self, i: usize) -> String {
        match self {
            Places::Columns(file) => {
                let text = std::fs::read_to_string(file).unwrap_or_default();
                match input::point_line(&text, i) {
                    Some((line, t)) => format!("line {line} ({t:?})"),
                    None => format!("point {i} (counted from 0)"),
                }
            }
            Places::Sample(file, sample) => sample.describe(file, i),
        }
    }
}

/// The 3D points of `file` in any format: plain columns by the fast
/// parser, the other formats (extended XYZ, LAMMPS dump, .xyzd, a packing
/// JSON) by the sample reader, which also gives the file's periodic box;
/// `--box` (`given`) overrides it.
fn read_3d(
    file: &std::path::Path,
    given: Option<[f64; 3]>,
    with_radii: bool,
) -> Result<Points3, String> {
    let name = file.display();
    if is_plain_columns(file).map_err(|e| e.to_string())? {
        let (points, radii) = if with_radii {
            let rows = input::read_points::<4>(file).map_err(|e| e.to_string())?;
            let points = rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
            (points, Some(rows.iter().map(|r| r[3]).collect()))
        } else {
            let points = input::read_points::<3>(file).map_err(|e| match e {
                input::InputError::WrongCount { found: 4, .. } => {
                    format!("{e} (spheres as x y z r: --radii gives their Laguerre cells)")
                }
                e => e.to_string(),
            })?;
            (points, None)
        };
        return Ok(Points3 {
            points,
            side: given,
            tilts: None,
            places: Places::Columns(file.to_path_buf()),
            radii,
        });
    }
    let frames = Frames::open(file).map_err(|e| e.to_string())?;
    if frames.count() > 1 {
        eprintln!(
            "vorocage: warning: {name} holds {} frames; the cells are of the first",
            frames.count()
        );
    }
    let sample = frames.frame(0).map_err(|e| e.to_string())?;
    if given.is_none() {
        if let Some(boundary) = &sample.partly_periodic {
            return Err(format!(
                "{name}: {boundary}: boxes periodic in some axes only are not supported; pass --box to make all three periodic"
            ));
        }
    }
    let radii = match (with_radii, &sample.diameters) {
        (false, _) => None,
        (true, Some(d)) => Some(d.iter().map(|d| 0.5 * d).collect()),
        (true, None) => {
            return Err(format!(
                "{name}: --radii: the file gives no sphere sizes (a radius or diameter column)"
            ))
        }
    };
    // A box given on the command line replaces the file's, tilts and all.
    let tilts = if given.is_some() { None } else { sample.tilts };
    Ok(Points3 {
        points: sample.positions.clone(),
        side: given.or(sample.sides),
        tilts: tilts.filter(|_| sample.sides.is_some()),
        places: Places::Sample(file.to_path_buf(), Box::new(sample)),
        radii,
    })
}

/// The points of a 3D input, its periodic box (and tilts) if any, their
/// places, and the spheres' radii when asked for.
struct Points3 {
    points: Vec<[f64; 3]>,
    side: Option<[f64; 3]>,
    tilts: Option<[f64; 3]>,
    places: Places,
    radii: Option<Vec<f64>>,
}

/// The options of `analyze` as the command line spells them.
fn flag(remedy: Remedy) -> &'static str {
    match remedy {
        Remedy::Diameter => "--diameter D",
        Remedy::BoxOrFinite => "--box L or --finite",
        Remedy::Margin => "--margin",
        Remedy::Soft => "--soft",
    }
}

/// An analysis error with the flag that gets past it.
fn analyze_message(e: &AnalyzeError) -> String {
    match e.remedy() {
        Some(r) => format!("{e} ({})", flag(r)),
        None => e.to_string(),
    }
}

/// A report error, with the way to give a reference the options it needs.
fn report_message(e: study::ReportError) -> String {
    match e {
        study::ReportError::Reference { path, source } => {
            let name = path.display();
            format!(
                "{} (for a reference that needs options, run `vorocage analyze {name} ... --out FILE.json` and give FILE.json to --reference)",
                analyze_message(&source)
            )
        }
        study::ReportError::Ensemble(e) => ensemble_message(&e),
        e => e.to_string(),
    }
}

/// An ensemble error, with the flag that chooses another output file.
fn ensemble_message(e: &ensemble::EnsembleError) -> String {
    if matches!(e, ensemble::EnsembleError::Locked(_)) {
        format!("{e} (--wait waits; --out chooses another)")
    } else if e.another_output_helps() {
        format!("{e} (--out)")
    } else {
        e.to_string()
    }
}

/// A warning with the flag that silences it.
fn with_flag(w: &Warning) -> String {
    match w {
        Warning::Overlaps { .. } => format!("{w} ({})", flag(Remedy::Soft)),
        Warning::OutsideBox { .. } => w.to_string(),
        Warning::ScaledByInfo { .. } => format!("{w} (--diameter sets them instead)"),
        Warning::NoContacts { .. } => format!("{w} (--diameter, --contact-tol)"),
    }
}

/// Says that a log held clusters twice (the same bytes, read once).
fn warn_duplicates(duplicates: usize) {
    if duplicates > 0 {
        eprintln!(
            "warning: {duplicates} cluster record{} appeared twice in the log, the same bytes each time (two runs wrote it at once); each is read once",
            if duplicates == 1 { "" } else { "s" }
        );
    }
}

/// Warns when points lie outside the periodic box by more than its side.
fn warn_outside_box(name: &str, points: &[[f64; 3]], sides: [f64; 3]) {
    if let Some(w) = outside_box_warning(name, points, sides) {
        eprintln!("vorocage: warning: {w}");
    }
}

/// "1 thread", "2 threads".
fn threads_phrase(threads: usize) -> String {
    format!("{threads} thread{}", if threads == 1 { "" } else { "s" })
}

/// How often a packing run saves its progress: a run stopped loses at most
/// this much and the relaxation under way; a save of 1e6 spheres (113 MB
/// of JSON) takes 1.6 s, under 3 % of the minute.
const SAVE_PROGRESS_EVERY: std::time::Duration = std::time::Duration::from_secs(60);

/// The saved progress of an interrupted run of `params`, if `path` holds
/// one; an error if it is unreadable or of another packing.
fn read_progress(
    path: &std::path::Path,
    params: &PackingParams,
) -> Result<Option<Progress>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: cannot read: {e}", path.display())),
    };
    let progress = Progress::from_json(&text).map_err(|e| {
        format!(
            "{}: not the saved progress of a packing ({e}); remove it to start afresh",
            path.display()
        )
    })?;
    if progress.params != *params {
        return Err(format!(
            "{}: the progress of another packing (its spheres, seed, sizes or protocol differ from this command's); remove it to start afresh",
            path.display()
        ));
    }
    Ok(Some(progress))
}

fn write_json(out: &std::path::Path, value: &impl serde::Serialize) -> Result<(), String> {
    let mut text = serde_json::to_string_pretty(value).expect("results serialise");
    text.push('\n');
    emit(Some(out), &text)
}

/// The sides of `--box` in 2D: one (a square) or two, finite and positive.
fn planar_sides(given: &[f64]) -> Result<[f64; 2], String> {
    let sides = match given {
        [l] => [*l; 2],
        [a, b] => [*a, *b],
        _ => return Err("--box with --dim 2 takes one side or two".into()),
    };
    if let Some(bad) = sides.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        return Err(format!(
            "--box: sides must be finite and positive, got {bad}"
        ));
    }
    Ok(sides)
}

/// The sides of `--box`: one (a cube) or three, finite and positive.
fn box_sides(given: &[f64]) -> Result<[f64; 3], String> {
    let sides = match given {
        [l] => [*l; 3],
        [a, b, c] => [*a, *b, *c],
        _ => return Err("--box takes one side or three".into()),
    };
    if let Some(bad) = sides.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        return Err(format!(
            "--box: sides must be finite and positive, got {bad}"
        ));
    }
    Ok(sides)
}

/// glibc raises its mmap threshold after each large free, so the buffers
/// of one phase are later served from the heap, where their holes stay
/// resident: a million cells peaked 14 % higher that way. A fixed threshold
/// keeps every allocation of 256 KiB or more in its own mapping, returned to
/// the system when freed.
fn fixed_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes a malloc parameter; called before any
    // other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 10);
    }
}

/// `vorocage ... | head` ends quietly when the reader goes away, as Unix
/// tools do, instead of panicking on the failed write.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restores the default action of one signal; called before any
    // other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Writes `text` atomically to `out`, or to standard output.
/// Why a [`write_out`] writer stopped: a failed write (told with where it
/// went), or its own message (told as it is).
enum Failure {
    Io(std::io::Error),
    Said(String),
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Failure {
        Failure::Io(e)
    }
}

/// Runs `write` on `out`, written atomically, or on standard output.
fn write_out(
    out: Option<&std::path::Path>,
    write: impl FnOnce(&mut dyn std::io::Write) -> Result<(), Failure>,
) -> Result<(), String> {
    let mut said = None;
    let io = |w: &mut dyn std::io::Write| {
        write(w).map_err(|f| match f {
            Failure::Io(e) => e,
            Failure::Said(message) => {
                said = Some(message.clone());
                std::io::Error::other(message)
            }
        })
    };
    let written = match out {
        Some(path) => write_atomic_with(path, io),
        None => io(&mut std::io::BufWriter::new(std::io::stdout().lock())),
    };
    written.map_err(|e| {
        said.unwrap_or_else(|| match out {
            Some(path) => format!("{}: cannot write: {e}", path.display()),
            None => format!("standard output: {e}"),
        })
    })
}

fn emit(out: Option<&std::path::Path>, text: &str) -> Result<(), String> {
    match out {
        Some(path) => write_atomic(path, text.as_bytes())
            .map_err(|e| format!("{}: cannot write: {e}", path.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Wall time and peak resident memory of each phase, on standard error.
struct Phases {
    on: bool,
    start: std::time::Instant,
}

impl Phases {
    fn new(on: bool) -> Phases {
        Phases {
            on,
            start: std::time::Instant::now(),
        }
    }

    fn done(&mut self, phase: &str) {
        if self.on {
            let peak = peak_memory_mib().map_or("?".to_string(), |m| format!("{m:.0}"));
            eprintln!(
                "timing {phase}: {:.3} s, peak memory so far {peak} MiB",
                self.start.elapsed().as_secs_f64()
            );
            self.start = std::time::Instant::now();
        }
    }
}

/// Peak resident set size of this process (Linux), in MiB.
fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}
