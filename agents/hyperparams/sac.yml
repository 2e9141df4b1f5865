# SAC hyperparameters in rl-baselines3-zoo format, keyed by env id
# (use with `python -m rl_zoo3.train --algo sac --env Libration-v0 --gym-packages gym_libration
# --conf-file agents/hyperparams/sac.yml --env-kwargs randomize:"'suite'"` (without --conf-file
# rl_zoo3 trains with its own defaults), or with `python -m agents.train --algo sac --env Libration-v0`).
# A pure agent (see ppo.yml for the agents.train keys). 64 members step together; each vector
# step adds 64 transitions and takes 4 gradient steps of 512 (16 transitions per gradient step),
# which keeps the learner, not the env, the bottleneck on 2 cores.
Libration-v0:
  n_envs: 64
  n_timesteps: !!float 6e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  batch_size: 512
  learning_starts: 0
  train_freq: 1
  gradient_steps: 4
  gamma: 0.995
  tau: 0.005
  ent_coef: "auto_0.01"
  target_entropy: -4.0
  use_sde: False
  policy_kwargs: "dict(net_arch=[128, 128])"

LibrationCircular-v0:
  n_envs: 16
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-4
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  train_freq: 1
  gradient_steps: 2
  gamma: 0.99
  tau: 0.01
  ent_coef: "auto_0.05"
  use_sde: False
  policy_kwargs: "dict(net_arch=[64, 64])"

agents.train:
  Libration-v0:
    env_kwargs: "dict(randomize='suite')"
    residual: null
    bc_teacher: tuned-tracking-pd
    bc_rounds: 4
    bc_steps: 400000
    bc_epochs: 4
    actor_freeze_steps: 300000
    bc_anchor_steps: 4
    eval_freq: 50000
  LibrationCircular-v0:
    env_kwargs: "dict(randomize=True)"
    residual: null
    eval_freq: 10000
