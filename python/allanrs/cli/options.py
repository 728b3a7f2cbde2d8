"""Checks of the command-line options: the ``type=`` functions of argparse (a bad value is a
usage error, exit 2) and what can be told from a FILE's name and first bytes before reading it."""

from __future__ import annotations

import argparse
import math

from .._core import AllanError
from ..io.columns import parse_columns
from ..io.files import SI_BY_DEFINITION, check_recording_file, file_format
from ..terms import check_terms
from .messages import UsageError, cli_words


def sample_rate_option(text: str) -> float:
    """``--fs``: a finite number > 0 (Hz)."""
    try:
        fs = float(text)
    except ValueError:
        fs = math.nan
    if not (math.isfinite(fs) and fs > 0):
        raise argparse.ArgumentTypeError(f"must be a finite sample rate > 0 Hz, got {text!r}")
    return fs


def workers_option(text: str) -> int:
    """``--workers``: an integer >= 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a number of worker processes >= 1, got {text!r}")
    return n


def columns_option(text: str) -> str:
    """``--columns``: seven entries (checked here; resolved against the file's header later)."""
    try:
        parse_columns(text)
    except AllanError as exc:
        msg = str(exc)
        msg = (
            msg.replace("`columns`: ", "", 1)
            if msg.startswith("`columns`: ")
            else msg.replace("`columns` ", "", 1)
        )
        raise argparse.ArgumentTypeError(cli_words(msg)) from exc
    return text


def terms_option(text: str) -> str:
    """``--terms``: auto or a comma-separated list of term names."""
    if text != "auto":
        try:
            check_terms([t.strip() for t in text.split(",") if t.strip()])
        except AllanError as exc:
            raise argparse.ArgumentTypeError(cli_words(str(exc).replace("`terms` ", "", 1))) from exc
    return text


def trim_option(text: str) -> str:
    """``--trim``: auto, none or a number of seconds >= 0."""
    t = text.strip().lower()
    if t in ("auto", "none"):
        return t
    try:
        s = float(t)
    except ValueError:
        s = math.nan
    if not (math.isfinite(s) and s >= 0):
        raise argparse.ArgumentTypeError(f"must be auto, none or a number of seconds >= 0, got {text!r}")
    return t


def check_file_options(args: argparse.Namespace) -> None:
    """What can be told from the file's name and first bytes, before it is read."""
    fmt = file_format(args.file)
    if fmt in ("mcap", "ulog") and args.fs is not None:
        raise UsageError(f"--fs is for files without sample times (CSV, NPY, NPZ); {args.file} has them")
    if fmt != "csv" and args.columns is not None:
        raise UsageError(f"--columns is for CSV files; {args.file} is {fmt}")
    if fmt in SI_BY_DEFINITION and getattr(args, "units", None):
        raise UsageError(
            f"--units is for CSV, NPY and NPZ files; {args.file} is {fmt}, whose units are SI by definition "
            f"({SI_BY_DEFINITION[fmt]})"
        )
    check_recording_file(args.file)


def format_option(text: str) -> tuple[str, ...]:
    """``--format``: ``all`` or a comma-separated list of the config formats."""
    from ..analysis.vio_configs import parse_formats

    try:
        return parse_formats(text)
    except AllanError as exc:
        raise argparse.ArgumentTypeError(cli_words(str(exc).replace("`format` ", "", 1))) from exc


def horizon_option(text: str) -> tuple[float, float]:
    """``--horizon``: ``T1`` (from 1 s) or ``T0,T1`` seconds, 0 < T0 < T1."""
    parts = [p.strip() for p in text.split(",")]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) == 1:
        vals = [min(1.0, vals[0] / 2), vals[0]]
    if len(vals) != 2 or not all(math.isfinite(v) for v in vals) or not 0 < vals[0] < vals[1]:
        raise argparse.ArgumentTypeError(f"must be T1 or T0,T1 seconds with 0 < T0 < T1, got {text!r}")
    return vals[0], vals[1]


def estimators_option(text: str) -> tuple[str, ...]:
    """``--estimator``: a comma-separated list of the estimator family (``oadev`` is the main curve)."""
    from ..estimate import FAMILY

    names = [t.strip().lower() for t in text.split(",") if t.strip()]
    known = ("oadev", *FAMILY)
    bad = [n for n in names if n not in known]
    if bad or not names:
        got = ", ".join(bad) if bad else repr(text)
        raise argparse.ArgumentTypeError(f"unknown estimator {got}; choose from {', '.join(known)}")
    return tuple(dict.fromkeys(names))
