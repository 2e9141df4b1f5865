"""Where the actor sits in an SB3 PPO or SAC model, the one place that knows both layouts: its
parameters (what cloning fits, a freeze holds and an anchor pulls back) and its output layer
(what ARS fine-tunes)."""

from __future__ import annotations

from typing import Any


def policy_parameters(model: Any, log_std: bool = False) -> list:
    """The actor's parameters (SAC: ``policy.actor``; PPO: the policy MLP and the action
    head, and its state-independent ``log_std`` when ``log_std``)."""
    if hasattr(model.policy, "actor"):  # SAC
        return list(model.policy.actor.parameters())
    pol = model.policy
    return (list(pol.mlp_extractor.policy_net.parameters()) + list(pol.action_net.parameters())
            + ([pol.log_std] if log_std else []))


def output_layer(model: Any) -> Any:
    """The actor's last linear layer: SAC's ``actor.mu``, PPO's ``action_net``."""
    pol = model.policy
    return pol.actor.mu if hasattr(pol, "actor") else pol.action_net
