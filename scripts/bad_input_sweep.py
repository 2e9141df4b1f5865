"""Feed bad inputs to the API, the CLI and the files, as a new user would, and count the answers.

Every case is an input that must not give an answer without a word: a clear error (an
exception of the project's user errors, ``ValueError``, ``OSError``, ``ImportError``, naming the
field, the file or the rule; on the command line exit status 2 and one line
``libration CMD: error: ...``), a warning, or a result that says why it is incomplete (an
optimality score of null with its reason). Anything else is counted: ``silent`` (an answer,
no word), ``unclear`` (an error that does not name what was wrong) or ``crash`` (another
exception: a bug).

    python scripts/bad_input_sweep.py [--list] [--json FILE]

Exit status 0 when every case gets a clear answer, 1 otherwise. The cases are small (one
2-orbit scenario) so the sweep runs in about a minute on one core.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import traceback
import warnings
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from gym_libration.inputs import parse_once

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # agents/

#: The user errors a clear answer may raise (the CLI's USER_ERRORS, and ImportError).
CLEAR = (ValueError, OSError, ImportError)

Case = tuple[str, str, Callable[[], Any], str]  # (area, label, thunk, kind:fragment)


def _tmp() -> Path:
    d = Path(tempfile.mkdtemp(prefix="bad_input_sweep_"))
    (d / "binary.json").write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    (d / "empty.yml").write_text("")
    (d / "nan_bounds.json").write_text('{"tiny": NaN}')
    (d / "sub").mkdir()
    return d


def cases(tmp: Path) -> list[Case]:
    import gymnasium as gym

    import gym_libration  # noqa: F401 (registers the envs)
    from gym_libration import LibrationParams, simulate
    from gym_libration.benchmark.callables import CallablePolicy
    from gym_libration.benchmark.evaluation import evaluate, rollout
    from gym_libration.benchmark.policies import make_policy
    from gym_libration.suites.bounds import DEFAULT_SETTINGS, bounds_json, read_bounds
    from gym_libration.suites.scenarios import Scenario, dump_scenarios, load_scenarios

    tiny = [Scenario(name="tiny", e=0.0, dpsi0=1.0, dphi0=-1.0, orbits=2)]
    tiny_file = tmp / "tiny.json"
    dump_scenarios(tiny, tiny_file)
    std2 = load_scenarios("standard")[3:5]
    std2_file = tmp / "std2.json"
    dump_scenarios(std2, std2_file)
    b1 = tmp / "b_step1.json"
    from gym_libration.suites.bounds import shipped_records

    recs = {k: v for k, v in shipped_records("standard").items() if k in {s.name for s in std2}}
    b1.write_text(bounds_json(recs, {"step_deg": 1.0}))
    bad_settings = tmp / "b_bad_settings.json"
    bad_settings.write_text(json.dumps({"_settings": {**DEFAULT_SETTINGS, "step_deg": "3"}}))
    short_settings = tmp / "b_short_settings.json"
    short_settings.write_text(json.dumps({"_settings": {"step_deg": 3.0}}))
    bad_status = tmp / "b_bad_status.json"
    bad_status.write_text(json.dumps({"tiny": {"bound_orbits": 1.0, "source": "optimizer",
                                               "status": "great"}}))
    std_copy = tmp / "std_copy.json"
    dump_scenarios([Scenario(**{**s.to_dict(), "name": f"r{i}"})
                    for i, s in enumerate(load_scenarios("standard"))], std_copy)
    std_file = ROOT / "gym_libration" / "data" / "standard.json"

    def ev(**kw: Any) -> Callable[[], Any]:
        return lambda: evaluate("none", tiny, **kw)

    def env_reset(options: Any) -> Callable[[], Any]:
        return lambda: gym.make("Libration-v0").unwrapped.reset(seed=0, options=options)

    def env_step(action: Any) -> Callable[[], Any]:
        def run() -> Any:
            env = gym.make("Libration-v0").unwrapped
            env.reset(seed=0)
            with warnings.catch_warnings():
                warnings.simplefilter("error", np.exceptions.ComplexWarning)
                return env.step(action)
        return run

    def vec_step(action: Any) -> Callable[[], Any]:
        def run() -> Any:
            venv = gym.make_vec("Libration-v0", num_envs=2, vectorization_mode="vector_entry_point")
            venv.reset(seed=0)
            return venv.step(action)
        return run

    def after_tumble() -> Any:
        env = gym.make("Libration-v0", tau_max=0.0).unwrapped
        env.reset(seed=0, options={"state": [0.0, 5.0, 0.0, 5.0]})
        for _ in range(400):
            if env.step([0.0, 0.0])[2]:
                break
        return env.step([0.0, 0.0])

    def cb(fn: Callable[[np.ndarray], Any]) -> Callable[[], Any]:
        return lambda: evaluate(fn, tiny)

    def imp(name: str) -> Callable[[], Any]:
        import importlib

        return lambda: importlib.import_module(name)

    def sim(**kw: Any) -> Callable[[], Any]:
        args = {"params": LibrationParams(), "initial_state": [0, 1, 0, 0], "orbits": 1}
        args.update(kw)
        return lambda: simulate(**args)

    def distill_cfg(**kw: Any) -> Callable[[], Any]:
        from agents.distillation.teacher import DistillConfig

        return lambda: DistillConfig(**kw)

    def finetune_cfg(**kw: Any) -> Callable[[], Any]:
        from agents.distillation.finetune import FinetuneConfig

        return lambda: FinetuneConfig(**kw)

    def resume() -> Any:
        from agents.distillation import distill as dist

        out = tmp / "distill_run"
        out.mkdir(exist_ok=True)
        cfg = dist.DistillConfig(n_scenarios=2, epochs=2)
        (out / "distill.json").write_text(json.dumps(
            {"config": dist._plain(dist.dataclasses.asdict(cfg)), "rounds": []}))
        return dist.check_resume(out, dist.dataclasses.replace(cfg, epochs=3))

    def fold_no_norm() -> Any:
        from agents.common.fold import main

        with contextlib.redirect_stderr(io.StringIO()) as err:
            rc = main([str(ROOT / "agents/trained/ppo"), "--out", str(tmp / "folded")])
        if rc == 2 and "fold: error:" in err.getvalue():
            raise ValueError(err.getvalue().strip())
        return rc

    def fold_neg_std() -> Any:
        from agents.common.fold import fold_normalization
        from agents.distillation.distill import new_model
        from gym_libration.observation import OBS_DIM

        return fold_normalization(new_model("ppo", (8,), 0), np.zeros(OBS_DIM), -np.ones(OBS_DIM))

    ppo = ROOT / "agents" / "trained" / "ppo"
    c: list[Case] = []
    add = lambda area, label, thunk, expect: c.append((area, label, thunk, expect))  # noqa: E731

    # -- evaluate / rollout keywords ------------------------------------------------------------
    for kw, frag in [({"K": 0.5}, "'K'"), ({"e": 0.5}, "'e'"), ({"B_fp": 1.0}, "'B_fp'"),
                     ({"n": -5.0}, "'n'"), ({"perigee_alt_km": 400.0}, "'perigee_alt_km'"),
                     ({"tau_max": 0.0}, "'tau_max'"), ({"tau1_max": 1.0}, "'tau_max'"),
                     ({"tau2_max": 1.0}, "'tau_max'"), ({"disturbance": 0.5}, "initial state"),
                     ({"episode_orbits": 1}, "'orbits'"), ({"max_episode_steps": 10}, "'orbits'"),
                     ({"randomize": True}, "fixed case"), ({"autoreset_mode": "same_step"},
                                                           "one episode"),
                     ({"params": [LibrationParams()]}, "'K'"), ({"lift": "sine"}, "unknown"),
                     ({"step_deg": "3"}, "step_deg"), ({"step_deg": 7.0}, "divide 360"),
                     ({"step_deg": 0}, "step_deg"), ({"lift_curve": "cubic"}, "lift_curve"),
                     ({"lift_curve": 1}, "lift_curve"), ({"band_tol": 0}, "band_tol"),
                     ({"band_tol": "0.1"}, "band_tol"), ({"band_rate_tol": -1.0}, "band_rate_tol"),
                     ({"horizon_orbits": 1}, "horizon_orbits"),
                     ({"horizon_orbits": 2.5}, "horizon_orbits"),
                     ({"tumble_penalty": -1.0}, "tumble_penalty"),
                     ({"reward": "max"}, "reward")]:
        add("api", f"evaluate(none, tiny, {kw})", ev(**kw), "raises:" + frag)
    add("api", "rollout(none, tiny, shaping_gamma=2)", lambda: rollout("none", tiny, shaping_gamma=2),
        "raises:shaping_gamma")
    # -- bounds that do not fit ---------------------------------------------------------------
    add("api", "bounds naming no scenario", ev(bounds={"nope": 1.0}), "raises:'nope'")
    add("api", "negative bound", ev(bounds={"tiny": -1.0}), "raises:'tiny'")
    add("api", "string bound", ev(bounds={"tiny": "1"}), "raises:'tiny'")
    for kw in ({"step_deg": 1.0}, {"lift_curve": "sine"}, {"band_tol": 0.05},
               {"horizon_orbits": 12}):
        add("api", f"shipped bounds, other settings {kw}",
            lambda kw=kw: evaluate("tuned-pd", std2, **kw), "reason:" + next(iter(kw)))
    # -- scenarios ------------------------------------------------------------------------------
    for arg, frag in [({"name": "x"}, "got dict"), (3, "got int"), ([tiny[0], 3], "entry 1"),
                      ([], "no scenarios"), ("no_such_suite", "not found"),
                      (tmp / "sub", "is a directory"), (tmp / "binary.json", "UTF-8"),
                      ("", "is empty"), (b"standard", "got bytes")]:
        add("api", f"evaluate(none, {arg!r:.40})", lambda a=arg: evaluate("none", a),
            "raises:" + frag)
    for entry, frag in [({"name": "a", "K": "0.9"}, "'K'"), ({"name": "a", "orbits": 2.5},
                                                              "'orbits'"),
                        ({"name": "a", "bogus": 1}, "bogus"), ({"K": 0.5}, "'name'"),
                        ({"name": "a", "psi0": "equal"}, "'psi0'"),
                        ({"name": "a", "psi0": 2.0}, "'psi0'"),
                        ({"name": "a", "dpsi0": True}, "'dpsi0'"),
                        ({"name": "a", "e": 1.0}, "'e'"), ({"name": "", "e": 0.0}, "'name'"),
                        ({"name": "a", "theta0": float("nan")}, "'theta0'")]:
        add("files", f"scenario entry {entry}", lambda e=entry: evaluate("none", [e]),
            "raises:" + frag)
    add("files", "duplicate scenario names",
        lambda: evaluate("none", [{"name": "a"}, {"name": "a"}]), "raises:duplicate")
    # -- policies and SPECs ---------------------------------------------------------------------
    for spec, frag in [("pd:kp1=0.5", "missing gain"), ("pd:kp1=0.5,kp1=0.7,kd1=1,kp2=0,kd2=1",
                                                        "given twice"),
                       ("proportional", "missing gain"), ("proportional:mu1=1,mu2=1,mu3=1", "mu3"),
                       ("tracking-pd:kp1=1,kd1=1,kp2=1,kd2=inf", "kd2"),
                       ("pd:kp1=1,kd1=1,kp2=1,kd2=-1", "kd2"), ("none:x", "no argument"),
                       ("tuned-pd:1", "no argument"), ("sb3:", "path"),
                       ("sb3:/no/such/model.zip", "not found"),
                       (f"sb3:{ppo},config={tmp / 'empty.yml'}", "is empty"),
                       (f"sb3:{ppo},algo=dqn", "dqn"), (f"sb3:{ppo},bogus=1", "bogus"),
                       ("nosuch", "unknown policy"), ("   ", "non-empty"),
                       ("pd:kp1=x,kd1=1,kp2=1,kd2=1", "kp1")]:
        add("api", f"make_policy({spec!r:.50})", lambda s=spec: make_policy(s), "raises:" + frag)
    add("api", "make_policy(3)", lambda: make_policy(3), "raises:SPEC")
    # -- callables ------------------------------------------------------------------------------
    for label, fn, frag in [
            ("(action, state) tuple", lambda o: (np.zeros((len(o), 2)), None), "(action, state)"),
            ("string actions", lambda o: np.full((len(o), 2), "0.1"), "strings"),
            ("complex actions", lambda o: np.full((len(o), 2), 0.1 + 1j), "complex"),
            ("boolean actions", lambda o: np.ones((len(o), 2), dtype=bool), "booleans"),
            ("NaN actions", lambda o: np.full((len(o), 2), np.nan), "non-finite"),
            ("wrong shape", lambda o: np.zeros((len(o), 3)), "shape"),
            ("None", lambda o: None, "actions")]:
        add("api", f"callable returning {label}", cb(fn), "raises:" + frag)
    add("api", "CallablePolicy('x')", lambda: evaluate("not a spec", tiny), "raises:unknown")
    add("api", "CallablePolicy(batched='yes')", lambda: CallablePolicy(len, batched="yes"),
        "raises:batched")
    # -- the environment ------------------------------------------------------------------------
    for opt, frag in [({"state": ["0", "1", "0", "1"]}, "'state'"),
                      ({"state": "equilibrium"}, "'state'"),
                      ({"state": [True, False, False, True]}, "'state'"),
                      ({"state": [0, 1j, 0, 0]}, "'state'"), ({"state": [0, 1, 0]}, "'state'"),
                      ({"state": [2.0, 0, 0, 0]}, "'state'"),
                      ({"state": [0, np.inf, 0, 0]}, "'state'"), ({"theta0": "0"}, "theta0"),
                      ([1, 2], "reset options"), ({"bogus": 1}, "bogus"),
                      ({"params": "K=0.5"}, "'params'"), ({"params": {"Kk": 0.5}}, "Kk")]:
        add("api", f"reset(options={opt!r:.45})", env_reset(opt), "raises:" + frag)
    for a, frag in [(["0.1", "0.2"], "action"), ([True, False], "action"),
                    ([0.1 + 1j, 0.2], "action"), ([np.nan, 0.0], "action"), ([0.1], "action"),
                    ([0, True], "action"), ("ab", "action")]:
        add("api", f"step({a!r})", env_step(a), "raises:" + frag)
    add("api", "vector step strings", vec_step([["0", "0"], ["0", "0"]]), "raises:actions")
    add("api", "vector step bools", vec_step(np.ones((2, 2), dtype=bool)), "raises:actions")
    add("api", "step after a tumble", after_tumble, "warns:terminated = True")
    for kw, frag in [({"K": "0.9"}, "K"), ({"step_deg": 7.0}, "divide 360"),
                     ({"randomize": {"K": (1, 0.5)}}, "randomize"), ({"reward": "max"}, "reward"),
                     ({"tau_max": -1}, "tau_max"), ({"episode_orbits": 0}, "episode_orbits")]:
        add("api", f"gym.make({kw})", lambda kw=kw: gym.make("Libration-v0", **kw),
            "raises:" + frag)
    # -- parameters and simulate ----------------------------------------------------------------
    for kw, frag in [({"K": 0}, "K"), ({"C1": -1.0}, "C1"), ({"lift_curve": "cubic"}, "lift_curve"),
                     ({"K": True}, "K"), ({"e": float("nan")}, "e"), ({"C1": "0.2"}, "C1")]:
        add("api", f"LibrationParams({kw})", lambda kw=kw: LibrationParams(**kw), "raises:" + frag)
    add("api", "params.replace(Kk=1)", lambda: LibrationParams().replace(Kk=1), "raises:Kk")
    for kw, frag in [({"step_deg": "3"}, "step_deg"), ({"orbits": "1"}, "orbits"),
                     ({"initial_state": ["0", "1", "0", "0"]}, "initial_state"),
                     ({"initial_state": [0, True, 0, 0]}, "initial_state"),
                     ({"orbits": 0.001}, "whole number"), ({"controller": "pid"}, "controller"),
                     ({"theta0": ["0"]}, "theta0"), ({"method": "euler"}, "method")]:
        add("api", f"simulate({kw})", sim(**kw), "raises:" + frag)
    # -- the removed paths ----------------------------------------------------------------------
    for old, new in [("gym_libration.scenarios", "gym_libration.suites.scenarios"),
                     ("gym_libration.optimal.solver", "gym_libration.benchmark.optimal"),
                     ("gym_libration.envs.defaults", "gym_libration.defaults"),
                     ("gym_libration.stability", "gym_libration.analysis.stability")]:
        add("api", f"import {old}", imp(old), "raises:" + new)
    # -- agents ---------------------------------------------------------------------------------
    add("agents", "DistillConfig(validation='standard')", distill_cfg(validation="standard"),
        "raises:'standard' suite")
    add("agents", "DistillConfig(validation=<standard.json>)",
        distill_cfg(validation=str(std_file)), "raises:'standard' suite")
    add("agents", "DistillConfig(validation=<renamed copy>)",
        distill_cfg(validation=str(std_copy)), "raises:'standard' suite")
    add("agents", "FinetuneConfig(validation='standard')", finetune_cfg(validation="standard"),
        "raises:'standard' suite")
    add("agents", "FinetuneConfig(validation=<renamed copy>)",
        finetune_cfg(validation=str(std_copy)), "raises:'standard' suite")
    add("agents", "tune_baselines on standard.json", lambda: __import__(
        "agents.baselines.tune", fromlist=["x"]).resolve_scenarios(str(std_file)),
        "raises:'standard' suite")
    add("agents", "DistillConfig(epochs=0)", distill_cfg(epochs=0), "raises:epochs")
    add("agents", "DistillConfig(hidden=())", distill_cfg(hidden=()), "raises:hidden")
    add("agents", "distill resume with other epochs", resume, "raises:epochs=2")
    add("agents", "python -m agents.common.fold on a run without VecNormalize", fold_no_norm,
        "raises:no observation normalisation")
    add("agents", "fold_normalization(std < 0)", fold_neg_std, "raises:std >= 0")
    # -- bounds files ---------------------------------------------------------------------------
    for f, frag in [(tmp / "binary.json", "UTF-8"), (tmp / "sub", "is a directory"),
                    ("", "is empty"), (tmp / "nan_bounds.json", "finite"),
                    (bad_settings, "step_deg"), (short_settings, "missing required key"),
                    (bad_status, "status"), (tmp / "none.json", "not found")]:
        add("files", f"read_bounds({str(f)[-30:]!r})", lambda f=f: read_bounds(f, tiny),
            "raises:" + frag)
    # -- the command line -----------------------------------------------------------------------
    tf, sf = str(tiny_file), str(std2_file)
    for argv, frag in [
            (["demo", "--out", ""], "--out '' is empty"),
            (["evaluate", "--policy", "none", "--scenarios", tf, "--plot", ""], "--plot"),
            (["simulate", "--csv", ""], "--csv"),
            (["evaluate", "--policy", "none", "--scenarios", tf, "--bounds", ""], "is empty"),
            (["evaluate", "--policy", "none", "--scenarios", ""], "is empty"),
            (["evaluate", "--policy", "none", "--scenarios", str(tmp / "sub")], "directory"),
            (["evaluate", "--policy", "none", "--scenarios", str(tmp / "binary.json")], "UTF-8"),
            (["evaluate", "--policy", "none", "--scenarios", tf, "--bounds", str(tmp / "sub")],
             "directory"),
            (["evaluate", "--policy", "none", "--scenarios", tf, "--bounds",
              str(tmp / "binary.json")], "UTF-8"),
            (["evaluate", "--policy", "pd:kp1=1", "--scenarios", tf], "missing gain"),
            (["evaluate", "--policy", "pd:kp1=1,kp1=2,kd1=1,kp2=1,kd2=1", "--scenarios", tf],
             "given twice"),
            (["evaluate", "--policy", f"sb3:{ppo},config={tmp / 'empty.yml'}", "--scenarios", tf],
             "is empty"),
            (["evaluate", "--policy", "none", "--scenarios", tf, "--horizon", "1"], "horizon"),
            (["evaluate", "--policy", "none", "--scenarios", str(std_copy), "--bounds",
              str(bad_settings)], "step_deg"),
            (["stability-map", "--png", ""], "--png"), (["stability-map", "--npz", ""], "--npz"),
            (["bounds", "--out", ""], "--out"),
            (["simulate", "--step-deg", "7"], "step"),
            (["evaluate", "--policy", "none", "--scenarios", tf, "--bounds",
              str(tmp / "nan_bounds.json")], "finite")]:
        add("cli", "libration " + " ".join(a if a else "''" for a in argv)[:70],
            lambda a=argv: _cli(a), "cli:" + frag)
    add("cli", "libration evaluate --bounds <file for step_deg=1> (default 3 deg)",
        lambda: _cli(["evaluate", "--policy", "tuned-pd", "--scenarios", sf, "--bounds",
                      str(b1), "--no-progress"], ok=True),
        "stdout:no optimality score: the bounds were computed for other settings")
    # -- issue 31: the typed boundary (one case per class; tests/test_typed_boundary.py holds
    # each class as a property) --------------------------------------------------------------
    dup_sc = tmp / "dup_scenario.json"
    dup_sc.write_text('[{"name": "tiny", "e": 0.0, "orbits": 2, "e": 0.5}]')
    dup_b = tmp / "dup_bounds.json"
    dup_b.write_text('{"tiny": 0.5, "tiny": 1.0}')
    far_b = tmp / "far_bounds.json"
    far_b.write_text('{"tiny": 1e308}')

    def transposed() -> Any:
        class Transposed:
            def predict(self, obs: Any, state: Any = None, episode_start: Any = None,
                        deterministic: bool = True) -> Any:
                return np.zeros((2, len(obs))), state
        two = [Scenario(name=f"t{i}", e=0.0, dpsi0=1.0, orbits=2) for i in range(3)]
        return evaluate(Transposed(), two)

    def time_limit() -> Any:
        return gym.make("Libration-v0", score_suite="standard", max_episode_steps=100).reset()

    def vec_reset(seed: Any) -> Callable[[], Any]:
        return lambda: gym.make_vec("Libration-v0", num_envs=2,
                                    vectorization_mode="vector_entry_point").reset(seed=seed)

    for kw, frag in [({"score_suite": "standard", "K": 0.5}, "['K']"),
                     ({"score_suite": "standard", "episode_orbits": 2}, "episode_orbits"),
                     ({"randomize": "suite", "disturbance": 0.5}, "disturbance"),
                     ({"K": 10**400}, "K"), ({"step_deg": 1e-9}, "lower limit 0.01")]:
        add("api", f"gym.make({str(kw)[:50]})", lambda kw=kw: gym.make("Libration-v0", **kw),
            "raises:" + frag)
    add("api", "score_suite with a TimeLimit of 100 steps", time_limit,
        "raises:max_episode_steps=100")
    add("api", "gym.make_vec(num_envs=10**12)", lambda: gym.make_vec(
        "Libration-v0", num_envs=10**12, vectorization_mode="vector_entry_point"),
        "raises:num_envs")
    add("api", "reset(seed=1.7)", lambda: gym.make("Libration-v0").reset(seed=1.7),
        "raises:seed")
    add("api", "vector reset(seed=[1.7, 2.2])", vec_reset([1.7, 2.2]), "raises:seed[0]")
    add("api", "vector reset(seed='01')", vec_reset("01"), "raises:seed")
    add("api", "step(masked array)", env_step(np.ma.array([0.1, 0.2], mask=[False, True])),
        "raises:masked")
    add("api", "predict returning a (2, N) batch", transposed, "raises:(3, 2)")
    for kw, frag in [({"horizon_orbits": "10"}, "horizon_orbits"), ({"progress": 3}, "progress"),
                     ({"bounds": [1.0]}, "bounds"), ({"bounds_settings": {"stepdeg": 3}},
                                                     "stepdeg"),
                     ({"bounds": {"tiny": 1e308}}, "horizon")]:
        add("api", f"evaluate(none, tiny, {kw})", ev(**kw), "raises:" + frag)
    add("files", "scenario file with a key twice", lambda: load_scenarios(dup_sc),
        "raises:given twice")
    add("files", "bounds file with a name twice", lambda: read_bounds(dup_b, tiny),
        "raises:given twice")
    add("files", "bounds file with a bound of 1e308 orbits", lambda: read_bounds(far_b, tiny),
        "raises:horizon")
    add("api", "make_policy(sb3:...,config=A,config=B)", lambda: make_policy(
        f"sb3:{ppo},config=none,config={ppo / 'config.yml'}"), "raises:given twice")
    for argv, frag in [(["simulate", "--theta0", "1e17"], "theta0"),
                       (["simulate", "--dpsi0", "1e300"], "dpsi0"),
                       (["periodic", "--e", "0.01", "--step-deg", "1e-9"], "step_deg"),
                       (["stability-map", "--workers", "-2"], "--workers"),
                       (["stability-map", "--workers", "2"], "--workers"),
                       (["demo", "--out", str(tmp / "demo"), "--no-agents", "--agents",
                         str(tmp)], "--no-agents")]:
        add("cli", "libration " + " ".join(argv)[:70], lambda a=argv: _cli(a), "cli:" + frag)
    return c


def _cli(argv: list[str], ok: bool = False) -> tuple[int, str, str]:
    from gym_libration.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse
            rc = exc.code if isinstance(exc.code, int) else 2
    return rc, out.getvalue(), err.getvalue()


def judge(thunk: Callable[[], Any], expect: str) -> tuple[str, str]:
    """``(verdict, detail)``: verdict ``clear``, ``unclear``, ``silent`` or ``crash``."""
    kind, _, frag = expect.partition(":")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            value = thunk()
        except CLEAR as exc:
            msg = str(exc)
            if kind != "raises":
                return "silent" if kind == "warns" else "crash", f"{type(exc).__name__}: {msg}"
            return ("clear" if msg and frag in msg else "unclear"), f"{type(exc).__name__}: {msg}"
        except Exception as exc:  # noqa: BLE001 (a bug: reported, the sweep goes on)
            tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
            return "crash", tb
    if kind == "warns":
        hit = [str(w.message) for w in caught if frag in str(w.message)]
        return ("clear", hit[0]) if hit else ("silent", "no warning")
    if kind == "reason":
        reason = value["summary"].get("optimality_score_reason")
        good = (value["summary"]["optimality_score"] is None and reason and frag in reason)
        return ("clear", reason) if good else ("silent", f"score {value['summary']}")
    if kind == "cli":
        rc, out, err = value
        lines = err.strip().splitlines()
        if rc == 0:
            return "silent", f"exit 0: {out.strip()[-120:]}"
        if rc == 2 and lines and lines[-1].startswith("libration ") and ": error:" in lines[-1]:
            return ("clear" if frag in lines[-1] else "unclear"), lines[-1]
        return "crash", f"exit {rc}: {err.strip()[-200:]}"
    if kind == "stdout":
        rc, out, err = value
        return ("clear", frag) if rc == 0 and frag in out else ("silent", out.strip()[-200:])
    return "silent", f"returned {str(value)[:120]}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--list", action="store_true", help="print every case and its answer")
    ap.add_argument("--json", metavar="FILE", help="write the cases and verdicts as JSON")
    args = parse_once(ap, argv)
    from gym_libration.envs.vector import passive_openmp_wait

    passive_openmp_wait()
    import shutil

    tmp = _tmp()
    results = []
    try:
        for area, label, thunk, expect in cases(tmp):
            verdict, detail = judge(thunk, expect)
            results.append({"area": area, "case": label, "verdict": verdict, "answer": detail})
            if args.list or verdict != "clear":
                print(f"[{verdict:7s}] {area:6s} {label}\n          {detail[:160]}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    counts = Counter(r["verdict"] for r in results)
    by_area = Counter(r["area"] for r in results)
    print(f"{len(results)} bad inputs ({', '.join(f'{a} {n}' for a, n in sorted(by_area.items()))})"
          f": clear {counts['clear']}, silent {counts['silent']}, unclear {counts['unclear']}, "
          f"crash {counts['crash']}")
    if args.json:
        Path(args.json).write_text(json.dumps({"counts": dict(counts), "cases": results},
                                              indent=1))
    return 0 if counts["clear"] == len(results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
