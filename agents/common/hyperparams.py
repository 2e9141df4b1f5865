"""Hyperparameters in rl-baselines3-zoo format (``agents/hyperparams/<algo>.yml``, keyed by env id).

The zoo stores ``policy_kwargs``, ``normalize`` and ``env_kwargs`` as Python-expression strings
(``"dict(net_arch=[64, 64])"``); :func:`parse_expression` evaluates them with only ``dict``,
``nn`` (``torch.nn``) and literals in scope. The env-id entry holds only keys rl_zoo3 handles
itself or passes to the SB3 constructor; the keys only :mod:`agents.cloning.train` reads
(``env_kwargs``, ``residual``, ``residual_scale``, ``residual_gate``, ``eval_freq``, the
behaviour-cloning warm start ``bc_*`` of :mod:`agents.cloning.bc`, ``actor_freeze_steps``,
``bc_anchor_steps``) sit in the
top-level section ``agents.train: {<env id>: {...}}``, which the zoo ignores.

The two paths read one file differently (:func:`load_hyperparams` says it once, the tests hold
both): rl_zoo3 reads the entry alone; :mod:`agents.cloning.train` reads the entry without the keys only
rl_zoo3 acts on (:data:`ZOO_ONLY_KEYS`), then each key of its section **replaces** the entry's
value whole. Nothing is merged key by key: the section's ``env_kwargs`` is every env keyword
``agents.cloning.train`` trains with (``randomize='suite'`` at the env's default ``shaping_weight``
0.2, where rl_zoo3 trains the entry's ``{randomize: suite, shaping_weight: 5.0}``).
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from gym_libration.benchmark.residual import BASES

#: Algorithms with a hyperparameter file.
ALGOS = ("ppo", "sac")
HYPERPARAMS_DIR = Path(__file__).resolve().parents[1] / "hyperparams"
#: Section of a hyperparameter file with the keys only agents.cloning.train reads.
SCRIPT_SECTION = "agents.train"
#: Keys handled by the training script itself (everything else goes to the SB3 constructor).
SCRIPT_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "residual",
               "residual_scale", "residual_gate", "eval_freq", "bc_teacher", "bc_rounds",
               "bc_steps", "bc_epochs", "bc_batch_size", "bc_learning_rate", "bc_noise",
               "actor_freeze_steps", "bc_anchor_steps")
#: Keys of an env-id entry that only rl_zoo3 acts on (its callbacks, its vec-env and env
#: wrappers, frame stacking): :mod:`agents.cloning.train` builds its own env and callbacks, so its
#: settings leave them out (the SB3 constructor would refuse them).
ZOO_ONLY_KEYS = ("callback", "vec_env_wrapper", "env_wrapper", "frame_stack")


def check_algo(algo: str) -> str:
    """``algo`` lower-cased, or ValueError naming the allowed algorithms."""
    a = str(algo).lower()
    if a not in ALGOS:
        raise ValueError(f"algo={algo!r} is not supported; allowed: {list(ALGOS)}")
    return a


def parse_expression(text: Any) -> Any:
    """Evaluate a zoo expression string (``dict(...)``, ``nn.Tanh``, literals); other values
    pass through unchanged."""
    if not isinstance(text, str):
        return text
    from torch import nn

    try:
        return eval(text, {"__builtins__": {}}, {"dict": dict, "nn": nn, "True": True,
                                                 "False": False, "None": None})
    except Exception as exc:  # noqa: BLE001 (report any malformed expression the same way)
        raise ValueError(f"cannot evaluate hyperparameter expression {text!r}: {exc}") from None


def load_hyperparams(algo: str, env_id: str, path: Path | None = None) -> dict[str, Any]:
    """The raw (unevaluated) hyperparameters :mod:`agents.cloning.train` trains ``env_id`` with, from
    ``<algo>.yml``: its entry without :data:`ZOO_ONLY_KEYS`, each key of the ``agents.cloning.train``
    section's entry for ``env_id`` replacing the entry's value whole (``env_kwargs`` too: not
    merged key by key; see the module docstring).

    :param path: an explicit YAML file instead of ``agents/hyperparams/<algo>.yml``.
    """
    algo = check_algo(algo)
    path = Path(path) if path is not None else HYPERPARAMS_DIR / f"{algo}.yml"
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file {str(path)!r} not found")
    data = yaml.safe_load(path.read_text()) or {}
    if env_id not in data:
        entries = sorted(k for k in data if k != SCRIPT_SECTION)
        raise ValueError(f"{path.name} has no entry for env {env_id!r}; entries: {entries}")
    hp = {k: copy.deepcopy(v) for k, v in data[env_id].items() if k not in ZOO_ONLY_KEYS}
    hp.update(copy.deepcopy((data.get(SCRIPT_SECTION) or {}).get(env_id) or {}))
    residual = hp.get("residual")
    if residual is not None and residual not in BASES:
        raise ValueError(f"residual={residual!r} must be null or one of {list(BASES)}")
    return hp


def split_hyperparams(hp: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(script, algo_kwargs)``: the script's keys (evaluated) and the SB3 constructor kwargs."""
    script = {k: hp.get(k) for k in SCRIPT_KEYS}
    script["normalize"] = parse_expression(script["normalize"]) or False
    script["env_kwargs"] = parse_expression(script["env_kwargs"]) or {}
    kwargs = {k: v for k, v in hp.items() if k not in SCRIPT_KEYS}
    if "policy_kwargs" in kwargs:
        kwargs["policy_kwargs"] = parse_expression(kwargs["policy_kwargs"])
    return script, kwargs
