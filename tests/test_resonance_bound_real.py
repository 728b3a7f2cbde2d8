"""A resonance whose Q the fit put at the top of its search range is not reported as a measured
Q ± σ (the ADIS16405 imu3 recording, where it happens on a 9.9 Hz resonance)."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from typing import Any


def _strings(x: Any) -> Iterator[str]:
    if isinstance(x, str):
        yield x
    elif isinstance(x, dict):
        for v in x.values():
            yield from _strings(v)
    elif isinstance(x, list):
        for v in x:
            yield from _strings(v)


def test_q_at_the_search_bound_is_named_so_on_imu3(adis_single):
    doc = json.loads((adis_single(3) / "result.json").read_text())
    texts = list(_strings(doc))
    assert not [t for t in texts if re.search(r"Q ≈ 200 ±", t)]
    assert any("Q at the search bound 200: a line or a very narrow resonance" in t for t in texts)
