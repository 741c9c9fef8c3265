//! Ensemble throughput: one cluster grown and measured, per method, with the
//! defaults of `vorocage ensemble` (3D, 3 shells). Clusters per second per
//! core is the inverse of the time.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vorocage::cluster::droproll::default_drops;
use vorocage::cluster::mcm::{McmParams, MCM_CONTACT_TOL};
use vorocage::cluster::Method;
use vorocage::ensemble::{cluster_record, Config};

fn config(method: Method) -> Config {
    Config {
        method,
        dim: 3,
        clusters: 1_000_000,
        seed: 1,
        shells: 3,
        shard: None,
        drops: (method == Method::DropRoll).then_some(default_drops(3)),
        mcm: (method == Method::Mcm).then_some(McmParams::defaults(3, 3)),
        contact_tol: (method == Method::Mcm).then_some(MCM_CONTACT_TOL),
    }
}

fn clusters(c: &mut Criterion) {
    let mut group = c.benchmark_group("cluster");
    for (name, method) in [
        ("cage", Method::Cage),
        ("park", Method::Park),
        ("droproll", Method::DropRoll),
        ("mcm", Method::Mcm),
    ] {
        let config = config(method);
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
