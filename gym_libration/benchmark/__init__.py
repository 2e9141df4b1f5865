"""How controllers are compared: the benchmark on top of the physics core and the env.

``scenarios`` (the suites), ``metrics`` (damping time and the other figures of a run),
``policies`` (the SPEC registry: control laws, tuned baselines, SB3 and residual agents),
``evaluation`` (the batched rollout through the vector env), ``optimal`` (the minimum-time
bound of a scenario), ``bounds`` (shipped bounds, the optimality score) and ``comparison``
(the demo's table and the published targets). The submodules load on first attribute access.
"""

import importlib

_SUBMODULES = ("bounds", "comparison", "evaluation", "metrics", "optimal", "policies",
               "scenarios")


def __getattr__(name: str):
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
