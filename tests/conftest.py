"""Test-session setup. The library leaves the process environment alone; the test session,
like the ``libration`` CLI and the training script, asks numba's OpenMP workers not to
spin-wait between the vector env's parallel regions (2-core machines, see
:func:`gym_libration.envs.vector.passive_openmp_wait`)."""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before the first parallel region
