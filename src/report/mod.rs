//! Presenting results: text tables and JSON, written atomically.

pub mod blocks;
pub mod cells;
pub mod documents;
pub mod ensemble;
pub mod figures;
mod shape;
pub mod spheres;
pub mod study;
pub mod tuning;
pub mod words;

pub use crate::io::atomic::{write_atomic, write_atomic_with};
