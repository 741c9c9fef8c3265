//! Voronoi throughput for uniform random points in a cube: triangulation
//! alone, triangulation + all cell volumes (one triangulation), all cells as
//! `vorocage voronoi` computes them (by parts from 50,000 points), and
//! periodic cells.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use vorocage::delaunay::Delaunay3;
use vorocage::geom::predicates::Arithmetic;
use vorocage::voronoi::{cells_by_parts, periodic_cells, Voronoi3};

fn uniform(n: usize) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    (0..n)
        .map(|_| [rng.random(), rng.random(), rng.random()])
        .collect()
}

const SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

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

fn triangulate(c: &mut Criterion) {
    let mut group = c.benchmark_group("triangulate");
    for n in SIZES {
        let points = uniform(n);
        configure(&mut group, n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
            b.iter(|| black_box(Delaunay3::new(p.clone()).unwrap()))
        });
    }
    group.finish();
}

fn triangulate_and_volumes(c: &mut Criterion) {
    let mut group = c.benchmark_group("triangulate+volumes");
    for n in SIZES {
        let points = uniform(n);
        configure(&mut group, n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
            b.iter(|| {
                let dt = Delaunay3::new(p.clone()).unwrap();
                black_box(Voronoi3::new(&dt).volumes())
            })
        });
    }
    group.finish();
}

fn all_cells(c: &mut Criterion) {
    let mut group = c.benchmark_group("all cells");
    for n in SIZES {
        let points = uniform(n);
        configure(&mut group, n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
            b.iter(|| {
                black_box(cells_by_parts(
                    p.clone(),
                    Arithmetic::Exact,
                    false,
                    &mut |_| {},
                ))
            })
        });
    }
    group.finish();
}

fn periodic(c: &mut Criterion) {
    let mut group = c.benchmark_group("periodic volumes");
    for n in SIZES {
        let points = uniform(n);
        configure(&mut group, n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
            b.iter(|| black_box(periodic_cells(p, 1.0).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    triangulate,
    triangulate_and_volumes,
    all_cells,
    periodic
);
criterion_main!(benches);
