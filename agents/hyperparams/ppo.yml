# PPO hyperparameters in rl-baselines3-zoo format, keyed by env id
# (use with `python -m rl_zoo3.train --algo ppo --env Libration-v0 --gym-packages gym_libration
# --conf-file agents/hyperparams/ppo.yml --env-kwargs randomize:"'suite'"` (without --conf-file
# rl_zoo3 trains with its own defaults), or with `python -m agents.train --algo ppo --env Libration-v0`).
# A pure agent: the network's output is the deflection; no classical law in the evaluated action.
# gamma 0.995 (a horizon of 200 control intervals, 1.7 orbits: damping in an elliptic orbit waits
# for the next perigee pass, one orbit later), lambda 0.95; 256 native-vector-env members.
# The section `agents.train` at the end holds the keys only agents.train reads:
#   env_kwargs   keywords for the env (randomize='suite': whole scenarios of the benchmark
#                distribution at each reset)
#   residual     null (pure), or a named tuned baseline ("tuned-pd"): the residual variant
#   bc_*         the behaviour-cloning warm start of agents.bc (training only)
#   actor_freeze_steps   env steps during which only the critic learns
#   bc_anchor_steps      Adam steps per update pulling the policy back toward the cloned one
#   eval_freq    env steps between validation-suite evaluations (optimality score)
Libration-v0:
  n_envs: 256
  n_timesteps: !!float 1e7
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 64
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 5e-5
  ent_coef: 0.0
  clip_range: 0.1
  target_kl: 0.02
  max_grad_norm: 0.5
  vf_coef: 0.5
  policy_kwargs: "dict(log_std_init=-2.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[128, 128], vf=[128, 128]))"

LibrationCircular-v0:
  n_envs: 256
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 64
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  vf_coef: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# Read only by agents.train (rl_zoo3 reads only the env-id entries above, whose every key is a
# zoo key or an SB3 constructor argument): merged into those entries.
agents.train:
  Libration-v0:
    env_kwargs: "dict(randomize='suite')"
    residual: null
    bc_teacher: tuned-tracking-pd
    bc_rounds: 4
    bc_steps: 400000
    bc_epochs: 4
    actor_freeze_steps: 1000000
    bc_anchor_steps: 5
    eval_freq: 500000
  LibrationCircular-v0:
    # from scratch, no cloning: a stronger shaping (weight 1.0) and little exploration noise
    # (log std -2.5) let the policy reach the 0.02 band, where the time term pays
    env_kwargs: "dict(randomize=True, shaping_weight=1.0)"
    residual: null
    eval_freq: 500000
