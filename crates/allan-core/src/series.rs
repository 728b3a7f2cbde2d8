//! A borrowed, strided view of one axis of samples.
//!
//! An `(N, k)` array in C order stores axis `j` at `data[j + i*k]`; in Fortran order at
//! `data[j*N + i]`. [`Series`] covers both without copying, for `f32` and `f64` samples.

use crate::error::{AllanError, Result, found_non_finite};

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

/// Fail with `NonFinite` if any sample of any axis is NaN or ±inf: the count over all axes,
/// and the first in sample order (the lowest axis at that sample index). Sample indices run
/// on across the record's segments (`records`: each segment's axes, all of one length).
///
/// # Errors
/// `NonFinite` for the whole record.
pub fn check_finite_record<T: Sample>(records: &[&[Series<'_, T>]]) -> Result<()> {
    let mut count = 0usize;
    let mut first: Option<(usize, usize)> = None;
    let mut offset = 0usize;
    for axes in records {
        for (axis, s) in axes.iter().enumerate() {
            for (i, v) in s.iter().enumerate() {
                if !v.is_finite() {
                    count += 1;
                    let at = (offset + i, axis);
                    if first.is_none_or(|f| at < f) {
                        first = Some(at);
                    }
                }
            }
        }
        offset += axes.first().map_or(0, Series::len);
    }
    found_non_finite(count, first)
}

/// [`check_finite_record`] of one unbroken record.
///
/// # Errors
/// `NonFinite` over all `axes`.
pub fn check_finite_axes<T: Sample>(axes: &[Series<'_, T>]) -> Result<()> {
    check_finite_record(&[axes])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::non_finite;

    /// 11 non-finite values planted at known places of a 6-axis C-order record.
    fn planted() -> (Vec<f64>, usize) {
        let (n, k) = (6000, 6);
        let mut y = vec![0.5; n * k];
        y[1234 * k + 2] = f64::NAN; // the first in sample order: row 1234, axis 2
        for row in 5000..5010 {
            y[row * k] = f64::NAN; // ten more on axis 0, later rows
        }
        y[1234 * k + 5] = f64::INFINITY; // same row, higher axis: not the first
        (y, k)
    }

    #[test]
    fn counts_every_axis_and_reports_the_first_in_sample_order() {
        let (y, k) = planted();
        let axes: Vec<_> = (0..k)
            .map(|j| Series::strided(&y, j, k, 6000).unwrap())
            .collect();
        let e = check_finite_axes(&axes).unwrap_err();
        assert_eq!(e, non_finite(12, 1234, 2));
    }

    #[test]
    fn sample_indices_run_on_across_segments() {
        let a = [1.0, 2.0, 3.0];
        let b = [1.0, f64::NAN, 3.0, f64::NAN];
        let c = [f64::INFINITY, 0.0, 0.0, 0.0];
        let s0 = [Series::contiguous(&a), Series::contiguous(&a)];
        let s1 = [Series::contiguous(&b), Series::contiguous(&c)];
        let e = check_finite_record(&[&s0[..], &s1[..]]).unwrap_err();
        // segment 1 starts at sample 3: b's NaN at 1 -> sample 4 (axis 0), c's inf at 0 -> sample 3 (axis 1)
        assert_eq!(e, non_finite(3, 3, 1));
        assert!(check_finite_axes(&s0).is_ok());
    }
}
