//! The work of `vorocage analyze` on one frame of a packing file, as a
//! library function: the report analyses its reference packings with it,
//! exactly as the command does.

use crate::analysis::packing::{
    analyse_spheres, bounds, inside_margin, pool_frames, CellKind, FramesPooled, PackingSummary,
    PerSphere, Spheres,
};
use crate::analysis::stats::Bootstrap;
use crate::cluster::mcm::MCM_CONTACT_TOL;
use crate::geom::neighbours::Boundary;
use crate::geom::triclinic::Triclinic;
use crate::io::sample::{sphere_sizes, DiameterError, FrameSelection, Frames, Sample, SampleError};
use crate::voronoi::{Domain, Points, VoronoiError};
use std::path::Path;

/// The schema of the analysis document (`vorocage analyze --out`).
pub const SCHEMA: &str = "vorocage-analysis/1";

/// The gap, in diameters, below which two spheres of a packing touch: the
/// packing's and MCM clusters' tolerance.
pub const CONTACT_TOL: f64 = MCM_CONTACT_TOL;

/// The margin of a finite sample, in diameters: the spheres within two
/// diameters of its edge see the edge in their cells and neighbours.
pub const MARGIN: f64 = 2.0;

/// How a packing is analysed (the options of `vorocage analyze`).
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyzeOptions {
    /// The periodic box, overriding the file's, and its tilts xy xz yz.
    pub sides: Option<[f64; 3]>,
    pub tilts: Option<[f64; 3]>,
    pub contact_tol: f64,
    /// The diameter, overriding the file's (all spheres of that size).
    pub diameter: Option<f64>,
    /// The cells of local phi and neighbours; None: Laguerre cells when
    /// sizes differ, Voronoi cells otherwise (the same cells then).
    pub cells: Option<CellKind>,
    pub margin: f64,
    /// Ignore the file's box.
    pub finite: bool,
    /// Soft spheres: overlaps expected, phi above 1 accepted.
    pub soft: bool,
    pub bootstrap: Option<Bootstrap>,
}

impl Default for AnalyzeOptions {
    /// The defaults of `vorocage analyze`: contacts within 1e-4 of a
    /// diameter (the packing's and MCM clusters' tolerance), a margin of
    /// two diameters for finite samples, the usual bootstrap with seed 1.
    fn default() -> AnalyzeOptions {
        AnalyzeOptions {
            sides: None,
            tilts: None,
            contact_tol: CONTACT_TOL,
            diameter: None,
            cells: None,
            margin: MARGIN,
            finite: false,
            soft: false,
            bootstrap: Some(Bootstrap::usual(1)),
        }
    }
}

impl std::str::FromStr for CellKind {
    type Err = crate::UnknownName;

    /// `voronoi` or `laguerre`.
    fn from_str(s: &str) -> Result<CellKind, crate::UnknownName> {
        match s {
            "voronoi" => Ok(CellKind::Voronoi),
            "laguerre" => Ok(CellKind::Laguerre),
            _ => Err(crate::UnknownName(s.into())),
        }
    }
}

impl AnalyzeOptions {
    /// Refuses a contact tolerance outside (0, 1) and a negative or
    /// infinite margin (NaN included).
    pub fn validate(&self) -> Result<(), AnalyzeError> {
        if !(self.contact_tol > 0.0 && self.contact_tol < 1.0) {
            return Err(AnalyzeError::ContactTol(self.contact_tol));
        }
        if !(self.margin >= 0.0 && self.margin.is_finite()) {
            return Err(AnalyzeError::Margin(self.margin));
        }
        Ok(())
    }
}

/// One frame analysed: its summary and spheres, the unit of length (the
/// diameter, or the mean diameter of unequal spheres) and the box.
pub struct AnalysedFrame {
    pub summary: PackingSummary,
    pub spheres: PerSphere,
    /// The spheres' positions in the file's coordinates.
    pub file_positions: Vec<[f64; 3]>,
    pub diameter: f64,
    pub sides: Option<[f64; 3]>,
    /// A triclinic box's tilts xy, xz, yz.
    pub tilts: Option<[f64; 3]>,
    pub format: &'static str,
}

/// Why a frame could not be analysed; `name` names the input. The
/// messages name no option: the caller says how to give one (the CLI's
/// flags, Python's arguments; [`AnalyzeError::remedy`] names the option).
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    #[error("the contact tolerance must be in (0, 1), got {0}")]
    ContactTol(f64),
    #[error("the margin must be finite and not negative, got {0}")]
    Margin(f64),
    #[error(transparent)]
    Read(#[from] SampleError),
    #[error("{name}: the frame selection selects none of its {count} frames")]
    NoFrames { name: String, count: usize },
    #[error("{name}: {source}")]
    Diameter { name: String, source: DiameterError },
    #[error("{name}: {boundary}: boxes periodic in some axes only are not supported; give a box to treat the sample as periodic in all three, or analyse it as a finite sample")]
    PartlyPeriodic { name: String, boundary: String },
    #[error("the box sides must be positive, got {0:?}")]
    BadBox([f64; 3]),
    #[error("the box tilts must be finite, got {0:?}")]
    BadTilts([f64; 3]),
    #[error("{name}: no sphere is {margin} diameters or more from the sample's edge (its centres span {:.3} x {:.3} x {:.3} diameters); give a smaller margin", span[0], span[1], span[2])]
    NoSphereInside {
        name: String,
        margin: f64,
        span: [f64; 3],
    },
    /// The cells failed; `explanation` says where in the input's terms
    /// (lines and their text).
    #[error("{name}: {explanation}")]
    Cells { name: String, explanation: String },
    #[error("{name}: volume fraction {phi:.4} > 1: spheres of diameter {diameter} overlap so much that they fill more than the space ({pairs} pairs overlap, the deepest by {deepest:.3} diameters); is the diameter right? Say the spheres are soft to analyse them anyway")]
    Overfull {
        name: String,
        phi: f64,
        diameter: f64,
        pairs: u64,
        deepest: f64,
    },
}

/// The option of `analyze` that would get past an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Remedy {
    Diameter,
    BoxOrFinite,
    Margin,
    Soft,
}

impl AnalyzeError {
    /// The option that gets past this error, if one does.
    pub fn remedy(&self) -> Option<Remedy> {
        match self {
            AnalyzeError::Diameter { .. } => Some(Remedy::Diameter),
            AnalyzeError::PartlyPeriodic { .. } => Some(Remedy::BoxOrFinite),
            AnalyzeError::NoSphereInside { .. } => Some(Remedy::Margin),
            AnalyzeError::Overfull { .. } => Some(Remedy::Soft),
            AnalyzeError::BadBox(_)
            | AnalyzeError::BadTilts(_)
            | AnalyzeError::Cells { .. }
            | AnalyzeError::ContactTol(_)
            | AnalyzeError::Margin(_)
            | AnalyzeError::Read(_)
            | AnalyzeError::NoFrames { .. } => None,
        }
    }
}

/// What is doubtful in an input but not wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Warning {
    /// Points more than a box side outside the periodic box: they are
    /// wrapped into it, which is rarely what a user meant.
    #[error("{name}: {outside} of {total} points lie more than a box side outside the box {sides:?}; they are wrapped into it (is the box right?)")]
    OutsideBox {
        name: String,
        outside: usize,
        total: usize,
        sides: [f64; 3],
    },
    /// A packing-generation file's diameters scaled to the final density
    /// of the `packing.nfo` beside it (not doubtful: said so that the user
    /// knows which diameters were used).
    #[error("{name}: diameters scaled by {factor:.6} to the volume fraction {phi:.6} (1 - Final Porosity) of packing.nfo beside it: packing-generation stores the diameters it started from")]
    ScaledByInfo { name: String, factor: f64, phi: f64 },
    /// Not one contact at the tolerance: the diameters are likely wrong.
    #[error("{name}: no two spheres are within {tolerance:e} diameters of touching, so every sphere is a rattler; are the diameters right (a file's own, or the one given)? Or give a larger contact tolerance")]
    NoContacts { name: String, tolerance: f64 },
    /// Hard spheres that overlap beyond the contact tolerance.
    #[error("{name}: {pairs} pairs overlap, the deepest by {deepest:.3e} diameters (mean {mean:.3e}), beyond the contact tolerance {tolerance:e}; hard spheres should not overlap: they are counted as contacts (say the spheres are soft if they are)")]
    Overlaps {
        name: String,
        pairs: u64,
        deepest: f64,
        mean: f64,
        tolerance: f64,
    },
    /// A file of several frames of which only the first is analysed.
    #[error("{name} holds {frames} frames; only the first is analysed")]
    FirstFrameOnly { name: String, frames: usize },
}

/// [`outside_box_warning`] for the points and domain of a cells request:
/// 3D points in an untilted periodic box (a tilted box's images are its
/// lattice's, so "a side outside" does not apply).
pub fn outside_domain_warning(name: &str, points: &Points, domain: &Domain) -> Option<Warning> {
    match (points, domain.spatial_sides(), domain.tilts()) {
        (Points::Spatial(p), Some(sides), None) => outside_box_warning(name, p, sides),
        _ => None,
    }
}

/// The warning for points more than a box side outside the box, if any.
pub fn outside_box_warning(name: &str, points: &[[f64; 3]], sides: [f64; 3]) -> Option<Warning> {
    let outside = points
        .iter()
        .filter(|p| (0..3).any(|k| p[k] < -sides[k] || p[k] >= 2.0 * sides[k]))
        .count();
    (outside > 0).then(|| Warning::OutsideBox {
        name: name.into(),
        outside,
        total: points.len(),
        sides,
    })
}

/// Analyses `sample`, a frame of the file at `path`, as `vorocage analyze`
/// does; `name` names it in messages, `warn` hears what is doubtful but
/// not wrong.
pub fn analyse_sample(
    path: &Path,
    name: &str,
    sample: Sample,
    args: &AnalyzeOptions,
    warn: &mut dyn FnMut(Warning),
) -> Result<AnalysedFrame, AnalyzeError> {
    let (contact_tol, margin) = (args.contact_tol, args.margin);
    if let (Some(s), None) = (sample.scaled, args.diameter) {
        warn(Warning::ScaledByInfo {
            name: name.into(),
            factor: s.factor,
            phi: s.phi,
        });
    }
    let sizes = sphere_sizes(&sample, args.diameter).map_err(|source| AnalyzeError::Diameter {
        name: name.into(),
        source,
    })?;
    let d = sizes.unit;
    let (sides, tilts) = frame_box(&sample, args, name, warn)?;
    let scaled: Vec<[f64; 3]> = sample.positions.iter().map(|p| p.map(|x| x / d)).collect();
    let boundary = match (sides, tilts) {
        (None, _) => Boundary::Open,
        (Some(l), None) => Boundary::Box(l.map(|x| x / d)),
        (Some(l), Some(t)) => Boundary::Tilted(Triclinic {
            sides: l.map(|x| x / d),
            tilts: t.map(|x| x / d),
        }),
    };
    if sides.is_none() && inside_margin(&scaled, margin).is_empty() {
        let [lo, hi] = bounds(&scaled);
        return Err(AnalyzeError::NoSphereInside {
            name: name.into(),
            margin,
            span: [0, 1, 2].map(|k| hi[k] - lo[k]),
        });
    }
    let explained = |e: VoronoiError| {
        let place = |i: usize| sample.describe(path, i);
        let scaled = match (d == 1.0, sizes.relative.is_empty()) {
            (true, _) => String::new(),
            (false, true) => format!(" (coordinates divided by the diameter {d})"),
            (false, false) => format!(" (coordinates divided by the mean diameter {d})"),
        };
        AnalyzeError::Cells {
            name: name.into(),
            explanation: format!("{}{scaled}", e.explain(sides.is_some(), &place)),
        }
    };
    let spheres = Spheres {
        positions: &scaled,
        sizes: &sizes.relative,
        cells: args.cells.unwrap_or(if sizes.relative.is_empty() {
            CellKind::Voronoi
        } else {
            CellKind::Laguerre
        }),
    };
    let (summary, spheres) =
        analyse_spheres(&spheres, &boundary, contact_tol, margin, args.bootstrap)
            .map_err(explained)?;
    judge(&summary, args, name, d, warn)?;
    let file_positions = sample
        .positions
        .iter()
        .map(|p| [0, 1, 2].map(|k| p[k] + sample.origin[k]))
        .collect();
    Ok(AnalysedFrame {
        summary,
        spheres,
        file_positions,
        diameter: d,
        sides,
        tilts,
        format: sample.format,
    })
}

/// A frame's box sides and tilts, each when there is one.
type BoxAndTilts = (Option<[f64; 3]>, Option<[f64; 3]>);

/// The box and tilts `sample` is analysed in: the given ones, the file's, or
/// none (a finite sample); checked, and points far outside it warned of.
fn frame_box(
    sample: &Sample,
    args: &AnalyzeOptions,
    name: &str,
    warn: &mut dyn FnMut(Warning),
) -> Result<BoxAndTilts, AnalyzeError> {
    // The file's tilts go with the file's box, given ones with a given box.
    let (sides, tilts) = match (args.sides, args.finite) {
        (Some(given), _) => (Some(given), args.tilts),
        (None, true) => (None, None),
        (None, false) => {
            if let Some(boundary) = &sample.partly_periodic {
                return Err(AnalyzeError::PartlyPeriodic {
                    name: name.into(),
                    boundary: boundary.clone(),
                });
            }
            (sample.sides, sample.tilts)
        }
    };
    let tilts = tilts.filter(|t| *t != [0.0; 3]);
    if let Some(l) = sides {
        if l.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(AnalyzeError::BadBox(l));
        }
        if let Some(t) = tilts.filter(|t| t.iter().any(|x| !x.is_finite())) {
            return Err(AnalyzeError::BadTilts(t));
        }
        if tilts.is_none() {
            if let Some(w) = outside_box_warning(name, &sample.positions, l) {
                warn(w);
            }
        }
    }
    Ok((sides, tilts))
}

/// What the summary says of the input: refused when fuller than space
/// (unless soft), warned of for overlaps beyond the tolerance and for no
/// contact at all.
fn judge(
    summary: &PackingSummary,
    args: &AnalyzeOptions,
    name: &str,
    d: f64,
    warn: &mut dyn FnMut(Warning),
) -> Result<(), AnalyzeError> {
    let contact_tol = args.contact_tol;
    let o = summary.overlaps;
    let phi = summary
        .phi_global
        .or(summary.all.phi_ratio.map(|e| e.mean))
        .unwrap_or(0.0);
    if !args.soft && phi > 1.0 {
        return Err(AnalyzeError::Overfull {
            name: name.into(),
            phi,
            diameter: d,
            pairs: o.pairs,
            deepest: o.largest,
        });
    }
    if !args.soft && o.largest > contact_tol {
        warn(Warning::Overlaps {
            name: name.into(),
            pairs: o.pairs,
            deepest: o.largest,
            mean: o.mean,
            tolerance: contact_tol,
        });
    }
    if summary.contact_counts.first() == Some(&summary.analysed) && summary.analysed > 1 {
        warn(Warning::NoContacts {
            name: name.into(),
            tolerance: contact_tol,
        });
    }
    Ok(())
}

/// The frames of a file analysed: their indices, each frame's analysis,
/// and the frames pooled (when frames were selected; the first frame
/// alone otherwise).
pub struct Analysis {
    pub frames: Vec<usize>,
    pub done: Vec<AnalysedFrame>,
    pub pooled: Option<FramesPooled>,
}

/// The frames `selection` picks of the file at `path` (None: the first,
/// with a warning when there are more), each analysed as
/// [`analyse_sample`] does and then pooled; `progress(done, of)` hears
/// how many frames are done, before the first and after each.
pub fn analyse_frames(
    path: &Path,
    selection: Option<FrameSelection>,
    options: &AnalyzeOptions,
    warn: &mut dyn FnMut(Warning),
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Analysis, AnalyzeError> {
    options.validate()?;
    let name = path.display().to_string();
    let file = Frames::open(path)?;
    let frames = match selection {
        Some(selection) => selection.indices(file.count()),
        None => {
            if file.count() > 1 {
                warn(Warning::FirstFrameOnly {
                    name: name.clone(),
                    frames: file.count(),
                });
            }
            vec![0]
        }
    };
    if frames.is_empty() {
        return Err(AnalyzeError::NoFrames {
            name,
            count: file.count(),
        });
    }
    progress(0, frames.len());
    let mut done = Vec::with_capacity(frames.len());
    for &k in &frames {
        let at = match selection {
            Some(_) => format!("{name}, frame {k}"),
            None => name.clone(),
        };
        done.push(analyse_sample(path, &at, file.frame(k)?, options, warn)?);
        progress(done.len(), frames.len());
    }
    let pooled = selection.map(|_| {
        let summaries: Vec<PackingSummary> = done.iter().map(|f| f.summary.clone()).collect();
        pool_frames(&summaries, options.bootstrap)
    });
    Ok(Analysis {
        frames,
        done,
        pooled,
    })
}
