algo: tqc
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 600000
train_wall_s: 1306.4
selected_at_timesteps: 500000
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
  guarded: []
  obs_low:
  - -2.792256257487143
  - -3.666326039954378
  - -2.086878096275435
  - -3.331423983624813
  - -7.0715350604073075
  - -7.057240018063164
  - -3.9434614484693067
  - 1.9989511938027609
  - 1.9989511938027609
  - -0.7119715532033815
  - -0.28329279451551076
  - -1.0865585277123426
  - -2.7279087113930798
  - -3.5481017406491246
  - -3.1177014363821525
  - -4.357789469505667
  - -2.941766268102966
  - -4.554599506107976
  obs_high:
  - 2.807363952242887
  - 3.676430030652815
  - 2.09325804508772
  - 3.331085718230971
  - 7.079196418740234
  - 7.074974436702345
  - 4.756710925247254
  - 2.001048805397288
  - 2.001048805397288
  - 2.216909014157093
  - 0.3636213834931346
  - 1.5110978680444858
  - 2.741219003318144
  - 3.5559697513822948
  - 3.125869340429476
  - 4.362639768141621
  - 2.94181388195417
  - 4.554012626363185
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
