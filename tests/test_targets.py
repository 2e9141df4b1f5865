"""The published targets of the learned agents (gym_libration.benchmark.comparison.target_check) on a
hand-made comparison, where every verdict is known."""

from __future__ import annotations

from gym_libration.benchmark.comparison import PUBLISHED_TARGETS, target_check


def _policy(times, score, tumbles):
    med = sorted(t if t is not None else float("inf") for t in times)[len(times) // 2]
    return {"aggregate": {"optimality_score": score, "tumbles": tumbles,
                          "median_damping_time_orbits": None if med == float("inf") else med},
            "evaluation": {"scenarios": [{"damping_time_orbits": t} for t in times]}}


def test_tiers_on_a_hand_made_comparison():
    result = {"policies": {
        "paper": _policy([3.0, 3.0, 3.0, None], 0.20, 1),
        "tuned-proportional": _policy([2.0, 2.0, 2.0, 2.0], 0.38, 0),
        "tracking": _policy([1.0, 1.0, 1.0, 1.0], 0.65, 0),
        "good": _policy([0.5, 0.5, 0.5, 0.5], 0.80, 0),     # beats everything
        "weak": _policy([2.5, 2.5, 2.5, 2.5], 0.30, 2),     # below tuned proportional
    }}
    out = target_check(result, ["good", "weak"], "paper", "tuned-proportional",
                       ["paper", "tuned-proportional", "tracking"])
    assert out["best_classical"] == "tracking"
    assert out["good"]["tier1_met"] and out["good"]["tier2_met"]
    assert out["good"]["share_no_slower_than_paper"] == 1.0
    weak = out["weak"]
    assert not weak["tier1_met"]
    assert weak["tier1"] == {"score_above_paper": True, "score_above_tuned_proportional": False,
                             "median_below_paper": True, "median_below_tuned_proportional": False,
                             "tumbles_at_most_paper": False}
    assert not weak["tier2"]["score_at_least_min"]
    # issue 18's targets: 0.78 (half way from 0.3.0's tracking PD to 1), 0.10 over the best law
    assert PUBLISHED_TARGETS["score_min"] == 0.78 and PUBLISHED_TARGETS["score_margin"] == 0.10


def test_margin_over_the_best_classical_law_is_required():
    result = {"policies": {
        "paper": _policy([3.0, 3.0], 0.20, 1),
        "tuned-proportional": _policy([2.0, 2.0], 0.38, 0),
        "tracking": _policy([0.6, 0.6], 0.78, 0),
        "agent": _policy([0.55, 0.55], 0.80, 0),  # above 0.78 but only +0.02 over tracking
    }}
    out = target_check(result, ["agent"], "paper", "tuned-proportional",
                       ["paper", "tuned-proportional", "tracking"])
    assert out["agent"]["tier1_met"]
    assert out["agent"]["tier2"]["score_at_least_min"]
    assert not out["agent"]["tier2"]["score_margin_over_best_classical"]
    assert not out["agent"]["tier2_met"]


def test_negative_pd_gains_are_refused_by_the_law_itself():
    """One rule for gains, as for the proportional law's μ: the CLI, the SPECs and the
    dataclasses all refuse negative gains."""
    import pytest

    from gym_libration import PD, Proportional, TrackingPD

    for law in (PD, TrackingPD):
        with pytest.raises(ValueError, match=r"kd2=-1.0 is outside the allowed range \[0, inf\)"):
            law(kd2=-1.0)
    with pytest.raises(ValueError, match="mu1"):
        Proportional(mu1=-1.0)


def test_the_circular_env_stays_circular_through_reset_options_and_suite_draws():
    import gymnasium as gym
    import pytest

    import gym_libration  # noqa: F401
    from gym_libration import LibrationParams

    env = gym.make("LibrationCircular-v0")
    with pytest.raises(ValueError, match="reset option params e must be 0"):
        env.reset(options={"params": {"e": 0.1}})
    with pytest.raises(ValueError, match="reset option params e must be 0"):
        env.reset(options={"params": LibrationParams(e=0.05)})
    env.reset(options={"params": {"K": 0.7}})
    assert env.unwrapped.params.e == 0.0
    with pytest.raises(ValueError, match="randomize='suite'"):
        gym.make("LibrationCircular-v0", randomize="suite")
