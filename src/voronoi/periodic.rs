//! Voronoi cells of points in a periodic box of sides L = (Lx, Ly, Lz).
//!
//! The points are wrapped into [0, L) and surrounded by ghost images: every
//! periodic image that falls in the padded box [-w, L + w). A cell of the
//! triangulation of points and ghosts whose circumsphere lies inside the padded
//! box is a cell of the periodic Delaunay triangulation: its sphere is empty
//! of the ghosts, and every image that could lie in it is a ghost. So once all
//! cells around an original point pass that test, its Voronoi cell is exactly
//! the periodic one. The same holds for any region in which every image has
//! been added. Points that fail get, for a few rounds, every image in a box
//! around their stars' spheres (such boxes then count as regions); after
//! that, a wider margin everywhere. New images go into the same triangulation
//! (the perturbed Delaunay triangulation does not depend on insertion order)
//! and only the failed points are looked at again.
//!
//! Large sets are cut into boxes (as in [`parts`](super::parts)), each
//! triangulated in parallel with its own points and every image within the
//! margin of its box; the argument above holds box by box.

use super::cells::{Cell, Scratch, StarSummary, Voronoi3};
use super::parts::{halves, heaviest, in_batches, parts_for, Aabb, Bins, PartCells};
use super::table::{pieces, CellTable, Keep};
use super::VoronoiError;
use crate::delaunay::{Delaunay3, DelaunayError};
use crate::geom::hilbert::hilbert_order;
use crate::geom::predicates::Arithmetic;
use crate::geom::vector::Vec3;
use crate::voronoi::tuning::{CONTAINMENT_SLACK, FIRST_MARGIN, LOCAL_ROUNDS, ROUNDED_GHOST_AREA};
use std::collections::HashSet;

/// Cells of a periodic point set.
#[derive(Clone, Debug)]
pub struct PeriodicCells {
    /// The points as wrapped into the box.
    pub points: Vec<[f64; 3]>,
    pub sides: [f64; 3],
    /// Cells of the points; facets name the original index of the neighbour.
    pub cells: Vec<Cell>,
    /// Final margin of ghost images around the box.
    pub margin: f64,
    /// Ghost images in the final triangulation.
    pub ghosts: usize,
    /// Rounds that added images only around incomplete cells.
    pub local_rounds: usize,
}

/// Wraps `x` into [0, side).
pub fn wrap(x: f64, side: f64) -> f64 {
    let w = x.rem_euclid(side);
    if w >= side {
        0.0
    } else {
        w
    }
}

/// The periodic Voronoi cells of `points` in the cube [0, side)^3.
pub fn periodic_cells(points: &[[f64; 3]], side: f64) -> Result<PeriodicCells, VoronoiError> {
    periodic_cells_with(points, [side; 3], Arithmetic::Exact)
}

/// The periodic Voronoi cells of `points` in the box [0, sides), on the
/// signs of the chosen arithmetic.
pub fn periodic_cells_with(
    points: &[[f64; 3]],
    sides: [f64; 3],
    arithmetic: Arithmetic,
) -> Result<PeriodicCells, VoronoiError> {
    let count = parts_for(points.len());
    periodic_cells_in(points, sides, arithmetic, FIRST_MARGIN, count)
}

/// [`periodic_cells_with`] from a first margin of `first_margin` spacings,
/// the box cut into `count` parts.
fn periodic_cells_in(
    points: &[[f64; 3]],
    sides: [f64; 3],
    arithmetic: Arithmetic,
    first_margin: f64,
    count: usize,
) -> Result<PeriodicCells, VoronoiError> {
    let t = periodic_table_in(
        points.to_vec(),
        None,
        sides,
        arithmetic,
        first_margin,
        count,
        Keep::Areas,
    )?;
    Ok(PeriodicCells {
        cells: t.table.to_cells(),
        points: t.points,
        sides,
        margin: t.margin,
        ghosts: t.ghosts,
        local_rounds: t.local_rounds,
    })
}

/// The periodic cells of `points` in the box [0, sides) as a flat table
/// (what `vorocage voronoi --box` writes), keeping what `keep` says: the
/// cells of [`periodic_cells_with`] in a fraction of the memory.
pub fn periodic_table(
    points: Vec<[f64; 3]>,
    sides: [f64; 3],
    arithmetic: Arithmetic,
    keep: Keep,
) -> Result<CellTable, VoronoiError> {
    let count = parts_for(points.len());
    Ok(periodic_table_in(points, None, sides, arithmetic, FIRST_MARGIN, count, keep)?.table)
}

/// The periodic Laguerre cells of spheres at `points` with weights
/// `weights` (w = r^2) in the box [0, sides), as a table.
pub(crate) fn periodic_laguerre_table(
    points: Vec<[f64; 3]>,
    weights: Vec<f64>,
    sides: [f64; 3],
    keep: Keep,
) -> Result<CellTable, VoronoiError> {
    let count = parts_for(points.len());
    let t = periodic_table_in(
        points,
        Some(weights),
        sides,
        Arithmetic::Exact,
        FIRST_MARGIN,
        count,
        keep,
    )?;
    Ok(t.table)
}

/// The cells of [`periodic_cells_in`] as a table (Laguerre cells with
/// `weights`), keeping what `keep` says.
fn periodic_table_in(
    points: Vec<[f64; 3]>,
    weights: Option<Vec<f64>>,
    sides: [f64; 3],
    arithmetic: Arithmetic,
    first_margin: f64,
    count: usize,
    keep: Keep,
) -> Result<PeriodicTable, VoronoiError> {
    let n = points.len();
    let mut partition = PeriodicPartition::new(points, sides, count)?.first_margin(first_margin);
    if let Some(w) = weights {
        partition = partition.with_weights(w);
    }
    let (mut margin, mut ghosts, mut local_rounds) = (0.0f64, 0, 0);
    let mut all = Vec::new();
    let cells = |k| partition.cells(k, arithmetic, keep);
    in_batches(partition.len(), cells, |part: PeriodicPart| {
        all.extend(part.cells.into_pieces());
        margin = margin.max(part.margin);
        ghosts += part.ghosts;
        local_rounds = local_rounds.max(part.local_rounds);
        Ok::<(), VoronoiError>(())
    })?;
    Ok(PeriodicTable {
        table: CellTable::from_pieces(n, all, keep),
        points: partition.wrapped,
        margin,
        ghosts,
        local_rounds,
    })
}

/// A periodic point set, wrapped into its box and cut into parts whose
/// cells are computed part by part (as [`Partition`](super::parts::Partition)
/// does for free points).
pub struct PeriodicPartition {
    wrapped: Vec<Vec3>,
    sides: [f64; 3],
    /// Per part: its box and its own points (Hilbert order).
    parts: Vec<(Aabb, Vec<u32>)>,
    bins: Bins,
    spacing: f64,
    first_margin: f64,
    /// Each point's weight, for Laguerre cells (none: Voronoi cells).
    weights: Option<Vec<f64>>,
    /// The largest weight (0 without weights).
    heaviest: f64,
    /// Whether some image one box away is a rounded translate: then every
    /// part decides zero facets by [`ROUNDED_GHOST_AREA`] (see
    /// [`rounds_an_image`]).
    rounded: bool,
}

/// The cells of one part of a periodic set, with how they were completed.
pub struct PeriodicPart {
    pub cells: PartCells,
    /// Final margin of ghost images around the part's box.
    pub margin: f64,
    /// Vertices of the part's triangulation besides its own points.
    pub ghosts: usize,
    /// Rounds that added images only around incomplete cells.
    pub local_rounds: usize,
}

impl PeriodicPartition {
    /// `points` wrapped into the box [0, sides) and cut into `count` parts
    /// (at most one per point). Refused for a bad box or a coordinate that
    /// is not finite.
    pub fn new(
        mut points: Vec<Vec3>,
        sides: [f64; 3],
        count: usize,
    ) -> Result<PeriodicPartition, VoronoiError> {
        for &side in &sides {
            super::check_box_length(side, false)?;
        }
        let n = points.len();
        if n == 0 {
            return Err(DelaunayError::TooFewPoints(0).into());
        }
        for (i, p) in points.iter().enumerate() {
            if p.iter().any(|x| !x.is_finite()) {
                return Err(DelaunayError::BadCoordinate {
                    index: i,
                    coords: *p,
                    problem: crate::geom::predicates::CoordinateProblem::NotFinite,
                }
                .into());
            }
        }
        for p in &mut points {
            *p = [0, 1, 2].map(|k| wrap(p[k], sides[k]));
        }
        let spacing = (sides[0] * sides[1] * sides[2] / n as f64).cbrt();
        let whole_box = [[0.0; 3], sides];
        Ok(PeriodicPartition {
            rounded: rounds_an_image(&points, sides),
            parts: halves(&points, whole_box, count),
            bins: Bins::new(&points, whole_box, spacing),
            wrapped: points,
            sides,
            spacing,
            first_margin: FIRST_MARGIN,
            weights: None,
            heaviest: 0.0,
        })
    }

    /// The same points weighted (w = r^2 for spheres): their Laguerre
    /// cells. The completeness argument holds with the spheres within
    /// which a point of the largest weight could cut a cell
    /// ([`StarSummary`]).
    pub fn with_weights(mut self, weights: Vec<f64>) -> Self {
        assert_eq!(weights.len(), self.wrapped.len(), "a weight per point");
        self.heaviest = heaviest(&weights);
        self.weights = Some(weights);
        self
    }

    /// The same, starting from a first margin of `spacings` mean spacings.
    fn first_margin(mut self, spacings: f64) -> Self {
        self.first_margin = spacings;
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
    ) -> Result<PeriodicPart, VoronoiError> {
        let (own_box, own) = &self.parts[k];
        part_cells(
            &self.wrapped,
            self.weights.as_deref(),
            self.heaviest,
            &self.bins,
            self.sides,
            *own_box,
            own,
            self.first_margin * self.spacing,
            self.spacing,
            self.rounded,
            arithmetic,
            keep,
        )
    }
}

/// Whether some point's image one box away along an axis is not the exact
/// translate. This decides the rule for zero facets for the whole set,
/// never part by part. A part's own images can all be exact when the set's
/// are not: a part at the box's origin corner only sees images p - L of
/// points p near L, which Sterbenz's lemma makes exact. With the exact rule
/// there, a real facet of area below [`ROUNDED_GHOST_AREA`] |d|^2 would be
/// kept from that part and dropped from the next: cells would then depend
/// on the cut, and a facet could be one-sided.
fn rounds_an_image(points: &[Vec3], sides: [f64; 3]) -> bool {
    points.iter().any(|p| {
        (0..3).any(|k| {
            [-1, 1].iter().any(|&s| {
                let image = p[k] + f64::from(s) * sides[k];
                !exact_translate(p[k], s, sides[k], image)
            })
        })
    })
}

/// The cells of a periodic set as a table, with what [`PeriodicCells`]
/// reports besides.
struct PeriodicTable {
    table: CellTable,
    points: Vec<Vec3>,
    margin: f64,
    ghosts: usize,
    local_rounds: usize,
}

/// The periodic cells of the points `own` (indices into `wrapped`), which
/// fill `own_box` inside the periodic box: the own points and every image
/// within `margin` of the box are triangulated and completed as the module
/// explains (keeping what `keep` says). Zero facets are decided
/// by area when the set's images are `rounded`, or once an image found
/// here is.
#[allow(clippy::too_many_arguments)]
#[expect(
    clippy::too_many_lines,
    reason = "one part's triangulation, its rounds of completion and its rows share their state; to be recut with the engine (issue 44)"
)]
fn part_cells(
    wrapped: &[Vec3],
    weights: Option<&[f64]>,
    heaviest: f64,
    bins: &Bins,
    sides: [f64; 3],
    own_box: Aabb,
    own: &[u32],
    mut margin: f64,
    spacing: f64,
    mut rounded: bool,
    arithmetic: Arithmetic,
    keep: Keep,
) -> Result<PeriodicPart, VoronoiError> {
    let padded = |m: f64| [own_box[0].map(|x| x - m), own_box[1].map(|x| x + m)];
    let mut is_own = vec![false; wrapped.len()];
    for &i in own {
        is_own[i as usize] = true;
    }
    // Own points first (vertex k is own[k]), then every other image.
    let mut origin_of: Vec<u32> = own.to_vec();
    let mut all: Vec<Vec3> = own.iter().map(|&i| wrapped[i as usize]).collect();
    let skip_own = |i: u32, shift: [i32; 3]| shift == [0; 3] && is_own[i as usize];
    let ghosts = images_near(
        wrapped,
        bins,
        sides,
        padded(margin),
        skip_own,
        &mut origin_of,
        &mut rounded,
    );
    // The ghosts along a Hilbert curve too.
    let order = hilbert_order(&ghosts);
    let ghost_origins = origin_of.split_off(own.len());
    all.extend(order.iter().map(|&k| ghosts[k as usize]));
    origin_of.extend(order.iter().map(|&k| ghost_origins[k as usize]));
    let weights_of = |origins: &[u32], w: &[f64]| -> Vec<f64> {
        origins.iter().map(|&o| w[o as usize]).collect()
    };
    let mut dt = match weights {
        Some(w) => Delaunay3::regular(all, weights_of(&origin_of, w)),
        None => Delaunay3::with_arithmetic(all, arithmetic),
    }
    .map_err(|e| rename(e, &origin_of))?;
    let mut done = Vec::new();
    let mut pending: Vec<u32> = (0..own.len() as u32).collect();
    // Boxes beyond the padded box in which every image has been added.
    let mut regions: Vec<Aabb> = Vec::new();
    let mut added: HashSet<(u32, [i32; 3])> = HashSet::new();
    let mut local_rounds = 0;
    loop {
        // The spheres reach as far as the set's heaviest point could cut.
        let voronoi = Voronoi3::named(&dt, &origin_of).heaviest(heaviest);
        // Cells made while every image is an exact translate keep the exact
        // rule: an image added later is not among their neighbours.
        let voronoi = match rounded {
            true => voronoi.zero_below(ROUNDED_GHOST_AREA),
            false => voronoi,
        };
        let slack = CONTAINMENT_SLACK * margin;
        let padded_now = padded(margin);
        // Each pending cell, when complete (its stars' spheres inside the
        // padded box or one fully populated region), computed in parallel;
        // otherwise the extent of its spheres.
        let reject = |_: u32, s: &StarSummary, _: &Scratch| {
            if s.volume.is_none() {
                // Images do not surround the point yet: widen everywhere.
                return Some([[f64::NEG_INFINITY; 3], [f64::INFINITY; 3]]);
            }
            let inside = |r: &Aabb| {
                (0..3)
                    .all(|k| s.sphere_lo[k] >= r[0][k] + slack && s.sphere_hi[k] <= r[1][k] - slack)
            };
            let complete = inside(&padded_now) || regions.iter().any(inside);
            (!complete).then_some([s.sphere_lo, s.sphere_hi])
        };
        let (made, left) = pieces(&voronoi, &pending, keep, reject);
        done.extend(made);
        let (still, failed): (Vec<u32>, Vec<Aabb>) = left.into_iter().unzip();
        pending = still;
        if pending.is_empty() {
            break;
        }
        // A few incomplete cells get the images around their spheres; many,
        // or spheres reaching far, a wider margin everywhere.
        let before = origin_of.len();
        let boxes: Option<Vec<Aabb>> = (local_rounds < LOCAL_ROUNDS)
            .then(|| {
                failed
                    .iter()
                    .map(|[lo, hi]| {
                        let grown = [0, 1, 2].map(|k| lo[k] - spacing);
                        let upper = [0, 1, 2].map(|k| hi[k] + spacing);
                        let fits = (0..3).all(|k| upper[k] - grown[k] < sides[k]);
                        fits.then_some([grown, upper])
                    })
                    .collect()
            })
            .flatten();
        let more = match boxes {
            Some(boxes) => {
                local_rounds += 1;
                let more = images_in_boxes(
                    wrapped,
                    bins,
                    sides,
                    padded_now,
                    &boxes,
                    &mut added,
                    &mut origin_of,
                    &mut rounded,
                );
                regions.extend(boxes);
                more
            }
            None => {
                let wider = 2.0 * margin;
                let more = images(
                    wrapped,
                    sides,
                    padded(wider),
                    Some(padded_now),
                    |i, shift| added.contains(&(i, shift)),
                    &mut origin_of,
                    &mut rounded,
                );
                margin = wider;
                more
            }
        };
        match weights {
            Some(w) => dt.extend_regular(&more, &weights_of(&origin_of[before..], w)),
            None => dt.extend(&more),
        }
        .map_err(|e| rename(e, &origin_of))?;
    }
    Ok(PeriodicPart {
        cells: PartCells::new(done, keep),
        margin,
        ghosts: origin_of.len() - own.len(),
        local_rounds,
    })
}

/// The images of `points` (shifts included, the zero shift too) in the box
/// `outer` but not in `inner`, leaving out those `skip` names; records the
/// original of each in `origin_of`, and sets `rounded` when an image
/// coordinate is not the exact translate.
fn images(
    points: &[[f64; 3]],
    sides: [f64; 3],
    outer: Aabb,
    inner: Option<Aabb>,
    skip: impl Fn(u32, [i32; 3]) -> bool,
    origin_of: &mut Vec<u32>,
    rounded: &mut bool,
) -> Vec<[f64; 3]> {
    // An image of p in [0, L) under shift s lies in [sL, (s + 1)L).
    let first = [0, 1, 2].map(|k| (outer[0][k] / sides[k]).floor() as i32);
    let last = [0, 1, 2].map(|k| (outer[1][k] / sides[k]).floor() as i32);
    let within = |q: &Vec3, b: &Aabb| (0..3).all(|k| q[k] >= b[0][k] && q[k] < b[1][k]);
    let mut out = Vec::new();
    // Per axis, the shifts that keep the coordinate in `outer`.
    let mut fits: [Vec<(i32, f64)>; 3] = Default::default();
    for (i, p) in points.iter().enumerate() {
        for k in 0..3 {
            fits[k].clear();
            for s in first[k]..=last[k] {
                let x = p[k] + s as f64 * sides[k];
                if x >= outer[0][k] && x < outer[1][k] {
                    fits[k].push((s, x));
                }
            }
        }
        for &(a, x) in &fits[0] {
            for &(b, y) in &fits[1] {
                for &(c, z) in &fits[2] {
                    let (shifts, q) = ([a, b, c], [x, y, z]);
                    if !inner.is_some_and(|r| within(&q, &r)) && !skip(i as u32, shifts) {
                        *rounded |= !exact_image(p, shifts, sides, &q);
                        out.push(q);
                        origin_of.push(i as u32);
                    }
                }
            }
        }
    }
    out
}

/// The images of `points` (shifts included, the zero shift too) in the box
/// `outer`, leaving out those `skip` names: those of [`images`] without an
/// inner box, found through the bins (a part's images are a small share of
/// all points). Recorded as [`images`] records them.
fn images_near(
    points: &[[f64; 3]],
    bins: &Bins,
    sides: [f64; 3],
    outer: Aabb,
    skip: impl Fn(u32, [i32; 3]) -> bool,
    origin_of: &mut Vec<u32>,
    rounded: &mut bool,
) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    let mut found = Vec::new();
    for (shift, piece) in translates(&outer, sides) {
        found.clear();
        bins.each_in_box(points, &piece, |i| found.push(i));
        found.sort_unstable();
        for &i in &found {
            let p = &points[i as usize];
            let q = [0, 1, 2].map(|k| p[k] + shift[k] as f64 * sides[k]);
            // The test of `images`, on the computed image.
            if (0..3).all(|k| q[k] >= outer[0][k] && q[k] < outer[1][k]) && !skip(i, shift) {
                *rounded |= !exact_image(p, shift, sides, &q);
                out.push(q);
                origin_of.push(i);
            }
        }
    }
    out
}

/// The box `b` as the translates of the primary box it overlaps: per shift,
/// the part of `b` moved back into the primary box, widened by far more
/// than the rounding of the shift.
fn translates(b: &Aabb, sides: [f64; 3]) -> Vec<([i32; 3], Aabb)> {
    let first = [0, 1, 2].map(|k| (b[0][k] / sides[k]).floor() as i32);
    let last = [0, 1, 2].map(|k| (b[1][k] / sides[k]).floor() as i32);
    let mut pieces = Vec::new();
    for x in first[0]..=last[0] {
        for y in first[1]..=last[1] {
            for z in first[2]..=last[2] {
                let shift = [x, y, z];
                let back = |p: &Vec3, out: f64| {
                    [0, 1, 2].map(|k| p[k] - shift[k] as f64 * sides[k] + out * 1e-9 * sides[k])
                };
                pieces.push((shift, [back(&b[0], -1.0), back(&b[1], 1.0)]));
            }
        }
    }
    pieces
}

/// The images of `points` in any of `boxes` that are neither in `padded`
/// (all present) nor in `added`; records them in `added` and `origin_of`
/// (see [`images`]). Each box is narrower than the periodic box.
#[allow(clippy::too_many_arguments)]
fn images_in_boxes(
    points: &[[f64; 3]],
    bins: &Bins,
    sides: [f64; 3],
    padded: Aabb,
    boxes: &[Aabb],
    added: &mut HashSet<(u32, [i32; 3])>,
    origin_of: &mut Vec<u32>,
    rounded: &mut bool,
) -> Vec<[f64; 3]> {
    let pieces: Vec<([i32; 3], Aabb)> = boxes.iter().flat_map(|b| translates(b, sides)).collect();
    let in_padded = |q: &Vec3| (0..3).all(|k| q[k] >= padded[0][k] && q[k] < padded[1][k]);
    let mut out = Vec::new();
    for (shift, piece) in &pieces {
        let mut found = Vec::new();
        bins.each_in_box(points, piece, |i| found.push(i));
        // Point order, so that the result does not depend on the bins.
        found.sort_unstable();
        for i in found {
            let p = &points[i as usize];
            let q = [0, 1, 2].map(|k| p[k] + shift[k] as f64 * sides[k]);
            if !in_padded(&q) && added.insert((i, *shift)) {
                *rounded |= !exact_image(p, *shift, sides, &q);
                out.push(q);
                origin_of.push(i);
            }
        }
    }
    out
}

/// Whether every coordinate of the image `q` of `p` is the exact translate.
fn exact_image(p: &Vec3, shifts: [i32; 3], sides: [f64; 3], q: &Vec3) -> bool {
    (0..3).all(|k| exact_translate(p[k], shifts[k], sides[k], q[k]))
}

/// Whether `sum`, the float result of x + k·side, is exact.
fn exact_translate(x: f64, k: i32, side: f64, sum: f64) -> bool {
    let shift = k as f64 * side;
    // The product's rounding error by fma, the sum's by Knuth's two-sum.
    let product_error = (k as f64).mul_add(side, -shift);
    let b = sum - x;
    let sum_error = (x - (sum - b)) + (shift - b);
    product_error == 0.0 && sum_error == 0.0
}

/// Names original points, not ghosts, in an error.
pub(super) fn rename(e: DelaunayError, origin_of: &[u32]) -> VoronoiError {
    match e {
        DelaunayError::Duplicate { first, second, at } => {
            let (a, b) = (origin_of[first] as usize, origin_of[second] as usize);
            DelaunayError::Duplicate {
                first: a.min(b),
                second: a.max(b),
                at,
            }
            .into()
        }
        DelaunayError::BadCoordinate {
            index,
            coords,
            problem,
        } => DelaunayError::BadCoordinate {
            index: origin_of[index] as usize,
            coords,
            problem,
        }
        .into(),
        other => other.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translates_on_a_binary_grid_are_exact() {
        assert!(exact_translate(0.25, 1, 4.0, 4.25));
        assert!(exact_translate(3.5, -2, 4.0, -4.5));
        let side = 3.899653203169012;
        let x = 0.5 * side;
        assert!(!exact_translate(x, 1, side, x + side) || (x + side) - side == x);
        // 1e-17 + 1 rounds to 1.
        assert!(!exact_translate(1e-17, 1, 1.0, 1e-17 + 1.0));
    }

    /// A thin first margin leaves many cells incomplete: they are completed
    /// by images around their spheres, then by wider margins, and the cells
    /// must be those of a margin wide enough from the start.
    #[test]
    fn completion_rounds_give_the_same_cells() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let sides = [9.0, 11.0, 10.0];
        let points: Vec<[f64; 3]> = (0..1000)
            .map(|_| [0, 1, 2].map(|k| rng.random::<f64>() * sides[k]))
            .collect();
        // Facets in neighbour order; sums may round differently when the
        // stars are walked from other cells.
        let sorted = |c: &Cell| {
            let mut f: Vec<(u32, f64)> = c.facets.iter().map(|f| (f.neighbour, f.area)).collect();
            f.sort_by(|a, b| a.partial_cmp(b).unwrap());
            f
        };
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1.0);
        let wide = periodic_cells_in(&points, sides, Arithmetic::Exact, 4.0, 1).unwrap();
        for first in [0.3, 1.0] {
            let thin = periodic_cells_in(&points, sides, Arithmetic::Exact, first, 1).unwrap();
            assert!(thin.ghosts < wide.ghosts);
            assert!(thin.local_rounds > 0, "first margin {first}");
            // The thinnest margin is also widened everywhere; 1.0 is not.
            let spacing = (990.0f64 / 1000.0).cbrt();
            assert_eq!(thin.margin > first * spacing * 1.5, first < 0.5);
            for (i, (a, b)) in thin.cells.iter().zip(&wide.cells).enumerate() {
                let (fa, fb) = (sorted(a), sorted(b));
                let same = close(a.volume.unwrap(), b.volume.unwrap())
                    && fa.len() == fb.len()
                    && fa
                        .iter()
                        .zip(&fb)
                        .all(|(x, y)| x.0 == y.0 && close(x.1, y.1));
                assert!(same, "first margin {first}, cell {i}: {a:?} vs {b:?}");
            }
        }
        let total: f64 = wide.cells.iter().map(|c| c.volume.unwrap()).sum();
        assert!((total / 990.0 - 1.0).abs() < 1e-12);
    }

    /// The box cut in two gives the cells of the whole box.
    #[test]
    fn parts_give_the_cells_of_the_whole_box() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let sides = [30.0, 40.0, 50.0];
        let points: Vec<[f64; 3]> = (0..crate::voronoi::tuning::PARTS_FROM)
            .map(|_| [0, 1, 2].map(|k| rng.random::<f64>() * sides[k]))
            .collect();
        let whole = periodic_cells_in(&points, sides, Arithmetic::Exact, FIRST_MARGIN, 1).unwrap();
        let parts = periodic_cells_in(&points, sides, Arithmetic::Exact, FIRST_MARGIN, 2).unwrap();
        // The same to the last bit: each cell is computed in a canonical
        // order, whichever triangulation holds it.
        assert_eq!(whole.cells, parts.cells);
        let total: f64 = parts.cells.iter().map(|c| c.volume.unwrap()).sum();
        assert!((total / 60000.0 - 1.0).abs() < 1e-12);
    }

    /// Random points in a box whose images are rounded, and around c an
    /// octahedron, cospherical but for one corner moved by `tilt`: the
    /// Delaunay edge across it has a facet of area of order tilt^2.
    fn tilted_octahedron(tilt: f64) -> (Vec<[f64; 3]>, f64) {
        use crate::geom::vector::{norm2, sub};
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        let (side, c) = (10.0, [1.5, 1.625, 1.75]);
        // Nothing else within 1 of c: the octahedron's sphere is empty.
        let mut points: Vec<[f64; 3]> = (0..2000)
            .map(|_| [0; 3].map(|_| rng.random::<f64>() * side))
            .filter(|p| norm2(&sub(p, &c)) > 1.0)
            .collect();
        for k in 0..6 {
            let mut p = c;
            p[k / 2] += if k % 2 == 0 { 0.5 } else { -0.5 };
            points.push(p);
        }
        // +x, +y and +z moved out by 1, 2 and 3 tilts: no five cospherical.
        let first = points.len() - 6;
        for k in 0..3 {
            points[first + 2 * k][k] += (k + 1) as f64 * tilt;
        }
        (points, side)
    }

    /// A real facet below the rounded images' threshold is decided alike
    /// in every part. The part at the box's origin, whose own images are all
    /// exact, drops it too, as the whole box does.
    #[test]
    fn a_tiny_facet_is_decided_alike_in_every_part() {
        let (points, side) = tilted_octahedron(1e-6);
        let (plus_x, minus_x) = (points.len() - 6, points.len() - 5);
        // Real: the exact rule of open space keeps it, of area 2e-12 |d|^2
        // (|d| = 1 + 1e-6).
        let dt = Delaunay3::new(points.clone()).unwrap();
        let open = Voronoi3::new(&dt).cells(&[plus_x as u32]);
        let tiny = open[0]
            .facets
            .iter()
            .find(|f| f.neighbour == minus_x as u32);
        assert!(tiny.is_some_and(|f| f.area > 1e-12 && f.area < ROUNDED_GHOST_AREA));
        let sides = [side; 3];
        assert!(rounds_an_image(&points, sides));
        let whole = periodic_cells_in(&points, sides, Arithmetic::Exact, FIRST_MARGIN, 1).unwrap();
        let cut = periodic_cells_in(&points, sides, Arithmetic::Exact, FIRST_MARGIN, 8).unwrap();
        let differ = (0..points.len()).find(|&i| whole.cells[i] != cut.cells[i]);
        assert_eq!(differ, None, "a cell differs between one part and eight");
        let neighbours = |i: usize| {
            whole.cells[i]
                .facets
                .iter()
                .map(|f| f.neighbour)
                .collect::<Vec<_>>()
        };
        assert!(!neighbours(plus_x).contains(&(minus_x as u32)));
        assert!(!neighbours(minus_x).contains(&(plus_x as u32)));
    }

    /// Laguerre cells in two parts are those of the whole box when a heavy
    /// sphere beyond a part's padded box (and its images) cuts into the
    /// part's cells.
    #[test]
    fn a_heavy_sphere_beyond_the_margin_is_found() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let side = 16.0;
        let mut points: Vec<[f64; 3]> = (0..4000)
            .map(|_| [0; 3].map(|_| side * rng.random::<f64>()))
            .collect();
        let mut weights: Vec<f64> = (0..4000).map(|_| 0.01 * rng.random::<f64>()).collect();
        // Radius 6 at 12 on every axis, its images at -4 and 28: beyond the
        // padded box [-2.5, 10.5) of the part below the cut at 8 (whichever
        // axis is cut), its power cell reaching to about 6 along the axis.
        points.push([12.0; 3]);
        weights.push(36.0);
        let cells = |count: usize| {
            let partition = PeriodicPartition::new(points.clone(), [side; 3], count)
                .unwrap()
                .with_weights(weights.clone());
            let mut all = Vec::new();
            for k in 0..partition.len() {
                let part = partition.cells(k, Arithmetic::Exact, Keep::Areas).unwrap();
                all.extend(part.cells.into_pieces());
            }
            CellTable::from_pieces(points.len(), all, Keep::Areas).to_cells()
        };
        let (whole, parts) = (cells(1), cells(2));
        let differ = (0..points.len()).find(|&i| whole[i] != parts[i]);
        assert_eq!(differ, None);
    }

    #[test]
    fn rounded_ghosts_leave_no_one_sided_facet() {
        let side = 3.899653203169012;
        let points: Vec<[f64; 3]> = [
            [0.0, 0.0, 0.0],
            [0.0, 0.5, 0.0],
            [0.5, 0.0, 0.0],
            [0.5, 0.0, 0.5],
            [0.5, 0.5, 0.0],
        ]
        .iter()
        .map(|p| p.map(|x| x * side))
        .collect();
        let result = periodic_cells(&points, side).unwrap();
        let facets: usize = result.cells.iter().map(|c| c.facets.len()).sum();
        assert_eq!(facets % 2, 0);
        assert!(result
            .cells
            .iter()
            .all(|c| c.facets.iter().all(|f| f.area > 1e-9)));
    }
}
