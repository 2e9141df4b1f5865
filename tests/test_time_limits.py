"""The study callbacks stop ``learn`` at their budget: ``WallClockLimit`` in seconds of wall
time, ``CpuTimeLimit`` in seconds of the process's CPU time (a trial's budget that another job
on the core does not shorten)."""

from __future__ import annotations

import time

import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from agents.common.callbacks import CpuTimeLimit, WallClockLimit
from gym_libration.envs.sb3 import LibrationSB3VecEnv


class _Sleep(BaseCallback):
    """Sleeps at every step: wall time passes, CPU time hardly does."""

    def _on_step(self) -> bool:
        time.sleep(0.01)
        return True


def _steps_until_stopped(limit: BaseCallback, budget: int = 4096) -> int:
    model = PPO("MlpPolicy", LibrationSB3VecEnv(2), n_steps=64, batch_size=64, n_epochs=1,
                seed=0, device="cpu", policy_kwargs={"net_arch": [8]})
    model.learn(budget, callback=[_Sleep(), limit])
    return model.num_timesteps


def test_wall_clock_limit_counts_sleep_and_cpu_time_limit_does_not():
    wall = _steps_until_stopped(WallClockLimit(0.3))
    cpu = _steps_until_stopped(CpuTimeLimit(0.3))
    assert wall < 200  # 0.3 s of 10 ms sleeps: about 30 vector steps of 2 members
    assert cpu > 4 * wall  # the sleeps cost no CPU time: it runs on


@pytest.mark.parametrize("cls", [WallClockLimit, CpuTimeLimit])
@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "60"])
def test_time_limit_refuses_a_bad_budget_naming_itself(cls, bad):
    with pytest.raises(ValueError, match=rf"{cls.__name__}: seconds=.* must be a number in"):
        cls(bad)
