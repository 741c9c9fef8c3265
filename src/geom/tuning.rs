//! The geometric core's tunables: when a circumcentre is computed in
//! plain, double-double or exact arithmetic, and the Hilbert curve's
//! resolution and parallel threshold.

/// Flatness up to which plain f64 is accurate enough.
pub const PLAIN_UP_TO: f64 = 1e3;

/// Flatness up to which double-double is accurate enough.
pub const DOUBLE_DOUBLE_UP_TO: f64 = 1e19;

/// Bits per axis of the Hilbert key (3 x 21 = 63 bits).
pub const HILBERT_BITS: u32 = 21;

/// From this many points keys are computed and sorted in parallel (small
/// sets, such as clusters, stay on the calling thread).
pub const HILBERT_PARALLEL_FROM: usize = 1 << 15;
