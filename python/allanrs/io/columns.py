"""The ``columns`` argument of the CSV reader: which column is the time, the gyro, the accel.

Parsed without numpy (the command line checks ``--columns`` before it reads anything).
"""

from __future__ import annotations

from collections.abc import Sequence

from .._core import AllanError

#: the roles of the seven ``columns`` entries
ROLES = ("time", "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")


def parse_columns(columns: str | Sequence[str | int | None]) -> list[str | int | None]:
    """The seven ``columns`` entries: a name, a 0-based index (int or digits) or None (``none``,
    ``-`` or empty: a column the file does not have).

    >>> parse_columns("t,0,1,2,none,-,")
    ['t', 0, 1, 2, None, None, None]
    >>> parse_columns("t,gx")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    allanrs.AllanError: `columns` must name 7 columns (time, gx, gy, gz, ax, ay, az: each a column ...
    """
    raw = columns.split(",") if isinstance(columns, str) else list(columns)
    out: list[str | int | None] = []
    for c in raw:
        if c is None or (isinstance(c, str) and c.strip().lower() in ("-", "", "none")):
            out.append(None)
        elif isinstance(c, int) and not isinstance(c, bool):
            out.append(c)
        else:
            s = str(c).strip()
            out.append(int(s) if s.isdigit() else s)
    shown = ",".join("none" if c is None else str(c) for c in out)
    if len(out) != 7:
        raise AllanError(
            "`columns` must name 7 columns (time, gx, gy, gz, ax, ay, az: each a column name, 0-based "
            f"index or none), got {len(out)}: {shown}"
        )
    for sensor, part in (("gyro", out[1:4]), ("accel", out[4:7])):
        if any(c is None for c in part) and not all(c is None for c in part):
            raise AllanError(
                f"`columns`: the {sensor} needs all three axes or none (none,none,none), got {shown}"
            )
    if all(c is None for c in out[1:]):
        raise AllanError(f"`columns`: name the gyro or the accel columns (or both), got {shown}")
    if any(isinstance(c, int) and c < 0 for c in out):
        raise AllanError(f"`columns`: indices start at 0, got {shown}")
    for c in dict.fromkeys(c for c in out if c is not None):
        roles = [r for r, x in zip(ROLES, out, strict=True) if x == c]
        if len(roles) > 1:
            raise AllanError(repeated_column(c, roles, shown))
    return out


def repeated_column(column: str | int, roles: Sequence[str], shown: str) -> str:
    """The error for one column given for several roles (each axis needs its own column)."""
    return (
        f"`columns`: column {column} is given for {', '.join(roles)}; each of time, gx … az needs its own "
        f"column, got {shown}"
    )
