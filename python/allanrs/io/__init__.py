"""Reading IMU recordings: MCAP (ROS 2, Rust reader), PX4 ULog, CSV, NPY/NPZ.

* :func:`read` → :class:`ImuRecording` (``recording``), by extension: ``mcap``, ``ulog``,
  ``tabular`` (CSV, NPY, NPZ);
* :func:`stream_adev` — the six-axis overlapping ADEV of an MCAP recording in one bounded-memory
  Rust pass, the samples never reaching Python (``stream``; ``early`` starts that pass before
  numpy is imported, for the command line);
* :func:`still_check` — is the recording still (moving intervals, unit check; ``still``);
* :func:`catalog` — channels, chunking and truncation of an MCAP file;
* :func:`attach_temperature` — a temperature channel onto the sample times (``temperature``).

The names are imported on first use (PEP 562), so ``allanrs.io.early`` loads without numpy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._utils.lazy import lazy_names

if TYPE_CHECKING:
    from .files import check_recording_file, file_format
    from .mcap import catalog
    from .reader import read, stamp_summary
    from .recording import ImuRecording
    from .still import StillCheck, still_check
    from .stream import stream_adev, stream_result
    from .temperature import attach_temperature, temperature_line

#: public name → the module of this package that defines it
_NAMES = {
    "ImuRecording": "recording",
    "catalog": "mcap",
    "check_recording_file": "files",
    "file_format": "files",
    "read": "reader",
    "stamp_summary": "reader",
    "stream_adev": "stream",
    "stream_result": "stream",
    "StillCheck": "still",
    "still_check": "still",
    "attach_temperature": "temperature",
    "temperature_line": "temperature",
}

__all__ = [
    "ImuRecording",
    "StillCheck",
    "attach_temperature",
    "catalog",
    "check_recording_file",
    "file_format",
    "read",
    "stamp_summary",
    "still_check",
    "stream_adev",
    "stream_result",
    "temperature_line",
]


__getattr__, __dir__ = lazy_names(__name__, globals(), _NAMES, __all__)
