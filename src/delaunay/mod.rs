//! Incremental 3D Delaunay tetrahedralization, and the regular (weighted
//! Delaunay) one of weighted points, whose dual is the Laguerre (power)
//! diagram.
//!
//! Bowyer–Watson cavity insertion with an infinite vertex (so the convex hull
//! needs no special case), a visibility walk from the last created cell, a
//! BRIO + Hilbert insertion order, and the perturbed in-sphere test so that
//! cospherical input is triangulated without flat cells. With weights the
//! in-sphere test is the power test ([`crate::geom::power`]); a point whose
//! power cell is empty conflicts with no cell and is left out (hidden), and
//! an insertion whose cavity swallows every cell of a vertex hides that
//! vertex. Topology lives in
//! [`mesh`] and knows no coordinates; this module adds the geometry.
//!
//! Conventions: every finite cell is positively oriented
//! ([`orient3d`](crate::geom::orient3d) `Positive`). An infinite cell is
//! oriented so that replacing its infinite vertex by a point beyond its hull
//! facet gives a positive tetrahedron.

pub(crate) mod epoch_map;
mod error;
pub mod mesh;
mod order;
pub mod tuning;
pub mod validate;

pub use error::{describe_problem, DelaunayError};
pub use mesh::INFINITE;

use crate::delaunay::tuning::{CELLS_PER_POINT, ORDER_SEED};
use crate::geom::perturbed::insphere_perturbed_with;
use crate::geom::power::power_test_perturbed;
use crate::geom::predicates::{
    check_coordinate, collinear3d, insphere_bound, insphere_static, orient3d, orient3d_with,
    Arithmetic, Sign,
};
use crate::geom::vector::bounding_box;
use epoch_map::EpochMap;
use mesh::{link, link_cell, link_face, TetMesh};

/// A Delaunay tetrahedralization of a point set.
#[derive(Clone, Debug)]
pub struct Delaunay3 {
    points: Vec<[f64; 3]>,
    mesh: TetMesh,
    /// One cell incident to each vertex.
    vertex_cell: Vec<u32>,
    /// Where the next walk starts.
    last_cell: u32,
    /// Exact unless the fragile naive baseline was asked for.
    arithmetic: Arithmetic,
    /// The in-sphere filter's bound for any five of the points
    /// ([`insphere_static`]): most tests are decided without the bound of
    /// their own coordinates.
    insphere_bound: f64,
    /// Each point's weight (a regular triangulation), or none (Delaunay).
    weights: Option<Vec<f64>>,
    /// The largest weight (0 without weights).
    max_weight: f64,
    /// Per vertex, in a regular triangulation: left out, its power cell
    /// empty (no incident cell).
    hidden: Vec<bool>,
    scratch: Scratch,
}

/// Reused buffers of the insertion, so that inserting allocates nothing.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// Per cell: [`IN_CONFLICT`], [`TESTED_CLEAR`] or 0, set by a cavity
    /// search and cleared at its end (a byte a cell, not an epoch's four).
    mark: Vec<u8>,
    /// Counts the cavities (weighted insertions mark vertices with it).
    epoch: u32,
    stack: Vec<u32>,
    conflicts: Vec<u32>,
    /// Cavity boundary: (new cell's vertices, face towards outside, outer link).
    boundary: Vec<([u32; 4], usize, u32)>,
    /// The first-seen inner face of the new cells on each cavity edge (the
    /// edge opposite the new point), waiting for its twin.
    inner: EpochMap,
    /// The inner faces found twice, as (first link, second link); the
    /// first `twins` entries of a fill are its own.
    twins: Vec<(u32, u32)>,
    /// State of the walk's xorshift generator.
    walk_rng: u32,
    /// Weighted insertions: the vertices of the conflict cells, and per
    /// vertex the epoch of the last cavity whose boundary held it.
    cavity_vertices: Vec<u32>,
    on_boundary: Vec<u32>,
}

/// A cell's mark in a cavity search: in conflict with the new point, or
/// tested and not (0: not yet tested).
const IN_CONFLICT: u8 = 1;
const TESTED_CLEAR: u8 = 2;

impl Scratch {
    /// Marks for `cells` cells; new ones clear.
    fn size_marks(&mut self, cells: usize) {
        if self.mark.len() < cells {
            self.mark.resize(cells, 0);
        }
    }
}

impl Delaunay3 {
    /// Triangulates `points`. Vertex `i` of the result is `points[i]`.
    pub fn new(points: Vec<[f64; 3]>) -> Result<Self, DelaunayError> {
        Self::with_arithmetic(points, Arithmetic::Exact)
    }

    /// Triangulates with the signs of the given arithmetic. Anything but
    /// `Exact` may fail or loop on degenerate input: for the stability matrix.
    pub fn with_arithmetic(
        points: Vec<[f64; 3]>,
        arithmetic: Arithmetic,
    ) -> Result<Self, DelaunayError> {
        Self::build(points, None, arithmetic)
    }

    /// The regular triangulation of `points` with `weights` (a point's
    /// power distance to x is |x - p|^2 - w; for spheres w = r^2). Points
    /// whose power cell is empty are hidden ([`is_hidden`](Self::is_hidden)).
    pub fn regular(points: Vec<[f64; 3]>, weights: Vec<f64>) -> Result<Self, DelaunayError> {
        assert_eq!(points.len(), weights.len(), "a weight per point");
        check_weights(&weights, 0)?;
        Self::build(points, Some(weights), Arithmetic::Exact)
    }

    fn build(
        points: Vec<[f64; 3]>,
        weights: Option<Vec<f64>>,
        arithmetic: Arithmetic,
    ) -> Result<Self, DelaunayError> {
        check_points(&points, 0)?;
        let n = points.len();
        if n < 4 {
            return Err(DelaunayError::TooFewPoints(n));
        }
        let mut order = order::brio_hilbert(&points, ORDER_SEED);
        let first = initial_simplex(&points, &mut order)?;
        let weighted = weights.is_some();
        let insphere_bound = static_bound(&points);
        let mut dt = Delaunay3 {
            vertex_cell: vec![u32::MAX; n],
            points,
            mesh: TetMesh::with_capacity((CELLS_PER_POINT * n as f64) as usize),
            last_cell: 0,
            arithmetic,
            insphere_bound,
            max_weight: weights
                .as_ref()
                .map_or(0.0, |w| w.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
            weights,
            hidden: if weighted { vec![false; n] } else { Vec::new() },
            scratch: Scratch {
                walk_rng: 0x9e37_79b9,
                ..Scratch::default()
            },
        };
        dt.start(first);
        for &v in &order[4..] {
            dt.insert(v)?;
        }
        dt.release_marks();
        Ok(dt)
    }

    /// Adds more points; they get the indices that follow the existing ones.
    pub fn extend(&mut self, more: &[[f64; 3]]) -> Result<(), DelaunayError> {
        assert!(
            self.weights.is_none(),
            "weighted points are added with weights"
        );
        self.add(more)
    }

    /// Adds more weighted points to a regular triangulation.
    pub fn extend_regular(
        &mut self,
        more: &[[f64; 3]],
        weights: &[f64],
    ) -> Result<(), DelaunayError> {
        assert_eq!(more.len(), weights.len(), "a weight per point");
        let base = self.points.len();
        check_weights(weights, base)?;
        self.weights
            .as_mut()
            .expect("a regular triangulation")
            .extend_from_slice(weights);
        self.max_weight = weights.iter().copied().fold(self.max_weight, f64::max);
        self.hidden.resize(base + more.len(), false);
        self.add(more)
    }

    fn add(&mut self, more: &[[f64; 3]]) -> Result<(), DelaunayError> {
        let base = self.points.len();
        check_points(more, base)?;
        self.points.extend_from_slice(more);
        self.insphere_bound = static_bound(&self.points);
        self.vertex_cell.resize(self.points.len(), u32::MAX);
        self.scratch.size_marks(self.mesh.capacity());
        for v in order::brio_hilbert(more, ORDER_SEED) {
            self.insert(base as u32 + v)?;
        }
        self.release_marks();
        Ok(())
    }

    /// Frees the per-cell marks between insertions (all clear, so they
    /// come back as zeros).
    fn release_marks(&mut self) {
        self.scratch.mark = Vec::new();
    }

    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    pub fn point(&self, v: u32) -> &[f64; 3] {
        &self.points[v as usize]
    }

    pub fn arithmetic(&self) -> Arithmetic {
        self.arithmetic
    }

    /// The weights of a regular triangulation.
    pub fn weights(&self) -> Option<&[f64]> {
        self.weights.as_deref()
    }

    /// The largest weight of a regular triangulation (0 without weights).
    pub fn max_weight(&self) -> f64 {
        self.max_weight
    }

    /// Whether vertex `v` was left out of a regular triangulation: its
    /// power cell is empty.
    pub fn is_hidden(&self, v: u32) -> bool {
        self.hidden.get(v as usize).copied().unwrap_or(false)
    }

    /// The weights of a finite cell's vertices and of `v`, for the power
    /// test.
    fn weights_of(&self, weights: &[f64], c: u32, v: u32) -> [f64; 5] {
        let q = self.mesh.vertices(c);
        let w = |u: u32| weights[u as usize];
        [w(q[0]), w(q[1]), w(q[2]), w(q[3]), w(v)]
    }

    pub fn mesh(&self) -> &TetMesh {
        &self.mesh
    }

    /// A cell incident to vertex `v`.
    pub fn vertex_cell(&self, v: u32) -> u32 {
        self.vertex_cell[v as usize]
    }

    /// Live finite cells, as vertex quadruples.
    pub fn finite_cells(&self) -> impl Iterator<Item = [u32; 4]> + '_ {
        self.mesh
            .live_cells()
            .filter(|&c| !self.mesh.is_infinite(c))
            .map(|c| self.mesh.vertices(c))
    }

    /// Checks every invariant exactly; see [`validate`].
    pub fn validate(&self) -> Result<(), validate::Invalid> {
        validate::validate(self)
    }

    /// Coordinates of a finite cell's vertices.
    fn coords(&self, c: u32) -> [&[f64; 3]; 4] {
        self.mesh.vertices(c).map(|v| &self.points[v as usize])
    }

    /// The first cell and its four infinite neighbours.
    fn start(&mut self, mut v: [u32; 4]) {
        let p = |i: u32| &self.points[i as usize];
        if orient3d(p(v[0]), p(v[1]), p(v[2]), p(v[3])) == Sign::Negative {
            v.swap(2, 3);
        }
        let mut cells = vec![self.mesh.create(v)];
        for f in 0..4 {
            // Replace vertex f by infinity and swap two others: the infinite
            // cell then has the opposite orientation of the shared facet.
            // The even permutation that then brings infinity last keeps it.
            let mut w = v;
            w[f] = INFINITE;
            let (i, j) = if f < 2 { (2, 3) } else { (0, 1) };
            w.swap(i, j);
            let w = match f {
                0 => [w[3], w[2], w[1], w[0]],
                1 => [w[2], w[3], w[0], w[1]],
                2 => [w[1], w[0], w[3], w[2]],
                _ => w,
            };
            cells.push(self.mesh.create(w));
        }
        self.mesh.join_by_faces(&cells);
        for &c in &cells {
            self.touch(c);
        }
        self.last_cell = cells[0];
    }

    /// Records `c` as the incident cell of its vertices and sizes the marks.
    fn touch(&mut self, c: u32) {
        for v in self.mesh.vertices(c) {
            if v != INFINITE {
                self.vertex_cell[v as usize] = c;
            }
        }
        self.scratch.size_marks(self.mesh.capacity());
    }

    /// Whether vertex `v` lies inside the (perturbed) circumsphere of cell
    /// `c` (with weights: has negative power to its orthosphere); for an
    /// infinite cell, beyond its hull facet, or in its plane inside the
    /// facet's circumcircle.
    fn in_conflict(&self, c: u32, v: u32) -> bool {
        self.in_conflict_with(self.arithmetic, c, v)
    }

    fn in_conflict_with(&self, arithmetic: Arithmetic, c: u32, v: u32) -> bool {
        let p = &self.points[v as usize];
        let sphere = |c: u32, q: [&[f64; 3]; 4]| match &self.weights {
            None => match insphere_static(self.insphere_bound, q[0], q[1], q[2], q[3], p) {
                Some(sign) => sign == Sign::Positive,
                None => insphere_perturbed_with(arithmetic, q, p) == Sign::Positive,
            },
            Some(w) => power_test_perturbed(q, p, self.weights_of(w, c, v)) == Sign::Positive,
        };
        let v = self.mesh.vertices(c);
        let point = |u: u32| &self.points[u as usize];
        if v[3] != INFINITE {
            return sphere(c, v.map(point));
        }
        match orient3d_with(arithmetic, point(v[0]), point(v[1]), point(v[2]), p) {
            Sign::Positive => true,
            Sign::Negative => false,
            // In the facet's plane the circumsphere of the finite neighbour
            // cuts out the facet's circumcircle, and its perturbed test
            // decides ties the same way.
            Sign::Zero => {
                let n = self.mesh.neighbour(c, 3);
                sphere(n, self.coords(n))
            }
        }
    }

    /// A cell whose conflict region contains `p`: a finite cell whose closure
    /// holds it, or an infinite cell whose facet it lies strictly beyond.
    fn locate(&mut self, p: &[f64; 3]) -> u32 {
        let mut c = self.last_cell;
        if self.mesh.is_infinite(c) {
            c = self.mesh.neighbour(c, 3);
        }
        let mut previous = u32::MAX;
        'walk: loop {
            // A random first face keeps the walk from cycling on degenerate input.
            let r = &mut self.scratch.walk_rng;
            *r ^= *r << 13;
            *r ^= *r >> 17;
            *r ^= *r << 5;
            let start = (*r >> 7) as usize;
            let corners = self.coords(c);
            for k in 0..4 {
                let f = (start + k) & 3;
                let n = self.mesh.neighbour(c, f);
                if n == previous {
                    continue;
                }
                let mut q = corners;
                q[f] = p;
                if orient3d_with(self.arithmetic, q[0], q[1], q[2], q[3]) == Sign::Negative {
                    if self.mesh.is_infinite(n) {
                        return n;
                    }
                    previous = c;
                    c = n;
                    continue 'walk;
                }
            }
            return c;
        }
    }

    /// Inserts vertex `v` (its point already stored).
    fn insert(&mut self, v: u32) -> Result<(), DelaunayError> {
        let p = self.points[v as usize];
        let located = self.locate(&p);
        let weight = |u: u32| self.weights.as_ref().map(|w| w[u as usize]);
        for w in self.mesh.vertices(located) {
            if w != INFINITE && self.points[w as usize] == p && weight(w) == weight(v) {
                return Err(DelaunayError::Duplicate {
                    first: w.min(v) as usize,
                    second: w.max(v) as usize,
                    at: p,
                });
            }
        }
        if self.weights.is_some() && !self.in_conflict(located, v) {
            // Below no cell's orthosphere: the power cell is empty.
            self.hidden[v as usize] = true;
            return Ok(());
        }
        self.find_cavity(located, v);
        self.fill_cavity(v)?;
        Ok(())
    }

    /// Collects the cells in conflict with `p` (a connected set containing
    /// `start`) and the facets on the cavity's boundary.
    fn find_cavity(&mut self, start: u32, v: u32) {
        let mut s = std::mem::take(&mut self.scratch);
        s.epoch += 1;
        s.stack.clear();
        s.conflicts.clear();
        s.boundary.clear();
        s.mark[start as usize] = IN_CONFLICT;
        s.stack.push(start);
        while let Some(c) = s.stack.pop() {
            s.conflicts.push(c);
            for f in 0..4 {
                let l = self.mesh.link(c, f);
                let n = link_cell(l);
                let mark = s.mark[n as usize];
                if mark == IN_CONFLICT {
                    continue;
                }
                if mark != TESTED_CLEAR {
                    if self.in_conflict(n, v) {
                        s.mark[n as usize] = IN_CONFLICT;
                        s.stack.push(n);
                        continue;
                    }
                    s.mark[n as usize] = TESTED_CLEAR;
                }
                s.boundary.push((self.mesh.vertices(c), f, l));
            }
        }
        // Every marked cell is in the cavity or beyond one of its facets.
        for &c in &s.conflicts {
            s.mark[c as usize] = 0;
        }
        for &(_, _, l) in &s.boundary {
            s.mark[link_cell(l) as usize] = 0;
        }
        self.scratch = s;
    }

    /// Replaces the cavity by the cells joining `v` to its boundary facets.
    /// With weights, the vertices inside the cavity (on none of its
    /// boundary facets) are hidden by `v`.
    fn fill_cavity(&mut self, v: u32) -> Result<(), DelaunayError> {
        let mut s = std::mem::take(&mut self.scratch);
        let weighted = self.weights.is_some();
        if weighted {
            s.cavity_vertices.clear();
            for &c in &s.conflicts {
                s.cavity_vertices.extend(self.mesh.vertices(c));
            }
            s.on_boundary.resize(self.points.len(), 0);
            for &(verts, f, _) in &s.boundary {
                for (k, &w) in verts.iter().enumerate() {
                    if k != f && w != INFINITE {
                        s.on_boundary[w as usize] = s.epoch;
                    }
                }
            }
        }
        for &c in &s.conflicts {
            self.mesh.destroy(c);
        }
        s.inner.clear();
        // A new cell per boundary facet, three inner faces each, paired.
        let mut twins = 0;
        s.twins
            .resize(s.twins.len().max(3 * s.boundary.len() / 2 + 1), (0, 0));
        for &(mut verts, f, outer) in &s.boundary {
            // Putting v where the conflict cell had its vertex f keeps the
            // orientation: v sees the facet from the same side.
            verts[f] = v;
            let c = self.mesh.create(verts);
            self.mesh.set_link(c, f, outer);
            self.mesh
                .set_link(link_cell(outer), link_face(outer), link(c, f));
            for (j, [x, y]) in FACET_EDGES[f] {
                // Face j holds v and the edge (x, y) of the facet, the one
                // not touching vertex j.
                let e = [verts[x], verts[y]];
                let key = (u64::from(e[0].min(e[1])) << 32) | u64::from(e[0].max(e[1]));
                // Each inner face is shared by exactly two new cells: the
                // second to file it is joined to the first, after the loop.
                let (found, first) = s.inner.file(key, link(c, j));
                if twins == s.twins.len() {
                    // More pairs than a ball's inner faces make: the
                    // predicates (only inexact ones can) contradicted
                    // themselves.
                    return Err(DelaunayError::Inconsistent(v as usize));
                }
                s.twins[twins] = (first, link(c, j));
                twins += usize::from(found);
            }
            for &w in &verts {
                if w != INFINITE {
                    self.vertex_cell[w as usize] = c;
                }
            }
            self.last_cell = c;
        }
        for &(a, b) in &s.twins[..twins] {
            self.mesh
                .join(link_cell(a), link_face(a), link_cell(b), link_face(b));
        }
        if weighted {
            for &w in &s.cavity_vertices {
                if w != INFINITE && s.on_boundary[w as usize] != s.epoch {
                    self.hidden[w as usize] = true;
                    self.vertex_cell[w as usize] = u32::MAX;
                }
            }
        }
        s.size_marks(self.mesh.capacity());
        self.scratch = s;
        Ok(())
    }
}

/// For the facet opposite vertex f: each other vertex j with the two
/// positions left besides f and j.
const FACET_EDGES: [[(usize, [usize; 2]); 3]; 4] = [
    [(1, [2, 3]), (2, [1, 3]), (3, [1, 2])],
    [(0, [2, 3]), (2, [0, 3]), (3, [0, 2])],
    [(0, [1, 3]), (1, [0, 3]), (3, [0, 1])],
    [(0, [1, 2]), (1, [0, 2]), (2, [0, 1])],
];

/// The in-sphere filter's bound over the extents of `points` on each axis,
/// which no two of them differ by more than (rounding is monotone).
fn static_bound(points: &[[f64; 3]]) -> f64 {
    let [lo, hi] = bounding_box(points);
    insphere_bound([0, 1, 2].map(|k| hi[k] - lo[k]))
}

/// Checks that every weight is finite; `base` offsets the reported index.
fn check_weights(weights: &[f64], base: usize) -> Result<(), DelaunayError> {
    match weights.iter().position(|w| !w.is_finite()) {
        Some(k) => Err(DelaunayError::BadWeight {
            index: base + k,
            weight: weights[k],
        }),
        None => Ok(()),
    }
}

/// Checks every coordinate; `base` offsets the reported index.
fn check_points(points: &[[f64; 3]], base: usize) -> Result<(), DelaunayError> {
    for (i, p) in points.iter().enumerate() {
        for &x in p {
            if let Err(problem) = check_coordinate(x) {
                return Err(DelaunayError::BadCoordinate {
                    index: base + i,
                    coords: *p,
                    problem,
                });
            }
        }
    }
    Ok(())
}

/// Moves four affinely independent points to the front of `order` and
/// returns them, or says why none exist.
fn initial_simplex(points: &[[f64; 3]], order: &mut [u32]) -> Result<[u32; 4], DelaunayError> {
    let n = order.len();
    let at = |order: &[u32], k: usize| points[order[k] as usize];
    let a = at(order, 0);
    let second = (1..n)
        .find(|&k| at(order, k) != a)
        .ok_or(DelaunayError::Duplicate {
            first: order[0].min(order[1]) as usize,
            second: order[0].max(order[1]) as usize,
            at: a,
        })?;
    order.swap(1, second);
    let b = at(order, 1);
    let third = (2..n)
        .find(|&k| !collinear3d(&a, &b, &at(order, k)))
        .ok_or(DelaunayError::Collinear(n))?;
    order.swap(2, third);
    let c = at(order, 2);
    let fourth = (3..n)
        .find(|&k| orient3d(&a, &b, &c, &at(order, k)) != Sign::Zero)
        .ok_or(DelaunayError::Coplanar(n))?;
    order.swap(3, fourth);
    Ok([order[0], order[1], order[2], order[3]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_points(n: usize, seed: u64) -> Vec<[f64; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect()
    }

    fn grid(side: usize) -> Vec<[f64; 3]> {
        let mut p = Vec::new();
        for i in 0..side {
            for j in 0..side {
                for k in 0..side {
                    p.push([i as f64, j as f64, k as f64]);
                }
            }
        }
        p
    }

    /// Each cavity search leaves every mark clear, on random points and on
    /// a lattice (cospherical: many cells tested and not in conflict).
    #[test]
    fn cavity_marks_are_clear_after_each_insertion() {
        for (first, more) in [
            (random_points(40, 7), random_points(200, 8)),
            (
                grid(3),
                grid(5).iter().map(|p| p.map(|x| 0.5 * x + 0.1)).collect(),
            ),
        ] {
            let mut dt = Delaunay3::new(first).unwrap();
            let base = dt.points.len();
            dt.points.extend_from_slice(&more);
            dt.vertex_cell.resize(dt.points.len(), u32::MAX);
            dt.scratch.size_marks(dt.mesh.capacity());
            for v in base..dt.points.len() {
                dt.insert(v as u32).unwrap();
                assert!(dt.scratch.mark.iter().all(|&w| w == 0), "after {v}");
            }
            dt.validate().unwrap();
        }
    }

    #[test]
    fn random_points_validate() {
        for (n, seed) in [(4, 1), (5, 2), (50, 3), (2000, 4)] {
            let dt = Delaunay3::new(random_points(n, seed)).unwrap();
            dt.validate().unwrap();
        }
    }

    #[test]
    fn cubic_grid_validates() {
        let dt = Delaunay3::new(grid(5)).unwrap();
        dt.validate().unwrap();
        // 4^3 unit cubes, each split into cells of total volume 1: count the
        // finite volume exactly as a sum of orientations.
        let volume: f64 = dt
            .finite_cells()
            .map(|v| {
                let q = v.map(|i| dt.points()[i as usize]);
                crate::geom::predicates::orient3d_value(&q[0], &q[1], &q[2], &q[3]) / 6.0
            })
            .sum();
        assert!((volume - 64.0).abs() < 1e-12);
    }

    #[test]
    fn points_on_a_sphere_validate() {
        // Exactly cospherical: integer points with x^2 + y^2 + z^2 = 25.
        let mut p = Vec::new();
        for x in -5i32..=5 {
            for y in -5i32..=5 {
                for z in -5i32..=5 {
                    if x * x + y * y + z * z == 25 {
                        p.push([x as f64, y as f64, z as f64]);
                    }
                }
            }
        }
        assert!(p.len() > 20);
        let dt = Delaunay3::new(p).unwrap();
        dt.validate().unwrap();
    }

    #[test]
    fn extend_keeps_delaunay() {
        let mut dt = Delaunay3::new(random_points(300, 9)).unwrap();
        dt.extend(&random_points(300, 10)).unwrap();
        assert_eq!(dt.points().len(), 600);
        dt.validate().unwrap();
    }

    /// Equal weights give the Delaunay triangulation itself, cell for cell.
    #[test]
    fn equal_weights_are_delaunay() {
        for points in [random_points(500, 21), grid(4)] {
            let n = points.len();
            let plain = Delaunay3::new(points.clone()).unwrap();
            let regular = Delaunay3::regular(points, vec![0.3; n]).unwrap();
            regular.validate().unwrap();
            let cells = |dt: &Delaunay3| {
                let m = dt.mesh();
                (0..m.capacity() as u32)
                    .map(|c| (m.is_alive(c), m.vertices(c)))
                    .collect::<Vec<_>>()
            };
            assert!(cells(&plain) == cells(&regular));
            assert!((0..n as u32).all(|v| !regular.is_hidden(v)));
        }
    }

    /// Random weights, large enough that many points are hidden (some as
    /// they come, some later by a heavier neighbour), on random points and
    /// on a grid (whose cospherical ties the perturbation breaks); and
    /// pairs of coincident points of different weights, of which exactly
    /// the lighter is hidden.
    #[test]
    fn weighted_points_give_a_regular_triangulation() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for (points, spread) in [
            (random_points(800, 22), 0.02),
            (grid(5), 3.0),
            (random_points(200, 23), 0.0),
        ] {
            let mut points = points;
            let mut weights: Vec<f64> = points
                .iter()
                .map(|_| spread * rng.random::<f64>())
                .collect();
            if spread == 0.0 {
                // Coincident pairs: the lighter one must be hidden.
                for k in 0..100 {
                    points.push(points[k]);
                    weights.push(if k % 2 == 0 { 1e-5 } else { -1e-5 });
                }
            }
            let n = points.len();
            let dt = Delaunay3::regular(points, weights).unwrap();
            dt.validate().unwrap();
            let hidden = (0..n as u32).filter(|&v| dt.is_hidden(v)).count();
            assert!(hidden > 0, "some points are hidden");
            if spread == 0.0 {
                // Too light to hide anything but their twins.
                assert_eq!(hidden, 100);
                for k in 0..100u32 {
                    let (lighter, heavier) = if k % 2 == 0 {
                        (k, 200 + k)
                    } else {
                        (200 + k, k)
                    };
                    assert!(dt.is_hidden(lighter) && !dt.is_hidden(heavier), "{k}");
                }
            }
        }
        let mut p = random_points(10, 1);
        p[4] = p[2];
        let e = Delaunay3::regular(p.clone(), vec![1.0; 10]).unwrap_err();
        assert!(matches!(
            e,
            DelaunayError::Duplicate {
                first: 2,
                second: 4,
                ..
            }
        ));
        let mut w = vec![1.0; 10];
        w[6] = f64::NAN;
        let e = Delaunay3::regular(random_points(10, 1), w).unwrap_err();
        assert_eq!(
            e.to_string(),
            "point 6 has the weight NaN: weights must be finite"
        );
    }

    #[test]
    fn errors_name_the_culprit() {
        let e = Delaunay3::new(random_points(3, 1)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a 3D triangulation needs at least 4 points, got 3"
        );

        let mut p = random_points(10, 1);
        p[7] = p[3];
        let e = Delaunay3::new(p).unwrap_err();
        assert!(matches!(e, DelaunayError::Duplicate { .. }));
        let msg = e.to_string();
        assert!(msg.contains("points 3 and 7"), "{msg}");

        let mut p = random_points(10, 1);
        p[5][1] = f64::NAN;
        let msg = Delaunay3::new(p).unwrap_err().to_string();
        assert!(msg.starts_with("point 5 has a NaN"), "{msg}");

        let coplanar: Vec<[f64; 3]> = random_points(20, 2)
            .iter()
            .map(|q| [q[0], q[1], 0.5])
            .collect();
        assert_eq!(
            Delaunay3::new(coplanar).unwrap_err(),
            DelaunayError::Coplanar(20)
        );

        let line: Vec<[f64; 3]> = (0..6).map(|i| [i as f64, 2.0 * i as f64, 0.0]).collect();
        assert_eq!(
            Delaunay3::new(line).unwrap_err(),
            DelaunayError::Collinear(6)
        );

        let same = vec![[1.0, 2.0, 3.0]; 5];
        assert!(matches!(
            Delaunay3::new(same).unwrap_err(),
            DelaunayError::Duplicate { .. }
        ));

        let mut p = random_points(10, 1);
        p[2][0] = 1e-60;
        assert!(Delaunay3::new(p)
            .unwrap_err()
            .to_string()
            .starts_with("point 2 has a non-zero coordinate below"));
    }
}
