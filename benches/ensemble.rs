//! Ensemble throughput: one cluster grown and measured, per method, with the
//! defaults of `vorocage ensemble` (3D, 3 shells). Clusters per second per
//! core is the inverse of the time.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vorocage::cluster::Method;
use vorocage::ensemble::{cluster_record, default_config};
use vorocage::geom::Dim;

fn clusters(c: &mut Criterion) {
    let mut group = c.benchmark_group("cluster");
    for (name, method) in [
        ("cage", Method::Cage),
        ("park", Method::Park),
        ("droproll", Method::DropRoll),
        ("mcm", Method::Mcm),
    ] {
        let config = default_config(method, Dim::Three, 3, None);
        group.sample_size(if method == Method::Mcm { 10 } else { 30 });
        let mut j = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                j += 1;
                black_box(cluster_record(&config, j).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, clusters);
criterion_main!(benches);
