"""A policy runs at the settings it means, or is refused naming them: a saved agent is evaluated
in the phase form it was trained on, the ``optimal`` replay only at the settings its sequences
were solved at, a law inverts the run's lift curve; SPEC options once and numbers as JSON writes
them; the CLI names the flags the user typed and says the horizons it ran."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml
from gymnasium.error import DependencyNotInstalled

from gym_libration import observation as ob
from gym_libration.benchmark.evaluation import evaluate, policy_for_run, rollout, run_settings
from gym_libration.benchmark.laws import PDController
from gym_libration.benchmark.optimal.policy import OptimalPolicy
from gym_libration.benchmark.policies import make_policy
from gym_libration.benchmark.tuned import tuned_gains
from gym_libration.checks import InputError
from gym_libration.cli import main
from gym_libration.control import PD, Proportional
from gym_libration.propagate import simulate
from gym_libration.suites.scenarios import Scenario, dump_scenarios

#: The sweep's scenarios: circular and eccentric, both axes disturbed.
SCS = [Scenario(name="c1", K=0.9, e=0.0, B_fp=0.2, dpsi0=0.5, dphi0=0.3, orbits=2),
       Scenario(name="e1", K=0.8, e=0.1, B_fp=0.1, dpsi0=-0.8, dphi0=0.4, orbits=2)]


# --- 1. a saved agent is evaluated in its own phase form ------------------------------------

def _tiny_ppo(d, phase: str):
    """A small untrained PPO saved with a config that records ``phase``."""
    from stable_baselines3 import PPO

    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    model = PPO("MlpPolicy", LibrationSB3VecEnv(2, randomize="suite"), n_steps=16,
                batch_size=16, policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    d.mkdir(parents=True)
    model.save(d / "model.zip")
    (d / "config.yml").write_text(yaml.safe_dump({"algo": "ppo", "observation": ob.layout(phase)}))
    return model


@pytest.mark.parametrize("trained, given", [("angle", "eccentric"), ("eccentric", "angle")])
def test_a_phase_form_other_than_the_agent_s_own_is_refused_naming_both(tmp_path, trained,
                                                                       given):
    """0.4.0 handed an agent the eccentric env's e cos θ, e sin θ as if they were cos θ, sin θ
    (and converted an eccentric agent's observation twice): a wrong score, silently."""
    _tiny_ppo(tmp_path / "m", trained)
    with pytest.raises(InputError, match=rf"phase_observation='{given}' is not the phase form "
                                         rf"policy SB3Policy\(PPO, .*\) was trained on "
                                         rf"\('{trained}'"):
        rollout(f"sb3:{tmp_path / 'm'}", SCS, phase_observation=given)


def test_the_shipped_agent_refuses_the_eccentric_form():
    with pytest.raises(InputError, match=r"phase_observation='eccentric' is not the phase form "
                                         r"policy .* was trained on \('angle'"):
        evaluate("sb3:agents/trained/ppo", SCS, phase_observation="eccentric")


def test_an_eccentric_agent_sees_its_own_form_as_plain_sb3_on_the_eccentric_env(tmp_path):
    """Its own form, given or not, is what the model itself acts on in the env made with
    ``phase_observation="eccentric"`` (an independent path: the plain model as a callable)."""
    model = _tiny_ppo(tmp_path / "m", "eccentric")
    plain = rollout(lambda o: model.predict(o, deterministic=True)[0], SCS,
                    phase_observation="eccentric")
    for kw in ({}, {"phase_observation": "eccentric"}):
        ro = rollout(f"sb3:{tmp_path / 'm'}", SCS, **kw)
        np.testing.assert_allclose(ro.states, plain.states, atol=1e-9, equal_nan=True)
        np.testing.assert_allclose(ro.torques, plain.torques, atol=1e-9, equal_nan=True)
    assert ro.settings["phase_observation"] == "eccentric"


# --- 2. the optimal replay runs only at the settings it was solved at ------------------------

@pytest.mark.parametrize("kw, key, want", [
    ({"step_deg": 1.0}, "step_deg", "3.0"), ({"step_deg": 6.0}, "step_deg", "3.0"),
    ({"lift_curve": "sine"}, "lift_curve", "'linear'"), ({"band_tol": 0.05}, "band_tol", "0.02"),
    ({"band_rate_tol": 0.1}, "band_rate_tol", "0.02")])
def test_the_optimal_replay_refuses_other_settings_naming_the_value_required(
        tmp_path, kw, key, want):
    """0.4.0 replayed the 3° linear-lift sequence at step_deg=1 (or 6, or sine lift): null
    damping times, silently. Refused before any solve (the cache folder stays empty)."""
    f = tmp_path / "sc1.json"
    dump_scenarios(SCS[:1], f)
    pol = OptimalPolicy(directory=tmp_path / "cache")
    with pytest.raises(InputError, match=rf"policy OptimalPolicy\(hold='best'\) runs only at "
                                         rf"{key}={want} .*got {key}="):
        rollout(pol, str(f), **kw)
    with pytest.raises(InputError, match=rf"runs only at {key}={want}"):
        evaluate(f"optimal:scenarios={f}", str(f), **kw)
    assert not (tmp_path / "cache").exists() and not pol.results


def test_the_optimal_replay_takes_its_own_settings_given_explicitly():
    pol = OptimalPolicy()
    settings = run_settings(None, {"step_deg": 3, "lift_curve": "linear", "band_tol": 0.02})
    assert policy_for_run(pol, settings, {"step_deg": 3})[0] is pol


# --- 3. a law SPEC inverts the run's lift curve -----------------------------------------------

@pytest.mark.parametrize("spec, law", [
    ("pd:kp1=0.5,kd1=1.2,kp2=0.5,kd2=1.2", PD(0.5, 1.2, 0.5, 1.2)),
    ("proportional:mu1=1.5,mu2=2", Proportional(1.5, 2.0)),
    ("tuned-pd", PD(**tuned_gains()["pd"]))])
@pytest.mark.parametrize("lift", ["linear", "sine"])
def test_a_law_spec_under_a_lift_curve_is_the_law_simulated_with_it(spec, law, lift):
    """0.4.0's SPEC laws inverted the linear lift under lift_curve="sine" (first torque −1.618
    where the law commands −1.2): trajectories and torques equal ``simulate`` with the law."""
    ro = rollout(spec, SCS, lift_curve=lift)
    for i, sc in enumerate(SCS):
        _, xs, us = ro.member(i)
        tr = simulate(sc.params().replace(lift_curve=lift), sc.initial_state(), sc.orbits,
                      controller=law, theta0=sc.theta0)
        np.testing.assert_allclose(xs, tr.states[:len(xs)], atol=1e-6)
        np.testing.assert_allclose(us, tr.torques[:len(us)], atol=1e-6)


def test_a_law_built_for_another_lift_curve_is_refused():
    with pytest.raises(InputError, match=r"policy PDController\(.*\) was built for "
                                         r"lift_curve='linear' but the run's lift_curve is 'sine'"):
        rollout(PDController(1.0, 1.0, 1.0, 1.0, lift_curve="linear"), SCS, lift_curve="sine")
    sine = rollout(PDController(1.0, 1.0, 1.0, 1.0, lift_curve="sine"), SCS, lift_curve="sine")
    free = rollout(PDController(1.0, 1.0, 1.0, 1.0), SCS, lift_curve="sine")
    np.testing.assert_array_equal(sine.states, free.states)


# --- 4, 5. SPEC options once, numbers as JSON writes them ------------------------------------

@pytest.mark.parametrize("spec, first, second", [
    ("optimal:hold=pd,hold=none", "hold=pd", "hold=none"),
    ("optimal:hold=none,scenarios=standard,hold=pd", "hold=none", "hold=pd"),
    ("optimal:scenarios=standard,scenarios=validation", "scenarios=standard",
     "scenarios=validation")])
def test_an_optimal_spec_option_given_twice_is_refused(spec, first, second):
    """0.4.0 ran ``optimal:hold=pd,hold=none`` as hold='none'."""
    key = first.split("=")[0]
    with pytest.raises(InputError, match=rf"option {key}= is given twice \({first} and "
                                         rf"{second}\); give each option once"):
        make_policy(spec)


@pytest.mark.parametrize("text", ["1_0", "  1", " 1", "infinity", "inf", "-inf", "nan",
                                  "NaN", "+1", ".5", "5.", "01", "١", "１", "0x1", "1e", ""])
def test_a_gain_not_written_as_a_json_number_is_refused_naming_the_key(text):
    """0.4.0 read ``mu2=1_0`` as 10 (Python's float)."""
    with pytest.raises(InputError, match=r"proportional: mu2 must be a finite number written as "
                                         r"in JSON .*got " + re.escape(repr(text))):
        make_policy(f"proportional:mu1=1,mu2={text}")


@pytest.mark.parametrize("text, value", [("0", 0.0), ("2", 2.0), ("0.5", 0.5), ("1e-3", 1e-3),
                                         ("1E+2", 100.0), ("12.25e1", 122.5)])
def test_json_numbers_are_read_exactly(text, value):
    assert make_policy(f"pd:kp1={text},kd1=1,kp2=0,kd2=1").law.kp1 == value


def test_a_gain_too_large_for_a_float_is_refused_as_not_finite():
    with pytest.raises(InputError, match="pd: kd2=inf must be a finite number"):
        make_policy("pd:kp1=1,kd1=1,kp2=0,kd2=1e400")


# --- 6, 7, 8. the CLI names the flags typed, refuses ignored ones, says its horizons ---------

@pytest.mark.parametrize("argv, msg", [
    (["--de", "0"], r"--de=0.0 is outside the allowed range (0, 0.1]"),
    (["--de", "0.5"], r"--de=0.5 is outside the allowed range (0, 0.1]"),
    (["--e", "0.1", "1.5"], r"--e=1.5 is outside the allowed range [0, 1)"),
    (["--step-deg", "0"], r"--step-deg=0.0 is outside the allowed range [0.01, 90]")])
def test_periodic_errors_name_the_flag_typed(capsys, argv, msg):
    """0.4.0 said ``de_max=0.0 is outside ...`` for ``--de 0``."""
    args = ["periodic"] + (argv if "--e" in argv else ["--e", "0.1"] + argv)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert msg in err and "de_max" not in err and "e values" not in err, err


def test_stability_map_refuses_workers_with_the_serial_backend(capsys):
    """0.4.0 ran ``--K 0.8 0.9 --backend serial --workers 7`` one map after another, ignoring
    --workers, which the single map refused."""
    assert main(["stability-map", "--K", "0.8", "0.9", "--backend", "serial", "--workers", "7",
                 "--grid", "5", "--orbits", "1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--workers 7 applies to the process and ray backends" in err
    assert "--backend serial" in err and "drop --workers" in err, err


def test_demo_says_the_horizons_it_ran(tmp_path, capsys, monkeypatch):
    """0.4.0 printed the first scenario's "2-orbit horizon" for a file of 2 and 4 orbits."""
    import gym_libration.cli.demo as demo

    def no_video(*args, **kwargs):
        raise DependencyNotInstalled("no video in this test")

    monkeypatch.setattr(demo, "record_episode", no_video)
    mixed = [Scenario(name="m2", K=0.8, e=0.05, dpsi0=1.0, orbits=2),
             Scenario(name="m4", K=0.9, e=0.0, dphi0=0.5, orbits=4)]
    f = tmp_path / "mixed.json"
    dump_scenarios(mixed, f)
    assert main(["demo", "--out", str(tmp_path / "out"), "--scenarios", str(f),
                 "--no-agents"]) == 0
    assert f"{f} suite, 2 scenarios, 2-4-orbit horizons" in capsys.readouterr().out
    assert demo.horizons(mixed[:1] * 3) == "2-orbit horizon"
