algo: ppo
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 14000000
train_wall_s: 3437.3
selected_at_timesteps: 12999168
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  cycle_observation: 'off'
  randomize: suite
  shaping_weight: 5.0
hyperparams:
  batch_size: '4096'
  callback: '[''agents.common.callbacks.BestVecNormalize'', ''agents.common.callbacks.SameObservation'']'
  clip_range: '0.2'
  ent_coef: '0.0'
  env_kwargs: '{''cycle_observation'': ''off'', ''randomize'': ''suite'', ''shaping_weight'':
    5.0}'
  gae_lambda: '0.95'
  gamma: '0.995'
  learning_rate: '0.0003'
  max_grad_norm: '0.5'
  n_envs: '256'
  n_epochs: '10'
  n_steps: '64'
  n_timesteps: '14000000.0'
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  policy: MlpPolicy
  policy_kwargs: dict(log_std_init=0.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64,
    64], vf=[64, 64]))
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
  vf_coef: '0.5'
normalize: false
normalization_folded:
  from: vecnormalize.pkl
  clip_obs: 10.0
  min_std: 1.0e-06
  guarded:
  - 7
  - 8
  - 14
  - 15
  - 16
  - 17
  count: 12999424.0001
  vecnormalize_epsilon: 1.0e-08
  obs_low:
  - -1.847866768183427
  - -2.427704127687496
  - -1.356621645272116
  - -1.9715634472124834
  - -7.06932560374817
  - -7.068330978325342
  - -3.9082678075977024
  - null
  - null
  - -0.7106167150694049
  - -0.2821738916483463
  - -1.1002484699531638
  - -1.7321650672963742
  - -2.1945747316391477
  - null
  - null
  - null
  - null
  obs_high:
  - 1.860773108523585
  - 2.433140058128662
  - 1.3564317079167119
  - 1.9715178627548637
  - 7.071927059887275
  - 7.074528085872537
  - 4.666412921082917
  - null
  - null
  - 2.186683226461111
  - 0.36915872806069494
  - 1.5453507915639715
  - 1.7439379226104628
  - 2.199100140828481
  - null
  - null
  - null
  - null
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
  - off_cycle_psi_angle
  - off_cycle_psi_rate
  - off_cycle_phi_angle
  - off_cycle_phi_rate
