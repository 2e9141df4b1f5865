"""Issue 26: no keyword, file or path is taken and ignored; a result scored against bounds of
other settings has no score, and says why."""

import json
import pathlib
import re

import gymnasium as gym
import numpy as np
import pytest

from gym_libration.benchmark.evaluation import evaluate, rollout
from gym_libration.cli import main
from gym_libration.suites.bounds import (
    DEFAULT_SETTINGS,
    bound_settings,
    bounds_json,
    read_bound_settings,
    settings_mismatch,
    shipped_records,
)
from gym_libration.suites.scenarios import Scenario, dump_scenarios, load_scenarios

TWO = [Scenario(name="easy", e=0.0, dpsi0=1.0, dphi0=-1.0, orbits=4),
       Scenario(name="fast", K=0.8, e=0.05, dpsi0=-0.5, dphi0=0.5, orbits=4)]


@pytest.fixture(scope="module")
def std2():
    return load_scenarios("standard")[3:5]  # two shipped scenarios: shipped bounds


@pytest.mark.parametrize("kw,field", [
    ({"tau_max": 0}, "the scenario field 'tau_max'"),
    ({"tau1_max": 0}, "the scenario field 'tau_max' (both axes)"),
    ({"e": 0.5}, "the scenario field 'e'"), ({"K": 0.5}, "the scenario field 'K'"),
    ({"episode_orbits": 1}, "the scenario field 'orbits' (or horizon_orbits=)"),
    ({"disturbance": 0.1}, "the initial state"),
    ({"randomize": True}, "each scenario is one fixed case"),
])
def test_keywords_the_scenarios_set_are_refused_naming_the_field(kw, field):
    """0.3.0 scored tau_max=0, e=0.5, K=0.5 and episode_orbits=1 exactly as without them."""
    with pytest.raises(ValueError, match=f"keyword {next(iter(kw))!r} is set by .*"
                                         + re.escape(field)):
        evaluate("tuned-pd", TWO, **kw)


def test_an_unknown_keyword_is_refused():
    with pytest.raises(ValueError, match=r"unknown keyword\(s\) \['lift'\]"):
        rollout("none", TWO, lift="sine")


def test_physics_and_metric_keywords_are_applied_and_reported():
    """0.3.0 ran lift_curve="sine" and band_tol=0.5 exactly as without them."""
    base = evaluate("tuned-pd", TWO)
    # A law inverts the run's own lift curve (the same torque under either curve), so the
    # flaps' physics shows through a policy of fixed deflections.
    flaps = lambda o: -0.5 * np.sign(o[:, [1, 3]])  # noqa: E731
    sine = evaluate(flaps, TWO, lift_curve="sine")
    wide = evaluate("tuned-pd", TWO, band_tol=0.5, band_rate_tol=0.5)
    assert base["settings"] == {"step_deg": 3.0, "lift_curve": "linear", "band_tol": 0.02,
                                "band_rate_tol": 0.02, "horizon_orbits": None}
    assert sine["settings"]["lift_curve"] == "sine" and wide["settings"]["band_tol"] == 0.5
    t = lambda r: [s["damping_time_orbits"] for s in r["scenarios"]]  # noqa: E731
    assert t(sine) != t(evaluate(flaps, TWO))  # the flaps' physics changed
    assert all(w < b for w, b in zip(t(wide), t(base)))  # a wider band is entered sooner
    reward = evaluate("tuned-pd", TWO, tumble_penalty=5.0, shaping_weight=0.0)
    assert reward["settings"]["shaping_weight"] == 0.0
    assert [s["return"] for s in reward["scenarios"]] != [s["return"] for s in base["scenarios"]]


def test_the_band_sets_the_metric_under_either_reward_form():
    """The band is the damping metric's as well as the min_time reward's: under the legacy
    reward, which does not read it (the env refuses it there), it still sets the metric."""
    t = lambda r: [s["damping_time_orbits"] for s in r["scenarios"]]  # noqa: E731
    legacy = evaluate("tuned-pd", TWO, reward="legacy")
    wide = evaluate("tuned-pd", TWO, reward="legacy", band_tol=0.5, band_rate_tol=0.5)
    assert wide["settings"]["band_tol"] == 0.5
    assert all(w < b for w, b in zip(t(wide), t(legacy)))
    assert t(legacy) == t(evaluate("tuned-pd", TWO))  # the reward form is not the physics
    with pytest.raises(ValueError, match=r"reward='legacy' does not use \['band_tol'\]"):
        gym.make("Libration-v0", reward="legacy", band_tol=0.5)


@pytest.mark.parametrize("kw", [{"step_deg": 1.0}, {"lift_curve": "sine"}, {"band_tol": 0.05},
                                {"horizon_orbits": 12}])
def test_other_settings_get_no_score_against_the_shipped_bounds(std2, kw, capsys):
    """0.3.0 scored step_deg=1 (and another lift curve, band or horizon) against the bounds of
    the 3 deg hold, the linear lift curve, the 0.02 band and each scenario's horizon."""
    base = evaluate("tuned-pd", std2)
    assert base["summary"]["optimality_score"] is not None
    assert base["summary"]["optimality_score_reason"] is None
    r = evaluate("tuned-pd", std2, **kw)
    s = r["summary"]
    assert s["optimality_score"] is None and s["n_bounds"] == 0
    key = next(iter(kw))
    assert "no optimality score: the bounds were computed for other settings" in \
        s["optimality_score_reason"] and f"{key}=" in s["optimality_score_reason"]
    assert all(row["bound_orbits"] is None for row in r["scenarios"])
    # bounds computed for these settings are used when given with them
    given = evaluate("tuned-pd", std2, bounds={sc.name: 1.0 for sc in std2},
                     bounds_settings={**DEFAULT_SETTINGS, **kw}, **kw)
    assert given["summary"]["optimality_score"] is not None


def test_the_horizon_of_every_scenario_is_the_default_horizon(std2):
    r = evaluate("tuned-pd", std2, horizon_orbits=std2[0].orbits)
    assert r["summary"]["optimality_score"] is not None


def test_shipped_bounds_files_record_their_settings():
    for suite in ("standard", "validation"):
        f = pathlib.Path(__file__).parents[1] / "gym_libration" / "data" / f"bounds_{suite}.json"
        data = json.loads(f.read_text())
        assert data["_settings"] == DEFAULT_SETTINGS == read_bound_settings(f)
        assert len(shipped_records(suite)) == len(data) - 1  # the settings are no scenario
    assert bound_settings({"a": 1.0}) == DEFAULT_SETTINGS  # 0.3.0's files: the defaults
    with pytest.raises(ValueError, match=r"_settings\.step_deg"):
        bound_settings({"_settings": {**DEFAULT_SETTINGS, "step_deg": "3"}})
    with pytest.raises(ValueError, match="missing required key 'lift_curve'; the required keys"):
        bound_settings({"_settings": {"step_deg": 3.0}})


def test_cli_reads_the_settings_of_a_bounds_file(tmp_path, capsys, std2):
    sc = tmp_path / "s.json"
    dump_scenarios(std2, sc)
    b = tmp_path / "b.json"
    recs = {k: v for k, v in shipped_records("standard").items() if k in {s.name for s in std2}}
    b.write_text(bounds_json(recs, {"step_deg": 1.0}))
    assert main(["evaluate", "--policy", "tuned-pd", "--scenarios", str(sc), "--bounds", str(b),
                 "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "no optimality score: the bounds were computed for other settings" in out
    assert "step_deg=3.0 (bounds: 1.0)" in out
    assert settings_mismatch(DEFAULT_SETTINGS, DEFAULT_SETTINGS) is None


def test_scenarios_as_a_path_or_dicts_or_nonsense(tmp_path):
    """0.3.0: a pathlib.Path gave "'PosixPath' object is not iterable"; a dict an
    AttributeError."""
    f = tmp_path / "s.json"
    dump_scenarios(TWO, f)
    a = evaluate("none", f)
    b = evaluate("none", [s.to_dict() for s in TWO])
    assert a["scenarios"] == b["scenarios"] == evaluate("none", TWO)["scenarios"]
    with pytest.raises(ValueError, match=r"scenarios must be a shipped suite's name .* got dict"):
        evaluate("none", {"name": "x"})
    with pytest.raises(ValueError, match=r"scenarios: entry 1 must be a Scenario"):
        evaluate("none", [TWO[0], 3])
    with pytest.raises(ValueError, match="got int"):
        evaluate("none", 3)


def test_a_callable_returning_sb3s_tuple_is_named():
    """0.3.0: numpy's inhomogeneous-shape error."""
    with pytest.raises(ValueError, match=r"returned \(action, state\) as SB3's predict does"):
        evaluate(lambda obs: (np.zeros((len(obs), 2)), None), TWO)


def test_binary_or_directory_or_empty_files_name_the_file(tmp_path, capsys):
    """0.3.0: a UnicodeDecodeError without the file name; a directory "not found"."""
    binf = tmp_path / "b.json"
    binf.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff")
    cases = [(["--scenarios", str(binf)], f"scenario file {str(binf)!r} is not a UTF-8 text"),
             (["--scenarios", str(tmp_path)], "is a directory, not a file"),
             (["--scenarios", ""], "scenario file path '' is empty"),
             (["--bounds", str(binf)], f"bounds file {str(binf)!r} is not a UTF-8 text"),
             (["--bounds", str(tmp_path)], f"bounds file {str(tmp_path)!r} is a directory"),
             (["--bounds", ""], "bounds file path '' is empty"),
             (["--plot", ""], "--plot '' is empty; give a file name")]
    for args, fragment in cases:
        assert main(["evaluate", "--policy", "none", "--no-progress", *args]) == 2, args
        err = capsys.readouterr().err
        assert fragment in err and err.startswith("libration evaluate: error:"), (args, err)


def test_empty_output_paths_are_refused(tmp_path, capsys, monkeypatch):
    """0.3.0: demo --out "" wrote into the current directory; --plot "" and --csv "" wrote
    nothing and exited 0."""
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "--csv", ""]) == 2
    assert "--csv '' is empty" in capsys.readouterr().err
    assert main(["demo", "--out", ""]) == 2
    assert "--out '' is empty" in capsys.readouterr().err
    assert main(["bounds", "--out", ""]) == 2
    assert "--out '' is empty" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_an_empty_config_file_is_refused(tmp_path, capsys):
    """0.3.0 took an empty config= file for no config and evaluated (a residual model lost
    its base law that way)."""
    pytest.importorskip("stable_baselines3")
    from gym_libration.benchmark.policies import make_policy

    root = pathlib.Path(__file__).parents[1]
    empty = tmp_path / "config.yml"
    empty.write_text("")
    with pytest.raises(ValueError, match=r"config.yml '.*' is empty: a run's config records"):
        make_policy(f"sb3:{root / 'agents/trained/ppo'},config={empty}")
    assert main(["evaluate", "--policy", f"sb3:{root / 'agents/trained/ppo'},config={empty}",
                 "--no-progress"]) == 2
    assert "is empty" in capsys.readouterr().err
