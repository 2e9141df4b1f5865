"""Combinations of env settings that would drop a keyword are refused, naming both settings
(:func:`gym_libration.envs.inputs.check_combinations`), and the vector env splits its reset
options as the single env and the circular env's checks read them: the defects a new-user
sweep found (0.5.6), each once as an example and, where a rule covers a family, as a
property."""

import dataclasses
import re

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration import defaults as D
from gym_libration.checks import InputError
from gym_libration.envs.circular import LibrationCircularEnv, LibrationCircularVectorEnv
from gym_libration.envs.inputs import PHYSICAL_KEYWORDS, SCORE_SUITE_KEYWORDS
from gym_libration.envs.reward import FORM_KEYWORDS, REWARD_KEYWORDS, REWARDS
from gym_libration.envs.vector import LibrationVectorEnv, per_member
from gym_libration.params import LibrationParams

#: Each reward keyword of one form only, with the form that reads it.
FORM_OF = {k: form for form, names in FORM_KEYWORDS.items() for k in names}
#: A valid value of each physical keyword, none of them the default.
PHYSICAL_VALUES = {"K": 0.6, "e": 0.01, "B_fp": 0.2, "n": -5.0, "perigee_alt_km": 400.0,
                   "tau_max": 0.5, "tau1_max": 0.5, "tau2_max": 1.5, "lift_curve": "sine"}


def make(vector: bool, **kwargs):
    """The single env (through ``gym.make``) or a vector env of two members."""
    return LibrationVectorEnv(2, **kwargs) if vector else gym.make("Libration-v0", **kwargs)


# -- 1. a reward keyword of the other form ----------------------------------------------------
def test_the_form_tables_cover_the_reward_keywords():
    """Every reward keyword is one form's, or weighs a term both forms have."""
    assert set(FORM_KEYWORDS) == set(REWARDS)
    assert sorted(FORM_OF) == sorted(set(REWARD_KEYWORDS) - {"action_cost", "tumble_penalty"})


@pytest.mark.parametrize("vector", [False, True])
@pytest.mark.parametrize("kwargs, name, form", [
    ({"w_angle": 5.0}, "w_angle", "legacy"), ({"huber_delta": 0.5}, "huber_delta", "legacy"),
    ({"reward": "min_time", "w_rate": 2.0}, "w_rate", "legacy"),
    ({"reward": "legacy", "shaping_weight": 5.0}, "shaping_weight", "min_time"),
    ({"reward": "legacy", "band_tol": 0.1}, "band_tol", "min_time"),
])
def test_a_keyword_of_the_other_reward_form_is_refused(vector, kwargs, name, form):
    """0.5.6 built ``w_angle=5.0`` under the default min-time reward, and
    ``reward="legacy", shaping_weight=5.0``, exactly as without the keyword."""
    reward = kwargs.get("reward", D.REWARD)
    with pytest.raises(InputError, match=rf"reward='{reward}' does not use \['{name}'\] "
                                         rf"\(keyword\(s\) of reward='{form}'\), so they would "
                                         rf"be ignored; give reward='{form}' with them"):
        make(vector, **kwargs)


@pytest.mark.parametrize("reward", REWARDS)
def test_each_form_takes_its_own_and_the_shared_keywords(reward):
    """The form's keywords and ``action_cost``, ``tumble_penalty`` are applied; the other
    form's, not given, keep their defaults without a word."""
    own = {k: 0.5 * D.ENV_KWARGS[k] for k in FORM_KEYWORDS[reward]}
    env = gym.make("Libration-v0", reward=reward, action_cost=0.1, tumble_penalty=5.0, **own)
    rw = env.unwrapped.config.reward_weights
    for k, v in {**own, "action_cost": 0.1, "tumble_penalty": 5.0}.items():
        assert rw[REWARD_KEYWORDS[k][0]] == v


@given(reward=st.sampled_from(REWARDS), explicit=st.booleans(),
       names=st.sets(st.sampled_from(sorted(FORM_OF)), max_size=4))
def test_only_a_given_keyword_of_the_other_form_is_refused(reward, explicit, names):
    """Whatever the keywords given (at their default values): refused exactly when one is the
    other form's, naming each of those and the form that reads them."""
    kwargs = {k: D.ENV_KWARGS[k] for k in names}
    if explicit or reward != D.REWARD:
        kwargs["reward"] = reward
    unused = sorted(k for k in names if FORM_OF[k] != reward)
    if not unused:
        assert gym.make("Libration-v0", **kwargs).unwrapped.config.reward == reward
        return
    with pytest.raises(InputError) as info:
        gym.make("Libration-v0", **kwargs)
    msg = str(info.value)
    other = FORM_OF[unused[0]]
    assert f"reward={reward!r} does not use" in msg and f"of reward={other!r}" in msg, msg
    assert all(repr(k) in msg for k in unused), msg


# -- 2. physical keywords beside the vector env's params -----------------------------------
def test_the_physical_keywords_are_the_parameters_fields():
    fields = {f.name for f in dataclasses.fields(LibrationParams)} - {"C1"}
    assert set(PHYSICAL_KEYWORDS) == fields | {"tau_max"} == set(PHYSICAL_VALUES)
    assert set(PHYSICAL_KEYWORDS) <= set(D.ENV_KWARGS)


@pytest.mark.parametrize("name", PHYSICAL_KEYWORDS)
@pytest.mark.parametrize("randomize", [False, True])
def test_vector_params_refuse_a_physical_keyword(name, randomize):
    """0.5.6 ran ``params=[LibrationParams(K=0.9)] * 2, K=0.6`` at K = 0.9 (and dropped
    ``lift_curve``, ``tau_max``, with or without ``randomize``)."""
    ps = [LibrationParams(K=0.9)] * 2
    with pytest.raises(InputError, match=rf"params \(one LibrationParams per member\) sets every "
                                         rf"member's physical parameters, so \['{name}'\] would "
                                         rf"be ignored; set them in params"):
        LibrationVectorEnv(2, params=ps, randomize=randomize, **{name: PHYSICAL_VALUES[name]})


@given(names=st.sets(st.sampled_from(PHYSICAL_KEYWORDS), min_size=1, max_size=3))
def test_vector_params_name_every_physical_keyword_given(names):
    kwargs = {k: PHYSICAL_VALUES[k] for k in names}
    if {"tau_max", "tau1_max", "tau2_max"} <= names:
        del kwargs["tau_max"]  # the three together: refused by their own rule
    with pytest.raises(InputError, match=re.escape(str(sorted(kwargs, key=PHYSICAL_KEYWORDS.index)))):
        LibrationVectorEnv(2, params=[LibrationParams()] * 2, **kwargs)


def test_vector_params_keep_the_other_keywords_and_randomize():
    ps = [LibrationParams(K=0.9, lift_curve="sine"), LibrationParams(K=0.7)]
    env = LibrationVectorEnv(2, params=ps, reward="legacy", w_angle=2.0, step_deg=1.0)
    env.reset(seed=0)
    assert env.params == ps and env.config.step_deg == 1.0 and env.config.reward == "legacy"
    env = LibrationVectorEnv(2, params=ps, randomize=True)  # draws K, e, B_fp per member
    env.reset(seed=0)
    assert all(q.K != p.K and q.lift_curve == p.lift_curve for q, p in zip(env.params, ps))


def test_circular_and_sb3_vector_envs_take_params():
    """The circular env's own ``e = 0`` (its keyword, and its spec's for the SB3 adapter)
    is no physical keyword beside ``params``: the members' sets hold e = 0."""
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    ps = [LibrationParams(K=0.6)] * 2
    assert LibrationCircularVectorEnv(2, params=ps, e=0.0).params == ps
    sb3 = LibrationSB3VecEnv(2, env_id="LibrationCircular-v0", params=ps)
    assert sb3.venv.params == ps
    with pytest.raises(InputError, match=r"so \['K'\] would be ignored"):
        LibrationSB3VecEnv(2, env_id="LibrationCircular-v0", params=ps, K=0.5)
    with pytest.raises(InputError, match="params\\[...\\].e must be 0, got e=0.1"):
        LibrationCircularVectorEnv(2, params=[LibrationParams(e=0.1)] * 2)


# -- 3. tau_max beside both per-axis bounds --------------------------------------------------
@pytest.mark.parametrize("vector", [False, True])
def test_tau_max_with_both_axis_bounds_is_refused(vector):
    """0.5.6 built ``tau_max=1.0, tau1_max=3.0, tau2_max=3.0`` with bounds (3.0, 3.0)."""
    with pytest.raises(InputError, match=r"tau_max=1.0 sets both flap bounds, which "
                                         r"tau1_max=3.0 and tau2_max=3.0 set, so it would be "
                                         r"ignored; give tau_max, or tau1_max and tau2_max"):
        make(vector, tau_max=1.0, tau1_max=3.0, tau2_max=3.0)


tau = st.floats(0.0, 1e3)


@given(t=tau, t1=st.none() | tau, t2=st.none() | tau)
def test_tau_max_sets_every_axis_bound_not_given(t, t1, t2):
    """``tau_max`` with at most one per-axis bound sets the other axis; with both, refused."""
    if t1 is not None and t2 is not None:
        with pytest.raises(InputError, match="tau_max=.* sets both flap bounds"):
            gym.make("Libration-v0", tau_max=t, tau1_max=t1, tau2_max=t2)
        return
    p = gym.make("Libration-v0", tau_max=t, tau1_max=t1, tau2_max=t2).unwrapped.config.params
    assert (p.tau1_max, p.tau2_max) == (t if t1 is None else t1, t if t2 is None else t2)


def test_both_axis_bounds_without_tau_max_are_kept():
    p = gym.make("Libration-v0", tau1_max=3.0, tau2_max=0.5).unwrapped.config.params
    assert (p.tau1_max, p.tau2_max) == (3.0, 0.5)


# -- 4. the circular env's reset params in every form the vector env splits -------------------
FORMS = {"list": list, "tuple": tuple, "array": lambda qs: np.array(qs, dtype=object)}


@pytest.mark.parametrize("form", sorted(FORMS))
@pytest.mark.parametrize("elliptic", [{"e": 0.1}, LibrationParams(e=0.1)])
def test_circular_vector_reset_refuses_elliptic_params_in_every_form(form, elliptic):
    """0.5.6 checked lists and tuples only: an object array of ``{"e": 0.1}`` ran e = 0.1."""
    qs = FORMS[form]([{"K": 0.5}, elliptic])
    assert per_member("params", qs)
    env = LibrationCircularVectorEnv(2)
    with pytest.raises(InputError, match=r"LibrationCircular-v0 is the circular orbit: reset "
                                         r"option params e must be 0, got e=0.1"):
        env.reset(seed=0, options={"params": qs})
    env.reset(seed=0, options={"params": FORMS[form]([{"K": 0.5}, {"e": 0.0}])})
    assert [q.e for q in env.params] == [0.0, 0.0] and env.params[0].K == 0.5


def test_circular_single_reset_refuses_elliptic_params():
    env = LibrationCircularEnv()
    with pytest.raises(InputError, match="reset option params e must be 0, got e=0.1"):
        env.reset(seed=0, options={"params": {"e": 0.1}})


# -- 5. the score_suite refusal states its rule ---------------------------------------------
@pytest.mark.parametrize("randomize", [False, True, "suite"])
def test_score_suite_refusal_states_the_rule(randomize):
    """0.5.6 refused ``randomize=False`` with "randomize must be False with it"."""
    with pytest.raises(InputError) as info:
        gym.make("Libration-v0", score_suite="validation", randomize=randomize)
    msg = str(info.value)
    assert re.search(rf"so \['randomize'\] would be ignored; with score_suite give only "
                     rf"{re.escape(str(list(SCORE_SUITE_KEYWORDS)))} .* and leave every other "
                     rf"keyword out, its default value included", msg), msg
    assert "must be False" not in msg


# -- 6. a 0-d array reset option is one value for all members ------------------------------
@pytest.mark.parametrize("key, value", [("theta0", np.array(1.0)), ("theta0", np.array(1)),
                                        ("params", np.array({"K": 0.5}, dtype=object))])
def test_vector_reads_a_0d_option_as_the_single_env_does(key, value):
    """0.5.6 raised ``TypeError: iteration over a 0-d array`` for ``theta0=np.array(1.0)``:
    a 0-d array is one value, which the vector env's members read as the single env does
    (applied, or refused by the same rule, naming the option)."""
    assert not per_member(key, value)
    single = gym.make("Libration-v0").unwrapped
    vector = LibrationVectorEnv(3)
    try:
        single.reset(seed=0, options={key: value})
    except InputError as exc:
        with pytest.raises(InputError, match=re.escape(str(exc))):
            vector.reset(seed=0, options={key: value})
        assert key in str(exc)
        return
    vector.reset(seed=0, options={key: value})
    assert np.all(vector.theta == single.theta) and all(q == single.params for q in vector.params)


def test_vector_still_splits_per_member_arrays():
    env = LibrationVectorEnv(2)
    env.reset(seed=0, options={"theta0": np.array([0.5, 1.0])})
    assert env.theta.tolist() == [0.5, 1.0]
    with pytest.raises(InputError, match=r"reset option 'theta0' must hold one value or 2, got 3"):
        env.reset(seed=0, options={"theta0": np.zeros(3)})
