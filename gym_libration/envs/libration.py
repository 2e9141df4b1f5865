"""``Libration-v0``: damp the librations of a gravity-oriented satellite with aerodynamic flaps."""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import DependencyNotInstalled

from .. import defaults as D
from .. import observation as ob
from ..checks import InputError, check_array
from ..inputs import check_seed
from ..integrators import AXIS_NAMES
from ..params import LibrationParams
from .config import EnvConfig, env_keywords, episode_steps, observation_space, records_given
from .inputs import check_combinations
from .reward import O_REWARD, REWARD_COMPONENTS
from .step import (
    N_OUT,
    O_AXIS,
    O_PSI_E,
    O_SIGN,
    O_TAU1,
    O_TAU2,
    O_U1,
    O_U2,
    start_member,
    step_member,
)


def _has_display() -> bool:
    """Whether a window can be opened (always assumed off Linux)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _time_limit_of(env: gym.Env) -> int | None:
    """``max_episode_steps`` of the Gymnasium ``TimeLimit`` whose ``reset`` is resetting
    ``env`` (found among the calling frames: the wrapper is outside the env, and
    ``gym.make`` records its limit in no place the env sees), or None without one."""
    frame = sys._getframe(1)
    for _ in range(16):  # the wrappers of gym.make, rl_zoo3's and SB3's (Monitor) above them
        frame = frame.f_back
        if frame is None:
            return None
        w = frame.f_locals.get("self")
        if isinstance(w, gym.wrappers.TimeLimit) and w.unwrapped is env:
            return int(w._max_episode_steps)
    return None


class LibrationEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description

    Coupled pitch/roll librations of an axisymmetric gravity-gradient satellite in an elliptic
    orbit through the atmosphere (Modi & Shrivastava, Eqs. 5, 21, 24–27). The independent
    variable is the true anomaly θ [rad]; pitch ψ lies in the orbital plane, roll φ across
    it; rates are per radian of true anomaly. The atmosphere's aerodynamic torque shifts the
    stable attitude to a moving equilibrium ψ_e(θ) (the exact root of Eq. 21 with
    ψ'' = ψ' = φ = 0). The agent deflects pitch and roll flaps to damp an impulsive
    disturbance, as the paper's velocity-proportional controller does.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: deflections ``(a_1, a_2)`` of the pitch and roll flaps as
    fractions of full deflection. The torque is ``u_i = τ_i,max(θ) L(a_i)`` (lift curve ``L``,
    linear by default; ``τ_i,max(θ) = (τ_i,max)_p B_fE(θ)/B_fp``, Eq. 27), the deflection held
    over the control interval. Out-of-range actions are clipped to [−1, 1]; a NaN or infinite
    action, or one of the wrong shape, raises ``InputError`` (a ``ValueError``).

    ## Observation Space

    ``Box(18,) float32`` (layout of :mod:`gym_libration.observation`):

    | idx   | observation                                   | unit    |
    |-------|-----------------------------------------------|---------|
    | 0     | ψ − ψ_e(θ)                                    | rad     |
    | 1     | ψ'                                            | rad/rad |
    | 2     | φ                                             | rad     |
    | 3     | φ'                                            | rad/rad |
    | 4     | cos θ (``phase_observation="eccentric"``: e cos θ) | -  |
    | 5     | sin θ (``phase_observation="eccentric"``: e sin θ) | -  |
    | 6     | τ_max(θ)/τ_max,p = B_fE(θ)/B_fp               | -       |
    | 7     | (τ_1,max)_p                                   | -       |
    | 8     | (τ_2,max)_p                                   | -       |
    | 9     | K                                             | -       |
    | 10    | e                                             | -       |
    | 11    | B_fp                                          | -       |
    | 12    | ψ − ψ_ref(θ)                                  | rad     |
    | 13    | ψ' − ψ'_ref(θ)                                | rad/rad |
    | 14–17 | x(θ) − x(θ − 2π), x = (ψ, ψ', φ, φ') (``cycle_observation="off"``: 0) | rad, rad/rad |

    The system is nonautonomous: the phase (4, 5) and the flap authority (6) make the
    observation Markov; the parameters (7–11) are always present (constant within an
    episode) so one layout serves fixed and randomized parameters. The reference motion
    (12–13) is the forced periodic libration of the uncontrolled satellite
    (:func:`gym_libration.reference.reference_motion`): the motion it can reach and keep with
    zero deflection, 0.04–0.30 rad from ψ_e in elliptic orbits (for e = 0 it is ψ_e). The
    change over the last orbit (14–17; before one orbit has passed, the deviation from the
    reference) says whether the motion has become 2π-periodic, what the damping metric calls
    settled. The bounds are finite: angle-type entries ±π, roll ±π/2, rate-type entries ±20
    (clipped there; a satellite that fast is tumbling), τ ratio [0, 2], flap bounds and B_fp
    [0, 1000], K and e [0, 1].

    ``phase_observation="eccentric"`` observes the phase as ``e cos θ``, ``e sin θ``: the
    products through which it enters the dynamics (Eqs. 5, 21, 22), zero in a circular orbit,
    where θ changes nothing (:mod:`gym_libration.observation`). An agent trained on it records
    the form in its ``config.yml`` (its ``observation`` layout and ``env_kwargs``); the
    evaluation converts the default observation to it.

    ``cycle_observation="off"`` observes the change over the last orbit (14–17) as 0. At one
    orbit after the start those entries jump from the deviation from the reference to the
    change since the start (in a circular orbit, the size of the initial motion however
    settled the satellite is), and a policy that reads them can answer the jump; with
    ``"off"`` it cannot. The reward's periodic settling test reads the entries before the form
    is applied, so the reward is the same in both forms; an agent records the form as for the
    phase.

    ## Rewards

    ``reward="min_time"`` (default), per control interval ``[θ, θ+h]`` (components in
    ``info["rewards"]``, details in :mod:`gym_libration.envs.reward`)::

        time    = −h/2π unless the end state is settled: within the damping metric's band
                  (0.02 rad, 0.02 rad/rad) of the reference motion, or (e > 0) of the state
                  one orbit earlier (a periodic motion, as the metric counts it)
        shaping = γ_s Φ(s') − Φ(s),  Φ = −0.2 · min(|x − x_ref|₂, 2.5)   (shaping_knee 0)
        action  = −(h/2π)·action_cost·(a_1² + a_2²)      (action_cost 0 by default)
        tumble  = −tumble_penalty on the interval where the satellite tumbles

    Undiscounted, the time term is minus the time spent unsettled, in orbits, the quantity
    the benchmark measures; with ``shaping_gamma = 1`` the shaping sums to
    ``Φ(s_T) − Φ(s_0)``, a bounded correction. It is potential-based (Ng, Harada & Russell
    1999), so it does not change the optimal policy, and gives a dense pull toward the
    reference. Every term is bounded whatever the state does: a step costs at most
    ``1/120 + 0.5`` (at 3°), a tumbling step at most ``tumble_penalty + 0.51``; the tumble
    penalty (20) exceeds what an episode can cost otherwise, so tumbling never pays.

    ``reward="legacy"`` keeps the earlier reward, ``−(h/2π)(√(w_angle(Δψ² + φ²) +
    w_rate(ψ'² + φ'²) + δ²) − δ)`` with Δψ = ψ − ψ_e, now on the clipped observation (so it
    is bounded too), plus the action and tumble terms. It pays for the distance from ψ_e,
    which in an elliptic orbit no controller can remove, so it is not aligned with the
    damping time; it is kept for comparison.

    ``score_suite="validation"`` (a suite's name or a scenario file) makes an *evaluation*
    env: instance ``k`` replays scenario ``k mod N`` of the suite for its horizon, and the only
    nonzero reward, on the episode's last step, is that scenario's optimality score
    (fraction of its best known damping time, capped at 1; 0 when it tumbles or does not
    settle). ``N`` instances, one episode each, have a mean return equal to the suite's
    optimality score (:mod:`gym_libration.suites.score`): the objective rl_zoo3's
    ``EvalCallback`` and ``-optimize`` read (``--eval-env-kwargs score_suite:"'validation'"
    --n-eval-envs 187 --eval-episodes 187``).

    ## Starting State

    By default the paper's impulsive disturbance at perigee: θ0 = 0, ψ0 = ψ_e(0), φ0 = 0,
    ψ0', φ0' ~ U[−disturbance, disturbance] (default 1.5). ``reset(options=...)`` accepts
    ``"state"`` (``[ψ, ψ', φ, φ']``, exact), ``"theta0"`` [rad] and ``"params"`` (a
    :class:`~gym_libration.params.LibrationParams` or a dict of fields to change). With
    ``randomize=True`` K, e and B_fp are drawn at every reset, uniformly over
    K ∈ [0.5, 1], e ∈ [0, 0.1], B_fp ∈ [0.05, 0.5] (or the ranges given as a dict); with
    ``randomize="suite"`` whole scenarios of the benchmark distribution are drawn (parameters,
    θ0 and initial state, :func:`gym_libration.suites.scenarios.sample_scenario`), which is what the
    shipped agents train on. A physical field given explicitly (``K``, ``e`` or ``B_fp``)
    stays fixed while the others are drawn, with ``randomize=True``, a dict (its range for
    that field is not used) or ``"suite"``: ``gym.make("Libration-v0", K=0.6,
    randomize=True)`` draws e and B_fp at K = 0.6.
    ``reset(seed=...)`` makes all of it reproducible.

    ## Episode End

    Terminated when the satellite tumbles (|ψ| or |φ| passes π/2, loss of gravity
    orientation). Truncated by the env itself after ``episode_orbits`` orbits (default 5:
    600 control intervals at 3°, 1800 at 1°; the attribute ``max_episode_steps``), whatever
    ``step_deg``. ``gym.make(..., max_episode_steps=N)`` adds Gymnasium's ``TimeLimit``,
    which ends an episode after N steps when that is sooner; for a longer episode pass
    ``episode_orbits`` (e.g. ``episode_orbits=10``).

    ## Arguments

    ``gym.make("Libration-v0", score_suite=None, episode_orbits=5, K=0.9, e=0.05, B_fp=0.1, n=-6,
    perigee_alt_km=321.87,
    tau_max=2.0, tau1_max=None, tau2_max=None, lift_curve="linear", step_deg=3.0,
    disturbance=1.5, randomize=False, reward="min_time", tumble_penalty=20.0,
    action_cost=None, shaping_weight=0.2, shaping_gamma=1.0, shaping_cap=2.5, shaping_knee=0.0,
    band_tol=0.02, band_rate_tol=0.02, w_angle=1.0, w_rate=1.0, huber_delta=0.02,
    phase_observation="angle", cycle_observation="orbit", render_mode=None)``
    (``w_*`` and ``huber_delta`` are the legacy reward's; ``action_cost`` defaults to 0 for
    min_time and 0.01 for legacy). Bad values raise :class:`~gym_libration.checks.InputError`
    (a ``ValueError``) naming the field and its allowed range
    (:class:`gym_libration.envs.inputs.EnvKeywords`); unknown keywords ``TypeError``. With
    ``score_suite`` every keyword but ``step_deg``, ``lift_curve``, ``band_tol``,
    ``band_rate_tol``, ``phase_observation`` and ``cycle_observation`` is refused (it would be
    dropped), as is
    ``disturbance`` with ``randomize="suite"``, a keyword of the other reward form (``w_*``
    and ``huber_delta`` with ``reward="min_time"``, ``shaping_*`` and ``band_*`` with
    ``"legacy"``) and ``tau_max`` with both ``tau1_max`` and ``tau2_max`` (with one of them,
    ``tau_max`` sets the other axis). ``LibrationCircular-v0`` is the same with ``e=0``.

    ## Info

    ``torques`` (u_1, u_2) applied over the interval, ``tau_max`` (τ_1,max(θ), τ_2,max(θ)) at
    its start, ``psi_e`` ψ_e at its end [rad], ``theta`` [rad] and ``orbit`` (orbits since θ0)
    at its end, ``tumbled``, ``tumble_axis`` ("pitch"/"roll"/None), ``tumble_sign``,
    ``reference`` (the kind of reference motion: "periodic", "equilibrium_circular" for e = 0,
    or "equilibrium", the fallback ψ_e where no periodic libration exists, past the fold of
    its branch) and ``rewards`` (the components of the reward form).

    ## Rendering

    ``render_mode="rgb_array"`` returns a ``uint8`` 400×600×3 frame drawn in plain numpy
    (:mod:`gym_libration.render`: the orbit with the satellite, its axis against the local
    vertical in pitch and in roll, the flap deflections). ``render_mode="human"`` shows the
    same frame in a pygame-ce window (a dependency; imported lazily,
    ``DependencyNotInstalled`` when it is missing) and pumps its events; without a display it
    draws off-screen (SDL's dummy driver).

    ## Version History

    The id stays ``Libration-v0`` before 1.0; the version of its contract is the release that
    last changed it, ``gym_libration.envs.version.ENV_VERSION`` (0.2.0). Trained agents record
    it as ``env_version`` in their ``config.yml`` and loading refuses an agent of another
    version, as it refuses another observation layout. From 1.0 on, a change of observation,
    action, reward or dynamics bumps the id (``Libration-v1``).

    * v0 (0.5.8): ``cycle_observation`` added; its default (``"orbit"``) is the 0.2.0
      observation, so the contract is unchanged (env_version 0.2.0).
    * v0 (0.5.2): ``phase_observation`` added; its default (``"angle"``) is the 0.2.0
      observation, so the contract is unchanged (env_version 0.2.0).
    * v0 (0.3.0, 0.4.0): unchanged (env_version 0.2.0).
    * v0 (0.2.0): min-time reward about the reference motion (the earlier reward is
      ``reward="legacy"``), observation 12 → 18 entries (agents of the 12-entry layout are
      refused), ``randomize="suite"``.
    * v0 (0.1.0): initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}

    @records_given
    def __init__(self, render_mode: str | None = None, score_suite: str | None = None, *,
                 episode_orbits: float = D.EPISODE_ORBITS,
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
                 cycle_observation: str = D.CYCLE_OBSERVATION) -> None:
        # the keywords of EnvConfig.build, spelled out so that help() and IDEs show them,
        # with the defaults of defaults.ENV_KWARGS (tests/test_env_api.py holds them)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(f"render_mode must be one of {self.metadata['render_modes']} or "
                             f"None, got {render_mode!r}")
        self.render_mode = render_mode
        check_combinations(self._given, locals())  # names both settings
        self.config = EnvConfig.build(**env_keywords(locals())).keeping(self._given)
        #: Truncation after this many control intervals: ``episode_orbits`` orbits.
        self.max_episode_steps = episode_steps(self.config.step_deg, episode_orbits)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = observation_space()
        self._h = self.config.h
        self._rw = self.config.reward_weights
        self._params = self.config.params
        self._p = self._params.as_array()
        self._theta0 = 0.0
        self._k = 0
        self._x = np.zeros(4)
        self._obs = np.zeros(ob.OBS_DIM, dtype=np.float32)
        # the observation's forms (observation.OBSERVATION_FORMS), applied after the reward
        self._forms = (self.config.phase_observation, self.config.cycle_observation)
        self._converted = self._forms != ("angle", "orbit")
        self._out = np.zeros(N_OUT)
        self._psi_e = 0.0
        n = self.config.steps_per_orbit
        self._ref = np.zeros((n, 2))
        self._buf = np.zeros((n, 4))
        self._reference = "equilibrium_circular"
        self._components = REWARD_COMPONENTS[self.config.reward]
        self._last_action: np.ndarray | None = None
        self._tumbled = self._warned_after_tumble = False
        self._suite = None
        self._score_suite = score_suite
        if score_suite is not None:  # its other keywords: refused by check_combinations
            from ..suites.score import SuiteScore

            self._suite = SuiteScore(score_suite, {"step_deg": step_deg, "lift_curve": lift_curve,
                                                   "band_tol": band_tol,
                                                   "band_rate_tol": band_rate_tol})
            self.max_episode_steps = self._suite.steps
        self._window: Any = None
        self._clock: Any = None

    # -- state accessors ----------------------------------------------------------------
    @property
    def phase_observation(self) -> str:
        """Form of the observation's phase entries, ``"angle"`` or ``"eccentric"``."""
        return self.config.phase_observation

    @property
    def cycle_observation(self) -> str:
        """Form of the observation's change over the last orbit, ``"orbit"`` or ``"off"``."""
        return self.config.cycle_observation

    @property
    def params(self) -> LibrationParams:
        """Parameters of the current episode."""
        return self._params

    @property
    def theta(self) -> float:
        """Current true anomaly [rad]."""
        return self._theta0 + self._k * self._h

    @property
    def state(self) -> np.ndarray:
        """Current state ``[ψ, ψ', φ, φ']`` [rad, rad/rad] (a copy)."""
        return self._x.copy()

    # -- Gymnasium API --------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=check_seed(seed))
        if self._suite is not None:
            limit = _time_limit_of(self)
            if limit is not None and limit < self.max_episode_steps:
                raise InputError(
                    f"max_episode_steps={limit} (a TimeLimit wrapper, e.g. gym.make(..., "
                    f"max_episode_steps={limit})) is shorter than the scored episode of "
                    f"score_suite={self._score_suite!r} ({self.max_episode_steps} steps): its "
                    f"score is paid on the last step, so every return would be 0; drop "
                    f"max_episode_steps or make it >= {self.max_episode_steps}")
            if options:
                raise InputError(f"reset options {sorted(options)} are not allowed with "
                                 f"score_suite: the suite's scenario sets the start")
            options = self._suite.options()
        params, theta0, x0 = self.config.draw_start(self.np_random, options)
        self._params = params
        self._p = params.as_array()
        self._theta0 = theta0
        self._k = 0
        self._x[:] = x0
        self._reference = self.config.start_reference(self._p, theta0, self._ref)
        self._psi_e = start_member(theta0, self._x, self._p, self._ref, self._buf, self._obs)
        if self._converted:
            ob.to_forms(self._obs, *self._forms)
        self._last_action = None
        self._tumbled = self._warned_after_tumble = False
        if self._suite is not None:
            self._suite.start(theta0, self._x.copy())
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), {"theta": theta0, "orbit": 0.0, "psi_e": self._psi_e,
                                  "params": params, "reference": self._reference}

    @property
    def reference(self) -> np.ndarray:
        """The episode's reference motion on the control grid, (n, 2) ``(ψ_ref, ψ'_ref)`` at
        ``θ0 + k h`` [rad, rad/rad] (a copy; :mod:`gym_libration.reference`)."""
        return self._ref.copy()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if type(action) is np.ndarray and action.dtype.kind == "f" and action.shape == (2,):
            a = action  # a policy's float array (the hot path): only finiteness to check
            a1, a2 = float(a[0]), float(a[1])
            if not (math.isfinite(a1) and math.isfinite(a2)):
                check_array("action", action, (2,), "[a1, a2]")  # raises, naming the rule
        else:
            a = check_array("action", action, (2,), "[a1, a2]")  # the one number rule
            a1, a2 = float(a[0]), float(a[1])
        if self._tumbled:
            if not self._warned_after_tumble:  # as Gymnasium's classic_control envs do
                gym.logger.warn(
                    "You are calling 'step()' even though this environment has already "
                    "returned terminated = True (the satellite tumbled). You should always call "
                    "'reset()' once you receive 'terminated = True' -- any further steps are "
                    "undefined behavior.")
                self._warned_after_tumble = True
        theta = self._theta0 + self._k * self._h
        o = self._out
        step_member(theta, self._k, self._x, self._p, a1, a2, self._h, self._rw, self._ref,
                    self._buf, self._obs, o)
        if self._converted:
            ob.to_forms(self._obs, *self._forms)
        self._k += 1
        v = o.tolist()  # Python floats: one conversion instead of one per field
        self._psi_e = v[O_PSI_E]
        self._last_action = a
        axis = int(v[O_AXIS])
        self._tumbled = self._tumbled or axis != 0
        rewards = {name: v[slot] for name, slot in self._components}  # as the vector env
        reward = v[O_REWARD]
        truncated = self._k >= self.max_episode_steps
        if self._suite is not None:  # the scenario's score on the last step, else 0
            reward = self._suite.record(theta + self._h, self._x.copy(), (v[O_U1], v[O_U2]),
                                        axis != 0, truncated)
        info = {
            "torques": (v[O_U1], v[O_U2]), "tau_max": (v[O_TAU1], v[O_TAU2]),
            "psi_e": v[O_PSI_E], "theta": theta + self._h,
            "orbit": self._k * self._h / (2.0 * math.pi),
            "tumbled": axis != 0, "tumble_axis": AXIS_NAMES[axis], "tumble_sign": int(v[O_SIGN]),
            "reference": self._reference, "rewards": rewards,
        }
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), reward, axis != 0, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; use "
                            'gym.make("Libration-v0", render_mode="rgb_array")')
            return None
        from ..render import render_frame

        frame = render_frame(self.theta, self._x, self._params, self._psi_e, self._last_action)
        if self.render_mode == "rgb_array":
            return frame
        try:
            import pygame
        except ImportError as exc:
            raise DependencyNotInstalled(
                "render_mode='human' needs pygame-ce, a dependency of gym-libration that is "
                "missing here; run `pip install pygame-ce` (or reinstall: `pip install -e .` "
                "in the repository)") from exc
        if self._window is None:
            if not _has_display():  # headless: draw into SDL's off-screen driver
                os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
            pygame.display.init()
            self._window = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption("Libration-v0")
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        self._window.blit(pygame.surfarray.make_surface(frame.transpose(1, 0, 2)), (0, 0))
        pygame.display.flip()
        self._clock.tick(self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            import pygame

            pygame.display.quit()
            self._window = None

