//! Values-only stability search (MODEL.md §6): the wind speeds at which the largest real part
//! σ_max(U) of the eigenvalues of A(U) crosses zero, found so that an instability window
//! narrower than the sampling step is not stepped over.
//!
//! **Bound between samples.** The real parts of all eigenvalues at one speed, sorted in
//! decreasing order, are continuous functions r₁(U) ≥ r₂(U) ≥ … ≥ r_n(U) of the wind speed
//! (r₁ = σ_max). Between two neighbouring samples a < b each r_k is bounded by its linear
//! interpolant p_k bent by the largest curvature the samples allow,
//!
//! ```text
//! max over [a, b] of r_k  ≤  max over x in [a, b] of  p_k(x) + ½ s K_k (x − a)(b − x),
//! ```
//!
//! where K_k = max |2 r_k[x₀, x₁, x₂]| is the largest second divided difference of r_k over the
//! two sample triples that contain [a, b] (its local curvature) and s = [`CURVATURE_SAFETY`].
//! A stable interval where any bound reaches zero is halved, and the halves are judged again
//! with their new, more local triples, until every bound is negative or the interval is
//! narrower than the speed tolerance. The maximum of the bent interpolant (not the endpoint
//! value plus a margin) is used, so an interval whose right end lies just below a crossing
//! with a steep rise is certified at once. Inside an unstable stretch the lower bound of r₁
//! decides in the same way whether the bridge can restabilize briefly.
//!
//! Why every r_k and not only σ_max: a mode that rises through zero between two samples while
//! a less damped, steady mode dominates at the samples leaves no trace in σ_max there; its own
//! order statistic bends at the samples and triggers the refinement.
//!
//! **Crossings.** An interval whose ends differ in stability holds a crossing. It is located by
//! regula falsi on σ_max with a pair of probes ±0.45 tol around each estimate (which closes the
//! bracket in one or two rounds on a smooth crossing), by bisection when an estimate failed to
//! halve the bracket, and the pieces left of the probes are judged like any other interval, so
//! that an earlier window inside the bracket is found first.
//!
//! **Limit.** A window whose whole rise and fall lies between two samples without bending the
//! real parts at the samples cannot be seen by any sampling: the step must resolve the
//! curvature of the real parts. On the Runyang model with TMD arrays the narrowest windows
//! measured are about 1 m/s wide with shoulders several m/s wide; a 2 m/s step sees them (see
//! the tests of [`crate::flutter`]).
//!
//! The evaluated speeds depend only on the inputs, not on the number of threads.

use crate::error::Result;
use rayon::prelude::*;
use serde::Serialize;

/// Factor on the sampled curvature of each real part in the bound between samples.
pub const CURVATURE_SAFETY: f64 = 4.0;

/// Coarse speeds evaluated at once (in parallel) by the lazy scan of [`first_onset`].
const BATCH: usize = 2;

/// Real parts of all eigenvalues at one wind speed, in decreasing order.
#[derive(Debug, Clone)]
pub struct Sample {
    pub speed_m_s: f64,
    real_parts: Vec<f64>,
}

impl Sample {
    /// A sample from the real parts of all eigenvalues (any order; NaN-free).
    pub fn new(speed_m_s: f64, mut real_parts: Vec<f64>) -> Sample {
        real_parts.sort_by(|a, b| b.total_cmp(a));
        Sample {
            speed_m_s,
            real_parts,
        }
    }

    /// σ_max, the largest real part (−∞ for an empty spectrum).
    pub fn largest(&self) -> f64 {
        self.real_parts
            .first()
            .copied()
            .unwrap_or(f64::NEG_INFINITY)
    }

    fn unstable(&self) -> bool {
        self.largest() > 0.0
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

/// The real parts of all eigenvalues of the family at one speed.
pub type RealParts<'e> = &'e (dyn Fn(f64) -> Result<Vec<f64>> + Sync);

/// The first onset of instability over `grid` (increasing speeds), to `tol`: the grid is
/// evaluated lazily, [`BATCH`] speeds at a time, up to its first unstable speed (or its end),
/// and refined between samples as the module documentation explains. Returns the first
/// stretch only (its `restabilization` is not searched).
pub fn first_onset(eval: RealParts, grid: &[f64], tol: f64) -> Result<SearchOutcome> {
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
    eval: RealParts,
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
    eval: RealParts<'e>,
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
    fn new(eval: RealParts<'e>, samples: Vec<Sample>, pending: Vec<f64>, tol: f64) -> Self {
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
            .map(|&u| Ok(Sample::new(u, eval(u)?)))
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

    /// Evaluates `speeds` (inside interval `i`) and inserts them after `samples[i]`.
    fn insert(&mut self, i: usize, speeds: &[f64]) -> Result<()> {
        let new = self.evaluate(speeds)?;
        self.samples.splice(i + 1..i + 1, new);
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
            let inside = match ends {
                Ends::Stable => bent_maximum(fa, fb, h, c) > 0.0,
                Ends::Unstable => -bent_maximum(-fa, -fb, h, c) <= 0.0,
            };
            if inside {
                return Ok(false);
            }
        }
        Ok(true)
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
                (false, false) => (wide && !self.certified(i, Ends::Stable)?).then(|| vec![mid]),
                (true, true) => (wide && !self.certified(i, Ends::Unstable)?).then(|| vec![mid]),
                _ => wide.then(|| self.probes(i)),
            };
            if let Some(speeds) = split {
                self.insert(i, &speeds)?;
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

    fn real_parts_of(
        sigmas: &(dyn Fn(f64) -> Vec<f64> + Sync),
    ) -> impl Fn(f64) -> Result<Vec<f64>> + Sync + '_ {
        move |u| {
            let values = crate::eigen::eigenvalues(family(&sigmas(u))).expect("converges");
            Ok(values.iter().map(|l| l.re).collect())
        }
    }

    /// Mode 1: σ₁ = 0.01 − 0.1 (U − 31)², unstable for |U − 31| < √0.1 (30.6838–31.3162,
    /// 0.63 m/s wide, between the 2 m/s samples 30 and 32 where σ₁ = −0.09); mode 2:
    /// σ₂ = U/50 − 1, unstable from 50 exactly. The first onset is 31 − √0.1 and both stretches
    /// are found with their ends, to the 0.01 tolerance.
    #[test]
    fn narrow_window_between_samples_is_found() {
        let sigmas = |u: f64| vec![0.01 - 0.1 * (u - 31.0).powi(2), u / 50.0 - 1.0];
        let eval = real_parts_of(&sigmas);
        let grid: Vec<f64> = (0..=40).map(|i| 2.0 * i as f64).collect();
        assert!(eval(30.0).unwrap().iter().all(|&s| s < 0.0));
        assert!(eval(32.0).unwrap().iter().all(|&s| s < 0.0));
        let (on, off) = (31.0 - 0.1f64.sqrt(), 31.0 + 0.1f64.sqrt());
        let first = first_onset(&eval, &grid, 0.01).unwrap();
        let c = first.stretches[0].onset.unwrap();
        assert!((c.speed_m_s - on).abs() < 0.01, "{c:?}");
        assert!(c.bracket_m_s.1 - c.bracket_m_s.0 <= 0.01);
        let samples = grid
            .iter()
            .map(|&u| Sample::new(u, eval(u).unwrap()))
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
        let eval = real_parts_of(&sigmas);
        for u in [28.0, 30.0, 32.0, 34.0] {
            let top = eval(u).unwrap().into_iter().fold(f64::MIN, f64::max);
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
        let eval = real_parts_of(&stable);
        let out = first_onset(&eval, &grid, 0.01).unwrap();
        assert!(out.stretches.is_empty());
        assert_eq!(out.evaluations, grid.len());
        let unstable = |u: f64| vec![0.5 - 0.1 * u, -2.0];
        let eval = real_parts_of(&unstable);
        let out = first_onset(&eval, &grid, 0.01).unwrap();
        assert_eq!(out.stretches.len(), 1);
        assert!(out.stretches[0].onset.is_none());
        let samples = grid
            .iter()
            .map(|&u| Sample::new(u, eval(u).unwrap()))
            .collect();
        let all = unstable_stretches(&eval, samples, 0.01).unwrap().stretches;
        let end = all[0].restabilization.unwrap().speed_m_s;
        assert!((end - 5.0).abs() < 0.01, "{end}");
    }
}
