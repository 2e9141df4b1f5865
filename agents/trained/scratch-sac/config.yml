algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 0
timesteps: 800000
train_wall_s: 2554.5
selected_at_timesteps: 600000
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  action_cost: 2.0
  randomize: suite
  shaping_weight: 20.0
hyperparams:
  batch_size: '256'
  buffer_size: '1000000'
  callback: '[''agents.common.callbacks.BestVecNormalize'', ''agents.common.callbacks.SameObservation'']'
  ent_coef: auto
  env_kwargs: '{''action_cost'': 2.0, ''randomize'': ''suite'', ''shaping_weight'':
    20.0}'
  gamma: '0.995'
  gradient_steps: '4'
  learning_rate: '0.0003'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '400000.0'
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=[256, 256])
  target_entropy: '-4.0'
  tau: '0.005'
  train_freq: '1'
  use_sde: 'False'
  vec_env_wrapper: gym_libration.envs.sb3.native_vec_env
normalize: false
normalization_folded:
  from: vecnormalize.pkl
  clip_obs: 10.0
  min_std: 1.0e-06
  guarded: []
  obs_low:
  - -2.0102151560750943
  - -2.6789669773229003
  - -1.5351643469516825
  - -2.290701844414866
  - -7.070821615056571
  - -7.064460068922418
  - -3.940877611615408
  - 1.9989591688018913
  - 1.9989591688018913
  - -0.7277354563343742
  - -0.2840352694116969
  - -1.0915817228707128
  - -1.9262806454208348
  - -2.502200248099665
  - -2.149810198040533
  - -2.9393525313229154
  - -2.1255084345373287
  - -3.2073075921569174
  obs_high:
  - 2.0240450830149777
  - 2.6847455055822063
  - 1.5331193455132124
  - 2.2903062812288524
  - 7.074922015802065
  - 7.073705173091952
  - 4.730709566055803
  - 2.0010408305314726
  - 2.0010408305314726
  - 2.210486989834759
  - 0.36812469856374885
  - 1.531019532461721
  - 1.9388123141923397
  - 2.506655229307332
  - 2.1554718629416048
  - 2.941212308456391
  - 2.12447827644814
  - 3.2073606651247335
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
