"""What the pipelines share: the hyperparameter files and their readers (``hyperparams``), the
normalisation folded into a network (``fold``), where the actor sits in an SB3 model
(``actor``), the records a run writes (``records``) and the SB3 callbacks of both training
paths (``callbacks``)."""
