//! Ensembles of clusters: run in parallel, logged, resumed, sharded, merged.
//!
//! Cluster j of a run with seed s draws from its own stream
//! (`ChaCha8Rng::seed_from_u64(s)` + `set_stream(j)`), so a cluster does not
//! depend on which thread grows it, nor on which other clusters are grown:
//! any number of threads, an interrupted and resumed run, and shards merged
//! back together all give the same records, and the summary is computed
//! from them in cluster order.
//!
//! The log is JSON lines: a header with the configuration, then one
//! [`ClusterRecord`] per line, appended as clusters finish. Started again
//! with the same configuration, a run reads the log, drops a torn last line
//! and grows only the clusters not in it. Floats round-trip exactly
//! (serde_json's `float_roundtrip`), so a record read back is the record
//! written.

use crate::analysis::contacts::contact_shells;
use crate::analysis::stats::Bootstrap;
use crate::analysis::summary::summarise;
use crate::analysis::{measure, ClusterRecord, Summary};
use crate::cluster::droproll::DropRoll;
use crate::cluster::mcm::{Mcm, McmParams, Protocol};
use crate::cluster::{Cluster, Method, MethodConfig, Outcome, DEFAULT_SHELLS};
use crate::geom::Dim;
use crate::io::lock::OutputLock;
use crate::voronoi::VoronoiError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Everything that fixes an ensemble's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(into = "ConfigRecord", try_from = "ConfigRecord")]
pub struct Config {
    pub method: MethodConfig,
    pub dim: Dim,
    pub clusters: u64,
    pub seed: u64,
    pub shells: u32,
    /// This run grows clusters j with j % count == index - 1 only.
    pub shard: Option<Shard>,
}

/// A [`Config`] as logs and results carry it: a method's parameters are
/// present for that method only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct ConfigRecord {
    method: Method,
    dim: Dim,
    clusters: u64,
    seed: u64,
    shells: u32,
    shard: Option<Shard>,
    /// Drop and roll: spheres dropped after the first shell is parked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    drops: Option<u32>,
    /// MCM: the contraction's parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mcm: Option<McmParams>,
    /// MCM: the gap below which spheres are in contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    contact_tol: Option<f64>,
}

impl From<Config> for ConfigRecord {
    fn from(c: Config) -> ConfigRecord {
        let (drops, mcm, contact_tol) = match c.method {
            MethodConfig::Cage | MethodConfig::Park => (None, None, None),
            MethodConfig::DropRoll(d) => (Some(d.drops), None, None),
            MethodConfig::Mcm(m) => (None, Some(m.params), Some(m.contact_tol)),
        };
        ConfigRecord {
            method: c.method.kind(),
            dim: c.dim,
            clusters: c.clusters,
            seed: c.seed,
            shells: c.shells,
            shard: c.shard,
            drops,
            mcm,
            contact_tol,
        }
    }
}

/// A configuration that holds parameters of another method than its own.
#[derive(Debug, thiserror::Error)]
#[error("parameters of another method in a {0} configuration")]
pub struct ForeignParameters(&'static str);

impl TryFrom<ConfigRecord> for Config {
    type Error = ForeignParameters;
    /// A method's parameters missing from the record take their defaults;
    /// another method's are refused.
    fn try_from(r: ConfigRecord) -> Result<Config, ForeignParameters> {
        let foreign = match r.method {
            Method::Cage | Method::Park => r.drops.is_some() || r.mcm.is_some(),
            Method::DropRoll => r.mcm.is_some() || r.contact_tol.is_some(),
            Method::Mcm => r.drops.is_some(),
        } || (r.method != Method::Mcm && r.contact_tol.is_some());
        if foreign {
            return Err(ForeignParameters(r.method.name()));
        }
        let method = match MethodConfig::defaults(r.method, r.dim, r.shells) {
            MethodConfig::DropRoll(d) => MethodConfig::DropRoll(DropRoll {
                drops: r.drops.unwrap_or(d.drops),
            }),
            MethodConfig::Mcm(m) => MethodConfig::Mcm(Mcm {
                params: r.mcm.unwrap_or(m.params),
                contact_tol: r.contact_tol.unwrap_or(m.contact_tol),
            }),
            local => local,
        };
        Ok(Config {
            method,
            dim: r.dim,
            clusters: r.clusters,
            seed: r.seed,
            shells: r.shells,
            shard: r.shard,
        })
    }
}

/// The defaults of `vorocage ensemble --method M` in `dim` dimensions with
/// `shells` shells (seed 1): 1000 clusters (mcm 200, whose clusters take
/// about a second each on one core), each method's own parameters at their
/// defaults.
pub fn default_config(method: Method, dim: Dim, shells: u32, clusters: Option<u64>) -> Config {
    Config {
        method: MethodConfig::defaults(method, dim, shells),
        dim,
        clusters: clusters.unwrap_or(if method == Method::Mcm { 200 } else { 1000 }),
        seed: 1,
        shells,
        shard: None,
    }
}

/// How many times the spheres of a cluster of the default configuration
/// each cluster of `config` is expected to hold, the least its cost grows
/// by: by the spheres dropped (drop and roll) or in the gas (MCM), and for
/// the local rules by the volume of the ball of radius shells + 1/2 (the
/// cube of the shells; in 2D, their square).
pub fn size_over_default(config: &Config) -> f64 {
    let default = MethodConfig::defaults(config.method.kind(), config.dim, DEFAULT_SHELLS);
    match (&config.method, &default) {
        (MethodConfig::DropRoll(d), MethodConfig::DropRoll(e)) => d.drops as f64 / e.drops as f64,
        (MethodConfig::Mcm(m), MethodConfig::Mcm(e)) => {
            m.params.spheres as f64 / e.params.spheres as f64
        }
        _ => {
            let radius = |shells: u32| 2.0 * shells as f64 + 1.0;
            (radius(config.shells) / radius(DEFAULT_SHELLS)).powi(config.dim.count() as i32)
        }
    }
}

/// Shard `index` of `count` (1-based, as `--shard 2/8`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = NotKOfN;
    fn from_str(s: &str) -> Result<Shard, NotKOfN> {
        let (index, count) = k_of_n(s, "shard")?;
        Ok(Shard { index, count })
    }
}

/// Text that is not `K/N` with 1 <= K <= N.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what} must be K/N with 1 <= K <= N, e.g. 2/8; got {given:?}")]
pub struct NotKOfN {
    pub what: String,
    pub given: String,
}

/// `K/N` with 1 <= K <= N, as job arrays number their tasks (`what` names
/// the option in the message).
pub fn k_of_n(s: &str, what: &str) -> Result<(u64, u64), NotKOfN> {
    let bad = || NotKOfN {
        what: what.into(),
        given: s.into(),
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (index, count) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if index < 1 || index > count {
        return Err(bad());
    }
    Ok((index, count))
}

impl Config {
    /// The clusters this run (or shard) grows.
    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.clusters).filter(move |j| match self.shard {
            Some(s) => j % s.count == s.index - 1,
            None => true,
        })
    }
}

/// Options that change a method's defaults; each applies to one method
/// (`drops` to drop and roll, the others to MCM).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MethodOptions {
    pub drops: Option<u32>,
    pub gas: Option<u32>,
    pub step: Option<f64>,
    pub sweeps: Option<u32>,
    pub overlap: Option<f64>,
    pub contact_tol: Option<f64>,
    pub protocol: Option<Protocol>,
}

/// What is wrong with the options of an ensemble (`option` as the library
/// names it: `drops`, `contact_tol`, ...).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("{option} applies to the {applies} method, not {method}")]
    NotForMethod {
        option: &'static str,
        applies: &'static str,
        method: &'static str,
    },
    #[error("{option} must be in {range}, got {value}")]
    OutOfRange {
        option: &'static str,
        range: &'static str,
        value: f64,
    },
}

impl Config {
    /// The configuration with `options` applied to its method's defaults;
    /// options of another method and values out of range are refused.
    pub fn with_options(mut self, o: &MethodOptions) -> Result<Config, ConfigError> {
        let kind = self.method.kind();
        let refuse = |option: &'static str, set: bool, applies: Method| {
            if set && kind != applies {
                return Err(ConfigError::NotForMethod {
                    option,
                    applies: applies.name(),
                    method: kind.name(),
                });
            }
            Ok(())
        };
        refuse("drops", o.drops.is_some(), Method::DropRoll)?;
        refuse("gas", o.gas.is_some(), Method::Mcm)?;
        refuse("step", o.step.is_some(), Method::Mcm)?;
        refuse("sweeps", o.sweeps.is_some(), Method::Mcm)?;
        refuse("overlap", o.overlap.is_some(), Method::Mcm)?;
        refuse("contact_tol", o.contact_tol.is_some(), Method::Mcm)?;
        refuse("protocol", o.protocol.is_some(), Method::Mcm)?;
        let within = |option: &'static str, range: &'static str, value: f64, lo: f64, hi: f64| {
            if value > lo && value < hi {
                Ok(())
            } else {
                Err(ConfigError::OutOfRange {
                    option,
                    range,
                    value,
                })
            }
        };
        match &mut self.method {
            MethodConfig::DropRoll(d) => {
                if let Some(drops) = o.drops {
                    within("drops", "[1, 2^32)", drops as f64, 0.5, f64::INFINITY)?;
                    d.drops = drops;
                }
            }
            MethodConfig::Mcm(m) => {
                let p = &mut m.params;
                p.protocol = o.protocol.unwrap_or(p.protocol);
                let gas = McmParams::gas(self.shells, self.dim, p.protocol);
                p.spheres = o.gas.unwrap_or(gas);
                p.step = o.step.unwrap_or(p.step);
                p.sweeps = o.sweeps.unwrap_or(p.sweeps);
                p.overlap = o.overlap.unwrap_or(p.overlap);
                within("step", "(0, 0.5)", p.step, 0.0, 0.5)?;
                within("overlap", "(0, 0.1)", p.overlap, 0.0, 0.1)?;
                if let Some(t) = o.contact_tol {
                    within("contact_tol", "(0, 1)", t, 0.0, 1.0)?;
                    m.contact_tol = t;
                }
            }
            MethodConfig::Cage | MethodConfig::Park => {}
        }
        Ok(self)
    }
}

/// The JSON result of an ensemble.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnsembleResult {
    /// "vorocage-ensemble/1".
    pub schema: String,
    pub config: Config,
    pub summary: Summary,
}

pub const SCHEMA: &str = "vorocage-ensemble/1";

/// Why an ensemble could not be run, resumed or merged. Messages name
/// no option: the command line adds its flags.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}, line 1: not a vorocage ensemble log header: {source}", path.display())]
    NotALog {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{}, line 1: a log of format {found} (this vorocage writes and reads {LOG_VERSION}, whose records carry the jamming diagnostics and the collective-jamming verdict); run again with another output file", path.display())]
    LogFormat { path: PathBuf, found: u32 },
    #[error("{}, line 1: written by {}, whose clusters differ from this vorocage's ({}, results generation {RESULTS}); delete the log or choose another output file to start afresh", path.display(), writer.as_ref().map_or("an earlier vorocage".into(), |v| format!("vorocage {v}")), env!("CARGO_PKG_VERSION"))]
    OtherGeneration {
        path: PathBuf,
        /// The version that wrote the log, when it says.
        writer: Option<String>,
    },
    #[error("{}, line {line}: not a cluster record: {source}", path.display())]
    BadRecord {
        path: PathBuf,
        line: usize,
        source: serde_json::Error,
    },
    #[error("{}, line {line}: cluster {index} appears twice, with different results", path.display())]
    RepeatedCluster {
        path: PathBuf,
        line: usize,
        index: u64,
    },
    #[error("{}, line {line}: {problem}", path.display())]
    NotText {
        path: PathBuf,
        line: usize,
        problem: crate::io::text::NotText,
    },
    #[error("{}: an empty log", .0.display())]
    EmptyLog(PathBuf),
    #[error(transparent)]
    Locked(#[from] crate::io::lock::LockError),
    #[error("{} was written by a different run ({}); this run is {}. Resume with the same arguments (any number of clusters: more grows the log, fewer uses its first ones), delete the log to start afresh, or choose another output file", path.display(), describe(theirs), describe(ours))]
    OtherRun {
        path: PathBuf,
        theirs: Box<Config>,
        ours: Box<Config>,
    },
    #[error("cluster {index}: {source}")]
    Cluster { index: u64, source: VoronoiError },
    #[error("cannot start the threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    #[error("no logs to merge")]
    NoLogs,
    #[error("cluster {0} is in more than one log, with different results")]
    InTwoLogs(u64),
    #[error("the logs hold {found} of the {total} clusters; finish the missing shards first")]
    Incomplete { found: u64, total: u64 },
}

impl EnsembleError {
    /// Whether choosing another output file gets past this error.
    pub fn another_output_helps(&self) -> bool {
        matches!(
            self,
            EnsembleError::LogFormat { .. }
                | EnsembleError::OtherGeneration { .. }
                | EnsembleError::OtherRun { .. }
                | EnsembleError::Locked(_)
        )
    }
}

/// The log format: 2 added the jamming diagnostics to the records, 3 the
/// collective-jamming verdict.
const LOG_VERSION: u32 = 3;

/// The generation of the clusters' results, raised whenever a cluster
/// grown from the same configuration comes out different (a method fixed
/// or changed), so that no log is resumed or merged across such a change.
/// The test `clusters_are_those_of_this_results_generation` holds a
/// fingerprint of the first clusters of every method and fails when they
/// change, as a reminder.
pub const RESULTS: u32 = 3;

/// The log's first line.
#[derive(Serialize, Deserialize)]
struct Header {
    vorocage_log: u32,
    /// The program that wrote the log, and its results generation (absent
    /// from logs before they were recorded).
    #[serde(default)]
    version: Option<String>,
    #[serde(default)]
    results: Option<u32>,
    config: Config,
}

/// Whether `line` is the first line of an ensemble's log (of any version).
pub fn is_log_header(line: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(line)
        .is_ok_and(|v| v.get("vorocage_log").is_some_and(|n| n.is_u64()))
}

/// Grows cluster `j` of the ensemble.
pub fn grow_cluster(config: &Config, j: u64) -> Cluster {
    grow_reporting(config, j, &|_| {})
}

/// [`grow_cluster`], calling `grown(k)` as shell k is complete, when the
/// method grows shell by shell.
fn grow_reporting(config: &Config, j: u64, grown: &dyn Fn(u32)) -> Cluster {
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    rng.set_stream(j);
    config
        .method
        .grower()
        .grow(config.dim, config.shells, &mut rng, grown)
}

/// The contact tolerance of the ensemble.
pub fn contact_tol(config: &Config) -> f64 {
    config.method.grower().contact_tol()
}

/// Grows and measures cluster `j`.
pub fn cluster_record(config: &Config, j: u64) -> Result<ClusterRecord, EnsembleError> {
    cluster_record_reporting(config, j, &|_| {})
}

/// [`cluster_record`], calling `grown` as [`grow_reporting`] does.
fn cluster_record_reporting(
    config: &Config,
    j: u64,
    grown: &dyn Fn(u32),
) -> Result<ClusterRecord, EnsembleError> {
    let cluster = grow_reporting(config, j, grown);
    let tol = contact_tol(config);
    let mut record = measure(j, config.dim, &cluster.centres, config.shells, tol)
        .map_err(|source| EnsembleError::Cluster { index: j, source })?;
    let per_shell = |which: Outcome| {
        let mut counts = vec![0u32; config.shells as usize];
        for &(i, outcome) in &cluster.outcomes {
            if outcome == which {
                counts[cluster.built_shell[i as usize] as usize] += 1;
            }
        }
        counts
    };
    record.unsettled = cluster.unsettled;
    record.stuck = cluster.stuck as u32;
    record.uncageable = per_shell(Outcome::Uncageable);
    record.too_small = per_shell(Outcome::TooSmallToSample);
    Ok(record)
}

/// A log opened for a run, locked for it alone: the records it already
/// holds for the run, and the clusters still to grow.
pub struct OpenLog {
    config: Config,
    path: PathBuf,
    records: Vec<ClusterRecord>,
    /// Records found twice in the log with the same bytes (a log written by
    /// two runs at once before logs were locked): read once.
    pub duplicates: usize,
    _lock: OutputLock,
}

/// Opens (or starts) the log of `config` at `log`, locked against other
/// runs (`wait`: until the holder is done, else refused at once). A log of
/// the same run with another number of clusters is taken: a larger number
/// grows it (its header is rewritten to the new count), a smaller one uses
/// its first clusters.
pub fn open_log(config: &Config, log: &Path, wait: bool) -> Result<OpenLog, EnsembleError> {
    let lock = OutputLock::acquire(log, wait)?;
    let io = |source| EnsembleError::Io {
        path: log.to_path_buf(),
        source,
    };
    let (records, duplicates) = if log.exists() {
        let found = read_log(log)?;
        let same_run = Config {
            clusters: config.clusters,
            ..found.config.clone()
        };
        if &same_run != config {
            return Err(EnsembleError::OtherRun {
                path: log.to_path_buf(),
                theirs: Box::new(found.config),
                ours: Box::new(config.clone()),
            });
        }
        if config.clusters > found.config.clusters {
            // The header states the count: rewritten whole, atomically,
            // with the records as they stand (a torn last line dropped).
            let bytes = std::fs::read(log).map_err(io)?;
            let body = &bytes[found.header_bytes as usize..found.good_bytes as usize];
            let mut text = header_line(config).into_bytes();
            text.extend_from_slice(body);
            crate::io::atomic::write_atomic(log, &text).map_err(io)?;
        } else {
            // Drop a torn last line before appending.
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(log)
                .map_err(io)?;
            file.set_len(found.good_bytes).map_err(io)?;
        }
        let wanted: std::collections::HashSet<u64> = config.indices().collect();
        let records = found
            .records
            .into_iter()
            .filter(|r| wanted.contains(&r.index))
            .collect();
        (records, found.duplicates)
    } else {
        std::fs::write(log, header_line(config)).map_err(io)?;
        (Vec::new(), 0)
    };
    Ok(OpenLog {
        config: config.clone(),
        path: log.to_path_buf(),
        records,
        duplicates,
        _lock: lock,
    })
}

impl OpenLog {
    /// Clusters of the run already in the log.
    pub fn reused(&self) -> usize {
        self.records.len()
    }

    /// Grows the missing clusters on `threads` threads, appending each to
    /// the log as it finishes; returns every record of the run in cluster
    /// order. `on_shell(k)` is called for k = 1 to `shells` of each cluster:
    /// as shell k is complete, when the method grows shell by shell, and the
    /// last once the cluster is measured and logged.
    pub fn grow(
        self,
        threads: usize,
        on_shell: &(dyn Fn(u32) + Sync),
    ) -> Result<Vec<ClusterRecord>, EnsembleError> {
        let OpenLog {
            config,
            path,
            mut records,
            ..
        } = self;
        let io = |source| EnsembleError::Io {
            path: path.clone(),
            source,
        };
        let done: std::collections::HashSet<u64> = records.iter().map(|r| r.index).collect();
        let missing: Vec<u64> = config.indices().filter(|j| !done.contains(j)).collect();
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(io)?;
        let writer = Mutex::new(file);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let fresh: Vec<Result<ClusterRecord, EnsembleError>> = pool.install(|| {
            missing
                .par_iter()
                .map(|&j| {
                    let shells = config.shells;
                    let reported = std::cell::Cell::new(0);
                    let record = cluster_record_reporting(&config, j, &|k| {
                        if k < shells {
                            reported.set(k);
                            on_shell(k);
                        }
                    })?;
                    let mut line = serde_json::to_string(&record).expect("a record serialises");
                    line.push('\n');
                    writer
                        .lock()
                        .expect("no thread panicked holding the log")
                        .write_all(line.as_bytes())
                        .map_err(io)?;
                    (reported.get() + 1..=shells).for_each(on_shell);
                    Ok(record)
                })
                .collect()
        });
        for r in fresh {
            records.push(r?);
        }
        records.sort_by_key(|r| r.index);
        Ok(records)
    }
}

/// Runs (or resumes) the ensemble of `config`, logging to `log`, on
/// `threads` threads ([`open_log`] refusing a log another run holds, then
/// [`OpenLog::grow`]); `on_done` is called as each cluster finishes (and
/// once per cluster found in the log). Returns the records in cluster
/// order, and how many of them were read from the log.
pub fn run(
    config: &Config,
    log: &Path,
    threads: usize,
    on_done: &(dyn Fn() + Sync),
) -> Result<(Vec<ClusterRecord>, usize), EnsembleError> {
    let open = open_log(config, log, false)?;
    let reused = open.reused();
    (0..reused).for_each(|_| on_done());
    let shells = config.shells;
    let records = open.grow(threads, &|k| {
        if k == shells {
            on_done()
        }
    })?;
    Ok((records, reused))
}

fn header_line(config: &Config) -> String {
    let header = Header {
        vorocage_log: LOG_VERSION,
        version: Some(env!("CARGO_PKG_VERSION").into()),
        results: Some(RESULTS),
        config: config.clone(),
    };
    let mut line = serde_json::to_string(&header).expect("a header serialises");
    line.push('\n');
    line
}

/// A log as read.
struct LogContents {
    config: Config,
    records: Vec<ClusterRecord>,
    /// Records that repeat an earlier one byte for byte, left out.
    duplicates: usize,
    /// Bytes of the header line, and of the whole lines (a torn last line
    /// is left out).
    header_bytes: u64,
    good_bytes: u64,
}

/// Reads a log. A cluster found twice is read once when both lines are the
/// same bytes (a log written twice over stays usable), and refused when
/// they differ. Lines are read no longer than any record is, so a file
/// that is not a log is refused at its start.
fn read_log(path: &Path) -> Result<LogContents, EnsembleError> {
    use crate::io::text::{TextCheck, TextError};
    use crate::io::tuning::MAX_LINE;
    let io = |source| EnsembleError::Io {
        path: path.to_path_buf(),
        source,
    };
    let path_buf = || path.to_path_buf();
    let file = std::fs::File::open(path).map_err(io)?;
    let mut reader = std::io::BufReader::new(file);
    let mut check = TextCheck::new(true, 1, 0);
    let mut config: Option<Config> = None;
    let mut records: Vec<ClusterRecord> = Vec::new();
    let (mut good, mut header_bytes, mut duplicates) = (0u64, 0u64, 0usize);
    let mut seen = std::collections::HashMap::new();
    let mut buffer = Vec::new();
    for line_number in 1.. {
        buffer.clear();
        let n = (&mut reader)
            .take(MAX_LINE as u64 + 2)
            .read_until(b'\n', &mut buffer)
            .map_err(io)?;
        if n == 0 {
            break;
        }
        check.feed(&buffer).map_err(|e| match e {
            TextError::Read(e) => io(e),
            TextError::NotText { line, problem } => EnsembleError::NotText {
                path: path_buf(),
                line,
                problem,
            },
        })?;
        if !buffer.ends_with(b"\n") {
            // Torn by an interruption: the cluster is grown again.
            break;
        }
        let text = String::from_utf8_lossy(&buffer);
        let text = text.trim_end();
        if line_number == 1 {
            let header: Header =
                serde_json::from_str(text).map_err(|source| EnsembleError::NotALog {
                    path: path_buf(),
                    source,
                })?;
            if header.vorocage_log != LOG_VERSION {
                return Err(EnsembleError::LogFormat {
                    path: path_buf(),
                    found: header.vorocage_log,
                });
            }
            if header.results != Some(RESULTS) {
                return Err(EnsembleError::OtherGeneration {
                    path: path_buf(),
                    writer: header.version,
                });
            }
            config = Some(header.config);
            header_bytes = n as u64;
        } else {
            let record: ClusterRecord =
                serde_json::from_str(text).map_err(|source| EnsembleError::BadRecord {
                    path: path_buf(),
                    line: line_number,
                    source,
                })?;
            match seen.get(&record.index) {
                None => {
                    seen.insert(record.index, records.len());
                    records.push(record);
                }
                Some(&k) if same_bytes(&records[k], text) => duplicates += 1,
                Some(_) => {
                    return Err(EnsembleError::RepeatedCluster {
                        path: path_buf(),
                        line: line_number,
                        index: record.index,
                    })
                }
            }
        }
        good += n as u64;
    }
    let config = config.ok_or_else(|| EnsembleError::EmptyLog(path_buf()))?;
    Ok(LogContents {
        config,
        records,
        duplicates,
        header_bytes,
        good_bytes: good,
    })
}

/// Whether `line` is `record` as a log writes it (floats round-trip, so a
/// record read back writes the same bytes).
fn same_bytes(record: &ClusterRecord, line: &str) -> bool {
    serde_json::to_string(record).is_ok_and(|t| t == line)
}

/// The records of a whole run, merged from its shards' logs.
pub struct Merged {
    pub config: Config,
    pub records: Vec<ClusterRecord>,
    /// Records found twice, the same bytes each time, read once.
    pub duplicates: usize,
}

/// Merges the logs of the shards of one ensemble into the records of the
/// whole run, checking that they belong together and cover every cluster.
/// A cluster in two logs with the same bytes is read once.
pub fn merge(logs: &[PathBuf]) -> Result<Merged, EnsembleError> {
    let mut whole: Option<Config> = None;
    let mut records: Vec<ClusterRecord> = Vec::new();
    let mut duplicates = 0;
    for log in logs {
        let found = read_log(log)?;
        duplicates += found.duplicates;
        let unsharded = Config {
            shard: None,
            ..found.config.clone()
        };
        match &whole {
            None => whole = Some(unsharded),
            Some(w) if *w != unsharded => {
                return Err(EnsembleError::OtherRun {
                    path: log.clone(),
                    theirs: Box::new(found.config),
                    ours: Box::new(w.clone()),
                })
            }
            Some(_) => {}
        }
        records.extend(found.records);
    }
    let config = whole.ok_or(EnsembleError::NoLogs)?;
    records.sort_by_key(|r| r.index);
    let before = records.len();
    let mut clash = None;
    records.dedup_by(|b, a| {
        let same_index = a.index == b.index;
        if same_index && a != b {
            clash = Some(a.index);
        }
        same_index
    });
    if let Some(index) = clash {
        return Err(EnsembleError::InTwoLogs(index));
    }
    duplicates += before - records.len();
    let missing = config.clusters - records.len() as u64;
    if missing > 0 || records.iter().any(|r| r.index >= config.clusters) {
        return Err(EnsembleError::Incomplete {
            found: records.len() as u64,
            total: config.clusters,
        });
    }
    Ok(Merged {
        config,
        records,
        duplicates,
    })
}

/// The result of a finished run; `resamples` bootstrap resamples over
/// clusters (0: no intervals), seeded by the ensemble's seed.
pub fn result(config: &Config, records: &[ClusterRecord], resamples: u32) -> EnsembleResult {
    let bootstrap = (resamples > 0).then_some(Bootstrap {
        resamples,
        seed: config.seed,
    });
    EnsembleResult {
        schema: SCHEMA.into(),
        config: config.clone(),
        summary: summarise(config.dim, records, bootstrap),
    }
}

fn describe(c: &Config) -> String {
    let shard = c.shard.map_or(String::new(), |s| {
        format!(", shard {}/{}", s.index, s.count)
    });
    format!(
        "{} {}d, {} clusters, seed {}, {} shells{shard}",
        c.method.name(),
        c.dim,
        c.clusters,
        c.seed,
        c.shells
    )
}

/// The first `count` clusters of this run (or shard) as extended XYZ, one
/// frame per cluster, with each sphere's radius and shell (contact-graph
/// distance from the central sphere, -1 when not connected); OVITO reads it.
pub fn clusters_xyz(config: &Config, count: usize) -> String {
    let chosen: Vec<u64> = config.indices().take(count).collect();
    let frames: Vec<String> = chosen
        .par_iter()
        .map(|&j| {
            let cluster = grow_cluster(config, j);
            let shells = contact_shells(&cluster.centres, contact_tol(config));
            let mut frame = format!(
                "{}\nProperties=species:S:1:pos:R:3:radius:R:1:shell:I:1 pbc=\"F F F\" cluster={j} method={} dim={} seed={}\n",
                cluster.centres.len(),
                config.method.name(),
                config.dim,
                config.seed
            );
            // "X": a neutral type (ASE's dummy atom), not an element.
            for (p, &s) in cluster.centres.iter().zip(&shells) {
                let shell = if s == u32::MAX { -1 } else { s as i64 };
                frame.push_str(&format!("X {} {} {} 0.5 {shell}\n", p[0], p[1], p[2]));
            }
            frame
        })
        .collect();
    frames.concat()
}

/// The log beside a result file: `x.json` -> `x.jsonl`.
pub fn log_path(out: &Path) -> PathBuf {
    out.with_extension("jsonl")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_over_the_defaults_grow_as_the_shells_power_the_dimension() {
        let size =
            |method, dim, shells| size_over_default(&default_config(method, dim, shells, None));
        for method in Method::ALL {
            assert_eq!(size(method, Dim::Three, DEFAULT_SHELLS), 1.0, "{method:?}");
        }
        assert_eq!(size(Method::Cage, Dim::Three, 10), (21.0f64 / 7.0).powi(3));
        assert_eq!(size(Method::Park, Dim::Two, 10), 9.0);
        // MCM's gas grows with the shells; drop and roll's drops do not.
        // (The piston's gas fills a ball of radius K + 3.)
        let mcm = size(Method::Mcm, Dim::Three, 20) / (46.0f64 / 12.0).powi(3);
        assert!((mcm - 1.0).abs() < 1e-3, "{mcm}");
        assert_eq!(size(Method::DropRoll, Dim::Three, 20), 1.0);
    }

    fn config(clusters: u64, shard: Option<Shard>) -> Config {
        Config {
            method: MethodConfig::Cage,
            dim: Dim::Three,
            clusters,
            seed: 5,
            shells: 2,
            shard,
        }
    }

    /// FNV-1a over the bits of the first clusters' centres of every method
    /// (3D and 2D, default parameters, seed 1): a change here means that
    /// logs of the old clusters must not be resumed. Raise [`RESULTS`] and
    /// put in the new fingerprints.
    #[test]
    fn clusters_are_those_of_this_results_generation() {
        assert_eq!(RESULTS, 3);
        let expected: [(Method, Dim, u64); 8] = FINGERPRINTS;
        let mut found = Vec::new();
        for (method, dim, _) in expected {
            let config = Config {
                seed: 1,
                ..default_config(method, dim, 3, Some(2))
            };
            let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
            for j in 0..2 {
                for p in grow_cluster(&config, j).centres {
                    for x in p {
                        for byte in x.to_bits().to_le_bytes() {
                            hash = (hash ^ byte as u64).wrapping_mul(0x100_0000_01b3);
                        }
                    }
                }
            }
            found.push((method, dim, hash));
        }
        assert_eq!(found, expected, "results changed: raise RESULTS");
    }

    const FINGERPRINTS: [(Method, Dim, u64); 8] = [
        (Method::Cage, Dim::Three, 0xaa4d22b28f748093),
        (Method::Park, Dim::Three, 0xdf6c9b6b852567a5),
        (Method::DropRoll, Dim::Three, 0xf1f80f72e03b487b),
        (Method::Mcm, Dim::Three, 0xbc2a0af375e77d75),
        (Method::Cage, Dim::Two, 0xf44995351d74a7e8),
        (Method::Park, Dim::Two, 0xb629a31281d015aa),
        (Method::DropRoll, Dim::Two, 0x64976a6e009aee23),
        (Method::Mcm, Dim::Two, 0xf41aa2965fa9226c),
    ];

    /// Options apply to their own method, in range, and are refused by
    /// variant otherwise.
    #[test]
    fn method_options_apply_to_their_method() {
        let defaults = |m| default_config(m, Dim::Three, 3, Some(2));
        let drops = MethodOptions {
            drops: Some(10),
            ..Default::default()
        };
        assert_eq!(
            defaults(Method::Cage).with_options(&drops),
            Err(ConfigError::NotForMethod {
                option: "drops",
                applies: "droproll",
                method: "cage"
            })
        );
        assert_eq!(
            defaults(Method::DropRoll)
                .with_options(&drops)
                .unwrap()
                .method,
            MethodConfig::DropRoll(DropRoll { drops: 10 })
        );
        let mcm = MethodOptions {
            step: Some(0.02),
            protocol: Some(Protocol::Paper),
            contact_tol: Some(1e-3),
            ..Default::default()
        };
        let MethodConfig::Mcm(m) = defaults(Method::Mcm).with_options(&mcm).unwrap().method else {
            panic!("an mcm configuration")
        };
        assert_eq!(
            (m.params.step, m.params.protocol, m.contact_tol),
            (0.02, Protocol::Paper, 1e-3)
        );
        let steep = MethodOptions {
            step: Some(0.7),
            ..Default::default()
        };
        assert!(matches!(
            defaults(Method::Mcm).with_options(&steep),
            Err(ConfigError::OutOfRange { option: "step", .. })
        ));
    }

    /// A configuration is written flat, each method's parameters beside
    /// the others, and read back the same; another method's parameters
    /// are refused.
    #[test]
    fn configurations_round_trip_and_refuse_foreign_parameters() {
        for method in Method::ALL {
            let c = default_config(method, Dim::Three, 3, None);
            let text = serde_json::to_string(&c).unwrap();
            assert_eq!(serde_json::from_str::<Config>(&text).unwrap(), c);
            assert_eq!(text.contains("\"drops\""), method == Method::DropRoll);
            assert_eq!(text.contains("\"mcm\""), method == Method::Mcm);
        }
        let cage_with_drops =
            r#"{"method":"cage","dim":3,"clusters":1,"seed":1,"shells":3,"shard":null,"drops":5}"#;
        let err = serde_json::from_str::<Config>(cage_with_drops).unwrap_err();
        assert!(err.to_string().contains("another method"), "{err}");
    }

    /// Merging and resuming refuse what does not belong together, by
    /// variant: too few shards, a shard twice, no logs, a foreign file, a
    /// log of another run.
    #[test]
    fn merges_and_resumes_are_refused_by_variant() {
        let dir = std::env::temp_dir().join(format!("vorocage-merge-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let log = dir.join("half.jsonl");
        let half = config(4, Some(Shard { index: 1, count: 2 }));
        run(&half, &log, 1, &|| {}).unwrap();
        assert!(matches!(
            merge(std::slice::from_ref(&log)),
            Err(EnsembleError::Incomplete { found: 2, total: 4 })
        ));
        // The same records twice are read once.
        assert!(matches!(
            merge(&[log.clone(), log.clone()]),
            Err(EnsembleError::Incomplete { found: 2, total: 4 })
        ));
        assert!(matches!(merge(&[]), Err(EnsembleError::NoLogs)));
        let other = config(5, None);
        let e = run(&other, &log, 1, &|| {}).unwrap_err();
        assert!(matches!(e, EnsembleError::OtherRun { .. }) && e.another_output_helps());
        let foreign = dir.join("foreign.jsonl");
        std::fs::write(&foreign, "{\"not\": \"a log\"}\n").unwrap();
        assert!(matches!(
            merge(&[foreign]),
            Err(EnsembleError::NotALog { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The schema page quotes the log's header and the result's schema as
    /// this vorocage writes them; it fails when they drift apart.
    #[test]
    fn the_schema_page_shows_what_is_written() {
        let page = include_str!("../docs/ensemble-json.md");
        let line = header_line(&config(4, None));
        let head = &line[..line.find("\"config\":").unwrap() + "\"config\":".len()];
        assert!(
            page.contains(&format!("`{head}...}}`")),
            "docs/ensemble-json.md should quote the log header as {head}...}}"
        );
        assert!(page.contains(&format!("\"{SCHEMA}\"")));
    }

    #[test]
    fn shards_parse_and_partition() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/4", "5/4", "1", "a/b", "1/0", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let mut all: Vec<u64> = (1..=3)
            .flat_map(|k| {
                config(10, Some(Shard { index: k, count: 3 }))
                    .indices()
                    .collect::<Vec<_>>()
            })
            .collect();
        all.sort();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
    }

    /// The default number of drops is converged: shells 0 to 2 of every
    /// cluster are the same with twice as many drops, and not yet with half
    /// of them.
    #[test]
    fn default_drops_are_converged() {
        let same = |a: &ClusterRecord, b: &ClusterRecord| {
            a.shells.iter().zip(&b.shells).all(|(x, y)| {
                x.spheres == y.spheres
                    && x.contacts == y.contacts
                    && x.bounded == y.bounded
                    && (x.phi - y.phi).abs() <= 1e-9 * x.phi
            })
        };
        for (dim, clusters) in [(Dim::Three, 30), (Dim::Two, 60)] {
            let with = |drops| Config {
                method: MethodConfig::DropRoll(DropRoll { drops }),
                dim,
                shells: 3,
                ..config(clusters, None)
            };
            let m = crate::cluster::droproll::default_drops(dim);
            let (mut changed_later, mut changed_before) = (0, 0);
            for j in 0..clusters {
                let at = cluster_record(&with(m), j).unwrap();
                changed_later += !same(&at, &cluster_record(&with(2 * m), j).unwrap()) as u32;
                changed_before += !same(&cluster_record(&with(m / 2), j).unwrap(), &at) as u32;
            }
            assert_eq!(changed_later, 0, "{dim}D: {m} drops are not enough");
            assert!(changed_before > 0, "{dim}D: fewer than {m} drops would do");
        }
    }

    #[test]
    fn records_round_trip_through_json_exactly() {
        let r = cluster_record(&config(1, None), 0).unwrap();
        let back: ClusterRecord =
            serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
    }
}
