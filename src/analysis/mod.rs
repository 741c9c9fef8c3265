//! Measurements of clusters and packings: contact numbers, local volume
//! fractions from Voronoi cells, g(r), bond order ([`bond_order`]), and
//! their ensemble statistics ([`stats`], [`summary`]).

pub mod balls;
pub mod bond_order;
pub mod cluster;
pub mod contacts;
pub mod enclosure;
pub mod fit;
pub mod images;
pub mod jamming;
pub mod kgamma;
pub mod minkowski;
pub mod packing;
pub mod rdf;
pub mod rigidity;
pub mod stats;
pub mod summary;
pub mod tuning;

pub use cluster::{measure, ClusterRecord, ShellSums};
pub use summary::Summary;
