"""Names of a package imported on first use (PEP 562): the module ``__getattr__`` and ``__dir__``."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_names(
    package: str,
    namespace: dict[str, Any],
    names: Mapping[str, str],
    public: list[str],
    submodules: Sequence[str] = (),
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for package ``package`` (its ``__name__``).

    ``names`` maps a public name to the submodule defining it: the first lookup imports that
    submodule and stores the value in ``namespace`` (the package's ``globals()``), so later
    lookups skip ``__getattr__``. A name in ``submodules`` imports that submodule; ``__dir__``
    lists ``public``.
    """

    def __getattr__(name: str) -> Any:
        if name in submodules:
            return importlib.import_module(f".{name}", package)
        if name in names:
            value = getattr(importlib.import_module(f".{names[name]}", package), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return public

    return __getattr__, __dir__
