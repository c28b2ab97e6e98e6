//! Figures of simulation results as PNG or SVG, in pure Rust ([`plotters`] with its bitmap and
//! SVG backends; text is rendered with DejaVu Sans embedded in the binary, so no system font
//! library is used).
//!
//! A [`Figure`] is a grid of [`Panel`]s (like the thesis's state / s(t) / u(t) panels), each with
//! a title, axis labels with units, a legend and line or stair (zero-order-hold) [`Series`].
//! [`series`] extracts a recorded signal from a [`Trajectory`], and [`trajectory_figure`] builds
//! the standard multi-panel figure of one run.

use crate::error::{Result, SimError};
use crate::trajectory::Trajectory;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// Straight lines between points.
    #[default]
    Line,
    /// Stairs: each value held until the next point (a zero-order-hold signal such as u(k)).
    Steps,
    /// Markers only (sampled values).
    Points,
}

/// One curve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend label (empty = not in the legend).
    pub label: String,
    /// Abscissae (usually time in s).
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: SeriesStyle,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// x-axis label with units, e.g. `"t [s]"`.
    pub x_label: String,
    /// y-axis label with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Fixed y range (default: the data range with 5 % margins).
    pub y_range: Option<(f64, f64)>,
}

/// A grid of panels with a title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title.
    pub title: String,
    /// Panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Number of panel columns (≥ 1).
    pub columns: usize,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels (default: 300 per panel row plus the title).
    pub height: Option<u32>,
}

impl Figure {
    /// A one-column figure of the given panels, 900 px wide.
    pub fn new(title: &str, panels: Vec<Panel>) -> Self {
        Self { title: title.into(), panels, columns: 1, width: 900, height: None }
    }

    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns.max(1)).max(1) as u32;
        (self.width, self.height.unwrap_or(60 + 300 * rows))
    }
}

/// A recorded quantity of a trajectory (channels are 0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Plant output y_i.
    Output(usize),
    /// Reference r_i.
    Reference(usize),
    /// Applied input u_i (drawn as stairs).
    Input(usize),
    /// Plant state x_i (dense intersample output when recorded).
    State(usize),
    /// Sliding function s_i.
    Surface(usize),
    /// Controller state x_c,i.
    ControllerState(usize),
    /// Matched disturbance ξ_i (stairs).
    Disturbance(usize),
    /// V(k).
    V,
    /// |ΔV(k)|.
    AbsDv,
}

/// The samples of a quantity as a series with the given legend label; the plant state uses the
/// dense intersample output when the trajectory has one.
pub fn series(tr: &Trajectory, q: Quantity, label: &str) -> Series {
    let col = |s: &crate::trajectory::Signal, i: usize| if i < s.width { s.column(i) } else { Vec::new() };
    let (x, y, style) = match q {
        Quantity::Output(i) => (tr.t.clone(), col(&tr.y, i), SeriesStyle::Line),
        Quantity::Reference(i) => (tr.t.clone(), col(&tr.r, i), SeriesStyle::Steps),
        Quantity::Input(i) => (tr.t.clone(), col(&tr.u, i), SeriesStyle::Steps),
        Quantity::State(i) => match &tr.dense {
            Some(d) if i < d.x.width => (d.t.clone(), d.x.column(i), SeriesStyle::Line),
            _ => (tr.t.clone(), col(&tr.x, i), SeriesStyle::Line),
        },
        Quantity::Surface(i) => (tr.t.clone(), col(&tr.s, i), SeriesStyle::Line),
        Quantity::ControllerState(i) => (tr.t.clone(), col(&tr.xc, i), SeriesStyle::Line),
        Quantity::Disturbance(i) => (tr.t.clone(), col(&tr.xi, i), SeriesStyle::Steps),
        Quantity::V => (tr.t.clone(), tr.v.clone(), SeriesStyle::Line),
        Quantity::AbsDv => (tr.t.clone(), tr.dv.iter().map(|v| v.abs()).collect(), SeriesStyle::Line),
    };
    let n = x.len().min(y.len());
    Series { label: label.into(), x: x[..n].to_vec(), y: y[..n].to_vec(), style }
}

/// The standard figure of one run: outputs with references, inputs, states, and — when
/// recorded — s(k), V(k) and |ΔV(k)|, one panel each, with the signal names as labels.
pub fn trajectory_figure(tr: &Trajectory, title: &str) -> Figure {
    let t_label = "t [s]".to_string();
    let mut panels = Vec::new();
    let mut outs =
        Panel { title: "outputs".into(), x_label: t_label.clone(), y_label: "y".into(), ..Default::default() };
    for i in 0..tr.y.width {
        outs.series.push(series(tr, Quantity::Output(i), &tr.y.names.get(i).cloned().unwrap_or_default()));
    }
    for i in 0..tr.r.width {
        outs.series.push(series(tr, Quantity::Reference(i), &format!("r{}", i + 1)));
    }
    if tr.y.width == 1 {
        outs.y_label = tr.y.names[0].clone();
    }
    panels.push(outs);
    let mut ins =
        Panel { title: "inputs (held)".into(), x_label: t_label.clone(), y_label: "u".into(), ..Default::default() };
    for i in 0..tr.u.width {
        ins.series.push(series(tr, Quantity::Input(i), &tr.u.names.get(i).cloned().unwrap_or_default()));
    }
    if tr.u.width == 1 {
        ins.y_label = tr.u.names[0].clone();
    }
    panels.push(ins);
    let mut xs = Panel {
        title: if tr.dense.is_some() { "states (with intersample output)".into() } else { "states".into() },
        x_label: t_label.clone(),
        y_label: "x".into(),
        ..Default::default()
    };
    for i in 0..tr.x.width {
        xs.series.push(series(tr, Quantity::State(i), &tr.x.names.get(i).cloned().unwrap_or_default()));
    }
    panels.push(xs);
    if tr.s.width > 0 {
        let mut sp = Panel {
            title: format!("sliding function s = S z, z = {}", tr.surface_state.map_or("x", |l| l.describe())),
            x_label: t_label.clone(),
            y_label: "s".into(),
            ..Default::default()
        };
        for i in 0..tr.s.width {
            sp.series.push(series(tr, Quantity::Surface(i), &format!("s{}", i + 1)));
        }
        panels.push(sp);
    }
    if !tr.v.is_empty() {
        let z = tr.lyapunov_state.map_or("x", |l| l.describe());
        panels.push(Panel {
            title: format!("V(k) = zᵀPz, z = {z}"),
            x_label: t_label.clone(),
            y_label: "V".into(),
            series: vec![series(tr, Quantity::V, "V")],
            y_range: None,
        });
        panels.push(Panel {
            title: "|ΔV(k)| = |V(k+1) − V(k)|".into(),
            x_label: t_label,
            y_label: "|ΔV|".into(),
            series: vec![series(tr, Quantity::AbsDv, "|ΔV|")],
            y_range: None,
        });
    }
    let mut f = Figure::new(title, panels);
    if f.panels.len() > 3 {
        f.columns = 2;
        f.width = 1400;
    }
    f
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The bytes are a valid TTF shipped by the `dejavu` crate; failure would be a packaging bug.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(0, 0, 0),
];

fn range(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (-1.0, 1.0));
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if let Some(r) = panel.y_range {
        return ((x0, x1), r);
    }
    let span = y1 - y0;
    let pad = if span > 0.0 { 0.05 * span } else { y0.abs().max(1e-12) * 0.1 };
    ((x0, x1), (y0 - pad, y1 + pad))
}

/// A tick label: values below 1e-9 of the axis span print as 0 (no `-1.1e-16`), large or
/// small magnitudes in scientific notation (up to 3 decimals of mantissa), others with up to 4
/// decimals, trailing zeros removed.
fn tick_label(v: f64, span: f64) -> String {
    let a = v.abs();
    if a <= 1e-9 * span.abs() {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&a) || span.abs() < 1e-3 {
        // `9e-4`, `1.5e5` rather than `9.000e-4`, `1.500e5`.
        let s = format!("{v:.3e}");
        let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mant = if mant.contains('.') { mant.trim_end_matches('0').trim_end_matches('.') } else { mant };
        return format!("{mant}e{exp}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> std::result::Result<(), String> {
    let ((x0, x1), (y0, y1)) = range(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .y_label_formatter(&|v| tick_label(*v, y1 - y0))
        .x_label_formatter(&|v| tick_label(*v, x1 - x0))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut any_label = false;
    for (i, s) in panel.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let style = ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 2 };
        let finite = |(x, y): (f64, f64)| x.is_finite() && y.is_finite();
        let pts: Vec<(f64, f64)> = match s.style {
            SeriesStyle::Line | SeriesStyle::Points => {
                s.x.iter().copied().zip(s.y.iter().copied()).filter(|p| finite(*p)).collect()
            }
            SeriesStyle::Steps => {
                let mut v = Vec::with_capacity(2 * s.x.len());
                for k in 0..s.x.len() {
                    if !finite((s.x[k], s.y[k])) {
                        continue;
                    }
                    v.push((s.x[k], s.y[k]));
                    if k + 1 < s.x.len() && s.x[k + 1].is_finite() {
                        v.push((s.x[k + 1], s.y[k]));
                    }
                }
                v
            }
        };
        let drawn = if s.style == SeriesStyle::Points {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, style.filled()))).map_err(|e| e.to_string())?
        } else {
            chart.draw_series(LineSeries::new(pts, style)).map_err(|e| e.to_string())?
        };
        if !s.label.is_empty() {
            any_label = true;
            drawn.label(s.label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(&fig.title, ("sans-serif", 24)).map_err(|e| e.to_string())?;
    let cols = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes a figure as PNG.
///
/// # Errors
/// [`SimError::Plot`] if drawing or writing fails.
pub fn render_png(fig: &Figure, path: &Path) -> Result<()> {
    register_font();
    let err = |reason: String| SimError::Plot { path: path.display().to_string(), reason };
    let root = BitMapBackend::new(path, fig.size()).into_drawing_area();
    draw_figure(root, fig).map_err(err)
}

/// Writes a figure as SVG (text as SVG `<text>` in the sans-serif family).
///
/// # Errors
/// [`SimError::Plot`] if drawing or writing fails.
pub fn render_svg(fig: &Figure, path: &Path) -> Result<()> {
    register_font();
    let err = |reason: String| SimError::Plot { path: path.display().to_string(), reason };
    let root = SVGBackend::new(path, fig.size()).into_drawing_area();
    draw_figure(root, fig).map_err(err)
}

/// Writes a figure as PNG or SVG according to the file extension (`.png` or `.svg`).
///
/// # Errors
/// [`SimError::Plot`] for another extension or a drawing failure.
pub fn render(fig: &Figure, path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => render_png(fig, path),
        Some("svg") => render_svg(fig, path),
        _ => Err(SimError::Plot {
            path: path.display().to_string(),
            reason: "unknown image format; use a .png or .svg file name".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(9e-4, 1e-3), "9e-4");
        assert_eq!(tick_label(-7e-14, 8e-14), "-7e-14");
        assert_eq!(tick_label(1.5e5, 5e5), "1.5e5");
        assert_eq!(tick_label(1.234e-5, 1.0), "1.234e-5");
        assert_eq!(tick_label(0.25, 1.0), "0.25");
        assert_eq!(tick_label(1e-17, 1.0), "0");
    }
}
