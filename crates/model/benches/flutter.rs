//! Linear flutter benchmarks (issue: model/flutter, item 7; issue 9, "Locus"): the flutter-speed
//! search (values only, adaptive between samples) at the coarse steps 4 and 2 m/s, and the full
//! 0–80 m/s locus at 0.5 m/s with mode tracking and every condition and window refined —
//! eigenvectors where needed (`analyse`) and, for comparison in the same run, at every speed
//! (the reference route) — Runyang with N = 8 per field and the 30-device VE array.
//! Run: `cargo bench -p model --bench flutter`.

use criterion::{criterion_group, criterion_main, Criterion};
use model::flutter::{speed_grid, Eigenvectors, FlutterAnalysis};
use model::{Bridge, BridgeConfig, DesignConfig};
use std::path::Path;

fn setup() -> (Bridge, model::absorber::AbsorberArray) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut cfg = BridgeConfig::load(&root.join("configs/runyang.json")).unwrap();
    cfg.analysis.modes_per_field = 8;
    let bridge = Bridge::new(&cfg).unwrap();
    let array = DesignConfig::load(&root.join("configs/designs/ve-paper.json"))
        .unwrap()
        .build(&bridge)
        .unwrap();
    (bridge, array)
}

fn flutter(c: &mut Criterion) {
    let (bridge, array) = setup();
    let fa = FlutterAnalysis::new(&bridge, &array);
    let grid = speed_grid(0.0, 80.0, 0.5);
    let mut g = c.benchmark_group("flutter_n8_ve30");
    g.sample_size(20);
    g.bench_function("search_0_80_coarse4", |b| {
        b.iter(|| fa.lowest_flutter_speed(0.0, 80.0, 4.0).unwrap())
    });
    g.bench_function("search_0_80_coarse2", |b| {
        b.iter(|| fa.lowest_flutter_speed(0.0, 80.0, 2.0).unwrap())
    });
    g.bench_function("locus_0_80_step0.5_with_conditions", |b| {
        b.iter(|| fa.analyse(&grid).unwrap())
    });
    g.bench_function("locus_0_80_step0.5_vectors_at_every_speed", |b| {
        b.iter(|| fa.analyse_with(&grid, Eigenvectors::EverySpeed).unwrap())
    });
    g.bench_function("single_eigen_analysis", |b| {
        b.iter(|| fa.max_growth_rate(55.0).unwrap())
    });
    g.finish();
}

criterion_group!(benches, flutter);
criterion_main!(benches);
