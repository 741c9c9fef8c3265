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

/// Seed of the insertion order: fixed, so a triangulation is reproducible.
pub const ORDER_SEED: u64 = 0x766f_726f_6361_6765;
