//! 2D Voronoi cells of disks, from `spade`'s Delaunay triangulation.
//!
//! The cell of vertex v is the polygon of the circumcentres of the triangles
//! around it, in counter-clockwise order; it is unbounded when v is on the
//! hull. The edge of the cell facing neighbour w joins the circumcentres of
//! the two triangles beside the Delaunay edge (v, w); it has zero length
//! exactly when the four points are cocircular (the exact in-circle test, run
//! when the computed length is tiny), and then w is not a neighbour.

use super::tuning::EXACT_CHECK_BELOW;
use super::{Cell, Facet, VoronoiError};
use crate::delaunay::describe_problem;
use crate::geom::circumcentre::circumcentre2;
use crate::geom::predicates::{check_coordinate, incircle, lexicographic, CoordinateProblem, Sign};
use spade::handles::{DirectedEdgeHandle, FaceHandle, PossiblyOuterTag};
use spade::{DelaunayTriangulation, Point2, Triangulation};

type Dt = DelaunayTriangulation<Point2<f64>>;
type Face<'a> = FaceHandle<'a, PossiblyOuterTag, Point2<f64>, (), (), ()>;
type Edge<'a> = DirectedEdgeHandle<'a, Point2<f64>, (), (), ()>;

/// The Voronoi cells of `points` in the plane.
/// A cell's `volume` is its area, a facet's `area` the length of the edge.
pub fn planar_cells(points: &[[f64; 2]]) -> Result<Vec<Cell>, VoronoiError> {
    Ok(planar_cells_with_polygons(points)?
        .into_iter()
        .map(|(c, _)| c)
        .collect())
}

/// Why 2D cells could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanarError {
    #[error("2D cells need at least 3 points, got {0}")]
    TooFewPoints(usize),
    #[error("all {0} points lie on one line: no 2D cells exist")]
    Collinear(usize),
    #[error("points {first} and {second} are duplicates (both at {at:?})")]
    Duplicate {
        first: usize,
        second: usize,
        at: [f64; 2],
    },
    #[error("point {index} has {}: {coords:?}", describe_problem(*problem))]
    BadCoordinate {
        index: usize,
        coords: [f64; 2],
        problem: CoordinateProblem,
    },
    #[error("the 2D triangulation (spade) refused a point: {0}")]
    Spade(spade::InsertionError),
}

/// A cell's polygon: its vertices counter-clockwise.
pub type Polygon = Vec<[f64; 2]>;

/// The cells of `points` with their polygons (`None` when unbounded), for
/// drawing.
pub fn planar_cells_with_polygons(
    points: &[[f64; 2]],
) -> Result<Vec<(Cell, Option<Polygon>)>, VoronoiError> {
    check(points)?;
    let input: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let dt = Dt::bulk_load_stable(input).map_err(PlanarError::Spade)?;
    if dt.num_inner_faces() == 0 {
        return Err(PlanarError::Collinear(points.len()).into());
    }
    Ok(dt.vertices().map(|v| cell(v.out_edges())).collect())
}

/// The Voronoi cells of `points` (disks) in the periodic rectangle
/// [0, lx) x [0, ly); see [`periodic_parallelogram_cells`], of which it is
/// the case without tilt.
pub fn periodic_planar_cells(
    points: &[[f64; 2]],
    sides: [f64; 2],
) -> Result<Vec<Cell>, VoronoiError> {
    periodic_parallelogram_cells(points, sides, 0.0)
}

/// The Voronoi cells of `points` (disks) in the periodic parallelogram
/// spanned by a = (lx, 0) and b = (xy, ly) (LAMMPS's 2D box with tilt xy;
/// xy = 0 is the rectangle [0, lx) x [0, ly)): points are wrapped into it
/// (0 <= y < ly, 0 <= x - y xy / ly < lx), and the images p + i a + j b
/// within a margin of it are triangulated with them. An image is taken
/// when it lies within `margin` of the box's two pairs of parallel edges
/// (a parallelogram around the box that holds every point within `margin`
/// of it). A cell is complete when every point that could cut it is there:
/// its farthest vertex is at r from its point, so only points within 2 r
/// matter; while some cell has 2 r above the margin, the margin is doubled.
/// Neighbours are numbered by the original points (a cell may meet two
/// images of one point).
pub fn periodic_parallelogram_cells(
    points: &[[f64; 2]],
    sides: [f64; 2],
    xy: f64,
) -> Result<Vec<Cell>, VoronoiError> {
    for &side in &sides {
        super::check_box_length(side, false)?;
    }
    super::check_box_length(xy, true)?;
    let [lx, ly] = sides;
    // s, the coordinate along a: x less the tilt's share at height y.
    let along = |q: &[f64; 2]| q[0] - q[1] * xy / ly;
    let wrapped: Vec<[f64; 2]> = points
        .iter()
        .map(|p| {
            let y = super::periodic::wrap(p[1], ly);
            let x = p[0] - ((p[1] - y) / ly).round() * xy;
            let s = along(&[x, y]);
            [super::periodic::wrap(s, lx) + (x - s), y]
        })
        .collect();
    check(&wrapped)?;
    let n = wrapped.len();
    // The distance from an edge parallel to b, per unit of s.
    let slant = xy.hypot(ly) / ly;
    // A first margin of three mean spacings: enough for random points.
    let mut margin = 3.0 * (lx * ly / n as f64).sqrt();
    loop {
        let mut all = wrapped.clone();
        let mut origin: Vec<u32> = (0..n as u32).collect();
        let wide = margin * slant;
        let reach = [(wide / lx).ceil() as i64, (margin / ly).ceil() as i64];
        for (i, p) in wrapped.iter().enumerate() {
            for a in -reach[0]..=reach[0] {
                for b in -reach[1]..=reach[1] {
                    if a == 0 && b == 0 {
                        continue;
                    }
                    let q = [p[0] + a as f64 * lx + b as f64 * xy, p[1] + b as f64 * ly];
                    let s = along(&q);
                    let inside =
                        s >= -wide && s < lx + wide && q[1] >= -margin && q[1] < ly + margin;
                    if inside {
                        all.push(q);
                        origin.push(i as u32);
                    }
                }
            }
        }
        let input: Vec<Point2<f64>> = all.iter().map(|p| Point2::new(p[0], p[1])).collect();
        let dt = Dt::bulk_load_stable(input).map_err(PlanarError::Spade)?;
        let mut cells = Vec::with_capacity(n);
        let mut complete = true;
        for v in dt.vertices().take(n) {
            let (mut c, polygon) = cell(v.out_edges());
            let p = wrapped[v.index()];
            let reach = polygon.as_ref().map_or(f64::INFINITY, |poly| {
                poly.iter()
                    .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
                    .fold(0.0, f64::max)
            });
            if !(2.0 * reach <= margin) {
                complete = false;
                break;
            }
            for f in &mut c.facets {
                f.neighbour = origin[f.neighbour as usize];
            }
            cells.push(c);
        }
        if complete {
            return Ok(cells);
        }
        margin *= 2.0;
    }
}

/// A cell and, when bounded, its polygon.
fn cell<'a>(out_edges: impl Iterator<Item = Edge<'a>>) -> (Cell, Option<Vec<[f64; 2]>>) {
    let mut facets = Vec::new();
    let mut centres: Vec<[f64; 2]> = Vec::new();
    let mut bounded = true;
    let mut origin = [0.0; 2];
    for e in out_edges {
        let [from, to] = e.positions();
        origin = [from.x, from.y];
        let (left, right) = (e.face(), e.rev().face());
        match (circumcentre(left), circumcentre(right)) {
            (Some(a), Some(b)) => {
                centres.push(a);
                let length = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                let scale = (to.x - from.x).powi(2) + (to.y - from.y).powi(2);
                // Two distinct endpoints make a positive length: exactly
                // when the four points are not cocircular.
                let positive =
                    length * length > EXACT_CHECK_BELOW * scale || !cocircular(left, right);
                if positive {
                    facets.push(Facet {
                        neighbour: e.to().index() as u32,
                        area: length,
                    });
                }
            }
            (a, _) => {
                bounded = false;
                if let Some(a) = a {
                    centres.push(a);
                }
                facets.push(Facet {
                    neighbour: e.to().index() as u32,
                    area: f64::INFINITY,
                });
            }
        }
    }
    let area = bounded.then(|| {
        // Shoelace, relative to the vertex for precision.
        let n = centres.len();
        let mut twice = 0.0;
        for k in 0..n {
            let (a, b) = (centres[k], centres[(k + 1) % n]);
            twice +=
                (a[0] - origin[0]) * (b[1] - origin[1]) - (b[0] - origin[0]) * (a[1] - origin[1]);
        }
        0.5 * twice.abs()
    });
    let polygon = bounded.then_some(centres);
    (
        Cell {
            volume: area,
            facets,
        },
        polygon,
    )
}

fn xy(p: Point2<f64>) -> [f64; 2] {
    [p.x, p.y]
}

/// Circumcentre of an inner face; `None` for the outer face.
fn circumcentre(face: Face) -> Option<[f64; 2]> {
    let [a, b, c] = face.as_inner()?.positions().map(xy);
    Some(circumcentre2(&a, &b, &c))
}

/// Exact: whether the two triangles beside an edge are cocircular.
fn cocircular(left: Face, right: Face) -> bool {
    let (l, r) = (left.as_inner().unwrap(), right.as_inner().unwrap());
    let [a, b, c] = l.positions().map(xy);
    let far = r
        .positions()
        .map(xy)
        .into_iter()
        .find(|p| p != &a && p != &b && p != &c)
        .unwrap();
    incircle(&a, &b, &c, &far) == Sign::Zero
}

/// Coordinates in range, at least three points, no duplicates.
fn check(points: &[[f64; 2]]) -> Result<(), VoronoiError> {
    if points.len() < 3 {
        return Err(PlanarError::TooFewPoints(points.len()).into());
    }
    for (i, p) in points.iter().enumerate() {
        if let Some(problem) = p.iter().find_map(|&x| check_coordinate(x).err()) {
            return Err(PlanarError::BadCoordinate {
                index: i,
                coords: *p,
                problem,
            }
            .into());
        }
    }
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_unstable_by(|&a, &b| lexicographic(&points[a], &points[b]).then(a.cmp(&b)));
    for w in order.windows(2) {
        if points[w[0]] == points[w[1]] {
            return Err(PlanarError::Duplicate {
                first: w[0].min(w[1]),
                second: w[0].max(w[1]),
                at: points[w[0]],
            }
            .into());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 x 5 grid: the inner cells are unit squares with four edge
    /// neighbours (the diagonal ones touch at a corner only, a zero-length
    /// edge), the border cells are unbounded; collinear input is refused.
    #[test]
    fn cells_of_a_square_grid() {
        let grid: Vec<[f64; 2]> = (0..25).map(|k| [(k / 5) as f64, (k % 5) as f64]).collect();
        let cells = planar_cells(&grid).unwrap();
        for (k, c) in cells.iter().enumerate() {
            let (x, y) = (k / 5, k % 5);
            let inner = (1..4).contains(&x) && (1..4).contains(&y);
            assert_eq!(c.volume.is_some(), inner, "cell {k}");
            if inner {
                assert!((c.volume.unwrap() - 1.0).abs() < 1e-15);
                let mut n: Vec<u32> = c.facets.iter().map(|f| f.neighbour).collect();
                n.sort_unstable();
                let k = k as u32;
                assert_eq!(n, vec![k - 5, k - 1, k + 1, k + 5], "cell {k}");
                assert!(c.facets.iter().all(|f| (f.area - 1.0).abs() < 1e-15));
            }
        }
        assert!(planar_cells(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).is_err());
    }

    /// Periodic cells: a square lattice (unit squares, four neighbours,
    /// the diagonal images meeting at corners only), a triangular lattice
    /// (hexagons of area sqrt(3)/2, six neighbours), and random points,
    /// whose cells fill the box and equal those of the middle copy of the
    /// points tiled three by three in the plane.
    #[test]
    fn periodic_cells_in_a_rectangle() {
        let square: Vec<[f64; 2]> = (0..20).map(|k| [(k % 4) as f64, (k / 4) as f64]).collect();
        for c in periodic_planar_cells(&square, [4.0, 5.0]).unwrap() {
            assert!((c.volume.unwrap() - 1.0).abs() < 1e-14);
            assert_eq!(c.facets.len(), 4);
        }
        let h = 3f64.sqrt() / 2.0;
        let triangular: Vec<[f64; 2]> = (0..30)
            .map(|k| {
                let (i, j) = (k % 5, k / 5);
                [i as f64 + 0.5 * (j % 2) as f64, j as f64 * h]
            })
            .collect();
        for c in periodic_planar_cells(&triangular, [5.0, 6.0 * h]).unwrap() {
            assert!((c.volume.unwrap() - h).abs() < 1e-13, "{:?}", c.volume);
            assert_eq!(c.facets.len(), 6);
        }
        tiles_the_plane(3.0, 2.0, 0.0);
    }

    /// 40 random points in the periodic parallelogram spanned by (lx, 0)
    /// and (xy, ly): the cells fill it, the neighbour relation is symmetric,
    /// and the cells are those of the middle copy of a 3 x 3 tiling by the
    /// lattice vectors, computed in the free plane; points given outside
    /// the box are wrapped by whole lattice vectors.
    fn tiles_the_plane(lx: f64, ly: f64, xy: f64) {
        let random: Vec<[f64; 2]> = (0..40)
            .map(|k| {
                let t = k as f64;
                let (u, v) = ((t * 0.618_034).fract(), (t * 0.414_214 + 0.1).fract());
                [u * lx + v * xy, v * ly]
            })
            .collect();
        let cells = periodic_parallelogram_cells(&random, [lx, ly], xy).unwrap();
        let total: f64 = cells.iter().map(|c| c.volume.unwrap()).sum();
        assert!((total - lx * ly).abs() < 1e-12 * lx * ly, "{total}");
        crate::voronoi::assert_symmetric(&cells);
        let shifted: Vec<[f64; 2]> = random
            .iter()
            .map(|p| [p[0] - 2.0 * lx + 3.0 * xy, p[1] + 3.0 * ly])
            .collect();
        let again = periodic_parallelogram_cells(&shifted, [lx, ly], xy).unwrap();
        for (c, d) in cells.iter().zip(&again) {
            assert!((c.volume.unwrap() - d.volume.unwrap()).abs() < 1e-12);
        }
        let mut tiled = random.clone();
        for a in -1..=1 {
            for b in -1..=1 {
                if (a, b) != (0, 0) {
                    tiled.extend(
                        random
                            .iter()
                            .map(|p| [p[0] + a as f64 * lx + b as f64 * xy, p[1] + b as f64 * ly]),
                    );
                }
            }
        }
        let free = planar_cells(&tiled).unwrap();
        for (i, c) in cells.iter().enumerate() {
            let f = &free[i];
            assert!(
                (c.volume.unwrap() - f.volume.unwrap()).abs() < 1e-12,
                "cell {i}"
            );
            let mut a: Vec<u32> = c.facets.iter().map(|x| x.neighbour).collect();
            let mut b: Vec<u32> = f.facets.iter().map(|x| x.neighbour % 40).collect();
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "cell {i}");
        }
    }

    /// A parallelogram box: the square lattice in the box spanned by (4, 0)
    /// and (1, 4) (a period of the lattice: unit squares, four neighbours,
    /// the cocircular corners decided exactly), the triangular lattice in
    /// the box spanned by (4, 0) and (2, 4 h) (hexagons), random points.
    #[test]
    fn periodic_cells_in_a_parallelogram() {
        let square: Vec<[f64; 2]> = (0..16).map(|k| [(k % 4) as f64, (k / 4) as f64]).collect();
        let cells = periodic_parallelogram_cells(&square, [4.0, 4.0], 1.0).unwrap();
        for c in &cells {
            assert!((c.volume.unwrap() - 1.0).abs() < 1e-14);
            assert_eq!(c.facets.len(), 4);
        }
        let h = 3f64.sqrt() / 2.0;
        let triangular: Vec<[f64; 2]> = (0..16)
            .map(|k| {
                let (i, j) = (k % 4, k / 4);
                [i as f64 + 0.5 * j as f64, j as f64 * h]
            })
            .collect();
        for c in periodic_parallelogram_cells(&triangular, [4.0, 4.0 * h], 2.0).unwrap() {
            assert!((c.volume.unwrap() - h).abs() < 1e-13, "{:?}", c.volume);
            assert_eq!(c.facets.len(), 6);
        }
        tiles_the_plane(3.0, 2.0, 1.3);
    }
}
