//! The paper's figures as SVG (built on [`crate::figures`]): Fig. 4 (frequency and damping loci
//! of the torsional branches), Fig. 5 (bifurcation diagrams) and Fig. 6 (time histories at l/4).
//! Shared by `bridge` and the optimizer's report.

use crate::figures::{min_max_envelope, write_svg, Legend, Panel, Series, Style};
use crate::flutter::FlutterReport;
use crate::modes::Symmetry;
use crate::simulate::History;
use std::path::Path;

fn style(case: usize, variant: usize) -> Style {
    match (case, variant) {
        (0, 0) => Style::Black,
        (0, _) => Style::Palette(0),
        (1, 0) => Style::Grey,
        (c, v) => Style::Palette(2 * c + v - 1),
    }
}

/// Fig. 4: frequency and damping (−Re λ, rad/s) of the lowest skew and symmetric torsional
/// branches against U_w, one pair of curves per configuration (the first is uncontrolled).
pub fn fig4_loci(path: &Path, cases: &[(&str, &FlutterReport)]) -> Result<(), String> {
    let (mut freq, mut damp) = (Vec::new(), Vec::new());
    for (ci, (name, report)) in cases.iter().enumerate() {
        for (si, sym) in [Symmetry::Skew, Symmetry::Symmetric]
            .into_iter()
            .enumerate()
        {
            let Some(t) = report.torsional_branch(sym) else {
                continue;
            };
            let label = format!("{name} θ {}", sym.name());
            let series = |f: &dyn Fn(&crate::flutter::LocusPoint) -> f64| Series {
                name: label.clone(),
                points: t.points.iter().map(|p| (p.speed_m_s, f(p))).collect(),
                style: style(ci, si),
                markers: false,
            };
            freq.push(series(&|p| p.frequency_hz));
            damp.push(series(&|p| -p.real_part_rad_s));
        }
    }
    let panels = [
        Panel {
            title: "Frequency of the torsional branches".into(),
            x_label: "U_w [m/s]".into(),
            y_label: "f [Hz]".into(),
            series: freq,
            zero_line: false,
            legend: Legend::LowerLeft,
        },
        Panel {
            title: "Damping (−Re λ)".into(),
            x_label: "U_w [m/s]".into(),
            y_label: "−σ [rad/s]".into(),
            series: damp,
            zero_line: true,
            legend: Legend::LowerLeft,
        },
    ];
    write_svg(path, &panels, false)
}

/// One bifurcation curve: a name and, per wind speed, (max|u| m, max|θ| deg) or None.
pub type BifurcationCurve<'a> = (&'a str, Vec<Option<(f64, f64)>>);

/// Fig. 5: LCO amplitude max|u(l/4)| (m) and max|θ(l/4)| (deg) against U_w; `cases` give, per
/// configuration, one optional (u, θ) per speed (None: diverged or not computed).
pub fn fig5_bifurcation(
    path: &Path,
    speeds: &[f64],
    cases: &[BifurcationCurve],
) -> Result<(), String> {
    let series = |pick: &dyn Fn((f64, f64)) -> f64| -> Vec<Series> {
        cases
            .iter()
            .enumerate()
            .map(|(ci, (name, pts))| Series {
                name: name.to_string(),
                points: speeds
                    .iter()
                    .zip(pts)
                    .filter_map(|(&u, p)| p.map(|p| (u, pick(p))))
                    .collect(),
                style: style(ci, 0),
                markers: true,
            })
            .collect()
    };
    let panels = [
        Panel {
            title: "LCO amplitude max|u(l/4)|".into(),
            x_label: "U_w [m/s]".into(),
            y_label: "u [m]".into(),
            series: series(&|p| p.0),
            zero_line: true,
            legend: Legend::UpperLeft,
        },
        Panel {
            title: "LCO amplitude max|θ(l/4)|".into(),
            x_label: "U_w [m/s]".into(),
            y_label: "θ [deg]".into(),
            series: series(&|p| p.1),
            zero_line: true,
            legend: Legend::UpperLeft,
        },
    ];
    write_svg(path, &panels, false)
}

/// Time buckets of a drawn history (about one per pixel of the 1000-pixel-wide figure).
pub const HISTORY_BUCKETS: usize = 800;

/// Fig. 6: u(l/4) and θ(l/4) against time at one wind speed, one curve per configuration.
/// Long histories are drawn as their min/max envelope over [`HISTORY_BUCKETS`] time buckets
/// (peaks kept, files small).
pub fn fig6_histories(
    path: &Path,
    speed_m_s: f64,
    cases: &[(&str, &History)],
) -> Result<(), String> {
    let series = |f: &dyn Fn(&History, usize) -> f64| -> Vec<Series> {
        cases
            .iter()
            .enumerate()
            .map(|(ci, (name, h))| {
                let y: Vec<f64> = (0..h.t_s.len()).map(|k| f(h, k)).collect();
                Series {
                    name: name.to_string(),
                    points: min_max_envelope(&h.t_s, &y, HISTORY_BUCKETS),
                    style: style(ci, 0),
                    markers: false,
                }
            })
            .collect()
    };
    let panels = [
        Panel {
            title: format!("u(l/4) at U_w = {speed_m_s} m/s"),
            x_label: "t [s]".into(),
            y_label: "u [m]".into(),
            series: series(&|h, k| h.u_m[k]),
            zero_line: true,
            legend: Legend::LowerRight,
        },
        Panel {
            title: format!("θ(l/4) at U_w = {speed_m_s} m/s"),
            x_label: "t [s]".into(),
            y_label: "θ [deg]".into(),
            series: series(&|h, k| h.theta_deg[k]),
            zero_line: true,
            legend: Legend::LowerRight,
        },
    ];
    write_svg(path, &panels, true)
}
