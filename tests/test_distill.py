"""Distillation of the minimum-time optimizer (agents.distillation.distill) and models that act on raw
observations under plain SB3 (agents.common.fold, the shipped agents)."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gym_libration  # noqa: E402,F401
from agents.common.fold import fold_normalization  # noqa: E402
from agents.distillation import distill as dist  # noqa: E402
from gym_libration import observation as ob  # noqa: E402
from gym_libration.benchmark.evaluation import evaluate  # noqa: E402
from gym_libration.benchmark.policies import make_policy  # noqa: E402
from gym_libration.suites.scenarios import dump_scenarios, load_scenarios, scenario_class  # noqa: E402,E501

ROOT = Path(__file__).resolve().parents[1]
TRAINED = ROOT / "agents" / "trained"


def _raw_observations(n: int = 300, seed: int = 3) -> np.ndarray:
    """Observations of a randomized episode under random actions (raw, unnormalised)."""
    env = gym.make("Libration-v0", randomize="suite")
    obs, _ = env.reset(seed=seed)
    out = []
    for _ in range(n):
        out.append(obs)
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            obs, _ = env.reset()
    return np.array(out, dtype=np.float32)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_folding_the_standardisation_keeps_the_function(algo: str) -> None:
    """A network fed (x - mu)/sigma acts the same on raw x once folded (actor and critics)."""
    import torch

    model = dist.new_model(algo, (32, 32), seed=0)
    X = _raw_observations(200)
    rng = np.random.default_rng(0)
    mean = X.mean(axis=0) + rng.normal(0, 0.1, ob.OBS_DIM)
    std = X.std(axis=0) + rng.uniform(0.5, 2.0, ob.OBS_DIM)
    Z = ((X - mean) / std).astype(np.float32)
    before = model.predict(Z, deterministic=True)[0]
    with torch.no_grad():
        if algo == "ppo":
            v_before = model.policy.predict_values(torch.as_tensor(Z)).numpy()
    fold_normalization(model, mean, std)
    after = model.predict(X, deterministic=True)[0]
    assert np.abs(after - before).max() < 1e-4
    assert np.abs(before).max() > 1e-3  # the network is not trivially zero
    if algo == "ppo":
        with torch.no_grad():
            v_after = model.policy.predict_values(torch.as_tensor(X)).numpy()
        assert np.abs(v_after - v_before).max() < 1e-4


def test_fold_refuses_bad_statistics() -> None:
    model = dist.new_model("ppo", (8,), seed=0)
    with pytest.raises(ValueError, match="std >= 0"):
        fold_normalization(model, np.zeros(ob.OBS_DIM), -np.ones(ob.OBS_DIM))
    with pytest.raises(ValueError, match="must be finite"):
        fold_normalization(model, np.zeros(ob.OBS_DIM), np.full(ob.OBS_DIM, np.nan))
    # a zero std is guarded (only centred: tests/test_fold.py), not a division by zero


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_shipped_model_acts_in_plain_sb3_as_the_evaluation(algo: str) -> None:
    """PPO.load / SAC.load and predict on raw observations = `libration evaluate`'s policy."""
    from stable_baselines3 import PPO, SAC

    model = {"ppo": PPO, "sac": SAC}[algo].load(TRAINED / algo / "model.zip", device="cpu")
    X = _raw_observations()
    plain = model.predict(X, deterministic=True)[0]
    project = make_policy(f"sb3:{TRAINED / algo}").predict(X)[0]
    assert np.abs(plain - project).max() <= 1e-6
    assert np.ptp(plain, axis=0).min() > 0.05  # it acts, not a constant
    assert not (TRAINED / algo / "vecnormalize.pkl").exists()


def test_distill_config_rules(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="seed=20260202 is a shipped suite's seed"):
        dist.DistillConfig(seed=20260202)
    with pytest.raises(ValueError, match="horizon=1 must be >= 2"):
        dist.DistillConfig(horizon=1)
    with pytest.raises(ValueError, match="n_scenarios=0"):
        dist.DistillConfig(n_scenarios=0)
    f = tmp_path / "d.yml"
    f.write_text("Libration-v0:\n  n_scenarios: 3\n  epoch: 2\n")
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['epoch'\]"):
        dist.DistillConfig.from_yaml(f)
    assert dist.main(["--config", str(f), "--out", str(tmp_path / "o")]) == 2


def test_training_draws_are_the_benchmark_distribution_and_disjoint() -> None:
    cfg = dist.DistillConfig(n_scenarios=50)
    scs = dist.training_scenarios(cfg)
    assert {s.orbits for s in scs} == {cfg.horizon}
    classes = {scenario_class(s) for s in scs}
    assert classes == {"circular", "eccentric", "offset", "hard"}
    shipped = {(s.K, s.e, s.B_fp, s.dpsi0, s.dphi0) for suite in ("standard", "validation")
               for s in load_scenarios(suite)}
    assert not shipped & {(s.K, s.e, s.B_fp, s.dpsi0, s.dphi0) for s in scs}


def test_scenario_class_from_fields_agrees_with_the_suites_names() -> None:
    import dataclasses

    for suite in ("standard", "validation"):
        for s in load_scenarios(suite):
            by_fields = scenario_class(dataclasses.replace(s, name="unnamed"))
            assert by_fields == scenario_class(s), s.name
            kind = s.name.rsplit("-", 1)[-1]
            if kind in ("offset", "hard"):
                assert by_fields == kind


def test_distill_refuses_the_test_suite_as_validation(tmp_path: Path) -> None:
    """0.4.0's first cut accepted DistillConfig(validation="standard"); the file of the suite
    or a renamed copy is refused by content as the name is."""
    std = load_scenarios("standard")
    renamed = [dist.dataclasses.replace(s, name=f"mine-{i}") for i, s in enumerate(std)]
    dump_scenarios(renamed, tmp_path / "copy.json")
    mixed = load_scenarios("validation")[:3] + std[7:8]
    dump_scenarios(mixed, tmp_path / "mixed.json")
    for spec, what in (("standard", "these are"), (str(tmp_path / "copy.json"), "these are"),
                       (str(tmp_path / "mixed.json"), "1 of these 4 are")):
        with pytest.raises(ValueError, match=f"distill config: validation: {what} the "
                                             f"'standard' suite's scenarios"):
            dist.DistillConfig(validation=spec)
    assert dist.DistillConfig().validation == "validation"


def test_tune_baselines_refuses_the_test_suite_by_content(tmp_path: Path) -> None:
    """0.4.0's first cut refused only the name 'standard', not the suite's file."""
    from importlib import resources

    from agents.baselines.tune import resolve_scenarios

    f = resources.files("gym_libration").joinpath("data", "standard.json")
    with pytest.raises(ValueError, match="the 'standard' suite's scenarios"):
        resolve_scenarios(str(f))
    assert len(resolve_scenarios("validation")) == len(load_scenarios("validation"))


def test_a_rerun_with_other_settings_is_refused_not_resumed(tmp_path: Path) -> None:
    """0.4.0's first cut reused the old fits when epochs, hidden or n_scenarios changed."""
    out = tmp_path / "run"
    out.mkdir()
    cfg = dist.DistillConfig(n_scenarios=2, epochs=2, hidden=(16, 16))
    (out / "distill.json").write_text(json.dumps({"config": dist._plain(
        dist.dataclasses.asdict(cfg)), "rounds": []}))
    dist.check_resume(out, cfg)  # the same settings resume
    dist.check_resume(out, dist.dataclasses.replace(cfg, rounds=3))  # more rounds: resume
    for change in ({"epochs": 3}, {"hidden": (32,)}, {"n_scenarios": 4}):
        other = dist.dataclasses.replace(cfg, **change)
        with pytest.raises(ValueError, match=f"holds a run with other settings: "
                                             f"{next(iter(change))}="):
            dist.distill(other, out, progress=False, log=lambda *_: None)
    # a saved fit records its settings, and another's is refused
    saved = tmp_path / "fit"
    saved.mkdir()
    (saved / "model.zip").write_bytes(b"")
    (saved / "fit.json").write_text(json.dumps({"fit_mse": 0.1, "seed": 5,
                                                "settings": dist.resume_settings(cfg)}))
    with pytest.raises(ValueError, match=r"the saved fit was made with other settings "
                                         r"\(epochs=2 \(now 3\)\)"):
        dist._fitted("ppo", {}, dist.dataclasses.replace(cfg, epochs=3), 5, saved, print)
    with pytest.raises(ValueError, match=r"network seed=5 \(now 6\)"):
        dist._fitted("ppo", {}, cfg, 6, saved, print)


def test_distill_tables_print_a_null_as_none() -> None:
    """0.4.0's first cut formatted a null validation median with :.3f (a TypeError)."""
    v = {"optimality_score": None, "median_damping_time_orbits": None, "tumbles": 2}
    rec = {"rounds": [{"round": 0, "jobs": 1, "solved": 0, "pairs": 10, "ppo": {
        "validation": v}}], "fit_seeds": {"ppo": {"validation_scores": [None], "mean": 0.0,
                                                  "std": 0.0}}, "selected": {"ppo": 0}}
    assert "none** / none / 2" in dist.rounds_table(rec)
    assert "| PPO | 0 | none |" in dist.seeds_table(rec)


@pytest.mark.slow
def test_short_distillation_end_to_end(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Two scenarios, one DAgger round: solve, label, fit, save, reload, evaluate."""
    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    # validation draws (the standard suite is refused as selection data)
    val = [s for s in load_scenarios("validation") if s.e == 0.0][:2]
    dump_scenarios(val, tmp_path / "val.json")
    (tmp_path / "bounds.json").write_text(json.dumps({s.name: 1.0 for s in val}))
    cfg = dist.DistillConfig(n_scenarios=2, seed=5, horizon=3, rounds=1, states_per_scenario=1,
                             epochs=2, hidden=(16, 16), validation=str(tmp_path / "val.json"),
                             validation_bounds=str(tmp_path / "bounds.json"))
    rec = dist.distill(cfg, tmp_path / "run", progress=False, log=lambda *_: None, fit_seeds=2)
    assert [r["round"] for r in rec["rounds"]] == [0, 1]
    r0, r1 = rec["rounds"]
    assert r0["jobs"] == 2 and r1["jobs"] <= 2 and r1["pairs"] > r0["pairs"] > 0
    for algo in ("ppo", "sac"):
        run = tmp_path / "run" / algo
        assert (run / "model.zip").is_file() and not (run / "vecnormalize.pkl").exists()
        pol = make_policy(f"sb3:{run}")
        assert pol.config["pure"] is True and pol.config["normalize"] is False
        s = evaluate(pol, val, bounds={s.name: 1.0 for s in val})["summary"]
        # the saved model, loaded again, scores what the run recorded for its selected round
        assert s == rec["rounds"][rec["selected"][algo]][algo]["validation"]
        assert s["n_bounds"] == 2 and set(s["by_class"]) == {"circular"}
    assert json.loads((tmp_path / "run" / "distill.json").read_text())["selected"].keys() \
        == {"ppo", "sac"}
    assert len(rec["fit_seeds"]["ppo"]["validation_scores"]) == 2
    # a rerun resumes: every solve from the cache and every fit from disk, the same record
    again = dist.distill(cfg, tmp_path / "run", progress=False, log=lambda *_: None, fit_seeds=2)
    assert [r["ppo"]["validation"] for r in again["rounds"]] == \
        [r["ppo"]["validation"] for r in rec["rounds"]]
    assert again["fit_seeds"] == rec["fit_seeds"]


@pytest.mark.slow
def test_labels_follow_the_optimizer_then_the_holding_law(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The labelled actions are the optimizer's deflections up to its band entry, then the
    tracking PD's; each weighted by the flap authority (observation entry 6)."""
    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    cfg = dist.DistillConfig(n_scenarios=1, seed=11, horizon=3)
    scs = dist.training_scenarios(cfg)
    jobs = [dist.Job(0, 0, scs[0])]
    (res,) = dist.solve_jobs(jobs, 1, "process", False)
    assert res is not None
    data = dist.label(scs, jobs, [res], None, cfg)
    s = int(res.entry_step)
    np.testing.assert_allclose(data["actions"][:s], np.clip(res.deflections[:s], -1, 1), atol=1e-6)
    pd = make_policy(cfg.teacher_hold).predict(data["obs"][s:])[0]
    np.testing.assert_allclose(data["actions"][s:], pd, atol=1e-6)
    # the weight is the flap authority B_fE(theta)/B_fp (Eq. 27), computed here from the orbit
    # model at the labelled states' true anomaly, not read back from the labels' observations
    from gym_libration.orbit import b_fe_ratio

    theta = np.arctan2(data["obs"][:, ob.SIN_TH], data["obs"][:, ob.COS_TH])
    p = scs[0].params().as_array()
    np.testing.assert_allclose(data["weights"], [b_fe_ratio(float(t), p) for t in theta],
                               rtol=1e-5, atol=1e-7)
    assert len(data["obs"]) == int(round(cfg.label_orbits * 120))


def test_results_tables_of_the_shipped_run_are_its_record():
    """docs/RESULTS.md's rounds and seeds tables are agents/trained/distill.json rendered, and
    the shipped models are that run's selected rounds."""
    import yaml

    record = json.loads((TRAINED / "distill.json").read_text())
    doc = (ROOT / "docs" / "RESULTS.md").read_text()

    def block(marker: str) -> str:
        return doc.split(f"<!-- {marker} -->", 1)[1].split(f"<!-- /{marker} -->", 1)[0].strip()

    assert block("distill-rounds") == dist.rounds_table(record)
    assert block("distill-seeds") == dist.seeds_table(record)
    for algo in ("ppo", "sac"):
        ev = json.loads((TRAINED / algo / "evaluation.json").read_text())
        assert ev["round"] == record["selected"][algo]
        distilled = ev.get("distilled_validation", ev["validation"])
        assert distilled == record["rounds"][ev["round"]][algo]["validation"]
        if "finetune_iteration" in ev:  # then fine-tuned (agents.distillation.finetune): its selected iterate
            ft = json.loads((TRAINED / algo / "finetune.json").read_text())
            assert ft["selected_iteration"] == ev["finetune_iteration"]
            scores = [c["validation"]["optimality_score"] for c in ft["validation"]]
            assert ft["validation"][0]["validation"] == distilled
            assert ev["validation"] == ft["validation"][int(np.argmax(scores))]["validation"]
        cfg = yaml.safe_load((TRAINED / algo / "config.yml").read_text())
        assert cfg["training"]["rounds"] == record["config"]["rounds"] == len(record["rounds"]) - 1


@pytest.mark.slow
def test_teacher_quality_script_scores_the_label_designs(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """scripts/teacher_quality.py replays the teacher: the optimizer's whole sequence (in band
    for an orbit, on the reference at its end) keeps the optimizer's time; handing over to the
    holding law at band entry can only lose time."""
    import sys

    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import teacher_quality
    finally:
        sys.path.pop(0)
    out = tmp_path / "tq.json"
    assert teacher_quality.main(["--scenarios", "3", "--in-band", "0", "1", "--json",
                                 str(out)]) == 0
    rows = {r["teacher"].split(" then ")[0]: r for r in json.loads(out.read_text())["rows"]}
    whole = rows["optimizer's whole sequence,"]["optimality_score"]
    entry = rows["optimizer to band entry + 0 orbit,"]["optimality_score"]
    assert whole >= 0.95 and whole >= entry
    assert teacher_quality.main(["--in-band", "2"]) == 2


def test_results_teacher_quality_table_is_its_record() -> None:
    """docs/RESULTS.md's teacher-quality block is scripts/teacher_quality.py's table of
    docs/agents/teacher_quality.json."""
    import sys

    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import teacher_quality
    finally:
        sys.path.pop(0)
    record = json.loads((ROOT / "docs" / "agents" / "teacher_quality.json").read_text())
    doc = (ROOT / "docs" / "RESULTS.md").read_text()
    block = doc.split("<!-- teacher-quality -->", 1)[1].split("<!-- /teacher-quality -->")[0]
    assert block.strip() == teacher_quality.markdown(record)
    rows = record["rows"]
    for r in rows:  # a mean over the classes lies between the classes' scores
        cls = list(r["by_class"].values())
        assert min(cls) - 1e-12 <= r["optimality_score"] <= max(cls) + 1e-12, r["teacher"]
    # the optimizer's whole sequence keeps the optimizer's time: it beats every hand-over at
    # band entry to the same holding law, and every law alone
    for r in rows:
        if r["teacher"].startswith("optimizer's whole sequence, then "):
            law = r["teacher"].split(" then ", 1)[1]
            others = [o["optimality_score"] for o in rows if o is not r and (
                o["teacher"].endswith(" then " + law) or " then " not in o["teacher"])]
            assert r["optimality_score"] >= 0.95 and r["optimality_score"] > max(others)
