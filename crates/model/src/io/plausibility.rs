//! Warnings for values that pass their valid range but are far from the scale of a bridge —
//! the usual sign of a wrong unit (issue 19, item 9): a deck mass given in t/m, a tuning
//! frequency given in rad/s. A warning never refuses a document; the caller prints it.
//!
//! The scales are ratios that do not depend on the bridge's size: the deck's mass per unit
//! volume m_d / A (a steel or concrete deck with its fittings: 10³–10⁵ kg/m³; the Runyang deck
//! 1.47·10⁴), its radius of gyration √(J_d/m_d) against its width (0.05–1; Runyang 0.28), the
//! cables' density (steel 7850 kg/m³; Runyang 8062), and a device's tuning frequency against
//! the bridge's own natural frequencies (MODEL.md §4).

use crate::bridge::Bridge;
use crate::config::BridgeConfig;
use crate::design::DesignConfig;
use crate::modes::natural_modes;

/// Plausible deck mass per unit volume m_d / A [kg/m³].
const DECK_DENSITY_KG_M3: (f64, f64) = (1.0e3, 1.0e5);
/// Plausible radius of gyration of the deck over its width [-].
const GYRATION_OVER_WIDTH: (f64, f64) = (0.05, 1.0);
/// Plausible cable density [kg/m³] (steel wires with their protection).
const CABLE_DENSITY_KG_M3: (f64, f64) = (2.0e3, 2.0e4);
/// Relative closeness taken as "equal" to a natural frequency in the rad/s check.
const SAME_FREQUENCY: f64 = 0.03;

fn outside(x: f64, (lo, hi): (f64, f64)) -> bool {
    !(lo..=hi).contains(&x)
}

/// Warnings for the bridge document's fields (empty for the Runyang bridge).
pub fn bridge_warnings(cfg: &BridgeConfig) -> Vec<String> {
    let mut w = Vec::new();
    let d = &cfg.deck;
    let density = d.mass_per_length_kg_m / d.area_m2;
    if outside(density, DECK_DENSITY_KG_M3) {
        w.push(format!(
            "deck.mass_per_length_kg_m = {} kg/m over deck.area_m2 = {} m² is {density:.4e} kg/m³; \
             a deck with its fittings is {:.0e}–{:.0e} kg/m³: is the mass in kg/m (not t/m) and the area in m²?",
            d.mass_per_length_kg_m, d.area_m2, DECK_DENSITY_KG_M3.0, DECK_DENSITY_KG_M3.1
        ));
    }
    let gyration = (d.mass_moment_of_inertia_kg_m2_m / d.mass_per_length_kg_m).sqrt() / d.width_m;
    if outside(gyration, GYRATION_OVER_WIDTH) {
        w.push(format!(
            "deck.mass_moment_of_inertia_kg_m2_m = {} kg·m²/m gives a radius of gyration of {:.3} × \
             deck.width_m ({} m); a deck's is {}–{} × its width: is it per metre of deck, in kg·m²/m?",
            d.mass_moment_of_inertia_kg_m2_m,
            gyration,
            d.width_m,
            GYRATION_OVER_WIDTH.0,
            GYRATION_OVER_WIDTH.1
        ));
    }
    let c = &cfg.cables;
    let cable_density = c.mass_per_length_kg_m / c.area_m2;
    if c.mass_per_length_kg_m > 0.0 && outside(cable_density, CABLE_DENSITY_KG_M3) {
        w.push(format!(
            "cables.mass_per_length_kg_m = {} kg/m over cables.area_m2 = {} m² is {cable_density:.4e} kg/m³; \
             a steel cable is about 7850 kg/m³: are the units kg/m and m²?",
            c.mass_per_length_kg_m, c.area_m2
        ));
    }
    w
}

/// Warnings for a design's tuning frequencies against the bridge's natural frequencies: a
/// frequency above 1.5 × the model's highest mode or below half its lowest, or one whose
/// value read as rad/s (f/2π) is a natural frequency while its value in Hz is none.
pub fn design_warnings(design: &DesignConfig, bridge: &Bridge) -> Vec<String> {
    let freqs: Vec<f64> = natural_modes(bridge)
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let (Some(&lo), Some(&hi)) = (freqs.first(), freqs.last()) else {
        return Vec::new();
    };
    let near = |f: f64| {
        freqs
            .iter()
            .copied()
            .find(|m| (f / m - 1.0).abs() <= SAME_FREQUENCY)
    };
    let mut w = Vec::new();
    for (i, c) in design.clusters.iter().enumerate() {
        let f = c.law.tuning_frequency_hz();
        let field = format!("clusters[{i}].law.tuning_frequency_hz = {f} Hz");
        if let (None, Some(m)) = (near(f), near(f / std::f64::consts::TAU)) {
            w.push(format!(
                "{field} matches no natural frequency, but {f} rad/s = {:.4} Hz is the bridge's \
                 {m:.4}-Hz mode: is it in rad/s? (the field is in Hz)",
                f / std::f64::consts::TAU
            ));
        } else if f > 1.5 * hi || f < 0.5 * lo {
            w.push(format!(
                "{field} is far from the bridge's natural frequencies ({lo:.4}–{hi:.4} Hz with \
                 {} modes per field): a device tuned there does not act on them",
                bridge.modes_per_field()
            ));
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runyang() -> BridgeConfig {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/runyang.json");
        BridgeConfig::load(&p).unwrap()
    }

    fn design() -> DesignConfig {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/designs/ve-paper.json");
        DesignConfig::load(&p).unwrap()
    }

    /// The Runyang bridge and a tuned design are plausible; the wrong units are not.
    #[test]
    fn wrong_units_are_warned_and_the_runyang_data_is_not() {
        let cfg = runyang();
        assert!(
            bridge_warnings(&cfg).is_empty(),
            "{:?}",
            bridge_warnings(&cfg)
        );
        let mut t = cfg.clone();
        t.deck.mass_per_length_kg_m = 18.387; // t/m written as kg/m
        let w = bridge_warnings(&t);
        assert!(
            w.iter()
                .any(|m| m.contains("deck.mass_per_length_kg_m = 18.387")),
            "{w:?}"
        );
        let bridge = Bridge::new(&cfg).unwrap();
        let d = design();
        assert!(design_warnings(&d, &bridge).is_empty());
        // 1.32 rad/s = 0.2101 Hz, the 0.2112-Hz symmetric bending mode (MODEL.md §4).
        let mut r = d.clone();
        match &mut r.clusters[0].law {
            crate::design::LawConfig::Viscoelastic {
                tuning_frequency_hz,
                ..
            }
            | crate::design::LawConfig::Hysteretic {
                tuning_frequency_hz,
                ..
            } => *tuning_frequency_hz = 1.32,
        }
        let w = design_warnings(&r, &bridge);
        assert!(
            w.len() == 1 && w[0].contains("clusters[0]") && w[0].contains("rad/s"),
            "{w:?}"
        );
    }
}
