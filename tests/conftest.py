"""Shared test helpers: where the third-party data lives, hypothesis profiles."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "fast", max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("ci", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile(
    "thorough", max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("ALLANRS_HYPOTHESIS", "ci"))


def shared_dir() -> Path:
    """``../shared`` next to the checkout (CI), or ``$ALLANRS_SHARED``, or ``/work/shared``."""
    env = os.environ.get("ALLANRS_SHARED")
    if env:
        return Path(env)
    sibling = Path(__file__).resolve().parents[1].parent / "shared"
    return sibling if sibling.is_dir() else Path("/work/shared")


@pytest.fixture(scope="session")
def shared() -> Path:
    """The shared folder (data/, reference/)."""
    d = shared_dir()
    if not (d / "data").is_dir():
        pytest.fail(f"shared data folder not found at {d}; set ALLANRS_SHARED")
    return d
