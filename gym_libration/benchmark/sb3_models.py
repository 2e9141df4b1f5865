"""Saved Stable-Baselines3 models as policies (:class:`SB3Policy`): the run's files found
beside a model, in its training run or in rl_zoo3's layout (:func:`sb3_run_files`), rl_zoo3's
YAML, the zip's algorithm read without unpickling, and the run's ``VecNormalize``.

SB3 zips and ``vecnormalize.pkl`` are pickles: loading one runs its code, so load only files
you trust.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .. import observation as ob
from ..checks import InputError
from ..envs.version import check_env_version
from .inputs import SB3_OPTIONS, sb3_options  # noqa: F401 (SB3_OPTIONS: re-exported)
from .residual import ResidualPolicy

#: The files of a model directory (written by :mod:`agents.cloning.train`, shipped in
#: ``agents/trained/{ppo,sac}/``): the SB3 zip, the run's configuration (algorithm,
#: hyperparameters, seed, observation layout, residual base and gains) and the observation
#: statistics.
MODEL_FILE = "model.zip"
CONFIG_FILE = "config.yml"
VECNORMALIZE_FILE = "vecnormalize.pkl"
#: rl_zoo3 overwrites ``vecnormalize.pkl`` with the final statistics; the statistics of its
#: ``best_model.zip``, kept by ``agents.common.callbacks.BestVecNormalize``.
BEST_VECNORMALIZE_FILE = "vecnormalize_best.pkl"
#: Algorithms a ``sb3:`` model may be (``config.yml``'s ``algo``).
SB3_ALGOS = ("ppo", "sac", "td3", "tqc", "crossq")


#: Module prefixes whose ``!!python/name:`` tags a zoo YAML may hold (rl_zoo3 writes them for
#: ``policy_kwargs`` given on its command line, e.g. ``activation_fn: !!python/name:torch.nn.
#: modules.activation.Tanh ''``); they are read as the dotted name, never imported.
PYTHON_NAME_PREFIXES = ("torch.nn.", "stable_baselines3.")


class RefusedTag(ValueError):
    """A YAML tag that would build or name a Python object outside :data:`PYTHON_NAME_PREFIXES`."""


class _ZooLoader:
    """A YAML safe loader that also reads what rl_zoo3 writes into its ``config.yml`` /
    ``args.yml``: ``OrderedDict`` tags (as plain dicts) and ``!!python/name:`` tags of
    :data:`PYTHON_NAME_PREFIXES` (as the dotted name, a string). Any other Python tag is
    refused (:class:`RefusedTag`): no object is built, no module imported."""

    NAME = "tag:yaml.org,2002:python/name:"
    PYTHON = "tag:yaml.org,2002:python/"

    @staticmethod
    def load(text: str) -> Any:
        import yaml

        class Loader(yaml.SafeLoader):
            pass

        def ordered(loader: Any, node: Any) -> dict:
            pairs = loader.construct_sequence(node.value[0], deep=True) if node.value else []
            return {k: v for k, v in pairs}

        def name(loader: Any, suffix: str, node: Any) -> str:
            if not suffix.startswith(PYTHON_NAME_PREFIXES):
                raise RefusedTag(f"refusing the tag !!python/name:{suffix} (line "
                                 f"{node.start_mark.line + 1}): only names under "
                                 f"{list(PYTHON_NAME_PREFIXES)} are read")
            return suffix

        def refuse(loader: Any, suffix: str, node: Any) -> None:
            raise RefusedTag(f"refusing the tag !!python/{suffix} (line "
                             f"{node.start_mark.line + 1}): it would build a Python object; "
                             f"only !!python/name: tags under {list(PYTHON_NAME_PREFIXES)} "
                             f"are read")

        Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                               ordered)
        Loader.add_multi_constructor(_ZooLoader.NAME, name)  # before the catch-all below
        Loader.add_multi_constructor(_ZooLoader.PYTHON, refuse)
        return yaml.load(text, Loader=Loader)  # noqa: S506 (a SafeLoader subclass)


def read_run_yaml(path: Path, what: str) -> dict[str, Any]:
    """A run's YAML file (``config.yml``, ``args.yml``, as :mod:`agents.cloning.train` and
    rl_zoo3 write them; ``what`` names it in errors) as a mapping (``{}`` for an empty file):
    the Python tags rl_zoo3 writes read as names, nothing imported; ValueError in one line when
    malformed or when it holds a refused Python tag (:class:`RefusedTag`)."""
    try:
        data = _ZooLoader.load(path.read_text())
    except RefusedTag as exc:
        raise ValueError(f"{what} {str(path)!r}: {exc}") from None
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

    * beside the model (a model directory of :mod:`agents.cloning.train`: ``best/``, ``final/``,
      ``agents/trained/<algo>/``);
    * a checkpoint ``OUT/checkpoints/<prefix>_<N>_steps.zip`` of :mod:`agents.cloning.train` or of
      SB3's ``CheckpointCallback``: ``<prefix>_vecnormalize_<N>_steps.pkl`` beside it and the
      run's ``OUT/config.yml``;
    * rl_zoo3's layout ``logs/<algo>/<env>_<i>/<env>.zip`` (or ``best_model.zip``,
      ``rl_model_<N>_steps.zip`` in that folder): ``<env>_<i>/<env>/config.yml``,
      ``vecnormalize.pkl`` and ``args.yml``; for ``best_model.zip``, ``vecnormalize_best.pkl``
      first (the statistics at the time of the best model, which the zoo itself overwrites).
    """
    import re

    p = Path(model_file)
    d = p.parent
    found: dict[str, Path | None] = {"config": None, "vecnormalize": None, "args": None}

    def take(key: str, f: Path) -> None:
        if found[key] is None and f.is_file():
            found[key] = f

    take("config", d / CONFIG_FILE)
    take("vecnormalize", d / VECNORMALIZE_FILE)
    take("args", d / "args.yml")
    m = re.fullmatch(r"(.*)_(\d+)_steps\.zip", p.name)
    if m:  # a CheckpointCallback checkpoint
        take("vecnormalize", d / f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")
        if d.name == "checkpoints":  # agents.train: OUT/checkpoints/
            for key, name in (("config", CONFIG_FILE), ("args", "args.yml")):
                take(key, d.parent / name)
    zoo = re.fullmatch(r"(.+)_(\d+)", d.name)
    for sub in ([d / p.stem] + ([d / zoo.group(1)] if zoo else [])):
        if sub.is_dir():  # rl_zoo3: logs/<algo>/<env>_<i>/<env>/
            if p.name == "best_model.zip":  # the best model's own statistics (BestVecNormalize)
                take("vecnormalize", sub / BEST_VECNORMALIZE_FILE)
            take("config", sub / CONFIG_FILE)
            take("vecnormalize", sub / VECNORMALIZE_FILE)
            take("args", sub / "args.yml")
    return found


def _sb3_spec(arg: str) -> tuple[Path, dict[str, str]]:
    """``PATH[,key=value...]`` of ``sb3:`` into the path and its options
    (:func:`gym_libration.benchmark.inputs.sb3_options`: each option once)."""
    path, *items = arg.split(",")
    pairs: list[tuple[str, str]] = []
    for item in items:
        key, eq, val = item.partition("=")
        if not eq:
            raise InputError(f"sb3: expected sb3:PATH[,config=FILE|none][,vecnormalize=FILE|none]"
                             f"[,algo={'|'.join(SB3_ALGOS)}], got {item!r}")
        pairs.append((key.strip(), val.strip()))
    return Path(path.strip()), sb3_options(pairs, arg)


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
    if "top_quantiles_to_drop_per_net" in data:  # TQC's own attributes (sb3-contrib)
        return "tqc"
    if "target_entropy" in data and "policy_delay" in data:  # CrossQ's (sb3-contrib)
        return "crossq"
    if "target_entropy" in data:  # SAC's own attributes
        return "sac"
    if "target_policy_noise" in data:  # TD3's
        return "td3"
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
    """A saved Stable-Baselines3 model (PPO, SAC, TD3; sb3-contrib's TQC, CrossQ) as a policy,
    with the observation normalisation and the configuration of the run that saved it.

    The run's ``config.yml`` and ``vecnormalize.pkl`` are found by :func:`sb3_run_files`
    (model directory, checkpoint, rl_zoo3 layout) or given explicitly. A model without a
    ``config.yml`` is refused unless ``config="none"`` says that it has none; a config that
    records normalisation without a ``vecnormalize.pkl`` is refused unless
    ``vecnormalize="none"``. The algorithm is the recorded one (``config.yml``'s ``algo``, the
    zoo's ``args.yml``, else the zip's policy class). A model trained with
    ``phase_observation="eccentric"`` or ``cycle_observation="off"`` (recorded in its config's
    layout or ``env_kwargs``) is given the default observation converted to that form
    (:meth:`predict`).

    SB3 model files and ``vecnormalize.pkl`` are pickles: loading one runs its code. Load only
    files you trust.

    :param path: the model file (``.zip``; the suffix may be omitted) or a directory holding
        ``model.zip``.
    :param config: ``config.yml`` path, ``"none"``, or ``None`` to look it up.
    :param vecnormalize: ``vecnormalize.pkl`` path, ``"none"``, or ``None`` to look it up.
    :param algo: one of :data:`SB3_ALGOS` to override the recorded algorithm.
    """

    def __init__(self, path: str | Path, config: str | Path | None = None,
                 vecnormalize: str | Path | None = None, algo: str | None = None) -> None:
        p = Path(path)
        if p.is_dir():
            if not (p / MODEL_FILE).is_file():
                raise FileNotFoundError(f"sb3 model directory {str(path)!r} has no {MODEL_FILE}")
            p = p / MODEL_FILE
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
        self.forms = recorded_forms(self.config, f"sb3 model {str(p)!r}")
        vn_file = _explicit(vecnormalize, "vecnormalize", found["vecnormalize"])
        if vn_file is None and vecnormalize is None and _normalize_wanted(self.config):
            raise ValueError(f"sb3 model {str(p)!r}: its config.yml records observation "
                             f"normalisation but no vecnormalize.pkl was found beside it, in "
                             f"its run directory or in the rl_zoo3 layout; {how}")
        self.algo = self._algo(p, algo, found["args"])
        from stable_baselines3 import PPO, SAC, TD3

        if self.algo in ("tqc", "crossq"):
            from sb3_contrib import TQC, CrossQ  # the zoo's off-policy learners (zoo extra)

            cls = {"tqc": TQC, "crossq": CrossQ}[self.algo]
        else:
            cls = {"ppo": PPO, "sac": SAC, "td3": TD3}[self.algo]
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
             config: Mapping[str, Any] | None = None) -> SB3Policy | ResidualPolicy:
        """A model being trained, with the live ``VecNormalize`` statistics, as the policy it
        will be once saved and loaded (with its residual base when ``config`` names one).

        :param model: the PPO or SAC model. :param normalizer: the training ``VecNormalize``
            or ``None``. :param config: the run's configuration (``config.yml``'s content).
        """
        pol = cls.__new__(cls)
        pol.model, pol.normalizer, pol.path = model, normalizer, None
        pol.config = dict(config or {})
        pol.forms = _live_forms(model, pol.config, "the live model's config")
        pol.algo = type(model).__name__.lower()
        pol.files = {}
        return _with_residual(pol)

    def _algo(self, p: Path, algo: str | None, args_file: Path | None) -> str:
        recorded = algo or self.config.get("algo")
        if recorded is None and args_file is not None:  # rl_zoo3 keeps it in args.yml
            recorded = read_run_yaml(args_file, "args.yml").get("algo")
        if recorded is None:
            recorded = _zip_algo(p)
        if recorded is None:
            raise ValueError(f"sb3 model {str(p)!r}: the algorithm is not recorded; pass "
                             f"sb3:{p},algo=ALGO, one of {list(SB3_ALGOS)}")
        a = str(recorded).lower()
        if a not in SB3_ALGOS:
            raise ValueError(f"sb3 model {str(p)!r}: algo={recorded!r} is not supported; "
                             f"allowed: {list(SB3_ALGOS)}")
        return a

    @property
    def phase(self) -> str:
        """The phase form the model was trained on (``phase_observation``)."""
        return self.forms["phase_observation"]

    @property
    def cycle(self) -> str:
        """The form of the change over the last orbit it was trained on (``cycle_observation``)."""
        return self.forms["cycle_observation"]

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The model's action for observations of the default layout (``phase_observation=
        "angle"``, ``cycle_observation="orbit"``: what the evaluation's env gives), converted
        first to the forms the model was trained on (``self.forms``, :func:`recorded_forms`),
        then normalised."""
        obs = ob.convert(np.asarray(observation, dtype=np.float32), self.phase, self.cycle)
        if self.normalizer is not None and getattr(self.normalizer, "norm_obs", True):
            obs = self.normalizer.normalize_obs(obs).astype(np.float32)
        box = self.config.get("normalization_folded") if isinstance(self.config, dict) else None
        if isinstance(box, dict) and "obs_low" in box:  # VecNormalize's clip (agents/common/fold.py)
            from ..sb3_layers import box_bounds  # null: no bound; the saved model clips alike

            obs = np.clip(obs, *box_bounds(box["obs_low"], box["obs_high"])).astype(np.float32)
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


def recorded_env_kwargs(config: Mapping[str, Any], what: str) -> dict[str, Any]:
    """The env keywords a run's ``config.yml`` records (``env_kwargs``: a mapping, or the
    zoo's string form ``"dict(...)"``), ``{}`` when none; ValueError when unreadable."""
    kw = config.get("env_kwargs")
    if kw is None:
        return {}
    if isinstance(kw, str):  # rl_zoo3 evaluates it; here only dict(...) of literals is read
        try:
            kw = eval(kw, {"__builtins__": {}}, {"dict": dict})  # noqa: S307
        except Exception as exc:  # noqa: BLE001
            raise ValueError(f"{what}: env_kwargs {kw!r} is not a dict of literals: "
                             f"{type(exc).__name__}: {exc}") from None
    if not isinstance(kw, Mapping):
        raise ValueError(f"{what}: env_kwargs must be a mapping, got {kw!r}")
    return dict(kw)


def recorded_forms(config: Mapping[str, Any], what: str) -> dict[str, str]:
    """The observation forms a run was trained on, one per keyword of
    :data:`gym_libration.observation.OBSERVATION_FORMS` (``phase_observation``,
    ``cycle_observation``): its recorded observation layout's, and its env keywords (a zoo
    run records only those), the default form where neither names one; ValueError when the
    two disagree or a keyword is not one of its forms."""
    kwargs = recorded_env_kwargs(config, what)
    layout = config.get("observation")
    in_layout = ob.layout_forms(layout) if isinstance(layout, Mapping) else None
    forms = {}
    for key, allowed in ob.OBSERVATION_FORMS.items():
        kw = kwargs.get(key)
        if kw is not None and kw not in allowed:
            raise ValueError(f"{what}: env_kwargs {key}={kw!r}; allowed: {list(allowed)}")
        form = None if in_layout is None else in_layout[key]
        if form is not None and kw is not None and form != kw:
            raise ValueError(f"{what}: its observation layout has the {form!r} form of {key} "
                             f"but its env_kwargs {key} is {kw!r}")
        forms[key] = form or kw or ob.DEFAULT_FORMS[key]
    return forms


def observed_form(venv: Any, key: str) -> str | None:
    """The observation form ``key`` (a keyword of
    :data:`gym_libration.observation.OBSERVATION_FORMS`) that a ``VecEnv`` of libration envs
    observes (its ``get_attr``); None for an env without the attribute."""
    try:
        return str(venv.get_attr(key, indices=[0])[0])
    except (AttributeError, TypeError):
        return None


def _live_forms(model: Any, config: Mapping[str, Any], what: str) -> dict[str, str]:
    """The forms of a live model: :func:`recorded_forms` of its ``config``, and for each
    keyword the config does not record, the form its training env observes
    (:func:`observed_form`); ValueError where a recorded form disagrees with the env's."""
    forms = recorded_forms(config, what)
    env = model.get_env() if callable(getattr(model, "get_env", None)) else None
    if env is None:
        return forms
    given = set(recorded_env_kwargs(config, what))
    if isinstance(config.get("observation"), Mapping):
        given |= set(ob.OBSERVATION_FORMS)
    for key in ob.OBSERVATION_FORMS:
        seen = observed_form(env, key)
        if seen is None:
            continue
        if key in given and seen != forms[key]:
            raise ValueError(f"{what} records {key}={forms[key]!r} but its training env "
                             f"observes {seen!r}")
        forms[key] = seen
    return forms


def _model_config(model_file: Path, cfg: Path) -> dict[str, Any]:
    """The run's ``config.yml`` ``cfg`` (``agents/cloning/train.py`` or rl_zoo3); ValueError when
    malformed or when it records another observation layout (names of earlier releases read
    as today's, :func:`gym_libration.observation.same_layout`) or another ``env_version``
    (:mod:`gym_libration.envs.version`) than this package's."""
    data = read_run_yaml(cfg, CONFIG_FILE)
    if not data:  # "no config" is config=none; an empty file would lose e.g. a residual's base law
        raise ValueError(f"config.yml {str(cfg)!r} is empty: a run's config records at least its "
                         f"algo and observation layout (config=none for a model trained "
                         f"without one)")
    layout = data.get("observation")
    if layout is not None and not isinstance(layout, dict):
        raise ValueError(f"config.yml {str(cfg)!r}: 'observation' must be a mapping with "
                         f"'dim' and 'names', got {layout!r}")
    if layout is not None and not ob.same_layout(layout):
        raise ValueError(f"sb3 model {str(model_file)!r} was trained for the observation layout "
                         f"{layout}, this package produces {list(ob.NAMES)} (or, with "
                         f"phase_observation='eccentric' or cycle_observation='off', the "
                         f"names of those entries as in {list(ob.names('eccentric', 'off'))}); "
                         f"retrain it")
    check_env_version(data.get("env_version"), f"sb3 model {str(model_file)!r}")
    if data.get("residual") and not isinstance(data.get("residual_gains"), dict):
        raise ValueError(f"config.yml {str(cfg)!r}: a residual model needs 'residual_gains' "
                         f"(a mapping of gains)")
    return data


def _with_residual(pol: SB3Policy) -> SB3Policy | ResidualPolicy:
    """``pol``, or the residual agent (tuned law + learned correction) its config names."""
    if pol.config.get("residual"):
        return ResidualPolicy.from_config(pol, pol.config)
    return pol


def load_sb3_policy(path: str | Path, config: str | Path | None = None,
                    vecnormalize: str | Path | None = None, algo: str | None = None
                    ) -> SB3Policy | ResidualPolicy:
    """A saved model (a model directory or its ``model.zip``, arguments of
    :class:`SB3Policy`) as the policy it was trained to be: with its residual base when its
    ``config.yml`` names one. FileNotFoundError for a missing model, ValueError for a file
    that is not a model of :data:`SB3_ALGOS` or one trained for another observation layout."""
    return _with_residual(SB3Policy(path, config=config, vecnormalize=vecnormalize, algo=algo))


def from_spec(arg: str) -> SB3Policy | ResidualPolicy:
    """The policy of the SPEC ``sb3:ARG`` (``ARG = PATH[,key=value...]``,
    :func:`load_sb3_policy`)."""
    if not arg:
        raise ValueError("policy 'sb3' needs a path: sb3:PATH")
    path, opts = _sb3_spec(arg)
    return load_sb3_policy(path, **opts)
