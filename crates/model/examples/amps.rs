use model::absorber::AbsorberArray;
use model::orbits::lco::{stable_lco_amplitudes, LcoOptions};
use model::{Bridge, BridgeConfig, DesignConfig};
use std::path::Path;
fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cfg = BridgeConfig::load(&root.join("configs/runyang.json")).unwrap();
    let bridge = Bridge::new(&cfg).unwrap();
    for d in [
        "",
        "configs/designs/ve-paper.json",
        "configs/designs/h-paper.json",
    ] {
        let array = if d.is_empty() {
            AbsorberArray::empty()
        } else {
            DesignConfig::load(&root.join(d))
                .unwrap()
                .build(&bridge)
                .unwrap()
        };
        let o = LcoOptions::with_simulation(&cfg.simulation);
        let c = stable_lco_amplitudes(&bridge, &array, &[57.0, 65.0, 70.0], &o).unwrap();
        for a in &c.amplitudes {
            println!(
                "{d:30} {} u={:?} th={:?} mu={:?} found={} eq_stable={}",
                a.speed_m_s,
                a.stable_cycle.as_ref().map(|c| c.u_amplitude_m),
                a.stable_cycle.as_ref().map(|c| c.theta_amplitude_deg),
                a.stable_cycle.as_ref().map(|c| c.largest_multiplier),
                a.cycles_found,
                a.equilibrium_stable
            );
        }
    }
}
