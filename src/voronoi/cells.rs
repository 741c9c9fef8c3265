//! 3D Voronoi cells from a Delaunay triangulation.
//!
//! The cell of vertex i is bounded by one facet per Delaunay edge (i, j); the
//! facet is the polygon of the circumcentres of the cells around that edge, in
//! ring order. Its vector area is summed from triangles fanned from the edge
//! midpoint, and the cell's volume is the sum of the pyramids with apex p_i
//! over its facets (height |p_j - p_i| / 2). A ring that meets an infinite
//! cell makes the facet, and the cell, unbounded.
//!
//! Zero-area facets. Cospherical input (lattices) gives facets that collapse
//! to a point or a segment; a neighbour is a facet of exactly non-zero area.
//! A computed area above [`EXACT_CHECK_BELOW`] |p_j - p_i|^2 is far above the
//! rounding error of the circumcentres and decides at once. Below it the
//! decision is exact: every run of consecutive ring cells whose vertices are
//! exactly cospherical shares one circumcentre (and each sphere forms one run),
//! so a ring of at most two runs has zero area; otherwise the exact
//! circumcentres of one cell per run decide whether the polygon is flat
//! (in integers, see [`centres_collinear`]).

use crate::delaunay::mesh::{link_cell, link_face};
use crate::delaunay::{Delaunay3, INFINITE};
use crate::epoch_map::EpochMap;
use crate::geom::circumcentre::{centres_collinear, circumcentre};
use crate::geom::predicates::{insphere_with, Sign};
use crate::geom::vector::{cross, dot, midpoint, norm2, sub, Vec3};
use rayon::prelude::*;

/// Relative facet area below which the exact test decides.
pub const EXACT_CHECK_BELOW: f64 = 1e-10;

/// One facet of a cell: the Voronoi neighbour across it and its area
/// (`f64::INFINITY` when unbounded).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Facet {
    pub neighbour: u32,
    pub area: f64,
}

/// A Voronoi cell: its volume (`None` when unbounded) and its facets of
/// positive area. In 2D the volume is the cell's area and a facet's area the
/// length of the shared edge.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Cell {
    pub volume: Option<f64>,
    pub facets: Vec<Facet>,
}

/// The Voronoi diagram of a triangulation. Circumcentres are computed per
/// star as cells are visited rather than stored for every tetrahedron: a
/// table of them would be the largest array of the run (24 bytes per
/// tetrahedron, 6.8 per point), and each centre is only needed by its four
/// vertices' cells.
pub struct Voronoi3<'a> {
    dt: &'a Delaunay3,
}

/// Buffers reused from one cell to the next (one per thread).
#[derive(Default)]
pub struct Scratch {
    /// The cells around the current vertex, and their circumcentres (NaN for
    /// infinite cells).
    star: Vec<u32>,
    centres: Vec<Vec3>,
    /// Star cell -> its index in `star`.
    slots: EpochMap<u32>,
    edges: Vec<(u32, u32)>,
    /// `stamp` marks the vertices already in `edges` of the current cell.
    vertex_seen: Vec<u32>,
    stamp: u32,
    /// Recently computed circumcentres, direct-mapped by cell index: stars
    /// visited in locality order share most of their cells.
    recent: Vec<(u32, Vec3)>,
}

/// Most entries of the circumcentre cache (2 MiB per thread); a small mesh
/// gets one entry per cell slot, rounded up to a power of two.
const RECENT_CENTRES: usize = 1 << 16;
/// Below this many cells a set is computed on the calling thread: splitting
/// a cluster's few dozen cells over threads costs more than it saves, and the
/// callers (ensembles) already run clusters in parallel.
const PARALLEL_FROM: usize = 1024;

/// What [`Voronoi3::visit`] found besides the facets.
pub struct StarSummary {
    pub volume: Option<f64>,
    /// Largest extent, over the finite cells around the vertex, of their
    /// circumspheres: min over axes of (centre - radius) and max of
    /// (centre + radius). (An infinite cell makes `volume` `None`.)
    pub sphere_lo: Vec3,
    pub sphere_hi: Vec3,
}

impl<'a> Voronoi3<'a> {
    pub fn new(dt: &'a Delaunay3) -> Self {
        Voronoi3 { dt }
    }

    pub fn triangulation(&self) -> &Delaunay3 {
        self.dt
    }

    /// The cell of vertex `i`.
    pub fn cell(&self, i: u32, scratch: &mut Scratch) -> Cell {
        let mut facets = Vec::new();
        let summary = self.visit(i, scratch, |neighbour, area| {
            facets.push(Facet { neighbour, area })
        });
        Cell {
            volume: summary.volume,
            facets,
        }
    }

    /// The cells of the given vertices, in parallel.
    pub fn cells(&self, which: &[u32]) -> Vec<Cell> {
        self.each_local(which, |i, s| self.cell(i, s))
    }

    /// The volumes of all cells (`None` when unbounded), in parallel.
    pub fn volumes(&self) -> Vec<Option<f64>> {
        let all: Vec<u32> = (0..self.dt.points().len() as u32).collect();
        self.each_local(&all, |i, s| self.visit(i, s, |_, _| {}).volume)
    }

    /// `f` of each vertex of `which`, in that order, computed in parallel in
    /// the order of their incident cells: cells made close in time lie close
    /// in memory, so neighbouring stars share the cache.
    pub(crate) fn each_local<T: Send>(
        &self,
        which: &[u32],
        f: impl Fn(u32, &mut Scratch) -> T + Sync,
    ) -> Vec<T> {
        if which.len() < PARALLEL_FROM {
            let mut s = Scratch::default();
            return which.iter().map(|&i| f(i, &mut s)).collect();
        }
        let mut order: Vec<u32> = (0..which.len() as u32).collect();
        order.sort_unstable_by_key(|&k| self.dt.vertex_cell(which[k as usize]));
        let mut computed: Vec<(u32, T)> = order
            .par_iter()
            .map_init(Scratch::default, |s, &k| (k, f(which[k as usize], s)))
            .collect();
        computed.sort_unstable_by_key(|e| e.0);
        computed.into_iter().map(|e| e.1).collect()
    }

    /// Walks the cell of vertex `i`, calling `on_facet(j, area)` for each facet
    /// of positive area.
    pub fn visit(
        &self,
        i: u32,
        s: &mut Scratch,
        mut on_facet: impl FnMut(u32, f64),
    ) -> StarSummary {
        let mesh = self.dt.mesh();
        let pi = self.dt.point(i);
        self.collect_star(i, s);
        let mut bounded = true;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (&c, centre) in s.star.iter().zip(&s.centres) {
            if mesh.is_infinite(c) {
                bounded = false;
            } else {
                let r = norm2(&sub(centre, pi)).sqrt();
                for k in 0..3 {
                    lo[k] = lo[k].min(centre[k] - r);
                    hi[k] = hi[k].max(centre[k] + r);
                }
            }
        }
        let mut volume = 0.0;
        for &(j, start) in &s.edges {
            let pj = self.dt.point(j);
            match self.facet_vector_area(i, j, start, s) {
                None => on_facet(j, f64::INFINITY),
                Some(area_vector) => {
                    let d = sub(pj, pi);
                    let twice_area = dot(&area_vector, &d).abs() / norm2(&d).sqrt();
                    let area = 0.5 * twice_area;
                    let scale = norm2(&d);
                    let positive =
                        area > EXACT_CHECK_BELOW * scale || self.facet_has_area(i, j, start);
                    if positive {
                        on_facet(j, area);
                        // Pyramid: area x height (|d| / 2) / 3.
                        volume += area * scale.sqrt() / 6.0;
                    }
                }
            }
        }
        StarSummary {
            volume: bounded.then_some(volume),
            sphere_lo: lo,
            sphere_hi: hi,
        }
    }

    /// The circumspheres (centre, radius) of the finite cells around `i`,
    /// after `visit(i, s, ..)`.
    pub fn star_spheres<'s>(
        &'s self,
        i: u32,
        s: &'s Scratch,
    ) -> impl Iterator<Item = (Vec3, f64)> + 's {
        let pi = self.dt.point(i);
        s.centres
            .iter()
            .filter(|c| !c[0].is_nan())
            .map(move |c| (*c, norm2(&sub(c, pi)).sqrt()))
    }

    /// The cells around vertex `i` with their circumcentres, and for each
    /// neighbour vertex j one of them holding the edge (i, j).
    fn collect_star(&self, i: u32, s: &mut Scratch) {
        let mesh = self.dt.mesh();
        if s.vertex_seen.len() < self.dt.points().len() {
            s.vertex_seen.resize(self.dt.points().len(), 0);
        }
        s.stamp = s.stamp.wrapping_add(1);
        if s.stamp == 0 {
            s.vertex_seen.fill(0);
            s.stamp = 1;
        }
        let stamp = s.stamp;
        s.star.clear();
        s.edges.clear();
        s.slots.clear();
        let first = self.dt.vertex_cell(i);
        s.slots.get_or_insert(first, 0);
        s.star.push(first);
        let mut next = 0;
        while next < s.star.len() {
            let c = s.star[next];
            next += 1;
            let v = mesh.vertices(c);
            for f in 0..4 {
                let w = v[f];
                if w == i {
                    continue;
                }
                if w != INFINITE && s.vertex_seen[w as usize] != stamp {
                    s.vertex_seen[w as usize] = stamp;
                    s.edges.push((w, c));
                }
                let n = mesh.neighbour(c, f);
                if s.slots.get_or_insert(n, s.star.len() as u32).is_none() {
                    s.star.push(n);
                }
            }
        }
        if s.recent.is_empty() {
            let size = mesh.capacity().next_power_of_two().min(RECENT_CENTRES);
            s.recent = vec![(INFINITE, [f64::NAN; 3]); size];
        }
        let mask = s.recent.len() - 1;
        s.centres.clear();
        for &c in &s.star {
            let entry = &mut s.recent[c as usize & mask];
            if entry.0 != c {
                let v = mesh.vertices(c);
                let centre = if v.contains(&INFINITE) {
                    [f64::NAN; 3]
                } else {
                    let q = v.map(|w| self.dt.point(w));
                    circumcentre(q[0], q[1], q[2], q[3])
                };
                *entry = (c, centre);
            }
            s.centres.push(entry.1);
        }
    }

    /// Twice the vector area of the facet dual to edge (i, j), or `None` when
    /// the ring around the edge meets an infinite cell.
    fn facet_vector_area(&self, i: u32, j: u32, start: u32, s: &Scratch) -> Option<Vec3> {
        let m = midpoint(self.dt.point(i), self.dt.point(j));
        let mut sum = [0.0; 3];
        let mut first: Option<Vec3> = None;
        let mut previous: Option<Vec3> = None;
        let mut unbounded = false;
        self.ring(i, j, start, |c, _| {
            if self.dt.mesh().is_infinite(c) {
                unbounded = true;
                return;
            }
            let slot = s.slots.get(c).expect("ring cells are in the star");
            let x = sub(&s.centres[slot as usize], &m);
            if let Some(p) = previous {
                let t = cross(&p, &x);
                sum = [sum[0] + t[0], sum[1] + t[1], sum[2] + t[2]];
            } else {
                first = Some(x);
            }
            previous = Some(x);
        });
        if unbounded {
            return None;
        }
        let t = cross(&previous.unwrap(), &first.unwrap());
        Some([sum[0] + t[0], sum[1] + t[1], sum[2] + t[2]])
    }

    /// Exact: whether the facet dual to edge (i, j) has non-zero area.
    fn facet_has_area(&self, i: u32, j: u32, start: u32) -> bool {
        let mesh = self.dt.mesh();
        // One cell per run of consecutive, exactly cospherical cells.
        let mut representatives: Vec<u32> = Vec::new();
        self.ring(i, j, start, |c, next_link| {
            let q = mesh.vertices(c).map(|v| self.dt.point(v));
            let n = link_cell(next_link);
            let w = self.dt.point(mesh.vertices(n)[link_face(next_link)]);
            if insphere_with(self.dt.arithmetic(), q[0], q[1], q[2], q[3], w) != Sign::Zero {
                representatives.push(n);
            }
        });
        if representatives.len() <= 2 {
            return false;
        }
        // Consecutive runs have distinct centres (one sphere through the
        // three shared vertices per centre), and a convex polygon with three
        // distinct vertices has zero area exactly when they are collinear.
        let cells: Vec<[&Vec3; 4]> = representatives
            .iter()
            .map(|&c| mesh.vertices(c).map(|v| self.dt.point(v)))
            .collect();
        !centres_collinear(&cells)
    }

    /// Calls `visit(cell, link to the next cell)` for each cell around the
    /// edge (i, j), in ring order, starting at `start`.
    fn ring(&self, i: u32, j: u32, start: u32, mut visit: impl FnMut(u32, u32)) {
        let mesh = self.dt.mesh();
        let mut c = start;
        // Leave through the face opposite one of the two other vertices.
        let v = mesh.vertices(c);
        let mut exit = (0..4).find(|&k| v[k] != i && v[k] != j).unwrap();
        loop {
            let l = mesh.link(c, exit);
            visit(c, l);
            let kept = {
                let v = mesh.vertices(c);
                (0..4)
                    .find(|&k| k != exit && v[k] != i && v[k] != j)
                    .map(|k| v[k])
                    .unwrap()
            };
            c = link_cell(l);
            if c == start {
                return;
            }
            exit = mesh.position(c, kept).unwrap();
        }
    }
}
