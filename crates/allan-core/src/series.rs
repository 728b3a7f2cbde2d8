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
        Self {
            data,
            offset: 0,
            stride: 1,
            len: data.len(),
        }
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
        Ok(Self {
            data,
            offset,
            stride,
            len,
        })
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

    /// Samples `lo..hi` of this series (caller guarantees `lo <= hi <= len`).
    pub fn range(&self, lo: usize, hi: usize) -> Self {
        debug_assert!(lo <= hi && hi <= self.len);
        Self {
            data: self.data,
            offset: self.offset + lo * self.stride,
            stride: self.stride,
            len: hi - lo,
        }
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

    /// Sum of samples `lo..hi` minus `shift` each, with eight independent accumulators
    /// (vectorisable; used on blocks of a few thousand samples).
    pub fn block_sum(&self, lo: usize, hi: usize, shift: f64) -> f64 {
        let mut acc = [0.0f64; 8];
        if self.stride == 1 {
            let s = &self.data[self.offset + lo..self.offset + hi];
            let chunks = s.chunks_exact(8);
            let rest = chunks.remainder();
            for c in chunks {
                for (a, &v) in acc.iter_mut().zip(c) {
                    *a += v.into() - shift;
                }
            }
            for (a, &v) in acc.iter_mut().zip(rest) {
                *a += v.into() - shift;
            }
        } else {
            for (k, i) in (lo..hi).enumerate() {
                acc[k % 8] += self.get(i) - shift;
            }
        }
        ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
    }

    /// Running sum of `samples[lo..] - shift`, starting from `start`, written to `out`.
    pub fn prefix_into(&self, lo: usize, shift: f64, start: f64, out: &mut [f64]) {
        let mut local = 0.0;
        if self.stride == 1 {
            let s = &self.data[self.offset + lo..self.offset + lo + out.len()];
            for (o, &v) in out.iter_mut().zip(s) {
                local += v.into() - shift;
                *o = start + local;
            }
        } else {
            for (k, o) in out.iter_mut().enumerate() {
                local += self.get(lo + k) - shift;
                *o = start + local;
            }
        }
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
            return Err(AllanError::NonFinite {
                count,
                first_index: first,
                axis,
            });
        }
        Ok(())
    }
}
