"""Minimum-time damping (gym_libration.benchmark.optimal): the bang-bang limit of the harmonic
oscillator, no slower than tuned PD on suite scenarios, the env replays the optimum, clear
statuses for infeasible requests, the CLI contract."""

import json
import math

import numpy as np
import pytest
from scipy.optimize import least_squares

from gym_libration import simulate
from gym_libration.benchmark.evaluation import rollout, summarize
from gym_libration.benchmark.optimal import OptimalPolicy, minimum_time, optimal_bounds, solve_scenario
from gym_libration.benchmark.policies import make_policy
from gym_libration.cli import main
from gym_libration.control import PD
from gym_libration.params import LibrationParams
from gym_libration.suites.bounds import SETTINGS_KEY
from gym_libration.suites.scenarios import Scenario, dump_scenarios, load_scenarios

H = math.radians(3.0)  # the control interval [rad]


def _flow(y: np.ndarray, v: float, t: float) -> np.ndarray:
    """Exact flow of y'' + y = v over time t (rotation about (v, 0))."""
    c, s = math.cos(t), math.sin(t)
    d = y[0] - v
    return np.array([v + c * d + s * y[1], -s * d + c * y[1]])


def _backward(sigma: float, tau1: float, T: float) -> np.ndarray:
    """State reached from the origin in backward time T under the time-optimal structure:
    the last arc (duration tau1 ≤ π) with v = sigma, then arcs of π with alternating sign."""
    y = np.zeros(2)
    v, seg, left = sigma, tau1, T
    while left > 1e-15:
        d = min(seg, left)
        y = _flow(y, v, -d)
        left -= d
        v, seg = -v, math.pi
    return y


def _bang_bang_min_time(omega: float, tau: float, x0: float, dx0: float) -> float:
    """Minimum time [rad of θ] to bring x'' + ω² x = u, |u| ≤ τ from (x0, x0') to rest at 0.

    Pontryagin: the optimal control is bang-bang with switches every π/ω, so the start lies on
    a backward bang-bang arc from the origin; scaled y = x ω²/τ, s = ω t (y'' + y = v, |v| ≤ 1).
    """
    target = np.array([x0 * omega ** 2 / tau, dx0 * omega / tau])
    best = math.inf
    for sigma in (1.0, -1.0):
        for tau1 in np.linspace(0.1, math.pi, 8):
            for T in np.linspace(0.5, 30.0, 30):
                sol = least_squares(lambda z, s=sigma: _backward(s, z[0], z[1]) - target,
                                    [tau1, T], bounds=([0.0, 0.0], [math.pi, 60.0]))
                if sol.cost < 1e-20:
                    best = min(best, sol.x[1])
    return best / omega


@pytest.mark.slow
def test_single_axis_linearised_matches_bang_bang_minimum_time():
    # Circular orbit, no atmosphere, planar, small motion: psi'' + 3K psi = u, |u| <= tau.
    K, tau, dpsi0 = 1.0, 0.02, 0.05
    params = LibrationParams(K=K, e=0.0, B_fp=0.0, tau1_max=tau, tau2_max=tau)
    t_star = _bang_bang_min_time(math.sqrt(3 * K), tau, 0.0, dpsi0)
    assert 40 * H < t_star < 120 * H  # several switches, well resolved by the grid
    # a band far below the motion (1e-4 of 0.03 rad) makes "settled" = "at rest at 0"
    res = minimum_time(params, [0.0, dpsi0, 0.0, 0.0], orbits=3, tol=1e-4, rate_tol=1e-4)
    assert res.status == "solved", res.message
    t_opt = res.damping_time_orbits * 2 * math.pi
    # piecewise-constant controls on a 3 deg grid cannot beat the continuous bang-bang time
    # and need at most about two intervals more to emulate its off-grid switches
    assert t_star - 0.5 * H <= t_opt <= t_star + 2.0 * H
    assert abs(res.replayed_damping_time_orbits - res.damping_time_orbits) <= 1 / 120 + 1e-9
    a = res.deflections[: res.entry_step]
    assert np.mean(np.abs(a[:, 0]) > 0.99) > 0.8  # saturated: bang-bang
    assert res.replay["residual_phi"] < 1e-4  # planar stays planar


@pytest.fixture(scope="module")
def suite_results(tmp_path_factory):
    cache = tmp_path_factory.mktemp("optimal-cache")
    scs = {s.name: s for s in load_scenarios("standard")}
    chosen = [scs["paper-circular-K0.5-B0.3"], scs["std-00-nominal"], scs["std-02-nominal"]]
    # hold "none": the equilibrium (e = 0) / the forced periodic libration (e > 0) as target;
    # the default "best" also tries the tuned-PD limit cycle for e > 0 and can only be faster.
    # laws=(): the optimizer alone, without the classical policies' sequences as a fallback
    # (with them, "no slower than tuned PD" would hold by construction)
    return cache, chosen, [solve_scenario(s, "none", directory=cache, laws=())
                           for s in chosen]


@pytest.mark.slow
def test_replayed_optimum_no_slower_than_tuned_pd(suite_results):
    _, scs, results = suite_results
    tuned = summarize(rollout("tuned-pd", scs), "tuned-pd")
    for sc, res, row in zip(scs, results, tuned["scenarios"]):
        assert res.status == "solved", (sc.name, res.message)
        assert res.source == "optimizer", (sc.name, res.source)  # not a policy's sequence
        assert row["damping_time_orbits"] is not None
        assert res.replayed_damping_time_orbits <= row["damping_time_orbits"] + 1e-9, sc.name
        # the optimizer's own time and the replay agree to one control interval
        assert abs(res.replayed_damping_time_orbits - res.damping_time_orbits) <= 1 / 120 + 1e-9


@pytest.mark.slow
def test_env_rollout_of_the_optimal_policy_reproduces_the_bound(suite_results):
    cache, scs, results = suite_results
    pol = OptimalPolicy(scenarios=scs, hold="none", directory=cache, progress=False)
    out = summarize(rollout(pol, scs), "optimal")
    for res, row in zip(results, out["scenarios"]):
        assert row["damping_time_orbits"] == pytest.approx(res.replayed_damping_time_orbits)
    assert optimal_bounds(scs, "none", directory=cache) == [r.replayed_damping_time_orbits
                                                            for r in results]
    assert optimal_bounds([Scenario(name="unsolved", dpsi0=0.123)], directory=cache) == [None]
    assert isinstance(make_policy("optimal:hold=none"), OptimalPolicy)
    with pytest.raises(ValueError, match="optimal"):
        make_policy("optimal:foo=1")


def test_tumbling_start_is_a_status_not_an_exception():
    params = LibrationParams(K=0.9, e=0.0, B_fp=0.1)
    res = minimum_time(params, [1.6, 0.0, 0.0, 0.0], orbits=4)
    assert res.status == "tumbling_start" and "tumbled" in res.message
    assert res.replayed_damping_time_orbits is None
    # a start no flap torque can save: pitch rate 6 against |u| <= 0.2
    weak = params.replace(tau1_max=0.2, tau2_max=0.2)
    res = minimum_time(weak, [0.0, 6.0, 0.0, 0.0], orbits=2)
    assert res.status == "tumbling_start"
    assert res.damping_time_orbits is None


def test_horizon_too_short_is_a_status():
    params = LibrationParams(K=0.9, e=0.0, B_fp=0.1)
    res = minimum_time(params, [0.0, 1.0, 0.0, 0.0], orbits=1)
    assert res.status == "horizon_too_short"
    # weak flaps need several orbits to damp psi' = 0.5; the horizon allows one
    weak = params.replace(tau1_max=0.01, tau2_max=0.01)
    res = minimum_time(weak, [0.0, 0.5, 0.0, 0.0], orbits=2)
    assert res.status == "horizon_too_short", res.message
    assert res.replayed_damping_time_orbits is None


def test_evaluate_optimal_on_a_file_solves_the_file_s_own_scenarios(tmp_path, monkeypatch,
                                                                     capsys):
    """``libration evaluate --policy optimal --scenarios FILE``: each member is identified as
    the file's scenario, its horizon included, and solved under its name (0.5.6 rebuilt the
    elliptic one from its observation with the default 10-orbit horizon, cached it as
    ``observed-...`` and left it out of the score)."""
    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    f = tmp_path / "two.json"
    dump_scenarios([Scenario(name="c1", K=0.9, e=0.0, B_fp=0.1, dpsi0=0.3, dphi0=0.2, orbits=2),
                    Scenario(name="e1", K=0.9, e=0.05, B_fp=0.1, dpsi0=0.3, dphi0=0.2,
                             orbits=2)], f)
    assert main(["evaluate", "--policy", "optimal", "--scenarios", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["summary"]["optimality_score_reason"] is None
    assert out["summary"]["optimality_score"] == 1.0
    for row in out["scenarios"]:
        assert row["bound_orbits"] == row["damping_time_orbits"] > 0, row
    cached = [json.loads(p.read_text())["scenario"] for p in
              (tmp_path / "cache" / "optimal").glob("*.json")]
    assert {c["name"] for c in cached} == {"c1", "e1"}
    assert {c["orbits"] for c in cached} == {2}


@pytest.mark.slow
def test_cli_optimal_json_contract(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    f = tmp_path / "one.json"
    dump_scenarios([Scenario(name="small", e=0.0, dpsi0=0.3, dphi0=-0.2, orbits=3)], f)
    assert main(["optimal", "--scenario", str(f), "--index", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("damping_time_orbits", "replayed_damping_time_orbits", "status", "wall_s"):
        assert key in out
    assert out["status"] == "solved" and out["replayed_damping_time_orbits"] > 0
    assert list((tmp_path / "cache" / "optimal").glob("*.json"))
    assert main(["optimal", "--scenario", str(f), "--index", "0", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["cached"] and again["replayed_damping_time_orbits"] == \
        out["replayed_damping_time_orbits"]
    assert main(["optimal", "--scenario", str(f), "--index", "5", "--json"]) == 2
    assert "--index" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_bounds_matches_optimal_on_each_scenario(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    f = tmp_path / "two.json"
    dump_scenarios([Scenario(name="c1", e=0.0, dpsi0=0.3, dphi0=-0.2, orbits=2),
                    Scenario(name="c2", e=0.0, K=0.5, dpsi0=-0.4, dphi0=0.3, orbits=2)], f)
    out = tmp_path / "bounds.json"
    assert main(["bounds", "--scenarios", str(f), "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "solved 2" in text and "0 from the cache" in text
    data = json.loads(out.read_text())
    assert data.pop(SETTINGS_KEY)["step_deg"] == 3.0  # the settings the bounds were computed for
    bounds = {k: r["bound_orbits"] for k, r in data.items()}  # records
    assert list(bounds) == ["c1", "c2"] and all(v > 0 for v in bounds.values())
    for i, name in enumerate(bounds):  # the solver of `libration optimal`, without the cache
        assert main(["optimal", "--scenario", str(f), "--index", str(i), "--json",
                     "--no-cache", "--no-progress"]) == 0
        one = json.loads(capsys.readouterr().out)
        assert one["replayed_damping_time_orbits"] == pytest.approx(bounds[name])
    # without --bounds, a scenario file takes its bounds from the cache
    assert main(["evaluate", "--policy", "tuned-pd", "--scenarios", str(f), "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert [r["bound_orbits"] for r in ev["scenarios"]] == pytest.approx(list(bounds.values()))
    assert ev["summary"]["n_bounds"] == 2 and 0 < ev["summary"]["optimality_score"] <= 1
    # a rerun resumes from the cache; a bad output path fails before any solve
    assert main(["bounds", "--scenarios", str(f), "--out", str(out), "--no-progress"]) == 0
    assert "2 from the cache" in capsys.readouterr().out
    assert main(["bounds", "--scenarios", str(f), "--out", str(tmp_path / "no" / "b.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.slow
def test_a_policy_that_settles_bounds_the_solve():
    # weak flaps, a 2-orbit horizon: the optimizer finds nothing within max_nfev=1, but the
    # tuned PD's own sequence settles; it becomes the (achievable) bound
    params = LibrationParams(K=0.9, e=0.0, B_fp=0.1)
    x0 = [0.0, 0.3, 0.0, 0.0]
    from gym_libration.benchmark.optimal import policy_sequence

    pol = policy_sequence(params, x0, 0.0, 2)
    assert pol is not None and pol[1] in ("tuned-pd", "tuned-proportional", "paper-proportional")
    law = PD(1.0, 1.5, 1.0, 1.5)
    res = minimum_time(params, x0, orbits=2, max_nfev=1, laws=[("stand-in", law)])
    assert res.status == "solved" and res.replayed_damping_time_orbits is not None
    tr = simulate(params, np.array(x0), 2.0, controller=law)
    from gym_libration.metrics import damping_metrics

    m = damping_metrics(tr.theta, tr.states, tr.torques, params, tr.tumbled)
    assert res.replayed_damping_time_orbits <= m.damping_time_orbits + 1e-9


@pytest.mark.slow
def test_the_optimizer_warm_started_from_a_slow_policy_improves_on_it():
    from gym_libration.benchmark.optimal import policy_sequence, refine_sequence
    from gym_libration.control import Proportional

    params = LibrationParams(K=0.9, e=0.0, B_fp=0.1)
    x0 = [0.0, 0.3, 0.0, 0.2]
    t_pol, name, a, _ = policy_sequence(params, x0, 0.0, 3, laws=[("slow", Proportional(1, 1))])
    assert name == "slow" and t_pol > 0.5
    t, a_new, metrics, solves = refine_sequence(params, x0, 0.0, 3, a, max_nfev=50)
    assert t < 0.5 * t_pol and solves > 0
    assert metrics["damping_time_orbits"] == pytest.approx(t)  # the replay's own time
