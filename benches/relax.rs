//! The relaxation of the collective methods on its own: FIRE from a random
//! start of 1000 spheres in a periodic cube to relaxed (phi 0.55: the
//! overlaps can all be removed) and to jammed (phi 0.70: a plateau above
//! zero), the pair list's build at 10,000 spheres, and the cost of one
//! FIRE iteration (200 of them, an iteration bound with no other end) at
//! 1000 and 10,000 spheres at phi 0.66 (the protocol from above's first
//! state), started near their minimum: divide by 200 N for the time per
//! sphere and iteration; run with RAYON_NUM_THREADS=1 and 2 for the
//! parallel split. Positions come from a fixed seed, so every sample does
//! the same work.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use vorocage::relax::pair_list::PairList;
use vorocage::relax::tuning::SKIN;
use vorocage::relax::{minimise, Outcome, RelaxParams, System};

/// `n` uniform random unit-diameter spheres in the periodic cube holding
/// them at volume fraction `phi`, and its side.
fn start(n: usize, phi: f64) -> (Vec<[f64; 3]>, f64) {
    let side = (n as f64 * std::f64::consts::PI / 6.0 / phi).cbrt();
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    let p = (0..n)
        .map(|_| [0, 1, 2].map(|_| side * rng.random::<f64>()))
        .collect();
    (p, side)
}

fn relaxations(c: &mut Criterion) {
    let mut group = c.benchmark_group("relax");
    group.sample_size(10);
    for (name, phi, expected) in [
        ("1000 spheres to relaxed, phi 0.55", 0.55, Outcome::Relaxed),
        ("1000 spheres to jammed, phi 0.70", 0.70, Outcome::Jammed),
    ] {
        let (p, side) = start(1000, phi);
        let system = System::spheres(Some([side; 3]), 1.0);
        let params = RelaxParams::default();
        let mut q = p.clone();
        assert_eq!(minimise(&mut q, &system, &params).outcome, expected);
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut q = p.clone();
                black_box(minimise(&mut q, &system, &params))
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("fire iterations");
    group.sample_size(10);
    for n in [1000, 10_000] {
        let (mut p, side) = start(n, 0.66);
        let system = System::spheres(Some([side; 3]), 1.0);
        // Near its minimum, as a state is for most of its iterations: the
        // list rebuilt rarely, the contacts those of a jammed state.
        let near = RelaxParams {
            balance: 1e-2,
            window: 0,
            ..RelaxParams::default()
        };
        assert_eq!(minimise(&mut p, &system, &near).outcome, Outcome::Jammed);
        let params = RelaxParams {
            balance: 0.0,
            window: 0,
            iterations: 200,
            ..RelaxParams::default()
        };
        group.bench_function(format!("200 at {n} spheres, phi 0.66"), |b| {
            b.iter(|| {
                let mut q = p.clone();
                black_box(minimise(&mut q, &system, &params))
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("pair list");
    let (p, side) = start(10_000, 0.64);
    group.bench_function("build, 10000 spheres at phi 0.64", |b| {
        b.iter(|| {
            let mut q = p.clone();
            black_box(PairList::build(&mut q, &Some([side; 3]), 1.0, &[], SKIN))
        })
    });
    group.finish();
}

criterion_group!(benches, relaxations);
criterion_main!(benches);
