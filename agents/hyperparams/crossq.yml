# CrossQ (sb3-contrib) hyperparameters in rl-baselines3-zoo format, keyed by env id.
#
# `Libration-v0` is a FROM-SCRATCH configuration (no teacher, no cloning, no classical law),
# the second off-policy comparison row of issue 30 beside SAC (sac.yml), trained by
#   python -m rl_zoo3.train --algo crossq --env Libration-v0 --gym-packages gym_libration \
#       --conf-file agents/hyperparams/crossq.yml --eval-env-kwargs score_suite:"'validation'" \
#       --n-eval-envs 187 --eval-episodes 187 --eval-freq 200000
# The env keywords, members, gamma (0.995) and update-to-data ratio of sac.yml's first 0.5.0
# entry (commit bca203f, before its action cost), with CrossQ's own
# rules: no target network, batch-renormalised critics, the actor updated every 3rd step.
# CrossQ's default critics (2 x 1024 wide) cost about 126 ms per update on one core here, 8x
# a SAC update: these critics are 256 x 256, as the zoo's own Pendulum-v1 entry (20 ms).
Libration-v0:
  n_envs: 32
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_kwargs: {randomize: suite, shaping_weight: 5.0}
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 1
  gamma: 0.995
  ent_coef: "auto"
  target_entropy: -4.0
  policy_delay: 3
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - agents.common.callbacks.BestVecNormalize
    - agents.common.callbacks.SameObservation
