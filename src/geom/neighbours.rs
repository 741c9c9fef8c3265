//! Spheres closer than a reach, found on a grid of cells at least that
//! large (time linear in the number of spheres), in open space or in a
//! periodic box under the minimum-image convention.

use super::vector::Vec3;

/// b - a, under the minimum image in the periodic box `sides` if any.
pub fn min_image(a: &Vec3, b: &Vec3, sides: Option<[f64; 3]>) -> Vec3 {
    [0, 1, 2].map(|k| {
        let x = b[k] - a[k];
        match sides {
            Some(l) => x - l[k] * (x / l[k]).round(),
            None => x,
        }
    })
}

/// For every sphere, the others closer than `reach` (minimum image when
/// periodic), from a grid of cells of side `reach`.
pub fn within(p: &[Vec3], sides: Option<[f64; 3]>, reach: f64) -> Vec<Vec<usize>> {
    let lo = [0, 1, 2].map(|k| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min));
    let extent = [0, 1, 2].map(|k| match sides {
        Some(l) => l[k],
        None => p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max) - lo[k] + 1e-9,
    });
    let origin = if sides.is_some() { [0.0; 3] } else { lo };
    let m = extent.map(|e| ((e / reach).floor() as i64).max(1));
    let key = |q: &Vec3| {
        [0, 1, 2].map(|k| {
            let x = match sides {
                Some(l) => q[k].rem_euclid(l[k]),
                None => q[k] - origin[k],
            };
            ((x / extent[k] * m[k] as f64) as i64).clamp(0, m[k] - 1)
        })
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
        let d = min_image(&p[i], &p[j], sides);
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
                        if sides.is_some() {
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
}
