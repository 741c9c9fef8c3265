//! Voronoi cells read off Delaunay triangulations: 3D cells ([`cells`]), cells
//! of a periodic box ([`periodic`]), 2D cells of disks ([`planar`]), and
//! all cells of a large triangulation in flat arrays ([`table`]).

pub mod cells;
pub mod parts;
pub mod periodic;
pub mod planar;
pub mod table;
pub mod tuning;

pub use cells::{Cell, Facet, Voronoi3};
pub use parts::cells_by_parts;
pub use periodic::{periodic_cells, periodic_cells_with, periodic_table, PeriodicCells};
pub use planar::{periodic_planar_cells, planar_cells, planar_cells_with_polygons};
pub use table::{CellRows, CellTable};

/// Why cells could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VoronoiError {
    #[error(transparent)]
    Delaunay(#[from] crate::delaunay::DelaunayError),
    #[error("box side must be finite and positive, got {0}")]
    BadBox(f64),
    #[error(transparent)]
    Planar(#[from] planar::PlanarError),
}
