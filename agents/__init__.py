"""Stable-Baselines3 agents for ``Libration-v0`` (the repository's, not installed), one folder
per pipeline over one shared library:

==================  ==========================================================================
``zoo/``            from scratch with rl_zoo3 (``python -m rl_zoo3.train --conf-file
                    agents/hyperparams/ppo.yml ...``): ``python -m agents.zoo.ship RUN...``
                    scores the runs and ships the best seed (``agents/trained/scratch-*``)
``cloning/``        behaviour cloning, then RL fine-tuning: ``python -m agents.cloning.train``
                    (the ``agents.train`` sections of the hyperparameter files) over its run
                    of named steps (``experiment``), its warm start
                    (``bc``), the residual training wrapper (``residual``), the seeds' results
                    and the model to ship (``python -m agents.cloning.ship``), the training
                    curves (``python -m agents.cloning.curves``)
``distillation/``   the minimum-time optimizer distilled: ``python -m agents.distillation.distill``
                    (DAgger on the optimizer's labels), then ``python -m
                    agents.distillation.finetune`` (ARS on the optimality score): the shipped
                    ``agents/trained/{ppo,sac}``; what both read (``teacher``: settings,
                    training scenarios, the optimizer's solves)
``baselines/``      the classical laws tuned on the validation suite
                    (``python -m agents.baselines.tune``)
``common/``         what the pipelines share: the hyperparameter files and their two readers
                    (``hyperparams``), the normalisation folded into a network (``fold``,
                    ``python -m agents.common.fold``), where the actor sits in an SB3 model
                    (``actor``), the records a run writes (``records``),
                    the SB3 callbacks of both training paths (``callbacks``: the zoo entries
                    name ``agents.common.callbacks.BestVecNormalize``)
==================  ==========================================================================

Run the modules from the repository root after ``pip install -e ".[train]"``. The module
paths of 0.4.0 (``agents.train``, ``agents.distill``, ...) fail to import with an error that
names the new one.
"""

from gym_libration._moved import install as _install

#: The 0.4.0 module paths → their 0.5.0 homes.
MOVED = {
    "agents.train": "agents.cloning.train",
    "agents.bc": "agents.cloning.bc",
    "agents.wrappers": "agents.cloning.residual",
    "agents.seeds": "agents.cloning.ship",
    "agents.plot_training": "agents.cloning.curves",
    "agents.scratch": "agents.zoo.ship",
    "agents.distill": "agents.distillation.distill",
    "agents.finetune": "agents.distillation.finetune",
    "agents.tune_baselines": "agents.baselines.tune",
    "agents.fold": "agents.common.fold",
    "agents.zoo_config": "agents.common.hyperparams",
    "agents.callbacks": "agents.common.callbacks",
}
_install(MOVED)
