//! Small helpers on `[f64; 3]`: enough for circumcentres and areas.

pub type Vec3 = [f64; 3];

#[inline]
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn scale(a: &Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub fn norm2(a: &Vec3) -> f64 {
    dot(a, a)
}

#[inline]
pub fn midpoint(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]),
        0.5 * (a[2] + b[2]),
    ]
}

/// Flatness (terms / (|det| x longest edge)) above which the circumcentre is
/// computed in double-double: plain f64 then loses more than about 1e-13 of
/// the cell's size.
const FLAT_CELL: f64 = 1e3;

/// Centre of the sphere through a, b, c, d (a non-degenerate tetrahedron),
/// computed relative to `a`; nearly flat cells are redone in double-double.
pub fn circumcentre(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> Vec3 {
    let (ba, ca, da) = (sub(b, a), sub(c, a), sub(d, a));
    let (nb, nc, nd) = (norm2(&ba), norm2(&ca), norm2(&da));
    let (x, y, z) = (cross(&ca, &da), cross(&da, &ba), cross(&ba, &ca));
    let det = dot(&ba, &x);
    let (lb, lc, ld) = (nb.sqrt(), nc.sqrt(), nd.sqrt());
    let terms = lb * lc * ld * (lb + lc + ld);
    let longest = lb.max(lc).max(ld);
    if !(terms <= FLAT_CELL * det.abs() * longest) {
        return circumcentre_dd(a, b, c, d);
    }
    let num = add(&add(&scale(&x, nb), &scale(&y, nc)), &scale(&z, nd));
    add(a, &scale(&num, 0.5 / det))
}

fn circumcentre_dd(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> Vec3 {
    use super::double_double::Dd;
    let diff = |p: &Vec3| [0, 1, 2].map(|k| Dd::diff(p[k], a[k]));
    let (ba, ca, da) = (diff(b), diff(c), diff(d));
    let dotd = |u: &[Dd; 3], v: &[Dd; 3]| u[0].mul(v[0]).add(u[1].mul(v[1])).add(u[2].mul(v[2]));
    let crossd = |u: &[Dd; 3], v: &[Dd; 3]| {
        [
            u[1].mul(v[2]).sub(u[2].mul(v[1])),
            u[2].mul(v[0]).sub(u[0].mul(v[2])),
            u[0].mul(v[1]).sub(u[1].mul(v[0])),
        ]
    };
    let (x, y, z) = (crossd(&ca, &da), crossd(&da, &ba), crossd(&ba, &ca));
    let (nb, nc, nd) = (dotd(&ba, &ba), dotd(&ca, &ca), dotd(&da, &da));
    let det2 = dotd(&ba, &x).add(dotd(&ba, &x));
    [0, 1, 2].map(|k| {
        let num = x[k].mul(nb).add(y[k].mul(nc)).add(z[k].mul(nd));
        Dd::from(a[k]).add(num.div(det2)).value()
    })
}

/// Centre of the circle through a, b, c (not collinear), relative to `a`;
/// nearly collinear triangles are redone in double-double.
pub fn circumcentre2(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]) -> [f64; 2] {
    let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
    let det = bx * cy - by * cx;
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    let (lb, lc) = (b2.sqrt(), c2.sqrt());
    if !(lb * lc <= FLAT_CELL * det.abs()) {
        use super::double_double::Dd;
        let (bx, by) = (Dd::diff(b[0], a[0]), Dd::diff(b[1], a[1]));
        let (cx, cy) = (Dd::diff(c[0], a[0]), Dd::diff(c[1], a[1]));
        let det2 = bx.mul(cy).sub(by.mul(cx));
        let det2 = det2.add(det2);
        let (b2, c2) = (bx.mul(bx).add(by.mul(by)), cx.mul(cx).add(cy.mul(cy)));
        let ux = cy.mul(b2).sub(by.mul(c2)).div(det2);
        let uy = bx.mul(c2).sub(cx.mul(b2)).div(det2);
        return [
            Dd::from(a[0]).add(ux).value(),
            Dd::from(a[1]).add(uy).value(),
        ];
    }
    let d = 2.0 * det;
    [a[0] + (cy * b2 - by * c2) / d, a[1] + (bx * c2 - cx * b2) / d]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcentre_of_unit_tetrahedron() {
        let c = circumcentre(
            &[0.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[0.0, 1.0, 0.0],
            &[0.0, 0.0, 1.0],
        );
        assert_eq!(c, [0.5, 0.5, 0.5]);
    }

    /// A sliver whose four points are coplanar before rounding: the plain
    /// formula is off by a large fraction of the cell, double-double is not.
    #[test]
    fn flat_cell_circumcentre_is_accurate() {
        let s = 3.899653203169012;
        let q = [
            [-0.125, 0.5, -0.25],
            [0.0, 0.5, 0.0],
            [-0.375, 1.375, -0.125],
            [-0.25, 1.375, 0.125],
        ]
        .map(|p: [f64; 3]| p.map(|x| x * s));
        let c = circumcentre(&q[0], &q[1], &q[2], &q[3]);
        let r: Vec<f64> = q.iter().map(|p| norm2(&sub(&c, p)).sqrt()).collect();
        for k in 1..4 {
            assert!((r[k] - r[0]).abs() < 1e-9 * r[0], "{r:?}");
        }
    }

    #[test]
    fn circle_centres() {
        assert_eq!(circumcentre2(&[0.0, 0.0], &[2.0, 0.0], &[0.0, 2.0]), [1.0, 1.0]);
        let c = circumcentre2(&[0.0, 0.0], &[1.0, 1e-9], &[2.0, 0.0]);
        let r = |p: [f64; 2]| ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt();
        assert!((r([0.0, 0.0]) - r([2.0, 0.0])).abs() < 1e-9 * r([0.0, 0.0]));
        assert!((r([0.0, 0.0]) - r([1.0, 1e-9])).abs() < 1e-9 * r([0.0, 0.0]));
    }
}
