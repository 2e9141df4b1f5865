"""Issue 31: every entry point either answers right or refuses with the package's error type
(:class:`gym_libration.checks.InputError`) naming the field, for values of every kind: NaN,
±inf, integers too large for a float, strings, bools, numpy scalars, masked arrays, wrong
shapes, duplicate and unknown keys. Property-based (Hypothesis, the ``ci`` profile of
``conftest.py``: derandomized, bounded), one property per class of the issue:

* settings dropped without a word (``score_suite`` with an env keyword, a ``TimeLimit``
  shorter than a scored episode, ``randomize="suite"`` with ``disturbance``, flags that
  contradict each other): :func:`test_score_suite_refuses_every_keyword_it_would_drop`,
  :func:`test_a_time_limit_shorter_than_the_scored_episode_is_refused`,
  :func:`test_randomize_suite_refuses_a_disturbance`, :func:`test_cli_flags_that_would_be_ignored`,
  :func:`test_sb3_spec_options_are_given_once`;
* duplicate keys in JSON: :func:`test_scenario_files`, :func:`test_bounds_files`;
* values of the wrong kind, coerced: :func:`test_env_keywords`, :func:`test_single_env_seeds`,
  :func:`test_vector_env_seeds`, :func:`test_reset_options`, :func:`test_actions`,
  :func:`test_evaluate_arguments`, :func:`test_a_policy_batch_of_another_shape_is_refused`;
* valid numbers that mean nothing: :func:`test_bounds_files` (a bound beyond the horizon),
  :func:`test_simulate_flags`;
* crashes instead of errors: every property (any exception but InputError fails it), and the
  resource limits :func:`test_resource_limits_name_the_limit`,
  :func:`test_num_envs_has_an_upper_limit`, :func:`test_the_samples_a_call_allocates_are_bounded`;
* nothing lost: :func:`test_a_refused_file_writes_no_output` (and the CLI properties above);
* misleading output: :func:`test_demo_films_the_best_policy_without_bounds`.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import numbers
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.checks import InputError
from gym_libration.cli import main
from gym_libration.inputs import MAX_NUM_ENVS, MAX_SAMPLES, MIN_STEP_DEG
from gym_libration.suites.bounds import DEFAULT_SETTINGS, parse_bounds, read_bounds
from gym_libration.suites.scenarios import Scenario, as_scenarios, load_scenarios

TINY = [Scenario(name="tiny", e=0.0, dpsi0=1.0, dphi0=-1.0, orbits=2)]

# -- values of every kind -------------------------------------------------------------------------
HUGE = st.sampled_from([10**400, -10**400, 2**1100, 10**309])
NUMPY = st.sampled_from([np.float32(0.5), np.float64(np.nan), np.float32(np.inf), np.int64(1),
                         np.bool_(True), np.float16(0.25), np.uint8(3), np.int32(-2)])
MASKED = st.sampled_from([np.ma.array([0.1, 0.2], mask=[False, True]),
                          np.ma.array([0.3, 0.1], mask=[True, True])])
JUNK = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                 HUGE, st.text(max_size=4), st.booleans(), NUMPY, st.none(), MASKED,
                 st.lists(st.floats(-1, 1), max_size=3),
                 st.dictionaries(st.text(max_size=2), st.integers(), max_size=2))


class _Floaty:
    """Not a number, though ``float()`` takes it."""

    def __float__(self) -> float:
        return 0.5


#: Objects a float() takes that are no real numbers by the package's rule: 0-d arrays (of a
#: number, a string, a bool) and an object with ``__float__`` (pydantic's strict float took each).
ODD = st.sampled_from([np.array(0.5), np.array("3"), np.array(True), np.array(2), _Floaty()])
#: What a JSON file can hold in a number's place.
JSON_JUNK = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                      HUGE, st.text(max_size=4), st.booleans(), st.none(),
                      st.lists(st.integers(0, 3), max_size=2))


def real(v: object) -> float | None:
    """``float(v)`` when ``v`` is a finite real number by the package's rule (``int``,
    ``float``, a numpy real; not ``bool``), else None."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


def outcome(fn, *names: str):
    """``fn()``'s value, or None when it raised :class:`InputError` naming every one of
    ``names``; any other exception (a crash) propagates and fails the property."""
    try:
        return fn()
    except InputError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg, msg
        assert all(n in msg for n in names), (names, msg)
        return None


# -- the environment ------------------------------------------------------------------------------
#: Numeric env keywords and where the env keeps the value it was given.
KEPT = {"K": lambda env: env.config.params.K, "e": lambda env: env.config.params.e,
        "B_fp": lambda env: env.config.params.B_fp, "n": lambda env: env.config.params.n,
        "perigee_alt_km": lambda env: env.config.params.perigee_alt_km,
        "tau_max": lambda env: env.config.params.tau1_max,
        "disturbance": lambda env: env.config.disturbance,
        "step_deg": lambda env: env.config.step_deg,
        "tumble_penalty": None, "shaping_weight": None, "shaping_gamma": None,
        "shaping_cap": None, "shaping_knee": None, "band_tol": None, "band_rate_tol": None,
        "action_cost": None, "w_angle": None, "w_rate": None, "huber_delta": None, "episode_orbits": None}


@given(name=st.sampled_from(sorted(KEPT)), value=st.one_of(JUNK, ODD))
def test_env_keywords(name, value):
    """A keyword is a real number in its range, applied as given, or refused naming it."""
    env = outcome(lambda: gym.make("Libration-v0", **{name: value}).unwrapped, name)
    if env is None or (name == "action_cost" and value is None):  # None: the form's default
        return
    v = real(value)
    assert v is not None, f"{name}={value!r} was accepted"
    if KEPT[name] is not None:
        assert KEPT[name](env) == v


SUITE_KEYWORDS = {"K": 0.5, "e": 0.02, "B_fp": 0.3, "n": -5.0, "perigee_alt_km": 400.0,
                  "tau_max": 1.0, "tau1_max": 1.0, "tau2_max": 0.5, "disturbance": 0.5,
                  "episode_orbits": 4, "randomize": True, "reward": "legacy",
                  "tumble_penalty": 5.0, "shaping_weight": 1.0, "action_cost": 0.1}


@given(name=st.sampled_from(sorted(SUITE_KEYWORDS)), scale=st.floats(0.5, 1.0))
def test_score_suite_refuses_every_keyword_it_would_drop(name, scale):
    """0.4.0 ran ``score_suite="standard", K=0.5`` at the scenarios' K (and dropped
    ``episode_orbits``, ``tau_max``, the reward keywords) without a word."""
    v = SUITE_KEYWORDS[name]
    v = v * scale if isinstance(v, float) else v
    assert outcome(lambda: gym.make("Libration-v0", score_suite="standard", **{name: v}),
                   "score_suite", name) is None


@given(steps=st.integers(1, 1199))
def test_a_time_limit_shorter_than_the_scored_episode_is_refused(steps):
    """The score is paid on a scored episode's last step (1200 at 3 deg for the standard
    suite's 10 orbits): a shorter ``TimeLimit`` made every return 0.0."""
    env = gym.make("Libration-v0", score_suite="standard", max_episode_steps=steps)
    assert outcome(lambda: env.reset(), "max_episode_steps", "score_suite", str(steps)) is None


def test_a_time_limit_as_long_as_the_scored_episode_is_kept():
    env = gym.make("Libration-v0", score_suite="standard", max_episode_steps=1200)
    env.reset()


@given(d=st.floats(0.0, 10.0))
def test_randomize_suite_refuses_a_disturbance(d):
    """The suite's scenarios set the initial state: ``disturbance`` was dropped."""
    assert outcome(lambda: gym.make("Libration-v0", randomize="suite", disturbance=d),
                   "randomize", "disturbance") is None


SEEDS = st.one_of(st.integers(-3, 2**130), st.floats(allow_nan=True), st.text(max_size=3),
                  st.booleans(), NUMPY, st.none(), st.lists(st.integers(0, 5), max_size=2))


@given(seed=SEEDS)
def test_single_env_seeds(seed):
    """A seed is an integer >= 0 (or None): 0.4.0 passed strings and floats to Gymnasium."""
    env = gym.make("Libration-v0").unwrapped
    obs = outcome(lambda: env.reset(seed=seed)[0], "seed")
    if obs is None or seed is None:
        return
    assert isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_))
    again = gym.make("Libration-v0").unwrapped.reset(seed=int(seed))[0]
    np.testing.assert_array_equal(obs, again)


@given(seed=st.one_of(SEEDS, st.lists(SEEDS, min_size=2, max_size=2)))
def test_vector_env_seeds(seed):
    """``reset(seed=[1.7, 2.2])`` was ``[1, 2]`` and ``seed="01"`` ``[0, 1]`` in 0.4.0."""
    venv = gym.make_vec("Libration-v0", num_envs=2, vectorization_mode="vector_entry_point")
    obs = outcome(lambda: venv.reset(seed=seed)[0], "seed")
    if obs is None or seed is None:
        return
    seeds = [seed, seed + 1] if not isinstance(seed, list) else seed
    for i, s in enumerate(seeds):
        assert s is None or (isinstance(s, (int, np.integer)) and not isinstance(s, bool))
        if s is not None:
            single = gym.make("Libration-v0").unwrapped.reset(seed=int(s))[0]
            np.testing.assert_array_equal(obs[i], single)


@given(key=st.sampled_from(["theta0", "state", "params", "Theta0", "seed"]),
       value=st.one_of(JUNK, ODD, st.lists(st.floats(-1.6, 1.6), min_size=4, max_size=4),
                       st.just(np.ma.array([0.1, 0.0, 0.0, 0.0], mask=[0, 1, 0, 0]))))
def test_reset_options(key, value):
    """Each option by its rule, applied exactly; an unknown option refused by its name."""
    env = gym.make("Libration-v0").unwrapped
    got = outcome(lambda: env.reset(seed=0, options={key: value}), key)
    if got is None or value is None:
        return
    assert key in ("theta0", "state", "params"), key
    if key == "theta0":
        assert real(value) is not None and env.theta == real(value)
    elif key == "state":
        assert not isinstance(value, np.ma.MaskedArray) or not value.mask.any()
        np.testing.assert_array_equal(env.state, np.asarray(value, dtype=float))
    else:
        assert isinstance(value, dict) and not value  # {} changes nothing


ACTIONS = st.one_of(JUNK, st.lists(JUNK, min_size=2, max_size=2),
                    st.builds(np.zeros, st.sampled_from([(2, 1), (1, 2), (3,), (2, 2)])))


@given(action=ACTIONS)
def test_actions(action):
    """An action is 2 finite real numbers (a masked entry is no number), or refused."""
    env = gym.make("Libration-v0").unwrapped
    env.reset(seed=0)
    got = outcome(lambda: env.step(action), "action")
    if got is None:
        return
    a = np.asarray(action, dtype=object)
    assert a.shape == (2,) and all(real(x) is not None for x in a.tolist()), action
    assert not isinstance(action, np.ma.MaskedArray) or not action.mask.any()


@given(action=st.one_of(ACTIONS, st.just(np.zeros((2, 3))), st.just(np.ones((3, 2)).T)))
def test_vector_actions(action):
    venv = gym.make_vec("Libration-v0", num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    got = outcome(lambda: venv.step(action), "actions")
    if got is not None:
        assert np.asarray(action).shape == (3, 2)


# -- files ----------------------------------------------------------------------------------------
FIELDS = ["K", "e", "B_fp", "n", "perigee_alt_km", "tau_max", "theta0", "psi0", "dpsi0",
          "phi0", "dphi0", "orbits"]


@given(key=st.sampled_from(FIELDS + ["bogus"]), value=JSON_JUNK, twice=st.booleans())
def test_scenario_files(tmp_path_factory, key, value, twice):
    """A field is applied exactly as written or refused naming it; a key given twice in one
    object (``json`` keeps the last) is refused."""
    f = tmp_path_factory.mktemp("sc") / "s.json"
    body = json.dumps({"name": "a", key: value})
    if twice:  # the same key once more, with the default's value
        body = body[:-1] + f', "{key}": 0.5}}'
    f.write_text(f"[{body}]")
    scs = outcome(lambda: load_scenarios(f), key)
    if scs is None:
        return
    assert not twice
    got = getattr(scs[0], key)
    assert got == value and type(got) is not bool, (key, value)


@given(key=st.sampled_from(FIELDS), value=st.one_of(JUNK, ODD))
def test_scenario_entries(key, value):
    """A scenario given as a mapping in Python (``as_scenarios``): a number field is applied
    exactly as given when it is a real number by the package's rule, or refused naming it."""
    scs = outcome(lambda: as_scenarios([{"name": "a", key: value}]), key)
    if scs is None:
        return
    v = real(value)
    assert v is not None, f"{key}={value!r} was accepted"
    assert getattr(scs[0], key) == v


@given(bound=JSON_JUNK, twice=st.booleans(), extra=st.sampled_from([None, "nope", "_settings"]))
def test_bounds_files(tmp_path_factory, bound, twice, extra):
    """A bound is a number of orbits within the scenario's horizon (``tiny``: 2 orbits) or
    null; 0.4.0 scored a bound of 1e308 as 1.0 and kept the last of two entries."""
    f = tmp_path_factory.mktemp("b") / "b.json"
    body = {"tiny": bound}
    if extra == "nope":
        body["nope"] = 1.0
    text = json.dumps(body)
    if twice:
        text = text[:-1] + ', "tiny": 1.0}'
    if extra == "_settings":
        text = text[:-1] + ', "_settings": {"step_deg": 3.0, "bogus": 1}}'
    f.write_text(text)
    got = outcome(lambda: read_bounds(f, TINY), str(f))
    if got is None:
        return
    assert not twice and extra is None
    assert bound is None or (real(bound) is not None and 0 <= bound <= TINY[0].orbits)
    assert got == {"tiny": bound}


@given(bound=st.floats(2.0, 1e308, exclude_min=True))
def test_a_bound_beyond_the_horizon_is_refused(bound):
    assert outcome(lambda: parse_bounds({"tiny": bound}, TINY), "'tiny'", "horizon") is None


# -- evaluate -------------------------------------------------------------------------------------
EVALUATE_ARGS = {"horizon_orbits": st.one_of(JUNK, st.integers(0, 1001), st.sampled_from(["10"])),
                 "progress": st.one_of(JUNK, st.just(print)),
                 "bounds": st.one_of(JUNK, st.dictionaries(st.sampled_from(["tiny", "x"]),
                                                           JSON_JUNK, max_size=2)),
                 "bounds_settings": st.one_of(JUNK, st.dictionaries(st.sampled_from(
                     ["step_deg", "lift_curve", "band_tol", "bogus"]), JSON_JUNK, max_size=2)),
                 "batched": JUNK}


class _Started(Exception):
    """Raised by a progress callback at the first step: the arguments were accepted."""


def _stop(step: int, total: int) -> None:
    raise _Started(total)


@given(data=st.data(), name=st.sampled_from(sorted(EVALUATE_ARGS)))
def test_evaluate_arguments(data, name):
    """``horizon_orbits="10"`` was accepted (and the score dropped); a wrong type for
    ``progress``, ``bounds``, ``bounds_settings`` raised a TypeError naming nothing."""
    value = data.draw(EVALUATE_ARGS[name])
    if name == "progress" and value is print:
        value = lambda step, total: None  # noqa: E731 (a valid progress callback)
    if name == "horizon_orbits":  # accepted: stopped at its first step (a long horizon)
        try:
            outcome(lambda: evaluate("none", TINY, horizon_orbits=value, progress=_stop), name)
        except _Started as started:
            if value is not None:  # None: each scenario's horizon
                assert real(value) is not None and real(value).is_integer() and 2 <= value <= 1000
            assert started.args[0] == (TINY[0].orbits if value is None else int(value)) * 120
        return
    got = outcome(lambda: evaluate("none", TINY, **{name: value}), name)
    if got is None or value is None:
        return
    if name == "progress":
        assert callable(value)
    elif name == "batched":
        assert isinstance(value, bool)
    elif name == "bounds":
        b = value.get("tiny")
        assert set(value) <= {"tiny"} and (b is None or 0 <= real(b) <= 2)
        assert got["scenarios"][0]["bound_orbits"] == b
    elif name == "bounds_settings":
        assert isinstance(value, dict) and "bogus" not in value
        assert all(value[k] == DEFAULT_SETTINGS[k] for k in value) or \
            got["summary"]["optimality_score"] is None


class _Predict:
    """A model with SB3's ``predict`` that returns its batch as ``shape(obs)``."""

    def __init__(self, shape):
        self.shape = shape

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(self.shape(len(obs))), state


@given(n=st.integers(1, 4), layout=st.sampled_from(["(2, N)", "(N, 2)", "(2 N,)", "(N, 1, 2)"]))
def test_a_policy_batch_of_another_shape_is_refused(n, layout):
    """A (2, N) batch has 2 N numbers: 0.4.0 read it as (N, 2), scrambling the actions (a
    score of 0.000 instead of 0.744)."""
    shape = {"(2, N)": lambda k: (2, k), "(N, 2)": lambda k: (k, 2), "(2 N,)": lambda k: (2 * k,),
             "(N, 1, 2)": lambda k: (k, 1, 2)}[layout]
    scs = [Scenario(name=f"s{i}", e=0.0, dpsi0=1.0, orbits=2) for i in range(n)]
    got = outcome(lambda: evaluate(_Predict(shape), scs), "shape", f"({n}, 2)")
    assert (got is not None) == (shape(n) == (n, 2) or shape(n) == (2,))


# -- resource limits ------------------------------------------------------------------------------
@given(step=st.floats(1e-300, MIN_STEP_DEG, exclude_max=True))
def test_resource_limits_name_the_limit(step):
    """``step_deg=1e-9`` asked for 5 TiB; ``num_envs=10**12`` raised an empty MemoryError."""
    assert outcome(lambda: gym.make("Libration-v0", step_deg=step), "step_deg",
                   f"{MIN_STEP_DEG:g}") is None
    from gym_libration import LibrationParams, simulate

    assert outcome(lambda: simulate(LibrationParams(), [0, 1, 0, 0], 1, step_deg=step),
                   "step_deg", f"{MIN_STEP_DEG:g}") is None


@given(n=st.one_of(st.integers(MAX_NUM_ENVS + 1, 10**30), HUGE))
def test_num_envs_has_an_upper_limit(n):
    assert outcome(lambda: gym.make_vec("Libration-v0", num_envs=n,
                                        vectorization_mode="vector_entry_point"),
                   "num_envs", f"{MAX_NUM_ENVS}") is None


@given(n=st.integers(2, 50))
def test_the_samples_a_call_allocates_are_bounded(n):
    """A member's buffers hold an orbit: ``num_envs`` x steps per orbit is bounded, and so is
    a rollout's horizon x scenarios."""
    per_orbit = 36000  # step_deg 0.01
    members = MAX_SAMPLES // per_orbit + n
    assert outcome(lambda: gym.make_vec("Libration-v0", num_envs=members, step_deg=0.01,
                                        vectorization_mode="vector_entry_point"),
                   f"{MAX_SAMPLES:.3g}") is None
    scs = [Scenario(name=f"s{i}", orbits=1000) for i in range(n)]
    assert outcome(lambda: evaluate("none", scs, step_deg=0.01), f"{MAX_SAMPLES:.3g}") is None


# -- the command line -----------------------------------------------------------------------------
def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse
            rc = exc.code if isinstance(exc.code, int) else 2
    return rc, out.getvalue(), err.getvalue()


NUMBER_TEXT = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                        st.sampled_from(["1e17", "1e300", "-1e300", "1e-9", "1" + "0" * 400]))


@given(flag=st.sampled_from(["--theta0", "--dpsi0", "--phi0", "--dphi0", "--psi0",
                             "--step-deg", "--K", "--e", "--Bfp"]), text=NUMBER_TEXT)
def test_simulate_flags(tmp_path_factory, flag, text):
    """``simulate --theta0 1e17`` never advanced θ and ``--dpsi0 1e300`` printed nan: every
    answer is finite, or the flag's field and range are named (and no CSV is written)."""
    csv = tmp_path_factory.mktemp("csv") / "t.csv"
    rc, out, err = _cli(["simulate", flag, text, "--orbits", "1", "--json", "--csv", str(csv)])
    field = {"--Bfp": "B_fp"}.get(flag, flag.lstrip("-").replace("-", "_"))
    if rc != 0:
        assert rc == 2 and not csv.exists(), (rc, err)
        last = err.strip().splitlines()[-1]
        assert last.startswith("libration simulate: error:") or "argument" in last, last
        assert field in last or flag in last or "steps of" in last, last
        return
    res = json.loads(out)
    assert all(v is not None and math.isfinite(v) for v in res["final_state"]), res
    assert res["max_abs_psi"] is not None


@given(workers=st.integers(-5, 64), backend=st.sampled_from([None, "process"]))
def test_cli_flags_that_would_be_ignored(tmp_path_factory, workers, backend):
    """``stability-map --workers -2`` ran a single map; ``demo --no-agents --agents DIR``
    ran the baselines: each contradiction is refused naming both flags, before any output."""
    argv = ["stability-map", "--grid", "5", "--orbits", "1", "--workers", str(workers),
            "--no-progress"] + (["--backend", backend] if backend else [])
    rc, _, err = _cli(argv)
    assert rc == 2 and "--workers" in err, err
    out = tmp_path_factory.mktemp("demo") / "out"
    rc, _, err = _cli(["demo", "--out", str(out), "--no-agents", "--agents", str(out)])
    assert rc == 2 and "--no-agents" in err and "--agents" in err and not out.exists(), err


def test_bounds_refuses_flags_it_would_ignore_and_an_output_over_its_input(tmp_path):
    """``bounds --backend ray --workers 2`` dropped --workers, and ``bounds --scenarios F --out
    F`` replaced the scenario list with a bounds object: each refused before any solve."""
    sc = tmp_path / "s.json"
    sc.write_text('[{"name": "a", "orbits": 2}]')
    before = sc.read_text()
    rc, _, err = _cli(["bounds", "--scenarios", str(sc), "--out", str(sc), "--no-progress"])
    assert rc == 2 and "--out" in err and "--scenarios file the command reads" in err, err
    assert sc.read_text() == before
    rc, _, err = _cli(["bounds", "--scenarios", str(sc), "--out", str(tmp_path / "b.json"),
                       "--backend", "ray", "--workers", "2", "--no-progress"])
    assert rc == 2 and "--workers 2 applies to the process backend" in err, err
    assert not (tmp_path / "b.json").exists()


@given(key=st.sampled_from(["K", "e", "dpsi0", "orbits", "name"]), value=JSON_JUNK)
def test_a_refused_file_writes_no_output(tmp_path_factory, key, value):
    """Nothing is lost: a scenario file that is refused (a key twice, or a bad value) leaves
    no partial output of ``evaluate --plot/--json`` or ``bounds --out``."""
    d = tmp_path_factory.mktemp("out")
    sc = d / "s.json"
    sc.write_text(f'[{{"name": "a", "orbits": 2, {json.dumps(key)}: {json.dumps(value)}, '
                  f'{json.dumps(key)}: 0.5}}]')  # given twice: always refused
    for argv, out in [(["evaluate", "--policy", "none", "--scenarios", str(sc), "--plot",
                        str(d / "p.png"), "--no-progress"], d / "p.png"),
                      (["bounds", "--scenarios", str(sc), "--out", str(d / "b.json"),
                        "--no-progress"], d / "b.json")]:
        rc, _, err = _cli(argv)
        assert rc == 2 and "given twice" in err and str(sc) in err, err
        assert not out.exists()
    assert sorted(p.name for p in d.iterdir()) == ["s.json"]


@given(keys=st.lists(st.sampled_from(["config", "vecnormalize", "algo", "bogus"]), min_size=1,
                     max_size=4))
def test_sb3_spec_options_are_given_once(keys):
    """``sb3:PATH,config=A,config=B`` kept B without a word."""
    offenders = {k for i, k in enumerate(keys) if k == "bogus" or k in keys[:i]}
    assume(offenders)
    from gym_libration.benchmark.policies import make_policy

    spec = "sb3:agents/trained/ppo," + ",".join(f"{k}=v{i}" for i, k in enumerate(keys))
    with pytest.raises(InputError) as err:
        make_policy(spec)
    assert any(f"{k}" in str(err.value) for k in offenders), str(err.value)


# -- misleading output ----------------------------------------------------------------------------
def test_demo_films_the_best_policy_without_bounds():
    """Without bounds no row has a score: 0.4.0 filmed the first row ("paper", which never
    settles on this file's scenario), described as the best-scoring policy."""
    from gym_libration.cli.demo import best_row

    rows = {"paper": {"aggregate": {"optimality_score": None,
                                    "mean_damping_time_capped_orbits": 10.0}},
            "tuned-pd": {"aggregate": {"optimality_score": None,
                                       "mean_damping_time_capped_orbits": 0.8}}}
    assert best_row({"policies": rows}) == "tuned-pd"
    rows["paper"]["aggregate"]["optimality_score"] = 0.1
    assert best_row({"policies": rows}) == "paper"


def test_the_docstring_names_every_property():
    """The module docstring's map of classes to properties names only tests that exist."""
    names = set(re.findall(r":func:`(test_\w+)`", __doc__))
    assert names and names <= set(globals()), names - set(globals())
    assert Path(__file__).exists()
