//! `allanrs._core`: the PyO3 face of allan-core.
//!
//! This crate only converts types, releases the GIL around compute and maps errors; the
//! documentation users read lives in `python/allanrs`.

mod convert;
mod error;
mod io;
mod oadev;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    #[pymodule_export]
    use super::error::AllanError;
    #[pymodule_export]
    use super::io::{mcap_catalog, mcap_read, mcap_stream_oadev};
    #[pymodule_export]
    use super::oadev::oadev;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
