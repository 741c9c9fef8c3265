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
            .find(|&c| good.mesh.infinite_position(c).is_none())
            .unwrap();

        let mut dt = good.clone();
        let other = dt.mesh.neighbour(finite, 1);
        dt.mesh.set_link(finite, 0, link(other, 0));
        assert!(validate(&dt).unwrap_err().contains("is not mutual"));

        let mut dt = good.clone();
        let [a, b, c, d] = dt.mesh.vertices(finite);
        dt.mesh.set_vertices(finite, [b, a, c, d]);
        let e = validate(&dt).unwrap_err();
        // The faces are numbered by their opposite vertex: the swap shows
        // first as two faces no longer matching their neighbours'.
        assert!(e.contains("disagree on their shared face"), "{e}");

        let mut dt = good.clone();
        let v = dt.mesh.vertices(finite)[0];
        dt.points[v as usize] = [0.5; 3];
        let e = validate(&dt).unwrap_err();
        assert!(e.starts_with("not Delaunay: vertex"), "a moved vertex: {e}");

        let mut dt = good.clone();
        dt.vertex_cell[3] = u32::MAX;
        assert_eq!(validate(&dt).unwrap_err(), "vertex 3 has no incident cell");
    }
}
