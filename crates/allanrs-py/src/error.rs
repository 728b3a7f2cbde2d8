//! Mapping of allan-core errors to Python exceptions.
//!
//! Every variant is matched explicitly (no `_ =>` arm), so a new core error does not compile
//! until it is given its Python class.

use allan_core::AllanError as CoreError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    allanrs,
    AllanError,
    PyValueError,
    "Invalid input or parameters for an Allan analysis (a ValueError)."
);

/// Newtype around the core error (orphan rule: both `PyErr` and `AllanError` are foreign here).
pub struct PyAllanErr(pub CoreError);

impl From<CoreError> for PyAllanErr {
    fn from(e: CoreError) -> Self {
        Self(e)
    }
}

impl From<PyAllanErr> for PyErr {
    fn from(PyAllanErr(e): PyAllanErr) -> PyErr {
        let msg = e.to_string();
        match e {
            CoreError::NonFinite { .. }
            | CoreError::NonFiniteTime { .. }
            | CoreError::TooShort { .. }
            | CoreError::BadRate { .. }
            | CoreError::TauOutOfRange { .. }
            | CoreError::EmptyGrid { .. }
            | CoreError::InvalidParameter { .. }
            | CoreError::Cdr { .. }
            | CoreError::Format { .. }
            | CoreError::NoImuTopic { .. } => AllanError::new_err(msg),
            CoreError::Io { .. } => pyo3::exceptions::PyOSError::new_err(msg),
            CoreError::Cancelled => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
        }
    }
}
