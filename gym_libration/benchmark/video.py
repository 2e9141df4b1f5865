"""One controlled episode as an MP4: a policy on one scenario, filmed by Gymnasium's
``RecordVideo`` from ``gym.make("Libration-v0", render_mode="rgb_array")`` (the frames of
:mod:`gym_libration.render`).

``RecordVideo`` encodes with MoviePy (the ``video`` extra, ``pip install -e ".[video]"``, which
``make demo`` installs); without it :func:`record_episode` raises Gymnasium's
``DependencyNotInstalled``. The episode starts from the scenario's parameters, phase and
initial state, exactly as :func:`~gym_libration.benchmark.evaluation.rollout` starts it, and runs
for ``orbits`` orbits or until the satellite tumbles.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from .. import defaults as D
from ..reference import samples_per_orbit
from ..suites.scenarios import Scenario
from .policies import Policy, make_policy

#: Length of the filmed episode [orbits]: long enough to watch a libration damp.
VIDEO_ORBITS = 4.0
#: Frames per second: one frame per 3° control interval, so an orbit lasts 2 s.
VIDEO_FPS = 60


def record_episode(policy: Policy | str, scenario: Scenario, path: str | Path,
                   orbits: float = VIDEO_ORBITS, fps: int = VIDEO_FPS) -> int:
    """Film ``policy`` controlling ``scenario`` into the MP4 file ``path``.

    :param policy: a policy (``predict`` on a batch of observations) or a SPEC string.
    :param orbits: episode length [orbits], in (0, 100]; it ends earlier on a tumble.
    :param fps: frames per second of the video, an integer in [1, 240] (a frame per control
        interval, 120 per orbit at the default 3°).
    :returns: the number of control intervals filmed (about one frame each).
    """
    path = Path(path)
    if path.suffix.lower() != ".mp4":
        raise ValueError(f"path={str(path)!r} must end in .mp4 (RecordVideo writes MP4)")
    if not (isinstance(orbits, (int, float)) and math.isfinite(orbits) and 0 < orbits <= 100):
        raise ValueError(f"orbits={orbits!r} must be a number in (0, 100]")
    if isinstance(fps, bool) or not isinstance(fps, int) or not 1 <= fps <= 240:
        raise ValueError(f"fps={fps!r} must be an integer in [1, 240]")
    pol = make_policy(policy) if isinstance(policy, str) else policy
    per_orbit = samples_per_orbit(D.STEP_DEG)
    steps = max(1, int(round(orbits * per_orbit)))
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=path.parent, prefix=".video-") as tmp:
        env: Any = gym.make("Libration-v0", render_mode="rgb_array",
                            episode_orbits=steps / per_orbit)
        env = gym.wrappers.RecordVideo(env, str(Path(tmp) / "video"), episode_trigger=lambda _: True,
                                       name_prefix="episode", fps=fps)
        try:
            obs, _ = env.reset(seed=0, options={"params": scenario.params(),
                                                "theta0": scenario.theta0,
                                                "state": scenario.initial_state()})
            state, start, n = None, np.ones(1, dtype=bool), 0
            done = False
            while not done:
                action, state = pol.predict(obs[None], state=state, episode_start=start,
                                            deterministic=True)
                start[:] = False
                obs, _, term, trunc, _ = env.step(np.asarray(action, np.float32).reshape(2))
                n += 1
                done = term or trunc
        finally:
            env.close()  # writes the file
        videos = sorted((Path(tmp) / "video").glob("*.mp4"))
        if len(videos) != 1:
            raise RuntimeError(f"RecordVideo wrote {len(videos)} videos, expected 1")
        os.replace(videos[0], path)
    return n
