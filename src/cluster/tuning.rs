//! The cluster methods' tunables: draws before the exact sampler, the
//! drop-and-roll tolerances and event bound, and the MCM protocols'
//! bounds and trap stages. The methods' own parameters, with their
//! defaults, are `McmParams` and `default_drops`.

/// Uniform draws on the whole contact sphere before the exact free-surface
/// sampler takes over (cheap while much of the surface is free).
pub const QUICK_DRAWS: usize = 32;

/// Events after which a sphere that has not come to rest is given up.
pub const MAX_EVENTS: usize = 1000;

/// Relative size below which a reaction or a velocity counts as zero: far
/// above the rounding of these few operations on unit vectors, far below
/// any real reaction.
pub const TIE: f64 = 1e-12;

/// Distance from 1 within which a sphere touches the rolling one.
pub const TOUCH: f64 = 1e-9;

/// Contractions after which a run is cut off (it always stopped far
/// earlier in practice; this only guarantees termination).
pub const MAX_CONTRACTIONS: u32 = 100_000;

/// Largest overlap the first trap makes, in diameters: as for a
/// contraction step, small beside a radius.
pub const TRAP_OVERLAP: f64 = 0.01;

/// The trap is divided by this from stage to stage: halved, as the
/// packing and step reduction halve their steps. The unloading is not
/// purely elastic (FIRE's minimisation under each load lets the cluster
/// settle): gentler unloading keeps more contacts. Measured on 200
/// clusters (all reported shells at 1e-4): factor 1.41, 2, 4, 8 gave
/// contact numbers 6.75, 6.65, 6.60, 6.45 and Phi 0.6610, 0.6605, 0.6602,
/// 0.6599.
pub const TRAP_FACTOR: f64 = 2.0;

/// The overlaps of the last trap, before it is taken away: a decade below
/// the smallest contact tolerance reported (1e-6), so that contacts that
/// bear the load end within that of touching.
pub const TRAP_LAST_OVERLAP: f64 = 1e-7;

/// Thickness of the layer the piston protocol loads, in diameters: the
/// closing layer of the default gas, which fills a ball 1.5 diameters
/// beyond the K reported shells (`McmParams::gas`).
pub const CLOSING_LAYER: f64 = 1.5;

/// How much larger the piston's gas ball is, in diameters, so that the
/// loaded layer stays off the reported shells. A sphere of shell k lies
/// within k diameters of the central sphere, and the central sphere,
/// free under the piston, ends up to a diameter (mean 0.6) from the
/// piston's centre; a wall also orders the spheres next to it. The
/// reported shells' Phi and Q6 against the gas (3 shells, 100 clusters,
/// seed 1; ball radius K + 1.5 + margin): 467 spheres (margin 0) 0.6478,
/// 0.342; 700 (0.65) 0.6434, 0.340; 934 (1.17) 0.6412, 0.337; 1400 (2.0)
/// 0.6407, 0.337 (errors 0.0007 and 0.002): no change beyond a margin of
/// about 1.2, so 1.5, a half diameter more.
pub const PISTON_MARGIN: f64 = 1.5;
