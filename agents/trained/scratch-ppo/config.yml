algo: ppo
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 2
timesteps: 14000000
train_wall_s: 1972.8
selected_at_timesteps: 12999168
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  cycle_observation: 'off'
  randomize: suite
  shaping_weight: 20.0
hyperparams:
  batch_size: '4096'
  callback: '[''agents.common.callbacks.BestVecNormalize'', ''agents.common.callbacks.SameObservation'']'
  clip_range: '0.2'
  ent_coef: '0.0'
  env_kwargs: '{''cycle_observation'': ''off'', ''randomize'': ''suite'', ''shaping_weight'':
    20.0}'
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
  - -1.809254872062765
  - -2.4112599219848385
  - -1.3131269074461676
  - -1.9505172839177727
  - -7.069117685293117
  - -7.068422508968305
  - -3.9090961650730485
  - null
  - null
  - -0.7115044725129133
  - -0.2822042947393407
  - -1.1003636850792053
  - -1.6825129818508058
  - -2.1659526610449156
  - null
  - null
  - null
  - null
  obs_high:
  - 1.8200101793806536
  - 2.4172176429966465
  - 1.3138017676461202
  - 1.950599593966692
  - 7.07180057253041
  - 7.074763039766828
  - 4.668250585896171
  - null
  - null
  - 2.187500345171117
  - 0.36908365345736927
  - 1.545409973456741
  - 1.6920945718872014
  - 2.1709578760155974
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
