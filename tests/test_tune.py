"""Baseline tuning (agents/baselines/tune.py): the benchmark's law policies run by the
benchmark's evaluation, scored by the optimality score against the tuning suite's shipped
bounds (tumbles fail); the tuned gains beat untuned ones, the shipped gains file has its
contract layout, the benchmark suite is never tuned on, the paper's gain reproduces the
paper's three-orbit claim."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.baselines import tune as tb
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.laws import ProportionalController
from gym_libration.benchmark.policies import tuned_gains
from gym_libration.suites.bounds import shipped_records
from gym_libration.suites.scenarios import Scenario, dump_scenarios, load_scenarios


@pytest.fixture(scope="module")
def tiny() -> tuple[list[Scenario], dict]:
    """Three validation scenarios with shipped bounds, and their bounds (fast)."""
    b = {k: r.bound_orbits for k, r in shipped_records("validation").items()}
    scs = [s for s in load_scenarios("validation") if b[s.name] is not None][:3]
    return scs, tb.tuning_bounds(scs)


def test_tuning_bounds_are_the_shipped_ones(tiny) -> None:
    scs, bounds = tiny
    shipped = shipped_records("validation")
    assert bounds == {s.name: shipped[s.name].bound_orbits for s in scs}
    other = [Scenario(name="not-in-a-suite", K=0.61, dpsi0=0.37)]
    with pytest.raises(ValueError, match="no minimum-time bound"):
        tb.tuning_bounds(other)


def test_tiny_grid_beats_untuned_proportional_gain(tiny) -> None:
    scs, bounds = tiny
    untuned = evaluate(ProportionalController(0.25, 0.25), scs, bounds=bounds)["summary"]
    res = tb.tune_proportional(scs, bounds, grid=(0.5, 2.0), maxiter=2)
    assert res.optimality_score > untuned["optimality_score"] + 0.1
    assert set(res.gains) == {"mu1", "mu2"} and all(g > 0 for g in res.gains.values())
    assert res.evaluations > 4  # the grid, then the optimizer
    # the result is the evaluation's own score of the returned gains
    again = evaluate(f"proportional:mu1={res.gains['mu1']!r},mu2={res.gains['mu2']!r}", scs,
                     bounds=bounds)["summary"]
    assert again["optimality_score"] == pytest.approx(res.optimality_score)
    assert again["tumbles"] == res.tumbles


@pytest.mark.slow
def test_optimizer_moves_the_gains_off_a_poor_grid_point(tiny) -> None:
    # A one-point grid at the paper's gain (1, 1), which is not optimal on these scenarios:
    # the optimizer must move the gains and raise the score (it cannot just return the
    # grid point from its cache).
    scs, bounds = tiny
    grid_only = tb.tune_proportional(scs, bounds, grid=(1.0,), maxiter=0)
    refined = tb.tune_proportional(scs, bounds, grid=(1.0,), maxiter=15)
    assert grid_only.gains == {"mu1": 1.0, "mu2": 1.0} and grid_only.evaluations == 1
    assert refined.evaluations > 10
    assert max(abs(np.log(g)) for g in refined.gains.values()) > 0.5  # moved, by > 65 %
    assert refined.optimality_score > grid_only.optimality_score + 0.05
    pd = tb.tune_pd(scs, bounds, kp_grid=(1.0,), kd_grid=(2.0,), maxiter=0)
    assert set(pd.gains) == {"kp1", "kd1", "kp2", "kd2"}


def test_tumble_is_a_failure() -> None:
    sc = [Scenario(name="no-control-tumbles", K=0.5, e=0.0, B_fp=0.05, dpsi0=2.0, orbits=3)]
    summary = evaluate(ProportionalController(0.0, 0.0), sc,
                       bounds={"no-control-tumbles": 1.0})["summary"]
    assert summary["tumbles"] == 1 and summary["optimality_score"] == 0.0
    # score 0, and the tie-breaker counts the tumbled scenario as the whole horizon
    assert tb.objective(summary, 3.0) == pytest.approx(tb.TIE_WEIGHT)
    settled = {"optimality_score": 0.5, "mean_damping_time_capped_orbits": 1.5}
    assert tb.objective(settled, 3.0) == pytest.approx(-0.5 + 0.5 * tb.TIE_WEIGHT)
    with pytest.raises(ValueError, match="no optimality score"):
        tb.objective({"optimality_score": None, "mean_damping_time_capped_orbits": 1.0}, 3.0)


def test_standard_suite_is_refused() -> None:
    with pytest.raises(ValueError, match="benchmark"):
        tb.resolve_scenarios("standard")
    with pytest.raises(ValueError, match="benchmark"):
        tb.resolve_scenarios("validation,standard")


@pytest.mark.parametrize("spec", ["", " , ", "no-such-file.json", "sampled:4"])
def test_bad_scenario_specs(spec: str) -> None:
    with pytest.raises((ValueError, FileNotFoundError)):
        tb.resolve_scenarios(spec)


def test_cli_bad_input_exits_2(tmp_path, capsys: pytest.CaptureFixture) -> None:
    assert tb.main(["--scenarios", "standard", "--out", str(tmp_path / "g.json")]) == 2
    assert "benchmark" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # no default output: the shipped file is not rewritten
        tb.main(["--scenarios", "validation"])
    assert exc.value.code == 2 and "--out" in capsys.readouterr().err
    assert not (tmp_path / "g.json").exists()


def test_cli_writes_gains_file_with_the_module_grids(tmp_path, tiny, monkeypatch) -> None:
    """The module grids are read at the call: in 0.3.0 they were default arguments, so these
    patches did nothing and the test ran the full grids (36, 144 and 144 candidates)."""
    scs, bounds = tiny
    monkeypatch.setattr(tb, "MU_GRID", (1.0, 3.0))
    monkeypatch.setattr(tb, "KP_GRID", (1.0,))
    monkeypatch.setattr(tb, "KD_GRID", (3.0,))
    scen, bfile, out = tmp_path / "s.json", tmp_path / "b.json", tmp_path / "gains.json"
    two = {s.name: bounds[s.name] for s in scs[:2]}
    dump_scenarios(scs[:2], scen)
    bfile.write_text(json.dumps(two))  # a plain bounds file {name: bound}
    assert tb.main(["--scenarios", str(scen), "--bounds", str(bfile), "--maxiter", "0",
                    "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["version"] == 1 and doc["objective"]["n_scenarios"] == 2
    assert doc["objective"]["n_bounds"] == 2 and "optimality score" in doc["objective"]["name"]
    assert {k: doc["objective"][k]["evaluations"] for k in tb.LAWS} == {
        "proportional": 4, "pd": 1, "tracking_pd": 1}  # the patched grids, no optimizer step
    assert doc["pd"] == {"kp1": 1.0, "kd1": 3.0, "kp2": 1.0, "kd2": 3.0}
    best = doc["proportional"]
    score = evaluate(f"proportional:mu1={best['mu1']},mu2={best['mu2']}", scs[:2],
                     bounds=two)["summary"]
    assert doc["objective"]["proportional"]["optimality_score"] == pytest.approx(
        score["optimality_score"])
    # re-tune one law: the others keep their entries of the file
    monkeypatch.setattr(tb, "MU_GRID", (2.0,))
    assert tb.main(["--scenarios", str(scen), "--bounds", str(bfile), "--laws", "proportional",
                    "--maxiter", "0", "--out", str(out)]) == 0
    doc2 = json.loads(out.read_text())
    assert doc2["proportional"] == {"mu1": 2.0, "mu2": 2.0}
    assert doc2["pd"] == doc["pd"] and doc2["tracking_pd"] == doc["tracking_pd"]


def test_shipped_gains_file_layout() -> None:
    doc = tuned_gains()
    assert doc["version"] == tb.GAINS_VERSION
    assert set(doc["proportional"]) == {"mu1", "mu2"}
    assert set(doc["pd"]) == {"kp1", "kd1", "kp2", "kd2"}
    assert doc["paper"] == tb.PAPER_GAIN
    assert "standard" not in doc["objective"]["scenarios"].split(",")
    assert doc["source"]


def test_shipped_tuned_gains_beat_paper_gain_on_validation() -> None:
    val = load_scenarios("validation")
    paper = evaluate("paper-proportional", val)["summary"]["median_damping_time_orbits"]
    tuned = evaluate("tuned-proportional", val)["summary"]["median_damping_time_orbits"]
    assert tuned < paper


def test_paper_gain_damps_paper_worst_case_within_three_orbits() -> None:
    """Fig. 9's claim with mu1 = mu2 = 1: circular orbit, tau_max = 2, psi0' = phi0' = 2."""
    sc = [s for s in load_scenarios("standard") if s.name.startswith("paper-circular")]
    assert sc
    rows = evaluate(ProportionalController(**tb.PAPER_GAIN), sc)["scenarios"]
    assert not any(r["tumbled"] for r in rows)
    assert all(r["damping_time_orbits"] is not None and r["damping_time_orbits"] <= 3.0
               for r in rows)
