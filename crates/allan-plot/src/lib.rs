//! The report figure of `allanrs-cli analyze` (`allan.png`), rendered natively.
//!
//! Python composes the figure (what is drawn: series, colours, labels, limits — one
//! [`spec::Figure`], sent as JSON) and draws it with matplotlib for interactive use; this crate
//! renders the same description to PNG with [plotters](https://docs.rs/plotters) in ~20 ms, so
//! the command line does not pay matplotlib's import (~0.3 s) and drawing (~0.25 s).
//!
//! ```
//! let spec = r##"{"width": 320, "height": 200, "ncols": 1, "row_heights": [1.0],
//!   "panels": [{"row": 0, "col": 0, "x_log": true, "y_log": true,
//!               "x_range": [0.01, 100.0], "y_range": [1e-4, 1e-1],
//!               "items": [{"kind": "line", "x": [0.01, 100.0], "y": [0.1, 0.0001],
//!                          "color": "#1f77b4", "label": "white"}]}]}"##;
//! let fig = allan_plot::Figure::from_json(spec).unwrap();
//! let png = std::env::temp_dir().join("allan_plot_doctest.png");
//! allan_plot::render_png(&fig, &png, None).unwrap();
//! assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
//! ```

mod render;
pub mod spec;
mod ticks;

pub use render::render_png;
pub use spec::Figure;

/// Why a figure could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure description is malformed or inconsistent (names the field).
    #[error("figure description: {0}")]
    Spec(String),
    /// The font could not be read or parsed.
    #[error("font {path}: {message}")]
    Font {
        /// Path of the font file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// plotters failed while drawing or writing the PNG (e.g. the directory does not exist).
    #[error("drawing {path}: {message}")]
    Draw {
        /// Output path.
        path: String,
        /// The backend's message.
        message: String,
    },
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, PlotError>;
