//! 3D Voronoi cells from a Delaunay triangulation, and Laguerre (power)
//! cells from a regular one.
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
//!
//! Laguerre cells. Over a regular triangulation the same walk gives the
//! power cells: orthocentres for circumcentres, the facet on the radical
//! plane of i and j, at signed distance (|p_j - p_i|^2 + w_i - w_j) /
//! (2 |p_j - p_i|) from p_i (negative when p_i lies outside its own cell),
//! the pyramids' volumes signed with it; runs of cells whose vertices have
//! one orthosphere share a centre. Hidden vertices have no cell to walk.

use crate::delaunay::epoch_map::EpochMap;
use crate::delaunay::mesh::{link_cell, link_face, prefetch};
use crate::delaunay::{Delaunay3, INFINITE};
use crate::geom::circumcentre::{centres_collinear, circumcentre, orthocentre};
use crate::geom::decided::{count, Stage};
use crate::geom::power::power_test;
use crate::geom::predicates::{insphere_with, lexicographic_less, Sign};
use crate::geom::vector::{cross, dot, midpoint, norm2, sub, Vec3};
use crate::voronoi::tuning::{
    CELLS_PARALLEL_FROM, EXACT_CHECK_BELOW, LAGUERRE_EXACT_BELOW, RECENT_CENTRES,
};
use rayon::prelude::*;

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
    /// Vertex v is point `names[v]` of a larger set (a part, or ghost
    /// images of a periodic box); without names, vertex v is point v.
    names: Option<&'a [u32]>,
    /// When positive: facets of area at most this times |p_j - p_i|^2 are
    /// zero, by the computed area alone (see [`zero_below`](Self::zero_below)).
    zero_below: f64,
    /// The largest weight of any point that could cut a cell: the
    /// triangulation's own, or the whole set's when it holds a part.
    heaviest: f64,
}

/// Buffers reused from one cell to the next (one per thread).
#[derive(Default)]
pub struct Scratch {
    /// Circumcentres of the finite cells around the current vertex.
    centres: Vec<Vec3>,
    /// The cells around the current vertex, gathered once: the rings of
    /// its edges are walked in this small array rather than in the mesh.
    star: Vec<StarCell>,
    /// Star cell positions by cell index, for the current star.
    star_ids: EpochMap,
    /// The neighbour vertices of the current vertex, in the order found,
    /// each with the position in `star` of a cell holding the edge to it.
    edges: Vec<(u32, u32)>,
    /// Per vertex: the stamp of the last visit that found it.
    seen: Vec<u32>,
    stamp: u32,
    /// Recently computed circumcentres, direct-mapped by cell index: stars
    /// visited in locality order share most of their cells.
    recent: Vec<(u32, Vec3)>,
    /// The ring of the current edge: per cell, the link vertex it starts at
    /// and its circumcentre.
    ring_links: Vec<u32>,
    ring_centres: Vec<Vec3>,
    /// The current cell's facets (vertex, area, distance to it), and their
    /// canonical order (name << 32 | position).
    facets: Vec<(u32, f64, f64)>,
    order: Vec<u64>,
}

/// A cell of the current star: its index in the mesh, its other three
/// vertices, and per each the star position of the cell across the face
/// opposite it (a face that holds the star's vertex too).
#[derive(Clone, Copy, Default)]
struct StarCell {
    cell: u32,
    others: [u32; 3],
    across: [u32; 3],
    /// Whether the cell is finite, and then its circumcentre.
    finite: bool,
    centre: Vec3,
}

/// The slot of `w` among `others`, which hold it.
#[inline(always)]
fn slot(others: &[u32; 3], w: u32) -> usize {
    usize::from(others[1] == w) | (usize::from(others[2] == w) << 1)
}

impl Scratch {
    /// One scratch per thread of the pool, for [`of_thread`](Self::of_thread):
    /// a scratch holds arrays as long as the triangulation's vertices, so
    /// one made per parallel task (as `map_init` does) costs, summed over a
    /// large triangulation's tasks, the square of its size.
    pub(crate) fn per_thread() -> Vec<std::sync::Mutex<Scratch>> {
        (0..rayon::current_num_threads().max(1))
            .map(|_| Default::default())
            .collect()
    }

    /// The calling thread's scratch of `scratches`. The lock is never
    /// contended: a thread holds only its own, and the work done with it
    /// calls no parallel work that could run another task on the thread.
    pub(crate) fn of_thread(
        scratches: &[std::sync::Mutex<Scratch>],
    ) -> std::sync::MutexGuard<'_, Scratch> {
        let k = rayon::current_thread_index().unwrap_or(0) % scratches.len();
        scratches[k].lock().expect("a cell computation panicked")
    }

    /// Records vertex `w` as a neighbour of the current star, reached
    /// through the cell at star position `t`, if it is new.
    #[inline]
    fn discover(&mut self, w: u32, t: u32) {
        let seen = &mut self.seen[w as usize];
        if *seen != self.stamp {
            *seen = self.stamp;
            self.edges.push((w, t));
        }
    }
}

/// The position of `w` in `v`, which holds it; without branches (ring
/// walks meet vertices at unpredictable positions).
#[inline]
fn position(v: &[u32; 4], w: u32) -> usize {
    usize::from(v[1] == w) | (usize::from(v[2] == w) << 1) | (3 * usize::from(v[3] == w))
}

/// Twice the vector area of the polygon `corners`, summed from triangles
/// fanned from `m`, in the order given.
#[inline]
fn fan<'c>(mut corners: impl Iterator<Item = &'c Vec3>, m: &Vec3) -> Vec3 {
    let start = sub(corners.next().expect("a ring has three cells"), m);
    let mut previous = start;
    let mut sum = [0.0; 3];
    let mut add = |previous: &Vec3, x: &Vec3| {
        let t = cross(previous, x);
        sum = [sum[0] + t[0], sum[1] + t[1], sum[2] + t[2]];
    };
    for c in corners {
        let x = sub(c, m);
        add(&previous, &x);
        previous = x;
    }
    add(&previous, &start);
    sum
}

/// What [`Voronoi3::visit`] found besides the facets.
pub struct StarSummary {
    pub volume: Option<f64>,
    /// Largest extent, over the finite cells around the vertex, of their
    /// circumspheres: min over axes of (centre - radius) and max of
    /// (centre + radius); with weights, of the spheres within which another
    /// point could cut the cell (see `visit`). (An infinite cell makes
    /// `volume` `None`; a hidden vertex has an empty extent.)
    pub sphere_lo: Vec3,
    pub sphere_hi: Vec3,
}

impl<'a> Voronoi3<'a> {
    pub fn new(dt: &'a Delaunay3) -> Self {
        Voronoi3 {
            dt,
            names: None,
            zero_below: 0.0,
            heaviest: dt.max_weight(),
        }
    }

    /// The diagram of a triangulation whose vertex v is point `names[v]`:
    /// facets name their neighbours so, and the canonical order (see
    /// [`visit`](Self::visit)) follows the names.
    pub fn named(dt: &'a Delaunay3, names: &'a [u32]) -> Self {
        Voronoi3 {
            dt,
            names: Some(names),
            zero_below: 0.0,
            heaviest: dt.max_weight(),
        }
    }

    /// The diagram in which a facet of area at most `relative` |p_j - p_i|^2
    /// is zero, decided by the computed area alone instead of exactly: for
    /// periodic images that are not exact translates, among which the exact
    /// test would find the rounding's tiny facets. The threshold is the same
    /// from both sides of a facet, so a facet is kept by both or by neither
    /// (up to the rounding of an area at the threshold itself).
    pub(crate) fn zero_below(mut self, relative: f64) -> Self {
        self.zero_below = relative;
        self
    }

    /// The diagram of a part of a weighted set whose heaviest point has
    /// weight `heaviest`: the spheres of [`StarSummary`] reach as far as
    /// that point could cut a cell from, though it is not in the part.
    pub(crate) fn heaviest(mut self, heaviest: f64) -> Self {
        self.heaviest = self.heaviest.max(heaviest);
        self
    }

    /// The point vertex `v` stands for.
    #[inline(always)]
    pub fn name(&self, v: u32) -> u32 {
        match self.names {
            Some(names) => names[v as usize],
            None => v,
        }
    }

    /// Whether vertex `v` comes before `w` in the canonical order: by name,
    /// and images of one point (periodic ghosts) by their coordinates.
    #[inline(always)]
    fn before(&self, v: u32, w: u32) -> bool {
        let (a, b) = (self.name(v), self.name(w));
        a < b || (a == b && lexicographic_less(self.dt.point(v), self.dt.point(w)))
    }

    pub fn triangulation(&self) -> &Delaunay3 {
        self.dt
    }

    /// The cell of vertex `i`, its facets in the order of the neighbours.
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
        if which.len() < CELLS_PARALLEL_FROM {
            let mut s = Scratch::default();
            return which.iter().map(|&i| f(i, &mut s)).collect();
        }
        let mut order: Vec<u32> = (0..which.len() as u32).collect();
        order.sort_unstable_by_key(|&k| self.dt.vertex_cell(which[k as usize]));
        let scratches = Scratch::per_thread();
        let mut computed: Vec<(u32, T)> = order
            .par_iter()
            .map(|&k| (k, f(which[k as usize], &mut Scratch::of_thread(&scratches))))
            .collect();
        computed.sort_unstable_by_key(|e| e.0);
        computed.into_iter().map(|e| e.1).collect()
    }

    /// Walks the cell of vertex `i`, calling `on_facet(j, area)` for each facet
    /// of positive area, j the neighbour's name, in the canonical order.
    ///
    /// The star of `i` (its cells) is gathered once, breadth first across
    /// the faces that hold `i`, into a small array; the ring of cells around
    /// each edge (i, j) is then walked in that array and gives the facet
    /// dual to the edge. Gathering touches each cell of the mesh once per
    /// star and asks for the next cells' memory ahead, so the mesh's cache
    /// misses overlap instead of stalling the walks one by one.
    ///
    /// Every sum runs in an order fixed by the points and their names alone
    /// (by name, images of one point by coordinates), never by how the
    /// triangulation numbers its vertices and cells: circumcentres from
    /// their vertices so ordered, facets fanned from their first link vertex
    /// (see [`ring_area`]), the volume summed over the neighbours so ordered.
    /// So a point's cell is the same to the last bit in every triangulation
    /// that holds its star: cells computed in parts, in blocks or in one
    /// piece agree exactly.
    #[expect(
        clippy::too_many_lines,
        reason = "the per-star kernel: its stages share one scratch and one prefetch pipeline, and split they would pass a dozen borrows each (the engine's redesign, issue 44, will recut it)"
    )]
    pub fn visit(
        &self,
        i: u32,
        s: &mut Scratch,
        mut on_facet: impl FnMut(u32, f64),
    ) -> StarSummary {
        if self.dt.is_hidden(i) {
            // No cell, and nothing any other point could change.
            s.edges.clear();
            s.centres.clear();
            return StarSummary {
                volume: Some(0.0),
                sphere_lo: [f64::INFINITY; 3],
                sphere_hi: [f64::NEG_INFINITY; 3],
            };
        }
        let pi = self.dt.point(i);
        // With weights, a point q can cut the cell at a vertex c of power
        // pi_c = |c - p_i|^2 - w_i only within sqrt(pi_c + w_q) of it: the
        // spheres' radii take the largest weight.
        let reach = match self.dt.weights() {
            Some(w) => self.heaviest - w[i as usize],
            None => 0.0,
        };
        self.gather_star(i, s);
        s.facets.clear();
        let mut bounded = true;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for cell in s.star.iter().filter(|c| c.finite) {
            let centre = cell.centre;
            let r = (norm2(&sub(&centre, pi)) + reach).sqrt();
            for k in 0..3 {
                lo[k] = lo[k].min(centre[k] - r);
                hi[k] = hi[k].max(centre[k] + r);
            }
            s.centres.push(centre);
        }
        let mut longest: f64 = 0.0;
        for e in 0..s.edges.len() {
            let (j, first) = s.edges[e];
            s.ring_links.clear();
            s.ring_centres.clear();
            // Around the edge: from a cell by the face opposite its vertex
            // a (the link vertex it starts at) to the next, which shares
            // the third vertex b and has it as its own a.
            let mut t = first;
            let mut cell = &s.star[t as usize];
            let at_j = slot(&cell.others, j);
            let mut exit = usize::from(at_j == 0);
            let mut open = false;
            loop {
                if !cell.finite {
                    open = true;
                    break;
                }
                s.ring_links.push(cell.others[exit]);
                s.ring_centres.push(cell.centre);
                let b = cell.others[3 - exit - slot(&cell.others, j)];
                t = cell.across[exit];
                if t == first {
                    break;
                }
                cell = &s.star[t as usize];
                exit = slot(&cell.others, b);
            }
            let pj = self.dt.point(j);
            let height = norm2(&sub(pj, pi)).sqrt();
            longest = longest.max(height);
            // Twice the facet's signed distance from p_i.
            let lever = match self.dt.weights() {
                Some(w) => height + (w[i as usize] - w[j as usize]) / height,
                None => height,
            };
            if open {
                bounded = false;
                s.facets.push((j, f64::INFINITY, lever));
                continue;
            }
            let area = self.ring_area(pi, pj, &s.ring_links, &s.ring_centres);
            let scale = height * height;
            let kept = if self.zero_below > 0.0 {
                area > self.zero_below * scale
            } else {
                area > EXACT_CHECK_BELOW * scale
                    || self.facet_has_area(i, j, s.star[first as usize].cell)
            };
            if kept {
                s.facets.push((j, area, lever));
            }
        }
        // The facets by name (a primitive sort), then images of one point
        // by coordinates (tiny periodic boxes only).
        s.order.clear();
        s.order.extend(
            s.facets
                .iter()
                .enumerate()
                .map(|(k, f)| (u64::from(self.name(f.0)) << 32) | k as u64),
        );
        s.order.sort_unstable();
        if s.order.windows(2).any(|w| w[0] >> 32 == w[1] >> 32) {
            let facets = &s.facets;
            s.order.sort_by(|&x, &y| {
                self.order(facets[x as u32 as usize].0, facets[y as u32 as usize].0)
            });
        }
        let mut volume = 0.0;
        for &k in &s.order {
            let (j, area, lever) = s.facets[k as u32 as usize];
            on_facet(self.name(j), area);
            // Pyramid: area x height (lever / 2) / 3.
            volume += area * lever / 6.0;
        }
        if bounded
            && self.dt.weights().is_some()
            && volume < LAGUERRE_EXACT_BELOW * longest * longest * longest
        {
            volume = self.exact_volume(i, s);
        }
        StarSummary {
            volume: bounded.then_some(volume),
            sphere_lo: lo,
            sphere_hi: hi,
        }
    }

    /// Area of the facet dual to edge (i, j), whose ring of circumcentres is
    /// `centres`, cell k running from link vertex `links[k]` to `links[k + 1]`:
    /// twice the vector area is summed from triangles fanned from the edge
    /// midpoint, starting at the first link vertex in the canonical order
    /// and turning towards the earlier of its two neighbours. The same sum,
    /// in the same order, from either end of the edge and in any
    /// triangulation.
    fn ring_area(&self, pi: &Vec3, pj: &Vec3, links: &[u32], centres: &[Vec3]) -> f64 {
        let (first, forward) = self.fan_start(links);
        let before = if first == 0 {
            links.len() - 1
        } else {
            first - 1
        };
        let m = midpoint(pi, pj);
        let (head, tail) = centres.split_at(if forward { first } else { before + 1 });
        let sum = if forward {
            fan(tail.iter().chain(head), &m)
        } else {
            fan(head.iter().rev().chain(tail.iter().rev()), &m)
        };
        let d = sub(pj, pi);
        0.5 * dot(&sum, &d).abs() / norm2(&d).sqrt()
    }

    /// The circumspheres (centre, radius) of the finite cells around `i`,
    /// after `visit(i, s, ..)` (of a Delaunay triangulation: the proofs of
    /// completeness built on them hold for Voronoi cells only).
    pub fn star_spheres<'s>(
        &'s self,
        i: u32,
        s: &'s Scratch,
    ) -> impl Iterator<Item = (Vec3, f64)> + 's {
        let pi = self.dt.point(i);
        s.centres
            .iter()
            .map(move |c| (*c, norm2(&sub(c, pi)).sqrt()))
    }

    /// Empties the scratch for the star of `i` and gathers it: its cells
    /// (from the cell recorded for `i`, across the faces that hold `i`),
    /// their circumcentres, and the neighbours of `i` in the order found.
    fn gather_star(&self, i: u32, s: &mut Scratch) {
        let n = self.dt.points().len();
        if s.seen.len() < n {
            s.seen.resize(n, 0);
        }
        s.stamp = s.stamp.wrapping_add(1);
        if s.stamp == 0 {
            s.seen.fill(0);
            s.stamp = 1;
        }
        if s.recent.is_empty() {
            let size = self
                .dt
                .mesh()
                .capacity()
                .next_power_of_two()
                .min(RECENT_CENTRES);
            s.recent = vec![(INFINITE, [f64::NAN; 3]); size];
        }
        s.edges.clear();
        s.centres.clear();
        s.star.clear();
        s.star_ids.clear();
        let mesh = self.dt.mesh();
        // Breadth first: the star is its own queue, each cell filled in
        // when its turn comes.
        let queue = |s: &mut Scratch, cell: u32| {
            s.star.push(StarCell {
                cell,
                ..StarCell::default()
            })
        };
        let first = self.dt.vertex_cell(i);
        s.star_ids.get_or_insert(u64::from(first), 0);
        queue(s, first);
        let mut t = 0;
        while t < s.star.len() {
            let c = s.star[t].cell;
            let v = mesh.vertices(c);
            let at_i = position(&v, i);
            let (mut others, mut across) = ([0; 3], [0; 3]);
            for (k, f) in (0..4).filter(|&f| f != at_i).enumerate() {
                let w = v[f];
                others[k] = w;
                let next = mesh.neighbour(c, f);
                let end = s.star.len() as u32;
                let known = s.star_ids.get_or_insert(u64::from(next), end);
                across[k] = known.unwrap_or(end);
                if known.is_none() {
                    // Its cell and cached centre are needed a few cells on.
                    mesh.prefetch(next);
                    prefetch(&s.recent[next as usize & (s.recent.len() - 1)]);
                    queue(s, next);
                }
                if w != INFINITE {
                    s.discover(w, t as u32);
                }
            }
            let finite = v[3] != INFINITE;
            let centre = if finite { self.centre(c, s) } else { [0.0; 3] };
            s.star[t] = StarCell {
                cell: c,
                others,
                across,
                finite,
                centre,
            };
            t += 1;
        }
    }

    /// The circumcentre of finite cell `c`, from the cache when it is there.
    #[inline(always)]
    fn centre(&self, c: u32, s: &mut Scratch) -> Vec3 {
        let mask = s.recent.len() - 1;
        let entry = &mut s.recent[c as usize & mask];
        if entry.0 != c {
            let v = self.canonical_vertices(c);
            let q = v.map(|w| self.dt.point(w));
            let centre = match self.dt.weights() {
                Some(weights) => orthocentre(q, v.map(|w| weights[w as usize])),
                None => circumcentre(q[0], q[1], q[2], q[3]),
            };
            *entry = (c, centre);
        }
        entry.1
    }

    /// The vertices of cell `c` in the canonical order: the rounding of its
    /// centre then does not depend on the order the cell lists them in.
    #[inline(always)]
    fn canonical_vertices(&self, c: u32) -> [u32; 4] {
        let mut v = self.dt.mesh().vertices(c);
        for (a, b) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
            if self.before(v[b], v[a]) {
                v.swap(a, b);
            }
        }
        v
    }

    /// The cells around the finite edge (i, j) of a bounded cell in the
    /// order [`ring_area`](Self::ring_area) fans their centres: from the
    /// cell leaving the first link vertex in the canonical order, towards
    /// the earlier of its two neighbours.
    fn canonical_ring(&self, i: u32, j: u32, start: u32) -> Vec<u32> {
        let (mut cells, mut links) = (Vec::new(), Vec::new());
        self.ring(i, j, start, |c, _, a, _| {
            cells.push(c);
            links.push(a);
        });
        let (first, forward) = self.fan_start(&links);
        cells.rotate_left(first);
        if !forward {
            // Cells first - 1, first - 2, ...: the cell that ends at the
            // first link vertex leads.
            cells.reverse();
        }
        cells
    }

    /// Where the canonical fan of a ring starts, cell k running from link
    /// vertex `links[k]` to `links[k + 1]`: at the first link vertex in the
    /// canonical order, forward (cells first, first + 1, ...) when its next
    /// link vertex comes before its previous one, else backward (cells
    /// first - 1, first - 2, ...).
    fn fan_start(&self, links: &[u32]) -> (usize, bool) {
        let n = links.len();
        let mut first = 0;
        for k in 1..n {
            if self.before(links[k], links[first]) {
                first = k;
            }
        }
        let after = if first + 1 == n { 0 } else { first + 1 };
        let before = if first == 0 { n - 1 } else { first - 1 };
        (first, self.before(links[after], links[before]))
    }

    /// [`before`](Self::before) as an ordering (no two vertices are equal).
    fn order(&self, v: u32, w: u32) -> std::cmp::Ordering {
        if self.before(v, w) {
            std::cmp::Ordering::Less
        } else {
            std::cmp::Ordering::Greater
        }
    }

    /// The volume of the bounded Laguerre cell of `i`, after `visit`, from
    /// exact orthocentres: the cell (convex) fanned from one of its vertices
    /// into tetrahedra over its facets' fans, which tile it, so their
    /// volumes add as absolute values; each is exact in integers
    /// (coordinates and weights scaled by a common power of two, every
    /// orthocentre a numerator over its own denominator: no gcd), rounded
    /// once, and the positive terms summed: a relative error of about
    /// (n + 3) eps for n tetrahedra.
    fn exact_volume(&self, i: u32, s: &Scratch) -> f64 {
        count(Stage::VolumeExact);
        use crate::geom::integer::{cross_int, det3_int, dot_int, lowest_exponent, scaled_integer};
        use num_bigint::BigInt;
        use num_traits::Zero;
        let weights = self.dt.weights().expect("a regular triangulation");
        let mesh = self.dt.mesh();
        // The facets in the canonical order, each fanned from its canonical
        // first cell, the apex the first of them all: the same terms in the
        // same order in every triangulation that holds the star.
        let mut edges: Vec<(u32, u32)> = s
            .edges
            .iter()
            .map(|&(j, t)| (j, s.star[t as usize].cell))
            .collect();
        edges.sort_by(|&(v, _), &(w, _)| self.order(v, w));
        let rings: Vec<Vec<u32>> = edges
            .iter()
            .map(|&(j, start)| self.canonical_ring(i, j, start))
            .collect();
        let mut cells: Vec<u32> = rings.iter().flatten().copied().collect();
        cells.sort_unstable();
        cells.dedup();
        let vertices: Vec<u32> = cells.iter().flat_map(|&c| mesh.vertices(c)).collect();
        // Coordinates over 2^low and weights over 2^(2 low) are integers.
        let low = lowest_exponent(vertices.iter().flat_map(|&v| self.dt.point(v).iter()))
            .min(lowest_exponent(vertices.iter().map(|&v| &weights[v as usize])).div_euclid(2));
        let point = |v: u32| self.dt.point(v).map(|x| scaled_integer(x, low));
        let weight = |v: u32| scaled_integer(weights[v as usize], 2 * low);
        // The orthocentre of cell c as numerators over one denominator.
        let centre = |c: u32| -> ([BigInt; 3], BigInt) {
            let v = self.canonical_vertices(c);
            let (a, w0) = (point(v[0]), weight(v[0]));
            let from_a = |k: usize| {
                let p = point(v[k]);
                [0, 1, 2].map(|m| &p[m] - &a[m])
            };
            let (ba, ca, da) = (from_a(1), from_a(2), from_a(3));
            let lift = |u: &[BigInt; 3], k: usize| dot_int(u, u) - (weight(v[k]) - &w0);
            let (x, y, z) = (
                cross_int(&ca, &da),
                cross_int(&da, &ba),
                cross_int(&ba, &ca),
            );
            let (hb, hc, hd) = (lift(&ba, 1), lift(&ca, 2), lift(&da, 3));
            let det = dot_int(&ba, &x);
            let two_det = &det + &det;
            let numerator =
                [0, 1, 2].map(|k| &a[k] * &two_det + &x[k] * &hb + &y[k] * &hc + &z[k] * &hd);
            (numerator, two_det)
        };
        let centres: std::collections::HashMap<u32, ([BigInt; 3], BigInt)> =
            cells.iter().map(|&c| (c, centre(c))).collect();
        // Relative to the apex (a vertex of the cell): c - apex is
        // relative[c] / (D_c D_apex).
        let apex = &centres[&rings[0][0]];
        let relative: std::collections::HashMap<u32, [BigInt; 3]> = centres
            .iter()
            .map(|(&c, (n, d))| (c, [0, 1, 2].map(|k| &n[k] * &apex.1 - &apex.0[k] * d)))
            .collect();
        let apex_cubed = &apex.1 * &apex.1 * &apex.1;
        let mut sum = 0.0;
        for ring in &rings {
            for k in 1..ring.len() - 1 {
                let [f, a, b] = [ring[0], ring[k], ring[k + 1]];
                let n = det3_int(&relative[&f], &relative[&a], &relative[&b]);
                if n.is_zero() {
                    continue;
                }
                let den = &centres[&f].1 * &centres[&a].1 * &centres[&b].1 * &apex_cubed;
                sum += quotient(&n, &den, 3 * low as i64);
            }
        }
        sum / 6.0
    }
    /// Exact: whether the facet dual to edge (i, j) has non-zero area.
    fn facet_has_area(&self, i: u32, j: u32, start: u32) -> bool {
        count(Stage::FacetAreaExact);
        let mesh = self.dt.mesh();
        let weights = self.dt.weights();
        let weight = |v: u32| weights.map_or(0.0, |w| w[v as usize]);
        // One cell per run of consecutive, exactly cospherical (with
        // weights: co-orthospherical) cells.
        let mut representatives: Vec<u32> = Vec::new();
        self.ring(i, j, start, |c, exit, _, _| {
            let v = mesh.vertices(c);
            let q = v.map(|v| self.dt.point(v));
            let next_link = mesh.link(c, exit);
            let n = link_cell(next_link);
            let u = mesh.vertices(n)[link_face(next_link)];
            let e = self.dt.point(u);
            let sign = match weights {
                Some(_) => power_test(q, e, [v[0], v[1], v[2], v[3], u].map(weight)),
                None => insphere_with(self.dt.arithmetic(), q[0], q[1], q[2], q[3], e),
            };
            if sign != Sign::Zero {
                representatives.push(n);
            }
        });
        if representatives.len() <= 2 {
            return false;
        }
        // Consecutive runs have distinct centres (one sphere through the
        // three shared vertices per centre), and a convex polygon with three
        // distinct vertices has zero area exactly when they are collinear.
        let cells: Vec<([&Vec3; 4], [f64; 4])> = representatives
            .iter()
            .map(|&c| {
                let v = mesh.vertices(c);
                (v.map(|v| self.dt.point(v)), v.map(weight))
            })
            .collect();
        !centres_collinear(&cells)
    }

    /// Calls `visit(c, exit, a, b)` for each cell c around the edge (i, j),
    /// in ring order from `start`: c's other vertices are a (at position
    /// `exit`, opposite the face to the next cell) and b (shared with it).
    fn ring(&self, i: u32, j: u32, start: u32, mut visit: impl FnMut(u32, usize, u32, u32)) {
        let mesh = self.dt.mesh();
        let mut c = start;
        let v = mesh.vertices(c);
        let mut exit = (0..4).find(|&k| v[k] != i && v[k] != j).unwrap();
        loop {
            let v = mesh.vertices(c);
            // Positions 0 + 1 + 2 + 3 = 6: the fourth is what the other
            // three leave.
            let kept = 6 - exit - position(&v, i) - position(&v, j);
            visit(c, exit, v[exit], v[kept]);
            c = mesh.neighbour(c, exit);
            if c == start {
                return;
            }
            exit = position(&mesh.vertices(c), v[kept]);
        }
    }
}

/// |n / d| times 2^scale, to within a rounding (d not zero): the quotient
/// taken to 64 bits in integers, then rounded to f64 and scaled.
fn quotient(n: &num_bigint::BigInt, d: &num_bigint::BigInt, scale: i64) -> f64 {
    use num_traits::ToPrimitive;
    let (n, d) = (n.magnitude(), d.magnitude());
    let shift = n.bits() as i64 - d.bits() as i64 - 64;
    let q = if shift >= 0 {
        n / (d << shift as u64)
    } else {
        (n << (-shift) as u64) / d
    };
    let mut x = q.to_f64().expect("64 bits");
    // 2^(shift + scale), in steps that neither overflow nor underflow.
    let mut e = shift + scale;
    while e != 0 {
        let step = e.clamp(-1000, 1000);
        x *= 2f64.powi(step as i32);
        e -= step;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quotient is the f64 nearest |n / d| 2^scale, to an ulp, for
    /// small and huge integers and scales.
    #[test]
    fn quotients_round_once() {
        use num_bigint::BigInt;
        let big = |x: i64, shift: u32| BigInt::from(x) << shift;
        assert_eq!(quotient(&BigInt::from(1), &BigInt::from(4), 0), 0.25);
        assert_eq!(quotient(&BigInt::from(-6), &BigInt::from(3), 5), 64.0);
        let third = quotient(&big(1, 3000), &big(3, 3000), 0);
        assert!((third - 1.0 / 3.0).abs() <= f64::EPSILON / 3.0);
        // 7 2^10 / 2^2000 scaled by 2^1900: 7 2^-90, from far out of range.
        assert_eq!(
            quotient(&big(7, 10), &big(1, 2000), 1900),
            7.0 * 2f64.powi(-90)
        );
        assert_eq!(quotient(&big(1, 1500), &BigInt::from(1), -1500), 1.0);
    }

    /// A point amid 300 points on a sphere: its star has some 600 cells,
    /// far more than a fresh star map holds (it grows), and every sphere
    /// point is its neighbour.
    #[test]
    fn a_large_star_is_gathered_whole() {
        let mut points: Vec<[f64; 3]> = (0..300)
            .map(|k| {
                // A Fibonacci sphere.
                let z = 1.0 - (2 * k + 1) as f64 / 300.0;
                let r = (1.0 - z * z).sqrt();
                let t = k as f64 * 2.399_963_229_728_653;
                [r * t.cos(), r * t.sin(), z]
            })
            .collect();
        points.push([0.01, 0.02, 0.03]);
        let dt = Delaunay3::new(points).unwrap();
        let cell = Voronoi3::new(&dt).cell(300, &mut Scratch::default());
        assert_eq!(cell.facets.len(), 300);
        // Inside the ball of radius 1/2 + 0.04 about the centre, and
        // holding the one of radius 1/2 - 0.04.
        let v = cell.volume.unwrap();
        let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        assert!(v > ball(0.46) && v < ball(0.54), "{v}");
    }

    /// The centre of a unit cube among its eight corners: its cell is the
    /// octahedron |x| + |y| + |z| <= 3/4 about it (each corner's bisector
    /// plane), of volume 4/3 (3/4)^3 = 9/16, with eight equal triangular
    /// facets of area sqrt(3)/2 (3/4)^2; the corners' cells are unbounded.
    #[test]
    fn the_centre_of_a_cube_has_an_octahedral_cell() {
        let mut points: Vec<[f64; 3]> = (0..8)
            .map(|k| [(k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64])
            .collect();
        points.push([0.5; 3]);
        let dt = Delaunay3::new(points).unwrap();
        let cells = Voronoi3::new(&dt).cells(&[8, 0]);
        let centre = &cells[0];
        assert!((centre.volume.unwrap() - 9.0 / 16.0).abs() < 1e-15);
        assert_eq!(centre.facets.len(), 8);
        let area = 3f64.sqrt() / 2.0 * 0.75f64.powi(2);
        for f in &centre.facets {
            assert!((f.area - area).abs() < 1e-15, "{}", f.area);
        }
        let mut neighbours: Vec<u32> = centre.facets.iter().map(|f| f.neighbour).collect();
        neighbours.sort_unstable();
        assert_eq!(neighbours, (0..8).collect::<Vec<u32>>());
        assert_eq!(cells[1].volume, None);
    }
}
