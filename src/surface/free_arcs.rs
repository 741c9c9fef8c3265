//! The free surface of a disk (2D parking and caging): the arcs of its
//! contact circle where another disk can touch it without overlapping a
//! neighbour; exact saturation and uniform sampling.
//!
//! With the disk at the origin and a neighbour at a (|a| < 2), a touching
//! disk at unit direction x overlaps it iff x . a > |a|^2 / 2, as in 3D (see
//! [`crate::surface::polytope`]). The free set is the unit circle cut by the polygon
//! P = { x : x . a_k <= |a_k|^2 / 2 } (four far lines |x_i| <= 10 bound it);
//! it has positive length exactly when some vertex of P lies strictly
//! outside the unit disk. The vertices are the intersections of two lines
//! that satisfy all others; with tens of lines they are simply enumerated,
//! each decision filtered in f64 and exact in integers when close.
//! Sampling works on angles: the blocked arcs are open, of half-width
//! acos(|a_k| / 2) about a_k, and the gaps between them are drawn from by
//! length.

use crate::geom::integer::{lowest_exponent, scaled_integer};
use crate::surface::tuning::{ARC_DRAWS, ARC_FILTER, FAR};
use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use rand::RngExt;
use std::f64::consts::TAU;

struct Line {
    a: [f64; 2],
    /// |a|^2 (the line is x . a = r / 2).
    r: f64,
    exact: [BigInt; 2],
    exact_r: BigInt,
}

/// The free arcs of one disk.
pub struct FreeArcs {
    lines: Vec<Line>,
    neighbours: usize,
    /// The exact coordinates are 2^shift x the true ones.
    shift: usize,
}

impl FreeArcs {
    /// The free arcs of the disk at `centre` among `others` (only those
    /// closer than 2 matter).
    pub fn new(centre: &[f64; 2], others: &[[f64; 2]]) -> FreeArcs {
        let near: Vec<&[f64; 2]> = others
            .iter()
            .filter(|o| {
                let d2 = (o[0] - centre[0]).powi(2) + (o[1] - centre[1]).powi(2);
                d2 < 4.0 * (1.0 + 1e-12) && d2 > 0.0
            })
            .collect();
        let far = [2.0 * FAR];
        let lowest = lowest_exponent(near.iter().flat_map(|o| o.iter()).chain(centre).chain(&far));
        let integer = |x: f64| scaled_integer(x, lowest);
        let c = centre.map(integer);
        let mut lines: Vec<Line> = near
            .iter()
            .map(|o| {
                let a = [o[0] - centre[0], o[1] - centre[1]];
                let exact = [integer(o[0]) - &c[0], integer(o[1]) - &c[1]];
                line(a, exact)
            })
            .collect();
        let neighbours = lines.len();
        for (x, y) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let a = [2.0 * FAR * x, 2.0 * FAR * y];
            lines.push(line(a, a.map(integer)));
        }
        FreeArcs {
            lines,
            neighbours,
            shift: (-lowest).max(0) as usize,
        }
    }

    /// Neighbours within reach (not counting the far lines).
    pub fn neighbours(&self) -> usize {
        self.neighbours
    }

    /// Exact: the free set has no length (no random disk can be added).
    pub fn saturated(&self) -> bool {
        let n = self.lines.len();
        for i in 0..n {
            for j in i + 1..n {
                if let Some(v) = Vertex::new(&self.lines[i], &self.lines[j]) {
                    if v.outside_unit_disk(self.shift)
                        && (0..n).all(|k| v.satisfies(&self.lines[k]))
                    {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// A uniformly random free direction, or `None` when the disk is
    /// saturated or the free arcs are too short to hit.
    pub fn sample<R: RngExt>(&self, rng: &mut R) -> Option<[f64; 2]> {
        if self.saturated() {
            return None;
        }
        self.sample_unsaturated(rng)
    }

    /// [`Self::sample`] for a caller that has found the surface not
    /// saturated already (saturation is the costly part).
    pub fn sample_unsaturated<R: RngExt>(&self, rng: &mut R) -> Option<[f64; 2]> {
        let gaps = self.gaps();
        let total: f64 = gaps.iter().map(|g| g.1 - g.0).sum();
        if !(total > 0.0) {
            return None;
        }
        let real = &self.lines[..self.neighbours];
        for _ in 0..ARC_DRAWS {
            let mut pick = rng.random::<f64>() * total;
            let mut angle = gaps[gaps.len() - 1].1;
            for &(from, to) in &gaps {
                if pick < to - from {
                    angle = from + pick;
                    break;
                }
                pick -= to - from;
            }
            let x = [angle.cos(), angle.sin()];
            if real
                .iter()
                .all(|l| x[0] * l.a[0] + x[1] * l.a[1] <= 0.5 * l.r)
            {
                return Some(x);
            }
        }
        None
    }

    /// The complement of the blocked open arcs, as angle intervals within
    /// [0, 2 pi) (computed in f64).
    fn gaps(&self) -> Vec<(f64, f64)> {
        let mut blocked: Vec<(f64, f64)> = Vec::new();
        for l in &self.lines[..self.neighbours] {
            let centre = l.a[1].atan2(l.a[0]).rem_euclid(TAU);
            let half = (0.5 * l.r.sqrt()).min(1.0).acos();
            let (from, to) = (centre - half, centre + half);
            if from < 0.0 {
                blocked.push((from + TAU, TAU));
                blocked.push((0.0, to));
            } else if to > TAU {
                blocked.push((from, TAU));
                blocked.push((0.0, to - TAU));
            } else {
                blocked.push((from, to));
            }
        }
        blocked.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut gaps = Vec::new();
        let mut reached = 0.0;
        for (from, to) in blocked {
            if from > reached {
                gaps.push((reached, from));
            }
            reached = f64::max(reached, to);
        }
        if reached < TAU {
            gaps.push((reached, TAU));
        }
        gaps
    }
}

fn line(a: [f64; 2], exact: [BigInt; 2]) -> Line {
    let exact_r = &exact[0] * &exact[0] + &exact[1] * &exact[1];
    Line {
        a,
        r: a[0] * a[0] + a[1] * a[1],
        exact,
        exact_r,
    }
}

/// The meeting point of two lines, N / (2 det) with det > 0, in f64 with
/// the magnitudes that bound its rounding, and the two lines to redo it
/// exactly.
struct Vertex<'a> {
    n: [f64; 2],
    n_abs: [f64; 2],
    det: f64,
    det_abs: f64,
    lines: [&'a Line; 2],
}

impl<'a> Vertex<'a> {
    fn new(p: &'a Line, q: &'a Line) -> Option<Vertex<'a>> {
        let det = p.a[0] * q.a[1] - p.a[1] * q.a[0];
        let det_abs = (p.a[0] * q.a[1]).abs() + (p.a[1] * q.a[0]).abs();
        let parallel = if det.abs() > ARC_FILTER * det_abs {
            false
        } else {
            let (x, y) = (&p.exact, &q.exact);
            (&x[0] * &y[1] - &x[1] * &y[0]).is_zero()
        };
        if parallel {
            return None;
        }
        let exact_det = &p.exact[0] * &q.exact[1] - &p.exact[1] * &q.exact[0];
        let sign = if exact_det.is_positive() { 1.0 } else { -1.0 };
        let n = [
            sign * (p.r * q.a[1] - q.r * p.a[1]),
            sign * (p.a[0] * q.r - q.a[0] * p.r),
        ];
        let n_abs = [
            (p.r * q.a[1]).abs() + (q.r * p.a[1]).abs(),
            (p.a[0] * q.r).abs() + (q.a[0] * p.r).abs(),
        ];
        Some(Vertex {
            n,
            n_abs,
            det: sign * det,
            det_abs,
            lines: if sign > 0.0 { [p, q] } else { [q, p] },
        })
    }

    /// The exact N and det (det > 0).
    fn exact(&self) -> ([BigInt; 2], BigInt) {
        let [p, q] = self.lines;
        let n = [
            &p.exact_r * &q.exact[1] - &q.exact_r * &p.exact[1],
            &p.exact[0] * &q.exact_r - &q.exact[0] * &p.exact_r,
        ];
        (n, &p.exact[0] * &q.exact[1] - &p.exact[1] * &q.exact[0])
    }

    /// |V| > 1, i.e. |N|^2 > 4 det^2 (exactly: N scales as the cube of
    /// the coordinates, det as the square, hence 4^shift more on the right).
    fn outside_unit_disk(&self, shift: usize) -> bool {
        let lhs = self.n[0] * self.n[0] + self.n[1] * self.n[1];
        let rhs = 4.0 * self.det * self.det;
        let bound = self.n_abs[0].powi(2) + self.n_abs[1].powi(2) + 4.0 * self.det_abs.powi(2);
        if (lhs - rhs).abs() > ARC_FILTER * bound {
            return lhs > rhs;
        }
        let (n, det) = self.exact();
        &n[0] * &n[0] + &n[1] * &n[1] > (&det * &det) << (2 * shift + 2)
    }

    /// V . a <= |a|^2 / 2, i.e. a . N <= |a|^2 det.
    fn satisfies(&self, l: &Line) -> bool {
        let lhs = l.a[0] * self.n[0] + l.a[1] * self.n[1];
        let rhs = l.r * self.det;
        let bound =
            l.a[0].abs() * self.n_abs[0] + l.a[1].abs() * self.n_abs[1] + l.r * self.det_abs;
        if (lhs - rhs).abs() > ARC_FILTER * bound {
            return lhs <= rhs;
        }
        let (n, det) = self.exact();
        &l.exact[0] * &n[0] + &l.exact[1] * &n[1] <= &l.exact_r * det
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn free(x: &[f64; 2], others: &[[f64; 2]]) -> bool {
        others
            .iter()
            .all(|o| (x[0] - o[0]).powi(2) + (x[1] - o[1]).powi(2) >= 1.0)
    }

    #[test]
    fn saturation_is_exact_at_a_touching_point() {
        // The lines of (1, 1) and (1, -1) meet at (1, 0), exactly on the
        // unit circle: no free length is left, only that point.
        let mut others = vec![
            [0.0, 1.0],
            [0.0, -1.0],
            [-1.0, 0.0],
            [1.0, 1.0],
            [1.0, -1.0],
        ];
        assert!(FreeArcs::new(&[0.0; 2], &others).saturated());
        // Moved out by one ulp, a gap opens, too short to sample.
        others[3] = [1.0 + f64::EPSILON, 1.0];
        let s = FreeArcs::new(&[0.0; 2], &others);
        assert!(!s.saturated());
        // Moved away by 1e-3, the gap is sampled, and only there.
        others[3] = [1.001, 1.0];
        let s = FreeArcs::new(&[0.0; 2], &others);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..100 {
            let x = s.sample(&mut rng).unwrap();
            assert!(others
                .iter()
                .all(|o| (x[0] - o[0]).hypot(x[1] - o[1]) >= 1.0 - 1e-12));
            assert!(x[0] > 0.999 && x[1] > 0.0, "{x:?}");
        }
        // Shifted, the exact decisions are the same.
        let c = [5.5, -2.25];
        let mut moved: Vec<[f64; 2]> = [
            [0.0, 1.0],
            [0.0, -1.0],
            [-1.0, 0.0],
            [1.0, 1.0],
            [1.0, -1.0],
        ]
        .iter()
        .map(|p| [p[0] + c[0], p[1] + c[1]])
        .collect();
        assert!(FreeArcs::new(&c, &moved).saturated());
        moved.remove(2);
        assert!(!FreeArcs::new(&c, &moved).saturated());
    }

    #[test]
    fn an_alone_disk_is_free_and_a_far_neighbour_blocks_nothing() {
        let s = FreeArcs::new(&[0.0; 2], &[[3.0, 0.0]]);
        assert_eq!(s.neighbours(), 0);
        assert!(!s.saturated());
        assert!(s.sample(&mut ChaCha8Rng::seed_from_u64(2)).is_some());
    }

    #[test]
    fn parking_until_saturated_leaves_no_free_point() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            let mut others: Vec<[f64; 2]> = Vec::new();
            loop {
                let s = FreeArcs::new(&[0.0; 2], &others);
                match s.sample(&mut rng) {
                    Some(x) => {
                        assert!(others
                            .iter()
                            .all(|o| (x[0] - o[0]).hypot(x[1] - o[1]) >= 1.0 - 1e-12));
                        others.push(x);
                    }
                    None => {
                        assert!(s.saturated(), "sampling gave up on a free disk");
                        break;
                    }
                }
            }
            // Each contact blocks 120 degrees of centre directions, so 3 to 6.
            assert!((3..=6).contains(&others.len()), "{}", others.len());
            for k in 0..20_000 {
                let t = k as f64 * TAU / 20_000.0 + 1e-7;
                assert!(!free(&[t.cos(), t.sin()], &others));
            }
        }
    }

    #[test]
    fn samples_are_uniform_over_the_free_arcs() {
        let others = [[1.3, 0.2], [-0.5, 1.2], [-0.9, -1.1]];
        let s = FreeArcs::new(&[0.0; 2], &others);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let sector = |x: &[f64; 2]| ((x[1].atan2(x[0]).rem_euclid(TAU)) / TAU * 8.0) as usize % 8;
        let n = 40_000;
        let mut ours = [0f64; 8];
        for _ in 0..n {
            ours[sector(&s.sample(&mut rng).unwrap())] += 1.0;
        }
        let mut reference = [0f64; 8];
        let mut accepted = 0;
        while accepted < n {
            let t = rng.random::<f64>() * TAU;
            let x = [t.cos(), t.sin()];
            if free(&x, &others) {
                reference[sector(&x)] += 1.0;
                accepted += 1;
            }
        }
        let mut chi2 = 0.0;
        for k in 0..8 {
            let (x, y) = (ours[k], reference[k]);
            if x + y > 0.0 {
                chi2 += (x - y).powi(2) / (x + y);
            }
        }
        // At most 7 degrees of freedom; 24.3 is the 0.999 quantile.
        assert!(chi2 < 24.3, "chi2 = {chi2}: {ours:?} vs {reference:?}");
    }
}
