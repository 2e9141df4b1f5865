algo: sac
env_id: Libration-v0
env_version: 0.2.0
from_scratch: true
pure: true
residual: null
trainer: rl_zoo3 (python -m rl_zoo3.train, the README's command)
seed: 2
timesteps: 800000
train_wall_s: 2343.7
selected_at_timesteps: 800000
selection: 'the zoo''s EvalCallback: highest validation optimality score (score_suite
  eval env) within the run; the shipped seed: highest validation score of the project''s
  evaluation over the seeds'
env_kwargs:
  action_cost: 8.0
  randomize: suite
  shaping_weight: 20.0
hyperparams:
  batch_size: '256'
  buffer_size: '1000000'
  callback: '[''agents.common.callbacks.BestVecNormalize'', ''agents.common.callbacks.SameObservation'']'
  ent_coef: auto
  env_kwargs: '{''action_cost'': 8.0, ''randomize'': ''suite'', ''shaping_weight'':
    20.0}'
  gamma: '0.995'
  gradient_steps: '4'
  learning_rate: '0.0003'
  learning_starts: '10000'
  n_envs: '32'
  n_timesteps: '800000.0'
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
  - -1.9582065229964596
  - -2.680214096103188
  - -1.4807657669181844
  - -2.199638483961706
  - -7.070108481243873
  - -7.065704723783317
  - -3.9445210066902994
  - 1.9989692245562385
  - 1.9989692245562385
  - -0.7158223043240192
  - -0.2852718847002195
  - -1.1163803353702773
  - -1.8640718986098093
  - -2.4931134580847507
  - -2.05697978690779
  - -2.8738423548838377
  - -2.0705264034473547
  - -3.104258005461725
  obs_high:
  - 1.9694449088716874
  - 2.685722027053413
  - 1.481203229449474
  - 2.199706500953124
  - 7.073931690436199
  - 7.074218379719755
  - 4.7368861062432455
  - 2.001030774943773
  - 2.001030774943773
  - 2.197256528634794
  - 0.36946701893541095
  - 1.562716861097309
  - 1.874065905002611
  - 2.497402106509716
  - 2.0616711316826124
  - 2.876851399693761
  - 2.070274882931164
  - 3.1045635445434208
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
