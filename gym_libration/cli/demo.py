"""``libration demo``: the paper's controller, the tuned baselines (proportional, PD, tracking
PD), the shipped pure PPO and SAC agents (distilled from the optimizer) and the from-scratch
PPO and SAC agents (standard RL with rl_zoo3, no teacher) on the standard suite, one table, a
JSON file, a figure and a video of one controlled episode: did standard RL beat the paper's
proportional controller, and did the distilled agents beat the best classical law? The table has the median
damping time and, against the shipped best known damping times (the bounds,
:mod:`gym_libration.suites.bounds`), the optimality score and the mean damping time capped at the horizon.

Every policy runs through :func:`gym_libration.benchmark.comparison.compare` (the evaluation's batched
rollout and damping metrics). The agents (the ``ppo/``, ``sac/``, ``scratch-ppo/`` and
``scratch-sac/`` model directories, :data:`AGENTS`) are looked
up, first found wins (:func:`agents_dir`): ``--agents DIR``, the environment variable
``GYM_LIBRATION_AGENTS``, ``agents/trained`` under the current directory (a clone, whatever
the install), and ``agents/trained`` beside the package (an editable install). The models are
not package data: a regular ``pip install .`` runs the demo from the clone's root or with one
of the first two. ``--policy SPEC`` (repeatable) adds a row and its curves for a policy of your
own, scored the same way (median, tumbles, optimality score, capped mean). An agent directory
that is missing is an error, not a silently shorter table.

The video (``OUT/demo.mp4``, :func:`gym_libration.benchmark.video.record_episode`) films the row
with the highest optimality score on the scenario the figure overlays. It needs MoviePy (the
``video`` extra, which ``make demo`` installs); without it the demo says so and writes the rest.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path

from gymnasium.error import DependencyNotInstalled

from gym_libration.analysis.figures import plot_comparison
from gym_libration.benchmark.comparison import (
    PUBLISHED_TARGETS,
    compare,
    hard_scenario,
    table,
    target_check,
)
from gym_libration.benchmark.policies import make_policy
from gym_libration.benchmark.video import record_episode
from gym_libration.cli import CliError, dumps_json, output_dir
from gym_libration.suites.scenarios import SUITES, Scenario, load_scenarios

#: Environment variable naming the folder of the shipped agents (``ppo/``, ``sac/``).
AGENTS_ENV = "GYM_LIBRATION_AGENTS"
#: The shipped agents' folder in the repository, relative to its root.
REPO_AGENTS = Path("agents") / "trained"
#: The repository beside the package (an editable install keeps the package in the clone).
DEFAULT_AGENTS = Path(__file__).resolve().parents[2] / REPO_AGENTS
#: Baseline rows: name → SPEC of :func:`gym_libration.benchmark.policies.make_policy`.
BASELINES = {"paper": "paper-proportional", "tuned-proportional": "tuned-proportional",
             "tuned-pd": "tuned-pd", "tuned-tracking-pd": "tuned-tracking-pd"}
#: The shipped agents' rows, each a model directory of the agents folder: distilled from the
#: minimum-time optimizer (``ppo``, ``sac``) and trained from scratch with rl_zoo3
#: (``scratch-ppo``, ``scratch-sac``).
AGENTS = ("ppo", "sac", "scratch-ppo", "scratch-sac")


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "demo", help="compare the paper's controller, tuned baselines and the shipped agents",
        description="Evaluate the paper's proportional controller, the tuned proportional and "
                    "PD laws, the shipped PPO and SAC agents (distilled) and the from-scratch "
                    "PPO and SAC agents (rl_zoo3) on the standard suite; print "
                    "one table, write OUT/demo.json, OUT/demo.png and OUT/demo.mp4 (the "
                    "best-scoring policy on the overlaid scenario).")
    p.add_argument("--out", required=True, help="output directory")  # str: "" is refused
    p.add_argument("--scenarios", default="standard", metavar="FILE|SUITE",
                   help=f"a scenario JSON file or a shipped suite {list(SUITES)} "
                        f"(default standard)")
    p.add_argument("--agents", type=Path, default=None, metavar="DIR",
                   help=f"folder holding the {', '.join(a + '/' for a in AGENTS)} model directories "
                        f"(default: "
                        f"${AGENTS_ENV}, else ./{REPO_AGENTS}, else the {REPO_AGENTS} of the "
                        f"repository the package is installed from in editable mode)")
    p.add_argument("--no-agents", action="store_true", help="baselines only")
    p.add_argument("--policy", action="append", default=[], metavar="SPEC",
                   help="add a row (and its curves) for your own policy, repeatable: any SPEC of "
                        "`libration evaluate --policy` (sb3:PATH, a law with gains such as "
                        "pd:kp1=..,kd1=..,kp2=..,kd2=.., a registered prefix); the row is named "
                        "by the SPEC")
    return p


def agents_dir(given: Path | None = None) -> Path:
    """The folder of the shipped agents: ``given``, else ``$GYM_LIBRATION_AGENTS``, else the
    first of ``./agents/trained`` and the repository beside the package that holds a model
    (else the latter, for the error message)."""
    if given is not None:
        return Path(given)
    if os.environ.get(AGENTS_ENV):
        return Path(os.environ[AGENTS_ENV])
    for d in (Path.cwd() / REPO_AGENTS, DEFAULT_AGENTS):
        if any((d / algo / "model.zip").is_file() for algo in AGENTS):
            return d
    return DEFAULT_AGENTS


def policies(agents_dir: Path, with_agents: bool = True,
             extra: Sequence[str] = ()) -> dict[str, str]:
    """The demo's rows: name → SPEC (agents as ``sb3:DIR/<algo>/model.zip``), then one row per
    SPEC of ``extra`` (``--policy``), named by it; each is made once here, so a bad SPEC fails
    before any rollout."""
    out = dict(BASELINES)
    if with_agents:
        for algo in AGENTS:
            model = Path(agents_dir) / algo / "model.zip"
            if not model.is_file():
                raise FileNotFoundError(f"shipped agent {str(model)!r} not found: run from the "
                                        f"repository's root, point --agents or ${AGENTS_ENV} "
                                        f"at a folder of {', '.join(a + '/' for a in AGENTS)} "
                                        f"(the repository's "
                                        f"{REPO_AGENTS}), train one with python -m "
                                        f"agents.cloning.train, or pass --no-agents")
            out[algo] = f"sb3:{_relative(model)}"
    for spec in extra:
        if spec in out:
            raise ValueError(f"--policy {spec!r}: the table already has a row {spec!r} "
                             f"(rows: {list(out)})")
        make_policy(spec)  # checked before any work (ValueError naming the SPEC)
        out[spec] = spec
    return out


def _relative(path: Path) -> Path:
    """``path`` relative to the current folder when it lies below it (the demo's JSON then
    names ``agents/trained/...``, not a machine's absolute path), else as given."""
    try:
        return path.resolve().relative_to(Path.cwd().resolve())
    except ValueError:
        return path


def horizons(scenarios: Sequence[Scenario]) -> str:
    """The scenarios' horizons as the header says them: ``"10-orbit horizon"`` when they share
    one, else their range, ``"2-4-orbit horizons"``."""
    lo, hi = min(s.orbits for s in scenarios), max(s.orbits for s in scenarios)
    return f"{lo:g}-orbit horizon" if lo == hi else f"{lo:g}-{hi:g}-orbit horizons"


def best_row(result: dict) -> str:
    """The row with the highest optimality score (the first row on ties); without any score
    (no scenario has a bound), the row with the lowest capped mean damping time (an
    unsettled or tumbled scenario counting as its horizon), so that the filmed policy is
    the best-scoring one either way."""
    rows = result["policies"]
    agg = {name: rows[name]["aggregate"] for name in rows}
    if any(a.get("optimality_score") is not None for a in agg.values()):
        return max(agg, key=lambda name: agg[name].get("optimality_score") or 0.0)
    return min(agg, key=lambda name: agg[name]["mean_damping_time_capped_orbits"])


def run(args: argparse.Namespace) -> int:
    out_dir = Path(output_dir(args.out, "--out"))  # checked before any work
    if args.no_agents and args.agents is not None:
        raise CliError(f"--no-agents and --agents {args.agents} contradict each other: "
                       f"--no-agents runs the baselines only, so --agents would be ignored; "
                       f"give one of them")
    specs = policies(agents_dir(args.agents), not args.no_agents, args.policy)
    scenarios = load_scenarios(args.scenarios)
    result, rollouts = compare(specs, scenarios)
    learned = [a for a in AGENTS if a in specs]
    result["scenarios"] = args.scenarios
    result["targets"] = target_check(result, learned, "paper", "tuned-proportional",
                                     list(BASELINES)) if learned else {}
    out_dir.mkdir(parents=True, exist_ok=True)
    fig = out_dir / "demo.png"
    hard = hard_scenario(result, scenarios)
    plot_comparison(result, rollouts, str(fig), hard)
    result["overlaid_scenario"] = scenarios[hard].name
    filmed = best_row(result)
    video = out_dir / "demo.mp4"
    try:
        record_episode(specs[filmed], scenarios[hard], video)
        result["video"] = {"file": video.name, "policy": filmed, "scenario": scenarios[hard].name}
        video_note = f"wrote {video} ({filmed} on {scenarios[hard].name})"
    except DependencyNotInstalled as exc:
        video_note = f"no video: {exc} (pip install -e \".[video]\")"
    (out_dir / "demo.json").write_text(dumps_json(result, indent=1) + "\n")
    print(f"{args.scenarios} suite, {len(scenarios)} scenarios, {horizons(scenarios)}")
    print(table(result))
    nb = next(iter(result["policies"].values()))["aggregate"]["n_bounds"]
    print(f"optimality: fraction of the best known time, capped at 1: mean of min(1, bound / "
          f"damping time) over the {nb} scenarios with a bound (0 if unsettled or tumbled); "
          f"capped mean: mean damping time, "
          f"unsettled or tumbled counted as the horizon")
    if learned:
        print(f"best classical law: {result['targets']['best_classical']}")
    for name in learned:
        t = result["targets"][name]
        missed1 = [k for k, v in t["tier1"].items() if not v]
        missed2 = [k for k, v in t["tier2"].items() if not v]
        print(f"{name}: tier 1 (beat the paper's law and tuned proportional) "
              f"{'met' if t['tier1_met'] else 'missed: ' + ', '.join(missed1)}; tier 2 (score "
              f">= {PUBLISHED_TARGETS['score_min']} and +{PUBLISHED_TARGETS['score_margin']} over "
              f"the best classical law, ...) {'met' if t['tier2_met'] else 'missed: ' + ', '.join(missed2)}")
    print(f"wrote {out_dir / 'demo.json'} and {fig} (responses: {scenarios[hard].name})")
    print(video_note)
    return 0
