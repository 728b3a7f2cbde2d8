//! Rendering a [`Figure`] to PNG with plotters (bitmap backend, ab_glyph text).

use std::path::Path;
use std::sync::Mutex;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use crate::spec::{Figure, Item, Panel, parse_color};
use crate::{PlotError, Result, ticks};

/// The font family every text of the figure uses.
const FAMILY: &str = "sans-serif";

/// Path of the font registered with plotters (registration is global; a font is read once).
static REGISTERED: Mutex<Option<String>> = Mutex::new(None);

/// Render `fig` to the PNG file `path`. Text uses the TrueType font at `font` (the CLI passes
/// matplotlib's DejaVu Sans, so both renderers look alike); with `None` no text is drawn.
///
/// # Errors
/// [`PlotError::Spec`] for an inconsistent figure, [`PlotError::Font`] for an unreadable font,
/// [`PlotError::Draw`] when drawing or writing fails.
pub fn render_png(fig: &Figure, path: &Path, font: Option<&Path>) -> Result<()> {
    fig.check()?;
    if let Some(f) = font {
        register(f)?;
    }
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let root = BitMapBackend::new(path, (fig.width, fig.height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(&e))?;
    for (p, area) in fig.panels.iter().zip(panel_areas(fig, &root)) {
        draw_panel(&area, p, font.is_some()).map_err(|e| draw_err(&e))?;
    }
    root.present().map_err(|e| draw_err(&e))
}

fn register(font: &Path) -> Result<()> {
    let key = font.display().to_string();
    let mut done = REGISTERED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if done.as_deref() == Some(key.as_str()) {
        return Ok(());
    }
    let err = |message: String| PlotError::Font {
        path: key.clone(),
        message,
    };
    let bytes = std::fs::read(font).map_err(|e| err(e.to_string()))?;
    // plotters keeps the font for the life of the process: leak it (once per distinct font).
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FAMILY, FontStyle::Normal, bytes)
        .map_err(|_| err("not a TrueType/OpenType font".into()))?;
    *done = Some(key);
    Ok(())
}

/// The panels' drawing areas: equal columns, rows by `row_heights`.
fn panel_areas<'a>(
    fig: &Figure,
    root: &DrawingArea<BitMapBackend<'a>, Shift>,
) -> Vec<DrawingArea<BitMapBackend<'a>, Shift>> {
    let (w, h) = (f64::from(fig.width), f64::from(fig.height));
    let xs: Vec<i32> = (1..fig.ncols)
        .map(|c| (w * c as f64 / fig.ncols as f64) as i32)
        .collect();
    let total: f64 = fig.row_heights.iter().sum();
    let mut acc = 0.0;
    let ys: Vec<i32> = fig.row_heights[..fig.row_heights.len() - 1]
        .iter()
        .map(|r| {
            acc += r;
            (h * acc / total) as i32
        })
        .collect();
    let grid = root.split_by_breakpoints(xs, ys);
    fig.panels
        .iter()
        .map(|p| grid[p.row * fig.ncols + p.col].clone())
        .collect()
}

type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// The chart of one panel, whatever its axis types.
type Chart<'a, 'b, X, Y> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>;

fn draw_panel(area: &DrawingArea<BitMapBackend<'_>, Shift>, p: &Panel, text: bool) -> DrawResult {
    let mut b = ChartBuilder::on(area);
    b.margin_left(4)
        .margin_right(14)
        .margin_top(6)
        .margin_bottom(2)
        .x_label_area_size(if p.x_label.is_empty() { 4 } else { 46 })
        .y_label_area_size(if text { 82 } else { 4 });
    if text && !p.title.is_empty() {
        b.caption(&p.title, (FAMILY, 19));
    }
    let ([x0, x1], [y0, y1]) = (p.x_range, p.y_range);
    match (p.x_log, p.y_log) {
        (true, true) => on_axes(&mut b, (x0..x1).log_scale(), (y0..y1).log_scale(), p, text),
        (true, false) => on_axes(&mut b, (x0..x1).log_scale(), y0..y1, p, text),
        (false, true) => on_axes(&mut b, x0..x1, (y0..y1).log_scale(), p, text),
        (false, false) => on_axes(&mut b, x0..x1, y0..y1, p, text),
    }
}

/// Build the panel's coordinates from `x`, `y` and draw it: spans under the grid, then the grid
/// and tick labels, then bands, lines and texts in order, then the legend.
fn on_axes<'a, 'b, X, Y>(
    b: &mut ChartBuilder<'a, '_, BitMapBackend<'b>>,
    x: X,
    y: Y,
    p: &Panel,
    text: bool,
) -> DrawResult
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut c = b.build_cartesian_2d(x, y)?;
    for item in &p.items {
        draw_span(&mut c, p, item)?;
    }
    draw_grid(&mut c, p, text)?;
    let mut legend = false;
    for item in &p.items {
        match item {
            Item::Band {
                x,
                lo,
                hi,
                color,
                alpha,
            } => draw_band(&mut c, p, (x, lo, hi), rgb(color).mix(*alpha))?,
            Item::Line {
                x,
                y,
                color,
                width,
                dash,
                marker,
                label,
            } => {
                let style = LineStyle {
                    color: rgb(color),
                    width: *width,
                    dash: *dash,
                    marker: *marker,
                };
                draw_line(&mut c, p, x, y, style, label.as_deref())?;
                legend |= label.is_some();
            }
            Item::Text {
                x,
                y,
                text: s,
                color,
                size,
            } if text && drawable(p, *x, *y) => {
                let font = (FAMILY, *size).into_font().color(&rgb(color));
                c.draw_series(std::iter::once(Text::new(s.clone(), (*x, *y), font)))?;
            }
            _ => {}
        }
    }
    if text && legend && p.legend {
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperMiddle)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font((FAMILY, 12))
            .draw()?;
    }
    Ok(())
}

fn rgb(s: &str) -> RGBColor {
    let (r, g, b) = parse_color(s).unwrap_or((0, 0, 0)); // checked by Figure::check
    RGBColor(r, g, b)
}

/// Points drawable on the panel's axes (finite; positive on a log axis).
fn drawable(p: &Panel, x: f64, y: f64) -> bool {
    x.is_finite() && y.is_finite() && (!p.x_log || x > 0.0) && (!p.y_log || y > 0.0)
}

/// A shaded vertical or horizontal range across the panel (other items: nothing).
fn draw_span<X, Y>(c: &mut Chart<'_, '_, X, Y>, p: &Panel, item: &Item) -> DrawResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let ([xl, xh], [yl, yh]) = (p.x_range, p.y_range);
    let (corners, color, alpha) = match item {
        Item::Hspan {
            y0,
            y1,
            color,
            alpha,
        } => (
            [(xl, y0.clamp(yl, yh)), (xh, y1.clamp(yl, yh))],
            color,
            alpha,
        ),
        Item::Vspan {
            x0,
            x1,
            color,
            alpha,
        } => (
            [(x0.clamp(xl, xh), yl), (x1.clamp(xl, xh), yh)],
            color,
            alpha,
        ),
        _ => return Ok(()),
    };
    c.draw_series(std::iter::once(Rectangle::new(
        corners,
        rgb(color).mix(*alpha).filled(),
    )))?;
    Ok(())
}

/// Major and minor grid, tick labels (powers of ten on log axes) and axis labels.
fn draw_grid<X, Y>(c: &mut Chart<'_, '_, X, Y>, p: &Panel, text: bool) -> DrawResult
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let label = |log: bool| -> fn(f64) -> String { if log { ticks::pow10 } else { ticks::plain } };
    let (fx, fy) = (label(p.x_log), label(p.y_log));
    let (lx, ly) = (|v: &f64| fx(*v), |v: &f64| fy(*v));
    let none = |_: &f64| String::new();
    let mut mesh = c.configure_mesh();
    mesh.bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(238, 238, 238))
        .x_labels(12)
        .y_labels(if p.y_log { 12 } else { 9 })
        .y_max_light_lines(if p.y_log { 10 } else { 0 })
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15));
    if text {
        mesh.x_desc(&p.x_label)
            .y_desc(&p.y_label)
            .y_label_formatter(&ly);
        // an empty x label: the panel shares x with the one below, which carries the labels
        mesh.x_label_formatter(if p.x_label.is_empty() { &none } else { &lx });
    } else {
        mesh.disable_x_axis().disable_y_axis();
    }
    mesh.draw()?;
    Ok(())
}

/// A filled band between `lo` and `hi` (its drawable corners, as one polygon).
fn draw_band<X, Y>(
    c: &mut Chart<'_, '_, X, Y>,
    p: &Panel,
    (x, lo, hi): (&[f64], &[f64], &[f64]),
    fill: RGBAColor,
) -> DrawResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let upper = x.iter().zip(hi).map(|(&a, &b)| (a, b));
    let lower = x.iter().zip(lo).rev().map(|(&a, &b)| (a, b));
    let pts: Vec<(f64, f64)> = upper
        .chain(lower)
        .filter(|&(a, b)| drawable(p, a, b))
        .collect();
    if pts.len() >= 3 {
        c.draw_series(std::iter::once(Polygon::new(pts, fill.filled())))?;
    }
    Ok(())
}

/// How a [`Item::Line`] is drawn.
#[derive(Clone, Copy)]
struct LineStyle {
    color: RGBColor,
    width: u32,
    dash: Option<[u32; 2]>,
    marker: u32,
}

/// A polyline and/or its markers, run by run; the legend entry (if labelled) goes with the
/// first series drawn: a line glyph for a line, a dot for markers only.
fn draw_line<X, Y>(
    c: &mut Chart<'_, '_, X, Y>,
    p: &Panel,
    x: &[f64],
    y: &[Option<f64>],
    s: LineStyle,
    label: Option<&str>,
) -> DrawResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let mut pending = label.map(str::to_owned);
    let stroke = s.color.stroke_width(s.width);
    for run in runs(p, x, y) {
        if s.width > 0 && run.len() >= 2 {
            let anno = match s.dash {
                Some([on, off]) => {
                    c.draw_series(DashedLineSeries::new(run.clone(), on, off, stroke))?
                }
                None => c.draw_series(LineSeries::new(run.clone(), stroke))?,
            };
            if let Some(l) = pending.take() {
                let glyph = s.color.stroke_width(s.width.max(2));
                anno.label(l)
                    .legend(move |(a, b)| PathElement::new(vec![(a - 8, b), (a + 8, b)], glyph));
            }
        }
        if s.marker > 0 {
            let r = i32::try_from(s.marker).unwrap_or(i32::MAX);
            let anno = c.draw_series(run.iter().map(|&pt| Circle::new(pt, r, s.color.filled())))?;
            if let Some(l) = pending.take() {
                let dot = s.color.filled();
                anno.label(l)
                    .legend(move |(a, b)| Circle::new((a, b), r.saturating_add(1), dot));
            }
        }
    }
    Ok(())
}

/// The drawable contiguous runs of a series (a null or undrawable value breaks the line).
fn runs(p: &Panel, x: &[f64], y: &[Option<f64>]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for (&a, b) in x.iter().zip(y) {
        match b {
            Some(b) if drawable(p, a, *b) => out.last_mut().map_or((), |r| r.push((a, *b))),
            _ => {
                if out.last().is_some_and(|r| !r.is_empty()) {
                    out.push(Vec::new());
                }
            }
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure() -> Figure {
        Figure::from_json(
            r##"{"width": 240, "height": 160, "ncols": 1, "row_heights": [1.0], "panels": [
                {"row": 0, "col": 0, "x_log": false, "y_log": false, "x_range": [0.0, 1.0],
                 "y_range": [0.0, 1.0], "items": [
                   {"kind": "hspan", "y0": 0.0, "y1": 1.0, "color": "#ff0000", "alpha": 1.0}]}]}"##,
        )
        .unwrap()
    }

    #[test]
    fn renders_a_png_of_the_canvas_size() {
        let path = std::env::temp_dir().join(format!("allan_plot_{}.png", std::process::id()));
        render_png(&figure(), &path, None).unwrap();
        let png = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let (w, h) = (
            u32::from_be_bytes([png[16], png[17], png[18], png[19]]),
            u32::from_be_bytes([png[20], png[21], png[22], png[23]]),
        );
        assert_eq!((w, h), (240, 160));
    }

    #[test]
    fn an_unwritable_path_and_a_missing_font_are_errors_not_panics() {
        let bad = Path::new("/nonexistent-dir/x/allan.png");
        assert!(matches!(
            render_png(&figure(), bad, None),
            Err(PlotError::Draw { .. })
        ));
        let font = Path::new("/nonexistent-dir/font.ttf");
        let e = render_png(&figure(), Path::new("/tmp/unused.png"), Some(font)).unwrap_err();
        assert!(
            matches!(e, PlotError::Font { .. }) && e.to_string().contains("font.ttf"),
            "{e}"
        );
    }
}
