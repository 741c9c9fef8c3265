//! Clusters of unit-diameter spheres (3D) or disks (2D) grown around a
//! central sphere at the origin, one file per method behind one trait,
//! [`ClusterMethod`]: the local rules caging and parking ([`local`]), drop
//! and roll ([`droproll`]) and the mechanical contraction method
//! ([`mcm`]). [`MethodConfig`] is a method with its parameters. 2D
//! clusters are stored with z = 0.
//!
//! A fifth method is a file with a type that implements [`ClusterMethod`],
//! a value of [`Method`] and a variant of [`MethodConfig`].

pub mod droproll;
mod grid;
pub mod local;
pub mod mcm;
pub mod tuning;

use crate::geom::vector::{norm2, sub, Vec3};
use crate::geom::Dim;
use droproll::{default_drops, DropRoll};
use local::Rule;
use mcm::{Mcm, McmParams, MCM_CONTACT_TOL};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Gap below which two spheres placed by construction are in contact: they
/// are stored at distance 1 up to rounding.
pub const CONTACT_GAP: f64 = 1e-9;

/// A way of growing a cluster.
pub trait ClusterMethod: Sync {
    /// Grows a cluster in `dim` (3 or 2) dimensions with `shells` shells
    /// around the central sphere (shell `shells` closes the cells of the
    /// one inside it), drawing from `rng` alone. A method that grows shell
    /// by shell calls `grown(k)` as shell k is complete.
    fn grow(&self, dim: Dim, shells: u32, rng: &mut ChaCha8Rng, grown: &dyn Fn(u32)) -> Cluster;

    /// The gap below which its spheres are in contact.
    fn contact_tol(&self) -> f64 {
        CONTACT_GAP
    }
}

/// How a cluster is made (also the values of `--method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Add random touching spheres until each sphere is caged.
    Cage,
    /// Add random touching spheres until each sphere is saturated.
    Park,
    /// Park the first shell, then drop spheres and roll them to rest under
    /// a central gravity.
    DropRoll,
    /// Contract a gas of spheres around the central one (held or free, by protocol).
    Mcm,
}

impl Method {
    /// Every method, in the order tables and the report show them.
    pub const ALL: [Method; 4] = [Method::Cage, Method::Park, Method::DropRoll, Method::Mcm];

    /// The name users type and files carry (`--method`, the JSON).
    pub fn name(self) -> &'static str {
        match self {
            Method::Cage => "cage",
            Method::Park => "park",
            Method::DropRoll => "droproll",
            Method::Mcm => "mcm",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = crate::UnknownName;

    /// The method of a [`Method::name`].
    fn from_str(s: &str) -> Result<Method, crate::UnknownName> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| crate::UnknownName(s.into()))
    }
}

/// Shells grown when none are asked for: the outer one only closes the
/// cells of the one inside it, so three report the central sphere and
/// shells 1 and 2.
pub const DEFAULT_SHELLS: u32 = 3;

/// A method with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MethodConfig {
    Cage,
    Park,
    DropRoll(DropRoll),
    Mcm(Mcm),
}

impl MethodConfig {
    /// `method` with its default parameters for `shells` shells in `dim`
    /// dimensions.
    pub fn defaults(method: Method, dim: Dim, shells: u32) -> MethodConfig {
        match method {
            Method::Cage => MethodConfig::Cage,
            Method::Park => MethodConfig::Park,
            Method::DropRoll => MethodConfig::DropRoll(DropRoll {
                drops: default_drops(dim),
            }),
            Method::Mcm => MethodConfig::Mcm(Mcm {
                params: McmParams::defaults(shells, dim),
                contact_tol: MCM_CONTACT_TOL,
            }),
        }
    }

    /// Which method this is.
    pub fn kind(&self) -> Method {
        match self {
            MethodConfig::Cage => Method::Cage,
            MethodConfig::Park => Method::Park,
            MethodConfig::DropRoll(_) => Method::DropRoll,
            MethodConfig::Mcm(_) => Method::Mcm,
        }
    }

    /// The method's name, as [`Method::name`].
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// What grows its clusters.
    pub fn grower(&self) -> &dyn ClusterMethod {
        match self {
            MethodConfig::Cage => &Rule::Cage,
            MethodConfig::Park => &Rule::Park,
            MethodConfig::DropRoll(d) => d,
            MethodConfig::Mcm(m) => m,
        }
    }
}

/// What became of a sphere that was grown around.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Caged (cage) or saturated (park).
    Done,
    /// Cage: the free surface ran out (exactly) before it was caged.
    Uncageable,
    /// The free surface was not empty but too small for the sampler to hit.
    TooSmallToSample,
}

/// A grown cluster.
#[derive(Clone, Debug)]
pub struct Cluster {
    /// 3 or 2.
    pub dim: Dim,
    pub centres: Vec<Vec3>,
    /// Construction shell of each sphere.
    pub built_shell: Vec<u32>,
    /// For each sphere grown around (shells 0 .. shells - 1), its outcome.
    pub outcomes: Vec<(u32, Outcome)>,
    /// Spheres given up and not kept (drop and roll: not settled).
    pub unsettled: u32,
    /// MCM: the run met a relaxation it could not complete.
    pub stuck: bool,
}

/// Uniform on the unit sphere (3D) or circle (2D, z = 0).
pub fn random_unit(dim: Dim, rng: &mut ChaCha8Rng) -> Vec3 {
    if dim == Dim::Three {
        random_direction(rng)
    } else {
        let t = std::f64::consts::TAU * rng.random::<f64>();
        [t.cos(), t.sin(), 0.0]
    }
}

/// Uniform on the unit sphere: a uniform point of the ball, normalised.
pub fn random_direction(rng: &mut ChaCha8Rng) -> Vec3 {
    loop {
        let v = [0, 1, 2].map(|_| 2.0 * rng.random::<f64>() - 1.0);
        let r2 = norm2(&v);
        if r2 > 1e-6 && r2 <= 1.0 {
            let r = r2.sqrt();
            return v.map(|x| x / r);
        }
    }
}

/// Unit directions to the spheres in contact with the one at `centre`.
pub fn contact_directions(centre: &Vec3, others: &[Vec3]) -> Vec<Vec3> {
    others
        .iter()
        .filter_map(|q| {
            let d = sub(q, centre);
            let r = norm2(&d).sqrt();
            ((r - 1.0).abs() <= CONTACT_GAP).then(|| d.map(|x| x / r))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_names_are_the_json_names() {
        for m in Method::ALL {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
            assert_eq!(MethodConfig::defaults(m, Dim::Three, 3).kind(), m);
        }
    }
}
