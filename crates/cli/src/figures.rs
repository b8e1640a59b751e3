//! The validation figures, drawn like the paper's: measured force against slip with the
//! data in black and the model in red, one figure per speed and rail condition; and a
//! parity plot of model against measured force. PNG via plotters, text in the embedded
//! DejaVu Sans (see [`crate::commands::plot`]).

use anyhow::Result;
use plotters::prelude::*;

use crate::commands::plot::{encode_png, plot_error, register_fonts, FONT};

/// Largest number of data points drawn per figure (every k-th sample beyond it).
pub const MAX_POINTS: usize = 30_000;
/// Figure size in pixels.
pub const SIZE: (u32, u32) = (1000, 700);
/// The model's colour.
const MODEL_RED: RGBColor = RGBColor(0xd0, 0x10, 0x10);

/// One scenario in a force–slip figure.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Label at the model curve, e.g. `28 kN (RMSE 49.7 N)`.
    pub label: String,
    /// Measured samples: (slip (1), force (kN)).
    pub data: Vec<(f64, f64)>,
    /// The model's steady curve at the scenario's conditions: (slip (1), force (kN)).
    pub model: Vec<(f64, f64)>,
}

/// Every k-th element of `v` so that at most `max` remain.
pub fn thin<T: Copy>(v: &[T], max: usize) -> Vec<T> {
    let step = v.len().div_ceil(max.max(1)).max(1);
    v.iter().step_by(step).copied().collect()
}

/// Range of `values` with a 4 % margin (and at least `min_span`).
fn range(values: impl Iterator<Item = f64>, include_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = if include_zero {
        (0.0f64, 0.0f64)
    } else {
        (f64::INFINITY, f64::NEG_INFINITY)
    };
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0);
    }
    let m = 0.04 * (hi - lo);
    (lo - m, hi + m)
}

/// Force against slip for the `series` of one speed and condition; returns PNG bytes.
pub fn force_slip(title: &str, series: &[Series]) -> Result<Vec<u8>> {
    register_fonts()?;
    let all = || series.iter().flat_map(|s| s.data.iter().chain(&s.model));
    let x = range(all().map(|p| p.0), true);
    let y = range(all().map(|p| p.1), true);
    let (w, h) = SIZE;
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 22))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(plot_error)?;
        draw_mesh!(chart, "slip s (1), braking negative (ISO 8855)", "longitudinal force F (kN), braking negative")?;
        let per_series = MAX_POINTS / series.len().max(1);
        for s in series {
            chart
                .draw_series(
                    thin(&s.data, per_series)
                        .into_iter()
                        .map(|p| Circle::new(p, 1, BLACK.filled())),
                )
                .map_err(plot_error)?;
        }
        for (k, s) in series.iter().enumerate() {
            chart
                .draw_series(LineSeries::new(
                    s.model.iter().copied(),
                    MODEL_RED.stroke_width(2),
                ))
                .map_err(plot_error)?;
            // Label beside the model curve's left end (the locked wheel for braking).
            if let Some(&(sx, sy)) = s.model.iter().min_by(|a, b| a.0.total_cmp(&b.0)) {
                let dy = (y.1 - y.0) * 0.035 * (k as f64 + 1.0);
                chart
                    .draw_series(std::iter::once(Text::new(
                        s.label.clone(),
                        (sx + 0.01 * (x.1 - x.0), sy - dy),
                        (FONT, 14).into_font().color(&MODEL_RED),
                    )))
                    .map_err(plot_error)?;
            }
        }
        // Key, top left: empty in braking (F ≈ 0 at lock is far below) and in driving figures.
        let key = (FONT, 16).into_font();
        root.draw(&Circle::new((122, 78), 3, BLACK.filled()))
            .map_err(plot_error)?;
        root.draw(&Text::new("data (black)", (134, 70), key.clone()))
            .map_err(plot_error)?;
        root.draw(&PathElement::new(
            vec![(112, 104), (132, 104)],
            MODEL_RED.stroke_width(2),
        ))
        .map_err(plot_error)?;
        root.draw(&Text::new("model (red)", (134, 96), key.color(&MODEL_RED)))
            .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    encode_png(&buffer, w, h)
}

/// Model force against measured force (both kN) with the line of equality; `note` is
/// printed in the corner (e.g. the RMSE). Returns PNG bytes.
pub fn parity(title: &str, points: &[(f64, f64)], note: &str) -> Result<Vec<u8>> {
    register_fonts()?;
    let r = range(points.iter().flat_map(|p| [p.0, p.1]), true);
    let (w, h) = (800u32, 800u32);
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 22))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(r.0..r.1, r.0..r.1)
            .map_err(plot_error)?;
        draw_mesh!(chart, "force in the data (kN)", "model force (kN)")?;
        chart
            .draw_series(LineSeries::new(
                [(r.0, r.0), (r.1, r.1)],
                MODEL_RED.stroke_width(2),
            ))
            .map_err(plot_error)?;
        chart
            .draw_series(
                thin(points, MAX_POINTS)
                    .into_iter()
                    .map(|p| Circle::new(p, 1, BLACK.filled())),
            )
            .map_err(plot_error)?;
        root.draw(&Text::new(
            note.to_string(),
            (110, 70),
            (FONT, 16).into_font(),
        ))
        .map_err(plot_error)?;
        root.draw(&Text::new(
            "red: model = data",
            (110, 94),
            (FONT, 16).into_font().color(&MODEL_RED),
        ))
        .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    encode_png(&buffer, w, h)
}
