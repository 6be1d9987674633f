//! Values-only stability search (MODEL.md §6): the wind speeds at which the largest real part
//! σ_max(U) of the eigenvalues of A(U) crosses zero, found so that an instability window
//! narrower than the sampling step is not stepped over.
//!
//! The samples (a coarse grid, refined where needed) are judged interval by interval from the
//! lowest speed up. A stable interval is accepted only when none of three tests asks for
//! another sample inside or beside it:
//!
//! 1. **Peaks.** Every discrete local maximum of σ_max (a sample not below its neighbours and
//!    above one of them by more than rounding) is searched — parabolic steps through the three
//!    samples, golden section as the safeguard (Brent) — until both intervals beside it are
//!    narrower than [`PEAK_RESOLUTION_M_S`]. A lightly damped resonance that peaks above zero
//!    between two samples raises their σ_max through its tails, however narrow it is, and
//!    is found this way (test `narrow_resonance_is_found_wherever_it_lies`: 0.09 m/s wide
//!    windows on a 2 m/s grid).
//! 2. **Curvature of every real part.** The real parts of all eigenvalues at one speed, sorted
//!    in decreasing order, are continuous functions r₁(U) ≥ r₂(U) ≥ … ≥ r_n(U) (r₁ = σ_max).
//!    Between two neighbouring samples a < b each r_k is bounded by its linear interpolant
//!    p_k bent by the largest curvature the samples allow,
//!
//!    ```text
//!    max over [a, b] of r_k  ≤  max over x in [a, b] of  p_k(x) + ½ s K_k (x − a)(b − x),
//!    ```
//!
//!    where K_k = max |2 r_k[x₀, x₁, x₂]| is the largest second divided difference of r_k over
//!    the two sample triples that contain [a, b] and s = [`CURVATURE_SAFETY`]. An interval
//!    where any bound reaches zero is halved, and the halves are judged again with their new,
//!    more local triples, until every bound is negative or the interval is narrower than the
//!    speed tolerance. The maximum of the bent interpolant (not the endpoint value plus a
//!    margin) is used, so an interval ending just below a steep crossing is certified at once.
//!    Every r_k and not only σ_max, because a mode that rises through zero between two samples
//!    while a steadier mode dominates σ_max there leaves no trace in σ_max at the samples; its
//!    own order statistic bends (test `window_under_a_steady_mode_is_found`).
//! 3. Inside an unstable stretch, the lower bound of r₁ decides in the same way whether the
//!    bridge can restabilize briefly.
//!
//! **Crossings.** An interval whose ends differ in stability holds a crossing. It is located by
//! regula falsi on σ_max with a pair of probes ±0.45 tol around each estimate (which closes the
//! bracket in one or two rounds on a smooth crossing), by bisection when an estimate failed to
//! halve the bracket, and the pieces left of the probes are judged like any other interval, so
//! that an earlier window inside the bracket is found first.
//!
//! **Limit.** A window whose rise and fall lie between two samples without making a local
//! maximum of σ_max or bending the real parts at the samples — a narrow bump on a steep,
//! straight trend — cannot be seen by sampling. On the Runyang model with TMD arrays the
//! measured windows are 0.9–1.6 m/s wide with shoulders several m/s wide and are found on 2, 4
//! and 6 m/s grids at every offset.
//!
//! The evaluated speeds depend only on the inputs, not on the number of threads.

use crate::complex::C64;
use crate::error::Result;
use rayon::prelude::*;
use serde::Serialize;

/// Factor on the sampled curvature of each real part in the bound between samples.
pub const CURVATURE_SAFETY: f64 = 4.0;

/// Real parts within this fraction of the spectral radius of zero count as neutral, and
/// differences of real parts below it as rounding (backward-stable QR: ~1e-16 × ‖A‖ for
/// well-conditioned eigenvalues; a wide margin for clustered ones). For the Runyang model
/// (spectral radius ~3000) that is a growth rate of ~1e-7 rad/s, an e-folding time of months:
/// undamped devices that the deck does not drive are neutral, not unstable.
pub const NOISE_RELATIVE: f64 = 1e-8;

/// The neutral band of a spectrum: [`NOISE_RELATIVE`] × its spectral radius.
pub fn neutral_band(eigenvalues: &[C64]) -> f64 {
    NOISE_RELATIVE * eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max)
}

/// A discrete local maximum of σ_max is searched (parabolic steps, golden-section safeguard)
/// until both sample intervals beside it are at most this wide (m/s), before the curvature
/// bound may certify them.
pub const PEAK_RESOLUTION_M_S: f64 = 0.1;

/// 1 − 1/φ, the golden-section fraction.
const GOLDEN: f64 = 0.381_966_011_250_105;

/// Coarse speeds evaluated at once (in parallel) by the lazy scan of [`first_onset`].
const BATCH: usize = 2;

/// Real parts of all eigenvalues at one wind speed, in decreasing order, with the rounding
/// level of the eigenvalue solver there.
#[derive(Debug, Clone)]
pub struct Sample {
    pub speed_m_s: f64,
    real_parts: Vec<f64>,
    /// [`NOISE_RELATIVE`] × the spectral radius: differences of real parts below this are
    /// rounding, not a trend.
    noise: f64,
}

impl Sample {
    /// A sample from all eigenvalues at one speed (any order, complex pairs both given).
    pub fn new(speed_m_s: f64, eigenvalues: &[C64]) -> Sample {
        let mut real_parts: Vec<f64> = eigenvalues.iter().map(|l| l.re).collect();
        real_parts.sort_by(|a, b| b.total_cmp(a));
        Sample {
            speed_m_s,
            real_parts,
            noise: neutral_band(eigenvalues),
        }
    }

    /// σ_max, the largest real part (−∞ for an empty spectrum); unstable above the neutral
    /// band ([`NOISE_RELATIVE`]).
    pub fn largest(&self) -> f64 {
        self.real_parts
            .first()
            .copied()
            .unwrap_or(f64::NEG_INFINITY)
    }

    /// σ_max above the neutral band.
    fn unstable(&self) -> bool {
        self.largest() > self.noise
    }
}

/// A crossing of σ_max through zero between two evaluated speeds at most the tolerance apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    /// Linear interpolation of σ_max's zero inside the bracket (m/s).
    pub speed_m_s: f64,
    /// The bracket: σ_max on either side of zero at its ends (m/s).
    pub bracket_m_s: (f64, f64),
}

/// A stretch of wind speeds where σ_max > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnstableStretch {
    /// Where σ_max crosses zero upwards; `None` if unstable at the first speed of the range.
    pub onset: Option<Crossing>,
    /// Where σ_max is back below zero; `None` if unstable up to the last speed of the range.
    pub restabilization: Option<Crossing>,
}

/// Outcome of a search with its cost.
#[derive(Debug, Clone)]
pub struct SearchOutcome {
    pub stretches: Vec<UnstableStretch>,
    /// Eigenvalue problems solved by the search (without the samples it was given).
    pub evaluations: usize,
}

/// All eigenvalues of the family at one speed (complex pairs both given).
pub type Eigenvalues<'e> = &'e (dyn Fn(f64) -> Result<Vec<C64>> + Sync);

/// The first onset of instability over `grid` (increasing speeds), to `tol`: the grid is
/// evaluated lazily, two speeds at a time (in parallel), up to its first unstable speed (or
/// its end), and refined between samples as the module documentation explains. Returns the
/// first stretch only (its `restabilization` is not searched).
pub fn first_onset(eval: Eigenvalues, grid: &[f64], tol: f64) -> Result<SearchOutcome> {
    let mut scan = Scan::new(eval, Vec::new(), grid.to_vec(), tol);
    let stretches = scan.run(true)?;
    Ok(SearchOutcome {
        stretches,
        evaluations: scan.evaluations,
    })
}

/// Every unstable stretch over the speeds of `samples` (already evaluated, increasing), each
/// onset and restabilization located to `tol`.
pub fn unstable_stretches(
    eval: Eigenvalues,
    samples: Vec<Sample>,
    tol: f64,
) -> Result<SearchOutcome> {
    let mut scan = Scan::new(eval, samples, Vec::new(), tol);
    let stretches = scan.run(false)?;
    Ok(SearchOutcome {
        stretches,
        evaluations: scan.evaluations,
    })
}

/// Largest value over t ∈ [0, h] of fa + m t + ½ c t (h − t), m = (fb − fa)/h, c ≥ 0: the linear
/// interpolant of (0, fa), (h, fb) bent upwards by the curvature c.
fn bent_maximum(fa: f64, fb: f64, h: f64, c: f64) -> f64 {
    let m = (fb - fa) / h;
    let t = if c > 0.0 {
        (0.5 * h + m / c).clamp(0.0, h)
    } else if m > 0.0 {
        h
    } else {
        0.0
    };
    fa + m * t + 0.5 * c * t * (h - t)
}

/// Twice the second divided difference of component `k` over three samples (≈ f'').
fn curvature(t: [&Sample; 3], k: usize) -> f64 {
    let [x0, x1, x2] = t;
    let f = |s: &Sample| s.real_parts[k];
    let d01 = (f(x1) - f(x0)) / (x1.speed_m_s - x0.speed_m_s);
    let d12 = (f(x2) - f(x1)) / (x2.speed_m_s - x1.speed_m_s);
    2.0 * ((d12 - d01) / (x2.speed_m_s - x0.speed_m_s)).abs()
}

/// Which bound decides an interval: stable ends (can any r_k reach zero inside?) or unstable
/// ends (can σ_max dip below zero inside?).
#[derive(Clone, Copy)]
enum Ends {
    Stable,
    Unstable,
}

struct Scan<'e> {
    eval: Eigenvalues<'e>,
    tol: f64,
    samples: Vec<Sample>,
    /// Coarse speeds not yet evaluated (lazy scan), in increasing order.
    pending: Vec<f64>,
    next_pending: usize,
    evaluations: usize,
    /// Width of the bracket the last probes were placed in (bisection if not halved since).
    last_probe_width: f64,
}

impl<'e> Scan<'e> {
    fn new(eval: Eigenvalues<'e>, samples: Vec<Sample>, pending: Vec<f64>, tol: f64) -> Self {
        Scan {
            eval,
            tol,
            samples,
            pending,
            next_pending: 0,
            evaluations: 0,
            last_probe_width: f64::INFINITY,
        }
    }

    fn evaluate(&mut self, speeds: &[f64]) -> Result<Vec<Sample>> {
        self.evaluations += speeds.len();
        let eval = self.eval;
        speeds
            .par_iter()
            .map(|&u| Ok(Sample::new(u, &eval(u)?)))
            .collect()
    }

    /// Makes `samples[index]` exist if the lazy grid still has speeds.
    fn ensure(&mut self, index: usize) -> Result<()> {
        while self.samples.len() <= index && self.next_pending < self.pending.len() {
            let end = (self.next_pending + BATCH).min(self.pending.len());
            let speeds = self.pending[self.next_pending..end].to_vec();
            self.next_pending = end;
            let new = self.evaluate(&speeds)?;
            self.samples.extend(new);
        }
        Ok(())
    }

    /// Evaluates `speeds` (between the first and the last sample) and inserts them in order.
    fn insert(&mut self, speeds: &[f64]) -> Result<()> {
        for sample in self.evaluate(speeds)? {
            let at = self
                .samples
                .partition_point(|s| s.speed_m_s < sample.speed_m_s);
            self.samples.insert(at, sample);
        }
        Ok(())
    }

    /// Whether interval i (samples i, i+1) is certified by the bound of its kind.
    fn certified(&mut self, i: usize, ends: Ends) -> Result<bool> {
        self.ensure(i + 2)?;
        let s = &self.samples;
        let (a, b) = (&s[i], &s[i + 1]);
        let h = b.speed_m_s - a.speed_m_s;
        let mut triples = Vec::with_capacity(2);
        if i > 0 {
            triples.push([&s[i - 1], a, b]);
        }
        if i + 2 < s.len() {
            triples.push([a, b, &s[i + 2]]);
        }
        if triples.is_empty() {
            return Ok(false);
        }
        let components = match ends {
            Ends::Stable => a.real_parts.len().min(b.real_parts.len()),
            Ends::Unstable => 1,
        };
        for k in 0..components {
            let c = CURVATURE_SAFETY * triples.iter().map(|&t| curvature(t, k)).fold(0.0, f64::max);
            let (fa, fb) = (a.real_parts[k], b.real_parts[k]);
            let band = a.noise.max(b.noise);
            let inside = match ends {
                Ends::Stable => bent_maximum(fa, fb, h, c) > band,
                Ends::Unstable => -bent_maximum(-fa, -fb, h, c) <= band,
            };
            if inside {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// A speed to evaluate next to a discrete local maximum of σ_max at either end of the
    /// stable interval i, if one is not yet resolved.
    fn peak_beside(&mut self, i: usize) -> Result<Option<f64>> {
        self.ensure(i + 2)?;
        for j in [i, i + 1] {
            if self.is_peak(j) {
                if let Some(u) = self.peak_probe(j) {
                    return Ok(Some(u));
                }
            }
        }
        Ok(None)
    }

    /// Whether sample j is a discrete local maximum of σ_max: not below either neighbour and
    /// above one of them by more than the rounding level.
    fn is_peak(&self, j: usize) -> bool {
        let s = &self.samples;
        if j == 0 || j + 1 >= s.len() {
            return false;
        }
        let (l, c, r) = (s[j - 1].largest(), s[j].largest(), s[j + 1].largest());
        c >= l && c >= r && (c - l > s[j].noise || c - r > s[j].noise)
    }

    /// The next speed to evaluate beside the peak at sample j while an interval beside it is
    /// wider than [`PEAK_RESOLUTION_M_S`]: the vertex of the parabola through the three
    /// samples if it falls inside the wider interval (half a tolerance from its ends), else
    /// that interval's golden-section point (Brent's safeguard).
    fn peak_probe(&self, j: usize) -> Option<f64> {
        let s = &self.samples;
        let (xa, xb, xc) = (s[j - 1].speed_m_s, s[j].speed_m_s, s[j + 1].speed_m_s);
        let (fa, fb, fc) = (s[j - 1].largest(), s[j].largest(), s[j + 1].largest());
        let (wl, wr) = (xb - xa, xc - xb);
        if wl.max(wr) <= PEAK_RESOLUTION_M_S.max(self.tol) {
            return None;
        }
        let (lo, hi, golden) = if wr >= wl {
            (xb, xc, xb + GOLDEN * wr)
        } else {
            (xa, xb, xb - GOLDEN * wl)
        };
        let num = wl * wl * (fb - fc) - wr * wr * (fb - fa);
        let den = wl * (fb - fc) + wr * (fb - fa);
        let margin = 0.5 * self.tol;
        let vertex = (den > 0.0)
            .then(|| xb - 0.5 * num / den)
            .filter(|&x| x > lo + margin && x < hi - margin);
        Some(vertex.unwrap_or(golden))
    }

    /// Speeds to evaluate inside a crossing interval wider than the tolerance.
    fn probes(&mut self, i: usize) -> Vec<f64> {
        let (a, b) = (&self.samples[i], &self.samples[i + 1]);
        let (ua, ub) = (a.speed_m_s, b.speed_m_s);
        let h = ub - ua;
        let mid = 0.5 * (ua + ub);
        let halved = h <= 0.5 * self.last_probe_width;
        self.last_probe_width = h;
        let half_gap = 0.45 * self.tol;
        if h <= 2.0 * self.tol + 1e-12 || !halved {
            return vec![mid];
        }
        let (fa, fb) = (a.largest(), b.largest());
        let frac = if fb != fa { -fa / (fb - fa) } else { 0.5 };
        let est = (ua + h * frac.clamp(0.0, 1.0)).clamp(ua + 1.1 * half_gap, ub - 1.1 * half_gap);
        vec![est - half_gap, est + half_gap]
    }

    fn crossing(&self, i: usize) -> Crossing {
        let (a, b) = (&self.samples[i], &self.samples[i + 1]);
        let (fa, fb) = (a.largest(), b.largest());
        let frac = if fb != fa { -fa / (fb - fa) } else { 0.5 };
        Crossing {
            speed_m_s: a.speed_m_s + (b.speed_m_s - a.speed_m_s) * frac.clamp(0.0, 1.0),
            bracket_m_s: (a.speed_m_s, b.speed_m_s),
        }
    }

    fn run(&mut self, first_only: bool) -> Result<Vec<UnstableStretch>> {
        self.ensure(0)?;
        let mut stretches = Vec::new();
        let Some(first) = self.samples.first() else {
            return Ok(stretches);
        };
        let mut open = first.unstable().then_some(UnstableStretch {
            onset: None,
            restabilization: None,
        });
        if first_only && open.is_some() {
            return Ok(open.into_iter().collect());
        }
        let mut i = 0;
        loop {
            self.ensure(i + 1)?;
            if i + 1 >= self.samples.len() {
                break;
            }
            let (a, b) = (&self.samples[i], &self.samples[i + 1]);
            let h = b.speed_m_s - a.speed_m_s;
            let wide = h > self.tol;
            let mid = 0.5 * (a.speed_m_s + b.speed_m_s);
            let (sa, sb) = (a.unstable(), b.unstable());
            let split = match (sa, sb) {
                (false, false) => match self.peak_beside(i)? {
                    Some(u) => Some(vec![u]),
                    None => (wide && !self.certified(i, Ends::Stable)?).then(|| vec![mid]),
                },
                (true, true) => (wide && !self.certified(i, Ends::Unstable)?).then(|| vec![mid]),
                _ => wide.then(|| self.probes(i)),
            };
            if let Some(speeds) = split {
                self.insert(&speeds)?;
                continue;
            }
            match (sa, sb) {
                (false, true) => {
                    self.last_probe_width = f64::INFINITY;
                    open = Some(UnstableStretch {
                        onset: Some(self.crossing(i)),
                        restabilization: None,
                    });
                    if first_only {
                        break;
                    }
                }
                (true, false) => {
                    self.last_probe_width = f64::INFINITY;
                    if let Some(mut s) = open.take() {
                        s.restabilization = Some(self.crossing(i));
                        stretches.push(s);
                    }
                }
                _ => {}
            }
            i += 1;
        }
        stretches.extend(open);
        Ok(stretches)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The bent maximum of a straight line is its larger end; a parabola's bound is exact.
    #[test]
    fn bent_maximum_is_tight() {
        assert_eq!(bent_maximum(-1.0, -0.5, 2.0, 0.0), -0.5);
        assert_eq!(bent_maximum(-0.5, -1.0, 2.0, 0.0), -0.5);
        // f(x) = 1 − (x − 1)² on [0, 2]: f(0) = f(2) = 0, f'' = −2, maximum 1 at x = 1.
        assert!((bent_maximum(0.0, 0.0, 2.0, 2.0) - 1.0).abs() < 1e-15);
        // A steep rise ending just below zero: the bent maximum is the end value.
        assert!((bent_maximum(-1.0, -1e-3, 0.5, 0.1) + 1e-3).abs() < 1e-15);
    }

    /// A block-diagonal real matrix with eigenvalues σ_i(U) ± iω_i, ω_i = 1, 2, 3, …
    fn family(sigmas: &[f64]) -> DMatrix<f64> {
        let n = 2 * sigmas.len();
        let mut a = DMatrix::zeros(n, n);
        for (i, &s) in sigmas.iter().enumerate() {
            let w = (i + 1) as f64;
            a[(2 * i, 2 * i)] = s;
            a[(2 * i + 1, 2 * i + 1)] = s;
            a[(2 * i, 2 * i + 1)] = w;
            a[(2 * i + 1, 2 * i)] = -w;
        }
        a
    }

    fn eigenvalues_of(
        sigmas: &(dyn Fn(f64) -> Vec<f64> + Sync),
    ) -> impl Fn(f64) -> Result<Vec<C64>> + Sync + '_ {
        move |u| Ok(crate::eigen::eigenvalues(family(&sigmas(u))).expect("converges"))
    }

    fn largest(values: &[C64]) -> f64 {
        values
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Mode 1: σ₁ = 0.01 − 0.1 (U − 31)², unstable for |U − 31| < √0.1 (30.6838–31.3162,
    /// 0.63 m/s wide, between the 2 m/s samples 30 and 32 where σ₁ = −0.09); mode 2:
    /// σ₂ = U/50 − 1, unstable from 50 exactly. The first onset is 31 − √0.1 and both stretches
    /// are found with their ends, to the 0.01 tolerance.
    #[test]
    fn narrow_window_between_samples_is_found() {
        let sigmas = |u: f64| vec![0.01 - 0.1 * (u - 31.0).powi(2), u / 50.0 - 1.0];
        let eval = eigenvalues_of(&sigmas);
        let grid: Vec<f64> = (0..=40).map(|i| 2.0 * i as f64).collect();
        assert!(largest(&eval(30.0).unwrap()) < 0.0);
        assert!(largest(&eval(32.0).unwrap()) < 0.0);
        let (on, off) = (31.0 - 0.1f64.sqrt(), 31.0 + 0.1f64.sqrt());
        let first = first_onset(&eval, &grid, 0.01).unwrap();
        let c = first.stretches[0].onset.unwrap();
        assert!((c.speed_m_s - on).abs() < 0.01, "{c:?}");
        assert!(c.bracket_m_s.1 - c.bracket_m_s.0 <= 0.01);
        let samples = grid
            .iter()
            .map(|&u| Sample::new(u, &eval(u).unwrap()))
            .collect();
        let all = unstable_stretches(&eval, samples, 0.01).unwrap().stretches;
        assert_eq!(all.len(), 2, "{all:?}");
        let speed = |c: Option<Crossing>| c.unwrap().speed_m_s;
        assert!((speed(all[0].onset) - on).abs() < 0.01);
        assert!((speed(all[0].restabilization) - off).abs() < 0.01);
        assert!((speed(all[1].onset) - 50.0).abs() < 0.01);
        assert!(all[1].restabilization.is_none());
    }

    /// A window hidden under a steadier mode: σ_A = −0.05 everywhere, σ_B = 0.01 − (U − 31)²/9
    /// (unstable for |U − 31| < 0.3). At the samples 28…34 σ_max = σ_A = −0.05 is flat, so
    /// σ_max alone gives no hint; σ_B's order statistic bends and the window is found.
    #[test]
    fn window_under_a_steady_mode_is_found() {
        let sigmas = |u: f64| vec![-0.05, 0.01 - (u - 31.0).powi(2) / 9.0];
        let eval = eigenvalues_of(&sigmas);
        for u in [28.0, 30.0, 32.0, 34.0] {
            let top = largest(&eval(u).unwrap());
            assert!((top + 0.05).abs() < 1e-12, "σ_max({u}) = {top}");
        }
        let grid: Vec<f64> = (0..=40).map(|i| 2.0 * i as f64).collect();
        let found = first_onset(&eval, &grid, 0.01).unwrap();
        let c = found.stretches[0].onset.unwrap();
        assert!((c.speed_m_s - 30.7).abs() < 0.01, "{c:?}");
    }

    /// A family stable everywhere has no stretch (and is not refined where it is far from
    /// zero); one unstable at the first speed starts a stretch there.
    #[test]
    fn stable_and_unstable_at_start() {
        let grid: Vec<f64> = (0..=10).map(|i| 2.0 * i as f64).collect();
        let stable = |u: f64| vec![-1.0 - 0.01 * u, -2.0];
        let eval = eigenvalues_of(&stable);
        let out = first_onset(&eval, &grid, 0.01).unwrap();
        assert!(out.stretches.is_empty());
        assert_eq!(out.evaluations, grid.len());
        let unstable = |u: f64| vec![0.5 - 0.1 * u, -2.0];
        let eval = eigenvalues_of(&unstable);
        let out = first_onset(&eval, &grid, 0.01).unwrap();
        assert_eq!(out.stretches.len(), 1);
        assert!(out.stretches[0].onset.is_none());
        let samples = grid
            .iter()
            .map(|&u| Sample::new(u, &eval(u).unwrap()))
            .collect();
        let all = unstable_stretches(&eval, samples, 0.01).unwrap().stretches;
        let end = all[0].restabilization.unwrap().speed_m_s;
        assert!((end - 5.0).abs() < 0.01, "{end}");
    }

    /// A lightly damped resonance: σ = −0.05 + 0.06/(1 + ((U − U₀)/w)²), unstable for
    /// |U − U₀| < w/√5 (0.089 m/s wide for w = 0.1), much narrower than its curvature at the
    /// 2 m/s samples shows. Its tails still make a discrete local maximum of σ_max, which is
    /// searched, so the onset U₀ − w/√5 is found for every position of the window relative to
    /// the grid; the same bump peaking at −0.001 instead gives no onset.
    #[test]
    fn narrow_resonance_is_found_wherever_it_lies() {
        let grid: Vec<f64> = (0..=40).map(|k| 2.0 * k as f64).collect();
        let bump = |u0: f64, w: f64, height: f64| {
            move |u: f64| -> Result<Vec<C64>> {
                let s = -0.05 + height / (1.0 + ((u - u0) / w).powi(2));
                Ok(vec![
                    C64::new(s, 1.0),
                    C64::new(s, -1.0),
                    C64::new(-1.0, 0.0),
                ])
            }
        };
        for w in [0.1, 0.5, 1.0] {
            for i in 0..20 {
                let u0 = 31.0 + 0.1 * i as f64;
                let eval = bump(u0, w, 0.06);
                let out = first_onset(&eval, &grid, 0.01).unwrap();
                let want = u0 - w / 5f64.sqrt();
                let got = out.stretches.first().and_then(|s| s.onset);
                assert!(
                    got.is_some_and(|c| (c.speed_m_s - want).abs() < 0.01),
                    "w = {w}, U0 = {u0}: {got:?}, want {want}"
                );
                let below = bump(u0, w, 0.049);
                assert!(first_onset(&below, &grid, 0.01)
                    .unwrap()
                    .stretches
                    .is_empty());
            }
        }
    }

    /// A neutral mode (σ = 0 up to rounding: an undamped device the deck does not drive) is
    /// not an instability. The family is given in a rotated basis Q A Qᵀ, so the computed
    /// real part of the neutral pair is rounding of either sign (positive at some grid speeds:
    /// checked); the onset is that of σ₂ = U/50 − 1, at 50 exactly.
    #[test]
    fn neutral_modes_are_not_unstable() {
        let n = 6;
        let m = DMatrix::from_fn(n, n, |i, j| (1.0 + 7.0 * i as f64 + 3.0 * j as f64).sin());
        let q = m.qr().q();
        let eval = |u: f64| -> Result<Vec<C64>> {
            let a = family(&[0.0, u / 50.0 - 1.0, -0.3]);
            let rotated = &q * a * q.transpose();
            Ok(crate::eigen::eigenvalues(rotated).expect("converges"))
        };
        let grid: Vec<f64> = (0..=40).map(|i| 2.0 * i as f64).collect();
        let rounding_positive = grid
            .iter()
            .filter(|&&u| u < 48.0 && largest(&eval(u).unwrap()) > 0.0)
            .count();
        assert!(
            rounding_positive > 0,
            "the test needs rounding of both signs"
        );
        let out = first_onset(&eval, &grid, 0.01).unwrap();
        let c = out.stretches[0].onset.expect("stable at the start");
        assert!((c.speed_m_s - 50.0).abs() < 0.01, "{c:?}");
    }
}
