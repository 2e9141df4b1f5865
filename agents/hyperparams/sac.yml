# SAC hyperparameters in rl-baselines3-zoo format, keyed by env id.
#
# `Libration-v0` is the FROM-SCRATCH configuration (no teacher, no cloning, no optimizer, no
# classical law), trained by
#   python -m rl_zoo3.train --algo sac --env Libration-v0 --gym-packages gym_libration \
#       --conf-file agents/hyperparams/sac.yml --eval-env-kwargs score_suite:"'validation'" \
#       --n-eval-envs 187 --eval-episodes 187 --eval-freq 50000
# (see ppo.yml: the env keywords are the same learnability findings). 16 single envs step
# together; each vector step adds 16 transitions and takes 2 gradient steps of 256.
#
# The section `agents.train` at the end is the BEHAVIOUR-CLONING + FINE-TUNING configuration of
# `python -m agents.train` (see ppo.yml for its keys), merged over the entry above: 64 members,
# each vector step 64 transitions and 4 gradient steps of 512, lr 3e-5 (a cloned policy).
Libration-v0:
  n_envs: 32
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_kwargs: {randomize: suite, shaping_weight: 5.0}
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 1
  gamma: 0.995
  tau: 0.005
  ent_coef: "auto"
  target_entropy: -4.0
  use_sde: False
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - agents.common.callbacks.BestVecNormalize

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
    n_envs: 64
    n_timesteps: !!float 6e5
    learning_rate: !!float 3e-5
    batch_size: 512
    learning_starts: 0
    gradient_steps: 4
    gamma: 0.995
    ent_coef: "auto_0.01"
    target_entropy: -4.0
    policy_kwargs: "dict(net_arch=[128, 128])"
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
