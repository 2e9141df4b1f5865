algo: ppo
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 1
timesteps: 14000000
train_wall_s: 784.5
selected_at_timesteps: 13999104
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
  obs_low:
  - -1.880309371100726
  - -2.4429751166721347
  - -1.3544882209883502
  - -1.968149148800912
  - -7.069166608142237
  - -7.068295757560347
  - -3.9096125810891915
  - null
  - null
  - -0.7093691378935449
  - -0.2825982905824373
  - -1.0990387643815747
  - -1.7692882112140496
  - -2.2167362300465885
  - -2.0417910468461886
  - -2.6603520308634327
  - -1.8496214106290156
  - -2.762158827621717
  obs_high:
  - 1.8950684815741823
  - 2.448761856179596
  - 1.3551395682023104
  - 1.9682075499143972
  - 7.072019936884668
  - 7.07461900880219
  - 4.669581460712754
  - null
  - null
  - 2.1853518588938297
  - 0.36943077538965846
  - 1.5436703127392981
  - 1.782916512619862
  - 2.2215566979353185
  - 2.047430186528621
  - 2.6638358047246142
  - 1.8498517373049275
  - 2.762087524174922
  count: 13999360.0001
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
