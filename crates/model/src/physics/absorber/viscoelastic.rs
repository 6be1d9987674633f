//! Linear visco-elastic TMD (MODEL.md §7): f = c ẏ + k y with k = μ ω_t², c = 2 μ ζ_t ω_t.

use super::RestoringLaw;

/// VE-TMD law (nondimensional).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscoElastic {
    pub stiffness: f64,
    pub damping: f64,
}

impl ViscoElastic {
    /// From the device mass ratio μ, the nondimensional tuning frequency ω_t and ratio ζ_t.
    pub fn tuned(mu: f64, omega_t: f64, zeta_t: f64) -> ViscoElastic {
        ViscoElastic {
            stiffness: mu * omega_t * omega_t,
            damping: 2.0 * mu * zeta_t * omega_t,
        }
    }
}

impl RestoringLaw for ViscoElastic {
    fn name(&self) -> &'static str {
        "viscoelastic"
    }
    fn has_hysteretic_state(&self) -> bool {
        false
    }
    fn linearized(&self) -> (f64, f64) {
        (self.stiffness, self.damping)
    }
    #[inline]
    fn evaluate(&self, y: f64, y_dot: f64, _z: f64) -> (f64, f64) {
        (self.damping * y_dot + self.stiffness * y, 0.0)
    }
    fn linear(&self) -> Option<(f64, f64)> {
        Some((self.stiffness, self.damping))
    }
    fn stored_energy(&self, y: f64, _z: f64) -> f64 {
        0.5 * self.stiffness * y * y
    }
}
