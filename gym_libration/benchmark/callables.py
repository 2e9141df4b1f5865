"""Any callable ``obs -> action`` as a policy of the evaluation: a CleanRL or RLlib network, a
hand-written law. :func:`gym_libration.benchmark.evaluation.evaluate` takes one directly.

The callable gets observations of the env's layout (:mod:`gym_libration.observation`, float32,
18 entries) and returns flap deflections in [-1, 1] (clipped by the env, as any action):

* ``batched=True`` (default): one call per control interval with the observations of every
  scenario, ``(N, 18) -> (N, 2)`` (a torch module wrapped to take and give numpy arrays);
* ``batched=False``: one call per scenario and interval, ``(18,) -> (2,)``.

A result of another shape, one that is not finite, or one that is not real numbers (strings,
booleans, complex: the one number rule of :mod:`gym_libration.checks`) is an ``InputError``
naming what is expected; so is SB3's ``(action, state)`` pair (pass the model, it has
``predict``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..checks import InputError, check_array


class CallablePolicy:
    """A callable ``obs -> action`` behind SB3's ``predict`` (what the rollout calls)."""

    def __init__(self, fn: Callable[[np.ndarray], Any], batched: bool = True) -> None:
        if not callable(fn):
            raise TypeError(f"policy must be a SPEC string, an object with predict() or a "
                            f"callable obs -> action, got {type(fn).__name__}")
        if not isinstance(batched, bool):
            raise InputError(f"batched must be True or False, got {batched!r}")
        self.fn = fn
        self.batched = batched

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        n = obs.shape[0]
        if self.batched:
            a = self._action(self.fn(obs))
            want = f"({n}, 2) for observations ({n}, {obs.shape[1]}) (batched=True)"
        else:
            a = np.array([self._action(self.fn(o)).reshape(-1) for o in obs])
            want = f"(2,) for one observation ({obs.shape[1]},) (batched=False)"
        if a.shape != (n, 2):
            raise InputError(f"policy {self!r} returned actions of shape "
                             f"{a.shape if self.batched else a.shape[1:]}, expected {want}")
        if not np.all(np.isfinite(a)):
            raise InputError(f"policy {self!r} returned a non-finite action (NaN or inf)")
        return a, state

    def _action(self, out: Any) -> np.ndarray:
        """The callable's result as float64, by the one number rule
        (:func:`gym_libration.checks.check_array`); SB3's ``(action, state)`` pair is named."""
        if isinstance(out, tuple) and len(out) == 2 and (
                out[1] is None or np.shape(out[0]) != np.shape(out[1])):
            raise InputError(f"policy {self!r} returned (action, state) as SB3's predict does; "
                             f"a callable returns the action only: pass the model itself "
                             f"(it has predict) or lambda obs: model.predict(obs)[0]")
        return check_array(f"the actions of policy {self!r}", out, finite=False)

    def __repr__(self) -> str:
        name = getattr(self.fn, "__qualname__", None) or type(self.fn).__name__
        return f"callable:{name}"
