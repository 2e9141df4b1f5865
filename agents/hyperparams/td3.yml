# TD3 (Stable-Baselines3) hyperparameters in rl-baselines3-zoo format, keyed by env id.
#
# `Libration-v0` is a FROM-SCRATCH configuration (no teacher, no cloning, no classical law),
# an off-policy comparison row beside SAC (sac.yml; 0.5.9), trained by
#   python -m rl_zoo3.train --algo td3 --env Libration-v0 --gym-packages gym_libration \
#       --conf-file agents/hyperparams/td3.yml --eval-env-kwargs score_suite:"'validation'" \
#       --n-eval-envs 187 --eval-episodes 187 --eval-freq 100000
# The settings are those of sac.yml's entry (0.5.6): its env keywords (action cost 32.0,
# shaping weight 20.0), 32 native-vector-env members, gamma 0.995, 4 gradient steps of 256 per
# vector step of 32 transitions, 256x256 networks, 8e5 steps; with the zoo's TD3 exploration
# (Gaussian action noise of std 0.1) and TD3's own target smoothing and delayed actor. The
# question it answers: does a deterministic actor, whose critic is smoothed over actions, end
# SAC's bang-bang law? Two seeds, stopped at 5e5 steps below SAC's curve
# (docs/agents/scratch/td3.json, docs/RESULTS.md 0.5.9): no; not shipped.
Libration-v0:
  n_envs: 32
  n_timesteps: !!float 8e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_kwargs: {randomize: suite, shaping_weight: 20.0, action_cost: 32.0}
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 4
  gamma: 0.995
  tau: 0.005
  noise_type: 'normal'
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - agents.common.callbacks.BestVecNormalize
    - agents.common.callbacks.SameObservation
