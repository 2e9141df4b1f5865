"""Behaviour cloning, then RL fine-tuning: the training entry point (``train``) over its run
of named steps (``experiment``), the warm start
(``bc``), the residual training wrapper (``residual``), the seeds' results and the model to ship
(``ship``), the training curves (``curves``)."""
