//! `qualityrail plot`: traction curves (friction coefficient μ = F/Fz, or force in kN)
//! against slip, from the steady-state model, as a PNG file.
//!
//! One panel per wetness value; in each, one line per load × speed combination: the load
//! sets the colour, the speed the line pattern (solid, dashed, dotted, …). A small circle
//! marks each curve's peak B(x1, y1). All panels share the axes' ranges so they can be
//! compared at a glance. With `--braking` the slip axis runs from −slip-max to 0 and
//! the values are negative (ISO 8855: braking slip and braking force are negative).
//!
//! Text is drawn with DejaVu Sans embedded in the binary (crate `dejavu`) through
//! plotters' `ab_glyph` backend, so no system fonts are needed. The image is rendered into
//! memory, encoded as PNG and written atomically.

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use qualityrail_model::{Model, Operating};
use std::path::PathBuf;
use std::sync::Once;

use crate::io::{atomic::write_atomically, params::load_model};

/// Font family name under which the embedded font is registered.
///
/// All font sizes in this module are even on purpose: plotters 0.3.7's `ab_glyph` text
/// path places each glyph at `(size / 2 + top) as i32`, which truncates differently for
/// tall and short glyphs at odd sizes (dots and commas then sit a pixel too high). It also
/// ignores each glyph's left side bearing, so spacing is slightly uneven; this is a
/// limitation of that backend, not of the font.
pub(crate) const FONT: &str = "sans-serif";

/// Line colours, one per load (cycled).
const COLOURS: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// Width of the legend strip at the right of the figure, in pixels.
const LEGEND_WIDTH: u32 = 230;

/// Line patterns, one per speed (cycled): `None` = solid, `Some((dash, gap))` in pixels.
const PATTERNS: [Option<(u32, u32)>; 4] = [None, Some((12, 6)), Some((3, 4)), Some((16, 4))];

/// Arguments of `qualityrail plot`.
#[derive(Args, Debug, Clone)]
pub struct PlotArgs {
    /// Parameter file (TOML), e.g. data/default.toml.
    #[arg(long, value_name = "P.toml")]
    pub params: PathBuf,
    /// Output PNG file (written atomically).
    #[arg(long, value_name = "curves.png")]
    pub out: PathBuf,
    /// Vertical loads in kN, comma-separated: one line per load × speed.
    #[arg(long = "loads-kN", value_name = "KN,...", value_delimiter = ',', default_values_t = [18.5, 25.5, 30.5])]
    pub loads_kn: Vec<f64>,
    /// Speeds in km/h, comma-separated: one line per load × speed.
    #[arg(long = "speeds-kmh", value_name = "KMH,...", value_delimiter = ',', default_values_t = [4.0, 8.4, 16.3])]
    pub speeds_kmh: Vec<f64>,
    /// Wetness values (0 = dry … 1 = wet), comma-separated: one panel each.
    #[arg(long, value_name = "W,...", value_delimiter = ',', default_values_t = [0.0, 1.0])]
    pub wetness: Vec<f64>,
    /// Largest slip magnitude plotted (1 = locked wheel or wheelspin at twice the speed).
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub slip_max: f64,
    /// Plot braking (slip from −slip-max to 0, negative values) instead of traction.
    #[arg(long)]
    pub braking: bool,
    /// Plot the force in kN instead of the friction coefficient μ = F/Fz.
    #[arg(long)]
    pub force: bool,
    /// Number of slip samples per curve.
    #[arg(long, value_name = "N", default_value_t = 400)]
    pub samples: usize,
    /// Image width in pixels (default: 720 per panel plus the legend).
    #[arg(long, value_name = "PX")]
    pub width: Option<u32>,
    /// Image height in pixels.
    #[arg(long, value_name = "PX", default_value_t = 600)]
    pub height: u32,
}

/// One curve: its legend label, colour, pattern, sampled points and peak marker.
struct Curve {
    label: String,
    colour: RGBColor,
    pattern: Option<(u32, u32)>,
    points: Vec<(f64, f64)>,
    peak: Option<(f64, f64)>,
}

/// Runs `qualityrail plot`.
pub fn run(args: &PlotArgs) -> Result<()> {
    check_args(args)?;
    let model = load_model(&args.params)?;
    let name = args.params.file_name().map_or_else(
        || args.params.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let png = render(&model, args, &name)?;
    write_atomically(&args.out, |out| Ok(out.write_all(&png)?))
}

/// Rejects arguments that cannot give a sensible plot.
fn check_args(args: &PlotArgs) -> Result<()> {
    let ext = args.out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !ext.eq_ignore_ascii_case("png") {
        bail!(
            "{}: the plot is written as PNG; give a file name ending in .png",
            args.out.display()
        );
    }
    let list = |name: &str, values: &[f64], ok: &dyn Fn(f64) -> bool, what: &str| -> Result<()> {
        if values.is_empty() {
            bail!("--{name}: give at least one value");
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite() || !ok(**v)) {
            bail!("--{name}: {v} is not {what}");
        }
        Ok(())
    };
    list("loads-kN", &args.loads_kn, &|v| v > 0.0, "a load > 0 kN")?;
    list(
        "speeds-kmh",
        &args.speeds_kmh,
        &|v| v >= 0.0,
        "a speed >= 0 km/h",
    )?;
    list(
        "wetness",
        &args.wetness,
        &|v| (0.0..=1.0).contains(&v),
        "a wetness in [0, 1]",
    )?;
    if !(args.slip_max.is_finite() && args.slip_max > 0.0) {
        bail!("--slip-max: {} is not a slip > 0", args.slip_max);
    }
    if !(2..=100_000).contains(&args.samples) {
        bail!("--samples: {} is not in [2, 100000]", args.samples);
    }
    let width = args.width.unwrap_or(0);
    if args.width.is_some() && !(200..=10_000).contains(&width) {
        bail!("--width: {width} px is not in [200, 10000]");
    }
    if !(200..=10_000).contains(&args.height) {
        bail!("--height: {} px is not in [200, 10000]", args.height);
    }
    Ok(())
}

/// Registers the embedded font with plotters (once per process).
pub(crate) fn register_fonts() -> Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        let fonts = [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
        ];
        for (style, bytes) in fonts {
            if plotters::style::register_font(FONT, style, bytes).is_err() {
                result = Err(anyhow!("the embedded font could not be loaded"));
            }
        }
    });
    result
}

/// The steady-state curves of one panel (wetness `wet`).
fn curves(model: &Model, args: &PlotArgs, wet: f64) -> Vec<Curve> {
    let sign = if args.braking { -1.0 } else { 1.0 };
    let mut out = Vec::new();
    for (li, &load_kn) in args.loads_kn.iter().enumerate() {
        for (si, &speed_kmh) in args.speeds_kmh.iter().enumerate() {
            let load_n = load_kn * 1000.0;
            let speed_mps = speed_kmh / 3.6;
            let value = |o: qualityrail_model::Outputs| {
                if args.force {
                    o.force_n / 1000.0
                } else {
                    o.mu
                }
            };
            let points = (0..args.samples)
                .map(|i| {
                    let slip = sign * args.slip_max * i as f64 / (args.samples - 1) as f64;
                    let op = Operating {
                        slip,
                        load_n,
                        speed_mps,
                        wetness: wet,
                    };
                    (slip, value(model.steady(&op)))
                })
                .filter(|(_, y)| y.is_finite())
                .collect();
            let pts = model.points(load_n, speed_mps, wet);
            let peak = (pts.x1 <= args.slip_max).then(|| {
                let op = Operating {
                    slip: sign * pts.x1,
                    load_n,
                    speed_mps,
                    wetness: wet,
                };
                (sign * pts.x1, value(model.steady(&op)))
            });
            out.push(Curve {
                label: format!("{load_kn} kN, {speed_kmh} km/h"),
                colour: COLOURS[li % COLOURS.len()],
                pattern: PATTERNS[si % PATTERNS.len()],
                points,
                peak,
            });
        }
    }
    out
}

/// Caption of the panel for wetness `wet`.
fn panel_caption(wet: f64) -> String {
    if wet == 0.0 {
        "wetness 0 (dry)".to_string()
    } else if wet == 1.0 {
        "wetness 1 (wet)".to_string()
    } else {
        format!("wetness {wet}")
    }
}

/// Renders the whole figure and returns it encoded as PNG.
pub fn render(model: &Model, args: &PlotArgs, params_name: &str) -> Result<Vec<u8>> {
    register_fonts()?;
    let panels: Vec<(f64, Vec<Curve>)> = args
        .wetness
        .iter()
        .map(|&w| (w, curves(model, args, w)))
        .collect();

    // Shared value range over all panels, always including 0, with some headroom.
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for (_, cs) in &panels {
        for (_, y) in cs.iter().flat_map(|c| &c.points) {
            lo = lo.min(*y);
            hi = hi.max(*y);
        }
    }
    let span = if hi - lo > 0.0 { hi - lo } else { 1.0 };
    let (y_lo, y_hi) = if args.braking {
        (lo - 0.12 * span, hi + 0.02 * span)
    } else {
        (lo - 0.02 * span, hi + 0.12 * span)
    };
    let (x_lo, x_hi) = if args.braking {
        (-args.slip_max, 0.0)
    } else {
        (0.0, args.slip_max)
    };

    let width = args
        .width
        .unwrap_or(720 * panels.len() as u32 + LEGEND_WIDTH);
    let height = args.height;
    let mut buffer = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let title = format!(
            "QualityRail {} curves, steady state: {}",
            if args.braking { "braking" } else { "traction" },
            params_name
        );
        let root = root
            .titled(&title, (FONT, 24).into_font().style(FontStyle::Bold))
            .map_err(plot_error)?;
        let (plots, legend) =
            root.split_horizontally(width.saturating_sub(LEGEND_WIDTH).max(width / 2));
        let areas = plots.split_evenly((1, panels.len()));
        for (area, (wet, cs)) in areas.iter().zip(&panels) {
            draw_panel(area, args, *wet, cs, (x_lo, x_hi), (y_lo, y_hi))?;
        }
        draw_legend(&legend, &panels[0].1)?;
        root.present().map_err(plot_error)?;
    }
    encode_png(&buffer, width, height)
}

/// Draws one panel (axes, curves, peak markers, legend).
fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    args: &PlotArgs,
    wet: f64,
    curves: &[Curve],
    x: (f64, f64),
    y: (f64, f64),
) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(panel_caption(wet), (FONT, 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(plot_error)?;
    let x_desc = if args.braking {
        "slip s (1), negative = braking (ISO 8855)"
    } else {
        "slip s (1)"
    };
    let y_desc = match (args.force, args.braking) {
        (true, false) => "longitudinal force F (kN)",
        (true, true) => "longitudinal force F (kN), negative = braking",
        (false, _) => "friction coefficient μ = F/Fz (1)",
    };
    draw_mesh!(chart, x_desc, y_desc)?;

    for curve in curves {
        let style = curve.colour.stroke_width(2);
        let points = curve.points.iter().copied();
        match curve.pattern {
            None => chart
                .draw_series(LineSeries::new(points, style))
                .map_err(plot_error)?,
            Some((dash, gap)) => chart
                .draw_series(DashedLineSeries::new(points, dash, gap, style))
                .map_err(plot_error)?,
        };
        if let Some(peak) = curve.peak {
            chart
                .draw_series(std::iter::once(Circle::new(peak, 3, curve.colour.filled())))
                .map_err(plot_error)?;
        }
    }
    Ok(())
}

/// Draws the legend shared by all panels: one entry per load × speed, then the marker.
fn draw_legend(area: &DrawingArea<BitMapBackend<'_>, Shift>, curves: &[Curve]) -> Result<()> {
    let font = TextStyle::from((FONT, 14).into_font());
    let left_centre = font.pos(Pos::new(HPos::Left, VPos::Center));
    let (x, mut y) = (8, 60);
    area.draw(&Text::new("load, speed:", (x, y - 28), font.clone()))
        .map_err(plot_error)?;
    for curve in curves {
        let style = curve.colour.stroke_width(2);
        let line = vec![(x, y), (x + 36, y)];
        match curve.pattern {
            None => area.draw(&PathElement::new(line, style)),
            Some((dash, gap)) => area.draw(&DashedPathElement::new(line, dash, gap, style)),
        }
        .map_err(plot_error)?;
        let text = Text::new(curve.label.as_str(), (x + 44, y), left_centre.clone());
        area.draw(&text).map_err(plot_error)?;
        y += 22;
    }
    y += 10;
    area.draw(&Circle::new((x + 18, y), 3, BLACK.filled()))
        .map_err(plot_error)?;
    let text = Text::new("peak B (x1, y1)", (x + 44, y), left_centre);
    area.draw(&text).map_err(plot_error)?;
    Ok(())
}

/// Turns a plotters error into an anyhow error.
pub(crate) fn plot_error<E: std::fmt::Display>(err: E) -> anyhow::Error {
    anyhow!("cannot draw the plot: {err}")
}

/// Encodes an RGB buffer as PNG.
pub(crate) fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, width, height, image::ColorType::Rgb8)
        .context("cannot encode the plot as PNG")?;
    Ok(png)
}
