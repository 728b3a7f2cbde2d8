//! The power spectral density of each axis, beside the Allan curve (docs/theory.md §13).
//!
//! * [`welch`] — Welch's averaged, windowed periodogram: one-sided density in u²/Hz, its
//!   equivalent degrees of freedom per bin (so each estimate carries a χ² interval), computed in
//!   one streaming pass per axis ([`welch::WelchAccumulator`]) that a file reader can feed chunk by
//!   chunk, or over a whole array ([`welch::welch`], the axes in parallel);
//! * [`lines`] — spectral lines found on the PSD, measured by least squares in the time domain,
//!   told apart from narrowband noise by their coherence, grouped into harmonic series;
//! * [`bumps`] — narrowband noise bumps (a resonance's signature) on the log-band estimate;
//! * [`bands`] — the estimate averaged over log-spaced bands (for storage and plots), with the
//!   degrees of freedom of each band;
//! * [`removal`] — lines subtracted from the record (a wandering series followed block by block);
//! * [`model`] — the density a noise model predicts and what a Welch estimate of it expects;
//! * [`misfit`] — how far a model's expected bands are from the measured ones.
//!
//! The PSD of each noise term is [`crate::model::TermKind::psd`] (the one registry of terms), so a
//! fitted model can be drawn and judged on the spectrum as on the Allan curve.

pub mod bands;
pub mod bumps;
pub mod lines;
pub mod misfit;
pub mod model;
pub mod removal;
pub mod welch;

pub use welch::{Psd, WelchOptions, Window, default_nperseg, welch};
