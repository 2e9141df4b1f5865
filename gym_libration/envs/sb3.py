"""The native vector env presented as a Stable-Baselines3 ``VecEnv`` (PPO, SAC use it directly).

SB3 resets a finished member in the same step and hands its last observation over in
``infos[i]["terminal_observation"]`` (with ``infos[i]["TimeLimit.truncated"]`` for a
truncation), so the adapter runs :class:`~gym_libration.envs.vector.LibrationVectorEnv` in
``"SameStep"`` autoreset mode. Requires ``stable-baselines3`` (the ``train`` extra).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import load_env_creator
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvObs, VecEnvStepReturn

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
