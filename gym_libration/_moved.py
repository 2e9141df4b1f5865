"""The module paths that 0.5.0 moved: importing an old one is a ``ModuleNotFoundError`` (an
``ImportError``) that names the module's new place, instead of Python's bare "No module named
...". No old path still imports: the error is the whole of the compatibility (the 0.2.0 paths,
answered this way in 0.4.0, are gone).

The finder is consulted last, after the package's own modules are searched, so it only speaks
for a name that no longer exists. The repository's ``agents`` package answers its own moved
modules with the same finder (:func:`install` with its table).
"""

from __future__ import annotations

import importlib.abc
import sys
from collections.abc import Mapping

#: Old 0.4.0 path → where the module lives since 0.5.0.
MOVED = {
    "gym_libration.benchmark.scenarios": "gym_libration.suites.scenarios",
    "gym_libration.benchmark.bounds": "gym_libration.suites.bounds",
    "gym_libration.benchmark.suite_score": "gym_libration.suites.score",
    "gym_libration.benchmark.metrics": "gym_libration.metrics",
}


class Moved(importlib.abc.MetaPathFinder):
    """Answers the names of ``moved`` (old path → new path, and their submodules) with an
    ImportError naming the new path and the release ``release`` that moved it."""

    def __init__(self, moved: Mapping[str, str], release: str) -> None:
        self.moved = dict(moved)
        self.release = release

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> None:
        old = next((m for m in self.moved if fullname == m or fullname.startswith(m + ".")),
                   None)
        if old is None:
            return None
        new = self.moved[old] + fullname[len(old):]
        raise ModuleNotFoundError(f"No module named {fullname!r}: it moved in {self.release}; "
                                  f"import {new} instead", name=fullname)


def install(moved: Mapping[str, str] = MOVED, release: str = "0.5.0") -> None:
    """Put a finder for ``moved`` at the end of ``sys.meta_path`` (once per table)."""
    if not any(isinstance(f, Moved) and f.moved == dict(moved) for f in sys.meta_path):
        sys.meta_path.append(Moved(moved, release))
