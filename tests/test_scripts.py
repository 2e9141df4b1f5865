"""Scripts parse their arguments and write no shipped data unless asked to."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((ROOT / "scripts").glob("*.py"))
WATCHED = [ROOT / "gym_libration" / "data", ROOT / "docs"]


def _mtimes():
    return {f: f.stat().st_mtime_ns for d in WATCHED for f in d.rglob("*") if f.is_file()}


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_help_parses_and_writes_nothing(script):
    before = _mtimes()
    r = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    assert r.returncode == 0 and "usage:" in r.stdout, r.stderr
    assert _mtimes() == before


def test_make_suites_writes_only_when_asked(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import make_suites
    finally:
        sys.path.pop(0)
    before = _mtimes()
    assert make_suites.main([]) == 0  # compares, writes nothing
    assert make_suites.main(["--check"]) == 0  # the shipped suites are the recorded draws
    assert _mtimes() == before
    assert make_suites.main(["--out", str(tmp_path / "suites")]) == 0
    for suite in ("standard", "validation"):
        written = json.loads((tmp_path / "suites" / f"{suite}.json").read_text())
        shipped = json.loads((ROOT / "gym_libration" / "data" / f"{suite}.json").read_text())
        assert written == shipped
    assert _mtimes() == before
    (tmp_path / "f").write_text("")
    assert make_suites.main(["--out", str(tmp_path / "f")]) == 2
    with pytest.raises(SystemExit):
        make_suites.main(["--write", "--out", str(tmp_path)])  # one or the other


def test_agent_tables_check_finds_a_stale_block(tmp_path, monkeypatch):
    """``scripts/agent_tables.py`` passes on the shipped RESULTS.md and names a block whose
    table is not its record (a changed cell), writing only with ``--write``."""
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import agent_tables
    finally:
        sys.path.pop(0)
    assert agent_tables.main([]) == 0
    text = agent_tables.RESULTS.read_text()
    stale = tmp_path / "RESULTS.md"
    rounds = agent_tables.block(text, "distill-rounds")
    stale.write_text(text.replace(rounds, rounds.replace("|", "| x", 1), 1))
    monkeypatch.setattr(agent_tables, "RESULTS", stale)
    assert agent_tables.main([]) == 1 and "x" in stale.read_text()
    assert agent_tables.main(["--write"]) == 0 and stale.read_text() == text


@pytest.mark.parametrize(("script", "argv", "match"), [
    ("results_vs_bound.py", ["--no-agents", "--agents", "agents/trained"], "--no-agents"),
    ("results_vs_bound.py", ["--marker", "x"], "--marker names the table to replace in --out"),
    ("results_vs_bound.py", ["--out", "no/such.md"], "--out 'no/such.md' is not a file"),
    ("optimal_report.py", ["--marker", "x"], "--marker names the table to replace in --out"),
    ("bench_stability.py", ["--backend", "serial", "--workers", "3"], "--workers 3"),
])
def test_flags_a_script_would_ignore_are_refused_before_any_work(script, argv, match):
    """Each was accepted and dropped (or, for a missing --out, failed after the whole
    evaluation); now refused at once, naming the flag."""
    before = _mtimes()
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / script), *argv],
                       capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 2 and match in r.stderr, r.stderr
    assert _mtimes() == before
