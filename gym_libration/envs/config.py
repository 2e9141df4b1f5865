"""Configuration of a libration environment and the draw of an episode start.

Shared by :class:`~gym_libration.envs.libration.LibrationEnv` and
:class:`~gym_libration.envs.vector.LibrationVectorEnv`, so that one env and one member of the
vector env draw the same episode from the same generator (the vector env's member ``i`` seeded
with ``seed + i`` equals a single env seeded with ``seed + i``, as in ``SyncVectorEnv``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from gymnasium import spaces

from .. import defaults as D
from .. import observation as ob
from ..checks import InputError, check_array, check_number, shown
from ..dynamics import equilibrium_pitch
from ..inputs import ResetOptions, reset_options
from ..observation import RATE_BOUND
from ..params import LibrationParams
from ..reference import KINDS, reference_grid_cached, samples_per_orbit
from .inputs import env_keywords_checked
from .reward import N_RW, REWARD_KEYWORDS, reward_weights

#: Parameters that domain randomization may draw, with the widest range allowed [-].
RANDOMIZABLE = {"K": (0.0, 1.0), "e": (0.0, 0.9), "B_fp": (0.0, 10.0)}
#: ``randomize`` value that draws whole scenarios of the benchmark distribution at each reset.
SUITE = "suite"
#: Keys of ``reset(options=...)``.
RESET_OPTIONS = tuple(ResetOptions.model_fields)


def observation_space() -> spaces.Box:
    """The observation space: :mod:`gym_libration.observation`'s layout with finite bounds
    (angle-type entries ±π, roll ±π/2, rate-type entries ±``RATE_BOUND``, τ ratio [0, 2],
    flap bounds and ``B_fp`` [0, 1000] (the parameters' limits), K and e [0, 1])."""
    big = 1e3
    low = np.zeros(ob.OBS_DIM, dtype=np.float32)
    high = np.full(ob.OBS_DIM, big, dtype=np.float32)
    for i in ob.ANGLES:
        low[i], high[i] = -math.pi, math.pi
    for i in ob.RATES:
        low[i], high[i] = -RATE_BOUND, RATE_BOUND
    low[ob.PHI], high[ob.PHI] = -0.5 * math.pi, 0.5 * math.pi
    low[[ob.COS_TH, ob.SIN_TH]] = -1.0
    high[[ob.COS_TH, ob.SIN_TH, ob.TAU_RATIO, ob.K, ob.E]] = (1.0, 1.0, 2.0, 1.0, 1.0)
    return spaces.Box(low, high, dtype=np.float32)


def records_given(init: Callable) -> Callable:
    """Wrap an env's ``__init__`` so that the env knows the keywords it was given
    (``self._given``): a physical field given explicitly stays fixed while ``randomize``
    draws the others. ``help()`` and ``inspect.signature`` still show ``init``'s keywords."""

    @functools.wraps(init)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> None:
        self._given = frozenset(kwargs)
        init(self, *args, **kwargs)

    return wrapper


def env_keywords(values: Mapping[str, Any]) -> dict[str, Any]:
    """The keywords of :data:`gym_libration.defaults.ENV_KWARGS` out of ``values`` (an env's
    ``locals()``), for :meth:`EnvConfig.build`."""
    return {k: values[k] for k in D.ENV_KWARGS}


def episode_steps(step_deg: float, episode_orbits: float = D.EPISODE_ORBITS) -> int:
    """Control intervals in ``episode_orbits`` orbits of ``step_deg`` intervals (600 for
    5 orbits at 3°); InputError unless it is a whole number >= 1."""
    orbits = check_number("episode_orbits", episode_orbits, 0.0, lo_open=True)
    steps = orbits * samples_per_orbit(step_deg)
    if abs(steps - round(steps)) > 1e-9 * steps or round(steps) < 1:
        raise InputError(f"episode_orbits={episode_orbits!r} at step_deg={step_deg!r} is not a "
                         f"whole number of control intervals ({steps:g})")
    return int(round(steps))


def _ranges(randomize: bool | str | Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    if randomize is False or randomize is None or randomize == SUITE:
        return {}
    if randomize is True:
        return dict(D.RANDOMIZE_RANGES)
    out = {}  # a mapping (EnvKeywords' rule for the type)
    for k, v in randomize.items():
        if k not in RANDOMIZABLE:
            raise InputError(f"randomize: unknown parameter {k!r}; allowed: {sorted(RANDOMIZABLE)}")
        lo_max, hi_max = RANDOMIZABLE[k]
        try:
            lo, hi = v
        except (TypeError, ValueError):
            raise InputError(f"randomize[{k!r}] must be a pair (low, high), got {shown(v)}"
                             ) from None
        lo = check_number(f"randomize[{k!r}] low", lo, lo_max, hi_max, lo_open=(k == "K"))
        hi = check_number(f"randomize[{k!r}] high", hi, lo_max, hi_max)
        if hi < lo:
            raise InputError(f"randomize[{k!r}]: low={lo!r} must be <= high={hi!r}")
        out[k] = (lo, hi)
    return out


@dataclass(frozen=True)
class EnvConfig:
    """Validated settings of an environment (see the env docstring for each argument)."""

    params: LibrationParams
    step_deg: float = D.STEP_DEG
    disturbance: float = D.DISTURBANCE
    randomize: dict[str, tuple[float, float]] = field(default_factory=dict)
    reward_weights: np.ndarray = field(default_factory=lambda: np.zeros(N_RW))
    reward: str = D.REWARD
    suite: bool = False
    fixed: frozenset[str] = frozenset()
    phase_observation: str = D.PHASE_OBSERVATION
    cycle_observation: str = D.CYCLE_OBSERVATION

    @property
    def h(self) -> float:
        """Control interval [rad]."""
        return math.radians(self.step_deg)

    @property
    def steps_per_orbit(self) -> int:
        """Control decisions per orbit."""
        return samples_per_orbit(self.step_deg)

    @classmethod
    def build(cls, *,
              K: float = D.K, e: float = D.E, B_fp: float = D.B_FP, n: float = D.N_EXP,
              perigee_alt_km: float = D.PERIGEE_ALT_KM, tau_max: float = D.TAU_MAX,
              tau1_max: float | None = None, tau2_max: float | None = None,
              lift_curve: str = D.LIFT_CURVE, step_deg: float = D.STEP_DEG,
              disturbance: float = D.DISTURBANCE, randomize: bool | str | Mapping = False,
              reward: str = D.REWARD, tumble_penalty: float = D.TUMBLE_PENALTY,
              action_cost: float | None = None, shaping_weight: float = D.SHAPING_WEIGHT,
              shaping_gamma: float = D.SHAPING_GAMMA, shaping_cap: float = D.SHAPING_CAP,
              shaping_knee: float = D.SHAPING_KNEE,
              band_tol: float = D.TOL, band_rate_tol: float = D.RATE_TOL,
              w_angle: float = D.W_ANGLE, w_rate: float = D.W_RATE,
              huber_delta: float = D.HUBER_DELTA,
              phase_observation: str = D.PHASE_OBSERVATION,
              cycle_observation: str = D.CYCLE_OBSERVATION) -> EnvConfig:
        """Validate the environment keywords (InputError naming the field and its range).

        ``action_cost`` defaults to 0 for ``reward="min_time"`` and 0.01 for ``"legacy"``;
        ``w_angle``, ``w_rate``, ``huber_delta`` are the legacy reward's, ``shaping_*`` and
        ``band_*`` the min-time reward's (see :mod:`gym_libration.envs.reward`);
        ``phase_observation`` the form of the observation's phase entries
        (:data:`gym_libration.observation.PHASE_FORMS`) and ``cycle_observation`` that of its
        change over the last orbit (:data:`~gym_libration.observation.CYCLE_FORMS`). A keyword
        of the other reward form, or ``tau_max`` beside both ``tau1_max`` and ``tau2_max``, is
        refused by the envs (:func:`~gym_libration.envs.inputs.check_combinations`, which knows
        the keywords given explicitly; here a default cannot be told from a given value).
        """
        kw = env_keywords_checked(locals())  # the typed boundary (envs.inputs.EnvKeywords)
        params = LibrationParams(  # the physical keywords: LibrationParams' rules
            K=K, e=e, B_fp=B_fp, n=n, perigee_alt_km=perigee_alt_km,
            tau1_max=kw.tau_max if tau1_max is None else tau1_max,
            tau2_max=kw.tau_max if tau2_max is None else tau2_max, lift_curve=lift_curve)
        samples_per_orbit(kw.step_deg)  # InputError unless it divides 360, or below its limit
        rw = reward_weights(kw.reward, **{k: getattr(kw, k) for k in REWARD_KEYWORDS})
        return cls(params=params, step_deg=kw.step_deg, disturbance=kw.disturbance,
                   randomize=_ranges(kw.randomize), reward_weights=rw, reward=kw.reward,
                   suite=kw.randomize == SUITE, phase_observation=kw.phase_observation,
                   cycle_observation=kw.cycle_observation)

    def keeping(self, given: Collection[str]) -> EnvConfig:
        """This configuration with the physical fields named in ``given`` (the keywords the
        env was given explicitly; of K, e, B_fp) kept fixed: ``randomize`` (``True``, a dict
        or ``"suite"``) draws only the others."""
        fixed = frozenset(given) & set(RANDOMIZABLE)
        return replace(self, fixed=fixed,
                       randomize={k: v for k, v in self.randomize.items() if k not in fixed})

    def start_reference(self, p: np.ndarray, theta0: float, ref: np.ndarray) -> str:
        """Fill one member's reference ``ref`` (n, 2) for an episode of packed parameters
        ``p`` starting at ``θ0`` [rad] (then :func:`gym_libration.envs.step.start_member`
        starts its last-orbit buffer); return the reference's kind
        (:data:`gym_libration.reference.KINDS`)."""
        r, kind = reference_grid_cached(p, theta0, self.step_deg)
        ref[:] = r
        return KINDS[kind]

    def draw_start(self, rng: np.random.Generator, options: Mapping[str, Any] | None = None,
                   base: LibrationParams | None = None
                   ) -> tuple[LibrationParams, float, np.ndarray]:
        """``(params, θ0, x0)`` of a new episode, drawn from ``rng`` in a fixed order.

        Randomized parameters first (uniform over ``randomize``, in the order K, e, B_fp),
        then the impulsive disturbance ``ψ0', φ0' ~ U[−d, d]`` from ``ψ0 = ψ_e(θ0)``,
        ``φ0 = 0``. With ``randomize="suite"`` a whole scenario of the benchmark distribution
        (:func:`gym_libration.suites.scenarios.sample_scenario`: K, e, B_fp, θ0 and the initial
        state) is drawn instead. The fields in ``fixed`` keep their configured value.
        ``options`` may fix ``"params"`` (a :class:`LibrationParams` or a dict of
        fields to change), ``"theta0"`` [rad] and ``"state"`` ``[ψ, ψ', φ, φ']``. ``base``
        replaces the configured parameters (a vector env member's own set).
        """
        # the typed boundary (inputs.ResetOptions); None and {} (the autoreset's): none
        options = ({k: v for k, v in reset_options(options).model_dump().items() if v is not None}
                   if options or (options is not None and not isinstance(options, Mapping))
                   else {})
        params = self.params if base is None else base
        if self.randomize:
            params = params.replace(**{k: float(rng.uniform(*self.randomize[k]))
                                       for k in RANDOMIZABLE if k in self.randomize})
        drawn = None
        if self.suite:
            from ..suites.scenarios import sample_scenario

            drawn = sample_scenario(rng)
            params = params.replace(**{k: getattr(drawn, k) for k in RANDOMIZABLE
                                       if k not in self.fixed})
        if "params" in options:
            q = options["params"]
            if isinstance(q, LibrationParams):
                params = q
            elif isinstance(q, Mapping):
                try:
                    params = params.replace(**q)
                except (ValueError, TypeError) as exc:  # an unknown field, a bad value
                    raise InputError(f"reset option 'params': {exc}") from None
            else:
                raise InputError(f"reset option 'params' must be LibrationParams or a dict of "
                                 f"fields, got {type(q).__name__}")
        theta0 = options.get("theta0", drawn.theta0 if drawn else 0.0)  # checked: ResetOptions
        if "state" in options:
            x0 = check_array("reset option 'state'", options["state"], (4,),
                             "[psi, dpsi, phi, dphi] [rad, rad/rad]")  # the one number rule
            if max(abs(x0[0]), abs(x0[2])) >= 0.5 * math.pi:
                raise InputError("reset option 'state': |psi| and |phi| must be < pi/2")
            if max(abs(x0[1]), abs(x0[3])) > RATE_BOUND:
                raise InputError(f"reset option 'state': |dpsi| and |dphi| must be <= "
                                 f"{RATE_BOUND:g}")
        elif drawn is not None:
            psi0 = (equilibrium_pitch(theta0, params.as_array()) if drawn.psi0 == "equilibrium"
                    else float(drawn.psi0))
            x0 = np.array([psi0, drawn.dpsi0, drawn.phi0, drawn.dphi0], dtype=float)
        else:
            d = self.disturbance
            rates = rng.uniform(-d, d, size=2)
            x0 = np.array([equilibrium_pitch(theta0, params.as_array()), rates[0], 0.0,
                           rates[1]])
        return params, theta0, x0
