//! One-sided power spectral density estimates by Welch's method (Hann window, segments of a
//! power of two overlapping by half, the window's power normalised out), for the response
//! and wind spectra of `aeroelastic buffet` (MODEL.md §9.4).

use realfft::RealFftPlanner;

/// A PSD estimate: frequencies (Hz) and densities (unit²/Hz), without the zero frequency.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Spectrum {
    pub frequency_hz: Vec<f64>,
    pub density: Vec<f64>,
}

/// The Welch PSD of `signal` sampled every `dt_s`, with segments of `segment` samples (a
/// power of two ≤ the signal's length; shorter signals give an empty spectrum).
pub fn welch(signal: &[f64], dt_s: f64, segment: usize) -> Spectrum {
    if segment < 4 || signal.len() < segment {
        return Spectrum::default();
    }
    let window: Vec<f64> = (0..segment)
        .map(|i| {
            let s = (std::f64::consts::PI * i as f64 / segment as f64).sin();
            s * s
        })
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(segment);
    let mut input = fft.make_input_vec();
    let mut output = fft.make_output_vec();
    let bins = segment / 2;
    let mut density = vec![0.0; bins];
    let mut segments = 0usize;
    let mut start = 0;
    while start + segment <= signal.len() {
        let part = &signal[start..start + segment];
        let mean = part.iter().sum::<f64>() / segment as f64;
        for ((x, &s), &w) in input.iter_mut().zip(part).zip(&window) {
            *x = (s - mean) * w;
        }
        if fft.process(&mut input, &mut output).is_ok() {
            for (d, c) in density.iter_mut().zip(&output[1..=bins]) {
                *d += c.norm_sqr();
            }
            segments += 1;
        }
        start += segment / 2;
    }
    let scale = 2.0 * dt_s / (power * segments.max(1) as f64);
    let df = 1.0 / (segment as f64 * dt_s);
    Spectrum {
        frequency_hz: (1..=bins).map(|k| k as f64 * df).collect(),
        density: density.into_iter().map(|d| d * scale).collect(),
    }
}

/// The largest power of two ≤ `len / 4` (four segments overlapping by half give seven
/// averages), at least 16.
pub fn segment_for(len: usize) -> usize {
    let mut s = 16;
    while s * 8 <= len {
        s *= 2;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// White noise of variance σ² sampled at dt has the flat one-sided PSD 2σ²dt up to the
    /// Nyquist frequency; the estimate integrates back to σ² (Parseval) within 5 % on 2¹⁶
    /// pseudo-random samples (the statistical error of ~250 averaged segments).
    #[test]
    fn white_noise_integrates_to_its_variance() {
        let mut state = 12345u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let n = 1 << 16;
        let x: Vec<f64> = (0..n).map(|_| uniform()).collect();
        let variance = 1.0 / 12.0;
        let dt = 0.1;
        let s = welch(&x, dt, 512);
        let df = s.frequency_hz[0];
        let integral: f64 = s.density.iter().sum::<f64>() * df;
        assert!(
            (integral / variance - 1.0).abs() < 0.05,
            "{integral} vs {variance}"
        );
        let mean_level = s.density.iter().sum::<f64>() / s.density.len() as f64;
        assert!((mean_level / (2.0 * variance * dt) - 1.0).abs() < 0.05);
    }
}
