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

/// [`within`] in any boundary. A tilted box's grid is over the fractional
/// coordinates scaled by the widths: points closer than the reach differ
/// by less than reach / width in each fractional coordinate, so they lie
/// in neighbouring cells.
pub fn within_in(p: &[Vec3], boundary: &Boundary, reach: f64) -> Vec<Vec<usize>> {
    let lo = [0, 1, 2].map(|k| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min));
    let extent = match boundary.widths() {
        Some(w) => w,
        None => [0, 1, 2]
            .map(|k| p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max) - lo[k] + 1e-9),
    };
    let periodic = boundary.is_periodic();
    let m = extent.map(|e| ((e / reach).floor() as i64).max(1));
    // Each point's coordinates along the grid's axes, within [0, extent).
    let place = |q: &Vec3| -> Vec3 {
        match boundary {
            Boundary::Open => [0, 1, 2].map(|k| q[k] - lo[k]),
            Boundary::Box(l) => [0, 1, 2].map(|k| q[k].rem_euclid(l[k])),
            Boundary::Tilted(t) => {
                let s = t.fractional(q);
                [0, 1, 2].map(|k| s[k].rem_euclid(1.0) * extent[k])
            }
        }
    };
    let key = |q: &Vec3| {
        let x = place(q);
        [0, 1, 2].map(|k| ((x[k] / extent[k] * m[k] as f64) as i64).clamp(0, m[k] - 1))
    };
    let mut order: Vec<([i64; 3], usize)> =
        p.iter().enumerate().map(|(i, q)| (key(q), i)).collect();
    order.sort_unstable();
    let find = |c: [i64; 3]| {
        let start = order.partition_point(|(k, _)| *k < c);
        let end = order.partition_point(|(k, _)| *k <= c);
        &order[start..end]
    };
    let distance2 = |i: usize, j: usize| {
        let d = boundary.min_image(&p[i], &p[j]);
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    };
    let mut out = vec![Vec::new(); p.len()];
    for (i, q) in p.iter().enumerate() {
        let c = key(q);
        let mut seen = std::collections::BTreeSet::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let mut cell = [c[0] + dx, c[1] + dy, c[2] + dz];
                    let mut valid = true;
                    for k in 0..3 {
                        if periodic {
                            cell[k] = cell[k].rem_euclid(m[k]);
                        } else if cell[k] < 0 || cell[k] >= m[k] {
                            valid = false;
                        }
                    }
                    if valid && seen.insert(cell) {
                        for &(_, j) in find(cell) {
                            if j != i && distance2(i, j) < reach * reach {
                                out[i].push(j);
                            }
                        }
                    }
                }
            }
        }
    }
    out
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

    /// In a sheared box the grid finds every pair a brute force over all
    /// 27 images finds, at the nearest image.
    #[test]
    fn a_tilted_grid_finds_what_brute_force_finds() {
        let t = Triclinic {
            sides: [7.0, 5.0, 6.0],
            tilts: [2.5, -1.5, 1.0],
        };
        let p: Vec<Vec3> = (0..300)
            .map(|k| {
                let x = k as f64;
                let s = [
                    (x * 0.618).fract(),
                    (x * 0.414).fract(),
                    (x * 0.732).fract(),
                ];
                t.shifted(&[0.0; 3], s)
            })
            .collect();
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
}
