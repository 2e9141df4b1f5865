"""Concepts with one home: the number rule, steps per orbit, JSON's missing numbers and the
table of tuned laws are each defined once and read by every part that needs them."""

import math

import gymnasium as gym
import numpy as np
import pytest

import gym_libration
from gym_libration import PD, LibrationParams
from gym_libration.benchmark.policies import make_policy, policy_prefixes
from gym_libration.benchmark.residual import BASES, ResidualPolicy
from gym_libration.benchmark.tuned import TUNED_LAWS, tuned_gains
from gym_libration.checks import check_number, finite_or_none, none_as_inf
from gym_libration.envs.config import EnvConfig
from gym_libration.envs.reward import RW_ANGLE
from gym_libration.reference import samples_per_orbit
from gym_libration.suites.scenarios import parse_scenarios

#: Every user of the number rule, as ``value -> result`` (K or a gain in (0, 1]).
USERS = {
    "params": lambda v: LibrationParams(K=v).K,
    "scenario": lambda v: parse_scenarios([{"name": "a", "K": v}])[0].K,
    "env": lambda v: EnvConfig.build(w_angle=v).reward_weights[RW_ANGLE],
    "law": lambda v: PD(kd1=v).kd1,
    "residual": lambda v: ResidualPolicy(None, None, scale=v).scale,
}


@pytest.mark.parametrize("user", sorted(USERS))
def test_one_number_rule_accepts_numpy_scalars(user):
    assert USERS[user](np.float32(0.5)) == 0.5
    assert USERS[user](1) == 1.0


@pytest.mark.parametrize("user", sorted(USERS))
@pytest.mark.parametrize("bad,fragment", [
    (True, "must be a real number in"), ("0.5", "must be a real number in"),
    (math.nan, "must be a finite number in"), (math.inf, "must be a finite number in"),
    (np.float64(-np.inf), "must be a finite number in"), (-0.5, "is outside the allowed range"),
])
def test_one_number_rule_refuses_the_same_values_with_field_and_range(user, bad, fragment):
    with pytest.raises(ValueError, match=fragment) as err:
        USERS[user](bad)
    msg = str(err.value)
    assert any(f in msg for f in ("K", "w_angle", "kd1", "residual_scale"))
    assert any(r in msg for r in ("(0, 1]", "[0, 1e+06]", "[0, inf)", "(0, inf)"))


def test_check_number_interval_ends():
    assert check_number("x", 0.0, 0.0, 1.0) == 0.0
    with pytest.raises(ValueError, match=r"x=0.0 is outside the allowed range \(0, 1\)"):
        check_number("x", 0.0, 0.0, 1.0, lo_open=True, hi_open=True)
    with pytest.raises(ValueError, match=r"x=1 is outside the allowed range \(-inf, 1\)"):
        check_number("x", 1, hi=1.0, hi_open=True)
    with pytest.raises(ValueError, match="must be a real number"):
        check_number("x", np.array([0.5]))


def test_json_missing_numbers_round_trip():
    assert finite_or_none(math.inf) is None and finite_or_none(math.nan) is None
    assert finite_or_none(np.float32(1.5)) == 1.5
    assert none_as_inf(None) == math.inf and none_as_inf(2) == 2.0


def test_steps_per_orbit_has_one_rule():
    assert samples_per_orbit(3.0) == 120 and samples_per_orbit(1) == 360
    with pytest.raises(ValueError, match="must divide 360"):
        samples_per_orbit(7.0)
    for bad in (0.0, -3.0, 400.0):
        with pytest.raises(ValueError, match=f"step_deg={bad!r} is outside the allowed range "
                                             r"\(0, 360\]"):
            samples_per_orbit(bad)
    with pytest.raises(ValueError, match="step_deg=0.001 is below the lower limit 0.01 deg"):
        samples_per_orbit(0.001)  # 360 000 intervals per orbit: the resource limit
    with pytest.raises(ValueError, match="must divide 360"):
        EnvConfig.build(step_deg=7.0)
    assert EnvConfig.build(step_deg=4.0).steps_per_orbit == samples_per_orbit(4.0) == 90
    d = gym_libration.defaults
    env = gym.make("Libration-v0").unwrapped  # truncated by the env after EPISODE_ORBITS orbits
    assert env.max_episode_steps == d.EPISODE_ORBITS * samples_per_orbit(d.STEP_DEG) == 600


def test_the_tuned_law_table_drives_the_registry_and_the_residual_bases():
    """Each tuned SPEC runs the gains written in the file (read here with json, not with the
    code under test), and the residual bases are the two laws named (0.4.0's first cut compared
    with the comprehensions that define them)."""
    import json
    from importlib import resources

    from gym_libration import Proportional, TrackingPD
    from gym_libration.benchmark.laws import (
        PDController,
        ProportionalController,
        TrackingPDController,
    )

    raw = json.loads(resources.files("gym_libration").joinpath("data", "tuned_gains.json")
                     .read_text())
    expected = {"tuned-proportional": (ProportionalController, Proportional(**raw["proportional"])),
                "tuned-pd": (PDController, PD(**raw["pd"])),
                "tuned-tracking-pd": (TrackingPDController, TrackingPD(**raw["tracking_pd"])),
                "paper-proportional": (ProportionalController, Proportional(1.0, 1.0))}
    assert set(TUNED_LAWS) == set(expected)
    for spec, (policy, law) in expected.items():
        assert spec in policy_prefixes()
        pol = make_policy(spec)
        assert type(pol) is policy and pol.law == law
    assert tuned_gains()["pd"] == raw["pd"]
    assert BASES == {"tuned-pd": PDController, "tuned-proportional": ProportionalController}
    with pytest.raises(ValueError, match="key 'pd' must hold"):
        TUNED_LAWS["tuned-pd"].gains({"pd": {"kp1": 1.0}})


def test_two_named_physical_default_sets():
    """LibrationParams() and the simulate/periodic/stability-map CLIs are the paper's vacuum
    case (params.VACUUM); Libration-v0 and the scenario files are the env set (defaults)."""
    import argparse

    from gym_libration import defaults as D
    from gym_libration.cli import periodic, simulate, stability_map
    from gym_libration.params import PAPER_N, PAPER_TAU_MAX, VACUUM
    from gym_libration.suites.scenarios import Scenario

    p = LibrationParams()
    assert (p.K, p.e, p.B_fp) == (VACUUM["K"], VACUUM["e"], VACUUM["B_fp"]) == (1.0, 0.0, 0.0)
    assert (p.n, p.tau1_max, p.tau2_max) == (PAPER_N, PAPER_TAU_MAX, PAPER_TAU_MAX)
    for mod, argv in ((simulate, ["simulate"]), (periodic, ["periodic", "--e", "0.1"]),
                      (stability_map, ["stability-map"])):
        ap = argparse.ArgumentParser()
        mod.add_parser(ap.add_subparsers())
        a = ap.parse_args(argv)
        assert [float(np.ravel(a.K)[0]), float(np.ravel(a.Bfp)[0])] == [1.0, 0.0], mod
    env = gym.make("Libration-v0").unwrapped
    q, s = env.config.params, Scenario(name="a").params()
    assert (q.K, q.e, q.B_fp, q.n, q.tau1_max) == (D.K, D.E, D.B_FP, D.N_EXP, D.TAU_MAX)
    assert (s.K, s.e, s.B_fp) == (D.K, D.E, D.B_FP) == (0.9, 0.05, 0.1)


def test_every_extra_installs_something():
    """0.3.0 kept an empty ``render = []`` extra after pygame-ce became a dependency."""
    from pathlib import Path

    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    extras = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())[
        "project"]["optional-dependencies"]
    assert "render" not in extras and all(extras.values())
