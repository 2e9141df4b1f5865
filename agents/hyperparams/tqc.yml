# TQC (sb3-contrib) hyperparameters in rl-baselines3-zoo format, keyed by env id.
#
# `Libration-v0` is a FROM-SCRATCH configuration (no teacher, no cloning, no classical law),
# the off-policy comparison row of issue 30 beside SAC (sac.yml), trained by
#   python -m rl_zoo3.train --algo tqc --env Libration-v0 --gym-packages gym_libration \
#       --conf-file agents/hyperparams/tqc.yml --eval-env-kwargs score_suite:"'validation'" \
#       --n-eval-envs 187 --eval-episodes 187 --eval-freq 100000
# The settings are those of sac.yml's entry (0.5.1): its env keywords (action cost 2.0, shaping
# weight 20.0), 32 native-vector-env members, gamma 0.995 (a horizon of 200 control intervals,
# 1.7 orbits, so the next perigee pass is in view), 4 gradient steps of 256 per vector step of
# 32 transitions, 4e5 steps; with TQC's own defaults (2 critics of 25 quantiles, 2 dropped per
# net). One TQC update costs about 1.6 SAC updates here. (0.5.0 ran it on sac.yml's first
# 0.5.0 entry, commit bca203f: PPO's env keywords, one update per vector step, 6e5 steps.)
Libration-v0:
  n_envs: 32
  n_timesteps: !!float 4e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_kwargs: {randomize: suite, shaping_weight: 20.0, action_cost: 2.0}
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 4
  gamma: 0.995
  tau: 0.005
  ent_coef: "auto"
  target_entropy: -4.0
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[256, 256], n_critics=2)"
  callback:
    - agents.common.callbacks.BestVecNormalize
    - agents.common.callbacks.SameObservation
