//! Minkowski tensors of cells (Schröder-Turk et al., "Disordered spherical
//! bead packs are anisotropic", EPL 90, 34001, 2010; "Minkowski tensor shape
//! analysis of cellular, granular and porous structures", Adv. Mater. 23,
//! 2535, 2011): the surface tensor W1^{0,2} = (1/d) sum over facets of
//! A_f n_f (x) n_f (d = 3; in 2D over edges, d = 2) and the volume tensor
//! W0^{2,0} = integral over the cell of (r - c) (x) (r - c) about its
//! centroid c; their eigenvalues and the anisotropy index
//! beta = lambda_min / lambda_max of each (1 for an isotropic cell).
//!
//! A cell is known to the analysis by its facets: the neighbour across each
//! and the facet's area, not its corners. The facets' planes (bisectors, or
//! radical planes of Laguerre cells) bound the cell, so the polytope is
//! rebuilt by cutting a cube around the sphere's centre with them, each
//! face kept as its polygon of corners. The integrals are then exact for the
//! polytope (up to rounding): fan each face into triangles and sum the
//! moments of the tetrahedra (triangles in 2D) they span with the centre.
//! A plane through a corner, as in lattices, leaves at most a face or an
//! edge of no size, which adds nothing.

use super::stats::Histogram;
use super::tuning::BETA_BINS;
use crate::geom::vector::{cross, dot, sub, Vec3};
use nalgebra::{Matrix2, Matrix3};
use std::cell::RefCell;

/// The cell lies in { x : x . normal <= offset }, x measured from the
/// sphere's centre; `normal` has length 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace<const D: usize> {
    pub normal: [f64; D],
    pub offset: f64,
}

impl<const D: usize> HalfSpace<D> {
    /// The half-space of the centre's side of the radical plane of two
    /// spheres of weights (squared radii) `weights[0]` (the centre's) and
    /// `weights[1]`, the second at `bond` from the first; equal weights
    /// give the bisector (offset |bond| / 2).
    pub fn towards(bond: &[f64; D], weights: [f64; 2]) -> HalfSpace<D> {
        let length2: f64 = bond.iter().map(|x| x * x).sum();
        let length = length2.sqrt();
        HalfSpace {
            normal: bond.map(|x| x / length),
            offset: (length2 + weights[0] - weights[1]) / (2.0 * length),
        }
    }
}

/// The rank-2 Minkowski tensors of a cell, and its size and centroid
/// (measured from the sphere's centre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tensors<const D: usize> {
    /// Volume (2D: area).
    pub volume: f64,
    pub centroid: [f64; D],
    /// W1^{0,2} = (1/D) sum_f A_f n_f (x) n_f; its trace is W1 = A / D.
    pub surface: [[f64; D]; D],
    /// W0^{2,0} about the centroid.
    pub second_moment: [[f64; D]; D],
}

/// The eigenvalues of a cell's two tensors, ascending.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellShape<const D: usize> {
    pub surface: [f64; D],
    pub volume: [f64; D],
}

impl<const D: usize> CellShape<D> {
    /// beta of W1^{0,2}.
    pub fn beta_surface(&self) -> f64 {
        self.surface[0] / self.surface[D - 1]
    }

    /// beta of W0^{2,0}.
    pub fn beta_volume(&self) -> f64 {
        self.volume[0] / self.volume[D - 1]
    }
}

/// The bin of `beta` among [`BETA_BINS`] equal bins over [0, 1]; beta = 1
/// (a regular cell) falls in the last.
pub fn beta_bin(beta: f64) -> usize {
    ((beta * BETA_BINS as f64) as usize).min(BETA_BINS - 1)
}

/// The histogram over [0, 1] of [`BETA_BINS`] counts, as [`beta_bin`]
/// binned them.
pub fn beta_histogram(counts: Vec<u64>) -> Histogram {
    Histogram {
        counts,
        ..Histogram::new(0.0, 1.0, BETA_BINS)
    }
}

/// Eigenvalues of a symmetric 3 x 3 matrix, ascending.
pub fn eigenvalues3(m: &[[f64; 3]; 3]) -> [f64; 3] {
    let mut e: [f64; 3] = Matrix3::from_fn(|i, j| m[i][j])
        .symmetric_eigenvalues()
        .into();
    e.sort_by(f64::total_cmp);
    e
}

/// Eigenvalues of a symmetric 2 x 2 matrix, ascending.
pub fn eigenvalues2(m: &[[f64; 2]; 2]) -> [f64; 2] {
    let mut e: [f64; 2] = Matrix2::from_fn(|i, j| m[i][j])
        .symmetric_eigenvalues()
        .into();
    e.sort_by(f64::total_cmp);
    e
}

impl Tensors<3> {
    pub fn shape(&self) -> CellShape<3> {
        CellShape {
            surface: eigenvalues3(&self.surface),
            volume: eigenvalues3(&self.second_moment),
        }
    }
}

impl Tensors<2> {
    pub fn shape(&self) -> CellShape<2> {
        CellShape {
            surface: eigenvalues2(&self.surface),
            volume: eigenvalues2(&self.second_moment),
        }
    }
}

/// The label of the starting cube's faces.
const CUBE: u32 = u32::MAX;

/// How many times the starting cube may double before the planes are
/// taken not to bound the cell: 2^40 times the first guess is beyond any
/// cell the engine calls bounded.
const DOUBLINGS: u32 = 40;

/// A convex polyhedron as its faces' polygons: face k has the corners
/// `points[starts[k]..starts[k + 1]]`, counter-clockwise seen from
/// outside, and lies on half-space `labels[k]` ([`CUBE`]: a face of the
/// starting cube, `axes[k]` its outward normal's axis and sign).
#[derive(Default)]
struct Polyhedron {
    points: Vec<Vec3>,
    starts: Vec<usize>,
    labels: Vec<u32>,
    /// The next cut's output, swapped in when it is done.
    next_points: Vec<Vec3>,
    next_starts: Vec<usize>,
    next_labels: Vec<u32>,
    /// The corners' signed distances to the current plane.
    distances: Vec<f64>,
    /// The new face's corners, and their angles about its middle.
    cap: Vec<Vec3>,
    angles: Vec<(f64, usize)>,
    /// The half-spaces in the order they cut (nearest first).
    order: Vec<usize>,
}

thread_local! {
    static POLYHEDRON: RefCell<Polyhedron> = RefCell::new(Polyhedron::default());
}

impl Polyhedron {
    /// The cube [-l, l]^3.
    fn cube(&mut self, l: f64) {
        self.points.clear();
        self.starts.clear();
        self.labels.clear();
        self.starts.push(0);
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                // Counter-clockwise about the outward normal sign e_axis:
                // e_u, e_v, -e_u, -e_v turn about e_axis, reversed for -.
                let corners: [[f64; 2]; 4] = [[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]];
                for k in 0..4 {
                    let c = if sign > 0.0 {
                        corners[k]
                    } else {
                        corners[3 - k]
                    };
                    let mut p = [0.0; 3];
                    p[axis] = sign * l;
                    p[u] = c[0] * l;
                    p[v] = c[1] * l;
                    self.points.push(p);
                }
                self.starts.push(self.points.len());
                self.labels.push(CUBE);
            }
        }
    }

    /// Cuts away the part beyond the plane x . n = h, the new face labelled
    /// `label`.
    fn cut(&mut self, n: &Vec3, h: f64, label: u32) {
        self.distances.clear();
        self.distances
            .extend(self.points.iter().map(|p| dot(p, n) - h));
        if self.distances.iter().all(|&d| d <= 0.0) {
            return;
        }
        self.next_points.clear();
        self.next_starts.clear();
        self.next_labels.clear();
        self.cap.clear();
        self.next_starts.push(0);
        for f in 0..self.labels.len() {
            let (s, e) = (self.starts[f], self.starts[f + 1]);
            let begin = self.next_points.len();
            for k in s..e {
                let next = if k + 1 == e { s } else { k + 1 };
                let (a, b) = (self.points[k], self.points[next]);
                let (da, db) = (self.distances[k], self.distances[next]);
                if da <= 0.0 {
                    self.next_points.push(a);
                }
                if (da > 0.0) != (db > 0.0) {
                    // From the kept end, so that both faces of the edge
                    // find the same point to the bit.
                    let (p, q, dp, dq) = if da <= 0.0 {
                        (a, b, da, db)
                    } else {
                        (b, a, db, da)
                    };
                    let t = dp / (dp - dq);
                    let x = [0, 1, 2].map(|m| p[m] + t * (q[m] - p[m]));
                    self.next_points.push(x);
                    self.cap.push(x);
                }
            }
            if self.next_points.len() - begin >= 3 {
                self.next_starts.push(self.next_points.len());
                self.next_labels.push(self.labels[f]);
            } else {
                self.next_points.truncate(begin);
            }
        }
        if self.cap.len() >= 3 {
            self.close_cap(n, label);
        }
        std::mem::swap(&mut self.points, &mut self.next_points);
        std::mem::swap(&mut self.starts, &mut self.next_starts);
        std::mem::swap(&mut self.labels, &mut self.next_labels);
    }

    /// Adds the cut's corners as a face, counter-clockwise about `n`: in
    /// the order of their angles about their mean (a convex polygon; each
    /// corner is found twice, once per face of its edge, which adds
    /// nothing).
    fn close_cap(&mut self, n: &Vec3, label: u32) {
        // u, v and n right-handed.
        let axis = if n[0].abs() < 0.6 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = cross(&axis, n);
        let v = cross(n, &u);
        let count = self.cap.len() as f64;
        let mean = [0, 1, 2].map(|m| self.cap.iter().map(|p| p[m]).sum::<f64>() / count);
        self.angles.clear();
        for (k, p) in self.cap.iter().enumerate() {
            let r = sub(p, &mean);
            self.angles.push((dot(&r, &v).atan2(dot(&r, &u)), k));
        }
        self.angles.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, k) in &self.angles {
            self.next_points.push(self.cap[k]);
        }
        self.next_starts.push(self.next_points.len());
        self.next_labels.push(label);
    }
}

/// The tensors of the cell { x : x . n_f <= h_f for every f } (x from the
/// sphere's centre), None when the half-spaces do not bound it.
pub fn tensors3(planes: &[HalfSpace<3>]) -> Option<Tensors<3>> {
    if planes.is_empty() {
        return None;
    }
    POLYHEDRON.with(|p| {
        let p = &mut *p.borrow_mut();
        // Nearest planes first: they cut the most, and the later ones find
        // fewer corners.
        p.order.clear();
        p.order.extend(0..planes.len());
        p.order
            .sort_by(|&a, &b| planes[a].offset.total_cmp(&planes[b].offset));
        // A cell's corners lie near its farthest facet: twice that is the
        // first guess, doubled while a face of the cube is left.
        let reach = planes.iter().map(|h| h.offset.abs()).fold(0.0, f64::max);
        let mut l = 2.0 * reach;
        for _ in 0..DOUBLINGS {
            p.cube(l);
            for k in 0..p.order.len() {
                let f = p.order[k];
                p.cut(&planes[f].normal, planes[f].offset, f as u32);
            }
            if !p.labels.contains(&CUBE) {
                return Some(integrate3(p, planes));
            }
            l *= 2.0;
        }
        None
    })
}

/// The tensors of the polyhedron `p`, whose faces lie on `planes`.
fn integrate3(p: &Polyhedron, planes: &[HalfSpace<3>]) -> Tensors<3> {
    let mut volume = 0.0;
    let mut first = [0.0; 3];
    let mut second = [[0.0; 3]; 3];
    let mut surface = [[0.0; 3]; 3];
    for (f, &label) in p.labels.iter().enumerate() {
        let corners = &p.points[p.starts[f]..p.starts[f + 1]];
        let n = planes[label as usize].normal;
        let a = corners[0];
        let mut area = 0.0;
        for w in corners[1..].windows(2) {
            let (b, c) = (w[0], w[1]);
            area += 0.5 * dot(&cross(&sub(&b, &a), &sub(&c, &a)), &n);
            // The tetrahedron (0, a, b, c): volume det / 6, first moment
            // V (a + b + c) / 4, second V / 20 (sum of v v^T + s s^T).
            let v = dot(&a, &cross(&b, &c)) / 6.0;
            let s = [0, 1, 2].map(|m| a[m] + b[m] + c[m]);
            volume += v;
            for i in 0..3 {
                first[i] += v * s[i] / 4.0;
                for j in i..3 {
                    second[i][j] +=
                        v / 20.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
                }
            }
        }
        for i in 0..3 {
            for j in i..3 {
                surface[i][j] += area * n[i] * n[j] / 3.0;
            }
        }
    }
    let centroid = first.map(|x| x / volume);
    for i in 0..3 {
        for j in i..3 {
            second[i][j] -= volume * centroid[i] * centroid[j];
            second[j][i] = second[i][j];
            surface[j][i] = surface[i][j];
        }
    }
    Tensors {
        volume,
        centroid,
        surface,
        second_moment: second,
    }
}

/// The 2D analogue of [`tensors3`]: the polygon cut from a square by the
/// half-planes; W1^{0,2} = (1/2) sum over edges of L_e n_e (x) n_e.
pub fn tensors2(planes: &[HalfSpace<2>]) -> Option<Tensors<2>> {
    if planes.is_empty() {
        return None;
    }
    let mut order: Vec<usize> = (0..planes.len()).collect();
    order.sort_by(|&a, &b| planes[a].offset.total_cmp(&planes[b].offset));
    let reach = planes.iter().map(|h| h.offset.abs()).fold(0.0, f64::max);
    let mut l = 2.0 * reach;
    for _ in 0..DOUBLINGS {
        // Corner k starts edge k, which lies on half-space labels[k].
        let mut corners = vec![[l, -l], [l, l], [-l, l], [-l, -l]];
        let mut labels = vec![CUBE; 4];
        for &f in &order {
            (corners, labels) = cut2(&corners, &labels, &planes[f], f as u32);
        }
        if corners.len() >= 3 && !labels.contains(&CUBE) {
            return Some(integrate2(&corners, &labels, planes));
        }
        l *= 2.0;
    }
    None
}

/// The polygon `corners` (edges labelled) less the part beyond `plane`.
fn cut2(
    corners: &[[f64; 2]],
    labels: &[u32],
    plane: &HalfSpace<2>,
    label: u32,
) -> (Vec<[f64; 2]>, Vec<u32>) {
    let n = plane.normal;
    let d: Vec<f64> = corners
        .iter()
        .map(|p| p[0] * n[0] + p[1] * n[1] - plane.offset)
        .collect();
    let (mut out, mut out_labels) = (Vec::new(), Vec::new());
    for k in 0..corners.len() {
        let next = (k + 1) % corners.len();
        let (a, b) = (corners[k], corners[next]);
        if d[k] <= 0.0 {
            out.push(a);
            out_labels.push(labels[k]);
        }
        if (d[k] > 0.0) != (d[next] > 0.0) {
            let t = d[k] / (d[k] - d[next]);
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            // Leaving, the new edge runs along the plane; entering, the
            // rest of the old edge follows.
            out_labels.push(if d[k] <= 0.0 { label } else { labels[k] });
        }
    }
    (out, out_labels)
}

fn integrate2(corners: &[[f64; 2]], labels: &[u32], planes: &[HalfSpace<2>]) -> Tensors<2> {
    let mut area = 0.0;
    let mut first = [0.0; 2];
    let mut second = [[0.0; 2]; 2];
    let mut surface = [[0.0; 2]; 2];
    for k in 0..corners.len() {
        let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
        // The triangle (0, a, b): area A = (a x b) / 2, first moment
        // A (a + b) / 3, second A / 12 (a a^T + b b^T + s s^T).
        let t = 0.5 * (a[0] * b[1] - a[1] * b[0]);
        let s = [a[0] + b[0], a[1] + b[1]];
        area += t;
        let n = planes[labels[k] as usize].normal;
        let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        for i in 0..2 {
            first[i] += t * s[i] / 3.0;
            for j in 0..2 {
                second[i][j] += t / 12.0 * (a[i] * a[j] + b[i] * b[j] + s[i] * s[j]);
                surface[i][j] += length * n[i] * n[j] / 2.0;
            }
        }
    }
    let centroid = first.map(|x| x / area);
    for i in 0..2 {
        for j in 0..2 {
            second[i][j] -= area * centroid[i] * centroid[j];
        }
    }
    Tensors {
        volume: area,
        centroid,
        surface,
        second_moment: second,
    }
}

/// The planes of a cell from its neighbours' bonds (neighbour - centre):
/// bisectors, or with weights (squared radii: the centre's, then per
/// neighbour) radical planes.
pub fn planes3(bonds: &[Vec3], weights: Option<(f64, &[f64])>) -> Vec<HalfSpace<3>> {
    bonds
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let w = weights.map_or([0.0; 2], |(wi, wj)| [wi, wj[k]]);
            HalfSpace::towards(b, w)
        })
        .collect()
}

/// The shape of the cell bounded by the bisectors of `bonds` (3D), None
/// when they bound none.
pub fn voronoi_shape3(bonds: &[Vec3]) -> Option<CellShape<3>> {
    tensors3(&planes3(bonds, None)).map(|t| t.shape())
}

/// The 2D form of [`voronoi_shape3`] (z of the bonds ignored).
pub fn voronoi_shape2(bonds: &[Vec3]) -> Option<CellShape<2>> {
    let planes: Vec<HalfSpace<2>> = bonds
        .iter()
        .map(|b| HalfSpace::towards(&[b[0], b[1]], [0.0; 2]))
        .collect();
    tensors2(&planes).map(|t| t.shape())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Cubic;
    use crate::voronoi::periodic_cells;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300)
    }

    /// The box [-a, a] x [-b, b] x [-c, c] as half-spaces.
    fn cuboid(h: [f64; 3]) -> Vec<HalfSpace<3>> {
        let mut out = Vec::new();
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut n = [0.0; 3];
                n[axis] = sign;
                out.push(HalfSpace {
                    normal: n,
                    offset: h[axis],
                });
            }
        }
        out
    }

    /// The unit cube: volume 1, W1^{0,2} = (1/3) 2 I, W0^{2,0} = I / 12;
    /// the 1 x 1 x 2 box: beta 1/2 (faces 2, 2, 1 on each axis) and 1/4
    /// (second moments 2/12, 2/12, 8/12).
    #[test]
    fn boxes() {
        let cube = tensors3(&cuboid([0.5; 3])).unwrap();
        assert!(close(cube.volume, 1.0, 1e-15));
        for i in 0..3 {
            for j in 0..3 {
                let (s, m) = if i == j {
                    (2.0 / 3.0, 1.0 / 12.0)
                } else {
                    (0.0, 0.0)
                };
                assert!((cube.surface[i][j] - s).abs() < 1e-15);
                assert!((cube.second_moment[i][j] - m).abs() < 1e-15);
            }
        }
        let shape = cube.shape();
        assert!(close(shape.beta_surface(), 1.0, 1e-12));
        assert!(close(shape.beta_volume(), 1.0, 1e-12));
        let long = tensors3(&cuboid([0.5, 0.5, 1.0])).unwrap();
        assert!(close(long.volume, 2.0, 1e-15));
        let shape = long.shape();
        assert!(close(shape.beta_surface(), 0.5, 1e-12), "{shape:?}");
        assert!(close(shape.beta_volume(), 0.25, 1e-12), "{shape:?}");
        // Off centre: the centroid, and the same tensors about it.
        let shifted: Vec<HalfSpace<3>> = cuboid([0.5, 0.5, 1.0])
            .iter()
            .map(|h| HalfSpace {
                offset: h.offset + dot(&h.normal, &[0.1, -0.2, 0.3]),
                ..*h
            })
            .collect();
        let moved = tensors3(&shifted).unwrap();
        for m in 0..3 {
            assert!((moved.centroid[m] - [0.1, -0.2, 0.3][m]).abs() < 1e-15);
        }
        assert!(close(moved.shape().beta_volume(), 0.25, 1e-12));
    }

    /// The regular tetrahedron (tetrahedral symmetry: both tensors
    /// isotropic), its volume 8 sqrt(3) h^3 for inradius h.
    #[test]
    fn regular_tetrahedron() {
        let s = 1.0 / 3f64.sqrt();
        let planes: Vec<HalfSpace<3>> = [
            [1.0, 1.0, 1.0],
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ]
        .iter()
        .map(|n: &[f64; 3]| HalfSpace {
            normal: n.map(|x| x * s),
            offset: 0.25,
        })
        .collect();
        let t = tensors3(&planes).unwrap();
        assert!(close(t.volume, 8.0 * 3f64.sqrt() * 0.25f64.powi(3), 1e-14));
        let shape = t.shape();
        assert!(close(shape.beta_surface(), 1.0, 1e-12), "{shape:?}");
        assert!(close(shape.beta_volume(), 1.0, 1e-12), "{shape:?}");
    }

    /// Every cell of simple cubic, bcc (truncated octahedra) and fcc
    /// (rhombic dodecahedra; its 6 zero-area facets left out by the
    /// engine) from the periodic engine: the lattice's volume, facet areas
    /// as the engine's, and beta = 1 for both tensors.
    #[test]
    fn lattice_cells_are_isotropic() {
        for lattice in [Cubic::Simple, Cubic::BodyCentred, Cubic::FaceCentred] {
            let cells = 4;
            let points = lattice.block(cells, 1.0);
            let side = cells as f64;
            let periodic = periodic_cells(&points, side).unwrap();
            for (i, cell) in periodic.cells.iter().enumerate() {
                let bonds: Vec<Vec3> = cell
                    .facets
                    .iter()
                    .map(|f| {
                        crate::geom::neighbours::min_image(
                            &periodic.points[i],
                            &periodic.points[f.neighbour as usize],
                            Some([side; 3]),
                        )
                    })
                    .collect();
                assert_eq!(bonds.len(), lattice.neighbour_count());
                let t = tensors3(&planes3(&bonds, None)).unwrap();
                assert!(close(t.volume, lattice.cell_volume(1.0), 1e-13));
                let traced: f64 = (0..3).map(|m| t.surface[m][m]).sum::<f64>() * 3.0;
                let area: f64 = cell.facets.iter().map(|f| f.area).sum();
                assert!(close(traced, area, 1e-13), "{traced} {area}");
                let shape = t.shape();
                assert!(
                    close(shape.beta_surface(), 1.0, 1e-12),
                    "{lattice:?} {shape:?}"
                );
                assert!(
                    close(shape.beta_volume(), 1.0, 1e-12),
                    "{lattice:?} {shape:?}"
                );
            }
        }
    }

    /// Planes that do not close a cell give none.
    #[test]
    fn open_cells_have_no_shape() {
        let mut planes = cuboid([0.5; 3]);
        planes.pop();
        assert_eq!(tensors3(&planes), None);
        assert_eq!(tensors3(&[]), None);
        assert_eq!(voronoi_shape2(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), None);
    }

    /// 2D: the square and the 1 x 2 rectangle (beta 1/2 and 1/4), the
    /// regular hexagon (beta 1, area sqrt(3)/2 for a unit spacing).
    #[test]
    fn polygons() {
        let rect = |a: f64, b: f64| {
            vec![
                HalfSpace {
                    normal: [1.0, 0.0],
                    offset: a,
                },
                HalfSpace {
                    normal: [-1.0, 0.0],
                    offset: a,
                },
                HalfSpace {
                    normal: [0.0, 1.0],
                    offset: b,
                },
                HalfSpace {
                    normal: [0.0, -1.0],
                    offset: b,
                },
            ]
        };
        let square = tensors2(&rect(0.5, 0.5)).unwrap();
        assert!(close(square.volume, 1.0, 1e-15));
        assert!((square.surface[0][0] - 1.0).abs() < 1e-15 && square.surface[0][1].abs() < 1e-15);
        assert!((square.second_moment[1][1] - 1.0 / 12.0).abs() < 1e-15);
        let long = tensors2(&rect(0.5, 1.0)).unwrap().shape();
        assert!(close(long.beta_surface(), 0.5, 1e-12));
        assert!(close(long.beta_volume(), 0.25, 1e-12));
        let hexagon: Vec<Vec3> = (0..6)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 3.0;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        let planes: Vec<HalfSpace<2>> = hexagon
            .iter()
            .map(|b| HalfSpace::towards(&[b[0], b[1]], [0.0; 2]))
            .collect();
        let t = tensors2(&planes).unwrap();
        assert!(close(t.volume, 3f64.sqrt() / 2.0, 1e-14));
        let shape = voronoi_shape2(&hexagon).unwrap();
        assert!(close(shape.beta_surface(), 1.0, 1e-12));
        assert!(close(shape.beta_volume(), 1.0, 1e-12));
    }

    /// A random rotation as a unit quaternion's matrix.
    fn rotation(q: [f64; 4]) -> [[f64; 3]; 3] {
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        let [w, x, y, z] = q.map(|c| c / n);
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    proptest! {
        /// Rotating a cell (its planes' normals) leaves the volume and both
        /// tensors' eigenvalues unchanged, to 1e-12 of the largest.
        #[test]
        fn rotation_leaves_the_eigenvalues(
            bonds in proptest::collection::vec(
                (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, 0.9f64..1.6), 24..40),
            q in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        ) {
            let q = [q.0, q.1, q.2, q.3];
            prop_assume!(q.iter().map(|x| x * x).sum::<f64>() > 0.01);
            let bonds: Vec<Vec3> = bonds
                .iter()
                .filter(|b| b.0 * b.0 + b.1 * b.1 + b.2 * b.2 > 0.01)
                .map(|b| {
                    let r = (b.0 * b.0 + b.1 * b.1 + b.2 * b.2).sqrt();
                    [b.0 / r * b.3, b.1 / r * b.3, b.2 / r * b.3]
                })
                .collect();
            let r = rotation(q);
            let turned: Vec<Vec3> = bonds
                .iter()
                .map(|b| [0, 1, 2].map(|i| dot(&r[i], b)))
                .collect();
            let (a, b) = (tensors3(&planes3(&bonds, None)), tensors3(&planes3(&turned, None)));
            prop_assert_eq!(a.is_some(), b.is_some());
            if let (Some(a), Some(b)) = (a, b) {
                prop_assert!(close(a.volume, b.volume, 1e-12));
                let (sa, sb) = (a.shape(), b.shape());
                for m in 0..3 {
                    prop_assert!((sa.surface[m] - sb.surface[m]).abs() <= 1e-12 * sa.surface[2]);
                    prop_assert!((sa.volume[m] - sb.volume[m]).abs() <= 1e-12 * sa.volume[2]);
                }
            }
        }
    }
}
