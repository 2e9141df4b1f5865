"""SB3 callbacks of both training paths: for :mod:`agents.cloning.train`, validation-suite
model selection and the actor freeze that lets a critic catch up with a cloned policy
(imported by ``train()`` only, so that ``--help`` needs no torch); for rl_zoo3's runs (named by
the zoo entries' ``callback:``), :class:`BestVecNormalize`, :class:`SameObservation` and
:class:`WallClockLimit`."""

from __future__ import annotations

import csv
import json
import math
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.callbacks import BaseCallback

from agents.common.actor import policy_parameters
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.optimal import cached_bound
from gym_libration.benchmark.sb3_models import (
    MODEL_FILE,
    VECNORMALIZE_FILE,
    SB3Policy,
    observed_form,
)
from gym_libration.checks import InputError
from gym_libration.observation import DEFAULT_FORMS, OBSERVATION_FORMS
from gym_libration.suites.bounds import bounds_for
from gym_libration.suites.scenarios import load_scenarios

#: Scenario suite the evaluation callback selects the best model on (never the standard suite).
SELECTION_SUITE = "validation"
#: The selection rule, recorded in each run's config.yml.
SELECTION_RULE = (f"highest optimality score on the '{SELECTION_SUITE}' suite (its shipped "
                  f"minimum-time bounds), ties and suites without bounds by the lowest median "
                  f"damping time")


def selection_key(summary: dict[str, Any]) -> tuple[float, float, float]:
    """Lower is better: (−optimality score, median damping time [orbits], −settled fraction);
    a null score or median counts as the worst."""
    score = summary.get("optimality_score")
    med = summary.get("median_damping_time_orbits")
    return (-(float(score) if score is not None else -math.inf),
            math.inf if med is None else float(med), -float(summary.get("settled_fraction", 0)))


def write_model_dir(folder: Path, model: Any, venv_norm: Any, meta: dict[str, dict]) -> None:
    """Save ``model.zip`` (+ ``vecnormalize.pkl``) and the run's yml files into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / MODEL_FILE)
    if venv_norm is not None:
        venv_norm.save(str(folder / VECNORMALIZE_FILE))
    for name, data in meta.items():
        (folder / name).write_text(yaml.safe_dump(data, sort_keys=False))


class ValidationCallback(BaseCallback):
    """At the start and every ``eval_freq`` env steps: evaluate on the validation suite; keep
    the best model (:func:`selection_key`) in ``OUT/best``.

    :param select_initial: whether the model before any RL update may be selected (a pure,
        behaviour-cloned network: yes; a residual agent, whose untrained model is its base law:
        no).
    """

    def __init__(self, out: Path, config: dict, meta: dict, eval_freq: int, t0: float,
                 select_initial: bool = False) -> None:
        super().__init__()
        self.out = Path(out)
        self.config = config
        self.meta = meta
        self.eval_freq = eval_freq
        self.t0 = t0
        self.select_initial = select_initial
        self.scenarios = load_scenarios(SELECTION_SUITE)
        # The bounds are fixed for the whole run (the on-disk cache may fill meanwhile), so
        # that every evaluation of a run is scored on the same scenarios.
        self.bounds = dict(zip((s.name for s in self.scenarios), bounds_for(self.scenarios,
                                                                            cached=cached_bound)))
        self.best: tuple[float, float, float] = (math.inf, math.inf, math.inf)
        self.last = -eval_freq
        self.history = self.out / "evaluations.csv"

    def _on_training_start(self) -> None:
        self.last = self.num_timesteps - self.eval_freq  # evaluate the initial model too
        if not self.history.exists():
            self.history.write_text("timesteps,optimality_score,median_damping_time_orbits,"
                                    "mean_damping_time_capped_orbits,settled_fraction,tumbles,"
                                    "wall_s\n")
        best_json = self.out / "best" / "evaluation.json"
        if best_json.is_file():  # resumed run: keep the best so far
            self.best = selection_key(json.loads(best_json.read_text())["summary"])

    def _on_step(self) -> bool:
        if self.num_timesteps - self.last >= self.eval_freq:
            self.last = self.num_timesteps
            self.evaluate()
        return True

    def _on_training_end(self) -> None:
        if self.num_timesteps != self.last:
            self.evaluate()

    def evaluate(self) -> None:
        norm = self.model.get_vec_normalize_env()
        s = evaluate(SB3Policy.live(self.model, norm, self.config), self.scenarios,
                     bounds=self.bounds)["summary"]
        key = selection_key(s)
        for k in ("optimality_score", "median_damping_time_orbits",
                  "mean_damping_time_capped_orbits", "settled_fraction", "tumbles"):
            v = s.get(k)
            self.logger.record(f"eval/{k}", float("nan") if v is None else v)
        with self.history.open("a", newline="") as fh:
            csv.writer(fh).writerow([self.num_timesteps, s.get("optimality_score"),
                                     s["median_damping_time_orbits"],
                                     s.get("mean_damping_time_capped_orbits"),
                                     s["settled_fraction"], s["tumbles"],
                                     round(time.perf_counter() - self.t0, 1)])
        eligible = self.select_initial or self.num_timesteps >= self.eval_freq
        if eligible and key < self.best:
            self.best = key
            write_model_dir(self.out / "best", self.model, norm, self.meta)
            (self.out / "best" / "evaluation.json").write_text(json.dumps(
                {"suite": SELECTION_SUITE, "timesteps": self.num_timesteps, "summary": s},
                indent=2) + "\n")


class FreezeActor(BaseCallback):
    """Hold the actor's weights for the first ``steps`` env steps, so that the critic learns
    the value of a cloned policy before the policy gradient moves it.

    PPO's and SAC's optimizers skip parameters without gradients, so the actor stays exactly
    as it was while ``requires_grad`` is off.
    """

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = int(steps)
        self.frozen = False

    def _set(self, frozen: bool) -> None:
        for q in policy_parameters(self.model, log_std=True):
            q.requires_grad_(not frozen)
        self.frozen = frozen

    def _on_training_start(self) -> None:
        if self.num_timesteps < self.steps:
            self._set(True)

    def _on_step(self) -> bool:
        if self.frozen and self.num_timesteps >= self.steps:
            self._set(False)
        return True

    def _on_rollout_end(self) -> None:
        self._on_step()


class BCAnchor(BaseCallback):
    """Pull the policy back toward the behaviour-cloned one after every update: an L2 anchor,
    ``min ‖μ(s) − μ_BC(s)‖²`` over states of the latest rollout (PPO) or replay samples (SAC),
    ``steps`` Adam steps of ``lr`` per update on minibatches of the algorithm's batch size. It
    keeps the fine-tuning in a trust region around the cloned policy, whose quality the
    validation suite has measured.
    """

    def __init__(self, steps: int, lr: float = 1e-4) -> None:
        super().__init__()
        self.steps = int(steps)
        self.lr = float(lr)
        self.batch_size = 0
        self.anchor: Any = None
        self.opt: Any = None
        self.updates = 0

    def _on_training_start(self) -> None:
        import torch

        self.batch_size = int(self.model.batch_size)
        pol = self.model.policy
        self.anchor = type(pol)(**pol._get_constructor_parameters()).to(self.model.device)
        self.anchor.load_state_dict(pol.state_dict())
        self.anchor.eval()
        for q in self.anchor.parameters():
            q.requires_grad_(False)
        self.opt = torch.optim.Adam(policy_parameters(self.model), lr=self.lr)

    def _observations(self) -> Any:
        import torch

        m = self.model
        if hasattr(m, "rollout_buffer"):  # PPO: the rollout the last update used
            obs = m.rollout_buffer.observations.reshape(-1, m.rollout_buffer.obs_shape[0])
            idx = np.random.default_rng(self.updates).integers(0, len(obs), self.batch_size)
            return torch.as_tensor(obs[idx], device=m.device)
        return m.replay_buffer.sample(self.batch_size, env=m._vec_normalize_env).observations

    def _pull(self) -> None:
        import torch

        if self.steps <= 0 or self.anchor is None:
            return
        if any(not q.requires_grad for q in self.model.policy.parameters()):
            return  # the actor is frozen (FreezeActor): nothing has moved yet
        for _ in range(self.steps):
            obs = self._observations()
            with torch.no_grad():
                target = self.anchor._predict(obs, deterministic=True)
            loss = torch.mean((self.model.policy._predict(obs, deterministic=True) - target) ** 2)
            self.opt.zero_grad()
            loss.backward()
            self.opt.step()
        self.updates += 1
        self.logger.record("train/bc_anchor_mse", float(loss.detach()))

    def _on_rollout_start(self) -> None:  # after each PPO update / between SAC rollouts
        if self.model.num_timesteps > 0:
            self._pull()

    def _on_step(self) -> bool:
        return True


class WallClockLimit(BaseCallback):
    """Stop ``learn`` once ``seconds`` of wall-clock time have passed since it started.

    For rl_zoo3's ``-optimize``, whose sampler can draw settings (PPO ``batch_size`` 4 with
    20 epochs) that would take hours for the trial's step budget: named in the study's command,
    ``--hyperparams callback:"[{'agents.common.callbacks.WallClockLimit': {'seconds': 600}}]"``, every
    trial stops at the limit and is scored by its last evaluation (Optuna prunes one that
    reached none). Not part of any training configuration.
    """

    def __init__(self, seconds: float) -> None:
        super().__init__()
        if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0):
            raise ValueError(f"{type(self).__name__}: seconds={seconds!r} must be a number in "
                             f"(0, inf)")
        self.seconds = float(seconds)
        self.t0 = 0.0

    def _on_training_start(self) -> None:
        self.t0 = time.perf_counter()

    def _on_step(self) -> bool:
        return time.perf_counter() - self.t0 < self.seconds


class CpuTimeLimit(WallClockLimit):
    """Stop ``learn`` once the process has used ``seconds`` of CPU time since it started.

    :class:`WallClockLimit` measured in CPU seconds (``time.process_time``), so that a trial's
    budget is the same whether it runs alone on a core or beside other jobs (on a shared
    2-core machine a wall-clock limit cuts the same settings at different step counts). Named
    in a study's command, ``--hyperparams callback:"[{'agents.common.callbacks.CpuTimeLimit':
    {'seconds': 60}}]"``; the evaluations inside ``learn`` count too.
    """

    def _on_training_start(self) -> None:
        self.t0 = time.process_time()

    def _on_step(self) -> bool:
        return time.process_time() - self.t0 < self.seconds


class BestVecNormalize(BaseCallback):
    """Keep the observation statistics of rl_zoo3's ``best_model.zip``.

    The zoo's ``EvalCallback`` saves ``best_model.zip`` and, on each new best, the
    ``VecNormalize`` statistics to ``<run>/<env>/vecnormalize.pkl``; when training ends the zoo
    overwrites that file with the final statistics, so the best model would be evaluated with
    statistics of a later time. Named in the zoo entry's ``callback``, this copies the file, as it
    stands when ``learn`` ends (the last new best's), to ``vecnormalize_best.pkl`` beside it,
    which ``libration evaluate --policy sb3:<run>/best_model.zip`` reads
    (:func:`gym_libration.benchmark.sb3_models.sb3_run_files`). The run directory is the one
    the training env's monitor files are written to (the native vector env's ``VecMonitor``
    or the single envs' ``Monitor``).
    """

    FILE = "vecnormalize_best.pkl"

    def _params_dir(self) -> Path | None:
        env: Any = self.model.get_env()
        writer = None
        while env is not None and writer is None:  # VecMonitor, or a single env's Monitor
            writer = getattr(env, "results_writer", None) or getattr(
                getattr(env, "envs", [None])[0], "results_writer", None)
            env = getattr(env, "venv", None)
        handle = getattr(writer, "file_handler", None)
        if handle is None:
            return None
        run = Path(handle.name).parent
        sub = run / run.name.rsplit("_", 1)[0]
        return sub if sub.is_dir() else None

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        d = self._params_dir()
        if d is not None and (d / "vecnormalize.pkl").is_file():
            shutil.copy2(d / "vecnormalize.pkl", d / self.FILE)


class SameObservation(BaseCallback):
    """Refuse, when training starts, an eval env that observes otherwise than the training env.

    rl_zoo3 builds its eval env from ``--eval-env-kwargs`` alone (``score_suite:'validation'``),
    not from the entry's ``env_kwargs``; an entry with ``phase_observation: eccentric`` (or
    ``cycle_observation: "off"``) whose eval env observes the default form would score, and
    select the best model, on an observation the agent never saw. Named in the zoo entry's
    ``callback``, this compares each observation form of the training env
    (:data:`~gym_libration.observation.OBSERVATION_FORMS`) with every ``EvalCallback``'s eval
    env and raises an ``InputError`` naming the keyword to add.
    """

    def _on_training_start(self) -> None:
        for key in OBSERVATION_FORMS:
            train = observed_form(self.training_env, key) or DEFAULT_FORMS[key]
            for cb in getattr(self.locals.get("callback"), "callbacks", []):
                eval_env = getattr(cb, "eval_env", None)
                if eval_env is None:
                    continue
                seen = observed_form(eval_env, key) or DEFAULT_FORMS[key]
                if seen != train:
                    raise InputError(
                        f"the training env observes {key}={train!r} but the eval env "
                        f"{seen!r}, so the evaluation would score an observation the agent "
                        f"never sees; add {key}:\"'{train}'\" to --eval-env-kwargs")

    def _on_step(self) -> bool:
        return True
