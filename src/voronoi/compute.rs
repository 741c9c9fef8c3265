//! One entry point for the cells of a point set: [`compute`] chooses the
//! engine by the dimension, the domain (open space, a periodic box,
//! orthorhombic or tilted) and the radii (Voronoi or Laguerre cells), so
//! that no front end branches on the geometry.

use super::{
    cells_by_parts, laguerre_table, periodic_parallelogram_cells, periodic_table, planar_cells,
    triclinic_cells, triclinic_laguerre_cells, CellRows, Keep, Triclinic, VoronoiError,
};
use crate::geom::predicates::Arithmetic;
use crate::geom::Dim;

/// The points whose cells are asked for, in 2D or 3D.
#[derive(Clone, Debug, PartialEq)]
pub enum Points {
    Planar(Vec<[f64; 2]>),
    Spatial(Vec<[f64; 3]>),
}

impl Points {
    pub fn dim(&self) -> Dim {
        match self {
            Points::Planar(_) => Dim::Two,
            Points::Spatial(_) => Dim::Three,
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Points::Planar(p) => p.len(),
            Points::Spatial(p) => p.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Where the cells are: open space, or a periodic box.
#[derive(Clone, Debug, PartialEq)]
pub enum Domain {
    Free,
    Periodic(PeriodicBox),
}

/// A periodic box as LAMMPS gives it: the sides (two in 2D, three in 3D)
/// and, when tilted, the tilts (2D xy: the parallelogram spanned by
/// (lx, 0) and (xy, ly); 3D xy xz yz: the box spanned by (lx, 0, 0),
/// (xy, ly, 0) and (xz, yz, lz)).
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicBox {
    pub sides: Vec<f64>,
    pub tilts: Option<Vec<f64>>,
}

impl Domain {
    /// The box's sides, if periodic.
    pub fn sides(&self) -> Option<&[f64]> {
        match self {
            Domain::Free => None,
            Domain::Periodic(b) => Some(&b.sides),
        }
    }

    /// The box's tilts, if periodic and tilted.
    pub fn tilts(&self) -> Option<&[f64]> {
        match self {
            Domain::Free => None,
            Domain::Periodic(b) => b.tilts.as_deref(),
        }
    }

    pub fn is_periodic(&self) -> bool {
        matches!(self, Domain::Periodic(_))
    }

    /// The sides of a 3D box.
    pub fn spatial_sides(&self) -> Option<[f64; 3]> {
        self.sides().and_then(|l| l.try_into().ok())
    }
}

/// What [`compute`] is asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct CellsRequest {
    pub points: Points,
    /// The spheres' radii, one per point, for Laguerre (power) cells (3D);
    /// Voronoi cells when None.
    pub radii: Option<Vec<f64>>,
    pub domain: Domain,
    /// What the cells keep of their facets (orthorhombic and free 3D cells;
    /// the others keep everything).
    pub keep: Keep,
    /// How signs are decided (3D Voronoi cells in an untilted domain; the
    /// others always decide exactly).
    pub arithmetic: Arithmetic,
}

impl CellsRequest {
    /// Exact cells of `points` in `domain` keeping `keep`, Voronoi cells
    /// (Laguerre cells with `radii`).
    pub fn new(points: Points, radii: Option<Vec<f64>>, domain: Domain, keep: Keep) -> Self {
        CellsRequest {
            points,
            radii,
            domain,
            keep,
            arithmetic: Arithmetic::Exact,
        }
    }
}

/// The cells [`compute`] returns, one row per point in input order.
pub type Cells = Box<dyn CellRows + Send>;

/// Why a request could not be computed: a request that does not fit
/// together, or the engine's error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CellsError {
    #[error(transparent)]
    Cells(#[from] VoronoiError),
    #[error("a periodic box of {given} sides for points of {dim} coordinates")]
    Sides { given: usize, dim: usize },
    #[error("{given} tilts for a box in {dim}D (2D takes one, 3D three)")]
    Tilts { given: usize, dim: usize },
    #[error("radii are for points of 3 coordinates (spheres)")]
    PlanarRadii,
    #[error("{radii} radii for {points} points")]
    RadiiCount { radii: usize, points: usize },
}

/// The cells `request` asks for; `phase(name)` hears each phase as it ends
/// (the last one "cells", or "periodic cells" in an orthorhombic box).
pub fn compute(request: CellsRequest, phase: &mut dyn FnMut(&str)) -> Result<Cells, CellsError> {
    let CellsRequest {
        points,
        radii,
        domain,
        keep,
        arithmetic,
    } = request;
    let dim = points.dim().count();
    if let Domain::Periodic(b) = &domain {
        if b.sides.len() != dim {
            return Err(CellsError::Sides {
                given: b.sides.len(),
                dim,
            });
        }
        match &b.tilts {
            Some(t) if t.len() != dim * (dim - 1) / 2 => {
                return Err(CellsError::Tilts {
                    given: t.len(),
                    dim,
                })
            }
            _ => {}
        }
    }
    let cells: Cells = match (points, radii) {
        (Points::Planar(_), Some(_)) => return Err(CellsError::PlanarRadii),
        (Points::Planar(p), None) => Box::new(planar(&p, &domain)?),
        (Points::Spatial(p), Some(r)) if r.len() != p.len() => {
            return Err(CellsError::RadiiCount {
                radii: r.len(),
                points: p.len(),
            })
        }
        (Points::Spatial(p), Some(r)) => laguerre(&p, &r, &domain, keep)?,
        (Points::Spatial(p), None) => {
            return voronoi(p, &domain, keep, arithmetic, phase).map_err(CellsError::from)
        }
    };
    phase("cells");
    Ok(cells)
}

/// A 3D box's sides and tilts.
fn spatial(domain: &Domain) -> (Option<[f64; 3]>, Option<[f64; 3]>) {
    let tilts = domain.tilts().and_then(|t| t.try_into().ok());
    (domain.spatial_sides(), tilts)
}

fn planar(points: &[[f64; 2]], domain: &Domain) -> Result<Vec<super::Cell>, VoronoiError> {
    match domain {
        Domain::Free => planar_cells(points),
        Domain::Periodic(b) => {
            let xy = b.tilts.as_ref().map_or(0.0, |t| t[0]);
            periodic_parallelogram_cells(points, [b.sides[0], b.sides[1]], xy)
        }
    }
}

fn laguerre(
    points: &[[f64; 3]],
    radii: &[f64],
    domain: &Domain,
    keep: Keep,
) -> Result<Cells, VoronoiError> {
    Ok(match spatial(domain) {
        (Some(l), Some(t)) => Box::new(triclinic_laguerre_cells(
            points,
            radii,
            &Triclinic::new(l, t)?,
        )?),
        (sides, _) => Box::new(laguerre_table(points, radii, sides, keep)?),
    })
}

fn voronoi(
    points: Vec<[f64; 3]>,
    domain: &Domain,
    keep: Keep,
    arithmetic: Arithmetic,
    phase: &mut dyn FnMut(&str),
) -> Result<Cells, VoronoiError> {
    let cells: Cells = match spatial(domain) {
        (Some(l), Some(t)) => Box::new(triclinic_cells(&points, &Triclinic::new(l, t)?)?),
        (Some(l), None) => {
            let table = periodic_table(points, l, arithmetic, keep)?;
            phase("periodic cells");
            return Ok(Box::new(table));
        }
        (None, _) => Box::new(cells_by_parts(points, arithmetic, keep, phase)?),
    };
    phase("cells");
    Ok(cells)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Cubic;

    fn volumes(cells: &Cells) -> Vec<Option<f64>> {
        (0..cells.len())
            .map(|i| cells.row(i, &mut |_, _| {}))
            .collect()
    }

    fn request(points: Points, radii: Option<Vec<f64>>, domain: Domain) -> CellsRequest {
        CellsRequest::new(points, radii, domain, Keep::Neighbours)
    }

    fn periodic(sides: &[f64], tilts: Option<&[f64]>) -> Domain {
        Domain::Periodic(PeriodicBox {
            sides: sides.to_vec(),
            tilts: tilts.map(<[f64]>::to_vec),
        })
    }

    #[test]
    fn each_domain_gives_the_engines_cells() {
        let points = Cubic::BodyCentred.block(3, 1.0);
        let n = points.len();
        let side = [3.0; 3];
        let mut phases = Vec::new();
        let mut heard = |p: &str| phases.push(p.to_string());
        let boxed = compute(
            request(Points::Spatial(points.clone()), None, periodic(&side, None)),
            &mut heard,
        )
        .unwrap();
        let engine = periodic_table(points.clone(), side, Arithmetic::Exact, Keep::Neighbours);
        let engine: Cells = Box::new(engine.unwrap());
        assert_eq!(volumes(&boxed), volumes(&engine));
        assert_eq!(phases.last().map(String::as_str), Some("periodic cells"));
        // A box with zero tilts is the triclinic engine's, bit for bit.
        let tilted = compute(
            request(
                Points::Spatial(points.clone()),
                None,
                periodic(&side, Some(&[0.0; 3])),
            ),
            &mut |_| {},
        )
        .unwrap();
        let engine = triclinic_cells(&points, &Triclinic::new(side, [0.0; 3]).unwrap()).unwrap();
        assert_eq!(volumes(&tilted), volumes(&(Box::new(engine) as Cells)));
        // Equal radii give the Voronoi cells' volumes (to rounding).
        let radii = Some(vec![0.3; n]);
        let laguerre = compute(
            request(
                Points::Spatial(points.clone()),
                radii,
                periodic(&side, None),
            ),
            &mut |_| {},
        )
        .unwrap();
        for (a, b) in volumes(&laguerre).iter().zip(volumes(&boxed)) {
            assert!((a.unwrap() - b.unwrap()).abs() < 1e-12);
        }
        let planar = crate::lattice::square_grid(4, 0.75);
        let square = compute(
            request(
                Points::Planar(planar.clone()),
                None,
                periodic(&[3.0, 3.0], Some(&[0.5])),
            ),
            &mut |_| {},
        );
        let engine = periodic_parallelogram_cells(&planar, [3.0, 3.0], 0.5);
        match (square, engine) {
            (Ok(c), Ok(e)) => assert_eq!(volumes(&c), volumes(&(Box::new(e) as Cells))),
            (Err(CellsError::Cells(c)), Err(e)) => assert_eq!(c, e),
            (c, e) => panic!("compute {:?}, engine {e:?}", c.err()),
        }
    }

    #[test]
    fn requests_that_do_not_fit_are_refused() {
        let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        let refused = |r: CellsRequest| compute(r, &mut |_| {}).err();
        assert_eq!(
            refused(request(
                Points::Spatial(points.clone()),
                None,
                periodic(&[1.0, 2.0], None)
            )),
            Some(CellsError::Sides { given: 2, dim: 3 })
        );
        assert_eq!(
            refused(request(
                Points::Spatial(points.clone()),
                None,
                periodic(&[1.0; 3], Some(&[0.1]))
            )),
            Some(CellsError::Tilts { given: 1, dim: 3 })
        );
        assert_eq!(
            refused(request(
                Points::Spatial(points),
                Some(vec![0.1]),
                Domain::Free
            )),
            Some(CellsError::RadiiCount {
                radii: 1,
                points: 2
            })
        );
        assert_eq!(
            refused(request(
                Points::Planar(vec![[0.0; 2]]),
                Some(vec![0.1]),
                Domain::Free
            )),
            Some(CellsError::PlanarRadii)
        );
    }
}
