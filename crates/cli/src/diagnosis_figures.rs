//! The figures of the diagnosis report: line plots (residual against time, the residual
//! spectrum) and heat maps (the residual map over slip × scenario). PNG via plotters,
//! text in the embedded DejaVu Sans.

use anyhow::Result;
use plotters::prelude::*;

use crate::commands::plot::{encode_png, plot_error, register_fonts, FONT};

/// Figure size of the line plots (pixels).
const SIZE: (u32, u32) = (1000, 600);

/// One line of a line plot.
#[derive(Clone, Debug)]
pub struct Line {
    /// Label in the key.
    pub label: String,
    /// Colour.
    pub colour: RGBColor,
    /// Points (x, y) in the plot's units; NaN y breaks the line.
    pub points: Vec<(f64, f64)>,
}

/// Axis range of `values` with a 4 % margin.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(v), a.1.max(v)));
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0);
    }
    let m = 0.04 * (hi - lo);
    (lo - m, hi + m)
}

/// Draws `lines` against axes described by `x_desc` and `y_desc`; with `log_y` the y axis
/// is logarithmic (non-positive values are dropped). Returns PNG bytes.
pub fn lines(title: &str, x_desc: &str, y_desc: &str, lines: &[Line], log_y: bool) -> Result<Vec<u8>> {
    register_fonts()?;
    let xs = span(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
    let (w, h) = SIZE;
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let builder = |root| {
            let mut b = ChartBuilder::on(root);
            b.caption(title, (FONT, 20)).margin(16).x_label_area_size(50).y_label_area_size(80);
            b
        };
        // Each line is split at NaN into segments.
        let segments = |l: &Line| -> Vec<Vec<(f64, f64)>> {
            let mut out = vec![Vec::new()];
            for &p in &l.points {
                if p.1.is_finite() && (!log_y || p.1 > 0.0) {
                    out.last_mut().expect("one segment").push(p);
                } else if !out.last().expect("one segment").is_empty() {
                    out.push(Vec::new());
                }
            }
            out
        };
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                draw_mesh!(chart, x_desc, y_desc)?;
                for l in lines {
                    let mut first = true;
                    for seg in segments(l) {
                        let s = chart.draw_series(LineSeries::new(seg, l.colour.stroke_width(2))).map_err(plot_error)?;
                        if first {
                            let c = l.colour;
                            s.label(l.label.clone())
                                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
                            first = false;
                        }
                    }
                }
                chart
                    .configure_series_labels()
                    .label_font((FONT, 14))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(plot_error)?;
            }};
        }
        if log_y {
            let ys = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)).filter(|v| *v > 0.0 && v.is_finite());
            let (lo, hi) = ys.fold((f64::INFINITY, 0.0f64), |a, v| (a.0.min(v), a.1.max(v)));
            let (lo, hi) = if lo.is_finite() && hi > lo { (lo / 1.5, hi * 1.5) } else { (1e-3, 1.0) };
            draw!(builder(&root).build_cartesian_2d(xs.0..xs.1, (lo..hi).log_scale()).map_err(plot_error)?);
        } else {
            let ys = span(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
            draw!(builder(&root).build_cartesian_2d(xs.0..xs.1, ys.0..ys.1).map_err(plot_error)?);
        }
        root.present().map_err(plot_error)?;
    }
    encode_png(&buffer, w, h)
}

/// Colour of a heat-map value v ≥ 0 (white at 0, through yellow to dark red at `top`).
fn heat(v: f64, top: f64) -> RGBColor {
    let t = if top > 0.0 { (v / top).clamp(0.0, 1.0) } else { 0.0 };
    let lerp = |a: f64, b: f64, u: f64| (a + (b - a) * u).round() as u8;
    if t < 0.5 {
        let u = t / 0.5;
        RGBColor(255, 255, lerp(255.0, 60.0, u))
    } else {
        let u = (t - 0.5) / 0.5;
        RGBColor(lerp(255.0, 150.0, u), lerp(255.0, 0.0, u), lerp(60.0, 0.0, u))
    }
}

/// A heat map: `values[row][column]` (NaN = no data, drawn grey) under `column_labels`
/// and beside `row_labels`; each cell shows its value. Colours run from 0 (white) to the
/// largest value (dark red). Returns PNG bytes.
pub fn heat_map(title: &str, row_labels: &[String], column_labels: &[String], values: &[Vec<f64>], note: &str) -> Result<Vec<u8>> {
    register_fonts()?;
    let (rows, cols) = (row_labels.len().max(1), column_labels.len().max(1));
    let (cell_w, cell_h) = (80u32, 32u32);
    let (left, top) = (170u32, 90u32);
    let (w, h) = (left + cell_w * cols as u32 + 20, top + cell_h * rows as u32 + 60);
    let largest = values.iter().flatten().filter(|v| v.is_finite()).fold(0.0f64, |a, v| a.max(*v));
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let font = (FONT, 14).into_font();
        root.draw(&Text::new(title.to_string(), (16, 12), (FONT, 20).into_font())).map_err(plot_error)?;
        root.draw(&Text::new(note.to_string(), (16, 40), font.clone())).map_err(plot_error)?;
        for (c, label) in column_labels.iter().enumerate() {
            let x = (left + cell_w * c as u32 + 6) as i32;
            root.draw(&Text::new(label.clone(), (x, (top - 22) as i32), font.clone())).map_err(plot_error)?;
        }
        for (r, label) in row_labels.iter().enumerate() {
            let y = (top + cell_h * r as u32) as i32;
            root.draw(&Text::new(label.clone(), (12, y + 8), font.clone())).map_err(plot_error)?;
            for c in 0..cols {
                let v = values.get(r).and_then(|row| row.get(c)).copied().unwrap_or(f64::NAN);
                let x = (left + cell_w * c as u32) as i32;
                let fill = if v.is_finite() { heat(v.max(0.0), largest) } else { RGBColor(0xdd, 0xdd, 0xdd) };
                root.draw(&Rectangle::new([(x, y), (x + cell_w as i32 - 2, y + cell_h as i32 - 2)], fill.filled()))
                    .map_err(plot_error)?;
                if v.is_finite() {
                    let text = if v.abs() >= 100.0 { format!("{v:.0}") } else { format!("{v:.1}") };
                    root.draw(&Text::new(text, (x + 8, y + 8), font.clone())).map_err(plot_error)?;
                }
            }
        }
        root.present().map_err(plot_error)?;
    }
    encode_png(&buffer, w, h)
}
