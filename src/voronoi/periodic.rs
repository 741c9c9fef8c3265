//! Voronoi cells of points in a periodic cube of side L.
//!
//! The points are wrapped into [0, L)^3 and surrounded by ghost images: every
//! periodic image that falls in the padded box [-w, L + w)^3. A cell of the
//! triangulation of points and ghosts whose circumsphere lies inside the padded
//! box is a cell of the periodic Delaunay triangulation: its sphere is empty
//! of the ghosts, and every image that could lie in it is a ghost. So once all
//! cells around an original point pass that test, its Voronoi cell is exactly
//! the periodic one. Points that fail it get a wider margin: the images in the
//! new shell are added to the same triangulation (the perturbed Delaunay
//! triangulation does not depend on insertion order) and only those points are
//! looked at again.

use super::cells::{Cell, Facet, Scratch, Voronoi3};
use super::VoronoiError;
use crate::delaunay::{Delaunay3, DelaunayError};

/// First margin, in mean spacings (L / n^(1/3)): random points' Delaunay
/// spheres rarely reach further than about two spacings.
const FIRST_MARGIN: f64 = 2.5;
/// Conservative slack of the containment test, relative to the margin, to
/// cover rounding of the circumcentres.
const CONTAINMENT_SLACK: f64 = 1e-6;

/// Cells of a periodic point set.
#[derive(Clone, Debug)]
pub struct PeriodicCells {
    /// The points as wrapped into [0, L)^3.
    pub points: Vec<[f64; 3]>,
    pub side: f64,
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
    if !(side.is_finite() && side > 0.0) {
        return Err(VoronoiError::BadBox(side));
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
    let wrapped: Vec<[f64; 3]> = points.iter().map(|p| p.map(|x| wrap(x, side))).collect();
    let spacing = side / (n as f64).cbrt();
    let mut margin = FIRST_MARGIN * spacing;
    let mut origin_of: Vec<u32> = (0..n as u32).collect();
    let first_ghosts = images(&wrapped, side, 0.0, margin, &mut origin_of);
    let mut all = wrapped.clone();
    all.extend_from_slice(&first_ghosts);
    let mut dt = Delaunay3::new(all).map_err(|e| rename(e, &origin_of))?;
    let mut cells: Vec<Option<Cell>> = vec![None; n];
    let mut pending: Vec<u32> = (0..n as u32).collect();
    loop {
        let voronoi = Voronoi3::new(&dt);
        let (lo, hi) = (-margin, side + margin);
        let slack = CONTAINMENT_SLACK * margin;
        let mut scratch = Scratch::default();
        pending.retain(|&i| {
            let mut facets = Vec::new();
            let s = voronoi.visit(i, &mut scratch, |j, area| {
                facets.push(Facet {
                    neighbour: origin_of[j as usize],
                    area,
                })
            });
            let inside =
                (0..3).all(|k| s.sphere_lo[k] >= lo + slack && s.sphere_hi[k] <= hi - slack);
            if inside {
                cells[i as usize] = Some(Cell {
                    volume: s.volume,
                    facets,
                });
            }
            !inside
        });
        if pending.is_empty() {
            break;
        }
        let wider = 2.0 * margin;
        let more = images(&wrapped, side, margin, wider, &mut origin_of);
        dt.extend(&more).map_err(|e| rename(e, &origin_of))?;
        margin = wider;
    }
    Ok(PeriodicCells {
        points: wrapped,
        side,
        cells: cells
            .into_iter()
            .map(|c| c.expect("every cell is complete"))
            .collect(),
        margin,
        ghosts: origin_of.len() - n,
    })
}

/// The images of `points` in the padded box of margin `outer` but not in that
/// of margin `inner`; records the original of each in `origin_of`.
fn images(
    points: &[[f64; 3]],
    side: f64,
    inner: f64,
    outer: f64,
    origin_of: &mut Vec<u32>,
) -> Vec<[f64; 3]> {
    let reach = (outer / side).ceil() as i32;
    let within = |q: &[f64; 3], w: f64| q.iter().all(|&x| x >= -w && x < side + w);
    let mut out = Vec::new();
    for (i, p) in points.iter().enumerate() {
        for a in -reach..=reach {
            for b in -reach..=reach {
                for c in -reach..=reach {
                    if a == 0 && b == 0 && c == 0 {
                        continue;
                    }
                    let q = [
                        p[0] + a as f64 * side,
                        p[1] + b as f64 * side,
                        p[2] + c as f64 * side,
                    ];
                    if within(&q, outer) && !within(&q, inner) {
                        out.push(q);
                        origin_of.push(i as u32);
                    }
                }
            }
        }
    }
    out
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
