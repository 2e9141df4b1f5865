"""ARS fine-tuning of a distilled actor (agents.distillation.finetune)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents.distillation import distill as dist  # noqa: E402
from agents.distillation import finetune as ft  # noqa: E402
from gym_libration.benchmark.policies import make_policy  # noqa: E402
from gym_libration.suites.bounds import shipped_records  # noqa: E402
from gym_libration.suites.scenarios import dump_scenarios, load_scenarios  # noqa: E402

TRAINED = Path(__file__).resolve().parents[1] / "agents" / "trained"


def test_finetune_config_rules(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="iterations=0 must be a whole number >= 1"):
        ft.FinetuneConfig(iterations=0)
    with pytest.raises(ValueError, match="noise=-0.1 must be a number > 0"):
        ft.FinetuneConfig(noise=-0.1)
    with pytest.raises(ValueError, match="step=nan must be a number > 0"):
        ft.FinetuneConfig(step=float("nan"))
    f = tmp_path / "f.yml"
    f.write_text("Libration-v0:\n  iteration: 3\n")
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['iteration'\]"):
        ft.FinetuneConfig.from_yaml(f)
    assert ft.main([str(tmp_path), "--out", str(tmp_path / "o")]) == 2  # no model.zip there
    assert ft.FinetuneConfig.from_yaml(ft.DEFAULT_CONFIG) == ft.FinetuneConfig()


def test_finetune_refuses_the_test_suite_as_validation(tmp_path: Path) -> None:
    """0.4.0's first cut accepted FinetuneConfig(validation="standard")."""
    std = load_scenarios("standard")
    renamed = [dist.dataclasses.replace(s, name=f"x{i}") for i, s in enumerate(std[:5])]
    dump_scenarios(renamed, tmp_path / "copy.json")
    for spec in ("standard", str(tmp_path / "copy.json")):
        with pytest.raises(ValueError, match=r"finetune config: validation: .*the 'standard' "
                                             r"suite's scenarios \(content hash"):
            ft.FinetuneConfig(validation=spec)
    assert ft.FinetuneConfig(validation="validation").validation == "validation"


def test_tables_print_a_null_median_as_none() -> None:
    """0.4.0's first cut formatted a null validation median with :.3f (a TypeError)."""
    v = {"optimality_score": None, "median_damping_time_orbits": None, "tumbles": 3}
    table = ft.history_table({"sac": {"validation": [{"iteration": 0, "validation": v}],
                                      "selected_iteration": 5}})
    assert "none / none / 3" in table


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_output_layer_is_what_moves_the_action(algo: str) -> None:
    """get_flat/set_flat round-trip, and the layer they address is the actor's last one: a
    change of it changes the deterministic action, the rest of the network untouched."""
    import gymnasium as gym

    import gym_libration  # noqa: F401

    model = dist.new_model(algo, (16, 16), seed=0)
    layer = ft.output_layer(model)
    assert layer.out_features == 2
    w = ft.get_flat(layer)
    assert w.size == 2 * (16 + 1)
    others = {k: v.clone() for k, v in model.policy.state_dict().items()
              if not k.startswith(("actor.mu", "action_net"))}
    obs = np.array([gym.make("Libration-v0").reset(seed=s)[0] for s in range(5)])
    before = model.predict(obs, deterministic=True)[0]
    ft.set_flat(layer, w + 0.5)
    after = model.predict(obs, deterministic=True)[0]
    assert np.abs(after - before).max() > 1e-3
    ft.set_flat(layer, w)
    np.testing.assert_allclose(ft.get_flat(layer), w, atol=1e-7)
    np.testing.assert_allclose(model.predict(obs, deterministic=True)[0], before, atol=1e-6)
    for k, v in model.policy.state_dict().items():
        if k in others:
            assert (v == others[k]).all(), k


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_batched_variants_act_as_the_model_would(algo: str) -> None:
    """perturbed_actions' block g is what predict gives once the output layer is params[g]:
    so the batched ARS scores are the scores of the models it would save."""
    import gymnasium as gym

    import gym_libration  # noqa: F401

    model = dist.new_model(algo, (16, 16), seed=1)
    layer = ft.output_layer(model)
    w = ft.get_flat(layer)
    rng = np.random.default_rng(0)
    params = np.stack([w, w + rng.normal(0, 0.3, w.size), w + rng.normal(0, 3.0, w.size)])
    env = gym.make("Libration-v0", randomize="suite")
    obs = np.array([env.reset(seed=s)[0] for s in range(7)])
    got = ft.perturbed_actions(model, np.concatenate([obs] * 3), params).reshape(3, 7, 2)
    for g in range(3):
        ft.set_flat(layer, params[g])
        np.testing.assert_allclose(got[g], model.predict(obs, deterministic=True)[0], atol=1e-5)
    assert np.abs(got[2] - got[0]).max() > 1e-2  # the variants do differ


@pytest.mark.slow
def test_short_finetune_end_to_end(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The shipped SAC, fine-tuned for two iterations: the saved model is plain SB3, only
    its output layer differs from the source, and it is the best validation iterate; a step
    that wrecks the actor keeps the distilled one."""
    import yaml
    from stable_baselines3 import SAC

    monkeypatch.setenv("GYM_LIBRATION_CACHE", str(tmp_path / "cache"))
    # the shipped SAC, its distillation settings cut to 3 training draws (6 orbits: time to
    # settle, so that the perturbations' returns differ)
    src = tmp_path / "sac"
    shutil.copytree(TRAINED / "sac", src)
    cfg = yaml.safe_load((src / "config.yml").read_text())
    cfg["training"].update(n_scenarios=3, horizon=6)
    (src / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    # validation draws (the standard suite is refused as selection data)
    val = [s for s in load_scenarios("validation") if s.e == 0.0][:3]
    dump_scenarios(val, tmp_path / "val.json")
    bounds = {k: r.bound_orbits for k, r in shipped_records("validation").items()}
    (tmp_path / "bounds.json").write_text(json.dumps({s.name: bounds[s.name] for s in val}))
    kw = dict(directions=2, batch=3, eval_every=1, validation=str(tmp_path / "val.json"),
              validation_bounds=str(tmp_path / "bounds.json"))
    rec = ft.finetune(src, tmp_path / "ft", ft.FinetuneConfig(iterations=2, **kw),
                      progress=False, log=lambda *_: None)
    assert [c["iteration"] for c in rec["validation"]] == [0, 1, 2]
    assert len(rec["history"]) == 2 and rec["teacher_scenarios"] >= 1
    scores = [c["validation"]["optimality_score"] for c in rec["validation"]]
    assert rec["selected_iteration"] == int(np.argmax(scores))
    a = SAC.load(src / "model.zip", device="cpu").policy.state_dict()
    b = SAC.load(tmp_path / "ft" / "model.zip", device="cpu").policy.state_dict()
    assert all((a[k] == b[k]).all() for k in a if not k.startswith("actor.mu"))
    pol = make_policy(f"sb3:{tmp_path / 'ft'}")
    assert pol.config["pure"] is True and pol.config["finetune"]["iterations"] == 2
    ev = json.loads((tmp_path / "ft" / "evaluation.json").read_text())
    # the saved models, loaded and evaluated again, score what the record says they scored
    from gym_libration.benchmark.evaluation import evaluate

    b = json.loads((tmp_path / "bounds.json").read_text())
    assert evaluate(pol, val, bounds=b)["summary"] == ev["validation"] \
        == rec["validation"][rec["selected_iteration"]]["validation"]
    assert evaluate(make_policy(f"sb3:{src}"), val, bounds=b)["summary"] \
        == ev["distilled_validation"] == rec["validation"][0]["validation"]
    # a step so large that the actor saturates: validation says no, the distilled actor stays
    wreck = ft.finetune(src, tmp_path / "wreck", ft.FinetuneConfig(iterations=1, step=1e4,
                                                                    **kw),
                        progress=False, log=lambda *_: None)
    s0, s1 = (c["validation"]["optimality_score"] for c in wreck["validation"])
    assert wreck["history"][0]["batch_return_std"] > 0  # a step was taken
    assert s1 < s0 and wreck["selected_iteration"] == 0
    c = SAC.load(tmp_path / "wreck" / "model.zip", device="cpu").policy.state_dict()
    assert all((a[k] == c[k]).all() for k in a)


def test_results_fine_tuning_table_is_the_shipped_record() -> None:
    """docs/RESULTS.md's fine-tuning table is the shipped agents' finetune.json rendered, and
    each shipped model's config names the iterate it is."""
    import yaml

    records = {a: json.loads((TRAINED / a / "finetune.json").read_text()) for a in ("ppo", "sac")}
    doc = (TRAINED.parents[1] / "docs" / "RESULTS.md").read_text()
    block = doc.split("<!-- finetune-history -->", 1)[1].split("<!-- /finetune-history -->")[0]
    assert block.strip() == ft.history_table(records)
    for a, rec in records.items():
        cfg = yaml.safe_load((TRAINED / a / "config.yml").read_text())
        assert cfg["finetune"]["selected_iteration"] == rec["selected_iteration"]
        assert cfg["pure"] is True and "ARS fine-tuning" in cfg["training"]["method"]


def test_results_fine_tuning_seeds_table_is_the_recorded_runs() -> None:
    """docs/RESULTS.md's ARS-seed table is the shipped runs' and docs/agents/finetune_seeds/'s
    finetune.json records rendered (one update budget for all)."""
    seeds = TRAINED.parents[1] / "docs" / "agents" / "finetune_seeds"
    records = {a: [json.loads((TRAINED / a / "finetune.json").read_text())]
               + [json.loads(f.read_text()) for f in sorted(seeds.glob(f"{a}-seed*.json"))]
               for a in ("ppo", "sac")}
    assert all(len(r) >= 2 for r in records.values())
    updates = min(r["config"]["iterations"] for rs in records.values() for r in rs)
    doc = (TRAINED.parents[1] / "docs" / "RESULTS.md").read_text()
    block = doc.split("<!-- finetune-seeds -->", 1)[1].split("<!-- /finetune-seeds -->")[0]
    assert block.strip() == ft.seeds_table(records, updates)
    for rs in records.values():
        assert len({r["config"]["seed"] for r in rs}) == len(rs)  # distinct seeds
        assert {r["source"] for r in rs} == {rs[0]["source"]}  # one distilled actor


def test_results_proxy_note_holds_the_teacher_quality_record() -> None:
    """docs/RESULTS.md says how far the ARS target (hold="none" entry times) is from the
    judged bounds (hold="best" replays), estimated from docs/agents/teacher_quality.json: the
    range it quotes is that of the whole-sequence rows."""
    root = TRAINED.parents[1]
    doc = (root / "docs" / "RESULTS.md").read_text()
    quoted = doc.split("<!-- proxy-gap -->", 1)[1].split("<!-- /proxy-gap -->", 1)[0]
    lo, hi = (float(x) for x in quoted.split(" to "))
    rows = json.loads((root / "docs" / "agents" / "teacher_quality.json").read_text())["rows"]
    whole = [r["optimality_score"] for r in rows
             if r["teacher"].startswith("optimizer's whole sequence")]
    assert len(whole) == 3 and lo <= round(min(whole), 3) and round(max(whole), 3) <= hi
    assert hi - lo <= 0.005 and "is a proxy" in doc
