//! Topology of a tetrahedral mesh, with no coordinates: a flat array of
//! cells (four vertex indices and four neighbour links each), and a free
//! list of dead cells.
//!
//! Face `f` of a cell is the triangle opposite its vertex `f`. A link packs the
//! neighbouring cell across a face and the index of that face in the
//! neighbour: `cell << 2 | face`. An infinite cell holds the infinite vertex
//! in its last slot, so that one comparison tells it from a finite cell.

/// The vertex at infinity: every hull facet forms an infinite cell with it.
pub const INFINITE: u32 = u32::MAX;
/// Marks a cell on the free list.
const DEAD: u32 = u32::MAX - 1;

#[inline]
pub fn link(cell: u32, face: usize) -> u32 {
    cell << 2 | face as u32
}

#[inline]
pub fn link_cell(l: u32) -> u32 {
    l >> 2
}

#[inline]
pub fn link_face(l: u32) -> usize {
    (l & 3) as usize
}

/// Asks the cache for the line at `p` (a hint: no effect elsewhere than
/// on x86-64, and never a fault).
#[inline(always)]
pub fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch reads nothing and cannot fault, whatever the address.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// A cell's vertices and links side by side: a walk or a cavity search
/// reads both, and together they fill half a cache line.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
struct Tet {
    vertices: [u32; 4],
    links: [u32; 4],
}

#[derive(Clone, Debug, Default)]
pub struct TetMesh {
    cells: Vec<Tet>,
    free: Vec<u32>,
}

impl TetMesh {
    /// An empty mesh with room for `cells` cells.
    pub fn with_capacity(cells: usize) -> TetMesh {
        TetMesh {
            cells: Vec::with_capacity(cells),
            free: Vec::new(),
        }
    }

    /// Cell slots ever allocated, dead ones included.
    pub fn capacity(&self) -> usize {
        self.cells.len()
    }

    pub fn live_count(&self) -> usize {
        self.cells.len() - self.free.len()
    }

    #[inline]
    pub fn vertices(&self, c: u32) -> [u32; 4] {
        self.cells[c as usize].vertices
    }

    #[inline]
    pub fn is_alive(&self, c: u32) -> bool {
        self.cells[c as usize].vertices[0] != DEAD
    }

    /// Whether cell `c` holds the infinite vertex (in its last slot).
    #[inline]
    pub fn is_infinite(&self, c: u32) -> bool {
        self.cells[c as usize].vertices[3] == INFINITE
    }

    /// The link across face `f` of cell `c`.
    #[inline]
    pub fn link(&self, c: u32, f: usize) -> u32 {
        self.cells[c as usize].links[f]
    }

    #[inline]
    pub fn neighbour(&self, c: u32, f: usize) -> u32 {
        link_cell(self.cells[c as usize].links[f])
    }

    /// Asks the cache for cell `c` ahead of its use (a walk that knows
    /// its next cells early hides their memory latency).
    #[inline(always)]
    pub fn prefetch(&self, c: u32) {
        prefetch(self.cells.as_ptr().wrapping_add(c as usize));
    }

    /// Position of vertex `v` in cell `c`.
    #[inline]
    pub fn position(&self, c: u32, v: u32) -> Option<usize> {
        self.cells[c as usize].vertices.iter().position(|&w| w == v)
    }

    /// Makes face `f` of `c` and face `g` of `d` mutual neighbours.
    #[inline]
    pub fn join(&mut self, c: u32, f: usize, d: u32, g: usize) {
        self.cells[c as usize].links[f] = link(d, g);
        self.cells[d as usize].links[g] = link(c, f);
    }

    /// Overwrites a cell's vertices: for tests that corrupt a mesh.
    #[cfg(test)]
    pub fn set_vertices(&mut self, c: u32, v: [u32; 4]) {
        self.cells[c as usize].vertices = v;
    }

    /// Sets one side of a link only (the other side is set later).
    #[inline]
    pub fn set_link(&mut self, c: u32, f: usize, l: u32) {
        self.cells[c as usize].links[f] = l;
    }

    /// A new cell with the given vertices (the infinite one, if any, last),
    /// its links not yet set; reuses a dead slot when there is one.
    pub fn create(&mut self, vertices: [u32; 4]) -> u32 {
        debug_assert!(
            !vertices[..3].contains(&INFINITE),
            "infinite vertex not last"
        );
        if let Some(c) = self.free.pop() {
            self.cells[c as usize].vertices = vertices;
            c
        } else {
            let c = self.cells.len();
            assert!(c < (1 << 30), "more than 2^30 cells");
            self.cells.push(Tet {
                vertices,
                links: [0; 4],
            });
            c as u32
        }
    }

    pub fn destroy(&mut self, c: u32) {
        self.cells[c as usize].vertices = [DEAD; 4];
        self.free.push(c);
    }

    /// Indices of live cells.
    pub fn live_cells(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.cells.len() as u32).filter(move |&c| self.is_alive(c))
    }

    /// Links every face of `cells` to the one other face among them with the
    /// same three vertices. For building small meshes from scratch.
    pub fn join_by_faces(&mut self, cells: &[u32]) {
        let mut faces: Vec<([u32; 3], u32, usize)> = Vec::new();
        for &c in cells {
            for f in 0..4 {
                faces.push((self.face_key(c, f), c, f));
            }
        }
        faces.sort_unstable();
        for pair in faces.chunks(2) {
            assert!(pair.len() == 2 && pair[0].0 == pair[1].0, "unmatched face");
            self.join(pair[0].1, pair[0].2, pair[1].1, pair[1].2);
        }
    }

    /// The sorted vertices of face `f` of `c`.
    pub fn face_key(&self, c: u32, f: usize) -> [u32; 3] {
        let v = self.vertices(c);
        let mut k = [0u32; 3];
        let mut n = 0;
        for (i, &w) in v.iter().enumerate() {
            if i != f {
                k[n] = w;
                n += 1;
            }
        }
        k.sort_unstable();
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_packing_round_trips() {
        let l = link(123_456, 3);
        assert_eq!(link_cell(l), 123_456);
        assert_eq!(link_face(l), 3);
    }

    #[test]
    fn slots_are_reused() {
        let mut m = TetMesh::default();
        let a = m.create([0, 1, 2, 3]);
        let b = m.create([0, 1, 2, 4]);
        m.destroy(a);
        assert!(!m.is_alive(a));
        assert_eq!(m.live_count(), 1);
        let c = m.create([5, 6, 7, 8]);
        assert_eq!(c, a);
        assert_eq!(m.live_cells().collect::<Vec<_>>(), vec![a, b]);
    }

    #[test]
    fn faces_join_pairwise() {
        // Two tetrahedra on either side of the face (0, 1, 2).
        let mut m = TetMesh::default();
        let a = m.create([0, 1, 2, 3]);
        let b = m.create([1, 0, 2, 4]);
        assert_eq!(m.face_key(a, 3), m.face_key(b, 3));
        m.join(a, 3, b, 3);
        assert_eq!(m.neighbour(a, 3), b);
        assert_eq!(link_face(m.link(b, 3)), 3);
    }
}
