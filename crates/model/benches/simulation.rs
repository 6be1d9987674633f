//! Time-domain benchmarks (issue: time domain, item 7): Runyang, N = 6 per field, the 30-device
//! H-TMD design, 65 m/s, 1200 s, rtol 1e-7 — and the right-hand side alone.
//! Run: `cargo bench -p model --bench simulation`. The run statistics (steps, evaluations,
//! ns per evaluation) are printed before the timings.

use criterion::{criterion_group, criterion_main, Criterion};
use model::assembly::AeroelasticSystem;
use model::simulate::Simulator;
use std::hint::black_box;
use std::time::Instant;

mod common;
use common::setup;

fn report(name: &str, design: &str) {
    let (bridge, array, s) = setup(design);
    let sim = Simulator::new(&bridge, &array, &s).unwrap();
    let t = Instant::now();
    let r = sim.run(65.0, false, None).unwrap().summary;
    let wall = t.elapsed().as_secs_f64();
    eprintln!(
        "{name}: {:.3} s wall, {} steps ({} rejected), {} rhs evaluations, {:.0} ns/evaluation (whole run), u = {:?} m, θ = {:?} deg",
        wall,
        r.steps,
        r.rejected_steps,
        r.rhs_evaluations,
        wall * 1e9 / r.rhs_evaluations as f64,
        r.u_amplitude_m,
        r.theta_amplitude_deg
    );
}

fn simulation(c: &mut Criterion) {
    report("uncontrolled", "");
    report("VE-TMD (ve-paper.json)", "configs/designs/ve-paper.json");
    report("H-TMD (h-paper.json)", "configs/designs/h-paper.json");
    let (bridge, array, s) = setup("configs/designs/h-paper.json");
    let mut sys = AeroelasticSystem::new(&bridge, &array, bridge.scales.speed(65.0));
    let sim = Simulator::new(&bridge, &array, &s).unwrap();
    let mut x = sim.initial_state(&sys);
    x[sys.layout.y()] = 1e-4;
    let mut dx = vec![0.0; x.len()];
    let mut g = c.benchmark_group("simulation_n6_h30_65ms");
    g.bench_function("rhs_evaluation", |b| {
        b.iter(|| sys.rhs(black_box(&x), black_box(&mut dx)))
    });
    g.sample_size(10);
    g.bench_function("run_1200s_rtol1e-7", |b| {
        b.iter(|| sim.run(65.0, false, None).unwrap())
    });
    g.finish();
}

criterion_group!(benches, simulation);
criterion_main!(benches);
