//! Linear flutter analysis (MODEL.md §6, paper Fig. 4): spectra of A(U) over a wind-speed
//! range, modes tracked from speed to speed by their shapes (modal assurance criterion),
//! and every flutter condition — a tracked mode whose real part crosses zero — located by
//! bracketing on the grid, then bisection to 0.01 m/s.

use crate::absorber::AbsorberArray;
use crate::bridge::Bridge;
use crate::eigen::{SchurFactors, C64};
use crate::error::{ModelError, Result};
use crate::galerkin::{basis, Field};
use crate::linear::LinearSystem;
use crate::modes::{argmax, Symmetry};
use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

/// Bisection stops when the bracket is narrower than this (m/s).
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

/// A mode followed over the wind-speed range.
#[derive(Debug, Clone, Serialize)]
pub struct Track {
    /// Label from the classification at the first speed where the mode appeared, e.g.
    /// `torsional-skew-1` (the lowest skew torsional mode) or `absorber-3`.
    pub label: String,
    pub points: Vec<LocusPoint>,
}

/// A point of a locus.
#[derive(Debug, Clone, Serialize)]
pub struct LocusPoint {
    pub speed_m_s: f64,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub real_part_rad_s: f64,
    pub field: Field,
    pub symmetry: Symmetry,
    pub deck_share: f64,
}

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

/// A wind speed at which a mode's real part crosses zero.
#[derive(Debug, Clone, Serialize)]
pub struct FlutterCondition {
    pub speed_m_s: f64,
    pub frequency_hz: f64,
    pub symmetry: Symmetry,
    pub dominant_field: Field,
    pub deck_share: f64,
    pub wavenumber: usize,
    /// The tracked mode that goes unstable.
    pub mode: String,
    /// Growth-rate slope dσ/dU_w at the crossing ((rad/s) per (m/s)).
    pub growth_rate_slope: f64,
    /// "flutter" (oscillatory) or "divergence" (a real eigenvalue crosses zero).
    pub kind: String,
    pub shape: ModeShape,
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

    /// Largest real part of the eigenvalues (nondimensional), values only
    /// ([`crate::eigen::eigenvalues`]).
    pub fn max_growth_rate(&self, speed_m_s: f64) -> Result<f64> {
        let a = self.system.matrix(self.bridge.scales.speed(speed_m_s));
        let values = crate::eigen::eigenvalues(a).ok_or_else(|| ModelError::Eigen {
            speed_m_s,
            reason: "neither the QR iteration nor the Schur iteration converged".into(),
        })?;
        Ok(values
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max))
    }

    /// Classified modes at one wind speed (one entry per complex pair, Im λ > 0, and one per
    /// real eigenvalue).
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
            damping_ratio: if l.norm() > 0.0 {
                -l.re / l.norm()
            } else {
                0.0
            },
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

    /// Spectra at every speed (computed in parallel, returned in order).
    pub fn spectra(&self, speeds: &[f64]) -> Result<Vec<Spectrum>> {
        speeds.par_iter().map(|&u| self.spectrum(u)).collect()
    }

    /// Tracks the modes of consecutive spectra by greedy MAC matching. Returns the tracks and,
    /// per spectrum, the track index of each mode.
    pub fn track(&self, spectra: &[Spectrum]) -> (Vec<Track>, Vec<Vec<usize>>) {
        // Candidate matches of consecutive spectra, best first (independent: in parallel).
        let candidates: Vec<Vec<(f64, usize, usize)>> = (1..spectra.len())
            .into_par_iter()
            .map(|si| {
                let (prev, cur) = (&spectra[si - 1], &spectra[si]);
                let mut pairs = Vec::with_capacity(prev.modes.len() * cur.modes.len());
                for (a, ma) in prev.modes.iter().enumerate() {
                    for (b, mb) in cur.modes.iter().enumerate() {
                        let m = ma.mac(mb);
                        if m >= 0.1 {
                            pairs.push((m, a, b));
                        }
                    }
                }
                pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
                pairs
            })
            .collect();
        let mut tracks: Vec<Track> = Vec::new();
        let mut assignment: Vec<Vec<usize>> = Vec::with_capacity(spectra.len());
        for (si, sp) in spectra.iter().enumerate() {
            let mut ids = vec![usize::MAX; sp.modes.len()];
            if si > 0 {
                let prev_ids = &assignment[si - 1];
                let mut used_prev = vec![false; spectra[si - 1].modes.len()];
                for &(_, a, b) in &candidates[si - 1] {
                    if !used_prev[a] && ids[b] == usize::MAX {
                        used_prev[a] = true;
                        ids[b] = prev_ids[a];
                    }
                }
            }
            let new: Vec<usize> = (0..sp.modes.len())
                .filter(|&b| ids[b] == usize::MAX)
                .collect();
            for b in new {
                let label = self.label(sp, b, &tracks, si > 0);
                ids[b] = tracks.len();
                tracks.push(Track {
                    label,
                    points: Vec::new(),
                });
            }
            for (b, m) in sp.modes.iter().enumerate() {
                tracks[ids[b]].points.push(LocusPoint {
                    speed_m_s: sp.speed_m_s,
                    frequency_hz: m.frequency_hz,
                    damping_ratio: m.damping_ratio,
                    real_part_rad_s: m.real_part_rad_s,
                    field: m.field,
                    symmetry: m.symmetry,
                    deck_share: m.deck_share,
                });
            }
            assignment.push(ids);
        }
        (tracks, assignment)
    }

    fn label(&self, sp: &Spectrum, b: usize, tracks: &[Track], late: bool) -> String {
        let m = &sp.modes[b];
        let family = |x: &AeroelasticMode| -> String {
            if x.eigenvalue.im == 0.0 {
                "non-oscillatory".into()
            } else if x.deck_share >= 0.5 {
                let f = match x.field {
                    Field::Vertical => "vertical",
                    Field::Torsional => "torsional",
                };
                format!("{f}-{}", x.symmetry.name())
            } else {
                "absorber".into()
            }
        };
        let fam = family(m);
        let order = sp.modes[..b].iter().filter(|x| family(x) == fam).count() + 1;
        let mut label = format!("{fam}-{order}");
        if late || tracks.iter().any(|t| t.label == label) {
            label = format!("{label}@{:.1}m/s", sp.speed_m_s);
        }
        label
    }

    /// Loci over `speeds` and every flutter condition inside the range, each refined to
    /// [`SPEED_TOLERANCE_M_S`].
    pub fn analyse(&self, speeds: &[f64]) -> Result<FlutterReport> {
        let spectra = self.spectra(speeds)?;
        let (tracks, ids) = self.track(&spectra);
        let mut brackets = Vec::new();
        let mut restabilizations = Vec::new();
        for si in 1..spectra.len() {
            for (b, m) in spectra[si].modes.iter().enumerate() {
                let Some(a) = ids[si - 1].iter().position(|&t| t == ids[si][b]) else {
                    continue;
                };
                let before = &spectra[si - 1].modes[a];
                let (s0, s1) = (before.eigenvalue.re, m.eigenvalue.re);
                if s0 <= 0.0 && s1 > 0.0 {
                    brackets.push((si, a, b));
                } else if s0 > 0.0 && s1 <= 0.0 {
                    restabilizations.push(spectra[si].speed_m_s);
                }
            }
        }
        let mut conditions = brackets
            .par_iter()
            .map(|&(si, a, b)| {
                self.refine(
                    (spectra[si - 1].speed_m_s, &spectra[si - 1].modes[a]),
                    (spectra[si].speed_m_s, &spectra[si].modes[b]),
                    &tracks[ids[si][b]].label,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        conditions.sort_by(|a, b| a.speed_m_s.total_cmp(&b.speed_m_s));
        let unstable_at_start = spectra
            .first()
            .map(|s| s.modes.iter().any(|m| m.eigenvalue.re > 0.0))
            .unwrap_or(false);
        Ok(FlutterReport {
            speeds: speeds.to_vec(),
            tracks,
            conditions,
            restabilizations_m_s: restabilizations,
            unstable_at_start,
        })
    }

    /// The mode at `speed_m_s` that continues `reference`: eigenvectors are computed only for
    /// the few eigenvalues nearest to `predicted`, and the best MAC wins.
    fn continue_mode(
        &self,
        speed_m_s: f64,
        predicted: C64,
        reference: &AeroelasticMode,
    ) -> Result<AeroelasticMode> {
        let f = self.factors(speed_m_s)?;
        let nx = self.system.coordinates();
        let mut vals: Vec<(C64, usize)> = f
            .eigenvalues()
            .into_iter()
            .filter(|(l, _)| l.im >= 0.0)
            .collect();
        vals.sort_by(|x, y| {
            (x.0 - predicted)
                .norm()
                .total_cmp(&(y.0 - predicted).norm())
        });
        vals.truncate(4);
        vals.into_iter()
            .map(|(l, b)| self.classify(l, f.eigenvector(l, b, nx)))
            .max_by(|x, y| reference.mac(x).total_cmp(&reference.mac(y)))
            .ok_or_else(|| ModelError::Eigen {
                speed_m_s,
                reason: "no eigenvalues".into(),
            })
    }

    /// Bisection on the tracked mode's real part between a stable and an unstable grid speed.
    fn refine(
        &self,
        (mut lo, start): (f64, &AeroelasticMode),
        (mut hi, end): (f64, &AeroelasticMode),
        label: &str,
    ) -> Result<FlutterCondition> {
        let (mut m_lo, mut m_hi) = (start.clone(), end.clone());
        while hi - lo > SPEED_TOLERANCE_M_S {
            let mid = 0.5 * (lo + hi);
            let predicted = (m_lo.eigenvalue + m_hi.eigenvalue) * 0.5;
            let m = self.continue_mode(mid, predicted, &m_lo)?;
            if m.eigenvalue.re > 0.0 {
                hi = mid;
                m_hi = m;
            } else {
                lo = mid;
                m_lo = m;
            }
        }
        let (s_lo, s_hi) = (m_lo.real_part_rad_s, m_hi.real_part_rad_s);
        // Linear interpolation of σ inside the final bracket.
        let frac = if s_hi > s_lo {
            -s_lo / (s_hi - s_lo)
        } else {
            0.5
        };
        let speed = lo + (hi - lo) * frac.clamp(0.0, 1.0);
        let mode = if frac < 0.5 { &m_lo } else { &m_hi };
        Ok(FlutterCondition {
            speed_m_s: speed,
            frequency_hz: mode.frequency_hz,
            symmetry: mode.symmetry,
            dominant_field: mode.field,
            deck_share: mode.deck_share,
            wavenumber: mode.wavenumber,
            mode: label.to_string(),
            growth_rate_slope: if hi > lo {
                (s_hi - s_lo) / (hi - lo)
            } else {
                0.0
            },
            kind: if mode.eigenvalue.im == 0.0 {
                "divergence".into()
            } else {
                "flutter".into()
            },
            shape: self.sample_shape(&mode.shape, 101),
        })
    }

    /// The lowest wind speed in [from, to] at which any eigenvalue has a positive real part,
    /// to [`SPEED_TOLERANCE_M_S`]; `None` if the bridge is stable over the whole range.
    ///
    /// Values only: a coarse scan with `step` (evaluated two speeds at a time in parallel),
    /// then regula falsi on the largest real part with a probe pair ±tol/2 around each
    /// estimate, which closes the bracket in two or three rounds. A flutter window narrower
    /// than `step` can be missed: [`FlutterAnalysis::analyse`] gives the complete picture.
    /// The evaluated speeds do not depend on the number of threads.
    pub fn lowest_flutter_speed(&self, from: f64, to: f64, step: f64) -> Result<Option<f64>> {
        let grid = speed_grid(from, to, step);
        let batch = 2;
        let mut lo: Option<(f64, f64)> = None;
        let mut hi: Option<(f64, f64)> = None;
        'scan: for chunk in grid.chunks(batch) {
            let sig: Vec<f64> = chunk
                .par_iter()
                .map(|&u| self.max_growth_rate(u))
                .collect::<Result<_>>()?;
            for (&u, &s) in chunk.iter().zip(&sig) {
                if s > 0.0 {
                    hi = Some((u, s));
                    break 'scan;
                }
                lo = Some((u, s));
            }
        }
        let Some((mut b, mut fb)) = hi else {
            return Ok(None);
        };
        let Some((mut a, mut fa)) = lo else {
            return Ok(Some(b));
        };
        let tol = SPEED_TOLERANCE_M_S;
        while b - a > tol {
            let est = if fb > fa {
                a + (b - a) * (-fa) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            let est = est.clamp(a + 0.3 * tol, b - 0.3 * tol);
            let probes = [est - 0.45 * tol, est + 0.45 * tol];
            let sig: Vec<f64> = probes
                .par_iter()
                .map(|&u| self.max_growth_rate(u))
                .collect::<Result<_>>()?;
            for (&u, &s) in probes.iter().zip(&sig) {
                if s > 0.0 {
                    if u < b {
                        b = u;
                        fb = s;
                    }
                } else if u > a {
                    a = u;
                    fa = s;
                }
            }
        }
        let frac = if fb > fa { -fa / (fb - fa) } else { 0.5 };
        Ok(Some(a + (b - a) * frac.clamp(0.0, 1.0)))
    }

    /// Samples a displacement eigenvector's deck part along the span.
    pub fn sample_shape(&self, shape: &DVector<C64>, points: usize) -> ModeShape {
        let n = self.system.n;
        let s = &self.bridge.scales;
        let half_width = 0.5 * self.bridge.aero.b;
        let xs: Vec<f64> = (0..points)
            .map(|i| i as f64 / (points - 1) as f64)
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

/// Result of [`FlutterAnalysis::analyse`].
#[derive(Debug, Clone, Serialize)]
pub struct FlutterReport {
    pub speeds: Vec<f64>,
    pub tracks: Vec<Track>,
    /// Onsets of instability, ordered by speed.
    pub conditions: Vec<FlutterCondition>,
    /// Grid speeds just past which a mode became stable again.
    pub restabilizations_m_s: Vec<f64>,
    /// Whether a mode was already unstable at the first speed.
    pub unstable_at_start: bool,
}

impl FlutterReport {
    /// The lowest flutter speed, if any.
    pub fn flutter_speed(&self) -> Option<f64> {
        self.conditions.first().map(|c| c.speed_m_s)
    }

    /// The track of the lowest torsional mode of the given symmetry at the first speed (the
    /// curves of paper Fig. 4).
    pub fn torsional_branch(&self, symmetry: Symmetry) -> Option<&Track> {
        let label = format!("torsional-{}-1", symmetry.name());
        self.tracks.iter().find(|t| t.label == label)
    }
}

/// Evenly spaced speeds from `from` to `to` inclusive.
pub fn speed_grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step + 1e-9).floor() as usize;
    let mut v: Vec<f64> = (0..=n).map(|i| from + i as f64 * step).collect();
    if (v.last().copied().unwrap_or(from) - to).abs() > 1e-9 {
        v.push(to);
    }
    v
}
