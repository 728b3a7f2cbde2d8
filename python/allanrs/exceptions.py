"""The allanrs exception family.

``AllanError`` (a ``ValueError``) is raised for every invalid input or parameter, by the Rust
core and by the Python layer alike, with a message naming the offending value.
"""

from ._core import AllanError

__all__ = ["AllanError"]
