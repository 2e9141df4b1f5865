algo: ppo
env_id: Libration-v0
seed: 0
timesteps: 300000
env_seed: 1000 * seed + member index
hyperparams:
  n_envs: 16
  n_timesteps: 300000.0
  policy: MlpPolicy
  normalize: '{''norm_obs'': True, ''norm_reward'': True, ''gamma'': 0.99}'
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  vf_coef: 0.5
  policy_kwargs: dict(log_std_init=-1.5, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64,
    64], vf=[64, 64]))
  env_kwargs: dict(randomize=True)
  residual: tuned-pd
  residual_scale: 0.5
  residual_gate: 0.1
  eval_freq: 25000
env_kwargs:
  randomize: true
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.99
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
