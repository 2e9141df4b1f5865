"""``libration demo``: the paper's controller, the tuned baselines and the shipped PPO and SAC
agents on the standard suite, one table, a JSON file and a figure. The table has the median
damping time and, against the shipped minimum-time bounds (:mod:`gym_libration.bounds`), the
optimality score and the mean damping time capped at the horizon.

Every policy runs through :func:`gym_libration.comparison.compare` (the evaluation's batched
rollout and damping metrics). The agents are read from ``agents/trained/{ppo,sac}/`` of the
repository (``--agents`` elsewhere); an agent directory that is missing is an error, not a
silently shorter table.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gym_libration.comparison import compare, plot, table, target_check
from gym_libration.scenarios import SUITES, load_scenarios

#: Repository folder of the shipped agents (an editable install keeps the package beside it).
DEFAULT_AGENTS = Path(__file__).resolve().parents[2] / "agents" / "trained"
#: Baseline rows: name → SPEC of :func:`gym_libration.evaluation.make_policy`.
BASELINES = {"paper": "paper-proportional", "tuned-proportional": "tuned-proportional",
             "tuned-pd": "tuned-pd"}
AGENTS = ("ppo", "sac")


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "demo", help="compare the paper's controller, tuned baselines and the shipped agents",
        description="Evaluate the paper's proportional controller, the tuned proportional and "
                    "PD laws and the shipped PPO and SAC agents on the standard suite; print "
                    "one table, write OUT/demo.json and OUT/demo.png.")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--scenarios", default="standard", metavar="FILE|SUITE",
                   help=f"a scenario JSON file or a shipped suite {list(SUITES)} "
                        f"(default standard)")
    p.add_argument("--agents", type=Path, default=DEFAULT_AGENTS, metavar="DIR",
                   help="folder holding ppo/ and sac/ model directories "
                        "(default: the repository's agents/trained)")
    p.add_argument("--no-agents", action="store_true", help="baselines only")
    return p


def policies(agents_dir: Path, with_agents: bool = True) -> dict[str, str]:
    """The demo's rows: name → SPEC (agents as ``sb3:DIR/<algo>/model.zip``)."""
    out = dict(BASELINES)
    if with_agents:
        for algo in AGENTS:
            model = Path(agents_dir) / algo / "model.zip"
            if not model.is_file():
                raise FileNotFoundError(f"shipped agent {str(model)!r} not found (train one "
                                        f"with python -m agents.train, or pass --no-agents)")
            out[algo] = f"sb3:{model}"
    return out


def run(args: argparse.Namespace) -> int:
    specs = policies(args.agents, not args.no_agents)
    scenarios = load_scenarios(args.scenarios)
    result, rollouts = compare(specs, scenarios)
    learned = [a for a in AGENTS if a in specs]
    result["scenarios"] = args.scenarios
    result["targets"] = target_check({k: v["aggregate"] for k, v in result["policies"].items()},
                                     learned, "tuned-proportional", "tuned-pd",
                                     list(BASELINES)) if learned else {}
    args.out.mkdir(parents=True, exist_ok=True)
    fig = args.out / "demo.png"
    hard = plot(result, rollouts, str(fig))
    result["overlaid_scenario"] = scenarios[hard].name
    (args.out / "demo.json").write_text(json.dumps(result, indent=1) + "\n")
    print(f"{args.scenarios} suite, {len(scenarios)} scenarios, "
          f"{scenarios[0].orbits}-orbit horizon")
    print(table(result))
    nb = next(iter(result["policies"].values()))["aggregate"]["n_bounds"]
    print(f"optimality: mean of min(1, bound / damping time) over the {nb} scenarios with a "
          f"minimum-time bound (0 if unsettled or tumbled); capped mean: mean damping time, "
          f"unsettled or tumbled counted as the horizon")
    for name in learned:
        t = result["targets"][name]
        ratio = lambda v: "inf" if v is None else f"{v:.3f}"
        print(f"{name}: {ratio(t['ratio_vs_tuned_proportional'])} x tuned-proportional "
              f"(target <= 0.6), {ratio(t['ratio_vs_tuned_pd'])} x tuned-pd (target <= 0.9), "
              f"tumble target {'met' if t['meets_tumble_target'] else 'missed'}, residual "
              f"target {'met' if t['meets_residual_target'] else 'missed'}")
    print(f"wrote {args.out / 'demo.json'} and {fig} (responses: {scenarios[hard].name})")
    return 0
