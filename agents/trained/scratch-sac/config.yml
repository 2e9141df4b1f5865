algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 2
timesteps: 1500000
train_wall_s: 1246.7
selected_at_timesteps: 800000
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  randomize: suite
  shaping_weight: 5.0
hyperparams:
  batch_size: '256'
  buffer_size: '1000000'
  callback: '[''agents.callbacks.BestVecNormalize'']'
  ent_coef: auto
  env_kwargs: '{''randomize'': ''suite'', ''shaping_weight'': 5.0}'
  gamma: '0.995'
  gradient_steps: '1'
  learning_rate: '0.0003'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '1500000.0'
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
  guarded: []
  obs_low:
  - -2.4654993360813515
  - -3.299880814602401
  - -1.8868882469153199
  - -2.900376880587273
  - -7.070978966022511
  - -7.061605709388812
  - -3.959104755992469
  - 1.9989692245562385
  - 1.9989692245562385
  - -0.7148638091366379
  - -0.2845870931361182
  - -1.1089277223056664
  - -2.385937481559666
  - -3.163943081621081
  - -2.662183426575652
  - -3.760290680931655
  - -2.537344063089383
  - -3.8829666037881316
  obs_high:
  - 2.4789491659495475
  - 3.30638731805557
  - 1.892130838967215
  - 2.8999114264802
  - 7.075874746353262
  - 7.075083321731658
  - 4.778587095672224
  - 2.001030774943773
  - 2.001030774943773
  - 2.2054927785619665
  - 0.3651450407678971
  - 1.54417375497039
  - 2.39769406551184
  - 3.1687790624989445
  - 2.668794133461189
  - 3.7622485925246782
  - 2.5372508365051245
  - 3.8827878457157046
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
