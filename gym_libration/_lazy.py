"""Subpackages whose submodules load on first attribute access (PEP 562)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from types import ModuleType


def lazy_submodules(package: str, names: Sequence[str], namespace: dict
                    ) -> tuple[Callable[[str], ModuleType], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``package.name`` imports the submodule
    ``name`` of ``names`` on first access; ``namespace`` is the package's ``globals()``."""

    def __getattr__(name: str) -> ModuleType:
        if name in names:
            return importlib.import_module(f".{name}", package)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__
