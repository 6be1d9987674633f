//! Robustness of a design to what a bridge engineer cannot pin down (issue 8, item 6): the
//! bridge's stiffness, the devices' tuning, and a cluster out of service.
//!
//! - **Stiffness ±δ**: the deck's bending and torsional stiffnesses k_d, k_θ and the cables'
//!   horizontal tension H_c scaled together by (1 ± δ); the skew (cable-free) natural
//!   frequencies then scale by √(1 ± δ) exactly (MODEL.md §4), the symmetric ones nearly so.
//! - **Tuning ±δ**: every device's tuning frequency scaled by (1 ± δ) (for an H-TMD both the
//!   pre- and the post-yield frequency: k_b/k_a is kept).
//! - **Cluster c out of service**: the design without cluster c (its mass is lost, not moved).

use model::design::{DesignConfig, LawConfig};
use model::BridgeConfig;
use serde::{Deserialize, Serialize};
use std::fmt;

/// One perturbation of a bridge and its absorber design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "value")]
pub enum Perturbation {
    /// k_d, k_θ and H_c × (1 + value).
    Stiffness(f64),
    /// Every tuning frequency × (1 + value).
    Tuning(f64),
    /// Cluster `value` (0-based index into the design's clusters) removed.
    ClusterOut(usize),
}

impl fmt::Display for Perturbation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Perturbation::Stiffness(d) => write!(f, "bridge stiffness {:+.0} %", 100.0 * d),
            Perturbation::Tuning(d) => write!(f, "device tuning {:+.0} %", 100.0 * d),
            // Numbered from 1, as in the reports' cluster tables (`value` in JSON is the index).
            Perturbation::ClusterOut(c) => write!(f, "cluster {} out of service", c + 1),
        }
    }
}

impl Perturbation {
    /// The perturbations of issue 8: stiffness ±5 % and ±10 %, tuning ±5 %, and each cluster
    /// out of service in turn.
    pub fn standard_set(clusters: usize) -> Vec<Perturbation> {
        let mut v = vec![
            Perturbation::Stiffness(-0.10),
            Perturbation::Stiffness(-0.05),
            Perturbation::Stiffness(0.05),
            Perturbation::Stiffness(0.10),
            Perturbation::Tuning(-0.05),
            Perturbation::Tuning(0.05),
        ];
        v.extend((0..clusters).map(Perturbation::ClusterOut));
        v
    }

    /// The perturbed bridge configuration.
    pub fn bridge(&self, config: &BridgeConfig) -> BridgeConfig {
        let mut c = config.clone();
        if let Perturbation::Stiffness(d) = *self {
            c.deck.bending_stiffness_n_m2 *= 1.0 + d;
            c.deck.torsional_stiffness_n_m2 *= 1.0 + d;
            c.cables.horizontal_tension_n *= 1.0 + d;
        }
        c
    }

    /// The perturbed design.
    pub fn design(&self, design: &DesignConfig) -> DesignConfig {
        let mut d = design.clone();
        match *self {
            Perturbation::Stiffness(_) => {}
            Perturbation::Tuning(delta) => {
                for c in &mut d.clusters {
                    match &mut c.law {
                        LawConfig::Viscoelastic {
                            tuning_frequency_hz,
                            ..
                        }
                        | LawConfig::Hysteretic {
                            tuning_frequency_hz,
                            ..
                        } => *tuning_frequency_hz *= 1.0 + delta,
                    }
                }
            }
            Perturbation::ClusterOut(k) => {
                if k < d.clusters.len() {
                    d.clusters.remove(k);
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::modes::natural_modes;
    use model::modes::Symmetry;
    use model::Bridge;

    fn runyang() -> BridgeConfig {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/runyang.json");
        BridgeConfig::load(&p).unwrap()
    }

    /// Stiffness ±δ scales every skew (cable-free) natural frequency by √(1 ± δ) (MODEL.md §4:
    /// without the cable-stretching term the stiffness is k_d(kπ)⁴/l⁴ + 2H_c(kπ)²/l² and
    /// k_θ(kπ)²/l² + H_c b_c²/2 (kπ)²/l², the masses are unchanged).
    #[test]
    fn stiffness_moves_deck_frequencies_by_root_of_the_factor() {
        let base = runyang();
        let nominal = natural_modes(&Bridge::new(&base).unwrap());
        for delta in [-0.10, -0.05, 0.05, 0.10] {
            let p = Perturbation::Stiffness(delta);
            let modes = natural_modes(&Bridge::new(&p.bridge(&base)).unwrap());
            let mut checked = 0;
            for a in &nominal {
                let b = modes
                    .iter()
                    .find(|b| (b.field, b.symmetry, b.order) == (a.field, a.symmetry, a.order))
                    .expect("same family of modes");
                if a.symmetry == Symmetry::Skew {
                    let ratio = b.frequency_hz / a.frequency_hz;
                    assert!(
                        (ratio - (1.0 + delta).sqrt()).abs() < 1e-9,
                        "δ {delta}: {} Hz → {} Hz",
                        a.frequency_hz,
                        b.frequency_hz
                    );
                    checked += 1;
                }
            }
            assert!(checked >= 4, "{checked} skew modes");
        }
    }

    #[test]
    fn tuning_and_cluster_out() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/designs/h-paper.json");
        let d = DesignConfig::load(&p).unwrap();
        let t = Perturbation::Tuning(0.05).design(&d);
        for (a, b) in t.clusters.iter().zip(&d.clusters) {
            assert!(
                (a.law.tuning_frequency_hz() / b.law.tuning_frequency_hz() - 1.05).abs() < 1e-12
            );
        }
        let out = Perturbation::ClusterOut(1).design(&d);
        assert_eq!(out.clusters.len(), 2);
        assert_eq!(out.clusters[1].centre_m, d.clusters[2].centre_m);
        assert_eq!(Perturbation::standard_set(3).len(), 9);
    }
}
