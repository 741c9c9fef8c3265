//! The one overlap relaxation of the collective methods (MCM clusters and
//! modified MCM packings): equal spheres in open space or a periodic box,
//! some held in place, in open space optionally in a central harmonic trap
//! ([`System`]).
//!
//! [`minimise`] runs FIRE (Bitzek et al., PRL 97, 170201, 2006, in the form
//! of FIRE 2.0: Guénolé et al., Comput. Mater. Sci. 175, 109584, 2020, with
//! the semi-implicit Euler step) on the harmonic overlap energy
//! U = 1/2 sum over overlapping pairs of (d - r)^2 (unit stiffness and
//! mass; the same minima as sum (1 - r/d)^2), plus the trap's. It ends in
//! one of three ways: every overlap is within the tolerance (relaxed); the
//! energy stops at a plateau above zero (jammed: no sphere's net force is
//! more than a vanishing fraction of the mean contact force, or the energy
//! no longer falls); or the iteration bound. Unlike pairwise moves, whose
//! convergence slows as the box grows, FIRE's cost to a given force
//! balance hardly depends on N.
//!
//! Forces and every global sum are taken over fixed chunks of spheres
//! (their size set by the number of spheres alone) and then in chunk
//! order, so results are bit-identical on any number of threads.
//! [`sweeps`] keeps the pairwise moves along lines of centres of the
//! original MCM.

pub mod pair_list;
pub mod sweeps;
pub mod tuning;

use crate::geom::hilbert::hilbert_order;
use crate::geom::vector::{dot, norm2, Vec3};
use crate::relax::tuning::{fire, CHUNK, RELAX_PARALLEL_FROM, SKIN};
use pair_list::{separation, PairList, Sides};
use serde::{Deserialize, Serialize};

/// What is minimised: spheres of diameter `diameter` (times `sizes[i]`
/// for sphere i when `sizes` is not empty) in open space or a periodic
/// box, the first `fixed` held in place, and, in open space, a harmonic
/// trap of stiffness `trap` pulling every moving sphere towards the origin
/// (energy trap |p|^2 / 2; 0 for none); with a `trap_radius` R0 > 0 the
/// trap pulls only the spheres beyond R0, towards that sphere (energy
/// trap (|p| - R0)^2 / 2 outside it), a soft spherical piston.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct System<'a> {
    pub sides: Sides,
    pub diameter: f64,
    pub sizes: &'a [f64],
    pub fixed: usize,
    pub trap: f64,
    pub trap_radius: f64,
}

impl System<'static> {
    /// Equal spheres, none held, no trap.
    pub fn spheres(sides: Sides, diameter: f64) -> System<'static> {
        System {
            sides,
            diameter,
            sizes: &[],
            fixed: 0,
            trap: 0.0,
            trap_radius: 0.0,
        }
    }
}

impl System<'_> {
    /// The smallest and largest size (1 for equal spheres).
    fn size_range(&self) -> (f64, f64) {
        if self.sizes.is_empty() {
            return (1.0, 1.0);
        }
        self.sizes
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &s| {
                (lo.min(s), hi.max(s))
            })
    }

    /// FIRE's largest step: [`fire::DT_MAX`] for equal spheres; for unequal
    /// ones the same stability bound 2 / sqrt(2 z) with z bounded by the
    /// caps the smallest spheres cut on the largest's sphere of contact
    /// (at most 2 / (1 - cos t) of half-angle t, sin t = s / (S + s)),
    /// with a 2 % margin. Unit masses: only the step depends on the sizes.
    fn dt_max(&self) -> f64 {
        if self.sizes.is_empty() {
            return fire::DT_MAX;
        }
        let (lo, hi) = self.size_range();
        let sin = lo / (lo + hi);
        let contacts = (2.0 / (1.0 - (1.0 - sin * sin).sqrt())).floor();
        fire::DT_MAX.min(0.98 * 2.0 / (2.0 * contacts).sqrt())
    }
}

/// The contact distance of spheres i and j: the system's diameter for
/// equal spheres, else their mean diameter.
#[inline]
pub fn contact(d: f64, sizes: &[f64], i: usize, j: usize) -> f64 {
    if sizes.is_empty() {
        d
    } else {
        d * 0.5 * (sizes[i] + sizes[j])
    }
}

/// When a minimisation stops.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RelaxParams {
    /// Overlap, relative to the diameter, that counts as removed.
    pub overlap: f64,
    /// Jammed at once when no sphere's net force exceeds this fraction of
    /// the mean force of the overlapping pairs (forces balanced).
    pub balance: f64,
    /// Jammed when over the last `window` iterations the energy fell by
    /// less than `decline` of itself: a minimum reached, above zero, if not
    /// yet to the last digit. A `window` of 0: no plateau rule, force
    /// balance alone proves a minimum (for states well above jamming,
    /// whose energy settles long before their forces balance).
    pub window: u64,
    pub decline: f64,
    /// Iterations after which a minimisation is given up.
    pub iterations: u64,
}

impl Default for RelaxParams {
    /// Overlaps to 1e-10 of a diameter, four decades below the smallest
    /// contact tolerance analysed (1e-6). Balance 1e-4: net forces that
    /// small beside the contact forces mean a self-stressed, rigid network.
    /// The plateau: a window of 1000 iterations is many times the time a
    /// sound wave takes to cross the largest boxes (side 46 at N = 1e5,
    /// about 120 iterations at the largest step); a decline below 1e-3 of
    /// the energy in it. Measured on packings of 1000 spheres
    /// (benches/README.md, "Packings"): jammed minimisations reach such a
    /// plateau after a few thousand iterations and then creep on for up to
    /// 2.5e5, finding minima lower by fractions of a per cent, while those
    /// that went on to relax never declined by less than 5e-3 in a window.
    /// 1e6 iterations: only a bound, never reached in those runs.
    fn default() -> RelaxParams {
        RelaxParams {
            overlap: 1e-10,
            balance: 1e-4,
            window: 1000,
            decline: 1e-3,
            iterations: 1_000_000,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Every overlap within the tolerance.
    Relaxed,
    /// Forces balanced with overlaps left: a minimum of U above zero.
    Jammed,
    /// The iteration bound was reached first.
    Unconverged,
}

/// How a minimisation ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Relaxation {
    pub outcome: Outcome,
    pub iterations: u64,
    /// U = sum over pairs of (1 - r/d)^2, per sphere.
    pub energy: f64,
    /// Largest overlap left, relative to the diameter (the system's, not
    /// a pair's).
    pub max_overlap: f64,
}

/// Sums over the spheres of one pass; combined in chunk order.
#[derive(Clone, Copy, Default)]
struct Pass {
    /// F . v, |F|^2 and |v|^2 over the moving spheres.
    power: f64,
    force2: f64,
    speed2: f64,
    /// The largest |F_i|^2 of a moving sphere.
    max_force2: f64,
    /// Over the pairs: overlapping pairs, the sum of their overlaps, the
    /// largest, and the sum of their squares.
    overlaps: u64,
    overlap_sum: f64,
    max_overlap: f64,
    energy: f64,
    /// The trap's energy.
    trapped: f64,
}

impl Pass {
    fn join(mut self, o: &Pass) -> Pass {
        self.power += o.power;
        self.force2 += o.force2;
        self.speed2 += o.speed2;
        self.max_force2 = self.max_force2.max(o.max_force2);
        self.overlaps += o.overlaps;
        self.overlap_sum += o.overlap_sum;
        self.max_overlap = self.max_overlap.max(o.max_overlap);
        self.energy += o.energy;
        self.trapped += o.trapped;
        self
    }

    /// The whole energy FIRE descends.
    fn potential(&self) -> f64 {
        0.5 * self.energy + self.trapped
    }
}

/// The force on i from its pair with j (i pushed off j) and the pair's
/// overlap.
#[inline(always)]
fn pair(p: &[Vec3], i: usize, j: usize, system: &System) -> (Vec3, f64) {
    let x = separation(&p[j], &p[i], &system.sides); // from j to i
    let r = norm2(&x).sqrt();
    let dij = contact(system.diameter, system.sizes, i, j);
    // Without a branch on touching: most of the row does, unpredictably.
    let overlap = if dij > r { dij - r } else { 0.0 };
    if r > 0.0 {
        let push = overlap / r;
        (x.map(|c| push * c), overlap)
    } else {
        // Coincident centres: the lower goes to -x.
        let side = if i < j { -1.0 } else { 1.0 };
        ([side * overlap, 0.0, 0.0], overlap)
    }
}

/// A pair's overlap into the pass's sums over pairs.
#[inline(always)]
fn count(pass: &mut Pass, squares: &mut f64, overlap: f64) {
    pass.overlaps += (overlap > 0.0) as u64;
    pass.overlap_sum += overlap;
    *squares += overlap * overlap;
    if overlap > pass.max_overlap {
        pass.max_overlap = overlap;
    }
}

/// Completes the force `fi` on moving sphere i with the trap's pull and
/// adds it to the pass's sums over moving spheres.
#[inline(always)]
fn finish(pass: &mut Pass, fi: &mut Vec3, pi: &Vec3, vi: &Vec3, system: &System) {
    let (trap, trap_radius) = (system.trap, system.trap_radius);
    // The central trap in its own branch keeps its rounding.
    if trap > 0.0 && trap_radius == 0.0 {
        for k in 0..3 {
            fi[k] -= trap * pi[k];
        }
        pass.trapped += 0.5 * trap * norm2(pi);
    } else if trap > 0.0 {
        let r = norm2(pi).sqrt();
        if r > trap_radius {
            let pull = trap * (r - trap_radius) / r;
            for k in 0..3 {
                fi[k] -= pull * pi[k];
            }
            pass.trapped += 0.5 * trap * (r - trap_radius) * (r - trap_radius);
        }
    }
    let f2 = norm2(fi);
    pass.power += dot(fi, vi);
    pass.force2 += f2;
    pass.speed2 += norm2(vi);
    pass.max_force2 = pass.max_force2.max(f2);
}

/// Forces at `p` into `f` (zero for the fixed spheres) and the pass's sums,
/// over the list's fixed chunks (of [`CHUNK`] spheres in parallel from
/// [`RELAX_PARALLEL_FROM`], else one), each in one pass in sphere order.
/// A pair within a chunk is computed once, from the row of its lower end,
/// and taken off its upper end at once, so that a sphere's force is
/// complete when its own row is done; a pair across chunks is computed
/// again at its upper end (exactly the opposite force) and counted in the
/// sums at its lower end only.
fn forces(p: &[Vec3], v: &[Vec3], f: &mut [Vec3], list: &PairList, system: &System) -> Pass {
    let size = list.chunk;
    let chunk = |(c, out): (usize, &mut [Vec3])| {
        let (first, end) = (c * size, c * size + out.len());
        let mut pass = Pass::default();
        out.fill([0.0; 3]);
        for i in first..end {
            let (mut acc, mut squares) = (out[i - first], 0.0);
            for &h in list.cross_row(i) {
                let (force, _) = pair(p, i, h as usize, system);
                for k in 0..3 {
                    acc[k] += force[k];
                }
            }
            for &j in list.row(i) {
                let j = j as usize;
                let (force, overlap) = pair(p, i, j, system);
                for k in 0..3 {
                    acc[k] += force[k];
                }
                if j < end {
                    for k in 0..3 {
                        out[j - first][k] -= force[k];
                    }
                }
                count(&mut pass, &mut squares, overlap);
            }
            pass.energy += squares;
            if i < system.fixed {
                out[i - first] = [0.0; 3];
                continue;
            }
            finish(&mut pass, &mut acc, &p[i], &v[i], system);
            out[i - first] = acc;
        }
        pass
    };
    let passes: Vec<Pass> = if p.len() >= RELAX_PARALLEL_FROM {
        use rayon::prelude::*;
        f.par_chunks_mut(size).enumerate().map(chunk).collect()
    } else {
        f.chunks_mut(size).enumerate().map(chunk).collect()
    };
    passes.iter().fold(Pass::default(), |a, b| a.join(b))
}

/// Minimises the energy of `p` in `system` (see the module notes);
/// positions of a periodic box come back wrapped into it. In a trap
/// nothing is relaxed (the trap pulls on), so it ends jammed: at the
/// balance of trap and contacts.
pub fn minimise(p: &mut [Vec3], system: &System, params: &RelaxParams) -> Relaxation {
    let fixed = system.fixed;
    assert!(
        system.trap == 0.0 || system.sides.is_none(),
        "a trap is for open space"
    );
    // Work in Hilbert order (the fixed spheres first, as given), so that
    // spheres close in space are close in memory; positions go back at the end.
    let mut order: Vec<u32> = (0..fixed as u32).collect();
    order.extend(hilbert_order(&p[fixed..]).iter().map(|&i| i + fixed as u32));
    let mut q: Vec<Vec3> = order.iter().map(|&i| p[i as usize]).collect();
    let sizes: Vec<f64> = if system.sizes.is_empty() {
        Vec::new()
    } else {
        order.iter().map(|&i| system.sizes[i as usize]).collect()
    };
    let in_order = System {
        sizes: &sizes,
        ..*system
    };
    let relaxation = minimise_in_order(&mut q, &in_order, params);
    if let Some(l) = &system.sides {
        pair_list::wrap(&mut q, l);
    }
    for (&i, x) in order.iter().zip(q) {
        p[i as usize] = x;
    }
    relaxation
}

fn minimise_in_order(p: &mut [Vec3], system: &System, params: &RelaxParams) -> Relaxation {
    use fire::*;
    let n = p.len();
    let (sides, d, fixed) = (&system.sides, system.diameter, system.fixed);
    let sizes = system.sizes;
    // Overlaps within the tolerance of the smallest sphere's diameter.
    let (smallest, _) = system.size_range();
    let dt_max = system.dt_max();
    let mut list = PairList::build(p, sides, d, sizes, SKIN * d);
    let mut v = vec![[0.0; 3]; n];
    let mut f = vec![[0.0; 3]; n];
    let mut pass = forces(p, &v, &mut f, &list, system);
    let (mut dt, mut alpha, mut uphill_free) = (DT_START, ALPHA_START, 0u32);
    let (mut iterations, mut window_energy) = (0, f64::INFINITY);
    let outcome = loop {
        if system.trap == 0.0 && pass.max_overlap <= params.overlap * d * smallest {
            break Outcome::Relaxed;
        }
        let mean_force = pass.overlap_sum / pass.overlaps as f64;
        if pass.max_force2.sqrt() <= params.balance * mean_force {
            break Outcome::Jammed;
        }
        if params.window > 0 && iterations % params.window == 0 {
            let energy = pass.potential();
            if window_energy - energy < params.decline * energy {
                break Outcome::Jammed;
            }
            window_energy = energy;
        }
        if iterations == params.iterations {
            break Outcome::Unconverged;
        }
        iterations += 1;
        let reset = pass.power <= 0.0;
        if reset {
            uphill_free = 0;
            if iterations > DELAY as u64 {
                dt = (dt * F_DEC).max(DT_MIN);
            }
            alpha = ALPHA_START;
        } else {
            uphill_free += 1;
            if uphill_free > DELAY {
                dt = (dt * F_INC).min(dt_max);
                alpha *= F_ALPHA;
            }
        }
        // |v + dt F|^2 from the pass's sums (v is zeroed on a reset).
        let speed2 = if reset {
            dt * dt * pass.force2
        } else {
            pass.speed2 + 2.0 * dt * pass.power + dt * dt * pass.force2
        };
        let mix = if pass.force2 > 0.0 {
            alpha * (speed2 / pass.force2).max(0.0).sqrt()
        } else {
            0.0
        };
        if step(p, &mut v, &f, &list, fixed, dt, alpha, mix, reset) {
            list = PairList::build(p, sides, d, sizes, SKIN * d);
        }
        pass = forces(p, &v, &mut f, &list, system);
    };
    Relaxation {
        outcome,
        iterations,
        energy: pass.energy / (d * d * n.max(1) as f64),
        max_overlap: pass.max_overlap / d,
    }
}

/// One FIRE step of the moving spheres: on a reset half a step back and
/// rest; then the velocity step, the mixing towards the force, and the
/// position step. Returns whether the pair list has gone stale.
#[allow(clippy::too_many_arguments)]
fn step(
    p: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    list: &PairList,
    fixed: usize,
    dt: f64,
    alpha: f64,
    mix: f64,
    reset: bool,
) -> bool {
    let update = |(c, (p, v)): (usize, (&mut [Vec3], &mut [Vec3]))| {
        let first = c * CHUNK;
        let f = &f[first..first + p.len()];
        let mut stale = false;
        for (i, ((q, w), fi)) in (first..).zip(p.iter_mut().zip(v.iter_mut()).zip(f)) {
            if i < fixed {
                continue;
            }
            if reset {
                for k in 0..3 {
                    q[k] -= 0.5 * dt * w[k];
                    w[k] = 0.0;
                }
            }
            for k in 0..3 {
                w[k] += dt * fi[k];
                w[k] = (1.0 - alpha) * w[k] + mix * fi[k];
                q[k] += dt * w[k];
            }
            stale |= list.moved_too_far(i, q);
        }
        stale
    };
    let stale: Vec<bool> = if p.len() >= RELAX_PARALLEL_FROM {
        use rayon::prelude::*;
        p.par_chunks_mut(CHUNK)
            .zip(v.par_chunks_mut(CHUNK))
            .enumerate()
            .map(update)
            .collect()
    } else {
        p.chunks_mut(CHUNK)
            .zip(v.chunks_mut(CHUNK))
            .enumerate()
            .map(update)
            .collect()
    };
    stale.contains(&true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::vector::sub;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(n: usize, side: f64, seed: u64) -> Vec<Vec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| [0, 1, 2].map(|_| rng.random::<f64>() * side))
            .collect()
    }

    fn largest_overlap(p: &[Vec3], sides: &Sides, d: f64) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..p.len() {
            for j in 0..i {
                let r = norm2(&separation(&p[i], &p[j], sides)).sqrt();
                worst = worst.max((d - r) / d);
            }
        }
        worst
    }

    /// A random start at phi 0.5 (far below jamming, heavily overlapping)
    /// relaxes to the tolerance, checked over all pairs.
    #[test]
    fn a_dense_random_start_relaxes_to_the_tolerance() {
        let (n, side) = (400, 8.0f64);
        let d = (0.5 * 6.0 / std::f64::consts::PI * side.powi(3) / n as f64).cbrt();
        let mut p = random(n, side, 1);
        let sides = Some([side; 3]);
        let params = RelaxParams::default();
        let r = minimise(&mut p, &System::spheres(sides, d), &params);
        assert_eq!(r.outcome, Outcome::Relaxed, "{r:?}");
        assert!(largest_overlap(&p, &sides, d) <= params.overlap, "{r:?}");
        assert!(p
            .iter()
            .all(|q| q.iter().all(|&x| (0.0..side).contains(&x))));
    }

    /// Spheres of two sizes (1.4 : 1) relax to the tolerance of the
    /// smallest, each pair at its own contact distance; the step bound
    /// falls below the equal spheres'.
    #[test]
    fn unequal_spheres_relax_pair_by_pair() {
        let (n, side) = (400, 8.0f64);
        let sizes: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.4 } else { 1.0 }).collect();
        let cubes = sizes.iter().map(|s| s * s * s).sum::<f64>() / n as f64;
        let d = (0.5 * 6.0 / std::f64::consts::PI * side.powi(3) / (n as f64 * cubes)).cbrt();
        let mut p = random(n, side, 4);
        let sides = Some([side; 3]);
        let system = System {
            sizes: &sizes,
            ..System::spheres(sides, d)
        };
        assert!(system.dt_max() < fire::DT_MAX);
        let params = RelaxParams::default();
        let r = minimise(&mut p, &system, &params);
        assert_eq!(r.outcome, Outcome::Relaxed, "{r:?}");
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in 0..i {
                let r = norm2(&separation(&p[i], &p[j], &sides)).sqrt();
                worst = worst.max(contact(d, &sizes, i, j) - r);
            }
        }
        assert!(worst <= params.overlap * d, "{worst}");
        // Unlike pairs overlapping by less than like pairs of the large
        // ones would: the pair's own contact distance is what is removed.
        let (i, j) = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .filter(|&(i, j)| sizes[i] != sizes[j])
            .min_by(|a, b| {
                let r = |(i, j): (usize, usize)| norm2(&separation(&p[i], &p[j], &sides));
                r(*a).total_cmp(&r(*b))
            })
            .unwrap();
        let r = norm2(&separation(&p[i], &p[j], &sides)).sqrt();
        assert!(
            r < 1.4 * d,
            "an unlike pair closer than two large spheres may be"
        );
    }

    /// At phi 0.75, above any random packing's jamming density, the energy
    /// stops at a plateau above zero, with forces balanced.
    #[test]
    fn an_overcompressed_start_is_jammed() {
        let (n, side) = (400, 8.0f64);
        let d = (0.75 * 6.0 / std::f64::consts::PI * side.powi(3) / n as f64).cbrt();
        let mut p = random(n, side, 2);
        let r = minimise(
            &mut p,
            &System::spheres(Some([side; 3]), d),
            &RelaxParams::default(),
        );
        assert_eq!(r.outcome, Outcome::Jammed, "{r:?}");
        assert!(r.energy > 1e-6 && r.max_overlap > 1e-3, "{r:?}");
    }

    /// The chunked forces equal those summed pair by pair over all pairs
    /// to rounding, across chunks, with a fixed sphere and a trap; forces
    /// across a chunk boundary cancel exactly.
    #[test]
    fn forces_match_a_sum_over_all_pairs() {
        let (n, side) = (RELAX_PARALLEL_FROM + CHUNK / 2, 16.0f64);
        let d = (0.6 * 6.0 / std::f64::consts::PI * side.powi(3) / n as f64).cbrt();
        let mut p = random(n, side, 5);
        let v = random(n, 1.0, 6);
        let system = System {
            fixed: 1,
            trap: 0.01,
            trap_radius: 2.0,
            ..System::spheres(None, d)
        };
        let list = PairList::build(&mut p, &None, d, &[], SKIN * d);
        let mut f = vec![[0.0; 3]; n];
        let pass = forces(&p, &v, &mut f, &list, &system);
        let mut want = vec![[0.0; 3]; n];
        let (mut energy, mut overlaps, mut across) = (0.0, 0, 0);
        for i in 0..n {
            for j in i + 1..n {
                let (force, overlap) = pair(&p, i, j, &system);
                let (back, _) = pair(&p, j, i, &system);
                assert_eq!(back, force.map(|c| -c));
                if overlap > 0.0 {
                    overlaps += 1;
                    energy += overlap * overlap;
                    across += (i / list.chunk != j / list.chunk) as u32;
                }
                for k in 0..3 {
                    want[i][k] += force[k];
                    want[j][k] -= force[k];
                }
            }
        }
        let mut moving = Pass::default();
        for i in 1..n {
            finish(&mut moving, &mut want[i], &p[i], &v[i], &system);
        }
        assert!(across > 10 && pass.overlaps == overlaps);
        assert_eq!(f[0], [0.0; 3]);
        for (x, y) in f.iter().zip(&want).skip(1) {
            assert!(norm2(&sub(x, y)).sqrt() <= 1e-14, "{x:?} {y:?}");
        }
        for (x, y) in [
            (pass.energy, energy),
            (pass.power, moving.power),
            (pass.force2, moving.force2),
            (pass.trapped, moving.trapped),
        ] {
            assert!(x != 0.0 && (x - y).abs() <= 1e-12 * x.abs(), "{x} {y}");
        }
    }

    /// A fixed sphere does not move; 1 and 2 threads give the same bits on
    /// a system large enough to run in parallel.
    #[test]
    fn fixed_spheres_stay_and_threads_do_not_matter() {
        let (n, side) = (3 * RELAX_PARALLEL_FROM / 2, 16.0f64);
        let d = (0.55 * 6.0 / std::f64::consts::PI * side.powi(3) / n as f64).cbrt();
        let start = random(n, side, 3);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut p = start.clone();
            let system = System {
                fixed: 1,
                ..System::spheres(None, d)
            };
            let r = pool.install(|| minimise(&mut p, &system, &RelaxParams::default()));
            (p, r)
        };
        let (one, r1) = run(1);
        let (two, r2) = run(2);
        assert_eq!(r1.outcome, Outcome::Relaxed);
        assert_eq!(one[0], start[0]);
        assert_eq!(r1, r2);
        assert!(one == two, "positions differ between 1 and 2 threads");
    }
}
