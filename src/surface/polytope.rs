//! The free surface of a sphere: where on its contact sphere another sphere
//! can touch it without overlapping any neighbour, exact saturation, and
//! uniform sampling (the parking and caging rules).
//!
//! With the sphere S at the origin and a neighbour at a (any sphere within 2
//! of S), a touching sphere at unit direction x overlaps it iff |x - a| < 1,
//! i.e. x . a > |a|^2 / 2. So the free surface is the unit sphere cut by the
//! polytope P = { x : x . a_k <= |a_k|^2 / 2 } (no square roots). It has no
//! area exactly when every vertex of P lies in the closed unit ball: then at
//! most isolated points are left, where a vertex touches the sphere (the hole
//! of a removed fcc neighbour), and no random sphere can land there. That is
//! what saturated means here.
//! Six far planes |x_i| <= 10 keep P bounded without ever blocking.
//!
//! P's faces are the hull vertices of the polar points a_k / (|a_k|^2 / 2),
//! its vertices the hull facets. The hull's orientation signs are exact for
//! the true polar points (a 4x4 determinant, filtered in f64, in integers
//! when close), and so is the test of each vertex against the unit sphere:
//! saturation is decided exactly on the stored coordinates.

use crate::geom::integer::{cross_int, det3_int, dot_int, lowest_exponent, scaled_integer};
use crate::geom::predicates::Sign;
use crate::geom::vector::{add, cross, dot, norm2, scale, sub, Vec3};
use crate::surface::hull::hull;
use crate::surface::tuning::{FAR, SURFACE_DRAWS};
use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use rand::RngExt;

/// A neighbour's plane x . a <= |a|^2 / 2, in f64 and exactly (scaled by a
/// common power of two to integers).
struct Plane {
    a: [f64; 3],
    w: f64,
    exact: [BigInt; 3],
}

/// The free surface of one sphere.
pub struct FreePolytope {
    planes: Vec<Plane>,
    /// Scale: exact = 2^shift x true.
    shift: i32,
    /// Hull facets of the polar points = vertices of P, as plane triples.
    vertices: Vec<[usize; 3]>,
    /// f64 position of each vertex of P.
    points: Vec<[f64; 3]>,
}

impl FreePolytope {
    /// The free surface of the sphere at `centre` among `others` (only those
    /// closer than 2 matter).
    pub fn new(centre: &[f64; 3], others: &[[f64; 3]]) -> FreePolytope {
        let near: Vec<&[f64; 3]> = others
            .iter()
            .filter(|o| {
                let d2: f64 = (0..3).map(|k| (o[k] - centre[k]).powi(2)).sum();
                d2 < 4.0 * (1.0 + 1e-12) && d2 > 0.0
            })
            .collect();
        // Scaled so that 2^shift x every coordinate is an integer.
        let lowest = lowest_exponent(near.iter().flat_map(|o| o.iter()).chain(centre)).min(0);
        let shift = -(lowest as i32);
        let integer = |x: f64| scaled_integer(x, lowest);
        let c = centre.map(integer);
        let mut planes: Vec<Plane> = near
            .iter()
            .map(|o| {
                let a = [0, 1, 2].map(|k| o[k] - centre[k]);
                let exact = [0, 1, 2].map(|k| integer(o[k]) - &c[k]);
                Plane {
                    a,
                    w: 0.5 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]),
                    exact,
                }
            })
            .collect();
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut a = [0.0; 3];
                a[axis] = 2.0 * FAR * sign;
                planes.push(Plane {
                    a,
                    w: 2.0 * FAR * FAR,
                    exact: a.map(|x| integer_scaled(x, shift)),
                });
            }
        }
        let vertices = hull(planes.len(), |i, j, k, l| {
            polar_orient(&planes[i], &planes[j], &planes[k], &planes[l])
        })
        .expect("the far planes make P bounded");
        let points = vertices
            .iter()
            .map(|f| solve(&planes[f[0]], &planes[f[1]], &planes[f[2]]))
            .collect();
        FreePolytope {
            planes,
            shift,
            vertices,
            points,
        }
    }

    /// Neighbours within reach (not counting the far planes).
    pub fn neighbours(&self) -> usize {
        self.planes.len() - 6
    }

    /// Exact: the free surface has no area (no random sphere can be added).
    pub fn saturated(&self) -> bool {
        (0..self.vertices.len()).all(|v| self.in_ball(v))
    }

    /// Exact: vertex `v` of P lies in the closed unit ball.
    fn in_ball(&self, v: usize) -> bool {
        let f = self.vertices[v];
        let p = &self.points[v];
        let r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        let (a, b, c) = (&self.planes[f[0]], &self.planes[f[1]], &self.planes[f[2]]);
        let det = det3(&a.a, &b.a, &c.a);
        let lengths = norm(&a.a) * norm(&b.a) * norm(&c.a);
        // Well conditioned and clearly off the sphere: f64 is right (its
        // relative error is below 1e-9 there).
        if lengths < 1e6 * det.abs() && (r2 - 1.0).abs() > 1e-6 * (1.0 + r2) {
            return r2 < 1.0;
        }
        // V = adj(M) r / (2 det) with r_k = |A_k|^2 in the scaled integers;
        // |V|^2 <= 4^shift  <=>  |adj(M) r|^2 <= 4^(shift + 1) det^2.
        let rows = [&a.exact, &b.exact, &c.exact];
        let r = rows.map(|x| dot_int(x, x));
        let det = det3_int(rows[0], rows[1], rows[2]);
        let u = cross_int(rows[1], rows[2]);
        let v2 = cross_int(rows[2], rows[0]);
        let w = cross_int(rows[0], rows[1]);
        let num = [0, 1, 2].map(|k| &u[k] * &r[0] + &v2[k] * &r[1] + &w[k] * &r[2]);
        dot_int(&num, &num) <= (det.clone() * det) << (2 * (self.shift + 1)) as usize
    }

    /// A uniformly random free direction (a unit vector), or `None` when the
    /// surface is saturated, or the free part is too small to hit in
    /// [`SURFACE_DRAWS`] draws.
    ///
    /// In the cone over face k of P only plane k can block, and there the
    /// free directions project radially onto the part of the face outside
    /// the unit ball. Each face is clipped to the convex polygon that holds
    /// that part (its vertices outside the ball and the points where its
    /// edges cross the sphere), so tiny free regions are sampled as well as
    /// large ones. A clipped polygon is fanned into planar triangles; a
    /// point y of a triangle is drawn uniformly and kept with probability
    /// (r / |y|)^3, r the triangle's distance from the origin, because the
    /// sphere's area element is h / |y|^3 times the plane's (h the plane's
    /// distance); triangles are picked by area x h / r^3. The direction is
    /// y / |y|, accepted when no neighbour overlaps it.
    pub fn sample<R: RngExt>(&self, rng: &mut R) -> Option<[f64; 3]> {
        if self.saturated() {
            return None;
        }
        self.sample_unsaturated(rng)
    }

    /// [`Self::sample`] for a caller that has found the surface not
    /// saturated already (saturation is the costly part).
    pub fn sample_unsaturated<R: RngExt>(&self, rng: &mut R) -> Option<[f64; 3]> {
        let real = &self.planes[..self.neighbours()];
        let mut triangles: Vec<([[f64; 3]; 3], f64, f64)> = Vec::new();
        for (k, ring) in self.faces() {
            let plane = &self.planes[k];
            let h = plane.w / norm(&plane.a);
            let corners: Vec<Vec3> = ring.iter().map(|&v| self.points[v]).collect();
            let clipped = outside_unit_ball(&corners);
            for t in 1..clipped.len().saturating_sub(1) {
                let tri = [clipped[0], clipped[t], clipped[t + 1]];
                let area = 0.5 * norm(&cross(&sub(&tri[1], &tri[0]), &sub(&tri[2], &tri[0])));
                let r = distance_to_triangle(&tri, &scale(&plane.a, h / norm(&plane.a)));
                if area > 0.0 && r > 0.0 {
                    triangles.push((tri, r, area * h / (r * r * r)));
                }
            }
        }
        let total: f64 = triangles.iter().map(|t| t.2).sum();
        if triangles.is_empty() || !(total > 0.0) {
            return None;
        }
        for _ in 0..SURFACE_DRAWS {
            let mut pick = rng.random::<f64>() * total;
            let mut chosen = triangles.len() - 1;
            for (i, t) in triangles.iter().enumerate() {
                if pick < t.2 {
                    chosen = i;
                    break;
                }
                pick -= t.2;
            }
            let ([a, b, c], r, _) = &triangles[chosen];
            let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let y = add(a, &add(&scale(&sub(b, a), u), &scale(&sub(c, a), v)));
            let length = norm(&y);
            if rng.random::<f64>() * length.powi(3) > r.powi(3) {
                continue;
            }
            let x = scale(&y, 1.0 / length);
            if real.iter().all(|p| dot(&x, &p.a) <= p.w) {
                return Some(x);
            }
        }
        None
    }

    /// Each face of P (plane index) with its vertices in cyclic order.
    fn faces(&self) -> Vec<(usize, Vec<usize>)> {
        let mut out = Vec::new();
        for k in 0..self.planes.len() {
            // Facets around hull vertex k: edge (k -> next) in each.
            let around: Vec<(usize, usize, usize)> = self
                .vertices
                .iter()
                .enumerate()
                .filter_map(|(v, f)| {
                    let at = f.iter().position(|&x| x == k)?;
                    Some((v, f[(at + 1) % 3], f[(at + 2) % 3]))
                })
                .collect();
            if around.is_empty() {
                continue;
            }
            let mut ring = vec![around[0].0];
            let mut next = around[0].2;
            while ring.len() < around.len() {
                match around.iter().find(|e| e.1 == next) {
                    Some(e) => {
                        ring.push(e.0);
                        next = e.2;
                    }
                    None => break,
                }
            }
            out.push((k, ring));
        }
        out
    }
}

fn integer_scaled(x: f64, shift: i32) -> BigInt {
    // x is a small integer here (the far planes).
    BigInt::from(x as i64) << shift as usize
}

/// The orientation of the polar points a / w of four planes, with the sign
/// convention of `orient3d` (positive for the unit tetrahedron): minus the
/// sign of det [[a_k, w_k]], exact.
fn polar_orient(p: &Plane, q: &Plane, r: &Plane, s: &Plane) -> Sign {
    let rows = [p, q, r, s];
    // Expansion along the w column, and the same sum of absolute values,
    // which bounds its rounding error (entries are rounded by about 4 ulp).
    let mut det = 0.0;
    let mut bound = 0.0;
    for k in 0..4 {
        let others: Vec<&Plane> = (0..4).filter(|&j| j != k).map(|j| rows[j]).collect();
        let minor = det3(&others[0].a, &others[1].a, &others[2].a);
        let minor_abs = det3_abs(&others[0].a, &others[1].a, &others[2].a);
        let sign = if (k + 3) % 2 == 0 { 1.0 } else { -1.0 };
        det += sign * rows[k].w * minor;
        bound += rows[k].w * minor_abs;
    }
    if det.abs() > 1e-12 * bound {
        return if det > 0.0 {
            Sign::Negative
        } else {
            Sign::Positive
        };
    }
    let mut exact = BigInt::zero();
    for k in 0..4 {
        let others: Vec<&Plane> = (0..4).filter(|&j| j != k).map(|j| rows[j]).collect();
        let minor = det3_int(&others[0].exact, &others[1].exact, &others[2].exact);
        let w = dot_int(&rows[k].exact, &rows[k].exact);
        if (k + 3) % 2 == 0 {
            exact += w * minor;
        } else {
            exact -= w * minor;
        }
    }
    if exact.is_zero() {
        Sign::Zero
    } else if exact.is_positive() {
        Sign::Negative
    } else {
        Sign::Positive
    }
}

/// The vertex where three planes meet (f64, Cramer's rule).
fn solve(p: &Plane, q: &Plane, r: &Plane) -> [f64; 3] {
    let det = det3(&p.a, &q.a, &r.a);
    let (u, v, w) = (cross(&q.a, &r.a), cross(&r.a, &p.a), cross(&p.a, &q.a));
    [0, 1, 2].map(|k| (u[k] * p.w + v[k] * q.w + w[k] * r.w) / det)
}

/// The convex polygon that holds the part of the convex polygon `ring`
/// (in a plane) outside the open unit ball: the corners outside the ball
/// and, in order, the points where the edges cross the sphere. What it adds
/// is cut off by chords of the disk, so lies inside the ball.
fn outside_unit_ball(ring: &[Vec3]) -> Vec<Vec3> {
    let mut out = Vec::new();
    for i in 0..ring.len() {
        let (p, q) = (&ring[i], &ring[(i + 1) % ring.len()]);
        if norm2(p) >= 1.0 {
            out.push(*p);
        }
        // |p + t (q - p)|^2 = 1 for t in (0, 1).
        let d = sub(q, p);
        let (a, b, c) = (norm2(&d), 2.0 * dot(p, &d), norm2(p) - 1.0);
        let disc = b * b - 4.0 * a * c;
        if a > 0.0 && disc > 0.0 {
            let root = disc.sqrt();
            for t in [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)] {
                if t > 0.0 && t < 1.0 {
                    out.push(add(p, &scale(&d, t)));
                }
            }
        }
    }
    out
}

/// Distance from the origin to the triangle `t`, whose plane has `foot` as
/// the point nearest the origin.
fn distance_to_triangle(t: &[Vec3; 3], foot: &Vec3) -> f64 {
    let normal = cross(&sub(&t[1], &t[0]), &sub(&t[2], &t[0]));
    let inside = (0..3).all(|i| {
        let (p, q) = (&t[i], &t[(i + 1) % 3]);
        dot(&cross(&sub(q, p), &sub(foot, p)), &normal) >= 0.0
    });
    if inside {
        return norm(foot);
    }
    (0..3)
        .map(|i| {
            let (p, q) = (&t[i], &t[(i + 1) % 3]);
            let d = sub(q, p);
            let s = (-dot(p, &d) / norm2(&d)).clamp(0.0, 1.0);
            norm(&add(p, &scale(&d, s)))
        })
        .fold(f64::INFINITY, f64::min)
}

fn norm(a: &Vec3) -> f64 {
    norm2(a).sqrt()
}
fn det3(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> f64 {
    dot(a, &cross(b, c))
}
fn det3_abs(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> f64 {
    let ab = a.map(f64::abs);
    let bb = b.map(f64::abs);
    let cb = c.map(f64::abs);
    ab[0] * (bb[1] * cb[2] + bb[2] * cb[1])
        + ab[1] * (bb[2] * cb[0] + bb[0] * cb[2])
        + ab[2] * (bb[0] * cb[1] + bb[1] * cb[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn unit_random(rng: &mut ChaCha8Rng) -> [f64; 3] {
        loop {
            let v = [0, 1, 2].map(|_| 2.0 * rng.random::<f64>() - 1.0);
            let r = norm(&v);
            if r > 1e-3 && r <= 1.0 {
                return scale(&v, 1.0 / r);
            }
        }
    }

    fn free(x: &[f64; 3], others: &[[f64; 3]]) -> bool {
        others.iter().all(|o| norm(&sub(x, o)) >= 1.0)
    }

    #[test]
    fn an_alone_sphere_is_free_everywhere() {
        let s = FreePolytope::new(&[0.0; 3], &[]);
        assert!(!s.saturated());
        assert_eq!(s.neighbours(), 0);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let x = s.sample(&mut rng).unwrap();
        assert!((norm(&x) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn saturation_of_lattice_neighbourhoods() {
        let mut octahedron = Vec::new();
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let mut p = [0.0; 3];
                p[k] = sign;
                octahedron.push(p);
            }
        }
        assert!(FreePolytope::new(&[0.0; 3], &octahedron).saturated());
        // Without (1, 0, 0) a square hole opens around it: x . e <= 1/2 for
        // the four others, at most 45 degrees from (1, 0, 0).
        let s = FreePolytope::new(&[0.0; 3], &octahedron[1..]);
        assert!(!s.saturated());
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..100 {
            let x = s.sample(&mut rng).unwrap();
            assert!(free(&x, &octahedron[1..]));
            assert!(x[0] >= std::f64::consts::FRAC_1_SQRT_2 - 1e-12, "{x:?}");
        }
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let mut fcc = Vec::new();
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            for (a, b) in [(h, h), (h, -h), (-h, h), (-h, -h)] {
                let mut p = [0.0; 3];
                p[i] = a;
                p[j] = b;
                fcc.push(p);
            }
        }
        assert!(FreePolytope::new(&[0.0; 3], &fcc).saturated());
        // Shifted away from the origin the decision is the same.
        let centre = [3.25, -1.5, 0.75];
        let moved: Vec<[f64; 3]> = octahedron.iter().map(|p| add(p, &centre)).collect();
        assert!(FreePolytope::new(&centre, &moved).saturated());
        assert!(!FreePolytope::new(&centre, &moved[1..]).saturated());
    }

    /// A saturated sphere has no free point: dense probing finds none.
    #[test]
    fn saturated_spheres_have_no_free_point() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut saturated_seen = 0;
        for _ in 0..20 {
            // Park at random until saturated, by the sampler.
            let mut others: Vec<[f64; 3]> = Vec::new();
            loop {
                let s = FreePolytope::new(&[0.0; 3], &others);
                match s.sample(&mut rng) {
                    Some(x) => {
                        assert!(others.iter().all(|o| norm(&sub(&x, o)) >= 1.0 - 1e-12));
                        others.push(x);
                    }
                    None => {
                        assert!(s.saturated(), "sampling gave up on a free surface");
                        break;
                    }
                }
            }
            saturated_seen += 1;
            assert!(others.len() >= 6 && others.len() <= 12, "{}", others.len());
            for _ in 0..20_000 {
                let x = unit_random(&mut rng);
                assert!(!free(&x, &others), "free point {x:?} on a saturated sphere");
            }
        }
        assert_eq!(saturated_seen, 20);
    }

    /// A hole a ten-millionth of the sphere's area is sampled, uniformly.
    /// Four neighbours sit just past 60 degrees from +x, which leaves a
    /// tiny square hole around +x; four more at 120 degrees and one at -x
    /// cover the rest of the sphere. The reference draws uniformly from a
    /// cap around +x that holds the hole and rejects.
    #[test]
    fn tiny_holes_are_sampled_uniformly() {
        let ring = |polar: f64| {
            [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)]
                .map(|(y, z)| [polar.cos(), y * polar.sin(), z * polar.sin()])
        };
        let third = std::f64::consts::FRAC_PI_3;
        let mut others: Vec<[f64; 3]> = ring(third + 1e-3).to_vec();
        others.extend(ring(2.0 * third));
        others.push([-1.0, 0.0, 0.0]);
        let s = FreePolytope::new(&[0.0; 3], &others);
        assert!(!s.saturated());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        // Quadrants of the hole, split by the diagonals y = +-z.
        let cell = |x: &[f64; 3]| (x[1] > x[2]) as usize + 2 * (x[1] > -x[2]) as usize;
        let outer = |x: &[f64; 3]| (x[1].hypot(x[2]) > 1e-3) as usize;
        let cap = 1e-5f64; // 1 - cos of the cap's half-angle
        let n = 20_000;
        let mut ours = [0f64; 8];
        for _ in 0..n {
            let x = s.sample(&mut rng).expect("the hole is found");
            assert!(free(&x, &others) || others.iter().all(|o| norm(&sub(&x, o)) >= 1.0 - 1e-12));
            assert!(1.0 - x[0] < 0.9 * cap, "the hole is the only free region");
            ours[cell(&x) + 4 * outer(&x)] += 1.0;
        }
        let mut reference = [0f64; 8];
        let mut accepted = 0;
        while accepted < 4 * n {
            let c = 1.0 - rng.random::<f64>() * cap;
            let phi = 2.0 * std::f64::consts::PI * rng.random::<f64>();
            let s_ = (1.0 - c * c).sqrt();
            let x = [c, s_ * phi.cos(), s_ * phi.sin()];
            if free(&x, &others) {
                assert!(1.0 - x[0] < 0.9 * cap, "the cap holds the hole");
                reference[cell(&x) + 4 * outer(&x)] += 1.0;
                accepted += 1;
            }
        }
        assert!(reference[4..].iter().all(|&c| c > 0.0) && reference[..4].iter().all(|&c| c > 0.0));
        let chi2 = two_sample_chi2(&ours, &reference, n as f64, (4 * n) as f64);
        // 7 degrees of freedom; 24.3 is the 0.999 quantile.
        assert!(chi2 < 24.3, "chi2 = {chi2}: {ours:?} vs {reference:?}");
    }

    fn two_sample_chi2(ours: &[f64], reference: &[f64], a: f64, b: f64) -> f64 {
        let mut chi2 = 0.0;
        for (&x, &y) in ours.iter().zip(reference) {
            if x + y > 0.0 {
                let expected_x = (x + y) * a / (a + b);
                let expected_y = (x + y) * b / (a + b);
                chi2 +=
                    (x - expected_x).powi(2) / expected_x + (y - expected_y).powi(2) / expected_y;
            }
        }
        chi2
    }

    /// Samples are uniform over the free region: the fraction that falls in
    /// each octant matches an independent rejection sampler's (chi-square).
    #[test]
    fn samples_are_uniform_over_the_free_region() {
        let others = [
            [1.2, 0.3, 0.0],
            [-0.4, 1.1, 0.5],
            [0.1, -0.2, -1.3],
            [-1.0, -0.9, 0.2],
        ];
        let s = FreePolytope::new(&[0.0; 3], &others);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let octant = |x: &[f64; 3]| {
            (x[0] > 0.0) as usize + 2 * (x[1] > 0.0) as usize + 4 * (x[2] > 0.0) as usize
        };
        let n = 40_000;
        let mut ours = [0f64; 8];
        for _ in 0..n {
            let x = s.sample(&mut rng).unwrap();
            assert!(free(&x, &others) || others.iter().all(|o| norm(&sub(&x, o)) >= 1.0 - 1e-12));
            ours[octant(&x)] += 1.0;
        }
        let mut reference = [0f64; 8];
        let mut accepted = 0;
        while accepted < 4 * n {
            let x = unit_random(&mut rng);
            if free(&x, &others) {
                reference[octant(&x)] += 1.0;
                accepted += 1;
            }
        }
        // Two-sample chi-square with 7 degrees of freedom; 24.3 is the 0.999
        // quantile.
        let chi2 = two_sample_chi2(&ours, &reference, n as f64, (4 * n) as f64);
        assert!(chi2 < 24.3, "chi2 = {chi2}: {ours:?} vs {reference:?}");
    }
}
