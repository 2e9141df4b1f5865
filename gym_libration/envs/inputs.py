"""The envs' typed boundary (:mod:`gym_libration.inputs`' rules): the env keywords, the
vector env's own arguments and the combinations of settings that contradict each other.

:class:`EnvKeywords` is the model of the keywords of :data:`gym_libration.defaults.ENV_KWARGS`
that the env itself reads (the physical ones, ``K`` … ``lift_curve``, are
:class:`~gym_libration.params.LibrationParams`' fields and rules); the reward keywords and their
ranges are :data:`gym_libration.envs.reward.REWARD_KEYWORDS`' (one table). Checked once, at
construction; a step checks only its action (:func:`gym_libration.checks.check_array`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, InstanceOf, create_model

from ..checks import InputError, shown
from ..inputs import MAX_NUM_ENVS, STRICT, Count, OneOf, Real, validate
from ..observation import CYCLE_FORMS, PHASE_FORMS
from .reward import FORM_KEYWORDS, REWARD_KEYWORDS, REWARDS


class _EnvFields(BaseModel):
    """The env's own keywords (the reward weights are added from ``REWARD_KEYWORDS``)."""

    model_config = STRICT

    tau_max: Real(0.0, 1e3)
    step_deg: Real(0.0, 90.0, lo_open=True)
    disturbance: Real(0.0, 10.0)
    randomize: Annotated[bool | None | Literal["suite"] | InstanceOf[Mapping],
                         Field(description="a bool, None, 'suite' or a mapping of K, e, B_fp "
                                           "to (low, high)")]
    reward: OneOf(*REWARDS)
    phase_observation: OneOf(*PHASE_FORMS)
    cycle_observation: OneOf(*CYCLE_FORMS)


#: The model of the env keywords: :class:`_EnvFields` and one field per reward keyword,
#: its range from :data:`~gym_libration.envs.reward.REWARD_KEYWORDS` (``action_cost`` may be
#: None: the form's default).
EnvKeywords = create_model(
    "EnvKeywords", __base__=_EnvFields,
    **{name: ((Real(lo, hi, lo_open) | None) if name == "action_cost" else Real(lo, hi, lo_open),
              ...)
       for name, (_, lo, hi, lo_open) in REWARD_KEYWORDS.items()})


def env_keywords_checked(values: Mapping[str, Any]) -> BaseModel:
    """The env's own keywords out of ``values`` (the keywords of ``EnvConfig.build``),
    validated by :data:`EnvKeywords` (InputError naming the keyword and its range)."""
    return validate(EnvKeywords, {k: values[k] for k in EnvKeywords.model_fields})


class VectorArgs(BaseModel):
    """The vector env's own arguments: the number of members (at most
    :data:`~gym_libration.inputs.MAX_NUM_ENVS`) and the episode length in control
    intervals (None: ``episode_orbits``)."""

    model_config = STRICT

    num_envs: Count(1, MAX_NUM_ENVS)
    max_episode_steps: Annotated[Count(1, 10**9) | None,
                                 Field(description="an integer in [1, 1e+09] or None",
                                       json_schema_extra={"allowed": "[1, 1e+09]"})]


#: The keywords a ``score_suite`` env takes: its scenarios set the parameters, the start and
#: the horizon, and its reward is the score, so every other keyword would be dropped; the
#: first four are checked against the bounds' settings instead, ``phase_observation`` and
#: ``cycle_observation`` set what the policy sees (an agent trained on the eccentric form is
#: scored on it).
SCORE_SUITE_KEYWORDS = ("step_deg", "lift_curve", "band_tol", "band_rate_tol",
                        "phase_observation", "cycle_observation")
#: The physical keywords: :class:`~gym_libration.params.LibrationParams`' fields (``tau_max``
#: sets both flap bounds, ``tau1_max`` and ``tau2_max`` one each), which the vector env's
#: ``params`` sets instead.
PHYSICAL_KEYWORDS = ("K", "e", "B_fp", "n", "perigee_alt_km", "tau_max", "tau1_max", "tau2_max",
                     "lift_curve")


def check_combinations(given: Collection[str], values: Mapping[str, Any]) -> None:
    """InputError, naming both settings, for keywords that another setting would make
    ignored: any keyword but :data:`SCORE_SUITE_KEYWORDS` with ``score_suite``,
    ``disturbance`` with ``randomize="suite"`` (the suite's scenarios set the start), a reward
    keyword of the other reward form (:data:`~gym_libration.envs.reward.FORM_KEYWORDS`),
    ``tau_max`` with both ``tau1_max`` and ``tau2_max``, and a physical keyword
    (:data:`PHYSICAL_KEYWORDS`) with the vector env's ``params``.

    :param given: the keywords the env was given explicitly (a default is never refused).
    :param values: the env's arguments (its ``locals()``; ``score_suite`` and ``params`` where
        the env has them).
    """
    score_suite, randomize = values.get("score_suite"), values["randomize"]
    if score_suite is not None:
        dropped = sorted(set(given) - set(SCORE_SUITE_KEYWORDS) - {"render_mode", "score_suite"})
        if dropped:
            raise InputError(
                f"score_suite={score_suite!r} replays the suite's scenarios (their parameters, "
                f"start and horizon) and returns their scores, so {dropped} would be ignored; "
                f"with score_suite give only {list(SCORE_SUITE_KEYWORDS)} (checked against the "
                f"bounds' settings) and leave every other keyword out, its default value "
                f"included")
    if isinstance(randomize, str) and randomize == "suite" and "disturbance" in given:
        raise InputError("randomize='suite' draws whole scenarios (their initial state "
                         "included), so disturbance would be ignored; give one of "
                         "randomize='suite' and disturbance")
    reward = values["reward"]
    if isinstance(reward, str) and reward in REWARDS:  # else EnvKeywords refuses it, naming it
        for form, names in FORM_KEYWORDS.items():
            unused = [k for k in names if k in given]
            if form != reward and unused:
                raise InputError(f"reward={reward!r} does not use {unused} (keyword(s) of "
                                 f"reward={form!r}), so they would be ignored; give "
                                 f"reward={form!r} with them, or leave them out")
    tau1, tau2 = values["tau1_max"], values["tau2_max"]
    if "tau_max" in given and tau1 is not None and tau2 is not None:
        raise InputError(f"tau_max={shown(values['tau_max'])} sets both flap bounds, which "
                         f"tau1_max={shown(tau1)} and tau2_max={shown(tau2)} set, so it would "
                         f"be ignored; give tau_max, or tau1_max and tau2_max (tau_max with "
                         f"one of them sets the other axis)")
    if values.get("params") is not None:
        fixed = [k for k in PHYSICAL_KEYWORDS if k in given]
        if fixed:
            raise InputError(f"params (one LibrationParams per member) sets every member's "
                             f"physical parameters, so {fixed} would be ignored; set them in "
                             f"params (LibrationParams.replace) or leave params out")
