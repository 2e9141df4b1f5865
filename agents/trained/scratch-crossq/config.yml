algo: crossq
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 600000
train_wall_s: 1069.1
selected_at_timesteps: 400000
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
  learning_rate: '0.001'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '1500000.0'
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  policy: MlpPolicy
  policy_delay: '3'
  policy_kwargs: dict(net_arch=[256, 256])
  target_entropy: '-4.0'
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
  - -2.30779890932472
  - -3.1994199556055922
  - -1.7361661873752046
  - -2.7646103886234545
  - -7.072426582561912
  - -7.056170359867766
  - -3.933941064325465
  - null
  - null
  - -0.6903601263118484
  - -0.2823380429217778
  - -1.0596728201548375
  - -2.2522311336166276
  - -3.091442087829034
  - -2.575860723279021
  - -3.647883610006286
  - -2.3560584763014294
  - -3.650517951948702
  obs_high:
  - 2.322760670697876
  - 3.2047304370712504
  - 1.7381325783620967
  - 2.765342709745094
  - 7.082106388518097
  - 7.072304550276563
  - 4.743100535908086
  - null
  - null
  - 2.208962521741345
  - 0.36262229224466236
  - 1.4782967059160892
  - 2.2657907336956566
  - 3.0944346059526757
  - 2.581170564039505
  - 3.64743887817292
  - 2.3560836311120044
  - 3.650961139404597
  count: 400032.0001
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
