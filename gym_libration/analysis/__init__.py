"""The paper's analyses (Modi & Shrivastava), on the physics core.

``butenin`` (the approximate closed-form solution), ``stability`` (stability-in-the-large
maps), ``periodic`` (periodic solutions of the elliptic orbit, Floquet stability), ``linear``
(the linearised damped response), ``claims`` (the paper's statements, checked) and
``figures`` (the paper's figures and the demo's comparison figure). The submodules load on
first attribute access.
"""

import importlib

_SUBMODULES = ("butenin", "claims", "figures", "linear", "periodic", "stability")


def __getattr__(name: str):
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
