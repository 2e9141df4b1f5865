"""The native vector env presented as a Stable-Baselines3 ``VecEnv`` (PPO, SAC use it directly).

SB3 resets a finished member in the same step and hands its last observation over in
``infos[i]["terminal_observation"]`` (with ``infos[i]["TimeLimit.truncated"]`` for a
truncation), so the adapter runs :class:`~gym_libration.envs.vector.LibrationVectorEnv` in
``"SameStep"`` autoreset mode. Requires ``stable-baselines3`` (the ``train`` extra).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvObs, VecEnvStepReturn

from . import defaults as D
from .vector import LibrationVectorEnv


class LibrationSB3VecEnv(VecEnv):
    """N ``Libration-v0`` members as an SB3 ``VecEnv`` (one compiled call per step).

    :param num_envs: number of members.
    :param max_episode_steps: truncation after this many control intervals (600 = 5 orbits).
    :param kwargs: the keywords of :class:`LibrationVectorEnv` / ``Libration-v0``
        (``params``, ``randomize``, reward weights, …).
    """

    def __init__(self, num_envs: int = 8, max_episode_steps: int = D.EPISODE_ORBITS * 120,
                 **kwargs: Any) -> None:
        kwargs.pop("autoreset_mode", None)
        self.venv = LibrationVectorEnv(num_envs, max_episode_steps=max_episode_steps,
                                       autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._started = False

    def reset(self) -> VecEnvObs:
        seeds = None if all(s is None for s in self._seeds) else [
            int(s) if s is not None else int(np.random.randint(0, 2**31 - 1)) for s in self._seeds]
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
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        fn = getattr(self.venv, method_name)
        return [fn(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)
