# PPO hyperparameters in rl-baselines3-zoo format, keyed by env id
# (use with `python -m rl_zoo3.train --algo ppo --env Libration-v0 --gym-packages gym_libration
# --env-kwargs randomize:True` (a pure, non-residual agent), or with
# `python -m agents.train --algo ppo --env Libration-v0`).
# The section `agents.train` at the end holds the keys only agents.train reads:
#   env_kwargs   keywords for the env (domain randomization over the standard suite's ranges)
#   residual     null, or a named tuned baseline ("tuned-pd"): action = clip(base + scale * policy)
#   residual_scale, residual_gate   s and r_0 of gym_libration.residual
#   eval_freq    env steps between validation-suite evaluations (median damping time)
Libration-v0:
  n_envs: 16
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'gamma': 0.99}"
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  vf_coef: 0.5
  policy_kwargs: "dict(log_std_init=-1.5, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# Read only by agents.train (rl_zoo3 reads only the env-id entry above, whose every key is a
# zoo key or an SB3 constructor argument): merged into that entry.
agents.train:
  Libration-v0:
    env_kwargs: "dict(randomize=True)"
    residual: tuned-pd
    residual_scale: 0.5
    residual_gate: 0.1
    eval_freq: 25000
