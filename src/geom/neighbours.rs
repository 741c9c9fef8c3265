//! Spheres closer than a reach, found on a grid of cells at least that
//! large (time linear in the number of spheres), in open space or in a
//! periodic box under the minimum-image convention.

use super::triclinic::Triclinic;
use super::vector::Vec3;

/// Open space, or a periodic box: orthorhombic, or tilted (triclinic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Boundary {
    Open,
    Box([f64; 3]),
    Tilted(Triclinic),
}

impl From<Option<[f64; 3]>> for Boundary {
    fn from(sides: Option<[f64; 3]>) -> Boundary {
        sides.map_or(Boundary::Open, Boundary::Box)
    }
}

impl Boundary {
    pub fn is_periodic(&self) -> bool {
        *self != Boundary::Open
    }

    /// The periodic box's volume.
    pub fn volume(&self) -> Option<f64> {
        match self {
            Boundary::Open => None,
            Boundary::Box(l) => Some(l[0] * l[1] * l[2]),
            Boundary::Tilted(t) => Some(t.volume()),
        }
    }

    /// The box's widths across its pairs of faces (the sides when not
    /// tilted).
    pub fn widths(&self) -> Option<[f64; 3]> {
        match self {
            Boundary::Open => None,
            Boundary::Box(l) => Some(*l),
            Boundary::Tilted(t) => Some(t.thickness()),
        }
    }

    /// b - a under the minimum image (exact for pairs closer than half the
    /// smallest width).
    pub fn min_image(&self, a: &Vec3, b: &Vec3) -> Vec3 {
        match self {
            Boundary::Tilted(t) => t.min_image(a, b),
            Boundary::Box(l) => [0, 1, 2].map(|k| {
                let x = b[k] - a[k];
                x - l[k] * (x / l[k]).round()
            }),
            Boundary::Open => [0, 1, 2].map(|k| b[k] - a[k]),
        }
    }
}

/// b - a, under the minimum image in the periodic box `sides` if any.
pub fn min_image(a: &Vec3, b: &Vec3, sides: Option<[f64; 3]>) -> Vec3 {
    Boundary::from(sides).min_image(a, b)
}

/// For every sphere, the others closer than `reach` (minimum image when
/// periodic), from a grid of cells of side `reach`.
pub fn within(p: &[Vec3], sides: Option<[f64; 3]>, reach: f64) -> Vec<Vec<usize>> {
    within_in(p, &Boundary::from(sides), reach)
}

/// [`within`] in any boundary.
pub fn within_in(p: &[Vec3], boundary: &Boundary, reach: f64) -> Vec<Vec<usize>> {
    let grid = Grid::new(p, boundary, reach, 1);
    (0..p.len())
        .map(|i| {
            let mut out = Vec::new();
            grid.visit(i, |j, _| out.push(j));
            out
        })
        .collect()
}

/// The spheres sorted into a grid of cells, for visiting each one's
/// neighbours within a reach while storing nothing per pair: memory stays
/// linear in the spheres however far the reach. The cells are `split`
/// times finer than the reach (the cells scanned then cover less room
/// beyond it: 27 reach^3 for 1, 12.7 for 3, against the sphere's 4.2). A
/// tilted box's grid is over the fractional coordinates scaled by the
/// widths: points closer than the reach differ by less than reach / width
/// in each fractional coordinate, so they lie in neighbouring cells.
pub struct Grid<'a> {
    p: &'a [Vec3],
    boundary: Boundary,
    reach: f64,
    split: i64,
    lo: Vec3,
    extent: Vec3,
    m: [i64; 3],
    /// (cell, sphere), sorted, and the spheres' wrapped positions in that
    /// order.
    order: Vec<([i64; 3], usize)>,
    wrapped: Vec<Vec3>,
    /// At least 2 split + 1 cells on every axis, or open space: each image
    /// of a sphere is met once, through one cell and one wrap, and b - a
    /// is the wrapped positions' difference plus the wrap's lattice shift.
    /// A narrower periodic grid wraps onto itself: each cell is scanned
    /// once and b - a is the minimum image.
    wide: bool,
}

impl<'a> Grid<'a> {
    pub fn new(p: &'a [Vec3], boundary: &Boundary, reach: f64, split: i64) -> Grid<'a> {
        let lo = [0, 1, 2].map(|k| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min));
        let extent = match boundary.widths() {
            Some(w) => w,
            None => [0, 1, 2]
                .map(|k| p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max) - lo[k] + 1e-9),
        };
        let m = extent.map(|e| ((e * split as f64 / reach).floor() as i64).max(1));
        let mut grid = Grid {
            p,
            boundary: *boundary,
            reach,
            split,
            lo,
            extent,
            m,
            order: Vec::new(),
            wrapped: Vec::new(),
            wide: !boundary.is_periodic() || m.iter().all(|&m| m > 2 * split),
        };
        grid.order = p
            .iter()
            .enumerate()
            .map(|(i, q)| (grid.key(q), i))
            .collect();
        grid.order.sort_unstable();
        grid.wrapped = grid.order.iter().map(|&(_, j)| grid.wrap(&p[j])).collect();
        grid
    }

    /// The cell of a point.
    fn key(&self, q: &Vec3) -> [i64; 3] {
        let (extent, m) = (self.extent, self.m);
        // The coordinates along the grid's axes, within [0, extent).
        let x = match self.boundary {
            Boundary::Open => [0, 1, 2].map(|k| q[k] - self.lo[k]),
            Boundary::Box(l) => [0, 1, 2].map(|k| q[k].rem_euclid(l[k])),
            Boundary::Tilted(t) => {
                let s = t.fractional(q);
                [0, 1, 2].map(|k| s[k].rem_euclid(1.0) * extent[k])
            }
        };
        [0, 1, 2].map(|k| ((x[k] / extent[k] * m[k] as f64) as i64).clamp(0, m[k] - 1))
    }

    /// A point wrapped into the box (open space: itself).
    fn wrap(&self, q: &Vec3) -> Vec3 {
        match self.boundary {
            Boundary::Open => *q,
            Boundary::Box(l) => [0, 1, 2].map(|k| q[k].rem_euclid(l[k])),
            Boundary::Tilted(t) => t.wrap(q),
        }
    }

    fn lattice_shift(&self, w: [i64; 3]) -> Vec3 {
        match self.boundary {
            Boundary::Open => [0.0; 3],
            Boundary::Box(l) => [0, 1, 2].map(|k| w[k] as f64 * l[k]),
            Boundary::Tilted(t) => t.shifted(&[0.0; 3], w.map(|w| w as f64)),
        }
    }

    /// The cells within `split` of `c` along axis k with their wraps, in
    /// the order of the offsets (a narrow grid's cells once each).
    fn axis(&self, c: i64, k: usize) -> Vec<(i64, i64)> {
        let (m, split) = (self.m[k], self.split);
        let mut out: Vec<(i64, i64)> = Vec::with_capacity(2 * split as usize + 1);
        for d in -split..=split {
            let x = if self.boundary.is_periodic() {
                (c + d).rem_euclid(m)
            } else {
                c + d
            };
            if (0..m).contains(&x) && !out.iter().any(|&(y, _)| y == x) {
                out.push((x, (c + d - x).div_euclid(m)));
            }
        }
        out
    }

    /// Calls `visit(j, b - a)` for every other sphere `j` closer than the
    /// reach to sphere `i` (b - a under the minimum image), in grid order.
    pub fn visit(&self, i: usize, mut visit: impl FnMut(usize, Vec3)) {
        let c = self.key(&self.p[i]);
        let own = self.wrap(&self.p[i]);
        let [xs, ys, zs] = [0, 1, 2].map(|k| self.axis(c[k], k));
        // Runs of consecutive cells along z (one wrap each): one lookup.
        let mut runs: Vec<(i64, i64, i64)> = Vec::new();
        for &(z, w) in &zs {
            match runs.last_mut() {
                Some(r) if r.1 + 1 == z => r.1 = z,
                _ => runs.push((z, z, w)),
            }
        }
        let reach2 = self.reach * self.reach;
        for &(x, wx) in &xs {
            for &(y, wy) in &ys {
                for &(z0, z1, wz) in &runs {
                    let start = self.order.partition_point(|(k, _)| *k < [x, y, z0]);
                    let end = self.order.partition_point(|(k, _)| *k <= [x, y, z1]);
                    let shift = self.lattice_shift([wx, wy, wz]);
                    let cells = self.order[start..end].iter().zip(&self.wrapped[start..end]);
                    for (&(_, j), q) in cells {
                        if j == i {
                            continue;
                        }
                        let d = if self.wide {
                            [0, 1, 2].map(|k| q[k] + shift[k] - own[k])
                        } else {
                            self.boundary.min_image(&self.p[i], &self.p[j])
                        };
                        if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach2 {
                            visit(j, d);
                        }
                    }
                }
            }
        }
    }
}

/// The pairs (i < j) closer than `reach`, sorted.
pub fn pairs(p: &[Vec3], sides: Option<[f64; 3]>, reach: f64) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = within(p, sides, reach)
        .iter()
        .enumerate()
        .flat_map(|(i, js)| js.iter().filter(move |&&j| j > i).map(move |&j| (i, j)))
        .collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::vector::norm2;

    #[test]
    fn the_grid_finds_what_brute_force_finds() {
        let p: Vec<Vec3> = (0..300)
            .map(|k| {
                let t = k as f64;
                [
                    (t * 0.618).fract() * 7.0,
                    (t * 0.414).fract() * 5.0,
                    (t * 0.732).fract() * 6.0,
                ]
            })
            .collect();
        for sides in [None, Some([7.0, 5.0, 6.0])] {
            for reach in [0.7, 1.3, 2.6] {
                let mut brute = Vec::new();
                for i in 0..p.len() {
                    for j in i + 1..p.len() {
                        let d = min_image(&p[i], &p[j], sides);
                        if d.iter().map(|x| x * x).sum::<f64>() < reach * reach {
                            brute.push((i, j));
                        }
                    }
                }
                assert_eq!(pairs(&p, sides, reach), brute, "{sides:?} {reach}");
            }
        }
    }

    /// A sheared box and 300 points spread evenly in fractional
    /// coordinates from `lo` to `hi` (beyond [0, 1): outside the box).
    fn sheared_points(lo: f64, hi: f64) -> (Triclinic, Vec<Vec3>) {
        let t = Triclinic {
            sides: [7.0, 5.0, 6.0],
            tilts: [2.5, -1.5, 1.0],
        };
        let p = (0..300)
            .map(|k| {
                let x = k as f64;
                let s = [0.618, 0.414, 0.732].map(|a| lo + (x * a).fract() * (hi - lo));
                t.shifted(&[0.0; 3], s)
            })
            .collect();
        (t, p)
    }

    /// In a sheared box the grid finds every pair a brute force over all
    /// 27 images finds, at the nearest image.
    #[test]
    fn a_tilted_grid_finds_what_brute_force_finds() {
        let (t, p) = sheared_points(0.0, 1.0);
        let boundary = Boundary::Tilted(t);
        for reach in [0.7, 1.3, 2.0] {
            let mut brute = Vec::new();
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let mut nearest = f64::INFINITY;
                    for n in 0..27 {
                        let shift = [n % 3, n / 3 % 3, n / 9].map(|c| c as f64 - 1.0);
                        let q = t.shifted(&p[j], shift);
                        let d2: f64 = (0..3).map(|k| (q[k] - p[i][k]).powi(2)).sum();
                        nearest = nearest.min(d2);
                    }
                    if nearest < reach * reach {
                        brute.push((i, j));
                        let d = boundary.min_image(&p[i], &p[j]);
                        let d2: f64 = d.iter().map(|x| x * x).sum();
                        assert!((d2 - nearest).abs() < 1e-12, "{i} {j}");
                    }
                }
            }
            let mut found: Vec<(usize, usize)> = within_in(&p, &boundary, reach)
                .iter()
                .enumerate()
                .flat_map(|(i, js)| js.iter().filter(move |&&j| j > i).map(move |&j| (i, j)))
                .collect();
            found.sort_unstable();
            assert_eq!(found, brute, "{reach}");
        }
    }

    /// Every split of the grid, wide or narrow, in open space and in a
    /// straight or tilted box, meets each neighbour once with its minimum
    /// image, also for points given outside the box.
    #[test]
    fn the_grid_visits_each_neighbour_once_at_its_minimum_image() {
        let (t, p) = sheared_points(-0.2, 1.2);
        for boundary in [Boundary::Open, Boundary::Box(t.sides), Boundary::Tilted(t)] {
            for split in 1..=3 {
                for reach in [0.7, 1.3, 2.2] {
                    let grid = Grid::new(&p, &boundary, reach, split);
                    for i in 0..p.len() {
                        let mut met = Vec::new();
                        grid.visit(i, |j, d| {
                            let m = boundary.min_image(&p[i], &p[j]);
                            assert!((0..3).all(|k| (d[k] - m[k]).abs() < 1e-12));
                            met.push(j);
                        });
                        met.sort_unstable();
                        let brute: Vec<usize> = (0..p.len())
                            .filter(|&j| {
                                j != i && norm2(&boundary.min_image(&p[i], &p[j])) < reach * reach
                            })
                            .collect();
                        assert_eq!(
                            met, brute,
                            "{boundary:?} split {split} reach {reach} sphere {i}"
                        );
                    }
                }
            }
        }
    }
}
