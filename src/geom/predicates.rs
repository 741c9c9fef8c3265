//! The only caller of `robust`: exact signs of the orientation and in-sphere
//! determinants, with the sign conventions fixed here once.
//!
//! `robust`'s `orient3d` is positive when the fourth point lies *below* the
//! plane of the first three (seen with them counter-clockwise); we flip it so
//! that the unit tetrahedron (0, e1, e2, e3) is positive, as CGAL does.

use super::decided::{count, Stage};
use robust::{Coord, Coord3D};
use std::cmp::Ordering;

/// The exact sign of a determinant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sign {
    Negative,
    Zero,
    Positive,
}

impl Sign {
    /// The sign of a value (zero for zero and NaN).
    pub(crate) fn of(value: f64) -> Sign {
        if value > 0.0 {
            Sign::Positive
        } else if value < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }
}

/// Which arithmetic decides the signs. `Exact` (adaptive, always the
/// default) or `Naive`: plain f64 determinants, a deliberately fragile
/// baseline kept only to show in the stability matrix what exactness buys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Arithmetic {
    #[default]
    Exact,
    Naive,
}

/// Smallest non-zero magnitude for which `robust` stays exact (2^-142).
pub const MIN_COORDINATE: f64 = 1.793662034335766e-43;
/// Largest magnitude for which `robust` stays exact (2^201).
pub const MAX_COORDINATE: f64 = 3.2138760885179806e60;

/// Why a coordinate cannot enter the exact predicates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CoordinateProblem {
    NotFinite,
    TooSmall,
    TooLarge,
}

/// Checks that `x` is finite and in the range where the predicates are exact
/// (zero, or magnitude in [2^-142, 2^201]).
pub fn check_coordinate(x: f64) -> Result<(), CoordinateProblem> {
    if !x.is_finite() {
        Err(CoordinateProblem::NotFinite)
    } else if x != 0.0 && x.abs() < MIN_COORDINATE {
        Err(CoordinateProblem::TooSmall)
    } else if x.abs() > MAX_COORDINATE {
        Err(CoordinateProblem::TooLarge)
    } else {
        Ok(())
    }
}

fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn c2(p: &[f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Sign of det[b - a, c - a, d - a]: `Positive` when d lies on the side of the
/// plane (a, b, c) that (b - a) x (c - a) points to. The unit tetrahedron
/// (0, e1, e2, e3) is `Positive`.
#[inline]
pub fn orient3d(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Sign {
    Sign::of(robust::orient3d(c3(a), c3(b), c3(c), c3(d))).flip()
}

/// Like [`orient3d`], but also returns the adaptive-exact determinant value
/// (correct sign, accurate to a few ulps), for use as a denominator.
#[inline]
pub fn orient3d_value(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// For a tetrahedron (a, b, c, d) with `orient3d(a, b, c, d) == Positive`:
/// `Positive` when e lies strictly inside its circumsphere, `Negative` when
/// strictly outside, `Zero` when on it. The sign flips for a negative
/// tetrahedron.
///
/// A static filter decides first: the determinant as `robust` computes it
/// first, with Shewchuk's first-stage error bound taken over a bound of the
/// permanent from the largest coordinate differences (cheaper than the
/// permanent itself, and a few times larger); only what it cannot decide goes
/// to `robust`'s adaptive test.
#[inline]
pub fn insphere(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> Sign {
    let det = lifted_determinant(a, b, c, d, e);
    let (ae, be, ce, de) = (sub(a, e), sub(b, e), sub(c, e), sub(d, e));
    // Written out, with plain comparisons (the coordinates are finite, so
    // `f64::max`'s care for NaN is not needed): this is the hottest function
    // of a triangulation.
    let max = |x: f64, y: f64| if x > y { x } else { y };
    let largest = |k: usize| max(max(ae[k].abs(), be[k].abs()), max(ce[k].abs(), de[k].abs()));
    if det.abs() > insphere_bound([largest(0), largest(1), largest(2)]) {
        count(Stage::InsphereFilter);
        return Sign::of(det).flip();
    }
    count(Stage::InsphereAdaptive);
    Sign::of(robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e))).flip()
}

/// The in-sphere filter's error bound for points whose coordinates differ by
/// at most `m` on each axis. Each of the permanent's four groups is at most
/// 3 * 2 mx my mz times a lifted norm of at most mx^2 + my^2 + mz^2; the
/// factor above 24 covers the rounding of this bound and of the permanent.
/// Rounding is monotone, so a larger `m` never gives a smaller bound.
#[inline(always)]
pub fn insphere_bound(m: [f64; 3]) -> f64 {
    INSPHERE_ERROR_A * (24.000_001 * m[0] * m[1] * m[2] * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]))
}

/// [`insphere`]'s sign when the plain determinant exceeds `bound`, an
/// [`insphere_bound`] of extents at least the five points' coordinate
/// differences (a static filter: one bound for a whole point set). It then
/// decides as [`insphere`] would, and as the naive arithmetic would.
#[inline(always)]
pub fn insphere_static(
    bound: f64,
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
) -> Option<Sign> {
    let det = lifted_determinant(a, b, c, d, e);
    (det.abs() > bound).then(|| {
        count(Stage::InsphereFilter);
        Sign::of(det).flip()
    })
}

/// Shewchuk's first-stage relative error bound of the in-sphere determinant,
/// (16 + 224 eps) eps with eps = 2^-53.
const INSPHERE_ERROR_A: f64 = (16.0 + 224.0 * f64::EPSILON / 2.0) * (f64::EPSILON / 2.0);

/// The in-sphere determinant in plain f64, as `robust` computes its first
/// stage (sign as `robust`'s).
#[inline]
fn lifted_determinant(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    let (ae, be, ce, de) = (sub(a, e), sub(b, e), sub(c, e), sub(d, e));
    let ab = ae[0] * be[1] - be[0] * ae[1];
    let bc = be[0] * ce[1] - ce[0] * be[1];
    let cd = ce[0] * de[1] - de[0] * ce[1];
    let da = de[0] * ae[1] - ae[0] * de[1];
    let ac = ae[0] * ce[1] - ce[0] * ae[1];
    let bd = be[0] * de[1] - de[0] * be[1];
    let abc = ae[2] * bc - be[2] * ac + ce[2] * ab;
    let bcd = be[2] * cd - ce[2] * bd + de[2] * bc;
    let cda = ce[2] * da + de[2] * ac + ae[2] * cd;
    let dab = de[2] * ab + ae[2] * bd + be[2] * da;
    let lift = |p: &[f64; 3]| p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    (lift(&de) * abc - lift(&ce) * dab) + (lift(&be) * cda - lift(&ae) * bcd)
}

/// Like [`orient2d`], but the adaptive-exact determinant value (twice the
/// signed area; correct sign, accurate to a few ulps).
#[inline]
pub fn orient2d_value(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]) -> f64 {
    robust::orient2d(c2(a), c2(b), c2(c))
}

/// [`orient3d`] in the chosen arithmetic.
#[inline]
pub fn orient3d_with(
    arithmetic: Arithmetic,
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
) -> Sign {
    match arithmetic {
        Arithmetic::Exact => orient3d(a, b, c, d),
        Arithmetic::Naive => {
            let (u, v, w) = (sub(b, a), sub(c, a), sub(d, a));
            Sign::of(
                u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
                    + u[2] * (v[0] * w[1] - v[1] * w[0]),
            )
        }
    }
}

/// [`insphere`] in the chosen arithmetic.
#[inline]
pub fn insphere_with(
    arithmetic: Arithmetic,
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
) -> Sign {
    match arithmetic {
        Arithmetic::Exact => insphere(a, b, c, d, e),
        // Same sign convention as robust's insphere, flipped as in `insphere`.
        Arithmetic::Naive => Sign::of(lifted_determinant(a, b, c, d, e)).flip(),
    }
}

#[inline]
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `Positive` when (a, b, c) turn counter-clockwise, `Negative` clockwise,
/// `Zero` when collinear.
#[inline]
pub fn orient2d(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]) -> Sign {
    Sign::of(robust::orient2d(c2(a), c2(b), c2(c)))
}

/// For counter-clockwise (a, b, c): `Positive` when d lies strictly inside
/// their circumcircle, `Negative` outside, `Zero` on it.
#[inline]
pub fn incircle(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2], d: &[f64; 2]) -> Sign {
    Sign::of(robust::incircle(c2(a), c2(b), c2(c), c2(d)))
}

/// Exact: true when a, b, c lie on one line (or coincide), in 3D.
pub fn collinear3d(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    // The cross product (b - a) x (c - a) vanishes exactly when each of its
    // components, a 2D orientation in one coordinate plane, does.
    let xy = |p: &[f64; 3]| [p[0], p[1]];
    let yz = |p: &[f64; 3]| [p[1], p[2]];
    let zx = |p: &[f64; 3]| [p[2], p[0]];
    orient2d(&xy(a), &xy(b), &xy(c)) == Sign::Zero
        && orient2d(&yz(a), &yz(b), &yz(c)) == Sign::Zero
        && orient2d(&zx(a), &zx(b), &zx(c)) == Sign::Zero
}

/// Lexicographic order of coordinates: the total order that ranks points for
/// the symbolic perturbation.
#[inline]
pub fn lexicographic<const D: usize>(a: &[f64; D], b: &[f64; D]) -> Ordering {
    for k in 0..D {
        match a[k]
            .partial_cmp(&b[k])
            .expect("coordinates are checked finite")
        {
            Ordering::Equal => continue,
            other => return other,
        }
    }
    Ordering::Equal
}

/// `a` before `b` in the [`lexicographic`] order, for finite coordinates;
/// with few branches, for the hot loops that order cells' vertices and
/// facets.
#[inline]
pub fn lexicographic_less(a: &[f64; 3], b: &[f64; 3]) -> bool {
    a[0] < b[0] || (a[0] == b[0] && (a[1] < b[1] || (a[1] == b[1] && a[2] < b[2])))
}

#[cfg(test)]
mod tests {
    use super::*;

    const O: [f64; 3] = [0.0, 0.0, 0.0];
    const X: [f64; 3] = [1.0, 0.0, 0.0];
    const Y: [f64; 3] = [0.0, 1.0, 0.0];
    const Z: [f64; 3] = [0.0, 0.0, 1.0];

    #[test]
    fn unit_tetrahedron_is_positive() {
        assert_eq!(orient3d(&O, &X, &Y, &Z), Sign::Positive);
        assert_eq!(orient3d(&O, &Y, &X, &Z), Sign::Negative);
        assert_eq!(orient3d(&O, &X, &Y, &[0.3, 0.7, 0.0]), Sign::Zero);
        assert!(orient3d_value(&O, &X, &Y, &Z) > 0.0);
        assert_eq!(orient3d_value(&O, &X, &Y, &Z), 1.0);
    }

    #[test]
    fn insphere_positive_inside_for_positive_tetrahedron() {
        let inside = [0.25, 0.25, 0.25];
        let outside = [2.0, 2.0, 2.0];
        // (1, 1, 1) lies on the circumsphere of the unit tetrahedron (the cube's).
        let on = [1.0, 1.0, 1.0];
        assert_eq!(insphere(&O, &X, &Y, &Z, &inside), Sign::Positive);
        assert_eq!(insphere(&O, &X, &Y, &Z, &outside), Sign::Negative);
        assert_eq!(insphere(&O, &X, &Y, &Z, &on), Sign::Zero);
        // A negative tetrahedron flips the sign.
        assert_eq!(insphere(&O, &Y, &X, &Z, &inside), Sign::Negative);
    }

    /// The filter never decides against the adaptive test: random points,
    /// points exactly on a lattice's spheres, and points one ulp off them.
    #[test]
    fn filtered_insphere_agrees_with_adaptive() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let adaptive = |q: &[[f64; 3]; 5]| {
            Sign::of(robust::insphere(
                c3(&q[0]),
                c3(&q[1]),
                c3(&q[2]),
                c3(&q[3]),
                c3(&q[4]),
            ))
            .flip()
        };
        let mut signs = [0usize; 3];
        for round in 0..30_000 {
            let mut q: [[f64; 3]; 5] = std::array::from_fn(|_| {
                if round % 3 == 0 {
                    [0, 1, 2].map(|_| rng.random::<f64>() * 1e3 - 500.0)
                } else {
                    // Cube corners, scaled and shifted: cospherical fives.
                    [0, 1, 2].map(|_| f64::from(rng.random_range(0..2u8)) * 0.1 + 7.0)
                }
            });
            if round % 3 == 2 {
                let k = rng.random_range(0..3);
                q[4][k] = if rng.random() {
                    q[4][k].next_up()
                } else {
                    q[4][k].next_down()
                };
            }
            let got = insphere(&q[0], &q[1], &q[2], &q[3], &q[4]);
            assert_eq!(got, adaptive(&q), "{q:?}");
            signs[got as usize] += 1;
        }
        // Every sign is met, the exact zero included.
        assert!(signs.iter().all(|&k| k > 100), "{signs:?}");
    }

    #[test]
    fn naive_agrees_where_well_conditioned() {
        let t = [O, X, Y, Z];
        let probes = [
            [0.25, 0.25, 0.25],
            [2.0, 2.0, 2.0],
            [0.9, 0.9, -0.3],
            [-1.0, 0.2, 0.3],
        ];
        for e in &probes {
            assert_eq!(
                insphere_with(Arithmetic::Naive, &t[0], &t[1], &t[2], &t[3], e),
                insphere(&t[0], &t[1], &t[2], &t[3], e)
            );
            assert_eq!(
                orient3d_with(Arithmetic::Naive, &t[0], &t[1], &t[2], e),
                orient3d(&t[0], &t[1], &t[2], e)
            );
        }
    }

    #[test]
    fn planar_predicates() {
        let (a, b, c) = ([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        assert_eq!(orient2d(&a, &b, &c), Sign::Positive);
        assert_eq!(orient2d(&a, &c, &b), Sign::Negative);
        assert_eq!(orient2d(&a, &b, &[2.0, 0.0]), Sign::Zero);
        assert_eq!(incircle(&a, &b, &c, &[0.5, 0.5]), Sign::Positive);
        assert_eq!(incircle(&a, &b, &c, &[1.0, 1.0]), Sign::Zero);
        assert_eq!(incircle(&a, &b, &c, &[3.0, 3.0]), Sign::Negative);
    }

    #[test]
    fn collinearity_is_exact() {
        assert!(collinear3d(&O, &[1.0, 1.0, 1.0], &[3.0, 3.0, 3.0]));
        assert!(!collinear3d(
            &O,
            &[1.0, 1.0, 1.0],
            &[3.0, 3.0, 3.0 + 1e-15 * 4.0]
        ));
        assert!(collinear3d(&X, &X, &Y));
    }

    #[test]
    fn coordinate_range() {
        assert!(check_coordinate(0.0).is_ok());
        assert!(check_coordinate(1.5).is_ok());
        assert_eq!(
            check_coordinate(f64::NAN),
            Err(CoordinateProblem::NotFinite)
        );
        assert_eq!(
            check_coordinate(f64::INFINITY),
            Err(CoordinateProblem::NotFinite)
        );
        assert_eq!(check_coordinate(1e-50), Err(CoordinateProblem::TooSmall));
        assert_eq!(check_coordinate(1e70), Err(CoordinateProblem::TooLarge));
    }
}
