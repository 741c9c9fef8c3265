//! Laguerre (power, radical) cells of spheres in open space: the cell of
//! sphere i holds the points whose power |x - p_i|^2 - r_i^2 to it is the
//! least; two cells meet on the radical plane of their spheres. Read off
//! the regular triangulation with weights r^2 ([`Delaunay3::regular`]) by
//! the walk that gives Voronoi cells; equal radii give exactly the Voronoi
//! cells. A sphere whose power cell is empty (hidden by larger neighbours)
//! has no cell: volume 0 and no facets, and `hidden` says so.

use super::{Cell, Voronoi3, VoronoiError};
use crate::delaunay::Delaunay3;
use crate::geom::vector::Vec3;

/// The cells of all spheres, in input order, and which have none.
#[derive(Clone, Debug, PartialEq)]
pub struct LaguerreCells {
    pub cells: Vec<Cell>,
    pub hidden: Vec<bool>,
}

/// The Laguerre cells of spheres at `points` with `radii` (finite, not
/// negative).
pub fn laguerre_cells(points: &[Vec3], radii: &[f64]) -> Result<LaguerreCells, VoronoiError> {
    assert_eq!(points.len(), radii.len(), "a radius per point");
    if let Some(index) = radii.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        return Err(VoronoiError::BadRadius {
            index,
            radius: radii[index],
        });
    }
    let weights = radii.iter().map(|r| r * r).collect();
    let dt = Delaunay3::regular(points.to_vec(), weights)?;
    let hidden: Vec<bool> = (0..points.len() as u32).map(|v| dt.is_hidden(v)).collect();
    let present: Vec<u32> = (0..points.len() as u32)
        .filter(|&v| !dt.is_hidden(v))
        .collect();
    let mut computed = Voronoi3::new(&dt).cells(&present).into_iter();
    let cells = hidden
        .iter()
        .map(|&h| match h {
            true => Cell {
                volume: Some(0.0),
                facets: Vec::new(),
            },
            false => computed.next().expect("a cell per present sphere"),
        })
        .collect();
    Ok(LaguerreCells { cells, hidden })
}

#[cfg(test)]
mod tests {
    use super::*;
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

    #[test]
    fn bad_radii_are_named() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            let e = laguerre_cells(&p, &[0.1, 0.2, bad, 0.1]).unwrap_err();
            assert!(matches!(e, VoronoiError::BadRadius { index: 2, .. }), "{e}");
        }
    }
}
