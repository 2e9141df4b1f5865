# SAC hyperparameters in rl-baselines3-zoo format, keyed by env id.
#
# `Libration-v0` is the FROM-SCRATCH configuration (no teacher, no cloning, no optimizer, no
# classical law), trained by
#   python -m rl_zoo3.train --algo sac --env Libration-v0 --gym-packages gym_libration \
#       --conf-file agents/hyperparams/sac.yml --eval-env-kwargs score_suite:"'validation'" \
#       --n-eval-envs 187 --eval-episodes 187 --eval-freq 100000
# (see ppo.yml: the native vector env through `vec_env_wrapper`).
# gamma 0.995: a horizon of 200 control intervals, 1.7 orbits (an orbit is 120), so the next
# perigee pass, where the flaps act, is in view (0.4.0's 0.99 was 100 intervals). On this CPU
# the update is the cost (about 15 ms for 256 x 256 at batch 256, one core; a smaller network
# saves little, SB3's per-update overhead dominates), so the update-to-data ratio sets the
# wall time: 32 members, 4 gradient steps per vector step (1/8; 0.5.0 took 1, 1/32), 8e5
# steps = 100k updates, about 40 min on one core beside other jobs (0.5.2: the curve of seed
# 0 run on to 8e5 rose to 0.21 at 6e5 and stayed, 0.212 / 2.93 orbits on validation against
# 0.193 / 3.07 for its best within 4e5, the 0.5.1 budget). The 0.5.1 probes against
# the 0.5.0 entry (docs/agents/scratch/sac_probes_entry.json, seed 0, one lever at a time):
# 4 updates 0.193 / 3.07 orbits on validation at 4e5 steps (the entry's seeds 0.165-0.180 /
# 3.37-3.88), a pseudo-Huber potential (shaping_knee 0.1) 0.183 / 3.01, target entropy -8
# 0.173 / 3.88; none settles a circular orbit. 4 updates are kept. target_entropy -4
# (about 0.03 of exploration noise per flap, where PPO's own noise fell when it learned to
# settle in the 0.02 rad band; "auto" is -2).
# The env keywords differ from PPO's: SAC learns a bang-bang law (|deflection| 0.8-1.0 along
# a whole circular-orbit response, 0.88-1.0 at the exact equilibrium), so an action cost and a
# 4x stronger shaping (shaping_weight 20.0) were kept from the probes of 0.5.0
# (docs/agents/scratch/sac_probes.json: action cost 2 and shaping 20, 0.175 on validation at
# 4e5 steps against 0.137 for the 0.5.0 entry, one lever at a time; gSDE on the 0.5.0 entry, a
# lin_ learning rate and n-step returns (5, 20) did not help). action_cost 8.0 (0.5.5; a full
# deflection of both flaps costs 16 times the time term): with 2, SAC's rate gain at the
# circular equilibrium grew past 2/h, the sampled loop's stability limit, and no circular
# orbit settled (0.5.4, docs/agents/scratch/sac_gain.json); with 8 the loop attracts, and over
# the same 3 seeds at 8e5 steps the validation score is 0.216 +- 0.014 against 0.202 +- 0.014,
# the median 2.88 against 3.22 orbits, 23 of 150 circular orbits settled against 0
# (docs/agents/scratch/sac_055.json against sac_054.json). action_cost 32.0 (0.5.6; 64 times
# the time term at full deflection): over the same 3 seeds and budget, the only cost of 2, 8,
# 16 and 32 whose every seed beats the paper's law on score, median and tumbles on validation
# (and on standard), docs/agents/scratch/sac.json, RESULTS 0.5.6; median 2.67 against 2.88
# orbits for the cost 8, 53 of 150 circular orbits settled against 23; it gives up validation
# score (0.212 +- 0.008 against 0.216 +- 0.014 for 8 and 0.221 +- 0.003 for 16,
# sac_ac16.json) and tumbles more (21.3 against 12.7; the paper's law 29). Its curves are
# still rising at 8e5 steps. 39-41 min a seed at one job a core (0.5.5; 80 min with three
# seeds and the CI on the 2 cores). 8e5 steps is where the curves turn (0.5.7,
# docs/agents/scratch/sac_12e5.json): the same 3 seeds run on to 1.2e6 steps gain at most
# 0.003 past 8e5, end below their best within it, and seed 2's later best (1e6) is slower
# than the paper's law at the median; 1.2e6 steps took 62-64 min of one core's CPU time
# (about 42 for 8e5).
#
# The section `agents.train` at the end is the BEHAVIOUR-CLONING + FINE-TUNING configuration of
# `python -m agents.cloning.train` (see ppo.yml for its keys), over the entry above: 64 members,
# each vector step 64 transitions and 4 gradient steps of 512, lr 3e-5 (a cloned policy).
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
  ent_coef: "auto"
  target_entropy: -4.0
  use_sde: False
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - agents.common.callbacks.BestVecNormalize
    - agents.common.callbacks.SameObservation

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
