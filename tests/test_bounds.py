"""The optimality score and the bounds files (gym_libration.suites.bounds), in the evaluation's JSON
and on the command line."""

import json

import pytest

from gym_libration.benchmark.evaluation import evaluate
from gym_libration.cli import main
from gym_libration.suites.bounds import (
    DEFAULT_SETTINGS,
    STATUSES,
    BestKnown,
    beats_best_known,
    best_known,
    bounds_json,
    capped_mean_damping_time,
    default_bounds,
    optimality_score,
    parse_bound_records,
    parse_bounds,
    read_bound_records,
    read_bound_settings,
    read_bounds,
    scenario_score,
    shipped_records,
)
from gym_libration.suites.scenarios import SUITES, Scenario, load_scenarios

TWO = [Scenario(name="easy", e=0.0, dpsi0=1.0, dphi0=-1.0, orbits=4),
       Scenario(name="tumbles", K=0.5, e=0.05, dpsi0=2.0, dphi0=2.0, orbits=4)]


def test_score_of_a_hand_made_evaluation():
    # settled slower than the bound, faster than the bound, unsettled, tumbled, no bound
    times = [2.0, 0.3, None, 1.0, 0.7]
    tumbled = [False, False, False, True, False]
    bounds = [0.5, 0.4, 1.0, 0.2, None]
    assert [scenario_score(t, b, k) for t, b, k in zip(times, bounds, tumbled)] == \
        [0.25, 1.0, 0.0, 0.0, None]
    assert optimality_score(times, bounds, tumbled) == pytest.approx((0.25 + 1.0) / 4)
    assert optimality_score(times, [None] * 5, tumbled) is None
    assert scenario_score(0.0, 0.0) == 1.0  # settled from the start, bound 0
    assert capped_mean_damping_time(times, [10] * 5, tumbled) == pytest.approx(
        (2.0 + 0.3 + 10 + 10 + 0.7) / 5)
    with pytest.raises(ValueError, match="5 damping times but 2 bounds"):
        optimality_score(times, [1.0, 1.0])
    # faster than the best known time on the second scenario only (the cap hides it)
    assert beats_best_known(times, bounds, tumbled) == 1
    assert beats_best_known([0.1, 0.4 + 1e-12], [0.2, 0.4], [True, False]) == 0  # tumbled; a tie
    with pytest.raises(ValueError, match="5 damping times but 2 bounds"):
        beats_best_known(times, [1.0, 1.0])


def test_summary_and_rows_carry_the_score(tmp_path, monkeypatch):
    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "empty-cache"))
    res = evaluate("tuned-pd", TWO, bounds={"easy": 0.1})
    rows, s = res["scenarios"], res["summary"]
    t = rows[0]["damping_time_orbits"]
    assert t is not None and rows[1]["tumbled"]
    assert [r["bound_orbits"] for r in rows] == [0.1, None]
    assert s["n_bounds"] == 1 and s["optimality_score"] == pytest.approx(min(1.0, 0.1 / t))
    assert s["mean_damping_time_capped_orbits"] == pytest.approx((t + 4) / 2)
    assert s["beats_best_known"] == 0  # slower than 0.1
    assert evaluate("tuned-pd", TWO, bounds={"easy": t + 0.1})["summary"]["beats_best_known"] == 1
    both = evaluate("tuned-pd", TWO, bounds={"easy": 0.1, "tumbles": 0.5})["summary"]
    assert both["optimality_score"] == pytest.approx(min(1.0, 0.1 / t) / 2)  # tumbled: 0
    none = evaluate("tuned-pd", TWO)["summary"]  # not shipped, not cached
    assert none["optimality_score"] is None and none["n_bounds"] == 0
    assert none["mean_damping_time_capped_orbits"] == pytest.approx((t + 4) / 2)
    json.dumps(res, allow_nan=False)


def test_shipped_suites_have_bounds_by_default():
    for suite in SUITES:
        b = {k: r.bound_orbits for k, r in shipped_records(suite).items()}
        scs = load_scenarios(suite)
        if suite == "standard":
            assert len(b) == len(scs) and sum(v is not None for v in b.values()) >= 46
        assert default_bounds(scs) == [b.get(s.name) for s in scs] or not b
    std = load_scenarios("standard")
    # a changed scenario under a shipped name is not the shipped one
    moved = Scenario(**{**std[0].to_dict(), "dpsi0": std[0].dpsi0 + 0.01})
    assert default_bounds([moved]) == [None]


@pytest.mark.parametrize("data, match", [
    ([1, 2], "must be a JSON object"),
    ({"nope": 1.0}, "entry 'nope' names no scenario"),
    ({"easy": -0.5}, r"entry 'easy': bound_orbits=-0.5 is outside the allowed range \[0, inf\)"),
    ({"easy": "fast"}, r"entry 'easy': bound_orbits must be a number of orbits in \[0, inf\) "
                       r"or null, got 'fast'"),
    ({"easy": True}, "entry 'easy': bound_orbits must be a number of orbits"),
    ({"easy": float("inf")}, "entry 'easy'.*finite"),
    ({"easy": {"bound_orbits": 0.2, "source": "optimizer"}}, "entry 'easy': missing required key 'status'"),
    ({"easy": {"bound_orbits": 0.2, "source": "optimizer", "status": "great"}},
     "entry 'easy': status must be one of"),
    ({"easy": {"bound_orbits": 0.2, "source": "optimizer", "status": "tumbling_start"}},
     "entry 'easy': a bound goes with status 'solved'"),
    ({"easy": {"bound_orbits": None, "source": None, "status": "solved"}},
     "entry 'easy': a bound goes with status 'solved'"),
    ({"easy": {"bound_orbits": 0.2, "source": "", "status": "solved"}}, "entry 'easy': source"),
    ({"easy": {"bound_orbits": None, "source": "tuned-pd", "status": "no_reference"}},
     "entry 'easy': an entry without a bound has source null"),
    ({"easy": {"bound_orbits": -1, "source": "optimizer", "status": "solved"}},
     "entry 'easy': bound_orbits=-1 is outside the allowed range"),
])
def test_bad_bounds_are_one_line_errors(data, match):
    with pytest.raises(ValueError, match=match) as err:
        parse_bounds(data, TWO, "b.json")
    assert "\n" not in str(err.value) and str(err.value).startswith("b.json: ")


def test_bounds_file_round_trip_and_cli_errors(tmp_path, capsys):
    f = tmp_path / "b.json"
    records = {"easy": best_known(0.25, "tuned-pd+optimizer", "solved"),
               "tumbles": best_known(float("nan"), "optimizer", "tumbling_start")}
    assert records == {"easy": BestKnown(0.25, "optimizer", "solved"),  # the optimizer improved it
                       "tumbles": BestKnown(None, None, "tumbling_start")}
    f.write_text(bounds_json(records))
    assert "NaN" not in f.read_text() and len(f.read_text().splitlines()) == 5  # a line each
    assert read_bound_settings(f) == DEFAULT_SETTINGS  # the settings line first
    assert json.loads(f.read_text())["easy"] == {"bound_orbits": 0.25, "source": "optimizer",
                                                 "status": "solved"}
    assert read_bound_records(f, TWO) == records
    assert read_bounds(f, TWO) == {"easy": 0.25, "tumbles": None}
    with pytest.raises(ValueError, match="status='solve' must be one of"):
        best_known(0.2, "optimizer", "solve")
    sc = tmp_path / "s.json"
    sc.write_text(json.dumps([s.to_dict() for s in TWO]))
    assert main(["evaluate", "--policy", "tuned-pd", "--scenarios", str(sc), "--bounds", str(f),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["summary"]["n_bounds"] == 1 and out["scenarios"][0]["bound_orbits"] == 0.25
    assert main(["evaluate", "--policy", "tuned-pd", "--scenarios", str(sc), "--bounds", str(f),
                 "--no-progress"]) == 0
    assert "optimality score" in capsys.readouterr().out
    for text, match in [('{"ghost": 1}', "entry 'ghost' names no scenario"),
                        ('{"easy": -1}', "entry 'easy'"),
                        ('{"easy": NaN}', "'easy': bound_orbits=nan must be a finite"),
                        ('{"easy": [1]}', "entry 'easy'"), ("{", "invalid JSON")]:
        f.write_text(text)
        assert main(["evaluate", "--policy", "none", "--scenarios", str(sc),
                     "--bounds", str(f)]) == 2
        err = capsys.readouterr().err
        assert match in err and err.count("\n") == 1, err
    assert main(["evaluate", "--policy", "none", "--scenarios", str(sc),
                 "--bounds", str(tmp_path / "missing.json")]) == 2
    assert "not found" in capsys.readouterr().err


def test_demo_table_shows_both_figures():
    from gym_libration.benchmark.comparison import compare, table

    result, _ = compare({"tuned-pd": "tuned-pd", "none": "none"}, TWO, bounds={"easy": 0.1})
    agg = result["policies"]["tuned-pd"]["aggregate"]
    assert agg["n_bounds"] == 1 and 0 < agg["optimality_score"] <= 1
    assert result["policies"]["none"]["aggregate"]["optimality_score"] == 0.0
    text = table(result)
    assert "optimality" in text and "capped mean" in text
    assert f"{agg['optimality_score']:.3f}" in text
    assert f"{agg['mean_damping_time_capped_orbits']:.3f}" in text


def test_cli_bounds_reports_a_failing_scenario_and_goes_on(tmp_path, monkeypatch, capsys):
    import gym_libration.benchmark.optimal as opt

    def fake(sc, hold="best", **kw):
        if sc.name == "tumbles":
            raise ValueError("the hold law cannot hold this satellite")
        return opt.OptimalResult(status="solved", message="fake",
                                 replayed_damping_time_orbits=0.5)

    monkeypatch.setattr(opt, "solve_scenario", fake)
    sc = tmp_path / "s.json"
    sc.write_text(json.dumps([s.to_dict() for s in TWO]))
    out = tmp_path / "b.json"
    assert main(["bounds", "--scenarios", str(sc), "--out", str(out), "--no-progress"]) == 0
    io = capsys.readouterr()
    assert "error 1" in io.out and "solved 1" in io.out
    assert "tumbles: ValueError: the hold law cannot hold" in io.err
    assert json.loads(out.read_text()) == {
        "_settings": DEFAULT_SETTINGS,  # what the bounds were computed for
        "easy": {"bound_orbits": 0.5, "source": "optimizer", "status": "solved"},
        "tumbles": {"bound_orbits": None, "source": None, "status": "error"}}
    assert main(["bounds", "--scenarios", str(sc), "--out", str(out), "--workers", "0"]) == 2
    assert "--workers 0 must be at least 1" in capsys.readouterr().err


def test_cli_bounds_caps_the_pool_at_scenarios_and_cpus(tmp_path, monkeypatch, capsys):
    """0.3.0 forked --workers 10000 processes for 2 scenarios (load average 372)."""
    import concurrent.futures

    import gym_libration.benchmark.optimal as opt

    sizes = []

    class Recorder(concurrent.futures.ThreadPoolExecutor):  # records the pool asked for
        def __init__(self, max_workers=None, **kw):
            sizes.append(max_workers)
            super().__init__(max_workers=1)

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", Recorder)
    monkeypatch.setattr(opt, "solve_scenario", lambda sc, hold="best", **kw: opt.OptimalResult(
        status="solved", message="fake", replayed_damping_time_orbits=0.5))
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    sc = tmp_path / "s.json"
    sc.write_text(json.dumps([s.to_dict() for s in TWO]))
    out = tmp_path / "b.json"
    assert main(["bounds", "--scenarios", str(sc), "--out", str(out), "--no-progress",
                 "--workers", "10000"]) == 0
    assert sizes == [2] and read_bounds(out) == {"easy": 0.5, "tumbles": 0.5}
    assert "--workers 10000 capped at 2" in capsys.readouterr().err
    monkeypatch.setattr("os.cpu_count", lambda: 1)  # one CPU: no pool at all
    assert main(["bounds", "--scenarios", str(sc), "--out", str(out), "--no-progress",
                 "--workers", "2"]) == 0
    assert sizes == [2] and "--workers 2 capped at 1" in capsys.readouterr().err


def test_a_bounds_file_of_0_3_0_still_reads():
    old = {"easy": 0.25, "tumbles": None}
    assert parse_bound_records(old, TWO) == {"easy": BestKnown(0.25), "tumbles": BestKnown(None)}
    assert parse_bounds(old, TWO) == old


def test_shipped_bounds_name_their_source_and_status():
    """Every entry of the shipped files is a record: a bound from the optimizer or a law's own
    time, with status "solved", or no bound and the solver's reason."""
    from gym_libration.benchmark.optimal.solver import FALLBACK_LAWS

    for suite in SUITES:
        recs = shipped_records(suite)
        assert set(recs) == {s.name for s in load_scenarios(suite)}, suite
        for name, r in recs.items():
            assert r.status in STATUSES, (suite, name)
            if r.bound_orbits is None:
                assert r.source is None and r.status != "solved", (suite, name)
            else:
                assert r.status == "solved" and r.source in ("optimizer", *FALLBACK_LAWS), name
