//! SVG line charts (plotters, SVG backend) for the paper's figures: Fig. 4 (frequency and
//! damping loci), Fig. 5 (bifurcation diagrams) and Fig. 6 (time histories). One generic
//! multi-panel chart; the callers choose the series.

use plotters::prelude::*;
use std::path::Path;

/// Colour and stroke of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Solid black (uncontrolled bridge, as in the paper).
    Black,
    /// Dashed-looking mid grey (first controlled design).
    Grey,
    /// Blue, red, green, ... by index (further series).
    Palette(usize),
}

impl Style {
    fn color(self) -> RGBColor {
        match self {
            Style::Black => BLACK,
            Style::Grey => RGBColor(140, 140, 140),
            Style::Palette(i) => {
                const P: [RGBColor; 6] = [
                    RGBColor(31, 119, 180),
                    RGBColor(214, 39, 40),
                    RGBColor(44, 160, 44),
                    RGBColor(148, 103, 189),
                    RGBColor(255, 127, 14),
                    RGBColor(23, 190, 207),
                ];
                P[i % P.len()]
            }
        }
    }
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Draw markers at the points as well as the line.
    pub markers: bool,
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    UpperLeft,
    #[default]
    LowerLeft,
    UpperRight,
    LowerRight,
}

/// One panel (axes).
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Draw a horizontal line at y = 0 (stability boundary of the damping panel).
    pub zero_line: bool,
    /// Legend position.
    pub legend: Legend,
}

/// Thins a sampled curve for drawing: splits it into `buckets` runs of consecutive samples
/// and keeps, in time order, the smallest and the largest value of each, so that peaks (LCO
/// amplitudes) survive. Curves of at most `2·buckets` samples are returned whole.
pub fn min_max_envelope(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 2 * buckets.max(1) {
        return (0..n).map(|k| (x[k], y[k])).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let (lo, hi) = (b * n / buckets, (b + 1) * n / buckets);
        let (mut kmin, mut kmax) = (lo, lo);
        for k in lo..hi {
            if y[k] < y[kmin] {
                kmin = k;
            }
            if y[k] > y[kmax] {
                kmax = k;
            }
        }
        let (a, c) = if kmin <= kmax {
            (kmin, kmax)
        } else {
            (kmax, kmin)
        };
        out.push((x[a], y[a]));
        if c != a {
            out.push((x[c], y[c]));
        }
    }
    out
}

/// Writes `panels` side by side (or stacked when `stacked`) into an SVG file.
pub fn write_svg(path: &Path, panels: &[Panel], stacked: bool) -> Result<(), String> {
    let (w, h) = if stacked {
        (1000, 360 * panels.len() as u32)
    } else {
        (560 * panels.len() as u32, 420)
    };
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = if stacked {
        root.split_evenly((panels.len(), 1))
    } else {
        root.split_evenly((1, panels.len()))
    };
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    root.present()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let pts = panel.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    if panel.zero_line {
        y0 = y0.min(0.0);
        y1 = y1.max(0.0);
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a {
            0.05 * (b - a)
        } else {
            0.5 * a.abs().max(1e-9)
        };
        (a - d, b + d)
    };
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { pad(x0, x1) };
    ((x0, x1), pad(y0, y1))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    if panel.zero_line {
        chart.draw_series(LineSeries::new(
            vec![(x0, 0.0), (x1, 0.0)],
            BLACK.mix(0.4).stroke_width(1),
        ))?;
    }
    for s in &panel.series {
        let color = s.style.color();
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        if s.markers {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
    }
    if panel.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .position(match panel.legend {
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
            })
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope keeps every bucket's extremes, so the curve's max and min survive.
    #[test]
    fn envelope_keeps_peaks_and_order() {
        let x: Vec<f64> = (0..10_000).map(|k| k as f64 * 0.2).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|t| (t * 1.3).sin() * (1.0 + t / 2000.0))
            .collect();
        let e = min_max_envelope(&x, &y, 500);
        assert!(e.len() <= 1000);
        assert!(e.windows(2).all(|w| w[0].0 < w[1].0));
        let max = |v: &mut dyn Iterator<Item = f64>| v.fold(f64::MIN, f64::max);
        assert_eq!(max(&mut e.iter().map(|p| p.1)), max(&mut y.iter().copied()));
        assert_eq!(min_max_envelope(&x[..100], &y[..100], 500).len(), 100);
    }
}
