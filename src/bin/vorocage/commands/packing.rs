//! `vorocage packing`: a packing in a periodic cube, saved as it goes and
//! resumed after a stop (the policy is the library's
//! [`vorocage::packing::ProgressFile`]), and its jamming diagnostics.

use crate::args::{at_least, bidisperse, lognormal, threads_or_all};
use crate::error::CliError;
use crate::output::{check_writable, emit, threads_phrase, warn, write_json};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vorocage::analysis::packing::jamming_of_packing;
use vorocage::analysis::tuning::{BALL_CENTRES, BALL_SHELLS};
use vorocage::io::lock::OutputLock;
use vorocage::io::read_diameters;
use vorocage::io::xyz::cube_xyz;
use vorocage::packing::{
    resume_with, Packing, PackingParams, ProgressFile, Protocol, Round, Sizes, DEFAULT_SPHERES,
    MIN_SPHERES,
};
use vorocage::report::documents::PackingDocument;
use vorocage::DEFAULT_SEED;

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage packing --n 1000 --seed 1 --out packing.json")]
pub struct Args {
    /// Spheres, at least 32 [default: 1000, or as many as --diameters gives]
    #[arg(long, value_parser = at_least::<{ MIN_SPHERES as u64 }, u64>)]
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
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// How the jamming point is reached: from-above (over-compressed, the
    /// pressure stepped down) or halving (the growth step halved from below).
    #[arg(long, default_value = "from-above")]
    protocol: vorocage::packing::Protocol,
    /// Worker threads; results do not depend on it [default: all cores]
    #[arg(long, value_parser = at_least::<1, u16>)]
    threads: Option<u16>,
    /// Result file (JSON); the extended XYZ goes beside it.
    #[arg(long, default_value = "packing.json")]
    out: PathBuf,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    let sizes = match (args.dist.or(args.bidisperse), &args.diameters) {
        (Some(sizes), _) => sizes,
        (None, Some(path)) => Sizes::Given {
            diameters: read_diameters(path).map_err(|e| CliError::data(e.to_string()))?,
        },
        (None, None) => Sizes::Equal,
    };
    let n = match (&sizes, args.n) {
        (Sizes::Given { diameters }, Some(n)) if n as usize != diameters.len() => {
            return Err(CliError::usage(format!(
                "--n {n}, but --diameters gives {} diameters",
                diameters.len()
            )))
        }
        (Sizes::Given { diameters }, _) => diameters.len() as u64,
        (_, n) => n.unwrap_or(DEFAULT_SPHERES as u64),
    };
    check_writable(&args.out)?;
    let threads = threads_or_all(args.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::data(format!("cannot start {threads} threads: {e}")))?;
    let params = PackingParams {
        sizes,
        protocol: args.protocol,
        ..PackingParams::new(n as usize, args.seed)
    };
    pool.install(|| run(&params, threads, &args.out))
}

fn run(params: &PackingParams, threads: usize, out: &Path) -> Result<ExitCode, CliError> {
    let stem = out
        .file_stem()
        .map_or("packing".into(), |s| s.to_string_lossy().into_owned());
    let saved = out.with_file_name(format!("{stem}.progress.json"));
    // One run at a time on a progress file: two would overwrite each
    // other's saves.
    let _lock = OutputLock::acquire(&saved, false).map_err(|e| CliError::data(e.to_string()))?;
    let file = ProgressFile::new(&saved);
    let start = std::time::Instant::now();
    let packing = pack_resumed(params, file)?;
    let seconds = start.elapsed().as_secs_f64();
    write_json(out, &PackingDocument::new(&packing).to_value())?;
    let xyz = out.with_file_name(format!("{stem}.xyz"));
    let radii: Vec<f64> = (0..packing.positions.len())
        .map(|i| {
            0.5 * packing
                .diameters
                .get(i)
                .copied()
                .unwrap_or(packing.diameter)
        })
        .collect();
    let info = format!("phi={} seed={}", packing.phi, params.seed);
    emit(
        Some(&xyz),
        &cube_xyz(&packing.positions, &radii, packing.side, &info),
    )?;
    ProgressFile::new(&saved)
        .remove()
        .map_err(|e| CliError::data(format!("{}: cannot remove: {e}", saved.display())))?;
    tell(params, &packing);
    println!(
        "{seconds:.1} s on {}; result {} and {}",
        threads_phrase(threads),
        out.display(),
        xyz.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The packing of `params`, from its saved progress when there is one,
/// saving the progress as [`ProgressFile::offer`] allows; a line per
/// round (halving) or state (from above) on standard error.
fn pack_resumed(params: &PackingParams, mut file: ProgressFile) -> Result<Packing, CliError> {
    let (progress, resumed) = file
        .start(params)
        .map_err(|e| CliError::data(e.to_string()))?;
    if resumed {
        eprintln!(
            "resuming from {} ({} {} done)",
            file.path().display(),
            progress.round,
            match params.protocol {
                Protocol::Halving => "rounds",
                Protocol::FromAbove => "states",
            }
        );
    }
    // From above the number of states is not known in advance: a spinner.
    let bar = match params.protocol {
        Protocol::Halving => ProgressBar::new(params.rounds as u64).with_style(
            ProgressStyle::with_template("{bar:40} round {pos}/{len}, {msg}, {elapsed}")
                .expect("a valid template"),
        ),
        Protocol::FromAbove => ProgressBar::new_spinner().with_style(
            ProgressStyle::with_template("{spinner} state {pos}, {msg}, {elapsed}")
                .expect("a valid template"),
        ),
    };
    bar.set_position(progress.round as u64);
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    let path = file.path().to_path_buf();
    let mut save = |p: &vorocage::packing::Progress| {
        if let Err(e) = file.offer(p) {
            bar.suspend(|| warn(format!("{}: cannot save progress: {e}", path.display())));
        }
    };
    let on_round = |r: &Round| {
        let line = match (r.pressure, r.phi_j) {
            (Some(p), Some(j)) => format!("phi {:.6}, pressure {p:.1e}, phi_J ~ {j:.7}", r.phi),
            _ => format!("phi {:.5}", r.phi),
        };
        bar.set_position(r.round as u64);
        bar.suspend(|| eprintln!("state {}: {line}", r.round));
        bar.set_message(line);
    };
    let packing =
        resume_with(progress, &on_round, &mut save).map_err(|e| CliError::data(e.to_string()))?;
    bar.finish_and_clear();
    Ok(packing)
}

/// The packing's figures, its jamming at two tolerances and its curve of
/// volume fraction against diameter.
fn tell(params: &PackingParams, packing: &Packing) {
    let how = match params.protocol {
        Protocol::Halving => format!(
            "{} growth steps, {} rounds",
            packing.growth_steps, params.rounds
        ),
        Protocol::FromAbove => format!(
            "{} states minimised, the last at pressure {:.1e}",
            packing.growth_steps,
            packing.pressure.unwrap_or(0.0)
        ),
    };
    println!(
        "{} spheres, seed {}: phi = {:.5}, protocol {} ({how}), {} FIRE iterations ({} relaxations unconverged); largest overlap {:.1e} diameters",
        params.spheres, params.seed, packing.phi, params.protocol.name(), packing.iterations, packing.unconverged, packing.max_overlap
    );
    let unit: Vec<[f64; 3]> = packing
        .positions
        .iter()
        .map(|q| q.map(|x| x / packing.diameter))
        .collect();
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
        tell_jamming(&unit, &sizes, [packing.side / packing.diameter; 3], tol);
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
}

/// The jamming diagnostics of spheres of `sizes` at gaps up to `tol`.
fn tell_jamming(unit: &[[f64; 3]], sizes: &[f64], sides: [f64; 3], tol: f64) {
    let (d, balls) = jamming_of_packing(unit, sizes, sides, tol);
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
