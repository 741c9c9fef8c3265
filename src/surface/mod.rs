//! The exact decisions of the local cluster rules: caging (the convex hull
//! of contact directions contains the origin), the free surface of a
//! sphere in 3D (a spherical polytope) and of a disk in 2D (free arcs), and
//! sampling it uniformly. [`caged`] and [`FreeSurface`] choose between 3D
//! and 2D, so that their callers need not.

pub mod free_arcs;
pub mod hull;
pub mod polytope;
pub mod tuning;

use crate::geom::vector::Vec3;
use crate::geom::Dim;
use rand::RngExt;

/// Whether unit `directions` (z = 0 in 2D) lie in no closed hemisphere
/// (half-circle): the origin strictly inside their convex hull, exactly.
pub fn caged(dim: Dim, directions: &[Vec3]) -> bool {
    if dim == Dim::Three {
        hull::caged3(directions)
    } else {
        let flat: Vec<[f64; 2]> = directions.iter().map(|d| [d[0], d[1]]).collect();
        hull::caged2(&flat)
    }
}

/// The free surface of a unit-diameter sphere (3D) or disk (2D, z = 0):
/// where a touching sphere can be placed without overlapping the others.
pub enum FreeSurface {
    Sphere(polytope::FreePolytope),
    Disk(free_arcs::FreeArcs),
}

impl FreeSurface {
    /// The free surface of the sphere at `centre` among `others`.
    pub fn new(dim: Dim, centre: &Vec3, others: &[Vec3]) -> FreeSurface {
        if dim == Dim::Three {
            FreeSurface::Sphere(polytope::FreePolytope::new(centre, others))
        } else {
            let flat: Vec<[f64; 2]> = others.iter().map(|p| [p[0], p[1]]).collect();
            FreeSurface::Disk(free_arcs::FreeArcs::new(&[centre[0], centre[1]], &flat))
        }
    }

    /// No free position is left (decided exactly).
    pub fn saturated(&self) -> bool {
        match self {
            FreeSurface::Sphere(s) => s.saturated(),
            FreeSurface::Disk(a) => a.saturated(),
        }
    }

    /// A uniformly random free direction of an unsaturated surface, or
    /// `None` when the free set is too small for the sampler to hit.
    pub fn sample_unsaturated<R: RngExt>(&self, rng: &mut R) -> Option<Vec3> {
        match self {
            FreeSurface::Sphere(s) => s.sample_unsaturated(rng),
            FreeSurface::Disk(a) => a.sample_unsaturated(rng).map(|x| [x[0], x[1], 0.0]),
        }
    }
}
