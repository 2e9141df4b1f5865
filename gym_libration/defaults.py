"""Defaults of the libration environments, in one place (the env, the vector env, the scenario
files and the evaluation all read them).

Why these values (the documentation's "Defaults and why" table, ``docs/environment.md``,
repeats them):

* ``K = 0.9``: a slender axisymmetric satellite, the paper's usual case (``K ≤ 1``).
* ``e = 0.05``: a mildly elliptic low orbit, so the moving equilibrium ``ψ_e(θ)`` and the
  orbit-varying flap authority (Eq. 27) matter, while the orbit stays near-Earth.
* ``B_fp = 0.1``: a small aerodynamic coefficient at perigee, within the paper's Fig. 9 range.
* ``n = −6``, perigee 321.87 km (200 miles): the paper's atmosphere and altitude.
* ``τ_max = 2`` at perigee on both axes: the paper's worked example (Eq. 26, "about 2.0").
* control interval 3° of true anomaly: the paper's integration step (120 decisions per orbit).
* 5-orbit episodes: the paper damps within 3 orbits (Fig. 9); 5 leaves room to see settling.
* disturbance ``ψ0', φ0' ~ U[−1.5, 1.5]`` at perigee from the equilibrium: the paper's
  impulsive disturbances reach 2.0; 1.5 keeps most episodes recoverable with ``τ_max = 2``.
"""

from __future__ import annotations

from .params import PAPER_N, PAPER_PERIGEE_ALT_KM, PAPER_TAU_MAX

#: Physical parameters of ``Libration-v0`` (keyword names of the env): the environment's
#: default set (the other named set is the paper's vacuum case,
#: :data:`gym_libration.params.VACUUM`, the defaults of ``LibrationParams()``).
K = 0.9
E = 0.05
B_FP = 0.1
N_EXP = PAPER_N
PERIGEE_ALT_KM = PAPER_PERIGEE_ALT_KM
TAU_MAX = PAPER_TAU_MAX
#: Control interval [deg of true anomaly] (120 decisions per orbit).
STEP_DEG = 3.0
#: Episode length [orbits] (``max_episode_steps = 5 · 120``).
EPISODE_ORBITS = 5
#: Half-width of the uniform impulsive disturbance on ``ψ0'`` and ``φ0'`` [rad/rad].
DISTURBANCE = 1.5
#: Domain randomization ranges (uniform) when ``randomize=True``.
RANDOMIZE_RANGES = {"K": (0.5, 1.0), "e": (0.0, 0.1), "B_fp": (0.05, 0.5)}
#: Evaluation horizon of a scenario [orbits] (the metrics' default).
EVAL_ORBITS = 10
#: Damping band of the damping time (:mod:`gym_libration.metrics`) and of the
#: reward's settled test: angle tolerance [rad] and rate tolerance [rad/rad].
TOL = 0.02
RATE_TOL = 0.02

#: Flap lift curve and reward of the environments.
LIFT_CURVE = "linear"
REWARD = "min_time"
#: The min-time reward (:mod:`gym_libration.envs.reward`): tumble penalty (a tumble costs more
#: than an episode of staying up unsettled), potential shaping weight, discount and cap.
TUMBLE_PENALTY = 20.0
SHAPING_WEIGHT = 0.2
SHAPING_GAMMA = 1.0
SHAPING_CAP = 2.5
#: Knee of the potential [rad]: 0 is the plain distance (a cone), δ > 0 its pseudo-Huber form
#: (quadratic within about δ of the reference, the distance beyond).
SHAPING_KNEE = 0.0
#: Form of the observation's phase entries (:data:`gym_libration.observation.PHASE_FORMS`):
#: ``"angle"`` (cos θ, sin θ) or ``"eccentric"`` (e cos θ, e sin θ).
PHASE_OBSERVATION = "angle"
#: Form of the observation's change over the last orbit
#: (:data:`gym_libration.observation.CYCLE_FORMS`): ``"orbit"`` or ``"off"`` (the entries 0).
CYCLE_OBSERVATION = "orbit"
#: The legacy reward's weights and Huber width.
W_ANGLE = 1.0
W_RATE = 1.0
HUBER_DELTA = 0.02

#: The environments' keywords with their defaults, the one table that ``EnvConfig.build``,
#: ``LibrationEnv`` and ``LibrationVectorEnv`` (plus its ``episode_orbits``) spell out as
#: keyword-only parameters (tests/test_env_api.py holds every signature against it).
#: ``tau1_max``/``tau2_max`` ``None``: ``tau_max``; ``action_cost`` ``None``: 0 for
#: ``"min_time"``, 0.01 for ``"legacy"``.
ENV_KWARGS = {
    "K": K, "e": E, "B_fp": B_FP, "n": N_EXP, "perigee_alt_km": PERIGEE_ALT_KM,
    "tau_max": TAU_MAX, "tau1_max": None, "tau2_max": None, "lift_curve": LIFT_CURVE,
    "step_deg": STEP_DEG, "disturbance": DISTURBANCE, "randomize": False, "reward": REWARD,
    "tumble_penalty": TUMBLE_PENALTY, "action_cost": None, "shaping_weight": SHAPING_WEIGHT,
    "shaping_gamma": SHAPING_GAMMA, "shaping_cap": SHAPING_CAP, "shaping_knee": SHAPING_KNEE,
    "band_tol": TOL, "band_rate_tol": RATE_TOL, "w_angle": W_ANGLE, "w_rate": W_RATE,
    "huber_delta": HUBER_DELTA, "phase_observation": PHASE_OBSERVATION,
    "cycle_observation": CYCLE_OBSERVATION,
}
