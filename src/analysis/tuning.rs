//! The analysis' tunables: the histograms' and g(r)'s bins, the widest
//! gap the contact curve reads, how far g(r) reaches, the crystallinity threshold.

/// Bins of the local-phi histogram over [0, 1).
pub const PHI_BINS: usize = 200;

/// (Q4, Q6) within this distance of the fcc or hcp reference counts as
/// crystalline: random packings sit about 0.2 away, thermal crystals
/// within a few hundredths.
pub const CRYSTAL_DISTANCE: f64 = 0.05;

/// The largest tolerance of the curve.
pub const CURVE_WIDEST: f64 = 0.1;

/// Width of the g(r) bins, in diameters. Bin k is centred on k x BIN, so
/// that contacts (distance 1 up to rounding) fall in one bin.
pub const RDF_BIN: f64 = 0.02;

/// How far a packing's g(r) reaches, in diameters, unless half the box's
/// smallest width (or a finite sample's margin) is less. A random
/// packing's g(r) - 1 has decayed below a per cent by five diameters; ten
/// show the decay whole, and the cost stays linear in the spheres (the
/// pairs counted grow as the reach cubed, not as the box).
pub const RDF_REACH: f64 = 10.0;

/// Balls cut from a packing for the collective-jamming test: their free
/// shells, 0 .. BALL_SHELLS - 1, as a cluster's reported ones (three), and
/// how many (spread over the analysed non-rattlers): a hundred give the
/// jammed fraction to a few per cent in well under a second.
pub const BALL_SHELLS: u32 = 3;
pub const BALL_CENTRES: usize = 100;

/// The histogram of reduced cell volumes (V - V_min) / (<V> - V_min) of
/// the k-Gamma law: over [0, 4) in 80 bins. The reduced volume has mean 1
/// and standard deviation 1 / sqrt(k); packings have k of about 10 to 15
/// (sd 0.3), so the range holds ten deviations and a deviation six bins.
pub const REDUCED_WIDEST: f64 = 4.0;
pub const REDUCED_BINS: usize = 80;

/// Bins of the histograms of the anisotropy beta over [0, 1]: 50, of
/// 0.02. Cells of random packings have beta of about 0.8 with a spread of
/// some 0.05 to 0.1, so the spread holds several bins and a cluster's
/// shell adds two short lists of counts to its record.
pub const BETA_BINS: usize = 50;
