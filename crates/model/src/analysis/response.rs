//! Response quantities of a time history (MODEL.md §8): LCO amplitudes at l/4 over the last
//! 25 % of the run with a settled flag, and per-cluster device strokes.

use serde::{Deserialize, Serialize};

/// Running maxima of |u(l/4)| and |θ(l/4)| in the two halves of the final quarter of a run:
/// the LCO amplitude is the maximum over both halves; the response has settled when the two
/// halves agree within [`SETTLED_TOLERANCE`].
#[derive(Debug, Clone, Copy, Default)]
pub struct AmplitudeWindows {
    start: f64,
    middle: f64,
    first: [f64; 2],
    second: [f64; 2],
    seen: [bool; 2],
}

/// Relative agreement of the last two windows for a settled response.
pub const SETTLED_TOLERANCE: f64 = 0.01;

impl AmplitudeWindows {
    /// Windows for a run of duration `t_end` (any time unit).
    pub fn new(t_end: f64) -> Self {
        AmplitudeWindows {
            start: 0.75 * t_end,
            middle: 0.875 * t_end,
            ..Default::default()
        }
    }

    /// Start of the final quarter (the windows).
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Records |u| and |θ| at time t.
    #[inline]
    pub fn record(&mut self, t: f64, u: f64, theta: f64) {
        if t < self.start {
            return;
        }
        let (w, i) = if t < self.middle {
            (&mut self.first, 0)
        } else {
            (&mut self.second, 1)
        };
        w[0] = w[0].max(u.abs());
        w[1] = w[1].max(theta.abs());
        self.seen[i] = true;
    }

    /// (max |u|, max |θ|) over the final quarter.
    pub fn amplitudes(&self) -> (f64, f64) {
        (
            self.first[0].max(self.second[0]),
            self.first[1].max(self.second[1]),
        )
    }

    /// Whether both windows were seen and agree within 1 % in u and in θ.
    pub fn settled(&self) -> bool {
        let agree = |a: f64, b: f64| (a - b).abs() <= SETTLED_TOLERANCE * a.max(b).max(1e-300);
        self.seen[0]
            && self.seen[1]
            && agree(self.first[0], self.second[0])
            && agree(self.first[1], self.second[1])
    }
}

/// Response of one cluster of devices.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ClusterResponse {
    pub name: String,
    pub law: String,
    /// Largest |y| of any device of the cluster over the run (m).
    pub max_stroke_m: f64,
    /// Work done on the cluster's devices ∫ Σ f_i ẏ_i dt (J).
    pub work_j: f64,
    /// Energy dissipated: the work minus the energy left in the devices' springs (J).
    pub dissipated_energy_j: f64,
}

/// Energy balance over the final quarter of a run (J): aerodynamic work = structural
/// dissipation + work on the devices + change of the mechanical energy of the deck and of the
/// device masses (the devices' spring energy is inside their work).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
pub struct EnergyBalance {
    pub aero_work_j: f64,
    pub structural_dissipation_j: f64,
    pub device_work_j: f64,
    pub mechanical_energy_change_j: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settled_needs_both_windows_to_agree() {
        let mut w = AmplitudeWindows::new(100.0);
        for i in 0..1000 {
            let t = i as f64 * 0.1;
            let s = (t * 3.0).sin();
            w.record(t, 2.0 * s, 0.1 * s);
        }
        assert!(w.settled());
        let (u, th) = w.amplitudes();
        assert!((u - 2.0).abs() < 1e-3 && (th - 0.1).abs() < 1e-3);
        let mut g = AmplitudeWindows::new(100.0);
        for i in 0..1000 {
            let t = i as f64 * 0.1;
            g.record(t, t * (t * 3.0).sin(), 0.0);
        }
        assert!(!g.settled(), "a growing response has not settled");
    }
}
