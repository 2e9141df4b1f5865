"""A training run of :mod:`agents.cloning.train` as named steps (rl_zoo3's
``ExperimentManager`` shape): :class:`Experiment` sets up the hyperparameters and the env,
creates the model, warm-starts it by behaviour cloning (:mod:`agents.cloning.bc`), learns with
the validation callbacks (:mod:`agents.common.callbacks`) and saves the run's model directories
(the layout is :mod:`agents.cloning.train`'s docstring).
"""

from __future__ import annotations

import json
import re
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from agents.cloning.residual import ResidualActionVecEnv, tuned_gains
from agents.common.hyperparams import check_algo, load_hyperparams, split_hyperparams
from agents.common.records import package_versions
from gym_libration import observation as ob
from gym_libration.benchmark.residual import base_controller
from gym_libration.benchmark.sb3_models import CONFIG_FILE, MODEL_FILE, recorded_forms
from gym_libration.envs.version import ENV_VERSION

ENV_IDS = ("Libration-v0", "LibrationCircular-v0")
#: Env member ``i`` of a run with seed ``S`` is seeded ``ENV_SEED_STRIDE · S + i``, so runs of
#: consecutive seeds draw disjoint episode streams (``S + i`` would share all but one member).
ENV_SEED_STRIDE = 1000


def check_env_id(env_id: str) -> str:
    """``env_id`` or ValueError naming the supported ids."""
    if env_id not in ENV_IDS:
        raise ValueError(f"env={env_id!r} is not supported; allowed: {list(ENV_IDS)}")
    return env_id


def env_seed(seed: int, n_envs: int) -> int:
    """Base seed of the env members of a run with ``seed`` (see :data:`ENV_SEED_STRIDE`)."""
    if n_envs > ENV_SEED_STRIDE:
        raise ValueError(f"n_envs={n_envs} must be at most {ENV_SEED_STRIDE}")
    return ENV_SEED_STRIDE * seed


def make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any]) -> Any:
    """The native vector env of ``env_id`` with ``n_envs`` members as an SB3 ``VecEnv``
    (member ``i`` seeded with :func:`env_seed` ``+ i``): the id's registered vector entry point
    and defaults (``gym.spec(env_id).kwargs``; ``LibrationCircular-v0`` refuses ``e != 0``),
    ``env_kwargs`` over them."""
    from gym_libration.envs.sb3 import LibrationSB3VecEnv
    from gym_libration.envs.vector import passive_openmp_wait

    check_env_id(env_id)
    passive_openmp_wait()  # before the vector env's first parallel region
    venv = LibrationSB3VecEnv(n_envs, env_id=env_id, **env_kwargs)
    venv.seed(env_seed(seed, n_envs))
    return venv


def checkpoint_sibling(checkpoint: Path, kind: str) -> Path:
    """The ``kind`` file (``"vecnormalize"`` or ``"replay_buffer"``) that SB3's
    ``CheckpointCallback`` writes beside ``checkpoint`` (``<prefix>_<N>_steps.zip``)."""
    m = re.fullmatch(r"(.*)_(\d+)_steps\.zip", checkpoint.name)
    if not m:
        raise ValueError(f"resume checkpoint {str(checkpoint)!r} is not named "
                         f"'<prefix>_<N>_steps.zip' (as CheckpointCallback writes them)")
    return checkpoint.with_name(f"{m.group(1)}_{kind}_{m.group(2)}_steps.pkl")


class Experiment:
    """One training run in rl-baselines3-zoo's shape (its ``ExperimentManager``): the
    arguments checked at construction, then small named steps that :meth:`run` calls in
    order: :meth:`setup` (threads, seeds, hyperparameters, the run's configuration),
    :meth:`write_config`, :meth:`create_env`, :meth:`create_model` (new or resumed),
    :meth:`warm_start` (behaviour cloning), :meth:`learn` (with :meth:`callbacks`) and
    :meth:`save`. The arguments are those of :func:`train`.
    """

    def __init__(self, algo: str, env_id: str, timesteps: int, seed: int, out: Path,
                 resume: Path | None = None, hyperparams: Path | None = None, threads: int = 1,
                 progress_bar: bool = True, eval_freq: int | None = None,
                 checkpoint_freq: int | None = None, argv: dict | None = None) -> None:
        self.t0 = time.perf_counter()
        self.algo = check_algo(algo)
        self.env_id = check_env_id(env_id)
        if timesteps < 1:
            raise ValueError(f"timesteps={timesteps!r} must be a whole number in [1, inf)")
        if threads < 1:
            raise ValueError(f"threads={threads!r} must be a whole number in [1, inf)")
        for name, freq in (("eval_freq", eval_freq), ("checkpoint_freq", checkpoint_freq)):
            if freq is not None and freq < 1:  # 0 fell back to the default silently
                raise ValueError(f"{name}={freq!r} must be a whole number in [1, inf) (leave it "
                                 f"out for the hyperparameters' value)")
        if resume is not None and not Path(resume).is_file():
            raise FileNotFoundError(f"resume checkpoint {str(resume)!r} not found")
        self.timesteps, self.seed, self.out = timesteps, seed, Path(out)
        self.resume = None if resume is None else Path(resume)
        self.hyperparams, self.threads, self.progress_bar = hyperparams, threads, progress_bar
        self.eval_freq, self.checkpoint_freq, self.argv = eval_freq, checkpoint_freq, argv

    def setup(self) -> None:
        """Threads and seeds; the hyperparameters (``script`` keys and the SB3 keywords); the
        run's configuration ``config`` (written as ``config.yml``)."""
        import numba
        import torch
        from stable_baselines3.common.utils import set_random_seed

        from agents.cloning.bc import BCConfig
        from agents.common.callbacks import SELECTION_RULE

        torch.set_num_threads(self.threads)
        numba.set_num_threads(min(self.threads, numba.config.NUMBA_NUM_THREADS))
        set_random_seed(self.seed)
        hp_raw = load_hyperparams(self.algo, self.env_id, self.hyperparams)
        script, self.kwargs = split_hyperparams(hp_raw)
        self.script = script
        self.n_envs = int(script["n_envs"] or 1)
        self.eval_freq = int(self.eval_freq if self.eval_freq is not None
                             else script["eval_freq"] or 50_000)
        self.checkpoint_freq = int(self.checkpoint_freq if self.checkpoint_freq is not None
                                   else max(self.timesteps // 4, 1))
        self.norm = script["normalize"]
        residual = script["residual"]
        self.bc = BCConfig.from_script(script, float(self.kwargs.get("gamma", 0.99)))
        if self.bc is not None and residual:
            raise ValueError("bc_teacher clones a law into a pure agent; it cannot be combined "
                             "with residual (a residual agent already starts as its base law)")
        forms = recorded_forms({"env_kwargs": script["env_kwargs"]}, f"{self.algo} entry")
        phase = forms["phase_observation"]  # the laws read no cycle entry: any cycle form
        if phase != "angle" and (self.bc is not None or residual):
            raise ValueError(f"phase_observation={phase!r} with bc_teacher or residual: the "
                             f"classical laws and the teachers read the default observation; "
                             f"train such an agent from scratch (rl_zoo3)")
        self.config = {
            "algo": self.algo, "env_id": self.env_id, "env_version": ENV_VERSION,
            "seed": self.seed, "timesteps": self.timesteps,
            "env_seed": f"{ENV_SEED_STRIDE} * seed + member index",
            "hyperparams": hp_raw, "env_kwargs": script["env_kwargs"],
            "normalize": script["normalize"] or False,
            "observation": ob.layout(phase, forms["cycle_observation"]),
            "residual": residual,
            "residual_gains": tuned_gains(residual) if residual else None,
            "residual_scale": float(script["residual_scale"] or 1.0),
            "residual_gate": float(script["residual_gate"] or 0.0),
            "pure": not residual,
            "warm_start": None if self.bc is None else {
                "method": "DAgger behaviour cloning (agents.cloning.bc), training only", **vars(self.bc)},
            "actor_freeze_steps": int(script["actor_freeze_steps"] or 0),
            "bc_anchor_steps": int(script["bc_anchor_steps"] or 0),
            "selection": SELECTION_RULE,
        }

    def write_config(self) -> None:
        """``OUT/config.yml``, ``args.yml`` and ``versions.yml`` (``meta``, copied into every
        saved model directory)."""
        self.out.mkdir(parents=True, exist_ok=True)
        self.meta = {CONFIG_FILE: self.config, "args.yml": self.argv or {},
                     "versions.yml": package_versions()}
        for name, data in self.meta.items():
            (self.out / name).write_text(yaml.safe_dump(data, sort_keys=False))

    def create_env(self) -> None:
        """The training env: the native vector env (``raw``), monitored, with the residual
        wrapper and ``VecNormalize`` (a resumed run's statistics) as configured (``venv``)."""
        from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

        self.raw = make_vec_env(self.env_id, self.n_envs, self.seed, self.script["env_kwargs"])
        venv = VecMonitor(self.raw, filename=str(self.out / "monitor.csv"))
        cfg = self.config
        if cfg["residual"]:
            venv = ResidualActionVecEnv(venv, base_controller(cfg["residual"],
                                                              cfg["residual_gains"]),
                                        cfg["residual_scale"], cfg["residual_gate"])
        if self.resume is not None and self.norm:
            vn_file = checkpoint_sibling(self.resume, "vecnormalize")
            if not vn_file.is_file():
                raise FileNotFoundError(f"resume: {vn_file} (the checkpoint's VecNormalize "
                                        f"statistics) not found")
            venv = VecNormalize.load(str(vn_file), venv)
            venv.training = self.bc is None  # a cloned policy keeps the statistics it was fitted on
        elif self.norm:
            venv = VecNormalize(venv, **(self.norm if isinstance(self.norm, dict) else {}))
        self.venv = venv

    def create_model(self) -> None:
        """A new PPO/SAC model on ``venv``, or the resumed checkpoint (with SAC's replay
        buffer); the env members re-seeded (:func:`env_seed`)."""
        from stable_baselines3 import PPO, SAC

        cls = {"ppo": PPO, "sac": SAC}[self.algo]
        tb = str(self.out / "tb")
        if self.resume is not None:
            self.model = cls.load(self.resume, env=self.venv, device="cpu", tensorboard_log=tb)
            buf = checkpoint_sibling(self.resume, "replay_buffer")
            if self.algo == "sac" and buf.is_file():
                self.model.load_replay_buffer(buf)
        else:
            self.model = cls(self.script["policy"], self.venv, seed=self.seed, device="cpu",
                             verbose=0, tensorboard_log=tb, **self.kwargs)
        # the model's constructor re-seeded the env with `seed`
        self.venv.seed(env_seed(self.seed, self.n_envs))

    def warm_start(self) -> None:
        """Behaviour cloning of ``bc_teacher`` into a new model (``OUT/bc.json``); nothing
        without one or when resuming."""
        from agents.cloning.bc import behaviour_clone

        if self.bc is None or self.resume is not None:
            return
        record = behaviour_clone(self.model, self.raw, self.venv if self.norm else None,
                                 self.bc, self.seed, log=lambda m: print(m, file=sys.stderr))
        record["wall_s"] = round(time.perf_counter() - self.t0, 1)
        (self.out / "bc.json").write_text(json.dumps(record, indent=2) + "\n")
        self.venv.seed(env_seed(self.seed, self.n_envs))
        if self.norm:  # keep the statistics the clone was fitted on (the network's input scale)
            self.venv.training = False

    def callbacks(self) -> Any:
        """Checkpoints, the validation-suite selection, the actor freeze and the BC anchor."""
        from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback

        from agents.common.callbacks import BCAnchor, FreezeActor, ValidationCallback

        return CallbackList([
            CheckpointCallback(max(self.checkpoint_freq // self.n_envs, 1),
                               str(self.out / "checkpoints"), save_vecnormalize=bool(self.norm),
                               save_replay_buffer=self.algo == "sac"),
            ValidationCallback(self.out, self.config, self.meta, self.eval_freq, self.t0,
                               select_initial=self.bc is not None),
            FreezeActor(self.config["actor_freeze_steps"]),
            *([BCAnchor(self.config["bc_anchor_steps"])] if self.bc is not None else []),
        ])

    def learn(self) -> None:
        """Train up to ``timesteps`` env steps in all (a resumed run continues its count)."""
        remaining = self.timesteps - self.model.num_timesteps
        if remaining > 0:
            self.model.learn(remaining, callback=self.callbacks(), progress_bar=self.progress_bar,
                             reset_num_timesteps=self.resume is None, tb_log_name=self.algo)

    def save(self) -> Path:
        """``OUT/final`` (and ``OUT/best`` when no validation ran); the best model's directory."""
        from agents.common.callbacks import write_model_dir

        self.meta["versions.yml"]["train_wall_s"] = round(time.perf_counter() - self.t0, 1)
        write_model_dir(self.out / "final", self.model, self.model.get_vec_normalize_env(),
                        self.meta)
        if not (self.out / "best" / MODEL_FILE).is_file():  # no validation ran (tiny run)
            shutil.copytree(self.out / "final", self.out / "best", dirs_exist_ok=True)
        self.venv.close()
        return self.out / "best"

    def run(self) -> Path:
        """All the steps in order; the directory of the best model (``OUT/best``)."""
        self.setup()
        self.write_config()
        self.create_env()
        self.create_model()
        self.warm_start()
        self.learn()
        return self.save()


def train(algo: str, env_id: str, timesteps: int, seed: int, out: Path,
          resume: Path | None = None, hyperparams: Path | None = None, threads: int = 1,
          progress_bar: bool = True, eval_freq: int | None = None,
          checkpoint_freq: int | None = None, argv: dict | None = None) -> Path:
    """Train one agent (:class:`Experiment`); return the directory of the best model
    (``OUT/best``).

    :param algo: ``"ppo"`` or ``"sac"``. :param env_id: ``"Libration-v0"`` (or the circular one).
    :param timesteps: total env steps (a resumed run continues up to this total).
    :param seed: seed of the networks, the env draws and the replay sampling.
    :param out: output directory. :param resume: a checkpoint ``.zip`` to continue from.
    :param hyperparams: a YAML file instead of ``agents/hyperparams/<algo>.yml``.
    :param threads: torch and numba CPU threads (1 is fastest for these small batches).
    :param eval_freq: env steps between validations (default from the hyperparameters).
    :param checkpoint_freq: env steps between checkpoints (default: 4 per run).
    :param argv: the command line, recorded as ``args.yml``.
    """
    return Experiment(algo, env_id, timesteps, seed, out, resume=resume, hyperparams=hyperparams,
                      threads=threads, progress_bar=progress_bar, eval_freq=eval_freq,
                      checkpoint_freq=checkpoint_freq, argv=argv).run()
