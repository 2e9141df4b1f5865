"""The version of the environments' contract (observation, action, reward, dynamics).

The ids stay ``Libration-v0`` and ``LibrationCircular-v0`` before 1.0, although the contract
changed in 0.2.0 (observation 12 → 18 entries, the min-time reward); :data:`ENV_VERSION` names
the release whose contract the ids have now, so that a trained agent can record what it was
trained on (``env_version`` in its ``config.yml``) and loading can refuse an agent of another
one. From 1.0 on, a change of observation, action, reward or dynamics bumps the id instead
(``Libration-v1``), as Gymnasium's own environments do. The history is the ``Version History``
of :class:`~gym_libration.envs.libration.LibrationEnv`.
"""

#: The release in which the contract of ``Libration-v0`` (and ``LibrationCircular-v0``) last
#: changed; 0.3.0 and 0.4.0 left it as it is.
ENV_VERSION = "0.2.0"


def check_env_version(recorded: object, what: str) -> None:
    """ValueError unless ``recorded`` (``env_version`` of a ``config.yml``; None: not recorded,
    accepted) is :data:`ENV_VERSION`. ``what`` names the model in the message."""
    if recorded is not None and str(recorded) != ENV_VERSION:
        raise ValueError(f"{what} was trained on the Libration-v0 contract of version "
                         f"{recorded!r} (env_version in its config.yml); this package's env is "
                         f"version {ENV_VERSION!r} (observation, action, reward or dynamics "
                         f"differ, see the Version History of "
                         f"gym_libration.envs.libration.LibrationEnv); retrain it")
