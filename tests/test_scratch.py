"""From-scratch RL on Libration-v0 (issue 25): the shipped from-scratch agents load and act in
plain SB3 as the evaluation does; the tables of docs/RESULTS.md and the README are the shipped
records; a short run from scratch learns; agents.zoo.ship and the curve script work on the
records and refuse what is not a zoo run."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import gym_libration  # noqa: F401 (registers Libration-v0)
from agents.zoo import ship as scratch
from gym_libration import observation as ob

ROOT = Path(__file__).resolve().parents[1]
#: The from-scratch records: PPO and SAC over 3 seeds (shipped), TQC and CrossQ one seed each
#: (the zoo's sb3-contrib off-policy learners, rows beside SAC).
RECORDS = {algo: ROOT / "docs" / "agents" / "scratch" / f"{algo}.json"
           for algo in ("ppo", "sac", "tqc", "crossq")}
SEEDED = ("ppo", "sac")
LEARNABILITY = ROOT / "docs" / "agents" / "scratch" / "learnability.json"
SAC_PROBES = ROOT / "docs" / "agents" / "scratch" / "sac_probes.json"
#: The SAC study's best trial trained to 8e5 steps, 3 seeds (a --probes record).
SAC_STUDY_BEST = ROOT / "docs" / "agents" / "scratch" / "sac_study_best.json"
#: The SAC entry of 0.5.2-0.5.4 (action cost 2), 3 seeds: the base of the 0.5.3 and 0.5.4 probes.
SAC_054 = ROOT / "docs" / "agents" / "scratch" / "sac_054.json"
#: The SAC entry of 0.5.5 (action cost 8), 3 seeds: the base of 0.5.5's and 0.5.6's probes.
SAC_055 = ROOT / "docs" / "agents" / "scratch" / "sac_055.json"
#: The SAC entry's action cost (0.5.6), read by the tests of the older probes.
SAC_ENTRY_KWARGS = {"randomize": "suite", "shaping_weight": 20.0, "action_cost": 32.0}
#: What the 0.5.8 PPO entry added to the env keywords of the entry before it: the observation
#: without the change over the last orbit (RESULTS 0.5.8).
ADDED_058 = {"cycle_observation": "off"}
#: The record of the PPO entry before 0.5.8 (the shipped records are RECORDS).
PPO_050 = ROOT / "docs" / "agents" / "scratch" / "ppo_050.json"
#: The record of the 0.5.8 PPO entry (shaping weight 5.0), the base of 0.5.9's.
PPO_058 = ROOT / "docs" / "agents" / "scratch" / "ppo_058.json"
#: What the 0.5.9 PPO entry changed in the env keywords of the 0.5.8 entry: SAC's shaping weight.
CHANGED_059 = {"shaping_weight": 20.0}


def before_058(kwargs: dict) -> dict:
    """The PPO entry's env keywords without what 0.5.8 added: the keywords of the entry the
    earlier PPO records were measured against."""
    assert all(kwargs[k] == v for k, v in ADDED_058.items()), kwargs
    return {k: v for k, v in kwargs.items() if k not in ADDED_058}


def _sac_054_seed0() -> dict:
    return next(r for r in json.loads(SAC_054.read_text())["runs"] if r["seed"] == 0)


def _block(text: str, name: str) -> str:
    return text.split(f"<!-- {name} -->")[1].split(f"<!-- /{name} -->")[0].strip()


def _records(algos=tuple(RECORDS)) -> list[dict]:
    return [json.loads(RECORDS[a].read_text()) for a in algos]


def test_results_and_readme_tables_are_the_shipped_records():
    results = (ROOT / "docs" / "RESULTS.md").read_text()
    recs = _records()
    assert _block(results, "scratch-table") == scratch.results_table(recs)
    assert _block(results, "scratch-seeds") == scratch.seeds_table(recs)
    assert _block(results, "learnability") == scratch.learnability_table(
        json.loads(LEARNABILITY.read_text()))
    for marker, record in (("sac-probes", SAC_PROBES), ("sac-study-best", SAC_STUDY_BEST)):
        assert _block(results, marker) == scratch.probes_table(json.loads(record.read_text()))
    standing = _block((ROOT / "README.md").read_text(), "agents-standing")
    for row in scratch.standing_rows(_records(SEEDED)):
        assert row in standing.splitlines(), row


def test_records_are_three_seeds_finite_and_bounded():
    for rec in _records():
        assert rec["from_scratch"] is True and rec["pure"] is True
        if rec["algo"] in SEEDED:
            assert sorted(r["seed"] for r in rec["runs"]) == [0, 1, 2]
        if rec["shipped_seed"] is not None:
            assert rec["shipped_seed"] == max(
                rec["runs"], key=lambda r: r["validation"]["optimality_score"])["seed"]
        for r in rec["runs"]:
            for suite in ("validation", "standard"):
                s = r[suite]["optimality_score"]
                assert 0.0 <= s <= 1.0 and 0 <= r[suite]["tumbles"] <= 200
            c = r["curve"]
            assert len(c["timesteps"]) == len(c["score"]) >= 2
            assert all(0.0 <= v <= 1.0 for v in c["score"])
            assert c["timesteps"] == sorted(c["timesteps"])
            assert max(c["score"]) == pytest.approx(
                c["score"][c["timesteps"].index(r["selected_at_timesteps"])])
        json.dumps(rec, allow_nan=False)  # every number finite


@pytest.mark.parametrize("algo", ["ppo", "sac", "tqc", "crossq"])
def test_shipped_scratch_agent_config_and_plain_sb3_act_as_the_evaluation(algo):
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import PPO, SAC

    from gym_libration.benchmark.policies import make_policy

    d = ROOT / "agents" / "trained" / f"scratch-{algo}"
    cfg = yaml.safe_load((d / "config.yml").read_text())
    assert cfg["from_scratch"] is True and cfg["pure"] is True and cfg["algo"] == algo
    assert cfg["residual"] is None and cfg["normalize"] is False
    rec = json.loads(RECORDS[algo].read_text())
    assert cfg["seed"] == rec["shipped_seed"]
    row = next(r for r in rec["runs"] if r["seed"] == cfg["seed"])
    assert cfg["timesteps"] == row["timesteps"] and cfg["train_wall_s"] == row["train_wall_s"]
    assert not (d / "vecnormalize.pkl").exists()  # folded: raw observations in plain SB3

    pol = make_policy(f"sb3:{d}")
    # the evaluation steps the default env; a user makes the env with the recorded keywords'
    # observation forms (the layout says the same), in lock-step here
    forms = {k: (cfg["env_kwargs"] or {}).get(k, v) for k, v in ob.DEFAULT_FORMS.items()}
    assert cfg["observation"] == ob.layout(forms["phase_observation"], forms["cycle_observation"])
    env = gym.make("Libration-v0", randomize="suite")
    user = gym.make("Libration-v0", randomize="suite", **forms)
    o, _ = env.reset(seed=1)
    u, _ = user.reset(seed=1)
    batch, seen = [], []
    for k in range(500):
        batch.append(o)
        seen.append(u)
        a = pol.predict(o[None])[0][0]
        o, _, term, trunc, _ = env.step(a)
        u, _, _, _, _ = user.step(a)
        if term or trunc:
            o, _ = env.reset(seed=100 + k)
            u, _ = user.reset(seed=100 + k)
    batch = np.array(batch, np.float32)
    plain = {"ppo": PPO, "sac": SAC, "tqc": TQC, "crossq": CrossQ}[algo].load(d / "model.zip",
                                                                            device="cpu")
    a_plain, _ = plain.predict(np.array(seen, np.float32), deterministic=True)
    a_eval, _ = pol.predict(batch, deterministic=True)
    np.testing.assert_allclose(np.clip(a_plain, -1, 1), a_eval, atol=1e-6)


def test_agents_scratch_refuses_what_is_not_a_zoo_run(tmp_path, capsys):
    assert scratch.main([str(tmp_path)]) == 2
    assert "best_model.zip not found" in capsys.readouterr().err


def test_sac_probes_record_names_each_change_and_the_entry_holds_the_kept_one():
    """The entry's env keywords are measured changes: the shaping weight 20 by 0.5.0's probes
    (with the action cost 2 it then kept), the action cost 8 by 0.5.4's (sac_gain.json), and
    the cost 32 over 3 seeds against the cost 8 entry (sac.json against sac_055.json, 0.5.6)."""
    changes = [r["change"] for r in _probe_record(SAC_PROBES.name)["runs"]]
    gain = [r["change"] for r in _probe_record("sac_gain.json")["runs"]]
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())
    kept = entry["Libration-v0"]["env_kwargs"]
    assert f"env action_cost 2.0, env shaping_weight {kept['shaping_weight']}" in changes
    assert "env action_cost 8.0" in gain
    rows = scratch.entries_table([json.loads(SAC_055.read_text()),
                                  json.loads(RECORDS["sac"].read_text())]).splitlines()
    assert rows[3].startswith(f"| env action_cost {kept['action_cost']} | 0, 1, 2 |")


def _probe_record(name):
    rec = json.loads((ROOT / "docs" / "agents" / "scratch" / name).read_text())
    json.dumps(rec, allow_nan=False)
    changes = [r["change"] for r in rec["runs"]]
    assert len(set(changes)) == len(changes) and "none" not in changes  # one probe a change
    for r in rec["runs"]:
        assert r["eval_suite"] == "validation" and 0.0 <= r["validation"]["optimality_score"] <= 1
        assert 0.0 <= r["circular_equilibrium_action_max"] <= 1.0
    return rec


@pytest.mark.parametrize("record", ["ppo_probes.json", "ppo_band.json"])
def test_ppo_plateau_probes_are_below_the_entry_at_their_budget_and_none_is_kept(record):
    """The PPO probes of 0.5.1 and 0.5.3's band at half the metric's (seed 0, 1.2e7 steps):
    each best model scores below the entry's own seed 0 at the same budget (its curve in
    ppo_050.json), so the entry holds none of them (no band keywords either)."""
    rec = _probe_record(record)
    seeds = json.loads(PPO_050.read_text())["runs"]
    base = next(r for r in seeds if r["seed"] == 0)["curve"]
    for r in rec["runs"]:
        budget = r["timesteps"]
        at_budget = max(s for t, s in zip(base["timesteps"], base["score"]) if t <= budget)
        assert r["seed"] == 0 and r["validation"]["optimality_score"] < at_budget, r["change"]
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())["Libration-v0"]
    assert entry["learning_rate"] == 3e-4  # constant, not the probed lin_ schedule
    assert set(before_058(entry["env_kwargs"])) == {"randomize", "shaping_weight"}  # no cost, knee


def test_sac_entry_probes_name_the_kept_update_ratio():
    """The SAC probes of 0.5.1 against the 0.5.0 entry: the entry keeps the one that scored
    best on validation (4 gradient steps per vector step), with at least the probe's budget."""
    rec = _probe_record("sac_probes_entry.json")
    best = max(rec["runs"], key=lambda r: r["validation"]["optimality_score"])
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    assert best["change"] == f"gradient_steps {entry['gradient_steps']}"
    assert entry["n_timesteps"] >= best["timesteps"]


@pytest.mark.parametrize(("algo", "least"), [("ppo", 30), ("sac", 20)])
def test_study_records_hold_enough_pruned_trials_on_the_validation_score(algo, least):
    rec = json.loads((ROOT / "docs" / "agents" / "scratch" / f"optuna_{algo}.json").read_text())
    json.dumps(rec, allow_nan=False)
    trials = rec["trials"]
    assert len(trials) >= least and rec["n_trials"] == len(trials)
    assert "validation" in rec["objective"] and "--storage" in rec["command"]
    assert any(t["state"] == "PRUNED" for t in trials)
    scored = [t for t in trials if t["value"] is not None]
    assert all(0.0 <= t["value"] <= 1.0 for t in scored)
    best = max(scored, key=lambda t: t["value"])
    assert (rec["best_trial"], rec["best_value"]) == (best["number"], best["value"])


def test_probe_changes_name_every_differing_setting():
    base = {"gamma": 0.995, "n_timesteps": 1.5e6, "env_kwargs": {"randomize": "suite"}}
    cfg = {"gamma": 0.99, "n_timesteps": 4e5, "use_sde": True,
           "env_kwargs": {"randomize": "suite", "action_cost": 2.0}}
    assert scratch.changes(cfg, base) == "env action_cost 2.0, gamma 0.99, use_sde True"
    assert scratch.changes(base, base) == "none"
    assert "(unset)" in scratch.changes({}, base)


def test_probes_record_refuses_to_ship(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        scratch.main([str(tmp_path), "--probes", str(tmp_path), "--ship", str(tmp_path / "x")])
    assert exc.value.code == 2 and "ships nothing" in capsys.readouterr().err


def test_curve_script_draws_the_shipped_records(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    import scratch_curves

    out = tmp_path / "c.png"
    assert scratch_curves.main([*map(str, RECORDS.values()), "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000
    assert scratch_curves.main([str(tmp_path / "missing.json")]) == 2


def test_equilibrium_phase_script_reads_the_policy_alone_at_the_circular_equilibrium(capsys):
    """At the exact circular equilibrium a classical law commands nothing; a policy that reads
    the orbital phase (here a = 0.5 sin θ on the pitch flap) is caught at its amplitude over the
    orbit, and at θ0 at its own value there; an elliptic scenario is refused by name."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import equilibrium_phase

    from gym_libration import observation as ob
    from gym_libration.benchmark.evaluation import as_policy
    from gym_libration.suites.scenarios import load_scenarios

    circular = [s for s in load_scenarios("validation") if s.e == 0][:3]
    pd = equilibrium_phase.phase_row(as_policy("tuned-pd"), circular)
    assert pd["median_max"] < 1e-9
    phase = equilibrium_phase.phase_row(
        as_policy(lambda o: np.stack([0.5 * o[:, ob.SIN_TH], 0 * o[:, ob.SIN_TH]], 1)), circular)
    assert phase["median_max"] == pytest.approx(0.5, abs=2e-3)
    for sc, r in zip(circular, phase["scenarios"]):
        assert r["at_theta0"] == pytest.approx(0.5 * abs(np.sin(sc.theta0)), abs=1e-6)
        assert r["mean"] == pytest.approx(0.25 * 2 / np.pi, abs=2e-3)  # mean |sin| / 2 flaps
    elliptic = next(s for s in load_scenarios("validation") if s.e > 0)
    with pytest.raises(ValueError, match="has e = "):
        scratch.equilibrium_actions(as_policy("tuned-pd"), elliptic)
    with pytest.raises(SystemExit):
        equilibrium_phase.main(["tuned-pd", "--scenarios", "0"])
    assert "--scenarios must be >= 1, got 0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        equilibrium_phase.main(["nosuch"])
    assert "unknown policy 'nosuch'" in capsys.readouterr().err
    assert equilibrium_phase.main(["tuned-pd", "--scenarios", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_scenarios"] == 1 and out["policies"]["tuned-pd"]["median_max"] < 1e-9


def test_equilibrium_phase_settle_holds_only_what_the_policy_reads_of_the_phase():
    """Held phase entries change nothing for the tuned PD (it does not read them); a PD that adds
    0.5 sin θ to its pitch flap settles no circular scenario as it is, and settles exactly as the
    PD does with the phase held at θ = 0, where its addition vanishes."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import equilibrium_phase

    from gym_libration import observation as ob
    from gym_libration.benchmark.evaluation import as_policy
    from gym_libration.suites.scenarios import load_scenarios

    circular = [s for s in load_scenarios("validation") if s.e == 0][:3]
    pd = as_policy("tuned-pd")
    plain = equilibrium_phase.settle_row(pd, circular)
    assert all(r == plain["as_is"] for r in plain.values()) and plain["as_is"]["settled_fraction"] == 1

    def phase_pd(o):
        a = np.asarray(pd.predict(o, deterministic=True)[0], dtype=float)
        a[:, 0] += 0.5 * o[:, ob.SIN_TH]
        return a

    forced = equilibrium_phase.settle_row(as_policy(phase_pd), circular)
    assert forced["as_is"]["settled_fraction"] == 0.0
    assert forced["held_0"] == plain["as_is"]


def test_equilibrium_phase_limit_cycle_finds_a_held_roll_offset():
    """The tuned PD ends at the equilibrium; the PD with a constant roll deflection of 0.3
    added ends at a roll offset past the 0.02 rad band (its feedback takes back part of the
    bias), of the sign of the torque, with a steady roll deflection and no chatter."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import equilibrium_phase

    from gym_libration.benchmark.evaluation import as_policy
    from gym_libration.suites.scenarios import load_scenarios

    circular = [s for s in load_scenarios("validation") if s.e == 0][:2]
    pd = as_policy("tuned-pd")
    clean = equilibrium_phase.limit_cycle_row(pd, circular)
    assert len(clean["scenarios"]) == 2
    assert all(abs(clean[f"median_{k}"]) < 0.005 for k in equilibrium_phase.CYCLE_KEYS)

    def biased(o):
        a = np.asarray(pd.predict(o, deterministic=True)[0], dtype=float)
        return a + np.array([0.0, 0.3])

    held = equilibrium_phase.limit_cycle_row(as_policy(biased), circular)
    assert held["median_roll_offset"] > 0.02  # outside the band: never settled
    assert 0.05 < held["median_roll_flap_mean"] < 0.3  # the bias, less the PD's answer
    assert held["median_roll_flap_std"] < 0.01 and held["median_roll_p2p"] < 0.005
    assert abs(held["median_pitch_offset"]) < 0.005


def test_equilibrium_phase_approach_orders_the_laws_by_their_damping(capsys):
    """From the same starts, an overdamped PD (rate gain 15, about twice critical at stiffness
    10) creeps to the equilibrium and is still outside the band at 0.3 orbits, while the
    tuned PD is inside it by 0.3 orbits; with no control the free libration keeps its size
    (and one of the four starts tumbles, so it is skipped)."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import equilibrium_phase

    from gym_libration.benchmark.evaluation import as_policy
    from gym_libration.suites.scenarios import load_scenarios

    circular = [s for s in load_scenarios("validation") if s.e == 0][:4]
    t = list(equilibrium_phase.APPROACH_ORBITS)
    rows = {spec: equilibrium_phase.approach_row(as_policy(spec), circular)
            for spec in ("tuned-pd", "pd:kp1=10,kd1=15,kp2=10,kd2=15", "none")}
    d = {spec: r["median_distance"] for spec, r in rows.items()}
    assert [len(r["scenarios"]) for r in rows.values()] == [4, 4, 3]
    assert all(r["orbits"] == t for r in rows.values())
    assert d["tuned-pd"][0] == d["pd:kp1=10,kd1=15,kp2=10,kd2=15"][0] > 0.3
    i = t.index(0.3)
    assert d["tuned-pd"][i] < 0.02 < d["pd:kp1=10,kd1=15,kp2=10,kd2=15"][i]
    assert d["none"][-1] > 0.5 * d["none"][0]
    assert equilibrium_phase.main(["tuned-pd", "--scenarios", "1", "--approach", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["approach"]["tuned-pd"]["orbits"] == t


def test_equilibrium_phase_loop_finds_the_sampled_loops_rate_gain_limit(capsys):
    """Zero control leaves the free libration (every eigenvalue of the one-interval map on
    the unit circle); a PD's rate gain k moves the rate's eigenvalue to about 1 − h·k, so the
    sampled loop's stability limit is k = 2/h (38.2 at 3°): below it the PD settles every
    circular scenario, past it the equilibrium is unstable and the PD ends in a full-deflection
    chatter that the metric never counts as settled."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import equilibrium_phase

    from gym_libration.benchmark.evaluation import as_policy, evaluate
    from gym_libration.suites.scenarios import load_scenarios

    circular = [s for s in load_scenarios("validation") if s.e == 0][:2]
    free = np.linalg.eigvals(equilibrium_phase.loop_maps(as_policy("none"), circular[0]))
    assert np.allclose(np.abs(free), 1.0, atol=1e-6)
    h = 2 * np.pi / 120
    for kd, stable in ((30.0, True), (45.0, False)):
        pd = as_policy(f"pd:kp1=20,kd1={kd},kp2=20,kd2={kd}")
        loop = equilibrium_phase.loop_row(pd, circular)
        assert loop["median_min_real_orbit"] == pytest.approx(1 - h * kd, abs=0.02)
        assert (loop["median_radius_orbit"] < 1) == stable
        settled = evaluate(pd, circular)["summary"]["settled_fraction"]
        chatter = equilibrium_phase.limit_cycle_row(pd, circular)["median_pitch_flap_std"]
        assert (settled, chatter < 0.01) == ((1.0, True) if stable else (0.0, False))
    assert equilibrium_phase.main(["tuned-pd", "--scenarios", "1", "--loop", "--json"]) == 0
    loop = json.loads(capsys.readouterr().out)["loop"]["tuned-pd"]
    assert 0 < loop["median_radius_orbit"] < 1


@pytest.mark.slow
def test_a_short_run_from_scratch_learns():
    """About a minute of PPO from scratch with the zoo entry's env keywords and algorithm
    settings (native vector env, 400k steps) lifts the optimality score on 40 fixed validation
    scenarios from zero control's to at least MARGIN above it."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.cloning.experiment import make_vec_env
    from agents.common.hyperparams import parse_expression
    from gym_libration.benchmark.evaluation import evaluate
    from gym_libration.benchmark.sb3_models import SB3Policy
    from gym_libration.suites.scenarios import load_scenarios

    margin = 0.05
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())["Libration-v0"]
    scs = load_scenarios("validation")[:40]
    zero = evaluate("none", scs)["summary"]["optimality_score"]
    venv = VecNormalize(make_vec_env("Libration-v0", 256, 0, entry["env_kwargs"]),
                        norm_obs=True, norm_reward=False, gamma=entry["gamma"])
    keys = ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate",
            "ent_coef", "clip_range", "max_grad_norm", "vf_coef")
    model = PPO("MlpPolicy", venv, seed=0, device="cpu",
                policy_kwargs=parse_expression(entry["policy_kwargs"]),
                **{k: float(entry[k]) if k not in ("n_steps", "batch_size", "n_epochs")
                   else int(entry[k]) for k in keys})
    model.learn(400_000)
    learned = evaluate(SB3Policy.live(model, venv), scs)["summary"]
    assert learned["optimality_score"] >= zero + margin, (learned["optimality_score"], zero)


def test_equilibrium_action_is_zero_for_a_pd_law_and_sees_a_bias():
    from gym_libration.benchmark.policies import make_policy

    assert scratch.equilibrium_action(make_policy("tuned-pd")) < 1e-9

    class Biased:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.tile([0.0, 0.3], (len(obs), 1)) + 0.2 * obs[:, [4, 5]], state

    assert scratch.equilibrium_action(Biased()) == pytest.approx(0.3 + 0.2, abs=2e-3)


def test_shipped_scratch_agents_loops_attract_at_the_circular_equilibrium():
    """0.5.4 found what held SAC off every circular orbit: linearized at the equilibrium, the
    0.5.4 entry's sampled loop had an eigenvalue below −1 (a rate gain past 2/h) and repelled.
    0.5.5's entry (action cost 8) ships a scratch-sac whose loop attracts, as scratch-ppo's and
    the tuned PD's do: every eigenvalue of the one-interval maps inside the unit circle at θ0,
    and an orbit radius per interval below 1 (the record's value, measured on the zoo's run
    before its normalization was folded into the shipped weights, within float32 rounding)."""
    from gym_libration.benchmark.evaluation import as_policy
    from gym_libration.suites.scenarios import load_scenarios

    sc = next(s for s in load_scenarios("validation") if s.e == 0)
    radius = {}
    for name in ("scratch-sac", "scratch-ppo"):
        maps = scratch.loop_maps(as_policy(f"sb3:agents/trained/{name}"), sc)
        radius[name] = scratch.loop_radius(maps)
        assert np.abs(np.linalg.eigvals(maps[0])).max() < 1, name
        assert radius[name] < 1, name
    rec = json.loads(RECORDS["sac"].read_text())
    shipped = next(r for r in rec["runs"] if r["seed"] == rec["shipped_seed"])
    assert shipped["circular_loop_radius"] == pytest.approx(radius["scratch-sac"], rel=2e-3)
    assert scratch.equilibrium_loop_radius(as_policy("tuned-pd")) < min(radius.values())


def test_sac_action_cost_8_over_three_seeds_beats_the_054_entry_on_validation():
    """0.5.5 kept the action cost 8 (docs/agents/scratch/sac_055.json): over the same 3 seeds
    and 8e5 steps it beats the 0.5.4 entry (action cost 2, docs/agents/scratch/sac_054.json)
    on the validation suite, where the project chooses, on the mean score and the mean median
    damping time, and its seeds settle circular orbits where none of the 0.5.4 seeds settled
    one. The shipped seed beats the paper's law on score, median and tumbles on validation."""
    new, old = (json.loads(f.read_text()) for f in (SAC_055, SAC_054))
    for rec in (new, old):
        assert sorted(r["seed"] for r in rec["runs"]) == [0, 1, 2]
        assert all(r["timesteps"] == 800000 for r in rec["runs"])
    assert all(r["env_kwargs"]["action_cost"] == 8.0 for r in new["runs"])
    assert all(r["env_kwargs"]["action_cost"] == 2.0 for r in old["runs"])
    v_new, v_old = new["over_seeds"]["validation"], old["over_seeds"]["validation"]
    assert v_new["optimality_score"]["mean"] > v_old["optimality_score"]["mean"]
    assert (v_new["median_damping_time_orbits"]["mean"]
            < v_old["median_damping_time_orbits"]["mean"])
    settled = [r["validation"]["by_class"]["circular"]["settled"] for r in new["runs"]]
    assert sum(settled) > 0 and all(
        r["validation"]["by_class"]["circular"]["settled"] == 0 for r in old["runs"])
    paper = next(r for r in new["references_validation"] if r["policy"] == "paper-proportional")
    best = next(r for r in new["runs"] if r["seed"] == new["shipped_seed"])["validation"]
    assert best["optimality_score"] > paper["optimality_score"]
    assert best["median_damping_time_orbits"] < paper["median_damping_time_orbits"]
    assert best["tumbles"] < paper["tumbles"]


def test_ppo_phase_record_holds_the_eccentric_seeds_and_the_entry_keeps_the_angle_form():
    """0.5.2: the eccentric phase observation over 3 PPO seeds (docs/agents/scratch/
    ppo_phase.json) scores no better on validation than the entry's seeds (ppo_050.json), so
    the entry keeps the angle form."""
    rec = json.loads((ROOT / "docs" / "agents" / "scratch" / "ppo_phase.json").read_text())
    json.dumps(rec, allow_nan=False)
    assert sorted(r["seed"] for r in rec["runs"]) == [0, 1, 2]
    assert all(r["env_kwargs"]["phase_observation"] == "eccentric" for r in rec["runs"])
    entry_rec = json.loads(PPO_050.read_text())
    new = rec["over_seeds"]["validation"]["optimality_score"]
    old = entry_rec["over_seeds"]["validation"]["optimality_score"]
    assert new["mean"] <= old["mean"] + max(old["std"], new["std"])
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())["Libration-v0"]
    assert "phase_observation" not in entry["env_kwargs"]


def test_sac_settle_probes_score_below_their_base_seed_and_the_entry_holds_none():
    """0.5.3's SAC probes against the 0.5.4 entry's seed 0 (then the shipped scratch-sac): the
    reward's band at half the metric's, that with the shaping discounted as the learner, a
    smaller actor, more entropy, an action cost of 4. Each best model scores below its base
    seed's on validation and settles no circular orbit, so sac.yml holds none of them (0.5.6
    holds an action cost of 32, not 4)."""
    rec = _probe_record("sac_settle.json")
    shipped = _sac_054_seed0()
    assert rec["base_run"] == shipped["run"]
    for r in rec["runs"]:
        assert r["seed"] == 0 and r["change"] != "none"
        assert r["validation"]["optimality_score"] < shipped["validation"]["optimality_score"]
        assert r["validation"]["by_class"]["circular"]["settled"] == 0, r["change"]
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    assert set(entry["env_kwargs"]) == {"randomize", "shaping_weight", "action_cost"}
    assert entry["env_kwargs"] == SAC_ENTRY_KWARGS and entry["target_entropy"] == -4.0
    assert entry["policy_kwargs"] == "dict(net_arch=[256, 256])"


def test_sac_gain_probes_fail_the_circular_orbits_by_an_unstable_loop_or_a_bias():
    """0.5.4's SAC probes (docs/agents/scratch/sac_gain.json: 8 updates, the pseudo-Huber
    potential, target entropy −8, tanh units, action cost 8; seed 0, 4e5 steps, against the
    0.5.4 entry's seed 0): none settles a circular orbit, each best model scores below the
    base seed on validation, and each fails the circular orbits one of two ways: its sampled
    loop is unstable there (radius per interval above 1), or the loop attracts and the policy
    holds a bias (above 0.5 deflection at the equilibrium), as RESULTS 0.5.4 says of the
    pseudo-Huber potential (its best model at 1e5 steps) and the action cost 8. sac.yml holds
    none of them but an action cost (8 kept by 0.5.5, 32 by 0.5.6, each over 3 seeds)."""
    rec = _probe_record("sac_gain.json")
    shipped = _sac_054_seed0()
    assert rec["base_run"] == shipped["run"] and len(rec["runs"]) == 5
    for r in rec["runs"]:
        assert r["seed"] == 0 and r["validation"]["by_class"]["circular"]["settled"] == 0
        assert r["validation"]["optimality_score"] < shipped["validation"]["optimality_score"]
        assert r["circular_loop_radius"] > 1 or r["circular_equilibrium_action_max"] > 0.5
    stable = {r["change"] for r in rec["runs"] if r["circular_loop_radius"] < 1}
    assert stable == {"env shaping_knee 0.1", "env action_cost 8.0"}
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    assert entry["gradient_steps"] == 4 and entry["target_entropy"] == -4.0
    assert entry["env_kwargs"] == SAC_ENTRY_KWARGS
    assert entry["policy_kwargs"] == "dict(net_arch=[256, 256])"


def test_sac_action_cost_8_run_settles_circular_orbits_with_a_quiet_deflection():
    """0.5.4: the action cost of 8 run on to 8e5 steps (docs/agents/scratch/sac_ac8.json,
    seed 0) is the first SAC from scratch whose best model settles circular orbits, commanding
    at most 0.3 at the circular equilibrium where the 0.5.4 entry's seed commands more than 0.5,
    and it scores above that seed on validation. It is the 0.5.5 entry's seed 0, the same run
    (sac_055.json)."""
    rec = _probe_record("sac_ac8.json")
    shipped = _sac_054_seed0()
    (run,) = rec["runs"]
    assert rec["base_run"] == shipped["run"] and run["change"] == "env action_cost 8.0"
    assert run["validation"]["by_class"]["circular"]["settled"] > 0
    assert shipped["validation"]["by_class"]["circular"]["settled"] == 0
    assert run["circular_equilibrium_action_max"] < 0.3
    assert shipped["circular_equilibrium_action_max"] > 0.5
    assert run["validation"]["optimality_score"] > shipped["validation"]["optimality_score"]
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    assert entry["env_kwargs"] == SAC_ENTRY_KWARGS
    seed0 = next(r for r in json.loads(SAC_055.read_text())["runs"] if r["seed"] == 0)
    assert seed0["run"] == run["run"] and seed0["validation"] == run["validation"]


def test_sac_ac8_lever_probes_are_against_the_entrys_seed_0_and_none_is_kept():
    """0.5.5's two levers on the new entry (docs/agents/scratch/sac_ac8_levers.json: the
    reward's band at 0.01, the action cost 16; seed 0, 8e5 steps): the base is the entry's
    seed 0, neither best model scores above it on validation, every loop attracts at the
    circular equilibrium, and sac.yml holds neither (one seed each)."""
    rec = _probe_record("sac_ac8_levers.json")
    seed0 = next(r for r in json.loads(SAC_055.read_text())["runs"] if r["seed"] == 0)
    assert rec["base_run"] == seed0["run"]
    assert {r["change"] for r in rec["runs"]} == {"env band_rate_tol 0.01, env band_tol 0.01",
                                                  "env action_cost 16.0"}
    for r in rec["runs"]:
        assert r["seed"] == 0 and r["timesteps"] == seed0["timesteps"]
        assert r["validation"]["optimality_score"] < seed0["validation"]["optimality_score"]
        assert r["circular_loop_radius"] < 1
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    assert entry["env_kwargs"] == SAC_ENTRY_KWARGS


def test_entries_table_labels_each_entry_by_its_change_and_gives_its_seed_spread():
    """``entries_table`` (the RESULTS table of SAC's entries by action cost): a record whose
    runs differ from the base record's only by an env keyword is labelled by that keyword, its
    cells are the mean ± std over its own seeds, and its per-seed columns follow the seeds in
    order, whatever order the record lists them in."""
    import copy

    base = json.loads(SAC_055.read_text())
    other = copy.deepcopy(base)
    other["runs"] = other["runs"][::-1]
    for k, r in enumerate(other["runs"]):
        r["env_kwargs"] = {**r["env_kwargs"], "action_cost": 99.0}
        r["validation"]["optimality_score"] = 0.1 * (k + 1)        # seeds 2, 1, 0: 0.1, 0.2, 0.3
        r["validation"]["by_class"]["circular"]["settled"] = 7 * r["seed"]
    rows = scratch.entries_table([base, other]).splitlines()
    assert len(rows) == 4 and rows[2].startswith("| env action_cost 8.0 | 0, 1, 2 |")
    cells = [c.strip() for c in rows[3].split("|")[1:-1]]
    assert cells[0] == "env action_cost 99.0" and cells[1] == "0, 1, 2"
    assert cells[3] == f"0.200 ± {np.std([0.1, 0.2, 0.3]):.3f}"
    assert cells[6] == "0, 7, 14 (of 50)"


def test_sac_entry_cost_is_the_only_one_whose_every_seed_beats_the_paper_on_validation():
    """0.5.6: SAC's entries by action cost, 3 seeds at 8e5 steps each (sac_054.json: 2;
    sac_055.json: 8; sac_ac16.json: 16; sac.json: 32, the entry), compared on validation,
    where the project chooses. sac.yml holds the entry's cost, and it is the only cost whose
    every seed beats the paper's law on score, median damping time and tumbles on
    validation (issue 30's Must, read on the suite the project chooses on); on standard,
    never chosen on, every seed of it beats the paper's law too. Its mean validation score
    stays above the 0.5.4 entry's, the cost it gives up to the costs 8 and 16 is RESULTS
    0.5.6's to report."""
    from gym_libration.benchmark.evaluation import evaluate

    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    kept = json.loads(RECORDS["sac"].read_text())
    paper = {"validation": next(r for r in kept["references_validation"]
                                if r["policy"] == "paper-proportional"),
             "standard": evaluate("paper-proportional", "standard")["summary"]}

    def cost(rec):
        (c,) = {r["env_kwargs"]["action_cost"] for r in rec["runs"]}
        assert all(r["env_kwargs"] == {**entry["env_kwargs"], "action_cost": c}
                   for r in rec["runs"])
        return c

    def beats_paper(rec, suite):
        p = paper[suite]
        return all(r[suite]["optimality_score"] > p["optimality_score"]
                   and r[suite]["median_damping_time_orbits"] < p["median_damping_time_orbits"]
                   and r[suite]["tumbles"] < p["tumbles"] for r in rec["runs"])

    assert cost(kept) == entry["env_kwargs"]["action_cost"]
    assert beats_paper(kept, "validation") and beats_paper(kept, "standard")
    costs = {cost(kept)}
    for name in ("sac_054", "sac_055", "sac_ac16"):
        rec = json.loads((ROOT / "docs" / "agents" / "scratch" / f"{name}.json").read_text())
        json.dumps(rec, allow_nan=False)
        for r in (*rec["runs"], *kept["runs"]):
            assert r["timesteps"] == 800000 and r["eval_suite"] == "validation"
        assert sorted(r["seed"] for r in rec["runs"]) == [0, 1, 2]
        costs.add(cost(rec))
        assert not beats_paper(rec, "validation"), name
    assert costs == {2.0, 8.0, 16.0, 32.0}
    old = json.loads(SAC_054.read_text())["over_seeds"]["validation"]["optimality_score"]
    assert kept["over_seeds"]["validation"]["optimality_score"]["mean"] > old["mean"]


def test_sac_entry_budget_stands_where_its_curves_turn_down():
    """0.5.7: the entry's 3 seeds run on to 1.2e6 steps (docs/agents/scratch/sac_12e5.json).
    The same seed and settings give the same learning curve, so the first 8e5 steps are the
    entry's own (sac.json), to the last digit; past them no seed's validation score rises by
    more than 0.005, and at 1.2e6 every seed is below its best within 8e5. The entry keeps its
    8e5 steps (the curve tells the budget)."""
    entry = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    kept = json.loads(RECORDS["sac"].read_text())
    longer = json.loads((ROOT / "docs" / "agents" / "scratch" / "sac_12e5.json").read_text())
    json.dumps(longer, allow_nan=False)
    assert entry["n_timesteps"] == 8e5
    by_seed = {r["seed"]: r for r in kept["runs"]}
    assert sorted(r["seed"] for r in longer["runs"]) == sorted(by_seed) == [0, 1, 2]
    for r in longer["runs"]:
        base = by_seed[r["seed"]]
        assert r["timesteps"] == 1_200_000 and base["timesteps"] == 800_000
        assert r["env_kwargs"] == base["env_kwargs"] == entry["env_kwargs"]
        assert ({k: v for k, v in r["hyperparams"].items() if k != "n_timesteps"}
                == {k: v for k, v in base["hyperparams"].items() if k != "n_timesteps"})
        n = len(base["curve"]["score"])
        assert r["curve"]["timesteps"][:n] == base["curve"]["timesteps"]
        assert r["curve"]["score"][:n] == base["curve"]["score"]  # the same curve, exactly
        assert len(r["curve"]["score"]) == 12
        assert max(r["curve"]["score"][n:]) < max(base["curve"]["score"]) + 0.005
        assert r["curve"]["score"][-1] < max(base["curve"]["score"])
    # the one seed whose best moved past 8e5 (seed 2, to 1e6) is slower at the median than
    # the paper's law there: the longer budget would break issue 30's Must
    paper = next(p for p in kept["references_validation"] if p["policy"] == "paper-proportional")
    moved = [r for r in longer["runs"] if r["selected_at_timesteps"] > 800_000]
    assert [r["seed"] for r in moved] == [2]
    assert moved[0]["validation"]["median_damping_time_orbits"] > paper["median_damping_time_orbits"]


def test_cycle_off_lifts_every_ppo_seed_and_the_entries_hold_what_was_measured():
    """0.5.8: PPO with ``cycle_observation="off"`` over the 0.5.0 entry's 3 seeds and budget
    (docs/agents/scratch/ppo_058.json, the record of the 0.5.8 entry, against ppo_050.json):
    every seed scores above every seed of the entry on both suites and settles every circular
    orbit, so ppo.yml holds the keyword. SAC's one seed with it (sac_cycle.json, against the
    entry's seed 0) is level on validation and settles no circular orbit, so sac.yml does not."""
    new, old = (json.loads(f.read_text()) for f in (PPO_058, PPO_050))
    assert sorted(r["seed"] for r in new["runs"]) == sorted(r["seed"] for r in old["runs"]) == [0, 1, 2]
    for r in new["runs"]:
        assert r["env_kwargs"] == {**old["runs"][0]["env_kwargs"], **ADDED_058}
        assert r["timesteps"] == old["runs"][0]["timesteps"]
        assert r["validation"]["by_class"]["circular"]["settled"] == 50
        for suite in ("validation", "standard"):
            assert r[suite]["optimality_score"] > max(o[suite]["optimality_score"]
                                                      for o in old["runs"])
    ppo = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())["Libration-v0"]
    assert ppo["env_kwargs"]["cycle_observation"] == "off"
    rec = _probe_record("sac_cycle.json")
    (run,) = rec["runs"]
    base = next(r for r in json.loads(RECORDS["sac"].read_text())["runs"] if r["seed"] == 0)
    assert rec["base_run"] == base["run"] and run["change"] == "env cycle_observation off"
    assert run["timesteps"] == base["timesteps"] == 800_000
    assert abs(run["validation"]["optimality_score"] - base["validation"]["optimality_score"]) < 0.01
    assert run["validation"]["by_class"]["circular"]["settled"] == 0
    assert base["validation"]["by_class"]["circular"]["settled"] > 0
    sac = yaml.safe_load((ROOT / "agents" / "hyperparams" / "sac.yml").read_text())["Libration-v0"]
    assert "cycle_observation" not in sac["env_kwargs"]


def test_sacs_shaping_weight_lifts_every_ppo_seed_and_the_entry_holds_it():
    """0.5.9: PPO with the shaping weight 20.0 (SAC's) over the 0.5.8 entry's 3 seeds and budget
    (docs/agents/scratch/ppo.json, the shipped record, against ppo_058.json): every seed scores
    above every seed of the 0.5.8 entry on both suites, is faster at the median on validation
    than every one of them, and settles every circular orbit; ppo.yml holds the weight and the
    shipped agent is the seed best on validation."""
    new, old = (json.loads(f.read_text()) for f in (RECORDS["ppo"], PPO_058))
    assert sorted(r["seed"] for r in new["runs"]) == sorted(r["seed"] for r in old["runs"]) == [0, 1, 2]
    for r in new["runs"]:
        assert r["env_kwargs"] == {**old["runs"][0]["env_kwargs"], **CHANGED_059}
        assert r["timesteps"] == old["runs"][0]["timesteps"]
        assert r["validation"]["by_class"]["circular"]["settled"] == 50
        for suite in ("validation", "standard"):
            assert r[suite]["optimality_score"] > max(o[suite]["optimality_score"]
                                                      for o in old["runs"])
        assert r["validation"]["median_damping_time_orbits"] < min(
            o["validation"]["median_damping_time_orbits"] for o in old["runs"])
    ppo = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())["Libration-v0"]
    assert ppo["env_kwargs"] == new["runs"][0]["env_kwargs"]
    cfg = yaml.safe_load((ROOT / "agents" / "trained" / "scratch-ppo" / "config.yml").read_text())
    assert cfg["env_kwargs"]["shaping_weight"] == CHANGED_059["shaping_weight"]


def test_the_0_5_9_probes_that_are_not_kept_hold_what_results_says():
    """0.5.9's records beside the entries: PPO at shaping weight 80 (one seed) is level with
    the new entry's seed 0, within 0.01 on validation, so ppo.yml keeps 20; SAC at 80 (three
    seeds at 4e5 steps) settles no circular orbit and every seed is slower at the median than
    the paper's law on validation, so sac.yml keeps 20; TD3 (two seeds) is slower at the median
    than the paper's law on validation and below SAC's entry on score, and is not shipped."""
    scratch_dir = ROOT / "docs" / "agents" / "scratch"
    ppo80 = _probe_record("ppo_sw80.json")
    (run,) = ppo80["runs"]
    base = next(r for r in json.loads(RECORDS["ppo"].read_text())["runs"] if r["seed"] == 0)
    assert ppo80["base_run"] == base["run"] and run["change"] == "env shaping_weight 80.0"
    assert abs(run["validation"]["optimality_score"] - base["validation"]["optimality_score"]) < 0.01
    entries = {a: yaml.safe_load((ROOT / "agents" / "hyperparams" / f"{a}.yml").read_text())[
        "Libration-v0"] for a in ("ppo", "sac")}
    assert entries["ppo"]["env_kwargs"]["shaping_weight"] == 20.0

    sac = json.loads(RECORDS["sac"].read_text())
    paper = next(p for p in sac["references_validation"] if p["policy"] == "paper-proportional")
    sac80 = json.loads((scratch_dir / "sac_sw80.json").read_text())
    json.dumps(sac80, allow_nan=False)
    assert sorted(r["seed"] for r in sac80["runs"]) == [0, 1, 2]
    for r in sac80["runs"]:
        assert r["change"] == "env shaping_weight 80.0" and r["timesteps"] == 400_000
        assert r["validation"]["by_class"]["circular"]["settled"] == 0
        assert r["validation"]["median_damping_time_orbits"] > paper["median_damping_time_orbits"]
    assert entries["sac"]["env_kwargs"] == SAC_ENTRY_KWARGS

    td3 = json.loads((scratch_dir / "td3.json").read_text())
    assert td3["algo"] == "td3" and td3["shipped_seed"] is None
    assert not (ROOT / "agents" / "trained" / "scratch-td3").exists()
    sac_mean = sac["over_seeds"]["validation"]["optimality_score"]["mean"]
    for r in td3["runs"]:
        assert r["validation"]["median_damping_time_orbits"] > paper["median_damping_time_orbits"]
        assert r["validation"]["optimality_score"] < sac_mean
