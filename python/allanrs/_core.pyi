from collections.abc import Callable
from typing import Literal, NotRequired, TypedDict, overload, type_check_only

import numpy as np
import numpy.typing as npt

__all__ = [
    "THEO_FAST_FROM",
    "TOTALS_LINES_FROM_M",
    "AllanError",
    "__version__",
    "channel_onto_samples",
    "check_timing",
    "chi2_quantile",
    "corner_frequency",
    "cover_lp",
    "diagnose_constants",
    "drift_channels",
    "drift_compare",
    "drift_time_to",
    "effect_avar",
    "effect_meaning",
    "effect_ranking",
    "family_edf",
    "family_sizes",
    "find_bumps",
    "find_lines",
    "fit_curve",
    "fleet_spread",
    "mcap_catalog",
    "mcap_read",
    "mcap_stream_oadev",
    "mcap_temperature",
    "merge_long_tau",
    "model_avar",
    "model_lines",
    "model_psd",
    "model_response",
    "model_welch",
    "not_reached_terms",
    "oadev",
    "overbound_curve",
    "param_unit",
    "partial_chunk_plan",
    "partial_far",
    "partial_finish",
    "partial_means",
    "partial_near",
    "partial_offsets",
    "partial_plan",
    "plan_terms",
    "psd_band_means",
    "psd_bands",
    "psd_misfit",
    "rank_curve",
    "record_length",
    "remove_lines",
    "render_figure",
    "repair_action",
    "resample",
    "sampling_chain",
    "short_tau_correction",
    "simulate",
    "stationarity",
    "still_check",
    "strapdown_windows",
    "suggest_curve",
    "suggest_needs",
    "temperature_meaning",
    "term_meaning",
    "term_registry",
    "theo_uncorrected",
    "theobr_check",
    "thermal_compensate",
    "thermal_fit",
    "tightest_cover_lp",
    "warmup_fit",
    "welch_psd",
    "white_level",
]

_F64 = npt.NDArray[np.float64]
_U64 = npt.NDArray[np.uint64]

# -- what the Rust side returns (dicts; these describe their keys) --------------------------------
@type_check_only
class StationaritySegmentsOut(TypedDict):
    bounds: _U64  # (K, 2)
    m: _U64
    tau: list[float]
    alpha: list[int]
    avar: _F64  # (K, n_tau)
    edf: _F64
    adev_lo: _F64
    adev_hi: _F64
    statistic: list[float]
    dof: int
    p_value: list[float]
    p_family: float

@type_check_only
class StationarityDynamicOut(TypedDict):
    window: int
    step: int
    start: _U64
    m: _U64
    tau: list[float]
    avar: _F64  # (n_tau, n_windows)
    edf: list[float]

@type_check_only
class NoiseStepOut(TypedDict):
    index: int
    time_s: float
    time_sigma_s: float
    ratio: float
    ratio_sigma: float
    level_before: float
    level_after: float
    p_value: float

@type_check_only
class BiasStepOut(TypedDict):
    index: int
    time_s: float
    time_sigma_s: float
    size: float
    size_sigma: float
    z: float
    p_value: float
    window: int

@type_check_only
class BiasScanOut(TypedDict):
    window: int
    windows: list[int]
    trends: list[float]
    sigma_d: float
    z_max: float
    p_first: float
    steps: list[BiasStepOut]

@type_check_only
class StationarityOut(TypedDict):
    fs: float
    n_samples: int
    alpha: float
    segment_ratio: float
    min_noise_step: float
    min_segment_ratio: float
    stationary: bool
    segments: StationaritySegmentsOut
    dynamic: StationarityDynamicOut
    noise_steps: list[NoiseStepOut]
    bias: BiasScanOut

@type_check_only
class OadevOut(TypedDict):
    m: _U64
    tau: _F64
    n_pairs: _U64
    avar: _F64  # (k, n_tau)
    n_rate_samples: int
    edf: NotRequired[_F64]  # (k, n_tau), with a confidence level
    ci_low: NotRequired[_F64]
    ci_high: NotRequired[_F64]
    alpha: NotRequired[npt.NDArray[np.int64]]
    alpha_carried: NotRequired[list[int]]
    theo_kappa: NotRequired[list[float]]  # per axis, a ThêoBR curve's bias factor

@type_check_only
class WhiteLevelOut(TypedDict):
    density: float
    sigma: float
    white: float
    band_limited: list[tuple[float, float]]
    split_tau: float
    source: str

@type_check_only
class WelchOut(TypedDict):
    freq: _F64
    density: _F64  # (k, n_f)
    low: _F64
    high: _F64
    edf: _F64
    n_segments: int
    n_used: int
    n_samples: int
    fs: float
    nperseg: int
    noverlap: int
    window: str
    enbw_hz: float
    confidence: float

@type_check_only
class OnSamplesOut(TypedDict):
    values: _F64
    n_before: int
    n_after: int
    n_skipped: int
    n_used: int

@type_check_only
class ThermalHysteresisOut(TypedDict):
    testable: bool
    reason: str
    width: float
    width_sigma: float
    z: float
    p_value: float
    detected: bool

@type_check_only
class ThermalAxisOut(TypedDict):
    x: list[float]
    sigma: list[float]
    cov: _F64
    degree: int
    noise_sigma: float
    block_residual_rms: float
    ar1: float
    inflation: float
    wald_chi2: float
    p_value: float
    significant: bool
    span: float
    r2: float
    hysteresis: ThermalHysteresisOut

@type_check_only
class ThermalBlocksOut(TypedDict):
    t_s: _F64
    temperature: _F64
    count: npt.NDArray[np.uint64]
    means: _F64

@type_check_only
class ThermalFitOut(TypedDict):
    t_ref: float
    t_min: float
    t_max: float
    block_s: float
    n_used: int
    n_no_temperature: int
    segment_temperature: list[float]
    monotonic: bool
    direction: int
    collinear: bool
    branch: npt.NDArray[np.int32]
    blocks: ThermalBlocksOut
    axes: list[ThermalAxisOut]

@type_check_only
class TemperatureOut(TypedDict):
    topic: str | None
    t_ns: NotRequired[npt.NDArray[np.int64]]
    celsius: NotRequired[_F64]
    problem: NotRequired[str]

@type_check_only
class LineOut(TypedDict):
    freq_hz: float
    amplitude: float
    amplitude_sigma: float
    phase_rad: float
    coherence: float
    peak_ratio: float
    background: float
    power_ratio: float
    drift_hz: float
    is_line: bool
    harmonic: int
    fundamental: int

@type_check_only
class FamilyFitOut(TypedDict):
    family: str
    param_s: float
    rho2: float
    z: float

@type_check_only
class SamplingChainOut(TypedDict):
    rho: _F64
    sigma: float
    n: int
    block: int
    fits: list[FamilyFitOut]

@type_check_only
class RemovedSeriesOut(TypedDict):
    fundamental_hz: float
    harmonics: list[int]
    tracked: bool
    blocks: int
    block_s: float
    freq_min_hz: float
    freq_max_hz: float
    power: float

@type_check_only
class RemovalOut(TypedDict):
    cleaned: _F64
    series: list[RemovedSeriesOut]

@type_check_only
class BandsOut(TypedDict):
    freq: _F64
    density: _F64  # (k, n_bands)
    low: _F64
    high: _F64
    edf: _F64
    n_bins: _U64

@type_check_only
class BandMeansOut(TypedDict):
    freq: _F64
    density: _F64  # (k, n_bands)
    n_bins: _U64

@type_check_only
class TimingReportOut(TypedDict):
    n_samples: int
    duration_s: float
    median_dt_s: float
    nominal_rate_hz: float
    fit_period_s: float
    fit_rate_hz: float
    clock_drift_ppm: float
    fit_residual_rms_s: float
    mean_rate_hz: float
    mean_rate_residual_rms_s: float
    dt_mean_s: float
    dt_std_s: float
    rel_jitter: float
    dt_lag1_autocorr: float
    dt_min_s: float
    dt_max_s: float
    dt_quantile_levels: list[float]
    dt_quantiles_s: list[float]
    quantiles_exact: bool
    gap_threshold_s: float
    dt_grid_s: float
    long_dt_mean_s: float
    long_dt_offgrid: float
    n_waits: int
    n_gaps: int
    longest_gap_s: float
    missing_time_s: float
    missing_samples: int
    n_burst_intervals: int
    n_bursts: int
    longest_burst_samples: int
    n_duplicates: int
    n_out_of_order: int
    largest_backstep_s: float
    defects: list[str]
    time_base: str

@type_check_only
class ResampleReportOut(TypedDict):
    n_in: int
    n_out: int
    n_segments: int
    duplicates_dropped: int
    duplicates_merged: int
    out_of_order_dropped: int
    out_of_order_splits: int
    gaps_filled: int
    filled_time_s: float
    gaps_split: int
    split_time_s: float
    discarded_time_s: float
    increments_replaced: int
    repeated_payloads: int
    bridge_var_s: float
    white_psd: list[float]

@type_check_only
class ResampleOut(TypedDict):
    values: _F64
    segment_starts: _U64
    report: ResampleReportOut

@type_check_only
class ChannelOut(TypedDict):
    id: int
    topic: str
    schema_name: str
    schema_encoding: str
    message_encoding: str
    message_count: int
    is_imu: bool

@type_check_only
class CatalogOut(TypedDict):
    path: str
    file_bytes: int
    channels: list[ChannelOut]
    indexed: bool
    n_chunks: int
    compressions: dict[str, int]
    log_time_range_ns: tuple[int, int]
    truncated: str | None
    summary_note: str | None
    files: list[SplitFileOut]  # a split recording (directory), in order; empty for one file
    file_order: str | None

@type_check_only
class SplitFileOut(TypedDict):
    path: str
    file_bytes: int
    log_time_range_ns: tuple[int, int]

@type_check_only
class StampsOut(TypedDict):
    n: int
    first_ns: int
    last_ns: int
    duration_s: float
    mean_rate_hz: float
    median_dt_ns: int
    min_dt_ns: int | None
    max_dt_ns: int | None
    n_backwards: int
    n_duplicates: int
    n_gaps: int

@type_check_only
class McapStampsOut(StampsOut):
    topic: str

@type_check_only
class McapSamplesOut(TypedDict):
    topic: str
    t_ns: npt.NDArray[np.int64]
    data: _F64  # (N, 6)
    catalog: CatalogOut

@type_check_only
class RepairOut(TypedDict):
    mode: str
    action: str
    head_samples: int
    head: TimingReportOut
    rate_discrepancy_ppm: float
    sorted_in_chunk: int
    resample: ResampleReportOut | None

@type_check_only
class StillMovingOut(TypedDict):
    start_s: float
    end_s: float
    motion: str  # "rotation" | "acceleration" | "both"
    peak_rotation: float
    peak_accel: float

@type_check_only
class StillOptionsOut(TypedDict):
    window_s: float
    min_window_samples: int
    gyro_mean_limit: float
    accel_mean_limit: float
    spread_factor: float
    gyro_density_limit: float
    accel_density_limit: float
    gyro_floor_density: float
    accel_floor_density: float
    gravity_window_tol: float
    gravity_unit_tol: float
    gyro_bias_deg_hint: float
    gyro_density_deg_hint: float

@type_check_only
class WarmupOut(TypedDict):
    meaning: str
    found: bool
    p_value: float
    z_max: float
    arc_length: float
    amplitude: float
    amplitude_sigma: float
    time_constant_s: float
    time_constant_sigma_s: float
    settled_bias: float
    settled_bias_sigma: float
    floor: float
    settle_s: float
    settle_sigma_s: float
    settle_fraction_s: float
    settle_fraction: float
    at_grid_edge: bool
    too_slow: bool
    t_min_s: float
    t_max_s: float
    window_s: float
    window_samples: int
    window_start_s: _F64
    window_mean: _F64
    fitted: _F64

@type_check_only
class StillOut(TypedDict):
    still: bool
    window_s: float
    fs: float
    duration_s: float
    n_windows: int
    window_start_s: _F64
    window_moving: npt.NDArray[np.bool_]
    window_gyro_dev: _F64
    window_accel_dev: _F64
    window_gyro_std: _F64
    window_accel_std: _F64
    window_gravity: _F64
    moving: list[StillMovingOut]
    longest_still: tuple[float, float] | None
    moving_fraction: float
    gyro_bias: list[float]
    gyro_typical_std: float
    accel_typical_std: float
    gravity_magnitude: float
    accel_unit: str
    gyro_density: float
    gyro_looks_deg: bool
    has_gyro: bool
    has_accel: bool
    options: StillOptionsOut

@type_check_only
class StreamOut(OadevOut):
    topic: str
    fs: float
    stamps: StampsOut
    state_bytes: int
    repair_state_bytes: int
    timing: NotRequired[TimingReportOut]
    repair: NotRequired[RepairOut]
    catalog: CatalogOut
    still: StillOut | str  # the still check of the pass, or why it failed
    psd: NotRequired[WelchOut | str]  # with psd=: the Welch PSD of the pass, or why it failed
    blocks: NotRequired[BlocksOut]  # with block_means=: block means of the analysed samples
    after: NotRequired[AfterOut | AfterErrorOut]  # with after_half=: the second half's OADEV

@type_check_only
class AfterOut(OadevOut):
    start: int  # index of the first analysed sample of the half

@type_check_only
class AfterErrorOut(TypedDict):
    start: int
    error: str  # why the half's OADEV could not be computed

@type_check_only
class BlocksOut(TypedDict):
    block: int
    means: _F64  # (6, n_blocks)
    left_out: int

@type_check_only
class StrapdownOut(TypedDict):
    starts: _U64
    attitude: _F64  # (windows, outputs, 3)
    velocity: _F64
    position: _F64

@type_check_only
class DriftCompareOut(TypedDict):
    fails: list[tuple[str, float, float, str]]  # (channel, t_start_s, t_end_s, "under" | "over")
    fail_fraction: float
    explanations: list[tuple[str, float, float, float]]  # (term, amplitude, chi2 before, after)
    fail_fraction_after: float

@type_check_only
class FitTermOut(TypedDict):
    name: str
    value: float
    sigma: float
    theta: float
    theta_sigma: float
    theta2: float
    theta2_sigma: float
    at_zero: bool

@type_check_only
class OverboundOut(TypedDict):
    white: float
    rrw: float
    binding: list[int]
    binding_terms: list[str | None]
    upper: npt.NDArray[np.float64]
    n_used: int
    white_at_floor: bool
    rrw_at_floor: bool

@type_check_only
class FitOut(TypedDict):
    terms: list[FitTermOut]
    chi2: float
    n_used: int
    n_nonfinite: int
    n_outside: int
    n_params: int
    edf_known: bool
    inflation: float
    n_eff: float
    scale: float
    iterations: int

@type_check_only
class RangeOut(TypedDict):
    first: int
    last: int
    tau_lo: float
    tau_hi: float
    sign: int
    max_abs: float
    significant: bool

@type_check_only
class ComparisonOut(TypedDict):
    residual: _F64
    edf: _F64
    model_avar: _F64
    ranges: list[RangeOut]
    n_used: int
    n_nonfinite: int
    n_outside: int
    n_low_edf: int
    n_model_zero: int
    chi2: float
    n_eff: float
    chi2_eff: float
    n_params: int
    dof_eff: float
    p_value: float
    ic: float
    range_threshold: float
    consistent: bool

@type_check_only
class RankedOut(TypedDict):
    index: int
    delta_ic: float
    explains: tuple[float, float] | None
    significant: bool

@type_check_only
class RankOut(TypedDict):
    base: ComparisonOut
    candidates: list[ComparisonOut]
    ranked: list[RankedOut]
    verdict: str

@type_check_only
class CandidateOut(TypedDict):
    name: str
    change: Literal["add", "refine"]
    terms: list[str]
    fit: FitOut
    comparison: ComparisonOut
    meaning: str

@type_check_only
class SuggestOut(TypedDict):
    base_fit: FitOut
    base: ComparisonOut
    candidates: list[CandidateOut]  # in the order of the changes; `ranked` indexes them
    ranked: list[RankedOut]
    verdict: str
    n_failed: int
    checks: list[CheckOut]

@type_check_only
class CheckOut(TypedDict):
    curve: int  # index into `checks`
    candidate: int  # index into `candidates`
    delta_ic: float
    response: str  # "hvar" | "mvar" | "tvar"
    name: str
    outcome: str  # "confirmed" | "vetoed" | "preferred" | "promoted"
    comparison: ComparisonOut
    anchored_k: float  # K read on the HDEV curve (ramp added to rrw, docs/theory.md §18.14), else NaN
    anchored_delta_ic: float  # the Allan curve's ΔIC of the ramp at that K, else NaN

@type_check_only
class ParamEntry(TypedDict):
    key: str
    symbol: str
    unit_rule: str
    slot: Literal["value", "theta", "theta2"]

@type_check_only
class TermEntry(TypedDict):
    name: str
    params: list[ParamEntry]
    default: bool
    spectrum: Literal["density", "line", "not_stationary"]
    psd: str
    drift_law: str
    drift_label: str
    meaning: str
    suggestion: str

@type_check_only
class ShortTauOut(TypedDict):
    avar: _F64  # (k, n_tau)
    ci_low: NotRequired[_F64]
    ci_high: NotRequired[_F64]
    added: _F64  # (n_tau, k)

__version__: str
TOTALS_LINES_FROM_M: int
THEO_FAST_FROM: int

class AllanError(ValueError): ...

def oadev(
    data: npt.NDArray[np.float64] | npt.NDArray[np.float32] | list[npt.NDArray[np.float64]],
    fs: float,
    *,
    estimator: str,
    kind: str,
    convention: str,
    taus_name: str | None,
    n_taus: int,
    taus: list[float] | None,
    stop_ratio: float,
    confidence: float | None = None,
    theo_bias: str = "noise",
) -> OadevOut: ...
def family_sizes(
    estimator: str, n_rate_samples: int, fs: float, *, taus_name: str, n_taus: int, stop_ratio: float
) -> list[int]: ...
def theobr_check(n_rate_samples: int) -> None: ...

@type_check_only
class PartialOut(TypedDict):
    ms: list[int]
    sums: _F64  # (k, n_m, 2): Neumaier (sum, carried error)
    n_terms: list[int]
    chunk_sum: NotRequired[_F64]  # (k, 2), near partials only
    noise: NotRequired[_F64]  # (k, n_octaves, 24), near partials only: octave statistics

def partial_plan(
    n: int,
    fs: float,
    *,
    convention: str,
    taus_name: str | None,
    n_taus: int,
    taus: list[float] | None,
    stop_ratio: float,
) -> list[int]: ...
def partial_means(chunk: npt.NDArray[np.float64] | npt.NDArray[np.float32]) -> list[float]: ...

_Item = tuple[int, int, int, tuple[int, int, int]]

@type_check_only
class ChunkPlanOut(TypedDict):
    near_last: list[int]
    near: list[list[_Item]]
    far: list[tuple[list[int], list[_Item]]]
    far_reads: int
    n_octaves: int

def partial_chunk_plan(
    bounds: list[tuple[int, int]], n_total: int, ms: list[int], *, convention: str, halo_rows: int
) -> ChunkPlanOut: ...
def partial_near(
    pieces: list[npt.NDArray[np.float64]] | list[npt.NDArray[np.float32]],
    start: int,
    items: list[_Item],
    *,
    mu: list[float],
    n_octaves: int,
) -> PartialOut: ...
def partial_offsets(chunk_sums: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def partial_far(
    sources: list[tuple[int, npt.NDArray[np.float64], npt.NDArray[np.float64] | npt.NDArray[np.float32]]],
    items: list[_Item],
    *,
    mu: list[float],
) -> PartialOut: ...
def partial_finish(
    parts: list[PartialOut],
    ms: list[int],
    k: int,
    fs: float,
    n_total: int,
    *,
    convention: str,
    confidence: float | None = None,
    noise: list[npt.NDArray[np.float64]] | None = None,
) -> OadevOut: ...
def model_avar(
    terms: list[tuple[str, float, float, float]], tau: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def white_level(
    params: dict[str, float], sigmas: dict[str, float], tau_lo: float, tau_hi: float
) -> WhiteLevelOut: ...
def welch_psd(
    data: npt.NDArray[np.float64] | npt.NDArray[np.float32],
    fs: float,
    *,
    nperseg: int | None,
    noverlap: int | None,
    window: str,
    confidence: float,
) -> WelchOut: ...
def find_lines(
    x: npt.NDArray[np.float64],
    fs: float,
    density: npt.NDArray[np.float64],
    *,
    nperseg: int,
    noverlap: int,
    window: str,
    false_alarm: float,
    min_coherence: float,
    min_snr: float,
    min_power_ratio: float,
    max_harmonic: int,
) -> list[LineOut]: ...
def remove_lines(
    x: npt.NDArray[np.float64],
    fs: float,
    lines: list[tuple[float, float, float, float, int, bool]],
    *,
    block_s: float | None = None,
) -> RemovalOut: ...
def sampling_chain(
    x: npt.NDArray[np.float64], fs: float, *, max_lag: int = 3, block: int = 4096
) -> SamplingChainOut: ...
def psd_band_means(
    density: npt.NDArray[np.float64], fs: float, *, nperseg: int, per_decade: int
) -> BandMeansOut: ...
def psd_bands(
    density: npt.NDArray[np.float64],
    n_samples: int,
    fs: float,
    *,
    nperseg: int,
    noverlap: int,
    window: str,
    per_decade: int,
    confidence: float,
) -> BandsOut: ...

@type_check_only
class BumpOut(TypedDict):
    freq_hz: float
    low_hz: float
    high_hz: float
    peak_ratio: float
    power: float

def find_bumps(
    freq: npt.NDArray[np.float64],
    density: npt.NDArray[np.float64],
    edf: npt.NDArray[np.float64],
    *,
    fs: float,
    resolution_hz: float,
    lines_hz: list[float],
    false_alarm: float,
    min_ratio: float,
    min_hz: float,
    near_hz: list[tuple[float, float]] | None = None,
) -> list[BumpOut]: ...

@type_check_only
class PsdRangeOut(TypedDict):
    low_hz: float
    high_hz: float
    ratio: float
    z: float

@type_check_only
class PsdMisfitOut(TypedDict):
    threshold: float
    z: npt.NDArray[np.float64]
    chi2: float
    n: int
    ranges: list[PsdRangeOut]

def psd_misfit(
    freq: npt.NDArray[np.float64],
    measured: npt.NDArray[np.float64],
    expected: npt.NDArray[np.float64],
    edf: npt.NDArray[np.float64],
    *,
    min_hz: float,
) -> PsdMisfitOut: ...
def model_psd(
    terms: list[tuple[str, float, float, float]], freq: npt.NDArray[np.float64], fs: float
) -> npt.NDArray[np.float64]: ...
def model_lines(terms: list[tuple[str, float, float, float]]) -> list[tuple[float, float]]: ...
def model_welch(
    terms: list[tuple[str, float, float, float]],
    fs: float,
    *,
    nperseg: int,
    noverlap: int,
    window: str,
) -> npt.NDArray[np.float64]: ...
def fit_curve(
    tau: npt.NDArray[np.float64],
    avar: npt.NDArray[np.float64],
    *,
    terms: list[str],
    n_rate_samples: int | None,
    fs: float | None,
    tau_min: float,
    tau_max: float,
    start: list[tuple[str, float, float, float]],
    estimators: list[str] = ...,
) -> FitOut: ...
def model_response(
    terms: list[tuple[str, float, float, float]],
    tau: npt.NDArray[np.float64],
    *,
    estimator: str,
    fs: float,
    n_rate_samples: int,
) -> npt.NDArray[np.float64]: ...

@type_check_only
class MergedOut(TypedDict):
    tau: _F64
    avar: _F64
    estimators: list[str]
    from_tau: float
    n_replaced: int
    n_added: int

def merge_long_tau(
    tau: npt.NDArray[np.float64],
    avar: npt.NDArray[np.float64],
    edf: npt.NDArray[np.float64],
    *,
    long_tau: npt.NDArray[np.float64],
    long_avar: npt.NDArray[np.float64],
    long_edf: npt.NDArray[np.float64],
    estimator: str,
) -> MergedOut: ...
def overbound_curve(
    tau: npt.NDArray[np.float64],
    avar: npt.NDArray[np.float64],
    edf: npt.NDArray[np.float64],
    *,
    reference: list[tuple[str, float, float, float]],
    reference_nk: tuple[float, float],
    confidence: float,
    min_edf: float,
    tau_min: float,
    tau_max: float,
) -> OverboundOut: ...
def cover_lp(
    p: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    u: npt.NDArray[np.float64],
    *,
    wa: float | None,
    wb: float | None,
) -> tuple[float, float]: ...
def tightest_cover_lp(
    p: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    c: npt.NDArray[np.float64],
    u: npt.NDArray[np.float64],
) -> tuple[float, float, float]: ...
def record_length(
    terms: list[tuple[str, float, float, float]],
    kinds: list[str],
    *,
    fs: float,
    n_samples: int,
    n_taus: int,
    target: float,
) -> list[tuple[str, float, float]]: ...
def simulate(
    axes: list[tuple[list[tuple[str, float, float, float]], float]], fs: float, n: int, seed: int
) -> npt.NDArray[np.float64]: ...
def check_timing(
    t: npt.NDArray[np.float64] | npt.NDArray[np.int64],
    *,
    unit: str,
    nominal_fs: float | None,
    gap_factor: float,
    burst_factor: float,
) -> TimingReportOut: ...
def resample(
    t: npt.NDArray[np.float64] | npt.NDArray[np.int64],
    samples: npt.NDArray[np.float64],
    *,
    dt: npt.NDArray[np.float64] | None,
    unit: str,
    fs: float,
    input_dt: float,
    sampling: str,
    time_base: str,
    gap_threshold: float,
    split_gap: float,
    duplicates: str,
    out_of_order: str,
) -> ResampleOut: ...
def mcap_temperature(path: str, *, imu_topic: str, time: str) -> TemperatureOut | None: ...
def channel_onto_samples(
    stamps_ns: npt.NDArray[np.int64], values: _F64, t_ns: npt.NDArray[np.int64]
) -> OnSamplesOut: ...
def mcap_catalog(path: str) -> CatalogOut: ...
@overload
def mcap_read(
    path: str,
    *,
    topic: str | None,
    time: str,
    output: Literal["samples"] = "samples",
    progress: Callable[[int, int], None] | None = None,
) -> McapSamplesOut: ...
@overload
def mcap_read(
    path: str,
    *,
    topic: str | None,
    time: str,
    output: Literal["stamps"],
    progress: Callable[[int, int], None] | None = None,
) -> McapStampsOut: ...
def mcap_stream_oadev(
    path: str,
    *,
    topic: str | None,
    time: str,
    taus_name: str,
    n_taus: int,
    stop_ratio: float,
    confidence: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    repair: str = "auto",
    head: int = 65536,
    sampling: str = "average",
    window: tuple[int, int, int] | None = None,
    psd: float | None = None,
    block_means: int | None = None,
    after_half: bool = False,
) -> StreamOut: ...
def repair_action(mode: str, has_defects: bool, time_base: str) -> str: ...
def effect_meaning(name: str, t_s: float, has_temperature: bool = False) -> tuple[str, str]: ...
def stationarity(
    y: npt.NDArray[np.float64],
    fs: float,
    *,
    n_segments: int = 3,
    segment_len: int | None = None,
    test_stop_ratio: float = 8.0,
    confidence: float = 0.683,
    alpha: float = 0.01,
    window: int | None = None,
    step: int | None = None,
    dynamic_stop_ratio: float = 4.0,
    bias_window: int | None = None,
    min_segment: int | None = None,
    max_steps: int = 5,
) -> StationarityOut: ...
def still_check(
    t_ns: npt.NDArray[np.int64],
    data: npt.NDArray[np.float64],
    *,
    has_gyro: bool = True,
    has_accel: bool = True,
    window_s: float = 1.0,
) -> StillOut: ...
def warmup_fit(
    x: npt.NDArray[np.float64],
    fs: float,
    white: float,
    flicker: float,
    rrw: float,
    *,
    n_windows: int = 240,
    alpha: float = 0.01,
    t_min_windows: float = 1.0,
    t_min_s: float = 10.0,
    t_max_fraction: float = 0.25,
    n_grid: int = 96,
    settle_fraction: float = 0.01,
    direct: bool = False,
    unit: str = "",
) -> WarmupOut: ...
def render_figure(spec_json: str, path: str, font: str | None = None) -> None: ...
def strapdown_windows(
    gyro: npt.NDArray[np.float64] | None,
    accel: npt.NDArray[np.float64],
    fs: float,
    *,
    n_window: int,
    n_calibration: int,
    stride: int,
    gravity: float,
    mode: str,
    outputs: list[int],
) -> StrapdownOut: ...

@type_check_only
class CurveIn(TypedDict):
    tau: _F64
    avar: _F64
    n_rate_samples: int | None
    fs: float | None
    tau_min: float
    tau_max: float
    estimators: NotRequired[list[str]]  # none (OADEV), one, or one per point

def rank_curve(
    curve: CurveIn,
    *,
    base: tuple[list[tuple[str, float, float, float]], int],
    candidates: list[tuple[list[tuple[str, float, float, float]], int]],
) -> RankOut: ...
def diagnose_constants() -> tuple[float, float, float, float, float]: ...
def effect_avar(
    curve: CurveIn,
    *,
    kind: str,  # "warm-up transient" | "noise-level step" | "bias step" | "temperature-driven bias"
    params: list[float],  # [A, T] | [t, ratio, N] | [t, size] | []
    signal: _F64 | None = None,  # the thermal bias at every sample
) -> _F64: ...

@type_check_only
class EffectIn(TypedDict):
    kind: str
    avar: _F64
    n_params: int
    when_s: float

@type_check_only
class EffectOut(TypedDict, total=False):
    kind: str
    fix: str
    fit: FitOut
    comparison: ComparisonOut
    error: str | None

@type_check_only
class EffectRankingOut(TypedDict):
    base_fit: FitOut
    base: ComparisonOut
    effects: list[EffectOut]
    ranked: list[RankedOut]
    verdict: str

def effect_ranking(
    curve: CurveIn,
    *,
    base_terms: list[tuple[str, float, float, float]],
    effects: list[EffectIn],
) -> EffectRankingOut: ...

@type_check_only
class DriftModelIn(TypedDict):
    accel_params: dict[str, float]
    gyro_params: dict[str, float]
    g: float
    calibration_s: float | None
    accel_bias: float
    gyro_bias: float

def drift_channels(model: DriftModelIn, t: _F64) -> dict[str, list[tuple[str, _F64, bool]]]: ...
def drift_time_to(model: DriftModelIn, *, limits: dict[str, float], k_sigma: float) -> dict[str, float]: ...
def drift_compare(
    model: DriftModelIn,
    *,
    t: _F64,
    velocity: tuple[_F64, _F64],
    position: tuple[_F64, _F64],
    attitude: tuple[_F64, _F64] | None,
    n_windows: int,
    n_eff: float,
    t_min: float,
    max_terms: int,
    band: tuple[float, float],
) -> DriftCompareOut: ...
def suggest_curve(
    curve: CurveIn,
    *,
    base: list[str],
    increments: bool = False,
    base_terms: list[tuple[str, float, float, float]] | None = None,
    peaks_hz: list[float] = ...,
    uncorrelated: bool = False,
    checks: list[CurveIn] = ...,
    lines_hz: list[float] | None = None,
) -> SuggestOut: ...

@type_check_only
class LeftOutOut(TypedDict):
    term: str
    reason: str  # "too_few_octaves" | "not_reached"
    record_needed_s: float
    tau_needed_s: float

@type_check_only
class PlanOut(TypedDict):
    fit: list[str]
    left_out: list[LeftOutOut]
    n_eff: float
    record_s: float

def plan_terms(curve: CurveIn, *, base: list[str]) -> PlanOut: ...
def suggest_needs(n_eff: float, n_params: int, record: float) -> float | None: ...
def not_reached_terms(
    tau: list[float],
    *,
    terms: list[tuple[str, float, float, float]],
    sigmas: list[float],
    at_zero: list[bool],
    record: float,
) -> list[LeftOutOut]: ...
def term_registry() -> list[TermEntry]: ...
def theo_uncorrected(
    tau: _F64,
    avar: _F64,
    alpha: list[int],
    *,
    estimator: str,
    fs: float,
    n_rate_samples: int,
    kappa: float | None = None,
) -> _F64: ...
def param_unit(key: str, unit: str) -> str: ...
def term_meaning(name: str, params: dict[str, float], sigmas: dict[str, float], fs: float) -> str: ...
def corner_frequency(tc: float, tc_sigma: float) -> tuple[float, float]: ...
def chi2_quantile(p: float, nu: float) -> float: ...
def family_edf(estimator: str, alpha: int, n_rate_samples: int, m: int) -> float: ...
def short_tau_correction(
    tau: npt.NDArray[np.float64],
    avar: npt.NDArray[np.float64],
    ci_low: npt.NDArray[np.float64] | None,
    ci_high: npt.NDArray[np.float64] | None,
    *,
    bridge_var_s: float,
    white_psd: list[float],
    sampling: str,
    time_base: str,
) -> ShortTauOut | None: ...
def thermal_fit(
    t_s: _F64,
    temperature: _F64,
    data: _F64,
    *,
    degree: int = 3,
    auto_degree: bool = True,
    block_s: float = 0.0,
    t_ref: float = ...,
    slope_window_s: float = 30.0,
    alpha: float = 1e-3,
) -> ThermalFitOut: ...
def thermal_compensate(
    data: _F64,
    temperature: _F64,
    polys: list[tuple[float, float, float, list[float]]],
    *,
    sign: float = 1.0,
) -> _F64: ...
def temperature_meaning(
    axis: str, span: float, unit: str, t_lo: float, t_hi: float, p_value: float, collinear: bool
) -> str: ...

@type_check_only
class FleetSpreadOut(TypedDict):
    median: float
    mad: float
    robust_sigma: float
    n: int
    z: list[float]
    threshold: float

def fleet_spread(values: list[float], stderr: list[float]) -> FleetSpreadOut: ...
