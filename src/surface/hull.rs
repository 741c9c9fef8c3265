//! Exact convex hulls of small point sets (tens of points), and the caging
//! test built on them.
//!
//! The hull is incremental: a point strictly beyond some facets replaces them
//! by a cone from their horizon; a point on or inside the hull is skipped.
//! Only the sign of an orientation predicate is used, supplied by the caller,
//! so the same code serves the contact directions of caging (on `robust`'s
//! orient3d) and the polar points of the parking polytope (see
//! [`crate::surface::polytope`]). Coplanar points are fine: "strictly beyond" keeps the
//! hull convex, with coplanar neighbouring triangles where a face has more
//! than three vertices; repeated points are never beyond and are skipped.

use crate::geom::predicates::{orient2d, orient3d, Sign};

/// The point set spans less than three dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Flat;

/// Facets (i, j, k) of the hull of points 0..n, oriented so that the hull's
/// points lie on the negative side: `orient(i, j, k, p) <= 0` for every p.
pub fn hull(
    n: usize,
    orient: impl Fn(usize, usize, usize, usize) -> Sign,
) -> Result<Vec<[usize; 3]>, Flat> {
    let start = first_tetrahedron(n, &orient).ok_or(Flat)?;
    let [a, b, c, d] = start;
    let mut facets: Vec<[usize; 3]> = if orient(a, b, c, d) == Sign::Negative {
        vec![[a, b, c], [a, d, b], [b, d, c], [a, c, d]]
    } else {
        vec![[a, c, b], [a, b, d], [b, c, d], [a, d, c]]
    };
    for p in 0..n {
        if start.contains(&p) {
            continue;
        }
        let visible: Vec<bool> = facets
            .iter()
            .map(|f| orient(f[0], f[1], f[2], p) == Sign::Positive)
            .collect();
        if !visible.contains(&true) {
            continue;
        }
        // Horizon: directed edges of visible facets whose twin is not on a
        // visible facet.
        let mut edges: Vec<(usize, usize)> = Vec::new();
        for (f, _) in facets.iter().zip(&visible).filter(|(_, v)| **v) {
            for k in 0..3 {
                edges.push((f[k], f[(k + 1) % 3]));
            }
        }
        let horizon: Vec<(usize, usize)> = edges
            .iter()
            .filter(|&&(u, v)| !edges.contains(&(v, u)))
            .copied()
            .collect();
        let mut kept: Vec<[usize; 3]> = facets
            .iter()
            .zip(&visible)
            .filter(|(_, v)| !**v)
            .map(|(f, _)| *f)
            .collect();
        kept.extend(horizon.iter().map(|&(u, v)| [u, v, p]));
        facets = kept;
    }
    Ok(facets)
}

/// Four points spanning a tetrahedron, if any.
fn first_tetrahedron(
    n: usize,
    orient: &impl Fn(usize, usize, usize, usize) -> Sign,
) -> Option<[usize; 4]> {
    // Any spanning set contains a spanning tetrahedron on point 0; try the
    // triples in order (fast for points in general position).
    for b in 1..n {
        for c in b + 1..n {
            for d in c + 1..n {
                if orient(0, b, c, d) != Sign::Zero {
                    return Some([0, b, c, d]);
                }
            }
        }
    }
    None
}

/// Whether the origin lies strictly inside the convex hull of `directions`
/// (3D): no closed hemisphere holds them all. Exact on the given
/// coordinates.
pub fn caged3(directions: &[[f64; 3]]) -> bool {
    if directions.len() < 4 {
        return false;
    }
    let o = [0.0; 3];
    let p = |i: usize| &directions[i];
    match hull(directions.len(), |i, j, k, l| {
        orient3d(p(i), p(j), p(k), p(l))
    }) {
        Ok(facets) => facets
            .iter()
            .all(|f| orient3d(p(f[0]), p(f[1]), p(f[2]), &o) == Sign::Negative),
        Err(Flat) => false,
    }
}

/// 2D: whether no closed half-circle holds all `directions`, i.e. the origin
/// lies strictly inside their convex hull. Exact on the given coordinates.
///
/// A closed half-plane through the origin holding every point can be turned
/// about the origin until its edge meets one of them, so it suffices to try
/// the lines through the origin and each point.
pub fn caged2(directions: &[[f64; 2]]) -> bool {
    if directions.len() < 3 {
        return false;
    }
    let o = [0.0; 2];
    !directions.iter().any(|u| {
        let sides: Vec<Sign> = directions.iter().map(|w| orient2d(&o, u, w)).collect();
        !sides.contains(&Sign::Positive) || !sides.contains(&Sign::Negative)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The hemisphere criterion by brute force, independent of the hull: a
    /// closed hemisphere holding all points can be turned until its edge
    /// holds two non-parallel points, or all points are on one line.
    fn caged_brute(u: &[[f64; 3]]) -> bool {
        let o = [0.0; 3];
        let n = u.len();
        let mut spanning_pair = false;
        for i in 0..n {
            for j in 0..n {
                let parallel = (0..n).all(|k| orient3d(&o, &u[i], &u[j], &u[k]) == Sign::Zero);
                if parallel {
                    continue;
                }
                spanning_pair = true;
                let s: Vec<Sign> = (0..n).map(|k| orient3d(&o, &u[i], &u[j], &u[k])).collect();
                if !s.contains(&Sign::Positive) || !s.contains(&Sign::Negative) {
                    return false;
                }
            }
        }
        spanning_pair
    }

    fn unit(v: [f64; 3]) -> [f64; 3] {
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / r)
    }

    #[test]
    fn hull_of_a_cube_with_face_centres_and_repeats() {
        let mut p: Vec<[f64; 3]> = Vec::new();
        for i in 0..8 {
            p.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
        }
        p.push([0.5, 0.5, 0.0]); // on a face
        p.push([0.5, 0.5, 0.5]); // inside
        p.push([1.0, 1.0, 1.0]); // repeated corner
        let facets = hull(p.len(), |i, j, k, l| orient3d(&p[i], &p[j], &p[k], &p[l])).unwrap();
        assert_eq!(facets.len(), 12, "two triangles per square face");
        for f in &facets {
            assert!(f.iter().all(|&v| v < 8), "only corners are vertices");
            for q in &p {
                assert_ne!(orient3d(&p[f[0]], &p[f[1]], &p[f[2]], q), Sign::Positive);
            }
        }
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert_eq!(
            hull(4, |i, j, k, l| orient3d(
                &flat[i], &flat[j], &flat[k], &flat[l]
            )),
            Err(Flat)
        );
    }

    #[test]
    fn caging_edge_cases() {
        let s = 1.0 / 3f64.sqrt();
        let tetrahedron = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
        assert!(caged3(&tetrahedron));
        assert!(!caged3(&tetrahedron[..3]), "fewer than 4 contacts");
        // All on one great circle (the equator): a closed hemisphere holds them.
        let equator: Vec<[f64; 3]> = (0..8)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 4.0;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        assert!(!caged3(&equator));
        // An antipodal pair plus points on the circle between them.
        let mut pair = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        pair.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]);
        assert!(!caged3(&pair), "all in the closed half-space y >= 0");
        pair.push([0.0, -1.0, 0.0]);
        assert!(caged3(&pair), "the octahedron");
        // Origin exactly on a hull facet: the square x = 0 face.
        let on_facet = [
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
        ];
        assert!(!caged3(&on_facet));
        // Repeated directions count once.
        let repeated = [
            tetrahedron[0],
            tetrahedron[0],
            tetrahedron[1],
            tetrahedron[2],
        ];
        assert!(!caged3(&repeated));
    }

    #[test]
    fn caging_agrees_with_the_brute_force_hemisphere_test() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut caged = 0;
        for trial in 0..3000 {
            let n = 4 + trial % 9;
            // Snapped directions make coplanar and antipodal sets common.
            let u: Vec<[f64; 3]> = (0..n)
                .map(|_| {
                    let v = [0, 1, 2].map(|_| rng.random_range(-2i32..=2) as f64);
                    if v == [0.0; 3] {
                        [1.0, 0.0, 0.0]
                    } else {
                        v
                    }
                })
                .collect();
            let expected = caged_brute(&u);
            assert_eq!(caged3(&u), expected, "{u:?}");
            caged += usize::from(expected);
            let normalised: Vec<[f64; 3]> = u.iter().map(|&v| unit(v)).collect();
            assert_eq!(
                caged3(&normalised),
                caged_brute(&normalised),
                "{normalised:?}"
            );
        }
        assert!(
            caged > 300 && caged < 2700,
            "both outcomes are exercised: {caged}"
        );
    }

    #[test]
    fn caging_in_2d() {
        let d = |t: f64| [t.cos(), t.sin()];
        let third = 2.0 * std::f64::consts::PI / 3.0;
        assert!(caged2(&[d(0.0), d(third), d(2.0 * third)]));
        assert!(!caged2(&[d(0.0), d(third)]), "fewer than 3 contacts");
        // A closed half-circle: (1,0), (0,1), (-1,0).
        assert!(!caged2(&[[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]));
        assert!(caged2(&[[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]));
        assert!(!caged2(&[[1.0, 0.0], [1.0, 0.0], [-1.0, 0.0]]));
    }
}
