//! The free surface's tunables: the far planes that bound the free region,
//! the sampler's draws, the 2D filter before exact comparisons.

/// Bound of the far planes; any value above 1 never blocks.
pub const FAR: f64 = 10.0;

/// Rejection draws before a free region is declared too small to sample.
pub const SURFACE_DRAWS: usize = 200_000;

/// Draws in the computed gaps before a free set is declared too small.
pub const ARC_DRAWS: usize = 1000;

/// Relative size below which an f64 comparison is redone exactly; the
/// rounding of these few products is below 1e-14 of the magnitudes.
pub const ARC_FILTER: f64 = 1e-12;
