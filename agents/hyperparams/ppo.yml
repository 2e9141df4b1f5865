# PPO hyperparameters in rl-baselines3-zoo format, keyed by env id.
#
# `Libration-v0` is the FROM-SCRATCH configuration (no teacher, no cloning, no optimizer, no
# classical law): what rl_zoo3 trains with
#   python -m rl_zoo3.train --algo ppo --env Libration-v0 --gym-packages gym_libration \
#       --conf-file agents/hyperparams/ppo.yml --eval-env-kwargs score_suite:"'validation'" \
#       cycle_observation:"'off'" --n-eval-envs 187 --eval-episodes 187 --eval-freq 1000000
# (without --conf-file rl_zoo3 trains with its own defaults). `vec_env_wrapper` makes the zoo
# step the native vector env (gym_libration.envs.sb3.native_vec_env: same members, same seeds,
# the DummyVecEnv's learning curve at the native env's speed). The algorithm settings are the
# hand-set ones of the learnability probes (docs/RESULTS.md, 0.4.0, probe K); the budget,
# 1.4e7 steps, is where the validation curve stops rising (three seeds, docs/RESULTS.md,
# 0.5.0; about 13 min on one core). rl_zoo3's own tuner ran on this entry (30 trials at
# 3e5 steps: the best, 0.180, beats this entry's 0.140 at that budget but was not trained to
# convergence, so the entry stays hand-set); its record is docs/agents/scratch/optuna_ppo.json.
# The env keywords are the learnability
# findings of docs/RESULTS.md (0.4.0, from scratch): whole scenarios of the benchmark
# distribution (randomize: suite) and a stronger potential shaping (shaping_weight 5.0 then,
# 20.0 since 0.5.9; the env's default is 0.2), which with gamma < 1 acts as a dense cost on
# the distance from the reference motion. The eccentric phase observation (phase_observation: eccentric, e cos θ
# and e sin θ, zero in a circular orbit) is not kept: over 3 seeds at 1.2e7 steps it scored
# 0.351 ± 0.018 on validation (this entry: 0.351 ± 0.003 at 1.4e7) and 0.350 on standard
# (0.374), its first seed's 0.374 a lucky draw (docs/agents/scratch/ppo_phase.json,
# docs/RESULTS.md 0.5.2). cycle_observation 'off' (0.5.8; quoted: YAML reads a bare off as
# false) hides the observation's change over the last orbit, whose jump at one orbit after the
# start the 0.5.0 entry's agents answered with a kick out of the band (scripts/cycle_jump.py);
# the eval env observes alike (cycle_observation:"'off'" in --eval-env-kwargs, which
# agents.common.callbacks.SameObservation checks). Over 3 seeds at 1.4e7 steps it lifts the
# plateau (docs/agents/scratch/ppo_058.json against ppo_050.json, the 0.5.0 entry's; RESULTS
# 0.5.8). shaping_weight 20.0 (0.5.9, SAC's; it was 5.0): 4x the dense distance cost
# (1 - gamma) * w * d, 0.1 * d a step against the time term's 1/120. Over 3 seeds at 1.4e7
# steps every seed beats every seed of the 0.5.8 entry on both suites
# (docs/agents/scratch/ppo.json against ppo_058.json; RESULTS 0.5.9).
#
# The section `agents.train` at the end is the BEHAVIOUR-CLONING + FINE-TUNING configuration of
# `python -m agents.cloning.train` (the 0.2.0 agents): each of its keys replaces the entry's
# whole (the zoo-only keys, callback and vec_env_wrapper, are left out); it holds
#   env_kwargs   keywords for the env (randomize='suite': whole scenarios of the benchmark
#                distribution at each reset)
#   residual     null (pure), or a named tuned baseline ("tuned-pd"): the residual variant
#   bc_*         the behaviour-cloning warm start of agents.cloning.bc (training only)
#   actor_freeze_steps   env steps during which only the critic learns
#   bc_anchor_steps      Adam steps per update pulling the policy back toward the cloned one
#   eval_freq    env steps between validation-suite evaluations (optimality score)
# and the fine-tuning settings of a cloned policy (small steps: lr 5e-5, clip 0.1, log std -2),
# gamma 0.995 (a horizon of 200 control intervals, 1.7 orbits: damping in an elliptic orbit
# waits for the next perigee pass, one orbit later), lambda 0.95; 256 native-vector-env members.
Libration-v0:
  n_envs: 256
  n_timesteps: !!float 1.4e7
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_kwargs: {randomize: suite, shaping_weight: 20.0, cycle_observation: 'off'}
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
  n_steps: 64
  batch_size: 4096
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  vf_coef: 0.5
  policy_kwargs: "dict(log_std_init=0.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  callback:
    - agents.common.callbacks.BestVecNormalize
    - agents.common.callbacks.SameObservation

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

# Read only by agents.train (rl_zoo3 reads only the env-id entries above): merged over those
# entries, so `python -m agents.train --algo ppo --env Libration-v0` clones and fine-tunes.
agents.train:
  Libration-v0:
    n_envs: 256
    n_timesteps: !!float 1e7
    n_steps: 64
    batch_size: 4096
    n_epochs: 5
    learning_rate: !!float 5e-5
    clip_range: 0.1
    target_kl: 0.02
    policy_kwargs: "dict(log_std_init=-2.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[128, 128], vf=[128, 128]))"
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
