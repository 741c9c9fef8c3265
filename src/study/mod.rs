//! A study gathered: every cluster method's ensemble (run, or loaded from
//! saved results), the periodic packing and its analysis, the reference
//! packings, the error against wall time and the pictured clusters; what
//! [`crate::report::study`] renders. Progress is told through a callback.

use crate::analysis::contacts::contact_shells;
use crate::analysis::packing::{analyse, PackingSummary};
use crate::analysis::stats::Bootstrap;
use crate::analysis::summary::summarise;
use crate::analyze::{analyse_sample, AnalyzeError, AnalyzeOptions, Warning, MARGIN};
use crate::cluster::mcm::MCM_CONTACT_TOL;
use crate::cluster::{Method, DEFAULT_SHELLS};
use crate::ensemble::{self, EnsembleError, EnsembleResult};
use crate::geom::Dim;
use crate::io::sample::{Frames, SampleError};
use crate::packing::{pack, Packing, PackingParams};
use crate::report::documents::PackingDocument;
use crate::report::write_atomic;
use crate::voronoi::planar::Polygon;
use crate::voronoi::{planar_cells_with_polygons, VoronoiError};
use std::path::{Path, PathBuf};

/// A step of [`gather`], as it begins (or a doubtful reference).
#[derive(Debug)]
pub enum Step {
    Ensemble {
        method: Method,
        dim: Dim,
        clusters: u64,
    },
    /// Clusters of the ensemble just begun found in its log.
    Reused {
        clusters: usize,
        log: PathBuf,
    },
    Packing {
        spheres: usize,
    },
    /// A reference packing is doubtful but not wrong.
    Warning(Warning),
}

impl std::fmt::Display for Step {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Step::Ensemble {
                method,
                dim,
                clusters,
            } => write!(f, "{} ensemble, {dim}D, {clusters} clusters", method.name()),
            Step::Reused { clusters, log } => {
                write!(f, "{clusters} of them reused from {}", log.display())
            }
            Step::Packing { spheres } => write!(f, "packing of {spheres} spheres"),
            Step::Warning(w) => write!(f, "warning: {w}"),
        }
    }
}

/// Why a study could not be gathered.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{}: neither an ensemble result nor a packing", .0.display())]
    NotAResult(PathBuf),
    #[error("{path}: an ensemble's log, not its result: merge it first (`vorocage merge {path} --out FILE.json`) and give FILE.json", path = .0.display())]
    ALog(PathBuf),
    #[error("{}: not the JSON of `vorocage analyze --out` (one frame)", .0.display())]
    NotAnAnalysis(PathBuf),
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
    #[error(transparent)]
    Sample(#[from] SampleError),
    /// A reference packing the defaults cannot analyse.
    #[error("{source}")]
    Reference { path: PathBuf, source: AnalyzeError },
    #[error("the report's packing: {0}")]
    Packing(VoronoiError),
    #[error("the 2D cells of {method}'s cluster 0: {source}")]
    Cells {
        method: String,
        source: VoronoiError,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn json(path: &Path) -> impl FnOnce(serde_json::Error) -> StudyError + '_ {
    move |source| StudyError::Json {
        path: path.to_path_buf(),
        source,
    }
}

/// Spheres of the report's packing.
pub const PACKING_SPHERES: usize = 1000;

/// What the report is made of.
pub struct Study {
    /// The 3D ensembles, and the 2D ones when asked for.
    pub ensembles: Vec<(String, EnsembleResult)>,
    pub ensembles_2d: Vec<(String, EnsembleResult)>,
    pub packing: Packing,
    pub packing_summary: PackingSummary,
    pub references: Vec<Reference>,
    /// A point (contact number, phi) the second fit line passes through.
    pub fit_through: Option<(f64, f64)>,
    /// The standard error of Phi_c against the wall time of the first
    /// clusters per method, measured by growing them again one after
    /// another on one core.
    pub error_time: Vec<Named>,
    /// Cluster 0 of each method, 3D and 2D.
    pub pictures: Vec<Picture>,
}

/// A packing given as a reference (an experiment's, or any file), analysed
/// as `vorocage analyze` does.
pub struct Reference {
    pub label: String,
    /// Where it came from: the file, its format and boundary.
    pub source: String,
    pub summary: PackingSummary,
}

/// What the user asks the report to hold beyond its defaults.
#[derive(Clone, Debug, Default)]
pub struct Extras {
    /// Reference packings: a packing file or an `analyze --out` JSON, and
    /// its label (default: the file's stem).
    pub references: Vec<(PathBuf, Option<String>)>,
    pub fit_through: Option<(f64, f64)>,
    /// Also the 2D ensembles and their table.
    pub with_2d: bool,
}

/// Reads and analyses a reference: an `analyze --out` JSON as it is, any
/// other file as `vorocage analyze FILE` with the defaults would (its
/// first frame, its own box, contacts within 1e-4 as for the packing).
fn reference(
    path: &Path,
    label: Option<&str>,
    progress: &mut dyn FnMut(Step),
) -> Result<Reference, StudyError> {
    let label = label.map_or_else(
        || {
            path.file_stem()
                .map_or("reference".into(), |s| s.to_string_lossy().into_owned())
        },
        String::from,
    );
    let is_json = path.extension().is_some_and(|e| e == "json");
    if is_json {
        let text = std::fs::read_to_string(path).map_err(io(path))?;
        if text.lines().next().is_some_and(ensemble::is_log_header) {
            return Err(StudyError::ALog(path.into()));
        }
        let value: serde_json::Value = serde_json::from_str(&text).map_err(json(path))?;
        if value["schema"] != crate::analyze::SCHEMA || value.get("summary").is_none() {
            return Err(StudyError::NotAnAnalysis(path.into()));
        }
        let summary: PackingSummary =
            serde_json::from_value(value["summary"].clone()).map_err(json(path))?;
        let source = format!(
            "{} ({})",
            path.display(),
            value["source"]["format"].as_str().unwrap_or("analysis")
        );
        return Ok(Reference {
            label,
            source,
            summary,
        });
    }
    let frames = Frames::open(path)?;
    let sample = frames.frame(0)?;
    let options = AnalyzeOptions::default();
    let name = path.display().to_string();
    let done = analyse_sample(path, &name, sample, &options, &mut |w| {
        progress(Step::Warning(w))
    })
    .map_err(|source| StudyError::Reference {
        path: path.into(),
        source,
    })?;
    let source = format!(
        "{} ({}, {})",
        path.display(),
        done.format,
        if done.sides.is_some() {
            "periodic"
        } else {
            "finite"
        }
    );
    Ok(Reference {
        label,
        source,
        summary: done.summary,
    })
}

/// Runs what `from` does not provide; results and logs go to `dir`;
/// `progress` hears each step.
pub fn gather(
    dir: &Path,
    clusters: Option<u64>,
    from: &[PathBuf],
    threads: usize,
    extras: &Extras,
    progress: &mut dyn FnMut(Step),
) -> Result<Study, StudyError> {
    // The references first: a bad file fails before the ensembles run.
    let references = extras
        .references
        .iter()
        .map(|(path, label)| reference(path, label.as_deref(), progress))
        .collect::<Result<Vec<_>, _>>()?;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let (loaded, packing) = load(from)?;
    let mut by_dim = [Vec::new(), Vec::new()];
    let dims: &[Dim] = if extras.with_2d {
        &[Dim::Three, Dim::Two]
    } else {
        &[Dim::Three]
    };
    for &dim in dims {
        for method in Method::ALL {
            let name = method.name();
            let ensembles = &mut by_dim[(dim == Dim::Two) as usize];
            if let Some(r) = loaded
                .iter()
                .find(|r| r.config.method.kind() == method && r.config.dim == dim)
            {
                ensembles.push((name.to_string(), r.clone()));
                continue;
            }
            let config = ensemble::default_config(method, dim, DEFAULT_SHELLS, clusters);
            progress(Step::Ensemble {
                method,
                dim,
                clusters: config.clusters,
            });
            // The 3D logs keep their names of before the 2D ones existed.
            let stem = if dim == Dim::Three {
                format!("ensemble-{name}")
            } else {
                format!("ensemble-{name}-2d")
            };
            let log = dir.join(format!("{stem}.jsonl"));
            let (records, reused) = ensemble::run(&config, &log, threads, &|| {})?;
            if reused > 0 {
                progress(Step::Reused {
                    clusters: reused,
                    log: log.clone(),
                });
            }
            let result =
                ensemble::result(&config, &records, Bootstrap::usual(config.seed).resamples);
            let json = serde_json::to_string_pretty(&result).expect("results serialise");
            let path = dir.join(format!("{stem}.json"));
            write_atomic(&path, json.as_bytes()).map_err(io(&path))?;
            ensembles.push((name.to_string(), result));
        }
    }
    let [ensembles, ensembles_2d] = by_dim;
    let packing = match packing {
        Some(p) => p,
        None => {
            progress(Step::Packing {
                spheres: PACKING_SPHERES,
            });
            fresh_packing(dir)?
        }
    };
    let scaled: Vec<[f64; 3]> = packing
        .positions
        .iter()
        .map(|q| q.map(|x| x / packing.diameter))
        .collect();
    let side = packing.side / packing.diameter;
    let packing_summary = analyse(
        &scaled,
        Some([side; 3]),
        MCM_CONTACT_TOL,
        MARGIN,
        Some(Bootstrap::usual(1)),
    )
    .map_err(StudyError::Packing)?;
    let error_time = error_against_time(&ensembles)?;
    let pictures = pictures(&ensembles)?;
    Ok(Study {
        ensembles,
        ensembles_2d,
        packing,
        packing_summary,
        references,
        fit_through: extras.fit_through,
        error_time,
        pictures,
    })
}

/// The ensemble results and the packing saved in `from`.
fn load(from: &[PathBuf]) -> Result<(Vec<EnsembleResult>, Option<Packing>), StudyError> {
    let mut loaded: Vec<EnsembleResult> = Vec::new();
    let mut packing: Option<Packing> = None;
    for path in from {
        let text = std::fs::read_to_string(path).map_err(io(path))?;
        if text.lines().next().is_some_and(ensemble::is_log_header) {
            return Err(StudyError::ALog(path.into()));
        }
        let value: serde_json::Value = serde_json::from_str(&text).map_err(json(path))?;
        match value["schema"].as_str() {
            Some(ensemble::SCHEMA) => {
                loaded.push(serde_json::from_value(value).map_err(json(path))?)
            }
            Some(crate::packing::SCHEMA) => {
                packing =
                    Some(serde_json::from_value(value["packing"].clone()).map_err(json(path))?)
            }
            _ => return Err(StudyError::NotAResult(path.into())),
        }
    }
    Ok((loaded, packing))
}

/// The report's own packing, made and saved in `dir`.
fn fresh_packing(dir: &Path) -> Result<Packing, StudyError> {
    let p = pack(&PackingParams::new(PACKING_SPHERES, 1), &|_, _| {})
        .expect("equal spheres, enough of them");
    let path = dir.join("packing.json");
    let json = PackingDocument::new(&p).to_value();
    write_atomic(
        &path,
        serde_json::to_string_pretty(&json)
            .expect("serialises")
            .as_bytes(),
    )
    .map_err(io(&path))?;
    Ok(p)
}

/// Cluster 0 of each ensemble, in 3D and in 2D (the same method on
/// disks, with its Voronoi cells), for the pictures.
fn pictures(ensembles: &[(String, EnsembleResult)]) -> Result<Vec<Picture>, StudyError> {
    let mut out = Vec::new();
    for (name, r) in ensembles {
        for dim in [Dim::Three, Dim::Two] {
            let config = if dim == Dim::Three {
                r.config.clone()
            } else {
                ensemble::default_config(r.config.method.kind(), Dim::Two, r.config.shells, None)
            };
            let cluster = ensemble::grow_cluster(&config, 0);
            let shells = contact_shells(&cluster.centres, ensemble::contact_tol(&config));
            let polygons = if dim == Dim::Two {
                let flat: Vec<[f64; 2]> = cluster.centres.iter().map(|p| [p[0], p[1]]).collect();
                let cells =
                    planar_cells_with_polygons(&flat).map_err(|source| StudyError::Cells {
                        method: name.clone(),
                        source,
                    })?;
                Some(cells.into_iter().map(|(_, p)| p).collect::<Vec<_>>())
            } else {
                None
            };
            out.push(Picture {
                method: name.clone(),
                dim,
                centres: cluster.centres,
                shells,
                reported: config.shells - 1,
                polygons,
            });
        }
    }
    Ok(out)
}

/// One cluster to picture: its centres, shells and (2D) cell polygons.
pub struct Picture {
    pub method: String,
    pub dim: Dim,
    pub centres: Vec<[f64; 3]>,
    pub shells: Vec<u32>,
    /// The last reported shell.
    pub reported: u32,
    pub polygons: Option<Vec<Option<Polygon>>>,
}

/// A named series of (x, y) points, as the study keeps it.
pub type Named = (String, Vec<(f64, f64)>);

/// Per method: (seconds, standard error of Phi_c) after n clusters grown in
/// order on this thread.
fn error_against_time(ensembles: &[(String, EnsembleResult)]) -> Result<Vec<Named>, StudyError> {
    let mut out = Vec::new();
    for (name, r) in ensembles {
        let config = &r.config;
        let cap = if config.method.kind() == Method::Mcm {
            50
        } else {
            200
        };
        let largest = config.clusters.min(cap);
        let start = std::time::Instant::now();
        let mut records = Vec::new();
        let mut points = Vec::new();
        for j in 0..largest {
            records.push(ensemble::cluster_record(config, j)?);
            let n = records.len();
            if [5, 10, 20, 50, 100, 200].contains(&n) || n as u64 == largest {
                let summary = summarise(config.dim, &records, None);
                if let Some(e) = summary.shells[0].phi_mean {
                    points.push((start.elapsed().as_secs_f64(), e.error));
                }
            }
        }
        out.push((name.clone(), points));
    }
    Ok(out)
}
