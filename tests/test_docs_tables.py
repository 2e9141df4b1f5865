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

    from gym_libration.suites.scenarios import Scenario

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


def test_readme_spearman_is_the_reward_alignment_figure():
    """0.3.0's README said -0.96 where docs/REWARD_ALIGNMENT.md gives -0.951 (the reward's
    description moved to docs/environment.md in 0.4.0)."""
    import json
    import re

    runs = json.loads((ROOT / "docs" / "agents" / "reward_alignment.json").read_text())
    rho = next(r["spearman_return_vs_damping_time"] for r in runs if r["reward"] == "min_time")
    readme = " ".join((ROOT / "docs" / "environment.md").read_text().split())
    said = re.search(r"Spearman correlation of per-scenario return with damping time is (\S+)",
                     readme).group(1)
    assert float(said.replace("−", "-")) == round(rho, 3)
    assert f"**{rho:.3f}**" in (ROOT / "docs" / "REWARD_ALIGNMENT.md").read_text()


def test_docs_link_only_files_inside_the_repository():
    """0.3.0's README linked ../shared/EQUATIONS.md, outside the repository. A page of docs/
    may also link the pages the site generates (mkdocs_hooks.py: the env manual, the CLI, the
    API reference, the changelog, the home page)."""
    import re

    sys.path.insert(0, str(ROOT))
    try:
        from mkdocs_hooks import GENERATED
    finally:
        sys.path.pop(0)
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = doc.read_text()
        for target in re.findall(r"\]\(([^)#\s]+)", text) + re.findall(r"`(\.\./[^`]+)`", text):
            if "://" in target:
                continue
            if doc.parent.name == "docs" and target.startswith(GENERATED):
                continue
            path = (doc.parent / target).resolve()
            assert path.is_relative_to(ROOT) and path.exists(), f"{doc.name}: {target}"
    assert "docs/EQUATIONS.md" in (ROOT / "README.md").read_text()


def test_docstrings_say_what_the_code_does():
    """The help texts and docstrings the issue found contradicting the code (checked by what
    the code does, not by its source text)."""
    import numpy as np
    import yaml

    import gym_libration as gl
    from gym_libration.observation import _clip

    # observation: the clip of a non-finite entry
    assert _clip(float("nan"), 20.0) == 20.0 and _clip(float("-inf"), 20.0) == -20.0
    assert "NaN to ``+b``" in _clip.__doc__
    # propagate: a single trajectory keeps its torques whatever store_history says
    tr = gl.simulate(gl.LibrationParams(), [0, 1, 0, 0], 1, store_history=False)
    assert tr.torques is not None and tr.torques.shape == (120, 2)
    assert "``None`` with" not in gl.Trajectory.__doc__
    # orbit: b_fe_array is a Python loop, not vectorised
    from gym_libration import orbit

    p = gl.LibrationParams(e=0.1, B_fp=0.3).as_array()
    theta = np.linspace(0.0, 2.0 * np.pi, 7).reshape(7, 1)
    got = orbit.b_fe_array(theta, p)  # element by element the compiled b_fe, any shape
    assert got.shape == (7, 1)
    np.testing.assert_array_equal(got.ravel(), [orbit.b_fe(float(t), p) for t in theta.ravel()])
    assert "Vectorised" not in orbit.b_fe_array.__doc__
    # agents.train: what it trains on and which model it keeps
    from agents.cloning import train
    from agents.common import callbacks

    kwargs = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())
    assert "randomize='suite'" in kwargs["agents.train"]["Libration-v0"]["env_kwargs"]
    assert 'randomize="suite"' in train.__doc__ and "randomize=True" not in train.__doc__
    better = callbacks.selection_key({"optimality_score": 0.6, "median_damping_time_orbits": 2.0})
    worse = callbacks.selection_key({"optimality_score": 0.5, "median_damping_time_orbits": 1.0})
    assert better < worse and "highest optimality score" in train.__doc__
    # tune_baselines: three laws, through the propagator and the vector env
    from agents.baselines import tune as tb

    assert sorted(tb.LAWS) == ["pd", "proportional", "tracking_pd"]
    assert "both laws" not in tb.__doc__ and "three" in tb.__doc__.lower()


def _rows(text: str) -> dict[str, list[str]]:
    """The rows ``| name | a | b | ... |`` of the first Markdown table of ``text`` as
    {name: [a, b, ...]} (bold stripped; later tables, e.g. the score per class, are not read)."""
    out = {}
    for line in text.splitlines():
        if out and not line.startswith("|"):
            break
        cells = [c.strip().replace("*", "") for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and len(cells) > 3 and not set(cells[1]) <= set("-") \
                and cells[0] != "policy":
            out[cells[0]] = cells[1:]
    return out


def test_demo_table_and_readme_standing_agree_with_the_generated_bound_table():
    """The hand-placed copies (docs/RESULTS.md's demo table, the README's standing) hold the
    generated table's figures: median damping, optimality score, capped mean."""
    gen = _rows(rvb.block(ROOT / "docs" / "RESULTS.md", "bound-table"))
    demo = _rows(rvb.block(ROOT / "docs" / "RESULTS.md", "demo-table"))
    assert set(demo) <= set(gen) and len(demo) == 6
    for name, cells in demo.items():
        assert cells[:3] == gen[name][:3], name
    readme = _rows((ROOT / "README.md").read_text().split("<!-- agents-standing -->")[1]
                   .split("<!-- /agents-standing -->")[0])
    readme = {k: v for k, v in readme.items() if "from scratch" not in k}  # tests/test_scratch.py
    names = {"paper": "paper", "tuned proportional": "tuned-proportional", "tuned PD": "tuned-pd",
             "tuned tracking PD (best classical)": "tuned-tracking-pd", "PPO (pure)": "ppo",
             "SAC (pure)": "sac"}
    assert set(readme) == set(names)
    for label, cells in readme.items():
        score, median, capped = cells[:3]
        assert [median, score, capped] == gen[names[label]][:3], label


def test_demo_and_targets_tables_are_demo_json_and_target_check():
    """docs/RESULTS.md's demo table (settled, tumbles, effort) is docs/agents/demo.json (what
    ``libration demo --out docs/agents`` writes), its figures are the generated bound table's,
    and the targets table says met / missed as ``comparison.target_check`` does on it."""
    import json

    from gym_libration.benchmark.comparison import target_check
    from gym_libration.cli.demo import AGENTS

    demo = json.loads((ROOT / "docs" / "agents" / "demo.json").read_text())
    gen = _rows(rvb.block(ROOT / "docs" / "RESULTS.md", "bound-table"))
    for name, cells in _rows(rvb.block(ROOT / "docs" / "RESULTS.md", "demo-table")).items():
        a = demo["policies"][name]["aggregate"]
        assert cells == [f"{a['median_damping_time_orbits']:.3f}", f"{a['optimality_score']:.3f}",
                         f"{a['mean_damping_time_capped_orbits']:.3f}",
                         f"{100 * a['settled_fraction']:.0f} %", str(a["tumbles"]),
                         f"{a['median_control_effort']:.2f}"], name
        assert cells[:3] == gen[name][:3], name
    classical = ["paper", "tuned-proportional", "tuned-pd", "tuned-tracking-pd"]
    learned = [a for a in AGENTS if a in demo["policies"]]  # the distilled and from-scratch rows
    assert {"ppo", "sac", "scratch-ppo", "scratch-sac"} <= set(learned)
    check = target_check(demo, learned, "paper", "tuned-proportional", classical)
    assert check == demo["targets"]
    rows = [r for r in rvb.block(ROOT / "docs" / "RESULTS.md", "targets-table").splitlines()
            if r.startswith("| tier")]
    keys = [*check["ppo"]["tier1"], *check["ppo"]["tier2"]]
    assert len(rows) == len(keys) == 10
    for row, key in zip(rows, keys):
        tier = "tier1" if key in check["ppo"]["tier1"] else "tier2"
        for agent, cell in zip(("ppo", "sac"), row.strip("|").split("|")[1:]):
            assert cell.strip().endswith("met") != cell.strip().endswith("missed**"), row
            assert cell.strip().endswith(" met") == check[agent][tier][key], (row, agent)


def _reward_alignment():
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import reward_alignment
    finally:
        sys.path.pop(0)
    return reward_alignment


def test_reward_alignment_page_is_its_generators_markdown_of_the_recorded_figures():
    import json

    ra = _reward_alignment()
    runs = json.loads((ROOT / "docs" / "agents" / "reward_alignment.json").read_text())
    assert ra.markdown(runs) == (ROOT / "docs" / "REWARD_ALIGNMENT.md").read_text()


@pytest.mark.slow
def test_reward_alignment_figures_are_current_for_the_classical_policies():
    """The recorded returns and damping times of the classical policies, run again (the
    minimum-time replay needs the solver's cache and is left out)."""
    import json

    ra = _reward_alignment()
    runs = json.loads((ROOT / "docs" / "agents" / "reward_alignment.json").read_text())
    for run in runs:
        recorded = {r["policy"]: r for r in run["policies"] if r["policy"] != "optimal"}
        now = ra.alignment(run["suite"], tuple(recorded), reward=run["reward"])
        for r in now["policies"]:
            want = recorded[r["policy"]]
            assert r["mean_return"] == pytest.approx(want["mean_return"], abs=1e-6), r["policy"]
            assert r["mean_damping_time_capped_orbits"] == pytest.approx(
                want["mean_damping_time_capped_orbits"], abs=1e-9)
            assert r["tumbles"] == want["tumbles"]
