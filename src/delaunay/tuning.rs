//! The triangulation's tunables: the insertion order's rounds and seed,
//! the point map's first size. None changes the triangulation, only its cost.

/// Each round holds this fraction of the points inserted so far, the rest
/// going to the next; 1/8 gives long Hilbert runs with enough randomness.
pub const ROUND_RATIO: usize = 8;

/// From this many points keys are computed and sorted in parallel (small
/// sets, such as clusters, stay on the calling thread).
pub const ORDER_PARALLEL_FROM: usize = 1 << 15;

/// Below this many points a round is not split further.
pub const SMALLEST_ROUND: usize = 64;

/// Slots of a fresh map: enough for a typical star or cavity without growing.
pub const INITIAL_SLOTS: usize = 128;

/// Cell slots reserved per point before a triangulation is built: random
/// points have 24 pi^2 / 35 = 6.77 tetrahedra each (Poisson-Delaunay), 6.75
/// measured at 1e6 with the hull's infinite cells. Reserving once keeps
/// the cell array from doubling by copying (an aligned array cannot be
/// grown in place), which for a moment held it twice; slots reserved but
/// never used are never touched, so they take no memory. A set that needs
/// more grows as before.
pub const CELLS_PER_POINT: f64 = 7.0;

/// Seed of the insertion order: fixed, so a triangulation is reproducible.
pub const ORDER_SEED: u64 = 0x766f_726f_6361_6765;
