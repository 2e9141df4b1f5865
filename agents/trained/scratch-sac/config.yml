algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 2
timesteps: 1200000
train_wall_s: 2252.1
selected_at_timesteps: 700000
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  action_cost: 2.0
  randomize: suite
  shaping_weight: 20.0
hyperparams:
  batch_size: '256'
  buffer_size: '1000000'
  callback: '[''agents.common.callbacks.BestVecNormalize'']'
  ent_coef: auto
  env_kwargs: '{''action_cost'': 2.0, ''randomize'': ''suite'', ''shaping_weight'':
    20.0}'
  gamma: '0.995'
  gradient_steps: '1'
  learning_rate: '0.0003'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '1200000.0'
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
  - -2.204157671577151
  - -3.021917883562278
  - -1.5812896831103096
  - -2.4306667027137916
  - -7.069820181145197
  - -7.062483772563198
  - -3.964527726816005
  - 1.9989649029525134
  - 1.9989649029525134
  - -0.7186691074349593
  - -0.28695980498755486
  - -1.108998569908821
  - -2.1215645893602693
  - -2.86910913178582
  - -2.291322223770407
  - -3.2858154717362016
  - -2.17281440192478
  - -3.3378124447706528
  obs_high:
  - 2.21899275637669
  - 3.030925392047657
  - 1.5811221079752729
  - 2.4302526804337683
  - 7.075703139531463
  - 7.075538515843622
  - 4.7865205853802895
  - 2.001035096476079
  - 2.001035096476079
  - 2.210395726774174
  - 0.3680196831710964
  - 1.5472766311960717
  - 2.134870895787195
  - 2.876326571391863
  - 2.300748815172718
  - 3.2893677998685718
  - 2.1705666975801114
  - 3.3376618670857017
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
