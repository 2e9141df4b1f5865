"""Scenario files: the shipped suites, defaults, validation errors, reproducible generation."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from gym_libration import defaults as D
from gym_libration.dynamics import equilibrium_pitch
from gym_libration.suites.scenarios import Scenario, dump_scenarios, load_scenarios, parse_scenarios

ROOT = Path(__file__).resolve().parents[1]


def test_shipped_suites_follow_the_issue_distribution():
    std = load_scenarios("standard")
    val = load_scenarios("validation")
    # the selection suite is large enough that choosing on it is not noise (issue 18: >= 200)
    assert 45 <= len(std) <= 60 and len(val) >= 200
    for s in std + val:
        assert 0.5 <= s.K <= 1.0 and 0.0 <= s.e <= 0.1 and 0.05 <= s.B_fp <= 0.5
        assert abs(s.dpsi0) <= 2.0 and abs(s.dphi0) <= 2.0
        assert s.orbits == D.EVAL_ORBITS
    assert sum(s.e == 0 for s in std) >= 5 and sum(s.e > 0 for s in std) >= 25
    assert any(abs(s.dpsi0) >= 1.5 and abs(s.dphi0) >= 1.5 for s in std)  # hard cases
    # disjoint: no shared name and no shared parameter/initial-state tuple
    key = lambda s: (s.K, s.e, s.B_fp, s.theta0, s.psi0, s.dpsi0, s.phi0, s.dphi0)
    assert not {s.name for s in std} & {s.name for s in val}
    assert not {key(s) for s in std} & {key(s) for s in val}


def test_suites_are_regenerated_identically_by_the_script():
    spec = importlib.util.spec_from_file_location("make_suites", ROOT / "scripts" / "make_suites.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for suite in ("standard", "validation"):
        assert mod.make_suite(suite) == load_scenarios(suite)


def test_omitted_keys_take_the_env_defaults_and_equilibrium_resolves():
    (s,) = parse_scenarios([{"name": "only-name"}])
    assert (s.K, s.e, s.B_fp, s.n, s.tau_max) == (D.K, D.E, D.B_FP, D.N_EXP, D.TAU_MAX)
    assert s.perigee_alt_km == D.PERIGEE_ALT_KM and s.orbits == 10
    p = s.params()
    assert p.tau1_max == p.tau2_max == D.TAU_MAX
    x0 = s.initial_state()
    assert x0[0] == pytest.approx(equilibrium_pitch(0.0, p.as_array()))
    assert list(x0[1:]) == [0.0, 0.0, 0.0]
    (t,) = parse_scenarios([{"name": "n", "theta0": 1.0, "psi0": 0.1, "dpsi0": 1, "orbits": 3.0}])
    assert list(t.initial_state()) == [0.1, 1.0, 0.0, 0.0] and t.orbits == 3


def test_dump_and_load_round_trip(tmp_path):
    sc = load_scenarios("validation")[:3]
    f = tmp_path / "s.json"
    dump_scenarios(sc, f)
    assert load_scenarios(f) == sc
    assert json.loads(f.read_text())[0]["name"] == sc[0].name


@pytest.mark.parametrize("data, match", [
    ({"name": "a"}, "JSON list"),
    ([], "empty"),
    ([3], r"entry 0: must be a JSON object"),
    ([{"K": 0.5}], r"entry 0: missing required key 'name'"),
    ([{"name": "a", "kay": 0.5}], r"entry 0 \('a'\): unknown key\(s\) \['kay'\]"),
    ([{"name": "a"}, {"name": "b", "K": 1.5}], r"entry 1 \('b'\): field 'K'=1.5 .*\(0, 1\]"),
    ([{"name": "a", "e": "0.1"}], r"field 'e' must be a real number in \[0, 1\)"),
    ([{"name": "a", "B_fp": True}], r"field 'B_fp' must be a real number"),
    ([{"name": "a", "psi0": "eq"}], r"field 'psi0' .* or 'equilibrium'"),
    ([{"name": "a", "phi0": 2.0}], r"field 'phi0'=2.0 .*\(-1.5708, 1.5708\)"),
    ([{"name": "a", "dpsi0": 11}], r"field 'dpsi0'=11 .*\[-10, 10\]"),
    ([{"name": "a", "orbits": 2.5}], r"field 'orbits' must be a whole number in \[2, 1000\]"),
    ([{"name": "a", "orbits": 1}], r"field 'orbits'=1 .*\[2, 1000\]"),
    ([{"name": ""}], r"field 'name' must be a non-empty string"),
    ([{"name": "a"}, {"name": "a"}], r"entry 1 \('a'\): duplicate name"),
    ([{"name": "a", "tau_max": math.nan}], r"field 'tau_max'"),
])
def test_malformed_entries_raise_naming_entry_field_and_range(data, match):
    with pytest.raises(ValueError, match=match):
        parse_scenarios(data, "f.json")


def test_bad_files(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[{'name': 1}]")
    with pytest.raises(ValueError, match="invalid JSON"):
        load_scenarios(bad)
    with pytest.raises(FileNotFoundError, match="not found"):
        load_scenarios(tmp_path / "missing.json")


def test_scenario_validates_on_construction():
    with pytest.raises(ValueError, match="'e'"):
        Scenario(name="x", e=1.0)
    s = Scenario(name="x", dpsi0=np.float64(1.0))
    assert isinstance(s.dpsi0, float)
