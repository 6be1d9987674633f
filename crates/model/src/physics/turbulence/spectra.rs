//! One-point, one-sided velocity spectra and the Davenport span-wise coherence (MODEL.md §9).
//!
//! A spectrum `S(f)` is in (m/s)²/Hz, for `f ≥ 0` in Hz, normalized so that ∫₀^∞ S df = σ².
//! With the reduced frequency `n = f L / U` (L the integral length scale of the component, U the
//! mean speed):
//!
//! ```text
//! von Kármán (1948), along-wind u:  S = 4σ² (L/U) / (1 + 70.8 n²)^(5/6)
//! von Kármán (1948), vertical w:    S = 4σ² (L/U) (1 + 755.2 n²) / (1 + 283.2 n²)^(11/6)
//! Kaimal et al. (1972), IEC 61400-1 form, u and w (each with its own L):
//!                                   S = 4σ² (L/U) / (1 + 6 n)^(5/3)
//! Davenport (1961) coherence:       coh(Δx, f) = exp(−C |Δx| f / U)
//! ```
//!
//! All three spectra fall off as f^(−5/3) in the inertial subrange.

/// The one-point spectrum family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumModel {
    /// von Kármán (1948).
    #[default]
    VonKarman,
    /// Kaimal et al. (1972) in the IEC 61400-1 form.
    Kaimal,
}

/// A velocity component of the turbulence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    /// Along-wind `u`.
    Along,
    /// Vertical `w`, upward positive.
    Vertical,
}

impl SpectrumModel {
    /// The model's name in words ("von Kármán", "Kaimal").
    pub fn name(self) -> &'static str {
        match self {
            SpectrumModel::VonKarman => "von Kármán",
            SpectrumModel::Kaimal => "Kaimal",
        }
    }

    /// One-sided PSD `S(f)` in (m/s)²/Hz of `component` with standard deviation `sigma_m_s`,
    /// integral length scale `length_scale_m` and mean speed `mean_speed_m_s`, at `f_hz ≥ 0`.
    pub fn psd(
        self,
        component: Component,
        sigma_m_s: f64,
        length_scale_m: f64,
        mean_speed_m_s: f64,
        f_hz: f64,
    ) -> f64 {
        let time_scale = length_scale_m / mean_speed_m_s;
        let scale = 4.0 * sigma_m_s * sigma_m_s * time_scale;
        let n = f_hz * time_scale;
        match (self, component) {
            (SpectrumModel::VonKarman, Component::Along) => {
                scale / (1.0 + 70.8 * n * n).powf(5.0 / 6.0)
            }
            (SpectrumModel::VonKarman, Component::Vertical) => {
                scale * (1.0 + 755.2 * n * n) / (1.0 + 283.2 * n * n).powf(11.0 / 6.0)
            }
            (SpectrumModel::Kaimal, _) => scale / (1.0 + 6.0 * n).powf(5.0 / 3.0),
        }
    }
}

/// Davenport (1961) coherence `exp(−decay |Δx| f / U)` of one component at two points
/// `separation_m` apart across the wind.
pub fn davenport_coherence(decay: f64, separation_m: f64, f_hz: f64, mean_speed_m_s: f64) -> f64 {
    (-decay * separation_m.abs() * f_hz / mean_speed_m_s).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    const U: f64 = 40.0;

    /// ∫₀^∞ S df by Simpson's rule in ln f on [f_lo, f_hi], plus S(0)·f_lo below (S is flat
    /// there) and the analytic f^(−5/3) tail 1.5·S(f_hi)·f_hi above.
    fn integral(model: SpectrumModel, component: Component, sigma: f64, l: f64) -> f64 {
        let (lo, hi) = (1e-9_f64.ln(), 1e5_f64.ln());
        let n = 20_000; // even
        let h = (hi - lo) / n as f64;
        let g = |x: f64| {
            let f = x.exp();
            model.psd(component, sigma, l, U, f) * f
        };
        let mut sum = g(lo) + g(hi);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * g(lo + i as f64 * h);
        }
        let f_hi = hi.exp();
        sum * h / 3.0
            + model.psd(component, sigma, l, U, 0.0) * lo.exp()
            + 1.5 * model.psd(component, sigma, l, U, f_hi) * f_hi
    }

    #[test]
    fn spectra_integrate_to_the_variance() {
        // Tolerance 0.5 % (the brief): the von Kármán constants 70.8, 283.2, 755.2 are rounded
        // (∫ of the along-wind form is 0.99985 σ² analytically, via Γ(1/3), Γ(5/6)); the
        // quadrature itself is accurate to ~1e-8.
        for (model, component, sigma, l) in [
            (SpectrumModel::VonKarman, Component::Along, 4.0, 160.0),
            (SpectrumModel::VonKarman, Component::Vertical, 2.0, 13.0),
            (SpectrumModel::Kaimal, Component::Along, 4.0, 340.2),
            (SpectrumModel::Kaimal, Component::Vertical, 2.0, 27.7),
        ] {
            let ratio = integral(model, component, sigma, l) / (sigma * sigma);
            assert!(
                (ratio - 1.0).abs() < 5e-3,
                "{model:?} {component:?}: ∫S df / σ² = {ratio}"
            );
        }
    }

    #[test]
    fn spectra_fall_off_as_minus_five_thirds() {
        // Local log-log slope at n = f L/U ≈ 1e3..1e4: the von Kármán forms approach −5/3 as
        // 1/(70.8 n²), Kaimal's as 1/(6n); tolerance 1e-3 covers the latter at n = 1e3.
        for (model, component, l) in [
            (SpectrumModel::VonKarman, Component::Along, 160.0),
            (SpectrumModel::VonKarman, Component::Vertical, 13.0),
            (SpectrumModel::Kaimal, Component::Along, 340.2),
        ] {
            let f = 1e3 * U / l;
            let slope = (model.psd(component, 1.0, l, U, 10.0 * f)
                / model.psd(component, 1.0, l, U, f))
            .log10();
            assert!(
                (slope + 5.0 / 3.0).abs() < 1e-3,
                "{model:?} {component:?}: slope {slope}"
            );
        }
    }

    #[test]
    fn davenport_coherence_is_symmetric_and_decays() {
        // Exact identities of exp(−C|Δx|f/U).
        assert_eq!(davenport_coherence(10.0, 0.0, 1.0, U), 1.0);
        assert_eq!(
            davenport_coherence(10.0, -20.0, 0.1, U),
            davenport_coherence(10.0, 20.0, 0.1, U)
        );
        let c = davenport_coherence(10.0, 20.0, 0.1, U);
        assert!((c - (-0.5_f64).exp()).abs() < 1e-15);
    }
}
