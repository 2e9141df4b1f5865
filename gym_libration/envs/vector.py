"""``LibrationVectorEnv``: N satellites stepped in one compiled call (native vector env)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import defaults as D
from .. import observation as ob
from ..checks import InputError, check_array
from ..dynamics import equilibrium_pitch
from ..inputs import check_samples, check_seeds, validate
from ..integrators import AXIS_NAMES
from ..params import N_PARAMS, LibrationParams
from .config import (
    RESET_OPTIONS,
    EnvConfig,
    env_keywords,
    episode_steps,
    observation_space,
    records_given,
)
from .inputs import VectorArgs, check_combinations
from .reward import O_REWARD, REWARD_COMPONENTS
from .step import (
    N_OUT,
    O_AXIS,
    O_ORBIT,
    O_PSI_E,
    O_SIGN,
    O_TAU1,
    O_TAU2,
    O_THETA,
    O_U1,
    O_U2,
    start_batch,
)
from .threads import step_members

#: ``info["tumble_axis"]`` by the kernel's axis code.
_AXIS_NAMES = np.array(AXIS_NAMES, dtype=object)
#: Step info keys that a member reset in this step does not report.
_STEP_ONLY = ("torques", "tau_max", "tumbled", "tumble_axis", "tumble_sign")


def passive_openmp_wait() -> None:
    """Set ``OMP_WAIT_POLICY=PASSIVE`` unless the user has set it (called by the ``libration``
    CLI and the training script; the library itself leaves the process environment alone).

    numba's OpenMP workers spin-wait between parallel regions by default, and on a loaded or
    shared machine (2 cores) the spinning threads starve the working ones. The vector env does
    not use them (its own threads sleep between steps, :mod:`gym_libration.envs.threads`); the
    batch propagator (``simulate`` of a batch, stability maps) does. libgomp reads the variable
    when the first parallel region starts, so call this before it; in your own programs, set
    it in the shell (``export OMP_WAIT_POLICY=PASSIVE``) or call this first.
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def _masked(info: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """``info`` with Gymnasium's mask ``"_key"`` beside every key, recursively: the one
    read-only ``mask`` array for all of them (a step builds two or three masks, not one per
    key)."""
    out: dict[str, Any] = {}
    for key, v in info.items():
        out[key] = _masked(v, mask) if isinstance(v, dict) else v
        out["_" + key] = mask
    return out


def _all_true(n: int) -> np.ndarray:
    """A read-only all-true mask of ``n`` members, shared by every info (a view of a read-only
    array, so that its flag cannot be set back)."""
    m = np.ones(n, dtype=np.bool_)
    m.flags.writeable = False
    return m[:]


def _only(info: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """A copy of a masked ``info`` whose masks also require ``mask`` (recursively)."""
    return {key: (_only(v, mask) if isinstance(v, dict) else v & mask if key.startswith("_")
                  else v.copy()) for key, v in info.items()}


def member_info(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Member ``i``'s entries of a vector info, as the single env's info (plain Python
    values, tuples for ``torques``/``tau_max``), the masked-off keys left out."""
    out: dict[str, Any] = {}
    for key, v in info.items():
        if key.startswith("_") or not info["_" + key][i]:
            continue
        if isinstance(v, dict):
            out[key] = member_info(v, i)
        elif v.dtype == object:
            out[key] = v[i]
        elif v.ndim == 2:
            out[key] = tuple(float(x) for x in v[i])
        else:
            out[key] = v[i].item()
    return out


def per_member(key: str, v: Any) -> bool:
    """Whether reset option ``key`` holds one value per member (else one for all): a list, a
    tuple or an array of one or more dimensions (a 0-d array is one value, as the single env
    reads it)."""
    if not isinstance(v, (list, tuple, np.ndarray)) or getattr(v, "ndim", 1) == 0:
        return False
    if key != "state":
        return True
    return len(v) > 0 and (v[0] is None or np.ndim(v[0]) == 1)


class LibrationVectorEnv(VectorEnv):
    """N independent ``Libration-v0`` satellites, stepped together by one parallel compiled call.

    Member ``i`` is exactly a :class:`~gym_libration.envs.libration.LibrationEnv` under
    ``TimeLimit``: same dynamics (RK4 over the control interval), observation, reward and
    episode start, and, seeded with ``reset(seed=s)``, the same draws as a single env seeded
    with ``s + i`` (``SyncVectorEnv``'s convention).

    :param num_envs: number of satellites N (at most :data:`gym_libration.inputs.MAX_NUM_ENVS`).
    :param max_episode_steps: truncation after this many control intervals; by default
        ``episode_orbits`` orbits of ``step_deg`` intervals (600 at 3°, 1800 at 1°).
    :param episode_orbits: episode length [orbits] when ``max_episode_steps`` is not given
        (as in the single env: 5 orbits whatever ``step_deg``).
    :param params: optional per-member base parameter sets (N :class:`LibrationParams`);
        otherwise every member uses the keywords. A physical keyword (``K`` … ``lift_curve``,
        :data:`~gym_libration.envs.inputs.PHYSICAL_KEYWORDS`) beside ``params`` is refused: it
        would be ignored. Randomization (``randomize``) redraws K, e, B_fp of each member at
        each of its resets, except those given as keywords (as in the single env: a given
        ``K``, ``e`` or ``B_fp`` stays fixed).
    :param autoreset_mode: ``"NextStep"`` (default, Gymnasium 1.x: the step after a
        termination or truncation resets that member, ignores its action and returns
        reward 0 and no flags) or ``"SameStep"`` (the member is reset in the same step;
        ``info["final_obs"]``/``info["final_info"]`` with masks ``"_final_obs"``).
    The other keywords are those of ``Libration-v0``
    (:class:`~gym_libration.envs.libration.LibrationEnv`: K, e, B_fp, …, the reward's).

    ``info`` holds the single env's keys batched over members, each with Gymnasium's mask
    ``"_key"`` (as ``SyncVectorEnv`` builds it): ``torques`` and ``tau_max`` (N, 2),
    ``psi_e``, ``theta``, ``orbit``, ``tumbled``, ``tumble_axis`` (object), ``tumble_sign``,
    ``reference`` (object) and ``rewards`` (a dict of the reward form's components, each with
    its mask). A member reset in this step carries its reset info instead (``theta``,
    ``orbit``, ``psi_e``, ``reference``, ``params``), the step's keys masked off (values 0 or
    None); in ``"SameStep"`` mode ``final_obs`` (object array) and ``final_info`` (the last
    step's info, batched and masked the same way) hold what a finished member ended with.
    ``reset`` returns the single env's reset info batched the same way. A step's float
    entries (``torques`` … ``rewards``) are column views of one array that this step alone
    writes (read-only masks are shared).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    @records_given
    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None,
                 render_mode: str | None = None, params: Sequence[LibrationParams] | None = None,
                 autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, *,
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
        args = validate(VectorArgs, {"num_envs": num_envs, "max_episode_steps": max_episode_steps})
        check_combinations(self._given, locals())  # names both settings
        self.config = EnvConfig.build(**env_keywords(locals())).keeping(self._given)
        # each member holds its last orbit and its reference: the resource limit
        check_samples("num_envs x control intervals per orbit", args.num_envs,
                      self.config.steps_per_orbit)
        num_envs = args.num_envs
        max_episode_steps = (episode_steps(self.config.step_deg, episode_orbits)
                             if args.max_episode_steps is None else args.max_episode_steps)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(f"render_mode must be one of {self.metadata['render_modes']} or "
                             f"None, got {render_mode!r}")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise InputError(f"autoreset_mode must be 'NextStep' or 'SameStep', "
                             f"got {autoreset_mode!r}") from None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise InputError(f"autoreset_mode must be 'NextStep' or 'SameStep', got {mode}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        n = self.num_envs
        if params is None:
            self._base = [self.config.params] * n
        else:
            self._base = list(params) if isinstance(params, Sequence) else []  # not: 3, "K"
            if len(self._base) != n or not all(isinstance(q, LibrationParams) for q in self._base):
                raise InputError(f"params must be a sequence of {n} LibrationParams")
        self.single_action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.action_space = batch_space(self.single_action_space, n)
        self.single_observation_space = observation_space()
        self.observation_space = batch_space(self.single_observation_space, n)
        self._h = self.config.h
        self._rw = self.config.reward_weights
        self._params: list[LibrationParams] = list(self._base)
        self._P = np.ascontiguousarray([q.as_array() for q in self._base]).reshape(n, N_PARAMS)
        self._X = np.zeros((n, 4))
        nph = self.config.steps_per_orbit
        self._REF = np.zeros((n, nph, 2))
        self._BUF = np.zeros((n, nph, 4))
        self._reference = np.full(n, "equilibrium_circular", dtype=object)
        self._psi_e0 = np.zeros(n)  # ψ_e(θ0) of each member's episode (its reset info)
        self._components = REWARD_COMPONENTS[self.config.reward]
        self._theta0 = np.zeros(n)
        self._steps = np.zeros(n, dtype=np.int64)
        self._obs = np.zeros((n, ob.OBS_DIM), dtype=np.float32)
        # the observation's forms (observation.OBSERVATION_FORMS), applied after the reward
        self._forms = (self.config.phase_observation, self.config.cycle_observation)
        self._converted = self._forms != ("angle", "orbit")
        self._phi = np.zeros(n)  # potential of each member's state (the shaping term's)
        self._true = _all_true(n)  # the mask of an info key every member reports
        self._prev_done = np.zeros(n, dtype=np.bool_)
        self._no_skip = np.zeros(n, dtype=np.bool_)
        self._last_action = np.zeros((n, 2))
        self._rngs: list[np.random.Generator] | None = None

    # -- members ----------------------------------------------------------------------------
    @property
    def phase_observation(self) -> str:
        """Form of the observation's phase entries, ``"angle"`` or ``"eccentric"``."""
        return self.config.phase_observation

    @property
    def cycle_observation(self) -> str:
        """Form of the observation's change over the last orbit, ``"orbit"`` or ``"off"``."""
        return self.config.cycle_observation

    @property
    def params(self) -> list[LibrationParams]:
        """Parameters of each member's current episode."""
        return list(self._params)

    @property
    def theta(self) -> np.ndarray:
        """Current true anomaly of each member [rad]."""
        return self._theta0 + self._steps * self._h

    @property
    def states(self) -> np.ndarray:
        """Current states (N, 4) ``[ψ, ψ', φ, φ']`` (a copy)."""
        return self._X.copy()

    def _reset_members(self, idx: np.ndarray, options: list[dict[str, Any]] | None) -> None:
        """Start a new episode of each member in ``idx`` (int array) from its own generator,
        ``options[i]`` the reset options of member ``i`` (None: none). The draws and the
        reference run per member; the buffers and the observation of the start states are
        set in one compiled call (also for the members started before a draw that raised)."""
        started = 0
        try:
            for i in idx.tolist():
                params, theta0, x0 = self.config.draw_start(
                    self._rngs[i], None if options is None else options[i], self._base[i])
                self._params[i] = params
                self._P[i] = params.as_array()
                self._theta0[i] = theta0
                self._X[i] = x0
                self._reference[i] = self.config.start_reference(self._P[i], theta0,
                                                                 self._REF[i])
                started += 1
        finally:
            done = idx[:started]
            self._steps[done] = 0
            self._last_action[done] = 0.0
            start_batch(done, self._theta0, self._X, self._P, self._rw, self._REF, self._BUF,
                        self._phi, self._obs, self._psi_e0)
            if self._converted:
                self._obs[done] = ob.convert(self._obs[done], *self._forms)

    def _member_options(self, options: Mapping[str, Any] | None) -> list[dict[str, Any]]:
        """Split vector reset options into per-member ones: each key holds one value for all
        members or a sequence of N (``None`` entries leave that member's default)."""
        n = self.num_envs
        per: list[dict[str, Any]] = [{} for _ in range(n)]
        if options is None or (isinstance(options, Mapping) and not options):
            return per
        if not isinstance(options, Mapping):
            raise InputError(f"reset options must be a dict with keys {list(RESET_OPTIONS)}, "
                             f"got {type(options).__name__}")
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:  # each member's options are then checked by inputs.ResetOptions
            raise InputError(f"unknown reset option(s) {unknown}; allowed: {list(RESET_OPTIONS)}")
        for key, v in options.items():
            if v is None:
                continue
            if per_member(key, v):
                vals = list(v)
            else:
                vals = [v] * n
            if len(vals) != n:
                raise InputError(f"reset option {key!r} must hold one value or {n}, got "
                                 f"{len(vals)}")
            for i in range(n):
                per[i][key] = vals[i]
        return per

    # -- Gymnasium API ------------------------------------------------------------------------
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every member: ``seed`` an int (member ``i`` seeded with ``seed + i``), N seeds
        (``None`` entries keep that member's generator) or None; ``options`` as in
        :meth:`_member_options`."""
        n = self.num_envs
        if seed is None:
            if self._rngs is None:
                self._rngs = [seeding.np_random(None)[0] for _ in range(n)]
            super().reset(seed=None)
        else:
            seeds = check_seeds(seed, n)  # ints >= 0: no float truncated, no string split
            # a None entry keeps that member's generator (fresh entropy before its first reset)
            old = self._rngs or [None] * n
            self._rngs = [seeding.np_random(s)[0] if s is not None
                          else old[i] if old[i] is not None else seeding.np_random(None)[0]
                          for i, s in enumerate(seeds)]
            super().reset(seed=seeds[0])
        self._reset_members(np.arange(n), self._member_options(options))
        self._prev_done[:] = False
        info = _masked({"theta": self._theta0.copy(), "orbit": np.zeros(n),
                        "psi_e": self._psi_e0.copy(),
                        "params": np.array(self._params + [None], dtype=object)[:n],
                        "reference": self._reference.copy()}, self._true)
        return self._obs.copy(), info

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                                 dict[str, Any]]:
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        A = check_array("actions", actions, (self.num_envs, 2))  # the one number rule
        next_step = self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        skip = self._prev_done if next_step else self._no_skip
        out = np.empty((self.num_envs, N_OUT))  # this step's: the info's arrays are views
        step_members(self._theta0, self._steps, self._X, self._P, A, self._h, self._rw, self._REF,
                     self._BUF, self._phi, skip, self._obs, out)
        if self._converted:  # the rows stepped (a skipped one is started below)
            live = np.flatnonzero(~skip)
            self._obs[live] = ob.convert(self._obs[live], *self._forms)
        self._steps += 1
        if self.render_mode is not None:
            self._last_action[:] = np.clip(A, -1.0, 1.0)
        terminated = out[:, O_AXIS] != 0.0
        truncated = self._steps >= self.max_episode_steps
        rewards = out[:, O_REWARD].copy()
        info: dict[str, Any] = _masked({
            "torques": out[:, O_U1:O_U2 + 1], "tau_max": out[:, O_TAU1:O_TAU2 + 1],
            "psi_e": out[:, O_PSI_E], "theta": out[:, O_THETA], "orbit": out[:, O_ORBIT],
            "tumbled": terminated.copy(),
            "tumble_axis": (_AXIS_NAMES[out[:, O_AXIS].astype(np.int64)] if terminated.any()
                            else np.empty(self.num_envs, dtype=object)),
            "tumble_sign": out[:, O_SIGN].astype(np.int64),
            "reference": self._reference.copy(),
            "rewards": {name: out[:, slot] for name, slot in self._components},
        }, self._true)
        if next_step:
            idx = np.flatnonzero(skip)  # their rows of ``out`` are zeros, their flags False
            if idx.size:
                self._reset_members(idx, None)
                truncated[idx] = False
                self._reset_info(info, idx, stepped=False)
            self._prev_done = terminated | truncated
        else:
            done = np.flatnonzero(terminated | truncated)
            if done.size:
                mask = np.zeros(self.num_envs, dtype=np.bool_)
                mask[done] = True
                final_obs = np.empty(self.num_envs, dtype=object)
                final_info = _only(info, mask)
                for i in done:
                    final_obs[i] = self._obs[i].copy()
                self._reset_members(done, None)
                self._reset_info(info, done, stepped=True)
                info.update({"final_obs": final_obs, "_final_obs": mask,
                             "final_info": final_info, "_final_info": mask.copy()})
        return self._obs.copy(), rewards, terminated, truncated, info

    def _reset_info(self, info: dict[str, Any], idx: np.ndarray, stepped: bool) -> None:
        """Replace the step info of members ``idx``, reset in this step, by their reset info
        (as ``SyncVectorEnv`` reports an autoreset member): the step's keys masked off, and
        their values cleared where the members did step (``stepped``, ``"SameStep"``; a
        skipped member's are zeros already)."""
        keep = np.ones(self.num_envs, dtype=np.bool_)  # the members that report a step
        keep[idx] = False
        keep.flags.writeable = False
        for key in _STEP_ONLY:
            if stepped:
                info[key][idx] = None if info[key].dtype == object else 0
            info["_" + key] = keep
        for name in list(info["rewards"]):
            if not name.startswith("_"):
                if stepped:
                    info["rewards"][name][idx] = 0.0
                info["rewards"]["_" + name] = keep
        info["_rewards"] = keep
        info["theta"][idx] = self._theta0[idx]
        if stepped:
            info["orbit"][idx] = 0.0
        info["psi_e"][idx] = self._psi_e0[idx]
        info["reference"][idx] = self._reference[idx]
        params = np.empty(self.num_envs, dtype=object)
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        for i in idx.tolist():
            params[i] = self._params[i]
        mask[idx] = True
        info["params"], info["_params"] = params, mask

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One ``rgb_array`` frame per member (see :mod:`gym_libration.render`)."""
        if self.render_mode is None:
            return None
        from ..render import render_frame

        return tuple(render_frame(float(t), self._X[i], self._params[i],
                                  equilibrium_pitch(float(t), self._P[i]), self._last_action[i])
                     for i, t in enumerate(self.theta))
