//! Whether minimum images tell a periodic sample's contacts and Voronoi
//! bonds. The analysis finds a pair's vector by the minimum image, which is
//! that pair's own only when one image of the neighbour is in reach: in a
//! box too small for its spheres a sphere touches two images of one
//! neighbour, or its cell meets its own image, and the numbers would be
//! wrong without a sign. Such boxes are refused instead.

use crate::geom::neighbours::Boundary;
use crate::geom::vector::{norm2, Vec3};
use crate::voronoi::{Cell, VoronoiError};

/// Refuses a box whose smallest width is not more than twice `reach`, the
/// farthest a pair is looked for (contacts at the widest tolerance).
pub fn check_reach(boundary: &Boundary, reach: f64) -> Result<(), VoronoiError> {
    let Some(widths) = boundary.widths() else {
        return Ok(());
    };
    let width = widths.into_iter().fold(f64::INFINITY, f64::min);
    if width <= 2.0 * reach {
        return Err(VoronoiError::BoxTooSmall { width, reach });
    }
    Ok(())
}

/// Refuses a cell whose bonds minimum images cannot give: one with a facet
/// to its own image or two facets to one neighbour, or one whose facets'
/// pyramids, taken at the minimum images' distances, do not make up its
/// volume (a facet then belongs to a farther image). `cells[k]` is the cell
/// of sphere `which[k]`; `radii` are the Laguerre weights' radii (empty:
/// Voronoi cells).
pub fn check_cells(
    cells: &[Cell],
    which: &[usize],
    positions: &[Vec3],
    radii: &[f64],
    boundary: &Boundary,
) -> Result<(), VoronoiError> {
    let r2 = |i: usize| radii.get(i).map_or(0.0, |r| r * r);
    for (cell, &i) in cells.iter().zip(which) {
        let ambiguous = || Err(VoronoiError::ImagesInCell { index: i });
        let mut seen: Vec<u32> = cell.facets.iter().map(|f| f.neighbour).collect();
        seen.sort_unstable();
        if seen.windows(2).any(|w| w[0] == w[1]) || seen.binary_search(&(i as u32)).is_ok() {
            return ambiguous();
        }
        let Some(volume) = cell.volume else { continue };
        // The signed distance from sphere i to its facet with j is
        // (d^2 + r_i^2 - r_j^2) / 2d (the radical plane; d / 2 for Voronoi).
        let pyramids: f64 = cell
            .facets
            .iter()
            .map(|f| {
                let j = f.neighbour as usize;
                let d = norm2(&boundary.min_image(&positions[i], &positions[j])).sqrt();
                f.area * (d * d + r2(i) - r2(j)) / (2.0 * d) / 3.0
            })
            .sum();
        // Rounding of a cell's volume and areas is far below this.
        if (pyramids - volume).abs() > 1e-9 * volume {
            return ambiguous();
        }
    }
    Ok(())
}
