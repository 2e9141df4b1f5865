algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 800000
train_wall_s: 4788.5
selected_at_timesteps: 800000
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  action_cost: 32.0
  randomize: suite
  shaping_weight: 20.0
hyperparams:
  batch_size: '256'
  buffer_size: '1000000'
  callback: '[''agents.common.callbacks.BestVecNormalize'', ''agents.common.callbacks.SameObservation'']'
  ent_coef: auto
  env_kwargs: '{''action_cost'': 32.0, ''randomize'': ''suite'', ''shaping_weight'':
    20.0}'
  gamma: '0.995'
  gradient_steps: '4'
  learning_rate: '0.0003'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '800000.0'
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=[256, 256])
  target_entropy: '-4.0'
  tau: '0.005'
  train_freq: '1'
  use_sde: 'False'
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
normalize: false
normalization_folded:
  from: vecnormalize.pkl
  clip_obs: 10.0
  min_std: 1.0e-06
  guarded:
  - 7
  - 8
  obs_low:
  - -1.812929364412664
  - -2.4872086898084014
  - -1.2629630614455147
  - -1.9963375540550108
  - -7.072057612954643
  - -7.061938545728358
  - -3.9425741896134987
  - null
  - null
  - -0.7094989841545598
  - -0.2845231636978431
  - -1.099016722020967
  - -1.700685321261858
  - -2.293216423813582
  - -1.9154702960887826
  - -2.700425724900728
  - -1.7131830520421678
  - -2.7001576219967
  obs_high:
  - 1.8276533086808362
  - 2.489632394933891
  - 1.26540041974859
  - 1.9966897731847952
  - 7.078170215006903
  - 7.071635686529165
  - 4.746091755338618
  - null
  - null
  - 2.205413317626048
  - 0.36654238777491593
  - 1.534523571497503
  - 1.7140500415281048
  - 2.2939843979312315
  - 1.9202371378335548
  - 2.698995623533037
  - 1.7143049865977815
  - 2.700436843855004
  count: 800032.0001
  vecnormalize_epsilon: 1.0e-08
  refolded: entries [7, 8] re-scaled from the fold's std to 1 (python -m agents.common.fold
    --refold)
observation:
  dim: 18
  names:
  - psi_minus_psi_e
  - dpsi
  - phi
  - dphi
  - cos_theta
  - sin_theta
  - tau_ratio
  - tau1_max_p
  - tau2_max_p
  - K
  - e
  - B_fp
  - psi_minus_psi_ref
  - dpsi_minus_dpsi_ref
  - cycle_psi_angle
  - cycle_psi_rate
  - cycle_phi_angle
  - cycle_phi_rate
