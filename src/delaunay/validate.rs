//! An exact check of every invariant of a triangulation, for tests and
//! `vorocage verify`.

use super::mesh::{link_cell, link_face, INFINITE};
use super::Delaunay3;
use crate::geom::predicates::{orient3d, Arithmetic, Sign};

/// The invariant a triangulation breaks (cells and vertices by index).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Invalid {
    #[error("cell {cell} repeats a vertex: {vertices:?}")]
    RepeatedVertex { cell: u32, vertices: [u32; 4] },
    #[error("cell {cell} face {face} links to dead cell {to}")]
    DeadLink { cell: u32, face: usize, to: u32 },
    #[error("link {cell}.{face} -> {to}.{back} is not mutual")]
    OneSidedLink {
        cell: u32,
        face: usize,
        to: u32,
        back: usize,
    },
    #[error("cells {0} and {1} disagree on their shared face")]
    FaceMismatch(u32, u32),
    #[error("not Delaunay: vertex {vertex} of cell {of} lies in the circumsphere of cell {cell}")]
    NotDelaunay { vertex: u32, of: u32, cell: u32 },
    #[error("cell {cell} {vertices:?} is not positively oriented")]
    Flat { cell: u32, vertices: [u32; 4] },
    #[error("infinite cell {0} does not hold the infinite vertex last")]
    InfiniteNotLast(u32),
    #[error("hull facet of cell {0} has no finite cell behind it")]
    HullWithoutCell(u32),
    #[error("infinite cell {cell} {vertices:?} is not oriented outwards")]
    InwardHull { cell: u32, vertices: [u32; 4] },
    #[error("vertex {0} has no incident cell")]
    NoIncidentCell(u32),
    #[error("vertex {0} is hidden, yet no cell holds it or one that does conflicts with it")]
    NotHidden(u32),
    #[error("Euler's relation fails: V={vertices} E={edges} F={faces} C={cells}")]
    Euler {
        vertices: usize,
        edges: usize,
        faces: usize,
        cells: usize,
    },
}

/// Checks, exactly (whatever arithmetic built the triangulation):
/// - every live cell has four distinct vertices, at most one infinite, and
///   that one last;
/// - links are symmetric and both sides of a face have the same vertices;
/// - every finite cell is positively oriented (no flat cell);
/// - every infinite cell is oriented away from its finite neighbour;
/// - across every face, the vertex opposite is outside the cell's perturbed
///   circumsphere (locally Delaunay, hence Delaunay);
/// - every vertex is inserted and its recorded incident cell holds it, but
///   for hidden ones, which conflict with no cell that holds them (their
///   lifted point lies above the lower hull);
/// - the counts obey Euler's relation for a triangulated 3-sphere.
pub fn validate(dt: &Delaunay3) -> Result<(), Invalid> {
    let mesh = dt.mesh();
    let mut cells = 0usize;
    for c in mesh.live_cells() {
        cells += 1;
        check_cell(dt, c)?;
    }
    let vertices = check_vertices(dt)?;
    check_euler(dt, vertices, cells)
}

/// A cell's vertices, links, faces, Delaunay property and orientation.
fn check_cell(dt: &Delaunay3, c: u32) -> Result<(), Invalid> {
    let mesh = dt.mesh();
    let v = mesh.vertices(c);
    for i in 0..4 {
        for j in i + 1..4 {
            if v[i] == v[j] {
                return Err(Invalid::RepeatedVertex {
                    cell: c,
                    vertices: v,
                });
            }
        }
    }
    if v[..3].contains(&INFINITE) {
        return Err(Invalid::InfiniteNotLast(c));
    }
    for f in 0..4 {
        let l = mesh.link(c, f);
        let (n, g) = (link_cell(l), link_face(l));
        if !mesh.is_alive(n) {
            return Err(Invalid::DeadLink {
                cell: c,
                face: f,
                to: n,
            });
        }
        let back = mesh.link(n, g);
        if link_cell(back) != c || link_face(back) != f {
            return Err(Invalid::OneSidedLink {
                cell: c,
                face: f,
                to: n,
                back: g,
            });
        }
        if mesh.face_key(c, f) != mesh.face_key(n, g) {
            return Err(Invalid::FaceMismatch(c, n));
        }
        let w = mesh.vertices(n)[g];
        if w != INFINITE && dt.in_conflict_with(Arithmetic::Exact, c, w) {
            return Err(Invalid::NotDelaunay {
                vertex: w,
                of: n,
                cell: c,
            });
        }
    }
    let p = |k: usize| dt.point(v[k]);
    if !mesh.is_infinite(c) {
        if orient3d(p(0), p(1), p(2), p(3)) != Sign::Positive {
            return Err(Invalid::Flat {
                cell: c,
                vertices: v,
            });
        }
    } else {
        let n = mesh.neighbour(c, 3);
        if mesh.is_infinite(n) {
            return Err(Invalid::HullWithoutCell(c));
        }
        let inner = dt.point(mesh.vertices(n)[link_face(mesh.link(c, 3))]);
        if orient3d(p(0), p(1), p(2), inner) != Sign::Negative {
            return Err(Invalid::InwardHull {
                cell: c,
                vertices: v,
            });
        }
    }
    Ok(())
}

/// Every vertex held by a cell or rightly hidden; returns how many are not
/// hidden.
fn check_vertices(dt: &Delaunay3) -> Result<usize, Invalid> {
    let mesh = dt.mesh();
    let mut vertices = 0;
    for v in 0..dt.points().len() as u32 {
        if dt.is_hidden(v) {
            let p = dt.point(v);
            let holds = |c: u32| {
                let q = dt.coords(c);
                (0..4).all(|f| {
                    let mut q = q;
                    q[f] = p;
                    orient3d(q[0], q[1], q[2], q[3]) != Sign::Negative
                })
            };
            let holding: Vec<u32> = mesh
                .live_cells()
                .filter(|&c| !mesh.is_infinite(c) && holds(c))
                .collect();
            if holding.is_empty()
                || holding
                    .iter()
                    .any(|&c| dt.in_conflict_with(Arithmetic::Exact, c, v))
            {
                return Err(Invalid::NotHidden(v));
            }
            continue;
        }
        vertices += 1;
        let c = dt.vertex_cell(v);
        if c == u32::MAX || !mesh.is_alive(c) || mesh.position(c, v).is_none() {
            return Err(Invalid::NoIncidentCell(v));
        }
    }
    Ok(vertices)
}

/// Euler's relation for the triangulated 3-sphere of `cells` cells and
/// `vertices` finite vertices.
fn check_euler(dt: &Delaunay3, vertices: usize, cells: usize) -> Result<(), Invalid> {
    let mesh = dt.mesh();
    // Euler: V - E + F - C = 0 on the 3-sphere (V counts infinity). With
    // F = 2C, it reads E = V + C; count edges directly.
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(cells * 6);
    for c in mesh.live_cells() {
        let v = mesh.vertices(c);
        for i in 0..4 {
            for j in i + 1..4 {
                edges.push((v[i].min(v[j]), v[i].max(v[j])));
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    // Every cell has four faces, each shared by two cells.
    let (e, f) = (edges.len(), 2 * cells);
    if vertices + 1 + f != e + cells {
        return Err(Invalid::Euler {
            vertices: vertices + 1,
            edges: e,
            faces: f,
            cells,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::mesh::link;

    fn random(n: usize) -> Delaunay3 {
        // A fixed scatter with no special structure.
        let points: Vec<[f64; 3]> = (0..n)
            .map(|k| {
                let t = k as f64;
                [
                    (t * 0.618_034).fract(),
                    (t * 0.414_214).fract(),
                    (t * 0.732_051).fract(),
                ]
            })
            .collect();
        Delaunay3::new(points).unwrap()
    }

    /// A triangulation corrupted by hand is rejected, each corruption with
    /// the invariant it breaks named: a one-sided link, two vertices of a
    /// cell swapped, a vertex moved to the middle of the box (into others'
    /// circumspheres), a vertex without an incident cell.
    #[test]
    fn corrupted_triangulations_are_rejected() {
        let good = random(60);
        assert_eq!(validate(&good), Ok(()));
        let finite = good
            .mesh
            .live_cells()
            .find(|&c| !good.mesh.is_infinite(c))
            .unwrap();

        let mut dt = good.clone();
        let other = dt.mesh.neighbour(finite, 1);
        dt.mesh.set_link(finite, 0, link(other, 0));
        assert!(matches!(
            validate(&dt),
            Err(Invalid::OneSidedLink { cell, face: 0, .. }) if cell == finite
        ));

        let mut dt = good.clone();
        let [a, b, c, d] = dt.mesh.vertices(finite);
        dt.mesh.set_vertices(finite, [b, a, c, d]);
        // The faces are numbered by their opposite vertex: the swap shows
        // first as two faces no longer matching their neighbours'.
        assert!(matches!(validate(&dt), Err(Invalid::FaceMismatch(..))));

        let mut dt = good.clone();
        let v = dt.mesh.vertices(finite)[0];
        dt.points[v as usize] = [0.5; 3];
        assert!(matches!(validate(&dt), Err(Invalid::NotDelaunay { .. })));

        let mut dt = good.clone();
        let hull = dt
            .mesh
            .live_cells()
            .find(|&c| dt.mesh.is_infinite(c))
            .unwrap();
        let [a, b, c, d] = dt.mesh.vertices(hull);
        dt.mesh.set_vertices(hull, [d, c, b, a]);
        assert_eq!(validate(&dt), Err(Invalid::InfiniteNotLast(hull)));

        let mut dt = good.clone();
        dt.vertex_cell[3] = u32::MAX;
        assert_eq!(validate(&dt), Err(Invalid::NoIncidentCell(3)));
    }
}
