//! Zero crossings of one tracked mode's real part (MODEL.md §6): located between two speeds of
//! the loci by following the mode's eigenvalue (values only, eigenvectors where the
//! continuation is ambiguous), then classified once with its eigenvector.

use super::shape::ModeShape;
use super::tracking::{AMBIGUITY_RATIO, TIE_RELATIVE};
use super::{AeroelasticMode, FlutterAnalysis, SPEED_TOLERANCE_M_S};
use crate::complex::C64;
use crate::error::{ModelError, Result};
use crate::galerkin::Field;
use crate::modes::Symmetry;
use rayon::prelude::*;
use serde::Serialize;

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

/// A speed with the followed mode's eigenvalue there.
pub(super) type Point = (f64, C64);

/// A bracket of a tracked mode's zero crossing no wider than [`SPEED_TOLERANCE_M_S`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Bracket {
    pub lo: Point,
    pub hi: Point,
}

impl Bracket {
    /// Linear interpolation of the real part's zero.
    pub fn speed_m_s(&self) -> f64 {
        let (s0, s1) = (self.lo.1.re, self.hi.1.re);
        let frac = if s1 != s0 { -s0 / (s1 - s0) } else { 0.5 };
        self.lo.0 + (self.hi.0 - self.lo.0) * frac.clamp(0.0, 1.0)
    }
}

impl FlutterAnalysis<'_> {
    /// Follows the mode with eigenvalue `lo.1` at `lo.0` and `hi.1` at `hi.0` (real parts on
    /// either side of the neutral band `band`, [`super::search::NOISE_RELATIVE`]) and narrows
    /// the bracket of its zero crossing to the tolerance: regula falsi with a pair of probes
    /// ±0.45 tol around each estimate (bisection if an estimate fails to halve the bracket). At a probe the mode is the eigenvalue nearest to the
    /// linear interpolation of the bracket's ends; when another eigenvalue is nearly as near
    /// (see [`super::tracking`]) the mode is chosen by MAC against its eigenvector at `lo`.
    pub(super) fn locate_crossing(
        &self,
        mut lo: Point,
        mut hi: Point,
        band: f64,
    ) -> Result<Bracket> {
        let tol = SPEED_TOLERANCE_M_S;
        let lo_stable = lo.1.re <= band;
        let same_side_as_lo = |l: C64| (l.re <= band) == lo_stable;
        let mut reference: Option<AeroelasticMode> = None;
        let mut last_width = f64::INFINITY;
        while hi.0 - lo.0 > tol {
            let h = hi.0 - lo.0;
            let halved = h <= 0.5 * last_width;
            last_width = h;
            let half_gap = 0.45 * tol;
            let probes = if h <= 2.0 * tol + 1e-12 || !halved {
                vec![0.5 * (lo.0 + hi.0)]
            } else {
                let (s0, s1) = (lo.1.re, hi.1.re);
                let frac = if s1 != s0 { -s0 / (s1 - s0) } else { 0.5 };
                let est = (lo.0 + h * frac.clamp(0.0, 1.0))
                    .clamp(lo.0 + 1.1 * half_gap, hi.0 - 1.1 * half_gap);
                vec![est - half_gap, est + half_gap]
            };
            let predicted = |u: f64| lo.1 + (hi.1 - lo.1) * ((u - lo.0) / h);
            let found: Vec<Option<C64>> = probes
                .par_iter()
                .map(|&u| self.nearest_unambiguous(u, predicted(u)))
                .collect::<Result<_>>()?;
            let mut followed = Vec::with_capacity(probes.len());
            for (&u, f) in probes.iter().zip(found) {
                let l = match f {
                    Some(l) => l,
                    None => {
                        if reference.is_none() {
                            reference = Some(self.mode_near(lo.0, lo.1)?);
                        }
                        let r = reference.as_ref().expect("set above");
                        self.continue_mode(u, predicted(u), r)?.eigenvalue
                    }
                };
                followed.push((u, l));
            }
            // The first probe on the far side closes the bracket from above; the last one on
            // the near side before it raises its lower end.
            for &(u, l) in &followed {
                if same_side_as_lo(l) {
                    lo = (u, l);
                } else {
                    hi = (u, l);
                    break;
                }
            }
        }
        Ok(Bracket { lo, hi })
    }

    /// The eigenvalue at `speed_m_s` nearest to `predicted`, or `None` if another one (not
    /// interchangeable with it) is less than 1/[`AMBIGUITY_RATIO`] times farther.
    fn nearest_unambiguous(&self, speed_m_s: f64, predicted: C64) -> Result<Option<C64>> {
        let values = self.eigenvalues(speed_m_s)?;
        let mut by_distance: Vec<(f64, C64)> = values
            .into_iter()
            .filter(|l| l.im >= 0.0)
            .map(|l| ((l - predicted).norm(), l))
            .collect();
        by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some(&(d, best)) = by_distance.first() else {
            return Err(ModelError::Eigen {
                speed_m_s,
                reason: "no eigenvalues".into(),
            });
        };
        let tie = TIE_RELATIVE * best.norm().max(1.0);
        let rival = by_distance[1..]
            .iter()
            .find(|(_, l)| (l - best).norm() > tie)
            .map(|x| x.0)
            .unwrap_or(f64::INFINITY);
        Ok((d <= AMBIGUITY_RATIO * rival).then_some(best))
    }

    /// The classified mode at `speed_m_s` whose eigenvalue is nearest to `lambda` (one
    /// Schur form, one eigenvector).
    pub(super) fn mode_near(&self, speed_m_s: f64, lambda: C64) -> Result<AeroelasticMode> {
        let f = self.factors(speed_m_s)?;
        let nx = self.system.coordinates();
        let (l, block) = f
            .eigenvalues()
            .into_iter()
            .filter(|(l, _)| l.im >= 0.0)
            .min_by(|x, y| (x.0 - lambda).norm().total_cmp(&(y.0 - lambda).norm()))
            .ok_or_else(|| ModelError::Eigen {
                speed_m_s,
                reason: "no eigenvalues".into(),
            })?;
        Ok(self.classify(l, f.eigenvector(l, block, nx)))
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

    /// The flutter condition of mode `label` at a located onset: classified with the
    /// eigenvector at the bracket end nearest to the crossing.
    pub(super) fn condition(&self, bracket: &Bracket, label: &str) -> Result<FlutterCondition> {
        let speed = bracket.speed_m_s();
        let (lo, hi) = (bracket.lo, bracket.hi);
        let end = if speed - lo.0 <= hi.0 - speed { lo } else { hi };
        let mode = self.mode_near(end.0, end.1)?;
        let s = &self.bridge.scales;
        let (s_lo, s_hi) = (s.rate_rad_s(lo.1.re), s.rate_rad_s(hi.1.re));
        Ok(FlutterCondition {
            speed_m_s: speed,
            frequency_hz: mode.frequency_hz,
            symmetry: mode.symmetry,
            dominant_field: mode.field,
            deck_share: mode.deck_share,
            wavenumber: mode.wavenumber,
            mode: label.to_string(),
            growth_rate_slope: if hi.0 > lo.0 {
                (s_hi - s_lo) / (hi.0 - lo.0)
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
}
