"""What a file is before its format is parsed: its format by name, and files that stand in for
a recording (a Git LFS pointer, an empty file). Imports no numpy (the CLI calls it first)."""

from __future__ import annotations

import os
from pathlib import Path

from .._core import AllanError

#: Formats by file name ending (lower case), longest first.
FORMATS: tuple[tuple[str, str], ...] = (
    (".csv.gz", "csv"),
    (".mcap", "mcap"),
    (".ulg", "ulog"),
    (".csv", "csv"),
    (".npy", "npy"),
    (".npz", "npz"),
)
ENDINGS = ", ".join(e for e, _ in sorted(FORMATS, key=lambda f: f[0] == ".csv.gz"))

#: Formats whose message definition fixes the units, with what fixes them: declared units
#: (``units`` of :func:`allanrs.io.read`, ``--units``) are refused for them.
SI_BY_DEFINITION: dict[str, str] = {
    "mcap": "ROS 2 sensor_msgs/msg/Imu is rad/s and m/s^2",
    "ulog": "PX4's sensor_combined, sensor_gyro and sensor_accel are rad/s and m/s^2",
}

LFS_MAGIC = b"version https://git-lfs."
NOT_A_BAG = (
    "is a directory, not a recording file (nor a split rosbag2 recording: no metadata.yaml, "
    "no .mcap file in it)"
)


def is_split_bag(path: str | Path) -> bool:
    """Whether ``path`` is a directory holding a rosbag2 recording split over MCAP files: a
    ``metadata.yaml`` or at least one ``.mcap`` file (read as one recording in the order of
    ``metadata.yaml``'s ``relative_file_paths``, else the natural sort of the names; docs/theory.md
    §12.4)."""
    p = Path(path)
    if not p.is_dir():
        return False
    return (p / "metadata.yaml").is_file() or any(
        f.suffix.lower() == ".mcap" and f.is_file() for f in p.iterdir()
    )


def file_format(path: str | Path) -> str:
    """The format of ``path`` by its name: ``mcap``, ``ulog``, ``csv`` (also ``.csv.gz``),
    ``npy`` or ``npz``; a directory of split MCAP files (:func:`is_split_bag`) is ``mcap``.

    >>> file_format("run1.CSV.gz"), file_format("bag.mcap")
    ('csv', 'mcap')
    >>> file_format("imu.txt")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    allanrs.AllanError: imu.txt: unknown file type; the name must end in .mcap, .ulg, .csv, ...
    """
    if is_split_bag(path):
        return "mcap"
    if Path(path).is_dir():
        raise AllanError(f"{path}: {NOT_A_BAG}")
    name = Path(path).name.lower()
    for ending, fmt in FORMATS:
        if name.endswith(ending):
            return fmt
    raise AllanError(f"{Path(path).name}: unknown file type; the name must end in {_or(ENDINGS)}")


def _or(endings: str) -> str:
    head, _, last = endings.rpartition(", ")
    return f"{head} or {last}" if head else last


def check_recording_file(path: str | Path) -> None:
    """Raise ``FileNotFoundError``/``IsADirectoryError`` for a path that is not a file, and an
    :class:`AllanError` for a file that cannot hold a recording: empty, or a Git LFS pointer
    (the small text file a clone without ``git lfs`` has in place of the data).

    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "bag.mcap")
    >>> with open(p, "w") as f:
    ...     _ = f.write("version https://git-lfs.github.com/spec/v1\\noid sha256:ab\\nsize 123456\\n")
    >>> check_recording_file(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    allanrs.AllanError: ...bag.mcap: a Git LFS pointer file (69 bytes) standing for 123456 bytes of ...
    """
    p = Path(path)
    if is_split_bag(p):
        return  # each file is checked by the reader (magic bytes, framing)
    if p.is_dir():
        raise IsADirectoryError(f"{p}: {NOT_A_BAG}")
    if not p.exists():
        raise FileNotFoundError(f"{p}: No such file or directory")
    size = os.path.getsize(p)
    if size == 0:
        raise AllanError(f"{p}: the file is empty (0 bytes)")
    with open(p, "rb") as f:
        head = f.read(512)
    if head.startswith(LFS_MAGIC):
        real = next(
            (ln.split()[1] for ln in head.decode("ascii", "replace").splitlines() if ln.startswith("size ")),
            None,
        )
        stands = f" standing for {real} bytes of data" if real and real.isdigit() else ""
        raise AllanError(
            f"{p}: a Git LFS pointer file ({size} bytes){stands}, not the recording itself; "
            "fetch the data with: git lfs pull"
        )
