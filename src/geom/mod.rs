//! Geometry primitives: exact predicates, the perturbed in-sphere test and
//! small vector helpers.

mod double_double;
pub mod perturbed;
pub mod predicates;
pub mod vector;

pub use predicates::{incircle, insphere, orient2d, orient3d, Sign};
