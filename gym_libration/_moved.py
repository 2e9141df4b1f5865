"""The module paths of release 0.2.0's flat layout, removed in 0.4.0 (deprecated in 0.3.0).

Importing one is a ``ModuleNotFoundError`` (an ``ImportError``) that names the module's new
place, instead of Python's bare "No module named ...". The finder is consulted last, after
the package's own modules are searched, so it only speaks for a name that no longer exists.
"""

from __future__ import annotations

import importlib.abc
import sys

#: Removed 0.2.0 path → where the module lives now.
MOVED = {
    **{f"gym_libration.{m}": f"gym_libration.analysis.{m}"
       for m in ("butenin", "stability", "periodic", "linear", "claims", "figures")},
    **{f"gym_libration.{m}": f"gym_libration.benchmark.{m}"
       for m in ("scenarios", "evaluation", "comparison", "bounds", "optimal")},
    "gym_libration.residual": "gym_libration.benchmark.residual",
    "gym_libration.envs.defaults": "gym_libration.defaults",
}


class _Removed(importlib.abc.MetaPathFinder):
    """Answers the names of :data:`MOVED` (and their submodules) with an ImportError."""

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> None:
        old = next((m for m in MOVED if fullname == m or fullname.startswith(m + ".")), None)
        if old is None:
            return None
        new = MOVED[old] + fullname[len(old):]
        raise ModuleNotFoundError(f"No module named {fullname!r}: the 0.2.0 path was removed in "
                                  f"0.4.0 (deprecated in 0.3.0); import {new} instead",
                                  name=fullname)


def install() -> None:
    """Put the finder at the end of ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Removed) for f in sys.meta_path):
        sys.meta_path.append(_Removed())
