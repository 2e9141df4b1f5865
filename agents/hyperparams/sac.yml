# SAC hyperparameters in rl-baselines3-zoo format, keyed by env id
# (use with `python -m rl_zoo3.train --algo sac --env Libration-v0 --gym-packages gym_libration
# --env-kwargs randomize:True` (a pure, non-residual agent), or with
# `python -m agents.train --algo sac --env Libration-v0`).
# The section `agents.train` at the end holds the keys only agents.train reads (see ppo.yml).
Libration-v0:
  n_envs: 16
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-4
  buffer_size: 300000
  batch_size: 512
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 2
  gamma: 0.98
  tau: 0.01
  ent_coef: "auto_0.05"
  use_sde: False
  policy_kwargs: "dict(net_arch=[64, 64])"

# Read only by agents.train (rl_zoo3 reads only the env-id entry above, whose every key is a
# zoo key or an SB3 constructor argument): merged into that entry.
agents.train:
  Libration-v0:
    env_kwargs: "dict(randomize=True)"
    residual: tuned-pd
    residual_scale: 0.5
    residual_gate: 0.1
    eval_freq: 10000
