"""The paper's analyses (Modi & Shrivastava), on the physics core.

``butenin`` (the approximate closed-form solution), ``stability`` (stability-in-the-large
maps), ``periodic`` (periodic solutions of the elliptic orbit, Floquet stability), ``linear``
(the linearised damped response), ``claims`` (the paper's statements, checked) and
``figures`` (the paper's figures and the demo's comparison figure). The submodules load on
first attribute access.
"""

from .._lazy import lazy_submodules

_SUBMODULES = ("butenin", "claims", "figures", "linear", "periodic", "stability")
__getattr__, __dir__ = lazy_submodules(__name__, _SUBMODULES, globals())
