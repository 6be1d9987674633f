//! Physical ↔ nondimensional conversion (MODEL.md §2), in one place.
//!
//! Time t̂ = ω t with ω = sqrt(k_d/(m_d l⁴)); lengths x̂ = x/l; rotations unchanged;
//! wind speed U = U_w/(l ω); masses μ = M/(m_d l); forces per unit length by k_d/l³, point
//! forces and stiffness of devices by m_d l² ω² = k_d/l².

use serde::{Deserialize, Serialize};

/// The reference scales of a bridge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scales {
    /// Span l (m).
    pub length_m: f64,
    /// Reference circular frequency ω (rad/s).
    pub omega_rad_s: f64,
    /// Deck mass per unit length m_d (kg/m).
    pub deck_mass_kg_m: f64,
}

impl Scales {
    /// Builds the scales from the span, the deck bending stiffness and the deck mass.
    pub fn new(span_m: f64, bending_stiffness_n_m2: f64, deck_mass_kg_m: f64) -> Scales {
        let omega = (bending_stiffness_n_m2 / (deck_mass_kg_m * span_m.powi(4))).sqrt();
        Scales {
            length_m: span_m,
            omega_rad_s: omega,
            deck_mass_kg_m,
        }
    }
    /// Physical time (s) → t̂.
    pub fn time(&self, seconds: f64) -> f64 {
        seconds * self.omega_rad_s
    }
    /// t̂ → seconds.
    pub fn seconds(&self, t_hat: f64) -> f64 {
        t_hat / self.omega_rad_s
    }
    /// Wind speed (m/s) → U.
    pub fn speed(&self, speed_m_s: f64) -> f64 {
        speed_m_s / (self.length_m * self.omega_rad_s)
    }
    /// U → wind speed (m/s).
    pub fn speed_m_s(&self, u_hat: f64) -> f64 {
        u_hat * self.length_m * self.omega_rad_s
    }
    /// Length (m) → x̂.
    pub fn length(&self, metres: f64) -> f64 {
        metres / self.length_m
    }
    /// x̂ → metres.
    pub fn metres(&self, x_hat: f64) -> f64 {
        x_hat * self.length_m
    }
    /// Nondimensional circular frequency → Hz.
    pub fn hz(&self, omega_hat: f64) -> f64 {
        omega_hat * self.omega_rad_s / (2.0 * std::f64::consts::PI)
    }
    /// Hz → nondimensional circular frequency.
    pub fn omega_hat(&self, hz: f64) -> f64 {
        2.0 * std::f64::consts::PI * hz / self.omega_rad_s
    }
    /// Nondimensional rate (1/t̂) → rad/s.
    pub fn rate_rad_s(&self, rate_hat: f64) -> f64 {
        rate_hat * self.omega_rad_s
    }
    /// Nondimensional velocity (x̂ per t̂) → m/s.
    pub fn velocity_m_s(&self, v_hat: f64) -> f64 {
        v_hat * self.length_m * self.omega_rad_s
    }
    /// Device mass (kg) → μ = M/(m_d l).
    pub fn mass_ratio(&self, kg: f64) -> f64 {
        kg / (self.deck_mass_kg_m * self.length_m)
    }
    /// Force scale m_d l² ω² (N) of device forces.
    pub fn force_n(&self) -> f64 {
        self.deck_mass_kg_m * self.length_m.powi(2) * self.omega_rad_s.powi(2)
    }
    /// Energy scale (J) of nondimensional work on the whole deck: (k_d/l³)·l·l = m_d l³ ω².
    pub fn energy_j(&self) -> f64 {
        self.force_n() * self.length_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL.md §2: ω ≈ 2.144e-3 rad/s for Runyang.
    #[test]
    fn runyang_reference_frequency() {
        let s = Scales::new(1490.0, 4.167e11, 18387.0);
        assert!((s.omega_rad_s - 2.144e-3).abs() < 1e-6, "{}", s.omega_rad_s);
        assert!((s.speed_m_s(s.speed(53.0)) - 53.0).abs() < 1e-12);
        assert!((s.hz(s.omega_hat(0.21)) - 0.21).abs() < 1e-14);
    }
}
