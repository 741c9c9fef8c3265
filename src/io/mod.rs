//! Reading what users bring: point files (plain columns, parsed in
//! parallel) and packings (columns with diameters, extended XYZ, LAMMPS
//! dumps, `.xyzd`, the packing JSON), with their places for messages;
//! [`read_input`] reads any of them for their cells. Writers: extended XYZ.

pub mod atomic;
pub mod input;
pub mod lock;
pub mod points;
pub mod sample;
pub mod text;
pub mod tuning;
pub mod xyz;

pub use input::{read_diameters, read_input, Input, Overrides, Places, ReadError};
