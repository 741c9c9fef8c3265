//! Checking the engine: the built-in self-checks (`vorocage verify`), the
//! cross-checks against CGAL and voro++, the method-by-family matrix of
//! stability, and the input families they run on.

pub mod crosscheck;
pub mod families;
pub mod matrix;
pub mod verify;
