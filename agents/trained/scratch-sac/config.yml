algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 1
timesteps: 200000
train_wall_s: 1882.0
selected_at_timesteps: 100000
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
  gamma: '0.99'
  gradient_steps: '2'
  learning_rate: '0.0007'
  learning_starts: '5000'
  n_envs: '16'
  n_timesteps: '200000.0'
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=[256, 256])
  target_entropy: auto
  tau: '0.005'
  train_freq: '1'
  use_sde: 'False'
normalize: false
normalization_folded:
  from: vecnormalize.pkl
  clip_obs: 10.0
  min_std: 1.0e-06
  guarded: []
  obs_low:
  - -2.7302576031426957
  - -3.9087556160845085
  - -2.0948767805915143
  - -3.192014554522474
  - -7.075351165989544
  - -7.052021909773826
  - -3.8766016755218535
  - 1.9987752857843746
  - 1.9987752857843746
  - -0.7426147492334818
  - -0.28176094321061196
  - -1.0080899400317678
  - -2.6856764085805334
  - -3.825522866222167
  - -3.048641157333224
  - -4.495164299129837
  - -2.6873193569742715
  - -4.132003580761798
  obs_high:
  - 2.737577185139055
  - 3.9107779324973824
  - 2.085800109667212
  - 3.194237182496329
  - 7.081678228490097
  - 7.073439301810842
  - 4.6298867985343355
  - 2.0012247102162757
  - 2.0012247102162757
  - 2.270247182633753
  - 0.36838213901120254
  - 1.410507594015842
  - 2.6910097415888363
  - 3.8258086960291244
  - 3.0511151225427997
  - 4.491764353979707
  - 2.6826678781833944
  - 4.135247080473476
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
