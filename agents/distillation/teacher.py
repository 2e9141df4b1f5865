"""The optimizer as a teacher, what :mod:`agents.distillation.distill` and
:mod:`agents.distillation.finetune` share: the settings of a distillation
(``agents/hyperparams/distill.yml``) and their checks, its training scenarios (draws of the
benchmark distribution disjoint from the suites) and the optimizer's solves of them, in
parallel and cached (:func:`gym_libration.benchmark.solves.compute`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.common.hyperparams import HYPERPARAMS_DIR
from gym_libration.suites.scenarios import Scenario, sample_scenario

DEFAULT_CONFIG = HYPERPARAMS_DIR / "distill.yml"
ALGOS = ("ppo", "sac")
#: Seeds of the shipped suites (``scripts/make_suites.py``); training draws must differ.
SUITE_SEEDS = (20260101, 20260202)


@dataclass(frozen=True)
class DistillConfig:
    """Settings of :func:`agents.distillation.distill.distill` (the ``agents/hyperparams/distill.yml`` entry).

    :ivar n_scenarios: training scenarios drawn by ``sample_scenario``.
    :ivar seed: seed of the draws, the DAgger states and the networks.
    :ivar horizon: horizon of the training scenarios and solves [orbits].
    :ivar rounds: DAgger rounds after round 0.
    :ivar states_per_scenario: learner states solved from per scenario and round.
    :ivar visit_orbits: the visited states are drawn from the first ``visit_orbits`` orbits.
    :ivar label_orbits: orbits labelled after each solved state.
    :ivar hidden: widths of the tanh MLP (actor and critic).
    :ivar epochs: passes over the aggregated data per fit. :ivar batch_size: minibatch.
    :ivar learning_rate: Adam step (cosine-decayed to 5 % over the fit).
    :ivar teacher_hold: SPEC of the holding law after band entry.
    :ivar validation: suite or scenario file for selection. :ivar validation_bounds: its
        bounds file (``None``: the suite's shipped bounds).
    """

    n_scenarios: int = 400
    seed: int = 31337
    horizon: int = 6
    rounds: int = 1
    states_per_scenario: int = 1
    visit_orbits: float = 1.5
    label_orbits: float = 2.0
    hidden: tuple[int, ...] = (256, 256)
    epochs: int = 30
    batch_size: int = 1024
    learning_rate: float = 1e-3
    teacher_hold: str = "tuned-tracking-pd"
    validation: str = "validation"
    validation_bounds: str | None = None

    def __post_init__(self) -> None:
        check_settings(self, "distill config",
                       whole=("n_scenarios", "horizon", "states_per_scenario", "epochs",
                              "batch_size"),
                       positive=("visit_orbits", "label_orbits", "learning_rate"))
        if isinstance(self.rounds, bool) or not isinstance(self.rounds, int) or self.rounds < 0:
            raise ValueError(f"distill config: rounds={self.rounds!r} must be a whole number >= 0")
        if self.horizon < 2:
            raise ValueError(f"distill config: horizon={self.horizon} must be >= 2 orbits (the "
                             f"metric compares the last orbit with the one before)")
        if self.seed in SUITE_SEEDS:
            raise ValueError(f"distill config: seed={self.seed} is a shipped suite's seed "
                             f"{SUITE_SEEDS}; training draws must be disjoint from the suites")
        if not self.hidden or any(not isinstance(h, int) or h < 1 for h in self.hidden):
            raise ValueError(f"distill config: hidden={self.hidden!r} must be a list of "
                             f"widths >= 1")
        check_selection_suite(self.validation, "distill config: validation")

    @classmethod
    def from_yaml(cls, path: str | Path, env_id: str = "Libration-v0",
                  **overrides: Any) -> DistillConfig:
        """The entry ``env_id`` of a YAML file, with ``overrides`` (None values ignored)."""
        entry = settings_entry(cls, path, env_id, overrides)
        if "hidden" in entry:
            entry["hidden"] = tuple(entry["hidden"])
        return cls(**entry)


def check_selection_suite(spec: Any, what: str) -> None:
    """Refuse selection scenarios (a suite name or file) that hold the benchmark's test suite,
    by content (:func:`gym_libration.suites.scenarios.refuse_test_suite`): the name
    ``"standard"``, its file, or a renamed copy."""
    from gym_libration.suites.scenarios import load_scenarios, refuse_test_suite

    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"{what} must be a suite name or a scenario file, got {spec!r}")
    refuse_test_suite(load_scenarios(spec), what)


def check_settings(obj: Any, what: str, whole: tuple[str, ...] = (),
                   positive: tuple[str, ...] = ()) -> None:
    """Refuse a settings dataclass whose ``whole`` fields are not whole numbers >= 1 or whose
    ``positive`` fields are not finite numbers > 0 (a ValueError naming ``what``, the field and
    the allowed range)."""
    for name in whole:
        v = getattr(obj, name)
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"{what}: {name}={v!r} must be a whole number >= 1")
    for name in positive:
        v = getattr(obj, name)
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{what}: {name}={v!r} must be a number > 0")


def settings_entry(cls: type, path: str | Path, env_id: str, overrides: dict[str, Any]
                   ) -> dict[str, Any]:
    """The entry ``env_id`` of a settings YAML (``agents/hyperparams/*.yml``) as the keywords of
    the dataclass ``cls``, updated by ``overrides`` (None values ignored); a missing entry or a
    key that is not a field of ``cls`` is a ValueError naming it."""
    import yaml

    data = yaml.safe_load(Path(path).read_text()) or {}
    if env_id not in data:
        raise ValueError(f"{path}: no entry for env id {env_id!r} (has {sorted(data)})")
    entry = dict(data[env_id])
    unknown = sorted(set(entry) - {f.name for f in dataclasses.fields(cls)})
    if unknown:
        raise ValueError(f"{path}: {env_id}: unknown key(s) {unknown}")
    entry.update({k: v for k, v in overrides.items() if v is not None})
    return entry


def training_scenarios(cfg: DistillConfig) -> list[Scenario]:
    """The ``n_scenarios`` training draws (names ``train-0000`` …, horizon ``cfg.horizon``)."""
    rng = np.random.default_rng(cfg.seed)
    return [dataclasses.replace(sample_scenario(rng, f"train-{i:04d}"), orbits=cfg.horizon)
            for i in range(cfg.n_scenarios)]


@dataclass(frozen=True)
class Job:
    """One teacher solve: training scenario ``index``, from its step ``k`` (0: the start)."""

    index: int
    k: int
    scenario: Scenario  # the solve's scenario: the visited state as the start


def solve_jobs(jobs: list[Job], workers: int, backend: str, progress: bool) -> list[Any]:
    """The cached ``hold="none"`` :class:`OptimalResult` of every job (solved in parallel by
    :func:`gym_libration.benchmark.solves.compute` first; ``None`` where not solved)."""
    from gym_libration.benchmark.optimal import cached_result
    from gym_libration.benchmark.solves import compute

    scs = [j.scenario for j in jobs]
    compute(scs, hold="none", workers=workers, backend=backend, progress=progress)
    out = []
    for sc in scs:
        r = cached_result(sc, hold="none")
        out.append(r if r is not None and r.status == "solved" and r.entry_step is not None else None)
    return out
