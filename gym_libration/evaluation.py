"""One honest evaluation for every controller: policies from a SPEC string, batched rollouts
through the environment's dynamics, damping metrics (:mod:`gym_libration.metrics`).

Every policy, classical or learned, is run by :func:`rollout` through the native vector env
(:class:`~gym_libration.envs.vector.LibrationVectorEnv`, one member per scenario, one compiled
call per control interval): same dynamics (RK4 over the 3° control interval, deflection held),
same observation, same horizon (the scenario's ``orbits``, default 10). A policy only sees
observations (layout of :mod:`gym_libration.observation`) and returns flap deflections.

SPEC strings (:func:`make_policy`):

* ``none``; ``proportional:mu1=..,mu2=..`` (the paper's law, Eq. 24);
  ``pd:kp1=..,kd1=..,kp2=..,kd2=..``;
* ``tuned-proportional``, ``tuned-pd``, ``paper-proportional``: gains read from
  ``gym_libration/data/tuned_gains.json`` (keys ``proportional``, ``pd``, ``paper``);
* ``sb3:PATH``: a saved PPO or SAC model (``.zip``), normalised by ``vecnormalize.pkl`` next to
  it when present; a ``config.yml`` next to it (``agents/train.py``) is checked against the
  observation layout and, for a residual agent, adds its base law
  (:mod:`gym_libration.residual`);
* any prefix added with :func:`register_policy` (e.g. ``optimal``).
"""

from __future__ import annotations

import importlib
import json
import math
import pickle
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from . import observation as ob
from .control import PDController, ProportionalController, ZeroController
from .envs import defaults as D
from .envs.vector import LibrationVectorEnv
from .metrics import damping_metrics
from .scenarios import Scenario, load_scenarios


class Policy(Protocol):
    """SB3's ``predict`` interface, on a batch of observations (N, OBS_DIM)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


PolicyFactory = Callable[[str], Policy]
_FACTORIES: dict[str, PolicyFactory] = {}
#: Prefixes registered by optional modules, imported on first use (heavy or extra-dependent).
_PLUGINS = {"optimal": "gym_libration.optimal"}


def register_policy(prefix: str, factory: PolicyFactory, overwrite: bool = False) -> None:
    """Add a SPEC prefix: ``make_policy("prefix:ARG")`` returns ``factory("ARG")``.

    :param prefix: the text before the first ``:`` (letters, digits, ``-``, ``_``).
    :param factory: called with the text after the ``:`` (empty string when there is none).
    :param overwrite: replace an existing prefix instead of raising ``ValueError``.
    """
    if not prefix or not all(ch.isalnum() or ch in "-_" for ch in prefix):
        raise ValueError(f"policy prefix must be a non-empty word (letters, digits, -, _), "
                         f"got {prefix!r}")
    if prefix in _FACTORIES and not overwrite:
        raise ValueError(f"policy prefix {prefix!r} is already registered")
    _FACTORIES[prefix] = factory


def policy_prefixes() -> list[str]:
    """The registered SPEC prefixes (and the optional modules' ones)."""
    return sorted(set(_FACTORIES) | set(_PLUGINS))


def make_policy(spec: str) -> Policy:
    """The policy named by ``spec`` (see the module docstring); ValueError for a bad SPEC."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"policy SPEC must be a non-empty string, got {spec!r}")
    prefix, _, arg = spec.strip().partition(":")
    if prefix not in _FACTORIES and prefix in _PLUGINS:
        importlib.import_module(_PLUGINS[prefix])
    if prefix not in _FACTORIES:
        raise ValueError(f"unknown policy {prefix!r} in SPEC {spec!r}; known: {policy_prefixes()}")
    return _FACTORIES[prefix](arg)


def _gains(arg: str, names: Sequence[str], what: str) -> dict[str, float]:
    """Parse ``k1=v1,k2=v2`` into floats, the keys limited to ``names``."""
    out: dict[str, float] = {}
    for item in filter(None, (s.strip() for s in arg.split(","))):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq or key not in names:
            raise ValueError(f"{what}: expected {','.join(f'{n}=..' for n in names)}, "
                             f"got {item!r}")
        try:
            out[key] = float(val)
        except ValueError:
            raise ValueError(f"{what}: {key} must be a number, got {val!r}") from None
        if not math.isfinite(out[key]):
            raise ValueError(f"{what}: {key} must be finite, got {val!r}")
    return out


def _no_arg(name: str, arg: str) -> None:
    if arg:
        raise ValueError(f"policy {name!r} takes no argument, got {name}:{arg}")


#: Package file of the tuned baselines (written by ``agents/tune_baselines.py``).
TUNED_GAINS = "tuned_gains.json"


def tuned_gains() -> dict[str, Any]:
    """The contents of ``gym_libration/data/tuned_gains.json`` (FileNotFoundError if absent)."""
    f = resources.files("gym_libration").joinpath("data", TUNED_GAINS)
    if not f.is_file():
        raise FileNotFoundError(f"gym_libration/data/{TUNED_GAINS} not found: run "
                                f"`python -m agents.tune_baselines` to tune the baselines")
    data = json.loads(f.read_text())
    if not isinstance(data, dict) or data.get("version") != 1:
        raise ValueError(f"gym_libration/data/{TUNED_GAINS}: expected an object with version 1")
    return data


def _tuned(key: str, cls: type, names: Sequence[str]) -> PolicyFactory:
    def factory(arg: str) -> Policy:
        _no_arg(f"tuned {key}", arg)
        g = tuned_gains().get(key)
        if not isinstance(g, dict) or set(names) - set(g):
            raise ValueError(f"gym_libration/data/{TUNED_GAINS}: key {key!r} must hold "
                             f"{list(names)}")
        return cls(**{n: float(g[n]) for n in names})
    return factory


class SB3Policy:
    """A saved Stable-Baselines3 model (PPO or SAC) as a policy, with its observation
    normalisation (``vecnormalize.pkl`` beside the model) applied when present.

    :param path: the model file (``.zip``; the suffix may be omitted).
    """

    def __init__(self, path: str | Path) -> None:
        p = Path(path)
        if not p.is_file() and p.with_suffix(".zip").is_file():
            p = p.with_suffix(".zip")
        if not p.is_file():
            raise FileNotFoundError(f"sb3 model {str(path)!r} not found")
        from stable_baselines3 import PPO, SAC

        model = None
        errors = []
        for algo in (PPO, SAC):
            try:
                model = algo.load(p, device="cpu")
                break
            except Exception as exc:  # noqa: BLE001 (a zip of another algorithm)
                errors.append(f"{algo.__name__}: {type(exc).__name__}: {exc}")
        if model is None:
            raise ValueError(f"sb3 model {str(p)!r} is neither PPO nor SAC ({'; '.join(errors)})")
        shape = getattr(model.observation_space, "shape", None)
        if shape != (ob.OBS_DIM,):
            raise ValueError(f"sb3 model {str(p)!r} expects observations of shape {shape}, "
                             f"the environment gives ({ob.OBS_DIM},)")
        self.model = model
        self.path = p
        self.config = _model_config(p)
        self.normalizer = None
        vn = p.parent / "vecnormalize.pkl"
        if vn.is_file():
            with vn.open("rb") as fh:
                self.normalizer = pickle.load(fh)
            rms = getattr(self.normalizer, "obs_rms", None)
            if getattr(rms, "mean", np.zeros(ob.OBS_DIM)).shape != (ob.OBS_DIM,):
                raise ValueError(f"{vn}: observation statistics do not match shape "
                                 f"({ob.OBS_DIM},)")

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is not None and getattr(self.normalizer, "norm_obs", True):
            obs = self.normalizer.normalize_obs(obs).astype(np.float32)
        action, state = self.model.predict(obs, state=state, episode_start=episode_start,
                                           deterministic=deterministic)
        return np.asarray(action, dtype=np.float32), state

    def __repr__(self) -> str:
        return f"SB3Policy({type(self.model).__name__}, {str(self.path)!r})"


def _model_config(model_file: Path) -> dict[str, Any]:
    """``config.yml`` beside a model (written by ``agents/train.py``), ``{}`` when absent;
    ValueError when it records another observation layout than this package's."""
    cfg = model_file.parent / "config.yml"
    if not cfg.is_file():
        return {}
    import yaml

    data = yaml.safe_load(cfg.read_text()) or {}
    layout = data.get("observation")
    if layout is not None and (layout.get("dim") != ob.OBS_DIM
                               or list(layout.get("names", [])) != list(ob.NAMES)):
        raise ValueError(f"sb3 model {str(model_file)!r} was trained for the observation layout "
                         f"{layout}, this package produces {list(ob.NAMES)}; retrain it")
    return data


def _sb3(arg: str) -> Policy:
    if not arg:
        raise ValueError("policy 'sb3' needs a path: sb3:PATH")
    pol = SB3Policy(arg)
    if pol.config.get("residual"):  # a residual agent: tuned law + learned correction
        from .residual import ResidualPolicy

        return ResidualPolicy.from_config(pol, pol.config)
    return pol


def _none(arg: str) -> Policy:
    _no_arg("none", arg)
    return ZeroController()


register_policy("none", _none)
register_policy("proportional", lambda a: ProportionalController(
    **_gains(a, ("mu1", "mu2"), "proportional")))
register_policy("pd", lambda a: PDController(
    **_gains(a, ("kp1", "kd1", "kp2", "kd2"), "pd")))
register_policy("tuned-proportional", _tuned("proportional", ProportionalController,
                                             ("mu1", "mu2")))
register_policy("tuned-pd", _tuned("pd", PDController, ("kp1", "kd1", "kp2", "kd2")))
register_policy("paper-proportional", _tuned("paper", ProportionalController, ("mu1", "mu2")))
register_policy("sb3", _sb3)


@dataclass
class Rollout:
    """Trajectories of a suite, sampled at the control interval.

    ``theta`` (N, M+1) [rad], ``states`` (N, M+1, 4), ``torques`` (N, M, 2), ``rewards``
    (N, M); a member's samples past its own horizon ``steps[i]`` or past its tumble are NaN.
    """

    scenarios: list[Scenario]
    theta: np.ndarray
    states: np.ndarray
    torques: np.ndarray
    rewards: np.ndarray
    steps: np.ndarray
    tumbled: np.ndarray
    step_deg: float

    def member(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(theta, states, torques)`` of member ``i`` cut to its horizon (or its tumble)."""
        m = int(self.steps[i])
        return self.theta[i, :m + 1], self.states[i, :m + 1], self.torques[i, :m]


def rollout(policy: Policy | str, scenarios: Sequence[Scenario] | str,
            horizon_orbits: float | None = None,
            progress: Callable[[int, int], None] | None = None, **env_kwargs: Any) -> Rollout:
    """Run ``policy`` on every scenario in one batched vector env.

    :param policy: a policy (``predict``) or a SPEC string.
    :param scenarios: scenarios, or a suite name / JSON path for :func:`load_scenarios`.
    :param horizon_orbits: horizon [orbits] for all scenarios; default each scenario's ``orbits``.
    :param progress: called as ``progress(step, total)`` after every control interval.
    :param env_kwargs: environment keywords (reward weights, ``step_deg``); the parameters and
        initial states come from the scenarios.
    """
    pol = make_policy(policy) if isinstance(policy, str) else policy
    scs = load_scenarios(scenarios) if isinstance(scenarios, str) else list(scenarios)
    if not scs:
        raise ValueError("no scenarios to evaluate")
    n = len(scs)
    fixed = sorted({"randomize", "params", "autoreset_mode", "max_episode_steps"} & set(env_kwargs))
    if fixed:
        raise ValueError(f"rollout: {fixed} are set by the scenarios, not by keywords")
    step_deg = float(env_kwargs.get("step_deg", D.STEP_DEG))
    per_orbit = int(round(360.0 / step_deg))
    if horizon_orbits is not None:
        h = float(horizon_orbits)
        if not (math.isfinite(h) and 1 <= h <= 1000 and h * per_orbit == round(h * per_orbit)):
            raise ValueError(f"horizon_orbits={horizon_orbits!r} must be in [1, 1000] and a whole "
                             f"number of control intervals")
        horizons = np.full(n, int(round(h * per_orbit)))
    else:
        horizons = np.array([s.orbits * per_orbit for s in scs])
    total = int(horizons.max())
    env = LibrationVectorEnv(n, max_episode_steps=total, params=[s.params() for s in scs],
                             **env_kwargs)
    obs, _ = env.reset(seed=0, options={"theta0": [s.theta0 for s in scs],
                                        "state": [s.initial_state() for s in scs]})
    theta = np.full((n, total + 1), np.nan)
    states = np.full((n, total + 1, 4), np.nan)
    torques = np.full((n, total, 2), np.nan)
    rewards = np.full((n, total), np.nan)
    theta[:, 0] = env.theta
    states[:, 0] = env.states
    live = np.ones(n, dtype=bool)
    tumbled = np.zeros(n, dtype=bool)
    steps = horizons.copy()
    pstate = None
    episode_start = np.ones(n, dtype=bool)
    for k in range(total):
        action, pstate = pol.predict(obs, state=pstate, episode_start=episode_start,
                                     deterministic=True)
        episode_start[:] = False
        obs, r, term, _, info = env.step(np.asarray(action, dtype=np.float64).reshape(n, 2))
        live &= k < horizons
        theta[live, k + 1] = env.theta[live]
        states[live, k + 1] = env.states[live]
        torques[live, k] = info["torques"][live]
        rewards[live, k] = r[live]
        hit = live & term
        tumbled |= hit
        steps[hit] = k + 1
        live &= ~term
        if progress is not None:
            progress(k + 1, total)
        if not live.any():
            break
    return Rollout(scenarios=scs, theta=theta, states=states, torques=torques, rewards=rewards,
                   steps=steps, tumbled=tumbled, step_deg=step_deg)


def _finite_or_none(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def evaluate(policy: Policy | str, scenarios: Sequence[Scenario] | str,
             horizon_orbits: float | None = None,
             progress: Callable[[int, int], None] | None = None,
             **env_kwargs: Any) -> dict[str, Any]:
    """Evaluate ``policy`` on ``scenarios`` (:func:`rollout`, then :func:`summarize`)."""
    ro = rollout(policy, scenarios, horizon_orbits, progress, **env_kwargs)
    return summarize(ro, policy if isinstance(policy, str) else repr(policy), horizon_orbits)


def summarize(ro: Rollout, policy_name: str, horizon_orbits: float | None = None
              ) -> dict[str, Any]:
    """The JSON-ready result of a rollout.

    ``{"policy", "horizon_orbits", "step_deg", "scenarios": [{"name", "damping_time_orbits"
    (null if infinite), "tumbled", "residual_psi", "residual_phi", "control_effort",
    "return"}], "summary": {"median_damping_time_orbits" (inf counted as inf, null if the
    median is infinite), "settled_fraction", "tumbles", "n_scenarios"}}``.
    """
    rows = []
    damp = []
    for i, sc in enumerate(ro.scenarios):
        th, xs, us = ro.member(i)
        m = damping_metrics(th, xs, us, sc.params(), bool(ro.tumbled[i]))
        damp.append(m.damping_time_orbits)
        d = m.to_dict()
        rows.append({"name": sc.name, "damping_time_orbits": d["damping_time_orbits"],
                     "tumbled": m.tumbled, "residual_psi": d["residual_psi"],
                     "residual_phi": d["residual_phi"], "control_effort": m.control_effort,
                     "return": float(np.nansum(ro.rewards[i]))})
    damp_a = np.array(damp)
    orbits = sorted({s.orbits for s in ro.scenarios})
    return {
        "policy": policy_name,
        "horizon_orbits": (horizon_orbits if horizon_orbits is not None
                           else orbits[0] if len(orbits) == 1 else orbits),
        "step_deg": ro.step_deg,
        "scenarios": rows,
        "summary": {"median_damping_time_orbits": _finite_or_none(float(np.median(damp_a))),
                    "settled_fraction": float(np.mean(np.isfinite(damp_a))),
                    "tumbles": int(ro.tumbled.sum()),
                    "n_scenarios": len(rows)},
    }
