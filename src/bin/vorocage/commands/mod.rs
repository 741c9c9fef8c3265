//! One file per subcommand: its arguments (`Args`) and an `exec` that
//! calls the library and prints.

pub mod analyze;
pub mod ensemble;
pub mod generate;
pub mod merge;
pub mod merge_cells;
pub mod packing;
pub mod report;
pub mod verify;
pub mod voronoi;
