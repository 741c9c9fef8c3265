//! All cells of a large point set from independent triangulations of its
//! parts, built in parallel.
//!
//! The bounding box of the points is cut in two at the median of its longest
//! axis, and each half again, into [`PARTS`] boxes. Each part triangulates
//! its own points, then adds every other point within a margin of its box
//! (the padded box) and the convex-hull vertices of the other parts, so that
//! its hull is the hull of all points. Around an own point, a finite cell of
//! the part's triangulation is a cell of the whole Delaunay triangulation
//! when no left-out point lies in (or, to a slack above rounding, on) its
//! circumsphere; left-out points lie in the bounding box of all points
//! outside the padded box, so a sphere that misses that region passes at
//! once, and the few that reach it are checked against the left-out points
//! near them. Infinite cells are facets of the common hull. So an own point
//! whose finite cells all pass has exactly the cell the whole triangulation
//! gives it. A point that fails gets the left-out points found in its
//! spheres, and its cell is computed again, until it passes (each round
//! adds a point, so this ends).
//!
//! The parts are fixed by the points alone, not by the number of threads, so
//! results are the same on any number of threads; they agree with one
//! triangulation of all points up to the rounding of sums taken in another
//! order.

use super::cells::{Scratch, StarSummary, Voronoi3};
use super::table::{pieces, CellTable, Piece};
use super::VoronoiError;
use crate::delaunay::{Delaunay3, DelaunayError, INFINITE};
use crate::geom::hilbert::hilbert_order;
use crate::geom::predicates::Arithmetic;
use crate::geom::vector::{norm2, sub, Vec3};
use rayon::prelude::*;

/// Parts (a power of two): two keep both cores of a two-core machine busy,
/// and each further cut adds seam points to triangulate.
pub const PARTS: usize = 2;
/// Below this many points one triangulation is faster than the seams.
pub const PARTS_FROM: usize = 50_000;
/// Margin of the padded box, in mean spacings ((V / n)^(1/3)): random
/// points' Delaunay spheres rarely reach further than about two spacings.
const MARGIN: f64 = 2.5;
/// Conservative slack of the containment test, relative to the margin, to
/// cover rounding of the circumcentres.
const CONTAINMENT_SLACK: f64 = 1e-6;

pub(crate) type Aabb = [Vec3; 2];

/// All cells of `points` (facet areas only `with_areas`): by parts when
/// there are at least [`PARTS_FROM`] points, otherwise (or when a part is
/// degenerate, e.g. flat) from one triangulation. `phase("triangulate")` is
/// called when the triangulations are built (the parts' own points, and the
/// points that join them), before the cells.
pub fn cells_by_parts(
    points: Vec<Vec3>,
    arithmetic: Arithmetic,
    with_areas: bool,
    phase: &mut dyn FnMut(&str),
) -> Result<CellTable, VoronoiError> {
    let mut whole = |points: Vec<Vec3>| -> Result<CellTable, VoronoiError> {
        let dt = Delaunay3::with_arithmetic(points, arithmetic)?;
        phase("triangulate");
        Ok(CellTable::new(&Voronoi3::new(&dt), with_areas))
    };
    let n = points.len();
    let bbox = bounding_box(&points);
    let volume: f64 = (0..3).map(|k| bbox[1][k] - bbox[0][k]).product();
    if n < PARTS_FROM || !(volume > 0.0) || points.iter().flatten().any(|x| !x.is_finite()) {
        return whole(points);
    }
    let spacing = (volume / n as f64).cbrt();
    let margin = MARGIN * spacing;
    let mut parts = split(&points, bbox, PARTS);
    // Own points first, to learn each part's hull.
    let first: Vec<Result<Delaunay3, DelaunayError>> = parts
        .par_iter()
        .map(|part| {
            let own: Vec<Vec3> = part.names.iter().map(|&i| points[i as usize]).collect();
            Delaunay3::with_arithmetic(own, arithmetic)
        })
        .collect();
    let mut triangulations = Vec::new();
    for (part, result) in parts.iter().zip(first) {
        match result {
            Ok(dt) => triangulations.push(dt),
            Err(DelaunayError::Duplicate { first, second, at }) => {
                return Err(renamed(first, second, at, &part.names))
            }
            // A flat or tiny part: the whole set decides.
            Err(_) => return whole(points),
        }
    }
    let hulls: Vec<Vec<u32>> = parts
        .iter()
        .zip(&triangulations)
        .map(|(part, dt)| hull_vertices(dt, &part.names))
        .collect();
    let bins = Bins::new(&points, bbox, spacing);
    let paddings: Vec<Aabb> = parts
        .iter()
        .map(|part| {
            [
                part.own[0].map(|x| x - margin),
                part.own[1].map(|x| x + margin),
            ]
        })
        .collect();
    parts
        .par_iter_mut()
        .zip(triangulations.par_iter_mut())
        .enumerate()
        .map(|(p, (part, dt))| {
            let mut extra = Vec::new();
            bins.each_in_box(&points, &paddings[p], |i| extra.push(i));
            for (q, hull) in hulls.iter().enumerate() {
                if q != p {
                    extra.extend(hull);
                }
            }
            part.add(dt, &points, extra)
        })
        .collect::<Result<Vec<usize>, VoronoiError>>()?;
    phase("triangulate");
    let done: Vec<Result<Vec<Piece>, VoronoiError>> = parts
        .par_iter_mut()
        .zip(triangulations.par_iter_mut())
        .zip(&paddings)
        .map(|((part, dt), &padded)| {
            part.cells(dt, &points, &bins, bbox, padded, spacing, with_areas)
        })
        .collect();
    let mut all = Vec::new();
    for pieces in done {
        all.extend(pieces?);
    }
    Ok(CellTable::from_pieces(n, all, with_areas))
}

/// One part: its box and the points of its triangulation.
struct Part {
    /// The box this part's own points fill.
    own: Aabb,
    /// How many of `names` are own points (they come first).
    own_count: usize,
    /// Vertex v of the part's triangulation is point `names[v]`.
    names: Vec<u32>,
    /// Per point: whether it is in the triangulation.
    present: Vec<bool>,
}

impl Part {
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
        dt.extend(&coords).map_err(|e| match e {
            DelaunayError::Duplicate { first, second, at } => {
                renamed(first, second, at, &self.names)
            }
            other => other.into(),
        })?;
        Ok(candidates.len())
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
        with_areas: bool,
    ) -> Result<Vec<Piece>, VoronoiError> {
        let slack = CONTAINMENT_SLACK * MARGIN * spacing;
        let missing = outside(bbox, padded);
        let mut pending: Vec<u32> = (0..self.own_count as u32).collect();
        let mut all = Vec::new();
        loop {
            let (made, failed) = {
                let voronoi = Voronoi3::named(dt, &self.names);
                let present = &self.present;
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
                    for (c, r) in voronoi.star_spheres(i, scratch) {
                        for m in &missing {
                            if distance(&c, m) > r + slack {
                                continue;
                            }
                            let reach = [
                                [0, 1, 2].map(|k| (c[k] - r - slack).max(m[0][k])),
                                [0, 1, 2].map(|k| (c[k] + r + slack).min(m[1][k])),
                            ];
                            // Bins are pruned by distance with a wide margin
                            // (they are clamped at the grid's edges).
                            let near = |b: &Aabb| distance(&c, b) <= r + spacing;
                            bins.each_in(points, &reach, near, |j| {
                                if !present[j as usize]
                                    && norm2(&sub(&points[j as usize], &c)).sqrt() <= r + slack
                                {
                                    inside.push(j);
                                }
                            });
                        }
                    }
                    (!inside.is_empty()).then_some(inside)
                };
                pieces(
                    &voronoi,
                    &pending,
                    with_areas,
                    reject,
                )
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

/// Splits the points of `bbox` into `count` boxes (a power of two) by
/// halving boxes at the median of their longest side: each box with its
/// points, in Hilbert order.
pub(crate) fn halves(points: &[Vec3], bbox: Aabb, count: usize) -> Vec<(Aabb, Vec<u32>)> {
    let mut parts: Vec<(Aabb, Vec<u32>)> = vec![(bbox, (0..points.len() as u32).collect())];
    while parts.len() < count {
        parts = parts
            .into_iter()
            .flat_map(|(own, mut names)| {
                let axis = (0..3)
                    .max_by(|&a, &b| (own[1][a] - own[0][a]).total_cmp(&(own[1][b] - own[0][b])))
                    .unwrap();
                let key = |&i: &u32| (points[i as usize][axis], i);
                let half = names.len() / 2;
                names.select_nth_unstable_by(half, |a, b| key(a).partial_cmp(&key(b)).unwrap());
                let cut = points[names[half] as usize][axis];
                let upper = names.split_off(half);
                let (mut below, mut above) = (own, own);
                below[1][axis] = cut;
                above[0][axis] = cut;
                [(below, names), (above, upper)]
            })
            .collect();
    }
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

/// The parts of the points, each with its own points only.
fn split(points: &[Vec3], bbox: Aabb, count: usize) -> Vec<Part> {
    halves(points, bbox, count)
        .into_iter()
        .map(|(own, names)| {
            let mut present = vec![false; points.len()];
            for &i in &names {
                present[i as usize] = true;
            }
            Part {
                own,
                own_count: names.len(),
                names,
                present,
            }
        })
        .collect()
}

/// The points that are vertices of the triangulation's hull.
fn hull_vertices(dt: &Delaunay3, names: &[u32]) -> Vec<u32> {
    let mesh = dt.mesh();
    let mut hull: Vec<u32> = mesh
        .live_cells()
        .flat_map(|c| {
            let v = mesh.vertices(c);
            let infinite = v.contains(&INFINITE);
            v.into_iter()
                .filter(move |&w| infinite && w != INFINITE)
                .map(|w| names[w as usize])
        })
        .collect();
    hull.sort_unstable();
    hull.dedup();
    hull
}

fn bounding_box(points: &[Vec3]) -> Aabb {
    let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
    for p in points {
        for k in 0..3 {
            b[0][k] = b[0][k].min(p[k]);
            b[1][k] = b[1][k].max(p[k]);
        }
    }
    b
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

    /// Calls `found(i)` for each point i in the closed box `b`.
    pub(crate) fn each_in_box(&self, points: &[Vec3], b: &Aabb, found: impl FnMut(u32)) {
        self.each_in(points, b, |_| true, found);
    }

    /// Calls `found(i)` for each point i in the closed box `b` whose bin
    /// passes `bin_wanted(bin's box)`.
    fn each_in(
        &self,
        points: &[Vec3],
        b: &Aabb,
        bin_wanted: impl Fn(&Aabb) -> bool,
        mut found: impl FnMut(u32),
    ) {
        let first = [0, 1, 2].map(|k| self.axis(k, b[0][k]));
        let last = [0, 1, 2].map(|k| self.axis(k, b[1][k]));
        for x in first[0]..=last[0] {
            for y in first[1]..=last[1] {
                for z in first[2]..=last[2] {
                    let at = [x, y, z];
                    let bin_box = [
                        [0, 1, 2].map(|k| self.origin[k] + at[k] as f64 * self.width[k]),
                        [0, 1, 2].map(|k| self.origin[k] + (at[k] + 1) as f64 * self.width[k]),
                    ];
                    if !bin_wanted(&bin_box) {
                        continue;
                    }
                    let bin = (x * self.dims[1] + y) * self.dims[2] + z;
                    let items =
                        &self.items[self.starts[bin] as usize..self.starts[bin + 1] as usize];
                    for &i in items {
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
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Cells by parts against one triangulation: the same to the last bit
    /// (each cell is computed in a canonical order, whichever triangulation
    /// holds it).
    fn agree(points: Vec<Vec3>) {
        let dt = Delaunay3::new(points.clone()).unwrap();
        let whole = CellTable::new(&Voronoi3::new(&dt), true);
        let parts = cells_by_parts(points, Arithmetic::Exact, true, &mut |_| {}).unwrap();
        assert_eq!(whole.to_cells(), parts.to_cells());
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
        let e = cells_by_parts(points, Arithmetic::Exact, false, &mut |_| {})
            .err()
            .unwrap();
        let message = e.to_string();
        assert!(
            message.contains(&format!("points {} and {}", a.min(b), a.max(b))),
            "{message}"
        );
    }
}
