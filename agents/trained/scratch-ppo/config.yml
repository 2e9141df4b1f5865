algo: ppo
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 4000000
train_wall_s: 1601.4
selected_at_timesteps: 3999744
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  randomize: suite
  shaping_weight: 5.0
hyperparams:
  batch_size: '4096'
  callback: '[''agents.callbacks.BestVecNormalize'']'
  clip_range: '0.2'
  ent_coef: '0.0'
  env_kwargs: '{''randomize'': ''suite'', ''shaping_weight'': 5.0}'
  gae_lambda: '0.95'
  gamma: '0.995'
  learning_rate: '0.0003'
  max_grad_norm: '0.5'
  n_envs: '256'
  n_epochs: '10'
  n_steps: '64'
  n_timesteps: '4000000.0'
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  policy: MlpPolicy
  policy_kwargs: dict(log_std_init=0.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64,
    64], vf=[64, 64]))
  vf_coef: '0.5'
normalize: false
normalization_folded:
  from: vecnormalize.pkl
  clip_obs: 10.0
  min_std: 1.0e-06
  guarded: []
  obs_low:
  - -1.9846482956555467
  - -2.6426304075611227
  - -1.4295350184922961
  - -2.1138377099070538
  - -7.069660492249836
  - -7.065444102144228
  - -3.9319862976646434
  - 1.9989937693601285
  - 1.9989937693601285
  - -0.7229099436052246
  - -0.2855749215175244
  - -1.0970058889560796
  - -1.8869811871719226
  - -2.446095464768714
  - -2.0764870546202587
  - -2.816999830796489
  - -1.8838019250684206
  - -2.854838788608431
  obs_high:
  - 2.0027291460491052
  - 2.648519066349911
  - 1.428004217993629
  - 2.113582289946575
  - 7.07386838453902
  - 7.074918368526471
  - 4.716106732085654
  - 2.0010062305398777
  - 2.0010062305398777
  - 2.2062625024365623
  - 0.3701927059544964
  - 1.5356016182084216
  - 1.9038447187161032
  - 2.450661936533292
  - 2.0835738817893548
  - 2.8204143196249425
  - 1.8833014886951447
  - 2.8548698623442927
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
