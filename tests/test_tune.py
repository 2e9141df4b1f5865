"""Baseline tuning (agents/tune_baselines.py): the tuned gains beat untuned ones, the shipped
gains file has its contract layout, the benchmark suite is never tuned on, the paper's gain
reproduces the paper's three-orbit claim."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents import tune_baselines as tb
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.policies import tuned_gains
from gym_libration.benchmark.scenarios import Scenario, load_scenarios
from gym_libration.control import Proportional


@pytest.fixture(scope="module")
def scenarios() -> list[Scenario]:
    """A small seeded draw of the training distribution, 6-orbit horizon (fast)."""
    return tb.sample_scenarios(10, seed=3, orbits=6)


@pytest.mark.slow
def test_tiny_grid_beats_untuned_proportional_gain(scenarios: list[Scenario]) -> None:
    untuned = Proportional(0.25, 0.25).as_array()
    times, _ = tb.damping_times([untuned], scenarios)
    untuned_median = float(np.median(times[0]))
    res = tb.tune_proportional(scenarios, grid=(0.5, 2.0, 4.0), maxiter=8)
    assert res.median_damping_time < untuned_median
    assert set(res.gains) == {"mu1", "mu2"} and all(g > 0 for g in res.gains.values())
    assert res.evaluations > 9  # the grid, then the optimizer


@pytest.mark.slow
def test_optimizer_moves_the_gains_off_a_poor_grid_point(scenarios: list[Scenario]) -> None:
    # A one-point grid at the paper's gain (1, 1), which is not optimal on these scenarios:
    # the optimizer must move the gains and lower the objective (it cannot just return the
    # grid point from its cache).
    grid_only = tb.tune_proportional(scenarios, grid=(1.0,), maxiter=0)
    refined = tb.tune_proportional(scenarios, grid=(1.0,), maxiter=15)
    assert grid_only.gains == {"mu1": 1.0, "mu2": 1.0} and grid_only.evaluations == 1
    assert refined.evaluations > 10
    assert max(abs(np.log(g)) for g in refined.gains.values()) > 0.5  # moved, by > 65 %
    assert refined.median_damping_time < grid_only.median_damping_time - 0.5
    horizon = np.array([s.orbits for s in scenarios], dtype=float)
    obj = [tb.objective(tb.damping_times([Proportional(**r.gains).as_array()], scenarios)[0][0],
                        horizon) for r in (grid_only, refined)]
    assert obj[1] < obj[0] - 0.5
    pd = tb.tune_pd(scenarios, kp_grid=(1.0,), kd_grid=(2.0,), maxiter=0)
    assert set(pd.gains) == {"kp1", "kd1", "kp2", "kd2"}


def test_tumble_counts_as_infinite_damping_time() -> None:
    sc = [Scenario(name="no-control-tumbles", K=0.5, e=0.0, B_fp=0.05, dpsi0=2.0, orbits=3)]
    times, tumbled = tb.damping_times([Proportional(0.0, 0.0).as_array()], sc)
    assert tumbled[0, 0] and np.isinf(times[0, 0])
    assert tb.objective(times[0], np.array([3.0])) == np.inf


def test_standard_suite_is_refused() -> None:
    with pytest.raises(ValueError, match="benchmark"):
        tb.resolve_scenarios("standard", 0)
    with pytest.raises(ValueError, match="benchmark"):
        tb.resolve_scenarios("validation,standard", 0)


@pytest.mark.parametrize("spec", ["sampled:x", "sampled:0", "", "no-such-file.json"])
def test_bad_scenario_specs(spec: str) -> None:
    with pytest.raises((ValueError, FileNotFoundError)):
        tb.resolve_scenarios(spec, 0)


def test_cli_bad_input_exits_2(tmp_path, capsys: pytest.CaptureFixture) -> None:
    assert tb.main(["--scenarios", "standard", "--out", str(tmp_path / "g.json")]) == 2
    assert "benchmark" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # no default output: the shipped file is not rewritten
        tb.main(["--scenarios", "sampled:4"])
    assert exc.value.code == 2 and "--out" in capsys.readouterr().err


def test_cli_writes_gains_file_with_the_module_grids(tmp_path, monkeypatch) -> None:
    """The module grids are read at the call: in 0.3.0 they were default arguments, so these
    patches did nothing and the test ran the full grids (36, 144 and 144 candidates)."""
    monkeypatch.setattr(tb, "MU_GRID", (1.0, 3.0))
    monkeypatch.setattr(tb, "KP_GRID", (1.0,))
    monkeypatch.setattr(tb, "KD_GRID", (3.0,))
    out = tmp_path / "gains.json"
    assert tb.main(["--scenarios", "sampled:4", "--maxiter", "0", "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["version"] == 1 and doc["objective"]["n_scenarios"] == 4
    assert {k: doc["objective"][k]["evaluations"] for k in tb.LAWS} == {
        "proportional": 4, "pd": 1, "tracking_pd": 1}  # the patched grids, no optimizer step
    assert doc["pd"] == {"kp1": 1.0, "kd1": 3.0, "kp2": 1.0, "kd2": 3.0}


def test_shipped_gains_file_layout() -> None:
    doc = tuned_gains()
    assert doc["version"] == tb.GAINS_VERSION
    assert set(doc["proportional"]) == {"mu1", "mu2"}
    assert set(doc["pd"]) == {"kp1", "kd1", "kp2", "kd2"}
    assert doc["paper"] == tb.PAPER_GAIN
    assert "standard" not in doc["objective"]["scenarios"].split(",")
    assert isinstance(doc["seed"], int) and doc["source"]


def test_shipped_tuned_gains_beat_paper_gain_on_validation() -> None:
    val = load_scenarios("validation")
    paper = evaluate("paper-proportional", val)["summary"]["median_damping_time_orbits"]
    tuned = evaluate("tuned-proportional", val)["summary"]["median_damping_time_orbits"]
    assert tuned < paper


def test_paper_gain_damps_paper_worst_case_within_three_orbits() -> None:
    """Fig. 9's claim with mu1 = mu2 = 1: circular orbit, tau_max = 2, psi0' = phi0' = 2."""
    sc = [s for s in load_scenarios("standard") if s.name.startswith("paper-circular")]
    assert sc
    times, tumbled = tb.damping_times([Proportional(**tb.PAPER_GAIN).as_array()], sc)
    assert not tumbled.any()
    assert np.all(times <= 3.0)
