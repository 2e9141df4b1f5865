"""The learnable env: reference motion, bounded min-time reward, its alignment with the metric."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from scipy.stats import spearmanr

import gym_libration  # noqa: F401 (registers the ids)
from gym_libration import LibrationParams, NoControl, simulate
from gym_libration import observation as ob
from gym_libration.analysis.periodic import continue_in_e
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.envs.reward import (
    REWARD_COMPONENTS,
    REWARD_KEYWORDS,
    REWARDS,
    RW_ACTION,
    RW_FORM,
    reward_weights,
)
from gym_libration.envs.vector import LibrationVectorEnv
from gym_libration.reference import reference_motion
from gym_libration.suites.scenarios import load_scenarios

PENALTY = 20.0


# -- reference motion ---------------------------------------------------------------------------

@pytest.mark.parametrize("K,e,B_fp,theta0", [(1.0, 0.1, 0.0, 0.0), (0.9, 0.05, 0.1, 0.0),
                                             (0.6, 0.08, 0.4, 1.3)])
def test_reference_is_periodic_on_the_control_grid(K, e, B_fp, theta0):
    p = LibrationParams(K=K, e=e, B_fp=B_fp)
    ref = reference_motion(p, 3.0, theta0)
    assert ref.kind == "periodic" and ref.states.shape == (120, 4)
    tr = simulate(p, ref.states[0], 1.0, controller=NoControl(), theta0=theta0, step_deg=3.0)
    assert np.max(np.abs(tr.states[-1] - tr.states[0])) < 1e-9
    np.testing.assert_allclose(tr.states[:120], ref.states, atol=1e-9)


@pytest.mark.parametrize("e", [0.1, 0.2, 0.3])
def test_reference_equals_the_periodic_libration_of_the_paper(e):
    """``libration periodic`` (0.5° steps, continuation in e) and the 3° control-grid orbit."""
    p = LibrationParams(K=1.0, e=e, B_fp=0.0)
    sol = continue_in_e(p, [e])[0]
    ref = reference_motion(p, 3.0)
    assert np.max(np.abs(ref.states[:, 0])) == pytest.approx(sol.max_abs_psi, abs=2e-4)
    assert ref.states[0, 1] == pytest.approx(sol.dpsi0, abs=2e-4)


def test_zero_deflection_started_on_the_reference_stays_on_it_for_ten_orbits():
    env = gym.make("Libration-v0", episode_orbits=10)
    env.reset(seed=0)
    ref = env.unwrapped.reference
    obs, _ = env.reset(options={"state": [ref[0, 0], ref[0, 1], 0.0, 0.0]})
    worst = 0.0
    for _ in range(1200):
        obs, r, term, trunc, info = env.step(np.zeros(2, np.float32))
        worst = max(worst, abs(obs[ob.REF_PSI]), abs(obs[ob.REF_DPSI]))
        assert info["rewards"]["time"] == 0.0 and not term
    assert worst < 1e-6


def test_reference_is_the_equilibrium_in_a_circular_orbit_and_a_flagged_fallback_past_the_fold():
    p = LibrationParams(K=0.9, e=0.0, B_fp=0.3)
    ref = reference_motion(p)
    assert ref.kind == "equilibrium_circular"
    env = gym.make("LibrationCircular-v0", B_fp=0.3, K=0.9)
    obs, info = env.reset(seed=0)
    assert info["reference"] == "equilibrium_circular"
    assert obs[ob.REF_PSI] == pytest.approx(obs[ob.DEV_PSI], abs=1e-7)
    # std-40: K = 0.52, e = 0.094 lies past the fold of the forced libration's branch
    std40 = [s for s in load_scenarios("standard") if s.name.startswith("std-40")][0]
    fb = reference_motion(std40.params())
    assert fb.kind == "equilibrium" and not fb.exists
    env = gym.make("Libration-v0")
    _, info = env.reset(seed=0, options={"params": std40.params()})
    assert info["reference"] == "equilibrium"
    assert env.step(np.zeros(2, np.float32))[4]["reference"] == "equilibrium"


# -- bounded reward ------------------------------------------------------------------------------

def test_reward_is_bounded_over_2000_random_episodes_in_the_vector_env():
    env = LibrationVectorEnv(2000, randomize=True, disturbance=2.0)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    done = np.zeros(2000, dtype=bool)
    worst, tumbles = 0.0, 0
    for _ in range(600):
        _, r, term, trunc, info = env.step(rng.uniform(-1, 1, (2000, 2)))
        live = ~done
        assert np.all(np.isfinite(r))
        worst = min(worst, float(r[live].min()))
        tumbles += int(term[live].sum())
        for comp in info["rewards"].values():
            assert np.all(np.isfinite(comp))
        done |= term | trunc
    assert tumbles > 100  # the test reaches the tumbling interval, where the old reward blew up
    assert worst >= -(PENALTY + 1.0)


def test_reward_is_bounded_over_2000_random_episodes_in_the_single_env():
    env = gym.make("Libration-v0", randomize=True, disturbance=2.0)
    env.action_space.seed(0)
    worst, tumbles = 0.0, 0
    obs, _ = env.reset(seed=0)
    for _ in range(2000):
        env.reset()
        while True:
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            assert math.isfinite(r) and env.observation_space.contains(obs)
            worst = min(worst, r)
            if term or trunc:
                tumbles += term
                break
    assert tumbles > 100
    assert worst >= -(PENALTY + 1.0)


def test_legacy_reward_is_kept_and_bounded_on_a_blow_up():
    env = gym.make("Libration-v0", reward="legacy")
    env.reset(seed=0, options={"state": [1.5, 19.0, 1.5, 19.0]})
    _, r, term, _, info = env.step(np.ones(2, np.float32))
    assert set(info["rewards"]) == {"state", "action", "tumble"}
    assert term and math.isfinite(r) and r >= -(PENALTY + 1.0)
    with pytest.raises(ValueError, match="reward must be one of"):
        gym.make("Libration-v0", reward="dense")


@pytest.mark.parametrize("form", REWARDS)
def test_single_and_vector_env_read_the_same_reward_components_on_one_trajectory(form):
    """Both envs read ``info["rewards"]`` and the reward from :mod:`gym_libration.envs.reward`'s
    slots: equal bit for bit on the same trajectory (member ``i`` seeded ``s + i``), through a
    tumble, and the reward is the sum of the form's components in their order."""
    n, steps = 3, 150
    single = [gym.make("Libration-v0", reward=form, disturbance=2.5) for _ in range(n)]
    vec = LibrationVectorEnv(n, reward=form, disturbance=2.5)
    vec.reset(seed=5)
    for i, env in enumerate(single):
        env.reset(seed=5 + i)
    rng = np.random.default_rng(2)
    names = [name for name, _ in REWARD_COMPONENTS[form]]
    done = np.zeros(n, dtype=bool)
    tumbles = 0
    for _ in range(steps):
        a = rng.uniform(-1.0, 1.0, (n, 2)).astype(np.float32)
        _, rv, term_v, trunc_v, info_v = vec.step(a)
        for i, env in enumerate(single):
            if done[i]:  # NextStep autoreset: member i restarts, from the same generator
                assert not info_v["_rewards"][i]
                env.reset()
                continue
            _, r, term, _, info = env.step(a[i])
            assert list(info["rewards"]) == names
            assert info["rewards"] == {k: float(info_v["rewards"][k][i]) for k in names}
            assert r == float(rv[i])
            total = 0.0
            for k in names:
                total += info["rewards"][k]
            assert r == total
            tumbles += term
        done = term_v | trunc_v
    assert tumbles > 0  # the tumble term was exercised


def test_reward_keywords_are_checked_with_their_field_and_range():
    with pytest.raises(ValueError, match=r"shaping_gamma=1.5 is outside the allowed range \[0, 1\]"):
        gym.make("Libration-v0", shaping_gamma=1.5)
    with pytest.raises(ValueError, match=r"band_tol=0.0 is outside the allowed range \(0, 1\]"):
        LibrationVectorEnv(1, band_tol=0.0)
    rw = reward_weights("legacy", **{k: None if k == "action_cost" else 0.5
                                     for k in REWARD_KEYWORDS})
    assert rw[RW_ACTION] == 0.01 and rw[RW_FORM] == REWARDS.index("legacy")
    with pytest.raises(TypeError, match="missing \\['w_rate'\\]"):
        reward_weights("min_time", **{k: 0.5 for k in REWARD_KEYWORDS if k != "w_rate"})


def test_time_term_counts_the_intervals_outside_the_band():
    """Undiscounted, the time term is minus the time spent unsettled [orbits]; with
    ``shaping_gamma = 1`` the shaping sums to ``Φ(s_T) − Φ(s_0)``. "Unsettled" is read off the
    observation (circular orbit: outside the 0.02 band about the reference), not off the
    reward itself, as 0.3.0's test did."""
    env = gym.make("LibrationCircular-v0", episode_orbits=10)
    env.reset(seed=3)
    law = gym_libration.PDController(kp1=3.0, kd1=3.0, kp2=3.0, kd2=3.0)
    obs, _ = env.reset(seed=3)
    time_sum, shaping_sum, first_in, outside = 0.0, 0.0, None, 0
    d0 = math.dist(obs[[ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI]], [0, 0, 0, 0])
    for k in range(1200):
        obs, r, term, trunc, info = env.step(law.predict(obs)[0])
        time_sum += info["rewards"]["time"]
        shaping_sum += info["rewards"]["shaping"]
        inside = all(abs(obs[i]) <= 0.02 for i in (ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI))
        assert (info["rewards"]["time"] == 0.0) == inside, k
        outside += not inside
        if inside and first_in is None:
            first_in = k
    assert first_in is not None and 0 < outside < 1200 and time_sum == pytest.approx(-outside / 120)
    d_end = math.dist(obs[[ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI]], [0, 0, 0, 0])
    assert shaping_sum == pytest.approx(-0.2 * d_end + 0.2 * min(d0, 2.5), abs=1e-5)


@pytest.mark.parametrize("knee", [0.05, 0.3])
def test_shaping_knee_rounds_the_potential_and_still_telescopes(knee):
    """``shaping_knee`` δ: Φ = −w(√(d² + δ²) − δ) of the capped distance d to the reference. On
    one PD trajectory (the shaping does not move the satellite, so the cone's and the knee's
    envs see the same states) the knee's shaping sums to its own Φ(s_T) − Φ(s_0), computed here
    from the observations; no step's shaping is larger than the cone's (√(d² + δ²) − δ is
    1-Lipschitz in d), and inside the band, where the cone still pulls with its full weight,
    the knee's pull has faded to a fraction about d/δ of it."""
    law = gym_libration.PDController(kp1=3.0, kd1=3.0, kp2=3.0, kd2=3.0)
    runs = {}
    for k in (0.0, knee):
        env = gym.make("LibrationCircular-v0", episode_orbits=3, shaping_weight=1.0,
                       shaping_knee=k)
        obs, _ = env.reset(seed=5)
        dists, shaping = [math.dist(obs[[ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI]], [0] * 4)], []
        for _ in range(360):
            obs, _, _, _, info = env.step(law.predict(obs)[0])
            shaping.append(info["rewards"]["shaping"])
            dists.append(math.dist(obs[[ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI]], [0] * 4))
        runs[k] = (np.array(dists), np.array(shaping))
    d, cone = runs[0.0]
    d_knee, rounded = runs[knee]
    np.testing.assert_array_equal(d, d_knee)

    def phi(x):
        x = min(x, 2.5)
        return -(math.sqrt(x * x + knee * knee) - knee)

    assert rounded.sum() == pytest.approx(phi(d[-1]) - phi(d[0]), abs=1e-5)
    assert np.all(np.abs(rounded) <= np.abs(cone) + 1e-6)
    inside = d[1:] < 0.02
    assert inside.sum() > 100 and np.abs(cone[inside]).sum() > 0
    assert np.abs(rounded[inside]).sum() <= 0.02 / knee * np.abs(cone[inside]).sum()


# -- alignment with the damping metric ------------------------------------------------------------

CLASSICAL = ("none", "paper-proportional", "tuned-proportional", "tuned-pd", "tuned-tracking-pd")


def test_return_ranks_the_classical_policies_as_the_damping_time_does():
    """On the validation suite the mean return orders the policies as the optimality score
    (the headline metric) does, and as the mean damping time capped at the horizon does up to
    a near tie; per-scenario returns and times correlate (Spearman).

    The near tie: the capped mean counts a tumble as the 10-orbit horizon, the return as the
    penalty 20 plus the time before it. The gains tuned on the score (0.4.0) put the tuned PD
    and the tuned tracking PD within 0.05 orbits of capped mean there (17 and 19 tumbles of
    200); the score and the return both rank the tracking PD first."""
    returns, times, mean_ret, mean_time, scores = [], [], [], [], []
    for spec in CLASSICAL:
        res = evaluate(spec, "validation")
        r = np.array([s["return"] for s in res["scenarios"]])
        t = np.array([s["damping_time_orbits"] if s["damping_time_orbits"] is not None
                      else sc.orbits for s, sc in zip(res["scenarios"],
                                                     load_scenarios("validation"))])
        returns.append(r)
        times.append(t)
        mean_ret.append(r.mean())
        mean_time.append(t.mean())
        scores.append(res["summary"]["optimality_score"])
    by_return = list(np.argsort(-np.array(mean_ret)))
    assert by_return == list(np.argsort(-np.array(scores)))
    by_time = list(np.argsort(np.array(mean_time)))
    for i, j in zip(by_return, by_time):  # the same order, or a swap of a near tie
        assert i == j or abs(mean_time[i] - mean_time[j]) < 0.1
    rho = spearmanr(np.concatenate(returns), np.concatenate(times)).statistic
    assert rho <= -0.8


# -- learnability ----------------------------------------------------------------------------------

@pytest.mark.slow
def test_pure_ppo_learns_to_damp_a_circular_orbit(tmp_path):
    """Pure PPO (no classical law in its action, no cloning) on ``LibrationCircular-v0`` with
    the default reward settles more scenarios of a small circular set than zero control, and
    ends no worse than its first evaluation."""
    import yaml

    import agents.cloning.train as tr
    from gym_libration.suites.scenarios import Scenario

    hp = yaml.safe_load((Path(tr.__file__).parents[1] / "hyperparams" / "ppo.yml").read_text())
    entry = {**hp["LibrationCircular-v0"], **hp["agents.train"]["LibrationCircular-v0"],
             "eval_freq": 10**9}
    f = tmp_path / "ppo.yml"
    f.write_text(yaml.safe_dump({"LibrationCircular-v0": entry}))
    out = tmp_path / "run"
    assert tr.main(["--algo", "ppo", "--env", "LibrationCircular-v0", "--timesteps", "1500000",
                    "--seed", "0", "--out", str(out), "--hyperparams", str(f),
                    "--no-progress"]) == 0
    rng = np.random.default_rng(7)
    circ = [Scenario(name=f"c{i}", K=float(rng.uniform(0.5, 1)), e=0.0,
                     B_fp=float(rng.uniform(0.05, 0.5)), dpsi0=float(rng.uniform(-1.2, 1.2)),
                     dphi0=float(rng.uniform(-1.2, 1.2)), orbits=10) for i in range(8)]
    from gym_libration.benchmark.sb3_models import load_sb3_policy

    settled = evaluate(load_sb3_policy(out / "final"), circ)["summary"]["settled_fraction"]
    zero = evaluate("none", circ)["summary"]["settled_fraction"]
    assert settled > zero
    rows = (out / "evaluations.csv").read_text().splitlines()[1:]
    first, last = rows[0].split(","), rows[-1].split(",")
    assert float(last[4]) >= float(first[4])  # settled fraction on validation: not worse
