//! The relaxation's tunables: the pair lists' skins and the chunks that
//! fix the order of every sum, FIRE's constants (when a minimisation stops
//! is `RelaxParams`).

/// Verlet skin, in diameters. Each pair is listed once, about 4.5 a
/// sphere near jamming (9 neighbours within 1.1 diameters, of which 6 in
/// contact), and the list is rebuilt after some sphere has moved 0.05:
/// a few hundred times per packing of 1000. A skin of 0.05 cost the same.
pub const SKIN: f64 = 0.1;

/// Extra reach of the pair list, in diameters: sweeps move spheres by up
/// to a contraction step at a time, so the list is rebuilt rarely.
pub const SWEEP_SKIN: f64 = 0.4;

/// Spheres per parallel task: fixed, so the work (and every sum built on
/// it) is split the same way on any number of threads.
pub const CHUNK: usize = 1024;

/// Below this many spheres everything runs on the calling thread.
pub const RELAX_PARALLEL_FROM: usize = 4 * CHUNK;

/// FIRE's constants: those of FIRE 2.0 (Guénolé et al., table 1), with the
/// largest time step just below the stability bound 2 / sqrt(lambda_max)
/// of the semi-implicit Euler step for the stiffest sphere there can be:
/// 12 unit-stiffness contacts, lambda_max <= 2 x 12 (Gershgorin), 0.41.
pub mod fire {
    pub const DT_MAX: f64 = 0.4;
    pub const DT_START: f64 = 0.1 * DT_MAX;
    pub const DT_MIN: f64 = 0.02 * DT_START;
    pub const DELAY: u32 = 20;
    pub const F_INC: f64 = 1.1;
    pub const F_DEC: f64 = 0.5;
    pub const ALPHA_START: f64 = 0.25;
    pub const F_ALPHA: f64 = 0.99;
}
