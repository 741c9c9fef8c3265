//! All cells of a large point set from independent triangulations of its
//! parts, a few at a time, so that memory is bounded by the part size.
//!
//! The bounding box of the points is cut at a quantile of its longest axis,
//! and each piece again, into as many boxes as asked ([`parts_for`]: about
//! [`PART_POINTS`] points each). Each part triangulates its own points, every
//! other point within a margin of its box (the padded box) and every point on
//! the convex hull of the whole set ([`hull_points`]), so that its hull is
//! the hull of all points. Around an own point, a finite cell of the part's
//! triangulation is a cell of the whole Delaunay triangulation when no
//! left-out point lies in (or, to a slack above rounding, on) its
//! circumsphere; left-out points lie in the bounding box of all points
//! outside the padded box, so a sphere that misses that region passes at
//! once, and the few that reach it are checked against the left-out points
//! near them. Infinite cells are facets of the common hull. So an own point
//! whose finite cells all pass has exactly the cell the whole triangulation
//! gives it. A point that fails gets the left-out points found in its
//! spheres, and its cell is computed again, until it passes (each round
//! adds a point, so this ends).
//!
//! Cells are computed in a canonical order (see [`Voronoi3::visit`]), so they
//! are the same to the last bit however the set is cut: in parts, in the
//! blocks of a job array ([`Partition::cells`] of one part) or in one piece.

use super::cells::{Scratch, StarSummary, Voronoi3};
use super::table::{pieces, CellRows, CellTable, Keep, Piece};
use super::VoronoiError;
use crate::delaunay::{Delaunay3, DelaunayError};
use crate::geom::hilbert::hilbert_order;
use crate::geom::predicates::Arithmetic;
use crate::geom::vector::{bounding_box, norm2, sub, Vec3};
use crate::voronoi::tuning::{
    CONTAINMENT_SLACK, CUT_SAMPLE, MEMORY_PARTS, OCTANT_SEARCH_MOST, PARTS, PARTS_FROM,
    PART_MARGIN, PART_POINTS, SMALLEST_PART,
};
use rayon::prelude::*;

pub(crate) type Aabb = [Vec3; 2];

/// The parts for `n` points: one below [`PARTS_FROM`], else at least
/// [`PARTS`], at least [`MEMORY_PARTS`] when they hold [`SMALLEST_PART`]
/// points or more, and parts of at most [`PART_POINTS`] points; a power of
/// two, so that any power-of-two number of threads finishes its batches
/// together. A function of n alone, not of the threads (a streamed file's
/// row order follows the parts).
pub fn parts_for(n: usize) -> usize {
    if n < PARTS_FROM {
        return 1;
    }
    let for_memory = (n / SMALLEST_PART).clamp(PARTS, MEMORY_PARTS);
    n.div_ceil(PART_POINTS).max(for_memory).next_power_of_two()
}

/// All cells of `points` (keeping what `keep` says), computed in
/// [`parts_for`] parts. `phase(name)` is called as phases end.
pub fn cells_by_parts(
    points: Vec<Vec3>,
    arithmetic: Arithmetic,
    keep: Keep,
    phase: &mut dyn FnMut(&str),
) -> Result<CellTable, VoronoiError> {
    cells_of(points, None, arithmetic, keep, phase)
}

/// [`cells_by_parts`], Laguerre cells with `weights` (w = r^2).
pub(crate) fn laguerre_by_parts(
    points: Vec<Vec3>,
    weights: Vec<f64>,
    keep: Keep,
) -> Result<CellTable, VoronoiError> {
    cells_of(points, Some(weights), Arithmetic::Exact, keep, &mut |_| {})
}

fn cells_of(
    points: Vec<Vec3>,
    weights: Option<Vec<f64>>,
    arithmetic: Arithmetic,
    keep: Keep,
    phase: &mut dyn FnMut(&str),
) -> Result<CellTable, VoronoiError> {
    let n = points.len();
    let count = parts_for(n);
    if count == 1 || solid_box(&points).is_none() {
        let dt = match weights {
            Some(w) => Delaunay3::regular(points, w)?,
            None => Delaunay3::with_arithmetic(points, arithmetic)?,
        };
        return Ok(CellTable::new(&Voronoi3::new(&dt), keep));
    }
    let mut partition = Partition::new(&points, count)?;
    if let Some(w) = &weights {
        partition = partition.with_weights(w);
    }
    phase("hull");
    let mut all = Vec::new();
    let cells = |k| partition.cells(k, arithmetic, keep);
    in_batches(partition.len(), cells, |part| {
        all.extend(part.into_pieces());
        Ok::<(), VoronoiError>(())
    })?;
    Ok(CellTable::from_pieces(n, all, keep))
}

/// Calls `done` with `compute(k)` for k = 0..count in order, computing as
/// many at a time as there are threads (each on one thread, the parallel
/// work inside it shared), so that at most that many parts are in memory.
pub fn in_batches<T: Send, E: From<VoronoiError>>(
    count: usize,
    compute: impl Fn(usize) -> Result<T, VoronoiError> + Sync,
    mut done: impl FnMut(T) -> Result<(), E>,
) -> Result<(), E> {
    let at_once = rayon::current_num_threads().max(1);
    let all: Vec<usize> = (0..count).collect();
    for batch in all.chunks(at_once) {
        let computed: Vec<Result<T, VoronoiError>> =
            batch.par_iter().map(|&k| compute(k)).collect();
        for part in computed {
            done(part?)?;
        }
    }
    Ok(())
}

/// The cells of `points` from one triangulation of them all.
pub fn whole(
    points: Vec<Vec3>,
    arithmetic: Arithmetic,
    keep: Keep,
) -> Result<CellTable, VoronoiError> {
    let dt = Delaunay3::with_arithmetic(points, arithmetic)?;
    Ok(CellTable::new(&Voronoi3::new(&dt), keep))
}

/// The bounding box of the points and its volume, unless parts cannot be
/// cut: a flat box or a coordinate that is not finite (one triangulation
/// then reports the problem).
fn solid_box(points: &[Vec3]) -> Option<(Aabb, f64)> {
    let bbox = bounding_box(points);
    let volume: f64 = (0..3).map(|k| bbox[1][k] - bbox[0][k]).product();
    let finite = points.iter().flatten().all(|x| x.is_finite());
    (volume > 0.0 && finite).then_some((bbox, volume))
}

/// A point set cut into parts whose cells are computed part by part.
pub struct Partition<'p> {
    points: &'p [Vec3],
    /// Per part: the box its own points fill, and those points (Hilbert
    /// order).
    parts: Vec<(Aabb, Vec<u32>)>,
    /// Every point on the convex hull of all points (index order).
    hull: Vec<u32>,
    bins: Bins,
    bbox: Aabb,
    spacing: f64,
    /// Each point's weight, for Laguerre cells: the completeness argument
    /// holds with the spheres within which the heaviest point could cut a
    /// cell ([`StarSummary`](super::cells::StarSummary)), and hull points
    /// are never hidden.
    weights: Option<&'p [f64]>,
    /// The largest weight (0 without weights).
    heaviest: f64,
}

/// The cells of one part's own points.
pub struct PartCells {
    pieces: Vec<Piece>,
    /// The own points in index order, each with its piece and place in it.
    rows: Vec<(u32, u32, u32)>,
    keep: Keep,
}

impl<'p> Partition<'p> {
    /// `points` cut into `count` parts (at most one per point). Refused
    /// for a flat set, and for coordinates that are not finite, with the
    /// error one triangulation gives.
    pub fn new(points: &'p [Vec3], count: usize) -> Result<Self, VoronoiError> {
        let n = points.len();
        let refused = || -> VoronoiError {
            match Delaunay3::new(points.to_vec()) {
                Err(e) => e.into(),
                Ok(_) => DelaunayError::TooFewPoints(n).into(),
            }
        };
        let Some((bbox, volume)) = solid_box(points) else {
            return Err(refused());
        };
        let count = count.clamp(1, n);
        let spacing = (volume / n as f64).cbrt();
        let bins = Bins::new(points, bbox, spacing);
        let hull = match count {
            1 => Vec::new(),
            _ => hull_points(points, &bins).ok_or_else(refused)?,
        };
        Ok(Partition {
            points,
            parts: halves(points, bbox, count),
            hull,
            bins,
            bbox,
            spacing,
            weights: None,
            heaviest: 0.0,
        })
    }

    /// The same points weighted (w = r^2 for spheres): their Laguerre
    /// cells.
    pub(crate) fn with_weights(mut self, weights: &'p [f64]) -> Self {
        assert_eq!(weights.len(), self.points.len(), "a weight per point");
        self.weights = Some(weights);
        self.heaviest = heaviest(weights);
        self
    }

    /// How many parts.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The cells of part `k`'s own points.
    pub fn cells(
        &self,
        k: usize,
        arithmetic: Arithmetic,
        keep: Keep,
    ) -> Result<PartCells, VoronoiError> {
        let points = self.points;
        let (own_box, own) = &self.parts[k];
        let margin = PART_MARGIN * self.spacing;
        let padded = [
            own_box[0].map(|x| x - margin),
            own_box[1].map(|x| x + margin),
        ];
        let mut part = Part {
            own_count: own.len(),
            names: own.clone(),
            present: vec![false; points.len()],
            weights: self.weights,
            heaviest: self.heaviest,
        };
        for &i in own {
            part.present[i as usize] = true;
        }
        // In the bins' order, not the indices': the triangulation's arrays
        // then keep neighbours in space close in memory.
        let present = &mut part.present;
        let mut extra = Vec::new();
        let mut take = |i: u32| {
            if !present[i as usize] {
                present[i as usize] = true;
                extra.push(i);
            }
        };
        self.hull.iter().for_each(|&i| take(i));
        self.bins.each_in_box(points, &padded, take);
        part.names.extend(&extra);
        let coords: Vec<Vec3> = part.names.iter().map(|&i| points[i as usize]).collect();
        let mut dt = match self.weights {
            Some(w) => {
                Delaunay3::regular(coords, part.names.iter().map(|&i| w[i as usize]).collect())
            }
            None => Delaunay3::with_arithmetic(coords, arithmetic),
        }
        .map_err(|e| part.renamed(e))?;
        let pieces = part.cells(
            &mut dt,
            points,
            &self.bins,
            self.bbox,
            padded,
            self.spacing,
            keep,
        )?;
        Ok(PartCells::new(pieces, keep))
    }
}

impl PartCells {
    pub(crate) fn new(pieces: Vec<Piece>, keep: Keep) -> PartCells {
        let mut rows: Vec<(u32, u32, u32)> = pieces
            .iter()
            .enumerate()
            .flat_map(|(p, piece)| {
                piece
                    .points()
                    .iter()
                    .enumerate()
                    .map(move |(k, &i)| (i, p as u32, k as u32))
            })
            .collect();
        rows.sort_unstable();
        PartCells { pieces, rows, keep }
    }

    /// The pieces, to join the parts into one table.
    pub(crate) fn into_pieces(self) -> Vec<Piece> {
        self.pieces
    }
}

impl CellRows for PartCells {
    fn len(&self) -> usize {
        self.rows.len()
    }

    fn index(&self, row: usize) -> usize {
        self.rows[row].0 as usize
    }

    fn row(&self, row: usize, facet: &mut dyn FnMut(u32, Option<f64>)) -> Option<f64> {
        let (_, p, k) = self.rows[row];
        self.pieces[p as usize].row(k as usize, self.keep, facet)
    }

    fn prefetch(&self, row: usize, facets: bool) {
        if let Some(&(_, p, k)) = self.rows.get(row) {
            self.pieces[p as usize].prefetch(k as usize, facets);
        }
    }

    fn counted(&self, row: usize) -> (Option<f64>, usize) {
        let (_, p, k) = self.rows[row];
        self.pieces[p as usize].counted(k as usize)
    }
}

/// One part: the points of its triangulation.
struct Part<'a> {
    /// How many of `names` are own points (they come first).
    own_count: usize,
    /// Vertex v of the part's triangulation is point `names[v]`.
    names: Vec<u32>,
    /// Per point: whether it is in the triangulation.
    present: Vec<bool>,
    /// Each point's weight, for Laguerre cells, and the largest.
    weights: Option<&'a [f64]>,
    heaviest: f64,
}

impl Part<'_> {
    /// Adds the points of `candidates` not yet present (in index order).
    fn add(
        &mut self,
        dt: &mut Delaunay3,
        points: &[Vec3],
        mut candidates: Vec<u32>,
    ) -> Result<usize, VoronoiError> {
        candidates.sort_unstable();
        candidates.dedup();
        candidates.retain(|&i| !self.present[i as usize]);
        for &i in &candidates {
            self.present[i as usize] = true;
        }
        let coords: Vec<Vec3> = candidates.iter().map(|&i| points[i as usize]).collect();
        self.names.extend(&candidates);
        match self.weights {
            Some(w) => {
                let weights: Vec<f64> = candidates.iter().map(|&i| w[i as usize]).collect();
                dt.extend_regular(&coords, &weights)
            }
            None => dt.extend(&coords),
        }
        .map_err(|e| self.renamed(e))?;
        Ok(candidates.len())
    }

    /// A triangulation's error, in the points' own indices.
    fn renamed(&self, e: DelaunayError) -> VoronoiError {
        match e {
            DelaunayError::Duplicate { first, second, at } => {
                renamed(first, second, at, &self.names)
            }
            other => other.into(),
        }
    }

    /// The cells of the own points. A cell whose spheres reach a box of
    /// left-out points is checked against those points; the ones inside its
    /// spheres are added and the cell computed again, until none is.
    #[allow(clippy::too_many_arguments)]
    fn cells(
        &mut self,
        dt: &mut Delaunay3,
        points: &[Vec3],
        bins: &Bins,
        bbox: Aabb,
        padded: Aabb,
        spacing: f64,
        keep: Keep,
    ) -> Result<Vec<Piece>, VoronoiError> {
        let slack = CONTAINMENT_SLACK * PART_MARGIN * spacing;
        let missing = outside(bbox, padded);
        let mut pending: Vec<u32> = (0..self.own_count as u32).collect();
        let mut all = Vec::new();
        // With weights, a left-out point q cuts the cell of p_i at a vertex
        // c when |c - q|^2 - w_q < |c - p_i|^2 - w_i: within the sphere
        // about c of squared radius |c - p_i|^2 - w_i + w_q, so the search
        // reaches as far as the heaviest point could.
        let (weights, heaviest) = (self.weights, self.heaviest);
        let weight = |i: u32| weights.map_or(0.0, |w| w[i as usize]);
        loop {
            let (made, failed) = {
                let voronoi = Voronoi3::named(dt, &self.names).heaviest(heaviest);
                let (present, names) = (&self.present, &self.names);
                // Refused with the left-out points in (or, to the slack, on)
                // a sphere of the star.
                let reject = |i: u32, star: &StarSummary, scratch: &Scratch| {
                    // Most stars' spheres are far from every left-out box.
                    let near = |m: &Aabb| {
                        (0..3).all(|k| {
                            star.sphere_lo[k] - slack <= m[1][k]
                                && star.sphere_hi[k] + slack >= m[0][k]
                        })
                    };
                    if !missing.iter().any(near) {
                        return None;
                    }
                    let mut inside = Vec::new();
                    let own = weight(names[i as usize]);
                    for (c, r) in voronoi.star_spheres(i, scratch) {
                        let power = r * r - own;
                        let radius = |w: f64| (power + w).max(0.0).sqrt();
                        let farthest = radius(heaviest);
                        for m in &missing {
                            if distance(&c, m) > farthest + slack {
                                continue;
                            }
                            let reach = [
                                [0, 1, 2].map(|k| (c[k] - farthest - slack).max(m[0][k])),
                                [0, 1, 2].map(|k| (c[k] + farthest + slack).min(m[1][k])),
                            ];
                            bins.each_in(points, &reach, &c, farthest + slack, |j| {
                                if !present[j as usize]
                                    && norm2(&sub(&points[j as usize], &c)).sqrt()
                                        <= radius(weight(j)) + slack
                                {
                                    inside.push(j);
                                }
                            });
                        }
                    }
                    (!inside.is_empty()).then_some(inside)
                };
                pieces(&voronoi, &pending, keep, reject)
            };
            all.extend(made);
            if failed.is_empty() {
                return Ok(all);
            }
            pending = failed.iter().map(|f| f.0).collect();
            let more: Vec<u32> = failed.into_iter().flat_map(|f| f.1).collect();
            self.add(dt, points, more)?;
        }
    }
}

/// The largest of `weights` (all are squared radii, so at least 0): how far
/// a sphere left out of a part could reach into its cells.
pub(crate) fn heaviest(weights: &[f64]) -> f64 {
    weights.iter().copied().fold(0.0, f64::max)
}

/// The parts of `bbox` outside `inner`, as (overlapping) boxes.
fn outside(bbox: Aabb, inner: Aabb) -> Vec<Aabb> {
    let mut boxes = Vec::new();
    for k in 0..3 {
        if inner[0][k] > bbox[0][k] {
            let mut b = bbox;
            b[1][k] = inner[0][k];
            boxes.push(b);
        }
        if inner[1][k] < bbox[1][k] {
            let mut b = bbox;
            b[0][k] = inner[1][k];
            boxes.push(b);
        }
    }
    boxes
}

/// Distance from `p` to the box `b`.
fn distance(p: &Vec3, b: &Aabb) -> f64 {
    (0..3)
        .map(|k| (b[0][k] - p[k]).max(p[k] - b[1][k]).max(0.0).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Splits the points of `bbox` into `count` boxes (at most one per point) by
/// cutting boxes across their longest side, at the quantile that shares the
/// points in proportion to the parts on either side (the quantile of an
/// evenly spaced sample of at most [`CUT_SAMPLE`] of them): each box with
/// its points, in Hilbert order. The points are split by a stable pass, so
/// each box's stay in index order and are read in memory order.
pub(crate) fn halves(points: &[Vec3], bbox: Aabb, count: usize) -> Vec<(Aabb, Vec<u32>)> {
    fn cut(points: &[Vec3], own: Aabb, names: Vec<u32>, count: usize) -> Vec<(Aabb, Vec<u32>)> {
        if count <= 1 {
            return vec![(own, names)];
        }
        let axis = (0..3)
            .max_by(|&a, &b| (own[1][a] - own[0][a]).total_cmp(&(own[1][b] - own[0][b])))
            .unwrap();
        let key = |i: u32| (points[i as usize][axis], i);
        let lower = count / 2;
        let step = names.len().div_ceil(CUT_SAMPLE).max(1);
        let mut sample: Vec<u32> = names.iter().step_by(step).copied().collect();
        let at = (sample.len() * lower / count).min(sample.len() - 1);
        sample.select_nth_unstable_by(at, |&a, &b| key(a).partial_cmp(&key(b)).unwrap());
        let pivot = key(sample[at]);
        let (below_names, above_names): (Vec<u32>, Vec<u32>) =
            names.into_iter().partition(|&i| key(i) < pivot);
        let (mut below, mut above) = (own, own);
        below[1][axis] = pivot.0;
        above[0][axis] = pivot.0;
        let (mut first, second) = rayon::join(
            || cut(points, below, below_names, lower),
            || cut(points, above, above_names, count - lower),
        );
        first.extend(second);
        first
    }
    let count = count.clamp(1, points.len().max(1));
    let parts = cut(points, bbox, (0..points.len() as u32).collect(), count);
    // Along a Hilbert curve: neighbours in space become neighbours in the
    // triangulation's arrays.
    parts
        .into_par_iter()
        .map(|(own, names)| {
            let coords: Vec<Vec3> = names.iter().map(|&i| points[i as usize]).collect();
            let mut order = hilbert_order(&coords);
            for k in &mut order {
                *k = names[*k as usize];
            }
            (own, order)
        })
        .collect()
}

/// Every point on the convex hull of `points` (its vertices, and the points
/// on its edges and faces), in index order; `None` when they do not span a
/// solid (the set is flat).
///
/// A point with another point strictly beyond it in each of the eight open
/// octants around it is not on the hull: a supporting plane through it
/// would have, in the octant of its normal's signs, a point strictly on its
/// outer side. Whole bins are cleared at once when a non-empty bin lies
/// strictly beyond them in every octant (bin indices are monotone in the
/// coordinates); a point of the other bins is cleared when its 27
/// neighbouring bins hold a point in each octant the bins left open. The
/// remaining candidates (near the faces of the bounding box) hold the hull,
/// so the hull points of their triangulation are those of the whole set.
pub(crate) fn hull_points(points: &[Vec3], bins: &Bins) -> Option<Vec<u32>> {
    let beyond = bins.octants_beyond();
    let candidates: Vec<u32> = (0..beyond.len())
        .into_par_iter()
        .flat_map_iter(|b| {
            let open = !beyond[b];
            let own: &[u32] = if open == 0 { &[] } else { bins.items_of(b) };
            let near = if own.is_empty() {
                Vec::new()
            } else {
                bins.around(b)
            };
            let crowded =
                near.iter().map(|&n| bins.items_of(n).len()).sum::<usize>() > OCTANT_SEARCH_MOST;
            own.iter().copied().filter(move |&i| {
                if crowded {
                    return true;
                }
                let p = &points[i as usize];
                let mut seen = 0u8;
                // Cleared once every open octant holds a point (checked
                // bin by bin).
                !near.iter().any(|&n| {
                    for &j in bins.items_of(n) {
                        let q = &points[j as usize];
                        if (0..3).all(|k| q[k] != p[k]) {
                            let octant = usize::from(q[0] > p[0])
                                | usize::from(q[1] > p[1]) << 1
                                | usize::from(q[2] > p[2]) << 2;
                            seen |= 1 << octant;
                        }
                    }
                    open & !seen == 0
                })
            })
        })
        .collect();
    let coords: Vec<Vec3> = candidates.iter().map(|&i| points[i as usize]).collect();
    let dt = Delaunay3::new(coords).ok()?;
    let mesh = dt.mesh();
    let mut hull: Vec<u32> = mesh
        .live_cells()
        .filter(|&c| mesh.is_infinite(c))
        .flat_map(|c| {
            let v = mesh.vertices(c);
            [v[0], v[1], v[2]]
        })
        .map(|v| candidates[v as usize])
        .collect();
    hull.sort_unstable();
    hull.dedup();
    Some(hull)
}

/// A duplicate found in a part, named by the points' own indices.
fn renamed(first: usize, second: usize, at: Vec3, names: &[u32]) -> VoronoiError {
    let (a, b) = (names[first] as usize, names[second] as usize);
    DelaunayError::Duplicate {
        first: a.min(b),
        second: a.max(b),
        at,
    }
    .into()
}

/// The points sorted into a grid of boxes about two spacings wide.
pub(crate) struct Bins {
    origin: Vec3,
    dims: [usize; 3],
    width: [f64; 3],
    /// Points of bin b are `items[starts[b]..starts[b + 1]]`.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// Bound on how far a point can lie outside its bin's computed box:
    /// a few ulps of the largest coordinate (the bin index and the bin's
    /// bounds are both rounded).
    fuzz: f64,
}

impl Bins {
    pub(crate) fn new(points: &[Vec3], bbox: Aabb, spacing: f64) -> Bins {
        let extent = [0, 1, 2].map(|k| bbox[1][k] - bbox[0][k]);
        let dims = extent.map(|e| ((e / (2.0 * spacing)) as usize).clamp(1, 1 << 10));
        let width = [0, 1, 2].map(|k| extent[k] / dims[k] as f64);
        let mut bins = Bins {
            origin: bbox[0],
            dims,
            width,
            starts: vec![0; dims[0] * dims[1] * dims[2] + 1],
            items: vec![0; points.len()],
            fuzz: 16.0
                * f64::EPSILON
                * (0..3)
                    .map(|k| bbox[0][k].abs().max(bbox[1][k].abs()))
                    .fold(0.0, f64::max),
        };
        let of: Vec<usize> = points.iter().map(|p| bins.bin(p)).collect();
        for &b in &of {
            bins.starts[b + 1] += 1;
        }
        for b in 1..bins.starts.len() {
            bins.starts[b] += bins.starts[b - 1];
        }
        let mut next = bins.starts.clone();
        for (i, &b) in of.iter().enumerate() {
            bins.items[next[b] as usize] = i as u32;
            next[b] += 1;
        }
        bins
    }

    fn axis(&self, k: usize, x: f64) -> usize {
        let t = ((x - self.origin[k]) / self.width[k]).floor();
        (t.max(0.0) as usize).min(self.dims[k] - 1)
    }

    fn bin(&self, p: &Vec3) -> usize {
        let c = [0, 1, 2].map(|k| self.axis(k, p[k]));
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The points of bin `b`.
    fn items_of(&self, b: usize) -> &[u32] {
        &self.items[self.starts[b] as usize..self.starts[b + 1] as usize]
    }

    /// Bin `b` and its neighbours (up to 27).
    fn around(&self, b: usize) -> Vec<usize> {
        let [nx, ny, nz] = self.dims;
        let (x, y, z) = (b / (ny * nz), (b / nz) % ny, b % nz);
        let span = |c: usize, n: usize| c.saturating_sub(1)..=(c + 1).min(n - 1);
        let mut out = Vec::with_capacity(27);
        for a in span(x, nx) {
            for c in span(y, ny) {
                for d in span(z, nz) {
                    out.push((a * ny + c) * nz + d);
                }
            }
        }
        out
    }

    /// Per bin, bit s (s = sx + 2 sy + 4 sz, 1 for the upper side of an
    /// axis) set when a non-empty bin lies strictly beyond it on every axis
    /// in octant s.
    fn octants_beyond(&self) -> Vec<u8> {
        let [nx, ny, nz] = self.dims;
        let stride = [ny * nz, nz, 1];
        let size = [nx, ny, nz];
        // First whether a non-empty bin lies beyond or level on every axis.
        let mut reach: Vec<u8> = (0..nx * ny * nz)
            .map(|b| if self.items_of(b).is_empty() { 0 } else { 0xff })
            .collect();
        for k in 0..3 {
            let upper: u8 = (0..8u8)
                .filter(|s| s >> k & 1 == 1)
                .fold(0, |m, s| m | 1 << s);
            for b in (0..reach.len()).rev() {
                if (b / stride[k]) % size[k] + 1 < size[k] {
                    reach[b] |= reach[b + stride[k]] & upper;
                }
            }
            for b in 0..reach.len() {
                if (b / stride[k]) % size[k] > 0 {
                    reach[b] |= reach[b - stride[k]] & !upper;
                }
            }
        }
        // Strictly beyond: the reach of the diagonal neighbour.
        (0..reach.len())
            .map(|b| {
                let at = [b / stride[0], (b / stride[1]) % ny, b % nz];
                (0..8u8).fold(0, |bits, s| {
                    let mut next = 0;
                    for k in 0..3 {
                        let c = if s >> k & 1 == 1 {
                            at[k] + 1
                        } else {
                            at[k].wrapping_sub(1)
                        };
                        if c >= size[k] {
                            return bits;
                        }
                        next += c * stride[k];
                    }
                    bits | (reach[next] & 1 << s)
                })
            })
            .collect()
    }

    /// Calls `found(i)` for each point i in the closed box `b`.
    pub(crate) fn each_in_box(&self, points: &[Vec3], b: &Aabb, found: impl FnMut(u32)) {
        self.each_in(points, b, &b[0], f64::INFINITY, found);
    }

    /// Calls `found(i)` for each point i in the closed box `b` whose bin
    /// comes within `reach` of `centre` (every bin when `reach` is
    /// infinite), so at least every such point within `reach` of it. Only
    /// the bins that do are visited, column by column: the spheres of flat
    /// tetrahedra at the hull are huge, and the part of them inside the
    /// points' box a thin cap, which a margin of a bin's width around the
    /// sphere would turn into a slab across the whole box. Every point
    /// lies in the grid's box (the bins are built on the points' bounding
    /// box), so a point is outside its bin's box by rounding alone.
    fn each_in(
        &self,
        points: &[Vec3],
        b: &Aabb,
        centre: &Vec3,
        reach: f64,
        mut found: impl FnMut(u32),
    ) {
        let first = [0, 1, 2].map(|k| self.axis(k, b[0][k]));
        let last = [0, 1, 2].map(|k| self.axis(k, b[1][k]));
        // Squared distance from the centre to bin slab `at` of axis k.
        let gap2 = |k: usize, at: usize| {
            let lo = self.origin[k] + at as f64 * self.width[k];
            let hi = lo + self.width[k];
            let d = (lo - centre[k]).max(centre[k] - hi).max(0.0);
            d * d
        };
        // The bins of axis k within `r` of the centre, inside `first..=last`.
        let span = |k: usize, r2: f64| {
            let r = r2.sqrt();
            let lo = self.axis(k, centre[k] - r).max(first[k]);
            let hi = self.axis(k, centre[k] + r).min(last[k]);
            lo..=hi
        };
        // The squared gaps below are rounded to a few ulps of reach^2.
        let reach = reach * (1.0 + 16.0 * f64::EPSILON) + self.fuzz;
        let r2 = reach * reach;
        for x in span(0, r2) {
            let rx2 = r2 - gap2(0, x);
            if !(rx2 >= 0.0) {
                continue;
            }
            for y in span(1, rx2) {
                let ry2 = rx2 - gap2(1, y);
                if !(ry2 >= 0.0) {
                    continue;
                }
                for z in span(2, ry2) {
                    if !(ry2 - gap2(2, z) >= 0.0) {
                        continue;
                    }
                    let bin = (x * self.dims[1] + y) * self.dims[2] + z;
                    for &i in self.items_of(bin) {
                        let p = &points[i as usize];
                        if (0..3).all(|k| p[k] >= b[0][k] && p[k] <= b[1][k]) {
                            found(i);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::INFINITE;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Cells by parts against one triangulation: the same to the last bit
    /// (each cell is computed in a canonical order, whichever triangulation
    /// holds it).
    fn agree(points: Vec<Vec3>) {
        let dt = Delaunay3::new(points.clone()).unwrap();
        let whole = CellTable::new(&Voronoi3::new(&dt), Keep::Areas);
        let parts = cells_by_parts(points, Arithmetic::Exact, Keep::Areas, &mut |_| {}).unwrap();
        assert_eq!(whole.to_cells(), parts.to_cells());
    }

    /// The octant filter keeps every point on the hull: the hull points are
    /// those of one triangulation of all points, on a random cloud, a
    /// lattice (flat faces full of points) and points on a sphere (all on
    /// the hull).
    #[test]
    fn hull_points_are_those_of_one_triangulation() {
        let mut rng = ChaCha8Rng::seed_from_u64(24);
        let cloud: Vec<Vec3> = (0..20_000)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect();
        let lattice = crate::lattice::Cubic::FaceCentred.block(12, 1.0);
        let sphere: Vec<Vec3> = (0..3000)
            .map(|_| {
                let v: Vec3 = [0.0; 3].map(|_: f64| rng.random::<f64>() - 0.5);
                let r = norm2(&v).sqrt();
                v.map(|x| x / r)
            })
            .collect();
        for points in [cloud, lattice, sphere] {
            let dt = Delaunay3::new(points.clone()).unwrap();
            let mesh = dt.mesh();
            let mut expected: Vec<u32> = mesh
                .live_cells()
                .filter(|&c| mesh.vertices(c).contains(&INFINITE))
                .flat_map(|c| mesh.vertices(c))
                .filter(|&v| v != INFINITE)
                .collect();
            expected.sort_unstable();
            expected.dedup();
            let bbox = bounding_box(&points);
            let volume: f64 = (0..3).map(|k| bbox[1][k] - bbox[0][k]).product();
            let bins = Bins::new(&points, bbox, (volume / points.len() as f64).cbrt());
            assert_eq!(hull_points(&points, &bins).unwrap(), expected);
        }
    }

    /// The sphere search finds every point of a box within the reach of
    /// the centre, against brute force: points on the bins' boundaries and
    /// the box's faces, far-off coordinates, and huge spheres centred far
    /// outside whose cap just grazes the points (as at a hull).
    #[test]
    fn the_sphere_search_misses_no_point() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        for offset in [0.0, 1e6] {
            let mut points: Vec<Vec3> = (0..3000)
                .map(|_| [0, 1, 2].map(|_| offset + 10.0 * rng.random::<f64>()))
                .collect();
            // On the corners of bins of width 2 (spacing 1 below), from
            // offset to offset + 10.
            let corners = 216;
            points.extend(
                (0..corners).map(|k| [k % 6, k / 6 % 6, k / 36].map(|m| offset + (2 * m) as f64)),
            );
            let bbox = bounding_box(&points);
            let bins = Bins::new(&points, bbox, 1.0);
            for trial in 0..600 {
                let (centre, r) = if trial % 2 == 0 {
                    // A sphere, small or huge, through a bin's corner, from
                    // the side where that corner is the bin's nearest point.
                    let p = points[points.len() - 1 - rng.random_range(0..corners)];
                    let u = [0, 1, 2].map(|_| -0.1 - rng.random::<f64>());
                    let n = norm2(&u).sqrt();
                    let d = if trial % 4 == 0 { 1e4 } else { 3.0 };
                    let c = [0, 1, 2].map(|k| p[k] + d * u[k] / n);
                    (c, norm2(&sub(&p, &c)).sqrt())
                } else {
                    let c = [0, 1, 2].map(|_| offset + 12.0 * rng.random::<f64>() - 1.0);
                    (c, 3.0 * rng.random::<f64>())
                };
                let lo = [0, 1, 2].map(|_| offset + 10.0 * rng.random::<f64>() - 1.0);
                let b = [lo, lo.map(|x| x + 6.0)];
                let inside = |p: &Vec3| {
                    (0..3).all(|k| p[k] >= b[0][k] && p[k] <= b[1][k])
                        && norm2(&sub(p, &centre)).sqrt() <= r
                };
                let mut found = Vec::new();
                bins.each_in(&points, &b, &centre, r, |i| {
                    if inside(&points[i as usize]) {
                        found.push(i);
                    }
                });
                found.sort_unstable();
                let expected: Vec<u32> = (0..points.len() as u32)
                    .filter(|&i| inside(&points[i as usize]))
                    .collect();
                assert_eq!(found, expected, "trial {trial}, offset {offset}");
            }
        }
    }

    /// Any number of parts, down to a handful of points each, gives the
    /// cells of one triangulation.
    #[test]
    fn any_number_of_parts_gives_the_same_cells() {
        let mut rng = ChaCha8Rng::seed_from_u64(25);
        let points: Vec<Vec3> = (0..4000)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect();
        let dt = Delaunay3::new(points.clone()).unwrap();
        let whole = CellTable::new(&Voronoi3::new(&dt), Keep::Areas).to_cells();
        for count in [3, 7, 64] {
            let partition = Partition::new(&points, count).unwrap();
            assert_eq!(partition.len(), count);
            let mut all = Vec::new();
            for k in 0..count {
                all.extend(
                    partition
                        .cells(k, Arithmetic::Exact, Keep::Areas)
                        .unwrap()
                        .into_pieces(),
                );
            }
            assert_eq!(
                CellTable::from_pieces(points.len(), all, Keep::Areas).to_cells(),
                whole
            );
        }
    }

    /// Laguerre cells in parts are those of one regular triangulation when
    /// a heavy sphere outside a part's padded box cuts into its cells: the
    /// part's search reaches as far as the heaviest sphere of the set could,
    /// not only its own.
    #[test]
    fn a_heavy_sphere_beyond_the_margin_is_found() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let mut points: Vec<Vec3> = (0..4000)
            .map(|_| [0; 3].map(|_| 16.0 * rng.random::<f64>()))
            .collect();
        let mut weights: Vec<f64> = (0..4000).map(|_| 0.01 * rng.random::<f64>()).collect();
        // Radius 6 at 14 on every axis, outside the padded box of the part
        // below the cut at 8 (a margin of 2.5, whichever axis is cut): its
        // power cell reaches to about 8 along the axis, into that part's
        // own cells.
        points.push([14.0; 3]);
        weights.push(36.0);
        let dt = Delaunay3::regular(points.clone(), weights.clone()).unwrap();
        let whole = CellTable::new(&Voronoi3::new(&dt), Keep::Areas).to_cells();
        let partition = Partition::new(&points, 2).unwrap().with_weights(&weights);
        let margin = PART_MARGIN * partition.spacing;
        assert!(partition
            .parts
            .iter()
            .any(|(b, _)| (0..3).any(|k| b[1][k] + margin < 14.0)));
        let mut all = Vec::new();
        for k in 0..2 {
            let part = partition.cells(k, Arithmetic::Exact, Keep::Areas).unwrap();
            all.extend(part.into_pieces());
        }
        let parts = CellTable::from_pieces(points.len(), all, Keep::Areas).to_cells();
        let differ = (0..points.len()).find(|&i| parts[i] != whole[i]);
        assert_eq!(differ, None);
    }

    #[test]
    fn parts_are_eighths_once_large_and_bounded_in_size() {
        assert_eq!(parts_for(PARTS_FROM - 1), 1);
        assert_eq!(parts_for(100_000), 2);
        assert_eq!(parts_for(300_000), 4);
        assert_eq!(parts_for(1_000_000), 8);
        assert_eq!(parts_for(10_000_000), 8);
        assert_eq!(parts_for(100_000_000), 64);
        for n in [PARTS_FROM, 123_457, 999_999, 33_554_433] {
            let count = parts_for(n);
            assert!(count.is_power_of_two() && n.div_ceil(count) <= PART_POINTS);
        }
    }

    #[test]
    fn parts_agree_with_one_triangulation() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let points: Vec<Vec3> = (0..PARTS_FROM + 1000)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect();
        agree(points);
    }

    #[test]
    fn parts_agree_on_a_lattice_and_a_stretched_cloud() {
        // A cubic lattice: cospherical everywhere, the median cut on a plane
        // of points, the hull faces flat.
        let mut lattice = Vec::new();
        for i in 0..40 {
            for j in 0..40 {
                for k in 0..35 {
                    lattice.push([i as f64, j as f64, k as f64]);
                }
            }
        }
        agree(lattice);
        // Long and thin, denser at one end: large spheres near the cut.
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let cloud: Vec<Vec3> = (0..PARTS_FROM + 5000)
            .map(|_| {
                let t: f64 = rng.random();
                [100.0 * t * t, rng.random(), rng.random()]
            })
            .collect();
        agree(cloud);
    }

    #[test]
    fn duplicates_across_parts_are_named() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let mut points: Vec<Vec3> = (0..PARTS_FROM + 10)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect();
        // Two points on either side of the median in x, one made equal to the
        // other.
        let mut by_x: Vec<usize> = (0..points.len()).collect();
        by_x.sort_by(|&a, &b| points[a][0].total_cmp(&points[b][0]));
        let (a, b) = (by_x[points.len() / 2 - 1], by_x[points.len() / 2 + 1]);
        points[b] = points[a];
        let e = cells_by_parts(points, Arithmetic::Exact, Keep::Neighbours, &mut |_| {})
            .err()
            .unwrap();
        let message = e.to_string();
        assert!(
            message.contains(&format!("points {} and {}", a.min(b), a.max(b))),
            "{message}"
        );
    }
}
