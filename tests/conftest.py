"""Test-session setup. The library leaves the process environment alone; the test session,
like the ``libration`` CLI and the training script, asks numba's OpenMP workers not to
spin-wait between the vector env's parallel regions (2-core machines, see
:func:`gym_libration.envs.vector.passive_openmp_wait`)."""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before the first parallel region

from hypothesis import HealthCheck, settings  # noqa: E402 (after the environment above)

#: The property tests (tests/test_typed_boundary.py) in CI: the same examples on every run
#: (derandomize: no seed, no example database), a bounded number of them, no deadline (the
#: first call compiles numba kernels). ``HYPOTHESIS_PROFILE=explore`` draws fresh examples,
#: ``deep`` thousands of them.
settings.register_profile("ci", derandomize=True, database=None, max_examples=100,
                          deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("explore", max_examples=300, deadline=None)
#: Before a change to the input checks lands: thousands of fresh examples a property.
settings.register_profile("deep", max_examples=3000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
