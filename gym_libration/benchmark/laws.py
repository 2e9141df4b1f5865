"""The compiled control laws of :mod:`gym_libration.control` as policies on the observation
(SB3's ``predict`` interface): :class:`ProportionalController`, :class:`PDController`,
:class:`TrackingPDController`, :class:`ZeroController`. A law commands a torque; the deflection
that makes it inverts the flaps' lift curve, the run's unless one is given (:class:`LawPolicy`).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from .. import observation as ob
from ..control import PD, ControlLaw, NoControl, Proportional, TrackingPD, law_deflection_obs
from ..params import LIFT_CURVES


class LawPolicy:
    """SB3-style policy evaluating a compiled law on observations.

    :param law: the law (its torque command). :param lift_curve: the flaps' lift curve whose
        inverse turns the commanded torque into a deflection: one of
        :data:`~gym_libration.params.LIFT_CURVES`, or ``None`` (the default) for the lift curve
        of the run it acts in (:func:`~gym_libration.benchmark.evaluation.rollout` gives it
        the run's, :meth:`for_lift`; alone it inverts the default ``"linear"``).
    """

    law: ControlLaw

    def __init__(self, law: ControlLaw, lift_curve: str | None = None) -> None:
        if lift_curve is not None and lift_curve not in LIFT_CURVES:
            raise ValueError(f"lift_curve must be one of {LIFT_CURVES}, got {lift_curve!r}")
        self.law = law
        self.lift_curve = lift_curve
        self._c = law.as_array()
        self._lift = float(LIFT_CURVES.index(lift_curve or "linear"))

    def for_lift(self, lift_curve: str) -> LawPolicy:
        """This law inverting ``lift_curve`` (a copy; ValueError for an unknown curve)."""
        if lift_curve not in LIFT_CURVES:
            raise ValueError(f"lift_curve must be one of {LIFT_CURVES}, got {lift_curve!r}")
        out = copy.copy(self)
        out.lift_curve = lift_curve
        out._lift = float(LIFT_CURVES.index(lift_curve))
        return out

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Action(s) for one observation of shape (D,) or a batch of shape (N, D)."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs2 = np.atleast_2d(obs)
        if obs2.shape[1] < ob.OBS_DIM:
            raise ValueError(f"observation must have {ob.OBS_DIM} columns, got shape {obs.shape}")
        out = np.empty((obs2.shape[0], 2))
        law_deflection_obs(self._c, obs2, self._lift, out)
        act = out.astype(np.float32)
        return (act[0] if single else act), state

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.law})"


class ProportionalController(LawPolicy):
    """The paper's velocity-proportional controller (Eqs. 24–25) as a policy."""

    def __init__(self, mu1: float = 1.0, mu2: float = 1.0, lift_curve: str | None = None) -> None:
        super().__init__(Proportional(mu1, mu2), lift_curve)


class PDController(LawPolicy):
    """Saturated PD about the moving equilibrium as a policy."""

    def __init__(self, kp1: float = 0.0, kd1: float = 1.0, kp2: float = 0.0, kd2: float = 1.0,
                 lift_curve: str | None = None) -> None:
        super().__init__(PD(kp1, kd1, kp2, kd2), lift_curve)


class TrackingPDController(LawPolicy):
    """Saturated PD about the reference motion as a policy (observation entries 12–13)."""

    def __init__(self, kp1: float = 0.0, kd1: float = 1.0, kp2: float = 0.0, kd2: float = 1.0,
                 lift_curve: str | None = None) -> None:
        super().__init__(TrackingPD(kp1, kd1, kp2, kd2), lift_curve)


class ZeroController(LawPolicy):
    """No control: zero deflection."""

    def __init__(self) -> None:
        super().__init__(NoControl())
