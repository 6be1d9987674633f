//! Natural modes of the deck without wind (MODEL.md §4): frequencies, field, symmetry and
//! shapes. Only odd (symmetric) sine terms feel the cable stretching, so each mode is either
//! symmetric (odd k) or skew-symmetric (even k).

use crate::bridge::Bridge;
use crate::galerkin::{basis, Field};
use serde::{Deserialize, Serialize};

/// Symmetry of a mode about mid-span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    Symmetric,
    Skew,
}

impl Symmetry {
    /// Classifies a shape by the weight of its odd (symmetric) and even (skew) sine terms;
    /// `weights[k-1]` is the (non-negative) weight of sin(kπx̂).
    pub fn of_weights(weights: &[f64]) -> Symmetry {
        let (mut odd, mut even) = (0.0, 0.0);
        for (i, w) in weights.iter().enumerate() {
            if i % 2 == 0 {
                odd += w;
            } else {
                even += w;
            }
        }
        if odd >= even {
            Symmetry::Symmetric
        } else {
            Symmetry::Skew
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Symmetry::Symmetric => "symmetric",
            Symmetry::Skew => "skew",
        }
    }
}

/// One natural mode.
#[derive(Debug, Clone, Serialize)]
pub struct NaturalMode {
    pub field: Field,
    pub symmetry: Symmetry,
    /// Order within its (field, symmetry) family, 1 = lowest.
    pub order: usize,
    pub frequency_hz: f64,
    /// Nondimensional circular frequency.
    pub omega: f64,
    /// Dominant sine term k.
    pub wavenumber: usize,
    /// Galerkin coefficients (unit norm).
    pub coefficients: Vec<f64>,
}

/// All 2N natural modes, ascending in frequency.
pub fn natural_modes(bridge: &Bridge) -> Vec<NaturalMode> {
    let g = &bridge.galerkin;
    let mut modes = Vec::with_capacity(2 * g.n);
    for field in [Field::Vertical, Field::Torsional] {
        let (freqs, vecs) = g.field_modes(field);
        for (i, &omega) in freqs.iter().enumerate() {
            let coefficients: Vec<f64> = vecs.column(i).iter().copied().collect();
            let weights: Vec<f64> = coefficients.iter().map(|c| c * c).collect();
            let wavenumber = 1 + argmax(&weights);
            modes.push(NaturalMode {
                field,
                symmetry: Symmetry::of_weights(&weights),
                order: 0,
                frequency_hz: bridge.scales.hz(omega),
                omega,
                wavenumber,
                coefficients,
            });
        }
    }
    modes.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    for i in 0..modes.len() {
        let before = modes[..i]
            .iter()
            .filter(|m| m.field == modes[i].field && m.symmetry == modes[i].symmetry)
            .count();
        modes[i].order = before + 1;
    }
    modes
}

/// Samples Σ c_k sin(kπx̂) at the given points.
pub fn sample_shape(coefficients: &[f64], x: &[f64]) -> Vec<f64> {
    x.iter()
        .map(|&x| {
            coefficients
                .iter()
                .enumerate()
                .map(|(k, c)| c * basis(k + 1, x))
                .sum()
        })
        .collect()
}

/// Index of the largest entry.
pub fn argmax(v: &[f64]) -> usize {
    v.iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &x)| {
            if x > bv {
                (i, x)
            } else {
                (bi, bv)
            }
        })
        .0
}
