# Settings of `python -m agents.distill` (agents/distill.py: DAgger distillation of the
# minimum-time optimizer into pure PPO and SAC actors), keyed by env id.
# Every key is a field of agents.distill.DistillConfig; the command line overrides
# n_scenarios (--scenarios), rounds, seed, validation and validation_bounds.
Libration-v0:
  n_scenarios: 400          # draws of sample_scenario (the benchmark distribution)
  seed: 31337               # disjoint from the suites' seeds (scripts/make_suites.py)
  horizon: 6                # orbits of each training scenario and solve
  rounds: 4                 # DAgger rounds after round 0; round 4 no longer raised validation
  states_per_scenario: 1    # learner states re-solved per scenario and round
  visit_orbits: 1.5         # ... drawn from the first 1.5 orbits
  label_orbits: 2.0         # orbits labelled after each solved state
  hidden: [256, 256]        # tanh MLP
  epochs: 30
  batch_size: 1024
  learning_rate: 0.001
  # the one holding law after the optimizer's band entry: the tracking PD with the gains tuned
  # in 0.3.0, written out so that re-tuning the baselines does not change the labels
  teacher_hold: "tracking-pd:kp1=4.686679858137554,kd1=4.3177479192351305,kp2=5.813877231041172,kd2=8.614523318408512"
  validation: validation    # selection suite (its shipped bounds)
  validation_bounds: null
