//! Generic SVG charting: panels of labelled series against time, stacked, with labelled axes,
//! tick labels and legends ([`render`] to SVG text, [`draw_panels`] on any plotters drawing
//! area, e.g. the PNG backend of [`super::glyph_backend`]).

use plotters::prelude::*;

/// One panel of a plot: a title, the y axis' label (with its unit) and labelled series of
/// (time s, value) points.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The panel's title.
    pub title: String,
    /// The y axis' label, with its unit, e.g. `energy (J)`.
    pub y_desc: String,
    /// The series: (label, points (time s, value) in time order).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// The time axis, s, from the first time `t0` to the last `t1`: (t0, t0 + 1) when there is
/// one time only, (0, 1) when none.
pub fn time_range(t0: Option<f64>, t1: Option<f64>) -> (f64, f64) {
    match (t0, t1) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && b > a => (a, b),
        (Some(a), _) if a.is_finite() => (a, a + 1.0),
        _ => (0.0, 1.0),
    }
}

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn y_range(series: &[(String, Vec<(f64, f64)>)]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (_, pts) in series {
        for &(_, v) in pts {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * lo.abs().max(hi.abs()) && span > f64::MIN_POSITIVE {
        0.05 * span
    } else {
        0.1 * lo.abs().max(1e-9)
    };
    let (a, b) = (lo - pad, hi + pad);
    if a.is_finite() && b.is_finite() && b > a {
        (a, b)
    } else {
        (-1.0, 1.0)
    }
}

/// A tick-label format for an axis from `lo` to `hi`: fixed decimals enough to tell the
/// (about ten) ticks apart, or scientific notation for very small or very large values.
fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let big = lo.abs().max(hi.abs());
    let step = (hi - lo) / 10.0;
    let scientific = !(1e-3..1e6).contains(&big) || step.is_nan() || step <= big * 1e-5;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10()).ceil().clamp(0.0, 6.0) as usize
    } else {
        1
    };
    move |v: &f64| {
        let v = *v + 0.0; // no "-0"
        if v == 0.0 {
            "0".to_string()
        } else if scientific {
            format!("{v:.3e}")
        } else {
            let text = format!("{v:.decimals$}");
            // A tick a rounding error below zero reads 0, not -0.00.
            match text.strip_prefix('-') {
                Some(digits) if digits.bytes().all(|c| c == b'0' || c == b'.') => {
                    digits.to_string()
                }
                _ => text,
            }
        }
    }
}

/// The width of a plot, pixels.
pub const PLOT_WIDTH: u32 = 900;
/// The height of each panel of a plot, pixels.
pub const PANEL_HEIGHT: u32 = 420;

/// Draw the panels, stacked, into an SVG string (text as SVG text elements: no fonts needed).
pub fn render(x_range: (f64, f64), panels: &[Panel]) -> Result<String, String> {
    let height = PANEL_HEIGHT * panels.len().max(1) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (PLOT_WIDTH, height)).into_drawing_area();
        draw_panels(&root, x_range, panels)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// Draw the panels, stacked, on any plotters drawing area: a white background, one chart per
/// panel with the time axis, the panel's y label, tick labels, one line per series and a legend.
pub fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    x_range: (f64, f64),
    panels: &[Panel],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let (y0, y1) = y_range(&panel.series);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.0..x_range.1, y0..y1)
            .map_err(|e| e.to_string())?;
        let x_tick = tick_formatter(x_range.0, x_range.1);
        let y_tick = tick_formatter(y0, y1);
        // Grid lines at the labelled ticks only: the minor mesh (ten lines between ticks) cost
        // most of the drawing and crowded the curves.
        chart
            .configure_mesh()
            .max_light_lines(0)
            .x_desc("time (s)")
            .y_desc(panel.y_desc.as_str())
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (label, pts)) in panel.series.iter().enumerate() {
            let color = if label == "total" && panel.series.len() > 1 {
                BLACK
            } else {
                COLORS[i % COLORS.len()]
            };
            let style = color.stroke_width(2);
            let pixels: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
            let keep = on_the_line(&pixels);
            let pts = pts.iter().zip(keep).filter_map(|(p, k)| k.then_some(*p));
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(|e| e.to_string())?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Which points of a polyline (pixel coordinates) to draw: all but those on the straight
/// segment between the last one kept and the next one (a flat or straight stretch becomes one
/// segment; a repeated pixel, nothing), so that the line drawn is the same, with fewer points.
fn on_the_line(p: &[(i32, i32)]) -> Vec<bool> {
    let mut keep = vec![true; p.len()];
    let mut last = 0;
    for b in 1..p.len().saturating_sub(1) {
        let (a, c) = (p[last], p[b + 1]);
        let (u, v) = (
            (i64::from(p[b].0 - a.0), i64::from(p[b].1 - a.1)),
            (i64::from(c.0 - p[b].0), i64::from(c.1 - p[b].1)),
        );
        let straight = u.0 * v.1 == u.1 * v.0 && u.0 * v.0 + u.1 * v.1 >= 0;
        if straight {
            keep[b] = false;
        } else {
            last = b;
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_keep_their_corners_only() {
        // Flat and straight stretches and repeated pixels collapse; corners, ends and
        // reversals stay.
        let p = [
            (0, 5),
            (1, 5),
            (2, 5),
            (2, 5),
            (3, 4),
            (4, 3),
            (5, 3),
            (4, 3),
            (6, 9),
        ];
        let keep = on_the_line(&p);
        let kept: Vec<_> = p
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(q, _)| *q)
            .collect();
        assert_eq!(kept, [(0, 5), (2, 5), (4, 3), (5, 3), (4, 3), (6, 9)]);
        assert_eq!(on_the_line(&[(0, 0), (0, 0)]), [true, true]);
        assert!(on_the_line(&[]).is_empty());
    }

    #[test]
    fn ticks_a_rounding_error_below_zero_read_zero() {
        let f = tick_formatter(-0.95, 0.05);
        assert_eq!(f(&-1.1e-17), "0.0");
        assert_eq!(f(&-0.1), "-0.1");
        assert_eq!(f(&0.0), "0");
        assert_eq!(tick_formatter(-2e-6, 1e-6)(&-1e-22), "-1.000e-22");
    }

    #[test]
    fn y_range_handles_flat_and_empty_series() {
        assert_eq!(y_range(&[]), (-1.0, 1.0));
        let (a, b) = y_range(&[("c".into(), vec![(0.0, 0.0), (1.0, 0.0)])]);
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = y_range(&[("c".into(), vec![(0.0, 700.0), (1.0, 700.0)])]);
        assert!(a < 700.0 && b > 700.0);
    }
}
