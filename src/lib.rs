//! vorocage: exact-geometry cluster ensemble analysis of random hard-sphere
//! packings.
//!
//! Architecture. Data flows one way: generate (clusters: [`cluster`], on
//! the exact decisions of [`surface`] and the relaxation of [`relax`];
//! packings: [`packing`]; users' files: [`io`]) -> cells ([`voronoi`]) ->
//! measure ([`analysis`]; [`analyze`] for a packing file) -> aggregate
//! ([`ensemble`]) -> present ([`report`]). [`geom`] holds the exact
//! predicates (the only caller of `robust`), vector helpers, the Hilbert
//! order and the grid neighbour search; [`delaunay`] builds 3D
//! triangulations on them, its topology ([`delaunay::mesh`]) knowing no
//! coordinates; [`voronoi`] reads cells off a triangulation (3D, periodic,
//! and 2D through `spade`); [`lattice`] makes the degenerate inputs the
//! checks use; [`check`] runs the self-checks, the comparisons with CGAL and
//! voro++ and the stability matrix. No module reaches back up this chain.

// `!(x > 0.0)` is this crate's way of refusing NaN together with the bad
// values (a NaN compares false): deliberate, so clippy's advice to write it
// as a partial_cmp does not apply.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// No function of the library longer than a hundred lines but for the
// four that say why (`#[expect]`).
#![warn(clippy::too_many_lines)]

/// The seed of every random choice when none is given.
pub const DEFAULT_SEED: u64 = 1;

/// A name that is none of those an enum takes (its `FromStr`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0:?} is not a known name")]
pub struct UnknownName(pub String);

pub mod analysis;
pub mod analyze;
pub mod check;
pub mod cluster;
pub mod delaunay;
pub mod ensemble;
pub mod geom;
pub mod io;
pub mod lattice;
pub mod packing;
pub mod relax;
pub mod report;
pub mod study;
pub mod surface;
pub mod voronoi;
