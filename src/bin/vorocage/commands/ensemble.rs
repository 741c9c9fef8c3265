//! `vorocage ensemble`: grow an ensemble of clusters, logged as they
//! finish, and write its result.

use crate::args::{at_least, threads_or_all};
use crate::error::CliError;
use crate::output::{check_writable, emit, threads_phrase, warn_duplicates, write_json};
use crate::values::{MethodArg, ProtocolArg};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vorocage::analysis::stats::USUAL_RESAMPLES;
use vorocage::cluster::mcm::Protocol;
use vorocage::cluster::DEFAULT_SHELLS;
use vorocage::ensemble::{self, Config, MethodOptions, Shard};
use vorocage::geom::Dim;
use vorocage::report::ensemble::summary_table;
use vorocage::report::words::count;
use vorocage::DEFAULT_SEED;

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage ensemble --method cage --clusters 1000 --out cage.json")]
pub struct Args {
    /// How the clusters are grown.
    #[arg(long, value_enum)]
    method: MethodArg,
    /// 3 for spheres, 2 for disks.
    #[arg(long, default_value = "3")]
    dim: Dim,
    /// Clusters; mcm's take about a second each on one core [default:
    /// 1000; mcm 200]
    #[arg(long, value_parser = at_least::<1, u64>)]
    clusters: Option<u64>,
    /// Seed of every random number: cluster j draws from stream j of
    /// it, so the result does not depend on threads, resumes or shards.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// Shells grown; the outer one closes the cells of the one inside it
    /// and is not reported.
    #[arg(long, default_value_t = DEFAULT_SHELLS, value_parser = at_least::<1, u32>)]
    shells: u32,
    /// Worker threads; results do not depend on it [default: all cores]
    #[arg(long, value_parser = at_least::<1, u16>)]
    threads: Option<u16>,
    /// Grow only shard K of N (clusters j with j mod N = K - 1); merge
    /// the shards' logs with `vorocage merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// droproll: spheres dropped after the parked first shell; the
    /// defaults are where shells 0 to 2 stop changing [default: 500 in 3D,
    /// 100 in 2D]
    #[arg(long, value_parser = at_least::<1, u32>)]
    drops: Option<u32>,
    /// mcm: gas spheres around the central one; for K shells a ball of
    /// radius K + 1.5 at random close packing, K + 3 for the piston
    /// [default: 0.64 (2K+3)^3, 2D 0.82 (2K+3)^2; piston 0.64 (2K+6)^3,
    /// 2D 0.82 (2K+6)^2]
    #[arg(long, value_parser = at_least::<4, u32>)]
    gas: Option<u32>,
    /// mcm: relative contraction per step [default: 0.01]
    #[arg(long)]
    step: Option<f64>,
    /// mcm: pairwise sweeps per relaxation before it counts as stuck
    /// (protocols paper and halving-sweeps) [default: 1000]
    #[arg(long, value_parser = at_least::<1, u32>)]
    sweeps: Option<u32>,
    /// mcm: overlap that counts as removed [default: 1e-10]
    #[arg(long)]
    overlap: Option<f64>,
    /// mcm: gap below which two spheres are in contact [default: 1e-4]
    #[arg(long)]
    contact_tol: Option<f64>,
    /// mcm: when to stop and how overlaps are removed; piston's shells are
    /// collectively jammed, paper is the original rule [default: piston]
    #[arg(long, value_enum)]
    protocol: Option<ProtocolArg>,
    /// Also write the first N clusters' coordinates, with each sphere's
    /// shell, as extended XYZ (FILE-clusters.xyz; OVITO opens it).
    #[arg(long, value_name = "N")]
    save_clusters: Option<usize>,
    /// Bootstrap resamples over clusters for the 95 % percentile
    /// intervals of the means, seeded by --seed (0: none).
    #[arg(long, default_value_t = USUAL_RESAMPLES)]
    bootstrap: u32,
    /// Result file [default: ensemble-METHOD-DIMd.json]
    #[arg(long)]
    out: Option<PathBuf>,
    /// When another run is writing the same log, wait for it to finish
    /// instead of refusing.
    #[arg(long)]
    wait: bool,
}

/// How many times the defaults' cluster size makes a request costly enough
/// to be said before it starts: two orders of magnitude.
const COSTLY_SIZE: f64 = 100.0;

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    let config = config(&args)?;
    let out = args.out.unwrap_or_else(|| default_out(&config));
    check_writable(&out)?;
    let threads = threads_or_all(args.threads);
    let log = ensemble::log_path(&out);
    let total = config.indices().count();
    let bar = Bar::new(&config, total);
    let start = std::time::Instant::now();
    let open = ensemble::open_log(&config, &log, args.wait)?;
    warn_duplicates(open.duplicates);
    let reused = open.reused();
    if reused > 0 {
        eprintln!(
            "resuming: {reused} of {} reused from the log {} (delete it to grow them again)",
            count(total as u64, "cluster"),
            log.display()
        );
    }
    bar.start_at(reused);
    let records = open.grow(threads, &|k| bar.shell_done(k))?;
    bar.done();
    let seconds = start.elapsed().as_secs_f64();
    let result = ensemble::result(&config, &records, args.bootstrap);
    write_json(&out, &result)?;
    print!("{}", summary_table(&result));
    if reused > 0 {
        println!(
            "{} reused from the log {}, {} grown",
            count(reused as u64, "cluster"),
            log.display(),
            records.len() - reused
        );
    }
    println!(
        "{} in {seconds:.1} s on {}; result {} (log {})",
        count(records.len() as u64, "cluster"),
        threads_phrase(threads),
        out.display(),
        log.display()
    );
    if let Some(n) = args.save_clusters {
        save_clusters(&config, n.min(records.len()), n, &out)?;
    }
    if config.shard.is_some() {
        println!(
            "this is one shard: merge the shards' logs with `vorocage merge LOG... --out FILE`"
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The run the arguments ask for.
fn config(args: &Args) -> Result<Config, CliError> {
    let options = MethodOptions {
        drops: args.drops,
        gas: args.gas,
        step: args.step,
        sweeps: args.sweeps,
        overlap: args.overlap,
        contact_tol: args.contact_tol,
        protocol: args.protocol.map(Protocol::from),
    };
    let defaults =
        ensemble::default_config(args.method.into(), args.dim, args.shells, args.clusters);
    Ok(Config {
        seed: args.seed,
        shard: args.shard,
        ..defaults
    }
    .with_options(&options)?)
}

/// The progress bar: of clusters, or of shells when clusters are far larger
/// than the defaults' (said before the run starts).
struct Bar {
    bar: ProgressBar,
    shells: u32,
    per_shell: bool,
}

impl Bar {
    fn new(config: &Config, clusters: usize) -> Bar {
        let shells = config.shells;
        let size = ensemble::size_over_default(config);
        let per_shell = size >= COSTLY_SIZE;
        if per_shell {
            eprintln!(
                "warning: each cluster is expected to hold about {size:.0} times the spheres of one of the defaults (a cluster's spheres grow as its radius to the power {}), and to take at least that much longer; the bar counts shells",
                config.dim.count()
            );
        }
        let (unit, length) = if per_shell {
            ("shells", clusters as u64 * shells as u64)
        } else {
            ("clusters", clusters as u64)
        };
        let template =
            format!("{{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, {{eta}} left");
        let style = ProgressStyle::with_template(&template).expect("a valid template");
        Bar {
            bar: ProgressBar::new(length).with_style(style),
            shells,
            per_shell,
        }
    }

    fn start_at(&self, reused: usize) {
        let unit = if self.per_shell {
            self.shells as u64
        } else {
            1
        };
        self.bar.set_position(reused as u64 * unit);
    }

    /// Shell k of a cluster is grown (k = shells: the cluster is done).
    fn shell_done(&self, k: u32) {
        if self.per_shell || k == self.shells {
            self.bar.inc(1)
        }
    }

    fn done(&self) {
        self.bar.finish_and_clear();
    }
}

/// ensemble-METHOD-DIMd.json, with the shard when there is one.
fn default_out(config: &Config) -> PathBuf {
    let shard = config.shard.map_or(String::new(), |s| {
        format!("-shard-{}-of-{}", s.index, s.count)
    });
    let method = config.method.name();
    PathBuf::from(format!("ensemble-{method}-{}d{shard}.json", config.dim))
}

/// The first `n` clusters' coordinates beside `out` (`saved` of them exist).
fn save_clusters(config: &Config, saved: usize, n: usize, out: &Path) -> Result<(), CliError> {
    let stem = out
        .file_stem()
        .map_or("ensemble".into(), |s| s.to_string_lossy().into_owned());
    let path = out.with_file_name(format!("{stem}-clusters.xyz"));
    emit(Some(&path), &ensemble::clusters_xyz(config, n))?;
    let clusters = count(saved as u64, "cluster");
    println!("coordinates of the first {clusters}: {}", path.display());
    Ok(())
}
