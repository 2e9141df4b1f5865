"""The shipped agents (agents/trained/{ppo,sac}): they load with their configs, are small, are
what their config says (pure agents: the network's output is the deflection), and on a handful
of suite scenarios settle faster than the tuned proportional controller. The demo runs end to
end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.policies import ResidualPolicy, SB3Policy
from gym_libration.benchmark.sb3_models import load_sb3_policy
from gym_libration.cli import main as cli_main
from gym_libration.observation import OBS_DIM
from gym_libration.suites.scenarios import load_scenarios

TRAINED = Path(__file__).resolve().parents[1] / "agents" / "trained"
ALGOS = ("ppo", "sac")
#: A handful of standard-suite scenarios: the paper's three worst cases and four nominal ones.
HANDFUL = ("paper-circular-K1-B0.05", "paper-circular-K0.9-B0.1", "paper-circular-K0.5-B0.3",
           "std-02-nominal", "std-07-nominal", "std-10-nominal", "std-21-nominal")


@pytest.fixture(scope="module")
def handful() -> list:
    by_name = {s.name: s for s in load_scenarios("standard")}
    return [by_name[n] for n in HANDFUL]


def _median(res: dict) -> float:
    return float(np.median([np.inf if r["damping_time_orbits"] is None
                            else r["damping_time_orbits"] for r in res["scenarios"]]))


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_agent_files_and_config(algo: str) -> None:
    folder = TRAINED / algo
    for name in ("model.zip", "config.yml", "args.yml", "versions.yml", "evaluation.json"):
        assert (folder / name).is_file(), folder / name
    # the observation normalisation is folded into the network: plain SB3 loads it whole
    assert not (folder / "vecnormalize.pkl").exists()
    assert (folder / "model.zip").stat().st_size < 5 * 2**20
    cfg = yaml.safe_load((folder / "config.yml").read_text())
    assert cfg["algo"] == algo and isinstance(cfg["seed"], int) and cfg["normalize"] is False
    assert "validation" in cfg["selection"]
    assert cfg["pure"] is True and not cfg["residual"]
    assert cfg["training"]["method"].startswith("DAgger distillation")  # agents.distillation.distill
    # the labels' holding law (training only, not at run time): a tracking PD with fixed gains
    assert cfg["training"]["teacher_hold"].startswith("tracking-pd:kp1=")


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_agent_loads_as_its_config_says(algo: str) -> None:
    cfg = yaml.safe_load((TRAINED / algo / "config.yml").read_text())
    pol = load_sb3_policy(TRAINED / algo)
    assert isinstance(pol, SB3Policy) and not isinstance(pol, ResidualPolicy)  # pure
    assert type(pol.model).__name__.lower() == algo == cfg["algo"]
    a, _ = pol.predict(np.zeros((3, OBS_DIM), np.float32))
    assert a.shape == (3, 2) and np.all(np.abs(a) <= 1)


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_agent_settles_faster_than_tuned_proportional(algo: str, handful) -> None:
    agent = _median(evaluate(load_sb3_policy(TRAINED / algo), handful))
    prop = _median(evaluate("tuned-proportional", handful))
    assert agent < prop


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_agent_scores_exactly_as_the_demo_json_records(algo: str) -> None:
    """The shipped agents' standard-suite results and the bounds they are scored against are
    those docs/agents/demo.json recorded (0.4.0), scenario by scenario: the restructurings
    since (the reward's home, the suites below the env) changed no behaviour."""
    rec = json.loads((TRAINED.parents[1] / "docs" / "agents" / "demo.json").read_text())
    rec = rec["policies"][algo]
    res = evaluate(f"sb3:{TRAINED / algo / 'model.zip'}", "standard")
    old = {r["name"]: r for r in rec["evaluation"]["scenarios"]}
    assert [r["name"] for r in res["scenarios"]] == list(old)
    for r in res["scenarios"]:
        for key in ("damping_time_orbits", "tumbled", "bound_orbits", "control_effort"):
            assert r[key] == old[r["name"]][key], (r["name"], key)
    assert res["summary"]["optimality_score"] == rec["aggregate"]["optimality_score"]


def test_demo_writes_table_json_and_figure(tmp_path: Path, handful, capsys) -> None:
    scen = tmp_path / "few.json"
    scen.write_text(json.dumps([s.to_dict() for s in handful[:3]]))
    assert cli_main(["demo", "--out", str(tmp_path / "out"), "--scenarios", str(scen)]) == 0
    out = capsys.readouterr().out
    rows = {"paper", "tuned-proportional", "tuned-pd", "tuned-tracking-pd", "ppo", "sac",
            "scratch-ppo", "scratch-sac"}  # the from-scratch agents beside the distilled ones
    for name in rows:
        assert name in out
    assert "optimality" in out and "capped mean" in out
    doc = json.loads((tmp_path / "out" / "demo.json").read_text())
    assert set(doc["policies"]) == rows
    assert {"ppo", "sac", "scratch-ppo", "scratch-sac", "best_classical"} <= set(doc["targets"])
    for algo in ("ppo", "sac", "scratch-ppo", "scratch-sac"):
        assert set(doc["targets"][algo]["tier1"]) == {
            "score_above_paper", "score_above_tuned_proportional", "median_below_paper",
            "median_below_tuned_proportional", "tumbles_at_most_paper"}
    assert (tmp_path / "out" / "demo.png").stat().st_size > 10_000
    filmed = doc["video"]["policy"]  # the best-scoring row, on the overlaid scenario
    assert filmed == max(rows, key=lambda n: doc["policies"][n]["aggregate"]["optimality_score"])
    assert doc["video"]["scenario"] == doc["overlaid_scenario"]
    assert (tmp_path / "out" / "demo.mp4").stat().st_size > 10_000


def test_demo_adds_your_own_policies(tmp_path: Path, handful, capsys) -> None:
    scen = tmp_path / "few.json"
    scen.write_text(json.dumps([s.to_dict() for s in handful[:3]]))
    mine = ["proportional:mu1=0.5,mu2=0.5", f"sb3:{TRAINED / 'ppo' / 'model.zip'}"]
    argv = ["demo", "--out", str(tmp_path / "out"), "--scenarios", str(scen), "--no-agents"]
    assert cli_main(argv + ["--policy", mine[0], "--policy", mine[1]]) == 0
    out = capsys.readouterr().out
    doc = json.loads((tmp_path / "out" / "demo.json").read_text())
    assert list(doc["policies"])[-2:] == mine  # after the baselines, in the order given
    alone = evaluate(mine[0], handful[:3])["summary"]
    for spec in mine:
        agg = doc["policies"][spec]["aggregate"]
        for key in ("optimality_score", "tumbles", "median_damping_time_orbits",
                    "mean_damping_time_capped_orbits", "beats_best_known"):
            assert key in agg, key
        assert spec in out  # a row of the table
    agg = doc["policies"][mine[0]]["aggregate"]
    assert agg["optimality_score"] == alone["optimality_score"]
    assert agg["median_damping_time_orbits"] == alone["median_damping_time_orbits"]
    assert (tmp_path / "out" / "demo.png").stat().st_size > 10_000
    # a duplicate row or a bad SPEC is refused before any work
    assert cli_main(argv + ["--policy", "tuned-pd"]) == 2
    assert "already has a row 'tuned-pd'" in capsys.readouterr().err
    assert cli_main(argv + ["--policy", "pd:kp1=oops"]) == 2
    assert "kp1" in capsys.readouterr().err


def test_demo_missing_agent_is_a_clear_error(tmp_path: Path, capsys) -> None:
    assert cli_main(["demo", "--out", str(tmp_path), "--agents", str(tmp_path)]) == 2
    assert "not found" in capsys.readouterr().err


def test_demo_finds_the_agents_outside_an_editable_install(tmp_path: Path, monkeypatch) -> None:
    """--agents, then $GYM_LIBRATION_AGENTS, then ./agents/trained, then the repository beside
    the package (what an editable install gives)."""
    from gym_libration.cli import demo

    monkeypatch.delenv(demo.AGENTS_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    assert demo.agents_dir() == demo.DEFAULT_AGENTS == TRAINED  # this checkout
    here = tmp_path / "agents" / "trained"
    (here / "ppo").mkdir(parents=True)
    (here / "ppo" / "model.zip").write_bytes(b"")
    assert demo.agents_dir() == here  # a clone's root, whatever the install
    monkeypatch.setenv(demo.AGENTS_ENV, str(tmp_path / "elsewhere"))
    assert demo.agents_dir() == tmp_path / "elsewhere"
    assert demo.agents_dir(tmp_path / "given") == tmp_path / "given"
    monkeypatch.setattr(demo, "DEFAULT_AGENTS", tmp_path / "site-packages" / "agents")
    monkeypatch.delenv(demo.AGENTS_ENV)
    (here / "ppo" / "model.zip").unlink()
    assert demo.agents_dir() == tmp_path / "site-packages" / "agents"  # named in the error
    with pytest.raises(FileNotFoundError, match="GYM_LIBRATION_AGENTS"):
        demo.policies(demo.agents_dir())


def test_demo_out_that_is_a_file_is_refused_before_any_work(tmp_path: Path, capsys) -> None:
    f = tmp_path / "results"
    f.write_text("not a directory")
    assert cli_main(["demo", "--out", str(f), "--no-agents"]) == 2
    assert "--out" in capsys.readouterr().err and f.read_text() == "not a directory"
