"""Any callable obs -> action through the one entry point, ``evaluate``: scored exactly as the
same policy given as a SPEC, batched or one observation at a time; bad callables are clear
errors."""

from __future__ import annotations

import numpy as np
import pytest

from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.policies import make_policy
from gym_libration.observation import OBS_DIM
from gym_libration.suites.bounds import beats_best_known, optimality_score, shipped_records
from gym_libration.suites.scenarios import load_scenarios


@pytest.fixture(scope="module")
def validation():
    return load_scenarios("validation")


def _rows(res):
    return [(r["name"], r["damping_time_orbits"], r["tumbled"], r["bound_orbits"])
            for r in res["scenarios"]]


def test_a_callable_scores_as_the_same_policy_given_by_spec(validation):
    law = make_policy("tuned-pd")
    seen = []

    def batched(obs):
        seen.append(obs.shape)
        return law.predict(obs)[0]

    ref = evaluate("tuned-pd", validation)
    res = evaluate(batched, validation)
    assert seen[0] == (len(validation), OBS_DIM)
    assert _rows(res) == _rows(ref)
    assert {k: v for k, v in res["summary"].items()} == ref["summary"]
    assert res["policy"].startswith("callable:") and "batched" in res["policy"]
    one = evaluate(lambda o: law.predict(o[None])[0][0], validation, batched=False)
    assert _rows(one) == _rows(ref)
    # the score is computed against the shipped bounds, as for every policy
    s, b = res["summary"], {k: r.bound_orbits for k, r in shipped_records("validation").items()}
    times = [r["damping_time_orbits"] for r in res["scenarios"]]
    tumbled = [r["tumbled"] for r in res["scenarios"]]
    bounds = [b[sc.name] for sc in validation]
    assert s["n_bounds"] == sum(x is not None for x in bounds) > 0
    assert s["optimality_score"] == pytest.approx(optimality_score(times, bounds, tumbled))
    assert s["beats_best_known"] == beats_best_known(times, bounds, tumbled)


def test_zero_callable_is_no_control(validation):
    res = evaluate(lambda obs: np.zeros((len(obs), 2)), validation[:4])
    assert _rows(res) == _rows(evaluate("none", validation[:4]))


@pytest.mark.parametrize("fn,batched,match", [
    (lambda obs: np.zeros(2), True, r"shape \(2,\), expected \(3, 2\)"),
    (lambda obs: np.zeros(3), False, r"shape \(3,\), expected \(2,\)"),
    (lambda obs: np.full((len(obs), 2), np.nan), True, "non-finite"),
])
def test_bad_actions_name_the_shape_expected(validation, fn, batched, match):
    with pytest.raises(ValueError, match=match):
        evaluate(fn, validation[:3], batched=batched)


def test_not_a_policy_is_a_type_error(validation):
    with pytest.raises(TypeError, match="callable obs -> action"):
        evaluate(42, validation[:1])
    with pytest.raises(ValueError, match="batched must be True or False"):
        evaluate(lambda o: o[:, :2], validation[:1], batched="yes")
