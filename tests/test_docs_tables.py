"""The generated tables of docs/RESULTS.md are current: each one is held against its generator
(``scripts/results_vs_bound.py``), run again here, and the generators write no file unless
given an explicit output path."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
try:
    import results_vs_bound as rvb
finally:
    sys.path.pop(0)

#: marker in docs/RESULTS.md -> the generator's arguments (suite, with the shipped agents).
TABLES = {"bound-table": ("standard", True), "score-validation": ("validation", True)}


@pytest.mark.slow
@pytest.mark.parametrize("marker", TABLES)
def test_results_table_is_what_its_generator_prints(marker):
    suite, with_agents = TABLES[marker]
    text = rvb.render(suite, agents=ROOT / "agents" / "trained", with_agents=with_agents)
    assert rvb.block(ROOT / "docs" / "RESULTS.md", marker) == text.strip()


@pytest.mark.parametrize("script", ["results_vs_bound.py", "optimal_report.py"])
def test_report_scripts_print_and_write_no_file_without_out(script, tmp_path):
    """0.3.0's defaults rewrote the tracked docs/RESULTS.md and docs/OPTIMAL.md."""
    import json
    import os

    from gym_libration.benchmark.scenarios import Scenario

    sc = tmp_path / "one.json"
    sc.write_text(json.dumps([Scenario(name="one", e=0.0, dpsi0=1.0).to_dict()]))
    docs = {f: f.stat().st_mtime_ns for f in (ROOT / "docs").glob("*.md")}
    env = {**os.environ, "GYM_LIBRATION_CACHE": str(tmp_path / "cache"), "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    argv = [sys.executable, str(ROOT / "scripts" / script), "--scenarios", str(sc)]
    if script == "results_vs_bound.py":
        argv.append("--no-agents")
    r = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "| one |" in r.stdout or "| tuned-pd |" in r.stdout  # the table, printed
    assert {f: f.stat().st_mtime_ns for f in (ROOT / "docs").glob("*.md")} == docs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "one.json"] or \
        sorted(p.name for p in tmp_path.iterdir()) == ["one.json"]
