//! A borrowed, strided view of one axis of samples.
//!
//! An `(N, k)` array in C order stores axis `j` at `data[j + i*k]`; in Fortran order at
//! `data[j*N + i]`. [`Series`] covers both without copying, for `f32` and `f64` samples.

use crate::error::{AllanError, Result};

/// A sample type the kernels read (converted to `f64` on load; accumulation is always `f64`).
pub trait Sample: Copy + Send + Sync + Into<f64> {}
impl Sample for f64 {}
impl Sample for f32 {}

/// One axis of samples: `len` values starting at `offset`, `stride` elements apart.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a, T: Sample> {
    data: &'a [T],
    offset: usize,
    stride: usize,
    len: usize,
}

impl<'a, T: Sample> Series<'a, T> {
    /// A contiguous series.
    pub fn contiguous(data: &'a [T]) -> Self {
        Self { data, offset: 0, stride: 1, len: data.len() }
    }

    /// A strided series.
    ///
    /// # Errors
    /// `InvalidParameter` if the last element would lie outside `data` or `stride == 0`.
    pub fn strided(data: &'a [T], offset: usize, stride: usize, len: usize) -> Result<Self> {
        let last = offset + stride.saturating_mul(len.saturating_sub(1));
        if stride == 0 || (len > 0 && last >= data.len()) {
            return Err(AllanError::InvalidParameter {
                name: "data",
                message: format!(
                    "view (offset {offset}, stride {stride}, len {len}) does not fit a buffer of {} values",
                    data.len()
                ),
            });
        }
        Ok(Self { data, offset, stride, len })
    }

    /// Axis `axis` of an `(n, k)` array stored row-major (C order).
    ///
    /// # Errors
    /// See [`Series::strided`].
    pub fn c_order_column(data: &'a [T], n: usize, k: usize, axis: usize) -> Result<Self> {
        Self::strided(data, axis, k, n)
    }

    /// Axis `axis` of an `(n, k)` array stored column-major (Fortran order).
    ///
    /// # Errors
    /// See [`Series::strided`].
    pub fn f_order_column(data: &'a [T], n: usize, axis: usize) -> Result<Self> {
        Self::strided(data, axis * n, 1, n)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Sample `i` as `f64` (caller guarantees `i < len`).
    #[inline(always)]
    pub fn get(&self, i: usize) -> f64 {
        self.data[self.offset + i * self.stride].into()
    }

    /// Iterate over the samples as `f64`.
    pub fn iter(&self) -> impl Iterator<Item = f64> + '_ {
        self.data[self.offset..]
            .iter()
            .step_by(self.stride)
            .take(self.len)
            .map(|&v| v.into())
    }

    /// Fail with `NonFinite` (count and first index) if any sample is NaN or ±inf.
    ///
    /// # Errors
    /// `NonFinite` naming `axis`.
    pub fn check_finite(&self, axis: usize) -> Result<()> {
        let mut count = 0usize;
        let mut first = usize::MAX;
        for (i, v) in self.iter().enumerate() {
            if !v.is_finite() {
                count += 1;
                first = first.min(i);
            }
        }
        if count > 0 {
            return Err(AllanError::NonFinite { count, first_index: first, axis });
        }
        Ok(())
    }
}
