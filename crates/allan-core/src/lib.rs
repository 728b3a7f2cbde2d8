//! # allan-core
//!
//! The algorithm book of allanrs: overlapping Allan variance of IMU data and everything built
//! on it. Pure Rust, no PyO3. One module per concept:
//!
//! * [`series`] — strided zero-copy views of one axis (C or Fortran ordered arrays, f32/f64);
//! * [`sum`] — compensated summation;
//! * [`phase`] — rate → integrated signal, mean removed (THEORY.md §7.4);
//! * [`grid`] — τ grids and the stop rule (§1.2, §1.4);
//! * [`oadev`] — the cache-blocked, parallel overlapping estimator (§1.2, §7);
//! * [`reference`] — direct O(L·m) sums that the fast kernels are tested against;
//! * [`strapdown`] — calibrated dead-reckoning windows of a static recording (§6).
#![warn(missing_docs)]

pub mod error;
pub mod grid;
pub mod oadev;
pub mod phase;
pub mod reference;
pub mod series;
pub mod strapdown;
pub mod sum;

pub use error::{AllanError, Result};
pub use grid::{Convention, TauGrid};
pub use oadev::{Kind, Oadev, Options, oadev};
pub use series::{Sample, Series};
