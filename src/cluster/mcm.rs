//! The mechanical contraction method for a cluster (the design notes,
//! "Mechanical contraction (MCM) cluster"): a central sphere fixed at the
//! origin in a gas of spheres; all positions are scaled towards the origin,
//! overlaps are removed by moving pairs apart along their line of centres
//! (the central sphere never moves, there is no wall), and the run stops
//! when the bounding radius, recomputed after relaxing, exceeds the one
//! before the contraction.

use super::{random_unit, Cluster};
use crate::geom::vector::{norm2, scale, Vec3};
use crate::relax::sweeps::sweep;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The parameters of an MCM cluster, each with the reason for its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct McmParams {
    /// Gas spheres around the central one. Default (for K shells): the
    /// spheres of a ball of radius K + 1.5 diameters at random close
    /// packing, 0.64 (2K + 3)^3 (2D: disks of a disk at 0.82, 0.82 (2K + 3)^2),
    /// so that shells 0 .. K-1 are reported with a closing layer around them.
    pub spheres: u32,
    /// Relative contraction per step. Default 0.01: the overlaps a step makes
    /// are then at most about 0.01 x the cluster radius (under 0.05 for
    /// these sizes), far below a radius, so no pair can pass through each
    /// other and a few sweeps resolve them.
    pub step: f64,
    /// Sweeps per relaxation before it counts as stuck (and the contraction
    /// that caused it is undone). Default 1000: relaxations that converge
    /// take tens of sweeps; only jammed ones reach this.
    pub sweeps: u32,
    /// Overlap (1 - distance) that counts as removed. Default 1e-10: four
    /// decades below the smallest contact tolerance reported (1e-6).
    pub overlap: f64,
    /// Initial volume fraction of the gas (uniform in a ball). Default 0.2:
    /// dilute enough to be a gas, dense enough not to waste steps.
    pub initial_phi: f64,
}

impl McmParams {
    pub fn defaults(shells: u32, dim: usize) -> McmParams {
        let side = 2.0 * shells as f64 + 3.0;
        let spheres = if dim == 3 {
            0.64 * side.powi(3)
        } else {
            0.82 * side * side
        };
        McmParams {
            spheres: spheres.ceil() as u32,
            step: 0.01,
            sweeps: 1000,
            overlap: 1e-10,
            initial_phi: 0.2,
        }
    }
}

/// Default contact tolerance of MCM clusters (see `--contact-tol`).
pub const MCM_CONTACT_TOL: f64 = 1e-4;

/// Contractions after which a run is cut off (it always stopped far
/// earlier in practice; this only guarantees termination).
const MAX_CONTRACTIONS: u32 = 100_000;

/// How an MCM run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct McmRun {
    pub contractions: u32,
    pub sweeps: u64,
    /// The last contraction could not be relaxed and was undone.
    pub stuck: bool,
}

/// An MCM cluster in `dim` dimensions.
pub fn mcm_cluster(dim: usize, params: &McmParams, rng: &mut ChaCha8Rng) -> (Cluster, McmRun) {
    let n = params.spheres as usize + 1;
    let ball = if dim == 3 { 1.0 / 8.0 } else { 1.0 / 4.0 }; // (d / 2)^dim
    let radius = (n as f64 * ball / params.initial_phi).powf(1.0 / dim as f64);
    let mut p: Vec<Vec3> = vec![[0.0; 3]];
    for _ in 1..n {
        // Uniform in the ball (disk): direction times radius u^(1/dim).
        let r = radius * rng.random::<f64>().powf(1.0 / dim as f64);
        p.push(scale(&random_unit(dim, rng), r));
    }
    let mut run = McmRun {
        contractions: 0,
        sweeps: 0,
        stuck: false,
    };
    run.sweeps += relax(&mut p, params).1 as u64;
    let mut bound = bounding_radius(&p);
    while run.contractions < MAX_CONTRACTIONS {
        let saved = p.clone();
        for q in p.iter_mut().skip(1) {
            *q = scale(q, 1.0 - params.step);
        }
        run.contractions += 1;
        let (relaxed, sweeps) = relax(&mut p, params);
        run.sweeps += sweeps as u64;
        if !relaxed {
            p = saved;
            run.stuck = true;
            break;
        }
        let now = bounding_radius(&p);
        if now > bound {
            break;
        }
        bound = now;
    }
    let cluster = Cluster {
        dim,
        built_shell: vec![u32::MAX; p.len()],
        centres: p,
        outcomes: Vec::new(),
        unsettled: 0,
    };
    (cluster, run)
}

fn bounding_radius(p: &[Vec3]) -> f64 {
    p.iter().map(|q| norm2(q).sqrt()).fold(0.0, f64::max)
}

/// The pairwise sweeps of [`crate::relax::sweeps`] (the central sphere,
/// index 0, never moves).
fn relax(p: &mut [Vec3], params: &McmParams) -> (bool, u32) {
    sweep(p, &None, 1.0, 1, params.overlap, params.sweeps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::vector::sub;
    use rand::SeedableRng;

    #[test]
    fn the_central_sphere_stays_and_no_overlap_is_left() {
        for dim in [3, 2] {
            let params = McmParams {
                spheres: 120,
                ..McmParams::defaults(3, dim)
            };
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let (c, run) = mcm_cluster(dim, &params, &mut rng);
            assert_eq!(c.centres[0], [0.0; 3]);
            assert_eq!(c.centres.len(), 121);
            assert!(
                run.contractions > 10 && run.contractions < MAX_CONTRACTIONS,
                "{run:?}"
            );
            for i in 0..c.centres.len() {
                assert!(dim == 3 || c.centres[i][2] == 0.0);
                for j in 0..i {
                    let d = norm2(&sub(&c.centres[i], &c.centres[j])).sqrt();
                    assert!(
                        d >= 1.0 - params.overlap - 1e-12,
                        "{dim}D: {i} and {j} at {d}"
                    );
                }
            }
        }
    }
}
