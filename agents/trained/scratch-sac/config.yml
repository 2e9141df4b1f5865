algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 2
timesteps: 400000
train_wall_s: 988.2
selected_at_timesteps: 400000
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
  gradient_steps: '4'
  learning_rate: '0.0003'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '400000.0'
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
  - -2.1034578563041224
  - -2.9441363949083725
  - -1.6119611866837875
  - -2.3853494430673905
  - -7.0699681644441315
  - -7.064094504537727
  - -3.923234428529007
  - 1.998939344041964
  - 1.998939344041964
  - -0.7078073925803375
  - -0.28155141049547255
  - -1.069533642522556
  - -2.0209835931421107
  - -2.782769663411157
  - -2.219076111016769
  - -3.222467974661499
  - -2.1805361958893443
  - -3.268672970781253
  obs_high:
  - 2.1159689266462296
  - 2.948428857356911
  - 1.6075739567690999
  - 2.3857323630914786
  - 7.075197812172706
  - 7.074528656148758
  - 4.708465735709318
  - 2.0010606549581134
  - 2.0010606549581134
  - 2.199073544683123
  - 0.3649052565270224
  - 1.5029028925686334
  - 2.0321808611011107
  - 2.7857956289741796
  - 2.2238391979916083
  - 3.2242927536650905
  - 2.1796313396584845
  - 3.2690588722380465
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
