//! The Voronoi engine's tunables: how points are split into parts, how far
//! ghosts and halos reach, when a computed area is checked exactly, and
//! from what size work is spread over threads. Each says why it has its
//! value. All but [`ROUNDED_GHOST_AREA`] change only what cells cost, never
//! the cells (parts and margins are proven complete whatever their size,
//! and areas below [`EXACT_CHECK_BELOW`] are decided exactly).

/// Parts at least, when there are parts: two keep both cores of a two-core
/// machine busy.
pub const PARTS: usize = 2;

/// Below this many points one triangulation is faster than the seams.
pub const PARTS_FROM: usize = 50_000;

/// Parts at least for memory's sake, once they can be large enough: the
/// peak holds every finished cell (about 100 bytes a point with the points
/// themselves) and, per thread, a part's triangulation (about 260 bytes a
/// point of the part); in eighths, two threads' triangulations add some
/// 70 bytes a point, so all cells of a set with neighbours stay under 200
/// bytes a point. It costs some 5 % of the time at 1e6 against two parts
/// (more padding).
pub const MEMORY_PARTS: usize = 8;

/// Fewest points of a part cut for memory: smaller parts' padding (a
/// margin of 2.5 spacings around 40 a side) would cost more than the memory
/// of so small a set matters.
pub const SMALLEST_PART: usize = 1 << 16;

/// Most points per part of a large set: a part's triangulation takes some
/// 260 bytes a point, so a part in flight per thread stays near half a GiB,
/// while the padding (a margin of 2.5 spacings around some 100 spacings a
/// side) adds about 15 % of points.
pub const PART_POINTS: usize = 1 << 21;

/// Margin of the padded box, in mean spacings ((V / n)^(1/3)): random
/// points' Delaunay spheres rarely reach further than about two spacings.
pub const PART_MARGIN: f64 = 2.5;

/// Conservative slack of the containment test, relative to the margin, to
/// cover rounding of the circumcentres.
pub const CONTAINMENT_SLACK: f64 = 1e-6;

/// Points sampled to place a cut: enough that the parts' sizes differ by
/// well under a per cent.
pub const CUT_SAMPLE: usize = 1 << 16;

/// A point whose neighbourhood of bins holds more points than this is kept
/// as a hull candidate without the point-by-point test (which would cost
/// the square of a dense neighbourhood).
pub const OCTANT_SEARCH_MOST: usize = 4096;

/// Relative facet area below which the exact test decides.
pub const EXACT_CHECK_BELOW: f64 = 1e-10;

/// A Laguerre cell whose computed volume is below this fraction of L^3,
/// L its longest Delaunay edge, is computed again from exact orthocentres. A
/// nearly hidden sphere's cell can be far smaller than the tetrahedra
/// around it, and their orthocentres are within 1e-13 L (see
/// `geom::circumcentre`): a cell of volume 1e-3 L^3 (a side of 0.1 L) is
/// then within about 1e-12 of its volume, smaller cells would not be.
pub const LAGUERRE_EXACT_BELOW: f64 = 1e-3;

/// Most entries of the circumcentre cache (2 MiB per thread); a small mesh
/// gets one entry per cell slot, rounded up to a power of two.
pub const RECENT_CENTRES: usize = 1 << 16;

/// Below this many cells a set is computed on the calling thread: splitting
/// a cluster's few dozen cells over threads costs more than it saves, and the
/// callers (ensembles) already run clusters in parallel.
pub const CELLS_PARALLEL_FROM: usize = 1024;

/// First margin, in mean spacings ((V / n)^(1/3)): random points' Delaunay
/// spheres rarely reach further than about two spacings.
pub const FIRST_MARGIN: f64 = 2.5;

/// Rounds in which only the images around incomplete cells are added, before
/// the margin is widened everywhere: a handful of cells at the box's faces
/// with unusually large Delaunay spheres should not double the ghosts.
pub const LOCAL_ROUNDS: usize = 3;

/// When a ghost coordinate p + kL has to be rounded, the ghosts are not exact
/// translates and a facet that is zero in the true periodic set can come out
/// with an area of the order of the rounding. Facets of area at most this
/// times |p_j - p_i|^2 then count as zero, by the same rule from both sides
/// and in every part (the rule is chosen once for the whole set: some
/// image one box away rounded).
/// The rounding of circumcentres gave such facets of 2.6e-13 |d|^2 (about
/// 1000 eps: ill-conditioned tetrahedra), and real facets of 6e-11 |d|^2
/// occur among a few random points (both kept as named tests); 1e-11 lies
/// between, 40 times above the one and 6 below the other. With exact
/// translates (e.g. L and the coordinates on a binary grid) the exact rule of
/// the open case decides.
pub const ROUNDED_GHOST_AREA: f64 = 1e-11;

/// Cells are computed star by star instead of in one pass over all cells
/// when fewer than one vertex in this many is asked for (the few cells a
/// part computes again after adding points; the same cells to the bit
/// either way). The pass lays out every edge of the mesh whatever it is
/// asked for, some 2000 instructions a point; a star computes the terms of
/// its 27 cells for one vertex where the pass shares them among four, about
/// 20,000 instructions more a vertex.
pub const STARS_BELOW: usize = 16;

/// Vertices computed per parallel task.
pub const PIECE: usize = 4096;
