"""Residual agents: a tuned law plus a learned correction (:class:`ResidualPolicy`).

They act as ``a = clip(a_base(o) + s · g(o) · a_π(o), −1, 1)`` [-], with ``a_base`` a tuned law
evaluated on the raw observation ``o``, ``a_π ∈ [−1, 1]`` the network's output, ``s`` the
residual scale and the gate ``g(o) = min(1, r/r_0)``,
``r = √((ψ−ψ_e)² + ψ'² + φ² + φ'²)`` [rad, rad/rad] (``r_0 = 0``: no gate, ``g = 1``). The
gate makes the correction vanish at the moving equilibrium. A residual agent is *not* a pure
learned controller; wherever one is reported it is named so. A saved model says it is
residual in its ``config.yml`` (keys ``residual``: the base name, ``residual_gains``: the
base gains frozen at training time, ``residual_scale``, ``residual_gate``: ``r_0``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import observation as ob
from ..checks import check_number
from .tuned import TUNED_LAWS

#: Residual bases: name → the law's policy class (rows of :data:`TUNED_LAWS`).
BASES = {name: TUNED_LAWS[name].policy for name in ("tuned-pd", "tuned-proportional")}


def base_controller(name: str, gains: Mapping[str, float]) -> Any:
    """The base law ``name`` (``"tuned-pd"`` or ``"tuned-proportional"``) with ``gains``."""
    if name not in BASES:
        raise ValueError(f"residual base {name!r} must be one of {list(BASES)}")
    try:
        return BASES[name](**{k: float(v) for k, v in dict(gains).items()})
    except TypeError as exc:
        raise ValueError(f"residual gains {dict(gains)} do not fit {name!r}: {exc}") from None


def gate(observation: np.ndarray, r0: float) -> np.ndarray:
    """``g = min(1, r/r_0)`` per row of observations (N, OBS_DIM) or one (OBS_DIM,); 1 when
    ``r_0 = 0``. Shape (N, 1) or (1,)."""
    o = np.atleast_2d(np.asarray(observation, dtype=np.float64))
    if r0 <= 0:
        g = np.ones((o.shape[0], 1))
    else:
        x = o[:, [ob.DEV_PSI, ob.DPSI, ob.PHI, ob.DPHI]]
        g = np.minimum(1.0, np.sqrt(np.sum(x * x, axis=1, keepdims=True)) / r0)
    return g if np.ndim(observation) > 1 else g[0]


def compose(base_action: np.ndarray, correction: np.ndarray, scale: float,
            weight: np.ndarray | float = 1.0) -> np.ndarray:
    """``clip(base + scale · weight · clip(correction, −1, 1), −1, 1)`` as float32 [-]
    (``weight``: the gate, broadcast over the two actions)."""
    corr = np.clip(np.asarray(correction, dtype=np.float64), -1.0, 1.0)
    return np.clip(np.asarray(base_action, dtype=np.float64) + scale * weight * corr,
                   -1.0, 1.0).astype(np.float32)


def check_scale(scale: Any, name: str = "residual_scale", positive: bool = True) -> float:
    """``scale`` as a float in ``(0, inf)`` (``[0, inf)`` when not ``positive``)
    (:func:`~gym_libration.checks.check_number`)."""
    return check_number(name, scale, 0.0, lo_open=positive)


class ResidualPolicy:
    """``clip(base(o) + s · g(o) · learned(o), −1, 1)`` with SB3's ``predict`` interface.

    :param learned: the learned policy (``predict`` on raw observations, its own normalisation
        inside). :param base: the base law (``predict``). :param scale: ``s`` [-].
    :param gate: ``r_0`` of the gate [-] (0: none).
    """

    def __init__(self, learned: Any, base: Any, scale: float, gate: float = 0.0) -> None:
        self.learned = learned
        self.base = base
        self.scale = check_scale(scale)
        self.gate = check_scale(gate, "residual_gate", positive=False)

    @classmethod
    def from_config(cls, learned: Any, config: Mapping[str, Any]) -> ResidualPolicy:
        """Build from a model's ``config.yml`` content (keys of the module docstring)."""
        gains = config.get("residual_gains")
        if not isinstance(gains, Mapping):
            raise ValueError("config.yml: a residual model needs 'residual_gains'")
        return cls(learned, base_controller(config["residual"], gains),
                   config.get("residual_scale") or 1.0, config.get("residual_gate") or 0.0)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        corr, state = self.learned.predict(observation, state=state,
                                           episode_start=episode_start,
                                           deterministic=deterministic)
        base, _ = self.base.predict(observation)
        return compose(base, corr, self.scale, gate(observation, self.gate)), state

    def __repr__(self) -> str:
        return (f"ResidualPolicy({self.base!r} + {self.scale:g} x gate({self.gate:g}) x "
                f"{self.learned!r})")
