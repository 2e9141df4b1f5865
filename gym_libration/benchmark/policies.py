"""Policies with SB3's ``predict`` interface, and the SPEC strings that name them.

* the compiled control laws of :mod:`gym_libration.control` as policies on the observation
  (:class:`ProportionalController`, :class:`PDController`, :class:`TrackingPDController`,
  :class:`ZeroController`);
* the tuned baselines, read from ``gym_libration/data/tuned_gains.json`` by
  :func:`tuned_gains`, the one reader of that file;
* saved or live Stable-Baselines3 models (:class:`SB3Policy`) and residual agents
  (:class:`ResidualPolicy`: a tuned law plus a learned correction);
* the SPEC registry (:func:`make_policy`, :func:`register_policy`).

SPEC strings (:func:`make_policy`):

* ``none``; ``proportional:mu1=..,mu2=..`` (the paper's law, Eq. 24);
  ``pd:kp1=..,kd1=..,kp2=..,kd2=..``; ``tracking-pd:kp1=..,kd1=..,kp2=..,kd2=..``;
* ``tuned-proportional``, ``tuned-pd``, ``tuned-tracking-pd``, ``paper-proportional``: gains
  read from ``gym_libration/data/tuned_gains.json`` (keys ``proportional``, ``pd``,
  ``tracking_pd``, ``paper``);
* ``sb3:PATH[,config=FILE|none][,vecnormalize=FILE|none][,algo=ppo|sac]``: a saved PPO or SAC
  model (``.zip``, or a directory holding ``model.zip``) with its run's ``config.yml`` and
  ``vecnormalize.pkl``, found beside the model, in its training run (checkpoints) or in
  rl_zoo3's layout (:func:`sb3_run_files`), else refused unless named. The config is checked
  against the observation layout and, for a residual agent, adds its base law
  (:class:`ResidualPolicy`). SB3 zips and ``vecnormalize.pkl`` are pickles: loading one
  runs its code, so load only files you trust;
* any prefix added with :func:`register_policy`; ``optimal`` (the minimum-time replay,
  :mod:`gym_libration.benchmark.optimal`) is registered on first use.

Residual agents act as ``a = clip(a_base(o) + s · g(o) · a_π(o), −1, 1)`` [-], with
``a_base`` a tuned law evaluated on the raw observation ``o``, ``a_π ∈ [−1, 1]`` the
network's output, ``s`` the residual scale and the gate ``g(o) = min(1, r/r_0)``,
``r = √((ψ−ψ_e)² + ψ'² + φ² + φ'²)`` [rad, rad/rad] (``r_0 = 0``: no gate, ``g = 1``). The
gate makes the correction vanish at the moving equilibrium. A residual agent is *not* a pure
learned controller; wherever one is reported it is named so. A saved model says it is
residual in its ``config.yml`` (keys ``residual``: the base name, ``residual_gains``: the
base gains frozen at training time, ``residual_scale``, ``residual_gate``: ``r_0``).
"""

from __future__ import annotations

import importlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .. import observation as ob
from ..control import PD, ControlLaw, NoControl, Proportional, TrackingPD, law_deflection_obs
from ..params import LIFT_CURVES


class _LawPolicy:
    """SB3-style policy evaluating a compiled law on observations."""

    law: ControlLaw

    def __init__(self, law: ControlLaw, lift_curve: str = "linear") -> None:
        if lift_curve not in LIFT_CURVES:
            raise ValueError(f"lift_curve must be one of {LIFT_CURVES}, got {lift_curve!r}")
        self.law = law
        self._c = law.as_array()
        self._lift = float(LIFT_CURVES.index(lift_curve))

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Action(s) for one observation of shape (D,) or a batch of shape (N, D)."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs2 = np.atleast_2d(obs)
        if obs2.shape[1] < ob.OBS_DIM:
            raise ValueError(f"observation must have {ob.OBS_DIM} columns, got shape {obs.shape}")
        out = np.empty((obs2.shape[0], 2))
        law_deflection_obs(self._c, obs2, self._lift, out)
        act = out.astype(np.float32)
        return (act[0] if single else act), state

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.law})"


class ProportionalController(_LawPolicy):
    """The paper's velocity-proportional controller (Eqs. 24–25) as a policy."""

    def __init__(self, mu1: float = 1.0, mu2: float = 1.0, lift_curve: str = "linear") -> None:
        super().__init__(Proportional(mu1, mu2), lift_curve)


class PDController(_LawPolicy):
    """Saturated PD about the moving equilibrium as a policy."""

    def __init__(self, kp1: float = 0.0, kd1: float = 1.0, kp2: float = 0.0, kd2: float = 1.0,
                 lift_curve: str = "linear") -> None:
        super().__init__(PD(kp1, kd1, kp2, kd2), lift_curve)


class TrackingPDController(_LawPolicy):
    """Saturated PD about the reference motion as a policy (observation entries 12–13)."""

    def __init__(self, kp1: float = 0.0, kd1: float = 1.0, kp2: float = 0.0, kd2: float = 1.0,
                 lift_curve: str = "linear") -> None:
        super().__init__(TrackingPD(kp1, kd1, kp2, kd2), lift_curve)


class ZeroController(_LawPolicy):
    """No control: zero deflection."""

    def __init__(self) -> None:
        super().__init__(NoControl())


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
        if out[key] < 0:  # one rule for every gain (CLI, SPEC, the tuned files)
            raise ValueError(f"{what}: {key}={out[key]!r} is outside the allowed range [0, inf)")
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


def _tuned(key: str, cls: type, names: Sequence[str], prefix: str | None = None
           ) -> PolicyFactory:
    # the SPEC prefix the user typed, for messages
    prefix = prefix or {"paper": "paper-proportional"}.get(key, "tuned-" + key.replace("_", "-"))

    def factory(arg: str) -> Policy:
        _no_arg(prefix, arg)
        g = tuned_gains().get(key)
        if not isinstance(g, dict) or set(names) - set(g):
            raise ValueError(f"gym_libration/data/{TUNED_GAINS}: key {key!r} must hold "
                             f"{list(names)}")
        return cls(**{n: float(g[n]) for n in names})
    return factory


#: Algorithms a ``sb3:`` model may be (``config.yml``'s ``algo``).
SB3_ALGOS = ("ppo", "sac")
#: Options of the ``sb3:PATH,key=value`` SPEC.
SB3_OPTIONS = ("config", "vecnormalize", "algo")


class _ZooLoader:
    """A YAML safe loader that also reads the ``OrderedDict`` tags rl_zoo3 writes into its
    ``config.yml``/``args.yml`` (as plain dicts; no other Python object is built)."""

    @staticmethod
    def load(text: str) -> Any:
        import yaml

        class Loader(yaml.SafeLoader):
            pass

        def ordered(loader: Any, node: Any) -> dict:
            pairs = loader.construct_sequence(node.value[0], deep=True) if node.value else []
            return {k: v for k, v in pairs}

        Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                               ordered)
        return yaml.load(text, Loader=Loader)  # noqa: S506 (a SafeLoader subclass)


def _read_yaml(path: Path, what: str) -> dict[str, Any]:
    """A YAML mapping (``{}`` for an empty file); ValueError in one line when malformed."""
    try:
        data = _ZooLoader.load(path.read_text())
    except Exception as exc:  # noqa: BLE001 (yaml errors, decoding errors: one message)
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{what} {str(path)!r} is not valid YAML: {first}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{what} {str(path)!r} must hold a mapping, got {type(data).__name__}")
    return data


def sb3_run_files(model_file: str | Path) -> dict[str, Path | None]:
    """Where the run that saved ``model_file`` keeps its files: ``{"config", "vecnormalize",
    "args"}`` (``None`` when not found). Looked up, in this order:

    * beside the model (a model directory of :mod:`agents.train`: ``best/``, ``final/``,
      ``agents/trained/<algo>/``);
    * a checkpoint ``OUT/checkpoints/<prefix>_<N>_steps.zip`` of :mod:`agents.train` or of
      SB3's ``CheckpointCallback``: ``<prefix>_vecnormalize_<N>_steps.pkl`` beside it and the
      run's ``OUT/config.yml``;
    * rl_zoo3's layout ``logs/<algo>/<env>_<i>/<env>.zip`` (or ``best_model.zip``,
      ``rl_model_<N>_steps.zip`` in that folder): ``<env>_<i>/<env>/config.yml``,
      ``vecnormalize.pkl`` and ``args.yml``.
    """
    import re

    p = Path(model_file)
    d = p.parent
    found: dict[str, Path | None] = {"config": None, "vecnormalize": None, "args": None}

    def take(key: str, f: Path) -> None:
        if found[key] is None and f.is_file():
            found[key] = f

    take("config", d / "config.yml")
    take("vecnormalize", d / "vecnormalize.pkl")
    take("args", d / "args.yml")
    m = re.fullmatch(r"(.*)_(\d+)_steps\.zip", p.name)
    if m:  # a CheckpointCallback checkpoint
        take("vecnormalize", d / f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")
        if d.name == "checkpoints":  # agents.train: OUT/checkpoints/
            for key, name in (("config", "config.yml"), ("args", "args.yml")):
                take(key, d.parent / name)
    zoo = re.fullmatch(r"(.+)_(\d+)", d.name)
    for sub in ([d / p.stem] + ([d / zoo.group(1)] if zoo else [])):
        if sub.is_dir():  # rl_zoo3: logs/<algo>/<env>_<i>/<env>/
            take("config", sub / "config.yml")
            take("vecnormalize", sub / "vecnormalize.pkl")
            take("args", sub / "args.yml")
    return found


def _sb3_spec(arg: str) -> tuple[Path, dict[str, str]]:
    """``PATH[,key=value...]`` of ``sb3:`` into the path and its options."""
    path, *items = arg.split(",")
    opts: dict[str, str] = {}
    for item in items:
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq or key not in SB3_OPTIONS or not val.strip():
            raise ValueError(f"sb3: expected sb3:PATH[,config=FILE|none][,vecnormalize=FILE|none]"
                             f"[,algo=ppo|sac], got {item!r}")
        opts[key] = val.strip()
    return Path(path.strip()), opts


def _zip_algo(p: Path) -> str | None:
    """The algorithm of an SB3 zip, read from its JSON ``data`` (no unpickling)."""
    import zipfile

    try:
        with zipfile.ZipFile(p) as z:
            data = json.loads(z.read("data"))
    except Exception:  # noqa: BLE001 (not an SB3 zip: the load below reports it)
        return None
    if not isinstance(data, dict):
        return None
    if "target_entropy" in data:  # SAC's own attributes
        return "sac"
    if "clip_range" in data:  # PPO's
        return "ppo"
    return None


def _normalize_wanted(config: Mapping[str, Any]) -> bool:
    """Whether ``config.yml`` records observation normalisation (project or rl_zoo3 form)."""
    v = config.get("normalize")
    if isinstance(v, str):
        s = v.strip()
        if s.lower() in ("", "false", "none", "0"):
            return False
        return "'norm_obs': False" not in s and '"norm_obs": False' not in s
    if isinstance(v, Mapping):
        return bool(v.get("norm_obs", True))
    return bool(v)


class SB3Policy:
    """A saved Stable-Baselines3 model (PPO or SAC) as a policy, with the observation
    normalisation and the configuration of the run that saved it.

    The run's ``config.yml`` and ``vecnormalize.pkl`` are found by :func:`sb3_run_files`
    (model directory, checkpoint, rl_zoo3 layout) or given explicitly. A model without a
    ``config.yml`` is refused unless ``config="none"`` says that it has none; a config that
    records normalisation without a ``vecnormalize.pkl`` is refused unless
    ``vecnormalize="none"``. The algorithm is the recorded one (``config.yml``'s ``algo``, the
    zoo's ``args.yml``, else the zip's policy class).

    SB3 model files and ``vecnormalize.pkl`` are pickles: loading one runs its code. Load only
    files you trust.

    :param path: the model file (``.zip``; the suffix may be omitted) or a directory holding
        ``model.zip``.
    :param config: ``config.yml`` path, ``"none"``, or ``None`` to look it up.
    :param vecnormalize: ``vecnormalize.pkl`` path, ``"none"``, or ``None`` to look it up.
    :param algo: ``"ppo"`` or ``"sac"`` to override the recorded algorithm.
    """

    def __init__(self, path: str | Path, config: str | Path | None = None,
                 vecnormalize: str | Path | None = None, algo: str | None = None) -> None:
        p = Path(path)
        if p.is_dir():
            if not (p / "model.zip").is_file():
                raise FileNotFoundError(f"sb3 model directory {str(path)!r} has no model.zip")
            p = p / "model.zip"
        if not p.is_file() and p.with_suffix(".zip").is_file():
            p = p.with_suffix(".zip")
        if not p.is_file():
            raise FileNotFoundError(f"sb3 model {str(path)!r} not found")
        found = sb3_run_files(p)
        how = (f"copy the run's files beside the model or name them: "
               f"sb3:{p},config=FILE,vecnormalize=FILE")
        cfg_file = _explicit(config, "config", found["config"])
        if cfg_file is None and config is None:
            raise ValueError(f"sb3 model {str(p)!r}: no config.yml found beside it, in its "
                             f"run directory or in the rl_zoo3 layout, so its observation "
                             f"normalisation and residual base are unknown; {how} (or "
                             f"config=none for a model trained without either)")
        self.config = _model_config(p, cfg_file) if cfg_file is not None else {}
        vn_file = _explicit(vecnormalize, "vecnormalize", found["vecnormalize"])
        if vn_file is None and vecnormalize is None and _normalize_wanted(self.config):
            raise ValueError(f"sb3 model {str(p)!r}: its config.yml records observation "
                             f"normalisation but no vecnormalize.pkl was found beside it, in "
                             f"its run directory or in the rl_zoo3 layout; {how}")
        self.algo = self._algo(p, algo, found["args"])
        from stable_baselines3 import PPO, SAC

        cls = {"ppo": PPO, "sac": SAC}[self.algo]
        try:
            model = cls.load(p, device="cpu")
        except Exception as exc:  # noqa: BLE001 (a corrupt zip or one of another algorithm)
            raise ValueError(f"sb3 model {str(p)!r} does not load as {self.algo.upper()}: "
                             f"{type(exc).__name__}: {_first_line(exc)}") from None
        shape = getattr(model.observation_space, "shape", None)
        if shape != (ob.OBS_DIM,):
            raise ValueError(f"sb3 model {str(p)!r} expects observations of shape {shape}, "
                             f"the environment gives ({ob.OBS_DIM},)")
        self.model = model
        self.path = p
        self.normalizer = _load_vecnormalize(vn_file) if vn_file is not None else None
        self.files = {"model": p, "config": cfg_file, "vecnormalize": vn_file}

    @classmethod
    def live(cls, model: Any, normalizer: Any = None,
             config: Mapping[str, Any] | None = None) -> Policy:
        """A model being trained, with the live ``VecNormalize`` statistics, as the policy it
        will be once saved and loaded (with its residual base when ``config`` names one).

        :param model: the PPO or SAC model. :param normalizer: the training ``VecNormalize``
            or ``None``. :param config: the run's configuration (``config.yml``'s content).
        """
        pol = cls.__new__(cls)
        pol.model, pol.normalizer, pol.path = model, normalizer, None
        pol.config = dict(config or {})
        pol.algo = type(model).__name__.lower()
        pol.files = {}
        if pol.config.get("residual"):
            return ResidualPolicy.from_config(pol, pol.config)
        return pol

    def _algo(self, p: Path, algo: str | None, args_file: Path | None) -> str:
        recorded = algo or self.config.get("algo")
        if recorded is None and args_file is not None:  # rl_zoo3 keeps it in args.yml
            recorded = _read_yaml(args_file, "args.yml").get("algo")
        if recorded is None:
            recorded = _zip_algo(p)
        if recorded is None:
            raise ValueError(f"sb3 model {str(p)!r}: the algorithm is not recorded; pass "
                             f"sb3:{p},algo=ppo or algo=sac")
        a = str(recorded).lower()
        if a not in SB3_ALGOS:
            raise ValueError(f"sb3 model {str(p)!r}: algo={recorded!r} is not supported; "
                             f"allowed: {list(SB3_ALGOS)}")
        return a

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is not None and getattr(self.normalizer, "norm_obs", True):
            obs = self.normalizer.normalize_obs(obs).astype(np.float32)
        action, state = self.model.predict(obs, state=state, episode_start=episode_start,
                                           deterministic=deterministic)
        return np.asarray(action, dtype=np.float32), state

    def __repr__(self) -> str:
        where = "live" if self.path is None else repr(str(self.path))
        return f"SB3Policy({type(self.model).__name__}, {where})"


def _first_line(exc: BaseException) -> str:
    s = str(exc).strip()
    return s.splitlines()[0] if s else type(exc).__name__


def _explicit(value: str | Path | None, what: str, found: Path | None) -> Path | None:
    """The file named by an ``sb3:`` option (``"none"``: no file), else the one found."""
    if value is None:
        return found
    if str(value).lower() == "none":
        return None
    f = Path(value)
    if not f.is_file():
        raise FileNotFoundError(f"sb3 {what} file {str(value)!r} not found")
    return f


def _load_vecnormalize(path: Path) -> Any:
    """``VecNormalize.load`` onto a one-env stand-in; ValueError in one line when corrupt or of
    another observation shape."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = DummyVecEnv([lambda: gym.make("Libration-v0")])
    try:
        norm = VecNormalize.load(str(path), venv)
    except Exception as exc:  # noqa: BLE001 (unpickling or shape errors: one message)
        raise ValueError(f"vecnormalize file {str(path)!r} does not load as SB3's VecNormalize "
                         f"for a ({ob.OBS_DIM},) observation: {type(exc).__name__}: "
                         f"{_first_line(exc)}") from None
    rms = getattr(norm, "obs_rms", None)
    if getattr(rms, "mean", np.zeros(ob.OBS_DIM)).shape != (ob.OBS_DIM,):
        raise ValueError(f"{path}: observation statistics do not match shape ({ob.OBS_DIM},)")
    norm.training = False
    return norm


def _model_config(model_file: Path, cfg: Path | None = None) -> dict[str, Any]:
    """The run's ``config.yml`` (``agents/train.py`` or rl_zoo3; default: beside the model),
    ``{}`` when absent; ValueError when malformed or when it records another observation
    layout than this package's."""
    cfg = model_file.parent / "config.yml" if cfg is None else cfg
    if not cfg.is_file():
        return {}
    data = _read_yaml(cfg, "config.yml")
    layout = data.get("observation")
    if layout is not None and not isinstance(layout, dict):
        raise ValueError(f"config.yml {str(cfg)!r}: 'observation' must be a mapping with "
                         f"'dim' and 'names', got {layout!r}")
    if layout is not None and (layout.get("dim") != ob.OBS_DIM
                               or list(layout.get("names", [])) != list(ob.NAMES)):
        raise ValueError(f"sb3 model {str(model_file)!r} was trained for the observation layout "
                         f"{layout}, this package produces {list(ob.NAMES)}; retrain it")
    if data.get("residual") and not isinstance(data.get("residual_gains"), dict):
        raise ValueError(f"config.yml {str(cfg)!r}: a residual model needs 'residual_gains' "
                         f"(a mapping of gains)")
    return data


def _sb3(arg: str) -> Policy:
    if not arg:
        raise ValueError("policy 'sb3' needs a path: sb3:PATH")
    path, opts = _sb3_spec(arg)
    pol = SB3Policy(path, **opts)
    if pol.config.get("residual"):  # a residual agent: tuned law + learned correction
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
register_policy("tracking-pd", lambda a: TrackingPDController(
    **_gains(a, ("kp1", "kd1", "kp2", "kd2"), "tracking-pd")))
register_policy("tuned-tracking-pd", _tuned("tracking_pd", TrackingPDController,
                                            ("kp1", "kd1", "kp2", "kd2")))
register_policy("paper-proportional", _tuned("paper", ProportionalController, ("mu1", "mu2")))
register_policy("sb3", _sb3)


#: Residual bases: name → the law's class.
BASES = {"tuned-pd": PDController, "tuned-proportional": ProportionalController}


def base_controller(name: str, gains: Mapping[str, float]) -> Any:
    """The base law ``name`` (``"tuned-pd"`` or ``"tuned-proportional"``) with ``gains``."""
    if name not in BASES:
        raise ValueError(f"residual base {name!r} must be one of {list(BASES)}")
    try:
        return BASES[name](**{k: float(v) for k, v in dict(gains).items()})
    except TypeError as exc:
        raise ValueError(f"residual gains {dict(gains)} do not fit {name!r}: {exc}") from None


def gate(observation: np.ndarray, r0: float) -> np.ndarray:
    """``g = min(1, r/r_0)`` per row of observations (N, OBS_DIM) or one (OBS_DIM,); 1 when
    ``r_0 = 0``. Shape (N, 1) or (1,)."""
    o = np.atleast_2d(np.asarray(observation, dtype=np.float64))
    if r0 <= 0:
        g = np.ones((o.shape[0], 1))
    else:
        x = o[:, [ob.DEV_PSI, ob.DPSI, ob.PHI, ob.DPHI]]
        g = np.minimum(1.0, np.sqrt(np.sum(x * x, axis=1, keepdims=True)) / r0)
    return g if np.ndim(observation) > 1 else g[0]


def compose(base_action: np.ndarray, correction: np.ndarray, scale: float,
            weight: np.ndarray | float = 1.0) -> np.ndarray:
    """``clip(base + scale · weight · clip(correction, −1, 1), −1, 1)`` as float32 [-]
    (``weight``: the gate, broadcast over the two actions)."""
    corr = np.clip(np.asarray(correction, dtype=np.float64), -1.0, 1.0)
    return np.clip(np.asarray(base_action, dtype=np.float64) + scale * weight * corr,
                   -1.0, 1.0).astype(np.float32)


def check_scale(scale: Any, name: str = "residual_scale", positive: bool = True) -> float:
    """``scale`` as a float in ``(0, inf)`` (``[0, inf)`` when not ``positive``)."""
    s = float(scale)
    if not np.isfinite(s) or s < 0 or (positive and s == 0):
        raise ValueError(f"{name}={scale!r} must be a finite number in "
                         f"{'(0' if positive else '[0'}, inf)")
    return s


class ResidualPolicy:
    """``clip(base(o) + s · g(o) · learned(o), −1, 1)`` with SB3's ``predict`` interface.

    :param learned: the learned policy (``predict`` on raw observations, its own normalisation
        inside). :param base: the base law (``predict``). :param scale: ``s`` [-].
    :param gate: ``r_0`` of the gate [-] (0: none).
    """

    def __init__(self, learned: Any, base: Any, scale: float, gate: float = 0.0) -> None:
        self.learned = learned
        self.base = base
        self.scale = check_scale(scale)
        self.gate = check_scale(gate, "residual_gate", positive=False)

    @classmethod
    def from_config(cls, learned: Any, config: Mapping[str, Any]) -> ResidualPolicy:
        """Build from a model's ``config.yml`` content (keys of the module docstring)."""
        gains = config.get("residual_gains")
        if not isinstance(gains, Mapping):
            raise ValueError("config.yml: a residual model needs 'residual_gains'")
        return cls(learned, base_controller(config["residual"], gains),
                   config.get("residual_scale") or 1.0, config.get("residual_gate") or 0.0)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        corr, state = self.learned.predict(observation, state=state,
                                           episode_start=episode_start,
                                           deterministic=deterministic)
        base, _ = self.base.predict(observation)
        return compose(base, corr, self.scale, gate(observation, self.gate)), state

    def __repr__(self) -> str:
        return (f"ResidualPolicy({self.base!r} + {self.scale:g} x gate({self.gate:g}) x "
                f"{self.learned!r})")
