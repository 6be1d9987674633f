//! Mode tracking over the speeds of the loci (MODEL.md §6, paper Fig. 4), with eigenvectors
//! only where the eigenvalues alone cannot decide.
//!
//! Every speed of the grid is a *station* with its eigenvalues (Im λ ≥ 0, ordered by Im λ);
//! a *classified* station also has its eigenvectors and the classification of every mode
//! ([`AeroelasticMode`]). A step between two classified stations is matched by the modal
//! assurance criterion (greedy, best MAC first, pairs below [`MAC_MIN`] left unmatched: a mode
//! without a partner starts a new track). Any other step is matched by the eigenvalues alone:
//! each track is extrapolated linearly from its last two points, and the eigenvalues are
//! paired greedily by their distance to these predictions. That match is trusted only if the
//! mode counts agree and every pair is unambiguous: its distance at most [`AMBIGUITY_RATIO`]
//! times the distance from either partner to any other candidate, candidates closer to each
//! other than [`TIE_RELATIVE`]·|λ| counting as one (the nearly degenerate modes of identical
//! devices, whose loci coincide). Otherwise both stations of the step are classified and the
//! step is matched by MAC.
//!
//! **Per-point classification** (the `field`, `symmetry` and `deck_share` of every
//! [`LocusPoint`], written to `loci.csv`). A point at a classified station takes its mode's.
//! A point at a station without eigenvectors takes them from the nearest classified points of
//! its own track before and after it (at most [`super::loci::CLASSIFY_EVERY_M_S`] apart): field
//! and symmetry when both agree, and the deck share interpolated linearly in wind speed when
//! the two differ by at most [`DECK_SHARE_SPREAD`]. Below [`NEGLIGIBLE_DECK_SHARE`] at both
//! ends the deck motion vanishes, its field and symmetry are meaningless, and the nearer end's
//! are taken. Where the ends disagree, the station in the middle of the gap is classified and
//! the two halves are judged again (bisection of the gap). `FlutterAnalysis::assemble_tracks`
//! returns the stations that need eigenvectors; the caller classifies them and assembles
//! again until none is left.
//!
//! On `ve-paper.json` (N = 8, 0–80 m/s by 0.5 m/s) 50 of the 161 speeds get eigenvectors;
//! against eigenvectors at every speed the deck-mode tracks, their labels, values and
//! classification are the same and the deck share differs by at most 0.007 (test
//! `sparse_eigenvectors_reproduce_the_reference_route`, bound 0.02). The absorber tracks
//! differ: with eigenvectors everywhere, MAC splits the nearly degenerate modes of identical devices (whose
//! shapes are arbitrary inside their near-invariant subspace) into many short tracks, while
//! their eigenvalues, followed here, give continuous ones.

use super::{AeroelasticMode, FlutterAnalysis};
use crate::complex::C64;
use crate::galerkin::Field;
use crate::modes::Symmetry;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeSet;

/// Two modes of consecutive classified stations are matched only above this MAC.
pub const MAC_MIN: f64 = 0.1;
/// A match by eigenvalues is trusted when each pair is at most this fraction of the distance
/// to any competing candidate.
pub const AMBIGUITY_RATIO: f64 = 0.5;
/// Candidates closer to each other than this fraction of |λ| are interchangeable.
pub const TIE_RELATIVE: f64 = 1e-4;
/// Largest difference of deck share between two classified points of a track across which
/// the deck share of the points between them is interpolated.
pub const DECK_SHARE_SPREAD: f64 = 0.05;
/// Below this deck share (at both classified neighbours) a mode's field and symmetry describe
/// a vanishing deck motion and are taken from the nearer neighbour without a check.
pub const NEGLIGIBLE_DECK_SHARE: f64 = 0.01;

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

/// The eigenvalues at one speed of the loci and, for a classified station, its modes (in the
/// same order).
#[derive(Debug, Clone)]
pub(super) struct Station {
    pub speed_m_s: f64,
    pub values: Vec<C64>,
    pub modes: Option<Vec<AeroelasticMode>>,
}

impl Station {
    pub fn classified(&self) -> bool {
        self.modes.is_some()
    }
}

/// Tracks over a list of stations.
pub(super) struct Tracking {
    pub tracks: Vec<Track>,
    /// Per station, the track of each eigenvalue.
    pub ids: Vec<Vec<usize>>,
    /// Per track, (station, eigenvalue index) of each point.
    pub members: Vec<Vec<(usize, usize)>>,
    /// Stations without eigenvectors where the tracking or the classification needs them.
    pub needs_vectors: BTreeSet<usize>,
}

/// Pairs (prev, cur) by greedy best-first choice over `candidates` (score, prev, cur), sorted.
fn greedy(candidates: &[(f64, usize, usize)], n_prev: usize, n_cur: usize) -> Vec<(usize, usize)> {
    let mut used_prev = vec![false; n_prev];
    let mut used_cur = vec![false; n_cur];
    let mut pairs = Vec::with_capacity(n_cur);
    for &(_, a, b) in candidates {
        if !used_prev[a] && !used_cur[b] {
            used_prev[a] = true;
            used_cur[b] = true;
            pairs.push((a, b));
        }
    }
    pairs
}

/// MAC candidates between two classified stations, best first (ties by index).
fn mac_candidates(prev: &[AeroelasticMode], cur: &[AeroelasticMode]) -> Vec<(f64, usize, usize)> {
    let mut pairs = Vec::with_capacity(prev.len() * cur.len());
    for (a, ma) in prev.iter().enumerate() {
        for (b, mb) in cur.iter().enumerate() {
            let m = ma.mac(mb);
            if m >= MAC_MIN {
                pairs.push((-m, a, b));
            }
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    pairs
}

/// Matched (previous, current) indices.
type Pairs = Vec<(usize, usize)>;

/// Candidates kept per eigenvalue (nearest first) when matching by eigenvalues.
const NEAREST: usize = 4;

/// The [`NEAREST`] smallest (squared distance, index) entries seen, sorted.
#[derive(Clone, Copy)]
struct Nearest {
    entries: [(f64, usize); NEAREST],
    len: usize,
}

impl Nearest {
    const EMPTY: Nearest = Nearest {
        entries: [(f64::INFINITY, usize::MAX); NEAREST],
        len: 0,
    };

    fn offer(&mut self, d: f64, i: usize) {
        if self.len == NEAREST && d >= self.entries[NEAREST - 1].0 {
            return;
        }
        let mut at = self.len.min(NEAREST - 1);
        while at > 0 && self.entries[at - 1].0 > d {
            self.entries[at] = self.entries[at - 1];
            at -= 1;
        }
        self.entries[at] = (d, i);
        self.len = (self.len + 1).min(NEAREST);
    }

    /// The largest kept distance, or ∞ while fewer than `k` are kept.
    fn reach(&self, k: usize) -> f64 {
        if self.len < k {
            f64::INFINITY
        } else {
            self.entries[k - 1].0
        }
    }

    fn iter(&self) -> impl Iterator<Item = &(f64, usize)> {
        self.entries[..self.len].iter()
    }
}

/// Eigenvalues ordered by imaginary part, with their tie groups, for nearest-neighbour scans.
struct ByIm<'p> {
    points: &'p [C64],
    order: Vec<usize>,
    im: Vec<f64>,
    /// Per point, its tie group: neighbours in this order closer than [`TIE_RELATIVE`]·|λ|
    /// share one (chained).
    group: Vec<usize>,
}

impl<'p> ByIm<'p> {
    fn new(points: &'p [C64]) -> Self {
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&x, &y| points[x].im.total_cmp(&points[y].im).then(x.cmp(&y)));
        let im: Vec<f64> = order.iter().map(|&j| points[j].im).collect();
        let mut group = vec![0; points.len()];
        for w in 1..order.len() {
            let (x, y) = (points[order[w - 1]], points[order[w]]);
            let g = group[order[w - 1]];
            group[order[w]] = if tie(x, y) { g } else { g + 1 };
        }
        ByIm {
            points,
            order,
            im,
            group,
        }
    }

    /// The `k` ≤ [`NEAREST`] points nearest to z among those `keep` accepts: a scan outwards
    /// from z's place in the order, stopped when the gap in imaginary part alone exceeds the
    /// k-th kept distance.
    fn nearest(&self, z: C64, k: usize, keep: impl Fn(usize) -> bool) -> Nearest {
        let mut best = Nearest::EMPTY;
        let start = self.im.partition_point(|&x| x < z.im);
        let (mut lo, mut hi) = (start, start);
        loop {
            let gap_lo = (lo > 0).then(|| (z.im - self.im[lo - 1]).powi(2));
            let gap_hi = (hi < self.im.len()).then(|| (self.im[hi] - z.im).powi(2));
            let take_lo = match (gap_lo, gap_hi) {
                (Some(l), Some(h)) => l <= h,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            let gap = if take_lo { gap_lo } else { gap_hi }.unwrap_or(f64::INFINITY);
            if gap > best.reach(k) {
                break;
            }
            let j = if take_lo {
                lo -= 1;
                self.order[lo]
            } else {
                hi += 1;
                self.order[hi - 1]
            };
            if keep(j) {
                best.offer((z - self.points[j]).norm_sqr(), j);
            }
        }
        best
    }
}

/// Whether two eigenvalues are interchangeable for tracking ([`TIE_RELATIVE`]).
fn tie(x: C64, y: C64) -> bool {
    (x - y).norm_sqr() <= (TIE_RELATIVE * TIE_RELATIVE) * x.norm_sqr().max(y.norm_sqr()).max(1.0)
}

/// Matches `cur` to the predicted positions `pred` of the previous station's eigenvalues
/// `prev` by distance (each prediction to its nearest candidate, greedily where several share
/// one); `Err` (with that match anyway) when it is not trusted.
fn match_values(prev: &[C64], pred: &[C64], cur: &[C64]) -> Result<Pairs, Pairs> {
    let (n, m) = (pred.len(), cur.len());
    // Squared distances throughout (the same order, no square roots).
    let dist = |a: usize, b: usize| (pred[a] - cur[b]).norm_sqr();
    let by_cur = ByIm::new(cur);
    let by_pred = ByIm::new(pred);
    let prev_groups = ByIm::new(prev).group;
    let rows: Vec<Nearest> = pred
        .iter()
        .map(|&p| by_cur.nearest(p, NEAREST, |_| true))
        .collect();
    let mut taken = vec![false; m];
    let mut pairs: Pairs = Vec::with_capacity(n);
    let distinct = rows.iter().all(|r| {
        let b = r.entries[0].1;
        r.len > 0 && !std::mem::replace(&mut taken[b], true)
    });
    if distinct {
        pairs.extend(rows.iter().enumerate().map(|(a, r)| (a, r.entries[0].1)));
    } else {
        let mut near: Vec<(f64, usize, usize)> = rows
            .iter()
            .enumerate()
            .flat_map(|(a, r)| r.iter().map(move |&(d, b)| (d, a, b)))
            .collect();
        near.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        pairs = greedy(&near, n, m);
        // Predictions whose nearest candidates were all taken (clusters): the nearest free one.
        let mut used_row = vec![false; n];
        let mut used_col = vec![false; m];
        for &(a, b) in &pairs {
            used_row[a] = true;
            used_col[b] = true;
        }
        for a in (0..n).filter(|&a| !used_row[a]) {
            let free = (0..m)
                .filter(|&b| !used_col[b])
                .min_by(|&x, &y| dist(a, x).total_cmp(&dist(a, y)));
            if let Some(b) = free {
                used_col[b] = true;
                pairs.push((a, b));
            }
        }
    }
    if n != m {
        return Err(pairs);
    }
    let ratio2 = AMBIGUITY_RATIO * AMBIGUITY_RATIO;
    for &(a, b) in &pairs {
        let g = by_cur.group[b];
        let alt_cur = match rows[a].iter().find(|e| by_cur.group[e.1] != g) {
            Some(e) => e.0,
            None => by_cur
                .nearest(pred[a], 1, |j| by_cur.group[j] != g)
                .reach(1),
        };
        let gp = prev_groups[a];
        let alt_prev = by_pred
            .nearest(cur[b], 1, |i| prev_groups[i] != gp)
            .reach(1);
        if dist(a, b) > ratio2 * alt_cur.min(alt_prev) {
            return Err(pairs);
        }
    }
    Ok(pairs)
}

impl FlutterAnalysis<'_> {
    /// Tracks the modes of `stations` (see the module documentation).
    pub(super) fn assemble_tracks(&self, stations: &[Station]) -> Tracking {
        let mac: Vec<Option<Vec<(f64, usize, usize)>>> = (1..stations.len())
            .into_par_iter()
            .map(|si| match (&stations[si - 1].modes, &stations[si].modes) {
                (Some(p), Some(c)) => Some(mac_candidates(p, c)),
                _ => None,
            })
            .collect();
        let mut needs = BTreeSet::new();
        let mut labels: Vec<String> = Vec::new();
        let mut members: Vec<Vec<(usize, usize)>> = Vec::new();
        let mut ids: Vec<Vec<usize>> = Vec::with_capacity(stations.len());
        for (si, st) in stations.iter().enumerate() {
            let mut id = vec![usize::MAX; st.values.len()];
            if si > 0 {
                let prev = &stations[si - 1];
                let pairs = match &mac[si - 1] {
                    Some(c) => greedy(c, prev.values.len(), st.values.len()),
                    None => {
                        let pred: Vec<C64> = (0..prev.values.len())
                            .map(|a| self.predict(stations, &members[ids[si - 1][a]], si))
                            .collect();
                        match_values(&prev.values, &pred, &st.values).unwrap_or_else(|pairs| {
                            needs.insert(si - 1);
                            needs.insert(si);
                            pairs
                        })
                    }
                };
                for (a, b) in pairs {
                    id[b] = ids[si - 1][a];
                }
            }
            for (b, slot) in id.iter_mut().enumerate() {
                if *slot != usize::MAX {
                    continue;
                }
                let label = match &st.modes {
                    Some(modes) => label(modes, b, &labels, st.speed_m_s, si > 0),
                    None => {
                        needs.insert(si);
                        format!("unclassified@{:.1}m/s", st.speed_m_s)
                    }
                };
                *slot = labels.len();
                labels.push(label);
                members.push(Vec::new());
            }
            for (b, &t) in id.iter().enumerate() {
                members[t].push((si, b));
            }
            ids.push(id);
        }
        let tracks = labels
            .into_iter()
            .zip(&members)
            .map(|(label, m)| Track {
                label,
                points: self.track_points(stations, m, &mut needs),
            })
            .collect();
        needs.retain(|&si| !stations[si].classified());
        Tracking {
            tracks,
            ids,
            members,
            needs_vectors: needs,
        }
    }

    /// The eigenvalue a track is expected to have at station `si` (linear extrapolation of
    /// its last two points, or its last point).
    fn predict(&self, stations: &[Station], members: &[(usize, usize)], si: usize) -> C64 {
        let at = |&(s, b): &(usize, usize)| (stations[s].speed_m_s, stations[s].values[b]);
        let n = members.len();
        let (u1, l1) = at(&members[n - 1]);
        if n < 2 {
            return l1;
        }
        let (u0, l0) = at(&members[n - 2]);
        l1 + (l1 - l0) * ((stations[si].speed_m_s - u1) / (u1 - u0))
    }

    /// The points of one track, classified as the module documentation explains; stations
    /// whose classification cannot be interpolated go into `needs`.
    fn track_points(
        &self,
        stations: &[Station],
        members: &[(usize, usize)],
        needs: &mut BTreeSet<usize>,
    ) -> Vec<LocusPoint> {
        let s = &self.bridge.scales;
        let exact = |&(si, b): &(usize, usize)| stations[si].modes.as_ref().map(|m| &m[b]);
        let mut points = Vec::with_capacity(members.len());
        let mut before: Option<usize> = None;
        for (j, m) in members.iter().enumerate() {
            let (si, b) = *m;
            let l = stations[si].values[b];
            let u = stations[si].speed_m_s;
            let class = match exact(m) {
                Some(mode) => {
                    before = Some(j);
                    Some((mode.field, mode.symmetry, mode.deck_share))
                }
                None => {
                    let after = members[j + 1..].iter().position(|x| exact(x).is_some());
                    match (before, after) {
                        (Some(i0), Some(k)) => {
                            let (p, q) = (&members[i0], &members[j + 1 + k]);
                            let (mp, mq) = (exact(p).unwrap(), exact(q).unwrap());
                            let (up, uq) = (stations[p.0].speed_m_s, stations[q.0].speed_m_s);
                            let negligible =
                                mp.deck_share.max(mq.deck_share) <= NEGLIGIBLE_DECK_SHARE;
                            let agree = negligible
                                || (mp.field == mq.field
                                    && mp.symmetry == mq.symmetry
                                    && (mp.deck_share - mq.deck_share).abs() <= DECK_SHARE_SPREAD);
                            let near = if u - up <= uq - u { mp } else { mq };
                            agree.then(|| {
                                let w = (u - up) / (uq - up);
                                (
                                    near.field,
                                    near.symmetry,
                                    mp.deck_share + w * (mq.deck_share - mp.deck_share),
                                )
                            })
                        }
                        _ => None,
                    }
                }
            };
            let (field, symmetry, deck_share) = class.unwrap_or_else(|| {
                // Classify the middle of the gap between the classified neighbours.
                let after = members[j + 1..].iter().find(|x| exact(x).is_some());
                let gap_mid = match (before, after) {
                    (Some(i0), Some(q)) => (members[i0].0 + q.0) / 2,
                    _ => si,
                };
                needs.insert(gap_mid);
                (Field::Vertical, Symmetry::Symmetric, f64::NAN)
            });
            points.push(LocusPoint {
                speed_m_s: u,
                frequency_hz: s.hz(l.im),
                damping_ratio: damping_ratio(l),
                real_part_rad_s: s.rate_rad_s(l.re),
                field,
                symmetry,
                deck_share,
            });
        }
        points
    }
}

/// −σ/|λ| (0 for λ = 0).
pub(super) fn damping_ratio(l: C64) -> f64 {
    if l.norm() > 0.0 {
        -l.re / l.norm()
    } else {
        0.0
    }
}

/// Label of mode `b` of a classified station: its family (`vertical-skew`, `torsional-symmetric`,
/// `absorber`, `non-oscillatory`) and its order within the family at that station; a mode
/// that appears after the first speed, or whose label is taken, gets `@speed` appended.
fn label(
    modes: &[AeroelasticMode],
    b: usize,
    taken: &[String],
    speed_m_s: f64,
    late: bool,
) -> String {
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
    let fam = family(&modes[b]);
    let order = modes[..b].iter().filter(|x| family(x) == fam).count() + 1;
    let mut label = format!("{fam}-{order}");
    if late || taken.contains(&label) {
        label = format!("{label}@{speed_m_s:.1}m/s");
    }
    label
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> C64 {
        C64::new(re, im)
    }

    /// Well separated eigenvalues that moved a little are matched; two that swap places
    /// within a step, or a count that changes, are not trusted.
    #[test]
    fn value_matching_trusts_only_clear_cases() {
        let prev = [c(-1.0, 10.0), c(-2.0, 20.0)];
        let cur = [c(-1.1, 10.3), c(-1.9, 19.8)];
        let mut pairs = match_values(&prev, &prev, &cur).unwrap();
        pairs.sort();
        assert_eq!(pairs, vec![(0, 0), (1, 1)]);
        // Two eigenvalues 1 apart, each moved by 0.6 towards the other: ambiguous.
        let prev = [c(-1.0, 10.0), c(-1.0, 11.0)];
        let cur = [c(-1.0, 10.6), c(-1.0, 10.4)];
        assert!(match_values(&prev, &prev, &cur).is_err());
        assert!(match_values(&prev, &prev, &cur[..1]).is_err());
        // Nearly degenerate candidates (1e-6 apart) count as one.
        let prev = [c(-1.0, 10.0), c(-1.0, 10.0 + 1e-6)];
        let cur = [c(-1.0, 10.0 + 1e-7), c(-1.0, 10.0 + 2e-6)];
        assert!(match_values(&prev, &prev, &cur).is_ok());
    }
}
