//! Voronoi cells read off Delaunay triangulations: 3D cells ([`cells`]), cells
//! of a periodic box ([`periodic`]), 2D cells of disks ([`planar`]), and
//! all cells of a large triangulation in flat arrays ([`table`]); Laguerre
//! cells of spheres of unequal sizes ([`laguerre`]).

pub mod cells;
pub mod compute;
pub mod laguerre;
mod packed;
pub mod parts;
pub mod periodic;
pub mod planar;
pub mod table;
pub mod triclinic;
pub mod tuning;

pub use cells::{Cell, Facet, Voronoi3};
pub use compute::{compute, Cells, CellsError, CellsRequest, Domain, PeriodicBox, Points};
pub use laguerre::{laguerre_cells, laguerre_table, periodic_laguerre_cells, LaguerreCells};
pub use parts::cells_by_parts;
pub use periodic::{periodic_cells, periodic_cells_with, periodic_table, PeriodicCells};
pub use planar::{
    periodic_parallelogram_cells, periodic_planar_cells, planar_cells, planar_cells_with_polygons,
};
pub use table::{CellRows, CellTable, Keep};
pub use triclinic::{triclinic_cells, triclinic_laguerre_cells, Triclinic};

use crate::delaunay::{describe_problem, DelaunayError};
use crate::geom::predicates::CoordinateProblem;
use planar::PlanarError;

/// Why cells could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VoronoiError {
    #[error(transparent)]
    Delaunay(#[from] crate::delaunay::DelaunayError),
    #[error("box side must be finite and positive, got {0}")]
    BadBox(f64),
    #[error("box side {0:e} is outside [2^-142, 2^196], where the exact predicates hold for the box and its images; rescale the coordinates")]
    BoxOutOfRange(f64),
    #[error("sphere {index} has the radius {radius}: radii must be finite and not negative")]
    BadRadius { index: usize, radius: f64 },
    #[error(transparent)]
    Planar(#[from] planar::PlanarError),
    #[error("the periodic box's smallest width {width} is not more than twice the reach {reach} of the pairs analysed (diameters): a sphere could touch two images of one neighbour, which minimum images cannot tell apart; analyse the sample repeated into a larger box")]
    BoxTooSmall { width: f64, reach: f64 },
    #[error("the cell of point {index} meets its own image or two images of one neighbour, so minimum images cannot give its bonds; analyse the sample repeated into a larger box")]
    ImagesInCell { index: usize },
}

/// Checks a periodic box's side (or a tilt, `tilt`: any finite value)
/// before any work: the side finite, positive and in the range where the
/// box and its images stay exact for the predicates.
pub fn check_box_length(x: f64, tilt: bool) -> Result<(), VoronoiError> {
    use crate::geom::predicates::{MAX_COORDINATE, MIN_COORDINATE};
    if !x.is_finite() || (!tilt && x <= 0.0) {
        return Err(VoronoiError::BadBox(x));
    }
    // Images reach a few boxes out: 2^5 of headroom below the top.
    let too_large = x.abs() > MAX_COORDINATE / 32.0;
    if too_large || (!tilt && x < MIN_COORDINATE) {
        return Err(VoronoiError::BoxOutOfRange(x));
    }
    Ok(())
}

impl VoronoiError {
    /// An error of the cell engine told in the input's terms: `place(i)` says
    /// where point i is in the input (its line and text, in the file's own
    /// numbers, not the coordinates the engine worked on).
    pub fn explain(&self, periodic: bool, place: &dyn Fn(usize) -> String) -> String {
        let same = |first: usize, second: usize| {
            format!(
                "{} and {} are the same point{}",
                place(first),
                place(second),
                if periodic { " in the periodic box" } else { "" }
            )
        };
        let bad = |index: usize, problem: CoordinateProblem| {
            format!(
                "{}: {}{}",
                place(index),
                describe_problem(problem),
                if periodic {
                    ", once wrapped into the periodic box (is the box right?)"
                } else {
                    ""
                }
            )
        };
        match self {
            VoronoiError::Delaunay(DelaunayError::Duplicate { first, second, .. })
            | VoronoiError::Planar(PlanarError::Duplicate { first, second, .. }) => {
                same(*first, *second)
            }
            VoronoiError::Delaunay(DelaunayError::BadCoordinate { index, problem, .. })
            | VoronoiError::Planar(PlanarError::BadCoordinate { index, problem, .. }) => {
                bad(*index, *problem)
            }
            VoronoiError::ImagesInCell { index } => format!(
                "{}: its cell meets its own image or two images of one neighbour, so minimum images cannot give its bonds: the box is too small for its spheres; analyse the sample repeated into a larger box",
                place(*index)
            ),
            other => other.to_string(),
        }
    }
}

/// Test helper: every facet of cell i to cell j is matched by one of cell j
/// to cell i.
#[cfg(test)]
pub(crate) fn assert_symmetric(cells: &[Cell]) {
    for (i, c) in cells.iter().enumerate() {
        for f in &c.facets {
            assert!(
                cells[f.neighbour as usize]
                    .facets
                    .iter()
                    .any(|g| g.neighbour == i as u32),
                "cell {i} meets {} but not the other way",
                f.neighbour
            );
        }
    }
}
