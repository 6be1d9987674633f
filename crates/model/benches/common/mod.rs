//! The simulation benchmarks' shared case (issue: time domain, item 7): Runyang, 1200 s at
//! rtol 1e-7, uncontrolled (`design` empty) or with a bundled design; N = 6 per field unless
//! given.

use model::absorber::AbsorberArray;
use model::config::SimulationSettings;
use model::{Bridge, BridgeConfig, DesignConfig};
use std::path::Path;

/// The bridge with N = 6, the absorber array of `design` (a path from the repository root, or
/// empty) and the simulation settings of the benchmark.
#[allow(dead_code)] // Not every benchmark uses both entry points.
pub fn setup(design: &str) -> (Bridge, AbsorberArray, SimulationSettings) {
    setup_with_modes(design, 6)
}

/// As [`setup`] with `modes` Galerkin modes per field.
pub fn setup_with_modes(design: &str, modes: usize) -> (Bridge, AbsorberArray, SimulationSettings) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut cfg = BridgeConfig::load(&root.join("configs/runyang.json")).unwrap();
    cfg.analysis.modes_per_field = modes;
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
