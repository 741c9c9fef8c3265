//! Reading what users bring: point files (plain columns, parsed in
//! parallel) and packings (columns with diameters, extended XYZ, LAMMPS
//! dumps, `.xyzd`, the packing JSON), with their places for messages.

pub mod lock;
pub mod points;
pub mod sample;
pub mod text;
pub mod tuning;
