//! The options that name a choice, as clap's enums: each the library's
//! enum under the names the command line takes, with the help it shows
//! (the library's enums parse their names with `FromStr`, for Python).

use vorocage::check::families::Family;
use vorocage::cluster::mcm::Protocol;
use vorocage::cluster::Method;
use vorocage::report::cells::CellsFormat;

/// How a cluster is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Add random touching spheres until each sphere is caged.
    Cage,
    /// Add random touching spheres until each sphere is saturated.
    Park,
    /// Park the first shell, then drop spheres and roll them to rest under
    /// a central gravity.
    #[value(name = "droproll")]
    DropRoll,
    /// Contract a gas of spheres around the central one (held or free, by protocol).
    Mcm,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Cage => Method::Cage,
            MethodArg::Park => Method::Park,
            MethodArg::DropRoll => Method::DropRoll,
            MethodArg::Mcm => Method::Mcm,
        }
    }
}

/// When an MCM run stops and how it removes overlaps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProtocolArg {
    /// The paper's rule on pairwise sweeps: stop when the bounding radius
    /// after relaxing is larger than before the contraction.
    Paper,
    /// The paper's rule, each contraction relaxed to convergence by FIRE.
    PaperFire,
    /// Step reduction on pairwise sweeps: a contraction that grows the
    /// bounding radius (or cannot be relaxed) is undone and the step
    /// halved, for a fixed number of halvings.
    HalvingSweeps,
    /// Step reduction, each contraction relaxed to convergence by FIRE.
    Halving,
    /// Contraction as a load: contracting every position by s is a step
    /// down the potential s |p|^2 / 2, so the spheres are put in a harmonic
    /// trap around the central one and relaxed in it by FIRE; the trap is
    /// lightened stage by stage, then taken away and the small overlaps it
    /// leaves removed.
    Trap,
    /// The trap's stages with the load on the closing layer only: a soft
    /// spherical piston pulls the spheres beyond the reported region
    /// inwards, so the inner spheres are pressed by their neighbours alone,
    /// with no body force, as inside a packing compressed at its boundary.
    /// The central sphere moves too: held, it need not be in balance, and
    /// in a sixth of the clusters it could move alone at the end. The
    /// cluster is moved back to put it at the origin.
    Piston,
}

impl From<ProtocolArg> for Protocol {
    fn from(p: ProtocolArg) -> Protocol {
        match p {
            ProtocolArg::Paper => Protocol::Paper,
            ProtocolArg::PaperFire => Protocol::PaperFire,
            ProtocolArg::HalvingSweeps => Protocol::HalvingSweeps,
            ProtocolArg::Halving => Protocol::Halving,
            ProtocolArg::Trap => Protocol::Trap,
            ProtocolArg::Piston => Protocol::Piston,
        }
    }
}

/// How the cells are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// index volume neighbour-count
    Text,
    /// index volume neighbour-count neighbour... (the cross-check table)
    Table,
    /// per cell: volume, neighbours, facet areas
    Json,
    /// CSV with a header row: index,volume,neighbour_count,neighbours (the
    /// neighbours' indices separated by spaces; volume empty when unbounded)
    Csv,
}

impl From<FormatArg> for CellsFormat {
    fn from(f: FormatArg) -> CellsFormat {
        match f {
            FormatArg::Text => CellsFormat::Text,
            FormatArg::Table => CellsFormat::Table,
            FormatArg::Json => CellsFormat::Json,
            FormatArg::Csv => CellsFormat::Csv,
        }
    }
}

/// A generated input family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FamilyArg {
    /// Uniform random in the cube [0, side)^3.
    Uniform,
    /// Simple cubic lattice block, spacing `side / cells`.
    Sc,
    /// Body-centred cubic lattice block.
    Bcc,
    /// Face-centred cubic lattice block.
    Fcc,
    /// Uniform random directions on the sphere of radius side / 2 around the
    /// cube's centre (cospherical up to rounding), plus the centre.
    Sphere,
    /// Uniform random points, each with a twin 1e-15 x side away.
    NearDuplicates,
    /// The sphere centres of a cluster grown by caging to three shells
    /// (unit diameter; `n`, `cells`, `side` unused).
    CageCluster,
}

impl From<FamilyArg> for Family {
    fn from(f: FamilyArg) -> Family {
        match f {
            FamilyArg::Uniform => Family::Uniform,
            FamilyArg::Sc => Family::Sc,
            FamilyArg::Bcc => Family::Bcc,
            FamilyArg::Fcc => Family::Fcc,
            FamilyArg::Sphere => Family::Sphere,
            FamilyArg::NearDuplicates => Family::NearDuplicates,
            FamilyArg::CageCluster => Family::CageCluster,
        }
    }
}
