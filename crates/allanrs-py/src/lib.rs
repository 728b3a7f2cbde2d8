//! `allanrs._core`: the PyO3 face of allan-core.
//!
//! This crate only converts types, releases the GIL around compute and maps errors; the
//! documentation users read lives in `python/allanrs`.

mod ci;
mod convert;
mod diagnose;
mod dict;
mod drift;
mod error;
mod fleet;
mod io;
mod model;
mod oadev;
mod partial;
mod plot;
mod registry;
mod result;
mod segmented;
mod short_tau;
mod spectrum;
mod stationarity;
mod still;
mod thermal;
mod timing;
mod warmup;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    #[pymodule_export]
    use super::ci::{chi2_quantile, family_edf};
    #[pymodule_export]
    use super::diagnose::{
        diagnose_constants, effect_avar, effect_ranking, not_reached_terms, plan_terms, rank_curve,
        suggest_curve, suggest_needs,
    };
    #[pymodule_export]
    use super::drift::{drift_channels, drift_compare, drift_time_to, strapdown_windows};
    #[pymodule_export]
    use super::error::AllanError;
    #[pymodule_export]
    use super::fleet::fleet_spread;
    #[pymodule_export]
    use super::io::{
        channel_onto_samples, mcap_catalog, mcap_read, mcap_stream_oadev, mcap_temperature,
        repair_action,
    };
    #[pymodule_export]
    use super::model::{
        cover_lp, fit_curve, merge_long_tau, model_avar, model_response, overbound_curve,
        record_length, sampling_chain, simulate, theo_uncorrected, tightest_cover_lp,
    };
    #[pymodule_export]
    use super::oadev::{family_sizes, oadev, theobr_check};
    #[pymodule_export]
    use super::partial::{
        partial_chunk_plan, partial_far, partial_finish, partial_means, partial_near,
        partial_offsets, partial_plan,
    };
    #[pymodule_export]
    use super::plot::render_figure;
    #[pymodule_export]
    use super::registry::{corner_frequency, param_unit, term_meaning, term_registry, white_level};
    #[pymodule_export]
    use super::short_tau::short_tau_correction;
    #[pymodule_export]
    use super::spectrum::{
        find_bumps, find_lines, model_lines, model_psd, model_welch, psd_band_means, psd_bands,
        psd_misfit, remove_lines, welch_psd,
    };
    #[pymodule_export]
    use super::stationarity::{effect_meaning, stationarity};
    #[pymodule_export]
    use super::still::still_check;
    #[pymodule_export]
    use super::thermal::{temperature_meaning, thermal_compensate, thermal_fit};
    #[pymodule_export]
    use super::timing::{check_timing, resample};
    #[pymodule_export]
    use super::warmup::warmup_fit;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // the cluster size from which MTOT/TTOT/HTOT run the O(L)-per-τ line kernel (the CLI's
        // cost estimate reads it; docs/theory.md §18.13)
        m.add(
            "TOTALS_LINES_FROM_M",
            allan_core::adev::totals::LINES_FROM_M,
        )?;
        // the cluster size from which Theo1 may run the spectral kernel (docs/theory.md §18.15)
        m.add("THEO_FAST_FROM", allan_core::adev::theo_fast::FAST_FROM)
    }
}
