//! The mechanical contraction method for a cluster (the design notes,
//! "Mechanical contraction (MCM) cluster"): a central sphere at the origin
//! in a gas of spheres; all positions are scaled towards the origin and the
//! overlaps this makes are removed (there is no wall, and but for the
//! piston the central sphere never moves). When to stop, and how overlaps are removed, are the
//! [`Protocol`]: the paper's rule stops as soon as the bounding radius,
//! recomputed after relaxing, exceeds the one before the contraction; step
//! reduction instead undoes such a contraction and halves the step; the
//! trap turns the contraction into a central load under which the cluster
//! is relaxed to mechanical equilibrium, then unloads it; the piston puts
//! that load on the outer layer only (and lets the central sphere move).

use super::{random_unit, Cluster, ClusterMethod};
use crate::cluster::tuning::{
    CLOSING_LAYER, MAX_CONTRACTIONS, PISTON_MARGIN, TRAP_FACTOR, TRAP_LAST_OVERLAP, TRAP_OVERLAP,
};
use crate::geom::vector::{norm2, scale, sub, Vec3};
use crate::geom::Dim;
use crate::relax::sweeps::sweep;
use crate::relax::{minimise, Outcome, RelaxParams, System};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// When an MCM run stops and how it removes overlaps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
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

impl Protocol {
    /// The name `--protocol` and the JSON use.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Paper => "paper",
            Protocol::PaperFire => "paper-fire",
            Protocol::HalvingSweeps => "halving-sweeps",
            Protocol::Halving => "halving",
            Protocol::Trap => "trap",
            Protocol::Piston => "piston",
        }
    }

    /// Every protocol, in the order of the help.
    pub const ALL: [Protocol; 6] = [
        Protocol::Paper,
        Protocol::PaperFire,
        Protocol::HalvingSweeps,
        Protocol::Halving,
        Protocol::Trap,
        Protocol::Piston,
    ];

    fn halves(self) -> bool {
        matches!(self, Protocol::Halving | Protocol::HalvingSweeps)
    }

    fn converges(self) -> bool {
        matches!(
            self,
            Protocol::PaperFire | Protocol::Halving | Protocol::Trap | Protocol::Piston
        )
    }
}

impl std::str::FromStr for Protocol {
    type Err = crate::UnknownName;

    /// The protocol of a [`Protocol::name`].
    fn from_str(s: &str) -> Result<Protocol, crate::UnknownName> {
        Protocol::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| crate::UnknownName(s.into()))
    }
}

/// The parameters of an MCM cluster, each with the reason for its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct McmParams {
    /// Gas spheres around the central one. Default (for K shells): the
    /// spheres of a ball of radius K + 1.5 diameters at random close
    /// packing, 0.64 (2K + 3)^3 (2D: disks of a disk at 0.82, 0.82 (2K + 3)^2),
    /// so that shells 0 .. K-1 are reported with a closing layer around
    /// them; for the piston a ball [`PISTON_MARGIN`] larger ([`Self::gas`]).
    pub spheres: u32,
    /// Relative contraction per step (the first step, when it halves).
    /// Default 0.01: the overlaps a step makes are then at most about 0.01
    /// x the cluster radius (under 0.05 for these sizes), far below a
    /// radius, so no pair can pass through each other.
    pub step: f64,
    /// Pairwise sweeps per relaxation before it counts as stuck (and the
    /// contraction that caused it is undone). Default 1000: relaxations
    /// that converge take tens of sweeps.
    pub sweeps: u32,
    /// Overlap (1 - distance) that counts as removed. Default 1e-10: four
    /// decades below the smallest contact tolerance reported (1e-6).
    pub overlap: f64,
    /// Initial volume fraction of the gas (uniform in a ball). Default 0.2:
    /// dilute enough to be a gas, dense enough not to waste steps.
    pub initial_phi: f64,
    /// Default [`Protocol::Piston`]: the only protocol whose reported
    /// shells are collectively jammed (proven, [`crate::analysis::rigidity`])
    /// in nearly every cluster; the paper's rule and step reduction stop
    /// while a tenth to a third of the spheres still rattle, and under the
    /// trap's body force a sphere can rest on those inside it without
    /// being held from outside (the README's protocol table).
    pub protocol: Protocol,
    /// Halvings of the step (step reduction). Default 16, as for the
    /// packing: the last step, 0.01 / 2^16 of the radius (under 1e-6 of a
    /// diameter), is below the smallest contact tolerance reported. (The
    /// trap's stages follow from its overlaps, see [`Protocol::Trap`].)
    pub rounds: u32,
}

impl McmParams {
    pub fn defaults(shells: u32, dim: Dim) -> McmParams {
        let protocol = Protocol::Piston;
        McmParams {
            spheres: Self::gas(shells, dim, protocol),
            step: 0.01,
            sweeps: 1000,
            overlap: 1e-10,
            initial_phi: 0.2,
            protocol,
            rounds: 16,
        }
    }

    /// The default gas for K shells: the spheres of a ball of radius
    /// K + 1.5 at random close packing (a closing layer beyond the reported
    /// shells), and for the piston K + 1.5 + [`PISTON_MARGIN`].
    pub fn gas(shells: u32, dim: Dim, protocol: Protocol) -> u32 {
        let margin = if protocol == Protocol::Piston {
            PISTON_MARGIN
        } else {
            0.0
        };
        let side = 2.0 * (shells as f64 + CLOSING_LAYER + margin);
        let spheres = if dim == Dim::Three {
            0.64 * side.powi(3)
        } else {
            0.82 * side * side
        };
        spheres.ceil() as u32
    }
}

/// Default contact tolerance of MCM clusters: relaxations leave gaps, not
/// exact contacts.
pub const MCM_CONTACT_TOL: f64 = 1e-4;

/// The mechanical contraction method: its parameters and the gap below
/// which its spheres count as in contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mcm {
    pub params: McmParams,
    pub contact_tol: f64,
}

impl ClusterMethod for Mcm {
    /// The contraction's own parameters fix the gas, so `shells` is not used.
    fn grow(&self, dim: Dim, _shells: u32, rng: &mut ChaCha8Rng, _: &dyn Fn(u32)) -> Cluster {
        let (mut cluster, run) = mcm_cluster(dim, &self.params, rng);
        cluster.stuck = run.stuck;
        cluster
    }

    fn contact_tol(&self) -> f64 {
        self.contact_tol
    }
}

/// How an MCM run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct McmRun {
    /// Contractions kept (the trap: its stages).
    pub contractions: u32,
    /// Relaxation work: sweeps or FIRE iterations.
    pub work: u64,
    /// The paper's rule: the last contraction could not be relaxed and was
    /// undone. Step reduction: some relaxation could not be completed. The
    /// trap: a stage reached the iteration bound, or the overlaps left
    /// could not be removed.
    pub stuck: bool,
}

/// An MCM cluster in `dim` dimensions.
pub fn mcm_cluster(dim: Dim, params: &McmParams, rng: &mut ChaCha8Rng) -> (Cluster, McmRun) {
    let n = params.spheres as usize + 1;
    let ball = if dim == Dim::Three {
        1.0 / 8.0
    } else {
        1.0 / 4.0
    }; // (d / 2)^dim
    let radius = (n as f64 * ball / params.initial_phi).powf(1.0 / dim.count() as f64);
    let mut p: Vec<Vec3> = vec![[0.0; 3]];
    for _ in 1..n {
        // Uniform in the ball (disk): direction times radius u^(1/dim).
        let r = radius * rng.random::<f64>().powf(1.0 / dim.count() as f64);
        p.push(scale(&random_unit(dim, rng), r));
    }
    let mut run = McmRun {
        contractions: 0,
        work: 0,
        stuck: false,
    };
    if matches!(params.protocol, Protocol::Trap | Protocol::Piston) {
        trap_cluster(dim, &mut p, params, &mut run);
        return (cluster_of(dim, p), run);
    }
    let mut relax = |p: &mut [Vec3]| {
        let (relaxed, work) = relax(p, params);
        run.work += work;
        relaxed
    };
    if !relax(&mut p) {
        run.stuck = true;
    }
    let mut bound = bounding_radius(&p);
    let (mut step, mut halvings, mut tries) = (params.step, 0, 0);
    while tries < MAX_CONTRACTIONS {
        tries += 1;
        let saved = p.clone();
        for q in p.iter_mut().skip(1) {
            *q = scale(q, 1.0 - step);
        }
        let relaxed = relax(&mut p);
        let now = bounding_radius(&p);
        if relaxed && now <= bound {
            run.contractions += 1;
            bound = now;
            continue;
        }
        if !params.protocol.halves() {
            // The paper's rule: stop; a contraction that could not be
            // relaxed is undone, one that grew the radius kept.
            if !relaxed {
                p = saved;
                run.stuck = true;
            } else {
                run.contractions += 1;
            }
            break;
        }
        run.stuck |= !relaxed;
        p = saved;
        halvings += 1;
        if halvings > params.rounds {
            break;
        }
        step *= 0.5;
    }
    (cluster_of(dim, p), run)
}

fn cluster_of(dim: Dim, centres: Vec<Vec3>) -> Cluster {
    Cluster {
        dim,
        built_shell: vec![u32::MAX; centres.len()],
        centres,
        outcomes: Vec::new(),
        unsettled: 0,
        stuck: false,
    }
}

/// The trap protocol. A trap of stiffness k on a ball of radius R at
/// number density rho makes a pressure rho k R^2 / 2 at its centre, which
/// by the virial (p = rho z f d / 6 in 3D, rho z f d / 4 in 2D, z = 2d
/// contacts of force f) means contact forces, and with unit stiffness
/// overlaps, of k R^2 / 2. The first trap makes those [`TRAP_OVERLAP`],
/// with R the radius the spheres fill at random close packing; the trap is
/// lightened until its overlaps would be [`TRAP_LAST_OVERLAP`], then taken
/// away and the overlaps left removed. Each stage runs until the energy's
/// plateau ([`fire_params`]); the trap's energy, far above the contacts'
/// (in a piston cluster 20 times in the first stage, 2e6 times in the
/// last), dominates it, so the later stages end after one to three
/// windows with net forces of 1 to 10 % of the contact forces: a gradual
/// unloading. Scaling the plateau to the contacts' energy, to reach each
/// equilibrium, took 5.7 times the iterations (benches/README.md).
fn trap_cluster(dim: Dim, p: &mut [Vec3], params: &McmParams, run: &mut McmRun) {
    let n = p.len() as f64;
    let radius = if dim == Dim::Three {
        (n / (8.0 * 0.64)).cbrt()
    } else {
        (n / (4.0 * 0.82)).sqrt()
    };
    // The piston loads the spheres beyond radius - CLOSING_LAYER; a layer
    // of thickness t under it makes a pressure rho k t^2 / 2 inside, as a
    // trap does at its centre with t the radius.
    let piston = params.protocol == Protocol::Piston;
    let (trap_radius, loaded) = if piston {
        let inner = (radius - CLOSING_LAYER).max(0.0);
        (inner, radius - inner)
    } else {
        (0.0, radius)
    };
    let mut system = System {
        fixed: if piston { 0 } else { 1 },
        trap: 2.0 * TRAP_OVERLAP / (loaded * loaded),
        trap_radius,
        ..System::spheres(None, 1.0)
    };
    let relax = fire_params(params);
    let mut overlap = TRAP_OVERLAP;
    loop {
        let r = minimise(p, &system, &relax);
        run.work += r.iterations;
        run.stuck |= r.outcome == Outcome::Unconverged;
        run.contractions += 1;
        if overlap <= TRAP_LAST_OVERLAP {
            break;
        }
        system.trap /= TRAP_FACTOR;
        overlap /= TRAP_FACTOR;
    }
    system.trap = 0.0;
    let r = minimise(p, &system, &relax);
    run.work += r.iterations;
    run.stuck |= r.outcome != Outcome::Relaxed;
    if piston {
        let c = p[0];
        for q in p.iter_mut() {
            *q = sub(q, &c);
        }
    }
}

fn bounding_radius(p: &[Vec3]) -> f64 {
    p.iter().map(|q| norm2(q).sqrt()).fold(0.0, f64::max)
}

/// FIRE's stopping rules for a cluster: those of packings, with the
/// plateau's window scaled to the cluster. A cluster 9 diameters across is
/// crossed by sound in about 25 iterations at the largest step; 200
/// iterations are 8 crossings (1000 are 40 for the smallest packings), and
/// the decline allowed in them is the packings' rate, 1e-6 per iteration.
fn fire_params(params: &McmParams) -> RelaxParams {
    let packings = RelaxParams::default();
    let window = 200;
    RelaxParams {
        overlap: params.overlap,
        window,
        decline: packings.decline * window as f64 / packings.window as f64,
        ..packings
    }
}

/// Removes the overlaps of `p` (the central sphere, index 0, fixed) by the
/// protocol's relaxation: pairwise sweeps ([`crate::relax::sweeps`]) or
/// FIRE to convergence ([`crate::relax`]). Returns whether every overlap
/// was removed, and the sweeps or iterations used.
fn relax(p: &mut [Vec3], params: &McmParams) -> (bool, u64) {
    if params.protocol.converges() {
        let relax = fire_params(params);
        let system = System {
            fixed: 1,
            ..System::spheres(None, 1.0)
        };
        let r = minimise(p, &system, &relax);
        (r.outcome == Outcome::Relaxed, r.iterations)
    } else {
        let (relaxed, sweeps) = sweep(p, &None, 1.0, 1, params.overlap, params.sweeps);
        (relaxed, sweeps as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::vector::sub;
    use rand::SeedableRng;

    #[test]
    fn names_are_the_json_names() {
        for p in Protocol::ALL {
            assert_eq!(serde_json::to_value(p).unwrap(), p.name());
        }
    }

    /// Every protocol in 3D and 2D: the central sphere stays, no overlap
    /// is left beyond the tolerance, disks stay in the plane, and a seed
    /// fixes the cluster.
    #[test]
    fn the_central_sphere_stays_and_no_overlap_is_left() {
        for protocol in Protocol::ALL {
            for dim in [Dim::Three, Dim::Two] {
                let params = McmParams {
                    spheres: 120,
                    protocol,
                    ..McmParams::defaults(3, dim)
                };
                let (c, run) = mcm_cluster(dim, &params, &mut ChaCha8Rng::seed_from_u64(3));
                assert_eq!(c.centres[0], [0.0; 3]);
                assert_eq!(c.centres.len(), 121);
                assert!(!run.stuck, "{protocol:?} {dim}D: {run:?}");
                assert!(run.contractions > 10, "{protocol:?} {dim}D: {run:?}");
                for i in 0..c.centres.len() {
                    assert!(dim == Dim::Three || c.centres[i][2] == 0.0);
                    for j in 0..i {
                        let d = norm2(&sub(&c.centres[i], &c.centres[j])).sqrt();
                        assert!(
                            d >= 1.0 - params.overlap - 1e-12,
                            "{protocol:?} {dim}D: {i} and {j} at {d}"
                        );
                    }
                }
                let (again, _) = mcm_cluster(dim, &params, &mut ChaCha8Rng::seed_from_u64(3));
                assert_eq!(again.centres, c.centres);
            }
        }
    }

    /// The piston's purpose: the reported shells come out collectively
    /// jammed (proven), in 3D and 2D.
    #[test]
    fn the_piston_jams_the_reported_shells() {
        use crate::analysis::measure;
        use crate::analysis::rigidity::Collective;
        for dim in [Dim::Three, Dim::Two] {
            let params = McmParams::defaults(3, dim);
            let verdicts: Vec<_> = (1..=6)
                .map(|seed| {
                    let (c, _) = mcm_cluster(dim, &params, &mut ChaCha8Rng::seed_from_u64(seed));
                    let r = measure(seed, dim, &c.centres, 3, MCM_CONTACT_TOL).unwrap();
                    r.collective.unwrap()
                })
                .collect();
            let jammed = verdicts
                .iter()
                .filter(|&&v| v == Collective::Jammed)
                .count();
            assert!(jammed >= 5, "{dim}D: {verdicts:?}");
        }
    }

    /// Step reduction ends where the paper's rule would go on no further:
    /// it keeps at least the paper's contractions' worth of compression, so
    /// its cluster is no larger (the protocols share the start).
    #[test]
    fn step_reduction_compresses_at_least_as_far_as_the_paper() {
        for dim in [Dim::Three, Dim::Two] {
            let radius = |protocol| {
                let params = McmParams {
                    spheres: 120,
                    protocol,
                    ..McmParams::defaults(3, dim)
                };
                let (c, _) = mcm_cluster(dim, &params, &mut ChaCha8Rng::seed_from_u64(5));
                bounding_radius(&c.centres)
            };
            assert!(radius(Protocol::HalvingSweeps) <= radius(Protocol::Paper) + 1e-9);
        }
    }
}
