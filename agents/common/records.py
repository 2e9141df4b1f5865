"""What a run records about itself, portable: the command line with no machine path in it,
the package versions a saved model depends on (``versions.yml``, :func:`package_versions`)
and a score as its tables and logs print it (:func:`fmt`).

A shipped record (``args.yml``, ``finetune.json``, ...) is read on other machines: a path
under the repository is kept relative to the repository's root (``agents/hyperparams/
finetune.yml``), any other path (a temporary run folder) by its last two parts (``run1/ppo``),
which name the run without the machine's folders.
"""

from __future__ import annotations

import os
import platform
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: The repository's root (``agents/`` is not installed: it is run from a clone).
REPO = Path(__file__).resolve().parents[2]


def portable_path(path: str | os.PathLike[str]) -> str:
    """``path`` as a shipped record holds it: relative paths as given, a path under
    :data:`REPO` relative to it, any other absolute path by its last two parts."""
    p = Path(path)
    if not p.is_absolute():
        return p.as_posix()
    p = Path(os.path.normpath(p))
    try:
        return p.relative_to(REPO).as_posix()
    except ValueError:
        return Path(*p.parts[-2:]).as_posix() if len(p.parts) > 2 else p.name


def portable_args(args: Mapping[str, Any]) -> dict[str, Any]:
    """A command line's arguments (``vars(args)``) for ``args.yml``: every path (a
    :class:`~pathlib.Path`, or a string that is an absolute path) by :func:`portable_path`,
    other values unchanged."""
    return {k: portable_path(v) if isinstance(v, Path) or (isinstance(v, str) and os.path.isabs(v))
            else v for k, v in args.items()}


def fmt(v: float | None) -> str:
    """A score or a median as the tables and logs print it: 3 decimals, ``"none"`` for a null
    (no score, or a median that is infinite)."""
    return "none" if v is None else f"{v:.3f}"


def package_versions() -> dict[str, str]:
    """Versions of Python and of the packages a saved model depends on."""
    import gymnasium
    import numba
    import stable_baselines3
    import torch

    import gym_libration

    versions = {"python": platform.python_version(), "gym_libration": gym_libration.__version__,
                "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__,
                "gymnasium": gymnasium.__version__, "numpy": np.__version__,
                "numba": numba.__version__}
    return {k: str(v) for k, v in versions.items()}
