# Settings of `python -m agents.finetune` (agents/finetune.py: ARS fine-tuning, with common
# random numbers, of a distilled actor's output layer on the optimality score), keyed by env id.
# Every key is a field of agents.finetune.FinetuneConfig; the command line overrides
# iterations, batch, seed and validation.
Libration-v0:
  iterations: 60      # ARS updates
  directions: 8       # random directions per update, each scored at +noise and -noise
  batch: 128          # training scenarios per update, the same for every perturbation (CRN)
  noise: 0.005        # perturbation scale of the output layer's parameters
  step: 0.003         # ARS step size (divided by the returns' std)
  eval_every: 5       # iterations between validation scores; the best iterate is kept
  seed: 7
  validation: validation
