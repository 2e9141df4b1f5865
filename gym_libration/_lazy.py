"""Packages whose submodules and re-exported names load on first attribute access (PEP 562)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_submodules(package: str, names: Sequence[str], namespace: dict,
                    attributes: Mapping[str, str] | None = None
                    ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``package.name`` imports the submodule
    ``name`` of ``names`` on first access; ``package.attr`` of ``attributes`` (``attr →
    ".module"``, relative to ``package``) imports that module and returns its ``attr``.
    ``namespace`` is the package's ``globals()``; a loaded attribute is cached there."""
    attributes = dict(attributes or {})

    def __getattr__(name: str) -> Any:
        if name in names:
            return importlib.import_module(f".{name}", package)
        if name in attributes:
            value = getattr(importlib.import_module(attributes[name], package), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names) | set(attributes))

    return __getattr__, __dir__
