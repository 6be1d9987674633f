//! The deck part of an eigenvector sampled along the span, for the mode shape of a flutter
//! condition (MODEL.md §4: u = Σ q_k sin kπx̂, θ = Σ p_k sin kπx̂).

use super::FlutterAnalysis;
use crate::complex::C64;
use crate::galerkin::basis;
use nalgebra::DVector;
use serde::Serialize;

/// Mode shape of a flutter condition sampled along the span, normalized so that the largest
/// deck-edge displacement |u| + (B/2)|θ| is 1 m; phases relative to the largest component.
#[derive(Debug, Clone, Serialize)]
pub struct ModeShape {
    pub x_m: Vec<f64>,
    pub u_amplitude_m: Vec<f64>,
    pub u_phase_deg: Vec<f64>,
    pub theta_amplitude_deg: Vec<f64>,
    pub theta_phase_deg: Vec<f64>,
}

impl FlutterAnalysis<'_> {
    /// Samples a displacement eigenvector's deck part along the span at `points` (≥ 2)
    /// equally spaced stations.
    pub fn sample_shape(&self, shape: &DVector<C64>, points: usize) -> ModeShape {
        let n = self.system.n;
        let s = &self.bridge.scales;
        let half_width = 0.5 * self.bridge.aero.b;
        let xs: Vec<f64> = (0..points)
            .map(|i| i as f64 / (points.max(2) - 1) as f64)
            .collect();
        let eval =
            |off: usize, x: f64| -> C64 { (0..n).map(|k| shape[off + k] * basis(k + 1, x)).sum() };
        let u: Vec<C64> = xs.iter().map(|&x| eval(0, x)).collect();
        let th: Vec<C64> = xs.iter().map(|&x| eval(n, x)).collect();
        // Reference: the largest edge displacement (nondimensional).
        let (mut big, mut phase) = (0.0, C64::new(1.0, 0.0));
        for i in 0..points {
            let e = u[i].norm() + half_width * th[i].norm();
            if e > big {
                big = e;
                let c = if u[i].norm() >= half_width * th[i].norm() {
                    u[i]
                } else {
                    th[i]
                };
                phase = c / c.norm();
            }
        }
        let scale = if big > 0.0 { 1.0 / big } else { 1.0 };
        let rot = phase.conj();
        ModeShape {
            x_m: xs.iter().map(|&x| s.metres(x)).collect(),
            u_amplitude_m: u.iter().map(|c| c.norm() * scale).collect(),
            u_phase_deg: u.iter().map(|c| (c * rot).arg().to_degrees()).collect(),
            theta_amplitude_deg: th
                .iter()
                .map(|c| (c.norm() * scale / s.length_m).to_degrees())
                .collect(),
            theta_phase_deg: th.iter().map(|c| (c * rot).arg().to_degrees()).collect(),
        }
    }
}
