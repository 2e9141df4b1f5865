"""Import paths of release 0.2.0's flat layout, kept working for one release.

Since 0.3.0 the paper's analyses live in :mod:`gym_libration.analysis` and the benchmark in
:mod:`gym_libration.benchmark`. ``import gym_libration.scenarios`` (and the other names of
:data:`MOVED`) still works: the finder below returns the module at its new place, the same
module object, with a :class:`DeprecationWarning`.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

#: Old module → new module.
MOVED = {
    **{f"gym_libration.{m}": f"gym_libration.analysis.{m}"
       for m in ("butenin", "stability", "periodic", "linear", "claims", "figures")},
    **{f"gym_libration.{m}": f"gym_libration.benchmark.{m}"
       for m in ("scenarios", "evaluation", "comparison", "bounds", "optimal")},
    "gym_libration.residual": "gym_libration.benchmark.policies",
    "gym_libration.envs.defaults": "gym_libration.defaults",
}


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the modules of :data:`MOVED` and loads them as their new module."""

    def find_spec(self, fullname: str, path: object = None, target: object = None
                  ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} moved to {new} (0.3.0); import it from there",
                      DeprecationWarning, stacklevel=3)
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the new module is already executed."""


def install() -> None:
    """Put the alias finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.append(_Alias())
