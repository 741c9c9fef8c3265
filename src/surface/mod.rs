//! The exact decisions of the local cluster rules: caging (the convex hull
//! of contact directions contains the origin), the free surface of a
//! sphere in 3D (a spherical polytope) and of a disk in 2D (free arcs), and
//! sampling it uniformly.

pub mod free_arcs;
pub mod hull;
pub mod polytope;
pub mod tuning;
