//! Cells in a periodic triclinic box, LAMMPS's restricted form: edge
//! vectors a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz) (the tilts xy,
//! xz, yz; all zero is the orthorhombic box).
//!
//! The points are wrapped into the box (fractional coordinates in [0, 1)),
//! and their images p + i a + j b + k c within a margin of it are
//! triangulated with them in one free triangulation. An image is taken when,
//! for each pair of parallel faces, it lies within the margin beyond them:
//! a box around the cell that holds every point within the margin of it. A
//! cell is complete when every point that could cut it is there: its
//! farthest vertex is at r from its point, so only points within 2 r
//! matter, and those lie within 2 r of the box. While some cell has 2 r
//! above the margin, the images out to the largest such 2 r are added to
//! the triangulation (twice the margin for an unbounded cell) and those
//! cells computed again; the others cannot change, the new images lying
//! outside every sphere of their stars. The images are rounded
//! translates, so facets of area at most `ROUNDED_GHOST_AREA` |d|^2 count
//! as zero from both sides (as for rounded images of the orthorhombic
//! engine). Neighbours are numbered by the original points.
//!
//! Laguerre cells (spheres with weights r^2) take the same images, with the
//! reach redone for power distances: a sphere q cuts a vertex c of cell i
//! (power pi_c = |c - p_i|^2 - w_i) only within sqrt(pi_c + w_q) of c, so
//! every sphere that matters lies within max over c of |c - p_i| +
//! sqrt(pi_c + w_max) of p_i (2 r for equal weights). Adding spheres never
//! gives a hidden sphere a cell, so hidden spheres are complete at once.

use super::cells::{Cell, Scratch, Voronoi3};
use super::periodic::rename;
use super::tuning::{FIRST_MARGIN, ROUNDED_GHOST_AREA};
use super::VoronoiError;
use crate::delaunay::Delaunay3;
use crate::geom::predicates::Arithmetic;
pub use crate::geom::triclinic::Triclinic;
use crate::geom::vector::Vec3;

impl Triclinic {
    /// The box, refused unless the sides are finite and positive and the
    /// tilts finite.
    pub fn new(sides: [f64; 3], tilts: [f64; 3]) -> Result<Triclinic, VoronoiError> {
        for &side in &sides {
            super::check_box_length(side, false)?;
        }
        for &tilt in &tilts {
            super::check_box_length(tilt, true)?;
        }
        Ok(Triclinic { sides, tilts })
    }
}

/// The Voronoi cells of `points` in the periodic triclinic box `cell` (see
/// the module notes); facets name the original index of their neighbour.
pub fn triclinic_cells(points: &[Vec3], cell: &Triclinic) -> Result<Vec<Cell>, VoronoiError> {
    cells_in(points, None, cell)
}

/// The Laguerre cells of spheres at `points` with `radii` (finite, not
/// negative) in the periodic triclinic box `cell`; a hidden sphere's cell
/// has volume 0 and no facets.
pub fn triclinic_laguerre_cells(
    points: &[Vec3],
    radii: &[f64],
    cell: &Triclinic,
) -> Result<Vec<Cell>, VoronoiError> {
    assert_eq!(points.len(), radii.len(), "a radius per point");
    if let Some(index) = radii.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        return Err(VoronoiError::BadRadius {
            index,
            radius: radii[index],
        });
    }
    let weights: Vec<f64> = radii.iter().map(|r| r * r).collect();
    cells_in(points, Some(&weights), cell)
}

fn cells_in(
    points: &[Vec3],
    weights: Option<&[f64]>,
    cell: &Triclinic,
) -> Result<Vec<Cell>, VoronoiError> {
    let wrapped: Vec<Vec3> = points.iter().map(|p| cell.wrap(p)).collect();
    let n = wrapped.len();
    let mut margin = FIRST_MARGIN * (cell.volume() / n.max(1) as f64).cbrt();
    let mut origin: Vec<u32> = (0..n as u32).collect();
    let mut all = wrapped.clone();
    images(cell, &wrapped, 0.0, margin, &mut all, &mut origin);
    let weight_of = |origin: &[u32]| -> Vec<f64> {
        let w = weights.expect("weighted");
        origin.iter().map(|&i| w[i as usize]).collect()
    };
    let heaviest = weights.map_or(0.0, super::parts::heaviest);
    let mut dt = match weights {
        None => Delaunay3::with_arithmetic(all, Arithmetic::Exact),
        Some(_) => Delaunay3::regular(all, weight_of(&origin)),
    }
    .map_err(|e| rename(e, &origin))?;
    let mut cells: Vec<Option<Cell>> = vec![None; n];
    let mut pending: Vec<u32> = (0..n as u32).collect();
    loop {
        // The farthest reach 2 r of an incomplete cell (infinite when
        // unbounded).
        let mut needed: f64 = 0.0;
        {
            let voronoi = Voronoi3::named(&dt, &origin).zero_below(ROUNDED_GHOST_AREA);
            // How far from the point a sphere could still cut the cell.
            let found: Vec<(Cell, f64)> = voronoi.each_local(&pending, |i, s: &mut Scratch| {
                let c = voronoi.cell(i, s);
                if dt.is_hidden(i) {
                    return (c, 0.0);
                }
                let own = weights.map_or(0.0, |w| w[i as usize]);
                let reach = voronoi
                    .star_spheres(i, s)
                    .map(|(_, r)| r + (r * r - own + heaviest).max(0.0).sqrt())
                    .fold(0.0, f64::max);
                (c, reach)
            });
            let mut still = Vec::new();
            for (&i, (c, reach)) in pending.iter().zip(found) {
                if c.volume.is_some() && reach <= margin {
                    cells[i as usize] = Some(c);
                } else {
                    needed = needed.max(if c.volume.is_some() {
                        reach
                    } else {
                        f64::INFINITY
                    });
                    still.push(i);
                }
            }
            pending = still;
        }
        if pending.is_empty() {
            return Ok(cells
                .into_iter()
                .map(|c| c.expect("every cell made"))
                .collect());
        }
        // Images out to the reach the incomplete cells need (a cell only
        // shrinks as points are added; 1 % over it for the rounding), or
        // twice as far for an unbounded one. Complete cells stay so: the new
        // images lie beyond 2 r of them, outside every sphere of their star.
        let wider = if needed.is_finite() {
            (1.01 * needed).max(margin)
        } else {
            2.0 * margin
        };
        let mut more = Vec::new();
        let first = origin.len();
        images(cell, &wrapped, margin, wider, &mut more, &mut origin);
        match weights {
            None => dt.extend(&more),
            Some(_) => dt.extend_regular(&more, &weight_of(&origin[first..])),
        }
        .map_err(|e| rename(e, &origin))?;
        margin = wider;
    }
}

/// Adds to `all` (and their points to `origin`) the images of `points`
/// within `outer` of the box's faces but not within `inner` (`inner` 0:
/// every image within `outer`, the points themselves excepted).
fn images(
    cell: &Triclinic,
    points: &[Vec3],
    inner: f64,
    outer: f64,
    all: &mut Vec<Vec3>,
    origin: &mut Vec<u32>,
) {
    let thickness = cell.thickness();
    let beyond = |m: f64| thickness.map(|h| m / h);
    let (near, far) = (beyond(inner), beyond(outer));
    let within = |t: &Vec3, b: &Vec3| (0..3).all(|k| t[k] >= -b[k] && t[k] < 1.0 + b[k]);
    let reach = far.map(|b| b.ceil() as i64);
    for (i, p) in points.iter().enumerate() {
        let s = cell.fractional(p);
        for a in -reach[0]..=reach[0] {
            for b in -reach[1]..=reach[1] {
                for c in -reach[2]..=reach[2] {
                    let shift = [a, b, c].map(|x| x as f64);
                    let t = [0, 1, 2].map(|k| s[k] + shift[k]);
                    let taken = (a, b, c) == (0, 0, 0) || (inner > 0.0 && within(&t, &near));
                    if !taken && within(&t, &far) {
                        all.push(cell.shifted(p, shift));
                        origin.push(i as u32);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::voronoi::periodic_cells_with;

    fn scatter(n: usize, seed: f64) -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let t = k as f64 + seed;
                [
                    (t * 0.618_034).fract(),
                    (t * 0.414_214).fract(),
                    (t * 0.732_051).fract(),
                ]
            })
            .collect()
    }

    fn sorted(c: &Cell) -> Vec<u32> {
        let mut v: Vec<u32> = c.facets.iter().map(|f| f.neighbour).collect();
        v.sort_unstable();
        v
    }

    /// Points scattered in the orthorhombic box `sides`.
    fn in_box(sides: [f64; 3]) -> Vec<Vec3> {
        scatter(150, 0.5)
            .iter()
            .map(|q| [0, 1, 2].map(|k| q[k] * sides[k]))
            .collect()
    }

    /// Points scattered in the sheared box of the tiling tests.
    fn sheared() -> (Triclinic, Vec<Vec3>) {
        let cell = Triclinic::new([2.0, 1.8, 1.6], [0.7, -0.4, 0.5]).unwrap();
        let p = scatter(60, 0.25)
            .iter()
            .map(|s| cell.shifted(&[0.0; 3], *s))
            .collect();
        (cell, p)
    }

    /// The same volumes (to 1e-12 relative) and neighbours, cell by cell.
    fn assert_same(ours: &[Cell], theirs: &[Cell]) {
        for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
            let (va, vb) = (a.volume.unwrap(), b.volume.unwrap());
            assert!((va - vb).abs() <= 1e-12 * vb, "cell {i}: {va} {vb}");
            assert_eq!(sorted(a), sorted(b), "cell {i}");
        }
    }

    /// The cells fill the box, the neighbour relation is symmetric.
    fn assert_tiles(cells: &[Cell], cell: &Triclinic) {
        let total: f64 = cells.iter().map(|c| c.volume.unwrap()).sum();
        assert!(
            (total - cell.volume()).abs() < 1e-12 * cell.volume(),
            "{total}"
        );
        crate::voronoi::assert_symmetric(cells);
    }

    /// `p` and its images in the 26 boxes around the box.
    fn tiling(p: &[Vec3], cell: &Triclinic) -> Vec<Vec3> {
        let mut tiled = p.to_vec();
        for n in (0..27).filter(|&n| n != 13) {
            let shift = [n % 3, n / 3 % 3, n / 9].map(|c| c as f64 - 1.0);
            tiled.extend(p.iter().map(|q| cell.shifted(q, shift)));
        }
        tiled
    }

    /// Without tilts the cells are those of the orthorhombic engine.
    #[test]
    fn an_untilted_box_gives_the_orthorhombic_cells() {
        let sides = [3.0, 2.5, 2.0];
        let p = in_box(sides);
        let ours = triclinic_cells(&p, &Triclinic::new(sides, [0.0; 3]).unwrap()).unwrap();
        let theirs = periodic_cells_with(&p, sides, Arithmetic::Exact).unwrap();
        assert_same(&ours, &theirs.cells);
    }

    /// Random points in a sheared box: the cells fill it, the neighbour
    /// relation is symmetric, the cells are those of the middle copy of a
    /// 3 x 3 x 3 tiling computed in open space, and points given outside
    /// the box are wrapped by whole lattice vectors.
    #[test]
    fn a_sheared_box_is_tiled_by_its_cells() {
        let (cell, p) = sheared();
        let cells = triclinic_cells(&p, &cell).unwrap();
        assert_tiles(&cells, &cell);
        let dt = Delaunay3::new(tiling(&p, &cell)).unwrap();
        let free = Voronoi3::new(&dt).cells(&(0..p.len() as u32).collect::<Vec<_>>());
        for (i, (c, f)) in cells.iter().zip(&free).enumerate() {
            let (vc, vf) = (c.volume.unwrap(), f.volume.unwrap());
            assert!((vc - vf).abs() < 1e-12 * vf, "cell {i}: {vc} {vf}");
            // Facets above rounding, their neighbours as point indices.
            let named = |c: &Cell| {
                let mut v: Vec<u32> = c
                    .facets
                    .iter()
                    .filter(|x| x.area > 1e-9)
                    .map(|x| x.neighbour % p.len() as u32)
                    .collect();
                v.sort_unstable();
                v
            };
            assert_eq!(named(c), named(f), "cell {i}");
        }
        let moved: Vec<Vec3> = p
            .iter()
            .map(|q| cell.shifted(q, [2.0, -3.0, 1.0]))
            .collect();
        for (a, b) in triclinic_cells(&moved, &cell).unwrap().iter().zip(&cells) {
            assert!((a.volume.unwrap() - b.volume.unwrap()).abs() < 1e-12);
        }
    }

    /// Radii from 0 to `largest`, spread so that some spheres are hidden.
    fn radii(n: usize, largest: f64) -> Vec<f64> {
        (0..n)
            .map(|k| largest * ((k as f64 * 0.377_96).fract()))
            .collect()
    }

    /// Laguerre cells: without tilts those of the orthorhombic engine;
    /// equal radii, the Voronoi cells of the same box to the bit.
    #[test]
    fn laguerre_cells_untilted_and_of_equal_radii() {
        let sides = [3.0, 2.5, 2.0];
        let p = in_box(sides);
        let r = radii(p.len(), 0.45);
        let untilted = Triclinic::new(sides, [0.0; 3]).unwrap();
        let ours = triclinic_laguerre_cells(&p, &r, &untilted).unwrap();
        let theirs = crate::voronoi::periodic_laguerre_cells(&p, &r, sides).unwrap();
        assert!(theirs.hidden.iter().any(|&h| h), "some spheres hidden");
        assert_same(&ours, &theirs.cells);
        let tilted = Triclinic::new(sides, [0.6, -0.3, 0.4]).unwrap();
        assert_eq!(
            triclinic_laguerre_cells(&p, &vec![0.3; p.len()], &tilted).unwrap(),
            triclinic_cells(&p, &tilted).unwrap()
        );
    }

    /// Spheres of radii up to 0.58 (the spacing is about 0.46, so some are
    /// hidden) in a sheared box: the cells fill it, the neighbour relation
    /// is symmetric, and cells and hidden spheres are those of the middle
    /// copy of a 3 x 3 x 3 tiling in open space.
    #[test]
    fn laguerre_cells_of_a_sheared_box_tile_it() {
        let (cell, p) = sheared();
        let r = radii(p.len(), 0.585);
        let cells = triclinic_laguerre_cells(&p, &r, &cell).unwrap();
        assert_tiles(&cells, &cell);
        let weights: Vec<f64> = (0..27).flat_map(|_| r.iter().map(|x| x * x)).collect();
        let dt = Delaunay3::regular(tiling(&p, &cell), weights).unwrap();
        let free = Voronoi3::new(&dt).cells(&(0..p.len() as u32).collect::<Vec<_>>());
        let mut hidden = 0;
        for (i, (c, f)) in cells.iter().zip(&free).enumerate() {
            let (vc, vf) = (c.volume.unwrap(), f.volume.unwrap());
            assert!((vc - vf).abs() <= 1e-12 * vf, "cell {i}: {vc} {vf}");
            hidden += (vc == 0.0) as usize;
            assert_eq!(vc == 0.0, dt.is_hidden(i as u32), "cell {i}");
        }
        assert!(hidden > 0, "some spheres hidden");
        assert!(matches!(
            triclinic_laguerre_cells(&p, &vec![-1.0; p.len()], &cell),
            Err(VoronoiError::BadRadius { index: 0, .. })
        ));
    }

    /// fcc given by its primitive (rhombohedral) cell, one point per box:
    /// the cell is the rhombic dodecahedron, of the box's volume, with 12
    /// facets, every one to the point itself (its images).
    #[test]
    fn fcc_in_its_primitive_cell() {
        // a = (1, 0, 0) h, b = (1/2, sqrt 3 / 2, 0) h, c = (1/2, 1/(2 sqrt 3),
        // sqrt(2/3)) h: the primitive vectors of fcc with nearest distance h.
        let s3 = 3f64.sqrt();
        let cell =
            Triclinic::new([1.0, s3 / 2.0, (2.0f64 / 3.0).sqrt()], [0.5, 0.5, 0.5 / s3]).unwrap();
        let cells = triclinic_cells(&[[0.1, 0.2, 0.3]], &cell).unwrap();
        let c = &cells[0];
        assert!((c.volume.unwrap() - cell.volume()).abs() < 1e-12);
        assert_eq!(c.facets.len(), 12);
        assert!(c.facets.iter().all(|f| f.neighbour == 0));
    }
}
