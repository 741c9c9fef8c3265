//! Facet areas of Voronoi cells as sums of one term per tetrahedron.
//!
//! The facet dual to the Delaunay edge (i, j) is the polygon of the
//! circumcentres of the cells around the edge. Between two consecutive
//! cells its side lies on the Voronoi edge dual to their shared face, a
//! line through that face's circumcentre. So the polygon, fanned from the
//! edge midpoint m, splits into one piece per cell: the positively oriented
//! cell (i, j, a, b) with circumcentre c adds the triangles (m, f_a, c) and
//! (m, c, f_b), f_a and f_b the circumcentres of its faces (i, j, a) and
//! (i, j, b), and twice their vector area is (f_a - f_b) x (c - m). Each
//! cell gives its six edges their terms with no walk around an edge and in
//! any order; the terms are signed, so a cell whose centre lies outside it
//! comes out right. With weights the same holds for orthocentres (the
//! power diagram's vertices and edges).
//!
//! The terms are summed exactly. Each is the dot product of that vector
//! with d = p_j - p_i (twice the area times |d|, the facet being normal to
//! d), computed from the cell's vertices in the canonical order and from
//! the edge in its canonical direction, so its bits depend on the points
//! alone; then rounded to a grid of 2^-[`FRACTION_BITS`] |d|^3 and added as
//! integers. Integer sums do not depend on their order: a facet's area is
//! the same to the last bit whichever order its cells come in, on any
//! number of threads and in any triangulation that holds its ring. The
//! grid is some 2^-4 of the terms' own rounding (about 2^-52 |d|^3 for a
//! cell of the size of its edges), so it adds nothing one could see.

use crate::geom::circumcentre::face_orthocentre;
use crate::geom::vector::{cross, dot, midpoint, norm2, sub, Vec3};

/// Bits of the fixed-point grid below |d|^3.
pub(crate) const FRACTION_BITS: i32 = 56;

/// Terms beyond 2^30 |d|^3 come from a centre some 2^15 edge lengths away
/// (a flat cell at the hull, or a very short edge): the face centres then
/// round too coarsely for this sum, and the facet is fanned from its ring
/// instead ([`Sum::Wide`]). On the grid such a term is below 2^86, so the
/// sum of the at most 2^30 cells of a mesh stays below 2^116 and never
/// overflows an i128.
const TERM_LIMIT: f64 = (1u128 << (30 + FRACTION_BITS)) as f64;

/// The six edges of a cell by the positions (a, b) of their vertices in
/// the canonical order, the other two positions (x, y), and whether (a, b,
/// x, y) is an even permutation of (0, 1, 2, 3).
const EDGES: [(usize, usize, usize, usize, bool); 6] = [
    (0, 1, 2, 3, true),
    (0, 2, 1, 3, false),
    (0, 3, 1, 2, true),
    (1, 2, 0, 3, true),
    (1, 3, 0, 2, false),
    (2, 3, 0, 1, true),
];

/// The index in [`EDGES`] of the edge between positions a < b.
pub(crate) fn edge_index(a: usize, b: usize) -> usize {
    match (a, b) {
        (0, 1) => 0,
        (0, 2) => 1,
        (0, 3) => 2,
        (1, 2) => 3,
        (1, 3) => 4,
        _ => 5,
    }
}

/// The positions (a, b) of the edge `e` of [`EDGES`].
pub(crate) fn edge_ends(e: usize) -> (usize, usize) {
    (EDGES[e].0, EDGES[e].1)
}

/// What a facet's terms add up to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Sum {
    /// The exact sum of the terms on the grid.
    Exact(i128),
    /// A term beyond [`TERM_LIMIT`] (or an edge too short or long for the
    /// grid's exponent): the facet is fanned from its ring of centres.
    Wide,
    /// A cell around the edge is infinite: the facet is unbounded.
    Open,
}

impl Sum {
    /// Adds a term ([`None`]: too wide for the grid).
    #[inline]
    pub(crate) fn add(&mut self, term: Option<i128>) {
        *self = match (*self, term) {
            (Sum::Exact(s), Some(t)) => Sum::Exact(s.wrapping_add(t)),
            (Sum::Open, _) => Sum::Open,
            _ => Sum::Wide,
        }
    }
}

/// A finite cell's vertices in the canonical order, their points, its
/// circumcentre (orthocentre) and its faces' centres.
pub(crate) struct TetTerms {
    pub(crate) vertices: [u32; 4],
    points: [Vec3; 4],
    centre: Vec3,
    /// `faces[k]`: the centre of the face opposite `vertices[k]`.
    faces: [Vec3; 4],
    /// Whether `vertices` in this order are positively oriented.
    positive: bool,
}

impl TetTerms {
    /// The terms of the cell with `vertices` in the canonical order,
    /// `positive` when they are so oriented, of the given points, weights
    /// (all zero without) and centre.
    pub(crate) fn new(
        vertices: [u32; 4],
        positive: bool,
        points: [Vec3; 4],
        weights: [f64; 4],
        centre: Vec3,
    ) -> TetTerms {
        let face = |k: usize| {
            let [a, b, c] = [0, 1, 2].map(|m| if m < k { m } else { m + 1 });
            face_orthocentre(
                [&points[a], &points[b], &points[c]],
                [weights[a], weights[b], weights[c]],
            )
        };
        TetTerms {
            vertices,
            points,
            centre,
            faces: [face(0), face(1), face(2), face(3)],
            positive,
        }
    }

    pub(crate) fn centre(&self) -> &Vec3 {
        &self.centre
    }

    /// The term of edge `e` ([`EDGES`]) on its grid, or `None` when it is
    /// beyond the grid's reach.
    #[inline]
    pub(crate) fn term(&self, e: usize) -> Option<i128> {
        let (a, b, x, y, even) = EDGES[e];
        let (pa, pb) = (&self.points[a], &self.points[b]);
        let d = sub(pb, pa);
        let m = midpoint(pa, pb);
        // Face (i, j, x) is the one opposite y. The product is odd in its
        // first factor to the bit, so the other orientation negates it
        // exactly.
        let q = dot(
            &cross(&sub(&self.faces[y], &self.faces[x]), &sub(&self.centre, &m)),
            &d,
        );
        let q = if even == self.positive { q } else { -q };
        to_grid(q, unit_exponent(norm2(&d))?)
    }
}

/// The exponent e of the grid 2^e ~ 2^-[`FRACTION_BITS`] |d|^3 of an edge
/// with |d|^2 = `length2`; `None` when |d| is so short or long that 2^e or
/// 2^-e is not a normal number.
#[inline]
pub(crate) fn unit_exponent(length2: f64) -> Option<i32> {
    let biased = ((length2.to_bits() >> 52) & 0x7ff) as i32;
    let e = (3 * (biased - 1023)).div_euclid(2) - FRACTION_BITS;
    (biased != 0 && e.abs() <= 1022).then_some(e)
}

/// 2^e, for |e| <= 1022.
#[inline]
fn power_of_two(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// `q` in units of 2^e, truncated towards zero (so odd, like `q` itself);
/// `None` beyond [`TERM_LIMIT`] or for a NaN.
#[inline]
fn to_grid(q: f64, e: i32) -> Option<i128> {
    let x = q * power_of_two(-e);
    if !(x.abs() < TERM_LIMIT) {
        return None;
    }
    // Two exact steps of at most 62 bits: the high part, then what is left
    // (the low bits of x, exact in f64).
    let high = (x * power_of_two(-62)) as i64;
    let low = x - high as f64 * power_of_two(62);
    Some(((high as i128) << 62) + (low as i64) as i128)
}

/// The area of the facet of edge length `height` whose terms sum to `sum`
/// on the grid 2^e.
pub(crate) fn area_of(sum: i128, e: i32, height: f64) -> f64 {
    0.5 * (sum as f64).abs() * power_of_two(e) / height
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_truncates_exactly() {
        let e = -10;
        for q in [0.0, 1.0, -1.0, 0.75, 1e-3, -123.456, 3.0e20, -7.0e22] {
            let x = q * 1024.0;
            assert_eq!(to_grid(q, e), Some(x.trunc() as i128), "{q}");
        }
        assert_eq!(to_grid(f64::NAN, 0), None);
        assert_eq!(to_grid(TERM_LIMIT, 0), None);
        // Odd to the bit.
        let q = 0.123_456_789_012_345_67 * 2f64.powi(70);
        assert_eq!(to_grid(-q, 0), to_grid(q, 0).map(|x| -x));
    }

    #[test]
    fn the_unit_follows_the_cube_of_the_length() {
        // |d| = 1: the grid is 2^-56.
        assert_eq!(unit_exponent(1.0), Some(-FRACTION_BITS));
        // |d| = 4 (|d|^2 = 16, |d|^3 = 64 = 2^6).
        assert_eq!(unit_exponent(16.0), Some(6 - FRACTION_BITS));
        // |d|^2 = 2: |d|^3 = 2^1.5, floored to 2^1.
        assert_eq!(unit_exponent(2.0), Some(1 - FRACTION_BITS));
        assert_eq!(unit_exponent(0.0), None);
        assert_eq!(unit_exponent(1e300), None);
    }

    /// A regular-ish cell's six terms: summed over the cells around an
    /// edge they give its facet, here checked on one cell of a cube's
    /// centre star against the direct fan.
    #[test]
    fn terms_of_a_cell_fan_its_facets() {
        let points = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        // (0, e1, e2, e3) is positively oriented in the mesh's sense when
        // orient3d says so; the sign does not matter for the magnitude.
        let centre = [0.5; 3];
        let t = TetTerms::new([0, 1, 2, 3], true, points, [0.0; 4], centre);
        // Edge (0, 1): faces (0, 1, 2) and (0, 1, 3) have centres
        // (0.5, 0.5, 0) and (0.5, 0, 0.5); m = (0.5, 0, 0), d = e1.
        // (f_2 - f_3) x (c - m) . d with f_2 the centre of face (0, 1, 2):
        // ((0, 0.5, -0.5) x (0, 0.5, 0.5)) . e1 = 0.5.
        let e = unit_exponent(1.0).unwrap();
        let term = t.term(0).unwrap() as f64 * 2f64.powi(e);
        assert!((term.abs() - 0.5).abs() < 1e-15, "{term}");
    }
}
