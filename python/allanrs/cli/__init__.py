"""``allanrs-cli``: IMU noise analysis from the command line.

``allanrs-cli info FILE`` and ``allanrs-cli analyze FILE | --example``.
Exit codes: 0 success, 1 data or format error (one-line message) or, with ``analyze --strict``, a
problem of the run (outputs written and marked), 2 usage error, 130 interrupted.

This module only parses the arguments; the stages live in :mod:`allanrs.cli.stages`. For an MCAP
file, ``analyze`` starts the streaming pass (Rust, on a thread) before it imports numpy and the
analysis modules, so that start-up and reading overlap.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from .._core import AllanError, __version__
from ..io.early import WARMUP_BLOCKS, EarlyStream, stream_arguments
from ..io.files import file_format
from .messages import UsageError, cli_words, error_text
from .options import (
    check_file_options,
    columns_option,
    estimators_option,
    format_option,
    horizon_option,
    sample_rate_option,
    terms_option,
    trim_option,
    workers_option,
)

GRIDS = ("log", "octave", "decade", "all")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit 2) in the CLI's words."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {cli_words(message)} (see {self.prog} --help)\n")


def _parse_taus(spec: str) -> tuple[str, int]:
    """``log:100`` → ("log", 100); ``octave`` → ("octave", 100)."""
    name, _, n = spec.partition(":")
    if name not in GRIDS:
        raise argparse.ArgumentTypeError(f"--taus must be log[:N], octave, decade or all, got {spec!r}")
    try:
        k = int(n) if n else 100
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--taus log:N needs an integer N, got {n!r}") from exc
    if k < 1:
        raise argparse.ArgumentTypeError(f"--taus log:N needs N >= 1, got {k}")
    return name, k


def _info(args: argparse.Namespace) -> int:
    from . import stages

    return stages.info(args)


def _analyze(args: argparse.Namespace) -> int:
    files = args.file if isinstance(args.file, list) else [] if args.file is None else [args.file]
    if args.example and files:
        raise UsageError("give either a FILE or --example")
    if len(files) > 1 or (files and _expands(files[0])):  # a fleet (allanrs.cli.fleet)
        from ..fleet import fleet_units

        return fleet_main(args, fleet_units(files, args.topic))
    if args.workers is not None or args.scheduler is not None:
        raise UsageError("--workers and --scheduler are for several recordings (a fleet)")
    args.file = files[0] if files else None
    if args.example == (args.file is not None):
        raise UsageError("give either a FILE or --example")
    if args.example and (args.fs is not None or args.columns is not None or args.topic is not None):
        raise UsageError("--fs, --columns and --topic are for a FILE, not --example")
    if args.remove_lines and getattr(args, "no_psd", False):
        raise UsageError("--remove-lines needs the spectrum that finds the lines; drop --no-psd")
    early = None
    estimators = getattr(args, "estimator", ())
    theo_bias = getattr(args, "theo_bias", "noise")
    if theo_bias != "noise" and not {"theo1", "theoh"} & set(estimators):
        raise UsageError("--theo-bias is the bias removal of Theo1/TheoH: add --estimator theo1 or theoh")
    streamable = not args.in_memory and not args.units and not args.remove_lines and not estimators
    if estimators and args.file is not None and file_format(args.file) == "mcap" and not args.in_memory:
        print("--estimator: reading the MCAP file in memory (the estimator family needs every sample)")
    if args.file is not None:
        check_file_options(args)
    if estimators and args.file is not None:  # a too slow statistic is refused before reading
        from .estimators_stage import refuse_before_reading

        refuse_before_reading(args.file, args.topic, estimators, args.taus, theo_bias)
    if args.file is not None and file_format(args.file) == "mcap" and streamable:
        name, n_taus = args.taus
        kw = stream_arguments(
            args.topic,
            args.time,
            name,
            n_taus,
            repair=args.repair,
            psd=None if getattr(args, "no_psd", False) else 0.683,
            block_means=WARMUP_BLOCKS,
            after_half=args.trim != "none",
        )
        early = EarlyStream(args.file, kw, progress=not args.quiet)
    try:
        from . import stages

        return stages.analyze(args, early)
    finally:
        if early is not None:
            early.cancel()


def _expands(path: str) -> bool:
    """A folder of recordings (not one split rosbag2 recording): a fleet. A folder without any
    is left to the single analysis, which says it is not a recording."""
    if not os.path.isdir(path):
        return False
    from ..fleet.units import is_split_bag, recordings

    if is_split_bag(Path(path)):
        return False
    try:
        return bool(recordings([path]))
    except AllanError:  # no recording in it
        return False


def fleet_main(args: argparse.Namespace, units: list[Any]) -> int:
    """Several recordings: :func:`allanrs.cli.fleet.fleet_command`."""
    if args.workers is not None and args.scheduler is not None:
        raise UsageError("give --workers or --scheduler, not both")
    from .fleet import fleet_command

    return fleet_command(args, units)


# ---------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and docs)."""

    def common_flags(suppress: bool) -> _Parser:
        c = _Parser(add_help=False)
        kw: dict[str, Any] = {"default": argparse.SUPPRESS} if suppress else {}
        c.add_argument("--debug", action="store_true", help="show tracebacks on errors", **kw)
        c.add_argument("-q", "--quiet", action="store_true", help="no progress bar", **kw)
        return c

    common, sub_common = common_flags(False), common_flags(True)
    reading = _Parser(add_help=False)
    reading.add_argument(
        "--topic", help="MCAP IMU topic (default: the only one); ULog: sensor_combined, sensor_gyro[:i]"
    )
    reading.add_argument(
        "--time",
        choices=("header", "log"),
        default="header",
        help="MCAP sample times: header.stamp (default) or MCAP log time",
    )
    reading.add_argument(
        "--columns",
        type=columns_option,
        help="CSV columns when the header is not recognised or absent: 7 entries time,gx,gy,gz,ax,ay,az, "
        "each a column name or 0-based index, or none for one the file does not have (no time: give --fs; "
        "no gyro or no accel: the other sensor's three axes are analysed), e.g. none,0,1,2,none,none,none",
    )
    reading.add_argument(
        "--fs",
        type=sample_rate_option,
        help="sample rate in Hz for inputs without sample times (CSV without a time column, NPY (N,6), "
        "NPZ without t_ns/t_s); sample i is at i/fs",
    )
    p = _Parser(
        prog="allanrs-cli",
        description="IMU noise analysis with allanrs: overlapping Allan deviation, Kalibr imu.yaml.",
        epilog="Exit codes: 0 success, 1 data or format error (or a problem with analyze --strict), "
        "2 usage error, 130 interrupted, "
        "141 output pipe closed.",
        parents=[common],
    )
    p.add_argument("--version", action="version", version=f"allanrs {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    i = sub.add_parser(
        "info",
        parents=[sub_common, reading],
        help="topics, counts, rate, duration, timing of a recording",
        description="Describe a recording: topics with schema and message counts, rate, duration, timing.",
    )
    i.add_argument("file", help="recording (.mcap, .ulg, .csv, .csv.gz, .npy, .npz)")
    i.set_defaults(func=_info)
    a = sub.add_parser(
        "analyze",
        parents=[sub_common, reading],
        help="Allan deviation and Kalibr noise model of a recording",
        description="Six-axis overlapping Allan deviation of a static recording (or of --example); "
        "writes allan.png, allan.csv, result.json and imu.yaml.",
    )
    a.add_argument(
        "file",
        nargs="*",
        help="recording to analyse (.mcap, .ulg, .csv, .csv.gz, .npy, .npz); several, or a folder of them, "
        "are a fleet: each IMU analysed into OUT/<unit>/, then OUT/fleet_summary.csv and .json",
    )
    a.add_argument("--example", action="store_true", help="analyse an embedded synthetic six-axis recording")
    a.add_argument("--out", default=".", help="output directory (default: current directory)")
    a.add_argument(
        "--taus",
        type=_parse_taus,
        default=("log", 100),
        help="τ grid: log[:N] (default log:100), octave, decade, all",
    )
    a.add_argument(
        "--terms",
        default="auto",
        type=terms_option,
        help="noise terms to fit: auto or e.g. white,flicker,rrw (needs the fit stage)",
    )
    a.add_argument(
        "--increments",
        action="store_true",
        help="the samples are an integrated output (delta angle / delta velocity per interval, as "
        "rates): the diagnosis may then add angle/velocity quantization, which it never proposes "
        "for a sensor's rate output",
    )
    a.add_argument(
        "--allow-truncated",
        action="store_true",
        help="analyse the complete messages of a truncated MCAP or ULog file (default: a truncated file "
        "is an error)",
    )
    a.add_argument(
        "--in-memory", action="store_true", help="MCAP: read all samples into memory instead of streaming"
    )
    a.add_argument(
        "--repair",
        choices=("auto", "none", "resample"),
        default="auto",
        help="timing repair (docs/theory.md §5.3). auto (default): a clean periodic clock is used as it is, "
        "real interval variation (jitter, bursts, skew) is resampled on the timestamps, a uniform "
        "clock with noisy stamps, gaps or duplicates goes on index time; gaps longer than 4 periods "
        "split the record, shorter ones are filled, repeated stamps merged. none: check only. "
        "resample: always resample. Streaming decides from the first 65536 samples",
    )
    a.add_argument(
        "--no-plot", action="store_true", help="do not draw allan.png (the other outputs are written)"
    )
    a.add_argument(
        "--no-report",
        action="store_true",
        help="do not write report.html (the page that shows every output, self-contained)",
    )
    a.add_argument(
        "--no-psd",
        action="store_true",
        help="do not compute the power spectral density and spectral lines (result.json's psd is null). "
        "Weakens the diagnosis: without the spectrum's peaks it cannot tell a periodic line (sinusoid) "
        "from a resonance or narrowband bump, and a sinusoid or resonance it adds is reported as a problem",
    )
    a.add_argument(
        "--remove-lines",
        action="store_true",
        help="remove the spectral lines found on each axis before the fit (steady lines subtracted, "
        "wandering ones followed block by block; docs/theory.md §13.9); allan.png shows the ADEV before, "
        "dashed. Reads an MCAP file in memory (the lines need the samples)",
    )
    a.add_argument(
        "--trim",
        type=trim_option,
        default="auto",
        help="warm-up transient (docs/theory.md §14). auto (default): remove the settling time of the "
        "transient found (the longest over the axes); SECONDS: remove that many; none: fit the whole record "
        "(the transient is still reported). The samples removed are counted in every output",
    )
    a.add_argument("--timings", action="store_true", help="print the wall time of each stage")
    a.add_argument(
        "--strict",
        action="store_true",
        help="exit with code 1 when the run has any problem (the WARNING lines on stderr; rows filled, "
        "gaps split, motion cut away, an inconsistent final model, K not resolved, ...): the outputs are "
        "still written, complete and marked",
    )
    add_still_arguments(a)
    add_vio_arguments(a)
    add_fleet_arguments(a)
    a.add_argument(
        "--estimator",
        type=estimators_option,
        default=(),
        help="also compute these statistics of the family on the same samples and τ grid, e.g. "
        "oadev,hdev,mdev,totdev (also tdev, ohdev, mtotdev, ttotdev, htotdev, theo1, theoh; "
        "docs/theory.md §18): extra columns in allan.csv, result.json 'estimators', thin curves in "
        "allan.png (TDEV/TTOTDEV, in unit·s, are not drawn). An MCAP file is then read in memory",
    )
    a.add_argument(
        "--theo-bias",
        choices=("noise", "theobr"),
        default="noise",
        help="the bias removal of the theo1 and theoh curves of --estimator (docs/theory.md §18.6, "
        "§18.16). noise (default): Howe's factor for the noise type identified at each τ; theobr: "
        "ThêoBR, the record's own mean AVAR/Theo1 ratio (refused, before reading, where its "
        "computation would exceed three minutes: about 2·10^5 samples)",
    )
    a.set_defaults(func=_analyze)
    return p


def add_still_arguments(a: argparse.ArgumentParser) -> None:
    """``--still`` and ``--units`` of ``analyze`` (docs/theory.md §11)."""
    a.add_argument(
        "--still",
        choices=("check", "auto", "off"),
        default="check",
        help="still check (docs/theory.md §11). check (default): refuse a record in which the IMU moved; "
        "auto: analyse its longest still interval; off: skip the check",
    )
    a.add_argument(
        "--units",
        help="units of the input when not SI, e.g. accel=g,gyro=deg/s (accel: m/s^2, g, mg; "
        "gyro: rad/s, deg/s, mrad/s); converted to SI on reading. CSV, NPY, NPZ only (MCAP and ULog are SI "
        "by definition)",
    )


def add_fleet_arguments(a: argparse.ArgumentParser) -> None:
    """``--workers`` and ``--scheduler`` of ``analyze`` with several recordings (a fleet)."""
    a.add_argument(
        "--workers",
        type=workers_option,
        help="fleet: analyse the units on a local Dask cluster of N single-threaded worker processes "
        "(needs dask[distributed]); the results are those of the sequential run",
    )
    a.add_argument(
        "--scheduler", metavar="ADDRESS", help="fleet: analyse the units on the Dask cluster at ADDRESS"
    )


def add_vio_arguments(a: argparse.ArgumentParser) -> None:
    """``--format``, ``--config-model``, ``--horizon`` of ``analyze`` (docs/theory.md §17)."""
    a.add_argument(
        "--format",
        type=format_option,
        default=("kalibr",),
        help="noise files to write besides imu.yaml (best fit): all or a list of kalibr, "
        "kalibr-overbound (imu_overbound.yaml), openvins (kalibr_imu_chain.yaml), vins (vins_imu.yaml), "
        "orbslam3 (orbslam3_imu.yaml), px4 (px4_ekf2.params), each in its tool's units "
        "(docs/theory.md §17.2)",
    )
    a.add_argument(
        "--config-model",
        choices=("overbound", "best", "inflated"),
        default="overbound",
        help="which values the openvins, vins, orbslam3 and px4 files carry: overbound (default; the "
        "ADEV above the 95 %% upper confidence bound at every τ), best (the Kalibr best fit), or "
        "inflated (scaled to cover the measured strapdown drift)",
    )
    a.add_argument(
        "--horizon",
        type=horizon_option,
        default=(1.0, 30.0),
        help="T0,T1 seconds (default 1,30): the dead-reckoning times over which the measured "
        "inflation makes the two-term prediction cover the strapdown drift",
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``allanrs-cli``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        if args.debug:
            raise
        print("allanrs-cli: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout closed early (| head): nothing more to say
        sys.stdout = open(os.devnull, "w")  # the interpreter closes it at exit
        return 141
    except UsageError as exc:
        if args.debug:
            raise
        print(
            f"allanrs-cli {args.command}: error: {exc} (see allanrs-cli {args.command} --help)",
            file=sys.stderr,
        )
        return 2
    except (AllanError, OSError) as exc:
        if args.debug:
            raise
        print(f"allanrs-cli: error: {error_text(exc)}", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug: still one line, the traceback with --debug
        if args.debug:
            raise
        print(
            f"allanrs-cli: internal error: {type(exc).__name__}: {cli_words(str(exc))} "
            "(run with --debug for the traceback, and please report it)",
            file=sys.stderr,
        )
        return 1


def console() -> None:
    """The ``allanrs-cli`` console script: :func:`main`, then exit without interpreter teardown.

    Every output file is closed when :func:`main` returns; what finalisation would still do is
    free objects (module state of numpy and the analysis). stdout and stderr are flushed
    first; if that fails (a closed pipe) the normal exit path reports it.
    """
    # one BLAS thread: numpy's OpenBLAS workers otherwise spin for ~0.1 s after numpy's import,
    # on the cores the Rust pass is using (the analysis makes no BLAS call worth a thread)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    rc = main()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:
        sys.exit(rc)
    os._exit(rc)
