//! The simulation benchmarks' shared case (issue: time domain, item 7): Runyang with N = 6 per
//! field, 1200 s at rtol 1e-7, uncontrolled (`design` empty) or with a bundled design.

use model::absorber::AbsorberArray;
use model::config::SimulationSettings;
use model::{Bridge, BridgeConfig, DesignConfig};
use std::path::Path;

/// The bridge, the absorber array of `design` (a path from the repository root, or empty) and
/// the simulation settings of the benchmark.
pub fn setup(design: &str) -> (Bridge, AbsorberArray, SimulationSettings) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut cfg = BridgeConfig::load(&root.join("configs/runyang.json")).unwrap();
    cfg.analysis.modes_per_field = 6;
    let bridge = Bridge::new(&cfg).unwrap();
    let array = if design.is_empty() {
        AbsorberArray::empty()
    } else {
        DesignConfig::load(&root.join(design))
            .unwrap()
            .build(&bridge)
            .unwrap()
    };
    let mut s = cfg.simulation.clone();
    s.duration_s = 1200.0;
    s.relative_tolerance = 1e-7;
    (bridge, array, s)
}
