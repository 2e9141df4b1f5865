"""The vector env's own threads (gym_libration.envs.threads): a batch of several chunks gives
the members the same trajectories, bit for bit, as small batches stepped on the calling
thread, and the pool survives a fork."""

from __future__ import annotations

import multiprocessing as mp

import numba
import numpy as np
import pytest

from gym_libration.envs import threads
from gym_libration.envs.vector import LibrationVectorEnv
from gym_libration.integrators import CHUNK


def _run(n: int, steps: int = 40, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    env = LibrationVectorEnv(n, randomize=True, disturbance=2.0)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    rews = []
    for _ in range(steps):
        obs, r, *_ = env.step(rng.uniform(-1, 1, (n, 2)))
        rews.append(r)
    return obs, np.array(rews)


def test_several_chunks_on_threads_equal_one_chunk_on_the_caller():
    n = 2 * CHUNK + 37  # three chunks, the last one partial
    big_obs, big_r = _run(n)
    rng = np.random.default_rng(0)
    acts = [rng.uniform(-1, 1, (n, 2)) for _ in range(40)]
    # the same members stepped as batches of one chunk (seeds seed + i, as in the big batch)
    for lo in (0, CHUNK, 2 * CHUNK):
        m = min(n, lo + CHUNK) - lo
        env = LibrationVectorEnv(m, randomize=True, disturbance=2.0)
        obs, _ = env.reset(seed=[3 + lo + i for i in range(m)])
        rews = []
        for a in acts:
            obs, r, *_ = env.step(a[lo:lo + m])
            rews.append(r)
        np.testing.assert_array_equal(obs, big_obs[lo:lo + m])
        np.testing.assert_array_equal(np.array(rews), big_r[:, lo:lo + m])


def _child(q) -> None:
    obs, _ = _run(2 * CHUNK + 1, steps=3)
    q.put(obs.shape)


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="no fork on this platform")
@pytest.mark.skipif(numba.get_num_threads() < 2,
                    reason="one CPU in this process's affinity: the env steps on the caller, no pool")
def test_a_forked_child_steps_with_a_fresh_pool():
    _run(2 * CHUNK + 1, steps=3)  # the parent's pool exists
    assert threads._pool["executor"] is not None
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_child, args=(q,))
    p.start()
    p.join(120)
    assert p.exitcode == 0, "the forked child did not step (a pool inherited without threads)"
    assert q.get(timeout=5) == (2 * CHUNK + 1, 18)
