"""The tuned baselines: the one reader of ``gym_libration/data/tuned_gains.json``
(:func:`tuned_gains`, written by ``agents/baselines/tune.py``) and the one table of the tuned
laws (:data:`TUNED_LAWS`: SPEC name ↔ key in that file ↔ control law ↔ its policy).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from importlib import resources
from typing import Any

from ..control import PD, Proportional, TrackingPD
from .laws import PDController, ProportionalController, TrackingPDController

#: Package file of the tuned baselines (written by ``agents/baselines/tune.py``).
TUNED_GAINS = "tuned_gains.json"


def tuned_gains() -> dict[str, Any]:
    """The contents of ``gym_libration/data/tuned_gains.json`` (FileNotFoundError if absent)."""
    f = resources.files("gym_libration").joinpath("data", TUNED_GAINS)
    if not f.is_file():
        raise FileNotFoundError(f"gym_libration/data/{TUNED_GAINS} not found: run "
                                f"`python -m agents.baselines.tune` to tune the baselines")
    data = json.loads(f.read_text())
    if not isinstance(data, dict) or data.get("version") != 1:
        raise ValueError(f"gym_libration/data/{TUNED_GAINS}: expected an object with version 1")
    return data


@dataclass(frozen=True)
class TunedLaw:
    """One tuned baseline: its SPEC name, its key in ``tuned_gains.json``, the control law
    (:mod:`gym_libration.control`) and the law's policy (:mod:`.laws`)."""

    spec: str
    key: str
    law: type
    policy: type

    @property
    def gain_names(self) -> tuple[str, ...]:
        """The law's gains (its fields), the keys of its entry in ``tuned_gains.json``."""
        return tuple(f.name for f in dataclasses.fields(self.law))

    def gains(self, data: dict[str, Any] | None = None) -> dict[str, float]:
        """The gains of this law in ``data`` (default: :func:`tuned_gains`); ValueError when
        the entry is missing or lacks a gain."""
        g = (tuned_gains() if data is None else data).get(self.key)
        if not isinstance(g, dict) or set(self.gain_names) - set(g):
            raise ValueError(f"gym_libration/data/{TUNED_GAINS}: key {self.key!r} must hold "
                             f"{list(self.gain_names)}")
        return {n: float(g[n]) for n in self.gain_names}


#: The tuned laws by SPEC name (``make_policy("tuned-pd")`` etc.; ``paper-proportional`` is
#: the paper's gains, kept in the same file).
TUNED_LAWS: dict[str, TunedLaw] = {t.spec: t for t in (
    TunedLaw("tuned-proportional", "proportional", Proportional, ProportionalController),
    TunedLaw("tuned-pd", "pd", PD, PDController),
    TunedLaw("tuned-tracking-pd", "tracking_pd", TrackingPD, TrackingPDController),
    TunedLaw("paper-proportional", "paper", Proportional, ProportionalController),
)}
