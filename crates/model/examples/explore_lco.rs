use model::absorber::AbsorberArray;
use model::orbits::lco::{continue_branches, LcoOptions};
use model::{Bridge, BridgeConfig, DesignConfig};
use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(6);
    let design = args.get(2).cloned().unwrap_or_default();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut cfg = BridgeConfig::load(&root.join("configs/runyang.json")).unwrap();
    cfg.analysis.modes_per_field = n;
    let bridge = Bridge::new(&cfg).unwrap();
    let array = if design.is_empty() {
        AbsorberArray::empty()
    } else {
        DesignConfig::load(&root.join(&design))
            .unwrap()
            .build(&bridge)
            .unwrap()
    };
    let mut o = LcoOptions::with_simulation(&cfg.simulation);
    o.from_m_s = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(50.0);
    o.to_m_s = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(75.0);
    if let Ok(r) = std::env::var("RTOL") {
        o.relative_tolerance = r.parse().unwrap();
    }
    let t = std::time::Instant::now();
    let d = continue_branches(&bridge, &array, &o, None, |p| {
        eprint!("\r{} {:.2}   ", p.branch, p.speed_m_s)
    })
    .unwrap();
    eprintln!("\nwall {:.2}s", t.elapsed().as_secs_f64());
    for b in &d.branches {
        println!("{}", serde_json::to_string(&b.origin).unwrap());
        println!(
            "end {:?} work {:?} wall {:.2}",
            b.end, b.work, b.wall_time_s
        );
        for p in &b.points {
            println!(
                "{:8.3} T={:7.4} u={:8.4} th={:8.3} uh={:8.4} mu={:.6} unst={} {:?} strokes={:?}",
                p.speed_m_s,
                p.period_s,
                p.u_amplitude_m,
                p.theta_amplitude_deg,
                p.u_half_range_m,
                p.largest_multiplier,
                p.unstable_multipliers,
                p.special,
                p.max_stroke_m
            );
        }
        for s in &b.special_points {
            println!("special {:?}", s);
        }
    }
}
