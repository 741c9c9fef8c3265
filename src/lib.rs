//! vorocage: exact-geometry cluster ensemble analysis of random hard-sphere
//! packings.
//!
//! Architecture. Data flows one way: generate (clusters: [`cluster`];
//! packings: [`packing`]; users' files: [`sample`]) -> cells ([`voronoi`])
//! -> measure ([`analysis`]) -> aggregate ([`ensemble`]) -> present
//! ([`report`]). [`geom`] holds the exact predicates (the only caller of
//! `robust`), vector helpers and the grid neighbour search; [`delaunay`]
//! builds 3D triangulations on them, its topology ([`delaunay::mesh`])
//! knowing no coordinates; [`voronoi`] reads cells off a triangulation (3D,
//! periodic, and 2D through `spade`); [`hull`], [`polytope`] and
//! [`free_arcs`] decide caging and saturation exactly; [`input`] parses
//! point files; [`lattice`] makes the degenerate inputs the checks use;
//! [`verify`], [`crosscheck`] and [`stability`] run the self-checks and the
//! comparisons with CGAL and voro++. No module reaches back up this chain.

// `!(x > 0.0)` is this crate's way of refusing NaN together with the bad
// values (a NaN compares false): deliberate, so clippy's advice to write it
// as a partial_cmp does not apply.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod analyze;
pub mod cluster;
pub mod crosscheck;
pub mod delaunay;
pub mod ensemble;
pub mod epoch_map;
pub mod free_arcs;
pub mod generate;
pub mod geom;
pub mod hull;
pub mod input;
pub mod lattice;
pub mod packing;
pub mod polytope;
pub mod relax;
pub mod report;
pub mod sample;
pub mod stability;
pub mod verify;
pub mod voronoi;
