"""Behaviour cloning (DAgger) of a classical law into a pure SB3 policy: a training warm start.

The classical law helps training only. After cloning, the network maps the observation to the
deflection on its own; the law is not part of the evaluated action (the shipped agents are
pure). Procedure (Ross, Gordon & Bagnell 2011, DAgger):

1. round 0 runs the teacher in the training env; round ``r > 0`` runs the student (the
   network's deterministic action, with Gaussian noise ``noise``) and labels every visited
   observation with the teacher's action, so the student learns the states its own mistakes
   lead to;
2. the aggregated data set trains the network's deterministic action (PPO: the Gaussian mean;
   SAC: the squashed actor mean) by mean-squared error, ``epochs`` passes per round;
3. for PPO the value network is then fitted to the discounted returns of the last round's
   rollouts, so that the first policy-gradient updates see a critic that knows the policy.

The observation normaliser (``VecNormalize``) is updated with the raw observations of every
round before they are normalised, so the cloned network and the fine-tuning see the same
statistics.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.common.actor import policy_parameters


@dataclass(frozen=True)
class BCConfig:
    """Settings of :func:`behaviour_clone`.

    :ivar teacher: SPEC of the classical law (``"tuned-tracking-pd"``).
    :ivar rounds: DAgger rounds (round 0 follows the teacher).
    :ivar steps: env steps (vector steps × members) collected per round.
    :ivar epochs: passes over the aggregated data per round.
    :ivar batch_size: minibatch size. :ivar learning_rate: Adam step.
    :ivar noise: std of the Gaussian noise on the student's actions in rounds > 0.
    :ivar gamma: discount of the value targets (PPO's ``gamma``).
    """

    teacher: str = "tuned-tracking-pd"
    rounds: int = 4
    steps: int = 400_000
    epochs: int = 4
    batch_size: int = 4096
    learning_rate: float = 1e-3
    noise: float = 0.1
    gamma: float = 0.995

    @classmethod
    def from_script(cls, script: dict[str, Any], gamma: float) -> BCConfig | None:
        """The settings from the hyperparameters' ``agents.cloning.train`` keys (None: no cloning)."""
        if not script.get("bc_teacher"):
            return None
        kw = {k: script[f"bc_{k}"] for k in ("rounds", "steps", "epochs", "batch_size",
                                             "learning_rate", "noise")
              if script.get(f"bc_{k}") is not None}
        cfg = cls(teacher=str(script["bc_teacher"]), gamma=float(gamma),
                  **{k: type(getattr(cls, k))(v) for k, v in kw.items()})
        for name in ("rounds", "steps", "epochs", "batch_size"):
            if getattr(cfg, name) < 1:
                raise ValueError(f"bc_{name}={getattr(cfg, name)!r} must be a whole number >= 1")
        if not (cfg.learning_rate > 0 and cfg.noise >= 0):
            raise ValueError("bc_learning_rate must be > 0 and bc_noise >= 0")
        return cfg


def _deterministic_action(model: Any, obs_t: Any) -> Any:
    """The network's deterministic action for a batch of (normalised) observations, with
    gradients (PPO: Gaussian mean; SAC: tanh-squashed mean)."""
    return model.policy._predict(obs_t, deterministic=True)


def _discounted_returns(rewards: np.ndarray, dones: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted returns of (T, N) rollouts, episodes cut at ``dones`` and at the end."""
    out = np.zeros_like(rewards)
    acc = np.zeros(rewards.shape[1])
    for t in range(rewards.shape[0] - 1, -1, -1):
        acc = rewards[t] + gamma * acc * (1.0 - dones[t])
        out[t] = acc
    return out


def behaviour_clone(model: Any, raw_venv: Any, normalizer: Any, cfg: BCConfig, seed: int,
                    log: Any = print) -> dict[str, Any]:
    """Clone ``cfg.teacher`` into ``model`` (PPO or SAC) by DAgger on ``raw_venv``.

    :param raw_venv: the un-normalised SB3 VecEnv of the training env (observations as the
        teacher reads them). :param normalizer: the run's ``VecNormalize`` or None.
    :returns: a record of each round (data size, loss, teacher agreement, mean return).
    """
    import torch

    from gym_libration.benchmark.policies import make_policy

    teacher = make_policy(cfg.teacher)
    rng = np.random.default_rng(seed)
    n = raw_venv.num_envs
    T = max(1, cfg.steps // n)
    params = policy_parameters(model)
    opt = torch.optim.Adam(params, lr=cfg.learning_rate)
    device = model.device
    obs_data: list[np.ndarray] = []
    act_data: list[np.ndarray] = []
    history = []
    obs = raw_venv.reset()

    def normalise(o: np.ndarray) -> np.ndarray:
        return normalizer.normalize_obs(o).astype(np.float32) if normalizer is not None else o

    last = None
    for rnd in range(cfg.rounds):
        O = np.empty((T, n, obs.shape[1]), np.float32)
        A = np.empty((T, n, 2), np.float32)
        R = np.empty((T, n))
        Dn = np.empty((T, n))
        for t in range(T):
            a_t, _ = teacher.predict(obs)
            O[t] = obs
            A[t] = a_t
            if rnd == 0:
                act = a_t
            else:
                with torch.no_grad():
                    s = _deterministic_action(model, torch.as_tensor(normalise(obs), device=device))
                act = np.clip(s.cpu().numpy() + cfg.noise * rng.standard_normal((n, 2)), -1, 1)
            obs, r, d, _ = raw_venv.step(act)
            R[t], Dn[t] = r, d
        if normalizer is not None:
            normalizer.obs_rms.update(O.reshape(-1, O.shape[-1]))
        obs_data.append(O.reshape(-1, O.shape[-1]))
        act_data.append(A.reshape(-1, 2))
        last = (O, R, Dn)
        X = np.concatenate(obs_data)
        Y = torch.as_tensor(np.concatenate(act_data), device=device)
        Xn = torch.as_tensor(normalise(X), device=device)
        loss_v = 0.0
        for _ in range(cfg.epochs):
            perm = torch.as_tensor(rng.permutation(len(X)), device=device)
            for i in range(0, len(X), cfg.batch_size):
                idx = perm[i:i + cfg.batch_size]
                loss = torch.mean((_deterministic_action(model, Xn[idx]) - Y[idx]) ** 2)
                opt.zero_grad()
                loss.backward()
                opt.step()
                loss_v = float(loss.detach())
        rec = {"round": rnd, "samples": int(len(X)), "mse": loss_v,
               "mean_step_reward": float(R.mean()), "episodes_done": int(Dn.sum())}
        history.append(rec)
        log(f"bc round {rnd}: {rec}")
    if last is not None and hasattr(model.policy, "value_net"):  # PPO: fit the critic
        O, R, Dn = last
        G = torch.as_tensor(_discounted_returns(R, Dn, cfg.gamma).reshape(-1, 1),
                            dtype=torch.float32, device=device)
        Xn = torch.as_tensor(normalise(O.reshape(-1, O.shape[-1])), device=device)
        pol = model.policy
        vparams = list(pol.mlp_extractor.value_net.parameters()) + list(pol.value_net.parameters())
        vopt = torch.optim.Adam(vparams, lr=cfg.learning_rate)
        for _ in range(cfg.epochs * 2):
            perm = torch.as_tensor(rng.permutation(len(Xn)), device=device)
            for i in range(0, len(Xn), cfg.batch_size):
                idx = perm[i:i + cfg.batch_size]
                vloss = torch.mean((pol.predict_values(Xn[idx]) - G[idx]) ** 2)
                vopt.zero_grad()
                vloss.backward()
                vopt.step()
        history.append({"value_fit_mse": float(vloss.detach())})
        log(f"bc value fit: mse {float(vloss.detach()):.4g}")
    return {"teacher": cfg.teacher, "rounds": history}
