"""Train a PPO or SAC agent on ``Libration-v0`` (native vector env through the SB3 adapter).

Usage (from the repository root, after ``pip install -e ".[train]"``)::

    python -m agents.cloning.train --algo ppo --env Libration-v0 --timesteps 1000000 --seed 0 --out runs/ppo-0
    python -m agents.cloning.train --algo sac ... --resume runs/sac-0/checkpoints/rl_model_200000_steps.zip

Hyperparameters come from ``agents/hyperparams/<algo>.yml`` (rl-baselines3-zoo format, keyed by
env id), the env keywords from its ``env_kwargs``: for ``Libration-v0``
``randomize="suite"``, whole scenarios of the benchmark distribution (parameters, θ0 and
initial state) at every reset (the parameters are in the observation), so one agent serves
the whole suite. Output directory::

    OUT/config.yml args.yml versions.yml   the run's configuration (algo, hyperparameters, seed,
                                           observation layout, env_version, residual base and gains, versions)
    OUT/best/    model.zip + vecnormalize.pkl + the three files + evaluation.json:
                 the model with the highest optimality score on the VALIDATION suite
                 (ties: the lower median damping time, then the higher settled fraction)
    OUT/final/   the model at the end of training (same files)
    OUT/checkpoints/  periodic checkpoints (model, VecNormalize statistics, SAC replay buffer)
    OUT/tb/      TensorBoard logs;  OUT/monitor.csv  episode returns and lengths;
    OUT/evaluations.csv  the validation history (timesteps, optimality score, median damping
                         time, capped mean, settled fraction, tumbles, ...)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.cloning.experiment import ENV_IDS, check_env_id, train
from agents.common.hyperparams import ALGOS, check_algo, load_hyperparams
from agents.common.records import portable_args
from gym_libration.inputs import parse_once


def build_parser() -> argparse.ArgumentParser:
    """Command-line options of ``python -m agents.cloning.train``."""
    p = argparse.ArgumentParser(prog="python -m agents.cloning.train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", required=True, help=f"one of {list(ALGOS)}")
    p.add_argument("--env", default="Libration-v0", help=f"one of {list(ENV_IDS)}")
    p.add_argument("--timesteps", type=int, default=None,
                   help="total env steps (default: n_timesteps of the hyperparameters)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument("--resume", type=Path, default=None, help="checkpoint .zip to continue from")
    p.add_argument("--hyperparams", type=Path, default=None,
                   help="YAML file instead of agents/hyperparams/<algo>.yml")
    p.add_argument("--eval-freq", type=int, default=None, help="env steps between validations")
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m agents.cloning.train``."""
    args = parse_once(build_parser(), argv)
    try:
        algo = check_algo(args.algo)
        check_env_id(args.env)
        timesteps = args.timesteps
        if timesteps is None:
            timesteps = int(float(load_hyperparams(algo, args.env, args.hyperparams)
                                  ["n_timesteps"]))
        best = train(algo, args.env, timesteps, args.seed, args.out, resume=args.resume,
                     hyperparams=args.hyperparams, threads=args.threads,
                     progress_bar=not args.no_progress, eval_freq=args.eval_freq,
                     argv=portable_args(vars(args)) | {"timesteps": timesteps})
    except (ValueError, FileNotFoundError) as exc:
        print(f"agents.cloning.train: error: {exc}", file=sys.stderr)
        return 2
    print(f"best model: {best}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
