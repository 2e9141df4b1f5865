algo: ppo
env_id: Libration-v0
env_version: 0.2.0
seed: 1
timesteps: 10000000
env_seed: 1000 * seed + member index
hyperparams:
  n_envs: 256
  n_timesteps: 10000000.0
  policy: MlpPolicy
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  n_steps: 64
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 5.0e-05
  ent_coef: 0.0
  clip_range: 0.1
  target_kl: 0.02
  max_grad_norm: 0.5
  vf_coef: 0.5
  policy_kwargs: dict(log_std_init=-2.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[128,
    128], vf=[128, 128]))
  env_kwargs: dict(randomize='suite')
  residual: null
  bc_teacher: tuned-tracking-pd
  bc_rounds: 4
  bc_steps: 400000
  bc_epochs: 4
  actor_freeze_steps: 1000000
  bc_anchor_steps: 5
  eval_freq: 500000
env_kwargs:
  randomize: suite
normalize: false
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
  - cycle_dpsi_angle
  - cycle_dpsi_rate
  - cycle_phi_angle
  - cycle_phi_rate
residual: null
residual_gains: null
residual_scale: 1.0
residual_gate: 0.0
pure: true
warm_start:
  method: DAgger behaviour cloning (agents.bc), training only
  teacher: tuned-tracking-pd
  rounds: 4
  steps: 400000
  epochs: 4
  batch_size: 4096
  learning_rate: 0.001
  noise: 0.1
  gamma: 0.995
actor_freeze_steps: 1000000
bc_anchor_steps: 5
selection: highest optimality score on the 'validation' suite (its shipped minimum-time
  bounds), ties and suites without bounds by the lowest median damping time
normalization_folded:
  from: vecnormalize.pkl
  clip_obs_dropped: 10.0
