//! Noise models: IEEE 952 terms with exact AVAR(τ) ([`terms`]) and the weighted fit ([`fit`]).
//!
//! $$\sigma^2_{model}(\tau) = \sum_j c_j\,\varphi_j(\tau;\theta_j)$$
//!
//! A model is a list of terms with parameters; fitting returns new parameters (THEORY.md §2).

pub mod covariance;
pub mod diagnose;
pub mod fit;
pub mod terms;

pub use fit::{Curve, Fit, FitOptions, FittedTerm, fit};
pub use terms::{ALL_TERMS, Term, TermKind, total_avar};
