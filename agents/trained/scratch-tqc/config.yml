algo: tqc
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 400000
train_wall_s: 1848.6
selected_at_timesteps: 100000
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
  policy_kwargs: dict(net_arch=[256, 256], n_critics=2)
  target_entropy: '-4.0'
  tau: '0.005'
  top_quantiles_to_drop_per_net: '2'
  train_freq: '1'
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
  - -2.9612910234852703
  - -4.241040454924303
  - -2.282165848630579
  - -3.5447471232934786
  - -7.075678385615512
  - -7.043257637199388
  - -3.9092747655141
  - null
  - null
  - -0.7888605657969953
  - -0.2805299311888261
  - -1.0259758417638687
  - -2.886757235039511
  - -4.120725591963679
  - -3.1226510671263585
  - -4.642251809229764
  - -3.1275413360143545
  - -4.754345079706653
  obs_high:
  - 2.969516410789072
  - 4.243274446930627
  - 2.2923628470760677
  - 3.5519520602287873
  - 7.086500463127192
  - 7.074856235738067
  - 4.70784061438715
  - null
  - null
  - 2.298992213783959
  - 0.3608717681407573
  - 1.4442107069505683
  - 2.8923935722716743
  - 4.12027507999703
  - 3.1272642697129682
  - 4.639625484746777
  - 3.133264492453566
  - 4.760989499928698
  count: 100032.0001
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
