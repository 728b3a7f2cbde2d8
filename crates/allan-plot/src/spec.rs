//! The figure description: a grid of panels, each with its axes and a list of items.
//!
//! It is what `allanrs.analysis.figure_spec` builds; field names match the JSON keys.

use serde::Deserialize;

use crate::{PlotError, Result};

/// A grid of `ncols` × `row_heights.len()` panels on a `width` × `height` pixel canvas.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Figure {
    /// Canvas width (px).
    pub width: u32,
    /// Canvas height (px).
    pub height: u32,
    /// Columns of the grid (equal widths).
    pub ncols: usize,
    /// Relative heights of the rows.
    pub row_heights: Vec<f64>,
    /// The panels, each placed by `row`, `col`.
    pub panels: Vec<Panel>,
}

/// One set of axes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Panel {
    /// Grid row (0 = top).
    pub row: usize,
    /// Grid column.
    pub col: usize,
    /// Title above the panel.
    #[serde(default)]
    pub title: String,
    /// x axis label; empty hides the x tick labels too (a panel sharing x with the one below).
    #[serde(default)]
    pub x_label: String,
    /// y axis label.
    #[serde(default)]
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// x limits `[lo, hi]` (positive for a log axis).
    pub x_range: [f64; 2],
    /// y limits `[lo, hi]`.
    pub y_range: [f64; 2],
    /// Draw a legend of the labelled items (upper middle).
    #[serde(default)]
    pub legend: bool,
    /// What is drawn, in order (later items on top).
    pub items: Vec<Item>,
}

/// A drawn element. Colours are `#rrggbb`; `alpha` in [0, 1].
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Item {
    /// A polyline (gaps where `y` is null), optionally dashed (`dash` = [on, off] px) and with
    /// round markers of radius `marker` px at the points.
    Line {
        /// x values.
        x: Vec<f64>,
        /// y values (null = gap).
        y: Vec<Option<f64>>,
        /// Colour.
        color: String,
        /// Line width (px); 0 draws only the markers.
        #[serde(default = "one")]
        width: u32,
        /// Dash pattern `[on, off]` in px.
        #[serde(default)]
        dash: Option<[u32; 2]>,
        /// Marker radius (px), 0 = none.
        #[serde(default)]
        marker: u32,
        /// Legend entry.
        #[serde(default)]
        label: Option<String>,
    },
    /// A filled band between `lo` and `hi` over `x`.
    Band {
        /// x values.
        x: Vec<f64>,
        /// Lower edge.
        lo: Vec<f64>,
        /// Upper edge.
        hi: Vec<f64>,
        /// Colour.
        color: String,
        /// Opacity.
        alpha: f64,
    },
    /// A vertical shaded range `x0..x1` over the full height.
    Vspan {
        /// Left edge.
        x0: f64,
        /// Right edge.
        x1: f64,
        /// Colour.
        color: String,
        /// Opacity.
        alpha: f64,
    },
    /// A horizontal shaded range `y0..y1` over the full width.
    Hspan {
        /// Lower edge.
        y0: f64,
        /// Upper edge.
        y1: f64,
        /// Colour.
        color: String,
        /// Opacity.
        alpha: f64,
    },
    /// A text label whose left end is at (`x`, `y`).
    Text {
        /// x position.
        x: f64,
        /// y position.
        y: f64,
        /// The text.
        text: String,
        /// Colour.
        color: String,
        /// Font size (px).
        size: u32,
    },
}

fn one() -> u32 {
    1
}

impl Figure {
    /// Parse and check a JSON description.
    ///
    /// # Errors
    /// [`PlotError::Spec`] naming the malformed field or the inconsistent value.
    pub fn from_json(s: &str) -> Result<Self> {
        let f: Figure = serde_json::from_str(s).map_err(|e| PlotError::Spec(e.to_string()))?;
        f.check()?;
        Ok(f)
    }

    /// Consistency: sizes, grid positions, axis limits, series lengths, colours.
    ///
    /// # Errors
    /// [`PlotError::Spec`] for the first problem found.
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(PlotError::Spec(m));
        if !(16..=20_000).contains(&self.width) || !(16..=20_000).contains(&self.height) {
            return bad(format!(
                "canvas {}x{} px outside 16..=20000",
                self.width, self.height
            ));
        }
        if self.ncols == 0 || self.row_heights.is_empty() {
            return bad("ncols and row_heights must be non-empty".into());
        }
        if self
            .row_heights
            .iter()
            .any(|h| !(h.is_finite() && *h > 0.0))
        {
            return bad(format!(
                "row_heights must be positive, got {:?}",
                self.row_heights
            ));
        }
        for (i, p) in self.panels.iter().enumerate() {
            if p.row >= self.row_heights.len() || p.col >= self.ncols {
                return bad(format!(
                    "panel {i} at row {}, col {} is outside the grid",
                    p.row, p.col
                ));
            }
            for (name, r, log) in [
                ("x_range", p.x_range, p.x_log),
                ("y_range", p.y_range, p.y_log),
            ] {
                let ok =
                    r[0].is_finite() && r[1].is_finite() && r[0] < r[1] && (!log || r[0] > 0.0);
                if !ok {
                    return bad(format!(
                        "panel {i}: {name} {r:?} is not an increasing{} range",
                        if log { " positive" } else { "" }
                    ));
                }
            }
            for (j, item) in p.items.iter().enumerate() {
                item.check()
                    .map_err(|m| PlotError::Spec(format!("panel {i}, item {j}: {m}")))?;
            }
        }
        Ok(())
    }
}

impl Item {
    fn check(&self) -> std::result::Result<(), String> {
        let (color, alpha) = match self {
            Item::Line { x, y, color, .. } => {
                if x.len() != y.len() {
                    return Err(format!("line has {} x and {} y values", x.len(), y.len()));
                }
                (color, None)
            }
            Item::Band {
                x,
                lo,
                hi,
                color,
                alpha,
            } => {
                if x.len() != lo.len() || x.len() != hi.len() {
                    let (nx, nl, nh) = (x.len(), lo.len(), hi.len());
                    return Err(format!("band has {nx} x, {nl} lo and {nh} hi values"));
                }
                (color, Some(*alpha))
            }
            Item::Vspan { color, alpha, .. } | Item::Hspan { color, alpha, .. } => {
                (color, Some(*alpha))
            }
            Item::Text { color, .. } => (color, None),
        };
        if let Some(a) = alpha.filter(|a| !(0.0..=1.0).contains(a)) {
            return Err(format!("alpha {a} outside [0, 1]"));
        }
        parse_color(color).map(|_| ())
    }
}

/// `#rrggbb` → (r, g, b).
///
/// # Errors
/// A message naming the malformed colour.
pub fn parse_color(s: &str) -> std::result::Result<(u8, u8, u8), String> {
    let hex = s.strip_prefix('#').filter(|h| h.len() == 6 && h.is_ascii());
    let channel = |h: &str, i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    match hex.and_then(|h| Some((channel(h, 0)?, channel(h, 2)?, channel(h, 4)?))) {
        Some(c) => Ok(c),
        None => Err(format!("colour {s:?} is not #rrggbb")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_panel(items: &str, y_range: &str) -> String {
        format!(
            r#"{{"width": 200, "height": 100, "ncols": 1, "row_heights": [1.0], "panels": [
               {{"row": 0, "col": 0, "x_log": true, "y_log": true, "x_range": [0.1, 10.0],
                 "y_range": {y_range}, "items": [{items}]}}]}}"#
        )
    }

    fn spec_error(s: &str) -> String {
        match Figure::from_json(s) {
            Err(PlotError::Spec(m)) => m,
            other => panic!("expected a spec error, got {other:?}"),
        }
    }

    #[test]
    fn malformed_descriptions_are_rejected_with_the_field_named() {
        let line = r##"{"kind": "line", "x": [1.0, 2.0], "y": [1.0], "color": "#000000"}"##;
        assert!(spec_error(&one_panel(line, "[0.1, 1.0]")).contains("2 x and 1 y values"));
        let colour = r#"{"kind": "vspan", "x0": 1.0, "x1": 2.0, "color": "red", "alpha": 0.5}"#;
        assert!(spec_error(&one_panel(colour, "[0.1, 1.0]")).contains(r#"colour "red""#));
        let alpha =
            r##"{"kind": "hspan", "y0": 0.2, "y1": 0.5, "color": "#ffffff", "alpha": 2.0}"##;
        assert!(spec_error(&one_panel(alpha, "[0.1, 1.0]")).contains("alpha 2"));
        assert!(spec_error(&one_panel("", "[0.0, 1.0]")).contains("increasing positive range"));
        assert!(spec_error(&one_panel("", "[1.0, 0.1]")).contains("y_range"));
        let unknown = r##"{"kind": "arrow", "color": "#000000"}"##;
        assert!(spec_error(&one_panel(unknown, "[0.1, 1.0]")).contains("arrow"));
        let outside = one_panel("", "[0.1, 1.0]").replace(r#""col": 0"#, r#""col": 3"#);
        assert!(spec_error(&outside).contains("outside the grid"));
    }

    #[test]
    fn a_valid_description_parses_with_its_gaps() {
        let line = r##"{"kind": "line", "x": [1.0, 2.0, 3.0], "y": [1.0, null, 0.5], "color": "#1f77b4", "marker": 2}"##;
        let f = Figure::from_json(&one_panel(line, "[0.1, 1.0]")).unwrap();
        match &f.panels[0].items[0] {
            Item::Line {
                y, width, marker, ..
            } => {
                assert_eq!(y, &vec![Some(1.0), None, Some(0.5)]);
                assert_eq!((*width, *marker), (1, 2));
            }
            other => panic!("not a line: {other:?}"),
        }
        assert_eq!(parse_color("#1f77b4"), Ok((0x1f, 0x77, 0xb4)));
    }
}
