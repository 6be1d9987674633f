//! The continued bifurcation diagram (paper Fig. 5 with stability) as SVG: max |u(l/4)| (m)
//! and max |θ(l/4)| (deg) of every limit-cycle branch against the wind speed, stable parts
//! solid and unstable parts dashed, special points marked (Hopf ●, fold ▲, branch point ✕,
//! period doubling +, Neimark–Sacker ■), optionally over the points of a time-domain sweep
//! (● settled, ○ not settled). Built with plotters' SVG backend, in the colours and layout of
//! [`crate::figures`].

use crate::orbits::lco::LcoPoint;
use crate::orbits::SpecialKind;
use plotters::prelude::*;
use std::path::Path;

/// One point of a time-domain sweep (`aeroelastic sweep`), for the overlay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub speed_m_s: f64,
    pub u_amplitude_m: f64,
    pub theta_amplitude_deg: f64,
    pub settled: bool,
}

/// One configuration of the diagram: its name, its branches (points in continuation order)
/// and, optionally, sweep points.
#[derive(Debug, Clone)]
pub struct DiagramCase<'a> {
    pub name: &'a str,
    pub branches: Vec<&'a [LcoPoint]>,
    pub sweep: &'a [SweepPoint],
}

/// A panel: title, y label, and the quantity drawn from a branch point and a sweep point.
type Panel = (
    &'static str,
    &'static str,
    fn(&LcoPoint) -> f64,
    fn(&SweepPoint) -> f64,
);

const COLOURS: [RGBColor; 6] = [
    BLACK,
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

fn colour(case: usize) -> RGBColor {
    COLOURS[case % COLOURS.len()]
}

/// Splits a branch into runs of equal stability; consecutive runs share their end point so
/// that the drawn curve is continuous.
/// A Hopf row (the equilibrium, zero oscillation) joins the run of the cycles next to it.
fn runs(points: &[LcoPoint]) -> Vec<(bool, Vec<&LcoPoint>)> {
    let mut out: Vec<(bool, Vec<&LcoPoint>)> = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let stable = if p.special == Some(SpecialKind::Hopf) {
            points.get(k + 1).map(|q| q.stable).unwrap_or(p.stable)
        } else {
            p.stable
        };
        match out.last_mut() {
            Some((s, run)) if *s == stable => run.push(p),
            Some((_, run)) => {
                let last = *run.last().expect("non-empty run");
                out.push((stable, vec![last, p]));
            }
            None => out.push((stable, vec![p])),
        }
    }
    out
}

/// Writes the two-panel diagram over `range` (m/s) into `path`.
pub fn branch_diagram(path: &Path, range: (f64, f64), cases: &[DiagramCase]) -> Result<(), String> {
    let root = SVGBackend::new(path, (1120, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, 2));
    let panels: [Panel; 2] = [
        (
            "LCO amplitude max|u(l/4)| (continued)",
            "u [m]",
            |p| p.u_amplitude_m,
            |s| s.u_amplitude_m,
        ),
        (
            "LCO amplitude max|θ(l/4)| (continued)",
            "θ [deg]",
            |p| p.theta_amplitude_deg,
            |s| s.theta_amplitude_deg,
        ),
    ];
    for (area, (title, label, pick, pick_sweep)) in areas.iter().zip(panels) {
        draw_panel(area, range, title, label, pick, pick_sweep, cases)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    root.present()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x0, x1): (f64, f64),
    title: &str,
    y_label: &str,
    pick: fn(&LcoPoint) -> f64,
    pick_sweep: fn(&SweepPoint) -> f64,
    cases: &[DiagramCase],
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    let inside = |x: f64| x >= x0 - 1e-9 && x <= x1 + 1e-9;
    let mut y1 = 0.0f64;
    for c in cases {
        for b in &c.branches {
            for p in b.iter().filter(|p| inside(p.speed_m_s)) {
                y1 = y1.max(pick(p));
            }
        }
        for s in c.sweep.iter().filter(|s| inside(s.speed_m_s)) {
            y1 = y1.max(pick_sweep(s));
        }
    }
    let y1 = if y1 > 0.0 && y1.is_finite() {
        1.05 * y1
    } else {
        1.0
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc("U_w [m/s]")
        .y_desc(y_label)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let clip = |v: f64| v.clamp(0.0, y1);
    for (ci, c) in cases.iter().enumerate() {
        let col = colour(ci);
        let mut labelled = false;
        for b in &c.branches {
            for (stable, run) in runs(b) {
                let pts: Vec<(f64, f64)> = run
                    .iter()
                    .filter(|p| inside(p.speed_m_s))
                    .map(|p| (p.speed_m_s, clip(pick(p))))
                    .collect();
                if pts.len() < 2 {
                    continue;
                }
                let style = col.stroke_width(2);
                if stable {
                    let s = chart.draw_series(LineSeries::new(pts, style))?;
                    if !labelled {
                        s.label(format!("{} (stable)", c.name))
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                            });
                        labelled = true;
                    }
                } else {
                    chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))?;
                }
            }
            // Special points.
            for p in b.iter().filter(|p| inside(p.speed_m_s)) {
                let Some(kind) = p.special else { continue };
                let at = (p.speed_m_s, clip(pick(p)));
                marker(&mut chart, kind, at, col)?;
            }
        }
        // Sweep points.
        for s in c.sweep.iter().filter(|s| inside(s.speed_m_s)) {
            let at = (s.speed_m_s, clip(pick_sweep(s)));
            let style = if s.settled {
                col.mix(0.5).filled()
            } else {
                col.mix(0.6).stroke_width(1)
            };
            chart.draw_series(std::iter::once(Circle::new(at, 3, style)))?;
        }
    }
    // Legend entries for the line styles and markers.
    let grey = RGBColor(90, 90, 90);
    chart
        .draw_series(DashedLineSeries::new(
            std::iter::empty::<(f64, f64)>(),
            6,
            4,
            grey.stroke_width(2),
        ))?
        .label("unstable (dashed)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], grey.stroke_width(2)));
    let used: Vec<SpecialKind> = [
        SpecialKind::Hopf,
        SpecialKind::Fold,
        SpecialKind::BranchPoint,
        SpecialKind::PeriodDoubling,
        SpecialKind::NeimarkSacker,
    ]
    .into_iter()
    .filter(|k| {
        cases.iter().any(|c| {
            c.branches
                .iter()
                .any(|b| b.iter().any(|p| p.special == Some(*k)))
        })
    })
    .collect();
    for kind in used {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(kind.label())
            .legend(move |(x, y)| marker_element::<DB>(kind, (x + 8, y), grey));
    }
    if cases.iter().any(|c| !c.sweep.is_empty()) {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("sweep (● settled, ○ not)")
            .legend(move |(x, y)| Circle::new((x + 8, y), 3, grey.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    Ok(())
}

/// The marker of a special point, in pixel coordinates around `c`.
fn marker_element<DB: DrawingBackend>(
    kind: SpecialKind,
    c: (i32, i32),
    col: RGBColor,
) -> DynElement<'static, DB, (i32, i32)> {
    let filled = col.filled();
    let line = col.stroke_width(2);
    match kind {
        SpecialKind::Hopf => Circle::new(c, 5, filled).into_dyn(),
        SpecialKind::Fold => TriangleMarker::new(c, 6, filled).into_dyn(),
        SpecialKind::NeimarkSacker => {
            Rectangle::new([(c.0 - 5, c.1 - 5), (c.0 + 5, c.1 + 5)], filled).into_dyn()
        }
        SpecialKind::PeriodDoubling => PathElement::new(
            vec![
                (c.0 - 6, c.1),
                (c.0 + 6, c.1),
                (c.0, c.1),
                (c.0, c.1 - 6),
                (c.0, c.1 + 6),
            ],
            line,
        )
        .into_dyn(),
        SpecialKind::BranchPoint => Cross::new(c, 5, line).into_dyn(),
    }
}

fn marker<DB: DrawingBackend>(
    chart: &mut ChartContext<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    kind: SpecialKind,
    at: (f64, f64),
    col: RGBColor,
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    let filled = col.filled();
    let line = col.stroke_width(2);
    match kind {
        SpecialKind::Hopf => {
            chart.draw_series(std::iter::once(Circle::new(at, 5, filled)))?;
        }
        SpecialKind::Fold => {
            chart.draw_series(std::iter::once(TriangleMarker::new(at, 6, filled)))?;
        }
        SpecialKind::NeimarkSacker => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at) + Rectangle::new([(-5, -5), (5, 5)], filled),
            ))?;
        }
        SpecialKind::PeriodDoubling => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at)
                    + PathElement::new(vec![(-6, 0), (6, 0)], line)
                    + PathElement::new(vec![(0, -6), (0, 6)], line),
            ))?;
        }
        SpecialKind::BranchPoint => {
            chart.draw_series(std::iter::once(Cross::new(at, 5, line)))?;
        }
    }
    Ok(())
}
