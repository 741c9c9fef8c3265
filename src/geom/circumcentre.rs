//! Circumcentres of tetrahedra and triangles, and orthocentres of weighted
//! tetrahedra (Laguerre cells' vertices), accurate even for nearly flat
//! cells.
//!
//! The centre is a + N / (2 det) with N a sum of products of edge vectors.
//! For a nearly flat cell N and det are tiny against their terms, and plain
//! f64 loses everything to cancellation, yet such slivers occur in the exact
//! Delaunay triangulation of rounded lattice-like input. The flatness F =
//! terms / (|det| x longest edge), with det from the adaptive-exact
//! orientation, bounds the relative error: about 1e-16 F in f64 and 1e-32 F in
//! double-double. Each tier is used while its error stays below 1e-13 of the
//! cell's size, and beyond that the centre is computed in exact rational
//! arithmetic and rounded once.

use super::double_double::Dd;
use super::integer::{cross_int, dot_int, lowest_exponent, scaled_integer};
use super::predicates::{orient2d_value, orient3d_value};
use super::vector::{add, cross, dot, norm2, scale, sub, Vec3};
use crate::geom::tuning::{DOUBLE_DOUBLE_UP_TO, PLAIN_UP_TO};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::ToPrimitive;

/// Centre of the sphere through a, b, c, d (a tetrahedron of non-zero volume):
/// the [`orthocentre`] of equal weights.
pub fn circumcentre(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> Vec3 {
    orthocentre([a, b, c, d], [0.0; 4])
}

fn rational(x: f64) -> BigRational {
    BigRational::from_float(x).expect("coordinates are finite")
}

/// The exact circumcentre, as rationals.
pub fn circumcentre_rational(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> [BigRational; 3] {
    orthocentre_rational([a, b, c, d], [0.0; 4])
}

/// Exact: whether the orthocentres of the given weighted tetrahedra (the
/// circumcentres, for equal weights) all lie on one line. The first two
/// centres must differ.
///
/// Works in integers without any gcd: coordinates and weights are scaled by
/// common powers of two to integers, and each centre is kept homogeneous,
/// X / W with X = 2 det a + N and W = 2 det, so that no division happens at
/// all.
pub fn centres_collinear(cells: &[([&Vec3; 4], [f64; 4])]) -> bool {
    use num_traits::Zero;
    let lowest = lowest_exponent(
        cells
            .iter()
            .flat_map(|(q, _)| q.iter().flat_map(|p| p.iter())),
    );
    let lowest_weight = lowest_exponent(cells.iter().flat_map(|(_, w)| w.iter()));
    // Lifted heights |p - a|^2 - (w_p - w_a) in units of 2^m: squares of
    // coordinates carry 2^(2 lowest), weights 2^lowest_weight.
    let m = (2 * lowest).min(lowest_weight);
    let (square_shift, weight_shift) = ((2 * lowest - m) as usize, (lowest_weight - m) as usize);
    let integer = |x: f64| scaled_integer(x, lowest);
    let homogeneous: Vec<([BigInt; 3], BigInt)> = cells
        .iter()
        .map(|(q, weights)| {
            let [a, b, c, d] = q.map(|p| p.map(integer));
            let w = weights.map(|x| scaled_integer(x, lowest_weight));
            let diff = |p: &[BigInt; 3]| [0, 1, 2].map(|k| &p[k] - &a[k]);
            let (ba, ca, da) = (diff(&b), diff(&c), diff(&d));
            let (x, y, z) = (
                cross_int(&ca, &da),
                cross_int(&da, &ba),
                cross_int(&ba, &ca),
            );
            let twice_det = dot_int(&ba, &x) * 2;
            let lift = |u: &[BigInt; 3], k: usize| {
                (dot_int(u, u) << square_shift) - ((&w[k] - &w[0]) << weight_shift)
            };
            let (hb, hc, hd) = (lift(&ba, 1), lift(&ca, 2), lift(&da, 3));
            // The centre in units of 2^(m - lowest): a scaled up to them.
            let num = [0, 1, 2].map(|k| {
                ((&a[k] * &twice_det) << square_shift) + &x[k] * &hb + &y[k] * &hc + &z[k] * &hd
            });
            (num, twice_det)
        })
        .collect();
    let (x0, w0) = &homogeneous[0];
    // (C_k - C_0) scaled by W_k W_0, which is non-zero.
    let from_first = |(x, w): &([BigInt; 3], BigInt)| [0, 1, 2].map(|k| &x[k] * w0 - &x0[k] * w);
    let u = from_first(&homogeneous[1]);
    homogeneous[2..]
        .iter()
        .all(|h| cross_int(&u, &from_first(h)).iter().all(|x| x.is_zero()))
}

/// Orthocentre of a tetrahedron of weighted points (weights `w`): the point
/// of equal power |x - p|^2 - w_p to its four vertices, the centre of the
/// Laguerre cells' common vertex; the circumcentre when the weights are
/// equal. Plain f64, double-double or exact rationals by the flatness.
pub fn orthocentre(q: [&Vec3; 4], w: [f64; 4]) -> Vec3 {
    let [a, b, c, d] = q;
    let (ba, ca, da) = (sub(b, a), sub(c, a), sub(d, a));
    let (nb, nc, nd) = (norm2(&ba), norm2(&ca), norm2(&da));
    let (lb, lc, ld) = (nb.sqrt(), nc.sqrt(), nd.sqrt());
    let shift = [w[1] - w[0], w[2] - w[0], w[3] - w[0]];
    let (hb, hc, hd) = (nb - shift[0], nc - shift[1], nd - shift[2]);
    // A bound of the numerator's terms (for equal weights written as the
    // product it then is).
    let terms = if shift == [0.0; 3] {
        lb * lc * ld * (lb + lc + ld)
    } else {
        lc * ld * (nb + shift[0].abs())
            + ld * lb * (nc + shift[1].abs())
            + lb * lc * (nd + shift[2].abs())
    };
    let longest = lb.max(lc).max(ld);
    let plain_det = dot(&ba, &cross(&ca, &da));
    if terms <= PLAIN_UP_TO * plain_det.abs() * longest {
        let num = add(
            &add(&scale(&cross(&ca, &da), hb), &scale(&cross(&da, &ba), hc)),
            &scale(&cross(&ba, &ca), hd),
        );
        return add(a, &scale(&num, 0.5 / plain_det));
    }
    let det = orient3d_value(a, b, c, d);
    if terms <= DOUBLE_DOUBLE_UP_TO * det.abs() * longest {
        orthocentre_dd(q, w)
    } else {
        orthocentre_rational(q, w).map(|x| x.to_f64().expect("finite centre"))
    }
}

/// [`orthocentre`] in double-double; the weights' differences are exact in
/// double-double.
fn orthocentre_dd(q: [&Vec3; 4], w: [f64; 4]) -> Vec3 {
    let a = q[0];
    let diff = |p: &Vec3| [0, 1, 2].map(|k| Dd::diff(p[k], a[k]));
    let (ba, ca, da) = (diff(q[1]), diff(q[2]), diff(q[3]));
    let dotd = |u: &[Dd; 3], v: &[Dd; 3]| u[0].mul(v[0]).add(u[1].mul(v[1])).add(u[2].mul(v[2]));
    let crossd = |u: &[Dd; 3], v: &[Dd; 3]| {
        [
            u[1].mul(v[2]).sub(u[2].mul(v[1])),
            u[2].mul(v[0]).sub(u[0].mul(v[2])),
            u[0].mul(v[1]).sub(u[1].mul(v[0])),
        ]
    };
    let lift = |u: &[Dd; 3], wk: f64| dotd(u, u).sub(Dd::diff(wk, w[0]));
    let (x, y, z) = (crossd(&ca, &da), crossd(&da, &ba), crossd(&ba, &ca));
    let (hb, hc, hd) = (lift(&ba, w[1]), lift(&ca, w[2]), lift(&da, w[3]));
    let det = dotd(&ba, &x);
    let det2 = det.add(det);
    [0, 1, 2].map(|k| {
        let num = x[k].mul(hb).add(y[k].mul(hc)).add(z[k].mul(hd));
        Dd::from(a[k]).add(num.div(det2)).value()
    })
}

/// The exact orthocentre, as rationals.
pub fn orthocentre_rational(q: [&Vec3; 4], w: [f64; 4]) -> [BigRational; 3] {
    let a = q[0].map(rational);
    let diff = |p: &Vec3| {
        let p = p.map(rational);
        [0, 1, 2].map(|k| &p[k] - &a[k])
    };
    let (ba, ca, da) = (diff(q[1]), diff(q[2]), diff(q[3]));
    let dotr =
        |u: &[BigRational; 3], v: &[BigRational; 3]| &u[0] * &v[0] + &u[1] * &v[1] + &u[2] * &v[2];
    let crossr = |u: &[BigRational; 3], v: &[BigRational; 3]| {
        [
            &u[1] * &v[2] - &u[2] * &v[1],
            &u[2] * &v[0] - &u[0] * &v[2],
            &u[0] * &v[1] - &u[1] * &v[0],
        ]
    };
    let w0 = rational(w[0]);
    let lift = |u: &[BigRational; 3], wk: f64| dotr(u, u) - (rational(wk) - &w0);
    let (x, y, z) = (crossr(&ca, &da), crossr(&da, &ba), crossr(&ba, &ca));
    let (hb, hc, hd) = (lift(&ba, w[1]), lift(&ca, w[2]), lift(&da, w[3]));
    let det = dotr(&ba, &x);
    let det2 = &det + &det;
    [0, 1, 2].map(|k| {
        let num = &x[k] * &hb + &y[k] * &hc + &z[k] * &hd;
        &a[k] + num / &det2
    })
}

/// Centre of the circle through a, b, c (a triangle of non-zero area).
pub fn circumcentre2(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]) -> [f64; 2] {
    let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
    let plain_det = bx * cy - by * cx;
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    let terms = b2.sqrt() * c2.sqrt();
    if terms <= PLAIN_UP_TO * plain_det.abs() {
        let d = 2.0 * plain_det;
        return [
            a[0] + (cy * b2 - by * c2) / d,
            a[1] + (bx * c2 - cx * b2) / d,
        ];
    }
    if terms <= DOUBLE_DOUBLE_UP_TO * orient2d_value(a, b, c).abs() {
        let (bx, by) = (Dd::diff(b[0], a[0]), Dd::diff(b[1], a[1]));
        let (cx, cy) = (Dd::diff(c[0], a[0]), Dd::diff(c[1], a[1]));
        let det = bx.mul(cy).sub(by.mul(cx));
        let det2 = det.add(det);
        let (b2, c2) = (bx.mul(bx).add(by.mul(by)), cx.mul(cx).add(cy.mul(cy)));
        let ux = cy.mul(b2).sub(by.mul(c2)).div(det2);
        let uy = bx.mul(c2).sub(cx.mul(b2)).div(det2);
        return [
            Dd::from(a[0]).add(ux).value(),
            Dd::from(a[1]).add(uy).value(),
        ];
    }
    let (ax, ay) = (rational(a[0]), rational(a[1]));
    let (bx, by) = (rational(b[0]) - &ax, rational(b[1]) - &ay);
    let (cx, cy) = (rational(c[0]) - &ax, rational(c[1]) - &ay);
    let det = &bx * &cy - &by * &cx;
    let det2 = &det + &det;
    let (b2, c2) = (&bx * &bx + &by * &by, &cx * &cx + &cy * &cy);
    let ux = (&cy * &b2 - &by * &c2) / &det2;
    let uy = (&bx * &c2 - &cx * &b2) / &det2;
    [(ax + ux).to_f64().unwrap(), (ay + uy).to_f64().unwrap()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unweighted(cells: [[&Vec3; 4]; 3]) -> [([&Vec3; 4], [f64; 4]); 3] {
        cells.map(|q| (q, [0.0; 4]))
    }

    #[test]
    fn collinear_centres_are_found_exactly() {
        let o = [0.0; 3];
        let corner = |s: [f64; 3]| [[s[0], 0.0, 0.0], [0.0, s[1], 0.0], [0.0, 0.0, s[2]]];
        let [a1, a2, a3] = corner([1.0; 3]);
        let [b1, b2, b3] = corner([2.0; 3]);
        let [c1, c2, c3] = corner([3.0; 3]);
        let [d1, d2, d3] = corner([1.0, 2.0, 3.0]);
        // Centres (0.5, 0.5, 0.5), (1, 1, 1), (1.5, 1.5, 1.5): one line.
        let line = unweighted([
            [&o, &a1, &a2, &a3],
            [&o, &b1, &b2, &b3],
            [&o, &c1, &c2, &c3],
        ]);
        assert!(centres_collinear(&line));
        // (0.5, 1, 1.5) is off it.
        let off = unweighted([
            [&o, &a1, &a2, &a3],
            [&o, &b1, &b2, &b3],
            [&o, &d1, &d2, &d3],
        ]);
        assert!(!centres_collinear(&off));
        // Tiny and huge coordinates together stay exact.
        let t = [1e-30, 0.0, 0.0];
        let tiny = unweighted([[&o, &t, &a2, &a3], [&o, &b1, &b2, &b3], [&o, &c1, &c2, &c3]]);
        assert!(!centres_collinear(&tiny));
    }

    fn spread(c: &Vec3, q: &[Vec3]) -> f64 {
        let r: Vec<f64> = q.iter().map(|p| norm2(&sub(c, p)).sqrt()).collect();
        r.iter().fold(0.0f64, |m, x| m.max((x - r[0]).abs())) / r[0]
    }

    #[test]
    fn regular_cell() {
        let c = circumcentre(
            &[0.0; 3],
            &[1.0, 0.0, 0.0],
            &[0.0, 1.0, 0.0],
            &[0.0, 0.0, 1.0],
        );
        assert_eq!(c, [0.5, 0.5, 0.5]);
    }

    /// Slivers from grid points scaled by a non-dyadic factor (and shifted by
    /// a box side, as ghost images are): coplanar before rounding, so their
    /// volume is rounding noise. The first needs double-double, the second
    /// (det 1.8e-33) exact arithmetic; plain f64 is off by a large fraction of
    /// the radius on both.
    #[test]
    fn slivers_of_rounded_grids() {
        let s = 3.899653203169012;
        let first = [
            [-0.125, 0.5, -0.25],
            [0.0, 0.5, 0.0],
            [-0.375, 1.375, -0.125],
            [-0.25, 1.375, 0.125],
        ]
        .map(|p: [f64; 3]| p.map(|x| x * s));
        let second = [
            [0.7478604433612618, 0.0, 0.8974325320335141],
            [0.8974325320335141, -0.14957208867225225, 0.5982883546890094],
            [0.7478604433612618, -0.14957208867225225, 0.7478604433612618],
            [1.0470046207057666, 0.14957208867225236, 0.7478604433612618],
        ];
        for q in [first, second] {
            assert!(orient3d_value(&q[0], &q[1], &q[2], &q[3]) != 0.0);
            let c = circumcentre(&q[0], &q[1], &q[2], &q[3]);
            assert!(spread(&c, &q) < 1e-12, "{}", spread(&c, &q));
        }
        let det = orient3d_value(&second[0], &second[1], &second[2], &second[3]).abs();
        assert!(det < 1e-30, "{det}");
    }

    /// The orthocentre has equal power to the four weighted vertices, in
    /// plain arithmetic and exactly; equal weights give the circumcentre.
    #[test]
    fn orthocentres_have_equal_power() {
        let q = [
            [0.1, 0.0, 0.2],
            [1.0, 0.1, 0.0],
            [0.0, 1.2, 0.1],
            [0.2, 0.1, 0.9],
        ];
        let t = [&q[0], &q[1], &q[2], &q[3]];
        let w = [0.05, 0.2, 0.0, 0.3];
        let c = orthocentre(t, w);
        let power: Vec<f64> = (0..4).map(|k| norm2(&sub(&c, &q[k])) - w[k]).collect();
        assert!(
            power.iter().all(|p| (p - power[0]).abs() < 1e-14),
            "{power:?}"
        );
        let exact = orthocentre_rational(t, w).map(|x| x.to_f64().unwrap());
        assert!((0..3).all(|k| (exact[k] - c[k]).abs() < 1e-14));
        assert!((0..3).all(|k| (exact[k] - orthocentre_dd(t, w)[k]).abs() <= 1e-16));
        assert_eq!(
            orthocentre(t, [0.4; 4]),
            circumcentre(t[0], t[1], t[2], t[3])
        );
        // Weights that move the orthocentre along the line of the first
        // two centres: the centre of the tetrahedron (0, 2e1, 2e2, 2e3)
        // with weight w at the origin is (1 + w/4, 1 + w/4, 1 + w/4).
        let o = [0.0; 3];
        let e = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
        let cell = [&o, &e[0], &e[1], &e[2]];
        assert_eq!(orthocentre(cell, [2.0, 0.0, 0.0, 0.0]), [1.5; 3]);
        let line = [
            (cell, [0.0; 4]),
            (cell, [2.0, 0.0, 0.0, 0.0]),
            (cell, [1.0, 0.0, 0.0, 0.0]),
        ];
        assert!(centres_collinear(&line));
        let off = [
            (cell, [0.0; 4]),
            (cell, [2.0, 0.0, 0.0, 0.0]),
            (cell, [0.0, 1.0, 0.0, 0.0]),
        ];
        assert!(!centres_collinear(&off));
    }

    #[test]
    fn circle_centres() {
        assert_eq!(
            circumcentre2(&[0.0, 0.0], &[2.0, 0.0], &[0.0, 2.0]),
            [1.0, 1.0]
        );
        let c = circumcentre2(&[0.0, 0.0], &[1.0, 1e-9], &[2.0, 0.0]);
        let r = |p: [f64; 2]| ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt();
        assert!((r([0.0, 0.0]) - r([2.0, 0.0])).abs() < 1e-9 * r([0.0, 0.0]));
        assert!((r([0.0, 0.0]) - r([1.0, 1e-9])).abs() < 1e-9 * r([0.0, 0.0]));
    }
}
