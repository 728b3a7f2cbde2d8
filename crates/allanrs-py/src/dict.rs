//! The dicts handed to Python: entries named after the fields of a core struct, and the numpy
//! arrays of index lists and flat row-major values.
//!
//! `put!(d, r; a, b, c)` sets `d["a"] = r.a`, `d["b"] = r.b`, `d["c"] = r.c`: the field names are
//! listed once, as the keys Python reads (`_core.pyi`).

use numpy::ndarray::{Array, Dimension, ShapeBuilder};
use numpy::{Element, IntoPyArray, PyArray, PyArray1};
use pyo3::prelude::*;

/// `put!(d, value; name, ...)`: `d[name] = &value.name` for each field name (a `Vec` becomes a
/// list, an `Option` None or its value).
macro_rules! put {
    ($d:expr, $v:expr; $($f:ident),+ $(,)?) => {
        $( $d.set_item(stringify!($f), &$v.$f)?; )+
    };
}

/// `put_names!(d, value; name, ...)`: `d[name] = value.name.name()` for each field name (an enum
/// as its lowercase name).
macro_rules! put_names {
    ($d:expr, $v:expr; $($f:ident),+ $(,)?) => {
        $( $d.set_item(stringify!($f), $v.$f.name())?; )+
    };
}

/// `put_arrays!(py, d, value; name, ...)`: `d[name] = value.name` as a numpy array (the field is
/// moved) for each field name.
macro_rules! put_arrays {
    ($py:expr, $d:expr, $v:expr; $($f:ident),+ $(,)?) => {
        $( $d.set_item(stringify!($f), numpy::IntoPyArray::into_pyarray($v.$f, $py))?; )+
    };
}

pub(crate) use {put, put_arrays, put_names};

/// Indices (sample positions) as a uint64 array.
pub(crate) fn indices<'py>(py: Python<'py>, v: &[usize]) -> Bound<'py, PyArray1<u64>> {
    v.iter()
        .map(|&i| i as u64)
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// A numpy array of `shape` from flat row-major `values`.
pub(crate) fn shaped<'py, T: Element, D: Dimension, Sh: ShapeBuilder<Dim = D>>(
    py: Python<'py>,
    shape: Sh,
    values: Vec<T>,
) -> PyResult<Bound<'py, PyArray<T, D>>> {
    let a = Array::from_shape_vec(shape, values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}
