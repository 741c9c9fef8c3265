//! An exact check of every invariant of a triangulation, for tests and
//! `vorocage verify`.

use super::mesh::{link_cell, link_face, INFINITE};
use super::Delaunay3;
use crate::geom::predicates::{orient3d, Arithmetic, Sign};

/// Checks, exactly (whatever arithmetic built the triangulation):
/// - every live cell has four distinct vertices, at most one infinite;
/// - links are symmetric and both sides of a face have the same vertices;
/// - every finite cell is positively oriented (no flat cell);
/// - every infinite cell is oriented away from its finite neighbour;
/// - across every face, the vertex opposite is outside the cell's perturbed
///   circumsphere (locally Delaunay, hence Delaunay);
/// - every vertex is inserted and its recorded incident cell holds it;
/// - the counts obey Euler's relation for a triangulated 3-sphere.
pub fn validate(dt: &Delaunay3) -> Result<(), String> {
    let mesh = dt.mesh();
    let mut cells = 0usize;
    let mut faces_twice = 0usize;
    for c in mesh.live_cells() {
        cells += 1;
        let v = mesh.vertices(c);
        for i in 0..4 {
            for j in i + 1..4 {
                if v[i] == v[j] {
                    return Err(format!("cell {c} repeats a vertex: {v:?}"));
                }
            }
        }
        for f in 0..4 {
            let l = mesh.link(c, f);
            let (n, g) = (link_cell(l), link_face(l));
            if !mesh.is_alive(n) {
                return Err(format!("cell {c} face {f} links to dead cell {n}"));
            }
            let back = mesh.link(n, g);
            if link_cell(back) != c || link_face(back) != f {
                return Err(format!("link {c}.{f} -> {n}.{g} is not mutual"));
            }
            if mesh.face_key(c, f) != mesh.face_key(n, g) {
                return Err(format!("cells {c} and {n} disagree on their shared face"));
            }
            faces_twice += 1;
            let w = mesh.vertices(n)[g];
            if w != INFINITE && dt.in_conflict_with(Arithmetic::Exact, c, dt.point(w)) {
                return Err(format!(
                    "not Delaunay: vertex {w} of cell {n} lies in the circumsphere of cell {c}"
                ));
            }
        }
        let q = dt.coords_or_origin(c);
        match mesh.infinite_position(c) {
            None => {
                if orient3d(q[0], q[1], q[2], q[3]) != Sign::Positive {
                    return Err(format!("cell {c} {v:?} is not positively oriented"));
                }
            }
            Some(k) => {
                let n = mesh.neighbour(c, k);
                if mesh.is_infinite(n) {
                    return Err(format!(
                        "hull facet of cell {c} has no finite cell behind it"
                    ));
                }
                let inner = dt.point(mesh.vertices(n)[link_face(mesh.link(c, k))]);
                let mut q = q;
                q[k] = inner;
                if orient3d(q[0], q[1], q[2], q[3]) != Sign::Negative {
                    return Err(format!("infinite cell {c} {v:?} is not oriented outwards"));
                }
            }
        }
    }
    let vertices = dt.points().len();
    for v in 0..vertices as u32 {
        let c = dt.vertex_cell(v);
        if c == u32::MAX || !mesh.is_alive(c) || mesh.position(c, v).is_none() {
            return Err(format!("vertex {v} has no incident cell"));
        }
    }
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
    let (e, f) = (edges.len(), faces_twice / 2);
    if vertices + 1 + f != e + cells {
        return Err(format!(
            "Euler's relation fails: V={} E={e} F={f} C={cells}",
            vertices + 1
        ));
    }
    Ok(())
}
