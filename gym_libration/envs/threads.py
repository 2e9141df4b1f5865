"""The native vector env's threads: they block between steps instead of spin-waiting.

A step of N members is split in chunks of :data:`~gym_libration.integrators.CHUNK`
(:func:`gym_libration.envs.step.step_chunks`, compiled, without the GIL). One chunk (N <= 256,
the shipped agents' 64 and 256 members) runs on the calling thread: threads have nothing to
share there. More chunks are shared between the calling thread and ``numba.get_num_threads() -
1`` worker threads of this module (so ``numba.set_num_threads`` and ``NUMBA_NUM_THREADS`` set
their number), which wait for work on a lock, sleeping.

Why not numba's ``prange`` (0.3.0): its OpenMP workers spin-wait between parallel regions
unless ``OMP_WAIT_POLICY=PASSIVE`` is set before libgomp starts, and the vector env enters one
region per step; on a busy machine (2 cores, or torch training beside the env) the spinning
threads starved the working ones, by 1.4× to 70× (issue 20, ``scripts/bench_spin.py``). These
threads set no environment variable and change no other library's settings; the results are
the same bit for bit, whichever thread steps a member.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from ..integrators import CHUNK
from .step import step_chunk, step_chunks

_pool: dict[str, Any] = {"executor": None, "pid": None, "workers": 0}


def _executor(workers: int) -> ThreadPoolExecutor:
    """The module's pool of ``workers`` threads (a new one after a fork, whose child has none of
    the parent's threads, or when the number changes)."""
    if _pool["executor"] is None or _pool["pid"] != os.getpid() or _pool["workers"] != workers:
        if _pool["executor"] is not None and _pool["pid"] == os.getpid():
            _pool["executor"].shutdown(wait=True)
        _pool.update(executor=ThreadPoolExecutor(workers, thread_name_prefix="libration-step"),
                     pid=os.getpid(), workers=workers)
    return _pool["executor"]


def step_members(theta0: np.ndarray, ks: np.ndarray, X: np.ndarray, P: np.ndarray,
                 A: np.ndarray, h: float, rw: np.ndarray, REF: np.ndarray, BUF: np.ndarray,
                 PHI: np.ndarray, skip: np.ndarray, OBS: np.ndarray, OUT: np.ndarray) -> None:
    """Step every member (arguments of :func:`gym_libration.envs.step.step_chunk`): one chunk
    on the calling thread, more shared with the worker threads in contiguous runs of chunks."""
    n = X.shape[0]
    chunks = (n + CHUNK - 1) // CHUNK
    if chunks <= 1:
        step_chunk(0, n, theta0, ks, X, P, A, h, rw, REF, BUF, PHI, skip, OBS, OUT)
        return
    import numba

    threads = max(1, min(numba.get_num_threads(), chunks))
    args = (theta0, ks, X, P, A, h, rw, REF, BUF, PHI, skip, OBS, OUT)
    if threads == 1:
        step_chunks(0, chunks, *args)
        return
    bounds = [t * chunks // threads for t in range(threads + 1)]
    pool = _executor(threads - 1)
    futures = [pool.submit(step_chunks, bounds[t], bounds[t + 1], *args)
               for t in range(1, threads)]
    step_chunks(bounds[0], bounds[1], *args)
    for f in futures:
        f.result()
