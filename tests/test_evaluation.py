"""Evaluation: policy SPECs, the registry hook, saved SB3 models, the JSON result, and the
reward's alignment with fast damping."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest

from gym_libration import PD, Proportional, simulate
from gym_libration.benchmark.evaluation import evaluate, rollout
from gym_libration.benchmark.policies import (
    PDController,
    ProportionalController,
    ZeroController,
    make_policy,
    policy_prefixes,
    register_policy,
    tuned_gains,
)
from gym_libration.cli import main
from gym_libration.metrics import damping_metrics
from gym_libration.observation import OBS_DIM
from gym_libration.suites.scenarios import Scenario, load_scenarios

TWO = [Scenario(name="easy", e=0.0, dpsi0=1.0, dphi0=-1.0, orbits=4),
       Scenario(name="tumbles", K=0.5, e=0.05, dpsi0=2.0, dphi0=2.0, orbits=4)]


def test_specs_build_the_named_controllers():
    assert isinstance(make_policy("none"), ZeroController)
    p = make_policy("proportional:mu1=1.5, mu2=0.5")
    assert isinstance(p, ProportionalController) and p.law == Proportional(1.5, 0.5)
    pd = make_policy("pd:kp1=1,kd1=2,kp2=3,kd2=4")
    assert isinstance(pd, PDController) and (pd.law.kp2, pd.law.kd2) == (3.0, 4.0)
    g = tuned_gains()
    assert make_policy("tuned-proportional").law == Proportional(**g["proportional"])
    assert make_policy("paper-proportional").law == Proportional(**g["paper"])
    assert make_policy("tuned-pd").law.kd1 == g["pd"]["kd1"]


@pytest.mark.parametrize("spec, exc, match", [
    ("", ValueError, "non-empty"), ("bangbang", ValueError, "unknown policy 'bangbang'"),
    ("proportional:mu3=1", ValueError, "mu1=..,mu2=.."), ("proportional:mu1=x", ValueError, "number"),
    ("pd:kp1=nan", ValueError, "finite"), ("none:1", ValueError, "no argument"),
    # 0.3.0 took the last of a repeated key, and filled kd1=1, kp2=0, kd2=1 in unseen
    ("pd:kp1=0.5,kp1=0.7,kd1=1,kp2=0,kd2=1", ValueError, r"pd: kp1 is given twice"),
    ("pd:kp1=0.5", ValueError, r"pd: missing gain\(s\) kd1, kp2, kd2 in pd:kp1=0.5"),
    ("tracking-pd:kp1=1,kd1=1", ValueError, r"missing gain\(s\) kp2, kd2"),
    ("proportional", ValueError, r"proportional: missing gain\(s\) mu1, mu2"),
    ("proportional:mu2=1,mu2=1,mu1=1", ValueError, "mu2 is given twice"),
    ("sb3:", ValueError, "path"), ("sb3:/no/such/model.zip", FileNotFoundError, "not found"),
])
def test_bad_specs_raise(spec, exc, match):
    with pytest.raises(exc, match=match):
        make_policy(spec)


def test_register_policy_adds_a_prefix():
    register_policy("test-const", lambda arg: ProportionalController(float(arg), float(arg)),
                    overwrite=True)
    assert "test-const" in policy_prefixes()
    assert make_policy("test-const:3").law == Proportional(3.0, 3.0)
    with pytest.raises(ValueError, match="already registered"):
        register_policy("test-const", lambda arg: None)
    with pytest.raises(ValueError, match="prefix"):
        register_policy("a:b", lambda arg: None)


def test_optimal_prefix_registers_on_first_use_not_at_import(monkeypatch):
    import subprocess
    import sys

    import gym_libration.benchmark.optimal as opt
    import gym_libration.benchmark.policies as ev

    code = ("import gym_libration.benchmark.optimal, gym_libration.benchmark.policies as ev\n"
            "print('optimal' in ev._FACTORIES, 'optimal' in ev.policy_prefixes())\n"
            "ev.make_policy('optimal:hold=none')\nprint('optimal' in ev._FACTORIES)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)  # a fresh interpreter: importing registers nothing
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["False", "True", "True"]
    monkeypatch.delitem(ev._FACTORIES, "optimal", raising=False)
    assert "optimal" in policy_prefixes()
    assert isinstance(make_policy("optimal:hold=none"), opt.OptimalPolicy)
    assert ev._FACTORIES["optimal"] is opt.policy_factory


def test_the_tuned_gains_file_has_one_reader(monkeypatch):
    """The SPEC registry and the residual training wrapper read the gains through
    tuned.tuned_gains; the optimizer's laws are its own, frozen with the solver (re-tuning the
    baselines changes neither its solves, nor its cache keys, nor the shipped bounds)."""
    import gym_libration.benchmark.tuned as ev
    from agents.cloning.residual import tuned_gains as residual_gains
    from gym_libration.benchmark import optimal

    fake = {"version": 1, "pd": {"kp1": 1.0, "kd1": 2.0, "kp2": 3.0, "kd2": 4.0},
            "proportional": {"mu1": 0.5, "mu2": 0.25}}
    monkeypatch.setattr(ev, "tuned_gains", lambda: fake)
    assert optimal.default_law() == optimal.SOLVER_PD != PD(kp1=1.0, kd1=2.0, kp2=3.0, kd2=4.0)
    assert make_policy("tuned-pd").law.kd1 == 2.0
    assert residual_gains("tuned-proportional") == {"mu1": 0.5, "mu2": 0.25}
    assert [law for _, law in optimal.solver.fallback_laws()] == \
        list(optimal.solver.SOLVER_FALLBACK)
    # the residual training wrapper itself, built as agents.cloning.train builds it, acts with them
    from agents.cloning.residual import ResidualActionVecEnv
    from gym_libration import PDController
    from gym_libration.benchmark.residual import base_controller
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    venv = LibrationSB3VecEnv(2, max_episode_steps=4)
    wrapped = ResidualActionVecEnv(venv, base_controller("tuned-pd", residual_gains("tuned-pd")),
                                   scale=0.25)
    obs = wrapped.reset()
    law = PDController(kp1=1.0, kd1=2.0, kp2=3.0, kd2=4.0).predict(obs)[0]
    for residual in (np.zeros((2, 2)), np.array([[1.0, -1.0], [0.5, 3.0]])):
        wrapped.step_async(residual)
        sent = np.array(venv._actions, dtype=np.float64)
        np.testing.assert_allclose(sent, np.clip(law + 0.25 * np.clip(residual, -1, 1), -1, 1),
                                   atol=1e-6)
        obs = wrapped.step_wait()[0]
        law = PDController(kp1=1.0, kd1=2.0, kp2=3.0, kd2=4.0).predict(obs)[0]


def test_result_json_and_metrics_match_simulate():
    res = evaluate("proportional:mu1=2,mu2=2", TWO)
    json.dumps(res)  # JSON-ready
    assert [r["name"] for r in res["scenarios"]] == ["easy", "tumbles"]
    assert set(res["scenarios"][0]) == {"name", "damping_time_orbits", "tumbled", "residual_psi",
                                        "residual_phi", "control_effort", "return",
                                        "bound_orbits"}
    assert set(res["summary"]) >= {"median_damping_time_orbits", "settled_fraction", "tumbles"}
    for sc, row in zip(TWO, res["scenarios"]):
        tr = simulate(sc.params(), sc.initial_state(), sc.orbits, controller=Proportional(2, 2))
        m = damping_metrics(tr.theta, tr.states, tr.torques, sc.params(), tr.tumbled)
        assert row["tumbled"] == tr.tumbled
        if m.settled:
            assert row["damping_time_orbits"] == pytest.approx(m.damping_time_orbits)
        else:
            assert row["damping_time_orbits"] is None
        assert row["control_effort"] == pytest.approx(m.control_effort, rel=1e-4)


def test_summary_counts_inf_in_the_median_and_horizon_override():
    res = evaluate("none", TWO)
    by_class = res["summary"].pop("by_class")
    assert sum(c["n_scenarios"] for c in by_class.values()) == 2
    assert sum(c["tumbles"] for c in by_class.values()) == 1
    assert all(c["optimality_score"] is None for c in by_class.values())  # no bounds
    assert res["summary"] == {"median_damping_time_orbits": None, "settled_fraction": 0.0,
                              "tumbles": 1, "n_scenarios": 2, "optimality_score": None,
                              "optimality_score_reason": "no optimality score: no scenario "
                                                         "has a known bound",
                              "mean_damping_time_capped_orbits": 4.0, "n_bounds": 0,
                              "beats_best_known": 0}
    ro = rollout("none", TWO, horizon_orbits=2)
    assert list(ro.steps) == [240, ro.steps[1]] and ro.steps[1] < 240 and ro.tumbled[1]


def test_returns_rank_tuned_above_paper_above_no_control_on_the_standard_suite():
    std = load_scenarios("standard")
    ret = {s: np.mean([r["return"] for r in evaluate(s, std)["scenarios"]])
           for s in ("none", "paper-proportional", "tuned-proportional")}
    assert ret["tuned-proportional"] > ret["paper-proportional"] > ret["none"]


def _save_model(tmp_path, env_id, normalize):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = DummyVecEnv([lambda: gym.make(env_id)])
    if normalize:
        venv = VecNormalize(venv)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, device="cpu", seed=0)
    model.learn(32)
    model.save(tmp_path / "model.zip")
    if normalize:
        venv.save(tmp_path / "vecnormalize.pkl")
    if env_id.startswith("Libration"):  # the run's config.yml, as agents.cloning.train writes it
        import yaml

        (tmp_path / "config.yml").write_text(yaml.safe_dump({
            "algo": "ppo", "normalize": {"norm_obs": True} if normalize else False,
            "observation": {"dim": OBS_DIM, "names": list(
                __import__("gym_libration").observation.NAMES)}}))
    return tmp_path / "model.zip"


def test_sb3_models_load_with_their_normalization(tmp_path):
    path = _save_model(tmp_path, "Libration-v0", normalize=True)
    pol = make_policy(f"sb3:{path}")
    assert pol.normalizer is not None
    res = evaluate(f"sb3:{path}", TWO[:1])
    assert res["scenarios"][0]["return"] < 0 and math.isfinite(res["scenarios"][0]["control_effort"])
    obs = np.zeros((2, OBS_DIM), np.float32)
    a, _ = pol.predict(obs)
    assert a.shape == (2, 2)


def test_sb3_residual_config_wraps_the_base_law(tmp_path):
    import yaml

    from gym_libration.benchmark.policies import ResidualPolicy

    path = _save_model(tmp_path, "Libration-v0", normalize=False)
    gains = tuned_gains()["pd"]
    (tmp_path / "config.yml").write_text(yaml.safe_dump({
        "observation": {"dim": OBS_DIM, "names": list(__import__("gym_libration").observation.NAMES)},
        "residual": "tuned-pd", "residual_gains": gains, "residual_scale": 0.25,
        "residual_gate": 0.0}))
    pol = make_policy(f"sb3:{path}")
    assert isinstance(pol, ResidualPolicy)
    obs = np.tile(np.array([0.3, 0.5, -0.2, 0.1, 1, 0, 1, 2, 2, 0.9, 0.05, 0.1]
                          + [0.0] * (OBS_DIM - 12), np.float32), (3, 1))
    base, _ = PDController(**gains).predict(obs)
    learned, _ = pol.learned.predict(obs)
    a, _ = pol.predict(obs)
    np.testing.assert_allclose(a, np.clip(base + 0.25 * np.clip(learned, -1, 1), -1, 1), atol=1e-6)
    (tmp_path / "config.yml").write_text(yaml.safe_dump({"observation": {"names": ["a", "b"]}}))
    with pytest.raises(ValueError, match="observation layout"):  # another layout: retrain
        make_policy(f"sb3:{path}")


def test_sb3_model_of_another_env_is_rejected(tmp_path):
    path = _save_model(tmp_path, "Pendulum-v1", normalize=False)
    with pytest.raises(ValueError, match=rf"shape \(3,\).*\({OBS_DIM},\)"):
        make_policy(f"sb3:{path},config=none")


def test_cli_json_table_and_errors(tmp_path, capsys):
    f = tmp_path / "s.json"
    f.write_text(json.dumps([s.to_dict() for s in TWO]))
    assert main(["evaluate", "--policy", "tuned-pd", "--scenarios", str(f), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["policy"] == "tuned-pd" and len(res["scenarios"]) == 2
    assert main(["evaluate", "--policy", "none", "--scenarios", str(f), "--no-progress",
                 "--plot", str(tmp_path / "r.png")]) == 0
    out = capsys.readouterr().out
    assert "easy" in out and "median damping time" in out and (tmp_path / "r.png").stat().st_size > 0
    f.write_text('[{"name": "x", "K": 0}]')
    assert main(["evaluate", "--policy", "none", "--scenarios", str(f)]) == 2
    assert "field 'K'=0" in capsys.readouterr().err
    assert main(["evaluate", "--policy", "nope", "--scenarios", "standard"]) == 2


def test_reachability_takes_the_best_known_time_per_scenario():
    from gym_libration.benchmark.comparison import reachability

    bounds = [0.1, None, 1.0, 2.0]
    times = {"a": [0.5, 0.8, None, 1.5], "b": [0.2, 0.9, 1.2, None]}
    r = reachability(bounds, times, target=0.9)
    assert r["oracle"] == [0.1, 0.8, 1.0, 1.5]
    assert r["oracle_median"] == pytest.approx(0.9)
    assert r["headroom"] == pytest.approx(1.0)
    assert r["n_above_target"] == 2 and r["n_scenarios"] == 4
    unsolved = reachability([None, None], {"a": [None, 1.0]}, target=1.0)
    assert unsolved["oracle"] == [None, 1.0] and unsolved["oracle_median"] is None
    assert unsolved["headroom"] is None
    with pytest.raises(ValueError, match=r"times\['a'\] has 1 entries, bounds has 2"):
        reachability([0.1, 0.2], {"a": [0.1]}, target=1.0)
    with pytest.raises(ValueError, match=r"target=0.0 is outside the allowed range \(0, inf\)"):
        reachability([0.1], {}, target=0.0)


def test_score_by_class_recombines_to_the_total():
    """The per-class scores are the total's terms: their n-weighted mean is the total."""
    res = evaluate("tuned-pd", "standard")["summary"]
    by = res["by_class"]
    assert set(by) == {"circular", "eccentric", "offset", "hard"}
    assert sum(c["n_scenarios"] for c in by.values()) == 50
    assert sum(c["tumbles"] for c in by.values()) == res["tumbles"]
    assert sum(c["settled"] for c in by.values()) == round(res["settled_fraction"] * 50)
    assert sum(c["n_bounds"] for c in by.values()) == res["n_bounds"]
    total = sum(c["optimality_score"] * c["n_bounds"] for c in by.values()) / res["n_bounds"]
    assert total == pytest.approx(res["optimality_score"], rel=1e-9)
