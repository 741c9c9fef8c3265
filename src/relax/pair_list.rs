//! A Verlet neighbour list over a cell grid: for every sphere, the others
//! within a reach (contact plus a skin), in compressed rows, valid until
//! some sphere has moved half the skin since it was built.
//!
//! In a periodic box the positions are wrapped into the box when the list
//! is built, so that until the next build every difference of two
//! positions lies within one and a half box sides and the minimum image
//! needs one comparison per axis instead of a rounding.

use crate::geom::vector::{norm2, sub, Vec3};
use crate::relax::contact;
use crate::relax::tuning::{CHUNK, RELAX_PARALLEL_FROM};
use rayon::prelude::*;

/// Open space (`None`) or a periodic box with these sides.
pub type Sides = Option<[f64; 3]>;

/// b - a under the minimum image, for positions wrapped into the box at
/// the last build and moved by less than a side since.
#[inline]
pub fn separation(a: &Vec3, b: &Vec3, sides: &Sides) -> Vec3 {
    let mut x = sub(b, a);
    if let Some(l) = sides {
        for k in 0..3 {
            if x[k] > 0.5 * l[k] {
                x[k] -= l[k];
            } else if x[k] < -0.5 * l[k] {
                x[k] += l[k];
            }
        }
    }
    x
}

/// Wraps positions into the periodic box [0, l).
pub fn wrap(p: &mut [Vec3], l: &[f64; 3]) {
    for q in p.iter_mut() {
        for k in 0..3 {
            q[k] = q[k].rem_euclid(l[k]);
            if q[k] >= l[k] {
                q[k] = 0.0; // rem_euclid of a tiny negative number
            }
        }
    }
}

/// The list, each pair once: row i holds the j > i closer than the reach,
/// at `upper[start[i]..start[i + 1]]`. For the forces' chunks of `chunk`
/// spheres ([`force_chunk`]), `cross[cross_start[j]..cross_start[j + 1]]`
/// are the i < j of earlier chunks whose rows hold j, ascending.
pub struct PairList {
    pub start: Vec<u32>,
    pub upper: Vec<u32>,
    pub chunk: usize,
    cross_start: Vec<u32>,
    cross: Vec<u32>,
    anchor: Vec<Vec3>,
    skin: f64,
}

impl PairList {
    /// The pairs closer than their contact distance plus `skin` (the
    /// contact distance `d`, or `d` times the mean of the pair's `sizes`
    /// when it is not empty; [`crate::relax::contact`]). Periodic positions
    /// are wrapped into the box first. The largest reach must be below
    /// half the smallest side, so that a pair meets through one image.
    pub fn build(p: &mut [Vec3], sides: &Sides, d: f64, sizes: &[f64], skin: f64) -> PairList {
        let largest = sizes.iter().copied().fold(1.0f64, f64::max);
        let reach = d * largest + skin;
        if let Some(l) = sides {
            assert!(
                reach < 0.5 * l.iter().copied().fold(f64::INFINITY, f64::min),
                "the pair reach {reach} must be below half the box"
            );
            wrap(p, l);
        }
        let n = p.len();
        let grid = Grid::new(p, sides, reach);
        let rows: Vec<(Vec<u32>, Vec<u32>)> = chunks(n, |range| {
            let mut counts = Vec::with_capacity(range.len());
            // Each candidate is written and kept by its test's outcome,
            // without a branch: half of them (j < i) fail, unpredictably.
            let mut list = vec![0u32; 64];
            let mut len = 0;
            for i in range {
                let before = len;
                grid.visit(&p[i], |j| {
                    if len == list.len() {
                        list.resize(2 * len, 0);
                    }
                    let reach = contact(d, sizes, i, j) + skin;
                    let near = norm2(&separation(&p[i], &p[j], sides)) < reach * reach;
                    list[len] = j as u32;
                    len += ((j > i) & near) as usize;
                });
                counts.push((len - before) as u32);
            }
            list.truncate(len);
            (counts, list)
        });
        let mut start = Vec::with_capacity(n + 1);
        start.push(0u32);
        let mut upper = Vec::with_capacity(rows.iter().map(|r| r.1.len()).sum());
        for (counts, list) in rows {
            for c in counts {
                start.push(start.last().unwrap() + c);
            }
            upper.extend(list);
        }
        // The pairs across chunks, transposed by counting.
        let chunk = force_chunk(n);
        let across = |i: usize, j: usize| i / chunk != j / chunk;
        let mut cross_start = vec![0u32; n + 1];
        for i in 0..n {
            for &j in &upper[start[i] as usize..start[i + 1] as usize] {
                if across(i, j as usize) {
                    cross_start[j as usize + 1] += 1;
                }
            }
        }
        for j in 0..n {
            cross_start[j + 1] += cross_start[j];
        }
        let mut next = cross_start.clone();
        let mut cross = vec![0u32; cross_start[n] as usize];
        for i in 0..n {
            for &j in &upper[start[i] as usize..start[i + 1] as usize] {
                if across(i, j as usize) {
                    cross[next[j as usize] as usize] = i as u32;
                    next[j as usize] += 1;
                }
            }
        }
        PairList {
            start,
            upper,
            chunk,
            cross_start,
            cross,
            anchor: p.to_vec(),
            skin,
        }
    }

    /// The j > i paired with i.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.upper[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// The i < j of earlier chunks paired with j, ascending.
    pub fn cross_row(&self, j: usize) -> &[u32] {
        &self.cross[self.cross_start[j] as usize..self.cross_start[j + 1] as usize]
    }

    /// Whether sphere i, now at `q`, has moved half the skin since the
    /// build, so that a pair now within contact might be missing.
    #[inline]
    pub fn moved_too_far(&self, i: usize, q: &Vec3) -> bool {
        norm2(&sub(q, &self.anchor[i])) > 0.25 * self.skin * self.skin
    }

    /// Whether some sphere has moved too far since the build.
    pub fn stale(&self, p: &[Vec3]) -> bool {
        p.iter().enumerate().any(|(i, q)| self.moved_too_far(i, q))
    }
}

/// The spheres per chunk of the forces: all of them below
/// [`RELAX_PARALLEL_FROM`] (one pass, nothing computed twice), else
/// [`CHUNK`]; it depends on the number of spheres only.
pub fn force_chunk(n: usize) -> usize {
    if n < RELAX_PARALLEL_FROM {
        n.max(1)
    } else {
        CHUNK
    }
}

/// Runs `work` over the fixed chunks of 0..n (in parallel from
/// [`RELAX_PARALLEL_FROM`] spheres), returning the results in chunk order.
pub fn chunks<T: Send>(
    n: usize,
    work: impl Fn(std::ops::Range<usize>) -> T + Sync + Send,
) -> Vec<T> {
    let ranges: Vec<std::ops::Range<usize>> = (0..n.div_ceil(CHUNK))
        .map(|c| c * CHUNK..((c + 1) * CHUNK).min(n))
        .collect();
    if n >= RELAX_PARALLEL_FROM {
        ranges.into_par_iter().map(work).collect()
    } else {
        ranges.into_iter().map(work).collect()
    }
}

/// Spheres sorted by grid cell (cells of side at least the reach).
struct Grid {
    origin: Vec3,
    cell: [f64; 3],
    m: [usize; 3],
    periodic: bool,
    /// Cell c holds `order[first[c]..first[c + 1]]`.
    first: Vec<usize>,
    order: Vec<usize>,
}

impl Grid {
    fn new(p: &[Vec3], sides: &Sides, reach: f64) -> Grid {
        let (origin, extent) = match sides {
            Some(l) => ([0.0; 3], *l),
            None => {
                let lo = [0, 1, 2].map(|k| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min));
                let hi =
                    [0, 1, 2].map(|k| p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max));
                (lo, [0, 1, 2].map(|k| (hi[k] - lo[k]).max(reach)))
            }
        };
        // At most about 2 cells per sphere in open space (a dilute gas).
        let mut side = reach;
        let volume = |s: f64| {
            (0..3)
                .map(|k| (extent[k] / s).floor().max(1.0))
                .product::<f64>()
        };
        while sides.is_none() && volume(side) > 2.0 * p.len() as f64 + 27.0 {
            side *= 1.25;
        }
        let m = [0, 1, 2].map(|k| ((extent[k] / side).floor() as usize).max(1));
        let cell = [0, 1, 2].map(|k| extent[k] / m[k] as f64);
        let mut grid = Grid {
            origin,
            cell,
            m,
            periodic: sides.is_some(),
            first: vec![0; m[0] * m[1] * m[2] + 1],
            order: vec![0; p.len()],
        };
        let keys: Vec<usize> = p.iter().map(|q| grid.key(q)).collect();
        for &k in &keys {
            grid.first[k + 1] += 1;
        }
        for c in 1..grid.first.len() {
            grid.first[c] += grid.first[c - 1];
        }
        let mut next = grid.first.clone();
        for (i, &k) in keys.iter().enumerate() {
            grid.order[next[k]] = i;
            next[k] += 1;
        }
        grid
    }

    fn coords(&self, q: &Vec3) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let x = ((q[k] - self.origin[k]) / self.cell[k]).floor();
            (x.max(0.0) as usize).min(self.m[k] - 1)
        })
    }

    fn key(&self, q: &Vec3) -> usize {
        let c = self.coords(q);
        (c[0] * self.m[1] + c[1]) * self.m[2] + c[2]
    }

    /// Calls `f` with every sphere in the cells around `q`'s (each once).
    fn visit(&self, q: &Vec3, mut f: impl FnMut(usize)) {
        let c = self.coords(q);
        // The cells at -1, 0, +1 along each axis, each once (a periodic
        // axis of one or two cells wraps onto itself).
        let offsets = |k: usize| {
            let m = self.m[k];
            let (mut out, mut len) = ([0usize; 3], 0);
            for d in [-1i64, 0, 1] {
                let x = c[k] as i64 + d;
                let x = if self.periodic {
                    x.rem_euclid(m as i64) as usize
                } else if x < 0 || x >= m as i64 {
                    continue;
                } else {
                    x as usize
                };
                if !out[..len].contains(&x) {
                    out[len] = x;
                    len += 1;
                }
            }
            (out, len)
        };
        let ((xs, nx), (ys, ny), (zs, nz)) = (offsets(0), offsets(1), offsets(2));
        // Cells consecutive along z are consecutive in `order`: one run
        // each, in the same order as cell by cell.
        let (mut runs, mut nr) = ([(0usize, 0usize); 3], 0);
        for &z in &zs[..nz] {
            if nr > 0 && runs[nr - 1].1 == z {
                runs[nr - 1].1 = z + 1;
            } else {
                runs[nr] = (z, z + 1);
                nr += 1;
            }
        }
        for &x in &xs[..nx] {
            for &y in &ys[..ny] {
                let row = (x * self.m[1] + y) * self.m[2];
                for &(lo, hi) in &runs[..nr] {
                    for &j in &self.order[self.first[row + lo]..self.first[row + hi]] {
                        f(j);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::neighbours::pairs;

    #[test]
    fn the_list_holds_what_the_neighbour_grid_finds() {
        // Enough points for several chunks, so that pairs cross them.
        let p: Vec<Vec3> = (0..RELAX_PARALLEL_FROM + 1000)
            .map(|k| {
                let t = k as f64;
                [
                    (t * 0.618).fract() * 16.0 - 0.5,
                    (t * 0.414).fract() * 15.0,
                    (t * 0.732).fract() * 14.0 + 10.0,
                ]
            })
            .collect();
        for sides in [None, Some([16.0, 15.0, 14.0])] {
            let mut q = p.clone();
            let list = PairList::build(&mut q, &sides, 1.0, &[], 0.3);
            let mut found: Vec<(usize, usize)> = (0..q.len())
                .flat_map(|i| list.row(i).iter().map(move |&j| (i, j as usize)))
                .collect();
            found.sort_unstable();
            assert_eq!(list.chunk, CHUNK);
            assert!(!list.cross.is_empty());
            for j in 0..q.len() {
                let c = list.chunk;
                let earlier: Vec<u32> = (0..j / c * c)
                    .filter(|&i| list.row(i).contains(&(j as u32)))
                    .map(|i| i as u32)
                    .collect();
                assert_eq!(list.cross_row(j), &earlier[..]);
            }
            assert_eq!(found, pairs(&p, sides, 1.3), "{sides:?}");
            assert!(!list.stale(&q));
        }
    }
}
