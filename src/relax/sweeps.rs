//! Pairwise moves along lines of centres (Gauss–Seidel sweeps): each
//! overlapping pair is pushed apart by its overlap, half each (all of it
//! to the other sphere when one is fixed), pair after pair, until no
//! overlap exceeds the tolerance or the sweep bound is reached. Exact in
//! the sense that every pair it passes ends within the tolerance; its
//! convergence slows as the system grows, so it serves the MCM cluster's
//! original protocol and finishing touches, not dense packings.

use super::pair_list::{separation, PairList, Sides};
use crate::geom::vector::{norm2, Vec3};
use crate::relax::tuning::SWEEP_SKIN;

/// Sweeps until every overlap is at most `overlap` x `d`; returns whether
/// it got there and the sweeps used. The first `fixed` spheres stay.
pub fn sweep(
    p: &mut [Vec3],
    sides: &Sides,
    d: f64,
    fixed: usize,
    overlap: f64,
    max_sweeps: u32,
) -> (bool, u32) {
    let tol = overlap * d;
    let mut list = PairList::build(p, sides, d, &[], SWEEP_SKIN * d);
    for sweep in 1..=max_sweeps {
        let mut worst: f64 = 0.0;
        for i in 0..p.len() {
            for &j in list.row(i) {
                let j = j as usize;
                if j < fixed {
                    continue; // both fixed (i < j)
                }
                let x = separation(&p[i], &p[j], sides);
                let r = norm2(&x).sqrt();
                let gap = d - r;
                if gap <= tol {
                    continue;
                }
                worst = worst.max(gap);
                let e = if r > 0.0 {
                    x.map(|c| c / r)
                } else {
                    [1.0, 0.0, 0.0]
                };
                let (move_i, move_j) = if i < fixed {
                    (0.0, gap)
                } else {
                    (0.5 * gap, 0.5 * gap)
                };
                for k in 0..3 {
                    p[i][k] -= move_i * e[k];
                    p[j][k] += move_j * e[k];
                }
            }
        }
        if worst <= tol {
            return (true, sweep);
        }
        if list.stale(p) {
            list = PairList::build(p, sides, d, &[], SWEEP_SKIN * d);
        }
    }
    (false, max_sweeps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three spheres on a line, the middle one fixed and overlapping both.
    #[test]
    fn a_fixed_sphere_stays_and_its_neighbours_move_off() {
        let mut p = vec![[0.0; 3], [0.5, 0.0, 0.0], [-0.25, 0.0, 0.0]];
        let (ok, _) = sweep(&mut p, &None, 1.0, 1, 1e-12, 100);
        assert!(ok);
        assert_eq!(p[0], [0.0; 3]);
        assert!((p[1][0] - 1.0).abs() < 1e-12 && (p[2][0] + 1.0).abs() < 1e-12);
    }
}
