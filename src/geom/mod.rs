//! Geometry primitives: exact predicates, the perturbed in-sphere and power
//! tests and small vector helpers.

pub mod circumcentre;
pub mod decided;
pub mod dim;
mod double_double;
pub mod hilbert;
pub mod integer;
pub mod neighbours;
pub mod perturbed;
pub mod power;
pub mod predicates;
pub mod triclinic;
pub mod tuning;
pub mod vector;

pub use dim::Dim;
pub use predicates::{incircle, insphere, orient2d, orient3d, Sign};
