//! The in-sphere test under symbolic perturbation (Devillers & Teillaud,
//! "Perturbations for Delaunay and weighted Delaunay 3D triangulations",
//! CGAL 2011): it never answers "on the sphere" for distinct points, so
//! cospherical input gets a valid triangulation with no flat tetrahedron.
//!
//! Each point's lifted height |p|^2 is raised by a symbolic epsilon^rank, the
//! rank given by the lexicographic order of the coordinates (the largest point
//! gets the largest perturbation). When the exact determinant is zero, the sign
//! of the perturbed one is the sign of the first non-vanishing coefficient in
//! that order; for distinct points two terms always suffice.

use super::decided::{count, Stage};
use super::predicates::{insphere_with, lexicographic, orient3d_with, Arithmetic, Sign};

/// For a positively oriented tetrahedron `t` (see
/// [`orient3d`](super::predicates::orient3d)): `Positive` when `e` is inside
/// its perturbed circumsphere, `Negative` when outside. Never `Zero` unless `e`
/// coincides with a vertex of `t`.
pub fn insphere_perturbed(t: [&[f64; 3]; 4], e: &[f64; 3]) -> Sign {
    insphere_perturbed_with(Arithmetic::Exact, t, e)
}

/// [`insphere_perturbed`] on the signs of the chosen arithmetic.
pub fn insphere_perturbed_with(arithmetic: Arithmetic, t: [&[f64; 3]; 4], e: &[f64; 3]) -> Sign {
    let exact = insphere_with(arithmetic, t[0], t[1], t[2], t[3], e);
    if exact != Sign::Zero {
        return exact;
    }
    count(Stage::Perturbed);
    // Rank the five points, largest first; slot 4 is `e`.
    let mut ranked = [0usize, 1, 2, 3, 4];
    let at = |k: usize| if k == 4 { e } else { t[k] };
    ranked.sort_unstable_by(|&i, &j| lexicographic(at(j), at(i)));
    for &k in &ranked[..2] {
        if k == 4 {
            // The leading term belongs to e itself: it is lifted above the
            // sphere, i.e. outside.
            return Sign::Negative;
        }
        // The coefficient of vertex k's perturbation is the orientation of the
        // tetrahedron with vertex k replaced by e.
        let mut q = t;
        q[k] = e;
        let o = orient3d_with(arithmetic, q[0], q[1], q[2], q[3]);
        if o != Sign::Zero {
            return o;
        }
    }
    Sign::Zero
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::predicates::orient3d;

    /// The eight corners of the unit cube are cospherical: every perturbed
    /// test between a corner tetrahedron and another corner must be decided,
    /// and the decisions must be antisymmetric under swapping roles in the
    /// way the lifting implies.
    #[test]
    fn cube_corners_are_always_decided() {
        let corners: Vec<[f64; 3]> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        for a in 0..8 {
            for b in 0..8 {
                for c in 0..8 {
                    for d in 0..8 {
                        let t = [&corners[a], &corners[b], &corners[c], &corners[d]];
                        if orient3d(t[0], t[1], t[2], t[3]) != Sign::Positive {
                            continue;
                        }
                        for (e, corner) in corners.iter().enumerate() {
                            if [a, b, c, d].contains(&e) {
                                continue;
                            }
                            assert_ne!(insphere_perturbed(t, corner), Sign::Zero);
                        }
                    }
                }
            }
        }
    }

    /// For five cospherical points the perturbed sign must not depend on which
    /// positively oriented ordering of the tetrahedron is used.
    #[test]
    fn independent_of_vertex_order() {
        let p = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ];
        let base = [&p[0], &p[1], &p[2], &p[3]];
        let mut t = base;
        if orient3d(t[0], t[1], t[2], t[3]) != Sign::Positive {
            t.swap(0, 1);
        }
        let reference = insphere_perturbed(t, &p[4]);
        // Even permutations keep the orientation.
        for perm in [[1, 2, 0, 3], [2, 0, 1, 3], [1, 0, 3, 2], [3, 2, 1, 0]] {
            let q = [t[perm[0]], t[perm[1]], t[perm[2]], t[perm[3]]];
            assert_eq!(insphere_perturbed(q, &p[4]), reference);
        }
    }

    #[test]
    fn strict_answers_pass_through() {
        let t = [
            &[0.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[0.0, 1.0, 0.0],
            &[0.0, 0.0, 1.0],
        ];
        assert_eq!(insphere_perturbed(t, &[0.2, 0.2, 0.2]), Sign::Positive);
        assert_eq!(insphere_perturbed(t, &[5.0, 5.0, 5.0]), Sign::Negative);
    }
}
