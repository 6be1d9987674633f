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

/// The uncontrolled bridge black, then the Okabe–Ito series colours of every other figure
/// ([`super::series_color`]), so that a design has one colour throughout a report.
fn colour(case: usize) -> RGBColor {
    match case {
        0 => BLACK,
        k => {
            let (r, g, b) = super::series_color(k - 1);
            RGBColor(r, g, b)
        }
    }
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
    let root = SVGBackend::new(path, (1120, 540)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // The legend below the panels, where it cannot cover a branch.
    let (top, strip) = root.split_vertically(460);
    let areas = top.split_evenly((1, 2));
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
    draw_legend(&strip, cases).map_err(|e| format!("{}: {e}", path.display()))?;
    root.present()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

/// Draws a legend key at a pixel position of the strip.
type KeyDrawer<'a, DB> = dyn Fn(
        &DrawingArea<DB, plotters::coord::Shift>,
        (i32, i32),
    ) -> Result<(), Box<dyn std::error::Error + 'static>>
    + 'a;

/// The legend strip: one entry per configuration (its colour), the line styles, the special
/// points that occur and the sweep markers, laid out in rows.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    cases: &[DiagramCase],
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    let grey = RGBColor(90, 90, 90);
    let width = area.dim_in_pixel().0 as i32;
    let font = ("sans-serif", 14).into_font();
    let (mut x, mut y) = (70, 14);
    let mut entry = |draw_key: &KeyDrawer<'_, DB>,
                     text: &str|
     -> Result<(), Box<dyn std::error::Error + 'static>> {
        let w = 34 + 7 * text.chars().count() as i32 + 24;
        if x + w > width - 10 {
            x = 70;
            y += 22;
        }
        draw_key(area, (x, y))?;
        area.draw(&Text::new(
            text.to_string(),
            (x + 30, y - 7),
            font.clone().color(&BLACK),
        ))?;
        x += w;
        Ok(())
    };
    for (ci, c) in cases.iter().enumerate() {
        let col = colour(ci);
        entry(
            &|a, (x, y)| {
                a.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    col.stroke_width(3),
                ))?;
                Ok(())
            },
            c.name,
        )?;
    }
    entry(
        &|a, (x, y)| {
            a.draw(&PathElement::new(
                vec![(x, y), (x + 24, y)],
                grey.stroke_width(2),
            ))?;
            Ok(())
        },
        "stable",
    )?;
    entry(
        &|a, (x, y)| {
            for k in 0..3 {
                let x0 = x + 9 * k;
                a.draw(&PathElement::new(
                    vec![(x0, y), (x0 + 5, y)],
                    grey.stroke_width(2),
                ))?;
            }
            Ok(())
        },
        "unstable",
    )?;
    for kind in [
        SpecialKind::Hopf,
        SpecialKind::Fold,
        SpecialKind::BranchPoint,
        SpecialKind::PeriodDoubling,
        SpecialKind::NeimarkSacker,
    ] {
        let used = cases.iter().any(|c| {
            c.branches
                .iter()
                .any(|b| b.iter().any(|p| p.special == Some(kind)))
        });
        if used {
            entry(
                &|a, (x, y)| {
                    a.draw(&marker_element::<DB>(kind, (x + 12, y), grey))?;
                    Ok(())
                },
                kind.display_name(),
            )?;
        }
    }
    if cases.iter().any(|c| !c.sweep.is_empty()) {
        entry(
            &|a, (x, y)| {
                a.draw(&Circle::new((x + 6, y), 3, grey.mix(0.5).filled()))?;
                a.draw(&Circle::new((x + 18, y), 3, grey.mix(0.6).stroke_width(1)))?;
                Ok(())
            },
            "sweep: settled, not settled",
        )?;
    }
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
                    chart.draw_series(LineSeries::new(pts, style))?;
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
