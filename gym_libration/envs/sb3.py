"""The native vector env presented as a Stable-Baselines3 ``VecEnv`` (PPO, SAC use it directly).

SB3 resets a finished member in the same step and hands its last observation over in
``infos[i]["terminal_observation"]`` (with ``infos[i]["TimeLimit.truncated"]`` for a
truncation), so the adapter runs :class:`~gym_libration.envs.vector.LibrationVectorEnv` in
``"SameStep"`` autoreset mode. Requires ``stable-baselines3`` (the ``train`` extra).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import load_env_creator
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvObs,
    VecEnvStepReturn,
    VecEnvWrapper,
)

from .vector import LibrationVectorEnv


class LibrationSB3VecEnv(VecEnv):
    """N members of a registered libration env as an SB3 ``VecEnv`` (one compiled call per step).

    :param num_envs: number of members.
    :param max_episode_steps: truncation after this many control intervals; by default
        ``episode_orbits`` (5) orbits of ``step_deg`` intervals (600 at 3°, 1800 at 1°).
    :param env_id: the registered id whose vector entry point and keywords
        (``gym.spec(env_id).kwargs``, e.g. ``e = 0`` for ``LibrationCircular-v0``) are used.
    :param kwargs: the keywords of :class:`LibrationVectorEnv` / ``Libration-v0``
        (``params``, ``randomize``, ``episode_orbits``, reward weights, …), over the spec's;
        ``autoreset_mode`` may only be ``"SameStep"`` (any other value is a ``ValueError``).

    The members share one vector env: ``get_attr`` and ``env_method`` read or call it once
    (``env_method`` returns that one result for each selected member), and ``set_attr`` sets
    an attribute for all members (a subset of ``indices`` is refused, ``ValueError``).
    """

    def __init__(self, num_envs: int = 8, max_episode_steps: int | None = None,
                 env_id: str = "Libration-v0", **kwargs: Any) -> None:
        mode = kwargs.pop("autoreset_mode", AutoresetMode.SAME_STEP)
        if mode not in (AutoresetMode.SAME_STEP, AutoresetMode.SAME_STEP.value):
            raise ValueError(f"autoreset_mode={mode!r} is not supported: the SB3 adapter runs "
                             f"the vector env in {AutoresetMode.SAME_STEP.value!r} mode (SB3's "
                             f"own reset rule), the only value it accepts")
        spec = gym.spec(env_id)
        if spec.vector_entry_point is None:
            raise ValueError(f"{env_id!r} has no vector entry point")
        cls = load_env_creator(spec.vector_entry_point) \
            if isinstance(spec.vector_entry_point, str) else spec.vector_entry_point
        self.env_id = env_id
        self.venv: LibrationVectorEnv = cls(
            num_envs, max_episode_steps=max_episode_steps,
            autoreset_mode=AutoresetMode.SAME_STEP, **{**spec.kwargs, **kwargs})
        super().__init__(num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._started = False

    def reset(self) -> VecEnvObs:
        # members without a seed keep their own generator (never the global np.random)
        seeds = None if all(s is None for s in self._seeds) else [
            None if s is None else int(s) for s in self._seeds]
        keys = sorted({k for o in self._options for k in o})
        options = {k: [o.get(k) for o in self._options] for k in keys} or None
        obs, _ = self.venv.reset(seed=seeds, options=options)
        self._reset_seeds()
        self._reset_options()
        self._started = True
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, 2)

    def step_wait(self) -> VecEnvStepReturn:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos[i]["tumbled"] = bool(terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The vector env's attribute, once per selected member (the members share it)."""
        return [getattr(self.venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set the vector env's attribute: it is shared, so ``indices`` must select every
        member (or be None); ValueError otherwise, instead of changing the others too."""
        if sorted(set(self._indices(indices))) != list(range(self.num_envs)):
            raise ValueError(f"set_attr({attr_name!r}): the {self.num_envs} members share one "
                             f"vector env, so an attribute can only be set for all of them "
                             f"(indices=None), got indices={indices!r}")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        """Call the shared vector env's method once; its result, once per selected member."""
        sel = self._indices(indices)
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result] * len(sel)

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        sel = [indices] if isinstance(indices, (int, np.integer)) else list(indices)
        for i in sel:
            if isinstance(i, bool) or not isinstance(i, (int, np.integer)) \
                    or not 0 <= i < self.num_envs:
                raise IndexError(f"member index {i!r} out of range [0, {self.num_envs})")
        return [int(i) for i in sel]


def native_vec_env(venv: VecEnv) -> VecEnv:
    """rl_zoo3's ``vec_env_wrapper``: the zoo's ``DummyVecEnv`` of single libration envs
    replaced by the native vector env (:class:`LibrationSB3VecEnv`), same members, same seeds.

    Named in a zoo entry (``vec_env_wrapper: gym_libration.envs.sb3.native_vec_env``), the zoo
    applies it to every ``VecEnv`` it builds, before ``VecNormalize``. It reads the registered
    id and keywords from the first member's spec (``make_vec_env`` made every member alike),
    the per-member seeds that ``make_vec_env`` set (member ``i``: ``seed + i``, as the native
    env seeds them), and the monitor folder; it closes the single envs and returns the native
    env under SB3's ``VecMonitor``, which writes one ``0.monitor.csv`` in the run folder and
    reports each finished episode in ``info["episode"]`` (the zoo's ``rollout/ep_rew_mean``).

    An env that the native vector env does not step keeps its single envs, under a
    pass-through wrapper (so that the training and eval envs have the same depth of wrappers,
    as SB3's ``sync_envs_normalization`` requires): the ``score_suite`` evaluation env (one
    scored scenario per member, ``--eval-env-kwargs score_suite:"'validation'"``), a
    ``render_mode``, or an id without a vector entry point.
    The same seed and settings give the same learning curve on both paths
    (tests/test_zoo.py).
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    if not isinstance(venv, DummyVecEnv) or not venv.envs:
        return _SingleEnvs(venv)
    first = venv.envs[0]
    spec = first.spec
    kwargs = dict(spec.kwargs) if spec is not None else {}
    if (spec is None or spec.vector_entry_point is None or kwargs.get("score_suite") is not None
            or kwargs.get("render_mode") is not None):
        return _SingleEnvs(venv)
    seeds = list(venv._seeds)
    monitor_files = [e.results_writer.file_handler.name for e in venv.envs
                     if isinstance(e, Monitor) and e.results_writer is not None]
    venv.close()
    for path in monitor_files:  # the header-only files of the discarded single envs
        os.remove(path)
    native = LibrationSB3VecEnv(venv.num_envs, max_episode_steps=spec.max_episode_steps,
                                env_id=spec.id, **kwargs)
    native._seeds = seeds  # applied at the first reset, as DummyVecEnv applies its own
    folder = os.path.dirname(monitor_files[0]) if monitor_files else None
    return VecMonitor(native, os.path.join(folder, "0") if folder is not None else None)


class _SingleEnvs(VecEnvWrapper):
    """The zoo's own ``VecEnv`` of single envs, passed through by :func:`native_vec_env`."""

    def reset(self) -> VecEnvObs:
        return self.venv.reset()

    def step_wait(self) -> VecEnvStepReturn:
        return self.venv.step_wait()
