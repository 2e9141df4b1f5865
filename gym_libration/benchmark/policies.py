"""The SPEC registry: policies with SB3's ``predict`` interface named by a string
(:func:`make_policy`, :func:`register_policy`).

The policies themselves live in modules named after them, and are importable from here too:

* :mod:`.laws`: the compiled control laws as policies on the observation
  (:class:`ProportionalController`, :class:`PDController`, :class:`TrackingPDController`,
  :class:`ZeroController`);
* :mod:`.tuned`: the tuned baselines, read from ``gym_libration/data/tuned_gains.json`` by
  :func:`tuned_gains`, the one reader of that file, and the table :data:`TUNED_LAWS`;
* :mod:`.sb3_models`: saved or live Stable-Baselines3 models (:class:`SB3Policy`,
  :func:`sb3_run_files`);
* :mod:`.residual`: residual agents (:class:`ResidualPolicy`: a tuned law plus a learned
  correction).

SPEC strings (:func:`make_policy`):

* ``none``; ``proportional:mu1=..,mu2=..`` (the paper's law, Eq. 24);
  ``pd:kp1=..,kd1=..,kp2=..,kd2=..``; ``tracking-pd:kp1=..,kd1=..,kp2=..,kd2=..`` (every
  gain, each once: nothing is filled in, so the SPEC names what ran);
* ``tuned-proportional``, ``tuned-pd``, ``tuned-tracking-pd``, ``paper-proportional``: gains
  read from ``gym_libration/data/tuned_gains.json`` (keys ``proportional``, ``pd``,
  ``tracking_pd``, ``paper``; :data:`TUNED_LAWS`);
* ``sb3:PATH[,config=FILE|none][,vecnormalize=FILE|none][,algo=ppo|sac]``: a saved PPO or SAC
  model (``.zip``, or a directory holding ``model.zip``) with its run's ``config.yml`` and
  ``vecnormalize.pkl``, found beside the model, in its training run (checkpoints) or in
  rl_zoo3's layout (:func:`sb3_run_files`), else refused unless named. The config is checked
  against the observation layout and, for a residual agent, adds its base law
  (:class:`ResidualPolicy`). SB3 zips and ``vecnormalize.pkl`` are pickles: loading one
  runs its code, so load only files you trust;
* any prefix added with :func:`register_policy`; ``optimal`` (the minimum-time replay,
  :mod:`gym_libration.benchmark.optimal`) is registered on first use.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from ..checks import check_number
from . import sb3_models
from .inputs import spec_number
from .laws import PDController, ProportionalController, TrackingPDController, ZeroController
from .residual import BASES, ResidualPolicy, base_controller, check_scale, compose, gate
from .sb3_models import SB3_ALGOS, SB3_OPTIONS, SB3Policy, sb3_run_files
from .tuned import TUNED_GAINS, TUNED_LAWS, TunedLaw, tuned_gains


class Policy(Protocol):
    """SB3's ``predict`` interface, on a batch of observations (N, OBS_DIM)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


PolicyFactory = Callable[[str], Policy]
_FACTORIES: dict[str, PolicyFactory] = {}
#: Prefixes of optional modules, ``"module:factory"``: the module is imported and the factory
#: registered on first use (heavy or extra-dependent; nothing registers itself at import).
_PLUGINS = {"optimal": "gym_libration.benchmark.optimal:policy_factory"}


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
        module, _, name = _PLUGINS[prefix].partition(":")
        register_policy(prefix, getattr(importlib.import_module(module), name))
    if prefix not in _FACTORIES:
        raise ValueError(f"unknown policy {prefix!r} in SPEC {spec!r}; known: {policy_prefixes()}")
    return _FACTORIES[prefix](arg)


def _gains(arg: str, names: Sequence[str], what: str) -> dict[str, float]:
    """Parse ``k1=v1,k2=v2`` into floats: every key of ``names`` exactly once (a repeated key
    or a missing gain is a ValueError: no gain is filled in unseen, none silently replaced),
    each value a number as JSON writes one (:func:`~.inputs.spec_number`: ``1_0`` is refused,
    not read as 10)."""
    out: dict[str, float] = {}
    form = ",".join(f"{n}=.." for n in names)
    for item in filter(None, (s.strip() for s in arg.split(","))):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq or key not in names:
            raise ValueError(f"{what}: expected {form}, got {item!r}")
        if key in out:
            raise ValueError(f"{what}: {key} is given twice in {what}:{arg}; give each gain "
                             f"once ({what}:{form})")
        # one rule for every gain (CLI, SPEC, the tuned files, the laws), written as in JSON
        out[key] = check_number(f"{what}: {key}", spec_number(val, f"{what}: {key}"), 0.0)
    missing = [n for n in names if n not in out]
    if missing:
        raise ValueError(f"{what}: missing gain(s) {', '.join(missing)} in {what}:{arg}; "
                         f"give every gain ({what}:{form})")
    return out


def _no_arg(name: str, arg: str) -> None:
    if arg:
        raise ValueError(f"policy {name!r} takes no argument, got {name}:{arg}")


def _tuned(t: TunedLaw) -> PolicyFactory:
    def factory(arg: str) -> Policy:
        _no_arg(t.spec, arg)
        return t.policy(**t.gains())
    return factory


def _none(arg: str) -> Policy:
    _no_arg("none", arg)
    return ZeroController()


def _law(name: str, cls: type, names: Sequence[str]) -> PolicyFactory:
    return lambda arg: cls(**_gains(arg, names, name))


register_policy("none", _none)
register_policy("proportional", _law("proportional", ProportionalController, ("mu1", "mu2")))
register_policy("pd", _law("pd", PDController, ("kp1", "kd1", "kp2", "kd2")))
register_policy("tracking-pd", _law("tracking-pd", TrackingPDController,
                                    ("kp1", "kd1", "kp2", "kd2")))
for _t in TUNED_LAWS.values():
    register_policy(_t.spec, _tuned(_t))
register_policy("sb3", sb3_models.from_spec)

__all__ = ["BASES", "PDController", "Policy", "PolicyFactory", "ProportionalController",
           "ResidualPolicy", "SB3Policy", "SB3_ALGOS", "SB3_OPTIONS", "TUNED_GAINS",
           "TUNED_LAWS", "TrackingPDController", "TunedLaw", "ZeroController", "base_controller",
           "check_scale", "compose", "gate", "make_policy", "policy_prefixes",
           "register_policy", "sb3_run_files", "tuned_gains"]
