//! Voronoi cells of points in a periodic box of sides L = (Lx, Ly, Lz).
//!
//! The points are wrapped into [0, L) and surrounded by ghost images: every
//! periodic image that falls in the padded box [-w, L + w). A cell of the
//! triangulation of points and ghosts whose circumsphere lies inside the padded
//! box is a cell of the periodic Delaunay triangulation: its sphere is empty
//! of the ghosts, and every image that could lie in it is a ghost. So once all
//! cells around an original point pass that test, its Voronoi cell is exactly
//! the periodic one. Points that fail it get a wider margin: the images in the
//! new shell are added to the same triangulation (the perturbed Delaunay
//! triangulation does not depend on insertion order) and only those points are
//! looked at again.

use super::cells::{Cell, Facet, Voronoi3};
use super::VoronoiError;
use crate::delaunay::{Delaunay3, DelaunayError};
use crate::geom::predicates::Arithmetic;

/// First margin, in mean spacings ((V / n)^(1/3)): random points' Delaunay
/// spheres rarely reach further than about two spacings.
const FIRST_MARGIN: f64 = 2.5;
/// Conservative slack of the containment test, relative to the margin, to
/// cover rounding of the circumcentres.
const CONTAINMENT_SLACK: f64 = 1e-6;
/// When a ghost coordinate p + kL had to be rounded, the ghosts are not exact
/// translates and a facet that is zero in the true periodic set can come out
/// with an area of the order of the rounding (about 1e-16 of the cell's
/// facets). Such facets, below this fraction of the cell's largest facet, are
/// dropped. With exact translates (e.g. L and the coordinates on a binary
/// grid) the exact rule of the open case alone decides.
const ROUNDED_GHOST_AREA: f64 = 1e-12;

/// Cells of a periodic point set.
#[derive(Clone, Debug)]
pub struct PeriodicCells {
    /// The points as wrapped into the box.
    pub points: Vec<[f64; 3]>,
    pub sides: [f64; 3],
    /// Cells of the points; facets name the original index of the neighbour.
    pub cells: Vec<Cell>,
    /// Final margin of ghost images around the box.
    pub margin: f64,
    /// Ghost images in the final triangulation.
    pub ghosts: usize,
}

/// Wraps `x` into [0, side).
pub fn wrap(x: f64, side: f64) -> f64 {
    let w = x.rem_euclid(side);
    if w >= side {
        0.0
    } else {
        w
    }
}

/// The periodic Voronoi cells of `points` in the cube [0, side)^3.
pub fn periodic_cells(points: &[[f64; 3]], side: f64) -> Result<PeriodicCells, VoronoiError> {
    periodic_cells_with(points, [side; 3], Arithmetic::Exact)
}

/// The periodic Voronoi cells of `points` in the box [0, sides), on the
/// signs of the chosen arithmetic.
pub fn periodic_cells_with(
    points: &[[f64; 3]],
    sides: [f64; 3],
    arithmetic: Arithmetic,
) -> Result<PeriodicCells, VoronoiError> {
    if let Some(&bad) = sides.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(VoronoiError::BadBox(bad));
    }
    let n = points.len();
    if n == 0 {
        return Err(DelaunayError::TooFewPoints(0).into());
    }
    for (i, p) in points.iter().enumerate() {
        if p.iter().any(|x| !x.is_finite()) {
            return Err(DelaunayError::BadCoordinate {
                index: i,
                coords: *p,
                problem: crate::geom::predicates::CoordinateProblem::NotFinite,
            }
            .into());
        }
    }
    let wrapped: Vec<[f64; 3]> = points
        .iter()
        .map(|p| [0, 1, 2].map(|k| wrap(p[k], sides[k])))
        .collect();
    let spacing = (sides[0] * sides[1] * sides[2] / n as f64).cbrt();
    let mut margin = FIRST_MARGIN * spacing;
    let mut origin_of: Vec<u32> = (0..n as u32).collect();
    let mut rounded = false;
    let first_ghosts = images(&wrapped, sides, 0.0, margin, &mut origin_of, &mut rounded);
    let mut all = wrapped.clone();
    all.extend_from_slice(&first_ghosts);
    let mut dt = Delaunay3::with_arithmetic(all, arithmetic).map_err(|e| rename(e, &origin_of))?;
    let mut cells: Vec<Option<Cell>> = vec![None; n];
    let mut pending: Vec<u32> = (0..n as u32).collect();
    loop {
        let voronoi = Voronoi3::new(&dt);
        let slack = CONTAINMENT_SLACK * margin;
        // Each pending cell, when complete (its stars' spheres inside the
        // padded box), computed in parallel.
        let complete: Vec<Option<Cell>> = voronoi.each_local(&pending, |i, scratch| {
            let mut facets = Vec::new();
            let s = voronoi.visit(i, scratch, |j, area| {
                facets.push(Facet {
                    neighbour: origin_of[j as usize],
                    area,
                })
            });
            let inside = (0..3).all(|k| {
                s.sphere_lo[k] >= -margin + slack && s.sphere_hi[k] <= sides[k] + margin - slack
            });
            inside.then(|| {
                if rounded {
                    let largest = facets.iter().map(|f| f.area).fold(0.0, f64::max);
                    facets.retain(|f| f.area > ROUNDED_GHOST_AREA * largest);
                }
                Cell {
                    volume: s.volume,
                    facets,
                }
            })
        });
        for (&i, cell) in pending.iter().zip(complete) {
            cells[i as usize] = cell;
        }
        pending.retain(|&i| cells[i as usize].is_none());
        if pending.is_empty() {
            break;
        }
        let wider = 2.0 * margin;
        let more = images(&wrapped, sides, margin, wider, &mut origin_of, &mut rounded);
        dt.extend(&more).map_err(|e| rename(e, &origin_of))?;
        margin = wider;
    }
    Ok(PeriodicCells {
        points: wrapped,
        sides,
        cells: cells
            .into_iter()
            .map(|c| c.expect("every cell is complete"))
            .collect(),
        margin,
        ghosts: origin_of.len() - n,
    })
}

/// The images of `points` in the padded box of margin `outer` but not in that
/// of margin `inner`; records the original of each in `origin_of`, and sets
/// `rounded` when an image coordinate is not the exact translate.
fn images(
    points: &[[f64; 3]],
    sides: [f64; 3],
    inner: f64,
    outer: f64,
    origin_of: &mut Vec<u32>,
    rounded: &mut bool,
) -> Vec<[f64; 3]> {
    let reach = sides.map(|s| (outer / s).ceil() as i32);
    let within = |q: &[f64; 3], w: f64| (0..3).all(|k| q[k] >= -w && q[k] < sides[k] + w);
    let mut out = Vec::new();
    for (i, p) in points.iter().enumerate() {
        for a in -reach[0]..=reach[0] {
            for b in -reach[1]..=reach[1] {
                for c in -reach[2]..=reach[2] {
                    if a == 0 && b == 0 && c == 0 {
                        continue;
                    }
                    let shifts = [a, b, c];
                    let q = [0, 1, 2].map(|k| p[k] + shifts[k] as f64 * sides[k]);
                    if within(&q, outer) && !within(&q, inner) {
                        for k in 0..3 {
                            *rounded |= !exact_translate(p[k], shifts[k], sides[k], q[k]);
                        }
                        out.push(q);
                        origin_of.push(i as u32);
                    }
                }
            }
        }
    }
    out
}

/// Whether `sum`, the float result of x + k·side, is exact.
fn exact_translate(x: f64, k: i32, side: f64, sum: f64) -> bool {
    let shift = k as f64 * side;
    // The product's rounding error by fma, the sum's by Knuth's two-sum.
    let product_error = (k as f64).mul_add(side, -shift);
    let b = sum - x;
    let sum_error = (x - (sum - b)) + (shift - b);
    product_error == 0.0 && sum_error == 0.0
}

/// Names original points, not ghosts, in an error.
fn rename(e: DelaunayError, origin_of: &[u32]) -> VoronoiError {
    match e {
        DelaunayError::Duplicate { first, second, at } => {
            let (a, b) = (origin_of[first] as usize, origin_of[second] as usize);
            DelaunayError::Duplicate {
                first: a.min(b),
                second: a.max(b),
                at,
            }
            .into()
        }
        DelaunayError::BadCoordinate {
            index,
            coords,
            problem,
        } => DelaunayError::BadCoordinate {
            index: origin_of[index] as usize,
            coords,
            problem,
        }
        .into(),
        other => other.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translates_on_a_binary_grid_are_exact() {
        assert!(exact_translate(0.25, 1, 4.0, 4.25));
        assert!(exact_translate(3.5, -2, 4.0, -4.5));
        let side = 3.899653203169012;
        let x = 0.5 * side;
        assert!(!exact_translate(x, 1, side, x + side) || (x + side) - side == x);
        // 1e-17 + 1 rounds to 1.
        assert!(!exact_translate(1e-17, 1, 1.0, 1e-17 + 1.0));
    }

    #[test]
    fn rounded_ghosts_leave_no_one_sided_facet() {
        let side = 3.899653203169012;
        let points: Vec<[f64; 3]> = [
            [0.0, 0.0, 0.0],
            [0.0, 0.5, 0.0],
            [0.5, 0.0, 0.0],
            [0.5, 0.0, 0.5],
            [0.5, 0.5, 0.0],
        ]
        .iter()
        .map(|p| p.map(|x| x * side))
        .collect();
        let result = periodic_cells(&points, side).unwrap();
        let facets: usize = result.cells.iter().map(|c| c.facets.len()).sum();
        assert_eq!(facets % 2, 0);
        assert!(result
            .cells
            .iter()
            .all(|c| c.facets.iter().all(|f| f.area > 1e-9)));
    }
}
