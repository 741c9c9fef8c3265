//! Dense random packings in a periodic cube by the modified mechanical
//! contraction method (the design notes, "Modified MCM packing"): the
//! diameters grow in a fixed box and each growth step is relaxed by
//! minimising the overlap energy ([`crate::relax`]); when a step cannot be
//! relaxed (the energy stops at a plateau above zero: jammed) the box is
//! enlarged by that step and the step halved, for a fixed number of such
//! rounds. The volume fraction climbs to a plateau, the jamming density of
//! the protocol, and the packing returned is the last relaxed state: hard
//! spheres within the overlap tolerance, their contacts within about the
//! last step of touching.

use crate::geom::neighbours::{min_image, pairs};
use crate::geom::vector::{norm2, Vec3};
use crate::relax::{minimise, Outcome, RelaxParams, System};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The parameters, each with the reason for its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackingParams {
    pub spheres: usize,
    pub seed: u64,
    /// Volume fraction of the random start (sequential random insertion,
    /// no overlaps). Default 0.05: far below where insertion slows down.
    pub initial_phi: f64,
    /// First relative growth of the diameter per step. Default 0.01: the
    /// overlaps a step makes are at most 1 % of a diameter, so no two
    /// spheres can pass through each other while they are removed.
    pub growth: f64,
    /// When a relaxation stops: overlap tolerance, force balance of a
    /// jammed plateau, iteration bound ([`RelaxParams`]'s defaults).
    pub relax: RelaxParams,
    /// Rounds of box enlargement (each halves the growth step). Default 16:
    /// the last growth step is 0.01 / 2^16, about 1.5e-7 of a diameter, so
    /// spheres that touch in the jammed state are within that of contact in
    /// the packing, below the smallest contact tolerance analysed (1e-6).
    pub rounds: u32,
}

impl PackingParams {
    pub fn new(spheres: usize, seed: u64) -> PackingParams {
        PackingParams {
            spheres,
            seed,
            initial_phi: 0.05,
            growth: 0.01,
            relax: RelaxParams::default(),
            rounds: 16,
        }
    }
}

/// Fewest spheres a packing takes: the pair list's reach (1.15 diameters)
/// must stay below half the box at any density up to 0.74.
pub const MIN_SPHERES: usize = 32;

/// One point of the volume fraction against the diameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub diameter: f64,
    pub side: f64,
    pub phi: f64,
}

/// One relaxation of the protocol: where, how it ended, at what cost.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    pub phi: f64,
    pub outcome: Outcome,
    pub iterations: u64,
    /// Energy per sphere at the end (U = sum (1 - r/d)^2).
    pub energy: f64,
}

/// A finished packing: positions in [0, side)^3, all spheres of `diameter`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    pub params: PackingParams,
    pub side: f64,
    pub diameter: f64,
    pub phi: f64,
    /// Largest overlap left, relative to the diameter.
    pub max_overlap: f64,
    pub positions: Vec<Vec3>,
    pub curve: Vec<CurvePoint>,
    pub growth_steps: u64,
    /// FIRE iterations over all relaxations.
    pub iterations: u64,
    /// Relaxations that reached the iteration bound (counted as jammed).
    pub unconverged: u64,
    /// Energy per sphere of the last jammed state (U = sum (1 - r/d)^2).
    pub jammed_energy: f64,
    /// Every relaxation in order.
    pub steps: Vec<Step>,
}

fn phi(n: usize, d: f64, side: f64) -> f64 {
    n as f64 * std::f64::consts::PI / 6.0 * d.powi(3) / side.powi(3)
}

/// Runs the modified MCM; `on_round(round, phi)` reports progress.
pub fn pack(params: &PackingParams, on_round: &dyn Fn(u32, f64)) -> Packing {
    let n = params.spheres;
    assert!(
        n >= MIN_SPHERES,
        "a packing takes at least {MIN_SPHERES} spheres"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    // Unit number density: side n^(1/3).
    let mut side = (n as f64).cbrt();
    let mut d = (6.0 * params.initial_phi / std::f64::consts::PI).cbrt();
    let mut p = random_start(n, side, d, &mut rng);
    let mut growth = params.growth;
    let mut curve = vec![CurvePoint {
        diameter: d,
        side,
        phi: phi(n, d, side),
    }];
    let (mut growth_steps, mut iterations, mut unconverged) = (0u64, 0u64, 0u64);
    let mut steps = Vec::new();
    let mut jammed_energy = 0.0;
    let mut good = (p.clone(), side, d);
    let mut relax = |p: &mut [Vec3], side: f64, d: f64| {
        let r = minimise(p, &System::spheres(Some([side; 3]), d), &params.relax);
        iterations += r.iterations;
        steps.push(Step {
            phi: phi(n, d, side),
            outcome: r.outcome,
            iterations: r.iterations,
            energy: r.energy,
        });
        unconverged += (r.outcome == Outcome::Unconverged) as u64;
        if r.outcome != Outcome::Relaxed {
            jammed_energy = r.energy;
        }
        r.outcome == Outcome::Relaxed
    };
    let mut round = 0;
    while round < params.rounds {
        d *= 1.0 + growth;
        growth_steps += 1;
        if relax(&mut p, side, d) {
            good = (p.clone(), side, d);
            curve.push(CurvePoint {
                diameter: d,
                side,
                phi: phi(n, d, side),
            });
            continue;
        }
        // Jammed: enlarge the box by the step that failed, halve the step.
        round += 1;
        for q in p.iter_mut() {
            *q = q.map(|x| x * (1.0 + growth));
        }
        side *= 1.0 + growth;
        growth *= 0.5;
        if relax(&mut p, side, d) {
            good = (p.clone(), side, d);
        } else {
            (p, side, d) = good.clone();
        }
        on_round(round, phi(n, d, side));
    }
    let (positions, side, d) = good;
    let max_overlap = max_overlap(&positions, side, d);
    Packing {
        params: *params,
        side,
        diameter: d,
        phi: phi(n, d, side),
        max_overlap,
        positions,
        curve,
        growth_steps,
        iterations,
        unconverged,
        jammed_energy,
        steps,
    }
}

/// Random sequential insertion of n non-overlapping spheres.
fn random_start(n: usize, side: f64, d: f64, rng: &mut ChaCha8Rng) -> Vec<Vec3> {
    let mut grid = PeriodicGrid::new(side, d);
    let mut p: Vec<Vec3> = Vec::with_capacity(n);
    while p.len() < n {
        let q = [0, 1, 2].map(|_| rng.random::<f64>() * side);
        if grid
            .near(&q)
            .iter()
            .all(|&j| distance2(&q, &p[j], side) >= d * d)
        {
            grid.insert(&q, p.len());
            p.push(q);
        }
    }
    p
}

/// Minimum-image squared distance.
pub fn distance2(a: &Vec3, b: &Vec3, side: f64) -> f64 {
    norm2(&min_image(a, b, Some([side; 3])))
}

/// The largest overlap left, relative to the diameter.
pub fn max_overlap(p: &[Vec3], side: f64, d: f64) -> f64 {
    pairs(p, Some([side; 3]), d)
        .iter()
        .map(|&(i, j)| (d - distance2(&p[i], &p[j], side).sqrt()) / d)
        .fold(0.0, f64::max)
}

/// Cells of side at least `reach` over the periodic cube, filled as the
/// random start inserts spheres; with fewer than three per side every
/// sphere is everyone's neighbour.
struct PeriodicGrid {
    per_side: usize,
    side: f64,
    cells: Vec<Vec<usize>>,
}

impl PeriodicGrid {
    fn new(side: f64, reach: f64) -> PeriodicGrid {
        let per_side = ((side / reach).floor() as usize).max(1);
        let per_side = if per_side < 3 { 1 } else { per_side };
        PeriodicGrid {
            per_side,
            side,
            cells: vec![Vec::new(); per_side.pow(3)],
        }
    }

    fn coords(&self, q: &Vec3) -> [usize; 3] {
        q.map(|x| {
            ((x.rem_euclid(self.side) / self.side * self.per_side as f64) as usize)
                .min(self.per_side - 1)
        })
    }

    fn insert(&mut self, q: &Vec3, i: usize) {
        let c = self.coords(q);
        let m = self.per_side;
        self.cells[(c[0] * m + c[1]) * m + c[2]].push(i);
    }

    fn near(&self, q: &Vec3) -> Vec<usize> {
        let m = self.per_side;
        if m == 1 {
            return self.cells[0].clone();
        }
        let c = self.coords(q);
        let mut out = Vec::new();
        for dx in [m - 1, 0, 1] {
            for dy in [m - 1, 0, 1] {
                for dz in [m - 1, 0, 1] {
                    let k = (((c[0] + dx) % m) * m + (c[1] + dy) % m) * m + (c[2] + dz) % m;
                    out.extend_from_slice(&self.cells[k]);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_packing_climbs_to_a_plateau_without_overlap() {
        let params = PackingParams {
            rounds: 8,
            ..PackingParams::new(100, 3)
        };
        let packing = pack(&params, &|_, _| {});
        assert!(
            packing.max_overlap <= params.relax.overlap * 1.000001,
            "{}",
            packing.max_overlap
        );
        assert!(
            packing.phi > 0.5 && packing.phi < 0.7405,
            "phi {}",
            packing.phi
        );
        let curve = &packing.curve;
        assert!(curve.windows(2).all(|w| w[1].diameter > w[0].diameter));
        assert!(curve.first().unwrap().phi < 0.06);
        assert!(packing
            .positions
            .iter()
            .all(|q| q.iter().all(|&x| (0.0..packing.side).contains(&x))));
        assert_eq!(
            pack(&params, &|_, _| {}),
            packing,
            "a seed fixes the packing"
        );
    }
}
