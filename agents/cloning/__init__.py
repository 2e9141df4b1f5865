"""Behaviour cloning, then RL fine-tuning: the training entry point (``train``), the warm start
(``bc``), the residual training wrapper (``residual``), the seeds' results and the model to ship
(``ship``), the training curves (``curves``)."""
