//! `chart.svg` of a design chart: u(l/4) at the last report speed against the mass budget on a
//! logarithmic axis (left), and the linear flutter speed against the mass budget (right); one
//! line per law × stroke limit, the uncontrolled bridge as a horizontal reference. Colours from
//! the colour-blind-safe Okabe–Ito palette (VE blue, H vermillion), a line pattern per stroke
//! limit and a marker per law, the legend in its own strip below the panels.

use crate::cell_evaluation::DesignEvaluation;
use crate::chart_cells::{stroke_label, CellOutcome, ChartConfig, Law};
use plotters::prelude::*;
use std::path::Path;

const VE: RGBColor = RGBColor(0, 114, 178);
const H: RGBColor = RGBColor(213, 94, 0);
const GREY: RGBColor = RGBColor(90, 90, 90);

/// One drawn line.
struct Line {
    label: String,
    law: Option<Law>,
    /// 0 = solid, 1 = dashed, 2 = dotted, ...
    pattern: usize,
    points: Vec<(f64, f64)>,
    /// Per point: within the stroke limit (drawn with a filled marker; hollow when over it).
    feasible: Vec<bool>,
}

fn color(law: Option<Law>) -> RGBColor {
    match law {
        Some(Law::Viscoelastic) => VE,
        Some(Law::Hysteretic) => H,
        None => GREY,
    }
}

fn u_at(e: &DesignEvaluation, speed: f64) -> Option<f64> {
    e.responses
        .iter()
        .find(|r| r.speed_m_s == speed)
        .and_then(|r| r.u_amplitude_m)
}

/// Writes the chart figure.
pub fn chart_svg(
    path: &Path,
    config: &ChartConfig,
    modes: &str,
    cells: &[CellOutcome],
    uncontrolled: &DesignEvaluation,
) -> Result<(), String> {
    let c = config;
    let speed = c.evaluation.speeds_m_s.last().copied().unwrap_or(65.0);
    let masses: Vec<f64> = c.mass_budgets.iter().map(|m| 100.0 * m).collect();
    let mut amplitude_lines = Vec::new();
    let mut flutter_lines = Vec::new();
    for law in [Law::Viscoelastic, Law::Hysteretic] {
        for (k, &lim) in c.stroke_limits_m.iter().enumerate() {
            let of = |m: f64| {
                cells.iter().find(|x| {
                    x.cell.law == law
                        && x.cell.mass_budget_fraction == m
                        && x.cell.stroke_limit_m == lim
                })
            };
            let label = format!("{}, stroke limit {}", law.label(), stroke_label(lim));
            let ok = crate::chart_report::feasible;
            let (points, feasible) = c
                .mass_budgets
                .iter()
                .filter_map(|&m| {
                    of(m).and_then(|x| u_at(&x.evaluation, speed).map(|u| ((100.0 * m, u), ok(x))))
                })
                .unzip();
            amplitude_lines.push(Line {
                label: label.clone(),
                law: Some(law),
                pattern: k,
                points,
                feasible,
            });
            let (points, feasible) = c
                .mass_budgets
                .iter()
                .filter_map(|&m| {
                    of(m).map(|x| {
                        let f = x.evaluation.flutter_speed_m_s.unwrap_or(100.0);
                        ((100.0 * m, f), ok(x))
                    })
                })
                .unzip();
            flutter_lines.push(Line {
                label,
                law: Some(law),
                pattern: k,
                points,
                feasible,
            });
        }
    }
    let (m0, m1) = (
        masses.iter().copied().fold(f64::INFINITY, f64::min),
        masses.iter().copied().fold(0.0, f64::max),
    );
    if let Some(u) = u_at(uncontrolled, speed) {
        amplitude_lines.push(Line {
            label: "uncontrolled".into(),
            law: None,
            pattern: 0,
            points: vec![(m0, u), (m1, u)],
            feasible: vec![true, true],
        });
    }
    if let Some(f) = uncontrolled.flutter_speed_m_s {
        flutter_lines.push(Line {
            label: "uncontrolled".into(),
            law: None,
            pattern: 0,
            points: vec![(m0, f), (m1, f)],
            feasible: vec![true, true],
        });
    }
    // Coincident cells (every law and limit at the same value) stay visible: each line is
    // moved sideways by a fixed fraction of the mass range (a dodge), the uncontrolled
    // reference not.
    let lines = (2 * c.stroke_limits_m.len()) as f64;
    let step = 0.012 * (m1 - m0).max(1e-3);
    for group in [&mut amplitude_lines, &mut flutter_lines] {
        for (i, l) in group.iter_mut().enumerate() {
            if l.law.is_some() {
                let dx = (i as f64 - (lines - 1.0) / 2.0) * step;
                l.points.iter_mut().for_each(|p| p.0 += dx);
            }
        }
    }
    let title = format!(
        "Design chart {}: VE vs H per total device mass (N = {}, optimized on D over 900 s, \
         evaluated over {} s)",
        c.name, modes, c.evaluation.duration_s
    );
    draw(
        path,
        &title,
        speed,
        (m0, m1),
        &amplitude_lines,
        &flutter_lines,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

fn draw(
    path: &Path,
    title: &str,
    speed: f64,
    (m0, m1): (f64, f64),
    amplitude: &[Line],
    flutter: &[Line],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1200, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (heading, body) = root.split_vertically(40);
    heading.draw(&Text::new(title.to_string(), (20, 12), ("sans-serif", 19)))?;
    let (plots, legend) = body.split_vertically(440);
    let panels = plots.split_evenly((1, 2));
    let pad = 0.05 * (m1 - m0).max(1e-3);
    let x = (m0 - pad)..(m1 + pad);
    // Left: amplitude, log scale.
    let ys: Vec<f64> = amplitude
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .filter(|y| *y > 0.0)
        .collect();
    let (y0, y1) = (
        ys.iter().copied().fold(f64::INFINITY, f64::min).min(1.0) / 1.5,
        ys.iter().copied().fold(0.0, f64::max).max(1e-3) * 1.5,
    );
    let mut left = ChartBuilder::on(&panels[0])
        .caption(
            format!("LCO amplitude u(l/4) at {speed:.0} m/s"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            x.clone(),
            (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
        )?;
    left.configure_mesh()
        .x_desc("total device mass [% of m_d·l]")
        .y_desc("u [m] (log scale)")
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&|v| format!("{v}"))
        .draw()?;
    for l in amplitude {
        draw_line(&mut left, l)?;
    }
    // Right: flutter speed.
    let fs: Vec<f64> = flutter
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .collect();
    let (f0, f1) = (
        fs.iter().copied().fold(f64::INFINITY, f64::min) - 2.0,
        fs.iter().copied().fold(0.0, f64::max) + 2.0,
    );
    let mut right = ChartBuilder::on(&panels[1])
        .caption("Linear flutter speed", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x, f0..f1)?;
    right
        .configure_mesh()
        .x_desc("total device mass [% of m_d·l]")
        .y_desc("flutter speed [m/s]")
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()?;
    for l in flutter {
        draw_line(&mut right, l)?;
    }
    // Legend strip: one entry per line, in columns.
    let entries: Vec<&Line> = amplitude.iter().collect();
    let cols = 4usize;
    for (i, l) in entries.iter().enumerate() {
        let (cx, cy) = (40 + (i % cols) as i32 * 285, 25 + (i / cols) as i32 * 28);
        let style = ShapeStyle::from(color(l.law)).stroke_width(2);
        let segment = [(cx, cy), (cx + 40, cy)];
        match l.pattern {
            0 => legend.draw(&PathElement::new(segment.to_vec(), style))?,
            p => {
                let (dash, gap) = if p == 1 { (8, 5) } else { (2, 4) };
                let mut x0 = cx;
                while x0 < cx + 40 {
                    legend.draw(&PathElement::new(
                        vec![(x0, cy), ((x0 + dash).min(cx + 40), cy)],
                        style,
                    ))?;
                    x0 += dash + gap;
                }
            }
        }
        draw_marker(&legend, (cx + 20, cy), l.law)?;
        legend.draw(&Text::new(
            l.label.clone(),
            (cx + 50, cy - 8),
            ("sans-serif", 15),
        ))?;
    }
    let rows = entries.len().div_ceil(cols) as i32;
    for (k, note) in [
        "filled marker: optimum within its stroke limit; hollow: the best design found is over \
         the limit (not a valid design).",
        "Only the markers are computed cells (the lines join them); the lines are moved sideways \
         so that equal values stay visible.",
    ]
    .iter()
    .enumerate()
    {
        legend.draw(&Text::new(
            note.to_string(),
            (40, 25 + rows * 28 - 8 + 20 * k as i32),
            ("sans-serif", 15),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// Tick values 1, 2, 5 × 10^k inside [y0, y1] (a log axis labelled between its decades).
fn log_ticks(y0: f64, y1: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut decade = 10f64.powi(y0.log10().floor() as i32);
    while decade <= y1 {
        for m in [1.0, 2.0, 5.0] {
            let v = m * decade;
            if (y0..=y1).contains(&v) {
                out.push(v);
            }
        }
        decade *= 10.0;
    }
    out
}

type Chart2d<'a, Y> =
    ChartContext<'a, SVGBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>;

fn draw_line<Y>(chart: &mut Chart2d<'_, Y>, l: &Line) -> Result<(), Box<dyn std::error::Error>>
where
    Y: Ranged<ValueType = f64>,
{
    let style = ShapeStyle::from(color(l.law)).stroke_width(2);
    match l.pattern {
        0 => {
            chart.draw_series(LineSeries::new(l.points.clone(), style))?;
        }
        1 => {
            chart.draw_series(DashedLineSeries::new(l.points.clone(), 8, 5, style))?;
        }
        _ => {
            chart.draw_series(DashedLineSeries::new(l.points.clone(), 2, 4, style))?;
        }
    }
    // Filled markers within the stroke limit, hollow (white inside) over it.
    let fill = |base: RGBColor, ok: bool| {
        if ok {
            ShapeStyle::from(base).filled()
        } else {
            ShapeStyle::from(base).stroke_width(2)
        }
    };
    let marked = l.points.iter().zip(&l.feasible);
    match l.law {
        Some(Law::Hysteretic) => {
            chart.draw_series(marked.flat_map(|(&p, &ok)| {
                [
                    TriangleMarker::new(p, 6, ShapeStyle::from(WHITE).filled()),
                    TriangleMarker::new(p, 6, fill(H, ok)),
                ]
            }))?;
        }
        Some(Law::Viscoelastic) => {
            chart.draw_series(marked.flat_map(|(&p, &ok)| {
                [
                    Circle::new(p, 5, ShapeStyle::from(WHITE).filled()),
                    Circle::new(p, 5, fill(VE, ok)),
                ]
            }))?;
        }
        None => {}
    }
    Ok(())
}

fn draw_marker(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    p: (i32, i32),
    law: Option<Law>,
) -> Result<(), Box<dyn std::error::Error>> {
    match law {
        Some(Law::Hysteretic) => {
            area.draw(&TriangleMarker::new(p, 6, ShapeStyle::from(H).filled()))?
        }
        Some(Law::Viscoelastic) => area.draw(&Circle::new(p, 4, ShapeStyle::from(VE).filled()))?,
        None => {}
    }
    Ok(())
}
