//! Laguerre (power, radical) cells of spheres in open space: the cell of
//! sphere i holds the points whose power |x - p_i|^2 - r_i^2 to it is the
//! least; two cells meet on the radical plane of their spheres. Read off
//! the regular triangulation with weights r^2 ([`Delaunay3::regular`]) by
//! the walk that gives Voronoi cells; equal radii give exactly the Voronoi
//! cells. A sphere whose power cell is empty (hidden by larger neighbours)
//! has no cell: volume 0 and no facets, and `hidden` says so. In a
//! periodic box the cells come from the periodic engine with weights
//! ([`super::periodic`]): ghost images until every cell is proven complete.

use super::parts::laguerre_by_parts;
use super::periodic::periodic_laguerre_table;
use super::{Cell, CellTable, Keep, VoronoiError};
use crate::geom::vector::Vec3;

/// The cells of all spheres, in input order, and which have none.
#[derive(Clone, Debug, PartialEq)]
pub struct LaguerreCells {
    pub cells: Vec<Cell>,
    pub hidden: Vec<bool>,
}

/// The weights r^2 of `radii` (finite, not negative).
fn weights(points: &[Vec3], radii: &[f64]) -> Result<Vec<f64>, VoronoiError> {
    assert_eq!(points.len(), radii.len(), "a radius per point");
    if let Some(index) = radii.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        return Err(VoronoiError::BadRadius {
            index,
            radius: radii[index],
        });
    }
    Ok(radii.iter().map(|r| r * r).collect())
}

/// The Laguerre cells of spheres at `points` with `radii` (finite, not
/// negative).
pub fn laguerre_cells(points: &[Vec3], radii: &[f64]) -> Result<LaguerreCells, VoronoiError> {
    Ok(LaguerreCells::from(laguerre_table(
        points,
        radii,
        None,
        Keep::Areas,
    )?))
}

/// The Laguerre cells of spheres at `points` with `radii` in the periodic
/// box [0, sides) (points outside are wrapped); facets name the neighbour's
/// index.
pub fn periodic_laguerre_cells(
    points: &[Vec3],
    radii: &[f64],
    sides: [f64; 3],
) -> Result<LaguerreCells, VoronoiError> {
    Ok(LaguerreCells::from(laguerre_table(
        points,
        radii,
        Some(sides),
        Keep::Areas,
    )?))
}

/// The Laguerre cells as a flat table (what `vorocage voronoi --radii`
/// writes), in open space or the periodic box [0, sides), in spatial parts
/// as Voronoi cells are; keeping what `keep` says.
pub fn laguerre_table(
    points: &[Vec3],
    radii: &[f64],
    sides: Option<[f64; 3]>,
    keep: Keep,
) -> Result<CellTable, VoronoiError> {
    let weights = weights(points, radii)?;
    match sides {
        Some(l) => periodic_laguerre_table(points.to_vec(), weights, l, keep),
        None => laguerre_by_parts(points.to_vec(), weights, keep),
    }
}

impl From<CellTable> for LaguerreCells {
    fn from(table: CellTable) -> LaguerreCells {
        let cells = table.to_cells();
        // A hidden sphere's row, and only a hidden sphere's, is empty.
        let hidden = cells
            .iter()
            .map(|c| c.volume == Some(0.0) && c.facets.is_empty())
            .collect();
        LaguerreCells { cells, hidden }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::Delaunay3;
    use crate::voronoi::Voronoi3;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A sphere at the centre of a unit cube of equal spheres at its
    /// corners: its cell is the octahedron |x| + |y| + |z| <= 3/4 + w_c - w_k
    /// about the centre (the radical planes of the eight corners), or
    /// nothing when that is negative.
    #[test]
    fn a_sphere_in_a_cube_of_spheres() {
        let mut points: Vec<Vec3> = (0..8)
            .map(|k| [(k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64])
            .collect();
        points.push([0.5; 3]);
        let mut radii = vec![0.3; 9];
        radii[8] = 0.5;
        let got = laguerre_cells(&points, &radii).unwrap();
        let s = 0.75 + 0.25 - 0.09;
        let centre = &got.cells[8];
        assert!((centre.volume.unwrap() - 4.0 / 3.0 * s * s * s).abs() < 1e-14);
        assert_eq!(centre.facets.len(), 8);
        for f in &centre.facets {
            assert!(
                (f.area - 3f64.sqrt() / 2.0 * s * s).abs() < 1e-14,
                "{}",
                f.area
            );
        }
        assert_eq!(got.cells[0].volume, None);
        assert!(got.hidden.iter().all(|&h| !h));

        radii = vec![0.9; 9];
        radii[8] = 0.0;
        let got = laguerre_cells(&points, &radii).unwrap();
        assert!(got.hidden[8] && got.hidden.iter().filter(|&&h| h).count() == 1);
        assert_eq!(got.cells[8].volume, Some(0.0));
        assert!(got
            .cells
            .iter()
            .all(|c| c.facets.iter().all(|f| f.neighbour != 8)));
    }

    /// Equal radii: the Voronoi cells, to the bit, on random points and a
    /// lattice (cospherical, with zero-area facets decided exactly).
    #[test]
    fn equal_radii_give_the_voronoi_cells() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let random: Vec<Vec3> = (0..400).map(|_| [0, 1, 2].map(|_| rng.random())).collect();
        let lattice: Vec<Vec3> = (0..125)
            .map(|k| [k % 5, (k / 5) % 5, k / 25].map(|x| x as f64))
            .collect();
        for points in [random, lattice] {
            let dt = Delaunay3::new(points.clone()).unwrap();
            let all: Vec<u32> = (0..points.len() as u32).collect();
            let voronoi = Voronoi3::new(&dt).cells(&all);
            let laguerre = laguerre_cells(&points, &vec![0.7; points.len()]).unwrap();
            assert!(laguerre.cells == voronoi);
        }
    }

    /// Random spheres in a unit box and their images in the 26 boxes
    /// around: the cells of the middle copy tile the box (volumes summing
    /// to 1), each facet has the same area from both sides, and the radii
    /// are large enough that some spheres are hidden.
    #[test]
    fn power_cells_of_random_spheres_tile_the_box() {
        let mut rng = ChaCha8Rng::seed_from_u64(32);
        let n = 60;
        let base: Vec<(Vec3, f64)> = (0..n)
            .map(|_| {
                (
                    [0, 1, 2].map(|_| rng.random::<f64>()),
                    0.2 * rng.random::<f64>(),
                )
            })
            .collect();
        let (mut points, mut radii) = (Vec::new(), Vec::new());
        // The middle copy first, so that its spheres are 0..n.
        let mut shifts = vec![[0.0; 3]];
        for k in 0..27 {
            let s = [k % 3, (k / 3) % 3, k / 9].map(|x| x as f64 - 1.0);
            if s != [0.0; 3] {
                shifts.push(s);
            }
        }
        for s in &shifts {
            for (p, r) in &base {
                points.push([0, 1, 2].map(|k| p[k] + s[k]));
                radii.push(*r);
            }
        }
        let got = laguerre_cells(&points, &radii).unwrap();
        let hidden = (0..n).filter(|&i| got.hidden[i]).count();
        assert!(hidden > 0 && hidden < n / 2, "{hidden} hidden");
        let total: f64 = (0..n).map(|i| got.cells[i].volume.unwrap()).sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
        for i in 0..n {
            assert!(got.cells[i].volume.unwrap() >= 0.0);
            for f in &got.cells[i].facets {
                let back = got.cells[f.neighbour as usize]
                    .facets
                    .iter()
                    .find(|g| g.neighbour == i as u32)
                    .expect("facets are shared");
                assert!((back.area - f.area).abs() <= 1e-12 * f.area.max(1e-3));
            }
        }
    }

    /// The periodic cells equal the middle copy's of a 3 x 3 x 3 tiling
    /// computed in open space (neighbours by index, volumes and areas to
    /// 1e-12), in a box that is not a cube; equal radii give the periodic
    /// Voronoi cells to the bit.
    #[test]
    fn periodic_cells_are_those_of_the_tiling() {
        let mut rng = ChaCha8Rng::seed_from_u64(33);
        let (n, sides) = (80, [1.0, 1.25, 0.8]);
        let base: Vec<Vec3> = (0..n)
            .map(|_| [0, 1, 2].map(|k| sides[k] * rng.random::<f64>()))
            .collect();
        let radii: Vec<f64> = (0..n).map(|_| 0.15 * rng.random::<f64>()).collect();
        let periodic = periodic_laguerre_cells(&base, &radii, sides).unwrap();
        let (mut points, mut all_radii) = (base.clone(), radii.clone());
        for k in 0..27 {
            let s = [k % 3, (k / 3) % 3, k / 9].map(|x| x as f64 - 1.0);
            if s != [0.0; 3] {
                points.extend(
                    base.iter()
                        .map(|p| [0, 1, 2].map(|a| p[a] + s[a] * sides[a])),
                );
                all_radii.extend(&radii);
            }
        }
        let tiled = laguerre_cells(&points, &all_radii).unwrap();
        let hidden = periodic.hidden.iter().filter(|&&h| h).count();
        assert!(hidden > 0, "some spheres are hidden");
        let mut total = 0.0;
        for i in 0..n {
            assert_eq!(periodic.hidden[i], tiled.hidden[i], "{i}");
            let (p, t) = (&periodic.cells[i], &tiled.cells[i]);
            let (vp, vt) = (p.volume.unwrap(), t.volume.unwrap());
            assert!((vp - vt).abs() <= 1e-12 * vt.max(1e-6), "{i}: {vp} {vt}");
            total += vp;
            let mut a: Vec<(u32, f64)> = p.facets.iter().map(|f| (f.neighbour, f.area)).collect();
            let mut b: Vec<(u32, f64)> = t
                .facets
                .iter()
                .map(|f| (f.neighbour % n as u32, f.area))
                .collect();
            a.sort_by(|x, y| x.partial_cmp(y).unwrap());
            b.sort_by(|x, y| x.partial_cmp(y).unwrap());
            assert_eq!(a.len(), b.len(), "{i}");
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    x.0 == y.0 && (x.1 - y.1).abs() <= 1e-12 * y.1.max(1e-6),
                    "{i}"
                );
            }
        }
        let volume = sides[0] * sides[1] * sides[2];
        assert!((total - volume).abs() < 1e-12 * volume, "{total}");
        let voronoi = crate::voronoi::periodic_cells_with(
            &base,
            sides,
            crate::geom::predicates::Arithmetic::Exact,
        )
        .unwrap();
        let equal = periodic_laguerre_cells(&base, &vec![0.1; n], sides).unwrap();
        assert!(equal.cells == voronoi.cells);
    }

    /// A cell is the same to the last bit whatever else the triangulation
    /// holds: small cells too, whose volumes come from exact orthocentres.
    /// The spheres alone and beside a far copy of themselves make other
    /// cell numbers and other walks around each point.
    #[test]
    fn small_cells_are_the_same_in_any_triangulation() {
        let mut rng = ChaCha8Rng::seed_from_u64(34);
        let n = 3000;
        let points: Vec<Vec3> = (0..n)
            .map(|_| [0, 1, 2].map(|_| 10.0 * rng.random::<f64>()))
            .collect();
        let radii: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let alone = laguerre_cells(&points, &radii).unwrap();
        let mut more = points.clone();
        more.extend(points.iter().map(|p| [p[0] + 1000.0, p[1], p[2]]));
        let beside = laguerre_cells(&more, &[radii.clone(), radii.clone()].concat()).unwrap();
        let inside = |p: &Vec3| p.iter().all(|&x| (2.0..8.0).contains(&x));
        let small = (0..n)
            .filter(|&i| inside(&points[i]))
            .filter(|&i| alone.cells[i].volume.is_some_and(|v| v > 0.0 && v < 1e-3))
            .count();
        assert!(small > 10, "{small} small cells");
        for i in (0..n).filter(|&i| inside(&points[i])) {
            assert_eq!(alone.cells[i], beside.cells[i], "cell {i}");
        }
    }

    #[test]
    fn bad_radii_are_named() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            let e = laguerre_cells(&p, &[0.1, 0.2, bad, 0.1]).unwrap_err();
            assert!(matches!(e, VoronoiError::BadRadius { index: 2, .. }), "{e}");
        }
    }
}
