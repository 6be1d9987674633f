//! Linear flutter analysis (MODEL.md §6, paper Fig. 4): the eigenvalues of A(U) over a
//! wind-speed range.
//!
//! - [`search`]: the values-only stability search — the first speed at which any eigenvalue
//!   crosses into the right half-plane, and every unstable window, located so that windows
//!   narrower than the sampling step are not stepped over
//!   ([`FlutterAnalysis::lowest_flutter_speed`], the flutter objective of the optimizer).
//! - [`tracking`]: modes followed from speed to speed for the loci, by their eigenvalues where
//!   that is unambiguous and by their shapes (modal assurance criterion) elsewhere.
//! - [`crossing`]: each tracked mode's zero crossings located to [`SPEED_TOLERANCE_M_S`]
//!   (flutter conditions and restabilizations).
//! - [`loci`]: [`FlutterAnalysis::analyse`], which puts the three together and checks that the
//!   tracked conditions and the values-only windows agree.
//! - [`shape`]: mode shapes of the flutter conditions along the span.

use crate::absorber::AbsorberArray;
use crate::bridge::Bridge;
use crate::complex::C64;
use crate::eigen::SchurFactors;
use crate::error::{ModelError, Result};
use crate::galerkin::{basis, Field};
use crate::linear::LinearSystem;
use crate::modes::{argmax, Symmetry};
use nalgebra::DVector;
use rayon::prelude::*;

pub mod crossing;
pub mod loci;
pub mod search;
pub mod shape;
pub mod tracking;

pub use crossing::FlutterCondition;
pub use loci::{Eigenvectors, FlutterReport, InstabilityWindow};
pub use shape::ModeShape;
pub use tracking::{LocusPoint, Track};

/// Every speed reported by the analysis (onsets, restabilizations) is located to this (m/s).
pub const SPEED_TOLERANCE_M_S: f64 = 0.01;

/// One eigenvalue of A(U) with its classification.
#[derive(Debug, Clone)]
pub struct AeroelasticMode {
    /// λ = σ + iω_d (nondimensional).
    pub eigenvalue: C64,
    /// ω_d ω/(2π) (Hz).
    pub frequency_hz: f64,
    /// −σ/|λ|.
    pub damping_ratio: f64,
    /// σ ω (rad/s): positive means growing.
    pub real_part_rad_s: f64,
    /// Dominant deck field (by modal kinetic energy).
    pub field: Field,
    /// Symmetric or skew (odd or even sine terms dominate).
    pub symmetry: Symmetry,
    /// Share of the modal kinetic energy in the deck (the rest is in the absorbers).
    pub deck_share: f64,
    /// Dominant sine term k.
    pub wavenumber: usize,
    /// Displacement part of the eigenvector: [q, p, y].
    pub shape: DVector<C64>,
    /// √(generalized mass)-weighted shape of unit norm, for the modal assurance criterion.
    weighted: DVector<C64>,
}

impl AeroelasticMode {
    /// Modal assurance criterion |aᴴ M b|²/((aᴴ M a)(bᴴ M b)) with the generalized masses M.
    pub fn mac(&self, other: &AeroelasticMode) -> f64 {
        self.weighted.dotc(&other.weighted).norm_sqr()
    }
}

/// All oscillatory (Im λ > 0) and real modes at one wind speed.
#[derive(Debug, Clone)]
pub struct Spectrum {
    pub speed_m_s: f64,
    pub modes: Vec<AeroelasticMode>,
}

/// Result of [`FlutterAnalysis::flutter_search`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlutterSearch {
    /// The lowest speed of the range at which an eigenvalue has a positive real part, to
    /// [`SPEED_TOLERANCE_M_S`] (the start of the range if already unstable there); `None` if
    /// the bridge is stable over the whole range.
    pub speed_m_s: Option<f64>,
    /// Eigenvalue problems solved (values only).
    pub evaluations: usize,
}

/// The linear flutter model of a bridge with an absorber array.
pub struct FlutterAnalysis<'a> {
    bridge: &'a Bridge,
    array: &'a AbsorberArray,
    system: LinearSystem,
}

impl<'a> FlutterAnalysis<'a> {
    /// Prepares the U-independent matrices.
    pub fn new(bridge: &'a Bridge, array: &'a AbsorberArray) -> Self {
        FlutterAnalysis {
            bridge,
            array,
            system: LinearSystem::new(bridge, array),
        }
    }

    /// The underlying linear system.
    pub fn system(&self) -> &LinearSystem {
        &self.system
    }

    fn factors(&self, speed_m_s: f64) -> Result<SchurFactors> {
        let a = self.system.matrix(self.bridge.scales.speed(speed_m_s));
        SchurFactors::new(a).ok_or_else(|| ModelError::Eigen {
            speed_m_s,
            reason: "the Schur iteration did not converge".into(),
        })
    }

    /// All eigenvalues of A(U) at one speed, values only ([`crate::eigen::eigenvalues`]).
    pub fn eigenvalues(&self, speed_m_s: f64) -> Result<Vec<C64>> {
        let a = self.system.matrix(self.bridge.scales.speed(speed_m_s));
        crate::eigen::eigenvalues(a).ok_or_else(|| ModelError::Eigen {
            speed_m_s,
            reason: "neither the QR iteration nor the Schur iteration converged".into(),
        })
    }

    /// Real parts of all eigenvalues at one speed (values only; nondimensional).
    fn real_parts(&self, speed_m_s: f64) -> Result<Vec<f64>> {
        Ok(self.eigenvalues(speed_m_s)?.iter().map(|l| l.re).collect())
    }

    /// Largest real part of the eigenvalues (nondimensional), values only.
    pub fn max_growth_rate(&self, speed_m_s: f64) -> Result<f64> {
        Ok(self
            .real_parts(speed_m_s)?
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max))
    }

    /// Classified modes at one wind speed (one entry per complex pair, Im λ > 0, and one per
    /// real eigenvalue), ordered by Im λ.
    pub fn spectrum(&self, speed_m_s: f64) -> Result<Spectrum> {
        let f = self.factors(speed_m_s)?;
        let nx = self.system.coordinates();
        let mut modes: Vec<AeroelasticMode> = f
            .eigenvalues()
            .into_iter()
            .filter(|(l, _)| l.im >= 0.0)
            .map(|(l, b)| {
                let v = f.eigenvector(l, b, nx);
                self.classify(l, v)
            })
            .collect();
        modes.sort_by(|a, b| a.eigenvalue.im.total_cmp(&b.eigenvalue.im));
        Ok(Spectrum { speed_m_s, modes })
    }

    /// Spectra at every speed (computed in parallel, returned in order).
    pub fn spectra(&self, speeds: &[f64]) -> Result<Vec<Spectrum>> {
        speeds.par_iter().map(|&u| self.spectrum(u)).collect()
    }

    /// Tracks the modes of consecutive spectra by greedy MAC matching (every step has
    /// eigenvectors; [`FlutterAnalysis::analyse`] tracks with fewer). Returns the tracks and,
    /// per spectrum, the track index of each mode.
    pub fn track(&self, spectra: &[Spectrum]) -> (Vec<Track>, Vec<Vec<usize>>) {
        let stations: Vec<tracking::Station> = spectra
            .iter()
            .map(|sp| tracking::Station {
                speed_m_s: sp.speed_m_s,
                values: sp.modes.iter().map(|m| m.eigenvalue).collect(),
                modes: Some(sp.modes.clone()),
            })
            .collect();
        let t = self.assemble_tracks(&stations);
        (t.tracks, t.ids)
    }

    fn classify(&self, l: C64, shape: DVector<C64>) -> AeroelasticMode {
        let n = self.system.n;
        let g = &self.bridge.galerkin;
        let mut per_k = vec![0.0; n];
        let (mut ev, mut et) = (0.0, 0.0);
        for k in 0..n {
            let wv = g.mass_vertical * shape[k].norm_sqr();
            let wt = g.mass_torsional * shape[n + k].norm_sqr();
            ev += wv;
            et += wt;
            per_k[k] = wv + wt;
        }
        let mut edev = 0.0;
        for (i, d) in self.array.devices.iter().enumerate() {
            let mut abs = shape[2 * n + i];
            for k in 0..n {
                abs += (shape[k] + shape[n + k] * d.side) * basis(k + 1, d.x);
            }
            edev += d.mu * abs.norm_sqr();
        }
        let s = &self.bridge.scales;
        let deck = ev + et;
        let mut weighted = shape.clone();
        for (x, w) in weighted.iter_mut().zip(&self.system.weights) {
            *x *= w.sqrt();
        }
        let norm = weighted.norm();
        if norm > 0.0 {
            weighted /= C64::new(norm, 0.0);
        }
        AeroelasticMode {
            weighted,
            eigenvalue: l,
            frequency_hz: s.hz(l.im),
            damping_ratio: tracking::damping_ratio(l),
            real_part_rad_s: s.rate_rad_s(l.re),
            field: if ev >= et {
                Field::Vertical
            } else {
                Field::Torsional
            },
            symmetry: Symmetry::of_weights(&per_k),
            deck_share: if deck + edev > 0.0 {
                deck / (deck + edev)
            } else {
                1.0
            },
            wavenumber: 1 + argmax(&per_k),
            shape,
        }
    }

    /// The lowest wind speed in [from, to] at which any eigenvalue has a positive real part
    /// (above the rounding band of [`search::NOISE_RELATIVE`]), to [`SPEED_TOLERANCE_M_S`];
    /// `None` if the bridge is stable over the whole range. Cost (N = 8, 30 devices, 0–80 m/s,
    /// `step` 2 m/s): 35 eigenvalue problems, 0.39 G instructions.
    pub fn lowest_flutter_speed(&self, from: f64, to: f64, step: f64) -> Result<Option<f64>> {
        Ok(self.flutter_search(from, to, step)?.speed_m_s)
    }

    /// [`FlutterAnalysis::lowest_flutter_speed`] with its cost. Values only: the grid
    /// `from..=to` by `step` is scanned up to its first unstable speed and refined between
    /// samples wherever the curvature of the real parts lets one of them reach zero
    /// ([`search`]), so an instability window narrower than `step` is found as long as the
    /// step resolves the bending of the real parts around it. The evaluated speeds do not
    /// depend on the number of threads.
    pub fn flutter_search(&self, from: f64, to: f64, step: f64) -> Result<FlutterSearch> {
        let eval = |u: f64| self.eigenvalues(u);
        let outcome = search::first_onset(&eval, &speed_grid(from, to, step), SPEED_TOLERANCE_M_S)?;
        Ok(FlutterSearch {
            speed_m_s: outcome
                .stretches
                .first()
                .map(|s| s.onset.map(|c| c.speed_m_s).unwrap_or(from)),
            evaluations: outcome.evaluations,
        })
    }
}

/// Most points of a wind-speed grid ([`check_speed_grid`]).
pub const MAX_GRID_POINTS: f64 = 100_000.0;

/// Checks a wind-speed grid `from..=to` by `step` (m/s) given by a user, `path` naming its
/// fields (e.g. `flutter` for `flutter.from_m_s`, ...): 0 ≤ from < to ≤ 300 and at most
/// [`MAX_GRID_POINTS`] points, so that no grid is allocated beyond that.
pub fn check_speed_grid(path: &str, from: f64, to: f64, step: f64) -> Result<()> {
    use crate::error::invalid;
    let field = |f: &str| format!("{path}.{f}");
    if !(from.is_finite() && (0.0..300.0).contains(&from)) {
        return Err(invalid(field("from_m_s"), from, "m/s", "0 ≤ x < 300"));
    }
    if !(to.is_finite() && to <= 300.0 && to > from) {
        return Err(invalid(
            field("to_m_s"),
            to,
            "m/s",
            format!("from ({from}) < x ≤ 300"),
        ));
    }
    if !(step.is_finite() && step > 0.0) || (to - from) / step > MAX_GRID_POINTS {
        return Err(invalid(
            field("step_m_s"),
            step,
            "m/s",
            format!(
                "> 0 and ≥ (to − from)/{MAX_GRID_POINTS} = {} (at most {MAX_GRID_POINTS} speeds)",
                (to - from) / MAX_GRID_POINTS
            ),
        ));
    }
    Ok(())
}

/// Evenly spaced speeds from `from` to `to` inclusive (at most [`MAX_GRID_POINTS`] + 1 of them:
/// a finer step is cut short; user input is checked by [`check_speed_grid`] first).
pub fn speed_grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step + 1e-9)
        .floor()
        .clamp(0.0, MAX_GRID_POINTS) as usize;
    let mut v: Vec<f64> = (0..=n).map(|i| from + i as f64 * step).collect();
    if (v.last().copied().unwrap_or(from) - to).abs() > 1e-9 {
        v.push(to);
    }
    v
}
