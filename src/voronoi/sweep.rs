//! Every cell of a set of vertices from one pass over the tetrahedra.
//!
//! Each finite cell's centre and face centres are computed once, and each
//! of its six edges gets its term ([`facet_terms`](super::facet_terms)):
//! no star is gathered per vertex, and no facet is computed from both of
//! its ends. The edges live in a compressed table laid out from the cells'
//! own edges: row u holds the edges (u, v) with v > u by index, found once
//! by a counting pass and kept without repeats, so a term finds its edge
//! by a short scan of a row, never through a hash map. Infinite cells mark
//! their edges unbounded, and their vertices' cells with them. The sums are
//! exact, so the cells are those of [`Voronoi3::visit`] to the bit.

use super::cells::{Scratch, StarSummary, Voronoi3};
use super::facet_terms::{edge_ends, Sum};
use crate::delaunay::INFINITE;
use crate::geom::vector::{norm2, sub, Vec3};

/// The facets of every edge at a set of wanted vertices, and what their
/// cells need besides.
pub(crate) struct Sweep<'v, 'a> {
    voronoi: &'v Voronoi3<'a>,
    /// Edges (u, v), v > u, are the slots `starts[u]..starts[u + 1]`, v
    /// being `upper[slot]`.
    starts: Vec<u32>,
    upper: Vec<u32>,
    /// Per slot: the facet's area (infinite when unbounded), or a negative
    /// number when the edge has no facet of positive area.
    areas: Vec<f64>,
    /// The same edges by their upper vertex: row v is `lower[lower_starts[v]
    /// ..lower_starts[v + 1]]`, each (u, slot).
    lower_starts: Vec<u32>,
    lower: Vec<(u32, u32)>,
    /// Per vertex: whether an infinite cell holds it.
    unbounded: Vec<bool>,
    /// Per vertex, when asked for: the extent of the spheres around it (see
    /// [`StarSummary`]).
    spheres: Vec<[Vec3; 2]>,
}

/// A facet with none.
const NO_FACET: f64 = -1.0;

/// The edges of a cell by the positions of their ends, those without the
/// last (the infinite vertex's slot in an infinite cell) first.
const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 2), (0, 3), (1, 3), (2, 3)];

/// Calls `each(u, w)` for each finite edge of a cell with vertices `v`,
/// u < w.
#[inline(always)]
fn finite_edges(v: [u32; 4], mut each: impl FnMut(u32, u32)) {
    let pairs = if v[3] == INFINITE { 3 } else { 6 };
    for &(a, b) in &PAIRS[..pairs] {
        each(v[a].min(v[b]), v[a].max(v[b]));
    }
}

impl<'v, 'a> Sweep<'v, 'a> {
    /// The facets of every edge with an end in `wanted` (a flag per
    /// vertex), and with `spheres` the extents of the wanted vertices'
    /// spheres.
    pub(crate) fn new(voronoi: &'v Voronoi3<'a>, wanted: &[bool], spheres: bool) -> Self {
        let dt = voronoi.triangulation();
        let mesh = dt.mesh();
        let n = dt.points().len();
        let wants = |u: u32, v: u32| wanted[u as usize] || wanted[v as usize];
        let live = || (0..mesh.capacity() as u32).filter(|&c| mesh.is_alive(c));
        // Rows with repeats (an edge once per cell around it), then without.
        let mut starts = vec![0u32; n + 1];
        for c in live() {
            finite_edges(mesh.vertices(c), |u, w| {
                if wants(u, w) {
                    starts[u as usize + 1] += 1;
                }
            });
        }
        for u in 0..n {
            starts[u + 1] += starts[u];
        }
        let mut upper = vec![0u32; starts[n] as usize];
        let mut next = starts.clone();
        for c in live() {
            finite_edges(mesh.vertices(c), |u, w| {
                if wants(u, w) {
                    upper[next[u as usize] as usize] = w;
                    next[u as usize] += 1;
                }
            });
        }
        let mut seen = next;
        seen.fill(u32::MAX);
        let mut kept = 0;
        for u in 0..n {
            let row = starts[u] as usize..starts[u + 1] as usize;
            starts[u] = kept as u32;
            for k in row {
                let w = upper[k];
                if seen[w as usize] != u as u32 {
                    seen[w as usize] = u as u32;
                    upper[kept] = w;
                    kept += 1;
                }
            }
        }
        starts[n] = kept as u32;
        upper.truncate(kept);
        upper.shrink_to_fit();
        drop(seen);
        let slot = |u: u32, w: u32| -> usize {
            let row = &upper[starts[u as usize] as usize..starts[u as usize + 1] as usize];
            starts[u as usize] as usize + row.iter().position(|&x| x == w).expect("a listed edge")
        };
        // The terms.
        let mut sums = vec![Sum::Exact(0); kept];
        let mut unbounded = vec![false; n];
        let mut extents =
            vec![[[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]]; if spheres { n } else { 0 }];
        for c in live() {
            let v = mesh.vertices(c);
            if v[3] == INFINITE {
                for &w in &v[..3] {
                    unbounded[w as usize] = true;
                }
                finite_edges(v, |u, w| {
                    if wants(u, w) {
                        sums[slot(u, w)] = Sum::Open;
                    }
                });
                continue;
            }
            if !v.iter().any(|&w| wanted[w as usize]) {
                continue;
            }
            let terms = voronoi.tet_terms(c);
            let w = terms.vertices;
            for e in 0..6 {
                let (a, b) = edge_ends(e);
                let (x, y) = (w[a].min(w[b]), w[a].max(w[b]));
                if wants(x, y) {
                    sums[slot(x, y)].add(terms.term(e));
                }
            }
            if spheres {
                for &u in w.iter().filter(|&&u| wanted[u as usize]) {
                    let [lo, hi] = &mut extents[u as usize];
                    voronoi.widen(u, terms.centre(), lo, hi);
                }
            }
        }
        // The areas, and the edges by their upper end.
        let mut areas = vec![NO_FACET; kept];
        let mut lower_starts = vec![0u32; n + 1];
        for u in 0..n as u32 {
            for k in starts[u as usize] as usize..starts[u as usize + 1] as usize {
                let w = upper[k];
                let (_, facet) = voronoi.facet(u, w, sums[k], || voronoi.edge_cell(u, w));
                if let Some((_, area, _)) = facet {
                    areas[k] = area;
                }
                lower_starts[w as usize + 1] += 1;
            }
        }
        drop(sums);
        for v in 0..n {
            lower_starts[v + 1] += lower_starts[v];
        }
        let mut lower = vec![(0, 0); kept];
        let mut next = lower_starts.clone();
        for u in 0..n as u32 {
            for k in starts[u as usize]..starts[u as usize + 1] {
                let w = upper[k as usize] as usize;
                lower[next[w] as usize] = (u, k);
                next[w] += 1;
            }
        }
        Sweep {
            voronoi,
            starts,
            upper,
            areas,
            lower_starts,
            lower,
            unbounded,
            spheres: extents,
        }
    }

    /// The cell of wanted vertex `i`, as [`Voronoi3::visit`] gives it:
    /// `on_facet(j, area)` for each facet of positive area in the canonical
    /// order, the volume and (when asked for) the extent of the spheres.
    pub(crate) fn visit(
        &self,
        i: u32,
        s: &mut Scratch,
        on_facet: impl FnMut(u32, f64),
    ) -> StarSummary {
        let voronoi = self.voronoi;
        let dt = voronoi.triangulation();
        if dt.is_hidden(i) {
            return StarSummary::hidden();
        }
        let pi = dt.point(i);
        let weights = dt.weights();
        let mut longest: f64 = 0.0;
        let facets = s.facets_mut();
        facets.clear();
        let mut add = |j: u32, area: f64| {
            let height = norm2(&sub(dt.point(j), pi)).sqrt();
            longest = longest.max(height);
            if area >= 0.0 {
                let lever = match weights {
                    Some(w) => height + (w[i as usize] - w[j as usize]) / height,
                    None => height,
                };
                facets.push((j, area, lever));
            }
        };
        let i = i as usize;
        for k in self.starts[i]..self.starts[i + 1] {
            add(self.upper[k as usize], self.areas[k as usize]);
        }
        for &(u, k) in &self.lower[self.lower_starts[i] as usize..self.lower_starts[i + 1] as usize]
        {
            add(u, self.areas[k as usize]);
        }
        let bounded = !self.unbounded[i];
        let volume = voronoi.finish(i as u32, s, bounded, longest, false, on_facet);
        let [lo, hi] = self
            .spheres
            .get(i)
            .copied()
            .unwrap_or([[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]]);
        StarSummary {
            volume: bounded.then_some(volume),
            sphere_lo: lo,
            sphere_hi: hi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::Delaunay3;
    use crate::lattice::Cubic;
    use crate::voronoi::table::{CellTable, Keep};
    use crate::voronoi::Cell;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The cells of the vertices `which` by the reference star walk.
    fn walked(voronoi: &Voronoi3, which: &[u32]) -> Vec<Cell> {
        let mut s = Scratch::default();
        which
            .iter()
            .map(|&i| {
                let mut facets = Vec::new();
                let summary = voronoi.star_walk(i, &mut s, |neighbour, area| {
                    facets.push(crate::voronoi::Facet { neighbour, area })
                });
                Cell {
                    volume: summary.volume,
                    facets,
                }
            })
            .collect()
    }

    /// The one-pass cells of the vertices `which` (by the sweep, one by one
    /// and, unnamed, as a table: the same to the bit) against the star
    /// walk: volumes to 1e-13, the same neighbours in the same order, the
    /// same spheres, and areas to 1e-12 of the larger of the area and the
    /// edge's square, plus 64 eps of the square of the star's widest
    /// sphere (flat cells at a hull have centres far out, and both sums of
    /// a facet around them round to some eps of their squared distance).
    /// Returns how many cells are bounded.
    fn agrees(voronoi: &Voronoi3, which: &[u32]) -> usize {
        let dt = voronoi.triangulation();
        let mut wanted = vec![false; dt.points().len()];
        which.iter().for_each(|&i| wanted[i as usize] = true);
        let sweep = Sweep::new(voronoi, &wanted, true);
        let single = voronoi.cells(which);
        let reference = walked(voronoi, which);
        let table = voronoi
            .names
            .is_none()
            .then(|| CellTable::new(voronoi, Keep::Areas).to_cells());
        let (mut s, mut t) = (Scratch::default(), Scratch::default());
        let mut bounded = 0;
        for (k, &i) in which.iter().enumerate() {
            let (new, old) = (&single[k], &reference[k]);
            let mut facets = Vec::new();
            let swept = sweep.visit(i, &mut s, |neighbour, area| {
                facets.push(crate::voronoi::Facet { neighbour, area })
            });
            let walk = voronoi.star_walk(i, &mut t, |_, _| {});
            assert_eq!(
                (swept.volume, swept.sphere_lo, swept.sphere_hi),
                (new.volume, walk.sphere_lo, walk.sphere_hi),
                "vertex {i}: sweep and visit"
            );
            assert_eq!(facets, new.facets, "vertex {i}: sweep and visit");
            if let Some(table) = &table {
                assert_eq!(new, &table[i as usize], "vertex {i}: table and visit");
            }
            let names = |c: &Cell| c.facets.iter().map(|f| f.neighbour).collect::<Vec<_>>();
            assert_eq!(names(new), names(old), "vertex {i}: neighbours");
            match (new.volume, old.volume) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= 1e-13 * b.abs(), "vertex {i}: {a} vs {b}");
                    bounded += 1;
                }
                (None, None) => {}
                other => panic!("vertex {i}: {other:?}"),
            }
            let pi = dt.point(i);
            let widest = voronoi
                .star_spheres(i, &t)
                .map(|(_, r)| r)
                .fold(0.0, f64::max);
            for (f, g) in new.facets.iter().zip(&old.facets) {
                let j = f.neighbour;
                let length2 = (0..dt.points().len() as u32)
                    .filter(|&v| voronoi.name(v) == j)
                    .map(|v| norm2(&sub(dt.point(v), pi)))
                    .fold(f64::INFINITY, f64::min);
                let within = if widest > 10.0 * length2.sqrt() {
                    1e-9
                } else {
                    1e-12
                };
                let close =
                    f.area == g.area || (f.area - g.area).abs() <= within * f.area.max(length2);
                assert!(close, "vertex {i}, facet {j}: {} vs {}", f.area, g.area);
            }
        }
        bounded
    }

    fn all(dt: &Delaunay3) -> Vec<u32> {
        (0..dt.points().len() as u32).collect()
    }

    fn random(n: usize, seed: u64) -> Vec<Vec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| [0; 3].map(|_| rng.random::<f64>()))
            .collect()
    }

    fn perturbed(points: &[Vec3], size: f64, seed: u64) -> Vec<Vec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        points
            .iter()
            .map(|p| p.map(|x| x + size * (2.0 * rng.random::<f64>() - 1.0)))
            .collect()
    }

    #[test]
    fn one_pass_cells_are_the_star_walks_on_random_points() {
        for (n, seed) in [(5, 1), (60, 2), (3000, 3)] {
            let dt = Delaunay3::new(random(n, seed)).unwrap();
            let bounded = agrees(&Voronoi3::new(&dt), &all(&dt));
            assert!(n < 100 || bounded > n / 2);
        }
    }

    /// Exact lattices (zero-area facets decided exactly: 6, 14 and 12
    /// neighbours inside), perturbed ones, and points on a sphere around
    /// one.
    #[test]
    fn one_pass_cells_are_the_star_walks_on_degenerate_points() {
        for (lattice, inner) in [
            (Cubic::Simple, 6),
            (Cubic::BodyCentred, 14),
            (Cubic::FaceCentred, 12),
        ] {
            let points = lattice.block(5, 1.0);
            for size in [0.0, 1e-12, 1e-6] {
                let dt = Delaunay3::new(perturbed(&points, size, 4)).unwrap();
                let voronoi = Voronoi3::new(&dt);
                assert!(agrees(&voronoi, &all(&dt)) > 0);
                if size == 0.0 {
                    let counts: Vec<usize> = voronoi
                        .cells(&all(&dt))
                        .iter()
                        .filter(|c| c.volume.is_some())
                        .map(|c| c.facets.len())
                        .collect();
                    assert!(counts.contains(&inner), "{lattice:?}: {counts:?}");
                }
            }
        }
        let mut sphere: Vec<Vec3> = (0..300)
            .map(|k| {
                let z = 1.0 - (2 * k + 1) as f64 / 300.0;
                let r = (1.0 - z * z).sqrt();
                let t = k as f64 * 2.399_963_229_728_653;
                [r * t.cos(), r * t.sin(), z]
            })
            .collect();
        sphere.push([0.01, 0.02, 0.03]);
        let dt = Delaunay3::new(sphere).unwrap();
        assert_eq!(agrees(&Voronoi3::new(&dt), &all(&dt)), 1);
    }

    /// Weighted points (Laguerre cells, some spheres hidden), and equal
    /// weights on a lattice.
    #[test]
    fn one_pass_cells_are_the_star_walks_with_weights() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let points = random(2000, 6);
        let weights: Vec<f64> = (0..2000).map(|_| 0.004 * rng.random::<f64>()).collect();
        let dt = Delaunay3::regular(points, weights).unwrap();
        assert!((0..2000).any(|i| dt.is_hidden(i)));
        assert!(agrees(&Voronoi3::new(&dt), &all(&dt)) > 1000);
        let points = Cubic::BodyCentred.block(4, 1.0);
        let n = points.len();
        let dt = Delaunay3::regular(points, vec![0.1; n]).unwrap();
        assert!(agrees(&Voronoi3::new(&dt), &all(&dt)) > 0);
    }

    /// Periodic images: points and their images in the 26 boxes around,
    /// each image named by its point (so names repeat), in a box whose
    /// images round and one whose images are exact (a lattice).
    #[test]
    fn one_pass_cells_are_the_star_walks_of_periodic_images() {
        let tiled = |base: &[Vec3], side: f64| {
            let (mut points, mut names) = (Vec::new(), Vec::new());
            for k in 0..27 {
                let s = [k % 3, (k / 3) % 3, k / 9].map(|x| x as f64);
                for (i, p) in base.iter().enumerate() {
                    points.push([0, 1, 2].map(|a| p[a] + s[a] * side));
                    names.push(i as u32);
                }
            }
            (points, names)
        };
        let side = 3.899653203169012;
        let base: Vec<Vec3> = random(40, 7).iter().map(|p| p.map(|x| x * side)).collect();
        let lattice = Cubic::FaceCentred.block(2, 1.0);
        for (base, side, rounded) in [(base, side, true), (lattice, 2.0, false)] {
            let (points, names) = tiled(&base, side);
            let dt = Delaunay3::new(points).unwrap();
            let voronoi = Voronoi3::named(&dt, &names);
            let voronoi = match rounded {
                true => voronoi.zero_below(crate::voronoi::tuning::ROUNDED_GHOST_AREA),
                false => voronoi,
            };
            // The middle copy.
            let middle: Vec<u32> = (13 * base.len() as u32..14 * base.len() as u32).collect();
            assert_eq!(agrees(&voronoi, &middle), base.len());
        }
    }

    /// The same bits on one thread and on two.
    #[test]
    fn one_pass_cells_are_the_same_on_any_number_of_threads() {
        let dt = Delaunay3::new(random(6000, 8)).unwrap();
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| CellTable::new(&Voronoi3::new(&dt), Keep::Areas).to_cells())
        };
        assert!(on(1) == on(2));
    }
}
