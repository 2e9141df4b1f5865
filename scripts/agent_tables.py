"""The agents' tables of docs/RESULTS.md, rendered from the shipped records.

    python scripts/agent_tables.py            # compare: exit 1 naming the blocks that differ
    python scripts/agent_tables.py --write    # replace those blocks in docs/RESULTS.md

Each table sits between ``<!-- name -->`` and ``<!-- /name -->`` markers and is one record
rendered by the function of the pipeline that wrote it: the distillation rounds and network
seeds (``agents/trained/distill.json``), the fine-tuning history and the ARS seeds
(``agents/trained/{ppo,sac}/finetune.json``, ``docs/agents/finetune_seeds/``), the from-scratch
results, seeds and learnability probes (``docs/agents/scratch/``). Nothing is written without
``--write``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the repository's agents/ (not installed)

from agents.distillation import distill, finetune  # noqa: E402
from agents.zoo import ship  # noqa: E402
from gym_libration.inputs import parse_once  # noqa: E402

RESULTS = ROOT / "docs" / "RESULTS.md"
TRAINED = ROOT / "agents" / "trained"
SCRATCH = ROOT / "docs" / "agents" / "scratch"
ALGOS = ("ppo", "sac")
#: The from-scratch records (docs/agents/scratch/): 3 seeds of PPO and SAC, one of TQC, CrossQ.
SCRATCH_ALGOS = ("ppo", "sac", "tqc", "crossq")
#: SAC's entries by action cost, 3 seeds at 8e5 steps each: 2 (0.5.4), 8 (0.5.5), 16, and 32
#: (the entry, 0.5.6).
SAC_COST_RECORDS = ("sac_054", "sac_055", "sac_ac16", "sac")


def _json(path: Path) -> dict:
    return json.loads(path.read_text())


def _finetune_seeds() -> str:
    seeds = ROOT / "docs" / "agents" / "finetune_seeds"
    records = {a: [_json(TRAINED / a / "finetune.json")]
               + [_json(f) for f in sorted(seeds.glob(f"{a}-seed*.json"))] for a in ALGOS}
    updates = min(r["config"]["iterations"] for rs in records.values() for r in rs)
    return finetune.seeds_table(records, updates)


#: Marker → the table it holds, rendered from its record.
TABLES: dict[str, Callable[[], str]] = {
    "distill-rounds": lambda: distill.rounds_table(_json(TRAINED / "distill.json")),
    "distill-seeds": lambda: distill.seeds_table(_json(TRAINED / "distill.json")),
    "finetune-history": lambda: finetune.history_table(
        {a: _json(TRAINED / a / "finetune.json") for a in ALGOS}),
    "finetune-seeds": _finetune_seeds,
    "scratch-table": lambda: ship.results_table(
        [_json(SCRATCH / f"{a}.json") for a in SCRATCH_ALGOS]),
    "scratch-seeds": lambda: ship.seeds_table(
        [_json(SCRATCH / f"{a}.json") for a in SCRATCH_ALGOS]),
    "learnability": lambda: ship.learnability_table(_json(SCRATCH / "learnability.json")),
    "sac-probes": lambda: ship.probes_table(_json(SCRATCH / "sac_probes.json")),
    "sac-study-best": lambda: ship.probes_table(_json(SCRATCH / "sac_study_best.json")),
    "ppo-probes": lambda: ship.probes_table(_json(SCRATCH / "ppo_probes.json")),
    "sac-probes-entry": lambda: ship.probes_table(_json(SCRATCH / "sac_probes_entry.json")),
    "ppo-phase": lambda: ship.seeds_table([_json(SCRATCH / "ppo_phase.json")]),
    "ppo-band": lambda: ship.probes_table(_json(SCRATCH / "ppo_band.json")),
    "sac-settle": lambda: ship.probes_table(_json(SCRATCH / "sac_settle.json")),
    "sac-gain": lambda: ship.probes_table(_json(SCRATCH / "sac_gain.json")),
    "sac-ac8": lambda: ship.probes_table(_json(SCRATCH / "sac_ac8.json")),
    "sac-ac8-levers": lambda: ship.probes_table(_json(SCRATCH / "sac_ac8_levers.json")),
    "sac-cost": lambda: ship.entries_table(
        [_json(SCRATCH / f"{name}.json") for name in SAC_COST_RECORDS]),
    "sac-gs2": lambda: ship.probes_table(_json(SCRATCH / "sac_gs2.json")),
    "sac-cycle": lambda: ship.probes_table(_json(SCRATCH / "sac_cycle.json")),
    "ppo-cycle": lambda: ship.entries_table([_json(SCRATCH / "ppo_050.json"),
                                             _json(SCRATCH / "ppo_058.json")]),
    "ppo-shaping": lambda: ship.entries_table([_json(SCRATCH / "ppo_058.json"),
                                               _json(SCRATCH / "ppo.json")]),
    "scratch-td3": lambda: ship.seeds_table([_json(SCRATCH / "td3.json")]),
    "ppo-sw80": lambda: ship.probes_table(_json(SCRATCH / "ppo_sw80.json")),
    "sac-sw80": lambda: ship.probes_table(_json(SCRATCH / "sac_sw80.json")),
}


def block(text: str, name: str) -> str:
    """The text between ``<!-- name -->`` and ``<!-- /name -->`` (stripped)."""
    return text.split(f"<!-- {name} -->", 1)[1].split(f"<!-- /{name} -->", 1)[0].strip()


def render(text: str) -> tuple[str, list[str]]:
    """``text`` with every block of :data:`TABLES` rendered afresh, and the blocks that
    changed."""
    changed = []
    for name, table in TABLES.items():
        new = table()
        if block(text, name) != new:
            changed.append(name)
            head, rest = text.split(f"<!-- {name} -->", 1)
            text = f"{head}<!-- {name} -->\n{new}\n<!-- /{name} -->" + rest.split(
                f"<!-- /{name} -->", 1)[1]
    return text, changed


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="replace the blocks that differ")
    args = parse_once(ap, argv)
    text, changed = render(RESULTS.read_text())
    if args.write and changed:
        RESULTS.write_text(text)
    print(f"{'rewrote' if args.write else 'differ'}: {', '.join(changed)}" if changed
          else f"docs/RESULTS.md: all {len(TABLES)} agent tables are their records")
    return 1 if changed and not args.write else 0


if __name__ == "__main__":
    raise SystemExit(main())
