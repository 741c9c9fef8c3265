//! The power test of weighted points, the in-sphere test of regular
//! (weighted Delaunay) triangulations: a point p of weight w lifts to
//! (p, |p|^2 - w), and e conflicts with a tetrahedron when its lifted point
//! lies below the plane through the tetrahedron's lifted vertices, i.e. when
//! its power distance to the tetrahedron's orthosphere is negative.
//!
//! Adaptive like the in-sphere test: the lifted determinant in f64 with a
//! proven error bound, and where that cannot decide, the same determinant
//! in exact integers (floats scaled by a common power of two are integers).
//! Equal weights are the in-sphere test itself, decided by it.

use super::decided::{count, Stage};
use super::integer::{det3_int, lowest_exponent, scaled_integer};
use super::predicates::{insphere, lexicographic, orient3d, Sign};
use num_bigint::BigInt;
use num_traits::Signed;
use std::cmp::Ordering;

/// For a positively oriented tetrahedron (a, b, c, d) with weights `w[0..4]`
/// and a point e of weight `w[4]`: `Positive` when e conflicts with its
/// orthosphere (power distance below zero), `Negative` when not, `Zero` on
/// it. With all weights equal this is [`insphere`].
pub fn power_test(t: [&[f64; 3]; 4], e: &[f64; 3], w: [f64; 5]) -> Sign {
    if w.iter().all(|&x| x == w[4]) {
        count(Stage::PowerEqualWeights);
        return insphere(t[0], t[1], t[2], t[3], e);
    }
    let d = [0, 1, 2, 3].map(|k| sub(t[k], e));
    // Lifted heights relative to e: |p - e|^2 - (w_p - w_e), and a bound
    // on each one's magnitude.
    let lift = [0, 1, 2, 3].map(|k| norm2(&d[k]) - (w[k] - w[4]));
    let bound = [0, 1, 2, 3].map(|k| norm2(&d[k]) + w[k].abs() + w[4].abs());
    let (det, permanent) = lifted(&d, &lift, &bound);
    // Far from underflow, where the bound's relative errors hold.
    if det.abs() > POWER_ERROR * permanent && permanent > 1e-250 {
        count(Stage::PowerFilter);
        return Sign::of(det).flip();
    }
    count(Stage::PowerExact);
    exact_power_test(t, e, w)
}

/// The relative error bound of the f64 determinant against the permanent
/// computed with the bounds of the lifted heights: twice the first-stage
/// bound of Shewchuk's in-sphere test (16 eps, its lifts included), which
/// covers the two further roundings of each lifted height (the weights'
/// difference and its subtraction, each within eps of the bound), with a
/// margin for the rounding of the permanent itself.
const POWER_ERROR: f64 = 32.0 * (f64::EPSILON / 2.0) * 1.000_001;

/// The 4 x 4 determinant of rows (d_k, lift_k), sign as `robust`'s
/// in-sphere (positive when e is outside a positive tetrahedron), and the
/// same expansion over absolute values with the bounds in place of the
/// lifts.
fn lifted(d: &[[f64; 3]; 4], lift: &[f64; 4], bound: &[f64; 4]) -> (f64, f64) {
    let [a, b, c, e] = d;
    let minor2 = |p: &[f64; 3], q: &[f64; 3]| p[0] * q[1] - q[0] * p[1];
    let perm2 = |p: &[f64; 3], q: &[f64; 3]| (p[0] * q[1]).abs() + (q[0] * p[1]).abs();
    let (ab, bc, cd, da, ac, bd) = (
        minor2(a, b),
        minor2(b, c),
        minor2(c, e),
        minor2(e, a),
        minor2(a, c),
        minor2(b, e),
    );
    let (pab, pbc, pcd, pda, pac, pbd) = (
        perm2(a, b),
        perm2(b, c),
        perm2(c, e),
        perm2(e, a),
        perm2(a, c),
        perm2(b, e),
    );
    let abc = a[2] * bc - b[2] * ac + c[2] * ab;
    let bcd = b[2] * cd - c[2] * bd + e[2] * bc;
    let cda = c[2] * da + e[2] * ac + a[2] * cd;
    let dab = e[2] * ab + a[2] * bd + b[2] * da;
    let pabc = a[2].abs() * pbc + b[2].abs() * pac + c[2].abs() * pab;
    let pbcd = b[2].abs() * pcd + c[2].abs() * pbd + e[2].abs() * pbc;
    let pcda = c[2].abs() * pda + e[2].abs() * pac + a[2].abs() * pcd;
    let pdab = e[2].abs() * pab + a[2].abs() * pbd + b[2].abs() * pda;
    let det = (lift[3] * abc - lift[2] * dab) + (lift[1] * cda - lift[0] * bcd);
    let permanent = bound[3] * pabc + bound[2] * pdab + bound[1] * pcda + bound[0] * pbcd;
    (det, permanent)
}

/// [`power_test`] in exact integers.
fn exact_power_test(t: [&[f64; 3]; 4], e: &[f64; 3], w: [f64; 5]) -> Sign {
    let coords = t.iter().flat_map(|p| p.iter()).chain(e.iter());
    let (a, b) = (lowest_exponent(coords), lowest_exponent(&w));
    // Lifted heights in units of 2^m: coordinates' squares carry 2^(2a),
    // weights 2^b.
    let m = (2 * a).min(b);
    let (square_shift, weight_shift) = ((2 * a - m) as usize, (b - m) as usize);
    let int = |x: f64| scaled_integer(x, a);
    let e_int = e.map(int);
    let we = scaled_integer(w[4], b);
    let rows: Vec<([BigInt; 3], BigInt)> = (0..4)
        .map(|k| {
            let d = [0, 1, 2].map(|i| int(t[k][i]) - &e_int[i]);
            let norm: BigInt = d.iter().map(|x| x * x).sum();
            let lift = (norm << square_shift) - ((scaled_integer(w[k], b) - &we) << weight_shift);
            (d, lift)
        })
        .collect();
    // Expansion along the lifted column, with the sign convention of
    // `lifted`.
    let minor = |skip: usize| {
        let q: Vec<&[BigInt; 3]> = (0..4).filter(|&k| k != skip).map(|k| &rows[k].0).collect();
        det3_int(q[0], q[1], q[2])
    };
    let det = &rows[3].1 * minor(3) - &rows[2].1 * minor(2) + &rows[1].1 * minor(1)
        - &rows[0].1 * minor(0);
    if det.is_positive() {
        Sign::Negative
    } else if det.is_negative() {
        Sign::Positive
    } else {
        Sign::Zero
    }
}

/// [`power_test`] under symbolic perturbation of the lifted heights (as
/// [`insphere_perturbed`](super::perturbed::insphere_perturbed), by the
/// rank of the points in the order of their coordinates and then their
/// weights): never `Zero` unless e repeats a vertex with its weight. Ties
/// between weighted points can need more than the unweighted two terms (e
/// on an edge's line and on the orthosphere without being a vertex), so
/// every term is tried; the last, e's own, is the orientation of the
/// tetrahedron, never zero.
pub fn power_test_perturbed(t: [&[f64; 3]; 4], e: &[f64; 3], w: [f64; 5]) -> Sign {
    let exact = power_test(t, e, w);
    if exact != Sign::Zero {
        return exact;
    }
    let at = |k: usize| if k == 4 { e } else { t[k] };
    let order = |i: usize, j: usize| {
        lexicographic(at(i), at(j)).then(w[i].partial_cmp(&w[j]).unwrap_or(Ordering::Equal))
    };
    count(Stage::Perturbed);
    if (0..4).any(|k| order(k, 4) == Ordering::Equal) {
        // e repeats a vertex, weight and all: no perturbation parts them.
        return Sign::Zero;
    }
    let mut ranked = [0usize, 1, 2, 3, 4];
    ranked.sort_unstable_by(|&i, &j| order(j, i));
    for &k in &ranked {
        if k == 4 {
            return Sign::Negative;
        }
        let mut q = t;
        q[k] = e;
        let o = orient3d(q[0], q[1], q[2], q[3]);
        if o != Sign::Zero {
            return o;
        }
    }
    unreachable!("e's own term is the orientation of a positive tetrahedron")
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm2(a: &[f64; 3]) -> f64 {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::perturbed::insphere_perturbed;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const T: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];

    fn tet() -> [&'static [f64; 3]; 4] {
        [&T[0], &T[1], &T[2], &T[3]]
    }

    /// The unit tetrahedron with weight 0 at the origin and 1 at the
    /// others: the point of equal power |x|^2 = |x - e_k|^2 - 1 to all four
    /// is the origin, with power 0, so a point e of weight w_e conflicts
    /// exactly when |e|^2 - w_e < 0.
    #[test]
    fn a_hand_made_orthosphere() {
        let w = |we: f64| [0.0, 1.0, 1.0, 1.0, we];
        let e = [0.5, 0.5, 0.5]; // |e|^2 = 0.75
        assert_eq!(power_test(tet(), &e, w(1.0)), Sign::Positive);
        assert_eq!(power_test(tet(), &e, w(0.5)), Sign::Negative);
        assert_eq!(power_test(tet(), &e, w(0.75)), Sign::Zero);
        // The f64 determinant of the tie is not decided by the filter: the
        // exact path answers.
        assert_eq!(exact_power_test(tet(), &e, w(0.75)), Sign::Zero);
        assert_ne!(power_test_perturbed(tet(), &e, w(0.75)), Sign::Zero);
    }

    /// The filter never decides against the exact integers, on random
    /// weighted points and on ties nudged by an ulp; equal weights are the
    /// in-sphere test.
    #[test]
    fn filtered_and_exact_agree() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut signs = [0usize; 3];
        for round in 0..6_000 {
            let q: [[f64; 3]; 5] =
                std::array::from_fn(|_| [0, 1, 2].map(|_| rng.random::<f64>() * 2.0 - 1.0));
            let t = [&q[0], &q[1], &q[2], &q[3]];
            if orient3d(t[0], t[1], t[2], t[3]) != Sign::Positive {
                continue;
            }
            let mut w: [f64; 5] = std::array::from_fn(|_| rng.random::<f64>() * 0.3);
            if round % 2 == 0 {
                // Put e on the orthosphere: its weight is its power to it,
                // found exactly by bisection on the exact test, then an ulp
                // either way.
                let (mut lo, mut hi) = (-10.0f64, 10.0f64);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    w[4] = mid;
                    if exact_power_test(t, &q[4], w) == Sign::Positive {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                w[4] = if round % 4 == 0 { lo } else { hi };
            }
            let got = power_test(t, &q[4], w);
            assert_eq!(got, exact_power_test(t, &q[4], w), "{q:?} {w:?}");
            signs[got as usize] += 1;
        }
        assert!(signs[0] > 100 && signs[2] > 100, "{signs:?}");
        for _ in 0..1000 {
            let q: [[f64; 3]; 5] = std::array::from_fn(|_| [0, 1, 2].map(|_| rng.random::<f64>()));
            let t = [&q[0], &q[1], &q[2], &q[3]];
            if orient3d(t[0], t[1], t[2], t[3]) != Sign::Positive {
                continue;
            }
            assert_eq!(
                power_test(t, &q[4], [0.25; 5]),
                insphere(t[0], t[1], t[2], t[3], &q[4])
            );
            assert_eq!(
                exact_power_test(t, &q[4], [0.0, 0.0, 0.0, 0.0, 1e-300]),
                insphere(t[0], t[1], t[2], t[3], &q[4]),
                "a vanishing weight changes no decided sign"
            );
        }
    }

    /// Equal weights perturb as the unweighted test does: the cube's
    /// corners.
    #[test]
    fn equal_weights_perturb_as_the_in_sphere_test() {
        let corners: Vec<[f64; 3]> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        for a in 0..8 {
            for b in 0..8 {
                for c in 0..8 {
                    let t = [&corners[0], &corners[a], &corners[b], &corners[c]];
                    if orient3d(t[0], t[1], t[2], t[3]) != Sign::Positive {
                        continue;
                    }
                    for e in corners.iter().filter(|e| !t.contains(e)) {
                        let got = power_test_perturbed(t, e, [2.0; 5]);
                        assert_eq!(got, insphere_perturbed(t, e));
                    }
                }
            }
        }
    }

    /// A point at a vertex's place: the heavier one wins, an equal weight is
    /// the same point.
    #[test]
    fn coincident_points_are_decided_by_weight() {
        let e = T[1];
        let w = |we: f64| [0.0, 0.5, 0.0, 0.0, we];
        assert_eq!(power_test_perturbed(tet(), &e, w(0.7)), Sign::Positive);
        assert_eq!(power_test_perturbed(tet(), &e, w(0.3)), Sign::Negative);
        assert_eq!(power_test_perturbed(tet(), &e, w(0.5)), Sign::Zero);
    }

    #[test]
    fn integer_scaling_is_exact_for_large_and_small_weights() {
        let e = [0.25, 0.25, 0.25]; // |e|^2 = 3/16
        for scale in [2f64.powi(-130), 1.0, 2f64.powi(130)] {
            let t = T.map(|p| p.map(|x| x * scale));
            let e = e.map(|x| x * scale);
            let t = [&t[0], &t[1], &t[2], &t[3]];
            let s2 = scale * scale;
            let w = |we: f64| [0.0, s2, s2, s2, we * s2];
            assert_eq!(exact_power_test(t, &e, w(3.0 / 16.0)), Sign::Zero);
            assert_eq!(exact_power_test(t, &e, w(0.2)), Sign::Positive);
            assert_eq!(exact_power_test(t, &e, w(0.18)), Sign::Negative);
            for we in [3.0 / 16.0, 0.2, 0.18] {
                assert_eq!(power_test(t, &e, w(we)), exact_power_test(t, &e, w(we)));
            }
        }
    }
}
