algo: sac
env_id: Libration-v0
seed: 1
timesteps: 100000
env_seed: 1000 * seed + member index
hyperparams:
  n_envs: 16
  n_timesteps: 100000.0
  policy: MlpPolicy
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 512
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 2
  gamma: 0.98
  tau: 0.01
  ent_coef: auto_0.05
  use_sde: false
  policy_kwargs: dict(net_arch=[64, 64])
  env_kwargs: dict(randomize=True)
  residual: tuned-pd
  residual_scale: 0.5
  residual_gate: 0.1
  eval_freq: 10000
env_kwargs:
  randomize: true
normalize:
  norm_obs: true
  norm_reward: false
observation:
  dim: 12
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
residual: tuned-pd
residual_gains:
  kp1: 9.034906627017262
  kd1: 7.332208023141199
  kp2: 3.4940744710395633
  kd2: 6.6141811651490645
residual_scale: 0.5
residual_gate: 0.1
selection: lowest median damping time on the 'validation' suite
