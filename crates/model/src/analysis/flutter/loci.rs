//! [`FlutterAnalysis::analyse`]: the loci of paper Fig. 4 over a speed grid, every flutter
//! condition of a tracked mode, and every instability window of the whole system, checked
//! against each other (MODEL.md §6).
//!
//! 1. Stations and tracks ([`super::tracking`]): the eigenvalues alone (values-only QR,
//!    [`crate::hqr`]) at most speeds; the Schur form with eigenvectors at the first and last
//!    speed, every [`CLASSIFY_EVERY_M_S`] and wherever tracking or per-point classification
//!    needs it — or at every speed with [`Eigenvectors::EverySpeed`] (the reference route).
//! 2. Conditions and restabilizations: each sign change of a tracked mode's real part between
//!    two grid speeds, located to [`SPEED_TOLERANCE_M_S`] ([`super::crossing`]).
//! 3. Windows: the values-only search ([`super::search`]) over the eigenvalues already
//!    computed, refined between grid speeds, so that a window narrower than the grid step
//!    is found; it runs alongside step 2.
//! 4. Reconciliation: a window onset without a tracked condition within twice the tolerance
//!    (a mode that went unstable and back between two grid speeds) gets its condition from the
//!    values-only bracket, labelled with the track passing nearest. Then every condition must
//!    lie in a window; otherwise the analysis fails with an error rather than report two
//!    different flutter speeds. [`FlutterReport::flutter_speed`] is the first window's onset,
//!    which therefore agrees with the first condition and with
//!    [`FlutterAnalysis::lowest_flutter_speed`] over the same range.
//!
//! Cost on `ve-paper.json` (N = 8, 30 devices, 0–80 m/s by 0.5 m/s): 2.7 G instructions on one
//! thread against 4.3 G with eigenvectors at every speed before this module existed
//! (`valgrind --tool=callgrind`; `benches/flutter.rs` for wall times).

use super::crossing::{Bracket, FlutterCondition, Point};
use super::search::{self, neutral_band, Sample, UnstableStretch};
use super::tracking::{Station, Track, Tracking};
use super::{FlutterAnalysis, SPEED_TOLERANCE_M_S};
use crate::complex::C64;
use crate::error::{ModelError, Result};
use rayon::prelude::*;
use serde::Serialize;

/// Spacing of the speeds classified from the start by [`Eigenvectors::WhereNeeded`] (m/s).
pub const CLASSIFY_EVERY_M_S: f64 = 2.0;

/// Where [`FlutterAnalysis::analyse_with`] computes eigenvectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Eigenvectors {
    /// At every speed of the grid; every step is tracked by MAC (the reference route).
    EverySpeed,
    /// At the first and last speed, every [`CLASSIFY_EVERY_M_S`], and where the eigenvalues
    /// cannot decide the tracking or a point's classification ([`super::tracking`]).
    WhereNeeded,
}

/// A stretch of wind speeds where at least one eigenvalue has a positive real part.
#[derive(Debug, Clone, Serialize)]
pub struct InstabilityWindow {
    /// Where the first eigenvalue crosses into the right half-plane (m/s, to 0.01 m/s); the
    /// first speed of the range if the bridge is already unstable there.
    pub onset_m_s: f64,
    /// Where the last unstable eigenvalue is back in the left half-plane (m/s, to 0.01 m/s);
    /// `None` if the bridge is still unstable at the end of the range.
    pub restabilization_m_s: Option<f64>,
    /// The tracked modes that go unstable inside the window (by their conditions), or are
    /// unstable at the start of the range.
    pub modes: Vec<String>,
}

/// Result of [`FlutterAnalysis::analyse`].
#[derive(Debug, Clone, Serialize)]
pub struct FlutterReport {
    pub speeds: Vec<f64>,
    pub tracks: Vec<Track>,
    /// Onsets of instability of the tracked modes, ordered by speed.
    pub conditions: Vec<FlutterCondition>,
    /// Speeds at which a tracked mode becomes stable again, refined like the onsets, in
    /// increasing order.
    pub restabilizations_m_s: Vec<f64>,
    /// Whether a mode was already unstable at the first speed.
    pub unstable_at_start: bool,
    /// Every stretch of the range where the bridge is unstable (values-only search,
    /// [`super::search`]), in increasing order.
    pub windows: Vec<InstabilityWindow>,
}

impl FlutterReport {
    /// The lowest flutter speed: the onset of the first instability window (the first speed
    /// of the range if already unstable there), if any. It agrees with the first condition
    /// and with [`FlutterAnalysis::lowest_flutter_speed`] over the same range.
    pub fn flutter_speed(&self) -> Option<f64> {
        self.windows.first().map(|w| w.onset_m_s)
    }

    /// The track of the lowest torsional mode of the given symmetry at the first speed (the
    /// curves of paper Fig. 4).
    pub fn torsional_branch(&self, symmetry: crate::modes::Symmetry) -> Option<&Track> {
        let label = format!("torsional-{}-1", symmetry.name());
        self.tracks.iter().find(|t| t.label == label)
    }
}

/// All eigenvalues from those with Im λ ≥ 0 (the conjugate of each complex one added).
fn with_conjugates(values: &[C64]) -> Vec<C64> {
    let mut all = Vec::with_capacity(2 * values.len());
    for l in values {
        all.push(*l);
        if l.im > 0.0 {
            all.push(l.conj());
        }
    }
    all
}

impl FlutterAnalysis<'_> {
    /// Loci over `speeds`, every flutter condition and restabilization of a tracked mode and
    /// every instability window inside the range, each located to [`SPEED_TOLERANCE_M_S`];
    /// eigenvectors [`Eigenvectors::WhereNeeded`].
    pub fn analyse(&self, speeds: &[f64]) -> Result<FlutterReport> {
        self.analyse_with(speeds, Eigenvectors::WhereNeeded)
    }

    /// [`FlutterAnalysis::analyse`] with a choice of where eigenvectors are computed.
    pub fn analyse_with(&self, speeds: &[f64], vectors: Eigenvectors) -> Result<FlutterReport> {
        let (stations, tracking) = self.tracked_stations(speeds, vectors)?;
        let tracks = &tracking.tracks;
        let (mut onsets, mut falls) = (Vec::new(), Vec::new());
        let bands: Vec<f64> = stations.iter().map(|s| neutral_band(&s.values)).collect();
        for (t, m) in tracking.members.iter().enumerate() {
            for w in m.windows(2) {
                let at = |(si, b): (usize, usize)| -> Point {
                    (stations[si].speed_m_s, stations[si].values[b])
                };
                let (p0, p1) = (at(w[0]), at(w[1]));
                let band = bands[w[0].0].max(bands[w[1].0]);
                if p0.1.re <= band && p1.1.re > band {
                    onsets.push((t, p0, p1, band));
                } else if p0.1.re > band && p1.1.re <= band {
                    falls.push((p0, p1, band));
                }
            }
        }
        // The values-only windows from the eigenvalues already computed, while the tracked
        // crossings are located (independent work, in parallel).
        let samples: Vec<Sample> = stations
            .iter()
            .map(|s| Sample::new(s.speed_m_s, &with_conjugates(&s.values)))
            .collect();
        let eval = |u: f64| self.eigenvalues(u);
        let ((conditions, restabilizations), stretches) = rayon::join(
            || {
                rayon::join(
                    || {
                        onsets
                            .par_iter()
                            .map(|&(t, lo, hi, band)| {
                                let bracket = self.locate_crossing(lo, hi, band)?;
                                self.condition(&bracket, &tracks[t].label)
                            })
                            .collect::<Result<Vec<_>>>()
                    },
                    || {
                        falls
                            .par_iter()
                            .map(|&(lo, hi, band)| {
                                Ok(self.locate_crossing(lo, hi, band)?.speed_m_s())
                            })
                            .collect::<Result<Vec<_>>>()
                    },
                )
            },
            || search::unstable_stretches(&eval, samples, SPEED_TOLERANCE_M_S),
        );
        let (mut conditions, mut restabilizations_m_s) = (conditions?, restabilizations?);
        let stretches = stretches?.stretches;
        restabilizations_m_s.sort_by(f64::total_cmp);
        let unstable_at_start = stations
            .first()
            .map(|s| s.values.iter().any(|l| l.re > neutral_band(&s.values)))
            .unwrap_or(false);
        // An onset the tracked modes did not show (a window between two grid speeds) gets
        // its condition from the values-only bracket.
        let missing: Vec<Bracket> = stretches
            .iter()
            .filter_map(|s| s.onset)
            .filter(|c| {
                !conditions
                    .iter()
                    .any(|k| (k.speed_m_s - c.speed_m_s).abs() <= 2.0 * SPEED_TOLERANCE_M_S)
            })
            .map(|c| self.onset_bracket(c.bracket_m_s))
            .collect::<Result<_>>()?;
        for b in missing {
            let label = label_near(&stations, &tracking, b.hi);
            conditions.push(self.condition(&b, &label)?);
        }
        conditions.sort_by(|a, b| a.speed_m_s.total_cmp(&b.speed_m_s));
        let windows = windows(&stretches, &conditions, &stations, &tracking);
        check_consistency(&windows, &conditions)?;
        Ok(FlutterReport {
            speeds: speeds.to_vec(),
            tracks: tracking.tracks,
            conditions,
            restabilizations_m_s,
            unstable_at_start,
            windows,
        })
    }

    /// Stations over `speeds` with eigenvectors where `vectors` asks and wherever the
    /// tracking needs them, and their tracks.
    fn tracked_stations(
        &self,
        speeds: &[f64],
        vectors: Eigenvectors,
    ) -> Result<(Vec<Station>, Tracking)> {
        let first = speeds.first().copied().unwrap_or(0.0);
        let slot = |u: f64| ((u - first) / CLASSIFY_EVERY_M_S + 1e-9).floor() as i64;
        let classified: Vec<bool> = (0..speeds.len())
            .map(|i| {
                vectors == Eigenvectors::EverySpeed
                    || i == 0
                    || i + 1 == speeds.len()
                    || slot(speeds[i]) != slot(speeds[i - 1])
            })
            .collect();
        let mut stations: Vec<Station> = speeds
            .par_iter()
            .zip(&classified)
            .map(|(&u, &c)| {
                if c {
                    self.classified_station(u)
                } else {
                    let mut values: Vec<C64> = self
                        .eigenvalues(u)?
                        .into_iter()
                        .filter(|l| l.im >= 0.0)
                        .collect();
                    values.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
                    Ok(Station {
                        speed_m_s: u,
                        values,
                        modes: None,
                    })
                }
            })
            .collect::<Result<_>>()?;
        loop {
            let tracking = self.assemble_tracks(&stations);
            if tracking.needs_vectors.is_empty() {
                return Ok((stations, tracking));
            }
            let new: Vec<usize> = tracking.needs_vectors.into_iter().collect();
            let classified: Vec<Station> = new
                .par_iter()
                .map(|&si| self.classified_station(stations[si].speed_m_s))
                .collect::<Result<_>>()?;
            for (si, st) in new.into_iter().zip(classified) {
                stations[si] = st;
            }
        }
    }

    fn classified_station(&self, speed_m_s: f64) -> Result<Station> {
        let sp = self.spectrum(speed_m_s)?;
        Ok(Station {
            speed_m_s,
            values: sp.modes.iter().map(|m| m.eigenvalue).collect(),
            modes: Some(sp.modes),
        })
    }

    /// The bracket of a values-only onset with the eigenvalue that crosses: the largest real
    /// part at the unstable end and the eigenvalue nearest to it at the stable end.
    fn onset_bracket(&self, (lo, hi): (f64, f64)) -> Result<Bracket> {
        let upper = |u: f64| -> Result<Vec<C64>> {
            Ok(self
                .eigenvalues(u)?
                .into_iter()
                .filter(|l| l.im >= 0.0)
                .collect())
        };
        let at_hi = upper(hi)?;
        let l_hi = at_hi
            .iter()
            .copied()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .ok_or_else(|| ModelError::Eigen {
                speed_m_s: hi,
                reason: "no eigenvalues".into(),
            })?;
        let l_lo = upper(lo)?
            .into_iter()
            .min_by(|a, b| (a - l_hi).norm().total_cmp(&(b - l_hi).norm()))
            .unwrap_or(l_hi);
        Ok(Bracket {
            lo: (lo, l_lo),
            hi: (hi, l_hi),
        })
    }
}

/// The label of the track passing nearest to `point` between the stations around it.
fn label_near(stations: &[Station], tracking: &Tracking, (u, l): Point) -> String {
    let s1 = stations
        .iter()
        .position(|s| s.speed_m_s >= u)
        .unwrap_or(stations.len().saturating_sub(1));
    let s0 = s1.saturating_sub(1);
    let mut best: Option<(f64, usize)> = None;
    for (a, &t) in tracking.ids[s0].iter().enumerate() {
        let Some(b) = tracking.ids[s1].iter().position(|&x| x == t) else {
            continue;
        };
        let (u0, u1) = (stations[s0].speed_m_s, stations[s1].speed_m_s);
        let (l0, l1) = (stations[s0].values[a], stations[s1].values[b]);
        let w = if u1 > u0 { (u - u0) / (u1 - u0) } else { 0.0 };
        let d = (l0 + (l1 - l0) * w - l).norm();
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, t));
        }
    }
    best.map(|(_, t)| tracking.tracks[t].label.clone())
        .unwrap_or_else(|| format!("unstable@{u:.2}m/s"))
}

/// The windows of the values-only stretches, with the modes that go unstable inside them.
fn windows(
    stretches: &[UnstableStretch],
    conditions: &[FlutterCondition],
    stations: &[Station],
    tracking: &Tracking,
) -> Vec<InstabilityWindow> {
    let tol2 = 2.0 * SPEED_TOLERANCE_M_S;
    let start = stations.first().map(|s| s.speed_m_s).unwrap_or(0.0);
    stretches
        .iter()
        .map(|s| {
            let onset = s.onset.map(|c| c.speed_m_s).unwrap_or(start);
            let end = s.restabilization.map(|c| c.speed_m_s);
            let mut modes: Vec<String> = Vec::new();
            if s.onset.is_none() {
                let band = neutral_band(&stations[0].values);
                for (b, l) in stations[0].values.iter().enumerate() {
                    if l.re > band {
                        modes.push(tracking.tracks[tracking.ids[0][b]].label.clone());
                    }
                }
            }
            for c in conditions {
                let inside =
                    c.speed_m_s >= onset - tol2 && end.is_none_or(|e| c.speed_m_s <= e + tol2);
                if inside && !modes.contains(&c.mode) {
                    modes.push(c.mode.clone());
                }
            }
            InstabilityWindow {
                onset_m_s: onset,
                restabilization_m_s: end,
                modes,
            }
        })
        .collect()
}

/// Every tracked condition lies inside a values-only window and every window's onset has a
/// condition (to twice the tolerance): the first condition and the first window agree.
fn check_consistency(windows: &[InstabilityWindow], conditions: &[FlutterCondition]) -> Result<()> {
    let tol2 = 2.0 * SPEED_TOLERANCE_M_S;
    for c in conditions {
        let inside = windows.iter().any(|w| {
            c.speed_m_s >= w.onset_m_s - tol2
                && w.restabilization_m_s
                    .is_none_or(|e| c.speed_m_s <= e + tol2)
        });
        if !inside {
            return Err(ModelError::Eigen {
                speed_m_s: c.speed_m_s,
                reason: format!(
                    "mode {} crosses zero outside every instability window of the values-only \
                     search (inconsistent analysis)",
                    c.mode
                ),
            });
        }
    }
    Ok(())
}
