"""Helpers shared by every layer: argument validation, axis names and units, progress bars, names
imported on first use.

Nothing here computes a result; it imports only the standard library and :mod:`allanrs.exceptions`
(``progress`` and ``units`` not even numpy), so the command line can use it before numpy loads.
"""
