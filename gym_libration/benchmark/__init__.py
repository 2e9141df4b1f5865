"""How controllers are compared: the benchmark on top of the physics core, the suites
(:mod:`gym_libration.suites`: scenarios, bounds, the optimality score) and the env.

``policies`` (the SPEC registry), ``laws`` (the control laws' policies), ``tuned`` (the tuned
baselines: the gains file and the table of tuned laws), ``sb3_models`` (saved SB3 models as
policies), ``residual`` (residual agents), ``callables`` (any callable ``obs -> action`` as a
policy), ``evaluation`` (the batched rollout through the vector env, ``evaluate``),
``optimal`` (the minimum-time bound of a scenario), ``solves`` (many scenarios solved in
parallel, cached), ``inputs`` (the typed arguments of ``evaluate`` and of an ``sb3:`` SPEC) and
``comparison`` (the demo's table and the published targets), ``video`` (one
controlled episode as an MP4).
The submodules load on first attribute access.
"""

from .._lazy import lazy_submodules

_SUBMODULES = ("callables", "comparison", "evaluation", "inputs", "laws", "optimal", "policies",
               "residual", "sb3_models", "solves", "tuned", "video")
__getattr__, __dir__ = lazy_submodules(__name__, _SUBMODULES, globals())
