"""What the benchmark's problem is made of, below the envs: the scenarios (the shipped suites
and the distribution that ``randomize="suite"`` draws from, ``scenarios``), their best known
damping times and the optimality score (``bounds``, with the bounds file's typed boundary
``inputs``) and the score of one episode (``score``, what ``score_suite`` returns).
The submodules load on first attribute access.
"""

from .._lazy import lazy_submodules

_SUBMODULES = ("bounds", "inputs", "score", "scenarios")
__getattr__, __dir__ = lazy_submodules(__name__, _SUBMODULES, globals())
