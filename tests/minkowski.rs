//! The Minkowski tensors of cells against a second, independent way of
//! computing them, and through the analysis of lattices and a random
//! packing.
//!
//! The second way reads each cell off the Delaunay triangulation instead of
//! cutting it from its facets' planes: the cell of p_i is the signed sum of
//! the simplices [p_i, m_ij, c_F, c_T] over the flags (edge (i, j), face F
//! of that edge, tetrahedron T of that face) of the tetrahedra at p_i, with
//! m_ij the edge's midpoint and c_F, c_T the circumcentres of the face and
//! the tetrahedron, each signed with the orientation of T (the circumcentric
//! dual of the vertex, which is its Voronoi cell); the facet to j is the
//! same sum of the triangles [m_ij, c_F, c_T].

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vorocage::analysis::minkowski::{planes3, tensors3};
use vorocage::analysis::packing::{analyse_spheres, CellKind, Spheres};
use vorocage::delaunay::Delaunay3;
use vorocage::geom::neighbours::Boundary;
use vorocage::lattice::Cubic;
use vorocage::voronoi::Voronoi3;

type V = [f64; 3];

fn sub(a: &V, b: &V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: &V, b: &V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &V, b: &V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn axpy(a: &V, s: f64, x: &V) -> V {
    [a[0] + s * x[0], a[1] + s * x[1], a[2] + s * x[2]]
}

/// Centre of the circle through a, b, c.
fn triangle_centre(a: &V, b: &V, c: &V) -> V {
    let (u, v) = (sub(b, a), sub(c, a));
    let w = cross(&u, &v);
    let t = axpy(
        &cross(&v, &w).map(|x| x * dot(&u, &u)),
        dot(&v, &v),
        &cross(&w, &u),
    );
    axpy(a, 0.5 / dot(&w, &w), &t)
}

/// Centre of the sphere through a, b, c, d.
fn tetrahedron_centre(a: &V, b: &V, c: &V, d: &V) -> V {
    let (u, v, w) = (sub(b, a), sub(c, a), sub(d, a));
    let mut t = cross(&v, &w).map(|x| x * dot(&u, &u));
    t = axpy(&t, dot(&v, &v), &cross(&w, &u));
    t = axpy(&t, dot(&w, &w), &cross(&u, &v));
    axpy(a, 0.5 / dot(&u, &cross(&v, &w)), &t)
}

/// Random sequential addition of unit spheres in the cube [0, side)^3 up
/// to `phi`: a random packing with no overlaps.
fn random_packing(side: f64, phi: f64, seed: u64) -> Vec<V> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let target = (phi * side.powi(3) / (std::f64::consts::PI / 6.0)) as usize;
    let cells = side.floor() as usize;
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); cells * cells * cells];
    let index = |p: &V| p.map(|x| ((x / side * cells as f64) as usize).min(cells - 1));
    let mut points: Vec<V> = Vec::new();
    while points.len() < target {
        let p: V = [0, 1, 2].map(|_| rng.random::<f64>() * side);
        let [i, j, k] = index(&p);
        let mut free = true;
        'near: for a in i.saturating_sub(1)..(i + 2).min(cells) {
            for b in j.saturating_sub(1)..(j + 2).min(cells) {
                for c in k.saturating_sub(1)..(k + 2).min(cells) {
                    for &q in &grid[(a * cells + b) * cells + c] {
                        let d = sub(&p, &points[q]);
                        if dot(&d, &d) < 1.0 {
                            free = false;
                            break 'near;
                        }
                    }
                }
            }
        }
        if free {
            grid[(i * cells + j) * cells + k].push(points.len());
            points.push(p);
        }
    }
    points
}

/// (volume, first moment, second moment about 0, surface tensor) of the
/// cell of `i` from the flags of its tetrahedra; coordinates from p_i.
fn cell_from_flags(
    points: &[V],
    tets: &[[u32; 4]],
    i: usize,
) -> (f64, V, [[f64; 3]; 3], [[f64; 3]; 3]) {
    let p = points[i];
    let at = |v: u32| sub(&points[v as usize], &p);
    let mut volume = 0.0;
    let mut first = [0.0; 3];
    let mut second = [[0.0; 3]; 3];
    // Per neighbour j: the signed area of its facet along the bond.
    let mut facets: std::collections::BTreeMap<u32, f64> = Default::default();
    for t in tets {
        let others: Vec<u32> = t.iter().copied().filter(|&v| v as usize != i).collect();
        let q = [at(others[0]), at(others[1]), at(others[2])];
        let centre = tetrahedron_centre(&[0.0; 3], &q[0], &q[1], &q[2]);
        for a in 0..3 {
            for b in 0..3 {
                if a == b {
                    continue;
                }
                // Edge to others[a], face with others[b]; orientation of
                // (i, j, k, l) with l the remaining vertex.
                let l = 3 - a - b;
                let orient = dot(&q[a], &cross(&q[b], &q[l])).signum();
                let m = q[a].map(|x| 0.5 * x);
                let c_face = triangle_centre(&[0.0; 3], &q[a], &q[b]);
                let v = orient * dot(&m, &cross(&c_face, &centre)) / 6.0;
                let s = [0, 1, 2].map(|k| m[k] + c_face[k] + centre[k]);
                volume += v;
                for x in 0..3 {
                    first[x] += v * s[x] / 4.0;
                    for y in 0..3 {
                        second[x][y] += v / 20.0
                            * (m[x] * m[y]
                                + c_face[x] * c_face[y]
                                + centre[x] * centre[y]
                                + s[x] * s[y]);
                    }
                }
                let n = q[a].map(|x| x / dot(&q[a], &q[a]).sqrt());
                let area = orient * 0.5 * dot(&cross(&sub(&c_face, &m), &sub(&centre, &m)), &n);
                *facets.entry(others[a]).or_default() += area;
            }
        }
    }
    let mut surface = [[0.0; 3]; 3];
    for (&j, &area) in &facets {
        let b = at(j);
        let n = b.map(|x| x / dot(&b, &b).sqrt());
        for x in 0..3 {
            for y in 0..3 {
                surface[x][y] += area * n[x] * n[y] / 3.0;
            }
        }
    }
    (volume, first, second, surface)
}

/// Both tensors of 1000 cells of a random packing, from the library (the
/// cell cut from its facets' planes) and from the Delaunay flags, agree to
/// 1e-10 of their largest entries; so do the volumes with the engine's.
#[test]
fn tensors_agree_with_the_delaunay_flags() {
    let side = 17.0;
    let points = random_packing(side, 0.3, 11);
    let dt = Delaunay3::new(points.clone()).unwrap();
    let mut star: Vec<Vec<[u32; 4]>> = vec![Vec::new(); points.len()];
    for t in dt.finite_cells() {
        for &v in &t {
            star[v as usize].push(t);
        }
    }
    let inside: Vec<u32> = (0..points.len() as u32)
        .filter(|&i| {
            points[i as usize]
                .iter()
                .all(|&x| x > 2.0 && x < side - 2.0)
        })
        .take(1000)
        .collect();
    assert_eq!(inside.len(), 1000);
    let cells = Voronoi3::new(&dt).cells(&inside);
    for (&i, cell) in inside.iter().zip(&cells) {
        let i = i as usize;
        let bonds: Vec<V> = cell
            .facets
            .iter()
            .map(|f| sub(&points[f.neighbour as usize], &points[i]))
            .collect();
        let t = tensors3(&planes3(&bonds, None)).unwrap();
        let (volume, first, second, surface) = cell_from_flags(&points, &star[i], i);
        assert!(
            (t.volume - volume).abs() < 1e-12 * volume,
            "{i}: {} {volume}",
            t.volume
        );
        assert!((t.volume - cell.volume.unwrap()).abs() < 1e-12 * volume);
        let centroid = first.map(|x| x / volume);
        let scale_s = (0..3).map(|k| surface[k][k]).fold(0.0, f64::max);
        let scale_m = (0..3).map(|k| second[k][k]).fold(0.0, f64::max);
        for x in 0..3 {
            assert!((t.centroid[x] - centroid[x]).abs() < 1e-10);
            for y in 0..3 {
                let central = second[x][y] - volume * centroid[x] * centroid[y];
                assert!(
                    (t.second_moment[x][y] - central).abs() < 1e-10 * scale_m,
                    "{i}: W0^(2,0)[{x}][{y}] {} {central}",
                    t.second_moment[x][y]
                );
                assert!(
                    (t.surface[x][y] - surface[x][y]).abs() < 1e-10 * scale_s,
                    "{i}: W1^(0,2)[{x}][{y}] {} {}",
                    t.surface[x][y],
                    surface[x][y]
                );
            }
        }
    }
}

/// The analysis of simple cubic, bcc and fcc crystals in a periodic box:
/// every sphere's beta is 1 for both tensors, the eigenvalues those of the
/// lattice's cell; a random packing's cells are anisotropic (beta below
/// 1) and its volumes follow a k-Gamma law with a finite k.
#[test]
fn the_analysis_gives_every_sphere_its_shape() {
    for lattice in [Cubic::Simple, Cubic::BodyCentred, Cubic::FaceCentred] {
        // Nearest neighbours at distance 1 (contacts).
        let a = match lattice {
            Cubic::Simple => 1.0,
            Cubic::BodyCentred => 2.0 / 3f64.sqrt(),
            Cubic::FaceCentred => 2f64.sqrt(),
        };
        let points = lattice.block(4, a);
        let spheres = Spheres {
            positions: &points,
            sizes: &[],
            cells: CellKind::Voronoi,
        };
        let (s, each) =
            analyse_spheres(&spheres, &Boundary::Box([4.0 * a; 3]), 1e-9, 2.0, None).unwrap();
        for i in 0..points.len() {
            assert!(
                (each.beta_surface[i].unwrap() - 1.0).abs() < 1e-12,
                "{lattice:?}"
            );
            assert!(
                (each.beta_volume[i].unwrap() - 1.0).abs() < 1e-12,
                "{lattice:?}"
            );
        }
        assert!((s.all.beta_surface.unwrap().mean - 1.0).abs() < 1e-12);
        // beta = 1 counted in the last bin, [0.98, 1].
        for h in [&s.all.beta_surface_histogram, &s.all.beta_volume_histogram] {
            let h = h.as_ref().unwrap();
            assert_eq!(h.counts.last(), Some(&(points.len() as u64)), "{lattice:?}");
            assert_eq!(h.counts.iter().sum::<u64>(), points.len() as u64);
        }
        // The simple cubic cell is the unit cube: W0^{2,0} = I / 12.
        if lattice == Cubic::Simple {
            let e = each.volume_eigenvalues[0].unwrap();
            assert!(e.iter().all(|x| (x - 1.0 / 12.0).abs() < 1e-14), "{e:?}");
        }
    }
    let side = 12.0;
    let points: Vec<V> = random_packing(side, 0.3, 5);
    let spheres = Spheres {
        positions: &points,
        sizes: &[],
        cells: CellKind::Voronoi,
    };
    let (s, each) = analyse_spheres(&spheres, &Boundary::Box([side; 3]), 1e-9, 2.0, None).unwrap();
    let beta = s.all.beta_volume.unwrap();
    assert!(beta.mean > 0.3 && beta.mean < 0.95, "{beta:?}");
    assert_eq!(beta.count, points.len() as f64);
    assert!(each.beta_surface.iter().all(|b| b.unwrap() < 1.0));
    // The histogram holds every cell, each in the bin of its beta.
    let h = s.all.beta_volume_histogram.unwrap();
    assert_eq!(h.counts.iter().sum::<u64>(), points.len() as u64);
    let bin = |b: f64| (b / h.width) as usize;
    let first = each
        .beta_volume
        .iter()
        .map(|b| bin(b.unwrap()))
        .min()
        .unwrap();
    assert!(h.counts[first] > 0 && h.counts[..first].iter().all(|&c| c == 0));
    let k = s.all.k_gamma.unwrap();
    assert!(k.k.mean > 1.0 && k.k.error > 0.0, "{k:?}");
    let h = s.reduced_volumes.unwrap();
    assert_eq!(
        h.counts.iter().sum::<u64>() + h.above + h.below,
        points.len() as u64
    );
}

/// Rock salt of diameters 0.8 and 1.2 on Laguerre cells: the small
/// spheres' cells are cubes of side 0.8 (radical planes, not bisectors),
/// W0^{2,0} = V a^2 / 12 I; every cell has cubic symmetry (beta 1). The
/// per-sphere table gives the eigenvalues in the file's units (length^2,
/// length^5).
#[test]
fn laguerre_cells_and_the_per_sphere_units() {
    let n = 4;
    let points: Vec<V> = (0..n * n * n)
        .map(|k| [k % n, (k / n) % n, k / (n * n)].map(|x| x as f64))
        .collect();
    let small = |p: &V| ((p[0] + p[1] + p[2]) as usize).is_multiple_of(2);
    let sizes: Vec<f64> = points
        .iter()
        .map(|p| if small(p) { 0.8 } else { 1.2 })
        .collect();
    let spheres = Spheres {
        positions: &points,
        sizes: &sizes,
        cells: CellKind::Laguerre,
    };
    let (s, each) =
        analyse_spheres(&spheres, &Boundary::Box([n as f64; 3]), 1e-9, 2.0, None).unwrap();
    for (i, p) in points.iter().enumerate() {
        assert!((each.beta_surface[i].unwrap() - 1.0).abs() < 1e-12);
        assert!((each.beta_volume[i].unwrap() - 1.0).abs() < 1e-12);
        if small(p) {
            let e = each.volume_eigenvalues[i].unwrap();
            let cube = 0.512 * 0.64 / 12.0;
            assert!(e.iter().all(|x| (x - cube).abs() < 1e-14), "{e:?}");
        }
    }
    // No k-Gamma law for unequal spheres.
    assert!(s.all.k_gamma.is_none() && s.reduced_volumes.is_none());
    // Simple cubic of spacing 1 read from a file in units of 2: the
    // unit cube's W1^{0,2} = 2/3 I and W0^{2,0} = I / 12, times 2^2 and 2^5.
    let cubic = Cubic::Simple.block(3, 1.0);
    let spheres = Spheres {
        positions: &cubic,
        sizes: &[],
        cells: CellKind::Voronoi,
    };
    let (_, each) = analyse_spheres(&spheres, &Boundary::Box([3.0; 3]), 1e-9, 2.0, None).unwrap();
    let file: Vec<V> = cubic.iter().map(|p| p.map(|x| 2.0 * x)).collect();
    let table = vorocage::report::spheres::per_sphere_json(&file, 2.0, &each);
    let at = |name: &str| table[name][0].as_f64().unwrap();
    assert!((at("surface_eigenvalue_1") - 4.0 * 2.0 / 3.0).abs() < 1e-12);
    assert!((at("volume_eigenvalue_3") - 32.0 / 12.0).abs() < 1e-12);
    assert!((at("beta_volume") - 1.0).abs() < 1e-12);
}
