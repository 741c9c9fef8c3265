//! Voronoi throughput for uniform random points in a cube: triangulation
//! alone, triangulation + all cell volumes (one triangulation), all cells as
//! `vorocage voronoi` computes them (by parts from 50,000 points), and
//! periodic cells. `VOROCAGE_BENCH_1E7=1` adds 1e7 points to every group
//! (about twenty minutes more; ten samples each).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use vorocage::delaunay::Delaunay3;
use vorocage::geom::predicates::Arithmetic;
use vorocage::voronoi::{cells_by_parts, periodic_cells, Keep, Voronoi3};

fn uniform(n: usize) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    (0..n)
        .map(|_| [rng.random(), rng.random(), rng.random()])
        .collect()
}

/// The sizes timed: 1e3 to 1e6, and 1e7 when asked for.
fn sizes() -> Vec<usize> {
    let mut sizes = vec![1_000, 10_000, 100_000, 1_000_000];
    if std::env::var_os("VOROCAGE_BENCH_1E7").is_some_and(|v| v == "1") {
        sizes.push(10_000_000);
    }
    sizes
}

fn configure(group: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>, n: usize) {
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(if n >= 1_000_000 {
        10
    } else if n >= 100_000 {
        15
    } else {
        30
    });
}

/// One group `name` timing `run` on uniform points of every size.
fn over_sizes<R>(c: &mut Criterion, name: &str, run: impl Fn(&Vec<[f64; 3]>) -> R) {
    let mut group = c.benchmark_group(name);
    for n in sizes() {
        let points = uniform(n);
        configure(&mut group, n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
            b.iter(|| black_box(run(p)))
        });
    }
    group.finish();
}

fn triangulate(c: &mut Criterion) {
    over_sizes(c, "triangulate", |p| Delaunay3::new(p.clone()).unwrap());
}

fn triangulate_and_volumes(c: &mut Criterion) {
    over_sizes(c, "triangulate+volumes", |p| {
        let dt = Delaunay3::new(p.clone()).unwrap();
        Voronoi3::new(&dt).volumes()
    });
}

fn all_cells(c: &mut Criterion) {
    over_sizes(c, "all cells", |p| {
        cells_by_parts(p.clone(), Arithmetic::Exact, Keep::Neighbours, &mut |_| {})
    });
}

fn periodic(c: &mut Criterion) {
    over_sizes(c, "periodic volumes", |p| periodic_cells(p, 1.0).unwrap());
}

criterion_group!(
    benches,
    triangulate,
    triangulate_and_volumes,
    all_cells,
    periodic
);
criterion_main!(benches);
