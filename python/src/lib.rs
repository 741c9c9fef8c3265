//! The Python extension `vorocage._vorocage`: numpy arrays in, numpy
//! arrays and the CLI's JSON out. The Python package (`vorocage/`) checks
//! shapes and dtypes and wraps the results; here the work runs without the
//! GIL, on a rayon pool of the asked size, and errors become ValueError
//! with the engine's message.

use numpy::{PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use vorocage::analysis::contacts::contact_shells;
use vorocage::analysis::packing::CellKind;
use vorocage::analysis::stats::{Bootstrap, USUAL_RESAMPLES};
use vorocage::analyze::{
    analyse_sample, outside_domain_warning, AnalyzeError, AnalyzeOptions, Remedy,
};
use vorocage::cluster::mcm::Protocol;
use vorocage::cluster::{Method, DEFAULT_SHELLS};
use vorocage::ensemble::{self as ensembles, Config, MethodOptions};
use vorocage::geom::Dim;
use vorocage::io::sample::Sample;
use vorocage::packing::{pack, PackingParams, Sizes, DEFAULT_SPHERES, MIN_SPHERES};
use vorocage::report::documents::AnalysisDocument;
use vorocage::report::tuning::ROWS_PER_TASK;
use vorocage::voronoi::{
    compute, CellRows, CellsError, CellsRequest, Domain, Keep, PeriodicBox, Points, VoronoiError,
};
use vorocage::DEFAULT_SEED;

fn value_error(message: impl ToString) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// The argument of `analyze` that gets past an analysis error.
fn argument(remedy: Remedy) -> &'static str {
    match remedy {
        Remedy::Diameter => "diameters=",
        Remedy::BoxOrFinite => "box=",
        Remedy::Margin => "margin=",
        Remedy::Soft => "soft=True",
    }
}

/// An analysis error with the argument that gets past it.
fn analyze_error(e: AnalyzeError) -> PyErr {
    match e {
        AnalyzeError::ContactTol(t) => {
            value_error(format!("contact_tol must be in (0, 1), got {t}"))
        }
        AnalyzeError::Margin(m) => {
            value_error(format!("margin must be finite and not negative, got {m}"))
        }
        e => match e.remedy() {
            Some(r) => value_error(format!("{e} ({})", argument(r))),
            None => value_error(e),
        },
    }
}

/// Runs `work` on a pool of `threads` (all cores when None), without the
/// GIL.
fn detached<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(value_error("threads must be at least 1"));
        }
        pool = pool.num_threads(t);
    }
    let pool = pool
        .build()
        .map_err(|e| value_error(format!("cannot start the threads: {e}")))?;
    Ok(py.detach(|| pool.install(work)))
}

/// A cell error with the points named by their index (from 0).
fn cells_error(e: CellsError, periodic: bool) -> PyErr {
    match e {
        CellsError::Cells(VoronoiError::BadRadius { index, radius }) => value_error(format!(
            "radius {index} is {radius}: radii must be finite and not negative"
        )),
        CellsError::Cells(e) => value_error(e.explain(periodic, &|i| format!("point {i}"))),
        CellsError::PlanarRadii => value_error("radii are for n x 3 points (spheres)"),
        e => value_error(e),
    }
}

/// The rows of a cell table as CSR arrays: volumes (NaN when unbounded),
/// offsets, neighbour indices and, `with_areas`, facet areas; built in
/// parallel pieces of rows, joined in order.
fn csr(rows: &(impl CellRows + ?Sized), with_areas: bool) -> Csr {
    let n = rows.len();
    let pieces: Vec<Csr> = (0..n.div_ceil(ROWS_PER_TASK))
        .into_par_iter()
        .map(|t| {
            let range = t * ROWS_PER_TASK..((t + 1) * ROWS_PER_TASK).min(n);
            let (mut volumes, mut ends) = (Vec::with_capacity(range.len()), Vec::new());
            let (mut indices, mut areas) = (Vec::new(), Vec::new());
            for i in range {
                let v = rows.row(i, &mut |j, area| {
                    indices.push(j as i64);
                    if with_areas {
                        areas.push(area.unwrap_or(f64::NAN));
                    }
                });
                volumes.push(v.unwrap_or(f64::NAN));
                ends.push(indices.len() as i64);
            }
            Csr {
                volumes,
                offsets: ends,
                indices,
                areas,
            }
        })
        .collect();
    join(pieces, n)
}

/// The pieces of [`csr`] in order, their offsets made global.
fn join(pieces: Vec<Csr>, n: usize) -> Csr {
    let mut volumes = Vec::with_capacity(n);
    let mut offsets = Vec::with_capacity(n + 1);
    let total: usize = pieces.iter().map(|p| p.indices.len()).sum();
    let (mut indices, mut areas) = (Vec::with_capacity(total), Vec::new());
    offsets.push(0);
    for piece in pieces {
        let base = indices.len() as i64;
        volumes.extend(piece.volumes);
        offsets.extend(piece.offsets.iter().map(|e| base + e));
        indices.extend(piece.indices);
        areas.extend(piece.areas);
    }
    Csr {
        volumes,
        offsets,
        indices,
        areas,
    }
}

/// Cells as arrays: volumes (NaN when unbounded); the neighbours of cell i
/// at `indices[offsets[i]..offsets[i + 1]]` (a piece's offsets are the
/// ends of its rows); facet areas in the same order, when kept.
struct Csr {
    volumes: Vec<f64>,
    offsets: Vec<i64>,
    indices: Vec<i64>,
    areas: Vec<f64>,
}

/// The rows of `points` (n x 2 or n x 3).
fn points_of(points: &PyReadonlyArray2<'_, f64>) -> PyResult<Points> {
    let view = points.as_array();
    match points.shape()[1] {
        2 => Ok(Points::Planar(
            view.rows().into_iter().map(|r| [r[0], r[1]]).collect(),
        )),
        3 => Ok(Points::Spatial(
            view.rows()
                .into_iter()
                .map(|r| [r[0], r[1], r[2]])
                .collect(),
        )),
        d => Err(value_error(format!(
            "points must be n x 2 or n x 3, got n x {d}"
        ))),
    }
}

/// The box of `sides` for points of `dim` coordinates: the sides, then a
/// tilted box's tilts (2D: two sides and xy; 3D: three and xy xz yz).
fn domain_of(dim: usize, sides: Option<Vec<f64>>) -> PyResult<Domain> {
    let Some(l) = sides else {
        return Ok(Domain::Free);
    };
    let tilts = dim * (dim - 1) / 2;
    if l.len() != dim && l.len() != dim + tilts {
        return Err(value_error(format!(
            "a box of {} sides for points of {dim} coordinates",
            l.len()
        )));
    }
    Ok(Domain::Periodic(PeriodicBox {
        sides: l[..dim].to_vec(),
        tilts: (l.len() > dim).then(|| l[dim..].to_vec()),
    }))
}

/// Voronoi cells of `points` (n x 3 or n x 2, C-contiguous float64), or
/// with `radii` Laguerre cells (n x 3): a dict of `volumes`, `offsets`,
/// `indices` and, with `areas`, `areas`.
#[pyfunction]
#[pyo3(signature = (points, sides=None, areas=false, threads=None, radii=None))]
fn cells<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    sides: Option<Vec<f64>>,
    areas: bool,
    threads: Option<usize>,
    radii: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let keep = if areas { Keep::Areas } else { Keep::Neighbours };
    let points = points_of(&points)?;
    let domain = domain_of(points.dim().count(), sides)?;
    if let Some(w) = outside_domain_warning("points", &points, &domain) {
        warn(py, w.to_string())?;
    }
    let periodic = domain.is_periodic();
    let request = CellsRequest::new(points, radii, domain, keep);
    let rows = detached(py, threads, move || {
        compute(request, &mut |_| {}).map(|c| csr(&*c, areas))
    })?
    .map_err(|e| cells_error(e, periodic))?;
    cells_dict(py, rows, areas)
}

/// The CSR arrays as the dict `cells` returns.
fn cells_dict(py: Python<'_>, rows: Csr, areas: bool) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("volumes", PyArray1::from_vec(py, rows.volumes))?;
    out.set_item("offsets", PyArray1::from_vec(py, rows.offsets))?;
    out.set_item("indices", PyArray1::from_vec(py, rows.indices))?;
    if areas {
        out.set_item("areas", PyArray1::from_vec(py, rows.areas))?;
    }
    Ok(out)
}

/// The options of `analyze` from its arguments, each default the CLI's.
#[allow(clippy::too_many_arguments)]
fn analyze_options(
    sides: Option<Vec<f64>>,
    cells: Option<&str>,
    contact_tol: Option<f64>,
    margin: Option<f64>,
    soft: bool,
    bootstrap: Option<u32>,
) -> PyResult<AnalyzeOptions> {
    let defaults = AnalyzeOptions::default();
    let cells = cells
        .map(|name| {
            name.parse::<CellKind>().map_err(|_| {
                value_error(format!(
                    "cells must be \"voronoi\" or \"laguerre\", got {name:?}"
                ))
            })
        })
        .transpose()?;
    let bootstrap = bootstrap.unwrap_or(USUAL_RESAMPLES);
    let options = AnalyzeOptions {
        contact_tol: contact_tol.unwrap_or(defaults.contact_tol),
        margin: margin.unwrap_or(defaults.margin),
        cells,
        soft,
        bootstrap: (bootstrap > 0).then_some(Bootstrap {
            resamples: bootstrap,
            seed: 1,
        }),
        ..defaults
    };
    options.validate().map_err(analyze_error)?;
    // Three sides, and a triclinic box's tilts after them.
    let (sides, tilts) = match sides.as_deref() {
        None => (None, None),
        Some([a, b, c]) => (Some([*a, *b, *c]), None),
        Some([a, b, c, x, y, z]) => (Some([*a, *b, *c]), Some([*x, *y, *z])),
        Some(l) => {
            return Err(value_error(format!(
                "a box of {} numbers: give three sides, then three tilts if tilted",
                l.len()
            )))
        }
    };
    if let Some(bad) = sides
        .iter()
        .flatten()
        .find(|x| !(x.is_finite() && **x > 0.0))
    {
        return Err(value_error(format!(
            "box sides must be finite and positive, got {bad}"
        )));
    }
    Ok(AnalyzeOptions {
        sides,
        tilts,
        ..options
    })
}

/// `vorocage analyze` on `points` (n x 3) of spheres of `diameters` (one
/// per point) on `cells` ("voronoi", "laguerre" or None for the CLI's
/// default): the JSON text of the CLI's `--out` without its `source`
/// (`summary` and `spheres`), the warnings raised as Python warnings.
/// Every option left None takes the CLI's default.
#[pyfunction]
#[pyo3(signature = (points, diameters, sides=None, cells=None, contact_tol=None, margin=None, soft=false, bootstrap=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn analyze(
    py: Python<'_>,
    points: PyReadonlyArray2<'_, f64>,
    diameters: Vec<f64>,
    sides: Option<Vec<f64>>,
    cells: Option<&str>,
    contact_tol: Option<f64>,
    margin: Option<f64>,
    soft: bool,
    bootstrap: Option<u32>,
    threads: Option<usize>,
) -> PyResult<String> {
    let Points::Spatial(positions) = points_of(&points)? else {
        return Err(value_error("analyze takes n x 3 points (spheres)"));
    };
    if diameters.len() != positions.len() {
        return Err(value_error(format!(
            "{} diameters for {} points",
            diameters.len(),
            positions.len()
        )));
    }
    let options = analyze_options(sides, cells, contact_tol, margin, soft, bootstrap)?;
    let sample = Sample {
        positions,
        diameters: Some(diameters),
        sides: None,
        format: "numpy",
        lines: None,
        frames: 1,
        partly_periodic: None,
        origin: [0.0; 3],
        tilts: None,
        scaled: None,
    };
    let (done, warnings) = detached(py, threads, move || {
        let mut warnings = Vec::new();
        let done = analyse_sample(
            std::path::Path::new("points"),
            "points",
            sample,
            &options,
            &mut |w| warnings.push(w.to_string()),
        );
        (done, warnings)
    })?;
    for w in warnings {
        warn(py, w)?;
    }
    let f = done.map_err(analyze_error)?;
    Ok(AnalysisDocument::frame(&f).to_value().to_string())
}

/// A warning pointing at the caller of the package's function (level 1 is
/// the package's own line that called this module).
fn warn(py: Python<'_>, message: String) -> PyResult<()> {
    PyErr::warn(
        py,
        &py.get_type::<PyUserWarning>(),
        &std::ffi::CString::new(message).unwrap_or_default(),
        2,
    )
}

fn method_of(name: &str) -> PyResult<Method> {
    name.parse::<Method>().map_err(|_| {
        value_error(format!(
            "method must be cage, park, droproll or mcm, got {name:?}"
        ))
    })
}

/// The ensemble configuration the CLI builds from the same arguments.
#[allow(clippy::too_many_arguments)]
fn config_of(
    method: &str,
    dim: usize,
    clusters: Option<u64>,
    seed: u64,
    shells: u32,
    protocol: Option<&str>,
    drops: Option<u32>,
    contact_tol: Option<f64>,
) -> PyResult<Config> {
    let method = method_of(method)?;
    let dim =
        Dim::try_from(dim).map_err(|_| value_error(format!("dim must be 2 or 3, got {dim}")))?;
    if shells == 0 || clusters == Some(0) {
        return Err(value_error("shells and clusters must be at least 1"));
    }
    let protocol = protocol
        .map(|name| {
            name.parse::<Protocol>()
                .map_err(|_| value_error(format!("unknown mcm protocol {name:?}")))
        })
        .transpose()?;
    let options = MethodOptions {
        drops,
        contact_tol,
        protocol,
        ..MethodOptions::default()
    };
    Config {
        seed,
        ..ensembles::default_config(method, dim, shells, clusters)
    }
    .with_options(&options)
    .map_err(|e| value_error(e.to_string()))
}

/// Clusters grown between two looks at Ctrl-C.
const BATCH: usize = 64;

/// An ensemble, as `vorocage ensemble` computes it (no log): the JSON text
/// of its result. Ctrl-C is honoured between batches of clusters.
#[pyfunction]
#[pyo3(signature = (method, dim=3, clusters=None, seed=None, shells=None, threads=None, bootstrap=None, protocol=None, drops=None, contact_tol=None))]
#[allow(clippy::too_many_arguments)]
fn ensemble(
    py: Python<'_>,
    method: &str,
    dim: usize,
    clusters: Option<u64>,
    seed: Option<u64>,
    shells: Option<u32>,
    threads: Option<usize>,
    bootstrap: Option<u32>,
    protocol: Option<&str>,
    drops: Option<u32>,
    contact_tol: Option<f64>,
) -> PyResult<String> {
    let config = config_of(
        method,
        dim,
        clusters,
        seed.unwrap_or(DEFAULT_SEED),
        shells.unwrap_or(DEFAULT_SHELLS),
        protocol,
        drops,
        contact_tol,
    )?;
    let indices: Vec<u64> = config.indices().collect();
    let mut records = Vec::with_capacity(indices.len());
    for batch in indices.chunks(BATCH) {
        let grown = detached(py, threads, || {
            batch
                .par_iter()
                .map(|&j| ensembles::cluster_record(&config, j))
                .collect::<Result<Vec<_>, _>>()
        })?;
        records.extend(grown.map_err(|e| value_error(e.to_string()))?);
        if py.check_signals().is_err() {
            return Err(PyKeyboardInterrupt::new_err("interrupted between clusters"));
        }
    }
    let bootstrap = bootstrap.unwrap_or(USUAL_RESAMPLES);
    let result = ensembles::result(&config, &records, bootstrap);
    Ok(serde_json::to_string(&result).expect("results serialise"))
}

/// Cluster `index` of an ensemble: its centres (n x dim) and each sphere's
/// shell (-1: beyond the grown shells).
#[pyfunction]
#[pyo3(signature = (method, seed=None, index=0, dim=3, shells=None))]
fn cluster<'py>(
    py: Python<'py>,
    method: &str,
    seed: Option<u64>,
    index: u64,
    dim: usize,
    shells: Option<u32>,
) -> PyResult<Bound<'py, PyDict>> {
    let (seed, shells) = (
        seed.unwrap_or(DEFAULT_SEED),
        shells.unwrap_or(DEFAULT_SHELLS),
    );
    let config = config_of(method, dim, None, seed, shells, None, None, None)?;
    let (centres, shell) = detached(py, Some(1), || {
        let c = ensembles::grow_cluster(&config, index);
        let s = contact_shells(&c.centres, ensembles::contact_tol(&config));
        (c.centres, s)
    })?;
    let rows: Vec<Vec<f64>> = centres.iter().map(|p| p[..dim].to_vec()).collect();
    let out = PyDict::new(py);
    out.set_item(
        "centres",
        PyArray2::from_vec2(py, &rows).map_err(|e| value_error(e.to_string()))?,
    )?;
    let shell: Vec<i64> = shell
        .iter()
        .map(|&s| if s == u32::MAX { -1 } else { s as i64 })
        .collect();
    out.set_item("shells", PyArray1::from_vec(py, shell))?;
    Ok(out)
}

/// A modified-MCM packing of `n` spheres, as `vorocage packing` makes it,
/// of equal sizes or as `bidisperse` (ratio, fraction), `lognormal`
/// (sigma) or `diameters` (one per sphere) say: the JSON text of its
/// `packing` object.
#[pyfunction]
#[pyo3(signature = (n=None, seed=None, threads=None, bidisperse=None, lognormal=None, diameters=None))]
fn packing(
    py: Python<'_>,
    n: Option<usize>,
    seed: Option<u64>,
    threads: Option<usize>,
    bidisperse: Option<(f64, f64)>,
    lognormal: Option<f64>,
    diameters: Option<Vec<f64>>,
) -> PyResult<String> {
    let n = n.unwrap_or(DEFAULT_SPHERES);
    if n < MIN_SPHERES {
        return Err(value_error(format!(
            "n must be at least {MIN_SPHERES}, got {n}"
        )));
    }
    let sizes = match (bidisperse, lognormal, diameters) {
        (None, None, None) => Sizes::Equal,
        (Some((ratio, fraction)), None, None) => Sizes::Bidisperse { ratio, fraction },
        (None, Some(sigma), None) => Sizes::Lognormal { sigma },
        (None, None, Some(diameters)) => Sizes::Given { diameters },
        _ => {
            return Err(value_error(
                "give at most one of bidisperse=, lognormal= and diameters=",
            ))
        }
    };
    let params = PackingParams {
        sizes,
        ..PackingParams::new(n, seed.unwrap_or(DEFAULT_SEED))
    };
    let p = detached(py, threads, || pack(&params, &|_, _| {}))?
        .map_err(|e| value_error(e.to_string()))?;
    Ok(serde_json::to_string(&p).expect("packings serialise"))
}

/// The built-in self-checks of `vorocage verify`: (name, passed, figure).
#[pyfunction]
fn verify(py: Python<'_>) -> PyResult<Vec<(String, bool, String)>> {
    let checks = detached(py, None, vorocage::check::verify::run_builtin)?;
    Ok(checks
        .into_iter()
        .map(|c| (c.name, c.passed, c.figure))
        .collect())
}

#[pymodule]
fn _vorocage(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(cells, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(cluster, m)?)?;
    m.add_function(wrap_pyfunction!(packing, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    Ok(())
}
