//! The analysis of a whole packing, periodic or finite, with the field names
//! of the cluster ensembles so one report reads both: local phi of every
//! sphere from its Voronoi cell, contact numbers against the tolerance,
//! Voronoi neighbours, g(r), Q4 and Q6 (classic and facet-weighted), and the
//! fraction of fcc- or hcp-like spheres. Diameters are 1, or sizes
//! relative to the unit of length (the mean diameter) for spheres of
//! unequal sizes: then local phi_i = v_i / V_i over Laguerre cells (or
//! Voronoi cells when asked), contacts by the gap relative to the pair's
//! contact distance ([`super::contacts`]), g(r) of the mixture with the
//! partial g_ab of a binary one, and Q4, Q6 over the cells' neighbours.
//!
//! A finite sample (an experiment's) leaves out of the statistics every
//! sphere closer than a margin to the box that bounds the centres: their
//! cells are cut by the sample's edge.

use super::balls::ball_verdicts;
use super::bond_order::{order_pair, REFERENCES};
use super::cluster::{curve_tolerances, particle_volume};
use super::contacts::{gaps, network};
use super::jamming::{diagnose, Diagnosis, JammingRatios, JammingSums};
use super::kgamma::{reduced_histogram, smallest_cell, KGammaSums};
use super::minkowski::{beta_bin, beta_histogram, planes3, tensors3, CellShape};
use super::rdf::{self, RadialDistribution};
use super::rigidity::CollectiveCounts;
use super::stats::{
    estimates_with, integer_histogram, inverse, Bootstrap, Estimate, Histogram, Ratio,
};
use super::summary::{CurvePoint, ShellSummary};
use crate::analysis::images;
use crate::analysis::tuning::{
    BETA_BINS, CRYSTAL_DISTANCE, CURVE_WIDEST, PHI_BINS, RDF_BIN, RDF_REACH,
};
use crate::delaunay::Delaunay3;
use crate::geom::neighbours::{Boundary, Grid};
use crate::geom::predicates::Arithmetic;
use crate::geom::vector::{norm2, Vec3};
use crate::geom::Dim;
use crate::voronoi::{
    periodic_cells_with, periodic_laguerre_cells, triclinic_cells, triclinic_laguerre_cells, Cell,
    Voronoi3, VoronoiError,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crystallinity {
    pub distance: f64,
    pub fcc: f64,
    pub hcp: f64,
}

/// The overlapping pairs of a packing (gap below zero), in diameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Overlaps {
    pub pairs: u64,
    /// The deepest overlap and the mean over the overlapping pairs (0
    /// when none overlaps).
    pub largest: f64,
    pub mean: f64,
}

impl Overlaps {
    /// Over every pair of `gaps` (each row holds both ends' pairs).
    fn of(gaps: &[Vec<(u32, f64)>]) -> Overlaps {
        let (mut pairs, mut sum, mut largest) = (0u64, 0.0, 0.0f64);
        for (i, row) in gaps.iter().enumerate() {
            for &(j, g) in row {
                if (j as usize) > i && g < 0.0 {
                    pairs += 1;
                    sum += -g;
                    largest = largest.max(-g);
                }
            }
        }
        Overlaps {
            pairs,
            largest,
            mean: if pairs > 0 { sum / pairs as f64 } else { 0.0 },
        }
    }
}

/// Which cells give each sphere's volume.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CellKind {
    #[default]
    Voronoi,
    /// Power cells of the spheres (radical planes): the same as Voronoi
    /// cells for equal spheres.
    Laguerre,
}

/// The sizes of spheres of unequal diameters, relative to the unit of
/// length (the mean diameter).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeSummary {
    /// Distinct sizes, up to [`MAX_KINDS`] (more: continuous).
    pub distinct: u64,
    pub smallest: f64,
    pub largest: f64,
    /// Standard deviation of the diameters over their mean.
    pub polydispersity: f64,
}

/// Sizes with at most this many distinct values get partial g_ab(r) (2)
/// and are counted as kinds.
pub const MAX_KINDS: usize = 2;

impl SizeSummary {
    /// The summary of `sizes`, whose distinct values are `kinds`.
    fn of(sizes: &[f64], kinds: &Option<Vec<f64>>) -> SizeSummary {
        let n = sizes.len() as f64;
        let mean = sizes.iter().sum::<f64>() / n;
        let variance = sizes.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n;
        SizeSummary {
            distinct: kinds
                .as_ref()
                .map_or(MAX_KINDS as u64 + 1, |k| k.len() as u64),
            smallest: sizes.iter().copied().fold(f64::INFINITY, f64::min),
            largest: sizes.iter().copied().fold(0.0, f64::max),
            polydispersity: variance.sqrt() / mean,
        }
    }
}

/// The distinct sizes, ascending, when there are at most [`MAX_KINDS`].
fn kinds(sizes: &[f64]) -> Option<Vec<f64>> {
    let mut out: Vec<f64> = Vec::new();
    for &s in sizes {
        if !out.contains(&s) {
            if out.len() == MAX_KINDS {
                return None;
            }
            out.push(s);
        }
    }
    out.sort_by(f64::total_cmp);
    Some(out)
}

/// g_ab(r) of a binary mixture: neighbours of kind b around analysed
/// spheres of kind a, over the density of b.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartialRdf {
    /// The sizes of a and b (relative to the unit of length).
    pub a: f64,
    pub b: f64,
    pub rdf: RadialDistribution,
}

/// The spheres of one size of a binary mixture: their means (errors over
/// spheres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Species {
    /// The size, relative to the unit of length.
    pub size: f64,
    pub analysed: u64,
    pub contacts: Option<Estimate>,
    pub phi_mean: Option<Estimate>,
    pub rattler_fraction: Option<Estimate>,
    pub neighbours: Option<Estimate>,
}

impl Species {
    /// The analysed spheres of `size` in `each`.
    fn of(size: f64, analysed: &[usize], each: &PerSphere) -> Species {
        let [mut contacts, mut phi, mut rattlers, mut neighbours]: [Ratio; 4] = Default::default();
        let mut count = 0;
        for &i in analysed.iter().filter(|&&i| each.size[i] == size) {
            count += 1;
            contacts.add(each.contacts[i] as f64, 1.0);
            rattlers.add(each.rattler[i] as u8 as f64, 1.0);
            if let (Some(p), Some(k)) = (each.phi_local[i], each.voronoi_neighbours[i]) {
                phi.add(p, 1.0);
                neighbours.add(k as f64, 1.0);
            }
        }
        Species {
            size,
            analysed: count,
            contacts: contacts.estimate(),
            phi_mean: phi.estimate(),
            rattler_fraction: rattlers.estimate(),
            neighbours: neighbours.estimate(),
        }
    }
}

/// The result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackingSummary {
    /// The cells of local phi and of the neighbours (Q4, Q6).
    #[serde(default)]
    pub cells: CellKind,
    /// Unequal spheres: their sizes (None: all of diameter 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sizes: Option<SizeSummary>,
    pub spheres: u64,
    /// Spheres in the statistics (finite samples: away from the edge).
    pub analysed: u64,
    pub excluded: u64,
    pub margin: Option<f64>,
    pub contact_tol: f64,
    /// Over all pairs of the sample; overlaps count as contacts.
    #[serde(default)]
    pub overlaps: Overlaps,
    /// Periodic: spheres x v / box volume; equals phi_ratio of `all`.
    pub phi_global: Option<f64>,
    /// The analysed spheres, as one "shell" (errors over spheres).
    pub all: ShellSummary,
    /// counts[k]: analysed spheres with k contacts at `contact_tol`.
    #[serde(default)]
    pub contact_counts: Vec<u64>,
    pub voronoi_neighbours: Option<Estimate>,
    pub phi: Histogram,
    pub rdf: RadialDistribution,
    /// A binary mixture: g_aa, g_ab, g_bb (a the smaller).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub partial_rdf: Vec<PartialRdf>,
    /// A binary mixture: each size's own means, the smaller first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub species: Vec<Species>,
    /// Laguerre cells: analysed spheres whose power cell is empty (a sphere
    /// overlapped by larger ones), left out of the cell statistics.
    #[serde(default)]
    pub hidden: u64,
    pub contact_curve: Vec<CurvePoint>,
    /// (Q4, Q6, weighted Q4, weighted Q6) of every analysed sphere.
    pub order: Vec<[f64; 4]>,
    pub crystalline: Crystallinity,
    /// Maxwell's count at `contact_tol`: contacts among the free
    /// non-rattlers (a finite sample's edge held) and their degrees of
    /// freedom; fewer contacts than freedoms is hypostatic.
    pub constraints: u64,
    pub freedoms: u64,
    /// Collective jamming of balls cut from the sample at `contact_tol`
    /// ([`super::balls`]): the verdicts.
    #[serde(default)]
    pub balls: CollectiveCounts,
    /// The bootstrap of the intervals (over spheres), if any.
    #[serde(default)]
    pub bootstrap: Option<Bootstrap>,
    /// Equal spheres: the reduced cell volumes (V - V_min) / (<V> - V_min)
    /// of the analysed bounded cells, binned; the law fitted to them is
    /// `all.k_gamma` ([`super::kgamma`]).
    #[serde(default)]
    pub reduced_volumes: Option<Histogram>,
}

/// The jamming diagnostics of a periodic packing (diameter 1, or `sizes`)
/// at gaps up to `tol`, and the verdicts on its balls ([`ball_verdicts`],
/// around any of its spheres).
pub fn jamming_of_packing(
    positions: &[Vec3],
    sizes: &[f64],
    sides: [f64; 3],
    tol: f64,
) -> (Diagnosis, CollectiveCounts) {
    let boundary = Boundary::Box(sides);
    let contacts = network(&gaps(positions, sizes, &boundary, tol), tol);
    let bond = |i: usize, j: usize| boundary.min_image(&positions[i], &positions[j]);
    let n = positions.len();
    let d = diagnose(Dim::Three, &contacts, bond, &vec![false; n], true);
    let all: Vec<usize> = (0..n).collect();
    let balls = ball_verdicts(&contacts, positions, &boundary, &all, &d.rattler);
    (d, balls)
}

/// The box that bounds the centres of a finite sample: its lowest and
/// highest corners.
pub fn bounds(positions: &[Vec3]) -> [Vec3; 2] {
    let lo = [0, 1, 2].map(|k| positions.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
    let hi = [0, 1, 2].map(|k| {
        positions
            .iter()
            .map(|p| p[k])
            .fold(f64::NEG_INFINITY, f64::max)
    });
    [lo, hi]
}

/// The spheres of a finite sample at least `margin` from the edge of the
/// box that bounds the centres: those in its statistics.
pub fn inside_margin(positions: &[Vec3], margin: f64) -> Vec<usize> {
    let [lo, hi] = bounds(positions);
    (0..positions.len())
        .filter(|&i| {
            (0..3).all(|k| positions[i][k] >= lo[k] + margin && positions[i][k] <= hi[k] - margin)
        })
        .collect()
}

/// Every sphere's own values, in input order (diameter 1): what the
/// summary averages. Cell values are None for spheres whose cell was not
/// computed (a finite sample's edge) or is unbounded.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerSphere {
    /// Left out of the statistics (within the margin of a finite sample's
    /// edge).
    pub excluded: Vec<bool>,
    /// The diameter relative to the unit of length (1 for equal spheres).
    pub size: Vec<f64>,
    pub volume: Vec<Option<f64>>,
    pub phi_local: Vec<Option<f64>>,
    /// Contacts at the contact tolerance (overlaps included).
    pub contacts: Vec<u32>,
    pub voronoi_neighbours: Vec<Option<u32>>,
    pub q4: Vec<Option<f64>>,
    pub q6: Vec<Option<f64>>,
    pub q4_weighted: Vec<Option<f64>>,
    pub q6_weighted: Vec<Option<f64>>,
    /// The jamming diagnostics at the contact tolerance.
    pub rattler: Vec<bool>,
    pub locally_jammed: Vec<bool>,
    /// The anisotropy beta of the cell's Minkowski tensors W1^{0,2} and
    /// W0^{2,0}, and their eigenvalues, ascending ([`super::minkowski`]).
    #[serde(default)]
    pub beta_surface: Vec<Option<f64>>,
    #[serde(default)]
    pub beta_volume: Vec<Option<f64>>,
    #[serde(default)]
    pub surface_eigenvalues: Vec<Option<[f64; 3]>>,
    #[serde(default)]
    pub volume_eigenvalues: Vec<Option<[f64; 3]>>,
}

impl PerSphere {
    fn new(n: usize, excluded: Vec<bool>, sizes: &[f64]) -> PerSphere {
        PerSphere {
            excluded,
            size: if sizes.is_empty() {
                vec![1.0; n]
            } else {
                sizes.to_vec()
            },
            volume: vec![None; n],
            phi_local: vec![None; n],
            contacts: vec![0; n],
            voronoi_neighbours: vec![None; n],
            q4: vec![None; n],
            q6: vec![None; n],
            q4_weighted: vec![None; n],
            q6_weighted: vec![None; n],
            rattler: vec![false; n],
            locally_jammed: vec![false; n],
            beta_surface: vec![None; n],
            beta_volume: vec![None; n],
            surface_eigenvalues: vec![None; n],
            volume_eigenvalues: vec![None; n],
        }
    }
}

/// Analyses `positions` (diameter 1) in the periodic box `sides`, or as a
/// finite sample with `margin` when `sides` is None.
pub fn analyse(
    positions: &[Vec3],
    sides: Option<[f64; 3]>,
    contact_tol: f64,
    margin: f64,
    bootstrap: Option<Bootstrap>,
) -> Result<PackingSummary, VoronoiError> {
    let spheres = Spheres {
        positions,
        sizes: &[],
        cells: CellKind::Voronoi,
    };
    Ok(analyse_spheres(
        &spheres,
        &Boundary::from(sides),
        contact_tol,
        margin,
        bootstrap,
    )?
    .0)
}

/// What is analysed: centres, sizes (empty: all of diameter 1) and the
/// cells that give their volumes.
#[derive(Clone, Copy, Debug)]
pub struct Spheres<'a> {
    pub positions: &'a [Vec3],
    pub sizes: &'a [f64],
    pub cells: CellKind,
}

/// The cells of the analysed spheres, in `analysed` order, and which are
/// analysed.
fn cells_of(
    s: &Spheres,
    boundary: &Boundary,
    margin: f64,
) -> Result<(Vec<Cell>, Vec<usize>), VoronoiError> {
    let positions = s.positions;
    let n = positions.len();
    let radii: Vec<f64> = match s.sizes {
        [] => vec![0.5; n],
        sizes => sizes.iter().map(|x| 0.5 * x).collect(),
    };
    let all = (0..n).collect();
    Ok(match (boundary, s.cells) {
        (&Boundary::Box(l), CellKind::Voronoi) => {
            let c = periodic_cells_with(positions, l, Arithmetic::Exact)?;
            (c.cells, all)
        }
        (&Boundary::Box(l), CellKind::Laguerre) => {
            (periodic_laguerre_cells(positions, &radii, l)?.cells, all)
        }
        (Boundary::Tilted(t), CellKind::Voronoi) => (triclinic_cells(positions, t)?, all),
        (Boundary::Tilted(t), CellKind::Laguerre) => {
            (triclinic_laguerre_cells(positions, &radii, t)?, all)
        }
        (Boundary::Open, kind) => {
            let inside = inside_margin(positions, margin);
            let dt = match kind {
                CellKind::Voronoi => Delaunay3::new(positions.to_vec())?,
                CellKind::Laguerre => {
                    Delaunay3::regular(positions.to_vec(), radii.iter().map(|r| r * r).collect())?
                }
            };
            let which: Vec<u32> = inside.iter().map(|&i| i as u32).collect();
            (Voronoi3::new(&dt).cells(&which), inside)
        }
    })
}

/// [`analyse`] of `spheres`, with every sphere's values; with a bootstrap
/// over the analysed spheres, the means get their intervals.
pub fn analyse_spheres(
    spheres_in: &Spheres,
    boundary: &Boundary,
    contact_tol: f64,
    margin: f64,
    bootstrap: Option<Bootstrap>,
) -> Result<(PackingSummary, PerSphere), VoronoiError> {
    let (positions, sizes) = (spheres_in.positions, spheres_in.sizes);
    let (n, periodic) = (positions.len(), boundary.is_periodic());
    let bond = |i: usize, j: usize| boundary.min_image(&positions[i], &positions[j]);
    let (cells, analysed) = checked_cells(spheres_in, boundary, contact_tol, margin)?;
    let shapes = cell_shapes(spheres_in, &cells, &analysed, bond);
    let near = gaps(positions, sizes, boundary, contact_tol.max(CURVE_WIDEST));
    let Jamming {
        contacts_at,
        at_tol,
        by_tol,
        mut each,
    } = jamming_at_each_tolerance(spheres_in, boundary, &near, &analysed, contact_tol);
    let tally = Pass {
        sizes,
        cells: &cells,
        analysed: &analysed,
        shapes: &shapes,
        near: &near,
        at_tol: &at_tol,
        by_tol: &by_tol,
        bond: &bond,
    }
    .tally(&mut each);
    let all = all_spheres(&tally, sizes, bootstrap);
    let reduced_volumes = all
        .k_gamma
        .map(|fit| reduced_histogram(analysed.iter().filter_map(|&i| each.volume[i]), &fit));
    let contact_curve = tally.contact_curve(&by_tol);
    let count = analysed.len() as u64;
    let box_volume = boundary.volume();
    let mean_volume = match sizes {
        [] => particle_volume(Dim::Three),
        _ => (0..n).map(|i| sphere_volume(sizes, i)).sum::<f64>() / n as f64,
    };
    let density = match box_volume {
        Some(vol) => n as f64 / vol,
        None => all.phi_ratio.map_or(f64::NAN, |e| e.mean) / mean_volume,
    };
    let kinds = kinds(sizes);
    let (rdf, partial_rdf) = pairs_within_reach(
        spheres_in,
        kinds.as_deref(),
        boundary,
        &analysed,
        margin,
        density,
    );
    let species = match &kinds {
        Some(k) if k.len() == 2 => k
            .iter()
            .map(|&s| Species::of(s, &analysed, &each))
            .collect(),
        _ => Vec::new(),
    };
    let summary = PackingSummary {
        cells: spheres_in.cells,
        sizes: (!sizes.is_empty()).then(|| SizeSummary::of(sizes, &kinds)),
        spheres: n as u64,
        analysed: count,
        excluded: n as u64 - count,
        margin: (!periodic).then_some(margin),
        contact_tol,
        overlaps: Overlaps::of(&near),
        contact_counts: integer_histogram(analysed.iter().map(|&i| each.contacts[i])),
        phi_global: box_volume.map(|vol| n as f64 * mean_volume / vol),
        all,
        voronoi_neighbours: tally.voronoi_neighbours.estimate(),
        phi: tally.phi,
        rdf,
        partial_rdf,
        species,
        hidden: tally.hidden,
        contact_curve,
        order: tally.order,
        crystalline: Crystallinity {
            distance: CRYSTAL_DISTANCE,
            fcc: tally.fcc as f64 / tally.bounded.max(1) as f64,
            hcp: tally.hcp as f64 / tally.bounded.max(1) as f64,
        },
        constraints: at_tol.constraints,
        freedoms: at_tol.freedoms,
        balls: ball_verdicts(
            &contacts_at,
            positions,
            boundary,
            &analysed,
            &at_tol.rattler,
        ),
        bootstrap,
        reduced_volumes,
    };
    Ok((summary, each))
}

/// The contact network at the tolerance, the jamming diagnoses there and
/// at each tolerance of the curve, and the spheres' values they give.
struct Jamming {
    contacts_at: Vec<Vec<u32>>,
    at_tol: Diagnosis,
    by_tol: Vec<Diagnosis>,
    each: PerSphere,
}

fn jamming_at_each_tolerance(
    s: &Spheres,
    boundary: &Boundary,
    near: &[Vec<(u32, f64)>],
    analysed: &[usize],
    contact_tol: f64,
) -> Jamming {
    let (positions, n) = (s.positions, s.positions.len());
    let periodic = boundary.is_periodic();
    let bond = |i: usize, j: usize| boundary.min_image(&positions[i], &positions[j]);
    // The sample's edge is held, as the rest of the packing would hold it.
    let mut held = vec![!periodic; n];
    for &i in analysed {
        held[i] = false;
    }
    let diagnosis = |contacts: &[Vec<u32>]| diagnose(Dim::Three, contacts, bond, &held, periodic);
    let contacts_at = network(near, contact_tol);
    let at_tol = diagnosis(&contacts_at);
    let mut each = PerSphere::new(n, held.clone(), s.sizes);
    each.contacts = near
        .iter()
        .map(|gaps| gaps.iter().filter(|&&(_, g)| g <= contact_tol).count() as u32)
        .collect();
    each.rattler.clone_from(&at_tol.rattler);
    each.locally_jammed.clone_from(&at_tol.locally_jammed);
    let by_tol: Vec<Diagnosis> = curve_tolerances()
        .iter()
        .map(|&t| diagnosis(&network(near, t)))
        .collect();
    Jamming {
        contacts_at,
        at_tol,
        by_tol,
        each,
    }
}

/// g(r) (and the partial ones of two kinds) out to [`RDF_REACH`], or less
/// where half the box's smallest width, or a finite sample's margin, is.
fn pairs_within_reach(
    s: &Spheres,
    kinds: Option<&[f64]>,
    boundary: &Boundary,
    analysed: &[usize],
    margin: f64,
    density: f64,
) -> (RadialDistribution, Vec<PartialRdf>) {
    let reach = match boundary.widths() {
        Some(w) => 0.5 * w.iter().copied().fold(f64::INFINITY, f64::min),
        None => margin,
    };
    pair_distributions(
        s.positions,
        s.sizes,
        kinds,
        boundary,
        analysed,
        reach.min(RDF_REACH),
        density,
    )
}

/// The cells of the analysed spheres ([`cells_of`]), after checking that
/// a periodic box is wide enough for the minimum images they assume.
fn checked_cells(
    s: &Spheres,
    boundary: &Boundary,
    contact_tol: f64,
    margin: f64,
) -> Result<(Vec<Cell>, Vec<usize>), VoronoiError> {
    let largest = s.sizes.iter().copied().fold(1.0, f64::max);
    images::check_reach(boundary, largest * (1.0 + contact_tol.max(CURVE_WIDEST)))?;
    let (cells, analysed) = cells_of(s, boundary, margin)?;
    if boundary.is_periodic() {
        let radii: Vec<f64> = match s.cells {
            CellKind::Voronoi => Vec::new(),
            CellKind::Laguerre => s.sizes.iter().map(|x| 0.5 * x).collect(),
        };
        images::check_cells(&cells, &analysed, s.positions, &radii, boundary)?;
    }
    Ok((cells, analysed))
}

/// The volume of sphere `i` (of diameter 1 without sizes).
fn sphere_volume(sizes: &[f64], i: usize) -> f64 {
    let v = particle_volume(Dim::Three);
    match sizes {
        [] => v,
        s => v * s[i].powi(3),
    }
}

/// What the pass over the analysed spheres reads: `cells[a]` and
/// `shapes[a]` are those of sphere `analysed[a]`.
struct Pass<'a> {
    sizes: &'a [f64],
    cells: &'a [Cell],
    analysed: &'a [usize],
    shapes: &'a [Option<CellShape<3>>],
    near: &'a [Vec<(u32, f64)>],
    at_tol: &'a Diagnosis,
    by_tol: &'a [Diagnosis],
    bond: &'a (dyn Fn(usize, usize) -> Vec3 + Sync),
}

/// The sums over the analysed spheres that the summary's means are made of.
struct Tally {
    spheres: Ratio,
    contacts: Ratio,
    phi_mean: Ratio,
    volume: Ratio,
    /// Unequal spheres: sum v_i / sum V_i.
    filled: Ratio,
    order_sums: [Ratio; 4],
    voronoi_neighbours: Ratio,
    beta_surface: Ratio,
    beta_volume: Ratio,
    /// beta of W1^{0,2} and of W0^{2,0} counted by [`beta_bin`].
    beta_counts: [Vec<u64>; 2],
    k_gamma: KGammaSums,
    jamming: JammingRatios,
    /// Per tolerance of the curve: contacts, and the jamming diagnostics.
    curve: Vec<Ratio>,
    jamming_curve: Vec<JammingRatios>,
    phi: Histogram,
    order: Vec<[f64; 4]>,
    bounded: u64,
    unbounded: u64,
    hidden: u64,
    fcc: u64,
    hcp: u64,
}

impl Pass<'_> {
    /// Every analysed sphere's values into `each` and the tally, in order.
    fn tally(&self, each: &mut PerSphere) -> Tally {
        let tolerances = curve_tolerances();
        let mut t = Tally {
            spheres: Ratio::default(),
            contacts: Ratio::default(),
            phi_mean: Ratio::default(),
            volume: Ratio::default(),
            filled: Ratio::default(),
            order_sums: Default::default(),
            voronoi_neighbours: Ratio::default(),
            beta_surface: Ratio::default(),
            beta_volume: Ratio::default(),
            beta_counts: [vec![0; BETA_BINS], vec![0; BETA_BINS]],
            k_gamma: KGammaSums::default(),
            jamming: JammingRatios::default(),
            curve: vec![Ratio::default(); tolerances.len()],
            jamming_curve: vec![JammingRatios::default(); tolerances.len()],
            phi: Histogram::new(0.0, 1.0, PHI_BINS),
            order: Vec::new(),
            bounded: 0,
            unbounded: 0,
            hidden: 0,
            fcc: 0,
            hcp: 0,
        };
        let one_sphere = |d: &Diagnosis, i: usize| {
            let mut s = JammingSums::default();
            s.add(d, i);
            s
        };
        for (a, &i) in self.analysed.iter().enumerate() {
            let gaps = &self.near[i];
            t.spheres.add(1.0, 1.0);
            t.contacts.add(each.contacts[i] as f64, 1.0);
            for (r, &tol) in t.curve.iter_mut().zip(&tolerances) {
                r.add(gaps.iter().filter(|&&(_, g)| g <= tol).count() as f64, 1.0);
            }
            t.jamming
                .add_shells(std::iter::once((&one_sphere(self.at_tol, i), 1)));
            for (j, d) in t.jamming_curve.iter_mut().zip(self.by_tol) {
                j.add_shells(std::iter::once((&one_sphere(d, i), 1)));
            }
            self.cell(&mut t, each, a, i);
        }
        t
    }

    /// Sphere `i`'s cell (`cells[a]`): its volume, shape and bond order.
    fn cell(&self, t: &mut Tally, each: &mut PerSphere, a: usize, i: usize) {
        let cell = &self.cells[a];
        let Some(vol) = cell.volume else {
            t.unbounded += 1;
            return;
        };
        if vol == 0.0 {
            t.hidden += 1;
            return;
        }
        t.bounded += 1;
        let v = sphere_volume(self.sizes, i);
        let local = v / vol;
        t.filled.add(v, vol);
        each.volume[i] = Some(vol);
        each.phi_local[i] = Some(local);
        each.voronoi_neighbours[i] = Some(cell.facets.len() as u32);
        t.phi_mean.add(local, 1.0);
        t.volume.add(vol, 1.0);
        t.phi.add(local);
        t.voronoi_neighbours.add(cell.facets.len() as f64, 1.0);
        if let Some(shape) = &self.shapes[a] {
            let (bs, bv) = (shape.beta_surface(), shape.beta_volume());
            t.beta_surface.add(bs, 1.0);
            t.beta_volume.add(bv, 1.0);
            t.beta_counts[0][beta_bin(bs)] += 1;
            t.beta_counts[1][beta_bin(bv)] += 1;
            each.beta_surface[i] = Some(bs);
            each.beta_volume[i] = Some(bv);
            each.surface_eigenvalues[i] = Some(shape.surface);
            each.volume_eigenvalues[i] = Some(shape.volume);
        }
        // The k-Gamma law is for equal spheres: V_min is theirs.
        if self.sizes.is_empty() {
            let y = vol - smallest_cell(Dim::Three);
            t.k_gamma.add(1.0, y, y * y);
        }
        let bonds: Vec<Vec3> = cell
            .facets
            .iter()
            .map(|f| (self.bond)(i, f.neighbour as usize))
            .collect();
        let areas: Vec<f64> = cell.facets.iter().map(|f| f.area).collect();
        let [q4, q6] = order_pair(Dim::Three, &bonds, &vec![1.0; bonds.len()]);
        let [w4, w6] = order_pair(Dim::Three, &bonds, &areas);
        for (s, q) in t.order_sums.iter_mut().zip([q4, q6, w4, w6]) {
            s.add(q, 1.0);
        }
        t.order.push([q4, q6, w4, w6]);
        each.q4[i] = Some(q4);
        each.q6[i] = Some(q6);
        each.q4_weighted[i] = Some(w4);
        each.q6_weighted[i] = Some(w6);
        let near = |r: [f64; 2]| (q4 - r[0]).hypot(q6 - r[1]) <= CRYSTAL_DISTANCE;
        t.fcc += near(REFERENCES[0].1) as u64;
        t.hcp += near(REFERENCES[1].1) as u64;
    }
}

impl Tally {
    /// The contact number and jamming diagnostics at each tolerance of the
    /// curve, `by_tol` the diagnoses there.
    fn contact_curve(&self, by_tol: &[Diagnosis]) -> Vec<CurvePoint> {
        curve_tolerances()
            .iter()
            .zip(&self.curve)
            .zip(self.jamming_curve.iter().zip(by_tol))
            .map(|((&tolerance, r), (j, d))| CurvePoint {
                tolerance,
                shells: Vec::new(),
                all: r.estimate(),
                jamming_shells: Vec::new(),
                jamming: j.summary(),
                hypostatic: (d.excess() < 0) as u64,
            })
            .collect()
    }
}

/// The means over all analysed spheres; with a bootstrap, every interval
/// over the same resampled spheres.
fn all_spheres(t: &Tally, sizes: &[f64], bootstrap: Option<Bootstrap>) -> ShellSummary {
    let v = particle_volume(Dim::Three);
    let fill = match sizes {
        [] => &t.volume,
        _ => &t.filled,
    };
    let [o4, o6, w4, w6] = &t.order_sums;
    let ([contacts, phi_mean, fill, q4, q6, q4_weighted, q6_weighted], k) = estimates_with(
        bootstrap,
        [&t.contacts, &t.phi_mean, fill, o4, o6, w4, w6],
        &[&t.k_gamma],
    );
    let phi_ratio = match sizes {
        [] => fill.map(|e| inverse(v, e)),
        _ => fill,
    };
    let k_gamma = t
        .k_gamma
        .estimate(smallest_cell(Dim::Three), None)
        .map(|mut fit| {
            fit.k.interval = k[0];
            fit
        });
    ShellSummary {
        shell: "all".into(),
        spheres: t.spheres.estimate(),
        contacts,
        phi_mean,
        phi_ratio,
        q4,
        q6,
        q4_weighted,
        q6_weighted,
        bounded: t.bounded,
        unbounded: t.unbounded,
        uncageable: 0,
        too_small: 0,
        jamming: t.jamming.summary(),
        // No bootstrap: the mean of many cells' beta is normal, and its
        // interval would cost as much as k's.
        beta_surface: t.beta_surface.estimate(),
        beta_volume: t.beta_volume.estimate(),
        k_gamma,
        beta_surface_histogram: Some(beta_histogram(t.beta_counts[0].clone())),
        beta_volume_histogram: Some(beta_histogram(t.beta_counts[1].clone())),
    }
}

/// The shapes of the bounded cells of the analysed spheres (`cells[a]`
/// that of sphere `analysed[a]`, as [`cells_of`] gives them), in
/// parallel: each rebuilt from its facets' planes, the bisectors or, for
/// Laguerre cells of unequal spheres, the radical planes.
fn cell_shapes(
    s: &Spheres,
    cells: &[Cell],
    analysed: &[usize],
    bond: impl Fn(usize, usize) -> Vec3 + Sync,
) -> Vec<Option<CellShape<3>>> {
    let weight = |i: usize| 0.25 * s.sizes[i] * s.sizes[i];
    let radical = s.cells == CellKind::Laguerre && !s.sizes.is_empty();
    analysed
        .par_iter()
        .enumerate()
        .map(|(a, &i)| {
            let cell = &cells[a];
            if !matches!(cell.volume, Some(v) if v > 0.0) {
                return None;
            }
            let bonds: Vec<Vec3> = cell
                .facets
                .iter()
                .map(|f| bond(i, f.neighbour as usize))
                .collect();
            let weights: Vec<f64> = match radical {
                true => cell
                    .facets
                    .iter()
                    .map(|f| weight(f.neighbour as usize))
                    .collect(),
                false => Vec::new(),
            };
            let planes = planes3(&bonds, radical.then(|| (weight(i), &weights[..])));
            tensors3(&planes).map(|t| t.shape())
        })
        .collect()
}

/// The frames of a trajectory pooled: each value's mean over the frames,
/// with the standard error over frames (frames, not spheres, are the
/// independent samples, as clusters are for ensembles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FramesPooled {
    pub frames: u64,
    pub phi_global: Option<Estimate>,
    pub contacts: Option<Estimate>,
    pub phi_mean: Option<Estimate>,
    pub phi_ratio: Option<Estimate>,
    pub q4: Option<Estimate>,
    pub q6: Option<Estimate>,
    pub rattler_fraction: Option<Estimate>,
    pub nonrattler_contacts: Option<Estimate>,
    pub locally_jammed: Option<Estimate>,
    pub overlapping_pairs: Option<Estimate>,
    /// Mean beta of W1^{0,2} and W0^{2,0}, and k of the k-Gamma law.
    #[serde(default)]
    pub beta_surface: Option<Estimate>,
    #[serde(default)]
    pub beta_volume: Option<Estimate>,
    #[serde(default)]
    pub k_gamma: Option<Estimate>,
}

/// Pools the summaries of the frames of one trajectory; with a bootstrap
/// over frames, the means get their intervals.
pub fn pool_frames(frames: &[PackingSummary], bootstrap: Option<Bootstrap>) -> FramesPooled {
    let over = |value: &dyn Fn(&PackingSummary) -> Option<f64>| {
        let mut r = Ratio::default();
        for s in frames {
            if let Some(x) = value(s) {
                r.add(x, 1.0);
            }
        }
        r.estimate_with(bootstrap)
    };
    let mean = |e: &Option<Estimate>| e.map(|e| e.mean);
    FramesPooled {
        frames: frames.len() as u64,
        phi_global: over(&|s| s.phi_global),
        contacts: over(&|s| mean(&s.all.contacts)),
        phi_mean: over(&|s| mean(&s.all.phi_mean)),
        phi_ratio: over(&|s| mean(&s.all.phi_ratio)),
        q4: over(&|s| mean(&s.all.q4)),
        q6: over(&|s| mean(&s.all.q6)),
        rattler_fraction: over(&|s| mean(&s.all.jamming.rattler_fraction)),
        nonrattler_contacts: over(&|s| mean(&s.all.jamming.nonrattler_contacts)),
        locally_jammed: over(&|s| mean(&s.all.jamming.locally_jammed)),
        overlapping_pairs: over(&|s| Some(s.overlaps.pairs as f64)),
        beta_surface: over(&|s| mean(&s.all.beta_surface)),
        beta_volume: over(&|s| mean(&s.all.beta_volume)),
        k_gamma: over(&|s| s.all.k_gamma.map(|k| k.k.mean)),
    }
}

/// g(r) of all spheres around the analysed ones, and for a binary mixture
/// of sizes `kinds` (a < b) the partial g_aa, g_ab, g_bb: spheres of the
/// second kind around analysed ones of the first, over the second's
/// density (the whole density times its number fraction). One pass over
/// the pairs out to `reach`, binned as they are met, with the Poisson
/// error of each bin's count.
fn pair_distributions(
    p: &[Vec3],
    sizes: &[f64],
    kinds: Option<&[f64]>,
    boundary: &Boundary,
    analysed: &[usize],
    reach: f64,
    density: f64,
) -> (RadialDistribution, Vec<PartialRdf>) {
    let bins = (reach / RDF_BIN).floor() as usize;
    let binary = kinds.filter(|k| k.len() == 2);
    let kind = |i: usize| binary.map_or(0, |k| (sizes[i] != k[0]) as usize);
    // counts[0]: all pairs; counts[1 + 2 a + b]: kind b around kind a.
    let tables = if binary.is_some() { 5 } else { 1 };
    // The grid's cells are at least a bin wide (a finite sample's margin
    // may be zero).
    let grid = Grid::new(p, boundary, reach.max(RDF_BIN), 3);
    // Counted in parallel by blocks of centres; whole counts add up the
    // same in any order.
    let counts = analysed
        .par_chunks(1024)
        .map(|block| {
            let mut counts = vec![vec![0u64; bins]; tables];
            for &i in block {
                grid.visit(i, |j, d| {
                    let bin = rdf::bin_of(norm2(&d).sqrt());
                    if bin < bins {
                        counts[0][bin] += 1;
                        if binary.is_some() {
                            counts[1 + 2 * kind(i) + kind(j)][bin] += 1;
                        }
                    }
                });
            }
            counts
        })
        .reduce(
            || vec![vec![0u64; bins]; tables],
            |mut a, b| {
                for (a, b) in a.iter_mut().zip(&b) {
                    for (a, b) in a.iter_mut().zip(b) {
                        *a += b;
                    }
                }
                a
            },
        );
    let g = |counts: &[u64], centres: usize, density: f64| {
        let counts = counts.iter().map(|&n| (n as f64, (n as f64).sqrt()));
        RadialDistribution::from_counts(Dim::Three, density, centres.max(1) as f64, counts)
    };
    let all = g(&counts[0], analysed.len(), density);
    let Some(k) = binary else {
        return (all, Vec::new());
    };
    let partial = [(0, 0), (0, 1), (1, 1)]
        .iter()
        .map(|&(a, b)| {
            let centres = analysed.iter().filter(|&&i| kind(i) == a).count();
            let fraction = sizes.iter().filter(|&&s| s == k[b]).count() as f64 / sizes.len() as f64;
            PartialRdf {
                a: k[a],
                b: k[b],
                rdf: g(&counts[1 + 2 * a + b], centres, density * fraction),
            }
        })
        .collect();
    (all, partial)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Cubic;

    /// fcc and hcp crystals: every sphere at pi / (3 sqrt 2), 12 contacts at
    /// a tight tolerance, and its reference (Q4, Q6).
    #[test]
    fn fcc_and_hcp_crystals() {
        let a = std::f64::consts::SQRT_2;
        let fcc = Cubic::FaceCentred.block(4, a);
        let l = 4.0 * a;
        let (hcp, hcp_box) = hcp_block(4, 3, 2);
        for (points, sides, reference) in [
            (fcc, [l; 3], REFERENCES[0].1),
            (hcp, hcp_box, REFERENCES[1].1),
        ] {
            let s = analyse(&points, Some(sides), 1e-9, 2.0, None).unwrap();
            let phi = std::f64::consts::PI / (3.0 * 2f64.sqrt());
            assert!((s.phi_global.unwrap() - phi).abs() < 1e-12);
            assert!((s.all.phi_mean.unwrap().mean - phi).abs() < 1e-12);
            assert!(s.all.phi_mean.unwrap().error < 1e-12, "every sphere alike");
            assert_eq!(s.all.contacts.unwrap().mean, 12.0);
            assert_eq!(s.voronoi_neighbours.unwrap().mean, 12.0);
            let [q4, q6] = [s.all.q4.unwrap().mean, s.all.q6.unwrap().mean];
            assert!(
                (q4 - reference[0]).abs() < 5e-5 && (q6 - reference[1]).abs() < 5e-5,
                "{q4} {q6}"
            );
            assert_eq!(s.crystalline.fcc + s.crystalline.hcp, 1.0);
            // g(r): the 12 neighbours at distance 1.
            let one = rdf::bin_of(1.0);
            let shell = rdf::bin_volume(Dim::Three, one);
            assert!((s.rdf.g[one] * shell * s.rdf.density - 12.0).abs() < 1e-9);
        }
    }

    /// An hcp block of nx x ny x nz orthorhombic cells (4 spheres each,
    /// sides 1, sqrt 3, 2 sqrt(2/3)), nearest neighbours at 1.
    fn hcp_block(nx: usize, ny: usize, nz: usize) -> (Vec<Vec3>, [f64; 3]) {
        let (b, c) = (3f64.sqrt(), 2.0 * (2.0f64 / 3.0).sqrt());
        let basis = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5 * b, 0.0],
            [0.5, b / 6.0, 0.5 * c],
            [0.0, b * 2.0 / 3.0, 0.5 * c],
        ];
        let mut out = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    for q in basis {
                        out.push([q[0] + i as f64, q[1] + j as f64 * b, q[2] + k as f64 * c]);
                    }
                }
            }
        }
        (out, [nx as f64, ny as f64 * b, nz as f64 * c])
    }

    /// Rock salt of diameters 0.8 and 1.2 (mean 1), unlike neighbours
    /// touching at 1: Laguerre cells are cubes of 0.512 (6 neighbours) and
    /// the rest, 1.488 (18), local phi pi/6 and 0.9048/1.488; every sphere
    /// 6 contacts, all unlike; the partial g_ab holds those 6 at r = 1.
    #[test]
    fn a_binary_crystal_on_laguerre_cells() {
        let n = 4;
        let points: Vec<Vec3> = (0..n * n * n)
            .map(|k| [k % n, (k / n) % n, k / (n * n)].map(|x| x as f64))
            .collect();
        let small = |p: &Vec3| ((p[0] + p[1] + p[2]) as usize).is_multiple_of(2);
        let sizes: Vec<f64> = points
            .iter()
            .map(|p| if small(p) { 0.8 } else { 1.2 })
            .collect();
        let spheres = Spheres {
            positions: &points,
            sizes: &sizes,
            cells: CellKind::Laguerre,
        };
        let (s, each) =
            analyse_spheres(&spheres, &Boundary::Box([n as f64; 3]), 1e-9, 2.0, None).unwrap();
        let ball = |d: f64| std::f64::consts::PI / 6.0 * d * d * d;
        let phi = (ball(0.8) + ball(1.2)) / 2.0;
        assert!((s.phi_global.unwrap() - phi).abs() < 1e-12);
        assert!(
            (s.all.phi_ratio.unwrap().mean - phi).abs() < 1e-12,
            "the cells tile the box"
        );
        for (i, p) in points.iter().enumerate() {
            let (volume, neighbours, local) = if small(p) {
                (0.512, 6, std::f64::consts::PI / 6.0)
            } else {
                (1.488, 18, ball(1.2) / 1.488)
            };
            assert!((each.volume[i].unwrap() - volume).abs() < 1e-12);
            assert!((each.phi_local[i].unwrap() - local).abs() < 1e-12);
            assert_eq!(each.voronoi_neighbours[i], Some(neighbours));
            assert_eq!(each.contacts[i], 6);
        }
        assert_eq!((s.hidden, s.all.unbounded), (0, 0));
        let z = s.sizes.as_ref().unwrap();
        assert_eq!((z.distinct, z.smallest, z.largest), (2, 0.8, 1.2));
        assert!((z.polydispersity - 0.2).abs() < 1e-12);
        let at = |g: &PartialRdf, r: f64| {
            let b = rdf::bin_of(r);
            g.rdf.g[b] * rdf::bin_volume(Dim::Three, b) * g.rdf.density
        };
        let [aa, ab, bb] = [0, 1, 2].map(|k| &s.partial_rdf[k]);
        assert_eq!(
            (aa.a, aa.b, ab.a, ab.b, bb.a, bb.b),
            (0.8, 0.8, 0.8, 1.2, 1.2, 1.2)
        );
        assert!((at(ab, 1.0) - 6.0).abs() < 1e-9 && at(aa, 1.0) == 0.0);
        let [small, large] = [0, 1].map(|k| &s.species[k]);
        assert_eq!(
            (small.size, small.analysed, large.size, large.analysed),
            (0.8, 32, 1.2, 32)
        );
        assert_eq!(small.neighbours.unwrap().mean, 6.0);
        assert_eq!(large.neighbours.unwrap().mean, 18.0);
        assert!((small.phi_mean.unwrap().mean - std::f64::consts::PI / 6.0).abs() < 1e-12);
        assert_eq!(small.contacts.unwrap().mean, 6.0);
        assert!(
            (at(aa, 2f64.sqrt()) - 12.0).abs() < 1e-9 && (at(bb, 2f64.sqrt()) - 12.0).abs() < 1e-9
        );
        // On Voronoi cells the same crystal is simple cubic: unit cubes.
        let voronoi = Spheres {
            cells: CellKind::Voronoi,
            ..spheres
        };
        let (_, each) =
            analyse_spheres(&voronoi, &Boundary::Box([n as f64; 3]), 1e-9, 2.0, None).unwrap();
        assert!(each.volume.iter().all(|v| (v.unwrap() - 1.0).abs() < 1e-12));
    }

    /// fcc tiled by its primitive (rhombohedral) cell in a triclinic box of
    /// 6 x 6 x 6 such cells: every sphere at pi / (3 sqrt 2), 12 contacts,
    /// 12 neighbours, fcc-like; g(r) holds the 12 at 1 and the 6 at sqrt 2.
    #[test]
    fn fcc_in_a_triclinic_box() {
        let (s3, k) = (3f64.sqrt(), 6.0);
        let a = [
            [1.0, 0.0, 0.0],
            [0.5, 0.5 * s3, 0.0],
            [0.5, 0.5 / s3, (2.0f64 / 3.0).sqrt()],
        ];
        let mut points = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for l in 0..6 {
                    let n = [i, j, l].map(|x| x as f64);
                    points.push([0, 1, 2].map(|c| (0..3).map(|v| n[v] * a[v][c]).sum::<f64>()));
                }
            }
        }
        let boundary = Boundary::Tilted(crate::geom::triclinic::Triclinic {
            sides: [k * a[0][0], k * a[1][1], k * a[2][2]],
            tilts: [k * a[1][0], k * a[2][0], k * a[2][1]],
        });
        let spheres = Spheres {
            positions: &points,
            sizes: &[],
            cells: CellKind::Voronoi,
        };
        let (s, each) = analyse_spheres(&spheres, &boundary, 1e-9, 2.0, None).unwrap();
        let phi = std::f64::consts::PI / (3.0 * 2f64.sqrt());
        assert!((s.phi_global.unwrap() - phi).abs() < 1e-12);
        for i in 0..points.len() {
            assert!((each.volume[i].unwrap() - 1.0 / 2f64.sqrt()).abs() < 1e-12);
            assert_eq!(
                (each.contacts[i], each.voronoi_neighbours[i]),
                (12, Some(12))
            );
        }
        assert_eq!(s.crystalline.fcc, 1.0);
        let count = |r: f64| {
            let b = rdf::bin_of(r);
            s.rdf.g[b] * rdf::bin_volume(Dim::Three, b) * s.rdf.density
        };
        assert!((count(1.0) - 12.0).abs() < 1e-9 && (count(2f64.sqrt()) - 6.0).abs() < 1e-9);
        // The orthorhombic box, described with a tilt of a whole side, is
        // the same lattice: the same analysis.
        let side = 4.0 * 2f64.sqrt();
        let cubic = Cubic::FaceCentred.block(4, 2f64.sqrt());
        let run = |boundary: Boundary| {
            let spheres = Spheres {
                positions: &cubic,
                sizes: &[],
                cells: CellKind::Voronoi,
            };
            analyse_spheres(&spheres, &boundary, 1e-9, 2.0, None)
                .unwrap()
                .0
        };
        let plain = run(Boundary::Box([side; 3]));
        let tilted = run(Boundary::Tilted(crate::geom::triclinic::Triclinic {
            sides: [side; 3],
            tilts: [side, 0.0, -side],
        }));
        assert_eq!(plain.contact_counts, tilted.contact_counts);
        // g(r) reaches half the smallest width, less in the sheared form.
        assert!(tilted.rdf.g.len() > 40);
        for (a, b) in plain.rdf.g.iter().zip(&tilted.rdf.g) {
            assert!((a - b).abs() < 1e-9, "{a} {b}");
        }
        assert!(
            (plain.all.phi_mean.unwrap().mean - tilted.all.phi_mean.unwrap().mean).abs() < 1e-12
        );
    }

    /// A box wider than twice [`RDF_REACH`]: g(r) stops there, and counts
    /// a simple cubic lattice's shells exactly (6 at 1, 12 at sqrt 2, 8 at
    /// sqrt 3, 6 at 2 neighbours of each sphere).
    #[test]
    fn a_large_box_reads_g_of_r_out_to_its_reach() {
        let side = 24;
        let points = Cubic::Simple.block(side, 1.0);
        let boundary = Boundary::Box([side as f64; 3]);
        let all: Vec<usize> = (0..points.len()).collect();
        let reach = 0.5 * side as f64;
        let density = 1.0;
        let (g, partial) = pair_distributions(
            &points,
            &[],
            None,
            &boundary,
            &all,
            reach.min(RDF_REACH),
            density,
        );
        assert!(partial.is_empty());
        assert_eq!(g.g.len(), (RDF_REACH / RDF_BIN).floor() as usize);
        let count = |r: f64| {
            let b = rdf::bin_of(r);
            g.g[b] * rdf::bin_volume(Dim::Three, b) * density
        };
        for (r, n) in [
            (1.0, 6.0),
            (2f64.sqrt(), 12.0),
            (3f64.sqrt(), 8.0),
            (2.0, 6.0),
        ] {
            assert!((count(r) - n).abs() < 1e-9, "{r}: {}", count(r));
        }
    }

    /// Equal spheres on Laguerre cells: exactly the Voronoi analysis,
    /// periodic and finite.
    #[test]
    fn equal_spheres_on_laguerre_cells_are_the_voronoi_analysis() {
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
        let side = 8.0;
        let points: Vec<Vec3> = (0..300)
            .map(|_| [0, 1, 2].map(|_| rand::RngExt::random::<f64>(&mut rng) * side))
            .collect();
        for sides in [Some([side; 3]), None] {
            let run = |cells| {
                let spheres = Spheres {
                    positions: &points,
                    sizes: &[],
                    cells,
                };
                analyse_spheres(&spheres, &Boundary::from(sides), 1e-4, 1.5, None).unwrap()
            };
            let (mut laguerre, each_l) = run(CellKind::Laguerre);
            let (voronoi, each_v) = run(CellKind::Voronoi);
            assert_eq!(laguerre.cells, CellKind::Laguerre);
            laguerre.cells = CellKind::Voronoi;
            assert_eq!(laguerre, voronoi, "{sides:?}");
            assert_eq!(each_l, each_v);
        }
    }

    /// Bidisperse spheres in a finite sample: the regular triangulation's
    /// cells, whose volumes sum with the cut ones' to nothing in
    /// particular; each analysed cell's local phi is its own sphere over it.
    #[test]
    fn unequal_spheres_in_a_finite_sample() {
        let a = std::f64::consts::SQRT_2;
        let points = Cubic::FaceCentred.block(5, a);
        let sizes: Vec<f64> = (0..points.len())
            .map(|i| if i % 2 == 0 { 0.9 } else { 1.1 })
            .collect();
        let spheres = Spheres {
            positions: &points,
            sizes: &sizes,
            cells: CellKind::Laguerre,
        };
        let (s, each) = analyse_spheres(&spheres, &Boundary::Open, 1e-9, 2.0, None).unwrap();
        assert!(s.analysed > 0 && s.all.unbounded == 0);
        for ((size, v), phi) in sizes.iter().zip(&each.volume).zip(&each.phi_local) {
            if let (Some(v), Some(phi)) = (v, phi) {
                let ball = std::f64::consts::PI / 6.0 * size.powi(3);
                assert!((phi - ball / v).abs() < 1e-12);
            }
        }
        assert_eq!(s.partial_rdf.len(), 3);
    }

    #[test]
    fn a_finite_sample_leaves_out_its_edge() {
        let a = std::f64::consts::SQRT_2;
        let points = Cubic::FaceCentred.block(6, a);
        let s = analyse(&points, None, 1e-9, 2.0, None).unwrap();
        assert!(s.excluded > 0 && s.analysed > 0);
        assert_eq!(s.all.unbounded, 0, "the margin keeps cut cells out");
        assert_eq!(s.all.contacts.unwrap().mean, 12.0);
    }
}
