"""Stable-Baselines3 agents for ``Libration-v0``: hyperparameters (rl-baselines3-zoo format),
training (:mod:`agents.train`), baseline tuning (:mod:`agents.tune_baselines`) and the shipped
models (``agents/trained/{ppo,sac}/``).

Run the modules from the repository root after ``pip install -e ".[train]"``, e.g.
``python -m agents.train --algo ppo --env Libration-v0 --timesteps 300000 --seed 0 --out runs/ppo``.
"""
