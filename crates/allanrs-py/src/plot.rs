//! Binding of `allan_plot`: render a figure description (JSON) to PNG without the GIL.

use std::path::Path;

use allan_plot::{Figure, PlotError};
use pyo3::prelude::*;

use crate::error::AllanError;

fn to_py(e: PlotError) -> PyErr {
    match e {
        PlotError::Spec(_) | PlotError::Font { .. } => AllanError::new_err(e.to_string()),
        PlotError::Draw { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
    }
}

/// Render the figure described by `spec_json` to the PNG file `path`, text in the font `font`.
#[pyfunction]
#[pyo3(signature = (spec_json, path, font=None))]
pub fn render_figure(
    py: Python<'_>,
    spec_json: &str,
    path: &str,
    font: Option<&str>,
) -> PyResult<()> {
    let fig = Figure::from_json(spec_json).map_err(to_py)?;
    py.detach(|| allan_plot::render_png(&fig, Path::new(path), font.map(Path::new)))
        .map_err(to_py)
}
