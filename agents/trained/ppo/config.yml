algo: ppo
env_id: Libration-v0
env_version: 0.2.0
seed: 31337
normalize: false
pure: true
residual: null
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
training:
  method: DAgger distillation of the minimum-time optimizer (agents.distill), then
    ARS fine-tuning of the output layer on the optimality score (agents.finetune)
  n_scenarios: 400
  seed: 31337
  horizon: 6
  rounds: 4
  states_per_scenario: 1
  visit_orbits: 1.5
  label_orbits: 2.0
  hidden:
  - 256
  - 256
  epochs: 30
  batch_size: 1024
  learning_rate: 0.001
  teacher_hold: tracking-pd:kp1=4.686679858137554,kd1=4.3177479192351305,kp2=5.813877231041172,kd2=8.614523318408512
  validation: validation
  validation_bounds: null
selection: highest optimality score on the validation suite over the distillation
  rounds, then over the fine-tuning iterations
finetune:
  iterations: 60
  directions: 8
  batch: 128
  noise: 0.005
  step: 0.003
  eval_every: 5
  seed: 7
  validation: validation
  validation_bounds: null
  selected_iteration: 30
